// Differential test: intersections of random cubic Bezier curve pairs by the certified solver
// against CGAL's algebraic kernel (Algebraic_kernel_d_2::Solve_2, exact). This is the only
// translation unit that includes CGAL's algebraic kernel (it takes ~20 s to compile).
#include <CGAL/Algebraic_kernel_d_2.h>
#include <CGAL/Gmpz.h>
#include <CGAL/Polynomial_traits_d.h>
#include <gtest/gtest.h>

#include <random>

#include "kcontact/solver/zero_dim_solver.hpp"

namespace {

using AK = CGAL::Algebraic_kernel_d_2<CGAL::Gmpz>;
using Poly2 = AK::Polynomial_2;
using PT = CGAL::Polynomial_traits_d<Poly2>;
using kc::Rational;

// Monomial coefficients (times 16^1 * 8, integer) of a cubic Bezier coordinate with control
// values b_k / 16: sum_k C(3,k) s^k (1-s)^(3-k) b_k, expanded independently of kcontact.
std::array<long, 4> bezier_to_monomial(const std::array<long, 4>& b) {
  // (1-s)^3 b0 + 3 s (1-s)^2 b1 + 3 s^2 (1-s) b2 + s^3 b3
  return {b[0], 3 * (b[1] - b[0]), 3 * (b[0] - 2 * b[1] + b[2]), b[3] - b[0] + 3 * (b[1] - b[2])};
}

}  // namespace

TEST(ZeroDimSolverVsCgal, RandomCubicBezierIntersections) {
  AK ak;
  int compared = 0, total_roots = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    std::mt19937_64 rng(seed);
    std::uniform_int_distribution<long> d(-16, 16);
    std::array<long, 4> px, py, qx, qy;
    for (int k = 0; k < 4; ++k) px[k] = d(rng), py[k] = d(rng), qx[k] = d(rng), qy[k] = d(rng);

    // kcontact: f = P(s) - Q(t), unknowns s (0) and t (1) on [0, 1]^2, Bernstein coefficients are
    // the control values directly.
    kc::PolySystem<Rational> sys;
    sys.names = {"s", "t"};
    sys.box = {{Rational(0), Rational(1)}, {Rational(0), Rational(1)}};
    auto curve = [](int var, const std::array<long, 4>& b) {
      std::vector<Rational> c;
      for (long v : b) c.push_back(Rational(v, 16));
      return kc::BernsteinPoly<Rational>({kc::BernsteinAxis{var, 3, Rational(0), Rational(1)}}, c);
    };
    sys.equations.push_back(curve(0, px) - curve(1, qx));
    sys.equations.push_back(curve(0, py) - curve(1, qy));
    kc::SolveResult r = kc::solve_zero_dim(sys.cast<kc::Interval>());

    // CGAL: the same equations in the monomial basis with integer coefficients (times 16).
    auto mp = bezier_to_monomial(px), mq = bezier_to_monomial(qx);
    auto np = bezier_to_monomial(py), nq = bezier_to_monomial(qy);
    std::vector<std::pair<CGAL::Exponent_vector, CGAL::Gmpz>> f, g;
    // (Construct_polynomial wants each exponent vector once: the constants are merged.)
    f.push_back({CGAL::Exponent_vector(0, 0), CGAL::Gmpz(mp[0] - mq[0])});
    g.push_back({CGAL::Exponent_vector(0, 0), CGAL::Gmpz(np[0] - nq[0])});
    for (int k = 1; k < 4; ++k) {
      f.push_back({CGAL::Exponent_vector(k, 0), CGAL::Gmpz(mp[k])});
      f.push_back({CGAL::Exponent_vector(0, k), CGAL::Gmpz(-mq[k])});
      g.push_back({CGAL::Exponent_vector(k, 0), CGAL::Gmpz(np[k])});
      g.push_back({CGAL::Exponent_vector(0, k), CGAL::Gmpz(-nq[k])});
    }
    PT::Construct_polynomial cp;
    Poly2 F = cp(f.begin(), f.end()), G = cp(g.begin(), g.end());
    if (CGAL::degree(CGAL::gcd(F, G)) > 0) continue;  // common component: not a point problem
    std::vector<std::pair<AK::Algebraic_real_2, AK::Multiplicity_type>> sols;
    ak.solve_2_object()(F, G, std::back_inserter(sols));
    std::vector<std::array<double, 2>> inside;
    bool near_boundary = false;
    for (auto& s : sols) {
      double x = CGAL::to_double(ak.approximate_absolute_x_2_object()(s.first, 80).first);
      double y = CGAL::to_double(ak.approximate_absolute_y_2_object()(s.first, 80).first);
      const double m = 1e-9;
      if (std::abs(x) < m || std::abs(x - 1) < m || std::abs(y) < m || std::abs(y - 1) < m) near_boundary = true;
      if (x >= 0 && x <= 1 && y >= 0 && y <= 1) inside.push_back({x, y});
      if (s.second > 1 && x > -m && x < 1 + m && y > -m && y < 1 + m) near_boundary = true;  // tangential
    }
    if (near_boundary) continue;
    ++compared;
    total_roots += static_cast<int>(inside.size());
    std::string cg;
    for (const auto& c : inside) cg += " (" + std::to_string(c[0]) + ", " + std::to_string(c[1]) + ")";
    ASSERT_EQ(r.roots.size(), inside.size()) << "seed " << seed << ": CGAL roots" << cg << "; boxes " << r.stats.boxes;
    for (const auto& rb : r.roots) {
      EXPECT_EQ(rb.status, kc::RootStatus::CertifiedUnique) << "seed " << seed << " " << rb.reason;
      bool matched = false;
      for (const auto& c : inside)
        matched = matched || (std::abs(rb.value[0] - c[0]) < 1e-12 && std::abs(rb.value[1] - c[1]) < 1e-12);
      EXPECT_TRUE(matched) << "seed " << seed << ": root (" << rb.value[0] << ", " << rb.value[1] << ") not found by CGAL";
    }
  }
  EXPECT_GE(compared, 30);
  EXPECT_GE(total_roots, 10) << "the random pairs should intersect now and then";
}
