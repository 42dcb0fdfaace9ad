// SVG rendering of scenes (see render.hpp).
#include "kcontact/app/render.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <sstream>
#include <utility>

namespace kc {

namespace {

struct EdgePoint {
  long long id;
  Vec2 p;
};

}  // namespace

std::vector<Polyline> contour_zero_set(const std::function<double(double, double)>& f, const std::array<double, 4>& box,
                                       int cells) {
  const int n = std::max(cells, 1);
  std::vector<double> v;
  v.reserve(static_cast<std::size_t>(n + 1) * static_cast<std::size_t>(n + 1));
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i)
      v.push_back(f(box[0] + (box[2] - box[0]) * i / n, box[1] + (box[3] - box[1]) * j / n));
  return contour_grid(v, box, n);
}

std::vector<Polyline> contour_grid(std::vector<double> v, const std::array<double, 4>& box, int cells) {
  const int n = std::max(cells, 1);
  const double x0 = box[0], y0 = box[1], dx = (box[2] - box[0]) / n, dy = (box[3] - box[1]) / n;
  const auto stride = static_cast<long long>(n + 1);
  if (v.size() != static_cast<std::size_t>(stride * stride)) return {};
  for (double& a : v)
    if (std::isnan(a)) a = 1.0;  // drawing only: treat undefined values as outside
  auto node = [&](int i, int j) -> double& { return v[static_cast<std::size_t>(j * stride + i)]; };
  auto inside = [](double a) { return a < 0; };
  // Edge ids: horizontal edge from node (i, j) to (i+1, j) is 2 (j stride + i), vertical edge
  // from (i, j) to (i, j+1) is that + 1. Each crossing edge is shared by at most two cells.
  auto crossing = [&](int i, int j, bool vertical) -> EdgePoint {
    const int i2 = vertical ? i : i + 1, j2 = vertical ? j + 1 : j;
    const double a = node(i, j), b = node(i2, j2);
    const double s = a / (a - b);  // a, b on different sides, so a != b
    const Vec2 pa{x0 + i * dx, y0 + j * dy}, pb{x0 + i2 * dx, y0 + j2 * dy};
    return {2 * (j * stride + i) + (vertical ? 1 : 0), {pa[0] + s * (pb[0] - pa[0]), pa[1] + s * (pb[1] - pa[1])}};
  };
  std::vector<std::pair<EdgePoint, EdgePoint>> segments;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const bool b00 = inside(node(i, j)), b10 = inside(node(i + 1, j));
      const bool b11 = inside(node(i + 1, j + 1)), b01 = inside(node(i, j + 1));
      std::vector<EdgePoint> e;  // in the order bottom, right, top, left
      const bool cb = b00 != b10, cr = b10 != b11, ct = b01 != b11, cl = b00 != b01;
      if (!(cb || cr || ct || cl)) continue;
      EdgePoint bottom{}, right{}, top{}, left{};
      if (cb) bottom = crossing(i, j, false);
      if (cr) right = crossing(i + 1, j, true);
      if (ct) top = crossing(i, j + 1, false);
      if (cl) left = crossing(i, j, true);
      if (cb && cr && ct && cl) {
        // Saddle: the centre decides whether the two inside corners are connected.
        const double centre = 0.25 * (node(i, j) + node(i + 1, j) + node(i + 1, j + 1) + node(i, j + 1));
        if (inside(centre) == b00) {
          segments.emplace_back(bottom, right);
          segments.emplace_back(top, left);
        } else {
          segments.emplace_back(left, bottom);
          segments.emplace_back(right, top);
        }
        continue;
      }
      if (cb) e.push_back(bottom);
      if (cr) e.push_back(right);
      if (ct) e.push_back(top);
      if (cl) e.push_back(left);
      if (e.size() == 2) segments.emplace_back(e[0], e[1]);
    }
  }
  // Join segments into chains through shared edge ids.
  std::map<long long, std::vector<std::size_t>> at;
  for (std::size_t s = 0; s < segments.size(); ++s) {
    at[segments[s].first.id].push_back(s);
    at[segments[s].second.id].push_back(s);
  }
  std::vector<bool> used(segments.size(), false);
  std::vector<Polyline> out;
  auto other_end = [&](std::size_t s, long long id) -> const EdgePoint& {
    return segments[s].first.id == id ? segments[s].second : segments[s].first;
  };
  auto next_unused = [&](long long id) -> std::ptrdiff_t {
    for (std::size_t s : at[id])
      if (!used[s]) return static_cast<std::ptrdiff_t>(s);
    return -1;
  };
  for (std::size_t s0 = 0; s0 < segments.size(); ++s0) {
    if (used[s0]) continue;
    used[s0] = true;
    std::vector<EdgePoint> chain{segments[s0].first, segments[s0].second};
    // Extend forward from the second end, then backward from the first.
    for (int dir = 0; dir < 2; ++dir) {
      while (true) {
        const long long id = chain.back().id;
        const std::ptrdiff_t s = next_unused(id);
        if (s < 0) break;
        used[static_cast<std::size_t>(s)] = true;
        chain.push_back(other_end(static_cast<std::size_t>(s), id));
        if (chain.back().id == chain.front().id) break;
      }
      if (chain.back().id == chain.front().id) break;
      std::reverse(chain.begin(), chain.end());
    }
    Polyline line;
    for (const auto& e : chain) line.push_back(e.p);
    out.push_back(std::move(line));
  }
  return out;
}

Polyline sample_curve(const NurbsCurve& c, int samples_per_piece) {
  std::vector<double> breaks{c.domain_lo().to_double()};
  for (const auto& b : c.breakpoints()) breaks.push_back(b.to_double());
  breaks.push_back(c.domain_hi().to_double());
  const int m = std::max(samples_per_piece, 2);
  Polyline out;
  for (std::size_t k = 0; k + 1 < breaks.size(); ++k)
    for (int i = 0; i < m; ++i) out.push_back(c.evaluate(breaks[k] + (breaks[k + 1] - breaks[k]) * i / m));
  out.push_back(c.evaluate(breaks.back()));
  return out;
}

std::vector<Polyline> robot_outline(const Robot& robot, double t, const RenderOptions& options) {
  if (robot.kind == RobotKind::ParametricBlend || robot.kind == RobotKind::ParametricSurface)
    return {sample_curve(robot_curve_at(robot, t), options.samples_per_piece)};
  const std::array<double, 4> box{robot.box[0].to_double(), robot.box[1].to_double(), robot.box[2].to_double(),
                                  robot.box[3].to_double()};
  const int n = std::max(options.implicit_cells, 1);
  return contour_grid(implicit_slice_grid(implicit_slice(robot, t), box, n), box, n);
}

// ---------------------------------------------------------------------------------------------

std::string xml_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default:
        if (static_cast<unsigned char>(c) >= 0x20 || c == '\t') o += c;
    }
  }
  return o;
}

namespace {

struct Style {
  std::string stroke, fill;
  double fill_opacity = 0;
  std::string dash;  ///< in multiples of the stroke width, e.g. "6 3"
  double width = 1;  ///< in multiples of the base stroke width
};

struct LegendEntry {
  std::string label;
  Style style;
  bool band = false;
};

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.7g", std::abs(v) < 1e-300 ? 0.0 : v);
  return buf;
}

std::string fmt_short(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

class SvgCanvas {
 public:
  void include(const Polyline& line) {
    for (const auto& p : line) {
      if (!std::isfinite(p[0]) || !std::isfinite(p[1])) continue;
      lo_[0] = std::min(lo_[0], p[0]);
      lo_[1] = std::min(lo_[1], p[1]);
      hi_[0] = std::max(hi_[0], p[0]);
      hi_[1] = std::max(hi_[1], p[1]);
    }
  }
  /// Fixes the drawing area (everything included so far plus a margin).
  void finish_bounds() {
    if (!(lo_[0] <= hi_[0])) lo_ = {-1, -1}, hi_ = {1, 1};
    double w = hi_[0] - lo_[0], h = hi_[1] - lo_[1];
    double size = std::max({w, h, 1e-9});
    if (w < 0.2 * size) lo_[0] -= 0.1 * size, hi_[0] += 0.1 * size;
    if (h < 0.2 * size) lo_[1] -= 0.1 * size, hi_[1] += 0.1 * size;
    const double margin = 0.06 * size;
    lo_[0] -= margin, lo_[1] -= margin, hi_[0] += margin, hi_[1] += margin;
    size_ = std::max(hi_[0] - lo_[0], hi_[1] - lo_[1]);
    stroke_ = 0.0025 * size_;
  }
  double size() const { return size_; }
  double stroke() const { return stroke_; }
  std::array<double, 4> frame() const { return {lo_[0], lo_[1], hi_[0], hi_[1]}; }

  static std::string path_data(const Polyline& line, bool close) {
    std::string d;
    bool first = true;
    for (const auto& p : line) {
      if (!std::isfinite(p[0]) || !std::isfinite(p[1])) continue;
      d += (first ? "M" : " L") + num(p[0]) + " " + num(-p[1]);
      first = false;
    }
    if (close && !first) d += " Z";
    return d;
  }

  std::string style_attrs(const Style& s) const {
    std::string a;
    a += " stroke=\"" + (s.stroke.empty() ? std::string("none") : s.stroke) + "\"";
    a += " stroke-width=\"" + num(stroke_ * s.width) + "\"";
    a += " fill=\"" + (s.fill.empty() ? std::string("none") : s.fill) + "\"";
    if (!s.fill.empty()) a += " fill-opacity=\"" + num(s.fill_opacity) + "\"";
    if (!s.dash.empty()) {
      std::istringstream in(s.dash);
      std::string d;
      double x;
      while (in >> x) d += (d.empty() ? "" : " ") + num(x * stroke_);
      a += " stroke-dasharray=\"" + d + "\"";
    }
    a += " stroke-linejoin=\"round\" stroke-linecap=\"round\"";
    return a;
  }

  void path(const std::string& d, const Style& s, const std::string& extra = "") {
    if (d.empty()) return;
    body_ += "  <path d=\"" + d + "\"" + style_attrs(s) + extra + "/>\n";
  }

  /// A small arrowhead at fraction `at` of the polyline, pointing along it.
  void arrow(const Polyline& line, double at, const std::string& colour) {
    if (line.size() < 3) return;
    const std::size_t k = std::min(line.size() - 2, static_cast<std::size_t>(at * static_cast<double>(line.size() - 1)));
    const Vec2 a = line[k], b = line[k + 1];
    double tx = b[0] - a[0], ty = b[1] - a[1];
    const double len = std::hypot(tx, ty);
    if (!(len > 0) || !std::isfinite(len)) return;
    tx /= len, ty /= len;
    const double L = 0.022 * size_, W = 0.009 * size_;
    const Vec2 tip{a[0] + tx * L * 0.5, a[1] + ty * L * 0.5};
    const Vec2 l{tip[0] - tx * L - ty * W, tip[1] - ty * L + tx * W};
    const Vec2 r{tip[0] - tx * L + ty * W, tip[1] - ty * L - tx * W};
    body_ += "  <path d=\"" + path_data({tip, l, r}, true) + "\" fill=\"" + colour + "\" stroke=\"none\"/>\n";
  }

  void cross(const Vec2& p, const std::string& colour) {
    const double r = 0.012 * size_;
    const std::string d = path_data({{p[0] - r, p[1]}, {p[0] + r, p[1]}}, false) + " " +
                          path_data({{p[0], p[1] - r}, {p[0], p[1] + r}}, false);
    body_ += "  <path d=\"" + d + "\" stroke=\"" + colour + "\" stroke-width=\"" + num(stroke_ * 1.5) + "\" fill=\"none\"/>\n";
  }

  void raw(const std::string& s) { body_ += s; }

  /// The SVG document: the drawing (world units, scaled into pixels) above a legend in pixels.
  std::string document(const std::string& title, const std::vector<LegendEntry>& legend, int width_px) const {
    return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n" +
           element(title, legend, width_px, "xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\"", "frame");
  }

  /// The height in pixels of element() for this legend and width.
  double pixel_height(const std::vector<LegendEntry>& legend, int width_px) const {
    const double vw = hi_[0] - lo_[0], vh = hi_[1] - lo_[1];
    const double k = width_px / vw, row = 22;  // as in element()
    const double draw_h = vh * k, legend_h = row * static_cast<double>(legend.size() + 1) + 12;
    return std::ceil(draw_h + legend_h);
  }

  /// The drawing and its legend as one <svg> element with the attributes `attrs` (namespace or
  /// position) and the clip path id `clip_id`.
  std::string element(const std::string& title, const std::vector<LegendEntry>& legend, int width_px,
                      const std::string& attrs, const std::string& clip_id) const {
    const double vw = hi_[0] - lo_[0], vh = hi_[1] - lo_[1];
    const double k = width_px / vw;  // pixels per world unit
    const double draw_h = vh * k;
    const double font = 14, row = 22;
    const double legend_h = row * static_cast<double>(legend.size() + 1) + 12;
    const double total_h = draw_h + legend_h;
    std::string s;
    s += "<svg " + attrs + " width=\"" + std::to_string(width_px) +
         "\" height=\"" + num(std::ceil(total_h)) + "\" viewBox=\"0 0 " + std::to_string(width_px) + " " +
         num(std::ceil(total_h)) + "\">\n";
    s += "  <title>" + xml_escape(title) + "</title>\n";
    s += "  <rect x=\"0\" y=\"0\" width=\"" + std::to_string(width_px) + "\" height=\"" + num(std::ceil(total_h)) +
         "\" fill=\"white\"/>\n";
    s += "  <clipPath id=\"" + clip_id + "\"><rect x=\"0\" y=\"0\" width=\"" + std::to_string(width_px) + "\" height=\"" +
         num(draw_h) + "\"/></clipPath>\n";
    // World coordinates, y up: paths hold (x, -y); this maps them onto the pixel frame.
    s += "  <g clip-path=\"url(#" + clip_id + ")\"><g transform=\"matrix(" + num(k) + " 0 0 " + num(k) + " " + num(-lo_[0] * k) +
         " " + num(hi_[1] * k) + ")\">\n";
    s += body_;
    s += "  </g></g>\n";
    s += "  <line x1=\"0\" y1=\"" + num(draw_h) + "\" x2=\"" + std::to_string(width_px) + "\" y2=\"" + num(draw_h) +
         "\" stroke=\"#bbbbbb\" stroke-width=\"1\"/>\n";
    double y = draw_h + row;
    const double x = 16;
    s += "  <text x=\"" + num(x) + "\" y=\"" + num(y) + "\" font-family=\"sans-serif\" font-size=\"" + num(font) +
         "\" font-weight=\"bold\">" + xml_escape(title) + "</text>\n";
    for (const auto& e : legend) {
      y += row;
      const double sw = 36;
      // Legend swatches are in pixels: the entry's stroke and dashes rescaled.
      const Style& st = e.style;
      if (e.band) {
        s += "  <rect x=\"" + num(x) + "\" y=\"" + num(y - 11) + "\" width=\"" + num(sw) + "\" height=\"10\"" +
             style_attrs_scaled(st, 1.0) + "/>\n";
      } else {
        s += "  <path d=\"M" + num(x) + " " + num(y - 5) + " L" + num(x + sw) + " " + num(y - 5) + "\"" +
             style_attrs_scaled(st, 1.0) + "/>\n";
      }
      s += "  <text x=\"" + num(x + sw + 10) + "\" y=\"" + num(y) + "\" font-family=\"sans-serif\" font-size=\"" +
           num(font) + "\">" + xml_escape(e.label) + "</text>\n";
    }
    s += "</svg>\n";
    return s;
  }

  /// Style attributes for a legend swatch: base stroke `px` pixels instead of the world stroke.
  std::string style_attrs_scaled(const Style& s, double px) const {
    std::string a;
    a += " stroke=\"" + (s.stroke.empty() ? std::string("#2f3b48") : s.stroke) + "\"";
    a += " stroke-width=\"" + num(px * s.width * 1.5) + "\"";
    a += " fill=\"" + (s.fill.empty() ? std::string("none") : s.fill) + "\"";
    if (!s.fill.empty()) a += " fill-opacity=\"" + num(s.fill_opacity) + "\"";
    if (!s.dash.empty()) {
      std::istringstream in(s.dash);
      std::string d;
      double v;
      while (in >> v) d += (d.empty() ? "" : " ") + num(v * px * 1.5);
      a += " stroke-dasharray=\"" + d + "\"";
    }
    return a;
  }

 private:
  Vec2 lo_{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  Vec2 hi_{-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  double size_ = 1, stroke_ = 0.01;
  std::string body_;
};

/// The band on the left of an open polyline, `width` wide: the curve forward, the offset back.
Polyline left_band(const Polyline& line, double width) {
  Polyline band = line;
  for (std::size_t k = line.size(); k-- > 0;) {
    const Vec2 a = line[k > 0 ? k - 1 : k], b = line[k + 1 < line.size() ? k + 1 : k];
    double tx = b[0] - a[0], ty = b[1] - a[1];
    const double len = std::hypot(tx, ty);
    if (!(len > 0)) continue;
    band.push_back({line[k][0] - ty / len * width, line[k][1] + tx / len * width});
  }
  return band;
}

Polyline transformed(const Polyline& line, const Configuration& q) {
  const double c = std::cos(q.theta), s = std::sin(q.theta);
  Polyline out;
  out.reserve(line.size());
  for (const auto& p : line) out.push_back({c * p[0] - s * p[1] + q.x, s * p[0] + c * p[1] + q.y});
  return out;
}

std::string outline_path(const std::vector<Polyline>& lines, bool close) {
  std::string d;
  for (const auto& l : lines) {
    const std::string part = SvgCanvas::path_data(l, close);
    if (part.empty()) continue;
    d += (d.empty() ? "" : " ") + part;
  }
  return d;
}

std::string fmt_t(double t) { return fmt_short(t); }

}  // namespace

namespace {

/// The scene drawn on a canvas, its legend and title (render_svg and render_scene_panel).
struct SceneDrawing {
  SvgCanvas canvas;
  std::vector<LegendEntry> legend;
  std::string title;
};

SceneDrawing draw_scene(const Scene& scene, const RenderOptions& options, const SceneOverlay* overlay) {
  SceneDrawing drawing;
  SvgCanvas& canvas = drawing.canvas;
  const Robot& robot = scene.robot;
  const bool implicit = robot.kind == RobotKind::ImplicitBlend || robot.kind == RobotKind::ImplicitVolume;

  // 1. Geometry, in world coordinates.
  std::vector<Polyline> obstacles;
  for (const auto& c : scene.obstacles) obstacles.push_back(sample_curve(c, options.samples_per_piece));

  struct Shape {
    std::vector<Polyline> lines;
    std::string label;
    Style style;
    bool at_config = false;
    Configuration q;
  };
  std::vector<Shape> shapes;
  // Robot slices in its own frame: t = 0, each t_star, t = 1; identical outlines are merged.
  // Order: t = 0, t = 1, then the t_star slices (so that t* = 0 or 1 takes the end's style).
  std::vector<std::pair<double, std::string>> slices{{0.0, "t = 0"}, {1.0, "t = 1"}};
  for (std::size_t i = 0; i < robot.t_star.size(); ++i)
    slices.emplace_back(robot.t_star[i], "t* = " + fmt_t(robot.t_star[i]));
  const char* star_colours[] = {"#2ca02c", "#17becf", "#8c564b", "#bcbd22", "#7f7f7f", "#e377c2"};
  const char* star_dashes[] = {"6 3", "2 2", "8 3 2 3", "4 4", "1 3", "10 4"};
  std::size_t star_index = 0;
  for (std::size_t k = 0; k < slices.size(); ++k) {
    const auto& [t, label] = slices[k];
    std::vector<Polyline> lines = robot_outline(robot, t, options);
    bool merged = false;
    for (auto& s : shapes) {
      if (s.lines == lines) {
        s.label += ", " + label;
        merged = true;
        break;
      }
    }
    if (merged) continue;
    Style st;
    if (k == 0) {
      st = {"#1f77b4", "#1f77b4", 0.12, "", 1.3};
    } else if (k == 1) {
      st = {"#d62728", "#d62728", 0.10, "", 1.3};
    } else {
      const std::size_t c = star_index++ % 6;
      st = {star_colours[c], star_colours[c], 0.08, star_dashes[c], 1.3};
    }
    shapes.push_back({std::move(lines), "robot at " + label, st, false, {}});
  }
  auto add_config = [&](const Configuration& q, const std::string& name, const char* colour) {
    std::vector<Polyline> lines;
    for (const auto& l : robot_outline(robot, q.t, options)) lines.push_back(transformed(l, q));
    shapes.push_back({std::move(lines),
                      name + " (x, y, theta, t) = (" + fmt_short(q.x) + ", " + fmt_short(q.y) + ", " + fmt_short(q.theta) +
                          ", " + fmt_short(q.t) + ")",
                      {colour, colour, 0.18, "", 1.6}, true, q});
  };
  if (scene.start) add_config(*scene.start, "start", "#ff7f0e");
  if (scene.goal) add_config(*scene.goal, "goal", "#9467bd");

  for (const auto& o : obstacles) canvas.include(o);
  for (const auto& s : shapes)
    for (const auto& l : s.lines) canvas.include(l);
  if (overlay != nullptr)
    for (const auto& o : overlay->outlines)
      for (const auto& l : o) canvas.include(l);
  if (implicit) {
    // The box is drawn (dotted) so that it is part of the frame.
    const Polyline box{{robot.box[0].to_double(), robot.box[1].to_double()},
                       {robot.box[2].to_double(), robot.box[1].to_double()},
                       {robot.box[2].to_double(), robot.box[3].to_double()},
                       {robot.box[0].to_double(), robot.box[3].to_double()}};
    canvas.include(box);
  }
  canvas.finish_bounds();
  const auto frame = canvas.frame();

  // 2. Obstacles, solid side shaded.
  std::vector<LegendEntry>& legend = drawing.legend;
  const Style solid{"#2f3b48", "#8a96a3", 0.55, "", 1.0};
  bool have_blob = false, have_wall = false, have_open = false;
  for (std::size_t i = 0; i < scene.obstacles.size(); ++i) {
    const auto& c = scene.obstacles[i];
    const Polyline& line = obstacles[i];
    if (c.closed() && c.signed_area() > 0) {
      canvas.path(SvgCanvas::path_data(line, true), solid);
      have_blob = true;
    } else if (c.closed()) {
      // A wall: shade the outside, i.e. a rectangle covering the drawing with the curve as a hole.
      const double pad = canvas.size();
      const Polyline rect{{frame[0] - pad, frame[1] - pad}, {frame[2] + pad, frame[1] - pad},
                          {frame[2] + pad, frame[3] + pad}, {frame[0] - pad, frame[3] + pad}};
      Style fill_only = solid;
      fill_only.stroke.clear();
      canvas.path(SvgCanvas::path_data(rect, true) + " " + SvgCanvas::path_data(line, true), fill_only,
                  " fill-rule=\"evenodd\"");
      Style edge = solid;
      edge.fill.clear();
      canvas.path(SvgCanvas::path_data(line, true), edge);
      have_wall = true;
    } else {
      Style band = solid;
      band.stroke.clear();
      band.fill_opacity = 0.45;
      canvas.path(SvgCanvas::path_data(left_band(line, 0.03 * canvas.size()), true), band);
      Style edge = solid;
      edge.fill.clear();
      canvas.path(SvgCanvas::path_data(line, false), edge);
      have_open = true;
    }
    canvas.arrow(line, 0.37, "#2f3b48");
  }
  if (have_blob) legend.push_back({"obstacle, closed CCW (solid inside)", solid, true});
  if (have_wall) legend.push_back({"obstacle, closed CW: wall (solid outside)", solid, true});
  if (have_open) legend.push_back({"obstacle, open curve (solid on its left)", solid, true});

  // 3. The implicit robot's box, then the robot shapes.
  if (implicit) {
    const Polyline box{{robot.box[0].to_double(), robot.box[1].to_double()},
                       {robot.box[2].to_double(), robot.box[1].to_double()},
                       {robot.box[2].to_double(), robot.box[3].to_double()},
                       {robot.box[0].to_double(), robot.box[3].to_double()}};
    const Style box_style{"#999999", "", 0, "1 3", 0.8};
    canvas.path(SvgCanvas::path_data(box, true), box_style);
    legend.push_back({"implicit robot's box (V > 0 on it, certified)", box_style, false});
  }
  // The overlay (faint, no fill) under the robot shapes.
  if (overlay != nullptr && !overlay->outlines.empty()) {
    const Style faint{"#3b7dd8", "", 0, "", 0.7};
    for (const auto& o : overlay->outlines) canvas.path(outline_path(o, true), faint, " stroke-opacity=\"0.45\"");
    legend.push_back({overlay->label, faint, false});
  }
  for (const auto& s : shapes) {
    canvas.path(outline_path(s.lines, true), s.style, " fill-rule=\"evenodd\"");
    if (!implicit)
      for (const auto& l : s.lines) canvas.arrow(l, 0.12, s.style.stroke);
    if (s.at_config) canvas.cross({s.q.x, s.q.y}, s.style.stroke);
    legend.push_back({s.label, s.style, false});
  }

  std::string title = "kcontact scene";
  if (!scene.source.empty()) {
    const auto slash = scene.source.find_last_of('/');
    title += ": " + (slash == std::string::npos ? scene.source : scene.source.substr(slash + 1));
  }
  title += " (robot: " + std::string(to_string(robot.kind)) + ")";
  drawing.title = std::move(title);
  return drawing;
}

}  // namespace

std::string render_svg(const Scene& scene, const RenderOptions& options) {
  const SceneDrawing d = draw_scene(scene, options, nullptr);
  return d.canvas.document(d.title, d.legend, options.width_px);
}

SvgPanel render_scene_panel(const Scene& scene, const RenderOptions& options, const SceneOverlay& overlay,
                            const std::string& id_prefix, double x, double y) {
  const SceneDrawing d = draw_scene(scene, options, &overlay);
  SvgPanel panel;
  panel.element = d.canvas.element(d.title, d.legend, options.width_px,
                                   "x=\"" + num(x) + "\" y=\"" + num(y) + "\"", id_prefix + "frame");
  panel.width = options.width_px;
  panel.height = d.canvas.pixel_height(d.legend, options.width_px);
  return panel;
}

}  // namespace kc
