#!/usr/bin/env python3
"""Runs the rooms evaluation (issue 10: the tracker in front of photographed
walls, with hand-free frames first and runs without a hand) and writes
docs/bench/rooms.md: the figures per set, per wall, and the walls' skin.

Usage: python3 scripts/bench-rooms.py [BUILD_DIR] [--from-json FILE] [-- rooms_eval options...]
(default build dir: build). With `-- --camera NAME` (a webcam model, synth/webcam.h)
the page is docs/bench/rooms-NAME.md; --from-json writes the page from a run's JSON
(rooms_eval --json) instead of running it. One core (taskset -c 1) like the other benchmarks;
the figures do not depend on the machine, only the track_us column does.
About five minutes: rendering the 3120 stereo pairs dominates.
The photos are opencv-doc's (scripts/install-deps.sh installs it)."""
import json, os, subprocess, sys, tempfile

here = os.path.dirname(os.path.abspath(__file__))
root = os.path.dirname(here)
args = sys.argv[1:]
extra = []
if "--" in args:
    extra = args[args.index("--") + 1:]
    args = args[:args.index("--")]
from_json = None
if "--from-json" in args:
    i = args.index("--from-json")
    from_json = args[i + 1]
    del args[i:i + 2]
build = args[0] if args else os.path.join(root, "build")
exe = os.path.join(build, "tests", "bench", "rooms_eval")
camera = extra[extra.index("--camera") + 1] if "--camera" in extra else "clean"

if from_json:
    data = json.load(open(from_json))
else:
    with tempfile.NamedTemporaryFile(suffix=".json") as tmp:
        cmd = [exe, "--json", tmp.name] + extra
        try:
            subprocess.run(["taskset", "-c", "1"] + cmd, check=True, stdout=subprocess.DEVNULL)
        except FileNotFoundError:  # no taskset: the whole machine
            subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        data = json.load(open(tmp.name))


def pct(v):
    return "-" if v is None else f"{100 * v:.1f} %"


def mm(v):
    return "-" if v is None else f"{v:.1f}"


def rows(items, first):
    out = [f"| {first} | runs | hand frames | detection | 3D median mm | 3D p90 mm | within 10 mm | "
           "no-hand frames | tip with no hand | tips beyond 650 mm | track us (median) |",
           "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for s in items:
        out.append(f"| {s['name']} | {s['runs']} | {s['visible_frames']} | {pct(s['detection_rate'])} | "
                   f"{mm(s['error_median_mm'])} | {mm(s['error_p90_mm'])} | {pct(s['within_10mm_rate'])} | "
                   f"{s['no_hand_frames']} | {pct(s['no_hand_tip_rate'])} | {s['tips_beyond_650mm']} | "
                   f"{mm(s['track_us_median'])} |")
    return out


plan = data["plan"]
camera = plan.get("camera", camera)
desc = data["set_descriptions"]
walls = ["| wall | kind | what | skin in the photo | skin on the wall as the left camera sees it |",
         "| --- | --- | --- | --- | --- |"]
for w in data["walls"]:
    walls.append(f"| {w['name']} | {w['kind'].replace('_', ' ')} | {w['what']} | {pct(w['skin_fraction_photo'])} | "
                 f"{pct(w['skin_fraction_seen'])} |")
statuses = ["| set | status counts |", "| --- | --- |"]
for s in data["sets"]:
    statuses.append(f"| {s['name']} | " + ", ".join(f"{k} {v}" for k, v in sorted(s["statuses"].items())) + " |")
example = next(r["command"] for r in data["runs"] if r["set"] == "photos")

text = "\n".join([
    "<!-- written by scripts/bench-rooms.py from tests/bench/rooms_eval; docs/vision.md, \"Rooms\" -->",
    f"Tracking in real rooms (issue 10): the tracker as the daemon runs it (rig {os.path.relpath(plan['rig'], root)},",
    f"one tracker per run, frames in order) over runs of {plan['frames']} frames, the first {plan['hand_free']}",
    f"without a hand, the hand of the {plan['hand_set']} set after them; runs without a hand have",
    f"{plan['no_hand_frames']} frames. Camera noise sigma {plan['noise_sigma']:g}; seed {plan['seed']}",
    f"(held-back photos: {plan['held_back_seed']}). {plan['seconds']:.0f} s for the whole set.",
    *([] if camera == "clean" else [
        "", f"**The cameras are the `{camera}` model** (synth/webcam.h; docs/vision.md, \"Webcams\"): "
        f"`rooms_eval --camera {camera}`."]),
    "",
    "Detection and the 3D errors are over the hand frames whose tip is inside both images (all of them",
    "here); \"within 10 mm\" is of those frames; \"tip with no hand\" is the fraction of frames without a",
    "hand (the hand-free frames of the runs with a hand, and the runs without one) on which a tip was",
    "reported (status ok). \"Tips beyond 650 mm\": reported tips deeper than any reach, i.e. on the wall.",
    "",
    "Sets:", "",
    *[f"- **{k}**: {v}" for k, v in desc.items()],
    "- **all photos, hand / no hand**: the photographed walls together, seen and held back",
    "",
    *rows(data["sets"], "set"), "",
    "Per wall (its runs with a hand and without; not the person runs):", "",
    *rows(data["walls"], "wall"), "",
    "The walls (skin: the share of pixels the default chroma box calls skin, before the median filter):", "",
    *walls, "",
    "Statuses over every frame of each set:", "",
    *statuses, "",
    "Every run can be written to files with `lippmann synth`; for instance the first one:", "",
    f"    {example} --rig rigs/default.toml --out DIR",
    "",
])
page = "rooms.md" if camera == "clean" else f"rooms-{camera}.md"
with open(os.path.join(root, "docs", "bench", page), "w") as f:
    f.write(text)
print(text)
