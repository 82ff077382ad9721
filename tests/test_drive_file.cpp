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
}

TEST(DriveFile, ResamplingIsExactForQuadraticsAndAccurateForASine) {
  std::vector<double> t, u, x;
  for (int i = 0; i <= 2000; ++i) {
    const double ti = 1e-3 * i;
    t.push_back(ti);
    u.push_back(1e-3 * std::sin(2 * M_PI * 5 * ti));
    x.push_back(0.01 + 0.2 * ti - 0.3 * ti * ti);
  }
  const DriveSignal d = resampleDrive(t, u, x, 1024.0, 10.0);
  EXPECT_EQ(d.size(), 2049u);  // floor(2 s x 1024 Hz) + 1
  EXPECT_DOUBLE_EQ(d.t0, 10.0);
  double eu = 0, ex = 0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    const double ti = static_cast<double>(i) / 1024.0;
    eu = std::max(eu, std::abs(d.u[i] - 1e-3 * std::sin(2 * M_PI * 5 * ti)));
    ex = std::max(ex, std::abs(d.x_ref[i] - (0.01 + 0.2 * ti - 0.3 * ti * ti)));
  }
  EXPECT_LT(ex, 1e-13) << "exact up to rounding";
  EXPECT_LT(eu, 1e-3 * 1e-5) << "5 Hz on a 1 ms grid: relative error below 1e-5";
  EXPECT_THROW(resampleDrive(t, u, x, 0.0), std::invalid_argument);
  EXPECT_THROW(resampleDrive({0.0}, {0.0}, {0.0}, 100.0), std::invalid_argument);
}

TEST(DriveFile, WritesAndReadsBackWithChecks) {
  const fs::path dir = fs::temp_directory_path() / ("shaketraj_drive_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  DriveSignal d;
  d.rate_hz = 1024;
  d.t0 = 2.0;
  for (int i = 0; i < 100; ++i) {
    d.u.push_back(1e-4 * i - 3e-3);
    d.x_ref.push_back(std::sin(0.1 * i));
  }
  const std::string bin = driveBinary(d);
  ASSERT_EQ(bin.size(), 1600u);
  // Little-endian float64: the first 8 bytes are u[0] = -3e-3.
  double first = 0;
  std::memcpy(&first, bin.data(), 8);  // the test machine is little-endian (x86-64, arm64)
  EXPECT_EQ(first, -3e-3);
  writeFileAtomically((dir / "drive.f64").string(), bin);
  writeFileAtomically((dir / "drive.json").string(), driveSidecar(d, bin, "drive.f64").dump());
  const DriveSignal r = readDriveFile((dir / "drive.json").string());
  EXPECT_EQ(r.u, d.u);
  EXPECT_EQ(r.x_ref, d.x_ref);
  EXPECT_EQ(r.rate_hz, 1024);
  EXPECT_EQ(r.t0, 2.0);
  const std::string csv = driveCsv(d);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "t,u,x_ref");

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
  fs::remove_all(dir);
}
