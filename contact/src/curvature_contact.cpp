#include "kcontact/contact/curvature_contact.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "kcontact/kernel/error.hpp"
#include "kcontact/kernel/interval.hpp"
#include "piece_polys.hpp"

namespace kc {
namespace {

using detail::piece_polys;
using RPoly = BernsteinPoly<Rational>;
using IPoly = BernsteinPoly<Interval>;

using detail::CurvaturePolys;

/// k, n, m of the file comment for one piece in unknown `var`.
CurvaturePolys curvature_polys(const RationalBezierPiece& piece, int var) { return detail::curvature_polys(piece_polys(piece, var), var); }

double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// Certified sign of p over [lo, hi] of its unknown var (exact restriction, then outward cast).
Sign3 sign_on(const RPoly& p, int var, double lo, double hi) {
  if (!p.depends_on(var)) return p.cast<Interval>().sign();
  if (!(lo < hi)) lo = std::nextafter(lo, -INFINITY), hi = std::nextafter(hi, INFINITY);
  return p.restrict_to(var, Rational(lo), Rational(hi)).cast<Interval>().sign();
}

/// True when k and m have no common zero on the piece (a flat point), proved by subdivision.
bool no_flat_point(const CurvaturePolys& c, int var, const Rational& lo, const Rational& hi, std::size_t max_boxes,
                   std::size_t* boxes) {
  struct Cell {
    Rational a, b;
    IPoly k, m;
  };
  std::vector<Cell> stack;
  stack.push_back({lo, hi, c.k.cast<Interval>(), c.m.cast<Interval>()});
  std::size_t count = 0;
  while (!stack.empty()) {
    Cell cell = std::move(stack.back());
    stack.pop_back();
    ++*boxes;
    const Sign3 sk = cell.k.sign(), sm = cell.m.sign();
    if (sk == Sign3::Positive || sk == Sign3::Negative || sm == Sign3::Positive || sm == Sign3::Negative) continue;
    if (++count > max_boxes) return false;
    const Rational mid = (cell.a + cell.b) / Rational(2);
    auto [kl, kh] = cell.k.subdivide(var, mid);
    auto [ml, mh] = cell.m.subdivide(var, mid);
    stack.push_back({mid, cell.b, std::move(kh), std::move(mh)});
    stack.push_back({cell.a, mid, std::move(kl), std::move(ml)});
  }
  return true;
}

double wrap_pi(double a) {
  a = std::remainder(a, 2 * std::numbers::pi);
  if (a <= -std::numbers::pi) a += 2 * std::numbers::pi;
  return a;
}

}  // namespace

PolySystem<Rational> build_curvature_contact(const RationalBezierPiece& robot, const RationalBezierPiece& obstacle) {
  const CurvaturePolys s = curvature_polys(robot, kCurvU), d = curvature_polys(obstacle, kCurvV);
  if (s.straight || d.straight)
    throw DomainError("curvature contact: a straight piece has no isolated order-4 contact system (its curvature is identically 0)");
  const RPoly ns3 = s.n * s.n * s.n, nd3 = d.n * d.n * d.n;
  PolySystem<Rational> sys;
  sys.names = {"u", "v"};
  sys.box = {{robot.u0, robot.u1}, {obstacle.u0, obstacle.u1}};
  sys.equations.push_back((s.k * s.k * nd3 - d.k * d.k * ns3).without_constant_axes());
  sys.equations.push_back((s.m * nd3 - d.m * ns3).without_constant_axes());
  for (const auto& e : sys.equations)
    if (e.sign() == Sign3::Zero)
      throw DomainError("curvature contact: an equation vanishes identically (both pieces have the same constant curvature)");
  check_system(sys);
  return sys;
}

RigidConfiguration touching_configuration(const NurbsCurve& robot, double u, const NurbsCurve& obstacle, double v) {
  const auto ds = robot.derivatives(u, 1);
  const auto dd = obstacle.derivatives(v, 1);
  const double theta = wrap_pi(std::atan2(dd[1][1], dd[1][0]) + std::numbers::pi - std::atan2(ds[1][1], ds[1][0]));
  const double c = std::cos(theta), sn = std::sin(theta);
  RigidConfiguration q;
  q.theta = theta;
  q.x = dd[0][0] - (c * ds[0][0] - sn * ds[0][1]);
  q.y = dd[0][1] - (sn * ds[0][0] + c * ds[0][1]);
  return q;
}

CurvatureContactResult find_curvature_contacts(const RigidTwoContactBuilder& builder, const CurvatureContactOptions& options) {
  if (!(options.time_limit_seconds >= 0)) throw DomainError("curvature contacts: the time limit must be >= 0");
  if (options.max_boxes == 0) throw DomainError("curvature contacts: max_boxes must be > 0");
  const auto t0 = std::chrono::steady_clock::now();
  CurvatureContactResult out;
  const NurbsCurve& robot = builder.robot();
  const double robot_period = builder.robot_period().to_double();
  std::vector<CurvaturePolys> rc;
  for (int i = 0; i < builder.robot_piece_count(); ++i) rc.push_back(curvature_polys(builder.robot_piece(i), kCurvU));
  auto out_of_budget = [&]() {
    return out.boxes >= options.max_boxes || (options.time_limit_seconds > 0 && since(t0) >= options.time_limit_seconds);
  };
  auto describe = [&](int rp, const ObstaclePieceRef& o) {
    return "robot piece " + std::to_string(rp) + ", obstacle " + std::to_string(o.curve) + " piece " + std::to_string(o.piece);
  };
  auto add = [&](CurvatureContact c) {
    const NurbsCurve& obs = builder.obstacles()[static_cast<std::size_t>(c.obstacle.curve)];
    const double operiod = (obs.domain_hi() - obs.domain_lo()).to_double();
    // A root on a knot shared by two pieces is found in both: listed once, certified when either
    // proves it (an undecided box around a certified root is dropped).
    auto same = [&](const CurvatureContact& e) {
      const double du = std::abs(std::remainder(e.u - c.u, robot_period));
      return e.obstacle.curve == c.obstacle.curve && du <= 1e-9 * robot_period && std::abs(e.v - c.v) <= 1e-9 * operiod;
    };
    if (std::any_of(out.contacts.begin(), out.contacts.end(), same)) return;
    if (c.certified) std::erase_if(out.undecided, same);
    else if (std::any_of(out.undecided.begin(), out.undecided.end(), same)) return;
    auto& list = c.certified ? out.contacts : out.undecided;
    const auto d = robot.derivatives(c.u, 1);
    c.q = touching_configuration(robot, c.u, obs, c.v);
    c.kappa = robot.curvature(c.u);
    c.dkappa = robot.curvature_derivative(c.u) / std::hypot(d[1][0], d[1][1]);
    list.push_back(std::move(c));
  };
  bool stopped = false;
  for (int k = 0; k < builder.obstacle_count() && !stopped; ++k) {
    for (int l = 0; l < builder.obstacle_piece_count(k) && !stopped; ++l) {
      const ObstaclePieceRef ref{k, l};
      const RationalBezierPiece& op = builder.obstacle_piece(ref);
      const CurvaturePolys dc = curvature_polys(op, kCurvV);
      const Sign3 sd = dc.k.cast<Interval>().sign();
      for (int i = 0; i < builder.robot_piece_count(); ++i) {
        if (out_of_budget()) {
          out.status = "budget";
          stopped = true;
          out.notes.push_back("the order-4 search stopped at " + describe(i, ref) + " (box or time budget)");
          break;
        }
        const RationalBezierPiece& rp = builder.robot_piece(i);
        const CurvaturePolys& sc = rc[static_cast<std::size_t>(i)];
        ++out.pairs;
        if (sc.straight && dc.straight) {
          ++out.pairs_degenerate;
          out.notes.push_back(describe(i, ref) + ": both straight; they can lie flat against each other along a segment "
                              "(a degenerate family, no isolated order-4 contact)");
          continue;
        }
        if (sc.straight || dc.straight) {
          // An order-4 contact needs a flat point (kappa = dkappa = 0) of the curved piece.
          ++out.pairs_straight;
          const bool robot_curved = dc.straight;
          const CurvaturePolys& curved = robot_curved ? sc : dc;
          const RationalBezierPiece& cp = robot_curved ? rp : op;
          if (!no_flat_point(curved, robot_curved ? kCurvU : kCurvV, cp.u0, cp.u1, options.flat_point_boxes, &out.boxes)) {
            CurvatureContact c;
            c.robot_piece = i;
            c.obstacle = ref;
            c.u = ((rp.u0 + rp.u1) / Rational(2)).to_double();
            c.v = ((op.u0 + op.u1) / Rational(2)).to_double();
            c.box = {{{rp.u0.to_double(), rp.u1.to_double()}, {op.u0.to_double(), op.u1.to_double()}}};
            c.reason = describe(i, ref) + ": one piece is straight and a flat point (kappa = dkappa/dsigma = 0) of the "
                       "other could not be excluded";
            add(std::move(c));
          }
          continue;
        }
        // kappa_S + kappa_D = 0 needs k_S k_D <= 0 somewhere.
        const Sign3 ss = sc.k.cast<Interval>().sign();
        const bool definite = (ss == Sign3::Positive || ss == Sign3::Negative) && (sd == Sign3::Positive || sd == Sign3::Negative);
        if (definite && ss == sd) continue;
        const PolySystem<Rational> sys = build_curvature_contact(rp, op);
        SolverOptions so = options.solver;
        so.max_boxes = std::min(so.max_boxes, options.max_boxes - out.boxes);
        if (options.time_limit_seconds > 0) {
          const double left = std::max(1e-3, options.time_limit_seconds - since(t0));
          so.time_limit_seconds = so.time_limit_seconds > 0 ? std::min(so.time_limit_seconds, left) : left;
        }
        const SolveResult r = solve_zero_dim<Interval>(sys.cast<Interval>(), so);
        out.boxes += r.stats.boxes;
        if (r.status == SolveStatus::Budget) out.status = "budget";
        if (r.status == SolveStatus::Budget)
          out.notes.push_back(describe(i, ref) + ": the solver stopped at its budget; its unexamined boxes are listed as undecided");
        for (const RootBox& root : r.roots) {
          CurvatureContact c;
          c.robot_piece = i;
          c.obstacle = ref;
          c.u = root.value.at(0);
          c.v = root.value.at(1);
          c.box = {{root.box.at(0), root.box.at(1)}};
          if (root.status != RootStatus::CertifiedUnique) {
            c.reason = describe(i, ref) + ": solver box not decided (" + root.reason + ")";
            add(std::move(c));
            continue;
          }
          const Sign3 a = sign_on(sc.k, kCurvU, c.box[0][0], c.box[0][1]);
          const Sign3 b = sign_on(dc.k, kCurvV, c.box[1][0], c.box[1][1]);
          const bool da = a == Sign3::Positive || a == Sign3::Negative, db = b == Sign3::Positive || b == Sign3::Negative;
          if (da && db && a == b) {
            ++out.spurious;  // kappa_S = kappa_D: the parallel orientation
            continue;
          }
          if (da && db) {
            c.certified = true;
            c.reason = "order-4 contact: the root of K = M = 0 is proved unique in its box (" + root.reason +
                       ") and kappa_S kappa_D < 0 is proved there";
          } else {
            c.reason = describe(i, ref) + ": a root of K = M = 0 where both curvatures are near 0 (kappa_S = -kappa_D "
                       "not separated from kappa_S = kappa_D)";
          }
          add(std::move(c));
        }
      }
    }
  }
  auto by_position = [](const CurvatureContact& a, const CurvatureContact& b) {
    if (a.robot_piece != b.robot_piece) return a.robot_piece < b.robot_piece;
    if (a.obstacle.curve != b.obstacle.curve) return a.obstacle.curve < b.obstacle.curve;
    return a.u < b.u;
  };
  std::sort(out.contacts.begin(), out.contacts.end(), by_position);
  std::sort(out.undecided.begin(), out.undecided.end(), by_position);
  return out;
}

}  // namespace kc
