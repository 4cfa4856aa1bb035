#!/usr/bin/env python3
"""The soak (issue 15): lippmannd on simulated cameras for a given time while
faults are injected at random, with its frame rate, memory, descriptors and
watchdog margin sampled every second.

Usage (as root, for the tmpfs that makes the disk fill up):
  /usr/bin/python3 scripts/soak.py --minutes 30 [--build build] [--seed 1]
      [--report docs/bench/soak.md] [--samples soak.csv]
  /usr/bin/python3 scripts/soak.py --reanalyse soak.csv   # the tables again, from the samples

Each fault is judged twice: against the whole run's quiet median, and each
episode against the quiet samples within 10 s before and after it (the
second holds when other work on a shared machine moves the rate over the
half hour).

Faults, one at a time with quiet gaps between them (so each is measured
against the unloaded rate of the same run):
  camera     the cameras fail (control test-camera-loss) and are reopened by the retry
  sighup     a storm of 400 SIGHUPs in 2 s
  clients    a storm of 32 clients asking status as fast as they can, 4 s
  slowloris  8 clients trickling a byte every 150 ms and 100 half-open connections, 5 s
  scene      next-scene, three times
  calibrate  recalibrate (the simulated user touches the markers)
  disk       the output directory (a 4 MiB tmpfs) filled up for 6 s, then freed
  reload     two clients asking `reload` in a loop for 5 s, retries ignored (issue 26)
  nextscene  a client asking `next-scene` in a loop for 5 s, retries ignored
  screenshot four clients asking `screenshot` in a loop for 5 s, on the soak's
             2560 x 1600 panel (past the 1 Mpx at which encoding leaves the loop)
  holder     another process opening connections as fast as it can for 5 s and
             holding every one it gets, while the sampler's status goes on (through
             admin.sock, as root's `lippmann ctl` does) and the fault counts root's
             status through each socket
The daemon gets WATCHDOG_USEC=5 s and a notify socket of ours: the longest gap
between two WATCHDOG=1 is the margin left before systemd would have killed it.
"""

import argparse
import json
import os
import random
import re
import shutil
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import threading
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# Every fault (the f_NAME methods of Soak), in the order the report lists them.
FAULTS = ["camera", "sighup", "clients", "slowloris", "scene", "calibrate", "reload", "nextscene", "screenshot",
          "holder", "disk"]


def request(sock_path, text, timeout=2.0):
    s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    s.settimeout(timeout)
    try:
        s.connect(sock_path)
        s.sendall((text + "\n").encode())
        data = b""
        while b"\n" not in data:
            chunk = s.recv(65536)
            if not chunk:
                break
            data += chunk
        line = data.split(b"\n", 1)[0]
        return json.loads(line) if line else None
    except (OSError, ValueError):
        return None
    finally:
        s.close()


class Watchdog:
    """Our NOTIFY_SOCKET: records when each WATCHDOG=1 arrives."""

    def __init__(self, path):
        self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
        self.sock.bind(path)
        self.sock.settimeout(0.5)
        self.kicks = []
        self.ready = False
        self.stop = False
        self.thread = threading.Thread(target=self.run, daemon=True)
        self.thread.start()

    def run(self):
        while not self.stop:
            try:
                msg = self.sock.recv(4096).decode(errors="replace")
            except socket.timeout:
                continue
            now = time.monotonic()
            if "WATCHDOG=1" in msg:
                self.kicks.append(now)
            if "READY=1" in msg:
                self.ready = True


def proc_sample(pid):
    rss = 0
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                rss = int(line.split()[1])
    fds = len(os.listdir(f"/proc/{pid}/fd"))
    return rss, fds


def episode_ratios(samples, span_s=10.0):
    """Each fault's episodes (runs of samples under one fault) against the
    quiet samples within span_s before and after it: the machine's load moves
    over half an hour (other work on a shared machine), a fault is judged
    against its own surroundings. {fault: [episode median fps / quiet median]}."""
    out = {}
    i, n = 0, len(samples)
    while i < n:
        fault = samples[i][5]
        j = i
        while j < n and samples[j][5] == fault:
            j += 1
        if fault != "quiet":
            t0, t1 = samples[i][0], samples[j - 1][0]
            during = [s[1] for s in samples[i:j] if s[1] is not None]
            around = [s[1] for s in samples if s[5] == "quiet" and s[1] is not None and
                      (t0 - span_s <= s[0] < t0 or t1 < s[0] <= t1 + span_s)]
            if during and around and statistics.median(around) > 0:
                out.setdefault(fault, []).append(statistics.median(during) / statistics.median(around))
        i = j
    return out


def read_samples(path):
    """The samples of an earlier run (--samples CSV), for --reanalyse."""
    rows = []
    with open(path) as f:
        next(f)
        for line in f:
            t, fps, frames, rss, fds, fault = line.rstrip("\n").split(",")
            rows.append((float(t), float(fps) if fps else None, int(frames) if frames else None, int(rss), int(fds),
                         fault))
    return rows


def sample_lines(samples):
    """The frame-rate table and the memory and descriptor lines of a run's samples."""
    by_fault = {}
    for t, fps, frames, rss, fds, fault in samples:
        if fps is not None:
            by_fault.setdefault(fault, []).append(fps)
    quiet = statistics.median(by_fault.get("quiet", [0])) or 1e-9
    rss = [s[3] for s in samples]
    fds = [s[4] for s in samples]
    n = len(samples)
    first, last = samples[: max(1, n // 10)], samples[-max(1, n // 10):]
    local = episode_ratios(samples)
    lines = [
        "| window | samples | median fps | ratio to quiet | min fps | episodes | "
        "ratio to the quiet around it: median (lowest) |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for k in ["quiet"] + FAULTS:
        v = by_fault.get(k)
        if not v:
            continue
        e = local.get(k, [])
        around = f"{statistics.median(e):.2f} ({min(e):.2f})" if e else "-"
        lines.append(f"| {k} | {len(v)} | {statistics.median(v):.1f} | {statistics.median(v) / quiet:.2f} | "
                     f"{min(v):.1f} | {len(e) if k != 'quiet' else '-'} | {around if k != 'quiet' else '-'} |")
    tenths = [statistics.median([s[3] for s in samples[k * n // 10:(k + 1) * n // 10]]) / 1024
              for k in range(10)] if n >= 10 else []
    return lines + [
        "",
        f"- RSS: first tenth median {statistics.median([s[3] for s in first]) / 1024:.1f} MiB, last tenth "
        f"{statistics.median([s[3] for s in last]) / 1024:.1f} MiB, max {max(rss) / 1024:.1f} MiB; "
        f"median of each tenth: {', '.join(f'{x:.0f}' for x in tenths)} MiB",
        f"- descriptors: first tenth median {statistics.median([s[4] for s in first]):.0f}, last tenth "
        f"{statistics.median([s[4] for s in last]):.0f}, max {max(fds)}",
    ]


class Soak:
    def __init__(self, args):
        self.args = args
        self.rng = random.Random(args.seed)
        self.dir = tempfile.mkdtemp(prefix="lippmann_soak_")
        self.out = os.path.join(self.dir, "out")
        os.makedirs(self.out)
        self.tmpfs = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=4m", "tmpfs", self.out],
                                    capture_output=True).returncode == 0
        if not self.tmpfs:
            print("soak: cannot mount a tmpfs (not root?): the disk-full fault is left out", file=sys.stderr)
        self.sock = os.path.join(self.dir, "run", "control.sock")
        self.admin = os.path.join(self.dir, "run", "admin.sock")  # root's own socket (issue 26)
        scenes = os.path.join(self.dir, "scenes")
        shutil.copytree(os.path.join(ROOT, "scenes"), scenes)
        os.makedirs(os.path.join(scenes, "zz_broken"))
        with open(os.path.join(scenes, "zz_broken", "scene.toml"), "w") as f:
            f.write('[[layer]]\nname = "ghost"\nimage = "missing.png"\ndepth_mm = 5\nsize_mm = [10]\n')
        self.config = os.path.join(self.dir, "lippmann.toml")
        with open(self.config, "w") as f:
            f.write(f'[control]\ndir = "{self.dir}/run"\n[test]\nhooks = true\n'
                    f'[state]\ndir = "{self.dir}/state"\n[scenes]\ndir = "{scenes}"\n'
                    f'[output]\ndir = "{self.out}"\nevery = 15\n'
                    # A large panel for the screenshot storm (issue 26: the
                    # encode of a large frame held the loop); the lens grid
                    # scaled with it so the scenes fill it.
                    f'[display]\npanel_px = [2560, 1600]\nlens_count = [375, 250]\n')
        self.samples = []   # (t, fps_window, frames, rss_kb, fds, fault)
        self.events = []    # (t0, t1, fault, note)
        self.fault = "quiet"
        self.errors = []

    def start(self):
        self.wd = Watchdog(os.path.join(self.dir, "notify.sock"))
        env = dict(os.environ, NOTIFY_SOCKET=os.path.join(self.dir, "notify.sock"), WATCHDOG_USEC="5000000")
        env.pop("WATCHDOG_PID", None)
        self.log = open(os.path.join(self.dir, "stderr.log"), "w")
        self.proc = subprocess.Popen([os.path.join(self.args.build, "bin", "lippmannd"), "--config", self.config,
                                      "--simulate"], stdout=subprocess.DEVNULL, stderr=self.log, env=env)
        t_end = time.monotonic() + 60
        while time.monotonic() < t_end and not self.wd.ready:
            time.sleep(0.1)
        if not self.wd.ready:
            raise SystemExit("soak: lippmannd did not become ready")

    # ------------------------------------------------------------ faults
    def f_camera(self):
        r = request(self.sock, "test-camera-loss")
        time.sleep(8)  # the retry reopens them (retry_initial_s 1 s by default)
        return json.dumps(r)[:80] if r else "no reply"

    def f_sighup(self):
        for _ in range(400):
            self.proc.send_signal(signal.SIGHUP)
            time.sleep(0.005)
        time.sleep(1.5)
        return "400 SIGHUPs"

    def f_clients(self):
        stop = time.monotonic() + 4
        counts = []

        def storm():
            n = 0
            while time.monotonic() < stop:
                if request(self.sock, "status", 1.0) is not None:
                    n += 1
            counts.append(n)
        threads = [threading.Thread(target=storm) for _ in range(32)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        return f"{sum(counts)} status replies to 32 clients"

    def f_slowloris(self):
        stop = time.monotonic() + 5
        idle = []
        for _ in range(100):
            s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
            s.setblocking(False)
            try:
                s.connect(self.sock)
            except OSError:
                pass
            idle.append(s)

        def trickle():
            s = None
            while time.monotonic() < stop:
                try:
                    if s is None:
                        s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
                        s.setblocking(False)
                        s.connect(self.sock)
                    s.send(b"s")
                except OSError:
                    if s:
                        s.close()
                    s = None
                time.sleep(0.15)
            if s:
                s.close()
        threads = [threading.Thread(target=trickle) for _ in range(8)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        for s in idle:
            s.close()
        return "8 trickling + 100 half-open"

    def f_scene(self):
        for _ in range(3):
            request(self.sock, "next-scene")
            time.sleep(1.0)
        return "3 next-scene"

    def f_calibrate(self):
        r = request(self.sock, "recalibrate")
        time.sleep(10)
        return json.dumps(r)[:80] if r else "no reply"

    def f_disk(self):
        filler = os.path.join(self.out, "filler")
        with open(filler, "wb") as f:
            try:
                while True:
                    f.write(b"\0" * 65536)
                    f.flush()
            except OSError:
                pass
        time.sleep(6)
        os.unlink(filler)
        time.sleep(1)
        return "tmpfs full for 6 s"

    def loop_requests(self, clients, text, seconds):
        """`clients` threads sending `text` as fast as replies come, retry
        replies ignored (a hostile client); the replies counted by kind."""
        stop = time.monotonic() + seconds
        kinds = {}
        lock = threading.Lock()

        def one():
            while time.monotonic() < stop:
                r = request(self.sock, text, 2.0)
                k = "none" if r is None else ("retry" if r.get("retry_after_ms") else
                                              ("busy" if r.get("busy") else ("ok" if r.get("ok", True) else "error")))
                with lock:
                    kinds[k] = kinds.get(k, 0) + 1
        threads = [threading.Thread(target=one) for _ in range(clients)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        time.sleep(1.0)
        return f"{clients} x {text}: " + ", ".join(f"{k} {v}" for k, v in sorted(kinds.items()))

    def f_reload(self):
        return self.loop_requests(2, "reload", 5)

    def f_nextscene(self):
        return self.loop_requests(1, "next-scene", 5)

    def f_screenshot(self):
        return self.loop_requests(4, "screenshot", 5)

    def f_holder(self):
        # Another process (the daemon shares slots by peer: a process of its
        # own, as a hostile peer would be, not this one, whose sampler must
        # keep getting its status through).
        code = (
            "import socket, sys, time\n"
            "stop = time.monotonic() + float(sys.argv[2]); held = []\n"
            "while time.monotonic() < stop:\n"
            "    s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM); s.setblocking(False)\n"
            "    try:\n"
            "        s.connect(sys.argv[1]); held.append(s)\n"
            "    except OSError:\n"
            "        s.close(); time.sleep(0.01)\n"
            "print(len(held))\n")
        p = subprocess.Popen([sys.executable, "-c", code, self.sock, "5"], stdout=subprocess.PIPE, text=True)
        # Root's status during the flood, through each socket (issue 26: the
        # flood kept control.sock's backlog full; admin.sock is root's own).
        got = {"admin": 0, "control": 0}
        asked = 0
        t0 = time.monotonic()
        while p.poll() is None and time.monotonic() - t0 < 6:
            asked += 1
            for name, path in (("admin", self.admin), ("control", self.sock)):
                r = request(path, "status", 0.5)
                got[name] += 1 if r and "frames" in r else 0
            time.sleep(0.2)
        held = p.communicate()[0].strip() or "?"
        time.sleep(1.0)
        return (f"another process held {held} connections for 5 s; root's status answered "
                f"{got['admin']}/{asked} through admin.sock, {got['control']}/{asked} through control.sock")

    # ------------------------------------------------------------ sampling
    def sampler(self):
        last = None
        while not self.done:
            t = time.monotonic()
            s = None
            # A storm may hold every connection slot ("busy"): try again
            # within the second; a sample missed is a longer next window.
            while time.monotonic() - t < 0.9 and not (s and "frames" in s):
                s = request(self.admin if os.path.exists(self.admin) else self.sock, "status", 0.5)
                if not (s and "frames" in s):
                    time.sleep(0.05)
            try:
                rss, fds = proc_sample(self.proc.pid)
            except OSError:
                self.errors.append(f"{t - self.t0:.0f} s: the daemon is gone")
                return
            frames = s.get("frames") if s else None
            up = s.get("uptime_s") if s else None
            fps = None
            # The rate over the daemon's own clock between two samples at
            # least 0.8 s apart (a retried sample may come soon after the last).
            if frames is not None and last is not None and up - last[0] >= 0.8:
                fps = (frames - last[1]) / (up - last[0])
            if frames is not None and (last is None or up - last[0] >= 0.8):
                last = (up, frames)
            self.samples.append((t - self.t0, fps, frames, rss, fds, self.fault))
            time.sleep(max(0.0, 1.0 - (time.monotonic() - t)))

    def run(self):
        self.start()
        self.t0 = time.monotonic()
        self.done = False
        th = threading.Thread(target=self.sampler, daemon=True)
        th.start()
        faults = [f for f in FAULTS if f != "disk" or self.tmpfs]
        end = self.t0 + self.args.minutes * 60
        time.sleep(10)  # quiet start: the room is learned, the rate settles
        while time.monotonic() < end - 15:
            name = self.rng.choice(faults)
            self.fault = name
            a = time.monotonic()
            note = getattr(self, "f_" + name)()
            self.fault = "quiet"
            self.events.append((a - self.t0, time.monotonic() - self.t0, name, note))
            if self.proc.poll() is not None:
                self.errors.append(f"the daemon exited ({self.proc.returncode}) during {name}")
                break
            time.sleep(self.rng.uniform(4, 8))
        self.done = True
        th.join()
        self.stop()

    def stop(self):
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.exit_code = self.proc.wait(30)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.exit_code = "killed after 30 s"
        else:
            self.exit_code = self.proc.returncode
        self.wd.stop = True
        if self.tmpfs:
            subprocess.run(["umount", self.out])

    # ------------------------------------------------------------ report
    def report(self):
        gaps = [b - a for a, b in zip(self.wd.kicks, self.wd.kicks[1:])]
        log = open(os.path.join(self.dir, "stderr.log"), errors="replace").read()
        asan = len(re.findall(r"ERROR: \w*Sanitizer", log)) + log.count("runtime error:")  # ASan, LSan; UBSan
        lines = [f"Soak: {self.args.minutes} min, seed {self.args.seed}, {len(self.events)} faults, "
                 f"{len(self.samples)} samples, exit {self.exit_code}", ""] + sample_lines(self.samples)
        lines += [
            f"- watchdog (5 s): {len(self.wd.kicks)} kicks, longest gap {max(gaps) if gaps else float('nan'):.2f} s "
            f"(margin {5 - max(gaps) if gaps else float('nan'):.2f} s)",
            f"- sanitizer reports in the log: {asan}; daemon errors: {self.errors or 'none'}",
            f"- faults: " + ", ".join(f"{k} {sum(1 for e in self.events if e[2] == k)}" for k in FAULTS),
        ]
        # What the hostile clients were answered, their last episode each.
        notes = {e[2]: e[3] for e in self.events if e[2] in ("reload", "nextscene", "screenshot", "holder")}
        lines += [f"- {k}: {v}" for k, v in sorted(notes.items())]
        text = "\n".join(lines) + "\n"
        print(text)
        if self.args.samples:
            with open(self.args.samples, "w") as f:
                f.write("t_s,fps,frames,rss_kb,fds,fault\n")
                for s in self.samples:
                    f.write(",".join("" if x is None else (f"{x:.3f}" if isinstance(x, float) else str(x))
                                     for x in s) + "\n")
        if self.args.report:
            with open(self.args.report, "w") as f:
                f.write(text)
        bad = self.errors or asan or self.exit_code != 0
        return 1 if bad else 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--minutes", type=float, default=30)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--report")
    ap.add_argument("--samples")
    ap.add_argument("--reanalyse", metavar="CSV", help="print the tables of an earlier run's --samples file")
    args = ap.parse_args()
    if args.reanalyse:
        print("\n".join(sample_lines(read_samples(args.reanalyse))))
        return
    soak = Soak(args)
    try:
        soak.run()
    finally:
        if soak.tmpfs:
            subprocess.run(["umount", soak.out], capture_output=True)
    sys.exit(soak.report())


if __name__ == "__main__":
    main()
