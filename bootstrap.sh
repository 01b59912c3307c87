#!/usr/bin/env bash
# Vergence set-up on Debian 12: installs what is missing (apt, idempotent), configures and
# builds, then runs the default demo or the whole test suite, or installs Vergence.
#
#   ./bootstrap.sh demo [vergence demo flags...]   build the vergence executable, then the helicopter demo
#   ./bootstrap.sh test [--preset release|debug|asan] [ctest args...]  build everything, then ctest
#   ./bootstrap.sh build [--preset ...]            build everything, run nothing
#   ./bootstrap.sh install [--prefix P] [--preset ...]  build the libraries and vergence, install them under P
#                                                  (default /usr/local; sudo when P is not writable)
#
# Safe to repeat: packages already installed are left alone and the build is incremental.
set -euo pipefail

invoked_from=$PWD  # a relative --prefix is the caller's
cd "$(dirname "$0")"

packages=(
  # build
  g++ cmake ninja-build pkg-config git
  # libraries (docs/ARCHITECTURE.md says what each is for)
  libepoxy-dev libegl-dev libegl-mesa0 libgl1-mesa-dri libglfw3-dev libx11-dev libglm-dev libpng-dev
  libxxhash-dev nlohmann-json3-dev libcli11-dev libgtest-dev libbenchmark-dev libtinygltf-dev libbullet-dev
  # text labels: FreeType and the DejaVu fonts; spatial sound: OpenAL Soft
  libfreetype-dev fonts-dejavu-core libopenal-dev
  # devices: HID through hidapi's hidraw backend, USB through libusb, hotplug through libudev
  libhidapi-dev libusb-1.0-0-dev libudev-dev
  # headsets: the Khronos OpenXR loader (a runtime such as Monado or SteamVR is the user's),
  # its validation layer for the tests, and hello_xr / openxr_runtime_list
  libopenxr-dev openxr-layer-corevalidation libopenxr-utils
  # clusters (--cluster): Open MPI, its mpirun and its headers
  openmpi-bin libopenmpi-dev
  # tests: the window path under a virtual X server, typed keys; can-utils as the peer tool
  # for the candump format (log2long); umockdev for the hidraw path; clang's libFuzzer
  xvfb xauth xdotool can-utils umockdev libumockdev-dev clang libclang-rt-14-dev
  # the virtual hardware lane (sims/vm): QEMU, an initramfs of busybox and kernel modules,
  # udevd for the guest, ip(8) for its vcan interfaces (Debian's kernel package itself is
  # fetched into a cache on first use)
  qemu-system-x86 busybox-static kmod udev iproute2
)

say() { printf 'bootstrap: %s\n' "$*" >&2; }

install_missing() {
  local missing=()
  for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  local sudo=()
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null || { say "need root (or sudo) to install: ${missing[*]}"; exit 1; }
    sudo=(sudo)
  fi
  say "installing: ${missing[*]}"
  "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update -q
  "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${missing[@]}"
}

# build PRESET [TARGET...]: configure once, then build the targets (all without any).
build() {
  local preset=$1 targets=()
  shift
  [ $# -eq 0 ] || targets=(--target "$@")
  [ -f "build/$preset/build.ninja" ] || cmake --preset "$preset" >&2
  cmake --build --preset "$preset" "${targets[@]}" >&2
}

command=${1:-}
[ $# -gt 0 ] && shift
preset=release
if [ "${1:-}" = "--preset" ]; then
  preset=${2:?--preset needs a name: release, debug or asan}
  shift 2
fi

case "$command" in
  demo)
    install_missing
    # Only what the demo runs: the tests, fuzz targets and benchmarks wait for `test`.
    build "$preset" vergence
    # The default demo: the helicopter scene in anaglyph stereo, seen by a simulated head
    # tracker orbiting slowly, the eye separation fitted to a 1 degree parallax budget.
    # Headless (PNG frames and stats.json) when there is no display.
    exec "build/$preset/bin/vergence" demo helicopter --stereo anaglyph --tracker sim:orbit \
      --auto-parallax "$@"
    ;;
  test)
    install_missing
    build "$preset"
    exec ctest --preset "$preset" --parallel 2 "$@"
    ;;
  build)
    install_missing
    build "$preset"
    ;;
  install)
    prefix=/usr/local
    while [ $# -gt 0 ]; do
      case "$1" in
        --prefix) prefix=${2:?--prefix needs a folder}; shift 2 ;;
        --preset) preset=${2:?--preset needs a name: release, debug or asan}; shift 2 ;;
        *) say "install takes --prefix P and --preset NAME, not '$1'"; exit 2 ;;
      esac
    done
    case "$prefix" in /*) ;; *) prefix=$invoked_from/$prefix ;; esac
    install_missing
    # The executable links every installed library; the tests, fuzz targets and benchmarks
    # are not installed and wait for `test`.
    build "$preset" vergence
    # The nearest existing folder of the prefix tells whether we may write there.
    probe=$prefix
    while [ ! -e "$probe" ]; do probe=$(dirname "$probe"); done
    sudo=()
    if [ ! -w "$probe" ] && [ "$(id -u)" -ne 0 ]; then
      command -v sudo >/dev/null || { say "cannot write $prefix: run as root, or pick --prefix"; exit 1; }
      sudo=(sudo)
    fi
    "${sudo[@]}" cmake --install "build/$preset" --prefix "$prefix"
    say "installed under $prefix: find_package(Vergence) with CMAKE_PREFIX_PATH=$prefix, or pkg-config vergence"
    [ "$prefix" = /usr ] || say "udev rule: copy $prefix/lib/udev/rules.d/70-vergence.rules to /etc/udev/rules.d/"
    ;;
  *)
    echo "usage: ./bootstrap.sh demo [vergence demo flags] | test [--preset release|debug|asan] | build | install [--prefix P] [--preset release|debug|asan]" >&2
    exit 2
    ;;
esac
