#include "shaketraj/solvers/transcription.hpp"

#include <IpIpoptApplication.hpp>
#include <IpIpoptData.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <chrono>
#include <cstdio>
#include <exception>
#include <stdexcept>

namespace shaketraj {

namespace {

// Ipopt's default nlp_lower/upper_bound_inf are -+1e19: any bound beyond is "none".
constexpr double kIpoptInf = 2e19;

double ipoptBound(double b) { return std::isfinite(b) ? b : (b > 0 ? kIpoptInf : -kIpoptInf); }

template <class Model>
class TranscriptionNlp final : public Ipopt::TNLP {
 public:
  using Transcription = HermiteSimpsonTranscription<Model>;
  TranscriptionNlp(Transcription& tr, const TranscriptionOptions& o, SolverSummary& s)
      : tr_(tr), o_(o), sum_(s), clock_(std::chrono::steady_clock::now()), last_(clock_) {}

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac, Ipopt::Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = tr_.variables();
    m = tr_.constraints();
    nnz_jac = tr_.jacobianNonzeros();
    nnz_h = tr_.hessianNonzeros();
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* xl, Ipopt::Number* xu, Ipopt::Index m, Ipopt::Number* gl,
                       Ipopt::Number* gu) override {
    Eigen::VectorXd lo, hi;
    tr_.variableBounds(lo, hi);
    for (Ipopt::Index i = 0; i < n; ++i) {
      xl[i] = ipoptBound(lo(i));
      xu[i] = ipoptBound(hi(i));
    }
    tr_.constraintBounds(lo, hi);
    for (Ipopt::Index j = 0; j < m; ++j) {
      gl[j] = ipoptBound(lo(j));
      gu[j] = ipoptBound(hi(j));
    }
    return true;
  }
  bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool, Ipopt::Number*, Ipopt::Number*,
                          Ipopt::Index, bool, Ipopt::Number*) override {
    if (init_x) Eigen::Map<Eigen::VectorXd>(x, n) = tr_.initialGuess();
    return true;
  }
  bool eval_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number& f) override {
    f = tr_.objective(Eigen::Map<const Eigen::VectorXd>(x, n));
    return std::isfinite(f);
  }
  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number* g) override {
    Eigen::Map<Eigen::VectorXd> gm(g, n);
    tr_.gradient(Eigen::Map<const Eigen::VectorXd>(x, n), gm);
    return true;
  }
  bool eval_g(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Index m, Ipopt::Number* g) override {
    Eigen::Map<Eigen::VectorXd> gm(g, m);
    tr_.constraintValues(Eigen::Map<const Eigen::VectorXd>(x, n), gm);
    return gm.allFinite();
  }
  bool eval_jac_g(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Index nele, Ipopt::Index* iRow,
                  Ipopt::Index* jCol, Ipopt::Number* values) override {
    if (values == nullptr) {
      tr_.jacobianStructure(iRow, jCol);
      return true;
    }
    tr_.jacobianValues(Eigen::Map<const Eigen::VectorXd>(x, n), values);
    return Eigen::Map<const Eigen::VectorXd>(values, nele).allFinite();
  }
  bool eval_h(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number sigma, Ipopt::Index m,
              const Ipopt::Number* lambda, bool, Ipopt::Index nele, Ipopt::Index* iRow, Ipopt::Index* jCol,
              Ipopt::Number* values) override {
    if (values == nullptr) {
      tr_.hessianStructure(iRow, jCol);
      return true;
    }
    tr_.hessianValues(Eigen::Map<const Eigen::VectorXd>(x, n), sigma, Eigen::Map<const Eigen::VectorXd>(lambda, m),
                      values);
    return Eigen::Map<const Eigen::VectorXd>(values, nele).allFinite();
  }
  bool intermediate_callback(Ipopt::AlgorithmMode, Ipopt::Index iter, Ipopt::Number obj, Ipopt::Number inf_pr,
                             Ipopt::Number inf_du, Ipopt::Number mu, Ipopt::Number, Ipopt::Number, Ipopt::Number,
                             Ipopt::Number alpha_pr, Ipopt::Index ls_trials, const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities*) override {
    const auto now = std::chrono::steady_clock::now();
    const double time_s = std::chrono::duration<double>(now - last_).count();
    last_ = now;
    IpoptDetails& d = *sum_.ipopt;
    if (iter == 0) d.initial_objective = obj;
    d.mu = mu;
    d.line_search_trials += ls_trials;
    d.iterations = iter;
    if (o_.progress) {
      char b[200];
      std::snprintf(b, sizeof b,
                    "ipopt: iter %3d  objective %.12g  inf_pr %.2e  inf_du %.2e  mu %.1e  step %.4f  %.2fs", iter, obj,
                    inf_pr, inf_du, mu, alpha_pr, time_s);
      try {
        o_.progress(b);
      } catch (...) {  // a progress that throws stops the solve (core/progress.hpp), not inside Ipopt
        stopped_by_ = std::current_exception();
        return false;
      }
    }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Ipopt::Index n, const Ipopt::Number* x, const Ipopt::Number*,
                         const Ipopt::Number*, Ipopt::Index, const Ipopt::Number*, const Ipopt::Number*,
                         Ipopt::Number obj, const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    z_ = Eigen::Map<const Eigen::VectorXd>(x, n);
    objective_ = obj;
  }

  Eigen::VectorXd z_;
  double objective_ = 0.0;
  std::exception_ptr stopped_by_;  ///< what the progress threw (the solve then stops)

 private:
  Transcription& tr_;
  const TranscriptionOptions& o_;
  SolverSummary& sum_;
  std::chrono::steady_clock::time_point clock_, last_;
};

SolverStatus statusOf(Ipopt::ApplicationReturnStatus s, std::string& message) {
  switch (s) {
    case Ipopt::Solve_Succeeded:
      message = "Ipopt: optimal solution found";
      return SolverStatus::Converged;
    case Ipopt::Solved_To_Acceptable_Level:
      message = "Ipopt: solved to acceptable level";
      return SolverStatus::Converged;
    case Ipopt::Maximum_Iterations_Exceeded:
      message = "Ipopt: maximum number of iterations exceeded";
      return SolverStatus::MaxIterations;
    case Ipopt::Maximum_CpuTime_Exceeded:
      message = "Ipopt: maximum CPU time exceeded";
      return SolverStatus::MaxIterations;
    case Ipopt::Restoration_Failed:
      message = "Ipopt: restoration phase failed";
      return SolverStatus::LineSearchFailed;
    case Ipopt::Error_In_Step_Computation:
      message = "Ipopt: error in step computation";
      return SolverStatus::LineSearchFailed;
    case Ipopt::Infeasible_Problem_Detected:
      message = "Ipopt: converged to a point of local infeasibility (the bounds cannot all be met)";
      return SolverStatus::Infeasible;
    case Ipopt::Invalid_Number_Detected:
      message = "Ipopt: the model returned a non-finite value";
      return SolverStatus::IntegratorFailed;
    default:
      message = "Ipopt failure (status " + std::to_string(static_cast<int>(s)) + ")";
      return SolverStatus::InvalidProblem;
  }
}

}  // namespace

template <DynamicsModel Model>
Solution<Model> solveByTranscription(const TrackingProblem<Model>& problem, const TranscriptionOptions& o) {
  const auto t_start = std::chrono::steady_clock::now();
  Solution<Model> sol;
  SolverSummary& sum = sol.summary;
  IpoptDetails& det = sum.ipopt.emplace();
  sum.solver = "Ipopt (Hermite-Simpson)";
  if (!problem.model || !problem.reference || !(problem.T > 0) || !(o.grid_dt > 0)) {
    sum.status = SolverStatus::InvalidProblem;
    sum.message = "the problem needs a model, a reference, T > 0 and grid_dt > 0";
    return sol;
  }
  const int N = static_cast<int>(std::ceil(problem.T / o.grid_dt - 1e-9));
  HermiteSimpsonTranscription<Model> tr(problem, std::max(1, N), o.periodic);
  Ipopt::SmartPtr<TranscriptionNlp<Model>> nlp = new TranscriptionNlp<Model>(tr, o, sum);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", o.print_level);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetNumericValue("tol", o.tolerance);
  app->Options()->SetNumericValue("constr_viol_tol", o.constraint_tolerance);
  app->Options()->SetIntegerValue("max_iter", o.max_iterations);
  app->Options()->SetStringValue("mu_strategy", "adaptive");
  app->Options()->SetStringValue("hessian_approximation", o.exact_hessian ? "exact" : "limited-memory");
  if (o.derivative_test) app->Options()->SetStringValue("derivative_test", "second-order");
  Ipopt::ApplicationReturnStatus st = app->Initialize();
  if (st == Ipopt::Solve_Succeeded) st = app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(nlp)));
  if (nlp->stopped_by_) std::rethrow_exception(nlp->stopped_by_);
  sum.status = statusOf(st, sum.message);
  if (Ipopt::IsValid(app->Statistics())) {
    double dual = 0, primal = 0, compl_ = 0, kkt = 0;
    app->Statistics()->Infeasibilities(dual, primal, compl_, kkt);
    det.kkt_error = kkt;
    det.primal_infeasibility = primal;
    det.dual_infeasibility = dual;
    Ipopt::Index nf = 0, ng = 0, ngf = 0, nj = 0, nh = 0;
    app->Statistics()->NumberOfEvaluations(nf, ng, ngf, nj, nh);
    sum.evaluations = nf;
    det.gradient_evaluations = ngf;
    det.hessian_evaluations = nh;
    det.intervals = tr.intervals();
    char b[160];
    std::snprintf(b, sizeof b, "; %d intervals of %.4g ms, final primal infeasibility %.2e, dual %.2e", tr.intervals(),
                  1e3 * tr.step(), primal, dual);
    sum.message += b;
  }
  if (nlp->z_.size() == tr.variables()) {
    const int P = tr.points();
    sol.t.resize(static_cast<std::size_t>(P));
    sol.x.resize(sol.t.size());
    sol.u.resize(sol.t.size());
    sol.x_desired.resize(sol.t.size());
    sol.u_desired.resize(sol.t.size());
    for (int j = 0; j < P; ++j) {
      const auto js = static_cast<std::size_t>(j);
      sol.t[js] = tr.time(j);
      sol.x[js] = tr.state(nlp->z_, j);
      sol.u[js] = tr.input(nlp->z_, j);
      sol.x_desired[js] = tr.desiredState(j);
      sol.u_desired[js] = tr.desiredInput(j);
    }
    sum.objective = nlp->objective_;
    checkBoundsOf(problem, sol, o.active_threshold, o.violation_tolerance);
  }
  sum.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return sol;
}

template Solution<ShaketableModel<double>> solveByTranscription<ShaketableModel<double>>(
    const TrackingProblem<ShaketableModel<double>>&, const TranscriptionOptions&);
template Solution<HybridPressureModel<double>> solveByTranscription<HybridPressureModel<double>>(
    const TrackingProblem<HybridPressureModel<double>>&, const TranscriptionOptions&);
#define SHAKETRAJ_INSTANTIATE_TRANSCRIPTION_SPECIMEN(N)                                   \
  template Solution<SpecimenTableModel<ShaketableModel<double>, N>> solveByTranscription( \
      const TrackingProblem<SpecimenTableModel<ShaketableModel<double>, N>>&, const TranscriptionOptions&);
SHAKETRAJ_FOR_EACH_SPECIMEN_MODES(SHAKETRAJ_INSTANTIATE_TRANSCRIPTION_SPECIMEN)
#undef SHAKETRAJ_INSTANTIATE_TRANSCRIPTION_SPECIMEN

}  // namespace shaketraj
