#pragma once
// Small helpers shared by the graph's translation units (private to graph/).
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numbers>
#include <vector>

#include "kcontact/bezier/nurbs_curve.hpp"
#include "kcontact/contact/cover_cells.hpp"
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

}  // namespace kc::detail
