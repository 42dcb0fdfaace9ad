#pragma once
// Scenes in the `kcontact-scene/1` format (DESIGN.md section 6): read, validate, write.
#include <array>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "kcontact/bezier/nurbs_curve.hpp"
#include "kcontact/bezier/nurbs_surface.hpp"
#include "kcontact/kernel/rational.hpp"

namespace kc {

/// A bad scene: names the file, the JSON path (e.g. "robot.curves[1].knots") and the problem.
/// what() is the one-line message "FILE: PATH: MESSAGE".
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
const char* to_string(RobotKind k);

/// sum c x^i y^j (robot interior where < 0); exps = {i, j}.
struct ImplicitPoly2 {
  struct Term { int i, j; Rational c; };
  std::vector<Term> terms;
  double evaluate(double x, double y) const;
};
/// sum c x^i y^j t^k.
struct ImplicitPoly3 {
  struct Term { int i, j, k; Rational c; };
  std::vector<Term> terms;
  double evaluate(double x, double y, double t) const;
};

struct Robot {
  RobotKind kind = RobotKind::ParametricBlend;
  std::vector<NurbsCurve> curves;      ///< parametric-blend: exactly two, made compatible
  NurbsSurface surface;                ///< parametric-surface
  std::vector<ImplicitPoly2> polys;    ///< implicit-blend: exactly two
  ImplicitPoly3 poly;                  ///< implicit-volume
  std::array<Rational, 4> box{};       ///< implicit kinds: xmin, ymin, xmax, ymax
  std::vector<double> t_star{0.0};     ///< one or more rigid slices, each in [0, 1]
};

struct Configuration {
  double x = 0, y = 0, theta = 0, t = 0;
};

struct Scene {
  std::string source;  ///< the file it was read from ("" if built in memory)
  Robot robot;
  std::vector<NurbsCurve> obstacles;
  std::optional<Configuration> start, goal;
  std::vector<std::string> notes;  ///< what the reader changed (e.g. blend made compatible)
};

/// Reads and fully validates a scene file. Throws SceneError on every bad input.
Scene read_scene(const std::string& path);
/// Same, from text; `name` stands for the file in messages.
Scene parse_scene(const std::string& text, const std::string& name);
/// Writes `kcontact-scene/1` (round-trips through parse_scene to an equal scene).
std::string write_scene(const Scene& scene);

/// Robot boundary at deformation t as a closed curve (parametric kinds only).
NurbsCurve robot_curve_at(const Robot& robot, double t);

}  // namespace kc
