// The certified placement check over a moving configuration (contact/swept_placement.hpp), on
// sweeps whose answer is known in closed form, and against the exact one-configuration check
// (check_placement) at configurations of the swept set.
#include <gtest/gtest.h>
#include <rapidcheck.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "kcontact/contact/placement.hpp"
#include "kcontact/contact/swept_implicit_placement.hpp"
#include "kcontact/contact/swept_placement.hpp"
#include "kcontact/kernel/error.hpp"
#include "test_curves.hpp"
#include "test_support.hpp"

namespace kc {
namespace {

using test_curves::ellipse;
using test_curves::q;
using test_curves::extreme_u;
using test_curves::lines;
using test_curves::parameter_at_angle;
using test_curves::segment;


/// The translation x from x0 to x1 at height y, no rotation: exact linear model.
SweptConfiguration slide(double x0, double x1, double y) {
  SweptConfiguration s;
  s.x = {Interval(x0), Interval(x1)};
  s.y = {Interval(y), Interval(y)};
  s.c = {Interval(1.0), Interval(1.0)};
  s.s = {Interval(0.0), Interval(0.0)};
  return s;
}

/// The rotation theta = th0 + p (th1 - th0) with x, y fixed: cos and sin as their chords plus
/// the chord error bound (|f''| <= 1: (dtheta)^2 / 8), folded into both ends.
SweptConfiguration turn(double x, double y, double th0, double th1) {
  const double e = (th1 - th0) * (th1 - th0) / 8 + 1e-15;
  SweptConfiguration s;
  s.x = {Interval(x), Interval(x)};
  s.y = {Interval(y), Interval(y)};
  s.c = {Interval(std::cos(th0) - e, std::cos(th0) + e), Interval(std::cos(th1) - e, std::cos(th1) + e)};
  s.s = {Interval(std::sin(th0) - e, std::sin(th0) + e), Interval(std::sin(th1) - e, std::sin(th1) + e)};
  return s;
}

struct EllipseBetweenLines : ::testing::Test {
  NurbsCurve robot = ellipse(q(2), q(1));
  std::vector<NurbsCurve> obstacles = lines(q(1));
  double ub = extreme_u(robot, 1.4, 2.8, false), ut = extreme_u(robot, 0.0, 1.4, true);
  /// The two contacts of the slide x in [x0, x1] (bottom: v = (4 - x) / 8, top: v = (x + 4) / 8).
  std::vector<SweptNeighbourhood> contacts(double x0, double x1, double du, double dv) const {
    return {{0, ub - du, ub + du, (4 - x1) / 8 - dv, (4 - x0) / 8 + dv},
            {1, ut - du, ut + du, (x0 + 4) / 8 - dv, (x1 + 4) / 8 + dv}};
  }
};

TEST_F(EllipseBetweenLines, SlidingAlongTheTwoContactLineIsProved) {
  // The ellipse of width 2 slides between y = -1 and y = 1: the true 2-contact curve.
  const SweptPlacement sp(robot, obstacles);
  const auto r = sp.check(slide(-1, 1, 0), contacts(-1, 1, 0.02, 0.005));
  EXPECT_TRUE(r.proved) << r.reason;
  EXPECT_GT(r.boxes, 0u);
}

TEST_F(EllipseBetweenLines, ASlideBelowTheContactsCrossesTheLine) {
  // 1e-3 lower, the ellipse crosses y = -1 at x = +-sqrt(8e-3) from its bottom: outside the
  // neighbourhoods (|du| 0.02 of the parameter, about 0.04 in x), so the exclusion cannot pass.
  const SweptPlacement sp(robot, obstacles);
  const auto r = sp.check(slide(-1, 1, -1e-3), contacts(-1, 1, 0.02, 0.005));
  EXPECT_FALSE(r.proved);
  EXPECT_NE(r.reason.find("outside the neighbourhoods"), std::string::npos) << r.reason;
  EXPECT_FALSE(r.narrower_may_help);  // a true crossing: shorter segments do not help
}

TEST_F(EllipseBetweenLines, AThirdObstacleInTheWayIsNotExcluded) {
  // A vertical wall at x = 5/2 between y = -1/2 and 1/2: the ellipse's right end 2 + x reaches
  // it for x >= 1/2.
  obstacles.push_back(segment({q(5, 2), q(-1, 2)}, {q(5, 2), q(1, 2)}));
  const SweptPlacement sp(robot, obstacles);
  EXPECT_FALSE(sp.check(slide(-1, 1, 0), contacts(-1, 1, 0.02, 0.005)).proved);
  const auto r = sp.check(slide(-1, 0.4, 0), contacts(-1, 0.4, 0.02, 0.005));
  EXPECT_TRUE(r.proved) << r.reason;
}

TEST_F(EllipseBetweenLines, NeighbourhoodConditions) {
  const SweptPlacement sp(robot, obstacles);
  // The ellipse's flat-enough arc keeps its tangents within pi/2; a quarter of the domain does not.
  const auto wide = sp.check(slide(-1, 1, 0), {{0, ub - 0.8, ub + 0.8, 0.1, 0.9}, {1, ut - 0.02, ut + 0.02, 0.3, 0.7}});
  EXPECT_FALSE(wide.proved);
  EXPECT_NE(wide.reason.find("turns by pi/2"), std::string::npos) << wide.reason;
  EXPECT_TRUE(wide.narrower_may_help);
  // A neighbourhood on the wrong side (the robot's top against the bottom line): tangents parallel.
  const auto parallel = sp.check(slide(-1, 1, 0), {{0, ut - 0.02, ut + 0.02, 0.3, 0.7}});
  EXPECT_FALSE(parallel.proved);
  EXPECT_NE(parallel.reason.find("anti-parallel"), std::string::npos) << parallel.reason;
  EXPECT_TRUE(parallel.narrower_may_help);
  EXPECT_THROW(sp.check(slide(-1, 1, 0), {{2, 0, 1, 0, 1}}), DomainError);
  EXPECT_THROW(sp.check(slide(-1, 1, 0), {{0, 1, 0, 0, 1}}), DomainError);
  EXPECT_THROW(SweptPlacement(segment({q(0), q(0)}, {q(1), q(0)}), obstacles), DomainError);
}

TEST(SweptPlacement, RotationBetweenLinesMatchesTheClosedFormWidth) {
  // The ellipse (a, b) = (2, 1) turned by theta has half-height sqrt(4 sin^2 + cos^2): 1.1233 at
  // theta = 0.3. Free between y = +-1.5 over theta in [0, 0.3]; not between y = +-1.1.
  const NurbsCurve robot = ellipse(q(2), q(1));
  const SweptPlacement wide(robot, lines(q(3, 2)));
  const auto r = wide.check(turn(0, 0, 0, 0.3), {});
  EXPECT_TRUE(r.proved) << r.reason;
  const SweptPlacement narrow(robot, lines(q(11, 10)));
  EXPECT_FALSE(narrow.check(turn(0, 0, 0, 0.3), {}).proved);
  EXPECT_TRUE(narrow.check(turn(0, 0, 0, 0.1), {}).proved);  // half-height 1.0149 at 0.1
}

/// The circular arc of radius r about (0, cy) from angle pi/2 + phi to pi/2 - phi (clockwise, so
/// its tangent at the top is +x), with sin phi = 9/41, cos phi = 40/41 (phi = 12.7 degrees): an
/// exact rational quadratic.
NurbsCurve cap_arc(const Rational& r, const Rational& cy) {
  const Rational sn = q(9, 41), cs = q(40, 41);
  return NurbsCurve(2, {q(0), q(0), q(0), q(1), q(1), q(1)}, {{-r * sn, cy + r * cs}, {q(0), cy + r / cs}, {r * sn, cy + r * cs}},
                    {q(1), cs, q(1)}, false);
}

TEST(SweptPlacement, CurvatureIsComparedOnlyWhereTheTangentsAreAntiParallel) {
  // The ellipse (a, b) = (1, 2) has curvature 2 / (1 + 3 sin^2 tau)^1.5 at eccentric angle
  // pi/2 + tau: 2 at its top (0, 2), 1.41 at tau = 0.3. Inside it, touching at the top, the arc
  // of radius 11/20 (curvature -1.82 along it): the ellipse stays inside that circle (by 1e-3 at
  // the arc's ends) up to tau = 0.37, so the top is the only contact. Over the robot range
  // tau in [-0.3, 0.3] the curvature hulls give 1.41 - 1.82 < 0, but the robot points whose
  // tangents are anti-parallel to the arc's (turned by at most 12.7 degrees) have tau < 0.12
  // and curvature > 1.89: the sum is positive there.
  const NurbsCurve robot = ellipse(q(1), q(2));
  const double ut = extreme_u(robot, 0.0, 1.4, true);  // the unit circle's speed is 2: du = dtau / 2
  const SweptConfiguration still = slide(0, 0, 0);
  const std::vector<SweptNeighbourhood> top = {{0, ut - 0.15, ut + 0.15, 0, 1}};
  ASSERT_LT(2 / std::pow(1 + 3 * std::pow(std::sin(0.3), 2), 1.5), 20.0 / 11);
  const std::vector<NurbsCurve> cap = {cap_arc(q(11, 20), q(29, 20))};
  const SweptResult fits = SweptPlacement(robot, cap).check(still, top);
  EXPECT_TRUE(fits.proved) << fits.reason;
  SweptOptions hulls_only;  // no halving: the hulls of the pieces' spans alone refuse it
  hulls_only.max_curvature_pairs = 0;
  const SweptResult coarse = SweptPlacement(robot, cap, hulls_only).check(still, top);
  EXPECT_FALSE(coarse.proved);
  EXPECT_NE(coarse.reason.find("(hulls: robot ["), std::string::npos) << coarse.reason;
  // Radius 1/2, the top's own radius of curvature: the sum is 0 at the contact itself.
  // Radius 12/25: the ellipse's top is flatter than the arc, so it leaves the circle next to the
  // contact (on the arc's solid side); nothing may be proved.
  for (const Rational& r : {q(1, 2), q(12, 25)}) {
    const SweptResult res = SweptPlacement(robot, {cap_arc(r, q(2) - r)}).check(still, top);
    EXPECT_FALSE(res.proved) << "radius " << r.to_double();
    EXPECT_NE(res.reason.find("kappa_robot + kappa_obstacle > 0 is not proved at its pairs of anti-parallel tangents"),
              std::string::npos) << res.reason;
    EXPECT_TRUE(res.narrower_may_help);
  }
}

/// The Bezier control points of the graph y = sum_j a[j] x^j over [x0, x1] (degree a.size() - 1,
/// x = x0 + (x1 - x0) v for v in [0, 1]), exact.
std::vector<RPoint> graph_points(const std::vector<Rational>& a, const Rational& x0, const Rational& x1) {
  const int n = static_cast<int>(a.size()) - 1;
  auto binom = [](int m, int k) {
    Rational r(1);
    for (int i = 1; i <= k; ++i) r = r * Rational(m - k + i) / Rational(i);
    return r;
  };
  auto power = [](const Rational& b, int e) {
    Rational r(1);
    for (int i = 0; i < e; ++i) r = r * b;
    return r;
  };
  const Rational len = x1 - x0;
  std::vector<Rational> c(a.size(), Rational(0));  // coefficients in v
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= j; ++i) c[i] = c[i] + a[j] * binom(j, i) * power(x0, j - i) * power(len, i);
  std::vector<RPoint> pts;
  for (int i = 0; i <= n; ++i) {
    Rational b(0);
    for (int j = 0; j <= i; ++j) b = b + binom(i, j) / binom(n, j) * c[j];
    pts.push_back({x0 + len * Rational(i) / Rational(n), b});
  }
  return pts;
}

/// That graph as an exact polynomial Bezier curve on [0, 1], traversed towards +x (solid above).
NurbsCurve graph_curve(const std::vector<Rational>& a, const Rational& x0, const Rational& x1) {
  const int n = static_cast<int>(a.size()) - 1;
  std::vector<Rational> knots(static_cast<std::size_t>(n + 1), q(0));
  knots.resize(static_cast<std::size_t>(2 * n + 2), q(1));
  return NurbsCurve(n, knots, graph_points(a, x0, x1), {}, false);
}

/// Two graphs of one degree joined at x = 0: a for x in [-1/2, 0], b for x in [0, 1/2] (knot at
/// v = 1; x = (v - 1) / 2 on both pieces).
NurbsCurve joined_graph(const std::vector<Rational>& a, const std::vector<Rational>& b) {
  const std::size_t n = a.size() - 1;
  std::vector<RPoint> pts = graph_points(a, q(-1, 2), q(0));
  const std::vector<RPoint> right = graph_points(b, q(0), q(1, 2));
  pts.insert(pts.end(), right.begin() + 1, right.end());
  std::vector<Rational> knots(n + 1, q(0));
  knots.resize(2 * n + 1, q(1));
  knots.resize(3 * n + 2, q(2));
  return NurbsCurve(static_cast<int>(n), knots, pts, {}, false);
}

/// Two contacts merging (condition 2' of swept_placement.hpp): the unit circle under walls
/// y = g(x) that touch it twice close together, or once to order 4. The height h = g - f of the
/// wall over the circle's top f = sqrt(1 - x^2) has f'''' = -3 (1 + 4 x^2) / (1 - x^2)^3.5, so
/// h'''' > 0 for a parabola wall and for g = 1 - x^2 / 2 + x^4, and h'''' < 0 for
/// g = 1 - x^2 / 2 - x^4 (h = -7 x^4 / 8 + ...: the wall dips into the robot).
TEST(SweptPlacement, APairNeighbourhoodHoldsTwoMergingContacts) {
  const NurbsCurve robot = ellipse(q(1), q(1));
  // The top (0, 1) lies inside piece 0 (polar angles 0 to 106.26 degrees, u in [0, 4/5]).
  const double u75 = parameter_at_angle(robot, {0, 0}, 75, 0.8).to_double();
  const double u105 = parameter_at_angle(robot, {0, 0}, 105, 0.8).to_double();
  const SweptConfiguration still = slide(0, 0, 0);
  auto nb = [&](bool pair) { return std::vector<SweptNeighbourhood>{{0, u75, u105, 0.25, 0.75, pair}}; };
  // Order 4 at the top, on the free side: the pair test proves it, the one-contact test cannot
  // (kappa_robot + kappa_obstacle = 0 at the contact).
  const std::vector<NurbsCurve> osculating = {graph_curve({q(1), q(0), q(-1, 2), q(0), q(1)}, q(-1, 2), q(1, 2))};
  const SweptPlacement so(robot, osculating);
  const SweptResult order4 = so.check(still, nb(true));
  EXPECT_TRUE(order4.proved) << order4.reason;
  const SweptResult single = so.check(still, nb(false));
  EXPECT_FALSE(single.proved);
  EXPECT_NE(single.reason.find("kappa_robot + kappa_obstacle > 0 is not proved"), std::string::npos) << single.reason;
  // A small turn about the contact: every rotation of the set passes.
  const SweptResult turned = so.check(turn(0, 0, -1e-3, 1e-3), nb(true));
  EXPECT_TRUE(turned.proved) << turned.reason;
  // The wall dipping into the robot: refused, by the fourth derivative.
  const std::vector<NurbsCurve> dipping = {graph_curve({q(1), q(0), q(-1, 2), q(0), q(-1)}, q(-1, 2), q(1, 2))};
  const SweptResult dip = SweptPlacement(robot, dipping).check(still, nb(true));
  EXPECT_FALSE(dip.proved);
  EXPECT_NE(dip.reason.find("fourth derivative"), std::string::npos) << dip.reason;
  EXPECT_TRUE(dip.narrower_may_help);
  // The threshold: g = 1 - x^2 / 2 + e x^4 has h = (e + 1/8) x^4 + x^6 / 16 + ..., free for
  // e > -1/8, and h'''' = 24 e - f'''' >= 24 e + 3: at e = -1/8 + 1/100 at least 0.24 everywhere, at
  // e = -1/8 - 1/100 negative at the contact.
  for (const auto& [e, free] : {std::pair{q(-21, 200), true}, std::pair{q(-29, 200), false}}) {
    const std::vector<NurbsCurve> wall = {graph_curve({q(1), q(0), q(-1, 2), q(0), e}, q(-1, 2), q(1, 2))};
    const SweptResult r = SweptPlacement(robot, wall).check(still, nb(true));
    EXPECT_EQ(r.proved, free) << "e = " << e.to_double() << ": " << r.reason;
  }
  // The circle's knot (u = 4/5, polar angle 106.26 degrees) inside the robot range: a G^3 join
  // (a circle), so h''' is continuous there and the range may cross it.
  const double u110 = parameter_at_angle(robot, {0, 0}, 110, 1.4).to_double();
  const SweptResult across = so.check(still, {{0, u75, u110, 0.25, 0.75, true}});
  EXPECT_TRUE(across.proved) << across.reason;
}

TEST(SweptPlacement, APairNeighbourhoodAcrossAG2KnotNeedsTheThirdDerivativeNotToDrop) {
  // Two contacts merging at a wall's knot: g = 1 - x^2 / 2 + c x^3, c = cl left of x = 0 and cr
  // right of it (G^2 there, g''' jumps by 6 (cr - cl)). Over the unit circle's top,
  // h = c x^3 + x^4 / 8 + ...: free (h >= 0) for cl <= 0 <= cr, the jump of h''' then >= 0;
  // for cl = 1/10, cr = -1/10 the wall dips into the robot on both sides.
  const NurbsCurve robot = ellipse(q(1), q(1));
  const double u80 = parameter_at_angle(robot, {0, 0}, 80, 0.8).to_double();
  const double u100 = parameter_at_angle(robot, {0, 0}, 100, 0.8).to_double();
  const SweptConfiguration still = slide(0, 0, 0);
  const std::vector<SweptNeighbourhood> nb = {{0, u80, u100, 0.6, 1.4, true}};
  auto wall = [](const Rational& cl, const Rational& cr) {
    return std::vector<NurbsCurve>{joined_graph({q(1), q(0), q(-1, 2), cl}, {q(1), q(0), q(-1, 2), cr})};
  };
  const SweptResult up = SweptPlacement(robot, wall(q(-1, 10), q(1, 10))).check(still, nb);
  EXPECT_TRUE(up.proved) << up.reason;
  const SweptResult smooth = SweptPlacement(robot, wall(q(0), q(0))).check(still, nb);  // one cubic: no jump
  EXPECT_TRUE(smooth.proved) << smooth.reason;
  const SweptResult down = SweptPlacement(robot, wall(q(1, 10), q(-1, 10))).check(still, nb);
  EXPECT_FALSE(down.proved);
  EXPECT_NE(down.reason.find("third derivative is not proved not to drop across the obstacle's knot"), std::string::npos)
      << down.reason;
  // Only C^1 at the knot (g'' jumps from -1 to -1/2): refused as not G^2.
  const std::vector<NurbsCurve> kinked = {joined_graph({q(1), q(0), q(-1, 2), q(0)}, {q(1), q(0), q(-1, 4), q(0)})};
  const SweptResult c1 = SweptPlacement(robot, kinked).check(still, nb);
  EXPECT_FALSE(c1.proved);
  EXPECT_NE(c1.reason.find("is not G^2"), std::string::npos) << c1.reason;
}

/// A closed quadratic robot whose top (piece 0, u in [0, 1]) is the graph f(x) = 3/8 - x^2 / 2
/// over x = 1/2 - u, exactly (a rounded diamond, C^1 everywhere).
NurbsCurve rounded_diamond() {
  std::vector<Rational> knots;
  for (int k : {0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 4}) knots.push_back(q(k));
  const std::vector<RPoint> pts = {{q(1, 2), q(1, 4)}, {q(0), q(1, 2)},   {q(-1, 2), q(1, 4)}, {q(-1), q(0)}, {q(-1, 2), q(-1, 4)},
                                   {q(0), q(-1, 2)},   {q(1, 2), q(-1, 4)}, {q(1), q(0)},       {q(1, 2), q(1, 4)}};
  return NurbsCurve(2, knots, pts, {}, true);
}

/// A height over the rounded diamond's top with tangential zeros at x = -p and x = r and a G^2
/// knot at x = 0 between them: h = kappa (x + p)^2 (x - r)^2 + (J / 6) ((x)_+^3 - H(x)), H the
/// cubic Hermite interpolant of (x)_+^3 at -p and r (values and slopes). So h'''' = 24 kappa on
/// both sides and h''' jumps by J at 0. (x)_+^3 - H(x) is (x + p)^2 (x - r)^2 times a divided
/// difference of (.)_+^3, a B-spline value: >= 0, so kappa >= 0 is free and kappa < 0 may dip.
/// Power coefficients left and right of 0, and the wall f + h.
struct KnotHeight {
  std::vector<Rational> left, right;
  std::vector<NurbsCurve> wall;
  KnotHeight(const Rational& p, const Rational& r, const Rational& kappa, const Rational& jump) {
    // H = (x + p)^2 (A + B (x + p)) with H(r) = r^3, H'(r) = 3 r^2 (L = r + p).
    const Rational L = r + p;
    const Rational B = (Rational(3) * r * r - Rational(2) * r * r * r / L) / (L * L), A = r * r * r / (L * L) - B * L;
    auto mul = [](const std::vector<Rational>& u, const std::vector<Rational>& v) {
      std::vector<Rational> w(u.size() + v.size() - 1, Rational(0));
      for (std::size_t i = 0; i < u.size(); ++i)
        for (std::size_t j = 0; j < v.size(); ++j) w[i + j] = w[i + j] + u[i] * v[j];
      return w;
    };
    const std::vector<Rational> sp = {p * p, Rational(2) * p, Rational(1)}, sr = {r * r, Rational(-2) * r, Rational(1)};
    const std::vector<Rational> quartic = mul(sp, sr), hermite = mul(sp, {A + B * p, B});
    left.assign(5, Rational(0));
    for (std::size_t k = 0; k < 5; ++k) left[k] = kappa * quartic[k] - (k < 4 ? jump / Rational(6) * hermite[k] : Rational(0));
    right = left;
    right[3] = right[3] + jump / Rational(6);
    std::vector<Rational> gl = left, gr = right;
    gl[0] = gl[0] + q(3, 8), gr[0] = gr[0] + q(3, 8);
    gl[2] = gl[2] - q(1, 2), gr[2] = gr[2] - q(1, 2);
    wall = {joined_graph(gl, gr)};
  }
  Rational at(const Rational& x) const {
    const auto& c = x < Rational(0) ? left : right;
    Rational v(0);
    for (std::size_t k = c.size(); k-- > 0;) v = v * x + c[k];
    return v;
  }
};

TEST(SweptPlacement, APairNeighbourhoodWeighsAKnotsJumpAgainstANegativeFourthDerivative) {
  // Contacts at x = -1/4 and 1/4: h = (x^2 - 1/16)^2 (kappa + (J / 6) K(x)), K the divided
  // difference, here K(x) = 16 (3 - 4 x) / 3 ... >= 0; h'''' = 24 kappa. The neighbourhood covers
  // x in [-2/5, 2/5] on both curves; the wall's contacts are at v = 1/2 and 3/2, its knot at
  // v = 1: the knot's place between them is 1/2.
  const NurbsCurve robot = rounded_diamond();
  const SweptConfiguration still = slide(0, 0, 0);
  auto nb = [](double lo, double hi) {
    SweptNeighbourhood n{0, 0.1, 0.9, 0.2, 1.8, true};
    n.obstacle_knot_lo = lo, n.obstacle_knot_hi = hi;
    return std::vector<SweptNeighbourhood>{n};
  };
  // kappa = -1/20 (h'''' = -6/5), J = 2: free.
  const KnotHeight mild(q(1, 4), q(1, 4), q(-1, 20), q(2));
  for (int k = -400; k <= 400; ++k) ASSERT_GE(mild.at(Rational(k, 800)), Rational(0)) << k;
  const SweptPlacement sp(robot, mild.wall);
  const SweptResult half = sp.check(still, nb(0.5, 0.5));
  EXPECT_TRUE(half.proved) << half.reason;
  const SweptResult around = sp.check(still, nb(0.4, 0.6));
  EXPECT_TRUE(around.proved) << around.reason;
  // The knot's place unknown, or allowed to reach a contact: the jump then counts for nothing.
  for (const auto& [lo, hi] : {std::pair{double(NAN), double(NAN)}, std::pair{0.0, 1.0}}) {
    const SweptResult r = sp.check(still, nb(lo, hi));
    EXPECT_FALSE(r.proved) << lo << " " << hi;
    EXPECT_NE(r.reason.find("positive fourth derivative"), std::string::npos) << r.reason;
  }
  // kappa = -1/2 with the same jump: the wall dips into the robot inside the neighbourhood,
  // though h''' still jumps up: refused by the weighed fourth derivative.
  const KnotHeight deep(q(1, 4), q(1, 4), q(-1, 2), q(2));
  ASSERT_LT(deep.at(q(-3, 8)), Rational(0));
  const SweptResult dip = SweptPlacement(robot, deep.wall).check(still, nb(0.5, 0.5));
  EXPECT_FALSE(dip.proved);
  EXPECT_NE(dip.reason.find("the knots' jumps allow down to"), std::string::npos) << dip.reason;
}

/// The same height with the knot on the robot: the wall is the parabola 3/8 - x^2 / 2 over
/// [-1/2, 1/2] and the robot's top is the wall minus h, two quartic pieces (u in [0, 1] for x from
/// 1/2 to 0, u in [1, 2] for x from 0 to -1/2), closed by the rounded diamond's flanks and bottom
/// (degree-elevated; corners where they meet the top, outside the neighbourhoods).
NurbsCurve robot_with_knot(const KnotHeight& h) {
  auto top = [](const std::vector<Rational>& c, const Rational& x0, const Rational& x1) {
    std::vector<Rational> f = {q(3, 8) - c[0], -c[1], q(-1, 2) - c[2], -c[3], -c[4]};
    return graph_points(f, x0, x1);
  };
  // Quadratic Bezier (a, b, c) to quartic: elevate twice.
  auto quartic = [](const RPoint& a, const RPoint& b, const RPoint& c) {
    std::vector<RPoint> out;
    for (int i = 0; i <= 4; ++i) {
      // Coefficients of B^2 in B^4: C(2, j) C(2, i - j) / C(4, i).
      const Rational c4[5] = {q(1), q(4), q(6), q(4), q(1)};
      RPoint p{q(0), q(0)};
      const RPoint* pts[3] = {&a, &b, &c};
      const Rational c2[3] = {q(1), q(2), q(1)};
      for (int j = 0; j <= 2; ++j) {
        if (i - j < 0 || i - j > 2) continue;
        const Rational w = c2[j] * c2[i - j] / c4[i];
        p = {p[0] + w * (*pts[j])[0], p[1] + w * (*pts[j])[1]};
      }
      out.push_back(p);
    }
    return out;
  };
  std::vector<RPoint> pts = top(h.right, q(1, 2), q(0));
  const std::vector<RPoint> left = top(h.left, q(0), q(-1, 2));
  pts.insert(pts.end(), left.begin() + 1, left.end());
  const RPoint start = pts.front(), end = pts.back();
  for (const auto& piece : {quartic(end, {q(-1), q(0)}, {q(-1, 2), q(-1, 4)}), quartic({q(-1, 2), q(-1, 4)}, {q(0), q(-1, 2)}, {q(1, 2), q(-1, 4)}),
                            quartic({q(1, 2), q(-1, 4)}, {q(1), q(0)}, start)})
    pts.insert(pts.end(), piece.begin() + 1, piece.end());
  std::vector<Rational> knots(5, q(0));
  for (int k = 1; k <= 4; ++k) knots.insert(knots.end(), 4, q(k));
  knots.insert(knots.end(), 5, q(5));
  return NurbsCurve(4, knots, pts, {}, true);
}

/// Soundness of the weighing on asymmetric heights: contacts at x = -p and r, random kappa and
/// jump, the knot on the wall (its place between the contacts in v is p / (p + r)) or on the
/// robot (in u: r / (p + r)); whenever the check proves the neighbourhood, h >= 0 at 801 points
/// of the range (exact).
TEST(SweptPlacement, PropertyAWeighedKnotJumpNeverHidesAPenetration) {
  const NurbsCurve diamond = rounded_diamond();
  const std::vector<NurbsCurve> parabola = {graph_curve({q(3, 8), q(0), q(-1, 2)}, q(-1, 2), q(1, 2))};
  const SweptConfiguration still = slide(0, 0, 0);
  std::array<int, 2> weighed{0, 0};
  int proved = 0, penetrating = 0;
#ifdef KCONTACT_SANITIZED
  const int cases = 40;
#else
  const int cases = 200;
#endif
  test::check_property("weighed knot jump vs exact height", cases, [&] {
    // At full size: rapidcheck's early cases would otherwise all sit at the ranges' low ends.
    auto uniform = [](int lo, int hi) { return *rc::gen::resize(100, rc::gen::inRange(lo, hi)); };
    const bool on_robot = uniform(0, 2) == 1;
    const Rational p(uniform(4, 15), 40), r(uniform(4, 15), 40);
    const Rational kappa(uniform(-400, 100), 1000), jump(uniform(1, 400), 100);
    const KnotHeight h(p, r, kappa, jump);
    SweptResult res;
    if (on_robot) {
      const double frac = (r / (p + r)).to_double();
      SweptNeighbourhood n{0, 0.2, 1.8, 0.1, 0.9, true};
      n.robot_knot_lo = std::nextafter(frac, 0.0), n.robot_knot_hi = std::nextafter(frac, 1.0);
      res = SweptPlacement(robot_with_knot(h), parabola).check(still, {n});
    } else {
      const double frac = (p / (p + r)).to_double();
      SweptNeighbourhood n{0, 0.1, 0.9, 0.2, 1.8, true};
      n.obstacle_knot_lo = std::nextafter(frac, 0.0), n.obstacle_knot_hi = std::nextafter(frac, 1.0);
      res = SweptPlacement(diamond, h.wall).check(still, {n});
    }
    bool below = false;
    for (int k = -400; k <= 400; ++k) below = below || h.at(Rational(k, 800)) < Rational(0);
    RC_LOG() << (on_robot ? "robot" : "wall") << " knot, p " << p.to_double() << " r " << r.to_double() << " kappa "
             << kappa.to_double() << " jump " << jump.to_double() << ": " << (res.proved ? "proved" : res.reason) << "\n";
    if (below) RC_ASSERT(!res.proved);
    proved += res.proved;
    weighed[on_robot ? 1 : 0] += res.proved && kappa < Rational(0);
    penetrating += below;
  });
  // Proofs that needed the jump (h'''' < 0) on either curve, and penetrations, occur often
  // enough for the property to mean something.
  std::printf("%d cases: %d proved (with h'''' < 0: %d wall knots, %d robot knots), %d penetrating\n", cases, proved, weighed[0],
              weighed[1], penetrating);
  EXPECT_GT(weighed[0], cases / 30);
  EXPECT_GT(weighed[1], cases / 30);
  EXPECT_GT(penetrating, cases / 15);
}

TEST(SweptPlacement, APairNeighbourhoodProvesTwoCloseContactsOfAParabola) {
  // The parabola y = c - k x^2 with k = 41/80, c = 3281/3280 rests on the unit circle at
  // x = +-9/41 (where sqrt(1 - x^2) = 40/41 = 1 / (2 k)); between the contacts it lies above the
  // circle by up to c - 1 = 1/3280. The robot is turned by theta = atan(3/4) (cos 4/5, sin 3/5)
  // so that the contacts (polar angles 40.5 and 65.8 degrees before the turn) lie well inside
  // piece 0; the neighbourhood is the robot's top from 60 to 120 degrees after the turn.
  const NurbsCurve robot = ellipse(q(1), q(1));
  const std::vector<NurbsCurve> wall = {graph_curve({q(3281, 3280), q(0), q(-41, 80)}, q(-1, 2), q(1, 2))};
  const Interval c(q(4, 5)), s(q(3, 5));
  const SweptConfiguration turned{{Interval(0.0), Interval(0.0)}, {Interval(0.0), Interval(0.0)}, {c, c}, {s, s}};
  const double lo = parameter_at_angle(robot, {0, 0}, 60 - 36.87, 0.8).to_double();
  const double hi = parameter_at_angle(robot, {0, 0}, 120 - 36.87, 0.8).to_double();
  const SweptPlacement sp(robot, wall);
  const SweptResult pair = sp.check(turned, {{0, lo, hi, 0, 1, true}});
  EXPECT_TRUE(pair.proved) << pair.reason;
  // The same wall 1/1000 lower crosses the circle inside the neighbourhood (the premise of two
  // contacts fails; h'''' > 0 still holds there, so only the check's premise protects it) and
  // the exclusion outside the neighbourhood still passes: the proof is conditional on the
  // contacts, as the one-contact test's is. With the neighbourhood shrunk to the middle, the
  // crossings (at x = +-0.364) fall outside it and the exclusion refuses.
  const std::vector<NurbsCurve> lower = {graph_curve({q(3281, 3280) - q(1, 1000), q(0), q(-41, 80)}, q(-1, 2), q(1, 2))};
  const double mlo = parameter_at_angle(robot, {0, 0}, 80 - 36.87, 0.8).to_double();
  const double mhi = parameter_at_angle(robot, {0, 0}, 100 - 36.87, 0.8).to_double();
  const SweptResult crossing = SweptPlacement(robot, lower).check(turned, {{0, mlo, mhi, 0.3, 0.7, true}});
  EXPECT_FALSE(crossing.proved);
  EXPECT_NE(crossing.reason.find("outside the neighbourhoods"), std::string::npos) << crossing.reason;
}

TEST(SweptPlacement, ASeamKinkOfOneUlpIsRefusedAndNamed) {
  // A closed clamped cubic whose seam is exactly C^1 (P6 = 2 P0 - P1, equal end knot spans), and
  // the same curve with P6 moved by 2^-50 (as a decimal seam read as binary doubles can be): the
  // exact join check passes the first and refuses the second, naming the turn.
  auto robot = [](const Rational& nudge) {
    std::vector<Rational> knots;
    for (int k : {0, 0, 0, 0, 1, 2, 3, 4, 5, 5, 5, 5}) knots.push_back(q(k));
    const std::vector<RPoint> pts = {{q(1), q(0)},          {q(1), q(1)},         {q(-1, 2), q(3, 2)}, {q(-3, 2), q(1, 2)},
                                     {q(-3, 2), q(-1, 2)}, {q(-1, 2), q(-3, 2)}, {q(1) + nudge, q(-1)}, {q(1), q(0)}};
    return NurbsCurve(3, knots, pts, {}, true);
  };
  const std::vector<NurbsCurve> obstacles = {segment({q(5), q(-3)}, {q(-5), q(-3)})};
  const SweptConfiguration still{{Interval(0.0), Interval(0.0)}, {Interval(0.0), Interval(0.0)},
                                 {Interval(1.0), Interval(1.0)}, {Interval(0.0), Interval(0.0)}};
  const std::vector<SweptNeighbourhood> across_the_seam = {{0, 4.9, 5.1, 0.4, 0.6}};
  const Rational ulp = Rational(1) / Rational(1L << 50);
  const SweptResult smooth = SweptPlacement(robot(q(0)), obstacles).check(still, across_the_seam);
  EXPECT_EQ(smooth.reason.find("not continuous"), std::string::npos) << smooth.reason;
  for (const Rational& nudge : {ulp, -ulp}) {
    const SweptResult kinked = SweptPlacement(robot(nudge), obstacles).check(still, across_the_seam);
    EXPECT_FALSE(kinked.proved);
    EXPECT_NE(kinked.reason.find("the tangent is not continuous at parameter 0"), std::string::npos) << kinked.reason;
    EXPECT_NE(kinked.reason.find("turns by"), std::string::npos) << kinked.reason;
    EXPECT_FALSE(kinked.narrower_may_help);  // the kink stays in every neighbourhood across the seam
  }
}

/// Soundness against the exact check: for random small sweeps of the ellipse near a blob and a
/// line, a proved sweep has every one of 12 exact configurations of the set proved free by
/// check_placement; a sweep where one of them is proved in collision is never proved.
TEST(SweptPlacement, PropertyAgreesWithTheExactCheckAtConfigurationsOfTheSet) {
  const NurbsCurve robot = ellipse(q(2), q(1));
  const std::vector<NurbsCurve> obstacles = {ellipse(q(1), q(3, 4), q(3), q(1)), segment({q(4), q(-2)}, {q(-4), q(-2)})};
  const SweptPlacement sp(robot, obstacles);
  int proved = 0, refuted = 0;
#ifdef KCONTACT_SANITIZED
  const int cases = 50;  // under ASan/UBSan each case takes about ten times as long
#else
  const int cases = 150;
#endif
  test::check_property("swept placement vs exact placement", cases, [&] {
    const double x0 = *rc::gen::inRange(-1000, 1000) / 500.0, y0 = *rc::gen::inRange(-1000, 1000) / 1000.0;
    const double dx = *rc::gen::inRange(-100, 100) / 400.0, dy = *rc::gen::inRange(-100, 100) / 400.0;
    const double th0 = *rc::gen::inRange(-1000, 1000) / 500.0, dth = *rc::gen::inRange(-100, 100) / 500.0;
    SweptConfiguration s = turn(x0, y0, th0, th0 + dth);
    // Widened by 1e-12: the exact configurations below round x0 + p dx to doubles.
    s.x = {Interval(x0 - 1e-12, x0 + 1e-12), Interval(x0 + dx - 1e-12, x0 + dx + 1e-12)};
    s.y = {Interval(y0 - 1e-12, y0 + 1e-12), Interval(y0 + dy - 1e-12, y0 + dy + 1e-12)};
    const SweptResult r = sp.check(s, {});
    bool collision = false;
    for (int k = 0; k <= 11; ++k) {
      const double p = k / 11.0;
      const auto c = exact_configuration(x0 + p * dx, y0 + p * dy, th0 + p * dth);
      const auto e = check_placement(robot, obstacles, c, {});
      if (r.proved) RC_ASSERT(e.status == PlacementStatus::Free);
      collision = collision || e.status == PlacementStatus::Collision;
    }
    if (collision) RC_ASSERT(!r.proved);
    proved += r.proved;
    refuted += collision;
  });
  // Both kinds of case occur often enough for the property to mean something.
  std::printf("%d cases: %d proved, %d with a collision\n", cases, proved, refuted);
  EXPECT_GT(proved, cases / 15);
  EXPECT_GT(refuted, cases / 15);
}

// ---- implicit robots (contact/swept_implicit_placement.hpp) ---------------------------------

using test_curves::implicit_ellipse;

/// The two contacts of the implicit ellipse (2, 1) sliding between y = -1 and y = 1 over
/// x in [x0, x1] (bottom: v = (4 - x) / 8, top: v = (x + 4) / 8), each widened by dv.
std::vector<SweptImplicitNeighbourhood> implicit_contacts(double x0, double x1, double dv) {
  return {{0, 0, (4 - x1) / 8 - dv, (4 - x0) / 8 + dv}, {1, 0, (x0 + 4) / 8 - dv, (x1 + 4) / 8 + dv}};
}

TEST(SweptImplicitPlacement, SlidingBetweenTheLinesIsProvedAndASlideBelowIsNot) {
  const SweptImplicitPlacement sp(implicit_ellipse(q(2), q(1)), lines(q(1)));
  const auto r = sp.check(slide(-1, 1, 0), implicit_contacts(-1, 1, 0.005));
  EXPECT_TRUE(r.proved) << r.reason;
  EXPECT_GT(r.boxes, 0u);
  // 1e-3 lower, the ellipse crosses y = -1 at x = +-0.089 from its bottom, outside the
  // neighbourhoods (0.04 in x): a true crossing.
  const auto low = sp.check(slide(-1, 1, -1e-3), implicit_contacts(-1, 1, 0.005));
  EXPECT_FALSE(low.proved);
  EXPECT_NE(low.reason.find("may enter the robot outside the neighbourhoods"), std::string::npos) << low.reason;
  EXPECT_FALSE(low.narrower_may_help);
  // A 1e-3 long segment 1e-4 below the top line at x = 0.3: the slide passes under it (the
  // ellipse swallows it while its top is within about 0.03 of it), nowhere near the slide's ends.
  std::vector<NurbsCurve> spiked = lines(q(1));
  spiked.push_back(segment({q(3, 10) - q(1, 2000), q(1) - q(1, 10000)}, {q(3, 10) + q(1, 2000), q(1) - q(1, 10000)}));
  const auto spike = SweptImplicitPlacement(implicit_ellipse(q(2), q(1)), spiked).check(slide(-1, 1, 0), implicit_contacts(-1, 1, 0.005));
  EXPECT_FALSE(spike.proved);
  EXPECT_NE(spike.reason.find("obstacle 2"), std::string::npos) << spike.reason;
  // Without the neighbourhoods the touching points themselves are not excluded.
  EXPECT_FALSE(sp.check(slide(-1, 1, 0), {}).proved);
  EXPECT_THROW(sp.check(slide(-1, 1, 0), {{2, 0, 0, 1}}), DomainError);
  EXPECT_THROW(sp.check(slide(-1, 1, 0), {{0, 1, 0, 1}}), DomainError);
  EXPECT_THROW(sp.check(slide(-1, 1, 0), {{0, 0, 1, 0}}), DomainError);
}

TEST(SweptImplicitPlacement, RotationBetweenLinesMatchesTheClosedFormWidth) {
  // The ellipse (2, 1) turned by theta has half-height sqrt(4 sin^2 + cos^2): 1.1233 at 0.3,
  // 1.0149 at 0.1.
  const ImplicitRobotSlice robot = implicit_ellipse(q(2), q(1));
  EXPECT_TRUE(SweptImplicitPlacement(robot, lines(q(3, 2))).check(turn(0, 0, 0, 0.3), {}).proved);
  const SweptImplicitPlacement narrow(robot, lines(q(11, 10)));
  EXPECT_FALSE(narrow.check(turn(0, 0, 0, 0.3), {}).proved);
  EXPECT_TRUE(narrow.check(turn(0, 0, 0, 0.1), {}).proved);
}

TEST(SweptImplicitPlacement, TheContactMustBeConvexAndOnTheFreeSide) {
  // The implicit ellipse (1, 2) (curvature 2 at its top (0, 2)) inside the arc of radius r
  // touching it there, at the arc's middle v = 1/2: proved for r = 11/20; refused for r = 1/2
  // (h'' = 0 at the contact) and r = 12/25 (the ellipse leaves the circle beside the contact).
  const ImplicitRobotSlice robot = implicit_ellipse(q(1), q(2));
  const SweptConfiguration still = slide(0, 0, 0);
  const std::vector<SweptImplicitNeighbourhood> top = {{0, 0, 0.4, 0.6}};
  const SweptResult fits = SweptImplicitPlacement(robot, {cap_arc(q(11, 20), q(29, 20))}).check(still, top);
  EXPECT_TRUE(fits.proved) << fits.reason;
  for (const Rational& r : {q(1, 2), q(12, 25)}) {
    const SweptResult res = SweptImplicitPlacement(robot, {cap_arc(r, q(2) - r)}).check(still, top);
    EXPECT_FALSE(res.proved) << "radius " << r.to_double();
    EXPECT_NE(res.reason.find("h'' > 0"), std::string::npos) << res.reason;
    EXPECT_TRUE(res.narrower_may_help);
  }
  // The bottom line run the other way (solid above, on the robot's side): the robot touches it
  // from inside the solid, refused by the tangent condition.
  const SweptImplicitPlacement wrong(implicit_ellipse(q(2), q(1)), {segment({q(-4), q(-1)}, {q(4), q(-1)}), lines(q(1))[1]});
  const auto r = wrong.check(slide(-1, 1, 0), {{0, 0, (-1 + 4) / 8.0 - 0.005, (1 + 4) / 8.0 + 0.005}, implicit_contacts(-1, 1, 0.005)[1]});
  EXPECT_FALSE(r.proved);
  EXPECT_NE(r.reason.find("tangents are not proved opposed"), std::string::npos) << r.reason;
}

TEST(SweptImplicitPlacement, AContactAtAKnotIsProvedAcrossIt) {
  // The line y = -1 from x = 4 to x = -4 as two rational quadratic pieces joined at (0, -1),
  // v = 1/2, by a double knot (weights 1 2 1 | 1 1/2 1: the parametrisation is only C^0 there,
  // the curve G^1). The implicit ellipse (2, 1) at the origin touches it exactly at the knot, so
  // h = F(obstacle point) has h = h' = 0 there and h' > 0 cannot be shown on the other piece's
  // part: it is shown convex, and the curve's tangent continuity carries the slope's sign over.
  NurbsCurve split(2, {q(0), q(0), q(0), q(1, 2), q(1, 2), q(1), q(1), q(1)},
                   {{q(4), q(-1)}, {q(2), q(-1)}, {q(0), q(-1)}, {q(-2), q(-1)}, {q(-4), q(-1)}},
                   {q(1), q(2), q(1), q(1, 2), q(1)}, false);
  const SweptImplicitPlacement sp(implicit_ellipse(q(2), q(1)), {split});
  for (int piece : {0, 1}) {
    const auto r = sp.check(slide(0, 0, 0), {{0, piece, 0.45, 0.55}});
    EXPECT_TRUE(r.proved) << "contact piece " << piece << ": " << r.reason;
  }
  // The same curve with a kink at the knot. Turned down (away from the robot), the second piece
  // grows by its own slope: proved. Turned up (into the robot): refused, named.
  auto kinked = [](const Rational& y1, const Rational& y2) {
    return NurbsCurve(2, {q(0), q(0), q(0), q(1, 2), q(1, 2), q(1), q(1), q(1)},
                      {{q(4), q(-1)}, {q(2), q(-1)}, {q(0), q(-1)}, {q(-2), y1}, {q(-4), y2}}, {q(1), q(2), q(1), q(1, 2), q(1)}, false);
  };
  const ImplicitRobotSlice robot = implicit_ellipse(q(2), q(1));
  const auto away = SweptImplicitPlacement(robot, {kinked(q(-11, 10), q(-6, 5))}).check(slide(0, 0, 0), {{0, 0, 0.45, 0.55}});
  EXPECT_TRUE(away.proved) << away.reason;
  const auto into = SweptImplicitPlacement(robot, {kinked(q(-9, 10), q(-4, 5))}).check(slide(0, 0, 0), {{0, 0, 0.45, 0.55}});
  EXPECT_FALSE(into.proved);
  EXPECT_NE(into.reason.find("not tangent-continuous at the knot into it"), std::string::npos) << into.reason;
}

}  // namespace
}  // namespace kc
