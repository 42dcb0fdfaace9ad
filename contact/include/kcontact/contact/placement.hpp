#pragma once
// The certified penetration check of one rigid configuration of a parametric robot (the issue's
// three-valued free / in collision / contact answer), in exact rational data with interval
// solves. The configuration is exact: a rational rotation (cos, sin with cos^2 + sin^2 = 1, from
// a rational s = tan(phi / 2)) and a rational translation, so the moved robot is again an exact
// rational NURBS.
//
// The check, per robot piece and obstacle piece:
// - intersections: the 2 x 2 system R S(u) + t - D(v) = 0 (times the weights) solved by the
//   zero-dimensional solver on the pieces' box minus the neighbourhoods of the claimed contacts
//   (|u - u_c| <= delta and |v - v_c| <= delta, delta a fraction of the pieces' domains). A root
//   proved unique is a transversal crossing: the curves cross, so the interiors overlap
//   (Collision). An unresolved root box (a tangency elsewhere, a root on a neighbourhood's edge)
//   leaves the answer Unknown;
// - at each claimed contact, the local curvature condition kappa_robot(u) + kappa_obstacle(v) > 0
//   proved over the whole neighbourhood (interval ranges of cross(A, A') W^2 / |A|^3 with A the
//   quotient-rule tangent numerator): the curves separate to second order around the touching
//   point. Certainly < 0 over the neighbourhood: the robot penetrates there (Collision);
// - containment, when no crossing exists: a robot point away from the contacts tested against
//   every closed obstacle (inside a blob, or outside a wall's region: Collision), and a point of
//   every blob against the robot (the blob inside the robot: Collision), by the parity of the
//   proved crossings of an axis or diagonal ray with the other curve.
// Free: no contact claimed and nothing found; Contact: the curves meet only inside the claimed
// neighbourhoods, where they are proved locally separated (to the configuration's accuracy:
// a sample a distance e off the exact contact may cross twice within sqrt(e / kappa) of it).
#include <string>
#include <vector>

#include "kcontact/bezier/nurbs_curve.hpp"
#include "kcontact/contact/implicit_contact.hpp"
#include "kcontact/contact/rigid_two_contact.hpp"

namespace kc {

enum class PlacementStatus { Free, Contact, Collision, Unknown };
const char* to_string(PlacementStatus s);  ///< "free", "contact", "collision", "unknown"

struct PlacementContact {
  double u = 0;      ///< robot parameter
  int obstacle = 0;  ///< obstacle index
  double v = 0;      ///< obstacle parameter
};

struct PlacementOptions {
  /// Half-width of a contact's neighbourhood, as a fraction of each curve's parameter domain.
  double neighbourhood = 1e-4;
  std::size_t max_boxes_per_pair = 2000;  ///< zero-dimensional budget per piece pair
};

struct PlacementResult {
  PlacementStatus status = PlacementStatus::Unknown;
  std::string reason;
  /// A collision by a proved crossing: where (robot parameter u, obstacle, obstacle parameter v).
  bool crossing = false;
  double u = 0, v = 0;
  int obstacle = -1;
};

/// The configuration (x, y, theta) made exact: s = tan(phi / 2) rounded to a rational in its
/// chart, then cos and sin exactly from s; x and y as the doubles' exact values.
RigidConfigurationExact exact_configuration(double x, double y, double theta);

/// Classifies the robot (closed, counter-clockwise) at q among the obstacles (open or closed;
/// a closed obstacle with positive area is a solid blob, negative area a wall around the free
/// region). Throws DomainError on bad curves or a contact index out of range.
PlacementResult check_placement(const NurbsCurve& robot, const std::vector<NurbsCurve>& obstacles,
                                const RigidConfigurationExact& q, const std::vector<PlacementContact>& contacts,
                                const PlacementOptions& options = {});

/// A claimed contact of an implicit robot: the obstacle point D(v) lies on the robot's boundary.
struct ImplicitPlacementContact {
  int obstacle = 0;
  double v = 0;
};

/// The same three-valued check for an implicit robot (the region F < 0 inside its box, assumed
/// connected) placed at q (world = R(theta) p + (x, y), exact). Per obstacle piece, in exact
/// rationals with interval bounds:
/// - g(v) = Wo^d F(R^-1 (D(v) - T)) (Wo^d > 0: the sign of F at the obstacle point), with the
///   four box conditions of the robot point (times Wo). On the piece's domain minus the claimed
///   contacts' neighbourhoods (|v - v_c| <= delta, delta a fraction of the obstacle's domain),
///   bisection until every cell has g > 0 or the point outside the box (proved by the Bernstein
///   bounds of the restriction); a cell's rational midpoint with g < 0 inside the box, evaluated
///   exactly, proves the obstacle enters the robot (Collision, with the obstacle parameter).
///   A cell left undecided at the budget or at a tiny width (a tangency away from the claimed
///   contacts) leaves the answer Unknown;
/// - over each claimed contact's neighbourhood, g'' > 0 (proved): g is convex there, the curves
///   separate to second order (the curvature condition). A rational point of the neighbourhood
///   with g < 0 inside the box proves a penetration; a claimed contact whose point is not within
///   1e-7 (relative to the robot's box) of the robot's boundary is rejected (Unknown);
/// - containment: a point with F < 0 in the box (exact, from a grid), moved to the world, tested
///   by ray parity against every closed obstacle (inside a blob, or outside a wall: Collision).
///   An obstacle inside the robot is already found by the first step.
/// Free and Contact as check_placement. Throws DomainError on a contact naming no obstacle.
PlacementResult check_implicit_placement(const ImplicitRobotSlice& robot, const std::vector<NurbsCurve>& obstacles,
                                         const RigidConfigurationExact& q,
                                         const std::vector<ImplicitPlacementContact>& contacts,
                                         const PlacementOptions& options = {});

}  // namespace kc
