#pragma once
// The rigid graph's diagonal band (private to graph/): joining the curves that end at
// diagonal-margin vertices to the order-4 (curvature-derivative) contacts they lead to.
//
// Inside the band (|u2 - u1| < 2 h; for an implicit robot |v2 - v1| < 2 h) the certified solver
// does not run (DESIGN.md section 3). From each margin vertex the 2-contact curve is continued
// into the band in double (pseudo-arclength predictor, Newton corrector on the four equations in
// (u1, v1, u2, v2, theta), or (v1, X1, Y1, v2, theta) for an implicit robot) until the two
// contacts are within 1e-3 of the band width of each other; the end is matched with a certified
// order-4 contact of the same obstacle curve (contact/curvature_contact.hpp), which becomes a
// curvature-contact vertex, and the traced samples become an edge. The band system in blown-up
// coordinates (parametric or implicit robot) then certifies the edge's topology where it can
// (band_chain.hpp: certified arcs, one per box of constant piece placement, joined at knots),
// and its samples replace the trace's; otherwise the edge's topology rests on the trace. Its free
// status is sampled either way; the vertex's root is certified but its placement is only sampled.
// A trace that passes through another margin vertex ends there (one edge joins the two): a
// curve that runs along the diagonal, in and out of the cover's staircase of cells. Where its
// two obstacle contacts stay apart, the ordinary 2-contact system on the cover's cell pair with
// the obstacle ranges kept apart certifies it (band_chain.hpp, certify_gap_trace: a gap edge).
// A trace that leaves the band elsewhere, finds no order-4 contact, or whose samples stop being
// free leaves its margin vertex as it was and says why.
//
// A margin vertex is traced toward its side that lies in the cover's gap (where |u2 - u1| may
// grow: the staircase's cells are not level sets of it), else where |u2 - u1| decreases.
#include <functional>
#include <string>

#include "kcontact/contact/implicit_contact.hpp"
#include "kcontact/contact/placement.hpp"
#include "kcontact/contact/rigid_two_contact.hpp"
#include "kcontact/graph/rigid_graph.hpp"

namespace kc::detail {

/// The reasons of the edges the join adds begin with these: band edges (the band system's
/// tubes prove them, edge_certify.cpp) and gap edges (arcs of the ordinary system).
inline constexpr const char* kBandEdgeReason = "inside the diagonal band";
inline constexpr const char* kGapEdgeReason = "across a gap of the diagonal cover";
inline bool is_band_edge(const GraphEdge& e) { return e.reason.rfind(kBandEdgeReason, 0) == 0; }
inline bool is_gap_edge(const GraphEdge& e) { return e.reason.rfind(kGapEdgeReason, 0) == 0; }

/// Joins the diagonal-margin vertices of g (a parametric robot's graph). `band` is the band's
/// width 2 h in robot parameter units; `free` is the graph's sampled free test; `certify` (may be
/// empty) the certified placement check, run at the middle sample of every band edge (edge field
/// `placement`; a proved collision marks the edge free_status "collision"); `seconds` bounds
/// the order-4 search (0: none). Updates g's vertices, edges, notes and curvature stats.
void join_diagonal_margins(RigidGraph& g, const RigidTwoContactBuilder& builder, double band,
                           const std::function<bool(const GraphSample&, std::string*)>& free,
                           const std::function<PlacementResult(const GraphSample&)>& certify,
                           const RigidGraphOptions& options, double seconds);

/// The same for an implicit robot's graph: traces in (v1, X1, Y1, v2, theta) until |v2 - v1| is
/// 1e-3 of the band (band_fraction = 2 h times the obstacle's domain), matched with the implicit
/// robot's certified order-4 contacts (find_implicit_curvature_contacts).
void join_implicit_diagonal_margins(RigidGraph& g, const ImplicitContactBuilder& builder, double band_fraction,
                                    const std::function<bool(const GraphSample&, std::string*)>& free,
                                    const std::function<PlacementResult(const GraphSample&)>& certify,
                                    const RigidGraphOptions& options, double seconds);

}  // namespace kc::detail
