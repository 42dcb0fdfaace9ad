// Curve solver on planted curves (tests/curve_fixtures.hpp): circle in 3D, twisted cubic, two
// loops, the circle embedded in n = 4, 6, 8 unknowns. Float vs interval kernel: time, boxes,
// boxes and microseconds per unit of curve length (the known length), and the fraction of the
// computed length that is certified. Prints a table at the end.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "curve_fixtures.hpp"
#include "kcontact/solver/curve_solver.hpp"

namespace {

using kc::test::CurveFixture;

// Fixture index -> fixture (built once: the embeddings take a moment).
const std::vector<CurveFixture>& fixtures() {
  static const std::vector<CurveFixture> all = [] {
    std::vector<CurveFixture> f{kc::test::circle_3d(), kc::test::twisted_cubic(), kc::test::two_loops_3d()};
    for (int n : {4, 6, 8}) f.push_back(kc::test::embed(kc::test::circle_3d(), n, 100 + n));
    return f;
  }();
  return all;
}

const std::vector<double>& reference_lengths() {
  static const std::vector<double> len = [] {
    std::vector<double> l;
    for (const auto& fx : fixtures()) l.push_back(kc::test::reference_length(fx));
    return l;
  }();
  return len;
}

struct Row {
  double ms = 0, boxes = 0, certified_fraction = 0;
  std::string status;
};
std::map<std::string, Row> g_rows;  // "<fixture>/<kernel>"

template <class T>
void BM_curve(benchmark::State& state) {
  const auto k = static_cast<std::size_t>(state.range(0));
  const CurveFixture& fx = fixtures()[k];
  const double length = reference_lengths()[k];
  const auto sys = fx.system.cast<T>();
  kc::CurveSolverOptions opt;
  opt.keep_certificate = false;
  std::size_t boxes = 0, runs = 0;
  double seconds = 0, length_sum = 0, certified_sum = 0;
  kc::CurveStatus status = kc::CurveStatus::Complete;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    kc::CurveSolveResult r = kc::solve_curve(sys, opt);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    boxes += r.stats.boxes;
    length_sum += r.stats.length;
    certified_sum += r.stats.certified_length;
    status = r.status;
    ++runs;
    benchmark::DoNotOptimize(r.edges.data());
  }
  const double per_run = runs ? 1.0 / double(runs) : 0.0;
  state.SetLabel(fx.name + " " + kc::to_string(status));
  state.counters["boxes"] = double(boxes) * per_run;
  state.counters["boxes_per_len"] = double(boxes) * per_run / length;
  state.counters["us_per_len"] = seconds * 1e6 * per_run / length;
  state.counters["certified_frac"] = length_sum > 0 ? certified_sum / length_sum : 0.0;
  state.counters["length"] = length;
  g_rows[fx.name + "/" + kc::ScalarTraits<T>::name] =
      Row{seconds * 1e3 * per_run, double(boxes) * per_run, length_sum > 0 ? certified_sum / length_sum : 0.0,
          kc::to_string(status)};
}

void args(benchmark::internal::Benchmark* b) {
  for (int k = 0; k < 6; ++k) b->Arg(k);
  // Short: a solve takes from milliseconds to seconds; a few iterations suffice.
  b->Unit(benchmark::kMillisecond)->MinTime(0.2);
}

BENCHMARK_TEMPLATE(BM_curve, double)->Apply(args);
BENCHMARK_TEMPLATE(BM_curve, kc::Interval)->Apply(args);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::AddCustomContext("fixtures", "tests/curve_fixtures.hpp, embedding seeds 100 + n");
  benchmark::AddCustomContext("options", "CurveSolverOptions defaults, keep_certificate = false");
  benchmark::RunSpecifiedBenchmarks();
  std::printf("\nCurve solver, planted curves: ms [boxes] per solve, certified fraction of the length\n");
  std::printf("%-22s %-9s %-26s %-26s %-10s\n", "curve", "length", "float", "interval", "int/float");
  for (std::size_t k = 0; k < fixtures().size(); ++k) {
    const std::string& name = fixtures()[k].name;
    const Row f = g_rows.count(name + "/float") ? g_rows[name + "/float"] : Row{};
    const Row i = g_rows.count(name + "/interval") ? g_rows[name + "/interval"] : Row{};
    std::printf("%-22s %-9.4f %9.2f [%8.0f] %-6s %9.2f [%8.0f] %4.2f  %-10.2f\n", name.c_str(), reference_lengths()[k], f.ms, f.boxes,
                f.status.c_str(), i.ms, i.boxes, i.certified_fraction, f.ms > 0 ? i.ms / f.ms : 0.0);
  }
  benchmark::Shutdown();
  return 0;
}
