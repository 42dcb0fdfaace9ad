#pragma once
// The scenes shipped in scenes/ (sorted paths), for the tests that run over all of them.
#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

namespace kc::test {

inline std::vector<std::string> shipped_scenes() {
  std::vector<std::string> v;
  for (const auto& e : std::filesystem::directory_iterator(KCONTACT_SCENES))
    if (e.path().extension() == ".json") v.push_back(e.path().string());
  std::sort(v.begin(), v.end());
  return v;
}

}  // namespace kc::test
