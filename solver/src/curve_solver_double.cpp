// The curve solver instantiated for double (curve_solver_impl.hpp).
#include "curve_solver_impl.hpp"

namespace kc::solver_detail {

CurveSolveResult run_curve_solver(const PolySystem<double>& system, const CurveSolverOptions& options) {
  return CurveSolver<double>(system, options).run();
}

}  // namespace kc::solver_detail
