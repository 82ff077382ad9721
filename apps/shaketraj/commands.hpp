#pragma once
// The subcommands of the shaketraj CLI. Each registers itself on the app and returns
// the exit code through the callback; the CLI holds no numerics.
#include <CLI/CLI.hpp>

namespace shaketraj::cli {

/// Exit codes of the CLI.
enum ExitCode : int { kOk = 0, kFailure = 1, kBadInput = 2, kNumericalFailure = 3 };

void registerDescribe(CLI::App& app, int& exit_code);
void registerPrepare(CLI::App& app, int& exit_code);
void registerSpectrum(CLI::App& app, int& exit_code);
void registerSynth(CLI::App& app, int& exit_code);
void registerSolve(CLI::App& app, int& exit_code);
void registerCheck(CLI::App& app, int& exit_code);
void registerPeriodic(CLI::App& app, int& exit_code);
void registerBatch(CLI::App& app, int& exit_code);
void registerIdentify(CLI::App& app, int& exit_code);
void registerEmulate(CLI::App& app, int& exit_code);
void registerIterate(CLI::App& app, int& exit_code);
void registerOnline(CLI::App& app, int& exit_code);
void registerQualify(CLI::App& app, int& exit_code);

}  // namespace shaketraj::cli
