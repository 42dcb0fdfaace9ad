#pragma once
// Bezier pieces as exact Bernstein polynomials for the contact builders (private to contact/).
#include <utility>
#include <vector>

#include "kcontact/bezier/bernstein_poly.hpp"
#include "kcontact/bezier/nurbs_curve.hpp"
#include "kcontact/kernel/rational.hpp"

namespace kc::detail {

using RPoly = BernsteinPoly<Rational>;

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

/// A Bezier piece as polynomials in unknown `var`: the point (x, y) / w and the tangent
/// numerator (dx, dy) (= C' for a polynomial piece, = C' w^2 for a rational one).
struct PiecePolys {
  bool polynomial = true;  ///< w is the constant 1
  RPoly x, y, w;
  RPoly dx, dy;
};

inline PiecePolys piece_polys(const RationalBezierPiece& piece, int var) {
  PiecePolys r;
  r.polynomial = piece.is_polynomial();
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

/// p * (weight of the piece), skipping the product for a polynomial piece (weight 1).
inline RPoly times_weight(const RPoly& p, const PiecePolys& piece) { return piece.polynomial ? p : p * piece.w; }


}  // namespace kc::detail
