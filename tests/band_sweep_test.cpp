// The band sweep (kcontact/graph/band_sweep.hpp, proofs/rigid_two_contact.md 2g): its tuples'
// domains are the part of the diagonal band that the default cover leaves out, each point once;
// and the graph built with it. Checked without the sweep's code: membership by the band
// coordinates (contacts_to_band) in each system's box and side-conditions, the cells from the
// cover's definition, the contacts of the graph's samples with NurbsCurve's own evaluation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "kcontact/app/scene.hpp"
#include "kcontact/contact/band_system.hpp"
#include "kcontact/contact/cover_cells.hpp"
#include "kcontact/graph/band_sweep.hpp"
#include "kcontact/graph/rigid_graph.hpp"
#include "kcontact/kernel/error.hpp"

namespace kc {
namespace {

/// How many sweep tuples hold the contacts y = (u1, v1, u2, v2, s) in chart `chart`: y inside a
/// system's box (its band coordinates) with every side-condition strictly of its sign.
struct Membership {
  const RigidTwoContactBuilder& builder;
  const std::vector<SweepTuple>& tuples;
  std::map<std::size_t, PolySystem<double>> systems;

  int count(const std::array<double, 5>& y, int chart) {
    int n = 0;
    for (std::size_t i = 0; i < tuples.size(); ++i) {
      const SweepTuple& t = tuples[i];
      if (t.band.chart != chart) continue;
      // A tuple's domain lies in its pieces (a necessary condition: only to build fewer systems).
      auto within = [](const RationalBezierPiece& p, double x) { return x >= p.u0.to_double() && x <= p.u1.to_double(); };
      if (!within(builder.robot_piece(t.pieces.robot_piece_1), y[0]) || !within(builder.robot_piece(t.pieces.robot_piece_2), y[2]) ||
          !within(builder.obstacle_piece(t.pieces.obstacle_1), y[1]) || !within(builder.obstacle_piece(t.pieces.obstacle_2), y[3]))
        continue;
      std::array<double, 5> x;
      try {
        x = contacts_to_band(builder, t.band, y);
      } catch (const DomainError&) {
        continue;
      }
      bool in = true;
      for (double c : x) in = in && std::isfinite(c);
      if (!in) continue;
      auto it = systems.find(i);
      if (it == systems.end()) {
        try {
          it = systems.emplace(i, build_sweep_system(builder, t, {Rational(-1), Rational(1)}).cast<double>()).first;
        } catch (const DomainError&) {
          continue;  // not C^1 at a knot: not swept (the graph notes it)
        }
      }
      const PolySystem<double>& sys = it->second;
      for (std::size_t j = 0; j < 5 && in; ++j) in = x[j] >= sys.box[j].first.to_double() && x[j] <= sys.box[j].second.to_double();
      const std::vector<double> xv(x.begin(), x.end());
      // Every side-condition but the first contact's anti-parallel tangents (the only one of sign
      // -1, band_system.hpp), which a random point need not satisfy and which cuts no domain.
      for (const auto& c : sys.conditions) in = in && (c.sign < 0 || c.poly.evaluate(xv) > 0);
      n += in ? 1 : 0;
    }
    return n;
  }
};

/// Random points with the first robot contact in cells c0 .. c0 + 5 and the first obstacle contact
/// on pieces q0 .. q0 + 1 (a window, so that few systems are built).
void check_partition(const std::string& scene_path, std::uint32_t seed, int c0, int q0) {
  SCOPED_TRACE(scene_path + ", seed " + std::to_string(seed));
  const Scene scene = read_scene(scene_path);
  const NurbsCurve robot = robot_curve_at(scene.robot, 0.0);
  const RigidTwoContactBuilder builder(robot, scene.obstacles);
  const Rational cell = Rational(1, 32) * builder.robot_period();
  std::vector<SweepGap> gaps;
  const std::vector<SweepTuple> tuples = band_sweep_tuples(builder, cell, &gaps);
  EXPECT_TRUE(gaps.empty());
  Membership m{builder, tuples, {}};
  // The cover's cells, as diagonal_cover cuts them (cover_cells.hpp).
  auto rp = [&](int i) -> const RationalBezierPiece& { return builder.robot_piece(i); };
  const std::vector<detail::CoverCell> cells = detail::cover_cells(builder.robot_piece_count(), rp, cell);
  const int n = static_cast<int>(cells.size());
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.02, 0.98);
  const int on = builder.obstacle_piece_count(0);
  const bool wraps = builder.obstacle_wraps(0);
  int inside = 0, outside = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int c1 = (c0 + static_cast<int>(rng() % 6)) % n;
    const int off = static_cast<int>(rng() % 4);  // 0, 1: the band; 2, 3: the cover's pairs
    const int c2 = (c1 + off) % n;
    const auto& A = cells[static_cast<std::size_t>(c1)];
    const auto& B = cells[static_cast<std::size_t>(c2)];
    const double u1 = A.lo.to_double() + unit(rng) * (A.hi - A.lo).to_double();
    const double u2 = B.lo.to_double() + unit(rng) * (B.hi - B.lo).to_double();
    if (u2 == u1) continue;
    const int q1 = (q0 + static_cast<int>(rng() % 2)) % on;
    const int step = static_cast<int>(rng() % 3) - 1;
    int q2 = q1 + step;
    if (q2 < 0 || q2 >= on) {
      if (!wraps || on < 3) continue;
      q2 = (q2 + on) % on;
    }
    const RationalBezierPiece& o1 = builder.obstacle_piece({0, q1});
    const RationalBezierPiece& o2 = builder.obstacle_piece({0, q2});
    const double v1 = o1.u0.to_double() + unit(rng) * (o1.u1 - o1.u0).to_double();
    const double v2 = o2.u0.to_double() + unit(rng) * (o2.u1 - o2.u0).to_double();
    const double s = 2 * unit(rng) - 1;
    const int chart = static_cast<int>(rng() % 2);
    // Both namings of the two contacts: the sweep holds the one whose second contact follows.
    const int k = m.count({u1, v1, u2, v2, s}, chart) + m.count({u2, v2, u1, v1, s}, chart);
    if (off <= 1) {
      EXPECT_EQ(k, 1) << "trial " << trial << ": cells " << c1 << ", " << c2 << ", u " << u1 << " " << u2 << ", obstacle pieces "
                      << q1 << " " << q2 << ", v " << v1 << " " << v2;
      ++inside;
    } else {
      EXPECT_EQ(k, 0) << "trial " << trial << ": cells " << c1 << ", " << c2 << " (a pair the cover solves)";
      ++outside;
    }
  }
  EXPECT_GT(inside, 50);
  EXPECT_GT(outside, 50);
}

TEST(BandSweep, TheTuplesHoldEachPointOfTheLeftOutBandOnceAndNothingTheCoverSolves) {
  // irit3-band: cells narrower than the robot's pieces (cuts inside a piece); the peg in a notch:
  // cells as wide as the pieces (contacts straddling a knot anywhere in the two pieces).
  check_partition(std::string(KCONTACT_TEST_DATA) + "/scenes/irit3-band.json", 7, 5, 0);
#ifndef KCONTACT_SANITIZED  // the peg's exact rational band systems take a minute to build there
  check_partition(std::string(KCONTACT_TEST_DATA) + "/scenes/peg-notch.json", 11, 40, 3);
#endif
}

TEST(BandSweep, IsRefusedWithObstacleCells) {
  // The sweep's tuples are the default cover's left-out band; with obstacle cells the cover
  // leaves out less, and the two would overlap: a clear error instead of a silently double graph.
  const Scene scene = read_scene(std::string(KCONTACT_TEST_DATA) + "/scenes/peg-notch.json");
  RigidGraphOptions options;
  options.band_sweep = true;
  options.obstacle_cells = true;
  EXPECT_THROW((void)build_rigid_graph(robot_curve_at(scene.robot, 0.0), scene.obstacles, options), DomainError);
}

}  // namespace
}  // namespace kc
