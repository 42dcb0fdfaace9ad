// Curve solver (n-1 equations in n unknowns): planted curves with known topology (loops, open
// arcs, a node, a cusp, an isolated point, tangencies with the domain boundary and with split
// planes, curves through box corners, embeddings in up to 8 unknowns, the parallel-lines
// degeneracy), checked against the
// contract of curve_solver.hpp on every kernel, plus property tests on random circles, ellipses
// and embeddings, and bad input.
//
// What is asserted is what a correct certified solver must produce; where the contract leaves
// freedom (how a loop is cut into edges at LoopPoint vertices, how many boxes an edge uses) the
// tests count graph components and branch ends instead of edges.
#include <gtest/gtest.h>
#include <rapidcheck.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "curve_fixtures.hpp"
#include "test_support.hpp"
#include "kcontact/kernel/error.hpp"
#include "kcontact/solver/curve_solver.hpp"

namespace kc {
// gtest prints enum values through PrintTo (found by ADL).
inline void PrintTo(CurveStatus s, std::ostream* os) { *os << to_string(s); }
inline void PrintTo(CurveVertexKind k, std::ostream* os) { *os << to_string(k); }
}  // namespace kc

namespace {

using kc::CurveSolveResult;
using kc::CurveSolverOptions;
using kc::CurveStatus;
using kc::CurveVertexKind;
using kc::PolySystem;
using kc::Rational;
using kc::test::check_property;
using kc::test::CurveFixture;
using kc::test::Point;

// ------------------------------------------------------------------------------------------
// Reporting

std::string describe(const CurveSolveResult& r) {
  std::ostringstream os;
  os << "status " << kc::to_string(r.status) << (r.limit_reached ? " (limit reached)" : "") << ", "
     << r.vertices.size() << " vertices [";
  std::map<std::string, int> kinds;
  for (const auto& v : r.vertices) ++kinds[std::string(kc::to_string(v.kind)) + (v.certified ? "+" : "?")];
  for (const auto& [k, c] : kinds) os << ' ' << k << " x" << c;
  os << " ], " << r.edges.size() << " edges [";
  for (std::size_t e = 0; e < r.edges.size() && e < 12; ++e) {
    const auto& ed = r.edges[e];
    os << " " << ed.from << "->" << ed.to << (ed.closed ? " closed" : "") << (ed.certified ? " cert" : " uncert")
       << " len " << ed.length << " (" << ed.samples.size() << " samples)";
    if (!ed.reason.empty()) os << " '" << ed.reason << "'";
    os << ';';
  }
  os << " ], degenerate regions " << r.degenerate_regions.size() << ", singular-curve regions "
     << r.singular_curve_regions.size() << ", boxes " << r.stats.boxes << ", arcs "
     << r.stats.arcs << ", singular leaves " << r.stats.singular_leaves << ", rejected planes " << r.stats.rejected_planes
     << ", length " << r.stats.length << " (certified " << r.stats.certified_length << "), " << r.stats.seconds << " s";
  for (const auto& v : r.vertices)
    if (!v.certified && !v.reason.empty()) {
      os << "; vertex " << kc::to_string(v.kind) << " at (";
      for (double x : v.point) os << x << ' ';
      os << ") '" << v.reason << "'";
    }
  return os.str();
}

/// Collects the violated expectations of one run (usable from gtest and from rapidcheck).
struct Problems {
  std::vector<std::string> list;
  void add(const std::string& s) {
    if (list.size() < 25) list.push_back(s);
  }
  bool empty() const { return list.empty(); }
  std::string str() const {
    std::string s;
    for (const auto& p : list) s += "\n  - " + p;
    return s;
  }
};

std::string pt(const Point& p) {
  std::ostringstream os;
  os << '(';
  for (std::size_t i = 0; i < p.size(); ++i) os << (i ? ", " : "") << p[i];
  os << ')';
  return os.str();
}

// ------------------------------------------------------------------------------------------
// Geometry helpers

bool in_vertex_box(const kc::CurveVertex& v, const Point& p, const kc::test::Box& domain, double slack) {
  if (v.box.size() != p.size()) return false;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double w = (domain[i].second - domain[i].first).to_double();
    if (p[i] < v.box[i][0] - slack * w || p[i] > v.box[i][1] + slack * w) return false;
  }
  return true;
}

bool in_region(const std::vector<std::array<double, 2>>& b, const Point& p, const kc::test::Box& domain, double slack) {
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double w = (domain[i].second - domain[i].first).to_double();
    if (p[i] < b[i][0] - slack * w || p[i] > b[i][1] + slack * w) return false;
  }
  return true;
}

bool in_rational_box(const std::vector<std::pair<Rational, Rational>>& b, const Point& p, const kc::test::Box& domain,
                     double slack) {
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double w = (domain[i].second - domain[i].first).to_double();
    if (p[i] < b[i].first.to_double() - slack * w || p[i] > b[i].second.to_double() + slack * w) return false;
  }
  return true;
}

/// Scaled distance from p to the segment [a, b].
double segment_distance(const Point& p, const Point& a, const Point& b, const std::vector<double>& inv_w) {
  double ab2 = 0, apab = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double d = (b[i] - a[i]) * inv_w[i], e = (p[i] - a[i]) * inv_w[i];
    ab2 += d * d;
    apab += d * e;
  }
  const double t = ab2 > 0 ? std::clamp(apab / ab2, 0.0, 1.0) : 0.0;
  double s = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double q = (p[i] - (a[i] + t * (b[i] - a[i]))) * inv_w[i];
    s += q * q;
  }
  return std::sqrt(s);
}

double polyline_length(const std::vector<std::vector<double>>& s) {
  double l = 0;
  for (std::size_t k = 1; k < s.size(); ++k) l += kc::test::euclid(s[k], s[k - 1]);
  return l;
}

// ------------------------------------------------------------------------------------------
// The contract of curve_solver.hpp, checked on any run

struct Tolerances {
  double residual = 1e-12;    ///< relative residual of samples (the header's promise)
  double spacing_factor = 3;  ///< consecutive samples at most this times options.sample_spacing apart (scaled)
  double slack = 1e-9;        ///< scaled slack for "inside the domain / a box"
};

void check_contract(const CurveFixture& fx, const CurveSolveResult& r, const CurveSolverOptions& opt, bool certified_kernel,
                    Problems& pr, const Tolerances& tol = {}) {
  const auto& box = fx.system.box;
  const std::size_t n = box.size();
  std::vector<double> inv_w(n);
  for (std::size_t i = 0; i < n; ++i) inv_w[i] = 1.0 / (box[i].second - box[i].first).to_double();
  const kc::test::ResidualChecker residual(fx.system);

  if (r.certified_kernel != certified_kernel) pr.add("certified_kernel flag is wrong");
  if (r.status == CurveStatus::Complete && r.limit_reached) pr.add("status Complete but limit_reached");
  const int nv = static_cast<int>(r.vertices.size());

  // Incidence lists agree with the edges' ends (an edge twice at a loop vertex).
  std::vector<std::map<int, int>> want(r.vertices.size()), got(r.vertices.size());
  for (std::size_t e = 0; e < r.edges.size(); ++e) {
    const auto& ed = r.edges[e];
    if (ed.from < 0 || ed.from >= nv || ed.to < 0 || ed.to >= nv) {
      pr.add("edge " + std::to_string(e) + " has an invalid end vertex");
      return;
    }
    ++want[static_cast<std::size_t>(ed.from)][static_cast<int>(e)];
    ++want[static_cast<std::size_t>(ed.to)][static_cast<int>(e)];
  }
  for (std::size_t v = 0; v < r.vertices.size(); ++v)
    for (int e : r.vertices[v].edges) ++got[v][e];
  for (std::size_t v = 0; v < r.vertices.size(); ++v)
    if (want[v] != got[v]) pr.add("vertex " + std::to_string(v) + ": incident edge list disagrees with the edges' ends");

  for (std::size_t vi = 0; vi < r.vertices.size(); ++vi) {
    const auto& v = r.vertices[vi];
    const std::string ctx = "vertex " + std::to_string(vi) + " (" + kc::to_string(v.kind) + ")";
    if (v.point.size() != n) {
      pr.add(ctx + ": point has the wrong dimension");
      continue;
    }
    if (!certified_kernel && v.certified) pr.add(ctx + ": certified by the float kernel");
    if (v.box.size() == n && !in_vertex_box(v, v.point, box, tol.slack)) pr.add(ctx + ": point " + pt(v.point) + " outside its box");
    if (v.certified) {
      if (v.kind != CurveVertexKind::DomainBoundary && v.kind != CurveVertexKind::ConditionBoundary)
        pr.add(ctx + ": only boundary points can be certified");
      if (v.edges.size() != 1) pr.add(ctx + ": a certified boundary point ends exactly one edge, has " + std::to_string(v.edges.size()));
    }
    if (v.kind == CurveVertexKind::DomainBoundary) {
      bool on_face = false;
      for (std::size_t i = 0; i < n; ++i) {
        on_face = on_face || std::fabs(v.point[i] - box[i].first.to_double()) * inv_w[i] <= 1e-9 ||
                  std::fabs(v.point[i] - box[i].second.to_double()) * inv_w[i] <= 1e-9;
      }
      if (!on_face) pr.add(ctx + ": point " + pt(v.point) + " is not on the domain boundary");
    }
    if (v.kind == CurveVertexKind::LoopPoint && v.edges.size() != 2)
      pr.add(ctx + ": a loop point has " + std::to_string(v.edges.size()) + " edge ends, expected 2");
    if (v.certified || v.kind == CurveVertexKind::LoopPoint) {
      const double res = residual(v.point);
      if (!(res <= tol.residual)) pr.add(ctx + ": point " + pt(v.point) + " has relative residual " + std::to_string(res));
    }
  }

  double sum_len = 0, sum_cert = 0;
  for (std::size_t e = 0; e < r.edges.size(); ++e) {
    const auto& ed = r.edges[e];
    const std::string ctx = "edge " + std::to_string(e);
    if (!certified_kernel && ed.certified) pr.add(ctx + ": certified by the float kernel");
    sum_len += ed.length;
    if (ed.certified) sum_cert += ed.length;
    if (ed.samples.size() < 2) {
      pr.add(ctx + ": fewer than two samples");
      continue;
    }
    if (std::fabs(polyline_length(ed.samples) - ed.length) > 1e-9 * (1 + ed.length))
      pr.add(ctx + ": length " + std::to_string(ed.length) + " is not its samples' polyline length");
    double worst_res = 0, worst_gap = 0;
    std::size_t worst_k = 0;
    for (std::size_t k = 0; k < ed.samples.size(); ++k) {
      const auto& s = ed.samples[k];
      if (s.size() != n) {
        pr.add(ctx + ": a sample has the wrong dimension");
        break;
      }
      if (!kc::test::inside_box(s, box, tol.slack)) pr.add(ctx + ": sample " + pt(s) + " outside the domain");
      const double res = residual(s);
      if (!(res <= worst_res)) worst_res = res, worst_k = k;
      if (k > 0) worst_gap = std::max(worst_gap, kc::test::scaled_distance(s, ed.samples[k - 1], box));
    }
    if (!(worst_res <= tol.residual))
      pr.add(ctx + ": sample " + std::to_string(worst_k) + " " + pt(ed.samples[worst_k]) + " has relative residual " +
             std::to_string(worst_res));
    if (worst_gap > tol.spacing_factor * opt.sample_spacing)
      pr.add(ctx + ": consecutive samples " + std::to_string(worst_gap) + " apart (scaled), sample_spacing " +
             std::to_string(opt.sample_spacing));
    if (ed.closed) {
      if (ed.from != ed.to) pr.add(ctx + ": closed but from != to");
      if (kc::test::scaled_distance(ed.samples.front(), ed.samples.back(), box) > 1e-9)
        pr.add(ctx + ": closed but its samples start at " + pt(ed.samples.front()) + " and end at " + pt(ed.samples.back()));
    }
    // The samples run from `from` to `to`: the ends lie at the vertices (their point or box).
    auto near_vertex = [&](const Point& s, int vi) {
      const auto& v = r.vertices[static_cast<std::size_t>(vi)];
      return kc::test::scaled_distance(s, v.point, box) <= 1e-6 || in_vertex_box(v, s, box, 1e-6);
    };
    if (!near_vertex(ed.samples.front(), ed.from)) pr.add(ctx + ": first sample " + pt(ed.samples.front()) + " is not at its from-vertex");
    if (!near_vertex(ed.samples.back(), ed.to)) pr.add(ctx + ": last sample " + pt(ed.samples.back()) + " is not at its to-vertex");
    if (ed.certified) {
      if (ed.boxes.empty()) pr.add(ctx + ": certified without certificate boxes");
      if (opt.keep_certificate && !ed.boxes.empty()) {
        const auto& nodes = r.certificate.nodes;
        bool valid = true;
        for (int b : ed.boxes) {
          if (b < 0 || b >= static_cast<int>(nodes.size())) {
            pr.add(ctx + ": certificate box index out of range");
            valid = false;
            break;
          }
          if (nodes[static_cast<std::size_t>(b)].leaf != kc::CurveLeaf::NoLoopArc)
            pr.add(ctx + ": certificate box " + std::to_string(b) + " is a " + kc::to_string(nodes[static_cast<std::size_t>(b)].leaf) +
                   " leaf, not a no-loop arc");
        }
        // Every sample lies in the chain of certified boxes that proves the edge.
        for (std::size_t k = 0; valid && k < ed.samples.size(); ++k) {
          bool covered = false;
          for (int b : ed.boxes) covered = covered || in_rational_box(nodes[static_cast<std::size_t>(b)].box, ed.samples[k], box, tol.slack);
          if (!covered) {
            pr.add(ctx + ": sample " + std::to_string(k) + " " + pt(ed.samples[k]) + " lies outside the edge's certified boxes");
            break;
          }
        }
      }
    }
  }
  if (std::fabs(sum_len - r.stats.length) > 1e-9 * (1 + sum_len)) pr.add("stats.length is not the sum of the edge lengths");
  if (std::fabs(sum_cert - r.stats.certified_length) > 1e-9 * (1 + sum_cert))
    pr.add("stats.certified_length is not the sum of the certified edge lengths");
  if (!certified_kernel && r.stats.certified_length != 0) pr.add("float kernel reports a certified length");
}

/// Completeness: every point of the planted curve in the box lies near a reported edge, or in a
/// vertex box or a degenerate region (all within `delta`, scaled).
void check_coverage(const CurveFixture& fx, const CurveSolveResult& r, double delta, Problems& pr, int steps = 1500) {
  const auto& box = fx.system.box;
  const std::size_t n = box.size();
  std::vector<double> inv_w(n);
  for (std::size_t i = 0; i < n; ++i) inv_w[i] = 1.0 / (box[i].second - box[i].first).to_double();
  int missed = 0;
  for (const Point& p : kc::test::reference_points(fx, steps)) {
    bool ok = false;
    for (const auto& v : r.vertices) ok = ok || in_vertex_box(v, p, box, delta);
    for (const auto& g : r.degenerate_regions) ok = ok || in_region(g, p, box, delta);
    for (std::size_t e = 0; !ok && e < r.edges.size(); ++e) {
      const auto& s = r.edges[e].samples;
      for (std::size_t k = 1; !ok && k < s.size(); ++k) ok = segment_distance(p, s[k - 1], s[k], inv_w) <= delta;
    }
    if (!ok && ++missed <= 3) pr.add("curve point " + pt(p) + " is on no edge and in no vertex box or region");
  }
  if (missed > 3) pr.add(std::to_string(missed) + " curve points uncovered in all");
}

// ------------------------------------------------------------------------------------------
// Topology against the fixture's expectation

struct TopologyCounts {
  int components = 0;
  int loops = 0;  ///< components whose vertices are all LoopPoints and whose edges are all certified (certified kernel)
  std::map<CurveVertexKind, int> kinds;
};

TopologyCounts count_topology(const CurveSolveResult& r, bool certified_kernel) {
  const std::size_t nv = r.vertices.size();
  std::vector<std::size_t> parent(nv);
  for (std::size_t i = 0; i < nv; ++i) parent[i] = i;
  auto find = [&](std::size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  for (const auto& e : r.edges) parent[find(static_cast<std::size_t>(e.from))] = find(static_cast<std::size_t>(e.to));
  TopologyCounts t;
  std::map<std::size_t, bool> loop_like;
  for (std::size_t i = 0; i < nv; ++i) {
    ++t.kinds[r.vertices[i].kind];
    auto [it, fresh] = loop_like.emplace(find(i), true);
    it->second = it->second && r.vertices[i].kind == CurveVertexKind::LoopPoint;
  }
  for (const auto& e : r.edges)
    if (certified_kernel && !e.certified) loop_like[find(static_cast<std::size_t>(e.from))] = false;
  t.components = static_cast<int>(loop_like.size());
  for (const auto& [root, loop] : loop_like) t.loops += loop ? 1 : 0;
  return t;
}

/// The known topology: status, components, loops, boundary points, nodes and tangencies, all
/// edges certified (certified kernels), and the length of the curve.
void check_topology(const CurveFixture& fx, const CurveSolveResult& r, bool certified_kernel, double length_rtol, Problems& pr) {
  const auto& ex = fx.expect;
  const auto& box = fx.system.box;
  if (r.status != CurveStatus::Complete) pr.add(std::string("status ") + kc::to_string(r.status) + ", expected complete");
  if (!r.degenerate_regions.empty()) pr.add("degenerate regions reported for a 1-dimensional solution set");
  const TopologyCounts t = count_topology(r, certified_kernel);
  if (t.components != ex.components)
    pr.add("components: got " + std::to_string(t.components) + ", expected " + std::to_string(ex.components));
  if (t.loops != ex.loops) pr.add("closed loops: got " + std::to_string(t.loops) + ", expected " + std::to_string(ex.loops));

  // Boundary points: DomainBoundary vertices (certified with a certified kernel); at a box corner
  // an Unresolved vertex is acceptable too.
  auto near_any = [&](const kc::CurveVertex& v, const std::vector<Point>& pts) {
    for (const auto& p : pts)
      if (in_vertex_box(v, p, box, 1e-6) || kc::test::scaled_distance(v.point, p, box) <= 1e-6) return true;
    return false;
  };
  int boundary = 0, singular = 0, singular_ends = 0, tangencies = 0;
  for (const auto& v : r.vertices) {
    switch (v.kind) {
      case CurveVertexKind::DomainBoundary:
        ++boundary;
        if (certified_kernel && !v.certified && !near_any(v, ex.corner_points))
          pr.add("uncertified domain-boundary vertex at " + pt(v.point) + " (transversal crossing): '" + v.reason + "'");
        break;
      case CurveVertexKind::Singular:
        ++singular;
        singular_ends += static_cast<int>(v.edges.size());
        if (v.certified) pr.add("certified singular vertex");
        if (!near_any(v, ex.special_points)) pr.add("singular vertex at " + pt(v.point) + " is at no known node");
        break;
      case CurveVertexKind::Unresolved:
        if (near_any(v, ex.corner_points)) {
          ++boundary;
        } else {
          ++tangencies;
          if (!near_any(v, ex.special_points)) pr.add("unresolved vertex at " + pt(v.point) + " is at no known tangency: '" + v.reason + "'");
          if (v.edges.size() != 2) pr.add("tangency vertex with " + std::to_string(v.edges.size()) + " edge ends, expected 2");
        }
        break;
      case CurveVertexKind::LoopPoint:
        break;
      default:
        pr.add(std::string("unexpected vertex kind ") + kc::to_string(v.kind) + " at " + pt(v.point) + ": '" + v.reason + "'");
    }
  }
  if (boundary != ex.boundary_points)
    pr.add("domain-boundary points: got " + std::to_string(boundary) + ", expected " + std::to_string(ex.boundary_points));
  if (singular != ex.singular_points)
    pr.add("singular vertices: got " + std::to_string(singular) + ", expected " + std::to_string(ex.singular_points));
  if (singular_ends != ex.singular_branches)
    pr.add("branches at singular vertices: got " + std::to_string(singular_ends) + ", expected " + std::to_string(ex.singular_branches));
  if (tangencies != ex.boundary_tangencies)
    pr.add("tangency (unresolved) vertices: got " + std::to_string(tangencies) + ", expected " + std::to_string(ex.boundary_tangencies));
  // Every corner point is at some vertex.
  for (const auto& c : ex.corner_points) {
    bool found = false;
    for (const auto& v : r.vertices) found = found || near_any(v, {c});
    if (!found) pr.add("no vertex at the corner crossing " + pt(c));
  }
  if (certified_kernel)
    for (std::size_t e = 0; e < r.edges.size(); ++e)
      if (!r.edges[e].certified) pr.add("edge " + std::to_string(e) + " uncertified: '" + r.edges[e].reason + "'");
  // A loop made of a single edge is that edge, closed.
  for (std::size_t e = 0; e < r.edges.size(); ++e) {
    const auto& ed = r.edges[e];
    const auto& v = r.vertices[static_cast<std::size_t>(ed.from)];
    if (ed.from == ed.to && v.kind == CurveVertexKind::LoopPoint && v.edges.size() == 2 && !ed.closed)
      pr.add("edge " + std::to_string(e) + " is a whole loop but not marked closed");
  }
  // The edges stop at the uncertified vertices' boxes: the curve inside them (at most about a
  // box diagonal per branch end) is not part of any edge.
  double inside_vertices = 0;
  for (const auto& v : r.vertices) {
    if (v.certified || v.box.size() != box.size()) continue;
    double d2 = 0;
    for (const auto& iv : v.box) d2 += (iv[1] - iv[0]) * (iv[1] - iv[0]);
    inside_vertices += static_cast<double>(v.edges.size()) * std::sqrt(d2);
  }
  const double want = kc::test::reference_length(fx);
  const double got = certified_kernel ? r.stats.certified_length : r.stats.length;
  if (!(std::fabs(got - want) <= length_rtol * want + inside_vertices))
    pr.add(std::string(certified_kernel ? "certified" : "total") + " length " + std::to_string(got) + ", expected " +
           std::to_string(want) + " (rtol " + std::to_string(length_rtol) + ")");
}

template <class T>
CurveSolveResult solve(const CurveFixture& fx, const CurveSolverOptions& opt) {
  if constexpr (std::same_as<T, Rational>) {
    return kc::solve_curve(fx.system, opt);
  } else {
    return kc::solve_curve(fx.system.template cast<T>(), opt);
  }
}

/// One solve of a fixture on kernel T, checked against the contract, coverage and topology.
struct CheckedRun {
  CurveSolveResult result;
  Problems problems;
  bool solved = false;
  std::string message(const CurveFixture& fx, const char* kernel) const {
    return fx.name + " [" + kernel + "]: " + problems.str() + (solved ? "\n  result: " + describe(result) : std::string());
  }
};

template <class T>
CheckedRun run_and_check(const CurveFixture& fx, const CurveSolverOptions& opt = {}, double length_rtol = 1e-3) {
  constexpr bool certified = kc::ScalarTraits<T>::certified;
  CheckedRun run;
  try {
    run.result = solve<T>(fx, opt);
    run.solved = true;
  } catch (const std::exception& e) {
    run.problems.add(std::string("solve_curve threw: ") + e.what());
    return run;
  }
  check_contract(fx, run.result, opt, certified, run.problems);
  check_coverage(fx, run.result, opt.sample_spacing, run.problems);
  check_topology(fx, run.result, certified, length_rtol, run.problems);
  return run;
}

#define EXPECT_RUN_OK(T, run, fx) EXPECT_TRUE((run).problems.empty()) << (run).message((fx), kc::ScalarTraits<T>::name)

/// Solves, checks, and returns the run (for further, fixture-specific assertions).
template <class T>
CheckedRun expect_fixture(const CurveFixture& fx, const CurveSolverOptions& opt = {}) {
  CheckedRun run = run_and_check<T>(fx, opt);
  EXPECT_RUN_OK(T, run, fx);
  return run;
}

/// Embedded curves: finer sampling (the y box is larger than the curve), and a box budget far
/// above what these curves need (a few thousand boxes), so that a failure is a quick Budget stop.
CurveSolverOptions embedded_options() {
  CurveSolverOptions o;
  o.sample_spacing = 1.0 / 256;
  o.max_boxes = 30000;
  return o;
}

/// Uncertified vertices joined by edges shorter than `within` (scaled), as clusters: the number
/// of clusters and the branch ends leaving each (diagnostic for a node split into several boxes).
std::string cluster_view(const CurveSolveResult& r, const kc::test::Box& box, double within) {
  const std::size_t nv = r.vertices.size();
  std::vector<std::size_t> parent(nv);
  for (std::size_t i = 0; i < nv; ++i) parent[i] = i;
  auto find = [&](std::size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  auto inner = [&](const kc::CurveEdge& e) {
    return !r.vertices[static_cast<std::size_t>(e.from)].certified && !r.vertices[static_cast<std::size_t>(e.to)].certified &&
           kc::test::scaled_distance(e.samples.front(), e.samples.back(), box) <= within && e.length <= within * 10;
  };
  for (const auto& e : r.edges)
    if (inner(e)) parent[find(static_cast<std::size_t>(e.from))] = find(static_cast<std::size_t>(e.to));
  std::map<std::size_t, std::pair<int, int>> clusters;  // root -> (vertices, branch ends leaving)
  for (std::size_t i = 0; i < nv; ++i)
    if (!r.vertices[i].certified && r.vertices[i].kind != CurveVertexKind::LoopPoint) ++clusters[find(i)].first;
  for (const auto& e : r.edges)
    if (!inner(e))
      for (int v : {e.from, e.to})
        if (clusters.count(find(static_cast<std::size_t>(v)))) ++clusters[find(static_cast<std::size_t>(v))].second;
  std::ostringstream os;
  os << clusters.size() << " cluster(s) of uncertified vertices:";
  for (const auto& [root, c] : clusters) os << " [" << c.first << " vertices, " << c.second << " branches leave]";
  return os.str();
}

}  // namespace

// ------------------------------------------------------------------------------------------
// The fixtures themselves (independent of the solver)

TEST(CurveFixtures, ParametrisationsLieOnTheCurvesAndLengthsAreKnown) {
  std::vector<CurveFixture> all = kc::test::smooth_fixtures();
  all.push_back(kc::test::figure_eight());
  all.push_back(kc::test::circle_tangent_to_domain_side());
  all.push_back(kc::test::circle_tangent_to_domain_face_3d());
  all.push_back(kc::test::cusp());
  all.push_back(kc::test::diagonal_line());
  all.push_back(kc::test::diagonal_line_and_circle());
  all.push_back(kc::test::tilted_ellipse(Rational(3, 2), Rational(1, 2), Rational(1, 4), Rational(-1, 3), Rational(1, 2),
                                         Rational(-3, 4), Rational(1, 5), Rational(1, 4), Rational(3, 8)));
  for (int n : {4, 8}) all.push_back(kc::test::embed(kc::test::circle_3d(), n, 7));
  all.push_back(kc::test::embed(kc::test::twisted_cubic(), 4, 11));
  for (const auto& fx : all) {
    SCOPED_TRACE(fx.name);
    kc::check_system(fx.system);
    EXPECT_EQ(static_cast<int>(fx.system.equations.size()), fx.system.num_unknowns() - 1);
    const kc::test::ResidualChecker residual(fx.system);
    double worst = 0;
    for (const auto& p : kc::test::reference_points(fx, 400)) worst = std::max(worst, residual(p));
    EXPECT_LE(worst, 1e-9);
    EXPECT_GT(kc::test::reference_length(fx), 0.1);
  }
  auto len = [](const CurveFixture& fx) { return kc::test::reference_length(fx); };
  const double pi = std::numbers::pi;
  EXPECT_NEAR(len(kc::test::circle_3d()), 2 * pi * std::sqrt(8.0) / 3, 1e-7);
  EXPECT_NEAR(len(kc::test::circle_tangent_to_domain_side()), 2 * pi * 3 / 8, 1e-7);
  EXPECT_NEAR(len(kc::test::circle_tangent_to_split_planes()), 2 * pi / 5, 1e-7);
  EXPECT_NEAR(len(kc::test::circle_through_split_corner()), 2 * pi * std::sqrt(0.08), 1e-7);
  EXPECT_NEAR(len(kc::test::diagonal_line()), std::sqrt(2.0), 1e-7);
  EXPECT_NEAR(len(kc::test::cusp()), 16.0 / 27 * (std::pow(13.0 / 4, 1.5) - 1), 1e-6);
  EXPECT_NEAR(len(kc::test::circle_tangent_to_domain_face_3d()), 2 * pi, 1e-7);
  EXPECT_NEAR(len(kc::test::diagonal_line_and_circle()), std::sqrt(2.0) + 0.2 * pi, 1e-7);
  // Twisted cubic: int_-1^1 sqrt(1 + 4t^2 + 9t^4) dt by Simpson.
  double simpson = 0;
  for (int k = 0; k <= 2000; ++k) {
    const double t = -1 + k / 1000.0;
    simpson += (k == 0 || k == 2000 ? 1 : (k % 2 ? 4 : 2)) * std::sqrt(1 + 4 * t * t + 9 * t * t * t * t);
  }
  EXPECT_NEAR(len(kc::test::twisted_cubic()), simpson / 3000.0, 1e-6);
  const auto tc = kc::test::clipped_topology(kc::test::twisted_cubic());
  EXPECT_EQ(tc.arcs, 1);
  EXPECT_EQ(tc.loops, 0);
}

TEST(CurveFixtures, EmbeddingsAreDenseAndKeepTheTopology) {
  for (int n = 4; n <= 8; ++n) {
    const CurveFixture fx = kc::test::embed(kc::test::circle_3d(), n, 100 + n);
    SCOPED_TRACE(fx.name);
    ASSERT_EQ(fx.system.num_unknowns(), n);
    for (const auto& f : fx.system.equations) EXPECT_EQ(static_cast<int>(f.axes().size()), n) << "an equation misses an unknown";
    EXPECT_EQ(fx.expect.loops, 1);
    EXPECT_EQ(fx.expect.boundary_points, 0);
    const auto e = kc::test::random_embedding(n, 100 + n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        Rational s(0);
        for (int k = 0; k < n; ++k) s += e.A[i][k] * e.A_inverse[k][j];
        EXPECT_EQ(s, Rational(i == j ? 1 : 0));
      }
  }
  const CurveFixture loops = kc::test::embed(kc::test::two_loops_3d(), 4, 5);
  EXPECT_EQ(loops.expect.loops, 2);
  EXPECT_EQ(loops.expect.components, 2);
}

TEST(CurveFixtures, ParallelLinesSheetSolvesTheSystem) {
  const auto sys = kc::test::parallel_lines_system();
  kc::check_system(sys);
  ASSERT_EQ(sys.equations.size(), 4u);
  const kc::test::ResidualChecker residual(sys);
  for (double s : {-0.3, -0.1, 0.0, 0.2, 0.33})
    for (double v : {-2.5, 0.0, 1.75}) EXPECT_LE(residual(kc::test::parallel_lines_sheet_point(s, v)), 1e-12) << s << ' ' << v;
  // Off the sheet (v1 != v2) it does not.
  Point off = kc::test::parallel_lines_sheet_point(0.1, 0.5);
  off[3] += 0.25;
  EXPECT_GT(residual(off), 1e-3);
  EXPECT_TRUE(kc::test::parallel_lines_sheet_meets({{-2, 2}, {-3, 3}, {-2, 2}, {-3, 3}, {-1, 1}}));
  EXPECT_FALSE(kc::test::parallel_lines_sheet_meets({{-2, 2}, {-3, 0}, {-2, 2}, {1, 3}, {-1, 1}}));
  EXPECT_FALSE(kc::test::parallel_lines_sheet_meets({{-2, 2}, {-3, 3}, {-2, 2}, {-3, 3}, {0.5, 1}}));
}

// ------------------------------------------------------------------------------------------
// Planted curves, interval kernel

TEST(CurveSolver, CircleIn3D) {
  // One loop; its certified length is 2 pi r within 1e-3 relative (checked by the harness) and
  // nothing of it is left uncertified.
  const CurveFixture fx = kc::test::circle_3d();
  const CheckedRun run = expect_fixture<kc::Interval>(fx);
  const CurveSolveResult& r = run.result;
  EXPECT_NEAR(r.stats.certified_length, 2 * std::numbers::pi * std::sqrt(8.0) / 3, 1e-3 * 2 * std::numbers::pi) << describe(r);
  EXPECT_NEAR(r.stats.length, r.stats.certified_length, 1e-12 * r.stats.length) << "an uncertified edge on a smooth circle";
  EXPECT_GT(r.stats.arcs, 0u);
}

TEST(CurveSolver, AnExclusionRegionClosesTheBoxesInsideIt) {
  // A solver takes a declared exclusion region on trust: here x > 1/2, which holds part of the
  // circle, so that the effect shows. Every box proved inside closes as excluded-region (detail:
  // the region's index), and no edge sample lies in such a box.
  CurveFixture fx = kc::test::circle_3d();
  kc::ExclusionRegion<Rational> right;
  right.positive.push_back(kc::test::var(fx.system, 0) - kc::test::cst(Rational(1, 2)));
  right.why = "a test region";
  fx.system.exclusions.push_back(right);
  kc::check_system(fx.system);
  const CurveSolveResult r = solve_curve(fx.system.cast<kc::Interval>());
  EXPECT_GT(r.stats.excluded_region, 0u) << describe(r);
  std::size_t leaves = 0;
  for (const auto& nd : r.certificate.nodes) {
    if (nd.leaf != kc::CurveLeaf::ExcludedRegion) continue;
    ++leaves;
    EXPECT_EQ(nd.detail, 0);
    EXPECT_GT(nd.box[0].first, Rational(1, 2));
    for (const auto& e : r.edges)
      for (const auto& p : e.samples) {
        bool inside = true;
        for (std::size_t j = 0; j < p.size(); ++j)
          inside = inside && p[j] > nd.box[j].first.to_double() && p[j] < nd.box[j].second.to_double();
        EXPECT_FALSE(inside) << "a sample inside an excluded box";
      }
  }
  EXPECT_EQ(leaves, r.stats.excluded_region);
  double xmax = -1;
  for (const auto& e : r.edges)
    for (const auto& p : e.samples) xmax = std::max(xmax, p[0]);
  EXPECT_LT(xmax, 0.75) << "the circle reaches x = 1/9 + sqrt(8)/3 * sqrt(8)/3 = 1.0 without the region";
  // A true exclusion (z > 0.93: the circle's highest point has z = 2/9 + sqrt(40)/9 < 0.9255)
  // changes nothing: the same certified loop.
  CurveFixture top = kc::test::circle_3d();
  kc::ExclusionRegion<Rational> above;
  above.positive.push_back(kc::test::var(top.system, 2) - kc::test::cst(Rational(93, 100)));
  top.system.exclusions.push_back(above);
  const CheckedRun run = expect_fixture<kc::Interval>(top);
  EXPECT_NEAR(run.result.stats.certified_length, 2 * std::numbers::pi * std::sqrt(8.0) / 3, 1e-3 * 2 * std::numbers::pi);
  // A region with no polynomial would close every box: refused.
  fx.system.exclusions.push_back({});
  EXPECT_THROW(kc::check_system(fx.system), kc::DomainError);
}

TEST(CurveSolver, TwoDisjointLoops) {
  expect_fixture<kc::Interval>(kc::test::two_loops_3d());
  expect_fixture<kc::Interval>(kc::test::cassini_ovals());
}

TEST(CurveSolver, TwistedCubicIsOneArcWithTwoBoundaryPoints) {
  const CurveFixture fx = kc::test::twisted_cubic();
  const CheckedRun run = expect_fixture<kc::Interval>(fx);
  const CurveSolveResult& r = run.result;
  // The two ends are the proved crossings (-1, 1, -1) and (1, 1, 1).
  for (const Point& end : {Point{-1, 1, -1}, Point{1, 1, 1}}) {
    int hits = 0;
    for (const auto& v : r.vertices)
      if (v.kind == CurveVertexKind::DomainBoundary && v.certified && kc::test::euclid(v.point, end) < 1e-12) {
        ++hits;
        for (std::size_t i = 0; i < 3; ++i) EXPECT_TRUE(v.box[i][0] <= end[i] && end[i] <= v.box[i][1]) << "proved box misses the crossing";
      }
    EXPECT_EQ(hits, 1) << pt(end) << ": " << describe(r);
  }
  for (const auto& e : r.edges) EXPECT_FALSE(e.closed);
}

void expect_figure_eight(const CurveSolverOptions& opt) {
  // One Singular vertex (uncertified, a small box around the node (0, 0)) with the four branches
  // of the node, i.e. the two lobes; all edges certified; no other vertex.
  const CurveFixture fx = kc::test::figure_eight();
  const CheckedRun run = run_and_check<kc::Interval>(fx, opt);
  EXPECT_TRUE(run.problems.empty()) << run.message(fx, "interval") << "\n  " << cluster_view(run.result, fx.system.box, 1e-4);
  for (const auto& v : run.result.vertices)
    if (v.kind == CurveVertexKind::Singular) {
      EXPECT_FALSE(v.certified);
      ASSERT_EQ(v.box.size(), 2u);
      EXPECT_TRUE(v.box[0][0] <= 0 && 0 <= v.box[0][1] && v.box[1][0] <= 0 && 0 <= v.box[1][1])
          << "the node (0, 0) is outside the singular box";
      EXPECT_LE(v.box[0][1] - v.box[0][0], 1e-3) << "not a small box";
    }
}

TEST(CurveSolver, FigureEightHasOneSingularVertexWithFourBranches) {
  CurveSolverOptions opt;
  opt.tolerance = 1e-5;  // the node's box is this small; the expectations hold at any tolerance
  expect_figure_eight(opt);
}

TEST(CurveSolver, FigureEightAtDefaultTolerance) { expect_figure_eight({}); }

TEST(CurveSolver, CircleTangentToTheDomainSideGivesAnUnresolvedVertex) {
  // The circle touches y = 0 at (2/5, 0): a double root of the face solve, which no test can
  // prove. Expected: one uncertified Unresolved vertex at the touching point with the two
  // branches of the loop, all edges certified, the full length.
  expect_fixture<kc::Interval>(kc::test::circle_tangent_to_domain_side());
}

TEST(CurveSolver, CircleTangentToADomainFaceIn3D) {
  expect_fixture<kc::Interval>(kc::test::circle_tangent_to_domain_face_3d());
}

TEST(CurveSolver, CuspHasOneSingularVertexWithTwoBranches) {
  // y^2 = x^3: a singular point with two branches, both leaving through x = 1.
  const CurveFixture fx = kc::test::cusp();
  const CheckedRun run = run_and_check<kc::Interval>(fx);
  EXPECT_TRUE(run.problems.empty()) << run.message(fx, "interval") << "\n  " << cluster_view(run.result, fx.system.box, 1e-3);
}

TEST(CurveSolver, IsolatedPointIsOneUncertifiedVertex) {
  // x^2 + y^2 = 0: the solution set is the point (0, 0). No edge; one uncertified vertex
  // (Isolated, or Singular) whose box contains it.
  const auto sys = kc::test::isolated_point_system();
  const CurveSolveResult r = kc::solve_curve(sys.cast<kc::Interval>());
  EXPECT_EQ(r.status, CurveStatus::Complete) << describe(r);
  EXPECT_TRUE(r.edges.empty()) << describe(r);
  ASSERT_EQ(r.vertices.size(), 1u) << describe(r);
  const auto& v = r.vertices[0];
  EXPECT_FALSE(v.certified);
  EXPECT_TRUE(v.kind == CurveVertexKind::Isolated || v.kind == CurveVertexKind::Singular) << kc::to_string(v.kind);
  ASSERT_EQ(v.box.size(), 2u);
  EXPECT_TRUE(v.box[0][0] <= 0 && 0 <= v.box[0][1] && v.box[1][0] <= 0 && 0 <= v.box[1][1]) << "the point (0, 0) is outside the vertex box";
}

TEST(CurveSolver, CircleTangentToInteriorSplitPlanesIsFullyCertified) {
  // Tangent to x = 1/2 and y = 1/2: the solver must shift those split planes and prove
  // everything: one closed certified loop, only loop-point vertices.
  const CurveFixture fx = kc::test::circle_tangent_to_split_planes();
  const CheckedRun run = expect_fixture<kc::Interval>(fx);
  for (const auto& v : run.result.vertices) EXPECT_EQ(v.kind, CurveVertexKind::LoopPoint) << describe(run.result);
}

TEST(CurveSolver, CurvesThroughBoxCorners) {
  // y = x through the domain corners (0,0), (1,1); with a disjoint circle that forces
  // subdivision, so the line also passes through the corners of the subdivision boxes on the
  // diagonal; and a circle through (1/2, 1/2), the corner of the first four boxes.
  expect_fixture<kc::Interval>(kc::test::diagonal_line());
  expect_fixture<kc::Interval>(kc::test::diagonal_line_and_circle());
  expect_fixture<kc::Interval>(kc::test::circle_through_split_corner());
}

TEST(CurveSolver, EmbeddedCircleInFourToSixUnknowns) {
  for (int n = 4; n <= 6; ++n) expect_fixture<kc::Interval>(kc::test::embed(kc::test::circle_3d(), n, 100 + n), embedded_options());
}

TEST(CurveSolver, EmbeddedCircleInEightUnknowns) {
#ifdef KCONTACT_SANITIZED
  // ~16 s in Release, ~470 s under ASan/UBSan on the CI machine: the Release run covers it; the
  // sanitizer run keeps the 4- to 6-unknown embeddings, which exercise the same code paths.
  GTEST_SKIP() << "Release-only (too slow under the sanitizers)";
#endif
  expect_fixture<kc::Interval>(kc::test::embed(kc::test::circle_3d(), 8, 108), embedded_options());
}

TEST(CurveSolver, EmbeddedTwistedCubicAndTwoLoops) {
  expect_fixture<kc::Interval>(kc::test::embed(kc::test::two_loops_3d(), 4, 5), embedded_options());
  expect_fixture<kc::Interval>(kc::test::embed(kc::test::twisted_cubic(), 4, 11), embedded_options());
  expect_fixture<kc::Interval>(kc::test::embed(kc::test::twisted_cubic(), 5, 12), embedded_options());
}

TEST(CurveSolver, ParallelLinesAreReportedDegenerate) {
#ifdef KCONTACT_SANITIZED
  // The full search takes minutes under ASan/UBSan; StopOnDegenerateEndsAtTheFirstSheetRegion
  // covers the degenerate path there, and the Release run keeps this one.
  GTEST_SKIP() << "Release-only (too slow under the sanitizers)";
#endif
  // Paper Fig. 3: the solution set is a 2-dimensional sheet. The solver must stop with status
  // Degenerate (not a budget stop, not a hang), with regions that meet the sheet, and claim no
  // arc or point of it as certified.
  const auto sys = kc::test::parallel_lines_system();
  CurveSolverOptions opt;
  opt.max_boxes = 20000;
  opt.face_max_boxes = 300;     // the faces meet the sheet in curves: keep their solves short
  opt.time_limit_seconds = 90;  // a safety net, not an assertion: a stop on it is a Budget status
  for (int pass = 0; pass < 2; ++pass) {
    SCOPED_TRACE(pass == 0 ? "interval" : "float");
    CurveSolveResult r;
    try {
      r = pass == 0 ? kc::solve_curve(sys.cast<kc::Interval>(), opt) : kc::solve_curve(sys.cast<double>(), opt);
    } catch (const std::exception& e) {
      ADD_FAILURE() << "solve_curve threw: " << e.what();
      continue;
    }
    EXPECT_EQ(r.status, CurveStatus::Degenerate) << describe(r);
    EXPECT_FALSE(r.degenerate_regions.empty()) << describe(r);
    EXPECT_TRUE(r.singular_curve_regions.empty()) << "a 2-dimensional sheet is not a singular curve: " << describe(r);
    EXPECT_LE(r.stats.boxes, opt.max_boxes);
    EXPECT_GT(r.stats.degenerate_leaves, 0u);
    int misses = 0;
    for (const auto& g : r.degenerate_regions) {
      ASSERT_EQ(g.size(), 5u);
      if (!kc::test::parallel_lines_sheet_meets(g) && ++misses <= 3) {
        std::ostringstream os;
        for (const auto& iv : g) os << '[' << iv[0] << ", " << iv[1] << "] ";
        ADD_FAILURE() << "degenerate region " << os.str() << "misses the solution sheet";
      }
    }
    EXPECT_EQ(misses, 0) << "of " << r.degenerate_regions.size() << " regions";
    for (const auto& e : r.edges) EXPECT_FALSE(e.certified) << "a certified edge on a 2-dimensional sheet";
    for (const auto& v : r.vertices) EXPECT_FALSE(v.certified) << "a certified point on a 2-dimensional sheet";
  }
}

TEST(CurveSolver, StopOnDegenerateEndsAtTheFirstSheetRegion) {
  // The motion graph only needs to know that a tuple is degenerate: the solve stops at the first
  // 2-dimensional region, still says Degenerate, and marks the unexamined rest as Budget.
  const auto sys = kc::test::parallel_lines_system();
  CurveSolverOptions opt;
  opt.stop_on_degenerate = true;
  opt.face_max_boxes = 300;
  opt.max_boxes = 20000;  // safety net: a box cap, not a time cap (a loaded machine must not change the answer)
  const CurveSolveResult r = kc::solve_curve(sys.cast<kc::Interval>(), opt);
  EXPECT_EQ(r.status, CurveStatus::Degenerate) << describe(r);
  EXPECT_TRUE(r.limit_reached);
  EXPECT_EQ(r.degenerate_regions.size(), 1u) << describe(r);
  for (const auto& g : r.degenerate_regions) EXPECT_TRUE(kc::test::parallel_lines_sheet_meets(g));
  EXPECT_LT(r.stats.boxes, 2000u) << describe(r);
  for (const auto& e : r.edges) EXPECT_FALSE(e.certified);
}

TEST(CurveSolver, BudgetStopKeepsTheCurveCovered) {
  // A budget stop reports Budget vertices for the unexamined boxes; no part of the circle may be
  // lost, and nothing wrong is certified.
  const CurveFixture fx = kc::test::circle_3d();
  CurveSolverOptions opt;
  opt.max_boxes = 6;
  const CurveSolveResult r = kc::solve_curve(fx.system.cast<kc::Interval>(), opt);
  EXPECT_EQ(r.status, CurveStatus::Budget) << describe(r);
  EXPECT_TRUE(r.limit_reached);
  int budget = 0;
  for (const auto& v : r.vertices) budget += v.kind == CurveVertexKind::Budget ? 1 : 0;
  EXPECT_GT(budget, 0) << describe(r);
  Problems pr;
  check_contract(fx, r, opt, true, pr);
  check_coverage(fx, r, opt.sample_spacing, pr);
  EXPECT_TRUE(pr.empty()) << pr.str() << "\n  result: " << describe(r);
  // An unexamined box that holds part of the circle is reported at a point of it (projected from
  // the box centre), inside its box, not at the centre.
  const auto eqs = fx.system.cast<double>().equations;
  int on_curve = 0;
  for (const auto& v : r.vertices) {
    if (v.kind != CurveVertexKind::Budget) continue;
    ASSERT_EQ(v.point.size(), v.box.size());
    for (std::size_t j = 0; j < v.box.size(); ++j) {
      EXPECT_GE(v.point[j], v.box[j][0]);
      EXPECT_LE(v.point[j], v.box[j][1]);
    }
    double res = 0;
    for (const auto& e : eqs) res = std::max(res, std::abs(e.evaluate(v.point)));
    on_curve += res <= 1e-10 ? 1 : 0;
  }
  EXPECT_GT(on_curve, 0) << describe(r);
}

TEST(CurveSolver, WorkCapIsAFunctionOfTheComputation) {
  // The work cap: (curve boxes + face-solve boxes + polynomial no-loop tests + zero-hull rounds) x the system's
  // size. It stops the solve like a box cap (Budget vertices, the curve still covered), and two
  // runs stop at the same box.
  const CurveFixture fx = kc::test::circle_3d();
  const auto sys = fx.system.cast<kc::Interval>();
  std::size_t size = 0;
  for (const auto& e : sys.equations) size += e.size() * e.axes().size();
  for (const auto& c : sys.conditions) size += c.poly.size() * c.poly.axes().size();
  const CurveSolveResult full = kc::solve_curve(sys, CurveSolverOptions{});
  ASSERT_EQ(full.status, CurveStatus::Complete) << describe(full);
  EXPECT_EQ(full.stats.work_per_box, size);
  EXPECT_EQ(full.stats.work, (full.stats.boxes + full.stats.face_boxes + full.stats.no_loop_polys_tried +
                              full.stats.no_loop_hulls_tried) *
                                 size);
  ASSERT_GT(full.stats.boxes, 8u);

  CurveSolverOptions opt;
  opt.max_work = full.stats.work / 4;
  const CurveSolveResult a = kc::solve_curve(sys, opt), b = kc::solve_curve(sys, opt);
  EXPECT_EQ(a.status, CurveStatus::Budget) << describe(a);
  EXPECT_TRUE(a.limit_reached);
  EXPECT_GE(a.stats.work, opt.max_work);
  EXPECT_LT(a.stats.boxes, full.stats.boxes);
  EXPECT_EQ(a.stats.boxes, b.stats.boxes);
  EXPECT_EQ(a.stats.work, b.stats.work);
  EXPECT_EQ(a.vertices.size(), b.vertices.size());
  EXPECT_EQ(a.edges.size(), b.edges.size());
  Problems pr;
  check_contract(fx, a, opt, true, pr);
  check_coverage(fx, a, opt.sample_spacing, pr);
  EXPECT_TRUE(pr.empty()) << pr.str() << "\n  result: " << describe(a);

  // A cap above the work needed changes nothing.
  opt.max_work = full.stats.work + 1;
  const CurveSolveResult c = kc::solve_curve(sys, opt);
  EXPECT_EQ(c.status, CurveStatus::Complete) << describe(c);
  EXPECT_EQ(c.stats.boxes, full.stats.boxes);
  EXPECT_EQ(c.edges.size(), full.edges.size());
}

TEST(CurveSolver, HarnessDetectsBrokenResults) {
  // The checks above are not vacuous: a correct result of the two loops, broken in one way at a
  // time, is rejected.
  const CurveFixture fx = kc::test::two_loops_3d();
  const CurveSolverOptions opt;
  const CurveSolveResult good = kc::solve_curve(fx.system.cast<kc::Interval>(), opt);
  auto problems = [&](const CurveSolveResult& r, bool certified) {
    Problems pr;
    check_contract(fx, r, opt, certified, pr);
    check_coverage(fx, r, opt.sample_spacing, pr);
    check_topology(fx, r, certified, 1e-3, pr);
    return pr;
  };
  ASSERT_TRUE(problems(good, true).empty()) << problems(good, true).str();
  ASSERT_FALSE(good.edges.empty());
  {  // a lost loop: its edges and vertices removed
    CurveSolveResult r = good;
    const int v = r.edges.back().from;
    r.edges.pop_back();
    r.vertices[static_cast<std::size_t>(v)].edges.clear();
    r.vertices[static_cast<std::size_t>(v)].kind = CurveVertexKind::Isolated;
    EXPECT_FALSE(problems(r, true).empty());
  }
  {  // a sample off the curve
    CurveSolveResult r = good;
    r.edges[0].samples[r.edges[0].samples.size() / 2][0] += 1e-6;
    EXPECT_FALSE(problems(r, true).empty());
  }
  {  // a gap in the samples
    CurveSolveResult r = good;
    auto& s = r.edges[0].samples;
    s.erase(s.begin() + 1, s.begin() + static_cast<std::ptrdiff_t>(s.size() / 2));
    EXPECT_FALSE(problems(r, true).empty());
  }
  {  // a claim from the float kernel
    EXPECT_FALSE(problems(good, false).empty());
  }
  {  // an edge left uncertified
    CurveSolveResult r = good;
    r.edges[0].certified = false;
    EXPECT_FALSE(problems(r, true).empty());
  }
}

// ------------------------------------------------------------------------------------------
// Other kernels

TEST(CurveSolver, ExactKernel) {
  expect_fixture<Rational>(kc::test::diagonal_line());
  expect_fixture<Rational>(kc::test::circle_through_split_corner());
}

TEST(CurveSolver, MpfrKernel) {
  expect_fixture<kc::MpfrInterval>(kc::test::circle_3d());
  expect_fixture<kc::MpfrInterval>(kc::test::twisted_cubic());
}

TEST(CurveSolver, FloatKernelNeverCertifiesAndAgrees) {
  // The same algorithm without claims: nothing certified (checked by the harness for every
  // float run); on these well-conditioned curves the topology and the total length agree with
  // the certified runs.
  expect_fixture<double>(kc::test::circle_3d());
  expect_fixture<double>(kc::test::twisted_cubic());
  expect_fixture<double>(kc::test::two_loops_3d());
  CurveSolverOptions opt;
  opt.tolerance = 1e-5;
  const CurveSolveResult fr = kc::solve_curve(kc::test::figure_eight().system.cast<double>(), opt);
  for (const auto& v : fr.vertices) EXPECT_FALSE(v.certified);
  for (const auto& e : fr.edges) EXPECT_FALSE(e.certified);
  EXPECT_FALSE(fr.certified_kernel);
  EXPECT_EQ(fr.stats.certified_length, 0.0);
}

/// The circle of sphere = 0, plane = 0 written ill-conditioned: sphere = 0 and sphere + eps plane
/// = 0 have the same solution set, but the Jacobian's rows differ by eps grad(plane).
CurveFixture ill_conditioned_circle(const std::vector<Rational>& c, const Rational& R, const std::vector<Rational>& n,
                                    const Rational& delta, const kc::test::Box& box, const Rational& eps) {
  CurveFixture fx = kc::test::sphere_plane_circle(c, R, n, delta, box, "ill_conditioned_circle");
  fx.system.equations[1] = fx.system.equations[0] + fx.system.equations[1].scale(eps);
  return fx;
}

TEST(CurveSolver, PolynomialNoLoopPassesWhereTheJacobianIsIllConditioned) {
  // eps = 1/64: C ~ the inverse of [J; v^T] has entries ~ 64 that cancel at every point, so the
  // interval test needs boxes ~ eps wide while the polynomial one passes in wide boxes. All three
  // runs (off, the default, tried everywhere) find the same certified circle (contract, coverage
  // and topology checked).
  const CurveFixture fx = ill_conditioned_circle({Rational(0), Rational(0), Rational(0)}, Rational(1),
                                                 {Rational(1), Rational(2), Rational(2)}, Rational(1),
                                                 kc::test::cube(3, Rational(-6, 5), Rational(5, 4)), Rational(1, 64));
  CurveSolverOptions off, everywhere;
  off.polynomial_no_loop = false;
  everywhere.polynomial_no_loop_below = std::numeric_limits<double>::infinity();
  const CheckedRun without = expect_fixture<kc::Interval>(fx, off);
  const CheckedRun dflt = expect_fixture<kc::Interval>(fx);
  const CheckedRun all = expect_fixture<kc::Interval>(fx, everywhere);
  const std::string counts = "boxes: off " + std::to_string(without.result.stats.boxes) + ", default " +
                             std::to_string(dflt.result.stats.boxes) + ", everywhere " + std::to_string(all.result.stats.boxes);
  for (const CheckedRun* r : {&without, &dflt, &all}) {
    EXPECT_EQ(r->result.status, CurveStatus::Complete) << describe(r->result);
    EXPECT_LE(r->result.stats.no_loop_polys_proved, r->result.stats.no_loop_polys_tried);
    EXPECT_NEAR(r->result.stats.certified_length, without.result.stats.certified_length,
                1e-3 * without.result.stats.certified_length);
  }
  EXPECT_EQ(without.result.stats.no_loop_polys_tried, 0u);
  EXPECT_GT(dflt.result.stats.no_loop_polys_proved, 0u);
  // Above the bound of 2 the default keeps trying only because it pays here.
  EXPECT_LT(20 * dflt.result.stats.boxes, without.result.stats.boxes) << counts;
  EXPECT_LT(20 * all.result.stats.boxes, without.result.stats.boxes) << counts;
  // The well-conditioned circle: the polynomial test changes little there, never for the worse.
  const CurveFixture plain = kc::test::circle_3d();
  const CheckedRun p = expect_fixture<kc::Interval>(plain);
  const CheckedRun q = expect_fixture<kc::Interval>(plain, off);
  EXPECT_LE(p.result.stats.boxes, q.result.stats.boxes);
}

TEST(CurveSolverProperty, IllConditionedCirclesStayCertifiedAndComplete) {
  // Random circles written with eps from 1/16 to 1/4096, with the polynomial no-loop test on (the
  // default): every planted circle is found and certified with the right topology and length, and
  // the harness refutes nothing that is certified.
  check_property("ill-conditioned circles", 24, [] {
    const std::vector<Rational> c{Rational(*rc::gen::inRange(-4, 5), 4), Rational(*rc::gen::inRange(-4, 5), 4),
                                  Rational(*rc::gen::inRange(-4, 5), 4)};
    const Rational R(*rc::gen::inRange(2, 7), 4);
    std::vector<Rational> nrm{Rational(*rc::gen::inRange(-3, 4)), Rational(*rc::gen::inRange(-3, 4)), Rational(*rc::gen::inRange(-3, 4))};
    if (nrm[0].is_zero() && nrm[1].is_zero() && nrm[2].is_zero()) nrm[2] = Rational(1);
    const Rational nmax = std::max({kc::abs(nrm[0]), kc::abs(nrm[1]), kc::abs(nrm[2])});
    const Rational delta = Rational(*rc::gen::inRange(-4, 5), 8) * R * nmax;
    kc::test::Box box;
    for (std::size_t i = 0; i < 3; ++i)
      box.push_back({c[i] - R - Rational(*rc::gen::inRange(1, 5), 8), c[i] + R + Rational(*rc::gen::inRange(1, 5), 8)});
    const Rational eps(1, 1L << *rc::gen::inRange(4, 13));
    const CurveFixture fx = ill_conditioned_circle(c, R, nrm, delta, box, eps);
    CurveSolverOptions opt;
    opt.max_boxes = 60000;
    const CheckedRun run = run_and_check<kc::Interval>(fx, opt);
    RC_LOG() << "eps " << eps.str() << ": " << run.message(fx, "interval");
    RC_ASSERT(run.problems.empty());
    RC_ASSERT(run.result.status == CurveStatus::Complete);
  });
}

TEST(CurveSolver, BothSplitRulesGiveTheSameCertifiedCurves) {
  // The split rule picks which axis is cut first, nothing else: with either rule every planted
  // curve is found, certified, with the same components and length (the harness checks the
  // contract, the coverage of the planted branches and the topology), and the cusp is one
  // singular vertex with two branches.
  for (const CurveFixture& fx : kc::test::smooth_fixtures()) {
    CurveSolverOptions widest;
    widest.split_rule = kc::SplitRule::Widest;
    const CheckedRun a = expect_fixture<kc::Interval>(fx, widest);
    const CheckedRun b = expect_fixture<kc::Interval>(fx);
    EXPECT_EQ(count_topology(a.result, true).components, count_topology(b.result, true).components) << fx.name;
    EXPECT_NEAR(a.result.stats.certified_length, b.result.stats.certified_length, 1e-3 * b.result.stats.certified_length)
        << fx.name;
  }
  CurveSolverOptions widest;
  widest.split_rule = kc::SplitRule::Widest;
  const CurveFixture cusp = kc::test::cusp();
  const CheckedRun run = run_and_check<kc::Interval>(cusp, widest);
  EXPECT_TRUE(run.problems.empty()) << run.message(cusp, "interval, widest first");
}

TEST(CurveSolver, TheZeroHullGivesTheSameCertifiedCurves) {
  // The zero hull (CurveSolverOptions::zero_hull) decides where the no-loop test is run, never
  // what a proved box claims: with it every planted curve is found and certified with the same
  // components and length (the harness checks the contract, the coverage of the planted branches
  // and the topology), the singular ones are still reported, and no fixture needs more boxes.
  CurveSolverOptions hull;
  hull.zero_hull = true;
  std::size_t with = 0, without = 0, proved = 0;
  for (const CurveFixture& fx : kc::test::smooth_fixtures()) {
    const CheckedRun a = expect_fixture<kc::Interval>(fx, hull);
    const CheckedRun b = expect_fixture<kc::Interval>(fx);
    EXPECT_EQ(count_topology(a.result, true).components, count_topology(b.result, true).components) << fx.name;
    EXPECT_NEAR(a.result.stats.certified_length, b.result.stats.certified_length, 1e-3 * b.result.stats.certified_length)
        << fx.name;
    EXPECT_LE(a.result.stats.no_loop_hulls_proved, a.result.stats.no_loop_hulls_tried) << fx.name;
    EXPECT_EQ(b.result.stats.no_loop_hulls_tried, 0u) << fx.name;
    with += a.result.stats.boxes;
    without += b.result.stats.boxes;
    proved += a.result.stats.no_loop_hulls_proved;
  }
  EXPECT_GT(proved, 0u);
  EXPECT_LT(with, without);
  std::printf("planted fixtures: %zu boxes with the zero hull, %zu without\n", with, without);
  const CurveFixture cusp = kc::test::cusp();
  const CheckedRun run = run_and_check<kc::Interval>(cusp, hull);
  EXPECT_TRUE(run.problems.empty()) << run.message(cusp, "interval, zero hull");
}

// ------------------------------------------------------------------------------------------
// Singular curves: the equations meet tangentially all along a curve (the rank of J drops on
// the whole curve), which no subdivision test can certify. The solver reports them (status
// Degenerate, singular_curve_regions) instead of splitting along them down to the tolerance.

/// The unit sphere and the cylinder x^2 + y^2 = 1 (tests/data/systems/sphere_in_cylinder.json):
/// they touch along the circle z = 0, where their gradients are parallel.
PolySystem<Rational> sphere_in_cylinder() {
  PolySystem<Rational> s = kc::test::empty_system(
      {{Rational(-2), Rational(9, 4)}, {Rational(-7, 4), Rational(2)}, {Rational(-2), Rational(2)}});
  using kc::test::sq;
  const auto x = kc::test::var(s, 0), y = kc::test::var(s, 1), z = kc::test::var(s, 2);
  s.equations = {sq(x) + sq(y) + sq(z) - kc::test::cst(Rational(1)), sq(x) + sq(y) - kc::test::cst(Rational(1))};
  return s;
}

bool dbox_holds(const std::vector<std::array<double, 2>>& b, const std::vector<double>& p, double slack) {
  for (std::size_t j = 0; j < b.size(); ++j)
    if (p[j] < b[j][0] - slack || p[j] > b[j][1] + slack) return false;
  return true;
}

TEST(CurveSolverSingularCurve, ASphereTouchingACylinderAlongACircleIsReported) {
  const auto sys = sphere_in_cylinder();
  for (int pass = 0; pass < 2; ++pass) {
    SCOPED_TRACE(pass == 0 ? "interval" : "float");
    const CurveSolveResult r = pass == 0 ? kc::solve_curve(sys.cast<kc::Interval>()) : kc::solve_curve(sys.cast<double>());
    EXPECT_EQ(r.status, CurveStatus::Degenerate) << describe(r);
    EXPECT_TRUE(r.degenerate_regions.empty()) << "a curve is not a 2-dimensional region: " << describe(r);
    ASSERT_FALSE(r.singular_curve_regions.empty()) << describe(r);
    EXPECT_GT(r.stats.singular_curve_leaves, 0u);
    EXPECT_LE(r.stats.singular_curve_leaves, r.stats.singular_leaves);
    for (const auto& e : r.edges) EXPECT_FALSE(e.certified) << "a certified edge on a singular curve";
    for (const auto& v : r.vertices) EXPECT_FALSE(v.certified) << "a certified point on a singular curve";
    // Every point of the circle lies in a singular-curve region and in a Singular vertex's box
    // (nothing of it is lost), and every region meets the circle.
    int lost = 0;
    for (int k = 0; k < 720; ++k) {
      const double a = 2 * std::numbers::pi * k / 720;
      const std::vector<double> p{std::cos(a), std::sin(a), 0.0};
      bool in_region = false, in_vertex = false;
      for (const auto& g : r.singular_curve_regions) in_region = in_region || dbox_holds(g, p, 1e-12);
      for (const auto& v : r.vertices)
        in_vertex = in_vertex || (v.kind == CurveVertexKind::Singular && dbox_holds(v.box, p, 1e-12));
      if (!(in_region && in_vertex) && ++lost <= 3) ADD_FAILURE() << "circle point at angle " << a << " not reported";
    }
    EXPECT_EQ(lost, 0);
    // A singular vertex is reported at the probe's point of the circle (deflated Newton).
    for (const auto& v : r.vertices)
      if (v.kind == CurveVertexKind::Singular && v.reason.find("singular curve") != std::string::npos) {
        ASSERT_EQ(v.point.size(), 3u);
        EXPECT_NEAR(std::hypot(v.point[0], v.point[1]), 1.0, 1e-9);
        EXPECT_NEAR(v.point[2], 0.0, 1e-6);
        EXPECT_TRUE(dbox_holds(v.box, v.point, 0));
      }
    for (const auto& g : r.singular_curve_regions) {
      bool meets = false;
      for (int k = 0; k < 7200 && !meets; ++k) {
        const double a = 2 * std::numbers::pi * k / 7200;
        meets = dbox_holds(g, {std::cos(a), std::sin(a), 0.0}, 1e-3);
      }
      EXPECT_TRUE(meets) << "a singular-curve region off the circle";
    }
  }
  // Without the probe the circle is split down to the tolerance and reported as one unresolved
  // lump (once as an "isolated" vertex): no singular-curve region, more boxes.
  CurveSolverOptions off;
  off.detect_singular_curve = false;
  const CurveSolveResult w = kc::solve_curve(sys.cast<kc::Interval>(), off);
  EXPECT_TRUE(w.singular_curve_regions.empty());
  EXPECT_EQ(w.stats.singular_curve_probes, 0u);
  EXPECT_NE(w.status, CurveStatus::Degenerate) << describe(w);
}

TEST(CurveSolverSingularCurve, StopOnDegenerateProbesTheWholeBoxFirst) {
  // The motion graph's use: the first probe, on the whole domain before its faces are solved,
  // finds the circle; the solve ends there.
  CurveSolverOptions opt;
  opt.stop_on_degenerate = true;
  const CurveSolveResult r = kc::solve_curve(sphere_in_cylinder().cast<kc::Interval>(), opt);
  EXPECT_EQ(r.status, CurveStatus::Degenerate) << describe(r);
  EXPECT_EQ(r.singular_curve_regions.size(), 1u) << describe(r);
  EXPECT_EQ(r.stats.boxes, 1u) << describe(r);
  EXPECT_EQ(r.stats.face_solves, 0u);
  EXPECT_EQ(r.stats.singular_curve_probes, 1u);
}

TEST(CurveSolverSingularCurve, ASquaredCircleInThePlane) {
  // (x^2 + y^2 - 1/4)^2 = 0: one equation whose gradient vanishes on its whole zero set.
  PolySystem<Rational> s = kc::test::empty_system({{Rational(-3, 5), Rational(2, 3)}, {Rational(-5, 7), Rational(4, 7)}});
  using kc::test::sq;
  s.equations = {sq(sq(kc::test::var(s, 0)) + sq(kc::test::var(s, 1)) - kc::test::cst(Rational(1, 4)))};
  const CurveSolveResult r = kc::solve_curve(s.cast<kc::Interval>());
  EXPECT_EQ(r.status, CurveStatus::Degenerate) << describe(r);
  EXPECT_FALSE(r.singular_curve_regions.empty()) << describe(r);
  for (const auto& e : r.edges) EXPECT_FALSE(e.certified);
  for (int k = 0; k < 360; ++k) {
    const double a = 2 * std::numbers::pi * k / 360;
    const std::vector<double> p{0.5 * std::cos(a), 0.5 * std::sin(a)};
    bool in = false;
    for (const auto& g : r.singular_curve_regions) in = in || dbox_holds(g, p, 1e-12);
    EXPECT_TRUE(in) << "circle point at angle " << a << " outside every singular-curve region";
  }
}

TEST(CurveSolverSingularCurve, IsolatedSingularPointsAndIllConditionedCurvesAreNotSingularCurves) {
  // Where the rank of J drops only at points (a crossing, a cusp, an isolated point, two
  // cylinders crossing in two ellipses) or nowhere (an ill-conditioned circle), the probe
  // finds no singular curve, and the results stay what the other tests check.
  std::vector<std::pair<std::string, PolySystem<Rational>>> systems;
  systems.emplace_back("figure eight", kc::test::figure_eight().system);
  systems.emplace_back("cusp", kc::test::cusp().system);
  systems.emplace_back("isolated point", kc::test::isolated_point_system());
  {
    PolySystem<Rational> s = kc::test::empty_system(
        {{Rational(-7, 5), Rational(6, 5)}, {Rational(-6, 5), Rational(4, 3)}, {Rational(-5, 4), Rational(7, 5)}});
    using kc::test::sq;
    const auto x = kc::test::var(s, 0), y = kc::test::var(s, 1), z = kc::test::var(s, 2);
    s.equations = {sq(x) + sq(y) - kc::test::cst(Rational(1)), sq(x) + sq(z) - kc::test::cst(Rational(1))};
    systems.emplace_back("Steinmetz crossing", s);
  }
  systems.emplace_back("ill-conditioned circle",
                       ill_conditioned_circle({Rational(0), Rational(0), Rational(0)}, Rational(1),
                                              {Rational(1), Rational(2), Rational(2)}, Rational(1),
                                              kc::test::cube(3, Rational(-6, 5), Rational(5, 4)), Rational(1, 1024))
                           .system);
  for (const auto& [name, sys] : systems) {
    SCOPED_TRACE(name);
    const CurveSolveResult r = kc::solve_curve(sys.cast<kc::Interval>());
    EXPECT_NE(r.status, CurveStatus::Degenerate) << describe(r);
    EXPECT_TRUE(r.singular_curve_regions.empty()) << describe(r);
    EXPECT_EQ(r.stats.singular_curve_leaves, 0u);
  }
}

TEST(CurveSolver, KernelsAgreeOnTheCircle) {
  // Differential: interval, mpfr and float runs of the same circle report the same number of
  // components and lengths within the sampling error.
  const CurveFixture fx = kc::test::circle_3d();
  const CurveSolveResult ri = kc::solve_curve(fx.system.cast<kc::Interval>());
  const CurveSolveResult rm = kc::solve_curve(fx.system.cast<kc::MpfrInterval>());
  const CurveSolveResult rf = kc::solve_curve(fx.system.cast<double>());
  EXPECT_EQ(count_topology(ri, true).components, count_topology(rm, true).components);
  EXPECT_EQ(count_topology(ri, true).components, count_topology(rf, false).components);
  EXPECT_NEAR(ri.stats.certified_length, rm.stats.certified_length, 1e-3 * ri.stats.certified_length);
  EXPECT_NEAR(ri.stats.certified_length, rf.stats.length, 1e-3 * ri.stats.certified_length);
}

// ------------------------------------------------------------------------------------------
// Properties (explicit small case counts; the seed comes from RC_PARAMS)

TEST(CurveSolverProperty, RandomCirclesInRandomPlanes) {
  check_property("random circles", 16, [] {
    const std::vector<Rational> c{Rational(*rc::gen::inRange(-8, 9), 4), Rational(*rc::gen::inRange(-8, 9), 4),
                                  Rational(*rc::gen::inRange(-8, 9), 4)};
    const Rational R(*rc::gen::inRange(2, 9), 4);
    std::vector<Rational> nrm{Rational(*rc::gen::inRange(-3, 4)), Rational(*rc::gen::inRange(-3, 4)), Rational(*rc::gen::inRange(-3, 4))};
    if (nrm[0].is_zero() && nrm[1].is_zero() && nrm[2].is_zero()) nrm[0] = Rational(1);
    const Rational nmax = std::max({kc::abs(nrm[0]), kc::abs(nrm[1]), kc::abs(nrm[2])});
    // |delta| / |n| <= 3/4 R: the circle's radius is at least 0.66 R.
    const Rational delta = Rational(*rc::gen::inRange(-6, 7), 8) * R * nmax;
    kc::test::Box box;
    for (std::size_t i = 0; i < 3; ++i)
      box.push_back({c[i] - R - Rational(*rc::gen::inRange(1, 7), 8), c[i] + R + Rational(*rc::gen::inRange(1, 7), 8)});
    const CurveFixture fx = kc::test::sphere_plane_circle(c, R, nrm, delta, box, "random_circle");
    const CheckedRun run = run_and_check<kc::Interval>(fx);
    RC_LOG() << run.message(fx, "interval");
    RC_ASSERT(run.problems.empty());
  });
}

TEST(CurveSolverProperty, RandomTiltedEllipses) {
  check_property("random tilted ellipses", 16, [] {
    auto q = [](int lo, int hi, long den) { return Rational(*rc::gen::inRange(lo, hi + 1), den); };
    const CurveFixture fx = kc::test::tilted_ellipse(q(2, 8, 4), q(2, 8, 4), q(-4, 4, 4), q(-4, 4, 4), q(-4, 4, 4), q(-4, 4, 4),
                                                     q(-4, 4, 4), q(1, 6, 8), q(1, 6, 8));
    const CheckedRun run = run_and_check<kc::Interval>(fx);
    RC_LOG() << run.message(fx, "interval");
    RC_ASSERT(run.problems.empty());
  });
}

TEST(CurveSolverProperty, RandomEmbeddings) {
  // n = 4..6 only: an 8-unknown solve takes tens of seconds (EmbeddedCircleInEightUnknowns).
  check_property("random embeddings n = 4..6", 6, [] {
    const int n = *rc::gen::inRange(4, 7);
    const auto seed = static_cast<std::uint64_t>(*rc::gen::inRange(1, 100000));
    const Rational R(*rc::gen::inRange(3, 7), 4);
    const std::vector<Rational> nrm{Rational(*rc::gen::inRange(1, 4)), Rational(*rc::gen::inRange(-3, 4)), Rational(*rc::gen::inRange(-3, 4))};
    const Rational delta = Rational(*rc::gen::inRange(-4, 5), 8) * R;
    const CurveFixture base = kc::test::sphere_plane_circle({Rational(0), Rational(0), Rational(0)}, R, nrm, delta,
                                                            kc::test::cube(3, -R - Rational(1, 4), R + Rational(1, 3)), "circle");
    const CurveFixture fx = kc::test::embed(base, n, seed);
    const CheckedRun run = run_and_check<kc::Interval>(fx, embedded_options());
    RC_LOG() << "seed " << seed << ": " << run.message(fx, "interval");
    RC_ASSERT(run.problems.empty());
  });
}

// ------------------------------------------------------------------------------------------
// Bad input

TEST(CurveSolver, RejectsBadSystems) {
  using kc::test::cst;
  using kc::test::var;
  auto sys2 = kc::test::empty_system(kc::test::cube(2, Rational(0), Rational(1)));
  auto sys3 = kc::test::empty_system(kc::test::cube(3, Rational(0), Rational(1)));
  const auto x = var(sys2, 0), y = var(sys2, 1);
  // n equations in n unknowns
  auto square = sys2;
  square.equations = {x - y, x + y - cst(Rational(1))};
  EXPECT_THROW(kc::solve_curve(square.cast<kc::Interval>()), kc::DomainError);
  EXPECT_THROW(kc::solve_curve(square.cast<double>()), kc::DomainError);
  // n - 2 equations
  auto few = sys3;
  few.equations = {var(sys3, 0) - var(sys3, 1)};
  EXPECT_THROW(kc::solve_curve(few.cast<kc::Interval>()), kc::DomainError);
  // one unknown, no equation
  auto one = kc::test::empty_system(kc::test::cube(1, Rational(0), Rational(1)));
  EXPECT_THROW(kc::solve_curve(one.cast<kc::Interval>()), kc::DomainError);
  // identically zero equations: the zero constant, and x - x (zero coefficients on an axis)
  auto zero = sys3;
  zero.equations = {var(sys3, 0) - var(sys3, 1), cst(Rational(0))};
  EXPECT_THROW(kc::solve_curve(zero.cast<kc::Interval>()), kc::DomainError);
  EXPECT_THROW(kc::solve_curve(zero), kc::DomainError);
  auto cancel = sys2;
  cancel.equations = {x - x};
  EXPECT_THROW(kc::solve_curve(cancel.cast<kc::Interval>()), kc::DomainError);
  EXPECT_THROW(kc::solve_curve(cancel.cast<kc::MpfrInterval>()), kc::DomainError);
  // malformed: an equation on another domain than the system's
  auto mismatched = sys2;
  mismatched.equations = {kc::test::RPoly::variable(0, Rational(0), Rational(2)) - y};
  EXPECT_THROW(kc::solve_curve(mismatched.cast<kc::Interval>()), kc::DomainError);
}

// ------------------------------------------------------------------------------------------
// Side-conditions: the curve is cut where a condition changes sign; only the parts where every
// condition holds are kept, and the cuts are certified condition-boundary vertices.

namespace {

kc::PolySystem<Rational> circle_with_conditions(const std::vector<std::pair<std::vector<int>, int>>& half_planes) {
  // x^2 + y^2 = 1/4 on [-1, 1]^2; each condition is a * x + b * y > 0 (sign +1) or < 0 (sign -1)
  // with (a, b, sign) given as {{a, b}, sign}.
  auto sys = kc::test::empty_system({{Rational(-1), Rational(1)}, {Rational(-1), Rational(1)}});
  const auto x = kc::test::var(sys, 0), y = kc::test::var(sys, 1);
  sys.equations = {kc::test::sq(x) + kc::test::sq(y) - kc::test::cst(Rational(1, 4))};
  for (const auto& [ab, sign] : half_planes)
    sys.conditions.push_back({x.scale(Rational(ab[0])) + y.scale(Rational(ab[1])), sign});
  return sys;
}

double point_distance(const std::vector<double>& a, double x, double y) { return std::hypot(a[0] - x, a[1] - y); }

}  // namespace

TEST(CurveSolverConditions, UpperHalfOfACircleEndsAtCertifiedConditionBoundaries) {
  const auto sys = circle_with_conditions({{{0, 1}, +1}});  // y > 0
  const CurveSolveResult r = kc::solve_curve(sys.cast<kc::Interval>());
  SCOPED_TRACE(describe(r));
  ASSERT_EQ(r.status, CurveStatus::Complete);
  ASSERT_EQ(r.edges.size(), 1u);
  const auto& e = r.edges[0];
  EXPECT_FALSE(e.closed);
  EXPECT_TRUE(e.certified);
  ASSERT_EQ(r.vertices.size(), 2u);
  for (const auto& v : r.vertices) {
    EXPECT_EQ(v.kind, CurveVertexKind::ConditionBoundary);
    EXPECT_TRUE(v.certified);
    EXPECT_LT(std::min(point_distance(v.point, 0.5, 0), point_distance(v.point, -0.5, 0)), 1e-12);
  }
  for (const auto& s : e.samples) EXPECT_GE(s[1], -1e-12);
  EXPECT_NEAR(e.length, std::numbers::pi / 2, 2e-3);  // half of the circumference pi
}

TEST(CurveSolverConditions, TwoConditionsKeepAQuarterAndOneThatAlwaysHoldsChangesNothing) {
  // x > 0 and y < 0: the quarter in the fourth quadrant; 2x - y + 3 > 0 holds on the whole domain.
  const auto sys = circle_with_conditions({{{1, 0}, +1}, {{0, 1}, -1}});
  for (const auto& r : {kc::solve_curve(sys.cast<kc::Interval>()), kc::solve_curve(sys)}) {
    SCOPED_TRACE(describe(r));
    ASSERT_EQ(r.status, CurveStatus::Complete);
    ASSERT_EQ(r.edges.size(), 1u);
    EXPECT_TRUE(r.edges[0].certified);
    EXPECT_NEAR(r.edges[0].length, std::numbers::pi / 4, 2e-3);
    for (const auto& s : r.edges[0].samples) {
      EXPECT_GE(s[0], -1e-12);
      EXPECT_LE(s[1], 1e-12);
    }
    int cond = 0;
    for (const auto& v : r.vertices) cond += v.kind == CurveVertexKind::ConditionBoundary && v.certified;
    EXPECT_EQ(cond, 2);
  }
  auto all = circle_with_conditions({});
  const auto x = kc::test::var(all, 0), y = kc::test::var(all, 1);
  all.conditions.push_back({x.scale(Rational(2)) - y + kc::test::cst(Rational(3)), +1});
  const CurveSolveResult r = kc::solve_curve(all.cast<kc::Interval>());
  SCOPED_TRACE(describe(r));
  ASSERT_EQ(r.edges.size(), 1u);
  EXPECT_TRUE(r.edges[0].closed);
  EXPECT_NEAR(r.edges[0].length, std::numbers::pi, 2e-3);
}

TEST(CurveSolverConditions, ManyCrossingsInsideArcBoxesEachCutTheirArc) {
  // T_12(2 x) > 0 (Chebyshev): 12 vertical lines |x| < 1/2 that each cross the circle twice, so
  // 24 certified cuts and 12 arcs, most of the cuts found inside arc boxes (each registers a new
  // boundary point while the arc's two ends are still in use). Every sample must satisfy the
  // condition and follow on from the one before.
  constexpr int m = 12;
  auto sys = circle_with_conditions({});
  const auto x = kc::test::var(sys, 0);
  const auto two_x = x.scale(Rational(2));
  auto t0 = kc::test::cst(Rational(1)), t1 = two_x;
  for (int k = 1; k < m; ++k) {
    auto t2 = (two_x * t1).scale(Rational(2)) - t0;
    t0 = std::move(t1);
    t1 = std::move(t2);
  }
  sys.conditions.push_back({t1, +1});
  const kc::PolySystem<double> d = sys.cast<double>();
  CurveSolverOptions opt;
  const CurveSolveResult r = kc::solve_curve(sys.cast<kc::Interval>(), opt);
  SCOPED_TRACE(describe(r));
  ASSERT_EQ(r.status, CurveStatus::Complete);
  EXPECT_EQ(r.edges.size(), static_cast<std::size_t>(m));
  EXPECT_EQ(r.vertices.size(), static_cast<std::size_t>(2 * m));
  for (const auto& v : r.vertices) {
    EXPECT_EQ(v.kind, CurveVertexKind::ConditionBoundary);
    EXPECT_TRUE(v.certified) << v.reason;
  }
  for (const auto& e : r.edges) {
    EXPECT_TRUE(e.certified) << e.reason;
    ASSERT_GE(e.samples.size(), 2u);
    EXPECT_LT(point_distance(e.samples.front(), r.vertices[static_cast<std::size_t>(e.from)].point[0],
                             r.vertices[static_cast<std::size_t>(e.from)].point[1]),
              1e-12);
    EXPECT_LT(point_distance(e.samples.back(), r.vertices[static_cast<std::size_t>(e.to)].point[0],
                             r.vertices[static_cast<std::size_t>(e.to)].point[1]),
              1e-12);
    for (std::size_t i = 0; i < e.samples.size(); ++i) {
      const auto& p = e.samples[i];
      EXPECT_NEAR(std::hypot(p[0], p[1]), 0.5, 1e-12) << "sample " << i;
      EXPECT_GE(d.conditions[0].poly.evaluate(p), -1e-9) << "sample " << i;
      // Scaled by the domain width 2: at most a few sample spacings apart.
      if (i > 0) {
        EXPECT_LT(point_distance(p, e.samples[i - 1][0], e.samples[i - 1][1]), 3 * 2 * opt.sample_spacing) << "sample " << i;
      }
    }
  }
}

TEST(CurveSolverConditions, AConditionThatNeverHoldsOnTheCurveLeavesNothing) {
  // x > 3/4: never on the circle of radius 1/2.
  auto sys = circle_with_conditions({});
  const auto x = kc::test::var(sys, 0);
  sys.conditions.push_back({x - kc::test::cst(Rational(3, 4)), +1});
  const CurveSolveResult r = kc::solve_curve(sys.cast<kc::Interval>());
  SCOPED_TRACE(describe(r));
  EXPECT_EQ(r.status, CurveStatus::Complete);
  EXPECT_TRUE(r.edges.empty());
  EXPECT_TRUE(r.vertices.empty());
}
