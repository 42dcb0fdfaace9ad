// The zero dim solver instantiated for Interval (zero_dim_solver_impl.hpp).
#include "zero_dim_solver_impl.hpp"

namespace kc::solver_detail {

SolveResult run_zero_dim_solver(const PolySystem<Interval>& system, const SolverOptions& options) {
  return ZeroDimSolver<Interval>(system, options).run();
}

}  // namespace kc::solver_detail
