#include "kcontact/graph/band_chain.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <string>
#include <utility>

#include "graph_util.hpp"
#include "kcontact/bezier/rotation.hpp"
#include "kcontact/contact/band_system.hpp"
#include "kcontact/kernel/error.hpp"

namespace kc {
namespace {

using detail::budget_cap;
using detail::SolveCap;
using detail::wrap_angle;
using detail::wrap_to;

using Dom = std::pair<Rational, Rational>;
using RPoly = BernsteinPoly<Rational>;

/// Where a configuration's contacts sit: robot pieces of contacts 1 and 2 (both 0 for an
/// implicit robot), obstacle pieces.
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

/// A knot of the pieces within tol of x (modulo period when > 0).
template <class PieceAt>
bool near_knot(double x, int count, const PieceAt& piece, double period, double tol) {
  auto gap = [&](double k) { return period > 0 ? std::abs(std::remainder(x - k, period)) : std::abs(x - k); };
  for (int i = 0; i < count; ++i)
    if (gap(piece(i).u0.to_double()) <= tol || gap(piece(i).u1.to_double()) <= tol) return true;
  return false;
}

/// `out` refused: its points dropped (its counts kept), with why.
BandChain failed(BandChain out, std::string why) {
  out.points.clear();
  out.why = std::move(why);
  return out;
}

/// Every point's theta lies in `chart`, off its edges (|s| <= 0.99).
bool in_chart(const std::vector<ContactPoint>& pts, int chart) {
  for (const ContactPoint& y : pts) {
    const ChartPoint cp = theta_to_chart(y[4]);
    if (cp.chart != chart || std::abs(cp.s) > 0.99) return false;
  }
  return true;
}

/// Why a solve did not finish ("the solve stopped (budget: its box cap, ...)"), "" when complete.
std::string stopped(const CurveSolveResult& res, const CurveSolverOptions& so) {
  if (res.status == CurveStatus::Budget) {
    const SolveCap which = budget_cap(res.stats, so);
    const std::string cap = which == SolveCap::Boxes  ? "its box cap, " + std::to_string(so.max_boxes) + " boxes"
                            : which == SolveCap::Work ? "its work cap, " + std::to_string(so.max_work) + " units"
                                                      : "a time limit";
    return "the solve stopped (budget: " + cap + ", after " + std::to_string(res.stats.boxes) + " boxes)";
  }
  if (res.status != CurveStatus::Complete) return std::string("the solve stopped (") + to_string(res.status) + ")";
  return "";
}

/// Solves `sys` on its narrowed box (its polynomials re-expressed there first) and adds the
/// solve's boxes and work to `out` (one more run).
CurveSolveResult solve_narrowed(PolySystem<Rational>& sys, const CurveSolverOptions& so, BandChain& out) {
  restrict_to_own_box(sys);
  sys.exact_equations.reset();
  CurveSolveResult res = solve_curve(sys.cast<Interval>(), so);
  ++out.runs;
  out.boxes += res.stats.boxes;
  out.work += res.stats.work;
  return res;
}

std::string two(int a, int b) { return a == b ? std::to_string(a) : std::to_string(a) + "/" + std::to_string(b); }

/// The diagonal cover's cell boundaries of pieces [u0, u1] (each cut into the fewest equal cells
/// of width <= cell, as diagonal_cover does): the one within tol of x, if any (`twice`: more
/// than one, at different values).
template <class PieceAt>
std::optional<Rational> cell_boundary(double x, int count, const PieceAt& piece, const Rational& cell, double tol, bool* twice) {
  std::optional<Rational> found;
  for (const detail::CoverCell& c : detail::cover_cells(count, piece, cell))
    for (const Rational* b : {&c.lo, &c.hi}) {
      if (std::abs(x - b->to_double()) > tol) continue;
      if (found && !(*found == *b)) *twice = true;
      found = *b;
    }
  return found;
}

/// The parametric robot's band (band_system.hpp, blow-up 0): points (u1, v1, u2, v2, theta).
struct ParametricModel {
  using Tuple = BandTuple;
  const RigidTwoContactBuilder& builder;
  int obstacle;
  double P, vper, tol;
  bool vwrap;
  double lambda0;  ///< the ratio at the chain's last point (R S' = lambda D' there)
  Rational ocell;  ///< the cover's obstacle cell width (rigid_two_contact.hpp; 0: robot cells only)

  int rn() const { return builder.robot_piece_count(); }
  int on() const { return builder.obstacle_piece_count(obstacle); }
  const RationalBezierPiece& rpiece(int i) const { return builder.robot_piece(i); }
  const RationalBezierPiece& opiece(int i) const { return builder.obstacle_piece({obstacle, i}); }
  static constexpr int step = kBandStep;
  static constexpr const char* step_face = "u2 - u1 = 0";

  Placement placement(const ContactPoint& y) const {
    auto rp = [&](int i) -> const RationalBezierPiece& { return rpiece(i); };
    auto op = [&](int i) -> const RationalBezierPiece& { return opiece(i); };
    return {piece_of(y[0], rn(), rp), piece_of(y[2], rn(), rp), piece_of(y[1], on(), op), piece_of(y[3], on(), op)};
  }
  bool valid(const Placement& m) const {
    const int n = on();
    return (m.r1 == m.r2 || m.r2 == (m.r1 + 1) % rn()) &&
           (m.o1 == m.o2 || m.o2 == m.o1 + 1 || m.o2 == m.o1 - 1 ||
            (vwrap && ((m.o1 == n - 1 && m.o2 == 0) || (m.o1 == 0 && m.o2 == n - 1))));
  }
  static bool straddles(const Placement& m) { return m.r1 != m.r2 || m.o1 != m.o2; }
  static bool both_change(const Placement& a, const Placement& b) {
    return (a.r1 != b.r1 || a.r2 != b.r2) && (a.o1 != b.o1 || a.o2 != b.o2);
  }
  static std::string text(const Placement& m) { return "robot piece " + two(m.r1, m.r2) + ", obstacle piece " + two(m.o1, m.o2); }
  bool on_knot(const ContactPoint& y) const {
    auto rp = [&](int i) -> const RationalBezierPiece& { return rpiece(i); };
    auto op = [&](int i) -> const RationalBezierPiece& { return opiece(i); };
    return near_knot(y[0], rn(), rp, P, tol) || near_knot(y[2], rn(), rp, P, tol) ||
           near_knot(y[1], on(), op, vwrap ? vper : 0, tol) || near_knot(y[3], on(), op, vwrap ? vper : 0, tol);
  }
  /// The margin vertex's cover face: coordinate 0 (u1 = L, the band is u1 > L) or 2 (u2 = L,
  /// the band is u2 < L) on a robot cell boundary; else coordinate 1 (v1 = L) or 3 (v2 = L) on an
  /// obstacle cell boundary (the cover's boxes with the obstacle contacts apart), the band on
  /// the side the trace goes.
  std::string margin_face(const ContactPoint& y, const Rational& cell, int* face, Rational* L) const {
    auto rp = [&](int i) -> const RationalBezierPiece& { return rpiece(i); };
    bool twice = false;
    const auto b0 = cell_boundary(y[0], rn(), rp, cell, tol, &twice), b2 = cell_boundary(y[2], rn(), rp, cell, tol, &twice);
    std::optional<Rational> b1, b3;
    if (ocell > Rational(0)) {
      auto op = [&](int i) -> const RationalBezierPiece& { return opiece(i); };
      const double vtol = 1e-9 * std::max(1.0, vper);
      b1 = cell_boundary(y[1], on(), op, ocell, vtol, &twice);
      b3 = cell_boundary(y[3], on(), op, ocell, vtol, &twice);
    }
    const int found = (b0 ? 1 : 0) + (b1 ? 1 : 0) + (b2 ? 1 : 0) + (b3 ? 1 : 0);
    if (twice || found > 1) return "the margin vertex lies on two cell boundaries";
    if (found == 0) return "the margin vertex lies on no cell boundary of the diagonal cover";
    *face = b0 ? 0 : b1 ? 1 : b2 ? 2 : 3;
    *L = b0 ? *b0 : b1 ? *b1 : b2 ? *b2 : *b3;
    return "";
  }
  /// The period of coordinate c's curve when it is closed.
  std::optional<Rational> period_of(int c) const {
    if (c % 2 == 0) return builder.robot_period();
    if (vwrap) return builder.obstacles()[static_cast<std::size_t>(obstacle)].domain_hi() -
                      builder.obstacles()[static_cast<std::size_t>(obstacle)].domain_lo();
    return std::nullopt;
  }
  Tuple tuple(const Placement& m, int chart) const {
    BandTuple t;
    t.robot_piece = m.r1;
    t.robot_piece_2 = m.r2 == m.r1 ? -1 : m.r2;
    t.obstacle = {obstacle, m.o1};
    t.obstacle_piece_2 = m.o2 == m.o1 ? -1 : m.o2;
    t.chart = chart;
    t.blow_up = 0;
    // The step's and the ratio's natural bounds (the box about the trace is smaller).
    t.width = (rpiece(m.r1).u1 - rpiece(m.r1).u0) + (t.robot_piece_2 >= 0 ? rpiece(m.r2).u1 - rpiece(m.r2).u0 : Rational(0));
    t.ratio = Rational(1);
    return t;
  }
  std::array<double, 5> to_band(const Tuple& t, const ContactPoint& y, bool last_point) const {
    std::array<double, 5> x = contacts_to_band(builder, t, {y[0], y[1], y[2], y[3], theta_to_chart(y[4]).s});
    if (last_point && std::isnan(x[kBandRatio])) x[kBandRatio] = lambda0;
    return x;
  }
  PolySystem<Rational> build(Tuple& t, const std::array<double, 5>& lo, const std::array<double, 5>& hi) const {
    t.ratio = Rational(2 * std::max({std::abs(lambda0), std::abs(lo[kBandRatio]), std::abs(hi[kBandRatio])}) + 1);
    return build_band_system(builder, t);
  }
  double scale(const PolySystem<Rational>& sys, int c) const {
    if (c == kBandStep) return P;
    if (c == kBandRatio) return 1 + t_ratio(sys);
    if (c == kBandS) return 2;
    return (sys.box[static_cast<std::size_t>(c)].second - sys.box[static_cast<std::size_t>(c)].first).to_double();
  }
  static double t_ratio(const PolySystem<Rational>& sys) {
    return std::max(std::abs(sys.box[kBandRatio].first.to_double()), std::abs(sys.box[kBandRatio].second.to_double()));
  }
  /// The cut at the margin vertex's face in the run's coordinates (`dir`: the side of an
  /// obstacle face the band is on, +1 above L); nullopt where the face is the piece's own end
  /// (its side-condition u2 <= end already) or start (the box's face u1 = start), or an end of
  /// the contact's obstacle piece (a face of the box or a side-condition there).
  std::optional<RPoly> cut(const Tuple& t, const PolySystem<Rational>& sys, int face, const Rational& L, int dir) const {
    if (face == 1 || face == 3) {
      const int o1 = t.obstacle.piece, o2 = t.obstacle_piece_2 >= 0 ? t.obstacle_piece_2 : o1;
      const RationalBezierPiece& own = opiece(face == 1 ? o1 : o2);
      if (L == own.u0 || L == own.u1) return std::nullopt;
      const RPoly y1 = RPoly::variable(kBandV1, sys.box[kBandV1].first, sys.box[kBandV1].second);
      const RPoly a = RPoly::variable(kBandStep, sys.box[kBandStep].first, sys.box[kBandStep].second);
      const RPoly b = RPoly::variable(kBandRatio, sys.box[kBandRatio].first, sys.box[kBandRatio].second) * a;
      RPoly v1 = y1, v2 = y1 + b;
      if (o2 != o1) {  // v1 = k1 - sigma b, v2 = k2 + (1 - sigma) b (band_system.hpp)
        const bool next = o2 == o1 + 1 || (vwrap && o1 == on() - 1 && o2 == 0);
        const Rational k1 = next ? opiece(o1).u1 : opiece(o1).u0, k2 = next ? opiece(o2).u0 : opiece(o2).u1;
        v1 = RPoly::constant(k1) - y1 * b;
        v2 = RPoly::constant(k2) + b - y1 * b;
      }
      const RPoly& v = face == 1 ? v1 : v2;
      return dir > 0 ? v - RPoly::constant(L) : RPoly::constant(L) - v;
    }
    if (t.robot_piece_2 < 0 && (face == 2 ? L == rpiece(t.robot_piece).u1 : L == rpiece(t.robot_piece).u0)) return std::nullopt;
    const RPoly x1 = RPoly::variable(kBandU1, sys.box[kBandU1].first, sys.box[kBandU1].second);
    const RPoly a = RPoly::variable(kBandStep, sys.box[kBandStep].first, sys.box[kBandStep].second);
    RPoly u1 = x1, u2 = x1 + a;
    if (t.robot_piece_2 >= 0) {  // u1 = k1 - tau a, u2 = k2 + (1 - tau) a
      u1 = RPoly::constant(rpiece(t.robot_piece).u1) - x1 * a;
      u2 = RPoly::constant(rpiece(t.robot_piece_2).u0) + a - x1 * a;
    }
    return face == 2 ? RPoly::constant(L) - u2 : u1 - RPoly::constant(L);
  }
  ContactPoint from_band(const Tuple& t, const std::vector<double>& x) const {
    const std::array<double, 5> y = band_to_contacts(builder, t, x);
    return {y[0], y[1], y[2], y[3], chart_to_theta(t.chart, y[4])};
  }
  /// Two configurations match (robot parameters modulo the period), as the graph's stitches.
  bool same(const ContactPoint& p, const ContactPoint& q) const {
    for (int i = 0; i < 4; ++i) {
      double d = std::abs(p[static_cast<std::size_t>(i)] - q[static_cast<std::size_t>(i)]);
      if (i % 2 == 0) d = std::min(d, std::abs(P - d));
      else if (vwrap) d = std::min(d, std::abs(vper - d));
      if (d > 1e-7 * std::max(1.0, i % 2 == 0 ? P : vper)) return false;
    }
    return std::abs(wrap_angle(p[4] - q[4])) <= 1e-7;
  }
  /// Every contact whose piece changes from m to n sits at a knot of its curve.
  bool at_knot(const ContactPoint& y, const Placement& m, const Placement& n) const {
    const int cur[4] = {m.r1, m.o1, m.r2, m.o2}, nxt[4] = {n.r1, n.o1, n.r2, n.o2};
    bool any = false;
    for (int c = 0; c < 4; ++c) {
      if (cur[c] == nxt[c]) continue;
      const bool rob = c % 2 == 0;
      const RationalBezierPiece& pc = rob ? rpiece(cur[c]) : opiece(cur[c]);
      auto one = [&](int) -> const RationalBezierPiece& { return pc; };
      if (!near_knot(y[static_cast<std::size_t>(c)], 1, one, rob ? P : (vwrap ? vper : 0), tol)) return false;
      any = true;
    }
    return any;
  }
};

/// The implicit robot's band (build_implicit_band_system): points (v1, X1, Y1, v2, theta).
struct ImplicitModel {
  using Tuple = ImplicitBandTuple;
  const ImplicitContactBuilder& builder;
  int obstacle;
  double vper, size, tol;
  bool vwrap;

  int on() const { return builder.obstacle_piece_count(obstacle); }
  const RationalBezierPiece& opiece(int i) const { return builder.obstacle_piece({obstacle, i}); }
  static constexpr int step = kIBandStep;
  static constexpr const char* step_face = "v2 - v1 = 0";

  Placement placement(const ContactPoint& y) const {
    auto op = [&](int i) -> const RationalBezierPiece& { return opiece(i); };
    return {0, 0, piece_of(y[0], on(), op), piece_of(y[3], on(), op)};
  }
  bool valid(const Placement& m) const { return m.o1 == m.o2 || m.o2 == m.o1 + 1 || (vwrap && m.o1 == on() - 1 && m.o2 == 0); }
  static bool straddles(const Placement& m) { return m.o1 != m.o2; }
  static bool both_change(const Placement&, const Placement&) { return false; }
  static std::string text(const Placement& m) { return "obstacle piece " + two(m.o1, m.o2); }
  bool on_knot(const ContactPoint& y) const {
    auto op = [&](int i) -> const RationalBezierPiece& { return opiece(i); };
    return near_knot(y[0], on(), op, vwrap ? vper : 0, tol) || near_knot(y[3], on(), op, vwrap ? vper : 0, tol);
  }
  /// Coordinate 0 (v1 = L, the band is v1 > L) or 3 (v2 = L, the band is v2 < L).
  std::string margin_face(const ContactPoint& y, const Rational& cell, int* face, Rational* L) const {
    auto op = [&](int i) -> const RationalBezierPiece& { return opiece(i); };
    bool twice = false;
    const auto b0 = cell_boundary(y[0], on(), op, cell, tol, &twice), b3 = cell_boundary(y[3], on(), op, cell, tol, &twice);
    if (twice || (b0 && b3)) return "the margin vertex lies on two cell boundaries";
    if (!b0 && !b3) return "the margin vertex lies on no cell boundary of the diagonal cover";
    *face = b0 ? 0 : 3;
    *L = b0 ? *b0 : *b3;
    return "";
  }
  std::optional<Rational> period_of(int) const {
    if (!vwrap) return std::nullopt;
    const NurbsCurve& o = builder.obstacles()[static_cast<std::size_t>(obstacle)];
    return o.domain_hi() - o.domain_lo();
  }
  Tuple tuple(const Placement& m, int chart) const {
    ImplicitBandTuple t;
    t.obstacle = {obstacle, m.o1};
    t.obstacle_piece_2 = m.o2 == m.o1 ? -1 : m.o2;
    t.chart = chart;
    t.width = (opiece(m.o1).u1 - opiece(m.o1).u0) + (t.obstacle_piece_2 >= 0 ? opiece(m.o2).u1 - opiece(m.o2).u0 : Rational(0));
    return t;
  }
  std::array<double, 5> to_band(const Tuple& t, const ContactPoint& y, bool) const {
    double e = y[3] - y[0];
    if (vwrap) e = std::remainder(e, vper);
    double b = y[0];
    if (t.obstacle_piece_2 >= 0) {
      const double k1 = opiece(t.obstacle.piece).u1.to_double();
      b = e != 0 ? (k1 - y[0]) / e : NAN;
    }
    return {b, y[1], y[2], e, theta_to_chart(y[4]).s};
  }
  PolySystem<Rational> build(Tuple& t, const std::array<double, 5>&, const std::array<double, 5>&) const {
    return build_implicit_band_system(builder, t);
  }
  double scale(const PolySystem<Rational>& sys, int c) const {
    if (c == kIBandStep) return vper;
    if (c == kIBandS) return 2;
    if (c == kIBandX1 || c == kIBandY1) return size;
    return (sys.box[static_cast<std::size_t>(c)].second - sys.box[static_cast<std::size_t>(c)].first).to_double();
  }
  std::optional<RPoly> cut(const Tuple& t, const PolySystem<Rational>& sys, int face, const Rational& L, int) const {
    if (t.obstacle_piece_2 < 0 && (face == 3 ? L == opiece(t.obstacle.piece).u1 : L == opiece(t.obstacle.piece).u0))
      return std::nullopt;
    const RPoly x1 = RPoly::variable(kIBandV1, sys.box[kIBandV1].first, sys.box[kIBandV1].second);
    const RPoly e = RPoly::variable(kIBandStep, sys.box[kIBandStep].first, sys.box[kIBandStep].second);
    RPoly v1 = x1, v2 = x1 + e;
    if (t.obstacle_piece_2 >= 0) {  // v1 = k1 - sigma e, v2 = k2 + (1 - sigma) e
      v1 = RPoly::constant(opiece(t.obstacle.piece).u1) - x1 * e;
      v2 = RPoly::constant(opiece(t.obstacle_piece_2).u0) + e - x1 * e;
    }
    return face == 3 ? RPoly::constant(L) - v2 : v1 - RPoly::constant(L);
  }
  ContactPoint from_band(const Tuple& t, const std::vector<double>& x) const {
    const double e = x[kIBandStep];
    double v1 = x[kIBandV1], v2 = v1 + e;
    if (t.obstacle_piece_2 >= 0) {
      v1 = opiece(t.obstacle.piece).u1.to_double() - x[kIBandV1] * e;
      v2 = opiece(t.obstacle_piece_2).u0.to_double() + (1 - x[kIBandV1]) * e;
    }
    return {v1, x[kIBandX1], x[kIBandY1], v2, chart_to_theta(t.chart, x[kIBandS])};
  }
  bool same(const ContactPoint& p, const ContactPoint& q) const {
    for (const int i : {0, 3}) {
      double d = std::abs(p[static_cast<std::size_t>(i)] - q[static_cast<std::size_t>(i)]);
      if (vwrap) d = std::min(d, std::abs(vper - d));
      if (d > 1e-7 * std::max(1.0, vper)) return false;
    }
    for (const int i : {1, 2})
      if (std::abs(p[static_cast<std::size_t>(i)] - q[static_cast<std::size_t>(i)]) > 1e-7 * std::max(1.0, size)) return false;
    return std::abs(wrap_angle(p[4] - q[4])) <= 1e-7;
  }
  bool at_knot(const ContactPoint& y, const Placement& m, const Placement& n) const {
    const int cur[2] = {m.o1, m.o2}, nxt[2] = {n.o1, n.o2}, coord[2] = {0, 3};
    bool any = false;
    for (int c = 0; c < 2; ++c) {
      if (cur[c] == nxt[c]) continue;
      const RationalBezierPiece& pc = opiece(cur[c]);
      auto one = [&](int) -> const RationalBezierPiece& { return pc; };
      if (!near_knot(y[static_cast<std::size_t>(coord[c])], 1, one, vwrap ? vper : 0, tol)) return false;
      any = true;
    }
    return any;
  }
};

/// The chain itself (band_chain.hpp), for either model: `pts` ordered (the first contact's
/// parameter the smaller), in the curves' domains, and ending with the order-4 contact's point
/// of placement *order4 when given.
template <class Model>
BandChain chain(const Model& md, const std::vector<ContactPoint>& pts, const std::optional<Placement>& order4,
                const Rational& cell, const CurveSolverOptions& so) {
  BandChain out;
  auto fail = [&](std::string why) { return failed(out, std::move(why)); };
  const int chart = theta_to_chart(pts.front()[4]).chart;
  if (!in_chart(pts, chart)) return fail("the trace crosses a rotation chart's edge");
  // The placement of every point; the order-4 contact's is its own pieces. A margin vertex on
  // a knot (a cell boundary can be one, or a closed curve's seam) takes the placement on the
  // band's side, where the trace goes.
  std::vector<Placement> modes;
  for (std::size_t i = 0; i + (order4 ? 1 : 0) < pts.size(); ++i) modes.push_back(md.placement(pts[i]));
  if (order4) modes.push_back(*order4);
  if (md.on_knot(pts[0])) modes[0] = modes[1];
  for (const Placement& m : modes) {
    if (m.r1 < 0 || m.r2 < 0 || m.o1 < 0 || m.o2 < 0) return fail("a trace point is outside the curves' domains");
    if (!md.valid(m)) return fail("the trace's contacts are more than one knot apart (" + Model::text(m) + ")");
  }
  if (!order4 && !Model::straddles(modes.back())) return fail("the trace ends on one piece of each curve, not at a knot");
  // Runs of one placement: [begin, end) into pts.
  std::vector<std::pair<std::size_t, std::size_t>> runs;
  for (std::size_t i = 0; i < pts.size(); ++i)
    if (runs.empty() || !(modes[i] == modes[runs.back().first])) runs.push_back({i, i + 1});
    else runs.back().second = i + 1;
  for (std::size_t r = 0; r + 1 < runs.size(); ++r)
    if (Model::both_change(modes[runs[r].first], modes[runs[r + 1].first]))
      return fail("the robot's and the obstacle's contacts cross knots at the same trace step");
  int face = -1;
  Rational L;
  if (const std::string w = md.margin_face(pts.front(), cell, &face, &L); !w.empty()) return fail(w);
  // The face's value in the parametrisation the trace continues in (across a seam L and
  // L + period are the same point).
  if (const std::optional<Rational> per = md.period_of(face)) {
    const double n = std::round((pts[1][static_cast<std::size_t>(face)] - L.to_double()) / per->to_double());
    L = L + Rational(static_cast<long>(n)) * *per;
  }
  const int dir = pts[1][static_cast<std::size_t>(face)] > L.to_double() ? 1 : -1;  // the band's side of the face

  constexpr auto step = static_cast<std::size_t>(Model::step);
  ContactPoint joint = pts.front();  // where the next run must start
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const auto [begin, end] = runs[r];
    const Placement& m = modes[begin];
    const bool last = r + 1 == runs.size();
    typename Model::Tuple t = md.tuple(m, chart);
    // The box about the run and its neighbours (the joints lie between them).
    std::array<double, 5> lo, hi;
    lo.fill(INFINITY);
    hi.fill(-INFINITY);
    const std::size_t from = begin > 0 ? begin - 1 : 0, to = std::min(end + 1, pts.size());
    PolySystem<Rational> sys;
    try {
      for (std::size_t i = from; i < to; ++i) {
        const std::array<double, 5> x = md.to_band(t, pts[i], i + 1 == pts.size());
        for (std::size_t c = 0; c < 5; ++c) {
          if (std::isnan(x[c])) continue;
          lo[c] = std::min(lo[c], x[c]);
          hi[c] = std::max(hi[c], x[c]);
        }
      }
      sys = md.build(t, lo, hi);
    } catch (const DomainError& e) {
      return fail(std::string("the band system: ") + e.what());
    }
    for (std::size_t c = 0; c < 5; ++c) {
      if (!(lo[c] <= hi[c])) return fail("the trace gives no range for the band system's " + sys.names[c]);
      const double pad = 0.25 * (hi[c] - lo[c]) + 1e-3 * md.scale(sys, static_cast<int>(c));
      const Dom& nat = sys.box[c];
      Dom d{std::max(nat.first, Rational(lo[c] - pad)), std::min(nat.second, Rational(hi[c] + pad))};
      if (c == step && last) d.first = nat.first;  // the face step = 0: where the contacts merge
      if (!(d.first < d.second)) return fail("the band system's box about the trace is empty in " + sys.names[c]);
      sys.box[c] = d;
    }
    if (r == 0)
      if (const auto cut = md.cut(t, sys, face, L, dir)) sys.conditions.push_back({cut->without_constant_axes(), 1});
    const CurveSolveResult res = solve_narrowed(sys, so, out);
    const std::string where =
        "band box " + std::to_string(r + 1) + " of " + std::to_string(runs.size()) + " (" + Model::text(m) + ")";
    if (const std::string w = stopped(res, so); !w.empty()) return fail(where + ": " + w);
    if (res.edges.size() != 1 || res.vertices.size() != 2 || res.edges[0].closed)
      return fail(where + " holds " + std::to_string(res.edges.size()) + " arc(s) and " + std::to_string(res.vertices.size()) +
                  " end(s), not one arc");
    const CurveEdge& e = res.edges[0];
    if (!e.certified) return fail(where + ": its arc is not certified (" + e.reason + ")");
    for (const CurveVertex& v : res.vertices)
      if (!v.certified) return fail(where + ": an end of its arc is not proved (" + v.reason + ")");
    const ContactPoint pf = md.from_band(t, res.vertices[static_cast<std::size_t>(e.from)].point);
    const ContactPoint pt = md.from_band(t, res.vertices[static_cast<std::size_t>(e.to)].point);
    const bool forward = md.same(pf, joint), backward = md.same(pt, joint);
    if (forward == backward)
      return fail(where + ": its arc does not start at " + (r == 0 ? "the margin vertex" : "the previous box's end"));
    const CurveVertex& exit = res.vertices[static_cast<std::size_t>(forward ? e.to : e.from)];
    const ContactPoint pexit = forward ? pt : pf;
    if (last) {
      const bool on_face = exit.kind == CurveVertexKind::DomainBoundary && exit.box[step][1] <= 0;
      if (order4 && (!on_face || !md.same(pexit, pts.back()))) return fail(where + ": its arc does not end at the order-4 contact");
      if (!order4 && !on_face) return fail(where + ": its arc does not end on the face " + Model::step_face);
      if (!order4) {
        // Both contacts at the knot (step 0 straddling it): the proved end point's placement.
        out.end_tuple = {m.r1, m.r2, m.o1, m.o2, chart};
      }
    } else if (!md.at_knot(pexit, m, modes[runs[r + 1].first])) {
      return fail(where + ": its arc does not end at the knot where the next box's placement starts");
    }
    std::vector<std::vector<double>> xs = e.samples;
    if (!forward) std::reverse(xs.begin(), xs.end());
    for (std::size_t i = (r == 0 ? 0 : 1); i < xs.size(); ++i) out.points.push_back(md.from_band(t, xs[i]));
    joint = pexit;
  }
  return out;
}

}  // namespace

BandChain certify_band_trace(const RigidTwoContactBuilder& builder, int obstacle, const std::vector<ContactPoint>& trace,
                             const CurvatureContact* order4, const Rational& cell, const CurveSolverOptions& so,
                             bool obstacle_cells) {
  BandChain out;
  if (order4 && !order4->certified) return out.why = "the order-4 contact is not certified", out;
  if (trace.size() < 2) return out.why = "the trace has fewer than two points", out;
  const NurbsCurve& robot = builder.robot();
  const NurbsCurve& curve = builder.obstacles().at(static_cast<std::size_t>(obstacle));
  const double P = builder.robot_period().to_double(), ulo = robot.domain_lo().to_double();
  const bool vwrap = builder.obstacle_wraps(obstacle);
  const double vlo = curve.domain_lo().to_double(), vper = (curve.domain_hi() - curve.domain_lo()).to_double();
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
  std::optional<Placement> mode;
  if (order4) {
    pts.push_back({order4->u, order4->v, order4->u, order4->v, order4->q.theta});
    mode = Placement{order4->robot_piece, order4->robot_piece, order4->obstacle.piece, order4->obstacle.piece};
  }
  // lambda at the chain's last point (R S' = lambda D', tangents anti-parallel): the ratio where
  // the step is 0.
  const ContactPoint& zend = pts.back();
  const Vec2 sd = robot.derivatives(zend[0], 1)[1], dd = curve.derivatives(zend[1], 1)[1];
  // The cover's obstacle cells: the same fraction of the obstacle's domain as `cell` of the robot's.
  const Rational ocell = obstacle_cells ? cell / builder.robot_period() * (curve.domain_hi() - curve.domain_lo()) : Rational(0);
  const ParametricModel md{builder, obstacle, P, vper, 1e-9 * std::max(1.0, P), vwrap,
                           -std::hypot(sd[0], sd[1]) / std::hypot(dd[0], dd[1]), ocell};
  out = chain(md, pts, mode, cell, so);
  if (swap)
    for (ContactPoint& y : out.points) y = {y[2], y[3], y[0], y[1], y[4]};
  return out;
}

BandChain certify_implicit_band_trace(const ImplicitContactBuilder& builder, int obstacle,
                                      const std::vector<ContactPoint>& trace, const ImplicitCurvatureContact* order4,
                                      const Rational& cell, const CurveSolverOptions& so) {
  BandChain out;
  if (order4 && !order4->certified) return out.why = "the order-4 contact is not certified", out;
  if (trace.size() < 2) return out.why = "the trace has fewer than two points", out;
  const NurbsCurve& curve = builder.obstacles().at(static_cast<std::size_t>(obstacle));
  const bool vwrap = builder.obstacle_wraps(obstacle);
  const double vlo = curve.domain_lo().to_double(), vper = (curve.domain_hi() - curve.domain_lo()).to_double();
  double e0 = trace.front()[3] - trace.front()[0];
  if (vwrap) e0 = std::remainder(e0, vper);
  if (!(e0 > 0)) return out.why = "the trace's first contact does not have the smaller obstacle parameter", out;
  std::vector<ContactPoint> pts;
  for (ContactPoint y : trace) {
    if (vwrap) y[0] = wrap_to(y[0], vlo, vper), y[3] = wrap_to(y[3], vlo, vper);
    pts.push_back(y);
  }
  std::optional<Placement> mode;
  if (order4) {
    pts.push_back({order4->v, order4->X, order4->Y, order4->v, order4->q.theta});
    mode = Placement{0, 0, order4->obstacle.piece, order4->obstacle.piece};
  }
  const auto& b = builder.robot().box;
  const double size = std::max((b[2] - b[0]).to_double(), (b[3] - b[1]).to_double());
  const ImplicitModel md{builder, obstacle, vper, size, 1e-9 * std::max(1.0, vper), vwrap};
  const Rational h = cell * (curve.domain_hi() - curve.domain_lo());
  return chain(md, pts, mode, h, so);
}

BandChain certify_gap_trace(const RigidTwoContactBuilder& builder, int obstacle, const std::vector<ContactPoint>& trace,
                            const Rational& cell, const CurveSolverOptions& so, bool obstacle_cells) {
  BandChain out;
  auto fail = [&](std::string why) { return failed(out, std::move(why)); };
  if (trace.size() < 3) return fail("the trace has no point between its ends");
  const NurbsCurve& robot = builder.robot();
  const NurbsCurve& curve = builder.obstacles().at(static_cast<std::size_t>(obstacle));
  const double P = builder.robot_period().to_double(), ulo = robot.domain_lo().to_double();
  const bool vwrap = builder.obstacle_wraps(obstacle);
  const double vlo = curve.domain_lo().to_double(), vper = (curve.domain_hi() - curve.domain_lo()).to_double();
  const double tol = 1e-9 * std::max(1.0, P), vtol = 1e-9 * std::max(1.0, vper);
  const ParametricModel md{builder, obstacle, P, vper, tol, vwrap, 0.0, Rational(0)};
  std::vector<ContactPoint> pts;
  for (ContactPoint y : trace) {
    y[0] = wrap_to(y[0], ulo, P);
    y[2] = wrap_to(y[2], ulo, P);
    if (vwrap) y[1] = wrap_to(y[1], vlo, vper), y[3] = wrap_to(y[3], vlo, vper);
    pts.push_back(y);
  }
  // z - y in unwrapped parameters (the short way round each closed curve, and theta's circle).
  auto step = [&](const ContactPoint& y, const ContactPoint& z) {
    ContactPoint d;
    for (std::size_t i = 0; i < 4; ++i)
      d[i] = i % 2 == 0 ? std::remainder(z[i] - y[i], P) : vwrap ? std::remainder(z[i] - y[i], vper) : z[i] - y[i];
    d[4] = wrap_angle(z[4] - y[4]);
    return d;
  };
  // An end given with its contacts in the other order (a margin vertex keeps its own tuple's) is
  // the same configuration: it is put in the order of its neighbour, which the boxes' arcs follow.
  {
    auto swapped = [](const ContactPoint& y) { return ContactPoint{y[2], y[3], y[0], y[1], y[4]}; };
    auto apart = [&](const ContactPoint& y, const ContactPoint& z) {
      const ContactPoint d = step(y, z);
      return std::abs(d[0]) + std::abs(d[1]) + std::abs(d[2]) + std::abs(d[3]);
    };
    for (const auto& [end, next] : {std::pair<std::size_t, std::size_t>{0, 1}, {pts.size() - 1, pts.size() - 2}})
      if (apart(swapped(pts[end]), pts[next]) < apart(pts[end], pts[next])) pts[end] = swapped(pts[end]);
  }
  // The cover's cells (rigid_two_contact.hpp): the robot's, and the obstacle's (one per piece
  // unless obstacle cells are on, then of the same fraction of its domain as `cell` of the robot's).
  const int on = builder.obstacle_piece_count(obstacle);
  const std::vector<detail::CoverCell> rcells =
      detail::cover_cells(builder.robot_piece_count(), [&](int i) -> const RationalBezierPiece& { return builder.robot_piece(i); }, cell);
  const Rational whole = curve.domain_hi() - curve.domain_lo();
  const std::vector<detail::CoverCell> ocells = detail::cover_cells(
      on, [&](int i) -> const RationalBezierPiece& { return builder.obstacle_piece({obstacle, i}); },
      obstacle_cells ? cell / builder.robot_period() * whole : whole);
  const int nr = static_cast<int>(rcells.size()), no = static_cast<int>(ocells.size());
  std::vector<std::size_t> trace_index;
  // Runs of the points between the ends with one rotation chart and one pair of robot cells and
  // of obstacle cells, each a pair the cover leaves out (the ends lie on the faces where the
  // covered boxes' arcs end).
  struct Key {
    int chart, a, b, c, d;
    bool operator==(const Key&) const = default;
  };
  struct Run {
    Key key;
    std::size_t first, last;
  };
  auto key_of = [&](const ContactPoint& y) {
    return Key{theta_to_chart(y[4]).chart, detail::cover_cell_of(rcells, y[0], tol), detail::cover_cell_of(rcells, y[2], tol),
               detail::cover_cell_of(ocells, y[1], vtol), detail::cover_cell_of(ocells, y[3], vtol)};
  };
  auto gap_key = [&](const Key& k) {
    return k.a >= 0 && k.b >= 0 && k.c >= 0 && k.d >= 0 && detail::cover_gap(k.a, k.b, nr, true) &&
           detail::cover_gap(k.c, k.d, no, vwrap);
  };
  // Between consecutive points whose boxes differ (and between an end and its neighbour), the
  // curve may pass through a box that no trace point lies in: two faces crossed in one step, or
  // a short visit. Points interpolated on the straight segment between the two (in unwrapped
  // parameters; not on the curve) name such boxes, in the order the segment meets them. They
  // only choose boxes and pad their obstacle ranges: every box's arc is still solved and joined
  // exactly, so a box guessed wrong refuses the edge, as a missing one did. origin[i]: the trace
  // point that pts[i] is, or follows.
  {
    constexpr int kSteps = 16;
    std::vector<ContactPoint> dense{pts.front()};
    std::vector<std::size_t> origin{0};
    for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
      const ContactPoint& y = pts[i];
      const ContactPoint& z = pts[i + 1];
      // The ends lie on faces: they name no box (no key has chart -1).
      const Key none{-1, -1, -1, -1, -1};
      const Key ky = i > 0 ? key_of(y) : none, kz = i + 2 < pts.size() ? key_of(z) : none;
      if (ky == none || !(ky == kz)) {
        const ContactPoint d = step(y, z);
        Key prev = ky;
        for (int j = 1; j < kSteps; ++j) {
          const double f = static_cast<double>(j) / kSteps;
          ContactPoint w{wrap_to(y[0] + f * d[0], ulo, P), y[1] + f * d[1], wrap_to(y[2] + f * d[2], ulo, P), y[3] + f * d[3],
                         wrap_angle(y[4] + f * d[4])};
          if (vwrap) w[1] = wrap_to(w[1], vlo, vper), w[3] = wrap_to(w[3], vlo, vper);
          const Key k = key_of(w);
          if (!gap_key(k) || prev == k || kz == k) continue;
          dense.push_back(w);
          origin.push_back(i);
          prev = k;
        }
      }
      dense.push_back(z);
      origin.push_back(i + 1);
    }
    pts = std::move(dense);
    trace_index = std::move(origin);
  }
  auto inside = [&](double v) { return v >= ocells.front().lo.to_double() - vtol && v <= ocells.back().hi.to_double() + vtol; };
  std::vector<Run> runs;
  for (std::size_t i = 1; i + 1 < pts.size(); ++i) {
    const Key k = key_of(pts[i]);
    const std::string at = "trace point " + std::to_string(trace_index[i]) + " of " + std::to_string(trace.size());
    if (k.a < 0 || k.b < 0 || k.c < 0 || k.d < 0) {
      // On a face between cells (as the joints of a chain's arcs are): no box of its own; the
      // points on either side name the boxes there.
      if (!inside(pts[i][1]) || !inside(pts[i][3])) return fail(at + " lies outside the obstacle's domain");
      continue;
    }
    if (!gap_key(k)) return fail(at + " lies in a pair of cells the cover solves, not in its gap");
    if (runs.empty() || !(runs.back().key == k)) runs.push_back({k, i, i});
    else runs.back().last = i;
  }
  if (runs.empty()) return fail("no point between the trace's ends lies inside a box of the cover's gap");
  for (std::size_t r = 0; r < runs.size(); ++r)
    for (std::size_t q = 0; q < r; ++q)
      if (runs[q].key == runs[r].key)
        return fail("the trace enters one box of the cover's gap twice (trace points " + std::to_string(trace_index[runs[q].first]) +
                    " and " + std::to_string(trace_index[runs[r].first]) + ")");
  constexpr std::size_t kMaxRuns = 64;
  if (runs.size() > kMaxRuns)
    return fail("the trace passes through " + std::to_string(runs.size()) + " boxes of the cover's gap (at most " +
                std::to_string(kMaxRuns) + ")");
  // v moved by the period to lie next to cell g (a wrapping curve).
  auto near = [&](double v, const detail::CoverCell& g) {
    if (!vwrap) return v;
    const double mid = 0.5 * (g.lo.to_double() + g.hi.to_double());
    return v - vper * std::round((v - mid) / vper);
  };
  auto point = [&](int chart, const std::vector<double>& x) {
    return ContactPoint{x[0], x[1], x[2], x[3], chart_to_theta(chart, x[4])};
  };
  ContactPoint joint = pts.front();
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const Run& run = runs[r];
    const bool last = r + 1 == runs.size();
    const detail::CoverCell& k1 = rcells[static_cast<std::size_t>(run.key.a)];
    const detail::CoverCell& k2 = rcells[static_cast<std::size_t>(run.key.b)];
    const detail::CoverCell& g1 = ocells[static_cast<std::size_t>(run.key.c)];
    const detail::CoverCell& g2 = ocells[static_cast<std::size_t>(run.key.d)];
    // The obstacle contacts' ranges over the run and the trace points on either side of it,
    // padded by a quarter of the gap between them and clipped to the cells.
    double lo1 = INFINITY, hi1 = -INFINITY, lo2 = INFINITY, hi2 = -INFINITY;
    for (std::size_t i = run.first - 1; i <= run.last + 1; ++i) {
      const double v1 = near(pts[i][1], g1), v2 = near(pts[i][3], g2);
      lo1 = std::min(lo1, v1), hi1 = std::max(hi1, v1), lo2 = std::min(lo2, v2), hi2 = std::max(hi2, v2);
    }
    double gap = std::max(lo2 - hi1, lo1 - hi2);
    if (vwrap) {
      // Two arcs of the circle: apart when the gaps on both sides and the arcs make up the period.
      auto up = [&](double d) { return d - vper * std::floor(d / vper); };
      const double ga = up(lo2 - hi1), gb = up(lo1 - hi2);
      gap = std::abs(ga + gb + (hi1 - lo1) + (hi2 - lo2) - vper) <= vtol ? std::min(ga, gb) : -1;
    }
    const std::string where = "gap box " + std::to_string(r + 1) + " of " + std::to_string(runs.size());
    if (!(gap > 1e-6 * std::max(1.0, vper)))
      return fail(where + ": the obstacle contacts' ranges are not apart (a gap of " + std::to_string(gap) + ")");
    const double pad = 0.25 * gap;
    auto span = [&](const detail::CoverCell& g, double lo, double hi) {
      return std::vector<Rational>{std::max(g.lo, Rational(lo - pad)), std::min(g.hi, Rational(hi + pad))};
    };
    TwoContactTuple t{k1.piece, {obstacle, g1.piece}, k2.piece, {obstacle, g2.piece}, run.key.chart,
                      {k1.lo, k1.hi}, {k2.lo, k2.hi}, span(g1, lo1, hi1), span(g2, lo2, hi2)};
    const std::string box = "the " + where + " " + to_string(t);
    PolySystem<Rational> sys;
    try {
      if (builder.touches_diagonal(t)) return fail(box + " meets the diagonal family");
      sys = builder.build(t);
    } catch (const DomainError& e) {
      return fail(box + ": " + e.what());
    }
    // The rotation about the run: the chart parameter's range over the run and the points on
    // either side of it (clipped to the chart, whose edges the arcs cross), padded like the band
    // chain's boxes. (Narrowing the robot cells the same way made the peg's two solves stop
    // at the 20,000-box cap: its robot contacts do not move.)
    if (sys.names.size() == 5 && sys.names[4] == "s") {
      double slo = INFINITY, shi = -INFINITY;
      const double off = run.key.chart == 1 ? std::numbers::pi : 0.0;
      for (std::size_t i = run.first - 1; i <= run.last + 1; ++i) {
        const double sv = std::clamp(std::tan(0.5 * wrap_angle(pts[i][4] - off)), -1.0, 1.0);
        slo = std::min(slo, sv), shi = std::max(shi, sv);
      }
      const double pad = 0.25 * (shi - slo) + 2e-3;
      Dom& d = sys.box[4];
      d = {std::max(d.first, Rational(slo - pad)), std::min(d.second, Rational(shi + pad))};
      if (!(d.first < d.second)) return fail(box + ": the trace's rotation lies outside the box's chart");
    }
    const CurveSolveResult res = solve_narrowed(sys, so, out);
    if (const std::string w = stopped(res, so); !w.empty()) return fail(box + ": " + w);
    // The one arc that starts at the joint (the margin vertex, or the previous box's end).
    const CurveEdge* arc = nullptr;
    bool forward = true;
    for (const CurveEdge& e : res.edges) {
      if (e.closed) continue;
      const bool f = md.same(point(run.key.chart, res.vertices[static_cast<std::size_t>(e.from)].point), joint);
      const bool b = md.same(point(run.key.chart, res.vertices[static_cast<std::size_t>(e.to)].point), joint);
      if (!f && !b) continue;
      if (arc || (f && b)) return fail(box + ": more than one arc end lies at " + (r == 0 ? "the margin vertex" : "the previous box's end"));
      arc = &e, forward = f;
    }
    if (!arc)
      return fail(box + " holds " + std::to_string(res.edges.size()) + " arc(s), none from " +
                  (r == 0 ? "the margin vertex" : "the previous box's end"));
    if (!arc->certified) return fail(box + ": its arc is not certified (" + arc->reason + ")");
    for (const int v : {arc->from, arc->to})
      if (!res.vertices[static_cast<std::size_t>(v)].certified)
        return fail(box + ": an end of its arc is not proved (" + res.vertices[static_cast<std::size_t>(v)].reason + ")");
    const ContactPoint exit = point(run.key.chart, res.vertices[static_cast<std::size_t>(forward ? arc->to : arc->from)].point);
    if (last && !md.same(exit, pts.back())) return fail(box + ": its arc does not end at the margin vertex");
    std::vector<std::vector<double>> xs = arc->samples;
    if (!forward) std::reverse(xs.begin(), xs.end());
    for (std::size_t i = (r == 0 ? 0 : 1); i < xs.size(); ++i) out.points.push_back(point(run.key.chart, xs[i]));
    joint = exit;
  }
  return out;
}

}  // namespace kc
