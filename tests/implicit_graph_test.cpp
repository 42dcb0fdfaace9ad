// The implicit robot's contact systems (contact/implicit_contact.hpp) and its rigid 2-contact
// graph (graph/rigid_graph.hpp) on scenes with a closed-form answer.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "kcontact/app/scene.hpp"
#include "kcontact/contact/implicit_contact.hpp"
#include "kcontact/graph/rigid_graph.hpp"
#include "kcontact/kernel/error.hpp"
#include "kcontact/solver/curve_solver.hpp"
#include "test_curves.hpp"

namespace kc {
namespace {

using test_curves::ellipse;
using test_curves::q;
using test_curves::segment;

using test_curves::implicit_ellipse;


/// y = lo (solid below, running right to left) and y = hi (solid above), x in [-L, L].
std::vector<NurbsCurve> lines(const Rational& lo, const Rational& hi, const Rational& L) {
  return {segment({L, lo}, {-L, lo}), segment({-L, hi}, {L, hi})};
}

TEST(ImplicitContact, SystemVanishesAtAnExactTwoContact) {
  // The ellipse (a, b) = (2, 1) at theta = 0 (s = 0) with its centre at (1, -1/2) touches
  // y = -3/2 at the robot point (0, -1) and y = 1/2 at (0, 1): on line 0 (x from 10 to -10)
  // v1 = 9/20, on line 1 (x from -10 to 10) v2 = 11/20.
  const ImplicitContactBuilder b(implicit_ellipse(q(2), q(1)), lines(q(-3, 2), q(1, 2), q(10)));
  const ImplicitContactTuple t{{{0, 0}, {1, 0}}, 0, {}};
  const auto sys = b.build(t);
  ASSERT_EQ(sys.num_unknowns(), 5);
  ASSERT_EQ(sys.equations.size(), 4u);
  const std::vector<Rational> x = {q(9, 20), q(0), q(-1), q(11, 20), q(0)};
  for (std::size_t i = 0; i < sys.equations.size(); ++i) EXPECT_TRUE(sys.equations[i].evaluate(x).is_zero()) << "equation " << i;
  for (std::size_t i = 0; i < sys.conditions.size(); ++i) {
    const Rational c = sys.conditions[i].poly.evaluate(x);
    EXPECT_EQ(c.sign(), sys.conditions[i].sign) << "condition " << i;
  }
  // The same point moved off the contact: G_2 no longer vanishes.
  const std::vector<Rational> off = {q(9, 20), q(0), q(-1), q(12, 20), q(1, 10)};
  EXPECT_FALSE(sys.equations[1].evaluate(off).is_zero());
  const RigidConfiguration c = b.configuration(t, {9.0 / 20, 0, -1, 11.0 / 20, 0});
  EXPECT_NEAR(c.x, 1, 1e-15);
  EXPECT_NEAR(c.y, -0.5, 1e-15);
  EXPECT_NEAR(c.theta, 0, 1e-15);
}

TEST(ImplicitContact, FarPiecesArePrunedAndDiagonalIsCovered) {
  // Lines 30 apart: no pair of different lines survives (the robot spans at most 2 r < 6); the
  // ellipse is strictly convex, so neither does a pair on one line.
  const ImplicitContactBuilder b(implicit_ellipse(q(2), q(1)), lines(q(-15), q(15), q(10)));
  ImplicitContactBuilder::PruneStats ps;
  const auto pairs = b.candidate_pairs(&ps);
  EXPECT_EQ(ps.total, 6u);  // {0,0}, {0,1}, {1,1} x 2 charts
  EXPECT_EQ(ps.pruned_distance, 2u);
  EXPECT_EQ(ps.pruned_convex, 4u);
  EXPECT_TRUE(pairs.empty());
  EXPECT_TRUE(b.robot_strictly_convex());
  EXPECT_TRUE(b.on_one_line({0, 0}, {0, 0}));
  EXPECT_FALSE(b.on_one_line({0, 0}, {1, 0}));  // parallel, not the same line
  // The pruned same-line tuples are still valid systems, covered away from the diagonal.
  for (int chart = 0; chart < 2; ++chart)
    for (int k = 0; k < 2; ++k) {
      const ImplicitContactTuple t{{{k, 0}, {k, 0}}, chart, {}};
      EXPECT_TRUE(b.touches_diagonal(t));
      EXPECT_THROW(b.build(t), DomainError);
      const auto cover = b.diagonal_cover(t, q(1, 8));
      ASSERT_FALSE(cover.empty());
      for (const auto& s : cover) {
        ASSERT_EQ(s.v_spans.size(), 2u);
        // Cells of width 1/8: the spans are at least one cell apart (no sub-box meets v1 = v2).
        EXPECT_TRUE(s.v_spans[1][0] - s.v_spans[0][1] >= q(1, 8)) << to_string(s);
        EXPECT_FALSE(b.touches_diagonal(s));
        EXPECT_EQ(b.build(s).num_unknowns(), 5);
      }
    }
}

/// (X^2 - 1)^2 + Y^2 - 1/2 < 0: a peanut whose two lobes have a common tangent line (Y = +-1/sqrt(2)
/// at X = +-1), so it can rest on one line at two points.
ImplicitRobotSlice implicit_peanut() {
  ImplicitRobotSlice r;
  r.terms = {{4, 0, q(1)}, {2, 0, q(-2)}, {0, 2, q(1)}, {0, 0, q(1, 2)}};
  r.box = {q(-2), q(-1), q(2), q(1)};
  return r;
}

TEST(ImplicitContact, OnlyAStrictlyConvexRobotOnAStraightPieceIsPruned) {
  // Not convex (F_XX = 12 X^2 - 4 < 0 near X = 0): the same-line pairs are solved.
  const ImplicitContactBuilder peanut(implicit_peanut(), lines(q(-2), q(2), q(10)));
  EXPECT_FALSE(peanut.robot_strictly_convex());
  ImplicitContactBuilder::PruneStats ps;
  const auto pairs = peanut.candidate_pairs(&ps);
  EXPECT_EQ(ps.pruned_convex, 0u);
  std::size_t same_line = 0;
  for (const auto& t : pairs) same_line += t.obstacles[0].curve == t.obstacles[1].curve;
  EXPECT_EQ(same_line, 4u);
  // A quadratic piece on the x axis whose middle point overshoots its end: straight, but its
  // tangent reverses (so tangency at a point says nothing): not a line piece. One nudged off the
  // line by 2^-60 is not straight.
  const std::vector<Rational> knots = {q(0), q(0), q(0), q(1), q(1), q(1)};
  const NurbsCurve reverses(2, knots, {{q(0), q(0)}, {q(3), q(0)}, {q(1), q(0)}});
  const NurbsCurve bent(2, knots, {{q(0), q(0)}, {q(1, 2), Rational(1) / Rational(1L << 60)}, {q(1), q(0)}});
  const NurbsCurve straight(2, knots, {{q(2), q(0)}, {q(5, 2), q(0)}, {q(4), q(0)}});
  const ImplicitContactBuilder b(implicit_ellipse(q(2), q(1)), {reverses, bent, straight});
  EXPECT_FALSE(b.on_one_line({0, 0}, {2, 0}));
  EXPECT_FALSE(b.on_one_line({1, 0}, {2, 0}));
  EXPECT_TRUE(b.on_one_line({2, 0}, {2, 0}));
}

TEST(ImplicitContact, AStrictlyConvexRobotOnAConvexWallIsPruned) {
  // A round blob (counter-clockwise, solid inside) and a room wall (clockwise, solid outside):
  // two contacts on the blob are impossible for a strictly convex robot, on the room they are not.
  const std::vector<NurbsCurve> walls = {ellipse(q(1), q(1), q(6), q(0)), ellipse(q(8), q(6), q(0), q(0), false)};
  const ImplicitContactBuilder b(implicit_ellipse(q(2), q(1)), walls);
  ASSERT_TRUE(b.robot_strictly_convex());
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      EXPECT_TRUE(b.on_convex_wall({0, i}, {0, j})) << i << " " << j;
      EXPECT_FALSE(b.on_convex_wall({1, i}, {1, j})) << i << " " << j;
    }
  EXPECT_FALSE(b.on_convex_wall({0, 0}, {1, 0}));
  ImplicitContactBuilder::PruneStats ps;
  const auto pairs = b.candidate_pairs(&ps);
  EXPECT_EQ(ps.pruned_convex, 2u * 10);  // the blob's 10 unordered piece pairs, 2 charts
  std::size_t room = 0;
  for (const auto& t : pairs) {
    EXPECT_FALSE(t.obstacles[0].curve == 0 && t.obstacles[1].curve == 0) << to_string(t);
    room += t.obstacles[0].curve == 1 && t.obstacles[1].curve == 1;
  }
  EXPECT_GT(room, 0u);
  // The peanut is not convex: nothing is pruned.
  ImplicitContactBuilder::PruneStats none;
  ImplicitContactBuilder(implicit_peanut(), walls).candidate_pairs(&none);
  EXPECT_EQ(none.pruned_convex, 0u);
}

#ifndef KCONTACT_SANITIZED
TEST(ImplicitContact, APrunedSameLineTupleHasNoSolution) {
  // What the pruning claims, checked by the certified curve solver on cells of the cover of the
  // ellipse on one line (contacts at least one cell apart): nothing at all.
  const ImplicitContactBuilder b(implicit_ellipse(q(2), q(1)), lines(q(-3, 2), q(3, 2), q(4)));
  CurveSolverOptions o;
  o.max_boxes = 20000;
  for (int chart = 0; chart < 2; ++chart) {
    const auto cover = b.diagonal_cover({{{0, 0}, {0, 0}}, chart, {}}, q(1, 4));
    ASSERT_FALSE(cover.empty());
    for (const auto& s : cover) {
      const CurveSolveResult r = solve_curve(b.build(s).cast<Interval>(), o);
      EXPECT_EQ(r.status, CurveStatus::Complete) << to_string(s);
      EXPECT_TRUE(r.vertices.empty() && r.edges.empty()) << to_string(s);
    }
  }
}
#endif

#ifndef KCONTACT_SANITIZED
TEST(ImplicitContact, APrunedConvexWallPairHasNoSolution) {
  // The pruning's claim checked by the certified curve solver: the ellipse against opposite
  // quarters of a round blob of radius 1 (a pair that does not meet the diagonal). One pair and
  // chart: each solve takes several seconds.
  const ImplicitContactBuilder b(implicit_ellipse(q(2), q(1)), {ellipse(q(1), q(1), q(4), q(0))});
  CurveSolverOptions o;
  o.max_boxes = 20000;
  for (const auto& [p1, p2] : {std::pair{0, 2}})
    for (int chart = 0; chart < 1; ++chart) {
      const ImplicitContactTuple t{{{0, p1}, {0, p2}}, chart, {}};
      ASSERT_TRUE(b.on_convex_wall(t.obstacles[0], t.obstacles[1]));
      const CurveSolveResult r = solve_curve(b.build(t).cast<Interval>(), o);
      EXPECT_EQ(r.status, CurveStatus::Complete) << to_string(t);
      EXPECT_TRUE(r.vertices.empty() && r.edges.empty()) << to_string(t);
    }
}
#endif

/// The boundary point of the slice on the line `axis` = a inside the arc's rectangle (bisection
/// across it, in double), or NaN when F has no sign change there.
std::array<double, 2> arc_point(const ImplicitRobotSlice& r, const RobotArc& arc, double a) {
  const int ax = arc.axis, cx = 1 - ax;
  double lo = arc.rect[static_cast<std::size_t>(cx)].to_double(), hi = arc.rect[static_cast<std::size_t>(cx) + 2].to_double();
  auto point = [&](double c) {
    std::array<double, 2> p{};
    p[static_cast<std::size_t>(ax)] = a;
    p[static_cast<std::size_t>(cx)] = c;
    return p;
  };
  auto value = [&](double c) {
    const auto p = point(c);
    return r.value(p[0], p[1]);
  };
  const bool neg = value(lo) < 0;
  if ((value(hi) < 0) == neg) return {NAN, NAN};
  for (int it = 0; it < 80; ++it) {
    const double m = (lo + hi) / 2;
    ((value(m) < 0) == neg ? lo : hi) = m;
  }
  return point(lo);
}

TEST(ImplicitContact, TheSplittingBlendsWaistIsProvedConcaveWithItsCurvatureBound) {
  // The shipped implicit-blend-split at t = 1/2: a peanut whose waist, at (0, +-0.2291), bends
  // away from the solid with curvature -1.9965 (in double), nearly that of the obstacles' circles
  // of radius 1/2 (curvature 2). The builder must find and prove both waist arcs, each with a
  // bound under 2, and every point of an arc must satisfy the proved claim (checked in double).
  const Scene sc = read_scene(std::string(KCONTACT_SCENES) + "/implicit-blend-split.json");
  const ImplicitRobotSlice slice = implicit_slice_exact(sc.robot, Rational(1, 2));
  const ImplicitContactBuilder b(slice, sc.obstacles);
  const auto& arcs = b.robot_arcs();
  ASSERT_FALSE(arcs.empty());
  int waists = 0;
  for (const RobotArc& arc : arcs) {
    SCOPED_TRACE("arc [" + format_rational(arc.rect[0]) + ", " + format_rational(arc.rect[2]) + "] x [" +
                 format_rational(arc.rect[1]) + ", " + format_rational(arc.rect[3]) + "], bound " + format_rational(arc.bound));
    const double bound = arc.bound.to_double();
    const double a0 = arc.rect[static_cast<std::size_t>(arc.axis)].to_double();
    const double a1 = arc.rect[static_cast<std::size_t>(arc.axis) + 2].to_double();
    for (int i = 0; i <= 200; ++i) {
      const auto p = arc_point(slice, arc, a0 + (a1 - a0) * i / 200);
      ASSERT_TRUE(std::isfinite(p[0])) << "no boundary point at step " << i;
      const double k = slice.curvature(p[0], p[1]);
      if (arc.convex) {
        EXPECT_GE(k, -1e-9) << p[0] << ", " << p[1];
      } else {
        EXPECT_LE(k, 1e-9) << p[0] << ", " << p[1];
        EXPECT_LT(-k, bound) << p[0] << ", " << p[1];
      }
    }
    for (double y : {0.2291, -0.2291})
      if (!arc.convex && arc.axis == 0 && arc.rect[0].to_double() < -0.1 && arc.rect[2].to_double() > 0.1 &&
          arc.rect[1].to_double() < y && arc.rect[3].to_double() > y) {
        ++waists;
        EXPECT_LT(bound, 2.0);
      }
  }
  EXPECT_EQ(waists, 2);
}

#ifndef KCONTACT_SANITIZED
TEST(ImplicitContact, ExcludedArcsKeepTheTwoContactsOfTwoLobes) {
  // The peanut of implicit-blend-split (t = 1/2) rocking on top of a circle of radius 2: its two
  // lobes touch the circle near 76 and 96 degrees when it leans a little, each contact on its own convex arc. The
  // exclusion regions (both contacts on one proved arc) must leave that 2-contact curve whole:
  // the same edges with and without them, and at least one edge.
  const Scene sc = read_scene(std::string(KCONTACT_SCENES) + "/implicit-blend-split.json");
  const NurbsCurve circle = ellipse(q(2), q(2), q(0), q(-23, 10));
  const ImplicitContactBuilder b(implicit_slice_exact(sc.robot, Rational(1, 2)), {circle});
  auto v_at = [&](double degrees) {  // piece 0 runs from 0 to 106 degrees
    return test_curves::parameter_at_angle(circle, {0, -2.3}, degrees, 0.8);
  };
  const Rational d(1, 32);
  const ImplicitContactTuple t{{{0, 0}, {0, 0}}, 0, {{v_at(76) - d, v_at(76) + d}, {v_at(96) - d, v_at(96) + d}}};
  ASSERT_FALSE(b.excluded_robot_arcs(t).empty()) << to_string(t);
  PolySystem<Rational> sys = b.build(t);
  ASSERT_EQ(sys.exclusions.size(), b.excluded_robot_arcs(t).size());
  CurveSolverOptions so = RigidGraphOptions::default_solver_options();
  so.max_boxes = 20000;
  const CurveSolveResult with = solve_curve(sys.cast<Interval>(), so);
  sys.exclusions.clear();
  const CurveSolveResult without = solve_curve(sys.cast<Interval>(), so);
  EXPECT_EQ(with.status, CurveStatus::Complete);
  EXPECT_EQ(without.status, CurveStatus::Complete);
  ASSERT_FALSE(with.edges.empty());
  ASSERT_EQ(with.edges.size(), without.edges.size());
  EXPECT_EQ(with.vertices.size(), without.vertices.size());
  EXPECT_NEAR(with.stats.length, without.stats.length, 1e-9 * (1 + without.stats.length));
  EXPECT_EQ(without.stats.excluded_region, 0u);
}
#endif

TEST(ImplicitContact, BadInputIsRefused) {
  ImplicitRobotSlice constant;
  constant.terms = {{0, 0, q(1)}};
  constant.box = {q(-1), q(-1), q(1), q(1)};
  EXPECT_THROW(ImplicitContactBuilder(constant, lines(q(-1), q(1), q(2))), DomainError);
  ImplicitRobotSlice empty_box = implicit_ellipse(q(1), q(1));
  empty_box.box = {q(1), q(-1), q(1), q(1)};
  EXPECT_THROW(ImplicitContactBuilder(empty_box, lines(q(-1), q(1), q(2))), DomainError);
  const ImplicitContactBuilder b(implicit_ellipse(q(2), q(1)), lines(q(-3, 2), q(3, 2), q(4)));
  EXPECT_THROW(b.build({{{0, 0}, {1, 5}}, 0, {}}), DomainError);
  EXPECT_THROW(b.build({{{0, 0}, {1, 0}}, 2, {}}), DomainError);
}

#ifndef KCONTACT_SANITIZED
TEST(ImplicitGraph, EllipseBetweenLinesMatchesTheClosedForm) {
  // (X/2)^2 + Y^2 < 1 between y = -3/2 and y = 3/2 (d = 3): the 2-contact curves are the lines
  // 4 (a^2 sin^2 theta + b^2 cos^2 theta) = d^2, i.e. sin^2 theta = 5/12, y = 0, x free until a
  // contact reaches a segment end. As the parametric golden case, with the implicit robot.
  RigidGraphOptions o;
  o.tuple_max_boxes = 400'000;  // the box cap alone (no work cap): deterministic
  o.tuple_max_work = 0;
  const RigidGraph g = build_rigid_graph(implicit_ellipse(q(2), q(1)), lines(q(-3, 2), q(3, 2), q(4)), o);
  EXPECT_EQ(g.status, "complete");
  EXPECT_TRUE(g.implicit_robot);
  EXPECT_EQ(g.stats.unknown_names[1], "X1");
  // Tuples pruned and cut by the cover: a positive fraction of the domain below 1 is examined.
  EXPECT_GT(g.stats.examined_domain[0], 0.0);
  EXPECT_LT(g.stats.examined_domain[0], 1.0);
  ASSERT_EQ(g.edges.size(), 4u);
  const double th = std::asin(std::sqrt(5.0 / 12.0));
  const double thetas[4] = {th, -th, std::numbers::pi - th, -(std::numbers::pi - th)};
  std::vector<int> seen(4, 0);
  for (const auto& e : g.edges) {
    EXPECT_TRUE(e.topology_certified);
    ASSERT_GE(e.samples.size(), 2u);
    int which = -1;
    for (int k = 0; k < 4; ++k)
      if (std::abs(std::remainder(e.samples.front().q[2] - thetas[k], 2 * std::numbers::pi)) < 1e-6) which = k;
    ASSERT_GE(which, 0) << "theta " << e.samples.front().q[2];
    ++seen[static_cast<std::size_t>(which)];
    double xmin = 1e9, xmax = -1e9;
    for (const auto& s : e.samples) {
      EXPECT_NEAR(std::remainder(s.q[2] - thetas[which], 2 * std::numbers::pi), 0, 1e-10);
      EXPECT_NEAR(s.q[1], 0, 1e-10);
      xmin = std::min(xmin, s.q[0]);
      xmax = std::max(xmax, s.q[0]);
      ASSERT_EQ(s.contacts.size(), 2u);
      ASSERT_EQ(s.robot_points.size(), 2u);
      const double c = std::cos(s.q[2]), sn = std::sin(s.q[2]);
      for (int k = 0; k < 2; ++k) {
        const auto& p = s.robot_points[static_cast<std::size_t>(k)];
        EXPECT_NEAR(p[0] * p[0] / 4 + p[1] * p[1], 1, 1e-10);  // on the robot
        const double wy = sn * p[0] + c * p[1] + s.q[1];
        EXPECT_NEAR(wy, k == 0 ? -1.5 : 1.5, 1e-10);            // on the line
      }
    }
    EXPECT_GT(xmax - xmin, 2.0);  // x is free over most of the segments
    for (int end : {e.from, e.to}) EXPECT_EQ(g.vertices[static_cast<std::size_t>(end)].kind, GraphVertexKind::ObstacleEnd);
  }
  for (int k = 0; k < 4; ++k) EXPECT_EQ(seen[static_cast<std::size_t>(k)], 1) << "theta " << thetas[k];
  // The certified placement check (check_implicit_placement) at the edges' samples: contact-only.
  for (const auto& e : g.edges) {
    ASSERT_FALSE(e.placement.empty()) << "edge " << e.id;
    EXPECT_NE(e.free_status, "collision") << "edge " << e.id;
    for (const auto& c : e.placement)
      EXPECT_EQ(c.status, "contact") << "edge " << e.id << " sample " << c.sample << ": " << c.reason;
  }
  EXPECT_GE(g.stats.placement_checks, 2 * g.edges.size());
  EXPECT_EQ(g.stats.placement_collisions, 0u);
  // The free status proved along every edge (Krawczyk tubes of the implicit system and the swept
  // implicit placement check).
  for (const auto& e : g.edges) {
    EXPECT_EQ(e.free_status, "certified") << "edge " << e.id << ": " << e.reason;
    EXPECT_TRUE(e.certified);
  }
  EXPECT_EQ(g.stats.edges_free_certified, g.edges.size());
  EXPECT_GT(g.stats.edge_segments_proved, 0u);
}

TEST(ImplicitGraph, ADiscTurningBetweenTwoDiscsIsProvedFree) {
  // The implicit disc of radius 1/2 touching the discs of radius 1 about (-7/5, 0) and (7/5, 0):
  // its centre is at distance 3/2 from both, (0, +-sqrt(9/4 - 49/25)), and it may turn freely
  // there. Two loops of pure rotation (the contacts stay put, the robot points turn): the tubes
  // follow the robot point X1 Y1 or s, never the obstacle parameters, and both loops are proved
  // free.
  RigidGraphOptions o;
  o.tuple_time_limit_seconds = 0;
  const RigidGraph g = build_rigid_graph(implicit_ellipse(q(1, 2), q(1, 2)), {ellipse(q(1), q(1), q(-7, 5), q(0)), ellipse(q(1), q(1), q(7, 5), q(0))}, o);
  ASSERT_EQ(g.edges.size(), 2u) << g.status;
  const double yc = std::sqrt(9.0 / 4 - 49.0 / 25);
  for (const auto& e : g.edges) {
    EXPECT_TRUE(e.closed);
    for (const auto& s : e.samples) {
      EXPECT_NEAR(s.q[0], 0, 1e-10);
      EXPECT_NEAR(std::abs(s.q[1]), yc, 1e-10);
    }
    EXPECT_EQ(e.free_status, "certified") << "edge " << e.id << ": " << e.reason;
  }
}

TEST(ImplicitGraph, ADiscTouchingAWallAndABlobTurnsOnOneWholeCertifiedLoop) {
  // The shipped implicit-volume-room at t = 0: the robot is the disc X^2 + Y^2 < 1/4, touching
  // the elliptic wall (obstacle 0, piece 2) and a blob (obstacle 1, piece 2). Its 2-contacts
  // there are pure rotations: v1 and v2 stay put while the robot point (X1, Y1) turns round the
  // circle. Each chart must be solved into certified arcs from s = -1 to s = 1, with no box left
  // unresolved. The face solves' point boxes used to stay wide in v1, v2 and s (X1 or Y1 was at
  // rounding width, which stopped the tightening), straddled every later plane near them, and
  // left unresolved boxes and a broken loop on this tuple.
  const Scene sc = read_scene(std::string(KCONTACT_SCENES) + "/implicit-volume-room.json");
  const ImplicitContactBuilder b(implicit_slice_exact(sc.robot, Rational(0)), sc.obstacles);
  for (int chart = 0; chart < 2; ++chart) {
    SCOPED_TRACE("chart " + std::to_string(chart));
    const ImplicitContactTuple t{{{0, 2}, {1, 2}}, chart, {}};
    CurveSolverOptions so = RigidGraphOptions::default_solver_options();
    so.max_boxes = 60'000;
    const CurveSolveResult r = solve_curve(b.build(t).cast<Interval>(), so);
    ASSERT_EQ(r.status, CurveStatus::Complete);
    ASSERT_FALSE(r.edges.empty());
    for (const auto& v : r.vertices)
      EXPECT_TRUE(v.kind == CurveVertexKind::DomainBoundary) << to_string(v.kind) << ": " << v.reason;
    double s_lo = 1, s_hi = -1, v1 = r.edges[0].samples[0][0], v2 = r.edges[0].samples[0][3];
    for (const auto& e : r.edges) {
      EXPECT_TRUE(e.certified) << e.reason;
      for (const auto& x : e.samples) {
        EXPECT_NEAR(x[0], v1, 1e-9);
        EXPECT_NEAR(x[3], v2, 1e-9);
        EXPECT_NEAR(x[1] * x[1] + x[2] * x[2], 0.25, 1e-9);
        s_lo = std::min(s_lo, x[4]);
        s_hi = std::max(s_hi, x[4]);
      }
    }
    EXPECT_EQ(s_lo, -1);
    EXPECT_EQ(s_hi, 1);
  }
}

TEST(ImplicitGraph, EdgesEndingAtThreeContactsAreProvedFree) {
  // The ellipse (X/2)^2 + Y^2 < 1 between y = -3/2 and y = 3/2 (x in [-3/2, 9/2]) with a bump
  // on the lower wall (a parabolic arc up to y = -1 at x = 3): the tilted 2-contact lines run
  // into the bump at 3-contacts (both walls and the bump), and the curves touching a wall and the
  // bump join there. The free status of an edge ending at a 3-contact is proved with the third
  // contact's neighbourhood on the last segment and exactly one root of the implicit 3-contact
  // system (6 x 6) in its tube, the vertex's.
  RigidGraphOptions o;
  o.tuple_max_boxes = 400'000;  // the box cap alone (no work cap): deterministic
  o.tuple_max_work = 0;
  const std::vector<NurbsCurve> obstacles = {
      segment({q(9, 2), q(-3, 2)}, {q(-3, 2), q(-3, 2)}), segment({q(-3, 2), q(3, 2)}, {q(9, 2), q(3, 2)}),
      NurbsCurve(2, {q(0), q(0), q(0), q(1), q(1), q(1)}, {{q(7, 2), q(-3, 2)}, {q(3), q(-1, 2)}, {q(5, 2), q(-3, 2)}}, {},
                 false)};
  const ImplicitRobotSlice robot = implicit_ellipse(q(2), q(1));
  const RigidGraph g = build_rigid_graph(robot, obstacles, o);
  ASSERT_EQ(g.status, "complete");
  std::size_t threes = 0, ending = 0;
  for (const auto& v : g.vertices) {
    if (v.kind != GraphVertexKind::ThreeContact) continue;
    ++threes;
    EXPECT_TRUE(v.certified) << v.reason;
    ASSERT_EQ(v.at.robot_points.size(), 3u);
    for (const auto& p : v.at.robot_points) EXPECT_NEAR(robot.value(p[0], p[1]), 0, 1e-9);
  }
  EXPECT_GE(threes, 4u);
  for (const auto& e : g.edges) {
    const bool at_three = g.vertices[static_cast<std::size_t>(e.from)].kind == GraphVertexKind::ThreeContact ||
                          g.vertices[static_cast<std::size_t>(e.to)].kind == GraphVertexKind::ThreeContact;
    if (!at_three) continue;
    ++ending;
    EXPECT_EQ(e.free_status, "certified") << "edge " << e.id << ": " << e.reason;
    // Independently: no obstacle point inside the robot at any sample (dense sampling).
    for (const auto& smp : e.samples) {
      const double c = std::cos(smp.q[2]), sn = std::sin(smp.q[2]);
      for (const auto& ob : obstacles)
        for (int k = 0; k <= 400; ++k) {
          const Vec2 w = ob.evaluate(k / 400.0);
          const double dx = w[0] - smp.q[0], dy = w[1] - smp.q[1];
          EXPECT_GT(robot.value(c * dx + sn * dy, -sn * dx + c * dy), -1e-9) << "edge " << e.id;
        }
    }
  }
  EXPECT_GE(ending, 6u);
}

TEST(ImplicitGraph, DiscBetweenLinesIsDegenerate) {
  // The paper's Fig. 3 with an implicit disc: every rotation is a 2-contact.
  RigidGraphOptions o;
  o.tuple_time_limit_seconds = 20;
  const RigidGraph g = build_rigid_graph(implicit_ellipse(q(1), q(1)), lines(q(-1), q(1), q(4)), o);
  EXPECT_EQ(g.status, "degenerate");
  EXPECT_GT(g.stats.tuples_degenerate, 0u);
}
#endif

}  // namespace
}  // namespace kc
