// The rigid 2-contact builder (contact/) and the rigid 2-contact graph (graph/) on scenes with a
// closed-form answer.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "kcontact/bezier/rotation.hpp"
#include "kcontact/contact/rigid_two_contact.hpp"
#include "kcontact/graph/rigid_graph.hpp"
#include "kcontact/kernel/error.hpp"
#include "kcontact/solver/curve_solver.hpp"
#include "test_curves.hpp"
#include "test_support.hpp"

namespace kc {
namespace {

using test_curves::ellipse;
using test_curves::q;
using test_curves::segment;

using PS = PlacementStatus;

// The parts of an edge kept after its certified placement checks (graph/rigid_graph.hpp).
TEST(RigidGraph, CheckedFreePartsAreTheRunsBetweenCollisionsThatHoldAContactCheck) {
  using Parts = std::vector<std::array<std::size_t, 2>>;
  EXPECT_EQ(checked_free_parts({}), Parts{});
  EXPECT_EQ(checked_free_parts({PS::Contact, PS::Contact, PS::Contact}), (Parts{{0, 2}}));
  // A collision in the middle: two parts, each ending at it.
  EXPECT_EQ(checked_free_parts({PS::Contact, PS::Collision, PS::Contact}), (Parts{{0, 1}, {1, 2}}));
  // Collisions at both ends of a short curve: nothing survives.
  EXPECT_EQ(checked_free_parts({PS::Collision, PS::Collision}), Parts{});
  EXPECT_EQ(checked_free_parts({PS::Collision, PS::Unknown, PS::Collision}), Parts{});
  // An end in collision: the part runs to it.
  EXPECT_EQ(checked_free_parts({PS::Contact, PS::Unknown, PS::Collision}), (Parts{{0, 2}}));
  EXPECT_EQ(checked_free_parts({PS::Collision, PS::Contact, PS::Contact, PS::Collision, PS::Unknown}), (Parts{{0, 3}}));
  // Properties on random sequences.
  test::check_property("checked free parts", 2000, [] {
    const int n = *rc::gen::inRange(0, 14);
    std::vector<PS> st;
    for (int i = 0; i < n; ++i) st.push_back(static_cast<PS>(*rc::gen::inRange(0, 4)));
    const Parts parts = checked_free_parts(st);
    std::vector<int> covered(st.size(), 0);
    std::size_t last_end = 0;
    for (std::size_t p = 0; p < parts.size(); ++p) {
      const auto [a, b] = parts[p];
      RC_ASSERT(a <= b);
      RC_ASSERT(b < st.size());
      if (p > 0) RC_ASSERT(a >= last_end);  // in order, sharing at most a bounding collision
      last_end = b;
      bool contact = false;
      for (std::size_t i = a; i <= b; ++i) {
        const bool bound = (i == a || i == b) && st[i] == PS::Collision;
        RC_ASSERT(bound || st[i] != PS::Collision);  // no collision inside a part
        if (!bound) ++covered[i];
        contact = contact || st[i] == PS::Contact;
      }
      RC_ASSERT(contact);
      // Maximal: the part reaches a collision or the sequence's end on both sides.
      RC_ASSERT(a == 0 || st[a] == PS::Collision);
      RC_ASSERT(b + 1 == st.size() || st[b] == PS::Collision);
    }
    // Every contact-only check is inside exactly one part; a non-collision check outside every
    // part lies in a run with no contact-only check.
    for (std::size_t i = 0; i < st.size(); ++i) {
      if (st[i] == PS::Contact) RC_ASSERT(covered[i] == 1);
      RC_ASSERT(covered[i] <= 1);
      if (st[i] != PS::Collision && covered[i] == 0) {
        std::size_t lo = i, hi = i;
        while (lo > 0 && st[lo - 1] != PS::Collision) --lo;
        while (hi + 1 < st.size() && st[hi + 1] != PS::Collision) ++hi;
        for (std::size_t k = lo; k <= hi; ++k) RC_ASSERT(st[k] != PS::Contact);
      }
    }
  });
}



/// Lines y = -d/2 (solid below, running right to left) and y = d/2 (solid above), x in [-L, L].
std::vector<NurbsCurve> parallel_lines(const Rational& d, const Rational& L) {
  const Rational h = d / Rational(2);
  return {segment({L, -h}, {-L, -h}), segment({-L, h}, {L, h})};
}

/// The whole-graph tests run in the Release suite only.
#ifdef KCONTACT_SANITIZED
#define SKIP_WHOLE_GRAPHS_UNDER_SANITIZERS() \
  GTEST_SKIP() << "Release-only: the whole-graph builds take minutes under ASan/UBSan (the ellipse case runs there)"
#else
#define SKIP_WHOLE_GRAPHS_UNDER_SANITIZERS() static_cast<void>(0)
#endif

TEST(RigidTwoContact, EllipseCurveIsValid) {
  const NurbsCurve e = ellipse(q(2), q(1));
  EXPECT_TRUE(e.validate(2).empty());
  EXPECT_NEAR(e.signed_area(), 2 * std::numbers::pi, 1e-12);
  for (double u : {0.1, 0.9, 1.6, 2.5}) {
    const Vec2 p = e.evaluate(u);
    EXPECT_NEAR(p[0] * p[0] / 4 + p[1] * p[1], 1.0, 1e-14) << "u = " << u;
  }
}

TEST(RigidTwoContact, EveryCandidateSystemIsWellFormed) {
  const RigidTwoContactBuilder b(ellipse(q(1), q(1)), parallel_lines(q(2), q(4)));
  const auto tuples = b.candidate_tuples();
  ASSERT_FALSE(tuples.empty());
  for (const auto& t : tuples)
    for (const auto& s : b.diagonal_cover(t, q(1, 32) * b.robot_period())) {
      const auto sys = b.build(s);
      EXPECT_EQ(sys.equations.size(), 4u);
      EXPECT_EQ(sys.conditions.size(), 2u);
      EXPECT_EQ(sys.num_unknowns(), 5);
    }
}

TEST(RigidTwoContact, SystemVanishesAtAnExactTwoContact) {
  // The unit circle between the vertical lines x = 1 and x = -1 at theta = 0 (s = 0, chart 0)
  // touches them at its exact joints (1, 0) (u = 0) and (-1, 0) (u = 7/5). Line 0: x = 1, solid right, running down; line 1: x = -1, running up.
  std::vector<NurbsCurve> lines = {segment({q(1), q(4)}, {q(1), q(-4)}), segment({q(-1), q(-4)}, {q(-1), q(4)})};
  const RigidTwoContactBuilder b(ellipse(q(1), q(1)), lines);
  // u = 0 is the start of piece 0; u = 7/5 the start of piece 2. v = 1/2 on both lines (y = 0).
  const TwoContactTuple t{0, {0, 0}, 2, {1, 0}, 0, {}, {}, {}, {}};
  const auto sys = b.build(t);
  const std::vector<Rational> x = {q(0), q(1, 2), q(7, 5), q(1, 2), q(0)};
  for (const auto& e : sys.equations) EXPECT_TRUE(e.evaluate(x).is_zero());
  for (const auto& c : sys.conditions) EXPECT_GT(c.poly.evaluate(x).to_double() * c.sign, 0.0);  // anti-parallel
  // Off the solution, the chord equations do not vanish.
  std::vector<Rational> y = x;
  y[kS] = q(1, 10);
  EXPECT_FALSE(sys.equations[0].evaluate(y).is_zero() && sys.equations[1].evaluate(y).is_zero());
  const RigidConfigurationExact c = b.configuration_exact(t, x);
  EXPECT_TRUE(c.x.is_zero());
  EXPECT_TRUE(c.y.is_zero());
  EXPECT_EQ(c.cos_theta, q(1));
}

TEST(RigidTwoContact, DiagonalCoverAvoidsTheDiagonalAndCoversTheRest) {
  const RigidTwoContactBuilder b(ellipse(q(2), q(1)), parallel_lines(q(3), q(10)));
  const Rational h = q(1, 10);
  for (int p1 = 0; p1 < 4; ++p1)
    for (int p2 = p1; p2 < 4; ++p2) {
      const TwoContactTuple t{p1, {0, 0}, p2, {0, 0}, 0, {}, {}, {}, {}};
      const bool touches = b.touches_diagonal(t);
      EXPECT_EQ(touches, p1 == p2 || p2 == p1 + 1 || (p1 == 0 && p2 == 3)) << p1 << " " << p2;
      if (touches) {
        EXPECT_THROW((void)b.build(t), DomainError);
      }
      const auto cover = b.diagonal_cover(t, h);
      for (const auto& s : cover) EXPECT_FALSE(b.touches_diagonal(s));
      // Grid points of the two pieces at circular distance >= 2 h (u1 < u2 for the same piece) are covered.
      const auto& r1 = b.robot_piece(p1);
      const auto& r2 = b.robot_piece(p2);
      const double P = b.robot_period().to_double();
      for (int i = 0; i <= 20; ++i)
        for (int j = 0; j <= 20; ++j) {
          const double u1 = r1.u0.to_double() + (r1.u1 - r1.u0).to_double() * i / 20;
          const double u2 = r2.u0.to_double() + (r2.u1 - r2.u0).to_double() * j / 20;
          double d = std::abs(u2 - u1);
          d = std::min(d, P - d);
          if (d < 2 * h.to_double() + 1e-12 || (p1 == p2 && u2 <= u1)) continue;
          bool in = false;
          for (const auto& s : cover) {
            const double a0 = s.u1_span.empty() ? r1.u0.to_double() : s.u1_span[0].to_double();
            const double a1 = s.u1_span.empty() ? r1.u1.to_double() : s.u1_span[1].to_double();
            const double b0 = s.u2_span.empty() ? r2.u0.to_double() : s.u2_span[0].to_double();
            const double b1 = s.u2_span.empty() ? r2.u1.to_double() : s.u2_span[1].to_double();
            const double e = 1e-12;
            in = in || (u1 >= a0 - e && u1 <= a1 + e && u2 >= b0 - e && u2 <= b1 + e);
          }
          EXPECT_TRUE(in) << "pieces " << p1 << " " << p2 << ": (" << u1 << ", " << u2 << ") not covered";
        }
    }
  // Different obstacle curves: no diagonal.
  EXPECT_FALSE(b.touches_diagonal({0, {0, 0}, 0, {1, 0}, 0, {}, {}, {}, {}}));
}

TEST(RigidTwoContact, DiagonalCoverWithObstacleCellsCoversTheObstacleContactsApartOnce) {
  // With obstacle cells (width <= g, a fraction of the obstacle's domain) the cover leaves out
  // only |u2 - u1| < 2 h with |v2 - v1| < 2 g. Random points of each tuple (fixed seed): every
  // point outside that set lies in exactly one box (with its swap, for the tuple whose two
  // contacts use the same pieces), no point in two, and no box meets the diagonal. An open line
  // (one piece) and a closed circle (four pieces, wrapping at its seam) as the obstacle.
  const Rational h = q(1, 10), frac = q(1, 16);
  const unsigned seed = 20261225;
  std::mt19937 rng(seed);
  std::vector<NurbsCurve> obstacles = parallel_lines(q(3), q(10));
  obstacles.push_back(ellipse(q(1, 3), q(1, 3), q(5), q(0)));
  const RigidTwoContactBuilder b(ellipse(q(2), q(1)), obstacles);
  const double P = b.robot_period().to_double();
  for (const int k : {0, 2}) {
    const NurbsCurve& oc = b.obstacles()[static_cast<std::size_t>(k)];
    const double Q = (oc.domain_hi() - oc.domain_lo()).to_double(), g = frac.to_double() * Q;
    const bool wraps = b.obstacle_wraps(k);
    EXPECT_EQ(wraps, k == 2);
    const int no = b.obstacle_piece_count(k);
    for (int p1 = 0; p1 < 4; ++p1)
      for (int p2 = p1; p2 < 4; ++p2)
        for (int o1 = 0; o1 < no; ++o1)
          for (int o2 = (p1 == p2 ? o1 : 0); o2 < no; ++o2) {
            const TwoContactTuple t{p1, {k, o1}, p2, {k, o2}, 0, {}, {}, {}, {}};
            if (!b.touches_diagonal(t)) continue;
            const auto cover = b.diagonal_cover(t, h, frac);
            const auto old = b.diagonal_cover(t, h);
            EXPECT_GT(cover.size(), old.size()) << "obstacle " << k << " tuple " << to_string(t);
            for (const auto& s : cover) EXPECT_FALSE(b.touches_diagonal(s)) << to_string(s);
            const auto &r1 = b.robot_piece(p1), &r2 = b.robot_piece(p2);
            const auto &d1 = b.obstacle_piece({k, o1}), &d2 = b.obstacle_piece({k, o2});
            auto in = [](const std::vector<Rational>& sp, const RationalBezierPiece& p, double x) {
              const double lo = sp.empty() ? p.u0.to_double() : sp[0].to_double();
              const double hi = sp.empty() ? p.u1.to_double() : sp[1].to_double();
              return x > lo && x < hi;
            };
            auto count = [&](double u1, double v1, double u2, double v2) {
              int n = 0;
              for (const auto& s : cover)
                n += in(s.u1_span, r1, u1) && in(s.v1_span, d1, v1) && in(s.u2_span, r2, u2) && in(s.v2_span, d2, v2);
              return n;
            };
            auto pick = [&](const RationalBezierPiece& p) {
              return std::uniform_real_distribution<double>(p.u0.to_double(), p.u1.to_double())(rng);
            };
            for (int i = 0; i < 400; ++i) {
              const double u1 = pick(r1), u2 = pick(r2), v1 = pick(d1), v2 = pick(d2);
              int n = count(u1, v1, u2, v2);
              if (RigidTwoContactBuilder::is_diagonal(t)) n += count(u2, v2, u1, v1);
              double du = std::abs(u2 - u1), dv = std::abs(v2 - v1);
              du = std::min(du, P - du);
              if (wraps) dv = std::min(dv, Q - dv);
              EXPECT_LE(n, 1) << "seed " << seed << " point " << i << " of " << to_string(t);
              if (du >= 2 * h.to_double() + 1e-9 || dv >= 2 * g + 1e-9) {
                EXPECT_EQ(n, 1) << "seed " << seed << " point " << i << " of " << to_string(t) << ": (" << u1 << ", " << v1
                                << ", " << u2 << ", " << v2 << ")";
              }
            }
          }
  }
  EXPECT_THROW((void)b.diagonal_cover({0, {0, 0}, 0, {0, 0}, 0, {}, {}, {}, {}}, h, q(-1)), DomainError);
}

TEST(RigidTwoContact, ObstacleSpansKeepABoxOffTheDiagonal) {
  // Both contacts on robot piece 0 and obstacle piece 0 of one line: the box meets the diagonal
  // u1 = u2, v1 = v2 unless the v spans are apart (touches_diagonal decides exactly).
  const RigidTwoContactBuilder b(ellipse(q(2), q(1)), parallel_lines(q(3), q(10)));
  const auto& o = b.obstacle_piece({0, 0});
  const Rational mid = (o.u0 + o.u1) / q(2), eps = (o.u1 - o.u0) / q(1000);
  TwoContactTuple t{0, {0, 0}, 0, {0, 0}, 0, {}, {}, {}, {}};
  EXPECT_TRUE(b.touches_diagonal(t));
  t.v1_span = {o.u0, mid};
  t.v2_span = {mid, o.u1};  // they share v = mid
  EXPECT_TRUE(b.touches_diagonal(t));
  EXPECT_THROW((void)b.build(t), DomainError);
  t.v2_span = {mid + eps, o.u1};
  EXPECT_FALSE(b.touches_diagonal(t));
  const auto sys = b.build(t);
  EXPECT_EQ(sys.box[kV1].first, o.u0);
  EXPECT_EQ(sys.box[kV1].second, mid);
  EXPECT_EQ(sys.box[kV2].first, mid + eps);
  EXPECT_EQ(sys.box[kV2].second, o.u1);
  // The restricted system is the whole-piece one on the sub-box: equal values at a point of it.
  const auto whole = b.build_rigid({{0, {0, 0}}, {0, {0, 0}}}, 0);
  const std::vector<Rational> x = {b.robot_piece(0).u0 + q(1, 7), o.u0 + (mid - o.u0) / q(3), b.robot_piece(0).u0 + q(2, 7),
                                   mid + eps + (o.u1 - mid) / q(5), q(1, 3)};
  ASSERT_EQ(sys.equations.size(), whole.equations.size());
  for (std::size_t i = 0; i < sys.equations.size(); ++i) EXPECT_EQ(sys.equations[i].evaluate(x), whole.equations[i].evaluate(x));
  // A span outside its piece, or empty, is refused.
  t.v1_span = {o.u0 - q(1), mid};
  EXPECT_THROW((void)b.build(t), DomainError);
  t.v1_span = {mid, mid};
  EXPECT_THROW((void)b.build(t), DomainError);
}

TEST(RigidTwoContact, PruningKeepsTheTuplesThatHaveSolutions) {
  // The ellipse between lines: the solutions use one contact per line; those tuples must survive.
  const RigidTwoContactBuilder b(ellipse(q(2), q(1)), parallel_lines(q(3), q(10)));
  RigidTwoContactBuilder::PruneStats ps;
  const auto tuples = b.candidate_tuples(&ps);
  EXPECT_EQ(ps.total, 2u * 8 * 9 / 2);  // 8 contacts (4 robot pieces x 2 lines), unordered pairs, 2 charts
  EXPECT_GT(ps.pruned_distance + ps.pruned_angle, 0u);
  bool cross_lines = false;
  for (const auto& t : tuples) cross_lines = cross_lines || t.obstacle_1.curve != t.obstacle_2.curve;
  EXPECT_TRUE(cross_lines);
}

TEST(RigidTwoContact, PruningKeepsEveryClosedFormTwoContact) {
  // Ellipse (2, 1) between lines at gap d: the 2-contacts have sin^2 theta = (d^2 / 4 - 1) / 3,
  // touching the lower line at the rotated ellipse's lowest point and the upper line at its
  // highest. For several gaps and all four angles, the tuple of the two touching robot pieces
  // (either neighbour when a point is near a piece boundary) must survive candidate_tuples.
  const NurbsCurve robot = ellipse(q(2), q(1));
  for (const long d10 : {21L, 26L, 30L, 34L, 39L}) {
    const RigidTwoContactBuilder b(robot, parallel_lines(q(d10, 10), q(10)));
    const auto tuples = b.candidate_tuples();
    const double d = d10 / 10.0, th0 = std::asin(std::sqrt((d * d / 4 - 1) / 3));
    for (const double th : {th0, -th0, std::numbers::pi - th0, th0 - std::numbers::pi}) {
      const double c = std::cos(th), sn = std::sin(th);
      const double lo = robot.domain_lo().to_double(), hi = robot.domain_hi().to_double();
      double ulow = lo, uhigh = lo, ylow = 1e9, yhigh = -1e9;
      for (int k = 0; k < 20000; ++k) {
        const double u = lo + (hi - lo) * k / 20000;
        const Vec2 p = robot.evaluate(u);
        const double y = sn * p[0] + c * p[1];
        if (y < ylow) ylow = y, ulow = u;
        if (y > yhigh) yhigh = y, uhigh = u;
      }
      ASSERT_NEAR(yhigh - ylow, d, 1e-6);
      auto pieces_at = [&](double u) {
        std::vector<int> r;
        for (int i = 0; i < b.robot_piece_count(); ++i) {
          const auto& p = b.robot_piece(i);
          if (p.u0.to_double() - 1e-3 <= u && u <= p.u1.to_double() + 1e-3) r.push_back(i);
        }
        return r;
      };
      const int chart = theta_to_chart(th).chart;
      bool kept = false;
      for (const auto& t : tuples) {
        if (t.chart != chart || t.obstacle_1.curve == t.obstacle_2.curve) continue;
        const int rl = t.obstacle_1.curve == 0 ? t.robot_piece_1 : t.robot_piece_2;
        const int rh = t.obstacle_1.curve == 0 ? t.robot_piece_2 : t.robot_piece_1;
        const auto pl = pieces_at(ulow), ph = pieces_at(uhigh);
        kept = kept || (std::count(pl.begin(), pl.end(), rl) > 0 && std::count(ph.begin(), ph.end(), rh) > 0);
      }
      EXPECT_TRUE(kept) << "gap " << d << ", theta " << th;
    }
  }
}

TEST(RigidTwoContact, RotationRangesContainEveryAntiParallelTangency) {
  // For robot points u on each piece, the rotation theta that makes the robot tangent
  // anti-parallel to the lower line's direction (-1, 0) is a tangency with dot < 0: its s (in
  // its chart) must lie in that contact's certified rotation ranges. Ranges must also prune: some
  // (piece, chart) ranges cover less than the whole s-domain.
  const NurbsCurve robot = ellipse(q(2), q(1));
  const RigidTwoContactBuilder b(robot, parallel_lines(q(3), q(10)));
  double covered_min = 2;
  for (int i = 0; i < b.robot_piece_count(); ++i)
    for (int chart = 0; chart < 2; ++chart) {
      const auto r = b.rotation_ranges(i, {0, 0}, chart);
      double covered = 0;
      for (const auto& x : r) covered += (x[1] - x[0]).to_double();
      covered_min = std::min(covered_min, covered);
      const auto& p = b.robot_piece(i);
      for (int k = 1; k < 16; ++k) {
        const double u = p.u0.to_double() + (p.u1 - p.u0).to_double() * k / 16;
        const Vec2 t = robot.derivatives(u, 1)[1];
        // R(theta) t points along +x: theta = -atan2(t_y, t_x).
        const ChartPoint cp = theta_to_chart(-std::atan2(t[1], t[0]));
        if (cp.chart != chart) continue;
        bool in = false;
        for (const auto& x : r) in = in || (x[0].to_double() <= cp.s + 1e-12 && cp.s <= x[1].to_double() + 1e-12);
        EXPECT_TRUE(in) << "piece " << i << " chart " << chart << " u = " << u << " s = " << cp.s;
      }
    }
  EXPECT_LT(covered_min, 1.0);
  EXPECT_TRUE(RigidTwoContactBuilder::ranges_meet({{q(0), q(1)}}, {{q(1), q(2)}}));
  EXPECT_FALSE(RigidTwoContactBuilder::ranges_meet({{q(0), q(1, 2)}, {q(3, 4), q(1)}}, {{q(-1), q(-1, 2)}, {q(5, 8), q(11, 16)}}));
}

/// Every contact of the sample touches: the robot point placed by q equals the obstacle point.
void expect_touches(const NurbsCurve& robot, const std::vector<NurbsCurve>& obstacles, const GraphSample& s) {
  const double c = std::cos(s.q[2]), sn = std::sin(s.q[2]);
  for (const auto& ct : s.contacts) {
    const Vec2 p = robot.evaluate(ct.u);
    const Vec2 o = obstacles[static_cast<std::size_t>(ct.obstacle)].evaluate(ct.v);
    EXPECT_NEAR(c * p[0] - sn * p[1] + s.q[0], o[0], 1e-10);
    EXPECT_NEAR(sn * p[0] + c * p[1] + s.q[1], o[1], 1e-10);
  }
}

/// The curve moved rigidly: p -> R p + t with cos = c, sin = s (c^2 + s^2 = 1, exact).
NurbsCurve moved(const NurbsCurve& k, const Rational& c, const Rational& s, const RPoint& t) {
  std::vector<RPoint> pts;
  for (const auto& p : k.points()) pts.push_back({c * p[0] - s * p[1] + t[0], s * p[0] + c * p[1] + t[1]});
  return NurbsCurve(k.degree(), k.knots(), pts, k.weights(), k.closed());
}

std::map<GraphVertexKind, int> kinds(const RigidGraph& g) {
  std::map<GraphVertexKind, int> m;
  for (const auto& v : g.vertices) ++m[v.kind];
  return m;
}

/// The angle t0 in [0, pi/2] at which the ellipse (2, 1) is 3 wide normal to the lines:
/// 4 (a^2 sin^2 t0 + b^2 cos^2 t0) = d^2.
double ellipse_lines_angle() {
  const double a = 2, bb = 1, d = 3;
  return std::asin(std::sqrt((d * d / 4 - bb * bb) / (a * a - bb * bb)));
}

/// The ellipse-between-lines answer, in the frame moved by (alpha, t): every sample's centre,
/// moved back, lies on y = 0 and its theta - alpha is one of the four closed-form angles; the
/// edges cover the four angles once each.
void expect_ellipse_lines(const RigidGraph& g, double alpha, double tx, double ty) {
  const double t0 = ellipse_lines_angle();
  const double thetas[4] = {t0, std::numbers::pi - t0, -t0, -(std::numbers::pi - t0)};
  ASSERT_EQ(g.edges.size(), 4u);
  std::vector<int> seen(4, 0);
  for (const auto& e : g.edges) {
    ASSERT_GE(e.samples.size(), 2u);
    EXPECT_TRUE(e.topology_certified) << e.reason;
    int which = -1;
    for (int k = 0; k < 4; ++k)
      if (std::abs(std::remainder(e.samples.front().q[2] - alpha - thetas[k], 2 * std::numbers::pi)) < 1e-9) which = k;
    ASSERT_GE(which, 0) << "theta " << e.samples.front().q[2];
    ++seen[which];
    double xmin = 1e9, xmax = -1e9;
    for (const auto& s : e.samples) {
      const double x = s.q[0] - tx, y = s.q[1] - ty;
      const double bx = std::cos(alpha) * x + std::sin(alpha) * y, by = -std::sin(alpha) * x + std::cos(alpha) * y;
      EXPECT_NEAR(by, 0.0, 1e-10);
      EXPECT_NEAR(std::remainder(s.q[2] - alpha - thetas[which], 2 * std::numbers::pi), 0.0, 1e-10);
      xmin = std::min(xmin, bx), xmax = std::max(xmax, bx);
    }
    EXPECT_GT(xmax - xmin, 15.0);
  }
  EXPECT_EQ(seen, std::vector<int>({1, 1, 1, 1}));
}

/// The ellipse's pieces traversed twice: a closed curve with positive curvature everywhere that
/// turns around twice (so it is not convex), with positive signed area.
NurbsCurve ellipse_twice(const Rational& a, const Rational& b) {
  const NurbsCurve e = ellipse(a, b);
  std::vector<RPoint> pts = e.points();
  std::vector<Rational> w = e.weights();
  const std::size_t n = pts.size();
  for (std::size_t i = 1; i < n; ++i) pts.push_back(pts[i]), w.push_back(w[i]);
  std::vector<Rational> k = e.knots();
  const Rational period = e.domain_hi() - e.domain_lo();
  k.pop_back();  // the end knot of multiplicity 3 becomes an inner knot of multiplicity 2
  for (std::size_t i = 3; i < e.knots().size(); ++i) k.push_back(e.knots()[i] + period);
  return NurbsCurve(2, k, pts, w, true);
}

/// A wall down the line x = 0, round a parabolic corner, then right along y = 0 (solid on the
/// left: the quadrant x, y > 0), as a quadratic B-spline of three pieces: straight, the corner
/// (turning left by pi / 2), straight. With `u`, a second corner turns up the line x = 2 (four
/// pieces, pi in all: the solid is inside the U). Reversed, the corners turn right.
NurbsCurve corner_wall(bool u) {
  if (!u)
    return NurbsCurve(2, {q(0), q(0), q(0), q(1), q(2), q(3), q(3), q(3)},
                      {{q(0), q(3)}, {q(0), q(2)}, {q(0), q(0)}, {q(2), q(0)}, {q(3), q(0)}}, {}, false);
  return NurbsCurve(2, {q(0), q(0), q(0), q(1), q(2), q(3), q(4), q(4), q(4)},
                    {{q(0), q(3)}, {q(0), q(2)}, {q(0), q(0)}, {q(2), q(0)}, {q(2), q(2)}, {q(2), q(3)}}, {}, false);
}

TEST(RigidTwoContact, ConvexityOfTheRobotAndTheWallsIsExact) {
  const std::vector<NurbsCurve> walls = {
      ellipse(q(1), q(1), q(6), q(0)),               // 0: a round blob (counter-clockwise, solid inside)
      ellipse(q(8), q(6), q(0), q(0), false),        // 1: a room wall (clockwise, solid outside)
      corner_wall(false),                            // 2: a convex corner of a solid
      corner_wall(false).reversed(),                 // 3: a reflex corner (the solid around it)
      corner_wall(true),                             // 4: two convex corners, pi in all
  };
  const RigidTwoContactBuilder b(ellipse(q(2), q(1)), walls);
  EXPECT_TRUE(b.robot_strictly_convex());
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      EXPECT_TRUE(b.convex_wall({0, i}, {0, j})) << i << " " << j;  // the whole blob is convex
      EXPECT_FALSE(b.convex_wall({1, i}, {1, j})) << i << " " << j;  // the room bends away from its solid
    }
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      EXPECT_TRUE(b.convex_wall({2, i}, {2, j})) << i << " " << j;  // pi / 2 in all
      // Reversed: only a straight piece with itself (the line argument).
      EXPECT_EQ(b.convex_wall({3, i}, {3, j}), i == j && i != 1) << i << " " << j;
    }
  EXPECT_TRUE(b.convex_wall({4, 0}, {4, 1}));
  EXPECT_TRUE(b.convex_wall({4, 2}, {4, 3}));
  EXPECT_TRUE(b.convex_wall({4, 1}, {4, 1}));
  EXPECT_FALSE(b.convex_wall({4, 0}, {4, 2}));  // down to up: turns by pi, not shown
  EXPECT_FALSE(b.convex_wall({4, 1}, {4, 2}));
  EXPECT_FALSE(b.convex_wall({4, 0}, {4, 3}));
  // Pieces of different curves: only when they lie on one line (x = 0 in both).
  EXPECT_TRUE(b.convex_wall({2, 0}, {4, 0}));
  EXPECT_FALSE(b.convex_wall({2, 0}, {4, 3}));  // parallel, 2 apart
  EXPECT_FALSE(b.convex_wall({0, 0}, {1, 0}));
  EXPECT_THROW(b.convex_wall({0, 0}, {5, 0}), DomainError);

  // Robots that are not strictly convex: turning around twice, a dent, a straight side.
  EXPECT_FALSE(RigidTwoContactBuilder(ellipse_twice(q(2), q(1)), walls).robot_strictly_convex());
  const std::vector<RPoint> dent = {{q(0), q(0)}, {q(4), q(0)}, {q(4), q(4)}, {q(2), q(1)}, {q(0), q(4)}, {q(0), q(0)}, {q(4), q(0)}};
  const NurbsCurve dented(2, {q(0), q(1), q(2), q(3), q(4), q(5), q(6), q(7), q(8), q(9)}, dent, {}, true);
  EXPECT_FALSE(RigidTwoContactBuilder(dented, walls).robot_strictly_convex());
  const std::vector<RPoint> box = {{q(0), q(0)}, {q(2), q(0)}, {q(4), q(0)}, {q(4), q(4)}, {q(0), q(4)}, {q(0), q(0)}, {q(2), q(0)}};
  const NurbsCurve flat(2, {q(0), q(1), q(2), q(3), q(4), q(5), q(6), q(7), q(8), q(9)}, box, {}, true);
  EXPECT_FALSE(RigidTwoContactBuilder(flat, walls).robot_strictly_convex());
  const std::vector<RPoint> square = {{q(0), q(0)}, {q(4), q(0)}, {q(4), q(4)}, {q(0), q(4)}, {q(0), q(0)}, {q(4), q(0)}};
  const NurbsCurve rounded(2, {q(0), q(1), q(2), q(3), q(4), q(5), q(6), q(7), q(8)}, square, {}, true);
  EXPECT_TRUE(RigidTwoContactBuilder(rounded, walls).robot_strictly_convex());  // four parabolic arcs

  // The pruning: every pair on the blob, on the corner, on one straight piece, in both charts.
  RigidTwoContactBuilder::PruneStats ps;
  const auto kept = b.candidate_tuples(&ps);
  EXPECT_GT(ps.pruned_convex, 0u);
  for (const auto& t : kept) EXPECT_FALSE(b.convex_wall(t.obstacle_1, t.obstacle_2)) << to_string(t);
  RigidTwoContactBuilder::PruneStats none;
  RigidTwoContactBuilder(dented, walls).candidate_tuples(&none);
  EXPECT_EQ(none.pruned_convex, 0u);
}

TEST(RigidTwoContact, ConvexityIsInvariantUnderRigidMotionAndKnotInsertion) {
  // The turning count looks at where the tangent passes the direction (1, 0), so rotate the
  // shapes through exact rational angles (cos, sin) = ((1 - t^2), 2 t) / (1 + t^2), t = k / 4
  // (the identity and quarter turns, t = 0 and +-1, are included: joins with tangents exactly
  // along the axes), move them, and insert a knot: the answers must not change.
  const NurbsCurve e = ellipse(q(3, 2), q(2, 3)), twice = ellipse_twice(q(3, 2), q(2, 3));
  const std::vector<RPoint> sq = {{q(0), q(0)}, {q(4), q(0)}, {q(4), q(4)}, {q(0), q(4)}, {q(0), q(0)}, {q(4), q(0)}};
  const NurbsCurve rounded(2, {q(0), q(1), q(2), q(3), q(4), q(5), q(6), q(7), q(8)}, sq, {}, true);
#ifdef KCONTACT_SANITIZED
  const std::vector<long> ks = {0, 4};
#else
  const std::vector<long> ks = {-12, -4, -1, 0, 1, 3, 4, 12};
#endif
  for (const long k : ks) {
    const Rational t = q(k, 4), d = q(1) + t * t;
    const Rational c = (q(1) - t * t) / d, sn = q(2) * t / d;
    const RPoint shift = {q(k, 3), q(-k, 5)};
    const auto place = [&](const NurbsCurve& curve, bool insert) {
      const NurbsCurve m = moved(curve, c, sn, shift);
      const Rational u = m.domain_lo() + (m.domain_hi() - m.domain_lo()) * q(12 + k + 1, 27);
      return insert ? m.insert_knot(u) : m;
    };
    for (const bool insert : {false, true}) {
      const std::string ctx = "t = " + std::to_string(k) + "/4" + (insert ? ", knot inserted" : "");
      const std::vector<NurbsCurve> walls = {place(ellipse(q(1), q(1), q(5), q(0)), insert),
                                             place(ellipse(q(1), q(1), q(-5), q(0), false), insert)};
      const RigidTwoContactBuilder b(place(e, insert), walls);
      EXPECT_TRUE(b.robot_strictly_convex()) << ctx;
      EXPECT_TRUE(RigidTwoContactBuilder(place(rounded, insert), walls).robot_strictly_convex()) << ctx;
      EXPECT_FALSE(RigidTwoContactBuilder(place(twice, insert), walls).robot_strictly_convex()) << ctx;
      const int n = b.obstacle_piece_count(0);
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          EXPECT_TRUE(b.convex_wall({0, i}, {0, j})) << ctx << ": blob " << i << " " << j;
          EXPECT_FALSE(b.convex_wall({1, i}, {1, j})) << ctx << ": clockwise " << i << " " << j;
        }
    }
  }
}

#ifndef KCONTACT_SANITIZED
TEST(RigidTwoContact, PrunedConvexWallTuplesHaveNoSolution) {
  // What the pruning claims, checked by the certified curve solver: the ellipse (2, 1) against a
  // round blob of radius 1 and against the convex corner, two contacts on different robot pieces.
  const RigidTwoContactBuilder b(ellipse(q(2), q(1)), {ellipse(q(1), q(1), q(4), q(0)), corner_wall(false)});
  ASSERT_TRUE(b.robot_strictly_convex());
  CurveSolverOptions o;
  o.max_boxes = 20000;
  const std::vector<std::array<int, 4>> pairs = {{0, 0, 2, 2}, {1, 0, 3, 1}, {0, 1, 2, 3}};
  for (const auto& [r1, o1, r2, o2] : pairs)
    for (int chart = 0; chart < 2; ++chart) {
      const TwoContactTuple blob{r1, {0, o1}, r2, {0, o2}, chart, {}, {}, {}, {}};
      const TwoContactTuple corner{r1, {1, o1 % 3}, r2, {1, o2 % 3}, chart, {}, {}, {}, {}};
      for (const TwoContactTuple& t : {blob, corner}) {
        ASSERT_TRUE(b.convex_wall(t.obstacle_1, t.obstacle_2));
        const CurveSolveResult r = solve_curve(b.build(t).cast<Interval>(), o);
        EXPECT_EQ(r.status, CurveStatus::Complete) << to_string(t);
        EXPECT_TRUE(r.vertices.empty() && r.edges.empty()) << to_string(t);
      }
    }
}
#endif

TEST(RigidTwoContact, AnEllipseInACircleOfItsMajorDiameterIsASingularCurve) {
#ifdef KCONTACT_SANITIZED
  GTEST_SKIP() << "Release-only: 48 s under ASan/UBSan (the probe runs there in CurveSolverSingularCurve.*)";
#endif
  // The ellipse (2, 1) inside the circle of radius 2: it fits only centred, touching at both
  // ends of its major axis, at every angle. That loop of 2-contacts is singular all along (the
  // two contact conditions meet tangentially: the free space has no interior). The graph's
  // solves of the tuples that hold it (robot pieces 0 and 2 begin at the two ends) stop at once
  // and report it, instead of subdividing along it to their caps.
  const RigidTwoContactBuilder b(ellipse(q(2), q(1)), {ellipse(q(2), q(2), q(0), q(0), false)});
  CurveSolverOptions o = RigidGraphOptions::default_solver_options();
  o.stop_on_degenerate = true;  // as the graph solves a tuple
  o.max_boxes = 3000;  // the tuples without the loop may stop here; those with it end within 2000 boxes
  int singular = 0;
  for (int o1 = 0; o1 < 4; ++o1)
    for (int chart = 0; chart < 2; ++chart) {
      const TwoContactTuple t{0, {0, o1}, 2, {0, (o1 + 2) % 4}, chart, {}, {}, {}, {}};
      const CurveSolveResult r = solve_curve(b.build(t).cast<Interval>(), o);
      SCOPED_TRACE(to_string(t));
      for (const auto& e : r.edges) EXPECT_FALSE(e.certified && r.status == CurveStatus::Degenerate);
      if (r.singular_curve_regions.empty()) continue;
      ++singular;
      EXPECT_EQ(r.status, CurveStatus::Degenerate);
      EXPECT_LE(r.stats.boxes, 2000u);  // without the probe: thousands of boxes and minutes, or the cap
      // Each region holds loop points: u1 = 0 and u2 = 7/5 (the two ends of the major axis).
      for (const auto& g : r.singular_curve_regions) {
        ASSERT_EQ(g.size(), 5u);
        EXPECT_LE(g[0][0], 1e-9);
        EXPECT_GE(g[2][1], 1.4 - 1e-9);
        EXPECT_LE(g[2][0], 1.4 + 1e-9);
      }
    }
  // The loop meets every pair of opposite circle pieces at some angle in some chart.
  EXPECT_GE(singular, 4);
}

TEST(RigidGraph, TuplesHoldingTheSingularLoopAreNamedDegenerate) {
  SKIP_WHOLE_GRAPHS_UNDER_SANITIZERS();
  // The same scene as a graph. Its near-diagonal cells are real work (tens of thousands of boxes
  // in all): a small tuple cap keeps the test short, so the slice ends at "budget"; the tuples
  // holding the loop end in their first boxes all the same, each with its note.
  RigidGraphOptions o;
  o.tuple_max_boxes = 40;
  o.solver.face_max_boxes = 40;
  const RigidGraph g = build_rigid_graph(ellipse(q(2), q(1)), {ellipse(q(2), q(2), q(0), q(0), false)}, o);
  std::size_t noted = 0;
  for (const auto& n : g.notes) noted += n.find("a singular 2-contact curve") != std::string::npos ? 1 : 0;
  EXPECT_GE(g.stats.tuples_degenerate, 8u);
  EXPECT_EQ(noted, g.stats.tuples_degenerate);
  EXPECT_TRUE(g.edges.empty()) << "the loop is singular: nothing of it may be in the graph as a curve";
  // Its singular vertices sit on the loop: the ellipse centred (x = y = 0).
  std::size_t on_loop = 0;
  for (const auto& v : g.vertices)
    if (v.kind == GraphVertexKind::Singular) {
      EXPECT_FALSE(v.certified);
      on_loop += std::hypot(v.at.q[0], v.at.q[1]) < 1e-6 ? 1 : 0;
    }
  EXPECT_GT(on_loop, 0u);
}

TEST(RigidGraph, EllipseBetweenParallelLinesMatchesTheClosedForm) {
  // a = 2, b = 1, gap d = 3: 4 (a^2 sin^2 theta + b^2 cos^2 theta) = d^2 gives sin^2 theta = 5/12;
  // the centre stays on y = 0 and x is free until a contact reaches a segment end.
  const NurbsCurve robot = ellipse(q(2), q(1));
  const auto lines = parallel_lines(q(3), q(10));
  const RigidGraph g = build_rigid_graph(robot, lines);
  EXPECT_EQ(g.status, "complete");
  expect_ellipse_lines(g, 0, 0, 0);
  EXPECT_EQ(g.stats.edges_free_certified, 4u);
  for (const auto& e : g.edges) {
    // Krawczyk tubes and swept placement checks prove the free status along the whole edge.
    EXPECT_TRUE(e.certified) << e.reason;
    EXPECT_EQ(e.free_status, "certified");
    for (const auto& s : e.samples) {
      // Both contacts: the robot point placed by q equals the obstacle point.
      ASSERT_EQ(s.contacts.size(), 2u);
      expect_touches(robot, lines, s);
      EXPECT_NE(s.contacts[0].obstacle, s.contacts[1].obstacle);
    }
    EXPECT_EQ(g.vertices[static_cast<std::size_t>(e.from)].kind, GraphVertexKind::ObstacleEnd);
    EXPECT_EQ(g.vertices[static_cast<std::size_t>(e.to)].kind, GraphVertexKind::ObstacleEnd);
  }
}

/// The top contact's x on the line y = d / 2 (obstacle 1, x = -L + 2 L v).
double top_x(const GraphSample& s, double L) {
  for (const auto& c : s.contacts)
    if (c.obstacle == 1) return -L + 2 * L * c.v;
  return NAN;
}

TEST(RigidGraph, ASpikeBetweenSamplesIsNeverCertifiedFree) {
  // A 1e-3 long segment 1e-4 below the top line, placed under the top contact halfway between
  // two samples of an edge: the sliding ellipse swallows it only while its top contact is within
  // about sqrt(2e-4 / kappa) ~ 0.02 of it, far less than the sample spacing, so neither the
  // sampled free test nor the certified checks at three samples see it. The edges that pass over
  // it must not be certified free.
  SKIP_WHOLE_GRAPHS_UNDER_SANITIZERS();
  const NurbsCurve robot = ellipse(q(2), q(1));
  const double L = 5;
  auto obstacles = parallel_lines(q(3), q(5));
  const RigidGraph clean = build_rigid_graph(robot, obstacles);
  ASSERT_EQ(clean.edges.size(), 4u);
  const auto& e0 = clean.edges.front();
  const std::size_t mid = e0.samples.size() / 2;
  const double x0 = 0.5 * (top_x(e0.samples[mid], L) + top_x(e0.samples[mid + 1], L));
  const Rational y0 = q(3, 2) - q(1, 10000);
  const Rational xs(x0);
  obstacles.push_back(segment({xs - q(1, 2000), y0}, {xs + q(1, 2000), y0}));
  // The spike's own tuples are capped (they are not what is tested; the graph is then partial).
  RigidGraphOptions o;
  o.tuple_time_limit_seconds = 0;
  o.tuple_max_boxes = 1500;
  const RigidGraph g = build_rigid_graph(robot, obstacles, o);
  int over = 0;
  for (const auto& e : g.edges) {
    if (e.samples.empty() || e.samples.front().contacts.size() != 2) continue;
    double lo = INFINITY, hi = -INFINITY;
    for (const auto& s : e.samples) {
      const double x = top_x(s, L);
      lo = std::min(lo, x), hi = std::max(hi, x);
    }
    if (!(lo < x0 - 0.05 && x0 + 0.05 < hi)) continue;  // does not pass over the spike
    ++over;
    EXPECT_FALSE(e.certified) << "edge " << e.id << " passes over the spike at x = " << x0 << " and is certified";
    EXPECT_NE(e.free_status, "certified");
    EXPECT_FALSE(e.reason.empty());
  }
  EXPECT_GT(over, 0);
}

TEST(RigidGraph, InvariantUnderRigidMotionOfTheScene) {
  SKIP_WHOLE_GRAPHS_UNDER_SANITIZERS();
  // Move the obstacles rigidly by alpha (cos 3/5, sin 4/5) and a translation: the robot's own
  // frame stays, so the graph is the same one moved (x, y) -> R (x, y) + t, theta -> theta + alpha
  // (the curves now meet the charts' boundaries elsewhere).
  const Rational c = q(3, 5), s = q(4, 5);
  const RPoint t = {q(1, 3), q(-2, 7)};
  std::vector<NurbsCurve> lines;
  for (const auto& l : parallel_lines(q(3), q(10))) lines.push_back(moved(l, c, s, t));
  const RigidGraph base = build_rigid_graph(ellipse(q(2), q(1)), parallel_lines(q(3), q(10)));
  const RigidGraph g = build_rigid_graph(ellipse(q(2), q(1)), lines);
  EXPECT_EQ(g.status, "complete");
  expect_ellipse_lines(g, std::atan2(0.8, 0.6), t[0].to_double(), t[1].to_double());
  EXPECT_EQ(kinds(g), kinds(base));
}

TEST(RigidGraph, InvariantUnderKnotInsertion) {
  SKIP_WHOLE_GRAPHS_UNDER_SANITIZERS();
  // Knots inserted into the obstacles (each line becomes two pieces, so every edge crosses a
  // piece boundary and must be stitched) and into the robot: the same graph.
  std::vector<NurbsCurve> lines;
  for (const auto& l : parallel_lines(q(3), q(10))) lines.push_back(l.insert_knot(q(3, 10), 2));
  const NurbsCurve robot = ellipse(q(2), q(1)).insert_knot(q(1, 3), 2);
  ASSERT_EQ(lines[0].bezier_pieces().size(), 2u);
  ASSERT_EQ(robot.bezier_pieces().size(), 5u);
  const RigidGraph base = build_rigid_graph(ellipse(q(2), q(1)), parallel_lines(q(3), q(10)));
  const RigidGraph g = build_rigid_graph(robot, lines);
  EXPECT_EQ(g.status, "complete");
  expect_ellipse_lines(g, 0, 0, 0);
  EXPECT_EQ(kinds(g), kinds(base));
  // The free status is proved along the stitched edges too: their tubes change piece tuple at
  // the inserted knots.
  EXPECT_EQ(base.stats.edges_free_certified, 4u);
  EXPECT_EQ(g.stats.edges_free_certified, base.stats.edges_free_certified);
}

/// Options with per-tuple box caps and no per-tuple time cap: the graph does not depend on
/// timing or load.
RigidGraphOptions box_capped(std::size_t cap, unsigned threads = 0) {
  RigidGraphOptions o;
  o.tuple_time_limit_seconds = 0;
  o.tuple_max_boxes = cap;
  o.threads = threads;
  return o;
}

TEST(RigidGraph, EdgesEndingAtBudgetBoxesAreProvedUpToTheirLastSample) {
  SKIP_WHOLE_GRAPHS_UNDER_SANITIZERS();
  // Per-tuple box caps small enough that the solver leaves boxes of the sliding curves
  // unresolved: edges then end at budget vertices, at a proved boundary point of the last
  // resolved box, and the edge proof reaches that last sample and claims nothing beyond it.
  const NurbsCurve robot = ellipse(q(2), q(1));
  const auto lines = parallel_lines(q(3), q(10));
  const RigidGraphOptions o = box_capped(100);
  const RigidGraph g = build_rigid_graph(robot, lines, o);
  EXPECT_EQ(g.status, "budget");
  const double t0 = ellipse_lines_angle();
  auto open = [&](int v) {
    const GraphVertexKind k = g.vertices[static_cast<std::size_t>(v)].kind;
    return k == GraphVertexKind::Budget || k == GraphVertexKind::Unresolved || k == GraphVertexKind::Singular;
  };
  int open_edges = 0, proved = 0;
  for (const auto& e : g.edges) {
    if (e.closed || !(open(e.from) || open(e.to))) continue;
    ++open_edges;
    for (const auto& s : e.samples) {
      // On the closed-form curve: centre on y = 0, |sin theta| = sin t0, both contacts touching.
      ASSERT_EQ(s.contacts.size(), 2u) << "edge " << e.id;
      expect_touches(robot, lines, s);
      EXPECT_NEAR(s.q[1], 0.0, 1e-10) << "edge " << e.id;
      EXPECT_NEAR(std::abs(std::sin(s.q[2])), std::sin(t0), 1e-10) << "edge " << e.id;
    }
    if (e.certified) {
      ++proved;
      EXPECT_EQ(e.free_status, "certified");
      EXPECT_NE(e.reason.find("the curve beyond that sample is not analysed"), std::string::npos) << e.reason;
    }
  }
  for (const auto& v : g.vertices) {
    if (v.kind == GraphVertexKind::Budget || v.kind == GraphVertexKind::Unresolved) {
      EXPECT_FALSE(v.certified) << v.reason;
    }
  }
  std::printf("tuple cap %zu boxes: %zu edges, %d ending at unresolved boxes, %d of them proved free\n",
              o.tuple_max_boxes, g.edges.size(), open_edges, proved);
  EXPECT_GT(open_edges, 0) << "the cap must leave boxes of the sliding curves unresolved";
  EXPECT_GT(proved, 0);
}

TEST(RigidGraph, AWorkCapIsNamedAndGivesTheSameGraphOnAnyThreadCount) {
  SKIP_WHOLE_GRAPHS_UNDER_SANITIZERS();
  // The default per-tuple caps are boxes and work units, not seconds: a tuple stopped by its work
  // cap is noted as such, and the graph (which tuples stop, where) is the same with one thread and
  // with three.
  const NurbsCurve robot = ellipse(q(2), q(1));
  const auto lines = parallel_lines(q(3), q(10));
  const RigidGraphOptions defaults;
  EXPECT_EQ(defaults.tuple_time_limit_seconds, 0.0);
  EXPECT_GT(defaults.tuple_max_work, 0u);
  auto capped = [](unsigned threads) {
    RigidGraphOptions o;
    o.tuple_max_boxes = 1'000'000;
    o.tuple_max_work = 300'000;  // a few dozen boxes of these systems
    o.threads = threads;
    return o;
  };
  const RigidGraph one = build_rigid_graph(robot, lines, capped(1));
  const RigidGraph three = build_rigid_graph(robot, lines, capped(3));
  EXPECT_EQ(one.status, "budget");
  int work_notes = 0;
  for (const auto& n : one.notes) work_notes += n.find("stopped by its work cap (300000 units") != std::string::npos;
  EXPECT_GT(work_notes, 0);
  EXPECT_GT(one.stats.work, 0u);
  EXPECT_EQ(one.notes, three.notes);
  EXPECT_EQ(one.stats.boxes, three.stats.boxes);
  EXPECT_EQ(one.stats.work, three.stats.work);
  ASSERT_EQ(one.vertices.size(), three.vertices.size());
  for (std::size_t i = 0; i < one.vertices.size(); ++i) {
    EXPECT_EQ(one.vertices[i].kind, three.vertices[i].kind) << "vertex " << i;
    EXPECT_EQ(one.vertices[i].at.q, three.vertices[i].at.q) << "vertex " << i;
  }
  ASSERT_EQ(one.edges.size(), three.edges.size());
  for (std::size_t i = 0; i < one.edges.size(); ++i) EXPECT_EQ(one.edges[i].samples.size(), three.edges[i].samples.size());
}

TEST(RigidGraph, ASliceBudgetStopIsNamedAndLargeTupleCapsAreNotClamped) {
  SKIP_WHOLE_GRAPHS_UNDER_SANITIZERS();
  // The solver's own box default (200,000) must not cap a larger --tuple-max-boxes (the README
  // advises 400,000 for IRIT examples 3 and 4).
  EXPECT_GE(RigidGraphOptions{}.solver.max_boxes, std::size_t{400'000});
  // A tuple stopped by its share of the slice's budget is not said to have hit its own cap.
  RigidGraphOptions o;
  o.threads = 1;
  o.max_boxes = 40;
  const RigidGraph g = build_rigid_graph(ellipse(q(2), q(1)), parallel_lines(q(3), q(10)), o);
  EXPECT_EQ(g.status, "budget");
  int share = 0, own = 0;
  for (const auto& n : g.notes) {
    share += n.find("stopped by its share of the slice's remaining box budget") != std::string::npos;
    own += n.find("stopped by its box cap") != std::string::npos;
  }
  EXPECT_GT(share, 0);
  EXPECT_EQ(own, 0);
}

TEST(RigidGraph, EdgeProofsDoNotDependOnTheThreadCount) {
  SKIP_WHOLE_GRAPHS_UNDER_SANITIZERS();
  // The edges are proved on worker threads, each with its own cache: every edge's flags and
  // reason are the same with one thread and with three (box caps only, so that the graph itself
  // does not depend on timing).
  const NurbsCurve robot = ellipse(q(2), q(1));
  const auto lines = parallel_lines(q(3), q(10));
  for (const std::size_t cap : {std::size_t{100}, std::size_t{20000}}) {
    const RigidGraph one = build_rigid_graph(robot, lines, box_capped(cap, 1));
    const RigidGraph three = build_rigid_graph(robot, lines, box_capped(cap, 3));
    ASSERT_EQ(one.edges.size(), three.edges.size()) << "cap " << cap;
    ASSERT_FALSE(one.edges.empty()) << "cap " << cap;
    for (std::size_t i = 0; i < one.edges.size(); ++i) {
      EXPECT_EQ(one.edges[i].certified, three.edges[i].certified) << "cap " << cap << " edge " << i;
      EXPECT_EQ(one.edges[i].free_status, three.edges[i].free_status) << "cap " << cap << " edge " << i;
      EXPECT_EQ(one.edges[i].reason, three.edges[i].reason) << "cap " << cap << " edge " << i;
    }
    EXPECT_EQ(one.stats.edges_free_certified, three.stats.edges_free_certified) << "cap " << cap;
    EXPECT_EQ(one.stats.edge_segments, three.stats.edge_segments) << "cap " << cap;
    EXPECT_EQ(one.stats.edge_segments_proved, three.stats.edge_segments_proved) << "cap " << cap;
  }
}

TEST(RigidGraph, EverySampleTouchesTwiceAndIsFree) {
  SKIP_WHOLE_GRAPHS_UNDER_SANITIZERS();
  // The ellipse between the lines with a small disc (radius 1/4, centre (0, -5/4)) sitting on the
  // lower line: sliding curves now end where the ellipse would hit the disc, and new curves touch
  // the disc. Independent check of every edge sample: both claimed contacts touch (1e-10), the
  // robot stays in the strip |y| <= 3/2, and no dense robot point lies inside the disc (nor a disc
  // point inside the robot), away from the contacts.
  const NurbsCurve robot = ellipse(q(2), q(1));
  auto obstacles = parallel_lines(q(3), q(10));
  obstacles.push_back(moved(ellipse(q(1, 4), q(1, 4)), q(1), q(0), {q(0), q(-5, 4)}));
  RigidGraphOptions opt;
  opt.threads = 2;
  const RigidGraph g = build_rigid_graph(robot, obstacles, opt);
  EXPECT_NE(g.status, "degenerate");
  ASSERT_GE(g.edges.size(), 4u);
  // The disc cuts sliding motions: where a free part ends, a proved 3-contact root (every one of
  // its three contacts touching) or, failing that, a sampled penetration vertex.
  int three = 0, ends = 0;
  for (const auto& v : g.vertices) {
    ends += v.kind == GraphVertexKind::Penetration || v.kind == GraphVertexKind::ThreeContact;
    if (v.kind != GraphVertexKind::ThreeContact) continue;
    ++three;
    ASSERT_EQ(v.at.contacts.size(), 3u);
    expect_touches(robot, obstacles, v.at);
  }
  EXPECT_GT(ends, 0) << "the disc must cut some sliding motions";
  EXPECT_GT(three, 0) << "some free part must end at a proved 3-contact configuration";
  // The certified placement checks: no edge sample in collision, most contact-only, and the
  // 3-contact vertices whose placement is proved contact-only are certified.
  // An end sample at a 3-contact vertex is checked with the vertex's three contacts: the same
  // answer as the vertex's own check.
  int contact = 0, checks = 0, certified_three = 0, three_ends = 0;
  for (const auto& e : g.edges) {
    EXPECT_NE(e.free_status, "collision") << "edge " << e.id;
    for (const auto& c : e.placement) {
      ++checks;
      EXPECT_NE(c.status, "collision") << "edge " << e.id << " sample " << c.sample << ": " << c.reason;
      contact += c.status == "contact";
      const int end = c.sample == 0 ? e.from : c.sample + 1 == static_cast<int>(e.samples.size()) ? e.to : -1;
      if (end < 0 || g.vertices[static_cast<std::size_t>(end)].kind != GraphVertexKind::ThreeContact) continue;
      ++three_ends;
      EXPECT_EQ(c.status, g.vertices[static_cast<std::size_t>(end)].placement) << "edge " << e.id << ": " << c.reason;
      EXPECT_NE(c.reason.find("with its three contacts"), std::string::npos) << c.reason;
    }
  }
  EXPECT_GT(three_ends, 0);
  for (const auto& v : g.vertices) {
    if (v.kind != GraphVertexKind::ThreeContact) continue;
    EXPECT_NE(v.placement, "collision") << v.reason;
    if (v.certified) {
      EXPECT_EQ(v.placement, "contact");
      ++certified_three;
    }
  }
  EXPECT_GE(checks, static_cast<int>(2 * g.edges.size()));
  EXPECT_GT(contact, checks / 2) << contact << " of " << checks << " checks contact-only";
  EXPECT_GT(certified_three, 0);
  std::vector<Vec2> dense;
  const double lo = robot.domain_lo().to_double(), hi = robot.domain_hi().to_double();
  constexpr int kDense = 4000;
  for (int i = 0; i < kDense; ++i) dense.push_back(robot.evaluate(lo + (hi - lo) * i / kDense));
  std::size_t checked = 0;
  for (const auto& e : g.edges)
    for (const auto& s : e.samples) {
      ++checked;
      expect_touches(robot, obstacles, s);
      const double c = std::cos(s.q[2]), sn = std::sin(s.q[2]);
      for (const auto& p : dense) {
        const double x = c * p[0] - sn * p[1] + s.q[0], y = sn * p[0] + c * p[1] + s.q[1];
        ASSERT_LE(std::abs(y), 1.5 + 1e-9) << "edge " << e.id << " leaves the strip";
        // Inside the disc by more than the contact tolerance.
        ASSERT_GT(std::hypot(x, y + 1.25), 0.25 - 1e-6) << "edge " << e.id << ": the robot enters the disc at x = " << s.q[0];
      }
      // The disc's centre is never inside the robot (the robot would swallow it).
      const double dx = -s.q[0], dy = -1.25 - s.q[1];
      const double lx = c * dx + sn * dy, ly = -sn * dx + c * dy;  // in the robot's frame
      ASSERT_GT(lx * lx / 4 + ly * ly, 1.0) << "edge " << e.id << " swallows the disc";
    }
  EXPECT_GT(checked, 100u);
}

TEST(RigidGraph, CircleBetweenParallelLinesIsDegenerate) {
  SKIP_WHOLE_GRAPHS_UNDER_SANITIZERS();
  // The paper's Fig. 3: the unit circle between y = -1 and y = 1 can roll and slide.
  RigidGraphOptions opt;
  opt.time_limit_seconds = 120;
  opt.tuple_time_limit_seconds = 0;  // box caps only: a loaded machine must not turn it into "budget"
  const RigidGraph g = build_rigid_graph(ellipse(q(1), q(1)), parallel_lines(q(2), q(4)), opt);
  EXPECT_EQ(g.status, "degenerate");
  EXPECT_GT(g.stats.tuples_degenerate, 0u);
  bool noted = false;
  for (const auto& n : g.notes) noted = noted || n.find("2-dimensional") != std::string::npos;
  EXPECT_TRUE(noted);
}

TEST(RigidGraph, RejectsBadOptions) {
  RigidGraphOptions opt;
  opt.diagonal_margin = 0;
  EXPECT_THROW((void)build_rigid_graph(ellipse(q(2), q(1)), parallel_lines(q(3), q(10)), opt), DomainError);
  EXPECT_THROW((void)build_rigid_graph(ellipse(q(2), q(1)).reversed(), parallel_lines(q(3), q(10))), DomainError);
}

}  // namespace
}  // namespace kc
