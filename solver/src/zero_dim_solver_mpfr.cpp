// The zero dim solver instantiated for MpfrInterval (zero_dim_solver_impl.hpp).
#include "zero_dim_solver_impl.hpp"

namespace kc::solver_detail {

SolveResult run_zero_dim_solver(const PolySystem<MpfrInterval>& system, const SolverOptions& options) {
  return ZeroDimSolver<MpfrInterval>(system, options).run();
}

}  // namespace kc::solver_detail
