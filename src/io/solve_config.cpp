#include "shaketraj/io/solve_config.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "io/config_blocks.hpp"
#include "io/drive_config.hpp"
#include "io/record_config.hpp"
#include "io/solve_config_node.hpp"
#include "io/weights_config.hpp"
#include "io/yaml_node.hpp"
#include "number_text.hpp"
#include "shaketraj/models/table_model.hpp"
#include "shaketraj/problems/seismic_specimen.hpp"
#include "shaketraj/problems/seismic_valve.hpp"

namespace shaketraj {

namespace {}  // namespace

namespace detail {

void tableJobFromNode(const ConfigNode& root, SolveConfig& c, bool check_specimen_step) {
  c.table = detail::parseTableBlock(root.child("table"));
  const std::optional<detail::SpecimenBlock> specimen = detail::readJobSpecimen(root, c.table);
  SeismicProblemSpec& pr = c.problem;
  pr.table = c.table.params;
  const TableParams& p = pr.table;

  if (root.has("prepare")) {
    const ConfigNode m = root.child("prepare");
    c.motion = detail::parseMotionWeights(m);
    if (m.has("rest_tail"))
      m.child("rest_tail")
          .fail("a solve plays the ground at rest after its window for ends.settle seconds (docs/config.md)");
  }
  if (root.has("ends")) detail::parseEndsBlock(root.child("ends"), c.ends, pr.end_layer);

  // Defaults: the bounds are the table's, with 2% of the stroke kept as a margin.
  pr.u_max = p.u_max;
  pr.stroke = 0.98 * p.x0;
  if (root.has("bounds")) {
    const detail::BoundsSpec b = detail::parseBoundsBlock(root.child("bounds"));
    const detail::ConfigNode bn = root.child("bounds");
    if (b.u_max) {
      if (*b.u_max > p.u_max)
        bn.child("u_max").fail("exceeds the table's spool limit u_max = " + detail::numberText(p.u_max) + " m");
      pr.u_max = *b.u_max;
    }
    if (b.stroke) {
      if (!(*b.stroke < p.x0))
        bn.child("stroke").fail("must be below the table's half stroke x0 = " + detail::numberText(p.x0) +
                                " m (the chambers close at |x| = x0)");
      pr.stroke = *b.stroke;
    }
    pr.pressure_bounds = b.pressures;
  }

  if (root.has("weights")) {
    const detail::ResolvedWeights w = detail::resolveWeights(detail::parseWeights(root.child("weights")), p);
    pr.Q = w.Q;
    pr.R = w.R;
    pr.P1 = w.P1;
    pr.P1_valve = w.P1_valve;
    pr.P1_specimen = w.P1_specimen;
    pr.base_shear_weight = w.base_shear;
    c.weight_design = w.design;
  } else {
    // the documented defaults of SeismicProblemSpec, P1 = are
    try {
      pr.P1 = areTerminalWeight(p, pr.Q, pr.R);
      if (p.valve_tau > 0.0) pr.P1_valve = valveTerminalWeight(p, pr.Q, pr.R);
    } catch (const std::exception& e) {
      root.child("table").fail(std::string("the default terminal weight P1 (the ARE of the table's mid-stroke "
                                           "linearisation) has no solution for this table: ") +
                               e.what() + "; give weights.P1 (docs/config.md)");
    }
    if (!p.specimen.empty()) {
      try {
        pr.P1_specimen = specimenTerminalWeight(p, pr.Q, pr.R, pr.base_shear_weight);
      } catch (const std::exception& e) {
        root.child("specimen").fail(std::string("P1: are with the specimen's modes: ") + e.what());
      }
    }
  }

  if (root.has("initial_state")) {
    const detail::ConfigNode x0 = root.child("initial_state");
    if (!x0.isSequence() || x0.size() != 4) x0.fail("expected [x, v, dP, sP] in m, m/s, Pa, Pa");
    for (int i = 0; i < 4; ++i) pr.x0(i) = x0.at(static_cast<std::size_t>(i)).asNumber();
    c.initial_state = pr.x0;
    if (std::abs(pr.x0(0)) >= pr.stroke) x0.at(0).fail("the initial position is outside the stroke bound");
    const double span = p.Ps - p.Pr;
    if (std::abs(pr.x0(2) + pr.x0(3)) > span || std::abs(pr.x0(3) - pr.x0(2)) > span)
      x0.fail("the initial chamber pressures (Ps + Pr +- dP + sP)/2 are outside [Pr, Ps]");
  }

  if (root.has("solver")) {
    std::string method;
    c.solver = detail::parseSeismicSolverBlock(root.child("solver"), method);
    if (p.valve_tau > 0.0 && c.solver.method != SeismicSolverOptions::Method::Pronto)
      root.child("solver").child("method").fail(
          "the table has a spool lag (valve_tau > 0): its problem is solved by PRONTO only (method: pronto)");
  }
  if (specimen) {
    if (!specimenModesCompiled(p.specimen.size())) root.child("specimen").fail(specimenModesMessage(p.specimen.size()));
  }
  if (specimen && check_specimen_step) {
    // the fixed-step methods must resolve every mode (SeismicSolverOptions::steps_per_mode_period)
    const double per = c.solver.steps_per_mode_period;
    if (c.solver.method == SeismicSolverOptions::Method::Pronto && c.solver.pronto.backend == ProntoBackend::Discrete) {
      const double step = p.valve_tau > 0.0
                              ? std::min(c.solver.pronto.discrete.step, p.valve_tau / c.solver.valve_lag_steps)
                              : c.solver.pronto.discrete.step;
      detail::checkSpecimenResolved(*specimen, step, per, "solver.discretization.step");
    } else if (c.solver.method == SeismicSolverOptions::Method::Ipopt) {
      detail::checkSpecimenResolved(*specimen, c.solver.ipopt.grid_dt, per, "solver.grid_dt");
    }
  }
  if (root.has("output")) c.output_directory = detail::parseOutputBlock(root.child("output"));
  if (root.has("drive")) {
    const detail::DriveSpec d = detail::parseDriveBlock(root.child("drive"), p.u_max);
    c.drive_rate_hz = d.rate_hz;
    c.drive_scaling = d.scaling;
  }
}

SolveConfig solveConfigFromNode(const ConfigNode& root, const std::vector<const char*>& extra_keys,
                                const ConfigNode* record, bool check_specimen_step) {
  std::vector<const char*> keys = {"table", "specimen",      "prepare", "weights", "bounds",
                                   "ends",  "initial_state", "solver",  "output",  "drive"};
  if (!record) keys.push_back("record");
  keys.insert(keys.end(), extra_keys.begin(), extra_keys.end());
  if (root.has("motion"))  // one name for the eq. 13 block in every job (docs/config.md)
    root.child("motion").fail("the eq. 13 weights are the 'prepare:' block, in every job (docs/config.md)");
  root.requireMapWithKeys(keys);
  SolveConfig c;
  c.origin = root.file();
  tableJobFromNode(root, c, check_specimen_step);

  const ConfigNode record_node = record ? *record : root.child("record");
  c.record = record ? detail::parseRecordSpec(record_node, {"name"}) : detail::parseRecordSpec(record_node);
  {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(c.record.path, ec))
      record_node.child("path").fail("no such record file: '" + c.record.path +
                                     "' (relative paths are looked up beside the config, then in the "
                                     "working directory)");
  }
  c.window = c.record.window;
  if (c.window) c.window_line = record_node.child("window").line();
  c.record.window.reset();  // the record is read whole; the window is the solve's (windowProblem)
  return c;
}

}  // namespace detail

SolveConfig loadSolveConfig(const std::string& path) {
  return detail::solveConfigFromNode(detail::ConfigNode::loadFile(path));
}

SolveConfig parseSolveConfig(const std::string& yaml_text, const std::string& origin) {
  return detail::solveConfigFromNode(detail::ConfigNode::loadText(yaml_text, origin));
}

Accelerogram windowProblem(SolveConfig& config, const Accelerogram& record) {
  try {
    return windowSeismic(config, record);
  } catch (const std::invalid_argument& e) {
    throw InputError(config.origin, config.window_line, "record.window", e.what());
  }
}

}  // namespace shaketraj
