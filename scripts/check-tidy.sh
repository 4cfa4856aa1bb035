#!/usr/bin/env bash
# clang-tidy 14 with the repository's .clang-tidy over the project's sources
# (build/compile_commands.json, and build-minimal/'s for the sources only a
# build without the optional libraries compiles, when it is configured), in
# parallel; fails listing every finding.
# Results are cached per preprocessed source (/var/cache/lippmann/clang-tidy),
# so a run after a small change re-checks only the sources it touched.
#
# Usage: check-tidy.sh                   every source
#        check-tidy.sh --changed [BASE]  the files changed against the merge-base with BASE (main)
#        check-tidy.sh FILE...           these sources, or the sources including these headers
#        --budget SECONDS  start no source after that: the rest is named and the run fails,
#                          as not everything was checked (the cache keeps what was done, so
#                          the next run goes on from there)
#        --jobs N, --no-cache, --summary (counts per folder)
# Needs only a configured build/ (no build): configures it when missing.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -f build/compile_commands.json ]; then
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
fi
exec python3 scripts/check-tidy.py "$@"
