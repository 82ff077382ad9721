#pragma once
/// \file progress.hpp
/// The progress callback every solver and run takes.

#include <functional>
#include <string>

namespace shaketraj {

/// Receives one line of progress per call (no trailing newline), e.g. to print to stderr;
/// empty: silent. Each options struct of a solver or a run has one field of this type,
/// `progress`, for the lines of that solver or run; a run that calls other solvers leaves
/// the progress in their options as it finds it (the lines of a PRONTO solve inside a
/// periodic run go to PeriodicSolveOptions::pronto.driver.progress). It is called on the
/// solving thread. It may throw to stop the run: the exception reaches the caller of the
/// solver or run (Ipopt and NLopt are stopped and it is rethrown after them, never through
/// their frames).
using ProgressFn = std::function<void(const std::string&)>;

}  // namespace shaketraj
