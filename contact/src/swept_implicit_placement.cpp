#include "kcontact/contact/swept_implicit_placement.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "kcontact/kernel/error.hpp"
#include "piece_polys.hpp"

namespace kc {

namespace {

using IPoly = BernsteinPoly<Interval>;
constexpr int kP = 0, kV = 1;  // the unknowns: the segment parameter p, the obstacle parameter v

using RPoly = BernsteinPoly<Rational>;

RPoly d_dv(const RPoly& q) { return q.depends_on(kV) ? q.derivative(kV) : RPoly::constant(Rational(0)); }

/// The exact value at v of a polynomial in unknown kV (detail::value_at takes unknown 0 only).
Rational value_at(const RPoly& q, const Rational& v) {
  return q.depends_on(kV) ? q.evaluate({Rational(0), v}) : q.coefficients().front();
}

/// An obstacle piece in v (unknown kV over its knot span): numerators X, Y and denominator W,
/// the tangent numerators T = (X'W - XW', Y'W - YW') = W^2 D' and the second-derivative
/// numerators K = T'W - 2TW' = W^3 D'' (exact, and in intervals).
struct Piece {
  Rational u0, u1;
  std::array<RPoly, 2> t;
  IPoly x, y, w, tx, ty, kx, ky;
};

Piece piece_of(const RationalBezierPiece& p) {
  const auto h = p.to_bernstein<Rational>(kV);
  Piece out;
  out.u0 = p.u0, out.u1 = p.u1;
  const RPoly w1 = d_dv(h[2]);
  for (std::size_t i = 0; i < 2; ++i) out.t[i] = d_dv(h[i]) * h[2] - h[i] * w1;
  const RPoly kx = d_dv(out.t[0]) * h[2] - (out.t[0] * w1).scale(Rational(2));
  const RPoly ky = d_dv(out.t[1]) * h[2] - (out.t[1] * w1).scale(Rational(2));
  out.x = h[0].cast<Interval>(), out.y = h[1].cast<Interval>(), out.w = h[2].cast<Interval>();
  out.tx = out.t[0].cast<Interval>(), out.ty = out.t[1].cast<Interval>();
  out.kx = kx.cast<Interval>(), out.ky = ky.cast<Interval>();
  return out;
}

using detail::range_on;

/// One piece under the configuration set: g and the robot-box polynomials, in (p, v).
struct View {
  IPoly g;
  std::array<IPoly, 4> inbox;
};

IPoly linear_in_p(const std::array<Interval, 2>& e) {
  return IPoly({BernsteinAxis{kP, 1, Rational(0), Rational(1)}}, {e[0], e[1]});
}

/// How much q's coefficients vary along unknown var (sum of the midpoints' differences).
double variation(const IPoly& q, int var) {
  const int a = q.axis_of(var);
  if (a < 0) return 0;
  const auto& axes = q.axes();
  std::size_t stride = 1;
  for (std::size_t k = axes.size(); k-- > static_cast<std::size_t>(a) + 1;) stride *= static_cast<std::size_t>(axes[k].degree) + 1;
  const std::size_t n = static_cast<std::size_t>(axes[static_cast<std::size_t>(a)].degree) + 1;
  const auto& c = q.coefficients();
  double v = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if ((i / stride) % n == n - 1) continue;
    const double d = std::abs(c[i + stride].mid() - c[i].mid());
    v += std::isfinite(d) ? d : INFINITY;
  }
  return v;
}

/// A piece of an obstacle inside a neighbourhood range: exact sub-range [lo, hi] of piece
/// `piece`, ordered along the range (key = position in the unshifted range).
struct Part {
  int piece = 0;
  Rational lo, hi, key;
};

}  // namespace

struct SweptImplicitPlacement::Data {
  SweptOptions options;
  ImplicitRobotSlice robot;
  int degree = 1;
  double radius = 0;  ///< bounds |robot point|: the box's largest |coordinate| times sqrt 2
  static constexpr int kHalvings = 30;  ///< a box of the neighbourhood conditions is halved at most 2 kHalvings times
  struct Curve {
    bool closed = false;
    Rational period;
    std::vector<Piece> pieces;
  };
  std::vector<Curve> obstacles;

  View view(const Piece& pc, const SweptConfiguration& set) const {
    const IPoly &X = pc.x, &Y = pc.y, &W = pc.w;
    const IPoly xp = linear_in_p(set.x), yp = linear_in_p(set.y), cp = linear_in_p(set.c), sp = linear_in_p(set.s);
    const IPoly dx = X - W * xp, dy = Y - W * yp;
    const IPoly P = cp * dx + sp * dy, Q = cp * dy - sp * dx;
    const auto d = static_cast<std::size_t>(degree);
    std::vector<IPoly> pp{IPoly::constant(Interval(1.0))}, qp = pp, wp = pp;
    for (std::size_t k = 1; k <= d; ++k) {
      pp.push_back(pp.back() * P);
      qp.push_back(qp.back() * Q);
      wp.push_back(wp.back() * W);
    }
    IPoly g = IPoly::constant(Interval(0.0));
    for (const auto& t : robot.terms) {
      if (t.c.is_zero()) continue;
      const auto i = static_cast<std::size_t>(t.i), j = static_cast<std::size_t>(t.j);
      const Interval c(t.c);
      g = g + (pp[i] * qp[j] * wp[d - i - j]).scale(c);
    }
    View v;
    v.g = std::move(g);
    const auto& b = robot.box;
    v.inbox = {P - W.scale(Interval(b[0])), Q - W.scale(Interval(b[1])), W.scale(Interval(b[2])) - P, W.scale(Interval(b[3])) - Q};
    return v;
  }

  /// F's gradient and Hessian (F_X, F_Y, F_XX, F_XY, F_YY) over a box of robot points.
  std::array<Interval, 5> derivatives(const Interval& X, const Interval& Y) const {
    std::array<Interval, 5> out;
    out.fill(Interval(0.0));
    auto pw = [](const Interval& a, int n) {
      Interval r(1.0);
      for (int k = 0; k < n; ++k) r = r * a;
      return r;
    };
    for (const auto& t : robot.terms) {
      const Interval c(t.c);
      if (t.i >= 1) out[0] = out[0] + c * Interval(static_cast<double>(t.i)) * pw(X, t.i - 1) * pw(Y, t.j);
      if (t.j >= 1) out[1] = out[1] + c * Interval(static_cast<double>(t.j)) * pw(X, t.i) * pw(Y, t.j - 1);
      if (t.i >= 2) out[2] = out[2] + c * Interval(static_cast<double>(t.i * (t.i - 1))) * pw(X, t.i - 2) * pw(Y, t.j);
      if (t.i >= 1 && t.j >= 1) out[3] = out[3] + c * Interval(static_cast<double>(t.i * t.j)) * pw(X, t.i - 1) * pw(Y, t.j - 1);
      if (t.j >= 2) out[4] = out[4] + c * Interval(static_cast<double>(t.j * (t.j - 1))) * pw(X, t.i) * pw(Y, t.j - 2);
    }
    return out;
  }

  /// What local() gives on a box: the enclosure asked for and an upper bound of the obstacle's
  /// speed |D'| over the box's v range (for the choice of the axis to halve).
  struct LocalValue {
    Interval value;
    double speed = 0;
  };

  /// On a box (p in [pl, ph] of the set, v in [lo, hi] of piece pc), with h(v) = F(L(v)) and
  /// L = R^T (D - T) the obstacle point in the robot's frame, the enclosure `which` of
  ///   0: W^2 h'  = grad F . R^T T,
  ///   1: W^4 h'' = (R^T T)^T Hess F (R^T T) + W grad F . R^T K,
  ///   2: cross(grad F, R^T T)  (< 0: the robot's counter-clockwise tangent opposes D'),
  /// all by positive factors (interval arithmetic on the ranges of the exact numerators).
  LocalValue local(const Piece& pc, const Rational& lo, const Rational& hi, const SweptConfiguration& set, double pl,
                   double ph, std::size_t which) const {
    // (1 - p) e0 + p e1 is linear in p: over [pl, ph] it lies between its values at the ends.
    auto at = [&](const std::array<Interval, 2>& e) {
      auto point = [&](double p) { return (Interval(1.0) - Interval(p)) * e[0] + Interval(p) * e[1]; };
      return hull(point(pl), point(ph));
    };
    const Interval x = at(set.x), y = at(set.y), c = at(set.c), sn = at(set.s);
    const Interval w = range_on(pc.w, lo, hi);
    const Interval dx = range_on(pc.x, lo, hi) / w - x, dy = range_on(pc.y, lo, hi) / w - y;
    const Interval LX = c * dx + sn * dy, LY = c * dy - sn * dx;
    const Interval tx = range_on(pc.tx, lo, hi), ty = range_on(pc.ty, lo, hi);
    const Interval ux = c * tx + sn * ty, uy = c * ty - sn * tx;  // R^T T
    const auto f = derivatives(LX, LY);
    LocalValue out;
    out.speed = (sqrt(square(tx) + square(ty)) / square(w)).upper();
    if (which == 0) {
      out.value = f[0] * ux + f[1] * uy;
    } else if (which == 1) {
      const Interval kx = range_on(pc.kx, lo, hi), ky = range_on(pc.ky, lo, hi);
      const Interval vx = c * kx + sn * ky, vy = c * ky - sn * kx;  // R^T K
      out.value = f[2] * square(ux) + Interval(2.0) * f[3] * ux * uy + f[4] * square(uy) + w * (f[0] * vx + f[1] * vy);
    } else {
      out.value = f[0] * uy - f[1] * ux;
    }
    return out;
  }

  /// Enclosure `which` of local() has sign `want` on [0, 1] x [lo, hi], proved by halving p or v
  /// (the one with the larger spatial extent) up to `budget` boxes.
  bool signed_local(const Piece& pc, const Rational& lo, const Rational& hi, const SweptConfiguration& set, std::size_t which,
                    Sign3 want, std::size_t budget) const {
    struct Item {
      double pl, ph;
      Rational vl, vh;
      int depth;
    };
    std::vector<Item> stack{{0.0, 1.0, lo, hi, 0}};
    double motion = std::abs(set.x[1].mid() - set.x[0].mid()) + std::abs(set.y[1].mid() - set.y[0].mid()) +
                    (std::abs(set.c[1].mid() - set.c[0].mid()) + std::abs(set.s[1].mid() - set.s[0].mid())) * radius;
    std::size_t used = 0;
    while (!stack.empty()) {
      const Item it = stack.back();
      stack.pop_back();
      const LocalValue lv = local(pc, it.vl, it.vh, set, it.pl, it.ph, which);
      const Interval& e = lv.value;
      if (e.is_valid() && (want == Sign3::Positive ? e.lower() > 0 : e.upper() < 0)) continue;
      if (++used > budget || it.depth >= 2 * kHalvings) return false;
      const double ev = lv.speed * (it.vh - it.vl).to_double(), ep = motion * (it.ph - it.pl);
      if (ep > ev) {
        const double m = 0.5 * (it.pl + it.ph);
        stack.push_back({it.pl, m, it.vl, it.vh, it.depth + 1});
        stack.push_back({m, it.ph, it.vl, it.vh, it.depth + 1});
      } else {
        const Rational m = (it.vl + it.vh) / Rational(2);
        stack.push_back({it.pl, it.ph, it.vl, m, it.depth + 1});
        stack.push_back({it.pl, it.ph, m, it.vh, it.depth + 1});
      }
    }
    return true;
  }

  std::vector<Part> parts(const Curve& c, const Rational& lo, const Rational& hi) const {
    std::vector<Part> out;
    for (int m = -1; m <= 1; ++m) {
      if (m != 0 && !c.closed) continue;
      const Rational a = lo + Rational(m) * c.period, b = hi + Rational(m) * c.period;
      for (std::size_t i = 0; i < c.pieces.size(); ++i) {
        const Rational l = std::max(a, c.pieces[i].u0), h = std::min(b, c.pieces[i].u1);
        if (l < h) out.push_back({static_cast<int>(i), l, h, l - Rational(m) * c.period});
      }
    }
    std::sort(out.begin(), out.end(), [](const Part& x, const Part& y) { return x.key < y.key; });
    return out;
  }
};

SweptImplicitPlacement::SweptImplicitPlacement(const ImplicitRobotSlice& robot, const std::vector<NurbsCurve>& obstacles,
                                               SweptOptions options) {
  if (robot.degree() < 1) throw DomainError("swept placement: the implicit robot's polynomial must have degree >= 1");
  if (!(robot.box[0] < robot.box[2]) || !(robot.box[1] < robot.box[3]))
    throw DomainError("swept placement: the implicit robot's box is empty");
  if (options.max_boxes_per_pair < 1 || options.max_depth < 1 || options.max_depth > 60)
    throw DomainError("swept placement: max_boxes_per_pair must be >= 1 and max_depth in [1, 60]");
  auto d = std::make_unique<Data>();
  d->options = options;
  d->robot = robot;
  d->degree = robot.degree();
  for (const auto& b : robot.box) d->radius = std::max(d->radius, std::abs(b.to_double()) * std::sqrt(2.0));
  for (const auto& o : obstacles) {
    Data::Curve c;
    c.closed = o.closed();
    c.period = o.domain_hi() - o.domain_lo();
    for (const auto& p : o.bezier_pieces()) c.pieces.push_back(piece_of(p));
    d->obstacles.push_back(std::move(c));
  }
  d_ = std::move(d);
}

SweptImplicitPlacement::~SweptImplicitPlacement() = default;

SweptResult SweptImplicitPlacement::check(const SweptConfiguration& set,
                                          const std::vector<SweptImplicitNeighbourhood>& nbs) const {
  const Data& d = *d_;
  for (const auto& nb : nbs) {
    if (nb.obstacle < 0 || nb.obstacle >= static_cast<int>(d.obstacles.size()))
      throw DomainError("swept placement: neighbourhood with obstacle " + std::to_string(nb.obstacle) + ", which does not exist");
    if (nb.piece < 0 || nb.piece >= static_cast<int>(d.obstacles[static_cast<std::size_t>(nb.obstacle)].pieces.size()))
      throw DomainError("swept placement: neighbourhood with piece " + std::to_string(nb.piece) + " of obstacle " +
                        std::to_string(nb.obstacle) + ", which does not exist");
    if (!(std::isfinite(nb.v_lo) && std::isfinite(nb.v_hi)) || !(nb.v_lo < nb.v_hi))
      throw DomainError("swept placement: a neighbourhood range is empty, inverted or not finite");
  }
  SweptResult res;
  auto fail = [&](std::string why) {
    res.proved = false;
    res.reason = std::move(why);
    return res;
  };
  // The pieces under the set, computed when first needed.
  std::vector<std::vector<std::optional<View>>> views(d.obstacles.size());
  for (std::size_t k = 0; k < d.obstacles.size(); ++k) views[k].resize(d.obstacles[k].pieces.size());
  auto view = [&](std::size_t k, std::size_t j) -> const View& {
    auto& v = views[k][j];
    if (!v) v = d.view(d.obstacles[k].pieces[j], set);
    return *v;
  };
  const std::size_t budget = std::max<std::size_t>(1, d.options.max_curvature_pairs);
  const int maxd = d.options.max_depth;

  // 2. The neighbourhoods.
  std::vector<std::array<Rational, 2>> ranges;
  for (std::size_t i = 0; i < nbs.size(); ++i) {
    const auto& nb = nbs[i];
    const auto k = static_cast<std::size_t>(nb.obstacle);
    const Data::Curve& c = d.obstacles[k];
    const std::string what = "neighbourhood " + std::to_string(i + 1) + " (obstacle " + std::to_string(nb.obstacle) + ")";
    ranges.push_back({Rational(nb.v_lo), Rational(nb.v_hi)});
    const std::vector<Part> ps = d.parts(c, ranges.back()[0], ranges.back()[1]);
    std::size_t at = ps.size();
    for (std::size_t j = 0; j < ps.size(); ++j)
      if (ps[j].piece == nb.piece) {
        if (at != ps.size()) return fail(what + ": the range meets its contact piece twice");
        at = j;
      }
    if (at == ps.size()) return fail(what + ": the range misses its contact piece");
    {
      const Part& pt = ps[at];
      const Piece& pc = c.pieces[static_cast<std::size_t>(pt.piece)];
      if (!d.signed_local(pc, pt.lo, pt.hi, set, 1, Sign3::Positive, budget)) {
        res.narrower_may_help = true;
        return fail(what + ": h'' > 0 for h = F(obstacle point in the robot's frame) (the obstacle bends less towards the robot than the robot's boundary) is not proved");
      }
      if (!d.signed_local(pc, pt.lo, pt.hi, set, 2, Sign3::Negative, budget)) {
        res.narrower_may_help = true;
        return fail(what + ": the robot's and the obstacle's tangents are not proved opposed over it");
      }
    }
    // Outwards from the contact part, in both directions: h grows away from it. Each part is
    // monotone (h' of the sign away from the contact; h starts >= 0 at the knot, the same point
    // as the part before), or convex (h'' > 0) with the curve tangent-continuous at the knot into
    // it, exactly and in the same sense, so that h' starts with the sign the part before ended
    // with (times the positive ratio of the speeds).
    for (const int dir : {1, -1}) {
      std::size_t last = at;
      for (std::size_t j = at + static_cast<std::size_t>(dir); j < ps.size(); j += static_cast<std::size_t>(dir)) {
        const Part& pt = ps[j];
        const Part& pv = ps[last];
        const Piece& pc = c.pieces[static_cast<std::size_t>(pt.piece)];
        const Piece& pp = c.pieces[static_cast<std::size_t>(pv.piece)];
        // Monotone: h starts >= 0 at the knot (the same point as the part before) and grows.
        const Sign3 grow = dir > 0 ? Sign3::Positive : Sign3::Negative;
        if (!d.signed_local(pc, pt.lo, pt.hi, set, 0, grow, budget)) {
          // Convex: needs the slope's sign carried over the knot (tangent-continuous there).
          const Rational kp = dir > 0 ? pv.hi : pv.lo, kn = dir > 0 ? pt.lo : pt.hi;
          const Rational ax = value_at(pp.t[0], kp), ay = value_at(pp.t[1], kp), bx = value_at(pc.t[0], kn), by = value_at(pc.t[1], kn);
          if (!(ax * by - ay * bx).is_zero() || !(ax * bx + ay * by > Rational(0)))
            return fail(what + ": h does not grow in piece " + std::to_string(pt.piece) +
                        " and the obstacle is not tangent-continuous at the knot into it");
          if (!d.signed_local(pc, pt.lo, pt.hi, set, 1, Sign3::Positive, budget)) {
            res.narrower_may_help = true;
            return fail(what + ": h is not proved to grow away from the contact piece in piece " + std::to_string(pt.piece));
          }
        }
        last = j;
      }
    }
  }

  // 1. Exclusion outside the neighbourhoods (interval work only: the rounding mode is set once).
  Interval::UpwardRounding upward;
  struct Box {
    IPoly g;
    std::array<IPoly, 4> inbox;
    Rational vlo, vhi;
    int dp = 0, dv = 0;
  };
  auto inside = [&](int k, const Rational& lo, const Rational& hi) {
    const Data::Curve& c = d.obstacles[static_cast<std::size_t>(k)];
    for (std::size_t i = 0; i < nbs.size(); ++i) {
      if (nbs[i].obstacle != k) continue;
      for (int m = -1; m <= 1; ++m) {
        if (m != 0 && !c.closed) continue;
        const Rational sh = Rational(m) * c.period;
        if (lo + sh >= ranges[i][0] && hi + sh <= ranges[i][1]) return true;
      }
    }
    return false;
  };
  auto excluded = [](const Box& b) {
    if (b.g.sign() == Sign3::Positive) return true;
    for (const auto& q : b.inbox)
      if (q.sign() == Sign3::Negative) return true;
    return false;
  };
  std::vector<Box> stack;
  for (std::size_t k = 0; k < d.obstacles.size(); ++k)
    for (std::size_t j = 0; j < d.obstacles[k].pieces.size(); ++j) {
      const Piece& pc = d.obstacles[k].pieces[j];
      if (inside(static_cast<int>(k), pc.u0, pc.u1)) continue;
      const View& v = view(k, j);
      stack.clear();
      stack.push_back({v.g, v.inbox, pc.u0, pc.u1, 0, 0});
      std::size_t boxes = 0;
      while (!stack.empty()) {
        Box b = std::move(stack.back());
        stack.pop_back();
        ++boxes;
        if (inside(static_cast<int>(k), b.vlo, b.vhi) || excluded(b)) continue;
        if (boxes > d.options.max_boxes_per_pair) {
          res.boxes += boxes;
          return fail("the exclusion of obstacle " + std::to_string(k) + " piece " + std::to_string(j) + " hit its box budget");
        }
        const double vp = b.dp < maxd ? variation(b.g, kP) : -1, vv = b.dv < maxd ? variation(b.g, kV) : -1;
        if (vp <= 0 && vv <= 0) {
          res.boxes += boxes;
          return fail("obstacle " + std::to_string(k) + " piece " + std::to_string(j) +
                      " may enter the robot outside the neighbourhoods (a box could not be excluded)");
        }
        const int var = vp >= vv ? kP : kV;
        Rational at;
        if (var == kV) {
          at = (b.vlo + b.vhi) / Rational(2);
        } else {
          const auto& ax = b.g.axes()[static_cast<std::size_t>(b.g.axis_of(kP))];
          at = (ax.lo + ax.hi) / Rational(2);
        }
        Box l, h;
        auto [gl, gh] = b.g.subdivide(var, at);
        l.g = std::move(gl), h.g = std::move(gh);
        for (std::size_t e = 0; e < 4; ++e) {
          auto [il, ih] = b.inbox[e].subdivide(var, at);
          l.inbox[e] = std::move(il), h.inbox[e] = std::move(ih);
        }
        l.vlo = b.vlo, l.vhi = b.vhi, h.vlo = b.vlo, h.vhi = b.vhi;
        if (var == kV) l.vhi = at, h.vlo = at;
        l.dp = h.dp = b.dp + (var == kP);
        l.dv = h.dv = b.dv + (var == kV);
        stack.push_back(std::move(l));
        stack.push_back(std::move(h));
      }
      res.boxes += boxes;
    }
  res.proved = true;
  return res;
}

}  // namespace kc
