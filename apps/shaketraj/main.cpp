// shaketraj: compatible trajectories for servo-hydraulic shaketables.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <string>

#include "commands.hpp"
#include "shaketraj/io/errors.hpp"
#include "shaketraj/solvers/integrator.hpp"

int main(int argc, char** argv) {
  using namespace shaketraj;
  CLI::App app{"shaketraj: compatible trajectories for servo-hydraulic shaketables"};
  app.set_version_flag("--version", std::string("shaketraj ") + SHAKETRAJ_VERSION, "Print the version and exit");
  app.require_subcommand(1);
  int exit_code = cli::kOk;
  cli::registerDescribe(app, exit_code);
  cli::registerPrepare(app, exit_code);
  cli::registerSpectrum(app, exit_code);
  cli::registerSynth(app, exit_code);
  cli::registerSolve(app, exit_code);
  cli::registerCheck(app, exit_code);
  cli::registerPeriodic(app, exit_code);
  cli::registerBatch(app, exit_code);
  cli::registerIdentify(app, exit_code);
  cli::registerEmulate(app, exit_code);
  cli::registerIterate(app, exit_code);
  cli::registerOnline(app, exit_code);
  cli::registerQualify(app, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : cli::kBadInput;
  } catch (const InputError& e) {
    std::fprintf(stderr, "shaketraj: error: %s\n", e.what());
    return cli::kBadInput;
  } catch (const IntegrationError& e) {
    std::fprintf(stderr, "shaketraj: numerical failure: %s\n", e.what());
    return cli::kNumericalFailure;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "shaketraj: error: %s\n", e.what());
    return cli::kFailure;
  }
  return exit_code;
}
