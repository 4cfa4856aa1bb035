#!/usr/bin/env bash
# A build without an optional library reads none of its headers: lists every
# object of BUILD (`ninja -t deps`, what the compiler said each one read) that
# did, and fails then.
#   check-no-headers.sh NINJA BUILD FEATURE...    FEATURE: libcamera, gpu, gpiod
set -euo pipefail
ninja=$1 build=$2
shift 2
patterns=()
for f in "$@"; do
  case "$f" in
    libcamera) patterns+=('/usr/include/libcamera/') ;;
    gpu) patterns+=('/usr/include/(EGL|GLES|GLES2|GLES3|KHR)/' '/usr/include/gbm\.h') ;;
    gpiod) patterns+=('/usr/include/gpiod\.hpp?') ;;
    *) echo "check-no-headers: unknown feature '$f' (libcamera, gpu, gpiod)" >&2; exit 2 ;;
  esac
done
deps=$("$ninja" -C "$build" -t deps)
objects=$(grep -c '^[^ ].*: #deps' <<<"$deps" || true)
if [ "$objects" -eq 0 ]; then
  echo "check-no-headers: ninja records no objects in $build: build it first" >&2
  exit 1
fi
regex=$(IFS='|'; echo "${patterns[*]}")
# Each object's line, then its headers indented: print "object: header" for each match.
found=$(awk -v re="$regex" '/^[^ ]/ { obj = $1 } /^ / && $1 ~ re { print obj " " $1 }' <<<"$deps")
if [ -n "$found" ]; then
  echo "check-no-headers: a build without $* read their headers:"
  echo "$found"
  exit 1
fi
echo "check-no-headers: none of the $objects objects read a header of $*"
