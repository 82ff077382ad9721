// libFuzzer target: the record readers (CSV, PEER AT2, plain columns, auto-detection).
// Any input must either parse into finite samples on a positive step or raise an
// InputError; anything else (a crash, another exception, a sanitizer report) is a bug.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "shaketraj/io/errors.hpp"
#include "shaketraj/io/record.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace shaketraj;
  const std::string text(reinterpret_cast<const char*>(data), size);
  // The first byte picks the format and the spec, the rest is the file.
  const unsigned sel = size ? data[0] : 0u;
  RecordSpec spec;
  const RecordFormat formats[4] = {RecordFormat::Auto, RecordFormat::Csv, RecordFormat::At2, RecordFormat::Column};
  const char* names[4] = {"fuzz.txt", "fuzz.csv", "fuzz.at2", "fuzz.dat"};
  spec.format = formats[sel & 3u];
  spec.path = names[(sel >> 2) & 3u];
  if (sel & 16u) spec.units = AccelUnits::G;
  if (sel & 32u) spec.dt = 0.01;
  if (sel & 64u) spec.window = std::array<double, 2>{0.02, 0.5};
  try {
    const Accelerogram r = parseRecordText(size ? text.substr(1) : text, spec);
    if (!(r.dt > 0) || !std::isfinite(r.dt) || r.a.empty()) std::abort();
    for (double a : r.a)
      if (!std::isfinite(a)) std::abort();
  } catch (const InputError&) {
  }
  return 0;
}
