#pragma once
// Internal to solver/: the zero dim solver for each scalar type, one translation unit
// each (zero_dim_solver_<type>.cpp); zero_dim_solver.cpp's template forwards to these.
#include "kcontact/solver/zero_dim_solver.hpp"

namespace kc::solver_detail {

SolveResult run_zero_dim_solver(const PolySystem<double>& system, const SolverOptions& options);
SolveResult run_zero_dim_solver(const PolySystem<Interval>& system, const SolverOptions& options);
SolveResult run_zero_dim_solver(const PolySystem<MpfrInterval>& system, const SolverOptions& options);
SolveResult run_zero_dim_solver(const PolySystem<Rational>& system, const SolverOptions& options);

}  // namespace kc::solver_detail
