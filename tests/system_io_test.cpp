// kcontact-system/1 reader (every bad input names the JSON path), the kcontact-roots/1 and
// kcontact-curves/1 writers, the curve certificate writer.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <limits>
#include <sstream>

#include "kcontact/app/solve_command.hpp"
#include "kcontact/app/system_io.hpp"

namespace {

std::string error_of(const std::string& text) {
  try {
    kc::parse_system(text, "sys.json");
  } catch (const kc::SceneError& e) {
    return e.what();
  }
  return "";
}

const char* kHead = R"({"format": "kcontact-system/1", "unknowns": [{"name": "x", "interval": ["0", "1"]}, {"name": "y", "interval": ["0", "1"]}], )";

}  // namespace

TEST(SystemIo, ReadsDecimalsExactly) {
  kc::PolySystem<kc::Rational> s = kc::read_system(KCONTACT_TEST_DATA "/systems/circle_line.json");
  ASSERT_EQ(s.names.size(), 2u);
  EXPECT_EQ(s.box[1].first, kc::Rational(-1, 2));
  ASSERT_EQ(s.equations.size(), 2u);
  ASSERT_EQ(s.conditions.size(), 1u);
  // x - y + 1/10 at (x, y) = (3/10, 4/10) is exactly zero.
  std::vector<kc::Rational> p = {kc::Rational(3, 10), kc::Rational(4, 10)};
  EXPECT_TRUE(s.equations[1].evaluate(p).is_zero());
}

TEST(SystemIo, BadInputNamesThePath) {
  struct Case {
    std::string text, expect;
  };
  std::vector<Case> cases = {
      {"{", "malformed JSON"},
      {R"({"format": "kcontact-system/2"})", "sys.json: format: unknown format"},
      {std::string(kHead) + R"("equations": [{"monomials": [[{"z": 1}, "1"]]}, {"monomials": []}]})",
       "equations[0].monomials[0][0].z: unknown variable name \"z\""},
      {std::string(kHead) + R"("equations": [{"monomials": [[[1, 0], "abc"]]}, {"monomials": []}]})",
       "equations[0].monomials[0][1]: not an exact rational"},
      {std::string(kHead) + R"("equations": [{"monomials": [[[1, 0], "1"]]}, {"monomials": [[[0, 1], "1"]]}, {"monomials": [[[1, 1], "1"]]}]})",
       "equations: more equations (3) than unknowns (2)"},
      {R"({"format": "kcontact-system/1", "unknowns": [{"name": "x", "interval": ["1", "1"]}], "equations": [{"monomials": [[[1], "1"]]}]})",
       "unknowns[0].interval: empty interval"},
      {std::string(kHead) + R"("equations": [{"monomials": [[[1], "1"]]}, {"monomials": []}]})",
       "equations[0].monomials[0][0]: expected 2 exponents"},
      {std::string(kHead) + R"("equations": [{"monomials": [[[1, 0], "1"]]}], "conditions": [{"sign": "up", "monomials": []}]})",
       "conditions[0].sign: expected \"positive\" or \"negative\""},
      {R"({"format": "kcontact-system/1", "unknowns": [{"name": "x", "interval": ["0", "1"]}, {"name": "x", "interval": ["0", "1"]}], "equations": []})",
       "unknowns[1].name: unknown \"x\" is declared twice"},
      {std::string(kHead) + R"("equations": [{"monomials": [[[-1, 0], "1"]]}, {"monomials": []}]})",
       "equations[0].monomials[0][0][0]: expected an exponent"},
  };
  for (const auto& c : cases) {
    std::string e = error_of(c.text);
    EXPECT_NE(e.find(c.expect), std::string::npos) << "input: " << c.text << "\n got: " << e;
  }
}

TEST(SystemIo, RootsJsonFollowsTheContract) {
  kc::PolySystem<kc::Rational> s = kc::read_system(KCONTACT_TEST_DATA "/systems/circle_line.json");
  kc::SolveResult r = kc::solve_zero_dim(s.cast<kc::Interval>());
  nlohmann::json j = nlohmann::json::parse(kc::roots_to_json(s, r, "interval"));
  EXPECT_EQ(j["format"], "kcontact-roots/1");
  EXPECT_EQ(j["status"], "complete");
  ASSERT_EQ(j["roots"].size(), 1u);  // x > 0 keeps one of the two intersections
  const auto& root = j["roots"][0];
  EXPECT_EQ(root["status"], "certified-unique");
  ASSERT_EQ(root["box"].size(), 2u);
  double x = root["value"][0], y = root["value"][1];
  EXPECT_NEAR(x * x + y * y, 1.0, 1e-14);
  EXPECT_NEAR(x - y + 0.1, 0.0, 1e-14);
  EXPECT_LE(root["box"][0][0].get<double>(), x);
  EXPECT_GE(root["box"][0][1].get<double>(), x);
  const auto& kp = j["stats"]["krawczyk_polynomial"];
  EXPECT_EQ(kp["tried"], r.stats.krawczyk_polys_tried);
  EXPECT_EQ(kp["decided"], r.stats.krawczyk_polys_decided);
}

// ---- kcontact-curves/1 and the curve certificate, on hand-built results (independent of the
// curve solver's implementation) -----------------------------------------------------------------

namespace {

kc::PolySystem<kc::Rational> circle_system() {
  return kc::parse_system(R"({"format": "kcontact-system/1",
    "unknowns": [{"name": "x", "interval": ["-1", "1"]}, {"name": "y", "interval": ["-1", "1"]}],
    "equations": [{"monomials": [[[2, 0], "1"], [[0, 2], "1"], [[0, 0], "-1/4"]]}]})",
                          "circle.json");
}

// A certified loop through vertex 0, an uncertified arc from vertex 1 (certified, domain boundary)
// to vertex 2 (a possible singular point), one degenerate region, and a two-level certificate.
kc::CurveSolveResult hand_built(bool certified_kernel) {
  kc::CurveSolveResult r;
  r.status = kc::CurveStatus::Degenerate;
  r.certified_kernel = certified_kernel;
  r.limit_reached = true;
  kc::CurveVertex loop;
  loop.kind = kc::CurveVertexKind::LoopPoint;
  loop.point = {0.5, 0.0};
  loop.box = {{0.5, 0.5}, {0.0, 0.0}};
  loop.certified = true;
  loop.edges = {0, 0};
  kc::CurveVertex wall;
  wall.kind = kc::CurveVertexKind::DomainBoundary;
  wall.point = {-1.0, 0.1};
  wall.box = {{-1.0, -1.0}, {0.09999999999999999, 0.1000000000000001}};
  wall.certified = true;
  wall.edges = {1};
  kc::CurveVertex sing;
  sing.kind = kc::CurveVertexKind::Singular;
  sing.point = {0.25, 0.125};
  sing.box = {{0.2499, 0.2501}, {0.1249, 0.1251}};
  sing.certified = false;
  sing.reason = "no-loop test failed at the tolerance";
  sing.edges = {1};
  r.vertices = {loop, wall, sing};
  kc::CurveEdge e0;
  e0.from = 0;
  e0.to = 0;
  e0.closed = true;
  e0.certified = true;
  e0.samples = {{0.5, 0.0}, {0.0, 0.5}, {-0.5, 0.0}, {0.0, -0.5}, {0.5, 0.0}};
  e0.boxes = {1, 2};
  e0.length = 2.8284271247461903;
  kc::CurveEdge e1;
  e1.from = 1;
  e1.to = 2;
  e1.certified = false;
  e1.samples = {{-1.0, 0.1}, {0.25, 0.125}};
  e1.length = 1.2502499750049990;
  e1.reason = "ends at an uncertified vertex";
  r.edges = {e0, e1};
  r.degenerate_regions = {{{0.75, 0.875}, {-0.125, 0.0}}};
  r.singular_curve_regions = {{{-0.5, 0.25}, {0.125, 0.375}}, {{0.5, 0.625}, {-1.0, -0.75}}};
  kc::CurveSolveStats& s = r.stats;
  s.boxes = 11;
  s.excluded_range = 2;
  s.excluded_condition = 3;
  s.excluded_preconditioned = 4;
  s.excluded_region = 16;
  s.no_loop_empty = 5;
  s.no_loop_polys_tried = 18;
  s.no_loop_polys_proved = 17;
  s.no_loop_hulls_tried = 22;
  s.no_loop_hulls_proved = 21;
  s.arcs = 6;
  s.singular_leaves = 7;
  s.degenerate_leaves = 8;
  s.singular_curve_probes = 24;
  s.singular_curve_leaves = 23;
  s.splits = 9;
  s.rejected_planes = 10;
  s.face_solves = 12;
  s.face_boxes = 13;
  s.krawczyk_polys_tried = 20;
  s.krawczyk_polys_decided = 19;
  s.work_per_box = 15;
  s.work = (11 + 13) * 15;
  s.samples = 7;
  s.length = e0.length + e1.length;
  s.certified_length = e0.length;
  s.max_depth = 14;
  s.seconds = 0.25;
  // Certificate: the root split at x = 1/3 into two leaves.
  kc::CurveCertNode root;
  root.box = {{kc::Rational(-1), kc::Rational(1)}, {kc::Rational(-1), kc::Rational(1)}};
  root.children[0] = 1;
  root.children[1] = 2;
  root.split_var = 0;
  root.split_at = kc::Rational(1, 3);
  kc::CurveCertNode left;
  left.box = {{kc::Rational(-1), kc::Rational(1, 3)}, {kc::Rational(-1), kc::Rational(1)}};
  left.parent = 0;
  left.leaf = kc::CurveLeaf::NoLoopArc;
  left.direction = {0.0, 1.0};
  left.no_loop_box = {{kc::Rational(-1), kc::Rational(1, 4)}, {kc::Rational(-1, 2), kc::Rational(1)}};
  left.points = {0, 1};
  kc::CurveCertNode right;
  right.box = {{kc::Rational(1, 3), kc::Rational(1)}, {kc::Rational(-1), kc::Rational(1)}};
  right.parent = 0;
  right.leaf = kc::CurveLeaf::ExcludedRange;
  right.detail = 0;
  r.certificate.nodes = {root, left, right};
  kc::CurvePointCert p0;
  p0.var = 0;
  p0.value = kc::Rational(1, 3);
  p0.box = {{0.3333333333333333, 0.33333333333333337}, {0.37267799624996489, 0.372677996249965}};
  p0.point = {1.0 / 3.0, 0.37267799624996495};
  p0.certified = true;
  kc::CurvePointCert p1 = p0;
  p1.value = kc::Rational(-1, 2);
  p1.certified = false;
  p1.reason = "not unique";
  r.certificate.points = {p0, p1};
  return r;
}

nlohmann::json curves_json(bool certified_kernel) {
  return nlohmann::json::parse(kc::curves_to_json(circle_system(), hand_built(certified_kernel), certified_kernel ? "interval" : "float"));
}

/// Every "certified" field anywhere in `j`.
void collect_certified(const nlohmann::json& j, std::vector<bool>& out) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (it.key() == "certified" || it.key() == "certified_kernel") out.push_back(it.value().get<bool>());
      collect_certified(it.value(), out);
    }
  } else if (j.is_array()) {
    for (const auto& x : j) collect_certified(x, out);
  }
}

}  // namespace

TEST(SystemIo, CurvesJsonFollowsTheContract) {
  nlohmann::json j = curves_json(true);
  EXPECT_EQ(j["format"], "kcontact-curves/1");
  EXPECT_EQ(j["kernel"], "interval");
  EXPECT_EQ(j["certified_kernel"], true);
  EXPECT_EQ(j["status"], "degenerate");
  EXPECT_EQ(j["unknowns"], nlohmann::json({"x", "y"}));
  EXPECT_EQ(j["limit_reached"], true);

  ASSERT_EQ(j["vertices"].size(), 3u);
  const auto& v0 = j["vertices"][0];
  for (const char* key : {"id", "point", "kind", "certified", "box", "reason"}) EXPECT_TRUE(v0.contains(key)) << key;
  EXPECT_EQ(v0["id"], 0);
  EXPECT_EQ(v0["kind"], kc::to_string(kc::CurveVertexKind::LoopPoint));
  EXPECT_EQ(v0["certified"], true);
  EXPECT_EQ(v0["point"], nlohmann::json({0.5, 0.0}));
  EXPECT_EQ(v0["box"], nlohmann::json::parse("[[0.5, 0.5], [0.0, 0.0]]"));
  const auto& v2 = j["vertices"][2];
  EXPECT_EQ(v2["id"], 2);
  EXPECT_EQ(v2["kind"], kc::to_string(kc::CurveVertexKind::Singular));
  EXPECT_EQ(v2["certified"], false);
  EXPECT_EQ(v2["reason"], "no-loop test failed at the tolerance");

  ASSERT_EQ(j["edges"].size(), 2u);
  const auto& e0 = j["edges"][0];
  for (const char* key : {"id", "from", "to", "closed", "certified", "length", "samples"}) EXPECT_TRUE(e0.contains(key)) << key;
  EXPECT_FALSE(e0.contains("reason"));  // only uncertified edges say why
  EXPECT_EQ(e0["from"], 0);
  EXPECT_EQ(e0["to"], 0);
  EXPECT_EQ(e0["closed"], true);
  EXPECT_EQ(e0["certified"], true);
  EXPECT_EQ(e0["length"].get<double>(), 2.8284271247461903);
  ASSERT_EQ(e0["samples"].size(), 5u);
  EXPECT_EQ(e0["samples"][1], nlohmann::json({0.0, 0.5}));
  const auto& e1 = j["edges"][1];
  EXPECT_EQ(e1["id"], 1);
  EXPECT_EQ(e1["from"], 1);
  EXPECT_EQ(e1["to"], 2);
  EXPECT_EQ(e1["closed"], false);
  EXPECT_EQ(e1["certified"], false);
  EXPECT_EQ(e1["reason"], "ends at an uncertified vertex");

  ASSERT_EQ(j["degenerate_regions"].size(), 1u);
  EXPECT_EQ(j["degenerate_regions"][0], nlohmann::json::parse("[[0.75, 0.875], [-0.125, 0.0]]"));
  ASSERT_EQ(j["singular_curve_regions"].size(), 2u);
  EXPECT_EQ(j["singular_curve_regions"][0], nlohmann::json::parse("[[-0.5, 0.25], [0.125, 0.375]]"));
  EXPECT_EQ(j["singular_curve_regions"][1], nlohmann::json::parse("[[0.5, 0.625], [-1.0, -0.75]]"));

  const auto& s = j["stats"];
  const std::vector<std::pair<const char*, double>> stats = {
      {"boxes", 11},        {"excluded_range", 2}, {"excluded_condition", 3}, {"excluded_preconditioned", 4},
      {"no_loop_empty", 5}, {"arcs", 6},           {"singular_leaves", 7},    {"degenerate_leaves", 8},
      {"splits", 9},        {"rejected_planes", 10}, {"face_solves", 12},     {"face_boxes", 13},
      {"samples", 7},       {"max_depth", 14},     {"seconds", 0.25},         {"certified_length", 2.8284271247461903},
      {"work", 360},        {"work_per_box", 15},     {"excluded_region", 16},   {"no_loop_polys_tried", 18},
      {"no_loop_polys_proved", 17}, {"krawczyk_polys_tried", 20}, {"krawczyk_polys_decided", 19},
      {"no_loop_hulls_tried", 22},  {"no_loop_hulls_proved", 21}, {"singular_curve_probes", 24},
      {"singular_curve_leaves", 23}};
  for (const auto& [key, value] : stats) EXPECT_EQ(s[key].get<double>(), value) << key;
  EXPECT_EQ(s["length"].get<double>(), 2.8284271247461903 + 1.2502499750049990);
  EXPECT_EQ(s.size(), 28u);  // every CurveSolveStats field, nothing else

  // Keys in the contract's order, format first.
  const std::string text = kc::curves_to_json(circle_system(), hand_built(true), "interval", false);
  EXPECT_EQ(text.rfind(R"({"format":"kcontact-curves/1","kernel":"interval","certified_kernel":true,"status":)", 0), 0u) << text;
  EXPECT_NE(text.find(R"({"id":0,"point":[0.5,0.0],"kind":")"), std::string::npos) << text;
  EXPECT_NE(text.find(R"({"id":0,"from":0,"to":0,"closed":true,"certified":true,"length":)"), std::string::npos) << text;
  // Compact output is the same document.
  EXPECT_EQ(nlohmann::json::parse(kc::curves_to_json(circle_system(), hand_built(true), "interval", false)), j);
}

TEST(SystemIo, CurvesJsonAlwaysListsDegenerateRegions) {
  kc::CurveSolveResult r;
  r.certified_kernel = true;
  nlohmann::json j = nlohmann::json::parse(kc::curves_to_json(circle_system(), r, "exact"));
  EXPECT_EQ(j["status"], "complete");
  ASSERT_TRUE(j.contains("degenerate_regions"));
  EXPECT_TRUE(j["degenerate_regions"].is_array());
  EXPECT_TRUE(j["degenerate_regions"].empty());
  ASSERT_TRUE(j.contains("singular_curve_regions"));
  EXPECT_TRUE(j["singular_curve_regions"].is_array());
  EXPECT_TRUE(j["singular_curve_regions"].empty());
  EXPECT_TRUE(j["vertices"].is_array());
  EXPECT_TRUE(j["edges"].is_array());
  EXPECT_EQ(j["limit_reached"], false);
}

TEST(SystemIo, FloatKernelCurvesMakeNoClaims) {
  // The solver says certified everywhere, but the kernel is the float build: the writer refuses.
  nlohmann::json j = curves_json(false);
  EXPECT_EQ(j["kernel"], "float");
  std::vector<bool> flags;
  collect_certified(j, flags);
  EXPECT_EQ(flags.size(), 1u + 3u + 2u);  // certified_kernel, the vertices, the edges
  for (bool f : flags) EXPECT_FALSE(f);
  // Every reason says so first (the solver's words may name a test that passed in floating point).
  for (const auto& e : j["edges"]) EXPECT_EQ(e["reason"].get<std::string>().rfind("float kernel: no claims", 0), 0u) << e;
  for (const auto& v : j["vertices"]) EXPECT_EQ(v["reason"].get<std::string>().rfind("float kernel: no claims", 0), 0u) << v;
  EXPECT_EQ(j["vertices"][2]["reason"], "float kernel: no claims (in floating point: no-loop test failed at the tolerance)");
  EXPECT_EQ(j["stats"]["certified_length"].get<double>(), 0.0);

  const std::string text = kc::curves_to_text(circle_system(), hand_built(false), "float");
  EXPECT_NE(text.find("no claims"), std::string::npos) << text;
  EXPECT_NE(text.find("0 certified, 2 uncertified"), std::string::npos) << text;

  nlohmann::json c = nlohmann::json::parse(kc::certificate_to_json(circle_system(), hand_built(false)));
  flags.clear();
  collect_certified(c, flags);
  EXPECT_FALSE(flags.empty());
  for (bool f : flags) EXPECT_FALSE(f);
  for (const auto& p : c["points"]) EXPECT_EQ(p["reason"].get<std::string>().rfind("float kernel: no claims", 0), 0u) << p;
}

TEST(SystemIo, CurveNumbersRoundTrip) {
  kc::CurveSolveResult r = hand_built(true);
  const double tricky[] = {0.1,
                           1.0 / 3.0,
                           -2.0 / 3.0,
                           std::nextafter(1.0, 2.0),
                           std::nextafter(0.5, 0.0),
                           1e-300,
                           std::numeric_limits<double>::denorm_min(),
                           -0.37267799624996495,
                           123456789.12345679};
  r.edges[1].samples.clear();
  for (double t : tricky) r.edges[1].samples.push_back({t, -t});
  r.vertices[2].box = {{tricky[3], tricky[4]}, {tricky[1], tricky[2]}};
  r.vertices[2].point = {tricky[5], tricky[6]};
  for (bool pretty : {true, false}) {
    nlohmann::json j = nlohmann::json::parse(kc::curves_to_json(circle_system(), r, "interval", pretty));
    const auto& samples = j["edges"][1]["samples"];
    ASSERT_EQ(samples.size(), std::size(tricky));
    for (std::size_t i = 0; i < std::size(tricky); ++i) {
      EXPECT_EQ(samples[i][0].get<double>(), tricky[i]) << i;  // bit for bit
      EXPECT_EQ(samples[i][1].get<double>(), -tricky[i]) << i;
    }
    const auto& v = j["vertices"][2];
    EXPECT_EQ(v["box"][0][0].get<double>(), tricky[3]);
    EXPECT_EQ(v["box"][0][1].get<double>(), tricky[4]);
    EXPECT_EQ(v["box"][1][0].get<double>(), tricky[1]);
    EXPECT_EQ(v["box"][1][1].get<double>(), tricky[2]);
    EXPECT_EQ(v["point"][0].get<double>(), tricky[5]);
    EXPECT_EQ(v["point"][1].get<double>(), tricky[6]);
  }
  // Numbers, not strings.
  nlohmann::json j = curves_json(true);
  EXPECT_TRUE(j["edges"][0]["samples"][0][0].is_number());
  EXPECT_TRUE(j["vertices"][0]["box"][0][0].is_number());
  EXPECT_TRUE(j["degenerate_regions"][0][0][0].is_number());
}

TEST(SystemIo, CurvesTextReport) {
  const std::string text = kc::curves_to_text(circle_system(), hand_built(true), "interval");
  for (const std::string& want :
       {std::string("status: degenerate (kernel interval, certified)"), std::string("a limit stopped the solve"),
        std::string("3 vertex(es)"), std::string("1 ") + kc::to_string(kc::CurveVertexKind::Singular),
        std::string("1 ") + kc::to_string(kc::CurveVertexKind::DomainBoundary) + " (1 certified)",
        std::string("2 edge(s): 1 certified, 1 uncertified; 1 closed loop(s)"), std::string("length 4.07868"),
        std::string("(certified 2.82843)"), std::string("ends at an uncertified vertex"),
        std::string("no-loop test failed at the tolerance"), std::string("1 degenerate region(s)"),
        std::string("x in [0.75, 0.875]"), std::string("boxes 11"), std::string("0.25 s")})
    EXPECT_NE(text.find(want), std::string::npos) << "missing \"" << want << "\" in\n" << text;
}

TEST(SystemIo, CertificateJson) {
  nlohmann::json c = nlohmann::json::parse(kc::certificate_to_json(circle_system(), hand_built(true)));
  EXPECT_EQ(c["format"], "kcontact-curve-certificate/0");
  EXPECT_EQ(c["certified_kernel"], true);
  EXPECT_EQ(c["unknowns"], nlohmann::json({"x", "y"}));
  EXPECT_EQ(c["domain"], nlohmann::json::parse(R"([["-1", "1"], ["-1", "1"]])"));
  ASSERT_EQ(c["nodes"].size(), 3u);
  const auto& root = c["nodes"][0];
  for (const char* key : {"id", "box", "parent", "children", "split_var", "split_at", "leaf", "detail", "direction", "points"})
    EXPECT_TRUE(root.contains(key)) << key;
  EXPECT_EQ(root["parent"], -1);
  EXPECT_EQ(root["children"], nlohmann::json({1, 2}));
  EXPECT_EQ(root["split_var"], 0);
  EXPECT_EQ(root["split_at"], "1/3");
  EXPECT_EQ(root["leaf"], kc::to_string(kc::CurveLeaf::Inner));
  const auto& left = c["nodes"][1];
  EXPECT_EQ(left["box"], nlohmann::json::parse(R"([["-1", "1/3"], ["-1", "1"]])"));
  EXPECT_EQ(left["parent"], 0);
  EXPECT_EQ(left["children"], nlohmann::json({-1, -1}));
  EXPECT_TRUE(left["split_at"].is_null());
  EXPECT_EQ(left["leaf"], kc::to_string(kc::CurveLeaf::NoLoopArc));
  EXPECT_EQ(left["direction"], nlohmann::json({0.0, 1.0}));
  // The zero hull the no-loop test passed on, only where there is one.
  EXPECT_EQ(left["no_loop_box"], nlohmann::json::parse(R"([["-1", "1/4"], ["-1/2", "1"]])"));
  EXPECT_FALSE(root.contains("no_loop_box"));
  EXPECT_EQ(left["points"], nlohmann::json({0, 1}));
  EXPECT_EQ(c["nodes"][2]["leaf"], kc::to_string(kc::CurveLeaf::ExcludedRange));
  EXPECT_EQ(c["nodes"][2]["detail"], 0);

  ASSERT_EQ(c["points"].size(), 2u);
  const auto& p0 = c["points"][0];
  for (const char* key : {"id", "var", "value", "box", "point", "certified", "reason"}) EXPECT_TRUE(p0.contains(key)) << key;
  EXPECT_EQ(p0["var"], 0);
  EXPECT_EQ(p0["value"], "1/3");
  EXPECT_EQ(p0["certified"], true);
  EXPECT_EQ(p0["point"][0].get<double>(), 1.0 / 3.0);
  EXPECT_EQ(p0["box"][1][1].get<double>(), 0.372677996249965);
  EXPECT_EQ(c["points"][1]["value"], "-1/2");
  EXPECT_EQ(c["points"][1]["certified"], false);
  EXPECT_EQ(c["points"][1]["reason"], "not unique");

  ASSERT_EQ(c["edges"].size(), 2u);
  EXPECT_EQ(c["edges"][0]["boxes"], nlohmann::json({1, 2}));
}

TEST(SystemIo, SolveCommandCertificateErrors) {
  // Solver-independent: the certificate path is checked before the solve.
  std::ostringstream out, err;
  kc::SolveCommandOptions o;
  o.path = KCONTACT_TEST_DATA "/systems/circle.json";
  o.certificate_path = KCONTACT_TEST_DATA "/no-such-directory/certificate.json";
  EXPECT_EQ(kc::run_solve_command(o, out, err), 1);
  EXPECT_NE(err.str().find("cannot write the certificate"), std::string::npos) << err.str();
  EXPECT_TRUE(out.str().empty());
  // A square system has no certificate.
  err.str("");
  o.path = KCONTACT_TEST_DATA "/systems/circle_line.json";
  o.certificate_path = "unused_certificate.json";
  EXPECT_EQ(kc::run_solve_command(o, out, err), 2);
  EXPECT_NE(err.str().find("circle_line.json: --certificate: only curve systems"), std::string::npos) << err.str();
}
