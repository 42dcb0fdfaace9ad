#pragma once
// Certified subdivision solver for square systems (n equations, n unknowns) in the Bernstein
// basis (paper refs [20]-[22]; DESIGN.md section 4).
//
// Contract, in the style of Arb's root isolation: with a certified kernel (Interval, MpfrInterval,
// Rational) and status Complete, *no root lies outside the returned boxes*; a box with status
// CertifiedUnique holds exactly one root (Krawczyk: K(X) inside the interior of X), whose polished
// value is given; an Unresolved box may hold any number of roots (a tangential or multiple root, a
// root on a side-condition's boundary, or the tolerance reached). Roots on split planes are neither
// lost (boxes are closed) nor duplicated (certified boxes that may hold the same root are merged by
// a Krawczyk test on their hull). With status Budget a limit stopped the search: every box not
// examined is returned as Unresolved, so the contract still holds.
// With the float kernel (double) the same algorithm runs without claims: boxes that pass the
// Krawczyk test in floating point are reported as Unique, never as CertifiedUnique.
#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "kcontact/solver/poly_system.hpp"

namespace kc {

struct SolverOptions {
  double tolerance = 1e-10;          ///< a box narrower than this in every unknown is not split further
  int max_depth = 200;               ///< subdivision levels
  std::size_t max_boxes = 200'000;   ///< boxes examined before a Budget stop
  double time_limit_seconds = 0;     ///< 0: none
  bool precondition = true;          ///< Krawczyk test and contraction, Bernstein range of Y f (Y ~ J(c)^-1)
  bool domain_reduction = true;      ///< projected-polyhedron (Bezier) clipping per axis
  /// Where the interval Krawczyk test leaves a box open, narrow each entry of I - Y J(X) to its
  /// polynomial's Bernstein range and test again (passes where J is ill-conditioned)
  bool polynomial_krawczyk = true;
  int polish_bits = 0;               ///< >= 100: also polish certified roots in MPFR at this precision
  bool progress = false;             ///< progress line on stderr
};

enum class RootStatus { CertifiedUnique, Unique, Unresolved };
enum class SolveStatus { Complete, Budget };
const char* to_string(RootStatus s);
const char* to_string(SolveStatus s);

struct RootBox {
  std::vector<std::array<double, 2>> box;  ///< outward-rounded enclosure, one [lo, hi] per unknown
  std::vector<double> value;               ///< polished value (double), inside box
  std::vector<std::string> value_mpfr;     ///< decimal strings when polished in MPFR
  RootStatus status = RootStatus::Unresolved;
  double residual = 0;                     ///< max |f_i(value)| evaluated in double
  std::string reason;                      ///< why unresolved / how certified
  /// Per unknown: -1 (+1) when the root is proved to lie exactly on the domain's lower (upper)
  /// bound of that unknown (`value` is then the exact root), else 0.
  std::vector<int> on_domain_boundary;
};

struct SolveStats {
  std::size_t boxes = 0;                 ///< boxes examined
  std::size_t excluded_range = 0;        ///< by the Bernstein range of an equation
  std::size_t excluded_condition = 0;    ///< by a side-condition
  std::size_t excluded_krawczyk = 0;     ///< by the Krawczyk test (K(X) misses X)
  std::size_t excluded_preconditioned = 0;  ///< by the Bernstein range of the preconditioned system Y f
  std::size_t excluded_clipping = 0;     ///< by projected-polyhedron clipping
  std::size_t krawczyk_polys_tried = 0;    ///< Krawczyk tests narrowed by the polynomial bound of I - Y J
  std::size_t krawczyk_polys_decided = 0;  ///< ... whose outcome then was a unique root or no root
  std::size_t reductions = 0;            ///< boxes shrunk by contraction / clipping
  std::size_t certified = 0;
  std::size_t unresolved = 0;
  int max_depth = 0;
  int first_split_var = -1;              ///< the first subdivision (for tests and reports)
  double first_split_at = 0;
  double seconds = 0;
};

struct SolveResult {
  SolveStatus status = SolveStatus::Complete;
  bool certified_kernel = false;  ///< false for the float build: no claims
  std::vector<RootBox> roots;
  SolveStats stats;
};

template <Scalar T>
SolveResult solve_zero_dim(const PolySystem<T>& system, const SolverOptions& options = {});

extern template SolveResult solve_zero_dim<double>(const PolySystem<double>&, const SolverOptions&);
extern template SolveResult solve_zero_dim<Interval>(const PolySystem<Interval>&, const SolverOptions&);
extern template SolveResult solve_zero_dim<MpfrInterval>(const PolySystem<MpfrInterval>&, const SolverOptions&);
extern template SolveResult solve_zero_dim<Rational>(const PolySystem<Rational>&, const SolverOptions&);

}  // namespace kc
