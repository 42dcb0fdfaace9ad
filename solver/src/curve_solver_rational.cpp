// The curve solver instantiated for Rational (curve_solver_impl.hpp).
#include "curve_solver_impl.hpp"

namespace kc::solver_detail {

CurveSolveResult run_curve_solver(const PolySystem<Rational>& system, const CurveSolverOptions& options) {
  return CurveSolver<Rational>(system, options).run();
}

}  // namespace kc::solver_detail
