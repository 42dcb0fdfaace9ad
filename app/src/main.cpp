// The `kcontact` executable.
//
//   kcontact validate SCENE [--fix-orientation] [-o OUT]   summary of a scene (exit 1 if it is bad)
//   kcontact render SCENE -o OUT.svg [--width PX]          SVG drawing of a scene
//   kcontact solve SYSTEM [--json] [--kernel K] [...]      roots of a kcontact-system/1 polynomial system
//
// Exit status: 0 success; 1 bad input (the SceneError line on stderr) or an output file that cannot
// be written; 2 usage error; 3 internal error (failed start-up self-check, or a bug: please report).
//
// Subcommands live in one table (kCommands): adding `solve` or `graph` is one entry with its own
// configure/run pair.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <fstream>
#include <iostream>
#include <string>

#include "kcontact/app/render.hpp"
#include "kcontact/app/scene.hpp"
#include "kcontact/app/solve_command.hpp"
#include "kcontact/kernel/self_check.hpp"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitBadInput = 1;
constexpr int kExitUsage = 2;
constexpr int kExitInternal = 3;

/// Every option of every subcommand (each subcommand binds the ones it uses).
struct CliArgs {
  std::string scene;
  std::string output;
  bool fix_orientation = false;
  int width_px = 900;
  kc::SolveCommandOptions solve;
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
  cmd.add_flag("--json", s.json, "print kcontact-roots/1 JSON instead of a report");
  cmd.add_option("--kernel", s.kernel, "number kernel: float (no claims), interval, mpfr, exact")
      ->check(CLI::IsMember({"float", "interval", "mpfr", "exact"}));
  cmd.add_option("--mpfr-bits", s.mpfr_bits, "working precision of the mpfr kernel")->check(CLI::Range(53, 100000));
  cmd.add_option("--tolerance", s.solver.tolerance, "stop splitting boxes narrower than this")->check(CLI::PositiveNumber);
  cmd.add_option("--max-boxes", s.solver.max_boxes, "budget: boxes to examine (partial results are marked)");
  cmd.add_option("--time-limit", s.solver.time_limit_seconds, "budget: seconds (partial results are marked)")
      ->check(CLI::NonNegativeNumber);
  cmd.add_option("--polish-bits", s.solver.polish_bits, "also polish and prove certified roots in MPFR (>= 100 bits)")
      ->check(CLI::Range(100, 100000));
  cmd.add_flag("!--no-precondition", s.solver.precondition, "disable the Krawczyk test and contraction");
  cmd.add_flag("!--no-clipping", s.solver.domain_reduction, "disable projected-polyhedron clipping");
  cmd.add_flag("--progress", s.solver.progress, "progress line on stderr");
}

int run_solve(const CliArgs& a) { return kc::run_solve_command(a.solve, std::cout, std::cerr); }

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
    {"solve", "solve a kcontact-system/1 polynomial system: certified root boxes (kcontact-roots/1 with --json)",
     configure_solve, run_solve},
    // {"graph", ...}  the contact motion graph of a scene, not yet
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
