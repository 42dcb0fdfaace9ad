// The deformable contact systems (contact/deformable_contact.hpp), t an unknown, against
// references built without them: the exact surfaces and blends they come from, the rigid
// builders at a fixed t (exact equality of the polynomials), and the growing ellipse in a box,
// whose 3- and 4-contact configurations are known in closed form.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "kcontact/app/scene.hpp"
#include "kcontact/bezier/rotation.hpp"
#include "kcontact/contact/curvature_contact.hpp"
#include "kcontact/contact/deformable_contact.hpp"
#include "kcontact/kernel/error.hpp"
#include "kcontact/solver/curve_solver.hpp"
#include "kcontact/solver/zero_dim_solver.hpp"
#include "test_curves.hpp"
#include "test_support.hpp"

namespace kc {
namespace {

using test_curves::ellipse;
using test_curves::q;
using test_curves::segment;
using RPoly = BernsteinPoly<Rational>;

// ---- the growing ellipse in a box ----------------------------------------------------------
// Robot: the blend of the ellipses (2, 1) and (3, 3/2) (same rational parametrisation), i.e. the
// ellipse with a(t) = 2 + t, b(t) = 1 + t / 2. Walls: y = -2, x = 5/2, y = 2, x = -5/2 (solid
// outside). Touching y = +-2: a^2 sin^2 theta + b^2 cos^2 theta = 4 with the centre at y = 0;
// touching x = 5/2: centre x = 5/2 - sqrt(a^2 cos^2 theta + b^2 sin^2 theta). All four walls:
// a^2 + b^2 = 41/4 (b = sqrt(41/20)) and sin^2 theta = (4 - b^2) / (3 b^2).

double a_of(double t) { return 2 + t; }
double b_of(double t) { return 1 + t / 2; }

std::vector<NurbsCurve> box_walls() {
  return {segment({q(3), q(-2)}, {q(-3), q(-2)}), segment({q(5, 2), q(3)}, {q(5, 2), q(-3)}),
          segment({q(-3), q(2)}, {q(3), q(2)}), segment({q(-5, 2), q(-3)}, {q(-5, 2), q(3)})};
}
/// The robot's outward normal (world) at its contact with wall k.
const double kWallNormal[4][2] = {{0, -1}, {1, 0}, {0, 1}, {-1, 0}};

NurbsCurve ellipse_at(double t) {
  // The blend at t in double (for the reference's robot parameters only).
  const NurbsCurve e0 = ellipse(q(2), q(1)), e1 = ellipse(q(3), q(3, 2));
  std::vector<RPoint> pts;
  for (std::size_t i = 0; i < e0.points().size(); ++i)
    pts.push_back({Rational((1 - t) * e0.points()[i][0].to_double() + t * e1.points()[i][0].to_double()),
                   Rational((1 - t) * e0.points()[i][1].to_double() + t * e1.points()[i][1].to_double())});
  return NurbsCurve(2, e0.knots(), pts, e0.weights(), true);
}

/// The robot parameter u where the ellipse at t has local point p (Newton on |C(u) - p|^2 from
/// the best of 4000 samples).
double robot_parameter(const NurbsCurve& c, const std::array<double, 2>& p) {
  const double lo = c.domain_lo().to_double(), hi = c.domain_hi().to_double();
  double best = lo, bd = 1e300;
  for (int i = 0; i < 4000; ++i) {
    const double u = lo + (hi - lo) * (i + 0.5) / 4000;
    const Vec2 x = c.evaluate(u);
    const double d = std::hypot(x[0] - p[0], x[1] - p[1]);
    if (d < bd) bd = d, best = u;
  }
  for (int it = 0; it < 50; ++it) {
    const auto d = c.derivatives(best, 2);
    const double ex = d[0][0] - p[0], ey = d[0][1] - p[1];
    const double g = ex * d[1][0] + ey * d[1][1];
    const double h = d[1][0] * d[1][0] + d[1][1] * d[1][1] + ex * d[2][0] + ey * d[2][1];
    best -= g / h;
  }
  return best;
}

/// A reference contact of the ellipse (centre (cx, 0), angle theta, deformation t) with wall k.
struct RefContact {
  double u = 0, v = 0;
  int piece = 0;
  std::array<double, 2> local{}, world{};
};

RefContact reference_contact(double t, double theta, double cx, int k, const std::vector<RationalBezierPiece>& pieces) {
  const double a = a_of(t), b = b_of(t);
  const double c = std::cos(theta), s = std::sin(theta);
  const double nx = kWallNormal[k][0], ny = kWallNormal[k][1];
  const double lx = c * nx + s * ny, ly = -s * nx + c * ny;  // R(-theta) n
  const double den = std::sqrt(a * a * lx * lx + b * b * ly * ly);
  RefContact r;
  r.local = {a * a * lx / den, b * b * ly / den};
  r.world = {cx + c * r.local[0] - s * r.local[1], s * r.local[0] + c * r.local[1]};
  r.u = robot_parameter(ellipse_at(t), r.local);
  for (std::size_t i = 0; i < pieces.size(); ++i)
    if (r.u >= pieces[i].u0.to_double() && r.u <= pieces[i].u1.to_double()) r.piece = static_cast<int>(i);
  // The walls run from their first to their last point over v in [0, 1].
  const NurbsCurve wall = box_walls()[static_cast<std::size_t>(k)];
  const Vec2 p0 = wall.evaluate(0), p1 = wall.evaluate(1);
  r.v = ((r.world[0] - p0[0]) * (p1[0] - p0[0]) + (r.world[1] - p0[1]) * (p1[1] - p0[1])) /
        ((p1[0] - p0[0]) * (p1[0] - p0[0]) + (p1[1] - p0[1]) * (p1[1] - p0[1]));
  return r;
}

/// sys on the sub-box (clamped to its box).
PolySystem<Rational> restricted(PolySystem<Rational> sys, const std::vector<std::array<double, 2>>& b) {
  for (std::size_t i = 0; i < sys.box.size(); ++i) {
    const Rational lo = std::max(sys.box[i].first, Rational(b[i][0])), hi = std::min(sys.box[i].second, Rational(b[i][1]));
    EXPECT_TRUE(lo < hi) << "unknown " << sys.names[i];
    sys.box[i] = {lo, hi};
  }
  for (auto& e : sys.equations) e = e.restrict_to_box(sys.box);
  for (auto& c : sys.conditions) c.poly = c.poly.restrict_to_box(sys.box);
  return sys;
}

std::vector<std::array<double, 2>> around(const std::vector<double>& x, double h) {
  std::vector<std::array<double, 2>> b;
  for (double v : x) b.push_back({v - h, v + h});
  return b;
}

NurbsCurve growing_blend_at(const Rational& t) {
  const NurbsCurve e0 = ellipse(q(2), q(1)), e1 = ellipse(q(3), q(3, 2));
  std::vector<RPoint> pts;
  for (std::size_t i = 0; i < e0.points().size(); ++i)
    pts.push_back({(Rational(1) - t) * e0.points()[i][0] + t * e1.points()[i][0],
                   (Rational(1) - t) * e0.points()[i][1] + t * e1.points()[i][1]});
  return NurbsCurve(2, e0.knots(), pts, e0.weights(), true);
}

const double kB4 = std::sqrt(41.0 / 20.0);  // b at the 4-contact configuration
const double kT4 = 2 * (kB4 - 1);
const double kTheta4 = std::asin(std::sqrt((4 - kB4 * kB4) / (3 * kB4 * kB4)));

// ---- patches --------------------------------------------------------------------------------

TEST(DeformablePatches, SurfacePatchesAreTheSurfaceExactly) {
  // A rational surface of degree (2, 2) with interior knots in both directions.
  std::vector<std::vector<RPoint>> pts;
  std::vector<std::vector<Rational>> ws;
  for (int i = 0; i < 5; ++i) {
    pts.emplace_back();
    ws.emplace_back();
    for (int j = 0; j < 4; ++j) {
      pts.back().push_back({q(3 * i - j * j, 2), q(i * i - 2 * j + 1, 3)});
      ws.back().push_back(q(2 + (i + j) % 3, 2));
    }
  }
  std::array<std::vector<Rational>, 2> knots;
  knots[0] = {q(0), q(0), q(0), q(1, 3), q(1), q(3, 2), q(3, 2), q(3, 2)};
  knots[1] = {q(0), q(0), q(0), q(2, 5), q(1), q(1), q(1)};
  const NurbsSurface s({2, 2}, knots, pts, ws);
  const auto patches = surface_patches(s);
  ASSERT_EQ(patches.size(), 6u);  // 3 u-spans x 2 t-spans
  int checked = 0;
  for (const auto& p : patches) {
    EXPECT_EQ(p.degree_u, 2);
    EXPECT_EQ(p.degree_t, 2);
    for (int i = 0; i <= 4; ++i)
      for (int j = 0; j <= 4; ++j) {
        const Rational u = p.u0 + (p.u1 - p.u0) * q(i, 4), t = p.t0 + (p.t1 - p.t0) * q(j, 4);
        const RPoint got = p.evaluate_exact(u, t);
        const auto want = s.curve_at(t).evaluate_as<Rational>(u);
        ASSERT_EQ(got[0], want[0]) << "u = " << u.str() << ", t = " << t.str();
        ASSERT_EQ(got[1], want[1]) << "u = " << u.str() << ", t = " << t.str();
        ++checked;
      }
  }
  EXPECT_EQ(checked, 150);
}

TEST(DeformablePatches, BlendsAreTheBlendedCurvesExactly) {
  // Equal weights (degree 1 in t) and different weights (the product form, degree 4 in u).
  const NurbsCurve e0 = ellipse(q(2), q(1)), e1 = ellipse(q(3), q(3, 2), q(1, 2));
  std::vector<RPoint> pts = e1.points();
  std::vector<Rational> w(pts.size(), q(1));
  const NurbsCurve poly1(2, e1.knots(), pts, w, true);  // same knots, weights all 1
  for (const NurbsCurve* c1 : {&e1, &poly1}) {
    const auto patches = blend_patches(e0, *c1);
    ASSERT_EQ(patches.size(), 4u);
    EXPECT_EQ(patches.front().degree_u, c1 == &e1 ? 2 : 4);
    for (const auto& p : patches)
      for (int i = 0; i <= 3; ++i)
        for (int j = 0; j <= 3; ++j) {
          const Rational u = p.u0 + (p.u1 - p.u0) * q(i, 3), t = q(j, 3);
          const auto a = e0.evaluate_as<Rational>(u), b = c1->evaluate_as<Rational>(u);
          const RPoint got = p.evaluate_exact(u, t);
          ASSERT_EQ(got[0], (Rational(1) - t) * a[0] + t * b[0]);
          ASSERT_EQ(got[1], (Rational(1) - t) * a[1] + t * b[1]);
        }
  }
  EXPECT_THROW(blend_patches(e0, segment({q(0), q(0)}, {q(1), q(0)})), DomainError);
}

TEST(DeformablePatches, ShippedScenesGiveTheirRobotsExactly) {
  const Scene ps = read_scene(std::string(KCONTACT_SCENES) + "/parametric-surface-channel.json");
  const auto patches = robot_patches(ps.robot);
  ASSERT_FALSE(patches.empty());
  for (const auto& p : patches)
    for (const Rational& t : {p.t0, (p.t0 + p.t1) / Rational(2), p.t1}) {
      const NurbsCurve c = robot_curve_at(ps.robot, t);
      for (int i = 0; i <= 2; ++i) {
        const Rational u = p.u0 + (p.u1 - p.u0) * q(i, 2);
        const auto want = c.evaluate_as<Rational>(u);
        const RPoint got = p.evaluate_exact(u, t);
        ASSERT_EQ(got[0], want[0]);
        ASSERT_EQ(got[1], want[1]);
      }
    }
  for (const char* name : {"implicit-blend-split.json", "implicit-volume-room.json"}) {
    const Scene is = read_scene(std::string(KCONTACT_SCENES) + "/" + name);
    const ImplicitRobotFamily f = implicit_family_exact(is.robot);
    for (const Rational& t : {q(0), q(1, 3), q(1)}) {
      const ImplicitRobotSlice a = f.slice(t), b = implicit_slice_exact(is.robot, t);
      ASSERT_EQ(a.terms.size(), b.terms.size()) << name;
      for (std::size_t k = 0; k < a.terms.size(); ++k) {
        EXPECT_EQ(a.terms[k].i, b.terms[k].i);
        EXPECT_EQ(a.terms[k].j, b.terms[k].j);
        EXPECT_EQ(a.terms[k].c, b.terms[k].c) << name;
      }
    }
    EXPECT_THROW(robot_patches(is.robot), DomainError);
  }
  EXPECT_THROW(implicit_family_exact(ps.robot), DomainError);
}

// ---- the parametric systems -----------------------------------------------------------------

TEST(DeformableContact, AtAFixedTTheSystemIsTheRigidOneExactly) {
  // K = 3 contacts, both charts: every equation and condition of the deformable system at
  // t = t* equals the rigid system of the robot at t* (exact rationals at 40 points).
  const auto walls = box_walls();
  const DeformableContactBuilder def(blend_patches(ellipse(q(2), q(1)), ellipse(q(3), q(3, 2))), walls);
  const Rational ts = q(3, 7);
  const RigidTwoContactBuilder rigid(growing_blend_at(ts), walls);
  int compared = 0;
  for (int chart = 0; chart < 2; ++chart) {
    const std::vector<DeformableContactRef> dc = {{0, {0, 0}}, {1, {1, 0}}, {3, {2, 0}}};
    const std::vector<RigidTwoContactBuilder::RigidContactRef> rc = {{0, {0, 0}}, {1, {1, 0}}, {3, {2, 0}}};
    const PolySystem<Rational> ds = def.build(dc, chart), rs = rigid.build_rigid(rc, chart);
    ASSERT_EQ(ds.num_unknowns(), 8);
    ASSERT_EQ(ds.equations.size(), 7u);
    ASSERT_EQ(rs.equations.size(), 7u);
    ASSERT_EQ(ds.conditions.size(), rs.conditions.size());
    for (int n = 0; n < 40; ++n) {
      std::vector<Rational> x;
      for (int i = 0; i < 7; ++i) {
        const auto& b = rs.box[static_cast<std::size_t>(i)];
        x.push_back(b.first + (b.second - b.first) * q((n * 7 + i * 3) % 17 + 1, 19));
      }
      std::vector<Rational> xt = x;
      xt.push_back(ts);
      for (std::size_t e = 0; e < 7; ++e) {
        ASSERT_EQ(ds.equations[e].evaluate(xt), rs.equations[e].evaluate(x)) << "equation " << e << ", chart " << chart;
        ++compared;
      }
      for (std::size_t c = 0; c < rs.conditions.size(); ++c)
        ASSERT_EQ(ds.conditions[c].poly.evaluate(xt), rs.conditions[c].poly.evaluate(x));
    }
  }
  EXPECT_EQ(compared, 560);
}

/// At a random rational point x of the rigid system's box: every equation and condition of the
/// deformable system at (x, t) equals the rigid one at x (rapidcheck assertions).
void same_at_random_point(const PolySystem<Rational>& ds, const PolySystem<Rational>& rs, const Rational& t) {
  RC_ASSERT(ds.equations.size() == rs.equations.size());
  RC_ASSERT(ds.conditions.size() == rs.conditions.size());
  std::vector<Rational> x;
  for (const auto& b : rs.box) x.push_back(b.first + (b.second - b.first) * *test::gen_unit_rational());
  std::vector<Rational> xt = x;
  xt.push_back(t);
  for (std::size_t e = 0; e < rs.equations.size(); ++e) RC_ASSERT(ds.equations[e].evaluate(xt) == rs.equations[e].evaluate(x));
  for (std::size_t c = 0; c < rs.conditions.size(); ++c)
    RC_ASSERT(ds.conditions[c].poly.evaluate(xt) == rs.conditions[c].poly.evaluate(x));
}

// Random blends (ellipses of random axes and centres, equal weights), random t, pieces,
// charts and points: the deformable system at t equals the rigid one of the robot at t.
TEST(DeformableContact, PropertyAtRandomTTheSystemIsTheRigidOne) {
  const auto walls = box_walls();
  test::check_property("deformable = rigid at t", 200, [&] {
    auto dim = [](int code) { return q(4 + code % 9, 4); };  // 1 .. 3
    const int codes = *rc::gen::inRange(0, 1 << 20);
    const Rational a0 = dim(codes), b0 = dim(codes >> 4), a1 = dim(codes >> 8), b1 = dim(codes >> 12);
    const Rational cx = q((codes >> 16) % 5 - 2, 4);
    const NurbsCurve e0 = ellipse(a0, b0, cx), e1 = ellipse(a1, b1, -cx);
    const Rational t = *test::gen_open_unit_rational();
    std::vector<RPoint> pts;
    for (std::size_t i = 0; i < e0.points().size(); ++i)
      pts.push_back({(Rational(1) - t) * e0.points()[i][0] + t * e1.points()[i][0],
                     (Rational(1) - t) * e0.points()[i][1] + t * e1.points()[i][1]});
    const NurbsCurve at_t(2, e0.knots(), pts, e0.weights(), true);
    const DeformableContactBuilder def(blend_patches(e0, e1), walls);
    const RigidTwoContactBuilder rigid(at_t, walls);
    const int chart = *rc::gen::inRange(0, 2);
    std::vector<DeformableContactRef> dc;
    std::vector<RigidTwoContactBuilder::RigidContactRef> rc_;
    for (int i = 0; i < 3; ++i) {
      const int piece = *rc::gen::inRange(0, 4), wall = *rc::gen::inRange(0, 4);
      dc.push_back({piece, {wall, 0}});
      rc_.push_back({piece, {wall, 0}});
    }
    const PolySystem<Rational> ds = def.build(dc, chart), rs = rigid.build_rigid(rc_, chart);
    same_at_random_point(ds, rs, t);
  });
}

TEST(DeformableContact, TheGrowingEllipseTouchesAllFourWallsWhereTheClosedFormSays) {
  const auto walls = box_walls();
  const DeformableContactBuilder def(blend_patches(ellipse(q(2), q(1)), ellipse(q(3), q(3, 2))), walls);
  const auto pieces = ellipse(q(2), q(1)).bezier_pieces();
  int found = 0;
  for (double theta : {kTheta4, -kTheta4, std::numbers::pi - kTheta4, kTheta4 - std::numbers::pi}) {
    std::vector<DeformableContactRef> contacts;
    std::vector<double> guess;
    std::vector<RefContact> refs;
    for (int k = 0; k < 4; ++k) {
      const RefContact r = reference_contact(kT4, theta, 0, k, pieces);
      contacts.push_back({r.piece, {k, 0}});
      guess.push_back(r.u);
      guess.push_back(r.v);
      refs.push_back(r);
    }
    const ChartPoint cp = theta_to_chart(theta);
    guess.push_back(cp.s);
    guess.push_back(kT4);
    const PolySystem<Rational> sys = restricted(def.build(contacts, cp.chart), around(guess, 1e-5));
    ASSERT_EQ(sys.equations.size(), 10u);
    const SolveResult r = solve_zero_dim(sys.cast<Interval>());
    ASSERT_EQ(r.status, SolveStatus::Complete);
    ASSERT_EQ(r.roots.size(), 1u) << "theta = " << theta;
    const RootBox& root = r.roots.front();
    EXPECT_EQ(root.status, RootStatus::CertifiedUnique) << root.reason;
    EXPECT_NEAR(root.value[9], kT4, 1e-12);
    EXPECT_NEAR(chart_to_theta(cp.chart, root.value[8]), theta, 1e-12);
    for (int k = 0; k < 4; ++k) {
      EXPECT_NEAR(root.value[static_cast<std::size_t>(2 * k)], refs[static_cast<std::size_t>(k)].u, 1e-9) << "wall " << k;
      EXPECT_NEAR(root.value[static_cast<std::size_t>(2 * k + 1)], refs[static_cast<std::size_t>(k)].v, 1e-12) << "wall " << k;
    }
    const DeformableConfiguration c = def.configuration(contacts, cp.chart, root.value);
    EXPECT_NEAR(c.x, 0, 1e-12);
    EXPECT_NEAR(c.y, 0, 1e-12);
    EXPECT_NEAR(c.t, kT4, 1e-12);
    ++found;
  }
  EXPECT_EQ(found, 4);
}

TEST(DeformableContact, TheThreeContactCurveFollowsTheClosedForm) {
  // Bottom, right and top walls for t in [1/2, 3/5]: one certified arc from t = 1/2 to t = 3/5
  // whose samples satisfy a^2 sin^2 + b^2 cos^2 = 4 and x = 5/2 - sqrt(5 b^2 - 4).
  const auto walls = box_walls();
  const DeformableContactBuilder def(blend_patches(ellipse(q(2), q(1)), ellipse(q(3), q(3, 2))), walls);
  const auto pieces = ellipse(q(2), q(1)).bezier_pieces();
  const int kw[3] = {0, 1, 2};
  std::vector<std::array<double, 2>> box(8, {1e300, -1e300});
  std::vector<DeformableContactRef> contacts;
  for (int n = 0; n <= 40; ++n) {
    const double t = 0.5 + 0.1 * n / 40, b = b_of(t);
    const double theta = std::asin(std::sqrt((4 - b * b) / (3 * b * b)));
    const double cx = 2.5 - std::sqrt(5 * b * b - 4);
    std::vector<double> x;
    for (int i = 0; i < 3; ++i) {
      const RefContact r = reference_contact(t, theta, cx, kw[i], pieces);
      if (n == 0) contacts.push_back({r.piece, {kw[i], 0}});
      ASSERT_EQ(r.piece, contacts[static_cast<std::size_t>(i)].patch) << "a contact changes piece: widen the test's setup";
      x.push_back(r.u);
      x.push_back(r.v);
    }
    x.push_back(theta_to_chart(theta).s);
    x.push_back(t);
    for (std::size_t i = 0; i < 8; ++i) box[i] = {std::min(box[i][0], x[i] - 2e-3), std::max(box[i][1], x[i] + 2e-3)};
  }
  box[7] = {0.5, 0.6};
  const PolySystem<Rational> sys = restricted(def.build(contacts, 0, q(1, 2), q(3, 5)), box);
  ASSERT_EQ(sys.equations.size(), 7u);
  CurveSolverOptions o;
  o.max_boxes = 20000;
  const CurveSolveResult r = solve_curve(sys.cast<Interval>(), o);
  ASSERT_EQ(r.status, CurveStatus::Complete);
  ASSERT_EQ(r.edges.size(), 1u);
  const CurveEdge& e = r.edges.front();
  EXPECT_TRUE(e.certified);
  std::vector<double> ends{r.vertices[static_cast<std::size_t>(e.from)].point[7], r.vertices[static_cast<std::size_t>(e.to)].point[7]};
  std::sort(ends.begin(), ends.end());
  EXPECT_NEAR(ends[0], 0.5, 1e-12);
  EXPECT_NEAR(ends[1], 0.6, 1e-12);
  ASSERT_GE(e.samples.size(), 10u);
  for (const auto& x : e.samples) {
    const double t = x[7], theta = chart_to_theta(0, x[6]), a = a_of(t), b = b_of(t);
    const double sn = std::sin(theta), cs = std::cos(theta);
    EXPECT_NEAR(a * a * sn * sn + b * b * cs * cs, 4, 1e-10) << "t = " << t;
    const DeformableConfiguration c = def.configuration(contacts, 0, x);
    EXPECT_NEAR(c.x, 2.5 - std::sqrt(5 * b * b - 4), 1e-10);
    EXPECT_NEAR(c.y, 0, 1e-10);
  }
}

TEST(DeformableContact, MergedTerminalAddsTheRigidOrderFourConditions) {
  // At t = t*, the K and M equations of the merged terminal are the rigid order-4 system of the
  // robot at t* (exact), and its side-condition set adds k_S k_D < 0.
  const NurbsCurve wall = ellipse(q(3), q(2), q(0), q(0), false);
  const std::vector<NurbsCurve> obstacles = {wall, segment({q(-3), q(-5, 2)}, {q(3), q(-5, 2)})};
  const DeformableContactBuilder def(blend_patches(ellipse(q(2), q(1)), ellipse(q(3), q(3, 2))), obstacles);
  const Rational ts = q(2, 9);
  const auto rpieces = growing_blend_at(ts).bezier_pieces();
  const auto opieces = wall.bezier_pieces();
  const std::vector<DeformableContactRef> contacts = {{1, {0, 2}}, {3, {1, 0}}};
  const PolySystem<Rational> m = def.build_merged_terminal(contacts, 0), plain = def.build(contacts, 0);
  ASSERT_EQ(m.num_unknowns(), 6);
  ASSERT_EQ(m.equations.size(), 6u);
  ASSERT_EQ(m.conditions.size(), plain.conditions.size() + 1);
  const PolySystem<Rational> rigid = build_curvature_contact(rpieces[1], opieces[2]);
  for (int n = 0; n < 30; ++n) {
    const Rational u = m.box[0].first + (m.box[0].second - m.box[0].first) * q(n % 11 + 1, 13);
    const Rational v = m.box[1].first + (m.box[1].second - m.box[1].first) * q((3 * n) % 7 + 1, 9);
    std::vector<Rational> x(6, Rational(0));
    x[0] = u;
    x[1] = v;
    x[5] = ts;
    EXPECT_EQ(m.equations[4].evaluate(x), rigid.equations[0].evaluate({u, v}));
    EXPECT_EQ(m.equations[5].evaluate(x), rigid.equations[1].evaluate({u, v}));
  }
  // A straight piece as contact 1 has no order-4 system.
  EXPECT_THROW(def.build_merged_terminal({{3, {1, 0}}, {1, {0, 2}}}, 0), DomainError);
}

TEST(DeformableContact, MergedTerminalWhereAnOrderFourContactMeetsALine) {
  // Reference in closed form: at each t, the growing ellipse's order-4 contact with the elliptic
  // wall (3, 2) nearest the wall's top right (test_curves::ellipse_reference), the robot placed
  // there, and its lowest point y_min(t). The line y = y_min(1/8) then touches it at t = 1/8 (the
  // order-4 contacts exist for t below about 0.22): the 6 x 6 terminal system has its root there.
  const double tm = 0.125;
  const double A = 3, B = 2;
  struct Placed {
    double phi, psi, theta, cx, cy, ymin;
  };
  auto placed = [&](double t) {
    const double a = a_of(t), b = b_of(t);
    const auto ref = test_curves::ellipse_reference(a, b, A, B);
    Placed p{};
    double best = -2;
    for (const auto& e : ref)
      if (std::cos(e.psi) > 0 && std::sin(e.psi) > best) best = std::sin(e.psi), p.phi = e.phi, p.psi = e.psi;
    EXPECT_GT(best, -2) << "no order-4 contact at t = " << t;
    const double sx = -a * std::sin(p.phi), sy = b * std::cos(p.phi);      // robot tangent (counter-clockwise)
    const double dx = A * std::sin(p.psi), dy = -B * std::cos(p.psi);      // wall tangent (clockwise)
    p.theta = std::remainder(std::atan2(dy, dx) + std::numbers::pi - std::atan2(sy, sx), 2 * std::numbers::pi);
    const double c = std::cos(p.theta), sn = std::sin(p.theta);
    const double px = a * std::cos(p.phi), py = b * std::sin(p.phi);
    p.cx = A * std::cos(p.psi) - (c * px - sn * py);
    p.cy = B * std::sin(p.psi) - (sn * px + c * py);
    p.ymin = p.cy - std::sqrt(a * a * sn * sn + b * b * c * c);
    return p;
  };
  const Placed p = placed(tm);
  const Rational y_line(p.ymin);
  const NurbsCurve wall = ellipse(q(3), q(2), q(0), q(0), false);
  const NurbsCurve line = segment({q(3), y_line}, {q(-3), y_line});
  const DeformableContactBuilder def(blend_patches(ellipse(q(2), q(1)), ellipse(q(3), q(3, 2))), {wall, line});
  const auto rpieces = ellipse(q(2), q(1)).bezier_pieces();
  const auto wpieces = wall.bezier_pieces();
  auto piece_of = [](const std::vector<RationalBezierPiece>& ps, double u) {
    for (std::size_t i = 0; i < ps.size(); ++i)
      if (u >= ps[i].u0.to_double() && u <= ps[i].u1.to_double()) return static_cast<int>(i);
    return -1;
  };
  const NurbsCurve robot = ellipse_at(tm);
  const double a = a_of(tm), b = b_of(tm), c = std::cos(p.theta), sn = std::sin(p.theta);
  const double u1 = robot_parameter(robot, {a * std::cos(p.phi), b * std::sin(p.phi)});
  const double v1 = robot_parameter(wall, {A * std::cos(p.psi), B * std::sin(p.psi)});
  // The lowest point: outward normal R(-theta) (0, -1) in the robot's frame.
  const double lx = -sn, ly = -c, den = std::sqrt(a * a * lx * lx + b * b * ly * ly);
  const std::array<double, 2> low{a * a * lx / den, b * b * ly / den};
  const double u2 = robot_parameter(robot, low);
  const double wx = p.cx + c * low[0] - sn * low[1];
  const double v2 = (3 - wx) / 6;
  const ChartPoint cp = theta_to_chart(p.theta);
  const std::vector<DeformableContactRef> contacts = {{piece_of(rpieces, u1), {0, piece_of(wpieces, v1)}},
                                                      {piece_of(rpieces, u2), {1, 0}}};
  ASSERT_GE(contacts[0].patch, 0);
  ASSERT_GE(contacts[0].obstacle.piece, 0);
  ASSERT_GE(contacts[1].patch, 0);
  const PolySystem<Rational> sys =
      restricted(def.build_merged_terminal(contacts, cp.chart), around({u1, v1, u2, v2, cp.s, tm}, 1e-5));
  const SolveResult r = solve_zero_dim(sys.cast<Interval>());
  ASSERT_EQ(r.status, SolveStatus::Complete);
  ASSERT_EQ(r.roots.size(), 1u);
  const RootBox& root = r.roots.front();
  EXPECT_EQ(root.status, RootStatus::CertifiedUnique) << root.reason;
  EXPECT_NEAR(root.value[5], tm, 1e-9);
  EXPECT_NEAR(chart_to_theta(cp.chart, root.value[4]), p.theta, 1e-9);
  EXPECT_NEAR(root.value[0], u1, 1e-8);
  EXPECT_NEAR(root.value[1], v1, 1e-8);
  EXPECT_NEAR(root.value[2], u2, 1e-8);
  const DeformableConfiguration q4 = def.configuration(contacts, cp.chart, root.value);
  EXPECT_NEAR(q4.x, p.cx, 1e-9);
  EXPECT_NEAR(q4.y, p.cy, 1e-9);
  // The same box without the order-4 conditions is a 2-contact family (4 equations, 6 unknowns):
  // the terminal is what pins it.
  EXPECT_EQ(def.build(contacts, cp.chart).equations.size(), 4u);
}

TEST(DeformableContact, BadInputIsRejected) {
  const DeformableContactBuilder def(blend_patches(ellipse(q(2), q(1)), ellipse(q(3), q(3, 2))), box_walls());
  EXPECT_THROW(def.build({{0, {0, 0}}}, 0), DomainError);                    // one contact
  EXPECT_THROW(def.build({{0, {0, 0}}, {1, {1, 0}}}, 2), DomainError);       // chart
  EXPECT_THROW(def.build({{0, {0, 0}}, {9, {1, 0}}}, 0), DomainError);       // patch
  EXPECT_THROW(def.build({{0, {0, 0}}, {1, {7, 0}}}, 0), DomainError);       // obstacle
  EXPECT_THROW(def.build({{0, {0, 0}}, {1, {1, 0}}}, 0, q(2), q(3)), DomainError);  // t range outside
  EXPECT_THROW(def.build({{0, {0, 0}}, {1, {1, 0}}}, 0, q(3, 4), q(1, 4)), DomainError);  // reversed
  EXPECT_THROW(def.configuration({{0, {0, 0}}, {1, {1, 0}}}, 0, {0, 0, 0}), DomainError);
  EXPECT_THROW(DeformableContactBuilder({}, box_walls()), DomainError);
  RobotPatch bad;
  bad.degree_u = 2;
  bad.degree_t = 1;
  bad.u0 = q(0);
  bad.u1 = q(1);
  bad.t0 = q(0);
  bad.t1 = q(1);
  bad.hpoints.assign(5, {q(0), q(0), q(1)});
  EXPECT_THROW(DeformableContactBuilder({bad}, box_walls()), DomainError);
  // Patches on disjoint t-spans share no t.
  RobotPatch a = blend_patches(ellipse(q(2), q(1)), ellipse(q(3), q(3, 2)))[0], b = a;
  a.t1 = q(1, 2);
  b.t0 = q(1, 2);
  const DeformableContactBuilder split({a, b}, box_walls());
  EXPECT_THROW(split.build({{0, {0, 0}}, {1, {1, 0}}}, 0), DomainError);
}

// ---- the implicit systems -------------------------------------------------------------------

/// x^2 + 4 y^2 - (2 + t)^2: the same growing ellipse (a = 2 + t, b = a / 2), box [-4, 4]^2.
ImplicitRobotFamily growing_implicit() {
  ImplicitRobotFamily f;
  f.terms = {{2, 0, 0, q(1)}, {0, 2, 0, q(4)}, {0, 0, 0, q(-4)}, {0, 0, 1, q(-4)}, {0, 0, 2, q(-1)}};
  f.box = {q(-4), q(-4), q(4), q(4)};
  return f;
}

TEST(ImplicitDeformable, AtAFixedTTheSystemIsTheRigidOneExactly) {
  const auto walls = box_walls();
  const ImplicitDeformableBuilder def(growing_implicit(), walls);
  const Rational ts = q(5, 8);
  const ImplicitContactBuilder rigid(growing_implicit().slice(ts), walls);
  int compared = 0;
  for (int chart = 0; chart < 2; ++chart) {
    const ImplicitContactTuple tuple{{{0, 0}, {1, 0}, {2, 0}}, chart, {}};
    const PolySystem<Rational> ds = def.build(tuple), rs = rigid.build(tuple);
    ASSERT_EQ(ds.num_unknowns(), 7);
    ASSERT_EQ(ds.equations.size(), 6u);
    ASSERT_EQ(ds.conditions.size(), rs.conditions.size());
    for (int n = 0; n < 40; ++n) {
      std::vector<Rational> x;
      for (int i = 0; i < 6; ++i) {
        const auto& b = rs.box[static_cast<std::size_t>(i)];
        x.push_back(b.first + (b.second - b.first) * q((n * 5 + i * 7) % 23 + 1, 25));
      }
      std::vector<Rational> xt = x;
      xt.push_back(ts);
      for (std::size_t e = 0; e < 6; ++e) {
        ASSERT_EQ(ds.equations[e].evaluate(xt), rs.equations[e].evaluate(x)) << "equation " << e;
        ++compared;
      }
      for (std::size_t c = 0; c < rs.conditions.size(); ++c)
        ASSERT_EQ(ds.conditions[c].poly.evaluate(xt), rs.conditions[c].poly.evaluate(x));
    }
  }
  EXPECT_EQ(compared, 480);
}

// Random families V = sum c x^i y^j t^k (total degree <= 3 in x, y; degree <= 2 in t) with a
// negative constant, random t, obstacles, charts and points: the deformable system at t equals
// the rigid one of the slice at t.
TEST(ImplicitDeformable, PropertyAtRandomTTheSystemIsTheRigidOne) {
  const auto walls = box_walls();
  test::check_property("implicit deformable = rigid at t", 100, [&] {
    ImplicitRobotFamily f;
    f.box = {q(-4), q(-4), q(4), q(4)};
    f.terms.push_back({0, 0, 0, q(-4)});
    f.terms.push_back({2, 0, 0, q(1)});  // degree 2 in (x, y) at every t
    for (int n = 0; n < 5; ++n) {
      const int i = *rc::gen::inRange(0, 4), j = *rc::gen::inRange(0, 4 - i), k = *rc::gen::inRange(0, 3);
      if (i + j == 0 || (i == 2 && j == 0 && k == 0)) continue;
      bool dup = false;
      for (const auto& e : f.terms) dup = dup || (e.i == i && e.j == j && e.k == k);
      if (!dup) f.terms.push_back({i, j, k, *test::gen_small_rational()});
    }
    const Rational t = *test::gen_open_unit_rational();
    const ImplicitRobotSlice slice = f.slice(t);
    RC_PRE(slice.degree() == [&] {
      int d = 0;
      for (const auto& e : f.terms) d = std::max(d, e.i + e.j);
      return d;
    }());  // the slice keeps the family's degree (else the homogenising powers differ)
    const ImplicitDeformableBuilder def(f, walls);
    const ImplicitContactBuilder rigid(slice, walls);
    ImplicitContactTuple tuple;
    tuple.chart = *rc::gen::inRange(0, 2);
    // Three distinct walls, in a random cyclic order.
    const int first = *rc::gen::inRange(0, 4), skip = *rc::gen::inRange(1, 4);
    for (int c = 0, w = first; c < 3; ++c, w = (w + 1) % 4) {
      if (w == (first + skip) % 4) w = (w + 1) % 4;
      tuple.obstacles.push_back({w, 0});
    }
    const PolySystem<Rational> ds = def.build(tuple), rs = rigid.build(tuple);
    same_at_random_point(ds, rs, t);
  });
}

TEST(ImplicitDeformable, TheGrowingEllipseTouchesAllFourWallsWhereTheClosedFormSays) {
  const auto walls = box_walls();
  const ImplicitDeformableBuilder def(growing_implicit(), walls);
  const auto pieces = ellipse(q(2), q(1)).bezier_pieces();
  int found = 0;
  for (double theta : {kTheta4, -kTheta4, std::numbers::pi - kTheta4, kTheta4 - std::numbers::pi}) {
    const ChartPoint cp = theta_to_chart(theta);
    ImplicitContactTuple tuple{{{0, 0}, {1, 0}, {2, 0}, {3, 0}}, cp.chart, {}};
    std::vector<RefContact> refs;
    for (int k = 0; k < 4; ++k) refs.push_back(reference_contact(kT4, theta, 0, k, pieces));
    // v1 X1 Y1 v2 v3 v4 s t
    const std::vector<double> guess{refs[0].v, refs[0].local[0], refs[0].local[1], refs[1].v, refs[2].v, refs[3].v, cp.s, kT4};
    const PolySystem<Rational> sys = restricted(def.build(tuple), around(guess, 1e-5));
    ASSERT_EQ(sys.equations.size(), 8u);
    const SolveResult r = solve_zero_dim(sys.cast<Interval>());
    ASSERT_EQ(r.status, SolveStatus::Complete);
    ASSERT_EQ(r.roots.size(), 1u) << "theta = " << theta;
    const RootBox& root = r.roots.front();
    EXPECT_EQ(root.status, RootStatus::CertifiedUnique) << root.reason;
    EXPECT_NEAR(root.value[7], kT4, 1e-12);
    EXPECT_NEAR(chart_to_theta(cp.chart, root.value[6]), theta, 1e-12);
    EXPECT_NEAR(root.value[1], refs[0].local[0], 1e-12);
    EXPECT_NEAR(root.value[2], refs[0].local[1], 1e-12);
    const DeformableConfiguration c = def.configuration(tuple, root.value);
    EXPECT_NEAR(c.x, 0, 1e-12);
    EXPECT_NEAR(c.y, 0, 1e-12);
    ++found;
  }
  EXPECT_EQ(found, 4);
}

TEST(ImplicitDeformable, BadInputIsRejected) {
  const ImplicitDeformableBuilder def(growing_implicit(), box_walls());
  EXPECT_THROW(def.build({{{0, 0}}, 0, {}}), DomainError);
  EXPECT_THROW(def.build({{{0, 0}, {1, 0}}, 0, {}}, q(1, 2), q(1, 2)), DomainError);
  EXPECT_THROW(def.build({{{0, 0}, {1, 0}}, 0, {}}, q(-1), q(1, 2)), DomainError);
  EXPECT_THROW(def.build({{{0, 0}, {5, 0}}, 0, {}}), DomainError);
  ImplicitRobotFamily flat;
  flat.terms = {{0, 0, 1, q(1)}};
  flat.box = {q(-1), q(-1), q(1), q(1)};
  EXPECT_THROW(ImplicitDeformableBuilder(flat, box_walls()), DomainError);
  // Walls too far apart for the robot (radius 4 sqrt 2) to touch both.
  const ImplicitDeformableBuilder far(growing_implicit(), {segment({q(-100), q(0)}, {q(-100), q(1)}), segment({q(100), q(1)}, {q(100), q(0)})});
  EXPECT_THROW(far.build({{{0, 0}, {1, 0}}, 0, {}}), DomainError);
}

}  // namespace
}  // namespace kc
