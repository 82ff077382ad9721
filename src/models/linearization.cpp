#include "shaketraj/models/linearization.hpp"

#include <Eigen/Dense>
#include <cmath>

#include "shaketraj/models/orifice_flow.hpp"

namespace shaketraj {

TableLinearization linearizeAtMidStroke(const TableParams& p) {
  TableLinearization L;
  const OrificeFlow q(p.orifice);
  // Each port sees half the supply-return drop at the mid-stroke equilibrium.
  const FlowJet<double> j = q.eval<1>(0.5 * (p.Ps + p.Pr) - p.Pr, 0.0);
  const double g = p.kappa / (p.Ap * p.x0);
  L.a = p.Ap / p.Mt;
  L.b = p.kappa / p.x0;
  L.d = g * p.Kl;
  L.c = g * 2.0 * j.Q_P;
  L.e = g * 2.0 * j.Q_x;
  L.A_chamber << 0, 1, 0, 0,  //
      0, 0, L.a, -L.a,        //
      0, -L.b, -(L.c + L.d), L.d, 0, L.b, L.d, -(L.c + L.d);
  L.B_chamber << 0, 0, L.e, -L.e;
  L.T << 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, -1, 0, 0, 1, 1;
  L.A = L.T * L.A_chamber * L.T.inverse();
  L.B = L.T * L.B_chamber;
  L.omega = std::sqrt(2.0 * p.kappa * p.Ap / (p.x0 * p.Mt));
  const double a1 = L.c + 2.0 * L.d;
  L.xi = a1 / (2.0 * L.omega);
  const std::complex<double> root = std::sqrt(std::complex<double>(8.0 * L.a * L.b - a1 * a1, 0.0));
  L.eigenvalues = {std::complex<double>(0.0, 0.0), 0.5 * (-a1 + std::complex<double>(0, 1) * root),
                   0.5 * (-a1 - std::complex<double>(0, 1) * root), std::complex<double>(-L.c, 0.0)};
  return L;
}

TestSystemLinearization linearizeTestSystem(const TableParams& p) {
  const TableLinearization L = linearizeAtMidStroke(p);
  TestSystemLinearization S;
  const bool lag = p.valve_tau > 0.0;
  const int nb = lag ? 5 : 4, N = p.specimen.size(), n = nb + 2 * N;
  S.table_states = nb;
  S.A.setZero(n, n);
  S.B.setZero(n);
  S.A.topLeftCorner<4, 4>() = L.A;
  if (lag) {
    S.A.block<4, 1>(0, 4) = L.B;
    S.A(4, 4) = -1.0 / p.valve_tau;
    S.B(4) = 1.0 / p.valve_tau;
  } else {
    S.B.head<4>() = L.B;
  }
  // a = (Ap dP + sum_i k_i y_i + c_i z_i)/Mt; y_i' = z_i; z_i' = -(k_i y_i + c_i z_i)/m_i - a
  S.accel.setZero(n);
  S.accel(2) = p.Ap / p.Mt;
  for (int i = 0; i < N; ++i) {
    const SpecimenMode& q = p.specimen.modes[static_cast<std::size_t>(i)];
    S.accel(nb + 2 * i) = q.stiffness() / p.Mt;
    S.accel(nb + 2 * i + 1) = q.dampingCoefficient() / p.Mt;
  }
  S.A.row(1) = S.accel;
  for (int i = 0; i < N; ++i) {
    const SpecimenMode& q = p.specimen.modes[static_cast<std::size_t>(i)];
    const int r = nb + 2 * i;
    S.A(r, r + 1) = 1.0;
    S.A.row(r + 1) = -S.accel;
    S.A(r + 1, r) -= q.omega() * q.omega();
    S.A(r + 1, r + 1) -= 2.0 * q.damping * q.omega();
  }
  return S;
}

}  // namespace shaketraj
