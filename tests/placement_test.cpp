// The certified penetration check of one configuration (contact/placement.hpp) on cases whose
// answer is known in closed form.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "kcontact/contact/placement.hpp"
#include "kcontact/kernel/error.hpp"
#include "test_curves.hpp"

namespace kc {
namespace {

using test_curves::ellipse;
using test_curves::q;
using test_curves::segment;



/// y = -h (solid below, right to left) and y = h (solid above), x in [-4, 4].
std::vector<NurbsCurve> lines(const Rational& h) { return {segment({q(4), -h}, {q(-4), -h}), segment({q(-4), h}, {q(4), h})}; }

/// The robot parameter where the curve's y is extreme (max when top), by golden-section search.
double extreme_u(const NurbsCurve& c, double lo, double hi, bool top) {
  for (int it = 0; it < 200; ++it) {
    const double m1 = lo + (hi - lo) * 0.382, m2 = lo + (hi - lo) * 0.618;
    const double y1 = c.evaluate(m1)[1], y2 = c.evaluate(m2)[1];
    if ((y1 < y2) == top) lo = m1; else hi = m2;
  }
  return 0.5 * (lo + hi);
}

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

TEST(Placement, Containment) {
  const NurbsCurve robot = ellipse(q(2), q(1));
  // Inside a solid blob (radius 5): collision without any crossing.
  EXPECT_EQ(check_placement(robot, {ellipse(q(5), q(5))}, at(q(0), q(0)), {}).status, PlacementStatus::Collision);
  // A small blob inside the robot: collision.
  EXPECT_EQ(check_placement(robot, {ellipse(q(1, 4), q(1, 4), q(1, 2))}, at(q(0), q(0)), {}).status,
            PlacementStatus::Collision);
  // An open segment wholly inside the robot: collision.
  EXPECT_EQ(check_placement(robot, {segment({q(-1, 2), q(0)}, {q(1, 2), q(0)})}, at(q(0), q(0)), {}).status,
            PlacementStatus::Collision);
  // Inside a wall (clockwise circle of radius 5: solid outside): free; moved out of it: collision.
  const std::vector<NurbsCurve> wall = {ellipse(q(5), q(5), q(0), q(0), false)};
  EXPECT_EQ(check_placement(robot, wall, at(q(0), q(0)), {}).status, PlacementStatus::Free);
  EXPECT_EQ(check_placement(robot, wall, at(q(20), q(0)), {}).status, PlacementStatus::Collision);
  // A blob far away: free.
  EXPECT_EQ(check_placement(robot, {ellipse(q(1), q(1), q(10), q(10))}, at(q(0), q(0)), {}).status, PlacementStatus::Free);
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

}  // namespace
}  // namespace kc
