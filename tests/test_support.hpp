#pragma once
// Shared rapidcheck generators and exact reference evaluations for kcontact tests.
//
// Generators produce small exact data (k / 2^m and p / q rationals, 1-3 axes of degree 0-3), so
// that a property case stays cheap at max_success = 10000. References are computed here, in
// Rational, independently of the code under test: a Bernstein polynomial is evaluated by its
// defining sum  sum_I c_I prod_k C(d_k, i_k) t_k^i_k (1 - t_k)^(d_k - i_k)  and a monomial
// polynomial term by term.
#include <gtest/gtest.h>
#include <rapidcheck.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <ostream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "kcontact/bezier/bernstein_poly.hpp"
#include "kcontact/kernel/rational.hpp"
#include "kcontact/kernel/scalar.hpp"

namespace kc {
// rapidcheck prints counterexamples through showValue (found by ADL).
inline void showValue(const Rational& q, std::ostream& os) { os << q.str(); }
inline void showValue(const BernsteinAxis& a, std::ostream& os) {
  os << "{var " << a.var << ", deg " << a.degree << ", [" << a.lo.str() << ", " << a.hi.str() << "]}";
}
template <Scalar T>
void showValue(const BernsteinPoly<T>& p, std::ostream& os) {
  os << "BernsteinPoly{axes:";
  for (const auto& a : p.axes()) {
    os << ' ';
    showValue(a, os);
  }
  os << "; coeffs:";
  for (const auto& c : p.coefficients()) os << ' ' << ScalarTraits<T>::str(c);
  os << '}';
}
}  // namespace kc

namespace kc::test {

// Rationals are generated as small integer codes and decoded once, after generation: rapidcheck
// keeps and re-maps shrinkable values, and integers are far cheaper to carry than GMP numbers
// (this keeps a property case in the tens of microseconds). Code 0 decodes to 0, and
// shrinking a code moves towards simpler numbers.
//
// Denominators: powers of two (exact in binary, so the interval kernels hold them as points)
// and small odd / mixed ones (converted outward).
inline constexpr long kDenominators[] = {1, 2, 4, 8, 16, 3, 5, 6, 7, 9};
inline constexpr int kNumDenominators = 10;
inline constexpr int kDyadicDenominators = 5;
inline constexpr int kSmallCodes = 33 * kNumDenominators;  ///< numerators -16..16

/// k / q with k = 0, -1, 1, -2, 2, ... (|k| <= 16) and q = kDenominators[code % 10].
inline Rational decode_small(int code) {
  const int z = code / kNumDenominators;
  const long k = (z % 2 == 0) ? z / 2 : -(z + 1) / 2;
  return Rational(k, kDenominators[code % kNumDenominators]);
}
/// k / q in [0, 1] with q = kDenominators[code % 10], 0 <= k <= q.
inline Rational decode_unit(int code) {
  const long q = kDenominators[code % kNumDenominators];
  return Rational((code / kNumDenominators) % (q + 1), q);
}
/// k / q in (0, 1), q = kDenominators[1 + code % 9] (never 1), 0 < k < q.
inline Rational decode_open_unit(int code) {
  const long q = kDenominators[1 + code % (kNumDenominators - 1)];
  return Rational(1 + (code / (kNumDenominators - 1)) % (q - 1), q);
}
/// A positive width k / q, 1 <= k <= 8.
inline Rational decode_width(int code) {
  return Rational(1 + (code / kNumDenominators) % 8, kDenominators[code % kNumDenominators]);
}

/// Dyadic k / 2^m with |k| <= max_num, 0 <= m <= 4.
inline rc::Gen<Rational> gen_dyadic(int max_num = 16) {
  return rc::gen::map(rc::gen::pair(rc::gen::inRange(-max_num, max_num + 1), rc::gen::inRange(0, kDyadicDenominators)),
                      [](const std::pair<int, int>& kd) { return Rational(kd.first, kDenominators[kd.second]); });
}

/// p / q with |p| <= 9, 1 <= q <= 9 (not dyadic in general: exercises outward conversion).
inline rc::Gen<Rational> gen_fraction() {
  return rc::gen::map(rc::gen::pair(rc::gen::inRange(-9, 10), rc::gen::inRange(1, 10)),
                      [](const std::pair<int, int>& pq) { return Rational(pq.first, pq.second); });
}

/// A small random rational k / q, |k| <= 16, q one of kDenominators.
inline rc::Gen<Rational> gen_small_rational() { return rc::gen::map(rc::gen::inRange(0, kSmallCodes), decode_small); }

/// A nonzero small rational (constructed, not filtered: cheap at every size).
inline rc::Gen<Rational> gen_nonzero_rational() {
  return rc::gen::map(rc::gen::inRange(kNumDenominators, kSmallCodes), decode_small);
}

/// A rational in [0, 1]: k / q with 0 <= k <= q, q one of kDenominators; endpoints included.
inline rc::Gen<Rational> gen_unit_rational() { return rc::gen::map(rc::gen::inRange(0, 1 << 12), decode_unit); }

/// A rational strictly inside (0, 1): k / q with 0 < k < q, q one of kDenominators except 1.
inline rc::Gen<Rational> gen_open_unit_rational() { return rc::gen::map(rc::gen::inRange(0, 1 << 12), decode_open_unit); }

/// A domain [lo, hi], lo < hi, with small rational ends (width k / q, 1 <= k <= 8).
inline rc::Gen<std::pair<Rational, Rational>> gen_domain() {
  return rc::gen::map(rc::gen::pair(rc::gen::inRange(0, kSmallCodes), rc::gen::inRange(0, 8 * kNumDenominators)),
                      [](const std::pair<int, int>& lw) {
                        const Rational lo = decode_small(lw.first);
                        return std::make_pair(lo, lo + decode_width(lw.second));
                      });
}

/// The box of a whole system: one exact domain per unknown 0..n-1 (polynomials that share an
/// unknown then share its domain, as in a real constraint system).
using SystemBox = std::vector<std::pair<Rational, Rational>>;
inline rc::Gen<SystemBox> gen_system_box(std::size_t num_vars = 4) {
  return rc::gen::map(rc::gen::container<std::vector<int>>(2 * num_vars, rc::gen::inRange(0, kSmallCodes)),
                      [](const std::vector<int>& codes) {
                        SystemBox box;
                        for (std::size_t i = 0; i + 1 < codes.size(); i += 2) {
                          const Rational lo = decode_small(codes[i]);
                          box.emplace_back(lo, lo + decode_width(codes[i + 1] % (8 * kNumDenominators)));
                        }
                        return box;
                      });
}

/// Axes over a subset of the box's unknowns: between min_axes and max_axes of them (distinct,
/// sorted), each of degree 0..max_degree.
inline rc::Gen<std::vector<BernsteinAxis>> gen_axes(const SystemBox& box, int min_axes, int max_axes, int max_degree) {
  const int nv = static_cast<int>(box.size());
  return rc::gen::mapcat(rc::gen::container<std::vector<int>>(box.size(), rc::gen::inRange(0, 2)), [=](const std::vector<int>& mask) {
    std::vector<int> vars;
    for (int v = 0; v < nv; ++v)
      if (mask[static_cast<std::size_t>(v)]) vars.push_back(v);
    // Top up / trim deterministically so that the count is in range.
    for (int v = 0; static_cast<int>(vars.size()) < min_axes && v < nv; ++v)
      if (!mask[static_cast<std::size_t>(v)]) vars.insert(std::lower_bound(vars.begin(), vars.end(), v), v);
    while (static_cast<int>(vars.size()) > max_axes) vars.pop_back();
    return rc::gen::map(rc::gen::container<std::vector<int>>(vars.size(), rc::gen::inRange(0, max_degree + 1)),
                        [=](const std::vector<int>& degrees) {
                          std::vector<BernsteinAxis> axes;
                          for (std::size_t k = 0; k < vars.size(); ++k) {
                            const auto& d = box[static_cast<std::size_t>(vars[k])];
                            axes.push_back(BernsteinAxis{vars[k], degrees[k], d.first, d.second});
                          }
                          return axes;
                        });
  });
}

inline std::size_t coefficient_count(const std::vector<BernsteinAxis>& axes) {
  std::size_t n = 1;
  for (const auto& a : axes) n *= static_cast<std::size_t>(a.degree) + 1;
  return n;
}

/// Random small rational coefficients on the given axes.
inline rc::Gen<BernsteinPoly<Rational>> gen_poly_on(const std::vector<BernsteinAxis>& axes) {
  return rc::gen::map(rc::gen::container<std::vector<int>>(coefficient_count(axes), rc::gen::inRange(0, kSmallCodes)),
                      [axes](const std::vector<int>& codes) {
                        std::vector<Rational> c;
                        c.reserve(codes.size());
                        for (int code : codes) c.push_back(decode_small(code));
                        return BernsteinPoly<Rational>(axes, std::move(c));
                      });
}

/// A random polynomial over a subset of the box's unknowns.
inline rc::Gen<BernsteinPoly<Rational>> gen_poly(const SystemBox& box, int min_axes = 0, int max_axes = 3, int max_degree = 3) {
  return rc::gen::mapcat(gen_axes(box, min_axes, max_axes, max_degree),
                         [](const std::vector<BernsteinAxis>& axes) { return gen_poly_on(axes); });
}

/// lo + u (hi - lo) for u in [0, 1] (or, with `spill`, u in [-1/2, 3/2]).
inline Rational in_domain(const Rational& lo, const Rational& hi, int unit_code, bool spill) {
  const Rational u = decode_unit(unit_code);
  const Rational s = spill ? Rational(2) * u - Rational(1, 2) : u;
  return lo + s * (hi - lo);
}
inline rc::Gen<Rational> gen_in_domain(const Rational& lo, const Rational& hi, bool spill = false) {
  return rc::gen::map(rc::gen::inRange(0, 1 << 12), [=](int code) { return in_domain(lo, hi, code, spill); });
}

/// A point of the box (one coordinate per unknown).
inline rc::Gen<std::vector<Rational>> gen_point(const SystemBox& box, bool spill = false) {
  return rc::gen::map(rc::gen::container<std::vector<int>>(box.size(), rc::gen::inRange(0, 1 << 12)),
                      [box, spill](const std::vector<int>& codes) {
                        std::vector<Rational> x;
                        x.reserve(box.size());
                        for (std::size_t i = 0; i < box.size(); ++i) x.push_back(in_domain(box[i].first, box[i].second, codes[i], spill));
                        return x;
                      });
}

/// A value with the magnitude of the terms that produced it: sum |term|, the scale of the
/// rounding error a float evaluation may make.
struct Exact {
  Rational value;
  Rational magnitude;
};

/// p(x) by its defining Bernstein sum; with diff_var >= 0, d p / d x_diff_var instead (by the
/// product rule on the basis functions).
inline Exact reference_eval(const BernsteinPoly<Rational>& p, const std::vector<Rational>& x, int diff_var = -1) {
  const auto& axes = p.axes();
  const std::size_t n = axes.size();
  std::vector<std::vector<Rational>> basis(n);
  bool depends = diff_var < 0;
  for (std::size_t k = 0; k < n; ++k) {
    const auto& a = axes[k];
    const Rational w = a.hi - a.lo;
    const Rational t = (x[static_cast<std::size_t>(a.var)] - a.lo) / w;
    const Rational s = Rational(1) - t;
    auto power = [](const Rational& b, int e) {
      Rational r(1);
      for (int i = 0; i < e; ++i) r *= b;
      return r;
    };
    for (int i = 0; i <= a.degree; ++i) {
      if (a.var == diff_var) {
        // d/dx [C(d,i) t^i (1-t)^(d-i)] = C(d,i) / w [i t^(i-1) (1-t)^(d-i) - (d-i) t^i (1-t)^(d-i-1)]
        Rational v(0);
        if (i > 0) v += Rational(i) * power(t, i - 1) * power(s, a.degree - i);
        if (i < a.degree) v -= Rational(a.degree - i) * power(t, i) * power(s, a.degree - i - 1);
        basis[k].push_back(binomial(a.degree, i) * v / w);
      } else {
        basis[k].push_back(binomial(a.degree, i) * power(t, i) * power(s, a.degree - i));
      }
    }
    if (a.var == diff_var) depends = true;
  }
  Exact r{Rational(0), Rational(0)};
  if (!depends) return r;
  const auto& c = p.coefficients();
  for (std::size_t flat = 0; flat < c.size(); ++flat) {
    Rational term = c[flat];
    std::size_t rest = flat;
    for (std::size_t k = n; k-- > 0;) {
      const std::size_t len = static_cast<std::size_t>(axes[k].degree) + 1;
      term *= basis[k][rest % len];
      rest /= len;
    }
    r.value += term;
    r.magnitude += abs(term);
  }
  return r;
}

/// sum of c x^e by direct expansion (vars[k] is the unknown of exponent k).
inline Exact monomial_eval(const std::vector<int>& vars, const std::vector<MonomialTerm<Rational>>& terms,
                           const std::vector<Rational>& x) {
  Exact r{Rational(0), Rational(0)};
  for (const auto& t : terms) {
    Rational term = t.coefficient;
    for (std::size_t k = 0; k < vars.size(); ++k)
      for (int i = 0; i < t.exponents[k]; ++i) term *= x[static_cast<std::size_t>(vars[k])];
    r.value += term;
    r.magnitude += abs(term);
  }
  return r;
}

/// A bound on how much a change between the Bernstein and the monomial basis on `axes` can
/// amplify coefficient sizes: prod_k (4 (1 + |lo_k| + |hi_k|) / min(w_k, 1))^d_k (the scale
/// of float rounding errors in such conversions).
inline Rational monomial_conditioning(const std::vector<BernsteinAxis>& axes) {
  Rational f(1);
  for (const auto& a : axes) {
    const Rational w = std::min(a.hi - a.lo, Rational(1));
    const Rational g = Rational(4) * (Rational(1) + abs(a.lo) + abs(a.hi)) / w;
    for (int i = 0; i < a.degree; ++i) f *= g;
  }
  return f;
}

inline Rational max_abs_coefficient(const BernsteinPoly<Rational>& p) {
  Rational m(0);
  for (const auto& c : p.coefficients()) m = std::max(m, abs(c));
  return m;
}

/// The check every kernel makes against an exact value: equality for Rational, containment for
/// intervals, and for double |got - exact| <= 1e-9 (magnitude + scale) where `scale` is the
/// coefficient size of the data involved (float results carry no claim, only this accuracy).
template <Scalar T>
bool agrees(const T& got, const Rational& exact, const Rational& magnitude, const Rational& scale) {
  if constexpr (std::same_as<T, double>) {
    if (!std::isfinite(got)) return false;
    return std::fabs(got - exact.to_double()) <= 1e-9 * (magnitude.to_double() + scale.to_double());
  } else if constexpr (ExactScalar<T>) {
    return got == exact;
  } else {
    return encloses(got, exact);
  }
}

template <Scalar T>
std::vector<T> to_kernel(const std::vector<Rational>& x) {
  std::vector<T> r;
  r.reserve(x.size());
  for (const auto& v : x) r.push_back(from_rational<T>(v));
  return r;
}

/// rapidcheck with an explicit case count, for properties too slow for RC_PARAMS' max_success:
/// the seed still comes from RC_PARAMS (deterministic under CTest); no shrinking (every step of
/// it would repeat the slow case). Reports a failure through EXPECT_TRUE with the counterexample.
template <class F>
inline void check_property(const std::string& name, int cases, F&& property) {
  rc::detail::TestParams params = rc::detail::configuration().testParams;
  params.maxSuccess = cases;
  params.disableShrinking = true;
  rc::detail::TestMetadata md;
  md.id = name;
  md.description = name;
  const auto result = rc::detail::checkTestable(std::forward<F>(property), md, params);
  std::ostringstream os;
  rc::detail::printResultMessage(result, os);
  EXPECT_TRUE(result.template is<rc::detail::SuccessResult>()) << os.str();
}

}  // namespace kc::test
