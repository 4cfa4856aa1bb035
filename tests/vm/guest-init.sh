#!/bin/sh
# PID 1 of the VM tests' initramfs (busybox). Mounts the host's root
# filesystem read-only over 9p, the results share writable at its host path,
# and runs the suite script chrooted into the host root. Parameters come on
# the kernel command line: lippmann.run=SCRIPT lippmann.results=DIR
# lippmann.kroot=DIR (the cache entry with the module tree).
export PATH=/bin
mount -t proc proc /proc
mount -t sysfs sysfs /sys
mount -t devtmpfs devtmpfs /dev

fail() {
  echo "guest-init: $*"
  poweroff -f
}

for m in $(cat /modules/order); do
  insmod "/modules/$m" || fail "insmod $m failed"
done

run= results= kroot=
for arg in $(cat /proc/cmdline); do
  case "$arg" in
    lippmann.run=*) run="${arg#lippmann.run=}" ;;
    lippmann.results=*) results="${arg#lippmann.results=}" ;;
    lippmann.kroot=*) kroot="${arg#lippmann.kroot=}" ;;
  esac
done

opts=trans=virtio,version=9p2000.L,msize=512000
# The host root is read-only for the guest: let the guest cache it (programs
# and their libraries load once), the results share not.
mount -t 9p -o "$opts,ro,cache=loose" hostroot /host || fail "cannot mount the host root (9p)"
mount -t proc proc /host/proc
mount -o rbind /sys /host/sys
mount -o rbind /dev /host/dev
mkdir -p /dev/pts /dev/shm
mount -t devpts devpts /host/dev/pts
mount -t tmpfs tmpfs /host/dev/shm
mount -t tmpfs tmpfs /host/tmp
mount -t tmpfs tmpfs /host/run
mount -t tmpfs tmpfs /host/var/tmp
mount -t 9p -o "$opts" results "/host$results" || fail "cannot mount the results share at $results"

echo "guest-init: running $run"
(chroot /host /usr/bin/env PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin HOME=/root /bin/bash "$run" "$results" "$kroot"; echo "$?" >"/host$results/guest.rc") 2>&1 |
  tee "/host$results/guest.log"
umount "/host$results"
poweroff -f
