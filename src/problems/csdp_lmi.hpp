#pragma once
// Internal: one wrapper around CSDP (Debian libsdp-dev) for small dense LMI problems.
// Nothing above this file sees a CSDP structure.
//
// Problem (CSDP's "dual" form, the usual LMI form):
//   minimise  c'y   subject to   F(y) = F0 + sum_i y_i F_i  >= 0  (block diagonal, PSD)
// CSDP writes it as min a'y s.t. sum_i y_i A_i - C = Z >= 0, so A_i = F_i, C = -F0, a = c.
//
// CSDP is driven through its full sdp() interface, not easy_sdp(): easy_sdp() reads
// ./param.csdp from the current directory and prints to stdout at its default print
// level 1; here the parameters are ours, the print level is 0 unless asked for, and
// the result does not depend on the working directory.

#include <Eigen/Core>
#include <string>
#include <vector>

namespace shaketraj::detail {

/// The structure of a block: a dense symmetric matrix, or a diagonal one (a vector of
/// scalar inequalities).
enum class LmiBlockKind { Dense, Diagonal };

/// One diagonal block of the LMI.
struct LmiBlockShape {
  int size = 0;
  LmiBlockKind kind = LmiBlockKind::Dense;
  bool diagonal() const { return kind == LmiBlockKind::Diagonal; }
};

/// min c'y s.t. F0 + sum_i y_i F_i >= 0, each matrix block diagonal with `blocks` shapes.
struct LmiProblem {
  std::vector<LmiBlockShape> blocks;
  std::vector<Eigen::MatrixXd> F0;              ///< F0[b]: block b of F0 (symmetric)
  std::vector<std::vector<Eigen::MatrixXd>> F;  ///< F[i][b]: block b of F_i (symmetric)
  Eigen::VectorXd c;                            ///< objective, one entry per variable
};

/// CSDP parameters (the names of CSDP's paramstruc; defaults are CSDP's own).
struct LmiSolverOptions {
  int max_iterations = 100;  ///< maxiter
  double tolerance = 1e-8;   ///< axtol, atytol and objtol (relative feasibility and gap)
  int print_level = 0;       ///< CSDP printlevel; 0 = silent (CSDP prints to stdout)
};

/// What CSDP returned.
struct LmiSolution {
  Eigen::VectorXd y;            ///< the variables (CSDP's dual vector)
  int return_code = -1;         ///< sdp() return code (0 = solved, see csdpReturnCodeText)
  double primal_objective = 0;  ///< CSDP pobj (max tr(C X)) = -(our objective) at optimum
  double dual_objective = 0;    ///< CSDP dobj (min a'y) = our objective c'y
  double relative_gap = 0;      ///< |dobj - pobj| / (1 + |dobj| + |pobj|)
  bool solved() const { return return_code == 0 || return_code == 3; }
};

/// CSDP's meaning of an sdp() return code.
std::string csdpReturnCodeText(int code);

/// Solves the LMI with CSDP. Safe to call from several threads: the calls into CSDP are
/// serialised (libsdp 6.2 keeps static state in op_o()). Throws std::invalid_argument on an inconsistent problem
/// (sizes, asymmetric blocks, a variable that appears nowhere) rather than letting CSDP
/// exit() the process.
LmiSolution solveLmi(const LmiProblem& problem, const LmiSolverOptions& options = {});

}  // namespace shaketraj::detail
