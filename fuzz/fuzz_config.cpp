// libFuzzer target: the YAML configuration loaders (table, prepare, solve, check,
// periodic, batch suite, identify, iterate, emulate, online, qualify, specimen); the first
// byte selects one. Any input must either load or raise an InputError naming the origin.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "shaketraj/io/check_config.hpp"
#include "shaketraj/io/emulate_config.hpp"
#include "shaketraj/io/errors.hpp"
#include "shaketraj/io/identify_config.hpp"
#include "shaketraj/io/iterate_config.hpp"
#include "shaketraj/io/online_config.hpp"
#include "shaketraj/io/periodic_config.hpp"
#include "shaketraj/io/prepare_config.hpp"
#include "shaketraj/io/qualify_config.hpp"
#include "shaketraj/io/solve_config.hpp"
#include "shaketraj/io/suite.hpp"
#include "shaketraj/io/table_config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace shaketraj;
  const std::string text(reinterpret_cast<const char*>(data), size);
  const unsigned sel = size ? data[0] % 12u : 0u;
  const std::string body = size ? text.substr(1) : text;
  try {
    if (sel == 0) parseTableConfig(body, "fuzz.yaml");
    if (sel == 1) parsePrepareConfig(body, "fuzz.yaml");
    // Relative paths resolve beside a config that does not exist: no file is read except
    // what an absolute path names, which the corpus does not use.
    if (sel == 2) parseSolveConfig(body, "/nonexistent/fuzz.yaml");
    if (sel == 3) parseCheckConfig(body, "/nonexistent/fuzz.yaml");
    if (sel == 4) parsePeriodicConfig(body, "/nonexistent/fuzz.yaml");
    if (sel == 5) parseSuiteConfig(body, "/nonexistent/fuzz.yaml");
    if (sel == 6) parseIdentifyConfig(body, "/nonexistent/fuzz.yaml");
    if (sel == 7) parseIterateConfig(body, "/nonexistent/fuzz.yaml");
    if (sel == 8) parseEmulateConfig(body, "/nonexistent/fuzz.yaml");
    if (sel == 9) parseOnlineConfig(body, "/nonexistent/fuzz.yaml");
    if (sel == 10) parseQualifyConfig(body, "/nonexistent/fuzz.yaml");
    if (sel == 11) parseSpecimenConfig(body, "fuzz.yaml");
  } catch (const InputError& e) {
    if (std::string(e.what()).empty()) std::abort();
  }
  return 0;
}
