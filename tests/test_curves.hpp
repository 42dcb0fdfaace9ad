#pragma once
// Exact test curves shared by the tests: ellipses as rational quadratic NURBS and segments.
#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include "kcontact/bezier/nurbs_curve.hpp"
#include "kcontact/contact/implicit_contact.hpp"

namespace kc::test_curves {

inline Rational q(long p, long d = 1) { return Rational(p) / Rational(d); }

/// The ellipse (x - cx)^2 / a^2 + (y - cy)^2 / b^2 = 1 as an exact rational quadratic NURBS:
/// four arcs of the unit circle with half-angles alpha (cos 3/5) and beta (cos 4/5),
/// alpha + beta = pi / 2, rational joints and weights, knot spans sin(half-angle) so that
/// |C'| = 2 everywhere on the unit circle (C^1 at every knot and at the seam), scaled by (a, b).
/// Counter-clockwise, or clockwise when mirrored (ccw = false).
inline NurbsCurve ellipse(const Rational& a, const Rational& b, const Rational& cx = Rational(0),
                          const Rational& cy = Rational(0), bool ccw = true) {
  const std::vector<std::array<Rational, 2>> unit = {
      {q(1), q(0)},   {q(1), q(4, 3)},  {q(-7, 25), q(24, 25)}, {q(-1), q(3, 4)}, {q(-1), q(0)},
      {q(-1), q(-4, 3)}, {q(7, 25), q(-24, 25)}, {q(1), q(-3, 4)}, {q(1), q(0)}};
  std::vector<RPoint> pts;
  for (const auto& p : unit) pts.push_back({cx + a * p[0], cy + (ccw ? b : -b) * p[1]});
  std::vector<Rational> w = {q(1), q(3, 5), q(1), q(4, 5), q(1), q(3, 5), q(1), q(4, 5), q(1)};
  std::vector<Rational> k = {q(0), q(0), q(0), q(4, 5), q(4, 5), q(7, 5), q(7, 5), q(11, 5), q(11, 5),
                             q(14, 5), q(14, 5), q(14, 5)};
  return NurbsCurve(2, k, pts, w, true);
}

/// A straight segment from p to r as a degree-2 NURBS (solid on its left).
inline NurbsCurve segment(const RPoint& p, const RPoint& r) {
  const RPoint m = {(p[0] + r[0]) / Rational(2), (p[1] + r[1]) / Rational(2)};
  return NurbsCurve(2, {q(0), q(0), q(0), q(1), q(1), q(1)}, {p, m, r}, {}, false);
}

/// The parameter in [0, hi], rounded to a multiple of 1/1024, where curve c is at polar angle
/// `degrees` about `centre` (bisection: the angle must increase with the parameter on [0, hi]).
inline Rational parameter_at_angle(const NurbsCurve& c, const std::array<double, 2>& centre, double degrees, double hi) {
  double lo = 0;
  for (int it = 0; it < 60; ++it) {
    const double m = (lo + hi) / 2;
    const auto p = c.evaluate(m);
    (std::atan2(p[1] - centre[1], p[0] - centre[0]) * 180 / std::numbers::pi < degrees ? lo : hi) = m;
  }
  return Rational(std::round(lo * 1024) / 1024);
}

/// y = -h (solid below, right to left: x = 4 - 8 v) and y = h (solid above: x = -4 + 8 v),
/// x in [-4, 4].
inline std::vector<NurbsCurve> lines(const Rational& h) {
  return {segment({q(4), -h}, {q(-4), -h}), segment({q(-4), h}, {q(4), h})};
}

/// The implicit robot (X / a)^2 + (Y / b)^2 - 1 < 0 in the box [-a - 1/2, a + 1/2] x [-b - 1/2, b + 1/2].
inline ImplicitRobotSlice implicit_ellipse(const Rational& a, const Rational& b) {
  ImplicitRobotSlice r;
  r.terms = {{2, 0, Rational(1) / (a * a)}, {0, 2, Rational(1) / (b * b)}, {0, 0, q(-1)}};
  r.box = {-a - q(1, 2), -b - q(1, 2), a + q(1, 2), b + q(1, 2)};
  return r;
}

/// The parameter in [lo, hi] where the curve's y is extreme (max when top), by golden-section
/// search.
inline double extreme_u(const NurbsCurve& c, double lo, double hi, bool top) {
  for (int it = 0; it < 200; ++it) {
    const double m1 = lo + (hi - lo) * 0.382, m2 = lo + (hi - lo) * 0.618;
    const double y1 = c.evaluate(m1)[1], y2 = c.evaluate(m2)[1];
    if ((y1 < y2) == top) lo = m1; else hi = m2;
  }
  return 0.5 * (lo + hi);
}

/// The ellipse (a cos phi, b sin phi): curvature and its arc-length derivative (counter-clockwise).
inline double ell_kappa(double a, double b, double phi) {
  const double s = std::sin(phi), c = std::cos(phi);
  return a * b / std::pow(a * a * s * s + b * b * c * c, 1.5);
}
inline double ell_dkappa(double a, double b, double phi) {
  const double s = std::sin(phi), c = std::cos(phi);
  return -3 * a * b * (a * a - b * b) * s * c / std::pow(a * a * s * s + b * b * c * c, 3);
}

struct AnglePair {
  double phi, psi;
};

/// Reference order-4 contacts of the ellipse robot (a, b) against the wall ellipse (A, B) seen
/// from inside (kappa_D = -kappa_E, dkappa_D = dkappa_E): kappa_e(phi) = kappa_E(psi) and
/// dkappa_e(phi) = dkappa_E(psi), with psi from kappa in closed form on its four branches and
/// phi by bisection on a fine grid.
inline std::vector<AnglePair> ellipse_reference(double a, double b, double A, double B) {
  std::vector<AnglePair> out;
  const double kmin = B / (A * A), kmax = A / (B * B);
  auto psi_of = [&](double phi, int branch, double* psi) {
    const double k = ell_kappa(a, b, phi);
    if (!(k > kmin && k < kmax)) return false;
    const double s2 = (std::pow(A * B / k, 2.0 / 3.0) - B * B) / (A * A - B * B);
    if (!(s2 > 0 && s2 < 1)) return false;
    const double p1 = std::asin(std::sqrt(s2));
    const double branches[4] = {p1, std::numbers::pi - p1, std::numbers::pi + p1, 2 * std::numbers::pi - p1};
    *psi = branches[branch];
    return true;
  };
  auto g = [&](double phi, int branch, bool* ok) {
    double psi = 0;
    *ok = psi_of(phi, branch, &psi);
    return *ok ? ell_dkappa(a, b, phi) - ell_dkappa(A, B, psi) : 0.0;
  };
  const int n = 200000;
  for (int branch = 0; branch < 4; ++branch)
    for (int i = 0; i < n; ++i) {
      double lo = 2 * std::numbers::pi * i / n, hi = 2 * std::numbers::pi * (i + 1) / n;
      bool ok1 = false, ok2 = false;
      double glo = g(lo, branch, &ok1);
      const double ghi = g(hi, branch, &ok2);
      if (!ok1 || !ok2 || (glo > 0) == (ghi > 0)) continue;
      for (int it = 0; it < 100; ++it) {
        const double mid = 0.5 * (lo + hi);
        bool ok = false;
        const double gm = g(mid, branch, &ok);
        if ((gm > 0) == (glo > 0)) lo = mid, glo = gm;
        else hi = mid;
      }
      double psi = 0;
      psi_of(0.5 * (lo + hi), branch, &psi);
      out.push_back({0.5 * (lo + hi), psi});
    }
  return out;
}

}  // namespace kc::test_curves
