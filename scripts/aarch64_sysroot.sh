#!/usr/bin/env bash
# An arm64 sysroot for the cross build (issue 22, item 4), made from Debian's own arm64 packages
# without touching the host's dpkg: a private apt state (its own lists, cache and an empty status
# file, architecture arm64) resolves the -dev packages Roost builds against, downloads their
# whole dependency closure and unpacks each .deb with `dpkg -x`. This sidesteps bookworm's -dev
# packages that are not Multi-Arch: same (glog, yaml-cpp, GeographicLib), which cannot be
# installed as :arm64 beside the amd64 ones the native build uses.
# One library is then rebuilt: libapriltag, from Debian's own source package (the same 3.3.0-1
# the binary package was built from), cross-compiled with -ffp-contract=off. Debian's arm64
# build contracts a*b+c into fused multiply-adds, as gcc does by default on aarch64, and its
# corners then differed from the amd64 build's by up to 0.02 px on the same image: a log
# replayed across the two diverged at its first camera frame. x86-64 has no FMA in its
# baseline, so Debian's amd64 build rounds every operation apart, as this one does.
#   scripts/aarch64_sysroot.sh [SYSROOT_DIR]     (default: /opt/roost-arm64-sysroot)
# The result is used by cmake/aarch64-toolchain.cmake (ROOST_ARM64_SYSROOT) and by
# `qemu-aarch64 -L SYSROOT`. Rerunning on an existing sysroot only refreshes what changed.
set -euo pipefail
sysroot="${1:-/opt/roost-arm64-sysroot}"
state="$sysroot.apt"
SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"

# The same -dev set as scripts/setup.sh, less the build's tools (the host protoc generates the
# code) plus the C and C++ runtime; GoogleTest and MPFR only because the configure step asks for them.
packages=(
  libc6-dev libstdc++-12-dev libgcc-12-dev
  libeigen3-dev libceres-dev
  libopencv-core-dev libopencv-imgproc-dev libopencv-calib3d-dev libopencv-imgcodecs-dev
  libapriltag-dev libgeographiclib-dev
  libprotobuf-dev libzstd-dev zlib1g-dev libxxhash-dev
  libsqlite3-dev libyaml-cpp-dev libcli11-dev libsodium-dev
  libbenchmark-dev libgtest-dev libgmock-dev libmpfr-dev
)

mkdir -p "$state/etc/apt/sources.list.d" "$state/etc/apt/preferences.d" "$state/etc/apt/apt.conf.d" \
  "$state/var/lib/apt/lists/partial" "$state/var/cache/apt/archives/partial" "$state/var/lib/dpkg"
touch "$state/var/lib/dpkg/status"
# The host's Debian sources (deb822 or one-line), restricted to arm64 by the options below.
for f in /etc/apt/sources.list /etc/apt/sources.list.d/*.sources /etc/apt/sources.list.d/*.list; do
  [ -f "$f" ] || continue
  grep -q 'debian' "$f" || continue
  cp "$f" "$state/etc/apt/$( [ "$f" = /etc/apt/sources.list ] && echo sources.list || echo "sources.list.d/$(basename "$f")")"
done
apt_opts=(-o "Dir::Etc=$state/etc/apt" -o "Dir::State=$state/var/lib/apt" -o "Dir::Cache=$state/var/cache/apt"
  -o "Dir::State::status=$state/var/lib/dpkg/status" -o "Dir::Etc::TrustedParts=/etc/apt/trusted.gpg.d"
  -o "APT::Architecture=arm64" -o "APT::Architectures::=arm64" -o "Debug::NoLocking=1"
  -o "APT::Install-Recommends=0" -o "APT::Get::AllowUnauthenticated=0")
echo "aarch64_sysroot: resolving ${#packages[@]} packages for arm64 in $state"
apt-get "${apt_opts[@]}" update -qq
DEBIAN_FRONTEND=noninteractive apt-get "${apt_opts[@]}" install -y -qq --download-only "${packages[@]}" > "$state/download.log"
mkdir -p "$sysroot"
n=0
for deb in "$state"/var/cache/apt/archives/*.deb; do
  stamp="$state/unpacked/$(basename "$deb")"
  [ -f "$stamp" ] && continue
  dpkg -x "$deb" "$sysroot"
  mkdir -p "$state/unpacked"; touch "$stamp"; n=$((n + 1))
done
# Debian's arm64 libraries link to their neighbours by absolute symlinks in a few packages
# (e.g. libblas.so.3 through /etc/alternatives): re-point those into the sysroot.
find "$sysroot" -type l -lname '/*' | while read -r link; do
  target="$(readlink "$link")"
  case "$target" in "$sysroot"/*) continue;; esac   # re-pointed by an earlier run
  case "$target" in
    /etc/alternatives/*) alt="$(readlink "$sysroot$target" 2>/dev/null || true)";;
    *) alt="";;
  esac
  [ -n "$alt" ] && target="$alt"
  ln -sfn "$sysroot$target" "$link"
done
# The alternatives the arm64 maintainer scripts would have set (BLAS and LAPACK).
lib="$sysroot/usr/lib/aarch64-linux-gnu"
for so in libblas.so.3 liblapack.so.3 libblas.so liblapack.so; do
  [ -e "$lib/$so" ] && continue
  cand="$(ls "$lib"/*/"$so" 2>/dev/null | sort | head -1 || true)"
  [ -n "$cand" ] && ln -sfn "$cand" "$lib/$so"
done
# CMake package files that name libraries by absolute path (Ceres names its BLAS and LAPACK):
# those paths are the target's, so move them into the sysroot.
{ grep -rl '[";]/usr/lib/aarch64-linux-gnu/' "$lib/cmake" 2>/dev/null || true; } | while read -r f; do
  sed -i "s#\([\";]\)/usr/lib/aarch64-linux-gnu/#\1$sysroot/usr/lib/aarch64-linux-gnu/#g" "$f"
done

# libapriltag from source (see the top). deb-src lines for the same archives, in the private
# state only.
mkdir -p "$state/src"
for f in "$state"/etc/apt/sources.list.d/*.sources; do
  [ -f "$f" ] || continue
  sed 's/^Types: deb$/Types: deb-src/' "$f" > "$state/etc/apt/sources.list.d/src-$(basename "$f")"
done
[ -f "$state/etc/apt/sources.list" ] && sed -n 's/^deb /deb-src /p' "$state/etc/apt/sources.list" > "$state/etc/apt/sources.list.d/src.list"
apriltag_version="$(dpkg-deb -f "$(ls "$state"/var/cache/apt/archives/libapriltag3_*_arm64.deb | head -1)" Version)"
if [ ! -f "$state/src/apriltag.done" ]; then
  command -v dpkg-source > /dev/null || DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq dpkg-dev > /dev/null
  apt-get "${apt_opts[@]}" update -qq
  rm -rf "$state/src/apriltag" "$state/src/build"
  # apt checks the source files against the archive's signed Release file; --no-check only skips
  # the uploader's .dsc signature, whose keyring (debian-keyring) is not needed otherwise.
  (cd "$state/src" && apt-get "${apt_opts[@]}" source --download-only -qq apriltag > download.log 2>&1 &&
    dpkg-source -x --no-check apriltag_*.dsc apriltag > unpack.log 2>&1)
  here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
  cmake -S "$state/src/apriltag" -B "$state/src/build" -DCMAKE_TOOLCHAIN_FILE="$here/cmake/aarch64-toolchain.cmake" \
    -DROOST_ARM64_SYSROOT="$sysroot" -DCMAKE_BUILD_TYPE=None -DCMAKE_C_FLAGS="-g -O2 -ffp-contract=off" \
    -DBUILD_PYTHON_WRAPPER=OFF -DBUILD_EXAMPLES=OFF > "$state/src/configure.log" 2>&1
  cmake --build "$state/src/build" -j "$(nproc)" --target apriltag apriltag-utils > "$state/src/build.log" 2>&1 ||
    { tail -20 "$state/src/build.log"; exit 1; }
  for so in libapriltag.so.3.3.0 libapriltag-utils.so.3.3.0; do
    install -m 0644 "$state/src/build/$so" "$lib/$so"
  done
  touch "$state/src/apriltag.done"
fi
echo "aarch64_sysroot: libapriltag $apriltag_version rebuilt with -ffp-contract=off"
echo "aarch64_sysroot: $n packages unpacked into $sysroot ($(du -sh "$sysroot" | cut -f1))"
