#pragma once
// Internal to solver/: double-interval enclosures of kernel values and Bernstein ranges (for the
// float kernel the value itself, without a claim).
#include "kcontact/bezier/bernstein_poly.hpp"
#include "kcontact/kernel/interval.hpp"
#include "kcontact/kernel/scalar.hpp"

namespace kc::solver_detail {

template <Scalar T>
Interval enclosure(const T& v) {
  if constexpr (std::same_as<T, Interval>) {
    return v;
  } else if constexpr (std::same_as<T, double>) {
    return Interval(v);
  } else {
    return Interval(lower_of(v), upper_of(v));
  }
}

template <Scalar T>
Interval range_enclosure(const BernsteinPoly<T>& p) {
  Range<T> r = p.range();
  return Interval(lower_of(r.lo), upper_of(r.hi));
}

}  // namespace kc::solver_detail
