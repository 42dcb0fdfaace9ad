#pragma once
// Multiprecision intervals (MPFI: MPFR endpoints, outward rounding). The working precision of new
// values is a per-thread setting (default 128 bits); results take the larger operand precision.
// As for Interval, division by an interval containing zero gives the invalid state.
#include <mpfi.h>

#include <string>

#include "kcontact/kernel/rational.hpp"
#include "kcontact/kernel/tribool.hpp"

namespace kc {

class MpfrInterval {
 public:
  static void set_default_precision(long bits);
  static long default_precision();

  MpfrInterval();
  MpfrInterval(int v);  // NOLINT(google-explicit-constructor): exact
  explicit MpfrInterval(double d);
  MpfrInterval(double lo, double hi);
  explicit MpfrInterval(const Rational& q);  ///< outward
  MpfrInterval(const MpfrInterval& o);
  MpfrInterval(MpfrInterval&& o) noexcept;
  MpfrInterval& operator=(const MpfrInterval& o);
  MpfrInterval& operator=(MpfrInterval&& o) noexcept;
  ~MpfrInterval();

  static MpfrInterval invalid();

  bool is_valid() const { return valid_; }
  long precision() const;
  double lower() const;  ///< rounded down to double
  double upper() const;  ///< rounded up to double
  double mid() const;
  double width() const;  ///< rounded up
  bool contains(const Rational& q) const;
  bool contains_zero() const;
  /// Exact endpoints.
  Rational lower_exact() const;
  Rational upper_exact() const;
  Rational mid_exact() const;

  MpfrInterval operator-() const;
  MpfrInterval& operator+=(const MpfrInterval& o);
  MpfrInterval& operator-=(const MpfrInterval& o);
  MpfrInterval& operator*=(const MpfrInterval& o);
  MpfrInterval& operator/=(const MpfrInterval& o);
  friend MpfrInterval operator+(MpfrInterval a, const MpfrInterval& b) { return a += b; }
  friend MpfrInterval operator-(MpfrInterval a, const MpfrInterval& b) { return a -= b; }
  friend MpfrInterval operator*(MpfrInterval a, const MpfrInterval& b) { return a *= b; }
  friend MpfrInterval operator/(MpfrInterval a, const MpfrInterval& b) { return a /= b; }

  Sign3 sign() const;
  friend Tribool lt(const MpfrInterval& a, const MpfrInterval& b);
  friend Tribool le(const MpfrInterval& a, const MpfrInterval& b);
  friend Tribool eq(const MpfrInterval& a, const MpfrInterval& b);
  friend MpfrInterval hull(const MpfrInterval& a, const MpfrInterval& b);
  friend MpfrInterval sqrt(const MpfrInterval& a);
  friend MpfrInterval abs(const MpfrInterval& a);
  friend MpfrInterval atan(const MpfrInterval& a);
  friend MpfrInterval square(const MpfrInterval& a);
  std::string str() const;

  mpfi_srcptr raw() const { return v_; }

 private:
  struct NoInit {};
  explicit MpfrInterval(NoInit, long prec);
  mpfi_t v_;
  bool valid_ = true;
};

// Namespace-scope declarations of the friends above (so kc::lt etc. are found by qualified lookup).
Tribool lt(const MpfrInterval& a, const MpfrInterval& b);
Tribool le(const MpfrInterval& a, const MpfrInterval& b);
Tribool eq(const MpfrInterval& a, const MpfrInterval& b);
MpfrInterval hull(const MpfrInterval& a, const MpfrInterval& b);
MpfrInterval sqrt(const MpfrInterval& a);
MpfrInterval abs(const MpfrInterval& a);
MpfrInterval square(const MpfrInterval& a);
MpfrInterval atan(const MpfrInterval& a);

}  // namespace kc
