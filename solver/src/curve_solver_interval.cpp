// The curve solver instantiated for Interval (curve_solver_impl.hpp).
#include "curve_solver_impl.hpp"

namespace kc::solver_detail {

CurveSolveResult run_curve_solver(const PolySystem<Interval>& system, const CurveSolverOptions& options) {
  return CurveSolver<Interval>(system, options).run();
}

}  // namespace kc::solver_detail
