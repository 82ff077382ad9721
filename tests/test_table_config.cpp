// Table YAML: the shipped reference file, and errors naming key, file and line.
#include <gtest/gtest.h>

#include <fstream>

#include "shaketraj/io/table_config.hpp"

using namespace shaketraj;

namespace {
std::string tableAText() {
  std::ifstream in(std::string(SHAKETRAJ_SOURCE_DIR) + "/data/table_a.yaml");
  return {std::istreambuf_iterator<char>(in), {}};
}
std::string replaceLine(std::string text, const std::string& key, const std::string& line) {
  const auto pos = text.find("\n" + key + ":");
  const auto end = text.find('\n', pos + 1);
  return text.replace(pos + 1, end - pos - 1, line);
}
template <class F>
InputError expectError(F f) {
  try {
    f();
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError";
  return InputError("", 0, "", "");
}
}  // namespace

TEST(TableConfig, ShippedTableAIsTheReference) {
  const TableConfig t = loadTableConfig(std::string(SHAKETRAJ_SOURCE_DIR) + "/data/table_a.yaml");
  const TableParams r = referenceTableA();
  EXPECT_EQ(t.params.Mt, r.Mt);
  EXPECT_EQ(t.params.Ap, r.Ap);
  EXPECT_EQ(t.params.x0, r.x0);
  EXPECT_EQ(t.params.kappa, r.kappa);
  EXPECT_EQ(t.params.Kl, r.Kl);
  EXPECT_EQ(t.params.Ps, r.Ps);
  EXPECT_EQ(t.params.Pr, r.Pr);
  EXPECT_EQ(t.params.u_max, r.u_max);
  EXPECT_EQ(t.params.orifice.Cd, r.orifice.Cd);
  EXPECT_EQ(t.params.orifice.rho, r.orifice.rho);
  EXPECT_EQ(t.params.orifice.nu, r.orifice.nu);
  EXPECT_EQ(t.params.orifice.Rtr, r.orifice.Rtr);
  EXPECT_EQ(t.params.orifice.w, r.orifice.w);
  EXPECT_EQ(t.params.orifice.A_leak, r.orifice.A_leak);
  EXPECT_EQ(t.params.orifice.delta, r.orifice.delta);
  EXPECT_EQ(t.params.orifice.alpha, r.orifice.alpha);
  EXPECT_FALSE(t.name.empty());
}

TEST(TableConfig, RoundTripsThroughYaml) {
  TableConfig t{"x", referenceTableA(), ""};
  t.params.Mt = 1234.5;
  const TableConfig back = parseTableConfig(tableConfigToYaml(t), "roundtrip");
  EXPECT_EQ(back.params.Mt, 1234.5);
  EXPECT_EQ(back.params.orifice.alpha, t.params.orifice.alpha);
}

TEST(TableConfig, UnknownKeyIsNamedWithItsLine) {
  const std::string text = tableAText() + "Mtt: 3\n";
  const InputError e = expectError([&] { parseTableConfig(text, "t.yaml"); });
  EXPECT_EQ(e.key(), "Mtt");
  EXPECT_EQ(e.file(), "t.yaml");
  EXPECT_GT(e.line(), 15);
  EXPECT_NE(std::string(e.what()).find("unknown key"), std::string::npos);
}

TEST(TableConfig, MissingKeyIsNamed) {
  std::string text = tableAText();
  text = replaceLine(text, "kappa", "# kappa removed");
  const InputError e = expectError([&] { parseTableConfig(text, "t.yaml"); });
  EXPECT_EQ(e.key(), "kappa");
  EXPECT_NE(std::string(e.what()).find("missing"), std::string::npos);
}

TEST(TableConfig, ImpossibleValuesAreNamed) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"Mt", "Mt: -5"},  {"Ps", "Ps: -1"},         {"x0", "x0: 0"},  {"u_max", "u_max: 1.0e-6"},
      {"Cd", "Cd: 1.5"}, {"kappa", "kappa: .nan"}, {"Ap", "Ap: abc"}};
  for (const auto& [key, line] : cases) {
    const std::string text = replaceLine(tableAText(), key, line);
    const InputError e = expectError([&] { parseTableConfig(text, "t.yaml"); });
    EXPECT_EQ(e.key(), key) << line << ": " << e.what();
    EXPECT_GT(e.line(), 0) << line;
  }
}

TEST(TableConfig, MalformedAndMissingFiles) {
  const InputError e1 = expectError([] { parseTableConfig("Mt: [1, 2\n", "bad.yaml"); });
  EXPECT_NE(std::string(e1.what()).find("malformed YAML"), std::string::npos);
  const InputError e2 = expectError([] { loadTableConfig("/nonexistent/table.yaml"); });
  EXPECT_NE(std::string(e2.what()).find("/nonexistent/table.yaml"), std::string::npos);
  const InputError e3 = expectError([] { parseTableConfig("", "empty.yaml"); });
  EXPECT_NE(std::string(e3.what()).find("empty"), std::string::npos);
}

TEST(TableConfig, ValveDynamicsKeysAreOptionalAndChecked) {
  // absent: no spool lag, no delay (table A)
  const TableConfig a = parseTableConfig(tableAText(), "t.yaml");
  EXPECT_EQ(a.params.valve_tau, 0.0);
  EXPECT_EQ(a.params.valve_delay, 0.0);
  const TableConfig b = parseTableConfig(tableAText() + "valve_tau: 5.0e-3\nvalve_delay: 2.0e-3\n", "t.yaml");
  EXPECT_EQ(b.params.valve_tau, 5e-3);
  EXPECT_EQ(b.params.valve_delay, 2e-3);
  const TableConfig back = parseTableConfig(tableConfigToYaml(b), "roundtrip");
  EXPECT_EQ(back.params.valve_tau, 5e-3);
  EXPECT_EQ(back.params.valve_delay, 2e-3);
  for (const char* key : {"valve_tau", "valve_delay"}) {
    const InputError e = expectError([&] { parseTableConfig(tableAText() + key + ": -1.0e-3\n", "t.yaml"); });
    EXPECT_EQ(e.key(), key) << e.what();
    EXPECT_GT(e.line(), 15);
    EXPECT_NE(std::string(e.what()).find("non-negative"), std::string::npos) << e.what();
  }
}
