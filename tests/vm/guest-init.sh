#!/bin/sh
# PID 1 of the VM tests' initramfs (busybox). Mounts the host's root
# filesystem read-only over 9p, the results share writable at its host path,
# and runs the suite script chrooted into the host root. Parameters come on
# the kernel command line: lippmann.run=SCRIPT lippmann.results=DIR
# lippmann.kroot=DIR (the cache entry with the module tree) and
# lippmann.keep=DIR,DIR (host directories the run needs, kept visible even
# under the guest's tmpfs mounts).
export PATH=/bin
# The first line past the firmware: the host's watchdog (tests/vm/accel.sh)
# waits for it (the kernel itself is quiet here).
echo "guest-init: started"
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

run= results= kroot= keep=
for arg in $(cat /proc/cmdline); do
  case "$arg" in
    lippmann.run=*) run="${arg#lippmann.run=}" ;;
    lippmann.results=*) results="${arg#lippmann.results=}" ;;
    lippmann.kroot=*) kroot="${arg#lippmann.kroot=}" ;;
    lippmann.keep=*) keep="${arg#lippmann.keep=}" ;;
  esac
done

opts=trans=virtio,version=9p2000.L,msize=512000
# The host root is read-only for the guest: let the guest cache it (programs
# and their libraries load once), the results share not.
mount -t 9p -o "$opts,ro,cache=loose" hostroot /host || fail "cannot mount the host root (9p)"
# A second view of the host root, before tmpfs covers /tmp, /run and /var/tmp:
# directories the run needs there (a CI checkout under /tmp) are bound back.
mkdir -p /saved
mount -o bind /host /saved
mount -t proc proc /host/proc
mount -o rbind /sys /host/sys
mount -o rbind /dev /host/dev
mkdir -p /dev/pts /dev/shm
mount -t devpts devpts /host/dev/pts
mount -t tmpfs tmpfs /host/dev/shm
mount -t tmpfs tmpfs /host/tmp
mount -t tmpfs tmpfs /host/run
mount -t tmpfs tmpfs /host/var/tmp
old_ifs=$IFS
IFS=,
for d in $keep; do
  case "$d" in
    /tmp/*|/run/*|/var/tmp/*) mkdir -p "/host$d" && mount -o bind "/saved$d" "/host$d" || fail "cannot expose $d" ;;
  esac
done
IFS=$old_ifs
mount -t 9p -o "$opts" results "/host$results" || fail "cannot mount the results share at $results"

echo "guest-init: running $run"
(chroot /host /usr/bin/env PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin HOME=/root /bin/bash "$run" "$results" "$kroot"; echo "$?" >"/host$results/guest.rc") 2>&1 |
  tee "/host$results/guest.log"
umount "/host$results"
poweroff -f
