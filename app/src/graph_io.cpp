// kcontact-graph/1, kcontact-stats/1 and the graph SVG (see graph_io.hpp).
#include "kcontact/app/graph_io.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <utility>
#include <vector>

namespace kc {

namespace {

// Keys stay in the order of the contract (format first), as in system_io.cpp.
using ojson = nlohmann::ordered_json;

std::string dump(const ojson& j, bool pretty) {
  // Reasons and notes come from the solver and the scene; never let a stray byte abort the write.
  return j.dump(pretty ? 2 : -1, ' ', false, ojson::error_handler_t::replace) + "\n";
}

ojson q_json(const std::array<double, 4>& q) { return ojson::array({q[0], q[1], q[2], q[3]}); }

/// [[u, obstacle, v], ...]; for an implicit robot (no u) [[[X, Y], obstacle, v], ...] with the
/// contact's robot point in the robot's frame.
ojson contacts_json(const GraphSample& s) {
  ojson a = ojson::array();
  for (std::size_t i = 0; i < s.contacts.size(); ++i) {
    const GraphContact& c = s.contacts[i];
    if (i < s.robot_points.size())
      a.push_back(ojson::array({ojson::array({s.robot_points[i][0], s.robot_points[i][1]}), c.obstacle, c.v}));
    else
      a.push_back(ojson::array({c.u, c.obstacle, c.v}));
  }
  return a;
}

}  // namespace

std::string graph_to_json(const RigidGraph& g, const std::string& scene, std::optional<double> t_star, bool pretty) {
  ojson out;
  out["format"] = "kcontact-graph/1";
  out["status"] = g.status;
  if (!scene.empty()) out["scene"] = scene;
  if (t_star) out["t_star"] = *t_star;
  ojson vertices = ojson::array();
  for (const GraphVertex& v : g.vertices) {
    vertices.push_back({{"id", v.id},
                        {"kind", to_string(v.kind)},
                        {"q", q_json(v.at.q)},
                        {"contacts", contacts_json(v.at)},
                        {"certified", v.certified},
                        {"reason", v.reason}});
    if (!v.placement.empty()) vertices.back()["placement"] = v.placement;
  }
  out["vertices"] = std::move(vertices);
  ojson edges = ojson::array();
  for (const GraphEdge& e : g.edges) {
    ojson samples = ojson::array();
    for (const GraphSample& s : e.samples) samples.push_back({{"q", q_json(s.q)}, {"contacts", contacts_json(s)}});
    edges.push_back({{"id", e.id},
                     {"from", e.from},
                     {"to", e.to},
                     {"kind", "2-contact"},
                     {"closed", e.closed},
                     {"samples", std::move(samples)},
                     {"length", e.length},
                     {"certified", e.certified},
                     {"topology_certified", e.topology_certified},
                     {"free_status", e.free_status},
                     {"reason", e.reason}});
    if (!e.placement.empty()) {
      ojson checks = ojson::array();
      for (const auto& c : e.placement) checks.push_back({{"sample", c.sample}, {"status", c.status}, {"reason", c.reason}});
      edges.back()["placement"] = std::move(checks);
    }
  }
  out["edges"] = std::move(edges);
  out["notes"] = g.notes;
  return dump(out, pretty);
}

std::string graph_stats_to_json(const RigidGraph& g, double seconds_total, long peak_rss_kb, const std::string& scene,
                                std::optional<double> t_star, bool pretty) {
  const RigidGraphStats& s = g.stats;
  ojson out;
  out["format"] = "kcontact-stats/1";
  out["scene"] = scene;
  if (t_star) out["t_star"] = *t_star;
  out["status"] = g.status;
  out["seconds"] = {{"build", s.seconds_build},
                    {"solve", s.seconds_solve},
                    {"assemble", s.seconds_assemble},
                    {"free", s.seconds_free},
                    {"certify", s.seconds_certify},
                    {"prune", s.seconds_prune},
                    {"band", s.seconds_band},
                    {"edges", s.seconds_edges},
                    {"total", seconds_total}};
  out["peak_memory_kb"] = peak_rss_kb >= 0 ? ojson(peak_rss_kb) : ojson(nullptr);
  out["boxes"] = s.boxes;
  out["work"] = s.work;
  out["boxes_excluded_region"] = s.boxes_excluded_region;
  out["no_loop_polynomial"] = {{"tried", s.no_loop_polys_tried}, {"proved", s.no_loop_polys_proved}};
  out["no_loop_hull"] = {{"tried", s.no_loop_hulls_tried}, {"proved", s.no_loop_hulls_proved}};
  out["krawczyk_polynomial"] = {{"tried", s.krawczyk_polys_tried}, {"decided", s.krawczyk_polys_decided}};
  out["tuples"] = {{"total", s.tuples_total},
                   {"pruned", s.tuples_pruned},
                   {"solved", s.tuples_solved},
                   {"proved_empty", s.tuples_proved_empty},
                   {"pruned_certified", s.tuples_pruned_certified},
                   {"degenerate", s.tuples_degenerate}};
  out["solver_edges"] = s.solver_edges;
  out["three_contacts_proved"] = s.three_contacts;
  out["placement_checks"] = s.placement_checks;
  out["placement_collisions"] = s.placement_collisions;
  out["edges_trimmed"] = s.edges_trimmed;
  out["edge_free_status"] = {{"segments", s.edge_segments},
                             {"segments_proved", s.edge_segments_proved},
                             {"edges_certified", s.edges_free_certified},
                             {"seconds", s.seconds_edges}};
  out["diagonal_band"] = {{"curvature_contacts", s.curvature_contacts},
                          {"curvature_undecided", s.curvature_undecided},
                          {"band_edges", s.band_edges},
                          {"band_edges_topology_certified", s.band_edges_certified},
                          {"band_solver_boxes", s.band_boxes},
                          {"margins_unjoined", s.margins_unjoined},
                          {"sweep_tuples", s.sweep_tuples},
                          {"sweep_unbuilt", s.sweep_unbuilt},
                          {"sweep_solver_boxes", s.sweep_boxes}};
  out["vertices"] = g.vertices.size();
  std::map<std::string, std::size_t> by_kind;
  for (const GraphVertex& v : g.vertices) ++by_kind[to_string(v.kind)];
  ojson kinds = ojson::object();
  for (const auto& kv : by_kind) kinds[kv.first] = kv.second;
  out["vertices_by_kind"] = std::move(kinds);
  std::size_t topo = 0, cert = 0;
  for (const GraphEdge& e : g.edges) {
    topo += e.topology_certified ? 1 : 0;
    cert += e.certified ? 1 : 0;
  }
  out["edges"] = g.edges.size();
  out["edges_topology_certified"] = topo;
  out["edges_certified"] = cert;
  out["certified_length"] = s.certified_length;
  out["total_length"] = s.total_length;
  // No fraction of nothing: an empty graph writes null rather than a made-up 0 or 1.
  out["certified_length_fraction"] = s.total_length > 0 ? ojson(s.certified_length / s.total_length) : ojson(nullptr);
  ojson dom = ojson::object();
  for (std::size_t k = 0; k < 5; ++k) dom[s.unknown_names[k]] = s.examined_domain[k];
  out["examined_domain"] = std::move(dom);
  return dump(out, pretty);
}

// ---- SVG ------------------------------------------------------------------------------------

namespace {

std::string px(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", std::abs(v) < 1e-9 ? 0.0 : v);
  return buf;
}

std::string fmt_g(double v, int digits) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

/// theta wrapped into [-pi, pi] (drawing only).
double wrap_theta(double theta) {
  const double two_pi = 2 * std::numbers::pi;
  return theta - two_pi * std::round(theta / two_pi);
}

struct AxisRange {
  double lo = -1, hi = 1;
};

/// Tick positions covering [lo, hi] with a 1-2-5 step (about `target` of them) and the number of
/// decimals that tells neighbouring ticks apart.
std::pair<std::vector<double>, int> nice_ticks(const AxisRange& r, int target) {
  const double span = r.hi - r.lo;
  if (!(span > 0) || !std::isfinite(span)) return {{r.lo}, 3};
  const double raw = span / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = 10 * mag;
  for (double m : {1.0, 2.0, 5.0})
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  std::vector<double> ticks;
  for (double k = std::ceil(r.lo / step); k * step <= r.hi + 1e-9 * span && ticks.size() < 50; k += 1) {
    const double t = k * step;
    ticks.push_back(std::abs(t) < 1e-12 * span ? 0.0 : t);
  }
  const int decimals = std::clamp(static_cast<int>(-std::floor(std::log10(step) + 1e-9)), 0, 12);
  return {ticks, decimals};
}

std::string tick_label(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

/// The data range of one coordinate over every vertex and sample, padded; `fallback` when empty.
AxisRange data_range(const RigidGraph& g, int coord, const AxisRange& fallback) {
  double lo = INFINITY, hi = -INFINITY;
  auto take = [&](const std::array<double, 4>& q) {
    const double v = q[static_cast<std::size_t>(coord)];
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  };
  for (const auto& v : g.vertices) take(v.at.q);
  for (const auto& e : g.edges)
    for (const auto& s : e.samples) take(s.q);
  if (!(lo <= hi)) return fallback;
  const double span = hi - lo;
  const double pad = span > 0 ? 0.06 * span : std::max(0.5, 0.1 * std::abs(lo));
  return {lo - pad, hi + pad};
}

struct MarkerStyle {
  std::string label, colour;
  char shape;  ///< 's' square, 't' triangle, 'd' diamond, 'c' circle, 'x' cross
  bool filled;
  double size;
};

/// Markers by vertex kind. Penetration vertices (where the free part ends at a 3-contact-like
/// configuration) get the most visible marker: they are what the deformable stage will start from.
MarkerStyle marker_of(GraphVertexKind k) {
  switch (k) {
    case GraphVertexKind::ObstacleEnd: return {"a contact reaches an end of an open obstacle", "#555555", 's', true, 4};
    case GraphVertexKind::ThreeContact: return {"3-contact: a third contact ends the free part (root proved)", "#d62728", 't', true, 7};
    case GraphVertexKind::Penetration: return {"the free part ends (penetration, located to the sampling step)", "#ff9896", 't', true, 6};
    case GraphVertexKind::DiagonalMargin: return {"the contacts come within the diagonal margin", "#ff7f0e", 'd', true, 5};
    case GraphVertexKind::CurvatureContact: return {"order-4 curvature contact (the two contacts merge)", "#2ca02c", 'd', true, 6};
    case GraphVertexKind::Singular: return {"possible singular point (uncertified)", "#9467bd", 'c', false, 5};
    case GraphVertexKind::Unresolved: return {"a small box the solver could not decide", "#000000", 'x', false, 5};
    case GraphVertexKind::Budget: return {"a limit stopped the solve here", "#8c564b", 's', false, 5};
    case GraphVertexKind::Degenerate: return {"a 2-dimensional part of the solution set", "#e377c2", 'c', true, 5.5};
    case GraphVertexKind::Loop: return {"point of a closed loop", "#1f77b4", 'c', true, 3};
  }
  return {"other", "#7f7f7f", 'c', true, 4};
}

constexpr GraphVertexKind kAllKinds[] = {
    GraphVertexKind::ThreeContact, GraphVertexKind::Penetration, GraphVertexKind::ObstacleEnd, GraphVertexKind::DiagonalMargin,
    GraphVertexKind::CurvatureContact,
    GraphVertexKind::Singular,    GraphVertexKind::Unresolved,  GraphVertexKind::Budget,
    GraphVertexKind::Degenerate,  GraphVertexKind::Loop};

std::string marker(double x, double y, const MarkerStyle& m, const std::string& cls) {
  const double r = m.size;
  const std::string paint = m.filled ? "fill=\"" + m.colour + "\" stroke=\"#222222\" stroke-width=\"0.8\""
                                     : "fill=\"white\" stroke=\"" + m.colour + "\" stroke-width=\"1.6\"";
  const std::string c = " class=\"" + cls + "\" ";
  switch (m.shape) {
    case 's':
      return "<rect" + c + "x=\"" + px(x - r) + "\" y=\"" + px(y - r) + "\" width=\"" + px(2 * r) + "\" height=\"" +
             px(2 * r) + "\" " + paint + "/>";
    case 't':
      return "<path" + c + "d=\"M" + px(x) + " " + px(y - 1.2 * r) + " L" + px(x + r) + " " + px(y + 0.8 * r) + " L" +
             px(x - r) + " " + px(y + 0.8 * r) + " Z\" " + paint + "/>";
    case 'd':
      return "<path" + c + "d=\"M" + px(x) + " " + px(y - r) + " L" + px(x + r) + " " + px(y) + " L" + px(x) + " " +
             px(y + r) + " L" + px(x - r) + " " + px(y) + " Z\" " + paint + "/>";
    case 'x':
      return "<path" + c + "d=\"M" + px(x - r) + " " + px(y - r) + " L" + px(x + r) + " " + px(y + r) + " M" + px(x - r) +
             " " + px(y + r) + " L" + px(x + r) + " " + px(y - r) + "\" fill=\"none\" stroke=\"" + m.colour +
             "\" stroke-width=\"1.8\"/>";
    default:
      return "<circle" + c + "cx=\"" + px(x) + "\" cy=\"" + px(y) + "\" r=\"" + px(r) + "\" " + paint + "/>";
  }
}

std::string text(double x, double y, const std::string& s, int size, const std::string& extra = "") {
  return "<text x=\"" + px(x) + "\" y=\"" + px(y) + "\" font-family=\"sans-serif\" font-size=\"" +
         std::to_string(size) + "\"" + extra + ">" + xml_escape(s) + "</text>";
}

struct EdgeStyle {
  std::string colour, dash;
};
const EdgeStyle kCertifiedEdge{"#1f4e9c", ""};
const EdgeStyle kUncertifiedEdge{"#d9480f", "6 4"};

/// One C-space projection: (x, y) or (x, theta). Returns a <g> at (x_off, y_off) and its height.
std::pair<std::string, double> cspace_panel(const RigidGraph& g, bool theta_axis, const AxisRange& xr, const AxisRange& yr,
                                            double width, double x_off, double y_off, const std::string& id) {
  const double left = 64, right = 20, top = 16;
  const double pw = std::max(width - left - right, 50.0), ph = pw;
  auto X = [&](double x) { return left + (x - xr.lo) / (xr.hi - xr.lo) * pw; };
  auto Y = [&](double y) { return top + ph - (y - yr.lo) / (yr.hi - yr.lo) * ph; };
  auto yval = [&](const std::array<double, 4>& q) { return theta_axis ? wrap_theta(q[2]) : q[1]; };
  std::string s;
  s += "<g id=\"" + id + "\" transform=\"translate(" + px(x_off) + " " + px(y_off) + ")\">\n";
  s += "  <clipPath id=\"" + id + "-plot\"><rect x=\"" + px(left) + "\" y=\"" + px(top) + "\" width=\"" + px(pw) +
       "\" height=\"" + px(ph) + "\"/></clipPath>\n";
  s += "  <rect x=\"" + px(left) + "\" y=\"" + px(top) + "\" width=\"" + px(pw) + "\" height=\"" + px(ph) +
       "\" fill=\"#fbfbfb\" stroke=\"#444444\" stroke-width=\"1\"/>\n";

  // Axes: ticks, grid lines, labels.
  const auto [xticks, xdec] = nice_ticks(xr, 6);
  for (double t : xticks) {
    const double x = X(t);
    s += "  <line x1=\"" + px(x) + "\" y1=\"" + px(top) + "\" x2=\"" + px(x) + "\" y2=\"" + px(top + ph) +
         "\" stroke=\"#e4e4e4\" stroke-width=\"1\"/>\n";
    s += "  <line x1=\"" + px(x) + "\" y1=\"" + px(top + ph) + "\" x2=\"" + px(x) + "\" y2=\"" + px(top + ph + 5) +
         "\" stroke=\"#444444\" stroke-width=\"1\"/>\n";
    s += "  " + text(x, top + ph + 18, tick_label(t, xdec), 11, " text-anchor=\"middle\"") + "\n";
  }
  std::vector<std::pair<double, std::string>> yticks;
  if (theta_axis) {
    yticks = {{-std::numbers::pi, "-\xCF\x80"}, {-std::numbers::pi / 2, "-\xCF\x80/2"}, {0.0, "0"},
              {std::numbers::pi / 2, "\xCF\x80/2"}, {std::numbers::pi, "\xCF\x80"}};
  } else {
    const auto [t, dec] = nice_ticks(yr, 6);
    for (double v : t) yticks.emplace_back(v, tick_label(v, dec));
  }
  for (const auto& [v, label] : yticks) {
    const double y = Y(v);
    s += "  <line x1=\"" + px(left) + "\" y1=\"" + px(y) + "\" x2=\"" + px(left + pw) + "\" y2=\"" + px(y) +
         "\" stroke=\"#e4e4e4\" stroke-width=\"1\"/>\n";
    s += "  <line x1=\"" + px(left - 5) + "\" y1=\"" + px(y) + "\" x2=\"" + px(left) + "\" y2=\"" + px(y) +
         "\" stroke=\"#444444\" stroke-width=\"1\"/>\n";
    s += "  " + text(left - 8, y + 4, label, 11, " text-anchor=\"end\"") + "\n";
  }
  s += "  " + text(left + pw / 2, top + ph + 36, "x", 13, " text-anchor=\"middle\" font-style=\"italic\"") + "\n";
  const std::string yname = theta_axis ? "\xCE\xB8 (rad, wrapped)" : "y";
  s += "  " +
       text(16, top + ph / 2, yname, 13,
            " text-anchor=\"middle\" font-style=\"italic\" transform=\"rotate(-90 16 " + px(top + ph / 2) + ")\"") +
       "\n";

  // Edges, then vertices on top, clipped to the plot.
  s += "  <g clip-path=\"url(#" + id + "-plot)\">\n";
  for (const GraphEdge& e : g.edges) {
    std::string d;
    double prev = 0;
    bool first = true;
    for (const GraphSample& smp : e.samples) {
      const double xv = smp.q[0], yv = yval(smp.q);
      if (!std::isfinite(xv) || !std::isfinite(yv)) continue;
      // Break the line where the wrapped theta jumps across +-pi.
      const bool jump = theta_axis && !first && std::abs(yv - prev) > std::numbers::pi;
      d += (first || jump ? (first ? "M" : " M") : " L") + px(X(xv)) + " " + px(Y(yv));
      prev = yv;
      first = false;
    }
    const EdgeStyle& st = e.topology_certified ? kCertifiedEdge : kUncertifiedEdge;
    if (d.empty()) d = "M0 0";  // an edge without samples still gets its element (nothing visible)
    s += "    <path class=\"edge " + std::string(e.topology_certified ? "topology-certified" : "topology-uncertified") +
         "\" data-edge=\"" + std::to_string(e.id) + "\" d=\"" + d + "\" fill=\"none\" stroke=\"" + st.colour +
         "\" stroke-width=\"1.6\" stroke-linejoin=\"round\" stroke-linecap=\"round\"" +
         (st.dash.empty() ? "" : " stroke-dasharray=\"" + st.dash + "\"") + "/>\n";
  }
  for (const GraphVertex& v : g.vertices) {
    const double xv = v.at.q[0], yv = yval(v.at.q);
    if (!std::isfinite(xv) || !std::isfinite(yv)) continue;
    s += "    " + marker(X(xv), Y(yv), marker_of(v.kind), std::string("vertex ") + to_string(v.kind)) + "\n";
  }
  s += "  </g>\n";
  if (g.vertices.empty() && g.edges.empty())
    s += "  " + text(left + pw / 2, top + ph / 2, "empty graph: no vertices, no edges", 14,
                     " text-anchor=\"middle\" fill=\"#777777\"") +
         "\n";

  // Legend: both edge styles, then the vertex kinds present.
  double y = top + ph + 62;
  auto edge_entry = [&](const EdgeStyle& st, const std::string& label) {
    s += "  <path d=\"M" + px(left) + " " + px(y - 4) + " L" + px(left + 36) + " " + px(y - 4) + "\" stroke=\"" + st.colour +
         "\" stroke-width=\"1.6\"" + (st.dash.empty() ? "" : " stroke-dasharray=\"" + st.dash + "\"") + "/>\n";
    s += "  " + text(left + 46, y, label, 12) + "\n";
    y += 20;
  };
  edge_entry(kCertifiedEdge, "2-contact edge, topology certified (free status sampled)");
  edge_entry(kUncertifiedEdge, "2-contact edge, topology not certified");
  for (GraphVertexKind k : kAllKinds) {
    const bool present =
        std::any_of(g.vertices.begin(), g.vertices.end(), [k](const GraphVertex& v) { return v.kind == k; });
    if (!present) continue;
    const MarkerStyle m = marker_of(k);
    s += "  " + marker(left + 18, y - 4, m, "legend") + "\n";
    s += "  " + text(left + 46, y, std::string(to_string(k)) + ": " + m.label, 12) + "\n";
    y += 20;
  }
  s += "</g>\n";
  return {s, y + 4};
}

std::array<double, 4> outline_transform(const std::array<double, 4>& q) {
  return {std::cos(q[2]), std::sin(q[2]), q[0], q[1]};
}

}  // namespace

std::string graph_to_svg(const Scene& scene, const RigidGraph& g, const RenderOptions& options,
                         std::optional<double> t_star) {
  const double width = std::max(options.width_px, 100);
  const double gap = 24, header = 34, heading = 26;

  // (a) the robot at the middle sample of (at most kMaxDrawnPlacements) edges; one outline per
  // distinct t (all equal within a slice).
  SceneOverlay overlay;
  std::map<double, std::vector<Polyline>> outline_at;
  const std::size_t n = g.edges.size();
  const std::size_t drawn = std::min<std::size_t>(n, kMaxDrawnPlacements);
  for (std::size_t i = 0; i < drawn; ++i) {
    const GraphEdge& e = g.edges[n <= kMaxDrawnPlacements ? i : i * n / drawn];
    if (e.samples.empty()) continue;
    const auto& q = e.samples[e.samples.size() / 2].q;
    if (!std::isfinite(q[0]) || !std::isfinite(q[1]) || !std::isfinite(q[2]) || !std::isfinite(q[3])) continue;
    auto it = outline_at.find(q[3]);
    if (it == outline_at.end()) it = outline_at.emplace(q[3], robot_outline(scene.robot, q[3], options)).first;
    const auto [c, sn, tx, ty] = outline_transform(q);
    std::vector<Polyline> placed;
    for (const Polyline& line : it->second) {
      Polyline p;
      p.reserve(line.size());
      for (const Vec2& a : line) p.push_back({c * a[0] - sn * a[1] + tx, sn * a[0] + c * a[1] + ty});
      placed.push_back(std::move(p));
    }
    overlay.outlines.push_back(std::move(placed));
  }
  overlay.label = "robot at the middle sample of " + std::to_string(overlay.outlines.size()) +
                  (overlay.outlines.size() == n ? " edge(s)" : " of " + std::to_string(n) + " edges");
  const double body_top = header + heading;
  const SvgPanel a = render_scene_panel(scene, options, overlay, "panel-a-", 0, body_top);

  // (b), (c): a common x range; (x, y) with equal scales (the plot is square).
  // An empty graph is drawn over the obstacles' extent, so that its axes still mean something.
  AxisRange scene_x{INFINITY, -INFINITY}, scene_y{INFINITY, -INFINITY};
  for (const NurbsCurve& o : scene.obstacles)
    for (const Vec2& p : sample_curve(o, 8)) {
      if (!std::isfinite(p[0]) || !std::isfinite(p[1])) continue;
      scene_x = {std::min(scene_x.lo, p[0]), std::max(scene_x.hi, p[0])};
      scene_y = {std::min(scene_y.lo, p[1]), std::max(scene_y.hi, p[1])};
    }
  if (!(scene_x.lo <= scene_x.hi)) scene_x = scene_y = AxisRange{};
  const double pad = 0.06 * std::max(scene_x.hi - scene_x.lo, scene_y.hi - scene_y.lo);
  scene_x = {scene_x.lo - pad, scene_x.hi + pad};
  scene_y = {scene_y.lo - pad, scene_y.hi + pad};
  AxisRange xr = data_range(g, 0, scene_x), yr = data_range(g, 1, scene_y);
  double span = std::max(xr.hi - xr.lo, yr.hi - yr.lo);
  if (!(span > 0) || !std::isfinite(span)) span = 2;
  const double cx = 0.5 * (xr.lo + xr.hi), cy = 0.5 * (yr.lo + yr.hi);
  xr = {cx - span / 2, cx + span / 2};
  yr = {cy - span / 2, cy + span / 2};
  const AxisRange theta_range{-std::numbers::pi, std::numbers::pi};
  const auto [b, hb] = cspace_panel(g, false, xr, yr, width, width + gap, body_top, "panel-b");
  const auto [c, hc] = cspace_panel(g, true, xr, theta_range, width, 2 * (width + gap), body_top, "panel-c");

  const double total_w = 3 * width + 2 * gap;
  const double total_h = std::ceil(body_top + std::max({a.height, hb, hc}) + 10);
  std::size_t topo = 0;
  for (const auto& e : g.edges) topo += e.topology_certified ? 1 : 0;
  std::string name = scene.source;
  if (const auto slash = name.find_last_of('/'); slash != std::string::npos) name = name.substr(slash + 1);
  std::string title = "kcontact graph" + (name.empty() ? std::string() : ": " + name);
  if (t_star) title += ", t* = " + fmt_g(*t_star, 6);
  title += "; status " + g.status + ", " + std::to_string(g.vertices.size()) + " vertices, " +
           std::to_string(g.edges.size()) + " edges (" + std::to_string(topo) +
           " with certified topology); free status sampled, not certified";

  std::string s;
  s += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  s += "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" + px(total_w) + "\" height=\"" +
       px(total_h) + "\" viewBox=\"0 0 " + px(total_w) + " " + px(total_h) + "\">\n";
  s += "<title>" + xml_escape(title) + "</title>\n";
  s += "<rect x=\"0\" y=\"0\" width=\"" + px(total_w) + "\" height=\"" + px(total_h) + "\" fill=\"white\"/>\n";
  s += text(12, 22, title, 15, " font-weight=\"bold\"") + "\n";
  const double hy = header + 18;
  s += text(12, hy, "(a) scene and the robot at edge samples", 14, " font-weight=\"bold\" class=\"panel-title\"") + "\n";
  s += text(width + gap + 12, hy, "(b) C-space graph projected on (x, y)", 14,
            " font-weight=\"bold\" class=\"panel-title\"") +
       "\n";
  s += text(2 * (width + gap) + 12, hy, "(c) C-space graph projected on (x, \xCE\xB8)", 14,
            " font-weight=\"bold\" class=\"panel-title\"") +
       "\n";
  s += a.element;
  s += b;
  s += c;
  s += "</svg>\n";
  return s;
}

}  // namespace kc
