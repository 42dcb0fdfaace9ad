// The band system in blown-up coordinates (band_system.hpp; proofs/rigid_two_contact.md 2b).
#include "kcontact/contact/band_system.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <utility>

#include "kcontact/bezier/rotation.hpp"
#include "kcontact/kernel/error.hpp"
#include "implicit_polys.hpp"
#include "piece_polys.hpp"

namespace kc {
namespace {

using detail::PiecePolys;
using detail::RPoly;
using Dom = std::pair<Rational, Rational>;
using Vec = std::array<RPoly, 2>;

/// Temporary unknowns: the secondary curve's step e before e = ratio * step is substituted, and
/// the product m = tau * e of a straddling curve before it is substituted.
constexpr int kTmpStep = 5;
constexpr int kTmpM = 6;

/// p with the unknown x replaced by the product y * z (exact, in the monomial basis); y and z
/// may already be unknowns of p.
RPoly substitute_product(const RPoly& p, int x, int y, int z, const std::vector<Dom>& box) {
  if (!p.depends_on(x)) return p;
  std::vector<int> vars;
  for (const auto& a : p.axes())
    if (a.var != x) vars.push_back(a.var);
  for (const int v : {y, z})
    if (std::find(vars.begin(), vars.end(), v) == vars.end()) vars.push_back(v);
  auto index = [&](int v) { return static_cast<std::size_t>(std::find(vars.begin(), vars.end(), v) - vars.begin()); };
  std::map<std::vector<int>, Rational> merged;
  for (auto& t : p.to_monomials()) {
    if (t.coefficient.is_zero()) continue;
    std::vector<int> e(vars.size(), 0);
    for (std::size_t i = 0; i < t.exponents.size(); ++i) {
      const int var = p.axes()[i].var;
      if (var == x) {
        e[index(y)] += t.exponents[i];
        e[index(z)] += t.exponents[i];
      } else {
        e[index(var)] += t.exponents[i];
      }
    }
    auto [it, fresh] = merged.try_emplace(std::move(e), t.coefficient);
    if (!fresh) it->second = it->second + t.coefficient;
  }
  std::vector<MonomialTerm<Rational>> terms;
  for (auto& [e, c] : merged) {
    if (c.is_zero()) continue;
    MonomialTerm<Rational> m;
    m.exponents = e;
    m.coefficient = c;
    terms.push_back(std::move(m));
  }
  if (terms.empty()) return RPoly::constant(Rational(0));
  std::vector<Dom> domains;
  for (const int v : vars) domains.push_back(box[static_cast<std::size_t>(v)]);
  return RPoly::from_monomials(vars, domains, terms).without_constant_axes();
}

/// Where one curve's two contacts sit: on one piece (p1 = t, p2 = t + e, t the unknown tv), or
/// straddling the knot between adjacent pieces (p1 = k1 - tau e, p2 = k2 + (1 - tau) e, tau the
/// unknown tv; k1 and k2 the knot in each piece's parameter, different across a seam).
struct Placement {
  const RationalBezierPiece* first = nullptr;
  const RationalBezierPiece* second = nullptr;
  bool straddle = false;
  bool forward = true;  ///< straddle: the first piece precedes the second, so e > 0
  Rational k1, k2;
  std::string what;     ///< for messages: "robot knot 2"
};

/// The placement of pieces i (first contact) and j (second) of a curve with n pieces.
Placement place(const RationalBezierPiece& a, const RationalBezierPiece& b, int i, int j, int n, bool wraps,
                bool must_forward, const std::string& curve, const std::string& name) {
  Placement p;
  p.first = &a;
  p.second = &b;
  if (i == j) return p;
  const bool next = j == i + 1 || (wraps && i == n - 1 && j == 0);
  const bool prev = j == i - 1 || (wraps && i == 0 && j == n - 1);
  if (next && prev && !must_forward)
    throw DomainError(name + ": " + curve + " pieces " + std::to_string(i) + " and " + std::to_string(j) +
                      " share two knots (a wrapping curve of two pieces): which one the contacts straddle is ambiguous");
  if (!next && !prev)
    throw DomainError(name + ": " + curve + " pieces " + std::to_string(i) + " and " + std::to_string(j) + " are not adjacent");
  if (must_forward && !next)
    throw DomainError(name + ": " + curve + " piece " + std::to_string(j) + " does not follow piece " + std::to_string(i) +
                      " (the second contact's parameter is the larger)");
  p.straddle = true;
  p.forward = next;
  p.k1 = next ? a.u1 : a.u0;
  p.k2 = next ? b.u0 : b.u1;
  p.what = curve + " knot " + format_rational(p.k1);
  return p;
}

/// The polynomials of pieces a and b, in the same homogeneous scale: normalised (W = 1) when
/// both are polynomial, else both homogeneous (a polynomial piece then has a constant W), so
/// that their shared end point is the same homogeneous point.
std::pair<PiecePolys, PiecePolys> pair_polys(const RationalBezierPiece& a, const RationalBezierPiece& b, int var) {
  if (&a == &b || (a.is_polynomial() && b.is_polynomial())) return {detail::piece_polys(a, var), detail::piece_polys(b, var)};
  return {detail::piece_polys(a, var, /*homogeneous=*/true), detail::piece_polys(b, var, /*homogeneous=*/true)};
}

/// The divided differences of one curve between its two contacts (index 1 at p1, 2 at p2;
/// step e = unknown ev), all exact polynomials:
///   Q  = (X2 W1 - X1 W2) / e       so (C2 - C1) / e = Q / (W1 W2),
///   Q2 = (Q W1 - N1 W2) / e        so (chord / e - C'1) / e = Q2 / (W1^2 W2),
///   Q3 = (Q W2 - N2 W1) / e        so (chord / e - C'2) / e = Q3 / (W1 W2^2),
/// with N = X' W - X W' (C' = N / W^2). Each numerator vanishes at e = 0: on one piece always;
/// straddling a knot where the curve is C^1 (proofs 2b), else DomainError.
struct Divided {
  RPoly w1, w2;
  Vec n1, n2, q, q2, q3;
};

Divided divided(const Placement& pl, int tv, int ev, const std::vector<Dom>& box, const std::string& name) {
  const auto [pa, pb] = pair_polys(*pl.first, *pl.second, tv);
  const Dom& tdom = box[static_cast<std::size_t>(tv)];
  const Dom& edom = box[static_cast<std::size_t>(ev)];
  std::vector<Dom> ext = box;
  // m = tau * e ranges over e's box and 0.
  ext[kTmpM] = {std::min(Rational(0), edom.first), std::max(Rational(0), edom.second)};
  auto at1 = [&](const RPoly& f) {
    if (f.axes().empty() || !pl.straddle) return f;
    return substitute_product(f.compose_affine({kTmpM}, {ext[kTmpM]}, {{Rational(-1)}}, {pl.k1}), kTmpM, tv, ev, ext);
  };
  auto at2 = [&](const RPoly& f) {
    if (f.axes().empty()) return f;
    if (!pl.straddle) return f.compose_affine({tv, ev}, {tdom, edom}, {{Rational(1), Rational(1)}}, {Rational(0)});
    return substitute_product(f.compose_affine({kTmpM, ev}, {ext[kTmpM], edom}, {{Rational(-1), Rational(1)}}, {pl.k2}), kTmpM,
                              tv, ev, ext);
  };
  auto div = [&](const RPoly& f, const char* which) {
    try {
      return f.divide_by_variable(ev).without_constant_axes();
    } catch (const DomainError&) {
      if (!pl.straddle) throw;
      throw DomainError(name + ": the contacts straddle " + pl.what + ", where the curve is not C^1 in its parametrisation (" +
                        which + " is not divisible by the step)");
    }
  };
  Divided d;
  d.w1 = at1(pa.w);
  d.w2 = at2(pb.w);
  const Vec x1{at1(pa.x), at1(pa.y)}, x2{at2(pb.x), at2(pb.y)};
  d.n1 = {at1(pa.dx), at1(pa.dy)};
  d.n2 = {at2(pb.dx), at2(pb.dy)};
  for (int i = 0; i < 2; ++i) {
    d.q[i] = div(x2[i] * d.w1 - x1[i] * d.w2, "the chord");
    d.q2[i] = div(d.q[i] * d.w1 - d.n1[i] * d.w2, "the first tangent's difference");
    d.q3[i] = div(d.q[i] * d.w2 - d.n2[i] * d.w1, "the second tangent's difference");
  }
  return d;
}

RPoly cross(const Vec& a, const Vec& b) { return a[0] * b[1] - a[1] * b[0]; }
RPoly dot(const Vec& a, const Vec& b) { return a[0] * b[0] + a[1] * b[1]; }
Vec times(const Vec& a, const RPoly& f) { return {a[0] * f, a[1] * f}; }

std::string tuple_name(const BandTuple& t) {
  std::string r = "band system (robot piece " + std::to_string(t.robot_piece);
  if (t.robot_piece_2 >= 0) r += "/" + std::to_string(t.robot_piece_2);
  r += ", obstacle " + std::to_string(t.obstacle.curve) + " piece " + std::to_string(t.obstacle.piece);
  if (t.obstacle_piece_2 >= 0) r += "/" + std::to_string(t.obstacle_piece_2);
  return r + ")";
}

/// The robot's and the obstacle's placements of the tuple (checked).
std::pair<Placement, Placement> placements(const RigidTwoContactBuilder& builder, const BandTuple& t, const std::string& name) {
  const int r2 = t.robot_piece_2 < 0 ? t.robot_piece : t.robot_piece_2;
  const ObstaclePieceRef o2{t.obstacle.curve, t.obstacle_piece_2 < 0 ? t.obstacle.piece : t.obstacle_piece_2};
  Placement r = place(builder.robot_piece(t.robot_piece), builder.robot_piece(r2), t.robot_piece, r2,
                      builder.robot_piece_count(), true, /*must_forward=*/true, "robot", name);
  Placement o = place(builder.obstacle_piece(t.obstacle), builder.obstacle_piece(o2), t.obstacle.piece, o2.piece,
                      builder.obstacle_piece_count(t.obstacle.curve), builder.obstacle_wraps(t.obstacle.curve),
                      /*must_forward=*/false, "obstacle", name);
  return {std::move(r), std::move(o)};
}

}  // namespace

PolySystem<Rational> build_band_system(const RigidTwoContactBuilder& builder, const BandTuple& t, BandFourth* fourth) {
  const std::string name = tuple_name(t);
  if (t.chart != 0 && t.chart != 1) throw DomainError(name + ": the chart must be 0 or 1");
  if (t.blow_up != 0 && t.blow_up != 1) throw DomainError(name + ": blow_up must be 0 or 1");
  if (!(t.width > Rational(0)) || !(t.ratio > Rational(0)))
    throw DomainError(name + ": the band width and the ratio bound must be > 0");
  const auto [RP, OP] = placements(builder, t, name);
  const bool along_robot = t.blow_up == 0;

  PolySystem<Rational> sys;
  sys.names = {RP.straddle ? "tau" : "u1", OP.straddle ? "sigma" : "v1", along_robot ? "a" : "b", along_robot ? "lambda" : "mu",
               "s"};
  const Dom unit{Rational(0), Rational(1)};
  // The obstacle's step: both signs on one piece, one sign straddling a knot.
  const Rational vw = (OP.first->u1 - OP.first->u0) + (OP.straddle ? OP.second->u1 - OP.second->u0 : Rational(0));
  auto signed_dom = [&](const Placement& pl, const Rational& m) {
    if (!pl.straddle) return Dom{-m, m};
    return pl.forward ? Dom{Rational(0), m} : Dom{-m, Rational(0)};
  };
  sys.box = {RP.straddle ? unit : Dom{RP.first->u0, RP.first->u1},
             OP.straddle ? unit : Dom{OP.first->u0, OP.first->u1},
             along_robot ? Dom{Rational(0), t.width} : signed_dom(OP, vw),
             along_robot ? signed_dom(OP, t.ratio) : Dom{-(Rational(1) / t.ratio), Rational(1) / t.ratio},
             {Rational(-1), Rational(1)}};
  std::vector<Dom> box = sys.box;
  box.push_back({Rational(-1), Rational(1)});  // kTmpStep (substituted away)
  box.push_back({Rational(-1), Rational(1)});  // kTmpM (substituted away)

  // The primary curve is divided along the step unknown, the secondary along a temporary step
  // e that becomes ratio * step.
  Divided S = divided(RP, kBandU1, along_robot ? kBandStep : kTmpStep, box, name);
  Divided D = divided(OP, kBandV1, along_robot ? kTmpStep : kBandStep, box, name);
  Divided& secondary = along_robot ? D : S;
  auto sub = [&](RPoly& f) { f = substitute_product(f, kTmpStep, kBandRatio, kBandStep, box); };
  sub(secondary.w1);
  sub(secondary.w2);
  for (Vec* v : {&secondary.n1, &secondary.n2, &secondary.q, &secondary.q2, &secondary.q3})
    for (RPoly& f : *v) sub(f);

  const auto rot = rotation_polys<Rational>(t.chart, kBandS);
  const RPoly &c = rot[0], &sn = rot[1], &w = rot[2];
  auto R = [&](const Vec& v) { return Vec{c * v[0] - sn * v[1], sn * v[0] + c * v[1]}; };
  const RPoly k = RPoly::variable(kBandRatio, box[kBandRatio].first, box[kBandRatio].second);
  const RPoly step = RPoly::variable(kBandStep, box[kBandStep].first, box[kBandStep].second);
  const RPoly k2 = k * k;
  const RPoly &W1 = S.w1, &W2 = S.w2, &V1 = D.w1, &V2 = D.w2;

  // Blow-up 0 (robot primary, lambda = k): the chord times w W1 W2 V1 V2, H1 times
  // M1 = w W1^2 W2 V1^4 V2 and H2 times M2 = w W1 W2^2 V1 V2^4 (the least multipliers that clear
  // their denominators; equal at a = 0, so that M1 H1 + M2 H2 vanishes there):
  //   chord   R~ Q_S V1 V2 - lambda w W1 W2 Q_D
  //   M1 H1 = cross(R~ Q2_S, N_D1) V1^2 V2 - lambda^2 cross(Q2_D, N_D1) w W1^2 W2
  //   M2 H2 = cross(R~ Q3_S, N_D2) V1 V2^2 - lambda^2 cross(Q3_D, N_D2) w W1 W2^2
  // Blow-up 1 (obstacle primary, mu = k): the chord times w W1 W2 V1 V2,
  // M1 = w V1^2 V2 W1^4 W2, M2 = w V1 V2^2 W1 W2^4:
  //   chord   Q_D w W1 W2 - mu R~ Q_S V1 V2
  //   M1 H1 = cross(Q2_D, R~ N_S1) W1^2 W2 - mu^2 cross(Q2_S, N_S1) w V1^2 V2
  //   M2 H2 = cross(Q3_D, R~ N_S2) W1 W2^2 - mu^2 cross(Q3_S, N_S2) w V1 V2^2
  // (Straddling a knot, index 1 is the first contact's piece and 2 the second's; their shared
  // end point makes W1 = W2 and V1 = V2 at step 0 all the same.)
  Vec chord;
  RPoly h1, h2;
  if (along_robot) {
    const Vec a = times(R(S.q), V1 * V2), b = times(D.q, k * w * W1 * W2);
    chord = {a[0] - b[0], a[1] - b[1]};
    h1 = cross(R(S.q2), D.n1) * V1 * V1 * V2 - k2 * cross(D.q2, D.n1) * w * W1 * W1 * W2;
    h2 = cross(R(S.q3), D.n2) * V1 * V2 * V2 - k2 * cross(D.q3, D.n2) * w * W1 * W2 * W2;
  } else {
    const Vec a = times(D.q, w * W1 * W2), b = times(R(S.q), k * V1 * V2);
    chord = {a[0] - b[0], a[1] - b[1]};
    h1 = cross(D.q2, R(S.n1)) * W1 * W1 * W2 - k2 * cross(S.q2, S.n1) * w * V1 * V1 * V2;
    h2 = cross(D.q3, R(S.n2)) * W1 * W2 * W2 - k2 * cross(S.q3, S.n2) * w * V1 * V2 * V2;
  }
  RPoly sum = (h1 + h2).without_constant_axes();
  if (sum.sign() == Sign3::Zero)
    throw DomainError(name + ": M1 H1 + M2 H2 vanishes identically (congruent arcs: the band holds a 2-dimensional family)");
  // M1 H1 + M2 H2 vanishes at step 0 identically (Q3 = -Q2 and M1 = M2 there) where the curves
  // are C^2: divisible by the step. Straddling a knot where a curve is only C^1 it is not, and
  // M2 H2 is the fourth equation instead (band_system.hpp, BandFourth).
  RPoly kk;
  BandFourth form = BandFourth::K;
  try {
    kk = sum.divide_by_variable(kBandStep);
  } catch (const DomainError& e) {
    if (!RP.straddle && !OP.straddle)
      throw DomainError(name + ": internal error: M1 H1 + M2 H2 is not divisible by the step (" + e.what() + ")");
    kk = h2;
    form = BandFourth::SecondTangency;
  }
  if (fourth) *fourth = form;
  for (RPoly* f : {&chord[0], &chord[1], &h1, &kk}) {
    *f = detail::trim_degrees(f->without_constant_axes());
    if (f->sign() == Sign3::Zero) throw DomainError(name + ": an equation vanishes identically (a degenerate piece)");
  }
  sys.equations = {chord[0], chord[1], h1, kk};

  // Side-conditions: both contacts inside their pieces where the box does not already say so,
  // the band (blow-up 1), the first contact's tangents anti-parallel.
  const RPoly x1 = RPoly::variable(kBandU1, box[kBandU1].first, box[kBandU1].second);
  const RPoly y1 = RPoly::variable(kBandV1, box[kBandV1].first, box[kBandV1].second);
  const RPoly a = along_robot ? step : k * step;  // the robot's step
  const RPoly b = along_robot ? k * step : step;  // the obstacle's step
  auto cst = [](const Rational& x) { return RPoly::constant(x); };
  auto add = [&](const RPoly& f) { sys.conditions.push_back({detail::trim_degrees(f.without_constant_axes()), 1}); };
  // One curve: p1 = t, p2 = t + e on one piece (e >= 0 known: only p2's upper bound), or
  // p1 = k1 - tau e, p2 = k2 + (1 - tau) e straddling (the bounds at the knot hold by the sign of e).
  auto inside = [&](const Placement& pl, const RPoly& t1, const RPoly& e, bool e_positive) {
    const RationalBezierPiece &A = *pl.first, &B = *pl.second;
    if (!pl.straddle) {
      add(cst(A.u1) - t1 - e);
      if (!e_positive) add(t1 + e - cst(A.u0));
    } else if (pl.forward) {
      add(cst(pl.k1 - A.u0) - t1 * e);
      add(cst(B.u1 - pl.k2) - e + t1 * e);
    } else {
      add(cst(A.u1 - pl.k1) + t1 * e);
      add(cst(pl.k2 - B.u0) + e - t1 * e);
    }
  };
  inside(RP, x1, a, /*e_positive=*/true);
  inside(OP, y1, b, /*e_positive=*/false);
  if (!along_robot) {
    add(a);
    add(cst(t.width) - a);
  }
  sys.conditions.push_back({detail::trim_degrees(dot(R(S.n1), D.n1).without_constant_axes()), -1});
  check_system(sys);
  return sys;
}

PolySystem<Rational> build_implicit_band_system(const ImplicitContactBuilder& builder, const ImplicitBandTuple& t,
                                                BandFourth* fourth) {
  std::string name = "implicit band system (obstacle " + std::to_string(t.obstacle.curve) + " piece " +
                     std::to_string(t.obstacle.piece);
  if (t.obstacle_piece_2 >= 0) name += "/" + std::to_string(t.obstacle_piece_2);
  name += ")";
  if (t.chart != 0 && t.chart != 1) throw DomainError(name + ": the chart must be 0 or 1");
  if (!(t.width > Rational(0))) throw DomainError(name + ": the band width must be > 0");
  const ImplicitRobotSlice& robot = builder.robot();
  const int d = robot.degree();
  if (d < 2) throw DomainError(name + ": the robot's polynomial has degree < 2");
  const ObstaclePieceRef o2{t.obstacle.curve, t.obstacle_piece_2 < 0 ? t.obstacle.piece : t.obstacle_piece_2};
  const Placement OP = place(builder.obstacle_piece(t.obstacle), builder.obstacle_piece(o2), t.obstacle.piece, o2.piece,
                             builder.obstacle_piece_count(t.obstacle.curve), builder.obstacle_wraps(t.obstacle.curve),
                             /*must_forward=*/true, "obstacle", name);
  const auto& rb = robot.box;

  PolySystem<Rational> sys;
  sys.names = {OP.straddle ? "sigma" : "v1", "X1", "Y1", "e", "s"};
  sys.box = {OP.straddle ? Dom{Rational(0), Rational(1)} : Dom{OP.first->u0, OP.first->u1},
             {rb[0], rb[2]},
             {rb[1], rb[3]},
             {Rational(0), t.width},
             {Rational(-1), Rational(1)}};
  std::vector<Dom> box = sys.box;
  box.push_back({Rational(-1), Rational(1)});  // (unused)
  box.push_back({Rational(-1), Rational(1)});  // kTmpM (substituted away)
  const Divided D = divided(OP, kIBandV1, kIBandStep, box, name);

  const auto rot = rotation_polys<Rational>(t.chart, kIBandS);
  const RPoly &c = rot[0], &sn = rot[1], &w = rot[2];
  auto Rt = [&](const Vec& v) { return Vec{c * v[0] + sn * v[1], c * v[1] - sn * v[0]}; };  // R~^T
  const RPoly X1 = RPoly::variable(kIBandX1, rb[0], rb[2]), Y1 = RPoly::variable(kIBandY1, rb[1], rb[3]);
  const RPoly e = RPoly::variable(kIBandStep, box[kIBandStep].first, box[kIBandStep].second);
  const RPoly &V1 = D.w1, &V2 = D.w2;
  const RPoly den = w * V1 * V2;
  const Vec M = Rt(D.q);  // P2 = den p1 + e M
  const RPoly P2 = den * X1 + e * M[0], Q2 = den * Y1 + e * M[1];

  // Fh and its gradient at (P, Q, den) (implicit_polys.hpp).
  std::vector<detail::ImplicitCoefficient> terms;
  for (const auto& term : robot.terms)
    if (!term.c.is_zero()) terms.push_back({term.i, term.j, RPoly::constant(term.c)});
  const auto F1 = detail::homogeneous_jet(terms, d, X1, Y1, RPoly::constant(Rational(1)));  // F(p1), grad F(p1)
  const auto F2 = detail::homogeneous_jet(terms, d, P2, Q2, den);  // Fh(P2, den), den^(d-1) grad F(p2)
  auto powr = [](const RPoly& p, int n) {
    RPoly r = RPoly::constant(Rational(1));
    for (int k = 0; k < n; ++k) r = r * p;
    return r;
  };
  auto dot = [](const RPoly& ax, const RPoly& ay, const Vec& b) { return ax * b[0] + ay * b[1]; };
  auto div = [&](const RPoly& f, const char* what) {
    try {
      return f.divide_by_variable(kIBandStep).without_constant_axes();
    } catch (const DomainError& err) {
      throw DomainError(name + ": internal error: " + what + " is not divisible by the step (" + err.what() + ")");
    }
  };
  const RPoly denp = powr(den, d);
  const RPoly phi = div(F2.f - denp * F1.f, "Fh(P2) - den^d F(p1)");
  const RPoly gM = dot(F1.fx, F1.fy, M), g2M = dot(F2.fx, F2.fy, M);
  const RPoly a1 = div(phi - powr(den, d - 1) * gM, "the first tangency's difference");
  const RPoly a2 = div(g2M - phi, "the second tangency's difference");
  const RPoly v12 = V1 * V2;
  const RPoly nh1 = v12 * a1 + powr(w, d - 1) * powr(V1, d - 1) * powr(V2, d) * dot(F1.fx, F1.fy, Rt(D.q2));
  const RPoly nh2 = v12 * a2 - V1 * dot(F2.fx, F2.fy, Rt(D.q3));
  const RPoly diff = (nh2 - nh1).without_constant_axes();
  if (diff.sign() == Sign3::Zero)
    throw DomainError(name + ": N H2 - N H1 vanishes identically (congruent arcs: the band holds a 2-dimensional family)");
  RPoly kk;
  BandFourth form = BandFourth::K;
  try {
    kk = diff.divide_by_variable(kIBandStep);
  } catch (const DomainError& err) {
    if (!OP.straddle) throw DomainError(name + ": internal error: N H2 - N H1 is not divisible by the step (" + err.what() + ")");
    kk = nh2;
    form = BandFourth::SecondTangency;
  }
  if (fourth) *fourth = form;
  RPoly f1 = F1.f, ph = phi, h1 = nh1;
  for (RPoly* f : {&f1, &ph, &h1, &kk}) {
    *f = detail::trim_degrees(f->without_constant_axes());
    if (f->sign() == Sign3::Zero) throw DomainError(name + ": an equation vanishes identically (a degenerate piece)");
  }
  sys.equations = {f1, ph, h1, kk};

  // Side-conditions: p2 inside the robot box (times den > 0), v2 inside its piece, the first
  // contact's tangents anti-parallel (cross(grad F(p1), R^-1 D'(v1)) < 0).
  auto cst = [](const Rational& x) { return RPoly::constant(x); };
  auto add = [&](const RPoly& f) { sys.conditions.push_back({detail::trim_degrees(f.without_constant_axes()), 1}); };
  add(P2 - den.scale(rb[0]));
  add(den.scale(rb[2]) - P2);
  add(Q2 - den.scale(rb[1]));
  add(den.scale(rb[3]) - Q2);
  const RPoly y1 = RPoly::variable(kIBandV1, box[kIBandV1].first, box[kIBandV1].second);
  if (!OP.straddle) {
    add(cst(OP.first->u1) - y1 - e);
  } else {
    add(cst(OP.k1 - OP.first->u0) - y1 * e);
    add(cst(OP.second->u1 - OP.k2) - e + y1 * e);
  }
  const Vec T1 = Rt(D.n1);
  sys.conditions.push_back({detail::trim_degrees((F1.fx * T1[1] - F1.fy * T1[0]).without_constant_axes()), -1});
  check_system(sys);
  return sys;
}

std::array<double, 5> band_to_contacts(const RigidTwoContactBuilder& builder, const BandTuple& t, const std::vector<double>& x) {
  if (x.size() != 5) throw DomainError("band_to_contacts: a band point has 5 coordinates");
  const auto [RP, OP] = placements(builder, t, tuple_name(t));
  const double a = t.blow_up == 0 ? x[kBandStep] : x[kBandRatio] * x[kBandStep];
  const double b = t.blow_up == 0 ? x[kBandRatio] * x[kBandStep] : x[kBandStep];
  auto pair = [](const Placement& pl, double t1, double e) {
    if (!pl.straddle) return std::array<double, 2>{t1, t1 + e};
    return std::array<double, 2>{pl.k1.to_double() - t1 * e, pl.k2.to_double() + (1 - t1) * e};
  };
  const auto u = pair(RP, x[kBandU1], a), v = pair(OP, x[kBandV1], b);
  return {u[0], v[0], u[1], v[1], x[kBandS]};
}

std::array<double, 5> contacts_to_band(const RigidTwoContactBuilder& builder, const BandTuple& t, const std::array<double, 5>& y) {
  const auto [RP, OP] = placements(builder, t, tuple_name(t));
  // The step and the base (t or tau) of one curve.
  auto base = [](const Placement& pl, double p1, double p2) {
    if (!pl.straddle) return std::array<double, 2>{p1, p2 - p1};
    const double e = (pl.k1.to_double() - p1) + (p2 - pl.k2.to_double());
    return std::array<double, 2>{e != 0 ? (pl.k1.to_double() - p1) / e : NAN, e};
  };
  const auto u = base(RP, y[0], y[2]), v = base(OP, y[1], y[3]);
  const double step = t.blow_up == 0 ? u[1] : v[1], other = t.blow_up == 0 ? v[1] : u[1];
  return {u[0], v[0], step, step != 0 ? other / step : NAN, y[4]};
}

}  // namespace kc
