// Subdivision micro-benchmarks of BernsteinPoly, side by side per kernel.
//
// Workloads (data: fixed pseudo-random small rationals k/16, seed kSeed, converted outward):
//   dense5   one polynomial in 5 unknowns, degrees (3,3,3,3,2) = 768 coefficients;
//   sparse8  a system in 8 unknowns of three polynomials over 4, 4 and 3 of them, shaped like
//            the rigid 2-contact constraints (G over (u1,v1,s,t), H over (u2,v2,s,t),
//            F over (u1,u2,s)).
// One iteration is one full sweep of a subdivision solver's tree: the box is split at the
// midpoint along every unknown in turn, both halves kept (depth-first, 2^n leaves); a
// polynomial that does not depend on the unknown is shared by both children, not split. Each
// split uses the buffer-reusing subdivide_local into per-level buffers (the solver's hot path);
// each leaf asks sign() of every polynomial (the exclusion test).
//
// After the runs a table of time ratios to the float kernel is printed, with the context (host,
// kernels, MPFR precision).
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "kcontact/bezier/bernstein_poly.hpp"
#include "kcontact/kernel/scalar.hpp"

namespace {

using kc::BernsteinAxis;
using kc::BernsteinPoly;
using kc::Rational;

constexpr std::uint64_t kSeed = 20261212;
constexpr long kMpfrBits = 128;

BernsteinPoly<Rational> random_poly(std::vector<BernsteinAxis> axes, std::mt19937_64& rng) {
  std::size_t n = 1;
  for (const auto& a : axes) n *= static_cast<std::size_t>(a.degree) + 1;
  std::uniform_int_distribution<int> num(-16, 16);
  std::vector<Rational> c;
  c.reserve(n);
  for (std::size_t i = 0; i < n; ++i) c.emplace_back(num(rng), 16);
  return BernsteinPoly<Rational>(std::move(axes), std::move(c));
}

BernsteinAxis axis(int var, int degree) { return BernsteinAxis{var, degree, Rational(0), Rational(1)}; }

struct Workload {
  std::string name;
  int unknowns = 0;
  std::vector<BernsteinPoly<Rational>> polys;
};

Workload dense5() {
  std::mt19937_64 rng(kSeed);
  Workload w{"dense5", 5, {}};
  w.polys.push_back(random_poly({axis(0, 3), axis(1, 3), axis(2, 3), axis(3, 3), axis(4, 2)}, rng));
  return w;
}

Workload sparse8() {
  // Unknowns: 0 u1, 1 v1, 2 u2, 3 v2, 4 u3, 5 v3, 6 s, 7 t (u3, v3 unused by these three).
  std::mt19937_64 rng(kSeed + 1);
  Workload w{"sparse8", 8, {}};
  w.polys.push_back(random_poly({axis(0, 3), axis(1, 3), axis(6, 2), axis(7, 1)}, rng));
  w.polys.push_back(random_poly({axis(2, 3), axis(3, 3), axis(6, 2), axis(7, 1)}, rng));
  w.polys.push_back(random_poly({axis(0, 3), axis(2, 3), axis(6, 2)}, rng));
  return w;
}

/// Depth-first sweep: at `level`, split every polynomial that depends on unknown `level`.
template <kc::Scalar T>
class Sweep {
 public:
  explicit Sweep(const Workload& w) : unknowns_(w.unknowns), buffers_(static_cast<std::size_t>(w.unknowns)) {
    for (const auto& p : w.polys) polys_.push_back(p.template cast<T>());
    for (auto& level : buffers_) level.resize(polys_.size());
    left_.assign(buffers_.size(), std::vector<const BernsteinPoly<T>*>(polys_.size()));
    right_ = left_;
  }

  /// Returns the number of leaves whose polynomials all had an uncertain sign (kept alive so
  /// the work is not optimised away), and counts subdivide calls.
  long run() {
    std::vector<const BernsteinPoly<T>*> current;
    for (const auto& p : polys_) current.push_back(&p);
    splits_ = 0;
    return visit(0, current);
  }
  long splits() const { return splits_; }

 private:
  struct Pieces {
    BernsteinPoly<T> left, right;
  };

  long visit(int level, const std::vector<const BernsteinPoly<T>*>& polys) {
    if (level == unknowns_) {
      long uncertain = 1;
      for (const auto* p : polys) uncertain &= p->sign() == kc::Sign3::Unknown ? 1 : 0;
      return uncertain;
    }
    auto& buf = buffers_[static_cast<std::size_t>(level)];
    auto& left = left_[static_cast<std::size_t>(level)];
    auto& right = right_[static_cast<std::size_t>(level)];
    for (std::size_t i = 0; i < polys.size(); ++i) {
      const int k = polys[i]->axis_of(level);
      if (k < 0) {
        left[i] = right[i] = polys[i];
      } else {
        polys[i]->subdivide_local(k, half_, buf[i].left, buf[i].right);
        left[i] = &buf[i].left;
        right[i] = &buf[i].right;
        ++splits_;
      }
    }
    // The right pieces of this level must survive the left subtree: the left subtree only
    // writes deeper levels' buffers, so both halves stay valid.
    return visit(level + 1, left) + visit(level + 1, right);
  }

  int unknowns_;
  std::vector<BernsteinPoly<T>> polys_;
  std::vector<std::vector<Pieces>> buffers_;
  std::vector<std::vector<const BernsteinPoly<T>*>> left_, right_;  // children's polynomials per level
  Rational half_ = Rational(1, 2);
  long splits_ = 0;
};

template <kc::Scalar T>
void bench_sweep(benchmark::State& state, const Workload& w, bool upward_scope = false) {
  kc::MpfrInterval::set_default_precision(kMpfrBits);
  std::optional<kc::Interval::UpwardRounding> upward;  // the solver's fast path for intervals
  if (upward_scope) upward.emplace();
  Sweep<T> sweep(w);
  long splits = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(sweep.run());
    splits += sweep.splits();
  }
  std::size_t coeffs = 0;
  for (const auto& p : w.polys) coeffs += p.size();
  state.counters["splits/s"] = benchmark::Counter(static_cast<double>(splits), benchmark::Counter::kIsRate);
  state.counters["coeffs"] = static_cast<double>(coeffs);
  state.SetLabel(kc::ScalarTraits<T>::name);
}

/// Console output as usual, plus the real time per iteration (seconds) of every run, by name.
class CollectingReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const auto& r : runs) {
      if (r.run_type == Run::RT_Iteration && !r.error_occurred) {
        const double unit = benchmark::GetTimeUnitMultiplier(r.time_unit);
        real_[r.benchmark_name()] = r.GetAdjustedRealTime() / unit;
        cpu_[r.benchmark_name()] = r.GetAdjustedCPUTime() / unit;
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }
  const std::map<std::string, double>& real_times() const { return real_; }  ///< seconds
  const std::map<std::string, double>& cpu_times() const { return cpu_; }    ///< seconds

 private:
  std::map<std::string, double> real_, cpu_;
};

std::string host_name() {
  char buf[256] = {0};
  if (gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  const char* kernels[] = {kc::ScalarTraits<double>::name, kc::ScalarTraits<kc::Interval>::name,
                           kc::ScalarTraits<kc::MpfrInterval>::name, kc::ScalarTraits<Rational>::name};
  benchmark::AddCustomContext("host", host_name());
  benchmark::AddCustomContext("hardware_threads", std::to_string(std::thread::hardware_concurrency()));
  benchmark::AddCustomContext("kernels", "float=double, interval=CGAL Interval_nt<true> (interval-upward: inside an "
                                        "Interval::UpwardRounding scope, as the solver runs), mpfr=MPFI, exact=GMP mpq");
  benchmark::AddCustomContext("mpfr_precision_bits", std::to_string(kMpfrBits));
  benchmark::AddCustomContext("data_seed", std::to_string(kSeed));
  benchmark::AddCustomContext("workload", "one midpoint-subdivision sweep over all unknowns, 2^n leaves, sign() per leaf");

  static const Workload workloads[] = {dense5(), sparse8()};
  for (const auto& w : workloads) {
    const Workload* wp = &w;
    benchmark::RegisterBenchmark(("subdivide/" + w.name + "/float").c_str(), [wp](benchmark::State& s) { bench_sweep<double>(s, *wp); })
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("subdivide/" + w.name + "/interval").c_str(), [wp](benchmark::State& s) { bench_sweep<kc::Interval>(s, *wp); })
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("subdivide/" + w.name + "/interval-upward").c_str(), [wp](benchmark::State& s) { bench_sweep<kc::Interval>(s, *wp, true); })
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("subdivide/" + w.name + "/mpfr").c_str(), [wp](benchmark::State& s) { bench_sweep<kc::MpfrInterval>(s, *wp); })
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("subdivide/" + w.name + "/exact").c_str(), [wp](benchmark::State& s) { bench_sweep<Rational>(s, *wp); })
        ->Unit(benchmark::kMillisecond);
  }

  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  CollectingReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);

  // Real time is what was asked for; CPU time is printed too because a shared host (other
  // jobs running) inflates real time unevenly between the runs.
  auto table = [&](const std::map<std::string, double>& t, const char* what) {
    std::printf("\nTime ratios to the float kernel (%s per sweep; host %s, mpfr %ld bits)\n", what, host_name().c_str(),
                kMpfrBits);
    std::printf("%-10s %12s %15s %18s %12s %12s\n", "workload", "float [us]", "interval/float", "interval-up/float",
                "mpfr/float", "exact/float");
    for (const auto& w : workloads) {
      auto get = [&](const char* kernel) {
        auto it = t.find("subdivide/" + w.name + "/" + kernel);
        return it == t.end() ? -1.0 : it->second;
      };
      const double f = get(kernels[0]);
      if (f <= 0) continue;
      auto ratio = [&](const char* kernel) {
        const double v = get(kernel);
        char buf[32];
        if (v < 0) return std::string("n/a");
        std::snprintf(buf, sizeof buf, "%.1f", v / f);
        return std::string(buf);
      };
      std::printf("%-10s %12.1f %15s %18s %12s %12s\n", w.name.c_str(), f * 1e6, ratio(kernels[1]).c_str(),
                  ratio("interval-upward").c_str(), ratio(kernels[2]).c_str(), ratio(kernels[3]).c_str());
    }
  };
  table(reporter.real_times(), "real time");
  table(reporter.cpu_times(), "CPU time");
  benchmark::Shutdown();
  return 0;
}
