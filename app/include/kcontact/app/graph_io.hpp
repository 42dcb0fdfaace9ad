#pragma once
// Output of `kcontact graph`: the motion graph as `kcontact-graph/1`, its statistics as
// `kcontact-stats/1` (DESIGN.md section 6; contracts) and an SVG picture for people.
//
// Doubles go out as JSON numbers that read back to the same double (nlohmann prints the shortest
// such decimal, at most 17 significant digits); a non-finite value, which the graph never should
// hold, would be written as null. Flags are copied from the graph as they are: nothing here makes
// a claim the graph does not make (see rigid_graph.hpp for what is certified and what is sampled).
#include <optional>
#include <string>

#include "kcontact/app/render.hpp"
#include "kcontact/app/scene.hpp"
#include "kcontact/graph/rigid_graph.hpp"

namespace kc {

/// `kcontact-graph/1`:
///   {"format": "kcontact-graph/1", "status", "scene" (when given), "t_star" (when given),
///    "vertices": [{"id", "kind", "q": [x, y, theta, t], "contacts": [[u, obstacle, v], ...],
///                  "certified", "reason"}],
///    "edges": [{"id", "from", "to", "kind": "2-contact", "closed", "samples": [{"q", "contacts"}],
///               "length", "certified", "topology_certified", "free_status", "reason"}],
///    "notes": [text, ...]}
/// Keys in that order; "reason" is always present ("" when there is nothing to say).
std::string graph_to_json(const RigidGraph& graph, const std::string& scene = "",
                          std::optional<double> t_star = std::nullopt, bool pretty = true);

/// `kcontact-stats/1`:
///   {"format": "kcontact-stats/1", "scene", "t_star" (when given), "status",
///    "seconds": {"build", "solve", "assemble", "free", "total"}, "peak_memory_kb",
///    "boxes", "tuples": {"total", "pruned", "solved", "degenerate"}, "solver_edges",
///    "vertices": {"total", KIND: count, ...}, "edges": {"total", "topology_certified", "certified"},
///    "certified_length", "total_length", "certified_length_fraction",
///    "examined_domain": {"u1", "v1", "u2", "v2", "s"}}
/// `seconds_total` is the caller's wall time of the graph build, `peak_rss_kb` the process's
/// peak resident set (getrusage), negative when unknown (then written as null).
std::string graph_stats_to_json(const RigidGraph& graph, double seconds_total, long peak_rss_kb,
                                const std::string& scene, std::optional<double> t_star = std::nullopt,
                                bool pretty = true);

/// One SVG document, three panels side by side, each options.width_px wide:
///   (a) the scene as render_svg draws it, plus the robot (faint) at the middle sample of edges
///       (at most kMaxDrawnPlacements of them, spread over the edge list);
///   (b) the graph projected on (x, y), equal scales; (c) on (x, theta), theta wrapped into
///       [-pi, pi] (an edge that crosses theta = +-pi is drawn in pieces, still as one <path>).
/// Edges: one <path class="edge ..." data-edge="ID"> per edge and C-space panel, solid when the
/// topology is certified, dashed otherwise; vertices: markers by kind (class "vertex KIND"), with
/// a legend; axes with tick labels. An empty graph gives the scene panel and two empty plots over
/// the obstacles' extent. Drawing only: double arithmetic, no claims.
inline constexpr int kMaxDrawnPlacements = 60;
std::string graph_to_svg(const Scene& scene, const RigidGraph& graph, const RenderOptions& options = {},
                         std::optional<double> t_star = std::nullopt);

}  // namespace kc
