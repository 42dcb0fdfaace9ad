#pragma once
// Tensor-product Bernstein polynomials over a box, over a subset of a system's unknowns.
//
// A BernsteinPoly<T> is p(x) = sum_I c_I prod_k B^{d_k}_{i_k}((x_{var_k} - lo_k) / (hi_k - lo_k))
// for x in the box prod_k [lo_k, hi_k]. It stores only the axes (unknowns) it depends on: a
// polynomial in (u1, v1, s) inside an 8-unknown system has three axes. Axes are kept sorted by
// their global unknown index `var`. Coefficients are stored row-major: the last axis varies fastest.
// A polynomial with no axes is a constant.
//
// Domains are exact rationals, so restricting and subdividing never lose the box; coefficient
// arithmetic is done in T. For certified T (Interval, MpfrInterval, Rational) every coefficient
// computed encloses the exact coefficient, so range() and sign() are certified enclosures.
//
// Operations that combine two polynomials (+, -, *) take the union of their axes; an axis present
// in both must have the same domain (else DomainError).
#include <cstddef>
#include <utility>
#include <vector>

#include "kcontact/kernel/rational.hpp"
#include "kcontact/kernel/scalar.hpp"

namespace kc {

/// One axis of a Bernstein polynomial: global unknown index, degree, exact domain [lo, hi], lo < hi.
struct BernsteinAxis {
  int var = 0;
  int degree = 0;
  Rational lo = Rational(0);
  Rational hi = Rational(1);
  friend bool operator==(const BernsteinAxis&, const BernsteinAxis&) = default;
};

/// A monomial term c * prod x_var^exp in global coordinates.
template <class T>
struct MonomialTerm {
  std::vector<int> exponents;  ///< one per entry of the accompanying `vars` list
  T coefficient;
};

/// An enclosure of a polynomial's values on its box: for all x in the box,
/// lower_of(lo) <= p(x) <= upper_of(hi) (certified for interval and exact T).
template <class T>
struct Range {
  T lo;
  T hi;
};

template <Scalar T>
class BernsteinPoly {
 public:
  /// The zero constant.
  BernsteinPoly();
  /// `axes` need not be sorted (they are sorted, permuting the coefficients accordingly);
  /// coefficients.size() must equal prod (degree+1). Throws DomainError on a mismatch,
  /// duplicated vars, negative degree, or an empty domain (lo >= hi).
  BernsteinPoly(std::vector<BernsteinAxis> axes, std::vector<T> coefficients);

  static BernsteinPoly constant(const T& c);
  /// p(x) = x_var on [lo, hi]: degree 1 with coefficients lo, hi.
  static BernsteinPoly variable(int var, const Rational& lo, const Rational& hi);
  /// Converts sum of terms (exponents indexed like `vars`) to the Bernstein basis on the box given
  /// by `vars` and their domains (`domains[k]` for `vars[k]`). Degrees are the max exponents.
  static BernsteinPoly from_monomials(const std::vector<int>& vars,
                                      const std::vector<std::pair<Rational, Rational>>& domains,
                                      const std::vector<MonomialTerm<T>>& terms);
  /// The same polynomial in the monomial basis of the global coordinates (exponents indexed like
  /// axes()). Terms with an exactly zero coefficient are kept (so the layout is predictable).
  std::vector<MonomialTerm<T>> to_monomials() const;

  const std::vector<BernsteinAxis>& axes() const { return axes_; }
  const std::vector<T>& coefficients() const { return coeffs_; }
  std::vector<T>& coefficients() { return coeffs_; }
  std::size_t size() const { return coeffs_.size(); }
  /// Index of `var` in axes(), or -1 when p does not depend on it.
  int axis_of(int var) const;
  bool depends_on(int var) const { return axis_of(var) >= 0; }
  /// Coefficient at a multi-index (one entry per axis).
  const T& coefficient(const std::vector<int>& index) const;

  // Arithmetic (exact Bernstein product; union of axes; degree elevation as needed).
  BernsteinPoly operator-() const;
  friend BernsteinPoly operator+(const BernsteinPoly& a, const BernsteinPoly& b) { return a.combine(b, 1); }
  friend BernsteinPoly operator-(const BernsteinPoly& a, const BernsteinPoly& b) { return a.combine(b, -1); }
  friend BernsteinPoly operator*(const BernsteinPoly& a, const BernsteinPoly& b) { return a.multiply(b); }
  BernsteinPoly scale(const T& c) const;

  /// d p / d x_var in global coordinates (zero constant if p does not depend on var or has
  /// degree 0 along it; otherwise the same axes with the degree along var lowered by one).
  BernsteinPoly derivative(int var) const;

  /// p at a global point: x[var] for every var of p (x indexed by global unknown index;
  /// DomainError if x is too short). Points outside the box are fine (extrapolation); an
  /// interval x gives an enclosure of the values over it.
  T evaluate(const std::vector<T>& x) const;
  /// p at local coordinates t_k (in [0, 1] on the box), one per axis (de Casteljau).
  T evaluate_local(const std::vector<T>& t) const;

  /// The same polynomial over the sub-box [lo, hi] of axis `var` (lo < hi, inside or outside the
  /// current domain: the polynomial identity holds everywhere). No-op if p does not depend on var.
  BernsteinPoly restrict_to(int var, const Rational& lo, const Rational& hi) const;
  /// The same polynomial on a box given per global unknown (box[var] for each axis var of p).
  /// In Rational every axis is changed at once on integer numerators over one common
  /// denominator, reduced once per coefficient at the end (the same exact result as restricting
  /// axis by axis, without a gcd per product).
  BernsteinPoly restrict_to_box(const std::vector<std::pair<Rational, Rational>>& box) const;
  /// Splits axis `var` at the global parameter `at` (strictly inside the domain, else
  /// DomainError) into the pieces over [lo, at] and [at, hi]. If p does not depend on var, both
  /// pieces are p.
  std::pair<BernsteinPoly, BernsteinPoly> subdivide(int var, const Rational& at) const;
  /// Splits at local parameter tau in (0,1) of axis index `axis` (hot path of the solver).
  std::pair<BernsteinPoly, BernsteinPoly> subdivide_local(int axis, const Rational& tau) const;
  /// The same, writing the pieces into `left` and `right` and reusing their storage (no
  /// allocation when they already have this size: the solver's per-box buffers). Neither may be
  /// *this. One de Casteljau pass along the axis over all fibres, in place in `right`.
  void subdivide_local(int axis, const Rational& tau, BernsteinPoly& left, BernsteinPoly& right) const;

  /// Raises the degree of axis `var` to new_degree (>= current, else DomainError); adds the axis
  /// (as a constant along it) with domain [lo, hi] if p does not depend on var yet (the
  /// two-argument form throws DomainError then; the four-argument form requires [lo, hi] to be
  /// the axis' domain when p has it).
  BernsteinPoly elevate(int var, int new_degree) const;
  BernsteinPoly elevate(int var, int new_degree, const Rational& lo, const Rational& hi) const;

  /// Substitutes x_{old} = sum_j A[i][j] * y_{new_vars[j]} + b[i] for every axis i of p (rows of
  /// A follow axes()), giving a polynomial in new_vars over new_domains. Handles rotations and
  /// shears of the variables, not just per-axis rescaling. The degree in y_j is the sum of the
  /// degrees of the axes i with A[i][j] != 0 (at most the total degree of p); a new variable no
  /// axis depends on is not an axis of the result (sparsity is kept). Throws DomainError on
  /// mismatched sizes, duplicated new_vars or an empty domain.
  BernsteinPoly compose_affine(const std::vector<int>& new_vars,
                               const std::vector<std::pair<Rational, Rational>>& new_domains,
                               const std::vector<std::vector<Rational>>& A,
                               const std::vector<Rational>& b) const;

  /// q with p = (x_var - c) * q, where c is the root to divide out (default 0), anywhere on the
  /// line (a domain endpoint, interior, or outside). For exact T throws DomainError if p is not
  /// divisible; for interval T if the remainder certainly is not 0; for double if the remainder
  /// exceeds 1e-9 times the coefficient scale. q keeps p's axes, the degree along var lowered by
  /// one (an axis of degree 0 stays, as a constant axis); if p does not depend on var, or has
  /// degree 0 along it, q is the zero constant (p must then be zero).
  BernsteinPoly divide_by_variable(int var, const Rational& c = Rational(0)) const;

  /// Convex-hull enclosure of the values on the box (min / max of the coefficients). For
  /// interval T, lo = [min of lower bounds, min of upper bounds] (the enclosure of the smallest
  /// coefficient) and hi likewise; an invalid coefficient makes both invalid.
  Range<T> range() const;
  /// Certified sign over the whole box: Positive if every coefficient is certainly > 0,
  /// Negative likewise, Zero only if every coefficient is exactly 0, else Unknown.
  Sign3 sign() const;

  /// The same polynomial without its degree-0 axes (which derivative and divide_by_variable keep).
  BernsteinPoly without_constant_axes() const;

  /// The same polynomial with coefficients converted to U (outward for intervals).
  template <Scalar U>
  BernsteinPoly<U> cast() const;

 private:
  struct Trusted {};  // axes already sorted and valid, sizes consistent: no checks
  BernsteinPoly(Trusted, std::vector<BernsteinAxis> axes, std::vector<T> coefficients)
      : axes_(std::move(axes)), coeffs_(std::move(coefficients)) {}
  BernsteinPoly combine(const BernsteinPoly& b, int sign) const;
  BernsteinPoly multiply(const BernsteinPoly& b) const;
  std::vector<BernsteinAxis> axes_;
  std::vector<T> coeffs_;
};

template <Scalar T>
template <Scalar U>
BernsteinPoly<U> BernsteinPoly<T>::cast() const {
  std::vector<U> c;
  c.reserve(coeffs_.size());
  for (const T& v : coeffs_) c.push_back(convert_scalar<U, T>(v));
  return BernsteinPoly<U>(axes_, std::move(c));
}

extern template class BernsteinPoly<double>;
extern template class BernsteinPoly<Interval>;
extern template class BernsteinPoly<MpfrInterval>;
extern template class BernsteinPoly<Rational>;

}  // namespace kc
