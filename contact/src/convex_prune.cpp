#include "convex_prune.hpp"

#include <cmath>
#include <cstddef>
#include <utility>

#include "piece_polys.hpp"

namespace kc::detail {
namespace {

constexpr int kMaxRun = 64;  ///< longer runs of pieces are not tested (false: "not shown")

using Dir = std::array<Rational, 2>;

Rational cross(const Dir& a, const Dir& b) { return a[0] * b[1] - a[1] * b[0]; }
Rational dot(const Dir& a, const Dir& b) { return a[0] * b[0] + a[1] * b[1]; }

/// k = W^2 cross(N, N') (N the tangent numerator): the sign of the curvature.
RPoly curvature_sign_poly(const PiecePolys& p) {
  const RPoly cross = p.dx * p.dy.derivative(0) - p.dy * p.dx.derivative(0);
  return trim_degrees(p.polynomial ? cross : p.w * p.w * cross);
}

/// Every Bernstein coefficient >= 0 (exact): the polynomial is >= 0 on its box.
bool nonnegative(const RPoly& p) {
  for (const auto& c : p.coefficients())
    if (c < Rational(0)) return false;
  return true;
}

/// p > 0 on [lo, hi], shown by its exact Bernstein coefficients there or on every part of a
/// bisection (up to `depth` more levels).
bool positive_on(const RPoly& p, const Rational& lo, const Rational& hi, int depth) {
  if (p.axes().empty()) return p.coefficients().front() > Rational(0);
  if (p.restrict_to(p.axes().front().var, lo, hi).sign() == Sign3::Positive) return true;
  if (depth == 0) return false;
  const Rational mid = (lo + hi) / Rational(2);
  return positive_on(p, lo, mid, depth - 1) && positive_on(p, mid, hi, depth - 1);
}

/// d scaled to about unit length (any positive factor keeps the tests exact and sound).
Dir about_unit(const Dir& d) {
  const double n = std::sqrt(dot(d, d).to_double());
  if (!(n > 0) || !std::isfinite(n)) return d;
  const Rational inv(1.0 / n);
  return {d[0] * inv, d[1] * inv};
}

/// N . tangent > 0 on [lo, hi] of the piece (tangent numerator (dx, dy)).
bool in_half_plane(const PiecePolys& pp, const Dir& n, const Rational& lo, const Rational& hi, int depth) {
  return positive_on(pp.dx.scale(n[0]) + pp.dy.scale(n[1]), lo, hi, depth);
}

Dir tangent_at(const PiecePolys& pp, const Rational& u) { return {value_at(pp.dx, u), value_at(pp.dy, u)}; }

/// A join or sub-arc turning from direction a to direction b by an angle in [0, pi) passes the
/// direction (1, 0) (half-open: b included, a not) exactly when a_y < 0 <= b_y.
bool passes_east(const Dir& a, const Dir& b) { return a[1] < Rational(0) && !(b[1] < Rational(0)); }

/// A join from tangent a to tangent b turns left by less than pi, or not at all.
bool left_join(const Dir& a, const Dir& b) {
  const Rational c = cross(a, b);
  return c > Rational(0) || (c.is_zero() && dot(a, b) > Rational(0));
}

/// Splits [lo, hi] of a left-turning piece into sub-arcs that each keep their tangents in one
/// open half-plane (so each turns by less than pi) and counts how many pass the direction (1, 0).
/// False when some sub-arc fails at the deepest level.
bool count_passes(const PiecePolys& pp, const Rational& lo, const Rational& hi, int depth, int& passes) {
  const Dir a = tangent_at(pp, lo), b = tangent_at(pp, hi);
  const Dir ua = about_unit(a), ub = about_unit(b);
  const Dir n{ua[0] + ub[0], ua[1] + ub[1]};
  if (!(n[0].is_zero() && n[1].is_zero()) && in_half_plane(pp, n, lo, hi, 0)) {
    if (passes_east(a, b)) ++passes;
    return true;
  }
  if (depth == 0) return false;
  const Rational mid = (lo + hi) / Rational(2);
  return count_passes(pp, lo, mid, depth - 1, passes) && count_passes(pp, mid, hi, depth - 1, passes);
}

}  // namespace

std::vector<Rational> straight_line(const RationalBezierPiece& p) {
  const auto pt = [&](std::size_t i) { return Dir{p.hpoints[i][0] / p.hpoints[i][2], p.hpoints[i][1] / p.hpoints[i][2]}; };
  const auto a = pt(0), b = pt(p.hpoints.size() - 1);
  const Rational dx = b[0] - a[0], dy = b[1] - a[1];
  if (dx.is_zero() && dy.is_zero()) return {};
  for (std::size_t i = 1; i + 1 < p.hpoints.size(); ++i) {
    const auto c = pt(i);
    if (!(dx * (c[1] - a[1]) - dy * (c[0] - a[0])).is_zero()) return {};
  }
  const PiecePolys pp = piece_polys(p, 0);
  const RPoly along = pp.dx.scale(dx) + pp.dy.scale(dy);
  const Sign3 sg = along.sign();
  if (sg != Sign3::Positive && sg != Sign3::Negative) return {};
  return {a[0], a[1], dx, dy};
}

bool same_line(const std::vector<Rational>& a, const std::vector<Rational>& b) {
  if (a.size() != 4 || b.size() != 4) return false;
  // Parallel directions, and b's point on a's line.
  return (a[2] * b[3] - a[3] * b[2]).is_zero() && (a[2] * (b[1] - a[1]) - a[3] * (b[0] - a[0])).is_zero();
}

bool closed_convex(const std::vector<RationalBezierPiece>& pieces, bool strict) {
  if (pieces.empty()) return false;
  int passes = 0;
  Dir first{}, last{};
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    const RationalBezierPiece& p = pieces[i];
    const PiecePolys pp = piece_polys(p, 0);
    const RPoly k = curvature_sign_poly(pp);
    if (strict ? !positive_on(k, p.u0, p.u1, 3) : !nonnegative(k)) return false;
    const Dir a = tangent_at(pp, p.u0), b = tangent_at(pp, p.u1);
    if (i == 0) {
      first = a;
    } else {
      if (!left_join(last, a)) return false;
      if (passes_east(last, a)) ++passes;
    }
    if (!count_passes(pp, p.u0, p.u1, 4, passes)) return false;
    last = b;
  }
  if (!left_join(last, first)) return false;
  if (passes_east(last, first)) ++passes;
  return passes == 1;
}

ConvexArcs::ConvexArcs(const std::vector<RationalBezierPiece>& pieces, bool wraps) : pieces_(pieces), wraps_(wraps) {
  for (const auto& p : pieces_) {
    const PiecePolys pp = piece_polys(p, 0);
    left_.push_back(nonnegative(curvature_sign_poly(pp)));
    t0_.push_back(tangent_at(pp, p.u0));
    t1_.push_back(tangent_at(pp, p.u1));
  }
  whole_ = wraps_ && closed_convex(pieces_, false);
}

bool ConvexArcs::run_ok(int from, int count) const {
  const int n = static_cast<int>(pieces_.size());
  if (count < 1 || count > n || count > kMaxRun) return false;
  const auto at = [&](int j) { return static_cast<std::size_t>((from + j) % n); };
  for (int j = 0; j < count; ++j) {
    if (!left_[at(j)]) return false;
    if (j > 0 && !left_join(t1_[at(j - 1)], t0_[at(j)])) return false;
  }
  const Dir ua = about_unit(t0_[at(0)]), ub = about_unit(t1_[at(count - 1)]);
  const Dir dir{ua[0] + ub[0], ua[1] + ub[1]};
  if (dir[0].is_zero() && dir[1].is_zero()) return false;
  for (int j = 0; j < count; ++j) {
    const RationalBezierPiece& p = pieces_[at(j)];
    if (!in_half_plane(piece_polys(p, 0), dir, p.u0, p.u1, 2)) return false;
  }
  return true;
}

bool ConvexArcs::convex_run(int a, int b) const {
  const int n = static_cast<int>(pieces_.size());
  if (a < 0 || b < 0 || a >= n || b >= n) return false;
  if (a > b) std::swap(a, b);
  if (run_ok(a, b - a + 1)) return true;
  return wraps_ && run_ok(b, n - (b - a) + 1);
}

void LazyConvexity::fill(const std::vector<RationalBezierPiece>* robot,
                         const std::vector<std::vector<RationalBezierPiece>>& obstacles, const std::vector<bool>& wraps) {
  std::call_once(once, [&] {
    if (robot) robot_strictly_convex = closed_convex(*robot, true);
    for (std::size_t k = 0; k < obstacles.size(); ++k) {
      std::vector<std::vector<Rational>> l;
      for (const auto& p : obstacles[k]) l.push_back(straight_line(p));
      lines.push_back(std::move(l));
      arcs.emplace_back(obstacles[k], wraps[k]);
    }
  });
}

}  // namespace kc::detail
