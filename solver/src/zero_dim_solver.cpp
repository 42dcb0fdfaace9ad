// Certified subdivision solver for square polynomial systems; see zero_dim_solver.hpp for the
// contract and proofs/zero_dim_solver.md for why each test is sound.
// Here: the enumerations' names and the public template, forwarding to one translation unit per
// scalar type (zero_dim_solver_<type>.cpp).
#include "kcontact/solver/zero_dim_solver.hpp"

#include "zero_dim_solver_run.hpp"

namespace kc {

const char* to_string(RootStatus s) {
  switch (s) {
    case RootStatus::CertifiedUnique: return "certified-unique";
    case RootStatus::Unique: return "unique";
    default: return "unresolved";
  }
}
const char* to_string(SolveStatus s) { return s == SolveStatus::Complete ? "complete" : "budget"; }

template <Scalar T>
SolveResult solve_zero_dim(const PolySystem<T>& system, const SolverOptions& options) {
  return solver_detail::run_zero_dim_solver(system, options);
}

template SolveResult solve_zero_dim<double>(const PolySystem<double>&, const SolverOptions&);
template SolveResult solve_zero_dim<Interval>(const PolySystem<Interval>&, const SolverOptions&);
template SolveResult solve_zero_dim<MpfrInterval>(const PolySystem<MpfrInterval>&, const SolverOptions&);
template SolveResult solve_zero_dim<Rational>(const PolySystem<Rational>&, const SolverOptions&);

}  // namespace kc
