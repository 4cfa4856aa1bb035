#!/usr/bin/env bash
# Builds the Debian packages the Debian way (packaging/build-deb.sh:
# dpkg-buildpackage, debhelper 13, lintian clean) and checks what a kiosk
# builder relies on:
#   - the files: programs, unit, udev rule, sysusers file, configuration as a
#     conffile, scenes, rig, man pages, copyright, changelog; md5sums and an
#     Installed-Size;
#   - hardening: stripped binaries (the debug symbols in -dbgsym), bind-now
#     and relro, fortified calls, PIE;
#   - the maintainer scripts: enabled also where systemd is not running (a
#     chroot), started on install, restarted after an upgrade, stopped on
#     removal, daemon-reload, the state removed on purge;
#   - the daemon's dependencies: none of OpenCV's imgcodecs, videoio or GDAL;
#   - the shipped configuration loads.
# Leaves the .debs in BUILD/package/ (the board image's test uses them).
set -euo pipefail
src=$1
build=$2
for t in dpkg-buildpackage dh lintian; do
  command -v "$t" >/dev/null || { echo "SKIP: needs $t (packages dpkg-dev, debhelper, lintian: scripts/install-deps.sh)"; exit 77; }
done
out=$build/package
rm -rf "$out"
mapfile -t debs < <(LIPPMANN_SKIP_APT=1 bash "$src/packaging/build-deb.sh" "$out")
fail() { echo "FAIL: $*"; exit 1; }
daemon="" tools=""
for d in "${debs[@]}"; do
  case "$(dpkg-deb -f "$d" Package)" in
    lippmannd) daemon=$d ;;
    lippmann-tools) tools=$d ;;
  esac
done
[ -n "$daemon" ] && [ -n "$tools" ] || fail "expected lippmannd and lippmann-tools, got: ${debs[*]}"
ls "$out"/lippmannd-dbgsym_*.*deb >/dev/null 2>&1 || fail "no lippmannd-dbgsym package"
echo "built: $(basename "$daemon") ($(du -k "$daemon" | cut -f1) KiB), $(basename "$tools") ($(du -k "$tools" | cut -f1) KiB)"

contains() {  # deb path...
  local deb=$1 list
  shift
  list=$(dpkg-deb -c "$deb")
  for f in "$@"; do grep -q " \./${f#/}\$" <<<"$list" || fail "$(basename "$deb") lacks $f"; done
}
contains "$daemon" /usr/sbin/lippmannd /lib/systemd/system/lippmann.service /lib/udev/rules.d/60-lippmann-gpio.rules \
  /usr/lib/sysusers.d/lippmannd.conf /etc/lippmann/lippmann.toml /usr/share/lippmann/scenes/default/scene.toml \
  /usr/share/lippmann/scenes/default/boat.png /usr/share/lippmann/rigs/default.toml \
  /usr/share/man/man8/lippmannd.8.gz /usr/share/doc/lippmannd/copyright /usr/share/doc/lippmannd/changelog.gz \
  /usr/share/doc/lippmannd/daemon.md
contains "$tools" /usr/bin/lippmann /usr/libexec/lippmann/lippmann-hw /usr/share/man/man1/lippmann.1.gz \
  /usr/share/doc/lippmann-tools/copyright
tools_list=$(dpkg-deb -c "$tools")
grep -q "lippmannd\$" <<<"$tools_list" && fail "lippmann-tools carries the daemon"

for d in "$daemon" "$tools"; do
  size=$(dpkg-deb -f "$d" Installed-Size)
  [ "${size:-0}" -gt 0 ] || fail "$(basename "$d") has no Installed-Size"
  control_files=$(dpkg-deb --ctrl-tarfile "$d" | tar -t)
  grep -q '^\./md5sums$' <<<"$control_files" || fail "$(basename "$d") has no md5sums"
done
[ "$(dpkg-deb --ctrl-tarfile "$daemon" | tar -xO ./conffiles)" = /etc/lippmann/lippmann.toml ] ||
  fail "lippmann.toml is not the conffile"

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
dpkg-deb -x "$daemon" "$tmp/d"
dpkg-deb -x "$tools" "$tmp/t"
for bin in "$tmp/d/usr/sbin/lippmannd" "$tmp/t/usr/bin/lippmann" "$tmp/t/usr/libexec/lippmann/lippmann-hw"; do
  name=$(basename "$bin")
  # Each listing read whole first: grep -q would stop reading early, and
  # under pipefail readelf's SIGPIPE would count as a failure.
  sections=$(readelf -S -W "$bin") dynamic=$(readelf -d "$bin") segments=$(readelf -l -W "$bin")
  header=$(readelf -h "$bin") symbols=$(readelf --dyn-syms -W "$bin")
  grep -q '\.debug_info' <<<"$sections" && fail "$name is not stripped"
  grep -Eq 'BIND_NOW|FLAGS.*NOW' <<<"$dynamic" || fail "$name is not linked with -z now"
  grep -q GNU_RELRO <<<"$segments" || fail "$name has no RELRO"
  grep -q 'DYN' <<<"$header" || fail "$name is not PIE"
  grep -Eq '__[a-z]+_chk@' <<<"$symbols" || fail "$name calls no fortified functions (-D_FORTIFY_SOURCE)"
done
echo "hardening: stripped, bind-now, relro, PIE, fortified"
# lippmann runs devices, track and render --gpu by exec'ing lippmann-hw: it
# must look where the package puts it (this machine has no lippmann-hw there,
# unless the package is installed), and the packaged pair must run together.
if [ ! -e /usr/libexec/lippmann/lippmann-hw ]; then
  msg=$("$tmp/t/usr/bin/lippmann" devices --no-libcamera 2>&1) && fail "lippmann devices ran without lippmann-hw"
  grep -q /usr/libexec/lippmann/lippmann-hw <<<"$msg" || fail "lippmann does not look in /usr/libexec/lippmann: $msg"
fi
cp "$tmp/t/usr/libexec/lippmann/lippmann-hw" "$tmp/t/usr/bin/"
"$tmp/t/usr/bin/lippmann" devices --no-libcamera >"$tmp/devices" 2>&1 ||
  { cat "$tmp/devices"; fail "the packaged lippmann devices fails beside its lippmann-hw"; }
echo "lippmann-hw: looked for in /usr/libexec/lippmann, runs lippmann devices"

ctrl() { dpkg-deb --ctrl-tarfile "$daemon" | tar -xO "./$1" 2>/dev/null; }
postinst=$(ctrl postinst) prerm=$(ctrl prerm) postrm=$(ctrl postrm)
# Enabled even when systemd is not running (the chroot of an image build).
grep -q 'deb-systemd-helper .*enable' <<<"$postinst" || fail "postinst does not enable the unit"
before_enable=$(grep -B3 'deb-systemd-helper .*enable' <<<"$postinst")
grep -q '/run/systemd/system' <<<"$before_enable" && fail "postinst enables the unit only when systemd runs"
grep -q 'deb-systemd-invoke \$_dh_action' <<<"$postinst" || fail "postinst does not (re)start the unit"
grep -q '_dh_action=start' <<<"$postinst" || fail "postinst does not start the unit on install"
grep -q '_dh_action=restart' <<<"$postinst" || fail "postinst does not restart the unit after an upgrade"
grep -q 'udevadm trigger --subsystem-match=gpio' <<<"$postinst" || fail "postinst does not apply the GPIO rule"
grep -q 'daemon-reload' <<<"$postinst" || fail "postinst does not reload systemd"
grep -q 'systemd-sysusers' <<<"$postinst" || fail "postinst does not create the user"
grep -q 'deb-systemd-invoke stop' <<<"$prerm" || fail "prerm does not stop the unit on removal"
grep -q 'daemon-reload' <<<"$postrm" || fail "postrm does not reload systemd"
grep -q 'purge' <<<"$postrm" && grep -q '/var/lib/lippmann' <<<"$postrm" || fail "postrm does not remove the state on purge"
# No kill from procps: the reload goes through the control socket.
grep -q '^ExecReload=/usr/sbin/lippmannd --reload' "$tmp/d/lib/systemd/system/lippmann.service" ||
  fail "ExecReload is not lippmannd --reload"
echo "maintainer scripts: enable (also in a chroot), start, restart on upgrade, stop, daemon-reload, purge"

depends=$(dpkg-deb -f "$daemon" Depends)
grep -Eq 'libopencv-(imgcodecs|videoio|highgui)|libgdal' <<<"$depends" && fail "lippmannd depends on $depends"
grep -q libc6 <<<"$depends" || fail "no computed dependencies: $depends"
echo "lippmannd Depends: $depends"

# The shipped configuration is valid: lippmannd parses it (its paths need not exist here).
sed -i "s#/usr/share/lippmann#$tmp/d/usr/share/lippmann#" "$tmp/d/etc/lippmann/lippmann.toml"
mkdir -p "$tmp/d/etc/lippmann/lippmann.toml.d"
printf '[control]\ndir = "%s/run"\n[state]\ndir = "%s/state"\n' "$tmp" "$tmp" >"$tmp/d/etc/lippmann/lippmann.toml.d/10-test.toml"
"$tmp/d/usr/sbin/lippmannd" --config "$tmp/d/etc/lippmann/lippmann.toml" --simulate --max-frames 1 2>"$tmp/log" ||
  { cat "$tmp/log"; fail "the shipped configuration does not load"; }
echo "package ok: lippmannd and lippmann-tools $(dpkg-deb -f "$daemon" Version)"
