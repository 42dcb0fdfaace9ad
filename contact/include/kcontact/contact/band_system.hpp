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
// Built and tested (tests/band_system_test.cpp); the graph does not use it yet.
#include <array>
#include <vector>

#include "kcontact/contact/rigid_two_contact.hpp"
#include "kcontact/kernel/rational.hpp"
#include "kcontact/solver/poly_system.hpp"

namespace kc {

enum BandUnknown : int { kBandU1 = 0, kBandV1 = 1, kBandStep = 2, kBandRatio = 3, kBandS = 4 };

struct BandTuple {
  int robot_piece = 0;
  ObstaclePieceRef obstacle;
  int chart = 0;    ///< rotation chart, 0 or 1 (rotation.hpp)
  int blow_up = 0;  ///< 0: along the robot (step a = u2 - u1); 1: along the obstacle (step b = v2 - v1)
  Rational width;   ///< the band: 0 < u2 - u1 < width (robot parameter units, > 0)
  Rational ratio;   ///< > 0: |lambda| <= ratio (blow-up 0), |mu| <= 1 / ratio (blow-up 1)
};

/// The band system of t: 4 equations (chord x, chord y, M1 H1, K) in (u1, v1, step, ratio
/// unknown, s), side-conditions u2 and v2 inside their pieces, 0 < u2 - u1 < width, and the
/// first contact's anti-parallel tangents. Throws DomainError on a bad tuple (pieces out of
/// range, width or ratio <= 0, a chart other than 0 / 1) or when K vanishes identically (two
/// congruent arcs: the band holds a 2-dimensional family).
PolySystem<Rational> build_band_system(const RigidTwoContactBuilder& builder, const BandTuple& t);

/// The point (u1, v1, u2, v2, s) of the 2-contact system (rigid_two_contact.hpp's unknowns) of a
/// band point x = (u1, v1, step, ratio unknown, s).
std::array<double, 5> band_to_contacts(const BandTuple& t, const std::vector<double>& x);

}  // namespace kc
