#include "robot_arcs.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>

#include "kcontact/kernel/interval.hpp"
#include "piece_polys.hpp"

namespace kc::detail {
namespace {

using IPoly = BernsteinPoly<Interval>;
using RBox = std::vector<std::pair<Rational, Rational>>;

/// +1 / -1 when the univariate (or constant) exact polynomial has that strict sign on [lo, hi]
/// (bisected up to `depth` times), 0 when not shown.
int strict_sign(const RPoly& p, const Rational& lo, const Rational& hi, int depth) {
  const RPoly q = p.axes().empty() ? p : p.restrict_to(p.axes().front().var, lo, hi);
  const auto r = q.range();
  if (r.lo > Rational(0)) return 1;
  if (r.hi < Rational(0)) return -1;
  if (depth == 0 || p.axes().empty()) return 0;
  const Rational mid = (lo + hi) / Rational(2);
  const int a = strict_sign(p, lo, mid, depth - 1);
  return a != 0 && strict_sign(p, mid, hi, depth - 1) == a ? a : 0;
}

/// The slice's F with coordinate `fixed` (0: x, 1: y) set to `value`, as a polynomial in the
/// other coordinate on [lo, hi] (exact).
RPoly side_poly(const ImplicitRobotSlice& r, int fixed, const Rational& value, const Rational& lo, const Rational& hi) {
  const int free = 1 - fixed;
  std::vector<MonomialTerm<Rational>> terms;
  for (const auto& t : r.terms) {
    if (t.c.is_zero()) continue;
    const int ef = fixed == 0 ? t.i : t.j, eo = fixed == 0 ? t.j : t.i;
    Rational c = t.c;
    for (int e = 0; e < ef; ++e) c = c * value;
    terms.push_back({{eo}, c});
  }
  if (terms.empty()) return RPoly::constant(Rational(0));
  return RPoly::from_monomials({free}, {{lo, hi}}, terms);
}

}  // namespace

bool certify_robot_arc(const ImplicitRobotSlice& r, const RobotArc& arc, std::size_t max_nodes, std::size_t* used) {
  std::size_t count = 100;  // the exact products below count as a hundred boxes
  struct Count {
    std::size_t& n;
    std::size_t* out;
    ~Count() {
      if (out) *out += n;
    }
  } report{count, used};
  const auto& R = arc.rect;
  if (!(R[0] < R[2]) || !(R[1] < R[3]) || (!arc.convex && !(arc.bound > Rational(0))) || (arc.axis != 0 && arc.axis != 1))
    return false;
  const int along = arc.axis, across = 1 - arc.axis;
  const Rational a_lo = R[static_cast<std::size_t>(along)], a_hi = R[static_cast<std::size_t>(along) + 2];
  const Rational c_lo = R[static_cast<std::size_t>(across)], c_hi = R[static_cast<std::size_t>(across) + 2];
  // The long sides: F of one strict sign on the near side, the opposite on the far side.
  const int s_lo = strict_sign(side_poly(r, across, c_lo, a_lo, a_hi), a_lo, a_hi, 8);
  const int s_hi = strict_sign(side_poly(r, across, c_hi, a_lo, a_hi), a_lo, a_hi, 8);
  if (s_lo == 0 || s_hi != -s_lo) return false;
  const int sigma = -s_lo;  // the sign of F's derivative across the axis wherever F = 0

  const RBox box{{R[0], R[2]}, {R[1], R[3]}};
  std::vector<MonomialTerm<Rational>> terms;
  for (const auto& t : r.terms)
    if (!t.c.is_zero()) terms.push_back({{t.i, t.j}, t.c});
  if (terms.empty()) return false;
  const RPoly f = RPoly::from_monomials({0, 1}, box, terms);
  const RPoly fx = f.derivative(0), fy = f.derivative(1);
  const RPoly fxx = fx.derivative(0), fxy = fx.derivative(1), fyy = fy.derivative(1);
  const RPoly n = fy * fy * fxx - (fx * fy * fxy).scale(Rational(2)) + fx * fx * fyy;
  const RPoly g = fx * fx + fy * fy;
  // The concave bound; for a convex arc a placeholder that is never tested.
  const RPoly m = arc.convex ? RPoly::constant(Rational(1)) : (g * g * g).scale(arc.bound * arc.bound) - n * n;

  struct Node {
    std::array<IPoly, 4> p;  // F, F across, N, M
    RBox box;
    int depth;
  };
  std::vector<Node> stack;
  stack.push_back({{f.cast<Interval>(), (across == 1 ? fy : fx).cast<Interval>(), n.cast<Interval>(), m.cast<Interval>()},
                   box,
                   0});
  const double w0 = (R[2] - R[0]).to_double(), h0 = (R[3] - R[1]).to_double();
  const Interval::UpwardRounding upward;
  while (!stack.empty()) {
    Node nd = std::move(stack.back());
    stack.pop_back();
    if (++count > max_nodes) return false;
    const Interval rf = coefficient_hull(nd.p[0]);
    if (rf.is_valid() && (rf.lower() > 0 || rf.upper() < 0)) continue;  // no point of the curve
    const Interval rd = coefficient_hull(nd.p[1]), rn = coefficient_hull(nd.p[2]), rm = coefficient_hull(nd.p[3]);
    const bool across_ok = rd.is_valid() && (sigma > 0 ? rd.lower() > 0 : rd.upper() < 0);
    const bool turn_ok = rn.is_valid() && (arc.convex ? rn.lower() >= 0 : rn.upper() <= 0 && rm.is_valid() && rm.lower() > 0);
    if (across_ok && turn_ok) continue;
    if (nd.depth >= 40) return false;
    const double wx = (nd.box[0].second - nd.box[0].first).to_double() / w0;
    const double wy = (nd.box[1].second - nd.box[1].first).to_double() / h0;
    const int var = wx >= wy ? 0 : 1;
    const Rational mid = (nd.box[static_cast<std::size_t>(var)].first + nd.box[static_cast<std::size_t>(var)].second) / Rational(2);
    Node left{{}, nd.box, nd.depth + 1}, right{{}, nd.box, nd.depth + 1};
    left.box[static_cast<std::size_t>(var)].second = mid;
    right.box[static_cast<std::size_t>(var)].first = mid;
    for (std::size_t k = 0; k < 4; ++k) {
      if (nd.p[k].depends_on(var)) {
        auto pr = nd.p[k].subdivide(var, mid);
        left.p[k] = std::move(pr.first);
        right.p[k] = std::move(pr.second);
      } else {
        left.p[k] = nd.p[k];
        right.p[k] = nd.p[k];
      }
    }
    stack.push_back(std::move(left));
    stack.push_back(std::move(right));
  }
  return true;
}

std::vector<RobotArc> find_robot_arcs(const ImplicitRobotSlice& r) {
  std::vector<RobotArc> out;
  if (r.degree() < 2) return out;
  const double bx0 = r.box[0].to_double(), by0 = r.box[1].to_double();
  const double bx1 = r.box[2].to_double(), by1 = r.box[3].to_double();
  const double scale = std::max(bx1 - bx0, by1 - by0);
  if (!(scale > 0) || !std::isfinite(scale)) return out;
  constexpr int kGrid = 96;
  const double gx = (bx1 - bx0) / kGrid, gy = (by1 - by0) / kGrid;
  auto cell_of = [&](double x, double y) {
    const int i = std::clamp(static_cast<int>((x - bx0) / gx), 0, kGrid - 1);
    const int j = std::clamp(static_cast<int>((y - by0) / gy), 0, kGrid - 1);
    return i * kGrid + j;
  };
  // Boundary points: sign changes of F along the edges of a grid, refined by bisection.
  std::vector<std::array<double, 2>> starts;
  auto refine = [&](std::array<double, 2> p, std::array<double, 2> q) {
    const bool neg = r.value(p[0], p[1]) < 0;
    for (int it = 0; it < 60; ++it) {
      const std::array<double, 2> m{(p[0] + q[0]) / 2, (p[1] + q[1]) / 2};
      ((r.value(m[0], m[1]) < 0) == neg ? p : q) = m;
    }
    return p;
  };
  for (int i = 0; i <= kGrid; ++i)
    for (int j = 0; j <= kGrid; ++j) {
      const std::array<double, 2> p{bx0 + gx * i, by0 + gy * j};
      const bool neg = r.value(p[0], p[1]) < 0;
      if (i < kGrid && (r.value(p[0] + gx, p[1]) < 0) != neg) starts.push_back(refine(p, {p[0] + gx, p[1]}));
      if (j < kGrid && (r.value(p[0], p[1] + gy) < 0) != neg) starts.push_back(refine(p, {p[0], p[1] + gy}));
    }
  const double h = scale / 2048;
  auto unit_tangent = [&](double x, double y) -> std::optional<std::array<double, 2>> {
    const auto j = r.jet(x, y);
    const double g = std::hypot(j[1], j[2]);
    if (!(g > 0) || !std::isfinite(g)) return std::nullopt;
    return std::array<double, 2>{-j[2] / g, j[1] / g};
  };
  struct Pt {
    double x, y, kappa;
    std::array<double, 2> t;
  };
  // Trace each component of the boundary once, counter-clockwise around F < 0.
  std::vector<char> visited(static_cast<std::size_t>(kGrid * kGrid), 0);
  std::vector<std::pair<std::vector<Pt>, bool>> components;  // points, closed
  for (const auto& s0 : starts) {
    if (visited[static_cast<std::size_t>(cell_of(s0[0], s0[1]))] || components.size() >= 32) continue;
    visited[static_cast<std::size_t>(cell_of(s0[0], s0[1]))] = 1;
    const auto t0 = unit_tangent(s0[0], s0[1]);
    if (!t0) continue;
    const Pt seed{s0[0], s0[1], r.curvature(s0[0], s0[1]), *t0};
    std::vector<Pt> line{seed};
    bool closed = false;
    for (int dir : {1, -1}) {
      if (closed) break;
      std::vector<Pt> run;
      Pt p = seed;
      for (int step = 0; step < 40000; ++step) {
        std::array<double, 2> q{p.x + dir * h * p.t[0], p.y + dir * h * p.t[1]};
        for (int it = 0; it < 4; ++it) {
          const auto j = r.jet(q[0], q[1]);
          const double g2 = j[1] * j[1] + j[2] * j[2];
          if (!(g2 > 0)) break;
          q = {q[0] - j[0] * j[1] / g2, q[1] - j[0] * j[2] / g2};
        }
        if (!(q[0] >= bx0 && q[0] <= bx1 && q[1] >= by0 && q[1] <= by1)) break;
        const auto tq = unit_tangent(q[0], q[1]);
        if (!tq) break;
        if (dir > 0 && step > 16 && std::hypot(q[0] - s0[0], q[1] - s0[1]) < 1.5 * h) {
          closed = true;
          break;
        }
        run.push_back({q[0], q[1], r.curvature(q[0], q[1]), *tq});
        visited[static_cast<std::size_t>(cell_of(q[0], q[1]))] = 1;
        p = run.back();
      }
      if (dir > 0) {
        line.insert(line.end(), run.begin(), run.end());
      } else {
        line.insert(line.begin(), run.rbegin(), run.rend());
      }
    }
    if (line.size() >= 16) components.emplace_back(std::move(line), closed);
  }
  // Dyadic rounding of the rectangles (small exact numbers for the proofs).
  const double quantum = std::ldexp(1.0, static_cast<int>(std::floor(std::log2(scale))) - 14);
  auto down = [&](double v) { return Rational(std::floor(v / quantum) * quantum); };
  auto up = [&](double v) { return Rational(std::ceil(v / quantum) * quantum); };
  const double cos65 = std::cos(65.0 * 3.14159265358979323846 / 180.0);
  // All the proofs together examine at most kBudget boxes (a robot of high degree, or with many
  // arcs, then gets fewer arcs; an arc left out only prunes less).
  constexpr std::size_t kBudget = 400000;
  std::size_t spent = 0;
  for (const auto& component : components) {
    const std::vector<Pt>& line = component.first;  // (no structured bindings: lambdas capture them)
    const bool closed = component.second;
    const std::size_t n = line.size();
    double kmax = 0;
    for (const Pt& p : line) kmax = std::max(kmax, std::abs(p.kappa));
    if (!(kmax > 0) || !std::isfinite(kmax)) continue;
    const double tau = 0.03 * kmax;  // away from the inflections
    auto cls = [&](const Pt& p) { return p.kappa > tau ? 1 : (p.kappa < -tau ? -1 : 0); };
    for (int axis = 0; axis < 2; ++axis) {
      const auto ax = static_cast<std::size_t>(axis), cx = 1 - ax;
      auto ok = [&](std::size_t i, int c) { return cls(line[i]) == c && std::abs(line[i].t[ax]) >= cos65; };
      // Maximal runs of points of one class within the axis' window; on a closed line a run may
      // pass the seam, so start after a point outside every run.
      std::size_t first = 0;
      if (closed) {
        while (first < n && ok(first, cls(line[first])) && cls(line[first]) != 0) ++first;
        if (first == n) continue;  // never: a closed curve turns through every direction
      }
      std::size_t i = 0;
      while (i < n) {
        const std::size_t at = (first + i) % n;
        const int c = cls(line[at]);
        if (c == 0 || !ok(at, c)) {
          ++i;
          continue;
        }
        std::size_t len = 0;
        while (i + len < n && ok((first + i + len) % n, c)) ++len;
        // Keep a few points away from where the run stops.
        if (len > 12) {
          double amin = INFINITY, amax = -INFINITY, cmin = INFINITY, cmax = -INFINITY, km = 0;
          for (std::size_t k = 4; k + 4 < len; ++k) {
            const Pt& p = line[(first + i + k) % n];
            const double pa = ax == 0 ? p.x : p.y, pc = ax == 0 ? p.y : p.x;
            amin = std::min(amin, pa);
            amax = std::max(amax, pa);
            cmin = std::min(cmin, pc);
            cmax = std::max(cmax, pc);
            km = std::max(km, std::abs(p.kappa));
          }
          const double extent = amax - amin;
          const double blo = cx == 0 ? bx0 : by0, bhi = cx == 0 ? bx1 : by1;
          if (extent > 8 * h) {
            bool done = false;
            for (double frac : {1.0, 0.5, 0.25, 0.1, 0.04}) {
              const double margin = std::max(frac * extent, 4 * h);
              RobotArc a;
              a.axis = axis;
              a.convex = c > 0;
              const Rational a0 = up(amin), a1 = down(amax);
              const Rational c0 = down(std::max(blo, cmin - margin)), c1 = up(std::min(bhi, cmax + margin));
              if (!(a0 < a1) || !(c0 < c1)) break;
              a.rect[ax] = a0;
              a.rect[ax + 2] = a1;
              a.rect[cx] = c0;
              a.rect[cx + 2] = c1;
              const std::vector<double> factors = a.convex ? std::vector<double>{0} : std::vector<double>{1.0005, 1.002, 1.01, 1.05};
              for (double f : factors) {
                a.bound = a.convex ? Rational(0) : up(km * f + 1e-9);
                if (spent >= kBudget) break;
                if (certify_robot_arc(r, a, std::min<std::size_t>(40000, kBudget - spent), &spent)) {
                  out.push_back(a);
                  done = true;
                  break;
                }
              }
              if (done) break;
            }
          }
        }
        i += len;
      }
    }
    if (out.size() >= 64) break;
  }
  return out;
}

bool curved_run(const std::vector<RationalBezierPiece>& pieces, bool wraps, int a, const std::array<Rational, 2>& sa, int b,
                const std::array<Rational, 2>& sb, const Rational& k) {
  const int n = static_cast<int>(pieces.size());
  if (a < 0 || b < 0 || a >= n || b >= n || k < Rational(0)) return false;
  auto next = [&](int i) { return i + 1 < n ? i + 1 : (wraps ? 0 : -1); };
  struct Part {
    int piece;
    Rational lo, hi;
  };
  std::vector<Part> parts;
  const auto& pa = pieces[static_cast<std::size_t>(a)];
  const auto& pb = pieces[static_cast<std::size_t>(b)];
  if (a == b) {
    if (!(sa[1] < sb[0]) && !(sb[1] < sa[0])) return false;  // the spans meet
    parts.push_back({a, std::min(sa[0], sb[0]), std::max(sa[1], sb[1])});
  } else if (next(a) == b) {
    if (sa[1] == pa.u1 && sb[0] == pb.u0) return false;  // both spans reach the join
    parts.push_back({a, sa[0], pa.u1});
    parts.push_back({b, pb.u0, sb[1]});
  } else if (next(b) == a) {
    if (sb[1] == pb.u1 && sa[0] == pa.u0) return false;
    parts.push_back({b, sb[0], pb.u1});
    parts.push_back({a, pa.u0, sa[1]});
  } else {
    return false;
  }
  const Rational k2 = k * k;
  std::vector<PiecePolys> pp;
  for (const Part& part : parts) {
    const auto& piece = pieces[static_cast<std::size_t>(part.piece)];
    if (!(part.lo < part.hi)) return false;
    PiecePolys p = piece_polys(piece, 0);
    if (!(part.lo == piece.u0) || !(part.hi == piece.u1))
      for (RPoly* q : {&p.x, &p.y, &p.w, &p.dx, &p.dy})
        if (!q->axes().empty()) *q = q->restrict_to(0, part.lo, part.hi);
    pp.push_back(std::move(p));
  }
  // Curvature >= k > 0 on every part: k_num > 0 and k_num^2 - k^2 n^3 >= 0.
  for (std::size_t i = 0; i < pp.size(); ++i) {
    const CurvaturePolys cp = curvature_polys(pp[i], 0);
    if (cp.straight) return false;
    const RPoly bound = cp.k * cp.k - cp.n * cp.n * cp.n.scale(k2);
    const Rational &lo = parts[i].lo, &hi = parts[i].hi;
    std::vector<std::pair<Rational, Rational>> todo{{lo, hi}};
    for (int round = 0; round < 5 && !todo.empty(); ++round) {
      std::vector<std::pair<Rational, Rational>> again;
      for (const auto& lh : todo) {
        const Rational &l = lh.first, &h = lh.second;
        auto restricted = [&](const RPoly& q) { return q.axes().empty() ? q : q.restrict_to(0, l, h); };
        const auto rk = restricted(cp.k).range(), rb = restricted(bound).range();
        if (rk.lo > Rational(0) && (k.is_zero() || !(rb.lo < Rational(0)))) continue;
        const Rational mid = (l + h) / Rational(2);
        again.push_back({l, mid});
        again.push_back({mid, h});
      }
      todo = std::move(again);
      if (round == 4 && !todo.empty()) return false;
    }
  }
  // One direction N with N . tangent > 0 on every part: the bisector of the end tangents.
  auto tangent_at = [&](const PiecePolys& p, const Rational& v) {
    return std::array<Rational, 2>{value_at(p.dx, v), value_at(p.dy, v)};
  };
  const auto t0 = tangent_at(pp.front(), parts.front().lo), t1 = tangent_at(pp.back(), parts.back().hi);
  const double n0 = std::hypot(t0[0].to_double(), t0[1].to_double()), n1 = std::hypot(t1[0].to_double(), t1[1].to_double());
  if (!(n0 > 0) || !(n1 > 0)) return false;
  const Rational nx(t0[0].to_double() / n0 + t1[0].to_double() / n1), ny(t0[1].to_double() / n0 + t1[1].to_double() / n1);
  for (std::size_t i = 0; i < pp.size(); ++i)
    if (strict_sign(trim_degrees(pp[i].dx.scale(nx) + pp[i].dy.scale(ny)), parts[i].lo, parts[i].hi, 4) != 1) return false;
  // The join turns left (the tangents on both sides lie in N's open half-plane, so cross >= 0
  // means a left turn of less than pi, or none).
  if (pp.size() == 2) {
    const auto e = tangent_at(pp[0], parts[0].hi), s = tangent_at(pp[1], parts[1].lo);
    if (e[0] * s[1] - e[1] * s[0] < Rational(0)) return false;
  }
  return true;
}

}  // namespace kc::detail
