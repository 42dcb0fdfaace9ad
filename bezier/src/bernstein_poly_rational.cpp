// Explicit instantiation of BernsteinPoly for Rational (one kernel per translation unit, so that
// the four compile in parallel; the definitions live in bernstein_poly_impl.hpp).
#include "kcontact/bezier/bernstein_poly_impl.hpp"

namespace kc {

namespace bernstein_detail {

std::vector<Rational> apply_exact_maps(const std::vector<BernsteinAxis>& axes, const std::vector<Rational>& c,
                                       const std::vector<RMatrix>& maps) {
  // Integer numerators v over the common denominator `den` (the least common multiple of the
  // coefficients' denominators, then times each map's own common denominator).
  mpz_class den = 1, t;
  for (const Rational& x : c) {
    const mpz_class& d = x.mpq().get_den();
    if (!mpz_divisible_p(den.get_mpz_t(), d.get_mpz_t())) mpz_lcm(den.get_mpz_t(), den.get_mpz_t(), d.get_mpz_t());
  }
  std::vector<mpz_class> v(c.size()), out;
  for (std::size_t i = 0; i < c.size(); ++i) {
    mpz_divexact(t.get_mpz_t(), den.get_mpz_t(), c[i].mpq().get_den_mpz_t());
    v[i] = c[i].mpq().get_num() * t;
  }
  for (std::size_t k = 0; k < axes.size(); ++k) {
    const RMatrix& m = maps[k];
    if (m.empty()) continue;
    const std::size_t n = static_cast<std::size_t>(axes[k].degree) + 1;
    if (m.size() != n || m[0].size() != n) fail("apply_exact_maps: a map does not match its axis");
    mpz_class md = 1;
    for (const auto& row : m)
      for (const Rational& x : row) {
        const mpz_class& d = x.mpq().get_den();
        if (!mpz_divisible_p(md.get_mpz_t(), d.get_mpz_t())) mpz_lcm(md.get_mpz_t(), md.get_mpz_t(), d.get_mpz_t());
      }
    std::vector<mpz_class> mi(n * n);
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < n; ++j) {
        mpz_divexact(t.get_mpz_t(), md.get_mpz_t(), m[i][j].mpq().get_den_mpz_t());
        mi[i * n + j] = m[i][j].mpq().get_num() * t;
      }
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
