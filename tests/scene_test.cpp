// Scene reader / writer / renderer tests: one test per kind of bad input (path and message),
// round trips of the shipped scenes, orientation fixing, blend compatibility notes.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "kcontact/app/render.hpp"
#include "kcontact/app/scene.hpp"
#include "kcontact/kernel/self_check.hpp"
#include "shipped_scenes.hpp"

namespace {

using kc::Scene;
using kc::SceneError;
using json = nlohmann::json;

const std::string kData = KCONTACT_TEST_DATA;
const std::string kScenes = KCONTACT_SCENES;

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The SceneError a call throws (a test failure if it throws nothing or something else).
std::optional<SceneError> error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const SceneError& e) {
    return e;
  }
  return std::nullopt;
}

std::optional<SceneError> parse_error(const std::string& text) {
  return error_of([&] { kc::parse_scene(text, "inline.json"); });
}

void expect_error(const std::optional<SceneError>& e, const std::string& path, const std::vector<std::string>& words) {
  ASSERT_TRUE(e.has_value()) << "expected a SceneError at " << path;
  EXPECT_EQ(e->json_path(), path) << e->what();
  for (const auto& w : words) EXPECT_NE(e->message().find(w), std::string::npos) << "missing \"" << w << "\" in: " << e->what();
  // One line, "FILE: PATH: MESSAGE".
  const std::string what = e->what();
  EXPECT_EQ(what.find('\n'), std::string::npos);
  EXPECT_EQ(what, e->file() + ": " + e->json_path() + ": " + e->message());
}

// A small valid scene (the base of tests/data/tools/make_bad.py) to mutate.
json base_scene() { return json::parse(slurp(kData + "/good/small.json")); }
json implicit_scene() { return json::parse(slurp(kData + "/good/small_implicit.json")); }

using kc::test::shipped_scenes;

class SceneEnvironment : public ::testing::Environment {
 public:
  void SetUp() override { kc::require_self_check(); }
};
const auto* const kEnv = ::testing::AddGlobalTestEnvironment(new SceneEnvironment);

// ---- every bad-input fixture: path and message words -------------------------------------------

struct BadCase {
  const char* file;
  const char* path;
  std::vector<std::string> words;
};

const std::vector<BadCase> kBadCases = {
    {"malformed", "$", {"malformed JSON", "line 2", "column"}},
    {"nan_literal", "$", {"malformed JSON", "line 1", "column"}},
    {"overflow_literal", "$", {"1e400", "line 2"}},
    {"wrong_type", "robot.curves[0].degree", {"integer", "string"}},
    {"missing_field", "robot.curves[1].points", {"missing field", "points"}},
    {"unknown_format", "format", {"kcontact-scene/2", "kcontact-scene/1"}},
    {"unknown_kind", "robot.kind", {"rigid", "parametric-blend", "parametric-surface", "implicit-blend", "implicit-volume"}},
    {"nan_string", "obstacles[0].points[2][1]", {"NaN"}},
    {"inf_string", "robot.curves[0].knots[2]", {"infinite"}},
    {"huge_coordinate", "obstacles[0].points[1][0]", {"1e150", "overflow"}},
    {"knot_count", "robot.curves[1].knots", {"14 knots", "needs 15"}},
    {"nonmonotone_knots", "robot.curves[0].knots[5]", {"non-decreasing", "3", "4"}},
    {"zero_weight", "obstacles[0].weights[2]", {"> 0", "got 0"}},
    {"negative_weight", "obstacles[0].weights[1]", {"> 0", "-0.5"}},
    {"degree_one", "obstacles[0].degree", {"below 2"}},
    {"kink", "obstacles[0].knots[3]", {"kink", "u = 1"}},
    {"open_marked_closed", "obstacles[0].closed", {"closed", "do not meet"}},
    {"robot_open", "robot.curves[0].closed", {"must be closed"}},
    {"clockwise_robot", "robot.curves[1]", {"clockwise", "counter-clockwise", "--fix-orientation", "FIXED.json"}},
    {"t_star_range", "robot.t_star[1]", {"[0, 1]", "1.5"}},
    {"t_star_empty", "robot.t_star", {"non-empty"}},
    {"start_t_range", "start.t", {"[0, 1]", "2"}},
    {"negative_exponent", "robot.polys[1].monomials[0][0]", {"non-negative integer", "-2"}},
    {"box_inverted", "robot.box", {"xmin < xmax"}},
    {"box_not_bounding", "robot.box", {"does not bound"}},
    {"robot_empty", "robot.polys", {"empty", "t = 0.5"}},
};

TEST(SceneBadInput, EveryFixtureGivesItsPathAndMessage) {
  for (const auto& c : kBadCases) {
    SCOPED_TRACE(c.file);
    const std::string path = kData + "/bad/" + c.file + ".json";
    ASSERT_TRUE(std::filesystem::exists(path)) << path;
    const auto e = error_of([&] { kc::read_scene(path); });
    expect_error(e, c.path, c.words);
    if (e) {
      EXPECT_EQ(e->file(), path);
    }
  }
}

TEST(SceneBadInput, EveryFixtureIsListed) {
  std::size_t n = 0;
  for (const auto& e : std::filesystem::directory_iterator(kData + "/bad"))
    if (e.path().extension() == ".json") ++n;
  EXPECT_EQ(n, kBadCases.size());
}

TEST(SceneBadInput, MissingFileAndNonObject) {
  expect_error(error_of([] { kc::read_scene("/nonexistent/scene.json"); }), "$", {"cannot open"});
  expect_error(parse_error("[1, 2]"), "$", {"expected a scene", "array"});
  expect_error(parse_error(""), "$", {"malformed JSON"});
  expect_error(parse_error("{}"), "format", {"missing field"});
}

TEST(SceneBadInput, WrongTypes) {
  auto s = base_scene();
  s["robot"]["curves"][0]["knots"] = "0 1 2";
  expect_error(parse_error(s.dump()), "robot.curves[0].knots", {"list of numbers", "string"});
  s = base_scene();
  s["obstacles"][0]["points"][1] = {1, 2, 3};
  expect_error(parse_error(s.dump()), "obstacles[0].points[1]", {"[x, y]", "3 entries"});
  s = base_scene();
  s["obstacles"][0]["closed"] = "yes";
  expect_error(parse_error(s.dump()), "obstacles[0].closed", {"true or false"});
  s = base_scene();
  s["robot"]["curves"][0]["degree"] = 3.5;
  expect_error(parse_error(s.dump()), "robot.curves[0].degree", {"integer", "3.5"});
  s = base_scene();
  s["obstacles"] = json::object();
  expect_error(parse_error(s.dump()), "obstacles", {"list of curves"});
  s = base_scene();
  s["robot"]["curves"][1]["points"][0][0] = "abc";
  expect_error(parse_error(s.dump()), "robot.curves[1].points[0][0]", {"expected a number", "abc"});
  s = base_scene();
  s["start"] = json::array({0, 0, 0, 0});
  expect_error(parse_error(s.dump()), "start", {"configuration"});
}

TEST(SceneBadInput, MissingFields) {
  for (const char* key : {"robot", "obstacles"}) {
    auto s = base_scene();
    s.erase(key);
    expect_error(parse_error(s.dump()), key, {"missing field"});
  }
  auto s = base_scene();
  s["robot"].erase("t_star");
  expect_error(parse_error(s.dump()), "robot.t_star", {"missing field"});
  s = base_scene();
  s["start"].erase("theta");
  expect_error(parse_error(s.dump()), "start.theta", {"missing field"});
  s = base_scene();
  s["robot"]["curves"] = json::array({s["robot"]["curves"][0]});
  expect_error(parse_error(s.dump()), "robot.curves", {"exactly two"});
}

TEST(SceneBadInput, NanAndInfinityInEveryForm) {
  for (const char* text : {"NaN", "nan", "-nan", "inf", "-Infinity", "+INF"}) {
    auto s = base_scene();
    s["obstacles"][0]["points"][0][1] = text;
    const auto e = parse_error(s.dump());
    ASSERT_TRUE(e) << text;
    EXPECT_EQ(e->json_path(), "obstacles[0].points[0][1]");
  }
  // nlohmann refuses NaN / Infinity literals as malformed JSON: a parse error with a position.
  expect_error(parse_error(R"({"format": "kcontact-scene/1", "x": Infinity})"), "$", {"malformed JSON", "column"});
}

TEST(SceneBadInput, HugeValuesInEveryNumericField) {
  const std::vector<std::pair<std::vector<std::string>, json>> where = {
      {{"robot", "curves", "0", "points", "3", "1"}, 1e151},
      {{"robot", "curves", "1", "knots", "4"}, -2e200},
      {{"obstacles", "0", "knots", "8"}, "1e160"},
      {{"robot", "t_star"}, 1e300},
      {{"start", "x"}, -1e151},
      {{"start", "theta"}, "10000000000000000000000000000000000000000000000000000000000000000000000000000000000000000"
                           "00000000000000000000000000000000000000000000000000000000000000000000000000000000"},
  };
  for (const auto& [path, value] : where) {
    auto s = base_scene();
    json* j = &s;
    std::string expect;
    for (const auto& k : path) {
      const bool index = std::isdigit(static_cast<unsigned char>(k[0])) != 0;
      j = index ? &(*j)[static_cast<std::size_t>(std::stoul(k))] : &(*j)[k];
      expect += index ? "[" + k + "]" : (expect.empty() ? "" : ".") + k;
    }
    *j = value;
    SCOPED_TRACE(expect);
    expect_error(parse_error(s.dump()), expect, {"1e150"});
  }
  auto s = base_scene();
  s["obstacles"][0]["weights"] = {1, 1, 1e170, 1, 1};
  expect_error(parse_error(s.dump()), "obstacles[0].weights[2]", {"1e150"});
  auto im = implicit_scene();
  im["robot"]["box"][2] = 5e150;
  expect_error(parse_error(im.dump()), "robot.box[2]", {"1e150"});
  im = implicit_scene();
  im["robot"]["polys"][0]["monomials"][1][2] = "-3e151";
  expect_error(parse_error(im.dump()), "robot.polys[0].monomials[1][2]", {"1e150"});
  // Absurd exponents in exact strings are refused before any big-number arithmetic.
  s = base_scene();
  s["robot"]["curves"][0]["points"][0][0] = "1e-99999";
  expect_error(parse_error(s.dump()), "robot.curves[0].points[0][0]", {"exponent"});
}

TEST(SceneBadInput, KnotVectors) {
  auto s = base_scene();
  s["obstacles"][0]["knots"] = {0, 0, 0, 0, 1, 2, 2, 2};
  expect_error(parse_error(s.dump()), "obstacles[0].knots", {"8 knots", "needs 9", "points + degree + 1"});
  s = base_scene();
  s["obstacles"][0]["knots"] = {0, 0, 0, 0, 2, 1, 2, 2, 2};
  expect_error(parse_error(s.dump()), "obstacles[0].knots[5]", {"non-decreasing"});
}

TEST(SceneBadInput, Weights) {
  auto s = base_scene();
  s["obstacles"][0]["weights"] = {1, 1, 1};
  expect_error(parse_error(s.dump()), "obstacles[0].weights", {"3 weights", "5 control points"});
  s["obstacles"][0]["weights"] = {1, 1, "-1/3", 1, 1};
  expect_error(parse_error(s.dump()), "obstacles[0].weights[2]", {"> 0", "-1/3"});
}

TEST(SceneBadInput, DegreeBelowTwoAndTooHigh) {
  auto s = base_scene();
  s["robot"]["curves"][0]["degree"] = -4;
  expect_error(parse_error(s.dump()), "robot.curves[0].degree", {"below 2"});
  s["robot"]["curves"][0]["degree"] = 1000000;
  expect_error(parse_error(s.dump()), "robot.curves[0].degree", {"at most"});
}

TEST(SceneBadInput, KinkNamesTheParameter) {
  const auto e = error_of([] { kc::read_scene(kData + "/bad/kink.json"); });
  expect_error(e, "obstacles[0].knots[3]", {"kink", "u = 1", "C^1"});
}

TEST(SceneBadInput, RobotMustBeClosedAndCounterClockwise) {
  const std::string file = kData + "/bad/clockwise_robot.json";
  const auto e = error_of([&] { kc::read_scene(file); });
  expect_error(e, "robot.curves[1]", {"clockwise", "signed area", "solid on the left"});
  // The message offers the exact command.
  ASSERT_TRUE(e);
  EXPECT_NE(e->message().find("kcontact validate " + file + " --fix-orientation -o FIXED.json"), std::string::npos);
}

TEST(SceneFixOrientation, ReversedCurveValidates) {
  kc::SceneReadOptions fix;
  fix.fix_orientation = true;
  const Scene s = kc::read_scene(kData + "/bad/clockwise_robot.json", fix);
  ASSERT_EQ(s.robot.curves.size(), 2u);
  EXPECT_GT(s.robot.curves[0].signed_area(), 0);
  EXPECT_GT(s.robot.curves[1].signed_area(), 0);
  bool noted = false;
  for (const auto& n : s.notes) noted = noted || n.find("robot.curves[1]: reversed") != std::string::npos;
  EXPECT_TRUE(noted);
  // The written scene reads back without the option and is CCW.
  const std::string text = kc::write_scene(s);
  const Scene again = kc::parse_scene(text, "fixed.json");
  EXPECT_GT(again.robot.curves[1].signed_area(), 0);
  EXPECT_EQ(kc::write_scene(again), text);
}

TEST(SceneFixOrientation, SurfaceRobot) {
  json s = json::parse(slurp(kData + "/good/small_surface.json"));
  ASSERT_NO_THROW(kc::parse_scene(s.dump(), "surface.json"));
  auto& rows = s["robot"]["surface"]["points"];
  json reversed = json::array();
  for (auto it = rows.rbegin(); it != rows.rend(); ++it) reversed.push_back(*it);
  rows = reversed;
  expect_error(parse_error(s.dump()), "robot.surface", {"clockwise", "--fix-orientation"});
  kc::SceneReadOptions fix;
  fix.fix_orientation = true;
  const Scene fixed = kc::parse_scene(s.dump(), "surface.json", fix);
  EXPECT_GT(kc::robot_curve_at(fixed.robot, 0.5).signed_area(), 0);
  EXPECT_NO_THROW(kc::parse_scene(kc::write_scene(fixed), "fixed.json"));
}

TEST(SceneBadInput, SurfaceDeformationDomain) {
  json s = json::parse(slurp(kData + "/good/small_surface.json"));
  s["robot"]["surface"]["knots"][1] = {0, 0, 2, 2};
  expect_error(parse_error(s.dump()), "robot.surface.knots[1]", {"[0, 1]", "[0, 2]"});
  s = json::parse(slurp(kData + "/good/small_surface.json"));
  s["robot"]["surface"]["points"][3].erase(0);
  expect_error(parse_error(s.dump()), "robot.surface.points[3]", {"equal length"});
}

TEST(SceneBadInput, TStar) {
  auto s = base_scene();
  s["robot"]["t_star"] = -0.25;
  expect_error(parse_error(s.dump()), "robot.t_star", {"[0, 1]", "-0.25"});
  s["robot"]["t_star"] = {0.5, "1/2"};
  expect_error(parse_error(s.dump()), "robot.t_star[1]", {"distinct"});
  s["robot"]["t_star"] = true;
  expect_error(parse_error(s.dump()), "robot.t_star", {"non-empty list"});
  s["robot"]["t_star"] = {0, "4/3"};
  expect_error(parse_error(s.dump()), "robot.t_star[1]", {"[0, 1]", "4/3"});
}

TEST(SceneBadInput, StartAndGoal) {
  auto s = base_scene();
  s["goal"] = {{"x", 0}, {"y", 0}, {"theta", 0}, {"t", -1}};
  expect_error(parse_error(s.dump()), "goal.t", {"[0, 1]"});
  s = base_scene();
  s["start"]["y"] = "NaN";
  expect_error(parse_error(s.dump()), "start.y", {"NaN"});
}

TEST(SceneBadInput, ImplicitMonomials) {
  auto s = implicit_scene();
  s["robot"]["polys"][0]["monomials"][0][1] = 1.5;
  expect_error(parse_error(s.dump()), "robot.polys[0].monomials[0][1]", {"non-negative integer", "1.5"});
  s = implicit_scene();
  s["robot"]["polys"][0]["monomials"][0][0] = "2";
  expect_error(parse_error(s.dump()), "robot.polys[0].monomials[0][0]", {"non-negative integer"});
  s = implicit_scene();
  s["robot"]["polys"][0]["monomials"][1] = {2, 0, 1, 1};
  expect_error(parse_error(s.dump()), "robot.polys[0].monomials[1]", {"[i, j, c]", "4 entries"});
  s = implicit_scene();
  s["robot"]["polys"][1]["monomials"][0][0] = 1000;
  expect_error(parse_error(s.dump()), "robot.polys[1].monomials[0][0]", {"at most"});
  // implicit-volume: four entries per monomial.
  json v = implicit_scene();
  v["robot"] = {{"kind", "implicit-volume"},
                {"t_star", 0},
                {"box", {-1, -1, 1, 1}},
                {"poly", {{"monomials", {{2, 0, 0, 1}, {0, 2, 0, 1}, {0, 0, "-1/4"}}}}}};
  expect_error(parse_error(v.dump()), "robot.poly.monomials[2]", {"[i, j, k, c]"});
  v["robot"]["poly"]["monomials"][2] = {0, 0, 0, "-1/4"};
  EXPECT_NO_THROW(kc::parse_scene(v.dump(), "volume.json"));
}

TEST(SceneBadInput, ImplicitBox) {
  auto s = implicit_scene();
  s["robot"]["box"] = {-1, 1, 1, 1};
  expect_error(parse_error(s.dump()), "robot.box", {"ymin < ymax"});
  s["robot"]["box"] = {-1, 1, 1};
  expect_error(parse_error(s.dump()), "robot.box", {"4 entries"});
  // A box cutting through the robot: a corner with V < 0 is a counterexample.
  expect_error(error_of([] { kc::read_scene(kData + "/bad/box_not_bounding.json"); }), "robot.box", {"does not bound"});
  // A box the robot touches (x^2 + y^2 - 1/4 on [-1/2, 1] x [-1, 1]: V = 0 at (-1/2, 0)) does not
  // bound it either: V must be > 0 on the boundary.
  s = implicit_scene();
  s["robot"]["box"] = {"-1/2", -1, 1, 1};
  expect_error(parse_error(s.dump()), "robot.box", {"does not bound", "x = xmin"});
  // V > 0 on the boundary but only by 1e-30 (the box's left edge 1e-30 beyond the disc, with no
  // split point at y = 0): Bernstein range cannot prove it at the depth allowed, and says so.
  s = implicit_scene();
  s["robot"]["box"] = {"-0.500000000000000000000000000001", -1, 1, "7/10"};
  expect_error(parse_error(s.dump()), "robot.box", {"cannot prove", "x = xmin", "Bernstein"});
}

TEST(SceneBadInput, ImplicitRobotEmptyAtTStar) {
  auto s = implicit_scene();
  s["robot"]["t_star"] = {0, 1};
  s["robot"]["polys"][1]["monomials"] = {{2, 0, 1}, {0, 2, 1}, {0, 0, 1}};
  expect_error(parse_error(s.dump()), "robot.polys", {"empty at t = 1"});
}

TEST(SceneBadInput, OnlySceneErrorsForGarbage) {
  const std::vector<std::string> garbage = {
      "\xff\xfe{}", "{\"format\": \"kcontact-scene/1\", \"robot\": 7}", std::string(200000, '['), "{\"a\":\"\\ud800\"}",
      "{\"format\": \"kcontact-scene/1\", \"robot\": {\"kind\": \"implicit-blend\", \"t_star\": 0, \"polys\": [{}, {}]}}",
      "null", "1e999999", "\"kcontact-scene/1\""};
  for (const auto& g : garbage) EXPECT_TRUE(parse_error(g).has_value()) << g.substr(0, 60);
}

// ---- notes, numbers, round trips -----------------------------------------------------------

TEST(SceneNotes, MakeCompatibleIsRecorded) {
  json s = base_scene();
  // Blend the cubic B-spline square into an exact rational quadratic circle (degree 2, other knots).
  s["robot"]["curves"][1] = json::parse(slurp(kData + "/good/circle_curve.json"));
  const Scene scene = kc::parse_scene(s.dump(), "blend.json");
  ASSERT_FALSE(scene.notes.empty());
  bool compat = false;
  for (const auto& n : scene.notes) compat = compat || n.rfind("robot.curves: made compatible: ", 0) == 0;
  EXPECT_TRUE(compat);
  const auto& c0 = scene.robot.curves[0];
  const auto& c1 = scene.robot.curves[1];
  EXPECT_EQ(c0.degree(), c1.degree());
  EXPECT_EQ(c0.knots(), c1.knots());
  // The blend of curves with different weights is the exact product form: check it pointwise.
  for (double t : {0.25, 0.5, 0.8}) {
    const kc::NurbsCurve b = kc::robot_curve_at(scene.robot, t);
    EXPECT_TRUE(b.validate(2).empty());
    EXPECT_GT(b.signed_area(), 0);
    for (double f : {0.1, 0.37, 0.5, 0.93}) {
      const double u = c0.domain_lo().to_double() + f * (c0.domain_hi().to_double() - c0.domain_lo().to_double());
      const auto p0 = c0.evaluate(u), p1 = c1.evaluate(u), pb = b.evaluate(u);
      EXPECT_NEAR(pb[0], (1 - t) * p0[0] + t * p1[0], 1e-12);
      EXPECT_NEAR(pb[1], (1 - t) * p0[1] + t * p1[1], 1e-12);
    }
  }
  // Written compatible, read again: no more notes, same text.
  const std::string text = kc::write_scene(scene);
  const Scene again = kc::parse_scene(text, "blend2.json");
  for (const auto& n : again.notes) EXPECT_EQ(n.find("made compatible"), std::string::npos) << n;
  EXPECT_EQ(kc::write_scene(again), text);
}

TEST(SceneNotes, UnknownFieldsAreIgnoredAndListed) {
  auto s = base_scene();
  s["colour"] = "red";
  s["robot"]["curves"][0]["weight"] = {1};
  const Scene scene = kc::parse_scene(s.dump(), "extra.json");
  ASSERT_EQ(scene.notes.size(), 2u);
  EXPECT_NE(scene.notes[0].find("\"colour\""), std::string::npos);
  EXPECT_NE(scene.notes[1].find("robot.curves[0].\"weight\""), std::string::npos);
}

TEST(SceneNumbers, ExactStringsRoundTrip) {
  auto s = base_scene();
  s["obstacles"][0]["points"][2] = {"1/3", "0.1"};
  s["robot"]["t_star"] = "1/3";
  const Scene scene = kc::parse_scene(s.dump(), "exact.json");
  EXPECT_EQ(scene.obstacles[0].points()[2][0], kc::Rational(1, 3));
  EXPECT_EQ(scene.obstacles[0].points()[2][1], kc::Rational(1, 10));
  EXPECT_EQ(kc::t_star_exact_at(scene.robot, 0), kc::Rational(1, 3));
  const json out = json::parse(kc::write_scene(scene));
  EXPECT_EQ(out["obstacles"][0]["points"][2][0], "1/3");
  EXPECT_EQ(out["obstacles"][0]["points"][2][1], "1/10");
  EXPECT_EQ(out["robot"]["t_star"], "1/3");
  // Leading zeros are decimal (not an octal prefix): "0.10" is 1/10, "0.09" is 9/100, "010/3" is 10/3.
  s["obstacles"][0]["points"][3] = {"0.10", "0.09"};
  s["obstacles"][0]["points"][4] = {"010/3", "-0.5e1"};
  const Scene z = kc::parse_scene(s.dump(), "zeros.json");
  EXPECT_EQ(z.obstacles[0].points()[3][0], kc::Rational(1, 10));
  EXPECT_EQ(z.obstacles[0].points()[3][1], kc::Rational(9, 100));
  EXPECT_EQ(z.obstacles[0].points()[4][0], kc::Rational(10, 3));
  EXPECT_EQ(z.obstacles[0].points()[4][1], kc::Rational(-5));
  for (const char* bad : {"1/0", "1.2.3", "e5", "0x10", "1/-2", " 1", ""}) {
    s["obstacles"][0]["points"][4][0] = bad;
    expect_error(parse_error(s.dump()), "obstacles[0].points[4][0]", {"expected a number"});
  }
  // Doubles stay JSON numbers with their exact binary value.
  EXPECT_TRUE(out["obstacles"][0]["points"][1][1].is_number());
  EXPECT_EQ(kc::Rational(out["obstacles"][0]["points"][1][1].get<double>()), kc::Rational(-1.2));
}

TEST(SceneRoundTrip, EveryShippedScene) {
  const auto scenes = shipped_scenes();
  ASSERT_GE(scenes.size(), 8u);
  for (const auto& path : scenes) {
    SCOPED_TRACE(path);
    const Scene s = kc::read_scene(path);
    const std::string text = kc::write_scene(s);
    const Scene again = kc::parse_scene(text, path);
    EXPECT_EQ(kc::write_scene(again), text);
    EXPECT_EQ(again.obstacles.size(), s.obstacles.size());
    EXPECT_EQ(again.robot.kind, s.robot.kind);
    EXPECT_EQ(again.robot.t_star, s.robot.t_star);
    for (std::size_t i = 0; i < s.obstacles.size(); ++i) {
      EXPECT_EQ(again.obstacles[i].knots(), s.obstacles[i].knots());
      EXPECT_EQ(again.obstacles[i].points(), s.obstacles[i].points());
      EXPECT_EQ(again.obstacles[i].weights(), s.obstacles[i].weights());
      EXPECT_EQ(again.obstacles[i].closed(), s.obstacles[i].closed());
    }
    EXPECT_EQ(again.start.has_value(), s.start.has_value());
    EXPECT_EQ(again.description, s.description);
    // Shipped scenes are stored in the canonical layout, with nothing for the reader to change.
    EXPECT_EQ(text, slurp(path));
    EXPECT_TRUE(s.notes.empty());
  }
}

TEST(SceneOrientation, ShippedRobotsRunCounterClockwise) {
  for (const auto& path : shipped_scenes()) {
    SCOPED_TRACE(path);
    const Scene s = kc::read_scene(path);
    if (s.robot.kind != kc::RobotKind::ParametricBlend && s.robot.kind != kc::RobotKind::ParametricSurface) continue;
    std::vector<double> ts{0.0, 0.5, 1.0};
    ts.insert(ts.end(), s.robot.t_star.begin(), s.robot.t_star.end());
    for (double t : ts) {
      const kc::NurbsCurve c = kc::robot_curve_at(s.robot, t);
      EXPECT_TRUE(c.closed());
      EXPECT_GT(c.signed_area(), 0) << "t = " << t;
    }
  }
}

TEST(SceneSummary, MentionsEveryPart) {
  const Scene s = kc::read_scene(kScenes + "/deformable-corridor.json");
  const std::string sum = kc::scene_summary(s);
  for (const char* w : {"parametric-blend", "degree 2", "9 control points", "rational", "4 Bezier pieces", "CCW", "CW",
                        "wall", "t_star: 0, 1", "start:", "goal:", "control box"})
    EXPECT_NE(sum.find(w), std::string::npos) << w;
  const Scene im = kc::read_scene(kScenes + "/implicit-blend-split.json");
  EXPECT_NE(kc::scene_summary(im).find("box bounds the robot"), std::string::npos);
}

// ---- rendering -----------------------------------------------------------------------------

TEST(SceneRender, ContourOfACircle) {
  const auto loops = kc::contour_zero_set([](double x, double y) { return x * x + y * y - 0.25; }, {-1, -1, 1, 1}, 64);
  ASSERT_EQ(loops.size(), 1u);
  ASSERT_GT(loops[0].size(), 20u);
  EXPECT_EQ(loops[0].front(), loops[0].back());  // closed
  for (const auto& p : loops[0]) EXPECT_NEAR(std::hypot(p[0], p[1]), 0.5, 0.01);
  // Two discs: two loops.
  const auto two = kc::contour_zero_set(
      [](double x, double y) { return ((x - 0.5) * (x - 0.5) + y * y - 0.09) * ((x + 0.5) * (x + 0.5) + y * y - 0.09); },
      {-1, -1, 1, 1}, 80);
  EXPECT_EQ(two.size(), 2u);
}

TEST(SceneRender, EveryShippedSceneDraws) {
  for (const auto& path : shipped_scenes()) {
    SCOPED_TRACE(path);
    const std::string svg = kc::render_svg(kc::read_scene(path));
    EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
    EXPECT_NE(svg.find("</svg>"), std::string::npos);
    EXPECT_NE(svg.find("robot at t = 0"), std::string::npos);
    EXPECT_EQ(svg.find("nan"), std::string::npos);
    EXPECT_EQ(svg.find("inf"), std::string::npos);
  }
  const std::string corridor = kc::render_svg(kc::read_scene(kScenes + "/deformable-corridor.json"));
  EXPECT_NE(corridor.find("fill-rule=\"evenodd\""), std::string::npos);  // the wall's shaded outside
  EXPECT_NE(corridor.find("start (x, y, theta, t)"), std::string::npos);
  EXPECT_NE(corridor.find("goal (x, y, theta, t)"), std::string::npos);
}

}  // namespace
