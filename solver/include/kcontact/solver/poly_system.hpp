#pragma once
// A polynomial system over a box: the input of the subdivision solvers.
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "kcontact/bezier/bernstein_poly.hpp"
#include "kcontact/kernel/rational.hpp"
#include "kcontact/kernel/scalar.hpp"

namespace kc {

/// A side-condition: a solution must satisfy sign(poly) == sign (+1: poly > 0, -1: poly < 0),
/// e.g. the anti-parallel tangent condition of a contact.
template <Scalar T>
struct SignCondition {
  BernsteinPoly<T> poly;
  int sign = 1;
};

/// A region of the unknowns that the system's author has proved to hold no solution, given as
/// polynomials that are all positive on it. A solver closes a box on which every one of them is
/// proved positive (leaf kind excluded-region), and otherwise ignores the region: it never
/// changes which points are solutions, only how soon a solution-free box is closed. The proof is
/// the author's (`why` names it, for the certificate); the solver checks only the signs.
template <Scalar T>
struct ExclusionRegion {
  std::vector<BernsteinPoly<T>> positive;
  std::string why;
};

/// Unknowns 0..n-1 (global indices used by every BernsteinPoly), their names and exact domains,
/// the equations f_i = 0 (each over its own subset of the unknowns, all on the same domains) and
/// the side-conditions.
template <Scalar T>
struct PolySystem {
  std::vector<std::string> names;
  std::vector<std::pair<Rational, Rational>> box;
  std::vector<BernsteinPoly<T>> equations;
  std::vector<SignCondition<T>> conditions;
  std::vector<ExclusionRegion<T>> exclusions;
  /// The exact equations this system was converted from, when known (set by cast() from a
  /// Rational system and kept by further casts): MPFR polishing needs coefficients more precise
  /// than T's.
  std::shared_ptr<const std::vector<BernsteinPoly<Rational>>> exact_equations;

  int num_unknowns() const { return static_cast<int>(box.size()); }

  /// The same system with coefficients converted to U (outward for intervals).
  template <Scalar U>
  PolySystem<U> cast() const {
    PolySystem<U> r;
    r.names = names;
    r.box = box;
    r.exact_equations = exact_equations;
    if constexpr (std::same_as<T, Rational>) {
      if (!r.exact_equations) r.exact_equations = std::make_shared<const std::vector<BernsteinPoly<Rational>>>(equations);
    }
    for (const auto& e : equations) r.equations.push_back(e.template cast<U>());
    for (const auto& c : conditions) r.conditions.push_back({c.poly.template cast<U>(), c.sign});
    for (const auto& x : exclusions) {
      ExclusionRegion<U> y;
      y.why = x.why;
      for (const auto& p : x.positive) y.positive.push_back(p.template cast<U>());
      r.exclusions.push_back(std::move(y));
    }
    return r;
  }
};

/// Re-expresses every polynomial of the system (equations, conditions, exclusion regions) on
/// sys.box, after the caller has narrowed it. exact_equations is left as it is.
template <Scalar T>
void restrict_to_own_box(PolySystem<T>& sys) {
  for (auto& e : sys.equations) e = e.restrict_to_box(sys.box);
  for (auto& c : sys.conditions) c.poly = c.poly.restrict_to_box(sys.box);
  for (auto& x : sys.exclusions)
    for (auto& p : x.positive) p = p.restrict_to_box(sys.box);
}

/// Throws DomainError unless every polynomial's axes use the system's unknowns with the system's
/// domains, names are unique, and lo < hi for every unknown.
template <Scalar T>
void check_system(const PolySystem<T>& sys) {
  const int n = sys.num_unknowns();
  if (static_cast<int>(sys.names.size()) != n) throw DomainError("system: one name per unknown is required");
  for (int i = 0; i < n; ++i) {
    if (!(sys.box[i].first < sys.box[i].second))
      throw DomainError("system: unknown '" + sys.names[i] + "' has an empty interval");
    for (int j = 0; j < i; ++j)
      if (sys.names[i] == sys.names[j]) throw DomainError("system: unknown '" + sys.names[i] + "' is declared twice");
  }
  auto check_poly = [&](const BernsteinPoly<T>& p, const std::string& what) {
    for (const auto& a : p.axes()) {
      if (a.var < 0 || a.var >= n) throw DomainError(what + " uses an unknown index outside the system");
      if (!(a.lo == sys.box[a.var].first) || !(a.hi == sys.box[a.var].second))
        throw DomainError(what + " is not expressed on the system's box for '" + sys.names[a.var] + "'");
    }
  };
  for (std::size_t k = 0; k < sys.equations.size(); ++k) check_poly(sys.equations[k], "equation " + std::to_string(k));
  for (std::size_t k = 0; k < sys.conditions.size(); ++k) {
    check_poly(sys.conditions[k].poly, "condition " + std::to_string(k));
    if (sys.conditions[k].sign != 1 && sys.conditions[k].sign != -1)
      throw DomainError("condition " + std::to_string(k) + ": sign must be +1 or -1");
  }
  for (std::size_t k = 0; k < sys.exclusions.size(); ++k) {
    if (sys.exclusions[k].positive.empty()) throw DomainError("exclusion " + std::to_string(k) + " has no polynomial");
    for (std::size_t i = 0; i < sys.exclusions[k].positive.size(); ++i)
      check_poly(sys.exclusions[k].positive[i], "exclusion " + std::to_string(k) + " polynomial " + std::to_string(i));
  }
}

}  // namespace kc
