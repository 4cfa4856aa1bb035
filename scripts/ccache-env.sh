# Sourced by scripts/build.sh, scripts/test-arm64.sh and packaging/build-deb.sh:
# compiles go through ccache with a cache that outlives the clone (CI builds a
# fresh clone each run; docs/ci.md, "The caches").
#   lippmann_ccache BASEDIR
# Returns 1 when ccache is not installed. Otherwise exports CCACHE_DIR
# (/var/cache/lippmann/ccache when it can be made and written, else ccache's
# own default; a CCACHE_DIR already set is kept) and CCACHE_BASEDIR (one
# already set is kept, else BASEDIR), so that the absolute paths on the
# command line are relative for ccache and a clone in another folder hits.
lippmann_ccache() {
  command -v ccache >/dev/null || return 1
  if [ -z "${CCACHE_DIR:-}" ] && mkdir -p /var/cache/lippmann/ccache 2>/dev/null &&
     [ -w /var/cache/lippmann/ccache ]; then
    export CCACHE_DIR=/var/cache/lippmann/ccache
  fi
  export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$1}"
}
