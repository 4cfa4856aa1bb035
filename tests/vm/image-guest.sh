#!/bin/bash
# The board image's VM test, guest side: run by lippmann-vmtest.service (a
# oneshot added only to the test's copy of the image, after multi-user.target)
# with systemd as PID 1. Results go to the 9p share "results" (the host's
# results directory): <piece>.status (PASS, FAIL or SKIP with the reason),
# <piece>.log, figures.txt ("name value unit"). The boot's phase comes on the
# kernel command line (lippmann.vmtest=N) or, for an image booted through its
# own GRUB (with slots), in the share's "phase": 1 (ready, panel, gpio, kill,
# stall, slots, registration saved, then power off); 2 (the registration
# survived the reboot, cpu, upgrade, then purge, or with slots the refused
# bundles and an install into B); with slots 3 (B's failing tries, each
# rebooted by the board itself, then on A the rollback and the install that
# the host kills), 4 (A as before after the kill; the install again), 5 (B's
# first boot: updated, purge). Host side: tests/vm/run-image-test.sh.
set -uo pipefail
export PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin
R=/run/vmtest
mkdir -p "$R"
mountpoint -q "$R" || mount -t 9p -o trans=virtio,version=9p2000.L,msize=512000 results "$R" || {
  echo "image-guest: cannot mount the results share" >/dev/console
  systemctl poweroff --no-block
  exit 1
}
# The phase: on the kernel command line, or (an image booted through its own
# GRUB, whose command line the host cannot add to) in the share's "phase".
phase=$(sed -n 's/.*lippmann\.vmtest=\([0-9]*\).*/\1/p' /proc/cmdline)
[ -n "$phase" ] || phase=$(cat "$R/phase" 2>/dev/null)
exec >>"$R/guest-$phase.log" 2>&1
echo "image-guest: phase $phase, kernel $(uname -r), uptime $(cut -d' ' -f1 /proc/uptime) s"

unit=lippmann.service
[ -f /lib/systemd/system/lippmannd.service ] && unit=lippmannd.service
pkg=lippmann
dpkg-query -W -f='${Status}' lippmannd 2>/dev/null | grep -q installed && pkg=lippmannd

status() { echo "$2" >"$R/$1.status"; echo "== $1: $2"; }
figure() { echo "$1 $2 $3" >>"$R/figures.txt"; echo "figure: $1 $2 $3"; }
prop() { systemctl show -P "$1" "$unit"; }
now() { date +%s.%N; }
since() { awk "BEGIN{printf \"%.2f\", $(now) - $1}"; }
# The control client: lippmann-tools' `lippmann ctl` where the image has it,
# else the daemon's own `lippmannd ctl` (the arm64 image: no tools package).
ctl() { if command -v lippmann >/dev/null; then lippmann ctl "$@"; else lippmannd ctl "$@"; fi; }
ctl_status() { ctl status 2>/dev/null; }
top_key() {  # KEY: a top-level string or number of `lippmann ctl status` (printed with indent 2)
  ctl_status | sed -n "s/^  \"$1\": \"\{0,1\}\([^\",]*\)\"\{0,1\},\{0,1\}$/\1/p"
}
running() { [ "$(prop ActiveState)" = active ] && [ "$(prop SubState)" = running ]; }
wait_new_ready() {  # OLD_PID TIMEOUT_S: until a different main PID is active/running (READY again)
  local old="$1" until=$(( $(date +%s) + $2 )) p
  while [ "$(date +%s)" -lt "$until" ]; do
    p=$(prop MainPID)
    if [ "$p" != 0 ] && [ "$p" != "$old" ] && running; then echo "$p"; return 0; fi
    sleep 0.2
  done
  return 1
}

# --- purge: the state goes with the package ---------------------------------
purge_piece() {
  ls -la /var/lib/lippmann >"$R/purge.log" 2>&1
  apt-get purge -y "$pkg" >>"$R/purge.log" 2>&1
  local rc=$? left
  left=$(find /var/lib/lippmann -mindepth 1 -maxdepth 1 ! -name lost+found 2>/dev/null | paste -sd' ')
  { echo "left: $left"; ls -la /var/lib/lippmann; systemctl status --no-pager "$unit"; } >>"$R/purge.log" 2>&1
  if [ "$rc" -ne 0 ]; then
    status purge "FAIL (apt-get purge $pkg exited $rc)"
  elif dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -qE ' (installed|config-files|half-installed|half-configured|unpacked)$'; then
    status purge "FAIL ($pkg still $(dpkg-query -W -f='${Status}' "$pkg"))"
  elif [ -n "$left" ]; then
    status purge "FAIL (the state stayed in /var/lib/lippmann: $left)"
  else
    status purge PASS
  fi
}
grubenv_list() { grub-editenv /boot/efi/EFI/BOOT/grubenv list 2>&1; }
# status.slots (lippmannd's report of lippmann-slot's): its block, a key of
# it, a key of its "other" (printed with indent 2, keys sorted).
slots_block() { ctl_status | sed -n '/^  "slots": {/,/^  }/p'; }
# A string's value (may hold commas; escaped quotes stay escaped), else a
# number's, a boolean's or null.
json_val() {  # INDENT KEY
  sed -n -e "s/^$1\"$2\": \"\(.*\)\",\{0,1\}$/\1/p" -e t -e "s/^$1\"$2\": \([^\",]*\),\{0,1\}$/\1/p"
}
slot_key() { slots_block | json_val '    ' "$1"; }
other_key() { slots_block | sed -n '/^    "other": {/,/^    }/p' | json_val '      ' "$1"; }
booted_slot() { sed -n 's/.*rauc\.slot=\([A-Z]\).*/\1/p' /proc/cmdline; }
wait_running() {  # until the unit is active/running (READY), at most 120 s
  local until=$(( $(date +%s) + 120 ))
  while [ "$(date +%s)" -lt "$until" ]; do running && return 0; sleep 0.5; done
  return 1
}
# registration_kept: the registration saved in boot 1 is the same file now.
registration_kept() {
  local want have
  want=$(cat "$R/registration.sha" 2>/dev/null)
  have=$(sha256sum /var/lib/lippmann/display_registration.toml 2>/dev/null | cut -d' ' -f1)
  [ -n "$want" ] && [ "$have" = "$want" ] && return 0
  echo "the registration did not survive (sha ${have:-missing}, before ${want:-none}); "
  return 1
}
end_phase() {  # N: the journal saved, the root read-only, synced, powered off
  journalctl -b --no-pager >"$R/journal-$1.log" 2>&1
  mount -o remount,ro / 2>/dev/null
  sync
  echo "image-guest: phase $1 done"
  systemctl poweroff --no-block
  exit 0
}
wait_marked() {  # until lippmann-mark-good.service is active or failed (90 s)
  local until=$(( $(date +%s) + 90 ))
  while [ "$(date +%s)" -lt "$until" ]; do
    case "$(systemctl show -P ActiveState lippmann-mark-good.service)" in active | failed) return 0 ;; esac
    sleep 0.5
  done
}

# --- install (an image with slots, a bundle in the share): rauc install
# writes the other slot and makes it the one GRUB tries next ----------------
install_piece() {  # PIECE BUNDLE SLOT
  local piece=$1 bundle=$2 to=$3 t0 rc dt env_list why=""
  mount -o remount,ro / 2>/dev/null
  t0=$(now)
  rauc install "$bundle" >"$R/$piece.log" 2>&1
  rc=$?
  dt=$(since "$t0")
  env_list=$(grubenv_list)
  { echo "rc $rc after $dt s"; echo "$env_list"; rauc status --detailed 2>&1; } >>"$R/$piece.log"
  [ "$rc" = 0 ] || why+="rauc install exited $rc ($(grep -v '^$' "$R/$piece.log" | tail -3 | paste -sd' ')); "
  printf '%s\n' "$env_list" | grep -qx "ORDER=$to [AB]" || why+="grubenv ORDER does not start with $to; "
  printf '%s\n' "$env_list" | grep -qx "${to}_OK=1" || why+="grubenv ${to}_OK is not 1; "
  if [ -z "$why" ]; then
    status "$piece" "PASS (rauc install of $(basename "$bundle") into slot $to in $dt s: $(printf '%s\n' "$env_list" | paste -sd' '))"
    figure "bundle_$piece" "$dt" "s (rauc install of $(basename "$bundle") from the 9p share into slot $to)"
  else
    status "$piece" "FAIL (${why%; })"
  fi
}

# --- refused: a bundle signed with another key, and one for the other
# architecture: rauc refuses each with a message, and nothing changes -------
refused_piece() {
  local before after b out rc why="" said=""
  before=$(grubenv_list; rauc status --output-format=json 2>&1)
  for b in other-key other-arch; do
    out=$(rauc install "$R/$b.raucb" 2>&1)
    rc=$?
    { echo "== $b.raucb: rc $rc"; echo "$out"; } >>"$R/refused.log"
    [ "$rc" != 0 ] || why+="$b.raucb was installed (rc 0); "
    case "$b" in
      other-key) printf '%s' "$out" | grep -qiE 'signature|verif|certificate' || why+="$b: no word of the signature in '$(printf '%s' "$out" | tail -1)'; " ;;
      other-arch) printf '%s' "$out" | grep -qi 'compatible' || why+="$b: no word of the compatible in '$(printf '%s' "$out" | tail -1)'; " ;;
    esac
    said+="$b: '$(printf '%s' "$out" | grep -iE 'signature|verif|certificate|compatible' | tail -1 | cut -c1-140)'; "
  done
  after=$(grubenv_list; rauc status --output-format=json 2>&1)
  [ "$before" = "$after" ] || why+="the slots changed: '$before' -> '$after'; "
  if [ -z "$why" ]; then status refused "PASS (${said%; }; grubenv and slots unchanged)"; else status refused "FAIL (${why%; })"; fi
}

if [ "$phase" = 1 ]; then
  # --- ready: the unit reached READY (Type=notify) with no manual step ------
  ok=0
  until=$(( $(date +%s) + 120 ))
  while [ "$(date +%s)" -lt "$until" ]; do running && { ok=1; break; }; sleep 0.5; done
  {
    systemctl status --no-pager "$unit"
    systemctl show -p Type,ActiveState,SubState,UnitFileState,MainPID,NRestarts,ExecMainStartTimestampMonotonic,ActiveEnterTimestampMonotonic "$unit"
    echo "is-enabled: $(systemctl is-enabled "$unit")"
    journalctl -b -u "$unit" --no-pager
  } >"$R/ready.log" 2>&1
  if [ "$ok" = 1 ] && [ "$(prop Type)" = notify ]; then
    status ready PASS
    figure kernel_start_to_ready "$(awk "BEGIN{printf \"%.2f\", $(prop ActiveEnterTimestampMonotonic)/1e6}")" "s (guest CLOCK_MONOTONIC; READY=1 comes after the first presented frame)"
    figure unit_start_to_ready "$(awk "BEGIN{printf \"%.2f\", ($(prop ActiveEnterTimestampMonotonic)-$(prop ExecMainStartTimestampMonotonic))/1e6}")" "s (lippmannd exec to READY)"
  else
    status ready "FAIL ($unit is $(prop ActiveState)/$(prop SubState), Type=$(prop Type), enabled: $(systemctl is-enabled "$unit" 2>&1))"
  fi
  # --- gpu: render.backend = auto, the shipped default, on the panel's GBM
  # and EGL (llvmpipe here): the GPU must draw, with no crash. Under TCG the
  # guest CPU is a Nehalem (tests/vm/accel.sh): QEMU 7.2's emulated AVX2
  # gather faulted in llvmpipe (docs/image.md). A driver crash falls back to
  # the CPU after one restart; the daemon's tests check that path
  # (LippmanndGpu.ADriverCrashIsRemembered...), and here it is a failure.
  render=$(ctl_status | awk '/^  "render": \{/{on=1} on{print} on&&/^  \}/{exit}')
  backend=$(printf '%s\n' "$render" | sed -n 's/^    "backend": "\([a-z]*\)".*/\1/p')
  reason=$(printf '%s\n' "$render" | sed -n 's/^    "reason": "\(.*\)",\{0,1\}$/\1/p')
  crashes=$(journalctl -b -u "$unit" --no-pager | grep -c 'code=killed, status=11/SEGV')
  { echo "$render"; journalctl -b -u "$unit" --no-pager | grep -E 'renderer|output:|SEGV|earlier start'; } >"$R/gpu.log" 2>&1
  if [ "$backend" = gpu ] && [ "$crashes" = 0 ]; then
    status gpu "PASS (auto drew on the GPU: $(printf '%s\n' "$render" | sed -n 's/^    "gl_renderer": "\(.*\)".*/\1/p'); no crash)"
  else
    status gpu "FAIL (backend '$backend', $crashes crashes in the GPU driver, NRestarts $(prop NRestarts), reason: $reason)"
  fi
  by=$(sed -n 's/^enabled_by: //p' /usr/share/lippmann-image/manifest)
  if [ "$(systemctl is-enabled "$unit" 2>&1)" != enabled ]; then
    status enabled "FAIL ($unit is $(systemctl is-enabled "$unit" 2>&1) in the image)"
  elif [ "$by" != package ]; then
    status enabled "FAIL (the manifest says the unit was enabled by: $by)"
  else
    status enabled PASS
  fi
  # The boot is finished once this unit (Type=exec, after multi-user.target) started.
  until=$(( $(date +%s) + 60 ))
  while [ "$(date +%s)" -lt "$until" ] && ! systemd-analyze >/dev/null 2>&1; do sleep 1; done
  systemd-analyze >"$R/systemd-analyze.txt" 2>&1
  systemd-analyze blame --no-pager >>"$R/systemd-analyze.txt" 2>&1
  systemd-analyze critical-chain --no-pager "$unit" >"$R/critical-chain.txt" 2>&1

  # --- boot: the read-only layout as intended, no failed unit ----------------
  failed=$(systemctl list-units --failed --plain --no-legend --no-pager | awk '{print $1}' | grep -v '^lippmann-vmtest' | paste -sd' ')
  { findmnt -no TARGET,FSTYPE,OPTIONS / /var/lib/lippmann /tmp /var/tmp; cat /proc/mounts; systemctl list-units --failed --no-pager;
    journalctl -b -p warning --no-pager; } >"$R/boot.log" 2>&1
  why=""
  findmnt -no OPTIONS / | grep -qw ro || why+="root not read-only; "
  findmnt -no OPTIONS /var/lib/lippmann | grep -qw rw || why+="/var/lib/lippmann not a writable mount; "
  # data=journal is the superblock's default mount option (tune2fs -o
  # journal_data): /proc/mounts shows only what differs from it.
  findmnt -no OPTIONS /var/lib/lippmann | grep -qE 'data=(ordered|writeback)' && why+="state mounted without data=journal; "
  tune2fs -l "$(findmnt -no SOURCE /var/lib/lippmann)" | grep -q '^Default mount options:.*journal_data' ||
    why+="state partition's default mount options lack journal_data; "
  [ "$(findmnt -no FSTYPE /tmp)" = tmpfs ] || why+="/tmp not tmpfs; "
  [ -n "$failed" ] && why+="failed units: $failed; "
  [ "$(findmnt -no SOURCE /etc/machine-id)" != "" ] || why+="machine-id not transient; "
  # arm64: the Pi's boot partition (build-image.sh) mounted read-only, its
  # config.txt naming a kernel and initramfs that are there, its cmdline.txt
  # the root this boot runs on.
  if [ "$(uname -m)" = aarch64 ]; then
    B=/boot/firmware
    { findmnt -no FSTYPE,OPTIONS $B; ls -la $B
      echo "--- config.txt"; cat $B/config.txt; echo "--- cmdline.txt"; cat $B/cmdline.txt; } >>"$R/boot.log" 2>&1
    [ "$(findmnt -no FSTYPE $B)" = vfat ] || why+="$B not a vfat mount; "
    findmnt -no OPTIONS $B | grep -qE '(^|,)ro(,|$)' || why+="$B not read-only; "
    k=$(sed -n 's/^kernel=//p' $B/config.txt 2>/dev/null)
    i=$(sed -n 's/^initramfs \([^ ]*\).*/\1/p' $B/config.txt 2>/dev/null)
    { [ -n "$k" ] && [ -f "$B/$k" ]; } || why+="config.txt's kernel '$k' not on $B; "
    { [ -n "$i" ] && [ -f "$B/$i" ]; } || why+="config.txt's initramfs '$i' not on $B; "
    [ -f $B/bcm2711-rpi-4-b.dtb ] || why+="no Pi 4 device tree on $B; "
    grep -q "root=UUID=$(findmnt -no UUID /) " $B/cmdline.txt 2>/dev/null ||
      why+="cmdline.txt does not name the root's UUID $(findmnt -no UUID /); "
  fi
  if [ -z "$why" ]; then status boot PASS; else status boot "FAIL (${why%; })"; fi

  # --- slots (an image with slots): GRUB booted slot A, RAUC knows the two
  # slots, and the boot was marked good after READY (lippmann-mark-good) ----
  if [ -f /etc/rauc/system.conf ]; then
    mg=lippmann-mark-good.service
    until=$(( $(date +%s) + 90 ))
    while [ "$(date +%s)" -lt "$until" ]; do
      case "$(systemctl show -P ActiveState $mg)" in active | failed) break ;; esac
      sleep 0.5
    done
    env_list=$(grub-editenv /boot/efi/EFI/BOOT/grubenv list 2>&1)
    rs=$(rauc status --detailed --output-format=json 2>"$R/slots.err")
    { echo "$env_list"; echo "$rs"; cat "$R/slots.err"; systemctl status --no-pager $mg; cat /proc/cmdline; } >"$R/slots.log" 2>&1
    booted=$(printf '%s' "$rs" | sed -n 's/.*"booted":"\([^"]*\)".*/\1/p')
    why=""
    [ "$booted" = A ] || why+="rauc says booted '${booted}', not A; "
    grep -q 'rauc.slot=A' /proc/cmdline || why+="the kernel command line has no rauc.slot=A; "
    [ "$(systemctl show -P ActiveState $mg)" = active ] || why+="$mg is $(systemctl show -P ActiveState $mg); "
    printf '%s\n' "$env_list" | grep -qx 'A_OK=1' || why+="grubenv A_OK is not 1; "
    printf '%s\n' "$env_list" | grep -qx 'A_TRY=0' || why+="grubenv A_TRY is not 0 after mark-good; "
    printf '%s\n' "$env_list" | grep -qx 'B_OK=0' || why+="grubenv B_OK is not 0 (B is empty); "
    # lippmannd's status says it too (lippmann-slot's report, after the mark).
    slots_block >>"$R/slots.log"
    v=$(dpkg-query -W -f='${Version}' "$pkg")
    [ "$(slot_key booted)" = A ] || why+="status.slots.booted is '$(slot_key booted)', not A; "
    [ "$(slot_key version)" = "$v" ] || why+="status.slots.version is '$(slot_key version)', not the image's lippmannd $v; "
    [ "$(slot_key boot_status)" = good ] || why+="status.slots.boot_status is '$(slot_key boot_status)', not good; "
    [ "$(other_key slot)" = B ] && [ "$(other_key bootable)" = false ] ||
      why+="status.slots.other is '$(other_key slot)' bootable '$(other_key bootable)', not B false; "
    if [ -z "$why" ]; then
      status slots "PASS (GRUB booted slot A, rauc: booted $booted; marked good after READY: $(printf '%s\n' "$env_list" | paste -sd' '); status.slots: booted A $v good, other B not bootable)"
      figure ready_to_marked_good "$(awk "BEGIN{printf \"%.2f\", ($(systemctl show -P ActiveEnterTimestampMonotonic $mg) - $(prop ActiveEnterTimestampMonotonic))/1e6}")" \
        "s (lippmann.service READY to the slot marked good)"
    else
      status slots "FAIL (${why%; })"
    fi
  fi

  # Without a READY daemon the rest of boot 1 has nothing to check (and
  # `kill 0` would hit this script's own process group).
  if ! running || [ "$(prop MainPID)" = 0 ]; then
    for p in gpio panel kill stall; do status "$p" "FAIL (the daemon is not running: $(prop ActiveState)/$(prop SubState), see ready.log)"; done
    journalctl -b --no-pager >"$R/journal-1.log" 2>&1
    sync
    systemctl poweroff --no-block
    exit 0
  fi

  # --- gpio: a press of the simulated next-scene button switches the scene ----
  gpio=$(cat /run/vmtest-gpio 2>/dev/null)
  # A press while the daemon (re)starts is lost (a button held at start is no
  # press): press once it has been READY for 3 s.
  pid=$(prop MainPID); sleep 3
  if [ "$(prop MainPID)" != "$pid" ] || ! running; then wait_new_ready "$pid" 60 >/dev/null; fi
  scene0=$(top_key scene)
  if [ -z "$gpio" ] || [ ! -e "$gpio/sim_gpio1/pull" ]; then
    status gpio "FAIL (no gpio-sim chip: see lippmann-vmtest-gpio.service's log)"
  else
    t0=$(now)
    echo pull-down >"$gpio/sim_gpio1/pull"; sleep 0.2; echo pull-up >"$gpio/sim_gpio1/pull"
    scene1=$scene0
    until=$(( $(date +%s) + 60 ))
    while [ "$(date +%s)" -lt "$until" ]; do
      scene1=$(top_key scene); [ -n "$scene1" ] && [ "$scene1" != "$scene0" ] && break; sleep 0.2
    done
    dt=$(since "$t0")
    journalctl -b -u "$unit" --no-pager | tail -20 >"$R/gpio.log"
    if [ -n "$scene0" ] && [ "$scene1" != "$scene0" ]; then
      status gpio "PASS (scene $scene0 -> $scene1)"
      figure gpio_press_to_scene_change "$dt" "s (press to status.scene changed; the new scene is drawn off the loop first)"
    elif journalctl -b -u "$unit" --no-pager --since "@${t0%.*}" | grep -q 'button next_scene'; then
      why="the press was seen (button next_scene) but the scene stayed '$scene0'"
      journalctl -b -u "$unit" --no-pager --since "@${t0%.*}" | grep -q 'Watchdog timeout' &&
        why+="; the watchdog killed the daemon while it switched scenes (it restarted on the initial scene)"
      status gpio "FAIL ($why, $dt s)"
    else
      status gpio "FAIL (no button event in the daemon's log; scene stayed '$scene0' for $dt s after the press)"
    fi
  fi

  # --- panel: what vkms scans out, read back (the host compares it) -----------
  ctl_status >"$R/panel-before.json"
  pid=$(prop MainPID); n0=$(prop NRestarts)
  if ctl screenshot "$R/shot.png" >"$R/panel.log" 2>&1; then
    sleep 6  # past WatchdogSec: a screenshot that stalled the loop shows as a restart
    ctl_status >"$R/panel-after.json"
    if [ "$(prop MainPID)" != "$pid" ] || [ "$(prop NRestarts)" != "$n0" ]; then
      status panel "FAIL (the daemon restarted after the screenshot: pid $pid -> $(prop MainPID), NRestarts $n0 -> $(prop NRestarts); see journal-1.log)"
    else
      status panel "PENDING (the host compares the read-back with the CPU renderer)"
    fi
  else
    status panel "FAIL (ctl screenshot failed: $(tail -1 "$R/panel.log"))"
  fi

  # --- kill: SIGKILL, Restart=on-failure brings it back to READY ------------
  pid=$(prop MainPID); n0=$(prop NRestarts)
  t0=$(now)
  [ "$pid" != 0 ] && kill -KILL "$pid"
  if new=$(wait_new_ready "$pid" 120); then
    dt=$(since "$t0")
    status kill "PASS (pid $pid killed, $new READY after $dt s, NRestarts $n0 -> $(prop NRestarts))"
    figure sigkill_to_ready "$dt" "s (RestartSec=2s, then start to READY)"
  else
    status kill "FAIL (no new READY main process 120 s after SIGKILL of $pid: $(prop ActiveState)/$(prop SubState))"
  fi

  # --- stall: SIGSTOP, the watchdog (WatchdogSec=5s) trips, it comes back -----
  pid=$(prop MainPID)
  t0=$(now); t0s=$(date +%s)
  [ "$pid" != 0 ] && kill -STOP "$pid"
  if new=$(wait_new_ready "$pid" 180); then
    dt=$(since "$t0")
    trip=$(journalctl -b -u "$unit" -o short-unix --no-pager --since "@$t0s" | grep -m1 -i 'watchdog timeout' | cut -d' ' -f1)
    status stall "PASS (pid $pid stopped, watchdog: '$(journalctl -b -u "$unit" --no-pager --since "@$t0s" | grep -m1 -i 'watchdog' | cut -c1-120)', $new READY after $dt s)"
    [ -n "$trip" ] && figure watchdog_stop_to_trip "$(awk "BEGIN{printf \"%.2f\", $trip - $t0}")" "s (WatchdogSec=5s)"
    figure watchdog_stop_to_ready "$dt" "s (trip, SIGABRT, RestartSec=2s, start to READY)"
  else
    kill -CONT "$pid" 2>/dev/null
    status stall "FAIL (no new READY main process 180 s after SIGSTOP of $pid: $(prop ActiveState)/$(prop SubState))"
  fi
  journalctl -b -u "$unit" --no-pager | tail -40 >"$R/kill-stall.log"

  # --- registration saved now, checked after the reboot ------------------------
  {
    ctl align on
    ctl align rotation = 0.25
    ctl align save
    ctl align off
    ls -la /var/lib/lippmann
    cat /var/lib/lippmann/display_registration.toml
  } >"$R/registration-save.log" 2>&1
  sha256sum /var/lib/lippmann/display_registration.toml 2>/dev/null | cut -d' ' -f1 >"$R/registration.sha"
  end_phase 1
fi

if [ "$phase" = 3 ]; then
  # --- phase 3 (the faults): slot B holds a bundle whose daemon cannot start.
  # Each boot of B is one try: lippmann.service's restarts run out, and
  # lippmann-slot reboots (the host boots again with the same phase). After
  # three, GRUB boots A, marked bad by then: the rollback piece. Then the
  # good bundle's install into B begins, and the host kills qemu in the middle
  # of it (phase 4 checks that A boots as before). ------------------------------
  b=$(booted_slot)
  if [ "$b" = B ]; then
    echo "$(date -u +%H:%M:%S) uptime $(cut -d' ' -f1 /proc/uptime) s: slot B, $(grubenv_list | paste -sd' ')" >>"$R/tries-B.txt"
    # The board reboots itself; if it does not, the piece fails here.
    sleep 240
    { systemctl status --no-pager "$unit" lippmann-slot-failed.service; journalctl -b --no-pager | tail -60; } >"$R/rollback.log" 2>&1
    status rollback "FAIL (slot B's failing boot was not rebooted 240 s after the test started: $(prop ActiveState)/$(prop SubState), NRestarts $(prop NRestarts); see rollback.log)"
    systemctl poweroff --no-block
    exit 0
  fi
  wait_running
  wait_marked
  awk "BEGIN{printf \"%.2f\n\", $(prop ActiveEnterTimestampMonotonic)/1e6}" >"$R/ready-mono-3"
  env_list=$(grubenv_list)
  rs=$(rauc status --output-format=json 2>&1)
  ver=$(dpkg-query -W -f='${Version}' "$pkg" 2>/dev/null)
  tries=$(wc -l <"$R/tries-B.txt" 2>/dev/null || echo 0)
  { cat /proc/cmdline; echo "$env_list"; echo "$rs"; cat "$R/tries-B.txt"; cat /var/lib/lippmann/slot-failures.log; slots_block; } >"$R/rollback.log" 2>&1
  why=""
  [ "$b" = A ] || why+="the board booted '$b', not A; "
  [ "$tries" = 3 ] || why+="slot B was booted $tries times, not 3; "
  running || why+="$unit is $(prop ActiveState)/$(prop SubState); "
  [ "$ver" = "$(cat "$R/version-A")" ] || why+="A runs lippmannd $ver, not $(cat "$R/version-A") as before; "
  printf '%s' "$rs" | grep -q '"bootname":"B"[^}]*"boot_status":"bad"' || why+="rauc does not say slot B is bad; "
  [ "$(other_key slot)" = B ] && [ "$(other_key boot_status)" = bad ] && [ "$(other_key bootable)" = false ] ||
    why+="status.slots.other is '$(other_key slot)' '$(other_key boot_status)' bootable '$(other_key bootable)', not B bad false; "
  last=$(slot_key last_failure)
  case "$last" in *"slot B"*"try 3 of 3"*"lippmann.service failed"*) ;; *) why+="status.slots.last_failure is '$last'; " ;; esac
  why+=$(registration_kept)
  if [ -z "$why" ]; then
    status rollback "PASS (3 boots of B, then A: lippmannd $ver READY, B bad; status.slots.last_failure: '$(printf '%s' "$last" | cut -c1-160)'; the registration kept)"
  else
    status rollback "FAIL (${why%; })"
  fi
  journalctl -b --no-pager >"$R/journal-3.log" 2>&1
  # --- killed, its first half: the good bundle's install, qemu killed while
  # rauc writes slot B (the host kills it when kill-qemu appears) ------------
  # The kill comes once rauc has written 256 MiB into B's partition (of its
  # 1.7 GB): the slot half written, whatever rauc prints.
  pb=$(basename "$(readlink -f /dev/disk/by-partlabel/lippmann-root-b)")
  w0=$(awk '{print $7}' "/sys/class/block/$pb/stat")
  rauc install "$R/update.raucb" >"$R/killed-install.log" 2>&1 &
  until=$(( $(date +%s) + 120 ))
  mib=0
  while [ "$(date +%s)" -lt "$until" ]; do
    mib=$(( ($(awk '{print $7}' "/sys/class/block/$pb/stat") - w0) / 2048 ))
    [ "$mib" -ge 256 ] && break
    kill -0 $! 2>/dev/null || break
    sleep 0.2
  done
  { echo "at the kill: $mib MiB written into $pb, rauc install $(kill -0 $! 2>/dev/null && echo running || echo ended), $(grubenv_list | paste -sd' ')"
    tail -3 "$R/killed-install.log"; } >"$R/killed-at.txt" 2>&1
  sync
  echo "image-guest: phase 3: asking the host to kill qemu during the install"
  : >"$R/kill-qemu"
  sleep 300
  exit 0
fi

if [ "$phase" = 4 ]; then
  # --- killed: after qemu was killed in the middle of the install, A boots
  # as before (B was marked bad when the install began); then the good
  # bundle's install, whole (phase 5 boots it) --------------------------------
  wait_running
  wait_marked
  env_list=$(grubenv_list)
  ver=$(dpkg-query -W -f='${Version}' "$pkg" 2>/dev/null)
  { cat "$R/killed-at.txt"; cat /proc/cmdline; echo "$env_list"; rauc status --detailed 2>&1; slots_block; } >"$R/killed.log" 2>&1
  why=""
  [ -f "$R/killed-at.txt" ] || why+="phase 3 never reached the install; "
  grep -q 'rauc install running' "$R/killed-at.txt" 2>/dev/null || why+="the install was not running at the kill ($(head -1 "$R/killed-at.txt" 2>/dev/null)); "
  [ "$(booted_slot)" = A ] || why+="the board booted '$(booted_slot)', not A; "
  running || why+="$unit is $(prop ActiveState)/$(prop SubState); "
  [ "$(systemctl show -P ActiveState lippmann-mark-good.service)" = active ] || why+="A was not marked good; "
  [ "$ver" = "$(cat "$R/version-A")" ] || why+="A runs lippmannd $ver, not $(cat "$R/version-A") as before; "
  [ "$(other_key bootable)" = false ] || why+="status.slots says the half-written B is bootable; "
  why+=$(registration_kept)
  if [ -z "$why" ]; then
    status killed "PASS (qemu killed during rauc install ($(head -1 "$R/killed-at.txt" | cut -c1-100)); A booted as before: lippmannd $ver READY, marked good, B not bootable; the registration kept)"
  else
    status killed "FAIL (${why%; })"
  fi
  install_piece reinstall "$R/update.raucb" B
  end_phase 4
fi

if [ "$phase" = 5 ]; then
  # --- phase 5 (an image with slots, after the install): GRUB boots slot B,
  # the bundle's daemon reaches READY, the slot is marked good, the state
  # partition kept the registration, then the purge on B --------------------------
  wait_running
  mg=lippmann-mark-good.service
  wait_marked
  env_list=$(grubenv_list)
  rs=$(rauc status --output-format=json 2>&1)
  ver=$(dpkg-query -W -f='${Version}' "$pkg" 2>/dev/null)
  { cat /proc/cmdline; echo "$env_list"; echo "$rs"; echo "lippmannd $ver"; systemctl status --no-pager "$unit" $mg; } >"$R/updated.log" 2>&1
  why=""
  grep -q 'rauc.slot=B' /proc/cmdline || why+="GRUB did not boot slot B ($(tr ' ' '\n' </proc/cmdline | grep rauc.slot)); "
  printf '%s' "$rs" | grep -q '"booted":"B"' || why+="rauc does not say booted B; "
  running || why+="$unit is $(prop ActiveState)/$(prop SubState); "
  [ "$(systemctl show -P ActiveState $mg)" = active ] || why+="$mg is $(systemctl show -P ActiveState $mg); "
  printf '%s\n' "$env_list" | grep -qx 'B_TRY=0' || why+="grubenv B_TRY is not 0 after mark-good; "
  case "$ver" in *+vmtest1) ;; *) why+="slot B runs lippmannd $ver, not the bundle's +vmtest1; " ;; esac
  why+=$(registration_kept)
  slots_block >>"$R/updated.log"
  [ "$(slot_key booted)" = B ] && [ "$(slot_key version)" = "$ver" ] ||
    why+="status.slots says booted '$(slot_key booted)' version '$(slot_key version)', not B $ver; "
  if [ -z "$why" ]; then
    status updated "PASS (booted slot B, lippmannd $ver READY, marked good: $(printf '%s\n' "$env_list" | paste -sd' '); the registration kept)"
    figure kernel_start_to_ready_slot_b "$(awk "BEGIN{printf \"%.2f\", $(prop ActiveEnterTimestampMonotonic)/1e6}")" "s (guest CLOCK_MONOTONIC, the first boot of slot B)"
  else
    status updated "FAIL (${why%; })"
  fi
  mount -o remount,rw / 2>>"$R/purge.log"
  purge_piece
  end_phase 5
fi

# --- phase 2 ------------------------------------------------------------------
wait_running
ctl_status >"$R/persist.json"
want=$(cat "$R/registration.sha" 2>/dev/null)
have=$(sha256sum /var/lib/lippmann/display_registration.toml 2>/dev/null | cut -d' ' -f1)
src=$(ctl_status | sed -n '/^  "registration": {/,/^  }/s/^    "source": "\(.*\)",\{0,1\}$/\1/p')
rot=$(ctl_status | sed -n '/^  "registration": {/,/^  }/s/^    "rotation_deg": \([^,]*\),\{0,1\}$/\1/p')
if [ -z "$want" ]; then
  status persist "FAIL (no registration was saved before the reboot: see registration-save.log)"
elif [ "$have" != "$want" ]; then
  status persist "FAIL (display_registration.toml after the reboot: sha ${have:-missing}, before ${want})"
elif [ "$src" != /var/lib/lippmann/display_registration.toml ] || [ "$rot" != 0.25 ]; then
  status persist "FAIL (the file survived but the daemon runs with registration source '$src', rotation '$rot')"
else
  status persist "PASS (display_registration.toml survived the reboot; the daemon loaded rotation $rot deg from it)"
fi

# --- cpu: render.backend = "cpu" and a daemon-reload: lippmann-generator's
# drop-in sets MemoryDenyWriteExecute=yes and the daemon draws under it; taken
# away again, the setting goes -------------------------------------------------
mount -o remount,rw / 2>"$R/cpu.log"
printf '[render]\nbackend = "cpu"\n' >/etc/lippmann/lippmann.toml.d/90-vmtest-cpu.toml
systemctl daemon-reload
systemctl restart "$unit" >>"$R/cpu.log" 2>&1
mdwe=$(prop MemoryDenyWriteExecute)
cpu_backend=$(ctl_status | awk '/^  "render": \{/{on=1} on&&/"backend"/{print; exit}' | sed -n 's/.*"backend": "\([a-z]*\)".*/\1/p')
cpu_running=no; running && cpu_running=yes
{ echo "with the drop-in: MemoryDenyWriteExecute=$mdwe backend=$cpu_backend running=$cpu_running"
  ls -l /run/systemd/generator/lippmann.service.d/ 2>&1; journalctl -b -u "$unit" --no-pager | tail -8; } >>"$R/cpu.log" 2>&1
rm -f /etc/lippmann/lippmann.toml.d/90-vmtest-cpu.toml
systemctl daemon-reload
systemctl restart "$unit" >>"$R/cpu.log" 2>&1
mdwe_after=$(prop MemoryDenyWriteExecute)
echo "without it: MemoryDenyWriteExecute=$mdwe_after" >>"$R/cpu.log"
if [ "$mdwe" = yes ] && [ "$cpu_backend" = cpu ] && [ "$cpu_running" = yes ] && [ "$mdwe_after" = no ] && running; then
  status cpu "PASS (render.backend = cpu: MemoryDenyWriteExecute=yes from the generator, READY, drawing on the CPU; without it: no)"
else
  status cpu "FAIL (MemoryDenyWriteExecute=$mdwe, backend '$cpu_backend', running $cpu_running; after: $mdwe_after; see cpu.log)"
fi

# --- upgrade: a newer .deb installed with apt restarts the daemon ------------
old=$(prop MainPID)
old_ver=$(dpkg-query -W -f='${Version}' "$pkg")
mount -o remount,rw / 2>"$R/upgrade.log"
t0=$(now)
apt-get install -y --no-install-recommends "$R"/debs-new/*.deb >>"$R/upgrade.log" 2>&1
rc=$?
new_ver=$(dpkg-query -W -f='${Version}' "$pkg")
new=""
new=$(wait_new_ready "$old" 90)
dt=$(since "$t0")
if [ -n "$new" ]; then exe=$(readlink "/proc/$new/exe"); else exe=$(readlink "/proc/$old/exe"); fi
{ echo "old pid $old ($old_ver), new pid ${new:-none} ($new_ver), exe $exe"; journalctl -b -u "$unit" --no-pager | tail -15; } >>"$R/upgrade.log"
if [ "$rc" -ne 0 ]; then
  status upgrade "FAIL (apt-get install of the newer .deb exited $rc)"
elif [ "$new_ver" = "$old_ver" ]; then
  status upgrade "FAIL (the version stayed $old_ver)"
elif [ -z "$new" ]; then
  status upgrade "FAIL ($old_ver -> $new_ver installed, but the daemon was not restarted: pid $old still runs $exe)"
elif [[ "$exe" == *"(deleted)"* ]]; then
  status upgrade "FAIL (restarted, but pid $new runs a deleted binary: $exe)"
else
  status upgrade "PASS ($old_ver -> $new_ver, pid $old -> $new, exe $exe)"
  figure upgrade_install_to_ready "$dt" "s (apt-get install of the newer .deb to the new daemon READY)"
fi

# --- downgrade: the development path's rollback, the older .debs installed
# over the upgrade with apt (an image without slots has no other) ---------
old=$(prop MainPID)
up_ver=$(dpkg-query -W -f='${Version}' "$pkg")
t0=$(now)
apt-get install -y --allow-downgrades --no-install-recommends "$R"/debs/*.deb >"$R/downgrade.log" 2>&1
rc=$?
down_ver=$(dpkg-query -W -f='${Version}' "$pkg")
new=$(wait_new_ready "$old" 90)
dt=$(since "$t0")
{ echo "pid $old ($up_ver) -> ${new:-none} ($down_ver)"; journalctl -b -u "$unit" --no-pager | tail -8; } >>"$R/downgrade.log"
if [ "$rc" -ne 0 ]; then
  status downgrade "FAIL (apt-get install --allow-downgrades of the older .debs exited $rc)"
elif [ "$down_ver" != "$old_ver" ]; then
  status downgrade "FAIL ($pkg is $down_ver after the downgrade, not $old_ver)"
elif [ -z "$new" ]; then
  status downgrade "FAIL ($up_ver -> $down_ver installed, but no new daemon READY within 90 s)"
else
  status downgrade "PASS ($up_ver -> $down_ver with apt, pid $old -> $new READY in $dt s)"
  figure downgrade_install_to_ready "$dt" "s (apt-get install --allow-downgrades of the older .deb to the daemon READY)"
fi

# --- install, refused (an image with slots): the functions above.
if [ -f /etc/rauc/system.conf ] && [ -f "$R/update.raucb" ]; then
  [ -f "$R/other-key.raucb" ] && refused_piece
  # With the faults: the broken bundle first (phase 3 then tries it and
  # falls back to A); else the good one (phase 5 is B's first boot).
  if [ -f "$R/bad.raucb" ]; then
    dpkg-query -W -f='${Version}' "$pkg" >"$R/version-A"
    install_piece install "$R/bad.raucb" B
  else
    install_piece install "$R/update.raucb" B
  fi
else
  purge_piece
fi
end_phase 2
