#pragma once
// Template definitions of BernsteinPoly<T>. Included by bernstein_poly.cpp (which instantiates
// double, Interval, MpfrInterval and Rational) and only by code that needs another instantiation.
//
// Conventions used throughout: an axis k of degree d_k has n_k = d_k + 1 coefficients; the
// coefficient tensor is row-major, so axis k has stride inner_k = prod_{j>k} n_j and the tensor
// splits into outer_k = prod_{j<k} n_j blocks of n_k * inner_k values ("rows" of length inner_k).
// Every change of basis along one axis is a small matrix computed exactly in Rational and then
// converted to T (one outward rounding per entry), applied to all fibres; the hot path
// (subdivide_local) is an in-place de Casteljau pass instead.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <map>
#include <type_traits>
#include <string>
#include <utility>
#include <vector>

#include "kcontact/bezier/bernstein_poly.hpp"
#include "kcontact/kernel/error.hpp"

namespace kc {
namespace bernstein_detail {

using RMatrix = std::vector<std::vector<Rational>>;  // [row][column]

/// C(n, k) for 0 <= k <= n from a per-thread Pascal triangle grown on demand. References stay
/// valid: growing the outer vector moves the rows, which keeps their element buffers.
inline const Rational& binom(int n, int k) {
  thread_local std::vector<std::vector<Rational>> rows;
  while (rows.size() <= static_cast<std::size_t>(n)) {
    const std::size_t i = rows.size();
    std::vector<Rational> row(i + 1, Rational(1));
    for (std::size_t j = 1; j < i; ++j) row[j] = rows[i - 1][j - 1] + rows[i - 1][j];
    rows.push_back(std::move(row));
  }
  return rows[static_cast<std::size_t>(n)][static_cast<std::size_t>(k)];
}

inline std::size_t count_of(const std::vector<BernsteinAxis>& axes) {
  std::size_t n = 1;
  for (const auto& a : axes) n *= static_cast<std::size_t>(a.degree) + 1;
  return n;
}
inline std::size_t outer_of(const std::vector<BernsteinAxis>& axes, std::size_t k) {
  std::size_t n = 1;
  for (std::size_t j = 0; j < k; ++j) n *= static_cast<std::size_t>(axes[j].degree) + 1;
  return n;
}
inline std::size_t inner_of(const std::vector<BernsteinAxis>& axes, std::size_t k) {
  std::size_t n = 1;
  for (std::size_t j = k + 1; j < axes.size(); ++j) n *= static_cast<std::size_t>(axes[j].degree) + 1;
  return n;
}
inline std::vector<std::size_t> strides_of(const std::vector<BernsteinAxis>& axes) {
  std::vector<std::size_t> s(axes.size());
  std::size_t n = 1;
  for (std::size_t k = axes.size(); k-- > 0;) {
    s[k] = n;
    n *= static_cast<std::size_t>(axes[k].degree) + 1;
  }
  return s;
}

[[noreturn]] inline void fail(const std::string& what) { throw DomainError("BernsteinPoly: " + what); }

/// Visits every multi-index of the row-major tensor with extents `dims`, calling
/// f(flat_index, src_offset) where src_offset = sum_k index_k * src_strides[k] (a stride of 0
/// broadcasts along that axis).
template <class F>
void for_each_index(const std::vector<std::size_t>& dims, const std::vector<std::size_t>& src_strides, F&& f) {
  std::size_t total = 1;
  for (std::size_t d : dims) total *= d;
  std::vector<std::size_t> idx(dims.size(), 0);
  std::size_t off = 0;
  for (std::size_t flat = 0; flat < total; ++flat) {
    f(flat, off);
    for (std::size_t k = dims.size(); k-- > 0;) {
      ++idx[k];
      off += src_strides[k];
      if (idx[k] < dims[k]) break;
      off -= src_strides[k] * dims[k];
      idx[k] = 0;
    }
  }
}

/// A matrix in T with a mask of its exactly-zero entries (skipped when applied).
template <class T>
struct LinearMap {
  std::size_t rows = 0, cols = 0;
  std::vector<T> a;
  std::vector<unsigned char> nonzero;
};

template <Scalar T>
LinearMap<T> to_map(const RMatrix& m) {
  LinearMap<T> r;
  r.rows = m.size();
  r.cols = m.empty() ? 0 : m[0].size();
  r.a.reserve(r.rows * r.cols);
  r.nonzero.reserve(r.rows * r.cols);
  for (const auto& row : m) {
    for (const Rational& v : row) {
      r.a.push_back(from_rational<T>(v));
      r.nonzero.push_back(v.is_zero() ? 0 : 1);
    }
  }
  return r;
}

/// out = M applied along one axis: out[o][i][e] = sum_j M[i][j] in[o][j][e].
template <Scalar T>
std::vector<T> apply_along_axis(const std::vector<T>& in, std::size_t outer, std::size_t inner,
                                const LinearMap<T>& m) {
  std::vector<T> out(outer * m.rows * inner);
  T tmp{};
  for (std::size_t o = 0; o < outer; ++o) {
    const T* src = in.data() + o * m.cols * inner;
    T* dst = out.data() + o * m.rows * inner;
    for (std::size_t i = 0; i < m.rows; ++i) {
      for (std::size_t j = 0; j < m.cols; ++j) {
        if (!m.nonzero[i * m.cols + j]) continue;
        const T& mij = m.a[i * m.cols + j];
        for (std::size_t e = 0; e < inner; ++e) {
          tmp = src[j * inner + e];
          tmp *= mij;
          dst[i * inner + e] += tmp;
        }
      }
    }
  }
  return out;
}

/// Exact per-axis bases changes (all in Rational).

/// Degree elevation d -> d + r: c'_i = sum_j C(d,j) C(r,i-j) / C(d+r,i) c_j.
inline RMatrix elevation_matrix(int d, int r) {
  RMatrix m(static_cast<std::size_t>(d + r + 1), std::vector<Rational>(static_cast<std::size_t>(d + 1)));
  for (int i = 0; i <= d + r; ++i) {
    Rational denom = binom(d + r, i);
    for (int j = std::max(0, i - r); j <= std::min(d, i); ++j) {
      m[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] = binom(d, j) * binom(r, i - j) / denom;
    }
  }
  return m;
}

/// elevation_matrix(d, r) as a map in T. Kept per thread for double and Interval (the entries
/// are fixed there); other types (MPFR's precision may change between calls) convert afresh.
template <Scalar T>
LinearMap<T> elevation_map(int d, int r) {
  if constexpr (std::is_same_v<T, double> || std::is_same_v<T, Interval>) {
    thread_local std::map<std::pair<int, int>, LinearMap<T>> cache;
    const auto key = std::make_pair(d, r);
    auto it = cache.find(key);
    if (it == cache.end()) it = cache.emplace(key, to_map<T>(elevation_matrix(d, r))).first;
    return it->second;
  } else {
    return to_map<T>(elevation_matrix(d, r));
  }
}

/// Column e: the Bernstein coefficients (degree d on [lo, hi]) of x^e, e = 0..d.
/// x = lo + w t, x^e = sum_j C(e,j) lo^(e-j) w^j t^j and t^j = sum_{i>=j} C(i,j)/C(d,j) B^d_i.
inline RMatrix monomial_to_bernstein(int d, const Rational& lo, const Rational& hi) {
  const Rational w = hi - lo;
  std::vector<Rational> lop(static_cast<std::size_t>(d + 1), Rational(1)), wp(lop);
  for (int k = 1; k <= d; ++k) {
    lop[static_cast<std::size_t>(k)] = lop[static_cast<std::size_t>(k - 1)] * lo;
    wp[static_cast<std::size_t>(k)] = wp[static_cast<std::size_t>(k - 1)] * w;
  }
  RMatrix m(static_cast<std::size_t>(d + 1), std::vector<Rational>(static_cast<std::size_t>(d + 1)));
  for (int i = 0; i <= d; ++i) {
    for (int e = 0; e <= d; ++e) {
      Rational s(0);
      for (int j = 0; j <= std::min(e, i); ++j) {
        s += binom(e, j) * lop[static_cast<std::size_t>(e - j)] * wp[static_cast<std::size_t>(j)] *
             binom(i, j) / binom(d, j);
      }
      m[static_cast<std::size_t>(i)][static_cast<std::size_t>(e)] = s;
    }
  }
  return m;
}

/// Column i: the monomial coefficients (x^m, m = 0..d) of B^d_i((x - lo) / w).
/// B^d_i(t) = sum_{j>=i} (-1)^(j-i) C(d,i) C(d-i,j-i) t^j, t^j = w^-j sum_m C(j,m) x^m (-lo)^(j-m).
inline RMatrix bernstein_to_monomial(int d, const Rational& lo, const Rational& hi) {
  const Rational w = hi - lo;
  std::vector<Rational> mlop(static_cast<std::size_t>(d + 1), Rational(1)), iwp(mlop);
  for (int k = 1; k <= d; ++k) {
    mlop[static_cast<std::size_t>(k)] = mlop[static_cast<std::size_t>(k - 1)] * (-lo);
    iwp[static_cast<std::size_t>(k)] = iwp[static_cast<std::size_t>(k - 1)] / w;
  }
  RMatrix m(static_cast<std::size_t>(d + 1), std::vector<Rational>(static_cast<std::size_t>(d + 1)));
  for (int mm = 0; mm <= d; ++mm) {
    for (int i = 0; i <= d; ++i) {
      Rational s(0);
      for (int j = std::max(i, mm); j <= d; ++j) {
        Rational term = binom(d, i) * binom(d - i, j - i) * iwp[static_cast<std::size_t>(j)] * binom(j, mm) *
                        mlop[static_cast<std::size_t>(j - mm)];
        if ((j - i) % 2 != 0) term = -term;
        s += term;
      }
      m[static_cast<std::size_t>(mm)][static_cast<std::size_t>(i)] = s;
    }
  }
  return m;
}

/// de Casteljau in Rational on one coefficient vector: the piece over [0, tau] or [tau, 1]
/// (tau arbitrary: outside (0, 1) this is the exact reparametrisation t = tau * s or
/// t = tau + (1 - tau) s).
inline std::vector<Rational> casteljau_piece(std::vector<Rational> c, const Rational& tau, bool left) {
  const std::size_t n = c.size();
  std::vector<Rational> out(n);
  out[0] = c[0];
  for (std::size_t r = 1; r < n; ++r) {
    for (std::size_t j = 0; j + r < n; ++j) c[j] += tau * (c[j + 1] - c[j]);
    out[r] = c[0];
  }
  if (left) return out;
  return c;  // row j last updated at level n-1-j: the right piece
}

/// The matrix taking coefficients on [0, 1] to coefficients on [alpha, beta] (alpha < beta, local
/// coordinates, anywhere on the line): two exact de Casteljau reparametrisations per unit vector.
inline RMatrix restriction_matrix(int d, const Rational& alpha, const Rational& beta) {
  const std::size_t n = static_cast<std::size_t>(d + 1);
  RMatrix m(n, std::vector<Rational>(n));
  for (std::size_t j = 0; j < n; ++j) {
    std::vector<Rational> e(n, Rational(0));
    e[j] = Rational(1);
    if (alpha != Rational(1)) {
      e = casteljau_piece(std::move(e), alpha, false);                              // on [alpha, 1]
      e = casteljau_piece(std::move(e), (beta - alpha) / (Rational(1) - alpha), true);  // [alpha, beta]
    } else {
      e = casteljau_piece(std::move(e), beta, true);          // on [0, beta], beta > 1
      e = casteljau_piece(std::move(e), alpha / beta, false);  // [alpha, beta]
    }
    for (std::size_t i = 0; i < n; ++i) m[i][j] = e[i];
  }
  return m;
}

/// The coefficient tensor `c` on `axes` with maps[k] applied along axis k (an empty map leaves
/// the axis as it is; each map square, of the axis's size), computed on integer numerators over
/// a common denominator and reduced once per coefficient at the end. Exact. Defined with the
/// Rational kernel (bernstein_poly_rational.cpp).
std::vector<Rational> apply_exact_maps(const std::vector<BernsteinAxis>& axes, const std::vector<Rational>& c,
                                       const std::vector<RMatrix>& maps);

inline RMatrix multiply_matrices(const RMatrix& a, const RMatrix& b) {
  RMatrix c(a.size(), std::vector<Rational>(b.empty() ? 0 : b[0].size()));
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t k = 0; k < b.size(); ++k) {
      if (a[i][k].is_zero()) continue;
      for (std::size_t j = 0; j < c[i].size(); ++j) c[i][j] += a[i][k] * b[k][j];
    }
  return c;
}

/// Division of a degree-d univariate Bernstein polynomial on [lo, hi] by (x - c):
/// quotient = Q p (d x (d+1)), remainder = r . p (the value p(c) in the generic case).
struct DivisionMaps {
  RMatrix quotient;
  std::vector<Rational> remainder;
};
inline DivisionMaps division_maps(int d, const Rational& lo, const Rational& hi, const Rational& c) {
  const std::size_t n = static_cast<std::size_t>(d + 1);
  const Rational w = hi - lo;
  DivisionMaps m;
  m.quotient.assign(n - 1, std::vector<Rational>(n));
  m.remainder.assign(n, Rational(0));
  if (c == lo) {
    // x - lo = w t and t B^{d-1}_i = (i+1)/d B^d_{i+1}: p_{i+1} = w (i+1)/d q_i.
    for (std::size_t i = 0; i + 1 < n; ++i)
      m.quotient[i][i + 1] = Rational(d) / (w * Rational(static_cast<long>(i + 1)));
    m.remainder[0] = Rational(1);
  } else if (c == hi) {
    // x - hi = -w (1 - t) and (1 - t) B^{d-1}_i = (d-i)/d B^d_i: p_i = -w (d-i)/d q_i.
    for (std::size_t i = 0; i + 1 < n; ++i)
      m.quotient[i][i] = -Rational(d) / (w * Rational(static_cast<long>(n - 1 - i)));
    m.remainder[n - 1] = Rational(1);
  } else {
    // Monomial basis around c: with y = x - c the axis' domain is [lo - c, hi - c];
    // p = sum_m a_m y^m, q = sum_{m>=1} a_m y^(m-1), remainder a_0 = p(c).
    RMatrix to_mono = bernstein_to_monomial(d, lo - c, hi - c);
    RMatrix shift(n - 1, std::vector<Rational>(n));
    for (std::size_t i = 0; i + 1 < n; ++i) shift[i][i + 1] = Rational(1);
    RMatrix back = monomial_to_bernstein(d - 1, lo - c, hi - c);
    m.quotient = multiply_matrices(back, multiply_matrices(shift, to_mono));
    m.remainder = to_mono[0];
  }
  return m;
}

/// a <- (1 - tau) a + tau b, in place, without allocation for any kernel (one scratch value).
/// The convex form keeps interval widths down; exact rationals use the cheaper a + tau (b - a).
inline bool is_half(const Rational& q) {
  return mpz_cmp_ui(mpq_numref(q.get_mpq_t()), 1) == 0 && mpz_cmp_ui(mpq_denref(q.get_mpq_t()), 2) == 0;
}

template <Scalar T>
class Lerp {
 public:
  // tau = 1/2 (the usual split) is 0.5 exactly in every kernel: no rational arithmetic.
  explicit Lerp(const Rational& tau)
      : half_(is_half(tau)),
        t_(half_ ? from_double<T>(0.5) : from_rational<T>(tau)),
        omt_(half_ ? t_ : from_rational<T>(Rational(1) - tau)) {}
  void operator()(T& a, const T& b) {
    if constexpr (ExactScalar<T>) {
      tmp_ = b;
      tmp_ -= a;
      tmp_ *= t_;
      a += tmp_;
    } else {
      if (half_) {  // t_ == 1/2 exactly: one rounding less
        a += b;
        a *= t_;
      } else {
        a *= omt_;
        tmp_ = b;
        tmp_ *= t_;
        a += tmp_;
      }
    }
  }

 private:
  bool half_;
  T t_, omt_, tmp_{};
};

/// Lerp with a T parameter (evaluation at a possibly non-point t).
template <Scalar T>
class LerpT {
 public:
  explicit LerpT(const T& t) : t_(t), omt_(T(1) - t) {}
  void operator()(T& a, const T& b) {
    a *= omt_;
    tmp_ = b;
    tmp_ *= t_;
    a += tmp_;
  }

 private:
  T t_, omt_, tmp_{};
};

/// Per-thread scratch vectors (reused by evaluation so that MPFR values keep their limbs).
template <class T>
std::vector<T>& scratch(int slot) {
  thread_local std::vector<T> buffers[2];
  return buffers[slot];
}

// Interval min/max of two enclosures: the enclosure of min(a, b) over all points.
inline Interval interval_min(const Interval& a, const Interval& b) {
  return Interval(std::min(a.lower(), b.lower()), std::min(a.upper(), b.upper()));
}
inline Interval interval_max(const Interval& a, const Interval& b) {
  return Interval(std::max(a.lower(), b.lower()), std::max(a.upper(), b.upper()));
}
inline MpfrInterval interval_min(const MpfrInterval& a, const MpfrInterval& b) {
  const bool left_a = mpfr_lessequal_p(&a.raw()->left, &b.raw()->left);
  const bool right_a = mpfr_lessequal_p(&a.raw()->right, &b.raw()->right);
  if (left_a && right_a) return a;
  if (!left_a && !right_a) return b;
  // One nests inside the other: [lower of the one, upper of the other].
  const MpfrInterval& lower_src = left_a ? a : b;
  const MpfrInterval& upper_src = left_a ? b : a;
  return hull(MpfrInterval(lower_src.lower_exact()), upper_src);
}
inline MpfrInterval interval_max(const MpfrInterval& a, const MpfrInterval& b) {
  return -interval_min(-a, -b);
}

/// Axis union of two polynomials; `pos_a[k]` is where a's axis k sits in the union.
struct AxisUnion {
  std::vector<BernsteinAxis> axes;
  std::vector<std::size_t> pos_a, pos_b;
};
inline AxisUnion unite_axes(const std::vector<BernsteinAxis>& a, const std::vector<BernsteinAxis>& b,
                            bool add_degrees) {
  AxisUnion u;
  std::size_t i = 0, j = 0;
  while (i < a.size() || j < b.size()) {
    if (j == b.size() || (i < a.size() && a[i].var < b[j].var)) {
      u.pos_a.push_back(u.axes.size());
      u.axes.push_back(a[i++]);
    } else if (i == a.size() || b[j].var < a[i].var) {
      u.pos_b.push_back(u.axes.size());
      u.axes.push_back(b[j++]);
    } else {
      if (a[i].lo != b[j].lo || a[i].hi != b[j].hi)
        fail("domains of unknown " + std::to_string(a[i].var) + " differ: [" + a[i].lo.str() + ", " +
             a[i].hi.str() + "] vs [" + b[j].lo.str() + ", " + b[j].hi.str() + "]");
      BernsteinAxis ax = a[i];
      ax.degree = add_degrees ? a[i].degree + b[j].degree : std::max(a[i].degree, b[j].degree);
      u.pos_a.push_back(u.axes.size());
      u.pos_b.push_back(u.axes.size());
      u.axes.push_back(ax);
      ++i;
      ++j;
    }
  }
  return u;
}

inline std::vector<std::size_t> dims_of(const std::vector<BernsteinAxis>& axes) {
  std::vector<std::size_t> d(axes.size());
  for (std::size_t k = 0; k < axes.size(); ++k) d[k] = static_cast<std::size_t>(axes[k].degree) + 1;
  return d;
}

}  // namespace bernstein_detail

// ------------------------------------------------------------------------------------------
// Construction and access

template <Scalar T>
BernsteinPoly<T>::BernsteinPoly() : coeffs_(1, from_rational<T>(Rational(0))) {}

template <Scalar T>
BernsteinPoly<T>::BernsteinPoly(std::vector<BernsteinAxis> axes, std::vector<T> coefficients) {
  namespace bd = bernstein_detail;
  std::size_t n = 1;
  for (const auto& a : axes) {
    if (a.degree < 0) bd::fail("negative degree along unknown " + std::to_string(a.var));
    if (!(a.lo < a.hi)) bd::fail("empty domain [" + a.lo.str() + ", " + a.hi.str() + "]");
    const std::size_t m = static_cast<std::size_t>(a.degree) + 1;
    if (n > std::numeric_limits<std::size_t>::max() / m) bd::fail("too many coefficients");
    n *= m;
  }
  if (coefficients.size() != n)
    bd::fail("expected " + std::to_string(n) + " coefficients, got " + std::to_string(coefficients.size()));
  std::vector<std::size_t> order(axes.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) { return axes[x].var < axes[y].var; });
  for (std::size_t k = 1; k < order.size(); ++k)
    if (axes[order[k]].var == axes[order[k - 1]].var) bd::fail("unknown " + std::to_string(axes[order[k]].var) + " twice");
  bool sorted = true;
  for (std::size_t k = 0; k < order.size(); ++k) sorted = sorted && order[k] == k;
  if (sorted) {
    axes_ = std::move(axes);
    coeffs_ = std::move(coefficients);
    return;
  }
  // Permute: new axis k is old axis order[k]; new flat index -> old offset via old strides.
  const std::vector<std::size_t> old_strides = bd::strides_of(axes);
  std::vector<BernsteinAxis> sorted_axes(axes.size());
  std::vector<std::size_t> strides(axes.size());
  for (std::size_t k = 0; k < order.size(); ++k) {
    sorted_axes[k] = axes[order[k]];
    strides[k] = old_strides[order[k]];
  }
  std::vector<T> c(n);
  bd::for_each_index(bd::dims_of(sorted_axes), strides, [&](std::size_t flat, std::size_t off) { c[flat] = coefficients[off]; });
  axes_ = std::move(sorted_axes);
  coeffs_ = std::move(c);
}

template <Scalar T>
BernsteinPoly<T> BernsteinPoly<T>::constant(const T& c) {
  return BernsteinPoly(Trusted{}, {}, std::vector<T>{c});
}

template <Scalar T>
BernsteinPoly<T> BernsteinPoly<T>::variable(int var, const Rational& lo, const Rational& hi) {
  if (!(lo < hi)) bernstein_detail::fail("empty domain [" + lo.str() + ", " + hi.str() + "]");
  return BernsteinPoly(Trusted{}, {BernsteinAxis{var, 1, lo, hi}}, {from_rational<T>(lo), from_rational<T>(hi)});
}

template <Scalar T>
int BernsteinPoly<T>::axis_of(int var) const {
  for (std::size_t k = 0; k < axes_.size(); ++k)
    if (axes_[k].var == var) return static_cast<int>(k);
  return -1;
}

template <Scalar T>
const T& BernsteinPoly<T>::coefficient(const std::vector<int>& index) const {
  if (index.size() != axes_.size()) bernstein_detail::fail("multi-index of the wrong length");
  std::size_t flat = 0;
  for (std::size_t k = 0; k < axes_.size(); ++k) {
    if (index[k] < 0 || index[k] > axes_[k].degree) bernstein_detail::fail("multi-index out of range");
    flat = flat * (static_cast<std::size_t>(axes_[k].degree) + 1) + static_cast<std::size_t>(index[k]);
  }
  return coeffs_[flat];
}

// ------------------------------------------------------------------------------------------
// Monomial basis

template <Scalar T>
BernsteinPoly<T> BernsteinPoly<T>::from_monomials(const std::vector<int>& vars,
                                                  const std::vector<std::pair<Rational, Rational>>& domains,
                                                  const std::vector<MonomialTerm<T>>& terms) {
  namespace bd = bernstein_detail;
  if (vars.size() != domains.size()) bd::fail("from_monomials: one domain per unknown expected");
  std::vector<BernsteinAxis> axes(vars.size());
  for (std::size_t k = 0; k < vars.size(); ++k) axes[k] = BernsteinAxis{vars[k], 0, domains[k].first, domains[k].second};
  for (const auto& t : terms) {
    if (t.exponents.size() != vars.size()) bd::fail("from_monomials: exponent list of the wrong length");
    for (std::size_t k = 0; k < vars.size(); ++k) {
      if (t.exponents[k] < 0) bd::fail("from_monomials: negative exponent");
      axes[k].degree = std::max(axes[k].degree, t.exponents[k]);
    }
  }
  // Dense monomial tensor in the given order (the constructor sorts the axes at the end).
  std::vector<T> c(bd::count_of(axes), from_rational<T>(Rational(0)));
  const std::vector<std::size_t> strides = bd::strides_of(axes);
  for (const auto& t : terms) {
    std::size_t flat = 0;
    for (std::size_t k = 0; k < vars.size(); ++k) flat += static_cast<std::size_t>(t.exponents[k]) * strides[k];
    c[flat] += t.coefficient;
  }
  for (std::size_t k = 0; k < axes.size(); ++k) {
    if (!(axes[k].lo < axes[k].hi)) bd::fail("empty domain [" + axes[k].lo.str() + ", " + axes[k].hi.str() + "]");
    if (axes[k].degree == 0) continue;  // x^0 = B^0_0
    auto m = bd::to_map<T>(bd::monomial_to_bernstein(axes[k].degree, axes[k].lo, axes[k].hi));
    c = bd::apply_along_axis(c, bd::outer_of(axes, k), bd::inner_of(axes, k), m);
  }
  return BernsteinPoly(std::move(axes), std::move(c));
}

template <Scalar T>
std::vector<MonomialTerm<T>> BernsteinPoly<T>::to_monomials() const {
  namespace bd = bernstein_detail;
  std::vector<T> c = coeffs_;
  for (std::size_t k = 0; k < axes_.size(); ++k) {
    if (axes_[k].degree == 0) continue;
    auto m = bd::to_map<T>(bd::bernstein_to_monomial(axes_[k].degree, axes_[k].lo, axes_[k].hi));
    c = bd::apply_along_axis(c, bd::outer_of(axes_, k), bd::inner_of(axes_, k), m);
  }
  std::vector<MonomialTerm<T>> terms;
  terms.reserve(c.size());
  std::vector<int> e(axes_.size(), 0);
  for (std::size_t flat = 0; flat < c.size(); ++flat) {
    terms.push_back(MonomialTerm<T>{e, std::move(c[flat])});
    for (std::size_t k = axes_.size(); k-- > 0;) {
      if (++e[k] <= axes_[k].degree) break;
      e[k] = 0;
    }
  }
  return terms;
}

// ------------------------------------------------------------------------------------------
// Arithmetic

template <Scalar T>
BernsteinPoly<T> BernsteinPoly<T>::operator-() const {
  std::vector<T> c;
  c.reserve(coeffs_.size());
  for (const T& v : coeffs_) c.push_back(-v);
  return BernsteinPoly(Trusted{}, axes_, std::move(c));
}

template <Scalar T>
BernsteinPoly<T> BernsteinPoly<T>::scale(const T& s) const {
  std::vector<T> c = coeffs_;
  for (T& v : c) v *= s;
  return BernsteinPoly(Trusted{}, axes_, std::move(c));
}

template <Scalar T>
BernsteinPoly<T> BernsteinPoly<T>::combine(const BernsteinPoly& b, int sign) const {
  namespace bd = bernstein_detail;
  bd::AxisUnion u = bd::unite_axes(axes_, b.axes_, false);
  // Elevates an operand along its own axes to the union's degrees, then lays it out on the
  // union (stride 0 along the axes it lacks: constant there).
  auto elevated = [&](const BernsteinPoly& p, const std::vector<std::size_t>& pos, std::vector<std::size_t>& strides) {
    std::vector<BernsteinAxis> ax = p.axes_;
    std::vector<T> c = p.coeffs_;
    for (std::size_t k = 0; k < ax.size(); ++k) {
      const int target = u.axes[pos[k]].degree;
      if (target == ax[k].degree) continue;
      const auto m = bd::elevation_map<T>(ax[k].degree, target - ax[k].degree);
      c = bd::apply_along_axis(c, bd::outer_of(ax, k), bd::inner_of(ax, k), m);
      ax[k].degree = target;
    }
    const std::vector<std::size_t> own = bd::strides_of(ax);
    strides.assign(u.axes.size(), 0);
    for (std::size_t k = 0; k < ax.size(); ++k) strides[pos[k]] = own[k];
    return c;
  };
  std::vector<std::size_t> sa, sb;
  std::vector<T> ca = elevated(*this, u.pos_a, sa);
  std::vector<T> cb = elevated(b, u.pos_b, sb);
  const std::vector<std::size_t> dims = bd::dims_of(u.axes);
  std::vector<T> out;
  if (ca.size() == bd::count_of(u.axes)) {
    out = std::move(ca);  // a already has the union's layout
  } else {
    out.resize(bd::count_of(u.axes));
    bd::for_each_index(dims, sa, [&](std::size_t flat, std::size_t off) { out[flat] = ca[off]; });
  }
  if (sign > 0) {
    bd::for_each_index(dims, sb, [&](std::size_t flat, std::size_t off) { out[flat] += cb[off]; });
  } else {
    bd::for_each_index(dims, sb, [&](std::size_t flat, std::size_t off) { out[flat] -= cb[off]; });
  }
  return BernsteinPoly(Trusted{}, std::move(u.axes), std::move(out));
}

template <Scalar T>
BernsteinPoly<T> BernsteinPoly<T>::multiply(const BernsteinPoly& b) const {
  namespace bd = bernstein_detail;
  // (f g)_K = sum_{I+J=K} [prod C(m,i) C(n,j) / C(m+n,k)] f_I g_J: scale both operands by their
  // binomials, convolve, divide by the product's binomials (exact Bernstein product).
  bd::AxisUnion u = bd::unite_axes(axes_, b.axes_, true);
  const std::vector<std::size_t> out_strides = bd::strides_of(u.axes);
  // Binomials C(deg, i) as T per axis.
  auto binomials = [](int deg) {
    std::vector<T> r;
    for (int i = 0; i <= deg; ++i) r.push_back(from_rational<T>(bd::binom(deg, i)));
    return r;
  };
  // Scaled coefficients and their offsets in the product tensor.
  auto prepare = [&](const BernsteinPoly& p, const std::vector<std::size_t>& pos, std::vector<T>& scaled,
                     std::vector<std::size_t>& offsets) {
    std::vector<std::vector<T>> bins;
    for (const auto& ax : p.axes_) bins.push_back(binomials(ax.degree));
    scaled = p.coeffs_;
    offsets.resize(p.coeffs_.size());
    std::vector<int> idx(p.axes_.size(), 0);
    for (std::size_t flat = 0; flat < scaled.size(); ++flat) {
      std::size_t off = 0;
      for (std::size_t k = 0; k < idx.size(); ++k) {
        if (p.axes_[k].degree > 0) scaled[flat] *= bins[k][static_cast<std::size_t>(idx[k])];
        off += static_cast<std::size_t>(idx[k]) * out_strides[pos[k]];
      }
      offsets[flat] = off;
      for (std::size_t k = idx.size(); k-- > 0;) {
        if (++idx[k] <= p.axes_[k].degree) break;
        idx[k] = 0;
      }
    }
  };
  std::vector<T> fa, fb;
  std::vector<std::size_t> oa, ob;
  prepare(*this, u.pos_a, fa, oa);
  prepare(b, u.pos_b, fb, ob);
  std::vector<T> out(bd::count_of(u.axes));
  T tmp{};
  for (std::size_t i = 0; i < fa.size(); ++i) {
    for (std::size_t j = 0; j < fb.size(); ++j) {
      tmp = fa[i];
      tmp *= fb[j];
      out[oa[i] + ob[j]] += tmp;
    }
  }
  std::vector<std::vector<T>> bins;
  for (const auto& ax : u.axes) bins.push_back(binomials(ax.degree));
  std::vector<int> idx(u.axes.size(), 0);
  T divisor{};
  for (std::size_t flat = 0; flat < out.size(); ++flat) {
    bool any = false;
    for (std::size_t k = 0; k < idx.size(); ++k) {
      const std::size_t i = static_cast<std::size_t>(idx[k]);
      if (i == 0 || static_cast<int>(i) == u.axes[k].degree) continue;  // C = 1
      if (!any) {
        divisor = bins[k][i];
        any = true;
      } else {
        divisor *= bins[k][i];
      }
    }
    if (any) out[flat] /= divisor;
    for (std::size_t k = idx.size(); k-- > 0;) {
      if (++idx[k] <= u.axes[k].degree) break;
      idx[k] = 0;
    }
  }
  return BernsteinPoly(Trusted{}, std::move(u.axes), std::move(out));
}

template <Scalar T>
BernsteinPoly<T> BernsteinPoly<T>::derivative(int var) const {
  namespace bd = bernstein_detail;
  const int k = axis_of(var);
  if (k < 0 || axes_[static_cast<std::size_t>(k)].degree == 0) return constant(from_rational<T>(Rational(0)));
  const auto ku = static_cast<std::size_t>(k);
  const BernsteinAxis& ax = axes_[ku];
  // d/dx sum c_i B^d_i(t) = d / w * sum (c_{i+1} - c_i) B^{d-1}_i(t).
  const T factor = from_rational<T>(Rational(ax.degree) / (ax.hi - ax.lo));
  const std::size_t outer = bd::outer_of(axes_, ku), inner = bd::inner_of(axes_, ku);
  const std::size_t n = static_cast<std::size_t>(ax.degree) + 1;
  std::vector<T> out(outer * (n - 1) * inner);
  for (std::size_t o = 0; o < outer; ++o) {
    const T* src = coeffs_.data() + o * n * inner;
    T* dst = out.data() + o * (n - 1) * inner;
    for (std::size_t i = 0; i + 1 < n; ++i) {
      for (std::size_t e = 0; e < inner; ++e) {
        T& v = dst[i * inner + e];
        v = src[(i + 1) * inner + e];
        v -= src[i * inner + e];
        v *= factor;
      }
    }
  }
  std::vector<BernsteinAxis> axes = axes_;
  axes[ku].degree -= 1;
  return BernsteinPoly(Trusted{}, std::move(axes), std::move(out));
}

// ------------------------------------------------------------------------------------------
// Evaluation

template <Scalar T>
T BernsteinPoly<T>::evaluate(const std::vector<T>& x) const {
  std::vector<T>& t = bernstein_detail::scratch<T>(1);
  t.resize(axes_.size());
  for (std::size_t k = 0; k < axes_.size(); ++k) {
    const auto& ax = axes_[k];
    if (ax.var < 0 || static_cast<std::size_t>(ax.var) >= x.size())
      bernstein_detail::fail("evaluate: no value for unknown " + std::to_string(ax.var));
    // Exact nonzero width: the division never meets 0 (for rational data).
    t[k] = x[static_cast<std::size_t>(ax.var)];
    t[k] -= from_rational<T>(ax.lo);
    t[k] /= from_rational<T>(ax.hi - ax.lo);
  }
  return evaluate_local(t);
}

template <Scalar T>
T BernsteinPoly<T>::evaluate_local(const std::vector<T>& t) const {
  namespace bd = bernstein_detail;
  if (t.size() != axes_.size()) bd::fail("evaluate_local: one parameter per axis expected");
  if (axes_.empty()) return coeffs_[0];
  // Reduce the last (contiguous) axis first: fibre f occupies [f n, (f + 1) n) and its value is
  // stored at f <= f n, so the buffer shrinks in place.
  std::vector<T>& c = bd::scratch<T>(0);
  c.resize(coeffs_.size());
  std::copy(coeffs_.begin(), coeffs_.end(), c.begin());
  std::size_t count = coeffs_.size();
  for (std::size_t k = axes_.size(); k-- > 0;) {
    const std::size_t n = static_cast<std::size_t>(axes_[k].degree) + 1;
    const std::size_t fibres = count / n;
    if (n > 1) {
      bd::LerpT<T> lerp(t[k]);
      for (std::size_t f = 0; f < fibres; ++f) {
        T* p = c.data() + f * n;
        for (std::size_t r = 1; r < n; ++r)
          for (std::size_t j = 0; j + r < n; ++j) lerp(p[j], p[j + 1]);
        if (f != 0) c[f] = p[0];
      }
    }
    count = fibres;
  }
  return c[0];
}

// ------------------------------------------------------------------------------------------
// Restriction and subdivision

template <Scalar T>
BernsteinPoly<T> BernsteinPoly<T>::restrict_to(int var, const Rational& lo, const Rational& hi) const {
  namespace bd = bernstein_detail;
  if (!(lo < hi)) bd::fail("restrict_to: empty interval [" + lo.str() + ", " + hi.str() + "]");
  const int k = axis_of(var);
  if (k < 0) return *this;
  const auto ku = static_cast<std::size_t>(k);
  const BernsteinAxis& ax = axes_[ku];
  std::vector<BernsteinAxis> axes = axes_;
  axes[ku].lo = lo;
  axes[ku].hi = hi;
  if (ax.degree == 0 || (lo == ax.lo && hi == ax.hi)) return BernsteinPoly(Trusted{}, std::move(axes), coeffs_);
  if constexpr (!std::same_as<T, Rational>) {
    // A sub-interval of the domain: two de Casteljau steps in T (the solver's hot path). The
    // exact change-of-basis matrix below is kept for extrapolation and for the exact kernel.
    if (ax.lo <= lo && hi <= ax.hi) {
      BernsteinPoly left, right;
      const BernsteinPoly* cur = this;
      BernsteinPoly tail;
      if (ax.lo < lo) {
        subdivide_local(k, (lo - ax.lo) / (ax.hi - ax.lo), left, right);
        tail = std::move(right);
        cur = &tail;
      }
      if (hi < ax.hi) {
        const BernsteinAxis& cx = cur->axes_[ku];
        cur->subdivide_local(k, (hi - cx.lo) / (cx.hi - cx.lo), left, right);
        return left;
      }
      return *cur;
    }
  }
  const Rational w = ax.hi - ax.lo;
  auto m = bd::to_map<T>(bd::restriction_matrix(ax.degree, (lo - ax.lo) / w, (hi - ax.lo) / w));
  std::vector<T> c = bd::apply_along_axis(coeffs_, bd::outer_of(axes_, ku), bd::inner_of(axes_, ku), m);
  return BernsteinPoly(Trusted{}, std::move(axes), std::move(c));
}

template <Scalar T>
BernsteinPoly<T> BernsteinPoly<T>::restrict_to_box(const std::vector<std::pair<Rational, Rational>>& box) const {
  namespace bd = bernstein_detail;
  if constexpr (std::same_as<T, Rational>) {
    std::vector<BernsteinAxis> axes = axes_;
    std::vector<bd::RMatrix> maps(axes_.size());
    bool any = false;
    for (std::size_t k = 0; k < axes_.size(); ++k) {
      const BernsteinAxis& ax = axes_[k];
      const auto& [lo, hi] = box[static_cast<std::size_t>(ax.var)];
      if (!(lo < hi)) bd::fail("restrict_to: empty interval [" + lo.str() + ", " + hi.str() + "]");
      axes[k].lo = lo;
      axes[k].hi = hi;
      if (ax.degree == 0 || (lo == ax.lo && hi == ax.hi)) continue;
      const Rational w = ax.hi - ax.lo;
      maps[k] = bd::restriction_matrix(ax.degree, (lo - ax.lo) / w, (hi - ax.lo) / w);
      any = true;
    }
    if (!any) return BernsteinPoly(Trusted{}, std::move(axes), coeffs_);
    return BernsteinPoly(Trusted{}, std::move(axes), bd::apply_exact_maps(axes_, coeffs_, maps));
  } else {
    BernsteinPoly q = *this;
    for (const auto& a : axes_) q = q.restrict_to(a.var, box[static_cast<std::size_t>(a.var)].first, box[static_cast<std::size_t>(a.var)].second);
    return q;
  }
}

template <Scalar T>
std::pair<BernsteinPoly<T>, BernsteinPoly<T>> BernsteinPoly<T>::subdivide(int var, const Rational& at) const {
  const int k = axis_of(var);
  if (k < 0) return {*this, *this};
  const BernsteinAxis& ax = axes_[static_cast<std::size_t>(k)];
  if (!(ax.lo < at && at < ax.hi))
    bernstein_detail::fail("subdivide: " + at.str() + " not inside [" + ax.lo.str() + ", " + ax.hi.str() + "]");
  return subdivide_local(k, (at - ax.lo) / (ax.hi - ax.lo));
}

template <Scalar T>
std::pair<BernsteinPoly<T>, BernsteinPoly<T>> BernsteinPoly<T>::subdivide_local(int axis, const Rational& tau) const {
  std::pair<BernsteinPoly, BernsteinPoly> r;
  subdivide_local(axis, tau, r.first, r.second);
  return r;
}

template <Scalar T>
void BernsteinPoly<T>::subdivide_local(int axis, const Rational& tau, BernsteinPoly& left, BernsteinPoly& right) const {
  namespace bd = bernstein_detail;
  if (axis < 0 || static_cast<std::size_t>(axis) >= axes_.size()) bd::fail("subdivide_local: no axis " + std::to_string(axis));
  if (tau.sign() <= 0 || mpq_cmp_ui(tau.get_mpq_t(), 1, 1) >= 0)
    bd::fail("subdivide_local: tau = " + tau.str() + " not in (0, 1)");
  if (&left == this || &right == this || &left == &right) bd::fail("subdivide_local: outputs alias");
  const auto ku = static_cast<std::size_t>(axis);
  const BernsteinAxis& ax = axes_[ku];
  // Assignments into same-sized targets reuse their storage (GMP limbs included).
  left.axes_ = axes_;
  right.axes_ = axes_;
  Rational& at = left.axes_[ku].hi;  // lo + tau (hi - lo), exact, in place
  at -= ax.lo;
  at *= tau;
  at += ax.lo;
  right.axes_[ku].lo = at;
  // Copies reuse the targets' elements (no MPFR reallocation at equal precision).
  right.coeffs_.resize(coeffs_.size());
  std::copy(coeffs_.begin(), coeffs_.end(), right.coeffs_.begin());
  const std::size_t n = static_cast<std::size_t>(ax.degree) + 1;
  if (n == 1) {
    left.coeffs_.resize(coeffs_.size());
    std::copy(coeffs_.begin(), coeffs_.end(), left.coeffs_.begin());
    return;
  }
  left.coeffs_.resize(coeffs_.size());
  const std::size_t outer = bd::outer_of(axes_, ku), inner = bd::inner_of(axes_, ku);
  bd::Lerp<T> lerp(tau);
  // Rows of length `inner` per block. After level r, row j (j <= d - r) holds P^r_j; row j is last
  // updated at level d - j, so `right` ends as the right piece (P^{d-j}_j), and the left piece is
  // row 0 after each level (P^r_0).
  for (std::size_t o = 0; o < outer; ++o) {
    T* R = right.coeffs_.data() + o * n * inner;
    T* L = left.coeffs_.data() + o * n * inner;
    std::copy(R, R + inner, L);
    for (std::size_t r = 1; r < n; ++r) {
      for (std::size_t j = 0; j + r < n; ++j) {
        T* row = R + j * inner;
        const T* next = row + inner;
        for (std::size_t e = 0; e < inner; ++e) lerp(row[e], next[e]);
      }
      std::copy(R, R + inner, L + r * inner);
    }
  }
}

template <Scalar T>
BernsteinPoly<T> BernsteinPoly<T>::elevate(int var, int new_degree) const {
  const int k = axis_of(var);
  if (k < 0) bernstein_detail::fail("elevate: no axis for unknown " + std::to_string(var) + " (give its domain)");
  const auto& ax = axes_[static_cast<std::size_t>(k)];
  return elevate(var, new_degree, ax.lo, ax.hi);
}

template <Scalar T>
BernsteinPoly<T> BernsteinPoly<T>::elevate(int var, int new_degree, const Rational& lo, const Rational& hi) const {
  namespace bd = bernstein_detail;
  if (!(lo < hi)) bd::fail("elevate: empty domain [" + lo.str() + ", " + hi.str() + "]");
  const int k = axis_of(var);
  if (k < 0) {
    if (new_degree < 0) bd::fail("elevate: negative degree");
    // Constant along the new axis: every coefficient repeated new_degree + 1 times.
    std::vector<BernsteinAxis> axes = axes_;
    auto it = std::lower_bound(axes.begin(), axes.end(), var, [](const BernsteinAxis& a, int v) { return a.var < v; });
    const auto pos = static_cast<std::size_t>(it - axes.begin());
    axes.insert(it, BernsteinAxis{var, new_degree, lo, hi});
    std::vector<std::size_t> strides = bd::strides_of(axes_);
    strides.insert(strides.begin() + static_cast<std::ptrdiff_t>(pos), 0);
    std::vector<T> c(bd::count_of(axes));
    bd::for_each_index(bd::dims_of(axes), strides, [&](std::size_t flat, std::size_t off) { c[flat] = coeffs_[off]; });
    return BernsteinPoly(Trusted{}, std::move(axes), std::move(c));
  }
  const auto ku = static_cast<std::size_t>(k);
  const BernsteinAxis& ax = axes_[ku];
  if (ax.lo != lo || ax.hi != hi) bd::fail("elevate: domain differs from the axis' domain");
  if (new_degree < ax.degree) bd::fail("elevate: degree " + std::to_string(new_degree) + " below " + std::to_string(ax.degree));
  if (new_degree == ax.degree) return *this;
  const auto m = bd::elevation_map<T>(ax.degree, new_degree - ax.degree);
  std::vector<T> c = bd::apply_along_axis(coeffs_, bd::outer_of(axes_, ku), bd::inner_of(axes_, ku), m);
  std::vector<BernsteinAxis> axes = axes_;
  axes[ku].degree = new_degree;
  return BernsteinPoly(Trusted{}, std::move(axes), std::move(c));
}

// ------------------------------------------------------------------------------------------
// Affine substitution

template <Scalar T>
BernsteinPoly<T> BernsteinPoly<T>::compose_affine(const std::vector<int>& new_vars,
                                                  const std::vector<std::pair<Rational, Rational>>& new_domains,
                                                  const std::vector<std::vector<Rational>>& A,
                                                  const std::vector<Rational>& b) const {
  namespace bd = bernstein_detail;
  const std::size_t m = new_vars.size();
  if (new_domains.size() != m) bd::fail("compose_affine: one domain per new unknown expected");
  if (A.size() != axes_.size() || b.size() != axes_.size()) bd::fail("compose_affine: one row of A and b per axis expected");
  for (const auto& row : A)
    if (row.size() != m) bd::fail("compose_affine: rows of A need one entry per new unknown");
  for (std::size_t j = 0; j < m; ++j) {
    if (!(new_domains[j].first < new_domains[j].second)) bd::fail("compose_affine: empty domain");
    for (std::size_t i = 0; i < j; ++i)
      if (new_vars[i] == new_vars[j]) bd::fail("compose_affine: unknown " + std::to_string(new_vars[j]) + " twice");
  }
  if (axes_.empty()) return *this;
  // t_i = (x_i - lo_i) / w_i = alpha_i + sum_j beta_ij s_j with y_j = c_j + v_j s_j, s_j in [0, 1].
  // An affine function is multilinear, so its degree-1 Bernstein coefficients are its values at
  // the corners of the new box.
  auto affine_poly = [&](std::size_t i, bool complement) {
    const auto& ax = axes_[i];
    const Rational w = ax.hi - ax.lo;
    Rational alpha = (b[i] - ax.lo) / w;
    std::vector<Rational> beta;
    std::vector<BernsteinAxis> axes;
    for (std::size_t j = 0; j < m; ++j) {
      if (A[i][j].is_zero()) continue;
      alpha += A[i][j] * new_domains[j].first / w;
      beta.push_back(A[i][j] * (new_domains[j].second - new_domains[j].first) / w);
      axes.push_back(BernsteinAxis{new_vars[j], 1, new_domains[j].first, new_domains[j].second});
    }
    std::vector<T> c;
    const std::size_t corners = std::size_t{1} << beta.size();
    for (std::size_t bits = 0; bits < corners; ++bits) {
      Rational v = alpha;
      for (std::size_t j = 0; j < beta.size(); ++j)
        if (bits & (std::size_t{1} << (beta.size() - 1 - j))) v += beta[j];  // first axis = highest bit (row-major)
      c.push_back(from_rational<T>(complement ? Rational(1) - v : v));
    }
    return BernsteinPoly(std::move(axes), std::move(c));
  };
  // basis[i][k] = B^{d_i}_k(t_i(s)) = C(d_i, k) t_i^k (1 - t_i)^(d_i - k).
  std::vector<std::vector<BernsteinPoly>> basis(axes_.size());
  for (std::size_t i = 0; i < axes_.size(); ++i) {
    const int d = axes_[i].degree;
    const BernsteinPoly t = affine_poly(i, false), u = affine_poly(i, true);
    std::vector<BernsteinPoly> tp{constant(from_rational<T>(Rational(1)))}, up{tp[0]};
    for (int k = 1; k <= d; ++k) {
      tp.push_back(tp.back() * t);
      up.push_back(up.back() * u);
    }
    for (int k = 0; k <= d; ++k)
      basis[i].push_back((tp[static_cast<std::size_t>(k)] * up[static_cast<std::size_t>(d - k)]).scale(from_rational<T>(bd::binom(d, k))));
  }
  // Contract the coefficient tensor axis by axis from the last: level[f] is the polynomial of the
  // prefix f of the multi-index.
  std::vector<BernsteinPoly> level;
  {
    const std::size_t n = basis.back().size();
    const std::size_t fibres = coeffs_.size() / n;
    level.reserve(fibres);
    for (std::size_t f = 0; f < fibres; ++f) {
      BernsteinPoly acc = basis.back()[0].scale(coeffs_[f * n]);
      for (std::size_t k = 1; k < n; ++k) acc = acc + basis.back()[k].scale(coeffs_[f * n + k]);
      level.push_back(std::move(acc));
    }
  }
  for (std::size_t i = axes_.size() - 1; i-- > 0;) {
    const std::size_t n = basis[i].size();
    std::vector<BernsteinPoly> next;
    next.reserve(level.size() / n);
    for (std::size_t f = 0; f < level.size() / n; ++f) {
      BernsteinPoly acc = level[f * n] * basis[i][0];
      for (std::size_t k = 1; k < n; ++k) acc = acc + level[f * n + k] * basis[i][k];
      next.push_back(std::move(acc));
    }
    level = std::move(next);
  }
  return level[0];
}

// ------------------------------------------------------------------------------------------
// Division by (x_var - c)

template <Scalar T>
BernsteinPoly<T> BernsteinPoly<T>::divide_by_variable(int var, const Rational& c) const {
  namespace bd = bernstein_detail;
  // A remainder is an error when it certainly is not 0 (exact: is not 0; float: is large).
  double scale = 0.0;
  if constexpr (std::same_as<T, double>) {
    for (double v : coeffs_) scale = std::max(scale, std::fabs(v));
  }
  auto check_remainder = [&](const T& r, double row_norm) {
    bool bad = false;
    if constexpr (std::same_as<T, double>) {
      bad = !(std::fabs(r) <= 1e-9 * scale * row_norm);
    } else {
      const Sign3 s = sign_of(r);
      bad = s == Sign3::Positive || s == Sign3::Negative;
    }
    if (bad)
      bd::fail("divide_by_variable: not divisible by (x" + std::to_string(var) + " - " + c.str() +
               "), remainder " + ScalarTraits<T>::str(r));
  };
  const int k = axis_of(var);
  if (k < 0 || axes_[static_cast<std::size_t>(k)].degree == 0) {
    for (const T& v : coeffs_) check_remainder(v, 1.0);
    return constant(from_rational<T>(Rational(0)));
  }
  const auto ku = static_cast<std::size_t>(k);
  const BernsteinAxis& ax = axes_[ku];
  const bd::DivisionMaps maps = bd::division_maps(ax.degree, ax.lo, ax.hi, c);
  const std::size_t outer = bd::outer_of(axes_, ku), inner = bd::inner_of(axes_, ku);
  // Remainder of every fibre.
  const bd::LinearMap<T> rem = bd::to_map<T>(bd::RMatrix{maps.remainder});
  double row_norm = 0.0;
  for (const Rational& v : maps.remainder) row_norm += std::fabs(v.to_double());
  const std::vector<T> remainders = bd::apply_along_axis(coeffs_, outer, inner, rem);
  for (const T& r : remainders) check_remainder(r, row_norm);
  std::vector<T> q = bd::apply_along_axis(coeffs_, outer, inner, bd::to_map<T>(maps.quotient));
  std::vector<BernsteinAxis> axes = axes_;
  axes[ku].degree -= 1;
  return BernsteinPoly(Trusted{}, std::move(axes), std::move(q));
}

// ------------------------------------------------------------------------------------------
// Enclosures

template <Scalar T>
Range<T> BernsteinPoly<T>::range() const {
  if constexpr (IntervalScalar<T>) {
    for (const T& v : coeffs_)
      if (!ScalarTraits<T>::is_valid(v)) return Range<T>{T::invalid(), T::invalid()};
    T lo = coeffs_[0], hi = coeffs_[0];
    for (std::size_t i = 1; i < coeffs_.size(); ++i) {
      lo = bernstein_detail::interval_min(lo, coeffs_[i]);
      hi = bernstein_detail::interval_max(hi, coeffs_[i]);
    }
    return Range<T>{std::move(lo), std::move(hi)};
  } else if constexpr (std::same_as<T, double>) {
    double lo = coeffs_[0], hi = coeffs_[0];
    for (double v : coeffs_) {
      if (std::isnan(v)) return Range<T>{v, v};
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    return Range<T>{lo, hi};
  } else {
    const T* lo = &coeffs_[0];
    const T* hi = &coeffs_[0];
    for (const T& v : coeffs_) {
      if (certainly(less(v, *lo))) lo = &v;
      if (certainly(less(*hi, v))) hi = &v;
    }
    return Range<T>{*lo, *hi};
  }
}

template <Scalar T>
Sign3 BernsteinPoly<T>::sign() const {
  bool pos = true, neg = true, zero = true;
  for (const T& v : coeffs_) {
    const Sign3 s = sign_of(v);
    pos = pos && s == Sign3::Positive;
    neg = neg && s == Sign3::Negative;
    zero = zero && s == Sign3::Zero;
    if (!pos && !neg && !zero) return Sign3::Unknown;
  }
  return pos ? Sign3::Positive : (neg ? Sign3::Negative : (zero ? Sign3::Zero : Sign3::Unknown));
}

template <Scalar T>
BernsteinPoly<T> BernsteinPoly<T>::without_constant_axes() const {
  std::vector<BernsteinAxis> axes;
  for (const auto& ax : axes_)
    if (ax.degree > 0) axes.push_back(ax);
  return BernsteinPoly(Trusted{}, std::move(axes), coeffs_);
}

}  // namespace kc
