#include "kcontact/bezier/nurbs_curve.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <system_error>
#include <utility>

#include "kcontact/kernel/error.hpp"

namespace kc {

namespace {

using H3 = std::array<Rational, 3>;
using D3 = std::array<double, 3>;

// ---------------------------------------------------------------------------------------------
// Formatting for messages: exact where that stays short, else the nearest double.

std::string fmt_double(double d) {
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof buf, d);
  if (res.ec != std::errc()) return "?";
  return std::string(buf, res.ptr);
}

std::string fmt_num(const Rational& q) {
  double d = q.to_double();
  if (std::isfinite(d) && Rational(d) == q) return fmt_double(d);
  std::string s = q.str();
  if (s.size() <= 30) return s;
  return "~" + fmt_double(d);
}

}  // namespace

std::string format_rational(const Rational& q) { return fmt_num(q); }

namespace {

std::string fmt_point(const RPoint& p) {
  // Built with append (GCC 12 reports a false -Wrestrict on "(" + std::string).
  std::string s("(");
  s.append(fmt_num(p[0])).append(", ").append(fmt_num(p[1])).append(")");
  return s;
}

// ---------------------------------------------------------------------------------------------
// Knot helpers.

int multiplicity(const std::vector<Rational>& k, const Rational& v) {
  auto [b, e] = std::equal_range(k.begin(), k.end(), v);
  return static_cast<int>(e - b);
}

// The span j, p <= j < n, with k_j <= u < k_{j+1}; u >= k_n gives the last non-empty span, u < k_p
// the first. Precondition: k_p < k_n.
int find_span_exact(const std::vector<Rational>& k, int p, int n, const Rational& u) {
  if (u >= k[n]) {
    int j = n - 1;
    while (k[j] == k[j + 1]) --j;
    return j;
  }
  if (u < k[p]) {
    int j = p;
    while (k[j] == k[j + 1]) ++j;
    return j;
  }
  auto it = std::upper_bound(k.begin() + p, k.begin() + n + 1, u);
  return static_cast<int>(it - k.begin()) - 1;
}

// The same in double, choosing a span that is non-empty in double too (so the de Boor
// denominators below are positive).
int find_span_double(const std::vector<Rational>& k, int p, int n, double u) {
  auto kd = [&](int i) { return k[static_cast<std::size_t>(i)].to_double(); };
  if (!(u < kd(n))) {
    int j = n - 1;
    while (j > p && !(kd(j) < kd(j + 1))) --j;
    return j;
  }
  if (u < kd(p)) {
    int j = p;
    while (j < n - 1 && !(kd(j) < kd(j + 1))) ++j;
    return j;
  }
  auto it = std::upper_bound(k.begin() + p, k.begin() + n + 1, u,
                             [](double a, const Rational& b) { return a < b.to_double(); });
  int j = static_cast<int>(it - k.begin()) - 1;
  return std::clamp(j, p, n - 1);
}

// de Boor's algorithm at u on span j of a degree-p B-spline with knots k, on the local homogeneous
// control points d = P_{j-p}..P_j (any number type). Level l replaces d[m] (r = j - p + m) by
// d[m-1] + alpha (d[m] - d[m-1]), alpha = (u - k_r) / (k_s - k_r), s = r + p + 1 - l; the
// denominator is >= k_{j+1} - k_j > 0 since r <= j < j + 1 <= s, and it is formed exactly before
// conversion, so an interval denominator never straddles 0.
template <class T>
std::array<T, 3> de_boor(int p, int j, std::vector<std::array<T, 3>> d, const T& u, const std::vector<Rational>& k) {
  for (int l = 1; l <= p; ++l) {
    for (int r = j; r >= j - p + l; --r) {
      const std::size_t m = static_cast<std::size_t>(r - (j - p));
      const Rational& kr = k[static_cast<std::size_t>(r)];
      const Rational& ks = k[static_cast<std::size_t>(r + p + 1 - l)];
      T alpha;
      if constexpr (std::same_as<T, Rational>) {
        alpha = (u - kr) / (ks - kr);
      } else {
        alpha = (u - from_rational<T>(kr)) / from_rational<T>(ks - kr);
      }
      for (int c = 0; c < 3; ++c) d[m][c] = d[m - 1][c] + alpha * (d[m][c] - d[m - 1][c]);
    }
  }
  return d[static_cast<std::size_t>(p)];
}

// Bezier points of the non-empty span [a, b] = [k_j, k_{j+1}] by local Boehm insertion: U holds the
// 2p knots k_{j-p+1}..k_{j+p} (U[p-1] = a, U[p] = b), D the p + 1 homogeneous points P_{j-p}..P_j.
// Inserting a into span j shifts the span to index j + 1: the new local data are
// D' = (Q_1..Q_p, D_p), U' = (U_1..U_{p-1}, a, U_p..U_{2p-1}); inserting b keeps the index:
// D' = (D_0, Q_1..Q_p), U' = (U_0..U_{p-1}, b, U_p..U_{2p-2}); in both
// Q_m = (1 - alpha) D_{m-1} + alpha D_m, alpha = (x - U_{m-1}) / (U_{m+p-1} - U_{m-1}), denominator
// >= b - a > 0. Done when U_0 = a and U_{2p-1} = b: then D are the Bezier points (the blossom
// values f(a^(p-i), b^i)). At most 2(p-1) insertions of <= p combinations each.
template <class T>
std::vector<std::array<T, 3>> local_bezier(int p, std::vector<T> U, std::vector<std::array<T, 3>> D) {
  const std::size_t P = static_cast<std::size_t>(p);
  const T a = U[P - 1], b = U[P];
  // D[m] <- D[m-1] + alpha (D[m] - D[m-1]) for the insertion of x (into `target`).
  auto combine = [&](const T& x, std::size_t m, std::array<T, 3>& target) {
    if (U[m - 1] == x) {
      target = D[m - 1];
      return;
    }
    const T alpha = (x - U[m - 1]) / (U[m + P - 1] - U[m - 1]);
    for (int c = 0; c < 3; ++c) target[c] = D[m - 1][c] + alpha * (D[m][c] - D[m - 1][c]);
  };
  // In place: ascending m for a (Q_m goes to D[m-1], which is read for the last time at step m),
  // descending m for b (Q_m goes to D[m]).
  while (!(U[0] == a)) {
    for (std::size_t m = 1; m <= P; ++m) combine(a, m, D[m - 1]);
    std::move(U.begin() + 1, U.begin() + static_cast<std::ptrdiff_t>(P), U.begin());
    U[P - 1] = a;
  }
  while (!(U[2 * P - 1] == b)) {
    for (std::size_t m = P; m >= 1; --m) combine(b, m, D[m]);
    std::move_backward(U.begin() + static_cast<std::ptrdiff_t>(P), U.end() - 1, U.end());
    U[P] = b;
  }
  return D;
}

RPoint project(const H3& h) { return {h[0] / h[2], h[1] / h[2]}; }

// Exact derivative C' at the start (at_end = false) or the end of a rational Bezier piece:
// C' = (A' - C w') / w with A' = p / (u1 - u0) (H_1 - H_0) (quotient rule on the homogeneous form).
RPoint piece_end_derivative(const RationalBezierPiece& piece, bool at_end) {
  const int p = piece.degree;
  const auto& h = piece.hpoints;
  const H3& e = at_end ? h[static_cast<std::size_t>(p)] : h[0];
  const H3& f = at_end ? h[static_cast<std::size_t>(p - 1)] : h[1];
  Rational scale = Rational(p) / (piece.u1 - piece.u0);
  H3 d;
  for (int c = 0; c < 3; ++c) d[c] = (at_end ? e[c] - f[c] : f[c] - e[c]) * scale;
  RPoint pt = project(e);
  return {(d[0] - pt[0] * d[2]) / e[2], (d[1] - pt[1] * d[2]) / e[2]};
}

Rational max_abs(const RPoint& a) { return std::max(abs(a[0]), abs(a[1])); }
RPoint diff(const RPoint& a, const RPoint& b) { return {a[0] - b[0], a[1] - b[1]}; }
bool is_zero(const RPoint& a) { return a[0].is_zero() && a[1].is_zero(); }

// Equal, or within rel_tol * scale (max-norm). See the file comment of nurbs_curve.hpp.
bool nearly_equal(const RPoint& a, const RPoint& b, double scale) {
  if (a == b) return true;
  return max_abs(diff(a, b)).to_double() <= kContinuityRelTol * scale;
}

std::vector<H3> homogeneous(const std::vector<RPoint>& pts, const std::vector<Rational>& w) {
  std::vector<H3> h(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) h[i] = {pts[i][0] * w[i], pts[i][1] * w[i], w[i]};
  return h;
}

void from_homogeneous(const std::vector<H3>& h, std::vector<RPoint>& pts, std::vector<Rational>& w) {
  pts.resize(h.size());
  w.resize(h.size());
  for (std::size_t i = 0; i < h.size(); ++i) {
    pts[i] = project(h[i]);
    w[i] = h[i][2];
  }
}

// Gauss-Legendre rule of order 16 on [-1, 1] (Newton on P_16 from Chebyshev-like guesses).
struct GaussLegendre {
  static constexpr int n = 16;
  std::array<double, n> x{}, w{};
  GaussLegendre() {
    const double pi = std::numbers::pi;
    for (int i = 0; i < n; ++i) {
      double z = std::cos(pi * (i + 0.75) / (n + 0.5));
      double dp = 1;
      for (int it = 0; it < 100; ++it) {
        double p0 = 1, p1 = z;
        for (int k = 2; k <= n; ++k) {
          double p2 = ((2 * k - 1) * z * p1 - (k - 1) * p0) / k;
          p0 = p1;
          p1 = p2;
        }
        dp = n * (z * p1 - p0) / (z * z - 1);
        double dz = p1 / dp;
        z -= dz;
        if (std::abs(dz) < 1e-17) break;
      }
      x[static_cast<std::size_t>(i)] = z;
      w[static_cast<std::size_t>(i)] = 2 / ((1 - z * z) * dp * dp);
    }
  }
  template <class F>
  double integrate(const F& f, double a, double b) const {
    double half = 0.5 * (b - a), mid = 0.5 * (a + b), s = 0;
    for (int i = 0; i < n; ++i) s += w[static_cast<std::size_t>(i)] * f(mid + half * x[static_cast<std::size_t>(i)]);
    return s * half;
  }
};

const GaussLegendre& gauss_legendre() {
  static const GaussLegendre g;
  return g;
}

// Adaptive Gauss-Legendre: accept the two halves when they agree with the whole to tol. The
// tolerance is halved per level but never below `floor` (the rounding noise of the sums), so
// noise alone cannot drive the refinement to the depth limit.
template <class F>
double adaptive_integral(const F& f, double a, double b, double whole, double tol, double floor, int depth) {
  const auto& g = gauss_legendre();
  double m = 0.5 * (a + b);
  double left = g.integrate(f, a, m), right = g.integrate(f, m, b);
  if (depth <= 0 || std::abs(left + right - whole) <= std::max(tol, floor)) return left + right;
  return adaptive_integral(f, a, m, left, 0.5 * tol, floor, depth - 1) +
         adaptive_integral(f, m, b, right, 0.5 * tol, floor, depth - 1);
}

// Value and first derivative (in the local parameter) of a homogeneous Bezier curve in double;
// tmp is scratch space (reused to keep the quadrature free of allocations).
std::pair<D3, D3> bezier_value_and_derivative(const std::vector<D3>& b, double t, std::vector<D3>& tmp) {
  tmp = b;
  const int p = static_cast<int>(b.size()) - 1;
  for (int s = 1; s < p; ++s)
    for (int i = 0; i + s <= p; ++i)
      for (int c = 0; c < 3; ++c) tmp[static_cast<std::size_t>(i)][c] = (1 - t) * tmp[static_cast<std::size_t>(i)][c] + t * tmp[static_cast<std::size_t>(i) + 1][c];
  D3 v{}, d{};
  for (int c = 0; c < 3; ++c) {
    v[c] = (1 - t) * tmp[0][c] + t * tmp[1][c];
    d[c] = p * (tmp[1][c] - tmp[0][c]);
  }
  return {v, d};
}

// Green's theorem for a polynomial Bezier piece with control points P_i (any parameter interval):
// int (x y' - y x') = sum_{i<j} K_ij (P_i x P_j), K_ij = M_ij - M_ji, where
// M_ij = int_0^1 B^p_i (B^p_j)' = p int B^p_i (B^{p-1}_{j-1} - B^{p-1}_j) and
// int_0^1 B^p_i B^{p-1}_k = C(p,i) C(p-1,k) / (2p C(2p-1,i+k)). K depends on p only: cached.
const std::vector<Rational>& green_matrix(int p) {
  thread_local std::map<int, std::vector<Rational>> cache;
  auto it = cache.find(p);
  if (it != cache.end()) return it->second;
  const std::size_t P = static_cast<std::size_t>(p) + 1;
  auto integral = [p](int i, int k) {  // p * int B^p_i B^{p-1}_k, 0 outside the index range
    if (k < 0 || k > p - 1) return Rational(0);
    return binomial(p, i) * binomial(p - 1, k) / (Rational(2) * binomial(2 * p - 1, i + k));
  };
  std::vector<Rational> M(P * P);
  for (int i = 0; i <= p; ++i)
    for (int j = 0; j <= p; ++j) M[static_cast<std::size_t>(i) * P + static_cast<std::size_t>(j)] = integral(i, j - 1) - integral(i, j);
  std::vector<Rational> K(P * P);
  for (std::size_t i = 0; i < P; ++i)
    for (std::size_t j = 0; j < P; ++j) K[i * P + j] = M[i * P + j] - M[j * P + i];
  return cache.emplace(p, std::move(K)).first->second;
}

// 1/2 int (x y' - y x') over the piece, with coordinates taken relative to `origin`.
Rational polynomial_piece_area(const RationalBezierPiece& piece, const RPoint& origin) {
  const std::size_t P = piece.hpoints.size();
  const auto& K = green_matrix(piece.degree);
  std::vector<RPoint> pts;
  pts.reserve(P);
  for (const auto& h : piece.hpoints) {
    RPoint q = project(h);
    pts.push_back({q[0] - origin[0], q[1] - origin[1]});
  }
  Rational sum(0);
  for (std::size_t i = 0; i < P; ++i)
    for (std::size_t j = i + 1; j < P; ++j) {
      const Rational cross = pts[i][0] * pts[j][1] - pts[i][1] * pts[j][0];
      if (!cross.is_zero()) sum += K[i * P + j] * cross;
    }
  return sum / Rational(2);
}

bool curve_is_closed_in_position(const std::vector<RationalBezierPiece>& pieces) {
  return project(pieces.front().hpoints.front()) == project(pieces.back().hpoints.back());
}

}  // namespace

// =============================================================================================
// RationalBezierPiece

bool RationalBezierPiece::is_polynomial() const {
  for (const auto& h : hpoints)
    if (h[2] != hpoints.front()[2]) return false;
  return true;
}

template <Scalar T>
std::array<BernsteinPoly<T>, 3> RationalBezierPiece::to_bernstein(int var) const {
  std::array<BernsteinPoly<T>, 3> out;
  for (int c = 0; c < 3; ++c) {
    std::vector<T> coeffs;
    coeffs.reserve(hpoints.size());
    for (const auto& h : hpoints) coeffs.push_back(from_rational<T>(h[static_cast<std::size_t>(c)]));
    out[static_cast<std::size_t>(c)] = BernsteinPoly<T>({BernsteinAxis{var, degree, u0, u1}}, std::move(coeffs));
  }
  return out;
}

// =============================================================================================
// NurbsCurve: data

NurbsCurve::NurbsCurve(int degree, std::vector<Rational> knots, std::vector<RPoint> points,
                       std::vector<Rational> weights, bool closed)
    : degree_(degree), knots_(std::move(knots)), points_(std::move(points)), weights_(std::move(weights)), closed_(closed) {
  if (weights_.empty()) weights_.assign(points_.size(), Rational(1));
}

bool NurbsCurve::is_rational() const {
  for (const auto& w : weights_)
    if (w != weights_.front()) return true;
  return false;
}

Rational NurbsCurve::domain_lo() const { return knots_.at(static_cast<std::size_t>(degree_)); }
Rational NurbsCurve::domain_hi() const { return knots_.at(points_.size()); }

std::vector<Rational> NurbsCurve::breakpoints() const {
  std::vector<Rational> out;
  const Rational lo = domain_lo(), hi = domain_hi();
  for (const auto& k : knots_)
    if (lo < k && k < hi && (out.empty() || out.back() != k)) out.push_back(k);
  return out;
}

bool NurbsCurve::is_clamped() const {
  const std::size_t p = static_cast<std::size_t>(degree_);
  const Rational lo = domain_lo(), hi = domain_hi();
  for (std::size_t i = 0; i <= p; ++i)
    if (knots_[i] != lo || knots_[knots_.size() - 1 - i] != hi) return false;
  return true;
}

std::array<double, 4> NurbsCurve::bounding_box() const {
  std::array<double, 4> b{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
                          -std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  for (const auto& p : points_) {
    b[0] = std::min(b[0], p[0].to_double_down());
    b[1] = std::min(b[1], p[1].to_double_down());
    b[2] = std::max(b[2], p[0].to_double_up());
    b[3] = std::max(b[3], p[1].to_double_up());
  }
  return b;
}

bool check_knot_vector(int p, std::size_t count, const std::vector<Rational>& knots, const std::string& name,
                       std::vector<CurveIssue>& issues) {
  auto add = [&](std::string path, std::string msg) { issues.push_back({std::move(path), std::move(msg)}); };
  auto at = [&](std::size_t i) { return name + "[" + std::to_string(i) + "]"; };
  const std::string P = std::to_string(p);
  const std::size_t expected = count + static_cast<std::size_t>(p) + 1;
  bool ok = true;
  if (knots.size() != expected) {
    add(name, "expected points + degree + 1 = " + std::to_string(count) + " + " + P + " + 1 = " +
                  std::to_string(expected) + " knots, got " + std::to_string(knots.size()));
    ok = false;
  }
  for (std::size_t i = 1; i < knots.size(); ++i) {
    if (knots[i] < knots[i - 1]) {
      add(at(i), "knots decrease: " + at(i) + " = " + fmt_num(knots[i]) + " < " + at(i - 1) + " = " + fmt_num(knots[i - 1]));
      ok = false;
    }
  }
  const Rational big(kMaxMagnitude);
  for (std::size_t i = 0; i < knots.size(); ++i)
    if (abs(knots[i]) > big)
      add(at(i), "knot " + fmt_num(knots[i]) + " exceeds 1e150 in magnitude (the constraint arithmetic would overflow)");
  if (!ok || count < static_cast<std::size_t>(p) + 1) return false;
  const Rational lo = knots[static_cast<std::size_t>(p)], hi = knots[count];
  if (!(lo < hi)) {
    add(name, "empty domain: " + at(static_cast<std::size_t>(p)) + " = " + at(count) + " = " + fmt_num(lo));
    return false;
  }
  for (std::size_t r = 0; r < knots.size();) {
    std::size_t e = r;
    while (e < knots.size() && knots[e] == knots[r]) ++e;
    const int m = static_cast<int>(e - r);
    const bool interior = lo < knots[r] && knots[r] < hi;
    if (interior && m > p) {
      add(at(r), "knot " + fmt_num(knots[r]) + " has multiplicity " + std::to_string(m) + " > degree " + P +
                     " inside the domain (the curve would be discontinuous there)");
      ok = false;
    } else if (!interior && m > p + 1) {
      add(at(r), "knot " + fmt_num(knots[r]) + " has multiplicity " + std::to_string(m) + " > degree + 1 = " +
                     std::to_string(p + 1) + " (a basis function would vanish identically)");
      ok = false;
    }
    r = e;
  }
  return ok;
}

// =============================================================================================
// Validation

std::vector<CurveIssue> NurbsCurve::validate(int min_degree) const {
  std::vector<CurveIssue> out;
  auto add = [&](std::string path, std::string msg) { out.push_back({std::move(path), std::move(msg)}); };
  const int p = degree_;
  const int n = static_cast<int>(points_.size());
  const std::string P = std::to_string(p);
  bool ok = true;  // the structure is sound enough to split into pieces

  const int need = std::max(min_degree, 1);
  if (p < need) add("degree", "degree " + P + " is below the minimum " + std::to_string(need));
  if (p < 1) ok = false;
  if (p >= 0 && n < p + 1) {
    add("points", "a curve of degree " + P + " needs at least " + std::to_string(p + 1) + " control points, got " +
                      std::to_string(n));
    ok = false;
  }
  const Rational big(kMaxMagnitude);
  auto too_big = [&](const Rational& v) { return abs(v) > big; };
  const std::string limit = "exceeds 1e150 in magnitude (the constraint arithmetic would overflow)";
  for (std::size_t i = 0; i < points_.size(); ++i)
    for (int c = 0; c < 2; ++c)
      if (too_big(points_[i][static_cast<std::size_t>(c)]))
        add("points[" + std::to_string(i) + "]", std::string(c == 0 ? "x" : "y") + " coordinate " +
                                                     fmt_num(points_[i][static_cast<std::size_t>(c)]) + " " + limit);
  if (weights_.size() != points_.size()) {
    add("weights", "expected one weight per control point (" + std::to_string(n) + "), got " +
                       std::to_string(weights_.size()));
    ok = false;
  } else {
    for (std::size_t i = 0; i < weights_.size(); ++i) {
      if (weights_[i].sign() <= 0) {
        add("weights[" + std::to_string(i) + "]", "weight must be positive, got " + fmt_num(weights_[i]));
        ok = false;
      } else if (too_big(weights_[i])) {
        add("weights[" + std::to_string(i) + "]", "weight " + fmt_num(weights_[i]) + " " + limit);
      }
    }
  }
  if (p >= 1) {
    if (!check_knot_vector(p, points_.size(), knots_, "knots", out)) ok = false;
  } else if (knots_.size() != static_cast<std::size_t>(std::max(0, n + p + 1))) {
    add("knots", "expected points + degree + 1 = " + std::to_string(n + p + 1) + " knots, got " +
                     std::to_string(knots_.size()));
  }
  if (!ok) return out;

  // C^1 at interior knots: multiplicity m < p gives C^(p-m) continuity of the homogeneous curve,
  // hence of the quotient (weights > 0); at m = p compare the exact one-sided derivatives.
  const auto pieces = bezier_pieces();
  const auto box = bounding_box();
  const double size = std::max(box[2] - box[0], box[3] - box[1]);
  auto derivative_scale = [](const RPoint& a, const RPoint& b) {
    return std::max(max_abs(a), max_abs(b)).to_double();
  };
  for (std::size_t i = 0; i + 1 < pieces.size(); ++i) {
    const Rational& v = pieces[i].u1;
    if (multiplicity(knots_, v) < p) continue;
    const auto first = std::lower_bound(knots_.begin(), knots_.end(), v) - knots_.begin();
    const std::string path = "knots[" + std::to_string(first) + "]";
    RPoint dl = piece_end_derivative(pieces[i], true), dr = piece_end_derivative(pieces[i + 1], false);
    if (dl == dr && is_zero(dl)) {
      add(path, "zero derivative at u = " + fmt_num(v) + ": the curve is not regular there (a cusp is possible)");
    } else if (!nearly_equal(dl, dr, derivative_scale(dl, dr))) {
      add(path, "kink at u = " + fmt_num(v) + ": the curve is not C^1 there (left derivative " + fmt_point(dl) +
                    ", right derivative " + fmt_point(dr) + ")");
    }
  }

  if (closed_) {
    const RPoint c0 = project(pieces.front().hpoints.front());
    const RPoint c1 = project(pieces.back().hpoints.back());
    const std::string lo = fmt_num(domain_lo()), hi = fmt_num(domain_hi());
    if (!nearly_equal(c0, c1, size)) {
      add("closed", "claimed closed, but the ends do not meet: C(" + lo + ") = " + fmt_point(c0) + ", C(" + hi +
                        ") = " + fmt_point(c1));
    } else {
      RPoint d0 = piece_end_derivative(pieces.front(), false), d1 = piece_end_derivative(pieces.back(), true);
      if (d0 == d1 && is_zero(d0)) {
        add("closed", "claimed closed, but the derivative at the seam is zero (the curve is not regular there)");
      } else if (!nearly_equal(d0, d1, derivative_scale(d0, d1))) {
        add("closed", "claimed closed, but the ends meet without C^1 continuity: C'(" + lo + ") = " + fmt_point(d0) +
                          ", C'(" + hi + ") = " + fmt_point(d1));
      }
    }
  }
  return out;
}

// =============================================================================================
// Evaluation

template <Scalar T>
std::array<T, 3> NurbsCurve::evaluate_homogeneous_as(const T& u) const {
  const int p = degree_;
  const int n = static_cast<int>(points_.size());
  std::vector<int> spans;
  if constexpr (std::same_as<T, Rational>) {
    spans.push_back(find_span_exact(knots_, p, n, u));
  } else if constexpr (std::same_as<T, double>) {
    spans.push_back(find_span_double(knots_, p, n, u));
  } else {
    if (!ScalarTraits<T>::is_valid(u) || !std::isfinite(lower_of(u)) || !std::isfinite(upper_of(u))) {
      return {T::invalid(), T::invalid(), T::invalid()};
    }
    // Every non-empty span that meets [lower, upper] (the end pieces also cover the outside).
    const Rational ulo(lower_of(u)), uhi(upper_of(u));
    for (int j = p; j < n; ++j) {
      const auto& a = knots_[static_cast<std::size_t>(j)];
      const auto& b = knots_[static_cast<std::size_t>(j) + 1];
      if (!(a < b)) continue;
      if (a <= uhi && ulo <= b) spans.push_back(j);
    }
    if (spans.empty()) spans.push_back(find_span_exact(knots_, p, n, ulo));
    if (ulo < domain_lo()) spans.push_back(find_span_exact(knots_, p, n, ulo));
    if (uhi > domain_hi()) spans.push_back(find_span_exact(knots_, p, n, uhi));
    std::sort(spans.begin(), spans.end());
    spans.erase(std::unique(spans.begin(), spans.end()), spans.end());
  }

  std::array<T, 3> result{};
  bool first = true;
  for (int j : spans) {
    std::vector<std::array<T, 3>> d(static_cast<std::size_t>(p) + 1);
    for (int m = 0; m <= p; ++m) {
      const std::size_t i = static_cast<std::size_t>(j - p + m);
      const Rational& w = weights_[i];
      d[static_cast<std::size_t>(m)] = {from_rational<T>(points_[i][0] * w), from_rational<T>(points_[i][1] * w),
                                        from_rational<T>(w)};
    }
    auto h = de_boor<T>(p, j, std::move(d), u, knots_);
    if (first) {
      result = h;
      first = false;
    } else {
      // Only interval parameters meet several spans (double and Rational take exactly one).
      if constexpr (IntervalScalar<T>) {
        for (int c = 0; c < 3; ++c) result[c] = hull(result[c], h[c]);
      }
    }
  }
  return result;
}

template <Scalar T>
std::array<T, 2> NurbsCurve::evaluate_as(const T& u) const {
  auto h = evaluate_homogeneous_as<T>(u);
  return {h[0] / h[2], h[1] / h[2]};
}

std::vector<Vec2> NurbsCurve::derivatives(double u, int order) const {
  const int p = degree_;
  const int n = static_cast<int>(points_.size());
  const int j = find_span_double(knots_, p, n, u);
  // Bezier form of span j in double (local knot insertion), then de Casteljau.
  std::vector<D3> local(static_cast<std::size_t>(p) + 1);
  for (int m = 0; m <= p; ++m) {
    const std::size_t i = static_cast<std::size_t>(j - p + m);
    const double w = weights_[i].to_double();
    local[static_cast<std::size_t>(m)] = {points_[i][0].to_double() * w, points_[i][1].to_double() * w, w};
  }
  std::vector<double> kd(static_cast<std::size_t>(2 * p));  // k_{j-p+1}..k_{j+p}
  for (int i = 0; i < 2 * p; ++i) kd[static_cast<std::size_t>(i)] = knots_[static_cast<std::size_t>(j - p + 1 + i)].to_double();
  const double a = kd[static_cast<std::size_t>(p - 1)], b = kd[static_cast<std::size_t>(p)], h = b - a;
  const std::vector<D3> bez = local_bezier<double>(p, std::move(kd), std::move(local));
  // Homogeneous derivatives: after p-k de Casteljau steps at tau, the k-th forward difference
  // times p!/(p-k)! / h^k is the k-th derivative in u; beyond the degree they vanish.
  const double tau = (u - a) / h;
  std::vector<D3> hd(static_cast<std::size_t>(order) + 1, D3{0, 0, 0});
  double factor = 1;
  for (int k = 0; k <= std::min(order, p); ++k) {
    std::vector<D3> t = bez;
    for (int s = 1; s <= p - k; ++s)
      for (int i = 0; i + s <= p; ++i)
        for (int c = 0; c < 3; ++c)
          t[static_cast<std::size_t>(i)][c] = (1 - tau) * t[static_cast<std::size_t>(i)][c] + tau * t[static_cast<std::size_t>(i) + 1][c];
    for (int s = 1; s <= k; ++s)
      for (int i = 0; i + s <= k; ++i)
        for (int c = 0; c < 3; ++c) t[static_cast<std::size_t>(i)][c] = t[static_cast<std::size_t>(i) + 1][c] - t[static_cast<std::size_t>(i)][c];
    for (int c = 0; c < 3; ++c) hd[static_cast<std::size_t>(k)][c] = t[0][c] * factor;
    factor *= (p - k) / h;
  }
  // Quotient rule: w C^(k) = A^(k) - sum_{i=1..k} C(k,i) w^(i) C^(k-i).
  std::vector<Vec2> out(static_cast<std::size_t>(order) + 1);
  const double w0 = hd[0][2];
  for (int k = 0; k <= order; ++k) {
    Vec2 v{hd[static_cast<std::size_t>(k)][0], hd[static_cast<std::size_t>(k)][1]};
    double binom = 1;
    for (int i = 1; i <= k; ++i) {
      binom = binom * (k - i + 1) / i;
      const double wi = hd[static_cast<std::size_t>(i)][2];
      v[0] -= binom * wi * out[static_cast<std::size_t>(k - i)][0];
      v[1] -= binom * wi * out[static_cast<std::size_t>(k - i)][1];
    }
    out[static_cast<std::size_t>(k)] = {v[0] / w0, v[1] / w0};
  }
  return out;
}

Vec2 NurbsCurve::evaluate(double u) const { return derivatives(u, 0)[0]; }

double NurbsCurve::curvature(double u) const {
  auto d = derivatives(u, 2);
  const double cross = d[1][0] * d[2][1] - d[1][1] * d[2][0];
  const double speed2 = d[1][0] * d[1][0] + d[1][1] * d[1][1];
  return cross / (speed2 * std::sqrt(speed2));
}

double NurbsCurve::curvature_derivative(double u) const {
  auto d = derivatives(u, 3);
  const double cross = d[1][0] * d[2][1] - d[1][1] * d[2][0];
  const double cross3 = d[1][0] * d[3][1] - d[1][1] * d[3][0];
  const double dot = d[1][0] * d[2][0] + d[1][1] * d[2][1];
  const double speed2 = d[1][0] * d[1][0] + d[1][1] * d[1][1];
  return (cross3 * speed2 - 3 * cross * dot) / (speed2 * speed2 * std::sqrt(speed2));
}

// =============================================================================================
// Bezier pieces and area

std::vector<RationalBezierPiece> NurbsCurve::bezier_pieces() const {
  const int p = degree_;
  const int n = static_cast<int>(points_.size());
  const auto hom = homogeneous(points_, weights_);
  std::vector<RationalBezierPiece> out;
  for (int j = p; j < n; ++j) {
    const Rational& a = knots_[static_cast<std::size_t>(j)];
    const Rational& b = knots_[static_cast<std::size_t>(j) + 1];
    if (!(a < b)) continue;
    RationalBezierPiece piece;
    piece.degree = p;
    piece.u0 = a;
    piece.u1 = b;
    std::vector<Rational> U(knots_.begin() + (j - p + 1), knots_.begin() + (j + p + 1));
    std::vector<H3> local(hom.begin() + (j - p), hom.begin() + j + 1);
    piece.hpoints = local_bezier<Rational>(p, std::move(U), std::move(local));
    out.push_back(std::move(piece));
  }
  return out;
}

std::optional<Rational> NurbsCurve::signed_area_exact() const {
  const auto pieces = bezier_pieces();
  Rational sum(0);
  const RPoint origin{Rational(0), Rational(0)};
  for (const auto& piece : pieces) {
    if (!piece.is_polynomial()) return std::nullopt;
    sum += polynomial_piece_area(piece, origin);
  }
  return sum;
}

double NurbsCurve::signed_area() const {
  const auto pieces = bezier_pieces();
  // For a curve closed in position the area is independent of the origin; taking the seam
  // point as origin keeps the integrand small (less cancellation) for curves far from 0.
  RPoint origin{Rational(0), Rational(0)};
  if (curve_is_closed_in_position(pieces)) origin = project(pieces.front().hpoints.front());
  Rational exact(0);
  double inexact = 0;
  for (const auto& piece : pieces) {
    if (piece.is_polynomial()) {
      exact += polynomial_piece_area(piece, origin);
      continue;
    }
    std::vector<D3> b;
    double size = 0;  // max |x - origin| over the control points: the integrand is O(size^2)
    for (const auto& h : piece.hpoints) {
      // Shift the homogeneous points: (w (x - ox), w (y - oy), w), exactly, then round.
      Rational X = h[0] - origin[0] * h[2], Y = h[1] - origin[1] * h[2];
      b.push_back({X.to_double(), Y.to_double(), h[2].to_double()});
      size = std::max({size, std::abs(b.back()[0] / b.back()[2]), std::abs(b.back()[1] / b.back()[2])});
    }
    // x y' - y x' = (X Y' - Y X') / W^2 for x = X / W, y = Y / W (the W' terms cancel).
    std::vector<D3> scratch;
    auto f = [&](double t) {
      auto [v, d] = bezier_value_and_derivative(b, t, scratch);
      return (v[0] * d[1] - v[1] * d[0]) / (v[2] * v[2]);
    };
    auto fabs_ = [&](double t) { return std::abs(f(t)); };
    const auto& g = gauss_legendre();
    const double scale = g.integrate(fabs_, 0.0, 1.0);
    const double whole = g.integrate(f, 0.0, 1.0);
    // Relative tolerance, with a floor far below double resolution of the piece's own size so
    // that a (numerically) vanishing integrand does not refine to the depth limit.
    inexact += 0.5 * adaptive_integral(f, 0.0, 1.0, whole, 1e-15 * scale, 4e-16 * scale + 1e-20 * size * size, 12);
  }
  return exact.to_double() + inexact;
}

// =============================================================================================
// Exact curve operations

NurbsCurve NurbsCurve::reversed() const {
  const Rational s = domain_lo() + domain_hi();
  std::vector<Rational> k(knots_.size());
  for (std::size_t i = 0; i < knots_.size(); ++i) k[i] = s - knots_[knots_.size() - 1 - i];
  std::vector<RPoint> pts(points_.rbegin(), points_.rend());
  std::vector<Rational> w(weights_.rbegin(), weights_.rend());
  return NurbsCurve(degree_, std::move(k), std::move(pts), std::move(w), closed_);
}

NurbsCurve NurbsCurve::insert_knot(const Rational& u, int times) const {
  const int p = degree_;
  const Rational lo = domain_lo(), hi = domain_hi();
  if (times < 0) throw DomainError("insert_knot: negative count");
  if (u < lo || u > hi) throw DomainError("insert_knot: u = " + fmt_num(u) + " is outside the domain");
  const bool interior = lo < u && u < hi;
  const int m = multiplicity(knots_, u);
  if (m + times > (interior ? p : p + 1))
    throw DomainError("insert_knot: knot " + fmt_num(u) + " would get multiplicity " + std::to_string(m + times));
  std::vector<Rational> k = knots_;
  std::vector<H3> h = homogeneous(points_, weights_);
  for (int t = 0; t < times; ++t) {
    const int n = static_cast<int>(h.size());
    const int j = find_span_exact(k, p, n, u);  // k_j <= u <= k_{j+1}, k_j < k_{j+1}
    std::vector<H3> q(static_cast<std::size_t>(n) + 1);
    for (int i = 0; i <= n; ++i) {
      const std::size_t ii = static_cast<std::size_t>(i);
      if (i <= j - p) {
        q[ii] = h[ii];
      } else if (i >= j + 1) {
        q[ii] = h[ii - 1];
      } else {
        // Boehm: Q_i = (1 - a) P_{i-1} + a P_i, a = (u - k_i) / (k_{i+p} - k_i), denominator > 0.
        const Rational a = (u - k[ii]) / (k[ii + static_cast<std::size_t>(p)] - k[ii]);
        const Rational b = Rational(1) - a;
        for (int c = 0; c < 3; ++c) q[ii][c] = b * h[ii - 1][c] + a * h[ii][c];
      }
    }
    k.insert(k.begin() + j + 1, u);
    h = std::move(q);
  }
  std::vector<RPoint> pts;
  std::vector<Rational> w;
  from_homogeneous(h, pts, w);
  return NurbsCurve(p, std::move(k), std::move(pts), std::move(w), closed_);
}

NurbsCurve NurbsCurve::elevate_degree(int new_degree) const {
  const int p = degree_, q = new_degree;
  if (q < p) throw DomainError("elevate_degree: new degree " + std::to_string(q) + " < degree " + std::to_string(p));
  const auto pieces = bezier_pieces();
  std::vector<Rational> k(static_cast<std::size_t>(q) + 1, pieces.front().u0);
  std::vector<H3> h;
  for (std::size_t s = 0; s < pieces.size(); ++s) {
    const auto& P = pieces[s].hpoints;
    // Q_k = sum_i C(p,i) C(q-p,k-i) / C(q,k) P_i (Bezier degree elevation, homogeneous).
    std::vector<H3> Q(static_cast<std::size_t>(q) + 1, H3{Rational(0), Rational(0), Rational(0)});
    for (int kk = 0; kk <= q; ++kk) {
      for (int i = std::max(0, kk - (q - p)); i <= std::min(p, kk); ++i) {
        const Rational c = binomial(p, i) * binomial(q - p, kk - i) / binomial(q, kk);
        for (int cc = 0; cc < 3; ++cc) Q[static_cast<std::size_t>(kk)][cc] += c * P[static_cast<std::size_t>(i)][cc];
      }
    }
    if (s == 0) {
      h.insert(h.end(), Q.begin(), Q.end());
    } else {
      if (h.back() != Q.front()) throw DomainError("elevate_degree: the curve is discontinuous at u = " + fmt_num(pieces[s].u0));
      h.insert(h.end(), Q.begin() + 1, Q.end());
      k.insert(k.end(), static_cast<std::size_t>(q), pieces[s].u0);
    }
  }
  k.insert(k.end(), static_cast<std::size_t>(q) + 1, pieces.back().u1);
  std::vector<RPoint> pts;
  std::vector<Rational> w;
  from_homogeneous(h, pts, w);
  return NurbsCurve(q, std::move(k), std::move(pts), std::move(w), closed_);
}

NurbsCurve NurbsCurve::reparametrized(const Rational& lo, const Rational& hi) const {
  if (!(lo < hi)) throw DomainError("reparametrized: empty domain [" + fmt_num(lo) + ", " + fmt_num(hi) + "]");
  const Rational a = domain_lo(), b = domain_hi();
  const Rational scale = (hi - lo) / (b - a);
  std::vector<Rational> k(knots_.size());
  for (std::size_t i = 0; i < knots_.size(); ++i) k[i] = lo + (knots_[i] - a) * scale;
  return NurbsCurve(degree_, std::move(k), points_, weights_, closed_);
}

namespace {

// Clamps the start of the knot vector: insert lo up to multiplicity p, then drop the leading
// control points whose basis functions vanish on the domain. With the run of lo at k_r..k_{r+s-1}
// (s >= p), the basis functions N_0..N_{d-1}, d = r + s - p - 1, have support left of lo, and
// N_d does not depend on k_d on the domain (its first Cox-de Boor term vanishes there), so k_d
// may be replaced by lo.
NurbsCurve clamp_start(const NurbsCurve& c) {
  const int p = c.degree();
  const Rational lo = c.domain_lo();
  if (c.knots().front() == lo) return c;
  const int s0 = multiplicity(c.knots(), lo);
  NurbsCurve d = s0 < p ? c.insert_knot(lo, p - s0) : c;
  const int s = std::max(s0, p);
  const int r = static_cast<int>(std::lower_bound(d.knots().begin(), d.knots().end(), lo) - d.knots().begin());
  const int drop = r + s - p - 1;
  std::vector<Rational> k(d.knots().begin() + drop, d.knots().end());
  k.front() = lo;
  std::vector<RPoint> pts(d.points().begin() + drop, d.points().end());
  std::vector<Rational> w(d.weights().begin() + drop, d.weights().end());
  return NurbsCurve(p, std::move(k), std::move(pts), std::move(w), c.closed());
}

}  // namespace

NurbsCurve NurbsCurve::clamped() const {
  if (is_clamped()) return *this;
  return clamp_start(clamp_start(*this).reversed()).reversed();
}

std::vector<std::string> make_compatible(NurbsCurve& a, NurbsCurve& b) {
  std::vector<std::string> notes;
  const Rational alo = a.domain_lo(), ahi = a.domain_hi();
  if (b.domain_lo() != alo || b.domain_hi() != ahi) {
    notes.push_back("curve 2 reparametrised from [" + fmt_num(b.domain_lo()) + ", " + fmt_num(b.domain_hi()) +
                    "] to [" + fmt_num(alo) + ", " + fmt_num(ahi) + "] (the domain of curve 1)");
    b = b.reparametrized(alo, ahi);
  }
  if (a.degree() != b.degree()) {
    NurbsCurve& low = a.degree() < b.degree() ? a : b;
    const int q = std::max(a.degree(), b.degree());
    notes.push_back(std::string(&low == &a ? "curve 1" : "curve 2") + " degree raised from " +
                    std::to_string(low.degree()) + " to " + std::to_string(q) + " (piecewise Bezier)");
    low = low.elevate_degree(q);
  }
  if (a.knots() == b.knots()) return notes;
  if (!a.is_clamped()) {
    notes.push_back("curve 1 knot vector clamped at its ends (knot insertion)");
    a = a.clamped();
  }
  if (!b.is_clamped()) {
    notes.push_back("curve 2 knot vector clamped at its ends (knot insertion)");
    b = b.clamped();
  }
  // Merge the interior knots: each curve gets every knot of the other, at the larger multiplicity.
  std::map<Rational, std::pair<int, int>> mult;
  for (const auto& k : a.breakpoints()) mult[k].first = multiplicity(a.knots(), k);
  for (const auto& k : b.breakpoints()) mult[k].second = multiplicity(b.knots(), k);
  std::string ins_a, ins_b;
  auto describe = [](std::string& s, const Rational& k, int times) {
    s += (s.empty() ? "" : ", ") + fmt_num(k) + (times > 1 ? " (x" + std::to_string(times) + ")" : "");
  };
  for (const auto& [k, m] : mult) {
    if (m.first < m.second) {
      a = a.insert_knot(k, m.second - m.first);
      describe(ins_a, k, m.second - m.first);
    } else if (m.second < m.first) {
      b = b.insert_knot(k, m.first - m.second);
      describe(ins_b, k, m.first - m.second);
    }
  }
  if (!ins_a.empty()) notes.push_back("curve 1: inserted knots " + ins_a);
  if (!ins_b.empty()) notes.push_back("curve 2: inserted knots " + ins_b);
  return notes;
}

// =============================================================================================
// Explicit instantiations

#define KC_NURBS_INSTANTIATE(T)                                                                 \
  template std::array<BernsteinPoly<T>, 3> RationalBezierPiece::to_bernstein<T>(int) const; \
  template std::array<T, 2> NurbsCurve::evaluate_as<T>(const T&) const;                    \
  template std::array<T, 3> NurbsCurve::evaluate_homogeneous_as<T>(const T&) const;

KC_NURBS_INSTANTIATE(double)
KC_NURBS_INSTANTIATE(Interval)
KC_NURBS_INSTANTIATE(MpfrInterval)
KC_NURBS_INSTANTIATE(Rational)

#undef KC_NURBS_INSTANTIATE

}  // namespace kc
