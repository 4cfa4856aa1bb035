#!/bin/bash
# Test copy of the board image only (lippmann-vmtest-gpio.service, before the
# daemon): the buttons' chip (gpio-sim-chip.sh, copied beside this script as
# lippmann-vmtest-gpio-chip), lines 1 and 2 pulled up (released: the buttons
# are active low). The sysfs directory of the chip goes to /run/vmtest-gpio
# for the test.
set -euo pipefail
sysfs=$(/usr/local/sbin/lippmann-vmtest-gpio-chip)
chip=$(basename "$sysfs")
echo pull-up >"$sysfs/sim_gpio1/pull"
echo pull-up >"$sysfs/sim_gpio2/pull"
echo "$sysfs" >/run/vmtest-gpio
# The udev rule (60-lippmann-gpio.rules) gives the chip to the lippmann-gpio group:
# wait for that node only (udevadm settle would wait for the whole coldplug).
dev="/dev/$chip"
for _ in $(seq 1 300); do
  [ "$(stat -c %G "$dev" 2>/dev/null)" = lippmann-gpio ] && break
  sleep 0.1
done
ls -l /dev/gpiochip*
