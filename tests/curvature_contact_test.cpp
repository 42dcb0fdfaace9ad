// Order-4 (curvature-derivative) contacts of the rigid robot (contact/curvature_contact.hpp)
// against references computed without the Bernstein system: the ellipse's curvature in closed
// form, and Newton on kappa and dkappa/dsigma in double for B-spline curves.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "kcontact/contact/curvature_contact.hpp"
#include "kcontact/kernel/error.hpp"
#include "test_curves.hpp"

namespace kc {
namespace {

using test_curves::ell_dkappa;
using test_curves::ell_kappa;
using test_curves::AnglePair;
using test_curves::ellipse;
using test_curves::ellipse_reference;
using test_curves::q;
using test_curves::segment;


double wrap2pi(double a) {
  a = std::fmod(a, 2 * std::numbers::pi);
  return a < 0 ? a + 2 * std::numbers::pi : a;
}

double angle_distance(double x, double y) { return std::abs(std::remainder(x - y, 2 * std::numbers::pi)); }

TEST(CurvatureContact, EllipseInsideAnEllipticWallMatchesTheClosedForm) {
  const double a = 2, b = 1, A = 3, B = 2;
  const NurbsCurve robot = ellipse(q(2), q(1));
  const NurbsCurve wall = ellipse(q(3), q(2), q(0), q(0), /*ccw=*/false);
  const RigidTwoContactBuilder builder(robot, {wall});
  const CurvatureContactResult r = find_curvature_contacts(builder);
  EXPECT_EQ(r.status, "complete");
  EXPECT_TRUE(r.undecided.empty()) << r.undecided.front().reason;
  const auto ref = ellipse_reference(a, b, A, B);
  ASSERT_FALSE(ref.empty());  // curvature ranges [1/2, 2] and [2/9, 3/4] overlap
  ASSERT_EQ(r.contacts.size(), ref.size());
  for (const CurvatureContact& c : r.contacts) {
    EXPECT_TRUE(c.certified) << c.reason;
    const Vec2 p = robot.evaluate(c.u), d = wall.evaluate(c.v);
    const double phi = wrap2pi(std::atan2(p[1] / b, p[0] / a)), psi = wrap2pi(std::atan2(d[1] / B, d[0] / A));
    bool matched = false;
    for (const AnglePair& e : ref)
      matched = matched || (angle_distance(e.phi, phi) < 1e-8 && angle_distance(e.psi, psi) < 1e-8);
    EXPECT_TRUE(matched) << "order-4 contact at phi " << phi << ", psi " << psi << " is not in the reference";
    // The reported curvature is the robot's and equals minus the wall's.
    EXPECT_NEAR(c.kappa, ell_kappa(a, b, phi), 1e-9);
    EXPECT_NEAR(c.kappa, -wall.curvature(c.v), 1e-9);
    // The configuration touches: the robot point goes to the wall point, tangents anti-parallel.
    const double ct = std::cos(c.q.theta), st = std::sin(c.q.theta);
    EXPECT_NEAR(ct * p[0] - st * p[1] + c.q.x, d[0], 1e-12);
    EXPECT_NEAR(st * p[0] + ct * p[1] + c.q.y, d[1], 1e-12);
    const auto ts = robot.derivatives(c.u, 1)[1], td = wall.derivatives(c.v, 1)[1];
    const double rx = ct * ts[0] - st * ts[1], ry = st * ts[0] + ct * ts[1];
    EXPECT_LT(rx * td[0] + ry * td[1], 0);
    EXPECT_NEAR((rx * td[1] - ry * td[0]) / (std::hypot(rx, ry) * std::hypot(td[0], td[1])), 0, 1e-12);
  }
}

/// The placed robot's distance to the obstacle along the contact normal, h(sigma), vanishes to
/// order 4: h(2 e) / h(e) is near 16 (order 3 would give 8, order 2 gives 4).
TEST(CurvatureContact, TheHeightFunctionVanishesToOrderFour) {
  const NurbsCurve robot = ellipse(q(2), q(1));
  const NurbsCurve wall = ellipse(q(3), q(2), q(0), q(0), false);
  const CurvatureContactResult r = find_curvature_contacts(RigidTwoContactBuilder(robot, {wall}));
  ASSERT_FALSE(r.contacts.empty());
  for (const CurvatureContact& c : r.contacts) {
    const double ct = std::cos(c.q.theta), st = std::sin(c.q.theta);
    const auto dv = wall.derivatives(c.v, 1);
    const double speed = std::hypot(dv[1][0], dv[1][1]);
    const Vec2 tangent{dv[1][0] / speed, dv[1][1] / speed}, normal{-tangent[1], tangent[0]};
    // h at robot arc length e: the placed robot point's offset from the wall, measured along the
    // wall's normal at the wall point with the same tangential coordinate (Newton on v).
    auto h = [&](double e) {
      const auto du = robot.derivatives(c.u, 1);
      const double uu = c.u + e / std::hypot(du[1][0], du[1][1]);
      const Vec2 p = robot.evaluate(uu);
      const Vec2 w{ct * p[0] - st * p[1] + c.q.x, st * p[0] + ct * p[1] + c.q.y};
      double v = c.v;
      for (int it = 0; it < 50; ++it) {
        const auto d = wall.derivatives(v, 1);
        const double f = (d[0][0] - w[0]) * tangent[0] + (d[0][1] - w[1]) * tangent[1];
        v -= f / (d[1][0] * tangent[0] + d[1][1] * tangent[1]);
      }
      const Vec2 d = wall.evaluate(v);
      return (w[0] - d[0]) * normal[0] + (w[1] - d[1]) * normal[1];
    };
    for (double e : {2e-2, -2e-2}) {
      const double ratio = h(2 * e) / h(e);
      EXPECT_NEAR(ratio, 16, 1.5) << "order-4 contact at u " << c.u << ": h(" << e << ") = " << h(e);
    }
  }
}

/// The closed periodic uniform B-spline of the given degree over the control polygon `pts`
/// (wrapped: C^(degree - 1) everywhere, also at the seam).
NurbsCurve periodic(int degree, std::vector<RPoint> pts) {
  for (int i = 0; i < degree; ++i) pts.push_back(pts[static_cast<std::size_t>(i)]);
  std::vector<Rational> k;
  for (std::size_t i = 0; i < pts.size() + static_cast<std::size_t>(degree) + 1; ++i) k.push_back(Rational(static_cast<long>(i)));
  return NurbsCurve(degree, k, pts, {}, true);
}

TEST(CurvatureContact, ConvexAgainstConvexHasNone) {
  const CurvatureContactResult r =
      find_curvature_contacts(RigidTwoContactBuilder(ellipse(q(2), q(1)), {ellipse(q(3), q(2), q(10), q(0))}));
  EXPECT_EQ(r.status, "complete");
  EXPECT_TRUE(r.contacts.empty());
  EXPECT_TRUE(r.undecided.empty());
  EXPECT_EQ(r.pairs, 16u);
}

TEST(CurvatureContact, StraightPiecesNeedAFlatPoint) {
  // An ellipse has no flat point: nothing against a segment.
  const CurvatureContactResult r =
      find_curvature_contacts(RigidTwoContactBuilder(ellipse(q(2), q(1)), {segment({q(5), q(-3)}, {q(-5), q(-3)})}));
  EXPECT_TRUE(r.contacts.empty());
  EXPECT_TRUE(r.undecided.empty()) << r.undecided.front().reason;
  EXPECT_EQ(r.pairs_straight, 4u);
  // A periodic quadratic robot whose first piece is straight (three collinear control points):
  // flat against the segment along a whole piece, reported as degenerate.
  const NurbsCurve stadium = periodic(2, {{q(0), q(0)}, {q(2), q(0)}, {q(4), q(0)}, {q(4), q(2)}, {q(0), q(2)}});
  ASSERT_GT(stadium.signed_area(), 0);
  const CurvatureContactResult s =
      find_curvature_contacts(RigidTwoContactBuilder(stadium, {segment({q(5), q(-3)}, {q(-5), q(-3)})}));
  EXPECT_EQ(s.pairs_degenerate, 1u);
  EXPECT_EQ(s.pairs_straight, 4u);
  EXPECT_FALSE(s.notes.empty());
  EXPECT_TRUE(s.contacts.empty());
}

/// kappa and dkappa/dsigma of a curve in double (NurbsCurve's own derivatives).
double dkappa_ds(const NurbsCurve& c, double u) {
  const auto d = c.derivatives(u, 1);
  return c.curvature_derivative(u) / std::hypot(d[1][0], d[1][1]);
}

TEST(CurvatureContact, CubicSplinesMatchNewtonInDouble) {
  // A non-convex closed cubic robot and a wavy open cubic obstacle (polynomial pieces).
  const NurbsCurve robot = periodic(3, {{q(0), q(0)}, {q(2), q(-1)}, {q(4), q(0)}, {q(5), q(2)}, {q(3), q(1)},
                                       {q(2), q(3)}, {q(0), q(3)}, {q(-1), q(1)}});
  ASSERT_GT(robot.signed_area(), 0);
  // Right to left: the solid below.
  const std::vector<RPoint> op = {{q(8), q(-4)}, {q(5), q(-2)}, {q(2), q(-6)}, {q(-1), q(-1)}, {q(-4), q(-5)}, {q(-6), q(-2)}};
  const NurbsCurve obstacle(3, {q(0), q(0), q(0), q(0), q(1), q(2), q(3), q(3), q(3), q(3)}, op, {}, false);
  const RigidTwoContactBuilder builder(robot, {obstacle});
  const CurvatureContactResult r = find_curvature_contacts(builder);
  EXPECT_EQ(r.status, "complete");
  for (const auto& c : r.undecided) ADD_FAILURE() << c.reason;
  // Every reported contact satisfies the conditions in double.
  for (const CurvatureContact& c : r.contacts) {
    EXPECT_NEAR(robot.curvature(c.u) + obstacle.curvature(c.v), 0, 1e-8 * (1 + std::abs(c.kappa)));
    EXPECT_NEAR(dkappa_ds(robot, c.u) - dkappa_ds(obstacle, c.v), 0, 1e-7 * (1 + std::abs(c.dkappa)));
  }
  // Newton from a grid finds nothing the solver missed.
  const double ulo = robot.domain_lo().to_double(), uhi = robot.domain_hi().to_double();
  const double vlo = obstacle.domain_lo().to_double(), vhi = obstacle.domain_hi().to_double();
  auto G = [&](double u, double v) -> std::array<double, 2> {
    return {robot.curvature(u) + obstacle.curvature(v), dkappa_ds(robot, u) - dkappa_ds(obstacle, v)};
  };
  std::size_t newton_roots = 0;
  for (int i = 0; i < 60; ++i)
    for (int j = 0; j < 30; ++j) {
      double u = ulo + (uhi - ulo) * (i + 0.5) / 60, v = vlo + (vhi - vlo) * (j + 0.5) / 30;
      bool ok = false;
      for (int it = 0; it < 60; ++it) {
        const double hu = 1e-6, hv = 1e-6;
        const auto g = G(u, v), gu = G(u + hu, v), gv = G(u, v + hv);
        const double a = (gu[0] - g[0]) / hu, b = (gv[0] - g[0]) / hv, c = (gu[1] - g[1]) / hu, d = (gv[1] - g[1]) / hv;
        const double det = a * d - b * c;
        if (!(std::abs(det) > 1e-300)) break;
        const double du = (d * g[0] - b * g[1]) / det, dv = (a * g[1] - c * g[0]) / det;
        u -= du, v -= dv;
        if (!(u > ulo && u < uhi && v > vlo && v < vhi)) break;
        if (std::abs(du) + std::abs(dv) < 1e-13) {
          ok = std::abs(G(u, v)[0]) < 1e-9 && std::abs(G(u, v)[1]) < 1e-8;
          break;
        }
      }
      if (!ok) continue;
      ++newton_roots;
      bool found = false;
      for (const CurvatureContact& c : r.contacts) found = found || (std::abs(c.u - u) < 1e-6 && std::abs(c.v - v) < 1e-6);
      EXPECT_TRUE(found) << "Newton root u " << u << ", v " << v << " (start " << i << ", " << j << ") not reported";
    }
  EXPECT_GT(newton_roots, 0u);
  EXPECT_FALSE(r.contacts.empty());
}

/// Theta-extreme points of the rigid 2-contact curves (RigidTwoContactBuilder::build_theta_extreme):
/// the ellipse (2, 1) touching the line y = -3/2 (solid below) and the convex blob
/// (x / 3)^2 + ((y - 7/2) / 2)^2 <= 1 above it. Theta is stationary where the blob's tangent is
/// parallel to the line, at its bottom point (0, 3/2): there the robot's vertical width is 3, so
/// 4 sin^2 theta + cos^2 theta = 9/4 (sin^2 theta = 5/12), y = 0, and the robot's top support
/// point lies at x = 0: x = -(a^2 - b^2) sin theta cos theta / (3/2).
TEST(ThetaExtreme, EllipseBetweenALineAndABlobMatchesTheClosedForm) {
  const RigidTwoContactBuilder builder(ellipse(q(2), q(1)), {segment({q(6), q(-3, 2)}, {q(-6), q(-3, 2)}), ellipse(q(3), q(2), q(0), q(7, 2))});
  struct Found {
    double x, y, theta;
  };
  std::vector<Found> found;
  std::size_t unresolved = 0;
  for (const TwoContactTuple& t : builder.candidate_tuples()) {
    if (t.obstacle_1.curve == t.obstacle_2.curve) continue;  // theta-extremes between the two obstacles
    const PolySystem<Rational> sys = builder.build_theta_extreme(t);
    SolverOptions o;
    o.tolerance = 1e-12;
    const SolveResult r = solve_zero_dim<Interval>(sys.cast<Interval>(), o);
    ASSERT_EQ(r.status, SolveStatus::Complete) << to_string(t);
    for (const RootBox& root : r.roots) {
      if (root.status != RootStatus::CertifiedUnique) {
        ++unresolved;
        continue;
      }
      const RigidConfiguration c = builder.configuration(t, root.value);
      bool dup = false;
      for (const Found& f : found) dup = dup || (std::abs(f.x - c.x) + std::abs(f.y - c.y) + angle_distance(f.theta, c.theta) < 1e-9);
      if (!dup) found.push_back({c.x, c.y, c.theta});
    }
  }
  EXPECT_EQ(unresolved, 0u);
  const double t0 = std::asin(std::sqrt(5.0 / 12.0));
  std::vector<double> thetas = {t0, -t0, std::numbers::pi - t0, t0 - std::numbers::pi};
  ASSERT_EQ(found.size(), thetas.size());
  for (double th : thetas) {
    const double x = -3 * std::sin(th) * std::cos(th) / 1.5;
    bool matched = false;
    for (const Found& f : found) matched = matched || (angle_distance(f.theta, th) < 1e-10 && std::abs(f.x - x) < 1e-10 && std::abs(f.y) < 1e-10);
    EXPECT_TRUE(matched) << "theta " << th << ", x " << x;
  }
  // Two parallel segments: every point of their 2-contact curves is theta-extreme.
  const RigidTwoContactBuilder lines(ellipse(q(2), q(1)), {segment({q(6), q(-3, 2)}, {q(-6), q(-3, 2)}), segment({q(-6), q(3, 2)}, {q(6), q(3, 2)})});
  for (const TwoContactTuple& t : lines.candidate_tuples())
    if (t.obstacle_1.curve != t.obstacle_2.curve) {
      EXPECT_THROW(lines.build_theta_extreme(t), DomainError);
    }
}

TEST(CurvatureContact, BadInput) {
  const RigidTwoContactBuilder builder(ellipse(q(2), q(1)), {ellipse(q(3), q(2), q(0), q(0), false)});
  CurvatureContactOptions o;
  o.max_boxes = 0;
  EXPECT_THROW(find_curvature_contacts(builder, o), DomainError);
  o.max_boxes = 10;
  o.time_limit_seconds = -1;
  EXPECT_THROW(find_curvature_contacts(builder, o), DomainError);
  EXPECT_THROW(build_curvature_contact(builder.robot_piece(0), segment({q(0), q(0)}, {q(1), q(0)}).bezier_pieces()[0]),
               DomainError);
  // A tiny budget stops with status budget, never a silent complete answer.
  o.time_limit_seconds = 0;
  o.max_boxes = 5;
  const CurvatureContactResult r = find_curvature_contacts(builder, o);
  EXPECT_EQ(r.status, "budget");
}

// ---- implicit robots ------------------------------------------------------------------------

/// x^2 / a^2 + y^2 / b^2 - 1 times a^2 b^2, in the box [-3, 3]^2.
ImplicitRobotSlice implicit_ellipse(long a, long b) {
  ImplicitRobotSlice r;
  r.terms = {{2, 0, q(b * b)}, {0, 2, q(a * a)}, {0, 0, q(-a * a * b * b)}};
  r.box = {q(-3), q(-3), q(3), q(3)};
  return r;
}

TEST(ImplicitCurvatureContact, EllipseInsideAnEllipticWallMatchesTheClosedForm) {
  // The implicit ellipse (2, 1) has the same order-4 contacts with the wall as the parametric one:
  // the reference's eccentric anomalies, its curvature and d kappa / d sigma.
  const double a = 2, b = 1, A = 3, B = 2;
  const NurbsCurve wall = ellipse(q(3), q(2), q(0), q(0), /*ccw=*/false);
  const ImplicitContactBuilder builder(implicit_ellipse(2, 1), {wall});
  const ImplicitCurvatureContactResult r = find_implicit_curvature_contacts(builder);
  EXPECT_EQ(r.status, "complete");
  EXPECT_TRUE(r.undecided.empty()) << r.undecided.front().reason;
  const auto ref = ellipse_reference(a, b, A, B);
  ASSERT_EQ(r.contacts.size(), ref.size());
  for (const ImplicitCurvatureContact& c : r.contacts) {
    EXPECT_TRUE(c.certified) << c.reason;
    EXPECT_NEAR(c.X * c.X / (a * a) + c.Y * c.Y / (b * b), 1, 1e-12);
    const Vec2 d = wall.evaluate(c.v);
    const double phi = wrap2pi(std::atan2(c.Y / b, c.X / a)), psi = wrap2pi(std::atan2(d[1] / B, d[0] / A));
    bool matched = false;
    for (const AnglePair& e : ref)
      matched = matched || (angle_distance(e.phi, phi) < 1e-8 && angle_distance(e.psi, psi) < 1e-8);
    EXPECT_TRUE(matched) << "order-4 contact at phi " << phi << ", psi " << psi << " is not in the reference";
    EXPECT_NEAR(c.kappa, ell_kappa(a, b, phi), 1e-9);
    EXPECT_NEAR(c.dkappa, ell_dkappa(a, b, phi), 1e-8);
    EXPECT_NEAR(c.kappa, -wall.curvature(c.v), 1e-9);
    // The configuration touches with anti-parallel tangents.
    const double ct = std::cos(c.q.theta), st = std::sin(c.q.theta);
    EXPECT_NEAR(ct * c.X - st * c.Y + c.q.x, d[0], 1e-12);
    EXPECT_NEAR(st * c.X + ct * c.Y + c.q.y, d[1], 1e-12);
    const double tx = -c.Y / (b * b), ty = c.X / (a * a);  // (-F_Y, F_X) / 2
    const double rx = ct * tx - st * ty, ry = st * tx + ct * ty;
    const auto td = wall.derivatives(c.v, 1)[1];
    EXPECT_LT(rx * td[0] + ry * td[1], 0);
    EXPECT_NEAR((rx * td[1] - ry * td[0]) / (std::hypot(rx, ry) * std::hypot(td[0], td[1])), 0, 1e-12);
  }
}

TEST(ImplicitCurvatureContact, StraightPiecesAndConvexBlobsHaveNone) {
  // A segment needs a flat point of the ellipse (none: excluded); a convex blob outside has no
  // kappa_F = -kappa_D.
  const ImplicitContactBuilder builder(implicit_ellipse(2, 1),
                                       {segment({q(-4), q(-2)}, {q(4), q(-2)}), ellipse(q(3), q(2), q(10), q(0))});
  const ImplicitCurvatureContactResult r = find_implicit_curvature_contacts(builder);
  EXPECT_EQ(r.status, "complete");
  EXPECT_TRUE(r.contacts.empty());
  EXPECT_TRUE(r.undecided.empty()) << r.undecided.front().reason;
  EXPECT_EQ(r.pieces, 5u);
  EXPECT_EQ(r.pieces_straight, 1u);
  EXPECT_THROW(build_implicit_curvature_contact(builder.robot(), builder.obstacle_piece({0, 0})), DomainError);
  // A budget of 5 boxes stops the search.
  CurvatureContactOptions o;
  o.max_boxes = 5;
  const ImplicitContactBuilder walled(implicit_ellipse(2, 1), {ellipse(q(3), q(2), q(0), q(0), false)});
  EXPECT_EQ(find_implicit_curvature_contacts(walled, o).status, "budget");
}

}  // namespace
}  // namespace kc
