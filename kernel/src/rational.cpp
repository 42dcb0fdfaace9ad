#include "kcontact/kernel/rational.hpp"

#include <mpfr.h>

#include <cctype>
#include <cmath>
#include <limits>
#include <ostream>
#include <string>

namespace kc {

Rational::Rational(long num, long den) {
  if (den == 0) throw DomainError("rational with zero denominator");
  q_ = mpq_class(num, den);
  q_.canonicalize();
}

Rational::Rational(double d) {
  if (!std::isfinite(d)) throw DomainError("cannot convert a non-finite double to a rational");
  mpq_set_d(q_.get_mpq_t(), d);  // exact: every finite double is dyadic
}

Rational& Rational::operator/=(const Rational& o) {
  if (o.is_zero()) throw DomainError("exact division by zero");
  q_ /= o.q_;
  return *this;
}

namespace {

bool all_digits(std::string_view s) {
  if (s.empty()) return false;
  for (char c : s)
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
  return true;
}

mpz_class pow10(long e) {
  mpz_class r;
  mpz_ui_pow_ui(r.get_mpz_t(), 10, static_cast<unsigned long>(e));
  return r;
}

}  // namespace

Rational Rational::parse(std::string_view text) {
  auto bad = [&](const char* why) {
    return DomainError("not an exact rational or decimal number: \"" + std::string(text) + "\" (" + why + ")");
  };
  std::string_view s = text;
  if (s.empty()) throw bad("empty");
  if (auto slash = s.find('/'); slash != std::string_view::npos) {
    std::string_view num = s.substr(0, slash), den = s.substr(slash + 1);
    std::string_view numd = (!num.empty() && (num[0] == '-' || num[0] == '+')) ? num.substr(1) : num;
    if (!all_digits(numd) || !all_digits(den)) throw bad("expected p/q with integers p, q");
    mpz_class n(std::string(numd), 10), d(std::string(den), 10);  // base 10: a leading 0 is not octal
    if (d == 0) throw bad("zero denominator");
    if (!num.empty() && num[0] == '-') n = -n;
    mpq_class q(n, d);
    q.canonicalize();
    return Rational(q);
  }
  bool neg = false;
  if (s[0] == '-' || s[0] == '+') {
    neg = s[0] == '-';
    s.remove_prefix(1);
  }
  long exp10 = 0;
  if (auto e = s.find_first_of("eE"); e != std::string_view::npos) {
    std::string_view es = s.substr(e + 1);
    bool eneg = false;
    if (!es.empty() && (es[0] == '-' || es[0] == '+')) {
      eneg = es[0] == '-';
      es.remove_prefix(1);
    }
    if (!all_digits(es) || es.size() > 6) throw bad("bad exponent");
    exp10 = std::stol(std::string(es));
    if (eneg) exp10 = -exp10;
    s = s.substr(0, e);
  }
  std::string digits;
  if (auto dot = s.find('.'); dot != std::string_view::npos) {
    std::string_view ip = s.substr(0, dot), fp = s.substr(dot + 1);
    if ((ip.empty() && fp.empty()) || (!ip.empty() && !all_digits(ip)) || (!fp.empty() && !all_digits(fp)))
      throw bad("bad decimal");
    digits = std::string(ip) + std::string(fp);
    exp10 -= static_cast<long>(fp.size());
  } else {
    if (!all_digits(s)) throw bad("bad integer");
    digits = std::string(s);
  }
  if (exp10 > 100000 || exp10 < -100000) throw bad("exponent out of range");
  mpz_class n(digits, 10);
  if (neg) n = -n;
  mpq_class q;
  if (exp10 >= 0) {
    q = mpq_class(n * pow10(exp10));
  } else {
    q = mpq_class(n, pow10(-exp10));
  }
  q.canonicalize();
  return Rational(q);
}

namespace {
double to_double_rounded(const mpq_class& q, mpfr_rnd_t rnd) {
  // Fast path (no MPFR allocation) when numerator and denominator are exact doubles: the
  // quotient x = a / b is a faithful rounding of a / b in any rounding mode, and its remainder
  // x b - a is exactly representable, so std::fma gives its exact sign: whether x lies above or
  // below a / b. The directed roundings then take x or its neighbour; round-to-nearest takes
  // this path only when x is exact.
  const mpz_srcptr num = mpq_numref(q.get_mpq_t()), den = mpq_denref(q.get_mpq_t());
  if (mpz_sizeinbase(num, 2) <= 53 && mpz_sizeinbase(den, 2) <= 53) {
    const double a = mpz_get_d(num), b = mpz_get_d(den);  // exact; b >= 1
    const double x = a / b;
    const double rem = std::fma(x, b, -a);
    if (rem == 0) return x;
    const double inf = std::numeric_limits<double>::infinity();
    if (rnd == MPFR_RNDD) return rem > 0 ? std::nextafter(x, -inf) : x;
    if (rnd == MPFR_RNDU) return rem < 0 ? std::nextafter(x, inf) : x;
  }
  mpfr_t f;
  mpfr_init2(f, 53);
  mpfr_set_q(f, q.get_mpq_t(), rnd);
  double d = mpfr_get_d(f, rnd);  // exact: f already has 53 bits (subnormals rounded in rnd again)
  mpfr_clear(f);
  return d;
}
}  // namespace

double Rational::to_double() const { return to_double_rounded(q_, MPFR_RNDN); }
double Rational::to_double_down() const { return to_double_rounded(q_, MPFR_RNDD); }
double Rational::to_double_up() const { return to_double_rounded(q_, MPFR_RNDU); }

std::string Rational::str() const { return q_.get_str(10); }

Rational abs(const Rational& a) { return a.sign() < 0 ? -a : a; }

std::ostream& operator<<(std::ostream& os, const Rational& a) { return os << a.str(); }

Rational binomial(int n, int k) {
  if (k < 0 || k > n) return Rational(0);
  mpz_class r;
  mpz_bin_uiui(r.get_mpz_t(), static_cast<unsigned long>(n), static_cast<unsigned long>(k));
  return Rational(mpq_class(r));
}

}  // namespace kc
