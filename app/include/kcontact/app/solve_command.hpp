#pragma once
// `kcontact solve SYSTEM.json [--json] [--kernel float|interval|mpfr|exact]`.
#include <iosfwd>
#include <string>

#include "kcontact/solver/zero_dim_solver.hpp"

namespace kc {

struct SolveCommandOptions {
  std::string path;
  std::string kernel = "interval";  ///< float | interval | mpfr | exact
  bool json = false;
  long mpfr_bits = 128;             ///< working precision of the mpfr kernel
  SolverOptions solver;
};

/// Runs the command; returns the process exit status (0 ok, 1 bad input). Errors go to `err`
/// as one line "FILE: JSON.PATH: problem".
int run_solve_command(const SolveCommandOptions& opt, std::ostream& out, std::ostream& err);

}  // namespace kc
