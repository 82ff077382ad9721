#include "shaketraj/io/iterate_config.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/config_blocks.hpp"
#include "io/csv_text.hpp"
#include "io/measured_block.hpp"
#include "io/record_config.hpp"
#include "io/solve_config_node.hpp"
#include "io/yaml_node.hpp"
#include "shaketraj/io/drive_file.hpp"

namespace shaketraj {

namespace {

using detail::nonNegative;
using detail::positive;

using detail::ConfigNode;

// Returns whether `identify.weights` gives dP a positive weight (the column is then required).
bool parseIteration(const ConfigNode& n, const TableParams& table, DriveIterationOptions& o) {
  n.requireMapWithKeys({"method", "gain", "cutoff", "frf", "identify"});
  if (n.has("method")) {
    const ConfigNode m = n.child("method");
    const std::string v = m.asString();
    if (v == "model")
      o.method = DriveIterationOptions::Method::Model;
    else if (v == "frf")
      o.method = DriveIterationOptions::Method::Frf;
    else
      m.fail("unknown method '" + v + "'; expected: model | frf");
  }
  if (n.has("gain")) {
    o.gain = positive(n, "gain");
    if (o.gain > 1.0) n.child("gain").fail("must be in (0, 1] (a relaxation of the correction)");
  }
  if (n.has("cutoff")) {
    if (o.method != DriveIterationOptions::Method::Model)
      n.child("cutoff").fail("applies to iteration.method model (the disturbance's low-pass)");
    o.disturbance_cutoff_hz = nonNegative(n, "cutoff");
  }
  if (n.has("frf")) {
    const ConfigNode f = n.child("frf");
    if (o.method != DriveIterationOptions::Method::Frf) f.fail("applies to iteration.method frf");
    f.requireMapWithKeys({"segment_length", "overlap", "regularization", "coherence_threshold", "f_min", "f_max"});
    if (f.has("segment_length")) {
      const ConfigNode c = f.child("segment_length");
      const int v = c.asInt();
      if (v < 4) c.fail("must be at least 4 samples");
      o.frf_estimate.segment_length = static_cast<std::size_t>(v);
    }
    if (f.has("overlap")) {
      o.frf_estimate.overlap = nonNegative(f, "overlap");
      if (!(o.frf_estimate.overlap < 1.0)) f.child("overlap").fail("must be in [0, 1)");
    }
    if (f.has("regularization")) o.frf_update.regularization = nonNegative(f, "regularization");
    if (f.has("coherence_threshold")) {
      o.frf_update.coherence_threshold = nonNegative(f, "coherence_threshold");
      if (o.frf_update.coherence_threshold > 1.0) f.child("coherence_threshold").fail("must be in [0, 1]");
    }
    if (f.has("f_min")) o.frf_update.f_min = nonNegative(f, "f_min");
    if (f.has("f_max")) o.frf_update.f_max = positive(f, "f_max");
    if (!(o.frf_update.f_max > o.frf_update.f_min)) f.fail("f_max must be above f_min");
  }
  if (!n.has("identify")) return false;
  const ConfigNode id = n.child("identify");
  if (o.method != DriveIterationOptions::Method::Model)
    id.fail("applies to iteration.method model (the table is fitted to the trial before the step)");
  id.requireMapWithKeys({"estimate", "initial", "bounds", "weights", "fit"});
  return detail::parseEstimation(id, table, o.identify, o.identification);
}

IterateConfig iterateFromRoot(const ConfigNode& root) {
  // The solve job's blocks, read by the solve reader from a copy without this job's own keys
  // (`drive:` is the played drive here, not the solve's drive-file request).
  YAML::Node solve = YAML::Clone(root.raw());
  for (const char* k : {"drive", "measured", "iteration"})
    if (solve.IsMap()) solve.remove(k);
  const ConfigNode solve_node(solve, root.file());
  root.requireMapWithKeys({"table", "specimen", "record", "prepare", "weights", "bounds", "ends", "initial_state",
                           "solver", "output", "drive", "measured", "iteration"});
  IterateConfig c;
  // the step is the trial's, known when it is read: iterateDrive checks that it resolves the specimen
  static_cast<SolveConfig&>(c) = detail::solveConfigFromNode(solve_node, {}, nullptr, false);
  if (!root.has("output")) c.output_directory = "out/iterate";
  if (root.has("solver")) {
    const ConfigNode s = root.child("solver");
    if (s.has("method") && s.string("method") != "pronto")
      s.child("method").fail("the drive iteration solves with PRONTO (method: pronto)");
    for (const char* k : {"discretization", "grid_dt", "rtol", "backward_rtol"})
      if (s.has(k)) s.child(k).fail("the drive iteration solves on the drive's own step (one RK4 step per sample)");
  }
  c.iteration.solver = c.solver.pronto;
  const ConfigNode d = root.child("drive");
  if (!d.isScalar()) d.fail("expected the played drive: a drive file's sidecar (.json) or a trajectory.csv");
  c.drive_path = detail::resolveAgainstConfig(d.asString(), root.file());
  {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(c.drive_path, ec)) d.fail("no such drive file: '" + c.drive_path + "'");
  }
  const ConfigNode m = root.child("measured");
  if (m.has("command_hold") && m.string("command_hold") != "zero_order")
    m.child("command_hold").fail("the drive iteration holds the drive over each sample (zero_order)");
  CommandHold hold = CommandHold::ZeroOrder;
  c.measured = detail::parseMeasuredBlock(m, false, hold);
  c.measured.required[static_cast<std::size_t>(MeasuredColumn::u)] = false;
  if (root.has("iteration") && parseIteration(root.child("iteration"), c.table.params, c.iteration))
    c.measured.required[static_cast<std::size_t>(MeasuredColumn::dP)] = true;
  return c;
}

// The drive of a trajectory.csv: columns t and u (u_cmd when present, a spool lag's command).
DriveSignal trajectoryDrive(const std::string& path, const DriveScaling& scaling) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "", "cannot open the played drive");
  std::string line;
  int line_no = 0, header_line = 0;
  std::vector<std::string> header;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string t = detail::trimCsvField(line);
    if (t.empty() || t[0] == '#') continue;
    header = detail::splitCsvLine(t);
    header_line = line_no;
    break;
  }
  auto column = [&](const std::string& name) -> int {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<int>(i);
    return -1;
  };
  const int it = column("t"), iu = column("u_cmd") >= 0 ? column("u_cmd") : column("u");
  if (it < 0 || iu < 0)
    throw InputError(path, header_line, "",
                     std::string("missing column '") + (it < 0 ? "t" : "u") +
                         "': a played drive is a drive file's sidecar (.json) or a trajectory.csv with columns t "
                         "and u (or u_cmd)");
  std::vector<double> t, u;
  std::vector<int> lines;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string s = detail::trimCsvField(line);
    if (s.empty() || s[0] == '#') continue;
    const std::vector<std::string> f = detail::splitCsvLine(s);
    if (f.size() != header.size())
      throw InputError(
          path, line_no, "",
          "expected " + std::to_string(header.size()) + " fields as in the header, got " + std::to_string(f.size()));
    for (const int i : {it, iu}) {
      const std::string& v = f[static_cast<std::size_t>(i)];
      double x = 0.0;
      if (!detail::parseFiniteField(v, x))
        throw InputError(path, line_no, "",
                         "column '" + header[static_cast<std::size_t>(i)] + "': '" + v + "' is not a finite number");
      (i == it ? t : u).push_back(x);
    }
    lines.push_back(line_no);
  }
  if (t.size() < 3) throw InputError(path, line_no, "", "a played drive needs at least 3 samples");
  const double dt = (t.back() - t.front()) / static_cast<double>(t.size() - 1);
  if (!(dt > 0.0)) throw InputError(path, lines.back(), "", "column 't': the time does not increase");
  constexpr double kStepTolerance = 1e-6;  // of the step, plus the 10 digits the file keeps of t
  for (std::size_t k = 1; k < t.size(); ++k) {
    const double step = t[k] - t[k - 1];
    if (std::abs(step - dt) > kStepTolerance * dt + 2e-10 * std::max(std::abs(t[k]), std::abs(t[k - 1]))) {
      char b[200];
      std::snprintf(b, sizeof b, "column 't': the time step %.9g s differs from the mean step %.9g s", step, dt);
      throw InputError(path, lines[k], "", b);
    }
  }
  DriveSignal d;
  d.rate_hz = 1.0 / dt;
  d.t0 = t.front();
  d.scaling = scaling;
  d.u = u;
  d.command.resize(u.size());
  for (std::size_t k = 0; k < u.size(); ++k) d.command[k] = scaling.command(u[k]);
  d.x_ref = d.v_ref = d.a_ref = std::vector<double>(u.size(), 0.0);
  return d;
}

}  // namespace

IdentifyConfig IterateConfig::identifyJob() const {
  IdentifyConfig j;
  j.source = origin;
  j.command = "iterate";
  j.table = table;
  j.measured = measured;
  j.drive = drive_path;
  j.unknowns = iteration.identify;
  j.options = iteration.identification;
  j.output_directory = output_directory;
  return j;
}

IterateConfig loadIterateConfig(const std::string& path) { return iterateFromRoot(ConfigNode::loadFile(path)); }

IterateConfig parseIterateConfig(const std::string& yaml_text, const std::string& origin) {
  return iterateFromRoot(ConfigNode::loadText(yaml_text, origin));
}

DriveSignal readPlayedDrive(const std::string& path, const DriveScaling& scaling) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".json") return readDriveFile(path);
  return trajectoryDrive(path, scaling);
}

MeasuredTrial loadIterateTrial(IterateConfig& c, DriveSignal& played) {
  DriveScaling scaling = c.drive_scaling;
  if (scaling.unit != CommandUnit::Metre && !(scaling.u_max > 0.0)) scaling.u_max = c.problem.table.u_max;
  played = readPlayedDrive(c.drive_path, scaling);
  std::ifstream in(c.measured.path, std::ios::binary);
  if (!in) throw InputError(c.measured.path, 0, "", "cannot open the measured trial");
  std::stringstream s;
  s << in.rdbuf();
  const MeasuredTrial trial = parseMeasuredCsv(s.str(), c.measured, &played, c.drive_path);
  // The played drive spans the planned problem: the record window with the job's lead-in
  // before it and its settle after it (ends:, as the solve that planned it had them).
  const double t_last = trial.t0 + static_cast<double>(trial.size() - 1) * trial.dt;
  const double w0 = trial.t0 + c.ends.lead_in, w1 = t_last - c.ends.settle;
  if (!(w1 > w0)) {
    char b[240];
    std::snprintf(b, sizeof b,
                  "the played drive's span [%.9g, %.9g] s is too short for the lead-in (%g s) and the settle (%g s) "
                  "of the job's ends",
                  trial.t0, t_last, c.ends.lead_in, c.ends.settle);
    throw InputError(c.origin, 0, "ends", b);
  }
  if (c.window) {
    const double tol = 0.5 * trial.dt;
    if (std::abs((*c.window)[0] - w0) > tol || std::abs((*c.window)[1] - w1) > tol) {
      char b[320];
      std::snprintf(b, sizeof b,
                    "the window [%.9g, %.9g] s is not the played drive's: its span [%.9g, %.9g] s less the lead-in "
                    "and the settle is [%.9g, %.9g] s (leave record.window out: the drive sets it)",
                    (*c.window)[0], (*c.window)[1], trial.t0, t_last, w0, w1);
      throw InputError(c.origin, c.window_line, "record.window", b);
    }
  }
  c.window = std::array<double, 2>{w0, w1};
  return trial;
}

}  // namespace shaketraj
