#pragma once
// Certified subdivision solver for square polynomial systems; see zero_dim_solver.hpp for the
// contract and proofs/zero_dim_solver.md for why each test is sound.
//
// The solver's implementation, private to solver/: each of zero_dim_solver_*.cpp includes it and
// instantiates it for one scalar type, so that the four instantiations compile in parallel.
#include "kcontact/solver/zero_dim_solver.hpp"

#include "common_axes.hpp"
#include "enclosure.hpp"

#include "dense.hpp"
#include <mpfr.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <optional>

#include "zero_dim_solver_run.hpp"

namespace kc {

namespace {

using Clock = std::chrono::steady_clock;
using RBox = std::vector<std::pair<Rational, Rational>>;

using solver_detail::enclosure;
using solver_detail::range_enclosure;

Interval box_interval(const std::pair<Rational, Rational>& b) {
  return Interval(b.first.to_double_down(), b.second.to_double_up());
}

Rational width(const std::pair<Rational, Rational>& b) { return b.second - b.first; }

/// A double strictly usable as the centre of [lo, hi] (exactly representable, inside).
double centre(const std::pair<Rational, Rational>& b) {
  Rational m = (b.first + b.second) / Rational(2);
  double c = m.to_double();
  if (Rational(c) < b.first) c = b.first.to_double_up();
  if (Rational(c) > b.second) c = b.second.to_double_down();
  return c;
}

template <Scalar T>
struct Node {
  RBox box;
  std::vector<BernsteinPoly<T>> eqs;
  std::vector<BernsteinPoly<T>> conds;
  int depth = 0;
};

template <Scalar T>
void restrict_node(Node<T>& nd, int var, const Rational& lo, const Rational& hi) {
  nd.box[var] = {lo, hi};
  for (auto& p : nd.eqs)
    if (p.depends_on(var)) p = p.restrict_to(var, lo, hi);
  for (auto& p : nd.conds)
    if (p.depends_on(var)) p = p.restrict_to(var, lo, hi);
}

enum class KrawczykOutcome { NoRoot, Unique, Contracted, Failed };

struct KrawczykResult {
  KrawczykOutcome outcome = KrawczykOutcome::Failed;
  std::vector<Interval> k;  // K(X)
  Eigen::MatrixXd Y;        // the preconditioner used (approximate inverse Jacobian at the centre)
  bool polynomial_tried = false;  // the per-entry polynomial bound of I - Y J was computed
};

/// K(X) = c - Y f(c) + A (X - c) for an interval matrix A holding every I - Y J(x), x in X, and
/// its outcome against the exact box.
inline void krawczyk_image(const std::vector<double>& c, const std::vector<Interval>& yfc,
                           const std::vector<std::vector<Interval>>& A, const RBox& box, KrawczykResult& res) {
  const int n = static_cast<int>(box.size());
  res.k.assign(n, Interval(0));
  bool inside = true;
  for (int j = 0; j < n; ++j) {
    Interval acc = Interval(c[j]) - yfc[j];
    for (int k = 0; k < n; ++k)
      if (A[j][k].lower() != 0 || A[j][k].upper() != 0) acc += A[j][k] * (box_interval(box[k]) - Interval(c[k]));
    if (!acc.is_valid()) {
      res.outcome = KrawczykOutcome::Failed;
      return;
    }
    res.k[j] = acc;
    // Exact comparisons against the rational box.
    if (Rational(acc.upper()) < box[j].first || Rational(acc.lower()) > box[j].second) {
      res.outcome = KrawczykOutcome::NoRoot;
      return;
    }
    if (!(Rational(acc.lower()) > box[j].first && Rational(acc.upper()) < box[j].second)) inside = false;
  }
  res.outcome = inside ? KrawczykOutcome::Unique : KrawczykOutcome::Contracted;
}

constexpr double kMaxKrawczykPolySize = 4096;  ///< coefficients of one column's raised derivatives

/// Narrows each entry A_jk (which holds the range of delta_jk - sum_i Y_ji df_i/dx_k over the box)
/// to the Bernstein range of that polynomial: the derivatives of one column raised to common axes
/// and combined coefficient by coefficient in T. Unlike the interval product, this keeps the
/// cancellation between terms that move together across the box (an ill-conditioned Jacobian).
/// A column whose raised derivatives would be too large keeps its intervals. Returns whether any
/// column was narrowed.
template <Scalar T>
bool narrow_by_polynomials(const std::vector<std::vector<BernsteinPoly<T>>>& dpoly, const std::vector<char>& depends,
                           const Eigen::MatrixXd& Y, const RBox& box, std::vector<std::vector<Interval>>& A) {
  const int n = static_cast<int>(box.size());
  std::vector<BernsteinPoly<T>> D;
  std::vector<int> eq;
  std::vector<T> g;
  bool narrowed = false;
  for (int k = 0; k < n; ++k) {
    D.clear();
    eq.clear();
    for (int i = 0; i < n; ++i)
      if (depends[i * n + k]) {
        D.push_back(dpoly[i][k]);
        eq.push_back(i);
      }
    if (!solver_detail::raise_to_common_axes(D, box, kMaxKrawczykPolySize)) continue;  // column left as it is
    narrowed = true;
    const std::size_t m = D.empty() ? 1 : D.front().size();
    for (int j = 0; j < n; ++j) {
      g.assign(m, from_double<T>(j == k ? 1.0 : 0.0));
      for (std::size_t e = 0; e < D.size(); ++e) {
        if (Y(j, eq[e]) == 0) continue;
        const T y = from_double<T>(Y(j, eq[e]));
        const auto& cf = D[e].coefficients();
        for (std::size_t q = 0; q < m; ++q) g[q] = g[q] - y * cf[q];
      }
      double lo = INFINITY, hi = -INFINITY;
      for (const T& v : g) {
        const double l = lower_of(v), h = upper_of(v);
        if (!(l <= h) || !std::isfinite(l) || !std::isfinite(h)) {
          lo = -INFINITY;  // no bound: the entry keeps its interval
          hi = INFINITY;
          break;
        }
        lo = std::min(lo, l);
        hi = std::max(hi, h);
      }
      // Both enclose the entry's range: keep their intersection (never empty in exact terms; if
      // rounding made it so, the entry keeps its interval).
      lo = std::max(lo, A[j][k].lower());
      hi = std::min(hi, A[j][k].upper());
      if (lo <= hi) A[j][k] = Interval(lo, hi);
    }
  }
  return narrowed;
}

/// The Krawczyk operator K(X) = c - Y f(c) + (I - Y J(X)) (X - c), with Y ~ J(c)^-1 in double.
/// Every root of f in X lies in K(X); K(X) inside int(X) proves exactly one root in X.
/// With `polynomial`, where the interval matrix I - Y J(X) leaves the outcome open (neither no
/// root nor a unique one), its entries are narrowed to their polynomials' Bernstein ranges and
/// K(X) is formed again (proofs/zero_dim_solver.md section 3).
template <Scalar T>
KrawczykResult krawczyk(const std::vector<BernsteinPoly<T>>& eqs, const RBox& box, bool polynomial = false) {
  const int n = static_cast<int>(box.size());
  KrawczykResult res;
  std::vector<double> c(n);
  std::vector<T> xc(n);
  for (int j = 0; j < n; ++j) {
    c[j] = centre(box[j]);
    xc[j] = from_double<T>(c[j]);
  }
  std::vector<Interval> fc(n);
  std::vector<std::vector<Interval>> J(n, std::vector<Interval>(n, Interval(0)));
  std::vector<std::vector<BernsteinPoly<T>>> dpoly(polynomial ? n : 0, std::vector<BernsteinPoly<T>>(n));
  std::vector<char> depends(static_cast<std::size_t>(n) * n, 0);
  Eigen::MatrixXd M(n, n);
  for (int i = 0; i < n; ++i) {
    fc[i] = enclosure(eqs[i].evaluate(xc));
    if (!fc[i].is_valid()) return res;
    for (int j = 0; j < n; ++j) {
      if (eqs[i].depends_on(j)) {
        depends[i * n + j] = 1;
        BernsteinPoly<T> d = eqs[i].derivative(j);
        J[i][j] = range_enclosure(d);
        if (polynomial) dpoly[i][j] = std::move(d);
      }
      if (!J[i][j].is_valid() || !std::isfinite(J[i][j].lower()) || !std::isfinite(J[i][j].upper())) return res;
      M(i, j) = J[i][j].mid();
    }
  }
  Eigen::MatrixXd Y;
  if (!dense::full_lu_inverse(M, Y) || !Y.allFinite()) return res;
  res.Y = Y;
  std::vector<Interval> yfc(n, Interval(0));
  std::vector<std::vector<Interval>> A(n, std::vector<Interval>(n, Interval(0)));
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) yfc[j] += Interval(Y(j, i)) * fc[i];
    for (int k = 0; k < n; ++k) {
      Interval a(j == k ? 1.0 : 0.0);
      for (int i = 0; i < n; ++i)
        if (J[i][k].lower() != 0 || J[i][k].upper() != 0) a -= Interval(Y(j, i)) * J[i][k];
      A[j][k] = a;
    }
  }
  krawczyk_image(c, yfc, A, box, res);
  if (!polynomial || res.outcome == KrawczykOutcome::NoRoot || res.outcome == KrawczykOutcome::Unique) return res;
  res.polynomial_tried = true;
  if (!narrow_by_polynomials(dpoly, depends, Y, box, A)) return res;
  // A only narrowed, so the new image lies inside the old one.
  KrawczykResult narrowed = res;
  krawczyk_image(c, yfc, A, box, narrowed);
  if (narrowed.outcome != KrawczykOutcome::Failed) res = std::move(narrowed);
  return res;
}

/// Projected-polyhedron clipping of one equation along one axis: the convex hull of the
/// control points (k/d, b_k) projected on the (t, value) plane meets value = 0 in [tmin, tmax].
/// Returns nullopt when the hull misses 0 (no root), else the local range (outward).
template <Scalar T>
std::optional<std::pair<double, double>> clip_axis(const BernsteinPoly<T>& p, int axis) {
  const auto& axes = p.axes();
  const int d = axes[axis].degree;
  if (d == 0) return std::pair<double, double>{0.0, 1.0};
  std::size_t stride = 1;
  for (std::size_t a = axis + 1; a < axes.size(); ++a) stride *= static_cast<std::size_t>(axes[a].degree + 1);
  std::vector<double> mn(d + 1, std::numeric_limits<double>::infinity()), mx(d + 1, -std::numeric_limits<double>::infinity());
  const auto& cf = p.coefficients();
  for (std::size_t idx = 0; idx < cf.size(); ++idx) {
    int k = static_cast<int>((idx / stride) % static_cast<std::size_t>(d + 1));
    double lo = lower_of(cf[idx]), hi = upper_of(cf[idx]);
    if (std::isnan(lo) || std::isnan(hi)) return std::pair<double, double>{0.0, 1.0};
    mn[k] = std::min(mn[k], lo);
    mx[k] = std::max(mx[k], hi);
  }
  double tmin = std::numeric_limits<double>::infinity(), tmax = -std::numeric_limits<double>::infinity();
  struct Pt { int k; double y; };
  std::vector<Pt> neg, pos;
  for (int k = 0; k <= d; ++k) {
    if (mn[k] <= 0 && mx[k] >= 0) {
      Interval t = Interval(k) / Interval(d);
      tmin = std::min(tmin, t.lower());
      tmax = std::max(tmax, t.upper());
    }
    if (mn[k] < 0) neg.push_back({k, mn[k]});
    if (mx[k] < 0) neg.push_back({k, mx[k]});
    if (mx[k] > 0) pos.push_back({k, mx[k]});
    if (mn[k] > 0) pos.push_back({k, mn[k]});
  }
  for (const Pt& a : neg) {
    for (const Pt& b : pos) {
      if (a.k == b.k) continue;
      // zero of the segment from (ka/d, ya < 0) to (kb/d, yb > 0)
      Interval ya(a.y), yb(b.y);
      Interval lam = (-ya) / (yb - ya);
      Interval t = (Interval(a.k) + (Interval(b.k) - Interval(a.k)) * lam) / Interval(d);
      if (!t.is_valid()) return std::pair<double, double>{0.0, 1.0};
      tmin = std::min(tmin, t.lower());
      tmax = std::max(tmax, t.upper());
    }
  }
  if (!(tmin <= tmax)) return std::nullopt;
  return std::pair<double, double>{std::max(0.0, tmin), std::min(1.0, tmax)};
}

bool boxes_intersect(const std::vector<std::array<double, 2>>& a, const std::vector<std::array<double, 2>>& b) {
  for (std::size_t j = 0; j < a.size(); ++j)
    if (a[j][1] < b[j][0] || b[j][1] < a[j][0]) return false;
  return true;
}

std::vector<std::array<double, 2>> to_double_box(const RBox& b) {
  std::vector<std::array<double, 2>> r(b.size());
  for (std::size_t j = 0; j < b.size(); ++j) r[j] = {b[j].first.to_double_down(), b[j].second.to_double_up()};
  return r;
}

RBox to_rational_box(const std::vector<std::array<double, 2>>& b) {
  RBox r(b.size());
  for (std::size_t j = 0; j < b.size(); ++j) r[j] = {Rational(b[j][0]), Rational(b[j][1])};
  return r;
}

template <Scalar T>
class ZeroDimSolver {
 public:
  ZeroDimSolver(const PolySystem<T>& sys, const SolverOptions& opt) : sys_(sys), opt_(opt) {}

  SolveResult run() {
    check_system(sys_);
    if (sys_.equations.size() != sys_.box.size())
      throw DomainError("solve_zero_dim needs as many equations as unknowns (" + std::to_string(sys_.equations.size()) +
                        " equations, " + std::to_string(sys_.box.size()) + " unknowns)");
    for (std::size_t k = 0; k < sys_.equations.size(); ++k) {
      bool zero = true;
      for (const auto& c : sys_.equations[k].coefficients()) zero = zero && sign_of(c) == Sign3::Zero;
      if (zero)
        throw DomainError("equation " + std::to_string(k) +
                          " is identically zero: the solution set is not zero-dimensional");
    }
    start_ = Clock::now();
    result_.certified_kernel = ScalarTraits<T>::certified;
    // Double intervals: keep the FPU rounding upward for the whole solve instead of switching it
    // in every operation. Plain double arithmetic in the solver only builds approximations (the
    // preconditioner, centres, split points), for which the rounding direction does not matter.
    std::optional<Interval::UpwardRounding> upward;
    if constexpr (std::same_as<T, Interval>) upward.emplace();
    std::vector<Node<T>> stack;
    stack.push_back(Node<T>{sys_.box, sys_.equations, {}, 0});
    for (const auto& c : sys_.conditions) stack.back().conds.push_back(c.poly);
    while (!stack.empty()) {
      if (budget_exhausted()) {
        result_.status = SolveStatus::Budget;
        for (auto& nd : stack) add_unresolved(nd.box, "budget: not examined");
        break;
      }
      Node<T> nd = std::move(stack.back());
      stack.pop_back();
      process(std::move(nd), stack);
      progress(stack.size());
    }
    finish();
    return std::move(result_);
  }

 private:
  bool budget_exhausted() const {
    if (result_.stats.boxes >= opt_.max_boxes) return true;
    if (opt_.time_limit_seconds > 0 && elapsed() > opt_.time_limit_seconds) return true;
    return false;
  }
  double elapsed() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }

  void progress(std::size_t stack_size) {
    if (!opt_.progress) return;
    double e = elapsed();
    if (e - last_progress_ < 0.5) return;
    last_progress_ = e;
    std::fprintf(stderr, "\rsolve: boxes %zu, pending %zu, roots %zu, elapsed %.1f s   ", result_.stats.boxes, stack_size,
                 result_.roots.size(), e);
  }

  /// Range and side-condition exclusion; true when the box certainly holds no solution.
  bool excluded(const Node<T>& nd) {
    for (const auto& p : nd.eqs) {
      Interval r = range_enclosure(p);
      if (r.lower() > 0 || r.upper() < 0) {
        ++result_.stats.excluded_range;
        return true;
      }
    }
    for (std::size_t k = 0; k < nd.conds.size(); ++k) {
      Interval r = range_enclosure(nd.conds[k]);
      int s = sys_.conditions[k].sign;
      if ((s > 0 && r.upper() <= 0) || (s < 0 && r.lower() >= 0)) {
        ++result_.stats.excluded_condition;
        return true;
      }
    }
    return false;
  }

  /// Shrinks the node by clipping and Krawczyk contraction. Returns false if it holds no root;
  /// sets `unique` when Krawczyk proved exactly one root in the (final) box.
  bool reduce(Node<T>& nd, bool& unique, std::vector<Interval>& kbox) {
    unique = false;
    const int n = sys_.num_unknowns();
    for (int iter = 0; iter < 8; ++iter) {
      if (excluded(nd)) return false;
      bool shrunk = false;
      if (opt_.domain_reduction) {
        for (int j = 0; j < n; ++j) {
          double tlo = 0, thi = 1;
          for (const auto& p : nd.eqs) {
            int a = p.axis_of(j);
            if (a < 0) continue;
            auto r = clip_axis(p, a);
            if (!r) {
              ++result_.stats.excluded_clipping;
              return false;
            }
            tlo = std::max(tlo, r->first);
            thi = std::min(thi, r->second);
          }
          if (tlo > thi) {
            ++result_.stats.excluded_clipping;
            return false;
          }
          if (tlo > 0.05 || thi < 0.95) {
            const auto& b = nd.box[j];
            Rational w = width(b);
            Rational lo = tlo > 0 ? std::max(b.first, Rational((b.first + Rational(tlo) * w).to_double_down())) : b.first;
            Rational hi = thi < 1 ? std::min(b.second, Rational((b.first + Rational(thi) * w).to_double_up())) : b.second;
            if (!(lo < hi)) {
              // The only possible roots lie on one plane: keep a thin slab around it.
              double m = lo.to_double();
              lo = std::max(b.first, Rational(std::nextafter(m, -INFINITY)));
              hi = std::min(b.second, Rational(std::nextafter(m, INFINITY)));
            }
            if (lo < hi && (lo > b.first || hi < b.second)) {
              restrict_node(nd, j, lo, hi);
              shrunk = true;
            }
          }
        }
        if (shrunk && excluded(nd)) return false;
      }
      if (opt_.precondition) {
        KrawczykResult kr = run_krawczyk(nd.eqs, nd.box);
        if (kr.outcome == KrawczykOutcome::NoRoot) {
          ++result_.stats.excluded_krawczyk;
          return false;
        }
        if (kr.outcome == KrawczykOutcome::Unique) {
          unique = true;
          kbox = kr.k;
          return true;
        }
        if (kr.Y.size() > 0 && preconditioned_exclusion(nd, kr.Y)) return false;
        if (kr.outcome == KrawczykOutcome::Contracted) {
          kbox = kr.k;
          bool kshrunk = false;
          for (int j = 0; j < n; ++j) {
            const auto& b = nd.box[j];
            Rational lo = std::max(b.first, Rational(kr.k[j].lower()));
            Rational hi = std::min(b.second, Rational(kr.k[j].upper()));
            if (!(lo < hi)) {
              double m = lo.to_double();
              lo = std::max(b.first, Rational(std::nextafter(m, -INFINITY)));
              hi = std::min(b.second, Rational(std::nextafter(m, INFINITY)));
              if (!(lo < hi)) continue;
            }
            if ((lo > b.first || hi < b.second) && width({lo, hi}) * Rational(10) < width(b) * Rational(9)) {
              restrict_node(nd, j, lo, hi);
              kshrunk = true;
            }
          }
          shrunk = shrunk || kshrunk;
        }
      }
      if (!shrunk) break;
      ++result_.stats.reductions;
    }
    return true;
  }

  /// Bernstein range (and clipping) of the preconditioned system g = Y f, Y ~ J(c)^-1: every
  /// root of f is a root of each g_i, so a g_i whose range excludes 0 proves the box empty.
  /// Near a simple root g ~ x - x*, so this excludes neighbouring boxes that the ranges of the
  /// f_i alone cannot. Skipped when a combination would be too large (sparse systems whose
  /// rows together depend on many unknowns: there Krawczyk does this job).
  bool preconditioned_exclusion(const Node<T>& nd, const Eigen::MatrixXd& Y) {
    const int n = sys_.num_unknowns();
    std::vector<int> degree(n, -1);
    for (const auto& p : nd.eqs)
      for (const auto& a : p.axes()) degree[a.var] = std::max(degree[a.var], a.degree);
    double size = 1;
    for (int d : degree) size *= d < 0 ? 1.0 : double(d + 1);
    if (size > kMaxPreconditionedSize || n < 2) return false;
    for (int i = 0; i < n; ++i) {
      BernsteinPoly<T> g;
      for (int j = 0; j < n; ++j) {
        if (Y(i, j) == 0) continue;
        g = g + nd.eqs[j].scale(from_double<T>(Y(i, j)));
      }
      Interval r = range_enclosure(g);
      if (r.lower() > 0 || r.upper() < 0) {
        ++result_.stats.excluded_preconditioned;
        return true;
      }
    }
    return false;
  }
  static constexpr double kMaxPreconditionedSize = 4096;

  /// Tries to prove a unique root in an inflated box around the contracted region (roots on a
  /// face of the box, or on a split plane, can never satisfy K(X) inside int(X) for X itself).
  /// On success returns the tight box Z and K(Z) (the root lies in K(Z)).
  std::optional<std::pair<RBox, std::vector<Interval>>> certify_inflated(const Node<T>& nd, const std::vector<Interval>& kbox) {
    const int n = sys_.num_unknowns();
    // Inflations from tight to generous: a box a few ulps wide cannot pass Krawczyk in floating
    // point (the rounding of f(c) alone is wider), so ulp-scale boxes need a larger pad.
    for (double ulps : {4.0, 1024.0, 1048576.0}) {
      RBox z(n);
      bool ok = true;
      for (int j = 0; j < n && ok; ++j) {
        double lo = std::max(kbox[j].lower(), nd.box[j].first.to_double_down());
        double hi = std::min(kbox[j].upper(), nd.box[j].second.to_double_up());
        if (!(lo <= hi)) return std::nullopt;
        double r = 0.5 * (hi - lo), m = lo + r;
        double pad = 0.25 * r + ulps * std::numeric_limits<double>::epsilon() * (std::abs(m) + 1.0);
        z[j] = {Rational((Interval(m) - Interval(r + pad)).lower()), Rational((Interval(m) + Interval(r + pad)).upper())};
        ok = z[j].first < z[j].second;
      }
      if (!ok) return std::nullopt;
      // Restrict the original equations (not the node's): extrapolating a tiny box's polynomials
      // outward would amplify their rounding errors.
      KrawczykResult kr = run_krawczyk(restricted_equations(z), z);
      if (kr.outcome == KrawczykOutcome::Unique) return std::pair<RBox, std::vector<Interval>>{z, kr.k};
      if (kr.outcome == KrawczykOutcome::NoRoot) return std::nullopt;
    }
    return std::nullopt;
  }

  /// Krawczyk with the polynomial bound of I - Y J where the interval one leaves the outcome open
  /// (SolverOptions::polynomial_krawczyk), counted in the stats.
  KrawczykResult run_krawczyk(const std::vector<BernsteinPoly<T>>& eqs, const RBox& box) {
    KrawczykResult kr = krawczyk(eqs, box, opt_.polynomial_krawczyk);
    if (kr.polynomial_tried) {
      ++result_.stats.krawczyk_polys_tried;
      if (kr.outcome == KrawczykOutcome::Unique || kr.outcome == KrawczykOutcome::NoRoot) ++result_.stats.krawczyk_polys_decided;
    }
    return kr;
  }

  /// The system's equations re-expressed on box z (any box: inside, around or beyond the domain).
  std::vector<BernsteinPoly<T>> restricted_equations(const RBox& z) const {
    std::vector<BernsteinPoly<T>> eqs;
    eqs.reserve(sys_.equations.size());
    for (const auto& p : sys_.equations) eqs.push_back(p.restrict_to_box(z));
    return eqs;
  }

  void process(Node<T> nd, std::vector<Node<T>>& stack) {
    ++result_.stats.boxes;
    result_.stats.max_depth = std::max(result_.stats.max_depth, nd.depth);
    bool unique = false;
    std::vector<Interval> kbox;
    if (!reduce(nd, unique, kbox)) return;
    if (unique) {
      accept_root(nd.box, kbox, "Krawczyk: K(X) in the interior of X");
      return;
    }
    const int n = sys_.num_unknowns();
    // Pick the axis of largest width relative to the initial box.
    int best = -1;
    Rational best_rel(-1);
    bool all_small = true;
    for (int j = 0; j < n; ++j) {
      Rational w = width(nd.box[j]);
      if (w.to_double() >= opt_.tolerance) all_small = false;
      Rational rel = w / width(sys_.box[j]);
      if (rel > best_rel) {
        best_rel = rel;
        best = j;
      }
    }
    if (opt_.precondition && kbox.empty() && all_small) {
      // Krawczyk could not run on this tiny box (e.g. its width underflows): try around it.
      for (int j = 0; j < n; ++j) kbox.push_back(box_interval(nd.box[j]));
    }
    if (opt_.precondition && !kbox.empty()) {
      // Well-contracting (or already tiny) box: try the inflated certification, which also
      // proves roots lying on a face of the box.
      bool small = true;
      for (int j = 0; j < n && small; ++j) small = kbox[j].width() < 0.5 * width(nd.box[j]).to_double();
      if (small || all_small) {
        if (auto z = certify_inflated(nd, kbox)) {
          accept_root(z->first, z->second, "Krawczyk on an inflated box: K(Z) in the interior of Z");
          return;
        }
      }
    }
    if (all_small || nd.depth >= opt_.max_depth) {
      add_unresolved(nd.box, all_small ? "tolerance reached without a proof (multiple or tangential root?)"
                                       : "maximum depth reached");
      return;
    }
    const auto b = nd.box[best];
    Rational at = (b.first + b.second) / Rational(2);
    Rational atd(at.to_double());  // keep bounds dyadic (short)
    if (atd > b.first && atd < b.second) at = atd;
    if (result_.stats.first_split_var < 0) {
      result_.stats.first_split_var = best;
      result_.stats.first_split_at = at.to_double();
    }
    Node<T> left{nd.box, {}, {}, nd.depth + 1}, right{nd.box, {}, {}, nd.depth + 1};
    left.box[best].second = at;
    right.box[best].first = at;
    auto split = [&](const std::vector<BernsteinPoly<T>>& src, std::vector<BernsteinPoly<T>>& l, std::vector<BernsteinPoly<T>>& r) {
      l.reserve(src.size());
      r.reserve(src.size());
      for (const auto& p : src) {
        if (p.depends_on(best)) {
          auto pr = p.subdivide(best, at);
          l.push_back(std::move(pr.first));
          r.push_back(std::move(pr.second));
        } else {
          l.push_back(p);
          r.push_back(p);
        }
      }
    };
    split(nd.eqs, left.eqs, right.eqs);
    split(nd.conds, left.conds, right.conds);
    stack.push_back(std::move(right));
    stack.push_back(std::move(left));
  }

  void add_unresolved(const RBox& box, const std::string& why) {
    RootBox rb;
    rb.box = to_double_box(box);
    rb.value.resize(box.size());
    for (std::size_t j = 0; j < box.size(); ++j) rb.value[j] = centre(box[j]);
    rb.status = RootStatus::Unresolved;
    rb.reason = why;
    rb.residual = residual(rb.value);
    result_.roots.push_back(std::move(rb));
  }

  /// max_i |f_i(x)|: exact when the exact equations are known, else an upper bound from T.
  double residual(const std::vector<double>& x) const {
    if (sys_.exact_equations) {
      std::vector<Rational> xr(x.size());
      for (std::size_t j = 0; j < x.size(); ++j) xr[j] = Rational(x[j]);
      Rational r(0);
      for (const auto& e : *sys_.exact_equations) r = std::max(r, abs(e.evaluate(xr)));
      return r.to_double_up();
    }
    std::vector<T> xt(x.size());
    for (std::size_t j = 0; j < x.size(); ++j) xt[j] = from_double<T>(x[j]);
    double r = 0;
    for (const auto& e : sys_.equations) {
      Interval v = enclosure(e.evaluate(xt));
      r = std::max(r, std::max(std::abs(v.lower()), std::abs(v.upper())));
    }
    return r;
  }

  /// Newton steps in double from the box centre, kept only while they stay in the (proved) box
  /// and lower the residual: the reported value, not the proof.
  void polish_double(RootBox& rb, const RBox& box) const {
    const int n = sys_.num_unknowns();
    std::vector<double> x = rb.value;
    double res = residual(x);
    for (int it = 0; it < 3 && res > 0; ++it) {
      std::vector<T> xt(n);
      for (int j = 0; j < n; ++j) xt[j] = from_double<T>(x[j]);
      Eigen::MatrixXd J(n, n);
      Eigen::VectorXd f(n);
      for (int i = 0; i < n; ++i) {
        if (sys_.exact_equations) {
          const std::vector<Rational> xr(x.begin(), x.end());
          f(i) = (*sys_.exact_equations)[i].evaluate(xr).to_double();
        } else {
          f(i) = to_double_of(sys_.equations[i].evaluate(xt));
        }
        for (int j = 0; j < n; ++j)
          J(i, j) = sys_.equations[i].depends_on(j) ? to_double_of(sys_.equations[i].derivative(j).evaluate(xt)) : 0.0;
      }
      bool invertible = false;
      Eigen::VectorXd dx = dense::full_lu_solve(J, f, &invertible);
      if (!invertible) break;
      std::vector<double> y(n);
      bool inside = true;
      for (int j = 0; j < n; ++j) {
        y[j] = x[j] - dx(j);
        inside = inside && std::isfinite(y[j]) && Rational(box[j].first.to_double_up()) <= Rational(y[j]) &&
                 Rational(y[j]) <= Rational(box[j].second.to_double_down());
      }
      if (!inside) break;
      double ry = residual(y);
      if (!(ry < res)) break;
      x = y;
      res = ry;
    }
    rb.value = x;
    rb.residual = res;
  }

  /// A proved unique root of the box `z` (it lies in `k`): checks it against the system's domain
  /// and the side-conditions, tightens it, and records it.
  void accept_root(const RBox& z, const std::vector<Interval>& k, const std::string& how) {
    const int n = sys_.num_unknowns();
    // Tighten: iterate Krawczyk on the shrinking box (quadratic convergence near a simple root).
    RBox tight(n);
    for (int j = 0; j < n; ++j)
      tight[j] = {std::max(z[j].first, Rational(k[j].lower())), std::min(z[j].second, Rational(k[j].upper()))};
    std::vector<Interval> kk = k;
    for (int it = 0; it < 40; ++it) {
      RBox cand(n);
      bool ok = true;
      for (int j = 0; j < n && ok; ++j) {
        double lo = kk[j].lower(), hi = kk[j].upper();
        double pad = 2 * std::numeric_limits<double>::epsilon() * std::max(std::abs(lo), std::abs(hi)) + 1e-300;
        cand[j] = {Rational((Interval(lo) - Interval(pad)).lower()), Rational((Interval(hi) + Interval(pad)).upper())};
        ok = cand[j].first < cand[j].second;
      }
      if (!ok) break;
      KrawczykResult kr = run_krawczyk(restricted_equations(cand), cand);
      if (kr.outcome != KrawczykOutcome::Unique) break;
      bool progress = false;
      // Krawczyk contracts linearly at first (a wide box), then quadratically.
      for (int j = 0; j < n; ++j)
        if (kr.k[j].width() < 0.9 * kk[j].width()) progress = true;
      kk = kr.k;
      for (int j = 0; j < n; ++j) tight[j] = {Rational(kk[j].lower()), Rational(kk[j].upper())};
      if (!progress) break;
    }
    // Then contract without asking for uniqueness again: `tight` holds the root proved above,
    // every root of a box lies in its Krawczyk image, so tight /\ K(tight) still holds it. The
    // chain above stops as soon as one coordinate is down to rounding width (K is a few ulps
    // wider there, so not in the interior), which left the other coordinates wide when one
    // unknown is fixed by an equation of its own (a robot point on a circle): the plane's point
    // box then straddled every later plane near it. A coordinate whose intersection would be
    // empty or a point keeps its interval.
    for (int it = 0; it < 40; ++it) {
      bool open = true;
      for (int j = 0; j < n && open; ++j) open = tight[j].first < tight[j].second;
      if (!open) break;
      KrawczykResult kr = run_krawczyk(restricted_equations(tight), tight);
      if (kr.outcome != KrawczykOutcome::Unique && kr.outcome != KrawczykOutcome::Contracted) break;
      bool progress = false;
      for (int j = 0; j < n; ++j) {
        const Rational lo = std::max(tight[j].first, Rational(kr.k[j].lower()));
        const Rational hi = std::min(tight[j].second, Rational(kr.k[j].upper()));
        if (!(lo < hi)) continue;
        if ((hi - lo).to_double() < 0.9 * (tight[j].second - tight[j].first).to_double()) progress = true;
        tight[j] = {lo, hi};
      }
      if (!progress) break;
    }
    // Krawczyk is not monotone: on a box where the Jacobian varies a lot it can fail although it
    // succeeded on a larger one. Then shrink around a Newton-polished point instead: a box Z
    // inside `tight` with K(Z) in int(Z) holds a root, which is the unique root of `tight`.
    {
      RootBox probe;
      probe.value.resize(n);
      for (int j = 0; j < n; ++j) probe.value[j] = centre(tight[j]);
      polish_double(probe, tight);
      for (double factor : {1.0 / 8, 1.0 / 256, 1e-5, 1e-8, 1e-11}) {
        RBox cand(n);
        bool ok = true;
        for (int j = 0; j < n && ok; ++j) {
          const double w = width(tight[j]).to_double() * factor;
          const double m = probe.value[j];
          cand[j] = {Rational((Interval(m) - Interval(w)).lower()), Rational((Interval(m) + Interval(w)).upper())};
          ok = cand[j].first < cand[j].second && cand[j].first >= tight[j].first && cand[j].second <= tight[j].second;
        }
        if (!ok) break;
        KrawczykResult kr = run_krawczyk(restricted_equations(cand), cand);
        if (kr.outcome != KrawczykOutcome::Unique) break;
        for (int j = 0; j < n; ++j)
          tight[j] = {std::max(cand[j].first, Rational(kr.k[j].lower())), std::min(cand[j].second, Rational(kr.k[j].upper()))};
      }
    }
    // Domain: the root lies in `tight`; is it inside the system box?
    bool inside = true, outside = false;
    for (int j = 0; j < n; ++j) {
      if (tight[j].second < sys_.box[j].first || tight[j].first > sys_.box[j].second) outside = true;
      if (tight[j].first < sys_.box[j].first || tight[j].second > sys_.box[j].second) inside = false;
    }
    if (outside) return;  // the unique root of Z lies outside the domain: nothing here
    RBox clipped(n);
    for (int j = 0; j < n; ++j)
      clipped[j] = {std::max(tight[j].first, sys_.box[j].first), std::min(tight[j].second, sys_.box[j].second)};
    RootBox rb;
    rb.box = to_double_box(clipped);
    rb.value.resize(n);
    for (int j = 0; j < n; ++j) rb.value[j] = centre(clipped[j]);
    rb.reason = how;
    if (!inside) {
      // The root is within rounding of the domain boundary. Snap the straddling coordinates to
      // the boundary: if the equations vanish there *exactly* (an enclosure equal to {0}), that
      // point is the root, and it lies in the domain.
      std::vector<T> p(n);
      std::vector<double> pd(n);
      for (int j = 0; j < n; ++j) {
        Rational pj(centre(clipped[j]));
        if (tight[j].first < sys_.box[j].first) pj = sys_.box[j].first;
        if (tight[j].second > sys_.box[j].second) pj = sys_.box[j].second;
        p[j] = from_rational<T>(pj);
        pd[j] = pj.to_double();
      }
      bool exact_root = true;
      for (const auto& e : sys_.equations) exact_root = exact_root && sign_of(e.evaluate(p)) == Sign3::Zero;
      if (exact_root) {
        inside = true;
        rb.value = pd;
        rb.on_domain_boundary.assign(n, 0);
        for (int j = 0; j < n; ++j) {
          if (tight[j].first < sys_.box[j].first) rb.on_domain_boundary[j] = -1;
          if (tight[j].second > sys_.box[j].second) rb.on_domain_boundary[j] = 1;
        }
        rb.reason = how + "; the root is exactly on the domain boundary";
      }
    }
    if (!inside) {
      rb.status = RootStatus::Unresolved;
      rb.reason = "a unique root within rounding of the domain boundary; it may lie just outside";
    } else {
      // Side-conditions on the tight box.
      Tribool conds_ok = Tribool::True;
      for (std::size_t c = 0; c < sys_.conditions.size(); ++c) {
        BernsteinPoly<T> q = sys_.conditions[c].poly.restrict_to_box(clipped);
        Interval r = range_enclosure(q);
        int s = sys_.conditions[c].sign;
        if ((s > 0 && r.upper() <= 0) || (s < 0 && r.lower() >= 0)) return;  // violates: not a solution
        if (!((s > 0 && r.lower() > 0) || (s < 0 && r.upper() < 0))) conds_ok = Tribool::Unknown;
      }
      if (conds_ok == Tribool::True) {
        rb.status = ScalarTraits<T>::certified ? RootStatus::CertifiedUnique : RootStatus::Unique;
      } else {
        rb.status = RootStatus::Unresolved;
        rb.reason = "a unique root of the equations on the boundary of a side-condition";
      }
    }
    if (rb.on_domain_boundary.empty()) {
      polish_double(rb, clipped);  // also sets rb.residual
    } else {
      rb.residual = residual(rb.value);  // the exact root: not moved
    }
    result_.roots.push_back(std::move(rb));
    ++result_.stats.certified;
  }

  /// Merges boxes that may describe the same root: overlapping unique boxes whose hull passes
  /// Krawczyk become one; other overlapping groups become one unresolved hull.
  void finish() {
    auto& roots = result_.roots;
    std::vector<int> parent(roots.size());
    std::iota(parent.begin(), parent.end(), 0);
    auto find = [&](int a) {
      while (parent[a] != a) a = parent[a] = parent[parent[a]];
      return a;
    };
    // Unique boxes are merged with unique boxes, unresolved with unresolved: an unresolved box
    // next to a proved root may share that root (on their common face) but is kept, since it
    // may hold others.
    // Sweep along the first unknown (sorted by lower bound) so that many boxes (a budget stop, a
    // solution set that is not zero-dimensional) do not make this quadratic.
    auto unresolved = [&](std::size_t a) { return roots[a].status == RootStatus::Unresolved; };
    std::vector<std::size_t> order(roots.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return roots[a].box[0][0] < roots[b].box[0][0]; });
    for (std::size_t ia = 0; ia < order.size(); ++ia) {
      const std::size_t a = order[ia];
      for (std::size_t ib = ia + 1; ib < order.size() && roots[order[ib]].box[0][0] <= roots[a].box[0][1]; ++ib) {
        const std::size_t b = order[ib];
        if (unresolved(a) == unresolved(b) && boxes_intersect(roots[a].box, roots[b].box))
          parent[find(static_cast<int>(a))] = find(static_cast<int>(b));
      }
    }
    std::vector<std::vector<int>> groups(roots.size());
    for (std::size_t a = 0; a < roots.size(); ++a) groups[find(static_cast<int>(a))].push_back(static_cast<int>(a));
    std::vector<RootBox> out;
    const int n = sys_.num_unknowns();
    for (auto& g : groups) {
      if (g.empty()) continue;
      if (g.size() == 1) {
        out.push_back(std::move(roots[g[0]]));
        continue;
      }
      std::vector<std::array<double, 2>> hull = roots[g[0]].box;
      bool all_unique = true;
      for (int i : g) {
        for (int j = 0; j < n; ++j) {
          hull[j][0] = std::min(hull[j][0], roots[i].box[j][0]);
          hull[j][1] = std::max(hull[j][1], roots[i].box[j][1]);
        }
        if (roots[i].status == RootStatus::Unresolved) all_unique = false;
      }
      bool same_root = false;
      if (all_unique) {
        // Krawczyk on the hull, inflated (a box a few ulps wide cannot pass in floating point):
        // one root in the inflated hull means all the group's boxes hold that same root.
        for (double rel : {64.0, 1e4, 1e7}) {
          std::vector<std::array<double, 2>> infl = hull;
          for (int j = 0; j < n; ++j) {
            double w = hull[j][1] - hull[j][0];
            double pad = 4 * w + rel * std::numeric_limits<double>::epsilon() * (1 + std::max(std::abs(hull[j][0]), std::abs(hull[j][1])));
            infl[j] = {(Interval(hull[j][0]) - Interval(pad)).lower(), (Interval(hull[j][1]) + Interval(pad)).upper()};
          }
          RBox hb = to_rational_box(infl);
          if (run_krawczyk(restricted_equations(hb), hb).outcome == KrawczykOutcome::Unique) {
            same_root = true;
            break;
          }
        }
      }
      if (same_root) {
        {
          // One root: keep the tightest of the group's boxes (each holds that root).
          int best = g[0];
          for (int i : g) {
            double wi = 0, wb = 0;
            for (int j = 0; j < n; ++j) {
              wi = std::max(wi, roots[i].box[j][1] - roots[i].box[j][0]);
              wb = std::max(wb, roots[best].box[j][1] - roots[best].box[j][0]);
            }
            if (wi < wb) best = i;
          }
          out.push_back(std::move(roots[best]));
          continue;
        }
      }
      RootBox rb;
      rb.box = hull;
      rb.value.resize(n);
      for (int j = 0; j < n; ++j) rb.value[j] = 0.5 * (hull[j][0] + hull[j][1]);
      rb.status = RootStatus::Unresolved;
      rb.reason = "cluster of " + std::to_string(g.size()) + " touching boxes (" +
                  (g.size() > 256 ? "a solution set that is not zero-dimensional, or a multiple root"
                                  : "a multiple or tangential root, or roots closer than the tolerance") + ")";
      rb.residual = residual(rb.value);
      out.push_back(std::move(rb));
    }
    std::sort(out.begin(), out.end(), [](const RootBox& a, const RootBox& b) { return a.value < b.value; });
    roots = std::move(out);
    result_.stats.certified = 0;
    result_.stats.unresolved = 0;
    for (const auto& r : roots) (r.status == RootStatus::Unresolved ? result_.stats.unresolved : result_.stats.certified)++;
    if (opt_.polish_bits >= 100) polish_mpfr();
    result_.stats.seconds = elapsed();
    if (opt_.progress) std::fprintf(stderr, "\n");
  }

  void polish_mpfr();

  const PolySystem<T>& sys_;
  SolverOptions opt_;
  SolveResult result_;
  Clock::time_point start_;
  double last_progress_ = 0;
};

/// (Used by the MPFR polishing, which the double instantiation compiles out.)
[[maybe_unused]] std::string mpfr_decimal(const MpfrInterval& v, long bits) {
  mpfr_t m;
  mpfr_init2(m, bits + 8);
  mpfi_mid(m, v.raw());
  char* s = nullptr;
  mpfr_asprintf(&s, "%.*Rg", static_cast<int>(bits * 0.30103) + 1, m);
  std::string r(s);
  mpfr_free_str(s);
  mpfr_clear(m);
  return r;
}

/// Newton in MPFR from each certified root's double value, then a Krawczyk proof at that precision
/// on a tiny box around the result (the decimal strings are given only when proved).
template <Scalar T>
void ZeroDimSolver<T>::polish_mpfr() {
  if constexpr (std::same_as<T, double>) {
    return;  // the float build makes no claims, also not in MPFR
  } else {
    const long old = MpfrInterval::default_precision();
    const long bits = opt_.polish_bits;
    MpfrInterval::set_default_precision(bits + 16);
    // Coefficients at the polishing precision: from the exact system when known, else from T
    // (then a proof at `bits` is possible only if T's coefficients are that precise).
    std::vector<BernsteinPoly<MpfrInterval>> eqs;
    if constexpr (std::same_as<T, Rational>) {
      for (const auto& e : sys_.equations) eqs.push_back(e.template cast<MpfrInterval>());
    } else {
      if (sys_.exact_equations) {
        for (const auto& e : *sys_.exact_equations) eqs.push_back(e.template cast<MpfrInterval>());
      } else {
        for (const auto& e : sys_.equations) eqs.push_back(e.template cast<MpfrInterval>());
      }
    }
    const int n = sys_.num_unknowns();
    for (auto& rb : result_.roots) {
      if (rb.status != RootStatus::CertifiedUnique) continue;
      std::vector<Rational> x(n);
      for (int j = 0; j < n; ++j) x[j] = Rational(rb.value[j]);
      for (int it = 0; it < 8; ++it) {
        std::vector<MpfrInterval> xm(n);
        for (int j = 0; j < n; ++j) xm[j] = MpfrInterval(x[j]);
        Eigen::MatrixXd M(n, n);
        std::vector<Rational> f(n);
        for (int i = 0; i < n; ++i) {
          f[i] = eqs[i].evaluate(xm).mid_exact();
          for (int j = 0; j < n; ++j) M(i, j) = eqs[i].depends_on(j) ? eqs[i].derivative(j).evaluate(xm).mid() : 0.0;
        }
        Eigen::MatrixXd Y;
        if (!dense::full_lu_inverse(M, Y)) break;
        for (int j = 0; j < n; ++j) {
          Rational dx(0);
          for (int i = 0; i < n; ++i) dx += Rational(Y(j, i)) * f[i];
          x[j] -= dx;
          // keep the numbers short: round to the working precision
          x[j] = MpfrInterval(x[j]).mid_exact();
        }
      }
      // Prove: Krawczyk in MPFR on x +- 2^-(bits) * (1 + |x|).
      RBox z(n);
      for (int j = 0; j < n; ++j) {
        Rational r = (Rational(1) + abs(x[j])) / Rational(mpq_class(mpz_class(1) << static_cast<unsigned>(bits - 4)));
        z[j] = {x[j] - r, x[j] + r};
      }
      std::vector<MpfrInterval> xm(n);
      std::vector<double> dummy;
      bool proved = true;
      std::vector<MpfrInterval> fc(n);
      std::vector<std::vector<MpfrInterval>> J(n, std::vector<MpfrInterval>(n, MpfrInterval(0)));
      Eigen::MatrixXd M(n, n);
      for (int j = 0; j < n; ++j) xm[j] = MpfrInterval(x[j]);
      for (int i = 0; i < n && proved; ++i) {
        BernsteinPoly<MpfrInterval> q = eqs[i].restrict_to_box(z);
        fc[i] = q.evaluate(xm);
        for (int j = 0; j < n; ++j) {
          if (!q.depends_on(j)) continue;
          Range<MpfrInterval> r = q.derivative(j).range();
          J[i][j] = hull(r.lo, r.hi);
          M(i, j) = J[i][j].mid();
        }
      }
      Eigen::MatrixXd Y;
      if (!dense::full_lu_inverse(M, Y)) proved = false;
      std::vector<MpfrInterval> kz(n);
      for (int j = 0; j < n && proved; ++j) {
        MpfrInterval acc(x[j]);
        for (int i = 0; i < n; ++i) acc -= MpfrInterval(Y(j, i)) * fc[i];
        for (int k = 0; k < n; ++k) {
          MpfrInterval a(j == k ? 1 : 0);
          for (int i = 0; i < n; ++i) a -= MpfrInterval(Y(j, i)) * J[i][k];
          MpfrInterval zk = hull(MpfrInterval(z[k].first), MpfrInterval(z[k].second));
          acc += a * (zk - MpfrInterval(x[k]));
        }
        if (!acc.is_valid() || !(acc.lower_exact() > z[j].first && acc.upper_exact() < z[j].second)) proved = false;
        kz[j] = acc;
      }
      if (!proved) {
        rb.reason += "; MPFR polishing to " + std::to_string(bits) + " bits could not be proved" +
                     (sys_.exact_equations || std::same_as<T, Rational> ? "" : " (the exact equations are not known)");
        continue;
      }
      rb.value_mpfr.resize(n);
      for (int j = 0; j < n; ++j) {
        rb.value_mpfr[j] = mpfr_decimal(kz[j], bits);
        rb.value[j] = kz[j].mid();
      }
      rb.residual = residual(rb.value);
    }
    MpfrInterval::set_default_precision(old);
  }
}

}  // namespace

}  // namespace kc
