#pragma once
// A band edge certified by the band system in blown-up coordinates (contact/band_system.hpp,
// proofs/rigid_two_contact.md 2b and 2c). The rigid graph calls it on each traced band edge
// (graph/src/diagonal_band.cpp).
//
// A trace from a diagonal-margin vertex to an order-4 contact (diagonal_band.cpp) passes through
// runs of constant piece placement: both contacts on one robot piece, or straddling a robot knot;
// likewise on the obstacle. Each run gets the band system of its placement on a box about the
// run (and its neighbours' points), the first run cut at the margin vertex's cover face by a
// side-condition, the last reaching the face step = 0. Each box must be solved completely with
// exactly one certified arc and two proved ends; consecutive arcs must meet at the knot between
// their runs and the chain must run from the margin vertex to the order-4 contact (ends matched
// like the graph's stitches, within 1e-7). Then the certified arcs are the band edge: one arc of
// 2-contact configurations, and no other solution of the band system in those boxes.
#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "kcontact/contact/curvature_contact.hpp"
#include "kcontact/contact/implicit_contact.hpp"
#include "kcontact/contact/rigid_two_contact.hpp"
#include "kcontact/kernel/rational.hpp"
#include "kcontact/solver/curve_solver.hpp"

namespace kc {

/// (u1, v1, u2, v2, theta): a configuration of two contacts on one obstacle curve (for an
/// implicit robot (v1, X1, Y1, v2, theta)).
using ContactPoint = std::array<double, 5>;

struct BandChain {
  std::vector<ContactPoint> points;  ///< the arcs' samples from the margin vertex to the order-4 contact
  std::size_t runs = 0;              ///< boxes (band systems) solved
  std::size_t boxes = 0;             ///< the solver's boxes, all runs
  double work = 0;                   ///< the solver's work units, all runs
  std::string why;                   ///< why not certified (points empty), else ""
  /// A chain that ends at a knot (no order-4 contact): the last band system's placement (robot
  /// pieces of contacts 1 and 2, obstacle pieces, chart); its end is the last point.
  std::array<int, 5> end_tuple{};
};

/// Certifies the trace `trace` (first point the margin vertex, contacts in the trace's order;
/// robot parameters in its domain, obstacle parameters in the curve's) of obstacle curve
/// `obstacle` ending at the certified order-4 contact `order4`, or, when order4 is null, at a
/// point where both contacts merge at a knot they straddle (a C^1 join where the curvature
/// jumps: proofs 2b; the trace's last point must straddle a knot, and the last arc must end on
/// the face u2 - u1 = 0, a proved boundary point of that box: the chain's last point). `cell` is the diagonal
/// cover's cell width (the margin vertex lies on a cell boundary: of the robot's cells, or, with
/// `obstacle_cells` (RigidGraphOptions::obstacle_cells), of the obstacle's, whose width is the
/// same fraction of the obstacle's domain as `cell` of the robot's; the first box is cut at that
/// face); `so` bounds each run's solve.
BandChain certify_band_trace(const RigidTwoContactBuilder& builder, int obstacle, const std::vector<ContactPoint>& trace,
                             const CurvatureContact* order4, const Rational& cell, const CurveSolverOptions& so,
                             bool obstacle_cells = false);

/// The same for an implicit robot (build_implicit_band_system): trace points (v1, X1, Y1, v2,
/// theta), the robot point of contact 1 in the robot's frame, with v2 > v1 (modulo the period
/// of a wrapping curve: the first contact is the one with the smaller obstacle parameter);
/// `cell_fraction` the diagonal cover's (cells of width <= cell_fraction times the obstacle's
/// domain). The chain's points have the same layout.
BandChain certify_implicit_band_trace(const ImplicitContactBuilder& builder, int obstacle,
                                      const std::vector<ContactPoint>& trace, const ImplicitCurvatureContact* order4,
                                      const Rational& cell_fraction, const CurveSolverOptions& so);

/// A trace from a diagonal-margin vertex to another one (contacts in the trace's order, on
/// obstacle curve `obstacle`) that runs through the gap of the diagonal cover: pairs of robot
/// cells at most one cell apart with obstacle pieces at most one apart (with `obstacle_cells`,
/// obstacle cells at most one apart, as certify_band_trace's), which the cover leaves out, where
/// the two contacts stay apart on the obstacle. The points between the ends are cut into runs
/// of one rotation chart, one robot cell pair and one obstacle cell pair (at most 64 runs, no
/// box met twice), with points interpolated between consecutive points in different boxes to
/// name the boxes of the gap that the curve may pass between them; each run's box is its cells with the obstacle parameters' ranges over the
/// run and the points on either side of it, padded by a quarter of the gap between them and
/// kept apart (TwoContactTuple::v1_span, v2_span), so that it does not meet the diagonal family. The
/// ordinary 2-contact system is solved there (`so`), and must be solved completely, with one
/// certified arc from the previous box's end (the trace's first point for the first box) and
/// both ends proved; the last one ends at the trace's last point (points matched like the
/// graph's stitches, within 1e-7). The arcs' samples are the chain's points (runs = boxes); the
/// boxes' other arcs are not used (they are curves the cover left out). `cell` as for
/// certify_band_trace.
BandChain certify_gap_trace(const RigidTwoContactBuilder& builder, int obstacle, const std::vector<ContactPoint>& trace,
                            const Rational& cell, const CurveSolverOptions& so, bool obstacle_cells = false);

}  // namespace kc
