// Differential test: the topology of a planar algebraic curve f(x, y) = 0 inside a box B, by the
// certified curve solver against a reference built on CGAL's exact curve analysis
// (Algebraic_kernel_d_2::Curve_analysis_2). This is the only translation unit that includes
// CGAL's curve analysis (it takes ~45 s to compile).
//
// The reference (exact arithmetic throughout, every decision certified; a sample whose answer
// would need a degenerate case is rejected, not guessed):
// - the critical x-values: xmin, xmax, the curve's events (CGAL's event lines: vertical tangents,
//   singular points) inside (xmin, xmax), and the x where C crosses the sides y = ymin, ymax
//   (real roots of the univariate f(x, ymin), f(x, ymax));
// - between two consecutive critical values the curve is a stack of disjoint arcs, none crossing
//   y = ymin or y = ymax: the arcs are the roots of f(x0, y) at a rational x0 of the slab, and
//   those between ymin and ymax are exactly the arcs inside B;
// - the arcs of neighbouring slabs are glued at each critical line: through the event points by
//   CGAL's branch counts (number_of_incident_branches, asymptote counts), straight through at a
//   non-event line. A non-event line where one arc is inside on one side only is a transversal
//   crossing of a horizontal side; the inside arcs of the first and last slab end on x = xmin,
//   x = xmax;
// - components by union-find over the inside arcs; a loop is a component that touches no side.
// Rejected samples: f not square-free, a leading coefficient in y that is not a constant, a
// singular point in (or too near) B, a tangency with a side, C through a corner, an event on a
// vertical side, two critical values equal.
#include <CGAL/Algebraic_kernel_d_2.h>
#include <CGAL/Gmpz.h>
#include <CGAL/Polynomial_traits_d.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "kcontact/solver/curve_solver.hpp"

namespace {

using AK = CGAL::Algebraic_kernel_d_2<CGAL::Gmpz>;
using Poly2 = AK::Polynomial_2;
using Poly1 = AK::Polynomial_1;
using PT = CGAL::Polynomial_traits_d<Poly2>;
using Bound = AK::Bound;
using Real1 = AK::Algebraic_real_1;
using Real2 = AK::Algebraic_real_2;
using CurveAnalysis = AK::Curve_analysis_2;
using kc::Rational;

constexpr int kMaxDeg = 4;

/// f = sum c[i][j] x^i y^j with small integer coefficients, i, j <= 4.
struct Poly {
  std::array<std::array<long, kMaxDeg + 1>, kMaxDeg + 1> c{};

  int total_degree() const {
    int d = -1;
    for (int i = 0; i <= kMaxDeg; ++i)
      for (int j = 0; j <= kMaxDeg; ++j)
        if (c[i][j] != 0) d = std::max(d, i + j);
    return d;
  }
  long max_abs() const {
    long m = 0;
    for (const auto& row : c)
      for (long v : row) m = std::max(m, std::abs(v));
    return m;
  }
  double eval(double x, double y) const {
    long double s = 0;
    for (int i = kMaxDeg; i >= 0; --i) {
      long double r = 0;
      for (int j = kMaxDeg; j >= 0; --j) r = r * y + static_cast<long double>(c[i][j]);
      s = s * x + r;
    }
    return static_cast<double>(s);
  }
  Poly derivative(int var) const {
    Poly d;
    for (int i = 0; i <= kMaxDeg; ++i)
      for (int j = 0; j <= kMaxDeg; ++j) {
        if (var == 0 && i > 0) d.c[i - 1][j] = i * c[i][j];
        if (var == 1 && j > 0) d.c[i][j - 1] = j * c[i][j];
      }
    return d;
  }
  bool is_nonzero_constant() const { return total_degree() == 0; }
  std::string str() const {
    std::string s;
    for (int d = kMaxDeg * 2; d >= 0; --d)
      for (int i = d; i >= 0; --i) {
        const int j = d - i;
        if (i > kMaxDeg || j > kMaxDeg || c[i][j] == 0) continue;
        s += (c[i][j] < 0 ? (s.empty() ? "-" : " - ") : (s.empty() ? "" : " + "));
        s += std::to_string(std::abs(c[i][j]));
        if (i > 0) s += "*x" + (i > 1 ? "^" + std::to_string(i) : std::string());
        if (j > 0) s += "*y" + (j > 1 ? "^" + std::to_string(j) : std::string());
      }
    return s.empty() ? "0" : s;
  }
};

Poly operator*(const Poly& a, const Poly& b) {
  Poly r;
  for (int i = 0; i <= kMaxDeg; ++i)
    for (int j = 0; j <= kMaxDeg; ++j) {
      if (a.c[i][j] == 0) continue;
      for (int k = 0; k <= kMaxDeg; ++k)
        for (int l = 0; l <= kMaxDeg; ++l) {
          if (b.c[k][l] == 0) continue;
          if (i + k > kMaxDeg || j + l > kMaxDeg) throw std::logic_error("product of degree > 4");
          r.c[i + k][j + l] += a.c[i][j] * b.c[k][l];
        }
    }
  return r;
}

/// A rational num / den, den > 0.
struct Q {
  long num = 0;
  long den = 1;
  Bound bound() const { return Bound(CGAL::Gmpz(num), CGAL::Gmpz(den)); }
  Rational rational() const { return Rational(num, den); }
  double to_double() const { return static_cast<double>(num) / static_cast<double>(den); }
  std::string str() const {
    const long g = std::gcd(num, den);
    return den == g ? std::to_string(num / g) : std::to_string(num / g) + "/" + std::to_string(den / g);
  }
};

struct Box {
  Q xmin, xmax, ymin, ymax;
  std::string str() const {
    return "[" + xmin.str() + ", " + xmax.str() + "] x [" + ymin.str() + ", " + ymax.str() + "]";
  }
};

struct Topology {
  int boundary = 0;    ///< transversal crossings of the boundary of B
  int components = 0;  ///< connected components of C inside B
  int loops = 0;       ///< components not meeting the boundary
  std::string str() const {
    return std::to_string(boundary) + " boundary points, " + std::to_string(components) + " components, " +
           std::to_string(loops) + " loops";
  }
};

struct Reference {
  std::string rejected;  ///< why the sample is not generic (empty: accepted)
  std::string error;     ///< an internal inconsistency of the reference itself
  Topology topo;
};

Poly2 to_cgal(const Poly& p) {
  std::vector<std::pair<CGAL::Exponent_vector, CGAL::Gmpz>> terms;
  for (int i = 0; i <= kMaxDeg; ++i)
    for (int j = 0; j <= kMaxDeg; ++j)
      if (p.c[i][j] != 0) terms.push_back({CGAL::Exponent_vector(i, j), CGAL::Gmpz(p.c[i][j])});
  PT::Construct_polynomial cp;
  return cp(terms.begin(), terms.end());
}

CGAL::Gmpz ipow(const CGAL::Gmpz& b, int e) {
  CGAL::Gmpz r(1);
  for (int k = 0; k < e; ++k) r *= b;
  return r;
}

/// den^d * f(t, y) (var == 0: x fixed to t, a polynomial in y) or den^d * f(x, t) (var == 1).
Poly1 restrict_to(const Poly& p, int var, const Bound& t) {
  const int d = p.total_degree();
  const CGAL::Gmpz num = t.numerator(), den = t.denominator();
  std::vector<CGAL::Gmpz> coef(kMaxDeg + 1, CGAL::Gmpz(0));
  for (int i = 0; i <= kMaxDeg; ++i)
    for (int j = 0; j <= kMaxDeg; ++j) {
      if (p.c[i][j] == 0) continue;
      const int fixed = var == 0 ? i : j, free = var == 0 ? j : i;
      coef[free] += CGAL::Gmpz(p.c[i][j]) * ipow(num, fixed) * ipow(den, d - fixed);
    }
  return Poly1(coef.begin(), coef.end());
}

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(int n) : parent(n) {
    for (int k = 0; k < n; ++k) parent[k] = k;
  }
  int find(int a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  }
  void join(int a, int b) { parent[find(a)] = find(b); }
};

/// The topology of C ∩ B by CGAL (see the file comment).
Reference cgal_topology(const AK& ak, const Poly& p, const Box& b) {
  Reference ref;
  auto reject = [&ref](const char* why) {
    ref.rejected = why;
    return ref;
  };
  auto inconsistent = [&ref](const char* what) {
    ref.error = what;
    return ref;
  };
  if (p.total_degree() < 1) return reject("constant");
  // Leading coefficient in y: a nonzero constant (no vertical asymptote, no vertical line).
  int dy = 0;
  for (int i = 0; i <= kMaxDeg; ++i)
    for (int j = 0; j <= kMaxDeg; ++j)
      if (p.c[i][j] != 0) dy = std::max(dy, j);
  for (int i = 1; i <= kMaxDeg; ++i)
    if (p.c[i][dy] != 0 || dy == 0) return reject("leading coefficient in y not constant");

  const Poly2 F = to_cgal(p);
  if (!ak.is_square_free_2_object()(F)) return reject("not square-free");
  const auto cmp1 = ak.compare_1_object();
  const Bound xmin = b.xmin.bound(), xmax = b.xmax.bound(), ymin = b.ymin.bound(), ymax = b.ymax.bound();

  // Singular points: f = f_y = 0 (finitely many: f is square-free without vertical lines) with
  // f_x = 0. Certified isolating boxes that meet the closed box B reject the sample.
  const Poly fx = p.derivative(0), fy = p.derivative(1);
  if (!fx.is_nonzero_constant() && !fy.is_nonzero_constant()) {
    std::vector<std::pair<Real2, AK::Multiplicity_type>> crit;
    ak.solve_2_object()(F, to_cgal(fy), std::back_inserter(crit));
    const bool fx_zero = fx.total_degree() < 0;
    const Poly2 Fx = fx_zero ? Poly2() : to_cgal(fx);
    for (const auto& s : crit) {
      if (!fx_zero && !ak.is_zero_at_2_object()(Fx, s.first)) continue;
      const auto ix = ak.approximate_absolute_x_2_object()(s.first, 64);
      const auto iy = ak.approximate_absolute_y_2_object()(s.first, 64);
      if (ix.second >= xmin && ix.first <= xmax && iy.second >= ymin && iy.first <= ymax)
        return reject("singular point in or near the box");
    }
  }

  // Critical x-values in (xmin, xmax): crossings of the horizontal sides, then the curve's events.
  struct Critical {
    Real1 x;
    int event = -1;  ///< index of CGAL's event line, or -1 (a crossing of a horizontal side)
  };
  std::vector<Critical> critical;
  for (const Bound& side : {ymin, ymax}) {
    const Poly1 g = restrict_to(p, 1, side);
    if (CGAL::is_zero(g)) return reject("a horizontal side is a component");
    if (CGAL::degree(g) == 0) continue;
    std::vector<std::pair<Real1, AK::Multiplicity_type>> roots;
    ak.solve_1_object()(g, std::back_inserter(roots));
    for (const auto& r : roots) {
      const auto lo = cmp1(r.first, xmin), hi = cmp1(r.first, xmax);
      if (lo == CGAL::EQUAL || hi == CGAL::EQUAL) return reject("curve through a corner");
      if (lo == CGAL::SMALLER || hi == CGAL::LARGER) continue;
      if (r.second > 1) return reject("tangent to a horizontal side");
      critical.push_back({r.first, -1});
    }
  }
  const CurveAnalysis ca = ak.construct_curve_2_object()(F);
  for (int e = 0; e < ca.number_of_status_lines_with_event(); ++e) {
    const auto& line = ca.status_line_at_event(e);
    if (line.covers_line()) return reject("vertical line component");
    const auto lo = cmp1(line.x(), xmin), hi = cmp1(line.x(), xmax);
    if (lo == CGAL::EQUAL || hi == CGAL::EQUAL) return reject("event on a vertical side");
    if (lo == CGAL::LARGER && hi == CGAL::SMALLER) critical.push_back({line.x(), e});
  }
  std::sort(critical.begin(), critical.end(), [](const Critical& a, const Critical& c) { return a.x < c.x; });
  for (std::size_t k = 1; k < critical.size(); ++k)
    if (critical[k - 1].x == critical[k].x) return reject("two critical values coincide");
  critical.insert(critical.begin(), Critical{Real1(xmin), -2});
  critical.push_back(Critical{Real1(xmax), -2});

  // Slabs: arcs (roots of f(x0, y)) and which of them are inside B (a contiguous range).
  const int slabs = static_cast<int>(critical.size()) - 1;
  std::vector<int> first_arc(slabs + 1, 0), arcs(slabs), lo_in(slabs), hi_in(slabs);
  for (int s = 0; s < slabs; ++s) {
    const Bound x0 = ak.bound_between_1_object()(critical[s].x, critical[s + 1].x);
    std::vector<std::pair<Real1, AK::Multiplicity_type>> roots;
    ak.solve_1_object()(restrict_to(p, 0, x0), std::back_inserter(roots));
    arcs[s] = static_cast<int>(roots.size());
    if (ca.status_line_at_exact_x(x0).number_of_events() != arcs[s]) return inconsistent("arc count mismatch");
    lo_in[s] = hi_in[s] = 0;
    for (const auto& r : roots) {
      if (r.second != 1) return inconsistent("multiple root at a non-critical x");
      const auto a = cmp1(r.first, ymin), c = cmp1(r.first, ymax);
      if (a == CGAL::EQUAL || c == CGAL::EQUAL) return inconsistent("side crossing inside a slab");
      lo_in[s] += a == CGAL::SMALLER;
      hi_in[s] += c == CGAL::SMALLER;
    }
    first_arc[s + 1] = first_arc[s] + arcs[s];
  }
  auto inside = [&](int s, int k) { return k >= lo_in[s] && k < hi_in[s]; };
  UnionFind uf(first_arc[slabs]);
  std::vector<bool> touches(first_arc[slabs], false);

  for (int k = lo_in[0]; k < hi_in[0]; ++k) touches[first_arc[0] + k] = true, ++ref.topo.boundary;
  for (int k = lo_in[slabs - 1]; k < hi_in[slabs - 1]; ++k)
    touches[first_arc[slabs - 1] + k] = true, ++ref.topo.boundary;
  for (int l = 1; l < slabs; ++l) {
    const int L = l - 1, R = l;  // slabs left and right of the line
    if (critical[l].event < 0) {
      // Not an event: each arc goes straight through; exactly one of them crosses the side.
      if (arcs[L] != arcs[R]) return inconsistent("arc count changes at a non-event");
      int crossings = 0;
      for (int k = 0; k < arcs[L]; ++k) {
        const bool a = inside(L, k), c = inside(R, k);
        if (a && c) uf.join(first_arc[L] + k, first_arc[R] + k);
        if (a != c) touches[first_arc[a ? L : R] + k] = true, ++crossings;
      }
      if (crossings != 1) return inconsistent("a side root without exactly one crossing");
      ref.topo.boundary += crossings;
      continue;
    }
    const auto& line = ca.status_line_at_event(critical[l].event);
    int kl = line.number_of_branches_approaching_minus_infinity().first;
    int kr = line.number_of_branches_approaching_minus_infinity().second;
    for (int k = 0; k < kl; ++k)
      if (inside(L, k)) return inconsistent("an asymptotic arc inside");
    for (int k = 0; k < kr; ++k)
      if (inside(R, k)) return inconsistent("an asymptotic arc inside");
    for (int j = 0; j < line.number_of_events(); ++j) {
      const auto br = line.number_of_incident_branches(j);
      std::vector<int> ids;
      int in = 0;
      for (int k = kl; k < kl + br.first; ++k) ids.push_back(first_arc[L] + k), in += inside(L, k);
      for (int k = kr; k < kr + br.second; ++k) ids.push_back(first_arc[R] + k), in += inside(R, k);
      kl += br.first;
      kr += br.second;
      if (in != 0 && in != static_cast<int>(ids.size())) return inconsistent("an event point on a side");
      if (in != 0)
        for (int id : ids) uf.join(id, ids.front());
    }
    if (kl + line.number_of_branches_approaching_plus_infinity().first != arcs[L] ||
        kr + line.number_of_branches_approaching_plus_infinity().second != arcs[R])
      return inconsistent("branch counts do not match the arcs");
  }
  std::map<int, bool> comp;  // root -> touches the boundary
  for (int s = 0; s < slabs; ++s)
    for (int k = lo_in[s]; k < hi_in[s]; ++k) {
      const int id = first_arc[s] + k;
      comp[uf.find(id)] = comp[uf.find(id)] || touches[id];
    }
  ref.topo.components = static_cast<int>(comp.size());
  for (const auto& [root, t] : comp) ref.topo.loops += !t;
  if (ref.topo.boundary != 2 * (ref.topo.components - ref.topo.loops))
    ref.error = "an arc component without two ends on the boundary";
  return ref;
}

// ------------------------------------------------------------------------------------------
// kcontact's side

struct Stats {
  int compared = 0;
  double seconds = 0;
  double max_seconds = 0;
};

/// kcontact's answer on the same polynomial and box; checks the contract on the way.
Topology kcontact_topology(const Poly& p, const Box& b, Stats& stats) {
  kc::PolySystem<Rational> sys;
  sys.names = {"x", "y"};
  sys.box = {{b.xmin.rational(), b.xmax.rational()}, {b.ymin.rational(), b.ymax.rational()}};
  std::vector<kc::MonomialTerm<Rational>> terms;
  for (int i = 0; i <= kMaxDeg; ++i)
    for (int j = 0; j <= kMaxDeg; ++j)
      if (p.c[i][j] != 0) terms.push_back({{i, j}, Rational(p.c[i][j])});
  sys.equations.push_back(kc::BernsteinPoly<Rational>::from_monomials({0, 1}, sys.box, terms));
  kc::CurveSolverOptions options;
  options.time_limit_seconds = 120;  // a hang becomes a Budget failure
  const auto t0 = std::chrono::steady_clock::now();
  const kc::CurveSolveResult r = kc::solve_curve<kc::Interval>(sys.cast<kc::Interval>(), options);
  const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  stats.seconds += sec;
  stats.max_seconds = std::max(stats.max_seconds, sec);

  EXPECT_EQ(r.status, kc::CurveStatus::Complete) << kc::to_string(r.status) << " after " << r.stats.boxes << " boxes";
  EXPECT_TRUE(r.certified_kernel);
  const double wx = b.xmax.to_double() - b.xmin.to_double(), wy = b.ymax.to_double() - b.ymin.to_double();
  const double tx = 1e-12 * wx, ty = 1e-12 * wy;
  const double tol = 1e-10 * static_cast<double>(p.max_abs());
  Topology t;
  UnionFind uf(static_cast<int>(r.vertices.size()));
  int free_loops = 0;  // closed edges without a vertex
  for (std::size_t e = 0; e < r.edges.size(); ++e) {
    const kc::CurveEdge& edge = r.edges[e];
    EXPECT_TRUE(edge.certified) << "edge " << e << ": " << edge.reason;
    t.loops += edge.closed;
    if (edge.from >= 0 && edge.to >= 0)
      uf.join(edge.from, edge.to);
    else if (edge.closed && edge.from < 0 && edge.to < 0)
      ++free_loops;
    EXPECT_FALSE(edge.samples.empty()) << "edge " << e;
    int bad = 0;
    for (const auto& s : edge.samples) {
      if (s.size() != 2) {
        ++bad;
        continue;
      }
      const bool in_box = s[0] >= b.xmin.to_double() - tx && s[0] <= b.xmax.to_double() + tx &&
                          s[1] >= b.ymin.to_double() - ty && s[1] <= b.ymax.to_double() + ty;
      const double res = p.eval(s[0], s[1]);
      if (!in_box || !(std::abs(res) <= tol)) {
        if (bad++ < 3)
          ADD_FAILURE() << "edge " << e << ": sample (" << s[0] << ", " << s[1] << ") " << (in_box ? "" : "outside B ")
                        << "|f| = " << std::abs(res) << " (bound " << tol << ")";
      }
    }
    EXPECT_EQ(bad, 0) << "edge " << e << ": " << bad << " bad samples of " << edge.samples.size();
  }
  for (std::size_t v = 0; v < r.vertices.size(); ++v) {
    const kc::CurveVertex& vx = r.vertices[v];
    EXPECT_TRUE(vx.kind == kc::CurveVertexKind::DomainBoundary || vx.kind == kc::CurveVertexKind::LoopPoint)
        << "vertex " << v << " is " << kc::to_string(vx.kind) << " near ("
        << (vx.point.size() == 2 ? std::to_string(vx.point[0]) + ", " + std::to_string(vx.point[1]) : std::string("?"))
        << "): " << vx.reason;
    if (vx.kind == kc::CurveVertexKind::DomainBoundary) {
      ++t.boundary;
      EXPECT_TRUE(vx.certified) << "vertex " << v << ": " << vx.reason;
    }
  }
  std::vector<bool> root(r.vertices.size(), false);
  for (std::size_t v = 0; v < r.vertices.size(); ++v) root[uf.find(static_cast<int>(v))] = true;
  t.components = free_loops + static_cast<int>(std::count(root.begin(), root.end(), true));
  ++stats.compared;
  return t;
}

void expect_same(const Topology& cgal, const Topology& kcontact) {
  EXPECT_EQ(kcontact.boundary, cgal.boundary) << "boundary points: kcontact " << kcontact.str() << "; CGAL " << cgal.str();
  EXPECT_EQ(kcontact.components, cgal.components) << "components: kcontact " << kcontact.str() << "; CGAL " << cgal.str();
  EXPECT_EQ(kcontact.loops, cgal.loops) << "loops: kcontact " << kcontact.str() << "; CGAL " << cgal.str();
}

/// Runs kcontact (an exception is a failure of this sample, with its trace).
void compare(const Poly& p, const Box& b, const Topology& reference, Stats& stats) {
  try {
    expect_same(reference, kcontact_topology(p, b, stats));
  } catch (const std::exception& e) {
    ADD_FAILURE() << "solve_curve threw: " << e.what();
  }
}

// ------------------------------------------------------------------------------------------
// Random samples

long uniform(std::mt19937_64& rng, long lo, long hi) { return std::uniform_int_distribution<long>(lo, hi)(rng); }
long nonzero(std::mt19937_64& rng, long r) {
  const long v = uniform(rng, 1, r);
  return uniform(rng, 0, 1) ? v : -v;
}

/// p (4x - a)^2 + s (4x - a)(4y - b) + q (4y - b)^2 - r: an ellipse centred at (a/4, b/4).
Poly random_ellipse(std::mt19937_64& rng) {
  Poly u, v;  // 4x - a, 4y - b
  u.c[1][0] = 4, u.c[0][0] = -uniform(rng, -3, 3);
  v.c[0][1] = 4, v.c[0][0] = -uniform(rng, -3, 3);
  const long p = uniform(rng, 1, 3), q = uniform(rng, 1, 3), s = uniform(rng, -1, 1), r = uniform(rng, 1, 10);
  Poly e = u * u, uv = u * v, vv = v * v;
  for (int i = 0; i <= kMaxDeg; ++i)
    for (int j = 0; j <= kMaxDeg; ++j) e.c[i][j] = p * e.c[i][j] + s * uv.c[i][j] + q * vv.c[i][j];
  e.c[0][0] -= r;
  return e;
}

/// Families by seed: dense random of degree 2, 3, 4; two perturbed ellipses (4); an ellipse
/// times a line, perturbed (3); one ellipse (2).
Poly random_poly(std::mt19937_64& rng, int family) {
  Poly f;
  if (family <= 2) {
    const int d = family + 2;
    for (int i = 0; i <= d; ++i)
      for (int j = 0; i + j <= d; ++j) f.c[i][j] = uniform(rng, -6, 6);
    f.c[0][d] = nonzero(rng, 6);  // the leading coefficient in y: a nonzero constant
  } else if (family == 3) {
    f = random_ellipse(rng) * random_ellipse(rng);
    f.c[0][0] += nonzero(rng, 12);
  } else if (family == 4) {
    Poly line;
    line.c[1][0] = uniform(rng, -4, 4), line.c[0][1] = nonzero(rng, 4), line.c[0][0] = uniform(rng, -4, 4);
    f = random_ellipse(rng) * line;
    f.c[0][0] += nonzero(rng, 6);
  } else {
    f = random_ellipse(rng);
  }
  return f;
}

Box random_box(std::mt19937_64& rng) {
  const long dx = uniform(rng, 7, 9), dy = uniform(rng, 7, 9);
  return Box{{-uniform(rng, 4, 12), dx}, {uniform(rng, 4, 12), dx}, {-uniform(rng, 4, 12), dy}, {uniform(rng, 4, 12), dy}};
}

Poly from_terms(std::initializer_list<std::array<long, 3>> terms) {  // {i, j, c}: c x^i y^j
  Poly p;
  for (const auto& t : terms) p.c[t[0]][t[1]] += t[2];
  return p;
}

const Box kUnitBox{{-1, 1}, {1, 1}, {-1, 1}, {1, 1}};

}  // namespace

// The reference on curves whose topology is known by hand, including the rejections.
TEST(CurveVsCgal, ReferenceOnKnownCurves) {
  AK ak;
  struct Case {
    const char* name;
    Poly f;
    Box box;
    Topology expected;
  };
  const Case cases[] = {
      {"circle x^2 + y^2 = 1 around a vertical tangent", from_terms({{2, 0, 1}, {0, 2, 1}, {0, 0, -1}}),
       Box{{-1, 2}, {2, 1}, {-1, 3}, {2, 1}}, {2, 1, 0}},
      {"ellipse through all four sides", from_terms({{2, 0, 1}, {0, 2, 4}, {0, 0, -2}}), kUnitBox, {4, 2, 0}},
      {"circle x^2 + y^2 = 1/4 off centre, one loop", from_terms({{2, 0, 4}, {1, 0, -4}, {0, 2, 4}}),
       Box{{-1, 1}, {2, 1}, {-1, 1}, {1, 1}}, {0, 1, 1}},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(std::string(c.name) + ": f = " + c.f.str() + " on " + c.box.str());
    const Reference r = cgal_topology(ak, c.f, c.box);
    EXPECT_EQ(r.rejected, "");
    EXPECT_EQ(r.error, "");
    EXPECT_EQ(r.topo.boundary, c.expected.boundary) << r.topo.str();
    EXPECT_EQ(r.topo.components, c.expected.components) << r.topo.str();
    EXPECT_EQ(r.topo.loops, c.expected.loops) << r.topo.str();
  }
  struct Degenerate {
    const char* name;
    Poly f;
    Box box;
    const char* why;
  };
  const Degenerate degenerate[] = {
      {"circle tangent to the sides", from_terms({{2, 0, 1}, {0, 2, 1}, {0, 0, -1}}), kUnitBox, "tangent to a horizontal side"},
      {"circle through the corners", from_terms({{2, 0, 1}, {0, 2, 1}, {0, 0, -2}}), kUnitBox, "curve through a corner"},
      {"lemniscate (node at the origin)", from_terms({{4, 0, 1}, {2, 2, 2}, {0, 4, 1}, {2, 0, -1}, {0, 2, 1}}), kUnitBox,
       "singular point in or near the box"},
      {"hyperbola xy = 1/4", from_terms({{1, 1, 4}, {0, 0, -1}}), kUnitBox, "leading coefficient in y not constant"},
      {"vertical tangent on a side", from_terms({{2, 0, 4}, {0, 2, 4}, {0, 0, -1}}), Box{{-1, 2}, {1, 1}, {-1, 1}, {1, 1}},
       "event on a vertical side"},
      {"double circle", from_terms({{2, 0, 4}, {0, 2, 4}, {0, 0, -1}}) * from_terms({{2, 0, 4}, {0, 2, 4}, {0, 0, -1}}),
       kUnitBox, "not square-free"},
  };
  for (const auto& c : degenerate) {
    SCOPED_TRACE(std::string(c.name) + ": f = " + c.f.str() + " on " + c.box.str());
    const Reference r = cgal_topology(ak, c.f, c.box);
    EXPECT_EQ(r.rejected, c.why);
    EXPECT_EQ(r.error, "");
  }
}

// The cases of the brief, by CGAL and by kcontact.
TEST(CurveVsCgal, HandMadeCurves) {
  AK ak;
  Stats stats;
  struct Case {
    const char* name;
    Poly f;
    Box box;
    Topology expected;
  };
  const Poly e1 = from_terms({{2, 0, 16}, {1, 0, -16}, {0, 2, 64}, {0, 0, 3}});  // centre (1/2, 0), axes 1/4, 1/8
  const Poly e2 = from_terms({{2, 0, 16}, {1, 0, 16}, {0, 2, 64}, {0, 0, 3}});   // centre (-1/2, 0)
  const Case cases[] = {
      {"circle x^2 + y^2 = 1/4", from_terms({{2, 0, 4}, {0, 2, 4}, {0, 0, -1}}), kUnitBox, {0, 1, 1}},
      {"two disjoint ellipses", e1 * e2, kUnitBox, {0, 2, 2}},
      {"parabola y = 2x^2 - 1/2 through the top side", from_terms({{0, 1, 2}, {2, 0, -4}, {0, 0, 1}}), kUnitBox, {2, 1, 0}},
      {"cubic 40y^3 - 10y = x: three branches across", from_terms({{0, 3, 40}, {0, 1, -10}, {1, 0, -1}}), kUnitBox,
       {6, 3, 0}},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(std::string(c.name) + ": f = " + c.f.str() + " on " + c.box.str());
    const Reference r = cgal_topology(ak, c.f, c.box);
    ASSERT_EQ(r.rejected, "");
    ASSERT_EQ(r.error, "");
    expect_same(c.expected, r.topo);  // CGAL's reference is right on these
    compare(c.f, c.box, r.topo, stats);
  }
}

// Random curves of degree 2, 3, 4 on random rational boxes (deterministic: seeds 1..kSeeds).
TEST(CurveVsCgal, RandomCurves) {
  constexpr int kSeeds = 200;
  AK ak;
  Stats stats;
  std::map<std::string, int> rejected;
  Topology total;
  int nonempty = 0;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    std::mt19937_64 rng(static_cast<std::uint64_t>(seed));
    const int family = seed % 6;
    const Poly f = random_poly(rng, family);
    const Box box = random_box(rng);
    SCOPED_TRACE("seed " + std::to_string(seed) + " (family " + std::to_string(family) + "): f = " + f.str() + " on " +
                 box.str());
    const Reference r = cgal_topology(ak, f, box);
    if (!r.error.empty()) {
      ADD_FAILURE() << "CGAL reference inconsistent: " << r.error;
      continue;
    }
    if (!r.rejected.empty()) {
      ++rejected[r.rejected];
      continue;
    }
    total.boundary += r.topo.boundary, total.components += r.topo.components, total.loops += r.topo.loops;
    nonempty += r.topo.components > 0;
    compare(f, box, r.topo, stats);
  }
  std::printf("[ curve-cgal ] %d of %d samples compared (%d non-empty; %d boundary points, %d components, %d loops); "
              "kcontact %.2f s (max %.2f s per sample)\n",
              stats.compared, kSeeds, nonempty, total.boundary, total.components, total.loops, stats.seconds,
              stats.max_seconds);
  for (const auto& [why, n] : rejected) std::printf("[ curve-cgal ]   rejected %d: %s\n", n, why.c_str());
  EXPECT_GE(stats.compared, 40);
  EXPECT_GE(nonempty, 30);
  EXPECT_GE(total.loops, 5) << "the samples should include closed loops";
}
