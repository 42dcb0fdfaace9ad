#pragma once
// Scenes in the `kcontact-scene/1` format (DESIGN.md section 6): read, validate, write.
//
// Reading is validation: parse_scene / read_scene return a scene only when every check below
// passed, and throw SceneError (one line "FILE: JSON.PATH: problem") otherwise. No other exception
// type leaves them for any input text (the fuzzer in tests/fuzz/ holds them to that).
//
// Numbers: a JSON number is taken at its exact binary value; a string "p/q" or a decimal string
// ("0.1" is exactly 1/10) is read exactly as an extension. Every number must be finite with
// |x| <= 1e150 (larger values would overflow the constraint arithmetic).
//
// Checks, in the order they are made (the first failure is reported):
//   - the text is JSON (parse errors give line and column); the top level is an object;
//   - `format` is "kcontact-scene/1";
//   - types and presence of every field; unknown fields are ignored and listed in Scene::notes;
//   - CURVE: degree is an integer in [2, kMaxDegree]; at least degree + 1 points, each [x, y];
//     knots.size() == points + degree + 1; knots non-decreasing; weights (optional) one per point,
//     each > 0; then NurbsCurve::validate (multiplicities, C^1 at interior knots, `closed`);
//   - robot kinds (the four of RobotKind):
//       parametric-blend: two closed, counter-clockwise curves, made compatible (notes record
//         what make_compatible did), and the blend counter-clockwise at each t_star;
//       parametric-surface: surface validate; t domain exactly [0, 1]; the iso-curves at t = 0,
//         at each t breakpoint, at each t_star and at t = 1 closed (C^1) and counter-clockwise;
//       implicit-blend / implicit-volume: monomials with non-negative integer exponents, a box
//         with xmin < xmax and ymin < ymax, a certified proof that V(x, y, t) > 0 on the box
//         boundary for all t in [0, 1] (Bernstein range with subdivision), and a point of the box
//         with V < 0 at each t_star (exact evaluation at a sampled point);
//   - t_star: a number or a non-empty list of distinct numbers, each in [0, 1];
//   - start / goal (optional): {x, y, theta, t}, all four present, t in [0, 1];
//   - obstacles: a list of CURVEs, open or closed (closed ones may run either way: CCW is a solid
//     blob, CW a wall around the free space).
#include <array>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "kcontact/bezier/nurbs_curve.hpp"
#include "kcontact/bezier/nurbs_surface.hpp"
#include "kcontact/contact/deformable_contact.hpp"
#include "kcontact/contact/implicit_contact.hpp"
#include "kcontact/kernel/rational.hpp"

namespace kc {

/// A bad scene: names the file, the JSON path (e.g. "robot.curves[1].knots"; "$" for the document
/// as a whole) and the problem. what() is the one-line message "FILE: PATH: MESSAGE".
class SceneError : public std::runtime_error {
 public:
  SceneError(std::string file, std::string json_path, std::string message);
  const std::string& file() const { return file_; }
  const std::string& json_path() const { return path_; }
  const std::string& message() const { return message_; }

 private:
  std::string file_, path_, message_;
};

enum class RobotKind { ParametricBlend, ParametricSurface, ImplicitBlend, ImplicitVolume };
/// The `kind` spelling in the scene file ("parametric-blend", ...).
const char* to_string(RobotKind k);

/// sum c x^i y^j (robot interior where < 0); exps = {i, j}.
struct ImplicitPoly2 {
  struct Term { int i, j; Rational c; };
  std::vector<Term> terms;  ///< sorted by (i, j), distinct exponents, no zero coefficient
  double evaluate(double x, double y) const;
  Rational evaluate_exact(const Rational& x, const Rational& y) const;
};
/// sum c x^i y^j t^k.
struct ImplicitPoly3 {
  struct Term { int i, j, k; Rational c; };
  std::vector<Term> terms;  ///< sorted by (i, j, k), distinct exponents, no zero coefficient
  double evaluate(double x, double y, double t) const;
  Rational evaluate_exact(const Rational& x, const Rational& y, const Rational& t) const;
};

struct Robot {
  RobotKind kind = RobotKind::ParametricBlend;
  std::vector<NurbsCurve> curves;      ///< parametric-blend: exactly two, made compatible
  NurbsSurface surface;                ///< parametric-surface
  std::vector<ImplicitPoly2> polys;    ///< implicit-blend: exactly two
  ImplicitPoly3 poly;                  ///< implicit-volume
  std::array<Rational, 4> box{};       ///< implicit kinds: xmin, ymin, xmax, ymax
  std::vector<double> t_star{0.0};     ///< one or more rigid slices, each in [0, 1]
  /// The same slices exactly as written (a "1/3" string stays 1/3). When its size differs from
  /// t_star (a robot built in memory), writers and users take Rational(t_star[i]).
  std::vector<Rational> t_star_exact{Rational(0)};
};

/// t_star[i] as an exact rational (t_star_exact when consistent, else the double's exact value).
Rational t_star_exact_at(const Robot& robot, std::size_t i);

/// The implicit robot's function V(x, y, t) (implicit kinds only): for implicit-blend
/// (1 - t) P1(x, y) + t P2(x, y).
double implicit_value(const Robot& robot, double x, double y, double t);
Rational implicit_value_exact(const Robot& robot, const Rational& x, const Rational& y, const Rational& t);

/// V(x, y, t) at a fixed t as double monomials (implicit kinds; for sampling and drawing only).
struct SliceTerm {
  int i, j;
  double c;
};
std::vector<SliceTerm> implicit_slice(const Robot& robot, double t);
/// The slice at t exactly (implicit-blend (1 - t) P1 + t P2, implicit-volume V(x, y, t)) with
/// the robot's box; zero coefficients dropped.
ImplicitRobotSlice implicit_slice_exact(const Robot& robot, const Rational& t);
/// The slice on the (n+1) x (n+1) grid x_a = xmin + a (xmax - xmin) / n, y_b likewise over
/// box = {xmin, ymin, xmax, ymax}: value (a, b) at index b (n + 1) + a. Power tables, so the cost
/// is (n+1)^2 multiply-adds per term.
std::vector<double> implicit_slice_grid(const std::vector<SliceTerm>& slice, const std::array<double, 4>& box, int n);

struct Configuration {
  double x = 0, y = 0, theta = 0, t = 0;
};

struct Scene {
  std::string source;  ///< the file it was read from ("" if built in memory)
  Robot robot;
  std::vector<NurbsCurve> obstacles;
  std::optional<Configuration> start, goal;
  std::vector<std::string> notes;        ///< what the reader changed or ignored (blend made compatible, ...)
  std::vector<std::string> description;  ///< the optional top-level "description" (free text, round-tripped)
  std::vector<std::string> checks;       ///< certified facts established while reading (for the summary)
};

/// Limits on the input size (a scene beyond them is rejected with a SceneError, not processed).
inline constexpr int kMaxDegree = 30;            ///< NURBS degree (either direction)
inline constexpr int kMaxControlPoints = 4096;   ///< per curve, per surface (nu * nt)
inline constexpr int kMaxObstacles = 1024;
inline constexpr int kMaxExponent = 24;          ///< per variable in an implicit polynomial
inline constexpr int kMaxMonomials = 1024;
inline constexpr int kMaxTStar = 64;
inline constexpr std::size_t kMaxNumberText = 256;  ///< characters of an exact number string
/// Exact validation costs about points * (degree + 1)^2 rational operations per curve (knot
/// insertion into Bezier form); these bound it per curve (or surface: nu nt (du+1)^2 (dt+1)) and
/// in total, so that reading any file takes at most a few seconds.
inline constexpr long long kMaxCurveWork = 1LL << 17;
inline constexpr long long kMaxSceneWork = 1LL << 19;

struct SceneReadOptions {
  /// Reverse clockwise robot curves (parametric kinds) instead of rejecting them; each reversal is
  /// recorded in Scene::notes. What `kcontact validate --fix-orientation` uses.
  bool fix_orientation = false;
};

/// Reads and fully validates a scene file. Throws SceneError on every bad input.
Scene read_scene(const std::string& path, const SceneReadOptions& options = {});
/// Same, from text; `name` stands for the file in messages.
Scene parse_scene(const std::string& text, const std::string& name, const SceneReadOptions& options = {});
/// Writes `kcontact-scene/1` (round-trips through parse_scene to an equal scene). Numbers that are
/// exactly doubles are written as JSON numbers, others as exact "p/q" strings.
std::string write_scene(const Scene& scene);

/// Robot boundary at deformation t as a closed curve (parametric kinds only; DomainError
/// otherwise). Exact for the given double t. For a blend of curves with different weights the
/// result is the exact product form, of twice the degree, as joined rational Bezier pieces.
NurbsCurve robot_curve_at(const Robot& robot, double t);
NurbsCurve robot_curve_at(const Robot& robot, const Rational& t);

/// The robot's boundary family as exact rational Bezier patches in (u, t) (parametric kinds
/// only; DomainError otherwise): surface_patches of the surface, or blend_patches of the two
/// curves. What the deformable contact systems (deformable_contact.hpp) are built from.
std::vector<RobotPatch> robot_patches(const Robot& robot);
/// The implicit robot's V(x, y, t) as one family (implicit kinds only; DomainError otherwise):
/// implicit-blend (1 - t) P1 + t P2 expanded into monomials x^i y^j t^k, with the robot's box.
ImplicitRobotFamily implicit_family_exact(const Robot& robot);

/// The surface traversed backwards in u (same point set at every t; orientation reversed).
NurbsSurface reversed_in_u(const NurbsSurface& s);

/// Human-readable summary printed by `kcontact validate` (multi-line, ends with a newline).
std::string scene_summary(const Scene& scene);

}  // namespace kc
