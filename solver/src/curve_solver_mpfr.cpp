// The curve solver instantiated for MpfrInterval (curve_solver_impl.hpp).
#include "curve_solver_impl.hpp"

namespace kc::solver_detail {

CurveSolveResult run_curve_solver(const PolySystem<MpfrInterval>& system, const CurveSolverOptions& options) {
  return CurveSolver<MpfrInterval>(system, options).run();
}

}  // namespace kc::solver_detail
