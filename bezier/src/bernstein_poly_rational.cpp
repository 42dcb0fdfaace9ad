// Explicit instantiation of BernsteinPoly for Rational (one kernel per translation unit, so that
// the four compile in parallel; the definitions live in bernstein_poly_impl.hpp).
#include "kcontact/bezier/bernstein_poly_impl.hpp"

namespace kc {

namespace bernstein_detail {

namespace {

/// xs as integer numerators over their least common denominator (returned).
mpz_class integer_form(const std::vector<const Rational*>& xs, std::vector<mpz_class>& num) {
  mpz_class den = 1, t;
  for (const Rational* x : xs) {
    const mpz_class& d = x->mpq().get_den();
    if (!mpz_divisible_p(den.get_mpz_t(), d.get_mpz_t())) mpz_lcm(den.get_mpz_t(), den.get_mpz_t(), d.get_mpz_t());
  }
  num.resize(xs.size());
  for (std::size_t i = 0; i < xs.size(); ++i) {
    mpz_divexact(t.get_mpz_t(), den.get_mpz_t(), xs[i]->mpq().get_den_mpz_t());
    num[i] = xs[i]->mpq().get_num() * t;
  }
  return den;
}

}  // namespace

std::vector<Rational> apply_exact_maps(const std::vector<BernsteinAxis>& axes, const std::vector<Rational>& c,
                                       const std::vector<RMatrix>& maps) {
  // Integer numerators v over the common denominator `den`: the coefficients' own, then times
  // each map's.
  std::vector<const Rational*> ptrs;
  for (const Rational& x : c) ptrs.push_back(&x);
  std::vector<mpz_class> v, mi, out;
  mpz_class den = integer_form(ptrs, v);
  for (std::size_t k = 0; k < axes.size(); ++k) {
    const RMatrix& m = maps[k];
    if (m.empty()) continue;
    const std::size_t n = static_cast<std::size_t>(axes[k].degree) + 1;
    if (m.size() != n || m[0].size() != n) fail("apply_exact_maps: a map does not match its axis");
    ptrs.clear();
    for (const auto& row : m)
      for (const Rational& x : row) ptrs.push_back(&x);
    const mpz_class md = integer_form(ptrs, mi);  // row-major: mi[i * n + j]
    const std::size_t outer = outer_of(axes, k), inner = inner_of(axes, k);
    out.assign(v.size(), mpz_class(0));
    for (std::size_t o = 0; o < outer; ++o) {
      const mpz_class* src = v.data() + o * n * inner;
      mpz_class* dst = out.data() + o * n * inner;
      for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = 0; j < n; ++j) {
          const mpz_class& a = mi[i * n + j];
          if (sgn(a) == 0) continue;
          for (std::size_t e = 0; e < inner; ++e)
            mpz_addmul(dst[i * inner + e].get_mpz_t(), a.get_mpz_t(), src[j * inner + e].get_mpz_t());
        }
    }
    v.swap(out);
    den *= md;
  }
  std::vector<Rational> r;
  r.reserve(v.size());
  for (const mpz_class& x : v) r.emplace_back(mpq_class(x, den));  // canonicalised by Rational
  return r;
}

}  // namespace bernstein_detail

template class BernsteinPoly<Rational>;

}  // namespace kc
