#pragma once
// Contact systems of a rigid implicit robot (the robot at one slice t = t*: the region F < 0 of a
// polynomial F(X, Y) inside a box) against parametric obstacle pieces: paper eqs. (8)-(11) at a
// fixed t, with the translation eliminated through contact 1, DESIGN.md sections 2 and 3.
//
// Unknowns: v1 (index 0), the robot point p1 = (X1, Y1) of contact 1 in the robot's frame (1, 2;
// domain: the robot box), v2 .. vK (3 .. K+1), s (K+2). The configuration is
// (x, y) = D(v1) - R(theta) p1, and the robot point of contact i > 1 is
//   p_i = p1 + R^-1 (D(v_i) - D(v1)) = (P_i, Q_i) / den_i,   den_i = w W1 Wi,
//   P_i = den_i X1 + c A + sn B,  Q_i = den_i Y1 + c B - sn A,  A = Xi W1 - X1o Wi,  B = Yi W1 - Y1o Wi,
// with D = (Xo, Yo) / Wo the obstacle pieces and R = [c -sn; sn c] / w (rotation.hpp,
// w = 1 + s^2); p1 = (X1, Y1) / 1. With d the total degree of F, for each contact
//   G_i = den_i^d F(p_i) = 0                                       (the point lies on the robot)
//   L_i = <grad F(p_i), R^-1 D'(v_i)> den_i^(d-1) w Wi^2 = 0         (tangency)
// and the side-conditions
//   cross(grad F(p_i), R^-1 D'(v_i)) < 0   (anti-parallel: the robot's counter-clockwise tangent
//                                            (-F_Y, F_X) opposes D'; parallel solutions are penetrations)
//   for i > 1: p_i inside the robot box (times den_i > 0); zeros of F outside the box are not
//   the robot (for p1 the domain is the box).
// The denominators are positive, so zero sets and signs are those of the true conditions. K = 2:
// 4 equations in 5 unknowns (the 2-contact curves); K = 3: the 6 x 6 system of the 3-contact
// configurations. Eliminating (x, y) keeps every domain tight (the robot box, the pieces), as
// the parametric system's (u, v) domains are; with (x, y) as unknowns the solver had to search
// the whole translation range. Pruning (certified, exact rationals): the intersection over the
// contacts of (control-point hull of the piece) +- r, r >= the largest |corner| of the robot box,
// must be non-empty (translation_box). A second exact pruning: when F is strictly convex on the
// robot box (its Hessian positive definite there: F_XX > 0 and F_XX F_YY - F_XY^2 > 0 by exact
// Bernstein coefficients, the box bisected up to three times), no two distinct robot points
// p1 != p2 of the box touch one straight line: F(p1) = F(p2) = 0 and grad F(p1) . (p2 - p1) = 0
// (tangency at p1, p2 on the line) give F(p2) > F(p1) + grad F(p1) . (p2 - p1) = 0. So a pair of
// pieces lying on one line (control points exactly collinear, the tangent along the line never
// zero: its Bernstein coefficients along the line have one strict sign) has no 2-contact away
// from p1 = p2 and is not solved (proofs/rigid_two_contact.md, "Implicit robots: convex robot,
// straight wall"). The same holds for two pieces of one obstacle curve that bends toward its solid
// (convex_prune.hpp): a whole closed convex curve, or a run of pieces from one to the other that
// turns left by less than pi; then p2 lies on the solid side of the tangent line at p1, where
// grad F(p1) . (p2 - p1) >= 0 (proofs/rigid_two_contact.md, "Convex robot, convex wall").
//
// The diagonal: two contacts on the same (or adjacent) pieces of one obstacle curve meet the
// 2-dimensional family v1 = v2 (then p1 = p2, G_1 = L_1 = 0 leaves two free unknowns). Such a
// tuple is covered by sub-boxes whose v1 and v2 cells (width <= h, the obstacle's pieces cut
// into equal cells) are neither equal nor adjacent in the curve's cyclic cell order (for one
// piece, only cell1 < cell2); no sub-box meets v1 = v2, and every 2-contact with |v2 - v1| >= 2h
// lies in one. Curves entering the band end at a diagonal-margin vertex.
#include <array>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "kcontact/bezier/nurbs_curve.hpp"
#include "kcontact/contact/rigid_two_contact.hpp"
#include "kcontact/kernel/rational.hpp"
#include "kcontact/solver/poly_system.hpp"

namespace kc {

/// The robot at a slice: sum c X^i Y^j (interior where < 0) and a box containing its zero set.
struct ImplicitRobotSlice {
  struct Term {
    int i = 0, j = 0;
    Rational c;
  };
  std::vector<Term> terms;
  std::array<Rational, 4> box{};  ///< xmin, ymin, xmax, ymax

  double value(double x, double y) const;
  /// Value, gradient and Hessian (F, F_X, F_Y, F_XX, F_XY, F_YY) in double.
  std::array<double, 6> jet(double x, double y) const;
  /// Signed curvature of the zero set at (x, y), oriented counter-clockwise around F < 0
  /// (positive on a convex part); 0 where the gradient vanishes.
  double curvature(double x, double y) const;
  int degree() const;  ///< total degree (>= 1)
};

/// A rectangle of the robot's frame on which the robot's boundary F = 0 is proved to be one arc,
/// the graph of a function of coordinate `axis` over the rectangle's whole range in it, that
/// turns one way: toward the solid (`convex`: curvature >= 0, counter-clockwise around F < 0) or
/// away from it (curvature in (-bound, 0]). Its tangent range is under pi (it is a graph). Such an
/// arc cannot touch twice a run of one obstacle that bends toward its solid (curvature > 0, and
/// >= bound for a concave arc) and turns by less than pi: proofs/rigid_two_contact.md, "Monotone
/// robot arc, curved wall".
struct RobotArc {
  std::array<Rational, 4> rect{};  ///< xmin, ymin, xmax, ymax
  int axis = 0;                    ///< 0: y = g(x) over [xmin, xmax]; 1: x = g(y) over [ymin, ymax]
  bool convex = false;
  Rational bound;                  ///< a concave arc's curvature bound (0 for a convex arc)
};

/// One tuple of obstacle pieces (contact i with obstacle piece obstacles[i]) and a chart, with
/// optional sub-ranges of the obstacle parameters (a diagonal cover's sub-box).
struct ImplicitContactTuple {
  std::vector<ObstaclePieceRef> obstacles;
  int chart = 0;
  std::vector<std::vector<Rational>> v_spans;  ///< empty, or one {lo, hi} (or empty) per contact
};
std::string to_string(const ImplicitContactTuple& t);

class ImplicitContactBuilder {
 public:
  /// Throws DomainError on a robot of degree < 1, an empty box, or an obstacle that does not
  /// validate (named by index).
  ImplicitContactBuilder(ImplicitRobotSlice robot, std::vector<NurbsCurve> obstacles);

  const ImplicitRobotSlice& robot() const { return robot_; }
  const std::vector<NurbsCurve>& obstacles() const { return obstacles_; }
  int obstacle_count() const { return static_cast<int>(obstacles_.size()); }
  int obstacle_piece_count(int curve) const;
  const RationalBezierPiece& obstacle_piece(const ObstaclePieceRef& ref) const;
  /// Obstacle curve `curve` is closed, or open with coinciding ends (throws DomainError on a bad index).
  bool obstacle_wraps(int curve) const;
  /// r: every robot point has |p| <= r (exact rational bound from the box corners).
  const Rational& robot_radius() const { return radius_; }

  /// True when two contacts of the tuple may meet (same or adjacent pieces of one obstacle curve,
  /// cyclically when the curve is closed or its ends coincide).
  bool touches_diagonal(const ImplicitContactTuple& t) const;
  /// Sub-tuples covering a 2-contact tuple away from v1 = v2 (file comment); {t} when it does
  /// not touch the diagonal. cell_fraction in (0, 1/2): h = cell_fraction * the curve's domain.
  std::vector<ImplicitContactTuple> diagonal_cover(const ImplicitContactTuple& t, const Rational& cell_fraction) const;

  /// Every unordered pair of obstacle pieces in both charts whose translation boxes meet.
  struct PruneStats {
    std::size_t total = 0, pruned_distance = 0;
    std::size_t pruned_convex = 0;  ///< robot strictly convex, pieces on one line or convex wall (file comment)
  };
  std::vector<ImplicitContactTuple> candidate_pairs(PruneStats* stats = nullptr) const;

  /// True when F is proved strictly convex on the robot box (file comment).
  bool robot_strictly_convex() const { return strictly_convex_; }
  /// True when both pieces lie on one straight line, each with a tangent that never vanishes.
  bool on_one_line(const ObstaclePieceRef& a, const ObstaclePieceRef& b) const;
  /// True when both pieces lie on one obstacle curve that is closed and convex, or are joined by
  /// a run of its pieces turning left (toward the solid) by less than pi (convex_prune.hpp).
  bool on_convex_wall(const ObstaclePieceRef& a, const ObstaclePieceRef& b) const;

  /// The robot's proved monotone arcs (RobotArc; found and proved on first use, then kept).
  const std::vector<RobotArc>& robot_arcs() const;
  /// The robot arcs that the tuple's two contacts cannot both touch: the tuple is a 2-contact
  /// tuple on one obstacle curve whose spans are joined by a run (one piece, or two consecutive
  /// ones) proved to bend toward the solid (curvature > 0, and >= the bound of a concave arc) and
  /// to turn by less than pi. build() adds, for each, the exclusion region "p1 and p2 both inside
  /// the arc's rectangle" (PolySystem::exclusions). Indices into robot_arcs().
  std::vector<std::size_t> excluded_robot_arcs(const ImplicitContactTuple& t) const;
  /// Off: build() adds no exclusion region, and pair_signatures_exclude() uses no arc (the same
  /// solutions; for comparison). On by default.
  void set_arc_exclusions(bool on) { arc_exclusions_ = on; }

  /// True when the 2-contact tuple is proved to hold no 2-contact, in either chart, by pair
  /// signatures: rigid invariants of two contacts (chord length, the chord and the other tangent
  /// in the frame of each contact's tangent) compared between boxes covering the robot's boundary
  /// and parts of the obstacle spans, outward-rounded; quadruples of boxes whose two robot boxes
  /// lie on one robot arc of excluded_robot_arcs(t) are closed too (proofs/rigid_two_contact.md,
  /// "Pair signatures"). False means "not shown" (at most max_quadruples are examined, each
  /// counted in *quadruples when given; *by_arcs is set when an arc closed one). Throws
  /// DomainError unless t is a valid 2-contact tuple.
  bool pair_signatures_exclude(const ImplicitContactTuple& t, std::size_t max_quadruples,
                               std::size_t* quadruples = nullptr, bool* by_arcs = nullptr) const;

  /// The (x, y) box of a tuple (file comment): {xmin, ymin, xmax, ymax}; empty (lo > hi) when
  /// the pieces are too far apart for one robot to touch both.
  std::array<Rational, 4> translation_box(const ImplicitContactTuple& t) const;

  /// The exact K-contact system (file comment), K = t.obstacles.size() >= 1. Throws DomainError
  /// on a bad chart, piece, span, an empty translation box, or a 2-contact tuple that touches
  /// the diagonal without spans.
  PolySystem<Rational> build(const ImplicitContactTuple& t) const;

  /// Index of unknown v_i (contact i = 0 .. K-1): 0 for contact 0, i + 2 after X1, Y1.
  static int v_index(std::size_t i) { return i == 0 ? 0 : static_cast<int>(i) + 2; }
  /// theta from the chart and s = x[K+2]; (x, y) = D(v1) - R(theta) (X1, Y1).
  RigidConfiguration configuration(const ImplicitContactTuple& t, const std::vector<double>& x) const;
  /// The robot point R(theta)^-1 (P - (x, y)) of a world point P.
  static std::array<double, 2> robot_point(const RigidConfiguration& q, const std::array<double, 2>& world);

  /// Throws DomainError on an empty tuple, a bad chart or piece, or a span that is not a
  /// non-empty sub-range of its piece.
  void check_tuple(const ImplicitContactTuple& t) const;
  /// The v range of contact i: its span, else its piece's knot span.
  std::array<Rational, 2> span(const ImplicitContactTuple& t, std::size_t i) const;

 private:
  ImplicitRobotSlice robot_;
  std::vector<NurbsCurve> obstacles_;
  std::vector<std::vector<RationalBezierPiece>> obstacle_pieces_;
  std::vector<std::vector<std::array<Rational, 4>>> hulls_;  ///< control-point boxes of the pieces
  std::vector<bool> obstacle_wraps_;
  Rational radius_;
  bool strictly_convex_ = false;
  /// The obstacles' convexity facts (convex_prune.hpp), computed on first use: per piece its
  /// line when it is straight (file comment), per curve its convex runs.
  std::shared_ptr<detail::LazyConvexity> convexity_;
  struct LazyArcs;
  std::shared_ptr<LazyArcs> arcs_;  ///< robot_arcs(), computed on first use
  struct LazyCover;
  std::shared_ptr<LazyCover> cover_;  ///< the boundary cover of pair_signatures_exclude(), made on first use
  bool arc_exclusions_ = true;
};

}  // namespace kc
