#pragma once
// Tensor-product NURBS surfaces S(u, t) in the plane: the `parametric-surface` robot kind
// (paper eq. 2). Same conventions as NurbsCurve; t is the deformation parameter.
#include <array>
#include <vector>

#include "kcontact/bezier/nurbs_curve.hpp"

namespace kc {

class NurbsSurface {
 public:
  NurbsSurface() = default;
  /// points[i][j]: i along u (count nu), j along t (count nt); weights likewise (empty = all 1).
  NurbsSurface(std::array<int, 2> degree, std::array<std::vector<Rational>, 2> knots,
               std::vector<std::vector<RPoint>> points, std::vector<std::vector<Rational>> weights = {});

  std::array<int, 2> degree() const { return degree_; }
  const std::array<std::vector<Rational>, 2>& knots() const { return knots_; }
  const std::vector<std::vector<RPoint>>& points() const { return points_; }
  const std::vector<std::vector<Rational>>& weights() const { return weights_; }

  /// Problems with paths relative to the surface object ("degree[0]", "knots[1][3]", "points[2]",
  /// "weights[0][1]"), as NurbsCurve::validate does for curves, plus: every iso-curve at fixed t
  /// must be C^1 in u (checked on the control net at interior u knots).
  std::vector<CurveIssue> validate(int min_degree_u = 2) const;

  Vec2 evaluate(double u, double t) const;
  /// The robot's boundary at fixed deformation t (exact for rational t).
  NurbsCurve curve_at(const Rational& t) const;
  /// {u_lo, u_hi, t_lo, t_hi}
  std::array<Rational, 4> domain() const;

 private:
  std::array<int, 2> degree_{0, 0};
  std::array<std::vector<Rational>, 2> knots_;
  std::vector<std::vector<RPoint>> points_;
  std::vector<std::vector<Rational>> weights_;
};

}  // namespace kc
