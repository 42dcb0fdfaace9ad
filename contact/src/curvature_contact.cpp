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

bool wanted(const CurvatureContactOptions& o, int obstacle) {
  return o.obstacles.empty() || std::find(o.obstacles.begin(), o.obstacles.end(), obstacle) != o.obstacles.end();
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
    if (!wanted(options, k)) continue;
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

// ---- implicit robots ------------------------------------------------------------------------

namespace kc {
namespace {

/// F and the curvature polynomials g, N, m of the file comment, in (X, Y) over the robot box.
struct ImplicitCurvaturePolys {
  RPoly F, g, N, m;
};

ImplicitCurvaturePolys implicit_curvature_polys(const ImplicitRobotSlice& robot) {
  const auto& b = robot.box;
  std::vector<MonomialTerm<Rational>> terms;
  for (const auto& t : robot.terms)
    if (!t.c.is_zero()) terms.push_back({{t.i, t.j}, t.c});
  if (terms.empty()) throw DomainError("implicit curvature contact: the robot polynomial is 0");
  ImplicitCurvaturePolys r;
  r.F = RPoly::from_monomials({kCurvX, kCurvY}, {{b[0], b[2]}, {b[1], b[3]}}, terms);
  const RPoly fx = r.F.derivative(kCurvX), fy = r.F.derivative(kCurvY);
  const RPoly fxx = fx.derivative(kCurvX), fxy = fx.derivative(kCurvY), fyy = fy.derivative(kCurvY);
  const RPoly two = RPoly::constant(Rational(2)), three = RPoly::constant(Rational(3));
  r.g = detail::trim_degrees(fx * fx + fy * fy);
  r.N = detail::trim_degrees(fy * fy * fxx - two * fx * fy * fxy + fx * fx * fyy);
  // Derivatives along T = (-F_Y, F_X).
  auto along = [&](const RPoly& p) { return fx * p.derivative(kCurvY) - fy * p.derivative(kCurvX); };
  r.m = detail::trim_degrees(two * along(r.N) * r.g - three * r.N * along(r.g));
  return r;
}

/// True when F, N and m have no common zero in the box (no flat point of the robot's boundary),
/// proved by subdividing (X, Y).
bool no_implicit_flat_point(const ImplicitCurvaturePolys& p, const std::array<Rational, 4>& box, std::size_t max_boxes,
                            std::size_t* boxes) {
  struct Cell {
    std::array<Rational, 4> b;
  };
  std::vector<Cell> stack{{box}};
  const std::array<IPoly, 3> polys{p.F.cast<Interval>(), p.N.cast<Interval>(), p.m.cast<Interval>()};
  std::size_t count = 0;
  while (!stack.empty()) {
    const Cell c = stack.back();
    stack.pop_back();
    ++*boxes;
    const std::vector<std::pair<Rational, Rational>> rb{{c.b[0], c.b[2]}, {c.b[1], c.b[3]}};
    bool excluded = false;
    for (const IPoly& q : polys) {
      const IPoly r = q.axes().empty() ? q : q.restrict_to_box(rb);
      const Sign3 s = r.sign();
      if (s == Sign3::Positive || s == Sign3::Negative) {
        excluded = true;
        break;
      }
    }
    if (excluded) continue;
    if (++count > max_boxes) return false;
    const Rational mx = (c.b[0] + c.b[2]) / Rational(2), my = (c.b[1] + c.b[3]) / Rational(2);
    stack.push_back({{c.b[0], c.b[1], mx, my}});
    stack.push_back({{mx, c.b[1], c.b[2], my}});
    stack.push_back({{c.b[0], my, mx, c.b[3]}});
    stack.push_back({{mx, my, c.b[2], c.b[3]}});
  }
  return true;
}

PolySystem<Rational> implicit_system(const ImplicitCurvaturePolys& rp, const std::array<Rational, 4>& box,
                                     const RationalBezierPiece& obstacle, const detail::CurvaturePolys& d) {
  const RPoly g3 = rp.g * rp.g * rp.g, nd3 = d.n * d.n * d.n;
  PolySystem<Rational> sys;
  sys.names = {"X", "Y", "v"};
  sys.box = {{box[0], box[2]}, {box[1], box[3]}, {obstacle.u0, obstacle.u1}};
  sys.equations.push_back(rp.F.without_constant_axes());
  sys.equations.push_back((rp.N * rp.N * nd3 - d.k * d.k * g3).without_constant_axes());
  sys.equations.push_back((rp.m * nd3 - d.m * g3).without_constant_axes());
  for (const auto& e : sys.equations)
    if (e.sign() == Sign3::Zero)
      throw DomainError("implicit curvature contact: an equation vanishes identically (equal constant curvatures)");
  check_system(sys);
  return sys;
}

}  // namespace

PolySystem<Rational> build_implicit_curvature_contact(const ImplicitRobotSlice& robot, const RationalBezierPiece& obstacle) {
  if (robot.degree() < 2) throw DomainError("implicit curvature contact: the robot must have degree >= 2");
  const detail::CurvaturePolys d = detail::curvature_polys(piece_polys(obstacle, kCurvObstacle), kCurvObstacle);
  if (d.straight)
    throw DomainError("implicit curvature contact: a straight obstacle piece has no isolated order-4 contact system");
  return implicit_system(implicit_curvature_polys(robot), robot.box, obstacle, d);
}

ImplicitCurvatureContactResult find_implicit_curvature_contacts(const ImplicitContactBuilder& builder,
                                                                const CurvatureContactOptions& options) {
  if (!(options.time_limit_seconds >= 0)) throw DomainError("curvature contacts: the time limit must be >= 0");
  if (options.max_boxes == 0) throw DomainError("curvature contacts: max_boxes must be > 0");
  const auto t0 = std::chrono::steady_clock::now();
  ImplicitCurvatureContactResult out;
  const ImplicitRobotSlice& robot = builder.robot();
  if (robot.degree() < 2) throw DomainError("implicit curvature contact: the robot must have degree >= 2");
  const ImplicitCurvaturePolys rp = implicit_curvature_polys(robot);
  const auto& box = robot.box;
  const double size = std::max((box[2] - box[0]).to_double(), (box[3] - box[1]).to_double());
  const BernsteinPoly<double> md = rp.m.cast<double>(), gd = rp.g.cast<double>();
  int flat = -1;  // -1: not examined; 0: excluded; 1: not excluded
  auto out_of_budget = [&]() {
    return out.boxes >= options.max_boxes || (options.time_limit_seconds > 0 && since(t0) >= options.time_limit_seconds);
  };
  auto describe = [](const ObstaclePieceRef& o) {
    return "obstacle " + std::to_string(o.curve) + " piece " + std::to_string(o.piece);
  };
  auto add = [&](ImplicitCurvatureContact c) {
    const NurbsCurve& obs = builder.obstacles()[static_cast<std::size_t>(c.obstacle.curve)];
    const double operiod = (obs.domain_hi() - obs.domain_lo()).to_double();
    auto same = [&](const ImplicitCurvatureContact& e) {
      return e.obstacle.curve == c.obstacle.curve && std::abs(e.v - c.v) <= 1e-9 * operiod &&
             std::abs(e.X - c.X) <= 1e-9 * size && std::abs(e.Y - c.Y) <= 1e-9 * size;
    };
    if (std::any_of(out.contacts.begin(), out.contacts.end(), same)) return;
    if (c.certified) std::erase_if(out.undecided, same);
    else if (std::any_of(out.undecided.begin(), out.undecided.end(), same)) return;
    // The touching configuration: the robot's tangent (-F_Y, F_X) opposite to D'(v).
    const auto f = robot.jet(c.X, c.Y);
    const auto dd = obs.derivatives(c.v, 1);
    const double theta = wrap_pi(std::atan2(dd[1][1], dd[1][0]) + std::numbers::pi - std::atan2(f[1], -f[2]));
    const double ct = std::cos(theta), st = std::sin(theta);
    c.q.theta = theta;
    c.q.x = dd[0][0] - (ct * c.X - st * c.Y);
    c.q.y = dd[0][1] - (st * c.X + ct * c.Y);
    c.kappa = robot.curvature(c.X, c.Y);
    const double g = gd.evaluate({c.X, c.Y});
    c.dkappa = md.evaluate({c.X, c.Y}) / (2 * g * g * g);
    (c.certified ? out.contacts : out.undecided).push_back(std::move(c));
  };
  bool stopped = false;
  for (int k = 0; k < builder.obstacle_count() && !stopped; ++k) {
    if (!wanted(options, k)) continue;
    for (int l = 0; l < builder.obstacle_piece_count(k); ++l) {
      const ObstaclePieceRef ref{k, l};
      if (out_of_budget()) {
        out.status = "budget";
        stopped = true;
        out.notes.push_back("the order-4 search stopped at " + describe(ref) + " (box or time budget)");
        break;
      }
      const RationalBezierPiece& op = builder.obstacle_piece(ref);
      const detail::CurvaturePolys dc = detail::curvature_polys(piece_polys(op, kCurvObstacle), kCurvObstacle);
      ++out.pieces;
      if (dc.straight) {
        // An order-4 contact with a straight piece needs a flat point of the robot.
        ++out.pieces_straight;
        if (flat < 0) flat = no_implicit_flat_point(rp, box, options.flat_point_boxes, &out.boxes) ? 0 : 1;
        if (flat == 1) {
          ImplicitCurvatureContact c;
          c.obstacle = ref;
          c.X = ((box[0] + box[2]) / Rational(2)).to_double();
          c.Y = ((box[1] + box[3]) / Rational(2)).to_double();
          c.v = ((op.u0 + op.u1) / Rational(2)).to_double();
          c.box = {{{box[0].to_double(), box[2].to_double()}, {box[1].to_double(), box[3].to_double()},
                    {op.u0.to_double(), op.u1.to_double()}}};
          c.reason = describe(ref) + " is straight and a flat point (kappa = dkappa/dsigma = 0) of the robot could not be excluded";
          add(std::move(c));
        }
        continue;
      }
      const PolySystem<Rational> sys = implicit_system(rp, box, op, dc);
      SolverOptions so = options.solver;
      so.max_boxes = std::min(so.max_boxes, options.max_boxes - out.boxes);
      if (options.time_limit_seconds > 0) {
        const double left = std::max(1e-3, options.time_limit_seconds - since(t0));
        so.time_limit_seconds = so.time_limit_seconds > 0 ? std::min(so.time_limit_seconds, left) : left;
      }
      const SolveResult r = solve_zero_dim<Interval>(sys.cast<Interval>(), so);
      out.boxes += r.stats.boxes;
      if (r.status == SolveStatus::Budget) {
        out.status = "budget";
        out.notes.push_back(describe(ref) + ": the solver stopped at its budget; its unexamined boxes are listed as undecided");
      }
      for (const RootBox& root : r.roots) {
        ImplicitCurvatureContact c;
        c.obstacle = ref;
        c.X = root.value.at(0);
        c.Y = root.value.at(1);
        c.v = root.value.at(2);
        c.box = {{root.box.at(0), root.box.at(1), root.box.at(2)}};
        if (root.status != RootStatus::CertifiedUnique) {
          c.reason = describe(ref) + ": solver box not decided (" + root.reason + ")";
          add(std::move(c));
          continue;
        }
        auto widen = [](const std::array<double, 2>& b) {
          return b[0] < b[1] ? std::pair<Rational, Rational>{Rational(b[0]), Rational(b[1])}
                             : std::pair<Rational, Rational>{Rational(std::nextafter(b[0], -INFINITY)),
                                                             Rational(std::nextafter(b[1], INFINITY))};
        };
        const Sign3 a = rp.N.restrict_to_box({widen(c.box[0]), widen(c.box[1])}).cast<Interval>().sign();
        const Sign3 b = sign_on(dc.k, kCurvObstacle, c.box[2][0], c.box[2][1]);
        const bool da = a == Sign3::Positive || a == Sign3::Negative, db = b == Sign3::Positive || b == Sign3::Negative;
        if (da && db && a == b) {
          ++out.spurious;
          continue;
        }
        if (da && db) {
          c.certified = true;
          c.reason = "order-4 contact: the root of F = K = M = 0 is proved unique in its box (" + root.reason +
                     ") and kappa_F kappa_D < 0 is proved there";
        } else {
          c.reason = describe(ref) + ": a root of F = K = M = 0 where both curvatures are near 0";
        }
        add(std::move(c));
      }
    }
  }
  auto by_position = [](const ImplicitCurvatureContact& a, const ImplicitCurvatureContact& b) {
    if (a.obstacle.curve != b.obstacle.curve) return a.obstacle.curve < b.obstacle.curve;
    return a.v < b.v;
  };
  std::sort(out.contacts.begin(), out.contacts.end(), by_position);
  std::sort(out.undecided.begin(), out.undecided.end(), by_position);
  return out;
}

}  // namespace kc
