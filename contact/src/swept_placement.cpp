#include "kcontact/contact/swept_placement.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "kcontact/kernel/error.hpp"
#include "piece_polys.hpp"

namespace kc {

namespace {

using IV = std::vector<Interval>;

/// de Casteljau at 1/2 on interval Bernstein coefficients (outward rounded; exact split point).
void halve(const IV& a, IV& left, IV& right) {
  const std::size_t n = a.size();
  IV t = a;
  left.resize(n);
  right.resize(n);
  left[0] = t[0];
  right[n - 1] = t[n - 1];
  const Interval half(0.5);
  for (std::size_t r = 1; r < n; ++r) {
    for (std::size_t i = 0; i + r < n; ++i) t[i] = (t[i] + t[i + 1]) * half;
    left[r] = t[0];
    right[n - 1 - r] = t[n - 1 - r];
  }
}

/// One curve piece during exclusion: homogeneous coefficients on the local dyadic range
/// [lo, hi] of the piece's [0, 1].
struct Arc {
  IV x, y, w;
  double lo = 0, hi = 1;
  int depth = 0;
};

/// The configuration model on the local dyadic range [lo, hi] of p.
struct Motion {
  std::array<Interval, 2> x, y, c, s;
  double lo = 0, hi = 1;
  int depth = 0;
};

struct Box {
  Motion p;
  Arc r, o;
};

Arc arc_of(const RationalBezierPiece& piece) {
  Arc a;
  for (const auto& h : piece.hpoints) {
    a.x.emplace_back(h[0]);
    a.y.emplace_back(h[1]);
    a.w.emplace_back(h[2]);
  }
  return a;
}

std::pair<Arc, Arc> split(const Arc& a) {
  std::pair<Arc, Arc> r;
  halve(a.x, r.first.x, r.second.x);
  halve(a.y, r.first.y, r.second.y);
  halve(a.w, r.first.w, r.second.w);
  const double m = 0.5 * (a.lo + a.hi);  // dyadic: exact
  r.first.lo = a.lo, r.first.hi = m, r.second.lo = m, r.second.hi = a.hi;
  r.first.depth = r.second.depth = a.depth + 1;
  return r;
}

std::pair<Motion, Motion> split(const Motion& m) {
  std::pair<Motion, Motion> r{m, m};
  const Interval half(0.5);
  auto mid = [&](const std::array<Interval, 2>& e) { return (e[0] + e[1]) * half; };
  for (auto q : {&Motion::x, &Motion::y, &Motion::c, &Motion::s}) {
    const Interval c = mid(m.*q);
    (r.first.*q)[1] = c;
    (r.second.*q)[0] = c;
  }
  const double h = 0.5 * (m.lo + m.hi);
  r.first.hi = h, r.second.lo = h;
  r.first.depth = r.second.depth = m.depth + 1;
  return r;
}

/// Approximate spatial diameter of an arc's control polygon (split heuristics only).
double extent(const Arc& a, double* radius = nullptr) {
  double xl = INFINITY, xh = -INFINITY, yl = INFINITY, yh = -INFINITY, rad = 0;
  for (std::size_t i = 0; i < a.x.size(); ++i) {
    const double w = a.w[i].mid();
    const double x = a.x[i].mid() / w, y = a.y[i].mid() / w;
    xl = std::min(xl, x), xh = std::max(xh, x), yl = std::min(yl, y), yh = std::max(yh, y);
    rad = std::max(rad, std::hypot(x, y));
  }
  if (radius) *radius = rad;
  return std::hypot(xh - xl, yh - yl);
}

/// True when the box provably holds no zero of e = M Wo - O W (file comment).
bool excluded(const Box& b) {
  const Arc& r = b.r;
  const Arc& o = b.o;
  const std::size_t n = r.x.size(), m = o.x.size();
  // Directions: x, y, the obstacle arc's chord and its normal.
  double dx = o.x.back().mid() / o.w.back().mid() - o.x.front().mid() / o.w.front().mid();
  double dy = o.y.back().mid() / o.w.back().mid() - o.y.front().mid() / o.w.front().mid();
  const double len = std::hypot(dx, dy);
  if (!(len > 0) || !std::isfinite(len)) dx = 1, dy = 0;
  else dx /= len, dy /= len;
  const Interval ix(dx), iy(dy);
  bool first = true;
  Interval hx, hy, hd, hn;
  for (int a = 0; a < 2; ++a) {
    const Interval &c = b.p.c[a], &s = b.p.s[a], &tx = b.p.x[a], &ty = b.p.y[a];
    for (std::size_t i = 0; i < n; ++i) {
      const Interval mx = c * r.x[i] - s * r.y[i] + tx * r.w[i];
      const Interval my = s * r.x[i] + c * r.y[i] + ty * r.w[i];
      for (std::size_t j = 0; j < m; ++j) {
        const Interval ex = mx * o.w[j] - o.x[j] * r.w[i];
        const Interval ey = my * o.w[j] - o.y[j] * r.w[i];
        const Interval ed = ix * ex + iy * ey, en = iy * ex - ix * ey;
        if (first) {
          hx = ex, hy = ey, hd = ed, hn = en;
          first = false;
        } else {
          hx = hull(hx, ex), hy = hull(hy, ey), hd = hull(hd, ed), hn = hull(hn, en);
        }
      }
    }
  }
  auto clear = [](const Interval& h) { return h.is_valid() && !h.contains_zero(); };
  return clear(hx) || clear(hy) || clear(hd) || clear(hn);
}

/// A piece of a curve inside a parameter range: exact sub-range [lo, hi] of piece `piece`,
/// ordered along the range (key = position in the unshifted range).
struct Span {
  int piece = 0;
  Rational lo, hi;
  Rational key;
};

std::vector<Span> spans_in(const std::vector<RationalBezierPiece>& ps, bool periodic, const Rational& period,
                           const Rational& lo, const Rational& hi) {
  std::vector<Span> out;
  for (int m = -1; m <= 1; ++m) {
    if (m != 0 && !periodic) continue;
    const Rational a = lo + Rational(m) * period, b = hi + Rational(m) * period;
    for (std::size_t i = 0; i < ps.size(); ++i) {
      const Rational l = std::max(a, ps[i].u0), h = std::min(b, ps[i].u1);
      if (l < h) out.push_back({static_cast<int>(i), l, h, l - Rational(m) * period});
    }
  }
  std::sort(out.begin(), out.end(), [](const Span& x, const Span& y) { return x.key < y.key; });
  return out;
}

struct Tangent {
  Interval x, y;
};

}  // namespace

/// Interval forms of a piece's tangent numerator and curvature parts (ranges on sub-spans).
struct PieceRanges {
  BernsteinPoly<Interval> dx, dy, num, speed2;
};

PieceRanges piece_ranges(const detail::PiecePolys& pp) {
  const detail::RPoly cross = pp.dx * pp.dy.derivative(0) - pp.dy * pp.dx.derivative(0);
  const detail::RPoly num = pp.polynomial ? cross : cross * pp.w * pp.w;
  return {pp.dx.cast<Interval>(), pp.dy.cast<Interval>(), num.cast<Interval>(), (pp.dx * pp.dx + pp.dy * pp.dy).cast<Interval>()};
}


/// A sub-arc of a neighbourhood: a part of one piece, with the interval Bernstein coefficients
/// of its tangent numerator, curvature numerator and squared speed there, and their ranges
/// (the coefficients' hulls).
struct SubArc {
  int piece = 0;
  IV dx, dy, num, speed2;
  Tangent t;
  Interval kappa;
  int depth = 0;
};

IV coefficients_on(const BernsteinPoly<Interval>& p, const Rational& lo, const Rational& hi) {
  if (p.axes().empty()) return p.coefficients();
  return p.restrict_to(p.axes().front().var, lo, hi).coefficients();
}

/// The hull of interval coefficients (entire when one is not finite).
Interval hull_of(const IV& c) {
  Interval h = c.front();
  for (const auto& x : c) {
    if (!x.is_valid()) return Interval::entire();
    h = hull(h, x);
  }
  return h.is_valid() ? h : Interval::entire();
}

void set_ranges(SubArc& a) {
  a.t = {hull_of(a.dx), hull_of(a.dy)};
  const Interval q = hull_of(a.speed2);
  a.kappa = q.is_valid() && q.lower() > 0 ? hull_of(a.num) / (q * sqrt(q)) : Interval::entire();
}

SubArc sub_arc(const PieceRanges& pr, int piece, const Rational& lo, const Rational& hi) {
  SubArc a;
  a.piece = piece;
  a.dx = coefficients_on(pr.dx, lo, hi), a.dy = coefficients_on(pr.dy, lo, hi);
  a.num = coefficients_on(pr.num, lo, hi), a.speed2 = coefficients_on(pr.speed2, lo, hi);
  set_ranges(a);
  return a;
}

/// The two halves of a sub-arc (de Casteljau at 1/2 on every coefficient list, outward rounded).
std::pair<SubArc, SubArc> halves(const SubArc& a) {
  std::pair<SubArc, SubArc> r;
  r.first.piece = r.second.piece = a.piece;
  r.first.depth = r.second.depth = a.depth + 1;
  halve(a.dx, r.first.dx, r.second.dx);
  halve(a.dy, r.first.dy, r.second.dy);
  halve(a.num, r.first.num, r.second.num);
  halve(a.speed2, r.first.speed2, r.second.speed2);
  set_ranges(r.first);
  set_ranges(r.second);
  return r;
}

/// Halvings of one sub-arc in the curvature condition (below its pair budget, any depth is sound).
constexpr int kSubArcHalvings = 30;

/// Approximate turn of a sub-arc's tangent box, in radians (split heuristics only).
double turn_of(const SubArc& a) {
  const double m = std::hypot(a.t.x.mid(), a.t.y.mid());
  if (!(m > 0) || !std::isfinite(m)) return INFINITY;
  return (a.t.x.upper() - a.t.x.lower() + a.t.y.upper() - a.t.y.lower()) / m;
}

/// The pair search of conditions 2 and 2': pairs (robot sub-arc, obstacle sub-arc) on `stack`
/// are accepted by `accept`, or one of the two is halved by `halve(arc, robot_side)` (the robot's
/// when `robot_first` says so and both may still be halved), within `budget` pairs and
/// `max_depth` halvings of one sub-arc. On failure `left` is the pair left over. Any order of
/// halving is sound: the halves of a sub-arc cover it.
template <class Arc, class Accept, class RobotFirst, class Halve>
bool accept_pairs(std::vector<std::pair<Arc, Arc>> stack, std::size_t budget, int max_depth, Accept accept,
                  RobotFirst robot_first, Halve halve, std::pair<Arc, Arc>& left) {
  std::size_t pairs = 0;
  while (!stack.empty()) {
    auto [a, b] = std::move(stack.back());
    stack.pop_back();
    if (accept(a, b)) continue;
    const bool split_a = a.depth < max_depth, split_b = b.depth < max_depth;
    if (++pairs > budget || (!split_a && !split_b)) {
      left = {std::move(a), std::move(b)};
      return false;
    }
    const bool first = split_a && (!split_b || robot_first(a, b));
    auto [l, h] = halve(first ? a : b, first);
    if (first) {
      stack.emplace_back(std::move(l), b);
      stack.emplace_back(std::move(h), std::move(b));
    } else {
      stack.emplace_back(a, std::move(l));
      stack.emplace_back(std::move(a), std::move(h));
    }
  }
  return true;
}

/// Item 2's curvature condition: kappa_robot(u) + kappa_obstacle(v) > 0 is needed only at the pairs (u, v) whose tangents are
/// anti-parallel under some rotation of the set (proofs/rigid_two_contact.md, item 5). Pairs of
/// sub-arcs are accepted when their curvature sum is positive or when cross(R S'(u), D'(v))
/// avoids 0 for all of them (no such pair there); others are halved (de Casteljau at 1/2),
/// the sub-arc with the larger tangent turn first, within `budget` pairs and `max_depth` halvings
/// of a sub-arc. On failure, `bad_r` and `bad_o` are the curvature ranges of the pair left over.
bool curvature_at_parallel_pairs(const std::vector<SubArc>& rs, const std::vector<SubArc>& os, const Interval& cr, const Interval& sr,
                                 std::size_t budget, int max_depth, Interval& bad_r, Interval& bad_o) {
  std::vector<std::pair<SubArc, SubArc>> stack;
  for (const auto& a : rs)
    for (const auto& b : os) stack.emplace_back(a, b);
  auto accept = [&](const SubArc& a, const SubArc& b) {
    const Interval sum = a.kappa + b.kappa;
    if (sum.is_valid() && sum.lower() > 0) return true;
    const Interval rx = cr * a.t.x - sr * a.t.y, ry = sr * a.t.x + cr * a.t.y;
    const Interval cross = rx * b.t.y - ry * b.t.x;
    return cross.is_valid() && !cross.contains_zero();
  };
  std::pair<SubArc, SubArc> left;
  if (accept_pairs(std::move(stack), budget, max_depth, accept,
                   [](const SubArc& a, const SubArc& b) { return turn_of(a) >= turn_of(b); },
                   [](const SubArc& a, bool) { return halves(a); }, left))
    return true;
  bad_r = left.first.kappa, bad_o = left.second.kappa;
  return false;
}

/// A value and its partial derivatives in the rotation entries c and s (forward mode), each
/// enclosed: for the mean-value form of condition 2' in the rotation.
struct CS {
  Interval v, c, s;
  CS() = default;
  CS(const Interval& value, const Interval& dc = Interval(0.0), const Interval& ds = Interval(0.0)) : v(value), c(dc), s(ds) {}
  friend CS operator+(const CS& a, const CS& b) { return {a.v + b.v, a.c + b.c, a.s + b.s}; }
  friend CS operator-(const CS& a, const CS& b) { return {a.v - b.v, a.c - b.c, a.s - b.s}; }
  friend CS operator*(const CS& a, const CS& b) { return {a.v * b.v, a.c * b.v + a.v * b.c, a.s * b.v + a.v * b.s}; }
  friend CS operator/(const CS& a, const CS& b) {
    const Interval q = a.v / b.v;
    return {q, (a.c - q * b.c) / b.v, (a.s - q * b.s) / b.v};
  }
};

/// Derivatives 0..4 along a curve's parameter, each enclosed over one sub-arc (an interval jet).
template <class T>
using JetOf = std::array<T, 5>;

/// Binomial coefficients C(k, j), k <= 4.
constexpr double kBinomial[5][5] = {{1, 0, 0, 0, 0}, {1, 1, 0, 0, 0}, {1, 2, 1, 0, 0}, {1, 3, 3, 1, 0}, {1, 4, 6, 4, 1}};

/// The jet of a / b to order m (Leibniz on a = q b: q_k = (a_k - sum_{j<k} C(k, j) q_j b_{k-j}) / b_0,
/// a pointwise identity, so interval entries give enclosures). Entries above m, and every entry
/// when b_0 may vanish, are invalid.
template <class T>
JetOf<T> jet_quotient(const JetOf<T>& a, const JetOf<T>& b, int m) {
  JetOf<T> q;
  q.fill(T(Interval::invalid()));
  for (int k = 0; k <= m; ++k) {
    T t = a[static_cast<std::size_t>(k)];
    for (int j = 0; j < k; ++j)
      t = t - T(Interval(kBinomial[k][j])) * q[static_cast<std::size_t>(j)] * b[static_cast<std::size_t>(k - j)];
    q[static_cast<std::size_t>(k)] = t / b[0];
  }
  return q;
}

/// The jet of the derivative (one order less).
template <class T>
JetOf<T> jet_derivative(const JetOf<T>& a) {
  return {a[1], a[2], a[3], a[4], T(Interval::invalid())};
}

/// A piece's homogeneous X, Y, W (the Cartesian x, y and 1 for a polynomial piece) and their
/// derivatives to order 4 in the piece's parameter: [coordinate][order], exact, then as intervals.
using PieceJets = std::array<std::array<BernsteinPoly<Interval>, 5>, 3>;

PieceJets piece_jets(const detail::PiecePolys& pp) {
  PieceJets j;
  const detail::RPoly* c[3] = {&pp.x, &pp.y, &pp.w};
  for (std::size_t i = 0; i < 3; ++i) {
    detail::RPoly d = *c[i];
    for (std::size_t k = 0; k < 5; ++k) {
      j[i][k] = d.cast<Interval>();
      if (k < 4) d = d.derivative(0);
    }
  }
  return j;
}

/// A sub-arc for condition 2': the coefficients of PieceJets on it, and after `frame_graph` the
/// range of the frame abscissa x, of its derivative x' in the curve parameter and enclosures of the
/// graph's d^3 y / dx^3 and d^4 y / dx^4.
struct JetArc {
  std::array<std::array<IV, 5>, 3> c;
  int depth = 0;
  Interval x, x1, y3, y4;
};

/// The jet arc of a single point t of a piece (each coefficient list: the value there).
JetArc jet_point(const PieceJets& pj, const Rational& t) {
  JetArc a;
  const std::vector<Interval> at{Interval(t)};
  for (std::size_t i = 0; i < 3; ++i)
    for (std::size_t k = 0; k < 5; ++k) a.c[i][k] = {pj[i][k].axes().empty() ? pj[i][k].coefficients().front() : pj[i][k].evaluate(at)};
  return a;
}

JetArc jet_arc(const PieceJets& pj, const Rational& lo, const Rational& hi) {
  JetArc a;
  for (std::size_t i = 0; i < 3; ++i)
    for (std::size_t k = 0; k < 5; ++k) a.c[i][k] = coefficients_on(pj[i][k], lo, hi);
  return a;
}

std::pair<JetArc, JetArc> halves(const JetArc& a) {
  std::pair<JetArc, JetArc> r;
  r.first.depth = r.second.depth = a.depth + 1;
  for (std::size_t i = 0; i < 3; ++i)
    for (std::size_t k = 0; k < 5; ++k) halve(a.c[i][k], r.first.c[i][k], r.second.c[i][k]);
  return r;
}

/// The frame of condition 2': abscissa along d, ordinate along n = (-d_y, d_x); the rotation and
/// translation of the set (hulls; identity and zero for the obstacle).
struct GraphFrame {
  Interval dx, dy, c, s, tx, ty;
};

/// The graph's third and fourth derivatives (d^k y / dx^k, k = 3, 4) of an arc whose jets of
/// X, Y, W are (hulls of) a.c, rotated by (c, s) and seen in the frame d, n = (-d_y, d_x); x's
/// range in `x0` (without the translation), x' in `x1`. T: Interval, or CS for the partials in c and s.
template <class T>
std::array<T, 2> graph_derivatives(const JetArc& a, const T& c, const T& s, const Interval& dx, const Interval& dy, T* x0, T* x1) {
  JetOf<T> ax, ay, w;
  for (std::size_t k = 0; k < 5; ++k) {
    const T X(hull_of(a.c[0][k])), Y(hull_of(a.c[1][k]));
    const T rx = c * X - s * Y, ry = s * X + c * Y;
    ax[k] = T(dx) * rx + T(dy) * ry;
    ay[k] = T(dx) * ry - T(dy) * rx;
    w[k] = T(hull_of(a.c[2][k]));
  }
  const JetOf<T> x = jet_quotient(ax, w, 4), y = jet_quotient(ay, w, 4);
  if (x0) *x0 = x[0];
  const JetOf<T> dxdt = jet_derivative(x);
  if (x1) *x1 = dxdt[0];
  const JetOf<T> y1 = jet_quotient(jet_derivative(y), dxdt, 3);
  const JetOf<T> y2 = jet_quotient(jet_derivative(y1), dxdt, 2);
  const JetOf<T> y3 = jet_quotient(jet_derivative(y2), dxdt, 1);
  return {y3[0], y3[1] / dxdt[0]};
}

/// The tighter of two enclosures of one quantity (their intersection; either when the other is
/// invalid).
Interval tighter(const Interval& a, const Interval& b) {
  if (!a.is_valid()) return b;
  if (!b.is_valid()) return a;
  const double lo = std::max(a.lower(), b.lower()), hi = std::min(a.upper(), b.upper());
  return lo <= hi ? Interval(lo, hi) : a;  // disjoint cannot happen for two enclosures; keep one
}

/// Fills a.x, a.y3 and a.y4 for the arc moved by the frame's rotation and translation: x = d . P,
/// y = n . P, and d^k y / dx^k from the jets of x(t) and y(t) by d/dx = (1 / x') d/dt (invalid
/// where x' may vanish). Under a rotation set (c, s not points) y3 and y4 are also enclosed by
/// the mean-value form in (c, s) about the box's centre (y(c0, s0) + dy/dc (c - c0) + dy/ds (s - s0),
/// the partials by forward mode over the box), and the tighter enclosure is kept: the direct
/// one widens with every use of c and s.
void frame_graph(JetArc& a, const GraphFrame& f) {
  if (f.c.lower() == f.c.upper() && f.s.lower() == f.s.upper()) {
    Interval x0;
    const auto direct = graph_derivatives<Interval>(a, f.c, f.s, f.dx, f.dy, &x0, &a.x1);
    a.x = x0 + f.dx * f.tx + f.dy * f.ty;
    a.y3 = direct[0];
    a.y4 = direct[1];
    return;
  }
  // Forward mode over the box: its values are the direct enclosures (the same operations).
  CS x0, x1;
  const auto partial = graph_derivatives<CS>(a, CS(f.c, Interval(1.0)), CS(f.s, Interval(0.0), Interval(1.0)), f.dx, f.dy, &x0, &x1);
  a.x = x0.v + f.dx * f.tx + f.dy * f.ty;
  a.x1 = x1.v;
  const Interval c0(f.c.mid()), s0(f.s.mid());
  const auto centre = graph_derivatives<Interval>(a, c0, s0, f.dx, f.dy, nullptr, nullptr);
  for (std::size_t k = 0; k < 2; ++k) {
    const Interval mv = centre[k] + partial[k].c * (f.c - c0) + partial[k].s * (f.s - s0);
    (k == 0 ? a.y3 : a.y4) = tighter(partial[k].v, mv);
  }
}

/// Condition 2''s fourth-derivative test: for every pair of a robot sub-arc a and an obstacle
/// sub-arc b whose x-ranges meet, b.y4 - a.y4 > -theta (theta >= 0; 0 without a knot's jump to
/// weigh). `robot` and `obstacle` are framed (frame_graph with rf, of). Pairs that fail are
/// halved (the sub-arc with the wider y4 first) within `budget` pairs and `max_depth` halvings;
/// on failure `bad` is the difference left over.
bool fourth_derivative_condition(const JetArc& robot, const JetArc& obstacle, const GraphFrame& rf, const GraphFrame& of,
                                 double theta, std::size_t budget, int max_depth, Interval& bad) {
  std::vector<std::pair<JetArc, JetArc>> stack;
  stack.emplace_back(robot, obstacle);
  auto accept = [theta](const JetArc& a, const JetArc& b) {
    if (a.x.is_valid() && b.x.is_valid() && (a.x.upper() < b.x.lower() || b.x.upper() < a.x.lower())) return true;
    const Interval diff = b.y4 - a.y4;
    return diff.is_valid() && diff.lower() > -theta;
  };
  auto width = [](const Interval& i) { return i.is_valid() ? i.upper() - i.lower() : INFINITY; };
  auto halve = [&](const JetArc& a, bool robot_side) {
    auto r = halves(a);
    frame_graph(r.first, robot_side ? rf : of);
    frame_graph(r.second, robot_side ? rf : of);
    return r;
  };
  std::pair<JetArc, JetArc> left;
  if (accept_pairs(std::move(stack), budget, max_depth, accept,
                   [&](const JetArc& a, const JetArc& b) { return width(a.y4) >= width(b.y4); }, halve, left))
    return true;
  bad = left.second.y4 - left.first.y4;
  return false;
}

/// A curve's pieces with what the check needs of them.
struct CurveData {
  bool closed = false;
  Rational period;
  Interval period_i;
  std::vector<RationalBezierPiece> pieces;
  std::vector<detail::PiecePolys> polys;
  std::vector<PieceRanges> ranges;
  std::vector<PieceJets> jets;
  std::vector<Arc> arcs;
  std::vector<Interval> u0, len;
};

CurveData curve_data(const NurbsCurve& c) {
  CurveData d;
  d.closed = c.closed();
  d.period = c.domain_hi() - c.domain_lo();
  d.period_i = Interval(d.period);
  d.pieces = c.bezier_pieces();
  for (const auto& p : d.pieces) {
    d.polys.push_back(detail::piece_polys(p, 0));
    d.ranges.push_back(piece_ranges(d.polys.back()));
    d.jets.push_back(piece_jets(d.polys.back()));
    d.arcs.push_back(arc_of(p));
    d.u0.emplace_back(p.u0);
    d.len.push_back(Interval(p.u1) - Interval(p.u0));
  }
  return d;
}

/// How smoothly two pieces join at their common end (a the end of piece p, b the start of q), in
/// exact arithmetic (P = X / W): 3 when G^3 (tangent, curvature and its arc-length derivative
/// continuous: a graph over any transverse direction is C^3 there), 2 when only G^2
/// (cross(P', P'')^2 |Q'|^6 = cross(Q', Q'')^2 |P'|^6 with equal signs), else 0.
int geometric_continuity(const detail::PiecePolys& p, const Rational& a, const detail::PiecePolys& q, const Rational& b) {
  auto derivs = [](const detail::PiecePolys& pp, const Rational& t) {
    // X, Y, W and their first three derivatives at t, then P', P'' and P''' by the quotient rule.
    std::array<std::array<Rational, 4>, 3> h{};
    const detail::RPoly* c[3] = {&pp.x, &pp.y, &pp.w};
    for (std::size_t i = 0; i < 3; ++i) {
      detail::RPoly d = *c[i];
      for (std::size_t k = 0; k < 4; ++k) {
        h[i][k] = d.axes().empty() ? d.coefficients().front() : detail::value_at(d, t);
        if (k < 3) d = d.derivative(0);
      }
    }
    std::array<std::array<Rational, 2>, 3> out{};  // [order - 1][coordinate]
    const Rational &w = h[2][0], &w1 = h[2][1], &w2 = h[2][2], &w3 = h[2][3];
    for (std::size_t i = 0; i < 2; ++i) {
      const Rational q0 = h[i][0] / w;
      const Rational q1 = (h[i][1] - q0 * w1) / w;
      const Rational q2 = (h[i][2] - Rational(2) * q1 * w1 - q0 * w2) / w;
      const Rational q3 = (h[i][3] - Rational(3) * q2 * w1 - Rational(3) * q1 * w2 - q0 * w3) / w;
      out[0][i] = q1, out[1][i] = q2, out[2][i] = q3;
    }
    return out;
  };
  const auto P = derivs(p, a), Q = derivs(q, b);
  const Rational tp = P[0][0] * Q[0][1] - P[0][1] * Q[0][0], dot = P[0][0] * Q[0][0] + P[0][1] * Q[0][1];
  if (!tp.is_zero() || !(dot > Rational(0))) return 0;
  const Rational cp = P[0][0] * P[1][1] - P[0][1] * P[1][0], cq = Q[0][0] * Q[1][1] - Q[0][1] * Q[1][0];
  const Rational sp = P[0][0] * P[0][0] + P[0][1] * P[0][1], sq = Q[0][0] * Q[0][0] + Q[0][1] * Q[0][1];
  auto sign = [](const Rational& r) { return r.is_zero() ? 0 : (r > Rational(0) ? 1 : -1); };
  if (sign(cp) != sign(cq) || !(cp * cp * sq * sq * sq == cq * cq * sp * sp * sp)) return 0;
  // d kappa / ds = A / |P'|^6 with A = cross(P', P''') |P'|^2 - 3 cross(P', P'') (P' . P'').
  auto big_a = [](const std::array<std::array<Rational, 2>, 3>& d, const Rational& c2, const Rational& s2) {
    const Rational c3 = d[0][0] * d[2][1] - d[0][1] * d[2][0], dot = d[0][0] * d[1][0] + d[0][1] * d[1][1];
    return c3 * s2 - Rational(3) * c2 * dot;
  };
  return big_a(P, cp, sp) * sq * sq * sq == big_a(Q, cq, sq) * sp * sp * sp ? 3 : 2;
}

struct SweptPlacement::Data {
  SweptOptions options;
  CurveData robot;
  using Obstacle = CurveData;
  std::vector<Obstacle> obstacles;

  /// The arcs of a curve in a neighbourhood range: C^1 at the joins (exact), their tangent boxes
  /// and curvature hull. Empty reason: fine. `narrower` is set when the failure is the tangent
  /// turn (a narrower range may pass; a kink or a missed curve stays).
  std::string arc_conditions(const std::vector<RationalBezierPiece>& ps, const std::vector<detail::PiecePolys>& polys,
                             const std::vector<PieceRanges>& ranges, bool periodic, const Rational& period, double lo, double hi, const std::string& what,
                             std::vector<SubArc>& subs, Interval& kappa, bool& narrower) const {
    const std::vector<Span> spans = spans_in(ps, periodic, period, Rational(lo), Rational(hi));
    if (spans.empty()) return what + ": the neighbourhood misses the curve";
    bool any = false;
    for (std::size_t k = 0; k < spans.size(); ++k) {
      const Span& sp = spans[k];
      const detail::PiecePolys& pp = polys[static_cast<std::size_t>(sp.piece)];
      if (k > 0) {
        const Span& prev = spans[k - 1];
        const detail::PiecePolys& pq = polys[static_cast<std::size_t>(prev.piece)];
        const Rational ax = detail::value_at(pq.dx, prev.hi), ay = detail::value_at(pq.dy, prev.hi);
        const Rational bx = detail::value_at(pp.dx, sp.lo), by = detail::value_at(pp.dy, sp.lo);
        const Rational cross = ax * by - ay * bx, dot = ax * bx + ay * by;
        if (!cross.is_zero() || !(dot > Rational(0))) {
          // Named with the size of the kink: data given as JSON numbers (binary doubles) can turn
          // a join that is C^1 in decimal into a kink of about 1e-17 rad.
          char angle[32];
          std::snprintf(angle, sizeof angle, "%.2g", std::atan2(cross.to_double(), dot.to_double()));
          return what + ": the tangent is not continuous at parameter " + format_rational(sp.lo) + " (exactly: it turns by " +
                 angle + " rad from piece " + std::to_string(prev.piece) + " to piece " + std::to_string(sp.piece) +
                 "; exact decimal strings in the scene avoid kinks made by binary rounding)";
        }
      }
      subs.push_back(sub_arc(ranges[static_cast<std::size_t>(sp.piece)], sp.piece, sp.lo, sp.hi));
      kappa = any ? hull(kappa, subs.back().kappa) : subs.back().kappa;
      any = true;
    }
    for (const auto& a : subs)
      for (const auto& b : subs) {
        const Interval d = a.t.x * b.t.x + a.t.y * b.t.y;
        if (!(d.is_valid() && d.lower() > 0)) {
          narrower = true;
          return what + ": its tangent turns by pi/2 or more in the neighbourhood";
        }
      }
    return {};
  }

  /// Condition 2' on a pair neighbourhood whose arcs passed arc_conditions (tr, to); empty: proved.
  /// Each range may hold one knot of its curve where the curve is exactly G^2 (tangent and
  /// curvature continuous: the graph is C^2 there); the height's third derivative must then not
  /// drop across it (proofs/rigid_two_contact.md 5b).
  std::string pair_condition(const SweptNeighbourhood& nb, const Obstacle& ob, const std::vector<SubArc>& tr,
                             const std::vector<SubArc>& to, const Interval& cr, const Interval& sr, const Interval& tx,
                             const Interval& ty) const {
    const std::vector<Span> rs = spans_in(robot.pieces, true, robot.period, Rational(nb.u_lo), Rational(nb.u_hi));
    const std::vector<Span> os = spans_in(ob.pieces, ob.closed, ob.period, Rational(nb.v_lo), Rational(nb.v_hi));
    if (rs.size() > 2 || os.size() > 2 || rs.size() != tr.size() || os.size() != to.size())
      return "more than one knot of a curve lies inside it";
    int join[2] = {3, 3};  // robot, obstacle: 3 = no knot or a G^3 join (h''' continuous)
    for (const auto* sp : {&rs, &os})
      if (sp->size() == 2) {
        const auto& pp = sp == &rs ? robot.polys : ob.polys;
        int& j = join[sp == &rs ? 0 : 1];
        j = geometric_continuity(pp[static_cast<std::size_t>((*sp)[0].piece)], (*sp)[0].hi, pp[static_cast<std::size_t>((*sp)[1].piece)], (*sp)[1].lo);
        if (j < 2) return std::string("the ") + (sp == &rs ? "robot" : "obstacle") + " is not G^2 (curvature continuous) at the knot inside it";
      }
    // The frame: d along the obstacle's tangent at a point `at` of its span `om`. Any fixed
    // direction would do, each is a proof of its own; two are tried: the middle of the longer
    // span, then the middle of the whole range (for contacts merging at a knot in the middle,
    // close to their common tangent). The fourth derivatives depend on the frame.
    const Span& longer = os[os.size() / 2 == 1 && os[0].hi - os[0].lo < os[1].hi - os[1].lo ? 1 : 0];
    std::string first = in_frame(nb, ob, tr, to, rs, os, join, cr, sr, tx, ty, longer, (longer.lo + longer.hi) / Rational(2));
    if (first.empty() || os.size() < 2) return first;
    const Rational half = (os[0].hi - os[0].lo + os[1].hi - os[1].lo) / Rational(2);
    const bool in_first = half <= os[0].hi - os[0].lo;
    const Span& om = os[in_first ? 0 : 1];
    const Rational at = in_first ? os[0].lo + half : os[1].lo + (half - (os[0].hi - os[0].lo));
    if (in_frame(nb, ob, tr, to, rs, os, join, cr, sr, tx, ty, om, at).empty()) return {};
    return first;
  }

  /// pair_condition in the frame of the obstacle's tangent at parameter `at` of span `om`.
  std::string in_frame(const SweptNeighbourhood& nb, const Obstacle& ob, const std::vector<SubArc>& tr, const std::vector<SubArc>& to,
                       const std::vector<Span>& rs, const std::vector<Span>& os, const int join[2], const Interval& cr,
                       const Interval& sr, const Interval& tx, const Interval& ty, const Span& om, const Rational& at) const {
    const detail::PiecePolys& op = ob.polys[static_cast<std::size_t>(om.piece)];
    double dx = detail::value_at(op.dx, at).to_double(), dy = detail::value_at(op.dy, at).to_double();
    const double len = std::hypot(dx, dy);
    if (!(len > 0) || !std::isfinite(len)) return "the obstacle's tangent vanishes at the middle of its range";
    dx /= len, dy /= len;
    const GraphFrame of{Interval(dx), Interval(dy), Interval(1.0), Interval(0.0), Interval(0.0), Interval(0.0)};
    const GraphFrame rf{Interval(dx), Interval(dy), cr, sr, tx, ty};
    for (const auto& b : to) {
      const Interval od = of.dx * b.t.x + of.dy * b.t.y;
      if (!(od.is_valid() && od.lower() > 0)) return "the arcs are not proved graphs over the obstacle's middle tangent";
    }
    for (const auto& a : tr) {
      const Interval rd = of.dx * (cr * a.t.x - sr * a.t.y) + of.dy * (sr * a.t.x + cr * a.t.y);
      if (!(rd.is_valid() && rd.upper() < 0)) return "the arcs are not proved graphs over the obstacle's middle tangent";
    }
    // Across a knot, h''' = g''' - f''' must not drop as x increases: the obstacle runs with x
    // (its later piece is on the right), the robot against it (its earlier piece is).
    auto jump = [&](const CurveData& c, const std::vector<Span>& sp, const GraphFrame& f) {
      JetArc l = jet_point(c.jets[static_cast<std::size_t>(sp[0].piece)], sp[0].hi);
      JetArc r = jet_point(c.jets[static_cast<std::size_t>(sp[1].piece)], sp[1].lo);
      frame_graph(l, f);
      frame_graph(r, f);
      return r.y3 - l.y3;  // later minus earlier
    };
    // Each span of both ranges as a framed jet arc (once: the width, the speeds and the pairs'
    // start use them).
    auto framed = [](const CurveData& c, const std::vector<Span>& sp, const GraphFrame& f) {
      std::vector<JetArc> out;
      for (const auto& p : sp) {
        out.push_back(jet_arc(c.jets[static_cast<std::size_t>(p.piece)], p.lo, p.hi));
        frame_graph(out.back(), f);
      }
      return out;
    };
    const std::vector<JetArc> ra = framed(robot, rs, rf), oa = framed(ob, os, of);
    // The x-range's width W (the common range of the two graphs lies in both hulls).
    auto x_width = [](const std::vector<JetArc>& arcs) -> double {
      Interval h = Interval::invalid();
      for (const auto& a : arcs) {
        if (!a.x.is_valid()) return INFINITY;
        h = h.is_valid() ? hull(h, a.x) : a.x;
      }
      return (Interval(h.upper()) - Interval(h.lower())).upper();
    };
    const double width = std::min(x_width(oa), x_width(ra));
    // A lower bound of the Peano kernel M at the knot of a curve's range (its two spans sp), for
    // contacts whose parameters place the knot at a fraction in [lo, hi] between them:
    // M(x_k) >= 12 t (1 - t) min(t, 1 - t) / W, t = (x_k - x_1) / (x_2 - x_1) (proofs 5b). t comes
    // from the fraction by the mean-value theorem with the speeds |x'| of the two spans; either
    // contact may be the first in x, so the fraction and its complement are both allowed.
    auto kernel_at_knot = [&](const std::vector<JetArc>& arcs, double lo, double hi) {
      if (!(lo <= hi) || !(width > 0) || !std::isfinite(width)) return 0.0;
      const Interval one(1.0);
      const double plo = std::max(0.0, std::min(lo, (one - Interval(hi)).lower()));
      const double phi = std::min(1.0, std::max(hi, (one - Interval(lo)).upper()));
      double m = INFINITY, big = 0;
      for (const auto& a : arcs) {
        if (!a.x1.is_valid() || a.x1.contains_zero()) return 0.0;
        const Interval speed = abs(a.x1);
        m = std::min(m, speed.lower()), big = std::max(big, speed.upper());
      }
      const Interval pl(plo), ph(phi), vm(m), vb(big);
      const double tl = (pl * vm / (pl * vm + (one - pl) * vb)).lower(), th = (ph * vb / (ph * vb + (one - ph) * vm)).upper();
      if (!(tl > 0) || !(th < 1)) return 0.0;
      // g(t) = t (1 - t) min(t, 1 - t) rises to t = 1/2 and falls after: its least value on
      // [tl, th] is at an end.
      auto g = [&](double t) {
        const Interval ti(t), co = one - ti;
        return std::min((ti * co * ti).lower(), (ti * co * co).lower());
      };
      return (Interval(12.0) * Interval(std::min(g(tl), g(th))) / Interval(width)).lower();
    };
    // beta: the jumps' least contribution to 24 [x_1, x_1, x_2, x_2, x] h; the pairs' h'''' must
    // exceed -theta with theta < beta.
    Interval beta(0.0);
    if (join[1] == 2) {
      const Interval j = jump(ob, os, of);
      if (!(j.is_valid() && j.lower() >= 0)) return "the height's third derivative is not proved not to drop across the obstacle's knot";
      beta = beta + Interval(j.lower()) * Interval(std::max(0.0, kernel_at_knot(oa, nb.obstacle_knot_lo, nb.obstacle_knot_hi)));
    }
    if (join[0] == 2) {
      const Interval j = jump(robot, rs, rf);  // h''' gains -(f''' right of the knot - f''' left of it) = this
      if (!(j.is_valid() && j.lower() >= 0)) return "the height's third derivative is not proved not to drop across the robot's knot";
      beta = beta + Interval(j.lower()) * Interval(std::max(0.0, kernel_at_knot(ra, nb.robot_knot_lo, nb.robot_knot_hi)));
    }
    const double theta = beta.lower() > 0 ? 0.875 * beta.lower() : 0.0;
    for (const auto& a : ra)
      for (const auto& b : oa) {
        Interval bad = Interval::invalid();
        if (!fourth_derivative_condition(a, b, rf, of, theta, options.max_curvature_pairs, kSubArcHalvings, bad)) {
          char range[160];
          if (bad.is_valid())
            std::snprintf(range, sizeof range, " (left over: [%.3g, %.3g]", bad.lower(), bad.upper());
          else
            std::snprintf(range, sizeof range, " (left over: not enclosed");
          std::string why = std::string("the height of the obstacle over the robot is not proved to have a positive fourth derivative") + range;
          if (theta > 0) {
            char t[96];
            std::snprintf(t, sizeof t, "; the knots' jumps allow down to %.3g", -theta);
            why += t;
          }
          return why + ")";
        }
      }
    return {};
  }

  bool inside(const Box& b, int k, const std::vector<SweptNeighbourhood>& nbs, const Interval& ru0, const Interval& rlen,
              const Obstacle& ob, const Interval& ou0, const Interval& olen) const {
    const double ulo = (ru0 + Interval(b.r.lo) * rlen).lower(), uhi = (ru0 + Interval(b.r.hi) * rlen).upper();
    const double vlo = (ou0 + Interval(b.o.lo) * olen).lower(), vhi = (ou0 + Interval(b.o.hi) * olen).upper();
    for (const auto& nb : nbs) {
      if (nb.obstacle != k) continue;
      bool u_in = false, v_in = false;
      for (int m = -1; m <= 1 && !u_in; ++m) {
        const Interval sh = robot.period_i * Interval(m);
        u_in = (Interval(ulo) + sh).lower() >= nb.u_lo && (Interval(uhi) + sh).upper() <= nb.u_hi;
      }
      for (int m = -1; m <= 1 && !v_in; ++m) {
        if (m != 0 && !ob.closed) continue;
        const Interval sh = ob.period_i * Interval(m);
        v_in = (Interval(vlo) + sh).lower() >= nb.v_lo && (Interval(vhi) + sh).upper() <= nb.v_hi;
      }
      if (u_in && v_in) return true;
    }
    return false;
  }
};

SweptPlacement::SweptPlacement(const NurbsCurve& robot, const std::vector<NurbsCurve>& obstacles, SweptOptions options) {
  if (!robot.closed()) throw DomainError("swept placement: the robot curve must be closed");
  if (options.max_boxes_per_pair < 1 || options.max_depth < 1 || options.max_depth > 60)
    throw DomainError("swept placement: max_boxes_per_pair must be >= 1 and max_depth in [1, 60]");
  auto d = std::make_unique<Data>();
  d->options = options;
  d->robot = curve_data(robot);
  for (const auto& c : obstacles) d->obstacles.push_back(curve_data(c));
  d_ = std::move(d);
}

SweptPlacement::~SweptPlacement() = default;

SweptResult SweptPlacement::check(const SweptConfiguration& set, const std::vector<SweptNeighbourhood>& nbs) const {
  const Data& d = *d_;
  for (const auto& nb : nbs) {
    if (nb.obstacle < 0 || nb.obstacle >= static_cast<int>(d.obstacles.size()))
      throw DomainError("swept placement: neighbourhood with obstacle " + std::to_string(nb.obstacle) + ", which does not exist");
    if (!(std::isfinite(nb.u_lo) && std::isfinite(nb.u_hi) && std::isfinite(nb.v_lo) && std::isfinite(nb.v_hi)) ||
        !(nb.u_lo < nb.u_hi) || !(nb.v_lo < nb.v_hi))
      throw DomainError("swept placement: a neighbourhood range is empty, inverted or not finite");
  }
  SweptResult res;
  auto fail = [&](std::string why) {
    res.proved = false;
    res.reason = std::move(why);
    return res;
  };
  // 2. The neighbourhoods (exact data, interval ranges).
  const Interval cr = hull(set.c[0], set.c[1]), sr = hull(set.s[0], set.s[1]);
  for (std::size_t i = 0; i < nbs.size(); ++i) {
    const auto& nb = nbs[i];
    const Data::Obstacle& ob = d.obstacles[static_cast<std::size_t>(nb.obstacle)];
    const std::string what = "neighbourhood " + std::to_string(i + 1) + " (obstacle " + std::to_string(nb.obstacle) + ")";
    std::vector<SubArc> tr, to;
    Interval kr, ko;
    std::string why = d.arc_conditions(d.robot.pieces, d.robot.polys, d.robot.ranges, true, d.robot.period, nb.u_lo, nb.u_hi,
                                       what + ", robot arc", tr, kr, res.narrower_may_help);
    if (why.empty())
      why = d.arc_conditions(ob.pieces, ob.polys, ob.ranges, ob.closed, ob.period, nb.v_lo, nb.v_hi, what + ", obstacle arc", to, ko,
                             res.narrower_may_help);
    if (!why.empty()) return fail(why);
    if (nb.pair) {
      why = d.pair_condition(nb, ob, tr, to, cr, sr, hull(set.x[0], set.x[1]), hull(set.y[0], set.y[1]));
      if (!why.empty()) {
        res.narrower_may_help = true;
        return fail(what + ", a pair neighbourhood: " + why);
      }
      continue;
    }
    // The pairs of the neighbourhood's own spans come first (a positive sum of the hulls passes
    // there without a halving); kr and ko only name the hulls in the refusal.
    Interval bad_r = kr, bad_o = ko;
    if (!curvature_at_parallel_pairs(tr, to, cr, sr, d.options.max_curvature_pairs, kSubArcHalvings, bad_r, bad_o)) {
      char range[256];
      std::snprintf(range, sizeof range, " at its pairs of anti-parallel tangents (hulls: robot [%.3g, %.3g], obstacle [%.3g, %.3g]; left over: robot [%.3g, %.3g], obstacle [%.3g, %.3g])",
                    kr.lower(), kr.upper(), ko.lower(), ko.upper(), bad_r.lower(), bad_r.upper(), bad_o.lower(), bad_o.upper());
      res.narrower_may_help = true;
      return fail(what + ": kappa_robot + kappa_obstacle > 0 is not proved" + range);
    }
    for (const auto& a : tr)
      for (const auto& b : to) {
        const Interval dot = (cr * a.t.x - sr * a.t.y) * b.t.x + (sr * a.t.x + cr * a.t.y) * b.t.y;
        if (!(dot.is_valid() && dot.upper() < 0)) {
          res.narrower_may_help = true;
          return fail(what + ": the rotated tangents are not proved anti-parallel over it");
        }
      }
  }
  // 1. Exclusion outside the neighbourhoods.
  Interval::UpwardRounding upward;
  Motion root;
  root.x = set.x, root.y = set.y, root.c = set.c, root.s = set.s;
  const int maxd = d.options.max_depth;
  std::vector<Box> stack;
  for (std::size_t k = 0; k < d.obstacles.size(); ++k) {
    const Data::Obstacle& ob = d.obstacles[k];
    for (std::size_t i = 0; i < d.robot.arcs.size(); ++i)
      for (std::size_t j = 0; j < ob.arcs.size(); ++j) {
        stack.clear();
        stack.push_back({root, d.robot.arcs[i], ob.arcs[j]});
        std::size_t boxes = 0;
        while (!stack.empty()) {
          Box b = std::move(stack.back());
          stack.pop_back();
          ++boxes;
          if (d.inside(b, static_cast<int>(k), nbs, d.robot.u0[i], d.robot.len[i], ob, ob.u0[j], ob.len[j])) continue;
          if (excluded(b)) continue;
          if (boxes > d.options.max_boxes_per_pair) {
            res.boxes += boxes;
            return fail("the exclusion of robot piece " + std::to_string(i) + " against obstacle " + std::to_string(k) +
                        " piece " + std::to_string(j) + " hit its box budget");
          }
          double rad = 0;
          const double er = b.r.depth < maxd ? extent(b.r, &rad) : -1;
          const double eo = b.o.depth < maxd ? extent(b.o) : -1;
          const double ep = b.p.depth < maxd ? std::abs(b.p.x[1].mid() - b.p.x[0].mid()) +
                                                   std::abs(b.p.y[1].mid() - b.p.y[0].mid()) +
                                                   (std::abs(b.p.c[1].mid() - b.p.c[0].mid()) +
                                                    std::abs(b.p.s[1].mid() - b.p.s[0].mid())) * (rad + 1e-300)
                                             : -1;
          if (er < 0 && eo < 0 && ep < 0) {
            res.boxes += boxes;
            return fail("robot piece " + std::to_string(i) + " may meet obstacle " + std::to_string(k) + " piece " +
                        std::to_string(j) + " outside the neighbourhoods (a box could not be excluded)");
          }
          if (ep >= er && ep >= eo) {
            auto [l, h] = split(b.p);
            stack.push_back({std::move(l), b.r, b.o});
            stack.push_back({std::move(h), std::move(b.r), std::move(b.o)});
          } else if (er >= eo) {
            auto [l, h] = split(b.r);
            stack.push_back({b.p, std::move(l), b.o});
            stack.push_back({std::move(b.p), std::move(h), std::move(b.o)});
          } else {
            auto [l, h] = split(b.o);
            stack.push_back({b.p, b.r, std::move(l)});
            stack.push_back({std::move(b.p), std::move(b.r), std::move(h)});
          }
        }
        res.boxes += boxes;
      }
  }
  res.proved = true;
  return res;
}

}  // namespace kc
