#!/usr/bin/env bash
# Builds the Debian packages of Lippmann the Debian way (debian/, debhelper
# 13, dpkg-buildpackage) from this source tree, for the build machine's
# architecture or, cross-compiled, for another:
#   packaging/build-deb.sh OUT [--arch ARCH]     e.g. --arch arm64
# Prints the paths of the built .debs, one a line: lippmannd and
# lippmann-tools (the tools are not cross-built: see the profiles below).
# Their -dbgsym packages, the stripped debug symbols, are put in OUT too.
# Installs what the build needs first (as root; LIPPMANN_SKIP_APT=1 skips that). Runs lintian on the result
# when it is installed; LIPPMANN_LINTIAN=0 skips that (docs/packaging.md).
#
# The tests are not run here (DEB_BUILD_OPTIONS=nocheck): CI runs the whole
# suite on its own (docs/ci.md); LIPPMANN_DEB_CHECK=1 runs the build's unit
# tests inside dpkg-buildpackage too.
set -euo pipefail
src=$(cd "$(dirname "$0")/.." && pwd)
out=""
arch=$(dpkg --print-architecture)
while [ $# -gt 0 ]; do
  case "$1" in
    --arch) arch=$2; shift 2 ;;
    --arch=*) arch=${1#--arch=}; shift ;;
    -*) echo "build-deb.sh: unknown option $1" >&2; exit 2 ;;
    *) out=$1; shift ;;
  esac
done
[ -n "$out" ] || { echo "usage: build-deb.sh OUT [--arch ARCH]" >&2; exit 2; }
out=$(realpath -m "$out")
host=$(dpkg --print-architecture)
cross=()
[ "$arch" != "$host" ] && cross=(--arch "$arch")
# The build machine's tools (debhelper, lintian, ...) and, cross-building, the target's libraries.
bash "$src/scripts/install-deps.sh" >&2
[ "$arch" != "$host" ] && bash "$src/scripts/install-deps.sh" "${cross[@]}" >&2

version=$(dpkg-parsechangelog -l "$src/debian/changelog" -S Version)
cmake_version=$(sed -n 's/^project(lippmann VERSION \([0-9.]*\).*/\1/p' "$src/CMakeLists.txt")
[ "$version" = "$cmake_version" ] ||
  { echo "build-deb.sh: debian/changelog says $version, CMakeLists.txt $cmake_version" >&2; exit 1; }

# dpkg-buildpackage writes its results next to the source tree: a copy of
# the tree (what git tracks plus new files not ignored; no build folders) in
# a folder of its own.
# A fixed folder per architecture: the compiler flags name it
# (-ffile-prefix-map), so a random one would miss ccache every time. One
# build of an architecture at a time (flock).
work=${TMPDIR:-/var/tmp}/lippmann-deb-$arch
exec 9>"$work.lock"
flock 9
rm -rf "$work"
mkdir -p "$work"
trap 'rm -rf "$work"' EXIT
tree=$work/lippmann-$version
mkdir -p "$tree"
if git -C "$src" rev-parse --git-dir >/dev/null 2>&1; then
  (cd "$src" && git ls-files -z --cached --others --exclude-standard | tar --null -T - -cf -) | tar -xf - -C "$tree"
else
  (cd "$src" && tar --exclude='./build*' --exclude=./out -cf - .) | tar -xf - -C "$tree"
fi

# Through ccache as scripts/build.sh does (CI builds a fresh clone each run),
# relative to the copy the package is built from.
# shellcheck source=scripts/ccache-env.sh
. "$src/scripts/ccache-env.sh"
unset CCACHE_BASEDIR
if lippmann_ccache "$work"; then
  export CMAKE_CXX_COMPILER_LAUNCHER=ccache
fi
check=nocheck
[ "${LIPPMANN_DEB_CHECK:-0}" = 1 ] && check=""
profiles=()
# Cross-built, the command-line tool is left out (profile
# pkg.lippmann.notools): OpenCV's imgcodecs, videoio and calib3d for another
# architecture do not co-install with the build machine's (GDAL; docs/arm64.md).
# The board needs the daemon; the tools run on the developer's machine.
[ "$arch" != "$host" ] && profiles=(-Pcross,nocheck,pkg.lippmann.notools)
jobs=${LIPPMANN_JOBS:-$(nproc)}
log=$work/build.log
start=$(date +%s)
if ! (cd "$tree" && DEB_BUILD_OPTIONS="$check parallel=$jobs" \
      dpkg-buildpackage -us -uc -b -a"$arch" "${profiles[@]}" >"$log" 2>&1); then
  tail -40 "$log" >&2
  echo "build-deb.sh: dpkg-buildpackage failed for $arch (log above)" >&2
  exit 1
fi
echo "build-deb.sh: built for $arch in $(( $(date +%s) - start )) s" >&2
mkdir -p "$out"
debs=()
for f in "$work"/*.deb "$work"/*.ddeb; do
  [ -e "$f" ] || continue
  mv -f "$f" "$out/"
  case "$f" in
    *-dbgsym_*) ;;  # the debug symbols: in OUT, not listed (nothing installs them on the board)
    *.deb) debs+=("$out/$(basename "$f")") ;;
  esac
done
changes=$(ls "$work"/*.changes)
mv -f "$changes" "$work"/*.buildinfo "$out/"
if [ "${LIPPMANN_LINTIAN:-1}" != 0 ] && command -v lintian >/dev/null; then
  # Errors and warnings fail the build; there are no overrides (docs/packaging.md, "lintian").
  if ! lintian --fail-on error,warning --profile debian "$out/$(basename "$changes")" >&2; then
    echo "build-deb.sh: lintian found errors or warnings (above)" >&2
    exit 1
  fi
fi
printf '%s\n' "${debs[@]}"
