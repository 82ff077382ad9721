#include "shaketraj/solvers/riccati_ode.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace shaketraj {

namespace {

Eigen::Index packedSize(Eigen::Index n) { return n * (n + 1) / 2; }

// Upper triangle, column by column: (0,0), (0,1), (1,1), (0,2), ...
void pack(const Eigen::Ref<const Eigen::MatrixXd>& P, Eigen::Ref<Eigen::VectorXd> p) {
  Eigen::Index k = 0;
  for (Eigen::Index j = 0; j < P.cols(); ++j)
    for (Eigen::Index i = 0; i <= j; ++i) p(k++) = P(i, j);
}
void unpack(const Eigen::Ref<const Eigen::VectorXd>& p, Eigen::Ref<Eigen::MatrixXd> P) {
  Eigen::Index k = 0;
  for (Eigen::Index j = 0; j < P.cols(); ++j)
    for (Eigen::Index i = 0; i <= j; ++i) P(i, j) = P(j, i) = p(k++);
}

LqrCoefficients sized(Eigen::Index n, Eigen::Index m) {
  LqrCoefficients c;
  c.A = Eigen::MatrixXd::Zero(n, n);
  c.B = Eigen::MatrixXd::Zero(n, m);
  c.Q = Eigen::MatrixXd::Zero(n, n);
  c.R = Eigen::MatrixXd::Identity(m, m);
  c.S = Eigen::MatrixXd::Zero(n, m);
  return c;
}

// The scaled coefficients of one time.
struct ScaledLqr {
  Eigen::MatrixXd A, B, Q, R, S;
  void from(const LqrCoefficients& c, const Eigen::VectorXd& D, const Eigen::VectorXd& Du) {
    const Eigen::VectorXd Di = D.cwiseInverse();
    A = Di.asDiagonal() * c.A * D.asDiagonal();
    B = Di.asDiagonal() * c.B * Du.asDiagonal();
    Q = D.asDiagonal() * c.Q * D.asDiagonal();
    R = Du.asDiagonal() * c.R * Du.asDiagonal();
    if (c.S.size() == 0)
      S = Eigen::MatrixXd::Zero(D.size(), Du.size());
    else
      S = D.asDiagonal() * c.S * Du.asDiagonal();
  }
};

// K_s = R_s^-1 (B_s' P_s + S_s').
void scaledGain(const ScaledLqr& s, const Eigen::MatrixXd& Ps, Eigen::MatrixXd& Ks, double t) {
  const Eigen::LLT<Eigen::MatrixXd> llt(s.R);
  if (llt.info() != Eigen::Success) {
    std::ostringstream m;
    m << "Riccati equation: R(t) is not positive definite at t = " << t << " s";
    throw std::invalid_argument(m.str());
  }
  Ks = llt.solve(s.B.transpose() * Ps + s.S.transpose());
}

class RiccatiRhs final : public OdeRhs {
 public:
  RiccatiRhs(const LqrCoefficientFn& fn, Eigen::VectorXd D, Eigen::VectorXd Du)
      : fn_(fn), D_(std::move(D)), Du_(std::move(Du)), c_(sized(D_.size(), Du_.size())), P_(D_.size(), D_.size()) {}

  void at(double t, const Eigen::Ref<const Eigen::VectorXd>& p) {
    fn_(t, c_);
    s_.from(c_, D_, Du_);
    unpack(p, P_);
    scaledGain(s_, P_, K_, t);
  }

  bool rhs(double t, const Eigen::Ref<const Eigen::VectorXd>& p, Eigen::Ref<Eigen::VectorXd> pdot) override {
    at(t, p);
    // P' = -(A'P + PA - (PB + S) K + Q), with (PB + S) K = K' R K symmetric.
    const Eigen::MatrixXd PB_S = P_ * s_.B + s_.S;
    const Eigen::MatrixXd F = s_.A.transpose() * P_ + P_ * s_.A - PB_S * K_ + s_.Q;
    // Only the upper triangle is kept; average it with the lower one (the two differ by
    // rounding only). Not in place: F + F' aliases.
    const Eigen::MatrixXd Fsym = -0.5 * (F + F.transpose());
    pack(Fsym, pdot);
    return pdot.allFinite();
  }

  bool jacobian(double t, const Eigen::Ref<const Eigen::VectorXd>& p, Eigen::Ref<Eigen::MatrixXd> J) override {
    at(t, p);
    const Eigen::MatrixXd Acl = s_.A - s_.B * K_;
    const Eigen::Index n = D_.size();
    Eigen::MatrixXd E = Eigen::MatrixXd::Zero(n, n), G(n, n);
    Eigen::Index col = 0;
    for (Eigen::Index j = 0; j < n; ++j)
      for (Eigen::Index i = 0; i <= j; ++i, ++col) {
        E.setZero();
        E(i, j) = E(j, i) = 1.0;
        G = -(Acl.transpose() * E + E * Acl);
        pack(G, J.col(col));
      }
    return J.allFinite();
  }

  double pScaleTime(double t0, double tf) {
    fn_(tf, c_);
    s_.from(c_, D_, Du_);
    const double a = s_.A.cwiseAbs().rowwise().sum().maxCoeff();  // ||A_s||_inf
    return a > 0 ? std::min(tf - t0, 1.0 / a) : tf - t0;
  }
  const ScaledLqr& scaled() const { return s_; }

 private:
  const LqrCoefficientFn& fn_;
  Eigen::VectorXd D_, Du_;
  LqrCoefficients c_;
  ScaledLqr s_;
  Eigen::MatrixXd P_, K_;
};

}  // namespace

LqrCoefficientFn constantWeights(
    std::function<void(double, Eigen::Ref<Eigen::MatrixXd>, Eigen::Ref<Eigen::MatrixXd>)> AB, Eigen::MatrixXd Q,
    Eigen::MatrixXd R) {
  return [AB = std::move(AB), Q = std::move(Q), R = std::move(R)](double t, LqrCoefficients& c) {
    AB(t, c.A, c.B);
    c.Q = Q;
    c.R = R;
    c.S.setZero();
  };
}

RiccatiSolution::RiccatiSolution(HermiteTrajectory packed, Eigen::VectorXd state_scale, Eigen::VectorXd input_scale,
                                 LqrCoefficientFn coefficients, IntegratorStats stats)
    : packed_(std::move(packed)),
      D_(std::move(state_scale)),
      Du_(std::move(input_scale)),
      coeffs_(std::move(coefficients)),
      stats_(stats) {}

RiccatiSolution::Workspace RiccatiSolution::workspace() const {
  Workspace w;
  w.c = sized(D_.size(), Du_.size());
  const Eigen::Index n = D_.size(), m = Du_.size();
  w.packed.resize(packedSize(n));
  w.Ps.resize(n, n);
  w.Bs.resize(n, m);
  w.Rs.resize(m, m);
  w.Ss.resize(n, m);
  w.Ks.resize(m, n);
  // Factorise something so that the LLT is fully initialised (its sized constructor leaves
  // the status unset, and the Workspace is copied).
  w.llt.compute(Eigen::MatrixXd::Identity(m, m));
  return w;
}

void RiccatiSolution::cost(double t, Eigen::Ref<Eigen::MatrixXd> P, Workspace& w) const {
  packed_.evaluate(t, w.packed, &w.cursor);
  unpack(w.packed, w.Ps);
  const Eigen::VectorXd Di = D_.cwiseInverse();
  // Entry by entry so that P is exactly symmetric (a product of diagonals rounds
  // (i,j) and (j,i) differently).
  for (Eigen::Index j = 0; j < P.cols(); ++j)
    for (Eigen::Index i = 0; i <= j; ++i) P(i, j) = P(j, i) = (Di(i) * Di(j)) * w.Ps(i, j);
}

Eigen::MatrixXd RiccatiSolution::cost(double t) const {
  Workspace w = workspace();
  Eigen::MatrixXd P(D_.size(), D_.size());
  cost(t, P, w);
  return P;
}

void RiccatiSolution::gain(double t, Eigen::Ref<Eigen::MatrixXd> K, Workspace& w) const {
  packed_.evaluate(t, w.packed, &w.cursor);
  unpack(w.packed, w.Ps);
  coeffs_(t, w.c);
  // K_s = R_s^-1 (B_s' P_s + S_s'), K = Du K_s D^-1 (see ScaledLqr), in the workspace.
  w.Bs.noalias() = D_.cwiseInverse().asDiagonal() * w.c.B * Du_.asDiagonal();
  w.Rs.noalias() = Du_.asDiagonal() * w.c.R * Du_.asDiagonal();
  w.Ks.noalias() = w.Bs.transpose() * w.Ps;
  if (w.c.S.size() != 0) {
    w.Ss.noalias() = D_.asDiagonal() * w.c.S * Du_.asDiagonal();
    w.Ks += w.Ss.transpose();
  }
  w.llt.compute(w.Rs);
  if (w.llt.info() != Eigen::Success) {
    std::ostringstream m;
    m << "RiccatiSolution::gain: R(t) is not positive definite at t = " << t << " s";
    throw std::invalid_argument(m.str());
  }
  w.llt.solveInPlace(w.Ks);
  K.noalias() = Du_.asDiagonal() * w.Ks * D_.cwiseInverse().asDiagonal();
}

Eigen::MatrixXd RiccatiSolution::gain(double t) const {
  Workspace w = workspace();
  Eigen::MatrixXd K(Du_.size(), D_.size());
  gain(t, K, w);
  return K;
}

RiccatiSolution solveRiccati(const LqrCoefficientFn& coefficients, const Eigen::Ref<const Eigen::MatrixXd>& P_T,
                             double t0, double tf, const Eigen::Ref<const Eigen::VectorXd>& state_scale,
                             const Eigen::Ref<const Eigen::VectorXd>& input_scale, const RiccatiOptions& options) {
  const Eigen::Index n = state_scale.size();
  if (P_T.rows() != n || P_T.cols() != n) throw std::invalid_argument("solveRiccati: P_T must be n x n");
  if (!(tf > t0)) throw std::invalid_argument("solveRiccati: need tf > t0");
  const Eigen::VectorXd D = state_scale, Du = input_scale;
  RiccatiRhs rhs(coefficients, D, Du);

  // Scaled, symmetrised terminal value.
  const Eigen::MatrixXd PTs = D.asDiagonal() * (0.5 * (P_T + P_T.transpose())) * D.asDiagonal();
  Eigen::VectorXd p(packedSize(n)), pdot(packedSize(n));
  pack(PTs, p);
  const double tau = rhs.pScaleTime(t0, tf);
  double pscale = std::max(PTs.cwiseAbs().maxCoeff(), rhs.scaled().Q.cwiseAbs().maxCoeff() * tau);
  if (!(pscale > 0)) throw std::invalid_argument("solveRiccati: P_T = 0 and Q(tf) = 0: the solution is P = 0");

  Integrator integ(Eigen::VectorXd::Constant(packedSize(n), pscale), options.integrator);
  integ.reset(rhs, tf, p);
  std::vector<double> times;
  std::vector<Eigen::VectorXd> values, slopes;
  auto record = [&](double t) {
    rhs.rhs(t, p, pdot);
    times.push_back(t);
    values.push_back(p);
    slopes.push_back(pdot);
  };
  record(tf);
  double t = tf;
  try {
    while (t > t0) {
      t = integ.step(t0, p);
      record(t);
    }
  } catch (const IntegrationError& e) {
    throw IntegrationError(
        std::string("Riccati equation (backward from t = ") + std::to_string(tf) + " s): " + e.what(), e.time(),
        e.flag());
  }
  HermiteTrajectory stored(static_cast<int>(packedSize(n)));
  stored.reserve(times.size());
  for (std::size_t k = times.size(); k-- > 0;) stored.append(times[k], values[k], slopes[k]);
  return RiccatiSolution(std::move(stored), D, Du, coefficients, integ.stats());
}

}  // namespace shaketraj
