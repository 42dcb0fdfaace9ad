// The `kcontact` executable.
//
//   kcontact validate SCENE [--fix-orientation] [-o OUT]   summary of a scene (exit 1 if it is bad)
//   kcontact render SCENE -o OUT.svg [--width PX]          SVG drawing of a scene
//   kcontact solve SYSTEM [--json] [--kernel K] [...]      roots or solution curves of a kcontact-system/1 system
//   kcontact graph SCENE --rigid -o DIR [...]              the rigid 2-contact motion graph at each t*:
//                                                          DIR/graph.json, stats.json, graph.svg
//
// Exit status: 0 success; 1 bad input (the SceneError line on stderr) or an output file that cannot
// be written; 2 usage error; 3 internal error (failed start-up self-check, or a bug: please report).
//
// Subcommands live in one table (kCommands): each is one entry with its own configure/run pair.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <iostream>
#include <string>

#include "kcontact/app/graph_command.hpp"
#include "kcontact/app/render.hpp"
#include "kcontact/app/scene.hpp"
#include "kcontact/app/solve_command.hpp"
#include "kcontact/kernel/self_check.hpp"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitBadInput = 1;
constexpr int kExitUsage = 2;
constexpr int kExitInternal = 3;

/// A number bound check whose message says the bound (CLI11's NonNegativeNumber and
/// PositiveNumber print a range up to the largest double, which reads "0 not in range 0 to ...").
CLI::Validator number_at_least(double low, bool strict) {
  const std::string what = strict ? "a number > " : "a number >= ";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", low);
  const std::string bound = what + buf;
  return CLI::Validator(
      [low, strict, bound](std::string& text) -> std::string {
        char* end = nullptr;
        const double x = std::strtod(text.c_str(), &end);
        if (text.empty() || end == nullptr || *end != '\0' || !std::isfinite(x)) return "'" + text + "' is not a finite number";
        if (strict ? !(x > low) : !(x >= low)) return "'" + text + "' is not " + bound;
        return std::string();
      },
      strict ? "POSITIVE" : "NONNEGATIVE");
}
const CLI::Validator kNonNegative = number_at_least(0, false);
const CLI::Validator kPositive = number_at_least(0, true);

/// Every option of every subcommand (each subcommand binds the ones it uses).
struct CliArgs {
  std::string scene;
  std::string output;
  bool fix_orientation = false;
  int width_px = 900;
  kc::SolveCommandOptions solve;
  kc::GraphCommandOptions graph;
};

/// Writes `text` to `path`; throws SceneError-like failure as a std::runtime_error with a message.
bool write_file(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return false;
  out << text;
  out.close();
  return static_cast<bool>(out);
}

// ---- validate -------------------------------------------------------------------------------

void configure_validate(CLI::App& cmd, CliArgs& a) {
  cmd.add_option("SCENE", a.scene, "scene file (kcontact-scene/1)")->required();
  auto* out = cmd.add_option("-o,--output", a.output, "write the validated scene (normalised) to this file");
  cmd.add_flag("--fix-orientation", a.fix_orientation,
               "reverse clockwise robot curves instead of rejecting them (needs -o)")
      ->needs(out);
}

int run_validate(const CliArgs& a) {
  kc::SceneReadOptions options;
  options.fix_orientation = a.fix_orientation;
  const kc::Scene scene = kc::read_scene(a.scene, options);
  std::cout << kc::scene_summary(scene);
  if (!a.output.empty()) {
    const std::string text = kc::write_scene(scene);
    // The written scene must read back as a valid scene (it is what later commands will read).
    kc::parse_scene(text, a.output);
    if (!write_file(a.output, text)) {
      std::cerr << "kcontact: cannot write " << a.output << "\n";
      return kExitBadInput;
    }
    std::cout << "wrote " << a.output << "\n";
  }
  std::cout << "ok\n";
  return kExitOk;
}

// ---- render ---------------------------------------------------------------------------------

void configure_render(CLI::App& cmd, CliArgs& a) {
  cmd.add_option("SCENE", a.scene, "scene file (kcontact-scene/1)")->required();
  cmd.add_option("-o,--output", a.output, "SVG file to write")->required();
  cmd.add_option("--width", a.width_px, "width of the drawing in pixels")->check(CLI::Range(100, 20000));
}

int run_render(const CliArgs& a) {
  const kc::Scene scene = kc::read_scene(a.scene);
  kc::RenderOptions options;
  options.width_px = a.width_px;
  if (!write_file(a.output, kc::render_svg(scene, options))) {
    std::cerr << "kcontact: cannot write " << a.output << "\n";
    return kExitBadInput;
  }
  std::cout << "wrote " << a.output << "\n";
  return kExitOk;
}

// ---- solve ----------------------------------------------------------------------------------

void configure_solve(CLI::App& cmd, CliArgs& a) {
  auto& s = a.solve;
  cmd.add_option("SYSTEM", s.path, "polynomial system (kcontact-system/1)")->required();
  cmd.add_flag("--json", s.json,
               "print JSON instead of a report: kcontact-roots/1 (square systems) or kcontact-curves/1 "
               "(one unknown more than equations)");
  cmd.add_option("--kernel", s.kernel, "number kernel: float (no claims), interval, mpfr, exact")
      ->check(CLI::IsMember({"float", "interval", "mpfr", "exact"}));
  cmd.add_option("--mpfr-bits", s.mpfr_bits, "working precision of the mpfr kernel")->check(CLI::Range(53, 100000));
  cmd.add_option("--tolerance", s.solver.tolerance,
                 "square systems: stop splitting boxes narrower than this (absolute width)")
      ->check(kPositive);
  cmd.add_option("--curve-tolerance", s.curve.tolerance,
                 "curve systems: stop splitting boxes narrower than this fraction of the domain (a box that "
                 "small which fails the tests becomes an uncertified vertex)")
      ->check(CLI::Range(1e-15, 1.0));
  // The budgets and --progress reach both solvers.
  cmd.add_option_function<std::size_t>(
         "--max-boxes", [&s](std::size_t n) { s.solver.max_boxes = s.curve.max_boxes = n; },
         "budget: boxes to examine (partial results are marked)");
  cmd.add_option_function<double>(
         "--time-limit", [&s](double t) { s.solver.time_limit_seconds = s.curve.time_limit_seconds = t; },
         "budget: seconds (partial results are marked)")
      ->check(kNonNegative);
  cmd.add_option("--polish-bits", s.solver.polish_bits,
                 "square systems: also polish and prove certified roots in MPFR (>= 100 bits)")
      ->check(CLI::Range(100, 100000));
  cmd.add_option("--sample-spacing", s.curve.sample_spacing,
                 "curve systems: largest distance between consecutive samples, as a fraction of the domain "
                 "(each unknown scaled to [0, 1])")
      ->check(CLI::Range(1e-6, 1.0));
  cmd.add_option("--certificate", s.certificate_path,
                 "curve systems: also write the subdivision certificate (kcontact-curve-certificate/0) to FILE")
      ->type_name("FILE");
  cmd.add_flag_function(
      "--no-precondition", [&s](std::int64_t) { s.solver.precondition = s.curve.precondition = false; },
      "disable preconditioning (square systems: the Krawczyk test and contraction; curves: the range of Y f)");
  cmd.add_flag("!--no-clipping", s.solver.domain_reduction, "square systems: disable projected-polyhedron clipping");
  cmd.add_flag("!--no-polynomial-no-loop", s.curve.polynomial_no_loop,
               "curve systems: run only the interval no-loop test, not also the polynomial one where it fails (more "
               "boxes where the Jacobian is ill-conditioned; for comparison)");
  cmd.add_flag("!--no-singular-curve-probe", s.curve.detect_singular_curve,
               "curve systems: do not look for singular curves (where the equations meet tangentially all along a "
               "curve: then the boxes along it are split down to the tolerance; for comparison)");
  cmd.add_flag("--zero-hull", s.curve.zero_hull,
               "curve systems: where the no-loop test fails, retry it on the zero hull (the smaller box that holds every "
               "solution in the box): far fewer boxes along ill-conditioned curves, sparser samples");
  cmd.add_flag_function(
      "--no-polynomial-krawczyk",
      [&s](std::int64_t) { s.solver.polynomial_krawczyk = s.curve.polynomial_krawczyk = false; },
      "run only the interval Krawczyk test, not also the one with I - Y J(X) narrowed to its entries' polynomial "
      "ranges where the first leaves a box open (square systems, and the face and plane solves of curve systems; "
      "for comparison)");
  cmd.add_flag_function(
      "--progress", [&s](std::int64_t) { s.solver.progress = s.curve.progress = true; }, "progress line on stderr");
}

int run_solve(const CliArgs& a) { return kc::run_solve_command(a.solve, std::cout, std::cerr); }

// ---- graph ----------------------------------------------------------------------------------

void configure_graph(CLI::App& cmd, CliArgs& a) {
  auto& g = a.graph;
  cmd.add_option("SCENE", g.scene_path, "scene file (kcontact-scene/1)")->required();
  cmd.add_option("-o,--output", g.output_dir, "directory to write graph.json, stats.json and graph.svg to (made if missing)")
      ->required()
      ->type_name("DIR");
  cmd.add_flag("--rigid", g.rigid, "the rigid 2-contact graph at each t* (required: the only graph so far)");
  cmd.add_option("--time-limit", g.graph.time_limit_seconds,
                 "budget per slice in seconds, 0 for none (a stopped build is written, marked \"budget\")")
      ->check(kNonNegative);
  cmd.add_option("--max-boxes", g.graph.max_boxes, "budget per slice: curve-solver boxes over all piece tuples")
      ->check(kPositive);
  cmd.add_option("--tuple-max-boxes", g.graph.tuple_max_boxes,
                 "budget per piece tuple: curve-solver boxes (default 50000; a capped tuple is noted and makes the "
                 "status \"budget\")")
      ->check(kPositive);
  cmd.add_option("--band-max-boxes", g.graph.band_max_boxes,
                 "budget of each band system solve certifying a band edge: curve-solver boxes (default 20000; a "
                 "capped solve leaves that edge traced in double, its reason says so)")
      ->check(kPositive);
  cmd.add_option("--band-max-work", g.graph.band_max_work,
                 "budget of each band system solve certifying a band edge: solver work units (default 500000000; "
                 "0 for none; a capped solve leaves that edge traced in double)")
      ->check(kNonNegative);
  cmd.add_option("--tuple-max-work", g.graph.tuple_max_work,
                 "budget per piece tuple: solver work units, (boxes + face-solve boxes) x the system's size "
                 "(default 2000000000, 30 s to a minute here; 0 for none). Unlike a time limit it gives the same graph on every "
                 "machine and under any load")
      ->check(kNonNegative);
  cmd.add_option("--tuple-time-limit", g.graph.tuple_time_limit_seconds,
                 "budget per piece tuple in seconds (default 0: none; the graph then depends on the machine's speed "
                 "and load)")
      ->check(kNonNegative);
  cmd.add_option("--diagonal-margin", g.graph.diagonal_margin,
                 "cell width h of the diagonal cover, as a fraction of the robot's parameter domain (0 < F < 0.5): "
                 "configurations whose two robot contacts on one obstacle are closer than 2 h are not analysed; "
                 "curves entering that band end at a diagonal-margin vertex")
      ->check(CLI::Validator(
          [](std::string& text) -> std::string {
            char* end = nullptr;
            const double f = std::strtod(text.c_str(), &end);
            if (end == text.c_str() || *end != '\0') return "not a number: " + text;
            return f > 0 && f < 0.5 ? std::string() : "must be in (0, 0.5), got " + text;
          },
          "FRACTION in (0, 0.5)"));
  cmd.add_option("--theta-weight", g.graph.theta_weight, "weight of theta in edge lengths, metric (x, y, W theta)")
      ->check(kPositive);
  cmd.add_flag_callback(
      "--obstacle-cells", [&g] { g.graph.obstacle_cells = true; },
      "parametric robots: also solve where the two robot contacts are within 2 h but the obstacle contacts are apart "
      "(obstacle cells of the same fraction of the obstacle's domain), as for a notch of the robot holding a small peg; "
      "costlier near the band");
  cmd.add_flag_callback(
      "--band-sweep", [&g] { g.graph.band_sweep = true; },
      "parametric robots: also solve the diagonal band the cover leaves out, by the band system in blown-up "
      "coordinates on each robot cell, so that the curves entering it are certified to the order-4 contacts and a curve "
      "staying inside it is found (not with --obstacle-cells)");
  cmd.add_flag_callback(
      "--no-edge-proofs", [&g] { g.graph.certify_edges = false; },
      "skip the proof of the free status along the edges (faster; every edge's free status is then sampled)");
  cmd.add_flag_callback(
      "--no-arc-exclusions", [&g] { g.graph.arc_exclusions = false; },
      "implicit robots: solve without the exclusion regions of the robot's proved monotone arcs (the same graph, "
      "slower; for comparison)");
  cmd.add_flag_callback(
      "--no-pair-signatures", [&g] { g.graph.pair_signatures = false; },
      "solve every tuple, without first dropping those that pair signatures prove empty (the same graph, slower; for "
      "comparison)");
  cmd.add_flag_callback(
      "--no-polynomial-no-loop", [&g] { g.graph.solver.polynomial_no_loop = false; },
      "curve solves: run only the interval no-loop test, not also the polynomial one where it fails (more boxes "
      "where the Jacobian is ill-conditioned, so more tuples stop at their caps; for comparison)");
  cmd.add_flag_callback(
      "--no-singular-curve-probe", [&g] { g.graph.solver.detect_singular_curve = false; },
      "curve solves: do not look for singular 2-contact curves (an ellipse in a circle of its major diameter: such "
      "a tuple is then subdivided down to its caps or the tolerance instead of being reported degenerate; for "
      "comparison)");
  cmd.add_flag_callback(
      "--zero-hull", [&g] { g.graph.solver.zero_hull = true; },
      "curve solves: where the no-loop test fails, retry it on the zero hull (the smaller box that holds every "
      "solution in the box): far fewer boxes along ill-conditioned curves, but sparser samples, and the edge proofs "
      "between them can take far longer");
  cmd.add_flag_callback(
      "--no-polynomial-krawczyk", [&g] { g.graph.solver.polynomial_krawczyk = false; },
      "curve solves: their face and plane solves run only the interval Krawczyk test, not also the one with "
      "I - Y J(X) narrowed to its entries' polynomial ranges where the first leaves a box open (more boxes where "
      "the Jacobian is ill-conditioned; for comparison)");
  cmd.add_flag("--progress", g.graph.progress, "progress line on stderr");
}

int run_graph(const CliArgs& a) { return kc::run_graph_command(a.graph, std::cout, std::cerr); }

// ---- the subcommand table ---------------------------------------------------------------------

struct Command {
  const char* name;
  const char* summary;
  void (*configure)(CLI::App&, CliArgs&);
  int (*run)(const CliArgs&);
};

constexpr Command kCommands[] = {
    {"validate", "read and check a scene; print a summary (curves, Bezier pieces, orientation, boxes)",
     configure_validate, run_validate},
    {"render", "draw a scene as SVG: obstacles (solid side shaded), robot at t = 0, t*, 1, start/goal",
     configure_render, run_render},
    {"solve",
     "solve a kcontact-system/1 polynomial system: certified root boxes (kcontact-roots/1 with --json), or with "
     "one unknown more than equations the solution curves (kcontact-curves/1)",
     configure_solve, run_solve},
    {"graph",
     "the contact motion graph of a scene (for now --rigid: the rigid 2-contact graph at each t*), written to a "
     "directory as graph.json (kcontact-graph/1), stats.json (kcontact-stats/1) and graph.svg",
     configure_graph, run_graph},
};

}  // namespace

int main(int argc, char** argv) {
  try {
    kc::require_self_check();
  } catch (const std::exception& e) {
    std::cerr << "kcontact: start-up self-check failed: " << e.what() << "\n";
    return kExitInternal;
  }

  CLI::App app{"kcontact: certified contact motion planning for deformable planar robots"};
  app.require_subcommand(1);
  CliArgs args;
  const Command* chosen = nullptr;
  for (const Command& c : kCommands) {
    CLI::App* sub = app.add_subcommand(c.name, c.summary);
    c.configure(*sub, args);
    sub->callback([&chosen, &c] { chosen = &c; });
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitUsage;
  }
  if (chosen == nullptr) {
    std::cerr << app.help();
    return kExitUsage;
  }
  try {
    return chosen->run(args);
  } catch (const kc::SceneError& e) {
    std::cerr << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "kcontact: internal error: " << e.what() << "\n";
    return kExitInternal;
  }
}
