#pragma once
// Convexity facts for pruning 2-contact tuples of a strictly convex robot (private to contact/).
//
// Every test here is exact (rational Bernstein coefficients and exact end tangents) and one-sided:
// true is a proof, false only means "not shown". The proofs are in proofs/rigid_two_contact.md,
// "Convex robot, convex wall". Curves are oriented with the solid on the left (DESIGN.md
// section 1), so "turning left" bends toward the solid.
#include <array>
#include <mutex>
#include <vector>

#include "kcontact/bezier/nurbs_curve.hpp"
#include "kcontact/kernel/rational.hpp"

namespace kc::detail {

/// {px, py, dx, dy} of the piece's line when every control point lies on the line through its
/// end points and the tangent's component along it has one strict sign (exact); else empty.
std::vector<Rational> straight_line(const RationalBezierPiece& p);
/// Two non-empty straight_line results describe the same line.
bool same_line(const std::vector<Rational>& a, const std::vector<Rational>& b);

/// The pieces, in order, form a closed curve that turns left everywhere and exactly once around:
/// every piece has curvature >= 0 (strictly > 0 when `strict`) and a tangent that never vanishes,
/// every join (the last piece's end to the first piece's start included) turns left by less than
/// pi or not at all, and the tangent passes the direction (1, 0) exactly once. Such a curve bounds
/// a convex region on its left (strictly convex when `strict`: no straight part). The caller
/// guarantees that consecutive pieces join (end point = next start point).
bool closed_convex(const std::vector<RationalBezierPiece>& pieces, bool strict);

/// One curve's pieces for the convex-arc test below.
class ConvexArcs {
 public:
  /// `wraps`: the curve is closed (the last piece ends where the first starts).
  ConvexArcs(const std::vector<RationalBezierPiece>& pieces, bool wraps);
  /// The whole curve is closed_convex(pieces, false): its solid is one convex region.
  bool whole_curve_convex() const { return whole_; }
  /// Pieces a and b (either order) are joined by a run of consecutive pieces (a to b, or b to a,
  /// through the seam when the curve wraps; a alone when a == b) that turns left by less than pi
  /// in all: every piece of the run has curvature >= 0, every join of the run turns left, and an
  /// exact direction N has N . tangent > 0 on every piece of the run.
  bool convex_run(int a, int b) const;

 private:
  bool run_ok(int from, int count) const;
  std::vector<RationalBezierPiece> pieces_;
  bool wraps_ = false;
  bool whole_ = false;
  std::vector<bool> left_;                      ///< curvature >= 0 on the piece (exact)
  std::vector<std::array<Rational, 2>> t0_, t1_;  ///< exact tangent numerators at the ends
};

/// The convexity facts of a builder, computed on first use (std::call_once): builders made for
/// other uses (the deformable checks make one per configuration) never ask for them.
struct LazyConvexity {
  std::once_flag once;
  bool robot_strictly_convex = false;
  std::vector<std::vector<std::vector<Rational>>> lines;  ///< per curve, per piece: straight_line
  std::vector<ConvexArcs> arcs;                           ///< per curve
  /// Fills lines and arcs (and robot_strictly_convex from closed_convex(robot, true) when
  /// `robot` is given) once; later calls return at once.
  void fill(const std::vector<RationalBezierPiece>* robot, const std::vector<std::vector<RationalBezierPiece>>& obstacles,
            const std::vector<bool>& wraps);
};

}  // namespace kc::detail
