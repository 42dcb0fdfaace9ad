#pragma once
// `kcontact graph SCENE --rigid -o DIR [--time-limit S] [--max-boxes N] [--progress]
//  [--diagonal-margin F] [--theta-weight W]`: the rigid 2-contact motion graph of a scene at each
// of its t* slices, written to DIR as graph.json (kcontact-graph/1), stats.json (kcontact-stats/1)
// and graph.svg. With several t* slices the files of slice i are graph-t<i>.json,
// stats-t<i>.json and graph-t<i>.svg instead.
#include <iosfwd>
#include <string>

#include "kcontact/graph/rigid_graph.hpp"

namespace kc {

struct GraphCommandOptions {
  std::string scene_path;
  std::string output_dir;
  bool rigid = false;       ///< required for now: only the rigid 2-contact graph exists
  RigidGraphOptions graph;  ///< t_star is set per slice; time limit and max boxes apply per slice
  int width_px = 900;       ///< width of each of the SVG's three panels
};

/// Runs the command; returns the process exit status: 0 ok (also a partial result after a budget
/// stop, which is written and marked), 1 bad input (the SceneError line, a
/// robot the graph builder rejects) or an output file that cannot be written, 2 usage (no
/// --rigid). The summary goes to `out`, errors to `err` as one line.
int run_graph_command(const GraphCommandOptions& opt, std::ostream& out, std::ostream& err);

}  // namespace kc
