#pragma once
// Internal to solver/: raising Bernstein polynomials on one box to common axes, so that a linear
// combination of them is a plain weighted sum of their coefficient vectors (the preconditioned
// ranges of both solvers and their per-entry bounds of I - Y J).
#include <algorithm>
#include <utility>
#include <vector>

#include "kcontact/bezier/bernstein_poly.hpp"
#include "kcontact/kernel/scalar.hpp"

namespace kc::solver_detail {

/// Raises every polynomial of `polys` (each on `box`, or on a part of its unknowns) to the same
/// axes: every unknown some polynomial depends on, at the largest degree any has along it, with
/// the box's domain. Returns false, leaving `polys` partly raised, when that common size would
/// exceed `max_size` coefficients, or when an axis' domain is not the box's: then no combination
/// may be formed coefficient by coefficient.
/// On true, coefficient q of every polynomial belongs to one and the same Bernstein basis function.
template <Scalar T>
bool raise_to_common_axes(std::vector<BernsteinPoly<T>>& polys, const std::vector<std::pair<Rational, Rational>>& box,
                          double max_size) {
  const int n = static_cast<int>(box.size());
  std::vector<int> degree(n, -1);
  for (const auto& p : polys)
    for (const auto& a : p.axes()) {
      if (a.var < 0 || a.var >= n || a.lo != box[a.var].first || a.hi != box[a.var].second) return false;
      degree[a.var] = std::max(degree[a.var], a.degree);
    }
  double size = 1;
  for (int d : degree) size *= d < 0 ? 1.0 : double(d + 1);
  if (size > max_size) return false;
  for (auto& p : polys)
    for (int j = 0; j < n; ++j)
      if (degree[j] >= 0 && (!p.depends_on(j) || p.axes()[p.axis_of(j)].degree < degree[j]))
        p = p.elevate(j, degree[j], box[j].first, box[j].second);
  for (const auto& p : polys)
    if (!(p.axes() == polys.front().axes())) return false;
  return true;
}

}  // namespace kc::solver_detail
