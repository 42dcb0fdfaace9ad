// libFuzzer target for the scene reader: arbitrary bytes in, and either a SceneError or a scene
// out. Anything else (another exception type, a crash, a sanitizer report, a hang) is a bug and
// must stop the fuzzer loudly: an exception escaping this function calls std::terminate.
//
// An accepted scene is also held to its contracts: write_scene must produce text that reads back
// (without a SceneError) to the very same text, and the summary and the SVG renderer must work.
//
//   cmake -S . -B build-fuzz -DKCONTACT_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++ \
//         -DKCONTACT_BUILD_TESTS=OFF -DKCONTACT_BUILD_BENCH=OFF
//   cmake --build build-fuzz --target scene_fuzz
//   mkdir -p corpus && cp scenes/*.json tests/data/bad/*.json tests/data/good/*.json corpus/
//   build-fuzz/tests/fuzz/scene_fuzz -max_total_time=20 -timeout=10 corpus
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "kcontact/app/render.hpp"
#include "kcontact/app/scene.hpp"
#include "kcontact/kernel/self_check.hpp"

namespace {

[[noreturn]] void contract_broken(const char* what, const std::string& detail) {
  std::fprintf(stderr, "scene_fuzz: contract broken: %s\n%s\n", what, detail.c_str());
  std::abort();
}

void check_accepted(const kc::Scene& scene) {
  const std::string text = kc::write_scene(scene);
  kc::Scene again;
  try {
    again = kc::parse_scene(text, "rewritten.json");
  } catch (const kc::SceneError& e) {
    contract_broken("write_scene produced a scene that parse_scene rejects", std::string(e.what()) + "\n" + text);
  }
  if (kc::write_scene(again) != text) contract_broken("write_scene / parse_scene do not round-trip", text);
  (void)kc::scene_summary(scene);
  kc::RenderOptions small;
  small.samples_per_piece = 6;
  small.implicit_cells = 24;
  (void)kc::render_svg(scene, small);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool self_checked = [] {
    kc::require_self_check();
    return true;
  }();
  (void)self_checked;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    check_accepted(kc::parse_scene(text, "fuzz.json"));
  } catch (const kc::SceneError& e) {
    // Expected for bad input. A clockwise robot is also tried with the orientation fix.
    if (std::string(e.message()).find("--fix-orientation") == std::string::npos) return 0;
    kc::SceneReadOptions fix;
    fix.fix_orientation = true;
    try {
      check_accepted(kc::parse_scene(text, "fuzz.json", fix));
    } catch (const kc::SceneError&) {
      return 0;
    }
  }
  return 0;
}
