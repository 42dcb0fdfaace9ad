// Kernel tests: every operation of every kernel against exact GMP rationals (Arb-style enclosure
// properties), the three-valued comparisons, conversions, and the start-up self-check.
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <limits>

#include "kcontact/kernel/scalar.hpp"
#include "kcontact/kernel/self_check.hpp"

namespace {

using kc::Interval;
using kc::MpfrInterval;
using kc::Rational;

// A random rational p/q with |p| < 2^20, 1 <= q < 2^12: denominators that are not powers of two,
// so conversion to double really rounds.
rc::Gen<Rational> gen_rational() {
  return rc::gen::map(rc::gen::pair(rc::gen::inRange<long>(-(1L << 20), 1L << 20), rc::gen::inRange<long>(1, 1L << 12)),
                      [](std::pair<long, long> pq) { return Rational(pq.first, pq.second); });
}

// An interval kernel value built from a random exact interval [a, b], together with an exact
// point inside it (the point the exact reference is computed at).
template <class T>
struct Sampled {
  T value;
  Rational point;
};

template <class T>
Sampled<T> sample_interval() {
  Rational a = *gen_rational();
  Rational w = Rational(*rc::gen::inRange<long>(0, 1000), 997);  // width in [0, ~1]
  Rational f = Rational(*rc::gen::inRange<long>(0, 64), 64);     // where the point sits
  if (*rc::gen::inRange(0, 4) == 0) w = Rational(0);             // point intervals too
  Rational b = a + w;
  T lo = kc::from_rational<T>(a), hi = kc::from_rational<T>(b);
  return {kc::ScalarTraits<T>::hull(lo, hi), a + f * w};
}

template <class T>
void check_binary_enclosures() {
  auto x = sample_interval<T>();
  auto y = sample_interval<T>();
  RC_ASSERT(kc::encloses(x.value, x.point));
  RC_ASSERT(kc::encloses(x.value + y.value, x.point + y.point));
  RC_ASSERT(kc::encloses(x.value - y.value, x.point - y.point));
  RC_ASSERT(kc::encloses(x.value * y.value, x.point * y.point));
  RC_ASSERT(kc::encloses(-x.value, -x.point));
  T q = x.value / y.value;
  if (y.value.contains_zero()) {
    RC_ASSERT(!q.is_valid());  // the error state, not a crash
    RC_ASSERT(kc::sign_of(q) == kc::Sign3::Unknown);
  } else {
    RC_ASSERT(kc::encloses(q, x.point / y.point));
  }
  // Comparisons: True/False must hold for the exact points.
  kc::Tribool l = kc::less(x.value, y.value);
  if (l == kc::Tribool::True) RC_ASSERT(x.point < y.point);
  if (l == kc::Tribool::False) RC_ASSERT(x.point >= y.point);
  kc::Tribool le = kc::less_equal(x.value, y.value);
  if (le == kc::Tribool::True) RC_ASSERT(x.point <= y.point);
  if (le == kc::Tribool::False) RC_ASSERT(x.point > y.point);
  kc::Sign3 s = kc::sign_of(x.value);
  if (s == kc::Sign3::Positive) RC_ASSERT(x.point.sign() > 0);
  if (s == kc::Sign3::Negative) RC_ASSERT(x.point.sign() < 0);
  if (s == kc::Sign3::Zero) RC_ASSERT(x.point.sign() == 0);
  // Bounds and midpoint.
  RC_ASSERT(Rational(kc::lower_of(x.value)) <= x.point);
  RC_ASSERT(Rational(kc::upper_of(x.value)) >= x.point);
  if constexpr (std::is_same_v<T, Interval>) {
    RC_ASSERT(x.value.contains(Rational(x.value.mid())));
  } else {
    RC_ASSERT(x.value.contains(x.value.mid_exact()));
    RC_ASSERT(Rational(x.value.width()) >= x.value.upper_exact() - x.value.lower_exact());
  }
  if constexpr (std::is_same_v<T, Interval>)
    RC_ASSERT(Rational(x.value.width()) >= Rational(x.value.upper()) - Rational(x.value.lower()));
}

template <class T>
void check_conversion() {
  Rational q = *gen_rational();
  T t = kc::from_rational<T>(q);
  RC_ASSERT(kc::encloses(t, q));
  RC_ASSERT(Rational(kc::lower_of(t)) <= q);
  RC_ASSERT(Rational(kc::upper_of(t)) >= q);
  // Outward but tight: at most one double step away on each side.
  RC_ASSERT(std::nextafter(kc::lower_of(t), INFINITY) >= q.to_double_down());
}

}  // namespace

TEST(SelfCheck, Passes) {
  auto r = kc::run_self_check();
  for (auto& f : r.failures) ADD_FAILURE() << f;
  EXPECT_TRUE(r.ok);
  EXPECT_NO_THROW(kc::require_self_check());
}

RC_GTEST_PROP(IntervalKernel, OperationsEncloseExactResults, ()) { check_binary_enclosures<Interval>(); }
RC_GTEST_PROP(MpfrKernel, OperationsEncloseExactResults, ()) { check_binary_enclosures<MpfrInterval>(); }
RC_GTEST_PROP(IntervalKernel, ConversionFromRationalIsOutwardAndTight, ()) { check_conversion<Interval>(); }
RC_GTEST_PROP(MpfrKernel, ConversionFromRationalIsOutward, ()) { check_conversion<MpfrInterval>(); }

RC_GTEST_PROP(ExactKernel, ArithmeticMatchesGmp, ()) {
  Rational a = *gen_rational(), b = *gen_rational();
  mpq_class qa = a.mpq(), qb = b.mpq();
  RC_ASSERT((a + b).mpq() == mpq_class(qa + qb));
  RC_ASSERT((a - b).mpq() == mpq_class(qa - qb));
  RC_ASSERT((a * b).mpq() == mpq_class(qa * qb));
  if (!b.is_zero()) {
    RC_ASSERT((a / b).mpq() == mpq_class(qa / qb));
  } else {
    RC_ASSERT_THROWS_AS(a / b, kc::DomainError);
  }
  RC_ASSERT(kc::less(a, b) == kc::to_tribool(qa < qb));
  RC_ASSERT(Rational(a.to_double_down()) <= a);
  RC_ASSERT(Rational(a.to_double_up()) >= a);
}

// The directed conversions are the tightest doubles: exact rational checks, for numerators and
// denominators of 1 to 64 bits (up to 53 bits both take the fast fma path of rational.cpp,
// beyond it MPFR), in the default rounding mode and under upward rounding.
RC_GTEST_PROP(ExactKernel, DirectedConversionsAreTheNearestDoubles, ()) {
  auto big = [](int bits) {
    mpz_class z(1);
    z <<= bits - 1;  // the top bit set: exactly `bits` bits
    z += mpz_class(static_cast<unsigned long>(*rc::gen::arbitrary<unsigned long>())) % z;
    return z;
  };
  // Half the cases have a numerator or denominator too wide for the fast path.
  const bool wide = *rc::gen::arbitrary<bool>();
  int nb = *rc::gen::inRange(1, 54), db = *rc::gen::inRange(1, 54);
  if (wide) (*rc::gen::arbitrary<bool>() ? nb : db) = *rc::gen::inRange(54, 65);
  mpz_class n = big(nb);
  if (*rc::gen::arbitrary<bool>()) n = -n;
  const Rational q{mpq_class(n, big(db))};
  RC_TAG(nb <= 53 && db <= 53 ? "fast" : "mpfr");
  auto check = [&q]() {
    const double lo = q.to_double_down(), hi = q.to_double_up(), ne = q.to_double();
    RC_ASSERT(Rational(lo) <= q);
    RC_ASSERT(Rational(hi) >= q);
    if (Rational(lo) != q) {
      RC_ASSERT(Rational(std::nextafter(lo, INFINITY)) > q);
      RC_ASSERT(std::nextafter(lo, INFINITY) == hi);
    } else {
      RC_ASSERT(lo == hi);
    }
    RC_ASSERT(ne == lo || ne == hi);
  };
  check();
  {
    const Interval::UpwardRounding up;
    check();
  }
}

RC_GTEST_PROP(FloatKernel, ArithmeticWithinOneRounding, ()) {
  Rational a = *gen_rational(), b = *gen_rational();
  double da = a.to_double(), db = b.to_double();
  // Each operation on doubles is the exact result of the double inputs rounded once (rel. 2^-53).
  auto close = [](double got, const Rational& exact) {
    Rational err = kc::abs(Rational(got) - exact);
    return err <= kc::abs(exact) * Rational(1, 1L << 52) ;
  };
  RC_ASSERT(close(da + db, Rational(da) + Rational(db)));
  RC_ASSERT(close(da * db, Rational(da) * Rational(db)));
  if (db != 0) RC_ASSERT(close(da / db, Rational(da) / Rational(db)));
  RC_ASSERT(kc::ScalarTraits<double>::certified == false);
}

TEST(Rational, ParsesDecimalsExactly) {
  EXPECT_EQ(Rational::parse("0.1"), Rational(1, 10));
  EXPECT_EQ(Rational::parse("-7/4"), Rational(-7, 4));
  EXPECT_EQ(Rational::parse("1e-3"), Rational(1, 1000));
  EXPECT_EQ(Rational::parse("-2.5E+2"), Rational(-250));
  EXPECT_EQ(Rational::parse("+3"), Rational(3));
  EXPECT_EQ(Rational::parse("6/4"), Rational(3, 2));
  // Leading zeros are decimal, never octal.
  EXPECT_EQ(Rational::parse("0.10"), Rational(1, 10));
  EXPECT_EQ(Rational::parse("0.09"), Rational(9, 100));
  EXPECT_EQ(Rational::parse("012"), Rational(12));
  EXPECT_EQ(Rational::parse("1/010"), Rational(1, 10));
  for (const char* bad : {"", "abc", "1/0", "1.2.3", "1e", "--1", "1/-2", "0x10", "1e9999999"})
    EXPECT_THROW(Rational::parse(bad), kc::DomainError) << bad;
  EXPECT_THROW(Rational{std::numeric_limits<double>::quiet_NaN()}, kc::DomainError);
  EXPECT_THROW((Rational{1, 0}), kc::DomainError);
}

TEST(Interval, DivisionByZeroIsAnErrorStateThatPropagates) {
  Interval z(-1.0, 2.0);
  Interval q = Interval(1) / z;
  EXPECT_FALSE(q.is_valid());
  EXPECT_FALSE((q + Interval(1)).is_valid());
  EXPECT_EQ(kc::lt(q, Interval(5)), kc::Tribool::Unknown);
  EXPECT_FALSE(q.contains(Rational(0)));
  EXPECT_FALSE((Interval(1) / Interval(0)).is_valid());
  MpfrInterval mq = MpfrInterval(1) / MpfrInterval(-1.0, 1.0);
  EXPECT_FALSE(mq.is_valid());
  EXPECT_EQ(mq.sign(), kc::Sign3::Unknown);
  EXPECT_FALSE(Interval(2.0, 1.0).is_valid());
}

TEST(Interval, ThreeValuedComparisons) {
  EXPECT_EQ(kc::lt(Interval(0.0, 1.0), Interval(2.0, 3.0)), kc::Tribool::True);
  EXPECT_EQ(kc::lt(Interval(0.0, 2.0), Interval(1.0, 3.0)), kc::Tribool::Unknown);
  EXPECT_EQ(kc::lt(Interval(3.0, 4.0), Interval(1.0, 3.0)), kc::Tribool::False);
  EXPECT_EQ(Interval(-1.0, 1.0).sign(), kc::Sign3::Unknown);
  EXPECT_EQ(Interval(0.0).sign(), kc::Sign3::Zero);
  EXPECT_EQ(Interval(0.0, 1.0).sign(), kc::Sign3::Unknown);
  EXPECT_EQ(kc::sqrt(Interval(-1.0, 4.0)).is_valid(), false);
  EXPECT_TRUE(kc::sqrt(Interval(2.0)).contains(Rational(1414213562, 1000000000)) == false);
  Interval r2 = kc::sqrt(Interval(2.0));
  EXPECT_LT(r2.lower() * r2.lower(), 2.0 + 1e-15);
  EXPECT_TRUE(kc::square(Interval(-1.0, 2.0)).lower() == 0.0);
}

TEST(MpfrInterval, PrecisionIsHonoured) {
  long old = MpfrInterval::default_precision();
  MpfrInterval::set_default_precision(300);
  MpfrInterval third = MpfrInterval(1) / MpfrInterval(3);
  EXPECT_EQ(third.precision(), 300);
  EXPECT_TRUE(third.contains(Rational(1, 3)));
  EXPECT_LT(third.width(), 1e-89);
  EXPECT_GT(third.width(), 0.0);
  MpfrInterval::set_default_precision(old);
  EXPECT_THROW(MpfrInterval::set_default_precision(0), kc::DomainError);
  MpfrInterval a = kc::atan(MpfrInterval(1));
  EXPECT_LE(a.lower(), M_PI / 4);
  EXPECT_GE(a.upper(), M_PI / 4);
}
