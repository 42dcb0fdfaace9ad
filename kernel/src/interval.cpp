#include "kcontact/kernel/interval.hpp"

#include <cfenv>
#include <cmath>
#include <limits>
#include <sstream>

namespace kc {

thread_local int Interval::upward_depth_ = 0;

Interval::UpwardRounding::UpwardRounding() : saved_mode_(std::fegetround()) {
  std::fesetround(FE_UPWARD);
  ++upward_depth_;
}

Interval::UpwardRounding::~UpwardRounding() {
  --upward_depth_;
  std::fesetround(saved_mode_);
}

Interval::Interval(double d) : v_(std::isnan(d) ? 0.0 : d), valid_(!std::isnan(d)) {}

Interval::Interval(double lo, double hi)
    : v_(0.0), valid_(!(std::isnan(lo) || std::isnan(hi) || lo > hi)) {
  if (valid_) v_ = Base(lo, hi);
}

Interval::Interval(const Rational& q) : v_(q.to_double_down(), q.to_double_up()) {}

Interval Interval::invalid() { return Interval(Base(0.0), false); }

Interval Interval::entire() {
  const double inf = std::numeric_limits<double>::infinity();
  return Interval(Base(-inf, inf), true);
}

double Interval::mid() const {
  if (!valid_) return std::numeric_limits<double>::quiet_NaN();
  const double lo = v_.inf(), hi = v_.sup();
  if (std::isinf(lo) || std::isinf(hi)) {
    if (std::isinf(lo) && std::isinf(hi)) return 0.0;
    return std::isinf(lo) ? std::nextafter(hi, -std::numeric_limits<double>::infinity()) : std::nextafter(lo, std::numeric_limits<double>::infinity());
  }
  double m = lo + 0.5 * (hi - lo);  // round-to-nearest here; clamp keeps it inside
  if (m < lo) m = lo;
  if (m > hi) m = hi;
  return m;
}

double Interval::width() const {
  if (!valid_) return std::numeric_limits<double>::quiet_NaN();
  CGAL::Interval_nt<true> d = CGAL::Interval_nt<true>(v_.sup()) - CGAL::Interval_nt<true>(v_.inf());
  return d.sup();
}

bool Interval::contains(const Rational& q) const {
  if (!valid_) return false;
  if (std::isfinite(v_.inf()) && q < Rational(v_.inf())) return false;
  if (std::isfinite(v_.sup()) && q > Rational(v_.sup())) return false;
  if (v_.inf() == std::numeric_limits<double>::infinity()) return false;
  if (v_.sup() == -std::numeric_limits<double>::infinity()) return false;
  return true;
}

Sign3 Interval::sign() const {
  if (!valid_) return Sign3::Unknown;
  if (v_.inf() > 0) return Sign3::Positive;
  if (v_.sup() < 0) return Sign3::Negative;
  if (v_.inf() == 0 && v_.sup() == 0) return Sign3::Zero;
  return Sign3::Unknown;
}

Tribool lt(const Interval& a, const Interval& b) {
  if (!a.valid_ || !b.valid_) return Tribool::Unknown;
  if (a.upper() < b.lower()) return Tribool::True;
  if (a.lower() >= b.upper()) return Tribool::False;
  return Tribool::Unknown;
}

Tribool le(const Interval& a, const Interval& b) {
  if (!a.valid_ || !b.valid_) return Tribool::Unknown;
  if (a.upper() <= b.lower()) return Tribool::True;
  if (a.lower() > b.upper()) return Tribool::False;
  return Tribool::Unknown;
}

Tribool eq(const Interval& a, const Interval& b) {
  if (!a.valid_ || !b.valid_) return Tribool::Unknown;
  if (a.is_point() && b.is_point() && a.lower() == b.lower()) return Tribool::True;
  if (a.upper() < b.lower() || b.upper() < a.lower()) return Tribool::False;
  return Tribool::Unknown;
}

Interval hull(const Interval& a, const Interval& b) {
  if (!a.valid_ || !b.valid_) return Interval::invalid();
  return Interval(std::min(a.lower(), b.lower()), std::max(a.upper(), b.upper()));
}

Interval sqrt(const Interval& a) {
  if (!a.valid_ || a.lower() < 0) return Interval::invalid();
  return Interval(CGAL::sqrt(a.v_), true);
}

Interval abs(const Interval& a) {
  if (!a.valid_) return a;
  return Interval(CGAL::abs(a.v_), true);
}

Interval square(const Interval& a) {
  if (!a.valid_) return a;
  return Interval(CGAL::square(a.v_), true);
}

std::string Interval::str() const {
  if (!valid_) return "[invalid]";
  std::ostringstream os;
  os.precision(17);
  os << '[' << v_.inf() << ", " << v_.sup() << ']';
  return os.str();
}

}  // namespace kc
