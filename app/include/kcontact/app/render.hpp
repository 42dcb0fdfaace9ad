#pragma once
// SVG drawing of a scene (for people, not for proofs: everything here is double arithmetic).
//
// What is drawn, in world coordinates with y up:
//   - obstacles with the solid side shaded: a closed CCW curve is filled; a closed CW curve is a
//     wall around the free space, so everything outside it is shaded (even-odd hole in a rectangle
//     covering the drawing); an open curve gets a shaded band on its left side;
//   - the robot in its own frame at t = 0, at each t_star and at t = 1, with distinct colours and
//     dashes (identical shapes, e.g. a rigid robot, are drawn once with a merged label);
//   - the robot at the start and goal configurations q = (x, y, theta, t): p -> R(theta) p + (x, y);
//   - a small arrowhead on every curve showing its direction, and a legend below the drawing.
// Implicit robots are contoured on their box by marching squares.
#include <array>
#include <functional>
#include <string>
#include <vector>

#include "kcontact/app/scene.hpp"

namespace kc {

struct RenderOptions {
  int width_px = 900;          ///< width of the SVG viewport; the height follows the aspect ratio
  int samples_per_piece = 48;  ///< polyline samples per Bezier piece of a NURBS curve
  int implicit_cells = 200;    ///< marching-squares cells per side of an implicit robot's box
};

using Polyline = std::vector<Vec2>;

/// The zero set of f on box = {xmin, ymin, xmax, ymax} by marching squares on cells x cells
/// (saddles resolved by the cell-centre value); inside is f < 0. Loops that close are returned
/// with the first point repeated at the end; chains that reach the box boundary stay open.
std::vector<Polyline> contour_zero_set(const std::function<double(double, double)>& f, const std::array<double, 4>& box,
                                       int cells);

/// The same on precomputed values: v[j (cells + 1) + i] = f(x_i, y_j) on the (cells+1)^2 grid.
std::vector<Polyline> contour_grid(std::vector<double> v, const std::array<double, 4>& box, int cells);

/// Samples of a NURBS curve over its whole domain (every Bezier piece gets `samples_per_piece`).
Polyline sample_curve(const NurbsCurve& c, int samples_per_piece);

/// The robot's boundary at deformation t, in its own frame, as polylines (one for a parametric
/// robot; one per contour loop for an implicit one).
std::vector<Polyline> robot_outline(const Robot& robot, double t, const RenderOptions& options = {});

/// The whole picture as an SVG document.
std::string render_svg(const Scene& scene, const RenderOptions& options = {});

/// Extra outlines drawn faintly over the scene, in world coordinates (e.g. the robot placed at
/// motion-graph samples), with one legend entry.
struct SceneOverlay {
  std::vector<std::vector<Polyline>> outlines;  ///< each: the closed loops of one placement
  std::string label;                            ///< legend text (no entry when there are no outlines)
};

/// An SVG element meant to be placed inside a larger SVG document.
struct SvgPanel {
  std::string element;  ///< one <svg> element (no XML declaration)
  double width = 0, height = 0;  ///< its size in pixels
};

/// render_svg's picture plus `overlay` as a nested <svg> element at pixel (x, y), options.width_px
/// wide. Element ids are prefixed with `id_prefix` so that several panels can share a document.
SvgPanel render_scene_panel(const Scene& scene, const RenderOptions& options, const SceneOverlay& overlay,
                            const std::string& id_prefix, double x, double y);

/// Text escaped for SVG/XML content and attribute values (control characters dropped).
std::string xml_escape(const std::string& s);

}  // namespace kc
