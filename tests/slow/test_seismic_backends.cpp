// Example I solved by PRONTO (on CVODES, the reference, and discrete-time) and by the Ipopt
// back end on the first 10 s of the shipped synthetic record (issue 6): the objectives agree
// within 1e-3 relative once the collocation grid is fine, the difference shrinks as the grid
// is refined, and u(t) agrees within 1% RMS; the same for the NLopt back end (LQR-prestabilised
// single shooting, about 70 s).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "shaketraj/io/record.hpp"
#include "shaketraj/problems/seismic.hpp"
#include "shaketraj/problems/weights_design.hpp"

using namespace shaketraj;

namespace {

// PRONTO on its continuous back end (CVODES).
SeismicSolverOptions continuousPronto() {
  SeismicSolverOptions o;
  o.pronto.backend = ProntoBackend::Continuous;
  return o;
}

// RMS(u_a - u_b)/RMS(u_b) at the times of b, u_a linearly interpolated (exact where the
// grids coincide).
double relativeRmsDifference(const SeismicResult& a, const SeismicResult& b) {
  const auto& ta = a.solution.t;
  double du = 0, uu = 0;
  std::size_t j = 0;
  for (std::size_t k = 0; k < b.solution.t.size(); ++k) {
    const double t = b.solution.t[k];
    while (j + 2 < ta.size() && ta[j + 1] < t) ++j;
    const double s = std::clamp((t - ta[j]) / (ta[j + 1] - ta[j]), 0.0, 1.0);
    const double ua = (1 - s) * a.solution.u[j](0) + s * a.solution.u[j + 1](0);
    du += std::pow(ua - b.solution.u[k](0), 2);
    uu += std::pow(b.solution.u[k](0), 2);
  }
  return std::sqrt(du / uu);
}

// The motion of data/synthetic.yaml: the shipped record with prepare {Q: [0.156, 0.395], R: 1}.
ConsistentMotion syntheticMotion() {
  RecordSpec rs;
  rs.path = std::string(SHAKETRAJ_SOURCE_DIR) + "/data/synthetic_default.csv";
  rs.format = RecordFormat::Csv;
  rs.units = AccelUnits::G;
  ConsistentMotionOptions mo;
  mo.q_p = 0.156;
  mo.q_v = 0.395;
  mo.r = 1.0;
  return ConsistentMotion(readRecord(rs), mo);
}

// Table A on the first 10 s, the weights of the shipped jobs (data/synthetic.yaml).
SeismicProblemSpec firstTenSeconds() {
  SeismicProblemSpec spec;
  spec.table = referenceTableA();
  spec.t_end = 10.0;
  spec.P1 = areTerminalWeight(spec.table, spec.Q, spec.R);
  return spec;
}

// The reference of both tests: PRONTO on CVODES on that window.
struct Reference {
  ConsistentMotion motion = syntheticMotion();
  SeismicProblemSpec spec = firstTenSeconds();
  SeismicResult pronto = solveSeismic(motion, spec, continuousPronto());
};

}  // namespace

TEST(SeismicBackends, IpoptAgreesWithProntoOnTheSyntheticRecord) {
  const Reference ref;
  const ConsistentMotion& motion = ref.motion;
  const SeismicProblemSpec& spec = ref.spec;
  const SeismicResult& pronto = ref.pronto;
  ASSERT_TRUE(pronto.solution.summary.converged()) << pronto.solution.summary.fullReport();
  const double J = pronto.solution.summary.objective;
  {  // the discrete-time PRONTO (the CLI's default) at its default step
    const SeismicResult d = solveSeismic(motion, spec, SeismicSolverOptions{});
    ASSERT_TRUE(d.solution.summary.converged()) << d.solution.summary.fullReport();
    EXPECT_LT(std::abs(d.solution.summary.objective - J) / J, 1e-3);
    EXPECT_LT(relativeRmsDifference(d, pronto), 0.01);
  }
  std::vector<double> diff;
  for (double h : {4e-3, 2e-3}) {
    SeismicSolverOptions o;
    o.method = SeismicSolverOptions::Method::Ipopt;
    o.ipopt.grid_dt = h;
    const SeismicResult r = solveSeismic(motion, spec, o);
    ASSERT_TRUE(r.solution.summary.converged()) << r.solution.summary.fullReport();
    diff.push_back(std::abs(r.solution.summary.objective - J) / J);
    RecordProperty("ipopt_h" + std::to_string(static_cast<int>(std::lround(h * 1e4))) + "e-4",
                   std::to_string(r.solution.summary.objective));
    if (h == 2e-3) {
      EXPECT_LT(diff.back(), 1e-3) << "ipopt " << r.solution.summary.objective << " pronto " << J;
      EXPECT_LT(relativeRmsDifference(r, pronto), 0.01);
      EXPECT_LT(r.max_abs_u, spec.u_max);
    }
  }
  EXPECT_LT(diff[1], diff[0]) << "refining the grid brings the objective closer to PRONTO's";
}

TEST(SeismicBackends, NloptAgreesWithProntoOnTheSyntheticRecord) {
  const Reference ref;
  const SeismicResult& pronto = ref.pronto;
  const SeismicProblemSpec& spec = ref.spec;
  ASSERT_TRUE(pronto.solution.summary.converged()) << pronto.solution.summary.fullReport();
  const double J = pronto.solution.summary.objective;
  SeismicSolverOptions o;
  o.method = SeismicSolverOptions::Method::Nlopt;  // its defaults: LQR-prestabilised L-BFGS
  const SeismicResult r = solveSeismic(ref.motion, spec, o);
  const SolverSummary& s = r.solution.summary;
  ASSERT_TRUE(s.converged()) << s.briefReport() << "\n" << s.message;
  RecordProperty("nlopt_objective", std::to_string(s.objective));
  RecordProperty("nlopt_evaluations", std::to_string(s.evaluations));
  EXPECT_LT(std::abs(s.objective - J) / J, 1e-3) << "nlopt " << s.objective << " pronto " << J;
  EXPECT_LT(relativeRmsDifference(r, pronto), 0.01);
  EXPECT_LT(r.max_abs_u, spec.u_max);
  EXPECT_TRUE(s.active.empty()) << "no bound is near on this window";
}
