#pragma once
// `kcontact solve SYSTEM.json [--json] [--kernel float|interval|mpfr|exact] [--certificate FILE]`.
#include <iosfwd>
#include <string>

#include "kcontact/solver/curve_solver.hpp"
#include "kcontact/solver/zero_dim_solver.hpp"

namespace kc {

struct SolveCommandOptions {
  std::string path;
  std::string kernel = "interval";  ///< float | interval | mpfr | exact
  bool json = false;
  long mpfr_bits = 128;             ///< working precision of the mpfr kernel
  SolverOptions solver;             ///< square systems (kcontact-roots/1)
  CurveSolverOptions curve;         ///< curve systems: one unknown more than equations (kcontact-curves/1)
  std::string certificate_path;     ///< curve systems: also write the subdivision certificate here
};

/// Runs the command; returns the process exit status (0 ok, 1 bad input or a certificate file
/// that cannot be written, 2 usage). Errors go to `err` as one line "FILE: JSON.PATH: problem".
int run_solve_command(const SolveCommandOptions& opt, std::ostream& out, std::ostream& err);

}  // namespace kc
