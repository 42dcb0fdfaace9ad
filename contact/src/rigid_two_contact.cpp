#include "kcontact/contact/rigid_two_contact.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <map>
#include <numbers>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <mpfr.h>

#include "kcontact/bezier/bernstein_poly.hpp"
#include "kcontact/bezier/rotation.hpp"
#include "kcontact/contact/cover_cells.hpp"
#include "kcontact/kernel/error.hpp"
#include "kcontact/kernel/interval.hpp"
#include "convex_prune.hpp"
#include "pair_signature.hpp"
#include "piece_polys.hpp"

namespace kc {
namespace {

using detail::PiecePolys;
using detail::piece_polys;
using detail::times_weight;
using detail::trim_degrees;
using RPoly = BernsteinPoly<Rational>;

// The pruning tests' arithmetic (proofs/rigid_two_contact.md section 3): lengths as outward
// rounded intervals from exact rationals; angles as doubles with a proved error bound far below
// the slack every arc test adds.

/// atan2(y, x) correctly rounded to nearest (MPFR): error <= ulp(pi) / 2 < 2.3e-16.
double atan2_rn(double y, double x) {
  mpfr_t a, b, r;
  mpfr_inits2(53, a, b, r, static_cast<mpfr_ptr>(nullptr));
  mpfr_set_d(a, y, MPFR_RNDN);
  mpfr_set_d(b, x, MPFR_RNDN);
  mpfr_atan2(r, a, b, MPFR_RNDN);
  const double v = mpfr_get_d(r, MPFR_RNDN);
  mpfr_clears(a, b, r, static_cast<mpfr_ptr>(nullptr));
  return v;
}

/// An upper bound of asin(x), x in [0, 1] (MPFR, rounded up).
double asin_up(double x) {
  mpfr_t a, r;
  mpfr_inits2(53, a, r, static_cast<mpfr_ptr>(nullptr));
  mpfr_set_d(a, x, MPFR_RNDU);
  mpfr_asin(r, a, MPFR_RNDU);
  const double v = mpfr_get_d(r, MPFR_RNDU);
  mpfr_clears(a, r, static_cast<mpfr_ptr>(nullptr));
  return v;
}

/// The direction of an exact vector as a double angle within 4e-16 of the true one (components
/// rounded to nearest: relative 2^-53, so at most asin(2^-53) in angle; atan2 half an ulp of pi), or nullopt when the vector is 0 or its double image is out of range (overflow,
/// or both components below 1e-290, where the relative rounding error is not bounded).
std::optional<double> direction_of(const Rational& x, const Rational& y) {
  if (x.is_zero() && y.is_zero()) return std::nullopt;
  const double dx = x.to_double(), dy = y.to_double();  // each within half an ulp (relative 2^-53)
  if (!std::isfinite(dx) || !std::isfinite(dy) || std::max(std::abs(dx), std::abs(dy)) < 1e-290) return std::nullopt;
  return atan2_rn(dy, dx);
}

/// A disc containing a Bezier piece (its control points, projected; the convex-hull property of
/// rational Bezier pieces with positive weights): exact centre, radius rounded up.
struct Disc {
  Rational cx, cy;
  double r = 0;
};

Disc bounding_disc(const RationalBezierPiece& piece) {
  std::vector<std::array<Rational, 2>> pts;
  for (const auto& h : piece.hpoints) pts.push_back({h[0] / h[2], h[1] / h[2]});
  Rational xmin = pts.front()[0], xmax = xmin, ymin = pts.front()[1], ymax = ymin;
  for (const auto& q : pts) {
    xmin = std::min(xmin, q[0]), xmax = std::max(xmax, q[0]);
    ymin = std::min(ymin, q[1]), ymax = std::max(ymax, q[1]);
  }
  Disc d;
  d.cx = (xmin + xmax) / Rational(2);
  d.cy = (ymin + ymax) / Rational(2);
  Rational r2(0);
  for (const auto& q : pts) r2 = std::max(r2, (q[0] - d.cx) * (q[0] - d.cx) + (q[1] - d.cy) * (q[1] - d.cy));
  d.r = sqrt(Interval(r2)).upper();
  return d;
}

/// An arc of angles: centre and half-width (half-width >= pi: every angle).
struct Arc {
  double mid = 0, half = 4;
  bool full() const { return half >= std::numbers::pi; }
};

/// Added to every arc's half-width and to every comparison: covers the angles' error (4e-16
/// each) and the few double operations on angles in [-4 pi, 4 pi] (each within
/// ulp(4 pi) = 1.8e-15), at most a few times 1e-14 in all (proofs/rigid_two_contact.md).
constexpr double kAngleSlack = 1e-7;

/// The directions of a set of exact vectors: an arc containing them when they lie in an open
/// half-plane (every vector non-zero), else the full circle.
Arc direction_arc(const std::vector<std::array<Rational, 2>>& vs) {
  std::vector<double> ang;
  for (const auto& v : vs) {
    const auto a = direction_of(v[0], v[1]);
    if (!a) return {};
    ang.push_back(*a);
  }
  if (ang.empty()) return {};
  std::sort(ang.begin(), ang.end());
  // The largest gap between consecutive angles (cyclically); the arc is its complement.
  double gap = ang.front() + 2 * std::numbers::pi - ang.back();
  std::size_t after = 0;  // the arc starts at ang[after]
  for (std::size_t i = 1; i < ang.size(); ++i)
    if (ang[i] - ang[i - 1] > gap) gap = ang[i] - ang[i - 1], after = i;
  const double width = 2 * std::numbers::pi - gap;
  if (width >= std::numbers::pi - 1e-6) return {};
  Arc a;
  a.half = 0.5 * width + kAngleSlack;
  a.mid = ang[after] + 0.5 * width;
  return a;
}

/// Tangent directions of a piece: the hodograph's (or the quotient-rule numerator's) Bernstein
/// coefficients, whose cone contains every tangent of the piece.
Arc tangent_arc(const PiecePolys& p) {
  // dx and dy may have different degrees after trim_degrees (or one may be constant): bring both
  // to the common layout by adding the other times 0 (exact).
  const RPoly x = p.dx + p.dy.scale(Rational(0)), y = p.dy + p.dx.scale(Rational(0));
  if (x.coefficients().size() != y.coefficients().size()) return {};
  std::vector<std::array<Rational, 2>> vs;
  for (std::size_t i = 0; i < x.coefficients().size(); ++i) vs.push_back({x.coefficients()[i], y.coefficients()[i]});
  return direction_arc(vs);
}

double wrap_pi(double a) {
  a = std::fmod(a, 2 * std::numbers::pi);
  if (a > std::numbers::pi) a -= 2 * std::numbers::pi;
  if (a < -std::numbers::pi) a += 2 * std::numbers::pi;
  return a;
}

/// Arcs a - b (angles alpha - beta) and a + constant.
Arc arc_difference(const Arc& a, const Arc& b) {
  if (a.full() || b.full()) return {};
  return {wrap_pi(a.mid - b.mid), a.half + b.half};
}

bool arcs_meet(const Arc& a, const Arc& b) {
  if (a.full() || b.full()) return true;
  return std::abs(wrap_pi(a.mid - b.mid)) <= a.half + b.half + kAngleSlack;
}

/// |p - q| of the discs' centres, enclosed.
Interval centre_distance(const Disc& p, const Disc& q) {
  const Rational dx = p.cx - q.cx, dy = p.cy - q.cy;
  return sqrt(Interval(dx * dx + dy * dy));
}

/// Directions of p - q for p, q in two discs (full when the discs may overlap): the centres'
/// direction +- asin((r_p + r_q) / |c_p - c_q|), rounded up.
Arc chord_arc(const Disc& p, const Disc& q) {
  const Interval d = centre_distance(p, q), r = Interval(p.r) + Interval(q.r);
  if (!(d.lower() > r.upper())) return {};
  const auto mid = direction_of(p.cx - q.cx, p.cy - q.cy);
  const double ratio = (r / d).upper();
  if (!mid || !(ratio < 1)) return {};
  return {*mid, asin_up(ratio) + kAngleSlack};
}

/// Bounds [lower, upper] of |p - q| for p, q in two discs (outward rounded).
std::array<double, 2> chord_length(const Disc& p, const Disc& q) {
  const Interval d = centre_distance(p, q), r = Interval(p.r) + Interval(q.r);
  return {std::max(0.0, (d - r).lower()), (d + r).upper()};
}

void check_curve(const NurbsCurve& c, const std::string& name) { detail::check_curve(c, "rigid 2-contact: " + name); }

}  // namespace

std::string to_string(const TwoContactTuple& t) {
  return "(robot piece " + std::to_string(t.robot_piece_1) + ", obstacle " + std::to_string(t.obstacle_1.curve) +
         " piece " + std::to_string(t.obstacle_1.piece) + ", robot piece " + std::to_string(t.robot_piece_2) +
         ", obstacle " + std::to_string(t.obstacle_2.curve) + " piece " + std::to_string(t.obstacle_2.piece) +
         ", chart " + std::to_string(t.chart) +
         (t.u1_span.size() == 2 ? ", u1 in [" + format_rational(t.u1_span[0]) + ", " + format_rational(t.u1_span[1]) + "]" : "") +
         (t.u2_span.size() == 2 ? ", u2 in [" + format_rational(t.u2_span[0]) + ", " + format_rational(t.u2_span[1]) + "]" : "") +
         (t.v1_span.size() == 2 ? ", v1 in [" + format_rational(t.v1_span[0]) + ", " + format_rational(t.v1_span[1]) + "]" : "") +
         (t.v2_span.size() == 2 ? ", v2 in [" + format_rational(t.v2_span[0]) + ", " + format_rational(t.v2_span[1]) + "]" : "") +
         ")";
}

RigidTwoContactBuilder::RigidTwoContactBuilder(NurbsCurve robot, std::vector<NurbsCurve> obstacles)
    : robot_(std::move(robot)), obstacles_(std::move(obstacles)) {
  check_curve(robot_, "robot");
  if (!robot_.closed()) throw DomainError("rigid 2-contact: the robot curve must be closed");
  if (!(robot_.signed_area() > 0))
    throw DomainError("rigid 2-contact: the robot curve must run counter-clockwise (signed area > 0)");
  robot_pieces_ = robot_.bezier_pieces();
  for (std::size_t k = 0; k < obstacles_.size(); ++k) {
    check_curve(obstacles_[k], "obstacles[" + std::to_string(k) + "]");
    obstacle_pieces_.push_back(obstacles_[k].bezier_pieces());
    const NurbsCurve& o = obstacles_[k];
    obstacle_wraps_.push_back(o.closed() ||
                              o.evaluate_as<Rational>(o.domain_lo()) == o.evaluate_as<Rational>(o.domain_hi()));
  }
  convexity_ = std::make_shared<detail::LazyConvexity>();
}

const detail::LazyConvexity& RigidTwoContactBuilder::convexity() const {
  convexity_->fill(&robot_pieces_, obstacle_pieces_, obstacle_wraps_);
  return *convexity_;
}

bool RigidTwoContactBuilder::robot_strictly_convex() const { return convexity().robot_strictly_convex; }

bool RigidTwoContactBuilder::convex_wall(const ObstaclePieceRef& a, const ObstaclePieceRef& b) const {
  obstacle_piece(a);
  obstacle_piece(b);
  const detail::LazyConvexity& cv = convexity();
  const auto& la = cv.lines[static_cast<std::size_t>(a.curve)][static_cast<std::size_t>(a.piece)];
  const auto& lb = cv.lines[static_cast<std::size_t>(b.curve)][static_cast<std::size_t>(b.piece)];
  if (!la.empty() && !lb.empty() && detail::same_line(la, lb)) return true;
  if (a.curve != b.curve) return false;
  const detail::ConvexArcs& arcs = cv.arcs[static_cast<std::size_t>(a.curve)];
  return arcs.whole_curve_convex() || arcs.convex_run(a.piece, b.piece);
}

int RigidTwoContactBuilder::obstacle_piece_count(int curve) const {
  if (curve < 0 || curve >= obstacle_count())
    throw DomainError("rigid 2-contact: obstacle " + std::to_string(curve) + " does not exist (" +
                      std::to_string(obstacle_count()) + " obstacles)");
  return static_cast<int>(obstacle_pieces_[static_cast<std::size_t>(curve)].size());
}

bool RigidTwoContactBuilder::obstacle_wraps(int curve) const {
  (void)obstacle_piece_count(curve);
  return obstacle_wraps_[static_cast<std::size_t>(curve)];
}

const RationalBezierPiece& RigidTwoContactBuilder::robot_piece(int i) const {
  if (i < 0 || i >= robot_piece_count())
    throw DomainError("rigid 2-contact: robot piece " + std::to_string(i) + " does not exist (the robot has " +
                      std::to_string(robot_piece_count()) + " pieces)");
  return robot_pieces_[static_cast<std::size_t>(i)];
}

const RationalBezierPiece& RigidTwoContactBuilder::obstacle_piece(const ObstaclePieceRef& ref) const {
  const int n = obstacle_piece_count(ref.curve);
  if (ref.piece < 0 || ref.piece >= n)
    throw DomainError("rigid 2-contact: obstacle " + std::to_string(ref.curve) + " piece " + std::to_string(ref.piece) +
                      " does not exist (it has " + std::to_string(n) + " pieces)");
  return obstacle_pieces_[static_cast<std::size_t>(ref.curve)][static_cast<std::size_t>(ref.piece)];
}

bool RigidTwoContactBuilder::is_diagonal(const TwoContactTuple& t) {
  return t.robot_piece_1 == t.robot_piece_2 && t.obstacle_1 == t.obstacle_2;
}

bool RigidTwoContactBuilder::pair_signatures_exclude(const TwoContactTuple& t, std::size_t max_quadruples,
                                                     std::size_t* quadruples) const {
  check_tuple(t);
  const RationalBezierPiece& o1 = obstacle_piece(t.obstacle_1);
  const RationalBezierPiece& o2 = obstacle_piece(t.obstacle_2);
  detail::PairSignatureStats st;
  const bool out = detail::pair_signatures_exclude(robot_piece(t.robot_piece_1), span(t, 1), robot_piece(t.robot_piece_2),
                                                   span(t, 2), o1, obstacle_span(t, 1), o2, obstacle_span(t, 2), max_quadruples, &st);
  if (quadruples) *quadruples += st.quadruples;
  return out;
}

std::array<Rational, 2> RigidTwoContactBuilder::span(const TwoContactTuple& t, int contact) const {
  const RationalBezierPiece& p = robot_piece(contact == 1 ? t.robot_piece_1 : t.robot_piece_2);
  const std::vector<Rational>& sp = contact == 1 ? t.u1_span : t.u2_span;
  if (sp.empty()) return {p.u0, p.u1};
  return {sp[0], sp[1]};
}

std::array<Rational, 2> RigidTwoContactBuilder::obstacle_span(const TwoContactTuple& t, int contact) const {
  const RationalBezierPiece& p = obstacle_piece(contact == 1 ? t.obstacle_1 : t.obstacle_2);
  const std::vector<Rational>& sp = contact == 1 ? t.v1_span : t.v2_span;
  if (sp.empty()) return {p.u0, p.u1};
  return {sp[0], sp[1]};
}

bool RigidTwoContactBuilder::touches_diagonal(const TwoContactTuple& t) const {
  check_tuple(t);
  if (t.obstacle_1.curve != t.obstacle_2.curve) return false;
  const NurbsCurve& oc = obstacles_[static_cast<std::size_t>(t.obstacle_1.curve)];
  // x2 - x1 + m Q takes the value 0 on the ranges for some m (m != 0 only across a seam).
  auto meets = [](const Rational& lo1, const Rational& hi1, const Rational& lo2, const Rational& hi2,
                  const Rational& period, bool closed) {
    for (int m = -1; m <= 1; ++m) {
      if (m != 0 && !closed) continue;
      const Rational lo = lo2 - hi1 + Rational(m) * period, hi = hi2 - lo1 + Rational(m) * period;
      if (!(lo > Rational(0)) && !(hi < Rational(0))) return true;
    }
    return false;
  };
  // An open curve whose two ends coincide (a loop with a corner) wraps like a closed one: there
  // D(v1) = D(v2) with v1, v2 at opposite ends.
  const auto va = obstacle_span(t, 1), vb = obstacle_span(t, 2);
  if (!meets(va[0], va[1], vb[0], vb[1], oc.domain_hi() - oc.domain_lo(),
             obstacle_wraps_[static_cast<std::size_t>(t.obstacle_1.curve)]))
    return false;
  const auto a = span(t, 1), b = span(t, 2);
  return meets(a[0], a[1], b[0], b[1], robot_period(), true);
}

namespace {

/// The pairs (r, c) of rows x cols with ok(r, c), as rectangles [r0, r1] x [c0, c1] of cell
/// indices: each row's admissible columns in runs of consecutive cells, consecutive rows with
/// the same runs merged.
template <class Ok>
std::vector<std::array<int, 4>> merged_rectangles(const std::vector<int>& rows, const std::vector<int>& cols, const Ok& ok) {
  std::vector<std::array<int, 4>> out;
  std::vector<std::pair<int, int>> prev_runs;
  int row_lo = -1, row_hi = -1;
  auto flush = [&]() {
    if (row_lo < 0) return;
    for (const auto& [c0, c1] : prev_runs) out.push_back({row_lo, row_hi, c0, c1});
  };
  for (const int r : rows) {
    std::vector<std::pair<int, int>> runs;
    for (const int c : cols) {
      if (!ok(r, c)) continue;
      if (!runs.empty() && runs.back().second == c - 1)
        runs.back().second = c;
      else
        runs.push_back({c, c});
    }
    if (row_lo >= 0 && row_hi == r - 1 && runs == prev_runs) {
      row_hi = r;
      continue;
    }
    flush();
    prev_runs = std::move(runs);
    row_lo = row_hi = r;
  }
  flush();
  return out;
}

}  // namespace

std::vector<TwoContactTuple> RigidTwoContactBuilder::diagonal_cover(const TwoContactTuple& t, const Rational& cell_width,
                                                                    const Rational& obstacle_cell_fraction) const {
  if (!(cell_width > Rational(0))) throw DomainError("rigid 2-contact: the diagonal cell width must be > 0");
  if (obstacle_cell_fraction < Rational(0))
    throw DomainError("rigid 2-contact: the diagonal cover's obstacle cell fraction must be >= 0");
  if (!touches_diagonal(t)) return {t};
  if (!t.u1_span.empty() || !t.u2_span.empty() || !t.v1_span.empty() || !t.v2_span.empty())
    throw DomainError("rigid 2-contact " + to_string(t) + ": diagonal_cover takes whole pieces");
  // Cells of the whole robot domain, piece by piece (global, cyclic order).
  const std::vector<detail::CoverCell> cells =
      detail::cover_cells(robot_piece_count(), [&](int i) -> const RationalBezierPiece& { return robot_piece(i); }, cell_width);
  const int n = static_cast<int>(cells.size());
  const bool same = is_diagonal(t);
  const std::vector<int> A = detail::cells_of_piece(cells, t.robot_piece_1), B = detail::cells_of_piece(cells, t.robot_piece_2);
  std::vector<TwoContactTuple> out;
  auto span_of = [](const std::vector<detail::CoverCell>& cs, int lo, int hi) {
    return std::vector<Rational>{cs[static_cast<std::size_t>(lo)].lo, cs[static_cast<std::size_t>(hi)].hi};
  };
  // The robot contacts apart: pairs of cells (c1, c2) neither equal nor adjacent.
  for (const auto& r : merged_rectangles(A, B, [&](int c1, int c2) {
         return detail::cover_distance(c1, c2, n, true) >= 2 && (!same || c2 > c1);
       })) {
    TwoContactTuple s = t;
    s.u1_span = span_of(cells, r[0], r[1]);
    s.u2_span = span_of(cells, r[2], r[3]);
    out.push_back(std::move(s));
  }
  // The robot contacts near, the obstacle contacts apart: each pair of robot cells at most one
  // apart (c1 <= c2 for the same pieces: the swapped pair is the same configurations) with the
  // pairs of obstacle cells neither equal nor adjacent (d1 < d2 when c1 = c2 as well).
  if (obstacle_cell_fraction > Rational(0)) {
    const int k = t.obstacle_1.curve;
    const NurbsCurve& oc = obstacles_[static_cast<std::size_t>(k)];
    const std::vector<detail::CoverCell> ocells = detail::cover_cells(
        obstacle_piece_count(k), [&](int i) -> const RationalBezierPiece& { return obstacle_piece({k, i}); },
        obstacle_cell_fraction * (oc.domain_hi() - oc.domain_lo()));
    const int no = static_cast<int>(ocells.size());
    const bool wraps = obstacle_wraps_[static_cast<std::size_t>(k)];
    const std::vector<int> C = detail::cells_of_piece(ocells, t.obstacle_1.piece), D = detail::cells_of_piece(ocells, t.obstacle_2.piece);
    for (const int c1 : A)
      for (const int c2 : B) {
        if (detail::cover_distance(c1, c2, n, true) > 1 || (same && c2 < c1)) continue;
        for (const auto& r : merged_rectangles(C, D, [&](int d1, int d2) {
               return detail::cover_distance(d1, d2, no, wraps) >= 2 && (!same || c1 != c2 || d2 > d1);
             })) {
          TwoContactTuple s = t;
          s.u1_span = span_of(cells, c1, c1);
          s.u2_span = span_of(cells, c2, c2);
          s.v1_span = span_of(ocells, r[0], r[1]);
          s.v2_span = span_of(ocells, r[2], r[3]);
          out.push_back(std::move(s));
        }
      }
  }
  for (const auto& s : out)
    if (touches_diagonal(s))
      throw DomainError("rigid 2-contact " + to_string(s) + ": internal error: a diagonal cover box meets the diagonal");
  return out;
}

void RigidTwoContactBuilder::check_tuple(const TwoContactTuple& t) const {
  if (t.chart != 0 && t.chart != 1)
    throw DomainError("rigid 2-contact " + to_string(t) + ": the chart must be 0 or 1");
  try {
    (void)robot_piece(t.robot_piece_1);
    (void)robot_piece(t.robot_piece_2);
    (void)obstacle_piece(t.obstacle_1);
    (void)obstacle_piece(t.obstacle_2);
  } catch (const DomainError& e) {
    throw DomainError(std::string(e.what()) + " in tuple " + to_string(t));
  }
  for (int c = 1; c <= 2; ++c)
    for (const bool robot : {true, false}) {
      const std::vector<Rational>& sp = robot ? (c == 1 ? t.u1_span : t.u2_span) : (c == 1 ? t.v1_span : t.v2_span);
      if (sp.empty()) continue;
      const RationalBezierPiece& p =
          robot ? robot_piece(c == 1 ? t.robot_piece_1 : t.robot_piece_2) : obstacle_piece(c == 1 ? t.obstacle_1 : t.obstacle_2);
      if (sp.size() != 2 || !(sp[0] < sp[1]) || sp[0] < p.u0 || sp[1] > p.u1)
        throw DomainError("rigid 2-contact " + to_string(t) + ": the " + (robot ? "u" : "v") + std::to_string(c) +
                          " span must be a non-empty sub-range of its piece");
    }
}

PolySystem<Rational> RigidTwoContactBuilder::build(const TwoContactTuple& t) const {
  if (touches_diagonal(t))
    throw DomainError("rigid 2-contact " + to_string(t) +
                      ": the box meets the 2-dimensional diagonal family u1 = u2, v1 = v2 (F1 = 0); cover it with "
                      "diagonal_cover (DESIGN.md section 3)");
  PolySystem<Rational> sys = build_rigid({{t.robot_piece_1, t.obstacle_1}, {t.robot_piece_2, t.obstacle_2}}, t.chart);
  // A diagonal cover's sub-box: the same polynomials on the parameters' sub-ranges.
  if (!t.u1_span.empty() || !t.u2_span.empty() || !t.v1_span.empty() || !t.v2_span.empty()) {
    const auto a1 = span(t, 1), a2 = span(t, 2), b1 = obstacle_span(t, 1), b2 = obstacle_span(t, 2);
    sys.box[kU1] = {a1[0], a1[1]};
    sys.box[kU2] = {a2[0], a2[1]};
    sys.box[kV1] = {b1[0], b1[1]};
    sys.box[kV2] = {b2[0], b2[1]};
    restrict_to_own_box(sys);
  }
  check_system(sys);
  return sys;
}

PolySystem<Rational> RigidTwoContactBuilder::build_theta_extreme(const TwoContactTuple& t) const {
  PolySystem<Rational> sys = build(t);
  const PiecePolys d1 = piece_polys(obstacle_piece(t.obstacle_1), kV1), d2 = piece_polys(obstacle_piece(t.obstacle_2), kV2);
  RPoly g = (d1.dx * d2.dy - d1.dy * d2.dx).without_constant_axes();
  if (g.sign() == Sign3::Zero)
    throw DomainError("rigid 2-contact " + to_string(t) +
                      ": the two obstacle pieces are parallel straight segments (every point of the curve is theta-extreme)");
  sys.equations.push_back(std::move(g));
  check_system(sys);
  return sys;
}

std::vector<std::array<Rational, 2>> RigidTwoContactBuilder::rotation_ranges(int rpiece, const ObstaclePieceRef& obstacle,
                                                                             int chart, const Rational& cell,
                                                                             std::size_t max_boxes) const {
  if (chart != 0 && chart != 1) throw DomainError("rigid contact: the chart must be 0 or 1");
  if (!(cell > Rational(0))) throw DomainError("rigid contact: the rotation cell must be > 0");
  const RationalBezierPiece& rp = robot_piece(rpiece);
  const RationalBezierPiece& op = obstacle_piece(obstacle);
  const PiecePolys si = piece_polys(rp, 0), di = piece_polys(op, 1);
  const auto rot = rotation_polys<Rational>(chart, 2);
  const RPoly tx = rot[0] * si.dx - rot[1] * si.dy, ty = rot[1] * si.dx + rot[0] * si.dy;
  using IPoly = BernsteinPoly<Interval>;
  struct Box {
    std::array<std::pair<Rational, Rational>, 3> b;
    IPoly f, dot;
  };
  std::vector<Box> stack;
  stack.push_back({{{{rp.u0, rp.u1}, {op.u0, op.u1}, {Rational(-1), Rational(1)}}},
                   (tx * di.dy - ty * di.dx).cast<Interval>(),
                   (tx * di.dx + ty * di.dy).cast<Interval>()});
  const double w[3] = {(rp.u1 - rp.u0).to_double(), (op.u1 - op.u0).to_double(), 2.0};
  std::vector<std::array<Rational, 2>> feasible;
  std::size_t count = 0;
  while (!stack.empty()) {
    Box bx = std::move(stack.back());
    stack.pop_back();
    const Sign3 fs = bx.f.sign();
    if (fs == Sign3::Positive || fs == Sign3::Negative) continue;  // no tangency
    const auto dr = bx.dot.range();
    if (lower_of(dr.lo) >= 0) continue;  // dot >= 0 everywhere: parallel tangents only
    const auto& sb = bx.b[2];
    if (++count > max_boxes || !(sb.second - sb.first > Rational(2) * cell)) {
      feasible.push_back({sb.first, sb.second});
      continue;
    }
    // Split s while it is the widest relative side, else the widest of u, v.
    int var = 2;
    double best = (sb.second - sb.first).to_double() / w[2];
    for (int j = 0; j < 2; ++j) {
      const double r = (bx.b[static_cast<std::size_t>(j)].second - bx.b[static_cast<std::size_t>(j)].first).to_double() / w[j];
      if (r > 2 * best) best = r, var = j;
    }
    const auto& bv = bx.b[static_cast<std::size_t>(var)];
    const Rational mid = (bv.first + bv.second) / Rational(2);
    Box lo = bx, hi = std::move(bx);
    lo.b[static_cast<std::size_t>(var)].second = mid;
    hi.b[static_cast<std::size_t>(var)].first = mid;
    for (auto [l, h] : {std::pair<IPoly*, IPoly*>{&lo.f, &hi.f}, std::pair<IPoly*, IPoly*>{&lo.dot, &hi.dot}}) {
      if (!l->depends_on(var)) continue;
      auto parts = l->subdivide(var, mid);
      *l = std::move(parts.first);
      *h = std::move(parts.second);
    }
    stack.push_back(std::move(hi));
    stack.push_back(std::move(lo));
  }
  // Merge into sorted disjoint intervals.
  std::sort(feasible.begin(), feasible.end(), [](const auto& a, const auto& b) { return a[0] < b[0]; });
  std::vector<std::array<Rational, 2>> out;
  for (const auto& r : feasible) {
    if (!out.empty() && !(r[0] > out.back()[1])) {
      if (r[1] > out.back()[1]) out.back()[1] = r[1];
    } else {
      out.push_back(r);
    }
  }
  return out;
}

bool RigidTwoContactBuilder::ranges_meet(const std::vector<std::array<Rational, 2>>& a,
                                         const std::vector<std::array<Rational, 2>>& b) {
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (!(a[i][0] > b[j][1]) && !(b[j][0] > a[i][1])) return true;
    if (a[i][1] < b[j][1]) ++i;
    else ++j;
  }
  return false;
}

PolySystem<Rational> RigidTwoContactBuilder::build_rigid(const std::vector<RigidContactRef>& contacts, int chart) const {
  const int k = static_cast<int>(contacts.size());
  if (k < 2) throw DomainError("rigid contact system: at least two contacts are needed");
  if (chart != 0 && chart != 1) throw DomainError("rigid contact system: the chart must be 0 or 1");
  PolySystem<Rational> sys;
  std::vector<PiecePolys> sp, dp;
  for (int i = 0; i < k; ++i) {
    const RationalBezierPiece& rp = robot_piece(contacts[static_cast<std::size_t>(i)].robot_piece);
    const RationalBezierPiece& op = obstacle_piece(contacts[static_cast<std::size_t>(i)].obstacle);
    sys.names.push_back("u" + std::to_string(i + 1));
    sys.names.push_back("v" + std::to_string(i + 1));
    sys.box.push_back({rp.u0, rp.u1});
    sys.box.push_back({op.u0, op.u1});
    sp.push_back(piece_polys(rp, 2 * i));
    dp.push_back(piece_polys(op, 2 * i + 1));
  }
  const int s_var = 2 * k;
  sys.names.push_back("s");
  sys.box.push_back({Rational(-1), Rational(1)});
  const auto rot = rotation_polys<Rational>(chart, s_var);
  std::vector<std::string> what;
  std::vector<std::pair<RPoly, int>> conditions;
  detail::append_contact_equations(sp, dp, rot, sys.equations, conditions, what);
  for (auto& [poly, sign] : conditions) sys.conditions.push_back({std::move(poly), sign});
  for (std::size_t e = 0; e < sys.equations.size(); ++e)
    if (sys.equations[e].sign() == Sign3::Zero)
      throw DomainError("rigid contact system: equation " + what[e] + " vanishes identically (a degenerate piece)");
  check_system(sys);
  return sys;
}

RigidConfiguration RigidTwoContactBuilder::configuration(const TwoContactTuple& t, const std::vector<double>& x) const {
  check_tuple(t);
  if (x.size() != 5) throw DomainError("rigid 2-contact: a solution point has 5 coordinates (u1 v1 u2 v2 s)");
  const double s = x[kS];
  const double sign = t.chart == 0 ? 1.0 : -1.0;
  const double den = 1 + s * s;
  const double ct = sign * (1 - s * s) / den, st = sign * 2 * s / den;
  const Vec2 p = robot_.evaluate(x[kU1]);
  const Vec2 d = obstacles_[static_cast<std::size_t>(t.obstacle_1.curve)].evaluate(x[kV1]);
  RigidConfiguration q;
  q.x = d[0] - (ct * p[0] - st * p[1]);
  q.y = d[1] - (st * p[0] + ct * p[1]);
  q.theta = chart_to_theta(t.chart, s);
  return q;
}

RigidConfigurationExact RigidTwoContactBuilder::configuration_exact(const TwoContactTuple& t,
                                                                    const std::vector<Rational>& x) const {
  check_tuple(t);
  if (x.size() != 5) throw DomainError("rigid 2-contact: a solution point has 5 coordinates (u1 v1 u2 v2 s)");
  const Rational& s = x[kS];
  const Rational den = Rational(1) + s * s;
  const Rational sign(t.chart == 0 ? 1 : -1);
  const auto p = robot_.evaluate_as<Rational>(x[kU1]);
  const auto d = obstacles_[static_cast<std::size_t>(t.obstacle_1.curve)].evaluate_as<Rational>(x[kV1]);
  const auto rp = rotate_numerators(t.chart, s, p);
  RigidConfigurationExact q;
  q.x = d[0] - rp[0] / den;
  q.y = d[1] - rp[1] / den;
  q.cos_theta = sign * (Rational(1) - s * s) / den;
  q.sin_theta = sign * Rational(2) * s / den;
  return q;
}

std::vector<TwoContactTuple> RigidTwoContactBuilder::candidate_tuples(PruneStats* stats) const {
  PruneStats local;
  PruneStats& st = stats ? *stats : local;
  st = {};
  struct ContactInfo {
    int robot;
    ObstaclePieceRef obstacle;
    Disc robot_disc, obstacle_disc;
    Arc rotation;  ///< theta with R(theta) S' anti-parallel to D' (from the tangent cones)
  };
  std::vector<Disc> rdiscs;
  std::vector<Arc> rarcs;
  for (int i = 0; i < robot_piece_count(); ++i) {
    rdiscs.push_back(bounding_disc(robot_piece(i)));
    rarcs.push_back(tangent_arc(piece_polys(robot_piece(i), kU1)));
  }
  std::vector<ContactInfo> contacts;
  for (int k = 0; k < obstacle_count(); ++k)
    for (int l = 0; l < obstacle_piece_count(k); ++l) {
      const ObstaclePieceRef ref{k, l};
      const Disc od = bounding_disc(obstacle_piece(ref));
      const Arc oa = tangent_arc(piece_polys(obstacle_piece(ref), kV1));
      // angle(S') + theta = angle(D') + pi.
      for (int i = 0; i < robot_piece_count(); ++i) {
        Arc rot = arc_difference(oa, rarcs[static_cast<std::size_t>(i)]);
        if (!rot.full()) rot.mid = wrap_pi(rot.mid + std::numbers::pi);
        contacts.push_back({i, ref, rdiscs[static_cast<std::size_t>(i)], od, rot});
      }
    }
  const Arc charts[2] = {{0.0, 0.5 * std::numbers::pi + kAngleSlack}, {std::numbers::pi, 0.5 * std::numbers::pi + kAngleSlack}};
  std::vector<TwoContactTuple> out;
  const bool robot_convex = robot_strictly_convex();
  std::map<std::array<int, 4>, bool> walls;  // convex_wall per obstacle piece pair
  auto wall = [&](const ObstaclePieceRef& p, const ObstaclePieceRef& q) {
    const auto [it, fresh] = walls.try_emplace({p.curve, p.piece, q.curve, q.piece}, false);
    if (fresh) it->second = convex_wall(p, q);
    return it->second;
  };
  for (std::size_t a = 0; a < contacts.size(); ++a)
    for (std::size_t b = a; b < contacts.size(); ++b) {
      const ContactInfo& c1 = contacts[a];
      const ContactInfo& c2 = contacts[b];
      st.total += 2;
      // |S(u1) - S(u2)| = |D(v1) - D(v2)| (rotation preserves lengths).
      const auto lr = chord_length(c1.robot_disc, c2.robot_disc);
      const auto lo = chord_length(c1.obstacle_disc, c2.obstacle_disc);
      if (lr[0] > lo[1] || lo[0] > lr[1]) {
        st.pruned_distance += 2;
        continue;
      }
      if (robot_convex && wall(c1.obstacle, c2.obstacle)) {
        st.pruned_convex += 2;
        continue;
      }
      // R(theta) (S(u1) - S(u2)) = D(v1) - D(v2): theta = angle(obstacle chord) - angle(robot chord).
      const Arc chord = arc_difference(chord_arc(c1.obstacle_disc, c2.obstacle_disc), chord_arc(c1.robot_disc, c2.robot_disc));
      for (int chart = 0; chart < 2; ++chart) {
        const Arc& ch = charts[chart];
        if (!arcs_meet(c1.rotation, c2.rotation) || !arcs_meet(c1.rotation, ch) || !arcs_meet(c2.rotation, ch) ||
            !arcs_meet(chord, ch) || !arcs_meet(chord, c1.rotation) || !arcs_meet(chord, c2.rotation)) {
          ++st.pruned_angle;
          continue;
        }
        out.push_back({c1.robot, c1.obstacle, c2.robot, c2.obstacle, chart, {}, {}, {}, {}});
      }
    }
  return out;
}

}  // namespace kc
