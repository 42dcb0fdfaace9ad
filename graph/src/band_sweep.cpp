#include "kcontact/graph/band_sweep.hpp"

#include <utility>

#include "kcontact/bezier/nurbs_curve.hpp"
#include "kcontact/contact/cover_cells.hpp"
#include "kcontact/kernel/error.hpp"

namespace kc {

namespace {

using RPoly = BernsteinPoly<Rational>;

}  // namespace

std::vector<SweepTuple> band_sweep_tuples(const RigidTwoContactBuilder& builder, const Rational& cell,
                                          std::vector<SweepGap>* gaps) {
  const int rn = builder.robot_piece_count();
  auto rp = [&](int i) -> const RationalBezierPiece& { return builder.robot_piece(i); };
  const std::vector<detail::CoverCell> cells = detail::cover_cells(rn, rp, cell);
  const int n = static_cast<int>(cells.size());
  if (n < 3) throw DomainError("band sweep: the diagonal cover has fewer than 3 robot cells (the margin is too wide)");
  // The robot placements: (first piece, second piece or -1, cell, its next cell).
  struct RobotPart {
    int r1, r2;
    const detail::CoverCell *c, *next;
    bool next_on_piece;  ///< the next cell follows on the same piece (not across a one-piece robot's seam)
  };
  std::vector<RobotPart> parts;
  for (int ci = 0; ci < n; ++ci) {
    const detail::CoverCell& c = cells[static_cast<std::size_t>(ci)];
    const detail::CoverCell& nx = cells[static_cast<std::size_t>((ci + 1) % n)];
    const bool next_on_piece = ci + 1 < n && nx.piece == c.piece;
    parts.push_back({c.piece, -1, &c, &nx, next_on_piece});
    if (nx.piece != c.piece) parts.push_back({c.piece, nx.piece, &c, &nx, false});
    else if (rn == 1 && ci == n - 1 && gaps)
      gaps->push_back({"the robot's two contacts on either side of its seam (a robot of one piece)"});
  }
  std::vector<SweepTuple> out;
  for (int k = 0; k < builder.obstacle_count(); ++k) {
    const int on = builder.obstacle_piece_count(k);
    const bool wraps = builder.obstacle_wraps(k);
    if (wraps && on == 1 && gaps)
      gaps->push_back({"obstacle " + std::to_string(k) + "'s two contacts on either side of its seam (a curve of one piece)"});
    for (int q = 0; q < on; ++q) {
      std::vector<int> seconds{-1};
      if (q + 1 < on) seconds.push_back(q + 1);
      else if (wraps && on > 1) seconds.push_back(0);
      if (q >= 1) seconds.push_back(q - 1);
      else if (wraps && on > 1) seconds.push_back(on - 1);
      if (seconds.size() == 3 && seconds[1] == seconds[2]) seconds.pop_back();  // two pieces wrapping: build says why
      for (const RobotPart& p : parts)
        for (const int q2 : seconds)
          for (int chart = 0; chart < 2; ++chart)
            for (int form = 0; form < 3; ++form) {
              // form 0: blow-up 0; 1 and 2: blow-up 1 (with b > 0 and b < 0 on one obstacle piece).
              const int blow_up = form == 0 ? 0 : 1;
              if (form == 2 && q2 >= 0) continue;
              SweepTuple t;
              t.sign = form == 0 || q2 >= 0 ? 0 : form == 1 ? 1 : -1;
              t.band.robot_piece = p.r1;
              t.band.robot_piece_2 = p.r2;
              t.band.obstacle = {k, q};
              t.band.obstacle_piece_2 = q2;
              t.band.chart = chart;
              t.band.blow_up = blow_up;
              t.pieces.robot_piece_1 = p.r1;
              t.pieces.robot_piece_2 = p.r2 < 0 ? p.r1 : p.r2;
              t.pieces.obstacle_1 = {k, q};
              t.pieces.obstacle_2 = {k, q2 < 0 ? q : q2};
              t.pieces.chart = chart;
              const RationalBezierPiece& a = builder.robot_piece(p.r1);
              t.u1_lo = p.c->lo;
              t.u1_hi = p.c->hi;
              if (p.r2 < 0) {
                // Both on c's piece: u2 up to the next cell's end when it is on this piece.
                t.u2_hi = p.next_on_piece ? p.next->hi : a.u1;
                t.cut_u2 = t.u2_hi < a.u1;
                t.band.width = t.u2_hi - t.u1_lo;
              } else {
                const RationalBezierPiece& b = builder.robot_piece(p.r2);
                t.u2_hi = p.next->hi;
                t.cut_u1 = t.u1_lo > a.u0;
                t.cut_u2 = t.u2_hi < b.u1;
                t.band.width = (a.u1 - t.u1_lo) + (t.u2_hi - b.u0);
              }
              // The ratio bound splits the (u2 - u1, v2 - v1) rectangle along its diagonal.
              const RationalBezierPiece& o = builder.obstacle_piece({k, q});
              const Rational vw = (o.u1 - o.u0) + (q2 >= 0 ? builder.obstacle_piece({k, q2}).u1 -
                                                               builder.obstacle_piece({k, q2}).u0
                                                         : Rational(0));
              t.band.ratio = vw / t.band.width;
              out.push_back(std::move(t));
            }
    }
  }
  return out;
}

PolySystem<Rational> build_sweep_system(const RigidTwoContactBuilder& builder, const SweepTuple& t,
                                        const std::array<Rational, 2>& s) {
  PolySystem<Rational> sys = build_band_system(builder, t.band);
  const auto var = [&](int i) {
    return RPoly::variable(i, sys.box[static_cast<std::size_t>(i)].first, sys.box[static_cast<std::size_t>(i)].second);
  };
  const RPoly x1 = var(kBandU1), step = var(kBandStep), ratio = var(kBandRatio);
  const RPoly a = t.band.blow_up == 0 ? step : ratio * step;  // u2 - u1 (the robot's step)
  RPoly u1 = x1, u2 = x1 + a;
  if (t.band.robot_piece_2 >= 0) {  // u1 = k1 - tau a, u2 = k2 + (1 - tau) a (band_system.hpp)
    u1 = RPoly::constant(builder.robot_piece(t.band.robot_piece).u1) - x1 * a;
    u2 = RPoly::constant(builder.robot_piece(t.band.robot_piece_2).u0) + a - x1 * a;
  }
  auto add = [&](const RPoly& f) { sys.conditions.push_back({f.without_constant_axes(), 1}); };
  if (t.cut_u2) add(RPoly::constant(t.u2_hi) - u2);
  if (t.cut_u1) add(u1 - RPoly::constant(t.u1_lo));
  if (t.band.robot_piece_2 < 0) sys.box[kBandU1] = {t.u1_lo, t.u1_hi};
  if (t.band.blow_up == 1) {
    // u2 - u1 = mu b > 0: mu has b's sign.
    auto& b = sys.box[kBandStep];
    auto& mu = sys.box[kBandRatio];
    if (t.sign > 0) b.first = Rational(0);
    if (t.sign < 0) b.second = Rational(0);
    if (!(b.first < Rational(0))) mu.first = Rational(0);
    if (!(b.second > Rational(0))) mu.second = Rational(0);
  }
  sys.box[kBandS] = {std::max(sys.box[kBandS].first, s[0]), std::min(sys.box[kBandS].second, s[1])};
  if (!(sys.box[kBandS].first < sys.box[kBandS].second)) throw DomainError("band sweep " + to_string(t) + ": empty s-domain");
  restrict_to_own_box(sys);
  sys.exact_equations.reset();
  check_system(sys);
  return sys;
}

std::array<double, 5> sweep_contacts(const RigidTwoContactBuilder& builder, const SweepTuple& t, const std::vector<double>& x) {
  return band_to_contacts(builder, t.band, x);
}

std::string to_string(const SweepTuple& t) {
  std::string r = "band sweep (robot piece " + std::to_string(t.band.robot_piece);
  if (t.band.robot_piece_2 >= 0) r += "/" + std::to_string(t.band.robot_piece_2);
  r += " u1 in [" + format_rational(t.u1_lo) + ", " + format_rational(t.u1_hi) + "], u2 <= " + format_rational(t.u2_hi) +
       ", obstacle " + std::to_string(t.band.obstacle.curve) + " piece " + std::to_string(t.band.obstacle.piece);
  if (t.band.obstacle_piece_2 >= 0) r += "/" + std::to_string(t.band.obstacle_piece_2);
  return r + ", chart " + std::to_string(t.band.chart) + ", blow-up " + std::to_string(t.band.blow_up) +
         (t.sign > 0 ? ", b > 0" : t.sign < 0 ? ", b < 0" : "") + ")";
}

}  // namespace kc
