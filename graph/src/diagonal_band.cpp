#include "diagonal_band.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <numbers>
#include <optional>
#include <string>
#include <thread>
#include <tuple>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "graph_util.hpp"
#include "kcontact/graph/band_chain.hpp"
#include "kcontact/contact/curvature_contact.hpp"
#include "kcontact/contact/implicit_contact.hpp"

namespace kc::detail {
namespace {

using Z = Eigen::Matrix<double, 5, 1>;  // u1 v1 u2 v2 theta

double cross(const Vec2& a, const Vec2& b) { return a[0] * b[1] - a[1] * b[0]; }

/// The rigid 2-contact equations in configuration form (both contacts on obstacle curve `D`):
/// R(theta) (S(u1) - S(u2)) - (D(v1) - D(v2)) = 0, cross(R S'(u_i), D'(v_i)) = 0, and their
/// Jacobian, in double.
class BandSystem {
 public:
  BandSystem(const NurbsCurve& robot, const NurbsCurve& obstacle)
      : s_(robot), d_(obstacle), ulo_(robot.domain_lo().to_double()), uper_(robot.domain_hi().to_double() - ulo_),
        vlo_(obstacle.domain_lo().to_double()), vhi_(obstacle.domain_hi().to_double()), vclosed_(obstacle.closed()) {}

  /// False when a v leaves an open obstacle's domain.
  bool in_domain(const Z& z) const {
    if (vclosed_) return true;
    return z[1] >= vlo_ && z[1] <= vhi_ && z[3] >= vlo_ && z[3] <= vhi_;
  }
  double u(double x) const { return wrap_to(x, ulo_, uper_); }
  double v(double x) const { return vclosed_ ? wrap_to(x, vlo_, vhi_ - vlo_) : x; }
  /// The contacts' separation u2 - u1 (modulo the period) and its rate along a tangent t.
  double sep(const Z& z) const { return std::remainder(z[2] - z[0], uper_); }
  double sep_rate(const Z& t) const { return t[2] - t[0]; }
  /// Unit of the target distance test (the robot's period).
  double scale() const { return uper_; }

  /// p - q, robot parameters modulo the period (obstacle parameters too when the obstacle is
  /// closed), theta modulo 2 pi.
  Z delta(const Z& p, const Z& q) const {
    Z d = p - q;
    for (int i = 0; i < 4; ++i) {
      if (i % 2 == 0) d[i] = std::remainder(d[i], uper_);
      else if (vclosed_) d[i] = std::remainder(d[i], vhi_ - vlo_);
    }
    d[4] = wrap_angle(d[4]);
    return d;
  }

  void eval(const Z& z, Eigen::Matrix<double, 4, 1>& f, Eigen::Matrix<double, 4, 5>& J) const {
    const auto s1 = s_.derivatives(u(z[0]), 2), s2 = s_.derivatives(u(z[2]), 2);
    const auto d1 = d_.derivatives(v(z[1]), 2), d2 = d_.derivatives(v(z[3]), 2);
    const double c = std::cos(z[4]), sn = std::sin(z[4]);
    auto rot = [&](const Vec2& p) { return Vec2{c * p[0] - sn * p[1], sn * p[0] + c * p[1]}; };
    auto drot = [&](const Vec2& p) { return Vec2{-sn * p[0] - c * p[1], c * p[0] - sn * p[1]}; };
    const Vec2 chord{s1[0][0] - s2[0][0], s1[0][1] - s2[0][1]};
    const Vec2 rc = rot(chord), drc = drot(chord);
    const Vec2 t1 = rot(s1[1]), t2 = rot(s2[1]);
    J.setZero();
    for (int i = 0; i < 2; ++i) {
      const auto k = static_cast<std::size_t>(i);
      f[i] = rc[k] - (d1[0][k] - d2[0][k]);
      J(i, 0) = t1[k];
      J(i, 1) = -d1[1][k];
      J(i, 2) = -t2[k];
      J(i, 3) = d2[1][k];
      J(i, 4) = drc[k];
    }
    f[2] = cross(t1, d1[1]);
    J(2, 0) = cross(rot(s1[2]), d1[1]);
    J(2, 1) = cross(t1, d1[2]);
    J(2, 4) = cross(drot(s1[1]), d1[1]);
    f[3] = cross(t2, d2[1]);
    J(3, 2) = cross(rot(s2[2]), d2[1]);
    J(3, 3) = cross(t2, d2[2]);
    J(3, 4) = cross(drot(s2[1]), d2[1]);
  }

  /// The configuration of z (contact 1 exact) as a graph sample.
  GraphSample sample(const Z& z, int obstacle, double t_star) const {
    const Vec2 p = s_.evaluate(u(z[0])), d = d_.evaluate(v(z[1]));
    const double c = std::cos(z[4]), sn = std::sin(z[4]);
    GraphSample s;
    s.q = {d[0] - (c * p[0] - sn * p[1]), d[1] - (sn * p[0] + c * p[1]), wrap_angle(z[4]), t_star};
    s.contacts = {{u(z[0]), obstacle, v(z[1])}, {u(z[2]), obstacle, v(z[3])}};
    return s;
  }

 private:
  const NurbsCurve& s_;
  const NurbsCurve& d_;
  double ulo_, uper_, vlo_, vhi_;
  bool vclosed_;
};

/// The implicit robot's 2-contact equations in z = (v1, X1, Y1, v2, theta), both contacts on
/// obstacle curve D: with p1 = (X1, Y1) and p2 = p1 + R(-theta) (D(v2) - D(v1)),
/// F(p1) = 0, F(p2) = 0, grad F(p_i) . R(-theta) D'(v_i) = 0, and their Jacobian, in double.
class ImplicitBandSystem {
 public:
  ImplicitBandSystem(const ImplicitRobotSlice& robot, const NurbsCurve& obstacle)
      : f_(robot), d_(obstacle), vlo_(obstacle.domain_lo().to_double()), vhi_(obstacle.domain_hi().to_double()),
        vclosed_(obstacle.closed()) {}

  bool in_domain(const Z& z) const {
    if (vclosed_) return true;
    return z[0] >= vlo_ && z[0] <= vhi_ && z[3] >= vlo_ && z[3] <= vhi_;
  }
  double v(double x) const { return vclosed_ ? wrap_to(x, vlo_, vhi_ - vlo_) : x; }
  double sep(const Z& z) const { return vclosed_ ? std::remainder(z[3] - z[0], vhi_ - vlo_) : z[3] - z[0]; }
  double sep_rate(const Z& t) const { return t[3] - t[0]; }
  double scale() const { return vhi_ - vlo_; }

  Z delta(const Z& p, const Z& q) const {
    Z d = p - q;
    if (vclosed_)
      for (const int i : {0, 3}) d[i] = std::remainder(d[i], vhi_ - vlo_);
    d[4] = wrap_angle(d[4]);
    return d;
  }

  /// The second contact's robot point.
  Vec2 p2(const Z& z) const {
    const Vec2 d1 = d_.evaluate(v(z[0])), d2 = d_.evaluate(v(z[3]));
    const double c = std::cos(z[4]), sn = std::sin(z[4]);
    const double ex = d2[0] - d1[0], ey = d2[1] - d1[1];
    return {z[1] + c * ex + sn * ey, z[2] - sn * ex + c * ey};
  }

  void eval(const Z& z, Eigen::Matrix<double, 4, 1>& f, Eigen::Matrix<double, 4, 5>& J) const {
    const auto d1 = d_.derivatives(v(z[0]), 2), d2 = d_.derivatives(v(z[3]), 2);
    const double c = std::cos(z[4]), sn = std::sin(z[4]);
    // R(-theta) and its theta-derivative.
    auto rinv = [&](const Vec2& p) { return Vec2{c * p[0] + sn * p[1], -sn * p[0] + c * p[1]}; };
    auto drinv = [&](const Vec2& p) { return Vec2{-sn * p[0] + c * p[1], -c * p[0] - sn * p[1]}; };
    const Vec2 chord{d2[0][0] - d1[0][0], d2[0][1] - d1[0][1]};
    const Vec2 rc = rinv(chord), drc = drinv(chord);
    const Vec2 q1{z[1], z[2]}, q2{z[1] + rc[0], z[2] + rc[1]};
    const auto j1 = f_.jet(q1[0], q1[1]), j2 = f_.jet(q2[0], q2[1]);
    const Vec2 w1 = rinv(d1[1]), w2 = rinv(d2[1]);
    // d p2 / d (v1, X1, Y1, v2, theta).
    const std::array<Vec2, 5> dp2{Vec2{-w1[0], -w1[1]}, Vec2{1, 0}, Vec2{0, 1}, w2, drc};
    auto grad_dot = [](const std::array<double, 6>& j, const Vec2& a) { return j[1] * a[0] + j[2] * a[1]; };
    auto hess = [](const std::array<double, 6>& j, const Vec2& a, const Vec2& b) {
      return a[0] * (j[3] * b[0] + j[4] * b[1]) + a[1] * (j[4] * b[0] + j[5] * b[1]);
    };
    J.setZero();
    f[0] = j1[0];
    J(0, 1) = j1[1];
    J(0, 2) = j1[2];
    f[1] = j2[0];
    for (int k = 0; k < 5; ++k) J(1, k) = grad_dot(j2, dp2[static_cast<std::size_t>(k)]);
    f[2] = grad_dot(j1, w1);
    J(2, 0) = grad_dot(j1, rinv(d1[2]));
    J(2, 1) = hess(j1, Vec2{1, 0}, w1);
    J(2, 2) = hess(j1, Vec2{0, 1}, w1);
    J(2, 4) = grad_dot(j1, drinv(d1[1]));
    f[3] = grad_dot(j2, w2);
    for (int k = 0; k < 5; ++k) J(3, k) = hess(j2, dp2[static_cast<std::size_t>(k)], w2);
    J(3, 3) += grad_dot(j2, rinv(d2[2]));
    J(3, 4) += grad_dot(j2, drinv(d2[1]));
  }

  GraphSample sample(const Z& z, int obstacle, double t_star) const {
    const Vec2 d = d_.evaluate(v(z[0]));
    const double c = std::cos(z[4]), sn = std::sin(z[4]);
    GraphSample s;
    s.q = {d[0] - (c * z[1] - sn * z[2]), d[1] - (sn * z[1] + c * z[2]), wrap_angle(z[4]), t_star};
    s.contacts = {{0, obstacle, v(z[0])}, {0, obstacle, v(z[3])}};
    s.robot_points = {{z[1], z[2]}, p2(z)};
    return s;
  }

 private:
  const ImplicitRobotSlice& f_;
  const NurbsCurve& d_;
  double vlo_, vhi_;
  bool vclosed_;
};

/// Distance in (u1, v1, u2, v2) (for an implicit robot (v1, X1, Y1, v2)) from y to the segment
/// [a, b], differences taken by System::delta; *at: where along it the nearest point is (0 at
/// a, 1 at b).
template <class System>
double segment_distance(const System& sys, const Z& a, const Z& b, const Z& y, double* at) {
  const Eigen::Vector4d D = sys.delta(b, a).template head<4>(), Y = sys.delta(y, a).template head<4>();
  const double dd = D.squaredNorm();
  *at = dd > 0 ? std::clamp(Y.dot(D) / dd, 0.0, 1.0) : 0.0;
  return (Y - *at * D).norm();
}

Z tangent(const Eigen::Matrix<double, 4, 5>& J) {
  Eigen::JacobiSVD<Eigen::Matrix<double, 4, 5>> svd(J, Eigen::ComputeFullV);
  return svd.matrixV().col(4);
}

struct Trace {
  std::vector<Z> points;
  enum class End { Diagonal, Margin, LeftBand, ObstacleEnd, Failed } end = End::Failed;
  int target = -1;  ///< End::Margin: the index in `targets` passed
  std::string why;
};

/// Continues the curve from z0 into the band until the contacts are within `stop` of each
/// other, the curve passes through one of `targets` (other margin points, within a tenth of the
/// step of its chord in (u1, v1, u2, v2)), leaves the band or the obstacle, or Newton fails. Into
/// the band is toward the cover's gap (`in_gap`: a pair of cells the cover leaves out) when one
/// side of z0 along the curve lies in it and the other does not, else where |u2 - u1|
/// decreases. (A curve that runs along the diagonal may enter the gap with |u2 - u1| growing;
/// a margin vertex with the cover on both sides is one whose continuation was not found.)
template <class System>
Trace trace_into_band(const System& sys, Z z, double band, double stop, const std::vector<Z>& targets,
                      const std::function<bool(const Z&)>& in_gap) {
  Trace tr;
  Eigen::Matrix<double, 4, 1> f;
  Eigen::Matrix<double, 4, 5> J;
  auto sep = [&](const Z& x) { return sys.sep(x); };
  sys.eval(z, f, J);
  Z t = tangent(J);
  const double a0 = sep(z);
  const Z off = 1e-6 * sys.scale() / t.head<4>().norm() * t;  // just off the cover's face, either way
  const bool ahead = in_gap && in_gap(z + off), behind = in_gap && in_gap(z - off);
  if (ahead != behind) {
    if (behind) t = -t;
  } else if ((a0 > 0 ? 1.0 : -1.0) * sys.sep_rate(t) > 0) {
    t = -t;
  }
  tr.points.push_back(z);
  double h = 0.02 * band;
  for (int step = 0; step < 4000; ++step) {
    const double a = sep(z);
    if (std::abs(a) <= stop) {
      tr.end = Trace::End::Diagonal;
      return tr;
    }
    // Approach the diagonal geometrically: a step moves |a| by at most half of it.
    const double rate = std::abs(sys.sep_rate(t));
    double hs = rate > 0 ? std::min(h, 0.5 * std::abs(a) / rate) : h;
    bool ok = false;
    Z zn = z, tn = t;
    for (int tries = 0; tries < 30 && !ok; ++tries, hs *= 0.5) {
      zn = z + hs * t;
      const Z pred = zn;
      int it = 0;
      for (; it < 12; ++it) {
        sys.eval(zn, f, J);
        Eigen::Matrix<double, 5, 5> A;
        A.topRows<4>() = J;
        A.row(4) = t.transpose();
        Eigen::Matrix<double, 5, 1> rhs;
        rhs.head<4>() = -f;
        rhs[4] = -t.dot(zn - pred);
        const Z dz = A.fullPivLu().solve(rhs);
        if (!dz.allFinite()) break;
        zn += dz;
        // Converged: the step is at the noise level, or (near the diagonal, where J's smallest
        // singular value falls like |u2 - u1|^3 and the steps stay noisy) the residual is.
        sys.eval(zn, f, J);
        if (dz.norm() <= 1e-12 * (1 + zn.norm()) || (it >= 2 && f.norm() <= 1e-14 * (1 + J.norm()))) {
          ok = true;
          break;
        }
      }
      if (ok) {
        tn = tangent(J);
        if (tn.dot(t) < 0) tn = -tn;
        if (tn.dot(t) < 0.95) ok = false;  // turned too far: smaller step
        if (ok && it <= 3) h = std::min(1.5 * h, 0.05 * band);
      }
    }
    if (!ok) {
      tr.why = "Newton did not converge inside the band at a separation of " + std::to_string(std::abs(a));
      return tr;
    }
    if (!sys.in_domain(zn)) {
      tr.end = Trace::End::ObstacleEnd;
      tr.why = "a contact reaches an end of the obstacle inside the band";
      return tr;
    }
    // A target the step passes: within a tenth of the step of its chord (the arc bows away
    // from the chord by less: the tangent turns by at most 18 degrees a step), the first along it.
    const double near = 1e-6 * sys.scale() + 0.1 * sys.delta(zn, z).template head<4>().norm();
    int hit = -1;
    double hit_at = 2;
    for (std::size_t i = 0; i < targets.size(); ++i) {
      double at = 0;
      if (segment_distance(sys, z, zn, targets[i], &at) <= near && at < hit_at) hit = static_cast<int>(i), hit_at = at;
    }
    if (hit >= 0) {
      tr.points.push_back(targets[static_cast<std::size_t>(hit)]);
      tr.end = Trace::End::Margin;
      tr.target = hit;
      return tr;
    }
    z = zn;
    t = tn;
    tr.points.push_back(z);
    if (std::abs(sep(z)) > band * (1 + 1e-3)) {
      tr.end = Trace::End::LeftBand;
      return tr;
    }
  }
  tr.why = "the trace did not reach the diagonal in 4000 steps";
  return tr;
}

/// What a band trace ends at (for add_band_edge).
struct BandEnd {
  int to = -1;                    ///< a margin vertex (the curve turned back inside the band), or -1
  int* order4_vertex = nullptr;   ///< else: the order-4 contact's vertex id (created when < 0)
  std::string order4_reason;      ///< that vertex's reason when created
  std::string how;                ///< for the edge's reason
  bool certified = false;         ///< the samples are the band system's certified arcs (band_chain.hpp)
  bool gap = false;               ///< certified: the ordinary system's arc across a gap of the cover
  bool last_unsampled = false;    ///< the last sample merges the contacts at a C^1 knot: no sampled free test there
};

/// The sampled free test along the trace and the certified placement check at `checks` interior
/// samples, then the curvature-contact vertex (once per order-4 contact) and the band edge from
/// margin vertex `id`. False, with *why, when a sample is not free or a check proves a collision
/// (nothing is added: only free pieces are edges). The ends are not checked: the margin vertex is
/// checked with the edge it ends, and the order-4 contact has no strict curvature margin. A
/// merge at a C^1 knot (`last_unsampled`) skips the sampled test too: there the curvature the
/// test reads depends on which of the knot's pieces it takes, and the robot osculates one.
bool add_band_edge(RigidGraph& g, int id, std::vector<GraphSample> samples, const BandEnd& end,
                   const std::function<bool(const GraphSample&, std::string*)>& free,
                   const std::function<PlacementResult(const GraphSample&)>& certify, int checks, double theta_weight,
                   std::vector<char>& joined, std::string* why) {
  for (std::size_t i = 0; i + (end.last_unsampled ? 1 : 0) < samples.size(); ++i) {
    std::string w;
    if (!free(samples[i], &w)) {
      *why = "sample " + std::to_string(i) + " of the trace is not free (" + w + ")";
      return false;
    }
  }
  std::vector<PlacementCheck> placement;
  const std::size_t n = samples.size();
  if (certify && checks > 0 && n >= 3) {
    std::vector<std::size_t> at;
    for (int i = 1; i <= checks; ++i) {
      const std::size_t idx = std::clamp<std::size_t>((n - 1) * static_cast<std::size_t>(i) / static_cast<std::size_t>(checks + 1), 1, n - 2);
      if (at.empty() || at.back() != idx) at.push_back(idx);
    }
    for (std::size_t idx : at) {
      const PlacementResult r = certify(samples[idx]);
      ++g.stats.placement_checks;
      if (r.status == PlacementStatus::Collision) {
        ++g.stats.placement_collisions;
        *why = "the certified placement check proves sample " + std::to_string(idx) + " of " + std::to_string(n) +
               " in collision where the sampled free test passed (" + r.reason + "): not an edge";
        return false;
      }
      placement.push_back({static_cast<int>(idx), to_string(r.status), r.reason});
    }
  }
  int to = end.to;
  if (end.order4_vertex) {
    if (*end.order4_vertex < 0) {
      GraphVertex v;
      v.id = static_cast<int>(g.vertices.size());
      v.kind = GraphVertexKind::CurvatureContact;
      v.at = samples.back();
      v.certified = false;
      v.reason = end.order4_reason;
      g.vertices.push_back(v);
      *end.order4_vertex = v.id;
    }
    to = *end.order4_vertex;
  }
  GraphEdge e;
  e.id = static_cast<int>(g.edges.size());
  e.from = id;
  e.to = to;
  e.samples = std::move(samples);
  e.length = polyline_length(e.samples, theta_weight);
  e.topology_certified = end.certified;
  e.certified = false;
  const std::string band = kBandEdgeReason;
  e.reason = end.gap ? std::string(kGapEdgeReason) +
                           ": certified arcs of the 2-contact system on the cover's left-out boxes next to the "
                           "diagonal (one per chart and pair of cells), with the obstacle contacts' ranges kept apart "
                           "(band_chain.hpp), joined from the margin vertex to the other; free status sampled; " + end.how
             : end.certified ? band + ": certified arcs of the band system in blown-up coordinates "
                                      "(contact/band_system.hpp), one per box, joined at knots, from the margin vertex to "
                                      "where the two contacts merge; free status sampled; " + end.how
                             : band + ": continued in double (pseudo-arclength, Newton-corrected), not certified; " + end.how;
  e.placement = std::move(placement);
  g.edges.push_back(std::move(e));
  g.vertices[static_cast<std::size_t>(id)].reason += "; joined into the band by edge " + std::to_string(g.edges.back().id);
  ++g.stats.band_edges;
  if (end.certified) ++g.stats.band_edges_certified;
  // The other margin vertex is joined by the same edge: do not trace it again.
  if (!end.order4_vertex) {
    joined[static_cast<std::size_t>(to)] = 1;
    g.vertices[static_cast<std::size_t>(to)].reason += "; joined through the band by edge " + std::to_string(g.edges.back().id);
  }
  return true;
}

std::vector<int> margin_vertices(const RigidGraph& g) {
  std::vector<int> margins;
  for (const auto& v : g.vertices)
    if (v.kind == GraphVertexKind::DiagonalMargin) margins.push_back(v.id);
  return margins;
}

/// The obstacles on which some margin vertex has both contacts (where the order-4 search runs).
std::vector<int> margin_obstacles(const RigidGraph& g, const std::vector<int>& margins) {
  std::vector<int> out;
  for (int id : margins) {
    const auto& c = g.vertices[static_cast<std::size_t>(id)].at.contacts;
    if (c.size() == 2 && c[0].obstacle == c[1].obstacle && std::find(out.begin(), out.end(), c[0].obstacle) == out.end())
      out.push_back(c[0].obstacle);
  }
  return out;
}

/// The order-4 search's counts and caveats, into the graph's stats and notes.
template <class Result>
void note_order4_search(RigidGraph& g, const Result& cc) {
  g.stats.curvature_contacts = cc.contacts.size();
  g.stats.curvature_undecided = cc.undecided.size();
  if (cc.status != "complete")
    g.notes.push_back("the order-4 (curvature-contact) search stopped at its budget: some diagonal-margin vertices may stay unjoined");
  if (!cc.undecided.empty())
    g.notes.push_back(std::to_string(cc.undecided.size()) + " order-4 candidates undecided, e.g. " + cc.undecided.front().reason);
}

}  // namespace

namespace {

using FreeTest = std::function<bool(const GraphSample&, std::string*)>;
using CertifyCheck = std::function<PlacementResult(const GraphSample&)>;

std::string order4_vertex_reason(const std::string& root_reason, double kappa) {
  return root_reason + "; kappa = " + std::to_string(kappa) + "; placement sampled (an order-4 contact has no strict "
         "curvature margin for the certified check)";
}

/// A knot of c within tol of t: the contacts merge there, where the curvature may jump (a C^1
/// join) and no smooth order-4 contact exists.
std::string knot_note(const NurbsCurve& c, double t, double tol, const char* what) {
  std::string knot;
  for (const Rational& kn : c.breakpoints())
    if (std::abs(kn.to_double() - t) <= tol)
      knot = std::string("; the contacts merge at a knot of the ") + what + " (" + std::to_string(kn.to_double()) +
             "), where its curvature may jump";
  return knot;
}

/// Band chains certified ahead of the join on worker threads (prefetch_chains), keyed by the
/// obstacle curve, the order-4 contact (-1: a knot) and the trace. A chain is a function of its
/// key (and of the time left), so the join uses it where its own trace is the same, and gets the
/// graph a serial join gets.
struct ChainCache {
  std::map<std::tuple<int, int, std::vector<ContactPoint>>, BandChain> chains;
  const BandChain* find(int k, int best, const std::vector<ContactPoint>& trace) const {
    const auto it = chains.find({k, best, trace});
    return it == chains.end() ? nullptr : &it->second;
  }
};

/// The caps of each band box (band_chain.hpp): band_max_boxes, band_max_work, the tuples' time cap,
/// and what is left of the slice's time limit (`seconds` from `t0`; 0: none).
CurveSolverOptions band_box_options(const RigidGraphOptions& options, double seconds, std::chrono::steady_clock::time_point t0) {
  CurveSolverOptions so = options.solver;
  so.max_boxes = options.band_max_boxes;
  so.max_work = options.band_max_work;
  so.time_limit_seconds = options.tuple_time_limit_seconds;
  if (seconds > 0) {
    const double left = std::max(1e-3, seconds - std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    so.time_limit_seconds = so.time_limit_seconds > 0 ? std::min(so.time_limit_seconds, left) : left;
  }
  so.keep_certificate = false;
  so.progress = false;
  so.stop_on_degenerate = true;
  return so;
}

/// The parametric robot's side of the join: traces in (u1, v1, u2, v2, theta), the band in
/// robot parameter units.
struct ParametricBand {
  const RigidTwoContactBuilder& builder;
  const CurvatureContactResult& cc;
  double band_width;
  double t_star;
  Rational cell;  ///< the diagonal cover's cell width (rigid_graph.cpp), robot parameter units
  const RigidGraphOptions& options;
  std::size_t* boxes;  ///< the band solves' boxes, summed
  double seconds;      ///< the band phase's time bound (the slice's remaining time limit; 0: none)
  std::chrono::steady_clock::time_point t0;
  const ChainCache* cache = nullptr;
  static constexpr const char* sep_what = " of each other";

  const NurbsCurve& obstacle(int k) const { return builder.obstacles()[static_cast<std::size_t>(k)]; }
  BandSystem system(const NurbsCurve& o) const { return BandSystem(builder.robot(), o); }
  /// z's contacts lie in cells the cover leaves out (rigid_two_contact.hpp): robot cells at most
  /// one apart, with obstacle pieces of curve k at most one apart (the tuple touches the
  /// diagonal), or with RigidGraphOptions::obstacle_cells obstacle cells at most one apart.
  std::function<bool(const Z&)> gap_test(int k) const {
    auto cells = std::make_shared<const std::vector<CoverCell>>(
        cover_cells(builder.robot_piece_count(), [&](int i) -> const RationalBezierPiece& { return builder.robot_piece(i); }, cell));
    const NurbsCurve& o = obstacle(k);
    // Without obstacle cells, one cell per piece (a width no piece exceeds).
    const Rational whole = o.domain_hi() - o.domain_lo();
    auto ocells = std::make_shared<const std::vector<CoverCell>>(cover_cells(
        builder.obstacle_piece_count(k), [&](int i) -> const RationalBezierPiece& { return builder.obstacle_piece({k, i}); },
        options.obstacle_cells ? Rational(options.diagonal_margin) * whole : whole));
    const double lo = builder.robot().domain_lo().to_double(), P = builder.robot_period().to_double();
    const double vlo = o.domain_lo().to_double(), Q = whole.to_double();
    const bool wraps = builder.obstacle_wraps(k);
    return [cells, ocells, lo, P, vlo, Q, wraps](const Z& z) {
      const int a = cover_cell_of(*cells, wrap_to(z[0], lo, P), 0), b = cover_cell_of(*cells, wrap_to(z[2], lo, P), 0);
      if (a < 0 || b < 0 || !cover_gap(a, b, static_cast<int>(cells->size()), true)) return false;
      auto v = [&](double x) { return wraps ? wrap_to(x, vlo, Q) : x; };
      const int c = cover_cell_of(*ocells, v(z[1]), 0), d = cover_cell_of(*ocells, v(z[3]), 0);
      return c >= 0 && d >= 0 && cover_gap(c, d, static_cast<int>(ocells->size()), wraps);
    };
  }
  double band(const NurbsCurve&) const { return band_width; }
  static bool usable(const GraphSample& s) { return s.contacts.size() == 2 && s.contacts[0].obstacle == s.contacts[1].obstacle; }
  /// The sample as z, contact `first` as contact 1.
  static Z point(const GraphSample& s, std::size_t first) {
    const GraphContact& c1 = s.contacts[first];
    const GraphContact& c2 = s.contacts[1 - first];
    Z z;
    z << c1.u, c1.v, c2.u, c2.v, s.q[2];
    return z;
  }
  /// The order-4 contact a trace end e approaches: the contacts' midpoint within 20 |u2 - u1|
  /// (20 |v2 - v1|) and theta within 0.05; -1 with *why otherwise.
  int match(const BandSystem& sys, const Z& e, int k, const NurbsCurve& o, std::string* why) const {
    const double P = builder.robot_period().to_double();
    const double a = sys.sep(e), b = e[3] - e[1];
    const double um = sys.u(e[0] + 0.5 * a), vm = e[1] + 0.5 * b;
    int best = -1;
    double best_d = 0;
    for (std::size_t i = 0; i < cc.contacts.size(); ++i) {
      const CurvatureContact& c = cc.contacts[i];
      if (c.obstacle.curve != k) continue;
      const double du = std::abs(std::remainder(um - c.u, P));
      const double dv = o.closed() ? std::abs(std::remainder(vm - c.v, (o.domain_hi() - o.domain_lo()).to_double()))
                                   : std::abs(vm - c.v);
      const double dt = std::abs(wrap_angle(e[4] - c.q.theta));
      if (du > 20 * std::abs(a) + 1e-9 * P || dv > 20 * std::abs(b) + 1e-9 * (1 + std::abs(c.v)) || dt > 0.05) continue;
      if (best < 0 || du < best_d) best = static_cast<int>(i), best_d = du;
    }
    if (best < 0)
      *why = "it reaches |u2 - u1| = " + std::to_string(std::abs(a)) + " at u = " + std::to_string(um) + ", v = " +
             std::to_string(vm) + " with no certified order-4 contact within 20 |u2 - u1|" +
             knot_note(builder.robot(), um, 20 * std::abs(a) + 1e-9 * P, "robot") +
             knot_note(o, vm, 20 * std::abs(b) + 1e-9 * (1 + std::abs(vm)), "obstacle");
    return best;
  }
  GraphSample order4_sample(int i, int k) const {
    const CurvatureContact& c = cc.contacts[static_cast<std::size_t>(i)];
    GraphSample at;
    at.q = {c.q.x, c.q.y, c.q.theta, t_star};
    at.contacts = {{c.u, k, c.v}, {c.u, k, c.v}};
    return at;
  }
  std::string order4_reason(int i) const {
    const CurvatureContact& c = cc.contacts[static_cast<std::size_t>(i)];
    return order4_vertex_reason(c.reason, c.kappa);
  }

  /// The certified replacement of a trace `pts` from margin vertex `margin` to order-4 contact
  /// `best` on obstacle k: the band system's chain of certified arcs (band_chain.hpp), whose
  /// samples (Newton-corrected by the solver) replace the trace's; *why then says its size.
  /// Empty with *why otherwise.
  std::vector<GraphSample> certified_arc(const BandSystem& sys, const std::vector<Z>& pts, const GraphSample& margin,
                                         int best, int k, std::string* why) const {
    const BandChain chain = this->chain(k, chain_trace(sys, pts), best);
    *boxes += chain.boxes;
    if (chain.points.empty()) return *why = chain.why, std::vector<GraphSample>{};
    std::vector<GraphSample> out = chain_samples(sys, chain, margin, k);
    out.back() = order4_sample(best, k);
    *why = std::to_string(chain.runs) + " band box(es), " + std::to_string(chain.boxes) + " solver boxes";
    return out;
  }

  /// A trace that reaches the diagonal with no order-4 contact near: the band system's chain to
  /// where both contacts merge at a knot they straddle (band_chain.hpp, order4 null). The end
  /// configuration in *end, its vertex's reason in *reason; empty with *why otherwise.
  std::vector<GraphSample> knot_arc(const BandSystem& sys, const std::vector<Z>& pts, const GraphSample& margin, int k,
                                    GraphSample* end, std::string* reason, std::string* why) const {
    const BandChain chain = this->chain(k, chain_trace(sys, pts), -1);
    *boxes += chain.boxes;
    if (chain.points.empty()) return *why = chain.why, std::vector<GraphSample>{};
    std::vector<GraphSample> out = chain_samples(sys, chain, margin, k);
    *end = out.back();
    const GraphContact& c = end->contacts[0];
    const bool at_obstacle_knot = chain.end_tuple[2] != chain.end_tuple[3];
    *reason = std::string("the two contacts merge at a knot of the ") + (at_obstacle_knot ? "obstacle" : "robot") + " (u = " +
              std::to_string(c.u) + ", v = " + std::to_string(c.v) +
              "), where a derivative of the curve jumps (the third across a C^2 knot, the second across a C^1 one), "
              "not at a smooth order-4 contact: a proved end of the band system's arc on the face u2 - u1 = 0 "
              "(contact/band_system.hpp, proofs 2b); placement sampled";
    *why = std::to_string(chain.runs) + " band box(es), " + std::to_string(chain.boxes) + " solver boxes";
    return out;
  }

  /// The certified replacement of a trace `pts` from margin vertex `margin` to margin vertex
  /// `target` across a gap of the cover (band_chain.hpp, certify_gap_trace); *why then says its
  /// size. Empty with *why otherwise.
  std::vector<GraphSample> gap_arc(const BandSystem& sys, const std::vector<Z>& pts, const GraphSample& margin,
                                   const GraphSample& target, int k, std::string* why) const {
    const BandChain chain = certify_gap_trace(builder, k, chain_trace(sys, pts), cell, band_solver_options(), options.obstacle_cells);
    *boxes += chain.boxes;
    if (chain.points.empty()) return *why = "the gap box: " + chain.why, std::vector<GraphSample>{};
    std::vector<GraphSample> out = chain_samples(sys, chain, margin, k);
    out.back() = target;
    *why = "the ordinary system's certified arcs across a gap of the cover, " + std::to_string(chain.runs) + " box(es), " +
           std::to_string(chain.boxes) + " solver boxes";
    return out;
  }

  /// Where a trace that reaches the diagonal at a C^1 knot of the obstacle (its curvature
  /// jumps) ends when the band chain cannot prove it. Contacts that merge across such a knot
  /// need the robot to osculate the piece on one side there: in the knot's frame the height h
  /// is (x - x1)^2 qL left of it and (x - x2)^2 qR right of it, and h, h' continuous at the
  /// knot give x1^2 qL(0) = x2^2 qR(0) and x1 (qL(0) + r qR(0)) = O(x1^2) (r = sqrt(qL / qR)),
  /// so x1, x2 -> 0 forces qL(0) or qR(0) -> 0: kappa_robot = -kappa_side. That point (contact
  /// at D(kv) exactly, tangents anti-parallel, Newton in double on u from the trace's end): *at
  /// and its vertex's reason. False when no C^1 knot is near, or Newton does not converge
  /// within the trace's reach.
  bool knot_osculation(const BandSystem& sys, const Z& e, int k, GraphSample* at, std::string* reason) const {
    const NurbsCurve& o = obstacle(k);
    const NurbsCurve& robot = builder.robot();
    const double P = builder.robot_period().to_double(), a = sys.sep(e), b = e[3] - e[1];
    const double um = sys.u(e[0] + 0.5 * a), vm = e[1] + 0.5 * b;
    for (const Rational& knot : o.breakpoints()) {
      const double kv = knot.to_double(), d = 1e-9 * (1 + std::abs(kv));
      if (std::abs(kv - vm) > 20 * std::abs(b) + d) continue;
      const double kl = o.curvature(kv - d), kr = o.curvature(kv + d);
      if (!(std::abs(kl - kr) > 1e-6 * (1 + std::abs(kl) + std::abs(kr)))) continue;  // C^2 there: not this end
      int side = -1;
      double best = 0;
      for (const int s : {0, 1}) {
        double u = um;
        bool ok = false;
        for (int it = 0; it < 40 && !ok; ++it) {
          const double f = robot.curvature(sys.u(u)) + (s == 0 ? kl : kr), df = robot.curvature_derivative(sys.u(u));
          if (!(std::abs(df) > 0)) break;
          const double du = f / df;
          u -= du;
          ok = std::abs(du) <= 1e-14 * P;
        }
        const double off = std::abs(std::remainder(u - um, P));
        if (ok && off <= 20 * std::abs(a) + 1e-9 * P && (side < 0 || off < std::abs(std::remainder(best - um, P))))
          side = s, best = sys.u(u);
      }
      if (side < 0) continue;
      const Vec2 sd = robot.derivatives(best, 1)[1], dd = o.derivatives(kv, 1)[1], p = robot.evaluate(best), q = o.evaluate(kv);
      const double theta = wrap_angle(std::atan2(dd[1], dd[0]) - std::atan2(sd[1], sd[0]) + std::numbers::pi);
      if (std::abs(wrap_angle(theta - e[4])) > 0.05) continue;
      const double c = std::cos(theta), sn = std::sin(theta);
      at->q = {q[0] - (c * p[0] - sn * p[1]), q[1] - (sn * p[0] + c * p[1]), theta, t_star};
      at->contacts = {{best, k, kv}, {best, k, kv}};
      at->robot_points.clear();
      *reason = "the two contacts merge at the obstacle's knot v = " + std::to_string(kv) +
                ", a C^1 join where its curvature jumps (" + std::to_string(kl) + " | " + std::to_string(kr) +
                "), and the robot osculates the piece on its " + (side == 0 ? "lower" : "upper") +
                " side there (kappa_robot = -kappa_obstacle at u = " + std::to_string(best) +
                ", Newton in double from the trace's end; diagonal_band.cpp, knot_osculation); not proved: the band "
                "system's arc ends at a corner of its box there (the step 0 and one contact on the knot), where its "
                "boundary test proves no end; its placement is not checked (no strict curvature margin there)";
      return true;
    }
    return false;
  }

  /// The trace as the band chain takes it (robot and obstacle parameters in their domains).
  std::vector<ContactPoint> chain_trace(const BandSystem& sys, const std::vector<Z>& pts) const {
    std::vector<ContactPoint> trace;
    for (const Z& z : pts) trace.push_back({sys.u(z[0]), sys.v(z[1]), sys.u(z[2]), sys.v(z[3]), z[4]});
    return trace;
  }
  /// The band chain of `trace` to order-4 contact `best` (-1: to a knot), from the cache when
  /// it holds it.
  BandChain chain(int k, const std::vector<ContactPoint>& trace, int best) const {
    if (cache)
      if (const BandChain* c = cache->find(k, best, trace)) return *c;
    return certify_band_trace(builder, k, trace, best >= 0 ? &cc.contacts[static_cast<std::size_t>(best)] : nullptr, cell,
                              band_solver_options(), options.obstacle_cells);
  }
  CurveSolverOptions band_solver_options() const { return band_box_options(options, seconds, t0); }
  /// The chain's points as graph samples, the first replaced by the margin vertex's own.
  std::vector<GraphSample> chain_samples(const BandSystem& sys, const BandChain& chain, const GraphSample& margin, int k) const {
    std::vector<GraphSample> out;
    out.push_back(margin);
    for (std::size_t i = 1; i < chain.points.size(); ++i) {
      const ContactPoint& y = chain.points[i];
      Z z;
      z << y[0], y[1], y[2], y[3], y[4];
      out.push_back(sys.sample(z, k, t_star));
    }
    return out;
  }
};

/// The implicit robot's side: traces in (v1, X1, Y1, v2, theta), the band a fraction of each
/// obstacle's domain.
struct ImplicitBand {
  const ImplicitContactBuilder& builder;
  const ImplicitCurvatureContactResult& cc;
  double band_fraction;
  double t_star;
  const RigidGraphOptions& options;
  std::size_t* boxes;  ///< the band solves' boxes, summed
  double seconds;      ///< as ParametricBand's
  std::chrono::steady_clock::time_point t0;
  const ChainCache* cache = nullptr;
  static constexpr const char* sep_what = " of each other in v";

  const NurbsCurve& obstacle(int k) const { return builder.obstacles()[static_cast<std::size_t>(k)]; }
  ImplicitBandSystem system(const NurbsCurve& o) const { return ImplicitBandSystem(builder.robot(), o); }
  /// z's obstacle contacts on curve k lie in a pair of cells the cover leaves out (implicit_contact.hpp).
  std::function<bool(const Z&)> gap_test(int k) const {
    const NurbsCurve& o = obstacle(k);
    const Rational h = Rational(options.diagonal_margin) * (o.domain_hi() - o.domain_lo());
    auto cells = std::make_shared<const std::vector<CoverCell>>(cover_cells(
        builder.obstacle_piece_count(k), [&](int i) -> const RationalBezierPiece& { return builder.obstacle_piece({k, i}); }, h));
    const bool closed = o.closed(), wraps = builder.obstacle_wraps(k);
    const double lo = o.domain_lo().to_double(), P = (o.domain_hi() - o.domain_lo()).to_double();
    return [cells, closed, wraps, lo, P](const Z& z) {
      auto at = [&](double v) { return cover_cell_of(*cells, closed ? wrap_to(v, lo, P) : v, 0); };
      const int a = at(z[0]), b = at(z[3]);
      return a >= 0 && b >= 0 && cover_gap(a, b, static_cast<int>(cells->size()), wraps);
    };
  }
  double band(const NurbsCurve& o) const { return band_fraction * (o.domain_hi() - o.domain_lo()).to_double(); }
  static bool usable(const GraphSample& s) {
    return s.contacts.size() == 2 && s.robot_points.size() == 2 && s.contacts[0].obstacle == s.contacts[1].obstacle;
  }
  static Z point(const GraphSample& s, std::size_t first) {
    Z z;
    z << s.contacts[first].v, s.robot_points[first][0], s.robot_points[first][1], s.contacts[1 - first].v, s.q[2];
    return z;
  }
  /// The order-4 contact a trace end e approaches: v and the robot point within 20 times the
  /// contacts' separation, theta within 0.05; -1 with *why otherwise.
  int match(const ImplicitBandSystem& sys, const Z& e, int k, const NurbsCurve& o, std::string* why) const {
    const auto& box = builder.robot().box;
    const double size = std::max((box[2] - box[0]).to_double(), (box[3] - box[1]).to_double());
    const double P = (o.domain_hi() - o.domain_lo()).to_double();
    const double a = sys.sep(e), vm = sys.v(e[0] + 0.5 * a);
    const Vec2 q2 = sys.p2(e);
    const double gap = std::hypot(q2[0] - e[1], q2[1] - e[2]);
    const double xm = 0.5 * (e[1] + q2[0]), ym = 0.5 * (e[2] + q2[1]);
    int best = -1;
    double best_d = 0;
    for (std::size_t i = 0; i < cc.contacts.size(); ++i) {
      const ImplicitCurvatureContact& c = cc.contacts[i];
      if (c.obstacle.curve != k) continue;
      const double dv = o.closed() ? std::abs(std::remainder(vm - c.v, P)) : std::abs(vm - c.v);
      const double dp = std::hypot(xm - c.X, ym - c.Y);
      const double dt = std::abs(wrap_angle(e[4] - c.q.theta));
      if (dv > 20 * std::abs(a) + 1e-9 * P || dp > 20 * gap + 1e-9 * size || dt > 0.05) continue;
      if (best < 0 || dv < best_d) best = static_cast<int>(i), best_d = dv;
    }
    if (best < 0)
      *why = "it reaches |v2 - v1| = " + std::to_string(std::abs(a)) + " at v = " + std::to_string(vm) +
             " with no certified order-4 contact within 20 |v2 - v1|" +
             knot_note(o, vm, 20 * std::abs(a) + 1e-9 * P, "obstacle");
    return best;
  }
  GraphSample order4_sample(int i, int k) const {
    const ImplicitCurvatureContact& c = cc.contacts[static_cast<std::size_t>(i)];
    GraphSample at;
    at.q = {c.q.x, c.q.y, c.q.theta, t_star};
    at.contacts = {{0, k, c.v}, {0, k, c.v}};
    at.robot_points = {{c.X, c.Y}, {c.X, c.Y}};
    return at;
  }
  std::string order4_reason(int i) const {
    const ImplicitCurvatureContact& c = cc.contacts[static_cast<std::size_t>(i)];
    return order4_vertex_reason(c.reason, c.kappa);
  }
  /// As ParametricBand::certified_arc, with the implicit band system (band_chain.hpp).
  std::vector<GraphSample> certified_arc(const ImplicitBandSystem& sys, const std::vector<Z>& pts, const GraphSample& margin,
                                         int best, int k, std::string* why) const {
    bool swap = false;
    const BandChain chain = this->chain(k, ordered(sys, pts, &swap), best);
    *boxes += chain.boxes;
    if (chain.points.empty()) return *why = chain.why, std::vector<GraphSample>{};
    std::vector<GraphSample> out = chain_samples(sys, chain, swap, margin, k);
    out.back() = order4_sample(best, k);
    *why = std::to_string(chain.runs) + " band box(es), " + std::to_string(chain.boxes) + " solver boxes";
    return out;
  }
  std::vector<GraphSample> knot_arc(const ImplicitBandSystem& sys, const std::vector<Z>& pts, const GraphSample& margin, int k,
                                    GraphSample* end, std::string* reason, std::string* why) const {
    bool swap = false;
    const BandChain chain = this->chain(k, ordered(sys, pts, &swap), -1);
    *boxes += chain.boxes;
    if (chain.points.empty()) return *why = chain.why, std::vector<GraphSample>{};
    std::vector<GraphSample> out = chain_samples(sys, chain, swap, margin, k);
    *end = out.back();
    *reason = "the two contacts merge at a knot of the obstacle (v = " + std::to_string(end->contacts[0].v) +
              "), where a derivative of the curve jumps, not at a smooth order-4 contact: a proved end of the band "
              "system's arc on the face v2 - v1 = 0 (contact/band_system.hpp, proofs 2d); placement sampled";
    *why = std::to_string(chain.runs) + " band box(es), " + std::to_string(chain.boxes) + " solver boxes";
    return out;
  }
  /// Not for an implicit robot: its cover's gap is where the obstacle contacts are close, and a
  /// box that keeps its robot points apart instead is not built.
  std::vector<GraphSample> gap_arc(const ImplicitBandSystem&, const std::vector<Z>&, const GraphSample&,
                                   const GraphSample&, int, std::string* why) const {
    *why = "not certified (an implicit robot's gap edges are not built: its cover's gap is where the obstacle contacts are close)";
    return {};
  }
  /// Not for an implicit robot yet (ParametricBand::knot_osculation).
  bool knot_osculation(const ImplicitBandSystem&, const Z&, int, GraphSample*, std::string*) const { return false; }
  std::vector<ContactPoint> chain_trace(const ImplicitBandSystem& sys, const std::vector<Z>& pts) const {
    bool swap = false;
    return ordered(sys, pts, &swap);
  }
  /// As ParametricBand::chain, with the implicit band system.
  BandChain chain(int k, const std::vector<ContactPoint>& trace, int best) const {
    if (cache)
      if (const BandChain* c = cache->find(k, best, trace)) return *c;
    return certify_implicit_band_trace(builder, k, trace, best >= 0 ? &cc.contacts[static_cast<std::size_t>(best)] : nullptr,
                                       Rational(options.diagonal_margin), band_box_options(options, seconds, t0));
  }
  /// The trace with the contact of smaller v first (*swap: the contacts were exchanged).
  static std::vector<ContactPoint> ordered(const ImplicitBandSystem& sys, const std::vector<Z>& pts, bool* swap) {
    *swap = sys.sep(pts.front()) < 0;
    std::vector<ContactPoint> out;
    for (const Z& z : pts) out.push_back(swapped(sys, {sys.v(z[0]), z[1], z[2], sys.v(z[3]), z[4]}, *swap));
    return out;
  }
  /// y with its contacts exchanged when `swap` (the first contact's robot point is p2).
  static ContactPoint swapped(const ImplicitBandSystem& sys, const ContactPoint& y, bool swap) {
    if (!swap) return y;
    Z z;
    z << y[0], y[1], y[2], y[3], y[4];
    const Vec2 p2 = sys.p2(z);
    return {y[3], p2[0], p2[1], y[0], y[4]};
  }
  std::vector<GraphSample> chain_samples(const ImplicitBandSystem& sys, const BandChain& chain, bool swap,
                                         const GraphSample& margin, int k) const {
    std::vector<GraphSample> out;
    out.push_back(margin);
    for (std::size_t i = 1; i < chain.points.size(); ++i) {
      const ContactPoint y = swapped(sys, chain.points[i], swap);
      Z z;
      z << y[0], y[1], y[2], y[3], y[4];
      out.push_back(sys.sample(z, k, t_star));
    }
    return out;
  }
};

/// Margin vertex `id` continued into the band (trace_into_band) toward every other usable
/// margin vertex on its obstacle, in both contact orders (`joined`, when given, leaves out those
/// an earlier band edge ends at). Nullopt when the vertex is not usable.
template <class Side>
struct MarginTrace {
  GraphSample start;
  int k = 0;
  const NurbsCurve* obstacle = nullptr;
  decltype(std::declval<const Side&>().system(std::declval<const NurbsCurve&>())) sys;
  Trace tr;
  std::vector<int> target_vertex;  ///< the vertex of each target (tr.target)
};
template <class Side>
std::optional<MarginTrace<Side>> trace_margin(const RigidGraph& g, const Side& side, const std::vector<int>& margins, int id,
                                              const std::vector<char>* joined) {
  const GraphSample& start = g.vertices[static_cast<std::size_t>(id)].at;
  if (!Side::usable(start)) return std::nullopt;
  const int k = start.contacts[0].obstacle;
  const NurbsCurve& obstacle = side.obstacle(k);
  MarginTrace<Side> m{start, k, &obstacle, side.system(obstacle), {}, {}};
  std::vector<Z> targets;
  for (int other : margins) {
    const GraphSample& o = g.vertices[static_cast<std::size_t>(other)].at;
    if (other == id || (joined && (*joined)[static_cast<std::size_t>(other)]) || !Side::usable(o) ||
        o.contacts[0].obstacle != k)
      continue;
    for (std::size_t order = 0; order < 2; ++order) {
      targets.push_back(Side::point(o, order));
      m.target_vertex.push_back(other);
    }
  }
  const double band = side.band(obstacle);
  m.tr = trace_into_band(m.sys, Side::point(start, 0), band, 1e-3 * band, targets, side.gap_test(k));
  return m;
}

/// The band chains the join will ask for, certified ahead on worker threads
/// (RigidGraphOptions::threads). Each margin vertex is traced toward every other one (the join
/// leaves out those already joined, which changes a trace only where it would end at one of
/// them: then it has no chain to use); a trace that reaches the diagonal gets its chain. A chain
/// that throws is left out (the join computes it again and reports the error).
template <class Side>
ChainCache prefetch_chains(const RigidGraph& g, const Side& side, const std::vector<int>& margins,
                           const RigidGraphOptions& options) {
  ChainCache cache;
  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  const unsigned threads = std::min<unsigned>(options.threads > 0 ? options.threads : hw, static_cast<unsigned>(margins.size()));
  if (threads < 2) return cache;
  struct Slot {
    bool used = false;
    int k = 0, best = -1;
    std::vector<ContactPoint> trace;
    BandChain chain;
  };
  std::vector<Slot> slots(margins.size());
  std::atomic<std::size_t> next{0};
  std::mutex progress_mutex;
  auto worker = [&]() {
    for (std::size_t i = next++; i < margins.size(); i = next++) {
      if (options.progress) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        std::fprintf(stderr, "\r[graph] stage band: chains ahead, margin vertex %zu/%zu, %u threads, %.1f s   ", i + 1,
                     margins.size(), threads, std::chrono::duration<double>(std::chrono::steady_clock::now() - side.t0).count());
      }
      try {
        const auto m = trace_margin(g, side, margins, margins[i], nullptr);
        if (!m || m->tr.end != Trace::End::Diagonal) continue;
        std::string why;
        Slot& s = slots[i];
        s.k = m->k;
        s.best = side.match(m->sys, m->tr.points.back(), m->k, *m->obstacle, &why);
        s.trace = side.chain_trace(m->sys, m->tr.points);
        s.chain = side.chain(m->k, s.trace, s.best);
        s.used = true;
      } catch (...) {
        slots[i].used = false;
      }
    }
  };
  {
    std::vector<std::jthread> pool;
    for (unsigned t = 1; t < threads; ++t) pool.emplace_back(worker);
    worker();
  }
  if (options.progress) std::fprintf(stderr, "\n");
  for (Slot& s : slots)
    if (s.used) cache.chains.emplace(std::make_tuple(s.k, s.best, std::move(s.trace)), std::move(s.chain));
  return cache;
}

/// The join itself, shared by both robot models (the file comment of diagonal_band.hpp).
template <class Side>
void join_margins(RigidGraph& g, Side side, const std::vector<int>& margins, std::size_t order4_count,
                  const FreeTest& free, const CertifyCheck& certify, const RigidGraphOptions& options) {
  const ChainCache cache = prefetch_chains(g, side, margins, options);
  side.cache = &cache;
  std::vector<int> vertex_of(order4_count, -1);
  std::vector<GraphSample> knot_ends;  // where traces end at knots (band_chain.hpp), and their vertices
  std::deque<int> knot_vertex;         // (a deque: add_band_edge keeps a pointer into it)
  std::vector<char> joined(g.vertices.size(), 0);  // margin vertices an earlier band edge ends at
  for (std::size_t mi = 0; mi < margins.size(); ++mi) {
    const int id = margins[mi];
    if (options.progress)
      std::fprintf(stderr, "\r[graph] stage band: margin vertex %zu/%zu, band boxes %zu, %.1f s   ", mi + 1, margins.size(),
                   *side.boxes, std::chrono::duration<double>(std::chrono::steady_clock::now() - side.t0).count());
    if (joined[static_cast<std::size_t>(id)]) continue;
    const auto m = trace_margin(g, side, margins, id, &joined);
    if (!m) continue;
    const GraphSample& start = m->start;
    const int k = m->k;
    const NurbsCurve& obstacle = *m->obstacle;
    const auto& sys = m->sys;
    const Trace& tr = m->tr;
    const std::vector<int>& target_vertex = m->target_vertex;
    auto unjoined = [&](const std::string& why) {
      ++g.stats.margins_unjoined;
      g.vertices[static_cast<std::size_t>(id)].reason += "; continued into the band in double: " + why;
    };
    if (tr.end == Trace::End::Failed || tr.end == Trace::End::ObstacleEnd) {
      unjoined(tr.why);
      continue;
    }
    std::vector<GraphSample> samples;
    for (const Z& p : tr.points) samples.push_back(sys.sample(p, k, options.t_star));
    BandEnd end;
    if (tr.end == Trace::End::Diagonal) {
      std::string why;
      const int best = side.match(sys, tr.points.back(), k, obstacle, &why);
      if (best < 0) {
        // No order-4 contact: perhaps the contacts merge at a knot where the curvature jumps.
        GraphSample at;
        std::string reason, band_note;
        std::vector<GraphSample> arc = side.knot_arc(sys, tr.points, start, k, &at, &reason, &band_note);
        const bool traced = arc.empty() && side.knot_osculation(sys, tr.points.back(), k, &at, &reason);
        if (arc.empty() && !traced) {
          unjoined(why + "; the band system: " + band_note);
          continue;
        }
        if (traced) {  // the trace to the merge point, in double
          arc = samples;
          arc.push_back(at);
        }
        std::size_t slot = 0;
        while (slot < knot_ends.size() && distance(knot_ends[slot], at, options.theta_weight) > 1e-9) ++slot;
        if (slot == knot_ends.size()) {
          knot_ends.push_back(at);
          knot_vertex.push_back(-1);
        }
        samples = std::move(arc);
        end.order4_vertex = &knot_vertex[slot];
        end.order4_reason = reason;
        end.certified = !traced;
        end.last_unsampled = traced;
        end.how = traced ? "ends where the contacts merge at a C^1 knot of the obstacle, traced in double; the band system: " +
                               band_note
                         : "ends where the contacts merge at a knot (" + band_note + ")";
        std::string why2;
        if (!add_band_edge(g, id, std::move(samples), end, free, certify, options.certified_checks_per_edge, options.theta_weight, joined, &why2)) unjoined(why2);
        continue;
      }
      samples.push_back(side.order4_sample(best, k));
      end.order4_vertex = &vertex_of[static_cast<std::size_t>(best)];
      end.order4_reason = side.order4_reason(best);
      std::string band_note;  // the chain's size, or why it was refused
      std::vector<GraphSample> arc = side.certified_arc(sys, tr.points, start, best, k, &band_note);
      if (!arc.empty()) {
        samples = std::move(arc);
        end.certified = true;
        end.how = "ends at the order-4 contact (" + band_note + ")";
      } else {
        end.how = "ends at the order-4 contact it approaches (contacts within " +
                  std::to_string(std::abs(sys.sep(tr.points.back()))) + Side::sep_what + "); the band system: " +
                  band_note;
      }
    } else if (tr.end == Trace::End::Margin) {
      end.to = target_vertex[static_cast<std::size_t>(tr.target)];
      const GraphSample& target = g.vertices[static_cast<std::size_t>(end.to)].at;
      samples.back() = target;
      std::string gap_note;  // the gap box's size, or why it was refused
      std::vector<GraphSample> arc = side.gap_arc(sys, tr.points, start, target, k, &gap_note);
      if (!arc.empty()) {
        samples = std::move(arc);
        end.certified = end.gap = true;
        end.how = "reaches diagonal-margin vertex " + std::to_string(end.to) + " (" + gap_note + ")";
      } else {
        end.how = "reaches diagonal-margin vertex " + std::to_string(end.to) + " (the curve runs along the diagonal); " +
                  gap_note;
      }
    } else {
      unjoined("it leaves the band where no margin vertex is");
      continue;
    }
    std::string why;
    if (!add_band_edge(g, id, std::move(samples), end, free, certify, options.certified_checks_per_edge, options.theta_weight, joined, &why)) unjoined(why);
  }
  if (options.progress && !margins.empty()) std::fprintf(stderr, "\n");
}

}  // namespace

void join_diagonal_margins(RigidGraph& g, const RigidTwoContactBuilder& builder, double band, const FreeTest& free,
                           const CertifyCheck& certify, const RigidGraphOptions& options, double seconds) {
  const std::vector<int> margins = margin_vertices(g);
  if (margins.empty()) return;
  const auto t0 = std::chrono::steady_clock::now();
  CurvatureContactOptions co;
  co.time_limit_seconds = seconds;
  co.obstacles = margin_obstacles(g, margins);
  if (options.progress)
    std::fprintf(stderr, "[graph] stage band: order-4 contacts on %zu obstacle curve(s), %zu margin vertices\n", co.obstacles.size(),
                 margins.size());
  const CurvatureContactResult cc = find_curvature_contacts(builder, co);
  note_order4_search(g, cc);
  const Rational cell = Rational(options.diagonal_margin) * builder.robot_period();
  join_margins(g, ParametricBand{builder, cc, band, options.t_star, cell, options, &g.stats.band_boxes, seconds, t0}, margins,
               cc.contacts.size(), free, certify, options);
  g.stats.seconds_band = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void join_implicit_diagonal_margins(RigidGraph& g, const ImplicitContactBuilder& builder, double band_fraction,
                                    const FreeTest& free, const CertifyCheck& certify, const RigidGraphOptions& options,
                                    double seconds) {
  const std::vector<int> margins = margin_vertices(g);
  if (margins.empty()) return;
  const auto t0 = std::chrono::steady_clock::now();
  CurvatureContactOptions co;
  co.time_limit_seconds = seconds;
  co.obstacles = margin_obstacles(g, margins);
  if (options.progress)
    std::fprintf(stderr, "[graph] stage band: order-4 contacts on %zu obstacle curve(s), %zu margin vertices\n", co.obstacles.size(),
                 margins.size());
  const ImplicitCurvatureContactResult cc = find_implicit_curvature_contacts(builder, co);
  note_order4_search(g, cc);
  join_margins(g, ImplicitBand{builder, cc, band_fraction, options.t_star, options, &g.stats.band_boxes, seconds, t0}, margins,
               cc.contacts.size(), free, certify,
               options);
  g.stats.seconds_band = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace kc::detail
