#pragma once
// The cells of a diagonal cover (RigidTwoContactBuilder::diagonal_cover on the robot's and,
// optionally, the obstacle's pieces; ImplicitContactBuilder::diagonal_cover on the obstacle's):
// each piece cut into the fewest equal cells of width <= a given width, in the pieces' order.
// The graph reads the same cells to know which pairs the cover leaves out.
#include <algorithm>
#include <cstdlib>
#include <vector>

#include "kcontact/bezier/nurbs_curve.hpp"
#include "kcontact/kernel/rational.hpp"

namespace kc::detail {

struct CoverCell {
  int piece = -1;
  Rational lo, hi;
};
/// The cells of pieces 0..count-1 (piece(i) a RationalBezierPiece), each of width <= width.
template <class PieceAt>
std::vector<CoverCell> cover_cells(int count, const PieceAt& piece, const Rational& width) {
  std::vector<CoverCell> out;
  for (int i = 0; i < count; ++i) {
    const Rational& u0 = piece(i).u0;
    const Rational w = piece(i).u1 - u0;
    long m = 1;
    while (Rational(m) * width < w) ++m;
    for (long c = 0; c < m; ++c)
      out.push_back({i, u0 + w * Rational(c) / Rational(m), c + 1 == m ? piece(i).u1 : u0 + w * Rational(c + 1) / Rational(m)});
  }
  return out;
}
/// The indices of piece `piece`'s cells.
inline std::vector<int> cells_of_piece(const std::vector<CoverCell>& cells, int piece) {
  std::vector<int> r;
  for (std::size_t c = 0; c < cells.size(); ++c)
    if (cells[c].piece == piece) r.push_back(static_cast<int>(c));
  return r;
}
/// Index distance of cells a and b of n, around the curve when `cyclic`.
inline int cover_distance(int a, int b, int n, bool cyclic) {
  const int d = std::abs(a - b);
  return cyclic ? std::min(d, n - d) : d;
}
/// Cells a and b of n are at most one apart: a pair the cover leaves out.
inline bool cover_gap(int a, int b, int n, bool cyclic) { return cover_distance(a, b, n, cyclic) <= 1; }
/// The index of the cell that holds x more than tol inside it; -1 when x lies within tol of a
/// cell's end or outside them all.
inline int cover_cell_of(const std::vector<CoverCell>& cells, double x, double tol) {
  for (std::size_t i = 0; i < cells.size(); ++i)
    if (x > cells[i].lo.to_double() + tol && x < cells[i].hi.to_double() - tol) return static_cast<int>(i);
  return -1;
}

}  // namespace kc::detail
