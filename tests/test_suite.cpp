// Record suites (suite.hpp, `shaketraj batch`): parsing and its errors, fingerprints,
// threads, resuming, one-record runs (SLURM array style) and collecting suite.csv.
#include <filesystem>
#include <fstream>
#include <string>

#include "cli_support.hpp"
#include "runners/batch.hpp"

namespace fs = std::filesystem;
using namespace shaketraj;
using shaketraj::testing::slurp;

namespace {

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

const std::string kSrc = SHAKETRAJ_SOURCE_DIR;

/// A suite on the shipped synthetic record: two 1 s windows, no scale search.
std::string suiteText(const fs::path& out, const std::string& records = {}, const std::string& extra = {}) {
  const std::string rec = kSrc + "/data/synthetic_default.csv";
  return "table: " + kSrc + "/data/table_a.yaml\n" +
         (records.empty() ? "records:\n  - {path: " + rec + ", units: g, window: [2, 3], name: first}\n" +
                                "  - {path: " + rec + ", units: g, window: [3, 4], name: second}\n"
                          : records) +
         "prepare: {Q: [0.156, 0.395], R: 1.0}\n"
         "check: {scale_search: {enabled: false}}\n"
         "output: {directory: " +
         out.string() + "}\n" + extra;
}

std::string errorOf(const std::string& text) {
  try {
    parseSuiteConfig(text, "suite.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

class Suite : public shaketraj::testing::CliTest {};

}  // namespace

TEST_F(Suite, ParsesAListAndGivesEachRecordItsDirectory) {
  const SuiteConfig s =
      parseSuiteConfig(suiteText(dir_ / "out", {}, "batch: {threads: 2, plots: true}\n"), "suite.yaml");
  ASSERT_EQ(s.entries.size(), 2u);
  EXPECT_EQ(s.entries[0].name, "first");
  EXPECT_EQ(s.entries[1].name, "second");
  EXPECT_EQ(s.entries[1].index, 1u);
  EXPECT_EQ(s.output_directory, (dir_ / "out").string());
  EXPECT_EQ(s.entries[1].config.job.output_directory, (dir_ / "out" / "second").string());
  ASSERT_TRUE(s.entries[1].config.job.window.has_value());
  EXPECT_EQ((*s.entries[1].config.job.window)[0], 3.0);
  EXPECT_FALSE(s.entries[0].config.check.scale.enabled);
  EXPECT_EQ(s.batch.threads, 2);
  EXPECT_TRUE(s.batch.plots);
  // Same settings, different windows: different fingerprints; the same text: the same.
  EXPECT_NE(s.entries[0].fingerprint, s.entries[1].fingerprint);
  const SuiteConfig again = parseSuiteConfig(suiteText(dir_ / "elsewhere"), "suite.yaml");
  EXPECT_EQ(again.entries[0].fingerprint, s.entries[0].fingerprint) << "output and batch do not change a result";
  const SuiteConfig heavier = parseSuiteConfig(
      suiteText(dir_ / "out", {}, "weights: {Q: [2.0e4, 1.0e2, 1.0e-12, 1.0e-12], R: 1.0e6, P1: are}\n"), "suite.yaml");
  EXPECT_NE(heavier.entries[0].fingerprint, s.entries[0].fingerprint) << "a weight changes every result";
}

TEST(SuiteShipped, TheShippedSuiteFindsEveryRecordInTheRepository) {
  const SuiteConfig s = loadSuiteConfig(kSrc + "/data/suite.yaml");
  ASSERT_EQ(s.entries.size(), 3u);
  EXPECT_EQ(s.entries[0].config.job.record.path, kSrc + "/data/synthetic_default.csv");
  EXPECT_EQ(s.entries[2].name, "elcentro_0-10s");
  EXPECT_EQ(s.entries[2].config.job.record.path, kSrc + "/data/records/elcentro_1940_ns.csv");
}

TEST_F(Suite, ReadsAFolderWithAPattern) {
  const fs::path recs = dir_ / "recs";
  fs::create_directories(recs);
  fs::copy_file(kSrc + "/data/synthetic_default.csv", recs / "b_quake.csv");
  fs::copy_file(kSrc + "/data/synthetic_default.csv", recs / "a_quake.CSV");
  std::ofstream(recs / "notes.txt") << "not a record\n";
  const SuiteConfig s =
      parseSuiteConfig(suiteText(dir_ / "out", "records: {folder: " + recs.string() +
                                                   ", pattern: \"*.csv\", units: g, window: [0, 1]}\n"),
                       "suite.yaml");
  ASSERT_EQ(s.entries.size(), 2u);
  EXPECT_EQ(s.entries[0].name, "a_quake");  // sorted, the pattern case-insensitive
  EXPECT_EQ(s.entries[1].name, "b_quake");
  EXPECT_EQ(s.entries[0].config.job.record.units, AccelUnits::G);
  EXPECT_TRUE(
      contains(errorOf(suiteText(dir_ / "out", "records: {folder: " + recs.string() + ", pattern: \"*.at2\"}\n")),
               "matches the pattern '*.at2'"));
  EXPECT_TRUE(contains(errorOf(suiteText(dir_ / "out", "records: {folder: " + (dir_ / "nope").string() + "}\n")),
                       "no such folder"));
}

TEST_F(Suite, FoldersRecurseWhenAskedAndListEntriesCarryTheirOwnWindowAndScale) {
  const fs::path recs = dir_ / "recs";
  fs::create_directories(recs / "near" / "deep");
  fs::create_directories(dir_ / "far");
  fs::copy_file(kSrc + "/data/synthetic_default.csv", recs / "top.csv");
  fs::copy_file(kSrc + "/data/synthetic_default.csv", recs / "near" / "mid.csv");
  fs::copy_file(kSrc + "/data/synthetic_default.csv", recs / "near" / "deep" / "low.csv");
  fs::copy_file(kSrc + "/data/synthetic_default.csv", dir_ / "far" / "other.csv");
  // Without recursive: the folder's own files only.
  SuiteConfig flat = parseSuiteConfig(
      suiteText(dir_ / "out", "records: {folder: " + recs.string() + ", pattern: \"*.csv\", units: g}\n"),
      "suite.yaml");
  ASSERT_EQ(flat.entries.size(), 1u);
  EXPECT_EQ(flat.entries[0].name, "top");
  // recursive: true: the sub-folders too, sorted by path.
  SuiteConfig deep = parseSuiteConfig(suiteText(dir_ / "out", "records: {folder: " + recs.string() +
                                                                  ", pattern: \"*.csv\", recursive: true, units: g}\n"),
                                      "suite.yaml");
  ASSERT_EQ(deep.entries.size(), 3u);
  EXPECT_EQ(deep.entries[0].name, "low");  // recs/near/deep/low.csv < recs/near/mid.csv < recs/top.csv
  EXPECT_EQ(deep.entries[1].name, "mid");
  EXPECT_EQ(deep.entries[2].name, "top");
  // A list of folder and record entries, each with its own window and scale.
  const SuiteConfig mixed = parseSuiteConfig(
      suiteText(dir_ / "out", "records:\n  - {folder: " + recs.string() +
                                  ", pattern: \"*.csv\", recursive: true, units: g, window: [1, 3], scale: 0.5}\n"
                                  "  - {folder: " +
                                  (dir_ / "far").string() +
                                  ", units: g, window: [2, 6]}\n"
                                  "  - {path: " +
                                  kSrc +
                                  "/data/synthetic_default.csv, units: g, window: [4, 5], scale: 2, name: own}\n"),
      "suite.yaml");
  ASSERT_EQ(mixed.entries.size(), 5u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ((*mixed.entries[i].config.job.window)[0], 1.0) << i;
    EXPECT_EQ(mixed.entries[i].config.job.record.scale, 0.5) << i;
  }
  EXPECT_EQ(mixed.entries[3].name, "other");
  EXPECT_EQ((*mixed.entries[3].config.job.window)[1], 6.0);
  EXPECT_EQ(mixed.entries[3].config.job.record.scale, 1.0);
  EXPECT_EQ(mixed.entries[4].name, "own");
  EXPECT_EQ((*mixed.entries[4].config.job.window)[0], 4.0);
  EXPECT_EQ(mixed.entries[4].config.job.record.scale, 2.0);
  EXPECT_EQ(mixed.entries[4].index, 4u);
  EXPECT_TRUE(contains(errorOf(suiteText(dir_ / "out", "records: {folder: " + recs.string() + ", recursive: maybe}\n")),
                       "records.recursive"));
  EXPECT_TRUE(contains(errorOf(suiteText(dir_ / "out", "records:\n  - {folder: " + recs.string() +
                                                           ", pattern: \"*.at2\", recursive: true}\n")),
                       "or its sub-folders"));
}

TEST_F(Suite, BadSuitesNameTheKeyAndLine) {
  const std::string rec = kSrc + "/data/synthetic_default.csv";
  // A typo in an entry's key: the entry's line and key.
  std::string e = errorOf(suiteText(dir_, "records:\n  - {path: " + rec + ", unit: g}\n"));
  EXPECT_TRUE(contains(e, "suite.yaml:3")) << e;  // the entry, below "records:"
  EXPECT_TRUE(contains(e, "unit")) << e;
  e = errorOf(suiteText(dir_, "records:\n  - {path: " + kSrc + "/data/missing.csv}\n"));
  EXPECT_TRUE(contains(e, "no such record file")) << e;
  EXPECT_TRUE(contains(errorOf(suiteText(dir_, "records: []\n")), "no records"));
  EXPECT_TRUE(contains(errorOf(suiteText(dir_, "records: {path: " + rec + "}\n")), "expected a list"));
  e = errorOf(suiteText(dir_, "records:\n  - {path: " + rec + ", name: x}\n  - {path: " + rec + ", name: x}\n"));
  EXPECT_TRUE(contains(e, "used by another record")) << e;
  EXPECT_TRUE(contains(errorOf(suiteText(dir_, "records:\n  - {path: " + rec + ", name: a/b}\n")), "letters, digits"));
  e = errorOf(suiteText(dir_, {}, "record: {path: " + rec + "}\n"));
  EXPECT_TRUE(contains(e, "under 'records:'")) << e;
  e = errorOf(suiteText(dir_, {}, "batch: {threads: -1}\n"));
  EXPECT_TRUE(contains(e, "batch.threads")) << e;
  // A non-scalar key (found by fuzz_config): an error naming it, not a crash.
  e = errorOf(suiteText(dir_, {}, "? [a, b]\n: 1\n"));
  EXPECT_TRUE(contains(e, "suite.yaml")) << e;
  e = errorOf(suiteText(dir_, {}, "batch: {thread: 2}\n"));
  EXPECT_TRUE(contains(e, "thread")) << e;
  // Unnamed entries take the file's stem; a repeated stem gets the index.
  const SuiteConfig s =
      parseSuiteConfig(suiteText(dir_, "records:\n  - {path: " + rec + "}\n  - {path: " + rec + "}\n"), "suite.yaml");
  EXPECT_EQ(s.entries[0].name, "synthetic_default");
  EXPECT_EQ(s.entries[1].name, "synthetic_default_1");
}

// Two records on two threads, then a rerun that recomputes nothing, then a changed record
// that alone is recomputed.
TEST_F(Suite, RunsOnThreadsResumesAndRecomputesOnlyWhatChanged) {
  const fs::path out = dir_ / "out";
  SuiteConfig s = parseSuiteConfig(suiteText(out), "suite.yaml");
  SuiteRunOptions o;
  o.threads = 2;
  const SuiteReport first = runSuite(s, o);
  EXPECT_EQ(first.threads, 2);
  EXPECT_EQ(first.computed, 2u);
  EXPECT_EQ(first.reused, 0u);
  ASSERT_EQ(first.rows.size(), 2u);
  for (const SuiteRow& r : first.rows) {
    EXPECT_EQ(r.status, SuiteRowStatus::Done) << r.csv;
    EXPECT_EQ(r.field("solver_status"), "converged");
    EXPECT_TRUE(r.field("verdict") == "pass" || r.field("verdict") == "fail");
    EXPECT_GT(std::stod(r.field("rms_accel_error_m_s2")), 0.0);
    EXPECT_TRUE(fs::exists(out / r.name / "summary.json"));
    EXPECT_TRUE(fs::exists(out / r.name / "row.csv"));
  }
  EXPECT_EQ(first.rows[1].field("window_begin_s"), "3");
  const std::string csv = slurp(out / "suite.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), suiteCsvHeader());
  EXPECT_TRUE(contains(csv, first.rows[0].csv + "\n" + first.rows[1].csv + "\n"));

  // One thread gives the same rows as two (each solve has its own CVODES context).
  SuiteRunOptions serial;
  serial.threads = 1;
  serial.force = true;
  const SuiteReport one = runSuite(s, serial);
  for (int k = 0; k < 2; ++k)
    for (const char* col : {"verdict", "rms_accel_error_m_s2", "max_abs_u_m", "evaluations", "worst_spectral_ratio"})
      EXPECT_EQ(one.rows[k].field(col), first.rows[k].field(col)) << col;

  const SuiteReport again = runSuite(s);
  EXPECT_EQ(again.computed, 0u);
  EXPECT_EQ(again.reused, 2u);
  EXPECT_TRUE(again.rows[0].reused);
  EXPECT_EQ(again.rows[1].csv, one.rows[1].csv);

  // A different window for the second record: only it runs again.
  const std::string rec = kSrc + "/data/synthetic_default.csv";
  s = parseSuiteConfig(suiteText(out, "records:\n  - {path: " + rec + ", units: g, window: [2, 3], name: first}\n" +
                                          "  - {path: " + rec + ", units: g, window: [3.5, 4.5], name: second}\n"),
                       "suite.yaml");
  const SuiteReport changed = runSuite(s);
  EXPECT_EQ(changed.reused, 1u);
  EXPECT_EQ(changed.computed, 1u);
  EXPECT_TRUE(changed.rows[0].reused);
  EXPECT_FALSE(changed.rows[1].reused);
  EXPECT_EQ(changed.rows[1].field("window_begin_s"), "3.5");
}

// The batch table names the limit with the scale at which it binds, and marks a largest
// scale that is an end of the search range as the search's limit, not as a result.
TEST(SuiteTable, MarksTheSearchLimitAndNamesTheLimitWithItsScale) {
  SuiteEntry e;
  e.name = "rec";
  SolveConfig job;
  job.record.path = "rec.csv";
  job.record.scale = 2.0;
  job.problem.record_window = std::array<double, 2>{0.0, 10.0};
  FeasibilityReport rep;
  rep.verdict.pass = true;
  rep.verdict.status = SolverStatus::Converged;
  auto line = [&](const FeasibilityReport& r) {
    SuiteRow row;
    row.name = e.name;
    row.status = SuiteRowStatus::Done;
    row.csv = suiteRowCsv(e, job, SuiteRowStatus::Done, &r, "");
    return suiteTableLine(row);
  };
  rep.max_scale = 1.3;
  rep.max_scale_bounded = true;
  rep.limit.factor = LimitingFactor::Velocity;
  rep.limit.scale = 1.35;
  const std::string bracketed = line(rep);
  EXPECT_TRUE(contains(bracketed, "velocity (2.7)")) << bracketed;
  EXPECT_TRUE(contains(bracketed, " 2.6 ")) << bracketed;
  EXPECT_FALSE(contains(bracketed, "search limit")) << bracketed;

  rep.max_scale = 8.0;
  rep.max_scale_bounded = false;
  rep.limit = ScaleLimit{};
  const std::string at_end = line(rep);
  EXPECT_TRUE(contains(at_end, ">= 16 (search limit)")) << at_end;
  EXPECT_TRUE(contains(at_end, " none ")) << at_end;

  rep.verdict.pass = false;
  rep.max_scale.reset();
  rep.limit.factor = LimitingFactor::Stroke;
  rep.limit.scale = 1.0 / 64;
  EXPECT_TRUE(contains(line(rep), "none (search limit)")) << line(rep);

  rep.search_skipped_reason = "disabled";
  EXPECT_TRUE(contains(line(rep), "not searched")) << line(rep);
  EXPECT_TRUE(contains(suiteTableHeader(), "limit (at scale)"));
}

// A record that cannot be read does not stop the others; it has its row and message.
TEST_F(Suite, ABadRecordGetsItsRowAndTheOthersRun) {
  const fs::path bad = dir_ / "bad.csv";
  std::ofstream(bad) << "time,accel\n0,0.1\n0.01,nan\n0.02,0.1\n";
  const std::string rec = kSrc + "/data/synthetic_default.csv";
  const SuiteConfig s = parseSuiteConfig(
      suiteText(dir_ / "out", "records:\n  - {path: " + bad.string() + ", units: g}\n  - {path: " + rec +
                                  ", units: g, window: [2, 3]}\n  - {path: " + rec + ", units: g, window: [50, 60]}\n"),
      "suite.yaml");
  const SuiteReport r = runSuite(s);
  ASSERT_EQ(r.rows.size(), 3u);
  EXPECT_EQ(r.rows[0].status, SuiteRowStatus::InputError);
  EXPECT_TRUE(contains(r.rows[0].field("message"), "bad.csv:3")) << r.rows[0].csv;
  EXPECT_EQ(r.rows[1].status, SuiteRowStatus::Done);
  EXPECT_EQ(r.rows[2].status, SuiteRowStatus::InputError);
  EXPECT_TRUE(contains(r.rows[2].field("message"), "record.window")) << r.rows[2].csv;
  EXPECT_EQ(r.input_errors, 2u);
  EXPECT_FALSE(fs::exists(dir_ / "out" / "bad" / "row.csv")) << "an input error is retried by the next run";
}

// The SLURM array pattern: each task runs `--index N`; a final `--collect` writes suite.csv.
TEST_F(Suite, ArrayTasksThenCollectThroughTheCli) {
  const fs::path cfg = dir_ / "suite.yaml";
  std::ofstream(cfg) << suiteText(dir_ / "out");
  ASSERT_EQ(run("batch " + cfg.string() + " --list"), 0) << err_;
  EXPECT_TRUE(contains(out_, "0\tfirst\t")) << out_;
  EXPECT_TRUE(contains(out_, "--array=0-1")) << out_;

  ASSERT_EQ(run("batch " + cfg.string() + " --index 1"), 0) << err_;
  EXPECT_TRUE(fs::exists(dir_ / "out" / "second" / "row.csv"));
  EXPECT_FALSE(fs::exists(dir_ / "out" / "first"));
  EXPECT_FALSE(fs::exists(dir_ / "out" / "suite.csv")) << "an array task does not write suite.csv";

  ASSERT_EQ(run("batch " + cfg.string() + " --collect"), 0) << err_;
  std::string csv = slurp(dir_ / "out" / "suite.csv");
  EXPECT_TRUE(contains(csv, "\n0,first,")) << csv;
  EXPECT_TRUE(contains(csv, ",pending,")) << csv;
  EXPECT_TRUE(contains(csv, "\n1,second,")) << csv;
  EXPECT_TRUE(contains(out_, "1 done before, 1 pending")) << out_;

  ASSERT_EQ(run("batch " + cfg.string() + " --index 0"), 0) << err_;
  ASSERT_EQ(run("batch " + cfg.string() + " --collect"), 0) << err_;
  csv = slurp(dir_ / "out" / "suite.csv");
  EXPECT_FALSE(contains(csv, ",pending,")) << csv;
  EXPECT_TRUE(contains(out_, "0 computed, 2 done before")) << out_;

  EXPECT_EQ(run("batch " + cfg.string() + " --index 2"), 2);
  EXPECT_TRUE(contains(err_, "--index")) << err_;
  EXPECT_TRUE(contains(err_, "indices 0 to 1")) << err_;
  std::ofstream(dir_ / "typo.yaml") << suiteText(dir_ / "out2", {}, "bacth: {threads: 1}\n");
  EXPECT_EQ(run("batch " + (dir_ / "typo.yaml").string()), 2);
  EXPECT_TRUE(contains(err_, "bacth")) << err_;
  EXPECT_FALSE(fs::exists(dir_ / "out2"));
}
