// The certified penetration check of one configuration (contact/placement.hpp) on cases whose
// answer is known in closed form.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "kcontact/contact/placement.hpp"
#include "kcontact/kernel/error.hpp"
#include "test_curves.hpp"

namespace kc {
namespace {

using test_curves::ellipse;
using test_curves::q;
using test_curves::extreme_u;
using test_curves::lines;
using test_curves::segment;




RPoint q2(long x, long y) { return {q(x), q(y)}; }

RigidConfigurationExact at(const Rational& x, const Rational& y) {
  return {x, y, q(1), q(0)};
}

TEST(Placement, FreeBetweenWideLines) {
  const auto r = check_placement(ellipse(q(2), q(1)), lines(q(3, 2)), at(q(0), q(0)), {});
  EXPECT_EQ(r.status, PlacementStatus::Free) << r.reason;
}

TEST(Placement, TouchingBothLinesIsContactOnlyWhenClaimed) {
  const NurbsCurve robot = ellipse(q(2), q(1));
  const auto obstacles = lines(q(1));
  // The ellipse's bottom (0, -1) touches y = -1 at v = 1/2, its top (0, 1) touches y = 1 at v = 1/2.
  const double ub = extreme_u(robot, 1.4, 2.8, false), ut = extreme_u(robot, 0.0, 1.4, true);
  ASSERT_NEAR(robot.evaluate(ub)[1], -1, 1e-12);
  ASSERT_NEAR(robot.evaluate(ut)[1], 1, 1e-12);
  const auto claimed = check_placement(robot, obstacles, at(q(0), q(0)), {{ub, 0, 0.5}, {ut, 1, 0.5}});
  EXPECT_EQ(claimed.status, PlacementStatus::Contact) << claimed.reason;
  // Unclaimed tangencies cannot be proved transversal: never reported free.
  const auto unclaimed = check_placement(robot, obstacles, at(q(0), q(0)), {});
  EXPECT_EQ(unclaimed.status, PlacementStatus::Unknown) << unclaimed.reason;
  // Claiming only one: the other tangency is still there.
  const auto one = check_placement(robot, obstacles, at(q(0), q(0)), {{ub, 0, 0.5}});
  EXPECT_EQ(one.status, PlacementStatus::Unknown) << one.reason;
}

TEST(Placement, CrossingIsCollision) {
  // Raised by 1/5: the top crosses y = 1 transversally twice.
  const auto r = check_placement(ellipse(q(2), q(1)), lines(q(1)), at(q(0), q(1, 5)), {});
  EXPECT_EQ(r.status, PlacementStatus::Collision) << r.reason;
  // Rotated by a rational rotation (3/5, 4/5) at the origin between y = +-3/2: the rotated
  // ellipse's height is 2 sqrt(4 (4/5)^2 + (3/5)^2) = 2 sqrt(73) / 5 > 3: it crosses both lines.
  const auto rot = check_placement(ellipse(q(2), q(1)), lines(q(3, 2)), {q(0), q(0), q(3, 5), q(4, 5)}, {});
  EXPECT_EQ(rot.status, PlacementStatus::Collision) << rot.reason;
  // (4/5, 3/5): height 2 sqrt(4 (3/5)^2 + (4/5)^2) = 2 sqrt(52) / 5 < 3: free.
  const auto free = check_placement(ellipse(q(2), q(1)), lines(q(3, 2)), {q(0), q(0), q(4, 5), q(3, 5)}, {});
  EXPECT_EQ(free.status, PlacementStatus::Free) << free.reason;
}

/// The containment cases, for either check: status(obstacles, x) of the robot ellipse (2, 1) at (x, 0).
template <class Status>
void expect_containment(Status status) {
  // Inside a solid blob (radius 5): collision without any crossing.
  EXPECT_EQ(status({ellipse(q(5), q(5))}, q(0)), PlacementStatus::Collision);
  // A small blob inside the robot: collision.
  EXPECT_EQ(status({ellipse(q(1, 4), q(1, 4), q(1, 2))}, q(0)), PlacementStatus::Collision);
  // An open segment wholly inside the robot: collision.
  EXPECT_EQ(status({segment({q(-1, 2), q(0)}, {q(1, 2), q(0)})}, q(0)), PlacementStatus::Collision);
  // Inside a wall (clockwise circle of radius 5: solid outside): free; moved out of it: collision.
  const std::vector<NurbsCurve> wall = {ellipse(q(5), q(5), q(0), q(0), false)};
  EXPECT_EQ(status(wall, q(0)), PlacementStatus::Free);
  EXPECT_EQ(status(wall, q(20)), PlacementStatus::Collision);
  // A blob far away: free.
  EXPECT_EQ(status({ellipse(q(1), q(1), q(10), q(10))}, q(0)), PlacementStatus::Free);
}

TEST(Placement, Containment) {
  const NurbsCurve robot = ellipse(q(2), q(1));
  expect_containment([&](const std::vector<NurbsCurve>& o, const Rational& x) {
    return check_placement(robot, o, at(x, q(0)), {}).status;
  });
}

TEST(Placement, TouchingButPenetratingNearbyIsCollision) {
  // The ellipse's flat top (curvature 1/4) touches, from inside, a circular wall of radius 2 centred
  // at (0, -1): the wall curves away faster (curvature -1/2): the robot's sides cut through it.
  const NurbsCurve robot = ellipse(q(2), q(1));
  const std::vector<NurbsCurve> wall = {ellipse(q(2), q(2), q(0), q(-1), false)};
  const double ut = extreme_u(robot, 0.0, 1.4, true);
  // The wall's top (0, 1): the mirrored circle's parameter where y is largest.
  const double vt = extreme_u(wall[0], 1.4, 2.8, true);
  ASSERT_NEAR(wall[0].evaluate(vt)[1], 1, 1e-12);
  const auto r = check_placement(robot, wall, at(q(0), q(0)), {{ut, 0, vt}});
  EXPECT_EQ(r.status, PlacementStatus::Collision) << r.reason;
}

TEST(Placement, BadInput) {
  EXPECT_THROW(check_placement(ellipse(q(2), q(1)), lines(q(1)), at(q(0), q(0)), {{0.0, 5, 0.5}}), DomainError);
  PlacementOptions o;
  o.neighbourhood = 0;
  EXPECT_THROW(check_placement(ellipse(q(2), q(1)), lines(q(1)), at(q(0), q(0)), {}, o), DomainError);
}

TEST(Placement, ExactConfigurationIsARotation) {
  for (double th : {0.0, 0.3, -1.2, 2.5, -3.0, 3.14159}) {
    const auto c = exact_configuration(1.5, -2.25, th);
    EXPECT_TRUE((c.cos_theta * c.cos_theta + c.sin_theta * c.sin_theta - Rational(1)).is_zero());
    EXPECT_NEAR(c.cos_theta.to_double(), std::cos(th), 1e-15);
    EXPECT_NEAR(c.sin_theta.to_double(), std::sin(th), 1e-15);
    EXPECT_EQ(c.x.to_double(), 1.5);
  }
}

// ---- The implicit robot's check (check_implicit_placement) on the same cases.

/// X^2 / a^2 + Y^2 / b^2 - 1 (times a^2 b^2), box 5/4 of the half-axes.
ImplicitRobotSlice implicit_ellipse(long a, long b) {
  ImplicitRobotSlice r;
  r.terms = {{2, 0, q(b * b)}, {0, 2, q(a * a)}, {0, 0, q(-a * a * b * b)}};
  r.box = {q(-5 * a, 4), q(-5 * b, 4), q(5 * a, 4), q(5 * b, 4)};
  return r;
}

TEST(ImplicitPlacement, FreeContactAndUnclaimedTangency) {
  const ImplicitRobotSlice robot = implicit_ellipse(2, 1);
  EXPECT_EQ(check_implicit_placement(robot, lines(q(3, 2)), at(q(0), q(0)), {}).status, PlacementStatus::Free);
  const auto obstacles = lines(q(1));
  // The bottom (0, -1) touches y = -1 at v = 1/2, the top (0, 1) touches y = 1 at v = 1/2.
  const auto claimed = check_implicit_placement(robot, obstacles, at(q(0), q(0)), {{0, 0.5}, {1, 0.5}});
  EXPECT_EQ(claimed.status, PlacementStatus::Contact) << claimed.reason;
  const auto unclaimed = check_implicit_placement(robot, obstacles, at(q(0), q(0)), {});
  EXPECT_EQ(unclaimed.status, PlacementStatus::Unknown) << unclaimed.reason;
  const auto one = check_implicit_placement(robot, obstacles, at(q(0), q(0)), {{0, 0.5}});
  EXPECT_EQ(one.status, PlacementStatus::Unknown) << one.reason;
  // A claimed contact that is not one (the point (1, -1) is off the ellipse).
  const auto wrong = check_implicit_placement(robot, obstacles, at(q(0), q(0)), {{0, 0.375}, {1, 0.5}});
  EXPECT_EQ(wrong.status, PlacementStatus::Unknown) << wrong.reason;
}

TEST(ImplicitPlacement, CrossingIsCollisionWithTheObstacleParameter) {
  const ImplicitRobotSlice robot = implicit_ellipse(2, 1);
  const auto r = check_implicit_placement(robot, lines(q(1)), at(q(0), q(1, 5)), {});
  ASSERT_EQ(r.status, PlacementStatus::Collision) << r.reason;
  EXPECT_TRUE(r.crossing);
  EXPECT_EQ(r.obstacle, 1);
  // The point of y = 1 found inside: |x| < 2 sqrt(1 - (4/5)^2) = 6/5, x = 8 v - 4.
  EXPECT_LT(std::abs(8 * r.v - 4), 1.2);
  // Rotations as in Placement.CrossingIsCollision: (3/5, 4/5) crosses, (4/5, 3/5) is free.
  EXPECT_EQ(check_implicit_placement(robot, lines(q(3, 2)), {q(0), q(0), q(3, 5), q(4, 5)}, {}).status,
            PlacementStatus::Collision);
  EXPECT_EQ(check_implicit_placement(robot, lines(q(3, 2)), {q(0), q(0), q(4, 5), q(3, 5)}, {}).status,
            PlacementStatus::Free);
}

TEST(ImplicitPlacement, Containment) {
  const ImplicitRobotSlice robot = implicit_ellipse(2, 1);
  expect_containment([&](const std::vector<NurbsCurve>& o, const Rational& x) {
    return check_implicit_placement(robot, o, at(x, q(0)), {}).status;
  });
}

TEST(ImplicitPlacement, TouchingButPenetratingNearbyIsCollision) {
  // As Placement.TouchingButPenetratingNearbyIsCollision: the top touches a circular wall of
  // radius 2 centred at (0, -1) from inside, the sides cut through it.
  const std::vector<NurbsCurve> wall = {ellipse(q(2), q(2), q(0), q(-1), false)};
  const double vt = extreme_u(wall[0], 1.4, 2.8, true);
  const auto r = check_implicit_placement(implicit_ellipse(2, 1), wall, at(q(0), q(0)), {{0, vt}});
  EXPECT_EQ(r.status, PlacementStatus::Collision) << r.reason;
}

TEST(ImplicitPlacement, ZerosOutsideTheBoxAreNotTheRobot) {
  // F = (X^2 + Y^2 - 1)((X - 6)^2 + Y^2 - 1) is negative inside both unit circles; the box
  // [-2, 2]^2 keeps only the first. A segment through the second circle is free of the robot.
  ImplicitRobotSlice r;
  // (X^2 + Y^2 - 1)(X^2 - 12 X + Y^2 + 35), expanded.
  r.terms = {{4, 0, q(1)}, {3, 0, q(-12)}, {2, 2, q(2)}, {2, 0, q(34)}, {1, 2, q(-12)},
             {0, 4, q(1)}, {0, 2, q(34)}, {1, 0, q(12)}, {0, 0, q(-35)}};
  r.box = {q(-2), q(-2), q(2), q(2)};
  const std::vector<NurbsCurve> seg = {segment({q(11, 2), q(0)}, {q(13, 2), q(0)})};
  EXPECT_EQ(check_implicit_placement(r, seg, at(q(0), q(0)), {}).status, PlacementStatus::Free);
  // Moved by (6, 0) the first circle covers the segment's middle: collision.
  EXPECT_EQ(check_implicit_placement(r, seg, at(q(6), q(0)), {}).status, PlacementStatus::Collision);
}

TEST(ImplicitPlacement, BadInput) {
  const ImplicitRobotSlice robot = implicit_ellipse(2, 1);
  EXPECT_THROW(check_implicit_placement(robot, lines(q(1)), at(q(0), q(0)), {{5, 0.5}}), DomainError);
  PlacementOptions o;
  o.neighbourhood = 0;
  EXPECT_THROW(check_implicit_placement(robot, lines(q(1)), at(q(0), q(0)), {}, o), DomainError);
  ImplicitRobotSlice flat = robot;
  flat.box = {q(1), q(0), q(1), q(1)};
  EXPECT_THROW(check_implicit_placement(flat, lines(q(1)), at(q(0), q(0)), {}), DomainError);
}

TEST(ImplicitPlacement, AgreesWithTheParametricCheckOnTheSameEllipse) {
  // The exact rational NURBS ellipse and its implicit equation are the same curve: at random
  // rational placements among a blob, a wall segment and a wall circle, both checks must give
  // the same answer whenever both decide. Fixed seed (printed on failure).
  const NurbsCurve pr = ellipse(q(2), q(1));
  const ImplicitRobotSlice ir = implicit_ellipse(2, 1);
  const std::vector<NurbsCurve> obstacles = {ellipse(q(1), q(3, 4), q(3), q(1)), segment({q(4), q(-2)}, q2(-4, -2)),
                                             ellipse(q(6), q(5), q(0), q(0), false)};
  std::uint64_t seed = 20261216;
  auto next = [&] {
    seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<long>((seed >> 33) % 2001) - 1000;  // -1000 .. 1000
  };
  int decided = 0, collisions = 0, frees = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const Rational x = q(next(), 250), y = q(next(), 500);
    // A rational rotation from s = tan(phi / 2) in [-1, 1].
    const Rational s = q(next(), 1000), w = Rational(1) + s * s;
    const RigidConfigurationExact c{x, y, (Rational(1) - s * s) / w, Rational(2) * s / w};
    const auto a = check_placement(pr, obstacles, c, {});
    const auto b = check_implicit_placement(ir, obstacles, c, {});
    if (a.status == PlacementStatus::Unknown || b.status == PlacementStatus::Unknown) continue;
    ++decided;
    collisions += a.status == PlacementStatus::Collision;
    frees += a.status == PlacementStatus::Free;
    EXPECT_EQ(a.status, b.status) << "seed 20261216, trial " << trial << ": parametric " << a.reason << "; implicit "
                                  << b.reason;
  }
  EXPECT_GE(decided, 36);
  EXPECT_GT(collisions, 0);
  EXPECT_GT(frees, 0);
}

}  // namespace
}  // namespace kc
