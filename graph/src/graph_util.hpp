#pragma once
// Small helpers shared by the graph's translation units (private to graph/).
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numbers>
#include <vector>

#include "kcontact/bezier/nurbs_curve.hpp"
#include "kcontact/graph/rigid_graph.hpp"
#include "kcontact/kernel/rational.hpp"

namespace kc::detail {

/// t moved into [lo, lo + period) by whole periods.
inline double wrap_to(double t, double lo, double period) {
  const double r = std::fmod(t - lo, period);
  return lo + (r < 0 ? r + period : r);
}

/// An angle moved into (-pi, pi].
inline double wrap_angle(double a) {
  a = std::fmod(a, 2 * std::numbers::pi);
  if (a > std::numbers::pi) a -= 2 * std::numbers::pi;
  if (a <= -std::numbers::pi) a += 2 * std::numbers::pi;
  return a;
}

/// Distance of two configurations in (x, y, wt * theta), theta modulo 2 pi: the metric of edge lengths.
inline double distance(const GraphSample& a, const GraphSample& b, double wt) {
  const double dx = a.q[0] - b.q[0], dy = a.q[1] - b.q[1], dt = wrap_angle(a.q[2] - b.q[2]);
  return std::sqrt(dx * dx + dy * dy + wt * wt * dt * dt);
}

/// Length of a polyline of configurations in that metric.
inline double polyline_length(const std::vector<GraphSample>& samples, double wt) {
  double length = 0;
  for (std::size_t i = 1; i < samples.size(); ++i) length += distance(samples[i - 1], samples[i], wt);
  return length;
}

/// Which cap stopped a curve solve with status Budget, tested in the solver's own order.
enum class SolveCap { Boxes, Work, Time };
inline SolveCap budget_cap(const CurveSolveStats& stats, const CurveSolverOptions& options) {
  if (stats.boxes >= options.max_boxes) return SolveCap::Boxes;
  if (options.max_work > 0 && stats.work >= options.max_work) return SolveCap::Work;
  return SolveCap::Time;
}

/// A cell of the diagonal cover (RigidTwoContactBuilder::diagonal_cover, and the implicit
/// builder's on the obstacle): each piece cut into the fewest equal cells of width <= cell.
struct CoverCell {
  int piece = -1;
  Rational lo, hi;
};
/// The cells of pieces 0..count-1 (piece(i) a RationalBezierPiece), in the pieces' order.
template <class PieceAt>
std::vector<CoverCell> cover_cells(int count, const PieceAt& piece, const Rational& cell) {
  std::vector<CoverCell> out;
  for (int i = 0; i < count; ++i) {
    const Rational& u0 = piece(i).u0;
    const Rational w = piece(i).u1 - u0;
    long m = 1;
    while (Rational(m) * cell < w) ++m;
    for (long c = 0; c < m; ++c)
      out.push_back({i, u0 + w * Rational(c) / Rational(m), c + 1 == m ? piece(i).u1 : u0 + w * Rational(c + 1) / Rational(m)});
  }
  return out;
}
/// The index of the cell that holds x more than tol inside it; -1 when x lies within tol of a
/// cell's end or outside them all.
inline int cover_cell_of(const std::vector<CoverCell>& cells, double x, double tol) {
  for (std::size_t i = 0; i < cells.size(); ++i)
    if (x > cells[i].lo.to_double() + tol && x < cells[i].hi.to_double() - tol) return static_cast<int>(i);
  return -1;
}
/// Cells a and b of n are at most one apart (cyclically when `cyclic`): a pair the cover leaves out.
inline bool cover_gap(int a, int b, int n, bool cyclic) {
  int d = std::abs(a - b);
  if (cyclic) d = std::min(d, n - d);
  return d <= 1;
}

}  // namespace kc::detail
