#include "kcontact/kernel/mpfr_interval.hpp"

#include <mpfr.h>

#include <cmath>
#include <limits>
#include <utility>

namespace kc {

namespace {
thread_local long g_precision = 128;

Rational mpfr_to_rational(mpfr_srcptr f) {
  mpq_class q;
  mpz_class m;
  mpfr_exp_t e = mpfr_get_z_2exp(m.get_mpz_t(), f);
  q = mpq_class(m);
  if (e >= 0) {
    mpq_mul_2exp(q.get_mpq_t(), q.get_mpq_t(), static_cast<mp_bitcnt_t>(e));
  } else {
    mpq_div_2exp(q.get_mpq_t(), q.get_mpq_t(), static_cast<mp_bitcnt_t>(-e));
  }
  return Rational(q);
}
}  // namespace

void MpfrInterval::set_default_precision(long bits) {
  if (bits < MPFR_PREC_MIN || bits > 1L << 20) throw DomainError("MPFR precision out of range");
  g_precision = bits;
}
long MpfrInterval::default_precision() { return g_precision; }

MpfrInterval::MpfrInterval(NoInit, long prec) { mpfi_init2(v_, prec); }

MpfrInterval::MpfrInterval() : MpfrInterval(NoInit{}, g_precision) { mpfi_set_si(v_, 0); }
MpfrInterval::MpfrInterval(int v) : MpfrInterval(NoInit{}, g_precision) { mpfi_set_si(v_, v); }
MpfrInterval::MpfrInterval(double d) : MpfrInterval(NoInit{}, std::max<long>(g_precision, 53)) {
  if (std::isnan(d)) {
    valid_ = false;
    mpfi_set_si(v_, 0);
  } else {
    mpfi_set_d(v_, d);
  }
}
MpfrInterval::MpfrInterval(double lo, double hi) : MpfrInterval(NoInit{}, std::max<long>(g_precision, 53)) {
  if (std::isnan(lo) || std::isnan(hi) || lo > hi) {
    valid_ = false;
    mpfi_set_si(v_, 0);
  } else {
    mpfi_interv_d(v_, lo, hi);
  }
}
MpfrInterval::MpfrInterval(const Rational& q) : MpfrInterval(NoInit{}, g_precision) { mpfi_set_q(v_, q.get_mpq_t()); }

MpfrInterval::MpfrInterval(const MpfrInterval& o) : MpfrInterval(NoInit{}, o.precision()) {
  mpfi_set(v_, o.v_);
  valid_ = o.valid_;
}
MpfrInterval::MpfrInterval(MpfrInterval&& o) noexcept : MpfrInterval(NoInit{}, MPFR_PREC_MIN) {
  mpfi_swap(v_, o.v_);
  valid_ = o.valid_;
}
MpfrInterval& MpfrInterval::operator=(const MpfrInterval& o) {
  if (this != &o) {
    mpfi_set_prec(v_, o.precision());
    mpfi_set(v_, o.v_);
    valid_ = o.valid_;
  }
  return *this;
}
MpfrInterval& MpfrInterval::operator=(MpfrInterval&& o) noexcept {
  mpfi_swap(v_, o.v_);
  std::swap(valid_, o.valid_);
  return *this;
}
MpfrInterval::~MpfrInterval() { mpfi_clear(v_); }

MpfrInterval MpfrInterval::invalid() {
  MpfrInterval r;
  r.valid_ = false;
  return r;
}

long MpfrInterval::precision() const { return static_cast<long>(mpfi_get_prec(v_)); }

double MpfrInterval::lower() const {
  if (!valid_) return std::numeric_limits<double>::quiet_NaN();
  return mpfr_get_d(&v_[0].left, MPFR_RNDD);
}
double MpfrInterval::upper() const {
  if (!valid_) return std::numeric_limits<double>::quiet_NaN();
  return mpfr_get_d(&v_[0].right, MPFR_RNDU);
}
double MpfrInterval::mid() const {
  if (!valid_) return std::numeric_limits<double>::quiet_NaN();
  mpfr_t m;
  mpfr_init2(m, precision());
  mpfi_mid(m, v_);
  double d = mpfr_get_d(m, MPFR_RNDN);
  mpfr_clear(m);
  return d;
}
double MpfrInterval::width() const {
  if (!valid_) return std::numeric_limits<double>::quiet_NaN();
  mpfr_t w;
  mpfr_init2(w, precision());
  mpfr_sub(w, &v_[0].right, &v_[0].left, MPFR_RNDU);
  double d = mpfr_get_d(w, MPFR_RNDU);
  mpfr_clear(w);
  return d;
}
bool MpfrInterval::contains(const Rational& q) const {
  if (!valid_) return false;
  return mpfr_cmp_q(&v_[0].left, q.get_mpq_t()) <= 0 && mpfr_cmp_q(&v_[0].right, q.get_mpq_t()) >= 0;
}
bool MpfrInterval::contains_zero() const { return valid_ && mpfi_has_zero(v_); }

Rational MpfrInterval::lower_exact() const {
  if (!valid_ || !mpfi_bounded_p(v_)) throw DomainError("no exact lower bound of an invalid or unbounded interval");
  return mpfr_to_rational(&v_[0].left);
}
Rational MpfrInterval::upper_exact() const {
  if (!valid_ || !mpfi_bounded_p(v_)) throw DomainError("no exact upper bound of an invalid or unbounded interval");
  return mpfr_to_rational(&v_[0].right);
}
Rational MpfrInterval::mid_exact() const { return (lower_exact() + upper_exact()) / Rational(2); }

MpfrInterval MpfrInterval::operator-() const {
  MpfrInterval r(NoInit{}, precision());
  mpfi_neg(r.v_, v_);
  r.valid_ = valid_;
  return r;
}

#define KC_MPFI_BINOP(OP, FN)                                                     \
  MpfrInterval& MpfrInterval::OP(const MpfrInterval& o) {                        \
    if (o.precision() > precision()) mpfi_round_prec(v_, o.precision());        \
    FN(v_, v_, o.v_);                                                             \
    valid_ = valid_ && o.valid_ && !mpfi_nan_p(v_);                              \
    return *this;                                                                 \
  }
KC_MPFI_BINOP(operator+=, mpfi_add)
KC_MPFI_BINOP(operator-=, mpfi_sub)
KC_MPFI_BINOP(operator*=, mpfi_mul)
#undef KC_MPFI_BINOP

MpfrInterval& MpfrInterval::operator/=(const MpfrInterval& o) {
  if (!valid_ || !o.valid_ || o.contains_zero()) {
    valid_ = false;
    return *this;
  }
  if (o.precision() > precision()) mpfi_round_prec(v_, o.precision());
  mpfi_div(v_, v_, o.v_);
  valid_ = !mpfi_nan_p(v_);
  return *this;
}

Sign3 MpfrInterval::sign() const {
  if (!valid_) return Sign3::Unknown;
  if (mpfr_sgn(&v_[0].left) > 0) return Sign3::Positive;
  if (mpfr_sgn(&v_[0].right) < 0) return Sign3::Negative;
  if (mpfr_zero_p(&v_[0].left) && mpfr_zero_p(&v_[0].right)) return Sign3::Zero;
  return Sign3::Unknown;
}

Tribool lt(const MpfrInterval& a, const MpfrInterval& b) {
  if (!a.valid_ || !b.valid_) return Tribool::Unknown;
  if (mpfr_less_p(&a.v_[0].right, &b.v_[0].left)) return Tribool::True;
  if (mpfr_greaterequal_p(&a.v_[0].left, &b.v_[0].right)) return Tribool::False;
  return Tribool::Unknown;
}
Tribool le(const MpfrInterval& a, const MpfrInterval& b) {
  if (!a.valid_ || !b.valid_) return Tribool::Unknown;
  if (mpfr_lessequal_p(&a.v_[0].right, &b.v_[0].left)) return Tribool::True;
  if (mpfr_greater_p(&a.v_[0].left, &b.v_[0].right)) return Tribool::False;
  return Tribool::Unknown;
}
Tribool eq(const MpfrInterval& a, const MpfrInterval& b) {
  if (!a.valid_ || !b.valid_) return Tribool::Unknown;
  if (mpfr_equal_p(&a.v_[0].left, &a.v_[0].right) && mpfr_equal_p(&b.v_[0].left, &b.v_[0].right) &&
      mpfr_equal_p(&a.v_[0].left, &b.v_[0].left))
    return Tribool::True;
  if (mpfr_less_p(&a.v_[0].right, &b.v_[0].left) || mpfr_less_p(&b.v_[0].right, &a.v_[0].left)) return Tribool::False;
  return Tribool::Unknown;
}
MpfrInterval hull(const MpfrInterval& a, const MpfrInterval& b) {
  if (!a.valid_ || !b.valid_) return MpfrInterval::invalid();
  MpfrInterval r(MpfrInterval::NoInit{}, std::max(a.precision(), b.precision()));
  mpfi_union(r.v_, a.v_, b.v_);
  return r;
}
MpfrInterval sqrt(const MpfrInterval& a) {
  MpfrInterval r(MpfrInterval::NoInit{}, a.precision());
  if (!a.valid_ || mpfr_sgn(&a.v_[0].left) < 0) {
    mpfi_set_si(r.v_, 0);
    r.valid_ = false;
    return r;
  }
  mpfi_sqrt(r.v_, a.v_);
  return r;
}
MpfrInterval abs(const MpfrInterval& a) {
  MpfrInterval r(MpfrInterval::NoInit{}, a.precision());
  mpfi_abs(r.v_, a.v_);
  r.valid_ = a.valid_;
  return r;
}
MpfrInterval atan(const MpfrInterval& a) {
  MpfrInterval r(MpfrInterval::NoInit{}, a.precision());
  mpfi_atan(r.v_, a.v_);
  r.valid_ = a.valid_;
  return r;
}
MpfrInterval square(const MpfrInterval& a) {
  MpfrInterval r(MpfrInterval::NoInit{}, a.precision());
  mpfi_sqr(r.v_, a.v_);
  r.valid_ = a.valid_;
  return r;
}

std::string MpfrInterval::str() const {
  if (!valid_) return "[invalid]";
  char* lo = nullptr;
  char* hi = nullptr;
  mpfr_asprintf(&lo, "%.20RDg", &v_[0].left);
  mpfr_asprintf(&hi, "%.20RUg", &v_[0].right);
  std::string s = std::string("[") + lo + ", " + hi + "]";
  mpfr_free_str(lo);
  mpfr_free_str(hi);
  return s;
}

}  // namespace kc
