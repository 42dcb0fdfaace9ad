#include "edge_certify.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <numbers>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "diagonal_band.hpp"
#include "graph_util.hpp"
#include "kcontact/bezier/rotation.hpp"
#include "kcontact/contact/band_system.hpp"
#include "kcontact/contact/placement.hpp"
#include "kcontact/kernel/error.hpp"
#include "kcontact/kernel/interval.hpp"
#include "kcontact/solver/zero_dim_solver.hpp"

namespace kc::detail {

namespace {

using Clock = std::chrono::steady_clock;
using IPoly = BernsteinPoly<Interval>;
using Z = std::array<Interval, 5>;  // u1 v1 u2 v2 s

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// Ends where the solver stopped short of the arc's true end (the box beyond the edge's last
/// sample is not resolved): the edge's proof says nothing past that sample.
bool open_end(GraphVertexKind k) {
  return k == GraphVertexKind::Budget || k == GraphVertexKind::Unresolved || k == GraphVertexKind::Singular ||
         k == GraphVertexKind::Degenerate;
}

/// The tuple of one segment: pieces and chart. band >= 0: the band system (blow-up 0) of one
/// obstacle curve (ok1 = ok2), contact 1 on pieces rp1 and op1, contact 2 on the same pieces or
/// the next robot piece rp2 / the adjacent obstacle piece op2 (straddling a knot); unknowns
/// u1 (or tau) v1 (or sigma) a lambda s (band_system.hpp).
struct Key {
  int rp1 = 0, ok1 = 0, op1 = 0, rp2 = 0, ok2 = 0, op2 = 0, chart = 0, band = -1;
  long ratio = 0;  ///< a band system's bound on |lambda|
  auto tie() const { return std::tie(rp1, ok1, op1, rp2, ok2, op2, chart, band, ratio); }
  bool operator<(const Key& o) const { return tie() < o.tie(); }
};

/// The 2-contact system of a key in interval form, its Jacobian, the spans of its first four
/// unknowns and the pieces of contact 1. Parametric robot: unknowns u1 v1 u2 v2 s, the
/// configuration (x, y) = D(v1) - R S(u1). Implicit robot: unknowns v1 X1 Y1 v2 s,
/// (x, y) = D(v1) - R (X1, Y1); the robot piece (r, rt) is not used.
struct SegSystem {
  int chart = 0;
  bool implicit = false;
  std::vector<IPoly> f;
  std::array<std::array<IPoly, 5>, 4> jac;
  std::array<std::array<double, 2>, 4> span{};
  // Robot piece 1: X Y W and the tangent numerators X'W - XW', Y'W - YW'; obstacle piece 1 likewise.
  std::array<IPoly, 3> r, o;
  std::array<IPoly, 2> rt, ot;
  // A band system whose contacts straddle the robot's knot ku (unknown 0 is tau: u1 = ku - tau a,
  // u2 = ku + (1 - tau) a) or the obstacle's knot kv (unknown 1 is sigma: v1 = kv - sigma e,
  // v2 = kv + (1 - sigma) e, e = lambda a).
  bool su = false, sv = false;
  Interval ku, kv;
};

/// A band segment's contact parameters (u1, v1, u2, v2) enclosed over z.
std::array<Interval, 4> band_contacts(const SegSystem& sys, const Z& z) {
  const Interval e = z[3] * z[2];
  return {sys.su ? sys.ku - z[0] * z[2] : z[0], sys.sv ? sys.kv - z[1] * e : z[1],
          sys.su ? sys.ku + (Interval(1.0) - z[0]) * z[2] : z[0] + z[2], sys.sv ? sys.kv + (Interval(1.0) - z[1]) * e : z[1] + e};
}

struct Located {
  Key key;
  std::array<double, 5> za{}, zb{};
};

/// A segment's tube: along coordinate k over P, the curve is in the box z (z[k] = P); zm encloses
/// the curve point at p = pm; dz encloses dz/dp over the tube (dz[k] = 1).
struct Tube {
  int k = 0;
  double lo = 0, hi = 0, pm = 0;
  Z z, zm, dz;
  Z zbig;             ///< the box the Krawczyk test passed on: the curve point at each p is unique in it
  std::array<std::array<Interval, 5>, 4> jbig;  ///< the Jacobian enclosed over zbig
  Eigen::Matrix4d y;  ///< inverse of the Jacobian in the other coordinates at the middle
};

Interval eval(const IPoly& p, const Z& x) {
  if (p.axes().empty()) return p.coefficients().front();
  return p.evaluate(std::vector<Interval>(x.begin(), x.end()));
}

/// The range of p over a box: the polynomial restricted to the box (de Casteljau in interval
/// arithmetic), then the hull of its coefficients. Much tighter than evaluating the Bernstein
/// form at interval arguments, which widens by the size of the coefficients, not of their
/// differences.
Interval range_box(const IPoly& p, const Z& box) {
  if (p.axes().empty()) return p.coefficients().front();
  thread_local std::vector<Interval> c;
  c.assign(p.coefficients().begin(), p.coefficients().end());
  const auto& axes = p.axes();
  // Layout: the last axis is contiguous (bernstein_poly.hpp).
  std::size_t inner = c.size();
  for (std::size_t k = 0; k < axes.size(); ++k) {
    const std::size_t n = static_cast<std::size_t>(axes[k].degree) + 1;
    inner /= n;
    if (n == 1) continue;
    const Interval& b = box[static_cast<std::size_t>(axes[k].var)];
    const Interval alo(axes[k].lo), len = Interval(axes[k].hi) - alo;
    // A parameter range [ta, tb] of the axis's [0, 1] containing the box's (outward).
    const double ta = std::clamp(((Interval(b.lower()) - alo) / len).lower(), 0.0, 1.0);
    const double tb = std::clamp(((Interval(b.upper()) - alo) / len).upper(), 0.0, 1.0);
    if (!(ta < tb)) return p.evaluate(std::vector<Interval>(box.begin(), box.end()));
    const std::size_t outer = c.size() / (n * inner);
    // Keep [ta, 1] (de Casteljau at ta leaves the right piece in place), then [0, lam] of it,
    // lam >= (tb - ta) / (1 - ta).
    const double lam = ta > 0 ? std::min(1.0, ((Interval(tb) - Interval(ta)) / (Interval(1.0) - Interval(ta))).upper()) : tb;
    for (std::size_t o = 0; o < outer; ++o) {
      Interval* q = c.data() + o * n * inner;
      if (ta > 0) {
        const Interval t(ta), u = Interval(1.0) - t;
        for (std::size_t r = 1; r < n; ++r)
          for (std::size_t j = 0; j + r < n; ++j)
            for (std::size_t e = 0; e < inner; ++e) q[j * inner + e] = u * q[j * inner + e] + t * q[(j + 1) * inner + e];
      }
      if (lam < 1) {
        const Interval t(lam), u = Interval(1.0) - t;
        for (std::size_t r = 1; r < n; ++r)
          for (std::size_t j = n - 1; j >= r; --j)
            for (std::size_t e = 0; e < inner; ++e) q[j * inner + e] = u * q[(j - 1) * inner + e] + t * q[j * inner + e];
      }
    }
  }
  Interval h = c.front();
  for (const auto& v : c) {
    if (!v.is_valid()) return Interval::entire();
    h = hull(h, v);
  }
  return h;
}

/// The range of a univariate p (in unknown 0) over t.
Interval range1(const IPoly& p, const Interval& t) {
  if (p.axes().empty()) return p.coefficients().front();
  Z box;
  box[0] = t;
  return range_box(p, box);
}

Interval widen(const Interval& a, double r) { return Interval(a.lower() - r, a.upper() + r); }

bool strictly_inside(const Interval& a, const Interval& b) { return b.lower() < a.lower() && a.upper() < b.upper(); }

/// A proved sub-tube of a segment and its configuration model.
struct Proved {
  Tube tube;
  SweptConfiguration model;
};

/// A segment of an edge: samples i .. j, their tuple and chart, its proved sub-tubes in order.
struct Seg {
  std::size_t i = 0, j = 0;
  Located loc;
  std::vector<Proved> proved;
};

/// The exact configuration lies in the model's set at p = lo or p = hi.
bool in_set(const SweptConfiguration& m, const RigidConfigurationExact& q) {
  for (int e = 0; e < 2; ++e)
    if (m.x[e].contains(q.x) && m.y[e].contains(q.y) && m.c[e].contains(q.cos_theta) && m.s[e].contains(q.sin_theta))
      return true;
  return false;
}

class Certifier {
 public:
  Certifier(RigidGraph& g, const RigidTwoContactBuilder& b, const SweptPlacement& sp) : g_(g), builder_(&b), swept_(&sp) {
    robot_period_ = b.robot_period().to_double();
    robot_period_i_ = Interval(b.robot_period());
    const auto bb = b.robot().bounding_box();
    robot_radius_ = std::max({std::abs(bb[0]), std::abs(bb[1]), std::abs(bb[2]), std::abs(bb[3])}) * std::sqrt(2.0);
    robot_lo_ = b.robot().domain_lo().to_double();
    for (int i = 0; i < b.robot_piece_count(); ++i) robot_spans_.push_back({b.robot_piece(i).u0.to_double(), b.robot_piece(i).u1.to_double()});
    set_obstacles(b.obstacles());
  }

  Certifier(RigidGraph& g, const ImplicitContactBuilder& b, const SweptImplicitPlacement& sp)
      : g_(g), implicit_builder_(&b), implicit_swept_(&sp) {
    const auto& bx = b.robot().box;
    robot_radius_ = 0;
    for (const auto& c : bx) robot_radius_ = std::max(robot_radius_, std::abs(c.to_double()));
    robot_radius_ *= std::sqrt(2.0);
    set_obstacles(b.obstacles());
  }

  std::size_t segments = 0, segments_proved = 0;

  /// Certifies edge e; empty string when proved, else why not.
  std::string edge(GraphEdge& e) {
    if (e.samples.size() < 2) return "fewer than two samples";
    for (const auto& x : e.samples)
      if (x.contacts.size() != 2) return "not a 2-contact edge";
    bool contact_checked = false;
    for (const auto& c : e.placement) contact_checked = contact_checked || c.status == "contact";
    if (!contact_checked) return "no certified placement check proved a sample contact-only (containment)";
    const GraphVertex* ends[2] = {&g_.vertices[static_cast<std::size_t>(e.from)], &g_.vertices[static_cast<std::size_t>(e.to)]};
    bool three[2] = {false, false};
    for (int s = 0; s < 2; ++s) {
      if (e.closed) break;
      const GraphVertexKind k = ends[s]->kind;
      // At every other kind the edge ends at one of its own samples, and the proof covers the
      // arc up to that sample and no further (no padding past it): at budget, unresolved,
      // singular and degenerate boxes that sample is a proved boundary point of the box the
      // solver left unresolved, a regular point of the arc. A curvature contact ends a band edge
      // at the sample where its contacts merge, a regular point of the band system's curve.
      if (k == GraphVertexKind::ThreeContact) {
        if (!ends[s]->certified) return "a 3-contact end is not certified";
        three[s] = true;
      }
    }
    std::vector<GraphSample> s = e.samples;
    if (e.closed && distance(s.front(), s.back(), 0) > 1e-12 * (1 + std::abs(s.front().q[0]))) s.push_back(s.front());
    // The sample whose placement check proved contact-only: a segment boundary (containment).
    std::size_t anchor = s.size();
    for (const auto& c : e.placement)
      if (c.status == "contact") {
        anchor = static_cast<std::size_t>(c.sample);
        break;
      }
    // The same contact first in every sample (the solver's tuples may list the two contacts in
    // either order, so the order can flip where the edge passes from one tuple to the next).
    for (std::size_t i = 0; i + 1 < s.size(); ++i)
      if (contact_mismatch(s[i], s[i + 1], true) < contact_mismatch(s[i], s[i + 1], false)) {
        std::swap(s[i + 1].contacts[0], s[i + 1].contacts[1]);
        if (s[i + 1].robot_points.size() == 2) std::swap(s[i + 1].robot_points[0], s[i + 1].robot_points[1]);
      }
    // A band edge (two contacts on one robot piece and one obstacle piece, merging or close):
    // its tubes follow the band system, which stays regular where the contacts merge.
    band_ = !implicit() && is_band_edge(e);
    if (band_) {
      if (three[0] || three[1]) return "a band edge ending at a 3-contact vertex is not supported";
      // Contact 2 ahead of contact 1 along the robot (a = u2 - u1 > 0) at the margin end.
      const std::size_t far = distance_apart(s.front()) >= distance_apart(s.back()) ? 0 : s.size() - 1;
      if (near_copy(s[far].contacts[1].u, s[far].contacts[0].u, true, robot_period_) < s[far].contacts[0].u)
        for (auto& x : s) std::swap(x.contacts[0], x.contacts[1]);
      double lmax = 0;
      for (const auto& x : s) lmax = std::max(lmax, std::abs(band_ratio(x)));
      if (!(lmax < 1e3)) return "a band edge whose obstacle step is not bounded by the robot's (blow-up 1) is not supported";
      band_ratio_bound_ = static_cast<long>(std::ceil(2 * lmax + 1));
    }
    // Consecutive samples in different piece tuples or charts: points of the arc on the faces
    // between them are added, so that every segment lies in one tuple and chart.
    for (std::size_t i = 0; i + 1 < s.size(); ++i) {
      for (int extra = 0; extra < 5 && !locate(s[i], s[i + 1]); ++extra) {
        std::optional<GraphSample> f = face_sample(s[i], s[i + 1]);
        if (!f) break;
        s.insert(s.begin() + static_cast<std::ptrdiff_t>(i) + 1, std::move(*f));
        if (anchor < s.size() && anchor > i) ++anchor;
        ++i;
      }
    }
    const std::size_t n = s.size() - 1;
    // A band edge's hardest steps are its last ones, next to the merge: the last four are tried
    // first (from the end), so that an edge that cannot be proved there fails before its other
    // segments are worked on. Only an order of work: every segment is proved below.
    for (std::size_t k = 1; band_ && k <= 4 && k < n; ++k) {
      const auto lf = locate(s[n - k], s[n - k + 1]);
      if (!lf) break;
      Seg step{n - k, n - k + 1, *lf, {}};
      std::string why;
      ++segments;
      if (!prove_segment(step, n, e.closed, three, ends, &why)) return "segment " + std::to_string(n - k) + ": " + why;
    }
    // Segments of a few sample steps in one piece tuple and chart; a group that cannot be
    // proved is retried step by step. The group length adapts: doubled (up to 8) after a proved
    // group, back to one step after a failed one.
    std::size_t group = 2;
    std::vector<Seg> segs;
    std::size_t i = 0;
    while (i < n) {
      std::size_t j = std::min(n, i + group);
      if (anchor > i && anchor < j) j = anchor;
      std::optional<Located> loc = locate(s[i], s[j]);
      for (std::size_t m = i + 1; m < j && loc; ++m) {
        const auto lm = locate(s[i], s[m]);
        if (!lm || lm->key.tie() != loc->key.tie()) loc.reset();
      }
      if (!loc || j == i + 1) {
        j = i + 1;
        loc = locate(s[i], s[j]);
      }
      if (!loc) return "segment " + std::to_string(i) + ": its samples do not lie in one piece tuple and chart";
      Seg sg{i, j, *loc, {}};
      std::string why;
      ++segments;
      if (prove_segment(sg, n, e.closed, three, ends, &why)) {
        group = std::min<std::size_t>(8, 2 * group);
      } else {
        if (j == i + 1) return "segment " + std::to_string(i) + ": " + why;
        group = 1;
        j = i + 1;  // the group failed: one sample step
        const auto l1 = locate(s[i], s[j]);
        if (!l1) return "segment " + std::to_string(i) + ": its samples do not lie in one piece tuple and chart";
        sg = Seg{i, j, *l1, {}};
        ++segments;
        if (!prove_segment(sg, n, e.closed, three, ends, &why)) return "segment " + std::to_string(i) + ": " + why;
      }
      ++segments_proved;
      segs.push_back(std::move(sg));
      i = j;
    }
    // The tubes chain: the curve point at each joint lies in both neighbouring tubes.
    for (std::size_t k = 0; k + 1 < segs.size() || (e.closed && k < segs.size() && segs.size() > 1); ++k) {
      const Seg& a = segs[k];
      const Seg& b = segs[(k + 1) % segs.size()];
      if (!joint(a.loc, a.proved.back(), b.loc, b.proved.front()))
        return "the tubes of the segments at samples " + std::to_string(a.i) + " and " + std::to_string(b.i) +
               " are not proved to join";
    }
    // Containment: the contact-only sample's exact configuration lies in a neighbouring tube's set.
    if (anchor <= n) {
      const GraphSample& at = s[anchor];
      const RigidConfigurationExact q = exact_configuration(at.q[0], at.q[1], at.q[2]);
      for (const Seg& sg : segs) {
        if (sg.i != anchor && sg.j != anchor) continue;
        for (const Proved& p : sg.proved)
          if (in_set(p.model, q)) return {};
      }
    }
    return "no contact-only sample lies in the configuration set of its tubes";
  }

 private:
  RigidGraph& g_;
  // One of the two robot kinds: the parametric builder and check, or the implicit ones.
  const RigidTwoContactBuilder* builder_ = nullptr;
  const SweptPlacement* swept_ = nullptr;
  const ImplicitContactBuilder* implicit_builder_ = nullptr;
  const SweptImplicitPlacement* implicit_swept_ = nullptr;
  double robot_period_ = 1, robot_lo_ = 0, robot_radius_ = 1;
  std::vector<std::array<double, 2>> robot_spans_;
  std::vector<bool> obstacle_closed_;
  std::vector<double> obstacle_lo_, obstacle_period_;
  Interval robot_period_i_;
  std::vector<Interval> obstacle_period_i_;
  std::vector<std::vector<std::array<double, 2>>> obstacle_spans_;
  std::map<Key, SegSystem> systems_;
  bool band_ = false;                   ///< the edge being proved is a band edge
  long band_ratio_bound_ = 1;           ///< its band systems' bound on |lambda|

  bool implicit() const { return implicit_builder_ != nullptr; }

  /// How far apart a sample's two contacts are along the robot (wrapped).
  double distance_apart(const GraphSample& x) const {
    return std::abs(near_copy(x.contacts[1].u, x.contacts[0].u, true, robot_period_) - x.contacts[0].u);
  }

  /// The band ratio lambda = (v2 - v1) / (u2 - u1) of a sample; where the contacts (nearly)
  /// coincide, its limit -|S'(u1)| / |D'(v1)| (the chord R (S(u2) - S(u1)) = D(v2) - D(v1) with
  /// anti-parallel tangents). Only a starting value for the tubes. NaN outside the pieces.
  double band_ratio(const GraphSample& x) const {
    const GraphContact &c1 = x.contacts[0], &c2 = x.contacts[1];
    const auto ok = static_cast<std::size_t>(c1.obstacle);
    const double a = near_copy(c2.u, c1.u, true, robot_period_) - c1.u;
    const double b = near_copy(c2.v, c1.v, obstacle_closed_[ok], obstacle_period_[ok]) - c1.v;
    if (std::abs(a) > 1e-7 * robot_period_) return b / a;
    const int rp = piece_in(robot_spans_, wrap_to(c1.u, robot_lo_, robot_period_));
    const double v = obstacle_closed_[ok] ? wrap_to(c1.v, obstacle_lo_[ok], obstacle_period_[ok]) : c1.v;
    const int op = piece_in(obstacle_spans_[ok], v);
    if (rp < 0 || op < 0) return NAN;
    return -local(builder_->robot_piece(rp), wrap_to(c1.u, robot_lo_, robot_period_)).speed /
           local(builder_->obstacle_piece({c1.obstacle, op}), v).speed;
  }

  void set_obstacles(const std::vector<NurbsCurve>& obstacles) {
    for (const NurbsCurve& c : obstacles) {
      obstacle_closed_.push_back(c.closed());
      obstacle_lo_.push_back(c.domain_lo().to_double());
      obstacle_period_.push_back((c.domain_hi() - c.domain_lo()).to_double());
      obstacle_period_i_.push_back(Interval(c.domain_hi() - c.domain_lo()));
      std::vector<std::array<double, 2>> spans;
      for (const auto& p : c.bezier_pieces()) spans.push_back({p.u0.to_double(), p.u1.to_double()});
      obstacle_spans_.push_back(std::move(spans));
    }
  }

  const RationalBezierPiece& obstacle_piece(const ObstaclePieceRef& r) const {
    return implicit() ? implicit_builder_->obstacle_piece(r) : builder_->obstacle_piece(r);
  }

  /// The index in z of contact c's robot parameter (-1 for an implicit robot: its robot point is
  /// X1 Y1 for contact 0) and of its obstacle parameter.
  int u_index(int c) const { return implicit() ? -1 : 2 * c; }
  int v_index(int c) const { return implicit() ? (c == 0 ? 0 : 3) : 2 * c + 1; }

  static int piece_in(const std::vector<std::array<double, 2>>& spans, double t) {
    for (std::size_t i = 0; i < spans.size(); ++i)
      if (spans[i][0] <= t && t <= spans[i][1]) return static_cast<int>(i);
    return -1;
  }

  /// The pair of parameters a, b of one curve moved (by whole periods) so that both lie in the
  /// piece holding their midpoint; the piece, or -1.
  static int place(double& a, double& b, bool periodic, double lo, double period,
                   const std::vector<std::array<double, 2>>& spans) {
    if (periodic) {
      if (b - a > 0.5 * period) b -= period;
      if (a - b > 0.5 * period) b += period;
      const double mid = 0.5 * (a + b);
      const double shift = wrap_to(mid, lo, period) - mid;
      a += shift, b += shift;
    }
    const int p = piece_in(spans, 0.5 * (a + b));
    if (p < 0) return -1;
    const auto& sp = spans[static_cast<std::size_t>(p)];
    const double tol = 1e-10 * (sp[1] - sp[0]);
    for (double* t : {&a, &b}) {
      if (*t < sp[0] - tol || *t > sp[1] + tol) return -1;
      // A sample within the tolerance of a piece end is on that face (the solver's face point).
      if (std::abs(*t - sp[0]) <= tol) *t = sp[0];
      if (std::abs(*t - sp[1]) <= tol) *t = sp[1];
    }
    return p;
  }

  /// One rotation chart holding both samples: l's chart and s coordinates; false when none does.
  static bool chart_of(const GraphSample& a, const GraphSample& b, Located& l) {
    ChartPoint ca = theta_to_chart(a.q[2]), cb = theta_to_chart(b.q[2]);
    auto other = [](double s) { return s == 0 ? INFINITY : -1 / s; };
    int chart = ca.chart;
    double sa = ca.s, sb = cb.chart == chart ? cb.s : other(cb.s);
    if (std::abs(sb) > 1 + 1e-9) {
      chart = cb.chart;
      sb = cb.s;
      sa = ca.chart == chart ? ca.s : other(ca.s);
      if (std::abs(sa) > 1 + 1e-9) return false;
    }
    l.key.chart = chart;
    l.za[4] = sa, l.zb[4] = sb;
    return true;
  }

  std::optional<Located> locate(const GraphSample& a, const GraphSample& b) const {
    if (band_) return locate_band(a, b);
    Located l;
    if (!chart_of(a, b, l)) return std::nullopt;
    if (implicit()) {  // the robot point of contact 0: X1 Y1
      if (a.robot_points.size() != 2 || b.robot_points.size() != 2) return std::nullopt;
      for (std::size_t j = 0; j < 2; ++j) l.za[1 + j] = a.robot_points[0][j], l.zb[1 + j] = b.robot_points[0][j];
    }
    for (int c = 0; c < 2; ++c) {
      const auto& ga = a.contacts[static_cast<std::size_t>(c)];
      const auto& gb = b.contacts[static_cast<std::size_t>(c)];
      if (ga.obstacle != gb.obstacle) return std::nullopt;
      double ua = ga.u, ub = gb.u, va = ga.v, vb = gb.v;
      const int rp = implicit() ? 0 : place(ua, ub, true, robot_lo_, robot_period_, robot_spans_);
      const auto ok = static_cast<std::size_t>(ga.obstacle);
      const int op = place(va, vb, obstacle_closed_[ok], obstacle_lo_[ok], obstacle_period_[ok], obstacle_spans_[ok]);
      if (rp < 0 || op < 0) return std::nullopt;
      (c == 0 ? l.key.rp1 : l.key.rp2) = rp;
      (c == 0 ? l.key.ok1 : l.key.ok2) = ga.obstacle;
      (c == 0 ? l.key.op1 : l.key.op2) = op;
      if (u_index(c) >= 0) l.za[static_cast<std::size_t>(u_index(c))] = ua, l.zb[static_cast<std::size_t>(u_index(c))] = ub;
      l.za[static_cast<std::size_t>(v_index(c))] = va, l.zb[static_cast<std::size_t>(v_index(c))] = vb;
    }
    return l;
  }

  /// A band edge's two samples in one band tuple and chart: contact 1 of both samples on one
  /// robot piece and one obstacle piece, contact 2 on the same pieces or the adjacent ones (the
  /// contacts straddle the knot between them; not across a closed curve's seam),
  /// z = (u1 or tau, v1 or sigma, a = u2 - u1, lambda = (v2 - v1) / a, s).
  std::optional<Located> locate_band(const GraphSample& a, const GraphSample& b) const {
    Located l;
    if (!chart_of(a, b, l)) return std::nullopt;
    const int ob = a.contacts[0].obstacle;
    for (const GraphSample* x : {&a, &b})
      for (const auto& c : x->contacts)
        if (c.obstacle != ob) return std::nullopt;
    const auto ok = static_cast<std::size_t>(ob);
    const auto& ospans = obstacle_spans_[ok];
    std::array<double, 2> u1{a.contacts[0].u, b.contacts[0].u}, v1{a.contacts[0].v, b.contacts[0].v}, u2{}, v2{};
    const int rp1 = place(u1[0], u1[1], true, robot_lo_, robot_period_, robot_spans_);
    const int op1 = place(v1[0], v1[1], obstacle_closed_[ok], obstacle_lo_[ok], obstacle_period_[ok], ospans);
    if (rp1 < 0 || op1 < 0) return std::nullopt;
    const std::array<const GraphSample*, 2> xs{&a, &b};
    for (std::size_t i = 0; i < 2; ++i) {
      u2[i] = near_copy(xs[i]->contacts[1].u, u1[i], true, robot_period_);
      v2[i] = near_copy(xs[i]->contacts[1].v, v1[i], obstacle_closed_[ok], obstacle_period_[ok]);
    }
    // Contact 2's pieces, in contact 1's window (no wrap: past a seam piece_in finds none).
    const int rp2 = place(u2[0], u2[1], false, robot_lo_, robot_period_, robot_spans_);
    const int op2 = place(v2[0], v2[1], false, obstacle_lo_[ok], obstacle_period_[ok], ospans);
    if (rp2 < 0 || op2 < 0 || (rp2 != rp1 && rp2 != rp1 + 1) || std::abs(op2 - op1) > 1) return std::nullopt;
    const bool su = rp2 != rp1, sv = op2 != op1;
    const double ku = robot_spans_[static_cast<std::size_t>(rp1)][1];
    const double kv = op2 == op1 + 1 ? ospans[static_cast<std::size_t>(op1)][1] : ospans[static_cast<std::size_t>(op1)][0];
    // tau and sigma (start values only): where the contacts merge, the other sample's.
    std::array<double, 2> tau{NAN, NAN}, sigma{NAN, NAN};
    for (std::size_t i = 0; i < 2; ++i) {
      const double da = u2[i] - u1[i], de = v2[i] - v1[i];
      if (std::abs(da) > 1e-12 * robot_period_) tau[i] = (ku - u1[i]) / da;
      if (std::abs(de) > 1e-12 * obstacle_period_[ok]) sigma[i] = (kv - v1[i]) / de;
    }
    for (auto* t : {&tau, &sigma}) {
      for (std::size_t i = 0; i < 2; ++i)
        if (!std::isfinite((*t)[i])) (*t)[i] = (*t)[1 - i];
      for (std::size_t i = 0; i < 2; ++i)
        if (!std::isfinite((*t)[i])) (*t)[i] = 0.5;
    }
    for (std::size_t i = 0; i < 2; ++i) {
      const double lambda = band_ratio(*xs[i]);
      if (!std::isfinite(lambda)) return std::nullopt;
      auto& z = i == 0 ? l.za : l.zb;
      z[0] = su ? tau[i] : u1[i], z[1] = sv ? sigma[i] : v1[i], z[2] = std::max(0.0, u2[i] - u1[i]), z[3] = lambda;
    }
    l.key.rp1 = rp1, l.key.rp2 = rp2;
    l.key.ok1 = l.key.ok2 = ob;
    l.key.op1 = op1, l.key.op2 = op2;
    l.key.band = 0;
    l.key.ratio = band_ratio_bound_;
    return l;
  }

  /// How far apart the contacts of a and b are (in fractions of the curves' domains), contact c
  /// of a against contact c of b, or against the other one when `swapped`.
  double contact_mismatch(const GraphSample& a, const GraphSample& b, bool swapped) const {
    double d = 0;
    for (std::size_t c = 0; c < 2; ++c) {
      const GraphContact& ga = a.contacts[c];
      const GraphContact& gb = b.contacts[swapped ? 1 - c : c];
      if (ga.obstacle != gb.obstacle) return INFINITY;
      const auto ok = static_cast<std::size_t>(ga.obstacle);
      const double pv = obstacle_period_[ok];
      if (!implicit()) d += std::abs(near_copy(gb.u, ga.u, true, robot_period_) - ga.u) / robot_period_;
      d += std::abs(near_copy(gb.v, ga.v, obstacle_closed_[ok], pv) - ga.v) / pv;
    }
    return d;
  }

  /// The nearest value of t + m period (m whole) to `near`, for a closed curve; t otherwise.
  static double near_copy(double t, double near, bool periodic, double period) {
    if (!periodic) return t;
    return t + std::round((near - t) / period) * period;
  }

  /// A point of the arc between samples a and b that lie in different piece tuples or charts: on
  /// the first face of a's tuple and chart that the straight line from a to b crosses, the other
  /// four unknowns Newton-corrected in double. Only a starting point for the tubes, which prove
  /// that the arc passes through it (item 1 of proofs/rigid_two_contact.md). Empty when the line
  /// does not leave a's tuple, or Newton does not converge on the face.
  std::optional<GraphSample> face_sample(const GraphSample& a, const GraphSample& b) {
    if (band_) return std::nullopt;  // a band edge stays in one band tuple and chart
    const auto la = locate(a, a);
    if (!la || a.contacts.size() != 2 || b.contacts.size() != 2) return std::nullopt;
    const SegSystem& sys = system(la->key);
    const std::array<double, 5> za = la->za;
    std::array<double, 5> zb{};
    const ChartPoint cb = theta_to_chart(b.q[2]);
    zb[4] = cb.chart == la->key.chart ? cb.s : (cb.s == 0 ? INFINITY : -1 / cb.s);
    if (!std::isfinite(zb[4])) return std::nullopt;
    if (implicit()) {
      if (b.robot_points.size() != 2) return std::nullopt;
      zb[1] = b.robot_points[0][0], zb[2] = b.robot_points[0][1];
    }
    for (int c = 0; c < 2; ++c) {
      const GraphContact& gb = b.contacts[static_cast<std::size_t>(c)];
      if (gb.obstacle != a.contacts[static_cast<std::size_t>(c)].obstacle) return std::nullopt;
      const auto ok = static_cast<std::size_t>(gb.obstacle);
      const int ui = u_index(c);
      const auto vi = static_cast<std::size_t>(v_index(c));
      if (ui >= 0) zb[static_cast<std::size_t>(ui)] = near_copy(gb.u, za[static_cast<std::size_t>(ui)], true, robot_period_);
      zb[vi] = near_copy(gb.v, za[vi], obstacle_closed_[ok], obstacle_period_[ok]);
    }
    // The first face crossed: the smallest fraction lambda of the step.
    int k = -1;
    double lambda = 2, face = 0;
    for (std::size_t j = 0; j < 5; ++j) {
      const double lo = j < 4 ? sys.span[j][0] : -1.0, hi = j < 4 ? sys.span[j][1] : 1.0;
      const double d = zb[j] - za[j];
      double f = 0;
      if (zb[j] > hi && d > 0) f = (hi - za[j]) / d;
      else if (zb[j] < lo && d < 0) f = (lo - za[j]) / d;
      else continue;
      if (f < lambda) lambda = f, k = static_cast<int>(j), face = zb[j] > hi ? hi : lo;
    }
    if (k < 0 || !(lambda >= 0 && lambda <= 1)) return std::nullopt;
    const auto ks = static_cast<std::size_t>(k);
    std::array<double, 5> z{};
    for (std::size_t j = 0; j < 5; ++j) z[j] = za[j] + lambda * (zb[j] - za[j]);
    z[ks] = face;
    std::array<std::size_t, 4> o{};
    for (std::size_t j = 0, c = 0; j < 5; ++j)
      if (j != ks) o[c++] = j;
    bool converged = false;
    for (int it = 0; it < 20 && !converged; ++it) {
      Z x;
      for (std::size_t j = 0; j < 5; ++j) x[j] = Interval(z[j]);
      Eigen::Vector4d f;
      Eigen::Matrix4d jm;
      for (std::size_t i = 0; i < 4; ++i) {
        f(static_cast<int>(i)) = eval(sys.f[i], x).mid();
        for (std::size_t c = 0; c < 4; ++c) jm(static_cast<int>(i), static_cast<int>(c)) = eval(sys.jac[i][o[c]], x).mid();
      }
      const Eigen::Vector4d dz = jm.fullPivLu().solve(f);
      if (!dz.allFinite()) return std::nullopt;
      double step = 0;
      for (std::size_t c = 0; c < 4; ++c) {
        z[o[c]] -= dz(static_cast<int>(c));
        step = std::max(step, std::abs(dz(static_cast<int>(c))) / (1 + std::abs(z[o[c]])));
      }
      converged = step < 1e-14;
    }
    if (!converged) return std::nullopt;
    // Still between a and b, and inside a's tuple (up to rounding).
    for (std::size_t j = 0; j < 4; ++j) {
      const double w = sys.span[j][1] - sys.span[j][0], tol = 1e-9 * w;
      if (z[j] < sys.span[j][0] - tol || z[j] > sys.span[j][1] + tol) return std::nullopt;
      if (z[j] < std::min(za[j], zb[j]) - 0.5 * w || z[j] > std::max(za[j], zb[j]) + 0.5 * w) return std::nullopt;
    }
    if (std::abs(z[4]) > 1 + 1e-9) return std::nullopt;
    GraphSample g;
    Z zi;
    for (std::size_t j = 0; j < 5; ++j) zi[j] = Interval(z[j]);
    std::array<Interval, 4> q;
    config(sys, zi, nullptr, q, nullptr);
    g.q = {q[0].mid(), q[1].mid(), chart_to_theta(sys.chart, z[4]), a.q[3]};
    // theta continuous with a's (the graph's samples are unwrapped along an edge).
    g.q[2] += std::round((a.q[2] - g.q[2]) / (2 * std::numbers::pi)) * 2 * std::numbers::pi;
    for (int c = 0; c < 2; ++c) {
      const int ui = u_index(c);
      g.contacts.push_back({ui >= 0 ? z[static_cast<std::size_t>(ui)] : 0.0, a.contacts[static_cast<std::size_t>(c)].obstacle,
                            z[static_cast<std::size_t>(v_index(c))]});
    }
    if (implicit()) {  // the robot points: X1 Y1, and contact 1's obstacle point in the robot's frame
      RigidConfiguration rq;
      rq.x = g.q[0], rq.y = g.q[1], rq.theta = g.q[2];
      const Vec2 d = implicit_builder_->obstacles()[static_cast<std::size_t>(g.contacts[1].obstacle)].evaluate(g.contacts[1].v);
      g.robot_points = {{z[1], z[2]}, ImplicitContactBuilder::robot_point(rq, {d[0], d[1]})};
    }
    return g;
  }

  const SegSystem& system(const Key& k) {
    auto it = systems_.find(k);
    if (it != systems_.end()) return it->second;
    SegSystem s;
    s.chart = k.chart;
    s.implicit = implicit();
    PolySystem<Rational> sys;
    if (implicit()) {
      ImplicitContactTuple t;
      t.obstacles = {{k.ok1, k.op1}, {k.ok2, k.op2}};
      t.chart = k.chart;
      // A tuple that may meet the diagonal is built on its whole pieces (the builder wants
      // spans there): the tube needs the polynomials, not the solver's cover.
      if (implicit_builder_->touches_diagonal(t))
        for (std::size_t c = 0; c < 2; ++c) {
          const auto& pc = implicit_builder_->obstacle_piece(t.obstacles[c]);
          t.v_spans.push_back({pc.u0, pc.u1});
        }
      sys = implicit_builder_->build(t);
    } else if (k.band >= 0) {
      BandTuple bt;
      bt.robot_piece = k.rp1;
      bt.obstacle = {k.ok1, k.op1};
      bt.robot_piece_2 = k.rp2 != k.rp1 ? k.rp2 : -1;
      bt.obstacle_piece_2 = k.op2 != k.op1 ? k.op2 : -1;
      s.su = k.rp2 != k.rp1;
      s.sv = k.op2 != k.op1;
      s.ku = Interval(builder_->robot_piece(k.rp1).u1);
      const auto& o1 = builder_->obstacle_piece({k.ok1, k.op1});
      s.kv = Interval(k.op2 == k.op1 + 1 ? o1.u1 : o1.u0);
      bt.chart = k.chart;
      bt.blow_up = k.band;
      const auto& rp = builder_->robot_piece(k.rp1);
      bt.width = rp.u1 - rp.u0;
      bt.ratio = Rational(k.ratio);
      sys = build_band_system(*builder_, bt);
    } else {
      sys = builder_->build_rigid({{k.rp1, {k.ok1, k.op1}}, {k.rp2, {k.ok2, k.op2}}}, k.chart);
    }
    for (const auto& e : sys.equations) s.f.push_back(e.cast<Interval>());
    for (std::size_t i = 0; i < 4; ++i)
      for (int j = 0; j < 5; ++j)
        s.jac[i][static_cast<std::size_t>(j)] =
            s.f[i].depends_on(j) ? s.f[i].derivative(j) : IPoly::constant(Interval(0.0));
    for (int j = 0; j < 4; ++j) s.span[static_cast<std::size_t>(j)] = {sys.box[static_cast<std::size_t>(j)].first.to_double(),
                                                                      sys.box[static_cast<std::size_t>(j)].second.to_double()};
    auto pieces = [](const RationalBezierPiece& p, std::array<IPoly, 3>& v, std::array<IPoly, 2>& t) {
      const auto h = p.to_bernstein<Rational>(0);
      auto d = [](const BernsteinPoly<Rational>& q) {
        return q.axes().empty() ? BernsteinPoly<Rational>::constant(Rational(0)) : q.derivative(0);
      };
      for (std::size_t i = 0; i < 3; ++i) v[i] = h[i].cast<Interval>();
      for (std::size_t i = 0; i < 2; ++i) t[i] = (d(h[i]) * h[2] - h[i] * d(h[2])).cast<Interval>();
    };
    if (!implicit()) pieces(builder_->robot_piece(k.rp1), s.r, s.rt);
    pieces(obstacle_piece({k.ok1, k.op1}), s.o, s.ot);
    return systems_.emplace(k, std::move(s)).first->second;
  }

  /// The tube coordinate: a coordinate on whose face an end sample lies (so that the tube ends
  /// exactly there), else the one that changes most relative to its span.
  static int coordinate(const SegSystem& sys, const Located& l) {
    for (const auto* z : {&l.zb, &l.za})
      for (int j = 0; j < 4; ++j) {
        const auto& sp = sys.span[static_cast<std::size_t>(j)];
        const double t = (*z)[static_cast<std::size_t>(j)];
        if ((t == sp[0] || t == sp[1]) && l.za[static_cast<std::size_t>(j)] != l.zb[static_cast<std::size_t>(j)]) return j;
      }
    int best = 4;
    double bw = std::abs(l.zb[4] - l.za[4]) / 2;
    for (int j = 0; j < 4; ++j) {
      const auto& sp = sys.span[static_cast<std::size_t>(j)];
      const double w = std::abs(l.zb[static_cast<std::size_t>(j)] - l.za[static_cast<std::size_t>(j)]) / (sp[1] - sp[0]);
      if (w > bw) best = j, bw = w;
    }
    return best;
  }

  /// The parametric Krawczyk tube over [lo, hi] in coordinate k, the other coordinates starting
  /// from `start` (or the hull of the interpolated samples).
  std::optional<Tube> tube(const SegSystem& sys, const Located& l, int k, double lo, double hi,
                           const std::optional<Z>& start, std::string* why) const {
    Tube t;
    t.k = k;
    t.lo = std::min(lo, hi), t.hi = std::max(lo, hi);
    if (!(t.lo < t.hi)) {
      *why = "a segment of zero length in its tube coordinate";
      return std::nullopt;
    }
    t.pm = 0.5 * (t.lo + t.hi);
    const auto ks = static_cast<std::size_t>(k);
    const double dk = l.zb[ks] - l.za[ks];
    auto interp = [&](double p) {
      std::array<double, 5> z{};
      const double f = dk == 0 ? 0.5 : (p - l.za[ks]) / dk;
      for (std::size_t j = 0; j < 5; ++j) z[j] = l.za[j] + f * (l.zb[j] - l.za[j]);
      z[ks] = p;
      return z;
    };
    const auto zlo = interp(t.lo), zhi = interp(t.hi), zmid = interp(t.pm);
    Z w;
    double big = 0;
    for (std::size_t j = 0; j < 5; ++j) big = std::max(big, std::abs(zhi[j] - zlo[j]));
    for (std::size_t j = 0; j < 5; ++j) {
      if (start) {
        w[j] = (*start)[j];
      } else {
        const double a = std::min(zlo[j], zhi[j]), b = std::max(zlo[j], zhi[j]);
        const double r = 0.5 * (b - a) + 0.1 * big + 1e-13 * (1 + std::abs(a));
        w[j] = Interval(a - r, b + r);
      }
    }
    const Interval P(t.lo, t.hi);
    w[ks] = P;
    // Y: inverse of the Jacobian in the other coordinates at the middle.
    std::array<std::size_t, 4> o{};
    for (std::size_t j = 0, c = 0; j < 5; ++j)
      if (j != ks) o[c++] = j;
    Z xm;
    for (std::size_t j = 0; j < 5; ++j) xm[j] = Interval(zmid[j]);
    Eigen::Matrix4d jm;
    for (std::size_t i = 0; i < 4; ++i)
      for (std::size_t c = 0; c < 4; ++c) jm(static_cast<int>(i), static_cast<int>(c)) = eval(sys.jac[i][o[c]], xm).mid();
    const Eigen::Matrix4d ym = jm.inverse();
    if (!ym.allFinite()) {
      *why = "singular Jacobian on the segment";
      return std::nullopt;
    }
    t.y = ym;
    // The Jacobian is enclosed once over the starting box and kept while the iterates stay in it
    // (an enclosure over a superset is still valid), recomputed only when the box grows.
    bool ok = false;
    Z jbox = w;
    Jac jw = jacobian(sys, w);
    for (int it = 0; it < 6 && !ok; ++it) {
      Z kz;
      bool in = true;
      for (std::size_t j = 0; j < 5; ++j) in = in && jbox[j].lower() <= w[j].lower() && w[j].upper() <= jbox[j].upper();
      if (!in) {
        jw = jacobian(sys, w);
        jbox = w;
      }
      ok = krawczyk_step(sys, t, P, w, jw, kz);
      if (ok) {
        t.zbig = w;
        t.jbig = jw;  // encloses the Jacobian over jbox, which contains w
        w = kz;
        break;
      }
      // Epsilon inflation of the hull.
      for (std::size_t c = 0; c < 4; ++c) {
        const Interval& kk = kz[o[c]];
        if (!kk.is_valid()) {
          *why = "the Krawczyk operator is not finite on the segment";
          return std::nullopt;
        }
        const Interval h = hull(w[o[c]], kk);
        w[o[c]] = widen(h, 0.1 * h.width() + 1e-15 * (1 + std::abs(h.mid())));
      }
    }
    if (!ok) {
      *why = "no Krawczyk tube (the curve is not proved a graph over its tube coordinate there)";
      return std::nullopt;
    }
    // The tube may reach a little past the pieces' spans: there the equations are the pieces'
    // polynomial extensions. The true arc between the two samples (one solver arc, in the
    // tuple's box) is a solution of the same polynomials, so it is the tube's unique curve.
    t.z = w;
    // The point at pm: Krawczyk on the degenerate parameter.
    const auto km = point_enclosure(sys, t, t.pm, w);
    if (!km) {
      *why = "the middle point is not enclosed";
      return std::nullopt;
    }
    t.zm = *km;
    // dz/dp: with A = I - Y Jw and b = -Y Jp over the tube, |dz'| <= |b| / (1 - |A|) and
    // dz' in b + A [-beta, beta] (from dz' = -Jw^-1 Jp = b + A dz').
    std::array<Interval, 4> bv;
    std::array<std::array<Interval, 4>, 4> am;
    double na = 0, nb = 0;
    const auto jt = jacobian(sys, w);
    for (std::size_t r = 0; r < 4; ++r) {
      Interval b(0.0);
      for (std::size_t i = 0; i < 4; ++i) b = b - Interval(ym(static_cast<int>(r), static_cast<int>(i))) * jt[i][ks];
      bv[r] = b;
      Interval row(0.0);
      for (std::size_t c = 0; c < 4; ++c) {
        Interval m = Interval(r == c ? 1.0 : 0.0);
        for (std::size_t i = 0; i < 4; ++i) m = m - Interval(ym(static_cast<int>(r), static_cast<int>(i))) * jt[i][o[c]];
        am[r][c] = m;
        row = row + abs(m);
      }
      na = std::max(na, row.upper());
      nb = std::max(nb, abs(b).upper());
    }
    if (!(na < 1)) {
      *why = "the tangent of the curve is not enclosed on the segment";
      return std::nullopt;
    }
    const double beta = (Interval(nb) / (Interval(1.0) - Interval(na))).upper();
    t.dz[ks] = Interval(1.0);
    for (std::size_t r = 0; r < 4; ++r) {
      Interval d = bv[r];
      for (std::size_t c = 0; c < 4; ++c) d = d + am[r][c] * Interval(-beta, beta);
      t.dz[o[r]] = d;
    }
    return t;
  }

  using Jac = std::array<std::array<Interval, 5>, 4>;

  /// The Jacobian of the four equations enclosed over a box.
  static Jac jacobian(const SegSystem& sys, const Z& box) {
    Jac j;
    for (std::size_t i = 0; i < 4; ++i)
      for (std::size_t c = 0; c < 5; ++c) j[i][c] = range_box(sys.jac[i][c], box);
    return j;
  }

  /// The parametric Krawczyk operator on (p, box), the centre wc = mid(box) (in the four other
  /// coordinates) and pm = mid(p), jb enclosing the Jacobian over (a superset of) p x box:
  ///   K = wc - Y F(pm, wc) - (Y Jp) (p - pm) + (I - Y Jw) (box - wc),
  /// since F(p, wc) lies in F(pm, wc) + Jp (p - pm) (mean value theorem). True when K lies
  /// strictly inside box in the four coordinates (then the curve has exactly one point in box at
  /// every parameter of p, and it lies in K). The Jp term keeps K as thin as the curve's motion.
  static bool krawczyk_step(const SegSystem& sys, const Tube& t, const Interval& p, const Z& box, const Jac& jb, Z& out) {
    const auto ks = static_cast<std::size_t>(t.k);
    std::array<std::size_t, 4> o{};
    for (std::size_t j = 0, c = 0; j < 5; ++j)
      if (j != ks) o[c++] = j;
    const double pm = p.mid();
    Z xc;
    for (std::size_t j = 0; j < 5; ++j) xc[j] = Interval(box[j].mid());
    xc[ks] = Interval(pm);
    std::array<Interval, 4> fc;
    for (std::size_t i = 0; i < 4; ++i) fc[i] = eval(sys.f[i], xc);
    const Interval dp = p - Interval(pm);
    out = box;
    out[ks] = p;
    for (std::size_t r = 0; r < 4; ++r) {
      Interval acc = xc[o[r]];
      Interval yjp(0.0);
      for (std::size_t i = 0; i < 4; ++i) {
        const Interval yri(t.y(static_cast<int>(r), static_cast<int>(i)));
        acc = acc - yri * fc[i];
        yjp = yjp + yri * jb[i][ks];
      }
      acc = acc - yjp * dp;
      for (std::size_t c = 0; c < 4; ++c) {
        Interval m = Interval(r == c ? 1.0 : 0.0);
        for (std::size_t i = 0; i < 4; ++i) m = m - Interval(t.y(static_cast<int>(r), static_cast<int>(i))) * jb[i][o[c]];
        acc = acc + m * (box[o[c]] - xc[o[c]]);
      }
      out[o[r]] = acc;
    }
    for (std::size_t c = 0; c < 4; ++c)
      if (!out[o[c]].is_valid() || !strictly_inside(out[o[c]], box[o[c]])) return false;
    return true;
  }

  /// The curve point at parameter p (inside the tube's range) enclosed: Krawczyk steps from the
  /// tube box while they contract, with the tube's Jacobian enclosure (valid on every sub-box).
  static std::optional<Z> point_enclosure(const SegSystem& sys, const Tube& t, double p, const Z& box) {
    Z cur = box, next;
    if (!krawczyk_step(sys, t, Interval(p), cur, t.jbig, next)) return std::nullopt;
    for (int it = 0; it < 30; ++it) {
      cur = next;
      if (!krawczyk_step(sys, t, Interval(p), cur, t.jbig, next)) break;
      double shrink = 0, width = 0;
      for (std::size_t j = 0; j < 5; ++j) shrink += next[j].width(), width += cur[j].width();
      if (!(shrink < 0.9 * width)) {
        cur = next;
        break;
      }
    }
    return cur;
  }

  /// (x, y, cos, sin) at z and, with dz, their derivatives along the tube.
  static void config(const SegSystem& sys, const Z& z, const Z* dz, std::array<Interval, 4>& q, std::array<Interval, 4>* dq) {
    const Interval s = z[4];
    const Interval w = Interval(1.0) + square(s);
    const double sg = sys.chart == 0 ? 1.0 : -1.0;
    const Interval c = Interval(sg) * (Interval(1.0) - square(s)) / w, sn = Interval(sg) * Interval(2.0) * s / w;
    // The robot point of contact 1 (S(u1), or X1 Y1) and the obstacle parameter v1.
    const std::size_t vi = sys.implicit ? 0 : 1;
    // u1 and v1 (across a knot: from tau or sigma, the step and the ratio).
    const Interval zu = sys.su ? sys.ku - z[0] * z[2] : z[0];
    const Interval zv = sys.sv ? sys.kv - z[1] * (z[3] * z[2]) : z[vi];
    const Interval ox = range1(sys.o[0], zv), oy = range1(sys.o[1], zv), ow = range1(sys.o[2], zv);
    Interval sx = z[1], sy = z[2], rw(1.0);
    if (!sys.implicit) {
      rw = range1(sys.r[2], zu);
      sx = range1(sys.r[0], zu) / rw, sy = range1(sys.r[1], zu) / rw;
    }
    q[0] = ox / ow - (c * sx - sn * sy);
    q[1] = oy / ow - (sn * sx + c * sy);
    q[2] = c;
    q[3] = sn;
    if (!dz) return;
    const Interval w2 = square(w);
    const Interval dc = Interval(sg) * Interval(-4.0) * s / w2, dsn = Interval(sg) * Interval(2.0) * (Interval(1.0) - square(s)) / w2;
    const Interval ow2 = square(ow);
    const Interval dxp = range1(sys.ot[0], zv) / ow2, dyp = range1(sys.ot[1], zv) / ow2;
    const Z& d = *dz;
    const Interval dv = sys.sv ? -(d[1] * z[3] * z[2] + z[1] * d[3] * z[2] + z[1] * z[3] * d[2]) : d[vi], ds = d[4];
    // The rotated robot point's derivative along the tube: R S'(u1) du1, or R (dX1, dY1).
    Interval mx, my;
    if (sys.implicit) {
      const Interval dX = (*dz)[1], dY = (*dz)[2];
      mx = c * dX - sn * dY, my = sn * dX + c * dY;
    } else {
      const Interval rw2 = square(rw), du = sys.su ? -(d[0] * z[2] + z[0] * d[2]) : d[0];
      const Interval sxp = range1(sys.rt[0], zu) / rw2, syp = range1(sys.rt[1], zu) / rw2;
      mx = (c * sxp - sn * syp) * du, my = (sn * sxp + c * syp) * du;
    }
    (*dq)[0] = dxp * dv - mx - (dc * sx - dsn * sy) * ds;
    (*dq)[1] = dyp * dv - my - (dsn * sx + dc * sy) * ds;
    (*dq)[2] = dc * ds;
    (*dq)[3] = dsn * ds;
  }

  /// The linear model of the tube's configurations (swept_placement.hpp), p = lo .. hi.
  static std::optional<SweptConfiguration> model(const SegSystem& sys, const Tube& t) {
    std::array<Interval, 4> qm, qz, g;
    config(sys, t.zm, nullptr, qm, nullptr);
    config(sys, t.z, &t.dz, qz, &g);
    const Interval a = Interval(t.pm) - Interval(t.lo), len = Interval(t.hi) - Interval(t.lo);
    const double hmax = std::max(a.upper(), (len - a).upper());
    SweptConfiguration m;
    std::array<std::array<Interval, 2>*, 4> out{&m.x, &m.y, &m.c, &m.s};
    for (std::size_t i = 0; i < 4; ++i) {
      if (!qm[i].is_valid() || !g[i].is_valid()) return std::nullopt;
      const double gm = g[i].mid();
      const double rho = std::max((Interval(gm) - Interval(g[i].lower())).upper(), (Interval(g[i].upper()) - Interval(gm)).upper());
      const Interval rem = Interval(-1.0, 1.0) * Interval(rho) * Interval(hmax);
      const Interval e0 = qm[i] - a * Interval(gm) + rem;
      (*out[i])[0] = e0;
      (*out[i])[1] = e0 + len * Interval(gm);
    }
    return m;
  }

  /// Speed |C'| and signed curvature of a piece at t (doubles; for sizing neighbourhoods only).
  struct Local {
    double speed = 0, kappa = 0;
  };
  static Local local(const RationalBezierPiece& piece, double t) {
    const auto h = piece.to_bernstein<double>(0);
    std::array<double, 3> v{}, d1{}, d2{};
    for (std::size_t i = 0; i < 3; ++i) {
      if (h[i].axes().empty()) {
        v[i] = h[i].coefficients().front();
        continue;
      }
      v[i] = h[i].evaluate({t});
      const auto di = h[i].derivative(0);
      d1[i] = di.axes().empty() ? di.coefficients().front() : di.evaluate({t});
      const auto dd = di.axes().empty() ? di : di.derivative(0);
      d2[i] = di.axes().empty() ? 0.0 : (dd.axes().empty() ? dd.coefficients().front() : dd.evaluate({t}));
    }
    const double ax = d1[0] * v[2] - v[0] * d1[2], ay = d1[1] * v[2] - v[1] * d1[2];
    const double bx = d2[0] * v[2] - v[0] * d2[2], by = d2[1] * v[2] - v[1] * d2[2];
    const double a = std::hypot(ax, ay);
    Local l;
    l.speed = std::max(a / (v[2] * v[2]), 1e-300);
    l.kappa = a > 0 ? (ax * by - ay * bx) * v[2] * v[2] / (a * a * a) : 0.0;
    return l;
  }

  /// Neighbourhoods of the segment's contacts (and the third of a 3-contact end): the tube's
  /// parameter ranges widened by a spatial radius d = factor * max(sqrt(2 R / kappa), motion / 10),
  /// with R the model's spatial blur, kappa the relative curvature kappa_robot + kappa_obstacle
  /// at the contacts (outside a neighbourhood the curves separate by about kappa d^2 / 2, which
  /// must exceed the blur) and `motion` the contacts' largest spatial motion over the segment
  /// (the exclusion follows the moving contact in boxes of about d: not too many of them).
  std::vector<SweptNeighbourhood> neighbourhoods(const Located& l, const Tube& t, const SweptConfiguration& m,
                                                 double factor, const GraphContact* third) const {
    std::vector<SweptNeighbourhood> out;
    double motion = 0, kappa = INFINITY;
    std::array<Local, 2> lr{}, lo{};
    for (int c = 0; c < 2; ++c) {
      const auto cs = static_cast<std::size_t>(c);
      const Key& key = l.key;
      const auto& rp = builder_->robot_piece(c == 0 ? key.rp1 : key.rp2);
      const auto& op = builder_->obstacle_piece(c == 0 ? ObstaclePieceRef{key.ok1, key.op1} : ObstaclePieceRef{key.ok2, key.op2});
      const Interval& U = t.z[2 * cs];
      const Interval& V = t.z[2 * cs + 1];
      lr[cs] = local(rp, U.mid());
      lo[cs] = local(op, V.mid());
      motion = std::max({motion, lr[cs].speed * U.width(), lo[cs].speed * V.width()});
      kappa = std::min(kappa, lr[cs].kappa + lo[cs].kappa);
    }
    const double d = factor * std::max(0.1 * motion, kappa > 0 ? std::sqrt(2 * blur(m) / kappa) : 0.0);
    for (std::size_t c = 0; c < 2; ++c) {
      const Interval& U = t.z[2 * c];
      const Interval& V = t.z[2 * c + 1];
      const double du = d / lr[c].speed, dv = d / lo[c].speed;
      out.push_back({c == 0 ? l.key.ok1 : l.key.ok2, U.lower() - du, U.upper() + du, V.lower() - dv, V.upper() + dv});
    }
    if (third) {
      const GraphContact& c3 = *third;
      const int rp = piece_in(robot_spans_, c3.u);
      const int op = piece_in(obstacle_spans_[static_cast<std::size_t>(c3.obstacle)], c3.v);
      if (rp >= 0 && op >= 0) {
        const double du = d / local(builder_->robot_piece(rp), c3.u).speed;
        const double dv = d / local(builder_->obstacle_piece({c3.obstacle, op}), c3.v).speed;
        out.push_back({c3.obstacle, c3.u - du, c3.u + du, c3.v - dv, c3.v + dv});
      }
    }
    return out;
  }

  /// Clips the two contact neighbourhoods nbs[0], nbs[1] to their contacts' pieces (the key's,
  /// in the window of the tube's contact ranges), each where the tube's range lies strictly
  /// inside the piece; true when a range changed. Any neighbourhood that holds the tube's
  /// contacts is sound; this one keeps the contact's own piece's curvature.
  bool clip_to_pieces(const Located& l, const Tube& t, std::vector<SweptNeighbourhood>& nbs) const {
    bool changed = false;
    auto clip = [&](double& lo, double& hi, const Interval& z, std::array<double, 2> sp, bool periodic, double period) {
      if (periodic) {
        const double m = std::floor((z.mid() - sp[0]) / period);
        sp[0] += m * period, sp[1] += m * period;
      }
      if (!(sp[0] < z.lower() && z.upper() < sp[1])) return;
      const double l0 = lo, h0 = hi;
      clip_inside(lo, hi, sp[0], sp[1]);
      changed = changed || lo != l0 || hi != h0;
    };
    for (std::size_t c = 0; c < 2 && c < nbs.size(); ++c) {
      const int rp = c == 0 ? l.key.rp1 : l.key.rp2, op = c == 0 ? l.key.op1 : l.key.op2;
      const auto ok = static_cast<std::size_t>(c == 0 ? l.key.ok1 : l.key.ok2);
      clip(nbs[c].u_lo, nbs[c].u_hi, t.z[2 * c], robot_spans_[static_cast<std::size_t>(rp)], true, robot_period_);
      clip(nbs[c].v_lo, nbs[c].v_hi, t.z[2 * c + 1], obstacle_spans_[ok][static_cast<std::size_t>(op)], obstacle_closed_[ok],
           obstacle_period_[ok]);
    }
    return changed;
  }

  /// The neighbourhoods to try on a band segment (z = u1 v1 a lambda s; contact 2 at u1 + a,
  /// v1 + lambda a): the two contacts' own, sized as in neighbourhoods(), while they are apart;
  /// then one pair neighbourhood holding both (swept_placement.hpp, 2'), widened by
  /// d = factor max(motion / 10, (8 R)^(1/4)): past two contacts of a height of about
  /// h (x - x1)^2 (x - x2)^2 / 24 with h of order 3 (a unit circle under a line), the
  /// curves separate by more than the blur R. Each range is clipped to its piece (the pair test
  /// takes its fourth derivatives on one piece). Sizes are only a choice: any passing set is sound.
  std::vector<std::vector<SweptNeighbourhood>> band_neighbourhoods(const SegSystem& sys, const Located& l, const Tube& t,
                                                                   const SweptConfiguration& m, double factor) const {
    const auto bc = band_contacts(sys, t.z);
    const std::array<Interval, 2> U{bc[0], bc[2]}, V{bc[1], bc[3]};
    const std::array<int, 2> rpc{l.key.rp1, l.key.rp2}, opc{l.key.op1, l.key.op2};
    double motion = 0, kappa = INFINITY;
    std::array<Local, 2> lr{}, lo{};
    for (std::size_t c = 0; c < 2; ++c) {
      if (!U[c].is_valid() || !V[c].is_valid()) return {};
      lr[c] = local(builder_->robot_piece(rpc[c]), U[c].mid());
      lo[c] = local(builder_->obstacle_piece({l.key.ok1, opc[c]}), V[c].mid());
      motion = std::max({motion, lr[c].speed * U[c].width(), lo[c].speed * V[c].width()});
      kappa = std::min(kappa, lr[c].kappa + lo[c].kappa);
    }
    const double blur_r = blur(m);
    // The contacts' pieces, as one span (two adjacent pieces when the contacts straddle a knot).
    const auto& r1 = robot_spans_[static_cast<std::size_t>(l.key.rp1)];
    const auto& r2 = robot_spans_[static_cast<std::size_t>(l.key.rp2)];
    const auto& o1 = obstacle_spans_[static_cast<std::size_t>(l.key.ok1)][static_cast<std::size_t>(l.key.op1)];
    const auto& o2 = obstacle_spans_[static_cast<std::size_t>(l.key.ok1)][static_cast<std::size_t>(l.key.op2)];
    const std::array<double, 2> rs{std::min(r1[0], r2[0]), std::max(r1[1], r2[1])}, os{std::min(o1[0], o2[0]), std::max(o1[1], o2[1])};
    auto clip = [](double& a, double& b, const std::array<double, 2>& sp) { return clip_inside(a, b, sp[0], sp[1]); };
    std::vector<std::vector<SweptNeighbourhood>> out;
    const double d = factor * std::max(0.1 * motion, kappa > 0 ? std::sqrt(2 * blur_r / kappa) : 0.0);
    std::vector<SweptNeighbourhood> apart;
    for (std::size_t c = 0; c < 2; ++c) {
      const double du = d / lr[c].speed, dv = d / lo[c].speed;
      apart.push_back({l.key.ok1, U[c].lower() - du, U[c].upper() + du, V[c].lower() - dv, V[c].upper() + dv});
    }
    // (Overlapping ones could not pass: item 5 would then exclude the other contact.)
    if (kappa > 0 && apart[0].u_hi < apart[1].u_lo) out.push_back(std::move(apart));
    const double dp = factor * std::max(0.1 * motion, std::pow(8 * blur_r, 0.25));
    SweptNeighbourhood pair{l.key.ok1, std::min(U[0].lower(), U[1].lower()) - dp / std::min(lr[0].speed, lr[1].speed),
                            std::max(U[0].upper(), U[1].upper()) + dp / std::min(lr[0].speed, lr[1].speed),
                            std::min(V[0].lower(), V[1].lower()) - dp / std::min(lo[0].speed, lo[1].speed),
                            std::max(V[0].upper(), V[1].upper()) + dp / std::min(lo[0].speed, lo[1].speed), true};
    // Straddling contacts: tau (sigma) is the knot's place between them in the robot's (the
    // obstacle's) parameter, for every configuration of the tube.
    if (sys.su) pair.robot_knot_lo = t.z[0].lower(), pair.robot_knot_hi = t.z[0].upper();
    if (sys.sv) pair.obstacle_knot_lo = t.z[1].lower(), pair.obstacle_knot_hi = t.z[1].upper();
    SweptNeighbourhood wide = pair;
    if (clip(pair.u_lo, pair.u_hi, rs) && clip(pair.v_lo, pair.v_hi, os)) out.push_back({pair});
    // Contacts on one piece next to its end (or a closed curve's seam): the range may also reach
    // into the neighbouring piece, across one knot (the pair test allows one knot per range).
    const auto& ospans = obstacle_spans_[static_cast<std::size_t>(l.key.ok1)];
    const bool ou = !sys.su && across_one_knot(wide.u_lo, wide.u_hi, hull(U[0], U[1]), l.key.rp1, robot_spans_, true, robot_period_);
    const bool ov = !sys.sv && across_one_knot(wide.v_lo, wide.v_hi, hull(V[0], V[1]), l.key.op1, ospans,
                                               obstacle_closed_[static_cast<std::size_t>(l.key.ok1)],
                                               obstacle_period_[static_cast<std::size_t>(l.key.ok1)]);
    if ((ou || ov) && (ou || clip(wide.u_lo, wide.u_hi, rs)) && (ov || clip(wide.v_lo, wide.v_hi, os))) out.push_back({wide});
    return out;
  }

  /// A pair range [lo, hi] about contacts c on piece k of `spans`, clipped to piece k and one
  /// neighbouring piece: the side where the contacts are nearer the piece's end when the range
  /// passes both (for a closed curve the neighbours wrap by the period; an open curve's ends
  /// have none). False (nothing changed) when the range stays in piece k or there is no such
  /// neighbour.
  static bool across_one_knot(double& lo, double& hi, const Interval& c, int k, const std::vector<std::array<double, 2>>& spans,
                              bool periodic, double period) {
    const auto ks = static_cast<std::size_t>(k);
    const double s0 = spans[ks][0], s1 = spans[ks][1];
    const bool low = lo < s0, high = hi > s1;
    if (!low && !high) return false;
    const bool left = low && (!high || c.lower() - s0 < s1 - c.upper());
    const int n = static_cast<int>(spans.size());
    const int j = left ? k - 1 : k + 1;
    if (!periodic && (j < 0 || j >= n)) return false;
    const double shift = j < 0 ? -period : j >= n ? period : 0.0;
    const auto& nb = spans[static_cast<std::size_t>((j + n) % n)];
    return left ? clip_inside(lo, hi, nb[0] + shift, s1) : clip_inside(lo, hi, s0, nb[1] + shift);
  }

  /// Clips [lo, hi] to the doubles next to s0 and s1, inwards (Rational(double) of a clipped
  /// bound is then strictly inside the exact span that s0, s1 round); true when not empty.
  static bool clip_inside(double& lo, double& hi, double s0, double s1) {
    lo = std::max(lo, std::nextafter(s0, INFINITY));
    hi = std::min(hi, std::nextafter(s1, -INFINITY));
    return lo < hi;
  }

  /// The model's spatial blur: how far a robot point moves over the set beyond its linear motion.
  double blur(const SweptConfiguration& m) const {
    double b = 0;
    for (std::size_t e = 0; e < 2; ++e)
      b = std::max(b, 0.5 * (m.x[e].width() + m.y[e].width()) + 0.5 * (m.c[e].width() + m.s[e].width()) * robot_radius_);
    return std::max(b, 1e-13 * (1 + robot_radius_));
  }

  /// The neighbourhoods of an implicit robot's segment (as above; the robot's curvature at the
  /// contacts' robot points, its spatial motion read off X1 Y1): the tube's v ranges widened,
  /// each with its contact piece (the key's), which holds the tube's contacts on the true curve.
  std::vector<SweptImplicitNeighbourhood> implicit_neighbourhoods(const SegSystem& sys, const Located& l, const Tube& t,
                                                                  const SweptConfiguration& m, double factor,
                                                                  const GraphContact* third) const {
    const ImplicitRobotSlice& robot = implicit_builder_->robot();
    // The configuration at the tube's middle (doubles: sizing only) and the contacts' robot points.
    std::array<Interval, 4> qm;
    config(sys, t.zm, nullptr, qm, nullptr);
    RigidConfiguration rq;
    rq.x = qm[0].mid(), rq.y = qm[1].mid(), rq.theta = std::atan2(qm[3].mid(), qm[2].mid());
    double motion = std::max(t.z[1].width(), t.z[2].width()), kappa = INFINITY;
    std::array<Local, 2> lo{};
    for (int c = 0; c < 2; ++c) {
      const auto cs = static_cast<std::size_t>(c);
      const ObstaclePieceRef ref = c == 0 ? ObstaclePieceRef{l.key.ok1, l.key.op1} : ObstaclePieceRef{l.key.ok2, l.key.op2};
      const Interval& V = t.z[static_cast<std::size_t>(v_index(c))];
      lo[cs] = local(obstacle_piece(ref), V.mid());
      const Vec2 w = implicit_builder_->obstacles()[static_cast<std::size_t>(ref.curve)].evaluate(V.mid());
      const auto p = c == 0 ? std::array<double, 2>{t.zm[1].mid(), t.zm[2].mid()} : ImplicitContactBuilder::robot_point(rq, {w[0], w[1]});
      motion = std::max(motion, lo[cs].speed * V.width());
      kappa = std::min(kappa, robot.curvature(p[0], p[1]) + lo[cs].kappa);
    }
    const double d = factor * std::max(0.1 * motion, kappa > 0 ? std::sqrt(2 * blur(m) / kappa) : 0.0);
    std::vector<SweptImplicitNeighbourhood> out;
    for (int c = 0; c < 2; ++c) {
      const Interval& V = t.z[static_cast<std::size_t>(v_index(c))];
      const double dv = d / lo[static_cast<std::size_t>(c)].speed;
      out.push_back({c == 0 ? l.key.ok1 : l.key.ok2, c == 0 ? l.key.op1 : l.key.op2, V.lower() - dv, V.upper() + dv});
    }
    if (third) {  // the third contact of a 3-contact end, sized alike around its obstacle point
      const GraphContact& c3 = *third;
      const int op = piece_in(obstacle_spans_[static_cast<std::size_t>(c3.obstacle)], c3.v);
      if (op >= 0) {
        const double dv = d / local(obstacle_piece({c3.obstacle, op}), c3.v).speed;
        out.push_back({c3.obstacle, op, c3.v - dv, c3.v + dv});
      }
    }
    return out;
  }

  /// The third neighbourhood (last) meets another on the same obstacle (a closed curve's ranges
  /// compared a period apart too).
  bool implicit_overlap(const std::vector<SweptImplicitNeighbourhood>& n) const {
    const auto& b = n.back();
    const auto ok = static_cast<std::size_t>(b.obstacle);
    for (std::size_t i = 0; i + 1 < n.size(); ++i) {
      const auto& a = n[i];
      if (a.obstacle != b.obstacle) continue;
      for (int m = -1; m <= 1; ++m) {
        if (m != 0 && !obstacle_closed_[ok]) continue;
        const double sh = m * obstacle_period_[ok];
        if (a.v_lo <= b.v_hi + sh && b.v_lo + sh <= a.v_hi) return true;
      }
    }
    return false;
  }

  /// The pieces of a curve meeting [lo, hi] (shifted by whole periods for a closed curve), with
  /// the sub-range in each piece's own parameters.
  static std::vector<std::pair<int, std::array<double, 2>>> pieces_in(const std::vector<std::array<double, 2>>& spans,
                                                                     bool periodic, double period, double lo, double hi) {
    std::vector<std::pair<int, std::array<double, 2>>> out;
    for (int m = -1; m <= 1; ++m) {
      if (m != 0 && !periodic) continue;
      for (std::size_t i = 0; i < spans.size(); ++i) {
        const double a = std::max(lo + m * period, spans[i][0]), b = std::min(hi + m * period, spans[i][1]);
        if (a < b) out.push_back({static_cast<int>(i), {a, b}});
      }
    }
    return out;
  }

  /// One piece tuple of a 3-contact search near an edge's end: the system's box clipped to `box`
  /// (every unknown but s, index s_index, also to its piece), then a complete zero-dimensional
  /// solve whose roots, each proved unique, are added to `roots` (wrap: periodic parameters into
  /// their domains; a root found again on a face shared by two pieces is merged). An empty box adds
  /// nothing. False (with why) when the solve stops at its budget or a root is not proved unique.
  template <class Wrap>
  static bool add_three_contact_roots(PolySystem<Rational>& sys, const std::vector<Interval>& box, std::size_t s_index,
                                      const Wrap& wrap, std::vector<std::vector<double>>& roots, std::string* why) {
    for (std::size_t j = 0; j < box.size(); ++j) {
      Rational lo(box[j].lower()), hi(box[j].upper());
      if (j != s_index) lo = std::max(lo, sys.box[j].first), hi = std::min(hi, sys.box[j].second);
      if (!(lo < hi)) return true;
      sys.box[j] = {lo, hi};
    }
    restrict_to_own_box(sys);
    sys.exact_equations.reset();
    SolverOptions so;
    so.max_boxes = 3000;
    const SolveResult r = solve_zero_dim(sys.cast<Interval>(), so);
    if (r.status != SolveStatus::Complete) {
      *why = "the 3-contact search near the end hit its budget";
      return false;
    }
    for (const auto& rb : r.roots) {
      if (rb.status != RootStatus::CertifiedUnique) {
        *why = "a 3-contact root box near the end is not proved unique (" + rb.reason + ")";
        return false;
      }
      std::vector<double> x = rb.value;
      wrap(x);
      bool dup = false;
      for (const auto& y : roots) {
        bool same = true;
        for (std::size_t j = 0; j < x.size(); ++j) same = same && std::abs(x[j] - y[j]) <= 1e-9 * (1 + std::abs(y[j]));
        dup = dup || same;
      }
      if (!dup) roots.push_back(std::move(x));
    }
    return true;
  }

  /// The 3-contact system (7 x 7) has exactly one root, proved unique, in the tube times the
  /// third neighbourhood n3 (every robot piece and obstacle piece n3 meets; an open obstacle's
  /// range is clipped to its curve), and it is the vertex's (third contact c3).
  bool one_three_contact_root(const Located& l, const Tube& t, const SweptNeighbourhood& n3, const GraphContact& c3,
                              std::string* why) const {
    // Outward-rounded (slightly enlarged) double bounds of the neighbourhood: the pieces it meets.
    const auto ok = static_cast<std::size_t>(c3.obstacle);
    const auto rps = pieces_in(robot_spans_, true, robot_period_, n3.u_lo, n3.u_hi);
    const auto ops = pieces_in(obstacle_spans_[ok], obstacle_closed_[ok], obstacle_period_[ok], n3.v_lo, n3.v_hi);
    std::vector<std::vector<double>> roots;
    for (const auto& [rp, ur] : rps)
      for (const auto& [op, vr] : ops) {
        PolySystem<Rational> sys;
        try {
          sys = builder_->build_rigid({{l.key.rp1, {l.key.ok1, l.key.op1}}, {l.key.rp2, {l.key.ok2, l.key.op2}}, {rp, {c3.obstacle, op}}},
                                     l.key.chart);
        } catch (const DomainError& e) {
          *why = e.what();
          return false;
        }
        // Unknowns u1 v1 u2 v2 u3 v3 s; the piece ranges of u3, v3 are exact (their spans) or
        // the neighbourhood's bounds.
        const std::array<Interval, 7> box{t.z[0], t.z[1], t.z[2], t.z[3], Interval(ur[0], ur[1]), Interval(vr[0], vr[1]), t.z[4]};
        // The true configurations have every contact inside its piece: the tube is clipped.
        auto wrap = [&](std::vector<double>& x) {
          x[4] = wrap_to(x[4], robot_lo_, robot_period_);
          if (obstacle_closed_[ok]) x[5] = wrap_to(x[5], obstacle_lo_[ok], obstacle_period_[ok]);
        };
        if (!add_three_contact_roots(sys, {box.begin(), box.end()}, 6, wrap, roots, why)) return false;
      }
    if (roots.size() != 1) {
      *why = "the 3-contact system has " + std::to_string(roots.size()) + " roots near the end, not exactly one";
      return false;
    }
    const auto& x = roots[0];
    const double u3 = wrap_to(c3.u, robot_lo_, robot_period_);
    const double v3 = obstacle_closed_[ok] ? wrap_to(c3.v, obstacle_lo_[ok], obstacle_period_[ok]) : c3.v;
    if (std::abs(x[4] - u3) > 1e-6 * robot_period_ || std::abs(x[5] - v3) > 1e-6 * (1 + std::abs(v3))) {
      *why = "the 3-contact root near the end is not the vertex's";
      return false;
    }
    return true;
  }

  /// The implicit robot's 3-contact system (6 x 6: v1 X1 Y1 v2 v3 s) has exactly one root,
  /// proved unique, in the tube times the third neighbourhood n3 (each obstacle piece it meets;
  /// an open obstacle's range is clipped to its curve), and it is the vertex's (third contact c3).
  bool one_implicit_three_contact_root(const Located& l, const Tube& t, const SweptImplicitNeighbourhood& n3,
                                       const GraphContact& c3, std::string* why) const {
    const auto ok = static_cast<std::size_t>(c3.obstacle);
    const auto ops = pieces_in(obstacle_spans_[ok], obstacle_closed_[ok], obstacle_period_[ok], n3.v_lo, n3.v_hi);
    std::vector<std::vector<double>> roots;
    for (const auto& [op, vr] : ops) {
      PolySystem<Rational> sys;
      try {
        ImplicitContactTuple tt;
        tt.obstacles = {{l.key.ok1, l.key.op1}, {l.key.ok2, l.key.op2}, {c3.obstacle, op}};
        tt.chart = l.key.chart;
        sys = implicit_builder_->build(tt);
      } catch (const DomainError& e) {
        *why = e.what();
        return false;
      }
      // The tube's v1 X1 Y1 v2 and s, and the piece's part of the third neighbourhood as v3.
      const std::array<Interval, 6> box{t.z[0], t.z[1], t.z[2], t.z[3], Interval(vr[0], vr[1]), t.z[4]};
      auto wrap = [&](std::vector<double>& x) {
        if (obstacle_closed_[ok]) x[4] = wrap_to(x[4], obstacle_lo_[ok], obstacle_period_[ok]);
      };
      if (!add_three_contact_roots(sys, {box.begin(), box.end()}, 5, wrap, roots, why)) return false;
    }
    if (roots.size() != 1) {
      *why = "the 3-contact system has " + std::to_string(roots.size()) + " roots near the end, not exactly one";
      return false;
    }
    const double v3 = obstacle_closed_[ok] ? wrap_to(c3.v, obstacle_lo_[ok], obstacle_period_[ok]) : c3.v;
    if (std::abs(roots[0][4] - v3) > 1e-6 * (1 + std::abs(v3))) {
      *why = "the 3-contact root near the end is not the vertex's";
      return false;
    }
    return true;
  }

  /// Proves the segment [lo, hi] of coordinate k (file comment); first / last: a 3-contact
  /// vertex at the segment's start / end.
  bool prove(const SegSystem& sys, const Located& l, int k, double lo, double hi, const std::optional<Z>& start,
             const GraphContact* first, const GraphContact* last, int depth, std::vector<Proved>& out, std::string* why) {
    if (first && last) {  // both ends at 3-contact vertices: one half each
      const double mid = 0.5 * (lo + hi);
      return prove(sys, l, k, lo, mid, start, first, nullptr, depth + 1, out, why) &&
             prove(sys, l, k, mid, hi, start, nullptr, last, depth + 1, out, why);
    }
    std::string tw;
    std::optional<Tube> t;
    std::optional<SweptConfiguration> m;
    {
      // Interval work only (the doubles here are approximations: centres, Y): the interval
      // operations skip the per-operation rounding-mode switch.
      Interval::UpwardRounding upward;
      t = tube(sys, l, k, lo, hi, start, &tw);
      if (t) m = model(sys, *t);
    }
    const GraphContact* three = first ? first : last;
    bool narrower = false;  // the last refusal was a neighbourhood condition that shorter segments may pass
    if (t && m && implicit()) {
      for (double factor : {2.0, 6.0}) {
        const auto nbs = implicit_neighbourhoods(sys, l, *t, *m, factor, three);
        if (three && nbs.size() != 3) {
          tw = "the third contact lies outside its curve";
          break;
        }
        if (three && implicit_overlap(nbs)) {
          tw = "the third contact's neighbourhood meets another contact's";
          break;
        }
        const SweptResult r = implicit_swept_->check(*m, nbs);
        if (r.proved) {
          if (!three || one_implicit_three_contact_root(l, *t, nbs[2], *three, &tw)) {
            out.push_back({*t, *m});
            return true;
          }
          break;
        }
        tw = r.reason;
        narrower = r.narrower_may_help;
      }
    } else if (t) {
      if (m && l.key.band >= 0) {
        for (double factor : {2.0, 6.0})
          for (const auto& nbs : band_neighbourhoods(sys, l, *t, *m, factor)) {
            const SweptResult r = swept_->check(*m, nbs);
            if (r.proved) {
              out.push_back({*t, *m});
              return true;
            }
            tw = r.reason;
            narrower = r.narrower_may_help;
          }
      } else if (m) {
        // Factors 2 and 6, then (without a third contact) the wider set clipped to the contacts'
        // own pieces: a knot next to a contact where the curvature jumps can make the curvature
        // sum negative inside a wider neighbourhood.
        for (int attempt = 0; attempt < 3; ++attempt) {
          const double factor = attempt == 0 ? 2.0 : 6.0;
          auto nbs = neighbourhoods(l, *t, *m, factor, three);
          if (attempt == 2 && (three || !clip_to_pieces(l, *t, nbs))) break;
          if (three && nbs.size() != 3) {
            tw = "the third contact lies outside its curves";
            break;
          }
          if (three && overlap(nbs)) {
            tw = "the third contact's neighbourhood meets another contact's";
            break;
          }
          const SweptResult r = swept_->check(*m, nbs);
          if (r.proved) {
            if (!three || one_three_contact_root(l, *t, nbs[2], *three, &tw)) {
              out.push_back({*t, *m});
              return true;
            }
            break;
          }
          if (attempt == 2) break;  // the unclipped sets' refusal decides the halving
          tw = r.reason;
          narrower = r.narrower_may_help;
        }
      } else {
        tw = "the configuration model is not finite";
      }
    }
    // Halving: three times for an ordinary segment, six when a neighbourhood condition failed
    // (the neighbourhoods shrink with the segment's motion: a small curvature sum kappa_robot +
    // kappa_obstacle needs short arcs), more towards a 3-contact end (until the third contact's
    // neighbourhood is apart from the others).
    if (depth < 0 || depth >= (three ? 10 : narrower ? 6 : 3)) {
      *why = tw;
      return false;
    }
    // Halve: the half away from a 3-contact end is an ordinary segment.
    const double mid = 0.5 * (lo + hi);
    const std::optional<Z> sub = t ? std::optional<Z>(t->z) : start;
    return prove(sys, l, k, lo, mid, sub, first, nullptr, depth + 1, out, why) &&
           prove(sys, l, k, mid, hi, sub, nullptr, last, depth + 1, out, why);
  }

  /// True when the end sample (a or b) lies on a face of the pieces' spans in coordinate k.
  static bool on_face(const SegSystem& sys, const Located& l, int k, bool a) {
    if (k == 4) return false;
    const auto& sp = sys.span[static_cast<std::size_t>(k)];
    const double t = (a ? l.za : l.zb)[static_cast<std::size_t>(k)];
    return t == sp[0] || t == sp[1];
  }

  /// The tubes of two consecutive segments share a point of the arc: the curve point at their
  /// joint (the first one's sample b, the second one's sample a), enclosed from one tube, lies in
  /// the box on which the other tube's Krawczyk test passed (in its chart and period shifts).
  /// Tried from the first tube, then from the second: the two tubes may follow different
  /// coordinates, and the enclosure of the joint in the other one's coordinate may reach past
  /// that tube's padded end.
  bool joint(const Located& la, const Proved& pa, const Located& lb, const Proved& pb) {
    return joint_from(la, pa, la.zb, lb, pb, lb.za) || joint_from(lb, pb, lb.za, la, pa, la.zb);
  }

  /// One direction of joint(): the curve point of tube f at the joint sample zf (in f's window)
  /// lies in tube t's box (the same sample is zt in t's window).
  bool joint_from(const Located& lf, const Proved& pf, const std::array<double, 5>& zf, const Located& lt, const Proved& pt,
                  const std::array<double, 5>& zt) {
    const SegSystem& sf = system(lf.key);
    // Band tubes in different piece placements use different unknowns (u1 or tau, v1 or sigma):
    // the joint point is converted through its contacts (below). A band tube and an ordinary one
    // are not compared.
    const bool placements = std::tie(lf.key.rp1, lf.key.rp2, lf.key.op1, lf.key.op2, lf.key.ok1) !=
                            std::tie(lt.key.rp1, lt.key.rp2, lt.key.op1, lt.key.op2, lt.key.ok1);
    if ((lf.key.band >= 0) != (lt.key.band >= 0) || (lf.key.band >= 0 && lf.key.band != lt.key.band)) return false;
    const double p = zf[static_cast<std::size_t>(pf.tube.k)];
    if (!(pf.tube.lo <= p && p <= pf.tube.hi)) return false;
    Interval::UpwardRounding upward;
    const auto kp = point_enclosure(sf, pf.tube, p, pf.tube.z);
    if (!kp) return false;
    Z kb = *kp;
    if (lf.key.band >= 0 && placements) {
      if (!band_joint_point(sf, system(lt.key), lf.key.ok1, zt, kb)) return false;
    } else {
      // The periods of the first four unknowns (none for an implicit robot's X1 Y1).
      const Interval* p1 = &obstacle_period_i_[static_cast<std::size_t>(lf.key.ok1)];
      const Interval* p2 = &obstacle_period_i_[static_cast<std::size_t>(lf.key.ok2)];
      const std::array<const Interval*, 4> period =
          implicit()          ? std::array<const Interval*, 4>{p1, nullptr, nullptr, p2}
          : lf.key.band >= 0 ? std::array<const Interval*, 4>{sf.su ? nullptr : &robot_period_i_, sf.sv ? nullptr : p1, nullptr,
                                                                   nullptr}  // tau, sigma, a, lambda: none
                              : std::array<const Interval*, 4>{&robot_period_i_, p1, &robot_period_i_, p2};
      for (std::size_t j = 0; j < 4; ++j) {
        if (!period[j]) continue;
        // The same sample in the other segment's window: shifted by whole (exact) periods.
        const double d = zt[j] - zf[j];
        const double m = std::round(d / period[j]->mid());
        if (m != 0) kb[j] = kb[j] + Interval(m) * *period[j];
      }
    }
    if (lf.key.chart != lt.key.chart) {  // s -> -1/s (its own inverse)
      if (kb[4].contains_zero()) return false;
      kb[4] = Interval(-1.0) / kb[4];
    }
    for (std::size_t j = 0; j < 5; ++j)
      if (!(kb[j].is_valid() && pt.tube.zbig[j].lower() <= kb[j].lower() && kb[j].upper() <= pt.tube.zbig[j].upper()))
        return false;
    return true;
  }

  /// A band joint point kb in system f's unknowns (u1 or tau, v1 or sigma, a, lambda, s),
  /// rewritten in system t's: the same contacts u1, v1 (each moved by whole periods to the window
  /// of t's sample zt of the joint), a and lambda unchanged (both systems use a = u2 - u1 and
  /// lambda = (v2 - v1) / a), tau = (ku - u1) / a, sigma = (kv - v1) / (lambda a). False when a
  /// (or lambda a) may vanish there. The conversion is exact on the point set, so the arc's
  /// point at the joint is in the result.
  bool band_joint_point(const SegSystem& sf, const SegSystem& st, int ok, const std::array<double, 5>& zt, Z& kb) const {
    const auto c = band_contacts(sf, kb);
    const Interval a = kb[2], e = kb[3] * kb[2];
    if (!a.is_valid() || a.contains_zero() || !e.is_valid() || e.contains_zero()) return false;
    const auto oks = static_cast<std::size_t>(ok);
    // Where t's sample puts u1 and v1.
    const double u1t = st.su ? st.ku.mid() - zt[0] * zt[2] : zt[0];
    const double v1t = st.sv ? st.kv.mid() - zt[1] * zt[3] * zt[2] : zt[1];
    Interval u1 = c[0], v1 = c[1];
    const double mu = std::round((u1t - u1.mid()) / robot_period_);
    if (mu != 0) u1 = u1 + Interval(mu) * robot_period_i_;
    if (obstacle_closed_[oks]) {
      const double mv = std::round((v1t - v1.mid()) / obstacle_period_[oks]);
      if (mv != 0) v1 = v1 + Interval(mv) * obstacle_period_i_[oks];
    }
    kb[0] = st.su ? (st.ku - u1) / a : u1;
    kb[1] = st.sv ? (st.kv - v1) / e : v1;
    return kb[0].is_valid() && kb[1].is_valid();
  }

  /// The contact of a 3-contact vertex that is not one of the edge's two at that end (a: the
  /// segment's first sample), or nullptr when the other two do not match.
  const GraphContact* third_contact(const GraphVertex& v, const Located& l, bool a) const {
    if (v.at.contacts.size() != 3) return nullptr;
    const auto& z = a ? l.za : l.zb;
    const std::array<int, 2> obs{l.key.ok1, l.key.ok2};
    auto same = [&](const GraphContact& c, std::size_t e) {
      const auto ok = static_cast<std::size_t>(c.obstacle);
      if (c.obstacle != obs[e]) return false;
      const auto vi = static_cast<std::size_t>(v_index(static_cast<int>(e)));
      const double dv = std::abs(near_copy(c.v, z[vi], obstacle_closed_[ok], obstacle_period_[ok]) - z[vi]);
      if (dv > 1e-7 * (1 + obstacle_period_[ok])) return false;
      if (implicit()) return true;  // no robot parameter: the obstacle point fixes the contact
      const double du = std::abs(near_copy(c.u, z[2 * e], true, robot_period_) - z[2 * e]);
      return du <= 1e-7 * robot_period_;
    };
    const GraphContact* third = nullptr;
    int matched = 0;
    std::array<bool, 2> used{false, false};
    for (const auto& c : v.at.contacts) {
      bool m = false;
      for (std::size_t e = 0; e < 2 && !m; ++e)
        if (!used[e] && same(c, e)) used[e] = m = true;
      if (m) ++matched;
      else third = &c;
    }
    return matched == 2 ? third : nullptr;
  }

  /// Proves segment sg (samples sg.i .. sg.j of an edge of n steps; ends: the edge's vertices).
  bool prove_segment(Seg& sg, std::size_t n, bool closed, const bool three[2], const GraphVertex* const ends[2],
                     std::string* why) {
    const SegSystem& sys = system(sg.loc.key);
    const int k = coordinate(sys, sg.loc);
    const auto ks = static_cast<std::size_t>(k);
    double lo = sg.loc.za[ks], hi = sg.loc.zb[ks];
    // Interior joints and 3-contact ends reach a little past their sample (so that the tubes
    // overlap by more than the width of a joint point's enclosure, and the true 3-contact root is
    // inside); other ends do not. A piece face is passed by one unit in the last place: the
    // double of an exact face may fall just short of it (a closed curve's seam, 14/5).
    const double pad = 1e-9 * std::abs(hi - lo) + 1e-11 * (1 + std::abs(lo));
    const double dir = hi >= lo ? 1.0 : -1.0;
    const bool first = sg.i == 0, last = sg.j == n;
    if (on_face(sys, sg.loc, k, true)) lo = std::nextafter(lo, -dir * INFINITY);
    else if (!first || closed || three[0]) lo -= dir * pad;
    if (on_face(sys, sg.loc, k, false)) hi = std::nextafter(hi, dir * INFINITY);
    else if (!last || closed || three[1]) hi += dir * pad;
    const GraphContact* first_three = first && three[0] && !closed ? third_contact(*ends[0], sg.loc, true) : nullptr;
    const GraphContact* last_three = last && three[1] && !closed ? third_contact(*ends[1], sg.loc, false) : nullptr;
    if ((first && three[0] && !closed && !first_three) || (last && three[1] && !closed && !last_three)) {
      *why = "the 3-contact vertex's contacts do not extend the edge's";
      return false;
    }
    sg.proved.clear();
    // A group of several sample steps is tried once (no halving): it falls back to single steps.
    return prove(sys, sg.loc, k, lo, hi, std::nullopt, first_three, last_three, sg.j > sg.i + 1 ? -1 : 0, sg.proved, why);
  }

  static bool overlap(const std::vector<SweptNeighbourhood>& n) {
    for (std::size_t i = 0; i + 1 < n.size(); ++i) {
      const auto& a = n[i];
      const auto& b = n.back();
      if (a.obstacle == b.obstacle && a.u_lo <= b.u_hi && b.u_lo <= a.u_hi && a.v_lo <= b.v_hi && b.v_lo <= a.v_hi) return true;
    }
    return false;
  }
};

}  // namespace

namespace {

/// The driver of both certify_edges: make_certifier() gives each worker thread its Certifier.
template <class MakeCertifier>
void certify_all(RigidGraph& g, const MakeCertifier& make_certifier, const RigidGraphOptions& options, double seconds) {
  const auto t0 = Clock::now();
  // Edges are proved independently, on worker threads: each has its own Certifier (its own
  // cache of segment systems); an edge's result does not depend on the thread that proves it.
  // Only the edge itself is written (its flags and reason); the vertices are read.
  std::atomic<std::size_t> next{0}, skipped{0}, done{0}, segments{0}, segments_proved{0}, edges_proved{0};
  std::mutex progress_mutex;
  std::exception_ptr failure;
  auto worker = [&]() {
    try {
      Certifier c = make_certifier();
      for (std::size_t i = next++; i < g.edges.size(); i = next++) {
        GraphEdge& e = g.edges[i];
        const std::size_t d = ++done;
        if (options.progress) {
          std::lock_guard<std::mutex> lock(progress_mutex);
          std::fprintf(stderr, "\r[edge proofs] edge %zu / %zu, segments %zu, %.1f s   ", d, g.edges.size(),
                       segments.load() + c.segments, since(t0));
        }
        if (!e.topology_certified || e.free_status != "sampled") continue;
        if (seconds > 0 && since(t0) > seconds) {
          ++skipped;
          continue;
        }
        // A band or gap edge keeps what its topology rests on (diagonal_band.cpp).
        const std::string band = is_band_edge(e) ? e.reason + "; " : std::string();
        const std::string gap = is_gap_edge(e) ? e.reason + "; " : std::string();
        std::string why;
        try {
          why = c.edge(e);
        } catch (const DomainError& err) {
          why = err.what();
        }
        if (why.empty()) {
          e.certified = true;
          e.free_status = "certified";
          // Without the "free status sampled" that no longer holds.
          auto kept = [](std::string b) {
            if (const auto at = b.find("free status sampled; "); at != std::string::npos) b.erase(at, 21);
            return b;
          };
          if (!band.empty())
            e.reason = kept(band) + "topology certified; free status proved along the whole edge (Krawczyk tubes of the band "
                                    "system and swept placement checks, one neighbourhood holding both contacts where they are close)";
          else
            e.reason = kept(gap) + "topology certified; free status proved along the whole edge (Krawczyk tubes and swept "
                                   "placement checks)";
          for (const int end : {e.from, e.to}) {
            const GraphVertexKind k = g.vertices[static_cast<std::size_t>(end)].kind;
            if (!e.closed && open_end(k) && (end == e.from || e.to != e.from))
              e.reason += std::string("; it stops at its last sample before a ") + to_string(k) +
                          " vertex: the curve beyond that sample is not analysed";
          }
          ++edges_proved;
        } else {
          e.reason = band + gap + "the free status is decided by sampling: its certification failed: " + why;
        }
      }
      segments += c.segments;
      segments_proved += c.segments_proved;
    } catch (...) {
      std::lock_guard<std::mutex> lock(progress_mutex);
      if (!failure) failure = std::current_exception();
      next = g.edges.size();  // the others stop at their next edge
    }
  };
  {
    const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
    const unsigned threads = std::max(1u, std::min<unsigned>(options.threads > 0 ? options.threads : hw,
                                                             static_cast<unsigned>(std::max<std::size_t>(1, g.edges.size()))));
    std::vector<std::jthread> pool;
    for (unsigned k = 1; k < threads; ++k) pool.emplace_back(worker);
    worker();
  }
  if (failure) std::rethrow_exception(failure);
  if (options.progress && !g.edges.empty()) std::fprintf(stderr, "\n");
  if (skipped > 0)
    g.notes.push_back("the free-status certification of " + std::to_string(skipped.load()) +
                      " edge(s) was not run (time limit): their free status is sampled");
  g.stats.edge_segments += segments;
  g.stats.edge_segments_proved += segments_proved;
  g.stats.edges_free_certified += edges_proved;
  g.stats.seconds_edges += since(t0);
}

}  // namespace

void certify_edges(RigidGraph& g, const RigidTwoContactBuilder& builder, const SweptPlacement& swept,
                   const RigidGraphOptions& options, double seconds) {
  certify_all(g, [&] { return Certifier(g, builder, swept); }, options, seconds);
}

void certify_edges(RigidGraph& g, const ImplicitContactBuilder& builder, const SweptImplicitPlacement& swept,
                   const RigidGraphOptions& options, double seconds) {
  certify_all(g, [&] { return Certifier(g, builder, swept); }, options, seconds);
}

}  // namespace kc::detail
