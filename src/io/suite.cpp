#include "shaketraj/io/suite.hpp"

#include <fnmatch.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>

#include "io/check_config_node.hpp"
#include "io/record_config.hpp"
#include "io/yaml_node.hpp"
#include "number_text.hpp"
#include "shaketraj/io/drive_file.hpp"
#include "shaketraj/io/record.hpp"
#include "shaketraj/io/seismic_output.hpp"

namespace shaketraj {

namespace {

namespace fs = std::filesystem;
using detail::ConfigNode;

/// Keys of a folder entry besides the record keys.
constexpr const char* kFolderKey = "folder";
constexpr const char* kPatternKey = "pattern";
constexpr const char* kRecursiveKey = "recursive";
/// The first line's tag of a record's completion marker (kSuiteRowFile).
constexpr const char* kRowTag = "# shaketraj suite row v2";

std::string readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string hex32(std::uint32_t v) {
  char b[16];
  std::snprintf(b, sizeof b, "%08x", v);
  return b;
}

/// A name usable as a directory: letters, digits, '.', '-', '_'; others become '_'.
std::string sanitizeName(const std::string& s) {
  std::string out;
  for (char c : s)
    out.push_back((std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '_') ? c : '_');
  if (out.empty() || out == "." || out == "..") out = "record";
  return out;
}

/// The settings every record shares, as text: the suite's top-level nodes except the
/// record list, the batch block and the output directory (which do not change a result),
/// plus the table's and the specimen's file bytes when they are files.
std::string sharedSettingsText(const ConfigNode& root) {
  YAML::Node shared(YAML::NodeType::Map);
  for (const auto& kv : root.raw()) {
    if (!kv.first.IsScalar()) continue;  // rejected by the key check, which runs first
    const std::string key = kv.first.Scalar();
    if (key == "records" || key == "batch" || key == "output") continue;
    shared[key] = kv.second;
  }
  YAML::Emitter e;
  e << shared;
  std::string text = e.c_str();
  if (root.has("table") && root.child("table").isScalar()) {
    const std::string table_path = detail::resolveAgainstConfig(root.string("table"), root.file());
    text += "\n--table--\n" + readBytes(table_path);
  }
  if (root.has("specimen") && root.child("specimen").isScalar()) {
    const std::string specimen_path = detail::resolveAgainstConfig(root.string("specimen"), root.file());
    text += "\n--specimen--\n" + readBytes(specimen_path);
  }
  return text;
}

std::string fingerprintOf(const std::string& shared, const YAML::Node& record_node, const std::string& record_path) {
  YAML::Emitter e;
  e << record_node;
  return hex32(crc32(shared + "\n--record--\n" + e.c_str() + "\n--bytes--\n" + readBytes(record_path)));
}

/// The record keys a folder entry passes on to each of its files.
constexpr const char* kFolderRecordKeys[] = {"format", "units", "scale", "window", "dt", "max_bytes"};

/// The record nodes of a folder entry: one per matching file (with `recursive: true` in
/// its sub-folders too), sorted by path, each a mapping with `path` and the entry's record
/// keys.
std::vector<ConfigNode> folderRecords(const ConfigNode& recs) {
  std::vector<const char*> keys = {kFolderKey, kPatternKey, kRecursiveKey};
  keys.insert(keys.end(), std::begin(kFolderRecordKeys), std::end(kFolderRecordKeys));
  recs.requireMapWithKeys(keys);
  const ConfigNode folder_node = recs.child(kFolderKey);
  const std::string folder = detail::resolveAgainstConfig(folder_node.asString(), recs.file());
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) folder_node.fail("no such folder: '" + folder + "'");
  const std::string pattern = recs.has(kPatternKey) ? recs.string(kPatternKey) : std::string("*");
  const bool recursive = recs.has(kRecursiveKey) && recs.child(kRecursiveKey).asBool();
  std::vector<std::string> files;
  auto consider = [&](const fs::directory_entry& d) {
    if (!d.is_regular_file(ec)) return;
    const std::string leaf = d.path().filename().string();
    if (::fnmatch(pattern.c_str(), leaf.c_str(), FNM_CASEFOLD) == 0) files.push_back(d.path().string());
  };
  if (recursive) {
    for (const fs::directory_entry& d : fs::recursive_directory_iterator(folder, ec)) consider(d);
  } else {
    for (const fs::directory_entry& d : fs::directory_iterator(folder, ec)) consider(d);
  }
  if (ec) folder_node.fail("cannot list the folder '" + folder + "': " + ec.message());
  if (files.empty())
    folder_node.fail("no file in '" + folder + "'" + (recursive ? " or its sub-folders" : "") +
                     " matches the pattern '" + pattern + "'");
  std::sort(files.begin(), files.end());
  std::vector<ConfigNode> out;
  for (const std::string& f : files) {
    YAML::Node n(YAML::NodeType::Map);
    n["path"] = f;
    for (const char* k : kFolderRecordKeys)
      if (recs.has(k)) n[k] = recs.raw()[k];
    out.emplace_back(n, recs.file(), recs.path());
  }
  return out;
}

SuiteConfig suiteFromNode(const ConfigNode& root) {
  if (!root.isMap()) root.fail("expected a mapping (a suite: a check job with records: instead of record:)");
  if (root.has("record"))
    root.child("record").fail("a suite lists its records under 'records:' (a list of record entries, or a folder)");
  SuiteConfig s;
  s.origin = root.file();
  if (root.has("batch")) {
    const ConfigNode b = root.child("batch");
    b.requireMapWithKeys({"threads", "plots"});
    if (b.has("threads")) {
      s.batch.threads = b.child("threads").asInt();
      if (s.batch.threads < 0) b.child("threads").fail("must be 0 (one per core) or a positive count");
    }
    if (b.has("plots")) s.batch.plots = b.child("plots").asBool();
  }
  const ConfigNode recs = root.child("records");
  std::vector<ConfigNode> nodes;
  if (recs.isSequence()) {
    // Record entries and folder entries, each with its own record keys (window, scale, ...).
    if (recs.size() == 0) recs.fail("the suite has no records");
    for (std::size_t i = 0; i < recs.size(); ++i) {
      const ConfigNode entry = recs.at(i);
      if (entry.isMap() && entry.has(kFolderKey)) {
        const std::vector<ConfigNode> found = folderRecords(entry);
        nodes.insert(nodes.end(), found.begin(), found.end());
      } else {
        nodes.push_back(entry);
      }
    }
  } else if (recs.isMap() && recs.has(kFolderKey)) {
    nodes = folderRecords(recs);
  } else {
    recs.fail(
        "expected a list of record entries ({path: ..., units: ...} or {folder: ..., pattern: ...}) or one "
        "{folder: ..., pattern: ...}");
  }
  std::set<std::string> names;
  std::string shared;  // after the first entry's check of the top-level keys
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const ConfigNode& n = nodes[i];
    SuiteEntry e;
    e.index = i;
    e.config = detail::checkConfigFromNode(root, {"records", "batch"}, &n);
    if (i == 0) shared = sharedSettingsText(root);
    if (s.output_directory.empty()) s.output_directory = e.config.job.output_directory;
    if (n.has("name")) {
      const std::string given = n.string("name");
      e.name = sanitizeName(given);
      if (e.name != given) n.child("name").fail("a record name may hold letters, digits, '.', '-' and '_' only");
      if (names.count(e.name)) n.child("name").fail("the name '" + e.name + "' is used by another record");
    } else {
      e.name = sanitizeName(fs::path(e.config.job.record.path).stem().string());
      if (names.count(e.name)) e.name += "_" + std::to_string(i);
    }
    names.insert(e.name);
    e.config.job.output_directory = (fs::path(s.output_directory) / e.name).string();
    e.fingerprint = fingerprintOf(shared, n.raw(), e.config.job.record.path);
    s.entries.push_back(std::move(e));
  }
  return s;
}

std::string csvField(const std::string& v) {
  if (v.find_first_of(",\"\n\r") == std::string::npos) return v;
  std::string q = "\"";
  for (char c : v) {
    if (c == '"') q += '"';
    q += (c == '\n' || c == '\r') ? ' ' : c;
  }
  return q + "\"";
}

}  // namespace

std::string suiteRowCsv(const SuiteEntry& e, const SolveConfig& j, SuiteRowStatus status, const FeasibilityReport* rep,
                        const std::string& message) {
  std::vector<std::string> f;
  f.push_back(std::to_string(e.index));
  f.push_back(e.name);
  f.push_back(j.record.path);
  f.push_back(rep ? detail::numberText(recordWindow(j.problem)[0], 10)
                  : (j.window ? detail::numberText((*j.window)[0], 10) : ""));
  f.push_back(rep ? detail::numberText(recordWindow(j.problem)[1], 10)
                  : (j.window ? detail::numberText((*j.window)[1], 10) : ""));
  f.push_back(detail::numberText(j.record.scale, 10));
  f.push_back(toString(status));
  if (rep && status == SuiteRowStatus::Done) {
    const Verdict& v = rep->verdict;
    f.push_back(v.pass ? "pass" : "fail");
    f.push_back(toString(rep->limit.factor));
    f.push_back(rep->limit.scale ? detail::numberText(*rep->limit.scale * j.record.scale, 10) : "");
    f.push_back(rep->max_scale ? detail::numberText(*rep->max_scale * j.record.scale, 10) : "");
    f.push_back(rep->search_skipped_reason.empty() ? (rep->max_scale_bounded ? "bracketed" : "search_limit")
                                                   : "not_searched");
    f.push_back(detail::numberText(v.spectra.worst_ratio, 10));
    f.push_back(detail::numberText(v.spectra.worst_period, 10));
    f.push_back(detail::numberText(v.errors.rms_accel_error, 10));
    f.push_back(detail::numberText(v.errors.max_accel_error, 10));
    f.push_back(detail::numberText(v.end_layer.max_accel_error, 10));
    f.push_back(detail::numberText(v.errors.rms_position_error, 10));
    f.push_back(detail::numberText(v.max_abs_u, 10));
    f.push_back(detail::numberText(v.max_abs_x, 10));
    f.push_back(toString(v.status));
    f.push_back(std::to_string(v.evaluations));
  } else {
    for (int k = 0; k < 15; ++k) f.emplace_back();  // verdict .. evaluations
    if (rep) f[f.size() - 2] = toString(rep->verdict.status);
  }
  f.push_back(rep ? std::to_string(rep->trials.size()) : "");
  f.push_back(rep ? detail::numberText(rep->time_s, 10) : "");
  f.push_back(message);
  std::string line;
  for (std::size_t k = 0; k < f.size(); ++k) line += (k ? "," : "") + csvField(f[k]);
  return line;
}

namespace {

std::optional<SuiteRowStatus> statusFromString(const std::string& s) {
  for (SuiteRowStatus v :
       {SuiteRowStatus::Done, SuiteRowStatus::SolverFailure, SuiteRowStatus::InputError, SuiteRowStatus::Pending})
    if (s == toString(v)) return v;
  return std::nullopt;
}

}  // namespace

std::string suiteRowFile(const SuiteEntry& e, const SuiteRow& row) {
  return std::string(kRowTag) + " fingerprint=" + e.fingerprint + " status=" + toString(row.status) + "\n" + row.csv +
         "\n";
}

std::string suiteCsv(const std::vector<SuiteRow>& rows) {
  std::string csv = suiteCsvHeader() + "\n";
  for (const SuiteRow& r : rows) csv += r.csv + "\n";
  return csv;
}

/// A previous run's row.csv: "<tag> fingerprint=<hex> status=<status>", then the row.
std::optional<StoredSuiteRow> readSuiteRowFile(const std::string& file) {
  std::ifstream in(file);
  if (!in) return std::nullopt;
  std::string head, row;
  if (!std::getline(in, head) || !std::getline(in, row)) return std::nullopt;
  const std::string tag = std::string(kRowTag) + " fingerprint=";
  if (head.rfind(tag, 0) != 0) return std::nullopt;
  const std::size_t sp = head.find(" status=", tag.size());
  if (sp == std::string::npos) return std::nullopt;
  StoredSuiteRow r;
  r.fingerprint = head.substr(tag.size(), sp - tag.size());
  const auto st = statusFromString(head.substr(sp + 8));
  if (!st) return std::nullopt;
  r.status = *st;
  r.csv = row;
  return r;
}

const char* toString(SuiteRowStatus s) {
  switch (s) {
    case SuiteRowStatus::Done:
      return "done";
    case SuiteRowStatus::SolverFailure:
      return "solver_failure";
    case SuiteRowStatus::InputError:
      return "input_error";
    case SuiteRowStatus::Pending:
      return "pending";
  }
  return "?";
}

std::string suiteCsvHeader() {
  return "index,name,record,window_begin_s,window_end_s,scale,status,verdict,limiting_factor,limiting_scale,max_scale,"
         "max_scale_search,worst_spectral_ratio,worst_period_s,rms_accel_error_m_s2,max_accel_error_m_s2,"
         "end_layer_max_accel_error_m_s2,rms_position_error_m,max_abs_u_m,max_abs_x_m,solver_status,evaluations,solves,"
         "time_s,message";
}

namespace {

std::vector<std::string> splitCsvLine(const std::string& line) {
  std::vector<std::string> f;
  std::string cur;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted && c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
      cur += '"';
      ++i;
    } else if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      f.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  f.push_back(cur);
  return f;
}

}  // namespace

std::string suiteTableHeader() {
  char b[256];
  std::snprintf(b, sizeof b, "%-24s %-15s %-8s %-20s %-22s %s", "record", "status", "verdict", "limit (at scale)",
                "max scale", "time [s]");
  return b;
}

std::string suiteTableLine(const SuiteRow& r) {
  const std::string at = r.field("limiting_scale"), factor = r.field("limiting_factor");
  const std::string limit = factor + (at.empty() ? "" : " (" + at + ")");
  const std::string search = r.field("max_scale_search"), max_scale = r.field("max_scale");
  const std::string shown = search == "search_limit"
                                ? (max_scale.empty() ? "none (search limit)" : ">= " + max_scale + " (search limit)")
                            : search == "not_searched" ? "not searched"
                                                       : max_scale;
  char b[512];
  std::snprintf(b, sizeof b, "%-24s %-15s %-8s %-20s %-22s %s%s", r.name.c_str(), toString(r.status),
                r.field("verdict").c_str(), limit.c_str(), shown.c_str(), r.field("time_s").c_str(),
                r.reused ? " (done before)" : "");
  return b;
}

std::string SuiteRow::field(const std::string& column) const {
  const std::vector<std::string> names = splitCsvLine(suiteCsvHeader());
  const std::vector<std::string> values = splitCsvLine(csv);
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == column) return i < values.size() ? values[i] : std::string();
  return {};
}

SuiteConfig loadSuiteConfig(const std::string& path) { return suiteFromNode(ConfigNode::loadFile(path)); }
SuiteConfig parseSuiteConfig(const std::string& yaml_text, const std::string& origin) {
  return suiteFromNode(ConfigNode::loadText(yaml_text, origin));
}

}  // namespace shaketraj
