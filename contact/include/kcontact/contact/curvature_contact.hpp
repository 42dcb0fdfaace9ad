#pragma once
// Order-4 (curvature-derivative) contacts of the rigid robot: the rigid form of eq. (12)
// (DESIGN.md section 3, "the diagonal"). Two tangential contacts on one robot piece and one
// obstacle piece merge there; the 2-contact curves that enter the diagonal band end at them.
//
// Conventions (DESIGN.md section 2): the robot runs counter-clockwise and every obstacle has its
// solid on the left, so at a contact the tangents are anti-parallel. Walking the obstacle
// backwards (solid on the right, like the robot's outside) its signed curvature is -kappa_D,
// and an arc-length derivative keeps its sign (two reversals). The robot's distance to the
// obstacle along the common normal, h(sigma), has a zero of order 4 exactly when
//   kappa_S(u) + kappa_D(v) = 0  and  dkappa_S/dsigma(u) = dkappa_D/dsigma(v),
// and the rotation that makes the tangents anti-parallel then brings the two points together
// (a rigid motion). Both conditions are invariant under rotation, so the system is 2 x 2 in
// (u, v); theta and the translation follow in closed form. (DESIGN.md's 3 x 3 form in
// (u, v, s) adds the tangency equation, whose root in s is this closed form.)
//
// Polynomial form, per piece c = (X, Y) / W: N = (X' W - X W', Y' W - Y W') (= c' W^2),
//   k = W^2 cross(N, N'),  n = |N|^2,  m = W^2 (2 k' n - 3 k n'),
// so kappa = k / n^(3/2) and dkappa/dsigma = m / (2 n^3) (proofs/rigid_two_contact.md section 6).
// The square root is removed by squaring the curvature condition:
//   K = k_S^2 n_D^3 - k_D^2 n_S^3 = 0     (kappa_S^2 = kappa_D^2)
//   M = m_S n_D^3 - m_D n_S^3 = 0         (equal curvature derivatives)
// K also vanishes where kappa_S = kappa_D (the parallel, penetrating orientation): a certified
// root is an order-4 contact when k_S k_D < 0 is proved on its box, spurious when k_S k_D > 0
// is proved, and undecided otherwise (both curvatures near 0).
//
// A straight piece (k identically 0) can only have an order-4 contact at a flat point of the
// other piece (kappa = dkappa/dsigma = 0, not generic): there the pair's k and m are proved to
// have no common zero by interval subdivision, else the pair is reported undecided. Two straight
// pieces lie flat against each other along a whole segment (a degenerate family): reported.
#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "kcontact/contact/implicit_contact.hpp"
#include "kcontact/contact/rigid_two_contact.hpp"
#include "kcontact/solver/zero_dim_solver.hpp"

namespace kc {

/// Unknown indices of the order-4 system.
enum CurvatureContactUnknown : int { kCurvU = 0, kCurvV = 1 };

/// The exact 2 x 2 system above (equations K, M; unknowns u on the robot piece's knot span, v on
/// the obstacle piece's). Throws DomainError when a piece is straight (k identically 0: use
/// find_curvature_contacts, which treats that case).
PolySystem<Rational> build_curvature_contact(const RationalBezierPiece& robot, const RationalBezierPiece& obstacle);

/// One order-4 contact, or an undecided candidate.
struct CurvatureContact {
  int robot_piece = 0;
  ObstaclePieceRef obstacle;
  double u = 0, v = 0;                     ///< robot / obstacle curve parameters
  std::array<std::array<double, 2>, 2> box{};  ///< enclosure in (u, v)
  RigidConfiguration q;                    ///< the robot touching the obstacle there (tangents anti-parallel)
  double kappa = 0, dkappa = 0;            ///< the robot's curvature and d kappa / d sigma there
  /// The root is proved unique in `box` (Krawczyk) and k_S k_D < 0 is proved on it: an
  /// order-4 contact. False: undecided (see reason).
  bool certified = false;
  std::string reason;
};

struct CurvatureContactOptions {
  SolverOptions solver = default_solver_options();
  static SolverOptions default_solver_options() {
    SolverOptions o;
    o.tolerance = 1e-12;
    o.max_boxes = 20'000;
    return o;
  }
  std::size_t max_boxes = 400'000;  ///< over all pairs; then the search stops (status budget)
  double time_limit_seconds = 0;    ///< 0: none
  std::size_t flat_point_boxes = 2'000;  ///< per straight-piece pair, for the flat-point exclusion
  /// Only these obstacle curves (indices; empty: all). The graph searches only the obstacles
  /// where two contacts entered the diagonal band.
  std::vector<int> obstacles;
};

struct CurvatureContactResult {
  std::string status = "complete";  ///< "complete" or "budget"
  std::vector<CurvatureContact> contacts;    ///< certified order-4 contacts, by (robot piece, obstacle, u)
  std::vector<CurvatureContact> undecided;   ///< candidates neither proved nor excluded
  std::size_t pairs = 0;             ///< robot piece x obstacle piece pairs examined
  std::size_t pairs_straight = 0;    ///< with a straight piece (flat-point exclusion)
  std::size_t pairs_degenerate = 0;  ///< both straight
  std::size_t spurious = 0;          ///< certified roots of the kappa_S = kappa_D branch (dropped)
  std::size_t boxes = 0;
  std::vector<std::string> notes;
};

/// Every order-4 contact of the builder's robot against its obstacles (all piece pairs), each
/// listed once (a root on a knot shared by two pieces is merged). Throws DomainError on bad options.
CurvatureContactResult find_curvature_contacts(const RigidTwoContactBuilder& builder,
                                               const CurvatureContactOptions& options = {});

/// The configuration in which robot point u touches obstacle point v with anti-parallel tangents
/// (theta = angle(D'(v)) + pi - angle(S'(u)), translation D(v) - R S(u)), in double.
RigidConfiguration touching_configuration(const NurbsCurve& robot, double u, const NurbsCurve& obstacle, double v);

// ---- implicit robots ------------------------------------------------------------------------
// The robot at a slice is the region F < 0 (implicit_contact.hpp); its boundary F = 0 runs
// counter-clockwise along T = (-F_Y, F_X). With g = |grad F|^2 and
//   N = F_Y^2 F_XX - 2 F_X F_Y F_XY + F_X^2 F_YY,   m = 2 (grad N . T) g - 3 N (grad g . T),
// kappa_F = N / g^(3/2) and dkappa_F/dsigma = m / (2 g^3) (the parametric k, n, m with the
// derivative along T for the derivative in u: proofs/rigid_two_contact.md section 5c). The
// order-4 conditions are those of the parametric robot, with the robot point (X, Y) on F = 0:
//   F = 0,   K = N^2 n_D^3 - k_D^2 g^3 = 0,   M = m n_D^3 - m_D g^3 = 0,
// a 3 x 3 system in (X, Y, v) over the robot box and the obstacle piece; a certified root is an
// order-4 contact when N k_D < 0 is proved on its box (as for parametric robots).

/// Unknown indices of the implicit order-4 system.
enum ImplicitCurvatureUnknown : int { kCurvX = 0, kCurvY = 1, kCurvObstacle = 2 };

/// The exact 3 x 3 system above. Throws DomainError when the obstacle piece is straight (use
/// find_implicit_curvature_contacts) or the robot has degree < 2.
PolySystem<Rational> build_implicit_curvature_contact(const ImplicitRobotSlice& robot, const RationalBezierPiece& obstacle);

/// One order-4 contact of an implicit robot, or an undecided candidate.
struct ImplicitCurvatureContact {
  ObstaclePieceRef obstacle;
  double X = 0, Y = 0, v = 0;                  ///< robot point (robot frame) and obstacle parameter
  std::array<std::array<double, 2>, 3> box{};  ///< enclosure in (X, Y, v)
  RigidConfiguration q;                        ///< the robot touching the obstacle there
  double kappa = 0, dkappa = 0;                ///< the robot's curvature and d kappa / d sigma there
  bool certified = false;                      ///< as CurvatureContact::certified
  std::string reason;
};

struct ImplicitCurvatureContactResult {
  std::string status = "complete";  ///< "complete" or "budget"
  std::vector<ImplicitCurvatureContact> contacts;   ///< certified, by (obstacle, v)
  std::vector<ImplicitCurvatureContact> undecided;
  std::size_t pieces = 0;           ///< obstacle pieces examined
  std::size_t pieces_straight = 0;  ///< straight pieces (flat-point exclusion on the robot)
  std::size_t spurious = 0;         ///< certified roots of the kappa_F = kappa_D branch (dropped)
  std::size_t boxes = 0;
  std::vector<std::string> notes;
};

/// Every order-4 contact of the implicit robot against every obstacle piece, each listed once.
/// A straight piece needs a flat point of the robot (F = N = m = 0), excluded by subdivision
/// of the box (else one undecided entry). Budgets as find_curvature_contacts.
ImplicitCurvatureContactResult find_implicit_curvature_contacts(const ImplicitContactBuilder& builder,
                                                                const CurvatureContactOptions& options = {});

}  // namespace kc
