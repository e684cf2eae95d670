# Sourced by scripts/test and scripts/demo: installs the Debian packages excov
# needs when any is missing (one apt-get update, non-interactive). Works on a
# minimal Debian 12 root (debootstrap --variant=minbase bookworm) as root.
# The demo needs the tools only; the tests add their frameworks, the
# optional parts they cover (CBC; ROS 1 for the excov_ros node, its
# headers and a roscore with rostopic), the cross compiler and qemu, clang's
# sanitizer and fuzzer runtime, and Chromium for the report's browser test.
EXCOV_DEMO_PACKAGES=(
  ca-certificates g++ make cmake git ccache pkg-config
  libeigen3-dev libboost-serialization-dev libcgal-dev libgmp-dev libmpfr-dev
  libopencv-core-dev libopencv-calib3d-dev libopencv-imgproc-dev libopencv-imgcodecs-dev
  libyaml-cpp-dev libcli11-dev liboctomap-dev
  nodejs npm
)
EXCOV_TEST_PACKAGES=(
  "${EXCOV_DEMO_PACKAGES[@]}"
  libgtest-dev googletest libgmock-dev libbenchmark-dev coinor-libcbc-dev
  clang libclang-rt-14-dev g++-aarch64-linux-gnu qemu-user chromium
  libroscpp-dev libstd-msgs-dev libsensor-msgs-dev libnav-msgs-dev libgeometry-msgs-dev
  libtrajectory-msgs-dev libvisualization-msgs-dev libtf2-ros-dev libtf2-msgs-dev
  librosbag-storage-dev
  ros-core python3-std-msgs python3-nav-msgs python3-geometry-msgs python3-visualization-msgs
)

# excov_ensure_packages demo|test: the packages of that set.
excov_ensure_packages() {
  local -n wanted="EXCOV_${1^^}_PACKAGES"
  local missing=()
  local p
  for p in "${wanted[@]}"; do
    # A Node.js from elsewhere (NodeSource's nodejs bundles npm and conflicts
    # with Debian's npm) will do.
    if [ "$p" = nodejs ] || [ "$p" = npm ]; then
      command -v node >/dev/null 2>&1 && command -v npm >/dev/null 2>&1 && continue
    fi
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
      missing+=("$p")
    fi
  done
  if [ ${#missing[@]} -gt 0 ]; then
    echo "excov: installing missing Debian packages: ${missing[*]}" >&2
    local sudo=()
    if [ "$(id -u)" -ne 0 ]; then
      if command -v sudo >/dev/null 2>&1; then sudo=(sudo); else
        echo "excov: not root and no sudo: install these packages first: ${missing[*]}" >&2
        return 1
      fi
    fi
    "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update -qq
    "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
  fi
  excov_ensure_three
}

# three.js for the HTML report, from the npm registry as pinned in
# tools/report/package-lock.json, into tools/report/node_modules (where CMake
# looks for it): run when it is missing or older than the lock. Without it
# (no registry) the report is written without its 3D view and says so.
excov_ensure_three() {
  [ -f tools/report/node_modules/three/build/three.module.js ] &&
    ! [ tools/report/package-lock.json -nt tools/report/node_modules/.package-lock.json ] && return 0
  echo "excov: installing three.js for the HTML report (npm ci in tools/report)" >&2
  if ! npm ci --prefix tools/report --no-audit --no-fund --loglevel=error >&2; then
    echo "excov: npm ci failed: reports are written without their 3D view (they say so); the rest works" >&2
  fi
  return 0
}

# Configures and builds the tree in build/ (Release, all cores, ccache when
# present): every target, or only the targets given (excov_build excov-sim).
# EXCOV_CMAKE_ARGS adds configure options (the demo builds without tests).
excov_build() {
  local jobs
  jobs=$(nproc 2>/dev/null || echo 2)
  export CCACHE_DIR="${CCACHE_DIR:-$HOME/.cache/ccache}"
  # Relative paths in the cache keys: a clone in another folder (CI) reuses the cache.
  export CCACHE_BASEDIR="$PWD" CCACHE_NOHASHDIR=1
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release ${EXCOV_CMAKE_ARGS:-} >/dev/null
  local targets=()
  [ $# -gt 0 ] && targets=(--target "$@")
  cmake --build build -j "$jobs" "${targets[@]}"
}
