#pragma once
// Planted curve systems (n-1 equations in n unknowns, exact rational coefficients) with their
// known topology, for the curve solver's tests and benchmarks.
//
// Each fixture carries, independently of the solver:
// - the expected topology inside the box (components, closed loops, transversal domain-boundary
//   points, nodes and their branch count, tangencies with the domain boundary);
// - a parametrisation of every component in double (covering at least the part inside the box),
//   from which the reference length and a coverage test are computed;
// - residual functions that check a sample lies on the curve: the equations evaluated exactly
//   (Rational, at the double sample) or enclosed (Interval), relative to the largest Bernstein
//   coefficient of each equation.
//
// This header depends on kcontact and the standard library only (the benchmarks include it).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "kcontact/bezier/bernstein_poly.hpp"
#include "kcontact/kernel/rational.hpp"
#include "kcontact/kernel/scalar.hpp"
#include "kcontact/solver/poly_system.hpp"

namespace kc::test {

using RPoly = BernsteinPoly<Rational>;
using Box = std::vector<std::pair<Rational, Rational>>;
using Point = std::vector<double>;

/// One connected piece of a planted curve: t in [t0, t1] -> point in the unknowns' coordinates.
/// `closed`: point(t0) == point(t1) and the piece is a closed curve. An open piece extends
/// beyond the box at both ends (its part inside the box is found by clipping).
struct CurveBranch {
  std::function<Point(double)> point;
  double t0 = 0;
  double t1 = 1;
  bool closed = false;
  /// Open pieces only: every point of the (infinite) curve with |x_k| <= escape_radius in every
  /// coordinate k has a parameter in [t0, t1] (so clipping to any box inside that cube finds
  /// the whole part of the curve inside it). 0: unknown.
  double escape_radius = 0;
};

/// Known topology of the solution set inside the (closed) box.
struct CurveExpectation {
  int components = 0;           ///< connected components inside the box
  int loops = 0;                ///< components that are smooth closed curves inside the open box
  int boundary_points = 0;      ///< transversal crossings of the domain boundary
  int singular_points = 0;      ///< nodes (possible singular points)
  int singular_branches = 0;    ///< branches leaving the nodes, all nodes together
  int boundary_tangencies = 0;  ///< points where the curve touches the domain boundary tangentially
  /// The nodes and tangency points, in the unknowns' coordinates.
  std::vector<Point> special_points;
  /// Crossings of the domain boundary that fall on an edge or a corner of the box (a correct
  /// solver may prove them or report them unresolved).
  std::vector<Point> corner_points;
};

struct CurveFixture {
  std::string name;
  PolySystem<Rational> system;
  CurveExpectation expect;
  std::vector<CurveBranch> branches;
};

// ------------------------------------------------------------------------------------------
// Small helpers

inline RPoly cst(const Rational& c) { return RPoly::constant(c); }
inline RPoly var(const PolySystem<Rational>& s, int i) { return RPoly::variable(i, s.box[i].first, s.box[i].second); }
inline RPoly sq(const RPoly& p) { return p * p; }

inline PolySystem<Rational> empty_system(const Box& box, const std::string& prefix = "x") {
  PolySystem<Rational> s;
  s.box = box;
  for (std::size_t i = 0; i < box.size(); ++i) s.names.push_back(prefix + std::to_string(i));
  return s;
}

inline Box cube(int n, const Rational& lo, const Rational& hi) { return Box(static_cast<std::size_t>(n), {lo, hi}); }

inline std::vector<std::array<double, 2>> to_double_box(const Box& b) {
  std::vector<std::array<double, 2>> r;
  for (const auto& [lo, hi] : b) r.push_back({lo.to_double(), hi.to_double()});
  return r;
}

inline bool inside_box(const Point& p, const Box& b, double slack = 0) {
  for (std::size_t i = 0; i < b.size(); ++i) {
    const double lo = b[i].first.to_double(), hi = b[i].second.to_double(), w = hi - lo;
    if (p[i] < lo - slack * w || p[i] > hi + slack * w) return false;
  }
  return true;
}

/// Distance in the box's scaled coordinates (each unknown mapped to [0, 1]).
inline double scaled_distance(const Point& a, const Point& b, const Box& box) {
  double s = 0;
  for (std::size_t i = 0; i < box.size(); ++i) {
    const double w = (box[i].second - box[i].first).to_double();
    const double d = (a[i] - b[i]) / w;
    s += d * d;
  }
  return std::sqrt(s);
}

inline double euclid(const Point& a, const Point& b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(s);
}

// ------------------------------------------------------------------------------------------
// Residuals: does a sample lie on the curve?

inline double max_abs_coefficient_of(const RPoly& p) {
  Rational m(0);
  for (const auto& c : p.coefficients()) m = std::max(m, abs(c));
  return m.to_double();
}

/// max_i |f_i(x)| / max |Bernstein coefficient of f_i|, with f_i evaluated exactly at the double
/// point x (so the only error is the sample's). Exact but slow for large tensors.
inline double relative_residual_exact(const PolySystem<Rational>& sys, const Point& x) {
  std::vector<Rational> q;
  q.reserve(x.size());
  for (double v : x) q.push_back(Rational(v));
  double worst = 0;
  for (const auto& f : sys.equations) {
    const double scale = max_abs_coefficient_of(f);
    worst = std::max(worst, abs(f.evaluate(q)).to_double() / scale);
  }
  return worst;
}

/// The same with f_i enclosed in interval arithmetic (an upper bound of the exact value; its
/// overestimate is a few ulps of the coefficient scale, since the Bernstein basis sums to 1).
/// `scales[i]` = max |Bernstein coefficient of f_i|.
inline double relative_residual_interval(const PolySystem<Interval>& sys, const std::vector<double>& scales, const Point& x) {
  std::vector<Interval> q;
  q.reserve(x.size());
  for (double v : x) q.push_back(Interval(v));
  double worst = 0;
  for (std::size_t i = 0; i < sys.equations.size(); ++i) {
    const Interval v = sys.equations[i].evaluate(q);
    if (!v.is_valid()) return INFINITY;
    worst = std::max(worst, std::max(std::fabs(v.lower()), std::fabs(v.upper())) / scales[i]);
  }
  return worst;
}

/// Residual checker for one system: exact when the tensors are small, interval otherwise.
class ResidualChecker {
 public:
  explicit ResidualChecker(const PolySystem<Rational>& sys) : exact_(sys), interval_(sys.cast<Interval>()) {
    std::size_t size = 0;
    for (const auto& f : sys.equations) {
      scales_.push_back(max_abs_coefficient_of(f));
      size += f.size();
    }
    use_exact_ = size <= 400;
  }
  double operator()(const Point& x) const {
    return use_exact_ ? relative_residual_exact(exact_, x) : relative_residual_interval(interval_, scales_, x);
  }
  bool exact() const { return use_exact_; }

 private:
  PolySystem<Rational> exact_;
  PolySystem<Interval> interval_;
  std::vector<double> scales_;
  bool use_exact_ = true;
};

// ------------------------------------------------------------------------------------------
// Reference geometry from the parametrisations

using DBox = std::vector<std::array<double, 2>>;

inline bool inside_dbox(const Point& p, const DBox& b) {
  for (std::size_t i = 0; i < b.size(); ++i)
    if (!(p[i] >= b[i][0] && p[i] <= b[i][1])) return false;
  return true;
}

/// Length of the part of the curve inside the box: polyline through `steps` + 1 parameters per
/// branch; a segment that crosses the boundary contributes its inside part (crossing found by
/// bisection), so the clipping error is far below the polyline's own.
inline double reference_length(const CurveFixture& fx, int steps = 200000) {
  const DBox box = to_double_box(fx.system.box);
  double len = 0;
  for (const auto& b : fx.branches) {
    auto at = [&](int k) { return b.t0 + (b.t1 - b.t0) * k / steps; };
    auto crossing = [&](double t_in, double t_out) {
      for (int it = 0; it < 60; ++it) {
        const double m = 0.5 * (t_in + t_out);
        (inside_dbox(b.point(m), box) ? t_in : t_out) = m;
      }
      return b.point(t_in);
    };
    Point prev = b.point(at(0));
    bool prev_in = inside_dbox(prev, box);
    for (int k = 1; k <= steps; ++k) {
      Point p = b.point(at(k));
      const bool in = inside_dbox(p, box);
      if (in && prev_in) {
        len += euclid(p, prev);
      } else if (in) {
        len += euclid(p, crossing(at(k), at(k - 1)));
      } else if (prev_in) {
        len += euclid(prev, crossing(at(k - 1), at(k)));
      }
      prev = std::move(p);
      prev_in = in;
    }
  }
  return len;
}

/// Points of the branches inside the box, `steps` + 1 parameters per branch.
inline std::vector<Point> reference_points(const CurveFixture& fx, int steps) {
  const DBox box = to_double_box(fx.system.box);
  std::vector<Point> r;
  for (const auto& b : fx.branches)
    for (int k = 0; k <= steps; ++k) {
      Point p = b.point(b.t0 + (b.t1 - b.t0) * k / steps);
      if (inside_dbox(p, box)) r.push_back(std::move(p));
    }
  return r;
}

/// Number of maximal parameter runs inside the box (arcs of the curve in the box) over all open
/// branches; closed branches entirely inside count as loops.
struct ClippedTopology {
  int arcs = 0;
  int loops = 0;
};
inline ClippedTopology clipped_topology(const CurveFixture& fx, int steps = 200000) {
  const DBox box = to_double_box(fx.system.box);
  ClippedTopology t;
  for (const auto& b : fx.branches) {
    int runs = 0;
    bool prev_in = false, all_in = true, first_in = false;
    for (int k = 0; k <= steps; ++k) {
      const bool in = inside_dbox(b.point(b.t0 + (b.t1 - b.t0) * k / steps), box);
      if (k == 0) first_in = in;
      if (in && !prev_in) ++runs;
      all_in = all_in && in;
      prev_in = in;
    }
    if (b.closed && all_in) {
      ++t.loops;
    } else {
      if (b.closed && first_in && prev_in && runs > 1) --runs;  // the run through t0 == t1 counted twice
      t.arcs += runs;
    }
  }
  return t;
}

// ------------------------------------------------------------------------------------------
// Linear algebra in exact rationals (for the embeddings)

using RMatrix = std::vector<std::vector<Rational>>;

/// A^-1 by Gauss-Jordan; throws std::invalid_argument when A is singular.
inline RMatrix inverse(RMatrix a) {
  const std::size_t n = a.size();
  RMatrix inv(n, std::vector<Rational>(n, Rational(0)));
  for (std::size_t i = 0; i < n; ++i) inv[i][i] = Rational(1);
  for (std::size_t col = 0; col < n; ++col) {
    std::size_t piv = col;
    while (piv < n && a[piv][col].is_zero()) ++piv;
    if (piv == n) throw std::invalid_argument("inverse: singular matrix");
    std::swap(a[piv], a[col]);
    std::swap(inv[piv], inv[col]);
    const Rational d = a[col][col];
    for (std::size_t k = 0; k < n; ++k) a[col][k] /= d, inv[col][k] /= d;
    for (std::size_t r = 0; r < n; ++r) {
      if (r == col || a[r][col].is_zero()) continue;
      const Rational f = a[r][col];
      for (std::size_t k = 0; k < n; ++k) a[r][k] -= f * a[col][k], inv[r][k] -= f * inv[col][k];
    }
  }
  return inv;
}

/// Largest k / den <= q (den > 0).
inline Rational floor_to(const Rational& q, long den) {
  const mpq_class t = q.mpq() * den;
  mpz_class f;
  mpz_fdiv_q(f.get_mpz_t(), t.get_num_mpz_t(), t.get_den_mpz_t());
  return Rational(mpq_class(f, den));
}
/// Smallest k / den >= q (den > 0).
inline Rational ceil_to(const Rational& q, long den) {
  const mpq_class t = q.mpq() * den;
  mpz_class c;
  mpz_cdiv_q(c.get_mpz_t(), t.get_num_mpz_t(), t.get_den_mpz_t());
  return Rational(mpq_class(c, den));
}

/// p(L_0(y), ..., L_{m-1}(y)) for the polynomials L_i (one per unknown of p's system): p
/// expanded into monomials, each monomial a product of powers of the L_i. For affine L_i the
/// degree in every y_j is at most the total degree of p (compose_affine on the tensor form
/// would give the sum of the per-axis degrees).
inline RPoly substitute(const RPoly& p, const std::vector<RPoly>& L) {
  const auto& axes = p.axes();
  if (axes.empty()) return p;
  std::vector<std::vector<RPoly>> powers(axes.size());
  for (std::size_t k = 0; k < axes.size(); ++k) {
    powers[k].push_back(cst(Rational(1)));
    for (int d = 1; d <= axes[k].degree; ++d) powers[k].push_back(powers[k].back() * L[static_cast<std::size_t>(axes[k].var)]);
  }
  RPoly r = cst(Rational(0));
  for (const auto& t : p.to_monomials()) {
    if (t.coefficient.is_zero()) continue;
    RPoly m = cst(t.coefficient);
    for (std::size_t k = 0; k < axes.size(); ++k)
      if (t.exponents[k] > 0) m = m * powers[k][static_cast<std::size_t>(t.exponents[k])];
    r = r + m;
  }
  return r;
}

// ------------------------------------------------------------------------------------------
// Fixtures

/// Orthonormal basis (e1, e2) of the plane with normal n.
inline std::pair<Point, Point> plane_basis(const Point& n) {
  const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  const Point u{n[0] / len, n[1] / len, n[2] / len};
  // a = the axis least aligned with u
  int k = 0;
  for (int i = 1; i < 3; ++i)
    if (std::fabs(u[i]) < std::fabs(u[k])) k = i;
  Point a{0, 0, 0};
  a[k] = 1;
  Point e1{u[1] * a[2] - u[2] * a[1], u[2] * a[0] - u[0] * a[2], u[0] * a[1] - u[1] * a[0]};
  const double l1 = std::sqrt(e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2]);
  for (double& v : e1) v /= l1;
  Point e2{u[1] * e1[2] - u[2] * e1[1], u[2] * e1[0] - u[0] * e1[2], u[0] * e1[1] - u[1] * e1[0]};
  return {e1, e2};
}

/// Sphere |x - c|^2 = R^2 cut by the plane n . (x - c) = delta (|delta| / |n| < R): a circle of
/// radius sqrt(R^2 - delta^2 / |n|^2) about c + delta n / |n|^2. `box` must contain the circle
/// in its interior (e.g. the cube of half-width > R about c). One loop, no boundary point.
inline CurveFixture sphere_plane_circle(const std::vector<Rational>& c, const Rational& R, const std::vector<Rational>& n,
                                        const Rational& delta, const Box& box, const std::string& name = "circle3d") {
  CurveFixture fx;
  fx.name = name;
  fx.system = empty_system(box);
  RPoly sphere = cst(-R * R), plane = cst(-delta);
  for (int i = 0; i < 3; ++i) {
    const RPoly d = var(fx.system, i) - cst(c[static_cast<std::size_t>(i)]);
    sphere = sphere + sq(d);
    plane = plane + d.scale(n[static_cast<std::size_t>(i)]);
  }
  fx.system.equations = {sphere, plane};
  const Rational nn = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
  const double rho = std::sqrt((R * R - delta * delta / nn).to_double());
  if (!(rho > 0)) throw std::invalid_argument("sphere_plane_circle: the plane misses the sphere");
  Point q(3), nd(3);
  for (std::size_t i = 0; i < 3; ++i) {
    q[i] = (c[i] + delta * n[i] / nn).to_double();
    nd[i] = n[i].to_double();
  }
  const auto basis = plane_basis(nd);  // not a structured binding: clang 14 cannot capture those
  const Point e1 = basis.first, e2 = basis.second;
  fx.branches.push_back({[q, e1, e2, rho](double t) {
                           Point p(3);
                           for (std::size_t i = 0; i < 3; ++i) p[i] = q[i] + rho * (std::cos(t) * e1[i] + std::sin(t) * e2[i]);
                           return p;
                         },
                         0, 2 * std::numbers::pi, true, 0});
  fx.expect.components = 1;
  fx.expect.loops = 1;
  for (int k = 0; k < 700; ++k)  // the circle must lie inside the box (no boundary point)
    if (!inside_box(fx.branches[0].point(0.01 * k), box, -1e-6)) throw std::invalid_argument("sphere_plane_circle: box too small");
  return fx;
}

/// Unit sphere cut by x + 2y + 2z = 1 (distance 1/3): circle of radius sqrt(8)/3, length
/// 2 pi sqrt(8) / 3, in the box [-6/5, 5/4]^3 (asymmetric, so that no split plane is a plane of
/// symmetry).
inline CurveFixture circle_3d() {
  return sphere_plane_circle({Rational(0), Rational(0), Rational(0)}, Rational(1), {Rational(1), Rational(2), Rational(2)},
                             Rational(1), cube(3, Rational(-6, 5), Rational(5, 4)), "circle3d");
}

/// Elliptic cylinder ((x-cx)/a)^2 + ((y-cy)/b)^2 = 1 cut by the plane z = alpha x + beta y +
/// gamma: an ellipse in a tilted plane. The box has margins m_lo / m_hi (> 0) around the
/// ellipse's bounding box (computed exactly).
inline CurveFixture tilted_ellipse(const Rational& a, const Rational& b, const Rational& cx, const Rational& cy,
                                   const Rational& alpha, const Rational& beta, const Rational& gamma,
                                   const Rational& m_lo, const Rational& m_hi) {
  // z range over the bounding rectangle of the ellipse (contains the ellipse's z range).
  auto lin_range = [](const Rational& k, const Rational& lo, const Rational& hi) {
    return k.sign() >= 0 ? std::make_pair(k * lo, k * hi) : std::make_pair(k * hi, k * lo);
  };
  const auto zx = lin_range(alpha, cx - a, cx + a), zy = lin_range(beta, cy - b, cy + b);
  Box box{{cx - a - m_lo, cx + a + m_hi}, {cy - b - m_hi, cy + b + m_lo},
          {zx.first + zy.first + gamma - m_lo, zx.second + zy.second + gamma + m_hi}};
  CurveFixture fx;
  fx.name = "tilted_ellipse";
  fx.system = empty_system(box);
  const RPoly x = var(fx.system, 0), y = var(fx.system, 1), z = var(fx.system, 2);
  // b^2 (x - cx)^2 + a^2 (y - cy)^2 - a^2 b^2 (multiplied through: integer-like coefficients)
  fx.system.equations = {sq(x - cst(cx)).scale(b * b) + sq(y - cst(cy)).scale(a * a) - cst(a * a * b * b),
                         z - x.scale(alpha) - y.scale(beta) - cst(gamma)};
  const double ad = a.to_double(), bd = b.to_double(), cxd = cx.to_double(), cyd = cy.to_double();
  const double al = alpha.to_double(), be = beta.to_double(), ga = gamma.to_double();
  fx.branches.push_back({[=](double t) {
                           const double px = cxd + ad * std::cos(t), py = cyd + bd * std::sin(t);
                           return Point{px, py, al * px + be * py + ga};
                         },
                         0, 2 * std::numbers::pi, true, 0});
  fx.expect.components = 1;
  fx.expect.loops = 1;
  return fx;
}

/// Two disjoint loops, reducible: (x^2 + y^2 - 1)((x - 3)^2 + y^2 - 1) = 0 on the plane
/// z = x/4 + y/3 + 1/5. The product is smooth on the curve (each factor's gradient is nonzero
/// on its circle and the other factor is nonzero there).
inline CurveFixture two_loops_3d() {
  CurveFixture fx;
  fx.name = "two_loops3d";
  fx.system = empty_system({{Rational(-3, 2), Rational(9, 2)}, {Rational(-4, 3), Rational(5, 4)}, {Rational(-1), Rational(2)}});
  const RPoly x = var(fx.system, 0), y = var(fx.system, 1), z = var(fx.system, 2);
  fx.system.equations = {(sq(x) + sq(y) - cst(Rational(1))) * (sq(x - cst(Rational(3))) + sq(y) - cst(Rational(1))),
                         z - x.scale(Rational(1, 4)) - y.scale(Rational(1, 3)) - cst(Rational(1, 5))};
  for (double cx : {0.0, 3.0})
    fx.branches.push_back({[cx](double t) {
                             const double px = cx + std::cos(t), py = std::sin(t);
                             return Point{px, py, px / 4 + py / 3 + 0.2};
                           },
                           0, 2 * std::numbers::pi, true, 0});
  fx.expect.components = 2;
  fx.expect.loops = 2;
  return fx;
}

/// Cassini ovals ((x-1)^2 + y^2)((x+1)^2 + y^2) = 1/2 (b^4 = 1/2 < a^4 = 1): an irreducible
/// quartic with two ovals, in 2 unknowns. Polar form r^2 = cos 2th +- sqrt(cos^2 2th - 1/2),
/// |th| <= pi/8 for the right oval.
inline CurveFixture cassini_ovals() {
  CurveFixture fx;
  fx.name = "cassini_ovals";
  fx.system = empty_system({{Rational(-7, 4), Rational(5, 3)}, {Rational(-3, 5), Rational(4, 7)}});
  const RPoly x = var(fx.system, 0), y = var(fx.system, 1);
  fx.system.equations = {(sq(x - cst(Rational(1))) + sq(y)) * (sq(x + cst(Rational(1))) + sq(y)) - cst(Rational(1, 2))};
  for (double side : {1.0, -1.0})
    fx.branches.push_back({[side](double t) {
                             // th = pi/8 sin t: outer branch for cos t > 0, inner for cos t < 0.
                             const double th = std::numbers::pi / 8 * std::sin(t);
                             const double c2 = std::cos(2 * th);
                             const double disc = std::sqrt(std::max(0.0, c2 * c2 - 0.5));
                             const double r = std::sqrt(c2 + (std::cos(t) >= 0 ? disc : -disc));
                             return Point{side * r * std::cos(th), r * std::sin(th)};
                           },
                           -std::numbers::pi / 2, 3 * std::numbers::pi / 2, true, 0});
  fx.expect.components = 2;
  fx.expect.loops = 2;
  return fx;
}

/// Twisted cubic y = x^2, z = x^3 on [-1, 1] x [-1/2, 2] x [-2, 7/3]: one open arc, crossing the
/// faces x = -1 and x = 1 transversally at (-1, 1, -1) and (1, 1, 1). The y and z ranges are
/// chosen so that no midpoint split lands on y = 0 or z = 0 (planes that touch the curve at the
/// origin).
inline CurveFixture twisted_cubic() {
  CurveFixture fx;
  fx.name = "twisted_cubic";
  fx.system = empty_system({{Rational(-1), Rational(1)}, {Rational(-1, 2), Rational(2)}, {Rational(-2), Rational(7, 3)}});
  const RPoly x = var(fx.system, 0), y = var(fx.system, 1), z = var(fx.system, 2);
  fx.system.equations = {y - x * x, z - x * x * x};
  fx.branches.push_back({[](double t) { return Point{t, t * t, t * t * t}; }, -20, 20, false, 20});
  fx.expect.components = 1;
  fx.expect.boundary_points = 2;
  return fx;
}

/// Lemniscate of Gerono x^4 - x^2 + y^2 = 0 (x = sin t, y = sin t cos t): a figure eight with a
/// node at the origin, tangents y = +-x, four branches there. Asymmetric box so that the node is
/// not on the first split planes.
inline CurveFixture figure_eight() {
  CurveFixture fx;
  fx.name = "figure_eight";
  fx.system = empty_system({{Rational(-6, 5), Rational(5, 4)}, {Rational(-3, 5), Rational(2, 3)}});
  const RPoly x = var(fx.system, 0), y = var(fx.system, 1);
  fx.system.equations = {sq(sq(x)) - sq(x) + sq(y)};
  fx.branches.push_back({[](double t) { return Point{std::sin(t), std::sin(t) * std::cos(t)}; }, 0, 2 * std::numbers::pi, true, 0});
  fx.expect.components = 1;
  fx.expect.singular_points = 1;
  fx.expect.singular_branches = 4;
  fx.expect.special_points = {{0.0, 0.0}};
  return fx;
}

/// Semicubical parabola y^2 = x^3 (x = t^2, y = t^3) on [-1/3, 1] x [-6/5, 5/4]: a cusp at the
/// origin (a singular point with two branches) and two transversal crossings of x = 1 at
/// (1, -1) and (1, 1).
inline CurveFixture cusp() {
  CurveFixture fx;
  fx.name = "cusp";
  fx.system = empty_system({{Rational(-1, 3), Rational(1)}, {Rational(-6, 5), Rational(5, 4)}});
  const RPoly x = var(fx.system, 0), y = var(fx.system, 1);
  fx.system.equations = {sq(y) - x * x * x};
  fx.branches.push_back({[](double t) { return Point{t * t, t * t * t}; }, -3, 3, false, 9});
  fx.expect.components = 1;
  fx.expect.boundary_points = 2;
  fx.expect.singular_points = 1;
  fx.expect.singular_branches = 2;
  fx.expect.special_points = {{0.0, 0.0}};
  return fx;
}

/// x^2 + y^2 = 0 on [-1/3, 1/2] x [-2/5, 3/7]: the solution set is the single point (0, 0).
inline PolySystem<Rational> isolated_point_system() {
  PolySystem<Rational> s = empty_system({{Rational(-1, 3), Rational(1, 2)}, {Rational(-2, 5), Rational(3, 7)}});
  s.equations = {sq(var(s, 0)) + sq(var(s, 1))};
  return s;
}

/// Circle (x - 2/5)^2 + (y - 3/8)^2 = 9/64 on [0, 1]^2: touches the domain side y = 0 at
/// (2/5, 0) from inside; otherwise strictly inside.
inline CurveFixture circle_tangent_to_domain_side() {
  CurveFixture fx;
  fx.name = "circle_tangent_to_domain_side";
  fx.system = empty_system(cube(2, Rational(0), Rational(1)));
  const RPoly x = var(fx.system, 0), y = var(fx.system, 1);
  fx.system.equations = {sq(x - cst(Rational(2, 5))) + sq(y - cst(Rational(3, 8))) - cst(Rational(9, 64))};
  fx.branches.push_back({[](double t) { return Point{0.4 + 0.375 * std::cos(t), 0.375 + 0.375 * std::sin(t)}; }, 0,
                         2 * std::numbers::pi, true, 0});
  fx.expect.components = 1;
  fx.expect.boundary_tangencies = 1;
  fx.expect.special_points = {{0.4, 0.0}};
  return fx;
}

/// The unit circle x^2 + y^2 = 1, z = 0 in the box [-1, 5/4] x [-6/5, 5/4] x [-6/5, 5/4]: touches
/// the domain face x = -1 at (-1, 0, 0) from inside (3 unknowns).
inline CurveFixture circle_tangent_to_domain_face_3d() {
  CurveFixture fx;
  fx.name = "circle_tangent_to_domain_face_3d";
  fx.system = empty_system({{Rational(-1), Rational(5, 4)}, {Rational(-6, 5), Rational(5, 4)}, {Rational(-6, 5), Rational(5, 4)}});
  const RPoly x = var(fx.system, 0), y = var(fx.system, 1), z = var(fx.system, 2);
  fx.system.equations = {sq(x) + sq(y) + sq(z) - cst(Rational(1)), z};
  fx.branches.push_back({[](double t) { return Point{std::cos(t), std::sin(t), 0.0}; }, 0, 2 * std::numbers::pi, true, 0});
  fx.expect.components = 1;
  fx.expect.boundary_tangencies = 1;
  fx.expect.special_points = {{-1.0, 0.0, 0.0}};
  return fx;
}

/// Circle (x - 3/10)^2 + (y - 3/10)^2 = 1/25 on [0, 1]^2: tangent to the interior planes x = 1/2
/// (at (1/2, 3/10)) and y = 1/2 (at (3/10, 1/2)), the first split planes of a midpoint
/// subdivision; strictly inside the domain. One loop: a correct solver shifts those planes.
inline CurveFixture circle_tangent_to_split_planes() {
  CurveFixture fx;
  fx.name = "circle_tangent_to_split_planes";
  fx.system = empty_system(cube(2, Rational(0), Rational(1)));
  const RPoly x = var(fx.system, 0), y = var(fx.system, 1);
  fx.system.equations = {sq(x - cst(Rational(3, 10))) + sq(y - cst(Rational(3, 10))) - cst(Rational(1, 25))};
  fx.branches.push_back({[](double t) { return Point{0.3 + 0.2 * std::cos(t), 0.3 + 0.2 * std::sin(t)}; }, 0,
                         2 * std::numbers::pi, true, 0});
  fx.expect.components = 1;
  fx.expect.loops = 1;
  fx.expect.special_points = {{0.5, 0.3}, {0.3, 0.5}};
  return fx;
}

/// The line y = x on [0, 1]^2: through the domain corners (0, 0) and (1, 1) and through the
/// corners (k/2^m, k/2^m) of every level of a midpoint subdivision. One open arc.
inline CurveFixture diagonal_line() {
  CurveFixture fx;
  fx.name = "diagonal_line";
  fx.system = empty_system(cube(2, Rational(0), Rational(1)));
  fx.system.equations = {var(fx.system, 1) - var(fx.system, 0)};
  fx.branches.push_back({[](double t) { return Point{t, t}; }, -2, 2, false, 2});
  fx.expect.components = 1;
  fx.expect.boundary_points = 2;
  fx.expect.corner_points = {{0.0, 0.0}, {1.0, 1.0}};
  return fx;
}

/// The line y = x and the disjoint circle (x - 3/4)^2 + (y - 1/5)^2 = 1/100 (reducible product,
/// smooth on both components) on [0, 1]^2: the circle forces subdivision, so the line is cut at
/// the subdivision corners (1/2, 1/2), (1/4, 1/4), ... on the diagonal. One arc between the
/// domain corners and one loop.
inline CurveFixture diagonal_line_and_circle() {
  CurveFixture fx;
  fx.name = "diagonal_line_and_circle";
  fx.system = empty_system(cube(2, Rational(0), Rational(1)));
  const RPoly x = var(fx.system, 0), y = var(fx.system, 1);
  fx.system.equations = {(y - x) * (sq(x - cst(Rational(3, 4))) + sq(y - cst(Rational(1, 5))) - cst(Rational(1, 100)))};
  fx.branches.push_back({[](double t) { return Point{t, t}; }, -2, 2, false, 2});
  fx.branches.push_back({[](double t) { return Point{0.75 + 0.1 * std::cos(t), 0.2 + 0.1 * std::sin(t)}; }, 0,
                         2 * std::numbers::pi, true, 0});
  fx.expect.components = 2;
  fx.expect.loops = 1;
  fx.expect.boundary_points = 2;
  fx.expect.corner_points = {{0.0, 0.0}, {1.0, 1.0}};
  return fx;
}

/// Circle (x - 7/10)^2 + (y - 3/10)^2 = 2/25 on [0, 1]^2: passes through (1/2, 1/2), the common
/// corner of the four first subdivision boxes, crossing both planes there transversally
/// (tangent direction (1, 1)). One loop strictly inside the domain.
inline CurveFixture circle_through_split_corner() {
  CurveFixture fx;
  fx.name = "circle_through_split_corner";
  fx.system = empty_system(cube(2, Rational(0), Rational(1)));
  const RPoly x = var(fx.system, 0), y = var(fx.system, 1);
  fx.system.equations = {sq(x - cst(Rational(7, 10))) + sq(y - cst(Rational(3, 10))) - cst(Rational(2, 25))};
  const double r = std::sqrt(0.08);
  fx.branches.push_back({[r](double t) { return Point{0.7 + r * std::cos(t), 0.3 + r * std::sin(t)}; }, 0,
                         2 * std::numbers::pi, true, 0});
  fx.expect.components = 1;
  fx.expect.loops = 1;
  fx.expect.special_points = {{0.5, 0.5}};
  return fx;
}

/// A planted curve in m unknowns embedded in n >= m: unknowns x_m..x_{n-1} with equations
/// x_k = 0 are added (range [-h, h], h = extra_halfwidth), then x = A y + b with A a random invertible rational
/// matrix without zero entries (fixed seed), so that every equation depends on every unknown.
/// The box for y is the interval hull of A^-1 (X - b) (X the extended box), rounded outward to
/// multiples of 1/8: it contains the preimage of the curve's part in X. Expected topology:
/// loops are unchanged (they lie in X's interior); open arcs are recounted by clipping the
/// parametrisation to the new box (the new box maps onto a larger region than X).
struct Embedding {
  RMatrix A, A_inverse;
  std::vector<Rational> b;
};

inline Embedding random_embedding(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> off(-4, 4), shift(-4, 4), sign(0, 1);
  Embedding e;
  const auto un = static_cast<std::size_t>(n);
  for (;;) {
    e.A.assign(un, std::vector<Rational>(un, Rational(0)));
    for (std::size_t i = 0; i < un; ++i) {
      Rational s(0);
      for (std::size_t j = 0; j < un; ++j) {
        if (i == j) continue;
        int k = 0;
        while (k == 0) k = off(rng);
        e.A[i][j] = Rational(k, 8);
        s += abs(e.A[i][j]);
      }
      // Row diagonal dominance (invertible, moderately conditioned), random sign.
      e.A[i][i] = (s + Rational(1, 2)) * Rational(sign(rng) ? 1 : -1);
    }
    try {
      e.A_inverse = inverse(e.A);
      break;
    } catch (const std::invalid_argument&) {
    }
  }
  for (std::size_t i = 0; i < un; ++i) e.b.push_back(Rational(shift(rng), 8));
  return e;
}

inline CurveFixture embed(const CurveFixture& base, int n, std::uint64_t seed, const Rational& extra_halfwidth = Rational(1, 2)) {
  const int m = base.system.num_unknowns();
  if (n < m) throw std::invalid_argument("embed: n < m");
  const auto un = static_cast<std::size_t>(n), um = static_cast<std::size_t>(m);
  const Embedding e = random_embedding(n, seed);
  Box X = base.system.box;
  for (int k = m; k < n; ++k) X.push_back({-extra_halfwidth, extra_halfwidth});
  Box ybox;
  for (std::size_t i = 0; i < un; ++i) {
    Rational lo(0), hi(0);
    for (std::size_t j = 0; j < un; ++j) {
      const Rational a = e.A_inverse[i][j] * (X[j].first - e.b[j]), c = e.A_inverse[i][j] * (X[j].second - e.b[j]);
      lo += std::min(a, c);
      hi += std::max(a, c);
    }
    ybox.push_back({floor_to(lo, 8), ceil_to(hi, 8)});
  }
  CurveFixture fx;
  fx.name = base.name + "_in_" + std::to_string(n) + "d";
  fx.system = empty_system(ybox, "y");
  std::vector<RPoly> L;  // x_i = sum_j A_ij y_j + b_i
  for (std::size_t i = 0; i < un; ++i) {
    RPoly l = cst(e.b[i]);
    for (std::size_t j = 0; j < un; ++j) l = l + var(fx.system, static_cast<int>(j)).scale(e.A[i][j]);
    L.push_back(l);
  }
  for (const auto& f : base.system.equations) fx.system.equations.push_back(substitute(f, L));
  for (std::size_t k = um; k < un; ++k) fx.system.equations.push_back(L[k]);
  // Parametrisation: y = A^-1 (x(t) - b) with x(t) padded by zeros.
  std::vector<std::vector<double>> ainv(un, std::vector<double>(un));
  std::vector<double> bd(un);
  for (std::size_t i = 0; i < un; ++i) {
    bd[i] = e.b[i].to_double();
    for (std::size_t j = 0; j < un; ++j) ainv[i][j] = e.A_inverse[i][j].to_double();
  }
  // Largest |x_k| over the image b + A ybox: the open branches' parameter ranges must cover it.
  double reach = 0;
  for (std::size_t i = 0; i < um; ++i) {
    double r = std::fabs(bd[i]);
    for (std::size_t j = 0; j < un; ++j)
      r += std::fabs(e.A[i][j].to_double()) * std::max(std::fabs(ybox[j].first.to_double()), std::fabs(ybox[j].second.to_double()));
    reach = std::max(reach, r);
  }
  for (const auto& br : base.branches) {
    if (!br.closed && !(br.escape_radius >= reach))
      throw std::invalid_argument("embed: an open branch of " + base.name + " does not reach far enough");
    CurveBranch nb = br;
    nb.point = [inner = br.point, ainv, bd, un, um](double t) {
      const Point x = inner(t);
      Point y(un, 0.0);
      for (std::size_t i = 0; i < un; ++i)
        for (std::size_t j = 0; j < un; ++j) y[i] += ainv[i][j] * ((j < um ? x[j] : 0.0) - bd[j]);
      return y;
    };
    fx.branches.push_back(std::move(nb));
  }
  fx.expect = base.expect;
  fx.expect.special_points.clear();
  fx.expect.corner_points.clear();
  if (base.expect.singular_points > 0 || base.expect.boundary_tangencies > 0 || !base.expect.corner_points.empty())
    throw std::invalid_argument("embed: only smooth curves crossing the boundary transversally are supported");
  const ClippedTopology t = clipped_topology(fx);
  fx.expect.loops = t.loops;
  fx.expect.components = t.loops + t.arcs;
  fx.expect.boundary_points = 2 * t.arcs;
  return fx;
}

// ------------------------------------------------------------------------------------------
// The parallel-lines degeneracy (paper, Fig. 3)

/// Unknowns (u1, v1, u2, v2, s). Unit circle robot P(u) = (1 - u^2, 2u) / (1 + u^2), rotation
/// R(s) = [[1 - s^2, -2s], [2s, 1 - s^2]] / (1 + s^2), lines C1(v) = (v, 0), C2(v) = (v, 2).
/// Equations (times the positive denominators): R (P(u1) - P(u2)) = C1(v1) - C2(v2), and the
/// rotated robot tangent at u_k parallel to (1, 0): [R P'(u_k)]_y = 0, with
/// P'(u) ~ (-2u, 1 - u^2) (up to the positive factor 2 / (1 + u^2)^2).
/// Solution set: the circle's bottom on line 1 and top on line 2 for every rotation angle
/// phi = 2 atan s and every horizontal position: u1 = tan(-pi/4 - phi/2),
/// u2 = tan(pi/4 - phi/2), v1 = v2 free; a 2-dimensional sheet, inside the box for
/// |phi| < 2 atan 2 - pi/2 (|s| < ~0.333).
inline PolySystem<Rational> parallel_lines_system() {
  PolySystem<Rational> s;
  s.names = {"u1", "v1", "u2", "v2", "s"};
  s.box = {{Rational(-2), Rational(2)}, {Rational(-3), Rational(3)}, {Rational(-2), Rational(2)}, {Rational(-3), Rational(3)},
           {Rational(-1), Rational(1)}};
  const RPoly u1 = var(s, 0), v1 = var(s, 1), u2 = var(s, 2), v2 = var(s, 3), t = var(s, 4);
  const RPoly one = cst(Rational(1));
  const RPoly D1 = one + sq(u1), D2 = one + sq(u2), E = one + sq(t);
  const RPoly c = one - sq(t), sn = t.scale(Rational(2));  // E cos(phi), E sin(phi)
  // W = (P(u1) - P(u2)) D1 D2 = N(u1) D2 - N(u2) D1, N(u) = (1 - u^2, 2u)
  const RPoly Wx = (one - sq(u1)) * D2 - (one - sq(u2)) * D1;
  const RPoly Wy = u1.scale(Rational(2)) * D2 - u2.scale(Rational(2)) * D1;
  const RPoly G = c * Wx - sn * Wy - E * D1 * D2 * (v1 - v2);
  const RPoly H = sn * Wx + c * Wy + E * D1 * D2 * cst(Rational(2));
  auto tangent_y = [&](const RPoly& u) { return sn * u.scale(Rational(-2)) + c * (one - sq(u)); };
  s.equations = {G, H, tangent_y(u1), tangent_y(u2)};
  return s;
}

/// A point of the sheet: rotation parameter s, horizontal position v.
inline Point parallel_lines_sheet_point(double s, double v) {
  const double phi = 2 * std::atan(s);
  return {std::tan(-std::numbers::pi / 4 - phi / 2), v, std::tan(std::numbers::pi / 4 - phi / 2), v, s};
}

/// Whether the sheet meets the box (inflated by `slack` times each width): scans s over the
/// box's s range (u1(s), u2(s) are monotone) and intersects the v ranges.
inline bool parallel_lines_sheet_meets(const std::vector<std::array<double, 2>>& box, double slack = 1e-6) {
  std::vector<std::array<double, 2>> b = box;
  for (auto& r : b) {
    const double w = std::max(r[1] - r[0], 1e-12);
    r[0] -= slack * w + 1e-12;
    r[1] += slack * w + 1e-12;
  }
  if (std::max(b[1][0], b[3][0]) > std::min(b[1][1], b[3][1])) return false;  // v1 = v2
  const double v = std::max(b[1][0], b[3][0]);
  for (int k = 0; k <= 2000; ++k) {
    const double s = b[4][0] + (b[4][1] - b[4][0]) * k / 2000;
    const Point p = parallel_lines_sheet_point(s, v);
    if (p[0] >= b[0][0] && p[0] <= b[0][1] && p[2] >= b[2][0] && p[2] <= b[2][1]) return true;
  }
  return false;
}

/// All smooth planted fixtures (no node, no tangency), for sweeps.
inline std::vector<CurveFixture> smooth_fixtures() {
  return {circle_3d(), two_loops_3d(), cassini_ovals(), twisted_cubic(), circle_tangent_to_split_planes(),
          circle_through_split_corner()};
}

}  // namespace kc::test
