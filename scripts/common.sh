# Shared set-up for ./scripts/demo and ./scripts/test (sourced, not run).
# Installs the Debian packages kcontact needs (only the missing ones), then configures and builds.
set -euo pipefail

KCONTACT_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
KCONTACT_JOBS="${KCONTACT_JOBS:-$(nproc)}"

KCONTACT_PACKAGES=(
  cmake ninja-build g++ pkg-config
  clang libclang-rt-14-dev          # libFuzzer target and its sanitizers
  libcgal-dev libgmp-dev libmpfr-dev libmpfi-dev libboost-dev libeigen3-dev
  nlohmann-json3-dev libcli11-dev
  libgtest-dev librapidcheck-dev libbenchmark-dev
)

kc_log() { printf '==> [%s] %s\n' "$(date +%H:%M:%S)" "$*" >&2; }

kc_install_packages() {
  local missing=()
  for p in "${KCONTACT_PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if ((${#missing[@]})); then
    kc_log "installing Debian packages: ${missing[*]}"
    local sudo=()
    [ "$(id -u)" -eq 0 ] || sudo=(sudo)
    "${sudo[@]}" apt-get update -q
    DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
  fi
}

# kc_build DIR [cmake args...] -- [targets...]
kc_build() {
  local dir="$1"; shift
  local cfg=() targets=()
  while (($#)); do
    if [ "$1" = "--" ]; then shift; targets=("$@"); break; fi
    cfg+=("$1"); shift
  done
  # Ninja: a target's sources compile while the libraries it links are still building (the
  # Makefile generator waits for them), which keeps both cores busy. A build directory made by
  # another generator is started afresh (CMake cannot switch generators in place).
  if [ -f "$dir/CMakeCache.txt" ] && ! grep -q '^CMAKE_GENERATOR:INTERNAL=Ninja$' "$dir/CMakeCache.txt"; then
    kc_log "removing $dir (configured with another CMake generator)"
    rm -rf "$dir"
  fi
  kc_log "configuring $dir"
  cmake -S "$KCONTACT_ROOT" -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=Release "${cfg[@]}" >"$dir.configure.log" 2>&1 \
    || { cat "$dir.configure.log" >&2; return 1; }
  kc_log "building $dir (${KCONTACT_JOBS} jobs)"
  local t=()
  for x in "${targets[@]}"; do t+=(--target "$x"); done
  cmake --build "$dir" -j "$KCONTACT_JOBS" "${t[@]}"
}

# kc_seed_costs DIR FILE: a fresh build directory gets ctest's cost data (test name, runs,
# seconds) of the slow tests, as measured on the 2-core CI machine, so that ctest starts the
# longest tests first instead of last (it orders by cost; the order is all this changes; ctest
# keeps the file up to date from then on).
kc_seed_costs() {
  local dir="$1" file="$2"
  if [ ! -f "$dir/Testing/Temporary/CTestCostData.txt" ] && [ -f "$file" ]; then
    mkdir -p "$dir/Testing/Temporary"
    cp "$file" "$dir/Testing/Temporary/CTestCostData.txt"
  fi
}
