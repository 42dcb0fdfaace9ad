#include "kcontact/contact/placement.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "kcontact/bezier/rotation.hpp"
#include "kcontact/kernel/error.hpp"
#include "kcontact/kernel/interval.hpp"
#include "kcontact/solver/zero_dim_solver.hpp"
#include "piece_polys.hpp"

namespace kc {

const char* to_string(PlacementStatus s) {
  switch (s) {
    case PlacementStatus::Free: return "free";
    case PlacementStatus::Contact: return "contact";
    case PlacementStatus::Collision: return "collision";
    case PlacementStatus::Unknown: return "unknown";
  }
  return "?";
}

namespace {

using RPoly = BernsteinPoly<Rational>;
using RBox = std::vector<std::pair<Rational, Rational>>;

/// The piece moved by q (exact: homogeneous points (c x - s y + tx w, s x + c y + ty w, w)).
RationalBezierPiece moved(const RationalBezierPiece& p, const RigidConfigurationExact& q) {
  RationalBezierPiece m = p;
  for (auto& h : m.hpoints) {
    const Rational x = h[0], y = h[1], w = h[2];
    h[0] = q.cos_theta * x - q.sin_theta * y + q.x * w;
    h[1] = q.sin_theta * x + q.cos_theta * y + q.y * w;
  }
  return m;
}

/// box minus the open rectangle (a, b) x (c, d): up to four boxes.
std::vector<RBox> subtract(const RBox& box, const Rational& a, const Rational& b, const Rational& c, const Rational& d) {
  const auto& u = box[0];
  const auto& v = box[1];
  if (!(a < u.second) || !(b > u.first) || !(c < v.second) || !(d > v.first)) return {box};
  std::vector<RBox> out;
  if (u.first < a) out.push_back({{u.first, a}, v});
  if (b < u.second) out.push_back({{b, u.second}, v});
  const Rational ua = std::max(u.first, a), ub = std::min(u.second, b);
  if (v.first < c) out.push_back({{ua, ub}, {v.first, c}});
  if (d < v.second) out.push_back({{ua, ub}, {d, v.second}});
  return out;
}

/// 1 when p lies inside the closed curve given by its pieces, 0 outside, nullopt when no ray
/// direction gave only proved, interior, transversal crossings. p must not lie on the curve.
std::optional<int> ray_parity(const std::vector<RationalBezierPiece>& pieces, const std::array<Rational, 2>& p) {
  static const int dirs[8][2] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}, {1, 1}, {1, -1}, {-1, 1}, {-1, -1}};
  for (const auto& d : dirs) {
    const Rational dx(d[0]), dy(d[1]);
    int count = 0;
    bool ok = true;
    for (const auto& piece : pieces) {
      const auto h = piece.to_bernstein<Rational>(0);
      const RPoly ex = h[0] - h[2].scale(p[0]), ey = h[1] - h[2].scale(p[1]);
      PolySystem<Rational> sys;
      sys.names = {"v"};
      sys.box = {{piece.u0, piece.u1}};
      const RPoly eq = ey.scale(dx) - ex.scale(dy);
      if (eq.sign() == Sign3::Zero) {
        ok = false;  // the piece lies on the ray's line
        break;
      }
      sys.equations = {eq};
      const RPoly ahead = ex.scale(dx) + ey.scale(dy);
      SolverOptions so;
      so.max_boxes = 2000;
      const SolveResult r = solve_zero_dim(sys.cast<Interval>(), so);
      if (r.status != SolveStatus::Complete) {
        ok = false;
        break;
      }
      const double w = (piece.u1 - piece.u0).to_double();
      for (const RootBox& rb : r.roots) {
        if (rb.status != RootStatus::CertifiedUnique || !(rb.box[0][0] > piece.u0.to_double() + 1e-9 * w) ||
            !(rb.box[0][1] < piece.u1.to_double() - 1e-9 * w)) {
          ok = false;
          break;
        }
        const Rational lo(rb.box[0][0]), hi(rb.box[0][1]);
        const RPoly a = ahead.axes().empty() ? ahead : ahead.restrict_to_box({{lo, hi}});
        const Sign3 s = a.cast<Interval>().sign();
        if (s == Sign3::Positive) {
          ++count;
        } else if (s != Sign3::Negative) {
          ok = false;
          break;
        }
      }
      if (!ok) break;
    }
    if (ok) return count % 2;
  }
  return std::nullopt;
}

PlacementResult made(PlacementStatus status, std::string reason) {
  PlacementResult r;
  r.status = status;
  r.reason = std::move(reason);
  return r;
}

double cyclic_distance(double a, double b, double period, bool periodic) {
  double d = std::abs(a - b);
  if (periodic) d = std::min(d, std::abs(period - d));
  return d;
}

/// A parameter of the curve far (in parameter) from the given ones: the best of 16 candidates.
Rational far_parameter(const NurbsCurve& c, const std::vector<double>& avoid) {
  const Rational lo = c.domain_lo(), period = c.domain_hi() - c.domain_lo();
  Rational best = lo + period / Rational(2);
  double best_d = -1;
  for (int k = 0; k < 16; ++k) {
    const Rational t = lo + period * Rational(2 * k + 1) / Rational(32);
    double d = 1e300;
    for (double a : avoid) d = std::min(d, cyclic_distance(t.to_double(), a, period.to_double(), c.closed()));
    if (d > best_d) best_d = d, best = t;
  }
  return best;
}

/// The robot, through one of its points (not on the obstacle), against a closed obstacle k: a
/// collision (inside a blob, outside a wall), unknown (no ray decided), or nothing.
std::optional<PlacementResult> robot_point_side(const NurbsCurve& o, std::size_t k, const std::array<Rational, 2>& p) {
  if (!o.closed()) return std::nullopt;
  const double area = o.signed_area();
  const auto in_obstacle = ray_parity(o.bezier_pieces(), p);
  if (!in_obstacle)
    return made(PlacementStatus::Unknown, "no ray decided whether the robot lies inside obstacle " + std::to_string(k));
  if (area > 0 && *in_obstacle == 1)
    return made(PlacementStatus::Collision, "the robot lies inside the solid of obstacle " + std::to_string(k));
  if (area < 0 && *in_obstacle == 0)
    return made(PlacementStatus::Collision, "the robot lies outside the free region of wall obstacle " + std::to_string(k));
  return std::nullopt;
}

}  // namespace

RigidConfigurationExact exact_configuration(double x, double y, double theta) {
  const ChartPoint cp = theta_to_chart(theta);
  const Rational s(cp.s);
  const Rational den = Rational(1) + s * s;
  const Rational sign(cp.chart == 0 ? 1 : -1);
  RigidConfigurationExact q;
  q.x = Rational(x);
  q.y = Rational(y);
  q.cos_theta = sign * (Rational(1) - s * s) / den;
  q.sin_theta = sign * Rational(2) * s / den;
  return q;
}

PlacementResult check_placement(const NurbsCurve& robot, const std::vector<NurbsCurve>& obstacles,
                                const RigidConfigurationExact& q, const std::vector<PlacementContact>& contacts,
                                const PlacementOptions& options) {
  if (!(options.neighbourhood > 0 && options.neighbourhood < 0.25))
    throw DomainError("placement: the contact neighbourhood must lie in (0, 1/4) of a curve's domain");
  if (!robot.closed()) throw DomainError("placement: the robot curve must be closed");
  for (const auto& c : contacts)
    if (c.obstacle < 0 || c.obstacle >= static_cast<int>(obstacles.size()))
      throw DomainError("placement: contact with obstacle " + std::to_string(c.obstacle) + ", which does not exist");
  const auto robot_pieces = robot.bezier_pieces();
  std::vector<RationalBezierPiece> robot_moved;
  for (const auto& p : robot_pieces) robot_moved.push_back(moved(p, q));
  const Rational robot_period = robot.domain_hi() - robot.domain_lo();
  const Rational du = Rational(options.neighbourhood) * robot_period;
  bool unknown = false;
  std::string unknown_why;
  auto note_unknown = [&](const std::string& why) {
    if (!unknown) unknown_why = why;
    unknown = true;
  };

  // 1. Crossings away from the contacts.
  for (std::size_t k = 0; k < obstacles.size(); ++k) {
    const NurbsCurve& o = obstacles[k];
    const auto opieces = o.bezier_pieces();
    const Rational operiod = o.domain_hi() - o.domain_lo();
    const Rational dv = Rational(options.neighbourhood) * operiod;
    for (std::size_t i = 0; i < robot_moved.size(); ++i)
      for (std::size_t j = 0; j < opieces.size(); ++j) {
        const auto& rp = robot_moved[i];
        const auto& op = opieces[j];
        std::vector<RBox> boxes{{{rp.u0, rp.u1}, {op.u0, op.u1}}};
        for (const auto& c : contacts) {
          if (c.obstacle != static_cast<int>(k)) continue;
          for (int mu = -1; mu <= 1; ++mu)
            for (int mv = -1; mv <= 1; ++mv) {
              if (mv != 0 && !o.closed()) continue;
              const Rational uc = Rational(c.u) + Rational(mu) * robot_period, vc = Rational(c.v) + Rational(mv) * operiod;
              std::vector<RBox> next;
              for (const auto& b : boxes)
                for (auto& s : subtract(b, uc - du, uc + du, vc - dv, vc + dv)) next.push_back(std::move(s));
              boxes = std::move(next);
            }
        }
        if (boxes.empty()) continue;
        const auto rh = rp.to_bernstein<Rational>(0);
        const auto oh = op.to_bernstein<Rational>(1);
        const RPoly ex = rh[0] * oh[2] - oh[0] * rh[2], ey = rh[1] * oh[2] - oh[1] * rh[2];
        for (const auto& b : boxes) {
          if (!(b[0].first < b[0].second) || !(b[1].first < b[1].second)) continue;
          PolySystem<Rational> sys;
          sys.names = {"u", "v"};
          sys.box = b;
          sys.equations = {ex.restrict_to_box(b), ey.restrict_to_box(b)};
          SolverOptions so;
          so.max_boxes = options.max_boxes_per_pair;
          const SolveResult r = solve_zero_dim(sys.cast<Interval>(), so);
          for (const RootBox& rb : r.roots) {
            if (rb.status == RootStatus::CertifiedUnique) {
              PlacementResult res;
              res.status = PlacementStatus::Collision;
              res.crossing = true;
              res.u = rb.value[0];
              res.v = rb.value[1];
              res.obstacle = static_cast<int>(k);
              res.reason = "the robot crosses obstacle " + std::to_string(k) + " at u = " + std::to_string(rb.value[0]) +
                           ", v = " + std::to_string(rb.value[1]) + " (transversal intersection proved unique)";
              return res;
            }
            note_unknown("an intersection with obstacle " + std::to_string(k) + " near u = " + std::to_string(rb.value[0]) +
                         ", v = " + std::to_string(rb.value[1]) + " could not be proved transversal (" + rb.reason + ")");
          }
          if (r.status != SolveStatus::Complete)
            note_unknown("the intersection search with obstacle " + std::to_string(k) + " hit its budget");
        }
      }
  }

  // 2. The curvature condition over each contact's neighbourhood.
  for (const auto& c : contacts) {
    const NurbsCurve& o = obstacles[static_cast<std::size_t>(c.obstacle)];
    const Rational dv = Rational(options.neighbourhood) * (o.domain_hi() - o.domain_lo());
    auto range_on = [](const NurbsCurve& curve, const std::vector<RationalBezierPiece>& ps, double t, const Rational& h) {
      Interval r(0.0);
      bool any = false;
      const Rational period = curve.domain_hi() - curve.domain_lo();
      for (int m = -1; m <= 1; ++m) {
        if (m != 0 && !curve.closed()) continue;
        const Rational lo = Rational(t) - h + Rational(m) * period, hi = Rational(t) + h + Rational(m) * period;
        for (const auto& p : ps) {
          const Rational a = std::max(lo, p.u0), b = std::min(hi, p.u1);
          if (!(a < b)) continue;
          const Interval k = detail::curvature_range(p, a, b);
          r = any ? hull(r, k) : k;
          any = true;
        }
      }
      return any ? r : Interval(-INFINITY, INFINITY);
    };
    const Interval kr = range_on(robot, robot_pieces, c.u, du);
    const Interval ko = range_on(o, o.bezier_pieces(), c.v, dv);
    const Interval sum = kr + ko;
    if (sum.upper() < 0) {
      return made(PlacementStatus::Collision, "the curvature condition fails around the contact with obstacle " +
                                              std::to_string(c.obstacle) + ": the robot penetrates there");
    }
    if (!(sum.lower() > 0))
      note_unknown("the curvature condition kappa_robot + kappa_obstacle > 0 could not be proved around the contact with "
                   "obstacle " + std::to_string(c.obstacle));
  }
  if (unknown) return made(PlacementStatus::Unknown, unknown_why);

  // 3. Containment: no crossing anywhere, so each curve lies wholly on one side of each other.
  std::vector<double> avoid_u;
  for (const auto& c : contacts) avoid_u.push_back(c.u);
  const Rational up = far_parameter(robot, avoid_u);
  const auto rp0 = robot.evaluate_as<Rational>(up);
  const std::array<Rational, 2> rpt{q.cos_theta * rp0[0] - q.sin_theta * rp0[1] + q.x,
                                    q.sin_theta * rp0[0] + q.cos_theta * rp0[1] + q.y};
  for (std::size_t k = 0; k < obstacles.size(); ++k) {
    const NurbsCurve& o = obstacles[k];
    std::vector<double> avoid_v;
    for (const auto& c : contacts)
      if (c.obstacle == static_cast<int>(k)) avoid_v.push_back(c.v);
    // A point of the obstacle inside the robot: the robot swallows (part of) it.
    const auto opt = o.evaluate_as<Rational>(far_parameter(o, avoid_v));
    const auto in_robot = ray_parity(robot_moved, {opt[0], opt[1]});
    if (!in_robot) return made(PlacementStatus::Unknown, "no ray decided whether obstacle " + std::to_string(k) + " lies inside the robot");
    if (*in_robot == 1) return made(PlacementStatus::Collision, "obstacle " + std::to_string(k) + " lies inside the robot");
    if (auto r = robot_point_side(o, k, rpt)) return *r;
  }
  if (contacts.empty()) return made(PlacementStatus::Free, "no intersection with any obstacle (proved), no containment");
  return made(PlacementStatus::Contact,
          "the curves meet only within the contacts' neighbourhoods (half-width " + std::to_string(options.neighbourhood) +
              " of each domain), where the curvature condition is proved; no other intersection, no containment");
}


namespace {

/// One obstacle piece seen from an implicit robot at q: g(v) = Wo^d F(p(v)), its second
/// derivative, and the box conditions of p(v) (times Wo > 0; all >= 0 inside the box).
struct ImplicitPieceView {
  Rational lo, hi;
  RPoly g, gpp;
  std::array<RPoly, 4> inbox;
  BernsteinPoly<Interval> gi, gppi;
  std::array<BernsteinPoly<Interval>, 4> inboxi;
};

ImplicitPieceView view_piece(const ImplicitRobotSlice& robot, const RationalBezierPiece& piece,
                             const RigidConfigurationExact& q) {
  detail::PiecePolys pp = detail::piece_polys(piece, 0);
  if (pp.polynomial) {
    pp.x = detail::trim_degrees(pp.x);
    pp.y = detail::trim_degrees(pp.y);
  }
  const RPoly dx = pp.x - pp.w.scale(q.x), dy = pp.y - pp.w.scale(q.y);
  const RPoly P = dx.scale(q.cos_theta) + dy.scale(q.sin_theta), Q = dy.scale(q.cos_theta) - dx.scale(q.sin_theta);
  const int d = robot.degree();
  std::vector<RPoly> Pp{RPoly::constant(Rational(1))}, Qp = Pp, Wp = Pp;
  for (int k = 1; k <= d; ++k) {
    Pp.push_back(Pp.back() * P);
    Qp.push_back(Qp.back() * Q);
    Wp.push_back(pp.polynomial ? Wp.back() : Wp.back() * pp.w);
  }
  RPoly g = RPoly::constant(Rational(0));
  for (const auto& t : robot.terms) {
    if (t.c.is_zero()) continue;
    const auto i = static_cast<std::size_t>(t.i), j = static_cast<std::size_t>(t.j), e = static_cast<std::size_t>(d - t.i - t.j);
    g = g + (Pp[i] * Qp[j] * Wp[e]).scale(t.c);
  }
  ImplicitPieceView v;
  v.lo = piece.u0;
  v.hi = piece.u1;
  v.g = g;
  v.gpp = g.axes().empty() ? g : g.derivative(0);
  v.gpp = v.gpp.axes().empty() ? RPoly::constant(Rational(0)) : v.gpp.derivative(0);
  const auto& b = robot.box;
  v.inbox = {P - pp.w.scale(b[0]), Q - pp.w.scale(b[1]), pp.w.scale(b[2]) - P, pp.w.scale(b[3]) - Q};
  v.gi = v.g.cast<Interval>();
  v.gppi = v.gpp.cast<Interval>();
  for (int k = 0; k < 4; ++k) v.inboxi[static_cast<std::size_t>(k)] = v.inbox[static_cast<std::size_t>(k)].cast<Interval>();
  return v;
}

using detail::value_at;

/// The obstacle point at v is strictly inside the robot (exact): g < 0 and strictly inside the box.
bool inside_at(const ImplicitPieceView& pv, const Rational& v) {
  if (!(value_at(pv.g, v) < Rational(0))) return false;
  for (const auto& b : pv.inbox)
    if (!(value_at(b, v) > Rational(0))) return false;
  return true;
}

/// Certainly outside the robot over [lo, hi]: g > 0, or the point outside the box.
bool outside_on(const ImplicitPieceView& pv, const Rational& lo, const Rational& hi) {
  if (detail::range_on(pv.gi, lo, hi).lower() > 0) return true;
  for (const auto& b : pv.inboxi)
    if (detail::range_on(b, lo, hi).upper() < 0) return true;
  return false;
}

Rational exact_value(const ImplicitRobotSlice& robot, const Rational& x, const Rational& y) {
  Rational f(0);
  for (const auto& t : robot.terms) {
    Rational m = t.c;
    for (int k = 0; k < t.i; ++k) m = m * x;
    for (int k = 0; k < t.j; ++k) m = m * y;
    f = f + m;
  }
  return f;
}

}  // namespace

PlacementResult check_implicit_placement(const ImplicitRobotSlice& robot, const std::vector<NurbsCurve>& obstacles,
                                         const RigidConfigurationExact& q,
                                         const std::vector<ImplicitPlacementContact>& contacts,
                                         const PlacementOptions& options) {
  if (!(options.neighbourhood > 0 && options.neighbourhood < 0.25))
    throw DomainError("placement: the contact neighbourhood must lie in (0, 1/4) of a curve's domain");
  if (robot.degree() < 1) throw DomainError("placement: the implicit robot's polynomial must have degree >= 1");
  const auto& box = robot.box;
  if (!(box[0] < box[2]) || !(box[1] < box[3])) throw DomainError("placement: the implicit robot's box is empty");
  for (const auto& c : contacts)
    if (c.obstacle < 0 || c.obstacle >= static_cast<int>(obstacles.size()))
      throw DomainError("placement: contact with obstacle " + std::to_string(c.obstacle) + ", which does not exist");
  bool unknown = false;
  std::string unknown_why;
  auto note_unknown = [&](const std::string& why) {
    if (!unknown) unknown_why = why;
    unknown = true;
  };
  const double qx = q.x.to_double(), qy = q.y.to_double(), qc = q.cos_theta.to_double(), qs = q.sin_theta.to_double();
  const double box_size = std::max((box[2] - box[0]).to_double(), (box[3] - box[1]).to_double());
  auto collision_at = [&](std::size_t k, const Rational& v, const std::string& where) {
    PlacementResult res;
    res.status = PlacementStatus::Collision;
    res.crossing = true;
    res.obstacle = static_cast<int>(k);
    res.v = v.to_double();
    res.reason = "obstacle " + std::to_string(k) + " enters the robot at v = " + std::to_string(res.v) + where +
                 " (exact: F < 0 at the obstacle point, inside the robot's box)";
    return res;
  };

  for (std::size_t k = 0; k < obstacles.size(); ++k) {
    const NurbsCurve& o = obstacles[k];
    const Rational period = o.domain_hi() - o.domain_lo();
    const Rational dv = Rational(options.neighbourhood) * period;
    // The claimed contacts' neighbourhoods on this curve (with the seam's copies when closed).
    std::vector<std::pair<Rational, Rational>> holes;
    for (const auto& c : contacts) {
      if (c.obstacle != static_cast<int>(k)) continue;
      // The claimed point must lie on the robot's boundary (to the configuration's accuracy).
      const Vec2 d = o.evaluate(c.v);
      const double px = qc * (d[0] - qx) + qs * (d[1] - qy), py = -qs * (d[0] - qx) + qc * (d[1] - qy);
      const auto f = robot.jet(px, py);
      const double gn = std::hypot(f[1], f[2]);
      if (!(gn > 0) || !(std::abs(f[0]) / gn <= 1e-7 * box_size))
        return made(PlacementStatus::Unknown, "the claimed contact with obstacle " + std::to_string(k) + " at v = " +
                                                  std::to_string(c.v) + " is not on the robot's boundary");
      for (int m = -1; m <= 1; ++m) {
        if (m != 0 && !o.closed()) continue;
        const Rational vc = Rational(c.v) + Rational(m) * period;
        holes.push_back({vc - dv, vc + dv});
      }
    }
    for (const auto& piece : o.bezier_pieces()) {
      const ImplicitPieceView pv = view_piece(robot, piece, q);
      // Cells: the piece's domain minus the holes.
      std::vector<std::pair<Rational, Rational>> cells{{pv.lo, pv.hi}};
      for (const auto& h : holes) {
        std::vector<std::pair<Rational, Rational>> next;
        for (const auto& c : cells) {
          if (!(h.first < c.second) || !(h.second > c.first)) {
            next.push_back(c);
            continue;
          }
          if (c.first < h.first) next.push_back({c.first, h.first});
          if (h.second < c.second) next.push_back({h.second, c.second});
        }
        cells = std::move(next);
      }
      const Rational min_width = (pv.hi - pv.lo) * Rational(1, 1LL << 40);
      std::size_t budget = options.max_boxes_per_pair;
      while (!cells.empty()) {
        const auto c = cells.back();
        cells.pop_back();
        if (outside_on(pv, c.first, c.second)) continue;
        const Rational mid = (c.first + c.second) / Rational(2);
        if (inside_at(pv, mid)) return collision_at(k, mid, "");
        if (inside_at(pv, c.first)) return collision_at(k, c.first, "");
        if (budget == 0 || c.second - c.first < min_width) {
          note_unknown("obstacle " + std::to_string(k) + " near v = " + std::to_string(mid.to_double()) +
                       " touches the robot's boundary away from the claimed contacts, or could not be separated from it");
          break;
        }
        --budget;
        cells.push_back({c.first, mid});
        cells.push_back({mid, c.second});
      }
      // The curvature condition over each hole that meets this piece: g convex there.
      for (const auto& h : holes) {
        const Rational a = std::max(h.first, pv.lo), b = std::min(h.second, pv.hi);
        if (!(a < b)) continue;
        const Interval gpp = detail::range_on(pv.gppi, a, b);
        if (gpp.lower() > 0) continue;
        for (const Rational& t : {a, (a + b) / Rational(2), b, (Rational(3) * a + b) / Rational(4), (a + Rational(3) * b) / Rational(4)})
          if (inside_at(pv, t)) return collision_at(k, t, ", beside a claimed contact: the robot penetrates there");
        note_unknown("the curvature condition (g'' > 0) could not be proved around the contact with obstacle " +
                     std::to_string(k));
      }
    }
  }
  if (unknown) return made(PlacementStatus::Unknown, unknown_why);

  // Containment: a robot interior point (exact F < 0, strictly inside the box) against every
  // closed obstacle.
  std::optional<std::array<Rational, 2>> interior;
  for (int n = 1; n <= 64 && !interior; n *= 2)
    for (int i = 0; i < n && !interior; ++i)
      for (int j = 0; j < n && !interior; ++j) {
        const Rational x = box[0] + (box[2] - box[0]) * Rational(2 * i + 1) / Rational(2 * n);
        const Rational y = box[1] + (box[3] - box[1]) * Rational(2 * j + 1) / Rational(2 * n);
        if (exact_value(robot, x, y) < Rational(0)) interior = std::array<Rational, 2>{x, y};
      }
  bool any_closed = false;
  for (const auto& o : obstacles) any_closed = any_closed || o.closed();
  if (any_closed) {
    if (!interior) return made(PlacementStatus::Unknown, "no interior point of the robot found on a 64 x 64 grid of its box");
    const std::array<Rational, 2> w{q.cos_theta * (*interior)[0] - q.sin_theta * (*interior)[1] + q.x,
                                    q.sin_theta * (*interior)[0] + q.cos_theta * (*interior)[1] + q.y};
    for (std::size_t k = 0; k < obstacles.size(); ++k)
      if (auto r = robot_point_side(obstacles[k], k, w)) return *r;
  }
  if (contacts.empty()) return made(PlacementStatus::Free, "no obstacle point inside the robot (proved), no containment");
  return made(PlacementStatus::Contact,
              "the obstacles meet the robot only within the contacts' neighbourhoods (half-width " +
                  std::to_string(options.neighbourhood) +
                  " of each domain), where the curvature condition is proved; nowhere else inside it, no containment");
}

}  // namespace kc
