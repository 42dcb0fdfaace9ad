// kcontact-system/1 reader and kcontact-roots/1 writer: every bad input names the JSON path.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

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
}
