#!/bin/bash
# Test copy of the board image only (lippmann-vmtest-gpio.service, before the
# daemon): the buttons' chip, simulated by gpio-sim through configfs, one bank
# of 4 lines labelled lippmann-buttons, lines 1 and 2 named BTN_NEXT and
# BTN_RECAL, pulled up (released: the buttons are active low). The sysfs
# directory of the chip goes to /run/vmtest-gpio for the test.
set -euo pipefail
mountpoint -q /sys/kernel/config || mount -t configfs none /sys/kernel/config
g=/sys/kernel/config/gpio-sim/lippmann
mkdir -p "$g/bank0/line1" "$g/bank0/line2"
echo 4 >"$g/bank0/num_lines"
echo lippmann-buttons >"$g/bank0/label"
echo BTN_NEXT >"$g/bank0/line1/name"
echo BTN_RECAL >"$g/bank0/line2/name"
echo 1 >"$g/live"
sysfs="/sys/devices/platform/$(cat "$g/dev_name")/$(cat "$g/bank0/chip_name")"
echo pull-up >"$sysfs/sim_gpio1/pull"
echo pull-up >"$sysfs/sim_gpio2/pull"
echo "$sysfs" >/run/vmtest-gpio
# The udev rule (60-lippmann-gpio.rules) gives the chip to the lippmann group:
# wait for that node only (udevadm settle would wait for the whole coldplug).
dev="/dev/$(cat "$g/bank0/chip_name")"
for _ in $(seq 1 300); do
  [ "$(stat -c %G "$dev" 2>/dev/null)" = lippmann ] && break
  sleep 0.1
done
ls -l /dev/gpiochip*
