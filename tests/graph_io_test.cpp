// kcontact-graph/1, kcontact-stats/1 and the graph SVG on graphs built by hand, and the graph
// command's early exits (none of these tests runs build_rigid_graph).
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "kcontact/app/graph_command.hpp"
#include "kcontact/app/graph_io.hpp"
#include "kcontact/app/scene.hpp"

namespace {

using json = nlohmann::json;
using kc::GraphVertexKind;

const std::string kData = KCONTACT_TEST_DATA;

kc::GraphSample sample(double x, double y, double theta, double u1, double v1, double u2, double v2) {
  return {{x, y, theta, 0.0}, {{u1, 0, v1}, {u2, 0, v2}}, {}};
}

/// Three vertices, an open edge whose theta crosses +-pi, and a closed loop with uncertified topology.
kc::RigidGraph small_graph() {
  kc::RigidGraph g;
  g.status = "budget";
  g.vertices.push_back({0, GraphVertexKind::Penetration, sample(0.1 + 0.2, -0.5, 2.9, 1.5, 0.25, 4.5, 1.75), false,
                        "located to the sampling step", ""});
  g.vertices.push_back({1, GraphVertexKind::ObstacleEnd, sample(0.6, -0.45, -2.9, 1.25, 0.0, 4.25, 1.5), true, "", ""});
  g.vertices.push_back({2, GraphVertexKind::Loop, sample(-0.3, -0.55, 0.1, 6.0, 1.0, 9.0, 1.2), true, "", ""});
  kc::GraphEdge open;
  open.id = 0;
  open.from = 0;
  open.to = 1;
  open.samples = {g.vertices[0].at, sample(0.45, -0.48, 3.1, 1.4, 0.1, 4.4, 1.6), g.vertices[1].at};
  open.length = 0.75;
  open.topology_certified = true;
  open.reason = "free status sampled";
  kc::GraphEdge loop;
  loop.id = 1;
  loop.from = 2;
  loop.to = 2;
  loop.closed = true;
  loop.samples = {g.vertices[2].at, sample(-0.2, -0.5, 0.2, 7.0, 1.1, 10.0, 1.3), sample(-0.25, -0.6, 0.0, 8.0, 1.05, 9.5, 1.25),
                  g.vertices[2].at};
  loop.length = 0.5;
  loop.reason = "an unresolved box on the arc";
  g.edges = {open, loop};
  g.notes = {"diagonal strip of robot piece 0 not analysed"};
  g.stats.tuples_total = 40;
  g.stats.tuples_pruned = 30;
  g.stats.tuples_pruned_certified = 3;
  g.stats.tuples_solved = 10;
  g.stats.tuples_degenerate = 1;
  g.stats.boxes = 1234;
  g.stats.work = 5678;
  g.stats.boxes_excluded_region = 91;
  g.stats.no_loop_polys_tried = 93;
  g.stats.no_loop_polys_proved = 92;
  g.stats.no_loop_hulls_tried = 97;
  g.stats.no_loop_hulls_proved = 96;
  g.stats.krawczyk_polys_tried = 95;
  g.stats.krawczyk_polys_decided = 94;
  g.stats.solver_edges = 3;
  g.stats.seconds_build = 0.01;
  g.stats.seconds_solve = 0.5;
  g.stats.seconds_assemble = 0.02;
  g.stats.seconds_free = 0.03;
  g.stats.certified_length = 0.75;
  g.stats.total_length = 1.25;
  g.stats.examined_domain = {0.5, 0.25, 0.125, 1.0, 2.0};
  return g;
}

/// A minimal XML check: every element closed in order, quotes balanced inside each tag.
std::string xml_problem(const std::string& s) {
  std::vector<std::string> open;
  std::size_t i = 0;
  while ((i = s.find('<', i)) != std::string::npos) {
    if (s.compare(i, 2, "<?") == 0) {
      i = s.find("?>", i);
      if (i == std::string::npos) return "unterminated <?";
      continue;
    }
    const std::size_t end = s.find('>', i);
    if (end == std::string::npos) return "unterminated tag at " + std::to_string(i);
    const std::string tag = s.substr(i + 1, end - i - 1);
    if (std::count(tag.begin(), tag.end(), '"') % 2 != 0) return "unbalanced quotes in <" + tag + ">";
    if (!tag.empty() && tag[0] == '/') {
      const std::string name = tag.substr(1);
      if (open.empty() || open.back() != name) return "</" + name + "> closes " + (open.empty() ? "nothing" : open.back());
      open.pop_back();
    } else if (tag.empty() || tag.back() != '/') {
      open.push_back(tag.substr(0, tag.find_first_of(" \n")));
    }
    i = end + 1;
  }
  return open.empty() ? "" : "unclosed <" + open.back() + ">";
}

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t i = s.find(what); i != std::string::npos; i = s.find(what, i + what.size())) ++n;
  return n;
}

/// The part of the SVG inside the element with this id.
std::string panel(const std::string& svg, const std::string& id) {
  const std::size_t a = svg.find("id=\"" + id + "\"");
  if (a == std::string::npos) return "";
  const std::size_t b = svg.find("\n</g>\n", a);
  return svg.substr(a, b == std::string::npos ? std::string::npos : b - a);
}

TEST(GraphIo, GraphJsonFollowsTheContract) {
  const kc::RigidGraph g = small_graph();
  const std::string text = kc::graph_to_json(g, "scene.json", 0.25);
  EXPECT_EQ(text.rfind("{\n  \"format\": \"kcontact-graph/1\"", 0), 0u);  // format first
  const json j = json::parse(text);
  EXPECT_EQ(j["format"], "kcontact-graph/1");
  EXPECT_EQ(j["status"], "budget");
  EXPECT_EQ(j["scene"], "scene.json");
  EXPECT_EQ(j["t_star"], 0.25);
  ASSERT_EQ(j["vertices"].size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    const json& v = j["vertices"][i];
    EXPECT_EQ(v["id"], static_cast<int>(i));
    ASSERT_EQ(v["q"].size(), 4u);
    ASSERT_EQ(v["contacts"].size(), 2u);
    for (const json& c : v["contacts"]) {
      ASSERT_EQ(c.size(), 3u);  // [u, obstacle, v]
      EXPECT_TRUE(c[0].is_number_float() || c[0].is_number_integer());
      EXPECT_TRUE(c[1].is_number_integer());
    }
    for (const char* key : {"kind", "certified", "reason"}) EXPECT_TRUE(v.contains(key)) << key;
  }
  EXPECT_EQ(j["vertices"][0]["kind"], "penetration");
  EXPECT_EQ(j["vertices"][1]["kind"], "obstacle-end");
  EXPECT_EQ(j["vertices"][2]["kind"], "loop");
  EXPECT_EQ(j["vertices"][0]["reason"], "located to the sampling step");
  EXPECT_EQ(j["vertices"][0]["contacts"][1][2], 1.75);
  // Full precision: 0.1 + 0.2 reads back as the same double, not as 0.3.
  EXPECT_EQ(j["vertices"][0]["q"][0].get<double>(), 0.1 + 0.2);
  ASSERT_EQ(j["edges"].size(), 2u);
  const json& e0 = j["edges"][0];
  EXPECT_EQ(e0["id"], 0);
  EXPECT_EQ(e0["from"], 0);
  EXPECT_EQ(e0["to"], 1);
  EXPECT_EQ(e0["kind"], "2-contact");
  EXPECT_EQ(e0["closed"], false);
  EXPECT_EQ(e0["length"], 0.75);
  EXPECT_EQ(e0["certified"], false);
  EXPECT_EQ(e0["topology_certified"], true);
  EXPECT_EQ(e0["free_status"], "sampled");
  EXPECT_EQ(e0["reason"], "free status sampled");
  ASSERT_EQ(e0["samples"].size(), 3u);
  EXPECT_EQ(e0["samples"][1]["q"][2], 3.1);
  EXPECT_EQ(e0["samples"][1]["contacts"][0][0], 1.4);
  const json& e1 = j["edges"][1];
  EXPECT_EQ(e1["closed"], true);
  EXPECT_EQ(e1["from"], e1["to"]);
  EXPECT_EQ(e1["topology_certified"], false);
  EXPECT_EQ(j["notes"], json::array({"diagonal strip of robot piece 0 not analysed"}));
  // Without scene and t*, those keys are left out; compact output is one line.
  const std::string compact = kc::graph_to_json(g, "", std::nullopt, false);
  EXPECT_EQ(std::count(compact.begin(), compact.end(), '\n'), 1);
  const json jc = json::parse(compact);
  EXPECT_FALSE(jc.contains("scene"));
  EXPECT_FALSE(jc.contains("t_star"));
  EXPECT_EQ(jc["edges"], j["edges"]);
}

TEST(GraphIo, StatsJson) {
  const json j = json::parse(kc::graph_stats_to_json(small_graph(), 0.75, 4096, "scene.json", 0.0));
  EXPECT_EQ(j["format"], "kcontact-stats/1");
  EXPECT_EQ(j["scene"], "scene.json");
  EXPECT_EQ(j["status"], "budget");
  EXPECT_EQ(j["seconds"]["build"], 0.01);
  EXPECT_EQ(j["seconds"]["solve"], 0.5);
  EXPECT_EQ(j["seconds"]["assemble"], 0.02);
  EXPECT_EQ(j["seconds"]["free"], 0.03);
  EXPECT_EQ(j["seconds"]["total"], 0.75);
  EXPECT_EQ(j["peak_memory_kb"], 4096);
  EXPECT_EQ(j["boxes"], 1234);
  EXPECT_EQ(j["work"], 5678);
  EXPECT_EQ(j["boxes_excluded_region"], 91);
  EXPECT_EQ(j["no_loop_polynomial"], json({{"tried", 93}, {"proved", 92}}));
  EXPECT_EQ(j["no_loop_hull"], json({{"tried", 97}, {"proved", 96}}));
  EXPECT_EQ(j["krawczyk_polynomial"], json({{"tried", 95}, {"decided", 94}}));
  EXPECT_EQ(j["tuples"], json({{"total", 40}, {"pruned", 30}, {"solved", 10}, {"proved_empty", 0}, {"pruned_certified", 3}, {"degenerate", 1}}));
  EXPECT_EQ(j["vertices"], 3);
  EXPECT_EQ(j["vertices_by_kind"], json({{"loop", 1}, {"obstacle-end", 1}, {"penetration", 1}}));
  EXPECT_EQ(j["edges"], 2);
  EXPECT_EQ(j["edges_topology_certified"], 1);
  EXPECT_EQ(j["edges_certified"], 0);
  EXPECT_EQ(j["certified_length"], 0.75);
  EXPECT_EQ(j["total_length"], 1.25);
  EXPECT_EQ(j["certified_length_fraction"], 0.6);
  EXPECT_EQ(j["examined_domain"], json({{"u1", 0.5}, {"v1", 0.25}, {"u2", 0.125}, {"v2", 1.0}, {"s", 2.0}}));
  // Unknown memory and an empty graph: nulls, not made-up numbers.
  const json e = json::parse(kc::graph_stats_to_json(kc::RigidGraph{}, 0, -1, "x.json"));
  EXPECT_TRUE(e["peak_memory_kb"].is_null());
  EXPECT_TRUE(e["certified_length_fraction"].is_null());
  EXPECT_FALSE(e.contains("t_star"));
  EXPECT_EQ(e["status"], "complete");
}

TEST(GraphIo, SvgHasThreePanelsAndOnePathPerEdge) {
  const kc::Scene scene = kc::read_scene(kData + "/good/small.json");
  const kc::RigidGraph g = small_graph();
  const std::string svg = kc::graph_to_svg(scene, g, {}, 0.0);
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_NE(svg.find("<svg xmlns=\"http://www.w3.org/2000/svg\""), std::string::npos);
  EXPECT_EQ(svg.substr(svg.size() - 7), "</svg>\n");
  EXPECT_EQ(xml_problem(svg), "");
  for (const char* title : {"(a) scene and the robot at edge samples", "(b) C-space graph projected on (x, y)",
                            "(c) C-space graph projected on (x, \xCE\xB8)"})
    EXPECT_NE(svg.find(title), std::string::npos) << title;
  // Each C-space panel: one path per edge, solid when the topology is certified, dashed otherwise.
  for (const char* id : {"panel-b", "panel-c"}) {
    SCOPED_TRACE(id);
    const std::string p = panel(svg, id);
    ASSERT_FALSE(p.empty());
    EXPECT_EQ(count(p, "class=\"edge "), g.edges.size());
    EXPECT_EQ(count(p, "class=\"edge topology-certified\""), 1u);
    EXPECT_EQ(count(p, "class=\"edge topology-uncertified\""), 1u);
    EXPECT_EQ(count(p, "class=\"vertex "), g.vertices.size());
    EXPECT_NE(p.find("class=\"vertex penetration\""), std::string::npos);
    EXPECT_NE(p.find("penetration: the free part ends"), std::string::npos);  // legend
    EXPECT_NE(p.find("stroke-dasharray"), std::string::npos);
  }
  // The open edge crosses theta = +-pi between its first two samples: two pieces in (x, theta).
  const std::string c = panel(svg, "panel-c");
  const std::size_t e0 = c.find("data-edge=\"0\"");
  ASSERT_NE(e0, std::string::npos);
  const std::string d0 = c.substr(e0, c.find("/>", e0) - e0);
  EXPECT_EQ(count(d0, "M"), 2u) << d0;
  // Tick labels on both axes.
  EXPECT_NE(c.find(">-\xCF\x80/2<"), std::string::npos);
  EXPECT_NE(panel(svg, "panel-b").find("text-anchor=\"end\""), std::string::npos);
  // The robot is drawn at the middle sample of both edges, faint, in the scene panel.
  EXPECT_NE(svg.find("robot at the middle sample of 2 edge(s)"), std::string::npos);
  EXPECT_NE(svg.find("stroke-opacity=\"0.45\""), std::string::npos);
  EXPECT_EQ(svg.find("nan"), std::string::npos);
  EXPECT_EQ(svg.find("inf"), std::string::npos);
}

TEST(GraphIo, EmptyGraphStillGivesAValidSvg) {
  const kc::Scene scene = kc::read_scene(kData + "/good/small.json");
  const kc::RigidGraph g;
  const std::string svg = kc::graph_to_svg(scene, g);
  EXPECT_EQ(xml_problem(svg), "");
  EXPECT_EQ(count(svg, "class=\"edge "), 0u);
  EXPECT_EQ(count(svg, "empty graph: no vertices, no edges"), 2u);
  EXPECT_NE(svg.find("(c) C-space graph projected on"), std::string::npos);
  EXPECT_EQ(svg.find("nan"), std::string::npos);
  const json j = json::parse(kc::graph_to_json(g));
  EXPECT_EQ(j["vertices"], json::array());
  EXPECT_EQ(j["edges"], json::array());
  EXPECT_EQ(j["notes"], json::array());
}

TEST(GraphIo, SvgOfAnImplicitScene) {
  // Implicit robots have no graph yet, but the drawing must not depend on the robot kind.
  const kc::Scene scene = kc::read_scene(kData + "/good/small_implicit.json");
  const std::string svg = kc::graph_to_svg(scene, small_graph());
  EXPECT_EQ(xml_problem(svg), "");
  EXPECT_NE(svg.find("robot at the middle sample of 2 edge(s)"), std::string::npos);
}

TEST(GraphIo, SvgEscapesText) {
  kc::Scene scene = kc::read_scene(kData + "/good/small.json");
  scene.source = "dir/a<b>&\"c\".json";
  kc::RigidGraph g;
  g.status = "complete";
  const std::string svg = kc::graph_to_svg(scene, g);
  EXPECT_EQ(xml_problem(svg), "");
  EXPECT_NE(svg.find("a&lt;b&gt;&amp;&quot;c&quot;.json"), std::string::npos);
}

// ---- the command's exits before any graph is built ---------------------------------------------

int run(const kc::GraphCommandOptions& o, std::string& out, std::string& err) {
  std::ostringstream os, es;
  const int rc = kc::run_graph_command(o, os, es);
  out = os.str();
  err = es.str();
  return rc;
}

std::filesystem::path scratch(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("kcontact_graph_io_test_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(GraphCommand, NeedsRigid) {
  kc::GraphCommandOptions o;
  o.scene_path = kData + "/good/small.json";
  o.output_dir = scratch("rigid").string();
  std::string out, err;
  EXPECT_EQ(run(o, out, err), 2);
  EXPECT_NE(err.find("only the rigid 2-contact graph exists yet"), std::string::npos) << err;
  EXPECT_FALSE(std::filesystem::exists(std::filesystem::path(o.output_dir) / "graph.json"));
}

TEST(GraphCommand, BadSceneIsExitOneWithItsLine) {
  kc::GraphCommandOptions o;
  o.rigid = true;
  o.scene_path = kData + "/bad/kink.json";
  o.output_dir = scratch("bad").string();
  std::string out, err;
  EXPECT_EQ(run(o, out, err), 1);
  EXPECT_NE(err.find("kink.json: obstacles[0].knots[3]: kink"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1);
  o.scene_path = kData + "/no-such-scene.json";
  EXPECT_EQ(run(o, out, err), 1);
  EXPECT_NE(err.find("no-such-scene.json"), std::string::npos) << err;
}

TEST(GraphCommand, ImplicitRobotGraphIsWritten) {
  kc::GraphCommandOptions o;
  o.rigid = true;
  o.scene_path = kData + "/good/small_implicit.json";
  o.output_dir = scratch("implicit").string();
  o.graph.time_limit_seconds = 4;
  std::string out, err;
  ASSERT_EQ(run(o, out, err), 0) << err;
  EXPECT_NE(out.find("implicit-blend robot"), std::string::npos) << out;
  std::ifstream f(std::filesystem::path(o.output_dir) / "graph.json");
  const auto j = nlohmann::json::parse(f);
  EXPECT_EQ(j.at("format"), "kcontact-graph/1");
  const std::string status = j.at("status");
  EXPECT_TRUE(status == "complete" || status == "budget" || status == "degenerate") << status;
}

TEST(GraphJson, ImplicitContactsCarryRobotPoints) {
  // An implicit robot has no u: each contact is [[X, Y], obstacle, v].
  kc::RigidGraph g = small_graph();
  g.implicit_robot = true;
  for (auto& e : g.edges)
    for (auto& s : e.samples) s.robot_points = {{0.25, -0.5}, {-0.75, 0.125}};
  const auto j = nlohmann::json::parse(kc::graph_to_json(g, "scene.json", 0.5));
  const auto& c = j.at("edges").at(0).at("samples").at(0).at("contacts");
  ASSERT_EQ(c.size(), 2u);
  ASSERT_TRUE(c[0][0].is_array());
  EXPECT_EQ(c[0][0][0], 0.25);
  EXPECT_EQ(c[0][0][1], -0.5);
  EXPECT_EQ(c[1][0][0], -0.75);
  EXPECT_EQ(c[1][1], 0);
  // Vertices without robot points keep the parametric form.
  EXPECT_TRUE(j.at("vertices").at(0).at("contacts").at(0).at(0).is_number());
}

TEST(GraphCommand, UnwritableDirectory) {
  // A regular file where the directory should be: fails for root too (unlike permissions).
  const auto dir = scratch("unwritable");
  std::ofstream(dir / "file") << "x";
  kc::GraphCommandOptions o;
  o.rigid = true;
  o.scene_path = kData + "/good/small.json";
  o.output_dir = (dir / "file" / "out").string();
  std::string out, err;
  EXPECT_EQ(run(o, out, err), 1);
  EXPECT_EQ(err, "kcontact: cannot write " + (dir / "file" / "out" / "graph.json").string() + "\n");
}

}  // namespace
