#pragma once
// Contact systems of the deformable robot, with the deformation parameter t an unknown: paper
// eqs. (5)-(7) for parametric robots and (8)-(11) for implicit robots (DESIGN.md section 3).
// They are what the 3-contact tracing (paper section 5.2) solves: K = 3 gives the deformable
// 3-contact curves, K = 4 the 4-contact points where they fork.
//
// Parametric robot S(u, t) (a parametric-surface, or the blend (1 - t) C1(u) + t C2(u)):
// its boundary family is cut into rational Bezier patches over [u0, u1] x [t0, t1]
// (RobotPatch, exact). Contact i uses patch P_i and obstacle piece D_i. Unknowns
//   u1 v1 u2 v2 ... uK vK s t   (u_i at 2(i-1), v_i at 2(i-1)+1, s at 2K, t at 2K+1),
// every contact's robot point at the same t. Equations: the chords between contact 1 and
// contact i (i = 2..K, x then y), then the tangencies F_1 .. F_K; side-conditions dot_i < 0
// (anti-parallel tangents): the rigid system's polynomials (rigid_two_contact.hpp) with the
// robot's numerators X(u, t), Y(u, t), W(u, t) in place of X(u), Y(u), W(u), multiplied by
// the same positive denominators. The tangent is the u-derivative at fixed t. K = 3: 7
// equations in 8 unknowns (curves); K = 4: 10 x 10 (points).
//
// Implicit robot V(X, Y, t) (implicit-volume, or the blend (1 - t) P1 + t P2): the rigid
// implicit system (implicit_contact.hpp) with each coefficient of X^i Y^j a polynomial in t, and
// t an unknown after s: v1 X1 Y1 v2 .. vK s t (t at K+3). Equations G_1 .. G_K, L_1 .. L_K (the
// gradient is taken in (X, Y) at fixed t). K = 3: 6 equations in 7 unknowns; K = 4: 8 x 8.
// This keeps t instead of eliminating it through t = P1 / (P1 - P2) as the paper's eq. (10) does:
// that quotient exists only for the linear blend and only where P1 != P2, while V(X, Y, t) = 0 is
// polynomial for every family, and the system is 2K in K + 4 unknowns instead of the paper's
// 4K - 3 in 3K + 1 (the translation and the other contacts' robot points are eliminated as in
// the rigid system).
//
// Merging contacts: as in the rigid systems, two contacts on the same (or adjacent) patch and
// obstacle piece meet a family where the system is degenerate; the builders do not check it
// (the caller keeps the contacts apart, as the 3-contact tracing does with its local boxes).
// build_merged_terminal gives the isolated points where two contacts of a deformable curve do
// merge: an order-4 contact (the rigid conditions of curvature_contact.hpp at the unknown t)
// plus the other contacts.
#include <array>
#include <string>
#include <vector>

#include "kcontact/bezier/bernstein_poly.hpp"
#include "kcontact/bezier/nurbs_curve.hpp"
#include "kcontact/bezier/nurbs_surface.hpp"
#include "kcontact/contact/implicit_contact.hpp"
#include "kcontact/contact/rigid_two_contact.hpp"
#include "kcontact/kernel/rational.hpp"
#include "kcontact/solver/poly_system.hpp"

namespace kc {

/// One rational Bezier patch of the robot's boundary family over [u0, u1] x [t0, t1]:
/// homogeneous control points (W X, W Y, W) at index a (degree_t + 1) + b (a along u, b along t).
struct RobotPatch {
  int degree_u = 0, degree_t = 0;
  Rational u0, u1, t0, t1;
  std::vector<std::array<Rational, 3>> hpoints;

  /// All weights equal (a polynomial patch).
  bool is_polynomial() const;
  /// W X, W Y, W as Bernstein polynomials in unknowns u_var and t_var over the patch's spans.
  std::array<BernsteinPoly<Rational>, 3> to_bernstein(int u_var, int t_var) const;
  /// The point at (u, t), exactly (u, t inside the spans).
  RPoint evaluate_exact(const Rational& u, const Rational& t) const;
};

/// The patches of a surface that validates: per t-span and u-span, by exact knot insertion
/// (every t-row to Bezier form, then every resulting u-curve). Ordered by t-span, then u-span.
std::vector<RobotPatch> surface_patches(const NurbsSurface& surface);
/// The patches of the blend (1 - t) C1(u) + t C2(u) of two compatible curves (same degree, same
/// knots, same point count; throws DomainError otherwise), t in [0, 1]. Equal weights: the
/// blend of the control points (degree 1 in t). Different weights: the exact product form
/// X = (1 - t) X1 W2 + t X2 W1, W = W1 W2 of degree 2p in u, as robot_curve_at does at fixed t.
std::vector<RobotPatch> blend_patches(const NurbsCurve& c1, const NurbsCurve& c2);

/// Contact i: robot patch `patch` against an obstacle piece.
struct DeformableContactRef {
  int patch = 0;
  ObstaclePieceRef obstacle;
};

/// A configuration of the deformable robot.
struct DeformableConfiguration {
  double x = 0, y = 0, theta = 0, t = 0;
};

class DeformableContactBuilder {
 public:
  /// Throws DomainError on no patches, a patch with inconsistent data (point count, empty
  /// spans, weights <= 0), or an obstacle that does not validate (named by index).
  DeformableContactBuilder(std::vector<RobotPatch> patches, std::vector<NurbsCurve> obstacles);

  int patch_count() const { return static_cast<int>(patches_.size()); }
  const RobotPatch& patch(int i) const;
  int obstacle_count() const { return static_cast<int>(obstacles_.size()); }
  int obstacle_piece_count(int curve) const;
  const RationalBezierPiece& obstacle_piece(const ObstaclePieceRef& ref) const;

  /// The exact K-contact system (file comment), K = contacts.size() >= 2, chart 0 or 1. t lies
  /// in the intersection of the patches' t-spans, cut to [t_lo, t_hi] when t_lo < t_hi (t_lo =
  /// t_hi: no cut). Throws DomainError on a bad chart, patch or piece, t_lo > t_hi, an empty t
  /// range, or an equation that vanishes identically.
  PolySystem<Rational> build(const std::vector<DeformableContactRef>& contacts, int chart,
                             const Rational& t_lo = Rational(0), const Rational& t_hi = Rational(0)) const;

  /// The ends of a deformable curve where two of its contacts merge: contact 1 is an order-4
  /// contact (kappa_S(u1, t) + kappa_D(v1) = 0 and equal d kappa / d sigma, in the squared
  /// polynomial form K, M of curvature_contact.hpp with the robot's polynomials at the unknown
  /// t), contacts 2..K are tangential. The equations of build (same unknowns) plus K and M: a
  /// square system for K = 2 (6 x 6: a 3-contact curve's end where two contacts merge). Side-
  /// conditions: those of build, and k_S k_D < 0 at contact 1 (K also vanishes on the parallel
  /// branch kappa_S = kappa_D). Throws as build does, and when contact 1's patch or piece is
  /// straight (k identically 0).
  PolySystem<Rational> build_merged_terminal(const std::vector<DeformableContactRef>& contacts, int chart,
                                             const Rational& t_lo = Rational(0), const Rational& t_hi = Rational(0)) const;

  /// The configuration at a solution point x of build's unknowns (size 2K + 2): theta from the
  /// chart and s, t = x[2K+1], (x, y) = D_1(v1) - R(theta) S(u1, t).
  DeformableConfiguration configuration(const std::vector<DeformableContactRef>& contacts, int chart,
                                        const std::vector<double>& x) const;

 private:
  PolySystem<Rational> build_impl(const std::vector<DeformableContactRef>& contacts, int chart, const Rational& t_lo,
                                  const Rational& t_hi, bool merged) const;
  void check_contacts(const std::vector<DeformableContactRef>& contacts, int chart) const;
  std::vector<RobotPatch> patches_;
  std::vector<NurbsCurve> obstacles_;
  std::vector<std::vector<RationalBezierPiece>> obstacle_pieces_;
};

/// The implicit robot's family V(X, Y, t) = sum c X^i Y^j t^k (interior where < 0) with a box
/// containing its zero set for every t in [0, 1].
struct ImplicitRobotFamily {
  struct Term {
    int i = 0, j = 0, k = 0;
    Rational c;
  };
  std::vector<Term> terms;
  std::array<Rational, 4> box{};  ///< xmin, ymin, xmax, ymax
  /// The slice at t (exact), for the rigid builders and the placement check.
  ImplicitRobotSlice slice(const Rational& t) const;
};

class ImplicitDeformableBuilder {
 public:
  /// Throws DomainError on a family of degree < 1 in (X, Y), an empty box, negative exponents,
  /// or an obstacle that does not validate.
  ImplicitDeformableBuilder(ImplicitRobotFamily robot, std::vector<NurbsCurve> obstacles);

  const ImplicitRobotFamily& robot() const { return robot_; }
  /// The (x, y) box of a tuple, as ImplicitContactBuilder::translation_box (it depends only on
  /// the robot box, which holds for every t, and the obstacle pieces).
  std::array<Rational, 4> translation_box(const ImplicitContactTuple& tuple) const { return pieces_.translation_box(tuple); }

  /// The exact K-contact system (file comment), K = tuple.obstacles.size() >= 2, t in [t_lo,
  /// t_hi] (a sub-range of [0, 1], t_lo < t_hi). Tuple checks, spans and errors as
  /// ImplicitContactBuilder::build (but no diagonal check: the caller keeps contacts apart).
  PolySystem<Rational> build(const ImplicitContactTuple& tuple, const Rational& t_lo = Rational(0),
                             const Rational& t_hi = Rational(1)) const;
  /// theta from the chart and s = x[K+2], t = x[K+3], (x, y) = D(v1) - R(theta) (X1, Y1).
  DeformableConfiguration configuration(const ImplicitContactTuple& tuple, const std::vector<double>& x) const;

 private:
  ImplicitRobotFamily robot_;
  /// The obstacle pieces, tuple checks and translation boxes (its robot polynomial is a
  /// placeholder with the family's box: none of those uses it).
  ImplicitContactBuilder pieces_;
};

}  // namespace kc
