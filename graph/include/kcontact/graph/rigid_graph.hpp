#pragma once
// The rigid robot's 2-contact motion graph at one slice t = t* (paper section 5.1, DESIGN.md
// section 5): every 2-contact curve of every piece tuple (contact/rigid_two_contact.hpp), solved by
// the certified curve solver, mapped to configurations (x, y, theta), stitched across piece
// boundaries, chart boundaries and closed-curve seams, and trimmed to its free parts.
//
// What is certified and what is not (each edge and vertex says so):
// - an edge's solver part: its topology (one smooth arc per certified box, joined through proved
//   boundary points) and its samples (Newton-corrected, relative residual <= 1e-12);
// - the free / in-collision classification of an edge is first decided by sampling (the robot
//   and the obstacles are sampled densely at every edge sample; where two contacts on one
//   obstacle merge, by depth at Newton foot points) and by the certified placement check below
//   at a few samples;
// - then the free status along every edge with certified topology (parametric or implicit
//   robot) is proved where it can be (graph/src/edge_certify.hpp: Krawczyk tubes around the true curve
//   between samples and swept placement checks of every configuration in them, with the
//   approach of a 3-contact end proved too): such an edge has certified = true and free_status
//   "certified". Others keep free_status "sampled" and say why in `reason`;
// - curves entering the diagonal band are continued in double to the order-4 contacts they reach
//   (graph/src/diagonal_band.hpp; parametric and implicit robots): those edges are not
//   certified, their topology neither;
// - a 3-contact vertex (where a free part ends because a third piece crosses) is a root of the
//   rigid 7 x 7 system proved unique in a tiny box; that it is the first penetration along the
//   edge rests on the sampling, unless the edge is certified (proofs/rigid_two_contact.md);
// - the certified placement check (contact/placement.hpp: check_placement for parametric robots,
//   check_implicit_placement for implicit ones) runs at a few samples per edge and at the
//   3-contact and obstacle-end vertices: a 3-contact vertex whose placement is proved
//   contact-only is certified; an edge is cut at a sample proved in collision, back to the last
//   samples proved contact-only, and dropped when none is; a band edge with a sample proved in
//   collision is not added.
#include <array>
#include <cstddef>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "kcontact/bezier/nurbs_curve.hpp"
#include "kcontact/contact/implicit_contact.hpp"
#include "kcontact/contact/placement.hpp"
#include "kcontact/solver/curve_solver.hpp"

namespace kc {

/// One contact of a configuration: robot parameter u (robot curve's own knot domain), obstacle
/// index and obstacle parameter v (that obstacle's own knot domain).
struct GraphContact {
  double u = 0;
  int obstacle = 0;
  double v = 0;
};

struct GraphSample {
  std::array<double, 4> q{};  ///< x, y, theta, t
  std::vector<GraphContact> contacts;
  /// Implicit robots only (their contacts have no u): the robot point (X, Y) of each contact in
  /// the robot's own frame, in the order of contacts.
  std::vector<std::array<double, 2>> robot_points;
};

enum class GraphVertexKind {
  ThreeContact,    ///< a 3-contact configuration ending a free part: a root of the rigid 7 x 7
                   ///< system proved unique in a tiny box (Krawczyk), joining up to three curves
  ObstacleEnd,     ///< a contact reaches an end point of an open obstacle curve
  Penetration,     ///< the free part ends: elsewhere the robot penetrates an obstacle, located to
                   ///< the sampling step (where no 3-contact root could be proved, or a curvature
                   ///< or containment change)
  DiagonalMargin,  ///< the two contacts come within the diagonal margin of each other on the robot;
                   ///< the curve continues in the band, joined (uncertified edge) to the
                   ///< curvature contact it reaches when one is found
  CurvatureContact,  ///< an order-4 (curvature-derivative) contact: the two contacts merge
                     ///< (root proved unique, placement sampled)
  Singular,        ///< a possible singular point of the solution curve (uncertified small box)
  Unresolved,      ///< the solver could not decide a small box
  Budget,          ///< a limit stopped the solve here
  Degenerate,      ///< a 2-dimensional part of the solution set (rotational symmetry)
  Loop             ///< an arbitrary point of a closed loop
};
const char* to_string(GraphVertexKind k);  ///< "obstacle-end", "penetration", ...

struct GraphVertex {
  int id = 0;
  GraphVertexKind kind = GraphVertexKind::ObstacleEnd;
  GraphSample at;
  bool certified = false;
  std::string reason;
  std::string placement;  ///< certified placement check: "free", "contact", "collision", "unknown" or "" (not run)
};

/// One certified placement check (contact/placement.hpp) of an edge sample.
struct PlacementCheck {
  int sample = 0;
  std::string status;  ///< "free", "contact", "collision", "unknown"
  std::string reason;
};

struct GraphEdge {
  int id = 0;
  int from = -1, to = -1;
  bool closed = false;
  std::vector<GraphSample> samples;  ///< ordered from `from` to `to`
  double length = 0;                 ///< polyline length in (x, y, theta_weight * theta)
  bool topology_certified = false;   ///< every solver arc of the edge is certified
  bool certified = false;            ///< topology certified and free status proved along the whole edge
  /// "certified" (proved along the whole edge) or "sampled" (decided by sampling). An edge is
  /// never kept with a sample the certified placement check proves in collision.
  std::string free_status = "sampled";
  std::vector<PlacementCheck> placement;  ///< certified checks of some samples
  std::string reason;                ///< why not certified
};

struct RigidGraphOptions {
  double t_star = 0;              ///< the slice (written into q[3])
  CurveSolverOptions solver = default_solver_options();  ///< per tuple; the budgets below also bound it
  static CurveSolverOptions default_solver_options() {
    CurveSolverOptions o;
    o.face_max_boxes = 300;  // face solves of a degenerate tuple meet curves: keep them short
    // The tuple caps below govern: the curve solver's own default (200,000 boxes) would clamp a
    // larger tuple_max_boxes silently.
    o.max_boxes = std::numeric_limits<std::size_t>::max();
    return o;
  }
  std::size_t max_boxes = 2'000'000;  ///< curve boxes over all tuples before a Budget stop
  double time_limit_seconds = 0;  ///< 0: none
  /// Per tuple: a tuple that exceeds these is stopped (its part of the graph is partial, noted)
  /// and the build goes on with the next one. The box and work caps (CurveSolverOptions::max_work;
  /// 2e9 units is 30 s to a minute for most tuples on the machine the defaults were measured on,
  /// more for deep subdivisions of near-degenerate tuples; the work cap binds before the box cap
  /// only on tuples with large polynomials, an implicit cubic or quartic robot) are functions of the
  /// computation alone, so with them the graph is the same on every machine and under any load;
  /// a time cap (0: none, the default) is not.
  std::size_t tuple_max_boxes = 50'000;
  std::size_t tuple_max_work = 2'000'000'000;  ///< 0: none
  /// Box and work caps of each band system solve that certifies a band edge
  /// (graph/src/band_chain.cpp); the time cap is the tuples', and the slice's time limit bounds
  /// them too. A capped solve leaves the edge traced in double (its reason says so). The work cap
  /// is its own, lower than the tuples': on implicit-ellipse-wall the graph is the same under 5e8
  /// and 2e9, and its band stage takes 20 s against 339 s.
  std::size_t band_max_boxes = 20'000;
  std::size_t band_max_work = 500'000'000;  ///< 0: none
  double tuple_time_limit_seconds = 0;
  double diagonal_margin = 1.0 / 32;  ///< cell width h of the diagonal cover, fraction of the robot's domain
  /// Parametric robots: the diagonal cover also solves the pairs of robot cells at most one apart
  /// where the obstacle contacts are apart (obstacle cells of width g = diagonal_margin of the
  /// obstacle's domain, in pairs neither equal nor adjacent; rigid_two_contact.hpp), leaving out
  /// only |u2 - u1| < 2 h with |v2 - v1| < 2 g. That finds the curves whose robot contacts stay
  /// close while the obstacle's are far apart (a notch of the robot holding a small peg), which
  /// the band's traces otherwise miss or follow in double. Off by default: near the band the
  /// ordinary system is ill-conditioned and these boxes are costly (corridor-band: 410,437 boxes
  /// against 151,786, 121 s against 65 s, the same 10 edges).
  bool obstacle_cells = false;
  /// Parametric robots, default cover (not with obstacle_cells): solve the part of the band the
  /// cover leaves out as well, by the band system in blown-up coordinates on each robot cell
  /// (graph/src/band_sweep.hpp; proofs/rigid_two_contact.md 2g). Its certified arcs are stitched
  /// to the cover's at the cells' faces, so the curves that enter the band are certified through
  /// it to the order-4 contacts where their contacts merge, and a curve that stays inside the
  /// band is found; where a part of the band cannot be swept (a knot where a curve is not C^1 in
  /// its parametrisation) the curves entering it end at diagonal-margin vertices as without it,
  /// and graph.json's notes say which part.
  bool band_sweep = false;
  double theta_weight = 1.0;      ///< metric weight of theta in edge lengths
  int free_check_samples = 64;    ///< robot / obstacle polyline samples per Bezier piece
  bool progress = false;          ///< progress line on stderr
  /// Worker threads solving tuples (0: one per hardware thread). The graph is assembled in tuple
  /// order, so it is the same for every thread count unless a budget stops the build.
  unsigned threads = 0;
  /// Before the curve solver, try to prove a tuple empty by range exclusion alone within this
  /// many boxes (0: off).
  std::size_t quick_exclusion_boxes = 256;
  /// Certified placement checks per edge (first, middle, last sample, ...; 0: none), and of every
  /// 3-contact and obstacle-end vertex (parametric robots). A 3-contact vertex whose check says
  /// "contact" is certified.
  int certified_checks_per_edge = 3;
  /// Prove the free status along every edge with certified topology (parametric robots;
  /// graph/src/edge_certify.hpp); needs certified_checks_per_edge > 0.
  bool certify_edges = true;
  /// Implicit robots: give 2-contact solves on one obstacle run the exclusion regions of the
  /// robot's proved monotone arcs (ImplicitContactBuilder::robot_arcs; they change no solution,
  /// only how soon solution-free boxes close). Off: for comparison.
  bool arc_exclusions = true;
  /// Before solving, drop the 2-contact tuples that pair signatures prove empty (both robot kinds:
  /// ImplicitContactBuilder / RigidTwoContactBuilder::pair_signatures_exclude, at most
  /// pair_signature_quadruples per tuple; counted in tuples_pruned_certified). Off: every tuple is
  /// solved (the same graph; for comparison).
  bool pair_signatures = true;
  std::size_t pair_signature_quadruples = 200'000;
};

struct RigidGraphStats {
  std::size_t tuples_total = 0;      ///< piece tuples x charts enumerated
  std::size_t tuples_pruned = 0;     ///< discarded before solving (bounding discs, tangent cones)
  /// Tuples (after the diagonal cover) proved empty before any system is built: parametric
  /// robots by the certified rotation ranges of their two contacts
  /// (RigidTwoContactBuilder::rotation_ranges), implicit robots by pair signatures
  /// (RigidGraphOptions::pair_signatures).
  std::size_t tuples_pruned_certified = 0;
  double seconds_prune = 0;
  std::size_t tuples_solved = 0;        ///< tuples examined (including those proved empty)
  std::size_t tuples_proved_empty = 0;  ///< by range exclusion alone, before the curve solver
  std::size_t tuples_degenerate = 0;
  std::size_t boxes = 0;
  std::size_t work = 0;  ///< the curve solves' work units (CurveSolverOptions::max_work)
  /// Boxes closed as excluded-region (implicit robots' proved arcs, RigidGraphOptions::arc_exclusions).
  std::size_t boxes_excluded_region = 0;
  /// Boxes where the interval no-loop test failed and the polynomial one ran, and those it
  /// proved (CurveSolverOptions::polynomial_no_loop).
  std::size_t no_loop_polys_tried = 0, no_loop_polys_proved = 0;
  /// Zero-hull rounds where the no-loop test failed, and the boxes it then proved on the hull
  /// (CurveSolverOptions::zero_hull).
  std::size_t no_loop_hulls_tried = 0, no_loop_hulls_proved = 0;
  /// The curve solves' face and plane solves: Krawczyk tests narrowed by the polynomial ranges of
  /// I - Y J, and those that then decided (CurveSolverOptions::polynomial_krawczyk).
  std::size_t krawczyk_polys_tried = 0, krawczyk_polys_decided = 0;
  std::size_t solver_edges = 0;
  std::size_t three_contacts = 0;    ///< free-part ends located as proved 3-contact roots
  std::size_t placement_checks = 0;      ///< certified placement checks run
  /// Edges cut (at an interior check or on a loop) or dropped (no check proved contact-only) where
  /// a check proved a collision, and vertices whose check proved one; an end in collision cut
  /// back alone counts in edges_trimmed.
  std::size_t placement_collisions = 0;
  std::size_t edges_trimmed = 0;         ///< edge ends cut back where a check proved a collision
  /// The diagonal band (parametric robots, when a curve enters it): certified order-4 contacts
  /// found, candidates left undecided, band edges traced, margin vertices left unjoined, band
  /// edges whose topology the band system certifies (contact/band_system.hpp).
  std::size_t curvature_contacts = 0, curvature_undecided = 0, band_edges = 0, margins_unjoined = 0;
  std::size_t band_edges_certified = 0;
  /// The band systems' solver boxes (band edges' certification): those of the chains the join
  /// uses (a chain certified ahead on another thread and then not used is not counted).
  std::size_t band_boxes = 0;
  /// The band sweep (RigidGraphOptions::band_sweep): its tuples solved (after pruning), those
  /// whose band system could not be built (their part of the band is traced as without the
  /// sweep), and the solver boxes they took (also counted in boxes).
  std::size_t sweep_tuples = 0, sweep_unbuilt = 0, sweep_boxes = 0;
  double seconds_band = 0;
  double seconds_certify = 0;
  /// The free status along edges (parametric robots, graph/src/edge_certify.hpp): segments
  /// examined and proved, edges whose free status is proved along their whole length, seconds.
  std::size_t edge_segments = 0, edge_segments_proved = 0, edges_free_certified = 0;
  double seconds_edges = 0;
  /// Wall time of the solve stage (all threads); build = constructing the systems, summed over
  /// the threads (it runs inside the solve stage).
  double seconds_build = 0, seconds_solve = 0, seconds_assemble = 0, seconds_free = 0;
  double certified_length = 0;       ///< summed solver edge lengths with certified topology
  double total_length = 0;
  /// The paper's Table 1 measure: (summed volumes of the examined piece-tuple boxes / the volume
  /// of the whole domain)^(1/5), each unknown's whole domain being the robot's parameter domain
  /// (or box side), all obstacles' parameter domains together, and both rotation charts. It is
  /// the average examined fraction per unknown, so every entry holds the same value.
  std::array<double, 5> examined_domain{};
  std::array<std::string, 5> unknown_names{"u1", "v1", "u2", "v2", "s"};
};

struct RigidGraph {
  std::string status = "complete";  ///< "complete", "budget" or "degenerate"
  bool implicit_robot = false;      ///< contacts carry robot_points instead of u
  std::vector<GraphVertex> vertices;
  std::vector<GraphEdge> edges;
  std::vector<std::string> notes;   ///< what was not analysed (diagonal strips, degenerate tuples, ...)
  RigidGraphStats stats;
};

/// The 2-contact graph of a closed counter-clockwise robot curve (the robot at t*) among
/// obstacle curves. Throws DomainError on a bad robot (open, clockwise) or bad options.
RigidGraph build_rigid_graph(const NurbsCurve& robot, const std::vector<NurbsCurve>& obstacles,
                             const RigidGraphOptions& options = {});

/// The same for an implicit robot at the slice (the region F < 0 in its box;
/// contact/implicit_contact.hpp): contacts carry u = 0 and robot_points. The pruning is the
/// certified translation-box test; the diagonal cover cuts the obstacle parameters (cell width
/// diagonal_margin of each obstacle's domain). Throws DomainError on a bad robot or options.
RigidGraph build_rigid_graph(const ImplicitRobotSlice& robot, const std::vector<NurbsCurve>& obstacles,
                             const RigidGraphOptions& options = {});

/// The parts of an edge that survive its certified placement checks (statuses in sample order):
/// each maximal run of checks with no proved collision that holds a contact-only check, as the
/// inclusive range of check indices from the proved collision before the run (else its first
/// check) to the one after it (else its last). The graph keeps each as an edge whose ends at a
/// collision are cut back to the nearest contact-only sample; none: the curve is dropped.
std::vector<std::array<std::size_t, 2>> checked_free_parts(const std::vector<PlacementStatus>& statuses);

}  // namespace kc
