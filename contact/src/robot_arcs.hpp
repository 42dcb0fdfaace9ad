#pragma once
// Monotone arcs of an implicit robot and curved runs of an obstacle: the two hypotheses of the
// exclusion of proofs/rigid_two_contact.md, "Monotone robot arc, curved wall" (private to
// contact/). Every `certify_` / `curved_run` answer is one-sided: true is a proof (exact
// rationals, or outward-rounded intervals on exact Bernstein coefficients), false only means
// "not shown".
#include <array>
#include <cstddef>
#include <vector>

#include "kcontact/bezier/nurbs_curve.hpp"
#include "kcontact/contact/implicit_contact.hpp"
#include "kcontact/kernel/rational.hpp"

namespace kc::detail {

/// Proves, on arc.rect, that the zero set of the slice's F is one arc, the graph of a function of
/// coordinate arc.axis over the rectangle's whole range in that coordinate, whose signed
/// curvature (counter-clockwise around F < 0, so convex parts positive) is >= 0 at every point
/// when arc.convex, else in (-arc.bound, 0]. The proof: F has one strict sign on one long side of
/// the rectangle and the opposite sign on the other, and the rectangle is subdivided (at most
/// max_nodes boxes) until each box either has F != 0, or has F's derivative across the axis of
/// one strict sign (the same in every such box) and N >= 0 (convex), or N <= 0 and
/// bound^2 |grad F|^6 - N^2 > 0 (concave), with N = F_Y^2 F_XX - 2 F_X F_Y F_XY + F_X^2 F_YY
/// (curvature = N / |grad F|^3).
/// `used`, when given, grows by the number of boxes examined.
bool certify_robot_arc(const ImplicitRobotSlice& r, const RobotArc& arc, std::size_t max_nodes,
                       std::size_t* used = nullptr);

/// Monotone arcs of the slice's boundary. The boundary is traced in double (from sign changes of
/// F on a grid) and cut into maximal runs where the curvature keeps one sign (away from the
/// inflections) and the tangent stays within 65 degrees of one axis; a point whose tangent is
/// between 25 and 65 degrees from the axes lies in two runs, so neighbouring arcs overlap. Each
/// run's rectangle is then proved by certify_robot_arc (tried with a few margins, and bounds for
/// a concave run); a run that cannot be proved is left out. Only proved arcs are returned. The
/// search is bounded (32 traced components, 40,000 steps each way, 400,000 proof boxes in all):
/// past a bound arcs are left out, which only prunes less.
std::vector<RobotArc> find_robot_arcs(const ImplicitRobotSlice& r);

/// The part of one obstacle curve that runs from span sa of piece a to span sb of piece b, when
/// a == b (from the lower span's start to the higher one's end) or the pieces are consecutive
/// (cyclically when `wraps`), and the spans share no point. True when that part is proved to
/// turn left (toward the solid) monotonically by less than pi in all, with curvature >= k at every
/// point: curvature numerator > 0 and its square >= k^2 |tangent|^6 on every piece (bisected up
/// to a few times), a join turning left, and one exact direction N with N . tangent > 0 on the
/// whole part. k = 0 asks for curvature > 0 only.
bool curved_run(const std::vector<RationalBezierPiece>& pieces, bool wraps, int a, const std::array<Rational, 2>& sa, int b,
                const std::array<Rational, 2>& sb, const Rational& k);

}  // namespace kc::detail
