// Record readers: PEER AT2, CSV, plain text; units, scale, window; every error names file and line.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <vector>

#include "io/record_config.hpp"
#include "shaketraj/io/record.hpp"

using namespace shaketraj;

namespace {

std::string records(const std::string& name) { return std::string(SHAKETRAJ_SOURCE_DIR) + "/data/records/" + name; }

// A PEER NGA-West2 file as PEER lays it out, and a CSV of the same values: four header
// lines (the fourth padded with blanks), values written `.dddddddE-xx` (no leading zero),
// right-aligned in 15-character fields, five to a line, the short last line padded to 75
// characters. Every value is below 0.1 g in magnitude but the one at `peak`, -0.2807955 g.
struct PeerFixture {
  std::string at2, csv;
  std::vector<double> g;  // the values [g]
};

PeerFixture peerWest2Fixture(std::size_t n, std::size_t peak) {
  PeerFixture f;
  std::ostringstream at2, csv, line;
  char head[64];
  std::snprintf(head, sizeof head, "NPTS=%7zu, DT=   .0100 SEC,", n);
  at2 << "PEER NGA STRONG MOTION DATABASE RECORD\n"
      << "Fixture event, 5/19/1940, Fixture station, 180\n"
      << "ACCELERATION TIME SERIES IN UNITS OF G\n"
      << std::left << std::setw(75) << head << "\n";
  csv << "time_s,accel_g\n";
  for (std::size_t i = 0; i < n; ++i) {
    char token[32];
    if (i == peak) {
      std::snprintf(token, sizeof token, "-.2807955E+00");
    } else {
      const unsigned long mantissa = 1000000ul + (i * 7919ul * 104729ul) % 9000000ul;
      std::snprintf(token, sizeof token, "%s.%07luE-%02zu", i % 3 == 1 ? "-" : "", mantissa, 1 + i % 4);
    }
    f.g.push_back(std::strtod(token, nullptr));
    line << std::right << std::setw(15) << token;
    if (i % 5 == 4 || i + 1 == n) {
      at2 << std::left << std::setw(75) << line.str() << "\n";
      line.str("");
    }
    char row[64];
    std::snprintf(row, sizeof row, "%.2f,%.17g\n", 0.01 * static_cast<double>(i), f.g.back());
    csv << row;
  }
  f.at2 = at2.str();
  f.csv = csv.str();
  return f;
}

RecordSpec specFor(const std::string& origin, RecordFormat f) {
  RecordSpec s;
  s.path = origin;
  s.format = f;
  return s;
}

// Runs `parse` and returns the InputError it must raise.
template <class F>
InputError expectInputError(F&& parse) {
  try {
    parse();
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError raised";
  return InputError("", 0, "", "none");
}

const char* kAt2West2 =
    "PEER NGA STRONG MOTION DATABASE RECORD\n"
    "Test event, 1/1/2000, Station, 090\n"
    "ACCELERATION TIME SERIES IN UNITS OF G\n"
    "NPTS=      7, DT=   .0100 SEC,\n"
    "  .1000000E-01  .2000000E-01 -.3000000E-01  .4000000E-01 -.5000000E-01\n"
    "  .6000000E-01 -.7000000E-01\n";

}  // namespace

TEST(RecordAt2, ParsesNgaWest2HeaderAndShortLastLine) {
  const Accelerogram r = parseRecordText(kAt2West2, specFor("w2.AT2", RecordFormat::Auto));
  ASSERT_EQ(r.size(), 7u);
  EXPECT_DOUBLE_EQ(r.dt, 0.01);
  EXPECT_DOUBLE_EQ(r.a[2], -0.03 * kStandardGravity);
  EXPECT_DOUBLE_EQ(r.a[6], -0.07 * kStandardGravity);
  EXPECT_EQ(r.description, "Test event, 1/1/2000, Station, 090");
}

TEST(RecordAt2, ParsesOlderHeaderFormCrlfAndCmUnits) {
  const std::string text =
      "PACIFIC ENGINEERING AND ANALYSIS STRONG-MOTION DATA\r\n"
      "Old event, station\r\n"
      "ACCELERATION TIME HISTORY IN UNITS OF CM/SEC/SEC\r\n"
      "4    0.0200    NPTS, DT\r\n"
      "  1.0 -2.0  3.0\r\n"
      "  4.0\r\n";
  const Accelerogram r = parseRecordText(text, specFor("old.at2", RecordFormat::At2));
  ASSERT_EQ(r.size(), 4u);
  EXPECT_DOUBLE_EQ(r.dt, 0.02);
  EXPECT_DOUBLE_EQ(r.a[1], -0.02);
  EXPECT_DOUBLE_EQ(r.a[3], 0.04);
}

TEST(RecordAt2, ParsesOldestPeerHeaderAndRejectsVelocityFiles) {
  const std::string text =
      "PACIFIC ENGINEERING AND ANALYSIS STRONG-MOTION DATA\n"
      " IMPERIAL VALLEY 05/19/40 0439, EL CENTRO ARRAY #9, 180\n"
      " ACCELERATION TIME HISTORY IN UNITS OF G\n"
      " NPTS=  3, DT= .00500 SEC\n"
      " .1E-01 -.2E-01 .3E-01\n";
  const Accelerogram r = parseRecordText(text, specFor("old.at2", RecordFormat::At2));
  ASSERT_EQ(r.size(), 3u);
  EXPECT_DOUBLE_EQ(r.dt, 0.005);
  EXPECT_DOUBLE_EQ(r.a[1], -0.02 * kStandardGravity);
  std::string vt2 = kAt2West2;
  vt2.replace(vt2.find("ACCELERATION TIME SERIES IN UNITS OF G"), 38, "VELOCITY TIME SERIES IN UNITS OF CM/S");
  const InputError e = expectInputError([&] { parseRecordText(vt2, specFor("v.VT2", RecordFormat::At2)); });
  EXPECT_EQ(e.line(), 3);
}

TEST(RecordAt2, NptsMismatchIsAnErrorAtTheLastLine) {
  std::string text = kAt2West2;
  text.replace(text.find("NPTS=      7"), 12, "NPTS=      8");
  const InputError e = expectInputError([&] { parseRecordText(text, specFor("bad.AT2", RecordFormat::At2)); });
  EXPECT_EQ(e.file(), "bad.AT2");
  EXPECT_EQ(e.line(), 6);
  EXPECT_EQ(e.key(), "NPTS");
}

TEST(RecordAt2, UnitsContradictingHeaderAndUnknownUnitsAreErrors) {
  RecordSpec s = specFor("w2.at2", RecordFormat::At2);
  s.units = AccelUnits::MPerS2;
  EXPECT_EQ(expectInputError([&] { parseRecordText(kAt2West2, s); }).line(), 3);
  std::string text = kAt2West2;
  text.replace(text.find("UNITS OF G"), 10, "UNITS OF FURLONG");
  const InputError e = expectInputError([&] { parseRecordText(text, specFor("u.at2", RecordFormat::At2)); });
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.key(), "units");
}

TEST(RecordAt2, BadTokenNamesItsLine) {
  std::string text = kAt2West2;
  text.replace(text.find("-.7000000E-01"), 13, "-.70000x0E-01");
  EXPECT_EQ(expectInputError([&] { parseRecordText(text, specFor("t.at2", RecordFormat::At2)); }).line(), 6);
}

TEST(RecordAt2, ReadsAPeerWest2FileAndItsCsvTwin) {
  const std::size_t n = 23, peak = 17;
  const PeerFixture f = peerWest2Fixture(n, peak);
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("shaketraj_record_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "fixture.AT2") << f.at2;
  std::ofstream(dir / "fixture.csv") << f.csv;

  RecordSpec s;
  s.path = (dir / "fixture.AT2").string();  // format and units from the file
  const Accelerogram r = readRecord(s);
  ASSERT_EQ(r.size(), n);
  EXPECT_DOUBLE_EQ(r.dt, 0.01);
  EXPECT_NEAR(r.endTime(), 0.22, 1e-12);
  EXPECT_EQ(r.description, "Fixture event, 5/19/1940, Fixture station, 180");
  std::size_t imax = 0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    ASSERT_DOUBLE_EQ(r.a[i], f.g[i] * kStandardGravity) << i;
    if (std::abs(r.a[i]) > std::abs(r.a[imax])) imax = i;
  }
  EXPECT_EQ(imax, peak);
  EXPECT_DOUBLE_EQ(r.a[imax], -0.2807955 * kStandardGravity);

  // The CSV of the same values gives the same record.
  RecordSpec c;
  c.path = (dir / "fixture.csv").string();
  const Accelerogram rc = readRecord(c);
  ASSERT_EQ(rc.size(), r.size());
  EXPECT_NEAR(rc.dt, r.dt, 1e-15);
  for (std::size_t i = 0; i < r.size(); ++i) ASSERT_NEAR(rc.a[i], r.a[i], 1e-15 * kStandardGravity) << i;
  std::filesystem::remove_all(dir);
}

TEST(RecordCsv, ReadsElCentroMatchingItsReadme) {
  RecordSpec s;
  s.path = records("elcentro_1940_ns.csv");  // units from the header name accel_g
  const Accelerogram r = readRecord(s);
  ASSERT_EQ(r.size(), 2688u);
  EXPECT_DOUBLE_EQ(r.dt, 0.02);
  EXPECT_NEAR(r.endTime(), 53.74, 1e-9);
  std::size_t imax = 0;
  for (std::size_t i = 0; i < r.size(); ++i)
    if (std::abs(r.a[i]) > std::abs(r.a[imax])) imax = i;
  EXPECT_EQ(imax, 106u);
  EXPECT_NEAR(r.t0 + r.dt * static_cast<double>(imax), 2.12, 1e-12);
  EXPECT_DOUBLE_EQ(r.a[imax], 0.34873739 * kStandardGravity);

  // The published two-column text gives the same record.
  RecordSpec t;
  t.path = records("elcentro_NS_full.dat");
  t.units = AccelUnits::G;
  const Accelerogram rt = readRecord(t);
  ASSERT_EQ(rt.size(), r.size());
  EXPECT_NEAR(rt.dt, r.dt, 1e-15);
  for (std::size_t i = 0; i < r.size(); ++i) ASSERT_NEAR(rt.a[i], r.a[i], 1e-15 * kStandardGravity) << i;
}

TEST(RecordCsv, UnitsFromHeaderOrSpec) {
  const Accelerogram cm =
      parseRecordText("\"t\",\"acc [cm/s^2]\"\r\n0,100\r\n0.5,-200\r\n1.0,50\r\n", specFor("c.csv", RecordFormat::Csv));
  EXPECT_DOUBLE_EQ(cm.dt, 0.5);
  EXPECT_DOUBLE_EQ(cm.a[1], -2.0);
  RecordSpec s = specFor("m.csv", RecordFormat::Csv);
  s.units = AccelUnits::MPerS2;
  const Accelerogram m = parseRecordText("time,accel\n1.0,1\n1.1,2\n1.2,3\n", s);
  EXPECT_DOUBLE_EQ(m.a[2], 3.0);
  EXPECT_DOUBLE_EQ(m.t0, 1.0);
  EXPECT_NEAR(m.dt, 0.1, 1e-15);
}

TEST(RecordCsv, UnitNamesInTheAccelerationColumnHeader) {
  const struct {
    const char* header;
    double factor;  // m/s^2 per unit
  } cases[] = {
      {"accel_g", kStandardGravity}, {"accel_m_s2", 1.0}, {"accel_cm_s2", 0.01},    {"acc [g]", kStandardGravity},
      {"acc [cm/s^2]", 0.01},        {"a (m/s2)", 1.0},   {"a [m/s\xc2\xb2]", 1.0}, {"accel (gal)", 0.01},
      {"a [m / s^2]", 1.0},          {"accel_mps2", 1.0}, {"acc [cm s^-2]", 0.01},  {"ACCEL_G", kStandardGravity},
  };
  for (const auto& c : cases) {
    const std::string text = std::string("time_s,") + c.header + "\n0,2\n0.01,1\n";
    const Accelerogram r = parseRecordText(text, specFor("u.csv", RecordFormat::Csv));
    EXPECT_DOUBLE_EQ(r.a[0], 2.0 * c.factor) << c.header;
  }
  // A name that says nothing, or something else, is an error at the header.
  for (const char* header : {"accel", "accel_mm_s2", "acc [furlong]"}) {
    const InputError e = expectInputError(
        [&] { parseRecordText(std::string("t,") + header + "\n0,1\n0.1,2\n", specFor("u.csv", RecordFormat::Csv)); });
    EXPECT_EQ(e.key(), "units") << header;
    EXPECT_EQ(e.line(), 1) << header;
  }
}

TEST(RecordUnits, APgaOutsideTheUsualRangeWarns) {
  Accelerogram r;
  r.source = "cm_as_g.csv";
  r.dt = 0.01;
  r.a = {0.0, 302.0 * kStandardGravity, -10.0};  // cm/s^2 values read as g
  const std::string high = recordUnitsWarning(r);
  EXPECT_NE(high.find("cm_as_g.csv: PGA 302 g"), std::string::npos) << high;
  EXPECT_NE(high.find("above 5 g"), std::string::npos) << high;
  EXPECT_NE(high.find("units"), std::string::npos) << high;
  r.a = {0.0, 0.3 * kStandardGravity};
  EXPECT_EQ(recordUnitsWarning(r), "");
  r.a = {0.0, 5.0 * kStandardGravity};  // at the bound: no warning
  EXPECT_EQ(recordUnitsWarning(r), "");
  r.a = {0.0, 3e-3 * 0.01};  // a record in g read as cm/s^2
  const std::string low = recordUnitsWarning(r);
  EXPECT_NE(low.find("below 0.0001 g"), std::string::npos) << low;
  RecordPlausibility loose;
  loose.min_pga_g = 1e-7;
  EXPECT_EQ(recordUnitsWarning(r, loose), "");
}

TEST(RecordCsv, EachBadInputIsAnErrorWithFileAndLine) {
  const RecordSpec s = specFor("bad.csv", RecordFormat::Csv);
  struct Case {
    const char* text;
    int line;
    const char* what;
  };
  const Case cases[] = {
      {"time_s,accel_g\n0,0.1\n0.02,0.2\n0.01,0.3\n", 4, "non-monotonic time"},
      {"time_s,accel_g\n0,0.1\n0.02,0.2\n0.06,0.3\n0.08,0.1\n", 4, "non-uniform time"},
      {"time_s,accel_g\n0,0.1\n0.02,nan\n0.04,0.3\n", 3, "NaN"},
      {"time_s,accel_g\n0,0.1\n0.02,inf\n0.04,0.3\n", 3, "inf"},
      {"time_s,accel_g\n0,0.1\n0.02,0.2,7\n0.04,0.3\n", 3, "wrong column count"},
      {"time_s,accel\n0,0.1\n0.02,0.2\n", 1, "unknown units"},
      {"time_s,accel_furlong\n0,0.1\n0.02,0.2\n", 1, "unknown units in header"},
      {"0,0.1\n0.02,0.2\n", 1, "no header"},
      {"time_s,accel_g\n", 1, "no samples"},
      {"time_s,accel_g\n0,0.1x\n0.02,0.2\n", 2, "bad number"},
  };
  for (const Case& c : cases) {
    const InputError e = expectInputError([&] { parseRecordText(c.text, s); });
    EXPECT_EQ(e.file(), "bad.csv") << c.what;
    EXPECT_EQ(e.line(), c.line) << c.what << ": " << e.what();
  }
  const InputError empty = expectInputError([&] { parseRecordText("", s); });
  EXPECT_NE(std::string(empty.what()).find("empty"), std::string::npos);
}

TEST(RecordColumn, OneColumnNeedsDtAndUnits) {
  RecordSpec s = specFor("a.txt", RecordFormat::Column);
  EXPECT_EQ(expectInputError([&] { parseRecordText("0.1\n0.2\n", s); }).key(), "units");
  s.units = AccelUnits::G;
  EXPECT_EQ(expectInputError([&] { parseRecordText("0.1\n0.2\n", s); }).key(), "dt");
  s.dt = 0.005;
  const Accelerogram r = parseRecordText("# comment\n0.1\n\n0.2\n-0.3\n", s);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_DOUBLE_EQ(r.dt, 0.005);
  EXPECT_DOUBLE_EQ(r.a[2], -0.3 * kStandardGravity);
  EXPECT_EQ(expectInputError([&] { parseRecordText("0.1\n0.2 0.3\n", s); }).line(), 2);
  EXPECT_EQ(expectInputError([&] { parseRecordText("0.1\n-inf\n", s); }).line(), 2);
}

// A sample finite as written can overflow on the way to m/s^2 (found by fuzz_record).
TEST(RecordColumn, ASampleThatOverflowsInTheConversionIsAnError) {
  RecordSpec s = specFor("big.txt", RecordFormat::Column);
  s.units = AccelUnits::G;
  s.dt = 0.01;
  const InputError e = expectInputError([&] { parseRecordText("0.1\n0.21e308\n-0.3\n", s); });
  EXPECT_EQ(e.file(), "big.txt");
  EXPECT_NE(std::string(e.what()).find("sample 1 (t = 0.01 s) overflows"), std::string::npos) << e.what();
  s.units = AccelUnits::MPerS2;
  s.scale = 1e300;
  EXPECT_NE(std::string(expectInputError([&] { parseRecordText("0.1\n1e10\n", s); }).what()).find("overflows"),
            std::string::npos);
}

TEST(RecordWindowAndScale, KeepsTheWindowAndScales) {
  RecordSpec s = specFor("w.csv", RecordFormat::Csv);
  s.scale = 2.0;
  s.window = std::array<double, 2>{0.1, 0.3};
  const Accelerogram r = parseRecordText("t,a_m/s^2\n0,1\n0.1,2\n0.2,3\n0.3,4\n0.4,5\n", s);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_NEAR(r.t0, 0.1, 1e-15);
  EXPECT_DOUBLE_EQ(r.a[0], 4.0);
  EXPECT_DOUBLE_EQ(r.a[2], 8.0);
  s.window = std::array<double, 2>{0.2, 0.9};
  EXPECT_EQ(expectInputError([&] { parseRecordText("t,a_g\n0,1\n0.1,2\n0.2,3\n", s); }).key(), "window");
}

TEST(RecordConfig, ParsesTheRecordBlockStrictly) {
  const detail::ConfigNode root = detail::ConfigNode::loadText(
      "record: {path: rec/el.csv, format: csv, units: g, scale: 3.0, window: [0, 10], dt: 0.02}\n",
      "/cfg/dir/solve.yaml");
  const RecordSpec s = detail::parseRecordSpec(root.child("record"));
  EXPECT_EQ(s.path, "/cfg/dir/rec/el.csv");
  EXPECT_EQ(s.format, RecordFormat::Csv);
  EXPECT_EQ(s.units, AccelUnits::G);
  EXPECT_DOUBLE_EQ(s.scale, 3.0);
  ASSERT_TRUE(s.window.has_value());
  EXPECT_DOUBLE_EQ((*s.window)[1], 10.0);
  EXPECT_DOUBLE_EQ(*s.dt, 0.02);

  const auto bad = [](const std::string& yaml) {
    return expectInputError(
        [&] { detail::parseRecordSpec(detail::ConfigNode::loadText(yaml, "c.yaml").child("record")); });
  };
  const InputError unknown_key = bad("record:\n  path: a.csv\n  unit: g\n");
  EXPECT_EQ(unknown_key.key(), "record.unit");
  EXPECT_EQ(unknown_key.line(), 3);
  EXPECT_EQ(bad("record:\n  path: a.csv\n  units: furlong\n").key(), "record.units");
  EXPECT_EQ(bad("record:\n  path: a.csv\n  format: wav\n").key(), "record.format");
  EXPECT_EQ(bad("record:\n  path: a.csv\n  window: [5, 1]\n").key(), "record.window");
  EXPECT_EQ(bad("record:\n  format: csv\n").key(), "record.path");
}
