#pragma once
// Certified subdivision solver for curve systems (n-1 equations, n unknowns); see
// curve_solver.hpp for the contract and proofs/curve_solver.md for why each test is sound.
//
// The solver's implementation, private to solver/: each of curve_solver_*.cpp includes it and
// instantiates it for one scalar type, so that the four instantiations compile in parallel.
#include "kcontact/solver/curve_solver.hpp"

#include "common_axes.hpp"
#include "enclosure.hpp"

#include "dense.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <numeric>
#include <optional>

#include "kcontact/kernel/error.hpp"

#include "curve_solver_run.hpp"

namespace kc {

namespace {

using Clock = std::chrono::steady_clock;
using RBox = std::vector<std::pair<Rational, Rational>>;
using DBox = std::vector<std::array<double, 2>>;

using solver_detail::enclosure;
using solver_detail::range_enclosure;

DBox to_dbox(const RBox& b) {
  DBox r(b.size());
  for (std::size_t j = 0; j < b.size(); ++j) r[j] = {b[j].first.to_double_down(), b[j].second.to_double_up()};
  return r;
}

/// A rational box containing a double box (a degenerate side is widened by one ulp).
RBox to_rbox(const DBox& b) {
  RBox r(b.size());
  for (std::size_t j = 0; j < b.size(); ++j) {
    double lo = b[j][0], hi = b[j][1];
    if (!(lo < hi)) {
      lo = std::nextafter(lo, -INFINITY);
      hi = std::nextafter(hi, INFINITY);
    }
    r[j] = {Rational(lo), Rational(hi)};
  }
  return r;
}

bool dboxes_touch(const DBox& a, const DBox& b) {
  for (std::size_t j = 0; j < a.size(); ++j)
    if (a[j][1] < b[j][0] || b[j][1] < a[j][0]) return false;
  return true;
}

/// p with unknown `var` fixed to s (s inside or on the boundary of p's domain for var); the
/// unknowns above var are renumbered down by one.
template <Scalar T>
BernsteinPoly<T> fix_axis(const BernsteinPoly<T>& p, int var, const Rational& s) {
  std::vector<BernsteinAxis> axes;
  for (BernsteinAxis ax : p.axes()) {
    if (ax.var == var) continue;
    if (ax.var > var) --ax.var;
    axes.push_back(ax);
  }
  const int a = p.axis_of(var);
  if (a < 0) return BernsteinPoly<T>(std::move(axes), p.coefficients());
  const BernsteinAxis& A = p.axes()[a];
  const BernsteinPoly<T>* src = &p;
  BernsteinPoly<T> left;
  int k = 0;
  if (s == A.lo) {
    k = 0;
  } else if (s == A.hi) {
    k = A.degree;
  } else {
    left = p.subdivide_local(a, (s - A.lo) / (A.hi - A.lo)).first;
    src = &left;
    k = A.degree;
  }
  std::size_t stride = 1;
  for (std::size_t b = a + 1; b < p.axes().size(); ++b) stride *= static_cast<std::size_t>(p.axes()[b].degree + 1);
  const std::size_t D = static_cast<std::size_t>(A.degree + 1);
  const auto& cf = src->coefficients();
  const std::size_t outer = cf.size() / (D * stride);
  std::vector<T> out;
  out.reserve(outer * stride);
  for (std::size_t o = 0; o < outer; ++o)
    for (std::size_t i = 0; i < stride; ++i) out.push_back(cf[o * D * stride + static_cast<std::size_t>(k) * stride + i]);
  return BernsteinPoly<T>(std::move(axes), std::move(out));
}

/// Determinants of the (n-1)x(n-1) minors of an (n-1) x n interval matrix: t_k = (-1)^k det(J
/// without column k), the generalised cross product of the rows.
std::vector<Interval> interval_cross_product(const std::vector<std::vector<Interval>>& J, int n) {
  // det of rows [r, n-1) on the columns in `mask` (|mask| = n-1-r), by Laplace along row r.
  std::map<std::pair<int, unsigned>, Interval> memo;
  auto det = [&](auto&& self, int r, unsigned mask) -> Interval {
    if (r == n - 1) return Interval(1);
    auto key = std::make_pair(r, mask);
    auto it = memo.find(key);
    if (it != memo.end()) return it->second;
    Interval acc(0);
    int sign = 1;
    for (int c = 0; c < n; ++c) {
      if (!(mask & (1u << c))) continue;
      Interval term = J[r][c] * self(self, r + 1, mask & ~(1u << c));
      acc = sign > 0 ? acc + term : acc - term;
      sign = -sign;
    }
    memo.emplace(key, acc);
    return acc;
  };
  std::vector<Interval> t(n);
  const unsigned all = (n >= 32) ? ~0u : ((1u << n) - 1u);
  for (int k = 0; k < n; ++k) {
    Interval d = det(det, 0, all & ~(1u << k));
    t[k] = (k % 2 == 0) ? d : -d;
  }
  return t;
}

template <Scalar T>
class CurveSolver {
 public:
  CurveSolver(const PolySystem<T>& sys, const CurveSolverOptions& opt) : sys_(sys), opt_(opt) {}

  CurveSolveResult run() {
    check_system(sys_);
    n_ = sys_.num_unknowns();
    if (n_ < 2 || static_cast<int>(sys_.equations.size()) != n_ - 1)
      throw DomainError("solve_curve needs one equation fewer than unknowns, and at least one equation (" +
                        std::to_string(sys_.equations.size()) + " equations, " + std::to_string(n_) + " unknowns)");
    if (n_ > 16) throw DomainError("solve_curve: at most 16 unknowns are supported");
    for (std::size_t k = 0; k < sys_.equations.size(); ++k) {
      bool zero = true;
      for (const auto& c : sys_.equations[k].coefficients()) zero = zero && sign_of(c) == Sign3::Zero;
      if (zero)
        throw DomainError("equation " + std::to_string(k) + " is identically zero: the solution set is not a curve");
    }
    start_ = Clock::now();
    for (const auto& e : sys_.equations) result_.stats.work_per_box += e.size() * e.axes().size();
    for (const auto& c : sys_.conditions) result_.stats.work_per_box += c.poly.size() * c.poly.axes().size();
    for (const auto& x : sys_.exclusions)
      for (const auto& p : x.positive) result_.stats.work_per_box += p.size() * p.axes().size();
    result_.certified_kernel = ScalarTraits<T>::certified;
    prepare_double_system();
    std::optional<Interval::UpwardRounding> upward;
    if constexpr (std::same_as<T, Interval>) upward.emplace();

    Node root;
    root.box = sys_.box;
    root.eqs = sys_.equations;
    for (const auto& c : sys_.conditions) root.conds.push_back(c.poly);
    for (const auto& x : sys_.exclusions) root.excl.push_back(x.positive);
    root.cert = new_cert_node(root.box, -1);
    std::vector<Node> stack;
    // A caller that gives a degenerate system up as a whole: look for a singular curve before
    // the domain's faces are solved (where one lies in a face, as when a contact sits at a
    // piece's end, those solves take seconds, and the rest of the solve would not be used).
    if (opt_.stop_on_degenerate && close_if_singular_curve(root)) {
      ++result_.stats.boxes;
    } else {
      domain_faces(root);
      stack.push_back(std::move(root));
    }
    while (!stack.empty()) {
      if (budget_exhausted() || (opt_.stop_on_degenerate && (result_.stats.degenerate_leaves > 0 ||
                                                             result_.stats.singular_curve_leaves > 0))) {
        result_.limit_reached = true;
        for (auto& nd : stack) close_leaf(nd, CurveLeaf::Budget, "budget: not examined");
        break;
      }
      Node nd = std::move(stack.back());
      stack.pop_back();
      process(std::move(nd), stack);
      progress(stack.size());
    }
    build_graph();
    if (!opt_.keep_certificate) result_.certificate = {};
    result_.stats.seconds = elapsed();
    result_.stats.work = work();
    if (opt_.progress) std::fprintf(stderr, "\n");
    return std::move(result_);
  }

 private:
  struct Node {
    RBox box;
    std::vector<BernsteinPoly<T>> eqs;
    std::vector<BernsteinPoly<T>> conds;
    std::vector<std::vector<BernsteinPoly<T>>> excl;  ///< per exclusion region, its polynomials
    int depth = 0;
    std::vector<int> points;                       ///< ids of the boundary points on the closed box
    std::vector<std::pair<int, Rational>> blind;   ///< planes x_var = value whose points are unknown
    std::vector<std::vector<double>> witnesses;    ///< points of a 2-dimensional part found above
    int cert = -1;
  };

  struct PointInfo {
    std::vector<int> cond_sign;  ///< per side-condition: +1 / -1 proved, 0 unknown
    bool crossing = false;       ///< a side-condition crossing inside a box
    bool on_domain = false;      ///< on the domain boundary
    bool ok = false;             ///< passed every test (proved with a certified kernel)
  };

  struct Arc {
    int leaf = -1;
    int a = -1, b = -1;
    std::vector<std::vector<double>> samples;  // from a to b
  };

  struct Lump {  // a leaf that is neither excluded nor an arc
    int cert;
    CurveLeaf kind;
    std::string reason;
    bool singular_curve = false;  ///< a singular curve crosses it (the singular-curve probe)
    std::vector<double> on_curve;  ///< ... through this point of it in the box (deflated Newton)
  };

  // ---- bookkeeping ------------------------------------------------------------------------

  double elapsed() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }
  std::size_t work() const {
    return (result_.stats.boxes + result_.stats.face_boxes) * result_.stats.work_per_box + polys_work_;
  }
  bool budget_exhausted() const {
    if (result_.stats.boxes >= opt_.max_boxes) return true;
    if (opt_.max_work > 0 && work() >= opt_.max_work) return true;
    if (opt_.time_limit_seconds > 0 && elapsed() > opt_.time_limit_seconds) return true;
    return false;
  }
  void progress(std::size_t pending) {
    if (!opt_.progress) return;
    double e = elapsed();
    if (e - last_progress_ < 0.5) return;
    last_progress_ = e;
    std::fprintf(stderr, "\rcurve: boxes %zu, pending %zu, arcs %zu, face solves %zu, elapsed %.1f s   ",
                 result_.stats.boxes, pending, result_.stats.arcs, result_.stats.face_solves, e);
  }

  int new_cert_node(const RBox& box, int parent) {
    CurveCertNode c;
    c.box = box;
    c.parent = parent;
    result_.certificate.nodes.push_back(std::move(c));
    return static_cast<int>(result_.certificate.nodes.size()) - 1;
  }

  int add_point(CurvePointCert p, PointInfo info) {
    result_.certificate.points.push_back(std::move(p));
    info_.push_back(std::move(info));
    return static_cast<int>(result_.certificate.points.size()) - 1;
  }

  void close_leaf(const Node& nd, CurveLeaf kind, const std::string& reason, int detail = -1) {
    CurveCertNode& c = result_.certificate.nodes[nd.cert];
    c.leaf = kind;
    c.detail = detail;
    c.points = nd.points;
    if (kind == CurveLeaf::Singular || kind == CurveLeaf::Unresolved || kind == CurveLeaf::Degenerate ||
        kind == CurveLeaf::Budget)
      lumps_.push_back({nd.cert, kind, reason, false, {}});
    if (kind == CurveLeaf::Singular) ++result_.stats.singular_leaves;
    if (kind == CurveLeaf::Degenerate) ++result_.stats.degenerate_leaves;
  }

  // ---- the system in double (tracing, polishing, the degeneracy probe) ---------------------

  void prepare_double_system() {
    const auto& src_exact = sys_.exact_equations;
    for (int i = 0; i < n_ - 1; ++i) {
      BernsteinPoly<double> e = (src_exact && static_cast<int>(src_exact->size()) == n_ - 1)
                                    ? (*src_exact)[i].template cast<double>()
                                    : sys_.equations[i].template cast<double>();
      double sc = 0;
      for (double c : e.coefficients()) sc = std::max(sc, std::abs(c));
      scale_.push_back(sc > 0 ? sc : 1.0);
      std::vector<BernsteinPoly<double>> d(n_);
      for (int j = 0; j < n_; ++j) d[j] = e.derivative(j);
      deq_.push_back(std::move(e));
      djac_.push_back(std::move(d));
    }
    for (const auto& c : sys_.conditions) dcond_.push_back({c.poly.template cast<double>(), c.sign});
    W_.resize(n_);
    for (int j = 0; j < n_; ++j) W_[j] = (sys_.box[j].second - sys_.box[j].first).to_double();
    // The singular-curve gate's scale with one equation (with more, it is J's largest singular value).
    if (n_ == 2)
      for (int j = 0; j < n_; ++j)
        for (double c : djac_[0][j].coefficients()) jref_ = std::max(jref_, std::abs(c) * W_[j] / scale_[0]);
    if (!(jref_ > 0)) jref_ = 1;
  }

  Eigen::VectorXd f_at(const std::vector<double>& x) const {
    Eigen::VectorXd f(n_ - 1);
    for (int i = 0; i < n_ - 1; ++i) f(i) = deq_[i].evaluate(x);
    return f;
  }
  Eigen::MatrixXd jac_at(const std::vector<double>& x) const {
    Eigen::MatrixXd J(n_ - 1, n_);
    for (int i = 0; i < n_ - 1; ++i)
      for (int j = 0; j < n_; ++j) J(i, j) = deq_[i].depends_on(j) ? djac_[i][j].evaluate(x) : 0.0;
    return J;
  }
  /// J at x with rows divided by the equations' scales and columns times the domain widths.
  Eigen::MatrixXd scaled_jac(const std::vector<double>& x) const {
    Eigen::MatrixXd J = jac_at(x);
    for (int i = 0; i < n_ - 1; ++i)
      for (int j = 0; j < n_; ++j) J(i, j) *= W_[j] / scale_[i];
    return J;
  }

  double rel_residual(const std::vector<double>& x) const {
    double r = 0;
    for (int i = 0; i < n_ - 1; ++i) r = std::max(r, std::abs(deq_[i].evaluate(x)) / scale_[i]);
    return r;
  }
  double norm_dist(const std::vector<double>& a, const std::vector<double>& b) const {
    double s = 0;
    for (int j = 0; j < n_; ++j) {
      double d = (a[j] - b[j]) / W_[j];
      s += d * d;
    }
    return std::sqrt(s);
  }

  /// Newton on {f = 0, v . x = level} from x; true when converged (relative residual <= 1e-12).
  bool newton_level(std::vector<double>& x, const std::vector<double>& v, double level) const {
    for (int it = 0; it < 12; ++it) {
      Eigen::MatrixXd A(n_, n_);
      A.topRows(n_ - 1) = jac_at(x);
      Eigen::VectorXd F(n_);
      F.head(n_ - 1) = f_at(x);
      double lv = 0;
      for (int j = 0; j < n_; ++j) {
        A(n_ - 1, j) = v[j];
        lv += v[j] * x[j];
      }
      F(n_ - 1) = lv - level;
      Eigen::VectorXd dx = dense::partial_lu_solve(A, F);
      if (!dx.allFinite()) return false;
      double step = 0;
      for (int j = 0; j < n_; ++j) {
        x[j] -= dx(j);
        step = std::max(step, std::abs(dx(j)) / W_[j]);
      }
      if (step < 1e-15) break;
    }
    for (double c : x)
      if (!std::isfinite(c)) return false;
    return rel_residual(x) <= 1e-12;
  }

  /// Levenberg-Marquardt onto the solution set, in coordinates scaled by the equations' sizes
  /// and the domain widths (robust where the gradients are dependent, as on a 2-dimensional part
  /// of the solution set); true when it converged (relative residual <= 1e-12).
  bool project(std::vector<double>& x) const {
    Eigen::VectorXd f = f_at(x);
    for (int i = 0; i < n_ - 1; ++i) f(i) /= scale_[i];
    double res = f.norm();
    double mu = 1e-6;
    for (int it = 0; it < 80; ++it) {
      if (rel_residual(x) <= 1e-13) return true;
      const Eigen::MatrixXd J = scaled_jac(x);
      const Eigen::MatrixXd JtJ = dense::gram(J);
      const Eigen::VectorXd g = dense::transpose_times(J, f);
      bool improved = false;
      for (int tries = 0; tries < 12 && !improved; ++tries) {
        Eigen::MatrixXd A = JtJ;
        A.diagonal().array() += mu * (1.0 + JtJ.diagonal().maxCoeff());
        Eigen::VectorXd dx = dense::ldlt_solve(A, g);
        if (!dx.allFinite()) return false;
        std::vector<double> y = x;
        for (int j = 0; j < n_; ++j) y[j] -= dx(j) * W_[j];
        Eigen::VectorXd fy = f_at(y);
        for (int i = 0; i < n_ - 1; ++i) fy(i) /= scale_[i];
        const double ry = fy.norm();
        if (ry < res) {
          x = y;
          f = fy;
          res = ry;
          mu = std::max(1e-12, mu * 0.1);
          improved = true;
        } else {
          mu *= 10;
        }
      }
      if (!improved) break;
    }
    return rel_residual(x) <= 1e-12;
  }

  /// Numerical rank test: the n-1 gradients (scaled by each equation's coefficient size and the
  /// domain widths) span at most n-2 dimensions at x.
  bool rank_deficient(const std::vector<double>& x, Eigen::MatrixXd* null2 = nullptr) const {
    const Eigen::MatrixXd J = scaled_jac(x);
    Eigen::MatrixXd V;
    const Eigen::VectorXd s = dense::singular_values(J, &V);
    const double smax = s(0), smin = s(s.size() - 1);
    bool def = smax <= 1e-10 || smin <= 1e-7 * smax;
    if (def && null2) *null2 = V.rightCols(2);
    return def;
  }

  // ---- per-box tests -------------------------------------------------------------------------

  int excluded_equation(const Node& nd) const {
    for (std::size_t i = 0; i < nd.eqs.size(); ++i) {
      Interval r = range_enclosure(nd.eqs[i]);
      if (r.lower() > 0 || r.upper() < 0) return static_cast<int>(i);
    }
    return -1;
  }

  /// The first exclusion region (PolySystem::exclusions) whose polynomials are all proved
  /// positive on the box, or -1.
  int excluded_region(const Node& nd) const {
    for (std::size_t k = 0; k < nd.excl.size(); ++k) {
      bool inside = true;
      for (const auto& p : nd.excl[k]) {
        const Interval r = range_enclosure(p);
        if (!r.is_valid() || !(r.lower() > 0)) {
          inside = false;
          break;
        }
      }
      if (inside) return static_cast<int>(k);
    }
    return -1;
  }

  /// +1: condition k certainly holds on the box; -1: certainly fails; 0: unknown.
  int condition_status(const Node& nd, std::size_t k) const {
    Interval r = range_enclosure(nd.conds[k]);
    const int s = sys_.conditions[k].sign;
    if (!r.is_valid()) return 0;
    if ((s > 0 && r.lower() > 0) || (s < 0 && r.upper() < 0)) return 1;
    if ((s > 0 && r.upper() <= 0) || (s < 0 && r.lower() >= 0)) return -1;
    return 0;
  }

  /// The interval Jacobian of the node's equations over its box (the Bernstein ranges of the
  /// partial derivatives); the derivatives are kept in jac_polys_ (for no_loop_polys).
  bool interval_jacobian(const Node& nd, std::vector<std::vector<Interval>>& J) {
    J.assign(n_ - 1, std::vector<Interval>(n_, Interval(0)));
    jac_polys_.resize(static_cast<std::size_t>(n_ - 1));
    for (int i = 0; i < n_ - 1; ++i) {
      jac_polys_[i].resize(static_cast<std::size_t>(n_));
      for (int j = 0; j < n_; ++j) {
        if (!nd.eqs[i].depends_on(j)) continue;
        jac_polys_[i][j] = nd.eqs[i].derivative(j);
        J[i][j] = range_enclosure(jac_polys_[i][j]);
        if (!J[i][j].is_valid() || !std::isfinite(J[i][j].lower()) || !std::isfinite(J[i][j].upper())) return false;
      }
    }
    return true;
  }

  /// No-loop test: [J(X); v^T] regular for v ~ the tangent at the centre. On success v is set.
  /// First with the interval matrix J(X); where that fails, with the preconditioner applied to
  /// the Jacobian's polynomials (no_loop_polys).
  bool no_loop(const Node& nd, const std::vector<std::vector<Interval>>& J, std::vector<double>& v) {
    Eigen::MatrixXd M(n_ - 1, n_);
    for (int i = 0; i < n_ - 1; ++i)
      for (int j = 0; j < n_; ++j) M(i, j) = J[i][j].mid();
    // Work in coordinates scaled by the domain widths (so that the direction is well balanced).
    Eigen::MatrixXd Ms = M;
    for (int i = 0; i < n_ - 1; ++i)
      for (int j = 0; j < n_; ++j) Ms(i, j) *= W_[j];
    Eigen::MatrixXd V;
    dense::singular_values(Ms, &V);
    Eigen::VectorXd ts = V.col(n_ - 1);  // null vector in scaled coordinates
    std::vector<double> vv(n_);
    for (int j = 0; j < n_; ++j) vv[j] = ts(j) / W_[j];  // v . x with x scaled back: v_j = ts_j / W_j
    // A = [M; v^T], C ~ A^-1.
    Eigen::MatrixXd A(n_, n_);
    A.topRows(n_ - 1) = M;
    for (int j = 0; j < n_; ++j) A(n_ - 1, j) = vv[j];
    Eigen::MatrixXd C;
    if (!dense::full_lu_inverse(A, C) || !C.allFinite()) return false;
    double norm = 0;  // the whole bound (no early exit): it decides whether to try the polynomials
    for (int r = 0; r < n_; ++r) {
      double row = 0;
      for (int k = 0; k < n_; ++k) {
        Interval b(r == k ? 1.0 : 0.0);
        for (int i = 0; i < n_ - 1; ++i)
          if (C(r, i) != 0) b -= Interval(C(r, i)) * J[i][k];
        b -= Interval(C(r, n_ - 1)) * Interval(vv[k]);
        if (!b.is_valid()) return false;
        row = (Interval(row) + abs(b)).upper();
      }
      norm = std::max(norm, row);
    }
    if (!(norm < 1)) {
      // The interval matrix forgets that the entries of J move together across X; an
      // ill-conditioned J (large C with cancelling entries) then fails in boxes where every
      // J(x) passes. A try costs about a box (0.42 ms against 0.35 ms per box on
      // irit-example-1), so above polynomial_no_loop_below it is tried only while it pays in
      // this solve (see that option).
      if (!opt_.polynomial_no_loop || !std::isfinite(norm)) return false;
      const bool high = !(norm < opt_.polynomial_no_loop_below);
      HighBand* band = nullptr;
      if (high) {
        // Each band of the interval bound keeps its own account: the pass rate falls with the
        // bound, and on an ill-conditioned tuple the band just above the threshold can pay
        // while the rest do not.
        double b = norm / opt_.polynomial_no_loop_below;
        std::size_t k = 0;
        while (k + 1 < kHighBands && b >= kHighBandRatio) {
          b /= kHighBandRatio;
          ++k;
        }
        band = &high_[k];
        const bool paying = band->tried < kHighProbe || 4 * band->proved >= band->tried;
        if (!paying && ++band->skipped % kHighReprobe != 0) return false;
        ++band->tried;
      }
      ++result_.stats.no_loop_polys_tried;
      polys_work_ += result_.stats.work_per_box;
      if (!no_loop_polys(nd, vv, C)) return false;
      ++result_.stats.no_loop_polys_proved;
      if (band) ++band->proved;
    }
    v = vv;
    return true;
  }

  /// The no-loop test on the polynomials: for every x in X, ||I - C [J(x); v^T]||_inf < 1, with
  /// each entry delta_rk - C_r,n v_k - sum_i C_ri df_i/dx_k (x) bounded over X by the Bernstein
  /// range of that one polynomial (the derivatives raised to common degrees, combined
  /// coefficient by coefficient in T). Then every [J(x); v^T] is invertible, which is all the
  /// no-loop argument uses (proofs/curve_solver.md section 2).
  bool no_loop_polys(const Node& nd, const std::vector<double>& vv, const Eigen::MatrixXd& C) const {
    std::vector<Interval> row(n_, Interval(0));
    std::vector<BernsteinPoly<T>> D;
    std::vector<int> eq;  // D[e] is df_{eq[e]} / dx_k
    std::vector<T> g;
    for (int k = 0; k < n_; ++k) {
      // Column k: the df_i / dx_k that are not identically 0, on the box, raised to common axes.
      D.clear();
      eq.clear();
      for (int i = 0; i < n_ - 1; ++i)
        if (nd.eqs[i].depends_on(k)) {
          D.push_back(jac_polys_[i][k]);
          eq.push_back(i);
        }
      if (!solver_detail::raise_to_common_axes(D, nd.box, 40000)) return false;
      const std::size_t m = D.empty() ? 1 : D.front().size();  // none depends on x_k: constants
      for (int r = 0; r < n_; ++r) {
        const T c0 = from_double<T>(r == k ? 1.0 : 0.0) - from_double<T>(C(r, n_ - 1)) * from_double<T>(vv[k]);
        g.assign(m, c0);
        for (std::size_t e = 0; e < D.size(); ++e) {
          if (C(r, eq[e]) == 0) continue;
          const T y = from_double<T>(C(r, eq[e]));
          const auto& c = D[e].coefficients();
          for (std::size_t q = 0; q < m; ++q) g[q] = g[q] - y * c[q];
        }
        double big = 0;
        for (const T& e : g) {
          const double lo = lower_of(e), hi = upper_of(e);
          if (!(lo <= hi) || !std::isfinite(lo) || !std::isfinite(hi)) return false;
          big = std::max({big, -lo, hi});
        }
        row[r] += Interval(big);
        if (!(row[r].upper() < 1)) return false;
      }
    }
    return true;
  }

  /// Combinations of the equations for the preconditioned tests, as rows (one coefficient per
  /// equation): the rows of Y ~ the inverse of the n-1 columns of J(centre) with the largest
  /// minor, then (with two equations or more) the combinations M v_j, j < n-1: sigma_j times
  /// the left singular vectors of the scaled J(centre). Where J is ill-conditioned every row of
  /// Y is nearly the combination of the smallest singular value, so Y alone sees a box from one
  /// direction; the singular combinations see it from n-1 orthogonal ones. Empty when the
  /// columns cannot be inverted.
  Eigen::MatrixXd combination_rows(const std::vector<std::vector<Interval>>& J) const {
    Eigen::MatrixXd M(n_ - 1, n_);
    for (int i = 0; i < n_ - 1; ++i)
      for (int j = 0; j < n_; ++j) M(i, j) = J[i][j].mid() * W_[j];
    Eigen::MatrixXd V;
    dense::singular_values(M, &V);
    Eigen::VectorXd t = V.col(n_ - 1);
    int drop = 0;
    for (int j = 1; j < n_; ++j)
      if (std::abs(t(j)) > std::abs(t(drop))) drop = j;
    Eigen::MatrixXd S(n_ - 1, n_ - 1);
    for (int i = 0; i < n_ - 1; ++i)
      for (int j = 0, c = 0; j < n_; ++j)
        if (j != drop) S(i, c++) = J[i][j].mid();
    Eigen::MatrixXd Y;
    if (!dense::full_lu_inverse(S, Y) || !Y.allFinite()) return {};
    if (n_ == 2) return Y;
    Eigen::MatrixXd Z(2 * (n_ - 1), n_ - 1);
    Z.topRows(n_ - 1) = Y;
    for (int j = 0; j < n_ - 1; ++j)
      for (int i = 0; i < n_ - 1; ++i) {
        double z = 0;
        for (int k = 0; k < n_; ++k) z += M(i, k) * V(k, j);
        Z(n_ - 1 + j, i) = z;
      }
    return Z;
  }

  /// The coefficients of sum_i Z(r, i) E_i (E raised to common axes) in g.
  void combine_row(const std::vector<BernsteinPoly<T>>& E, const Eigen::MatrixXd& Z, int r, std::vector<T>& g) const {
    const std::size_t m = E[0].size();
    g.assign(m, T(0));
    for (int i = 0; i < n_ - 1; ++i) {
      if (Z(r, i) == 0) continue;
      const T y = from_double<T>(Z(r, i));
      const auto& c = E[i].coefficients();
      for (std::size_t k = 0; k < m; ++k) g[k] = g[k] + y * c[k];
    }
  }

  /// Bernstein range of the combinations of combination_rows: every zero of f is a zero of
  /// every combination of the equations.
  bool preconditioned_excluded(const Node& nd, const std::vector<std::vector<Interval>>& J) const {
    const Eigen::MatrixXd Z = combination_rows(J);
    if (Z.size() == 0) return false;
    // Raise every equation once to the common axes and degrees; then each combination is a plain
    // weighted sum of coefficient vectors. (Two unknowns: always; more: up to 20,000 coefficients.)
    std::vector<BernsteinPoly<T>> E = nd.eqs;
    if (!solver_detail::raise_to_common_axes(E, nd.box, n_ < 3 ? INFINITY : 20000)) return false;
    std::vector<T> g;
    for (int r = 0; r < Z.rows(); ++r) {
      combine_row(E, Z, r, g);
      double lo = INFINITY, hi = -INFINITY;
      bool straddles = false;
      for (const T& c : g) {
        const double cl = lower_of(c), ch = upper_of(c);
        if (!(cl <= ch)) {
          straddles = true;  // NaN: no conclusion
          break;
        }
        lo = std::min(lo, cl);
        hi = std::max(hi, ch);
        if (lo <= 0 && hi >= 0) {
          straddles = true;
          break;
        }
      }
      if (!straddles && (lo > 0 || hi < 0)) return true;
    }
    return false;
  }

  /// A box inside nd.box that holds every zero of the equations in it (the projected
  /// polyhedron bound): for each combination g of combination_rows and each unknown x_k, the
  /// points (i / d_k, coefficients of g with index i along x_k) have a convex hull that holds
  /// the graph of g over the box, so every zero of g has its local x_k where that hull meets
  /// c = 0. None when nothing is gained or the bound is not finite; `empty` when a combination
  /// certainly has no zero on the box.
  std::optional<RBox> zero_hull(const Node& nd, const std::vector<std::vector<Interval>>& J, bool& empty) const {
    empty = false;
    const Eigen::MatrixXd Z = combination_rows(J);
    if (Z.size() == 0) return std::nullopt;
    std::vector<BernsteinPoly<T>> E = nd.eqs;
    if (!solver_detail::raise_to_common_axes(E, nd.box, n_ < 3 ? INFINITY : 20000)) return std::nullopt;
    const auto& axes = E[0].axes();
    std::vector<double> tlo(n_, 0.0), thi(n_, 1.0);
    std::vector<T> g;
    std::vector<double> cmin, cmax;
    for (int r = 0; r < Z.rows(); ++r) {
      combine_row(E, Z, r, g);
      std::size_t stride = g.size();
      for (const auto& ax : axes) {
        const std::size_t d = static_cast<std::size_t>(ax.degree);
        stride /= d + 1;
        if (d == 0) continue;
        cmin.assign(d + 1, INFINITY);
        cmax.assign(d + 1, -INFINITY);
        for (std::size_t q = 0; q < g.size(); ++q) {
          const std::size_t i = (q / stride) % (d + 1);
          const double lo = lower_of(g[q]), hi = upper_of(g[q]);
          if (!(lo <= hi) || !std::isfinite(lo) || !std::isfinite(hi)) return std::nullopt;
          cmin[i] = std::min(cmin[i], lo);
          cmax[i] = std::max(cmax[i], hi);
        }
        // Where the hull of the points (i / d, cmin_i), (i / d, cmax_i) meets c = 0: the
        // crossings of the segments between points of opposite signs, and the columns that
        // hold 0 (outward: each crossing is an interval).
        double a = INFINITY, b = -INFINITY;
        const Interval dd(static_cast<double>(d));
        for (std::size_t i = 0; i <= d; ++i) {
          if (cmin[i] <= 0 && cmax[i] >= 0) {
            const Interval ti = Interval(static_cast<double>(i)) / dd;
            a = std::min(a, ti.lower());
            b = std::max(b, ti.upper());
          }
          for (std::size_t j = i + 1; j <= d; ++j)
            for (double ci : {cmin[i], cmax[i]})
              for (double cj : {cmin[j], cmax[j]}) {
                if (!((ci < 0 && cj > 0) || (ci > 0 && cj < 0))) continue;
                const Interval ti = Interval(static_cast<double>(i)) / dd, tj = Interval(static_cast<double>(j)) / dd;
                const Interval x = ti + (tj - ti) * (Interval(-ci) / (Interval(cj) - Interval(ci)));
                a = std::min(a, x.lower());
                b = std::max(b, x.upper());
              }
        }
        if (!(a <= b)) {  // the hull misses c = 0: g, so f, has no zero on the box
          empty = a == INFINITY && b == -INFINITY;
          return std::nullopt;
        }
        tlo[ax.var] = std::max(tlo[ax.var], a);
        thi[ax.var] = std::min(thi[ax.var], b);
      }
    }
    RBox out = nd.box;
    bool gained = false;
    for (int k = 0; k < n_; ++k) {
      if (!(tlo[k] <= thi[k])) return std::nullopt;
      const Rational w = nd.box[k].second - nd.box[k].first;
      if (tlo[k] > 0) out[k].first = nd.box[k].first + Rational(tlo[k]) * w;
      if (thi[k] < 1) out[k].second = nd.box[k].first + Rational(thi[k]) * w;
      if (!(out[k].first < out[k].second)) return std::nullopt;
      gained = gained || (thi[k] - tlo[k] < 0.9);
    }
    if (!gained) return std::nullopt;
    return out;
  }

  enum class HullNoLoop { Failed, Proved, Empty };

  /// The no-loop test on the zero hull: every zero of the equations in nd.box lies in
  /// zero_hull's box X', so the no-loop argument needs [J(x); v^T] regular on X' only
  /// (proofs/curve_solver.md section 2). The hull is taken again on X' (the equations
  /// restricted to it, a new J and new combinations) while it shrinks, up to kHullRounds times;
  /// each round counts as a box of work. Proved: v is set, and the box the test passed on is
  /// kept in the node's certificate. Empty: a combination has no zero on X' (nor on nd.box).
  HullNoLoop no_loop_on_zero_hull(const Node& nd, const std::vector<std::vector<Interval>>& J, std::vector<double>& v) {
    const Node* cur = &nd;
    const std::vector<std::vector<Interval>>* cur_j = &J;
    Node sub;
    std::vector<std::vector<Interval>> sub_j;
    for (int round = 0; round < kHullRounds; ++round) {
      bool empty = false;
      std::optional<RBox> h = zero_hull(*cur, *cur_j, empty);
      ++result_.stats.no_loop_hulls_tried;
      polys_work_ += result_.stats.work_per_box;
      if (empty) return HullNoLoop::Empty;
      if (!h) return HullNoLoop::Failed;
      Node next;
      next.box = std::move(*h);
      next.eqs.reserve(cur->eqs.size());
      for (const auto& e : cur->eqs) next.eqs.push_back(e.restrict_to_box(next.box));
      sub = std::move(next);
      cur = &sub;
      if (!interval_jacobian(sub, sub_j)) return HullNoLoop::Failed;
      cur_j = &sub_j;
      if (no_loop(sub, sub_j, v)) {
        ++result_.stats.no_loop_hulls_proved;
        result_.certificate.nodes[nd.cert].no_loop_box = sub.box;
        return HullNoLoop::Proved;
      }
    }
    return HullNoLoop::Failed;
  }
  static constexpr int kHullRounds = 8;

  static constexpr int kRefreshDepth = 8;

  /// The system's equations re-expressed on a box (one restriction: tight coefficients).
  /// In a small box the coefficients in T lose their relative accuracy (rounding errors are
  /// relative to the coefficients on the whole domain), so there the exact equations, when known,
  /// are restricted exactly and then converted.
  std::vector<BernsteinPoly<T>> fresh_equations(const RBox& box) const {
    std::vector<BernsteinPoly<T>> e;
    e.reserve(sys_.equations.size());
    const bool exact = sys_.exact_equations && static_cast<int>(sys_.exact_equations->size()) == n_ - 1 &&
                       !std::same_as<T, Rational> && max_rel_width(box) < kExactRestrictWidth;
    for (int i = 0; i < n_ - 1; ++i)
      e.push_back(exact ? (*sys_.exact_equations)[i].restrict_to_box(box).template cast<T>()
                        : sys_.equations[i].restrict_to_box(box));
    return e;
  }
  static constexpr double kExactRestrictWidth = 1.0 / 1024;

  bool blind(const Node& nd) const {
    for (const auto& [var, val] : nd.blind)
      if (nd.box[var].first == val || nd.box[var].second == val) return true;
    return false;
  }

  double max_rel_width(const RBox& b) const {
    double m = 0;
    for (int j = 0; j < n_; ++j) m = std::max(m, (b[j].second - b[j].first).to_double() / W_[j]);
    return m;
  }

  /// The 2-dimensional probe: the solution set near the box looks like a surface (rank-deficient
  /// Jacobian at a projected point and at four projected neighbours spanning two directions).
  /// Is the solution set 2-dimensional at the solution point p? (Rank-deficient Jacobian at p and
  /// at four projected neighbours at distance h that span two directions.) Returns the null
  /// directions at p in `N` when it is.
  bool surface_at(const std::vector<double>& p, double h, Eigen::MatrixXd& N) const {
    if (!rank_deficient(p, &N)) return false;
    Eigen::MatrixXd D(n_, 4);
    int col = 0;
    for (int e = 0; e < 2; ++e)
      for (double sgn : {1.0, -1.0}) {
        std::vector<double> q = p;
        for (int j = 0; j < n_; ++j) q[j] += sgn * h * N(j, e) * W_[j];
        if (!project(q) || !rank_deficient(q)) return false;
        for (int j = 0; j < n_; ++j) D(j, col) = (q[j] - p[j]) / W_[j];
        if (D.col(col).norm() < 0.3 * h) return false;
        ++col;
      }
    return dense::singular_values(D)(1) >= 0.2 * h;
  }

  /// The 2-dimensional probe. Start points: the node's witnesses (points of a 2-dimensional part
  /// found in an ancestor), the centre and a few fixed points of the box, and `extra` (e.g. the
  /// centres of a failed plane solve's clusters), each projected onto the solution set. On
  /// success the node's witnesses are replaced by a grid of points spread over that part.
  bool probe_2d(Node& nd, const std::vector<std::vector<double>>& extra = {}) const {
    if (n_ < 3) return false;  // one equation in two unknowns: a non-zero polynomial's zero set is a curve
    const DBox db = to_dbox(nd.box);
    auto inside = [&](const std::vector<double>& x, double grow) {
      for (int j = 0; j < n_; ++j) {
        double w = db[j][1] - db[j][0];
        if (x[j] < db[j][0] - grow * w || x[j] > db[j][1] + grow * w) return false;
      }
      return true;
    };
    double wmin = 1;
    for (int j = 0; j < n_; ++j) wmin = std::min(wmin, (db[j][1] - db[j][0]) / W_[j]);
    const double h = 0.02 * wmin;
    std::vector<std::vector<double>> starts;
    for (const auto& w : nd.witnesses)
      if (inside(w, 0)) starts.push_back(w);
    for (int start = 0; start < 5; ++start) {
      std::vector<double> p(n_);
      for (int j = 0; j < n_; ++j) {
        double f = 0.5;
        if (start > 0) f = 0.1 + 0.8 * std::fmod(start * (0.6180339887498949 + 0.1 * j) + 0.3 * j, 1.0);
        p[j] = db[j][0] + f * (db[j][1] - db[j][0]);
      }
      starts.push_back(p);
    }
    for (const auto& e : extra) starts.push_back(e);
    int tried = 0;
    for (auto p : starts) {
      if (++tried > 12) break;
      if (!project(p) || !inside(p, 0.05) || !conditions_hold(p)) continue;
      Eigen::MatrixXd N;
      if (!surface_at(p, h, N)) continue;
      // Spread witnesses over the surface inside the box: a breadth-first walk on a grid of
      // spacing 0.2 (box widths), each point projected and checked for rank deficiency.
      const double H = 0.2 * wmin;
      std::vector<std::vector<double>> found{p};
      for (std::size_t k = 0; k < found.size() && found.size() < kMaxWitnesses; ++k) {
        Eigen::MatrixXd Nk;
        if (!rank_deficient(found[k], &Nk)) continue;
        for (int e = 0; e < 2; ++e)
          for (double sgn : {1.0, -1.0}) {
            std::vector<double> q = found[k];
            for (int j = 0; j < n_; ++j) q[j] += sgn * H * Nk(j, e) * W_[j];
            if (!project(q) || !inside(q, 0) || !conditions_hold(q) || !rank_deficient(q)) continue;
            bool near = false;
            for (const auto& w : found) near = near || norm_dist(w, q) < 0.5 * H;
            if (!near && found.size() < kMaxWitnesses) found.push_back(q);
          }
      }
      nd.witnesses = std::move(found);
      return true;
    }
    return false;
  }
  static constexpr std::size_t kMaxWitnesses = 400;

  // ---- the singular-curve probe (numerical: it decides where to give up, never a claim) ----

  /// The deflated system at (x, lambda), in scaled unknowns: f / scale (n-1 rows), Js^T lambda
  /// (n rows: lambda is a left null vector of the scaled Jacobian), |lambda|^2 - 1 (one row).
  /// Its Jacobian A (2n x (2n-1)); the derivative of Js^T lambda by central differences.
  void deflated_at(const std::vector<double>& x, const Eigen::VectorXd& lambda, Eigen::VectorXd& G,
                   Eigen::MatrixXd* A) const {
    const int m = n_ - 1;
    const Eigen::MatrixXd Js = scaled_jac(x);
    G.resize(2 * n_);
    const Eigen::VectorXd f = f_at(x);
    for (int i = 0; i < m; ++i) G(i) = f(i) / scale_[i];
    G.segment(m, n_) = dense::transpose_times(Js, lambda);
    G(2 * n_ - 1) = lambda.squaredNorm() - 1;
    if (!A) return;
    A->setZero(2 * n_, n_ + m);
    A->block(0, 0, m, n_) = Js;
    constexpr double eps = 1e-6;
    for (int k = 0; k < n_; ++k) {
      std::vector<double> xp = x, xm = x;
      xp[k] += eps * W_[k];
      xm[k] -= eps * W_[k];
      const Eigen::VectorXd d = (dense::transpose_times(scaled_jac(xp), lambda) -
                                 dense::transpose_times(scaled_jac(xm), lambda)) / (2 * eps);
      A->block(m, k, n_, 1) = d;
    }
    A->block(m, n_, n_, m) = Js.transpose();
    A->block(2 * n_ - 1, n_, 1, m) = 2 * lambda.transpose();
  }

  /// The size against which the probe measures J's rank deficiency at a point: J's largest
  /// entry there, or with one equation (whose gradient vanishes on a singular curve) jref_.
  double jac_size(const Eigen::MatrixXd& Js) const {
    return n_ == 2 ? jref_ : std::max(1e-300, Js.cwiseAbs().maxCoeff());
  }

  /// Levenberg-Marquardt on the deflated system from (x, lambda). True when it reaches a point
  /// with f's relative residual <= 1e-12 and |Js^T lambda| <= 1e-10 jac_size (a point of the
  /// solution set where the gradients span at most n-2 dimensions). Where the solution set is a
  /// regular curve, the second bound cannot be met unless J's smallest singular value there is
  /// below about 1e-10 of its size (on the deformable corridor's most ill-conditioned tuple J's
  /// singular values run from 2.1 down to 4e-4).
  bool deflate(std::vector<double>& x, Eigen::VectorXd& lambda) const {
    const int m = n_ - 1;
    Eigen::VectorXd G;
    Eigen::MatrixXd A;
    deflated_at(x, lambda, G, &A);
    double res = G.norm(), mu = 1e-6;
    auto converged = [&](const Eigen::VectorXd& g) {
      return rel_residual(x) <= 1e-12 && g.segment(m, n_).cwiseAbs().maxCoeff() <= 1e-10 * jac_size(A.block(0, 0, m, n_));
    };
    for (int it = 0; it < 60; ++it) {
      if (converged(G)) return true;
      const Eigen::MatrixXd AtA = dense::gram(A);
      const Eigen::VectorXd g = dense::transpose_times(A, G);
      bool improved = false;
      for (int tries = 0; tries < 12 && !improved; ++tries) {
        Eigen::MatrixXd B = AtA;
        B.diagonal().array() += mu * (1.0 + AtA.diagonal().maxCoeff());
        const Eigen::VectorXd dz = dense::ldlt_solve(B, g);
        if (!dz.allFinite()) return false;
        std::vector<double> y = x;
        for (int j = 0; j < n_; ++j) y[j] -= dz(j) * W_[j];
        const Eigen::VectorXd ly = lambda - dz.segment(n_, m);
        Eigen::VectorXd Gy;
        deflated_at(y, ly, Gy, nullptr);
        if (Gy.allFinite() && Gy.norm() < res) {
          x = y;
          lambda = ly;
          res = Gy.norm();
          deflated_at(x, lambda, G, &A);
          mu = std::max(1e-12, mu * 0.1);
          improved = true;
        } else {
          mu *= 10;
        }
      }
      if (!improved) break;
    }
    return converged(G);
  }

  /// The unit tangent (scaled unknowns, then lambda) of the deflated system's solution set at a
  /// converged point, or false where that set is not a curve there: A has full rank (an
  /// isolated singular point, a crossing or a cusp), or its two smallest singular values are
  /// both near 0 (a 2-dimensional part, left to the 2-dimensional probe, or a worse singularity).
  bool deflated_tangent(const std::vector<double>& x, const Eigen::VectorXd& lambda, Eigen::VectorXd& t) const {
    Eigen::VectorXd G;
    Eigen::MatrixXd A, V;
    deflated_at(x, lambda, G, &A);
    const Eigen::VectorXd sv = dense::singular_values(A, &V);
    const int k = static_cast<int>(sv.size());
    if (k < 2 || !(sv(k - 1) <= 1e-6 * sv(0)) || !(sv(k - 2) > 1e-6 * sv(0))) return false;
    t = V.col(k - 1);
    const double ty = t.head(n_).norm();
    if (!(ty > 1e-3)) return false;  // lambda turns while x stays: not a curve of x
    t /= ty;
    return true;
  }

  /// Whether a curve of singular points of the solution set (every point: f = 0 and the
  /// gradients span n-2 dimensions, both to rounding) runs across the box: from a projected
  /// point where J is nearly rank-deficient, deflated Newton reaches such a point, and a walk
  /// along the deflated system's tangent, corrected at each step, leaves the box (or meets a
  /// side-condition's boundary) in both directions, or closes. Numerical, in double.
  bool singular_curve_through(const Node& nd, std::vector<double>& on_curve) const {
    const DBox db = to_dbox(nd.box);
    auto inside = [&](const std::vector<double>& x, double grow) {
      for (int j = 0; j < n_; ++j) {
        const double w = db[j][1] - db[j][0];
        if (x[j] < db[j][0] - grow * w || x[j] > db[j][1] + grow * w) return false;
      }
      return true;
    };
    double wmin = 1, wmax = 0;
    for (int j = 0; j < n_; ++j) {
      const double w = (db[j][1] - db[j][0]) / W_[j];
      wmin = std::min(wmin, w);
      wmax = std::max(wmax, w);
    }
    // The step, in scaled unknowns; at least 1e-3 of the domain, so that a tiny box around a
    // singular point (a cusp: deflation there converges only slowly and to a tolerance) does not
    // look like a curve across it: every step must move that far along the singular points.
    const double H = std::max({0.1 * wmin, wmax / 48, 1e-3});
    // Starts: the box's centre and one more point of it, then its boundary points (on the
    // solution set already: near a singular curve the projection of an inner point may slide
    // far along the flat directions and out of the box), at most four in all.
    std::vector<std::vector<double>> starts;
    for (int start = 0; start < 2; ++start) {
      std::vector<double> p(n_);
      for (int j = 0; j < n_; ++j) {
        double f = 0.5;
        if (start > 0) f = 0.1 + 0.8 * std::fmod(start * (0.6180339887498949 + 0.1 * j) + 0.3 * j, 1.0);
        p[j] = db[j][0] + f * (db[j][1] - db[j][0]);
      }
      starts.push_back(std::move(p));
    }
    for (std::size_t k = 0; k < nd.points.size() && starts.size() < 4; ++k)
      starts.push_back(result_.certificate.points[static_cast<std::size_t>(nd.points[k])].point);
    int regular = 0;
    for (auto& p : starts) {
      if (static_cast<int>(p.size()) != n_ || !project(p) || !inside(p, 0.05) || !conditions_hold(p)) continue;
      Eigen::MatrixXd U;
      const Eigen::MatrixXd Jp = scaled_jac(p);
      const Eigen::VectorXd s = dense::singular_values(Jp.transpose(), &U);
      // Far from rank-deficient (on a singular curve a projected point, relative residual
      // 1e-13, has s_min near 1e-6 of J's size): no deflation; after two such points, none.
      // Where the gate passes on a regular curve, deflation fails: the gate only saves its cost.
      if (!(s(s.size() - 1) <= 1e-4 * (n_ == 2 ? jref_ : s(0)))) {
        if (++regular == 2) break;
        continue;
      }
      Eigen::VectorXd lambda = U.col(U.cols() - 1);
      if (!deflate(p, lambda) || !inside(p, 0.05)) continue;
      std::vector<double> in_box;  // a point of the singular curve inside the box, for the report
      if (inside(p, 1e-9)) in_box = p;
      Eigen::VectorXd t0;
      if (!deflated_tangent(p, lambda, t0)) continue;
      int ends = 0;
      bool closed = false;
      for (double dir : {1.0, -1.0}) {
        std::vector<double> x = p;
        Eigen::VectorXd lam = lambda, t = dir * t0;
        bool ended = false;
        for (int step = 0; step < 64 && !ended; ++step) {
          std::vector<double> y = x;
          for (int j = 0; j < n_; ++j) y[j] += H * t(j) * W_[j];
          Eigen::VectorXd ly = lam + H * t.tail(n_ - 1);
          ly.normalize();
          // Singular points end here (the polynomials extend beyond the box and the
          // side-conditions' boundaries, so deflation must converge there too), or no
          // progress along a curve: not a singular curve.
          if (!deflate(y, ly) || norm_dist(x, y) < 0.5 * H) break;
          if (!inside(y, 1e-6) || !conditions_hold(y)) {
            ended = true;
            break;
          }
          if (in_box.empty() && inside(y, 1e-9)) in_box = y;
          if (step > 2 && norm_dist(y, p) < 0.5 * H) {
            closed = true;
            ended = true;
            break;
          }
          Eigen::VectorXd tn;
          if (!deflated_tangent(y, ly, tn)) break;
          if (tn.dot(t) < 0) tn = -tn;
          x = std::move(y);
          lam = std::move(ly);
          t = std::move(tn);
        }
        if (!ended) break;
        ++ends;
        if (closed) break;
      }
      // The curve must meet the box itself, not only pass within 5% of it.
      if ((closed || ends == 2) && !in_box.empty()) {
        on_curve = std::move(in_box);
        return true;
      }
    }
    return false;
  }

  /// Closes the node as a Singular leaf when the singular-curve probe finds a singular curve
  /// across it (see CurveSolverOptions::detect_singular_curve: every candidate until the probe
  /// fails, then about one in (failures / 2)). With stop_on_degenerate the solve stops at the
  /// first one anyway, so the probe runs in boxes of any size.
  bool close_if_singular_curve(const Node& nd) {
    if (!opt_.detect_singular_curve) return false;
    if (!opt_.stop_on_degenerate && max_rel_width(nd.box) > opt_.degenerate_probe_width) return false;
    if (sc_candidates_++ < sc_next_) return false;
    ++result_.stats.singular_curve_probes;
    std::vector<double> on_curve;
    if (!singular_curve_through(nd, on_curve)) {
      ++sc_failed_;
      sc_next_ = sc_candidates_ + sc_failed_ / 2;
      return false;
    }
    sc_next_ = sc_candidates_;
    ++result_.stats.singular_curve_leaves;
    close_leaf(nd, CurveLeaf::Singular,
               "a singular curve crosses the box: the equations meet tangentially all along a curve "
               "(numerical probe); subdivision cannot certify it");
    lumps_.back().singular_curve = true;
    lumps_.back().on_curve = std::move(on_curve);
    return true;
  }

  /// Every side-condition holds at x with its sign, with a margin (double: for the probe only).
  /// A 2-dimensional part that lies where a side-condition fails is not part of the solution set
  /// (the diagonal family of a 2-contact system lies inside the margin condition's strip).
  bool conditions_hold(const std::vector<double>& x) const {
    for (const auto& [poly, sign] : dcond_) {
      double sc = 0;
      for (double c : poly.coefficients()) sc = std::max(sc, std::abs(c));
      if (!(sign * poly.evaluate(x) > 1e-9 * sc)) return false;
    }
    return true;
  }

  // ---- boundary points -------------------------------------------------------------------

  /// The zero-dimensional solve on the face x_var = s of box `box` (the node's equations).
  std::optional<SolveResult> face_solve(const std::vector<BernsteinPoly<T>>& eqs, const RBox& box, int var,
                                        const Rational& s) {
    PolySystem<T> face;
    for (int j = 0; j < n_; ++j) {
      if (j == var) continue;
      face.names.push_back("x" + std::to_string(j));
      face.box.push_back(box[j]);
    }
    for (const auto& e : eqs) face.equations.push_back(fix_axis(e, var, s));
    SolverOptions zo;
    double fw = 0;
    for (const auto& b : face.box) fw = std::max(fw, (b.second - b.first).to_double());
    zo.tolerance = std::max(1e-300, 1e-6 * fw);
    zo.max_boxes = opt_.face_max_boxes;
    zo.polynomial_krawczyk = opt_.polynomial_krawczyk;
    if (opt_.time_limit_seconds > 0) zo.time_limit_seconds = std::max(1e-3, opt_.time_limit_seconds - elapsed());
    ++result_.stats.face_solves;
    try {
      SolveResult r = solve_zero_dim(face, zo);
      result_.stats.face_boxes += r.stats.boxes;
      result_.stats.krawczyk_polys_tried += r.stats.krawczyk_polys_tried;
      result_.stats.krawczyk_polys_decided += r.stats.krawczyk_polys_decided;
      return r;
    } catch (const DomainError&) {
      return std::nullopt;  // an identically zero equation on the face: the curve may lie in it
    }
  }

  std::vector<double> lift(const std::vector<double>& y, int var, double s) const {
    std::vector<double> x;
    x.reserve(n_);
    for (int j = 0, k = 0; j < n_; ++j) x.push_back(j == var ? s : y[k++]);
    return x;
  }
  DBox lift_box(const DBox& y, int var, double lo, double hi) const {
    DBox x;
    for (int j = 0, k = 0; j < n_; ++j) x.push_back(j == var ? std::array<double, 2>{lo, hi} : y[k++]);
    return x;
  }

  /// Newton on {f = 0, x_var = s} in double, kept while it stays in `box` and lowers the residual.
  void polish_point(std::vector<double>& x, int var, const DBox& box) const {
    double res = rel_residual(x);
    for (int it = 0; it < 4 && res > 0; ++it) {
      Eigen::MatrixXd A(n_, n_);
      A.topRows(n_ - 1) = jac_at(x);
      A.row(n_ - 1).setZero();
      Eigen::VectorXd F(n_);
      F.head(n_ - 1) = f_at(x);
      F(n_ - 1) = 0;
      if (var >= 0) {
        A(n_ - 1, var) = 1;
      } else {
        break;
      }
      Eigen::VectorXd dx = dense::full_lu_solve(A, F);
      std::vector<double> y = x;
      bool in = dx.allFinite();
      for (int j = 0; j < n_ && in; ++j) {
        y[j] = x[j] - dx(j);
        in = y[j] >= box[j][0] && y[j] <= box[j][1];
      }
      if (!in) break;
      double ry = rel_residual(y);
      if (!(ry < res)) break;
      x = y;
      res = ry;
    }
  }

  /// Signs of every side-condition over a (tiny) box around a point.
  std::vector<int> condition_signs(const DBox& box) const {
    std::vector<int> s(sys_.conditions.size(), 0);
    if (sys_.conditions.empty()) return s;
    const RBox rb = to_rbox(box);
    for (std::size_t k = 0; k < sys_.conditions.size(); ++k) {
      Sign3 g = sys_.conditions[k].poly.restrict_to_box(rb).sign();
      s[k] = g == Sign3::Positive ? 1 : g == Sign3::Negative ? -1 : 0;
    }
    return s;
  }

  bool root_ok(const RootBox& r) const {
    return r.status == RootStatus::CertifiedUnique || r.status == RootStatus::Unique;
  }

  /// Points of the split plane x_var = s of the node; nullopt when the plane is not admissible
  /// (a point not proved, not strictly inside the plane's face, or with an unknown condition sign).
  std::optional<std::vector<std::pair<CurvePointCert, PointInfo>>> plane_points(
      const Node& nd, int var, const Rational& s, std::vector<std::vector<double>>& unresolved) {
    // The node's equations are at most kRefreshDepth subdivisions old; in small boxes re-express
    // the exact equations (their coefficients in T would have lost relative accuracy).
    auto r = face_solve(max_rel_width(nd.box) < kExactRestrictWidth ? fresh_equations(nd.box) : nd.eqs, nd.box, var, s);
    if (r)
      for (const RootBox& rb : r->roots)
        if (!root_ok(rb) && unresolved.size() < 8) unresolved.push_back(lift(rb.value, var, s.to_double()));
    if (!r || r->status != SolveStatus::Complete) return std::nullopt;
    std::vector<std::pair<CurvePointCert, PointInfo>> out;
    const double sd = s.to_double();  // s is dyadic: exact
    for (const RootBox& rb : r->roots) {
      if (!root_ok(rb)) return std::nullopt;
      for (int j = 0, k = 0; j < n_; ++j) {
        if (j == var) continue;
        if (!(Rational(rb.box[k][0]) > nd.box[j].first && Rational(rb.box[k][1]) < nd.box[j].second)) return std::nullopt;
        ++k;
      }
      CurvePointCert p;
      p.var = var;
      p.value = s;
      p.box = lift_box(rb.box, var, sd, sd);
      p.point = lift(rb.value, var, sd);
      polish_point(p.point, var, p.box);
      p.certified = rb.status == RootStatus::CertifiedUnique;
      p.reason = rb.reason;
      PointInfo info;
      info.ok = true;
      info.cond_sign = condition_signs(p.box);
      for (int c : info.cond_sign)
        if (c == 0) return std::nullopt;
      out.push_back({std::move(p), std::move(info)});
    }
    return out;
  }

  /// The boundary points of the domain: roots on its 2n faces.
  void domain_faces(Node& root) {
    for (int var = 0; var < n_; ++var)
      for (int side = 0; side < 2; ++side) {
        const Rational s = side == 0 ? sys_.box[var].first : sys_.box[var].second;
        auto r = face_solve(root.eqs, root.box, var, s);
        if (!r || r->status != SolveStatus::Complete) {
          root.blind.push_back({var, s});  // unknown points on this face
          continue;
        }
        for (const RootBox& rb : r->roots) add_domain_point(root, var, side, s, rb);
      }
  }

  void add_domain_point(Node& root, int var, int side, const Rational& s, const RootBox& rb) {
    CurvePointCert p;
    p.var = var;
    p.value = s;
    p.box = lift_box(rb.box, var, s.to_double_down(), s.to_double_up());
    p.point = lift(rb.value, var, s.to_double());
    p.reason = rb.reason;
    PointInfo info;
    info.on_domain = true;
    bool strictly_inside = true;
    for (int j = 0, k = 0; j < n_; ++j) {
      if (j == var) continue;
      if (!(Rational(rb.box[k][0]) > sys_.box[j].first && Rational(rb.box[k][1]) < sys_.box[j].second))
        strictly_inside = false;
      ++k;
    }
    if (root_ok(rb) && strictly_inside) {
      p.certified = rb.status == RootStatus::CertifiedUnique;
      info.ok = true;
      polish_point(p.point, var, p.box);
    } else if (root_ok(rb) && !rb.on_domain_boundary.empty()) {
      // Exactly on an edge of the domain (on several faces): keep it once, from the face that
      // comes first, and only if the curve enters the domain there.
      std::vector<Rational> xe(n_);
      std::vector<std::pair<int, int>> faces = {{var, side}};
      for (int j = 0, k = 0; j < n_; ++j) {
        if (j == var) {
          xe[j] = s;
          continue;
        }
        const int f = rb.on_domain_boundary[k];
        xe[j] = f < 0 ? sys_.box[j].first : f > 0 ? sys_.box[j].second : Rational(rb.value[k]);
        if (f != 0) faces.push_back({j, f < 0 ? 0 : 1});
        ++k;
      }
      for (const auto& f : faces)
        if (2 * f.first + f.second < 2 * var + side) return;  // recorded from that face
      for (int j = 0; j < n_; ++j) p.point[j] = xe[j].to_double();
      std::vector<T> xt(n_);
      for (int j = 0; j < n_; ++j) xt[j] = from_rational<T>(xe[j]);
      std::vector<std::vector<Interval>> J(n_ - 1, std::vector<Interval>(n_, Interval(0)));
      for (int i = 0; i < n_ - 1; ++i)
        for (int j = 0; j < n_; ++j)
          if (sys_.equations[i].depends_on(j)) J[i][j] = enclosure(sys_.equations[i].derivative(j).evaluate(xt));
      std::vector<Interval> t = interval_cross_product(J, n_);
      // inward sign of t along each face normal: +1 / -1 / 0 unknown
      int agree = 0;
      bool unknown = false, mixed = false;
      for (const auto& [fv, fs] : faces) {
        Sign3 sg = t[fv].sign();
        if (sg != Sign3::Positive && sg != Sign3::Negative) {
          unknown = true;
          continue;
        }
        int inward = (sg == Sign3::Positive ? 1 : -1) * (fs == 0 ? 1 : -1);
        if (agree == 0) agree = inward;
        else if (agree != inward) mixed = true;
      }
      if (unknown) {
        p.certified = false;
        p.reason = "a point exactly on an edge of the domain where the curve may be tangent to a face";
      } else if (mixed) {
        // The curve only touches the domain here: an isolated point of the solution set in it.
        CurveVertex iv;
        iv.kind = CurveVertexKind::Isolated;
        iv.point = p.point;
        iv.box = p.box;
        iv.certified = ScalarTraits<T>::certified;
        iv.reason = "the curve meets the domain only at this point of its boundary (it touches an edge or corner)";
        isolated_.push_back(std::move(iv));
        return;
      } else {
        p.certified = ScalarTraits<T>::certified;
        info.ok = true;
        p.reason = "exact root on an edge of the domain; the curve enters the domain there";
      }
    } else {
      p.certified = false;
      if (p.reason.empty()) p.reason = "a boundary point of the domain that could not be proved";
    }
    info.cond_sign = condition_signs(p.box);
    root.points.push_back(add_point(std::move(p), std::move(info)));
  }

  // ---- processing a box ------------------------------------------------------------------

  void process(Node nd, std::vector<Node>& stack) {
    ++result_.stats.boxes;
    result_.stats.max_depth = std::max(result_.stats.max_depth, nd.depth);
    if (int k = excluded_equation(nd); k >= 0) {
      ++result_.stats.excluded_range;
      close_leaf(nd, CurveLeaf::ExcludedRange, "", k);
      return;
    }
    for (std::size_t k = 0; k < nd.conds.size(); ++k)
      if (condition_status(nd, k) < 0) {
        ++result_.stats.excluded_condition;
        close_leaf(nd, CurveLeaf::ExcludedCondition, "", static_cast<int>(k));
        return;
      }
    if (int k = excluded_region(nd); k >= 0) {
      ++result_.stats.excluded_region;
      close_leaf(nd, CurveLeaf::ExcludedRegion, "", k);
      return;
    }
    const bool is_blind = blind(nd);
    bool proved_points = !is_blind;
    for (int id : nd.points) proved_points = proved_points && info_[id].ok;
    std::vector<std::vector<Interval>> J;
    std::vector<double> v;
    const bool have_j = interval_jacobian(nd, J);
    bool noloop = have_j && no_loop(nd, J, v);
    bool hull_empty = false;
    if (!noloop && have_j && opt_.zero_hull) {
      const HullNoLoop h = no_loop_on_zero_hull(nd, J, v);
      noloop = h == HullNoLoop::Proved;
      hull_empty = h == HullNoLoop::Empty;
    }
    std::string why;
    if (noloop) {
      result_.certificate.nodes[nd.cert].direction = v;
      if (proved_points) {
        const std::size_t m = nd.points.size();
        if (m == 0) {
          ++result_.stats.no_loop_empty;
          close_leaf(nd, CurveLeaf::NoLoopEmpty, "");
          return;
        }
        if (m == 2) {
          if (make_arc(nd, v)) {
            ++result_.stats.arcs;
            close_leaf(nd, CurveLeaf::NoLoopArc, "");
            return;
          }
          why = "a side-condition crossing could not be proved";
        } else {
          why = std::to_string(m) + " boundary points";
        }
      } else {
        why = is_blind ? "boundary points unknown on a face" : "a boundary point could not be proved";
      }
    } else {
      why = "no-loop test fails (possible singular point)";
      if (have_j && nd.points.empty() && (hull_empty || (opt_.precondition && preconditioned_excluded(nd, J)))) {
        ++result_.stats.excluded_preconditioned;
        close_leaf(nd, CurveLeaf::ExcludedPreconditioned, "");
        return;
      }
      if (close_if_singular_curve(nd)) return;
      // Where an ancestor found a 2-dimensional part, check it again here (cheap: from its
      // points). Elsewhere the probe runs only when no split plane is admissible (split()).
      if (opt_.detect_degenerate && !nd.witnesses.empty() && probe_2d(nd)) {
        if (max_rel_width(nd.box) <= opt_.degenerate_probe_width) {
          close_leaf(nd, CurveLeaf::Degenerate, "the solution set is 2-dimensional here (numerical rank test)");
          return;
        }
        split_blind(nd, best_axis(nd), stack);
        return;
      }
    }
    bool small = true;
    for (int j = 0; j < n_; ++j) small = small && (nd.box[j].second - nd.box[j].first).to_double() <= opt_.tolerance * W_[j];
    if (small || nd.depth >= opt_.max_depth) {
      close_leaf(nd, noloop ? CurveLeaf::Unresolved : CurveLeaf::Singular,
                 (small ? "tolerance reached: " : "maximum depth reached: ") + why);
      return;
    }
    split(nd, stack, have_j ? &J : nullptr);
  }

  int best_axis(const Node& nd) const {
    int best = 0;
    double bw = -1;
    for (int j = 0; j < n_; ++j) {
      double w = (nd.box[j].second - nd.box[j].first).to_double() / W_[j];
      if (w > bw) {
        bw = w;
        best = j;
      }
    }
    return best;
  }

  Rational plane_at(const std::pair<Rational, Rational>& b, double frac) const {
    Rational s = b.first + (b.second - b.first) * Rational(frac);
    Rational sd(s.to_double());  // dyadic: short numbers, exact doubles
    if (sd > b.first && sd < b.second) return sd;
    return s;
  }

  /// The order in which split() tries the unknowns, and whether it is the smear order.
  ///
  /// Widest first (each unknown's width relative to its domain) keeps the boxes square. Near a
  /// 2-contact curve whose equations are ill-conditioned (a nearly flat robot arc on a nearly
  /// flat wall, where a rotation by 1e-5 moves a contact by 1e-2) that tiles a thin tube around
  /// the curve with tiny cubes. The smear order instead cuts first where the equations vary most
  /// across the box: for row i of the interval Jacobian, |J_ij| w_j over the row's sum, summed
  /// over the rows (IBEX's "smearsumrel"). The boxes then grow long in the directions the
  /// equations hardly depend on, e.g. along the curve. Near a singular point the Jacobian is
  /// small and its entries' signs are unknown, and the smear says nothing; there the order stays
  /// widest first. That is decided row by row: the smear order is used only when, in every row,
  /// the entry with the largest |J_ij| w_j has a known sign on the box. Which order is used
  /// changes no test and no claim, only how many boxes the proofs take.
  bool split_order(const Node& nd, const std::vector<std::vector<Interval>>* J, std::vector<int>& order,
                   std::vector<double>& rel) const {
    order.resize(n_);
    std::iota(order.begin(), order.end(), 0);
    rel.resize(n_);
    for (int j = 0; j < n_; ++j) rel[j] = (nd.box[j].second - nd.box[j].first).to_double() / W_[j];
    std::vector<double> score = rel;
    bool smear = false;
    if (opt_.split_rule == SplitRule::Smear && J) {
      std::vector<double> sm(n_, 0.0), r(n_);
      smear = true;
      for (int i = 0; i < n_ - 1 && smear; ++i) {
        double rowsum = 0;
        int top = 0;
        for (int j = 0; j < n_; ++j) {
          const Interval& e = (*J)[i][j];
          r[j] = std::max(std::abs(e.lower()), std::abs(e.upper())) * (nd.box[j].second - nd.box[j].first).to_double();
          rowsum += r[j];
          if (r[j] > r[top]) top = j;
        }
        if (!(rowsum > 0) || !std::isfinite(rowsum) || !((*J)[i][top].lower() > 0 || (*J)[i][top].upper() < 0)) {
          smear = false;
          break;
        }
        for (int j = 0; j < n_; ++j) sm[j] += r[j] / rowsum;
      }
      if (smear) score = sm;
    }
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return score[a] > score[b]; });
    return smear;
  }

  void split(Node& nd, std::vector<Node>& stack, const std::vector<std::vector<Interval>>* J = nullptr) {
    std::vector<int> order;
    std::vector<double> rel;
    const bool smear = split_order(nd, J, order, rel);
    const double widest = max_rel_width(nd.box);
    // Do not cut a box into slivers: widest first tries only unknowns at least a quarter as
    // wide as the widest; the smear order lets boxes grow long, up to 64 to 1.
    auto sliver = [&](int var) { return rel[var] < (smear ? widest / 64 : 0.25 * rel[order[0]]); };
    static constexpr double kFirst[] = {0.5, 0.5131, 0.4827, 0.5419};
    // The smear order cuts a box in the same few unknowns again and again: off-centre first, so
    // that its planes do not all pass through the short dyadic points a curve often has (which
    // would put a boundary point on an edge of two planes).
    static constexpr double kFirstSmear[] = {0.5237, 0.5, 0.4827, 0.5419};
    static constexpr double kOther[] = {0.5, 0.5237};
    std::vector<std::vector<double>> unresolved;  // centres of unproved plane points
    int failed_solves = 0;
    int first_var = -1;
    for (int oi = 0; oi < n_; ++oi) {
      const int var = order[oi];
      if (sliver(var)) {
        if (smear) continue;
        break;
      }
      const bool first = first_var < 0;
      if (first) first_var = var;
      const double* fr = first ? (smear ? kFirstSmear : kFirst) : kOther;
      const int nf = first ? 4 : 2;
      if (failed_solves >= 6) break;
      for (int f = 0; f < nf; ++f) {
        Rational s = plane_at(nd.box[var], fr[f]);
        if (!(s > nd.box[var].first && s < nd.box[var].second)) continue;
        if (straddles(nd, var, s)) {
          ++result_.stats.rejected_planes;
          continue;
        }
        auto pts = plane_points(nd, var, s, unresolved);
        if (!pts) {
          ++result_.stats.rejected_planes;
          ++failed_solves;
          continue;
        }
        std::vector<int> ids;
        for (auto& [p, info] : *pts) ids.push_back(add_point(std::move(p), std::move(info)));
        do_split(nd, var, s, ids, false, stack);
        return;
      }
    }
    // No admissible plane. Where the planes' solution sets were not finite, the solution set
    // may be 2-dimensional: probe from those points.
    const bool surface = opt_.detect_degenerate && !unresolved.empty() && probe_2d(nd, unresolved);
    if (max_rel_width(nd.box) <= opt_.degenerate_probe_width) {
      if (surface) {
        close_leaf(nd, CurveLeaf::Degenerate, "the solution set is 2-dimensional here (numerical rank test)");
      } else if (!close_if_singular_curve(nd)) {
        close_leaf(nd, CurveLeaf::Unresolved, "no admissible split plane: the solution set may not be a curve here");
      }
      return;
    }
    // A large box: split anyway; the points of the plane stay unknown (the boxes on it cannot
    // be certified), which confines the undecided part to the neighbourhood of the plane.
    split_blind(nd, first_var >= 0 ? first_var : order[0], stack);
  }

  void split_blind(Node& nd, int var, std::vector<Node>& stack) {
    Rational s = plane_at(nd.box[var], 0.5);
    do_split(nd, var, s, {}, true, stack);
  }

  /// A proved point of the node (not on a face x_var = const) whose box meets the plane x_var = s.
  bool straddles(const Node& nd, int var, const Rational& s) const {
    for (int id : nd.points) {
      const CurvePointCert& p = result_.certificate.points[id];
      if (p.var == var || !info_[id].ok) continue;
      if (!(Rational(p.box[var][1]) < s || Rational(p.box[var][0]) > s)) return true;
    }
    return false;
  }

  void do_split(Node& nd, int var, const Rational& s, const std::vector<int>& plane_ids, bool blind_plane,
                std::vector<Node>& stack) {
    ++result_.stats.splits;
    Node left, right;
    left.box = right.box = nd.box;
    left.box[var].second = s;
    right.box[var].first = s;
    left.depth = right.depth = nd.depth + 1;
    auto split_polys = [&](const std::vector<BernsteinPoly<T>>& src, std::vector<BernsteinPoly<T>>& l,
                           std::vector<BernsteinPoly<T>>& r) {
      for (const auto& p : src) {
        if (p.depends_on(var)) {
          auto pr = p.subdivide(var, s);
          l.push_back(std::move(pr.first));
          r.push_back(std::move(pr.second));
        } else {
          l.push_back(p);
          r.push_back(p);
        }
      }
    };
    if ((nd.depth + 1) % kRefreshDepth == 0) {
      // Subdividing interval coefficients again and again widens them: re-express the original
      // equations on the children's boxes every few levels.
      left.eqs = fresh_equations(left.box);
      right.eqs = fresh_equations(right.box);
    } else {
      split_polys(nd.eqs, left.eqs, right.eqs);
    }
    split_polys(nd.conds, left.conds, right.conds);
    left.excl.resize(nd.excl.size());
    right.excl.resize(nd.excl.size());
    for (std::size_t k = 0; k < nd.excl.size(); ++k) split_polys(nd.excl[k], left.excl[k], right.excl[k]);
    for (int id : nd.points) {
      const CurvePointCert& p = result_.certificate.points[id];
      if (p.var == var) {
        (p.value == nd.box[var].first ? left : right).points.push_back(id);
        continue;
      }
      const bool in_left = !(Rational(p.box[var][0]) > s);
      const bool in_right = !(Rational(p.box[var][1]) < s);
      if (in_left) left.points.push_back(id);
      if (in_right) right.points.push_back(id);
    }
    for (int id : plane_ids) {
      left.points.push_back(id);
      right.points.push_back(id);
    }
    for (Node* c : {&left, &right}) {
      for (const auto& w : nd.witnesses) {
        bool in = true;
        for (int j = 0; j < n_ && in; ++j) in = Rational(w[j]) >= c->box[j].first && Rational(w[j]) <= c->box[j].second;
        if (in) c->witnesses.push_back(w);
      }
      for (const auto& b : nd.blind)
        if (c->box[b.first].first == b.second || c->box[b.first].second == b.second) c->blind.push_back(b);
      if (blind_plane) c->blind.push_back({var, s});
    }
    CurveCertNode& cn = result_.certificate.nodes[nd.cert];
    cn.split_var = var;
    cn.split_at = s;
    cn.points = nd.points;
    const int parent = nd.cert;
    left.cert = new_cert_node(left.box, parent);
    right.cert = new_cert_node(right.box, parent);
    result_.certificate.nodes[parent].children[0] = left.cert;
    result_.certificate.nodes[parent].children[1] = right.cert;
    stack.push_back(std::move(right));
    stack.push_back(std::move(left));
  }

  // ---- one arc in a box -------------------------------------------------------------------

  Interval level_of(const DBox& b, const std::vector<double>& v) const {
    Interval acc(0);
    for (int j = 0; j < n_; ++j) acc += Interval(v[j]) * Interval(b[j][0], b[j][1]);
    return acc;
  }

  bool make_arc(const Node& nd, const std::vector<double>& v) {
    const int ia = nd.points[0], ib = nd.points[1];
    struct Stop {
      double level;
      int id;
      int cond;
    };
    std::vector<Stop> stops;
    std::vector<std::pair<CurvePointCert, PointInfo>> crossings;
    std::vector<Interval> crossing_levels;
    for (std::size_t k = 0; k < nd.conds.size(); ++k) {
      if (condition_status(nd, k) > 0) continue;
      // The curve's crossings of condition k = 0 inside the box: a square system.
      PolySystem<T> sq;
      for (int j = 0; j < n_; ++j) sq.names.push_back("x" + std::to_string(j));
      sq.box = nd.box;
      sq.equations = fresh_equations(nd.box);
      sq.equations.push_back(sys_.conditions[k].poly.restrict_to_box(nd.box));
      SolverOptions zo;
      zo.max_boxes = opt_.face_max_boxes;
      zo.polynomial_krawczyk = opt_.polynomial_krawczyk;
      double fw = 0;
      for (const auto& b : nd.box) fw = std::max(fw, (b.second - b.first).to_double());
      zo.tolerance = std::max(1e-300, 1e-7 * fw);
      ++result_.stats.face_solves;
      SolveResult r;
      try {
        r = solve_zero_dim(sq, zo);
      } catch (const DomainError&) {
        return false;
      }
      result_.stats.face_boxes += r.stats.boxes;
      result_.stats.krawczyk_polys_tried += r.stats.krawczyk_polys_tried;
      result_.stats.krawczyk_polys_decided += r.stats.krawczyk_polys_decided;
      if (r.status != SolveStatus::Complete) return false;
      for (const RootBox& rb : r.roots) {
        if (!root_ok(rb)) return false;
        for (int j = 0; j < n_; ++j)
          if (!(Rational(rb.box[j][0]) > nd.box[j].first && Rational(rb.box[j][1]) < nd.box[j].second)) return false;
        CurvePointCert p;
        p.box = rb.box;
        p.point = rb.value;
        p.certified = rb.status == RootStatus::CertifiedUnique;
        p.reason = "side-condition " + std::to_string(k) + " is 0 here: " + rb.reason;
        PointInfo info;
        info.crossing = true;
        info.ok = true;
        info.cond_sign = condition_signs(p.box);
        crossings.push_back({std::move(p), std::move(info)});
        crossing_levels.push_back(level_of(rb.box, v));
        stops.push_back({0, static_cast<int>(crossings.size()) - 1, static_cast<int>(k)});
      }
    }
    // Copies: add_point below appends to the points vector, which may move it.
    const CurvePointCert pa = result_.certificate.points[ia];
    const CurvePointCert pb = result_.certificate.points[ib];
    Interval la = level_of(pa.box, v), lb = level_of(pb.box, v);
    if (!(la.upper() < lb.lower() || lb.upper() < la.lower())) return false;
    const bool up = la.upper() < lb.lower();
    // Levels of the crossings: disjoint from each other and strictly between the ends.
    for (std::size_t c = 0; c < crossings.size(); ++c) {
      const Interval& lc = crossing_levels[c];
      if (up ? !(la.upper() < lc.lower() && lc.upper() < lb.lower()) : !(lb.upper() < lc.lower() && lc.upper() < la.lower()))
        return false;
      for (std::size_t d = 0; d < c; ++d)
        if (!(lc.upper() < crossing_levels[d].lower() || crossing_levels[d].upper() < lc.lower())) return false;
      stops[c].level = lc.mid();
    }
    std::sort(stops.begin(), stops.end(), [&](const Stop& a, const Stop& b) { return up ? a.level < b.level : a.level > b.level; });
    // Condition signs along the arc: known at a, flipped at each (transversal) crossing.
    std::vector<int> sg = info_[ia].cond_sign;
    for (int c : sg)
      if (c == 0) return false;
    std::vector<bool> keep;
    auto valid = [&]() {
      for (std::size_t k = 0; k < sg.size(); ++k)
        if (sg[k] != sys_.conditions[k].sign) return false;
      return true;
    };
    keep.push_back(valid());
    for (const Stop& st : stops) {
      sg[st.cond] = -sg[st.cond];
      keep.push_back(valid());
    }
    if (sg != info_[ib].cond_sign) return false;
    // Register the crossings, trace, cut at the crossings.
    std::vector<int> ids;
    ids.push_back(ia);
    std::vector<std::vector<double>> stop_points;
    for (const Stop& st : stops) {
      ids.push_back(add_point(crossings[st.id].first, crossings[st.id].second));
      stop_points.push_back(crossings[st.id].first.point);
    }
    ids.push_back(ib);
    stop_points.push_back(pb.point);
    std::vector<std::vector<std::vector<double>>> pieces = trace(nd.box, v, pa.point, stop_points);
    for (std::size_t s = 0; s < pieces.size(); ++s) {
      if (!keep[s]) continue;
      Arc arc;
      arc.leaf = nd.cert;
      arc.a = ids[s];
      arc.b = ids[s + 1];
      arc.samples = std::move(pieces[s]);
      arcs_.push_back(std::move(arc));
    }
    return true;
  }

  /// Predictor-corrector from `a` through the stops (the last is the arc's other end), every
  /// sample corrected onto the curve at its level v . x; returns one polyline per piece.
  std::vector<std::vector<std::vector<double>>> trace(const RBox& box, const std::vector<double>& v,
                                                      const std::vector<double>& a,
                                                      const std::vector<std::vector<double>>& stops) const {
    DBox db = to_dbox(box);
    for (int j = 0; j < n_; ++j) {
      double w = db[j][1] - db[j][0];
      db[j][0] -= 1e-9 * w;
      db[j][1] += 1e-9 * w;
    }
    auto inside = [&](const std::vector<double>& x) {
      for (int j = 0; j < n_; ++j)
        if (!(x[j] >= db[j][0] && x[j] <= db[j][1])) return false;
      return true;
    };
    auto level = [&](const std::vector<double>& x) {
      double s = 0;
      for (int j = 0; j < n_; ++j) s += v[j] * x[j];
      return s;
    };
    const double sigma = opt_.sample_spacing;
    std::vector<std::vector<std::vector<double>>> out;
    std::vector<double> cur = a;
    for (const auto& target : stops) {
      std::vector<std::vector<double>> piece{cur};
      const double lt = level(target);
      for (int guard = 0; guard < 100000; ++guard) {
        if (norm_dist(cur, target) <= sigma) break;
        const double lc = level(cur);
        const double dir = lt > lc ? 1.0 : -1.0;
        // Tangent: [J; v^T] d = e_n gives v . d = 1.
        Eigen::MatrixXd A(n_, n_);
        A.topRows(n_ - 1) = jac_at(cur);
        for (int j = 0; j < n_; ++j) A(n_ - 1, j) = v[j];
        Eigen::VectorXd e = Eigen::VectorXd::Zero(n_);
        e(n_ - 1) = dir;
        Eigen::VectorXd d = dense::partial_lu_solve(A, e);
        double dn = 0;
        for (int j = 0; j < n_; ++j) dn += (d(j) / W_[j]) * (d(j) / W_[j]);
        dn = std::sqrt(dn);
        if (!(dn > 0) || !std::isfinite(dn)) break;
        bool advanced = false, reached = false;
        for (double h = sigma; h > 1e-9 * sigma; h *= 0.5) {
          std::vector<double> x = cur;
          for (int j = 0; j < n_; ++j) x[j] += (h / dn) * d(j);
          const double lx = level(x);
          if ((lt - lx) * dir <= 0) {
            reached = true;
            break;
          }
          if (!newton_level(x, v, lx) || !inside(x) || norm_dist(cur, x) > 2 * h) continue;
          piece.push_back(x);
          cur = x;
          advanced = true;
          break;
        }
        if (reached || !advanced) break;
      }
      piece.push_back(target);
      cur = target;
      out.push_back(std::move(piece));
    }
    return out;
  }

  // ---- the solution graph ------------------------------------------------------------------

  void build_graph() {
    auto& verts = result_.vertices;
    auto& edges = result_.edges;
    const auto& nodes = result_.certificate.nodes;
    const auto& pts = result_.certificate.points;
    // 1. Clusters of the undecided leaves (touching boxes).
    const std::size_t L = lumps_.size();
    std::vector<DBox> lbox(L);
    for (std::size_t i = 0; i < L; ++i) lbox[i] = to_dbox(nodes[lumps_[i].cert].box);
    std::vector<int> parent(L);
    std::iota(parent.begin(), parent.end(), 0);
    auto find = [&](int a) {
      while (parent[a] != a) a = parent[a] = parent[parent[a]];
      return a;
    };
    std::vector<std::size_t> order(L);
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return lbox[a][0][0] < lbox[b][0][0]; });
    for (std::size_t x = 0; x < L; ++x)
      for (std::size_t y = x + 1; y < L && lbox[order[y]][0][0] <= lbox[order[x]][0][1]; ++y)
        if (dboxes_touch(lbox[order[x]], lbox[order[y]]))
          parent[find(static_cast<int>(order[x]))] = find(static_cast<int>(order[y]));
    std::map<int, int> cluster_vertex;      // root lump -> vertex
    std::vector<int> point_vertex(pts.size(), -1);
    for (std::size_t i = 0; i < L; ++i) {
      int r = find(static_cast<int>(i));
      auto it = cluster_vertex.find(r);
      if (it == cluster_vertex.end()) {
        CurveVertex cv;
        cv.box = lbox[i];
        cv.kind = CurveVertexKind::Unresolved;
        cv.reason = lumps_[i].reason;
        verts.push_back(std::move(cv));
        it = cluster_vertex.emplace(r, static_cast<int>(verts.size()) - 1).first;
        kind_rank_.push_back(0);
      }
      CurveVertex& cv = verts[it->second];
      for (int j = 0; j < n_; ++j) {
        cv.box[j][0] = std::min(cv.box[j][0], lbox[i][j][0]);
        cv.box[j][1] = std::max(cv.box[j][1], lbox[i][j][1]);
      }
      // Kind by priority: degenerate > singular curve > budget > singular > unresolved.
      int rank = lumps_[i].kind == CurveLeaf::Degenerate ? 5 : lumps_[i].singular_curve ? kSingularCurveRank
                 : lumps_[i].kind == CurveLeaf::Budget ? 3 : lumps_[i].kind == CurveLeaf::Singular ? 2 : 1;
      int& cur = kind_rank_[it->second];
      if (rank > cur) {
        cur = rank;
        cv.kind = rank == 5 ? CurveVertexKind::Degenerate : rank == 3 ? CurveVertexKind::Budget
                  : rank >= 2 ? CurveVertexKind::Singular : CurveVertexKind::Unresolved;
        cv.reason = lumps_[i].reason;
      }
      for (int id : nodes[lumps_[i].cert].points) point_vertex[id] = it->second;
    }
    // The hull of each cluster's leaves that satisfy `pick`, one box per cluster.
    auto cluster_hulls = [&](auto pick, std::vector<DBox>& out) {
      std::map<int, DBox> hull;
      for (std::size_t i = 0; i < L; ++i) {
        if (!pick(lumps_[i])) continue;
        auto [it, fresh] = hull.emplace(cluster_vertex[find(static_cast<int>(i))], lbox[i]);
        if (!fresh)
          for (int j = 0; j < n_; ++j) {
            it->second[j][0] = std::min(it->second[j][0], lbox[i][j][0]);
            it->second[j][1] = std::max(it->second[j][1], lbox[i][j][1]);
          }
      }
      for (auto& [v, b] : hull) out.push_back(b);
    };
    // Degenerate regions: the hull of each cluster's degenerate leaves.
    cluster_hulls([](const auto& lump) { return lump.kind == CurveLeaf::Degenerate; }, result_.degenerate_regions);
    // Singular curves: the hull of each cluster's leaves that one crosses.
    cluster_hulls([](const auto& lump) { return lump.singular_curve; }, result_.singular_curve_regions);
    for (std::size_t vi = 0; vi < verts.size(); ++vi) {
      CurveVertex& cv = verts[vi];
      cv.point.resize(n_);
      for (int j = 0; j < n_; ++j) cv.point[j] = 0.5 * (cv.box[j][0] + cv.box[j][1]);
      // A point of the solution set in the box where one is found (not for a 2-dimensional
      // region): an unresolved or unexamined box is reported at a solution point, not at its
      // centre, which may lie well off the curve in a long box.
      std::vector<double> q = cv.point;
      if (vi < kind_rank_.size() && kind_rank_[vi] == kSingularCurveRank) {
        // A singular curve's cluster: at the probe's point on that curve (a projection of the
        // centre of a large box may land on another part of the solution set), which lies in
        // the box to a millionth of its widths.
        for (std::size_t i = 0; i < L; ++i)
          if (lumps_[i].singular_curve && cluster_vertex[find(static_cast<int>(i))] == static_cast<int>(vi)) {
            for (int j = 0; j < n_; ++j)
              cv.point[j] = std::clamp(lumps_[i].on_curve[j], cv.box[j][0], cv.box[j][1]);
            break;
          }
      } else if (cv.kind != CurveVertexKind::Degenerate && project(q)) {
        bool in = true;
        for (int j = 0; j < n_; ++j) in = in && q[j] >= cv.box[j][0] && q[j] <= cv.box[j][1];
        if (in) cv.point = q;
      }
      cv.certified = false;
    }
    // 2. Arcs at each point.
    std::vector<std::vector<int>> at(pts.size());
    for (std::size_t a = 0; a < arcs_.size(); ++a) {
      at[arcs_[a].a].push_back(static_cast<int>(a));
      at[arcs_[a].b].push_back(static_cast<int>(a));
    }
    // 3. End vertices: points with one arc (or more than two) not absorbed by a cluster.
    for (std::size_t id = 0; id < pts.size(); ++id) {
      if (point_vertex[id] >= 0 || at[id].empty() || at[id].size() == 2) continue;
      CurveVertex cv;
      cv.point = pts[id].point;
      cv.box = pts[id].box;
      if (at[id].size() > 2) {
        cv.kind = CurveVertexKind::Unresolved;
        cv.reason = "more than two arcs meet at a boundary point";
      } else if (info_[id].crossing) {
        cv.kind = CurveVertexKind::ConditionBoundary;
        cv.certified = pts[id].certified && result_.certified_kernel;
        cv.reason = pts[id].reason;
      } else if (info_[id].on_domain) {
        cv.kind = CurveVertexKind::DomainBoundary;
        cv.certified = pts[id].certified && result_.certified_kernel;
        cv.reason = pts[id].reason;
      } else {
        cv.kind = CurveVertexKind::Unresolved;
        cv.reason = "an arc ends at a boundary point between boxes without a continuation";
      }
      verts.push_back(std::move(cv));
      point_vertex[id] = static_cast<int>(verts.size()) - 1;
    }
    for (auto& iv : isolated_) {
      iv.certified = iv.certified && result_.certified_kernel;
      verts.push_back(iv);
    }
    // 4. Walk the chains.
    std::vector<bool> used(arcs_.size(), false);
    auto walk = [&](int start_point, int first_arc, int from_vertex, bool closed) {
      CurveEdge e;
      e.from = from_vertex;
      e.closed = closed;
      e.certified = result_.certified_kernel;
      int p = start_point, a = first_arc;
      while (true) {
        used[a] = true;
        const Arc& arc = arcs_[a];
        const bool fwd = arc.a == p;
        const auto& s = arc.samples;
        std::size_t begin = e.samples.empty() ? 0 : 1;
        if (fwd) {
          for (std::size_t k = begin; k < s.size(); ++k) e.samples.push_back(s[k]);
        } else {
          for (std::size_t k = begin; k < s.size(); ++k) e.samples.push_back(s[s.size() - 1 - k]);
        }
        if (e.boxes.empty() || e.boxes.back() != arc.leaf) e.boxes.push_back(arc.leaf);
        if (!pts[arc.a].certified || !pts[arc.b].certified) e.certified = false;
        const int q = fwd ? arc.b : arc.a;
        if (closed && q == start_point) {
          e.to = from_vertex;
          break;
        }
        if (point_vertex[q] >= 0) {
          e.to = point_vertex[q];
          break;
        }
        int next = -1;
        for (int b : at[q])
          if (b != a && !used[b]) next = b;
        if (next < 0) {  // cannot happen for a consistent graph
          e.to = -1;
          e.certified = false;
          e.reason = "the chain of arcs breaks off";
          break;
        }
        p = q;
        a = next;
      }
      if (!e.certified && e.reason.empty())
        e.reason = result_.certified_kernel ? "an end point of an arc is not proved" : "float kernel: no claims";
      for (std::size_t k = 1; k < e.samples.size(); ++k) {
        double d = 0;
        for (int j = 0; j < n_; ++j) d += (e.samples[k][j] - e.samples[k - 1][j]) * (e.samples[k][j] - e.samples[k - 1][j]);
        e.length += std::sqrt(d);
      }
      edges.push_back(std::move(e));
      const int ei = static_cast<int>(edges.size()) - 1;
      if (edges[ei].from >= 0) verts[edges[ei].from].edges.push_back(ei);
      if (edges[ei].to >= 0) verts[edges[ei].to].edges.push_back(ei);
    };
    for (std::size_t id = 0; id < pts.size(); ++id) {
      if (point_vertex[id] < 0) continue;
      for (int a : at[id])
        if (!used[a]) walk(static_cast<int>(id), a, point_vertex[id], false);
    }
    for (std::size_t a = 0; a < arcs_.size(); ++a) {
      if (used[a]) continue;
      CurveVertex lv;
      lv.kind = CurveVertexKind::LoopPoint;
      lv.point = pts[arcs_[a].a].point;
      lv.box = pts[arcs_[a].a].box;
      lv.certified = false;
      lv.reason = "a point on a closed loop (where its edge starts and ends)";
      verts.push_back(std::move(lv));
      walk(arcs_[a].a, static_cast<int>(a), static_cast<int>(verts.size()) - 1, true);
    }
    for (auto& cv : verts)
      if (cv.kind != CurveVertexKind::DomainBoundary && cv.kind != CurveVertexKind::ConditionBoundary &&
          cv.kind != CurveVertexKind::Isolated)
        cv.certified = false;
    for (const auto& e : edges) {
      result_.stats.length += e.length;
      if (e.certified) result_.stats.certified_length += e.length;
      result_.stats.samples += e.samples.size();
    }
    if (!result_.degenerate_regions.empty() || !result_.singular_curve_regions.empty()) {
      result_.status = CurveStatus::Degenerate;
    } else if (result_.limit_reached) {
      result_.status = CurveStatus::Budget;
    }
    // A cluster that no arc reaches: an isolated point or a loop smaller than the tolerance.
    for (std::size_t vi = 0; vi < cluster_vertex.size() && vi < verts.size(); ++vi) {
      CurveVertex& cv = verts[vi];
      if (cv.edges.empty() && kind_rank_[vi] != kSingularCurveRank &&
          (cv.kind == CurveVertexKind::Singular || cv.kind == CurveVertexKind::Unresolved)) {
        cv.kind = CurveVertexKind::Isolated;
        cv.certified = false;
      }
    }
  }

  const PolySystem<T>& sys_;
  CurveSolverOptions opt_;
  CurveSolveResult result_;
  std::size_t polys_work_ = 0;  ///< work of the polynomial no-loop tests (a box's worth each)
  /// Polynomial no-loop tests above polynomial_no_loop_below, in bands of the interval bound
  /// (each kHighBandRatio times the last; the last band open): tried, passed, and skipped since
  /// they stopped paying (the first kHighProbe of a band are always tried, then while >= 1 in 4
  /// passes, else 1 in kHighReprobe).
  struct HighBand {
    std::size_t tried = 0, proved = 0, skipped = 0;
  };
  static constexpr std::size_t kHighBands = 6;
  static constexpr double kHighBandRatio = 1.25;
  std::array<HighBand, kHighBands> high_{};
  static constexpr std::size_t kHighProbe = 8, kHighReprobe = 64;
  std::vector<std::vector<BernsteinPoly<T>>> jac_polys_;  ///< the last box's df_i / dx_j (interval_jacobian)
  int n_ = 0;
  Clock::time_point start_;
  double last_progress_ = 0;
  std::vector<BernsteinPoly<double>> deq_;
  std::vector<std::pair<BernsteinPoly<double>, int>> dcond_;  ///< side-conditions in double (the probe)
  std::vector<std::vector<BernsteinPoly<double>>> djac_;
  std::vector<double> scale_;
  std::vector<double> W_;
  std::vector<PointInfo> info_;
  std::vector<Arc> arcs_;
  std::vector<Lump> lumps_;
  /// The largest Bernstein coefficient of the scaled Jacobian's entries (J's size on the domain;
  /// the singular-curve probe's measure of rank deficiency).
  double jref_ = 0;
  std::size_t sc_candidates_ = 0, sc_next_ = 0, sc_failed_ = 0;  ///< the singular-curve probe's pay account
  std::vector<CurveVertex> isolated_;
  std::vector<int> kind_rank_;
  static constexpr int kSingularCurveRank = 4;  ///< a cluster holding a singular-curve leaf
};

}  // namespace

}  // namespace kc
