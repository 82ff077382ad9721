#pragma once
// Internal: the `measured:` block of a job (identify; also the drive iteration's) and the keys
// of a fit (identify's root; the drive iteration's `iteration.identify`), read strictly with
// ConfigNode:
//   measured: {path: trial.csv, columns: {t: time, u: cmd}, scale: {u: 1.5e-4},
//              command_hold: zero_order}
//   estimate: [Mt, Kl], initial: {...}, bounds: {...}, weights: {...}, fit: {...}
// Errors are InputErrors naming the file, line and key.

#include "io/yaml_node.hpp"
#include "shaketraj/io/identify_config.hpp"

namespace shaketraj::detail {

/// Parses a `measured:` mapping (keys path, columns, scale, command_hold). `dP_required`: a
/// job that weights dP needs the column. The hold goes to `hold` when the key is present.
MeasuredSpec parseMeasuredBlock(const ConfigNode& n, bool dP_required, CommandHold& hold);

/// Parses the fit keys of `n` (`estimate`, required; `initial`, `bounds`, `weights`, `fit`)
/// into `unknowns` and `options`, and checks every start against its bounds and `table`
/// (docs/identification.md). Returns whether `weights` gives dP a positive weight (the
/// measured file must then have the column). Other keys of `n` are the caller's to check.
bool parseEstimation(const ConfigNode& n, const TableParams& table, std::vector<FitUnknown>& unknowns,
                     IdentificationOptions& options);

}  // namespace shaketraj::detail
