#pragma once
/// \file table_model.hpp
/// The table model a TableParams describes, chosen at run time among the compiled ones:
/// ShaketableModel (paper eq. 12), ShaketableValveModel with a spool lag (valve_tau > 0), and
/// SpecimenTableModel on either for a specimen of 1 to kMaxSpecimenModes modes.

#include <cstdio>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

#include "shaketraj/models/shaketable.hpp"
#include "shaketraj/models/shaketable_valve.hpp"
#include "shaketraj/models/specimen_modes.hpp"
#include "shaketraj/models/table_params.hpp"
#include "shaketraj/models/table_specimen.hpp"

namespace shaketraj {

/// The most specimen modes the library's solvers are compiled for: the build's
/// SHAKETRAJ_MAX_SPECIMEN_MODES (models/specimen_modes.hpp; default 3, at most
/// kSpecimenModesLimit). A model's state size is fixed at compile time (4 or 5 table states
/// and 2 per mode), and every solver is compiled once per model; a specimen with more modes is
/// refused with this number and the build setting that raises it in the message
/// (docs/models.md, "The specimen").
inline constexpr int kMaxSpecimenModes = SHAKETRAJ_MAX_SPECIMEN_MODES;
static_assert(kMaxSpecimenModes >= 1, "SHAKETRAJ_MAX_SPECIMEN_MODES is at least 1");

/// The default least number of fixed steps in a period of a specimen mode, 1/f, for the
/// methods that step the model at a fixed step (the discrete PRONTO, the transcription, the
/// identification's and the emulator's RK4): RK4's phase error over one period at 10 steps is
/// about 0.3 % (the jobs refuse a mode the step does not resolve and name the step that would).
inline constexpr double kDefaultStepsPerModePeriod = 10.0;

/// Why a fixed step `step` [s] does not resolve `specimen` (each mode's period 1/f spans at
/// least `steps_per_period` steps): the first mode that it does not, with the largest step that
/// would; empty when every mode is resolved.
inline std::string specimenStepProblem(const SpecimenParams& specimen, double step, double steps_per_period) {
  for (std::size_t i = 0; i < specimen.modes.size(); ++i) {
    const double f = specimen.modes[i].frequency, largest = 1.0 / (steps_per_period * f);
    if (step > largest * (1.0 + 1e-12)) {
      char b[240];
      std::snprintf(b, sizeof b,
                    "mode %zu at %.4g Hz needs a step of at most %.4g ms (%g steps per period); the step is %.4g ms",
                    i + 1, f, 1e3 * largest, steps_per_period, 1e3 * step);
      return b;
    }
  }
  return {};
}

/// Whether a specimen of `modes` modes has a compiled model (0 <= modes <= kMaxSpecimenModes).
constexpr bool specimenModesCompiled(int modes) { return modes >= 0 && modes <= kMaxSpecimenModes; }

/// The most modes a build can be configured for (SHAKETRAJ_MAX_SPECIMEN_MODES at most this):
/// it keeps the solvers' fixed-size workspaces small for a thread's stack (at 20 states a
/// model evaluation's Hessians take 71 kB, and a PRONTO backward sweep holds seven).
inline constexpr int kSpecimenModesLimit = SHAKETRAJ_SPECIMEN_MODES_LIMIT;

/// The message for a specimen with more modes than kMaxSpecimenModes.
inline std::string specimenModesMessage(int modes) {
  std::string m = "the specimen has " + std::to_string(modes) + " modes; the solvers are compiled for at most " +
                  std::to_string(kMaxSpecimenModes);
  if (modes <= kSpecimenModesLimit)
    return m + ": configure the build with -DSHAKETRAJ_MAX_SPECIMEN_MODES=" + std::to_string(modes) +
           " to compile them for " + std::to_string(modes);
  return m + ", and a build for at most " + std::to_string(kSpecimenModesLimit) +
         " (SHAKETRAJ_MAX_SPECIMEN_MODES): keep the modes that carry most of the specimen's mass";
}

namespace detail {
/// f(SpecimenTableModel<Base, n>(p)) for n = p.specimen.size(), tried from N to
/// kMaxSpecimenModes (an instantiation per count); throws std::invalid_argument beyond.
template <class Base, int N = 1, class F>
decltype(auto) visitSpecimenModes(const TableParams& p, F&& f) {
  if (p.specimen.size() == N) return f(SpecimenTableModel<Base, N>(p));
  if constexpr (N < kMaxSpecimenModes)
    return visitSpecimenModes<Base, N + 1>(p, f);
  else
    throw std::invalid_argument(specimenModesMessage(p.specimen.size()));
}
}  // namespace detail

/// Calls f(model) with the model of `p` (a temporary, valid during the call): the spool lag
/// when p.valve_tau > 0, the specimen's modes when it has any. f must return the same type for
/// every model. Throws std::invalid_argument for a specimen with more than kMaxSpecimenModes
/// modes.
template <class F>
decltype(auto) visitTableModel(const TableParams& p, F&& f) {
  using Result = std::invoke_result_t<F, ShaketableModel<double>>;
  const bool lag = p.valve_tau > 0.0;
  if (p.specimen.empty()) {
    if (lag) return static_cast<Result>(f(ShaketableValveModel<double>(p)));
    return static_cast<Result>(f(ShaketableModel<double>(p)));
  }
  if (lag) return static_cast<Result>(detail::visitSpecimenModes<ShaketableValveModel<double>>(p, f));
  return static_cast<Result>(detail::visitSpecimenModes<ShaketableModel<double>>(p, f));
}

/// The table's own states of model M (4, or 5 with the spool lag); a specimen's modes follow.
template <class M>
constexpr int tableStatesOf() {
  if constexpr (requires { M::nb; })
    return M::nb;
  else
    return M::nx;
}

/// The table's acceleration in state x of model m: (Ap dP + F)/Mt, F the specimen's force.
template <class M>
double tableAccelerationOf(const M& m, const typename M::State& x) {
  if constexpr (requires { m.tableAcceleration(x); })
    return m.tableAcceleration(x);
  else
    return m.params().Ap * x(2) / m.params().Mt;
}

}  // namespace shaketraj
