#include "kcontact/bezier/nurbs_surface.hpp"

#include <algorithm>
#include <utility>

#include "kcontact/kernel/error.hpp"

namespace kc {

namespace {

// Span j, p <= j < n, with k_j <= u < k_{j+1} (clamped to the first / last non-empty span).
template <class T, class Less>
int find_span(const std::vector<T>& k, int p, int n, const T& u, Less less) {
  const auto ks = [&](int i) -> const T& { return k[static_cast<std::size_t>(i)]; };
  if (!less(u, ks(n))) {
    int j = n - 1;
    while (j > p && !less(ks(j), ks(j + 1))) --j;
    return j;
  }
  if (less(u, ks(p))) {
    int j = p;
    while (j < n - 1 && !less(ks(j), ks(j + 1))) ++j;
    return j;
  }
  int lo = p, hi = n;  // k_lo <= u < k_hi
  while (hi - lo > 1) {
    int mid = (lo + hi) / 2;
    if (less(u, ks(mid))) hi = mid;
    else lo = mid;
  }
  return lo;
}

// The p + 1 non-zero B-spline basis functions N_{j-p..j}(u) on span j (Cox-de Boor, triangular
// scheme); the denominators are k_{j+r+1} - k_{j+1-s+r} > 0 on a non-empty span.
template <class T>
std::vector<T> basis_functions(int j, const T& u, int p, const std::vector<T>& k) {
  std::vector<T> N(static_cast<std::size_t>(p) + 1, T(0)), left(N), right(N);
  N[0] = T(1);
  for (int s = 1; s <= p; ++s) {
    left[static_cast<std::size_t>(s)] = u - k[static_cast<std::size_t>(j + 1 - s)];
    right[static_cast<std::size_t>(s)] = k[static_cast<std::size_t>(j + s)] - u;
    T saved(0);
    for (int r = 0; r < s; ++r) {
      const T& rr = right[static_cast<std::size_t>(r + 1)];
      const T& ll = left[static_cast<std::size_t>(s - r)];
      T temp = N[static_cast<std::size_t>(r)] / (rr + ll);
      N[static_cast<std::size_t>(r)] = saved + rr * temp;
      saved = ll * temp;
    }
    N[static_cast<std::size_t>(s)] = saved;
  }
  return N;
}

std::string fmt(const Rational& q) { return format_rational(q); }

// Sample parameters a + (b - a) i / m, i = 0..m, of every non-empty span of the t knots.
std::vector<Rational> span_samples(const std::vector<Rational>& k, int p, int n, int m) {
  std::vector<Rational> out;
  for (int j = p; j < n; ++j) {
    const Rational& a = k[static_cast<std::size_t>(j)];
    const Rational& b = k[static_cast<std::size_t>(j) + 1];
    if (!(a < b)) continue;
    for (int i = 0; i <= m; ++i) out.push_back(a + (b - a) * Rational(i, m));
  }
  return out;
}

}  // namespace

NurbsSurface::NurbsSurface(std::array<int, 2> degree, std::array<std::vector<Rational>, 2> knots,
                           std::vector<std::vector<RPoint>> points, std::vector<std::vector<Rational>> weights)
    : degree_(degree), knots_(std::move(knots)), points_(std::move(points)), weights_(std::move(weights)) {
  if (weights_.empty()) {
    weights_.resize(points_.size());
    for (std::size_t i = 0; i < points_.size(); ++i) weights_[i].assign(points_[i].size(), Rational(1));
  }
}

std::array<Rational, 4> NurbsSurface::domain() const {
  const std::size_t nu = points_.size(), nt = points_.front().size();
  return {knots_[0][static_cast<std::size_t>(degree_[0])], knots_[0][nu], knots_[1][static_cast<std::size_t>(degree_[1])],
          knots_[1][nt]};
}

std::vector<CurveIssue> NurbsSurface::validate(int min_degree_u) const {
  std::vector<CurveIssue> out;
  auto add = [&](std::string path, std::string msg) { out.push_back({std::move(path), std::move(msg)}); };
  const int du = degree_[0], dt = degree_[1];
  bool ok = true;
  const int need = std::max(min_degree_u, 1);
  if (du < need) add("degree[0]", "degree in u " + std::to_string(du) + " is below the minimum " + std::to_string(need));
  if (dt < 1) add("degree[1]", "degree in t " + std::to_string(dt) + " is below the minimum 1");
  if (du < 1 || dt < 1) ok = false;

  const std::size_t nu = points_.size();
  const std::size_t nt = nu ? points_.front().size() : 0;
  for (std::size_t i = 0; i < nu; ++i) {
    if (points_[i].size() != nt) {
      add("points[" + std::to_string(i) + "]", "row " + std::to_string(i) + " has " + std::to_string(points_[i].size()) +
                                                   " control points, expected " + std::to_string(nt) +
                                                   " like row 0 (every row runs along t)");
      ok = false;
    }
  }
  if (du >= 0 && nu < static_cast<std::size_t>(du) + 1) {
    add("points", "degree " + std::to_string(du) + " in u needs at least " + std::to_string(du + 1) +
                      " rows of control points, got " + std::to_string(nu));
    ok = false;
  }
  if (dt >= 0 && nt < static_cast<std::size_t>(dt) + 1) {
    add("points", "degree " + std::to_string(dt) + " in t needs at least " + std::to_string(dt + 1) +
                      " control points per row, got " + std::to_string(nt));
    ok = false;
  }
  const Rational big(kMaxMagnitude);
  const std::string limit = "exceeds 1e150 in magnitude (the constraint arithmetic would overflow)";
  for (std::size_t i = 0; i < nu; ++i)
    for (std::size_t j = 0; j < points_[i].size(); ++j)
      for (int c = 0; c < 2; ++c)
        if (abs(points_[i][j][static_cast<std::size_t>(c)]) > big)
          add("points[" + std::to_string(i) + "][" + std::to_string(j) + "]",
              std::string(c == 0 ? "x" : "y") + " coordinate " + fmt(points_[i][j][static_cast<std::size_t>(c)]) + " " + limit);
  if (weights_.size() != nu) {
    add("weights", "expected one row of weights per row of points (" + std::to_string(nu) + "), got " +
                       std::to_string(weights_.size()));
    ok = false;
  } else {
    for (std::size_t i = 0; i < nu; ++i) {
      if (weights_[i].size() != points_[i].size()) {
        add("weights[" + std::to_string(i) + "]", "expected " + std::to_string(points_[i].size()) + " weights, got " +
                                                      std::to_string(weights_[i].size()));
        ok = false;
        continue;
      }
      for (std::size_t j = 0; j < weights_[i].size(); ++j) {
        const std::string path = "weights[" + std::to_string(i) + "][" + std::to_string(j) + "]";
        if (weights_[i][j].sign() <= 0) {
          add(path, "weight must be positive, got " + fmt(weights_[i][j]));
          ok = false;
        } else if (weights_[i][j] > big) {
          add(path, "weight " + fmt(weights_[i][j]) + " " + limit);
        }
      }
    }
  }
  if (du >= 1 && !check_knot_vector(du, nu, knots_[0], "knots[0]", out)) ok = false;
  if (dt >= 1 && !check_knot_vector(dt, nt, knots_[1], "knots[1]", out)) ok = false;
  if (!ok) return out;

  // Iso-curves C^1 in u: only u knots of full multiplicity can break it (see the header).
  bool any_full = false;
  for (std::size_t r = 0; r < knots_[0].size(); ++r) {
    const auto [b, e] = std::equal_range(knots_[0].begin(), knots_[0].end(), knots_[0][r]);
    if (e - b >= du) {
      const Rational& v = knots_[0][r];
      if (knots_[0][static_cast<std::size_t>(du)] < v && v < knots_[0][nu]) any_full = true;
    }
  }
  if (!any_full) return out;
  std::vector<std::string> reported;
  for (const Rational& t : span_samples(knots_[1], dt, static_cast<int>(nt), 2 * dt)) {
    for (const auto& issue : curve_at(t).validate(1)) {
      if (issue.path.rfind("knots[", 0) != 0 || issue.message.rfind("kink", 0) != 0) continue;
      const std::string path = "knots[0]" + issue.path.substr(5);
      if (std::find(reported.begin(), reported.end(), path) != reported.end()) continue;
      reported.push_back(path);
      add(path, "the iso-curve at t = " + fmt(t) + " has a " + issue.message);
    }
  }
  return out;
}

std::vector<CurveIssue> NurbsSurface::closure_issues() const {
  const int dt = degree_[1];
  const int nt = static_cast<int>(points_.front().size());
  for (const Rational& t : span_samples(knots_[1], dt, nt, 4 * dt)) {
    NurbsCurve c = curve_at(t);
    NurbsCurve closed(c.degree(), c.knots(), c.points(), c.weights(), true);
    for (const auto& issue : closed.validate(1)) {
      if (issue.path != "closed") continue;
      std::string why = issue.message;
      const std::string prefix = "claimed closed, but ";
      if (why.rfind(prefix, 0) == 0) why = why.substr(prefix.size());
      return {CurveIssue{"", "at t = " + fmt(t) + ", " + why}};
    }
  }
  return {};
}

NurbsCurve NurbsSurface::curve_at(const Rational& t) const {
  const int du = degree_[0], dt = degree_[1];
  const int nt = static_cast<int>(points_.front().size());
  const int j = find_span(knots_[1], dt, nt, t, [](const Rational& a, const Rational& b) { return a < b; });
  const auto N = basis_functions<Rational>(j, t, dt, knots_[1]);
  std::vector<RPoint> pts(points_.size());
  std::vector<Rational> w(points_.size());
  for (std::size_t i = 0; i < points_.size(); ++i) {
    Rational X(0), Y(0), W(0);
    for (int m = 0; m <= dt; ++m) {
      const std::size_t jj = static_cast<std::size_t>(j - dt + m);
      const Rational nw = N[static_cast<std::size_t>(m)] * weights_[i][jj];
      X += nw * points_[i][jj][0];
      Y += nw * points_[i][jj][1];
      W += nw;
    }
    pts[i] = {X / W, Y / W};
    w[i] = W;
  }
  return NurbsCurve(du, knots_[0], std::move(pts), std::move(w), false);
}

Vec2 NurbsSurface::evaluate(double u, double t) const {
  const int du = degree_[0], dt = degree_[1];
  const int nu = static_cast<int>(points_.size()), nt = static_cast<int>(points_.front().size());
  std::vector<double> ku(knots_[0].size()), kt(knots_[1].size());
  for (std::size_t i = 0; i < ku.size(); ++i) ku[i] = knots_[0][i].to_double();
  for (std::size_t i = 0; i < kt.size(); ++i) kt[i] = knots_[1][i].to_double();
  auto less = [](double a, double b) { return a < b; };
  const int iu = find_span(ku, du, nu, u, less), it = find_span(kt, dt, nt, t, less);
  const auto Nu = basis_functions<double>(iu, u, du, ku);
  const auto Nt = basis_functions<double>(it, t, dt, kt);
  double X = 0, Y = 0, W = 0;
  for (int a = 0; a <= du; ++a) {
    for (int b = 0; b <= dt; ++b) {
      const std::size_t i = static_cast<std::size_t>(iu - du + a), j = static_cast<std::size_t>(it - dt + b);
      const double nw = Nu[static_cast<std::size_t>(a)] * Nt[static_cast<std::size_t>(b)] * weights_[i][j].to_double();
      X += nw * points_[i][j][0].to_double();
      Y += nw * points_[i][j][1].to_double();
      W += nw;
    }
  }
  return {X / W, Y / W};
}

}  // namespace kc
