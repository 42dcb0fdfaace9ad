#include "pair_signature.hpp"

#include <algorithm>
#include <utility>

#include "piece_polys.hpp"

namespace kc::detail {
namespace {

using IPoly = BernsteinPoly<Interval>;
using RBox = std::vector<std::pair<Rational, Rational>>;

/// [a] intersected with [-1, 1] (for a component of a unit vector).
Interval clamp_unit(const Interval& a) {
  if (!a.is_valid()) return a;
  return Interval(std::max(a.lower(), -1.0), std::min(a.upper(), 1.0));
}

/// The unit vector of (a, b) over the enclosures; invalid when (a, b) may vanish.
std::array<Interval, 2> unit(const Interval& a, const Interval& b) {
  if (!a.is_valid() || !b.is_valid()) return {Interval::invalid(), Interval::invalid()};
  const Interval g2 = square(a) + square(b);
  if (!g2.is_valid() || !(g2.lower() > 0)) return {Interval::invalid(), Interval::invalid()};
  const Interval n = sqrt(g2);
  return {clamp_unit(a / n), clamp_unit(b / n)};
}

/// Two enclosures that share no point.
bool apart(const Interval& a, const Interval& b) {
  return a.is_valid() && b.is_valid() && (a.upper() < b.lower() || b.upper() < a.lower());
}

Interval dot(const std::array<Interval, 2>& a, const std::array<Interval, 2>& b) { return a[0] * b[0] + a[1] * b[1]; }
Interval cross(const std::array<Interval, 2>& a, const std::array<Interval, 2>& b) { return a[0] * b[1] - a[1] * b[0]; }

constexpr int kMaxCurveDepth = 30;
constexpr std::size_t kMaxCurveNodes = 32'768;

/// A part [lo, hi] of a curve span (an obstacle's, or a parametric robot's): its polynomials
/// there, the enclosures of its points and of its unit tangent, children made on demand.
struct CurveNode {
  IPoly x, y, w, dx, dy;
  Rational lo, hi;
  std::array<Interval, 2> p, tangent;
  double size = 0;
  int depth = 0;
  bool split = false;  ///< children made (the polynomials are then dropped: only they needed them)
  int child[2] = {-1, -1};
};

/// Fills p, tangent and size from the polynomials; false when the point enclosure fails (a
/// weight not proved positive, or an unexpected layout).
bool fill(CurveNode& n) {
  const auto& X = n.x.coefficients();
  const auto& Y = n.y.coefficients();
  const auto& W = n.w.coefficients();
  if (X.size() != Y.size() || (W.size() != 1 && W.size() != X.size()) || X.empty()) return false;
  Interval hx, hy;
  for (std::size_t i = 0; i < X.size(); ++i) {
    const Interval& wi = W.size() == 1 ? W[0] : W[i];
    if (!wi.is_valid() || !(wi.lower() > 0)) return false;
    const Interval xi = X[i] / wi, yi = Y[i] / wi;
    if (!xi.is_valid() || !yi.is_valid()) return false;
    hx = i == 0 ? xi : hull(hx, xi);
    hy = i == 0 ? yi : hull(hy, yi);
  }
  n.p = {hx, hy};
  n.tangent = unit(coefficient_hull(n.dx), coefficient_hull(n.dy));
  n.size = std::max(hx.upper() - hx.lower(), hy.upper() - hy.lower());
  return true;
}

/// The nodes of one span of a curve piece (root first), grown on demand: an obstacle span, or a
/// parametric robot's (in the robot's frame; its tangent is then the robot's counter-clockwise one).
class CurveCover {
 public:
  CurveCover(const RationalBezierPiece& piece, const std::array<Rational, 2>& span) {
    const PiecePolys pp = piece_polys(piece, 0);
    CurveNode root;
    root.lo = span[0];
    root.hi = span[1];
    auto on_span = [&](const RPoly& q) { return q.restrict_to(0, span[0], span[1]).cast<Interval>(); };
    root.x = on_span(pp.x);
    root.y = on_span(pp.y);
    root.w = on_span(pp.w);
    root.dx = on_span(pp.dx);
    root.dy = on_span(pp.dy);
    ok_ = fill(root);
    nodes_.push_back(std::move(root));
  }
  bool ok() const { return ok_; }
  const CurveNode& operator[](int i) const { return nodes_[static_cast<std::size_t>(i)]; }
  /// At most 30 halvings, and at most kMaxCurveNodes nodes (about 1 kB each) per cover.
  bool can_split(int i) const {
    const CurveNode& n = nodes_[static_cast<std::size_t>(i)];
    return n.depth < kMaxCurveDepth && (n.split || nodes_.size() + 2 <= kMaxCurveNodes);
  }
  /// The two halves of node i (made on first call); -2 entries when an enclosure failed.
  std::array<int, 2> split(int i) {
    if (!nodes_[static_cast<std::size_t>(i)].split) {
      const CurveNode& n = nodes_[static_cast<std::size_t>(i)];
      const Rational mid = (n.lo + n.hi) / Rational(2);
      CurveNode a, b;
      a.lo = n.lo, a.hi = mid, b.lo = mid, b.hi = n.hi;
      a.depth = b.depth = n.depth + 1;
      auto cut = [&](const IPoly& q, IPoly& l, IPoly& r) {
        if (q.depends_on(0)) {
          auto pr = q.subdivide(0, mid);
          l = std::move(pr.first);
          r = std::move(pr.second);
        } else {
          l = q;
          r = q;
        }
      };
      cut(n.x, a.x, b.x);
      cut(n.y, a.y, b.y);
      cut(n.w, a.w, b.w);
      cut(n.dx, a.dx, b.dx);
      cut(n.dy, a.dy, b.dy);
      const bool oka = fill(a), okb = fill(b);
      const int ia = static_cast<int>(nodes_.size());
      nodes_.push_back(std::move(a));
      nodes_.push_back(std::move(b));
      CurveNode& parent = nodes_[static_cast<std::size_t>(i)];
      parent.child[0] = oka ? ia : -2;
      parent.child[1] = okb ? ia + 1 : -2;
      parent.split = true;
      parent.x = parent.y = parent.w = parent.dx = parent.dy = IPoly();
    }
    const CurveNode& n = nodes_[static_cast<std::size_t>(i)];
    return {n.child[0], n.child[1]};
  }

 private:
  std::vector<CurveNode> nodes_;
  bool ok_ = false;
};

/// The robot boundary cover as a cover of the engine below.
class BoundaryView {
 public:
  explicit BoundaryView(const RobotBoundaryCover& c) : c_(c) {}
  const RobotBoundaryCover::Node& operator[](int i) const { return c_.nodes()[static_cast<std::size_t>(i)]; }
  bool can_split(int i) const { return !(*this)[i].finest; }
  /// Children that may hold boundary points (-1: none there).
  std::array<int, 2> split(int i) const { return {(*this)[i].child[0], (*this)[i].child[1]}; }

 private:
  const RobotBoundaryCover& c_;
};

/// Closes a quadruple when one rigid invariant's two enclosures are disjoint (file comment of
/// the header). J, K: the robot's nodes of contacts 1, 2; A, B: the obstacles'.
template <class RJ, class RK>
bool separated(const RJ& J, const RK& K, const CurveNode& A, const CurveNode& B) {
  const std::array<Interval, 2> c{K.p[0] - J.p[0], K.p[1] - J.p[1]};
  const std::array<Interval, 2> e{B.p[0] - A.p[0], B.p[1] - A.p[1]};
  if (apart(square(c[0]) + square(c[1]), square(e[0]) + square(e[1]))) return true;
  const bool t1 = J.tangent[0].is_valid() && A.tangent[0].is_valid();
  const bool t2 = K.tangent[0].is_valid() && B.tangent[0].is_valid();
  if (t1 && (apart(dot(c, J.tangent), -dot(e, A.tangent)) || apart(cross(J.tangent, c), -cross(A.tangent, e))))
    return true;
  if (t2 && (apart(dot(c, K.tangent), -dot(e, B.tangent)) || apart(cross(K.tangent, c), -cross(B.tangent, e))))
    return true;
  if (t1 && t2 &&
      (apart(dot(J.tangent, K.tangent), dot(A.tangent, B.tangent)) ||
       apart(cross(J.tangent, K.tangent), cross(A.tangent, B.tangent))))
    return true;
  return false;
}

/// The quadruple search over covers cj, ck (the robot's, contacts 1 and 2) and o1, o2 (the
/// obstacles'); `on_arc(J, K)` closes a quadruple by a robot arc.
template <class CJ, class CK, class OnArc>
bool search(CJ& cj, CK& ck, CurveCover& o1, CurveCover& o2, OnArc&& on_arc, std::size_t max_quadruples,
            PairSignatureStats& st) {
  struct Quad {
    int j, k, a, b;
  };
  std::vector<Quad> stack{{0, 0, 0, 0}};
  const Interval::UpwardRounding upward;
  while (!stack.empty()) {
    const Quad q = stack.back();
    stack.pop_back();
    if (++st.quadruples > max_quadruples) return false;
    const auto& J = cj[q.j];
    const auto& K = ck[q.k];
    if (separated(J, K, o1[q.a], o2[q.b])) continue;
    if (on_arc(J, K)) {
      st.by_arcs = true;
      continue;
    }
    // Split the largest member that can be split.
    int which = -1;
    double best = -1;
    auto consider = [&](int m, double size, bool can) {
      if (can && size > best) {
        best = size;
        which = m;
      }
    };
    consider(0, J.size, cj.can_split(q.j));
    consider(1, K.size, ck.can_split(q.k));
    consider(2, o1[q.a].size, o1.can_split(q.a));
    consider(3, o2[q.b].size, o2.can_split(q.b));
    if (which < 0) return false;  // open at the finest boxes
    const std::array<int, 2> ch = which == 0 ? cj.split(q.j) : which == 1 ? ck.split(q.k) : which == 2 ? o1.split(q.a) : o2.split(q.b);
    for (int c : ch) {
      if (c == -2) return false;  // an enclosure failed
      if (c < 0) continue;        // no boundary point in that half
      stack.push_back(which == 0   ? Quad{c, q.k, q.a, q.b}
                      : which == 1 ? Quad{q.j, c, q.a, q.b}
                      : which == 2 ? Quad{q.j, q.k, c, q.b}
                                   : Quad{q.j, q.k, q.a, c});
    }
  }
  return true;
}

}  // namespace

RobotBoundaryCover::RobotBoundaryCover(const ImplicitRobotSlice& r, double finest) {
  std::vector<MonomialTerm<Rational>> terms;
  for (const auto& t : r.terms)
    if (!t.c.is_zero()) terms.push_back({{t.i, t.j}, t.c});
  if (terms.empty()) return;
  const RBox box{{r.box[0], r.box[2]}, {r.box[1], r.box[3]}};
  const RPoly f = RPoly::from_monomials({0, 1}, box, terms);
  const double longest = std::max((r.box[2] - r.box[0]).to_double(), (r.box[3] - r.box[1]).to_double());
  const double stop = finest * longest;
  struct Work {
    std::array<IPoly, 3> p;  // F, F_X, F_Y
    RBox box;
    int parent, side, depth;
  };
  std::vector<Work> stack;
  stack.push_back({{f.cast<Interval>(), f.derivative(0).cast<Interval>(), f.derivative(1).cast<Interval>()}, box, -1, 0, 0});
  while (!stack.empty()) {
    Work w = std::move(stack.back());
    stack.pop_back();
    const Interval rf = coefficient_hull(w.p[0]);
    if (rf.is_valid() && (rf.lower() > 0 || rf.upper() < 0)) continue;  // no boundary point here
    Node n;
    n.p = {hull(Interval(w.box[0].first), Interval(w.box[0].second)), hull(Interval(w.box[1].first), Interval(w.box[1].second))};
    n.tangent = unit(-coefficient_hull(w.p[2]), coefficient_hull(w.p[1]));
    const double wx = (w.box[0].second - w.box[0].first).to_double(), wy = (w.box[1].second - w.box[1].first).to_double();
    n.size = std::max(wx, wy);
    n.finest = n.size <= stop || w.depth >= 40;
    const int id = static_cast<int>(nodes_.size());
    if (w.parent >= 0) nodes_[static_cast<std::size_t>(w.parent)].child[w.side] = id;
    nodes_.push_back(n);
    if (n.finest) continue;
    const std::size_t var = wx >= wy ? 0 : 1;
    const Rational mid = (w.box[var].first + w.box[var].second) / Rational(2);
    Work a{{}, w.box, id, 0, w.depth + 1}, b{{}, w.box, id, 1, w.depth + 1};
    a.box[var].second = mid;
    b.box[var].first = mid;
    for (std::size_t k = 0; k < 3; ++k) {
      if (w.p[k].depends_on(static_cast<int>(var))) {
        auto pr = w.p[k].subdivide(static_cast<int>(var), mid);
        a.p[k] = std::move(pr.first);
        b.p[k] = std::move(pr.second);
      } else {
        a.p[k] = w.p[k];
        b.p[k] = w.p[k];
      }
    }
    stack.push_back(std::move(b));
    stack.push_back(std::move(a));
  }
}

bool pair_signatures_exclude(const RobotBoundaryCover& robot, const RationalBezierPiece& piece1,
                             const std::array<Rational, 2>& span1, const RationalBezierPiece& piece2,
                             const std::array<Rational, 2>& span2, const std::vector<RobotArc>& arcs,
                             std::size_t max_quadruples, PairSignatureStats* stats) {
  PairSignatureStats local;
  PairSignatureStats& st = stats ? *stats : local;
  if (robot.nodes().empty()) return true;  // F != 0 on the whole robot box: no robot point at all
  CurveCover o1(piece1, span1), o2(piece2, span2);
  if (!o1.ok() || !o2.ok()) return false;
  // The arcs' rectangles, shrunk to doubles inside them (a box inside these is inside the arc's).
  std::vector<std::array<double, 4>> rects;
  for (const RobotArc& a : arcs)
    rects.push_back({Interval(a.rect[0]).upper(), Interval(a.rect[1]).upper(), Interval(a.rect[2]).lower(),
                     Interval(a.rect[3]).lower()});
  auto inside = [](const RobotBoundaryCover::Node& n, const std::array<double, 4>& r) {
    return n.p[0].lower() >= r[0] && n.p[1].lower() >= r[1] && n.p[0].upper() <= r[2] && n.p[1].upper() <= r[3];
  };
  auto on_arc = [&](const RobotBoundaryCover::Node& J, const RobotBoundaryCover::Node& K) {
    for (const auto& r : rects)
      if (inside(J, r) && inside(K, r)) return true;
    return false;
  };
  BoundaryView view(robot);
  return search(view, view, o1, o2, on_arc, max_quadruples, st);
}

bool pair_signatures_exclude(const RationalBezierPiece& robot1, const std::array<Rational, 2>& uspan1,
                             const RationalBezierPiece& robot2, const std::array<Rational, 2>& uspan2,
                             const RationalBezierPiece& piece1, const std::array<Rational, 2>& span1,
                             const RationalBezierPiece& piece2, const std::array<Rational, 2>& span2,
                             std::size_t max_quadruples, PairSignatureStats* stats) {
  PairSignatureStats local;
  PairSignatureStats& st = stats ? *stats : local;
  CurveCover r1(robot1, uspan1), r2(robot2, uspan2), o1(piece1, span1), o2(piece2, span2);
  if (!r1.ok() || !r2.ok() || !o1.ok() || !o2.ok()) return false;
  return search(r1, r2, o1, o2, [](const CurveNode&, const CurveNode&) { return false; }, max_quadruples, st);
}

}  // namespace kc::detail
