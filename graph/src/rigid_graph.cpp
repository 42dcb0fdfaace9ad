#include "kcontact/graph/rigid_graph.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <set>
#include <numbers>
#include <numeric>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "kcontact/bezier/rotation.hpp"
#include "kcontact/contact/implicit_contact.hpp"
#include "kcontact/contact/placement.hpp"
#include "kcontact/contact/rigid_two_contact.hpp"
#include "kcontact/graph/band_sweep.hpp"
#include "diagonal_band.hpp"
#include "edge_certify.hpp"
#include "graph_util.hpp"
#include "kcontact/kernel/error.hpp"
#include "kcontact/kernel/interval.hpp"
#include "kcontact/solver/zero_dim_solver.hpp"

#include <Eigen/Dense>

namespace kc {

const char* to_string(GraphVertexKind k) {
  switch (k) {
    case GraphVertexKind::ThreeContact: return "3-contact";
    case GraphVertexKind::ObstacleEnd: return "obstacle-end";
    case GraphVertexKind::Penetration: return "penetration";
    case GraphVertexKind::DiagonalMargin: return "diagonal-margin";
    case GraphVertexKind::CurvatureContact: return "curvature-contact";
    case GraphVertexKind::Singular: return "singular";
    case GraphVertexKind::Unresolved: return "unresolved";
    case GraphVertexKind::Budget: return "budget";
    case GraphVertexKind::Degenerate: return "degenerate";
    case GraphVertexKind::Loop: return "loop";
  }
  return "?";
}

namespace {

using detail::budget_cap;
using detail::distance;
using detail::polyline_length;
using detail::SolveCap;
using detail::wrap_angle;
using detail::wrap_to;
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// s-resolution of the certified rotation pruning (rotation_ranges' cell).
const Rational kRotationCell(1, 32);

/// A solver edge mapped to configurations.
struct Piece {
  std::vector<GraphSample> samples;
  int node[2] = {-1, -1};
  bool topology_certified = false;
  std::string reason;
};

/// A solver vertex (per tuple) as a node of the junction graph.
struct Node {
  GraphSample at;
  GraphVertexKind kind = GraphVertexKind::Unresolved;
  bool stitchable = false;  ///< on a face shared with a neighbouring tuple / chart
  std::string reason;
  std::vector<std::pair<int, int>> ends;  ///< (piece, side)
};

struct UnionFind {
  std::vector<int> p;
  int add() {
    p.push_back(static_cast<int>(p.size()));
    return p.back();
  }
  int find(int a) {
    while (p[a] != a) a = p[a] = p[p[a]];
    return a;
  }
  void unite(int a, int b) { p[find(a)] = find(b); }
};

/// Where a sampled free test found a crossing: robot and obstacle parameters and obstacle.
struct FreeHit {
  bool crossing = false;
  double u = 0, v = 0;
  int obstacle = -1;
};

/// A point of a sampled curve and its parameter.
struct Pt {
  double x, y, t;
};

/// The curve sampled at per_piece + 1 points per Bezier piece (shared ends once).
std::vector<Pt> sample(const NurbsCurve& c, int per_piece) {
  std::vector<Pt> out;
  const auto pieces = c.bezier_pieces();
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    const double a = pieces[i].u0.to_double(), b = pieces[i].u1.to_double();
    for (int j = 0; j <= per_piece; ++j) {
      if (j == 0 && i > 0) continue;
      const double t = a + (b - a) * j / per_piece;
      const Vec2 p = c.evaluate(t);
      out.push_back({p[0], p[1], t});
    }
  }
  return out;
}

double orient(const Pt& a, const Pt& b, const Pt& c) { return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x); }

/// Winding number of the polyline (closed by its samples) around p.
int winding(const std::vector<Pt>& poly, const Pt& p) {
  int w = 0;
  for (std::size_t i = 0; i + 1 < poly.size(); ++i) {
    const Pt& a = poly[i];
    const Pt& b = poly[i + 1];
    if (a.y <= p.y) {
      if (b.y > p.y && orient(a, b, p) > 0) ++w;
    } else if (b.y <= p.y && orient(a, b, p) < 0) {
      --w;
    }
  }
  return w;
}

/// Sampled free test of a configuration (double arithmetic: no claims).
class FreeChecker {
 public:
  FreeChecker(const NurbsCurve& robot, const std::vector<NurbsCurve>& obstacles, int per_piece)
      : robot_(robot), obstacles_(obstacles) {
    robot_poly_ = sample(robot, per_piece);
    for (const auto& o : obstacles) obstacle_poly_.push_back(sample(o, per_piece));
    robot_period_ = (robot.domain_hi() - robot.domain_lo()).to_double();
    for (const auto& o : obstacles) {
      closed_area_.push_back(o.closed() ? o.signed_area() : 0.0);
      obstacle_period_.push_back((o.domain_hi() - o.domain_lo()).to_double());
    }
  }

  /// False when the robot at the sample penetrates an obstacle: the curves cross away from the
  /// claimed contacts, a contact violates the curvature condition, or one solid contains the other.
  /// Where a crossing was found: robot and obstacle parameters (segment midpoints) and obstacle.
  bool free(const GraphSample& g, std::string* why = nullptr, FreeHit* hit = nullptr) const {
    const double c = std::cos(g.q[2]), s = std::sin(g.q[2]);
    std::vector<Pt> rp(robot_poly_.size());
    for (std::size_t i = 0; i < rp.size(); ++i) {
      const auto& p = robot_poly_[i];
      rp[i] = {c * p.x - s * p.y + g.q[0], s * p.x + c * p.y + g.q[1], p.t};
    }
    // Local curvature condition at each contact: kappa_robot(u) + kappa_obstacle(v) >= 0.
    for (const auto& ct : g.contacts) {
      const double kr = robot_.curvature(ct.u);
      const double ko = obstacles_[static_cast<std::size_t>(ct.obstacle)].curvature(ct.v);
      if (kr + ko < -1e-9 * (std::abs(kr) + std::abs(ko) + 1)) {
        if (why) *why = "curvature condition fails at a contact";
        return false;
      }
    }
    // Crossings away from the contacts.
    const double rwin = window_ * robot_period_;
    // Two contacts on one obstacle whose robot windows meet (two contacts merging, near the
    // diagonal band): robot and obstacle hug each other over the arcs around and between them
    // (their distance falls like the 4th power of the arc length), closer than the polylines'
    // chord error. There the polylines are not compared; instead robot points along the whole
    // stretch, with their foot points on the obstacle found by Newton, must not lie in the solid.
    struct Merge {
      std::size_t k;
      double u_mid, u_half, v_lo, v_hi;
    };
    std::vector<Merge> merges;
    const double depth_tol = 1e-9 * (1 + std::abs(g.q[0]) + std::abs(g.q[1]));
    for (std::size_t i = 0; i < g.contacts.size(); ++i)
      for (std::size_t j = i + 1; j < g.contacts.size(); ++j) {
        const auto& a = g.contacts[i];
        const auto& b = g.contacts[j];
        if (a.obstacle != b.obstacle) continue;
        const double d = std::remainder(b.u - a.u, robot_period_);
        const auto k = static_cast<std::size_t>(a.obstacle);
        if (std::abs(d) > 2 * rwin || (obstacles_[k].closed() && std::abs(a.v - b.v) > 0.5 * obstacle_period_[k])) continue;
        const double owin = window_ * obstacle_period_[k];
        Merge m{k, a.u + 0.5 * d, 0.5 * std::abs(d) + rwin, 0, 0};
        // Foot points of the stretch's ends (from the nearer contact), then of points along it.
        const double sgn = d >= 0 ? 1.0 : -1.0;
        double v_first = a.v, v_last = b.v;
        depth_in_solid(g, m.u_mid - sgn * m.u_half, k, v_first);
        depth_in_solid(g, m.u_mid + sgn * m.u_half, k, v_last);
        m.v_lo = std::min({a.v, b.v, v_first, v_last}) - owin;
        m.v_hi = std::max({a.v, b.v, v_first, v_last}) + owin;
        constexpr int kDepthSamples = 48;
        for (int q = 0; q <= kDepthSamples; ++q) {
          const double f = static_cast<double>(q) / kDepthSamples;
          double v = v_first + f * (v_last - v_first);
          if (depth_in_solid(g, m.u_mid + sgn * (2 * f - 1) * m.u_half, k, v) > depth_tol) {
            if (why) *why = "the robot enters obstacle " + std::to_string(k) + " where two contacts merge";
            return false;
          }
        }
        merges.push_back(m);
      }
    for (std::size_t k = 0; k < obstacle_poly_.size(); ++k) {
      const auto& op = obstacle_poly_[k];
      const double owin = window_ * obstacle_period_[k];
      for (std::size_t i = 0; i + 1 < rp.size(); ++i) {
        const Pt& a = rp[i];
        const Pt& b = rp[i + 1];
        const double xmin = std::min(a.x, b.x), xmax = std::max(a.x, b.x), ymin = std::min(a.y, b.y),
                     ymax = std::max(a.y, b.y);
        for (std::size_t j = 0; j + 1 < op.size(); ++j) {
          const Pt& p = op[j];
          const Pt& q = op[j + 1];
          if (std::max(p.x, q.x) < xmin || std::min(p.x, q.x) > xmax || std::max(p.y, q.y) < ymin ||
              std::min(p.y, q.y) > ymax)
            continue;
          if (!segments_cross(a, b, p, q)) continue;
          bool near_contact = false;
          for (const auto& ct : g.contacts)
            if (ct.obstacle == static_cast<int>(k) && near(a.t, b.t, ct.u, rwin, robot_period_, true) &&
                near(p.t, q.t, ct.v, owin, obstacle_period_[k], obstacles_[k].closed()))
              near_contact = true;
          for (const Merge& m : merges)
            if (m.k == k && std::min(std::abs(std::remainder(a.t - m.u_mid, robot_period_)),
                                     std::abs(std::remainder(b.t - m.u_mid, robot_period_))) <= m.u_half &&
                std::max(p.t, q.t) >= m.v_lo && std::min(p.t, q.t) <= m.v_hi)
              near_contact = true;
          if (!near_contact) {
            if (why)
              *why = "the robot crosses obstacle " + std::to_string(k) + " near robot u = " + std::to_string(0.5 * (a.t + b.t)) +
                     ", obstacle v = " + std::to_string(0.5 * (p.t + q.t));
            if (hit) *hit = {true, 0.5 * (a.t + b.t), 0.5 * (p.t + q.t), static_cast<int>(k)};
            return false;
          }
        }
      }
    }
    // Containment (closed obstacles): the robot inside a solid blob, outside a wall, or a blob inside the robot.
    for (std::size_t k = 0; k < obstacle_poly_.size(); ++k) {
      if (!obstacles_[k].closed()) continue;
      const Pt probe = far_point(rp, g, static_cast<int>(k), true);
      const int w = winding(obstacle_poly_[k], probe);
      if ((closed_area_[k] > 0 && w != 0) || (closed_area_[k] < 0 && w == 0)) {
        if (why) *why = "the robot lies in the solid of obstacle " + std::to_string(k);
        return false;
      }
      if (closed_area_[k] > 0) {
        const Pt oprobe = far_point(obstacle_poly_[k], g, static_cast<int>(k), false);
        if (winding(rp, oprobe) != 0) {
          if (why) *why = "obstacle " + std::to_string(k) + " lies inside the robot";
          return false;
        }
      }
    }
    return true;
  }

 private:
  /// How far the placed robot point S(u) lies inside obstacle k's solid (on the left of the
  /// obstacle): its offset along the obstacle's left normal at the foot point found by Newton
  /// from v (negative: outside); v becomes the foot point's parameter.
  double depth_in_solid(const GraphSample& g, double u, std::size_t k, double& v) const {
    const double c = std::cos(g.q[2]), s = std::sin(g.q[2]);
    const Vec2 r = robot_.evaluate(wrap_to(u, robot_.domain_lo().to_double(), robot_period_));
    const Vec2 p{c * r[0] - s * r[1] + g.q[0], s * r[0] + c * r[1] + g.q[1]};
    const NurbsCurve& o = obstacles_[k];
    const double lo = o.domain_lo().to_double(), hi = o.domain_hi().to_double();
    for (int it = 0; it < 30; ++it) {
      const auto d = o.derivatives(o.closed() ? wrap_to(v, lo, hi - lo) : std::clamp(v, lo, hi), 2);
      const double f = (d[0][0] - p[0]) * d[1][0] + (d[0][1] - p[1]) * d[1][1];
      const double df = d[1][0] * d[1][0] + d[1][1] * d[1][1] + (d[0][0] - p[0]) * d[2][0] + (d[0][1] - p[1]) * d[2][1];
      if (!(std::abs(df) > 0)) break;
      v -= f / df;
    }
    if (!o.closed()) v = std::clamp(v, lo, hi);
    const auto d = o.derivatives(o.closed() ? wrap_to(v, lo, hi - lo) : v, 2);
    // Newton may stop at the farthest point instead (the robot stretch of a notch holding a
    // small peg, whose contacts are far apart on the peg): no foot point, no depth.
    if (!(d[1][0] * d[1][0] + d[1][1] * d[1][1] + (d[0][0] - p[0]) * d[2][0] + (d[0][1] - p[1]) * d[2][1] > 0))
      return -std::numeric_limits<double>::infinity();
    const double len = std::hypot(d[1][0], d[1][1]);
    return ((p[0] - d[0][0]) * -d[1][1] + (p[1] - d[0][1]) * d[1][0]) / len;
  }
  static bool segments_cross(const Pt& a, const Pt& b, const Pt& p, const Pt& q) {
    const double d1 = orient(a, b, p), d2 = orient(a, b, q), d3 = orient(p, q, a), d4 = orient(p, q, b);
    return ((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0));
  }
  /// The parameter segment [t0, t1] comes within `win` of t (modulo the period when periodic).
  static bool near(double t0, double t1, double t, double win, double period, bool periodic) {
    auto dist = [&](double a) {
      double d = std::abs(a - t);
      if (periodic) d = std::min(d, std::abs(period - d));
      return d;
    };
    if (std::min(t0, t1) <= t && t <= std::max(t0, t1)) return true;
    return dist(t0) <= win || dist(t1) <= win;
  }
  /// A polyline vertex away from every contact with obstacle k (robot side or obstacle side).
  Pt far_point(const std::vector<Pt>& poly, const GraphSample& g, int k, bool robot_side) const {
    double best = -1;
    Pt out = poly.front();
    for (std::size_t i = 0; i < poly.size(); i += std::max<std::size_t>(1, poly.size() / 64)) {
      double d = 1e300;
      for (const auto& ct : g.contacts) {
        if (!robot_side && ct.obstacle != k) continue;
        const double period = robot_side ? robot_period_ : obstacle_period_[static_cast<std::size_t>(k)];
        double e = std::abs(poly[i].t - (robot_side ? ct.u : ct.v));
        e = std::min(e, std::abs(period - e));
        d = std::min(d, e);
      }
      if (d > best) best = d, out = poly[i];
    }
    return out;
  }

  const NurbsCurve& robot_;
  const std::vector<NurbsCurve>& obstacles_;
  std::vector<Pt> robot_poly_;
  std::vector<std::vector<Pt>> obstacle_poly_;
  std::vector<double> closed_area_, obstacle_period_;
  double robot_period_ = 1;
  double window_ = 0.02;  ///< parameter window around a contact (fraction of the period)
};

/// True when subdivision with range tests alone proves that the system has no solution: every
/// box, within max_boxes, is excluded by an equation whose Bernstein coefficients all have one
/// strict sign (certified with interval coefficients) or by a side-condition certainly violated.
/// A cheap filter before the curve solver (most piece tuples that survive pruning are empty);
/// false means only "not proved empty this way".
bool proved_empty(const PolySystem<Interval>& sys, std::size_t max_boxes) {
  struct Box {
    std::vector<std::pair<Rational, Rational>> box;
    std::vector<BernsteinPoly<Interval>> eqs, conds;
  };
  std::vector<Box> stack;
  stack.push_back({sys.box, sys.equations, {}});
  for (const auto& c : sys.conditions) stack.back().conds.push_back(c.poly);
  std::vector<double> width;
  for (const auto& b : sys.box) width.push_back((b.second - b.first).to_double());
  std::size_t count = 0;
  while (!stack.empty()) {
    Box b = std::move(stack.back());
    stack.pop_back();
    if (++count > max_boxes) return false;
    bool excluded = false;
    for (const auto& e : b.eqs) {
      const Sign3 sg = e.sign();
      if (sg == Sign3::Positive || sg == Sign3::Negative) excluded = true;
    }
    for (std::size_t k = 0; k < b.conds.size() && !excluded; ++k) {
      const Sign3 sg = b.conds[k].sign();
      const int want = sys.conditions[k].sign;
      if (sg == Sign3::Zero || (want > 0 && sg == Sign3::Negative) || (want < 0 && sg == Sign3::Positive)) excluded = true;
    }
    if (excluded) continue;
    int var = 0;
    double best = -1;
    for (std::size_t j = 0; j < b.box.size(); ++j) {
      const double rel = (b.box[j].second - b.box[j].first).to_double() / width[j];
      if (rel > best) best = rel, var = static_cast<int>(j);
    }
    const Rational mid = (b.box[static_cast<std::size_t>(var)].first + b.box[static_cast<std::size_t>(var)].second) / Rational(2);
    Box lo = b, hi = std::move(b);
    lo.box[static_cast<std::size_t>(var)].second = mid;
    hi.box[static_cast<std::size_t>(var)].first = mid;
    auto split = [&](std::vector<BernsteinPoly<Interval>>& l, std::vector<BernsteinPoly<Interval>>& h) {
      for (std::size_t k = 0; k < l.size(); ++k) {
        if (!l[k].depends_on(var)) continue;
        auto [a, c] = l[k].subdivide(var, mid);
        l[k] = std::move(a);
        h[k] = std::move(c);
      }
    };
    split(lo.eqs, hi.eqs);
    split(lo.conds, hi.conds);
    stack.push_back(std::move(lo));
    stack.push_back(std::move(hi));
  }
  return true;
}

/// Same contacts as unordered pairs, parameters equal up to tol (modulo the periods of closed curves);
/// robot parameters only when compare_u (an implicit robot has none: equal obstacle points at
/// one configuration are equal robot points).
bool same_contacts(const GraphSample& a, const GraphSample& b, double tol, double robot_period,
                   const std::vector<double>& obstacle_period, const std::vector<bool>& obstacle_closed,
                   bool compare_u) {
  if (a.contacts.size() != b.contacts.size()) return false;
  auto close = [&](double x, double y, double period, bool periodic) {
    double d = std::abs(x - y);
    if (periodic) d = std::min(d, std::abs(period - d));
    return d <= tol * std::max(1.0, period);
  };
  auto match = [&](const GraphContact& p, const GraphContact& q) {
    const auto k = static_cast<std::size_t>(p.obstacle);
    return p.obstacle == q.obstacle && (!compare_u || close(p.u, q.u, robot_period, true)) &&
           close(p.v, q.v, obstacle_period[k], obstacle_closed[k]);
  };
  std::vector<int> perm(a.contacts.size());
  std::iota(perm.begin(), perm.end(), 0);
  do {
    bool ok = true;
    for (std::size_t i = 0; i < perm.size() && ok; ++i) ok = match(a.contacts[i], b.contacts[static_cast<std::size_t>(perm[i])]);
    if (ok) return true;
  } while (std::next_permutation(perm.begin(), perm.end()));
  return false;
}

/// Damped Newton on a square exact system from x (evaluated in double, each equation scaled by
/// its largest coefficient). Returns the last scaled residual; *last_step the last step's size.
double newton(const PolySystem<Rational>& sys, std::vector<double>& x, double* last_step) {
  const int n = sys.num_unknowns();
  const PolySystem<double> ds = sys.cast<double>();
  std::vector<std::vector<BernsteinPoly<double>>> jac(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) jac[static_cast<std::size_t>(i)].push_back(ds.equations[static_cast<std::size_t>(i)].derivative(j));
  std::vector<double> scale_eq(static_cast<std::size_t>(n), 1.0);
  for (int i = 0; i < n; ++i) {
    double m = 0;
    for (double c : ds.equations[static_cast<std::size_t>(i)].coefficients()) m = std::max(m, std::abs(c));
    scale_eq[static_cast<std::size_t>(i)] = m > 0 ? m : 1.0;
  }
  double res = 1;
  *last_step = 0;
  for (int it = 0; it < 40; ++it) {
    Eigen::VectorXd f(n);
    Eigen::MatrixXd J(n, n);
    for (int i = 0; i < n; ++i) {
      f(i) = ds.equations[static_cast<std::size_t>(i)].evaluate(x) / scale_eq[static_cast<std::size_t>(i)];
      for (int j = 0; j < n; ++j)
        J(i, j) = jac[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)].evaluate(x) / scale_eq[static_cast<std::size_t>(i)];
    }
    res = f.cwiseAbs().maxCoeff();
    if (res < 1e-15) break;
    const Eigen::VectorXd dx = J.fullPivLu().solve(f);
    if (!dx.allFinite()) break;
    // Damped: at most a tenth of each unknown's domain per step.
    double t = 1;
    for (int j = 0; j < n; ++j) {
      const double w = (sys.box[static_cast<std::size_t>(j)].second - sys.box[static_cast<std::size_t>(j)].first).to_double();
      if (std::abs(dx(j)) * t > 0.1 * w) t = 0.1 * w / std::abs(dx(j));
    }
    *last_step = 0;
    for (int j = 0; j < n; ++j) {
      x[static_cast<std::size_t>(j)] -= t * dx(j);
      *last_step = std::max(*last_step, std::abs(t * dx(j)));
    }
  }
  return res;
}

/// True when x lies in the system's box.
bool inside_box(const PolySystem<Rational>& sys, const std::vector<double>& x) {
  for (std::size_t j = 0; j < x.size(); ++j)
    if (!std::isfinite(x[j]) || Rational(x[j]) < sys.box[j].first || Rational(x[j]) > sys.box[j].second) return false;
  return true;
}

/// Exactly one root of the square system proved unique (Krawczyk, zero-dimensional solver) in a
/// tiny box around the Newton point x: half-width 1e-6 of each unknown's domain (at least ten
/// times the last Newton step), clipped to the system's box. The root, or nullopt with the reason.
std::optional<std::vector<double>> prove_single_root(const PolySystem<Rational>& sys, const std::vector<double>& x,
                                                     double last_step, std::string* how) {
  PolySystem<Rational> small = sys;
  for (std::size_t j = 0; j < small.box.size(); ++j) {
    auto& bj = small.box[j];
    const double w = (bj.second - bj.first).to_double();
    const double h = std::max({1e-6 * w, 10 * last_step, 1e-14});
    const Rational lo = std::max(bj.first, Rational(x[j] - h));
    const Rational hi = std::min(bj.second, Rational(x[j] + h));
    if (!(lo < hi)) {
      *how = "the 3-contact point lies outside the pieces";
      return std::nullopt;
    }
    bj = {lo, hi};
  }
  restrict_to_own_box(small);
  small.exact_equations.reset();
  SolverOptions zo;
  zo.max_boxes = 400;
  zo.tolerance = 1e-300;
  const SolveResult zr = solve_zero_dim(small.cast<Interval>(), zo);
  if (zr.roots.size() != 1 || zr.roots[0].status != RootStatus::CertifiedUnique) {
    *how = std::to_string(zr.roots.size()) + " root box(es) near the Newton point, not one proved root" +
           (zr.roots.empty() ? std::string() : " (" + zr.roots[0].reason + ")");
    return std::nullopt;
  }
  return zr.roots[0].value;
}

/// The 3-contact root near x0: Newton on build()'s system; when the Newton point leaves the
/// system's box, reselect(x) chooses the pieces and chart again (false with *how: give up) and
/// Newton runs once more from there; then exactly one root proved (prove_single_root).
std::optional<std::vector<double>> newton_then_prove(const std::function<PolySystem<Rational>()>& build,
                                                     std::vector<double> x0,
                                                     const std::function<bool(std::vector<double>&, std::string*)>& reselect,
                                                     std::string* how) {
  PolySystem<Rational> sys;
  std::vector<double> x;
  double res = 1, last_step = 0;
  for (int attempt = 0; attempt < 2; ++attempt) {
    try {
      sys = build();
    } catch (const DomainError& e) {
      *how = e.what();
      return std::nullopt;
    }
    x = x0;
    res = newton(sys, x, &last_step);
    if (!(res < 1e-10) || attempt == 1 || inside_box(sys, x)) break;
    if (!reselect(x, how)) return std::nullopt;
    x0 = x;
  }
  if (!(res < 1e-10)) {
    *how = "Newton on the 3-contact system did not converge";
    return std::nullopt;
  }
  return prove_single_root(sys, x, last_step, how);
}

/// Periods, closedness, domains and Bezier pieces of the obstacle curves.
struct ObstacleDomains {
  std::vector<double> period;
  std::vector<bool> closed;
  std::vector<std::array<double, 2>> domain;
  std::vector<std::vector<RationalBezierPiece>> pieces;
  explicit ObstacleDomains(const std::vector<NurbsCurve>& obstacles) {
    for (const auto& o : obstacles) {
      period.push_back((o.domain_hi() - o.domain_lo()).to_double());
      closed.push_back(o.closed());
      domain.push_back({o.domain_lo().to_double(), o.domain_hi().to_double()});
      pieces.push_back(o.bezier_pieces());
    }
  }
};

int piece_of(const std::vector<RationalBezierPiece>& ps, double u) {
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (u >= ps[i].u0.to_double() && u <= ps[i].u1.to_double()) return static_cast<int>(i);
  return -1;
}

/// Sampled free test of an implicit robot's configuration (double arithmetic: no claims): an
/// obstacle point away from the contacts inside the robot (F < 0 in the robot's frame), a
/// contact violating the curvature condition, or a robot interior point inside an obstacle's
/// solid (which also catches containment).
class ImplicitFreeChecker {
 public:
  ImplicitFreeChecker(const ImplicitRobotSlice& robot, const std::vector<NurbsCurve>& obstacles, int per_piece)
      : robot_(robot), obstacles_(obstacles) {
    for (const auto& o : obstacles) {
      poly_.push_back(sample(o, per_piece));
      period_.push_back((o.domain_hi() - o.domain_lo()).to_double());
      area_.push_back(o.closed() ? o.signed_area() : 0.0);
    }
    const std::array<double, 4> b{robot.box[0].to_double(), robot.box[1].to_double(), robot.box[2].to_double(),
                                  robot.box[3].to_double()};
    box_ = b;
    const double m = std::max({std::abs(b[0]), std::abs(b[1]), std::abs(b[2]), std::abs(b[3]), 1e-300});
    for (const auto& t : robot.terms) fscale_ += std::abs(t.c.to_double()) * std::pow(m, t.i + t.j);
    // Interior points at least 1% of the box size inside the robot (so that a touching
    // configuration does not count them as overlaps through the polylines' chord error).
    const int n = 48;
    const double delta = 0.01 * std::max(b[2] - b[0], b[3] - b[1]);
    for (int i = 0; i <= n; ++i)
      for (int j = 0; j <= n; ++j) {
        const double x = b[0] + (b[2] - b[0]) * i / n, y = b[1] + (b[3] - b[1]) * j / n;
        const auto f = robot.jet(x, y);
        const double g = std::hypot(f[1], f[2]);
        if (f[0] < 0 && (g == 0 || -f[0] / g > delta)) interior_.push_back({x, y});
      }
  }

  bool free(const GraphSample& g, std::string* why, FreeHit* hit) const {
    RigidConfiguration q;
    q.x = g.q[0], q.y = g.q[1], q.theta = g.q[2];
    for (const auto& ct : g.contacts) {
      const auto& o = obstacles_[static_cast<std::size_t>(ct.obstacle)];
      const Vec2 d = o.evaluate(ct.v);
      const auto p = ImplicitContactBuilder::robot_point(q, {d[0], d[1]});
      const double kr = robot_.curvature(p[0], p[1]), ko = o.curvature(ct.v);
      if (kr + ko < -1e-9 * (std::abs(kr) + std::abs(ko) + 1)) {
        if (why) *why = "curvature condition fails at a contact";
        return false;
      }
    }
    double deepest = 0;
    for (std::size_t k = 0; k < poly_.size(); ++k) {
      const double win = window_ * period_[k];
      for (const auto& pt : poly_[k]) {
        bool near = false;
        for (const auto& ct : g.contacts) {
          if (ct.obstacle != static_cast<int>(k)) continue;
          double d = std::abs(pt.t - ct.v);
          if (obstacles_[k].closed()) d = std::min(d, std::abs(period_[k] - d));
          if (d <= win) near = true;
        }
        if (near) continue;
        const auto p = ImplicitContactBuilder::robot_point(q, {pt.x, pt.y});
        if (p[0] < box_[0] || p[0] > box_[2] || p[1] < box_[1] || p[1] > box_[3]) continue;
        const double f = robot_.value(p[0], p[1]);
        if (f < -1e-9 * fscale_ && f < deepest) {
          deepest = f;
          if (why) *why = "obstacle " + std::to_string(k) + " enters the robot";
          if (hit) *hit = {true, 0, pt.t, static_cast<int>(k)};
        }
      }
    }
    if (deepest < 0) return false;
    const double c = std::cos(g.q[2]), s = std::sin(g.q[2]);
    for (std::size_t k = 0; k < poly_.size(); ++k) {
      if (!obstacles_[k].closed()) continue;
      for (const auto& ip : interior_) {
        const double wx = c * ip[0] - s * ip[1] + g.q[0], wy = s * ip[0] + c * ip[1] + g.q[1];
        const int w = winding(poly_[k], {wx, wy, 0});
        if ((area_[k] > 0 && w != 0) || (area_[k] < 0 && w == 0)) {
          if (why) *why = "the robot overlaps the solid of obstacle " + std::to_string(k);
          return false;
        }
      }
    }
    return true;
  }

 private:
  const ImplicitRobotSlice& robot_;
  const std::vector<NurbsCurve>& obstacles_;
  std::vector<std::vector<Pt>> poly_;
  std::vector<double> period_, area_;
  std::array<double, 4> box_{};
  std::vector<std::array<double, 2>> interior_;
  double fscale_ = 0;
  double window_ = 0.02;  ///< obstacle parameter window around a contact (fraction of the period)
};

/// What the assembly needs from a robot model: the tuples' systems and names, the map from a
/// solution point to a configuration with its contacts, the sampled free test, the 3-contact
/// refinement, and the diagonal band test.
struct Model {
  std::size_t tuples = 0;
  std::function<PolySystem<Rational>(std::size_t)> build;
  std::function<std::string(std::size_t)> name;
  std::function<GraphSample(std::size_t, const std::vector<double>&)> sample;
  std::function<bool(const GraphSample&, std::string*, FreeHit*)> free;
  std::function<std::optional<GraphSample>(const GraphSample&, const GraphSample&, const FreeHit&, std::string*)> refine_three;
  std::function<bool(const GraphSample&)> in_band;
  std::function<PlacementResult(const GraphSample&)> certify;  ///< certified placement check (may be empty)
  std::string band_reason;
  bool compare_u = true;    ///< contacts carry robot parameters
  double robot_period = 1;  ///< of the robot parameter (compare_u)
  double scale = 1;         ///< coordinate scale of the scene (tolerances)
  std::array<std::string, 5> unknown_names{"u1", "v1", "u2", "v2", "s"};
  std::array<double, 5> whole_domain{1, 1, 1, 1, 4};  ///< per unknown (s: both charts)
  /// Tuples from this index on are band sweep tuples (band_sweep.hpp): a system that cannot be
  /// built is noted instead of failing the build, their side-condition points are cell faces
  /// shared with neighbouring tuples, and a point where the two contacts merge is an order-4
  /// contact that ends the curve.
  std::size_t first_sweep = std::numeric_limits<std::size_t>::max();
};

void check_options(const RigidGraphOptions& options) {
  if (!(options.diagonal_margin > 0 && options.diagonal_margin < 0.5))
    throw DomainError("rigid graph: the diagonal margin must lie in (0, 1/2) (a fraction of the robot's domain)");
  if (!(options.theta_weight >= 0)) throw DomainError("rigid graph: the theta weight must be >= 0");
  if (options.band_sweep && options.obstacle_cells)
    throw DomainError("rigid graph: the band sweep solves the default cover's band; it cannot be combined with obstacle cells");
  if (options.certified_checks_per_edge < 0 || options.certified_checks_per_edge > 1000)
    throw DomainError("rigid graph: certified_checks_per_edge must lie in [0, 1000]");
  if (options.free_check_samples < 4 || options.free_check_samples > 4096)
    throw DomainError("rigid graph: free_check_samples must lie in [4, 4096]");
}

double scene_scale(const std::vector<NurbsCurve>& obstacles, const std::array<double, 4>& robot_box) {
  double scale = 1.0;
  for (const auto& o : obstacles) {
    const auto bb = o.bounding_box();
    scale = std::max({scale, std::abs(bb[0]), std::abs(bb[1]), std::abs(bb[2]), std::abs(bb[3])});
  }
  return std::max({scale, std::abs(robot_box[0]), std::abs(robot_box[1]), std::abs(robot_box[2]), std::abs(robot_box[3])});
}

/// A 3-contact configuration as a sample of the 2-contact curve it ends: its first two contacts.
GraphSample on_the_curve(GraphSample three) {
  three.contacts.resize(2);
  if (three.robot_points.size() > 2) three.robot_points.resize(2);
  return three;
}

/// Runs job(i) for every i in [0, n) on the graph's threads (options.threads, else one per
/// core), in any order; past the time limit no new job starts (the rest are left undone) unless
/// not `bounded`. The first exception a job throws is rethrown here.
template <class Job>
void run_on_threads(std::size_t n, Job&& job, const RigidGraphOptions& options, Clock::time_point t_start, bool bounded = true) {
  std::atomic<std::size_t> next{0};
  std::exception_ptr failed;
  std::mutex failed_mutex;
  auto work = [&]() {
    try {
      for (std::size_t i = next++; i < n; i = next++) {
        if (bounded && options.time_limit_seconds > 0 && since(t_start) > options.time_limit_seconds) return;
        job(i);
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(failed_mutex);
      if (!failed) failed = std::current_exception();
    }
  };
  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  const unsigned nt = std::max(1u, options.threads > 0 ? options.threads : hw);
  {
    std::vector<std::jthread> pool;
    for (unsigned k = 1; k < nt; ++k) pool.emplace_back(work);
    work();
  }
  if (failed) std::rethrow_exception(failed);
}

/// Solves the model's tuples, stitches, trims to the free parts (the graph's stats and notes
/// from the enumeration are in g already).
RigidGraph assemble(const Model& m, const std::vector<NurbsCurve>& obstacles, const RigidGraphOptions& options,
                    Clock::time_point t_start, RigidGraph g) {
  RigidGraphStats& st = g.stats;
  const double robot_period = m.robot_period;
  const double scale = m.scale;
  const ObstacleDomains od(obstacles);
  const std::vector<double>& obstacle_period = od.period;
  const std::vector<bool>& obstacle_closed = od.closed;
  const std::vector<std::array<double, 2>>& obstacle_domain = od.domain;
  std::vector<Piece> pieces;
  std::vector<Node> nodes;
  UnionFind uf;
  std::size_t unsolved = 0;
  std::size_t degenerate = 0;
  std::size_t budget_tuples = 0;
  double last_progress = -1;
  double examined_volume = 0;

  // Solve the tuples on worker threads (each solve is independent; the kernels keep their
  // rounding mode and caches per thread). Results are assembled below in tuple order, so the
  // graph does not depend on the thread count (only on which tuples a budget left unsolved).
  struct Solved {
    bool done = false;
    bool empty = false;  ///< proved empty by proved_empty (no curve solve)
    CurveSolveResult r;
    std::string build_error;  ///< a band sweep tuple whose system could not be built
    double build_s = 0;
    double volume = 0;  ///< of the tuple's box, each side over its unknown's whole domain
    std::string stopped_by;  ///< which cap stopped a Budget solve
  };
  std::vector<Solved> solved(m.tuples);
  std::atomic<std::size_t> next{0}, boxes_used{0}, finished{0};
  std::atomic<bool> stop{false};
  std::mutex progress_mutex;
  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  const unsigned threads = std::max(1u, std::min<unsigned>(options.threads > 0 ? options.threads : hw,
                                                           static_cast<unsigned>(std::max<std::size_t>(1, m.tuples))));
  std::exception_ptr failure;
  auto worker = [&]() {
    try {
      while (!stop.load()) {
        const std::size_t ti = next.fetch_add(1);
        if (ti >= m.tuples) return;
        const double elapsed = since(t_start);
        const std::size_t used = boxes_used.load();
        if ((options.time_limit_seconds > 0 && elapsed > options.time_limit_seconds) || used >= options.max_boxes) {
          stop = true;
          return;
        }
        if (options.progress) {
          std::lock_guard<std::mutex> lock(progress_mutex);
          if (elapsed - last_progress > 0.5) {
            last_progress = elapsed;
            std::fprintf(stderr, "\r[graph] stage solve: tuple %zu/%zu, boxes %zu, %.1f s   ", finished.load(),
                         m.tuples, used, elapsed);
          }
        }
        Solved& out = solved[ti];
        const auto tb = Clock::now();
        PolySystem<Interval> sys;
        try {
          sys = m.build(ti).cast<Interval>();
        } catch (const DomainError& e) {
          if (ti < m.first_sweep) throw;
          out.build_error = e.what();
          out.done = true;
          ++finished;
          continue;
        }
        out.build_s = since(tb);
        out.volume = 1;
        for (std::size_t j = 0; j < sys.box.size() && j < m.whole_domain.size(); ++j)
          out.volume *= (sys.box[j].second - sys.box[j].first).to_double() / m.whole_domain[j];
        if (ti >= m.first_sweep) out.volume = 0;  // band coordinates: not a part of the unknowns' domain
        if (options.quick_exclusion_boxes > 0 && proved_empty(sys, options.quick_exclusion_boxes)) {
          out.done = true;
          out.empty = true;
          ++finished;
          continue;
        }
        CurveSolverOptions so = options.solver;
        so.progress = false;
        so.keep_certificate = false;
        so.stop_on_degenerate = true;  // a degenerate tuple is reported as such, as a whole
        // Each thread may take its share of what is left of the box budget.
        const std::size_t left = options.max_boxes - std::min(options.max_boxes, used);
        const std::size_t share = left / threads + 1;
        so.max_boxes = std::max<std::size_t>(1, std::min({so.max_boxes, options.tuple_max_boxes, share}));
        auto cap = [&so](double x) { so.time_limit_seconds = so.time_limit_seconds > 0 ? std::min(so.time_limit_seconds, x) : x; };
        if (options.tuple_max_work > 0)
          so.max_work = so.max_work > 0 ? std::min(so.max_work, options.tuple_max_work) : options.tuple_max_work;
        if (options.tuple_time_limit_seconds > 0) cap(options.tuple_time_limit_seconds);
        if (options.time_limit_seconds > 0) cap(std::max(0.01, options.time_limit_seconds - since(t_start)));
        out.r = solve_curve(sys, so);
        if (out.r.status == CurveStatus::Budget) {
          const CurveSolveStats& rs = out.r.stats;
          const SolveCap cap = budget_cap(rs, so);
          out.stopped_by = cap == SolveCap::Boxes
                               ? (so.max_boxes == share && share < options.tuple_max_boxes
                                      ? "its share of the slice's remaining box budget (" + std::to_string(so.max_boxes) +
                                            " boxes; --max-boxes)"
                                      : "its box cap (" + std::to_string(so.max_boxes) + " boxes)")
                           : cap == SolveCap::Work
                               ? "its work cap (" + std::to_string(so.max_work) + " units, " +
                                     std::to_string(rs.boxes) + " boxes)"
                               : "a time limit (" + std::to_string(rs.boxes) + " boxes)";
        }
        out.done = true;
        boxes_used += out.r.stats.boxes;
        ++finished;
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(progress_mutex);
      if (!failure) failure = std::current_exception();
      stop = true;
    }
  };
  const auto pool_start = Clock::now();
  {
    std::vector<std::jthread> pool;
    for (unsigned k = 1; k < threads; ++k) pool.emplace_back(worker);
    worker();
  }
  if (failure) std::rethrow_exception(failure);
  st.seconds_solve = since(pool_start);

  for (std::size_t ti = 0; ti < m.tuples; ++ti) {
    if (!solved[ti].done) {
      ++unsolved;
      continue;
    }
    st.seconds_build += solved[ti].build_s;
    if (!solved[ti].build_error.empty()) {
      ++st.sweep_unbuilt;
      g.notes.push_back("tuple " + m.name(ti) + ": not solved: " + solved[ti].build_error +
                        "; the curves that enter this part of the band end at diagonal-margin vertices");
      continue;
    }
    examined_volume += solved[ti].volume;
    ++st.tuples_solved;
    if (solved[ti].empty) {
      ++st.tuples_proved_empty;
      continue;
    }
    const CurveSolveResult& r = solved[ti].r;
    const bool sweep = ti >= m.first_sweep;
    if (sweep) {
      ++st.sweep_tuples;
      st.sweep_boxes += r.stats.boxes;
    }
    st.boxes += r.stats.boxes;
    st.work += r.stats.work;
    st.boxes_excluded_region += r.stats.excluded_region;
    st.no_loop_polys_tried += r.stats.no_loop_polys_tried;
    st.no_loop_polys_proved += r.stats.no_loop_polys_proved;
    st.no_loop_hulls_tried += r.stats.no_loop_hulls_tried;
    st.no_loop_hulls_proved += r.stats.no_loop_hulls_proved;
    st.krawczyk_polys_tried += r.stats.krawczyk_polys_tried;
    st.krawczyk_polys_decided += r.stats.krawczyk_polys_decided;
    st.solver_edges += r.edges.size();
    st.total_length += r.stats.length;
    st.certified_length += r.stats.certified_length;
    if (r.status == CurveStatus::Degenerate && !r.degenerate_regions.empty()) {
      ++degenerate;
      g.notes.push_back("tuple " + m.name(ti) + ": the solution set is 2-dimensional in " +
                        std::to_string(r.degenerate_regions.size()) +
                        " region(s) (a rotationally symmetric contact, the paper's Fig. 3): not a curve");
    } else if (r.status == CurveStatus::Degenerate) {
      ++degenerate;
      g.notes.push_back("tuple " + m.name(ti) +
                        ": a singular 2-contact curve (the two contacts' conditions meet tangentially all along it, "
                        "as when the robot fits only along one curve of configurations: an ellipse in a circle of "
                        "its major diameter; numerical probe): its topology cannot be certified by subdivision, the "
                        "tuple is reported degenerate and its curve is not in the graph");
    } else if (r.status == CurveStatus::Budget) {
      ++budget_tuples;
      g.notes.push_back("tuple " + m.name(ti) + ": stopped by " + solved[ti].stopped_by +
                        "; what is listed is true but incomplete");
    }
    // Nodes: one per solver vertex.
    std::vector<int> node_of(r.vertices.size());
    for (std::size_t vi = 0; vi < r.vertices.size(); ++vi) {
      const CurveVertex& cv = r.vertices[vi];
      Node nd;
      nd.reason = cv.reason;
      std::vector<double> x = cv.point;
      if (x.size() != cv.box.size()) {
        x.clear();
        for (const auto& b : cv.box) x.push_back(0.5 * (b[0] + b[1]));
      }
      nd.at = m.sample(ti, x);
      // A band sweep's side-conditions are the cover's cell faces and the pieces' ends (and the
      // first contact's anti-parallel condition, which vanishes on the curve only at a zero
      // tangent): faces shared with the neighbouring tuples.
      const CurveVertexKind kind = sweep && cv.kind == CurveVertexKind::ConditionBoundary ? CurveVertexKind::DomainBoundary : cv.kind;
      if (sweep && kind == CurveVertexKind::DomainBoundary && nd.at.contacts.size() == 2 &&
          nd.at.contacts[0].obstacle == nd.at.contacts[1].obstacle) {
        // The face where the two contacts merge (u2 - u1 = 0): an order-4 contact.
        const auto k = static_cast<std::size_t>(nd.at.contacts[0].obstacle);
        double du = std::abs(nd.at.contacts[0].u - nd.at.contacts[1].u), dv = std::abs(nd.at.contacts[0].v - nd.at.contacts[1].v);
        du = std::min(du, std::abs(robot_period - du));
        if (obstacle_closed[k]) dv = std::min(dv, std::abs(obstacle_period[k] - dv));
        if (du <= 1e-9 * robot_period && dv <= 1e-9 * std::max(1.0, obstacle_period[k])) {
          nd.kind = GraphVertexKind::CurvatureContact;
          nd.reason = std::string("the two contacts merge (an order-4 contact: the band system's ") +
                      (cv.certified ? "proved boundary point" : "unproved point") + " on the face u2 - u1 = 0, " + m.name(ti) +
                      (cv.certified ? "" : ": " + cv.reason) + "; its placement is sampled)";
          node_of[vi] = uf.add();
          nodes.push_back(std::move(nd));
          continue;
        }
      }
      switch (kind) {
        case CurveVertexKind::DomainBoundary: {
          // Which face: an obstacle end of an open curve is a true end; every other face is shared.
          nd.kind = GraphVertexKind::Unresolved;
          nd.stitchable = true;
          for (std::size_t c = 0; c < nd.at.contacts.size(); ++c) {
            const int ok = nd.at.contacts[c].obstacle;
            const auto& dom = obstacle_domain[static_cast<std::size_t>(ok)];
            const double v = nd.at.contacts[c].v;
            const double tol = 1e-9 * (std::abs(dom[1] - dom[0]) + 1);
            if (!obstacle_closed[static_cast<std::size_t>(ok)] &&
                (std::abs(v - dom[0]) <= tol || std::abs(v - dom[1]) <= tol)) {
              nd.kind = GraphVertexKind::ObstacleEnd;
              nd.stitchable = false;
              nd.reason = "contact " + std::to_string(c + 1) + " reaches an end of obstacle " + std::to_string(ok);
            }
          }
          break;
        }
        case CurveVertexKind::ConditionBoundary:
          // dot(R S', D') = 0 together with the tangency: a zero tangent (the curves are regular).
          nd.kind = GraphVertexKind::Unresolved;
          nd.reason = "an anti-parallel side-condition vanishes on the curve (degenerate tangent): " + cv.reason;
          break;
        case CurveVertexKind::Singular: nd.kind = GraphVertexKind::Singular; break;
        case CurveVertexKind::Unresolved:
        case CurveVertexKind::Isolated: nd.kind = GraphVertexKind::Unresolved; break;
        case CurveVertexKind::Budget: nd.kind = GraphVertexKind::Budget; break;
        case CurveVertexKind::Degenerate: nd.kind = GraphVertexKind::Degenerate; break;
        case CurveVertexKind::LoopPoint: nd.kind = GraphVertexKind::Loop; break;
      }
      node_of[vi] = uf.add();
      nodes.push_back(std::move(nd));
    }
    for (const CurveEdge& ce : r.edges) {
      Piece p;
      for (const auto& x : ce.samples) p.samples.push_back(m.sample(ti, x));
      if (p.samples.empty()) continue;
      p.topology_certified = ce.certified;
      p.reason = ce.reason;
      p.node[0] = node_of[static_cast<std::size_t>(ce.from)];
      p.node[1] = node_of[static_cast<std::size_t>(ce.to)];
      const int id = static_cast<int>(pieces.size());
      nodes[static_cast<std::size_t>(p.node[0])].ends.push_back({id, 0});
      nodes[static_cast<std::size_t>(p.node[1])].ends.push_back({id, 1});
      pieces.push_back(std::move(p));
    }
    // Degenerate regions / budget / isolated vertices without edges are still reported.
  }
  if (options.progress) std::fprintf(stderr, "\n");
  st.tuples_degenerate = degenerate;
  st.unknown_names = m.unknown_names;
  st.examined_domain.fill(std::pow(examined_volume, 1.0 / 5));
  if (budget_tuples > 0) g.status = "budget";
  if (unsolved > 0) {
    g.status = "budget";
    g.notes.push_back(std::to_string(unsolved) + " of " + std::to_string(m.tuples) +
                      " piece tuples were not solved (time limit or box budget): the graph is partial");
  }

  // Stitch: pair stitchable nodes at the same configuration with the same contacts.
  const auto ta = Clock::now();
  const double tol = 1e-7;
  std::vector<int> stitch;
  for (std::size_t i = 0; i < nodes.size(); ++i)
    if (nodes[i].stitchable && !nodes[i].ends.empty()) stitch.push_back(static_cast<int>(i));
  std::sort(stitch.begin(), stitch.end(), [&](int a, int b) { return nodes[a].at.q[0] < nodes[b].at.q[0]; });
  std::vector<bool> matched(nodes.size(), false);
  for (std::size_t a = 0; a < stitch.size(); ++a) {
    const int i = stitch[a];
    if (matched[i]) continue;
    int best = -1;
    double best_d = tol * scale;
    for (std::size_t b = a + 1; b < stitch.size(); ++b) {
      const int j = stitch[b];
      if (nodes[j].at.q[0] - nodes[i].at.q[0] > tol * scale) break;
      if (matched[j]) continue;
      const double d = distance(nodes[i].at, nodes[j].at, scale);
      if (d <= best_d && same_contacts(nodes[i].at, nodes[j].at, 1e-7, robot_period, obstacle_period, obstacle_closed, m.compare_u))
        best = j, best_d = d;
    }
    if (best >= 0) {
      matched[i] = matched[best] = true;
      uf.unite(i, best);
    }
  }
  // Merged nodes: a pass-through node joins exactly two piece ends.
  std::map<int, std::vector<std::pair<int, int>>> ends_of;  // root -> ends
  std::map<int, int> rep;                                    // root -> a member node
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const int r = uf.find(static_cast<int>(i));
    auto& e = ends_of[r];
    e.insert(e.end(), nodes[i].ends.begin(), nodes[i].ends.end());
    if (!rep.count(r) || (nodes[i].stitchable && !matched[i])) rep[r] = static_cast<int>(i);
  }
  auto pass_through = [&](int root) {
    const int m = rep[root];
    const Node& nd = nodes[static_cast<std::size_t>(m)];
    if (ends_of[root].size() != 2) return false;
    if (nd.kind == GraphVertexKind::Loop) return true;
    return nd.stitchable && matched[static_cast<std::size_t>(m)];
  };
  std::map<int, int> vertex_of_root;
  auto vertex_for = [&](int root) {
    auto it = vertex_of_root.find(root);
    if (it != vertex_of_root.end()) return it->second;
    const Node& nd = nodes[static_cast<std::size_t>(rep[root])];
    GraphVertex v;
    v.id = static_cast<int>(g.vertices.size());
    v.kind = nd.kind;
    v.at = nd.at;
    v.reason = nd.reason;
    if (nd.stitchable && !matched[static_cast<std::size_t>(rep[root])]) {
      // No neighbour: the face borders the unanalysed diagonal band, or nothing continues it.
      if (m.in_band(nd.at)) {
        v.kind = GraphVertexKind::DiagonalMargin;
        v.reason = m.band_reason;
      } else {
        v.kind = GraphVertexKind::Unresolved;
        v.reason = "a curve reaches a piece or chart boundary and no continuation was found in the neighbouring tuple";
        if (budget_tuples > 0 || unsolved > 0)
          v.reason += " (" + std::to_string(budget_tuples + unsolved) +
                      " tuple(s) were stopped or not solved, see the notes: the continuation may lie in one)";
      }
    }
    v.certified = false;
    g.vertices.push_back(v);
    vertex_of_root[root] = v.id;
    return v.id;
  };
  // Walk chains between non-pass-through nodes, then the remaining cycles.
  std::vector<bool> used(pieces.size(), false);
  struct Chain {
    std::vector<GraphSample> samples;
    int from = -1, to = -1;
    bool closed = false, certified = true;
    std::string reason;
  };
  std::vector<Chain> chains;
  auto append = [&](Chain& ch, int piece, int side) {
    const Piece& p = pieces[static_cast<std::size_t>(piece)];
    ch.certified = ch.certified && p.topology_certified;
    if (!p.topology_certified && ch.reason.empty()) ch.reason = p.reason;
    std::vector<GraphSample> s = p.samples;
    if (side == 1) std::reverse(s.begin(), s.end());
    std::size_t first = 0;
    if (!ch.samples.empty() && distance(ch.samples.back(), s.front(), scale) <= tol * scale) first = 1;
    ch.samples.insert(ch.samples.end(), s.begin() + static_cast<std::ptrdiff_t>(std::min(first, s.size())), s.end());
  };
  auto walk = [&](int start_root, int piece, int side, Chain& ch) {
    // Enter `piece` at end `side`; leave through the other end; continue while pass-through.
    int root = start_root;
    while (true) {
      used[static_cast<std::size_t>(piece)] = true;
      append(ch, piece, side);
      const int other = pieces[static_cast<std::size_t>(piece)].node[1 - side];
      root = uf.find(other);
      if (!pass_through(root)) return root;
      // The other end at this node.
      const auto& e = ends_of[root];
      std::pair<int, int> next{-1, -1};
      for (const auto& x : e)
        if (!(x.first == piece && x.second == 1 - side)) next = x;
      if (next.first < 0 || used[static_cast<std::size_t>(next.first)]) return root;
      piece = next.first;
      side = next.second;
      if (root == start_root) return root;
    }
  };
  for (auto& [root, ends] : ends_of) {
    if (pass_through(root)) continue;
    for (const auto& [piece, side] : ends) {
      if (used[static_cast<std::size_t>(piece)]) continue;
      Chain ch;
      const int end_root = walk(root, piece, side, ch);
      ch.from = vertex_for(root);
      ch.to = vertex_for(end_root);
      chains.push_back(std::move(ch));
    }
  }
  for (std::size_t p = 0; p < pieces.size(); ++p) {
    if (used[p]) continue;
    const int root = uf.find(pieces[p].node[0]);
    Chain ch;
    walk(root, static_cast<int>(p), 0, ch);
    ch.closed = true;
    // A loop vertex at its first sample.
    GraphVertex v;
    v.id = static_cast<int>(g.vertices.size());
    v.kind = GraphVertexKind::Loop;
    v.at = ch.samples.front();
    v.reason = "an arbitrary point of a closed 2-contact loop";
    g.vertices.push_back(v);
    ch.from = ch.to = v.id;
    chains.push_back(std::move(ch));
  }
  // Vertices without edges (degenerate regions, isolated boxes, budget boxes) are reported too.
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const int r = uf.find(static_cast<int>(i));
    if (ends_of[r].empty() && nodes[i].kind != GraphVertexKind::Loop) vertex_for(r);
  }
  st.seconds_assemble = since(ta);

  // Free parts (sampled).
  const auto tf = Clock::now();
  // The sampled test of every sample, on the threads (the checkers are const); then each chain
  // in turn. Not bounded by the time limit: every sample needs its answer.
  std::vector<std::vector<char>> oks(chains.size());
  std::vector<std::vector<std::string>> whys(chains.size());
  std::vector<std::vector<FreeHit>> hitss(chains.size());
  std::vector<std::pair<std::size_t, std::size_t>> jobs;
  for (std::size_t c = 0; c < chains.size(); ++c) {
    const std::size_t n = chains[c].samples.size();
    oks[c].resize(n);
    whys[c].resize(n);
    hitss[c].resize(n);
    for (std::size_t i = 0; i < n; ++i) jobs.push_back({c, i});
  }
  run_on_threads(
      jobs.size(),
      [&](std::size_t t) {
        const auto [c, i] = jobs[t];
        oks[c][i] = m.free(chains[c].samples[i], &whys[c][i], &hitss[c][i]) ? 1 : 0;
      },
      options, t_start, false);
  for (std::size_t ci = 0; ci < chains.size(); ++ci) {
    Chain& ch = chains[ci];
    std::vector<char> ok = std::move(oks[ci]);
    std::vector<std::string> why = std::move(whys[ci]);
    std::vector<FreeHit> hits = std::move(hitss[ci]);
    const bool all_free = std::all_of(ok.begin(), ok.end(), [](char c) { return c != 0; });
    // A closed chain that is not free everywhere starts again at a sample that is not free (and
    // ends at a copy of it), so that no free run is cut at the arbitrary loop point: each run then
    // ends where the free part ends, and the loop vertex is left unused (dropped below).
    if (ch.closed && !all_free && ch.samples.size() >= 2) {
      if (distance(ch.samples.front(), ch.samples.back(), scale) <= tol * scale) {
        ch.samples.pop_back();
        ok.pop_back(), why.pop_back(), hits.pop_back();
      }
      const auto first_bad = static_cast<std::ptrdiff_t>(std::find(ok.begin(), ok.end(), 0) - ok.begin());
      std::rotate(ch.samples.begin(), ch.samples.begin() + first_bad, ch.samples.end());
      std::rotate(ok.begin(), ok.begin() + first_bad, ok.end());
      std::rotate(why.begin(), why.begin() + first_bad, why.end());
      std::rotate(hits.begin(), hits.begin() + first_bad, hits.end());
      ch.samples.push_back(ch.samples.front());
      ok.push_back(ok.front()), why.push_back(why.front()), hits.push_back(hits.front());
    }
    // Runs of free samples become edges.
    std::size_t i = 0;
    const std::size_t n = ch.samples.size();
    while (i < n) {
      if (!ok[i]) {
        ++i;
        continue;
      }
      std::size_t j = i;
      while (j + 1 < n && ok[j + 1]) ++j;
      GraphEdge e;
      e.id = static_cast<int>(g.edges.size());
      e.samples.assign(ch.samples.begin() + static_cast<std::ptrdiff_t>(i),
                       ch.samples.begin() + static_cast<std::ptrdiff_t>(j + 1));
      e.topology_certified = ch.certified;
      e.closed = ch.closed && all_free;
      // Where the free part ends: the 3-contact configuration between the last free sample and
      // the first penetrating one, when a crossing with a third piece is the cause and its root
      // can be proved; else a penetration vertex at the last free sample.
      auto end_vertex = [&](std::size_t at, std::size_t bad, bool at_end) {
        GraphVertex v;
        v.id = static_cast<int>(g.vertices.size());
        if (hits[bad].crossing) {
          std::string how;
          if (auto three = m.refine_three(ch.samples[at], ch.samples[bad], hits[bad], &how)) {
            v.kind = GraphVertexKind::ThreeContact;
            v.at = *three;
            v.reason = how + "; free status sampled";
            if (at_end)
              e.samples.push_back(on_the_curve(*three));
            else
              e.samples.insert(e.samples.begin(), on_the_curve(*three));
            ++st.three_contacts;
            g.vertices.push_back(v);
            return v.id;
          }
          v.reason = "no 3-contact root proved (" + how + "): ";
        }
        v.kind = GraphVertexKind::Penetration;
        v.at = ch.samples[at];
        v.reason += "the free part ends here (to the sampling step): next sample: " + why[bad];
        g.vertices.push_back(v);
        return v.id;
      };
      e.from = i == 0 ? ch.from : end_vertex(i, i - 1, false);
      e.to = j + 1 == n ? ch.to : end_vertex(j, j + 1, true);
      if (e.closed) e.to = e.from;
      e.reason = ch.certified ? "the free status is decided by sampling (certified placement checks at a few samples only)"
                              : "topology not certified: " + ch.reason;
      e.length = polyline_length(e.samples, options.theta_weight);
      if (e.samples.size() >= 2 || e.closed) g.edges.push_back(std::move(e));
      i = j + 1;
    }
  }
  st.seconds_free = since(tf);
  // The certified placement check (contact/placement.hpp) at a few samples of every edge. Where
  // it proves a collision at a sample that the sampled test passed, the edge is cut there: each
  // run of checks between proved collisions that holds a check proved contact-only becomes an
  // edge, its ends cut back from the collisions to the last samples proved contact-only
  // (bisection over the samples) and ending at a 3-contact vertex when one is proved there (the
  // crossing found starts Newton), else at a penetration vertex. A run with no check proved
  // contact-only is dropped, and so is an edge with no such run (a note says so). A closed loop
  // holding a collision is first opened there.
  const bool certify = m.certify && options.certified_checks_per_edge > 0;
  const auto tc = Clock::now();
  if (certify) {
    const std::size_t edge_count = g.edges.size();
    std::vector<GraphEdge> extra;          // further parts of edges cut at interior collisions
    std::vector<bool> drop(edge_count, false);
    std::vector<std::string> drop_notes;
    // Cuts an end of `e` whose check is a proved collision back to the nearest check proved
    // contact-only on the edge (at, res: the checks, in sample order; updated to the kept samples).
    auto cut_end = [&](GraphEdge& e, std::vector<std::size_t>& at, std::vector<PlacementResult>& res, bool at_end) {
      const std::size_t bad_check = at_end ? at.size() - 1 : 0;
      if (res[bad_check].status != PlacementStatus::Collision || e.closed || at.size() < 2) return;
      std::size_t good_check = bad_check;
      for (std::size_t j = 0; j < at.size(); ++j)
        if (res[j].status == PlacementStatus::Contact &&
            (good_check == bad_check || (at_end ? j > good_check : j < good_check)))
          good_check = j;
      if (good_check == bad_check) return;
      std::size_t lo = at[good_check], hi = at[bad_check];
      PlacementResult bad = res[bad_check];
      bool unknown_between = false;
      while ((lo > hi ? lo - hi : hi - lo) > 1) {
        const std::size_t mid = (lo + hi) / 2;
        const PlacementResult r = m.certify(e.samples[mid]);
        ++st.placement_checks;
        if (r.status == PlacementStatus::Collision) {
          hi = mid;
          bad = r;
        } else if (r.status == PlacementStatus::Contact) {
          lo = mid;
        } else {
          hi = mid;  // unknown: cut before it, conservatively
          unknown_between = true;
          bad = r;
        }
      }
      GraphVertex v;
      v.id = static_cast<int>(g.vertices.size());
      std::string how;
      std::optional<GraphSample> three;
      if (bad.crossing && !unknown_between)
        three = m.refine_three(e.samples[lo], e.samples[hi], FreeHit{true, bad.u, bad.v, bad.obstacle}, &how);
      std::vector<GraphSample> kept = at_end ? std::vector<GraphSample>(e.samples.begin(), e.samples.begin() + static_cast<std::ptrdiff_t>(lo) + 1)
                                             : std::vector<GraphSample>(e.samples.begin() + static_cast<std::ptrdiff_t>(lo), e.samples.end());
      if (three) {
        v.kind = GraphVertexKind::ThreeContact;
        v.at = *three;
        v.reason = how + "; found where the certified placement check proves the edge's sample beyond it in collision";
        if (at_end) kept.push_back(on_the_curve(*three));
        else kept.insert(kept.begin(), on_the_curve(*three));
        ++st.three_contacts;
      } else {
        v.kind = GraphVertexKind::Penetration;
        v.at = e.samples[lo];
        v.reason = std::string("the free part ends here (to the sampling step): the next sample is ") +
                   (unknown_between ? "not proved free (" : "proved in collision (") + bad.reason + ")" +
                   (how.empty() ? "" : "; no 3-contact root proved: " + how);
      }
      g.vertices.push_back(v);
      (at_end ? e.to : e.from) = v.id;
      e.samples = std::move(kept);
      // The checks now refer to the kept samples: shift or drop.
      std::vector<std::size_t> at2;
      std::vector<PlacementResult> res2;
      for (std::size_t j = 0; j < at.size(); ++j) {
        if (at_end ? at[j] > lo : at[j] < lo) continue;
        at2.push_back(at_end ? at[j] : at[j] - lo + (three ? 1 : 0));
        res2.push_back(res[j]);
      }
      at = std::move(at2);
      res = std::move(res2);
      ++st.edges_trimmed;
    };
    auto finish = [&](GraphEdge& e, const std::vector<std::size_t>& at, const std::vector<PlacementResult>& res) {
      e.length = polyline_length(e.samples, options.theta_weight);
      e.placement.clear();
      for (std::size_t j = 0; j < at.size(); ++j) e.placement.push_back({static_cast<int>(at[j]), to_string(res[j].status), res[j].reason});
    };
    auto describe = [&](const GraphEdge& e) {
      auto at = [&](const GraphSample& s) {
        char b[96];
        std::snprintf(b, sizeof b, "(%.6g, %.6g, %.6g)", s.q[0], s.q[1], s.q[2]);
        return std::string(b);
      };
      return "the curve of " + std::to_string(e.samples.size()) + " samples from " + at(e.samples.front()) + " to " +
             at(e.samples.back());
    };
    for (std::size_t ei = 0; ei < edge_count; ++ei) {
      GraphEdge& e = g.edges[ei];
      const std::size_t n = e.samples.size();
      std::vector<std::size_t> at;
      const int k = options.certified_checks_per_edge;
      for (int i = 0; i < k && n > 0; ++i) {
        const std::size_t idx = k == 1 ? n / 2 : (n - 1) * static_cast<std::size_t>(i) / static_cast<std::size_t>(k - 1);
        if (at.empty() || at.back() != idx) at.push_back(idx);
      }
      // An end sample at a 3-contact vertex is that vertex's configuration with its third contact
      // dropped: it is checked with all three contacts (with two, the third touching point would
      // leave it unknown).
      auto three_at = [&](std::size_t idx) -> const GraphVertex* {
        const int vid = idx == 0 ? e.from : idx + 1 == n ? e.to : -1;
        if (vid < 0) return nullptr;
        const GraphVertex& v = g.vertices[static_cast<std::size_t>(vid)];
        return v.kind == GraphVertexKind::ThreeContact && v.at.contacts.size() == 3 ? &v : nullptr;
      };
      std::vector<PlacementResult> res;
      for (std::size_t idx : at) {
        if (const GraphVertex* v = three_at(idx)) {
          res.push_back(m.certify(v->at));
          res.back().reason = "at the 3-contact vertex, with its three contacts: " + res.back().reason;
        } else {
          res.push_back(m.certify(e.samples[idx]));
        }
        ++st.placement_checks;
      }
      auto collides = [](const PlacementResult& r) { return r.status == PlacementStatus::Collision; };
      const auto first_bad = std::find_if(res.begin(), res.end(), collides);
      if (first_bad == res.end()) {
        finish(e, at, res);
        continue;
      }
      const std::string bad_reason = first_bad->reason;
      // Collisions the plain end cuts do not remove: at an interior check, or on a loop.
      bool inside = e.closed;
      for (std::size_t j = 1; j + 1 < res.size(); ++j) inside = inside || collides(res[j]);
      if (e.closed && n >= 2) {
        // Open the loop at its first proved collision: it becomes an edge from that sample round
        // to a copy of it, whose two ends are then cut like any other.
        std::vector<GraphSample> cyc = e.samples;
        if (distance(cyc.front(), cyc.back(), scale) <= tol * scale) cyc.pop_back();
        const std::size_t L = cyc.size();
        const std::size_t c = at[static_cast<std::size_t>(first_bad - res.begin())] % L;
        std::rotate(cyc.begin(), cyc.begin() + static_cast<std::ptrdiff_t>(c), cyc.end());
        cyc.push_back(cyc.front());
        std::vector<std::pair<std::size_t, PlacementResult>> checks;
        for (std::size_t j = 0; j < at.size(); ++j) {
          const std::size_t r = (at[j] % L + L - c) % L;
          if (std::none_of(checks.begin(), checks.end(), [&](const auto& x) { return x.first == r; }))
            checks.push_back({r, res[j]});
        }
        std::sort(checks.begin(), checks.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
        checks.push_back({L, checks.front().second});  // the copy of the collision at the end
        e.samples = std::move(cyc);
        e.closed = false;
        at.clear();
        res.clear();
        for (auto& [i, r] : checks) at.push_back(i), res.push_back(std::move(r));
      }
      // The runs of checks between proved collisions that hold a contact-only check.
      const GraphEdge whole = e;
      std::vector<GraphEdge> parts;
      std::vector<PlacementStatus> statuses;
      for (const auto& r : res) statuses.push_back(r.status);
      for (const auto& [c0, c1] : checked_free_parts(statuses)) {
        // The part's samples: from the collision before it (or the edge's start) to the one after.
        const bool cut_from = collides(res[c0]), cut_to = collides(res[c1]);
        const std::size_t s0 = cut_from ? at[c0] : 0, s1 = cut_to ? at[c1] : whole.samples.size() - 1;
        GraphEdge p = whole;
        p.samples.assign(whole.samples.begin() + static_cast<std::ptrdiff_t>(s0),
                         whole.samples.begin() + static_cast<std::ptrdiff_t>(s1) + 1);
        std::vector<std::size_t> pat;
        std::vector<PlacementResult> pres;
        for (std::size_t q = c0; q <= c1; ++q) pat.push_back(at[q] - s0), pres.push_back(res[q]);
        if (cut_from) p.from = -1;
        if (cut_to) p.to = -1;
        cut_end(p, pat, pres, true);
        cut_end(p, pat, pres, false);
        if (p.from >= 0 && p.to >= 0 && p.samples.size() >= 2) {
          finish(p, pat, pres);
          parts.push_back(std::move(p));
        }
      }
      if (inside || parts.empty()) ++st.placement_collisions;
      if (parts.empty()) {
        drop[ei] = true;
        drop_notes.push_back(describe(whole) +
                             ": the certified placement check proves a collision where the sampled free test passed, and no "
                             "checked sample of it is proved contact-only: not an edge (" +
                             bad_reason + ")");
        continue;
      }
      e = std::move(parts.front());
      for (std::size_t p = 1; p < parts.size(); ++p) extra.push_back(std::move(parts[p]));
    }
    // Drop the edges with no free part proved and renumber.
    std::vector<GraphEdge> edges;
    for (std::size_t ei = 0; ei < edge_count; ++ei)
      if (!drop[ei]) edges.push_back(std::move(g.edges[ei]));
    for (auto& e : extra) edges.push_back(std::move(e));
    for (std::size_t ei = 0; ei < edges.size(); ++ei) edges[ei].id = static_cast<int>(ei);
    g.edges = std::move(edges);
    for (auto& note : drop_notes) g.notes.push_back(std::move(note));
  }
  // One vertex per 3-contact configuration: the (up to three) curves it ends are joined there.
  {
    std::vector<int> same(g.vertices.size());
    std::iota(same.begin(), same.end(), 0);
    for (std::size_t a = 0; a < g.vertices.size(); ++a) {
      if (g.vertices[a].kind != GraphVertexKind::ThreeContact || same[a] != static_cast<int>(a)) continue;
      for (std::size_t b = a + 1; b < g.vertices.size(); ++b)
        if (g.vertices[b].kind == GraphVertexKind::ThreeContact && same[b] == static_cast<int>(b) &&
            distance(g.vertices[a].at, g.vertices[b].at, scale) <= 1e-8 * scale &&
            same_contacts(g.vertices[a].at, g.vertices[b].at, 1e-8, robot_period, obstacle_period, obstacle_closed, m.compare_u))
          same[b] = static_cast<int>(a);
    }
    for (auto& e : g.edges) {
      e.from = same[static_cast<std::size_t>(e.from)];
      e.to = same[static_cast<std::size_t>(e.to)];
    }
  }
  // Drop vertices no edge uses unless they report something (degenerate, budget, unresolved).
  {
    std::vector<int> uses(g.vertices.size(), 0);
    for (const auto& e : g.edges) ++uses[static_cast<std::size_t>(e.from)], ++uses[static_cast<std::size_t>(e.to)];
    std::vector<int> remap(g.vertices.size(), -1);
    std::vector<GraphVertex> kept;
    for (std::size_t i = 0; i < g.vertices.size(); ++i) {
      const auto k = g.vertices[i].kind;
      const bool report = k == GraphVertexKind::Degenerate || k == GraphVertexKind::Budget ||
                          k == GraphVertexKind::Unresolved || k == GraphVertexKind::Singular;
      if (uses[i] == 0 && !report) continue;
      remap[i] = static_cast<int>(kept.size());
      kept.push_back(g.vertices[i]);
      kept.back().id = remap[i];
    }
    for (auto& e : g.edges) e.from = remap[static_cast<std::size_t>(e.from)], e.to = remap[static_cast<std::size_t>(e.to)];
    g.vertices = std::move(kept);
  }
  // The certified placement check of the 3-contact and obstacle-end vertices.
  if (certify) {
    for (auto& v : g.vertices) {
      if (v.kind != GraphVertexKind::ThreeContact && v.kind != GraphVertexKind::ObstacleEnd) continue;
      const PlacementResult r = m.certify(v.at);
      ++st.placement_checks;
      v.placement = to_string(r.status);
      if (r.status == PlacementStatus::Contact && v.kind == GraphVertexKind::ThreeContact) {
        v.certified = true;  // the root is proved unique and the placement contact-only
        v.reason += "; placement certified: " + r.reason;
      } else {
        v.reason += "; placement check: " + std::string(to_string(r.status)) + ": " + r.reason;
      }
      if (r.status == PlacementStatus::Collision) ++st.placement_collisions;
    }
  }
  st.seconds_certify = since(tc);
  if (degenerate > 0 && g.status == "complete") g.status = "degenerate";
  if (g.status == "complete") {
    for (const auto& v : g.vertices)
      if (v.kind == GraphVertexKind::Budget) g.status = "budget";
  }
  return g;
}

}  // namespace

std::vector<std::array<std::size_t, 2>> checked_free_parts(const std::vector<PlacementStatus>& statuses) {
  std::vector<std::array<std::size_t, 2>> out;
  const std::size_t n = statuses.size();
  for (std::size_t j = 0; j < n;) {
    if (statuses[j] == PlacementStatus::Collision) {
      ++j;
      continue;
    }
    std::size_t k = j;
    bool contact = false;
    for (; k < n && statuses[k] != PlacementStatus::Collision; ++k) contact = contact || statuses[k] == PlacementStatus::Contact;
    if (contact) out.push_back({j > 0 ? j - 1 : j, k < n ? k : k - 1});
    j = k;
  }
  return out;
}

/// Pair-signature pruning of a tuple list (both robot kinds): decide(i) (0: not shown, 1: proved
/// empty, 2: proved empty with the help of the robot's arcs) runs once per chart-free key on the
/// threads, until the time limit (an undecided key keeps its tuples). Returns per tuple the answer.
template <class Tuple, class Key, class Decide>
std::vector<char> pair_signature_answers(const std::vector<Tuple>& tuples, Key&& key, Decide&& decide,
                                         const RigidGraphOptions& options, Clock::time_point t_start) {
  std::map<std::string, std::size_t> index;
  std::vector<std::size_t> key_of(tuples.size()), first;
  for (std::size_t i = 0; i < tuples.size(); ++i) {
    const auto ins = index.emplace(key(tuples[i]), first.size());
    if (ins.second) first.push_back(i);
    key_of[i] = ins.first->second;
  }
  std::vector<char> answer(first.size(), 0);
  std::atomic<std::size_t> done{0};
  std::mutex progress_mutex;
  double last_progress = -1;
  run_on_threads(
      first.size(),
      [&](std::size_t i) {
        if (options.progress) {
          std::lock_guard<std::mutex> lock(progress_mutex);
          const double elapsed = since(t_start);
          if (elapsed - last_progress > 0.5) {
            last_progress = elapsed;
            std::fprintf(stderr, "\r[graph] stage pair signatures: cell %zu/%zu, %.1f s   ", done.load(), first.size(), elapsed);
          }
        }
        answer[i] = decide(first[i]);
        ++done;
      },
      options, t_start);
  if (options.progress && last_progress >= 0) std::fprintf(stderr, "\n");
  std::vector<char> out(tuples.size());
  for (std::size_t i = 0; i < tuples.size(); ++i) out[i] = answer[key_of[i]];
  return out;
}

RigidGraph build_rigid_graph(const NurbsCurve& robot, const std::vector<NurbsCurve>& obstacles,
                             const RigidGraphOptions& options) {
  check_options(options);
  const auto t_start = Clock::now();
  RigidGraph g;
  RigidGraphStats& st = g.stats;
  const RigidTwoContactBuilder builder(robot, obstacles);
  const Rational cell = Rational(options.diagonal_margin) * builder.robot_period();
  RigidTwoContactBuilder::PruneStats ps;
  std::vector<TwoContactTuple> tuples;
  const Rational obstacle_fraction = options.obstacle_cells ? Rational(options.diagonal_margin) : Rational(0);
  std::size_t band_tuples = 0;  // tuples whose box meets the diagonal family: the cover leaves part out
  // The band sweep's piece tuples: those the candidate enumeration keeps, in both contact orders.
  std::set<std::array<int, 7>> band_candidates;
  auto piece_key = [](const TwoContactTuple& t) {
    return std::array<int, 7>{t.robot_piece_1, t.obstacle_1.curve, t.obstacle_1.piece, t.robot_piece_2,
                              t.obstacle_2.curve, t.obstacle_2.piece, t.chart};
  };
  for (const auto& t : builder.candidate_tuples(&ps)) {
    if (builder.touches_diagonal(t)) {
      ++band_tuples;
      band_candidates.insert(piece_key(t));
      TwoContactTuple sw = t;
      std::swap(sw.robot_piece_1, sw.robot_piece_2);
      std::swap(sw.obstacle_1, sw.obstacle_2);
      band_candidates.insert(piece_key(sw));
    }
    for (auto& s : builder.diagonal_cover(t, cell, obstacle_fraction)) tuples.push_back(std::move(s));
  }
  st.tuples_total = ps.total;
  st.tuples_pruned = ps.pruned_distance + ps.pruned_angle + ps.pruned_convex;
  // The band sweep (band_sweep.hpp): the left-out part of the band on each robot cell.
  const bool sweeping = options.band_sweep && !options.obstacle_cells && band_tuples > 0;
  std::vector<SweepTuple> sweep;
  std::vector<SweepGap> sweep_gaps;
  if (sweeping)
    for (auto& t : band_sweep_tuples(builder, cell, &sweep_gaps))
      if (band_candidates.count(piece_key(t.pieces))) sweep.push_back(std::move(t));
  if (band_tuples > 0 && !sweeping)
    g.notes.push_back(
        std::to_string(band_tuples) +
        " piece tuple(s) hold two contacts on one obstacle curve that may merge: their part with the robot contacts in "
        "cells at most one apart (|u2 - u1| < 2 h) and the obstacle contacts " +
        (options.obstacle_cells ? "in cells at most one apart (|v2 - v1| < 2 g), h = g = " + std::to_string(options.diagonal_margin) +
                                      " of the curves' domains"
                                : "on one piece or adjacent ones, h = " + std::to_string(options.diagonal_margin) +
                                      " of the robot's domain") +
        ", is not solved by the certified solver (the diagonal band): the curves that enter it are "
        "followed from their diagonal-margin vertices, but a 2-contact curve that stays inside it is not found "
        "(proofs/rigid_two_contact.md 2; --band-sweep solves it, --obstacle-cells or a smaller --diagonal-margin narrow it)");
  if (ps.pruned_convex > 0)
    g.notes.push_back(std::to_string(ps.pruned_convex) +
                      " piece tuple(s) not solved: the robot is strictly convex (exact curvature signs, turning once around) "
                      "and both contacts lie on one straight line or on one obstacle curve bending toward its solid, where it "
                      "cannot touch twice");
  std::vector<std::array<Rational, 2>> s_domain;  // per kept tuple
  std::vector<std::array<Rational, 2>> sweep_s;   // per kept band sweep tuple
  // Certified rotation pruning: a tuple whose two contacts cannot both be anti-parallel
  // tangencies at a common s (interval range tests per contact, cached per piece pair and chart).
  {
    const auto tr = Clock::now();
    // The (robot piece, obstacle piece, chart) keys first, then their ranges on all threads.
    std::map<std::array<int, 4>, std::size_t> index;
    std::vector<std::array<int, 4>> keys;
    auto add_keys = [&](const TwoContactTuple& t) {
      for (const auto& k : {std::array<int, 4>{t.robot_piece_1, t.obstacle_1.curve, t.obstacle_1.piece, t.chart},
                            std::array<int, 4>{t.robot_piece_2, t.obstacle_2.curve, t.obstacle_2.piece, t.chart}})
        if (index.emplace(k, keys.size()).second) keys.push_back(k);
    };
    for (const auto& t : tuples) add_keys(t);
    for (const auto& t : sweep) add_keys(t.pieces);
    std::vector<std::vector<std::array<Rational, 2>>> range_of(keys.size());
    std::vector<char> range_done(keys.size(), 0);
    run_on_threads(
        keys.size(),
        [&](std::size_t i) {
          const auto& k = keys[i];
          range_of[i] = builder.rotation_ranges(k[0], {k[1], k[2]}, k[3], kRotationCell);
          range_done[i] = 1;
        },
        options, t_start);
    auto meet = [&](const TwoContactTuple& t) {
      const std::size_t a = index.at({t.robot_piece_1, t.obstacle_1.curve, t.obstacle_1.piece, t.chart});
      const std::size_t b = index.at({t.robot_piece_2, t.obstacle_2.curve, t.obstacle_2.piece, t.chart});
      // A range not computed (time limit): no pruning.
      return !range_done[a] || !range_done[b] || RigidTwoContactBuilder::ranges_meet(range_of[a], range_of[b]);
    };
    // The hull of the two contacts' common ranges, widened by a cell: the tuple's s-domain (every
    // solution has s in it; a curve touching a narrowed face would show as an unresolved end).
    auto common_hull = [&](const TwoContactTuple& t) -> std::array<Rational, 2> {
      const std::size_t a = index.at({t.robot_piece_1, t.obstacle_1.curve, t.obstacle_1.piece, t.chart});
      const std::size_t b = index.at({t.robot_piece_2, t.obstacle_2.curve, t.obstacle_2.piece, t.chart});
      if (!range_done[a] || !range_done[b]) return {Rational(-1), Rational(1)};
      std::optional<std::array<Rational, 2>> h;
      for (const auto& x : range_of[a])
        for (const auto& y : range_of[b]) {
          const Rational lo = std::max(x[0], y[0]), hi = std::min(x[1], y[1]);
          if (lo > hi) continue;
          if (!h) h = std::array<Rational, 2>{lo, hi};
          else h = std::array<Rational, 2>{std::min((*h)[0], lo), std::max((*h)[1], hi)};
        }
      if (!h) return {Rational(-1), Rational(1)};
      return {std::max(Rational(-1), (*h)[0] - kRotationCell), std::min(Rational(1), (*h)[1] + kRotationCell)};
    };
    std::vector<TwoContactTuple> kept;
    for (auto& t : tuples) {
      if (meet(t)) {
        s_domain.push_back(common_hull(t));
        kept.push_back(std::move(t));
      } else {
        ++st.tuples_pruned_certified;
      }
    }
    tuples = std::move(kept);
    std::vector<SweepTuple> kept_sweep;
    for (auto& t : sweep) {
      if (meet(t.pieces)) {
        sweep_s.push_back(common_hull(t.pieces));
        kept_sweep.push_back(std::move(t));
      } else {
        ++st.tuples_pruned_certified;
      }
    }
    sweep = std::move(kept_sweep);
    // Pair signatures: the chord and both tangents of the two contacts (both charts at once).
    if (options.pair_signatures) {
      const std::vector<char> answer = pair_signature_answers(
          tuples,
          [](const TwoContactTuple& u) {  // exact: pieces and spans, not the chart
            std::string k = std::to_string(u.robot_piece_1) + " " + std::to_string(u.obstacle_1.curve) + "." +
                            std::to_string(u.obstacle_1.piece) + " " + std::to_string(u.robot_piece_2) + " " +
                            std::to_string(u.obstacle_2.curve) + "." + std::to_string(u.obstacle_2.piece) + ";";
            for (const Rational& x : u.u1_span) k += " " + x.str();
            k += ";";
            for (const Rational& x : u.u2_span) k += " " + x.str();
            for (const auto* sp : {&u.v1_span, &u.v2_span}) {
              k += ";";
              for (const Rational& x : *sp) k += " " + x.str();
            }
            return k;
          },
          [&](std::size_t i) -> char {
            return builder.pair_signatures_exclude(tuples[i], options.pair_signature_quadruples) ? 1 : 0;
          },
          options, t_start);
      std::vector<TwoContactTuple> left;
      std::vector<std::array<Rational, 2>> left_s;
      std::size_t pruned = 0;
      for (std::size_t i = 0; i < tuples.size(); ++i) {
        if (answer[i] != 0) {
          ++pruned;
        } else {
          left.push_back(std::move(tuples[i]));
          left_s.push_back(s_domain[i]);
        }
      }
      tuples = std::move(left);
      s_domain = std::move(left_s);
      st.tuples_pruned_certified += pruned;
      if (pruned > 0)
        g.notes.push_back(std::to_string(pruned) +
                          " tuple(s) not solved: pair signatures prove that no two robot points match their two contacts "
                          "(chord, tangents; outward-rounded Bernstein and interval enclosures; proofs/rigid_two_contact.md 3e)");
    }
    st.seconds_prune = since(tr);
  }
  const double robot_period = builder.robot_period().to_double();
  const ObstacleDomains od(obstacles);
  const std::vector<double>& obstacle_period = od.period;
  const std::vector<bool>& obstacle_closed = od.closed;
  const std::vector<std::array<double, 2>>& obstacle_domain = od.domain;
  const std::vector<std::vector<RationalBezierPiece>>& obstacle_pieces = od.pieces;
  const std::vector<RationalBezierPiece> robot_pieces = robot.bezier_pieces();
  const FreeChecker checker(robot, obstacles, options.free_check_samples);

  Model m;
  m.tuples = tuples.size() + sweep.size();
  m.first_sweep = tuples.size();
  m.build = [&](std::size_t i) {
    if (i >= m.first_sweep) return build_sweep_system(builder, sweep[i - m.first_sweep], sweep_s[i - m.first_sweep]);
    PolySystem<Rational> sys = builder.build(tuples[i]);
    const auto& sd = s_domain[i];
    if (sd[0] > sys.box[kS].first || sd[1] < sys.box[kS].second) {
      sys.box[kS] = {sd[0], sd[1]};
      restrict_to_own_box(sys);  // only s changes: the other axes are kept as they are
      sys.exact_equations.reset();
    }
    return sys;
  };
  m.name = [&](std::size_t i) {
    if (i >= m.first_sweep) {
      const auto& sd = sweep_s[i - m.first_sweep];
      return to_string(sweep[i - m.first_sweep]) + " s in [" + format_rational(sd[0]) + ", " + format_rational(sd[1]) + "]";
    }
    const auto& sd = s_domain[i];
    return to_string(tuples[i]) + (sd[0] > Rational(-1) || sd[1] < Rational(1)
                                       ? " s in [" + format_rational(sd[0]) + ", " + format_rational(sd[1]) + "]"
                                       : std::string());
  };
  m.sample = [&](std::size_t i, const std::vector<double>& x) {
    if (i >= m.first_sweep) {
      const SweepTuple& t = sweep[i - m.first_sweep];
      const std::array<double, 5> y = sweep_contacts(builder, t, x);
      const std::vector<double> yv(y.begin(), y.end());
      GraphSample s;
      const RigidConfiguration q = builder.configuration(t.pieces, yv);
      s.q = {q.x, q.y, q.theta, options.t_star};
      s.contacts = {{y[kU1], t.pieces.obstacle_1.curve, y[kV1]}, {y[kU2], t.pieces.obstacle_2.curve, y[kV2]}};
      return s;
    }
    const TwoContactTuple& t = tuples[i];
    GraphSample s;
    const RigidConfiguration q = builder.configuration(t, x);
    s.q = {q.x, q.y, q.theta, options.t_star};
    s.contacts = {{x[kU1], t.obstacle_1.curve, x[kV1]}, {x[kU2], t.obstacle_2.curve, x[kV2]}};
    return s;
  };
  m.free = [&](const GraphSample& s, std::string* why, FreeHit* hit) { return checker.free(s, why, hit); };
  const double diagonal_band = 2 * cell.to_double() * (1 + 1e-9) + 1e-12 * robot_period;
  // The part of the band the cover leaves out (diagonal_cover): robot contacts within 2 h and
  // (RigidGraphOptions::obstacle_cells) obstacle contacts within 2 g, g = h's fraction of the
  // obstacle's domain.
  m.in_band = [&](const GraphSample& s) {
    const int k = s.contacts[0].obstacle;
    if (k != s.contacts[1].obstacle) return false;
    double sep = std::abs(s.contacts[0].u - s.contacts[1].u);
    sep = std::min(sep, std::abs(robot_period - sep));
    if (!options.obstacle_cells) return sep <= diagonal_band;
    const double P = obstacle_period[static_cast<std::size_t>(k)];
    double vsep = std::abs(s.contacts[0].v - s.contacts[1].v);
    if (builder.obstacle_wraps(k)) vsep = std::min(vsep, std::abs(P - vsep));
    return sep <= diagonal_band && vsep <= 2 * options.diagonal_margin * P * (1 + 1e-9) + 1e-12 * P;
  };
  m.band_reason = options.obstacle_cells
                      ? "the two contacts come within the diagonal band (robot |u2 - u1| < 2 h and obstacle |v2 - v1| < 2 g, h = g = " +
                            std::to_string(options.diagonal_margin) +
                            " of the robot's and the obstacle's domains); the curve continues towards a curvature contact (not "
                            "certified there)"
                      : "the two robot contacts come within the diagonal band (|u2 - u1| < 2 h, h = " +
                            std::to_string(options.diagonal_margin) +
                            " of the robot's domain); the curve continues towards a curvature contact (not certified there)";
  m.compare_u = true;
  m.robot_period = robot_period;
  m.certify = [&](const GraphSample& s) {
    std::vector<PlacementContact> cs;
    for (const auto& c : s.contacts) cs.push_back({c.u, c.obstacle, c.v});
    return check_placement(robot, obstacles, exact_configuration(s.q[0], s.q[1], s.q[2]), cs);
  };
  const double all_v = std::accumulate(od.period.begin(), od.period.end(), 0.0);
  m.whole_domain = {robot_period, all_v, robot_period, all_v, 4};
  m.scale = scene_scale(obstacles, robot.bounding_box());
  // The 3-contact configuration near a free / penetrating pair of samples: Newton on the rigid
  // 7 x 7 system (contacts 1, 2 of the samples and the third at the crossing), started between
  // the two samples, then exactly one root proved in a tiny box around the Newton point
  // (prove_single_root). Returns the configuration with its three contacts.
  m.refine_three = [&](const GraphSample& a, const GraphSample& b, const FreeHit& hit,
                       std::string* how) -> std::optional<GraphSample> {
    const ChartPoint cpa = theta_to_chart(a.q[2]), cpb = theta_to_chart(b.q[2]);
    const int chart = cpa.chart;
    std::vector<double> x0;
    std::vector<RigidTwoContactBuilder::RigidContactRef> refs;
    const GraphContact third{hit.u, hit.obstacle, hit.v};
    for (int c = 0; c < 3; ++c) {
      const GraphContact& ca = c < 2 ? a.contacts[static_cast<std::size_t>(c)] : third;
      const GraphContact& cb = c < 2 ? b.contacts[static_cast<std::size_t>(c)] : third;
      // Midpoints, unless a seam lies between the samples.
      const double u = std::abs(ca.u - cb.u) < 0.25 * robot_period ? 0.5 * (ca.u + cb.u) : ca.u;
      const double v = std::abs(ca.v - cb.v) < 0.25 * obstacle_period[static_cast<std::size_t>(ca.obstacle)]
                           ? 0.5 * (ca.v + cb.v) : ca.v;
      const int rp = piece_of(robot_pieces, u);
      const int op = piece_of(obstacle_pieces[static_cast<std::size_t>(ca.obstacle)], v);
      if (rp < 0 || op < 0) {
        *how = "a contact parameter outside its curve";
        return std::nullopt;
      }
      refs.push_back({rp, {ca.obstacle, op}});
      x0.push_back(u);
      x0.push_back(v);
    }
    x0.push_back(cpb.chart == chart ? 0.5 * (cpa.s + cpb.s) : cpa.s);
    // Newton may leave the pieces it started on (a third contact near a knot, a chart
    // boundary): then the pieces and chart are chosen again at the Newton point, once.
    int chart_now = chart;
    auto reselect = [&](std::vector<double>& x, std::string* why) {
      if (std::abs(x[6]) > 1) {  // the other chart: tan((phi -+ pi) / 2) = -1 / s
        chart_now = 1 - chart_now;
        x[6] = -1 / x[6];
      }
      for (int c = 0; c < 3; ++c) {
        const int k = refs[static_cast<std::size_t>(c)].obstacle.curve;
        double& u = x[static_cast<std::size_t>(2 * c)];
        double& v = x[static_cast<std::size_t>(2 * c + 1)];
        u = wrap_to(u, robot.domain_lo().to_double(), robot_period);
        if (obstacle_closed[static_cast<std::size_t>(k)])
          v = wrap_to(v, obstacle_domain[static_cast<std::size_t>(k)][0], obstacle_period[static_cast<std::size_t>(k)]);
        const int rp = piece_of(robot_pieces, u);
        const int op = piece_of(obstacle_pieces[static_cast<std::size_t>(k)], v);
        if (rp < 0 || op < 0) {
          *why = "Newton left the curves' domains";
          return false;
        }
        refs[static_cast<std::size_t>(c)] = {rp, {k, op}};
      }
      return true;
    };
    const auto root = newton_then_prove([&] { return builder.build_rigid(refs, chart_now); }, x0, reselect, how);
    if (!root) return std::nullopt;
    const std::vector<double>& r = *root;
    GraphSample out;
    const TwoContactTuple t12{refs[0].robot_piece, refs[0].obstacle, refs[1].robot_piece, refs[1].obstacle, chart_now, {}, {}, {}, {}};
    const RigidConfiguration q = builder.configuration(t12, {r[0], r[1], r[2], r[3], r[6]});
    out.q = {q.x, q.y, q.theta, options.t_star};
    for (int c = 0; c < 3; ++c)
      out.contacts.push_back({r[static_cast<std::size_t>(2 * c)], refs[static_cast<std::size_t>(c)].obstacle.curve,
                              r[static_cast<std::size_t>(2 * c + 1)]});
    *how = "3-contact root proved unique (Krawczyk) in a box of half-width 1e-6 of its pieces' domains";
    return out;
  };
  RigidGraph out = assemble(m, obstacles, options, t_start, std::move(g));
  if (sweeping) {
    std::string note = std::to_string(band_tuples) +
                       " piece tuple(s) hold two contacts on one obstacle curve that may merge: their part with the robot "
                       "contacts in cells at most one apart (|u2 - u1| < 2 h, h = " + std::to_string(options.diagonal_margin) +
                       " of the robot's domain) and the obstacle contacts on one piece or adjacent ones (the diagonal band) is "
                       "solved by the band sweep: the band system in blown-up coordinates on each robot cell, " +
                       std::to_string(out.stats.sweep_tuples) + " sweep tuple(s) solved, their arcs stitched to the cover's at "
                       "the cells' faces and ended at the order-4 contacts where the two contacts merge (proofs/rigid_two_contact.md 2g)";
    if (out.stats.sweep_unbuilt > 0 || !sweep_gaps.empty()) {
      note += "; not swept: " + std::to_string(out.stats.sweep_unbuilt) + " sweep tuple(s) whose band system cannot be built (their notes say why)";
      for (const auto& gap : sweep_gaps) note += ", " + gap.where;
      note += ": a 2-contact curve that stays inside those parts is not found, and the curves that enter them end at "
              "diagonal-margin vertices, followed as without the sweep";
    } else {
      note += "; with every tuple complete (see the notes for any stopped), every 2-contact curve of the band is found by "
              "the certified solver";
    }
    out.notes.push_back(std::move(note));
  }
  // Curves that end at the diagonal band: continued to the order-4 contacts they reach.
  const double left = options.time_limit_seconds > 0 ? std::max(1.0, options.time_limit_seconds - since(t_start)) : 0.0;
  detail::join_diagonal_margins(
      out, builder, 2 * cell.to_double(),
      [&](const GraphSample& s, std::string* why) {
        FreeHit hit;
        return checker.free(s, why, &hit);
      },
      options.certified_checks_per_edge > 0 ? m.certify : std::function<PlacementResult(const GraphSample&)>{}, options, left);
  // The free status along the edges (needs a contact-only placement check on each edge).
  if (options.certify_edges && options.certified_checks_per_edge > 0) {
    const SweptPlacement swept(robot, obstacles);
    const double rest = options.time_limit_seconds > 0 ? std::max(1.0, options.time_limit_seconds - since(t_start)) : 0.0;
    detail::certify_edges(out, builder, swept, options, rest);
  }
  return out;
}

RigidGraph build_rigid_graph(const ImplicitRobotSlice& robot, const std::vector<NurbsCurve>& obstacles,
                             const RigidGraphOptions& options) {
  check_options(options);
  if (options.band_sweep) throw DomainError("rigid graph: the band sweep is for parametric robots (not yet for implicit ones)");
  const auto t_start = Clock::now();
  RigidGraph g;
  g.implicit_robot = true;
  RigidGraphStats& st = g.stats;
  ImplicitContactBuilder builder(robot, obstacles);
  builder.set_arc_exclusions(options.arc_exclusions);
  const Rational cell(options.diagonal_margin);
  ImplicitContactBuilder::PruneStats ps;
  std::vector<ImplicitContactTuple> tuples;
  std::size_t band_tuples = 0;  // pairs whose contacts may merge: the cover leaves part out
  for (const auto& t : builder.candidate_pairs(&ps)) {
    band_tuples += builder.touches_diagonal(t) ? 1 : 0;
    for (auto& s : builder.diagonal_cover(t, cell)) tuples.push_back(std::move(s));
  }
  st.tuples_total = ps.total;
  if (band_tuples > 0)
    g.notes.push_back(std::to_string(band_tuples) +
                      " piece pair(s) hold two contacts on one obstacle curve that may merge: their part with the obstacle "
                      "contacts in cells at most one apart (|v2 - v1| < 2 h, h = " +
                      std::to_string(options.diagonal_margin) +
                      " of the obstacle's domain) is not solved by the certified solver (the diagonal band): the curves "
                      "that enter it are followed from their diagonal-margin vertices, but a 2-contact curve that stays "
                      "inside it is not found (proofs/rigid_two_contact.md 2; a smaller --diagonal-margin narrows it)");
  st.tuples_pruned = ps.pruned_distance + ps.pruned_convex;
  if (ps.pruned_convex > 0)
    g.notes.push_back(std::to_string(ps.pruned_convex) +
                      " piece pair(s) not solved: the robot polynomial is strictly convex on its box (Hessian positive "
                      "definite, exact Bernstein bounds) and both pieces lie on one straight line or on one obstacle curve "
                      "bending toward its solid, where the robot cannot touch twice");
  // Certified pair-signature pruning: the tuples whose two contacts no pair of robot boundary
  // points can match (rigid invariants of the two contacts; the chart does not enter, so each
  // cell is decided once for both charts).
  if (options.pair_signatures) {
    const auto tr = Clock::now();
    const std::vector<char> answer = pair_signature_answers(
        tuples,
        [](const ImplicitContactTuple& u) {  // exact: pieces and spans, not the chart
          std::string k;
          for (std::size_t c = 0; c < u.obstacles.size(); ++c) {
            k += std::to_string(u.obstacles[c].curve) + "." + std::to_string(u.obstacles[c].piece);
            if (c < u.v_spans.size())
              for (const Rational& x : u.v_spans[c]) k += " " + x.str();
            k += ";";
          }
          return k;
        },
        [&](std::size_t i) -> char {
          bool by_arcs = false;
          if (!builder.pair_signatures_exclude(tuples[i], options.pair_signature_quadruples, nullptr, &by_arcs)) return 0;
          return by_arcs ? 2 : 1;
        },
        options, t_start);
    std::vector<ImplicitContactTuple> kept;
    std::size_t pruned = 0, with_arcs = 0;
    for (std::size_t i = 0; i < tuples.size(); ++i) {
      if (answer[i] != 0) {
        ++pruned;
        with_arcs += answer[i] == 2 ? 1 : 0;
      } else {
        kept.push_back(std::move(tuples[i]));
      }
    }
    tuples = std::move(kept);
    st.tuples_pruned_certified = pruned;
    st.seconds_prune = since(tr);
    if (pruned > 0)
      g.notes.push_back(std::to_string(pruned) +
                        " tuple(s) not solved: pair signatures prove that no two robot boundary points match their two "
                        "contacts (chord, tangents; outward-rounded Bernstein and interval enclosures" +
                        (with_arcs > 0 ? ", with the robot's proved monotone arcs in " + std::to_string(with_arcs) + " of them"
                                       : std::string()) +
                        "; proofs/rigid_two_contact.md 3e)");
  }
  const ObstacleDomains od(obstacles);
  const std::vector<double>& obstacle_period = od.period;
  const std::vector<bool>& obstacle_closed = od.closed;
  const std::vector<std::array<double, 2>>& obstacle_domain = od.domain;
  const std::vector<std::vector<RationalBezierPiece>>& obstacle_pieces = od.pieces;
  const ImplicitFreeChecker checker(robot, obstacles, options.free_check_samples);
  auto fill_points = [&](GraphSample& s) {
    RigidConfiguration q;
    q.x = s.q[0], q.y = s.q[1], q.theta = s.q[2];
    s.robot_points.clear();
    for (const auto& c : s.contacts) {
      const Vec2 d = obstacles[static_cast<std::size_t>(c.obstacle)].evaluate(c.v);
      s.robot_points.push_back(ImplicitContactBuilder::robot_point(q, {d[0], d[1]}));
    }
  };

  Model m;
  m.tuples = tuples.size();
  m.build = [&](std::size_t i) { return builder.build(tuples[i]); };
  m.name = [&](std::size_t i) { return to_string(tuples[i]); };
  m.sample = [&](std::size_t i, const std::vector<double>& x) {
    const ImplicitContactTuple& t = tuples[i];
    GraphSample s;
    const RigidConfiguration q = builder.configuration(t, x);
    s.q = {q.x, q.y, q.theta, options.t_star};
    s.contacts = {{0, t.obstacles[0].curve, x[0]}, {0, t.obstacles[1].curve, x[3]}};
    fill_points(s);
    return s;
  };
  m.free = [&](const GraphSample& s, std::string* why, FreeHit* hit) { return checker.free(s, why, hit); };
  m.certify = [&](const GraphSample& s) {
    std::vector<ImplicitPlacementContact> cs;
    for (const auto& c : s.contacts) cs.push_back({c.obstacle, c.v});
    return check_implicit_placement(robot, obstacles, exact_configuration(s.q[0], s.q[1], s.q[2]), cs);
  };
  m.in_band = [&](const GraphSample& s) {
    if (s.contacts[0].obstacle != s.contacts[1].obstacle) return false;
    const auto k = static_cast<std::size_t>(s.contacts[0].obstacle);
    double sep = std::abs(s.contacts[0].v - s.contacts[1].v);
    if (obstacle_closed[k]) sep = std::min(sep, std::abs(obstacle_period[k] - sep));
    return sep <= 2 * options.diagonal_margin * obstacle_period[k] * (1 + 1e-9) + 1e-12 * obstacle_period[k];
  };
  m.band_reason = "the two contacts come within the diagonal band on one obstacle (|v2 - v1| < 2 h, h = " +
                  std::to_string(options.diagonal_margin) +
                  " of the obstacle's domain); the curve continues towards a curvature contact (not certified there)";
  m.compare_u = false;
  m.robot_period = 1;
  m.unknown_names = {"v1", "X1", "Y1", "v2", "s"};
  const double all_v = std::accumulate(od.period.begin(), od.period.end(), 0.0);
  m.whole_domain = {all_v, (robot.box[2] - robot.box[0]).to_double(), (robot.box[3] - robot.box[1]).to_double(), all_v, 4};
  m.scale = scene_scale(obstacles, {robot.box[0].to_double(), robot.box[1].to_double(), robot.box[2].to_double(),
                                    robot.box[3].to_double()});
  // The 3-contact configuration: Newton on the 6 x 6 system (v1 X1 Y1 v2 v3 s) from between the
  // samples, the third contact at the deepest obstacle sample inside the robot; then one root
  // proved in a tiny box (prove_single_root).
  m.refine_three = [&](const GraphSample& a, const GraphSample& b, const FreeHit& hit,
                       std::string* how) -> std::optional<GraphSample> {
    const ChartPoint cpa = theta_to_chart(a.q[2]), cpb = theta_to_chart(b.q[2]);
    const int chart = cpa.chart;
    ImplicitContactTuple t;
    t.chart = chart;
    std::vector<double> x0;
    const GraphContact third{0, hit.obstacle, hit.v};
    for (int c = 0; c < 3; ++c) {
      const GraphContact& ca = c < 2 ? a.contacts[static_cast<std::size_t>(c)] : third;
      const GraphContact& cb = c < 2 ? b.contacts[static_cast<std::size_t>(c)] : third;
      const double v = std::abs(ca.v - cb.v) < 0.25 * obstacle_period[static_cast<std::size_t>(ca.obstacle)]
                           ? 0.5 * (ca.v + cb.v) : ca.v;
      const int op = piece_of(obstacle_pieces[static_cast<std::size_t>(ca.obstacle)], v);
      if (op < 0) {
        *how = "a contact parameter outside its curve";
        return std::nullopt;
      }
      t.obstacles.push_back({ca.obstacle, op});
      x0.push_back(v);
      if (c == 0) {  // the robot point of contact 1
        const auto& pa = a.robot_points.at(0);
        const auto& pb = b.robot_points.at(0);
        x0.push_back(0.5 * (pa[0] + pb[0]));
        x0.push_back(0.5 * (pa[1] + pb[1]));
      }
    }
    x0.push_back(cpb.chart == chart ? 0.5 * (cpa.s + cpb.s) : cpa.s);
    auto reselect = [&](std::vector<double>& x, std::string* why) {
      if (std::abs(x[5]) > 1) {
        t.chart = 1 - t.chart;
        x[5] = -1 / x[5];
      }
      for (int c = 0; c < 3; ++c) {
        const auto k = static_cast<std::size_t>(t.obstacles[static_cast<std::size_t>(c)].curve);
        double& v = x[static_cast<std::size_t>(ImplicitContactBuilder::v_index(static_cast<std::size_t>(c)))];
        if (obstacle_closed[k]) v = wrap_to(v, obstacle_domain[k][0], obstacle_period[k]);
        const int op = piece_of(obstacle_pieces[k], v);
        if (op < 0) {
          *why = "Newton left the curves' domains";
          return false;
        }
        t.obstacles[static_cast<std::size_t>(c)].piece = op;
      }
      return true;
    };
    const auto root = newton_then_prove([&] { return builder.build(t); }, x0, reselect, how);
    if (!root) return std::nullopt;
    const std::vector<double>& r = *root;
    GraphSample out;
    const RigidConfiguration q = builder.configuration(t, r);
    out.q = {q.x, q.y, q.theta, options.t_star};
    for (int c = 0; c < 3; ++c)
      out.contacts.push_back({0, t.obstacles[static_cast<std::size_t>(c)].curve,
                              r[static_cast<std::size_t>(ImplicitContactBuilder::v_index(static_cast<std::size_t>(c)))]});
    fill_points(out);
    *how = "3-contact root proved unique (Krawczyk) in a box of half-width 1e-6 of its pieces' domains";
    return out;
  };
  RigidGraph out = assemble(m, obstacles, options, t_start, std::move(g));
  if (options.arc_exclusions && !builder.robot_strictly_convex()) {
    std::size_t convex = 0;
    for (const RobotArc& a : builder.robot_arcs()) convex += a.convex ? 1 : 0;
    out.notes.push_back(std::to_string(builder.robot_arcs().size()) + " arc(s) of the robot proved monotone (" +
                        std::to_string(convex) + " convex, " + std::to_string(builder.robot_arcs().size() - convex) +
                        " concave); " + std::to_string(out.stats.boxes_excluded_region) +
                        " solver box(es) closed because both contacts lay on one of them and on one obstacle run "
                        "bending toward its solid (proofs/rigid_two_contact.md 3d)");
  }
  // Curves that end at the diagonal band: continued to the order-4 contacts they reach.
  const double left = options.time_limit_seconds > 0 ? std::max(1.0, options.time_limit_seconds - since(t_start)) : 0.0;
  detail::join_implicit_diagonal_margins(
      out, builder, 2 * options.diagonal_margin,
      [&](const GraphSample& s, std::string* why) {
        FreeHit hit;
        return checker.free(s, why, &hit);
      },
      options.certified_checks_per_edge > 0 ? m.certify : std::function<PlacementResult(const GraphSample&)>{}, options, left);
  // The free status along the edges, as for a parametric robot.
  if (options.certify_edges && options.certified_checks_per_edge > 0) {
    const SweptImplicitPlacement swept(robot, obstacles);
    const double rest = options.time_limit_seconds > 0 ? std::max(1.0, options.time_limit_seconds - since(t_start)) : 0.0;
    detail::certify_edges(out, builder, swept, options, rest);
  }
  return out;
}

}  // namespace kc
