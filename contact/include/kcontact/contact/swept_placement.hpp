#pragma once
// The certified placement check over a moving rigid configuration: a whole segment of a
// 2-contact curve at once, not one sample (proofs/rigid_two_contact.md, "Free status along an
// edge"). The graph (graph/src/edge_certify.cpp) encloses a segment of the true curve in a
// Krawczyk tube and gives this check a linear model of the configuration along it; the check
// proves, for every configuration of the set at once:
// 1. Exclusion: no point of the moved robot lies on an obstacle outside the given
//    neighbourhoods. Per robot piece and obstacle piece, the homogeneous difference
//    e(p, u, v) = M(p, u) Wo(v) - O(v) W(u) (M the moved robot numerators, degree 1 in the
//    segment parameter p through the model) has interval Bernstein coefficients in (p, u, v);
//    a box is excluded when the coefficients of e . d avoid 0 for d = x, y or the obstacle's
//    chord direction or its normal there. Boxes are halved (dyadic, exact) in the coordinate
//    with the largest spatial effect; a box inside a neighbourhood of that obstacle is skipped.
// 2. In each neighbourhood (a robot range x an obstacle range): both arcs are C^1 (the tangent
//    numerators at every knot inside are exactly parallel, same sense), the tangents of each arc
//    pairwise make an angle < pi/2, the rotated tangents are anti-parallel,
//    dot(R S'(u), D'(v)) < 0, for every rotation of the set, and kappa_robot(u) +
//    kappa_obstacle(v) > 0 wherever R S'(u) and D'(v) are parallel for a rotation of the set
//    (pairs of sub-arcs are halved until each has a positive sum or provably no parallel pair).
// 2'. In a pair neighbourhood (two contacts close together): each range holds at most one knot,
//    where its curve is exactly G^2 (and if not G^3, h''' below must not drop across it), the
//    C^1 and tangent-turn conditions of 2. hold (its anti-parallel one is replaced by the graph
//    directions below), and in the frame of a
//    fixed direction d (the obstacle's tangent at the middle of its range) with normal n both
//    arcs are graphs over x = d . P (d . D' > 0, d . R S' < 0) and the height of the obstacle over
//    the robot, h(x) = g(x) - f(x), has h'''' = g'''' - f'''' > 0 wherever the two arcs' x-ranges
//    meet, for every rotation of the set. The fourth derivatives are enclosed on sub-arcs by
//    interval jets (derivatives 0..4 of X, Y, W from their exact Bernstein derivatives; the
//    graph's derivatives by the quotient rule, d/dx = (1 / x') d/du); pairs of sub-arcs are
//    halved until each has disjoint x-ranges or a positive difference. Under a rotation set the
//    robot's derivatives are also enclosed by the mean-value form in (cos, sin). Where the
//    caller encloses a knot's place between the two contacts, h''''s difference need only
//    exceed -theta, theta < the jump of h''' there times a lower bound of the Peano kernel at
//    the knot, 12 t (1 - t) min(t, 1 - t) / W (t the knot's place in x, W the width of the
//    x-range).
// Interval arithmetic throughout (outward rounded, from the exact rational control points).
// What the graph concludes from a proved result (a neighbourhood holding a contact of every
// configuration of the set: only that touching point in it; a neighbourhood approached by a
// third contact: no lens before the 3-contact; a pair neighbourhood holding two contacts, or
// one order-4 contact, of every configuration: h >= 0 there with zeros only at those contacts,
// by the Hermite remainder) is argued in the proofs file.
#include <array>
#include <cmath>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "kcontact/bezier/nurbs_curve.hpp"
#include "kcontact/kernel/interval.hpp"

namespace kc {

/// A set of rigid configurations along a parameter p in [0, 1]: every configuration of the set
/// has, for some e0 in x[0] and e1 in x[1], x = (1 - p) e0 + p e1, and likewise y, c = cos theta
/// and s = sin theta (each quantity with its own choice of e0, e1). A point set (x[0] = x[1],
/// point intervals) is one exact configuration.
struct SweptConfiguration {
  std::array<Interval, 2> x, y, c, s;
};

/// A contact neighbourhood with obstacle `obstacle`: robot parameters [u_lo, u_hi] x obstacle
/// parameters [v_lo, v_hi], in the curves' own parameters. A closed curve's range may run past
/// its seam (by less than a period); an open obstacle's range is clipped to its domain.
/// `pair`: the neighbourhood is meant to hold two contacts of each configuration (two contacts
/// about to merge, or one order-4 contact), and condition 2's curvature test is replaced by 2'
/// (the file comment).
struct SweptNeighbourhood {
  int obstacle = 0;
  double u_lo = 0, u_hi = 0, v_lo = 0, v_hi = 0;
  bool pair = false;
  /// For a pair neighbourhood whose range of the robot (of the obstacle) holds a knot k between
  /// the two contacts: [lo, hi] encloses the knot's place between them in the curve's parameter,
  /// (k - p1) / (p2 - p1), for every configuration of the set whose contacts differ. NaN: not
  /// known. With it a positive jump of h''' at that knot may make up for a negative h'''' (2').
  double robot_knot_lo = NAN, robot_knot_hi = NAN, obstacle_knot_lo = NAN, obstacle_knot_hi = NAN;
};

struct SweptOptions {
  std::size_t max_boxes_per_pair = 20000;  ///< exclusion boxes per robot piece x obstacle piece
  int max_depth = 40;                      ///< halvings per coordinate of one box
  /// Halved sub-arc pairs per neighbourhood for the curvature condition at anti-parallel tangents
  /// (2.); 0: only the pairs of the neighbourhood's own piece spans are tried.
  std::size_t max_curvature_pairs = 4000;
};

struct SweptResult {
  bool proved = false;
  std::string reason;    ///< what could not be shown (empty when proved)
  std::size_t boxes = 0; ///< exclusion boxes examined
  /// A neighbourhood condition of 2. failed that holds on small enough arcs whenever it holds at
  /// the contacts (the curvature sum, the anti-parallel tangents, the tangent turn): a shorter
  /// segment, with narrower neighbourhoods, may pass.
  bool narrower_may_help = false;
};

/// Proves 1. and 2. of the file comment for the robot (closed, counter-clockwise) among the
/// obstacles; built once per scene (the pieces and their interval coefficients are kept).
class SweptPlacement {
 public:
  /// Throws DomainError on a robot that is not closed (the curves are assumed validated).
  SweptPlacement(const NurbsCurve& robot, const std::vector<NurbsCurve>& obstacles, SweptOptions options = {});
  ~SweptPlacement();
  SweptPlacement(const SweptPlacement&) = delete;
  SweptPlacement& operator=(const SweptPlacement&) = delete;

  /// `proved` false means nothing is claimed. Throws DomainError on a neighbourhood with an
  /// obstacle index out of range or an inverted or non-finite range.
  SweptResult check(const SweptConfiguration& set, const std::vector<SweptNeighbourhood>& neighbourhoods) const;

 private:
  struct Data;
  std::unique_ptr<const Data> d_;
};

}  // namespace kc
