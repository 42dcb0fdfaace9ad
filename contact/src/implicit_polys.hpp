#pragma once
// The implicit robot's contact equations, shared by the rigid builder (implicit_contact.hpp, a
// slice F(X, Y)) and the deformable one (deformable_contact.hpp, V(X, Y, t) with t an unknown).
// Private to contact/.
#include <array>
#include <string>
#include <vector>

#include "kcontact/contact/implicit_contact.hpp"
#include "kcontact/solver/poly_system.hpp"
#include "piece_polys.hpp"

namespace kc::detail {

/// A coefficient of X^i Y^j: a constant (the rigid slice) or a polynomial in the system's t.
struct ImplicitCoefficient {
  int i = 0, j = 0;
  RPoly c;
};

/// The obstacle pieces of a tuple as polynomials in their v unknowns (v_index), at their exact
/// degrees (a straight segment stored as a quadratic is linear: G_i's degree in v is d times the
/// degree of the point), restricted to the box's v spans.
inline std::vector<PiecePolys> implicit_obstacle_polys(const ImplicitContactBuilder& builder, const ImplicitContactTuple& t,
                                                       const std::vector<std::pair<Rational, Rational>>& box) {
  std::vector<PiecePolys> dps;
  for (std::size_t i = 0; i < t.obstacles.size(); ++i) {
    const RationalBezierPiece& piece = builder.obstacle_piece(t.obstacles[i]);
    PiecePolys dp = piece_polys(piece, ImplicitContactBuilder::v_index(i));
    if (dp.polynomial) {
      dp.x = trim_degrees(dp.x);  // constant for an axis-parallel segment (no axes left)
      dp.y = trim_degrees(dp.y);
    }
    const auto sp = builder.span(t, i);
    if (!(sp[0] == piece.u0) || !(sp[1] == piece.u1)) {
      for (RPoly* p : {&dp.x, &dp.y, &dp.w, &dp.dx, &dp.dy}) *p = p->restrict_to_box(box);
    }
    dps.push_back(std::move(dp));
  }
  return dps;
}

/// Appends, for the K = dps.size() contacts of implicit_contact.hpp's file comment (obstacle
/// pieces dps as polynomials in their v unknowns, robot point p1 = (X1, Y1), rot = {c, sn, w}):
/// the equations G_1 .. G_K, then L_1 .. L_K, and the conditions (anti-parallel per contact; for
/// i > 1 also p_i inside the robot box). d, the degree used for homogenising, is the largest
/// i + j. `what` gets one name per equation.
/// Fh(P, Q, h) = sum c X^i Y^j h^(d - i - j) (d >= every i + j) and its gradient in (P, Q):
/// with h = den, Fh(P, Q, den) = den^d F(P / den, Q / den) and the gradient is den^(d-1) grad F.
struct HomogeneousJet {
  RPoly f, fx, fy;
};
HomogeneousJet homogeneous_jet(const std::vector<ImplicitCoefficient>& terms, int d, const RPoly& P, const RPoly& Q,
                               const RPoly& h);

/// The robot point p_i = (P, Q) / den of a contact i > 1 (the file comment of implicit_contact.hpp),
/// from contact 1's obstacle piece d1 and p1 = (X1, Y1); den = w W1 Wi > 0.
struct ContactPointPolys {
  RPoly P, Q, den;
};
ContactPointPolys implicit_contact_point(const PiecePolys& d1, const PiecePolys& di, const RPoly& X1, const RPoly& Y1,
                                         const std::array<RPoly, 3>& rot);

void append_implicit_contact_equations(const std::vector<ImplicitCoefficient>& terms, const std::array<Rational, 4>& box,
                                       const std::vector<PiecePolys>& dps, const RPoly& X1, const RPoly& Y1,
                                       const std::array<RPoly, 3>& rot, PolySystem<Rational>& sys,
                                       std::vector<std::string>& what);

}  // namespace kc::detail
