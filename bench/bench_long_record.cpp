// Memory of long records: Example I on synthetic records of growing length at 200 Hz
// (default 75, 150, 300 and 600 s; the 600 s one is the 10-minute record), table A,
// the weights of data/synthetic.yaml. Each solve runs in its own child process, whose peak
// resident set (wait4 ru_maxrss) is the figure: it should grow linearly with the length
// and stay under 1 GiB at 10 minutes.
//
//   build/bench/bench_long_record [--durations 75,150,300,600] [--dt 0.005]
//                                 [--method discrete|continuous] [--step 0.001]
//
// A timing app (one run per length, figures printed), not a Google Benchmark.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "shaketraj/problems/seismic.hpp"
#include "shaketraj/problems/weights_design.hpp"
#include "shaketraj/signal/synthetic.hpp"

using namespace shaketraj;

namespace {

struct Args {
  std::vector<double> durations{75, 150, 300, 600};
  double dt = 0.005;
  bool discrete = true;
  double step = 1e-3;
};

// The child: synthesise, prepare, solve; print one line; exit 0 when converged.
[[noreturn]] void solveOne(double duration, const Args& a) {
  SyntheticRecordOptions so;
  so.duration = duration;
  so.dt = a.dt;
  so.strong_end = duration - 20.0;  // strong shaking over (almost) the whole record
  const Accelerogram rec = synthesizeRecord(so);
  ConsistentMotionOptions mo;
  mo.q_p = 0.156;
  mo.q_v = 0.395;
  mo.r = 1.0;
  mo.rest_tail = 0.0;
  const ConsistentMotion motion(rec, mo);
  SeismicProblemSpec spec;
  spec.table = referenceTableA();
  spec.P1 = areTerminalWeight(spec.table, spec.Q, spec.R);
  spec.t_begin = motion.t0();
  spec.t_end = motion.endTime();
  SeismicSolverOptions o;
  o.pronto.backend = a.discrete ? ProntoBackend::Discrete : ProntoBackend::Continuous;
  o.pronto.discrete.step = a.step;
  const auto c0 = std::chrono::steady_clock::now();
  const SeismicResult r = solveSeismic(motion, spec, o);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count();
  const SolverSummary& s = r.solution.summary;
  std::printf("%8.0f %9zu %9zu %-10s %5d %9.2f %14.8g %10.4f", duration, rec.size(), r.solution.t.size(),
              toString(s.status), s.pronto->iterations, wall, s.objective, r.window.rms_accel_error);
  std::fflush(stdout);
  std::_Exit(s.converged() ? 0 : 3);
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--durations") {
      a.durations.clear();
      std::stringstream ss(v);
      std::string item;
      while (std::getline(ss, item, ',')) a.durations.push_back(std::atof(item.c_str()));
    } else if (k == "--dt") {
      a.dt = std::atof(v.c_str());
    } else if (k == "--method") {
      a.discrete = v != "continuous";
    } else if (k == "--step") {
      a.step = std::atof(v.c_str());
    } else {
      std::fprintf(stderr,
                   "usage: bench_long_record [--durations 75,150,300,600] [--dt 0.005] "
                   "[--method discrete|continuous] [--step 0.001]\n");
      return 2;
    }
  }
  std::printf("Example I, synthetic records at %.0f Hz, table A, PRONTO %s\n", 1.0 / a.dt,
              a.discrete ? "discrete-time (RK4 fixed step)" : "on CVODES");
  std::printf("%8s %9s %9s %-10s %5s %9s %14s %10s %10s %12s\n", "T [s]", "samples", "grid", "status", "iter",
              "wall [s]", "objective", "rms acc", "RSS [MiB]", "MiB per min");
  int worst = 0;
  for (double d : a.durations) {
    std::fflush(stdout);
    const pid_t pid = fork();
    if (pid == 0) solveOne(d, a);
    int status = 0;
    struct rusage ru {};
    wait4(pid, &status, 0, &ru);
    const double mib = static_cast<double>(ru.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
    std::printf(" %10.1f %12.1f\n", mib, mib / (d / 60.0));
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 4;
    if (code > worst) worst = code;
  }
  return worst;
}
