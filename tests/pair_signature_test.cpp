// Pair signatures (ImplicitContactBuilder::pair_signatures_exclude; proofs/rigid_two_contact.md
// 3e): a tuple holding a 2-contact is never dropped, and the cells of implicit-blend-split,
// which hold none, all are.
#include <gtest/gtest.h>
#include <rapidcheck.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "kcontact/app/scene.hpp"
#include "kcontact/contact/implicit_contact.hpp"
#include "kcontact/contact/rigid_two_contact.hpp"
#include "kcontact/graph/rigid_graph.hpp"
#include "kcontact/kernel/error.hpp"
#include "test_curves.hpp"
#include "test_support.hpp"

namespace kc {
namespace {

using test_curves::q;
using test_curves::segment;

ImplicitRobotSlice blend_split_slice() {
  const Scene sc = read_scene(std::string(KCONTACT_SCENES) + "/implicit-blend-split.json");
  return implicit_slice_exact(sc.robot, Rational(1, 2));
}

/// A boundary point of the slice on the ray from the origin at angle a (bisection in double),
/// with the unit counter-clockwise tangent (-F_Y, F_X) / |grad F| there.
struct BoundaryPoint {
  std::array<double, 2> p, tangent;
  double curvature;
};
BoundaryPoint on_ray(const ImplicitRobotSlice& r, double a) {
  double lo = 0, hi = 3;  // F(0) < 0 for the robots below; F > 0 at distance 3
  for (int it = 0; it < 200; ++it) {
    const double m = (lo + hi) / 2;
    (r.value(m * std::cos(a), m * std::sin(a)) < 0 ? lo : hi) = m;
  }
  BoundaryPoint b;
  b.p = {lo * std::cos(a), lo * std::sin(a)};
  const auto j = r.jet(b.p[0], b.p[1]);
  const double n = std::hypot(j[1], j[2]);
  b.tangent = {-j[2] / n, j[1] / n};
  b.curvature = r.curvature(b.p[0], b.p[1]);
  return b;
}

TEST(PairSignatures, CellsHoldingAKnownTwoContactStayOpen) {
  // Two robot points q1, q2 with their tangents; a random rigid motion places them at p1, p2;
  // obstacle i is the segment through p_i along -R tau_i (the anti-parallel tangent), of
  // half-length 2, so the placement is a 2-contact with v = 1/2 on both segments (up to the
  // rounding of the segment's ends to doubles, which moves the contact by about 1e-16). Each
  // contact's span is a random cell of width 1/16 around v = 1/2. The robot is a random ellipse or
  // the peanut of implicit-blend-split (not convex). No such tuple may be proved empty.
  const ImplicitRobotSlice peanut = blend_split_slice();
  int dropped = 0;
  std::size_t quadruples = 0;
#ifdef KCONTACT_SANITIZED
  const int cases = 20;
#else
  const int cases = 120;
#endif
  test::check_property("pair signatures keep a known 2-contact", cases, [&] {
    const bool use_peanut = *rc::gen::inRange(0, 3) == 0;
    ImplicitRobotSlice robot = peanut;
    if (!use_peanut) {
      const Rational a(*rc::gen::inRange(3, 16), 10), b(*rc::gen::inRange(3, 16), 10);
      robot = test_curves::implicit_ellipse(a, b);
    }
    const double a1 = *rc::gen::inRange(0, 3600) * std::numbers::pi / 1800;
    const double a2 = a1 + *rc::gen::inRange(100, 3500) * std::numbers::pi / 1800;
    const BoundaryPoint b1 = on_ray(robot, a1), b2 = on_ray(robot, a2);
    RC_PRE(std::abs(b1.curvature) > 0.05 && std::abs(b2.curvature) > 0.05);  // away from inflections
    // Zeros of F outside the robot box are not the robot.
    for (const BoundaryPoint* b : {&b1, &b2})
      RC_PRE(b->p[0] > robot.box[0].to_double() + 0.01 && b->p[0] < robot.box[2].to_double() - 0.01 &&
             b->p[1] > robot.box[1].to_double() + 0.01 && b->p[1] < robot.box[3].to_double() - 0.01);
    const double th = *rc::gen::inRange(-1800, 1800) * std::numbers::pi / 1800;
    const double tx = *rc::gen::inRange(-300, 300) / 100.0, ty = *rc::gen::inRange(-300, 300) / 100.0;
    auto rotate = [&](const std::array<double, 2>& v) {
      return std::array<double, 2>{std::cos(th) * v[0] - std::sin(th) * v[1], std::sin(th) * v[0] + std::cos(th) * v[1]};
    };
    std::vector<NurbsCurve> obstacles;
    for (const BoundaryPoint* b : {&b1, &b2}) {
      const auto r = rotate(b->p), t = rotate(b->tangent);
      const std::array<double, 2> p{r[0] + tx, r[1] + ty};
      const std::array<double, 2> sigma{-t[0], -t[1]};
      obstacles.push_back(segment({Rational(p[0] - 2 * sigma[0]), Rational(p[1] - 2 * sigma[1])},
                                  {Rational(p[0] + 2 * sigma[0]), Rational(p[1] + 2 * sigma[1])}));
    }
    const ImplicitContactBuilder builder(robot, obstacles);
    auto cell = [&] {
      const int f = *rc::gen::inRange(16, 49);  // v = 1/2 at f / 64 of the cell
      const Rational lo = Rational(1, 2) - Rational(f, 1024);
      return std::vector<Rational>{lo, lo + Rational(1, 16)};
    };
    const ImplicitContactTuple t{{{0, 0}, {1, 0}}, *rc::gen::inRange(0, 2), {cell(), cell()}};
    std::size_t n = 0;
    const bool excluded = builder.pair_signatures_exclude(t, 200'000, &n);
    quadruples += n;
    if (excluded) ++dropped;
    RC_ASSERT(!excluded);
  });
  std::printf("%d cases, %zu quadruples examined\n", cases, quadruples);
  EXPECT_EQ(dropped, 0);
}

TEST(PairSignatures, ParametricCellsHoldingAKnownTwoContactStayOpen) {
  // The same construction for a parametric robot: the exact rational ellipse, or the robot of
  // irit-example-1 (cubic, not convex). Robot points at random parameters u1 != u2 of the closed
  // curve; each contact's robot span is a cell of width 1/32 of its piece around u_i, the
  // obstacles' spans their whole segment. No such tuple may be proved empty.
  const Scene irit = read_scene(std::string(KCONTACT_SCENES) + "/irit-example-1.json");
  const NurbsCurve irit_robot = robot_curve_at(irit.robot, Rational(0));
  int dropped = 0;
#ifdef KCONTACT_SANITIZED
  const int cases = 20;
#else
  const int cases = 120;
#endif
  test::check_property("pair signatures keep a known parametric 2-contact", cases, [&] {
    const NurbsCurve robot =
        *rc::gen::inRange(0, 2) == 0 ? irit_robot : test_curves::ellipse(Rational(*rc::gen::inRange(3, 16), 10), Rational(*rc::gen::inRange(3, 16), 10));
    const auto pieces = robot.bezier_pieces();
    const int k1 = *rc::gen::inRange(0, static_cast<int>(pieces.size()));
    const int k2 = *rc::gen::inRange(0, static_cast<int>(pieces.size()));
    auto pick = [&](int k) {  // u in the middle half of a cell of width 1/32 of piece k
      const RationalBezierPiece& pc = pieces[static_cast<std::size_t>(k)];
      const Rational w = (pc.u1 - pc.u0) / Rational(32);
      const Rational lo = pc.u0 + w * Rational(*rc::gen::inRange(0, 32));
      const Rational u = lo + w * Rational(*rc::gen::inRange(16, 49), 64);
      return std::pair<Rational, std::vector<Rational>>{u, {lo, lo + w}};
    };
    const auto [u1, span1] = pick(k1);
    const auto [u2, span2] = pick(k2);
    RC_PRE(k1 != k2 || span1 != span2);
    const double th = *rc::gen::inRange(-1800, 1800) * std::numbers::pi / 1800;
    const double tx = *rc::gen::inRange(-300, 300) / 100.0, ty = *rc::gen::inRange(-300, 300) / 100.0;
    std::vector<NurbsCurve> obstacles;
    for (const Rational* u : {&u1, &u2}) {
      const auto jet = robot.derivatives(u->to_double(), 1);
      const Vec2 q0 = jet[0], d = jet[1];
      const double n = std::hypot(d[0], d[1]);
      RC_PRE(n > 1e-6);
      const std::array<double, 2> p{std::cos(th) * q0[0] - std::sin(th) * q0[1] + tx, std::sin(th) * q0[0] + std::cos(th) * q0[1] + ty};
      const std::array<double, 2> sigma{-(std::cos(th) * d[0] - std::sin(th) * d[1]) / n, -(std::sin(th) * d[0] + std::cos(th) * d[1]) / n};
      obstacles.push_back(segment({Rational(p[0] - 2 * sigma[0]), Rational(p[1] - 2 * sigma[1])},
                                  {Rational(p[0] + 2 * sigma[0]), Rational(p[1] + 2 * sigma[1])}));
    }
    const RigidTwoContactBuilder builder(robot, obstacles);
    const TwoContactTuple t{k1, {0, 0}, k2, {1, 0}, *rc::gen::inRange(0, 2), span1, span2, {}, {}};
    const bool excluded = builder.pair_signatures_exclude(t, 200'000);
    if (excluded) ++dropped;
    RC_ASSERT(!excluded);
  });
  EXPECT_EQ(dropped, 0);
}

TEST(PairSignatures, TheSplittingBlendsCellsAreAllDropped) {
  // implicit-blend-split at t = 1/2 has no 2-contact (its offsets by the obstacles' radii have no
  // double point, and its diameter is below every gap between obstacles; README). Every cell of
  // the default diagonal cover must be dropped: before pair signatures these took 4,000 to 9,000
  // solver boxes each.
  const Scene sc = read_scene(std::string(KCONTACT_SCENES) + "/implicit-blend-split.json");
  const ImplicitContactBuilder b(blend_split_slice(), sc.obstacles);
  std::vector<ImplicitContactTuple> cells;
  for (const auto& t : b.candidate_pairs())
    if (t.chart == 0)
      for (auto& s : b.diagonal_cover(t, Rational(1, 32))) cells.push_back(s);
  ASSERT_GT(cells.size(), 100u);
  std::size_t dropped = 0, with_arcs = 0, tried = 0;
  for (std::size_t i = 0; i < cells.size(); ++i) {
#ifdef KCONTACT_SANITIZED
    if (i % 8 != 0) continue;  // about ten times slower under the sanitizers
#endif
    ++tried;
    bool by_arcs = false;
    const bool ex = b.pair_signatures_exclude(cells[i], 200'000, nullptr, &by_arcs);
    EXPECT_TRUE(ex) << to_string(cells[i]);
    dropped += ex;
    with_arcs += by_arcs;
  }
  std::printf("%zu of %zu cells dropped, %zu with a robot arc\n", dropped, tried, with_arcs);
  // The waist's near-osculation needs the arcs: some cells are closed only with them.
  EXPECT_GT(with_arcs, 0u);
}

TEST(PairSignatures, TheCellOfTheTwoLobesContactStaysOpen) {
  // The peanut rocking on a circle of radius 2, one contact per lobe (as
  // ImplicitContact.ExcludedArcsKeepTheTwoContactsOfTwoLobes, which solves this cell and finds the
  // curve): each contact on its own convex arc, so no arc closes it either.
  const NurbsCurve circle = test_curves::ellipse(q(2), q(2), q(0), q(-23, 10));
  const ImplicitContactBuilder b(blend_split_slice(), {circle});
  auto v_at = [&](double degrees) {  // piece 0 runs from 0 to 106 degrees
    return test_curves::parameter_at_angle(circle, {0, -2.3}, degrees, 0.8);
  };
  const Rational d(1, 32);
  const ImplicitContactTuple t{{{0, 0}, {0, 0}}, 0, {{v_at(76) - d, v_at(76) + d}, {v_at(96) - d, v_at(96) + d}}};
  EXPECT_FALSE(b.pair_signatures_exclude(t, 200'000));
  // The same with the contacts swapped (contact 1 on the right lobe).
  const ImplicitContactTuple u{{{0, 0}, {0, 0}}, 1, {t.v_spans[1], t.v_spans[0]}};
  EXPECT_FALSE(b.pair_signatures_exclude(u, 200'000));
  // A 3-contact tuple is refused.
  const ImplicitContactTuple three{{{0, 0}, {0, 0}, {0, 0}}, 0, {}};
  EXPECT_THROW(b.pair_signatures_exclude(three, 10), DomainError);
}

TEST(PairSignatures, TheSplittingBlendsGraphCompletesAtTheDefaultMargin) {
  // The whole graph at the default margin: every tuple dropped, no system solved, the same empty
  // graph as with --diagonal-margin 0.125 (which solves 148 cells and finds no curve).
  const Scene sc = read_scene(std::string(KCONTACT_SCENES) + "/implicit-blend-split.json");
  RigidGraphOptions o;
  o.t_star = 0.5;
  const RigidGraph g = build_rigid_graph(blend_split_slice(), sc.obstacles, o);
  EXPECT_EQ(g.status, "complete");
  EXPECT_TRUE(g.edges.empty());
  EXPECT_TRUE(g.vertices.empty());
  EXPECT_GT(g.stats.tuples_pruned_certified, 100u);
  EXPECT_EQ(g.stats.tuples_solved, 0u);
  bool noted = false;
  for (const auto& n : g.notes) noted = noted || n.find("pair signatures") != std::string::npos;
  EXPECT_TRUE(noted);
}

/// The same vertices (kinds, places) and edges (samples) to 1e-12.
void expect_same_graph(const RigidGraph& a, const RigidGraph& b) {
  EXPECT_EQ(a.status, b.status);
  ASSERT_EQ(a.vertices.size(), b.vertices.size());
  ASSERT_EQ(a.edges.size(), b.edges.size());
  for (std::size_t i = 0; i < a.vertices.size(); ++i) {
    EXPECT_EQ(a.vertices[i].kind, b.vertices[i].kind) << "vertex " << i;
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(a.vertices[i].at.q[static_cast<std::size_t>(c)], b.vertices[i].at.q[static_cast<std::size_t>(c)], 1e-12);
  }
  for (std::size_t i = 0; i < a.edges.size(); ++i) {
    EXPECT_EQ(a.edges[i].topology_certified, b.edges[i].topology_certified) << "edge " << i;
    EXPECT_EQ(a.edges[i].certified, b.edges[i].certified) << "edge " << i;
    ASSERT_EQ(a.edges[i].samples.size(), b.edges[i].samples.size()) << "edge " << i;
    for (std::size_t k = 0; k < a.edges[i].samples.size(); ++k)
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(a.edges[i].samples[k].q[static_cast<std::size_t>(c)], b.edges[i].samples[k].q[static_cast<std::size_t>(c)], 1e-12);
  }
}

TEST(PairSignatures, TheGoldenEllipseGraphIsTheSameWithoutThem) {
  // The demo scene (the parametric ellipse between two lines, closed-form curves) and an implicit
  // disc between two discs: pair signatures drop tuples and change nothing in the graph.
  const Scene sc = read_scene(std::string(KCONTACT_SCENES) + "/ellipse-between-lines.json");
  RigidGraphOptions on, off;
  off.pair_signatures = false;
  const NurbsCurve robot = robot_curve_at(sc.robot, Rational(0));
  const RigidGraph a = build_rigid_graph(robot, sc.obstacles, on), b = build_rigid_graph(robot, sc.obstacles, off);
  EXPECT_GT(a.stats.tuples_pruned_certified, b.stats.tuples_pruned_certified);
  EXPECT_FALSE(a.edges.empty());
  expect_same_graph(a, b);
#ifndef KCONTACT_SANITIZED
  // The implicit disc of radius 1/2 turning between two unit discs (two loops of pure rotation,
  // ImplicitGraph.ADiscTurningBetweenTwoDiscsIsProvedFree).
  on.tuple_time_limit_seconds = off.tuple_time_limit_seconds = 0;
  const ImplicitRobotSlice disc = test_curves::implicit_ellipse(q(1, 2), q(1, 2));
  const std::vector<NurbsCurve> discs = {test_curves::ellipse(q(1), q(1), q(-7, 5), q(0)), test_curves::ellipse(q(1), q(1), q(7, 5), q(0))};
  const RigidGraph c = build_rigid_graph(disc, discs, on), d = build_rigid_graph(disc, discs, off);
  EXPECT_GT(c.stats.tuples_pruned_certified, 0u);
  EXPECT_EQ(d.stats.tuples_pruned_certified, 0u);
  ASSERT_EQ(c.edges.size(), 2u);
  expect_same_graph(c, d);
#endif
}

}  // namespace
}  // namespace kc
