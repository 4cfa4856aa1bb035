#!/usr/bin/env python3
"""docs/architecture.md kept true (ctest docs_architecture, label unit).

Checks, and prints every difference it finds:
  1. the library graph: the block under "## Which library depends on which"
     against the project's CMake targets and their direct project
     dependencies, as CMake itself has them (LIBRARY_GRAPH: the file the
     configure step writes, cmake/library-graph.cmake);
  2. the tables are complete: every folder with a CMakeLists.txt of a project
     library or program is in the folders' table, every header of
     service/daemon/ is in the daemon parts' table;
  3. file headers that name other files: every file name in the leading
     comment of a source file (foo.h, docs/bar.md, drivers/x.cpp) names a
     file that exists (beside it, from the root, or in docs/).

Usage: check-architecture.py ROOT LIBRARY_GRAPH
"""

import pathlib
import re
import sys


def doc_graph(text):
    """{target: set of project dependencies} from the architecture page's block."""
    m = re.search(r"## Which library depends on which\n.*?```\n(.*?)```", text, re.S)
    if not m:
        return None
    graph, current = {}, None
    for line in m.group(1).splitlines():
        if not line.strip():
            continue
        if not line[0].isspace():
            name, _, rest = line.partition("->")
            current = name.split()[0]
            graph[current] = set()
        else:
            rest = line
        rest = re.sub(r"\([^)]*\)", "", rest)  # outside libraries, notes
        graph[current] |= set(re.findall(r"\blippmann[\w-]*", rest))
    return graph


def cmake_graph(path):
    graph = {}
    for line in pathlib.Path(path).read_text().splitlines():
        name, _, deps = line.partition(":")
        graph[name.strip()] = {d for d in deps.split() if d}
    return graph


def check_graph(text, graph_file, problems):
    doc = doc_graph(text)
    if doc is None:
        problems.append("architecture.md: no ``` block under '## Which library depends on which'")
        return
    real = cmake_graph(graph_file)
    for t in sorted(set(doc) | set(real)):
        if t not in real:
            problems.append(f"library graph: {t} is in the docs but is no CMake target of the project")
        elif t not in doc:
            problems.append(f"library graph: {t} ({', '.join(sorted(real[t])) or 'no project dependency'}) "
                            "is missing from the docs")
        elif doc[t] != real[t]:
            extra, missing = sorted(doc[t] - real[t]), sorted(real[t] - doc[t])
            problems.append(f"library graph: {t}: the docs say {', '.join(sorted(doc[t])) or 'none'}; CMake links "
                            f"{', '.join(sorted(real[t])) or 'none'}"
                            + (f" (not linked: {', '.join(extra)})" if extra else "")
                            + (f" (not in the docs: {', '.join(missing)})" if missing else ""))


def check_tables(root, text, problems):
    folders = re.search(r"## The folders\n(.*?)\n## ", text, re.S)
    parts = re.search(r"## The daemon's parts\n(.*?)\n## ", text, re.S)
    if not folders or not parts:
        problems.append("architecture.md: the sections '## The folders' and '## The daemon's parts' are needed")
        return
    for cm in sorted(root.glob("*/**/CMakeLists.txt")):
        rel = cm.parent.relative_to(root).as_posix()
        if rel.startswith(("tests", "build", "cmake", "packaging", "debian")):
            continue
        if not re.search(r"add_(library|executable)\(", cm.read_text()):
            continue
        if f"`{rel}/`" not in folders.group(1):
            problems.append(f"folders table: `{rel}/` (it builds a library or program) is missing")
    for h in sorted((root / "service" / "daemon").glob("*.h")):
        if h.name not in parts.group(1):
            problems.append(f"daemon parts table: {h.name} is missing")


NAME = re.compile(r"(?<![\w/.-])((?:[\w-]+/)*[\w-]+\.(?:h|cpp|md|sh|py|service))\b")


def leading_comment(path):
    lines = []
    for line in path.read_text(errors="replace").splitlines():
        s = line.strip()
        if s.startswith("#pragma") or not s:
            if lines:
                break
            continue
        if not s.startswith("//"):
            break
        lines.append(s[2:])
    return "\n".join(lines)


def check_headers(root, problems):
    sources = [p for d in ("common", "render", "vision", "synth", "calibration", "formats", "drivers", "service")
               for p in (root / d).rglob("*") if p.suffix in (".h", ".cpp")]
    for src in sorted(sources):
        for name in sorted(set(NAME.findall(leading_comment(src)))):
            candidates = [src.parent / name, root / name, root / "docs" / name]
            if "/" not in name:  # a bare name: beside it, or anywhere in the tree
                if any(root.glob(f"**/{name}")):
                    continue
            if not any(c.exists() for c in candidates):
                problems.append(f"{src.relative_to(root)}: its header names {name}, which does not exist")


def main():
    root, graph_file = pathlib.Path(sys.argv[1]), sys.argv[2]
    text = (root / "docs" / "architecture.md").read_text()
    problems = []
    check_graph(text, graph_file, problems)
    check_tables(root, text, problems)
    check_headers(root, problems)
    for p in problems:
        print(f"check-architecture: {p}")
    if problems:
        print(f"check-architecture: {len(problems)} difference(s) between docs/architecture.md (or a file header) "
              "and the tree")
        return 1
    print("check-architecture: docs/architecture.md agrees with CMake's targets and the tree")
    return 0


if __name__ == "__main__":
    sys.exit(main())
