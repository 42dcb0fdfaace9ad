#pragma once
// Internal to solver/: the curve solver for each scalar type, one translation unit
// each (curve_solver_<type>.cpp); curve_solver.cpp's template forwards to these.
#include "kcontact/solver/curve_solver.hpp"

namespace kc::solver_detail {

CurveSolveResult run_curve_solver(const PolySystem<double>& system, const CurveSolverOptions& options);
CurveSolveResult run_curve_solver(const PolySystem<Interval>& system, const CurveSolverOptions& options);
CurveSolveResult run_curve_solver(const PolySystem<MpfrInterval>& system, const CurveSolverOptions& options);
CurveSolveResult run_curve_solver(const PolySystem<Rational>& system, const CurveSolverOptions& options);

}  // namespace kc::solver_detail
