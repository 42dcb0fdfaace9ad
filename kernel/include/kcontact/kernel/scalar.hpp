#pragma once
// One scalar concept for the four number types of kcontact, and the traits that generic code
// (Bernstein polynomials, the solver) uses to ask a number what it can promise.
//
//   double        the float build: same algorithms, no claims (certified == false)
//   Interval      double interval, outward rounding (CGAL Interval_nt)      certified
//   MpfrInterval  MPFI interval at a chosen precision                        certified
//   Rational      exact GMP rational                                         certified, exact
//
// Guarantees for certified types: every arithmetic result encloses the exact result of the
// operation applied to any points of the operands; sign()/lt()/le() answer True or False only
// when that holds for every point. For double the answers are just the float answers.
// hull() (convex hull of two enclosures) exists for the interval types only.
#include <cmath>
#include <concepts>
#include <cstdio>
#include <string>

#include "kcontact/kernel/interval.hpp"
#include "kcontact/kernel/mpfr_interval.hpp"
#include "kcontact/kernel/rational.hpp"
#include "kcontact/kernel/tribool.hpp"

namespace kc {

template <class T>
struct ScalarTraits;

template <>
struct ScalarTraits<double> {
  static constexpr bool is_interval = false;
  static constexpr bool is_exact = false;
  static constexpr bool certified = false;
  static constexpr const char* name = "float";
  static double from_rational(const Rational& q) { return q.to_double(); }
  static double from_double(double d) { return d; }
  static double lower(double a) { return a; }
  static double upper(double a) { return a; }
  static double to_double(double a) { return a; }
  static double midpoint(double a) { return a; }
  static double width(double) { return 0.0; }
  static bool is_valid(double a) { return !std::isnan(a); }
  static Sign3 sign(double a) {
    return std::isnan(a) ? Sign3::Unknown : (a > 0 ? Sign3::Positive : (a < 0 ? Sign3::Negative : Sign3::Zero));
  }
  static Tribool lt(double a, double b) { return (std::isnan(a) || std::isnan(b)) ? Tribool::Unknown : to_tribool(a < b); }
  static Tribool le(double a, double b) { return (std::isnan(a) || std::isnan(b)) ? Tribool::Unknown : to_tribool(a <= b); }
  static bool contains(double a, const Rational& q) { return Rational(a) == q; }
  static std::string str(double a) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", a);
    return buf;
  }
};

template <>
struct ScalarTraits<Interval> {
  static constexpr bool is_interval = true;
  static constexpr bool is_exact = false;
  static constexpr bool certified = true;
  static constexpr const char* name = "interval";
  static Interval from_rational(const Rational& q) { return Interval(q); }
  static Interval from_double(double d) { return Interval(d); }
  static double lower(const Interval& a) { return a.lower(); }
  static double upper(const Interval& a) { return a.upper(); }
  static double to_double(const Interval& a) { return a.mid(); }
  static Interval midpoint(const Interval& a) { return Interval(a.mid()); }
  static double width(const Interval& a) { return a.width(); }
  static bool is_valid(const Interval& a) { return a.is_valid(); }
  static Sign3 sign(const Interval& a) { return a.sign(); }
  static Tribool lt(const Interval& a, const Interval& b) { return kc::lt(a, b); }
  static Tribool le(const Interval& a, const Interval& b) { return kc::le(a, b); }
  static bool contains(const Interval& a, const Rational& q) { return a.contains(q); }
  static Interval hull(const Interval& a, const Interval& b) { return kc::hull(a, b); }
  static std::string str(const Interval& a) { return a.str(); }
};

template <>
struct ScalarTraits<MpfrInterval> {
  static constexpr bool is_interval = true;
  static constexpr bool is_exact = false;
  static constexpr bool certified = true;
  static constexpr const char* name = "mpfr";
  static MpfrInterval from_rational(const Rational& q) { return MpfrInterval(q); }
  static MpfrInterval from_double(double d) { return MpfrInterval(d); }
  static double lower(const MpfrInterval& a) { return a.lower(); }
  static double upper(const MpfrInterval& a) { return a.upper(); }
  static double to_double(const MpfrInterval& a) { return a.mid(); }
  static MpfrInterval midpoint(const MpfrInterval& a) { return MpfrInterval(a.mid_exact()); }
  static double width(const MpfrInterval& a) { return a.width(); }
  static bool is_valid(const MpfrInterval& a) { return a.is_valid(); }
  static Sign3 sign(const MpfrInterval& a) { return a.sign(); }
  static Tribool lt(const MpfrInterval& a, const MpfrInterval& b) { return kc::lt(a, b); }
  static Tribool le(const MpfrInterval& a, const MpfrInterval& b) { return kc::le(a, b); }
  static bool contains(const MpfrInterval& a, const Rational& q) { return a.contains(q); }
  static MpfrInterval hull(const MpfrInterval& a, const MpfrInterval& b) { return kc::hull(a, b); }
  static std::string str(const MpfrInterval& a) { return a.str(); }
};

template <>
struct ScalarTraits<Rational> {
  static constexpr bool is_interval = false;
  static constexpr bool is_exact = true;
  static constexpr bool certified = true;
  static constexpr const char* name = "exact";
  static Rational from_rational(const Rational& q) { return q; }
  static Rational from_double(double d) { return Rational(d); }
  static double lower(const Rational& a) { return a.to_double_down(); }
  static double upper(const Rational& a) { return a.to_double_up(); }
  static double to_double(const Rational& a) { return a.to_double(); }
  static Rational midpoint(const Rational& a) { return a; }
  static double width(const Rational&) { return 0.0; }
  static bool is_valid(const Rational&) { return true; }
  static Sign3 sign(const Rational& a) {
    int s = a.sign();
    return s > 0 ? Sign3::Positive : (s < 0 ? Sign3::Negative : Sign3::Zero);
  }
  static Tribool lt(const Rational& a, const Rational& b) { return to_tribool(a < b); }
  static Tribool le(const Rational& a, const Rational& b) { return to_tribool(a <= b); }
  static bool contains(const Rational& a, const Rational& q) { return a == q; }
  static std::string str(const Rational& a) { return a.str(); }
};

/// What every kcontact number type provides (see the file comment for the guarantees).
template <class T>
concept Scalar = std::semiregular<T> && requires(const T a, const T b, const Rational q) {
  { a + b } -> std::same_as<T>;
  { a - b } -> std::same_as<T>;
  { a * b } -> std::same_as<T>;
  { a / b } -> std::same_as<T>;
  { -a } -> std::same_as<T>;
  { ScalarTraits<T>::from_rational(q) } -> std::same_as<T>;
  { ScalarTraits<T>::sign(a) } -> std::same_as<Sign3>;
  { ScalarTraits<T>::lower(a) } -> std::same_as<double>;
  { ScalarTraits<T>::upper(a) } -> std::same_as<double>;
  { ScalarTraits<T>::contains(a, q) } -> std::same_as<bool>;
  { ScalarTraits<T>::name } -> std::convertible_to<const char*>;
};

/// An enclosure type: results contain the exact value; hull() is the convex hull.
template <class T>
concept IntervalScalar = Scalar<T> && ScalarTraits<T>::is_interval;

/// Exact arithmetic: results are the exact values; comparisons are never Unknown.
template <class T>
concept ExactScalar = Scalar<T> && ScalarTraits<T>::is_exact;

/// A type whose answers may be reported as certified (interval or exact).
template <class T>
concept CertifiedScalar = Scalar<T> && ScalarTraits<T>::certified;

// Free-function spellings for generic code.
template <Scalar T> T from_rational(const Rational& q) { return ScalarTraits<T>::from_rational(q); }
template <Scalar T> T from_double(double d) { return ScalarTraits<T>::from_double(d); }
template <Scalar T> Sign3 sign_of(const T& a) { return ScalarTraits<T>::sign(a); }
template <Scalar T> double lower_of(const T& a) { return ScalarTraits<T>::lower(a); }
template <Scalar T> double upper_of(const T& a) { return ScalarTraits<T>::upper(a); }
template <Scalar T> double to_double_of(const T& a) { return ScalarTraits<T>::to_double(a); }
template <Scalar T> double width_of(const T& a) { return ScalarTraits<T>::width(a); }
template <Scalar T> bool encloses(const T& a, const Rational& q) { return ScalarTraits<T>::contains(a, q); }
template <Scalar T> Tribool less(const T& a, const T& b) { return ScalarTraits<T>::lt(a, b); }
template <Scalar T> Tribool less_equal(const T& a, const T& b) { return ScalarTraits<T>::le(a, b); }

/// Converts between kernels: exact where the target can hold the value, outward for intervals.
template <Scalar To, Scalar From>
To convert_scalar(const From& a) {
  if constexpr (std::same_as<To, From>) {
    return a;
  } else if constexpr (std::same_as<From, Rational>) {
    return ScalarTraits<To>::from_rational(a);
  } else if constexpr (std::same_as<From, double>) {
    return ScalarTraits<To>::from_double(a);
  } else if constexpr (std::same_as<To, double>) {
    return ScalarTraits<From>::to_double(a);
  } else if constexpr (std::same_as<From, Interval> && std::same_as<To, MpfrInterval>) {
    return MpfrInterval(a.lower(), a.upper());
  } else if constexpr (std::same_as<From, MpfrInterval> && std::same_as<To, Interval>) {
    return Interval(a.lower(), a.upper());
  } else {
    static_assert(!std::same_as<To, Rational>, "an interval has no exact rational value");
    return To{};
  }
}

}  // namespace kc
