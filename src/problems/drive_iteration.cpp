#include "shaketraj/problems/drive_iteration.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <unsupported/Eigen/FFT>

#include "shaketraj/models/table_model.hpp"
#include "shaketraj/problems/seismic_specimen.hpp"
#include "shaketraj/problems/seismic_valve.hpp"
#include "shaketraj/signal/butterworth.hpp"
#include "shaketraj/solvers/pronto.hpp"

namespace shaketraj {

const char* toString(DriveIterationOptions::Method m) {
  switch (m) {
    case DriveIterationOptions::Method::Model:
      return "model";
    case DriveIterationOptions::Method::Frf:
      return "frf";
  }
  return "unknown";
}

namespace {

using TableModel = ShaketableModel<double>;
using ValveModel = ShaketableValveModel<double>;

template <class M>
constexpr bool hasSpecimen() {
  return requires { M::modes; };
}

// One classical RK4 step per sample with the input held: the discrete PRONTO's step.
template <class M>
Eigen::MatrixXd heldResponse(const M& model, const typename M::State& x0, const std::vector<double>& u, double h) {
  using State = typename M::State;
  using Input = typename M::Input;
  typename M::Data d;
  const std::size_t n = u.size();
  Eigen::MatrixXd out(M::nx, static_cast<Eigen::Index>(n));
  State x = x0;
  auto f = [&](const State& s, const Input& ui) {
    model.calc(d, s, ui);
    return State(d.f);
  };
  for (std::size_t k = 0; k < n; ++k) {
    out.col(static_cast<Eigen::Index>(k)) = x;
    if (k + 1 == n) break;
    const Input uk(u[k]);
    const State k1 = f(x, uk), k2 = f(x + 0.5 * h * k1, uk), k3 = f(x + 0.5 * h * k2, uk), k4 = f(x + h * k3, uk);
    x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return out;
}

// The desired motion of eq. 13 at the trial's samples: rows x_d, v_d, a_c.
Eigen::MatrixXd desiredMotion(const ConsistentMotion& motion, double t0, double dt, std::size_t n) {
  Eigen::MatrixXd d(3, static_cast<Eigen::Index>(n));
  for (std::size_t k = 0; k < n; ++k) {
    const ConsistentMotion::Point q = motion.eval(t0 + static_cast<double>(k) * dt);
    d.col(static_cast<Eigen::Index>(k)) << q.x, q.v, q.a_c;
  }
  return d;
}

TrackingError trackingError(const std::vector<double>& x, const std::vector<double>& a,
                            const Eigen::MatrixXd& desired) {
  TrackingError e;
  const std::size_t n = x.size();
  double sa = 0.0, sx = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const auto kk = static_cast<Eigen::Index>(k);
    const double ea = a[k] - desired(2, kk), ex = x[k] - desired(0, kk);
    sa += ea * ea;
    sx += ex * ex;
    e.max_accel = std::max(e.max_accel, std::abs(ea));
    e.max_position = std::max(e.max_position, std::abs(ex));
  }
  e.rms_accel = std::sqrt(sa / static_cast<double>(n));
  e.rms_position = std::sqrt(sx / static_cast<double>(n));
  return e;
}

// Linear interpolation of samples y_k at t = k dt (clamped at the ends).
double sampleAt(const std::vector<double>& y, double dt, double t) {
  const double s = std::clamp(t / dt, 0.0, static_cast<double>(y.size() - 1));
  const auto i = std::min(static_cast<std::size_t>(s), y.size() - 2);
  const double w = s - static_cast<double>(i);
  return (1.0 - w) * y[i] + w * y[i + 1];
}

// The held inputs h_0..h_N-1 a DAC plays for the discrete back end's drive, which is linear
// over each step from u_k to u_k+1 (pronto_discrete.hpp): each step's mean, (u_k + u_k+1)/2,
// which gives the step the same impulse.
std::vector<double> heldInputs(const std::vector<double>& knots) {
  const std::size_t N = knots.size() - 1;
  std::vector<double> h(N);
  for (std::size_t k = 0; k < N; ++k) h[k] = 0.5 * (knots[k] + knots[k + 1]);
  return h;
}

// The model's prediction of a drive plus the disturbance: the table's trajectory view.
template <class M>
SeismicResult predictedTrajectory(const M& model, const typename M::State& x0, const std::vector<double>& drive,
                                  double dt, const TrialDisturbance& dist, const Eigen::MatrixXd& desired,
                                  const TableParams& p) {
  constexpr bool kValve = tableStatesOf<M>() == 5;
  const Eigen::MatrixXd X = heldResponse(model, x0, drive, dt);
  const std::size_t n = drive.size();
  const double k = p.Mt / p.Ap;
  SeismicResult r;
  auto& s = r.solution;
  s.t.resize(n);
  s.x.resize(n);
  s.u.resize(n);
  s.x_desired.resize(n);
  s.u_desired.resize(n);
  if (kValve) r.command = drive;
  double se_a = 0.0, se_x = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto ii = static_cast<Eigen::Index>(i);
    s.t[i] = static_cast<double>(i) * dt;
    // the model's table acceleration plus the disturbance's (with a specimen, dP alone is not it)
    const double aa = tableAccelerationOf(model, typename M::State(X.col(ii))) + dist.a[i];
    s.x[i] << X(0, ii) + dist.x[i], X(1, ii) + dist.v[i], X(2, ii) + k * dist.a[i], X(3, ii);
    s.u[i](0) = kValve ? X(4, ii) : drive[i];
    s.x_desired[i] << desired(0, ii), desired(1, ii), k * desired(2, ii), 0.0;
    s.u_desired[i].setZero();
    const double ad = desired(2, ii);
    r.accel_desired.push_back(ad);
    r.accel_achieved.push_back(aa);
    const double ea = aa - ad, ex = s.x[i](0) - desired(0, ii);
    se_a += ea * ea;
    se_x += ex * ex;
    r.window.max_accel_error = std::max(r.window.max_accel_error, std::abs(ea));
    r.window.max_position_error = std::max(r.window.max_position_error, std::abs(ex));
    r.max_abs_u = std::max(r.max_abs_u, std::abs(kValve ? drive[i] : s.u[i](0)));
    r.max_abs_x = std::max(r.max_abs_x, std::abs(s.x[i](0)));
  }
  if constexpr (hasSpecimen<M>()) {
    // the modes as the model predicts them (the disturbance has no mode components)
    constexpr int NB = M::nb, N = M::modes;
    SpecimenResponse& sp = r.specimen;
    for (auto* series : {&sp.y, &sp.z, &sp.y_desired, &sp.z_desired, &sp.accel})
      series->assign(N, std::vector<double>(n, 0.0));
    sp.base_shear.assign(n, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      const typename M::State xi = X.col(static_cast<Eigen::Index>(i));
      sp.base_shear[i] = model.specimenForce(xi);
      for (int m = 0; m < N; ++m) {
        const SpecimenMode& q = p.specimen.modes[static_cast<std::size_t>(m)];
        const auto mm = static_cast<std::size_t>(m);
        sp.y[mm][i] = xi(NB + 2 * m);
        sp.z[mm][i] = xi(NB + 2 * m + 1);
        sp.accel[mm][i] = -(q.stiffness() * sp.y[mm][i] + q.dampingCoefficient() * sp.z[mm][i]) / q.mass;
      }
    }
  }
  r.window_first = 0;
  r.window_last = n ? n - 1 : 0;
  r.window.samples = n;
  r.window.t_end = n ? s.t.back() : 0.0;
  r.window.rms_accel_error = std::sqrt(se_a / static_cast<double>(n));
  r.window.rms_position_error = std::sqrt(se_x / static_cast<double>(n));
  return r;
}

TrackingError errorOf(const SeismicResult& r) {
  TrackingError e;
  e.rms_accel = r.window.rms_accel_error;
  e.max_accel = r.window.max_accel_error;
  e.rms_position = r.window.rms_position_error;
  e.max_position = r.window.max_position_error;
  return e;
}

// d = measured - F(u_p) on model M (the table or the valve model), smoothed and filtered.
template <class M>
TrialDisturbance disturbanceOn(const M& model, const typename M::State& x0, const MeasuredTrial& trial,
                               const DriveIterationOptions& o, const Eigen::MatrixXd& desired, double k,
                               Eigen::MatrixXd* response = nullptr) {
  const std::size_t n = trial.size();
  const double dt = trial.dt;
  const Eigen::MatrixXd X = heldResponse(model, x0, trial.u, dt);
  std::vector<double> xp(n), ap(n);
  (void)k;
  for (std::size_t i = 0; i < n; ++i) {
    xp[i] = X(0, static_cast<Eigen::Index>(i));
    ap[i] = tableAccelerationOf(model, typename M::State(X.col(static_cast<Eigen::Index>(i))));
  }
  TrialDisturbance dist;
  dist.model_played = trackingError(xp, ap, desired);
  dist.x.resize(n);
  dist.a.resize(n);
  const std::vector<double>& xm = trial.channel(TrialChannel::x);
  const std::vector<double>& am = trial.channel(TrialChannel::a);
  for (std::size_t i = 0; i < n; ++i) {
    dist.x[i] = xm[i] - xp[i];
    dist.a[i] = am[i] - ap[i];
  }
  dist.smoother = smoothKinematics(dist.x, dist.a, dt, o.disturbance);
  dist.x = dist.smoother.position;
  dist.v = dist.smoother.velocity;
  if (o.disturbance_cutoff_hz > 0.0)
    for (std::vector<double>* c : {&dist.x, &dist.v, &dist.a}) *c = zeroPhaseLowPass(*c, dt, o.disturbance_cutoff_hz);
  if (response) *response = X;
  return dist;
}

template <class M>
typename M::State restState(const SeismicProblemSpec& spec) {
  typename M::State x0 = M::State::Zero();
  x0.template head<4>() = spec.x0;
  return x0;
}

void keepDisturbance(TrialDisturbance&& dist, DriveIterationResult& out) {
  out.model_played = dist.model_played;
  out.disturbance_x = std::move(dist.x);
  out.disturbance_v = std::move(dist.v);
  out.disturbance_a = std::move(dist.a);
  out.smoother = dist.smoother;
}

// The running cost of problem tp along the states X (states x samples) and the drive u held
// over each step: the state term by the trapezoidal rule over the samples, the input term
// exactly (each held value over its step; the trapezoidal rule would make an O(dt) error at
// every jump of the drive); plus the terminal term at the last sample.
template <class M>
double sampledObjective(const TrackingProblem<M>& tp, const Eigen::MatrixXd& X, const std::vector<double>& u,
                        double dt) {
  using State = typename TrackingProblem<M>::State;
  using Input = typename TrackingProblem<M>::Input;
  const std::size_t n = u.size();
  State xd, e = State::Zero();
  Input ud, eu;
  double s = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    tp.reference(static_cast<double>(k) * dt, xd, ud);
    e = X.col(static_cast<Eigen::Index>(k)) - xd;
    s += (k == 0 || k + 1 == n ? 0.5 : 1.0) * dt * 0.5 * e.dot(tp.Q * e);
    if (k + 1 == n) break;
    eu = Input(u[k]) - ud;
    s += dt * 0.5 * eu.dot(tp.R * eu);
  }
  const State eT = X.col(static_cast<Eigen::Index>(n - 1)) - tp.terminalTarget();
  return s + 0.5 * eT.dot(tp.P1 * eT);
}

// The model method on model M (the table or the valve model).
template <class M>
void modelStep(const M& model, const ConsistentMotion& motion, const SeismicProblemSpec& spec,
               const MeasuredTrial& trial, const DriveIterationOptions& o, const Eigen::MatrixXd& desired,
               DriveIterationResult& out) {
  constexpr bool kValve = tableStatesOf<M>() == 5;
  using State = typename M::State;
  const std::size_t n = trial.size();
  const double dt = trial.dt;
  const TableParams& p = spec.table;
  const State x0 = restState<M>(spec);
  const double k = p.Mt / p.Ap;

  // The model's prediction of the played drive and the disturbance along the trial.
  Eigen::MatrixXd X;
  TrialDisturbance dist = disturbanceOn(model, x0, trial, o, desired, k, &X);

  // Example I with the reference shifted by -d: J(F(u) + d) on the model.
  const TableModel table_model(p);
  TrackingProblem<TableModel> tp = correctedProblem(motion, spec, table_model, dist, dt);
  ProntoSolverOptions so = o.solver;
  so.backend = ProntoBackend::Discrete;
  so.discrete.step = dt;
  // The warm start: the played drive and the model's response to it, each sample a hair
  // before its grid point (the back end takes the nearest earlier sample).
  Solution<M> warm;
  warm.t.resize(n);
  warm.x.resize(n);
  warm.u.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    constexpr double kEarlier = 1e-6;  // of a step
    warm.t[i] = (static_cast<double>(i) - kEarlier) * dt;
    warm.x[i] = X.col(static_cast<Eigen::Index>(i));
    warm.u[i](0) = trial.u[i];
  }
  warm.t[0] = 0.0;
  Solution<M> sol;
  if constexpr (hasSpecimen<M>()) {
    const SpecimenMotion sm(motion, p.specimen);
    const TrackingProblem<M> sp = liftToSpecimenModel(tp, model, sm, spec.t_begin, specimenProblemTerminalWeight(spec),
                                                      spec.base_shear_weight, kValve ? x0(4) : 0.0);
    sol = solvePronto(sp, so, &warm);
  } else if constexpr (kValve) {
    const TrackingProblem<ValveModel> vp = liftToValveModel(tp, model, liftedTerminalWeight(spec), x0(4));
    sol = solveValveProblem(vp, so, &warm);
  } else {
    tp.model = &model;
    sol = solvePronto(tp, so, &warm);
  }
  out.solver = sol.summary;
  if (sol.u.size() != n)
    throw std::logic_error("iterateDrive: the solution grid is not the trial's (" + std::to_string(sol.u.size()) +
                           " points for " + std::to_string(n) + " samples)");
  std::vector<double> knots(n);
  for (std::size_t i = 0; i < n; ++i) knots[i] = sol.u[i](0);
  const std::vector<double> held = heldInputs(knots);
  out.drive.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double target = held[std::min(i, n - 2)];
    out.drive[i] = trial.u[i] + o.gain * (target - trial.u[i]);
  }
  out.next = predictedTrajectory(model, x0, out.drive, dt, dist, desired, p);
  out.next.solution.summary = sol.summary;
  out.predicted = errorOf(out.next);
  keepDisturbance(std::move(dist), out);
}

// The FRF method; the model only predicts the next drive's response for the report.
template <class M>
void frfStep(const M& model, const SeismicProblemSpec& spec, const MeasuredTrial& trial, const DriveIterationOptions& o,
             const Eigen::MatrixXd& desired, DriveIterationResult& out) {
  using State = typename M::State;
  const std::size_t n = trial.size();
  const double dt = trial.dt;
  const TableParams& p = spec.table;
  const double k = p.Mt / p.Ap;
  const std::vector<double>& am = trial.channel(TrialChannel::a);
  out.frf = estimateFrfH1(trial.u, am, dt, o.frf_estimate);
  std::vector<double> error(n);
  for (std::size_t i = 0; i < n; ++i) error[i] = desired(2, static_cast<Eigen::Index>(i)) - am[i];
  FrfUpdateOptions uo = o.frf_update;
  uo.gain = o.gain;
  const FrfUpdate upd = frfDriveUpdate(trial.u, error, out.frf, uo);
  out.frf_bins_corrected = upd.bins_corrected;
  out.frf_bins_in_band = upd.bins_in_band;
  out.drive = upd.drive;
  for (double& u : out.drive) {
    const double c = std::clamp(u, -spec.u_max, spec.u_max);
    if (c != u) ++out.clipped;
    u = c;
  }
  // What the FRF predicts: E - H dU.
  {
    Eigen::FFT<double> fft;
    std::vector<std::complex<double>> E(n), dU(n), En(n);
    for (std::size_t i = 0; i < n; ++i) {
      E[i] = error[i];
      dU[i] = out.drive[i] - trial.u[i];
    }
    std::vector<std::complex<double>> Ef(n), dUf(n);
    fft.fwd(Ef.data(), E.data(), static_cast<Eigen::Index>(n));
    fft.fwd(dUf.data(), dU.data(), static_cast<Eigen::Index>(n));
    const double df = 1.0 / (static_cast<double>(n) * dt);
    std::vector<std::complex<double>> Enf(n);
    Enf[0] = Ef[0] - out.frf.responseAt(0.0) * dUf[0];
    for (std::size_t i = 1; 2 * i <= n; ++i) {
      const std::complex<double> h = out.frf.responseAt(static_cast<double>(i) * df);
      Enf[i] = Ef[i] - h * dUf[i];
      if (2 * i != n) Enf[n - i] = Ef[n - i] - std::conj(h) * dUf[n - i];
    }
    fft.inv(En.data(), Enf.data(), static_cast<Eigen::Index>(n));
    double s = 0.0;
    for (const auto& e : En) s += e.real() * e.real();
    out.frf_predicted_rms_accel = std::sqrt(s / static_cast<double>(n));
  }
  // The model's prediction, with the disturbance of this trial, as for the model method.
  const State x0 = restState<M>(spec);
  TrialDisturbance dist = disturbanceOn(model, x0, trial, o, desired, k);
  out.next = predictedTrajectory(model, x0, out.drive, dt, dist, desired, p);
  out.next.solution.summary.solver = "FRF (H1, regularised inverse)";
  out.next.solution.summary.status = SolverStatus::Converged;
  out.predicted = errorOf(out.next);
  keepDisturbance(std::move(dist), out);
}

// No step: the next drive is the played one, as the model predicts it with this trial's
// disturbance (for the report of a step that could not be taken).
template <class M>
void noStep(const M& model, const SeismicProblemSpec& spec, const MeasuredTrial& trial, const DriveIterationOptions& o,
            const Eigen::MatrixXd& desired, DriveIterationResult& out) {
  const typename M::State x0 = restState<M>(spec);
  TrialDisturbance dist = disturbanceOn(model, x0, trial, o, desired, spec.table.Mt / spec.table.Ap);
  out.drive = trial.u;
  out.next = predictedTrajectory(model, x0, out.drive, trial.dt, dist, desired, spec.table);
  out.next.solution.summary = out.solver;
  out.predicted = errorOf(out.next);
  keepDisturbance(std::move(dist), out);
}

}  // namespace

TrialDisturbance trialDisturbance(const ConsistentMotion& motion, const SeismicProblemSpec& spec,
                                  const MeasuredTrial& trial, const DriveIterationOptions& o) {
  const Eigen::MatrixXd desired = desiredMotion(motion, trial.t0, trial.dt, trial.size());
  const double k = spec.table.Mt / spec.table.Ap;
  return visitTableModel(spec.table, [&](const auto& model) {
    using M = std::decay_t<decltype(model)>;
    return disturbanceOn(model, restState<M>(spec), trial, o, desired, k);
  });
}

TrackingProblem<ShaketableModel<double>> correctedProblem(const ConsistentMotion& motion,
                                                          const SeismicProblemSpec& spec,
                                                          const ShaketableModel<double>& model,
                                                          const TrialDisturbance& d, double dt) {
  if (d.x.size() < 2 || d.v.size() != d.x.size() || d.a.size() != d.x.size())
    throw std::invalid_argument("correctedProblem: the disturbance needs x, v and a on at least 2 samples");
  if (!(dt > 0.0)) throw std::invalid_argument("correctedProblem: the step must be > 0");
  TrackingProblem<TableModel> tp = seismicProblem(motion, spec, model);
  struct Shift {
    std::vector<double> x, v, a;
  };
  const auto held = std::make_shared<const Shift>(Shift{d.x, d.v, d.a});
  const double k = spec.table.Mt / spec.table.Ap;
  tp.reference = [ref = tp.reference, held, dt, k](double t, TableModel::State& xd, TableModel::Input& ud) {
    ref(t, xd, ud);
    xd(0) -= sampleAt(held->x, dt, t);
    xd(1) -= sampleAt(held->v, dt, t);
    xd(2) -= k * sampleAt(held->a, dt, t);
  };
  return tp;
}

double heldDriveObjective(const ConsistentMotion& motion, const SeismicProblemSpec& spec, const std::vector<double>& u,
                          double dt) {
  if (u.size() < 2 || !(dt > 0.0))
    throw std::invalid_argument("heldDriveObjective: the drive needs at least 2 samples and a step > 0");
  const Eigen::MatrixXd X = simulateHeldDrive(spec.table, spec.x0, u, dt);
  const TableModel table_model(spec.table);
  const TrackingProblem<TableModel> tp = seismicProblem(motion, spec, table_model);
  return visitTableModel(spec.table, [&](const auto& model) {
    using M = std::decay_t<decltype(model)>;
    if constexpr (hasSpecimen<M>()) {
      const SpecimenMotion sm(motion, spec.table.specimen);
      return sampledObjective(
          liftToSpecimenModel(tp, model, sm, spec.t_begin, specimenProblemTerminalWeight(spec), spec.base_shear_weight),
          X, u, dt);
    } else if constexpr (tableStatesOf<M>() == 5) {
      return sampledObjective(liftToValveModel(tp, model, liftedTerminalWeight(spec)), X, u, dt);
    } else {
      return sampledObjective(tp, X, u, dt);
    }
  });
}

Eigen::MatrixXd simulateHeldDrive(const TableParams& table, const Eigen::Vector4d& x0, const std::vector<double>& u,
                                  double dt) {
  return visitTableModel(table, [&](const auto& m) {
    using M = std::decay_t<decltype(m)>;
    typename M::State s = M::State::Zero();  // the spool and the modes at rest
    s.template head<4>() = x0;
    return heldResponse(m, s, u, dt);
  });
}

DriveIterationResult iterateDrive(const ConsistentMotion& motion, const SeismicProblemSpec& spec,
                                  const MeasuredTrial& trial, const DriveIterationOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  const std::size_t n = trial.size();
  if (n < 3) throw std::invalid_argument("iterateDrive: the trial needs at least 3 samples");
  if (!(trial.dt > 0.0) || !std::isfinite(trial.dt)) throw std::invalid_argument("iterateDrive: the step must be > 0");
  if (!trial.has(TrialChannel::x) || !trial.has(TrialChannel::a))
    throw std::invalid_argument("iterateDrive: the trial needs the channels x and a");
  for (const auto* c : {&trial.u, &trial.channel(TrialChannel::x), &trial.channel(TrialChannel::a)}) {
    if (c->size() != n) throw std::invalid_argument("iterateDrive: the channels differ in length");
    for (std::size_t k = 0; k < n; ++k)
      if (!std::isfinite((*c)[k]))
        throw std::invalid_argument("iterateDrive: sample " + std::to_string(k) + " is not finite");
  }
  if (!(o.gain > 0.0 && o.gain <= 1.0)) throw std::invalid_argument("iterateDrive: the gain must be in (0, 1]");
  if (!(o.disturbance_cutoff_hz >= 0.0)) throw std::invalid_argument("iterateDrive: the cutoff must be >= 0");
  if (!o.identify.empty() && o.method != DriveIterationOptions::Method::Model)
    throw std::invalid_argument("iterateDrive: identify applies to the model method");
  if (spec.table.valve_delay > 0.0)
    throw std::invalid_argument("iterateDrive: a table with a valve_delay is not supported (docs/iteration.md)");
  if (const std::string why = specimenStepProblem(spec.table.specimen, trial.dt, o.steps_per_mode_period); !why.empty())
    throw std::invalid_argument("iterateDrive: " + why + " (the trial's sample step)");
  const double t_last = trial.t0 + static_cast<double>(n - 1) * trial.dt;
  const double slack = 1e-6 * trial.dt;
  if (std::abs(spec.t_begin - trial.t0) > slack || std::abs(spec.t_end - t_last) > slack) {
    char b[240];
    std::snprintf(b, sizeof b, "iterateDrive: the window [%.9g, %.9g] s is not the trial's span [%.9g, %.9g] s",
                  spec.t_begin, spec.t_end, trial.t0, t_last);
    throw std::invalid_argument(b);
  }
  for (const double u : trial.u)
    if (std::abs(u) > spec.u_max * (1.0 + 1e-9)) {
      char b[200];
      std::snprintf(b, sizeof b, "iterateDrive: the played drive reaches |u| = %.6g m, beyond u_max = %.6g m",
                    std::abs(u), spec.u_max);
      throw std::invalid_argument(b);
    }

  DriveIterationResult out;
  out.method = o.method;
  out.t0 = trial.t0;
  out.dt = trial.dt;
  out.played = trial.u;
  const Eigen::MatrixXd desired = desiredMotion(motion, trial.t0, trial.dt, n);
  out.measured = trackingError(trial.channel(TrialChannel::x), trial.channel(TrialChannel::a), desired);
  if (o.method == DriveIterationOptions::Method::Model) {
    // the model of the step: spec's table, or the one fitted to this trial
    SeismicProblemSpec model_spec = spec;
    if (!o.identify.empty()) {
      IdentificationOptions io = o.identification;
      for (int c = 0; c < kTrialChannelCount; ++c)
        if (!trial.has(static_cast<TrialChannel>(c))) io.weights[static_cast<std::size_t>(c)] = 0.0;
      out.identification = identifyTable(spec.table, trial, o.identify, io);
      model_spec.table = out.identification->table;
      for (const FitUnknown& q : o.identify)
        if (q.kind == FitUnknown::Kind::InitialState) model_spec.x0 = out.identification->initial_state;
    }
    if (out.identification && !out.identification->summary.converged()) {
      // no step on a model the trial did not determine: the played drive, as the model predicts it
      out.solver.solver = "identification";
      out.solver.status = SolverStatus::InvalidProblem;
      out.solver.message = "the identification stopped with " +
                           std::string(toString(out.identification->summary.status)) + "; no step taken";
      visitTableModel(spec.table, [&](const auto& model) { noStep(model, spec, trial, o, desired, out); });
    } else {
      visitTableModel(model_spec.table,
                      [&](const auto& model) { modelStep(model, motion, model_spec, trial, o, desired, out); });
    }
  } else {
    visitTableModel(spec.table, [&](const auto& model) { frfStep(model, spec, trial, o, desired, out); });
    out.solver = out.next.solution.summary;
  }
  out.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

bool DriveIterationResult::converged() const {
  if (identification && !identification->summary.converged()) return false;
  return method == DriveIterationOptions::Method::Frf || solver.converged();
}

std::string DriveIterationResult::briefReport() const {
  char b[320];
  std::snprintf(
      b, sizeof b,
      "iterate (%s): measured rms accel error %.4g m/s^2 -> predicted %.4g m/s^2 for the next drive, %.2f s%s",
      toString(method), measured.rms_accel, predicted.rms_accel, time_s,
      converged()                                              ? ""
      : identification && !identification->summary.converged() ? " (the identification did not converge)"
                                                               : " (the corrected problem did not converge)");
  return b;
}

std::string DriveIterationResult::fullReport() const {
  std::ostringstream o;
  char b[400];
  o << briefReport() << "\n";
  auto line = [&](const char* what, const TrackingError& e) {
    std::snprintf(b, sizeof b, "%-22s accel rms %.4g, max %.4g m/s^2;  position rms %.4g, max %.4g mm\n", what,
                  e.rms_accel, e.max_accel, 1e3 * e.rms_position, 1e3 * e.max_position);
    o << b;
  };
  line("measured (played)", measured);
  line("model (played)", model_played);
  line("predicted (next)", predicted);
  if (identification) {
    const IdentificationSummary& is = identification->summary;
    o << "identified  " << is.briefReport() << "\n";
    for (const FitEstimate& e : is.estimates) {
      std::snprintf(b, sizeof b, "            %-10s %.6g -> %.6g %s (std error %.3g%s)\n", e.name.c_str(), e.initial,
                    e.value, e.unit.c_str(), e.std_error, e.identifiable ? "" : ", not determined");
      o << b;
    }
  }
  if (method == DriveIterationOptions::Method::Model) {
    o << "solver      " << solver.briefReport() << "\n";
    if (!solver.message.empty()) o << "            " << solver.message << "\n";
  } else {
    std::snprintf(b, sizeof b,
                  "frf         %d segments, %zu of %zu bins corrected, %zu samples clipped; the FRF predicts %.4g "
                  "m/s^2\n",
                  frf.segments, frf_bins_corrected, frf_bins_in_band, clipped, frf_predicted_rms_accel);
    o << b;
  }
  std::snprintf(
      b, sizeof b,
      "disturbance noise: position %.3g mm, acceleration %.3g m/s^2 (velocity from both, crossover %.3g Hz)\n",
      1e3 * smoother.position_noise, smoother.acceleration_noise, smoother.crossover_hz);
  o << b;
  return o.str();
}

}  // namespace shaketraj
