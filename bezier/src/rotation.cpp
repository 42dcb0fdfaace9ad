#include "kcontact/bezier/rotation.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <numbers>

#include "kcontact/kernel/error.hpp"

namespace kc {

namespace {
void check_chart(int chart) {
  if (chart != 0 && chart != 1) throw DomainError("rotation chart must be 0 or 1, got " + std::to_string(chart));
}
}  // namespace

ChartPoint theta_to_chart(double theta) {
  constexpr double pi = std::numbers::pi;
  // Reduce to [-pi, pi] (std::remainder is exact for the reduction by the double 2 pi).
  double t = std::remainder(theta, 2 * pi);
  if (std::abs(t) <= pi / 2) return {0, std::clamp(std::tan(t / 2), -1.0, 1.0)};
  // theta = phi + pi with phi in [-pi/2, pi/2].
  const double phi = t > 0 ? t - pi : t + pi;
  return {1, std::clamp(std::tan(phi / 2), -1.0, 1.0)};
}

double chart_to_theta(int chart, double s) {
  check_chart(chart);
  constexpr double pi = std::numbers::pi;
  const double phi = 2 * std::atan(s);
  if (chart == 0) return phi;
  const double theta = phi + pi;
  return theta > pi ? theta - 2 * pi : theta;
}

std::array<double, 2> chart_to_theta_enclosure(int chart, const Rational& s_lo, const Rational& s_hi) {
  check_chart(chart);
  if (s_hi < s_lo) throw DomainError("chart_to_theta_enclosure: s_lo > s_hi");
  MpfrInterval lo = MpfrInterval(2) * atan(MpfrInterval(s_lo));
  MpfrInterval hi = MpfrInterval(2) * atan(MpfrInterval(s_hi));
  if (chart == 1) {
    const MpfrInterval pi = MpfrInterval(4) * atan(MpfrInterval(1));  // an enclosure of pi
    // s_lo > 0 means theta > pi on the whole range: wrap into (-pi, -pi/2].
    const MpfrInterval shift = s_lo.sign() > 0 ? pi - MpfrInterval(2) * pi : pi;
    lo = lo + shift;
    hi = hi + shift;
  }
  return {lo.lower(), hi.upper()};
}

template <Scalar T>
std::array<BernsteinPoly<T>, 3> rotation_polys(int chart, int var, const Rational& s_lo, const Rational& s_hi) {
  check_chart(chart);
  const Rational& a = s_lo;
  const Rational& b = s_hi;
  const Rational one(1);
  const Rational sign = chart == 0 ? one : -one;
  std::array<std::array<Rational, 3>, 3> c{{
      {sign * (one - a * a), sign * (one - a * b), sign * (one - b * b)},
      {sign * (a + a), sign * (a + b), sign * (b + b)},
      {one + a * a, one + a * b, one + b * b},
  }};
  std::array<BernsteinPoly<T>, 3> out;
  for (std::size_t k = 0; k < 3; ++k) {
    std::vector<T> coeffs;
    for (const auto& q : c[k]) coeffs.push_back(from_rational<T>(q));
    out[k] = BernsteinPoly<T>({BernsteinAxis{var, 2, s_lo, s_hi}}, std::move(coeffs));
  }
  return out;
}

std::array<Rational, 2> rotate_numerators(int chart, const Rational& s, const std::array<Rational, 2>& p) {
  check_chart(chart);
  Rational c = Rational(1) - s * s;
  Rational sn = s + s;
  if (chart == 1) {
    c = -c;
    sn = -sn;
  }
  return {c * p[0] - sn * p[1], sn * p[0] + c * p[1]};
}

template std::array<BernsteinPoly<double>, 3> rotation_polys<double>(int, int, const Rational&, const Rational&);
template std::array<BernsteinPoly<Interval>, 3> rotation_polys<Interval>(int, int, const Rational&, const Rational&);
template std::array<BernsteinPoly<MpfrInterval>, 3> rotation_polys<MpfrInterval>(int, int, const Rational&,
                                                                                 const Rational&);
template std::array<BernsteinPoly<Rational>, 3> rotation_polys<Rational>(int, int, const Rational&, const Rational&);

}  // namespace kc
