#include "kcontact/graph/band_chain.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "graph_util.hpp"
#include "kcontact/bezier/rotation.hpp"
#include "kcontact/contact/band_system.hpp"
#include "kcontact/kernel/error.hpp"

namespace kc {
namespace {

using detail::wrap_angle;
using detail::wrap_to;

using Dom = std::pair<Rational, Rational>;
using RPoly = BernsteinPoly<Rational>;

/// Where a configuration's contacts sit: robot pieces of contacts 1 and 2, obstacle pieces.
struct Placement {
  int r1 = -1, r2 = -1, o1 = -1, o2 = -1;
  bool operator==(const Placement&) const = default;
};

/// The piece of parameter x among pieces [lo_i, hi_i] (half-open, the last one closed); -1 outside.
template <class PieceAt>
int piece_of(double x, int count, const PieceAt& piece) {
  for (int i = 0; i < count; ++i) {
    const RationalBezierPiece& p = piece(i);
    if (x >= p.u0.to_double() && (x < p.u1.to_double() || (i == count - 1 && x <= p.u1.to_double()))) return i;
  }
  return -1;
}

std::string pieces_text(const Placement& m) {
  auto two = [](int a, int b) { return a == b ? std::to_string(a) : std::to_string(a) + "/" + std::to_string(b); };
  return "robot piece " + two(m.r1, m.r2) + ", obstacle piece " + two(m.o1, m.o2);
}

}  // namespace

BandChain certify_band_trace(const RigidTwoContactBuilder& builder, int obstacle, const std::vector<ContactPoint>& trace,
                             const CurvatureContact* order4, const Rational& cell, const CurveSolverOptions& so) {
  BandChain out;
  auto fail = [&](std::string why) {
    out.points.clear();
    out.why = std::move(why);
    return out;
  };
  if (order4 && !order4->certified) return fail("the order-4 contact is not certified");
  if (trace.size() < 2) return fail("the trace has fewer than two points");
  const NurbsCurve& robot = builder.robot();
  const NurbsCurve& curve = builder.obstacles().at(static_cast<std::size_t>(obstacle));
  const double P = builder.robot_period().to_double(), ulo = robot.domain_lo().to_double();
  const bool vwrap = builder.obstacle_wraps(obstacle);
  const double vlo = curve.domain_lo().to_double(), vper = (curve.domain_hi() - curve.domain_lo()).to_double();
  const int rn = builder.robot_piece_count(), on = builder.obstacle_piece_count(obstacle);
  auto rpiece = [&](int i) -> const RationalBezierPiece& { return builder.robot_piece(i); };
  auto opiece = [&](int i) -> const RationalBezierPiece& { return builder.obstacle_piece({obstacle, i}); };

  // Contact 1 is the one with the smaller robot parameter (the band system's a = u2 - u1 > 0).
  const bool swap = std::remainder(trace.front()[2] - trace.front()[0], P) < 0;
  std::vector<ContactPoint> pts;
  for (const ContactPoint& z : trace) {
    ContactPoint y = swap ? ContactPoint{z[2], z[3], z[0], z[1], z[4]} : z;
    y[0] = wrap_to(y[0], ulo, P);
    y[2] = wrap_to(y[2], ulo, P);
    if (vwrap) y[1] = wrap_to(y[1], vlo, vper), y[3] = wrap_to(y[3], vlo, vper);
    pts.push_back(y);
  }
  if (order4) pts.push_back({order4->u, order4->v, order4->u, order4->v, order4->q.theta});
  const int chart = theta_to_chart(pts.front()[4]).chart;
  for (const ContactPoint& y : pts) {
    const ChartPoint cp = theta_to_chart(y[4]);
    if (cp.chart != chart || std::abs(cp.s) > 0.99) return fail("the trace crosses a rotation chart's edge");
  }

  // The placement of every point; the order-4 contact's is its own pieces.
  std::vector<Placement> modes;
  for (std::size_t i = 0; i + (order4 ? 1 : 0) < pts.size(); ++i) {
    const ContactPoint& y = pts[i];
    Placement m{piece_of(y[0], rn, rpiece), piece_of(y[2], rn, rpiece), piece_of(y[1], on, opiece), piece_of(y[3], on, opiece)};
    if (m.r1 < 0 || m.r2 < 0 || m.o1 < 0 || m.o2 < 0) return fail("a trace point is outside the curves' domains");
    const bool r_ok = m.r1 == m.r2 || m.r2 == (m.r1 + 1) % rn;
    const bool o_ok = m.o1 == m.o2 || m.o2 == m.o1 + 1 || m.o2 == m.o1 - 1 ||
                      (vwrap && ((m.o1 == on - 1 && m.o2 == 0) || (m.o1 == 0 && m.o2 == on - 1)));
    if (!r_ok || !o_ok) return fail("the trace's contacts are more than one knot apart (" + pieces_text(m) + ")");
    modes.push_back(m);
  }
  if (order4) modes.push_back({order4->robot_piece, order4->robot_piece, order4->obstacle.piece, order4->obstacle.piece});
  else if (modes.back().r1 == modes.back().r2 && modes.back().o1 == modes.back().o2)
    return fail("the trace ends on one robot piece and one obstacle piece, not at a knot");
  // A margin vertex on a knot (a cell boundary can be one) takes the placement on the band's
  // side, where the trace goes.
  const double tol = 1e-9 * std::max(1.0, P);
  auto on_knot = [&](double x, int count, const auto& piece) {
    for (int i = 0; i < count; ++i)
      if (std::abs(x - piece(i).u0.to_double()) <= tol || std::abs(x - piece(i).u1.to_double()) <= tol) return true;
    return false;
  };
  if (on_knot(pts[0][0], rn, rpiece) || on_knot(pts[0][2], rn, rpiece) || on_knot(pts[0][1], on, opiece) ||
      on_knot(pts[0][3], on, opiece))
    modes[0] = modes[1];
  // Runs of one placement: [begin, end) into pts.
  std::vector<std::pair<std::size_t, std::size_t>> runs;
  for (std::size_t i = 0; i < pts.size(); ++i)
    if (runs.empty() || !(modes[i] == modes[runs.back().first])) runs.push_back({i, i + 1});
    else runs.back().second = i + 1;
  for (std::size_t r = 0; r + 1 < runs.size(); ++r) {
    const Placement &a = modes[runs[r].first], &b = modes[runs[r + 1].first];
    if ((a.r1 != b.r1 || a.r2 != b.r2) && (a.o1 != b.o1 || a.o2 != b.o2))
      return fail("the robot's and the obstacle's contacts cross knots at the same trace step");
  }

  // The margin vertex's cover face: a cell boundary L with u1 = L (the band is u1 > L) or
  // u2 = L (the band is u2 < L), the cells as in diagonal_cover.
  int face = -1;
  Rational L;
  for (int i = 0; i < rn; ++i) {
    const RationalBezierPiece& p = rpiece(i);
    const Rational w = p.u1 - p.u0;
    long cells = 1;
    while (Rational(cells) * cell < w) ++cells;
    for (long j = 0; j <= cells; ++j) {
      const Rational b = p.u0 + w * Rational(j) / Rational(cells);
      for (const int f : {0, 2}) {
        if (std::abs(pts.front()[static_cast<std::size_t>(f)] - b.to_double()) > tol) continue;
        if (face >= 0 && !(b == L && f == face)) return fail("the margin vertex lies on two cell boundaries");
        face = f;
        L = b;
      }
    }
  }
  if (face < 0) return fail("the margin vertex lies on no cell boundary of the diagonal cover");

  // Matching of two configurations (robot parameters modulo the period), as the graph's stitches.
  auto same = [&](const ContactPoint& p, const ContactPoint& q) {
    for (int i = 0; i < 4; ++i) {
      double d = std::abs(p[static_cast<std::size_t>(i)] - q[static_cast<std::size_t>(i)]);
      if (i % 2 == 0) d = std::min(d, std::abs(P - d));
      else if (vwrap) d = std::min(d, std::abs(vper - d));
      if (d > 1e-7 * std::max(1.0, i % 2 == 0 ? P : vper)) return false;
    }
    return std::abs(wrap_angle(p[4] - q[4])) <= 1e-7;
  };

  // lambda at the order-4 contact (R S' = lambda D', tangents anti-parallel): the ratio where
  // the step is 0.
  const ContactPoint& zend = pts.back();
  const Vec2 sd = robot.derivatives(zend[0], 1)[1], dd = curve.derivatives(zend[1], 1)[1];
  const double lambda0 = -std::hypot(sd[0], sd[1]) / std::hypot(dd[0], dd[1]);

  ContactPoint joint = pts.front();  // where the next run must start
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const auto [begin, end] = runs[r];
    const Placement& m = modes[begin];
    const bool last = r + 1 == runs.size();
    BandTuple t;
    t.robot_piece = m.r1;
    t.robot_piece_2 = m.r2 == m.r1 ? -1 : m.r2;
    t.obstacle = {obstacle, m.o1};
    t.obstacle_piece_2 = m.o2 == m.o1 ? -1 : m.o2;
    t.chart = chart;
    t.blow_up = 0;
    // The step's and the ratio's natural bounds (the box below is smaller).
    t.width = (rpiece(m.r1).u1 - rpiece(m.r1).u0) + (t.robot_piece_2 >= 0 ? rpiece(m.r2).u1 - rpiece(m.r2).u0 : Rational(0));
    double lam_max = std::abs(lambda0);
    // The box about the run and its neighbours (the joints lie between them).
    std::array<double, 5> lo, hi;
    lo.fill(INFINITY);
    hi.fill(-INFINITY);
    const std::size_t from = begin > 0 ? begin - 1 : 0, to = std::min(end + 1, pts.size());
    for (std::size_t i = from; i < to; ++i) {
      const bool at_order4 = order4 && i + 1 == pts.size();
      std::array<double, 5> x;
      try {
        x = contacts_to_band(builder, t, {pts[i][0], pts[i][1], pts[i][2], pts[i][3], theta_to_chart(pts[i][4]).s});
      } catch (const DomainError& e) {
        return fail(std::string("the band system: ") + e.what());
      }
      if (at_order4) x[kBandRatio] = lambda0;
      for (int c = 0; c < 5; ++c) {
        const auto cc = static_cast<std::size_t>(c);
        if (std::isnan(x[cc])) continue;
        lo[cc] = std::min(lo[cc], x[cc]);
        hi[cc] = std::max(hi[cc], x[cc]);
      }
      if (!std::isnan(x[kBandRatio])) lam_max = std::max(lam_max, std::abs(x[kBandRatio]));
    }
    t.ratio = Rational(2 * lam_max + 1);
    PolySystem<Rational> sys;
    try {
      sys = build_band_system(builder, t);
    } catch (const DomainError& e) {
      return fail(std::string("the band system: ") + e.what());
    }
    const double scale[5] = {sys.box[0].second.to_double() - sys.box[0].first.to_double(),
                             sys.box[1].second.to_double() - sys.box[1].first.to_double(), P, 1 + lam_max, 2.0};
    for (int c = 0; c < 5; ++c) {
      const auto cc = static_cast<std::size_t>(c);
      if (!(lo[cc] <= hi[cc])) return fail("the trace gives no range for the band system's " + sys.names[cc]);
      const double pad = 0.25 * (hi[cc] - lo[cc]) + 1e-3 * scale[c];
      const Dom& nat = sys.box[cc];
      Dom d{std::max(nat.first, Rational(lo[cc] - pad)), std::min(nat.second, Rational(hi[cc] + pad))};
      if (c == kBandStep && last) d.first = nat.first;  // the face step = 0: the order-4 contact
      if (!(d.first < d.second)) return fail("the band system's box about the trace is empty in " + sys.names[cc]);
      sys.box[cc] = d;
    }
    if (r == 0) {
      // The cut at the margin vertex's cover face, in this run's coordinates.
      const RPoly x1 = RPoly::variable(kBandU1, sys.box[kBandU1].first, sys.box[kBandU1].second);
      const RPoly a = RPoly::variable(kBandStep, sys.box[kBandStep].first, sys.box[kBandStep].second);
      RPoly u1, u2;
      if (t.robot_piece_2 < 0) {
        u1 = x1;
        u2 = x1 + a;
      } else {  // u1 = k1 - tau a, u2 = k2 + (1 - tau) a
        u1 = RPoly::constant(rpiece(m.r1).u1) - x1 * a;
        u2 = RPoly::constant(rpiece(m.r2).u0) + a - x1 * a;
      }
      const RPoly cut = face == 2 ? RPoly::constant(L) - u2 : u1 - RPoly::constant(L);
      // On one piece, a cut at the piece's end is its side-condition u2 <= end already, and one at
      // its start the box's face u1 = start.
      const bool at_piece_end = t.robot_piece_2 < 0 && (face == 2 ? L == rpiece(m.r1).u1 : L == rpiece(m.r1).u0);
      if (!at_piece_end) sys.conditions.push_back({cut.without_constant_axes(), 1});
    }
    for (auto& e : sys.equations) e = e.restrict_to_box(sys.box);
    for (auto& c : sys.conditions) c.poly = c.poly.restrict_to_box(sys.box);
    sys.exact_equations.reset();
    const CurveSolveResult res = solve_curve(sys.cast<Interval>(), so);
    ++out.runs;
    out.boxes += res.stats.boxes;
    out.work += res.stats.work;
    const std::string where = "band box " + std::to_string(r + 1) + " of " + std::to_string(runs.size()) + " (" +
                              pieces_text(m) + ")";
    if (res.status != CurveStatus::Complete) return fail(where + ": the solve stopped (" + to_string(res.status) + ")");
    if (res.edges.size() != 1 || res.vertices.size() != 2 || res.edges[0].closed)
      return fail(where + " holds " + std::to_string(res.edges.size()) + " arc(s) and " + std::to_string(res.vertices.size()) +
                  " end(s), not one arc");
    const CurveEdge& e = res.edges[0];
    if (!e.certified) return fail(where + ": its arc is not certified (" + e.reason + ")");
    for (const CurveVertex& v : res.vertices)
      if (!v.certified) return fail(where + ": an end of its arc is not proved (" + v.reason + ")");
    auto contacts = [&](const std::vector<double>& x) {
      const std::array<double, 5> y = band_to_contacts(builder, t, x);
      return ContactPoint{y[0], y[1], y[2], y[3], chart_to_theta(chart, y[4])};
    };
    const ContactPoint pf = contacts(res.vertices[static_cast<std::size_t>(e.from)].point);
    const ContactPoint pt = contacts(res.vertices[static_cast<std::size_t>(e.to)].point);
    const bool forward = same(pf, joint), backward = same(pt, joint);
    if (forward == backward)
      return fail(where + ": its arc does not start at " + (r == 0 ? "the margin vertex" : "the previous box's end"));
    const CurveVertex& exit = res.vertices[static_cast<std::size_t>(forward ? e.to : e.from)];
    const ContactPoint pexit = forward ? pt : pf;
    if (last) {
      const bool on_face = exit.kind == CurveVertexKind::DomainBoundary && exit.box[kBandStep][1] <= 0;
      if (order4 && (!on_face || !same(pexit, pts.back()))) return fail(where + ": its arc does not end at the order-4 contact");
      if (!order4 && !on_face) return fail(where + ": its arc does not end on the face u2 - u1 = 0");
      if (!order4) {
        // Both contacts at the knot (e = 0 straddling it): the proved end point.
        out.end_box = exit.box;
        out.end_tuple = {m.r1, m.r2, m.o1, m.o2, chart};
      }
    } else {
      // The next run's placement starts where a contact crosses a knot.
      const Placement& n = modes[runs[r + 1].first];
      bool at_knot = false;
      for (int c = 0; c < 4; ++c) {
        const bool rob = c % 2 == 0;
        const int cur = rob ? (c == 0 ? m.r1 : m.r2) : (c == 1 ? m.o1 : m.o2);
        const int nxt = rob ? (c == 0 ? n.r1 : n.r2) : (c == 1 ? n.o1 : n.o2);
        if (cur == nxt) continue;
        const RationalBezierPiece& pc = rob ? rpiece(cur) : opiece(cur);
        const double x = pexit[static_cast<std::size_t>(c)];
        // (Modulo the period of a closed curve: a knot at its seam.)
        auto gap = [&](double knot) {
          const double d = x - knot;
          return rob ? std::abs(std::remainder(d, P)) : vwrap ? std::abs(std::remainder(d, vper)) : std::abs(d);
        };
        at_knot = gap(pc.u0.to_double()) <= tol || gap(pc.u1.to_double()) <= tol;
        if (!at_knot) break;
      }
      if (!at_knot) return fail(where + ": its arc does not end at the knot where the next box's placement starts");
    }
    std::vector<std::vector<double>> xs = e.samples;
    if (!forward) std::reverse(xs.begin(), xs.end());
    for (std::size_t i = (r == 0 ? 0 : 1); i < xs.size(); ++i) out.points.push_back(contacts(xs[i]));
    joint = pexit;
  }
  if (swap)
    for (ContactPoint& y : out.points) y = {y[2], y[3], y[0], y[1], y[4]};
  return out;
}

}  // namespace kc
