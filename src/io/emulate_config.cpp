#include "shaketraj/io/emulate_config.hpp"

#include <cmath>

#include "io/config_blocks.hpp"
#include "io/record_config.hpp"
#include "io/yaml_node.hpp"
#include "shaketraj/io/drive_file.hpp"
#include "shaketraj/models/table_model.hpp"

namespace shaketraj {

namespace {

using detail::nonNegative;
using detail::positive;

using detail::ConfigNode;

EmulateConfig emulateFromRoot(const ConfigNode& root) {
  root.requireMapWithKeys({"table", "specimen", "drive", "servo", "noise", "record_dP", "substeps", "output"});
  EmulateConfig c;
  c.source = root.file();
  c.table = detail::parseTableBlock(root.child("table"));
  const auto specimen = detail::readJobSpecimen(root, c.table);
  if (specimen && !specimenModesCompiled(c.table.params.specimen.size()))
    root.child("specimen").fail(specimenModesMessage(c.table.params.specimen.size()));
  const ConfigNode d = root.child("drive");
  d.requireMapWithKeys({"file", "random"});
  if (d.has("file") == d.has("random")) d.fail("give exactly one of `file` (a drive file) or `random`");
  if (d.has("file")) {
    c.drive_file = detail::resolveAgainstConfig(d.string("file"), d.file());
  } else {
    const ConfigNode r = d.child("random");
    r.requireMapWithKeys({"duration", "rate_hz", "f_min", "f_max", "rms", "fade", "seed"});
    c.duration = positive(r, "duration");
    c.emulation.dt = 1.0 / positive(r, "rate_hz");
    c.random.f_min = positive(r, "f_min");
    c.random.f_max = positive(r, "f_max");
    if (!(c.random.f_max > c.random.f_min)) r.child("f_max").fail("must be above f_min");
    if (!(c.random.f_max < 0.5 / c.emulation.dt)) r.child("f_max").fail("must be below half the rate (Nyquist)");
    c.random.rms = positive(r, "rms");
    if (c.random.rms > c.table.params.u_max) r.child("rms").fail("must not exceed the table's spool stroke u_max");
    if (r.has("fade")) c.random.fade = nonNegative(r, "fade");
    if (r.has("seed")) c.random.seed = detail::parseSeed(r);
  }
  if (root.has("servo")) {
    const ConfigNode s = root.child("servo");
    s.requireMapWithKeys({"kp", "kv"});
    if (s.has("kp")) c.emulation.kp = nonNegative(s, "kp");
    if (s.has("kv")) c.emulation.kv = nonNegative(s, "kv");
  }
  if (root.has("noise")) {
    const ConfigNode n = root.child("noise");
    n.requireMapWithKeys({"fraction", "seed"});
    if (n.has("fraction")) c.emulation.noise_fraction = nonNegative(n, "fraction");
    if (n.has("seed")) c.emulation.seed = detail::parseSeed(n);
  }
  if (root.has("record_dP")) c.emulation.record_dP = root.child("record_dP").asBool();
  if (root.has("substeps")) {
    const ConfigNode s = root.child("substeps");
    c.emulation.substeps = s.asInt();
    if (c.emulation.substeps < 1) s.fail("must be at least 1");
  }
  // a drive file's step is known when it is read (emulateTrial checks it then)
  if (specimen && c.drive_file.empty())
    detail::checkSpecimenResolved(*specimen, c.emulation.dt / c.emulation.substeps, c.emulation.steps_per_mode_period,
                                  "substeps (the RK4 step, 1/(rate_hz substeps))");
  c.output_directory = detail::parseOutputBlock(root.child("output"));
  return c;
}

}  // namespace

EmulateConfig loadEmulateConfig(const std::string& path) { return emulateFromRoot(ConfigNode::loadFile(path)); }

EmulateConfig parseEmulateConfig(const std::string& yaml_text, const std::string& origin) {
  return emulateFromRoot(ConfigNode::loadText(yaml_text, origin));
}

void emulateDrive(EmulateConfig& c, std::vector<double>& u_ff, std::vector<double>& x_ref) {
  if (!c.drive_file.empty()) {
    const DriveSignal d = readDriveFile(c.drive_file);
    u_ff = d.u;
    x_ref = d.x_ref;
    c.emulation.dt = d.dt();
    c.emulation.t0 = d.t0;
    return;
  }
  const auto n = static_cast<std::size_t>(std::llround(c.duration / c.emulation.dt)) + 1;
  u_ff = bandLimitedNoise(n, c.emulation.dt, c.random);
  x_ref.clear();
}

}  // namespace shaketraj
