#include "shaketraj/problems/trial.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include "shaketraj/control/fixed_rate.hpp"
#include "shaketraj/models/table_model.hpp"

namespace shaketraj {

namespace {

// The noise-free recording: command as sent, x, a, dP at each sample.
template <class M>
MeasuredTrial play(const M& model, const TableParams& p, const std::vector<double>& u_ff,
                   const std::vector<double>& x_ref, const TrialEmulationOptions& o) {
  const std::size_t N = u_ff.size();
  const double h = o.dt / o.substeps;
  const auto delay_steps = static_cast<std::size_t>(std::llround(p.valve_delay / h));
  typename M::State x0 = M::State::Zero();
  FixedStepPlant<M> plant(model, h, x0, o.t0);
  const DisplacementServo servo{o.kp, o.kv, p.u_max};
  MeasuredTrial t;
  t.t0 = o.t0;
  t.dt = o.dt;
  t.u.resize(N);
  for (auto c : {TrialChannel::x, TrialChannel::a, TrialChannel::dP}) t.channel(c).resize(N);
  // the command of every RK4 step so far, for the delay
  std::vector<double> sent;
  sent.reserve(N * static_cast<std::size_t>(o.substeps));
  for (std::size_t k = 0; k < N; ++k) {
    const auto& x = plant.state();
    if (!x.allFinite() || !(std::abs(x(0)) < p.x0))
      throw std::runtime_error("emulateTrial: the table left its stroke at t = " +
                               std::to_string(o.t0 + static_cast<double>(k) * o.dt) + " s");
    t.channel(TrialChannel::x)[k] = x(0);
    t.channel(TrialChannel::a)[k] = tableAccelerationOf(model, x);
    t.channel(TrialChannel::dP)[k] = x(2);
    const double ref = x_ref.empty() ? 0.0 : x_ref[k];
    const double u = servo.command(u_ff[k], ref, x(0), x(1));
    t.u[k] = u;
    if (k + 1 == N) break;
    for (int s = 0; s < o.substeps; ++s) {
      sent.push_back(u);
      const std::size_t i = sent.size() - 1;
      const double seen = (i >= delay_steps) ? sent[i - delay_steps] : 0.0;
      plant.step(typename M::Input(seen));
    }
  }
  return t;
}

}  // namespace

MeasuredTrial emulateTrial(const TableParams& table, const std::vector<double>& u_ff, const std::vector<double>& x_ref,
                           const TrialEmulationOptions& o) {
  if (!table.validate().empty()) throw std::invalid_argument("emulateTrial: invalid table: " + table.validate()[0]);
  if (u_ff.size() < 2) throw std::invalid_argument("emulateTrial: the drive needs at least two samples");
  if (!x_ref.empty() && x_ref.size() != u_ff.size())
    throw std::invalid_argument("emulateTrial: x_ref and u_ff differ in length");
  if (!(o.dt > 0.0) || o.substeps < 1 || !(o.noise_fraction >= 0.0))
    throw std::invalid_argument("emulateTrial: dt > 0, substeps >= 1 and noise_fraction >= 0 are required");
  const std::string unresolved = specimenStepProblem(table.specimen, o.dt / o.substeps, o.steps_per_mode_period);
  if (!unresolved.empty()) throw std::invalid_argument("emulateTrial: " + unresolved + " (the RK4 step dt / substeps)");
  MeasuredTrial t = visitTableModel(table, [&](const auto& model) { return play(model, table, u_ff, x_ref, o); });
  if (!o.record_dP) t.channel(TrialChannel::dP).clear();
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  for (auto c : {TrialChannel::x, TrialChannel::a, TrialChannel::dP}) {
    std::vector<double>& y = t.channel(c);
    if (y.empty()) continue;
    double peak = 0.0;
    for (const double v : y) peak = std::max(peak, std::abs(v));
    const double sigma = o.noise_fraction * peak;
    for (double& v : y) v += sigma * gauss(rng);
  }
  return t;
}

}  // namespace shaketraj
