#include "shaketraj/models/table_summary.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cstdio>
#include <numbers>
#include <sstream>

#include "shaketraj/models/orifice_flow.hpp"
#include "shaketraj/models/shaketable.hpp"

namespace shaketraj {

namespace {

ModalFrequency modalOf(const std::complex<double>& z) {
  const double w = std::abs(z);
  return {w / (2.0 * std::numbers::pi), w > 0.0 ? -z.real() / w : 0.0};
}

// A complex value counts as oscillatory when its imaginary part is above this fraction of its
// modulus (a pair, not a rounding split of a real one).
constexpr double kOscillatory = 1e-6;

// The eigenvalues, oscillatory modes and anti-resonances of the test system's linearisation,
// in the model's scaled states (the matrices mix 1e-6 to 1e12 in SI).
void coupledModes(const TableParams& p, TableSummary& s) {
  const TestSystemLinearization L = linearizeTestSystem(p);
  const Eigen::Index n = L.A.rows();
  Eigen::VectorXd d(n);
  d.head<4>() = tableStateScale(p);
  if (L.table_states == 5) d(4) = p.u_max;
  for (int i = 0; i < p.specimen.size(); ++i) {
    const SpecimenMode& q = p.specimen.modes[static_cast<std::size_t>(i)];
    const double y = p.Ap * (p.Ps - p.Pr) / q.stiffness();
    d(L.table_states + 2 * i) = y;
    d(L.table_states + 2 * i + 1) = q.omega() * y;
  }
  const Eigen::MatrixXd As = d.cwiseInverse().asDiagonal() * L.A * d.asDiagonal();
  const Eigen::VectorXd Bs = d.cwiseInverse().asDiagonal() * L.B * p.u_max;
  const Eigen::RowVectorXd Cs = L.accel * d.asDiagonal();
  const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(As, false).eigenvalues();
  for (Eigen::Index i = 0; i < ev.size(); ++i) {
    const std::complex<double> z = ev(i);
    if (z.imag() < -kOscillatory * std::abs(z)) continue;
    s.coupled_eigenvalues.push_back(z.imag() > kOscillatory * std::abs(z) ? z : std::complex<double>(z.real(), 0.0));
    if (z.imag() > kOscillatory * std::abs(z)) s.coupled_modes.push_back(modalOf(z));
  }
  std::sort(s.coupled_eigenvalues.begin(), s.coupled_eigenvalues.end(),
            [](const auto& a, const auto& b) { return a.imag() > b.imag(); });
  // the zeros: finite generalised eigenvalues of the pencil ([A B; C 0], [I 0; 0 0])
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n + 1, n + 1), E = Eigen::MatrixXd::Zero(n + 1, n + 1);
  M.topLeftCorner(n, n) = As;
  M.topRightCorner(n, 1) = Bs;
  M.bottomLeftCorner(1, n) = Cs;
  E.topLeftCorner(n, n).setIdentity();
  Eigen::GeneralizedEigenSolver<Eigen::MatrixXd> ges(M, E, false);
  const Eigen::VectorXcd alpha = ges.alphas();
  const Eigen::VectorXd beta = ges.betas();
  const double scale = As.cwiseAbs().maxCoeff();
  for (Eigen::Index i = 0; i < alpha.size(); ++i) {
    if (!(std::abs(beta(i)) > 1e-12 * std::abs(alpha(i))) || beta(i) == 0.0) continue;  // at infinity
    const std::complex<double> z = alpha(i) / beta(i);
    if (!(std::abs(z) < 1e6 * scale)) continue;
    if (z.imag() > kOscillatory * std::abs(z)) s.anti_resonances.push_back(modalOf(z));
  }
  auto byFrequency = [](const ModalFrequency& a, const ModalFrequency& b) { return a.hz < b.hz; };
  std::sort(s.coupled_modes.begin(), s.coupled_modes.end(), byFrequency);
  std::sort(s.anti_resonances.begin(), s.anti_resonances.end(), byFrequency);
}

}  // namespace

TableSummary summarizeTable(const TableParams& p) {
  TableSummary s;
  const TableLinearization L = linearizeAtMidStroke(p);
  s.oil_column_hz = L.omega / (2.0 * 3.14159265358979323846);
  s.oil_column_damping = L.xi;
  s.eigenvalues = L.eigenvalues;
  s.valve_gain = L.e;
  s.laminar_slope = L.c;
  // No load, steady speed: dP = 0, so by symmetry P1 = P2 = (Ps + Pr)/2 and each open
  // port sees half the supply-return drop; the closed ports pass their leakage back.
  const OrificeFlow q(p.orifice);
  const double half = 0.5 * (p.Ps - p.Pr);
  s.no_load_flow = q(half, p.u_max) - q(half, -p.u_max);
  s.no_load_velocity = s.no_load_flow / p.Ap;
  s.force_capacity = p.Ap * (p.Ps - p.Pr);
  s.max_bare_acceleration = s.force_capacity / p.Mt;
  s.stroke = 2.0 * p.x0;
  s.total_moving_mass = p.Mt + p.specimen.totalMass();
  coupledModes(p, s);
  return s;
}

std::string formatTableSummary(const TableParams& p, const TableSummary& s, const std::string& name,
                               const std::string& specimen_name) {
  std::ostringstream o;
  char b[256];
  auto line = [&](const char* label, double v, const char* unit, const char* note = "") {
    std::snprintf(b, sizeof b, "  %-34s %14.6g %-10s %s\n", label, v, unit, note);
    o << b;
  };
  o << "Table" << (name.empty() ? "" : ": " + name) << "\n";
  o << "Parameters\n";
  line("moving mass Mt", p.Mt, "kg");
  line("piston area Ap", p.Ap, "m^2");
  line("half stroke x0", p.x0, "m");
  line("bulk modulus kappa", p.kappa, "Pa");
  line("leakage Kl", p.Kl, "m^3/(s Pa)");
  line("supply / return Ps", p.Ps, "Pa");
  line("                Pr", p.Pr, "Pa");
  line("spool stroke u_max", p.u_max, "m");
  line("port width w", p.orifice.w, "m");
  line("discharge coefficient Cd", p.orifice.Cd, "-");
  line("oil density rho", p.orifice.rho, "kg/m^3");
  line("viscosity nu", p.orifice.nu, "m^2/s");
  line("transition Reynolds Rtr", p.orifice.Rtr, "-");
  line("clearance area A_leak", p.orifice.A_leak, "m^2");
  line("area blend half width delta", p.orifice.delta, "m");
  line("tanh sharpness alpha", p.orifice.alpha, "1/Pa");
  line("spool lag valve_tau", p.valve_tau, "s", p.valve_tau > 0 ? "" : "(none: the spool follows its command)");
  line("valve delay valve_delay", p.valve_delay, "s", p.valve_delay > 0 ? "" : "(none)");
  o << "Derived\n";
  line("oil-column frequency", s.oil_column_hz, "Hz", "(mid-stroke, paper eq. 11)");
  line("oil-column damping ratio", s.oil_column_damping, "-");
  line("no-load flow at full opening", s.no_load_flow * 60000.0, "L/min");
  line("no-load velocity limit", s.no_load_velocity, "m/s");
  line("force capacity Ap (Ps - Pr)", s.force_capacity, "N");
  line("bare-table acceleration limit", s.max_bare_acceleration / 9.80665, "g");
  line("stroke (total)", s.stroke, "m");
  line("valve flow gain (eq. 11 e)", s.valve_gain, "Pa/(m s)");
  if (p.valve_tau > 0)
    line("spool corner frequency", 1.0 / (2.0 * 3.14159265358979323846 * p.valve_tau), "Hz", "(1/(2 pi valve_tau))");
  o << "Eigenvalues of the mid-stroke linearisation [1/s]\n";
  for (const auto& ev : s.eigenvalues) {
    std::snprintf(b, sizeof b, "  %14.6g %+14.6gi\n", ev.real(), ev.imag());
    o << b;
  }
  if (!p.specimen.empty()) {
    o << "Specimen" << (specimen_name.empty() ? "" : ": " + specimen_name) << "\n";
    for (std::size_t i = 0; i < p.specimen.modes.size(); ++i) {
      const SpecimenMode& q = p.specimen.modes[i];
      std::snprintf(b, sizeof b, "  mode %-3zu %10.6g kg  %10.6g Hz  damping %.4g  (k %.6g N/m, c %.6g N s/m)\n", i + 1,
                    q.mass, q.frequency, q.damping, q.stiffness(), q.dampingCoefficient());
      o << b;
    }
    line("moving mass with the specimen", s.total_moving_mass, "kg", "(Mt + modal masses)");
    o << "Coupled modes of table and specimen (mid-stroke linearisation)\n";
    for (const ModalFrequency& m : s.coupled_modes) {
      std::snprintf(b, sizeof b, "  %12.6g Hz   damping %.4g\n", m.hz, m.damping);
      o << b;
    }
    o << "Anti-resonances: where the table acceleration's response to the spool dips\n";
    for (const ModalFrequency& m : s.anti_resonances) {
      std::snprintf(b, sizeof b, "  %12.6g Hz   damping %.4g\n", m.hz, m.damping);
      o << b;
    }
  }
  return o.str();
}

}  // namespace shaketraj
