#!/bin/bash
# What a Bullet built by the project would give the closed-chain step (issue 11,
# docs/performance.md, "Seventh pass"): builds Bullet 3.24 from Debian's source with GCC's
# inlining limits raised (so that the articulated-body pass's 3 x 3 products and spatial
# transforms are inlined; -O3 alone leaves them out of line), builds the project's
# bench_mujoco_stewart and stewart against it, and runs bench_mujoco_stewart with the
# Debian-linked build (BUILD_DIR, default build/) and with this one alternately.
#
#   bench/bullet_inlined.sh BULLET_SRC [WORK_DIR] [BUILD_DIR]
#
# BULLET_SRC: Bullet 3.24's source with Debian's patches applied (the libraries named
# *-float64), e.g. the folder `apt-get source bullet` unpacks (needs a deb-src line) or
# bullet_3.24+dfsg.orig.tar.xz with the debian/patches of bullet_3.24+dfsg-2 applied.
# WORK_DIR (default /tmp/fbsim_bullet_inlined) must be new, empty, or one this script
# made. Not part of the test suite: it builds Bullet (about 70 s on 2 cores) and two
# project targets (a few minutes). Also compares `stewart --out` of the two builds.
set -euo pipefail

die() { echo "bullet_inlined: error: $*" >&2; exit 1; }
[ $# -ge 1 ] || die "usage: bench/bullet_inlined.sh BULLET_SRC [WORK_DIR] [BUILD_DIR]"
src=$(realpath "$1")
work=$(realpath -m "${2:-/tmp/fbsim_bullet_inlined}")
repo=$(cd "$(dirname "$0")/.." && pwd)
deb_build=$(realpath -m "${3:-$repo/build}")
[ -f "$src/src/BulletDynamics/Featherstone/btMultiBody.cpp" ] || die "'$src' is not a Bullet source tree"
grep -q 'lib_type_suffix "-float64"' "$src/CMakeLists.txt" ||
  die "'$src': Debian's patches are not applied (the double-precision libraries must be named *-float64)"
[ -x "$deb_build/bench/bench_mujoco_stewart" ] || die "'$deb_build/bench/bench_mujoco_stewart' not found (scripts/setup.sh)"
if [ -e "$work" ] && [ -n "$(ls -A "$work")" ] && [ ! -f "$work/.fbsim_bullet_inlined" ]; then
  die "'$work' exists, is not empty and was not made by this script: choose another WORK_DIR"
fi
mkdir -p "$work"
touch "$work/.fbsim_bullet_inlined"

# The flags: Release -O3 plus the two inlining limits that let GCC inline Bullet's small
# operators across its large functions (measured: -O3 and -flto alone inline none of them,
# -finline-limit alone is slower).
flags="-O3 -DNDEBUG --param inline-unit-growth=400 --param large-function-growth=1000"
echo "bullet_inlined: building Bullet into $work/prefix ($flags)"
t0=$(date +%s)
cmake -S "$src" -B "$work/bullet-build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE="$flags" \
  -DCMAKE_C_FLAGS_RELEASE="$flags" -DCMAKE_INSTALL_PREFIX="$work/prefix" -DLIB_SUFFIX=/x86_64-linux-gnu \
  -DUSE_DOUBLE_PRECISION=ON -DBUILD_SHARED_LIBS=ON -DINSTALL_LIBS=ON -DBUILD_EXTRAS=OFF -DBUILD_BULLET3=OFF \
  -DBUILD_BULLET2_DEMOS=OFF -DBUILD_OPENGL3_DEMOS=OFF -DBUILD_CPU_DEMOS=OFF -DBUILD_UNIT_TESTS=OFF \
  -DBUILD_PYBULLET=OFF -DBUILD_ENET=OFF -DBUILD_CLSOCKET=OFF > "$work/bullet-cmake.log" 2>&1 ||
  die "Bullet's configure failed: $work/bullet-cmake.log"
cmake --build "$work/bullet-build" -j2 --target install > "$work/bullet-build.log" 2>&1 ||
  die "Bullet's build failed: $work/bullet-build.log"
echo "bullet_inlined: Bullet built in $(( $(date +%s) - t0 )) s"

pc=$(find "$work/prefix" -name bullet-float64.pc | head -1)
[ -n "$pc" ] || die "no bullet-float64.pc under $work/prefix"
echo "bullet_inlined: building bench_mujoco_stewart and stewart against it in $work/build"
PKG_CONFIG_PATH=$(dirname "$pc") cmake -S "$repo" -B "$work/build" -DCMAKE_BUILD_TYPE=Release \
  > "$work/project-cmake.log" 2>&1 || die "the project's configure failed: $work/project-cmake.log"
cmake --build "$work/build" -j2 --target bench_mujoco_stewart stewart > "$work/project-build.log" 2>&1 ||
  die "the project's build failed: $work/project-build.log"
ldd "$work/build/bench/bench_mujoco_stewart" | grep -q "$work/prefix" ||
  die "$work/build/bench/bench_mujoco_stewart does not load the libraries in $work/prefix"

for round in 1 2; do
  for b in "$deb_build" "$work/build"; do
    echo "== round $round: $b"
    "$b/bench/bench_mujoco_stewart" 2000 | sed -n '2,8p'
  done
done
rm -rf "$work/out-debian" "$work/out-inlined"
"$deb_build/scenarios/stewart/stewart" --quiet --out "$work/out-debian" > /dev/null 2>&1 || true
"$work/build/scenarios/stewart/stewart" --quiet --out "$work/out-inlined" > /dev/null 2>&1 || true
if diff -r -q -x timing.json "$work/out-debian" "$work/out-inlined" > /dev/null; then
  echo "bullet_inlined: stewart's outputs are byte-identical with both Bullets"
else
  echo "bullet_inlined: stewart's outputs differ between the two Bullets (diff -r $work/out-debian $work/out-inlined)"
fi
