#pragma once
// Planar NURBS curves with exact rational data: validation, evaluation, derivatives, curvature,
// splitting into rational Bezier pieces, signed area / orientation.
//
// A curve of degree p with knots k_0..k_{n+p} and n control points P_i with weights w_i > 0 is
// the standard NURBS over its domain [k_p, k_n]. Data are exact rationals (a JSON double is
// taken at its exact binary value); evaluation is offered in double and, generically, in any
// kcontact Scalar (exact Rational evaluation is the reference the tests compare against).
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "kcontact/bezier/bernstein_poly.hpp"
#include "kcontact/kernel/rational.hpp"
#include "kcontact/kernel/scalar.hpp"

namespace kc {

using Vec2 = std::array<double, 2>;
using RPoint = std::array<Rational, 2>;

/// A problem found by validation. `path` is relative to the curve object in the scene, e.g.
/// "knots", "knots[5]", "weights[2]", "points", "closed", "" (the curve as a whole).
struct CurveIssue {
  std::string path;
  std::string message;
};

/// One rational Bezier piece of a NURBS curve over the knot span [u0, u1]: homogeneous control
/// points (w x, w y, w), degree = curve degree.
struct RationalBezierPiece {
  int degree = 0;
  Rational u0, u1;
  std::vector<std::array<Rational, 3>> hpoints;
  bool is_polynomial() const;  ///< all weights equal

  /// The numerators w x, w y and the denominator w as Bernstein polynomials in unknown `var`
  /// over [u0, u1] (the curve's own parameter).
  template <Scalar T>
  std::array<BernsteinPoly<T>, 3> to_bernstein(int var) const;
};

class NurbsCurve {
 public:
  NurbsCurve() = default;
  /// Stores the data as given; call validate() before use (the scene reader does).
  NurbsCurve(int degree, std::vector<Rational> knots, std::vector<RPoint> points,
             std::vector<Rational> weights = {}, bool closed = false);

  int degree() const { return degree_; }
  const std::vector<Rational>& knots() const { return knots_; }
  const std::vector<RPoint>& points() const { return points_; }
  const std::vector<Rational>& weights() const { return weights_; }  ///< always one per point
  bool closed() const { return closed_; }
  bool is_rational() const;
  Rational domain_lo() const;  ///< knots[degree]
  Rational domain_hi() const;  ///< knots[points.size()]

  /// Every problem with the data: degree < 2 (min_degree), knot count != points + degree + 1,
  /// decreasing knots, a knot multiplicity > degree + 1 (or > degree inside), weights <= 0,
  /// non-finite or huge (|c| > 1e150) values, a kink (not C^1) at an interior knot (the message
  /// gives the parameter), `closed` claimed for a curve whose ends do not meet with C^1
  /// continuity. Empty when the curve is valid.
  std::vector<CurveIssue> validate(int min_degree = 2) const;

  /// Point and derivatives in double: result[k] = C^(k)(u), k = 0..order (order <= degree).
  std::vector<Vec2> derivatives(double u, int order) const;
  Vec2 evaluate(double u) const;
  /// Generic evaluation at u (de Boor on homogeneous coordinates in T). For Rational: exact.
  template <Scalar T>
  std::array<T, 2> evaluate_as(const T& u) const;
  /// Signed curvature (x'y'' - y'x'') / |C'|^3 and its derivative d kappa / du, in double.
  double curvature(double u) const;
  double curvature_derivative(double u) const;

  /// Rational Bezier pieces over the non-empty knot spans, in order (exact knot insertion).
  std::vector<RationalBezierPiece> bezier_pieces() const;
  /// Interior breakpoints of the domain (distinct knots strictly inside it).
  std::vector<Rational> breakpoints() const;

  /// Signed area enclosed by the curve (meaningful for closed curves), by Green's theorem;
  /// > 0 for counter-clockwise curves.
  double signed_area() const;
  /// Axis-aligned bounding box of the control polygon (contains the curve): {xmin, ymin, xmax, ymax}.
  std::array<double, 4> bounding_box() const;

  /// The same point set traversed backwards (knots mirrored, points and weights reversed).
  NurbsCurve reversed() const;
  /// Inserts knot u (exact Boehm insertion) `times` times.
  NurbsCurve insert_knot(const Rational& u, int times = 1) const;
  /// Raises the degree to new_degree (>= degree) as piecewise Bezier: the result has every
  /// interior breakpoint at full multiplicity; same point set and parametrisation.
  NurbsCurve elevate_degree(int new_degree) const;
  /// The same curve over the domain [lo, hi] (affine reparametrisation of the knots).
  NurbsCurve reparametrized(const Rational& lo, const Rational& hi) const;

 private:
  int degree_ = 0;
  std::vector<Rational> knots_;
  std::vector<RPoint> points_;
  std::vector<Rational> weights_;
  bool closed_ = false;
};

/// Makes two blend curves compatible (same degree, same domain, same knot vector) by
/// reparametrisation, knot insertion and degree elevation. Returns notes describing what was
/// done (empty when they already were compatible).
std::vector<std::string> make_compatible(NurbsCurve& a, NurbsCurve& b);

}  // namespace kc
