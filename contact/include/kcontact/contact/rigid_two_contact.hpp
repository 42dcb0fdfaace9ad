#pragma once
// The rigid robot's 2-contact system (DESIGN.md section 3, paper section 4, eqs. (5)-(7) with
// K = 2 at t = t*), one system per tuple of Bezier pieces and rotation chart.
//
// Unknowns (global indices of every BernsteinPoly of the system):
//   0 u1, 1 v1, 2 u2, 3 v2, 4 s
// u_i in the knot span of robot piece i (the robot curve's own parameter), v_i in the knot span
// of obstacle piece i (that obstacle curve's own parameter), s = tan(phi / 2) in [-1, 1] with
// theta = phi (chart 0) or theta = phi + pi (chart 1), DESIGN.md section 2.
//
// With S = (X, Y) / W a robot piece, D = (Xo, Yo) / Wo an obstacle piece and
// R = [c -sn; sn c] / w the rotation polynomials of rotation.hpp (w = 1 + s^2), the equations are,
// multiplied by the positive denominators w W1 W2 Wk Wl (so the zero set is unchanged):
//   E_x, E_y:  R (S(u1) - S(u2)) - (D_k(v1) - D_l(v2)) = 0        (chord: G1 - G2, H1 - H2)
//   F_1, F_2:  cross(R S'(u_i), D'(v_i)) = 0                      (tangency)
// and the side-conditions dot(R S'(u_i), D'(v_i)) < 0 (anti-parallel tangents: the parallel
// solutions are penetrations). For a rational piece S' is replaced by the numerator
// X' W - X W' of the quotient rule (S' times W^2 > 0), which has the same zeros and signs.
// A polynomial piece (all weights equal) is used as (X, Y) / 1, so its degrees stay low.
//
// Sparsity: each equation is stored over only the unknowns it depends on (F_1 over u1, v1, s;
// over u1, s only when obstacle piece k is a straight segment).
//
// The diagonal: when the two contacts can use the same robot piece (or two adjacent ones, also
// across the seam of the closed robot curve) and the same or adjacent obstacle pieces of one
// curve (an open curve whose ends coincide counts as wrapping around), the tuple's box meets the 2-dimensional family u1 = u2, v1 = v2, F_1 = 0, on which no
// subdivision test can pass (its faces meet it too). Such a tuple is covered by sub-boxes that
// keep the robot contacts apart (diagonal_cover): the robot's domain is cut into cells of width
// <= h (each piece into equal cells), and the sub-boxes are the pairs of cells (c1, c2) that are
// neither equal nor adjacent on the closed curve (for the tuple whose two contacts use the same
// pieces, only c1 < c2: the swapped solutions are the same configurations), merged into strips.
// Every 2-contact with |u2 - u1| >= 2 h (modulo the period) lies in a sub-box, and no sub-box
// meets the diagonal. Optionally (obstacle cells of width <= g, a fraction of the obstacle
// curve's domain) the pairs of robot cells at most one apart are covered as well where the
// obstacle contacts are apart: their sub-boxes pair such robot cells with pairs of obstacle cells
// neither equal nor adjacent, so every 2-contact with |v2 - v1| >= 2 g lies in a sub-box too (a
// robot notch holding a small peg: robot contacts close, obstacle contacts far apart). What is
// left, |u2 - u1| < 2 h with |v2 - v1| < 2 g (without the option: |u2 - u1| < 2 h), is not
// analysed: a curve that enters it ends at a margin vertex (it continues towards an order-4
// contact, DESIGN.md section 3); the graph says so.
//
// Pruning (candidate_tuples): a tuple is dropped before any system is built when a necessary
// condition provably fails on its pieces: the chord lengths |S(u1) - S(u2)| and
// |D(v1) - D(v2)| (bounding discs of the control points) cannot be equal, or the rotations allowed
// by the two tangent cones (anti-parallel tangents), by the two chord directions and by the chart
// have no common angle. Certified: lengths in outward-rounded intervals from exact rational
// discs, angles with a proved error bound (MPFR's correctly rounded atan2 / asin) far below the
// 1e-7 rad every arc test adds (proofs/rigid_two_contact.md section 3).
#include <array>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "kcontact/bezier/nurbs_curve.hpp"
#include "kcontact/kernel/rational.hpp"
#include "kcontact/solver/poly_system.hpp"

namespace kc::detail {
struct LazyConvexity;
}

namespace kc {

/// Global unknown indices of the rigid 2-contact system.
enum RigidTwoContactUnknown : int { kU1 = 0, kV1 = 1, kU2 = 2, kV2 = 3, kS = 4 };

/// A Bezier piece of an obstacle: obstacle curve index and piece index in its bezier_pieces().
struct ObstaclePieceRef {
  int curve = 0;
  int piece = 0;
  friend bool operator==(const ObstaclePieceRef&, const ObstaclePieceRef&) = default;
};

/// One piece tuple and chart: contact 1 between robot piece robot_piece_1 and obstacle piece
/// obstacle_1, contact 2 between robot_piece_2 and obstacle_2.
struct TwoContactTuple {
  int robot_piece_1 = 0;
  ObstaclePieceRef obstacle_1;
  int robot_piece_2 = 0;
  ObstaclePieceRef obstacle_2;
  int chart = 0;  ///< 0 or 1
  /// Sub-ranges of the robot parameters (a diagonal cover's sub-box); empty: the whole pieces.
  std::vector<Rational> u1_span, u2_span;
  /// Sub-ranges of the obstacle parameters (a box of the cover's gap that keeps the two obstacle
  /// contacts apart, graph/src/band_chain.cpp); empty: the whole pieces.
  std::vector<Rational> v1_span, v2_span;
};

/// Text like "(robot 0, obstacle 1.2, robot 3, obstacle 0.0, chart 1)" for messages.
std::string to_string(const TwoContactTuple& t);

/// A rigid configuration: a local robot point p goes to R(theta) p + (x, y).
struct RigidConfiguration {
  double x = 0;
  double y = 0;
  double theta = 0;  ///< in (-pi, pi], chart_to_theta(chart, s)
};

/// The same, exact: cos theta = cos_theta, sin theta = sin_theta (rational, from s and the chart).
struct RigidConfigurationExact {
  Rational x, y;
  Rational cos_theta, sin_theta;
};

/// Builds the rigid 2-contact systems of one robot curve (at t*) against obstacle curves.
class RigidTwoContactBuilder {
 public:
  /// `robot`: closed and counter-clockwise (signed area > 0); `obstacles`: open or closed. Every
  /// curve must validate (any degree >= 1). Throws DomainError otherwise, naming the curve.
  RigidTwoContactBuilder(NurbsCurve robot, std::vector<NurbsCurve> obstacles);

  const NurbsCurve& robot() const { return robot_; }
  const std::vector<NurbsCurve>& obstacles() const { return obstacles_; }
  int robot_piece_count() const { return static_cast<int>(robot_pieces_.size()); }
  int obstacle_count() const { return static_cast<int>(obstacles_.size()); }
  int obstacle_piece_count(int curve) const;
  /// Obstacle curve `curve` is closed, or open with coinciding ends: its last piece is joined
  /// to its first (throws DomainError on a bad index).
  bool obstacle_wraps(int curve) const;
  const RationalBezierPiece& robot_piece(int i) const;
  const RationalBezierPiece& obstacle_piece(const ObstaclePieceRef& ref) const;

  /// True when both contacts use the same robot piece and the same obstacle piece (the system
  /// then contains the 2-dimensional diagonal family u1 = u2, v1 = v2).
  static bool is_diagonal(const TwoContactTuple& t);
  /// True when the diagonal family u1 = u2, v1 = v2 (modulo the periods of closed curves) meets
  /// the tuple's box: same or adjacent robot ranges and same or adjacent obstacle ranges (pieces,
  /// or their v spans) of one obstacle curve.
  bool touches_diagonal(const TwoContactTuple& t) const;
  /// Sub-tuples covering the tuple away from the diagonal (see the file comment), cells of width
  /// <= cell_width (robot parameter units, > 0); {t} when the tuple does not touch the diagonal.
  /// With obstacle_cell_fraction > 0 the pairs of robot cells at most one apart are covered too
  /// where the obstacle contacts are apart: obstacle cells of width <= that fraction of the
  /// obstacle curve's domain, in pairs neither equal nor adjacent.
  std::vector<TwoContactTuple> diagonal_cover(const TwoContactTuple& t, const Rational& cell_width,
                                              const Rational& obstacle_cell_fraction = Rational(0)) const;

  /// Every unordered tuple of contacts (contact = robot piece, obstacle piece; contact 1 <= contact 2
  /// in that order) in both charts that survives the pruning tests above.
  struct PruneStats {
    std::size_t total = 0, pruned_distance = 0, pruned_angle = 0;
    std::size_t pruned_convex = 0;  ///< strictly convex robot, both contacts on a convex wall (below)
  };
  std::vector<TwoContactTuple> candidate_tuples(PruneStats* stats = nullptr) const;

  /// The robot bounds a strictly convex region: every piece has curvature > 0 and every join
  /// turns left, once around in all (exact; convex_prune.hpp).
  bool robot_strictly_convex() const;
  /// Obstacle pieces a and b lie on one straight line, or on one obstacle curve that is closed
  /// and convex, or are joined by a run of its pieces turning left (toward the solid) by less
  /// than pi. With a strictly convex robot such a pair has no 2-contact (two distinct contact
  /// points): the second point would lie on the solid side of the first one's tangent line, where
  /// the robot has only the first point (proofs/rigid_two_contact.md, "Convex robot, convex
  /// wall"). candidate_tuples drops these pairs when the robot is strictly convex.
  bool convex_wall(const ObstaclePieceRef& a, const ObstaclePieceRef& b) const;

  /// Certified rotation ranges of one contact: sorted disjoint intervals [lo, hi] of s in
  /// [-1, 1] (chart `chart`) outside of which robot piece `rpiece` and the obstacle piece
  /// cannot touch with anti-parallel tangents (no (u, v) with F = 0 and dot < 0): the s-extents
  /// of the boxes of (u, v, s) that interval range tests (Bernstein, outward rounded) cannot
  /// exclude, split until their s-width is at most 2 * cell (or max_boxes is used up, when the
  /// remaining boxes count as feasible). Empty: the contact is impossible in that chart. A 2-contact
  /// tuple whose two contacts' ranges do not meet has no solution.
  std::vector<std::array<Rational, 2>> rotation_ranges(int rpiece, const ObstaclePieceRef& obstacle, int chart,
                                                       const Rational& cell = Rational(1, 64),
                                                       std::size_t max_boxes = 4000) const;
  /// True when two sets of rotation_ranges share a point.
  static bool ranges_meet(const std::vector<std::array<Rational, 2>>& a, const std::vector<std::array<Rational, 2>>& b);

  /// True when the tuple is proved to hold no 2-contact, in either chart, by pair signatures:
  /// rigid invariants of two contacts (chord length, the chord and the other tangent in the frame
  /// of each contact's tangent) compared between parts of the robot spans and of the obstacle
  /// pieces, outward-rounded (proofs/rigid_two_contact.md, "Pair signatures"). False means "not
  /// shown" (at most max_quadruples are examined, each counted in *quadruples when given).
  bool pair_signatures_exclude(const TwoContactTuple& t, std::size_t max_quadruples,
                               std::size_t* quadruples = nullptr) const;

  /// Period of the closed robot curve's parameter (domain_hi - domain_lo).
  Rational robot_period() const { return robot_.domain_hi() - robot_.domain_lo(); }

  /// The exact system of the tuple: unknowns u1 v1 u2 v2 s on the pieces' knot spans and
  /// s in [-1, 1]; equations E_x, E_y, F_1, F_2 (in this order); conditions
  /// dot_1 < 0, dot_2 < 0 (sign -1); on the spans' sub-box when given. Throws DomainError on a
  /// chart other than 0 / 1, a piece or curve index out of range, spans outside their pieces, or
  /// a tuple that touches the diagonal (use diagonal_cover).
  PolySystem<Rational> build(const TwoContactTuple& t) const;

  /// The theta-extreme points of the tuple's 2-contact curves (DESIGN.md section 7, "loops"):
  /// build(t) plus G = cross(D_k'(v1), D_l'(v2)) = 0 (tangent numerators), a square 5 x 5 system.
  /// Along a 2-contact curve theta is stationary exactly where the translations at fixed theta
  /// keep both contacts to first order, i.e. where the contact normals are parallel; with the
  /// tangency equations that is G = 0. A curve with no theta-extreme point in a box is a graph
  /// over theta there (no loop). Throws as build does.
  PolySystem<Rational> build_theta_extreme(const TwoContactTuple& t) const;

  /// The rigid K-contact system (eqs. (7), K = contacts.size() >= 2) on whole pieces: unknowns
  /// u1 v1 u2 v2 ... uK vK s (u_i at index 2(i-1), v_i at 2(i-1)+1, s at 2K); equations chord x
  /// and chord y between contact 1 and contact i for i = 2..K, then F_1 .. F_K; conditions
  /// dot_i < 0. K = 3 gives the 7 x 7 system of the 3-contact configurations. No diagonal check:
  /// the caller keeps the contacts apart. Throws DomainError on a bad chart or piece.
  struct RigidContactRef {
    int robot_piece = 0;
    ObstaclePieceRef obstacle;
  };
  PolySystem<Rational> build_rigid(const std::vector<RigidContactRef>& contacts, int chart) const;

  /// The configuration of a solution point x = (u1, v1, u2, v2, s): theta from s and the chart,
  /// (x, y) = D_k(v1) - R(theta) S(u1) (contact 1 exact by construction). Throws DomainError on
  /// a bad tuple (as build, except that diagonal tuples are accepted) or x.size() != 5.
  RigidConfiguration configuration(const TwoContactTuple& t, const std::vector<double>& x) const;
  RigidConfigurationExact configuration_exact(const TwoContactTuple& t, const std::vector<Rational>& x) const;

 private:
  void check_tuple(const TwoContactTuple& t) const;
  std::array<Rational, 2> span(const TwoContactTuple& t, int contact) const;
  std::array<Rational, 2> obstacle_span(const TwoContactTuple& t, int contact) const;
  NurbsCurve robot_;
  std::vector<NurbsCurve> obstacles_;
  std::vector<RationalBezierPiece> robot_pieces_;
  std::vector<std::vector<RationalBezierPiece>> obstacle_pieces_;
  std::vector<bool> obstacle_wraps_;  ///< closed, or open with coinciding ends
  /// The convexity facts (convex_prune.hpp), computed on first use; shared by copies.
  const detail::LazyConvexity& convexity() const;
  std::shared_ptr<detail::LazyConvexity> convexity_;
};

}  // namespace kc
