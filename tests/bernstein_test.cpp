// Tests of BernsteinPoly: one generic property harness instantiated for the four kernels
// (double, Interval, MpfrInterval, Rational), checked against exact references computed in
// test_support.hpp independently of the code under test, plus hand-computed cases and errors.
//
// Data are exact rationals; the polynomial under test is their conversion to the kernel
// (outward for intervals), so the exact value is well defined: Rational results must equal it,
// interval results must contain it, double results must be within 1e-9 of the term magnitudes.
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <algorithm>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "kcontact/bezier/bernstein_poly.hpp"
#include "kcontact/kernel/error.hpp"
#include "kcontact/kernel/scalar.hpp"
#include "test_support.hpp"

namespace {

using namespace kc;
using namespace kc::test;

template <Scalar T>
BernsteinPoly<T> to_kernel_poly(const BernsteinPoly<Rational>& p) {
  return p.template cast<T>();
}

/// Fails the property (with the values) unless `got` agrees with the exact value.
template <Scalar T>
void check_value(const T& got, const Exact& ex, const Rational& scale, const std::string& what) {
  if (!agrees<T>(got, ex.value, ex.magnitude, scale)) {
    RC_FAIL(what + ": got " + ScalarTraits<T>::str(got) + ", exact " + ex.value.str() + " (" + ScalarTraits<T>::name +
            ")");
  }
}
template <Scalar T>
void check_value(const T& got, const Rational& exact, const Rational& scale, const std::string& what) {
  check_value<T>(got, Exact{exact, abs(exact)}, scale, what);
}

/// Global evaluation vector (indexed by unknown) in the kernel.
template <Scalar T>
T eval_at(const BernsteinPoly<T>& p, const std::vector<Rational>& x) {
  return p.evaluate(to_kernel<T>(x));
}

/// For double the tolerance also scales with the computed result's own terms (a derived
/// polynomial may have larger coefficients than the data); computing that magnitude uses the
/// Rational instantiation, never the value compared.
template <Scalar T>
Rational float_scale(const BernsteinPoly<Rational>& exact_result, const std::vector<Rational>& x) {
  if constexpr (std::same_as<T, double>) {
    return reference_eval(exact_result, x).magnitude + max_abs_coefficient(exact_result);
  } else {
    (void)exact_result;
    (void)x;
    return Rational(0);
  }
}

/// Bitwise-identical results (same axes, same coefficient enclosures).
template <Scalar T>
bool same_poly(const BernsteinPoly<T>& a, const BernsteinPoly<T>& b) {
  if (a.axes() != b.axes() || a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const T& x = a.coefficients()[i];
    const T& y = b.coefficients()[i];
    if constexpr (std::same_as<T, MpfrInterval>) {
      if (!mpfr_equal_p(&x.raw()->left, &y.raw()->left) || !mpfr_equal_p(&x.raw()->right, &y.raw()->right)) return false;
    } else if constexpr (std::same_as<T, Interval>) {
      if (x.lower() != y.lower() || x.upper() != y.upper()) return false;
    } else {
      if (!(x == y)) return false;
    }
  }
  return true;
}

std::vector<int> vars_of(const std::vector<BernsteinAxis>& axes) {
  std::vector<int> v;
  for (const auto& a : axes) v.push_back(a.var);
  return v;
}

/// A point of `box` with coordinate `var` drawn from [lo, hi] instead.
std::vector<Rational> point_with(const SystemBox& box, int var, const Rational& lo, const Rational& hi) {
  std::vector<Rational> x = *gen_point(box);
  x[static_cast<std::size_t>(var)] = *gen_in_domain(lo, hi);
  return x;
}

// ---------------------------------------------------------------------------------------------
// Properties (one function template per operation)

template <Scalar T>
void prop_evaluate() {
  const SystemBox box = *gen_system_box();
  const auto p = *gen_poly(box);
  const auto pt = to_kernel_poly<T>(p);
  RC_ASSERT(pt.axes() == p.axes());
  const Rational scale = max_abs_coefficient(p);
  for (std::size_t i = 0; i < p.size(); ++i) check_value<T>(pt.coefficients()[i], p.coefficients()[i], scale, "cast");
  if constexpr (CertifiedScalar<T>) {  // chains of conversions stay enclosures
    const auto pi = pt.template cast<Interval>();
    const auto pm = pt.template cast<MpfrInterval>();
    for (std::size_t i = 0; i < p.size(); ++i) {
      RC_ASSERT(encloses(pi.coefficients()[i], p.coefficients()[i]));
      RC_ASSERT(encloses(pm.coefficients()[i], p.coefficients()[i]));
    }
  }
  const auto x = *gen_point(box, *rc::gen::arbitrary<bool>());
  const Exact ex = reference_eval(p, x);
  check_value<T>(eval_at(pt, x), ex, scale, "evaluate");
  std::vector<T> t;
  for (const auto& a : p.axes()) t.push_back(from_rational<T>((x[static_cast<std::size_t>(a.var)] - a.lo) / (a.hi - a.lo)));
  check_value<T>(pt.evaluate_local(t), ex, scale, "evaluate_local");
}

template <Scalar T>
void prop_add_sub() {
  const SystemBox box = *gen_system_box();
  const auto a = *gen_poly(box);
  const auto b = *gen_poly(box);
  const auto at = to_kernel_poly<T>(a), bt = to_kernel_poly<T>(b);
  const auto sum = at + bt, diff = at - bt;
  // The union of the axes, each with the larger degree.
  std::vector<int> vars = vars_of(a.axes());
  for (int v : vars_of(b.axes()))
    if (!a.depends_on(v)) vars.push_back(v);
  std::sort(vars.begin(), vars.end());
  RC_ASSERT(vars_of(sum.axes()) == vars);
  for (const auto& ax : sum.axes()) {
    const int da = a.depends_on(ax.var) ? a.axes()[static_cast<std::size_t>(a.axis_of(ax.var))].degree : 0;
    const int db = b.depends_on(ax.var) ? b.axes()[static_cast<std::size_t>(b.axis_of(ax.var))].degree : 0;
    RC_ASSERT(ax.degree == std::max(da, db));
  }
  const Rational scale = max_abs_coefficient(a) + max_abs_coefficient(b);
  {
    const auto x = *gen_point(box, *rc::gen::arbitrary<bool>());
    const Exact ea = reference_eval(a, x), eb = reference_eval(b, x);
    check_value<T>(eval_at(sum, x), Exact{ea.value + eb.value, ea.magnitude + eb.magnitude}, scale, "a + b");
    check_value<T>(eval_at(diff, x), Exact{ea.value - eb.value, ea.magnitude + eb.magnitude}, scale, "a - b");
  }
}

template <Scalar T>
void prop_multiply() {
  const SystemBox box = *gen_system_box();
  const auto a = *gen_poly(box);
  const auto b = *gen_poly(box);
  const auto prod = to_kernel_poly<T>(a) * to_kernel_poly<T>(b);
  for (const auto& ax : prod.axes()) {
    const int da = a.depends_on(ax.var) ? a.axes()[static_cast<std::size_t>(a.axis_of(ax.var))].degree : 0;
    const int db = b.depends_on(ax.var) ? b.axes()[static_cast<std::size_t>(b.axis_of(ax.var))].degree : 0;
    RC_ASSERT(ax.degree == da + db);
  }
  const Rational scale = max_abs_coefficient(a) * max_abs_coefficient(b);
  {
    const auto x = *gen_point(box, *rc::gen::arbitrary<bool>());
    const Exact ea = reference_eval(a, x), eb = reference_eval(b, x);
    check_value<T>(eval_at(prod, x), Exact{ea.value * eb.value, ea.magnitude * eb.magnitude}, scale, "a * b");
  }
}

template <Scalar T>
void prop_scale_negate() {
  const SystemBox box = *gen_system_box();
  const auto p = *gen_poly(box);
  const Rational c = *gen_small_rational();
  const auto pt = to_kernel_poly<T>(p);
  const auto x = *gen_point(box);
  const Exact ex = reference_eval(p, x);
  const Rational scale = max_abs_coefficient(p) * (abs(c) + Rational(1));
  check_value<T>(eval_at(pt.scale(from_rational<T>(c)), x), Exact{c * ex.value, abs(c) * ex.magnitude}, scale, "scale");
  check_value<T>(eval_at(-pt, x), Exact{-ex.value, ex.magnitude}, scale, "negate");
  // Adding a constant polynomial shifts every value.
  const auto shifted = pt + BernsteinPoly<T>::constant(from_rational<T>(c));
  RC_ASSERT(shifted.axes() == pt.axes());
  check_value<T>(eval_at(shifted, x), Exact{ex.value + c, ex.magnitude + abs(c)}, scale, "p + constant");
}

template <Scalar T>
void prop_derivative() {
  const SystemBox box = *gen_system_box();
  const auto p = *gen_poly(box);
  const int var = *rc::gen::inRange(0, static_cast<int>(box.size()));
  const auto d = to_kernel_poly<T>(p).derivative(var);
  const int k = p.axis_of(var);
  if (k < 0 || p.axes()[static_cast<std::size_t>(k)].degree == 0) {
    RC_ASSERT(d.axes().empty());
    RC_ASSERT(d.sign() == Sign3::Zero);
  } else {
    RC_ASSERT(d.axes().size() == p.axes().size());
    RC_ASSERT(d.axes()[static_cast<std::size_t>(k)].degree == p.axes()[static_cast<std::size_t>(k)].degree - 1);
  }
  const auto x = *gen_point(box, *rc::gen::arbitrary<bool>());
  const Exact ex = reference_eval(p, x, var);
  const auto& dom = box[static_cast<std::size_t>(var)];
  const Rational scale = max_abs_coefficient(p) * Rational(6) / (dom.second - dom.first);
  check_value<T>(eval_at(d, x), ex, scale, "derivative");
}

template <Scalar T>
void prop_restrict() {
  const SystemBox box = *gen_system_box();
  const auto p = *gen_poly(box);
  const int var = *rc::gen::inRange(0, static_cast<int>(box.size()));
  const auto& dom = box[static_cast<std::size_t>(var)];
  // Any sub-interval of the line around the domain (it may stick out on either side).
  const Rational lo = *gen_in_domain(dom.first, dom.second, true);
  const Rational hi = lo + (dom.second - dom.first) * *gen_open_unit_rational() * Rational(3, 2);
  const auto r = to_kernel_poly<T>(p).restrict_to(var, lo, hi);
  if (p.depends_on(var)) {
    const auto& ax = r.axes()[static_cast<std::size_t>(r.axis_of(var))];
    RC_ASSERT(ax.lo == lo);
    RC_ASSERT(ax.hi == hi);
  } else {
    RC_ASSERT(r.axes() == p.axes());
  }
  {
    const auto y = point_with(box, var, lo, hi);
    const Exact ex = reference_eval(p, y);
    check_value<T>(eval_at(r, y), ex, max_abs_coefficient(p) + float_scale<T>(p.restrict_to(var, lo, hi), y), "restrict_to");
  }
}

template <Scalar T>
void prop_restrict_box() {
  // Every axis at once to a random interval around its domain (restrict_to_box; in Rational on
  // integer numerators over one denominator). Values agree with the exact reference inside the
  // new box; in Rational the coefficients equal those of restricting axis by axis.
  const SystemBox box = *gen_system_box();
  const auto p = *gen_poly(box);
  SystemBox to = box;
  for (auto& dom : to) {
    const Rational lo = *gen_in_domain(dom.first, dom.second, true);
    dom = {lo, lo + (dom.second - dom.first) * *gen_open_unit_rational() * Rational(3, 2)};
  }
  const auto r = to_kernel_poly<T>(p).restrict_to_box(to);
  RC_ASSERT(r.axes().size() == p.axes().size());
  for (const auto& ax : r.axes()) {
    RC_ASSERT(ax.lo == to[static_cast<std::size_t>(ax.var)].first);
    RC_ASSERT(ax.hi == to[static_cast<std::size_t>(ax.var)].second);
  }
  BernsteinPoly<Rational> step = p;
  for (const auto& ax : p.axes()) step = step.restrict_to(ax.var, to[static_cast<std::size_t>(ax.var)].first, to[static_cast<std::size_t>(ax.var)].second);
  if constexpr (std::same_as<T, Rational>) RC_ASSERT(r.coefficients() == step.coefficients());
  const auto y = *gen_point(to);
  check_value<T>(eval_at(r, y), reference_eval(p, y), max_abs_coefficient(p) + float_scale<T>(step, y), "restrict_to_box");
}

template <Scalar T>
void check_pieces(const BernsteinPoly<Rational>& p, const SystemBox& box, int var, const Rational& at,
                  const BernsteinPoly<T>& left, const BernsteinPoly<T>& right) {
  const int k = p.axis_of(var);
  RC_ASSERT(k >= 0);
  const auto& dom = box[static_cast<std::size_t>(var)];
  RC_ASSERT(left.axes()[static_cast<std::size_t>(k)].lo == dom.first);
  RC_ASSERT(left.axes()[static_cast<std::size_t>(k)].hi == at);
  RC_ASSERT(right.axes()[static_cast<std::size_t>(k)].lo == at);
  RC_ASSERT(right.axes()[static_cast<std::size_t>(k)].hi == dom.second);
  const Rational scale = max_abs_coefficient(p);
  {
    const auto yl = point_with(box, var, dom.first, at);
    check_value<T>(eval_at(left, yl), reference_eval(p, yl), scale, "left piece");
    const auto yr = point_with(box, var, at, dom.second);
    check_value<T>(eval_at(right, yr), reference_eval(p, yr), scale, "right piece");
  }
}

template <Scalar T>
void prop_subdivide() {
  const SystemBox box = *gen_system_box();
  const auto p = *gen_poly(box);
  const int var = *rc::gen::inRange(0, static_cast<int>(box.size()));
  const auto& dom = box[static_cast<std::size_t>(var)];
  const Rational at = dom.first + *gen_open_unit_rational() * (dom.second - dom.first);
  const auto pt = to_kernel_poly<T>(p);
  const auto [left, right] = pt.subdivide(var, at);
  if (!p.depends_on(var)) {
    RC_ASSERT(left.axes() == p.axes());
    RC_ASSERT(right.axes() == p.axes());
    return;
  }
  check_pieces<T>(p, box, var, at, left, right);
}

template <Scalar T>
void prop_subdivide_local() {
  const SystemBox box = *gen_system_box();
  const auto p = *gen_poly(box, 1);
  const int axis = *rc::gen::inRange(0, static_cast<int>(p.axes().size()));
  const Rational tau = *rc::gen::oneOf(rc::gen::just(Rational(1, 2)), gen_open_unit_rational());
  const int var = p.axes()[static_cast<std::size_t>(axis)].var;
  const auto& dom = box[static_cast<std::size_t>(var)];
  const Rational at = dom.first + tau * (dom.second - dom.first);
  const auto pt = to_kernel_poly<T>(p);
  const auto [left, right] = pt.subdivide_local(axis, tau);
  check_pieces<T>(p, box, var, at, left, right);
  // The buffer-reusing form, into buffers that hold other pieces (of another split) already.
  BernsteinPoly<T> l2, r2;
  pt.subdivide_local(static_cast<int>(pt.axes().size()) - 1, Rational(1, 3), l2, r2);
  pt.subdivide_local(axis, tau, l2, r2);
  RC_ASSERT(same_poly(l2, left));
  RC_ASSERT(same_poly(r2, right));
}

template <Scalar T>
void prop_elevate() {
  const SystemBox box = *gen_system_box();
  const auto p = *gen_poly(box);
  const int var = *rc::gen::inRange(0, static_cast<int>(box.size()));
  const int extra = *rc::gen::inRange(0, 3);
  const auto pt = to_kernel_poly<T>(p);
  const auto& dom = box[static_cast<std::size_t>(var)];
  const int k = p.axis_of(var);
  const int old_degree = k >= 0 ? p.axes()[static_cast<std::size_t>(k)].degree : 0;
  const auto e = k >= 0 ? pt.elevate(var, old_degree + extra) : pt.elevate(var, extra, dom.first, dom.second);
  RC_ASSERT(e.depends_on(var));
  RC_ASSERT(e.axes()[static_cast<std::size_t>(e.axis_of(var))].degree == old_degree + extra);
  RC_ASSERT(e.axes().size() == p.axes().size() + (k >= 0 ? 0 : 1));
  const auto x = *gen_point(box, *rc::gen::arbitrary<bool>());
  check_value<T>(eval_at(e, x), reference_eval(p, x), max_abs_coefficient(p), "elevate");
}

template <Scalar T>
void prop_compose_affine() {
  const SystemBox box = *gen_system_box(3);
  const auto p = *gen_poly(box, 1, 2, 3);
  // New unknowns from 0..5 (they may reuse old indices), 1-3 of them, with their own domains.
  std::vector<int> pool{0, 1, 2, 3, 4, 5}, new_vars;
  const int count = *rc::gen::inRange(1, 4);
  for (int j = 0; j < count; ++j) {
    const auto idx = static_cast<std::size_t>(*rc::gen::inRange(0, static_cast<int>(pool.size())));
    new_vars.push_back(pool[idx]);
    pool.erase(pool.begin() + static_cast<std::ptrdiff_t>(idx));
  }
  const std::size_t m = new_vars.size();
  const auto new_domains = *rc::gen::container<SystemBox>(m, gen_domain());
  const auto coeff = rc::gen::weightedOneOf<Rational>({{2, rc::gen::just(Rational(0))}, {3, gen_dyadic(4)}, {1, gen_fraction()}});
  std::vector<std::vector<Rational>> A;
  std::vector<Rational> b;
  for (std::size_t i = 0; i < p.axes().size(); ++i) {
    A.push_back(*rc::gen::container<std::vector<Rational>>(m, coeff));
    b.push_back(*gen_small_rational());
  }
  const auto q = to_kernel_poly<T>(p).compose_affine(new_vars, new_domains, A, b);
  // Sparsity: q depends only on new unknowns with a nonzero column entry.
  for (const auto& ax : q.axes()) {
    const auto j = static_cast<std::size_t>(std::find(new_vars.begin(), new_vars.end(), ax.var) - new_vars.begin());
    RC_ASSERT(j < m);
    bool used = false;
    for (std::size_t i = 0; i < A.size(); ++i) used = used || (!A[i][j].is_zero() && p.axes()[i].degree > 0);
    RC_ASSERT(used);
  }
  // Direct substitution at a point y of the new box.
  std::vector<Rational> y(6, Rational(0));
  for (std::size_t j = 0; j < m; ++j) y[static_cast<std::size_t>(new_vars[j])] = *gen_in_domain(new_domains[j].first, new_domains[j].second);
  std::vector<Rational> x(box.size(), Rational(0));
  for (std::size_t i = 0; i < p.axes().size(); ++i) {
    Rational xi = b[i];
    for (std::size_t j = 0; j < m; ++j) xi += A[i][j] * y[static_cast<std::size_t>(new_vars[j])];
    x[static_cast<std::size_t>(p.axes()[i].var)] = xi;
  }
  const Exact ex = reference_eval(p, x);
  Rational scale = max_abs_coefficient(p);
  if constexpr (std::same_as<T, double>) scale += float_scale<T>(p.compose_affine(new_vars, new_domains, A, b), y);
  check_value<T>(eval_at(q, y), ex, scale, "compose_affine");
}

template <Scalar T>
void prop_divide_by_variable() {
  const SystemBox box = *gen_system_box();
  const auto q = *gen_poly(box, 0, 3, 2);
  const int var = *rc::gen::inRange(0, static_cast<int>(box.size()));
  const auto& dom = box[static_cast<std::size_t>(var)];
  // The root: a domain end, inside, or outside the domain.
  const Rational c = *rc::gen::oneOf(rc::gen::just(dom.first), rc::gen::just(dom.second), gen_in_domain(dom.first, dom.second, true));
  const auto factor = BernsteinPoly<Rational>::variable(var, dom.first, dom.second) - BernsteinPoly<Rational>::constant(c);
  const auto p = factor * q;
  const auto quotient = to_kernel_poly<T>(p).divide_by_variable(var, c);
  RC_ASSERT(quotient.axes().size() == p.axes().size());
  const Rational scale = max_abs_coefficient(q) + max_abs_coefficient(p);
  {
    const auto x = *gen_point(box, *rc::gen::arbitrary<bool>());
    check_value<T>(eval_at(quotient, x), reference_eval(q, x), scale, "quotient");
  }
  if constexpr (ExactScalar<T>) {  // multiplying back gives p exactly
    const auto back = factor * quotient;
    RC_ASSERT(back.axes() == p.axes());
    RC_ASSERT(back.coefficients() == p.coefficients());
  }
  // Not divisible: p + r with r != 0 has remainder r in every fibre.
  const Rational r = *gen_nonzero_rational();
  const auto not_divisible = to_kernel_poly<T>(p + BernsteinPoly<Rational>::constant(r));
  RC_ASSERT_THROWS_AS(not_divisible.divide_by_variable(var, c), DomainError);
}

template <Scalar T>
void prop_monomials() {
  const SystemBox box = *gen_system_box();
  const auto axes = *gen_axes(box, 1, 3, 3);
  // The unknowns in a random order (from_monomials sorts them).
  const std::vector<int> sorted_vars = vars_of(axes);
  std::vector<int> vars = sorted_vars;
  if (*rc::gen::arbitrary<bool>()) std::reverse(vars.begin(), vars.end());
  std::vector<std::pair<Rational, Rational>> domains;
  for (int v : vars) domains.push_back(box[static_cast<std::size_t>(v)]);
  const std::size_t nterms = static_cast<std::size_t>(*rc::gen::inRange(0, 6));
  std::vector<MonomialTerm<Rational>> terms;
  std::vector<MonomialTerm<T>> terms_t;
  std::map<std::vector<int>, Rational> dense;  // exponents in sorted-var order -> coefficient
  for (std::size_t i = 0; i < nterms; ++i) {
    std::vector<int> e = *rc::gen::container<std::vector<int>>(vars.size(), rc::gen::inRange(0, 4));
    const Rational c = *gen_small_rational();
    terms.push_back(MonomialTerm<Rational>{e, c});
    terms_t.push_back(MonomialTerm<T>{e, from_rational<T>(c)});
    std::vector<int> sorted_e(vars.size());
    for (std::size_t k = 0; k < vars.size(); ++k)
      sorted_e[static_cast<std::size_t>(std::find(sorted_vars.begin(), sorted_vars.end(), vars[k]) - sorted_vars.begin())] = e[k];
    dense[sorted_e] += c;
  }
  const auto pt = BernsteinPoly<T>::from_monomials(vars, domains, terms_t);
  RC_ASSERT(vars_of(pt.axes()) == vars_of(axes));
  Rational scale(0);
  for (const auto& t : terms) scale += abs(t.coefficient);
  if constexpr (std::same_as<T, double>) scale *= monomial_conditioning(pt.axes());
  const auto x = *gen_point(box, *rc::gen::arbitrary<bool>());
  check_value<T>(eval_at(pt, x), monomial_eval(vars, terms, x), scale, "from_monomials");
  // Back to monomials from exact data converted to the kernel: every coefficient agrees.
  const auto exact = BernsteinPoly<Rational>::from_monomials(vars, domains, terms);
  const auto mono = to_kernel_poly<T>(exact).to_monomials();
  RC_ASSERT(mono.size() == exact.size());
  for (const auto& t : mono) {
    const auto it = dense.find(t.exponents);
    const Rational want = it == dense.end() ? Rational(0) : it->second;
    check_value<T>(t.coefficient, want, scale + Rational(1), "to_monomials");
  }
  // Round trip Bernstein -> monomial -> Bernstein of the kernel polynomial.
  std::vector<std::pair<Rational, Rational>> sorted_domains;
  for (const auto& a : exact.axes()) sorted_domains.emplace_back(a.lo, a.hi);
  const auto round = BernsteinPoly<T>::from_monomials(sorted_vars, sorted_domains, mono);
  RC_ASSERT(round.axes() == exact.axes());
  if constexpr (ExactScalar<T>) {
    RC_ASSERT(round.coefficients() == exact.coefficients());
  } else {
    // A monomial round trip amplifies float error by both conversions' conditioning.
    const Rational cond = monomial_conditioning(exact.axes());
    const Rational s = (max_abs_coefficient(exact) + Rational(1)) * cond * cond;
    for (std::size_t i = 0; i < exact.size(); ++i)
      check_value<T>(round.coefficients()[i], exact.coefficients()[i], s, "round trip");
  }
}

template <Scalar T>
void prop_range() {
  const SystemBox box = *gen_system_box();
  const auto p = *gen_poly(box);
  const auto range = to_kernel_poly<T>(p).range();
  const auto& c = p.coefficients();
  const Rational mn = *std::min_element(c.begin(), c.end()), mx = *std::max_element(c.begin(), c.end());
  // The range is the enclosure of the extreme coefficients (not just any bound).
  const Rational scale = max_abs_coefficient(p);
  check_value<T>(range.lo, mn, scale, "range.lo");
  check_value<T>(range.hi, mx, scale, "range.hi");
  for (int rep = 0; rep < 2; ++rep) {
    const auto x = *gen_point(box);
    const Rational v = reference_eval(p, x).value;
    if constexpr (CertifiedScalar<T>) {
      RC_ASSERT(Rational(lower_of(range.lo)) <= v);
      RC_ASSERT(v <= Rational(upper_of(range.hi)));
    } else {
      RC_ASSERT(lower_of(range.lo) <= v.to_double() + 1e-9 * scale.to_double());
      RC_ASSERT(v.to_double() - 1e-9 * scale.to_double() <= upper_of(range.hi));
    }
  }
}

template <Scalar T>
void prop_sign() {
  const SystemBox box = *gen_system_box();
  const auto raw = *gen_poly(box);
  const int mode = *rc::gen::inRange(0, 4);  // raw, positive, negative, zero coefficients
  std::vector<Rational> c = raw.coefficients();
  for (auto& v : c) {
    if (mode == 1) v = abs(v) + Rational(1, 16);
    if (mode == 2) v = -(abs(v) + Rational(1, 16));
    if (mode == 3) v = Rational(0);
  }
  const BernsteinPoly<Rational> p(raw.axes(), c);
  const Sign3 s = to_kernel_poly<T>(p).sign();
  const bool all_pos = std::all_of(c.begin(), c.end(), [](const Rational& v) { return v.sign() > 0; });
  const bool all_neg = std::all_of(c.begin(), c.end(), [](const Rational& v) { return v.sign() < 0; });
  const bool all_zero = std::all_of(c.begin(), c.end(), [](const Rational& v) { return v.is_zero(); });
  const Sign3 exact = all_pos ? Sign3::Positive : (all_neg ? Sign3::Negative : (all_zero ? Sign3::Zero : Sign3::Unknown));
  if constexpr (CertifiedScalar<T>) {
    // Sound: a definite answer is the exact one. Complete on these well-separated data.
    RC_ASSERT(s == exact || s == Sign3::Unknown);
    if (mode != 0) RC_ASSERT(s == exact);
  } else {
    RC_ASSERT(s == exact);  // small data: the float signs are right
  }
  if (s == Sign3::Positive || s == Sign3::Negative || s == Sign3::Zero) {
    const Rational v = reference_eval(p, *gen_point(box)).value;
    RC_ASSERT(v.sign() == static_cast<int>(s));
  }
}

#define KC_ALL_KERNELS(Name, fn)                                    \
  RC_GTEST_PROP(BernsteinFloat, Name, ()) { fn<double>(); }         \
  RC_GTEST_PROP(BernsteinInterval, Name, ()) { fn<Interval>(); }    \
  RC_GTEST_PROP(BernsteinMpfr, Name, ()) { fn<MpfrInterval>(); }    \
  RC_GTEST_PROP(BernsteinExact, Name, ()) { fn<Rational>(); }

KC_ALL_KERNELS(EvaluateAndCast, prop_evaluate)
KC_ALL_KERNELS(AddSub, prop_add_sub)
KC_ALL_KERNELS(Multiply, prop_multiply)
KC_ALL_KERNELS(ScaleNegate, prop_scale_negate)
KC_ALL_KERNELS(Derivative, prop_derivative)
KC_ALL_KERNELS(RestrictTo, prop_restrict)
KC_ALL_KERNELS(RestrictToBox, prop_restrict_box)
KC_ALL_KERNELS(Subdivide, prop_subdivide)
KC_ALL_KERNELS(SubdivideLocal, prop_subdivide_local)
KC_ALL_KERNELS(Elevate, prop_elevate)
KC_ALL_KERNELS(ComposeAffine, prop_compose_affine)
KC_ALL_KERNELS(DivideByVariable, prop_divide_by_variable)
KC_ALL_KERNELS(Monomials, prop_monomials)
KC_ALL_KERNELS(Range, prop_range)
KC_ALL_KERNELS(Sign, prop_sign)

// ---------------------------------------------------------------------------------------------
// Hand-computed cases

using RPoly = BernsteinPoly<Rational>;
using R = Rational;

std::vector<R> rs(std::initializer_list<R> v) { return std::vector<R>(v); }

TEST(BernsteinHand, VariableAndProduct) {
  const auto x = RPoly::variable(0, R(0), R(1));
  EXPECT_EQ(x.coefficients(), rs({R(0), R(1)}));
  const auto one_minus_x = RPoly::constant(R(1)) - x;
  EXPECT_EQ(one_minus_x.coefficients(), rs({R(1), R(0)}));
  // x (1 - x) = (1/2) B^2_1.
  const auto p = x * one_minus_x;
  ASSERT_EQ(p.axes().size(), 1u);
  EXPECT_EQ(p.axes()[0].degree, 2);
  EXPECT_EQ(p.coefficients(), rs({R(0), R(1, 2), R(0)}));
  EXPECT_EQ(p.evaluate({R(1, 2)}), R(1, 4));
  EXPECT_EQ(p.evaluate({R(3)}), R(-6));  // extrapolation
}

TEST(BernsteinHand, MonomialsSubdivideDerivative) {
  // x^2 on [0, 2] = 4 t^2: coefficients (0, 0, 4).
  const auto p = RPoly::from_monomials({0}, {{R(0), R(2)}}, {{{2}, R(1)}});
  EXPECT_EQ(p.coefficients(), rs({R(0), R(0), R(4)}));
  EXPECT_EQ(p.derivative(0).coefficients(), rs({R(0), R(4)}));  // 2x on [0, 2]
  const auto [l, r] = p.subdivide(0, R(1));
  EXPECT_EQ(l.coefficients(), rs({R(0), R(0), R(1)}));   // x^2 on [0, 1]
  EXPECT_EQ(r.coefficients(), rs({R(1), R(2), R(4)}));   // (1 + t)^2 on [1, 2]
  EXPECT_EQ(r.axes()[0].lo, R(1));
  // restrict_to beyond the domain: x^2 on [2, 4] = (2 + 2t)^2 -> (4, 8, 16).
  EXPECT_EQ(p.restrict_to(0, R(2), R(4)).coefficients(), rs({R(4), R(8), R(16)}));
  // x^2 - 1 = (x - 1)(x + 1): quotient x + 1 on [0, 2] = (1, 3).
  const auto q = (p - RPoly::constant(R(1))).divide_by_variable(0, R(1));
  EXPECT_EQ(q.coefficients(), rs({R(1), R(3)}));
  // x^2 / x = x on [0, 2]: (0, 2) (division at the domain end).
  EXPECT_EQ(p.divide_by_variable(0, R(0)).coefficients(), rs({R(0), R(2)}));
  const auto mono = p.to_monomials();
  ASSERT_EQ(mono.size(), 3u);
  EXPECT_EQ(mono[2].exponents, std::vector<int>{2});
  EXPECT_EQ(mono[2].coefficient, R(1));
  EXPECT_EQ(mono[0].coefficient, R(0));
  EXPECT_EQ(mono[1].coefficient, R(0));
}

TEST(BernsteinHand, ConstructorSortsAxes) {
  // Axes given as (var 3, var 1): coefficient c[i3][i1]; stored sorted as [i1][i3].
  const RPoly p({BernsteinAxis{3, 1, R(0), R(1)}, BernsteinAxis{1, 2, R(0), R(1)}}, rs({R(1), R(2), R(3), R(4), R(5), R(6)}));
  ASSERT_EQ(p.axes().size(), 2u);
  EXPECT_EQ(p.axes()[0].var, 1);
  EXPECT_EQ(p.axes()[1].var, 3);
  EXPECT_EQ(p.coefficient({0, 1}), R(4));
  EXPECT_EQ(p.coefficient({2, 0}), R(3));
  EXPECT_EQ(p.coefficient({1, 1}), R(5));
  EXPECT_EQ(p.axis_of(3), 1);
  EXPECT_EQ(p.axis_of(2), -1);
}

TEST(BernsteinHand, ComposeAffineShear) {
  // x0 on [0, 1] with x0 = y1 + y2, y in [0, 1]^2: bilinear corners (0, 1, 1, 2).
  const auto x = RPoly::variable(0, R(0), R(1));
  const auto q = x.compose_affine({1, 2}, {{R(0), R(1)}, {R(0), R(1)}}, {{R(1), R(1)}}, {R(0)});
  ASSERT_EQ(q.axes().size(), 2u);
  EXPECT_EQ(q.coefficients(), rs({R(0), R(1), R(1), R(2)}));
  // A rotation by 90 degrees of p(x0, x1) = x0: x0 = -y1 (new y0 unused).
  const auto p = RPoly::variable(0, R(-1), R(1)) * RPoly::constant(R(1)).elevate(1, 1, R(-1), R(1));
  const auto rot = p.compose_affine({0, 1}, {{R(-1), R(1)}, {R(-1), R(1)}}, {{R(0), R(-1)}, {R(1), R(0)}}, {R(0), R(0)});
  EXPECT_EQ(rot.evaluate({R(1, 3), R(1, 2)}), R(-1, 2));
}

TEST(BernsteinHand, RangeAndSign) {
  const RPoly p({BernsteinAxis{0, 2, R(0), R(1)}}, rs({R(1), R(-3), R(2)}));
  const auto r = p.range();
  EXPECT_EQ(r.lo, R(-3));
  EXPECT_EQ(r.hi, R(2));
  EXPECT_EQ(p.sign(), Sign3::Unknown);
  EXPECT_EQ(RPoly::constant(R(0)).sign(), Sign3::Zero);
  EXPECT_EQ(RPoly({BernsteinAxis{0, 1, R(0), R(1)}}, rs({R(1), R(1, 5)})).sign(), Sign3::Positive);
  // (0, 1): nonnegative but zero at t = 0, so no strict sign.
  EXPECT_EQ(RPoly::variable(0, R(0), R(1)).sign(), Sign3::Unknown);
  // Interval range: [min lower, min upper] of the coefficient enclosures.
  const auto pi = p.cast<Interval>();
  EXPECT_TRUE(pi.range().lo.contains(R(-3)));
  EXPECT_TRUE(pi.range().hi.contains(R(2)));
  const auto pm = RPoly({BernsteinAxis{0, 1, R(0), R(1)}}, rs({R(1, 3), R(-2, 3)})).cast<MpfrInterval>();
  EXPECT_TRUE(pm.range().lo.contains(R(-2, 3)));
  EXPECT_FALSE(pm.range().lo.contains(R(1, 3)));
  EXPECT_TRUE(pm.range().hi.contains(R(1, 3)));
  EXPECT_EQ(pm.sign(), Sign3::Unknown);
}

TEST(BernsteinHand, IntervalMinOfNestedEnclosures) {
  // Coefficients [0, 4] and [1, 2]: min lies in [0, 2], max in [1, 4].
  const BernsteinPoly<Interval> p({BernsteinAxis{0, 1, R(0), R(1)}}, {Interval(0.0, 4.0), Interval(1.0, 2.0)});
  const auto r = p.range();
  EXPECT_EQ(r.lo.lower(), 0.0);
  EXPECT_EQ(r.lo.upper(), 2.0);
  EXPECT_EQ(r.hi.lower(), 1.0);
  EXPECT_EQ(r.hi.upper(), 4.0);
  const BernsteinPoly<MpfrInterval> q({BernsteinAxis{0, 1, R(0), R(1)}}, {MpfrInterval(0.0, 4.0), MpfrInterval(1.0, 2.0)});
  const auto rq = q.range();
  EXPECT_EQ(rq.lo.lower(), 0.0);
  EXPECT_EQ(rq.lo.upper(), 2.0);
  EXPECT_EQ(rq.hi.lower(), 1.0);
  EXPECT_EQ(rq.hi.upper(), 4.0);
}

TEST(BernsteinHand, IntervalEvaluationOverABox) {
  // x (1 - x) over x in [0, 1]: the de Casteljau enclosure contains the true range [0, 1/4].
  const auto p = (RPoly::variable(0, R(0), R(1)) * (RPoly::constant(R(1)) - RPoly::variable(0, R(0), R(1)))).cast<Interval>();
  const Interval v = p.evaluate({Interval(0.0, 1.0)});
  EXPECT_TRUE(v.contains(R(0)));
  EXPECT_TRUE(v.contains(R(1, 4)));
}

TEST(BernsteinHand, WithoutConstantAxes) {
  const auto p = RPoly::variable(0, R(0), R(1)) * RPoly::variable(2, R(0), R(1));
  const auto d = p.derivative(0);  // x2, with a degree-0 axis along x0
  ASSERT_EQ(d.axes().size(), 2u);
  const auto s = d.without_constant_axes();
  ASSERT_EQ(s.axes().size(), 1u);
  EXPECT_EQ(s.axes()[0].var, 2);
  EXPECT_EQ(s.coefficients(), rs({R(0), R(1)}));
}

// ---------------------------------------------------------------------------------------------
// Errors

TEST(BernsteinErrors, DomainMismatch) {
  const auto a = RPoly::variable(0, R(0), R(1));
  const auto b = RPoly::variable(0, R(0), R(2));
  EXPECT_THROW(a + b, DomainError);
  EXPECT_THROW(a - b, DomainError);
  EXPECT_THROW(a * b, DomainError);
  EXPECT_THROW(a.cast<Interval>() + b.cast<Interval>(), DomainError);
  EXPECT_THROW(a.elevate(0, 3, R(0), R(2)), DomainError);
}

TEST(BernsteinErrors, BadConstruction) {
  EXPECT_THROW(RPoly({BernsteinAxis{0, 2, R(0), R(1)}}, rs({R(1), R(2)})), DomainError);  // size
  EXPECT_THROW(RPoly({BernsteinAxis{0, 0, R(1), R(1)}}, rs({R(1)})), DomainError);       // empty domain
  EXPECT_THROW(RPoly({BernsteinAxis{0, -1, R(0), R(1)}}, rs({})), DomainError);          // degree
  EXPECT_THROW(RPoly({BernsteinAxis{1, 0, R(0), R(1)}, BernsteinAxis{1, 0, R(0), R(1)}}, rs({R(1)})), DomainError);
  EXPECT_THROW(RPoly::variable(0, R(2), R(1)), DomainError);
  EXPECT_THROW(RPoly::from_monomials({0, 0}, {{R(0), R(1)}, {R(0), R(1)}}, {}), DomainError);
  EXPECT_THROW(RPoly::from_monomials({0}, {{R(0), R(1)}}, {{{-1}, R(1)}}), DomainError);
  EXPECT_THROW(RPoly::from_monomials({0}, {{R(0), R(1)}}, {{{1, 1}, R(1)}}), DomainError);
}

TEST(BernsteinErrors, BadOperations) {
  const auto p = RPoly::from_monomials({0}, {{R(0), R(2)}}, {{{2}, R(1)}});
  EXPECT_THROW(p.subdivide(0, R(0)), DomainError);
  EXPECT_THROW(p.subdivide(0, R(3)), DomainError);
  EXPECT_THROW(p.subdivide_local(0, R(1)), DomainError);
  EXPECT_THROW(p.subdivide_local(1, R(1, 2)), DomainError);
  EXPECT_THROW(p.restrict_to(0, R(1), R(1)), DomainError);
  EXPECT_THROW(p.elevate(0, 1), DomainError);
  EXPECT_THROW(p.elevate(5, 1), DomainError);  // unknown domain
  EXPECT_THROW(p.evaluate({}), DomainError);
  EXPECT_THROW(p.evaluate_local({R(0), R(0)}), DomainError);
  EXPECT_THROW(p.coefficient({3}), DomainError);
  EXPECT_THROW(p.compose_affine({1, 1}, {{R(0), R(1)}, {R(0), R(1)}}, {{R(1), R(1)}}, {R(0)}), DomainError);
  EXPECT_THROW(p.compose_affine({1}, {{R(0), R(1)}}, {{R(1), R(1)}}, {R(0)}), DomainError);
  BernsteinPoly<Rational> l, r;
  EXPECT_THROW(p.subdivide_local(0, R(1, 2), l, l), DomainError);
}

TEST(BernsteinErrors, NotDivisible) {
  const auto p = RPoly::from_monomials({0}, {{R(0), R(2)}}, {{{2}, R(1)}, {{0}, R(1)}});  // x^2 + 1
  EXPECT_THROW(p.divide_by_variable(0, R(0)), DomainError);
  EXPECT_THROW(p.divide_by_variable(0, R(1)), DomainError);
  EXPECT_THROW(p.divide_by_variable(0, R(2)), DomainError);
  EXPECT_THROW(p.divide_by_variable(1, R(0)), DomainError);  // constant along x1 and nonzero
  EXPECT_THROW(p.cast<Interval>().divide_by_variable(0, R(1, 3)), DomainError);
  EXPECT_THROW(p.cast<MpfrInterval>().divide_by_variable(0, R(1, 3)), DomainError);
  EXPECT_THROW(p.cast<double>().divide_by_variable(0, R(1, 3)), DomainError);
  // The zero polynomial is divisible by anything, with quotient zero.
  EXPECT_EQ(RPoly::constant(R(0)).divide_by_variable(3, R(5)).sign(), Sign3::Zero);
}

TEST(BernsteinErrors, InvalidIntervalPropagatesWithoutException) {
  // An invalid interval point (e.g. from a division by an interval containing 0) never throws.
  const auto p = RPoly::variable(0, R(0), R(1)).cast<Interval>();
  const Interval v = p.evaluate({Interval::invalid()});
  EXPECT_FALSE(v.is_valid());
}

}  // namespace
