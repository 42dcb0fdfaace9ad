#pragma once
// Double intervals with outward rounding, on CGAL's Interval_nt<true> (each operation switches
// the FPU to upward rounding and back, so no caller-side guard is needed). Division by an
// interval containing zero yields the *invalid* state: it propagates through every operation,
// every comparison on it is Unknown, and is_valid() reports it. No exception, no crash.
#include <CGAL/Interval_nt.h>

#include <string>

#include "kcontact/kernel/rational.hpp"
#include "kcontact/kernel/tribool.hpp"

namespace kc {

class Interval {
  using Base = CGAL::Interval_nt<true>;
  using Fast = CGAL::Interval_nt<false>;  // assumes the FPU already rounds upward

 public:
  /// While an UpwardRounding object lives on this thread, the FPU rounds towards +inf and the
  /// interval operations skip CGAL's per-operation switch of the rounding mode (several times
  /// faster). Double arithmetic outside Interval is then rounded upward too: use it only around
  /// code whose plain double computations are approximations (the solver's), never around
  /// formatting or code that relies on round-to-nearest.
  class UpwardRounding {
   public:
    UpwardRounding();
    ~UpwardRounding();
    UpwardRounding(const UpwardRounding&) = delete;
    UpwardRounding& operator=(const UpwardRounding&) = delete;

   private:
    int saved_mode_;
  };

  Interval() : v_(0.0) {}
  Interval(int v) : v_(static_cast<double>(v)) {}  // NOLINT(google-explicit-constructor): exact
  explicit Interval(double d);                      // point interval; invalid if d is NaN
  Interval(double lo, double hi);                   // requires lo <= hi, else invalid
  /// Smallest double interval containing q (outward rounding).
  explicit Interval(const Rational& q);

  static Interval invalid();
  static Interval entire();

  bool is_valid() const { return valid_; }
  double lower() const { return v_.inf(); }
  double upper() const { return v_.sup(); }
  double mid() const;  ///< a double inside the interval (nearest to the exact midpoint)
  double width() const;  ///< upper - lower rounded up
  bool contains(double d) const { return valid_ && v_.inf() <= d && d <= v_.sup(); }
  bool contains(const Rational& q) const;
  bool contains_zero() const { return valid_ && v_.inf() <= 0.0 && 0.0 <= v_.sup(); }
  bool is_point() const { return valid_ && v_.inf() == v_.sup(); }

  Interval operator-() const { return wrap(-v_, valid_); }
  Interval& operator+=(const Interval& o) { return *this = *this + o; }
  Interval& operator-=(const Interval& o) { return *this = *this - o; }
  Interval& operator*=(const Interval& o) { return *this = *this * o; }
  Interval& operator/=(const Interval& o) { return *this = *this / o; }
  friend Interval operator+(const Interval& a, const Interval& b) {
    if (upward_depth_ > 0) return wrap(slow(fast(a.v_) + fast(b.v_)), a.valid_ && b.valid_);
    return wrap(a.v_ + b.v_, a.valid_ && b.valid_);
  }
  friend Interval operator-(const Interval& a, const Interval& b) {
    if (upward_depth_ > 0) return wrap(slow(fast(a.v_) - fast(b.v_)), a.valid_ && b.valid_);
    return wrap(a.v_ - b.v_, a.valid_ && b.valid_);
  }
  friend Interval operator*(const Interval& a, const Interval& b) {
    if (upward_depth_ > 0) return wrap(slow(fast(a.v_) * fast(b.v_)), a.valid_ && b.valid_);
    return wrap(a.v_ * b.v_, a.valid_ && b.valid_);
  }
  friend Interval operator/(const Interval& a, const Interval& b) {
    if (!a.valid_ || !b.valid_ || b.contains_zero()) return invalid();
    if (upward_depth_ > 0) return wrap(slow(fast(a.v_) / fast(b.v_)), true);
    return wrap(a.v_ / b.v_, true);
  }

  Sign3 sign() const;
  friend Tribool lt(const Interval& a, const Interval& b);   ///< a < b for all points
  friend Tribool le(const Interval& a, const Interval& b);
  friend Tribool eq(const Interval& a, const Interval& b);
  friend Interval hull(const Interval& a, const Interval& b);
  friend Interval sqrt(const Interval& a);  ///< invalid for a with negative points
  friend Interval abs(const Interval& a);
  friend Interval square(const Interval& a);  ///< tighter than a*a when a straddles 0
  std::string str() const;

 private:
  Interval(Base v, bool valid) : v_(v), valid_(valid) {}
  static Fast fast(const Base& v) { return Fast(v.inf(), v.sup()); }
  static Base slow(const Fast& f) { return Base(f.inf(), f.sup()); }
  static thread_local int upward_depth_;
  static Interval wrap(Base v, bool valid) { return Interval(v, valid && !(v.inf() != v.inf()) && !(v.sup() != v.sup())); }
  Base v_;
  bool valid_ = true;
};

// Namespace-scope declarations of the friends above (so kc::lt etc. are found by qualified lookup).
Tribool lt(const Interval& a, const Interval& b);
Tribool le(const Interval& a, const Interval& b);
Tribool eq(const Interval& a, const Interval& b);
Interval hull(const Interval& a, const Interval& b);
Interval sqrt(const Interval& a);
Interval abs(const Interval& a);
Interval square(const Interval& a);

}  // namespace kc
