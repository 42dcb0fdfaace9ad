// The zero dim solver instantiated for double (zero_dim_solver_impl.hpp).
#include "zero_dim_solver_impl.hpp"

namespace kc::solver_detail {

SolveResult run_zero_dim_solver(const PolySystem<double>& system, const SolverOptions& options) {
  return ZeroDimSolver<double>(system, options).run();
}

}  // namespace kc::solver_detail
