#include "shaketraj/problems/weights_design.hpp"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "problems/csdp_lmi.hpp"
#include "shaketraj/core/riccati.hpp"
#include "shaketraj/models/linearization.hpp"
#include "shaketraj/models/shaketable.hpp"

namespace shaketraj {

namespace {

// The system of the public functions on the scaled variables x = D x_s, u = s_u u_s.
struct ScaledSystem {
  Eigen::VectorXd d;  // D
  double su = 1.0;
  Eigen::MatrixXd A;  // D^-1 A D
  Eigen::VectorXd b;  // D^-1 B s_u
};

ScaledSystem scaleSystem(const Eigen::MatrixXd& A, const Eigen::VectorXd& B, const SystemScaling& s, const char* who) {
  const Eigen::Index n = A.rows();
  if (n == 0 || A.cols() != n) throw std::invalid_argument(std::string(who) + ": A must be square and not empty");
  if (B.size() != n) throw std::invalid_argument(std::string(who) + ": B must have as many rows as A");
  ScaledSystem S;
  S.d = s.state.size() == 0 ? Eigen::VectorXd::Ones(n) : s.state;
  if (S.d.size() != n)
    throw std::invalid_argument(std::string(who) + ": the state scaling must have one entry per state");
  if (!(S.d.array() > 0).all() || !S.d.allFinite() || !(s.input > 0) || !std::isfinite(s.input))
    throw std::invalid_argument(std::string(who) + ": scaling magnitudes must be positive and finite");
  S.su = s.input;
  S.A = S.d.cwiseInverse().asDiagonal() * A * S.d.asDiagonal();
  S.b = S.d.cwiseInverse().asDiagonal() * B * S.su;
  return S;
}

std::string formatPole(std::complex<double> p) {
  std::ostringstream s;
  s.precision(5);
  s << p.real();
  if (p.imag() != 0) s << (p.imag() > 0 ? "+" : "-") << std::abs(p.imag()) << "i";
  return s.str();
}

std::string formatPoles(const Eigen::VectorXcd& v) {
  std::string out = "{";
  for (Eigen::Index i = 0; i < v.size(); ++i) out += (i ? ", " : "") + formatPole(v(i));
  return out + "}";
}

// For each requested pole the nearest unused eigenvalue; max relative distance.
double maxRelativeMismatch(const Eigen::VectorXcd& requested, const Eigen::VectorXcd& actual) {
  std::vector<bool> used(static_cast<std::size_t>(actual.size()), false);
  double worst = 0;
  for (Eigen::Index i = 0; i < requested.size(); ++i) {
    Eigen::Index best = -1;
    double bd = 0;
    for (Eigen::Index j = 0; j < actual.size(); ++j) {
      if (used[static_cast<std::size_t>(j)]) continue;
      const double dist = std::abs(actual(j) - requested(i));
      if (best < 0 || dist < bd) {
        best = j;
        bd = dist;
      }
    }
    if (best < 0) return std::numeric_limits<double>::infinity();
    used[static_cast<std::size_t>(best)] = true;
    worst = std::max(worst, bd / std::abs(requested(i)));
  }
  return worst;
}

double minEigenvalue(const Eigen::MatrixXd& S) {
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(S, Eigen::EigenvaluesOnly).eigenvalues().minCoeff();
}

// Symmetric basis element l of the orthonormal (Frobenius) basis of symmetric n x n
// matrices, ordered (0,0), (0,1), ..., (0,n-1), (1,1), ...
Eigen::MatrixXd symmetricFromCoefficients(const Eigen::VectorXd& w, Eigen::Index n) {
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(n, n);
  Eigen::Index l = 0;
  for (Eigen::Index a = 0; a < n; ++a)
    for (Eigen::Index b = a; b < n; ++b, ++l) {
      if (a == b)
        P(a, a) = w(l);
      else
        P(a, b) = P(b, a) = w(l) / std::numbers::sqrt2;
    }
  return P;
}

// Kalman controllable decomposition of the scaled system by Arnoldi with
// re-orthogonalisation: T = [Tc Tu] orthogonal, Tc an orthonormal basis of the Krylov
// space of (A_s, b_s) (the controllable subspace), on which A_s is upper Hessenberg H
// and b_s = beta Tc e1. Tu completes the basis (the uncontrollable coordinates).
struct ControllableDecomposition {
  Eigen::MatrixXd T;
  Eigen::Index nc = 0;
  Eigen::MatrixXd H;  // nc x nc
  double beta = 0;
};

ControllableDecomposition decompose(const ScaledSystem& S, double relative_tolerance) {
  const Eigen::Index n = S.A.rows();
  ControllableDecomposition c;
  c.beta = S.b.norm();
  Eigen::MatrixXd V = Eigen::MatrixXd::Zero(n, n);
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  if (c.beta == 0) {
    c.T = Eigen::MatrixXd::Identity(n, n);
    return c;
  }
  V.col(0) = S.b / c.beta;
  const double tol = relative_tolerance * S.A.norm();
  c.nc = n;
  for (Eigen::Index k = 0; k < n; ++k) {
    Eigen::VectorXd w = S.A * V.col(k);
    for (int pass = 0; pass < 2; ++pass)
      for (Eigen::Index j = 0; j <= k; ++j) {
        const double h = V.col(j).dot(w);
        H(j, k) += h;
        w -= h * V.col(j);
      }
    if (k + 1 == n) break;
    const double h = w.norm();
    if (h <= tol) {
      c.nc = k + 1;
      break;
    }
    H(k + 1, k) = h;
    V.col(k + 1) = w / h;
  }
  c.H = H.topLeftCorner(c.nc, c.nc);
  c.T = V;
  if (c.nc < n) {
    Eigen::HouseholderQR<Eigen::MatrixXd> qr(V.leftCols(c.nc));
    const Eigen::MatrixXd Qfull = qr.householderQ() * Eigen::MatrixXd::Identity(n, n);
    c.T.rightCols(n - c.nc) = Qfull.rightCols(n - c.nc);
  }
  return c;
}

Eigen::MatrixXd symmetrize(const Eigen::MatrixXd& M) { return 0.5 * (M + M.transpose()); }

}  // namespace

SystemScaling tableScaling(const TableParams& p) {
  SystemScaling s;
  s.state = tableStateScale(p);
  s.input = p.u_max;
  return s;
}

// ---------------------------------------------------------------------------------------

std::string PolePlacementResult::briefReport() const {
  std::ostringstream s;
  s << "pole placement: placed " << formatPoles(closed_loop_poles) << " on the " << controllable_dimension
    << "-dimensional controllable subspace (max relative pole error " << max_relative_pole_error << ")";
  if (uncontrollable_poles.size() > 0) s << "; uncontrollable modes left at " << formatPoles(uncontrollable_poles);
  return s.str();
}

PolePlacementResult placePoles(const Eigen::MatrixXd& A, const Eigen::VectorXd& B,
                               const std::vector<std::complex<double>>& poles, const SystemScaling& scaling,
                               const PolePlacementOptions& options) {
  const ScaledSystem S = scaleSystem(A, B, scaling, "placePoles");
  const Eigen::Index n = S.A.rows();
  const double beta = S.b.norm();
  if (beta == 0) throw std::invalid_argument("placePoles: B is zero; no pole can be moved");

  const ControllableDecomposition dec = decompose(S, options.controllability_tolerance);
  const Eigen::Index nc = dec.nc;
  const Eigen::MatrixXd Tc = dec.T.leftCols(nc);
  const Eigen::MatrixXd& Hc = dec.H;

  PolePlacementResult res;
  res.controllable_dimension = static_cast<int>(nc);
  if (nc < n) {
    const Eigen::MatrixXd Tu = dec.T.rightCols(n - nc);
    res.uncontrollable_poles = (Tu.transpose() * S.A * Tu).eigenvalues();
    for (Eigen::Index i = 0; i < res.uncontrollable_poles.size(); ++i)
      if (!(res.uncontrollable_poles(i).real() < 0))
        throw std::invalid_argument("placePoles: (A, B) is not stabilisable: the uncontrollable mode " +
                                    formatPole(res.uncontrollable_poles(i)) + " 1/s is not stable");
  }

  // The request.
  if (static_cast<Eigen::Index>(poles.size()) != nc) {
    std::string m = "placePoles: expected " + std::to_string(nc) + " poles (the dimension of the controllable subspace";
    if (nc < n) m += "; the uncontrollable modes " + formatPoles(res.uncontrollable_poles) + " 1/s stay where they are";
    throw std::invalid_argument(m + "), got " + std::to_string(poles.size()));
  }
  std::vector<bool> paired(poles.size(), false);
  for (std::size_t i = 0; i < poles.size(); ++i) {
    const std::complex<double> p = poles[i];
    if (!std::isfinite(p.real()) || !std::isfinite(p.imag()) || !(p.real() < 0))
      throw std::invalid_argument("placePoles: pole " + formatPole(p) +
                                  " is not in the open left half plane (real part must be < 0)");
  }
  // Real factors of the characteristic polynomial: (H - pI) or (H^2 - 2 Re p H + |p|^2 I).
  Eigen::MatrixXd phi = Eigen::MatrixXd::Identity(nc, nc);
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(nc, nc);
  for (std::size_t i = 0; i < poles.size(); ++i) {
    if (paired[i]) continue;
    const std::complex<double> p = poles[i];
    if (p.imag() == 0) {
      phi = phi * (Hc - p.real() * I);
      paired[i] = true;
      continue;
    }
    std::size_t mate = poles.size();
    for (std::size_t j = i + 1; j < poles.size() && mate == poles.size(); ++j)
      if (!paired[j] && std::abs(poles[j] - std::conj(p)) <= 1e-12 * std::abs(p)) mate = j;
    if (mate == poles.size())
      throw std::invalid_argument("placePoles: complex pole " + formatPole(p) +
                                  " has no conjugate partner (a real gain places conjugate pairs)");
    paired[i] = paired[mate] = true;
    phi = phi * (Hc * Hc - 2.0 * p.real() * Hc + std::norm(p) * I);
  }
  // Ackermann, K = e_n' C^-1 phi(H): in the Arnoldi basis C = [b, Hb, ...] is upper
  // triangular with diagonal beta h21 h32 ..., so only its last diagonal entry is needed.
  double cnn = beta;
  for (Eigen::Index k = 0; k + 1 < nc; ++k) cnn *= Hc(k + 1, k);
  const Eigen::RowVectorXd Kh = phi.row(nc - 1) / cnn;
  const Eigen::RowVectorXd Ks = Kh * Tc.transpose();
  res.K = S.su * Ks * S.d.cwiseInverse().asDiagonal();

  res.requested_poles.resize(nc);
  for (Eigen::Index i = 0; i < nc; ++i) res.requested_poles(i) = poles[static_cast<std::size_t>(i)];
  Eigen::MatrixXd Hcl = Hc;
  Hcl.row(0) -= beta * Kh;
  res.closed_loop_poles = Hcl.eigenvalues();
  res.max_relative_pole_error = maxRelativeMismatch(res.requested_poles, res.closed_loop_poles);
  return res;
}

namespace {

// defaultTablePoles on the table's linearisation L.
std::vector<std::complex<double>> defaultPolesOf(const TableLinearization& L, const TablePoleOptions& o) {
  if (!(o.position_bandwidth_hz > 0) || !(o.oil_column_frequency_ratio > 0) || !(o.oil_column_damping > 0) ||
      !(o.oil_column_damping < 1))
    throw std::invalid_argument(
        "defaultTablePoles: need position_bandwidth_hz > 0, oil_column_frequency_ratio > 0 and 0 < "
        "oil_column_damping < 1");
  const double w = o.oil_column_frequency_ratio * L.omega;
  const double z = o.oil_column_damping;
  const std::complex<double> pair(-z * w, w * std::sqrt(1.0 - z * z));
  return {std::complex<double>(-2.0 * std::numbers::pi * o.position_bandwidth_hz, 0.0), pair, std::conj(pair)};
}

}  // namespace

std::vector<std::complex<double>> defaultTablePoles(const TableParams& p, const TablePoleOptions& o) {
  return defaultPolesOf(linearizeAtMidStroke(p), o);
}

double returnDifference(const Eigen::MatrixXd& A, const Eigen::VectorXd& B, const Eigen::RowVectorXd& K, double omega,
                        const SystemScaling& scaling) {
  const ScaledSystem S = scaleSystem(A, B, scaling, "returnDifference");
  if (K.size() != S.A.rows()) throw std::invalid_argument("returnDifference: K must have one entry per state");
  const Eigen::RowVectorXd Ks = K * S.d.asDiagonal() / S.su;
  const Eigen::Index n = S.A.rows();
  const Eigen::MatrixXcd M =
      std::complex<double>(0.0, omega) * Eigen::MatrixXcd::Identity(n, n) - S.A.cast<std::complex<double>>();
  const Eigen::VectorXcd x = M.partialPivLu().solve(S.b.cast<std::complex<double>>());
  return std::abs(1.0 + (Ks.cast<std::complex<double>>() * x)(0));
}

// ---------------------------------------------------------------------------------------

const char* toString(InverseOptimalStatus s) {
  switch (s) {
    case InverseOptimalStatus::kOptimal:
      return "optimal";
    case InverseOptimalStatus::kSingularQ:
      return "singular_Q";
    case InverseOptimalStatus::kInfeasible:
      return "infeasible";
    case InverseOptimalStatus::kSolverFailure:
      return "solver_failure";
  }
  return "unknown";
}

std::string InverseOptimalResult::briefReport() const {
  std::ostringstream s;
  s << "inverse optimal control: " << toString(status) << " (margin " << margin << ", min eig Q_s " << min_eigenvalue_Q
    << ", min eig P_s " << min_eigenvalue_P << ", gain mismatch " << gain_mismatch << ", CSDP code " << csdp_return_code
    << "): " << message;
  return s.str();
}

std::string InverseOptimalResult::fullReport() const {
  std::ostringstream s;
  s.precision(10);
  s << briefReport() << "\n";
  if (csdp_return_code >= 0)
    s << "CSDP: " << detail::csdpReturnCodeText(csdp_return_code) << ", primal objective " << primal_objective
      << ", dual objective " << dual_objective << ", relative gap " << relative_gap << "\n";
  const Eigen::IOFormat fmt(10, 0, ", ", "\n", "  [", "]");
  if (Q.size() > 0) s << "Q (SI) =\n" << Q.format(fmt) << "\nR (SI) = " << R << "\nP (SI) =\n" << P.format(fmt) << "\n";
  if (K_recovered.size() > 0) s << "K = R^-1 B'P (SI) =\n" << K_recovered.format(fmt) << "\n";
  return s.str();
}

namespace {

// The LMI on the controllable part (A_cc_cl = A_cc - b_c K_c, b_c, K_c), unknowns (P, r):
//   max t  s.t.  Q(P, r) = -(A'P + P A) - r K'K >= t I,  P >= 0,  r >= 0,
//                b'P = r K,  trace P + r = 1.
// The equalities are eliminated: w = (svec P, r) = w0 + N theta, N an orthonormal
// null-space basis, so b'P = rK holds to rounding whatever CSDP returns.
struct ControllableLmiResult {
  Eigen::MatrixXd P;  // with trace P + r = 1
  double r = 0;
  double t_normalised = 0;  // lambda_min(Q(P, r)), the LMI's margin
  detail::LmiSolution sol;
};

Eigen::MatrixXd lyapunovQ(const Eigen::MatrixXd& Acl, const Eigen::MatrixXd& P, const Eigen::RowVectorXd& K, double r) {
  const Eigen::MatrixXd X = Acl.transpose() * P;
  // Symmetrised: the outer-product update rounds (i,j) and (j,i) differently.
  return symmetrize(-(X + X.transpose()) - r * (K.transpose() * K));
}

ControllableLmiResult solveControllableLmi(const Eigen::MatrixXd& Acl, const Eigen::VectorXd& b,
                                           const Eigen::RowVectorXd& K, const InverseOptimalOptions& options) {
  const Eigen::Index n = Acl.rows();
  const Eigen::Index N = n * (n + 1) / 2;
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n + 1, N + 1);
  for (Eigen::Index l = 0; l < N; ++l) {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(N);
    e(l) = 1.0;
    const Eigen::MatrixXd El = symmetricFromCoefficients(e, n);
    M.block(0, l, n, 1) = El * b;
    M(n, l) = El.trace();
  }
  M.block(0, N, n, 1) = -K.transpose();
  M(n, N) = 1.0;
  Eigen::VectorXd g = Eigen::VectorXd::Zero(n + 1);
  g(n) = 1.0;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  svd.setThreshold(1e-12);
  const Eigen::VectorXd w0 = svd.solve(g);
  const Eigen::MatrixXd Nul = svd.matrixV().rightCols(N + 1 - svd.rank());
  const Eigen::Index m = Nul.cols();

  auto blocksOf = [&](const Eigen::VectorXd& w) {
    const Eigen::MatrixXd P = symmetricFromCoefficients(w.head(N), n);
    return std::vector<Eigen::MatrixXd>{lyapunovQ(Acl, P, K, w(N)), P, Eigen::MatrixXd::Constant(1, 1, w(N))};
  };
  detail::LmiProblem lmi;
  using detail::LmiBlockKind;
  lmi.blocks = {{static_cast<int>(n), LmiBlockKind::Dense},
                {static_cast<int>(n), LmiBlockKind::Dense},
                {1, LmiBlockKind::Diagonal}};
  lmi.F0 = blocksOf(w0);
  for (Eigen::Index j = 0; j < m; ++j) lmi.F.push_back(blocksOf(Nul.col(j)));
  lmi.F.push_back({-Eigen::MatrixXd::Identity(n, n), Eigen::MatrixXd::Zero(n, n), Eigen::MatrixXd::Zero(1, 1)});
  lmi.c = Eigen::VectorXd::Zero(m + 1);
  lmi.c(m) = -1.0;  // maximise t

  detail::LmiSolverOptions so;
  so.max_iterations = options.max_iterations;
  so.tolerance = options.tolerance;
  so.print_level = options.verbose ? 1 : 0;
  ControllableLmiResult out;
  out.sol = detail::solveLmi(lmi, so);
  const Eigen::VectorXd w = w0 + Nul * out.sol.y.head(m);
  out.r = w(N);
  out.P = symmetricFromCoefficients(w.head(N), n);
  // The margin of the point CSDP returned, recomputed from (P, r) rather than read from y.
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(lyapunovQ(Acl, out.P, K, out.r), Eigen::EigenvaluesOnly);
  out.t_normalised = es.eigenvalues().minCoeff();
  return out;
}

}  // namespace

InverseOptimalResult solveInverseOptimalControl(const Eigen::MatrixXd& A, const Eigen::VectorXd& B,
                                                const Eigen::RowVectorXd& K, const SystemScaling& scaling,
                                                const InverseOptimalOptions& options) {
  const ScaledSystem S = scaleSystem(A, B, scaling, "solveInverseOptimalControl");
  const Eigen::Index n = S.A.rows();
  if (K.size() != n) throw std::invalid_argument("solveInverseOptimalControl: K must have one entry per state");
  InverseOptimalResult res;
  res.status = InverseOptimalStatus::kInfeasible;
  if (!K.allFinite()) {
    res.message = "the gain is not finite";
    return res;
  }
  const Eigen::RowVectorXd Ks = K * S.d.asDiagonal() / S.su;
  const Eigen::MatrixXd Acl = S.A - S.b * Ks;

  // Necessary conditions, checked first so that their failure is named.
  const double max_re = Acl.eigenvalues().real().maxCoeff();
  if (!(max_re < 0)) {
    res.message = "the closed loop A - BK is not stable (an eigenvalue has real part " + std::to_string(max_re) +
                  " 1/s); an LQR gain always stabilises";
    return res;
  }
  const double KB = Ks.dot(S.b);
  if (!(KB > 0)) {
    res.message = "K B = " + std::to_string(KB) +
                  " <= 0 (scaled); an LQR gain has K B = B'PB/R > 0 (the closed-loop poles must lie left of the "
                  "open-loop ones on average)";
    return res;
  }

  // In the coordinates z = T' x_s of the controllable decomposition, A_cl is block upper
  // triangular and Q_cc = -(A_cc_cl'P_cc + P_cc A_cc_cl) - r K_c'K_c involves P_cc alone.
  // Q_uu can be given any value through P_uu (A_uu is stable), so a Q >= 0 (> 0) exists iff
  // the controllable part admits one: the LMI runs there. (On the whole space the trace
  // normalisation would let P escape into the uncontrollable block with r -> 0 and t = 0.)
  const ControllableDecomposition dec = decompose(S, options.controllability_tolerance);
  const Eigen::Index nc = dec.nc, nu = n - nc;
  const Eigen::MatrixXd& T = dec.T;
  const Eigen::MatrixXd Az = T.transpose() * Acl * T;
  const Eigen::VectorXd bz = T.transpose() * S.b;
  const Eigen::RowVectorXd Kz = Ks * T;
  const Eigen::MatrixXd Acc = Az.topLeftCorner(nc, nc);
  const Eigen::VectorXd bc = bz.head(nc);
  const Eigen::RowVectorXd Kc = Kz.head(nc);

  const ControllableLmiResult lmi = solveControllableLmi(Acc, bc, Kc, options);
  res.csdp_return_code = lmi.sol.return_code;
  res.primal_objective = lmi.sol.primal_objective;
  res.dual_objective = lmi.sol.dual_objective;
  res.relative_gap = lmi.sol.relative_gap;
  res.margin = lmi.t_normalised;
  if (!lmi.sol.solved()) {
    res.status = InverseOptimalStatus::kSolverFailure;
    res.message = "CSDP: " + detail::csdpReturnCodeText(lmi.sol.return_code);
    return res;
  }
  if (!(lmi.r > 0)) {
    res.message = "the best weights have R = 0: no Q >= 0, R > 0 makes K the LQR gain";
    return res;
  }
  // Rescale to R_s = r = 1.
  const Eigen::MatrixXd Pcc = lmi.P / lmi.r;
  const double t = lmi.t_normalised / lmi.r;
  const Eigen::MatrixXd Qcc = lyapunovQ(Acc, Pcc, Kc, 1.0);
  const double qtol = options.margin_tolerance * Qcc.norm();
  if (t > qtol) {
    res.status = InverseOptimalStatus::kOptimal;
    res.message = "K is the LQR gain of (Q, R) with Q > 0";
  } else if (t >= -qtol) {
    res.status = InverseOptimalStatus::kSingularQ;
    res.message = "K is the LQR gain of (Q, R) only for a singular Q >= 0 (the return difference touches 1)";
  } else {
    res.status = InverseOptimalStatus::kInfeasible;
    res.message = "no Q >= 0 makes K the LQR gain: the best Q has smallest eigenvalue " + std::to_string(t) +
                  " (scaled, R = 1); Kalman's return-difference condition |1 + K(jwI - A)^-1 B| >= 1 fails";
  }

  // The uncontrollable block. P_cu: b_c'P_cu = K_u (so that B'P = K) with the coupling Q_cu
  // as small as possible in least squares (Q_cu = 0 when the modes are decoupled, as the
  // table's sP is). Q_uu = t I + Q_uc (Q_cc - t/2 I)^-1 Q_cu gives Q >= t/2 I, and Q's
  // smallest eigenvalue is t when Q_cu = 0: the uncontrollable modes get the margin as
  // their weight (it does not change K). P_uu follows from the uu block of the Lyapunov
  // equation.
  Eigen::MatrixXd Pz = Eigen::MatrixXd::Zero(n, n);
  Pz.topLeftCorner(nc, nc) = Pcc;
  if (nu > 0) {
    const Eigen::MatrixXd Acu = Az.topRightCorner(nc, nu);
    const Eigen::MatrixXd Auu = Az.bottomRightCorner(nu, nu);
    const Eigen::RowVectorXd Ku = Kz.tail(nu);
    // vec(A_cc'X + X A_uu) = (I kron A_cc' + A_uu' kron I) vec(X); constraint (I kron b_c') vec(X) = K_u'.
    const Eigen::Index nx = nc * nu;
    Eigen::MatrixXd L(nx, nx), C(nu, nx);
    const Eigen::MatrixXd Iu = Eigen::MatrixXd::Identity(nu, nu), Ic = Eigen::MatrixXd::Identity(nc, nc);
    for (Eigen::Index i = 0; i < nu; ++i)
      for (Eigen::Index j = 0; j < nu; ++j)
        L.block(i * nc, j * nc, nc, nc) = Iu(i, j) * Acc.transpose() + Auu(j, i) * Ic;
    C.setZero();
    for (Eigen::Index i = 0; i < nu; ++i) C.block(i, i * nc, 1, nc) = bc.transpose();
    const Eigen::MatrixXd rhsM = -(Pcc * Acu + Kc.transpose() * Ku);  // Q_cu = 0 target
    const Eigen::VectorXd rhs = Eigen::Map<const Eigen::VectorXd>(rhsM.data(), nx);
    // Equality-constrained least squares through the KKT system.
    Eigen::MatrixXd KKT = Eigen::MatrixXd::Zero(nx + nu, nx + nu);
    KKT.topLeftCorner(nx, nx) = L.transpose() * L;
    KKT.topRightCorner(nx, nu) = C.transpose();
    KKT.bottomLeftCorner(nu, nx) = C;
    Eigen::VectorXd kr(nx + nu);
    kr << L.transpose() * rhs, Ku.transpose();
    const Eigen::VectorXd x = KKT.fullPivLu().solve(kr);
    const Eigen::MatrixXd Pcu = Eigen::Map<const Eigen::MatrixXd>(x.data(), nc, nu);
    const Eigen::MatrixXd Qcu = -(Acc.transpose() * Pcu + Pcc * Acu + Pcu * Auu) - Kc.transpose() * Ku;
    Eigen::MatrixXd Quu = std::max(t, 0.0) * Iu;
    if (Qcu.norm() > 0 && res.converged()) {
      const Eigen::MatrixXd Mcc = Qcc - (0.5 * std::max(t, 0.0) - qtol) * Ic;
      Quu += Qcu.transpose() * Mcc.ldlt().solve(Qcu);
    }
    // A_uu'P_uu + P_uu A_uu + (Q_uu + K_u'K_u + A_cu'P_cu + P_cu'A_cu) = 0.
    const Eigen::MatrixXd Cuu = symmetrize(Quu + Ku.transpose() * Ku + Acu.transpose() * Pcu + Pcu.transpose() * Acu);
    Pz.topRightCorner(nc, nu) = Pcu;
    Pz.bottomLeftCorner(nu, nc) = Pcu.transpose();
    Pz.bottomRightCorner(nu, nu) = solveLyapunov(Auu, Cuu);
  }
  const Eigen::MatrixXd Ps = symmetrize(T * Pz * T.transpose());
  const Eigen::MatrixXd Qs = lyapunovQ(Acl, Ps, Ks, 1.0);
  res.min_eigenvalue_Q = minEigenvalue(Qs);
  res.min_eigenvalue_P = minEigenvalue(Ps);

  const Eigen::MatrixXd Dinv = S.d.cwiseInverse().asDiagonal();
  res.Q = Dinv * Qs * Dinv;
  res.P = Dinv * Ps * Dinv;
  res.R = 1.0 / (S.su * S.su);
  res.K_recovered = (B.transpose() * res.P) / res.R;
  res.gain_mismatch = (res.K_recovered - K).norm() / K.norm();
  return res;
}

// ---------------------------------------------------------------------------------------

namespace {

// areTerminalWeight on the table's linearisation L, scaled by sc.
Eigen::Matrix4d areWeightOf(const TableLinearization& L, const SystemScaling& sc, const Eigen::Matrix4d& Q, double R) {
  if (!(R > 0)) throw std::invalid_argument("areTerminalWeight: R must be positive");
  const ScaledSystem S = scaleSystem(L.A, L.B, sc, "areTerminalWeight");
  // The ARE on the scaled system (Q_s = D Q D, R_s = s_u^2 R), converted back: the SI
  // Hamiltonian spans 1e-12..1e18.
  const Eigen::MatrixXd Qs = S.d.asDiagonal() * Q * S.d.asDiagonal();
  const Eigen::MatrixXd Rs = Eigen::MatrixXd::Constant(1, 1, R * S.su * S.su);
  const Eigen::MatrixXd Ps = solveContinuousAre(S.A, S.b, Qs, Rs);
  const Eigen::MatrixXd Dinv = S.d.cwiseInverse().asDiagonal();
  // Exactly symmetric: a cost weight (rounding noise of the zero x-sP couplings is not).
  return symmetrize(Dinv * Ps * Dinv);
}

}  // namespace

Eigen::Matrix4d areTerminalWeight(const TableParams& p, const Eigen::Matrix4d& Q, double R) {
  return areWeightOf(linearizeAtMidStroke(p), tableScaling(p), Q, R);
}

TableWeightDesign designTableWeights(const TableParams& p, const std::vector<std::complex<double>>& poles,
                                     const TableWeightDesignOptions& options) {
  // the eq. 11 linearisation, once, for the default poles, the placement, the inverse
  // problem and the terminal weight
  const TableLinearization L = linearizeAtMidStroke(p);
  const SystemScaling sc = tableScaling(p);
  TableWeightDesign d;
  d.placement = placePoles(L.A, L.B, poles.empty() ? defaultPolesOf(L, options.poles) : poles, sc, options.placement);
  d.inverse = solveInverseOptimalControl(L.A, L.B, d.placement.K, sc, options.inverse);
  if (d.inverse.converged()) {
    d.Q = d.inverse.Q;
    d.R = d.inverse.R;
    d.P1 = areWeightOf(L, sc, d.Q, d.R);
  }
  return d;
}

}  // namespace shaketraj
