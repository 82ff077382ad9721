// Drive files (issue 7): resampling at the controller rate, the raw float64 layout, the
// sidecar, and reading back with the checks.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "shaketraj/io/atomic_file.hpp"
#include "shaketraj/io/drive_file.hpp"
#include "shaketraj/io/errors.hpp"

using namespace shaketraj;
namespace fs = std::filesystem;

TEST(DriveFile, Crc32MatchesTheStandardCheckValue) {
  EXPECT_EQ(crc32("123456789"), 0xCBF43926u);  // the CRC-32/ISO-HDLC check value
  EXPECT_EQ(crc32(""), 0u);
  // zlib's: the same value for a string of every byte value as a bitwise computation.
  std::string all;
  for (int i = 0; i < 256; ++i) all.push_back(static_cast<char>(i));
  std::uint32_t c = 0xFFFFFFFFu;
  for (char ch : all) {
    c ^= static_cast<unsigned char>(ch);
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
  }
  EXPECT_EQ(crc32(all), c ^ 0xFFFFFFFFu);
}

TEST(DriveFile, ResamplingIsExactForQuadraticsAndAccurateForASine) {
  DriveSource src;
  for (int i = 0; i <= 2000; ++i) {
    const double ti = 1e-3 * i;
    src.t.push_back(ti);
    src.u.push_back(1e-3 * std::sin(2 * M_PI * 5 * ti));
    src.x_ref.push_back(0.01 + 0.2 * ti - 0.3 * ti * ti);
    src.v_ref.push_back(0.2 - 0.6 * ti);
    src.a_ref.push_back(-0.6);
  }
  const DriveSignal d = resampleDrive(src, 1024.0, 10.0);
  EXPECT_EQ(d.size(), 2049u);  // floor(2 s x 1024 Hz) + 1
  EXPECT_DOUBLE_EQ(d.t0, 10.0);
  double eu = 0, ex = 0, ev = 0, ea = 0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    const double ti = static_cast<double>(i) / 1024.0;
    eu = std::max(eu, std::abs(d.u[i] - 1e-3 * std::sin(2 * M_PI * 5 * ti)));
    ex = std::max(ex, std::abs(d.x_ref[i] - (0.01 + 0.2 * ti - 0.3 * ti * ti)));
    ev = std::max(ev, std::abs(d.v_ref[i] - (0.2 - 0.6 * ti)));
    ea = std::max(ea, std::abs(d.a_ref[i] + 0.6));
    EXPECT_EQ(d.command[i], d.u[i]) << "the default command is the spool in metres";
  }
  EXPECT_LT(ex, 1e-13) << "exact up to rounding";
  EXPECT_LT(ev, 1e-13);
  EXPECT_LT(ea, 1e-13);
  EXPECT_LT(eu, 1e-3 * 1e-5) << "5 Hz on a 1 ms grid: relative error below 1e-5";
  EXPECT_THROW(resampleDrive(src, 0.0), std::invalid_argument);
  DriveSource one{{0.0}, {0.0}, {0.0}, {0.0}, {0.0}};
  EXPECT_THROW(resampleDrive(one, 100.0), std::invalid_argument);
  DriveSource short_v = src;
  short_v.v_ref.pop_back();
  EXPECT_THROW(resampleDrive(short_v, 100.0), std::invalid_argument);
  DriveScaling no_u_max;  // volts, but no u_max
  EXPECT_THROW(resampleDrive(src, 100.0, 0.0, no_u_max), std::invalid_argument);
}

TEST(DriveFile, TheCommandInVoltsPercentOrMilliamperes) {
  DriveSource src{{0.0, 0.5, 1.0}, {-1.5e-3, 0.0, 0.75e-3}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
  DriveScaling volts;
  volts.u_max = 1.5e-3;  // +-10 V = +-1.5 mm, the default
  const DriveSignal v = resampleDrive(src, 2.0, 0.0, volts);
  ASSERT_EQ(v.size(), 3u);
  EXPECT_DOUBLE_EQ(v.command[0], -10.0);
  EXPECT_DOUBLE_EQ(v.command[1], 0.0);
  EXPECT_DOUBLE_EQ(v.command[2], 5.0);
  DriveScaling pct{CommandUnit::Percent, 100.0, 0.0, 1.5e-3};
  EXPECT_DOUBLE_EQ(resampleDrive(src, 2.0, 0.0, pct).command[2], 50.0);
  DriveScaling loop_4_20{CommandUnit::MilliAmpere, 8.0, 12.0, 1.5e-3};  // 4 mA at -u_max, 20 mA at +u_max
  const DriveSignal ma = resampleDrive(src, 2.0, 0.0, loop_4_20);
  EXPECT_DOUBLE_EQ(ma.command[0], 4.0);
  EXPECT_DOUBLE_EQ(ma.command[1], 12.0);
  EXPECT_DOUBLE_EQ(ma.command[2], 16.0);
  EXPECT_DOUBLE_EQ(loop_4_20.spool(20.0), 1.5e-3);
  EXPECT_STREQ(unitSymbol(CommandUnit::Percent), "%");
}

namespace {
DriveSignal sampleDrive() {
  DriveSignal d;
  d.rate_hz = 1024;
  d.t0 = 2.0;
  d.scaling = {CommandUnit::Volt, 10.0, 0.0, 1.5e-3};
  for (int i = 0; i < 100; ++i) {
    d.u.push_back(1e-5 * i - 3e-4);
    d.command.push_back(d.scaling.command(d.u.back()));
    d.x_ref.push_back(std::sin(0.1 * i));
    d.v_ref.push_back(std::cos(0.1 * i));
    d.a_ref.push_back(-std::sin(0.1 * i));
  }
  return d;
}
}  // namespace

TEST(DriveFile, WritesAndReadsBackWithChecks) {
  const fs::path dir = fs::temp_directory_path() / ("shaketraj_drive_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const DriveSignal d = sampleDrive();
  const std::string bin = driveBinary(d);
  ASSERT_EQ(bin.size(), 100u * 5 * 8);
  // Little-endian float64, interleaved: command[0] = -2 V, then u[0] = -3e-4 m.
  double first[2] = {0, 0};
  std::memcpy(first, bin.data(), 16);  // the test machine is little-endian (x86-64, arm64)
  EXPECT_EQ(first[0], d.command[0]);
  EXPECT_EQ(first[1], -3e-4);
  writeFileAtomically((dir / "drive.f64").string(), bin);
  const std::string sidecar = driveSidecar(d, bin, "drive.f64").dump();
  writeFileAtomically((dir / "drive.json").string(), sidecar);
  for (const char* key : {"\"version\": 2", "\"channels\": [\"command\", \"u\", \"x_ref\", \"v_ref\", \"a_ref\"]",
                          "\"units\": [\"V\", \"m\", \"m\", \"m/s\", \"m/s^2\"]", "\"full_scale\": 10",
                          "\"u_max_m\": 0.0015", "command = offset + full_scale * u / u_max_m", "x_ref = x_d"})
    EXPECT_NE(sidecar.find(key), std::string::npos) << key << "\n" << sidecar;
  const DriveSignal r = readDriveFile((dir / "drive.json").string());
  EXPECT_EQ(r.command, d.command);
  EXPECT_EQ(r.u, d.u);
  EXPECT_EQ(r.x_ref, d.x_ref);
  EXPECT_EQ(r.v_ref, d.v_ref);
  EXPECT_EQ(r.a_ref, d.a_ref);
  EXPECT_EQ(r.rate_hz, 1024);
  EXPECT_EQ(r.t0, 2.0);
  EXPECT_EQ(r.scaling.unit, CommandUnit::Volt);
  EXPECT_EQ(r.scaling.full_scale, 10.0);
  EXPECT_EQ(r.scaling.u_max, 1.5e-3);
  const std::string csv = driveCsv(d);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "t_s,command_V,u_m,x_ref_m,v_ref_m_s,a_ref_m_s2");
  DriveSignal pct = d;
  pct.scaling.unit = CommandUnit::Percent;
  EXPECT_EQ(driveCsv(pct).substr(0, 24), "t_s,command_percent,u_m,");

  // A flipped byte, or a truncated file, is caught.
  std::string bad = bin;
  bad[100] ^= 0x01;
  writeFileAtomically((dir / "drive.f64").string(), bad);
  try {
    readDriveFile((dir / "drive.json").string());
    ADD_FAILURE() << "a corrupted file must be refused";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("CRC-32 mismatch"), std::string::npos) << e.what();
  }
  writeFileAtomically((dir / "drive.f64").string(), bin.substr(0, 800));
  try {
    readDriveFile((dir / "drive.json").string());
    ADD_FAILURE() << "a truncated file must be refused";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("800 bytes"), std::string::npos) << e.what();
  }
  // A version 1 sidecar (channels u, x_ref) is named as such.
  std::string v1 = sidecar;
  v1.replace(v1.find("\"version\": 2"), 12, "\"version\": 1");
  writeFileAtomically((dir / "drive.json").string(), v1);
  try {
    readDriveFile((dir / "drive.json").string());
    ADD_FAILURE() << "version 1 must be refused";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("unsupported version 1"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}
