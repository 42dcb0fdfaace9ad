// The band system in blown-up coordinates (band_system.hpp; proofs/rigid_two_contact.md 2b).
#include "kcontact/contact/band_system.hpp"

#include <string>
#include <utility>

#include "kcontact/bezier/rotation.hpp"
#include "kcontact/kernel/error.hpp"
#include "piece_polys.hpp"

namespace kc {
namespace {

using detail::PiecePolys;
using detail::RPoly;
using Dom = std::pair<Rational, Rational>;
using Vec = std::array<RPoly, 2>;

/// A temporary unknown: the secondary curve's step e before e = ratio * step is substituted.
constexpr int kTmpStep = 5;

/// The divided differences of one piece C = X / W between t and t + e (t = unknown tv, e =
/// unknown ev), all exact polynomials:
///   Q  = (X(t+e) W(t) - X(t) W(t+e)) / e       so (C(t+e) - C(t)) / e = Q / (W1 W2),
///   Q2 = (Q W1 - N1 W2) / e                    so (chord / e - C'(t)) / e = Q2 / (W1^2 W2),
///   Q3 = (Q W2 - N2 W1) / e                    so (chord / e - C'(t+e)) / e = Q3 / (W1 W2^2),
/// with N = X' W - X W' (C' = N / W^2), N1 = N(t), N2 = N(t+e), W1 = W(t), W2 = W(t+e).
struct Divided {
  RPoly w1, w2;
  Vec n1, n2, q, q2, q3;
};

Divided divided(const PiecePolys& p, int tv, const Dom& tdom, int ev, const Dom& edom) {
  auto shift = [&](const RPoly& f) {
    if (f.axes().empty()) return f;
    return f.compose_affine({tv, ev}, {tdom, edom}, {{Rational(1), Rational(1)}}, {Rational(0)});
  };
  auto div = [&](const RPoly& f) { return f.divide_by_variable(ev).without_constant_axes(); };
  Divided d;
  d.w1 = p.w;
  d.w2 = shift(p.w);
  const Vec x1{p.x, p.y}, x2{shift(p.x), shift(p.y)};
  d.n1 = {p.dx, p.dy};
  d.n2 = {shift(p.dx), shift(p.dy)};
  for (int i = 0; i < 2; ++i) {
    d.q[i] = div(x2[i] * d.w1 - x1[i] * d.w2);
    d.q2[i] = div(d.q[i] * d.w1 - d.n1[i] * d.w2);
    d.q3[i] = div(d.q[i] * d.w2 - d.n2[i] * d.w1);
  }
  return d;
}

/// p with the unknown ev replaced by the product x_kv * x_sv (exact, in the monomial basis).
RPoly substitute_product(const RPoly& p, int ev, int kv, int sv, const std::vector<Dom>& box) {
  if (!p.depends_on(ev)) return p;
  std::vector<int> vars;
  int e_index = -1;
  for (std::size_t i = 0; i < p.axes().size(); ++i) {
    if (p.axes()[i].var == ev) {
      e_index = static_cast<int>(i);
      continue;
    }
    vars.push_back(p.axes()[i].var);
  }
  vars.push_back(kv);
  vars.push_back(sv);
  std::vector<Dom> domains;
  for (const int v : vars) domains.push_back(box[static_cast<std::size_t>(v)]);
  std::vector<MonomialTerm<Rational>> terms;
  for (auto& t : p.to_monomials()) {
    if (t.coefficient.is_zero()) continue;
    MonomialTerm<Rational> m;
    for (std::size_t i = 0; i < t.exponents.size(); ++i)
      if (static_cast<int>(i) != e_index) m.exponents.push_back(t.exponents[i]);
    m.exponents.push_back(t.exponents[static_cast<std::size_t>(e_index)]);
    m.exponents.push_back(t.exponents[static_cast<std::size_t>(e_index)]);
    m.coefficient = std::move(t.coefficient);
    terms.push_back(std::move(m));
  }
  if (terms.empty()) return RPoly::constant(Rational(0));
  return RPoly::from_monomials(vars, domains, terms).without_constant_axes();
}

RPoly cross(const Vec& a, const Vec& b) { return a[0] * b[1] - a[1] * b[0]; }
RPoly dot(const Vec& a, const Vec& b) { return a[0] * b[0] + a[1] * b[1]; }
Vec times(const Vec& a, const RPoly& f) { return {a[0] * f, a[1] * f}; }

}  // namespace

PolySystem<Rational> build_band_system(const RigidTwoContactBuilder& builder, const BandTuple& t) {
  const std::string name = "band system (robot piece " + std::to_string(t.robot_piece) + ", obstacle " +
                           std::to_string(t.obstacle.curve) + " piece " + std::to_string(t.obstacle.piece) + ")";
  if (t.chart != 0 && t.chart != 1) throw DomainError(name + ": the chart must be 0 or 1");
  if (t.blow_up != 0 && t.blow_up != 1) throw DomainError(name + ": blow_up must be 0 or 1");
  if (!(t.width > Rational(0)) || !(t.ratio > Rational(0)))
    throw DomainError(name + ": the band width and the ratio bound must be > 0");
  const RationalBezierPiece& rp = builder.robot_piece(t.robot_piece);
  const RationalBezierPiece& op = builder.obstacle_piece(t.obstacle);
  const bool along_robot = t.blow_up == 0;

  PolySystem<Rational> sys;
  sys.names = {"u1", "v1", along_robot ? "a" : "b", along_robot ? "lambda" : "mu", "s"};
  const Rational vw = op.u1 - op.u0;
  sys.box = {{rp.u0, rp.u1},
             {op.u0, op.u1},
             along_robot ? Dom{Rational(0), t.width} : Dom{-vw, vw},
             along_robot ? Dom{-t.ratio, t.ratio} : Dom{-(Rational(1) / t.ratio), Rational(1) / t.ratio},
             {Rational(-1), Rational(1)}};
  std::vector<Dom> box = sys.box;
  box.push_back({Rational(-1), Rational(1)});  // kTmpStep (substituted away)

  // The primary curve is divided along the step unknown, the secondary along a temporary step
  // e that becomes ratio * step.
  const PiecePolys sp = detail::piece_polys(rp, kBandU1), dp = detail::piece_polys(op, kBandV1);
  Divided S = along_robot ? divided(sp, kBandU1, box[kBandU1], kBandStep, box[kBandStep])
                          : divided(sp, kBandU1, box[kBandU1], kTmpStep, box[kTmpStep]);
  Divided D = along_robot ? divided(dp, kBandV1, box[kBandV1], kTmpStep, box[kTmpStep])
                          : divided(dp, kBandV1, box[kBandV1], kBandStep, box[kBandStep]);
  Divided& secondary = along_robot ? D : S;
  auto sub = [&](RPoly& f) { f = substitute_product(f, kTmpStep, kBandRatio, kBandStep, box); };
  sub(secondary.w2);
  for (Vec* v : {&secondary.n2, &secondary.q, &secondary.q2, &secondary.q3})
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
  // M1 H1 + M2 H2 vanishes at step 0 identically (Q3 = -Q2 and M1 = M2 there): divisible by the step.
  RPoly kk;
  try {
    kk = sum.divide_by_variable(kBandStep);
  } catch (const DomainError& e) {
    throw DomainError(name + ": internal error: M1 H1 + M2 H2 is not divisible by the step (" + e.what() + ")");
  }
  for (RPoly* f : {&chord[0], &chord[1], &h1, &kk}) {
    *f = detail::trim_degrees(f->without_constant_axes());
    if (f->sign() == Sign3::Zero) throw DomainError(name + ": an equation vanishes identically (a degenerate piece)");
  }
  sys.equations = {chord[0], chord[1], h1, kk};

  // Side-conditions: the second contact inside its pieces, the band, the first contact's
  // tangents anti-parallel.
  const RPoly u1 = RPoly::variable(kBandU1, box[kBandU1].first, box[kBandU1].second);
  const RPoly v1 = RPoly::variable(kBandV1, box[kBandV1].first, box[kBandV1].second);
  const RPoly a = along_robot ? step : k * step;        // u2 - u1
  const RPoly b = along_robot ? k * step : step;        // v2 - v1
  auto cst = [](const Rational& x) { return RPoly::constant(x); };
  auto add = [&](const RPoly& f) { sys.conditions.push_back({detail::trim_degrees(f.without_constant_axes()), 1}); };
  add(cst(rp.u1) - u1 - a);
  add(v1 + b - cst(op.u0));
  add(cst(op.u1) - v1 - b);
  if (!along_robot) {
    add(a);
    add(cst(t.width) - a);
  }
  sys.conditions.push_back({detail::trim_degrees(dot(R(S.n1), D.n1).without_constant_axes()), -1});
  check_system(sys);
  return sys;
}

std::array<double, 5> band_to_contacts(const BandTuple& t, const std::vector<double>& x) {
  if (x.size() != 5) throw DomainError("band_to_contacts: a band point has 5 coordinates");
  const double a = t.blow_up == 0 ? x[kBandStep] : x[kBandRatio] * x[kBandStep];
  const double b = t.blow_up == 0 ? x[kBandRatio] * x[kBandStep] : x[kBandStep];
  return {x[kBandU1], x[kBandV1], x[kBandU1] + a, x[kBandV1] + b, x[kBandS]};
}

}  // namespace kc
