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
  /// must be C^1 in u. That check is exact: on each t-span the derivative jump of the iso-curve at a u knot,
  /// times w^2, is a polynomial of degree <= 2 deg_t in t, so it is checked (exactly, with the
  /// tolerance of NurbsCurve::validate) at 2 deg_t + 1 rational t per span. Lower multiplicities
  /// are C^1 by construction. Also: degree[1] >= 1, rows of equal length ("points[i]").
  std::vector<CurveIssue> validate(int min_degree_u = 2) const;
  /// Whether every iso-curve closes with C^1 continuity (the parametric-surface robot's boundary
  /// must): empty when it does, else one issue (path "") naming a parameter t where it fails,
  /// e.g. "at t = 1/2, the ends do not meet: C(0) = (2, 0), C(4) = (2, 1)".
  /// Exact by the same argument with 4 deg_t + 1 samples per t-span. Requires validate() to pass.
  std::vector<CurveIssue> closure_issues() const;

  /// S(u, t) in double (tensor-product Cox-de Boor on homogeneous points); extrapolates outside.
  Vec2 evaluate(double u, double t) const;
  /// The robot's boundary at fixed deformation t (exact for rational t): control points
  /// sum_j N_j(t) w_ij P_ij / W_i with weights W_i = sum_j N_j(t) w_ij, knots[0]; closed = false
  /// (the caller sets it, e.g. after closure_issues()).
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
