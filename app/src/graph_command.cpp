#include "kcontact/app/graph_command.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <ostream>
#include <sstream>
#include <system_error>
#include <vector>

#include "kcontact/app/graph_io.hpp"
#include "kcontact/app/scene.hpp"
#include "kcontact/kernel/error.hpp"

namespace kc {

namespace {

/// Peak resident set of this process in kB (Linux reports ru_maxrss in kB), -1 if unknown.
long peak_rss_kb() {
  rusage u{};
  if (getrusage(RUSAGE_SELF, &u) != 0) return -1;
  return u.ru_maxrss;
}

bool write_file(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) return false;
  f << text;
  f.close();
  return static_cast<bool>(f);
}

/// The three output files of one slice.
struct SlicePaths {
  std::string graph, stats, svg;
};

std::string fmt(double v, int digits) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

/// The summary lines of one slice.
std::string slice_summary(const RigidGraph& g, double seconds, long rss_kb) {
  std::ostringstream os;
  if (g.status == "budget") {
    os << "  status: partial (budget): a limit stopped the build; what is listed is as flagged, but parts of the "
          "graph may be missing\n";
  } else {
    os << "  status: " << g.status << "\n";
  }
  std::map<std::string, std::size_t> kinds;
  for (const auto& v : g.vertices) ++kinds[to_string(v.kind)];
  os << "  vertices: " << g.vertices.size();
  if (!kinds.empty()) {
    os << " (";
    bool first = true;
    for (const auto& kv : kinds) {
      os << (first ? "" : ", ") << kv.first << " " << kv.second;
      first = false;
    }
    os << ")";
  }
  os << "\n";
  std::size_t topo = 0, cert = 0;
  for (const auto& e : g.edges) {
    topo += e.topology_certified ? 1 : 0;
    cert += e.certified ? 1 : 0;
  }
  os << "  edges: " << g.edges.size() << " (" << topo << " with certified topology, " << cert
     << " certified: free status proved along the whole edge; the others' free status is sampled)\n";
  const RigidGraphStats& s = g.stats;
  if (s.total_length > 0) {
    os << "  certified topology: " << fmt(100 * s.certified_length / s.total_length, 4) << "% of the length "
       << fmt(s.total_length, 6) << "\n";
  } else {
    os << "  certified topology: no curve length\n";
  }
  os << "  seconds: " << fmt(seconds, 4) << " (build " << fmt(s.seconds_build, 3) << ", solve "
     << fmt(s.seconds_solve, 3) << ", assemble " << fmt(s.seconds_assemble, 3) << ", free " << fmt(s.seconds_free, 3) << ", certify " << fmt(s.seconds_certify, 3)
     << ", edge proofs " << fmt(s.seconds_edges, 3) << "); boxes " << s.boxes;
  if (rss_kb >= 0) os << "; peak memory " << rss_kb << " kB";
  os << "\n";
  if (s.placement_checks > 0) {
    std::size_t contact = 0, certified3 = 0;
    for (const auto& e : g.edges)
      for (const auto& c : e.placement) contact += c.status == "contact" ? 1 : 0;
    for (const auto& v : g.vertices) certified3 += v.kind == GraphVertexKind::ThreeContact && v.certified ? 1 : 0;
    os << "  certified placement checks: " << s.placement_checks << " (edge samples contact-only: " << contact
       << "; 3-contact vertices certified: " << certified3 << "; collisions proved: " << s.placement_collisions << ")\n";
  }
  if (!g.notes.empty()) {
    os << "  notes: " << g.notes.size() << " (all in the graph file)\n";
    const std::size_t shown = std::min<std::size_t>(g.notes.size(), 5);
    for (std::size_t i = 0; i < shown; ++i) os << "    " << g.notes[i] << "\n";
    if (shown < g.notes.size()) os << "    ...\n";
  }
  return os.str();
}

}  // namespace

int run_graph_command(const GraphCommandOptions& opt, std::ostream& out, std::ostream& err) {
  if (!opt.rigid) {
    err << "kcontact graph: only the rigid 2-contact graph exists yet; pass --rigid\n";
    return 2;
  }
  Scene scene;
  try {
    scene = read_scene(opt.scene_path);
  } catch (const SceneError& e) {
    err << e.what() << "\n";
    return 1;
  }
  const Robot& robot = scene.robot;
  const bool implicit = robot.kind == RobotKind::ImplicitBlend || robot.kind == RobotKind::ImplicitVolume;

  // One slice keeps the plain names; several get an index (README, "kcontact graph").
  const std::filesystem::path dir(opt.output_dir);
  const std::size_t slices = robot.t_star.size();
  std::vector<SlicePaths> paths;
  for (std::size_t i = 0; i < slices; ++i) {
    const std::string suffix = slices == 1 ? "" : "-t" + std::to_string(i);
    paths.push_back({(dir / ("graph" + suffix + ".json")).string(), (dir / ("stats" + suffix + ".json")).string(),
                     (dir / ("graph" + suffix + ".svg")).string()});
  }
  // The directory and the first file are checked before the (possibly long) build, so that a bad
  // -o fails at once. The probe appends nothing; a file it created is removed if the build fails.
  std::error_code ec;  // a directory that cannot be made shows as a probe that cannot be opened
  if (!dir.empty()) std::filesystem::create_directories(dir, ec);
  const bool existed = std::filesystem::exists(paths[0].graph, ec);
  {
    std::ofstream probe(paths[0].graph, std::ios::binary | std::ios::app);
    if (!probe) {
      err << "kcontact: cannot write " << paths[0].graph << "\n";
      return 1;
    }
  }
  auto cannot_write = [&err](const std::string& path) {
    err << "kcontact: cannot write " << path << "\n";
    return 1;
  };

  out << "scene: " << opt.scene_path << " (" << to_string(robot.kind) << " robot, " << scene.obstacles.size()
      << " obstacle(s), " << slices << " slice(s))\n";
  RenderOptions render;
  render.width_px = opt.width_px;
  for (std::size_t i = 0; i < slices; ++i) {
    RigidGraphOptions options = opt.graph;
    options.t_star = robot.t_star[i];
    RigidGraph g;
    const auto t0 = std::chrono::steady_clock::now();
    try {
      // The robot is the exact curve at the slice as written (a "1/3" stays 1/3).
      if (implicit) {
        g = build_rigid_graph(implicit_slice_exact(robot, t_star_exact_at(robot, i)), scene.obstacles, options);
      } else {
        const NurbsCurve curve = robot_curve_at(robot, t_star_exact_at(robot, i));
        g = build_rigid_graph(curve, scene.obstacles, options);
      }
    } catch (const DomainError& e) {
      err << opt.scene_path << ": " << e.what() << "\n";
      if (i == 0 && !existed) std::filesystem::remove(paths[0].graph, ec);
      return 1;
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const long rss = peak_rss_kb();
    const SlicePaths& p = paths[i];
    if (!write_file(p.graph, graph_to_json(g, opt.scene_path, options.t_star))) return cannot_write(p.graph);
    if (!write_file(p.stats, graph_stats_to_json(g, seconds, rss, opt.scene_path, options.t_star)))
      return cannot_write(p.stats);
    if (!write_file(p.svg, graph_to_svg(scene, g, render, options.t_star))) return cannot_write(p.svg);
    out << "slice " << i << ": t* = " << options.t_star << "\n" << slice_summary(g, seconds, rss);
    out << "  wrote " << p.graph << "\n  wrote " << p.stats << "\n  wrote " << p.svg << "\n";
  }
  return 0;
}

}  // namespace kc
