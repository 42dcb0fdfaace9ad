#pragma once
// Start-up self-check: the compiler flags and the FPU really give the outward rounding the
// interval kernels rely on. Run once at start-up by the executable and by the test suite.
#include <string>
#include <vector>

namespace kc {

struct SelfCheckReport {
  bool ok = true;
  std::vector<std::string> failures;  ///< one line per failed check
};

SelfCheckReport run_self_check();
/// Runs run_self_check() and throws std::runtime_error naming every failure.
void require_self_check();

}  // namespace kc
