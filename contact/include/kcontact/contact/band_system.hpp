#pragma once
// The rigid 2-contact system inside the diagonal band, in blown-up coordinates (DESIGN.md
// section 3; proofs/rigid_two_contact.md, "2b. The band in blown-up coordinates").
//
// When both contacts use one robot piece and one obstacle piece, the 2-contact system in
// (u1, v1, u2, v2, s) contains the 2-dimensional family u1 = u2, v1 = v2, and near it no
// subdivision test passes. Here the second contact is written relative to the first:
//   blow-up 0 (along the robot):    u2 = u1 + a, v2 = v1 + lambda a   (unknowns u1 v1 a lambda s),
//   blow-up 1 (along the obstacle): v2 = v1 + b, u2 = u1 + mu b       (unknowns u1 v1 b mu s),
// and the equations are divided by the step exactly (divided differences):
//   - the chord, divided by the step (2 equations): the two chords' directions and lengths agree;
//   - H1 (times M1 > 0): the first tangency minus the chord condition, divided by the step.
//     At step 0 it is the curvature condition of two merging contacts;
//   - K = (M1 H1 + M2 H2) / step, H2 the same from the second contact (M1 = M2 and H2 = -H1 at
//     step 0). At step 0 it is the curvature-derivative condition.
// For a step != 0 the zero set is exactly the 2-contact curves with 0 < u2 - u1 < width (the
// proof's identities T_i = cross(chord / step, D'_i) - step H_i); at step 0 it is the order-4
// contacts, where the curves cross from one contact order to the other. So the certified curve
// solver sees one regular curve through each order-4 contact instead of the diagonal family.
// The two blow-ups together cover the band: |lambda| <= ratio in blow-up 0, |mu| <= 1 / ratio in
// blow-up 1 (where |lambda| >= ratio).
//
// Contacts that straddle a knot (the first contact in one piece, the second in the adjacent one)
// are written relative to the knot k: p1 = k - tau e, p2 = k + (1 - tau) e with tau in [0, 1]
// (e the curve's step: a on the robot, lambda a on the obstacle in blow-up 0), and the same
// exact divisions go through where the curve is C^2 at k (proofs 2b, "Straddling a knot"); where
// it is only C^1 the fourth equation is M2 H2 instead of K, and where it is not C^1 they throw
// DomainError. tau = 0 and tau = 1 are faces of the box: the contact at the
// knot, where the straddling system meets the one-piece systems of the two pieces.
//
// The graph uses it to certify band edges (graph/src/band_chain.cpp; proofs 2c).
#include <array>
#include <vector>

#include "kcontact/contact/implicit_contact.hpp"
#include "kcontact/contact/rigid_two_contact.hpp"
#include "kcontact/kernel/rational.hpp"
#include "kcontact/solver/poly_system.hpp"

namespace kc {

/// The unknowns. kBandU1 is tau when the robot's contacts straddle a knot, kBandV1 is sigma
/// when the obstacle's do (u1 = k - tau a, v1 = k' - sigma b; both in [0, 1]).
enum BandUnknown : int { kBandU1 = 0, kBandV1 = 1, kBandStep = 2, kBandRatio = 3, kBandS = 4 };

struct BandTuple {
  int robot_piece = 0;        ///< the first contact's robot piece
  ObstaclePieceRef obstacle;  ///< the first contact's obstacle piece
  /// The second contact's robot piece when it is not robot_piece: the next piece along the
  /// closed robot curve (u2 > u1, the contacts straddle the knot between them). -1: the same.
  int robot_piece_2 = -1;
  /// The second contact's obstacle piece (same curve) when it is not obstacle.piece: the
  /// preceding or the next piece (across the seam of a wrapping curve). -1: the same.
  int obstacle_piece_2 = -1;
  int chart = 0;    ///< rotation chart, 0 or 1 (rotation.hpp)
  int blow_up = 0;  ///< 0: along the robot (step a = u2 - u1); 1: along the obstacle (step b = v2 - v1)
  Rational width;   ///< the band: 0 < u2 - u1 < width (robot parameter units, > 0)
  Rational ratio;   ///< > 0: |lambda| <= ratio (blow-up 0), |mu| <= 1 / ratio (blow-up 1)
};

/// The band system of t: 4 equations (chord x, chord y, M1 H1, K) in (u1 or tau, v1 or sigma,
/// step, ratio unknown, s), side-conditions both contacts inside their pieces, 0 < u2 - u1 <
/// width, and the first contact's anti-parallel tangents. A straddling curve's step has one sign
/// (the ratio's or the step's box is cut at 0). `fourth` (optional) says which fourth equation
/// was built. Throws DomainError on a bad tuple (pieces out of range or not adjacent, a robot
/// piece_2 that does not follow robot_piece, width or ratio <= 0, a chart other than 0 / 1), at
/// a knot where the curve is not C^1 (the divided differences are not polynomials), or when
/// M1 H1 + M2 H2 vanishes identically (two congruent arcs: the band holds a 2-dimensional family).
/// The fourth equation. K = (M1 H1 + M2 H2) / step where the curves are C^2 across the pair
/// (always on one piece); M2 H2 itself where the contacts straddle a knot at which the curve is
/// C^1 but not C^2: there M1 H1 + M2 H2 is not divisible by the step. On the face step = 0 it
/// is tau (1 - tau) times the second derivatives' jump across the tangent (proofs 2b), so the
/// face holds isolated zeros where the curvature jumps; where it does not (a G^2 join with a
/// speed jump) a zero on that face is a segment in tau, which the solver reports as such.
/// Zero sets are the 2-contact curves for step != 0 in both forms.
enum class BandFourth { K, SecondTangency };

PolySystem<Rational> build_band_system(const RigidTwoContactBuilder& builder, const BandTuple& t,
                                       BandFourth* fourth = nullptr);

/// The implicit robot's band (proofs/rigid_two_contact.md 2d): both contacts on one obstacle
/// curve, ordered by v (v2 = v1 + e, e > 0), the robot points p1 = (X1, Y1) and
/// p2 = p1 + e R^-1 (D(v2) - D(v1)) / e. Unknowns (v1 or sigma, X1, Y1, e, s).
enum ImplicitBandUnknown : int { kIBandV1 = 0, kIBandX1 = 1, kIBandY1 = 2, kIBandStep = 3, kIBandS = 4 };

struct ImplicitBandTuple {
  ObstaclePieceRef obstacle;  ///< the first contact's piece
  /// The second contact's piece (same curve) when it is not obstacle.piece: the next piece (the
  /// contacts straddle the knot between them, v1 <= k <= v2). -1: the same.
  int obstacle_piece_2 = -1;
  int chart = 0;
  Rational width;  ///< the band: 0 < e < width (obstacle parameter units, > 0)
};

/// The implicit band system: with F of total degree d >= 2, Fh(P, den) = den^d F(P / den),
/// den = w V1 V2 and P2 = den p1 + e R~^T Q (Q the obstacle's chord divided difference):
///   F(p1) = 0;
///   Phi = (Fh(P2, den) - den^d F(p1)) / e = 0 (p2 on the robot, divided by the step);
///   N H1 = 0, the first tangency minus Phi, divided by the step (at e = 0 the curvature
///   condition of two merging contacts);
///   K = (N H2 - N H1) / e (H2 the same from the second contact; at e = 0 the curvature-derivative
///   condition), or N H2 itself straddling a knot where the curve is only C^1 (`fourth`);
/// with N = den^d V1 V2 > 0; side-conditions p2 in the robot box, v2 inside its piece, the first
/// contact's anti-parallel tangents. For e != 0 the zero set is exactly the 2-contact curves
/// (the identities are in proofs 2d). Throws DomainError on a bad tuple, a robot of degree < 2,
/// a knot where the curve is not C^1, or when N H2 - N H1 vanishes identically.
PolySystem<Rational> build_implicit_band_system(const ImplicitContactBuilder& builder, const ImplicitBandTuple& t,
                                                BandFourth* fourth = nullptr);

/// The point (u1, v1, u2, v2, s) of the 2-contact system (rigid_two_contact.hpp's unknowns, each
/// in its own piece's parameter: across the robot's seam u2 < u1) of a band point x.
std::array<double, 5> band_to_contacts(const RigidTwoContactBuilder& builder, const BandTuple& t,
                                       const std::vector<double>& x);
/// The band point of (u1, v1, u2, v2, s) (band_to_contacts' inverse; the ratio is NaN at step 0).
std::array<double, 5> contacts_to_band(const RigidTwoContactBuilder& builder, const BandTuple& t,
                                       const std::array<double, 5>& y);

}  // namespace kc
