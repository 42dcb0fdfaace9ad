#pragma once
// Pair signatures of 2-contact tuples, implicit and parametric robots (private to contact/): a
// certified proof that a tuple holds no 2-contact, before any system is built or solved.
// proofs/rigid_two_contact.md, "Pair signatures".
//
// A rigid motion (R, T) maps the robot points q1, q2 of two contacts to the obstacle points p1, p2
// and turns the robot's unit counter-clockwise tangents tau_i into -sigma_i (sigma_i: the
// obstacle's unit tangent; the anti-parallel side-condition). So, with c = q2 - q1 and
// e = p2 - p1, the rigid invariants agree:
//   |c|^2 = |e|^2,  c . tau_i = -e . sigma_i,  cross(tau_i, c) = -cross(sigma_i, e)  (i = 1, 2),
//   tau_1 . tau_2 = sigma_1 . sigma_2,  cross(tau_1, tau_2) = cross(sigma_1, sigma_2).
// An implicit robot's boundary F = 0 is covered by the boxes of a binary tree (a box is dropped
// only where F's Bernstein range excludes 0), each with an outward-rounded enclosure of tau; a
// parametric robot's spans, and each obstacle span, by sub-intervals with enclosures of the point (hull of the projected control
// points, weights positive) and of sigma. A quadruple (robot box 1, robot box 2, span part 1, span
// part 2) is closed when one invariant's two enclosures are disjoint, or (implicit robots) when
// both robot boxes lie in the rectangle of one proved monotone robot arc that the tuple's obstacle run excludes
// (robot_arcs.hpp); otherwise its largest member is split. Every closed quadruple holds no
// 2-contact and the children of a quadruple cover it, so when none is left open the tuple holds
// none. The answer is one-sided: false (open quadruples left at the budget, at the finest boxes,
// after 30 halvings of a span or at 32,768 parts of one) only means "not shown".
#include <array>
#include <cstddef>
#include <vector>

#include "kcontact/bezier/nurbs_curve.hpp"
#include "kcontact/contact/implicit_contact.hpp"
#include "kcontact/kernel/interval.hpp"

namespace kc::detail {

/// Boxes of the robot's frame covering the slice's boundary F = 0 (inside its box), as a binary
/// tree: each kept node's box may hold boundary points, and its children (the halves of its longer
/// side, those that may hold boundary points) cover its boundary points. Leaves at the finest
/// size have no children; a coarser node without children holds no boundary point.
class RobotBoundaryCover {
 public:
  struct Node {
    std::array<Interval, 2> p;        ///< the box (outward enclosure of its rational corners)
    std::array<Interval, 2> tangent;  ///< the unit tangent (-F_Y, F_X) / |grad F| on the box; invalid when grad F may vanish
    double size = 0;                  ///< the longer side
    bool finest = false;              ///< at the finest size (no split tried)
    int child[2] = {-1, -1};
  };
  /// finest: boxes are split until their longer side is at most this fraction of the robot box's
  /// longer side.
  RobotBoundaryCover(const ImplicitRobotSlice& r, double finest);
  /// nodes()[0] is the root when the boundary may meet the box; empty when F != 0 on the whole box.
  const std::vector<Node>& nodes() const { return nodes_; }

 private:
  std::vector<Node> nodes_;
};

struct PairSignatureStats {
  std::size_t quadruples = 0;  ///< examined
  bool by_arcs = false;        ///< some quadruple was closed by a monotone robot arc
};

/// True when the 2-contact tuple (any chart) is proved to hold no 2-contact (file comment).
/// Contact i's obstacle point is on piece_i over span_i; `arcs` are the robot arcs that the tuple's
/// contacts cannot both touch (ImplicitContactBuilder::excluded_robot_arcs). At most
/// max_quadruples are examined.
bool pair_signatures_exclude(const RobotBoundaryCover& robot, const RationalBezierPiece& piece1,
                             const std::array<Rational, 2>& span1, const RationalBezierPiece& piece2,
                             const std::array<Rational, 2>& span2, const std::vector<RobotArc>& arcs,
                             std::size_t max_quadruples, PairSignatureStats* stats = nullptr);

/// The same for a parametric robot: contact i's robot point on robot piece robot_i over uspan_i
/// (the robot counter-clockwise, so S' is its counter-clockwise tangent; the system's
/// anti-parallel condition dot(R S', D') < 0 with cross(R S', D') = 0 is R S'/|S'| = -D'/|D'|).
/// No arcs.
bool pair_signatures_exclude(const RationalBezierPiece& robot1, const std::array<Rational, 2>& uspan1,
                             const RationalBezierPiece& robot2, const std::array<Rational, 2>& uspan2,
                             const RationalBezierPiece& piece1, const std::array<Rational, 2>& span1,
                             const RationalBezierPiece& piece2, const std::array<Rational, 2>& span2,
                             std::size_t max_quadruples, PairSignatureStats* stats = nullptr);

}  // namespace kc::detail
