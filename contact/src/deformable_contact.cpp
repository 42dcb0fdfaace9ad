#include "kcontact/contact/deformable_contact.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "kcontact/bezier/rotation.hpp"
#include "kcontact/kernel/error.hpp"
#include "implicit_polys.hpp"
#include "piece_polys.hpp"

namespace kc {
namespace {

using detail::PiecePolys;
using detail::piece_polys;
using detail::trim_degrees;
using RPoly = BernsteinPoly<Rational>;

/// A patch as the polynomials of piece_polys (point numerators, weight, u-tangent numerator) in
/// unknowns u_var and t_var, with t restricted to [t_lo, t_hi].
PiecePolys patch_polys(const RobotPatch& p, int u_var, int t_var, const Rational& t_lo, const Rational& t_hi) {
  auto h = p.to_bernstein(u_var, t_var);
  if (!(t_lo == p.t0) || !(t_hi == p.t1))
    for (auto& q : h) q = q.restrict_to(t_var, t_lo, t_hi);
  PiecePolys r;
  r.polynomial = p.is_polynomial();
  if (r.polynomial) {
    const Rational inv = Rational(1) / p.hpoints.front()[2];
    r.x = trim_degrees(h[0].scale(inv));
    r.y = trim_degrees(h[1].scale(inv));
    r.w = RPoly::constant(Rational(1));
    r.dx = trim_degrees(r.x.derivative(u_var));
    r.dy = trim_degrees(r.y.derivative(u_var));
  } else {
    r.x = std::move(h[0]);
    r.y = std::move(h[1]);
    r.w = trim_degrees(h[2]);  // a blend's weight W(u) does not depend on t
    const RPoly dw = r.w.depends_on(u_var) ? r.w.derivative(u_var) : RPoly::constant(Rational(0));
    r.dx = trim_degrees(r.x.derivative(u_var) * r.w - r.x * dw);
    r.dy = trim_degrees(r.y.derivative(u_var) * r.w - r.y * dw);
  }
  return r;
}

}  // namespace

// ---- patches --------------------------------------------------------------------------------

bool RobotPatch::is_polynomial() const {
  for (const auto& h : hpoints)
    if (h[2] != hpoints.front()[2]) return false;
  return true;
}

std::array<BernsteinPoly<Rational>, 3> RobotPatch::to_bernstein(int u_var, int t_var) const {
  std::array<BernsteinPoly<Rational>, 3> out;
  for (std::size_t c = 0; c < 3; ++c) {
    std::vector<Rational> coeffs;
    coeffs.reserve(hpoints.size());
    for (const auto& h : hpoints) coeffs.push_back(h[c]);
    out[c] = BernsteinPoly<Rational>({{u_var, degree_u, u0, u1}, {t_var, degree_t, t0, t1}}, std::move(coeffs));
  }
  return out;
}

RPoint RobotPatch::evaluate_exact(const Rational& u, const Rational& t) const {
  const auto h = to_bernstein(0, 1);
  const Rational w = h[2].evaluate({u, t});
  return {h[0].evaluate({u, t}) / w, h[1].evaluate({u, t}) / w};
}

std::vector<RobotPatch> surface_patches(const NurbsSurface& surface) {
  const auto deg = surface.degree();
  const auto& knots = surface.knots();
  const auto& points = surface.points();
  const auto& weights = surface.weights();
  if (points.empty()) throw DomainError("surface patches: the surface has no control points");
  // Every row (fixed u index) to Bezier form in t.
  std::vector<std::vector<RationalBezierPiece>> rows;
  for (std::size_t i = 0; i < points.size(); ++i)
    rows.push_back(NurbsCurve(deg[1], knots[1], points[i], weights.empty() ? std::vector<Rational>{} : weights[i]).bezier_pieces());
  std::vector<RobotPatch> out;
  const std::size_t nts = rows.front().size();
  for (std::size_t js = 0; js < nts; ++js) {
    // The curves in u through the b-th Bezier point of every row, to Bezier form in u.
    std::vector<std::vector<RationalBezierPiece>> cols;
    for (int b = 0; b <= deg[1]; ++b) {
      std::vector<RPoint> pts;
      std::vector<Rational> ws;
      for (const auto& row : rows) {
        const auto& h = row[js].hpoints[static_cast<std::size_t>(b)];
        pts.push_back({h[0] / h[2], h[1] / h[2]});
        ws.push_back(h[2]);
      }
      cols.push_back(NurbsCurve(deg[0], knots[0], std::move(pts), std::move(ws)).bezier_pieces());
    }
    for (std::size_t ia = 0; ia < cols.front().size(); ++ia) {
      RobotPatch p;
      p.degree_u = deg[0];
      p.degree_t = deg[1];
      p.u0 = cols.front()[ia].u0;
      p.u1 = cols.front()[ia].u1;
      p.t0 = rows.front()[js].u0;
      p.t1 = rows.front()[js].u1;
      p.hpoints.resize(static_cast<std::size_t>((deg[0] + 1) * (deg[1] + 1)));
      for (int a = 0; a <= deg[0]; ++a)
        for (int b = 0; b <= deg[1]; ++b)
          p.hpoints[static_cast<std::size_t>(a * (deg[1] + 1) + b)] =
              cols[static_cast<std::size_t>(b)][ia].hpoints[static_cast<std::size_t>(a)];
      out.push_back(std::move(p));
    }
  }
  return out;
}

std::vector<RobotPatch> blend_patches(const NurbsCurve& c1, const NurbsCurve& c2) {
  if (c1.degree() != c2.degree() || c1.knots() != c2.knots() || c1.points().size() != c2.points().size())
    throw DomainError("blend patches: the two curves are not compatible (same degree, knots and point count)");
  if (c1.weights() == c2.weights()) {
    // Common weights: (1 - t) C1 + t C2 is the surface of the blended control points.
    std::vector<std::vector<RPoint>> pts;
    std::vector<std::vector<Rational>> ws;
    for (std::size_t i = 0; i < c1.points().size(); ++i) {
      pts.push_back({c1.points()[i], c2.points()[i]});
      ws.push_back({c1.weights()[i], c1.weights()[i]});
    }
    const NurbsSurface s({c1.degree(), 1}, {c1.knots(), {Rational(0), Rational(0), Rational(1), Rational(1)}}, pts, ws);
    return surface_patches(s);
  }
  // Product form per span: X = (1 - t) X1 W2 + t X2 W1, W = W1 W2.
  const auto p1 = c1.bezier_pieces(), p2 = c2.bezier_pieces();
  std::vector<RobotPatch> out;
  for (std::size_t k = 0; k < p1.size(); ++k) {
    const auto h1 = p1[k].to_bernstein<Rational>(0), h2 = p2[k].to_bernstein<Rational>(0);
    const RPoly x1 = h1[0] * h2[2], y1 = h1[1] * h2[2], x2 = h2[0] * h1[2], y2 = h2[1] * h1[2], w = h1[2] * h2[2];
    RobotPatch p;
    p.degree_u = 2 * c1.degree();
    p.degree_t = 1;
    p.u0 = p1[k].u0;
    p.u1 = p1[k].u1;
    p.t0 = Rational(0);
    p.t1 = Rational(1);
    for (int a = 0; a <= p.degree_u; ++a) {
      const auto ia = static_cast<std::size_t>(a);
      p.hpoints.push_back({x1.coefficients()[ia], y1.coefficients()[ia], w.coefficients()[ia]});
      p.hpoints.push_back({x2.coefficients()[ia], y2.coefficients()[ia], w.coefficients()[ia]});
    }
    out.push_back(std::move(p));
  }
  return out;
}

// ---- the parametric builder -----------------------------------------------------------------

DeformableContactBuilder::DeformableContactBuilder(std::vector<RobotPatch> patches, std::vector<NurbsCurve> obstacles)
    : patches_(std::move(patches)), obstacles_(std::move(obstacles)) {
  if (patches_.empty()) throw DomainError("deformable contact: the robot has no patches");
  for (std::size_t i = 0; i < patches_.size(); ++i) {
    const RobotPatch& p = patches_[i];
    const std::string name = "deformable contact: robot patch " + std::to_string(i);
    if (p.degree_u < 1 || p.degree_t < 0) throw DomainError(name + " has a degree below (1, 0)");
    if (p.hpoints.size() != static_cast<std::size_t>((p.degree_u + 1) * (p.degree_t + 1)))
      throw DomainError(name + " has " + std::to_string(p.hpoints.size()) + " control points, not (du + 1)(dt + 1)");
    if (!(p.u0 < p.u1) || !(p.t0 < p.t1)) throw DomainError(name + " has an empty span");
    for (const auto& h : p.hpoints)
      if (!(h[2] > Rational(0))) throw DomainError(name + " has a weight <= 0");
  }
  for (std::size_t k = 0; k < obstacles_.size(); ++k) {
    detail::check_curve(obstacles_[k], "deformable contact: obstacles[" + std::to_string(k) + "]");
    obstacle_pieces_.push_back(obstacles_[k].bezier_pieces());
  }
}

const RobotPatch& DeformableContactBuilder::patch(int i) const {
  if (i < 0 || i >= patch_count()) throw DomainError("deformable contact: robot patch " + std::to_string(i) + " does not exist");
  return patches_[static_cast<std::size_t>(i)];
}

int DeformableContactBuilder::obstacle_piece_count(int curve) const {
  if (curve < 0 || curve >= obstacle_count()) throw DomainError("deformable contact: obstacle " + std::to_string(curve) + " does not exist");
  return static_cast<int>(obstacle_pieces_[static_cast<std::size_t>(curve)].size());
}

const RationalBezierPiece& DeformableContactBuilder::obstacle_piece(const ObstaclePieceRef& ref) const {
  const int n = obstacle_piece_count(ref.curve);
  if (ref.piece < 0 || ref.piece >= n)
    throw DomainError("deformable contact: obstacle " + std::to_string(ref.curve) + " has no piece " + std::to_string(ref.piece));
  return obstacle_pieces_[static_cast<std::size_t>(ref.curve)][static_cast<std::size_t>(ref.piece)];
}

void DeformableContactBuilder::check_contacts(const std::vector<DeformableContactRef>& contacts, int chart) const {
  if (contacts.size() < 2) throw DomainError("deformable contact system: at least two contacts are needed");
  if (chart != 0 && chart != 1) throw DomainError("deformable contact system: the chart must be 0 or 1");
  for (const auto& c : contacts) {
    patch(c.patch);
    obstacle_piece(c.obstacle);
  }
}

PolySystem<Rational> DeformableContactBuilder::build(const std::vector<DeformableContactRef>& contacts, int chart,
                                                     const Rational& t_lo, const Rational& t_hi) const {
  return build_impl(contacts, chart, t_lo, t_hi, false);
}

PolySystem<Rational> DeformableContactBuilder::build_merged_terminal(const std::vector<DeformableContactRef>& contacts, int chart,
                                                                     const Rational& t_lo, const Rational& t_hi) const {
  return build_impl(contacts, chart, t_lo, t_hi, true);
}

PolySystem<Rational> DeformableContactBuilder::build_impl(const std::vector<DeformableContactRef>& contacts, int chart,
                                                          const Rational& t_lo, const Rational& t_hi, bool merged) const {
  check_contacts(contacts, chart);
  const int k = static_cast<int>(contacts.size());
  // t: the patches' common t-span, cut to [t_lo, t_hi] when given.
  Rational tl = patch(contacts.front().patch).t0, th = patch(contacts.front().patch).t1;
  for (const auto& c : contacts) {
    tl = std::max(tl, patch(c.patch).t0);
    th = std::min(th, patch(c.patch).t1);
  }
  if (t_hi < t_lo) throw DomainError("deformable contact system: the t range is reversed (t_lo > t_hi)");
  if (t_lo < t_hi) {
    tl = std::max(tl, t_lo);
    th = std::min(th, t_hi);
  }
  if (!(tl < th))
    throw DomainError("deformable contact system: the contacts' patches (and the t range given) share no t interval");
  const int s_var = 2 * k, t_var = 2 * k + 1;
  PolySystem<Rational> sys;
  std::vector<PiecePolys> sp, dp;
  for (int i = 0; i < k; ++i) {
    const auto& c = contacts[static_cast<std::size_t>(i)];
    const RobotPatch& rp = patch(c.patch);
    const RationalBezierPiece& op = obstacle_piece(c.obstacle);
    sys.names.push_back("u" + std::to_string(i + 1));
    sys.names.push_back("v" + std::to_string(i + 1));
    sys.box.push_back({rp.u0, rp.u1});
    sys.box.push_back({op.u0, op.u1});
    sp.push_back(patch_polys(rp, 2 * i, t_var, tl, th));
    dp.push_back(piece_polys(op, 2 * i + 1));
  }
  sys.names.push_back("s");
  sys.box.push_back({Rational(-1), Rational(1)});
  sys.names.push_back("t");
  sys.box.push_back({tl, th});
  const auto rot = rotation_polys<Rational>(chart, s_var);
  std::vector<std::string> what;
  std::vector<std::pair<RPoly, int>> conditions;
  detail::append_contact_equations(sp, dp, rot, sys.equations, conditions, what);
  for (auto& [poly, sign] : conditions) sys.conditions.push_back({std::move(poly), sign});
  if (merged) {
    const detail::CurvaturePolys cs = detail::curvature_polys(sp[0], 0), cd = detail::curvature_polys(dp[0], 1);
    if (cs.straight || cd.straight)
      throw DomainError("deformable merged terminal: contact 1's robot patch or obstacle piece is straight (its curvature is identically 0)");
    const RPoly ns3 = cs.n * cs.n * cs.n, nd3 = cd.n * cd.n * cd.n;
    sys.equations.push_back((cs.k * cs.k * nd3 - cd.k * cd.k * ns3).without_constant_axes());
    what.push_back("curvature K (contact 1)");
    sys.equations.push_back((cs.m * nd3 - cd.m * ns3).without_constant_axes());
    what.push_back("curvature derivative M (contact 1)");
    sys.conditions.push_back({(cs.k * cd.k).without_constant_axes(), -1});
  }
  for (std::size_t e = 0; e < sys.equations.size(); ++e)
    if (sys.equations[e].sign() == Sign3::Zero)
      throw DomainError("deformable contact system: equation " + what[e] + " vanishes identically (a degenerate piece)");
  check_system(sys);
  return sys;
}

DeformableConfiguration DeformableContactBuilder::configuration(const std::vector<DeformableContactRef>& contacts, int chart,
                                                                const std::vector<double>& x) const {
  check_contacts(contacts, chart);
  const std::size_t k = contacts.size();
  if (x.size() != 2 * k + 2)
    throw DomainError("deformable contact: a solution point has " + std::to_string(2 * k + 2) + " coordinates (u1 v1 .. s t)");
  const double u = x[0], t = x[2 * k + 1];
  const auto h = patch(contacts.front().patch).to_bernstein(0, 1);
  auto at = [&](const BernsteinPoly<Rational>& p) { return p.cast<double>().evaluate({u, t}); };
  const double w = at(h[2]), sx = at(h[0]) / w, sy = at(h[1]) / w;
  DeformableConfiguration q;
  q.theta = chart_to_theta(chart, x[2 * k]);
  q.t = t;
  const double ct = std::cos(q.theta), st = std::sin(q.theta);
  const Vec2 d = obstacles_[static_cast<std::size_t>(contacts.front().obstacle.curve)].evaluate(x[1]);
  q.x = d[0] - (ct * sx - st * sy);
  q.y = d[1] - (st * sx + ct * sy);
  return q;
}

// ---- the implicit builder -------------------------------------------------------------------

ImplicitRobotSlice ImplicitRobotFamily::slice(const Rational& t) const {
  std::map<std::pair<int, int>, Rational> sum;
  for (const Term& term : terms) {
    Rational m = term.c;
    for (int e = 0; e < term.k; ++e) m = m * t;
    auto [it, fresh] = sum.try_emplace({term.i, term.j}, m);
    if (!fresh) it->second = it->second + m;
  }
  ImplicitRobotSlice s;
  s.box = box;
  for (const auto& [ij, c] : sum)
    if (!c.is_zero()) s.terms.push_back({ij.first, ij.second, c});
  return s;
}

namespace {

ImplicitRobotSlice placeholder_slice(const ImplicitRobotFamily& robot) {
  ImplicitRobotSlice s;
  s.box = robot.box;
  s.terms.push_back({1, 0, Rational(1)});
  return s;
}

}  // namespace

ImplicitDeformableBuilder::ImplicitDeformableBuilder(ImplicitRobotFamily robot, std::vector<NurbsCurve> obstacles)
    : robot_(std::move(robot)), pieces_(placeholder_slice(robot_), std::move(obstacles)) {
  int d = 0;
  for (const auto& t : robot_.terms) {
    if (t.i < 0 || t.j < 0 || t.k < 0) throw DomainError("implicit deformable contact: an exponent is negative");
    if (!t.c.is_zero()) d = std::max(d, t.i + t.j);
  }
  if (d < 1) throw DomainError("implicit deformable contact: the robot polynomial must have degree >= 1 in (X, Y)");
}

PolySystem<Rational> ImplicitDeformableBuilder::build(const ImplicitContactTuple& tuple, const Rational& t_lo,
                                                      const Rational& t_hi) const {
  pieces_.check_tuple(tuple);
  const std::size_t k = tuple.obstacles.size();
  if (k < 2) throw DomainError("implicit deformable contact " + to_string(tuple) + ": at least two contacts are needed");
  if (!(t_lo < t_hi) || t_lo < Rational(0) || t_hi > Rational(1))
    throw DomainError("implicit deformable contact: the t range must be a non-empty sub-range of [0, 1]");
  const auto tb = pieces_.translation_box(tuple);
  if (!(tb[0] < tb[2]) || !(tb[1] < tb[3]))
    throw DomainError("implicit deformable contact " + to_string(tuple) +
                      ": the pieces are too far apart for one robot to touch them");
  const auto& box = robot_.box;
  const int sv = static_cast<int>(k) + 2, tv = static_cast<int>(k) + 3;
  PolySystem<Rational> sys;
  sys.names.resize(k + 4);
  sys.box.resize(k + 4);
  for (std::size_t i = 0; i < k; ++i) {
    const auto sp = pieces_.span(tuple, i);
    sys.names[static_cast<std::size_t>(ImplicitContactBuilder::v_index(i))] = "v" + std::to_string(i + 1);
    sys.box[static_cast<std::size_t>(ImplicitContactBuilder::v_index(i))] = {sp[0], sp[1]};
  }
  sys.names[1] = "X1";
  sys.names[2] = "Y1";
  sys.names[static_cast<std::size_t>(sv)] = "s";
  sys.names[static_cast<std::size_t>(tv)] = "t";
  sys.box[1] = {box[0], box[2]};
  sys.box[2] = {box[1], box[3]};
  sys.box[static_cast<std::size_t>(sv)] = {Rational(-1), Rational(1)};
  sys.box[static_cast<std::size_t>(tv)] = {t_lo, t_hi};
  const RPoly X1 = RPoly::variable(1, box[0], box[2]), Y1 = RPoly::variable(2, box[1], box[3]);
  const auto rot = rotation_polys<Rational>(tuple.chart, sv);
  const auto dps = detail::implicit_obstacle_polys(pieces_, tuple, sys.box);
  // The coefficient of X^i Y^j: sum_k c t^k, a polynomial in t on [t_lo, t_hi].
  std::map<std::pair<int, int>, std::vector<MonomialTerm<Rational>>> grouped;
  for (const auto& term : robot_.terms)
    if (!term.c.is_zero()) grouped[{term.i, term.j}].push_back({{term.k}, term.c});
  std::vector<detail::ImplicitCoefficient> coefficients;
  for (const auto& [ij, terms] : grouped) {
    RPoly c = RPoly::from_monomials({tv}, {{t_lo, t_hi}}, terms).without_constant_axes();
    if (c.sign() == Sign3::Zero) continue;
    coefficients.push_back({ij.first, ij.second, std::move(c)});
  }
  std::vector<std::string> what;
  detail::append_implicit_contact_equations(coefficients, box, dps, X1, Y1, rot, sys, what);
  for (std::size_t e = 0; e < sys.equations.size(); ++e)
    if (sys.equations[e].sign() == Sign3::Zero)
      throw DomainError("implicit deformable contact " + to_string(tuple) + ": equation " + what[e] + " vanishes identically");
  check_system(sys);
  return sys;
}

DeformableConfiguration ImplicitDeformableBuilder::configuration(const ImplicitContactTuple& tuple,
                                                                 const std::vector<double>& x) const {
  pieces_.check_tuple(tuple);
  const std::size_t k = tuple.obstacles.size();
  if (x.size() != k + 4)
    throw DomainError("implicit deformable contact: a solution point has " + std::to_string(k + 4) +
                      " coordinates (v1 X1 Y1 v2 .. s t)");
  DeformableConfiguration q;
  q.theta = chart_to_theta(tuple.chart, x[k + 2]);
  q.t = x[k + 3];
  const double ct = std::cos(q.theta), st = std::sin(q.theta);
  const Vec2 d = pieces_.obstacles()[static_cast<std::size_t>(tuple.obstacles[0].curve)].evaluate(x[0]);
  q.x = d[0] - (ct * x[1] - st * x[2]);
  q.y = d[1] - (st * x[1] + ct * x[2]);
  return q;
}

}  // namespace kc
