#!/bin/bash
# The buttons' chip for the VM tests (the VM suite's guest and the board
# image's test copy), simulated by gpio-sim through configfs: one bank of 4
# lines labelled lippmann-buttons, lines 1 and 2 named BTN_NEXT and
# BTN_RECAL. The gpio-sim module must be loaded. Prints the chip's sysfs
# directory (its sim_gpioN/pull files press and release the lines).
set -euo pipefail
mountpoint -q /sys/kernel/config || mount -t configfs none /sys/kernel/config
g=/sys/kernel/config/gpio-sim/lippmann
mkdir -p "$g/bank0/line1" "$g/bank0/line2"
echo 4 >"$g/bank0/num_lines"
echo lippmann-buttons >"$g/bank0/label"
echo BTN_NEXT >"$g/bank0/line1/name"
echo BTN_RECAL >"$g/bank0/line2/name"
echo 1 >"$g/live"
echo "/sys/devices/platform/$(cat "$g/dev_name")/$(cat "$g/bank0/chip_name")"
