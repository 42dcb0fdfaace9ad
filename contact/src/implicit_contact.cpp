#include "kcontact/contact/implicit_contact.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "kcontact/bezier/rotation.hpp"
#include "kcontact/contact/cover_cells.hpp"
#include "kcontact/kernel/error.hpp"
#include "pair_signature.hpp"
#include "robot_arcs.hpp"
#include "convex_prune.hpp"
#include "implicit_polys.hpp"
#include "piece_polys.hpp"

namespace kc {
namespace {

using detail::PiecePolys;
using detail::piece_polys;
using RPoly = BernsteinPoly<Rational>;

/// Integer powers p^0 .. p^n (exact).
std::vector<RPoly> powers(const RPoly& p, int n) {
  std::vector<RPoly> r{RPoly::constant(Rational(1))};
  for (int k = 1; k <= n; ++k) r.push_back(r.back() * p);
  return r;
}

/// F strictly convex on the box: F_XX > 0 and det(Hessian) > 0, each proved by exact Bernstein
/// coefficients on the box or on the parts of a bisection (up to `depth` more levels).
bool hessian_positive(const RPoly& fxx, const RPoly& det, const std::vector<std::pair<Rational, Rational>>& box, int depth) {
  const RPoly a = fxx.axes().empty() ? fxx : fxx.restrict_to_box(box);
  const RPoly b = det.axes().empty() ? det : det.restrict_to_box(box);
  if (a.sign() == Sign3::Positive && b.sign() == Sign3::Positive) return true;
  if (depth == 0) return false;
  const Rational mx = (box[0].first + box[0].second) / Rational(2), my = (box[1].first + box[1].second) / Rational(2);
  for (const auto& x : {std::make_pair(box[0].first, mx), std::make_pair(mx, box[0].second)})
    for (const auto& y : {std::make_pair(box[1].first, my), std::make_pair(my, box[1].second)})
      if (!hessian_positive(fxx, det, {x, y}, depth - 1)) return false;
  return true;
}

bool strictly_convex(const ImplicitRobotSlice& r) {
  if (r.degree() < 2) return false;
  const std::vector<std::pair<Rational, Rational>> box{{r.box[0], r.box[2]}, {r.box[1], r.box[3]}};
  std::vector<MonomialTerm<Rational>> terms;
  for (const auto& t : r.terms)
    if (!t.c.is_zero()) terms.push_back({{t.i, t.j}, t.c});
  const RPoly f = RPoly::from_monomials({0, 1}, box, terms);
  const RPoly fx = f.derivative(0), fy = f.derivative(1);
  const RPoly fxx = fx.derivative(0), fxy = fx.derivative(1), fyy = fy.derivative(1);
  return hessian_positive(fxx, fxx * fyy - fxy * fxy, box, 3);
}

}  // namespace

namespace detail {

HomogeneousJet homogeneous_jet(const std::vector<ImplicitCoefficient>& terms, int d, const RPoly& P, const RPoly& Q,
                               const RPoly& h) {
  const auto Pp = powers(P, d), Qp = powers(Q, d), Hp = powers(h, d);
  HomogeneousJet j{RPoly::constant(Rational(0)), RPoly::constant(Rational(0)), RPoly::constant(Rational(0))};
  for (const auto& term : terms) {
    const auto ii = static_cast<std::size_t>(term.i), jj = static_cast<std::size_t>(term.j);
    const auto ee = static_cast<std::size_t>(d - term.i - term.j);
    // A constant coefficient (the rigid slice) scales; a polynomial one (in t) multiplies.
    const bool constant = term.c.axes().empty();
    auto times = [&](const RPoly& p, int factor) {
      return constant ? p.scale(term.c.coefficients().front() * Rational(factor)) : (p * term.c).scale(Rational(factor));
    };
    j.f = j.f + times(Pp[ii] * Qp[jj] * Hp[ee], 1);
    if (term.i >= 1) j.fx = j.fx + times(Pp[ii - 1] * Qp[jj] * Hp[ee], term.i);
    if (term.j >= 1) j.fy = j.fy + times(Pp[ii] * Qp[jj - 1] * Hp[ee], term.j);
  }
  return j;
}

ContactPointPolys implicit_contact_point(const PiecePolys& d1, const PiecePolys& di, const RPoly& X1, const RPoly& Y1,
                                         const std::array<RPoly, 3>& rot) {
  const RPoly& c = rot[0];
  const RPoly& sn = rot[1];
  const RPoly A = detail::times_weight(di.x, d1) - detail::times_weight(d1.x, di);
  const RPoly B = detail::times_weight(di.y, d1) - detail::times_weight(d1.y, di);
  ContactPointPolys r;
  r.den = detail::times_weight(detail::times_weight(rot[2], d1), di);
  r.P = r.den * X1 + c * A + sn * B;
  r.Q = r.den * Y1 + c * B - sn * A;
  return r;
}

void append_implicit_contact_equations(const std::vector<ImplicitCoefficient>& terms, const std::array<Rational, 4>& box,
                                       const std::vector<PiecePolys>& dps, const RPoly& X1, const RPoly& Y1,
                                       const std::array<RPoly, 3>& rot, PolySystem<Rational>& sys,
                                       std::vector<std::string>& what) {
  const std::size_t k = dps.size();
  const RPoly& c = rot[0];
  const RPoly& sn = rot[1];
  int d = 0;
  for (const auto& term : terms) d = std::max(d, term.i + term.j);
  std::vector<RPoly> tangency;
  const PiecePolys& d1 = dps[0];
  for (std::size_t i = 0; i < k; ++i) {
    const PiecePolys& dp = dps[i];
    // The robot point of contact i as (P, Q) / den.
    RPoly P = X1, Q = Y1, den = RPoly::constant(Rational(1));
    if (i > 0) {
      ContactPointPolys pq = implicit_contact_point(d1, dp, X1, Y1, rot);
      P = std::move(pq.P);
      Q = std::move(pq.Q);
      den = std::move(pq.den);
    }
    const HomogeneousJet jet = homogeneous_jet(terms, d, P, Q, den);
    const RPoly &G = jet.f, &Gx = jet.fx, &Gy = jet.fy;
    // R^-1 D' (times w, and Wo^2 for a rational piece).
    const RPoly U = c * dp.dx + sn * dp.dy, V = c * dp.dy - sn * dp.dx;
    sys.equations.push_back(G.without_constant_axes());
    what.push_back("G_" + std::to_string(i + 1) + " (the contact point lies on the robot)");
    tangency.push_back((Gx * U + Gy * V).without_constant_axes());
    sys.conditions.push_back({(Gx * V - Gy * U).without_constant_axes(), -1});
    if (i > 0) {
      sys.conditions.push_back({(P - den.scale(box[0])).without_constant_axes(), 1});
      sys.conditions.push_back({(den.scale(box[2]) - P).without_constant_axes(), 1});
      sys.conditions.push_back({(Q - den.scale(box[1])).without_constant_axes(), 1});
      sys.conditions.push_back({(den.scale(box[3]) - Q).without_constant_axes(), 1});
    }
  }
  for (std::size_t i = 0; i < k; ++i) {
    sys.equations.push_back(std::move(tangency[i]));
    what.push_back("L_" + std::to_string(i + 1) + " (tangency)");
  }
}

}  // namespace detail

double ImplicitRobotSlice::value(double x, double y) const { return jet(x, y)[0]; }

std::array<double, 6> ImplicitRobotSlice::jet(double x, double y) const {
  std::array<double, 6> r{};
  for (const Term& t : terms) {
    const double c = t.c.to_double();
    auto pw = [](double b, int e) { return e <= 0 ? 1.0 : std::pow(b, e); };
    r[0] += c * pw(x, t.i) * pw(y, t.j);
    if (t.i >= 1) r[1] += c * t.i * pw(x, t.i - 1) * pw(y, t.j);
    if (t.j >= 1) r[2] += c * t.j * pw(x, t.i) * pw(y, t.j - 1);
    if (t.i >= 2) r[3] += c * t.i * (t.i - 1) * pw(x, t.i - 2) * pw(y, t.j);
    if (t.i >= 1 && t.j >= 1) r[4] += c * t.i * t.j * pw(x, t.i - 1) * pw(y, t.j - 1);
    if (t.j >= 2) r[5] += c * t.j * (t.j - 1) * pw(x, t.i) * pw(y, t.j - 2);
  }
  return r;
}

double ImplicitRobotSlice::curvature(double x, double y) const {
  const auto f = jet(x, y);
  const double g2 = f[1] * f[1] + f[2] * f[2];
  if (!(g2 > 0)) return 0;
  // Along the counter-clockwise tangent (-F_Y, F_X) around F < 0: convex parts positive.
  return (f[2] * f[2] * f[3] - 2 * f[1] * f[2] * f[4] + f[1] * f[1] * f[5]) / (g2 * std::sqrt(g2));
}

int ImplicitRobotSlice::degree() const {
  int d = 0;
  for (const Term& t : terms)
    if (!t.c.is_zero()) d = std::max(d, t.i + t.j);
  return d;
}

std::string to_string(const ImplicitContactTuple& t) {
  std::string s = "(";
  for (std::size_t i = 0; i < t.obstacles.size(); ++i) {
    s += (i ? ", " : "") + std::string("obstacle ") + std::to_string(t.obstacles[i].curve) + " piece " +
         std::to_string(t.obstacles[i].piece);
    if (i < t.v_spans.size() && t.v_spans[i].size() == 2)
      s += " v in [" + format_rational(t.v_spans[i][0]) + ", " + format_rational(t.v_spans[i][1]) + "]";
  }
  return s + ", chart " + std::to_string(t.chart) + ")";
}

ImplicitContactBuilder::ImplicitContactBuilder(ImplicitRobotSlice robot, std::vector<NurbsCurve> obstacles)
    : robot_(std::move(robot)), obstacles_(std::move(obstacles)) {
  if (robot_.degree() < 1) throw DomainError("implicit contact: the robot polynomial must have degree >= 1");
  const auto& b = robot_.box;
  if (!(b[0] < b[2]) || !(b[1] < b[3])) throw DomainError("implicit contact: the robot box is empty");
  Rational r2(0);
  for (const Rational& x : {b[0], b[2]})
    for (const Rational& y : {b[1], b[3]}) r2 = std::max(r2, x * x + y * y);
  radius_ = Rational(std::sqrt(r2.to_double()) * (1 + 1e-12) + 1e-300);
  while (radius_ * radius_ < r2) radius_ = radius_ * Rational(1000001, 1000000);
  for (std::size_t k = 0; k < obstacles_.size(); ++k) {
    detail::check_curve(obstacles_[k], "implicit contact: obstacles[" + std::to_string(k) + "]");
    const NurbsCurve& o = obstacles_[k];
    obstacle_pieces_.push_back(o.bezier_pieces());
    std::vector<std::array<Rational, 4>> hulls;
    for (const auto& p : obstacle_pieces_.back()) {
      std::array<Rational, 4> h{};
      bool first = true;
      for (const auto& hp : p.hpoints) {
        const Rational x = hp[0] / hp[2], y = hp[1] / hp[2];
        if (first) h = {x, y, x, y};
        h = {std::min(h[0], x), std::min(h[1], y), std::max(h[2], x), std::max(h[3], y)};
        first = false;
      }
      hulls.push_back(h);
    }
    hulls_.push_back(std::move(hulls));
    obstacle_wraps_.push_back(o.closed() || o.evaluate_as<Rational>(o.domain_lo()) == o.evaluate_as<Rational>(o.domain_hi()));
  }
  strictly_convex_ = strictly_convex(robot_);
  convexity_ = std::make_shared<detail::LazyConvexity>();
  arcs_ = std::make_shared<LazyArcs>();
  cover_ = std::make_shared<LazyCover>();
}

struct ImplicitContactBuilder::LazyArcs {
  std::once_flag once;
  std::vector<RobotArc> arcs;
};

const std::vector<RobotArc>& ImplicitContactBuilder::robot_arcs() const {
  std::call_once(arcs_->once, [&] { arcs_->arcs = detail::find_robot_arcs(robot_); });
  return arcs_->arcs;
}

struct ImplicitContactBuilder::LazyCover {
  std::once_flag once;
  std::unique_ptr<detail::RobotBoundaryCover> cover;
};

bool ImplicitContactBuilder::pair_signatures_exclude(const ImplicitContactTuple& t, std::size_t max_quadruples,
                                                     std::size_t* quadruples, bool* by_arcs) const {
  check_tuple(t);
  if (t.obstacles.size() != 2)
    throw DomainError("implicit contact " + to_string(t) + ": pair signatures need a 2-contact tuple");
  // Boxes down to 1/256 of the robot box: fine enough to tell pairs apart a few percent of the
  // robot's size from a solution, coarse enough to build in milliseconds.
  std::call_once(cover_->once, [&] { cover_->cover = std::make_unique<detail::RobotBoundaryCover>(robot_, 1.0 / 256); });
  std::vector<RobotArc> arcs;
  if (arc_exclusions_)
    for (std::size_t i : excluded_robot_arcs(t)) arcs.push_back(robot_arcs()[i]);
  detail::PairSignatureStats st;
  const bool out = detail::pair_signatures_exclude(*cover_->cover, obstacle_piece(t.obstacles[0]), span(t, 0),
                                                   obstacle_piece(t.obstacles[1]), span(t, 1), arcs, max_quadruples, &st);
  if (quadruples) *quadruples += st.quadruples;
  if (by_arcs) *by_arcs = st.by_arcs;
  return out;
}

std::vector<std::size_t> ImplicitContactBuilder::excluded_robot_arcs(const ImplicitContactTuple& t) const {
  check_tuple(t);
  std::vector<std::size_t> out;
  if (t.obstacles.size() != 2 || t.obstacles[0].curve != t.obstacles[1].curve) return out;
  // A strictly convex robot's tuples on a convex wall are pruned whole (candidate_pairs).
  if (strictly_convex_) return out;
  const auto c = static_cast<std::size_t>(t.obstacles[0].curve);
  auto run = [&](const Rational& k) {
    return detail::curved_run(obstacle_pieces_[c], obstacle_wraps_[c], t.obstacles[0].piece, span(t, 0),
                              t.obstacles[1].piece, span(t, 1), k);
  };
  const auto& arcs = robot_arcs();
  int curved = -1;  // the run bends toward the solid with curvature > 0 (computed once)
  for (std::size_t i = 0; i < arcs.size(); ++i) {
    if (arcs[i].convex) {
      if (curved < 0) curved = run(Rational(0)) ? 1 : 0;
      if (curved == 1) out.push_back(i);
    } else if (run(arcs[i].bound)) {
      out.push_back(i);
    }
  }
  return out;
}

bool ImplicitContactBuilder::on_convex_wall(const ObstaclePieceRef& a, const ObstaclePieceRef& b) const {
  obstacle_piece(a);
  obstacle_piece(b);
  if (a.curve != b.curve) return false;
  convexity_->fill(nullptr, obstacle_pieces_, obstacle_wraps_);
  const detail::ConvexArcs& arcs = convexity_->arcs[static_cast<std::size_t>(a.curve)];
  return arcs.whole_curve_convex() || arcs.convex_run(a.piece, b.piece);
}

bool ImplicitContactBuilder::on_one_line(const ObstaclePieceRef& a, const ObstaclePieceRef& b) const {
  obstacle_piece(a);
  obstacle_piece(b);
  convexity_->fill(nullptr, obstacle_pieces_, obstacle_wraps_);
  const auto& la = convexity_->lines[static_cast<std::size_t>(a.curve)][static_cast<std::size_t>(a.piece)];
  const auto& lb = convexity_->lines[static_cast<std::size_t>(b.curve)][static_cast<std::size_t>(b.piece)];
  if (la.empty() || lb.empty()) return false;
  return detail::same_line(la, lb);
}

int ImplicitContactBuilder::obstacle_piece_count(int curve) const {
  if (curve < 0 || curve >= obstacle_count())
    throw DomainError("implicit contact: obstacle " + std::to_string(curve) + " does not exist (" +
                      std::to_string(obstacle_count()) + " obstacles)");
  return static_cast<int>(obstacle_pieces_[static_cast<std::size_t>(curve)].size());
}

bool ImplicitContactBuilder::obstacle_wraps(int curve) const {
  (void)obstacle_piece_count(curve);
  return obstacle_wraps_[static_cast<std::size_t>(curve)];
}

const RationalBezierPiece& ImplicitContactBuilder::obstacle_piece(const ObstaclePieceRef& ref) const {
  const int n = obstacle_piece_count(ref.curve);
  if (ref.piece < 0 || ref.piece >= n)
    throw DomainError("implicit contact: obstacle " + std::to_string(ref.curve) + " piece " + std::to_string(ref.piece) +
                      " does not exist (it has " + std::to_string(n) + " pieces)");
  return obstacle_pieces_[static_cast<std::size_t>(ref.curve)][static_cast<std::size_t>(ref.piece)];
}

std::array<Rational, 2> ImplicitContactBuilder::span(const ImplicitContactTuple& t, std::size_t i) const {
  const RationalBezierPiece& p = obstacle_piece(t.obstacles[i]);
  if (i < t.v_spans.size() && !t.v_spans[i].empty()) return {t.v_spans[i][0], t.v_spans[i][1]};
  return {p.u0, p.u1};
}

void ImplicitContactBuilder::check_tuple(const ImplicitContactTuple& t) const {
  if (t.obstacles.empty()) throw DomainError("implicit contact: a tuple needs at least one contact");
  if (t.chart != 0 && t.chart != 1) throw DomainError("implicit contact " + to_string(t) + ": the chart must be 0 or 1");
  if (!t.v_spans.empty() && t.v_spans.size() != t.obstacles.size())
    throw DomainError("implicit contact " + to_string(t) + ": one v span (or none) per contact");
  for (std::size_t i = 0; i < t.obstacles.size(); ++i) {
    const RationalBezierPiece& p = obstacle_piece(t.obstacles[i]);
    if (i >= t.v_spans.size() || t.v_spans[i].empty()) continue;
    const auto& sp = t.v_spans[i];
    if (sp.size() != 2 || !(sp[0] < sp[1]) || sp[0] < p.u0 || sp[1] > p.u1)
      throw DomainError("implicit contact " + to_string(t) + ": the v" + std::to_string(i + 1) +
                        " span must be a non-empty sub-range of its piece");
  }
}

bool ImplicitContactBuilder::touches_diagonal(const ImplicitContactTuple& t) const {
  check_tuple(t);
  for (std::size_t a = 0; a < t.obstacles.size(); ++a)
    for (std::size_t b = a + 1; b < t.obstacles.size(); ++b) {
      if (t.obstacles[a].curve != t.obstacles[b].curve) continue;
      const int k = t.obstacles[a].curve;
      const NurbsCurve& o = obstacles_[static_cast<std::size_t>(k)];
      const Rational period = o.domain_hi() - o.domain_lo();
      const auto x = span(t, a), y = span(t, b);
      for (int m = -1; m <= 1; ++m) {
        if (m != 0 && !obstacle_wraps_[static_cast<std::size_t>(k)]) continue;
        const Rational lo = y[0] - x[1] + Rational(m) * period, hi = y[1] - x[0] + Rational(m) * period;
        if (!(lo > Rational(0)) && !(hi < Rational(0))) return true;
      }
    }
  return false;
}

std::vector<ImplicitContactTuple> ImplicitContactBuilder::diagonal_cover(const ImplicitContactTuple& t,
                                                                        const Rational& cell_fraction) const {
  if (!(cell_fraction > Rational(0)) || !(cell_fraction < Rational(1, 2)))
    throw DomainError("implicit contact: the diagonal cell fraction must lie in (0, 1/2)");
  if (!touches_diagonal(t)) return {t};
  if (t.obstacles.size() != 2 || !t.v_spans.empty())
    throw DomainError("implicit contact " + to_string(t) + ": diagonal_cover takes a 2-contact tuple of whole pieces");
  const int k = t.obstacles[0].curve;
  const NurbsCurve& o = obstacles_[static_cast<std::size_t>(k)];
  const Rational h = cell_fraction * (o.domain_hi() - o.domain_lo());
  const auto& pieces = obstacle_pieces_[static_cast<std::size_t>(k)];
  const std::vector<detail::CoverCell> cells = detail::cover_cells(
      static_cast<int>(pieces.size()), [&](int i) -> const RationalBezierPiece& { return pieces[static_cast<std::size_t>(i)]; }, h);
  const int n = static_cast<int>(cells.size());
  const bool wraps = obstacle_wraps_[static_cast<std::size_t>(k)];
  auto apart = [&](int a, int b) { return detail::cover_distance(a, b, n, wraps) >= 2; };
  const bool same = t.obstacles[0].piece == t.obstacles[1].piece;
  std::vector<ImplicitContactTuple> out;
  for (int a = 0; a < n; ++a) {
    if (cells[static_cast<std::size_t>(a)].piece != t.obstacles[0].piece) continue;
    // Runs of consecutive admissible cells of the second piece become one strip.
    int run_lo = -1, run_hi = -1;
    auto flush = [&]() {
      if (run_lo < 0) return;
      ImplicitContactTuple s = t;
      s.v_spans = {{cells[static_cast<std::size_t>(a)].lo, cells[static_cast<std::size_t>(a)].hi},
                   {cells[static_cast<std::size_t>(run_lo)].lo, cells[static_cast<std::size_t>(run_hi)].hi}};
      out.push_back(std::move(s));
      run_lo = run_hi = -1;
    };
    for (int b = 0; b < n; ++b) {
      const bool ok = cells[static_cast<std::size_t>(b)].piece == t.obstacles[1].piece && apart(a, b) && (!same || a < b);
      if (ok) {
        if (run_lo < 0) run_lo = b;
        run_hi = b;
      } else {
        flush();
      }
    }
    flush();
  }
  return out;
}

std::array<Rational, 4> ImplicitContactBuilder::translation_box(const ImplicitContactTuple& t) const {
  check_tuple(t);
  std::array<Rational, 4> r{};
  for (std::size_t i = 0; i < t.obstacles.size(); ++i) {
    const auto& h = hulls_[static_cast<std::size_t>(t.obstacles[i].curve)][static_cast<std::size_t>(t.obstacles[i].piece)];
    const std::array<Rational, 4> b{h[0] - radius_, h[1] - radius_, h[2] + radius_, h[3] + radius_};
    if (i == 0) {
      r = b;
    } else {
      r = {std::max(r[0], b[0]), std::max(r[1], b[1]), std::min(r[2], b[2]), std::min(r[3], b[3])};
    }
  }
  return r;
}

std::vector<ImplicitContactTuple> ImplicitContactBuilder::candidate_pairs(PruneStats* stats) const {
  std::vector<ObstaclePieceRef> all;
  for (int k = 0; k < obstacle_count(); ++k)
    for (int i = 0; i < obstacle_piece_count(k); ++i) all.push_back({k, i});
  PruneStats ps;
  std::vector<ImplicitContactTuple> out;
  for (std::size_t a = 0; a < all.size(); ++a)
    for (std::size_t b = a; b < all.size(); ++b)
      for (int chart = 0; chart < 2; ++chart) {
        ++ps.total;
        ImplicitContactTuple t{{all[a], all[b]}, chart, {}};
        const auto box = translation_box(t);
        if (!(box[0] < box[2]) || !(box[1] < box[3])) {
          ++ps.pruned_distance;
          continue;
        }
        if (strictly_convex_ && (on_one_line(all[a], all[b]) || on_convex_wall(all[a], all[b]))) {
          ++ps.pruned_convex;
          continue;
        }
        out.push_back(std::move(t));
      }
  if (stats) *stats = ps;
  return out;
}

PolySystem<Rational> ImplicitContactBuilder::build(const ImplicitContactTuple& t) const {
  check_tuple(t);
  const std::size_t k = t.obstacles.size();
  if (k == 2 && t.v_spans.empty() && touches_diagonal(t))
    throw DomainError("implicit contact " + to_string(t) +
                      ": the box meets the 2-dimensional diagonal family v1 = v2; cover it with diagonal_cover");
  const auto tb = translation_box(t);
  if (!(tb[0] < tb[2]) || !(tb[1] < tb[3]))
    throw DomainError("implicit contact " + to_string(t) + ": the pieces are too far apart for one robot to touch them");
  const auto& box = robot_.box;
  const int sv = static_cast<int>(k) + 2;
  PolySystem<Rational> sys;
  sys.names.resize(k + 3);
  sys.box.resize(k + 3);
  for (std::size_t i = 0; i < k; ++i) {
    const auto sp = span(t, i);
    sys.names[static_cast<std::size_t>(v_index(i))] = "v" + std::to_string(i + 1);
    sys.box[static_cast<std::size_t>(v_index(i))] = {sp[0], sp[1]};
  }
  sys.names[1] = "X1";
  sys.names[2] = "Y1";
  sys.names[static_cast<std::size_t>(sv)] = "s";
  sys.box[1] = {box[0], box[2]};
  sys.box[2] = {box[1], box[3]};
  sys.box[static_cast<std::size_t>(sv)] = {Rational(-1), Rational(1)};
  const RPoly X1 = RPoly::variable(1, box[0], box[2]), Y1 = RPoly::variable(2, box[1], box[3]);
  const auto rot = rotation_polys<Rational>(t.chart, sv);
  std::vector<std::string> what;
  const auto dps = detail::implicit_obstacle_polys(*this, t, sys.box);
  std::vector<detail::ImplicitCoefficient> coefficients;
  for (const auto& term : robot_.terms)
    if (!term.c.is_zero()) coefficients.push_back({term.i, term.j, RPoly::constant(term.c)});
  detail::append_implicit_contact_equations(coefficients, box, dps, X1, Y1, rot, sys, what);
  if (k == 2 && arc_exclusions_) {
    const auto excluded = excluded_robot_arcs(t);
    if (!excluded.empty()) {
      const detail::ContactPointPolys p2 = detail::implicit_contact_point(dps[0], dps[1], X1, Y1, rot);
      for (std::size_t i : excluded) {
        const RobotArc& a = robot_arcs()[i];
        ExclusionRegion<Rational> region;
        for (const RPoly& q : {X1 - RPoly::constant(a.rect[0]), RPoly::constant(a.rect[2]) - X1,
                               Y1 - RPoly::constant(a.rect[1]), RPoly::constant(a.rect[3]) - Y1,
                               p2.P - p2.den.scale(a.rect[0]), p2.den.scale(a.rect[2]) - p2.P,
                               p2.Q - p2.den.scale(a.rect[1]), p2.den.scale(a.rect[3]) - p2.Q})
          region.positive.push_back(q.without_constant_axes());
        region.why = "both robot contacts on the " +
                     (a.convex ? std::string("convex") : "concave (|curvature| < " + format_rational(a.bound) + ")") +
                     " robot arc in [" + format_rational(a.rect[0]) + ", " + format_rational(a.rect[2]) + "] x [" +
                     format_rational(a.rect[1]) + ", " + format_rational(a.rect[3]) + "], both obstacle contacts on a run of obstacle " +
                     std::to_string(t.obstacles[0].curve) +
                     " bending toward its solid by less than pi (proofs/rigid_two_contact.md, monotone robot arc)";
        sys.exclusions.push_back(std::move(region));
      }
    }
  }
  for (std::size_t e = 0; e < sys.equations.size(); ++e)
    if (sys.equations[e].sign() == Sign3::Zero)
      throw DomainError("implicit contact " + to_string(t) + ": equation " + what[e] + " vanishes identically");
  check_system(sys);
  return sys;
}

RigidConfiguration ImplicitContactBuilder::configuration(const ImplicitContactTuple& t, const std::vector<double>& x) const {
  check_tuple(t);
  const std::size_t k = t.obstacles.size();
  if (x.size() != k + 3)
    throw DomainError("implicit contact: a solution point has " + std::to_string(k + 3) + " coordinates (v1 X1 Y1 v2 .. s)");
  RigidConfiguration q;
  q.theta = chart_to_theta(t.chart, x[k + 2]);
  const double ct = std::cos(q.theta), st = std::sin(q.theta);
  const Vec2 d = obstacles_[static_cast<std::size_t>(t.obstacles[0].curve)].evaluate(x[0]);
  q.x = d[0] - (ct * x[1] - st * x[2]);
  q.y = d[1] - (st * x[1] + ct * x[2]);
  return q;
}

std::array<double, 2> ImplicitContactBuilder::robot_point(const RigidConfiguration& q, const std::array<double, 2>& world) {
  const double c = std::cos(q.theta), s = std::sin(q.theta);
  const double dx = world[0] - q.x, dy = world[1] - q.y;
  return {c * dx + s * dy, -s * dx + c * dy};
}

}  // namespace kc
