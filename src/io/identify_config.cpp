#include "shaketraj/io/identify_config.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "io/config_blocks.hpp"
#include "io/csv_text.hpp"
#include "io/measured_block.hpp"
#include "io/record_config.hpp"
#include "io/yaml_node.hpp"
#include "shaketraj/control/drive_signal.hpp"
#include "shaketraj/io/drive_file.hpp"
#include "shaketraj/models/table_model.hpp"

namespace shaketraj {

const char* toString(MeasuredColumn c) {
  switch (c) {
    case MeasuredColumn::t:
      return "t";
    case MeasuredColumn::u:
      return "u";
    case MeasuredColumn::x:
      return "x";
    case MeasuredColumn::a:
      return "a";
    case MeasuredColumn::dP:
      return "dP";
  }
  return "?";
}

namespace {

using detail::ConfigNode;

std::optional<MeasuredColumn> columnFromKey(const std::string& k) {
  for (int i = 0; i < kMeasuredColumnCount; ++i)
    if (k == toString(static_cast<MeasuredColumn>(i))) return static_cast<MeasuredColumn>(i);
  return std::nullopt;
}

std::vector<std::string> mapKeys(const ConfigNode& n) {
  std::vector<std::string> keys;
  for (auto it = n.raw().begin(); it != n.raw().end(); ++it) keys.push_back(it->first.Scalar());
  return keys;
}

void expandUnknown(const ConfigNode& item, const TableParams& table, std::vector<FitUnknown>& out) {
  const std::string k = item.asString();
  std::vector<FitUnknown> add;
  if (k == "initial_state") {
    for (int i = 0; i < 4; ++i) add.push_back(FitUnknown::initialState(i));
  } else if (const auto q = fitUnknownFromString(k)) {
    add.push_back(*q);
  } else if (const auto m = fitUnknownFromString(k + ".mass"); m && m->kind == FitUnknown::Kind::SpecimenParameter) {
    for (int a = 0; a < kSpecimenParameterCount; ++a)  // mode<i>: its mass, frequency and damping
      add.push_back(FitUnknown::specimen(m->mode, static_cast<SpecimenParameter>(a)));
  } else {
    item.fail("unknown parameter '" + k +
              "'; expected any of Mt, Kl, Cd, kappa, Rtr, valve_tau, x_init, v_init, dP_init, sP_init, "
              "initial_state, and for a specimen mode<i>.mass, mode<i>.frequency, mode<i>.damping or mode<i> (all "
              "three), i from 1");
  }
  for (const FitUnknown& q : add)
    if (q.kind == FitUnknown::Kind::SpecimenParameter && q.mode >= table.specimen.size())
      item.fail("'" + nameOf(q) + "': the job's specimen has " + std::to_string(table.specimen.size()) +
                " mode(s) (the `specimen:` block gives the modes and their starting values)");
  for (const FitUnknown& q : add) {
    for (const FitUnknown& p : out)
      if (nameOf(p) == nameOf(q)) item.fail(std::string("'").append(nameOf(q)).append("' is listed twice"));
    out.push_back(q);
  }
}

FitUnknown* findUnknown(std::vector<FitUnknown>& list, const std::string& name) {
  for (FitUnknown& q : list)
    if (nameOf(q) == name) return &q;
  return nullptr;
}

void parseFit(const ConfigNode& n, IdentificationOptions& o) {
  n.requireMapWithKeys({"max_iterations", "max_step", "step_tolerance", "cost_tolerance", "gradient_tolerance",
                        "max_relative_std_error", "max_correlation", "rank_tolerance", "default_bound_factor",
                        "valve_tau_start", "max_residual_autocorrelation", "chi2_tolerance"});
  auto positive = [&](const char* key, double& into) {
    if (!n.has(key)) return;
    const ConfigNode c = n.child(key);
    const double v = c.asNumber();
    if (!(v > 0.0)) c.fail("must be positive, got " + c.asString());
    into = v;
  };
  if (n.has("max_iterations")) {
    const ConfigNode c = n.child("max_iterations");
    o.max_iterations = c.asInt();
    if (o.max_iterations < 1) c.fail("must be at least 1");
  }
  positive("max_step", o.max_step);
  positive("step_tolerance", o.step_tolerance);
  positive("cost_tolerance", o.cost_tolerance);
  positive("chi2_tolerance", o.chi2_tolerance);
  positive("gradient_tolerance", o.gradient_tolerance);
  positive("max_relative_std_error", o.max_relative_std_error);
  positive("rank_tolerance", o.rank_tolerance);
  positive("valve_tau_start", o.valve_tau_start);
  positive("default_bound_factor", o.default_bound_factor);
  if (n.has("default_bound_factor") && !(o.default_bound_factor > 1.0))
    n.child("default_bound_factor").fail("must be above 1");
  positive("max_residual_autocorrelation", o.max_residual_autocorrelation);
  if (n.has("max_correlation")) {
    const ConfigNode c = n.child("max_correlation");
    o.max_correlation = c.asNumber();
    if (!(o.max_correlation > 0.0 && o.max_correlation <= 1.0)) c.fail("must be in (0, 1]");
  }
}

// The start and bounds the fit will use, checked here so that a bad job is a bad-input
// error naming its key (identifyTable would otherwise refuse it as an invalid argument).
void checkStartsAndBounds(const ConfigNode& root, const TableParams& table, const std::vector<FitUnknown>& unknowns,
                          const IdentificationOptions& options) {
  for (const FitUnknown& q : unknowns) {
    const std::string name = nameOf(q);
    auto where = [&](const char* block) {
      return root.has(block) && root.child(block).has(name) ? root.child(block).child(name) : root.child("estimate");
    };
    const FitRange r = fitRange(table, q, options);
    if (!r.problem.empty()) where(r.problem_in_bounds ? "bounds" : "initial").fail(r.problem);
  }
}

}  // namespace

namespace detail {

bool parseEstimation(const ConfigNode& root, const TableParams& table, std::vector<FitUnknown>& unknowns,
                     IdentificationOptions& options) {
  // weights first: a weighted dP must be measured
  bool weights_dP = false;
  if (root.has("weights")) {
    const ConfigNode w = root.child("weights");
    w.requireMapWithKeys({"x", "a", "dP"});
    for (int i = 0; i < kTrialChannelCount; ++i) {
      const char* k = toString(static_cast<TrialChannel>(i));
      if (!w.has(k)) continue;
      const double v = w.number(k);
      if (!(v >= 0.0)) w.child(k).fail("must be >= 0");
      options.weights[static_cast<std::size_t>(i)] = v;
      if (i == static_cast<int>(TrialChannel::dP) && v > 0.0) weights_dP = true;
    }
    if (std::all_of(options.weights.begin(), options.weights.end(), [](double v) { return v == 0.0; }))
      w.fail("at least one channel needs a positive weight");
  }
  const ConfigNode e = root.child("estimate");
  if (e.isScalar()) {
    expandUnknown(e, table, unknowns);
  } else {
    if (!e.isSequence() || e.size() == 0) e.fail("expected a list of parameters to estimate");
    for (std::size_t i = 0; i < e.size(); ++i) expandUnknown(e.at(i), table, unknowns);
  }
  if (root.has("initial")) {
    const ConfigNode n = root.child("initial");
    if (!n.isMap()) n.fail("expected a mapping of starting values, e.g. {valve_tau: 2.0e-3}");
    for (const std::string& k : mapKeys(n)) {
      FitUnknown* q = findUnknown(unknowns, k);
      if (!q) n.child(k).fail("'" + k + "' is not in `estimate`");
      q->initial = n.number(k);
    }
  }
  if (root.has("bounds")) {
    const ConfigNode n = root.child("bounds");
    if (!n.isMap()) n.fail("expected a mapping of [lower, upper] per parameter, e.g. {Kl: [1.0e-12, 1.0e-9]}");
    for (const std::string& k : mapKeys(n)) {
      const ConfigNode b = n.child(k);
      FitUnknown* q = findUnknown(unknowns, k);
      if (!q) b.fail("'" + k + "' is not in `estimate`");
      const std::vector<double> v = b.asNumbers();
      if (v.size() != 2) b.fail("expected [lower, upper]");
      q->lower = v[0];
      q->upper = v[1];
    }
  }
  if (root.has("fit")) parseFit(root.child("fit"), options);
  checkStartsAndBounds(root, table, unknowns, options);
  return weights_dP;
}

}  // namespace detail

namespace {

IdentifyConfig identifyFromRoot(const ConfigNode& root) {
  root.requireMapWithKeys(
      {"table", "specimen", "measured", "drive", "estimate", "initial", "bounds", "weights", "fit", "output"});
  IdentifyConfig c;
  c.source = root.file();
  c.table = detail::parseTableBlock(root.child("table"));
  const auto specimen = detail::readJobSpecimen(root, c.table);
  if (specimen && !specimenModesCompiled(c.table.params.specimen.size()))
    root.child("specimen").fail(specimenModesMessage(c.table.params.specimen.size()));
  const bool weights_dP = detail::parseEstimation(root, c.table.params, c.unknowns, c.options);
  if (specimen)
    detail::checkSpecimenResolved(*specimen, c.options.max_step, c.options.steps_per_mode_period, "fit.max_step");
  c.measured = detail::parseMeasuredBlock(root.child("measured"), weights_dP, c.options.command_hold);
  if (root.has("drive")) {
    c.drive = detail::resolveAgainstConfig(root.string("drive"), root.file());
    c.measured.required[static_cast<std::size_t>(MeasuredColumn::u)] = false;
  }
  c.output_directory = detail::parseOutputBlock(root.child("output"));
  return c;
}

// --- the CSV reader

std::string columnLabel(const MeasuredSpec& spec, MeasuredColumn c) {
  const std::string& name = spec.columns[static_cast<std::size_t>(c)];
  return name == toString(c) ? "column '" + name + "'" : "column '" + name + "' (" + std::string(toString(c)) + ")";
}

}  // namespace

namespace detail {

MeasuredSpec parseMeasuredBlock(const ConfigNode& n, bool dP_required, CommandHold& hold) {
  n.requireMapWithKeys({"path", "columns", "scale", "command_hold"});
  MeasuredSpec m;
  m.path = detail::resolveAgainstConfig(n.string("path"), n.file());
  if (n.has("columns")) {
    const ConfigNode c = n.child("columns");
    c.requireMapWithKeys({"t", "u", "x", "a", "dP"});
    for (const std::string& k : mapKeys(c)) {
      const auto col = columnFromKey(k);
      const std::string name = c.string(k);
      if (name.empty()) c.child(k).fail("must name a column");
      m.columns[static_cast<std::size_t>(*col)] = name;
      if (*col == MeasuredColumn::dP) m.required[static_cast<std::size_t>(MeasuredColumn::dP)] = true;
    }
  }
  if (n.has("scale")) {
    const ConfigNode s = n.child("scale");
    if (s.isScalar()) {
      const double v = s.asNumber();
      if (!(v != 0.0)) s.fail("must be a non-zero factor (metres of spool per recorded unit)");
      m.scale[static_cast<std::size_t>(MeasuredColumn::u)] = v;
    } else {
      s.requireMapWithKeys({"t", "u", "x", "a", "dP"});
      for (const std::string& k : mapKeys(s)) {
        const double v = s.number(k);
        if (!(v != 0.0)) s.child(k).fail("must be a non-zero factor to SI units");
        m.scale[static_cast<std::size_t>(*columnFromKey(k))] = v;
      }
      if (s.has("t") && !(m.scale[0] > 0.0)) s.child("t").fail("must be a positive factor to seconds");
    }
  }
  if (dP_required) m.required[static_cast<std::size_t>(MeasuredColumn::dP)] = true;
  if (n.has("command_hold")) {
    const ConfigNode h = n.child("command_hold");
    const std::string v = h.asString();
    if (v == "zero_order")
      hold = CommandHold::ZeroOrder;
    else if (v == "linear")
      hold = CommandHold::Linear;
    else
      h.fail("expected zero_order or linear, got '" + v + "'");
  }
  return m;
}

}  // namespace detail

IdentifyConfig loadIdentifyConfig(const std::string& path) { return identifyFromRoot(ConfigNode::loadFile(path)); }

IdentifyConfig parseIdentifyConfig(const std::string& yaml_text, const std::string& origin) {
  return identifyFromRoot(ConfigNode::loadText(yaml_text, origin));
}

MeasuredTrial parseMeasuredCsv(const std::string& text, const MeasuredSpec& spec, const DriveSignal* drive,
                               const std::string& drive_origin) {
  const std::string& file = spec.path;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  std::vector<std::string> header;
  int header_line = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string t = detail::trimCsvField(line);
    if (t.empty() || t[0] == '#') continue;
    header = detail::splitCsvLine(t);
    header_line = line_no;
    break;
  }
  if (header.empty()) throw InputError(file, 0, "", "no header row (expected column names such as t,u,x,a,dP)");
  std::array<int, kMeasuredColumnCount> index{};
  index.fill(-1);
  for (int c = 0; c < kMeasuredColumnCount; ++c) {
    const auto col = static_cast<MeasuredColumn>(c);
    const std::string& name = spec.columns[static_cast<std::size_t>(c)];
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) {
        if (index[static_cast<std::size_t>(c)] >= 0)
          throw InputError(file, header_line, "", "column '" + name + "' appears twice in the header");
        index[static_cast<std::size_t>(c)] = static_cast<int>(i);
      }
    const bool needed = spec.required[static_cast<std::size_t>(c)] && !(col == MeasuredColumn::u && drive);
    if (needed && index[static_cast<std::size_t>(c)] < 0) {
      std::string have;
      for (const std::string& h : header) have += (have.empty() ? "" : ", ") + h;
      throw InputError(file, header_line, "",
                       "missing " + columnLabel(spec, col) + " (the header has: " + have +
                           "; name other columns with measured.columns)");
    }
  }
  if (drive) index[static_cast<std::size_t>(MeasuredColumn::u)] = -1;
  std::array<std::vector<double>, kMeasuredColumnCount> v;
  std::vector<int> lines;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string t = detail::trimCsvField(line);
    if (t.empty() || t[0] == '#') continue;
    const std::vector<std::string> f = detail::splitCsvLine(t);
    if (f.size() != header.size())
      throw InputError(
          file, line_no, "",
          "expected " + std::to_string(header.size()) + " fields as in the header, got " + std::to_string(f.size()));
    for (int c = 0; c < kMeasuredColumnCount; ++c) {
      const int i = index[static_cast<std::size_t>(c)];
      if (i < 0) continue;
      const std::string& s = f[static_cast<std::size_t>(i)];
      double x = 0.0;
      if (!detail::parseFiniteField(s, x))
        throw InputError(file, line_no, "",
                         columnLabel(spec, static_cast<MeasuredColumn>(c)) + ": '" + s + "' is not a finite number");
      v[static_cast<std::size_t>(c)].push_back(x * spec.scale[static_cast<std::size_t>(c)]);
    }
    lines.push_back(line_no);
  }
  const std::vector<double>& t = v[static_cast<std::size_t>(MeasuredColumn::t)];
  if (t.size() < 2) throw InputError(file, line_no, "", "needs at least two samples");
  const double dt = (t.back() - t.front()) / static_cast<double>(t.size() - 1);
  if (!(dt > 0.0)) throw InputError(file, lines.back(), "", "column 't': the time does not increase");
  for (std::size_t k = 1; k < t.size(); ++k) {
    const double step = t[k] - t[k - 1];
    if (std::abs(step - dt) > spec.time_step_tolerance * dt) {
      char b[256];
      std::snprintf(b, sizeof b,
                    "column 't': the time step %.9g s differs from the mean step %.9g s (a non-uniform time base: "
                    "resample the trial uniformly)",
                    step, dt);
      throw InputError(file, lines[k], "", b);
    }
  }
  MeasuredTrial trial;
  trial.t0 = t.front();
  trial.dt = dt;
  if (drive) {
    char b[320];
    const double ddt = drive->dt();
    if (std::abs(ddt - dt) > spec.time_step_tolerance * dt || std::abs(drive->t0 - trial.t0) > 0.5 * dt ||
        drive->size() != t.size()) {
      std::snprintf(b, sizeof b,
                    "the time base (%zu samples from %.9g s at %.9g s) differs from the drive %s's (%zu samples "
                    "from %.9g s at %.9g s)",
                    t.size(), trial.t0, dt, drive_origin.c_str(), drive->size(), drive->t0, ddt);
      throw InputError(file, 0, "", b);
    }
    trial.u = drive->u;
  } else {
    trial.u = v[static_cast<std::size_t>(MeasuredColumn::u)];
  }
  trial.channel(TrialChannel::x) = v[static_cast<std::size_t>(MeasuredColumn::x)];
  trial.channel(TrialChannel::a) = v[static_cast<std::size_t>(MeasuredColumn::a)];
  trial.channel(TrialChannel::dP) = v[static_cast<std::size_t>(MeasuredColumn::dP)];
  return trial;
}

MeasuredTrial readMeasuredTrial(const MeasuredSpec& spec, const std::optional<std::string>& drive_sidecar) {
  std::ifstream in(spec.path, std::ios::binary);
  if (!in) throw InputError(spec.path, 0, "", "cannot open the measured trial");
  std::stringstream s;
  s << in.rdbuf();
  if (drive_sidecar) {
    const DriveSignal d = readDriveFile(*drive_sidecar);
    return parseMeasuredCsv(s.str(), spec, &d, *drive_sidecar);
  }
  return parseMeasuredCsv(s.str(), spec);
}

MeasuredTrial loadMeasuredTrial(const IdentifyConfig& config) {
  return readMeasuredTrial(config.measured, config.drive);
}

std::string measuredTrialCsv(const MeasuredTrial& trial) {
  const bool dP = trial.has(TrialChannel::dP);
  std::string out = dP ? "t,u,x,a,dP\n" : "t,u,x,a\n";
  char b[160];
  for (std::size_t k = 0; k < trial.size(); ++k) {
    const double t = trial.t0 + static_cast<double>(k) * trial.dt;
    const int n = std::snprintf(b, sizeof b, "%.12g,%.12g,%.12g,%.12g", t, trial.u[k],
                                trial.channel(TrialChannel::x)[k], trial.channel(TrialChannel::a)[k]);
    out.append(b, static_cast<std::size_t>(n));
    if (dP) {
      const int m = std::snprintf(b, sizeof b, ",%.12g", trial.channel(TrialChannel::dP)[k]);
      out.append(b, static_cast<std::size_t>(m));
    }
    out.push_back('\n');
  }
  return out;
}

}  // namespace shaketraj
