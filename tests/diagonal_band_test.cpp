// The rigid graph's diagonal band (graph/src/diagonal_band.cpp): curves that end at
// diagonal-margin vertices are continued to the order-4 contacts they reach. Checked
// independently of the graph code: the order-4 conditions in double (NurbsCurve's curvature),
// the contacts of every band sample, and the approach of the two contacts.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "kcontact/app/scene.hpp"
#include "kcontact/contact/curvature_contact.hpp"
#include "kcontact/graph/band_chain.hpp"
#include "kcontact/graph/rigid_graph.hpp"
#include "test_curves.hpp"

namespace kc {
namespace {

using test_curves::ell_dkappa;
using test_curves::ell_kappa;

double dkappa_ds(const NurbsCurve& c, double u) {
  const auto d = c.derivatives(u, 1);
  return c.curvature_derivative(u) / std::hypot(d[1][0], d[1][1]);
}

/// Placed robot point and tangent of contact (u, v) against the obstacle's: offset and the sine
/// and cosine of the angle between the tangents.
struct Touch {
  double offset, sine, cosine;
};
Touch touch(const NurbsCurve& robot, const NurbsCurve& obstacle, const GraphSample& s, const GraphContact& c) {
  const double ct = std::cos(s.q[2]), st = std::sin(s.q[2]);
  const auto r = robot.derivatives(c.u, 1), o = obstacle.derivatives(c.v, 1);
  const double px = ct * r[0][0] - st * r[0][1] + s.q[0], py = st * r[0][0] + ct * r[0][1] + s.q[1];
  const double tx = ct * r[1][0] - st * r[1][1], ty = st * r[1][0] + ct * r[1][1];
  const double n = std::hypot(tx, ty) * std::hypot(o[1][0], o[1][1]);
  return {std::hypot(px - o[0][0], py - o[0][1]), (tx * o[1][1] - ty * o[1][0]) / n, (tx * o[1][0] + ty * o[1][1]) / n};
}

/// Both contacts of s touch: the placed robot point on the obstacle's within 1e-10, tangents
/// anti-parallel within 1e-9 (NurbsCurve's own evaluation).
void expect_touches_twice(const NurbsCurve& robot, const NurbsCurve& obstacle, const GraphSample& s, const std::string& where) {
  ASSERT_EQ(s.contacts.size(), 2u) << where;
  for (const GraphContact& c : s.contacts) {
    const Touch t = touch(robot, obstacle, s, c);
    EXPECT_LT(t.offset, 1e-10) << where;
    EXPECT_LT(std::abs(t.sine), 1e-9) << where;
    EXPECT_LT(t.cosine, 0) << where;
  }
}

TEST(DiagonalBand, CurvesEnteringTheBandEndAtOrderFourContacts) {
#ifdef KCONTACT_SANITIZED
  GTEST_SKIP() << "a 20 s graph build in Release: too slow under the sanitizers";
#endif
  const Scene scene = read_scene(std::string(KCONTACT_TEST_DATA) + "/scenes/irit3-band.json");
  const NurbsCurve robot = robot_curve_at(scene.robot, 0.0);
  // Box caps only (deterministic): a per-tuple time cap could stop a tuple on a loaded machine.
  RigidGraphOptions options;
  options.tuple_time_limit_seconds = 0;
  options.threads = 2;  // the band chains are certified ahead on a second thread
  const RigidGraph g = build_rigid_graph(robot, scene.obstacles, options);
  ASSERT_EQ(g.status, "complete");
  const NurbsCurve& obstacle = scene.obstacles.at(0);
  const double P = (robot.domain_hi() - robot.domain_lo()).to_double();
  EXPECT_GE(g.stats.curvature_contacts, 1u);
  EXPECT_EQ(g.stats.margins_unjoined, 0u);
  EXPECT_GE(g.stats.band_edges, 2u);
  EXPECT_EQ(g.stats.band_edges_certified, g.stats.band_edges);
  EXPECT_GT(g.stats.band_boxes, 0u);
  std::size_t order4 = 0, band = 0, proved = 0, multi = 0;
  for (const GraphVertex& v : g.vertices) {
    EXPECT_NE(v.kind, GraphVertexKind::Unresolved) << v.reason;
    if (v.kind != GraphVertexKind::CurvatureContact) continue;
    ++order4;
    EXPECT_FALSE(v.certified);  // the root is proved; the placement only sampled
    ASSERT_EQ(v.at.contacts.size(), 2u);
    const GraphContact& c = v.at.contacts[0];
    EXPECT_DOUBLE_EQ(c.u, v.at.contacts[1].u);
    // kappa_robot + kappa_obstacle = 0 and equal arc-length derivatives, in double.
    const double kr = robot.curvature(c.u), ko = obstacle.curvature(c.v);
    EXPECT_NEAR(kr + ko, 0, 1e-9 * (1 + std::abs(kr))) << "vertex " << v.id;
    EXPECT_NEAR(dkappa_ds(robot, c.u) - dkappa_ds(obstacle, c.v), 0, 1e-8 * (1 + std::abs(dkappa_ds(robot, c.u))));
    const Touch t = touch(robot, obstacle, v.at, c);
    EXPECT_LT(t.offset, 1e-12);
    EXPECT_LT(std::abs(t.sine), 1e-12);
    EXPECT_LT(t.cosine, 0);  // anti-parallel
  }
  for (const GraphEdge& e : g.edges) {
    if (e.reason.find("diagonal band") == std::string::npos) continue;
    ++band;
    // The band system certifies both band edges' topology (on the way their contacts straddle
    // the robot's knot 2, or start on its knot 12, and the obstacle's knot 18: three and two
    // band boxes). Their free status is proved too: the tubes of different piece placements
    // join through their contacts, and the pair neighbourhood at the obstacle's seam (v = 18)
    // reaches across it into piece 0 (edge_certify.cpp).
    EXPECT_TRUE(e.topology_certified) << e.reason;
    EXPECT_TRUE(e.certified) << e.reason;
    EXPECT_EQ(e.free_status, "certified") << e.reason;
    EXPECT_NE(e.reason.find("one neighbourhood holding both contacts"), std::string::npos) << e.reason;
    multi += e.reason.find("(3 band box(es)") != std::string::npos || e.reason.find("(2 band box(es)") != std::string::npos;
    EXPECT_NE(e.reason.find("certified arcs of the band system"), std::string::npos) << e.reason;
    EXPECT_EQ(g.vertices.at(static_cast<std::size_t>(e.from)).kind, GraphVertexKind::DiagonalMargin);
    EXPECT_EQ(g.vertices.at(static_cast<std::size_t>(e.to)).kind, GraphVertexKind::CurvatureContact);
    ASSERT_GE(e.samples.size(), 3u);
    double last_sep = 1e300;
    for (std::size_t i = 0; i < e.samples.size(); ++i) {
      const GraphSample& s = e.samples[i];
      ASSERT_EQ(s.contacts.size(), 2u);
      expect_touches_twice(robot, obstacle, s, "edge " + std::to_string(e.id) + " sample " + std::to_string(i));
      const double sep = std::abs(std::remainder(s.contacts[1].u - s.contacts[0].u, P));
      EXPECT_LE(sep, last_sep * (1 + 1e-9)) << "the contacts do not approach each other at sample " << i;
      last_sep = sep;
    }
    EXPECT_EQ(last_sep, 0);  // the edge ends where the contacts merge
    // The certified placement check at the three interior samples a quarter, half and three
    // quarters along (the ends are the margin vertex and the merge point).
    ASSERT_EQ(e.placement.size(), 3u);
    for (std::size_t j = 0; j < 3; ++j) {
      EXPECT_EQ(e.placement[j].sample, static_cast<int>((e.samples.size() - 1) * (j + 1) / 4)) << "edge " << e.id;
      EXPECT_NE(e.placement[j].status, "collision") << e.placement[j].reason;
      proved += e.placement[j].status == "contact";
    }
  }
  EXPECT_GE(order4, 1u);
  EXPECT_EQ(band, g.stats.band_edges);
  EXPECT_EQ(multi, band);  // every band edge changes piece placement on the way
  EXPECT_GE(proved, 1u);
  // Three short curves next to the curvature contacts pass the sampled free test (the crossing is
  // inside its window around a contact) but every checked sample is proved in collision: they
  // are dropped, each with a note, and no edge holds a collision.
  std::size_t dropped = 0;
  for (const auto& n : g.notes) dropped += n.find("not an edge") != std::string::npos;
  EXPECT_GE(dropped, 1u);
  EXPECT_GE(g.stats.placement_collisions, dropped);
  for (const GraphEdge& e : g.edges) {
    EXPECT_NE(e.free_status, "collision") << "edge " << e.id;
    for (const auto& c : e.placement) EXPECT_NE(c.status, "collision") << "edge " << e.id << ": " << c.reason;
  }

  // With one thread (no chain certified ahead) the graph is the same, band boxes included.
  {
    RigidGraphOptions one = options;
    one.threads = 1;
    const RigidGraph g1 = build_rigid_graph(robot, scene.obstacles, one);
    EXPECT_EQ(g1.status, g.status);
    EXPECT_EQ(g1.stats.band_boxes, g.stats.band_boxes);
    EXPECT_EQ(g1.stats.band_edges, g.stats.band_edges);
    EXPECT_EQ(g1.stats.band_edges_certified, g.stats.band_edges_certified);
    EXPECT_EQ(g1.stats.margins_unjoined, g.stats.margins_unjoined);
    EXPECT_EQ(g1.notes, g.notes);
    ASSERT_EQ(g1.vertices.size(), g.vertices.size());
    for (std::size_t i = 0; i < g.vertices.size(); ++i) {
      EXPECT_EQ(g1.vertices[i].kind, g.vertices[i].kind) << "vertex " << i;
      EXPECT_EQ(g1.vertices[i].at.q, g.vertices[i].at.q) << "vertex " << i;
      EXPECT_EQ(g1.vertices[i].reason, g.vertices[i].reason) << "vertex " << i;
    }
    ASSERT_EQ(g1.edges.size(), g.edges.size());
    for (std::size_t i = 0; i < g.edges.size(); ++i) {
      EXPECT_EQ(g1.edges[i].reason, g.edges[i].reason) << "edge " << i;
      ASSERT_EQ(g1.edges[i].samples.size(), g.edges[i].samples.size()) << "edge " << i;
      for (std::size_t j = 0; j < g.edges[i].samples.size(); ++j)
        EXPECT_EQ(g1.edges[i].samples[j].q, g.edges[i].samples[j].q) << "edge " << i << " sample " << j;
    }
  }

  // The chain itself (kcontact/graph/band_chain.hpp) with each band edge's samples as the
  // trace: certified again; refused with a wrong or an uncertified order-4 contact, and with
  // the margin vertex moved off its cover face.
  const RigidTwoContactBuilder builder(robot, scene.obstacles);
  const CurvatureContactResult cc = find_curvature_contacts(builder);
  ASSERT_EQ(cc.status, "complete");
  const Rational cell = Rational(options.diagonal_margin) * builder.robot_period();
  CurveSolverOptions so;
  so.keep_certificate = false;
  so.max_boxes = 20'000;
  so.stop_on_degenerate = true;
  std::size_t chains = 0;
  for (const GraphEdge& e : g.edges) {
    if (!e.topology_certified || e.reason.find("diagonal band") == std::string::npos) continue;
    std::vector<ContactPoint> trace;
    for (std::size_t i = 0; i + 1 < e.samples.size(); ++i) {
      const GraphSample& s = e.samples[i];
      trace.push_back({s.contacts[0].u, s.contacts[0].v, s.contacts[1].u, s.contacts[1].v, s.q[2]});
    }
    const GraphContact& end = e.samples.back().contacts[0];
    int best = -1, wrong = -1;
    for (std::size_t i = 0; i < cc.contacts.size(); ++i) {
      const CurvatureContact& c = cc.contacts[i];
      if (!c.certified) continue;
      if (std::abs(c.u - end.u) < 1e-9 && std::abs(c.v - end.v) < 1e-9) best = static_cast<int>(i);
      else if (std::abs(c.u - end.u) > 0.5) wrong = static_cast<int>(i);
    }
    ASSERT_GE(best, 0) << "edge " << e.id;
    ASSERT_GE(wrong, 0) << "edge " << e.id;
    const CurvatureContact& c = cc.contacts[static_cast<std::size_t>(best)];
    const BandChain ok = certify_band_trace(builder, 0, trace, &c, cell, so);
    ASSERT_FALSE(ok.points.empty()) << "edge " << e.id << ": " << ok.why;
    EXPECT_GE(ok.runs, 2u) << "edge " << e.id << ": its contacts straddle knots";
    for (int i = 0; i < 4; ++i) {
      EXPECT_NEAR(ok.points.front()[static_cast<std::size_t>(i)], trace.front()[static_cast<std::size_t>(i)], 1e-7);
      EXPECT_NEAR(ok.points.back()[static_cast<std::size_t>(i)], i % 2 == 0 ? c.u : c.v, 1e-7);
    }
    // (Its boxes span the trace and the far contact: a small cap keeps the refusal quick.)
    CurveSolverOptions small = so;
    small.max_boxes = 2'000;
    const BandChain far = certify_band_trace(builder, 0, trace, &cc.contacts[static_cast<std::size_t>(wrong)], cell, small);
    EXPECT_TRUE(far.points.empty());
    EXPECT_FALSE(far.why.empty());
    CurvatureContact unproved = c;
    unproved.certified = false;
    EXPECT_EQ(certify_band_trace(builder, 0, trace, &unproved, cell, so).why, "the order-4 contact is not certified");
    std::vector<ContactPoint> moved = trace;
    moved[0][0] += 1e-4;
    moved[0][2] += 1e-4;
    const BandChain off = certify_band_trace(builder, 0, moved, &c, cell, so);
    EXPECT_TRUE(off.points.empty());
    EXPECT_NE(off.why.find("no cell boundary"), std::string::npos) << off.why;
    ++chains;
  }
  EXPECT_EQ(chains, g.stats.band_edges);
}

TEST(DiagonalBand, TheBandSweepCertifiesTheCurvesThroughTheBandAndFindsOneThatNeverLeavesIt) {
#ifdef KCONTACT_SANITIZED
  GTEST_SKIP() << "a 40 s graph build in Release: too slow under the sanitizers";
#endif
  // irit3-band with the band sweep (band_sweep.hpp, proofs 2g): the band the cover leaves out is
  // solved by the band system on each robot cell and its arcs are stitched to the cover's, so no
  // curve ends at a diagonal-margin vertex: the curves that enter the band run to the order-4
  // contacts where their contacts merge, proved points on the face u2 - u1 = 0, each one of the
  // order-4 contacts that the independent search of proofs 5b proves. And the sweep finds a curve
  // that stays in the band: it leaves an order-4 contact and stops being free before its
  // contacts are 2 h apart, and no margin vertex leads to it (the default graph does not have it:
  // its band edges end at the two order-4 contacts that margin vertices lead to, on robot pieces 1
  // and 11; this one is on piece 7).
  const Scene scene = read_scene(std::string(KCONTACT_TEST_DATA) + "/scenes/irit3-band.json");
  const NurbsCurve robot = robot_curve_at(scene.robot, 0.0);
  const NurbsCurve& obstacle = scene.obstacles.at(0);
  RigidGraphOptions options;
  options.tuple_time_limit_seconds = 0;
  options.band_sweep = true;
  options.certify_edges = false;  // the free status is not what this test checks (6 s of edge proofs)
  const RigidGraph g = build_rigid_graph(robot, scene.obstacles, options);
  ASSERT_EQ(g.status, "complete");
  EXPECT_GT(g.stats.sweep_tuples, 0u);
  EXPECT_GT(g.stats.sweep_boxes, 0u);
  EXPECT_EQ(g.stats.band_edges, 0u);  // nothing is traced
  // The robot's seam (knot 15) is clamped, not C^1 in its parametrisation: the band system
  // cannot straddle it, and the note says that part is not swept.
  EXPECT_GT(g.stats.sweep_unbuilt, 0u);
  bool noted = false;
  for (const auto& n : g.notes) noted = noted || (n.find("solved by the band sweep") != std::string::npos && n.find("not swept") != std::string::npos);
  EXPECT_TRUE(noted);
  const double P = (robot.domain_hi() - robot.domain_lo()).to_double();
  std::vector<const GraphVertex*> merges;
  for (const GraphVertex& v : g.vertices) {
    EXPECT_NE(v.kind, GraphVertexKind::DiagonalMargin) << v.reason;
    EXPECT_NE(v.kind, GraphVertexKind::Unresolved) << v.reason;
    if (v.kind != GraphVertexKind::CurvatureContact) continue;
    merges.push_back(&v);
    EXPECT_NE(v.reason.find("proved boundary point"), std::string::npos) << v.reason;
    ASSERT_EQ(v.at.contacts.size(), 2u);
    const GraphContact& c = v.at.contacts[0];
    EXPECT_NEAR(std::remainder(c.u - v.at.contacts[1].u, P), 0, 1e-9);
    EXPECT_NEAR(c.v, v.at.contacts[1].v, 1e-9);
    // kappa_robot + kappa_obstacle = 0 and equal arc-length derivatives, in double.
    const double kr = robot.curvature(c.u), ko = obstacle.curvature(c.v);
    EXPECT_NEAR(kr + ko, 0, 1e-8 * (1 + std::abs(kr))) << "vertex " << v.id;
    EXPECT_NEAR(dkappa_ds(robot, c.u) - dkappa_ds(obstacle, c.v), 0, 1e-7 * (1 + std::abs(dkappa_ds(robot, c.u))));
  }
  // Each merge is a certified order-4 contact of the search of proofs 5b (its own solver).
  const CurvatureContactResult cc = find_curvature_contacts(RigidTwoContactBuilder(robot, scene.obstacles));
  ASSERT_EQ(cc.status, "complete");
  for (const GraphVertex* v : merges) {
    bool found = false;
    for (const CurvatureContact& c : cc.contacts)
      found = found || (c.certified && std::abs(std::remainder(c.u - v->at.contacts[0].u, P)) < 1e-7 &&
                        std::abs(c.v - v->at.contacts[0].v) < 1e-7 && std::abs(std::remainder(c.q.theta - v->at.q[2], 2 * std::numbers::pi)) < 1e-7);
    EXPECT_TRUE(found) << "vertex " << v->id << " is not a certified order-4 contact";
  }
  EXPECT_GE(merges.size(), 3u);
  std::size_t inside = 0;  // edges whose robot contacts stay within 2 h: wholly inside the band
  const double h = options.diagonal_margin * P;
  for (const GraphEdge& e : g.edges) {
    double widest = 0;
    for (const GraphSample& s : e.samples) widest = std::max(widest, std::abs(std::remainder(s.contacts[1].u - s.contacts[0].u, P)));
    inside += widest < 2 * h ? 1 : 0;
    EXPECT_TRUE(e.topology_certified) << e.reason;
    EXPECT_NE(e.free_status, "collision") << "edge " << e.id;
    for (std::size_t i = 0; i < e.samples.size(); ++i)
      expect_touches_twice(robot, obstacle, e.samples[i], "edge " + std::to_string(e.id) + " sample " + std::to_string(i));
  }
  EXPECT_GE(inside, 1u);
}

TEST(DiagonalBand, CurvesEndWhereTheContactsMergeAtAKnotWhereTheThirdDerivativeJumps) {
#ifdef KCONTACT_SANITIZED
  GTEST_SKIP() << "a 45 s graph build in Release: too slow under the sanitizers";
#endif
  // The corridor's robot in the corner of its wall: two curves enter the band and end where
  // both contacts merge at the wall's knot v = 5 (a uniform cubic: C^2 there, its third
  // derivative jumps), with no order-4 contact near; two more end at order-4 contacts inside
  // the span, near v = 5.43. The free status of all four is proved. Checked in double with NurbsCurve's own
  // curvature: the robot's curvature matches the wall's there, and its arc-length derivative
  // lies strictly between the wall's from the two sides (else no 2-contact curve could leave
  // the knot: proofs/rigid_two_contact.md 2b).
  const Scene scene = read_scene(std::string(KCONTACT_TEST_DATA) + "/scenes/corridor-band.json");
  const NurbsCurve robot = robot_curve_at(scene.robot, 0.0);
  const NurbsCurve& wall = scene.obstacles.at(0);
  RigidGraphOptions options;
  options.tuple_time_limit_seconds = 0;
  const RigidGraph g = build_rigid_graph(robot, scene.obstacles, options);
  // The ellipse's flank in the rounded corner gives two ill-conditioned tuples next to the band.
  // With the interval no-loop test alone they stop at the 50,000-box cap; with the polynomial one
  // (the default) they complete, and so does the graph.
  EXPECT_EQ(g.status, "complete");
  EXPECT_GT(g.stats.no_loop_polys_proved, 0u);
  EXPECT_EQ(g.stats.margins_unjoined, 0u);
  ASSERT_GE(g.stats.band_edges, 2u);
  EXPECT_EQ(g.stats.band_edges_certified, g.stats.band_edges);
  const double P = (robot.domain_hi() - robot.domain_lo()).to_double();
  std::size_t at_knot = 0, at_order4 = 0;
  for (const GraphEdge& e : g.edges) {
    if (e.reason.find("diagonal band") == std::string::npos) continue;
    EXPECT_TRUE(e.topology_certified) << e.reason;
    EXPECT_EQ(g.vertices.at(static_cast<std::size_t>(e.from)).kind, GraphVertexKind::DiagonalMargin);
    const GraphVertex& v = g.vertices.at(static_cast<std::size_t>(e.to));
    ASSERT_EQ(v.kind, GraphVertexKind::CurvatureContact);
    if (v.reason.find("knot of the obstacle") == std::string::npos) {
      // An order-4 contact: proved, off the knot, with the curvatures matched (checked in double).
      EXPECT_NE(v.reason.find("order-4 contact"), std::string::npos) << v.reason;
      EXPECT_NE(v.reason.find("proved unique"), std::string::npos) << v.reason;
      const GraphContact& c = v.at.contacts.at(0);
      EXPECT_GT(std::abs(c.v - 5.0), 0.1) << "vertex " << v.id;
      EXPECT_NEAR(wall.curvature(c.v) + robot.curvature(c.u), 0, 1e-9 * (1 + std::abs(wall.curvature(c.v)))) << "vertex " << v.id;
      const Touch t = touch(robot, wall, v.at, c);
      EXPECT_LT(t.offset, 1e-10);
      EXPECT_LT(std::abs(t.sine), 1e-9);
      EXPECT_LT(t.cosine, 0);
      // Its free status is proved up to the merge: tubes of the band system, and one
      // neighbourhood holding both contacts where they are close (swept_placement.hpp, 2').
      EXPECT_TRUE(e.certified) << e.reason;
      EXPECT_EQ(e.free_status, "certified");
      EXPECT_NE(e.reason.find("one neighbourhood holding both contacts"), std::string::npos) << e.reason;
      EXPECT_EQ(e.reason.find("free status sampled"), std::string::npos) << e.reason;
      ++at_order4;
      continue;
    }
    // The contacts straddle the wall's knot: the straddling band system's tubes reach the merge.
    // Next to it the height's fourth derivative changes sign, and the positive jump of h''' at
    // the knot, weighed by the Peano kernel there, makes up for it (proofs 5b, 5c): proved.
    EXPECT_TRUE(e.certified) << e.reason;
    EXPECT_EQ(e.free_status, "certified");
    EXPECT_NE(e.reason.find("one neighbourhood holding both contacts"), std::string::npos) << e.reason;
    EXPECT_EQ(e.reason.find("free status sampled"), std::string::npos) << e.reason;
    EXPECT_NE(e.reason.find("merge at a knot"), std::string::npos) << e.reason;
    const GraphContact& c = v.at.contacts.at(0);
    EXPECT_NEAR(c.v, 5.0, 1e-12);
    EXPECT_NEAR(v.at.contacts.at(1).v, 5.0, 1e-12);
    EXPECT_NEAR(std::remainder(v.at.contacts.at(1).u - c.u, P), 0, 1e-12);
    const double kr = robot.curvature(c.u), kw = wall.curvature(5.0);
    EXPECT_NEAR(kr + kw, 0, 1e-9 * (1 + std::abs(kr))) << "vertex " << v.id;
    const double dr = dkappa_ds(robot, c.u), dl = dkappa_ds(wall, 5.0 - 1e-9), dh = dkappa_ds(wall, 5.0 + 1e-9);
    EXPECT_LT((dr - dl) * (dr - dh), 0) << "robot " << dr << ", wall " << dl << " / " << dh;
    const Touch t = touch(robot, wall, v.at, c);
    EXPECT_LT(t.offset, 1e-10);
    EXPECT_LT(std::abs(t.sine), 1e-9);
    EXPECT_LT(t.cosine, 0);
    // Every sample: both contacts touch with anti-parallel tangents, on both sides of the knot.
    for (std::size_t i = 0; i < e.samples.size(); ++i) {
      const GraphSample& s = e.samples[i];
      for (const GraphContact& cc : s.contacts) {
        const Touch tt = touch(robot, wall, s, cc);
        EXPECT_LT(tt.offset, 1e-10) << "edge " << e.id << " sample " << i;
        EXPECT_LT(std::abs(tt.sine), 1e-9) << "edge " << e.id << " sample " << i;
        EXPECT_LT(tt.cosine, 0);
      }
      if (i > 0 && i + 1 < e.samples.size()) {
        EXPECT_LT((s.contacts[0].v - 5.0) * (s.contacts[1].v - 5.0), 0) << "edge " << e.id << " sample " << i;
      }
    }
    ++at_knot;
  }
  EXPECT_GE(at_knot, 2u);
  EXPECT_GE(at_order4, 2u);
  EXPECT_EQ(at_knot + at_order4, g.stats.band_edges);
}

TEST(DiagonalBand, APegHeldInARobotNotchIsOneCertifiedLoopWithItsRobotContactsInsideTheBand) {
#ifdef KCONTACT_SANITIZED
  GTEST_SKIP() << "two graph builds, 23 s in Release: too slow under the sanitizers";
#endif
  // The peg touches both walls of the notch at two fixed robot points, so the robot can turn
  // about the peg's centre: one closed 2-contact loop over all theta. Its robot contacts are
  // closer than 2 h (the band), its peg contacts far apart: the diagonal cover's boxes with the
  // obstacle contacts apart (RigidGraphOptions::obstacle_cells) solve it. Checked without the graph code:
  // the peg's centre in the robot's frame is one point, at distance 1/2 from both robot contacts
  // along their normals. (Without obstacle_cells the cover leaves the loop's middle out: its
  // other parts end at margin vertices and the band's traces follow it in double.)
  const Scene scene = read_scene(std::string(KCONTACT_TEST_DATA) + "/scenes/peg-notch.json");
  const NurbsCurve robot = robot_curve_at(scene.robot, 0.0);
  RigidGraphOptions options;
  options.tuple_time_limit_seconds = 0;
  options.obstacle_cells = true;
  const RigidGraph g = build_rigid_graph(robot, scene.obstacles, options);
  ASSERT_EQ(g.status, "complete");
  ASSERT_EQ(g.edges.size(), 1u);
  ASSERT_EQ(g.vertices.size(), 1u);
  const GraphEdge& e = g.edges[0];
  EXPECT_EQ(g.vertices[0].kind, GraphVertexKind::Loop);
  EXPECT_EQ(e.from, e.to);
  EXPECT_TRUE(e.topology_certified) << e.reason;
  EXPECT_TRUE(e.certified) << e.reason;
  EXPECT_EQ(g.stats.margins_unjoined, 0u);
  EXPECT_EQ(g.stats.band_edges, 0u);
  const double P = (robot.domain_hi() - robot.domain_lo()).to_double();
  const double h = options.diagonal_margin * P;
  std::vector<double> theta;
  std::array<double, 2> centre{};
  for (std::size_t i = 0; i < e.samples.size(); ++i) {
    const GraphSample& s = e.samples[i];
    ASSERT_EQ(s.contacts.size(), 2u);
    const double sep = std::abs(std::remainder(s.contacts[1].u - s.contacts[0].u, P));
    EXPECT_LT(sep, 2 * h) << "sample " << i;
    EXPECT_GT(sep, h) << "sample " << i;
    // The peg's centre (the origin) in the robot's frame: R(-theta) (0 - x, 0 - y).
    const double c = std::cos(s.q[2]), sn = std::sin(s.q[2]);
    const std::array<double, 2> p{c * -s.q[0] + sn * -s.q[1], -sn * -s.q[0] + c * -s.q[1]};
    if (i == 0) centre = p;
    EXPECT_LT(std::hypot(p[0] - centre[0], p[1] - centre[1]), 1e-9) << "sample " << i;
    for (const GraphContact& ct : s.contacts) {
      const auto d = robot.derivatives(ct.u, 1);
      const double dx = d[0][0] - p[0], dy = d[0][1] - p[1];
      EXPECT_NEAR(std::hypot(dx, dy), 0.5, 1e-10) << "sample " << i;
      EXPECT_LT(std::abs(dx * d[1][0] + dy * d[1][1]) / std::hypot(d[1][0], d[1][1]), 1e-9) << "sample " << i;
      const Touch t = touch(robot, scene.obstacles[0], s, ct);
      EXPECT_LT(t.offset, 1e-10) << "sample " << i;
      EXPECT_LT(std::abs(t.sine), 1e-9) << "sample " << i;
      EXPECT_LT(t.cosine, 0) << "sample " << i;
    }
    theta.push_back(std::remainder(s.q[2], 2 * std::numbers::pi));
  }
  // The notch is symmetric about x = 0; the peg (radius 1/2) is wider than the notch (depth
  // 0.47, mouth 1): its centre lies below the robot's bottom edge y = -1.
  EXPECT_NEAR(centre[0], 0, 1e-9);
  EXPECT_LT(centre[1], -1);
  // All of theta: no gap wider than 0.05 between sorted samples, around the circle.
  std::sort(theta.begin(), theta.end());
  double gap = theta.front() + 2 * std::numbers::pi - theta.back();
  for (std::size_t i = 1; i < theta.size(); ++i) gap = std::max(gap, theta[i] - theta[i - 1]);
  EXPECT_LT(gap, 0.05);

  // Without obstacle cells: the same loop, as certified arcs where the peg's contacts lie on
  // pieces that are not adjacent and gap edges between them (the cover's left-out boxes, one per
  // chart and pair of peg pieces, chained: band_chain.hpp, certify_gap_trace), each turn of
  // theta once (a trace that went back along a certified arc would count twice). The graph says
  // what its cover left out.
  options.obstacle_cells = false;
  const RigidGraph d = build_rigid_graph(robot, scene.obstacles, options);
  ASSERT_EQ(d.status, "complete");
  std::vector<int> degree(d.vertices.size(), 0);
  double turned = 0;
  std::size_t gaps = 0;
  for (const GraphEdge& f : d.edges) {
    ++degree.at(static_cast<std::size_t>(f.from));
    ++degree.at(static_cast<std::size_t>(f.to));
    EXPECT_TRUE(f.topology_certified) << "edge " << f.id << ": " << f.reason;
    EXPECT_TRUE(f.certified) << "edge " << f.id << ": " << f.reason;
    gaps += f.reason.rfind("across a gap of the diagonal cover", 0) == 0 ? 1 : 0;
    for (std::size_t i = 1; i < f.samples.size(); ++i)
      turned += std::abs(std::remainder(f.samples[i].q[2] - f.samples[i - 1].q[2], 2 * std::numbers::pi));
  }
  for (std::size_t v = 0; v < degree.size(); ++v) EXPECT_EQ(degree[v], 2) << "vertex " << v;
  EXPECT_EQ(gaps, 2u);
  EXPECT_NEAR(turned, 2 * std::numbers::pi, 1e-6);
  std::size_t band_notes = 0;
  for (const std::string& n : d.notes) band_notes += n.find("is not solved by the certified solver (the diagonal band)") != std::string::npos;
  EXPECT_EQ(band_notes, 1u);

  // A gap edge's chain from its samples thinned to every k-th one (and both ends): the curve
  // then crosses several faces, or a whole box, between two kept points; points interpolated
  // between them name those boxes (certify_gap_trace), and the chain is the same arc, through
  // the same boxes, ending at the same margin vertex.
  const RigidTwoContactBuilder builder(robot, scene.obstacles);
  const Rational cell = Rational(options.diagonal_margin) * builder.robot_period();
  CurveSolverOptions so = options.solver;
  so.max_boxes = options.band_max_boxes;
  const GraphEdge* gap_edge = nullptr;
  for (const GraphEdge& f : d.edges)
    if (!gap_edge && f.reason.rfind("across a gap of the diagonal cover", 0) == 0) gap_edge = &f;
  ASSERT_NE(gap_edge, nullptr);
  std::vector<ContactPoint> full;
  for (const GraphSample& s : gap_edge->samples)
    full.push_back({s.contacts[0].u, s.contacts[0].v, s.contacts[1].u, s.contacts[1].v, s.q[2]});
  const int k = gap_edge->samples.front().contacts[0].obstacle;
  const BandChain whole = certify_gap_trace(builder, k, full, cell, so);
  ASSERT_TRUE(whole.why.empty()) << whole.why;
  const std::size_t strides[] = {full.size() / 8, full.size() / 4};
  for (const std::size_t stride : strides) {
    ASSERT_GE(stride, 2u);
    std::vector<ContactPoint> thin;
    for (std::size_t i = 0; i + 1 < full.size(); i += stride) thin.push_back(full[i]);
    thin.push_back(full.back());
    const BandChain c = certify_gap_trace(builder, k, thin, cell, so);
    EXPECT_TRUE(c.why.empty()) << "one sample in " << stride << " (" << thin.size() << " points): " << c.why;
    EXPECT_EQ(c.runs, whole.runs) << "one sample in " << stride;
    ASSERT_GE(c.points.size(), 2u);
    for (std::size_t i = 0; i < 4; ++i) EXPECT_NEAR(c.points.back()[i], whole.points.back()[i], 1e-7) << "one sample in " << stride;
    EXPECT_NEAR(std::remainder(c.points.back()[4] - whole.points.back()[4], 2 * std::numbers::pi), 0, 1e-7);
  }
}

TEST(DiagonalBand, ANearlyFlatContactNextToTheBandFitsTheTupleCapWithTheSmearSplitRule) {
#ifdef KCONTACT_SANITIZED
  GTEST_SKIP() << "13 s in Release (two solves of 12,000 and 20,000 boxes): too slow under the sanitizers";
#endif
  // IRIT example 4, robot piece 7 on wall piece 13 twice (a cell of the diagonal cover): the
  // robot rolls about contact 1 while contact 2 slides, a nearly flat arc on a nearly flat wall;
  // theta changes by 1e-5 while u2 moves by 0.03. Square boxes need about 148,000 (measured);
  // the smear order lets the boxes grow long along the curve and needs about 12,000. Either way
  // the curve is the same: one certified arc from the cell's face u2 = 21/2 to the wall piece's
  // end v2 = 16.
  const Scene scene = read_scene(std::string(KCONTACT_SCENES) + "/irit-example-4.json");
  const RigidTwoContactBuilder builder(robot_curve_at(scene.robot, 0.0), scene.obstacles);
  TwoContactTuple t;
  t.robot_piece_1 = t.robot_piece_2 = 7;
  t.obstacle_1 = t.obstacle_2 = {0, 13};
  t.chart = 1;
  t.u1_span = {Rational(10), Rational(41, 4)};
  t.u2_span = {Rational(21, 2), Rational(11)};
  const PolySystem<Interval> sys = builder.build(t).cast<Interval>();
  CurveSolverOptions so;
  so.max_boxes = 20'000;
  so.keep_certificate = false;
  const CurveSolveResult r = solve_curve(sys, so);
  ASSERT_EQ(r.status, CurveStatus::Complete) << r.stats.boxes << " boxes";
  ASSERT_EQ(r.edges.size(), 1u);
  const CurveEdge& e = r.edges[0];
  EXPECT_TRUE(e.certified) << e.reason;
  for (const CurveVertex& v : r.vertices) EXPECT_TRUE(v.certified) << to_string(v.kind) << ": " << v.reason;
  const std::vector<double>& a = e.samples.front();
  const std::vector<double>& b = e.samples.back();
  const bool forward = std::abs(a[kU2] - 10.5) < 1e-12;
  const std::vector<double>& at_face = forward ? a : b;
  const std::vector<double>& at_end = forward ? b : a;
  EXPECT_NEAR(at_face[kU2], 10.5, 1e-12);
  EXPECT_NEAR(at_end[kV2], 16.0, 1e-12);
  for (const auto& x : e.samples) EXPECT_NEAR(x[kS], at_face[kS], 1e-4);
  // Square boxes (widest first) run out of the same cap.
  CurveSolverOptions widest = so;
  widest.split_rule = SplitRule::Widest;
  EXPECT_EQ(solve_curve(sys, widest).status, CurveStatus::Budget);
}

TEST(DiagonalBand, TwoNearlyOsculatingContactsFitTheGraphsTupleCaps) {
#ifdef KCONTACT_SANITIZED
  GTEST_SKIP() << "a 46,000-box solve, 13 s in Release: too slow under the sanitizers";
#endif
  // The deformable corridor at t = 0, robot pieces 1 and 2 on wall piece 12, chart 0, on the
  // rotation range the graph solves it on: both contacts nearly osculate along the whole curve
  // (kappa_robot + kappa_wall is 1 to 5% of kappa_robot at each), so the robot nearly slides
  // along the wall on both contacts at once and J is ill-conditioned (singular values 2.1 to
  // 4e-4 in the unknowns). With the singular combinations in the preconditioned exclusion and
  // the polynomial no-loop test's pay accounts kept per band of the interval bound, it needs
  // about 46,400 boxes; before, 54,479, which the graph's default cap of 50,000 stopped.
  const Scene scene = read_scene(std::string(KCONTACT_SCENES) + "/deformable-corridor.json");
  const NurbsCurve robot = robot_curve_at(scene.robot, 0.0);
  const NurbsCurve& wall = scene.obstacles.at(0);
  const RigidTwoContactBuilder builder(robot, scene.obstacles);
  TwoContactTuple t;
  t.robot_piece_1 = 1;
  t.robot_piece_2 = 2;
  t.obstacle_1 = t.obstacle_2 = {0, 12};
  t.chart = 0;
  t.u1_span = {Rational(46, 7), Rational(7)};
  t.u2_span = {Rational(37, 5), Rational(11)};
  PolySystem<Rational> exact = builder.build(t);
  exact.box[kS] = {Rational(-1), Rational(-21, 32)};
  restrict_to_own_box(exact);
  exact.exact_equations.reset();
  const RigidGraphOptions graph_defaults;
  CurveSolverOptions so = RigidGraphOptions::default_solver_options();
  so.max_boxes = graph_defaults.tuple_max_boxes;
  so.max_work = graph_defaults.tuple_max_work;
  so.keep_certificate = false;
  const CurveSolveResult r = solve_curve(exact.cast<Interval>(), so);
  ASSERT_EQ(r.status, CurveStatus::Complete) << r.stats.boxes << " boxes";
  EXPECT_GT(r.stats.no_loop_polys_proved, 0u);
  ASSERT_EQ(r.edges.size(), 1u);
  const CurveEdge& e = r.edges[0];
  EXPECT_TRUE(e.certified) << e.reason;
  ASSERT_EQ(r.vertices.size(), 2u);
  for (const CurveVertex& v : r.vertices) {
    EXPECT_EQ(v.kind, CurveVertexKind::DomainBoundary);
    EXPECT_TRUE(v.certified) << v.reason;
  }
  ASSERT_GE(e.samples.size(), 2u);
  for (std::size_t i = 0; i < e.samples.size(); ++i) {
    const std::vector<double>& x = e.samples[i];
    const RigidConfiguration q = builder.configuration(t, x);
    GraphSample s;
    s.q = {q.x, q.y, q.theta, 0.0};
    for (const GraphContact& c : {GraphContact{x[kU1], 0, x[kV1]}, GraphContact{x[kU2], 0, x[kV2]}}) {
      const Touch tt = touch(robot, wall, s, c);
      EXPECT_LT(tt.offset, 1e-10) << "sample " << i;
      EXPECT_LT(std::abs(tt.sine), 1e-9) << "sample " << i;
      EXPECT_LT(tt.cosine, 0) << "sample " << i;
      const double kr = robot.curvature(c.u), kw = wall.curvature(c.v);
      EXPECT_GT(kr + kw, 0) << "sample " << i;  // the robot bends more: it touches from inside
      EXPECT_LT(kr + kw, 0.1 * kr) << "sample " << i;
    }
  }
  // With the zero hull (off by default) the same certified arc takes several times fewer boxes
  // (measured: 5,491).
  so.zero_hull = true;
  const CurveSolveResult h = solve_curve(exact.cast<Interval>(), so);
  ASSERT_EQ(h.status, CurveStatus::Complete);
  ASSERT_EQ(h.edges.size(), 1u);
  EXPECT_TRUE(h.edges[0].certified) << h.edges[0].reason;
  EXPECT_LT(3 * h.stats.boxes, r.stats.boxes) << h.stats.boxes << " against " << r.stats.boxes;
  EXPECT_NEAR(h.edges[0].length, e.length, 1e-3 * e.length);
  ASSERT_EQ(h.vertices.size(), 2u);
  for (const CurveVertex& hv : h.vertices) {
    EXPECT_TRUE(hv.certified) << hv.reason;
    double nearest = INFINITY;
    for (const CurveVertex& v : r.vertices) {
      double d = 0;
      for (std::size_t j = 0; j < 5; ++j) d = std::max(d, std::abs(hv.point[j] - v.point[j]));
      nearest = std::min(nearest, d);
    }
    EXPECT_LT(nearest, 1e-12);
  }
}

TEST(DiagonalBand, ImplicitRobotCurvesEndAtOrderFourContacts) {
#ifdef KCONTACT_SANITIZED
  GTEST_SKIP() << "a 15 s graph build in Release: too slow under the sanitizers";
#endif
  // The implicit ellipse x^2 + 4 y^2 < 4 inside the elliptic wall (3, 2): checked with the
  // ellipse's closed-form curvature, not with the implicit formulas the graph uses.
  const Scene scene = read_scene(std::string(KCONTACT_TEST_DATA) + "/scenes/implicit-ellipse-wall.json");
  const ImplicitRobotSlice robot = implicit_slice_exact(scene.robot, Rational(0));
  const NurbsCurve& wall = scene.obstacles.at(0);
  RigidGraphOptions options;
  options.diagonal_margin = 0.125;
  options.tuple_max_boxes = 2000;  // box caps only (deterministic)
  options.tuple_time_limit_seconds = 0;
  // The band systems on the wall's rational pieces need about 8,500 boxes and over 1e8 work
  // units each: at a band work cap of 1e8 (4,400 boxes or fewer, about 7 s in all) they stop,
  // whatever the box cap, and the edges stay traced in double, saying which cap stopped them.
  options.band_max_work = 100'000'000;
  const RigidGraph g = build_rigid_graph(robot, scene.obstacles, options);
  const double a = 2, b = 1;
  const double P = (wall.domain_hi() - wall.domain_lo()).to_double();
  EXPECT_EQ(g.stats.curvature_contacts, 8u);  // the parametric reference's count (curvature_contact_test)
  EXPECT_EQ(g.stats.margins_unjoined, 0u);
  ASSERT_GE(g.stats.band_edges, 2u);
  auto phi_of = [&](const std::array<double, 2>& p) { return std::atan2(p[1] / b, p[0] / a); };
  // Placed robot point vs wall point, and the angle between the robot's tangent (-F_Y, F_X) and D'.
  auto touch_at = [&](const GraphSample& s, std::size_t i) {
    const double ct = std::cos(s.q[2]), st = std::sin(s.q[2]);
    const auto& p = s.robot_points.at(i);
    const auto o = wall.derivatives(s.contacts.at(i).v, 1);
    const double px = ct * p[0] - st * p[1] + s.q[0], py = st * p[0] + ct * p[1] + s.q[1];
    const double lx = -p[1] / (b * b), ly = p[0] / (a * a);  // (-F_Y, F_X) / 2 for F = x^2 / a^2 + y^2 / b^2 - 1
    const double tx = ct * lx - st * ly, ty = st * lx + ct * ly;
    const double n = std::hypot(tx, ty) * std::hypot(o[1][0], o[1][1]);
    return Touch{std::hypot(px - o[0][0], py - o[0][1]), (tx * o[1][1] - ty * o[1][0]) / n, (tx * o[1][0] + ty * o[1][1]) / n};
  };
  std::size_t order4 = 0, band = 0, proved = 0;
  for (const GraphVertex& v : g.vertices) {
    if (v.kind != GraphVertexKind::CurvatureContact) continue;
    ++order4;
    EXPECT_FALSE(v.certified);
    ASSERT_EQ(v.at.robot_points.size(), 2u);
    const auto& p = v.at.robot_points[0];
    EXPECT_NEAR(p[0] * p[0] / (a * a) + p[1] * p[1] / (b * b), 1, 1e-12);
    const double phi = phi_of(p), vv = v.at.contacts[0].v;
    const auto o = wall.derivatives(vv, 1);
    EXPECT_NEAR(ell_kappa(a, b, phi) + wall.curvature(vv), 0, 1e-9) << "vertex " << v.id;
    EXPECT_NEAR(ell_dkappa(a, b, phi) - wall.curvature_derivative(vv) / std::hypot(o[1][0], o[1][1]), 0, 1e-8);
    const Touch t = touch_at(v.at, 0);
    EXPECT_LT(t.offset, 1e-12);
    EXPECT_LT(std::abs(t.sine), 1e-12);
    EXPECT_LT(t.cosine, 0);
  }
  for (const GraphEdge& e : g.edges) {
    if (e.reason.find("diagonal band") == std::string::npos) continue;
    ++band;
    EXPECT_FALSE(e.certified);
    EXPECT_FALSE(e.topology_certified);
    EXPECT_NE(e.reason.find("the band system: band box 1 of"), std::string::npos) << e.reason;
    EXPECT_NE(e.reason.find("the solve stopped (budget: its work cap, 100000000 units"), std::string::npos) << e.reason;
    EXPECT_EQ(g.vertices.at(static_cast<std::size_t>(e.from)).kind, GraphVertexKind::DiagonalMargin);
    EXPECT_EQ(g.vertices.at(static_cast<std::size_t>(e.to)).kind, GraphVertexKind::CurvatureContact);
    ASSERT_GE(e.samples.size(), 3u);
    double last_sep = 1e300;
    for (std::size_t i = 0; i < e.samples.size(); ++i) {
      const GraphSample& s = e.samples[i];
      ASSERT_EQ(s.robot_points.size(), 2u);
      for (std::size_t c = 0; c < 2; ++c) {
        const auto& p = s.robot_points[c];
        EXPECT_NEAR(p[0] * p[0] / (a * a) + p[1] * p[1] / (b * b), 1, 1e-10) << "edge " << e.id << " sample " << i;
        const Touch t = touch_at(s, c);
        EXPECT_LT(t.offset, 1e-10) << "edge " << e.id << " sample " << i;
        EXPECT_LT(std::abs(t.sine), 1e-9) << "edge " << e.id << " sample " << i;
        EXPECT_LT(t.cosine, 0);
      }
      const double sep = std::abs(std::remainder(s.contacts[1].v - s.contacts[0].v, P));
      EXPECT_LE(sep, last_sep * (1 + 1e-9)) << "the contacts do not approach each other at sample " << i;
      last_sep = sep;
    }
    EXPECT_EQ(last_sep, 0);
    // The certified placement check at the three interior samples a quarter, half and three
    // quarters along (the ends are the margin vertex and the merge point).
    ASSERT_EQ(e.placement.size(), 3u);
    for (std::size_t j = 0; j < 3; ++j) {
      EXPECT_EQ(e.placement[j].sample, static_cast<int>((e.samples.size() - 1) * (j + 1) / 4)) << "edge " << e.id;
      EXPECT_NE(e.placement[j].status, "collision") << e.placement[j].reason;
      proved += e.placement[j].status == "contact";
    }
  }
  EXPECT_GE(order4, 2u);
  EXPECT_EQ(band, g.stats.band_edges);
  EXPECT_GE(proved, 1u);
}

}  // namespace
}  // namespace kc
