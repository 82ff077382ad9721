#pragma once
/// \file riccati_ode.hpp
/// The time-varying LQR Riccati differential equation, integrated backward by CVODES and
/// stored for evaluation at any t.
///
///   -P' = A'P + PA - (PB + S) R^-1 (B'P + S') + Q,   P(tf) = P_T,
///   K(t) = R^-1 (B(t)' P(t) + S(t)'),   u = -K x (the regulator of PRONTO's projection
///   uses u = mu + K (alpha - x)),
/// with A(t), B(t), Q(t), R(t) and the cross weight S(t) (x'Su in the cost) from a callback
/// (for PRONTO: the linearisation along the current trajectory).
///
/// Numerics. The table's P spans many decades in SI (states ~0.25 m ... 2e7 Pa, input
/// ~1.5e-3 m), so the equation is integrated for the scaled P_s = D P D with D the state
/// scale and the input scaled by its own scale Du (A_s = D^-1 A D, B_s = D^-1 B Du,
/// Q_s = D Q D, R_s = Du R Du, S_s = D S Du; then K = Du K_s D^-1). The unknowns are the
/// n(n+1)/2 entries of the upper triangle of P_s, so P stays exactly symmetric; the
/// Jacobian of the right-hand side (E -> -(A_cl'E + E A_cl), A_cl = A_s - B_s K_s) is
/// analytic. CVODES BDF runs from tf down to t0 (tout < t0 after reset) in single steps;
/// each step's P_s and its exact slope are stored, so P(t) is the cubic Hermite
/// interpolant of trajectory.hpp on the integrator's steps.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <functional>

#include "shaketraj/solvers/integrator.hpp"
#include "shaketraj/solvers/trajectory.hpp"

namespace shaketraj {

/// Coefficients of the LQ problem at one time, SI units. S may be left empty (no cross
/// term); the callback receives the matrices already sized (A n x n, B n x m, Q n x n,
/// R m x m, S n x m) and overwrites them.
struct LqrCoefficients {
  Eigen::MatrixXd A, B, Q, R, S;
};

/// Fills the coefficients at time t.
using LqrCoefficientFn = std::function<void(double t, LqrCoefficients& c)>;

/// Coefficients with constant weights Q, R around a time-varying linearisation A(t), B(t).
LqrCoefficientFn constantWeights(
    std::function<void(double, Eigen::Ref<Eigen::MatrixXd>, Eigen::Ref<Eigen::MatrixXd>)> AB, Eigen::MatrixXd Q,
    Eigen::MatrixXd R);

/// Settings of the backward Riccati integration.
struct RiccatiOptions {
  /// rtol; atol is per unit of the scale of P_s, max(max|P_T,s|, max|Q_s(tf)| tau) with
  /// tau = min(tf - t0, 1/||A_s(tf)||_inf), the time the system needs to respond: P grows
  /// from P_T at the rate Q, over at most that time before the dynamics take over.
  IntegratorOptions integrator{IntegratorOptions::Method::BDF, 1e-10, 1e-10};
};

/// A stored solution P(t) on [t0, tf]. Const evaluation is safe from several threads, each
/// with its own Workspace, provided the coefficient callback is (it is called by gain()).
class RiccatiSolution {
 public:
  /// Per-thread workspace of the evaluations (interval cursor, coefficient buffers).
  /// Buffers sized once by workspace(), so gain() allocates nothing after the first call
  /// (it runs in every right-hand side evaluation of a closed-loop simulation).
  struct Workspace {
    HermiteTrajectory::Cursor cursor;
    LqrCoefficients c;
    Eigen::VectorXd packed;
    Eigen::MatrixXd Ps, Bs, Rs, Ss, Ks;
    Eigen::LLT<Eigen::MatrixXd> llt;
  };

  RiccatiSolution() = default;
  RiccatiSolution(HermiteTrajectory packed, Eigen::VectorXd state_scale, Eigen::VectorXd input_scale,
                  LqrCoefficientFn coefficients, IntegratorStats stats);

  /// First time [s].
  double initialTime() const { return packed_.initialTime(); }
  /// Last time [s].
  double finalTime() const { return packed_.finalTime(); }
  /// Number of states.
  int stateDimension() const { return static_cast<int>(D_.size()); }
  /// Number of inputs.
  int inputDimension() const { return static_cast<int>(Du_.size()); }

  /// P(t) [SI].
  void cost(double t, Eigen::Ref<Eigen::MatrixXd> P, Workspace& w) const;
  Eigen::MatrixXd cost(double t) const;
  /// K(t) = R^-1 (B'P + S') [SI], from the stored P and the coefficient callback at t (which
  /// must therefore stay valid as long as the solution is used).
  void gain(double t, Eigen::Ref<Eigen::MatrixXd> K, Workspace& w) const;
  Eigen::MatrixXd gain(double t) const;

  /// The stored upper triangle of the scaled P_s, column by column, on the integrator's steps.
  const HermiteTrajectory& scaledPacked() const { return packed_; }
  /// CVODES counters of the sweep.
  const IntegratorStats& stats() const { return stats_; }
  Workspace workspace() const;

 private:
  HermiteTrajectory packed_;
  Eigen::VectorXd D_, Du_;
  LqrCoefficientFn coeffs_;
  IntegratorStats stats_;
};

/// Integrates the Riccati equation backward from P(tf) = P_T to t0.
/// Throws IntegrationError (time, CVODES call, flag) on failure, and std::invalid_argument
/// on inconsistent sizes or an R that is not positive definite.
RiccatiSolution solveRiccati(const LqrCoefficientFn& coefficients, const Eigen::Ref<const Eigen::MatrixXd>& P_T,
                             double t0, double tf, const Eigen::Ref<const Eigen::VectorXd>& state_scale,
                             const Eigen::Ref<const Eigen::VectorXd>& input_scale, const RiccatiOptions& options = {});

}  // namespace shaketraj
