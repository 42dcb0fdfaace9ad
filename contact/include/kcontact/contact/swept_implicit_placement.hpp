#pragma once
// The certified placement check over a moving rigid configuration of an implicit robot (the
// region F < 0 inside its box, implicit_contact.hpp): a whole segment of a 2-contact curve at
// once (proofs/rigid_two_contact.md, "Free status along an edge: implicit robots"). The
// configuration set is the linear model of swept_placement.hpp. Per obstacle piece, with
// (P, Q) / W = R^T (D(v) - T) the obstacle point in the robot's frame (P, Q, W polynomials in
// the segment parameter p and in v; degree 2 in p through the model),
//   g(p, v) = W^d F(P / W, Q / W)        (d the total degree of F; sign of F at the point)
// has interval Bernstein coefficients in (p, v). The check proves, for every configuration of
// the set at once:
// 1. Exclusion: outside the given neighbourhoods, no obstacle point lies in the robot: on each
//    box of (p, v), g > 0 (every coefficient) or the point is outside the robot's box (one of
//    P - xmin W, Q - ymin W, xmax W - P, ymax W - Q negative). Boxes are halved (exact
//    midpoints) along the axis in which g's coefficients vary most; a box whose v range lies in
//    a neighbourhood of that obstacle is skipped.
// 2. In each neighbourhood (obstacle, contact piece, [v_lo, v_hi]), with h(v) = F(L(v)) and
//    L(v) = R^T (D(v) - T) the obstacle point in the robot's frame: on the part in the contact
//    piece, h'' > 0 (h strictly convex in v) and the robot's counter-clockwise tangent
//    (-F_Y, F_X) opposes the obstacle's, cross(grad F(L), R^T D') < 0, for every configuration
//    of the set. On the parts in the pieces after it h grows (h' > 0), or h'' > 0 there and the
//    curve is tangent-continuous at the knot into the part (exactly, in the same sense: the sign
//    of h' then carries over); before it, symmetrically. So a configuration of the set that touches
//    the obstacle in the contact piece's part (h = 0 and h' = 0 there: the 2-contact equations)
//    has h > 0 everywhere else in the neighbourhood. h' and h'' are enclosed by the chain rule,
//    h'' W^4 = (R^T T)^T Hess F (R^T T) + W grad F . R^T K with T = W^2 D', K = W^3 D'' exact
//    polynomials, on boxes of (p, v) halved until the sign shows (no cancellation between
//    interval Bernstein coefficients, which the configuration's width would swamp).
// Interval arithmetic throughout (outward rounded, from the exact rational data). The caller
// (graph/src/edge_certify.cpp) gives neighbourhoods whose contact-piece parts hold the contacts
// of every configuration of its tube.
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "kcontact/bezier/nurbs_curve.hpp"
#include "kcontact/contact/implicit_contact.hpp"
#include "kcontact/contact/swept_placement.hpp"

namespace kc {

/// A contact neighbourhood of an implicit robot on obstacle `obstacle`: the parameters
/// [v_lo, v_hi] of that curve (a closed curve's range may run past its seam, by less than a
/// period), the contact lying in piece `piece`.
struct SweptImplicitNeighbourhood {
  int obstacle = 0;
  int piece = 0;
  double v_lo = 0, v_hi = 0;
};

class SweptImplicitPlacement {
 public:
  /// Throws DomainError on a robot of degree < 1 or an empty box. `options.max_curvature_pairs`
  /// bounds the boxes of each neighbourhood condition of 2.
  SweptImplicitPlacement(const ImplicitRobotSlice& robot, const std::vector<NurbsCurve>& obstacles, SweptOptions options = {});
  ~SweptImplicitPlacement();
  SweptImplicitPlacement(const SweptImplicitPlacement&) = delete;
  SweptImplicitPlacement& operator=(const SweptImplicitPlacement&) = delete;

  /// `proved` false means nothing is claimed. Throws DomainError on a neighbourhood with an
  /// obstacle or piece out of range, or an inverted or non-finite range.
  SweptResult check(const SweptConfiguration& set, const std::vector<SweptImplicitNeighbourhood>& neighbourhoods) const;

 private:
  struct Data;
  std::unique_ptr<const Data> d_;
};

}  // namespace kc
