// NURBS curve and surface tests. The reference is an independent exact implementation written
// here: Cox-de Boor basis functions (and their derivative recursion) in Rational, summed with the
// weights; NurbsCurve (which evaluates by blossoming / de Boor on homogeneous points) must agree
// exactly, and every exact operation (knot insertion, degree elevation, reversal, reparametrisation,
// clamping, make_compatible) must keep the point set exactly.
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "kcontact/bezier/nurbs_curve.hpp"
#include "kcontact/bezier/nurbs_surface.hpp"

namespace {

using kc::CurveIssue;
using kc::Interval;
using kc::MpfrInterval;
using kc::NurbsCurve;
using kc::NurbsSurface;
using kc::Rational;
using kc::RPoint;

Rational R(long n, long d = 1) { return Rational(n, d); }
RPoint P(long x, long y) { return {R(x), R(y)}; }
std::vector<Rational> knots_of(std::initializer_list<long> k) {
  std::vector<Rational> out;
  for (long v : k) out.push_back(R(v));
  return out;
}

std::string describe(const NurbsCurve& c) {
  std::ostringstream o;
  o << "degree " << c.degree() << " knots [";
  for (const auto& k : c.knots()) o << ' ' << k.str();
  o << " ] points [";
  for (std::size_t i = 0; i < c.points().size(); ++i)
    o << " (" << c.points()[i][0].str() << ", " << c.points()[i][1].str() << "; w " << c.weights()[i].str() << ")";
  o << " ]";
  return o.str();
}

// The issues other than C^1 defects (random curves may have kinks at full-multiplicity knots).
std::vector<CurveIssue> structural_issues(const NurbsCurve& c) {
  std::vector<CurveIssue> out;
  for (const auto& i : c.validate(2))
    if (i.message.rfind("kink", 0) != 0 && i.message.rfind("zero derivative", 0) != 0) out.push_back(i);
  return out;
}

std::size_t kink_count(const NurbsCurve& c) {
  std::size_t n = 0;
  for (const auto& i : c.validate(2)) n += i.message.rfind("kink", 0) == 0;
  return n;
}

// ---------------------------------------------------------------------------------------------
// Independent reference: Cox-de Boor in exact arithmetic.

// The span used at u: k_j <= u < k_{j+1}, or at u = k_n the last non-empty span (left limit).
int ref_span(const std::vector<Rational>& k, int p, int n, const Rational& u) {
  if (u == k[static_cast<std::size_t>(n)]) {
    int j = n - 1;
    while (!(k[static_cast<std::size_t>(j)] < k[static_cast<std::size_t>(j) + 1])) --j;
    return j;
  }
  for (int j = p; j < n; ++j)
    if (k[static_cast<std::size_t>(j)] <= u && u < k[static_cast<std::size_t>(j) + 1]) return j;
  throw std::logic_error("ref_span: u outside the domain");
}

// r-th derivative of every basis function N_{i,d} at u (all i), by
//   N_{i,d} = (u - k_i) / (k_{i+d} - k_i) N_{i,d-1} + (k_{i+d+1} - u) / (k_{i+d+1} - k_{i+1}) N_{i+1,d-1},
//   N^(r)_{i,d} = d (N^(r-1)_{i,d-1} / (k_{i+d} - k_i) - N^(r-1)_{i+1,d-1} / (k_{i+d+1} - k_{i+1})),
// terms with a zero denominator omitted. Only N_{span-d..span, d} can be non-zero on the span
// (local support), so only those are computed; the others stay 0.
std::vector<Rational> ref_basis(const std::vector<Rational>& k, int d, int r, int span, const Rational& u) {
  const std::size_t count = k.size() - static_cast<std::size_t>(d) - 1;
  std::vector<Rational> N(count, Rational(0));
  if (r > d) return N;
  if (d == 0) {
    N[static_cast<std::size_t>(span)] = Rational(1);
    return N;
  }
  const auto lower = ref_basis(k, d - 1, r == 0 ? 0 : r - 1, span, u);
  for (std::size_t i = static_cast<std::size_t>(std::max(0, span - d)); i <= static_cast<std::size_t>(span); ++i) {
    const Rational a = k[i + static_cast<std::size_t>(d)] - k[i];
    const Rational b = k[i + static_cast<std::size_t>(d) + 1] - k[i + 1];
    Rational v(0);
    if (r == 0) {
      if (!a.is_zero()) v += (u - k[i]) / a * lower[i];
      if (!b.is_zero()) v += (k[i + static_cast<std::size_t>(d) + 1] - u) / b * lower[i + 1];
    } else {
      if (!a.is_zero()) v += lower[i] / a;
      if (!b.is_zero()) v -= lower[i + 1] / b;
      v *= Rational(d);
    }
    N[i] = v;
  }
  return N;
}

// C^(k)(u), k = 0..order, exactly: homogeneous derivatives from the basis derivatives, then the
// quotient rule w C^(k) = A^(k) - sum_{i=1..k} C(k,i) w^(i) C^(k-i).
std::vector<RPoint> ref_derivatives(const NurbsCurve& c, const Rational& u, int order) {
  const int p = c.degree();
  const int n = static_cast<int>(c.points().size());
  const int span = ref_span(c.knots(), p, n, u);
  std::vector<std::array<Rational, 3>> A;
  for (int r = 0; r <= order; ++r) {
    const auto N = ref_basis(c.knots(), p, r, span, u);
    std::array<Rational, 3> a{Rational(0), Rational(0), Rational(0)};
    for (std::size_t i = 0; i < N.size(); ++i) {
      const Rational nw = N[i] * c.weights()[i];
      a[0] += nw * c.points()[i][0];
      a[1] += nw * c.points()[i][1];
      a[2] += nw;
    }
    A.push_back(a);
  }
  std::vector<RPoint> C;
  for (int k = 0; k <= order; ++k) {
    RPoint v{A[static_cast<std::size_t>(k)][0], A[static_cast<std::size_t>(k)][1]};
    for (int i = 1; i <= k; ++i) {
      const Rational f = kc::binomial(k, i) * A[static_cast<std::size_t>(i)][2];
      v[0] -= f * C[static_cast<std::size_t>(k - i)][0];
      v[1] -= f * C[static_cast<std::size_t>(k - i)][1];
    }
    C.push_back({v[0] / A[0][2], v[1] / A[0][2]});
  }
  return C;
}

RPoint ref_point(const NurbsCurve& c, const Rational& u) { return ref_derivatives(c, u, 0)[0]; }

// de Casteljau on homogeneous Bezier points, exactly.
RPoint ref_bezier_point(const kc::RationalBezierPiece& piece, const Rational& t) {
  auto h = piece.hpoints;
  for (std::size_t s = 1; s < h.size(); ++s)
    for (std::size_t i = 0; i + s < h.size(); ++i)
      for (int c = 0; c < 3; ++c) h[i][c] = (Rational(1) - t) * h[i][c] + t * h[i + 1][c];
  return {h[0][0] / h[0][2], h[0][1] / h[0][2]};
}

// ---------------------------------------------------------------------------------------------
// Generators (used inside properties with operator*).

struct CurveOptions {
  int min_degree = 2, max_degree = 4;
  bool rational = true;  // random weights (else all weights equal)
  bool dyadic = false;   // knots and parameters exactly representable in double
};

// A random valid curve: degree 2..4, degree + 1 .. degree + 3 control points, knots with
// multiplicities <= degree (clamped ends sometimes), small rational points and weights.
NurbsCurve gen_curve(const CurveOptions& o) {
  const int p = *rc::gen::inRange(o.min_degree, o.max_degree + 1);
  const int n = *rc::gen::inRange(p + 1, p + 4);
  const int m = n + p + 1;
  const bool clamped = *rc::gen::arbitrary<bool>();
  const long den = o.dyadic ? (1L << *rc::gen::inRange(0, 3)) : *rc::gen::inRange(1L, 7L);
  std::vector<Rational> k;
  Rational v = R(*rc::gen::inRange(-8L, 9L), den);
  int run = 0;
  for (int i = 0; i < m; ++i) {
    if (i > 0) {
      // Multiplicity <= p everywhere; clamped ends get p + 1 below. The first domain span
      // (k_p, k_{p+1}) is non-empty, so the domain is never empty.
      bool repeat = *rc::gen::inRange(0, 3) == 0 && run < p && i != p + 1;
      if (clamped && (i <= p || i > n)) repeat = true;
      if (clamped && (i == p + 1 || i == n)) repeat = false;
      if (repeat) {
        ++run;
      } else {
        v += R(*rc::gen::inRange(1L, 5L), den);
        run = 1;
      }
    } else {
      run = 1;
    }
    k.push_back(v);
  }
  std::vector<RPoint> pts;
  std::vector<Rational> w;
  const Rational common = R(*rc::gen::inRange(1L, 4L), *rc::gen::inRange(1L, 3L));
  for (int i = 0; i < n; ++i) {
    pts.push_back({R(*rc::gen::inRange(-20L, 21L), *rc::gen::inRange(1L, 7L)),
                   R(*rc::gen::inRange(-20L, 21L), *rc::gen::inRange(1L, 7L))});
    w.push_back(o.rational ? R(*rc::gen::inRange(1L, 7L), *rc::gen::inRange(1L, 5L)) : common);
  }
  return NurbsCurve(p, std::move(k), std::move(pts), std::move(w));
}

// A parameter in the domain: a knot sometimes, else lo + (hi - lo) i / 97 (or i / 64 if dyadic).
Rational gen_param(const NurbsCurve& c, bool dyadic = false) {
  const Rational lo = c.domain_lo(), hi = c.domain_hi();
  if (*rc::gen::inRange(0, 5) == 0) {
    std::vector<Rational> ks;
    for (const auto& k : c.knots())
      if (lo <= k && k <= hi) ks.push_back(k);
    return ks[static_cast<std::size_t>(*rc::gen::inRange<std::size_t>(0, ks.size()))];
  }
  const long d = dyadic ? 64 : 97;
  return lo + (hi - lo) * R(*rc::gen::inRange(0L, d + 1), d);
}

CurveOptions opts(bool rational, bool dyadic = false) {
  CurveOptions o;
  o.rational = rational;
  o.dyadic = dyadic;
  return o;
}

// Checks that `changed` traces the same points as `orig`: changed(map(u)) == orig(u) exactly at a
// few random parameters, where map is the affine map between their domains.
void check_same_point_set(const NurbsCurve& orig, const NurbsCurve& changed, bool reversed_direction = false) {
  const Rational a = orig.domain_lo(), b = orig.domain_hi();
  const Rational c = changed.domain_lo(), d = changed.domain_hi();
  for (int rep = 0; rep < 2; ++rep) {
    const Rational u = gen_param(orig);
    Rational s = (u - a) / (b - a);
    if (reversed_direction) s = Rational(1) - s;
    const Rational v = c + s * (d - c);
    RC_ASSERT(changed.evaluate_as<Rational>(v) == ref_point(orig, u));
  }
}

// ---------------------------------------------------------------------------------------------
// Evaluation against the reference

RC_GTEST_PROP(NurbsEval, ExactEvaluationMatchesCoxDeBoor, ()) {
  const bool rational = *rc::gen::arbitrary<bool>();
  const NurbsCurve c = gen_curve(opts(rational));
  RC_LOG() << describe(c);
  RC_ASSERT(structural_issues(c).empty());
  for (int rep = 0; rep < 2; ++rep) {
    const Rational u = gen_param(c);
    RC_ASSERT(c.evaluate_as<Rational>(u) == ref_point(c, u));
  }
}

RC_GTEST_PROP(NurbsEval, IntervalEvaluationEncloses, ()) {
  const NurbsCurve c = gen_curve(opts(*rc::gen::arbitrary<bool>()));
  RC_LOG() << describe(c);
  // A parameter interval [u1, u2] (possibly spanning knots) and an exact point inside it.
  Rational u1 = gen_param(c), u2 = gen_param(c);
  if (u2 < u1) std::swap(u1, u2);
  const Rational u = u1 + (u2 - u1) * R(*rc::gen::inRange(0L, 8L), 7);
  const RPoint exact = ref_point(c, u);
  const Interval ui = kc::hull(Interval(u1), Interval(u2));
  const auto e = c.evaluate_as<Interval>(ui);
  if (e[0].is_valid() && e[1].is_valid()) {  // invalid only when the weight enclosure meets 0
    RC_ASSERT(e[0].contains(exact[0]));
    RC_ASSERT(e[1].contains(exact[1]));
  } else {
    RC_ASSERT(u1 != u2);
  }
  const auto m = c.evaluate_as<MpfrInterval>(MpfrInterval(u));
  RC_ASSERT(m[0].contains(exact[0]));
  RC_ASSERT(m[1].contains(exact[1]));
  const auto pt = c.evaluate_as<Interval>(Interval(u));
  RC_ASSERT(pt[0].contains(exact[0]));
  RC_ASSERT(pt[1].contains(exact[1]));
}

// Normwise relative error of a double result against an exact one: |d - e|_inf / max(|e|_inf, scale).
double rel_error(const kc::Vec2& d, const RPoint& e, double scale) {
  const double ex = e[0].to_double(), ey = e[1].to_double();
  const double err = std::max(std::abs(d[0] - ex), std::abs(d[1] - ey));
  return err / std::max({std::abs(ex), std::abs(ey), scale});
}

// The double derivatives against the exact ones, at dyadic parameters of a curve with dyadic
// knots (so both evaluate at the same u). Stated accuracy: normwise relative error <= 1e-10,
// relative to max(|C^(k)|, S_k) with S_k = max |P_i| * (p / shortest span)^k, the size of the
// terms the k-th derivative is made of (cancellation below that is not resolvable in double).
RC_GTEST_PROP(NurbsEval, DoubleDerivativesMatchExactDerivatives, ()) {
  const NurbsCurve c = gen_curve(opts(*rc::gen::arbitrary<bool>(), true));
  RC_LOG() << describe(c);
  const Rational u = gen_param(c, true);
  const int order = 3;
  const auto exact = ref_derivatives(c, u, order);
  const auto d = c.derivatives(u.to_double(), order);
  double pmax = 0, hmin = 1e300;
  for (const auto& q : c.points()) pmax = std::max({pmax, std::abs(q[0].to_double()), std::abs(q[1].to_double())});
  for (std::size_t i = 0; i + 1 < c.knots().size(); ++i)
    if (c.knots()[i] < c.knots()[i + 1]) hmin = std::min(hmin, (c.knots()[i + 1] - c.knots()[i]).to_double());
  for (int k = 0; k <= order; ++k) {
    const double scale = pmax * std::pow(c.degree() / hmin, k);
    RC_ASSERT(rel_error(d[static_cast<std::size_t>(k)], exact[static_cast<std::size_t>(k)], scale) <= 1e-10);
  }
  const auto e = c.evaluate(u.to_double());
  RC_ASSERT(rel_error(e, exact[0], pmax) <= 1e-13);
}

// Curvature and its derivative against the formula applied to the exact derivatives.
RC_GTEST_PROP(NurbsEval, CurvatureMatchesFormulaOnExactDerivatives, ()) {
  const NurbsCurve c = gen_curve(opts(*rc::gen::arbitrary<bool>(), true));
  RC_LOG() << describe(c);
  const Rational u = gen_param(c, true);
  const auto e = ref_derivatives(c, u, 3);
  const Rational cross = e[1][0] * e[2][1] - e[1][1] * e[2][0];
  const Rational cross3 = e[1][0] * e[3][1] - e[1][1] * e[3][0];
  const Rational dot = e[1][0] * e[2][0] + e[1][1] * e[2][1];
  const Rational speed2 = e[1][0] * e[1][0] + e[1][1] * e[1][1];
  RC_PRE(speed2.to_double() > 1e-2);  // a regular point (near a vanishing speed kappa is ill-conditioned)
  const double s = speed2.to_double();
  const double kappa = cross.to_double() / (s * std::sqrt(s));
  const double dkappa = (cross3 * speed2 - Rational(3) * cross * dot).to_double() / (s * s * std::sqrt(s));
  // Scales: |C''| / |C'|^2 and |C'''| / |C'|^3 + |C''|^2 / |C'|^4 bound the terms.
  const double n2 = std::hypot(e[2][0].to_double(), e[2][1].to_double());
  const double n3 = std::hypot(e[3][0].to_double(), e[3][1].to_double());
  const double ks = n2 / s + std::abs(kappa);
  const double dks = n3 / (s * std::sqrt(s)) + n2 * n2 / (s * s) + std::abs(dkappa);
  RC_ASSERT(std::abs(c.curvature(u.to_double()) - kappa) <= 1e-8 * ks);
  RC_ASSERT(std::abs(c.curvature_derivative(u.to_double()) - dkappa) <= 1e-8 * dks);
}

// ---------------------------------------------------------------------------------------------
// Bezier pieces and exact operations

RC_GTEST_PROP(NurbsPieces, BezierPiecesReproduceTheCurveExactly, ()) {
  const NurbsCurve c = gen_curve(opts(*rc::gen::arbitrary<bool>()));
  RC_LOG() << describe(c);
  const auto pieces = c.bezier_pieces();
  // One piece per non-empty span of the domain, in order, covering it.
  std::size_t spans = 0;
  for (std::size_t j = static_cast<std::size_t>(c.degree()); j < c.points().size(); ++j)
    if (c.knots()[j] < c.knots()[j + 1]) ++spans;
  RC_ASSERT(pieces.size() == spans);
  RC_ASSERT(pieces.front().u0 == c.domain_lo());
  RC_ASSERT(pieces.back().u1 == c.domain_hi());
  for (std::size_t i = 0; i + 1 < pieces.size(); ++i) RC_ASSERT(pieces[i].u1 == pieces[i + 1].u0);
  const auto& piece = pieces[*rc::gen::inRange<std::size_t>(0, pieces.size())];
  RC_ASSERT(piece.degree == c.degree());
  RC_ASSERT(piece.hpoints.size() == static_cast<std::size_t>(c.degree()) + 1);
  const Rational t = R(*rc::gen::inRange(0L, 14L), 13);
  const Rational u = piece.u0 + t * (piece.u1 - piece.u0);
  const RPoint expect = ref_point(c, u);
  RC_ASSERT(ref_bezier_point(piece, t) == expect);
  if (!c.is_rational()) RC_ASSERT(piece.is_polynomial());
  // As Bernstein polynomials in the curve's own parameter (unknown 0): X / W, Y / W at u.
  const auto polys = piece.to_bernstein<Rational>(0);
  const Rational W = polys[2].evaluate({u});
  RC_ASSERT(polys[0].evaluate({u}) == expect[0] * W);
  RC_ASSERT(polys[1].evaluate({u}) == expect[1] * W);
}

// Green's theorem area: exact for polynomial pieces and unchanged by the exact operations; it
// flips sign under reversal. Rational pieces (quadrature) agree to 1e-12 relative.
RC_GTEST_PROP(NurbsPieces, SignedAreaIsInvariantAndFlipsUnderReversal, ()) {
  const bool rational = *rc::gen::arbitrary<bool>();
  const NurbsCurve c = gen_curve(opts(rational));
  RC_LOG() << describe(c);
  const NurbsCurve r = c.reversed();
  const NurbsCurve e = c.elevate_degree(c.degree() + 1);
  if (!c.is_rational()) {
    const auto a = c.signed_area_exact();
    RC_ASSERT(a.has_value());
    RC_ASSERT(*r.signed_area_exact() == -*a);
    RC_ASSERT(*e.signed_area_exact() == *a);
    RC_ASSERT(*c.clamped().signed_area_exact() == *a);
  } else {
    const auto b = c.bounding_box();
    const double scale = std::max({std::abs(b[0]), std::abs(b[1]), std::abs(b[2]), std::abs(b[3])});
    const double a = c.signed_area();
    RC_ASSERT(std::abs(r.signed_area() + a) <= 1e-12 * scale * scale);
    RC_ASSERT(std::abs(e.signed_area() - a) <= 1e-12 * scale * scale);
  }
}

TEST(NurbsPieces, ToBernsteinGivesTheHomogeneousCoordinates) {
  const NurbsCurve c(2, knots_of({0, 0, 0, 1, 2, 2, 2}), {P(0, 0), P(1, 2), P(3, 2), P(4, 0)},
                     {R(1), R(1, 2), R(3), R(1)});
  const auto pieces = c.bezier_pieces();
  ASSERT_EQ(pieces.size(), 2u);
  const auto polys = pieces[1].to_bernstein<Rational>(5);
  for (int k = 0; k < 3; ++k) {
    const auto& bp = polys[static_cast<std::size_t>(k)];
    ASSERT_EQ(bp.axes().size(), 1u);
    EXPECT_EQ(bp.axes()[0], (kc::BernsteinAxis{5, 2, R(1), R(2)}));
    for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(bp.coefficients()[i], pieces[1].hpoints[i][static_cast<std::size_t>(k)]);
  }
  const auto ipolys = pieces[0].to_bernstein<Interval>(0);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_TRUE(ipolys[2].coefficients()[i].contains(pieces[0].hpoints[i][2]));
  EXPECT_FALSE(pieces[0].is_polynomial());
}

RC_GTEST_PROP(NurbsOps, KnotInsertionKeepsTheCurve, ()) {
  const NurbsCurve c = gen_curve(opts(*rc::gen::arbitrary<bool>()));
  RC_LOG() << describe(c);
  const Rational u = gen_param(c);
  const bool interior = c.domain_lo() < u && u < c.domain_hi();
  const int mult = static_cast<int>(std::count(c.knots().begin(), c.knots().end(), u));
  const int room = (interior ? c.degree() : c.degree() + 1) - mult;
  RC_PRE(room > 0);
  const int times = *rc::gen::inRange(1, room + 1);
  const NurbsCurve d = c.insert_knot(u, times);
  RC_ASSERT(d.knots().size() == c.knots().size() + static_cast<std::size_t>(times));
  RC_ASSERT(d.points().size() == c.points().size() + static_cast<std::size_t>(times));
  RC_ASSERT(std::is_sorted(d.knots().begin(), d.knots().end()));
  RC_ASSERT(d.domain_lo() == c.domain_lo() && d.domain_hi() == c.domain_hi());
  check_same_point_set(c, d);
  RC_ASSERT_THROWS_AS(c.insert_knot(u, room + 1), kc::DomainError);
}

RC_GTEST_PROP(NurbsOps, DegreeElevationKeepsTheCurve, ()) {
  const NurbsCurve c = gen_curve(opts(*rc::gen::arbitrary<bool>()));
  RC_LOG() << describe(c);
  const int q = c.degree() + *rc::gen::inRange(0, 3);
  const NurbsCurve d = c.elevate_degree(q);
  RC_ASSERT(d.degree() == q);
  RC_ASSERT(d.is_clamped());
  RC_ASSERT(structural_issues(d).empty());
  // Same kinks: now every breakpoint is checked, and only the old full-multiplicity ones can fail.
  // (Zero derivatives are only looked for at full-multiplicity knots, so those may differ.)
  RC_ASSERT(kink_count(d) == kink_count(c));
  for (const auto& b : d.breakpoints()) RC_ASSERT(std::count(d.knots().begin(), d.knots().end(), b) == q);
  RC_ASSERT(d.breakpoints() == c.breakpoints());
  check_same_point_set(c, d);
}

RC_GTEST_PROP(NurbsOps, ReversalKeepsThePointSet, ()) {
  const NurbsCurve c = gen_curve(opts(*rc::gen::arbitrary<bool>()));
  RC_LOG() << describe(c);
  const NurbsCurve r = c.reversed();
  RC_ASSERT(r.domain_lo() == c.domain_lo() && r.domain_hi() == c.domain_hi());
  check_same_point_set(c, r, true);
  const NurbsCurve rr = r.reversed();
  RC_ASSERT(rr.knots() == c.knots() && rr.points() == c.points() && rr.weights() == c.weights());
}

RC_GTEST_PROP(NurbsOps, ReparametrisationAndClampingKeepThePointSet, ()) {
  const NurbsCurve c = gen_curve(opts(*rc::gen::arbitrary<bool>()));
  RC_LOG() << describe(c);
  const Rational lo = R(*rc::gen::inRange(-5L, 6L), *rc::gen::inRange(1L, 4L));
  const Rational hi = lo + R(*rc::gen::inRange(1L, 9L), *rc::gen::inRange(1L, 4L));
  const NurbsCurve d = c.reparametrized(lo, hi);
  RC_ASSERT(d.domain_lo() == lo && d.domain_hi() == hi);
  check_same_point_set(c, d);
  const NurbsCurve e = c.clamped();
  RC_ASSERT(e.is_clamped());
  RC_ASSERT(e.domain_lo() == c.domain_lo() && e.domain_hi() == c.domain_hi());
  RC_ASSERT(e.breakpoints() == c.breakpoints());
  RC_ASSERT(structural_issues(e).empty());
  RC_ASSERT(kink_count(e) == kink_count(c));
  check_same_point_set(c, e);
}

RC_GTEST_PROP(NurbsOps, MakeCompatibleKeepsBothPointSets, ()) {
  const NurbsCurve a0 = gen_curve(opts(*rc::gen::arbitrary<bool>()));
  NurbsCurve b0 = gen_curve(opts(*rc::gen::arbitrary<bool>()));
  if (*rc::gen::inRange(0, 3) == 0) b0 = b0.reparametrized(a0.domain_lo(), a0.domain_hi());  // same domain sometimes
  RC_LOG() << "a: " << describe(a0) << "\nb: " << describe(b0);
  NurbsCurve a = a0, b = b0;
  const auto notes = make_compatible(a, b);
  RC_ASSERT(a.degree() == b.degree());
  RC_ASSERT(a.degree() == std::max(a0.degree(), b0.degree()));
  RC_ASSERT(a.knots() == b.knots());
  RC_ASSERT(a.points().size() == b.points().size());
  RC_ASSERT(a.domain_lo() == a0.domain_lo() && a.domain_hi() == a0.domain_hi());
  const bool was_compatible = a0.degree() == b0.degree() && a0.knots() == b0.knots();
  RC_ASSERT(notes.empty() == was_compatible);
  check_same_point_set(a0, a);
  check_same_point_set(b0, b);
  NurbsCurve a2 = a, b2 = b;
  RC_ASSERT(make_compatible(a2, b2).empty());
}

TEST(NurbsOps, InsertKnotRejectsBadInput) {
  const NurbsCurve c(2, knots_of({0, 0, 0, 1, 2, 2, 2}), {P(0, 0), P(1, 2), P(3, 2), P(4, 0)});
  EXPECT_THROW(c.insert_knot(R(3)), kc::DomainError);
  EXPECT_THROW(c.insert_knot(R(1), 2), kc::DomainError);  // multiplicity 3 > degree inside
  EXPECT_THROW(c.insert_knot(R(0)), kc::DomainError);     // already degree + 1 at the end
  EXPECT_NO_THROW(c.insert_knot(R(1), 1));
  EXPECT_THROW(c.elevate_degree(1), kc::DomainError);
  EXPECT_THROW(c.reparametrized(R(1), R(1)), kc::DomainError);
}

// ---------------------------------------------------------------------------------------------
// Circles, ellipses, areas

// A full circle of radius r as a closed C^1 rational quadratic with rational weights: four
// quarter arcs of the parametrisation ((1 - t^2), 2t) / (1 + t^2), i.e. Bezier points (1,0), (1,1),
// (0,1) with weights 1, 1, 2, alternately reversed so that the speeds match at the joins.
NurbsCurve circle(const Rational& r, const Rational& a_scale = Rational(1), const Rational& b_scale = Rational(1),
                  const RPoint& centre = {Rational(0), Rational(0)}) {
  const long pts[9][2] = {{1, 0}, {1, 1}, {0, 1}, {-1, 1}, {-1, 0}, {-1, -1}, {0, -1}, {1, -1}, {1, 0}};
  const long w[9] = {1, 1, 2, 1, 1, 1, 2, 1, 1};
  std::vector<RPoint> P9;
  std::vector<Rational> W9;
  for (int i = 0; i < 9; ++i) {
    P9.push_back({centre[0] + r * a_scale * R(pts[i][0]), centre[1] + r * b_scale * R(pts[i][1])});
    W9.push_back(R(w[i]));
  }
  return NurbsCurve(2, knots_of({0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 4}), P9, W9, true);
}

TEST(NurbsCircle, ExactRationalCircleIsValidClosedAndOnTheCircle) {
  const Rational r = R(3, 2);
  const NurbsCurve c = circle(r);
  EXPECT_TRUE(c.validate(2).empty());
  EXPECT_TRUE(c.is_rational());
  for (long i = 0; i <= 38; ++i) {
    const auto q = c.evaluate_as<Rational>(R(i, 10) + R(1, 37) * R(i % 3));
    EXPECT_EQ(q[0] * q[0] + q[1] * q[1], r * r);  // exactly on the circle
  }
}

TEST(NurbsCircle, CurvatureIsOneOverRadiusWithZeroDerivative) {
  for (const Rational& r : {R(1), R(3, 2), R(7), R(1, 5)}) {
    const NurbsCurve c = circle(r);
    const double k = 1 / r.to_double();
    for (int i = 0; i <= 64; ++i) {
      const double u = 4.0 * i / 64;
      EXPECT_NEAR(c.curvature(u), k, 1e-13 * k) << "u = " << u;
      EXPECT_NEAR(c.curvature_derivative(u), 0.0, 1e-12 * k) << "u = " << u;
    }
    EXPECT_NEAR(c.reversed().curvature(1.3), -k, 1e-13 * k);
  }
}

TEST(NurbsCircle, EllipseCurvatureMatchesClosedForm) {
  const double a = 3, b = 1.25;
  const NurbsCurve c = circle(R(1), R(3), R(5, 4));
  EXPECT_TRUE(c.validate(2).empty());
  for (int i = 0; i <= 80; ++i) {
    const double u = 4.0 * i / 80;
    const auto d = c.derivatives(u, 1);
    // Point (a cos phi, b sin phi): kappa = ab / (a^2 sin^2 + b^2 cos^2)^(3/2),
    // dkappa/dphi = -3 ab (a^2 - b^2) sin cos / (...)^(5/2), dphi/du = -x' sin / a + y' cos / b.
    const double cs = d[0][0] / a, sn = d[0][1] / b;
    const double D = a * a * sn * sn + b * b * cs * cs;
    const double kappa = a * b / std::pow(D, 1.5);
    const double dphi = -d[1][0] * sn / a + d[1][1] * cs / b;
    const double dkappa = -3 * a * b * (a * a - b * b) * sn * cs / std::pow(D, 2.5) * dphi;
    EXPECT_NEAR(c.curvature(u), kappa, 1e-12 * kappa) << "u = " << u;
    EXPECT_NEAR(c.curvature_derivative(u), dkappa, 1e-11 * (1 + std::abs(dkappa))) << "u = " << u;
  }
}

TEST(NurbsArea, CircleAreaIsPiRSquaredAndFlipsUnderReversal) {
  for (const Rational& r : {R(1), R(5, 3)}) {
    for (const RPoint& centre : {RPoint{R(0), R(0)}, RPoint{R(1000), R(-500)}}) {
      const NurbsCurve c = circle(r, R(1), R(1), centre);
      const double expect = std::numbers::pi * r.to_double() * r.to_double();
      EXPECT_NEAR(c.signed_area(), expect, 1e-13 * expect);
      EXPECT_NEAR(c.reversed().signed_area(), -expect, 1e-13 * expect);
      EXPECT_FALSE(c.signed_area_exact().has_value());
    }
  }
}

// The periodic uniform quadratic B-spline on the square (+-1, +-1): four parabolic arcs between
// the edge midpoints; area = diamond 2 + 4 * (2/3 of the corner triangle 1/2) = 10/3.
NurbsCurve periodic_square() {
  return NurbsCurve(2, knots_of({0, 1, 2, 3, 4, 5, 6, 7, 8}), {P(1, 1), P(-1, 1), P(-1, -1), P(1, -1), P(1, 1), P(-1, 1)},
                    {}, true);
}

TEST(NurbsArea, PeriodicSquareHasExactArea) {
  const NurbsCurve c = periodic_square();
  EXPECT_TRUE(c.validate(2).empty());
  ASSERT_TRUE(c.signed_area_exact().has_value());
  EXPECT_EQ(*c.signed_area_exact(), R(10, 3));
  EXPECT_EQ(*c.reversed().signed_area_exact(), R(-10, 3));
  EXPECT_DOUBLE_EQ(c.signed_area(), 10.0 / 3);
  EXPECT_DOUBLE_EQ(c.reversed().signed_area(), -10.0 / 3);
  // Equal weights != 1 are still polynomial; elevation and knot insertion keep the area exactly.
  EXPECT_EQ(*c.elevate_degree(4).signed_area_exact(), R(10, 3));
  EXPECT_EQ(*c.insert_knot(R(7, 2), 2).signed_area_exact(), R(10, 3));
}

TEST(NurbsArea, BoundingBoxContainsTheControlPolygon) {
  const auto b = circle(R(1, 3)).bounding_box();
  EXPECT_LE(b[0], -1.0 / 3);
  EXPECT_GE(b[2], 1.0 / 3);
  EXPECT_LT(b[2] - 1.0 / 3, 1e-16);
}

// ---------------------------------------------------------------------------------------------
// Validation: one test per issue kind, checking the path and the message.

bool has_issue(const std::vector<CurveIssue>& issues, const std::string& path, std::initializer_list<std::string> words) {
  for (const auto& i : issues) {
    if (i.path != path) continue;
    bool all = true;
    for (const auto& w : words) all = all && i.message.find(w) != std::string::npos;
    if (all) return true;
  }
  return false;
}

std::string dump(const std::vector<CurveIssue>& issues) {
  std::string s;
  for (const auto& i : issues) s += "[" + i.path + "] " + i.message + "\n";
  return s;
}

TEST(NurbsValidate, DegreeBelowMinimum) {
  const NurbsCurve c(1, knots_of({0, 0, 1, 2, 2}), {P(0, 0), P(1, 0), P(2, 0)});
  const auto issues = c.validate(2);
  EXPECT_TRUE(has_issue(issues, "degree", {"degree 1", "minimum 2"})) << dump(issues);
  EXPECT_EQ(issues.size(), 1u) << dump(issues);
  EXPECT_TRUE(c.validate(1).empty());
}

TEST(NurbsValidate, KnotCount) {
  const NurbsCurve c(2, knots_of({0, 0, 0, 1, 1, 1}), {P(0, 0), P(1, 0), P(1, 1), P(2, 2)});
  const auto issues = c.validate();
  EXPECT_TRUE(has_issue(issues, "knots", {"expected", "7", "got 6"})) << dump(issues);
}

TEST(NurbsValidate, DecreasingKnots) {
  const NurbsCurve c(2, knots_of({0, 0, 0, 3, 2, 4, 4, 4}), {P(0, 0), P(1, 0), P(1, 1), P(2, 2), P(3, 0)});
  const auto issues = c.validate();
  EXPECT_TRUE(has_issue(issues, "knots[4]", {"decrease", "knots[4] = 2", "knots[3] = 3"})) << dump(issues);
}

TEST(NurbsValidate, EmptyDomain) {
  const NurbsCurve c(2, knots_of({0, 1, 1, 1, 1, 2}), {P(0, 0), P(1, 0), P(1, 1)});
  EXPECT_TRUE(has_issue(c.validate(), "knots", {"empty domain"})) << dump(c.validate());
}

TEST(NurbsValidate, MultiplicityAboveDegreeInside) {
  const NurbsCurve c(2, knots_of({0, 0, 0, 1, 1, 1, 2, 2, 2}), {P(0, 0), P(1, 0), P(1, 1), P(2, 2), P(3, 0), P(4, 1)});
  const auto issues = c.validate();
  EXPECT_TRUE(has_issue(issues, "knots[3]", {"multiplicity 3", "degree 2", "inside the domain"})) << dump(issues);
}

TEST(NurbsValidate, MultiplicityAboveDegreePlusOneAtTheEnds) {
  const NurbsCurve c(2, knots_of({0, 0, 0, 0, 1, 2, 2, 2}), {P(0, 0), P(1, 0), P(1, 1), P(2, 2), P(3, 0)});
  const auto issues = c.validate();
  EXPECT_TRUE(has_issue(issues, "knots[0]", {"multiplicity 4", "degree + 1 = 3"})) << dump(issues);
}

TEST(NurbsValidate, TooFewPoints) {
  const NurbsCurve c(3, knots_of({0, 0, 0, 0, 1, 1, 1}), {P(0, 0), P(1, 0), P(1, 1)});
  const auto issues = c.validate();
  EXPECT_TRUE(has_issue(issues, "points", {"at least 4", "got 3"})) << dump(issues);
}

TEST(NurbsValidate, WeightCountAndSign) {
  const auto k = knots_of({0, 0, 0, 1, 1, 1});
  const NurbsCurve c1(2, k, {P(0, 0), P(1, 0), P(1, 1)}, {R(1), R(1)});
  EXPECT_TRUE(has_issue(c1.validate(), "weights", {"expected one weight per control point (3)", "got 2"}))
      << dump(c1.validate());
  const NurbsCurve c2(2, k, {P(0, 0), P(1, 0), P(1, 1)}, {R(1), R(-1, 2), R(0)});
  const auto issues = c2.validate();
  EXPECT_TRUE(has_issue(issues, "weights[1]", {"positive", "-0.5"})) << dump(issues);
  EXPECT_TRUE(has_issue(issues, "weights[2]", {"positive", "got 0"})) << dump(issues);
}

TEST(NurbsValidate, HugeValues) {
  const Rational huge(1e200);
  const NurbsCurve c(2, {R(0), R(0), R(0), huge, huge, huge}, {P(0, 0), {R(1), -huge}, P(1, 1)}, {R(1), R(1), huge});
  const auto issues = c.validate();
  EXPECT_TRUE(has_issue(issues, "points[1]", {"y coordinate", "1e+200", "1e150"})) << dump(issues);
  EXPECT_TRUE(has_issue(issues, "weights[2]", {"1e150"})) << dump(issues);
  EXPECT_TRUE(has_issue(issues, "knots[3]", {"1e150"})) << dump(issues);
}

TEST(NurbsValidate, KinkAtAFullMultiplicityKnot) {
  // Two quadratic pieces joined at u = 1 with a corner at (2, 0).
  const NurbsCurve c(2, knots_of({0, 0, 0, 1, 1, 2, 2, 2}), {P(0, 0), P(1, 1), P(2, 0), P(3, 1), P(4, 0)});
  const auto issues = c.validate();
  EXPECT_TRUE(has_issue(issues, "knots[3]", {"kink at u = 1", "left derivative (2, -2)", "right derivative (2, 2)"}))
      << dump(issues);
  // The same points with a single knot there: C^1 by construction.
  const NurbsCurve smooth(2, knots_of({0, 0, 0, 1, 2, 3, 3, 3}), {P(0, 0), P(1, 1), P(2, 0), P(3, 1), P(4, 0)});
  EXPECT_TRUE(smooth.validate().empty());
}

TEST(NurbsValidate, KinkOfSpeedOnlyIsStillAKink) {
  // Collinear control points (G^1) but the one-sided derivatives differ in length (not C^1).
  const NurbsCurve c(2, knots_of({0, 0, 0, 1, 1, 3, 3, 3}), {P(0, 0), P(1, 0), P(2, 0), P(3, 0), P(4, 1)});
  EXPECT_TRUE(has_issue(c.validate(), "knots[3]", {"kink at u = 1", "(2, 0)", "(1, 0)"})) << dump(c.validate());
  // The spans scaled to match: C^1.
  const NurbsCurve d(2, knots_of({0, 0, 0, 1, 1, 2, 2, 2}), {P(0, 0), P(1, 0), P(2, 0), P(3, 0), P(4, 1)});
  EXPECT_TRUE(d.validate().empty()) << dump(d.validate());
}

TEST(NurbsValidate, RationalKinkUsesTheQuotientDerivative) {
  // The circle is C^1 at its full-multiplicity knots only thanks to its weights: change one.
  const NurbsCurve ok = circle(R(1));
  EXPECT_TRUE(ok.validate().empty());
  auto w = ok.weights();
  w[1] = R(2);  // (1, 1): the arc stays a conic, but its end speed changes
  const NurbsCurve bad(2, ok.knots(), ok.points(), w, false);
  const auto issues = bad.validate();
  EXPECT_TRUE(has_issue(issues, "knots[3]", {"kink at u = 1", "left derivative (-2, 0)", "right derivative (-1, 0)"}))
      << dump(issues);
  // Scaling all weights of the curve changes nothing.
  auto w3 = ok.weights();
  for (auto& x : w3) x *= R(3, 7);
  EXPECT_TRUE(NurbsCurve(2, ok.knots(), ok.points(), w3, true).validate().empty());
}

TEST(NurbsValidate, ZeroDerivativeAtAKnot) {
  const NurbsCurve c(2, knots_of({0, 0, 0, 1, 1, 2, 2, 2}), {P(0, 0), P(1, 1), P(1, 1), P(1, 1), P(2, 0)});
  EXPECT_TRUE(has_issue(c.validate(), "knots[3]", {"zero derivative at u = 1"})) << dump(c.validate());
}

TEST(NurbsValidate, ClosedButEndsApart) {
  const NurbsCurve c(2, knots_of({0, 0, 0, 1, 1, 1}), {P(0, 0), P(1, 0), P(1, 1)}, {}, true);
  EXPECT_TRUE(has_issue(c.validate(), "closed", {"do not meet", "(0, 0)", "(1, 1)"})) << dump(c.validate());
}

TEST(NurbsValidate, ClosedButNotC1AtTheSeam) {
  const NurbsCurve c(2, knots_of({0, 0, 0, 1, 2, 2, 2}), {P(0, 0), P(1, 0), P(1, 1), P(0, 0)}, {}, true);
  EXPECT_TRUE(has_issue(c.validate(), "closed", {"without C^1", "C'(0) = (2, 0)", "C'(2) = (-2, -2)"}))
      << dump(c.validate());
}

TEST(NurbsValidate, ClosureToleranceAcceptsDoubleRoundingOnly) {
  // The periodic square with the last control point moved by a relative 1e-16 (a double rounding)
  // is accepted as closed and C^1; moved by 1e-9 it is not.
  auto pts = periodic_square().points();
  const auto k = periodic_square().knots();
  auto moved = [&](double eps) {
    auto q = pts;
    q.back()[0] += Rational(eps);
    return NurbsCurve(2, k, q, {}, true);
  };
  EXPECT_TRUE(moved(2e-16).validate().empty()) << dump(moved(2e-16).validate());
  EXPECT_TRUE(has_issue(moved(1e-9).validate(), "closed", {"do not meet"})) << dump(moved(1e-9).validate());
  // A kink below the tolerance: a C^1 join computed in floating point.
  auto kink = [&](double eps) {
    return NurbsCurve(2, knots_of({0, 0, 0, 1, 1, 2, 2, 2}),
                      {P(0, 0), P(1, 0), P(2, 0), {R(3) + Rational(eps), R(0)}, P(4, 1)});
  };
  EXPECT_TRUE(kink(1e-15).validate().empty()) << dump(kink(1e-15).validate());
  EXPECT_TRUE(has_issue(kink(1e-8).validate(), "knots[3]", {"kink at u = 1"}));
}

// IRIT's kv_periodic cubic (scenes/irit-2contact-examples.json, example 1 robot): uniform knots,
// the first 3 control points repeated at the end. Closed and C^2, exactly, from double data.
NurbsCurve irit_periodic_cubic() {
  const double xy[8][2] = {{-0.25, 0.17}, {-0.35, 0.0}, {-0.25, -0.17}, {0.0, -0.25},
                           {0.25, -0.17}, {0.35, 0.0},  {0.25, 0.17},   {0.0, 0.25}};
  std::vector<RPoint> pts;
  for (int i = 0; i < 11; ++i) pts.push_back({Rational(xy[i % 8][0]), Rational(xy[i % 8][1])});
  std::vector<Rational> k;
  for (int i = 0; i < 15; ++i) k.push_back(R(i));
  return NurbsCurve(3, k, pts, {}, true);
}

TEST(NurbsValidate, IritPeriodicCubicIsClosedAndC1) {
  const NurbsCurve c = irit_periodic_cubic();
  EXPECT_TRUE(c.validate(2).empty()) << dump(c.validate(2));
  EXPECT_EQ(c.domain_lo(), R(3));
  EXPECT_EQ(c.domain_hi(), R(11));
  EXPECT_EQ(c.bezier_pieces().size(), 8u);
  // Closed exactly (position and first two derivatives), without the tolerance.
  const auto pieces = c.bezier_pieces();
  EXPECT_EQ(pieces.front().hpoints.front(), pieces.back().hpoints.back());
  const auto a = c.derivatives(3.0, 2), b = c.derivatives(11.0, 2);
  for (int k = 0; k < 3; ++k)
    for (int i = 0; i < 2; ++i) EXPECT_NEAR(a[static_cast<std::size_t>(k)][static_cast<std::size_t>(i)], b[static_cast<std::size_t>(k)][static_cast<std::size_t>(i)], 1e-15);
  // Its control polygon runs counter-clockwise: positive area (polynomial pieces: exact).
  ASSERT_TRUE(c.signed_area_exact().has_value());
  EXPECT_GT(c.signed_area(), 0);
  EXPECT_EQ(c.signed_area(), c.signed_area_exact()->to_double());
  EXPECT_EQ(*c.reversed().signed_area_exact(), -*c.signed_area_exact());
  EXPECT_TRUE(c.reversed().validate(2).empty());
  EXPECT_TRUE(c.clamped().validate(2).empty());
  EXPECT_TRUE(c.elevate_degree(4).validate(2).empty());
}

TEST(NurbsOps, MakeCompatibleCircleAndPeriodicCubic) {
  // A closed blend pair of different structure made compatible: both still validate.
  NurbsCurve a = circle(R(1));
  NurbsCurve b = irit_periodic_cubic();
  const auto notes = make_compatible(a, b);
  ASSERT_GE(notes.size(), 3u);
  std::string all;
  for (const auto& n : notes) all += n + "\n";
  EXPECT_NE(all.find("curve 2 reparametrised from [3, 11] to [0, 4]"), std::string::npos) << all;
  EXPECT_NE(all.find("curve 1 degree raised from 2 to 3"), std::string::npos) << all;
  EXPECT_NE(all.find("clamped"), std::string::npos) << all;
  EXPECT_NE(all.find("inserted knots"), std::string::npos) << all;
  EXPECT_TRUE(a.validate(2).empty()) << dump(a.validate(2));
  EXPECT_TRUE(b.validate(2).empty()) << dump(b.validate(2));
  EXPECT_EQ(a.knots(), b.knots());
  for (long i = 0; i <= 16; ++i) {
    const Rational u = R(i, 4);
    const auto pa = a.evaluate_as<Rational>(u);
    EXPECT_EQ(pa[0] * pa[0] + pa[1] * pa[1], R(1));
    EXPECT_EQ(b.evaluate_as<Rational>(u), irit_periodic_cubic().evaluate_as<Rational>(R(3) + R(2) * u));
  }
}

// ---------------------------------------------------------------------------------------------
// Surfaces

// The ruled surface between a circle of radius 1 (t = 0) and one of radius 2 (t = 1), degree 1 in t.
NurbsSurface ruled_circles() {
  const NurbsCurve c1 = circle(R(1)), c2 = circle(R(2));
  std::vector<std::vector<RPoint>> pts;
  std::vector<std::vector<Rational>> w;
  for (std::size_t i = 0; i < c1.points().size(); ++i) {
    pts.push_back({c1.points()[i], c2.points()[i]});
    w.push_back({c1.weights()[i], c2.weights()[i]});
  }
  return NurbsSurface({2, 1}, {c1.knots(), knots_of({0, 0, 1, 1})}, pts, w);
}

TEST(NurbsSurface, RuledCirclesAreValidAndExact) {
  const NurbsSurface s = ruled_circles();
  EXPECT_TRUE(s.validate(2).empty()) << dump(s.validate(2));
  EXPECT_TRUE(s.closure_issues().empty());
  const auto d = s.domain();
  EXPECT_EQ(d[0], R(0));
  EXPECT_EQ(d[1], R(4));
  EXPECT_EQ(d[2], R(0));
  EXPECT_EQ(d[3], R(1));
  // Equal weights in both rows: the iso-curve at t is the circle of radius 1 + t, exactly.
  for (const Rational& t : {R(0), R(1, 3), R(1, 2), R(1)}) {
    const NurbsCurve c = s.curve_at(t);
    EXPECT_TRUE(NurbsCurve(c.degree(), c.knots(), c.points(), c.weights(), true).validate().empty());
    for (long i = 0; i <= 8; ++i) {
      const auto q = c.evaluate_as<Rational>(R(i, 2) + R(1, 7));
      EXPECT_EQ(q[0] * q[0] + q[1] * q[1], (R(1) + t) * (R(1) + t));
      const auto e = s.evaluate((R(i, 2) + R(1, 7)).to_double(), t.to_double());
      EXPECT_NEAR(e[0], q[0].to_double(), 1e-14);
      EXPECT_NEAR(e[1], q[1].to_double(), 1e-14);
    }
  }
}

TEST(NurbsSurface, RationalRowsGiveExactIsoCurves) {
  // Different weights in the two rows: curve_at(t) is the tensor-product NURBS at t, checked
  // against the direct double evaluation.
  NurbsSurface base = ruled_circles();
  auto w = base.weights();
  for (auto& row : w) row[1] *= R(5, 2);  // rescaled t = 1 row: iso-curves stay C^1 conics
  const NurbsSurface s({2, 1}, base.knots(), base.points(), w);
  EXPECT_TRUE(s.validate(2).empty()) << dump(s.validate(2));
  for (const Rational& t : {R(0), R(2, 5), R(1)}) {
    const NurbsCurve c = s.curve_at(t);
    for (long i = 0; i <= 8; ++i) {
      const Rational u = R(i, 2) + R(1, 9);
      const auto q = c.evaluate_as<Rational>(u);
      const auto e = s.evaluate(u.to_double(), t.to_double());
      EXPECT_NEAR(e[0], q[0].to_double(), 1e-14);
      EXPECT_NEAR(e[1], q[1].to_double(), 1e-14);
    }
  }
}

TEST(NurbsSurface, ValidationPaths) {
  const NurbsSurface good = ruled_circles();
  // Degree and knots.
  {
    const NurbsSurface s({1, 1}, good.knots(), good.points(), good.weights());
    const auto issues = s.validate(2);
    EXPECT_TRUE(has_issue(issues, "degree[0]", {"minimum 2"})) << dump(issues);
    EXPECT_TRUE(has_issue(issues, "knots[0]", {"expected", "11", "got 12"})) << dump(issues);
  }
  {
    auto k = good.knots();
    k[0][3] = R(-1);
    const NurbsSurface s({2, 1}, k, good.points(), good.weights());
    EXPECT_TRUE(has_issue(s.validate(2), "knots[0][3]", {"decrease"})) << dump(s.validate(2));
  }
  {
    auto k = good.knots();
    k[1] = knots_of({0, 0, 1});
    const NurbsSurface s({2, 1}, k, good.points(), good.weights());
    EXPECT_TRUE(has_issue(s.validate(2), "knots[1]", {"expected", "4", "got 3"})) << dump(s.validate(2));
  }
  // Ragged rows, weights.
  {
    auto p = good.points();
    p[1].push_back(P(0, 0));
    const NurbsSurface s({2, 1}, good.knots(), p);
    EXPECT_TRUE(has_issue(s.validate(2), "points[1]", {"row 1 has 3", "expected 2"})) << dump(s.validate(2));
  }
  {
    auto w = good.weights();
    w[0][1] = R(-3);
    const NurbsSurface s({2, 1}, good.knots(), good.points(), w);
    EXPECT_TRUE(has_issue(s.validate(2), "weights[0][1]", {"positive", "-3"})) << dump(s.validate(2));
    w.pop_back();
    const NurbsSurface s2({2, 1}, good.knots(), good.points(), w);
    EXPECT_TRUE(has_issue(s2.validate(2), "weights", {"expected one row"})) << dump(s2.validate(2));
  }
  {
    auto p = good.points();
    p[2][0][1] = Rational(1e160);
    const NurbsSurface s({2, 1}, good.knots(), p, good.weights());
    EXPECT_TRUE(has_issue(s.validate(2), "points[2][0]", {"1e150"})) << dump(s.validate(2));
  }
}

TEST(NurbsSurface, IsoCurveKinkIsFound) {
  // At t = 1 the second circle gets a corner at u = 1 (its point (0, 2) moved); the iso-curves
  // for t > 0 have a kink there, t = 0 has none: found by the exact sampling per t-span.
  NurbsSurface base = ruled_circles();
  auto p = base.points();
  p[2][1] = P(1, 3);
  const NurbsSurface s({2, 1}, base.knots(), p, base.weights());
  const auto issues = s.validate(2);
  EXPECT_TRUE(has_issue(issues, "knots[0][3]", {"iso-curve at t =", "kink at u = 1"})) << dump(issues);
  EXPECT_TRUE(s.closure_issues().empty());  // the seam at u = 0 / 4 is untouched
  // A seam that opens with t: closure fails.
  auto q = base.points();
  q[8][1] = P(2, 1);
  const NurbsSurface open({2, 1}, base.knots(), q, base.weights());
  const auto ci = open.closure_issues();
  ASSERT_EQ(ci.size(), 1u);
  EXPECT_EQ(ci[0].path, "");
  EXPECT_NE(ci[0].message.find("at t = "), std::string::npos) << ci[0].message;
  EXPECT_NE(ci[0].message.find("the ends do not meet"), std::string::npos) << ci[0].message;
}

}  // namespace
