#!/usr/bin/env python3
"""clang-tidy 14 over the project's sources, in parallel, with a result cache.

Run through scripts/check-tidy.sh (which configures build/ when it has no
compile_commands.json). Fails (exit 1) on any finding, listing each once
(a header's finding comes from every source that includes it), and when
--budget left sources unchecked: a partial run is not a clean one.

A source's result is cached under the key: clang-tidy's version, .clang-tidy,
the compile flags and the preprocessed source (g++ -E: the file and every
header it includes, system headers too), with the repository root taken out,
so that a fresh clone in another folder (CI) re-checks only what changed.
"""
import argparse
import concurrent.futures
import hashlib
import json
import os
import re
import shlex
import subprocess
import sys
import time

ROOT = os.path.realpath(os.path.join(os.path.dirname(__file__), ".."))
MARK = "@LIPPMANN_ROOT@"
DIAG = re.compile(r"^(?P<file>[^\s:][^:]*):(?P<line>\d+):(?P<col>\d+): (?P<kind>warning|error): "
                  r"(?P<msg>.*?)(?: \[(?P<check>[^\]]+)\])?$")
SOURCE_EXT = (".cpp", ".cc", ".cxx")
KEY_VERSION = "1"  # raise when a change here changes what clang-tidy reports
HEADER_EXT = (".h", ".hpp")


def run(cmd, **kw):
    return subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)


def tidy_binary():
    for c in (os.environ.get("CLANG_TIDY"), "clang-tidy-14", "clang-tidy"):
        if not c:
            continue
        try:
            out = run([c, "--version"]).stdout
        except FileNotFoundError:
            continue
        if re.search(r"version 14\.", out):
            return c, out.strip()
    sys.exit("check-tidy: no clang-tidy 14 found (bash scripts/install-deps.sh installs clang-tidy-14)")


def load_db(build):
    with open(os.path.join(build, "compile_commands.json")) as f:
        entries = json.load(f)
    db = {}
    for e in entries:
        path = os.path.realpath(os.path.join(e["directory"], e["file"]))
        if not path.startswith(ROOT + os.sep) or os.path.relpath(path, ROOT).startswith("build"):
            continue
        args = e["arguments"] if "arguments" in e else shlex.split(e["command"])
        db.setdefault(os.path.relpath(path, ROOT), (e["directory"], args, build))
    return db


def changed_files(base):
    def git(*a):
        return run(["git", "-C", ROOT, *a])
    if not base:
        for b in ("main", "origin/main"):
            if git("rev-parse", "--verify", "-q", b).returncode == 0:
                base = b
                break
        else:
            sys.exit("check-tidy: --changed: no branch main or origin/main; name the base")
    mb = git("merge-base", base, "HEAD")
    if mb.returncode != 0:
        sys.exit(f"check-tidy: no merge-base of {base} and HEAD")
    names = set(git("diff", "--name-only", mb.stdout.strip()).stdout.split())
    names |= set(git("ls-files", "--others", "--exclude-standard").stdout.split())
    return sorted(n for n in names if os.path.exists(os.path.join(ROOT, n)))


def sources_for(files, db):
    """The sources to run on for these files: a source itself, a header through
    the sources that include it (by its path from the root, as the code does)."""
    chosen = set()
    headers = []
    for f in files:
        if f.endswith(SOURCE_EXT) and f in db:
            chosen.add(f)
        elif f.endswith(HEADER_EXT):
            headers.append(f)
    if headers:
        for src in db:
            try:
                text = open(os.path.join(ROOT, src), errors="replace").read()
            except OSError:
                continue
            if any(f'#include "{h}"' in text for h in headers):
                chosen.add(src)
        # A header included only by other headers: the sources that include those.
        for h in headers:
            stem = os.path.splitext(h)[0]
            for ext in SOURCE_EXT:
                if stem + ext in db:
                    chosen.add(stem + ext)
    return sorted(chosen)


def cache_key(src, directory, args, common):
    """Hash of what the result depends on, or None when g++ -E fails."""
    pp = []
    skip = False
    for a in args[1:]:
        if skip:
            skip = False
            continue
        if a in ("-o", "-MF", "-MT", "-MQ"):
            skip = True
            continue
        if a in ("-c", "-MD", "-MMD") or a.startswith("-fsanitize"):
            continue
        pp.append(a)
    res = subprocess.run([args[0], *pp, "-E"], cwd=directory, stdout=subprocess.PIPE,
                         stderr=subprocess.DEVNULL)
    if res.returncode != 0:
        return None
    h = hashlib.sha256(common)
    h.update(src.encode() + b"\0")
    h.update(" ".join(pp).replace(ROOT, MARK).encode() + b"\0")
    h.update(res.stdout.replace(ROOT.encode(), MARK.encode()))
    return h.hexdigest()


def check_one(src, entry, tidy, cache_dir, common):
    directory, args, build = entry
    key = cache_key(src, directory, args, common) if cache_dir else None
    path = os.path.join(cache_dir, key[:2], key) if key else None
    if path and os.path.exists(path):
        with open(path) as f:
            return src, f.read().replace(MARK, ROOT), True, 0
    # Compiler warnings are GCC's job (-Werror there); here only the checks.
    res = run([tidy, "-p", build, "--quiet", "--extra-arg=-Wno-everything",
               os.path.join(ROOT, src)], cwd=ROOT)
    out = res.stdout
    ok = res.returncode == 0 or any(DIAG.match(l) for l in out.splitlines())
    if not ok:
        return src, out + res.stderr, False, res.returncode or 1
    if path:
        os.makedirs(os.path.dirname(path), exist_ok=True)
        tmp = f"{path}.{os.getpid()}.tmp"
        with open(tmp, "w") as f:
            f.write(out.replace(ROOT, MARK))
        os.replace(tmp, path)
    return src, out, False, 0


def blocks(text):
    """(first line, whole block) for each diagnostic, notes and code lines with it."""
    cur = None
    for line in text.splitlines():
        m = DIAG.match(line)
        if m:
            if cur:
                yield cur[0], "\n".join(cur[1])
            cur = (m, [line])
        elif cur:
            cur[1].append(line)
    if cur:
        yield cur[0], "\n".join(cur[1])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("files", nargs="*", help="sources or headers (paths from the repository root)")
    ap.add_argument("--changed", nargs="?", const="", metavar="BASE",
                    help="only the files changed against the merge-base with BASE (default main)")
    ap.add_argument("--budget", type=float, default=0, metavar="SECONDS",
                    help="start no source after this long; those left are named, not checked, and the run fails")
    ap.add_argument("--jobs", type=int, default=int(os.environ.get("LIPPMANN_JOBS", os.cpu_count() or 2)))
    ap.add_argument("--no-cache", action="store_true")
    ap.add_argument("--summary", action="store_true", help="also count the findings per folder and check")
    opt = ap.parse_args()

    tidy, version = tidy_binary()
    build = os.path.join(ROOT, "build")
    db = load_db(build)
    # The sources only a build without the optional libraries compiles (the
    # stand-ins, their tests: docs/architecture.md, "Optional features") are
    # checked from build-minimal/ when it is configured (test.sh's step before).
    minimal = os.path.join(ROOT, "build-minimal")
    own = 0
    if os.path.exists(os.path.join(minimal, "compile_commands.json")):
        for src, entry in load_db(minimal).items():
            own += src not in db
            db.setdefault(src, entry)
    if opt.changed is not None:
        names = changed_files(opt.changed)
        todo = sources_for(names, db)
        what = f"{len(todo)} sources for the {len(names)} files changed against the merge-base"
    elif opt.files:
        names = [os.path.relpath(os.path.realpath(f), ROOT) for f in opt.files]
        todo = sources_for(names, db)
        what = f"{len(todo)} sources for {len(names)} files"
    else:
        todo = sorted(db)
        what = f"all {len(todo)} sources in build/compile_commands.json" + (
            f" ({own} of them from build-minimal/'s)" if own else "")
    if not todo:
        print(f"check-tidy: nothing to check ({what})")
        return 0

    cache_dir = None
    if not opt.no_cache:
        cache_dir = os.environ.get("LIPPMANN_TIDY_CACHE") or (
            "/var/cache/lippmann/clang-tidy" if os.access("/var/cache", os.W_OK)
            else os.path.expanduser("~/.cache/lippmann-clang-tidy"))
        os.makedirs(cache_dir, exist_ok=True)
    with open(os.path.join(ROOT, ".clang-tidy"), "rb") as f:
        common = f"{KEY_VERSION}\0{version}\0".encode() + f.read()

    print(f"check-tidy: {what}, {opt.jobs} at a time ({tidy}"
          f"{', cache ' + cache_dir if cache_dir else ''})", flush=True)
    start = time.monotonic()
    results, skipped, failures, hits = {}, [], [], 0
    with concurrent.futures.ThreadPoolExecutor(opt.jobs) as pool:
        pending = set()
        queue = list(todo)
        while queue or pending:
            while queue and len(pending) < opt.jobs:
                if opt.budget and time.monotonic() - start > opt.budget:
                    skipped, queue = queue, []
                    break
                src = queue.pop(0)
                pending.add(pool.submit(check_one, src, db[src], tidy, cache_dir, common))
            if not pending:
                break
            done, pending = concurrent.futures.wait(pending, return_when=concurrent.futures.FIRST_COMPLETED)
            for fut in done:
                src, out, hit, rc = fut.result()
                hits += hit
                if rc:
                    failures.append((src, rc, out))
                else:
                    results[src] = out

    seen = {}
    for src in sorted(results):
        for m, text in blocks(results[src]):
            k = (os.path.realpath(m["file"]), int(m["line"]), int(m["col"]), m["msg"], m["check"])
            # A check may report in a system header when its note is in ours
            # (bugprone-forward-declaration-namespace pairs OpenCV's cv::Stream
            # with our libcamera::Stream forward declaration): not our code.
            if not k[0].startswith(ROOT + os.sep):
                continue
            seen.setdefault(k, (m, text))
    for _, (m, text) in sorted(seen.items()):
        print(text)
    for src, rc, out in failures:
        print(f"check-tidy: clang-tidy failed on {src} (exit {rc}):\n{out}")

    counts = {}
    for (path, _, _, _, check), _ in seen.items():
        check = check or "clang-diagnostic"
        rel = os.path.relpath(path, ROOT)
        folder = "service/daemon" if rel.startswith("service/daemon/") else rel.split("/")[0]
        counts.setdefault(check, {}).setdefault(folder, 0)
        counts[check][folder] += 1
    elapsed = time.monotonic() - start
    checked = len(results) + len(failures)
    print(f"check-tidy: {len(seen)} findings; {checked} of {len(todo)} sources checked "
          f"({hits} from the cache) in {elapsed:.0f} s")
    for check in sorted(counts, key=lambda c: -sum(counts[c].values())):
        line = f"  {sum(counts[check].values()):4d} {check}"
        if opt.summary:
            line += "  (" + ", ".join(f"{f} {n}" for f, n in sorted(counts[check].items())) + ")"
        print(line)
    if skipped:
        # Not everything was checked: a failure, whatever the rest found (the
        # cache keeps what was done, so the next run goes on from there).
        print(f"check-tidy: budget of {opt.budget:g} s spent; failing with {len(skipped)} of {len(todo)} "
              f"sources not checked: " + " ".join(skipped))
    return 1 if seen or failures or skipped else 0


if __name__ == "__main__":
    sys.exit(main())
