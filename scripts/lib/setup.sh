# Shared set-up for scripts/run, scripts/test and scripts/bench (sourced, not run).
# Installs what is missing from Debian's packages, then configures and builds into build/.
# Idempotent: a second run installs nothing and rebuilds only what changed.

TRANSRAY_ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
TRANSRAY_BUILD=${TRANSRAY_BUILD:-$TRANSRAY_ROOT/build}

# Everything the build and the suite need on a bare Debian (minbase has no compiler,
# cmake or pkg-config).
TRANSRAY_PACKAGES=(
  g++ make cmake pkg-config
  libsystemc-dev libglm-dev libboost-test-dev
  nlohmann-json3-dev libpng-dev libcli11-dev
)

transray_missing_packages() {
  local missing=() p
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' \
      || missing+=("$p")
  done
  echo "${missing[@]}"
}

# transray_ensure_packages [extra packages...]
transray_ensure_packages() {
  local missing
  missing=$(transray_missing_packages "${TRANSRAY_PACKAGES[@]}" "$@")
  [ -z "$missing" ] && return 0
  if [ "$(id -u)" -ne 0 ]; then
    echo "transray: missing Debian packages. Install them with:" >&2
    echo "  sudo apt-get update && sudo apt-get install -y $missing" >&2
    exit 1
  fi
  echo "transray: installing $missing" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q >&2
  # shellcheck disable=SC2086
  apt-get install -y -q --no-install-recommends $missing >&2
}

transray_build() {
  local jobs
  jobs=$(nproc 2>/dev/null || echo 2)
  if [ ! -f "$TRANSRAY_BUILD/CMakeCache.txt" ]; then
    cmake -S "$TRANSRAY_ROOT" -B "$TRANSRAY_BUILD" -DCMAKE_BUILD_TYPE=Release >&2
  fi
  cmake --build "$TRANSRAY_BUILD" -j "$jobs" >&2
}
