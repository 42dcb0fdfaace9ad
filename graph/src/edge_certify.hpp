#pragma once
// The certified free status along the 2-contact edges of a rigid robot's graph (private to
// graph/; proofs/rigid_two_contact.md, "Free status along an edge").
//
// Each edge is cut at its samples into segments. A segment's piece of the true 2-contact curve
// is enclosed by a parametric Krawczyk tube: along one coordinate p of (u1, v1, u2, v2, s) over
// the segment's range P, the operator on the other four proves, for every p in P, exactly one
// curve point in a box W. The tube gives an enclosure of dz/dp (interval implicit-function
// bound), hence a linear model of the configuration (x, y, cos, sin) in p with an O(|P|^2)
// remainder. The swept placement check (contact/swept_placement.hpp) then proves, for every
// configuration of the model at once, no robot-obstacle contact outside two neighbourhoods of
// the segment's contacts and, inside them, the curvature condition with anti-parallel tangents:
// so every configuration of the curve's segment touches the obstacles only at its two contacts.
// A failing segment is halved (up to three times) with wider neighbourhoods tried first.
// Consecutive samples in different piece tuples or charts get a point on the face between them.
//
// An edge is marked certified (free_status "certified") when its topology is certified, every
// segment is proved, the tubes chain (each joint's point lies in both tubes), one certified
// placement check at a sample proved contact-only (containment, constant along the edge), and
// each end is an obstacle end, a diagonal-margin face, a penetration vertex (the edge then ends
// at its last free sample), the closing point of a loop, a box the solver left unresolved
// (budget, unresolved, singular, degenerate: the edge ends at its last sample, a proved boundary
// point of the last resolved box, and the proof stops there), or a 3-contact vertex whose
// approach is proved: on the last segment, the third contact's
// neighbourhood is added, the 3-contact system (7 x 7) has exactly one root in the tube times
// that neighbourhood (certified solve), and the segment before is proved without it.
//
// A band edge (diagonal_band.hpp: two contacts on one robot piece and one obstacle piece, ending
// where they merge) has its tubes in the band system's coordinates (u1, v1, a, lambda, s;
// band_system.hpp, blow-up 0), which stay regular where the contacts merge, and each segment is
// tried with the two contacts' own neighbourhoods, then with one pair neighbourhood holding both
// (swept_placement.hpp, 2': the height of the obstacle over the robot has a positive fourth
// derivative there). Contacts that straddle a knot use the straddling band system (tau or sigma
// for u1 or v1), and the pair neighbourhood carries the tube's tau or sigma range, the knot's
// place between the contacts, so that the jump of h''' there may make up for a negative fourth
// derivative next to the merge. Where a band edge changes piece placement (a contact crosses a
// knot or a seam) its tubes are joined through the contacts (the unknowns differ). Band edges
// that need blow-up 1 or end at a 3-contact vertex are not tried; a band edge that fails keeps
// its sampled free status, with the reason (proofs/rigid_two_contact.md 5c).
#include "kcontact/contact/implicit_contact.hpp"
#include "kcontact/contact/rigid_two_contact.hpp"
#include "kcontact/contact/swept_implicit_placement.hpp"
#include "kcontact/contact/swept_placement.hpp"
#include "kcontact/graph/rigid_graph.hpp"

namespace kc::detail {

/// Certifies the free status of g's edges where it can (see the file comment); `seconds` bounds
/// the work (0: none; edges left when it runs out keep their sampled status, with a note).
void certify_edges(RigidGraph& g, const RigidTwoContactBuilder& builder, const SweptPlacement& swept,
                   const RigidGraphOptions& options, double seconds);

/// The same for an implicit robot's graph: the tubes follow the implicit 2-contact system
/// (unknowns v1 X1 Y1 v2 s, implicit_contact.hpp) and the swept check is the implicit one
/// (swept_implicit_placement.hpp). At a 3-contact end the third contact's obstacle range is added
/// and the implicit 3-contact system (6 x 6: v1 X1 Y1 v2 v3 s) must have exactly one root there.
void certify_edges(RigidGraph& g, const ImplicitContactBuilder& builder, const SweptImplicitPlacement& swept,
                   const RigidGraphOptions& options, double seconds);

}  // namespace kc::detail
