#include "shaketraj/problems/identification.hpp"

#include <Eigen/Dense>
#include <Eigen/SVD>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "shaketraj/models/table_model.hpp"

namespace shaketraj {

namespace {

constexpr std::array<const char*, 4> kStateKeys{"x_init", "v_init", "dP_init", "sP_init"};
constexpr std::array<const char*, 4> kStateUnits{"m", "m/s", "Pa", "Pa"};
const double kNaN = std::numeric_limits<double>::quiet_NaN();

// The command the spool sees: the samples delayed by `delay` (linear interpolation between
// samples; zero before the delay, the spool at rest).
std::vector<double> delayedCommand(const std::vector<double>& u, double dt, double delay) {
  if (delay <= 0.0) return u;
  std::vector<double> out(u.size(), 0.0);
  for (std::size_t k = 0; k < u.size(); ++k) {
    const double s = static_cast<double>(k) - delay / dt;  // sample index of t_k - delay
    if (s < 0.0) continue;
    const auto i = static_cast<std::size_t>(std::floor(s));
    const double f = s - static_cast<double>(i);
    out[k] = (i + 1 < u.size()) ? (1.0 - f) * u[i] + f * u[i + 1] : u[i];
  }
  return out;
}

// One unknown as the simulation sees it: a parameter's column of calcParamDiff (a table
// parameter, or a specimen mode's: specimenParameterColumn) and its value (the derivative over
// log p is p df/dp), or an initial-state component and its scale.
struct Seed {
  bool parameter = true;
  int column = 0;       // the parameter Jacobian's column, or the state index
  double factor = 1.0;  // p, or the state scale
};

template <class M>
void simulateModel(const M& model, const TableParams& p, const std::vector<double>& ucmd, double dt, int nsub,
                   CommandHold hold, const Eigen::Vector4d& s0, double spool0, const std::vector<Seed>& seeds,
                   bool with_jacobian, TrialSimulation& out) {
  constexpr int NX = M::nx;
  using State = typename M::State;
  using Input = typename M::Input;
  using Sens = Eigen::Matrix<double, NX, Eigen::Dynamic>;
  const std::size_t N = ucmd.size();
  const Eigen::Index np = static_cast<Eigen::Index>(seeds.size());
  out.y.setConstant(kTrialChannelCount, static_cast<Eigen::Index>(N), kNaN);
  out.states.setConstant(NX, static_cast<Eigen::Index>(N), kNaN);
  if (with_jacobian)
    for (auto& J : out.jacobian) J.setZero(static_cast<Eigen::Index>(N), np);
  else
    for (auto& J : out.jacobian) J.resize(0, 0);
  out.finite = true;
  out.failed_at = N;

  State x = State::Zero();
  x.template head<4>() = s0;
  // the spool, when the table has a lag, starts at spool0 (by default at rest, as the table
  // does); the specimen's modes start at rest
  if constexpr (tableStatesOf<M>() == 5) x(4) = spool0;
  Sens S = Sens::Zero(NX, np);
  for (Eigen::Index j = 0; j < np; ++j) {
    const Seed& sd = seeds[static_cast<std::size_t>(j)];
    if (!sd.parameter) S(sd.column, j) = sd.factor;
  }
  typename M::Data d;
  typename M::ParamJacobian Fp;
  // a = v' = f_1(x; p), so its tangent is row 1 of f_x S plus the parameters' df_1/dp
  auto record = [&](std::size_t k, double u) {
    const auto kk = static_cast<Eigen::Index>(k);
    out.states.col(kk) = x;
    out.y(0, kk) = x(0);
    out.y(1, kk) = tableAccelerationOf(model, x);
    out.y(2, kk) = x(2);
    if (with_jacobian) {
      const Input in(u);
      model.calcDiff(d, x, in);
      model.calcParamDiff(Fp, x, in);
      out.jacobian[0].row(kk) = S.row(0);
      out.jacobian[1].row(kk) = d.Fx.row(1) * S;
      for (Eigen::Index j = 0; j < np; ++j) {
        const Seed& sd = seeds[static_cast<std::size_t>(j)];
        if (sd.parameter) out.jacobian[1](kk, j) += sd.factor * Fp(1, sd.column);
      }
      out.jacobian[2].row(kk) = S.row(2);
    }
  };

  // Tangent of f along (S, and the seeds' parameter columns): K = f_x Y + f_p P.
  auto stage = [&](const State& y, const Sens& Y, double u, double t, State& k, Sens& K) {
    const Input in(u);
    if (!with_jacobian) {
      model.calc(d, y, in, t);
      k = d.f;
      return;
    }
    model.calcDiff(d, y, in, t);
    model.calcParamDiff(Fp, y, in, t);
    k = d.f;
    K.noalias() = d.Fx * Y;
    for (Eigen::Index j = 0; j < np; ++j) {
      const Seed& sd = seeds[static_cast<std::size_t>(j)];
      if (sd.parameter) K.col(j) += sd.factor * Fp.col(sd.column);
    }
  };

  const double h = dt / nsub;
  State k1, k2, k3, k4, y;
  Sens K1(NX, np), K2(NX, np), K3(NX, np), K4(NX, np), Y(NX, np);
  record(0, ucmd[0]);
  for (std::size_t k = 0; k + 1 < N; ++k) {
    const double ua = ucmd[k], ub = (hold == CommandHold::Linear) ? ucmd[k + 1] : ucmd[k];
    for (int s = 0; s < nsub; ++s) {
      // command at the stage times: the start, the middle and the end of the sub-step
      const double f0 = static_cast<double>(s) / nsub, f1 = (s + 0.5) / nsub, f2 = (s + 1.0) / nsub;
      const double u0 = ua + (ub - ua) * f0, u1 = ua + (ub - ua) * f1, u2 = ua + (ub - ua) * f2;
      const double t = static_cast<double>(k) * dt + s * h;
      stage(x, S, u0, t, k1, K1);
      y = x + 0.5 * h * k1;
      if (with_jacobian) Y = S + 0.5 * h * K1;
      stage(y, Y, u1, t + 0.5 * h, k2, K2);
      y = x + 0.5 * h * k2;
      if (with_jacobian) Y = S + 0.5 * h * K2;
      stage(y, Y, u1, t + 0.5 * h, k3, K3);
      y = x + h * k3;
      if (with_jacobian) Y = S + h * K3;
      stage(y, Y, u2, t + h, k4, K4);
      x += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
      if (with_jacobian) S += (h / 6.0) * (K1 + 2.0 * K2 + 2.0 * K3 + K4);
    }
    if (!x.allFinite() || (with_jacobian && !S.allFinite())) {
      out.finite = false;
      out.failed_at = k + 1;
      return;
    }
    // the stroke ends are singular (the chamber volumes vanish)
    if (!(std::abs(x(0)) < p.x0)) {
      out.finite = false;
      out.failed_at = k + 1;
      return;
    }
    record(k + 1, ucmd[k + 1]);
  }
}

int substepsFor(double dt, double max_step) { return std::max(1, static_cast<int>(std::ceil(dt / max_step - 1e-9))); }

bool needsLag(const TableParams& p) { return p.valve_tau > 0.0; }

}  // namespace

const char* toString(TrialChannel c) {
  switch (c) {
    case TrialChannel::x:
      return "x";
    case TrialChannel::a:
      return "a";
    case TrialChannel::dP:
      return "dP";
  }
  return "?";
}

const char* unitOf(TrialChannel c) {
  switch (c) {
    case TrialChannel::x:
      return "m";
    case TrialChannel::a:
      return "m/s^2";
    case TrialChannel::dP:
      return "Pa";
  }
  return "?";
}

std::string nameOf(const FitUnknown& p) {
  switch (p.kind) {
    case FitUnknown::Kind::TableParameter:
      return toString(p.parameter);
    case FitUnknown::Kind::SpecimenParameter:
      return "mode" + std::to_string(p.mode + 1) + "." + toString(p.specimen_parameter);
    case FitUnknown::Kind::InitialState:
      break;
  }
  return kStateKeys[static_cast<std::size_t>(p.state)];
}

std::string unitOf(const FitUnknown& p) {
  switch (p.kind) {
    case FitUnknown::Kind::TableParameter:
      return unitOf(p.parameter);
    case FitUnknown::Kind::SpecimenParameter:
      return unitOf(p.specimen_parameter);
    case FitUnknown::Kind::InitialState:
      break;
  }
  return kStateUnits[static_cast<std::size_t>(p.state)];
}

std::optional<FitUnknown> fitUnknownFromString(const std::string& key) {
  if (const auto q = tableParameterFromString(key)) return FitUnknown::table(*q);
  for (int i = 0; i < 4; ++i)
    if (key == kStateKeys[static_cast<std::size_t>(i)]) return FitUnknown::initialState(i);
  // mode<i>.<parameter>, i = 1, 2, ... without leading zeros
  if (key.rfind("mode", 0) == 0) {
    const std::size_t dot = key.find('.');
    const std::string digits = key.substr(4, dot == std::string::npos ? std::string::npos : dot - 4);
    if (dot == std::string::npos || digits.empty() || digits.size() > 6 || digits[0] == '0' ||
        digits.find_first_not_of("0123456789") != std::string::npos)
      return std::nullopt;
    const std::string what = key.substr(dot + 1);
    for (int a = 0; a < kSpecimenParameterCount; ++a) {
      const auto q = static_cast<SpecimenParameter>(a);
      if (what == toString(q)) return FitUnknown::specimen(std::stoi(digits) - 1, q);
    }
  }
  return std::nullopt;
}

FitRange fitRange(const TableParams& nominal, const FitUnknown& q, const IdentificationOptions& o) {
  FitRange r;
  const std::string name = nameOf(q);
  auto fail = [&](std::string why, bool in_bounds) {
    r.problem = std::move(why);
    r.problem_in_bounds = in_bounds;
    return r;
  };
  if (q.kind == FitUnknown::Kind::InitialState) {
    if (q.state < 0 || q.state > 3) return fail("the initial-state index of '" + name + "' is outside 0..3", false);
    r.start = q.initial.value_or(0.0);
    const double b = o.default_state_bound * tableStateScale(nominal)(q.state);
    r.lower = q.lower.value_or(-b);
    r.upper = q.upper.value_or(b);
  } else {
    double v = 0.0, cap = std::numeric_limits<double>::infinity();
    if (q.kind == FitUnknown::Kind::TableParameter) {
      v = tableParameter(nominal, q.parameter);
      if (q.parameter == TableParameter::valve_tau && v == 0.0) v = o.valve_tau_start;
      if (q.parameter == TableParameter::Cd) cap = 1.0;
    } else {
      if (q.mode < 0 || q.mode >= nominal.specimen.size())
        return fail(
            "'" + name + "' is not a mode of the specimen (it has " + std::to_string(nominal.specimen.size()) + ")",
            false);
      v = specimenParameter(nominal, q.mode, q.specimen_parameter);
      if (q.specimen_parameter == SpecimenParameter::damping) {
        if (v == 0.0) v = o.specimen_damping_start;
        cap = std::max(o.specimen_damping_upper, q.initial.value_or(v));
      }
    }
    r.start = q.initial.value_or(v);
    if (!(r.start > 0.0) || !std::isfinite(r.start))
      return fail("the starting value of '" + name + "' must be positive", false);
    r.lower = q.lower.value_or(r.start / o.default_bound_factor);
    r.upper = q.upper.value_or(std::min(r.start * o.default_bound_factor, cap));
    if (!(r.lower > 0.0)) return fail("the lower bound of '" + name + "' must be positive", true);
    if (q.kind == FitUnknown::Kind::SpecimenParameter && q.specimen_parameter == SpecimenParameter::damping &&
        !(r.upper < 1.0))
      return fail("the upper bound of '" + name + "' must be below 1 (an underdamped mode)", true);
  }
  if (!(r.lower < r.upper) || !std::isfinite(r.lower) || !std::isfinite(r.upper))
    return fail("the bounds of '" + name + "' must satisfy lower < upper", true);
  if (r.start < r.lower || r.start > r.upper) {
    char b[256];
    std::snprintf(b, sizeof b, "the starting value %.6g of '%s' is outside its bounds [%.6g, %.6g]", r.start,
                  name.c_str(), r.lower, r.upper);
    return fail(b, !q.initial.has_value());
  }
  return r;
}

TrialSimulation simulateTrial(const TableParams& table, const MeasuredTrial& trial,
                              const Eigen::Vector4d& initial_state, const std::vector<FitUnknown>& unknowns,
                              const IdentificationOptions& options) {
  if (!(trial.dt > 0.0) || !std::isfinite(trial.dt)) throw std::invalid_argument("simulateTrial: the step must be > 0");
  if (!(options.max_step > 0.0)) throw std::invalid_argument("simulateTrial: max_step must be > 0");
  const Eigen::Vector4d scale = tableStateScale(table);
  std::vector<Seed> seeds;
  for (const FitUnknown& q : unknowns) {
    if (q.kind == FitUnknown::Kind::TableParameter) {
      if (q.parameter == TableParameter::valve_tau && !needsLag(table))
        throw std::invalid_argument("simulateTrial: valve_tau is an unknown but the table has no spool lag");
      seeds.push_back({true, static_cast<int>(q.parameter), tableParameter(table, q.parameter)});
    } else if (q.kind == FitUnknown::Kind::SpecimenParameter) {
      if (q.mode < 0 || q.mode >= table.specimen.size())
        throw std::invalid_argument("simulateTrial: " + nameOf(q) + " is an unknown but the specimen has " +
                                    std::to_string(table.specimen.size()) + " modes");
      seeds.push_back({true, specimenParameterColumn(q.mode, q.specimen_parameter),
                       specimenParameter(table, q.mode, q.specimen_parameter)});
    } else {
      if (q.state < 0 || q.state > 3) throw std::invalid_argument("simulateTrial: initial-state index out of 0..3");
      seeds.push_back({false, q.state, scale(q.state)});
    }
  }
  const std::vector<double> ucmd = delayedCommand(trial.u, trial.dt, table.valve_delay);
  const int nsub = substepsFor(trial.dt, options.max_step);
  const bool with_jacobian = !unknowns.empty();
  TrialSimulation out;
  visitTableModel(table, [&](const auto& model) {
    simulateModel(model, table, ucmd, trial.dt, nsub, options.command_hold, initial_state, options.initial_spool, seeds,
                  with_jacobian, out);
  });
  return out;
}

namespace {

// The fit's unknowns in scaled coordinates theta, with their bounds and how they map back.
struct Unknowns {
  std::vector<FitUnknown> list;  // with the starting values in `initial`
  std::vector<double> start;     // SI
  Eigen::VectorXd lo, hi;        // theta bounds
  Eigen::Vector4d state_scale;

  std::size_t size() const { return list.size(); }
  // Parameters are on a log scale, states on their scales.
  bool logScaled(std::size_t j) const { return list[j].kind != FitUnknown::Kind::InitialState; }
  // SI value of unknown j at theta_j.
  double value(std::size_t j, double theta) const {
    return logScaled(j) ? start[j] * std::exp(theta) : start[j] + theta * state_scale(list[j].state);
  }
  double thetaOf(std::size_t j, double v) const {
    return logScaled(j) ? std::log(v / start[j]) : (v - start[j]) / state_scale(list[j].state);
  }
  void apply(const Eigen::VectorXd& theta, TableParams& p, Eigen::Vector4d& s0) const {
    for (std::size_t j = 0; j < size(); ++j) {
      const double v = value(j, theta(static_cast<Eigen::Index>(j)));
      switch (list[j].kind) {
        case FitUnknown::Kind::TableParameter:
          setTableParameter(p, list[j].parameter, v);
          break;
        case FitUnknown::Kind::SpecimenParameter:
          setSpecimenParameter(p, list[j].mode, list[j].specimen_parameter, v);
          break;
        case FitUnknown::Kind::InitialState:
          s0(list[j].state) = v;
          break;
      }
    }
  }
};

Unknowns prepareUnknowns(const TableParams& nominal, const std::vector<FitUnknown>& unknowns,
                         const IdentificationOptions& o) {
  Unknowns u;
  u.state_scale = tableStateScale(nominal);
  const std::size_t n = unknowns.size();
  u.lo.resize(static_cast<Eigen::Index>(n));
  u.hi.resize(static_cast<Eigen::Index>(n));
  for (std::size_t j = 0; j < n; ++j) {
    FitUnknown q = unknowns[j];
    const std::string name = nameOf(q);
    for (std::size_t i = 0; i < j; ++i)
      if (nameOf(unknowns[i]) == name) throw std::invalid_argument("identifyTable: '" + name + "' is listed twice");
    const FitRange r = fitRange(nominal, q, o);
    if (!r.problem.empty()) throw std::invalid_argument("identifyTable: " + r.problem);
    q.initial = r.start;
    q.lower = r.lower;
    q.upper = r.upper;
    u.list.push_back(q);
    u.start.push_back(r.start);
  }
  for (std::size_t j = 0; j < n; ++j) {
    u.lo(static_cast<Eigen::Index>(j)) = u.thetaOf(j, *u.list[j].lower);
    u.hi(static_cast<Eigen::Index>(j)) = u.thetaOf(j, *u.list[j].upper);
  }
  return u;
}

// One evaluation of the fit: simulation, normalised residuals, and J = dr/dtheta.
struct Evaluation {
  bool finite = false;  // the simulation and the residuals are finite
  TrialSimulation sim;
  Eigen::VectorXd r;  // stacked over the fitted channels
  Eigen::MatrixXd J;
  double cost = std::numeric_limits<double>::infinity();
};

class Fit {
 public:
  Fit(const TableParams& nominal, const MeasuredTrial& trial, const Unknowns& u, const IdentificationOptions& o)
      : nominal_(nominal), trial_(trial), u_(u), o_(o) {
    for (int c = 0; c < kTrialChannelCount; ++c) {
      const auto ch = static_cast<TrialChannel>(c);
      if (!trial.has(ch) || !(o.weights[static_cast<std::size_t>(c)] > 0.0)) continue;
      const std::vector<double>& m = trial.channel(ch);
      double ss = 0;
      for (const double v : m) ss += v * v;
      const double rms = std::sqrt(ss / static_cast<double>(m.size()));
      if (!(rms > 0.0))
        throw std::invalid_argument(std::string("identifyTable: the measured channel '") + toString(ch) +
                                    "' is identically zero");
      channels_.push_back(c);
      rms_[static_cast<std::size_t>(c)] = rms;
      factor_[static_cast<std::size_t>(c)] = std::sqrt(o.weights[static_cast<std::size_t>(c)]) / rms;
    }
    if (channels_.empty()) throw std::invalid_argument("identifyTable: no measured channel has a positive weight");
  }

  const std::vector<int>& channels() const { return channels_; }
  double rms(int c) const { return rms_[static_cast<std::size_t>(c)]; }
  double factor(int c) const { return factor_[static_cast<std::size_t>(c)]; }

  TableParams table(const Eigen::VectorXd& theta) const {
    TableParams p = nominal_;
    Eigen::Vector4d s0 = Eigen::Vector4d::Zero();
    u_.apply(theta, p, s0);
    return p;
  }
  Eigen::Vector4d initialState(const Eigen::VectorXd& theta) const {
    TableParams p = nominal_;
    Eigen::Vector4d s0 = Eigen::Vector4d::Zero();
    u_.apply(theta, p, s0);
    return s0;
  }

  Evaluation evaluate(const Eigen::VectorXd& theta) {
    ++simulations;
    Evaluation e;
    TableParams p = nominal_;
    Eigen::Vector4d s0 = Eigen::Vector4d::Zero();
    u_.apply(theta, p, s0);
    e.sim = simulateTrial(p, trial_, s0, u_.list, o_);
    if (!e.sim.finite) return e;
    const auto N = static_cast<Eigen::Index>(trial_.size());
    const auto n = static_cast<Eigen::Index>(u_.size());
    const auto nc = static_cast<Eigen::Index>(channels_.size());
    e.r.resize(nc * N);
    e.J.resize(nc * N, n);
    for (Eigen::Index i = 0; i < nc; ++i) {
      const int c = channels_[static_cast<std::size_t>(i)];
      const std::vector<double>& m = trial_.channel(static_cast<TrialChannel>(c));
      const double f = factor(c);
      for (Eigen::Index k = 0; k < N; ++k) e.r(i * N + k) = f * (e.sim.y(c, k) - m[static_cast<std::size_t>(k)]);
      e.J.middleRows(i * N, N) = f * e.sim.jacobian[static_cast<std::size_t>(c)];
    }
    if (!e.r.allFinite() || !e.J.allFinite()) return e;
    e.finite = true;
    e.cost = 0.5 * e.r.squaredNorm();
    return e;
  }

  int simulations = 0;

 private:
  const TableParams& nominal_;
  const MeasuredTrial& trial_;
  const Unknowns& u_;
  const IdentificationOptions& o_;
  std::vector<int> channels_;
  std::array<double, kTrialChannelCount> rms_{}, factor_{};
};

void checkTrial(const MeasuredTrial& t) {
  if (!(t.dt > 0.0) || !std::isfinite(t.dt)) throw std::invalid_argument("identifyTable: the sample step must be > 0");
  if (!std::isfinite(t.t0)) throw std::invalid_argument("identifyTable: the start time is not finite");
  if (t.u.size() < 2) throw std::invalid_argument("identifyTable: the trial needs at least two samples");
  for (std::size_t k = 0; k < t.u.size(); ++k)
    if (!std::isfinite(t.u[k]))
      throw std::invalid_argument("identifyTable: the command is not finite at sample " + std::to_string(k));
  for (int c = 0; c < kTrialChannelCount; ++c) {
    const auto ch = static_cast<TrialChannel>(c);
    if (!t.has(ch)) continue;
    const std::vector<double>& m = t.channel(ch);
    if (m.size() != t.u.size())
      throw std::invalid_argument(std::string("identifyTable: channel '") + toString(ch) + "' has " +
                                  std::to_string(m.size()) + " samples, the command " + std::to_string(t.u.size()));
    for (std::size_t k = 0; k < m.size(); ++k)
      if (!std::isfinite(m[k]))
        throw std::invalid_argument(std::string("identifyTable: channel '") + toString(ch) +
                                    "' is not finite at sample " + std::to_string(k));
  }
}

double infNorm(const Eigen::VectorXd& v) { return v.size() ? v.cwiseAbs().maxCoeff() : 0.0; }

std::string format(const char* fmt, double a) {
  char b[64];
  std::snprintf(b, sizeof b, fmt, a);
  return b;
}

}  // namespace

bool IdentificationSummary::residualsWhite() const {
  return std::all_of(channels.begin(), channels.end(),
                     [](const ChannelFit& c) { return !c.fitted || c.residual_white; });
}

bool IdentificationSummary::allIdentifiable() const {
  return std::all_of(estimates.begin(), estimates.end(), [](const FitEstimate& e) { return e.identifiable; });
}

const char* toString(IdentificationSummary::Status s) {
  switch (s) {
    case IdentificationSummary::Status::Converged:
      return "converged";
    case IdentificationSummary::Status::AtBound:
      return "at_bound";
    case IdentificationSummary::Status::MaxIterations:
      return "max_iterations";
    case IdentificationSummary::Status::NoDescent:
      return "no_descent";
    case IdentificationSummary::Status::IntegratorFailure:
      return "integrator_failure";
  }
  return "?";
}

std::string IdentificationSummary::briefReport() const {
  const auto identifiable =
      std::count_if(estimates.begin(), estimates.end(), [](const FitEstimate& e) { return e.identifiable; });
  char b[400];
  std::snprintf(b, sizeof b,
                "identify: %s after %d iterations (%d simulations), cost %.6g -> %.6g, |g| %.3g, %zu unknowns "
                "(%ld identifiable), %zu samples x %d RK4 steps, %.3g s",
                toString(status), iterations, simulations, initial_cost, cost, gradient_norm, estimates.size(),
                static_cast<long>(identifiable), samples, substeps, time_s);
  return b;
}

std::string IdentificationSummary::fullReport() const {
  std::ostringstream o;
  o << briefReport() << "\n";
  if (!message.empty()) o << "  " << message << "\n";
  char b[400];
  std::snprintf(b, sizeof b, "  %-10s %14s %14s %12s %9s  %s\n", "unknown", "initial", "estimate", "std error", "rel",
                "");
  o << b;
  for (const FitEstimate& e : estimates) {
    std::snprintf(b, sizeof b, "  %-10s %14.6g %14.6g %12.4g %8.3g%%  %s%s%s\n", e.name.c_str(), e.initial, e.value,
                  e.std_error, 100.0 * e.relative_std_error, e.unit.c_str(),
                  e.identifiable ? "" : "  NOT IDENTIFIABLE: ", e.identifiable ? "" : e.note.c_str());
    o << b;
    if (e.identifiable && !e.note.empty()) o << "             " << e.note << "\n";
  }
  for (const ChannelFit& c : channels) {
    if (!c.fitted) continue;
    std::snprintf(b, sizeof b,
                  "  channel %-3s weight %-6.3g rms measured %11.4g, residual %11.4g -> %11.4g %s (%.3g%%), "
                  "autocorrelation %.3f%s\n",
                  toString(c.channel), c.weight, c.rms_measured, c.rms_initial, c.rms_residual, unitOf(c.channel),
                  100.0 * c.rms_residual / c.rms_measured, c.residual_autocorrelation,
                  c.residual_white ? "" : "  NOT WHITE: the model misses what the trial shows");
    o << b;
  }
  return o.str();
}

namespace {

using Status = IdentificationSummary::Status;

// The gradient J' r with the components that push an unknown held on its bound out of the
// box set to zero.
Eigen::VectorXd projectedGradient(const Evaluation& e, const Eigen::VectorXd& th, const Unknowns& u) {
  Eigen::VectorXd g = e.J.transpose() * e.r;
  for (Eigen::Index j = 0; j < g.size(); ++j)
    if ((th(j) <= u.lo(j) && g(j) > 0.0) || (th(j) >= u.hi(j) && g(j) < 0.0)) g(j) = 0.0;
  return g;
}

// The bounded Levenberg-Marquardt iteration (docs/identification.md) from `theta`, whose
// evaluation `cur` is finite: moves both to the last accepted point and sets s's status,
// message, iterations, cost and gradient norm.
void levenbergMarquardt(Fit& fit, const Unknowns& u, const IdentificationOptions& options, Eigen::VectorXd& theta,
                        Evaluation& cur, IdentificationSummary& s) {
  const auto n = static_cast<Eigen::Index>(u.size());
  auto say = [&](const std::string& line) {
    if (options.progress) options.progress(line);
  };
  s.initial_cost = cur.cost;
  double lambda = 0.0, nu = 2.0;
  {
    const Eigen::VectorXd diag = (cur.J.transpose() * cur.J).diagonal();
    lambda = options.initial_damping * std::max(infNorm(diag), std::numeric_limits<double>::min());
  }
  bool done = false;
  Eigen::VectorXd pg = projectedGradient(cur, theta, u);
  if (infNorm(pg) <= options.gradient_tolerance * cur.cost) {
    done = true;
    s.message = "the start satisfies the gradient test";
  }
  int rejections = 0;
  while (!done && s.iterations < options.max_iterations) {
    const Eigen::MatrixXd A = cur.J.transpose() * cur.J;
    const Eigen::VectorXd g = cur.J.transpose() * cur.r;
    // free unknowns: not held on a bound by the gradient
    std::vector<Eigen::Index> free;
    for (Eigen::Index j = 0; j < n; ++j)
      if (!((theta(j) <= u.lo(j) && g(j) > 0.0) || (theta(j) >= u.hi(j) && g(j) < 0.0))) free.push_back(j);
    const auto nf = static_cast<Eigen::Index>(free.size());
    if (nf == 0) {
      done = true;
      s.message = "every unknown is held on a bound";
      break;
    }
    Eigen::MatrixXd Af(nf, nf);
    Eigen::VectorXd gf(nf), Df(nf);
    const double dmax = infNorm(A.diagonal());
    for (Eigen::Index a = 0; a < nf; ++a) {
      gf(a) = g(free[static_cast<std::size_t>(a)]);
      for (Eigen::Index b = 0; b < nf; ++b)
        Af(a, b) = A(free[static_cast<std::size_t>(a)], free[static_cast<std::size_t>(b)]);
      // Marquardt scaling, floored where the data barely see an unknown
      Df(a) = std::max(Af(a, a), options.rank_tolerance * options.rank_tolerance * dmax);
    }
    Eigen::VectorXd step = Eigen::VectorXd::Zero(n);
    {
      Eigen::MatrixXd M = Af;
      M.diagonal() += lambda * Df;
      const Eigen::VectorXd df = M.ldlt().solve(-gf);
      for (Eigen::Index a = 0; a < nf; ++a) step(free[static_cast<std::size_t>(a)]) = df(a);
    }
    const double big = infNorm(step);
    if (big > options.max_scaled_step) step *= options.max_scaled_step / big;
    const Eigen::VectorXd trial_theta = (theta + step).cwiseMax(u.lo).cwiseMin(u.hi);
    const Eigen::VectorXd d = trial_theta - theta;
    const double predicted = -(g.dot(d) + 0.5 * d.dot(A * d));
    if (predicted <= options.cost_tolerance * cur.cost && lambda <= options.initial_damping * dmax) {
      // even the (nearly) undamped model of the cost promises nothing measurable
      done = true;
      s.message = "the predicted cost decrease is below cost_tolerance";
      break;
    }
    Evaluation next = fit.evaluate(trial_theta);
    const double actual = cur.cost - next.cost;
    const double rho = (next.finite && predicted > 0.0) ? actual / predicted : -1.0;
    if (next.finite && rho > options.acceptance_ratio) {
      ++s.iterations;
      rejections = 0;
      const double old_cost = cur.cost;
      theta = trial_theta;
      cur = std::move(next);
      lambda *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * rho - 1.0, 3));
      nu = 2.0;
      pg = projectedGradient(cur, theta, u);
      char b[200];
      std::snprintf(b, sizeof b, "identify: iteration %3d  cost %.9g  |step| %.3g  |g| %.3g  lambda %.3g", s.iterations,
                    cur.cost, infNorm(d), infNorm(pg), lambda);
      say(b);
      if (infNorm(d) < options.step_tolerance) {
        done = true;
        s.message = "the step is below step_tolerance";
      } else if (actual < options.cost_tolerance * old_cost) {
        done = true;
        s.message = "the cost decrease is below cost_tolerance";
      } else if (static_cast<double>(cur.r.size()) * actual < options.chi2_tolerance * cur.cost) {
        done = true;
        s.message = "the chi^2 decrease is below chi2_tolerance";
      } else if (infNorm(pg) <= options.gradient_tolerance * cur.cost) {
        done = true;
        s.message = "the projected gradient is below gradient_tolerance";
      }
    } else {
      ++rejections;
      lambda *= nu;
      nu *= 2.0;
      if (rejections >= options.max_rejections || !std::isfinite(lambda)) {
        s.status = Status::NoDescent;
        s.message = "no step lowers the cost (" + std::to_string(rejections) + " rejected steps in a row)";
        break;
      }
    }
  }
  if (done) {
    bool any_bound = false;
    for (Eigen::Index j = 0; j < n; ++j) any_bound = any_bound || theta(j) <= u.lo(j) || theta(j) >= u.hi(j);
    s.status = any_bound ? Status::AtBound : Status::Converged;
  } else if (s.status != Status::NoDescent) {
    s.status = Status::MaxIterations;
    s.message = "max_iterations (" + std::to_string(options.max_iterations) + ") reached";
  }
  s.cost = cur.cost;
  s.gradient_norm = infNorm(pg) / std::max(cur.cost, std::numeric_limits<double>::min());
}

// The estimates at `theta` (evaluation `cur`) with their bounds and the bound flags.
void fillEstimates(const Unknowns& u, const Eigen::VectorXd& theta, const Evaluation& cur, IdentificationSummary& s) {
  s.estimates.resize(u.size());
  for (std::size_t j = 0; j < u.size(); ++j) {
    FitEstimate& e = s.estimates[j];
    e.name = nameOf(u.list[j]);
    e.unit = unitOf(u.list[j]);
    e.initial = u.start[j];
    e.value = u.value(j, theta(static_cast<Eigen::Index>(j)));
    e.lower = *u.list[j].lower;
    e.upper = *u.list[j].upper;
    e.std_error = kNaN;
    e.relative_std_error = kNaN;
    const auto jj = static_cast<Eigen::Index>(j);
    e.at_bound = cur.finite && (theta(jj) <= u.lo(jj) || theta(jj) >= u.hi(jj));
    if (e.at_bound) {
      e.identifiable = false;
      e.note = std::string("on its ") + (theta(jj) <= u.lo(jj) ? "lower" : "upper") + " bound " +
               format("%.6g", theta(jj) <= u.lo(jj) ? e.lower : e.upper) + ": the data want a value outside the bounds";
    }
  }
}

// Gauss-Newton standard errors (a sandwich with each channel's residual variance) and
// correlations of the unknowns not on a bound, and the identifiability flags.
void estimateUncertainty(const Fit& fit, const Unknowns& u, const MeasuredTrial& trial,
                         const IdentificationOptions& options, const Evaluation& cur, IdentificationSummary& s) {
  const auto n = static_cast<Eigen::Index>(u.size());
  std::vector<Eigen::Index> free;
  for (Eigen::Index j = 0; j < n; ++j)
    if (!s.estimates[static_cast<std::size_t>(j)].at_bound) free.push_back(j);
  const auto nf = static_cast<Eigen::Index>(free.size());
  const auto N = static_cast<Eigen::Index>(trial.size());
  if (nf > 0) {
    Eigen::MatrixXd Jf(cur.J.rows(), nf);
    for (Eigen::Index a = 0; a < nf; ++a) Jf.col(a) = cur.J.col(free[static_cast<std::size_t>(a)]);
    Eigen::VectorXd cn = Jf.colwise().norm().transpose();
    for (Eigen::Index a = 0; a < nf; ++a)
      if (!(cn(a) > 0.0)) cn(a) = 1.0;
    const Eigen::MatrixXd Jn = Jf * cn.cwiseInverse().asDiagonal();
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Jn, Eigen::ComputeThinV);
    const Eigen::VectorXd sv = svd.singularValues();
    s.singular_values = sv;
    const Eigen::MatrixXd& V = svd.matrixV();
    const double smax = sv.size() ? sv(0) : 0.0;
    Eigen::VectorXd inv2 = Eigen::VectorXd::Zero(sv.size());
    std::vector<bool> undetermined(static_cast<std::size_t>(nf), false);
    for (Eigen::Index k = 0; k < sv.size(); ++k) {
      if (sv(k) > options.rank_tolerance * smax) {
        inv2(k) = 1.0 / (sv(k) * sv(k));
      } else {
        for (Eigen::Index a = 0; a < nf; ++a)
          if (std::abs(V(a, k)) > options.null_space_participation) undetermined[static_cast<std::size_t>(a)] = true;
      }
    }
    // (Jn' Jn)^+ and the sandwich with each channel's residual variance
    const Eigen::MatrixXd Hinv = V * inv2.asDiagonal() * V.transpose();
    Eigen::MatrixXd meat = Eigen::MatrixXd::Zero(nf, nf);
    const auto nc = static_cast<Eigen::Index>(fit.channels().size());
    const double dof = static_cast<double>(nc * N) / std::max(1.0, static_cast<double>(nc * N - nf));
    for (Eigen::Index i = 0; i < nc; ++i) {
      const double var = cur.r.segment(i * N, N).squaredNorm() / static_cast<double>(N) * dof;
      const auto Jc = Jn.middleRows(i * N, N);
      meat.noalias() += var * (Jc.transpose() * Jc);
    }
    const Eigen::MatrixXd covn = Hinv * meat * Hinv;
    const Eigen::MatrixXd cov = cn.cwiseInverse().asDiagonal() * covn * cn.cwiseInverse().asDiagonal();
    for (Eigen::Index a = 0; a < nf; ++a) {
      for (Eigen::Index b = 0; b < nf; ++b) {
        const double den = std::sqrt(cov(a, a) * cov(b, b));
        s.correlation(free[static_cast<std::size_t>(a)], free[static_cast<std::size_t>(b)]) =
            den > 0.0 ? cov(a, b) / den : kNaN;
      }
    }
    for (Eigen::Index a = 0; a < nf; ++a) {
      const Eigen::Index j = free[static_cast<std::size_t>(a)];
      FitEstimate& e = s.estimates[static_cast<std::size_t>(j)];
      const FitUnknown& q = u.list[static_cast<std::size_t>(j)];
      const double st = std::sqrt(std::max(cov(a, a), 0.0));  // std of theta_j
      if (undetermined[static_cast<std::size_t>(a)]) {
        e.identifiable = false;
        e.note = "the data do not determine it (a singular value below rank_tolerance)";
        continue;
      }
      if (q.kind != FitUnknown::Kind::InitialState) {
        e.std_error = std::abs(e.value) * st;
        e.relative_std_error = st;
      } else {
        e.std_error = u.state_scale(q.state) * st;
        e.relative_std_error = st;
      }
      if (e.relative_std_error > options.max_relative_std_error) {
        e.identifiable = false;
        e.note = "relative standard error " + format("%.3g", 100.0 * e.relative_std_error) + " % above " +
                 format("%.3g", 100.0 * options.max_relative_std_error) + " %";
      }
      double worst = 0.0;
      Eigen::Index with = -1;
      for (Eigen::Index b = 0; b < nf; ++b) {
        if (b == a) continue;
        const double rc = std::abs(s.correlation(j, free[static_cast<std::size_t>(b)]));
        if (rc > worst) {
          worst = rc;
          with = free[static_cast<std::size_t>(b)];
        }
      }
      if (with >= 0 && worst > options.max_correlation) {
        e.identifiable = false;
        const std::string c = "|correlation| " + format("%.6f", worst) + " with " +
                              s.estimates[static_cast<std::size_t>(with)].name + " above " +
                              format("%.6g", options.max_correlation);
        e.note = e.note.empty() ? c : e.note + "; " + c;
      }
    }
  }
}

// Each channel's RMS measured, at the start and of the residual, and the residual's lag-one
// autocorrelation.
void fillChannelFits(const Fit& fit, const MeasuredTrial& trial, const IdentificationOptions& options,
                     const Evaluation& first, const Evaluation& cur, IdentificationSummary& s) {
  for (int c = 0; c < kTrialChannelCount; ++c) {
    ChannelFit& cf = s.channels[static_cast<std::size_t>(c)];
    cf.channel = static_cast<TrialChannel>(c);
    cf.weight = options.weights[static_cast<std::size_t>(c)];
    const bool fitted = std::find(fit.channels().begin(), fit.channels().end(), c) != fit.channels().end();
    cf.fitted = fitted;
    if (!trial.has(cf.channel)) continue;
    const std::vector<double>& m = trial.channel(cf.channel);
    double ss = 0, r0 = 0, r1 = 0, lag = 0, prev = 0;
    const std::size_t N = m.size();
    for (std::size_t k = 0; k < N; ++k) {
      ss += m[k] * m[k];
      const auto kk = static_cast<Eigen::Index>(k);
      if (first.sim.y.cols() > kk) r0 += std::pow(first.sim.y(c, kk) - m[k], 2);
      if (cur.sim.y.cols() > kk) {
        const double e = cur.sim.y(c, kk) - m[k];
        r1 += e * e;
        if (k > 0) lag += e * prev;
        prev = e;
      }
    }
    cf.rms_measured = std::sqrt(ss / static_cast<double>(N));
    cf.rms_initial = std::sqrt(r0 / static_cast<double>(N));
    cf.rms_residual = std::sqrt(r1 / static_cast<double>(N));
    cf.residual_autocorrelation = r1 > 0.0 ? lag / r1 : 0.0;
    cf.residual_white = std::abs(cf.residual_autocorrelation) <= options.max_residual_autocorrelation;
  }
}

}  // namespace

IdentificationResult identifyTable(const TableParams& nominal, const MeasuredTrial& trial,
                                   const std::vector<FitUnknown>& unknowns, const IdentificationOptions& options) {
  const auto clock0 = std::chrono::steady_clock::now();
  checkTrial(trial);
  if (unknowns.empty()) throw std::invalid_argument("identifyTable: nothing to estimate");
  for (const double w : options.weights)
    if (!(w >= 0.0) || !std::isfinite(w)) throw std::invalid_argument("identifyTable: weights must be >= 0");
  const Unknowns u = prepareUnknowns(nominal, unknowns, options);
  Fit fit(nominal, trial, u, options);
  const auto n = static_cast<Eigen::Index>(u.size());

  IdentificationResult res;
  IdentificationSummary& s = res.summary;
  s.samples = trial.size();
  s.substeps = substepsFor(trial.dt, options.max_step);

  Eigen::VectorXd theta = Eigen::VectorXd::Zero(n);
  Evaluation cur = fit.evaluate(theta);
  const Evaluation first = cur;
  if (!cur.finite) {
    s.status = Status::IntegratorFailure;
    s.message = "the simulation at the start is not finite from sample " + std::to_string(cur.sim.failed_at) +
                " (t = " + format("%.6g", trial.t0 + static_cast<double>(cur.sim.failed_at) * trial.dt) +
                " s): the table left its stroke or the RK4 step is unstable (lower max_step)";
  } else {
    levenbergMarquardt(fit, u, options, theta, cur, s);
  }

  res.table = fit.table(theta);
  res.initial_state = fit.initialState(theta);
  fillEstimates(u, theta, cur, s);
  s.correlation = Eigen::MatrixXd::Constant(n, n, kNaN);
  if (cur.finite) estimateUncertainty(fit, u, trial, options, cur, s);
  fillChannelFits(fit, trial, options, first, cur, s);
  res.fit = cur.sim;
  s.simulations = fit.simulations;
  s.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - clock0).count();
  return res;
}

}  // namespace shaketraj
