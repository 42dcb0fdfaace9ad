// Rotation charts (DESIGN.md section 2): theta <-> (chart, s), the exact polynomial rotation
// R(s) = {1 - s^2, 2s, 1 + s^2} (chart 1 negated) in the Bernstein basis, and the MPFR enclosure
// of theta over an s-range.
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>
#include <vector>

#include "kcontact/bezier/rotation.hpp"

namespace {

using kc::Interval;
using kc::MpfrInterval;
using kc::Rational;

constexpr double kPi = std::numbers::pi;

Rational R(long n, long d = 1) { return Rational(n, d); }

// theta - phi reduced to (-pi, pi].
double angle_diff(double a, double b) { return std::remainder(a - b, 2 * kPi); }

// A rational in [-1, 1] with denominator d (d = 2^k gives values exact in double).
Rational gen_s(long d) { return R(*rc::gen::inRange(-d, d + 1), d); }

// Degree-2 Bernstein coefficients on [a, b] evaluated at s, exactly (de Casteljau, own code).
template <class T>
Rational eval_quadratic(const std::vector<T>& c, const Rational& a, const Rational& b, const Rational& s) {
  const Rational t = (s - a) / (b - a), u = Rational(1) - t;
  return u * u * c[0] + Rational(2) * u * t * c[1] + t * t * c[2];
}

RC_GTEST_PROP(Rotation, ThetaChartRoundTrip, ()) {
  const double theta = *rc::gen::inRange(-1000000, 1000001) * 1e-5;  // [-10, 10]
  const auto cp = kc::theta_to_chart(theta);
  RC_ASSERT(cp.chart == 0 || cp.chart == 1);
  RC_ASSERT(cp.s >= -1.0 && cp.s <= 1.0);
  // Chart 0 exactly when cos theta >= 0 (away from the tie at |theta| = pi/2, where the double
  // cosine cannot decide).
  if (std::abs(std::cos(theta)) > 1e-12) RC_ASSERT((cp.chart == 0) == (std::cos(theta) > 0));
  const double back = kc::chart_to_theta(cp.chart, cp.s);
  RC_ASSERT(back > -kPi && back <= kPi);
  RC_ASSERT(std::abs(angle_diff(back, theta)) <= 1e-14 * (1 + std::abs(theta)));
  // The chart's rotation matrix is the rotation by theta.
  const double w = 1 + cp.s * cp.s, sign = cp.chart == 0 ? 1 : -1;
  RC_ASSERT(std::abs(sign * (1 - cp.s * cp.s) / w - std::cos(theta)) <= 1e-14 * (1 + std::abs(theta)));
  RC_ASSERT(std::abs(sign * 2 * cp.s / w - std::sin(theta)) <= 1e-14 * (1 + std::abs(theta)));
}

TEST(Rotation, ChartsMeetAtTheirBoundaries) {
  // s = 1 of chart 0 is s = -1 of chart 1 (theta = pi/2), and s = 1 of chart 1 is s = -1 of chart 0.
  EXPECT_NEAR(kc::chart_to_theta(0, 1), kPi / 2, 1e-15);
  EXPECT_NEAR(kc::chart_to_theta(1, -1), kPi / 2, 1e-15);
  EXPECT_NEAR(kc::chart_to_theta(1, 1), -kPi / 2, 1e-15);
  EXPECT_NEAR(kc::chart_to_theta(0, -1), -kPi / 2, 1e-15);
  EXPECT_EQ(kc::chart_to_theta(1, 0), kPi);
  EXPECT_EQ(kc::theta_to_chart(kPi / 2).chart, 0);   // ties go to chart 0
  EXPECT_EQ(kc::theta_to_chart(-kPi / 2).chart, 0);
  EXPECT_EQ(kc::theta_to_chart(kPi).chart, 1);
  EXPECT_EQ(kc::theta_to_chart(kPi).s, 0.0);
  EXPECT_EQ(kc::theta_to_chart(0).s, 0.0);
  EXPECT_THROW(kc::chart_to_theta(2, 0), kc::DomainError);
}

RC_GTEST_PROP(Rotation, RotationPolysAreExact, ()) {
  const int chart = *rc::gen::inRange(0, 2);
  Rational a = gen_s(12), b = gen_s(12);
  RC_PRE(a != b);
  if (b < a) std::swap(a, b);
  const Rational s = a + (b - a) * R(*rc::gen::inRange(0L, 8L), 7);
  const auto polys = kc::rotation_polys<Rational>(chart, 3, a, b);
  const Rational sign = chart == 0 ? R(1) : R(-1);
  const Rational expect[3] = {sign * (R(1) - s * s), sign * R(2) * s, R(1) + s * s};
  for (int k = 0; k < 3; ++k) {
    const auto& p = polys[static_cast<std::size_t>(k)];
    RC_ASSERT(p.axes().size() == 1u);
    RC_ASSERT(p.axes()[0] == (kc::BernsteinAxis{3, 2, a, b}));
    RC_ASSERT(eval_quadratic(p.coefficients(), a, b, s) == expect[k]);
  }
  // cos^2 + sin^2 = w^2 exactly, at s.
  const Rational c = eval_quadratic(polys[0].coefficients(), a, b, s);
  const Rational sn = eval_quadratic(polys[1].coefficients(), a, b, s);
  const Rational w = eval_quadratic(polys[2].coefficients(), a, b, s);
  RC_ASSERT(c * c + sn * sn == w * w);
  RC_ASSERT(w.sign() > 0);
  // Interval and double versions: the same coefficients, enclosed / rounded.
  const auto ip = kc::rotation_polys<Interval>(chart, 3, a, b);
  const auto mp = kc::rotation_polys<MpfrInterval>(chart, 3, a, b);
  const auto dp = kc::rotation_polys<double>(chart, 3, a, b);
  for (std::size_t k = 0; k < 3; ++k)
    for (std::size_t i = 0; i < 3; ++i) {
      const Rational& q = polys[k].coefficients()[i];
      RC_ASSERT(ip[k].coefficients()[i].contains(q));
      RC_ASSERT(mp[k].coefficients()[i].contains(q));
      RC_ASSERT(dp[k].coefficients()[i] == q.to_double());
    }
}

TEST(Rotation, PythagorasHoldsAsBernsteinPolynomials) {
  // c^2 + sn^2 - w^2 is the zero polynomial (exact Bernstein products), on sub-ranges too.
  for (int chart = 0; chart < 2; ++chart) {
    for (const auto& [a, b] : {std::pair{R(-1), R(1)}, std::pair{R(-1, 3), R(1, 7)}, std::pair{R(1, 2), R(1)}}) {
      const auto p = kc::rotation_polys<Rational>(chart, 0, a, b);
      const auto z = p[0] * p[0] + p[1] * p[1] - p[2] * p[2];
      for (const auto& coeff : z.coefficients()) EXPECT_TRUE(coeff.is_zero());
      // And through the library's evaluation.
      for (long i = 0; i <= 6; ++i) {
        const Rational s = a + (b - a) * R(i, 6);
        const Rational w = p[2].evaluate({s});
        EXPECT_EQ(w, R(1) + s * s);
      }
    }
  }
}

RC_GTEST_PROP(Rotation, RotateNumeratorsIsTheExactRotation, ()) {
  const int chart = *rc::gen::inRange(0, 2);
  const Rational s = gen_s(64);
  const std::array<Rational, 2> p{R(*rc::gen::inRange(-50L, 51L), *rc::gen::inRange(1L, 9L)),
                                  R(*rc::gen::inRange(-50L, 51L), *rc::gen::inRange(1L, 9L))};
  const auto q = kc::rotate_numerators(chart, s, p);
  const Rational w = R(1) + s * s;
  // |R p| = |p| exactly: |q|^2 = w^2 |p|^2.
  RC_ASSERT(q[0] * q[0] + q[1] * q[1] == w * w * (p[0] * p[0] + p[1] * p[1]));
  // Against the polynomials.
  const auto polys = kc::rotation_polys<Rational>(chart, 0);
  const Rational c = eval_quadratic(polys[0].coefficients(), R(-1), R(1), s);
  const Rational sn = eval_quadratic(polys[1].coefficients(), R(-1), R(1), s);
  RC_ASSERT(q[0] == c * p[0] - sn * p[1]);
  RC_ASSERT(q[1] == sn * p[0] + c * p[1]);
  // And against the rotation by the double theta of (chart, s).
  const double theta = kc::chart_to_theta(chart, s.to_double());
  const double x = p[0].to_double(), y = p[1].to_double(), wd = w.to_double();
  const double scale = 1e-13 * (1 + std::hypot(x, y));
  RC_ASSERT(std::abs(q[0].to_double() / wd - (std::cos(theta) * x - std::sin(theta) * y)) <= scale);
  RC_ASSERT(std::abs(q[1].to_double() / wd - (std::sin(theta) * x + std::cos(theta) * y)) <= scale);
}

RC_GTEST_PROP(Rotation, ThetaEnclosureContainsTheDoubleValue, ()) {
  const int chart = *rc::gen::inRange(0, 2);
  Rational a = gen_s(1024), b = gen_s(1024);  // dyadic: exact doubles
  if (b < a) std::swap(a, b);
  const auto enc = kc::chart_to_theta_enclosure(chart, a, b);
  RC_ASSERT(enc[0] <= enc[1]);
  // Points strictly inside (and the ends, with an ulp of slack for the double atan).
  const double ulp = 4 * std::numeric_limits<double>::epsilon();
  for (const Rational& s : {a, b, a + (b - a) * R(1, 3)}) {
    double theta = kc::chart_to_theta(chart, s.to_double());
    // Chart 1 ranges crossing pi are returned unwrapped: compare theta on that branch.
    if (chart == 1 && theta < 0 && enc[1] > kPi) theta += 2 * kPi;
    RC_ASSERT(enc[0] <= theta + ulp);
    RC_ASSERT(theta - ulp <= enc[1]);
  }
  // Branches as documented.
  if (chart == 0) RC_ASSERT(enc[0] >= -kPi / 2 - ulp && enc[1] <= kPi / 2 + ulp);
  if (chart == 1 && a.sign() > 0) RC_ASSERT(enc[0] > -kPi && enc[1] <= -kPi / 2 + ulp);
  if (chart == 1 && b.sign() <= 0) RC_ASSERT(enc[0] >= kPi / 2 - ulp && enc[1] <= kPi + ulp);
  // A point range gives a tight enclosure.
  if (a == b) RC_ASSERT(enc[1] - enc[0] <= 4 * ulp);
}

TEST(Rotation, ThetaEnclosureIsOutward) {
  // s = 1: theta = pi/2 exactly, not a double: the enclosure strictly contains the real value.
  const auto e = kc::chart_to_theta_enclosure(0, R(1), R(1));
  const MpfrInterval half_pi = MpfrInterval(2) * kc::atan(MpfrInterval(1));
  EXPECT_LE(e[0], half_pi.lower());
  EXPECT_GE(e[1], half_pi.upper());
  EXPECT_LT(e[0], e[1]);
  EXPECT_LE(e[1] - e[0], 4e-16);
  // Chart 1 at s = 0: theta = pi.
  const auto f = kc::chart_to_theta_enclosure(1, R(0), R(0));
  EXPECT_LE(f[0], kPi);
  EXPECT_GE(f[1], kPi);
  EXPECT_LT(f[0], f[1]);
  EXPECT_THROW(kc::chart_to_theta_enclosure(0, R(1), R(0)), kc::DomainError);
}

}  // namespace
