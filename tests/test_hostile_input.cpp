// Hostile input (issue 7): truncated and binary files, absurd headers, negative steps,
// typos. Each is rejected with an InputError that names the problem; nothing crashes,
// hangs or allocates without bound.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "shaketraj/io/prepare_config.hpp"
#include "shaketraj/io/record.hpp"
#include "shaketraj/io/solve_config.hpp"
#include "shaketraj/io/table_config.hpp"

using namespace shaketraj;

namespace {

RecordSpec specFor(const std::string& origin, RecordFormat f) {
  RecordSpec s;
  s.path = origin;
  s.format = f;
  return s;
}

template <class F>
std::string errorOf(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError raised";
  return {};
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

const std::string kAt2Head =
    "PEER NGA STRONG MOTION DATABASE RECORD\n"
    "Test event, 1/1/2000, Station, 090\n"
    "ACCELERATION TIME SERIES IN UNITS OF G\n";

}  // namespace

TEST(HostileInput, At2WithAHugeNptsAndThreeValuesIsRejectedWithoutAllocatingIt) {
  const std::string text = kAt2Head + "NPTS= 100000000, DT=   .0100 SEC,\n  .1E-01  .2E-01 -.3E-01\n";
  const std::string e = errorOf([&] { parseRecordText(text, specFor("huge.at2", RecordFormat::At2)); });
  EXPECT_TRUE(contains(e, "huge.at2")) << e;
  EXPECT_TRUE(contains(e, "NPTS") || contains(e, "100000000")) << e;
  // 10^12 points would be 8 TB: the reader must not try to reserve them (fuzz_record
  // found this one: std::bad_alloc in Release, an ASan abort in the fuzzer).
  const std::string e12 = errorOf([&] {
    parseRecordText(kAt2Head + "NPTS= 999999999999, DT=   .0100 SEC,\n  .1E-01  .2E-01 -.3E-01\n",
                    specFor("huge12.at2", RecordFormat::At2));
  });
  EXPECT_TRUE(contains(e12, "huge12.at2")) << e12;
  EXPECT_TRUE(contains(e12, "999999999999 points but the file holds 3")) << e12;
}

TEST(HostileInput, At2WithNegativeOrZeroDtIsRejected) {
  for (const char* dt : {"-.0100", "0.0"}) {
    const std::string text = kAt2Head + "NPTS=      3, DT=   " + dt + " SEC,\n  .1E-01  .2E-01 -.3E-01\n";
    const std::string e = errorOf([&] { parseRecordText(text, specFor("neg.at2", RecordFormat::At2)); });
    EXPECT_TRUE(contains(e, "neg.at2:4")) << dt << ": " << e;
  }
  // Not a number at all: the header line is not recognised.
  const std::string text = kAt2Head + "NPTS=      3, DT=   nan SEC,\n  .1E-01  .2E-01 -.3E-01\n";
  const std::string e = errorOf([&] { parseRecordText(text, specFor("nan.at2", RecordFormat::At2)); });
  EXPECT_TRUE(contains(e, "nan.at2") && contains(e, "DT=")) << e;
}

TEST(HostileInput, CsvWithDecreasingTimeOrNegativeDtIsRejected) {
  const std::string e = errorOf(
      [&] { parseRecordText("time_s,accel_g\n0,0.1\n-0.01,0.2\n-0.02,0.3\n", specFor("neg.csv", RecordFormat::Csv)); });
  EXPECT_TRUE(contains(e, "neg.csv:3")) << e;
  RecordSpec col = specFor("neg.txt", RecordFormat::Column);
  col.units = AccelUnits::G;
  col.dt = -0.01;
  EXPECT_FALSE(errorOf([&] { parseRecordText("0.1\n0.2\n", col); }).empty());
}

TEST(HostileInput, TruncatedFilesAreRejected) {
  // An AT2 cut inside its header, and one cut in the middle of its data.
  EXPECT_FALSE(
      errorOf([&] { parseRecordText(kAt2Head.substr(0, 50), specFor("cut.at2", RecordFormat::At2)); }).empty());
  const std::string cut = kAt2Head + "NPTS=      7, DT=   .0100 SEC,\n  .1E-01  .2E-01 -.3";
  const std::string e = errorOf([&] { parseRecordText(cut, specFor("cut.at2", RecordFormat::At2)); });
  EXPECT_TRUE(contains(e, "cut.at2")) << e;
  // A CSV cut in the middle of a row.
  const std::string ec =
      errorOf([&] { parseRecordText("time_s,accel_g\n0,0.1\n0.01,0.2\n0.0", specFor("cut.csv", RecordFormat::Csv)); });
  EXPECT_TRUE(contains(ec, "cut.csv:4")) << ec;
}

TEST(HostileInput, BinaryFilesAreRejected) {
  std::string bin;
  for (int i = 0; i < 4096; ++i) bin.push_back(static_cast<char>((i * 131 + 7) % 256));
  for (RecordFormat f : {RecordFormat::Csv, RecordFormat::At2, RecordFormat::Column, RecordFormat::Auto}) {
    RecordSpec s = specFor("blob.bin", f);
    s.units = AccelUnits::G;
    s.dt = 0.01;
    EXPECT_FALSE(errorOf([&] { parseRecordText(bin, s); }).empty());
  }
  std::string with_nul = "time_s,accel_g\n0,0.1\n0.01,";
  with_nul.push_back('\0');
  with_nul += "0.2\n";
  EXPECT_FALSE(errorOf([&] { parseRecordText(with_nul, specFor("nul.csv", RecordFormat::Csv)); }).empty());
  EXPECT_FALSE(errorOf([&] { parseTableConfig(bin, "blob.yaml"); }).empty());
  EXPECT_FALSE(errorOf([&] { parseSolveConfig(bin, "blob.yaml"); }).empty());
}

TEST(HostileInput, RecordLongerThanTheWindowKeepsOnlyTheWindow) {
  RecordSpec s = specFor("long.csv", RecordFormat::Csv);
  s.window = std::array<double, 2>{0.02, 0.04};
  std::string text = "time_s,accel_g\n";
  for (int i = 0; i < 1000; ++i) text += std::to_string(0.01 * i) + "," + std::to_string(0.001 * i) + "\n";
  const Accelerogram r = parseRecordText(text, s);
  EXPECT_EQ(r.size(), 3u);
  EXPECT_NEAR(r.t0, 0.02, 1e-12);
}

TEST(HostileInput, ConfigTyposNameTheKey) {
  const std::string e1 = errorOf([&] { parsePrepareConfig("prepare: {q_p: 0.1, qv: 0.3}\n", "p.yaml"); });
  EXPECT_TRUE(contains(e1, "p.yaml:1: 'prepare.qv': unknown key")) << e1;
  const std::string e2 = errorOf([&] { parseTableConfig("Mt: 1500\nAp: 0.01\nkapa: 1.0e9\n", "t.yaml"); });
  EXPECT_TRUE(contains(e2, "t.yaml:3: 'kapa': unknown key")) << e2;
  const std::string e3 = errorOf([&] { parseSolveConfig("tabel: data/table_a.yaml\n", "s.yaml"); });
  EXPECT_TRUE(contains(e3, "s.yaml:1: 'tabel': unknown key")) << e3;
}

TEST(HostileInput, MalformedYamlNamesTheLine) {
  const std::string e = errorOf([&] { parseSolveConfig("table: [unclosed\nrecord: {path: x}\n", "bad.yaml"); });
  EXPECT_TRUE(contains(e, "bad.yaml")) << e;
  const std::string d = errorOf([&] { parseSolveConfig("table: a\ntable: b\n", "dup.yaml"); });
  EXPECT_TRUE(contains(d, "dup.yaml:2: 'table': duplicate key (first given on line 1)")) << d;
}

TEST(HostileInput, NonScalarKeysAreInputErrors) {
  // Found by fuzz_config: a mapping used as a key made yaml-cpp throw past the loaders.
  const std::string e = errorOf([&] { parsePrepareConfig("record: {path: r.csv, ? [a, b] : 1}\n", "k.yaml"); });
  EXPECT_TRUE(contains(e, "k.yaml:1: 'record': a key must be plain text")) << e;
  EXPECT_FALSE(errorOf([&] { parseTableConfig("? {Mt: 1}\n: 2\n", "k2.yaml"); }).empty());
}

TEST(HostileInput, ASpecimenThatOverflowsTheRiccatiEquationIsAnInputError) {
  // Found by fuzz_config: the terminal weight of a 3e166 kg mode hung in the ARE's balancing.
  const std::string e = errorOf([&] {
    parseSolveConfig("table: " + std::string(SHAKETRAJ_SOURCE_DIR) +
                         "/data/table_a.yaml\nspecimen: {modes: [{mass: 3.2e166, frequency: 3.0, damping: 0.02}]}\n",
                     "m.yaml");
  });
  EXPECT_TRUE(contains(e, "m.yaml:2: 'specimen': P1: are with the specimen's modes")) << e;
  EXPECT_TRUE(contains(e, "not finite")) << e;
}

TEST(HostileInput, At2WithAnNptsBeyondAnyIntegerIsAnInputError) {
  // Found by fuzz_record: std::stoll threw out_of_range past the reader.
  const std::string text = kAt2Head + "NPTS= 99999999999999999999999, DT=   .0100 SEC,\n  .1E-01\n";
  const std::string e = errorOf([&] { parseRecordText(text, specFor("big.at2", RecordFormat::At2)); });
  EXPECT_TRUE(contains(e, "big.at2:4: 'NPTS'")) << e;
}

namespace {

namespace fs = std::filesystem;

/// A scratch directory for the tests that need files, removed afterwards.
class HostileFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("shaketraj_hostile_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

const std::string kShippedRecord = std::string(SHAKETRAJ_SOURCE_DIR) + "/data/synthetic_default.csv";

}  // namespace

TEST_F(HostileFiles, AFifoIsRefusedWithoutOpeningIt) {
  // Opening a FIFO for reading blocks until a writer comes: the check must come first.
  const fs::path fifo = dir_ / "record.csv";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  RecordSpec s = specFor(fifo.string(), RecordFormat::Csv);
  const std::string e = errorOf([&] { readRecord(s); });
  EXPECT_TRUE(contains(e, fifo.string() + ": not a regular file (a FIFO)")) << e;
  // The config readers too.
  const std::string c = errorOf([&] { loadSolveConfig(fifo.string()); });
  EXPECT_TRUE(contains(c, "not a regular file")) << c;
  EXPECT_TRUE(contains(errorOf([&] { loadTableConfig(fifo.string()); }), "not a regular file"));
  EXPECT_TRUE(contains(errorOf([&] { loadPrepareConfig(dir_.string()); }), "is a directory"));
}

TEST_F(HostileFiles, DevicesAreRefused) {
  for (const char* dev : {"/dev/zero", "/dev/urandom"}) {
    if (!fs::exists(dev)) continue;
    RecordSpec s = specFor(dev, RecordFormat::Column);
    s.units = AccelUnits::G;
    s.dt = 0.01;
    const std::string e = errorOf([&] { readRecord(s); });
    EXPECT_TRUE(contains(e, std::string(dev) + ": not a regular file (a character device)")) << e;
  }
}

TEST_F(HostileFiles, AFileAboveTheSizeLimitIsRefusedWithItsSize) {
  RecordSpec s = specFor(kShippedRecord, RecordFormat::Csv);
  const auto size = fs::file_size(kShippedRecord);
  s.max_bytes = size - 1;
  const std::string e = errorOf([&] { readRecord(s); });
  EXPECT_TRUE(contains(
      e, "the file is " + std::to_string(size) + " bytes, above the limit of " + std::to_string(size - 1) + " bytes"))
      << e;
  s.max_bytes = size;
  EXPECT_EQ(readRecord(s).size(), 2001u);
  EXPECT_EQ(RecordSpec{}.max_bytes, std::uint64_t{1} << 30) << "the default is 1 GiB";
}

TEST_F(HostileFiles, BinaryContentStopsTheReaderAtItsFirstLine) {
  // 8 MB of random bytes, alone and after a valid CSV header and a sample.
  std::mt19937 gen(7);
  std::string junk(8u << 20, '\0');
  for (char& c : junk) c = static_cast<char>(gen() & 0xffu);
  const fs::path raw = dir_ / "random.bin", csv = dir_ / "random.csv";
  std::ofstream(raw, std::ios::binary) << junk;
  std::ofstream(csv, std::ios::binary) << "time_s,accel_g\n0,0.1\n" << junk;
  for (RecordFormat f : {RecordFormat::Csv, RecordFormat::At2, RecordFormat::Column}) {
    RecordSpec s = specFor(raw.string(), f);
    s.units = AccelUnits::G;
    s.dt = 0.01;
    const std::string e = errorOf([&] { readRecord(s); });
    EXPECT_TRUE(contains(e, raw.string() + ":1: ")) << e;
  }
  const std::string e = errorOf([&] { readRecord(specFor(csv.string(), RecordFormat::Csv)); });
  EXPECT_TRUE(contains(e, csv.string() + ":3: not a text record: byte 0x")) << e;
  EXPECT_TRUE(contains(e, "(a binary file?)")) << e;
  // A text line without end is not a record line either.
  const fs::path wide = dir_ / "wide.txt";
  std::ofstream(wide) << "0.1\n" << std::string(100000, '1');
  RecordSpec w = specFor(wide.string(), RecordFormat::Column);
  w.units = AccelUnits::G;
  w.dt = 0.01;
  EXPECT_TRUE(contains(errorOf([&] { readRecord(w); }), "wide.txt:2: line longer than 65536 characters")) << e;
}

TEST(HostileInput, RecordMaxBytesIsAConfigKey) {
  const std::string head = "table: " + std::string(SHAKETRAJ_SOURCE_DIR) +
                           "/data/table_a.yaml\nrecord: {path: " + kShippedRecord + ", units: g";
  EXPECT_EQ(parseSolveConfig(head + ", max_bytes: 4096}\n", "s.yaml").record.max_bytes, 4096u);
  EXPECT_EQ(parseSolveConfig(head + "}\n", "s.yaml").record.max_bytes, kDefaultMaxRecordBytes);
  EXPECT_TRUE(contains(errorOf([&] { parseSolveConfig(head + ", max_bytes: 0.5}\n", "s.yaml"); }),
                       "'record.max_bytes': expected a whole number of bytes"));
}
