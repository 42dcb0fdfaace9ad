#pragma once
// Certified subdivision solver for curve systems: n-1 equations in n unknowns (paper ref. [23],
// Barton, Hanniel, Elber 2011; DESIGN.md section 4). Every contact motion is the solution curve of
// such a system.
//
// Contract. With a certified kernel (Interval, MpfrInterval, Rational) and status Complete:
// - every point of the solution set inside the domain lies on a reported edge, at a reported
//   vertex, or inside a reported vertex / degenerate region box;
// - an edge marked certified is one smooth arc whose topology is proved: it runs through a chain
//   of certified boxes (`boxes`), each holding exactly one arc of the solution set, monotone in a
//   proved direction, entering and leaving through proved boundary points; the chain's arcs are
//   joined through those points, so the edge is homeomorphic to a segment (or to a circle when
//   `closed`);
// - samples are Newton-corrected points on the curve (relative residual <= 1e-12) listed in
//   order along the arc;
// - a vertex marked certified is a proved point (a boundary point of the domain, where the curve
//   crosses it transversally, or a side-condition boundary point); an uncertified vertex is a
//   small box where the tests could not decide (a possible singular point, a tangency with the
//   domain boundary, a budget stop), with the branches that leave it.
// With the float kernel (double) the same algorithm runs without claims: nothing is certified.
//
// The proof of each box (DESIGN.md section 4, proofs/curve_solver.md):
// - no-loop: the interval matrix [J(X); v^T] (J the Jacobian of the n-1 equations over the box X,
//   v a fixed direction, the approximate tangent at the centre) is proved regular by
//   ||I - C [J(X); v^T]||_inf < 1 with C ~ inverse of its midpoint. Its determinant is v . t(x)
//   for the generalised cross product t of the gradients, so in X the curve is smooth and v . x
//   is strictly monotone along it: no closed loop, no singular point, each component an arc with
//   both ends on the boundary of X. Where it fails, the same test on a box X' inside X that
//   holds every solution in X (the zero hull, projected-polyhedron bounds) proves the same;
// - boundary points: the curve's points on the 2n faces, found by the zero-dimensional solver on
//   each face and proved unique and transversal; a split plane is accepted only when all of its
//   points are proved and lie strictly inside the plane's face (else the plane is shifted), so a
//   box's boundary points are known exactly and shared with its neighbours;
// - with no loop, exactly two boundary points mean exactly one arc; none means no curve.
#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "kcontact/solver/poly_system.hpp"
#include "kcontact/solver/zero_dim_solver.hpp"

namespace kc {

/// Which unknown a box is split in first (CurveSolverOptions::split_rule). Either way each
/// candidate plane must pass the same tests, so the rule changes the number of boxes, never a
/// claim.
enum class SplitRule {
  Widest,  ///< the widest unknown relative to its domain (square boxes)
  /// Where the equations vary most across the box (the Jacobian's relative smear), where every
  /// row's largest entry has a known sign; widest first elsewhere (near singular points).
  Smear
};

struct CurveSolverOptions {
  /// A box narrower than this fraction of the domain (in every unknown) is not split further: it
  /// becomes part of an uncertified vertex (a possible singular point) if the tests fail there.
  double tolerance = 1e-7;
  int max_depth = 400;
  SplitRule split_rule = SplitRule::Smear;
  std::size_t max_boxes = 200'000;  ///< curve boxes examined before a Budget stop
  double time_limit_seconds = 0;    ///< 0: none
  /// Work units before a Budget stop (0: none). Work = (curve boxes + boxes of the face and
  /// plane solves + polynomial no-loop tests + zero-hull rounds) x the system's size, the sum over its
  /// equations, side-conditions and exclusion regions' polynomials of (Bernstein coefficients x
  /// unknowns the polynomial depends on). The time per unit varies far
  /// less than the time per box across systems (0.014 to 0.04 microseconds on most tuples of the
  /// shipped scenes, several times more in deep subdivisions of near-degenerate ones), so this
  /// bounds the effort roughly like a time limit does, but it is a function of the computation
  /// alone: the same on every machine and under any load.
  std::size_t max_work = 0;
  /// Largest distance between consecutive samples, as a fraction of the domain (each unknown
  /// scaled to [0, 1]).
  double sample_spacing = 1.0 / 64;
  /// Look for 2-dimensional parts of the solution set (a robot with rotational symmetry) in boxes
  /// narrower than this fraction of the domain that fail the no-loop test.
  bool detect_degenerate = true;
  double degenerate_probe_width = 1.0 / 8;
  /// Stop at the first 2-dimensional region (status Degenerate, limit_reached; the boxes not yet
  /// examined become Budget vertices). For callers that only need to know that the system is
  /// degenerate (the motion graph reports such a tuple as a whole).
  bool stop_on_degenerate = false;
  /// Look for a singular curve (the equations meet tangentially all along a curve: an ellipse
  /// in a circle of its major diameter, a disc in an ellipse of its width) in boxes narrower
  /// than degenerate_probe_width (any box with stop_on_degenerate) where the no-loop test fails
  /// or no split plane is admissible.
  /// The probe is numerical (a deflated Newton walk, never a claim): where it finds such a
  /// curve across the box, the box is closed as a Singular leaf, its cluster is reported in
  /// singular_curve_regions and the status is Degenerate (stop_on_degenerate stops there too).
  /// Subdivision cannot certify such a curve: without the probe these boxes are split down to
  /// the tolerance. The probe is tried on every such box until it fails, then ever more rarely
  /// (after k failures in this solve, on one box in about k/2), so it costs little where it
  /// never succeeds.
  bool detect_singular_curve = true;
  bool precondition = true;       ///< Bernstein range of Y f (Y ~ the inverse of n-1 columns of J(c))
  /// Where the no-loop test on the interval Jacobian fails, retry it on the polynomials
  /// C J(x) (each entry one polynomial's Bernstein range, proofs/curve_solver.md section 2): it
  /// passes in far larger boxes where J is ill-conditioned. Counted as a box of work.
  bool polynomial_no_loop = true;
  /// ... always where the interval test's bound is below this. Above it, only while it pays in
  /// this solve, counted apart in bands of the bound (below 1.25 times this, below 1.25^2 times,
  /// ..., the sixth band open): in each band the first 8 such boxes, then as long as at least 1
  /// in 4 of them passed, else 1 in 64. (On most tuples of the shipped scenes it hardly ever
  /// passes above 2, where J's entries do not cancel; on the deformable corridor's
  /// ill-conditioned tuples it passes in the band just above 2 and hardly above; on a system
  /// written with nearly dependent equations it passes in boxes hundreds of times wider. A try
  /// costs about a box.) The order of the boxes is fixed, so the choice is the same on every run.
  double polynomial_no_loop_below = 2;
  /// Where the no-loop test fails, retry it on the zero hull: a box inside X holding every zero
  /// of the equations in X (the projected-polyhedron bound of the preconditioned combinations'
  /// Bernstein coefficients, proofs/curve_solver.md section 2), taken again on that box while
  /// it shrinks, up to 8 times. Along an ill-conditioned curve the no-loop test then passes in
  /// boxes several times larger. Each round counts as a box of work; a combination with no
  /// zero on the hull excludes a box without boundary points. Off by default: the boxes, and
  /// so the curves' samples, get much sparser (a tuple of the golden ellipse scene is proved in
  /// its first box), and the graph's edge proofs, which work between consecutive samples, then
  /// take far longer (on implicit-ellipse-wall 1 s became over 5 minutes).
  bool zero_hull = false;
  std::size_t face_max_boxes = 1000;  ///< budget of each zero-dimensional face / plane solve
  /// The face / plane solves narrow Krawczyk's I - Y J(X) to its entries' polynomial ranges where
  /// the interval test leaves a box open (SolverOptions::polynomial_krawczyk).
  bool polynomial_krawczyk = true;
  bool keep_certificate = true;   ///< keep the subdivision tree (CurveSolveResult::certificate)
  bool progress = false;          ///< progress line on stderr
};

/// Degenerate: part of the solution set is not a regular curve (a 2-dimensional region, or a
/// singular curve: see degenerate_regions and singular_curve_regions).
enum class CurveStatus { Complete, Budget, Degenerate };
const char* to_string(CurveStatus s);

/// Vertex kinds.
enum class CurveVertexKind {
  DomainBoundary,     ///< the curve crosses the domain boundary here (an end of an edge)
  ConditionBoundary,  ///< a side-condition becomes 0 here (an end of an edge)
  Singular,           ///< a small box where the no-loop test fails: possible singular point
  Unresolved,         ///< a small box the tests could not decide (tangency with the domain boundary, ...)
  Isolated,           ///< a small box with no boundary point that the tests could not empty (isolated point, tiny loop)
  Budget,             ///< a box left unexamined when a limit stopped the solve
  Degenerate,         ///< a region where the solution set is 2-dimensional (see degenerate_regions)
  LoopPoint           ///< an arbitrary point on a closed loop (its edge starts and ends here)
};
const char* to_string(CurveVertexKind k);

struct CurveVertex {
  CurveVertexKind kind = CurveVertexKind::DomainBoundary;
  std::vector<double> point;                 ///< a point on the curve (Newton-corrected) or the box centre
  std::vector<std::array<double, 2>> box;    ///< proved enclosure (certified points) or the region
  bool certified = false;
  std::string reason;
  std::vector<int> edges;                    ///< incident edges (an edge twice for a loop)
};

struct CurveEdge {
  int from = -1;
  int to = -1;
  bool closed = false;
  bool certified = false;
  std::vector<std::vector<double>> samples;  ///< ordered from `from` to `to`
  std::vector<int> boxes;                    ///< certificate leaves (CurveCertificate::nodes) proving it
  double length = 0;                         ///< polyline length in the unknowns' coordinates
  std::string reason;                        ///< why uncertified
};

/// The subdivision tree, with the reason each leaf was closed (for the certificates file).
enum class CurveLeaf {
  Inner,               ///< split into two children
  ExcludedRange,       ///< equation `detail` certainly has no zero on the box
  ExcludedCondition,   ///< side-condition `detail` certainly fails on the box
  ExcludedPreconditioned,  ///< a combination Y f of the equations certainly has no zero
  ExcludedRegion,      ///< inside the system's exclusion region `detail` (PolySystem::exclusions)
  NoLoopEmpty,         ///< no-loop proved in `direction`, no boundary point: no curve
  NoLoopArc,           ///< no-loop proved in `direction`, boundary points `points` (two): one arc
  Singular,            ///< tolerance reached, no-loop unproved
  Unresolved,          ///< no admissible split plane, or a boundary point that could not be proved
  Degenerate,          ///< a 2-dimensional part of the solution set was found in the box (numerically)
  Budget               ///< not examined
};
const char* to_string(CurveLeaf l);

struct CurveCertNode {
  std::vector<std::pair<Rational, Rational>> box;
  int parent = -1;
  int children[2] = {-1, -1};
  int split_var = -1;
  Rational split_at;
  CurveLeaf leaf = CurveLeaf::Inner;
  int detail = -1;                 ///< equation / condition index for exclusions
  std::vector<double> direction;   ///< v of the no-loop test
  /// The box the no-loop test passed on when it is the zero hull inside `box` (it holds every
  /// solution in `box`); empty: `box` itself.
  std::vector<std::pair<Rational, Rational>> no_loop_box;
  std::vector<int> points;         ///< boundary point ids (CurveCertificate::points)
};

/// A boundary point: a root of the equations on the face x_var = value, proved unique (or not)
/// in `box` by the zero-dimensional solver.
struct CurvePointCert {
  int var = -1;
  Rational value;
  std::vector<std::array<double, 2>> box;
  std::vector<double> point;
  bool certified = false;
  std::string reason;
};

struct CurveCertificate {
  std::vector<CurveCertNode> nodes;  ///< nodes[0] is the root (the domain)
  std::vector<CurvePointCert> points;
};

struct CurveSolveStats {
  std::size_t boxes = 0;
  std::size_t excluded_range = 0;
  std::size_t excluded_condition = 0;
  std::size_t excluded_preconditioned = 0;
  std::size_t excluded_region = 0;    ///< boxes inside an exclusion region of the system
  std::size_t no_loop_empty = 0;
  std::size_t no_loop_polys_tried = 0;   ///< boxes where the polynomial no-loop test ran
  std::size_t no_loop_polys_proved = 0;  ///< ... and passed (the interval one had failed)
  std::size_t no_loop_hulls_tried = 0;   ///< zero-hull rounds (CurveSolverOptions::zero_hull)
  std::size_t no_loop_hulls_proved = 0;  ///< boxes whose no-loop test passed on their zero hull
  std::size_t arcs = 0;               ///< certified single-arc boxes
  std::size_t singular_leaves = 0;
  std::size_t degenerate_leaves = 0;
  std::size_t singular_curve_probes = 0;  ///< singular-curve probes run (detect_singular_curve)
  std::size_t singular_curve_leaves = 0;  ///< boxes a singular curve was found across (Singular leaves)
  std::size_t splits = 0;
  std::size_t rejected_planes = 0;    ///< split planes shifted because a point was unproved / near an edge
  std::size_t face_solves = 0;
  std::size_t face_boxes = 0;         ///< boxes examined by the face / plane solves
  std::size_t krawczyk_polys_tried = 0;    ///< their Krawczyk tests narrowed by polynomial ranges
  std::size_t krawczyk_polys_decided = 0;  ///< ... which then proved a unique root or none
  std::size_t work = 0;  ///< (boxes + face_boxes + no_loop_polys_tried + no_loop_hulls_tried) x work_per_box (max_work)
  std::size_t work_per_box = 0;       ///< the system's size: sum of coefficients x unknowns per polynomial
  std::size_t samples = 0;
  double length = 0;                  ///< total polyline length of the edges
  double certified_length = 0;        ///< of the certified edges
  int max_depth = 0;
  double seconds = 0;
};

struct CurveSolveResult {
  CurveStatus status = CurveStatus::Complete;
  bool certified_kernel = false;
  bool limit_reached = false;         ///< a budget stopped the solve (also when Degenerate)
  std::vector<CurveVertex> vertices;
  std::vector<CurveEdge> edges;
  std::vector<std::vector<std::array<double, 2>>> degenerate_regions;
  /// The hull of each cluster of leaves a singular curve crosses (numerical probe, not proved:
  /// where the equations meet tangentially along a curve, which subdivision cannot certify).
  std::vector<std::vector<std::array<double, 2>>> singular_curve_regions;
  CurveSolveStats stats;
  CurveCertificate certificate;
};

/// Solves n-1 equations in n unknowns (n >= 2) on the system's box. Throws DomainError on a
/// malformed system, a wrong equation count, or an identically zero equation.
template <Scalar T>
CurveSolveResult solve_curve(const PolySystem<T>& system, const CurveSolverOptions& options = {});

extern template CurveSolveResult solve_curve<double>(const PolySystem<double>&, const CurveSolverOptions&);
extern template CurveSolveResult solve_curve<Interval>(const PolySystem<Interval>&, const CurveSolverOptions&);
extern template CurveSolveResult solve_curve<MpfrInterval>(const PolySystem<MpfrInterval>&, const CurveSolverOptions&);
extern template CurveSolveResult solve_curve<Rational>(const PolySystem<Rational>&, const CurveSolverOptions&);

}  // namespace kc
