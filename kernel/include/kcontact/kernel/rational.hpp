#pragma once
// Exact rationals (GMP). A thin value type over mpq_class without expression templates, so that
// `auto x = a * b;` in generic code is a number, never a lazy expression.
#include <gmpxx.h>

#include <compare>
#include <iosfwd>
#include <string>
#include <string_view>

#include "kcontact/kernel/error.hpp"

namespace kc {

class Rational {
 public:
  Rational() = default;
  Rational(int v) : q_(v) {}                     // NOLINT(google-explicit-constructor)
  Rational(long v) : q_(v) {}                    // NOLINT(google-explicit-constructor)
  Rational(long long v) : q_(static_cast<long>(v)) {}  // NOLINT
  Rational(long num, long den);                  // den != 0, else DomainError
  /// Exact value of a finite double (every double is a dyadic rational). Throws DomainError on NaN/inf.
  explicit Rational(double d);
  explicit Rational(const mpq_class& q) : q_(q) { q_.canonicalize(); }

  /// Parses "3", "-7/4", "0.1" (read exactly: 1/10), "1e-3", "-2.5E+2". Throws DomainError on bad text.
  static Rational parse(std::string_view text);

  const mpq_class& mpq() const { return q_; }
  mpq_srcptr get_mpq_t() const { return q_.get_mpq_t(); }

  Rational operator-() const { return Rational(mpq_class(-q_)); }
  Rational& operator+=(const Rational& o) { q_ += o.q_; return *this; }
  Rational& operator-=(const Rational& o) { q_ -= o.q_; return *this; }
  Rational& operator*=(const Rational& o) { q_ *= o.q_; return *this; }
  Rational& operator/=(const Rational& o);  // DomainError on division by zero

  friend Rational operator+(Rational a, const Rational& b) { return a += b; }
  friend Rational operator-(Rational a, const Rational& b) { return a -= b; }
  friend Rational operator*(Rational a, const Rational& b) { return a *= b; }
  friend Rational operator/(Rational a, const Rational& b) { return a /= b; }

  friend bool operator==(const Rational& a, const Rational& b) { return cmp(a.q_, b.q_) == 0; }
  friend std::strong_ordering operator<=>(const Rational& a, const Rational& b) {
    int c = cmp(a.q_, b.q_);
    return c < 0 ? std::strong_ordering::less
                 : (c > 0 ? std::strong_ordering::greater : std::strong_ordering::equal);
  }

  int sign() const { return sgn(q_); }
  bool is_zero() const { return sgn(q_) == 0; }
  /// Nearest double (ties to even); +-inf when out of range.
  double to_double() const;
  /// Largest double <= value / smallest double >= value.
  double to_double_down() const;
  double to_double_up() const;
  /// "p/q" or "p".
  std::string str() const;

 private:
  mpq_class q_;
};

Rational abs(const Rational& a);
std::ostream& operator<<(std::ostream& os, const Rational& a);
/// (n choose k) as an exact integer rational.
Rational binomial(int n, int k);

}  // namespace kc
