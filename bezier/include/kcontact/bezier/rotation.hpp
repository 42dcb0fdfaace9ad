#pragma once
// The exact rational rotation (DESIGN.md section 2). With s = tan(phi / 2) in [-1, 1]:
//   cos phi = (1 - s^2) / (1 + s^2),  sin phi = 2 s / (1 + s^2),  phi in [-pi/2, pi/2].
// Chart 0: theta = phi. Chart 1: theta = phi + pi (the robot negated). Two charts cover the
// circle; s = 1 of one chart is s = -1 of the other.
#include <array>

#include "kcontact/bezier/bernstein_poly.hpp"
#include "kcontact/kernel/rational.hpp"

namespace kc {

struct ChartPoint {
  int chart = 0;  ///< 0 or 1
  double s = 0;   ///< in [-1, 1]
};

/// theta (any real) to (chart, s): chart 0 when cos theta >= 0 (ties at |theta| = pi/2 go to chart 0).
ChartPoint theta_to_chart(double theta);
/// (chart, s) to theta in (-pi, pi].
double chart_to_theta(int chart, double s);
/// Enclosure of theta for s in [s_lo, s_hi] (MPFR, outward), as {lo, hi} doubles: theta =
/// 2 atan(s) (+ pi in chart 1) is increasing in s. Chart 0 gives a sub-interval of [-pi/2, pi/2].
/// Chart 1 gives a sub-interval of (-pi, -pi/2] when s_lo > 0 and of [pi/2, pi] when s_hi <= 0,
/// as chart_to_theta does; a range with s_lo <= 0 < s_hi crosses theta = pi and is returned
/// unwrapped, [lo, hi] with lo <= pi < hi (compare modulo 2 pi). Requires s_lo <= s_hi.
std::array<double, 2> chart_to_theta_enclosure(int chart, const Rational& s_lo, const Rational& s_hi);

/// R(s) as polynomials: {c, sn, w} with cos theta = c / w, sin theta = sn / w, w = 1 + s^2 > 0,
/// each a Bernstein polynomial in unknown `var` over [s_lo, s_hi] (a sub-range of [-1, 1]).
/// Chart 1 negates c and sn. All three have degree 2 (2s is degree-elevated) with exact
/// coefficients on [a, b] = [s_lo, s_hi]: 1 - s^2: (1 - a^2, 1 - ab, 1 - b^2); 2s: (2a, a + b, 2b);
/// 1 + s^2: (1 + a^2, 1 + ab, 1 + b^2) (converted to T outward for intervals).
template <Scalar T>
std::array<BernsteinPoly<T>, 3> rotation_polys(int chart, int var, const Rational& s_lo = Rational(-1),
                                               const Rational& s_hi = Rational(1));

/// Exact rotation of a rational point by the rational chart parameter s:
/// returns (R p) * (1 + s^2), i.e. the numerators.
std::array<Rational, 2> rotate_numerators(int chart, const Rational& s, const std::array<Rational, 2>& p);

}  // namespace kc
