#!/usr/bin/env bash
# Builds a signed RAUC update bundle of the board image's root filesystem from
# the project's .debs: the root a board with slots (build-image.sh --slots ab)
# installs into its other slot with `rauc install` (docs/image.md, "Updates").
#
# Usage: build-bundle.sh OUT.raucb --deb FILE [--deb FILE...]
#                        [--cert CERT.pem --key KEY.pem] [--version V]
#                        [--kernel linux-image-KVER=PKGVER] [--mirror URL]
#        build-bundle.sh OUT.raucb --root-ext4 FILE --version V [--cert ... --key ...]
#                        [--arch amd64|arm64]
#                        a root filesystem made elsewhere (a release pipeline's,
#                        or the VM test's copy with its own additions)
# The root is build-image.sh's, made from the same cached Debian base with
# the same steps, and taken from its slot A: what a fresh image would boot.
# Bundle format verity (dm-verity over the squashfs payload, zstd: every
# block is checked as it is read during the install), compatible
# lippmann-board-ARCH (amd64, the one with slots; --arch with --root-ext4
# names another, which such a board refuses), version the lippmannd
# package's unless --version.
# Without --cert/--key it is signed with the development key build-image.sh
# makes ($LIPPMANN_IMAGE_CACHE/dev-signing/), which images built here trust:
# for tests and a desk, not a fleet (docs/image.md says how to keep a real
# key out of the tree). Writes OUT.raucb and prints `rauc info` of it.
# Exit 77 naming what is missing (rauc, mksquashfs, root), 2 bad usage, 1 a
# failure.
set -euo pipefail
say() { echo "build-bundle: $*" >&2; }
missing() { say "MISSING: $*"; exit 77; }
usage() { sed -n '6,12p' "$0" >&2; exit 2; }

[ $# -ge 1 ] || usage
out=$(realpath -m "$1")
shift
case "$out" in *.raucb) ;; *) say "$out: a bundle's name ends in .raucb (RAUC refuses others)"; exit 2 ;; esac
image_args=()
cert="" key="" version="" root_ext4="" arch=amd64
debs=()
while [ $# -gt 0 ]; do
  case "$1" in
    --deb) debs+=("$(realpath "$2")"); image_args+=(--deb "$(realpath "$2")"); shift 2 ;;
    --cert) cert=$(realpath "$2"); shift 2 ;;
    --key) key=$(realpath "$2"); shift 2 ;;
    --version) version=$2; shift 2 ;;
    --root-ext4) root_ext4=$(realpath "$2"); shift 2 ;;
    --arch) arch=$2; shift 2 ;;
    --kernel | --mirror) image_args+=("$1" "$2"); shift 2 ;;
    *) usage ;;
  esac
done
if [ -n "$root_ext4" ]; then
  [ -f "$root_ext4" ] || { say "--root-ext4 $root_ext4: no such file"; exit 2; }
  [ ${#debs[@]} -eq 0 ] || { say "--root-ext4 and --deb exclude each other"; exit 2; }
  [ -n "$version" ] || { say "--root-ext4 needs --version"; exit 2; }
  case "$arch" in amd64 | arm64) ;; *) say "--arch $arch: amd64 or arm64"; exit 2 ;; esac
else
  [ "$arch" = amd64 ] || { say "--arch $arch: with --deb only amd64 (the image with slots; docs/image.md)"; exit 2; }
  [ ${#debs[@]} -gt 0 ] || { say "give at least one --deb FILE"; usage; }
fi
{ [ -z "$cert" ] && [ -z "$key" ]; } || { [ -f "$cert" ] && [ -f "$key" ]; } ||
  { say "--cert and --key go together, and both must exist (cert '$cert', key '$key')"; exit 2; }
[ "$(id -u)" -eq 0 ] || missing "root (build-image.sh: debootstrap and chroot)"
for tool in rauc mksquashfs sfdisk dd e2fsck openssl dpkg-deb; do
  command -v "$tool" >/dev/null || missing "tool '$tool' (scripts/install-deps.sh: rauc, squashfs-tools)"
done
cache="${LIPPMANN_IMAGE_CACHE:-/var/cache/lippmann-image}"
if [ -z "$cert" ]; then
  cert="$cache/dev-signing/cert.pem" key="$cache/dev-signing/key.pem"
  say "signing with the DEVELOPMENT key $cert (give --cert and --key for a fleet)"
fi
if [ -z "$version" ]; then
  for d in "${debs[@]}"; do
    [ "$(dpkg-deb -f "$d" Package)" = lippmannd ] && version=$(dpkg-deb -f "$d" Version)
  done
  [ -n "$version" ] || { say "no lippmannd .deb among the --deb files to take the version from: give --version"; exit 2; }
fi
start=$(date +%s)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# 1. The root: an image built as for a board (its slot A), the same keyring;
#    or the one given.
mkdir -p "$work/bundle"
if [ -n "$root_ext4" ]; then
  cp --sparse=always "$root_ext4" "$work/bundle/rootfs.ext4"
  a_size=$(( $(stat -c %s "$root_ext4") / 512 ))
else
  keyring_args=()
  [ -f "$cert" ] && keyring_args=(--keyring "$cert")
  bash "$(dirname "$0")/build-image.sh" "$work/image.img" --slots ab "${keyring_args[@]}" "${image_args[@]}" >"$work/image.log" 2>&1 ||
    { rc=$?; tail -20 "$work/image.log" >&2; say "build-image.sh failed"; exit "$rc"; }
  line=$(sfdisk -d "$work/image.img" | grep 'name="lippmann-root-a"') || { say "no slot A in the image"; exit 1; }
  a_start=$(sed -n 's/.*start= *\([0-9]*\).*/\1/p' <<<"$line")
  a_size=$(sed -n 's/.*size= *\([0-9]*\).*/\1/p' <<<"$line")
  dd if="$work/image.img" of="$work/bundle/rootfs.ext4" bs=512 skip="$a_start" count="$a_size" conv=sparse status=none
  rm -f "$work/image.img"
fi
[ -f "$cert" ] || { say "no signing certificate at $cert (build-image.sh makes the development one)"; exit 1; }
e2fsck -fn "$work/bundle/rootfs.ext4" >"$work/e2fsck.log" 2>&1 || { cat "$work/e2fsck.log" >&2; say "the root does not check clean"; exit 1; }

# 2. The manifest and the signed bundle.
cat >"$work/bundle/manifest.raucm" <<EOF
[update]
compatible=lippmann-board-$arch
version=$version
description=Lippmann board root filesystem (packaging/build-bundle.sh)
build=$(date -u +%Y%m%dT%H%M%SZ)

[bundle]
format=verity

[image.rootfs]
filename=rootfs.ext4
EOF
mkdir -p "$(dirname "$out")"
rm -f "$out"
# zstd at level 3: the same size as mksquashfs's default gzip (433 against
# 426 MiB for this root) in 9 s instead of 221 s; the kernel reads it
# (CONFIG_SQUASHFS_ZSTD).
rauc bundle --cert="$cert" --key="$key" --keyring="$cert" --mksquashfs-args="-comp zstd -Xcompression-level 3" \
  "$work/bundle" "$out" >"$work/bundle.log" 2>&1 ||
  { cat "$work/bundle.log" >&2; say "rauc bundle failed"; exit 1; }
rauc info --keyring="$cert" "$out" 2>/dev/null || { say "rauc info cannot verify $out"; exit 1; }
say "bundle $out: $(du -h "$out" | cut -f1), version $version, root $(( a_size / 2048 )) MiB, in $(( $(date +%s) - start )) s"
echo "$out"
