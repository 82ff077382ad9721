#pragma once
// Internal: the `weights:` block of a solve config (paper eq. 14, docs/problems.md), SI units,
// states (x, v, dP, sP) in that order.
//
//   weights:
//     Q: [q_x, q_v, q_dP, q_sP]     # the diagonal, each >= 0; or a 4x4 matrix (rows),
//                                   # symmetric and positive semidefinite
//     R: 1.0e6                      # > 0 [1/m^2]
//     P1: are                       # default; or a 4x4 symmetric PSD matrix
//     base_shear: 1.0               # with a specimen: its base shear's weight, relative to Q's dP entry
// or, designed as in the paper (pole placement, then inverse optimal control):
//   weights:
//     design:
//       poles: [-18.85, [-161.66, 164.93]]   # a number is a real pole [1/s]; [re, im] is
//                                            # the conjugate pair re +- i im; 3 poles in all
//     P1: are
// `design: {}` (or design with the keys position_bandwidth_hz, oil_column_damping,
// oil_column_frequency_ratio of TablePoleOptions instead of poles) uses the default poles.
// Every error is an InputError naming the file, the line and the key.

#include <Eigen/Core>
#include <complex>
#include <optional>
#include <string>
#include <vector>

#include "io/yaml_node.hpp"
#include "shaketraj/models/table_params.hpp"
#include "shaketraj/problems/weights_design.hpp"

namespace shaketraj::detail {

/// The parsed `weights:` block, not yet tied to a table.
struct WeightSpec {
  bool designed = false;                         ///< design: {...} instead of Q and R
  Eigen::Matrix4d Q = Eigen::Matrix4d::Zero();   ///< explicit Q (SI)
  double R = 0;                                  ///< explicit R [1/m^2]
  std::vector<std::complex<double>> poles;       ///< design poles [1/s]; empty = the defaults
  TablePoleOptions pole_options;                 ///< for the default poles
  bool P1_are = true;                            ///< P1: are (the default)
  Eigen::Matrix4d P1 = Eigen::Matrix4d::Zero();  ///< explicit P1 (SI)
  ConfigLocation at;                             ///< the weights block (or its Q) for resolve errors
  ConfigLocation design_at;                      ///< weights.design(.poles)
  double base_shear = 1.0;                       ///< weights.base_shear: a specimen's base shear weight (relative)
};

/// The weights of eq. 14 for one table, SI.
struct ResolvedWeights {
  Eigen::Matrix4d Q = Eigen::Matrix4d::Zero();
  double R = 0;
  Eigen::Matrix4d P1 = Eigen::Matrix4d::Zero();
  /// P1: are on a table with a spool lag: the lifted problem's (valveTerminalWeight).
  std::optional<Eigen::Matrix<double, 5, 5>> P1_valve;
  /// P1: are on a table carrying a specimen: the specimen problem's (specimenTerminalWeight).
  std::optional<Eigen::MatrixXd> P1_specimen;
  double base_shear = 1.0;  ///< relative weight of a specimen's base shear (SeismicProblemSpec::base_shear_weight)
  std::optional<TableWeightDesign> design;  ///< the placement and inverse-optimal reports, when designed
};

/// Parses and validates the `weights:` node (sizes, symmetry, Q >= 0, R > 0, poles in the
/// open left half plane and 3 of them).
WeightSpec parseWeights(const ConfigNode& weights);

/// Q, R (explicit or designed) and P1 (given or `are`) for the table `p`. A design that
/// fails (an infeasible inverse problem) or an ARE without a stabilising solution is an
/// InputError at the key that asked for it.
ResolvedWeights resolveWeights(const WeightSpec& spec, const TableParams& p,
                               const TableWeightDesignOptions& options = {});

}  // namespace shaketraj::detail
