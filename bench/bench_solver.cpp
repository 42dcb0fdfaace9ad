// Zero-dimensional solver on planted systems (n = 2, 3, 5, 7, 10; degree 2 per unknown): time and
// boxes per root for the float, interval and mpfr kernels, with and without preconditioning
// (Krawczyk) and domain reduction (projected-polyhedron clipping). Prints a table at the end.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <random>
#include <string>

#include "kcontact/solver/zero_dim_solver.hpp"

namespace {

using kc::Rational;
using P = kc::BernsteinPoly<Rational>;

// g_i = (x_i - r_i)(x_i - r'_i)[(x_i - r''_i)] (degree 2 or 3), with two roots inside [0,1] on the
// first unknown and one on the others; f = A g, A diagonally dominant with two off-diagonal
// entries per row (the sparsity of the contact systems). Two roots per system.
kc::PolySystem<Rational> planted(int n, int degree, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<long> in(3, 94), out(120, 300), coef(-3, 3);
  kc::PolySystem<Rational> s;
  std::vector<P> g;
  for (int i = 0; i < n; ++i) {
    s.names.push_back("x" + std::to_string(i));
    s.box.push_back({Rational(0), Rational(1)});
  }
  for (int i = 0; i < n; ++i) {
    P x = P::variable(i, Rational(0), Rational(1));
    long r1 = in(rng), r2 = i == 0 ? (r1 + 30) % 91 + 3 : out(rng);
    P gi = (x - P::constant(Rational(r1, 97))) * (x - P::constant(Rational(r2, 97)));
    if (degree == 3) gi = gi * (x + P::constant(Rational(out(rng), 97)));
    g.push_back(gi);
  }
  for (int i = 0; i < n; ++i) {
    P f = g[i].scale(Rational(4));
    for (int k : {1, 2})
      if (n > k) f = f + g[(i + k) % n].scale(Rational(coef(rng), 4));
    s.equations.push_back(f);
  }
  return s;
}

struct Row {
  double seconds_per_root = 0;
  double boxes_per_root = 0;
};
std::map<std::string, Row> g_rows;

template <class T>
void BM_planted(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  kc::SolverOptions opt;
  opt.precondition = state.range(1) != 0;
  opt.domain_reduction = state.range(2) != 0;
  opt.max_boxes = 200000;
  const int degree = static_cast<int>(state.range(3));
  auto sys = planted(n, degree, 42 + n).cast<T>();
  std::size_t boxes = 0, roots = 0, runs = 0;
  for (auto _ : state) {
    kc::SolveResult r = kc::solve_zero_dim(sys, opt);
    boxes += r.stats.boxes;
    roots += r.roots.size();
    ++runs;
    benchmark::DoNotOptimize(r.roots.data());
  }
  state.counters["boxes_per_root"] = roots ? double(boxes) / double(roots) : 0.0;
  state.counters["roots"] = runs ? double(roots) / double(runs) : 0.0;
}

void args(benchmark::internal::Benchmark* b) {
  for (int d : {2, 3})
    for (int n : {2, 3, 5, 7, 10}) {
      b->Args({n, 1, 1, d});
      if (n <= 5 && d == 2) {
        b->Args({n, 1, 0, d});
        b->Args({n, 0, 1, d});
      }
    }
  b->Unit(benchmark::kMillisecond);
}

BENCHMARK_TEMPLATE(BM_planted, double)->Apply(args);
BENCHMARK_TEMPLATE(BM_planted, kc::Interval)->Apply(args);
BENCHMARK_TEMPLATE(BM_planted, kc::MpfrInterval)->Apply([](benchmark::internal::Benchmark* b) {
  for (int d : {2, 3})
    for (int n : {2, 3, 5, 7}) b->Args({n, 1, 1, d});
  b->Unit(benchmark::kMillisecond);
});

class TableReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const auto& r : runs) {
      Row row;
      double roots = r.counters.count("roots") ? double(r.counters.at("roots")) : 1.0;
      row.seconds_per_root = r.GetAdjustedRealTime() / 1e3 / (roots > 0 ? roots : 1.0);
      row.boxes_per_root = r.counters.count("boxes_per_root") ? double(r.counters.at("boxes_per_root")) : 0.0;
      g_rows[r.benchmark_name()] = row;
    }
    ConsoleReporter::ReportRuns(runs);
  }
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  TableReporter rep;
  benchmark::RunSpecifiedBenchmarks(&rep);
  std::printf("\nZero-dimensional solver, planted systems (two roots each), ms per root [boxes per root]\n");
  std::printf("%-4s %-4s %-22s %-22s %-22s %-10s %-10s\n", "deg", "n", "float", "interval", "mpfr", "int/float", "mpfr/float");
  for (int d : {2, 3}) {
    for (int n : {2, 3, 5, 7, 10}) {
      auto key = [&](const char* k) {
        return std::string("BM_planted<") + k + ">/" + std::to_string(n) + "/1/1/" + std::to_string(d);
      };
      auto get = [&](const std::string& k) { return g_rows.count(k) ? g_rows[k] : Row{}; };
      Row f = get(key("double")), i = get(key("kc::Interval")), m = get(key("kc::MpfrInterval"));
      std::printf("%-4d %-4d %9.3f [%8.1f]   %9.3f [%8.1f]   %9.3f [%8.1f]   %-10.2f %-10.2f\n", d, n,
                  f.seconds_per_root * 1e3, f.boxes_per_root, i.seconds_per_root * 1e3, i.boxes_per_root,
                  m.seconds_per_root * 1e3, m.boxes_per_root,
                  f.seconds_per_root > 0 ? i.seconds_per_root / f.seconds_per_root : 0.0,
                  f.seconds_per_root > 0 && m.seconds_per_root > 0 ? m.seconds_per_root / f.seconds_per_root : 0.0);
    }
  }
  std::printf("\nInterval kernel, degree 2, effect of the tests (ms per root [boxes per root]): n, both, no clipping, no Krawczyk\n");
  for (int n : {2, 3, 5}) {
    auto k = [&](int a, int b) {
      return "BM_planted<kc::Interval>/" + std::to_string(n) + "/" + std::to_string(a) + "/" + std::to_string(b) + "/2";
    };
    std::printf("%-4d %9.3f [%6.1f] %9.3f [%6.1f] %9.3f [%6.1f]\n", n, g_rows[k(1, 1)].seconds_per_root * 1e3,
                g_rows[k(1, 1)].boxes_per_root, g_rows[k(1, 0)].seconds_per_root * 1e3, g_rows[k(1, 0)].boxes_per_root,
                g_rows[k(0, 1)].seconds_per_root * 1e3, g_rows[k(0, 1)].boxes_per_root);
  }
  benchmark::Shutdown();
  return 0;
}
