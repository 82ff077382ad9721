#pragma once
/// \file weights_design.hpp
/// Cost weights designed as in the paper (§V.B, docs/problems.md): a state feedback by pole
/// placement on the eq. 11 linearisation, then the inverse optimal control problem — find
/// Q >= 0, R > 0, P > 0 for which that gain is the LQR gain — as an LMI solved with CSDP.
///
/// Conventions: single input, u = -K x, LQR cost  int x'Qx + u'Ru dt, K = R^-1 B'P.
/// SI units in and out. Internally every computation runs on the scaled system
/// x = D x_s, u = s_u u_s (SystemScaling; for the table D = tableStateScale, s_u = u_max),
/// because the table's matrices mix entries from 1e-6 to 1e12.

#include <Eigen/Core>
#include <complex>
#include <string>
#include <vector>

#include "shaketraj/models/table_params.hpp"

namespace shaketraj {

/// Nominal magnitudes: x = diag(state) x_s, u = input u_s. An empty `state` means no
/// scaling (all ones).
struct SystemScaling {
  Eigen::VectorXd state;  ///< nominal magnitude of each state [SI unit of the state]
  double input = 1.0;     ///< nominal magnitude of the input [SI unit of the input]
};

/// The table's scaling: states (x0, no-load speed, Ps - Pr, Ps - Pr), input u_max.
SystemScaling tableScaling(const TableParams& p);

// ---------------------------------------------------------------------------------------
// Pole placement on the controllable subspace
// ---------------------------------------------------------------------------------------

/// Options of placePoles().
struct PolePlacementOptions {
  /// A Krylov direction whose new component is below this fraction of ||A_s||_F (scaled
  /// system) ends the controllable subspace [-].
  double controllability_tolerance = 1e-10;
};

/// A placed single-input state feedback u = -K x.
struct PolePlacementResult {
  Eigen::RowVectorXd K;                   ///< the gain, SI (u = -K x)
  int controllable_dimension = 0;         ///< dimension of the controllable subspace
  Eigen::VectorXcd requested_poles;       ///< as requested [1/s]
  Eigen::VectorXcd closed_loop_poles;     ///< eigenvalues of the controllable part of A - BK [1/s]
  Eigen::VectorXcd uncontrollable_poles;  ///< the modes left as they are (all stable) [1/s]
  double max_relative_pole_error = 0;     ///< max over requested p of min |lambda - p| / |p|
  /// One line: the poles placed, the modes left, the accuracy.
  std::string briefReport() const;
};

/// Places the poles of the controllable part of (A, B): Kalman controllable decomposition
/// (orthonormal Krylov/Arnoldi basis of the scaled system, so the controllable part is in
/// upper Hessenberg form), then Ackermann's formula in that basis, where the
/// controllability matrix is triangular. The uncontrollable modes are left as they are and
/// reported; for the table it is the pressure-sum mode sP (paper §IV.C), so 3 poles are
/// placed out of 4 and K has no sP component.
///
/// `poles` must have exactly `controllable_dimension` entries, all in the open left half
/// plane, complex ones in conjugate pairs [1/s]. Throws std::invalid_argument with a
/// message saying which condition failed (wrong count, pole not in the open left half
/// plane, unpaired complex pole, an uncontrollable mode that is not stable, i.e. (A, B)
/// not stabilisable, or sizes that do not match).
PolePlacementResult placePoles(const Eigen::MatrixXd& A, const Eigen::VectorXd& B,
                               const std::vector<std::complex<double>>& poles, const SystemScaling& scaling = {},
                               const PolePlacementOptions& options = {});

/// Default closed-loop poles of a table (the paper gives none). A control engineer's
/// choice for a position-controlled hydraulic actuator: a real position-loop pole at
/// -2 pi f_pos, and the oil-column pair moved, at its natural frequency omega (paper eq. 11),
/// to a well-damped ratio: omega (-zeta +- i sqrt(1 - zeta^2)).
struct TablePoleOptions {
  double position_bandwidth_hz = 3.0;       ///< position-loop pole frequency f_pos [Hz]
  double oil_column_frequency_ratio = 1.0;  ///< closed-loop oil-column frequency / omega [-]
  double oil_column_damping = 0.7;          ///< closed-loop oil-column damping ratio zeta [-]
};

/// The default poles of TablePoleOptions for the table `p`: {-2 pi f_pos, oil-column pair}.
/// For table A (omega = 230.94 rad/s, 36.76 Hz): -18.850, -161.66 +- 164.93 i [1/s].
std::vector<std::complex<double>> defaultTablePoles(const TableParams& p, const TablePoleOptions& options = {});

/// |1 + K (i omega I - A)^-1 B|, the return difference of the loop broken at the input.
/// Kalman (1964): a stabilising single-input gain is LQR-optimal for some Q >= 0 only if
/// this is >= 1 at every frequency. Computed on the scaled system. `omega` [rad/s].
double returnDifference(const Eigen::MatrixXd& A, const Eigen::VectorXd& B, const Eigen::RowVectorXd& K, double omega,
                        const SystemScaling& scaling = {});

// ---------------------------------------------------------------------------------------
// Inverse optimal control
// ---------------------------------------------------------------------------------------

/// Why solveInverseOptimalControl() stopped.
enum class InverseOptimalStatus {
  kOptimal,        ///< K is the LQR gain of the returned (Q, R), Q > 0 (margin > 0)
  kSingularQ,      ///< K is the LQR gain only for a singular Q >= 0 (margin ~ 0 within tolerance)
  kInfeasible,     ///< no Q >= 0, R > 0 makes K the LQR gain (return-difference condition fails)
  kSolverFailure,  ///< CSDP did not solve the LMI (see message and csdp_return_code)
};

/// Name of a status ("optimal", "singular_Q", "infeasible", "solver_failure").
const char* toString(InverseOptimalStatus s);

/// Options of solveInverseOptimalControl().
struct InverseOptimalOptions {
  int max_iterations = 100;                  ///< CSDP interior-point iterations at most
  double tolerance = 1e-8;                   ///< CSDP relative feasibility and duality-gap tolerance
  double margin_tolerance = 1e-7;            ///< |margin| below this times ||Q_s||_F counts as 0 (singular Q) [-]
  bool verbose = false;                      ///< let CSDP print its iteration log (printlevel 1, to stdout)
  double controllability_tolerance = 1e-10;  ///< as in PolePlacementOptions [-]
};

/// Weights that make a given gain LQR-optimal.
struct InverseOptimalResult {
  InverseOptimalStatus status = InverseOptimalStatus::kSolverFailure;
  std::string message;             ///< why it stopped, in words
  Eigen::MatrixXd Q;               ///< state weight, SI (symmetric, >= 0 when converged())
  double R = 0;                    ///< input weight, SI: R = 1 / s_u^2 (unit weight on the scaled input)
  Eigen::MatrixXd P;               ///< the LQR Riccati solution, SI (> 0 when converged())
  Eigen::RowVectorXd K_recovered;  ///< R^-1 B'P, SI
  double gain_mismatch = 0;        ///< ||K_recovered - K|| / ||K||
  /// The optimal t of the LMI: lambda_min(Q_cc) / (trace P_cc + R_s) on the controllable
  /// part of the scaled system; > 0 for Q > 0, < 0 when no Q >= 0 exists (how far from it) [-].
  double margin = 0;
  double min_eigenvalue_Q = 0;  ///< smallest eigenvalue of Q_s / R_s (scaled system) [-]
  double min_eigenvalue_P = 0;  ///< smallest eigenvalue of P_s / R_s (scaled system) [-]
  /// sdp() return code; -1 when CSDP was not called. (CSDP's sdp() does not return its
  /// iteration count; `verbose` shows the iteration log.)
  int csdp_return_code = -1;
  double primal_objective = 0;  ///< CSDP primal objective
  double dual_objective = 0;    ///< CSDP dual objective (= -margin at the solution)
  double relative_gap = 0;      ///< CSDP relative duality gap
  /// True for kOptimal and kSingularQ: K is the LQR gain of (Q, R).
  bool converged() const {
    return status == InverseOptimalStatus::kOptimal || status == InverseOptimalStatus::kSingularQ;
  }
  /// One line: status, margin, eigenvalue bounds, CSDP's return code.
  std::string briefReport() const;
  /// Several lines: the above plus Q, R, P and the CSDP figures.
  std::string fullReport() const;
};

/// Finds Q >= 0, R > 0, P > 0 with K = R^-1 B'P the LQR gain of (A, B, Q, R), u = -Kx.
///
/// With A_cl = A - BK, the ARE with B'P = RK is  Q = -(A_cl'P + P A_cl) - K'RK  (substitute
/// PB = K'R in the ARE), linear in (P, R). In the coordinates of the Kalman controllable decomposition of
/// the scaled system, A_cl is block triangular and the controllable block Q_cc depends on
/// P_cc alone, while Q_uu can be given any value through P_uu (the uncontrollable modes
/// are stable). So the LMI runs on the controllable part, with CSDP:
///     maximise t  s.t.  Q_cc(P_cc, r) >= t I,  P_cc >= 0,  r >= 0,
///                       b_c'P_cc = r K_c,  trace P_cc + r = 1.
/// The two equalities are eliminated by an orthonormal affine parametrisation, so
/// B'P = rK holds to rounding; the normalisation makes the feasible set compact, t > 0
/// gives Q > 0 and t < 0 proves that no Q >= 0 exists. The result is rescaled to r = 1,
/// extended to the uncontrollable coordinates (P_cu from b_c'P_cu = K_u with the coupling
/// Q_cu least squares, Q_uu = t I when Q_cu = 0, P_uu from a Lyapunov equation), Q is
/// recomputed from P (so P solves the ARE of (Q, R) to rounding), and converted to SI.
///
/// Never throws for a gain that cannot be explained: a closed loop that is not stable,
/// K B <= 0, or a negative margin give kInfeasible with the reason. Throws
/// std::invalid_argument only for sizes that do not match.
InverseOptimalResult solveInverseOptimalControl(const Eigen::MatrixXd& A, const Eigen::VectorXd& B,
                                                const Eigen::RowVectorXd& K, const SystemScaling& scaling = {},
                                                const InverseOptimalOptions& options = {});

// ---------------------------------------------------------------------------------------
// The table's weights
// ---------------------------------------------------------------------------------------

/// The terminal weight "are": the stabilising ARE solution of the eq. 11 linearisation
/// (transformed states x, v, dP, sP) with the weights Q, R, SI units.
Eigen::Matrix4d areTerminalWeight(const TableParams& p, const Eigen::Matrix4d& Q, double R);

/// Options of designTableWeights().
struct TableWeightDesignOptions {
  TablePoleOptions poles;          ///< default poles, used when none are given
  PolePlacementOptions placement;  ///< pole placement
  InverseOptimalOptions inverse;   ///< inverse optimal control (CSDP)
};

/// Pole placement, inverse optimal control and the ARE terminal weight for a table.
struct TableWeightDesign {
  PolePlacementResult placement;                 ///< the placed gain
  InverseOptimalResult inverse;                  ///< the weights that explain it
  Eigen::Matrix4d Q = Eigen::Matrix4d::Zero();   ///< state weight, SI (valid when inverse.converged())
  double R = 0;                                  ///< input weight [1/m^2] (valid when inverse.converged())
  Eigen::Matrix4d P1 = Eigen::Matrix4d::Zero();  ///< areTerminalWeight(Q, R) (valid when inverse.converged())
};

/// Designs (Q, R, P1) for the table `p` from closed-loop `poles` on the eq. 11
/// linearisation (transformed states; empty `poles` = defaultTablePoles). Pole errors
/// throw as in placePoles(); an unexplainable gain is reported in `inverse.status`.
TableWeightDesign designTableWeights(const TableParams& p, const std::vector<std::complex<double>>& poles = {},
                                     const TableWeightDesignOptions& options = {});

}  // namespace shaketraj
