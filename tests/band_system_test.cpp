// The band system in blown-up coordinates (contact/band_system.hpp): exact identities with the
// 2-contact system at random rational points, and certified curves through order-4 contacts.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "kcontact/app/scene.hpp"
#include "kcontact/bezier/rotation.hpp"
#include "kcontact/contact/band_system.hpp"
#include "kcontact/contact/curvature_contact.hpp"
#include "kcontact/kernel/error.hpp"
#include "kcontact/solver/curve_solver.hpp"
#include "test_curves.hpp"

namespace kc {
namespace {

using test_curves::ellipse;
using test_curves::q;

/// A piece's exact values in the builders' convention (contact/src/piece_polys.hpp): the
/// homogeneous point (X, Y) and weight W, with W = 1 for a polynomial piece, and the tangent
/// numerator N = X' W - X W' (C' = N / W^2).
struct Exact {
  std::array<Rational, 2> x, n;
  Rational w;
};

Exact exact_at(const RationalBezierPiece& p, const Rational& u) {
  auto h = p.to_bernstein<Rational>(0);
  if (p.is_polynomial()) {
    const Rational w0 = p.hpoints.front()[2];
    for (auto& f : h) f = f * BernsteinPoly<Rational>::constant(Rational(1) / w0);
  }
  auto at = [&](const BernsteinPoly<Rational>& f) { return f.axes().empty() ? f.coefficients().front() : f.evaluate({u}); };
  Exact e;
  const Rational w = at(h[2]), dw = at(h[2].derivative(0));
  e.w = w;
  for (int i = 0; i < 2; ++i) {
    e.x[static_cast<std::size_t>(i)] = at(h[static_cast<std::size_t>(i)]);
    e.n[static_cast<std::size_t>(i)] = at(h[static_cast<std::size_t>(i)].derivative(0)) * w - e.x[static_cast<std::size_t>(i)] * dw;
  }
  return e;
}

Rational cross(const std::array<Rational, 2>& a, const std::array<Rational, 2>& b) { return a[0] * b[1] - a[1] * b[0]; }

/// A random rational in [lo, hi] with denominator 997 (exact, reproducible).
Rational pick(std::mt19937& rng, const Rational& lo, const Rational& hi) {
  std::uniform_int_distribution<int> d(1, 996);
  return lo + (hi - lo) * Rational(d(rng)) / Rational(997);
}

/// Checks the identities of proofs/rigid_two_contact.md 2b at random points of the band box:
/// with F the 2-contact system (chord x, chord y, F1, F2) at (u1, v1, u2, v2, s) and the band
/// system's equations (chord, M1 H1, K = (M1 H1 + M2 H2) / step),
///   blow-up 0:  F_chord = -a chord,
///               W2 V1^2 V2 F1 = W1 V1 cross(chord, N_D1) - a M1 H1,
///               W1 V1 V2^2 F2 = W2 V2 cross(chord, N_D2) - a (a K - M1 H1);
///   blow-up 1:  F_chord = b chord,
///              -w V2 W1^2 W2 F1 = V1 W1 cross(chord, R~ N_S1) - w b M1 H1,
///              -w V1 W1 W2^2 F2 = V2 W2 cross(chord, R~ N_S2) - w b (b K - M1 H1),
/// which give the zero-set equivalence for a step != 0.
/// The exact contact parameters (u1, v1, u2, v2) of band point x, written out independently of
/// the builder: one piece p1 = t, p2 = t + e; straddling a knot p1 = k1 - tau e,
/// p2 = k2 + (1 - tau) e (k1 the first piece's end at the knot, k2 the second's).
std::array<Rational, 4> exact_contacts(const RigidTwoContactBuilder& builder, const BandTuple& t, const std::vector<Rational>& x) {
  const Rational& step = x[kBandStep];
  const Rational a = t.blow_up == 0 ? step : x[kBandRatio] * step;
  const Rational b = t.blow_up == 0 ? x[kBandRatio] * step : step;
  auto pair = [](const RationalBezierPiece& A, const RationalBezierPiece& B, bool straddle, bool forward, const Rational& t1,
                 const Rational& e) {
    if (!straddle) return std::array<Rational, 2>{t1, t1 + e};
    const Rational k1 = forward ? A.u1 : A.u0, k2 = forward ? B.u0 : B.u1;
    return std::array<Rational, 2>{k1 - t1 * e, k2 + (Rational(1) - t1) * e};
  };
  const int r2 = t.robot_piece_2 < 0 ? t.robot_piece : t.robot_piece_2;
  const int o2 = t.obstacle_piece_2 < 0 ? t.obstacle.piece : t.obstacle_piece_2;
  const auto u = pair(builder.robot_piece(t.robot_piece), builder.robot_piece(r2), t.robot_piece_2 >= 0, true, x[kBandU1], a);
  const int n = builder.obstacle_piece_count(t.obstacle.curve);
  const bool forward =
      o2 == t.obstacle.piece + 1 || (builder.obstacle_wraps(t.obstacle.curve) && t.obstacle.piece == n - 1 && o2 == 0);
  const auto v = pair(builder.obstacle_piece(t.obstacle), builder.obstacle_piece({t.obstacle.curve, o2}), t.obstacle_piece_2 >= 0,
                      forward, x[kBandV1], b);
  return {u[0], v[0], u[1], v[1]};
}

/// Checks the identities of proofs/rigid_two_contact.md 2b at random points of the band box:
/// with F the 2-contact system (chord x, chord y, F1, F2) at (u1, v1, u2, v2, s) and the band
/// system's equations (chord, M1 H1, K = (M1 H1 + M2 H2) / step),
///   blow-up 0:  F_chord = -a chord,
///               W2 V1^2 V2 F1 = W1 V1 cross(chord, N_D1) - a M1 H1,
///               W1 V1 V2^2 F2 = W2 V2 cross(chord, N_D2) - a (a K - M1 H1);
///   blow-up 1:  F_chord = b chord,
///              -w V2 W1^2 W2 F1 = V1 W1 cross(chord, R~ N_S1) - w b M1 H1,
///              -w V1 W1 W2^2 F2 = V2 W2 cross(chord, R~ N_S2) - w b (b K - M1 H1),
/// which give the zero-set equivalence for a step != 0 (a, b the robot's and the obstacle's
/// steps u2 - u1 and v2 - v1, also straddling a knot). Also checks that band_to_contacts and
/// contacts_to_band agree with the exact map.
void check_identities(const RigidTwoContactBuilder& builder, const BandTuple& t, unsigned seed, int trials = 12,
                      BandFourth expected = BandFourth::K) {
  BandFourth fourth = BandFourth::K;
  const PolySystem<Rational> band = build_band_system(builder, t, &fourth);
  ASSERT_EQ(fourth, expected);
  // The fourth equation's identity uses a K - M1 H1 = M2 H2 (K) or M2 H2 itself.
  auto m2h2 = [&](const Rational& step, const std::vector<Rational>& g) {
    return fourth == BandFourth::K ? step * g[3] - g[2] : g[3];
  };
  ASSERT_EQ(band.equations.size(), 4u);
  const int r2 = t.robot_piece_2 < 0 ? t.robot_piece : t.robot_piece_2;
  const ObstaclePieceRef o2{t.obstacle.curve, t.obstacle_piece_2 < 0 ? t.obstacle.piece : t.obstacle_piece_2};
  const PolySystem<Rational> rigid = builder.build_rigid({{t.robot_piece, t.obstacle}, {r2, o2}}, t.chart);
  const RationalBezierPiece& rp = builder.robot_piece(t.robot_piece);
  const RationalBezierPiece& rp2 = builder.robot_piece(r2);
  const RationalBezierPiece& op = builder.obstacle_piece(t.obstacle);
  const RationalBezierPiece& op2 = builder.obstacle_piece(o2);
  std::mt19937 rng(seed);
  int checked = 0;
  // Random points of the box until `trials` of them have both contacts inside their pieces.
  for (int trial = 0; trial < 40 * trials && checked < trials; ++trial) {
    std::vector<Rational> x;
    for (const auto& [lo, hi] : band.box) x.push_back(pick(rng, lo, hi));
    if (x[kBandStep].is_zero()) continue;
    const Rational& step = x[kBandStep];
    const auto [u1, v1, u2, v2] = exact_contacts(builder, t, x);
    const Rational a = t.blow_up == 0 ? step : x[kBandRatio] * step;
    const Rational b = t.blow_up == 0 ? x[kBandRatio] * step : step;
    EXPECT_EQ(u2 - u1, t.robot_piece_2 < 0 || r2 != 0 ? a : a - builder.robot_period());
    const Rational s = x[kBandS];
    const std::string where = "seed " + std::to_string(seed) + " trial " + std::to_string(trial);
    // Points outside the pieces (the side-conditions exclude them) do not take part.
    if (u2 < rp2.u0 || u2 > rp2.u1 || u1 < rp.u0 || u1 > rp.u1 || v1 < op.u0 || v1 > op.u1 || v2 < op2.u0 || v2 > op2.u1) continue;
    ++checked;
    const std::vector<Rational> y{u1, v1, u2, v2, s};
    std::vector<Rational> f, g;
    for (const auto& e : rigid.equations) f.push_back(e.evaluate(y));
    for (const auto& e : band.equations) g.push_back(e.evaluate(x));
    std::vector<double> xd;
    for (const Rational& xi : x) xd.push_back(xi.to_double());
    const std::array<double, 5> yd = band_to_contacts(builder, t, xd);
    for (int i = 0; i < 5; ++i) EXPECT_NEAR(yd[static_cast<std::size_t>(i)], y[static_cast<std::size_t>(i)].to_double(), 1e-12) << where;
    const std::array<double, 5> xb = contacts_to_band(builder, t, yd);
    for (int i = 0; i < 5; ++i) EXPECT_NEAR(xb[static_cast<std::size_t>(i)], xd[static_cast<std::size_t>(i)], 1e-9) << where;
    const Exact S1 = exact_at(rp, u1), S2 = exact_at(rp2, u2), D1 = exact_at(op, v1), D2 = exact_at(op2, v2);
    const Rational sgn(t.chart == 0 ? 1 : -1);
    const Rational c = sgn * (Rational(1) - s * s), sn = sgn * Rational(2) * s, w = Rational(1) + s * s;
    auto rot = [&](const std::array<Rational, 2>& v) { return std::array<Rational, 2>{c * v[0] - sn * v[1], sn * v[0] + c * v[1]}; };
    const std::array<Rational, 2> chord{g[0], g[1]};
    const Rational &W1 = S1.w, &W2 = S2.w, &V1 = D1.w, &V2 = D2.w;
    if (t.blow_up == 0) {
      EXPECT_EQ(f[0], -a * g[0]) << where;
      EXPECT_EQ(f[1], -a * g[1]) << where;
      EXPECT_EQ(W2 * V1 * V1 * V2 * f[2], W1 * V1 * cross(chord, D1.n) - a * g[2]) << where;
      EXPECT_EQ(W1 * V1 * V2 * V2 * f[3], W2 * V2 * cross(chord, D2.n) - a * m2h2(a, g)) << where;
    } else {
      EXPECT_EQ(f[0], b * g[0]) << where;
      EXPECT_EQ(f[1], b * g[1]) << where;
      EXPECT_EQ(-w * V2 * W1 * W1 * W2 * f[2], V1 * W1 * cross(chord, rot(S1.n)) - w * b * g[2]) << where;
      EXPECT_EQ(-w * V1 * W1 * W2 * W2 * f[3], V2 * W2 * cross(chord, rot(S2.n)) - w * b * m2h2(b, g)) << where;
    }
  }
  EXPECT_EQ(checked, trials) << "seed " << seed << ": too few points inside the pieces";
}

TEST(BandSystem, MatchesTheTwoContactSystemOffTheDiagonal) {
  // Rational pieces (an ellipse inside an elliptic wall) and polynomial ones (IRIT example 3's
  // robot against a cubic B-spline), both blow-ups, both charts.
  const RigidTwoContactBuilder ellipses(ellipse(q(2), q(1)), {ellipse(q(3), q(2), q(0), q(0), /*ccw=*/false)});
  const Scene scene = read_scene(std::string(KCONTACT_TEST_DATA) + "/scenes/irit3-band.json");
  const RigidTwoContactBuilder irit(robot_curve_at(scene.robot, 0.0), scene.obstacles);
  unsigned seed = 1;
  for (const RigidTwoContactBuilder* b : {&ellipses, &irit})
    for (int blow_up = 0; blow_up < 2; ++blow_up)
      for (int chart = 0; chart < 2; ++chart) {
        BandTuple t;
        t.robot_piece = b == &ellipses ? 1 : 7;
        t.obstacle = {0, b == &ellipses ? 2 : 1};
        t.chart = chart;
        t.blow_up = blow_up;
        t.width = q(1, 4);
        t.ratio = q(3, 2);
        check_identities(*b, t, seed++);
      }
}

/// IRIT example 3's robot against the band scene's obstacle, with the obstacle's weights made
/// non-uniform (rational pieces, still C^2 at the knot v = 18) when `rational`.
RigidTwoContactBuilder irit_band_builder(bool rational) {
  const Scene scene = read_scene(std::string(KCONTACT_TEST_DATA) + "/scenes/irit3-band.json");
  std::vector<NurbsCurve> obstacles = scene.obstacles;
  if (rational) {
    const NurbsCurve& o = obstacles[0];
    obstacles[0] = NurbsCurve(o.degree(), o.knots(), o.points(), {q(1), q(2), q(3, 2), q(1), q(3)}, o.closed());
  }
  return RigidTwoContactBuilder(robot_curve_at(scene.robot, 0.0), obstacles);
}

TEST(BandSystem, StraddlingAKnotMatchesTheTwoContactSystem) {
  // The robot's contacts straddling its knot u = 2 (pieces 1 and 2), the obstacle's straddling
  // v = 18 (pieces 1 then 0: v2 < v1, the usual direction, or 0 then 1), or both; both blow-ups,
  // both charts; polynomial and (fewer cases) rational obstacle pieces.
  unsigned seed = 100;
  for (const bool rational : {false, true}) {
    const RigidTwoContactBuilder b = irit_band_builder(rational);
    ASSERT_EQ(b.obstacle_piece_count(0), 2);
    ASSERT_EQ(b.robot_piece(1).u1, b.robot_piece(2).u0);
    struct Case {
      int r1, r2, o1, o2;
    };
    for (const Case& c : {Case{1, 2, 0, -1}, Case{7, -1, 1, 0}, Case{7, -1, 0, 1}, Case{1, 2, 1, 0}})
      for (int blow_up = 0; blow_up < 2; ++blow_up)
        for (int chart = 0; chart < 2; ++chart) {
          // Rational pieces make exact arithmetic slow: the obstacle's straddles, one chart.
          if (rational && (c.o2 < 0 || c.o2 > c.o1 || chart == 1)) continue;
          BandTuple t;
          t.robot_piece = c.r1;
          t.robot_piece_2 = c.r2;
          t.obstacle = {0, c.o1};
          t.obstacle_piece_2 = c.o2;
          t.chart = chart;
          t.blow_up = blow_up;
          t.width = q(1, 2);
          t.ratio = q(3, 2);
          SCOPED_TRACE("rational " + std::to_string(rational) + " robot " + std::to_string(c.r1) + "/" + std::to_string(c.r2) +
                       " obstacle " + std::to_string(c.o1) + "/" + std::to_string(c.o2) + " blow-up " +
                       std::to_string(blow_up) + " chart " + std::to_string(chart));
          const PolySystem<Rational> sys = build_band_system(b, t);
          // A straddling curve's step has one sign: the ratio's box (blow-up 0) or the step's
          // (blow-up 1) is cut at 0 on the obstacle's side.
          if (c.o2 >= 0) {
            const auto& dom = sys.box[blow_up == 0 ? kBandRatio : kBandStep];
            EXPECT_TRUE(c.o2 < c.o1 ? dom.second.is_zero() : dom.first.is_zero());
            EXPECT_EQ(sys.names[kBandV1], "sigma");
          }
          if (c.r2 >= 0) {
            EXPECT_EQ(sys.names[kBandU1], "tau");
          }
          check_identities(b, t, seed++, rational ? 6 : 12);
        }
  }
}

TEST(BandSystem, AtAC1KnotTheFourthEquationIsTheSecondTangencyAndASeamThatIsNotC1IsRefused) {
  const Scene scene = read_scene(std::string(KCONTACT_TEST_DATA) + "/scenes/irit3-band.json");
  const NurbsCurve robot = robot_curve_at(scene.robot, 0.0);
  // A cubic with a double knot at v = 1: C^1 there, not C^2 (the curvature jumps). The
  // contacts straddling it: M1 H1 + M2 H2 is not divisible by the step, the fourth equation is
  // M2 H2, and the identities hold with it.
  const std::vector<RPoint> pts = {{q(0), q(0)}, {q(1), q(1)}, {q(2), q(1)}, {q(3), q(0)}, {q(4), q(2)}, {q(5), q(0)}};
  const NurbsCurve c1(3, {q(0), q(0), q(0), q(0), q(1), q(1), q(2), q(2), q(2), q(2)}, pts, {}, false);
  const RigidTwoContactBuilder b(robot, {c1});
  ASSERT_EQ(b.obstacle_piece_count(0), 2);
  BandTuple t;
  t.robot_piece = 3;
  t.obstacle = {0, 1};
  t.obstacle_piece_2 = 0;
  t.width = q(1, 4);
  t.ratio = q(2);
  for (int blow_up = 0; blow_up < 2; ++blow_up) {
    t.blow_up = blow_up;
    SCOPED_TRACE("blow-up " + std::to_string(blow_up));
    check_identities(b, t, 300 + static_cast<unsigned>(blow_up), 8, BandFourth::SecondTangency);
  }
  // The same tuple on one piece has K.
  t.obstacle_piece_2 = -1;
  BandFourth f = BandFourth::SecondTangency;
  (void)build_band_system(b, t, &f);
  EXPECT_EQ(f, BandFourth::K);
  // Curves are C^1 at interior knots (NurbsCurve::validate); a closed curve's seam need not
  // be. The robot's clamped seam (u = 15 / u = 0) is refused, naming the knot.
  const RigidTwoContactBuilder irit = irit_band_builder(false);
  t = BandTuple{};
  t.robot_piece = irit.robot_piece_count() - 1;
  t.robot_piece_2 = 0;
  t.obstacle = {0, 0};
  t.width = q(1, 4);
  t.ratio = q(2);
  try {
    (void)build_band_system(irit, t);
    ADD_FAILURE() << "a seam that is not C^1 was accepted";
  } catch (const DomainError& e) {
    EXPECT_NE(std::string(e.what()).find("not C^1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("robot knot 15"), std::string::npos) << e.what();
  }
  // Pieces that are not adjacent, and a robot piece_2 before robot_piece (u2 > u1 always).
  t.robot_piece = 3;
  t.robot_piece_2 = 5;
  EXPECT_THROW((void)build_band_system(irit, t), DomainError);
  t.robot_piece_2 = 2;
  EXPECT_THROW((void)build_band_system(irit, t), DomainError);
}

/// The implicit band's identities (proofs 2d) with the implicit 2-contact system G_1, G_2, L_1,
/// L_2 (implicit_contact.hpp) at random rational points, with den = w V1 V2 and F of degree d:
///   G_1 = F(p1),  G_2 = e Phi + den^d G_1,
///   w^(d-1) V1^(d-1) V2^(d+1) L_1 = V1 V2 Phi - e N H1,
///   V1^2 L_2 = V1 V2 Phi + e (N H1 + e K)   (or + e N H2 with the second tangency).
void check_implicit_identities(const ImplicitContactBuilder& b, const ImplicitBandTuple& t, unsigned seed, int trials,
                               BandFourth expected) {
  BandFourth fourth = BandFourth::K;
  const PolySystem<Rational> band = build_implicit_band_system(b, t, &fourth);
  ASSERT_EQ(band.equations.size(), 4u);
  EXPECT_EQ(fourth, expected);
  const int o2 = t.obstacle_piece_2 < 0 ? t.obstacle.piece : t.obstacle_piece_2;
  const RationalBezierPiece& A = b.obstacle_piece(t.obstacle);
  const RationalBezierPiece& B = b.obstacle_piece({t.obstacle.curve, o2});
  ImplicitContactTuple tuple;
  tuple.obstacles = {t.obstacle, {t.obstacle.curve, o2}};
  tuple.chart = t.chart;
  tuple.v_spans = {{A.u0, A.u1}, {B.u0, B.u1}};
  const PolySystem<Rational> sys = b.build(tuple);
  const int d = b.robot().degree();
  auto pw = [](const Rational& x, int n) {
    Rational r(1);
    for (int k = 0; k < n; ++k) r = r * x;
    return r;
  };
  std::mt19937 rng(seed);
  int checked = 0;
  for (int trial = 0; trial < 40 * trials && checked < trials; ++trial) {
    std::vector<Rational> x;
    for (const auto& [lo, hi] : band.box) x.push_back(pick(rng, lo, hi));
    const Rational& e = x[kIBandStep];
    if (e.is_zero()) continue;
    const Rational v1 = t.obstacle_piece_2 < 0 ? x[kIBandV1] : A.u1 - x[kIBandV1] * e;
    const Rational v2 = t.obstacle_piece_2 < 0 ? v1 + e : B.u0 + (Rational(1) - x[kIBandV1]) * e;
    if (v1 < A.u0 || v1 > A.u1 || v2 < B.u0 || v2 > B.u1) continue;
    ++checked;
    const Rational s = x[kIBandS];
    const std::vector<Rational> y{v1, x[kIBandX1], x[kIBandY1], v2, s};
    std::vector<Rational> f, g;
    for (const auto& eq : sys.equations) f.push_back(eq.evaluate(y));
    for (const auto& eq : band.equations) g.push_back(eq.evaluate(x));
    const Rational V1 = exact_at(A, v1).w, V2 = exact_at(B, v2).w, w = Rational(1) + s * s;
    const Rational den = w * V1 * V2;
    const std::string where = "seed " + std::to_string(seed) + " trial " + std::to_string(trial);
    EXPECT_EQ(f[0], g[0]) << where;
    EXPECT_EQ(f[1], e * g[1] + pw(den, d) * f[0]) << where;
    EXPECT_EQ(pw(w, d - 1) * pw(V1, d - 1) * pw(V2, d + 1) * f[2], V1 * V2 * g[1] - e * g[2]) << where;
    const Rational nh2 = fourth == BandFourth::K ? g[2] + e * g[3] : g[3];
    EXPECT_EQ(V1 * V1 * f[3], V1 * V2 * g[1] + e * nh2) << where;
  }
  EXPECT_EQ(checked, trials) << "seed " << seed << ": too few points inside the pieces";
}

TEST(BandSystem, TheImplicitBandMatchesTheImplicitTwoContactSystemOffTheDiagonal) {
  // The implicit ellipse x^2 + 4 y^2 < 4 in the elliptic wall (rational quadratic pieces, C^1 at
  // their knots): on one piece (K) and straddling the knot between pieces 1 and 2 (M2 H2).
  const Scene scene = read_scene(std::string(KCONTACT_TEST_DATA) + "/scenes/implicit-ellipse-wall.json");
  const ImplicitContactBuilder b(implicit_slice_exact(scene.robot, Rational(0)), scene.obstacles);
  unsigned seed = 500;
  for (const bool straddle : {false, true})
    for (int chart = 0; chart < 2; ++chart) {
      ImplicitBandTuple t;
      t.obstacle = {0, 1};
      t.obstacle_piece_2 = straddle ? 2 : -1;
      t.chart = chart;
      t.width = q(1, 4);
      SCOPED_TRACE("straddle " + std::to_string(straddle) + " chart " + std::to_string(chart));
      check_implicit_identities(b, t, seed++, 6, straddle ? BandFourth::SecondTangency : BandFourth::K);
    }
  // A second piece that does not follow the first (contacts are ordered by v).
  ImplicitBandTuple t;
  t.obstacle = {0, 2};
  t.obstacle_piece_2 = 1;
  t.width = q(1, 4);
  EXPECT_THROW((void)build_implicit_band_system(b, t), DomainError);
}

TEST(BandSystem, ACertifiedCurveLeavesAnImplicitOrderFourContact) {
#ifdef KCONTACT_SANITIZED
  GTEST_SKIP() << "a certified solve on rational pieces: too slow under the sanitizers";
#endif
  // The implicit ellipse in the elliptic wall: near one certified order-4 contact (the others
  // are its images under the common symmetries), the certified solve of the implicit band
  // system finds exactly one boundary point on the face e = 0, at the contact, and a certified
  // arc leaving it whose samples are 2-contact configurations (checked in double with the
  // robot's polynomial and the wall's NURBS evaluation).
  const Scene scene = read_scene(std::string(KCONTACT_TEST_DATA) + "/scenes/implicit-ellipse-wall.json");
  const ImplicitRobotSlice robot = implicit_slice_exact(scene.robot, Rational(0));
  const ImplicitContactBuilder b(robot, scene.obstacles);
  const NurbsCurve& wall = scene.obstacles.at(0);
  const ImplicitCurvatureContactResult cc = find_implicit_curvature_contacts(b);
  ASSERT_EQ(cc.status, "complete");
  const ImplicitCurvatureContact* k = nullptr;
  for (const auto& c : cc.contacts)
    if (c.certified) {
      k = &c;
      break;
    }
  ASSERT_NE(k, nullptr);
  const RationalBezierPiece& op = b.obstacle_piece(k->obstacle);
  const ChartPoint cp = theta_to_chart(k->q.theta);
  ImplicitBandTuple t;
  t.obstacle = k->obstacle;
  t.chart = cp.chart;
  t.width = (op.u1 - op.u0) / Rational(8);
  PolySystem<Rational> sys = build_implicit_band_system(b, t);
  auto near = [](const std::pair<Rational, Rational>& dom, double c, double r) {
    return std::pair<Rational, Rational>{std::max(dom.first, Rational(c - r)), std::min(dom.second, Rational(c + r))};
  };
  const double dv = (op.u1 - op.u0).to_double() / 8;
  sys.box[kIBandV1] = near(sys.box[kIBandV1], k->v, dv);
  sys.box[kIBandX1] = near(sys.box[kIBandX1], k->X, 0.25);
  sys.box[kIBandY1] = near(sys.box[kIBandY1], k->Y, 0.25);
  sys.box[kIBandStep] = {Rational(0), t.width / Rational(2)};
  sys.box[kIBandS] = near(sys.box[kIBandS], cp.s, 0.125);
  for (auto& e : sys.equations) e = e.restrict_to_box(sys.box);
  for (auto& c : sys.conditions) c.poly = c.poly.restrict_to_box(sys.box);
  sys.exact_equations.reset();
  CurveSolverOptions so;
  so.max_boxes = 100'000;
  so.keep_certificate = false;
  const CurveSolveResult r = solve_curve(sys.cast<Interval>(), so);
  std::printf("implicit order-4 contact at v = %.6f: %s, %zu boxes, %zu vertices, %zu edges\n", k->v, to_string(r.status),
              r.stats.boxes, r.vertices.size(), r.edges.size());
  ASSERT_EQ(r.status, CurveStatus::Complete);
  int on_face = -1, count = 0;
  for (std::size_t i = 0; i < r.vertices.size(); ++i) {
    const CurveVertex& v = r.vertices[i];
    if (v.kind != CurveVertexKind::DomainBoundary || !(v.box[kIBandStep][0] <= 0)) continue;
    ++count;
    on_face = static_cast<int>(i);
  }
  ASSERT_EQ(count, 1);
  const CurveVertex& v0 = r.vertices[static_cast<std::size_t>(on_face)];
  EXPECT_TRUE(v0.certified) << v0.reason;
  EXPECT_NEAR(v0.point[kIBandV1], k->v, 1e-9);
  EXPECT_NEAR(v0.point[kIBandX1], k->X, 1e-9);
  EXPECT_NEAR(v0.point[kIBandY1], k->Y, 1e-9);
  EXPECT_NEAR(chart_to_theta(cp.chart, v0.point[kIBandS]), k->q.theta, 1e-9);
  ASSERT_EQ(v0.edges.size(), 1u);
  const CurveEdge& e = r.edges[static_cast<std::size_t>(v0.edges[0])];
  EXPECT_TRUE(e.certified) << e.reason;
  ASSERT_GE(e.samples.size(), 3u);
  std::size_t checked = 0;
  for (const std::vector<double>& x : e.samples) {
    if (!(x[kIBandStep] > 1e-6)) continue;
    const double v1 = x[kIBandV1], v2 = v1 + x[kIBandStep], th = chart_to_theta(cp.chart, x[kIBandS]);
    const double ct = std::cos(th), st = std::sin(th);
    const auto d1 = wall.derivatives(v1, 1), d2 = wall.derivatives(v2, 1);
    // p2 = p1 + R^-1 (D(v2) - D(v1)).
    const double dx = d2[0][0] - d1[0][0], dy = d2[0][1] - d1[0][1];
    const std::array<std::array<double, 2>, 2> p{{{x[kIBandX1], x[kIBandY1]}, {x[kIBandX1] + ct * dx + st * dy, x[kIBandY1] - st * dx + ct * dy}}};
    for (int c = 0; c < 2; ++c) {
      const auto jet = robot.jet(p[static_cast<std::size_t>(c)][0], p[static_cast<std::size_t>(c)][1]);
      EXPECT_LT(std::abs(jet[0]), 1e-10) << "sample contact " << c;
      // The robot's tangent (-F_Y, F_X), turned by theta, anti-parallel to D'.
      const auto& dd = c == 0 ? d1[1] : d2[1];
      const double tx = ct * -jet[2] - st * jet[1], ty = st * -jet[2] + ct * jet[1];
      const double n = std::hypot(tx, ty) * std::hypot(dd[0], dd[1]);
      EXPECT_LT(std::abs(tx * dd[1] - ty * dd[0]) / n, 1e-9) << "sample contact " << c;
      EXPECT_LT(tx * dd[0] + ty * dd[1], 0);
    }
    ++checked;
  }
  EXPECT_GT(checked, 0u);
}

TEST(BandSystem, RejectsBadTuples) {
  const RigidTwoContactBuilder b(ellipse(q(2), q(1)), {ellipse(q(3), q(2), q(0), q(0), false)});
  BandTuple t;
  t.width = q(1, 4);
  t.ratio = q(1);
  t.chart = 2;
  EXPECT_THROW((void)build_band_system(b, t), DomainError);
  t.chart = 0;
  t.width = q(0);
  EXPECT_THROW((void)build_band_system(b, t), DomainError);
  t.width = q(1, 4);
  t.robot_piece = 9;
  EXPECT_THROW((void)build_band_system(b, t), DomainError);
}

/// The certified curve solver on the band system near each certified order-4 contact: one
/// certified boundary point on the face step = 0, at the order-4 contact, and a certified arc
/// leaving it into the band whose samples are 2-contact configurations (both contacts touching,
/// tangents anti-parallel, the contacts apart).
/// `distinct`: how many distinct robot parameters u to try (0: every contact; the ellipses'
/// contacts repeat by symmetry, and each of their solves takes about 15 s).
void expect_curves_through_order_four(const RigidTwoContactBuilder& builder, const char* what, std::size_t distinct = 0) {
  const CurvatureContactResult cc = find_curvature_contacts(builder);
  ASSERT_EQ(cc.status, "complete") << what;
  ASSERT_FALSE(cc.contacts.empty()) << what;
  const NurbsCurve& robot = builder.robot();
  std::size_t through = 0;
  std::vector<double> tried;
  for (const CurvatureContact& k : cc.contacts) {
    if (!k.certified) continue;
    if (distinct > 0) {
      bool seen = false;
      for (const double u : tried) seen = seen || std::abs(u - k.u) < 1e-9;
      if (seen) continue;
      if (tried.size() == distinct) break;
      tried.push_back(k.u);
    }
    const NurbsCurve& obstacle = builder.obstacles().at(static_cast<std::size_t>(k.obstacle.curve));
    const RationalBezierPiece& rp = builder.robot_piece(k.robot_piece);
    const RationalBezierPiece& op = builder.obstacle_piece(k.obstacle);
    const ChartPoint cp = theta_to_chart(k.q.theta);
    // lambda = dv / du at the merge: R S' = lambda D' with anti-parallel tangents, so
    // lambda = -|S'| / |D'|.
    const Vec2 sp = robot.derivatives(k.u, 1)[1], dp = obstacle.derivatives(k.v, 1)[1];
    const double ratio = std::hypot(sp[0], sp[1]) / std::hypot(dp[0], dp[1]);
    BandTuple t;
    t.robot_piece = k.robot_piece;
    t.obstacle = k.obstacle;
    t.chart = cp.chart;
    t.blow_up = 0;
    t.width = (rp.u1 - rp.u0) / Rational(8);
    t.ratio = Rational(4 * ratio);
    PolySystem<Rational> sys = build_band_system(builder, t);
    // A box about the order-4 contact: the curve leaves it through its faces.
    auto near = [](const std::pair<Rational, Rational>& dom, double c, double r) {
      return std::pair<Rational, Rational>{std::max(dom.first, Rational(c - r)), std::min(dom.second, Rational(c + r))};
    };
    const double du = (rp.u1 - rp.u0).to_double() / 8, dv = (op.u1 - op.u0).to_double() / 8;
    sys.box[kBandU1] = near(sys.box[kBandU1], k.u, du);
    sys.box[kBandV1] = near(sys.box[kBandV1], k.v, dv);
    sys.box[kBandS] = near(sys.box[kBandS], cp.s, 0.125);
    sys.box[kBandStep] = {Rational(0), t.width / Rational(2)};
    sys.box[kBandRatio] = {Rational(-2 * ratio), Rational(-ratio / 2)};
    for (auto& e : sys.equations) e = e.restrict_to_box(sys.box);
    for (auto& c : sys.conditions) c.poly = c.poly.restrict_to_box(sys.box);
    sys.exact_equations.reset();
    CurveSolverOptions so;
    so.max_boxes = 100'000;
    const CurveSolveResult r = solve_curve(sys.cast<Interval>(), so);
    std::printf("%s: order-4 contact at u = %.6f, v = %.6f: %s, %zu boxes, %zu vertices, %zu edges\n", what, k.u, k.v,
                to_string(r.status), r.stats.boxes, r.vertices.size(), r.edges.size());
    ASSERT_EQ(r.status, CurveStatus::Complete) << what;
    // Exactly one solution point on the face step = 0 of the box: the order-4 contact.
    int on_face = -1, count = 0;
    for (std::size_t i = 0; i < r.vertices.size(); ++i) {
      const CurveVertex& v = r.vertices[i];
      if (v.kind != CurveVertexKind::DomainBoundary || !(v.box[kBandStep][0] <= 0)) continue;
      ++count;
      on_face = static_cast<int>(i);
    }
    ASSERT_EQ(count, 1) << what;
    const CurveVertex& v0 = r.vertices[static_cast<std::size_t>(on_face)];
    EXPECT_TRUE(v0.certified) << v0.reason;
    EXPECT_LE(v0.box[kBandU1][0], k.box[0][1]);
    EXPECT_GE(v0.box[kBandU1][1], k.box[0][0]);
    EXPECT_NEAR(v0.point[kBandU1], k.u, 1e-9);
    EXPECT_NEAR(v0.point[kBandV1], k.v, 1e-9);
    EXPECT_NEAR(chart_to_theta(cp.chart, v0.point[kBandS]), k.q.theta, 1e-9);
    ASSERT_EQ(v0.edges.size(), 1u) << what;
    const CurveEdge& e = r.edges[static_cast<std::size_t>(v0.edges[0])];
    EXPECT_TRUE(e.certified) << e.reason;
    ASSERT_GE(e.samples.size(), 3u);
    const TwoContactTuple tt{k.robot_piece, k.obstacle, k.robot_piece, k.obstacle, cp.chart, {}, {}, {}, {}};
    for (std::size_t i = 1; i < e.samples.size(); ++i) {
      const std::vector<double>& x = e.samples[i];
      if (!(x[kBandStep] > 1e-6)) continue;
      const std::array<double, 5> y = band_to_contacts(builder, t, x);
      const RigidConfiguration g = builder.configuration(tt, {y[0], y[1], y[2], y[3], y[4]});
      // Both contacts touch with anti-parallel tangents.
      for (int c = 0; c < 2; ++c) {
        const double u = y[static_cast<std::size_t>(2 * c)], v = y[static_cast<std::size_t>(2 * c + 1)];
        const auto p = robot.evaluate(u), d = obstacle.evaluate(v);
        const double cs = std::cos(g.theta), sn = std::sin(g.theta);
        const double px = cs * p[0] - sn * p[1] + g.x, py = sn * p[0] + cs * p[1] + g.y;
        EXPECT_LT(std::hypot(px - d[0], py - d[1]), 1e-10) << what << " sample " << i << " contact " << c;
        const Vec2 ds = robot.derivatives(u, 1)[1], dd = obstacle.derivatives(v, 1)[1];
        const double tx = cs * ds[0] - sn * ds[1], ty = sn * ds[0] + cs * ds[1];
        const double nt = std::hypot(tx, ty) * std::hypot(dd[0], dd[1]);
        EXPECT_LT(std::abs(tx * dd[1] - ty * dd[0]) / nt, 1e-9) << what << " sample " << i;
        EXPECT_LT(tx * dd[0] + ty * dd[1], 0) << what << " sample " << i;
      }
      EXPECT_GT(y[2] - y[0], 1e-7);
    }
    ++through;
  }
  EXPECT_GT(through, 0u) << what;
}

TEST(BandSystem, ACertifiedCurveLeavesTheOrderFourContactsOfAnEllipseInAnEllipticWall) {
#ifdef KCONTACT_SANITIZED
  GTEST_SKIP() << "two 15 s solves in Release: too slow under the sanitizers";
#endif
  // The rational pieces' weights raise the degrees: two of the four distinct robot points (the
  // other two are their images under the ellipses' common symmetry).
  expect_curves_through_order_four(
      RigidTwoContactBuilder(ellipse(q(2), q(1)), {ellipse(q(3), q(2), q(0), q(0), /*ccw=*/false)}), "ellipse in wall", 2);
}

TEST(BandSystem, ACertifiedCurveLeavesEveryOrderFourContactOfTheIritBandScene) {
  const Scene scene = read_scene(std::string(KCONTACT_TEST_DATA) + "/scenes/irit3-band.json");
  expect_curves_through_order_four(RigidTwoContactBuilder(robot_curve_at(scene.robot, 0.0), scene.obstacles), "irit3-band");
}

}  // namespace
}  // namespace kc
