// The figure of `shaketraj spectrum` (io/spectrum_plot.hpp): its units are the CSV's.
#include <gtest/gtest.h>

#include <string>

#include "shaketraj/io/spectrum_plot.hpp"

using namespace shaketraj;

TEST(Plot, TheSpectrumFigureIsInTheUnitsOfItsCsv) {
  ResponseSpectrum s;
  s.damping = 0.05;
  s.period = {0.1, 1.0};
  s.psa = {3.0, 1.0};
  s.psv = {0.05, 0.16};
  s.sd = {7.6e-4, 2.5e-2};
  const SpectrumFigure f = spectrumFigure(s, "quake.at2");
  EXPECT_EQ(f.options.ylabel, "PSA [m/s^2]");
  EXPECT_EQ(f.series.y, s.psa) << "the plotted values are the CSV's";
  const std::string csv = spectrumCsv(s);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "period_s,psa_m_s2,psv_m_s,sd_m");
  EXPECT_TRUE(f.options.log_x);
  EXPECT_NE(f.options.title.find("5% damping: quake.at2"), std::string::npos) << f.options.title;
}
