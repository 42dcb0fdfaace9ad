// Zero-dimensional solver: planted roots (known exactly), tangential and double roots, roots on
// split planes and box corners, the float/interval/mpfr/exact kernels against each other, and
// an exact re-check of every Krawczyk claim.
#include <gtest/gtest.h>

#include <rapidcheck.h>

#include <algorithm>
#include <array>
#include <cfenv>
#include <random>

#include "kcontact/solver/zero_dim_solver.hpp"
#include "test_support.hpp"

namespace {

using kc::BernsteinPoly;
using kc::PolySystem;
using kc::Rational;
using kc::RootStatus;
using P = BernsteinPoly<Rational>;

P var(int i, const PolySystem<Rational>& s) { return P::variable(i, s.box[i].first, s.box[i].second); }
P cst(const Rational& c) { return P::constant(c); }

PolySystem<Rational> unit_box(int n, Rational lo = Rational(0), Rational hi = Rational(1)) {
  PolySystem<Rational> s;
  for (int i = 0; i < n; ++i) {
    s.names.push_back("x" + std::to_string(i));
    s.box.push_back({lo, hi});
  }
  return s;
}

bool box_contains(const kc::RootBox& rb, const std::vector<Rational>& p) {
  for (std::size_t j = 0; j < p.size(); ++j)
    if (p[j] < Rational(rb.box[j][0]) || p[j] > Rational(rb.box[j][1])) return false;
  return true;
}

Rational random_rational(std::mt19937_64& rng, long lo_num, long hi_num, long den) {
  std::uniform_int_distribution<long> d(lo_num, hi_num);
  return Rational(d(rng), den);
}

// Exact rational interval arithmetic, independent of the solver, to re-check Krawczyk claims.
struct RI {
  Rational lo, hi;
};
RI operator+(const RI& a, const RI& b) { return {a.lo + b.lo, a.hi + b.hi}; }
RI operator-(const RI& a, const RI& b) { return {a.lo - b.hi, a.hi - b.lo}; }
RI operator*(const RI& a, const RI& b) {
  Rational c[4] = {a.lo * b.lo, a.lo * b.hi, a.hi * b.lo, a.hi * b.hi};
  return {std::min({c[0], c[1], c[2], c[3]}), std::max({c[0], c[1], c[2], c[3]})};
}

// Y = M^-1 by Gauss-Jordan in double (any Y works for the Krawczyk theorem); false if singular.
bool inverse_double(std::vector<std::vector<double>> A, std::vector<std::vector<double>>& Y) {
  const int n = static_cast<int>(A.size());
  Y.assign(n, std::vector<double>(n, 0.0));
  for (int i = 0; i < n; ++i) Y[i][i] = 1;
  for (int col = 0; col < n; ++col) {
    int piv = col;
    for (int r = col; r < n; ++r)
      if (std::abs(A[r][col]) > std::abs(A[piv][col])) piv = r;
    if (A[piv][col] == 0) return false;
    std::swap(A[piv], A[col]);
    std::swap(Y[piv], Y[col]);
    double d = A[col][col];
    for (int k = 0; k < n; ++k) A[col][k] /= d, Y[col][k] /= d;
    for (int r = 0; r < n; ++r) {
      if (r == col) continue;
      double f = A[r][col];
      for (int k = 0; k < n; ++k) A[r][k] -= f * A[col][k], Y[r][k] -= f * Y[col][k];
    }
  }
  return true;
}

// Krawczyk in exact arithmetic on box z (Y: any matrix, here the inverse of J at the centre in
// double): true when K(z) is inside int(z), i.e. z holds exactly one root.
bool exact_krawczyk_unique(const PolySystem<Rational>& sys, const std::vector<std::pair<Rational, Rational>>& z) {
  const int n = sys.num_unknowns();
  std::vector<Rational> c(n);
  for (int j = 0; j < n; ++j) c[j] = (z[j].first + z[j].second) / Rational(2);
  std::vector<Rational> fc(n);
  std::vector<std::vector<RI>> J(n, std::vector<RI>(n, RI{Rational(0), Rational(0)}));
  std::vector<std::vector<double>> M(n, std::vector<double>(n, 0.0));
  for (int i = 0; i < n; ++i) {
    P e = sys.equations[i].restrict_to_box(z);
    fc[i] = e.evaluate(c);
    for (int j = 0; j < n; ++j) {
      if (!e.depends_on(j)) continue;
      P d = e.derivative(j);
      Rational lo = d.coefficients()[0], hi = lo;
      for (const auto& v : d.coefficients()) lo = std::min(lo, v), hi = std::max(hi, v);
      J[i][j] = {lo, hi};
      M[i][j] = ((lo + hi) / Rational(2)).to_double();
    }
  }
  std::vector<std::vector<double>> Y;
  if (!inverse_double(M, Y)) return false;
  for (int j = 0; j < n; ++j) {
    RI acc{c[j], c[j]};
    for (int i = 0; i < n; ++i) {
      Rational t = Rational(Y[j][i]) * fc[i];
      acc = acc - RI{t, t};
    }
    for (int k = 0; k < n; ++k) {
      RI a{Rational(j == k ? 1 : 0), Rational(j == k ? 1 : 0)};
      for (int i = 0; i < n; ++i) {
        Rational y(Y[j][i]);
        a = a - RI{y, y} * J[i][k];
      }
      acc = acc + a * RI{z[k].first - c[k], z[k].second - c[k]};
    }
    if (!(acc.lo > z[j].first && acc.hi < z[j].second)) return false;
  }
  return true;
}

// Planted system: g_i = (x_i - r_i)(x_i - r'_i), f = A g with A invertible (dense for small n,
// three entries per row otherwise). Roots in the box: every choice of r_i / r'_i inside it.
struct Planted {
  PolySystem<Rational> sys;
  std::vector<std::vector<Rational>> roots;
};

Planted planted_products(int n, int inside_pairs, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  Planted p{unit_box(n), {}};
  std::vector<std::vector<Rational>> choices(n);
  std::vector<P> g;
  for (int i = 0; i < n; ++i) {
    Rational r = random_rational(rng, 3, 94, 97);
    Rational r2 = i < inside_pairs ? random_rational(rng, 3, 94, 97) : random_rational(rng, 120, 300, 97);
    if (r2 == r) r2 = r + Rational(1, 97);
    choices[i].push_back(r);
    if (i < inside_pairs) choices[i].push_back(r2);
    g.push_back((var(i, p.sys) - cst(r)) * (var(i, p.sys) - cst(r2)));
  }
  // A = L U with unit triangular random factors: invertible by construction.
  std::vector<std::vector<Rational>> A(n, std::vector<Rational>(n, Rational(0)));
  std::uniform_int_distribution<int> coef(-3, 3);
  const bool dense = n <= 5;
  for (int i = 0; i < n; ++i) {
    A[i][i] = Rational(1);
    for (int j = 0; j < n; ++j) {
      if (j == i) continue;
      bool band = (j == (i + 1) % n) || (j == (i + 2) % n);
      if (dense || band) A[i][j] = Rational(coef(rng), 4);
    }
    // strict diagonal dominance keeps A invertible
    Rational s(0);
    for (int j = 0; j < n; ++j)
      if (j != i) s += kc::abs(A[i][j]);
    A[i][i] = s + Rational(1);
  }
  for (int i = 0; i < n; ++i) {
    P f = cst(Rational(0));
    for (int j = 0; j < n; ++j)
      if (!A[i][j].is_zero()) f = f + g[j].scale(A[i][j]);
    p.sys.equations.push_back(f);
  }
  // all combinations
  p.roots = {{}};
  for (int i = 0; i < n; ++i) {
    std::vector<std::vector<Rational>> next;
    for (const auto& pre : p.roots)
      for (const auto& c : choices[i]) {
        auto v = pre;
        v.push_back(c);
        next.push_back(v);
      }
    p.roots = next;
  }
  return p;
}

template <class T>
void expect_planted_found(const Planted& p, const kc::SolveResult& r, const std::string& ctx, double value_tol = 1e-12) {
  const RootStatus want = kc::ScalarTraits<T>::certified ? RootStatus::CertifiedUnique : RootStatus::Unique;
  EXPECT_EQ(r.status, kc::SolveStatus::Complete) << ctx;
  ASSERT_EQ(r.roots.size(), p.roots.size()) << ctx;
  for (const auto& root : p.roots) {
    int hits = 0;
    // Certified kernels: the exact root lies in the box. The float build makes no such claim:
    // its boxes are matched by distance.
    auto near = [&](const kc::RootBox& rb) {
      if constexpr (kc::ScalarTraits<T>::certified) {
        return box_contains(rb, root);
      } else {
        for (std::size_t j = 0; j < root.size(); ++j)
          if (std::abs(rb.value[j] - root[j].to_double()) > 1e-10) return false;
        return true;
      }
    };
    for (const auto& rb : r.roots)
      if (near(rb)) {
        ++hits;
        EXPECT_EQ(rb.status, want) << ctx << " " << rb.reason;
        for (std::size_t j = 0; j < root.size(); ++j) EXPECT_NEAR(rb.value[j], root[j].to_double(), value_tol) << ctx;
      }
    EXPECT_EQ(hits, 1) << ctx << ": a planted root must lie in exactly one box";
  }
}

}  // namespace

TEST(ZeroDimSolver, PlantedProductsAllKernels) {
  for (int n = 2; n <= 4; ++n) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      Planted p = planted_products(n, std::min(n, 2), 1000 * n + seed);
      std::string ctx = "n=" + std::to_string(n) + " seed=" + std::to_string(1000 * n + seed);
      expect_planted_found<kc::Interval>(p, kc::solve_zero_dim(p.sys.cast<kc::Interval>()), ctx + " interval");
      expect_planted_found<double>(p, kc::solve_zero_dim(p.sys.cast<double>()), ctx + " float");
      expect_planted_found<kc::MpfrInterval>(p, kc::solve_zero_dim(p.sys.cast<kc::MpfrInterval>()), ctx + " mpfr");
      if (n <= 3) expect_planted_found<Rational>(p, kc::solve_zero_dim(p.sys), ctx + " exact");
    }
  }
}

TEST(ZeroDimSolver, PlantedProductsUpToTenUnknowns) {
  for (int n : {5, 6, 7, 8, 10}) {
    Planted p = planted_products(n, 1, 77 + n);
    std::string ctx = "n=" + std::to_string(n) + " seed=" + std::to_string(77 + n);
    kc::SolveResult r = kc::solve_zero_dim(p.sys.cast<kc::Interval>());
    expect_planted_found<kc::Interval>(p, r, ctx);
  }
}

TEST(ZeroDimSolver, KrawczykClaimsRecheckedExactly) {
  // Random quadratic systems through a chosen rational point (other roots unknown): the planted
  // point is found, and every certified box passes an exact Krawczyk test on its inflation.
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    std::mt19937_64 rng(seed);
    const int n = 2 + static_cast<int>(seed % 2);
    PolySystem<Rational> sys = unit_box(n);
    std::vector<Rational> pt(n);
    for (int j = 0; j < n; ++j) pt[j] = random_rational(rng, 5, 90, 97);
    for (int i = 0; i < n; ++i) {
      P f = cst(Rational(0));
      for (int j = 0; j < n; ++j) {
        f = f + (var(j, sys) - cst(pt[j])).scale(random_rational(rng, -8, 8, 3) + Rational(i == j ? 5 : 0));
        for (int k = j; k < n; ++k)
          f = f + ((var(j, sys) - cst(pt[j])) * (var(k, sys) - cst(pt[k]))).scale(random_rational(rng, -6, 6, 2));
      }
      sys.equations.push_back(f);
    }
    kc::SolveResult r = kc::solve_zero_dim(sys.cast<kc::Interval>());
    int hits = 0;
    for (const auto& rb : r.roots) {
      if (box_contains(rb, pt)) ++hits;
      if (rb.status != RootStatus::CertifiedUnique) continue;
      std::vector<std::pair<Rational, Rational>> z(n);
      for (int j = 0; j < n; ++j) {
        Rational lo(rb.box[j][0]), hi(rb.box[j][1]);
        Rational w = (hi - lo) + Rational(1, 1L << 40);
        z[j] = {lo - w, hi + w};
      }
      EXPECT_TRUE(exact_krawczyk_unique(sys, z)) << "seed " << seed << ": certified box fails the exact re-check";
    }
    EXPECT_EQ(hits, 1) << "seed " << seed;
  }
}

TEST(ZeroDimSolver, DoubleRootIsUnresolvedNeverTwoUniqueRoots) {
  // x^2 - 2/3 x... : (x - 1/3)^2 = 0 tangent, y - 1/2 = 0.
  PolySystem<Rational> sys = unit_box(2);
  sys.equations.push_back((var(0, sys) - cst(Rational(1, 3))) * (var(0, sys) - cst(Rational(1, 3))));
  sys.equations.push_back(var(1, sys) - cst(Rational(1, 2)) + var(0, sys).scale(Rational(1, 5)));
  for (int pass = 0; pass < 2; ++pass) {
    kc::SolveResult r = pass == 0 ? kc::solve_zero_dim(sys.cast<kc::Interval>()) : kc::solve_zero_dim(sys);
    ASSERT_EQ(r.roots.size(), 1u);
    EXPECT_EQ(r.roots[0].status, RootStatus::Unresolved);
    EXPECT_TRUE(box_contains(r.roots[0], {Rational(1, 3), Rational(1, 2) - Rational(1, 15)}));
  }
}

TEST(ZeroDimSolver, TangentialCurveIntersectionIsUnresolved) {
  // Circle x^2 + y^2 = 1/4 (centred at 1/2,1/2 shifted) touching the line y = 1/2 + 1/2... use
  // (x-1/2)^2 + (y-1/2)^2 - 1/16 = 0 and y - 3/4 = 0: tangent at (1/2, 3/4).
  PolySystem<Rational> sys = unit_box(2);
  P dx = var(0, sys) - cst(Rational(1, 2)), dy = var(1, sys) - cst(Rational(1, 2));
  sys.equations.push_back(dx * dx + dy * dy - cst(Rational(1, 16)));
  sys.equations.push_back(var(1, sys) - cst(Rational(3, 4)));
  kc::SolveResult r = kc::solve_zero_dim(sys.cast<kc::Interval>());
  ASSERT_EQ(r.roots.size(), 1u);
  EXPECT_EQ(r.roots[0].status, RootStatus::Unresolved);
  EXPECT_TRUE(box_contains(r.roots[0], {Rational(1, 2), Rational(3, 4)}));
}

TEST(ZeroDimSolver, RootOnTheFirstSplitPlaneAndAtACorner) {
  // Two roots, (1/2, 1/3 + 1/10) and (1/4, 1/3 + 1/20), so that the whole box cannot be certified
  // and x is split first at 1/2: one root lies exactly on that plane. Without clipping, the first
  // split is at the centre; the test checks that premise.
  PolySystem<Rational> sys = unit_box(2);
  P x = var(0, sys), y = var(1, sys);
  P g0 = (x - cst(Rational(1, 2))) * (x - cst(Rational(1, 4)));
  P g1 = y - cst(Rational(1, 3)) - x.scale(Rational(1, 5));
  sys.equations.push_back(g0.scale(Rational(2)) + g1.scale(Rational(1, 3)));
  sys.equations.push_back(g1.scale(Rational(3)) - g0.scale(Rational(1, 2)));
  kc::SolverOptions opt;
  opt.domain_reduction = false;
  for (int pass = 0; pass < 2; ++pass) {
    kc::SolveResult r = pass == 0 ? kc::solve_zero_dim(sys.cast<kc::Interval>(), opt) : kc::solve_zero_dim(sys.cast<kc::Interval>());
    if (pass == 0) {
      ASSERT_EQ(r.stats.first_split_var, 0);
      ASSERT_EQ(r.stats.first_split_at, 0.5);
    }
    ASSERT_EQ(r.roots.size(), 2u) << "pass " << pass;
    for (const auto& rb : r.roots) EXPECT_EQ(rb.status, RootStatus::CertifiedUnique) << rb.reason;
    EXPECT_TRUE(box_contains(r.roots[1], {Rational(1, 2), Rational(1, 3) + Rational(1, 10)}));
    EXPECT_TRUE(box_contains(r.roots[0], {Rational(1, 4), Rational(1, 3) + Rational(1, 20)}));
  }

  // Root at the corner (0, 0) of the box: found, never lost (it may be unresolved only because
  // rounding cannot tell whether it lies inside).
  PolySystem<Rational> c = unit_box(2);
  P u = var(0, c), v = var(1, c);
  c.equations.push_back(u + v.scale(Rational(2)) + u * v);
  c.equations.push_back(u.scale(Rational(3)) - v + v * v);
  for (int pass = 0; pass < 2; ++pass) {
    kc::SolveResult rc = pass == 0 ? kc::solve_zero_dim(c.cast<kc::Interval>()) : kc::solve_zero_dim(c);
    ASSERT_EQ(rc.roots.size(), 1u);
    EXPECT_TRUE(box_contains(rc.roots[0], {Rational(0), Rational(0)}));
    // The root is exactly representable, so the exact-zero test at the snapped corner proves it.
    EXPECT_EQ(rc.roots[0].status, RootStatus::CertifiedUnique) << rc.roots[0].reason;
  }
}

TEST(ZeroDimSolver, SideConditionsDiscardRoots) {
  PolySystem<Rational> sys = unit_box(2, Rational(-1), Rational(1));
  P x = var(0, sys), y = var(1, sys);
  sys.equations.push_back(x * x + y * y - cst(Rational(1, 2)));
  sys.equations.push_back(x - y);
  kc::SolveResult all = kc::solve_zero_dim(sys.cast<kc::Interval>());
  EXPECT_EQ(all.roots.size(), 2u);
  sys.conditions.push_back({x, 1});  // x > 0
  kc::SolveResult pos = kc::solve_zero_dim(sys.cast<kc::Interval>());
  ASSERT_EQ(pos.roots.size(), 1u);
  EXPECT_EQ(pos.roots[0].status, RootStatus::CertifiedUnique);
  EXPECT_NEAR(pos.roots[0].value[0], 0.5, 1e-14);
  EXPECT_GT(pos.stats.excluded_condition + pos.stats.excluded_range + pos.stats.excluded_krawczyk, 0u);
}

TEST(ZeroDimSolver, BudgetStopKeepsTheContract) {
  Planted p = planted_products(3, 3, 5);
  kc::SolverOptions opt;
  opt.max_boxes = 3;
  kc::SolveResult r = kc::solve_zero_dim(p.sys.cast<kc::Interval>(), opt);
  EXPECT_EQ(r.status, kc::SolveStatus::Budget);
  for (const auto& root : p.roots) {
    bool covered = false;
    for (const auto& rb : r.roots) covered = covered || box_contains(rb, root);
    EXPECT_TRUE(covered) << "a root outside every returned box after a budget stop";
  }
}

TEST(ZeroDimSolver, MpfrPolishGivesHundredBitValues) {
  // x^2 = 2, y = x/3 on [1, 2] x [0, 1].
  PolySystem<Rational> sys = unit_box(2);
  sys.box[0] = {Rational(1), Rational(2)};
  P x = var(0, sys), y = var(1, sys);
  sys.equations.push_back(x * x - cst(Rational(2)));
  sys.equations.push_back(y.scale(Rational(3)) - x);
  kc::SolverOptions opt;
  opt.polish_bits = 128;
  kc::SolveResult r = kc::solve_zero_dim(sys.cast<kc::Interval>(), opt);
  ASSERT_EQ(r.roots.size(), 1u);
  ASSERT_EQ(r.roots[0].value_mpfr.size(), 2u) << kc::to_string(r.roots[0].status) << " " << r.roots[0].reason << " " << r.roots[0].value[0];
  EXPECT_EQ(r.roots[0].value_mpfr[0].substr(0, 32), std::string("1.4142135623730950488016887242096").substr(0, 32));
}

TEST(ZeroDimSolver, RejectsNonSquareAndMismatchedSystems) {
  PolySystem<Rational> sys = unit_box(2);
  sys.equations.push_back(var(0, sys));
  EXPECT_THROW(kc::solve_zero_dim(sys), kc::DomainError);
  PolySystem<Rational> bad = unit_box(1);
  bad.equations.push_back(P::variable(0, Rational(0), Rational(2)));
  EXPECT_THROW(kc::solve_zero_dim(bad), kc::DomainError);
}
TEST(ZeroDimSolver, LeavesRoundingModeAndPrecisionUnchanged) {  // runs last
  EXPECT_EQ(std::fegetround(), FE_TONEAREST);
  EXPECT_EQ(kc::MpfrInterval::default_precision(), 128);
}

TEST(ZeroDimSolver, MpfrPolishUsesTheExactEquations) {
  // 10 x^2 = 2 (x = 1/sqrt(5)): 1/10 is not a double, so the interval coefficients alone cannot
  // give a 200-bit proof; the exact equations kept by cast() can.
  PolySystem<Rational> sys = unit_box(1);
  P x = var(0, sys);
  sys.equations.push_back(x * x - cst(Rational(1, 5)));
  kc::SolverOptions opt;
  opt.polish_bits = 200;
  kc::SolveResult r = kc::solve_zero_dim(sys.cast<kc::Interval>(), opt);
  ASSERT_EQ(r.roots.size(), 1u);
  ASSERT_EQ(r.roots[0].value_mpfr.size(), 1u) << r.roots[0].reason;
  // 1/sqrt(5) to 60 digits
  EXPECT_EQ(r.roots[0].value_mpfr[0].substr(0, 60), std::string("0.4472135954999579392818347337462552470881236719223051448541"));
}

TEST(ZeroDimSolver, DependentEquationsStopOnTheBudgetAndCoverTheCurve) {
  // f2 = 2 f1: the solution set is a circle, not points. The solver must stop (budget), cover
  // the circle with unresolved boxes, and never claim a root.
  PolySystem<Rational> sys = unit_box(2, Rational(-2), Rational(2));
  P x = var(0, sys), y = var(1, sys);
  P f = x * x + y * y - cst(Rational(1));
  sys.equations = {f, f.scale(Rational(2))};
  kc::SolverOptions opt;
  opt.max_boxes = 5000;
  kc::SolveResult r = kc::solve_zero_dim(sys.cast<kc::Interval>(), opt);
  EXPECT_EQ(r.status, kc::SolveStatus::Budget);
  for (const auto& rb : r.roots) EXPECT_EQ(rb.status, RootStatus::Unresolved);
  for (const auto& p : std::vector<std::vector<Rational>>{{Rational(1), Rational(0)}, {Rational(-3, 5), Rational(4, 5)}}) {
    bool covered = false;
    for (const auto& rb : r.roots) covered = covered || box_contains(rb, p);
    EXPECT_TRUE(covered);
  }
  // An equation that vanishes identically is refused up front.
  sys.equations = {f, cst(Rational(0))};
  EXPECT_THROW(kc::solve_zero_dim(sys), kc::DomainError);
}

TEST(ZeroDimSolver, RootsAreTightInEveryUnknownWhenOneIsFixedByItsOwnEquation) {
  // f1 = x^2 - 2/9 fixes x = sqrt(2)/3 alone; the coupled y and z must be tightened to rounding
  // width too. (The curve solver's face systems, with interval coefficients widened by
  // subdivision, made the uniqueness chain stop there and left wide point boxes:
  // ImplicitGraph.ADiscTouchingAWallAndABlob... is that case; these exact systems tighten either
  // way, so this test guards the property, not that case.)
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    std::mt19937_64 rng(seed);
    PolySystem<Rational> sys = unit_box(3);
    P x = var(0, sys), y = var(1, sys), z = var(2, sys);
    // y0, z0 rational; the other equations vanish at (sqrt(2)/3, y0, z0) and depend on x.
    const Rational y0 = random_rational(rng, 20, 80, 97), z0 = random_rational(rng, 20, 80, 89);
    const P dy = y - cst(y0), dz = z - cst(z0), e = x * x - cst(Rational(2, 9));
    sys.equations = {e,
                     dy.scale(random_rational(rng, 10, 30, 7)) + dz.scale(random_rational(rng, -9, 9, 5)) + dy * dz +
                         (e * z).scale(Rational(3)),
                     dy.scale(random_rational(rng, -9, 9, 4)) + dz.scale(random_rational(rng, 10, 30, 7)) + dz * dz -
                         (e * y).scale(Rational(5))};
    kc::SolveResult r = kc::solve_zero_dim(sys.cast<kc::Interval>());
    ASSERT_EQ(r.status, kc::SolveStatus::Complete) << "seed " << seed;
    ASSERT_FALSE(r.roots.empty()) << "seed " << seed;
    for (const auto& rb : r.roots) {
      ASSERT_EQ(rb.status, RootStatus::CertifiedUnique) << "seed " << seed;
      // x^2 = 2/9 exactly at the root: the box brackets it.
      const Rational xl(rb.box[0][0]), xh(rb.box[0][1]);
      EXPECT_TRUE(xl * xl <= Rational(2, 9) && Rational(2, 9) <= xh * xh) << "seed " << seed;
      for (int j = 0; j < 3; ++j)
        EXPECT_LT(rb.box[j][1] - rb.box[j][0], 1e-12) << "seed " << seed << ", unknown " << j << ": ["
                                                       << rb.box[j][0] << ", " << rb.box[j][1] << "]";
    }
  }
}

namespace {

// Krawczyk in exact arithmetic on box z with each entry of I - Y J narrowed to its polynomial's
// Bernstein range (proofs/zero_dim_solver.md section 3): the derivatives of one column raised to
// common degrees and combined exactly. True when K(z) is inside int(z).
bool exact_polynomial_krawczyk_unique(const PolySystem<Rational>& sys, const std::vector<std::pair<Rational, Rational>>& z) {
  const int n = sys.num_unknowns();
  std::vector<Rational> c(n);
  for (int j = 0; j < n; ++j) c[j] = (z[j].first + z[j].second) / Rational(2);
  std::vector<P> eqs;
  for (const auto& e : sys.equations) eqs.push_back(e.restrict_to_box(z));
  std::vector<std::vector<double>> M(n, std::vector<double>(n, 0.0)), Y;
  std::vector<std::vector<P>> D(n, std::vector<P>(n));
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < n; ++k) {
      D[i][k] = eqs[i].depends_on(k) ? eqs[i].derivative(k) : cst(Rational(0));
      M[i][k] = D[i][k].evaluate(c).to_double();
    }
  if (!inverse_double(M, Y)) return false;
  for (int j = 0; j < n; ++j) {
    Rational lo = c[j], hi = c[j];
    for (int i = 0; i < n; ++i) {
      const Rational t = Rational(Y[j][i]) * eqs[i].evaluate(c);
      lo -= t;
      hi -= t;
    }
    for (int k = 0; k < n; ++k) {
      P g = cst(Rational(j == k ? 1 : 0));
      for (int i = 0; i < n; ++i) g = g - D[i][k].scale(Rational(Y[j][i]));
      const auto& cf = g.coefficients();
      const Rational alo = *std::min_element(cf.begin(), cf.end()), ahi = *std::max_element(cf.begin(), cf.end());
      const RI a = RI{alo, ahi} * RI{z[k].first - c[k], z[k].second - c[k]};
      lo += a.lo;
      hi += a.hi;
    }
    if (!(lo > z[j].first && hi < z[j].second)) return false;
  }
  return true;
}

// f1 = g = L1 L2 and f2 = g + eps h, h = L3 L4, for random lines L in (x, y): rows of the
// Jacobian that differ by O(eps), so J is ill-conditioned everywhere. With three unknowns also
// f3 = z - l(x, y) and a term b (z - l) in f2, which vanishes on the roots. The roots are the
// points L_a = L_b = 0 (a in {1, 2}, b in {3, 4}) inside the box (z = l there); `ok` is false
// when two lines are parallel, two roots are closer than 1/40, or a root lies within 1/40 of
// the box's boundary (such cases are not what this family tests).
struct NearlyDependent {
  Planted planted;
  bool ok = true;
};

NearlyDependent nearly_dependent(int n, const Rational& eps, const std::vector<std::array<Rational, 3>>& lines,
                                 const std::array<Rational, 3>& plane, const Rational& b) {
  NearlyDependent out{{unit_box(n), {}}, true};
  PolySystem<Rational>& sys = out.planted.sys;
  const P x = var(0, sys), y = var(1, sys);
  auto line = [&](const std::array<Rational, 3>& l) { return x.scale(l[0]) + y.scale(l[1]) + cst(l[2]); };
  const P g = line(lines[0]) * line(lines[1]), h = line(lines[2]) * line(lines[3]);
  if (n == 2) {
    sys.equations = {g, g + h.scale(eps)};
  } else {
    const P zl = var(2, sys) - x.scale(plane[0]) - y.scale(plane[1]) - cst(plane[2]);
    sys.equations = {g, g + h.scale(eps) + zl.scale(b), zl};
  }
  const Rational margin(1, 40);
  for (int a = 0; a < 2; ++a)
    for (int bb = 2; bb < 4; ++bb) {
      const auto& p = lines[a];
      const auto& q = lines[bb];
      const Rational det = p[0] * q[1] - p[1] * q[0];
      if (det.is_zero()) {
        out.ok = false;
        continue;
      }
      std::vector<Rational> r{(p[1] * q[2] - q[1] * p[2]) / det, (q[0] * p[2] - p[0] * q[2]) / det};
      if (n == 3) r.push_back(plane[0] * r[0] + plane[1] * r[1] + plane[2]);
      bool inside = true, near_boundary = false;
      for (const auto& v : r) {
        inside = inside && v > Rational(0) && v < Rational(1);
        near_boundary = near_boundary || (kc::abs(v) < margin) || (kc::abs(v - Rational(1)) < margin);
      }
      if (near_boundary) out.ok = false;
      if (!inside) continue;
      for (const auto& o : out.planted.roots) {
        Rational d(0);
        for (std::size_t j = 0; j < r.size(); ++j) d = std::max(d, kc::abs(o[j] - r[j]));
        if (d < margin) out.ok = false;
      }
      out.planted.roots.push_back(r);
    }
  return out;
}

void expect_claims_rechecked(const Planted& p, const kc::SolveResult& r, const std::string& ctx) {
  for (const auto& rb : r.roots) {
    if (rb.status != RootStatus::CertifiedUnique) continue;
    std::vector<std::pair<Rational, Rational>> z;
    for (const auto& b : rb.box) {
      const Rational lo(b[0]), hi(b[1]), w = (hi - lo) + Rational(1, 1L << 40);
      z.push_back({lo - w, hi + w});
    }
    EXPECT_TRUE(exact_krawczyk_unique(p.sys, z) || exact_polynomial_krawczyk_unique(p.sys, z))
        << ctx << ": a certified box fails both exact re-checks";
  }
}

}  // namespace

TEST(ZeroDimSolver, PolynomialKrawczykProvesRootsOfNearlyDependentEquations) {
  // Four roots where the rows of J differ by eps = 1/1024. The interval Krawczyk test (I - Y J(X)
  // with the interval J(X)) passes only in boxes about eps times the roots' spacing; narrowed to
  // the entries' polynomials it passes in boxes as wide as the interval test needs for a
  // well-conditioned system. Both prove the same four roots, the narrowed one in far fewer boxes.
  // x = 1/3 + y/5, x = 3/4 - y/6, y = 1/4 + x/7, y = 3/4 - x/5: four roots near (0.4 .. 0.7)^2.
  const std::vector<std::array<Rational, 3>> lines{{Rational(1), Rational(-1, 5), Rational(-1, 3)},
                                                    {Rational(1), Rational(1, 6), Rational(-3, 4)},
                                                    {Rational(-1, 7), Rational(1), Rational(-1, 4)},
                                                    {Rational(1, 5), Rational(1), Rational(-3, 4)}};
  for (int n = 2; n <= 3; ++n) {
    const NearlyDependent nd =
        nearly_dependent(n, Rational(1, 1L << 16), lines, {Rational(1, 3), Rational(1, 4), Rational(1, 5)}, Rational(1, 2));
    ASSERT_TRUE(nd.ok);
    ASSERT_EQ(nd.planted.roots.size(), 4u);
    kc::SolverOptions off;
    off.polynomial_krawczyk = false;
    const kc::SolveResult a = kc::solve_zero_dim(nd.planted.sys.cast<kc::Interval>(), off);
    const kc::SolveResult b = kc::solve_zero_dim(nd.planted.sys.cast<kc::Interval>());
    const kc::SolveResult e = kc::solve_zero_dim(nd.planted.sys);  // the exact kernel
    const std::string ctx = "n = " + std::to_string(n);
    // The values are Newton-polished in double: J's condition number (about 1/eps) times rounding.
    expect_planted_found<kc::Interval>(nd.planted, a, ctx + ", off", 1e-9);
    expect_planted_found<kc::Interval>(nd.planted, b, ctx + ", on", 1e-9);
    expect_planted_found<Rational>(nd.planted, e, ctx + ", exact kernel", 1e-9);
    expect_claims_rechecked(nd.planted, b, ctx);
    EXPECT_EQ(a.stats.krawczyk_polys_tried, 0u) << ctx;
    EXPECT_GT(b.stats.krawczyk_polys_decided, 0u) << ctx;
    EXPECT_LE(b.stats.krawczyk_polys_decided, b.stats.krawczyk_polys_tried) << ctx;
    EXPECT_LT(4 * b.stats.boxes, a.stats.boxes) << ctx << ": " << b.stats.boxes << " boxes on, " << a.stats.boxes << " off";
  }
}

TEST(ZeroDimSolverProperty, NearlyDependentEquationsKeepEveryClaim) {
  // Random lines, eps from 1/16 to 1/65536, two or three unknowns, the narrowed test on (the
  // default): every root is found, proved, and lies in exactly one box; each certified box holds
  // exactly one of the known roots and passes an exact re-check.
  kc::test::check_property("nearly dependent equations", 40, [] {
    auto r = [](int lo, int hi, long den) { return Rational(*rc::gen::inRange(lo, hi + 1), den); };
    std::vector<std::array<Rational, 3>> lines;
    for (int k = 0; k < 4; ++k) {
      // Through a random point of the box, with a random direction.
      const Rational px = r(1, 96, 97), py = r(1, 96, 97), a = r(-8, 8, 8), bb = r(-8, 8, 8);
      RC_PRE(!(a.is_zero() && bb.is_zero()));
      lines.push_back({a, bb, -(a * px + bb * py)});
    }
    const int n = *rc::gen::inRange(2, 4);
    const Rational eps(1, 1L << *rc::gen::inRange(4, 17));
    const NearlyDependent nd = nearly_dependent(n, eps, lines, {r(-4, 4, 8), r(-4, 4, 8), r(2, 6, 8)}, r(-4, 4, 4));
    RC_PRE(nd.ok);
    const kc::SolveResult res = kc::solve_zero_dim(nd.planted.sys.cast<kc::Interval>());
    RC_LOG() << "n " << n << ", eps " << eps.str() << ", " << nd.planted.roots.size() << " roots, " << res.stats.boxes
             << " boxes";
    RC_ASSERT(res.status == kc::SolveStatus::Complete);
    RC_ASSERT(res.roots.size() == nd.planted.roots.size());
    for (const auto& rb : res.roots) {
      RC_LOG() << kc::to_string(rb.status) << " " << rb.reason << "\n";
      int held = 0;
      for (const auto& root : nd.planted.roots) held += box_contains(rb, root) ? 1 : 0;
      RC_ASSERT(held == 1);
      RC_ASSERT(rb.status == RootStatus::CertifiedUnique);
    }
    expect_claims_rechecked(nd.planted, res, "property");
  });
}
