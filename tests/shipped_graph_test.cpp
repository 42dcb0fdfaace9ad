// The rigid graph of every shipped scene (each slice), built under a short budget (a partial
// graph is checked as it is), and every edge sample verified independently of the graph code:
// - both claimed contacts touch: the robot point, moved, is the obstacle point (1e-10 of the
//   scene size), and for an implicit robot the point is on F = 0;
// - the configuration is free, by dense sampling: no obstacle point lies inside the moved robot
//   deeper than 1e-6 of the scene size, and no robot point lies inside a blob or outside a wall
//   by more than that (containment); the polygons' own chord error (sagitta) is added.
// No edge holds a sample the certified placement check proved in collision (such curves are cut
// or dropped; such band traces are not added), and none is marked "collision".
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "kcontact/app/scene.hpp"
#include "kcontact/graph/band_chain.hpp"
#include "kcontact/graph/rigid_graph.hpp"
#include "kcontact/kernel/self_check.hpp"
#include "shipped_scenes.hpp"

namespace kc {
namespace {

using Poly = std::vector<Vec2>;
using test::shipped_scenes;

Poly dense(const NurbsCurve& c, int n) {
  const double lo = c.domain_lo().to_double(), hi = c.domain_hi().to_double();
  Poly p;
  const int m = c.closed() ? n : n + 1;
  for (int i = 0; i < m; ++i) p.push_back(c.evaluate(lo + (hi - lo) * i / n));
  return p;
}

/// The polygon's own error: twice the largest distance between a segment's midpoint and the
/// curve point at the middle parameter (the chord's sagitta, to second order).
double sagitta(const NurbsCurve& c, int n) {
  const double lo = c.domain_lo().to_double(), hi = c.domain_hi().to_double();
  double s = 0;
  for (int i = 0; i < n; ++i) {
    const Vec2 a = c.evaluate(lo + (hi - lo) * i / n), b = c.evaluate(lo + (hi - lo) * (i + 1) / n);
    const Vec2 m = c.evaluate(lo + (hi - lo) * (i + 0.5) / n);
    s = std::max(s, std::hypot(m[0] - 0.5 * (a[0] + b[0]), m[1] - 0.5 * (a[1] + b[1])));
  }
  return 2 * s;
}

/// Parity of the crossings of the ray to +x: inside the closed polygon.
bool inside(const Poly& p, const Vec2& x) {
  bool in = false;
  for (std::size_t i = 0, j = p.size() - 1; i < p.size(); j = i++) {
    const Vec2& a = p[i];
    const Vec2& b = p[j];
    if ((a[1] > x[1]) != (b[1] > x[1]) && x[0] < (b[0] - a[0]) * (x[1] - a[1]) / (b[1] - a[1]) + a[0]) in = !in;
  }
  return in;
}

double distance_to(const Poly& p, bool closed, const Vec2& x) {
  double d = 1e300;
  const std::size_t n = closed ? p.size() : p.size() - 1;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& a = p[i];
    const Vec2& b = p[(i + 1) % p.size()];
    const double ex = b[0] - a[0], ey = b[1] - a[1], l2 = ex * ex + ey * ey;
    double t = l2 > 0 ? ((x[0] - a[0]) * ex + (x[1] - a[1]) * ey) / l2 : 0;
    t = std::clamp(t, 0.0, 1.0);
    d = std::min(d, std::hypot(x[0] - a[0] - t * ex, x[1] - a[1] - t * ey));
  }
  return d;
}

std::array<double, 4> bbox(const Poly& p) {
  std::array<double, 4> b{1e300, 1e300, -1e300, -1e300};
  for (const auto& x : p) b = {std::min(b[0], x[0]), std::min(b[1], x[1]), std::max(b[2], x[0]), std::max(b[3], x[1])};
  return b;
}

struct Obstacle {
  Poly points;
  bool closed = false;
  double area = 0;
  double sag = 0;  ///< the polygon's error (sagitta)
};

/// Robot point p moved by the sample's configuration.
Vec2 world(const GraphSample& s, const Vec2& p) {
  const double c = std::cos(s.q[2]), sn = std::sin(s.q[2]);
  return {c * p[0] - sn * p[1] + s.q[0], sn * p[0] + c * p[1] + s.q[1]};
}

Vec2 robot_frame(const GraphSample& s, const Vec2& w) {
  const double c = std::cos(s.q[2]), sn = std::sin(s.q[2]);
  const double dx = w[0] - s.q[0], dy = w[1] - s.q[1];
  return {c * dx + sn * dy, -sn * dx + c * dy};
}

/// Robot points against the closed obstacles: inside a blob or outside a wall, deeper than tol.
void expect_not_contained(const std::vector<Obstacle>& obs, const Poly& robot_world, double tol, const std::string& ctx) {
  for (std::size_t k = 0; k < obs.size(); ++k) {
    if (!obs[k].closed) continue;
    for (const auto& r : robot_world) {
      const bool in = inside(obs[k].points, r);
      if (in != (obs[k].area > 0)) continue;
      const double d = distance_to(obs[k].points, true, r);
      ASSERT_LE(d, tol + obs[k].sag) << ctx << ": a robot point (" << r[0] << ", " << r[1] << ") lies " << (in ? "inside" : "outside")
                        << " closed obstacle " << k << " by " << d;
    }
  }
}

TEST(ShippedScenes, EveryEdgeSampleTouchesTwiceAndIsFree) {
#ifdef KCONTACT_SANITIZED
  GTEST_SKIP() << "Release-only: nine scenes' graph builds take too long under ASan/UBSan";
#endif
  require_self_check();
  std::size_t total = 0;
  for (const std::string& path : shipped_scenes()) {
    const Scene scene = read_scene(path);
    const Robot& robot = scene.robot;
    const bool implicit = robot.kind == RobotKind::ImplicitBlend || robot.kind == RobotKind::ImplicitVolume;
    std::vector<Obstacle> obs;
    std::array<double, 4> sb{1e300, 1e300, -1e300, -1e300};
    for (const auto& o : scene.obstacles) {
      obs.push_back({dense(o, 1500), o.closed(), o.closed() ? o.signed_area() : 0.0, sagitta(o, 1500)});
      const auto b = bbox(obs.back().points);
      sb = {std::min(sb[0], b[0]), std::min(sb[1], b[1]), std::max(sb[2], b[2]), std::max(sb[3], b[3])};
    }
    const double scale = std::max({sb[2] - sb[0], sb[3] - sb[1], 1.0});
    const double touch = 1e-10 * scale, tol = 1e-6 * scale;
    for (std::size_t i = 0; i < robot.t_star.size(); ++i) {
      RigidGraphOptions o;
      o.t_star = robot.t_star[i];
      o.time_limit_seconds = 5;
      o.tuple_time_limit_seconds = 5;
      o.threads = 2;
      const Rational t = t_star_exact_at(robot, i);
      RigidGraph g;
      Poly robot_poly;                 // parametric: the robot curve, dense
      double robot_sag = 0;
      ImplicitRobotSlice slice;        // implicit
      std::vector<NurbsCurve> curve;  // parametric (0 or 1)
      if (implicit) {
        slice = implicit_slice_exact(robot, t);
        g = build_rigid_graph(slice, scene.obstacles, o);
      } else {
        curve.push_back(robot_curve_at(robot, t));
        robot_poly = dense(curve[0], 3000);
        robot_sag = sagitta(curve[0], 3000);
        g = build_rigid_graph(curve[0], scene.obstacles, o);
      }
      // Implicit robots: interior points (F < 0 at least tol deep, to first order) for containment.
      Poly interior;
      if (implicit) {
        const double x0 = slice.box[0].to_double(), y0 = slice.box[1].to_double();
        const double x1 = slice.box[2].to_double(), y1 = slice.box[3].to_double();
        for (int a = 0; a < 24; ++a)
          for (int b = 0; b < 24; ++b) {
            const double x = x0 + (x1 - x0) * (a + 0.5) / 24, y = y0 + (y1 - y0) * (b + 0.5) / 24;
            const auto f = slice.jet(x, y);
            if (f[0] < 0 && -f[0] > tol * std::hypot(f[1], f[2])) interior.push_back({x, y});
          }
      }
      std::size_t checked = 0;
      for (const auto& e : g.edges) {
        // A loop vertex is an arbitrary point of a closed loop: only a closed edge ends there (a
        // loop that is not free everywhere is cut where its free parts end).
        for (const int v : {e.from, e.to})
          EXPECT_TRUE(e.closed || g.vertices[static_cast<std::size_t>(v)].kind != GraphVertexKind::Loop)
              << path << " slice " << i << " edge " << e.id << " is open and ends at a loop vertex";
        for (const auto& c : e.placement)
          EXPECT_NE(c.status, "collision")
              << path << " slice " << i << " edge " << e.id << " sample " << c.sample << ": " << c.reason;
        EXPECT_NE(e.free_status, "collision") << path << " slice " << i << " edge " << e.id;
        for (std::size_t si = 0; si < e.samples.size(); ++si) {
          const GraphSample& s = e.samples[si];
          const std::string ctx = path + " slice " + std::to_string(i) + " edge " + std::to_string(e.id) + " sample " +
                                  std::to_string(si);
          ASSERT_EQ(s.contacts.size(), 2u) << ctx;
          ++checked;
          // 1. Both contacts touch.
          for (std::size_t k = 0; k < 2; ++k) {
            const GraphContact& c = s.contacts[k];
            const Vec2 d = scene.obstacles[static_cast<std::size_t>(c.obstacle)].evaluate(c.v);
            Vec2 p;
            if (implicit) {
              ASSERT_EQ(s.robot_points.size(), 2u) << ctx;
              p = s.robot_points[k];
              const auto f = slice.jet(p[0], p[1]);
              EXPECT_LE(std::abs(f[0]), touch * std::hypot(f[1], f[2])) << ctx << ": robot point off F = 0";
            } else {
              p = curve[0].evaluate(c.u);
            }
            const Vec2 w = world(s, p);
            EXPECT_LE(std::hypot(w[0] - d[0], w[1] - d[1]), touch) << ctx << ": contact " << k << " does not touch";
          }
          // 2. Free: no obstacle point inside the robot beyond tol.
          if (implicit) {
            const double x0 = slice.box[0].to_double(), y0 = slice.box[1].to_double();
            const double x1 = slice.box[2].to_double(), y1 = slice.box[3].to_double();
            for (std::size_t k = 0; k < obs.size(); ++k)
              for (const auto& w : obs[k].points) {
                const Vec2 p = robot_frame(s, w);
                if (p[0] < x0 || p[0] > x1 || p[1] < y0 || p[1] > y1) continue;
                const auto f = slice.jet(p[0], p[1]);
                ASSERT_FALSE(f[0] < 0 && -f[0] > tol * std::hypot(f[1], f[2]))
                    << ctx << ": obstacle " << k << " point (" << w[0] << ", " << w[1] << ") inside the robot";
              }
            Poly moved;
            for (const auto& p : interior) moved.push_back(world(s, p));
            expect_not_contained(obs, moved, tol, ctx);
          } else {
            Poly moved;
            for (const auto& p : robot_poly) moved.push_back(world(s, p));
            const auto rb = bbox(moved);
            for (std::size_t k = 0; k < obs.size(); ++k)
              for (const auto& w : obs[k].points) {
                if (w[0] < rb[0] || w[0] > rb[2] || w[1] < rb[1] || w[1] > rb[3] || !inside(moved, w)) continue;
                const double d = distance_to(moved, true, w);
                ASSERT_LE(d, tol + robot_sag) << ctx << ": obstacle " << k << " point (" << w[0] << ", " << w[1]
                                  << ") inside the robot by " << d;
              }
            Poly few;
            for (std::size_t r = 0; r < moved.size(); r += moved.size() / 16) few.push_back(moved[r]);
            expect_not_contained(obs, few, tol, ctx);
          }
          if (::testing::Test::HasFatalFailure()) return;
        }
      }
      std::printf("%s slice %zu: %s, %zu edges, %zu samples checked\n", path.c_str(), i, g.status.c_str(), g.edges.size(),
                  checked);
      total += checked;
    }
  }
  EXPECT_GT(total, 100u);
}

TEST(ShippedScenes, ChannelCurvesAlongTheDiagonalAreCertifiedAcrossTheCoversGaps) {
#ifdef KCONTACT_SANITIZED
  GTEST_SKIP() << "a 50 s graph build in Release: too slow under the sanitizers";
#endif
  // The channel at t = 1/2: quadratic floor and ceiling (C^1, their curvature jumps at the
  // knots). Next to a knot the curvature sum turns negative inside a contact's wider
  // neighbourhood; the set clipped to the contact's own pieces passes (edge_certify.cpp).
  // The robot rocks in the floor's and the ceiling's dips with its two contacts about 0.29
  // apart on it (cells of 0.25): the curves run along the diagonal, in and out of the cover's
  // staircase, and each passage through a gap is a gap edge (band_chain.hpp, certify_gap_trace).
  // Every edge with certified topology is proved free; the others are the traces to where the
  // contacts merge at a knot (checked below).
  require_self_check();
  const Scene scene = read_scene(std::string(KCONTACT_SCENES) + "/parametric-surface-channel.json");
  ASSERT_EQ(scene.robot.t_star.size(), 2u);
  RigidGraphOptions o;
  o.t_star = scene.robot.t_star[1];
  o.tuple_time_limit_seconds = 0;
  const NurbsCurve robot = robot_curve_at(scene.robot, t_star_exact_at(scene.robot, 1));
  const RigidGraph g = build_rigid_graph(robot, scene.obstacles, o);
  EXPECT_EQ(g.status, "complete");
  const RigidTwoContactBuilder b(robot, scene.obstacles);
  const double P = b.robot_period().to_double();
  const Rational cell = Rational(o.diagonal_margin) * b.robot_period();
  std::size_t gaps = 0, knots = 0, topology = 0;
  const GraphEdge* gap_edge = nullptr;
  for (const auto& e : g.edges) {
    if (e.reason.find("ends where the contacts merge at a C^1 knot of the obstacle, traced in double") != std::string::npos) {
      // The curves that leave the dips' sides merge their contacts at a knot: the robot
      // osculates the piece on one side there (diagonal_band.cpp, knot_osculation), checked
      // here with NurbsCurve's one-sided curvatures. Traced in double, not certified.
      ++knots;
      EXPECT_FALSE(e.topology_certified);
      EXPECT_FALSE(e.certified);
      const GraphVertex& v = g.vertices.at(static_cast<std::size_t>(e.to));
      EXPECT_EQ(v.kind, GraphVertexKind::CurvatureContact);
      EXPECT_FALSE(v.certified);
      const GraphContact& c = v.at.contacts.at(0);
      const NurbsCurve& o = scene.obstacles.at(static_cast<std::size_t>(c.obstacle));
      EXPECT_EQ(c.v, std::round(c.v)) << "the merge is at a knot (the floor's and ceiling's are integers)";
      const double kr = robot.curvature(c.u);
      const double side = std::min(std::abs(kr + o.curvature(c.v - 1e-9)), std::abs(kr + o.curvature(c.v + 1e-9)));
      EXPECT_LT(side, 1e-6) << "vertex " << v.id << ": the robot does not osculate either piece";
      const double ct = std::cos(v.at.q[2]), st = std::sin(v.at.q[2]);
      const Vec2 p = robot.evaluate(c.u), d = o.evaluate(c.v);
      EXPECT_LT(std::hypot(ct * p[0] - st * p[1] + v.at.q[0] - d[0], st * p[0] + ct * p[1] + v.at.q[1] - d[1]), 1e-12);
      const Vec2 rs = robot.derivatives(c.u, 1)[1], ds = o.derivatives(c.v, 1)[1];
      const Vec2 rt{ct * rs[0] - st * rs[1], st * rs[0] + ct * rs[1]};
      EXPECT_LT(std::abs(rt[0] * ds[1] - rt[1] * ds[0]), 1e-9 * std::hypot(rs[0], rs[1]) * std::hypot(ds[0], ds[1]));
      EXPECT_LT(rt[0] * ds[0] + rt[1] * ds[1], 0) << "anti-parallel tangents";
      continue;
    }
    ++topology;
    EXPECT_TRUE(e.topology_certified) << "edge " << e.id << ": " << e.reason;
    EXPECT_TRUE(e.certified) << "edge " << e.id << ": " << e.reason;
    EXPECT_EQ(e.free_status, "certified") << "edge " << e.id;
    if (e.reason.rfind("across a gap of the diagonal cover", 0) != 0) continue;
    ++gaps;
    gap_edge = &e;
    for (const int end : {e.from, e.to})
      EXPECT_EQ(g.vertices[static_cast<std::size_t>(end)].kind, GraphVertexKind::DiagonalMargin) << "edge " << e.id;
    // Inside the band (the robot contacts within 2 h), the obstacle contacts apart.
    for (const auto& s : e.samples) {
      double du = std::abs(s.contacts[0].u - s.contacts[1].u);
      du = std::min(du, P - du);
      EXPECT_LT(du, 2 * cell.to_double() * (1 + 1e-9)) << "edge " << e.id;
      EXPECT_GT(std::abs(s.contacts[0].v - s.contacts[1].v), 0.05) << "edge " << e.id;
    }
  }
  EXPECT_EQ(gaps, 4u);
  EXPECT_EQ(topology, 20u);
  EXPECT_EQ(knots, 6u);
  ASSERT_NE(gap_edge, nullptr);
  // The gap certification refuses what it cannot prove: the edge's samples as a trace are
  // certified again; with one contact's obstacle parameter moved onto the other's range, or the
  // trace passing through a covered cell pair, they are refused.
  std::vector<ContactPoint> trace;
  for (const auto& s : gap_edge->samples)
    trace.push_back({s.contacts[0].u, s.contacts[0].v, s.contacts[1].u, s.contacts[1].v, s.q[2]});
  CurveSolverOptions so = o.solver;
  so.max_boxes = o.band_max_boxes;
  const int k = gap_edge->samples.front().contacts[0].obstacle;
  const BandChain again = certify_gap_trace(b, k, trace, cell, so);
  EXPECT_TRUE(again.why.empty()) << again.why;
  ASSERT_GE(again.points.size(), 2u);
  EXPECT_LT(std::abs(again.points.back()[4] - trace.back()[4]), 1e-7);
  std::vector<ContactPoint> overlap = trace;  // (the end: an interior point would cross a knot first)
  overlap.front()[1] = trace[trace.size() / 2][3];
  const BandChain refused = certify_gap_trace(b, k, overlap, cell, so);
  EXPECT_TRUE(refused.points.empty());
  EXPECT_NE(refused.why.find("are not apart"), std::string::npos) << refused.why;
  // A point between the ends with contact 2 moved 1.5 cells away from contact 1 (the robot
  // contacts are about 0.29 apart, cells of 0.25: one cell apart): it lies in a pair of robot
  // cells two or more apart, which the cover solves.
  std::vector<ContactPoint> longer = trace;
  ContactPoint off = trace[trace.size() - 2];
  off[2] += 1.5 * cell.to_double() * (std::remainder(off[2] - off[0], P) > 0 ? 1 : -1);
  longer.insert(longer.end() - 1, off);
  const BandChain covered = certify_gap_trace(b, k, longer, cell, so);
  EXPECT_TRUE(covered.points.empty());
  EXPECT_NE(covered.why.find("lies in a pair of cells the cover solves"), std::string::npos) << covered.why;
}

}  // namespace
}  // namespace kc
