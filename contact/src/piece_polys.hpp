#pragma once
// Bezier pieces as exact Bernstein polynomials for the contact builders (private to contact/).
#include <array>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "kcontact/bezier/bernstein_poly.hpp"
#include "kcontact/bezier/nurbs_curve.hpp"
#include "kcontact/kernel/error.hpp"
#include "kcontact/kernel/interval.hpp"
#include "kcontact/kernel/rational.hpp"

namespace kc::detail {

using RPoly = BernsteinPoly<Rational>;

/// Hull of an interval polynomial's coefficients (by the convex-hull property, an enclosure of its
/// values on its box); invalid when a coefficient is.
inline Interval coefficient_hull(const BernsteinPoly<Interval>& p) {
  const auto r = p.range();
  if (!r.lo.is_valid() || !r.hi.is_valid()) return Interval::invalid();
  return Interval(r.lo.lower(), r.hi.upper());
}

/// The same polynomial with every axis at its exact degree (trailing zero monomials dropped):
/// X' W - X W' has degree 2p - 2 but its product form has degree 2p - 1. Exact in Rational.
inline RPoly trim_degrees(const RPoly& p) {
  if (p.axes().empty()) return p;
  std::vector<int> vars;
  std::vector<std::pair<Rational, Rational>> domains;
  for (const auto& a : p.axes()) {
    vars.push_back(a.var);
    domains.emplace_back(a.lo, a.hi);
  }
  std::vector<MonomialTerm<Rational>> terms;
  for (auto& t : p.to_monomials())
    if (!t.coefficient.is_zero()) terms.push_back(std::move(t));
  if (terms.empty()) return RPoly::constant(Rational(0));
  return RPoly::from_monomials(vars, domains, terms).without_constant_axes();
}

/// Throws DomainError "NAME.PATH: problem" unless c validates (any degree >= 1).
inline void check_curve(const NurbsCurve& c, const std::string& name) {
  const auto issues = c.validate(1);
  if (issues.empty()) return;
  const auto& i = issues.front();
  throw DomainError(name + (i.path.empty() ? "" : "." + i.path) + ": " + i.message);
}

/// A Bezier piece as polynomials in unknown `var`: the point (x, y) / w and the tangent
/// numerator (dx, dy) (= C' for a polynomial piece, = C' w^2 for a rational one).
struct PiecePolys {
  bool polynomial = true;  ///< w is the constant 1
  RPoly x, y, w;
  RPoly dx, dy;
};

/// `homogeneous`: a polynomial piece too is taken as X / W with its constant weight (so that
/// it shares its end point, as a homogeneous point, with a rational neighbour).
inline PiecePolys piece_polys(const RationalBezierPiece& piece, int var, bool homogeneous = false) {
  PiecePolys r;
  r.polynomial = piece.is_polynomial() && !homogeneous;
  if (r.polynomial) {
    const Rational w0 = piece.hpoints.front()[2];
    std::vector<Rational> cx, cy;
    for (const auto& h : piece.hpoints) {
      cx.push_back(h[0] / w0);
      cy.push_back(h[1] / w0);
    }
    const BernsteinAxis axis{var, piece.degree, piece.u0, piece.u1};
    r.x = RPoly({axis}, std::move(cx));
    r.y = RPoly({axis}, std::move(cy));
    r.w = RPoly::constant(Rational(1));
    r.dx = trim_degrees(r.x.derivative(var));
    r.dy = trim_degrees(r.y.derivative(var));
  } else {
    auto h = piece.to_bernstein<Rational>(var);
    r.x = std::move(h[0]);
    r.y = std::move(h[1]);
    r.w = std::move(h[2]);
    const RPoly dw = r.w.derivative(var);
    r.dx = trim_degrees(r.x.derivative(var) * r.w - r.x * dw);
    r.dy = trim_degrees(r.y.derivative(var) * r.w - r.y * dw);
  }
  return r;
}

/// Range of the signed curvature cross(A, A') W^2 / |A|^3 of a piece over [lo, hi].
inline Interval curvature_range(const RationalBezierPiece& piece, const Rational& lo, const Rational& hi) {
  const PiecePolys pp = piece_polys(piece, 0);
  const RPoly ax = pp.dx, ay = pp.dy;
  const RPoly cross = ax * ay.derivative(0) - ay * ax.derivative(0);
  const RPoly num = pp.polynomial ? cross : cross * pp.w * pp.w;
  const RPoly speed2 = ax * ax + ay * ay;
  const std::vector<std::pair<Rational, Rational>> box{{lo, hi}};
  auto range = [&](const RPoly& p) {
    const RPoly r = p.axes().empty() ? p : p.restrict_to_box(box);
    const auto rr = r.cast<Interval>().range();
    return Interval(rr.lo.lower(), rr.hi.upper());
  };
  const Interval n = range(num), q = range(speed2);
  if (!(q.lower() > 0)) return Interval(-INFINITY, INFINITY);
  return n / (q * sqrt(q));
}

/// The exact value of a univariate (or constant) polynomial at v.
inline Rational value_at(const RPoly& p, const Rational& v) {
  return p.axes().empty() ? p.coefficients().front() : p.evaluate({v});
}

/// The range of a univariate (or constant) interval polynomial over [lo, hi]: restricted there
/// (interval de Casteljau), then the hull of its coefficients; entire when not finite.
inline Interval range_on(const BernsteinPoly<Interval>& p, const Rational& lo, const Rational& hi) {
  if (p.axes().empty()) return p.coefficients().front();
  const auto rr = p.restrict_to(p.axes().front().var, lo, hi).range();
  if (!rr.lo.is_valid() || !rr.hi.is_valid()) return Interval::entire();
  return Interval(rr.lo.lower(), rr.hi.upper());
}

/// p * (weight of the piece), skipping the product for a polynomial piece (weight 1).
inline RPoly times_weight(const RPoly& p, const PiecePolys& piece) { return piece.polynomial ? p : p * piece.w; }

/// The curvature polynomials of a piece in unknown `var` (curvature_contact.hpp's file comment):
/// with N = (dx, dy) the tangent numerator, k = W^2 cross(N, N'), n = |N|^2 and
/// m = W^2 (2 k' n - 3 k n'), so kappa = k / n^(3/2) and dkappa/dsigma = m / (2 n^3). Other axes
/// (the deformation t of a robot patch) are carried along: derivatives are taken along var only.
struct CurvaturePolys {
  RPoly k, n, m;
  bool straight = false;  ///< k is identically 0
};

inline CurvaturePolys curvature_polys(const PiecePolys& p, int var) {
  const RPoly ddx = p.dx.derivative(var), ddy = p.dy.derivative(var);
  const RPoly cross = p.dx * ddy - p.dy * ddx;
  CurvaturePolys r;
  r.k = trim_degrees(p.polynomial ? cross : p.w * p.w * cross);
  r.n = trim_degrees(p.dx * p.dx + p.dy * p.dy);
  r.straight = r.k.sign() == Sign3::Zero;
  const RPoly inner = r.k.derivative(var) * r.n * RPoly::constant(Rational(2)) - r.k * r.n.derivative(var) * RPoly::constant(Rational(3));
  r.m = trim_degrees(p.polynomial ? inner : p.w * p.w * inner);
  return r;
}

/// Appends the parametric robot's K-contact equations (eqs. (7), K = robot.size() >= 2) to sys:
/// chord x and y between contact 1 and contact i (i = 2..K), then the tangencies F_1 .. F_K, and
/// the anti-parallel conditions dot_i < 0. robot[i] / obstacle[i] are the contact's pieces as
/// polynomials in their unknowns; rot = {c, sn, w} (rotation.hpp). The chord is multiplied by
/// w W1 Wi Wo1 Woi > 0:
///   (Wi [R S1 numerator] - W1 [R Si numerator]) Wo1 Woi - w W1 Wi (Xo1 Woi - Xoi Wo1).
/// `what` gets one name per equation (for messages).
inline void append_contact_equations(const std::vector<PiecePolys>& robot, const std::vector<PiecePolys>& obstacle,
                                     const std::array<RPoly, 3>& rot, std::vector<RPoly>& equations,
                                     std::vector<std::pair<RPoly, int>>& conditions, std::vector<std::string>& what) {
  const std::size_t k = robot.size();
  const RPoly& c = rot[0];
  const RPoly& sn = rot[1];
  const RPoly& w = rot[2];
  const PiecePolys& s1 = robot[0];
  const PiecePolys& d1 = obstacle[0];
  const RPoly r1x = c * s1.x - sn * s1.y, r1y = sn * s1.x + c * s1.y;
  for (std::size_t i = 1; i < k; ++i) {
    const PiecePolys& si = robot[i];
    const PiecePolys& di = obstacle[i];
    const RPoly rix = c * si.x - sn * si.y, riy = sn * si.x + c * si.y;
    const RPoly w1i = times_weight(times_weight(w, s1), si);
    auto chord = [&](const RPoly& a1, const RPoly& ai, const RPoly& o1, const RPoly& oi) {
      const RPoly robot_part = times_weight(times_weight(times_weight(a1, si) - times_weight(ai, s1), d1), di);
      const RPoly obstacle_part = w1i * (times_weight(o1, di) - times_weight(oi, d1));
      return (robot_part - obstacle_part).without_constant_axes();
    };
    equations.push_back(chord(r1x, rix, d1.x, di.x));
    equations.push_back(chord(r1y, riy, d1.y, di.y));
    what.push_back("chord x (contacts 1, " + std::to_string(i + 1) + ")");
    what.push_back("chord y (contacts 1, " + std::to_string(i + 1) + ")");
  }
  // Tangency and the anti-parallel side-condition per contact: R S' against D'.
  for (std::size_t i = 0; i < k; ++i) {
    const PiecePolys& si = robot[i];
    const PiecePolys& di = obstacle[i];
    const RPoly tx = c * si.dx - sn * si.dy, ty = sn * si.dx + c * si.dy;
    equations.push_back((tx * di.dy - ty * di.dx).without_constant_axes());
    conditions.push_back({(tx * di.dx + ty * di.dy).without_constant_axes(), -1});
    what.push_back("tangency F_" + std::to_string(i + 1));
  }
}


}  // namespace kc::detail
