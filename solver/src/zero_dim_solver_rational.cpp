// The zero dim solver instantiated for Rational (zero_dim_solver_impl.hpp).
#include "zero_dim_solver_impl.hpp"

namespace kc::solver_detail {

SolveResult run_zero_dim_solver(const PolySystem<Rational>& system, const SolverOptions& options) {
  return ZeroDimSolver<Rational>(system, options).run();
}

}  // namespace kc::solver_detail
