#include "problems/csdp_lmi.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <stdexcept>

extern "C" {
#include <csdp/declarations.h>
}

namespace shaketraj::detail {

namespace {

// CSDP arrays are 1-based: element 0 is allocated and unused.
struct SparseBlockStorage {
  std::vector<double> entries;
  std::vector<int> i, j;
  sparseblock block{};
};

// Owner of everything CSDP allocates (initsoln, alloc_mat, makefill) and of the problem
// data we hand it, so that every path out of solveLmi frees it.
class CsdpRun {
 public:
  CsdpRun() = default;
  CsdpRun(const CsdpRun&) = delete;
  CsdpRun& operator=(const CsdpRun&) = delete;
  ~CsdpRun() {
    if (solution_allocated_) {
      free_mat(X);
      free_mat(Z);
      std::free(y);
    }
    if (work_allocated_) {
      free_mat(work1);
      free_mat(work2);
      free_mat(work3);
      free_mat(Zi);
      free_mat(dZ);
      free_mat(dX);
      free_mat_packed(bestx);
      free_mat_packed(bestz);
      free_mat_packed(cholxinv);
      free_mat_packed(cholzinv);
    }
    for (sparseblock* p = fill.blocks; p != nullptr;) {
      std::free(p->entries);
      std::free(p->iindices);
      std::free(p->jindices);
      sparseblock* next = p->next;
      std::free(p);
      p = next;
    }
  }

  // Problem data (ours).
  std::vector<blockrec> c_blocks;
  std::vector<std::vector<double>> c_data;
  blockmatrix C{};
  std::vector<double> a;
  std::vector<constraintmatrix> constraints;
  std::vector<std::unique_ptr<SparseBlockStorage>> sparse;
  std::vector<sparseblock*> byblocks;

  // CSDP-allocated.
  blockmatrix X{}, Z{};
  double* y = nullptr;
  bool solution_allocated_ = false;
  blockmatrix work1{}, work2{}, work3{}, Zi{}, dZ{}, dX{};
  blockmatrix bestx{}, bestz{}, cholxinv{}, cholzinv{};
  bool work_allocated_ = false;
  constraintmatrix fill{nullptr};

  // Work vectors (ours).
  std::vector<double> besty, rhs, dy, dy1, Fp, O, diagO;
  std::vector<std::vector<double>> workvec;
};

// Asymmetry beyond rounding is a caller's error; CSDP reads the upper triangle of the
// constraint blocks and all of C, so C is symmetrised below.
bool isSymmetric(const Eigen::MatrixXd& M) {
  return (M - M.transpose()).cwiseAbs().maxCoeff() <= 1e-12 * std::max(1.0, M.cwiseAbs().maxCoeff());
}

// libsdp 6.2 has a function-local static in op_o() (`nm` shows `work.0` in op_o.o; its
// use is not documented), and CSDP makes no reentrancy promise: every call into CSDP
// below holds this lock, conservatively. The problems here are tiny (microseconds).
std::mutex& csdpMutex() {
  static std::mutex m;
  return m;
}

}  // namespace

std::string csdpReturnCodeText(int code) {
  switch (code) {
    case 0:
      return "solved";
    case 1:
      return "primal infeasible (the LMI is unbounded)";
    case 2:
      return "dual infeasible (the LMI has no feasible point)";
    case 3:
      return "solved to reduced accuracy";
    case 4:
      return "maximum number of iterations reached";
    case 5:
      return "stuck at the edge of primal feasibility";
    case 6:
      return "stuck at the edge of dual feasibility";
    case 7:
      return "lack of progress";
    case 8:
      return "X, Z or O was singular";
    case 9:
      return "NaN or Inf detected";
    default:
      return "unknown CSDP return code " + std::to_string(code);
  }
}

LmiSolution solveLmi(const LmiProblem& problem, const LmiSolverOptions& options) {
  const int nb = static_cast<int>(problem.blocks.size());
  const int k = static_cast<int>(problem.c.size());
  if (nb == 0 || k == 0) throw std::invalid_argument("solveLmi: no blocks or no variables");
  if (static_cast<int>(problem.F0.size()) != nb || static_cast<int>(problem.F.size()) != k)
    throw std::invalid_argument("solveLmi: F0 needs one matrix per block and F one list per variable");
  int n = 0;
  for (int b = 0; b < nb; ++b) {
    const int s = problem.blocks[b].size;
    if (s <= 0) throw std::invalid_argument("solveLmi: empty block");
    n += s;
    if (problem.F0[b].rows() != s || problem.F0[b].cols() != s || !isSymmetric(problem.F0[b]))
      throw std::invalid_argument("solveLmi: F0 block " + std::to_string(b) + " is not a symmetric matrix of its size");
  }

  CsdpRun run;
  // C = -F0.
  run.c_blocks.resize(nb + 1);
  run.c_data.resize(nb + 1);
  for (int b = 1; b <= nb; ++b) {
    const LmiBlockShape& shape = problem.blocks[b - 1];
    const Eigen::MatrixXd F0 = 0.5 * (problem.F0[b - 1] + problem.F0[b - 1].transpose());
    blockrec& r = run.c_blocks[b];
    r.blocksize = shape.size;
    if (shape.diagonal()) {
      r.blockcategory = DIAG;
      run.c_data[b].assign(shape.size + 1, 0.0);
      for (int i = 1; i <= shape.size; ++i) run.c_data[b][i] = -F0(i - 1, i - 1);
      r.data.vec = run.c_data[b].data();
    } else {
      r.blockcategory = MATRIX;
      run.c_data[b].assign(static_cast<std::size_t>(shape.size) * shape.size, 0.0);
      for (int j = 1; j <= shape.size; ++j)
        for (int i = 1; i <= shape.size; ++i) run.c_data[b][ijtok(i, j, shape.size)] = -F0(i - 1, j - 1);
      r.data.mat = run.c_data[b].data();
    }
  }
  run.C.nblocks = nb;
  run.C.blocks = run.c_blocks.data();

  run.a.assign(k + 1, 0.0);
  for (int i = 1; i <= k; ++i) run.a[i] = problem.c(i - 1);

  // Constraint matrices A_i = F_i: upper triangles, blocks linked in increasing order.
  run.constraints.resize(k + 1);
  for (int i = 1; i <= k; ++i) {
    const std::vector<Eigen::MatrixXd>& Fi = problem.F[i - 1];
    if (static_cast<int>(Fi.size()) != nb)
      throw std::invalid_argument("solveLmi: F[" + std::to_string(i - 1) + "] needs one matrix per block");
    sparseblock* tail = nullptr;
    run.constraints[i].blocks = nullptr;
    for (int b = 1; b <= nb; ++b) {
      const LmiBlockShape& shape = problem.blocks[b - 1];
      const Eigen::MatrixXd& M = Fi[b - 1];
      if (M.rows() != shape.size || M.cols() != shape.size || !isSymmetric(M))
        throw std::invalid_argument("solveLmi: F[" + std::to_string(i - 1) + "] block " + std::to_string(b - 1) +
                                    " is not a symmetric matrix of its size");
      auto s = std::make_unique<SparseBlockStorage>();
      s->entries.push_back(0.0);
      s->i.push_back(0);
      s->j.push_back(0);
      for (int col = 1; col <= shape.size; ++col)
        for (int row = shape.diagonal() ? col : 1; row <= col; ++row) {
          const double v = M(row - 1, col - 1);
          if (v == 0.0) continue;
          s->entries.push_back(v);
          s->i.push_back(row);
          s->j.push_back(col);
        }
      if (s->entries.size() == 1) continue;  // this variable does not enter block b
      if (shape.diagonal()) {
        for (int r = 0; r < shape.size; ++r)
          for (int c = 0; c < shape.size; ++c)
            if (r != c && M(r, c) != 0.0)
              throw std::invalid_argument("solveLmi: off-diagonal entry in a diagonal block");
      }
      sparseblock& sb = s->block;
      sb.next = nullptr;
      sb.nextbyblock = nullptr;
      sb.entries = s->entries.data();
      sb.iindices = s->i.data();
      sb.jindices = s->j.data();
      sb.numentries = static_cast<int>(s->entries.size()) - 1;
      sb.blocknum = b;
      sb.blocksize = shape.size;
      sb.constraintnum = i;
      sb.issparse = 1;
      if (tail == nullptr)
        run.constraints[i].blocks = &sb;
      else
        tail->next = &sb;
      tail = &sb;
      run.sparse.push_back(std::move(s));
    }
    if (run.constraints[i].blocks == nullptr)
      throw std::invalid_argument("solveLmi: variable " + std::to_string(i - 1) + " appears in no block");
  }

  // Cross links between the blocks of equal number in successive constraints, and the
  // first block of each number (what easy_sdp() sets up before calling sdp()).
  for (int i = 1; i <= k; ++i) {
    for (sparseblock* p = run.constraints[i].blocks; p != nullptr; p = p->next) {
      for (int j = i + 1; j <= k && p->nextbyblock == nullptr; ++j)
        for (sparseblock* q = run.constraints[j].blocks; q != nullptr; q = q->next)
          if (q->blocknum == p->blocknum) {
            p->nextbyblock = q;
            break;
          }
    }
  }
  run.byblocks.assign(nb + 1, nullptr);
  for (int i = 1; i <= k; ++i)
    for (sparseblock* p = run.constraints[i].blocks; p != nullptr; p = p->next)
      if (run.byblocks[p->blocknum] == nullptr) run.byblocks[p->blocknum] = p;

  // Working storage, sized as CSDP documents for sdp().
  alloc_mat(run.C, &run.work1);
  alloc_mat(run.C, &run.work2);
  alloc_mat(run.C, &run.work3);
  alloc_mat(run.C, &run.Zi);
  alloc_mat(run.C, &run.dZ);
  alloc_mat(run.C, &run.dX);
  alloc_mat_packed(run.C, &run.bestx);
  alloc_mat_packed(run.C, &run.bestz);
  alloc_mat_packed(run.C, &run.cholxinv);
  alloc_mat_packed(run.C, &run.cholzinv);
  run.work_allocated_ = true;
  const std::size_t nk = static_cast<std::size_t>(std::max(n, k)) + 1;
  run.workvec.assign(8, std::vector<double>(nk, 0.0));
  run.diagO.assign(nk, 0.0);
  run.besty.assign(k + 1, 0.0);
  run.rhs.assign(k + 1, 0.0);
  run.dy.assign(k + 1, 0.0);
  run.dy1.assign(k + 1, 0.0);
  run.Fp.assign(k + 1, 0.0);
  const int ldam = (k % 2 == 0) ? k + 1 : k;
  run.O.assign(static_cast<std::size_t>(ldam) * ldam, 0.0);

  const std::lock_guard<std::mutex> lock(csdpMutex());
  int print_level = options.print_level;
  makefill(k, run.C, run.constraints.data(), &run.fill, run.work1, print_level);
  sort_entries(k, run.C, run.constraints.data());
  initsoln(n, k, run.C, run.a.data(), run.constraints.data(), &run.X, &run.y, &run.Z);
  run.solution_allocated_ = true;

  paramstruc params{};
  params.axtol = options.tolerance;
  params.atytol = options.tolerance;
  params.objtol = options.tolerance;
  params.pinftol = 1.0e8;  // CSDP defaults from here on
  params.dinftol = 1.0e8;
  params.maxiter = options.max_iterations;
  params.minstepfrac = 0.90;
  params.maxstepfrac = 0.97;
  params.minstepp = 1.0e-8;
  params.minstepd = 1.0e-8;
  params.usexzgap = 1;
  params.tweakgap = 0;
  params.affine = 0;
  params.perturbobj = 1;
  params.fastmode = 0;

  LmiSolution out;
  double pobj = 0, dobj = 0;
  std::vector<double>* w = run.workvec.data();
  out.return_code =
      sdp(n, k, run.C, run.a.data(), 0.0, run.constraints.data(), run.byblocks.data(), run.fill, run.X, run.y, run.Z,
          run.cholxinv, run.cholzinv, &pobj, &dobj, run.work1, run.work2, run.work3, w[0].data(), w[1].data(),
          w[2].data(), w[3].data(), w[4].data(), w[5].data(), w[6].data(), w[7].data(), run.diagO.data(), run.bestx,
          run.besty.data(), run.bestz, run.Zi, run.O.data(), run.rhs.data(), run.dZ, run.dX, run.dy.data(),
          run.dy1.data(), run.Fp.data(), print_level, params);
  out.primal_objective = pobj;
  out.dual_objective = dobj;
  out.relative_gap = std::abs(dobj - pobj) / (1.0 + std::abs(dobj) + std::abs(pobj));
  out.y.resize(k);
  for (int i = 1; i <= k; ++i) out.y(i - 1) = run.y[i];
  return out;
}

}  // namespace shaketraj::detail
