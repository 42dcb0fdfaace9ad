#pragma once
// The band sweep (RigidGraphOptions::band_sweep; proofs/rigid_two_contact.md 2g): the part of
// the diagonal band that the default cover leaves out, solved as a whole by the band system in blown-up
// coordinates (contact/band_system.hpp) instead of being traced from its margin vertices.
//
// The default cover (RigidTwoContactBuilder::diagonal_cover without obstacle cells) leaves out,
// of each piece tuple whose box meets the diagonal family, the pairs of robot cells at most one
// apart. Name the two contacts so that the second follows the first along the robot within
// 2 h; then the first lies in a cell c and the second in c or in the cell after it. One sweep
// tuple per cell c and per placement of the contacts: both on c's piece (u1 in c, u2 up to the
// end of the next cell when that cell is on the same piece), or, when c is its piece's last
// cell, straddling the knot into the next piece (u1 in c, u2 in the next piece's first cell);
// times each obstacle piece with the second obstacle contact on it or on a neighbouring piece,
// each rotation chart and both blow-ups (|lambda| <= ratio, |mu| <= 1 / ratio). Their domains
// are the left-out set, cut along the cover's own cell faces, so the certified arcs found in them
// end where the cover's arcs do and the graph stitches the two kinds like any other tuples; an
// arc reaching the face u2 - u1 = 0 ends at an order-4 contact, a proved boundary point.
#include <array>
#include <string>
#include <vector>

#include "kcontact/contact/band_system.hpp"
#include "kcontact/contact/rigid_two_contact.hpp"
#include "kcontact/kernel/rational.hpp"
#include "kcontact/solver/poly_system.hpp"

namespace kc {

struct SweepTuple {
  BandTuple band;          ///< the band system's tuple (width: a bound of u2 - u1 on the domain)
  TwoContactTuple pieces;  ///< the piece tuple of the two contacts (whole pieces): pruning, configurations
  Rational u1_lo, u1_hi;   ///< the first contact's cell
  Rational u2_hi;          ///< the end of the second contact's cell
  bool cut_u1 = false;     ///< straddling: u1 >= u1_lo is a side-condition (else the piece's own start)
  bool cut_u2 = false;     ///< u2 <= u2_hi is a side-condition (else the piece's own end)
  /// Blow-up 1 with both obstacle contacts on one piece: the sign of the obstacle's step b (and
  /// of mu, since u2 - u1 = mu b > 0); 0 where the band system's box has one sign already.
  int sign = 0;
};

/// Where the sweep cannot reach: a placement it does not express (the two contacts on either side
/// of the seam of a robot or a wrapping obstacle of one piece), with the reason. Placements whose
/// band system cannot be built are found when it is built (build_sweep_system throws).
struct SweepGap {
  std::string where;
};

/// The sweep tuples of every obstacle curve (before pruning), the cover's cell width `cell` in
/// robot parameter units; `gaps` receives the placements left out.
std::vector<SweepTuple> band_sweep_tuples(const RigidTwoContactBuilder& builder, const Rational& cell,
                                          std::vector<SweepGap>* gaps);

/// The band system of t on its cell, its s-domain narrowed to s (each polynomial re-expressed on
/// the narrowed box). Throws DomainError where the band system cannot be built (a knot where a
/// curve is not C^1 in its parametrisation).
PolySystem<Rational> build_sweep_system(const RigidTwoContactBuilder& builder, const SweepTuple& t,
                                        const std::array<Rational, 2>& s);

/// The point (u1, v1, u2, v2, s) of a sweep tuple's solution point x (band_to_contacts).
std::array<double, 5> sweep_contacts(const RigidTwoContactBuilder& builder, const SweepTuple& t, const std::vector<double>& x);

std::string to_string(const SweepTuple& t);

}  // namespace kc
