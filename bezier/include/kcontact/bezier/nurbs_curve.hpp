#pragma once
// Planar NURBS curves with exact rational data: validation, evaluation, derivatives, curvature,
// splitting into rational Bezier pieces, signed area / orientation.
//
// A curve of degree p with knots k_0..k_{n+p} and n control points P_i with weights w_i > 0 is
// the standard NURBS over its domain [k_p, k_n]. Data are exact rationals (a JSON double is
// taken at its exact binary value); evaluation is offered in double and, generically, in any
// kcontact Scalar (exact Rational evaluation is the reference the tests compare against).
//
// Every operation that returns a curve (knot insertion, degree elevation, reversal,
// reparametrisation, clamping, make_compatible) is exact: the point set is unchanged, and the
// parametrisation is unchanged or changed by the stated affine map.
//
// Validation tolerance (see validate()): C^1 at interior knots of full multiplicity and closure
// are decided exactly first; a mismatch is still accepted when it is below 1e-12 relative to the
// curve's size (positions) or to the derivative's size (derivatives). Exact data (periodic
// B-splines with wrapped control points, conics with rational weights) always pass exactly;
// the tolerance is for data that went through doubles, e.g. a CAD export whose tangent
// continuity was computed in floating point, which would otherwise be rejected for a 1e-16 error.
// A defect of that relative size is at the level of the accuracy every output sample promises
// (about 1e-12, DESIGN.md section 6). Certified results remain statements about the pieces as
// given; only the stitching across such a joint or seam relies on the tolerance.
#include <array>
#include <cstddef>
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

/// Short text of a number for messages: the shortest round-trip decimal when q is a double
/// (as data read from JSON are), else "p/q" when short, else "~" and the nearest double.
std::string format_rational(const Rational& q);

/// Checks a knot vector for `count` control points of degree `degree` (>= 1): length
/// count + degree + 1 (path `name`), non-decreasing (`name[i]`), |knot| <= kMaxMagnitude
/// (`name[i]`), a non-empty domain [knots[degree], knots[count]] (`name`), multiplicity <= degree
/// strictly inside the domain and <= degree + 1 elsewhere (`name[i]`, i the first of the run).
/// Appends the problems to `issues`; returns true when the structure (all but the magnitude
/// check) is sound, so that the knot vector can be evaluated.
bool check_knot_vector(int degree, std::size_t count, const std::vector<Rational>& knots, const std::string& name,
                       std::vector<CurveIssue>& issues);

/// Relative tolerance of the C^1 / closure checks of validate() (see the file comment).
inline constexpr double kContinuityRelTol = 1e-12;
/// Largest magnitude accepted for a coordinate, weight or knot (beyond it the products formed
/// by the constraint builders would overflow double and interval arithmetic).
inline constexpr double kMaxMagnitude = 1e150;

class NurbsCurve {
 public:
  NurbsCurve() = default;
  /// Stores the data as given (empty weights = all 1); call validate() before use (the scene
  /// reader does). Every other member function requires a curve that validates (any degree >= 1).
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

  /// Every problem with the data: degree < min_degree ("degree"), knot count != points + degree
  /// + 1 ("knots"), an empty domain ("knots"), decreasing knots ("knots[i]"), a knot
  /// multiplicity > degree strictly inside the domain or > degree + 1 elsewhere ("knots[i]", i
  /// the first of the run), fewer than degree + 1 points ("points"), a weight count mismatch
  /// ("weights"), weights <= 0 ("weights[i]"), |value| > kMaxMagnitude ("points[i]",
  /// "weights[i]", "knots[i]"), a kink (not C^1) or a zero derivative (not regular) at an
  /// interior knot of multiplicity = degree ("knots[i]"; the message gives the parameter and
  /// both one-sided derivatives; lower multiplicities are C^1 by construction), and `closed`
  /// claimed for a curve whose ends do not meet, or meet without C^1 continuity ("closed"; the
  /// message says which). Empty when the curve is valid. Exact, with the tolerance described
  /// in the file comment for the C^1 and closure checks. Rationals are always finite, so
  /// non-finite input must be rejected by whoever converts it (Rational(double) throws).
  std::vector<CurveIssue> validate(int min_degree = 2) const;

  /// Point and derivatives in double: result[k] = C^(k)(u), k = 0..order (any order >= 0: for a
  /// rational curve the quotient rule gives non-zero derivatives beyond the degree). Computed
  /// from the span's Bezier form in double; normwise relative error a small multiple of
  /// (degree^2 * 1e-16) times the conditioning of the weights. u outside the domain extrapolates
  /// the end piece.
  std::vector<Vec2> derivatives(double u, int order) const;
  Vec2 evaluate(double u) const;
  /// Generic evaluation at u (de Boor on homogeneous coordinates in T). For Rational: exact. For
  /// interval T: an enclosure of C over the whole interval u (the hull over every knot span u
  /// meets); invalid when the weight enclosure contains 0. u outside the domain extrapolates.
  template <Scalar T>
  std::array<T, 2> evaluate_as(const T& u) const;
  /// The homogeneous point (w x, w y, w) at u, as evaluate_as (same enclosure rules).
  template <Scalar T>
  std::array<T, 3> evaluate_homogeneous_as(const T& u) const;
  /// Signed curvature (x'y'' - y'x'') / |C'|^3 and its derivative d kappa / du, in double:
  /// kappa' = ((x'y''' - y'x''') |C'|^2 - 3 (x'y'' - y'x'') (x'x'' + y'y'')) / |C'|^5.
  /// > 0 where the curve turns left (counter-clockwise).
  double curvature(double u) const;
  double curvature_derivative(double u) const;

  /// Rational Bezier pieces over the non-empty knot spans, in order. Exact: per span [a, b], a and
  /// b are inserted to full multiplicity (Boehm, homogeneous coordinates) into the span's local
  /// control points and knots, which gives its Bezier points (the blossom values f(a^(p-i), b^i)).
  std::vector<RationalBezierPiece> bezier_pieces() const;
  /// Interior breakpoints of the domain (distinct knots strictly inside it).
  std::vector<Rational> breakpoints() const;

  /// Signed area enclosed by the curve (meaningful for closed curves), by Green's theorem
  /// A = 1/2 int (x y' - y x') du; > 0 for counter-clockwise curves. Polynomial pieces are
  /// integrated exactly (then rounded once); rational pieces by adaptive 16-point
  /// Gauss-Legendre on (X Y' - Y X') / W^2, refined until two levels agree to ~1e-15 relative,
  /// so the result is accurate to ~1e-14 relative to the integrand's size.
  double signed_area() const;
  /// The exact signed area when every piece is polynomial (all weights of a span equal),
  /// nullopt otherwise.
  std::optional<Rational> signed_area_exact() const;
  /// Axis-aligned bounding box of the control polygon (contains the curve): {xmin, ymin, xmax, ymax},
  /// rounded outward.
  std::array<double, 4> bounding_box() const;

  /// The same point set traversed backwards over the same domain: C_r(u) = C(lo + hi - u)
  /// (knots mirrored, points and weights reversed).
  NurbsCurve reversed() const;
  /// Inserts knot u (exact Boehm insertion, homogeneous coordinates) `times` times. Requires u in
  /// the domain and the resulting multiplicity <= degree inside it (<= degree + 1 at its ends);
  /// else DomainError. Same point set and parametrisation.
  NurbsCurve insert_knot(const Rational& u, int times = 1) const;
  /// Raises the degree to new_degree (>= degree) as piecewise Bezier: the result has every
  /// interior breakpoint at full multiplicity (new_degree) and clamped ends; same point set and
  /// parametrisation.
  NurbsCurve elevate_degree(int new_degree) const;
  /// The same curve over the domain [lo, hi] (affine reparametrisation of the knots), lo < hi.
  NurbsCurve reparametrized(const Rational& lo, const Rational& hi) const;
  /// The same curve and parametrisation with a clamped knot vector (the first and the last
  /// degree + 1 knots equal the domain ends), by knot insertion at the ends and dropping the
  /// control points that do not act on the domain. Returns *this if already clamped.
  NurbsCurve clamped() const;
  bool is_clamped() const;

 private:
  int degree_ = 0;
  std::vector<Rational> knots_;
  std::vector<RPoint> points_;
  std::vector<Rational> weights_;
  bool closed_ = false;
};

/// Makes two blend curves compatible (same degree, same domain, same knot vector) by
/// reparametrisation, knot insertion and degree elevation. Curve `a` keeps its domain and
/// parametrisation; `b` is mapped affinely onto a's domain when the domains differ. The lower
/// degree is raised by elevate_degree (piecewise Bezier); both knot vectors are clamped if they
/// differ and are not, and then merged by inserting into each the knots the other has (to the
/// larger multiplicity). Both curves keep their point sets exactly. Returns notes describing
/// what was done (empty when they already were compatible). The weights may still differ
/// (the blend of two rational curves is then not itself a NURBS of that knot vector).
std::vector<std::string> make_compatible(NurbsCurve& a, NurbsCurve& b);

}  // namespace kc
