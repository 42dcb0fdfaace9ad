// Certified subdivision solver for curve systems (n-1 equations, n unknowns); see
// curve_solver.hpp for the contract and proofs/curve_solver.md for why each test is sound.
// Here: the enumerations' names and the public template, forwarding to one translation unit per
// scalar type (curve_solver_<type>.cpp).
#include "kcontact/solver/curve_solver.hpp"

#include "curve_solver_run.hpp"

namespace kc {

const char* to_string(CurveStatus s) {
  switch (s) {
    case CurveStatus::Complete: return "complete";
    case CurveStatus::Budget: return "budget";
    default: return "degenerate";
  }
}

const char* to_string(CurveVertexKind k) {
  switch (k) {
    case CurveVertexKind::DomainBoundary: return "domain-boundary";
    case CurveVertexKind::ConditionBoundary: return "condition-boundary";
    case CurveVertexKind::Singular: return "singular";
    case CurveVertexKind::Unresolved: return "unresolved";
    case CurveVertexKind::Isolated: return "isolated";
    case CurveVertexKind::Budget: return "budget";
    case CurveVertexKind::Degenerate: return "degenerate";
    default: return "loop-point";
  }
}

const char* to_string(CurveLeaf l) {
  switch (l) {
    case CurveLeaf::Inner: return "inner";
    case CurveLeaf::ExcludedRange: return "excluded-range";
    case CurveLeaf::ExcludedCondition: return "excluded-condition";
    case CurveLeaf::ExcludedPreconditioned: return "excluded-preconditioned";
    case CurveLeaf::ExcludedRegion: return "excluded-region";
    case CurveLeaf::NoLoopEmpty: return "no-loop-empty";
    case CurveLeaf::NoLoopArc: return "no-loop-arc";
    case CurveLeaf::Singular: return "singular";
    case CurveLeaf::Unresolved: return "unresolved";
    case CurveLeaf::Degenerate: return "degenerate";
    default: return "budget";
  }
}

template <Scalar T>
CurveSolveResult solve_curve(const PolySystem<T>& system, const CurveSolverOptions& options) {
  return solver_detail::run_curve_solver(system, options);
}

template CurveSolveResult solve_curve<double>(const PolySystem<double>&, const CurveSolverOptions&);
template CurveSolveResult solve_curve<Interval>(const PolySystem<Interval>&, const CurveSolverOptions&);
template CurveSolveResult solve_curve<MpfrInterval>(const PolySystem<MpfrInterval>&, const CurveSolverOptions&);
template CurveSolveResult solve_curve<Rational>(const PolySystem<Rational>&, const CurveSolverOptions&);

}  // namespace kc
