#include "io/drive_config.hpp"

#include "shaketraj/io/drive_file.hpp"

namespace shaketraj::detail {

double defaultFullScale(CommandUnit unit) {
  switch (unit) {
    case CommandUnit::Volt:
      return 10.0;  // +-10 V, the usual servo-valve command
    case CommandUnit::Percent:
      return 100.0;
    case CommandUnit::MilliAmpere:
      return 10.0;  // +-10 mA, a common servo-valve rated current
    case CommandUnit::Metre:
      return 1.0;
  }
  return 1.0;
}

DriveSpec parseDriveBlock(const ConfigNode& d, double table_u_max) {
  d.requireMapWithKeys({"rate", "command"});
  DriveSpec s;
  const ConfigNode r = d.child("rate");
  s.rate_hz = r.asNumber();
  if (!(s.rate_hz > 0.0)) r.fail("must be positive [Hz], e.g. 1024");
  s.scaling.unit = CommandUnit::Volt;
  s.scaling.u_max = table_u_max;
  if (d.has("command")) {
    const ConfigNode c = d.child("command");
    c.requireMapWithKeys({"unit", "full_scale", "offset", "u_max"});
    if (c.has("unit") && !parseCommandUnit(c.string("unit"), s.scaling.unit))
      c.child("unit").fail("unknown unit '" + c.string("unit") + "'; expected V, %, mA or m");
    if (c.has("u_max")) {
      s.scaling.u_max = c.number("u_max");
      if (!(s.scaling.u_max > 0.0)) c.child("u_max").fail("must be positive [m]");
    }
    s.scaling.full_scale = defaultFullScale(s.scaling.unit);
    if (c.has("full_scale")) {
      s.scaling.full_scale = c.number("full_scale");
      if (s.scaling.full_scale == 0.0) c.child("full_scale").fail("must be nonzero");
    }
    if (c.has("offset")) s.scaling.offset = c.number("offset");
    if (s.scaling.unit == CommandUnit::Metre && (c.has("full_scale") || c.has("offset") || c.has("u_max")))
      c.fail("a command in metres is the spool position itself: full_scale, offset and u_max do not apply");
  } else {
    s.scaling.full_scale = defaultFullScale(s.scaling.unit);
  }
  return s;
}

}  // namespace shaketraj::detail
