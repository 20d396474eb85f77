#!/usr/bin/env python3
"""Fails when a `#include "..."` in app/ ui/ io/ core/ crosses the allowed graph.

    check_include_graph.py SOURCE_DIR     check the tree; exit 1 and list every violation
    check_include_graph.py --self-test    check the checker on small made-up trees

The layers and what each may include (docs/dev/layers.md). A layer may
include its own files and, transitively, everything the layers it names may
include; nothing else (no upward and no sideways include). A source file under
app/ ui/ io/ core/ that no layer claims fails too, so a new folder gets a
place in the graph on purpose.
"""
import os
import re
import sys
import tempfile

# (layer, the files it holds, the layers it may include directly). A file
# belongs to the first layer with a matching prefix, so the more specific
# prefixes come first.
LAYERS = [
    ("core", ["core/"], []),
    ("io/record", ["io/record/"], ["io/engine", "io/session_h5"]),
    ("io/session_h5", ["io/session_h5/"], ["io/formats"]),
    ("io/device", ["io/device/"], ["io/formats"]),
    ("io/engine", ["io/engine/"], ["io/device"]),
    ("io/acquisition", ["io/acquisition/"], ["io/record"]),
    ("io/review", ["io/review/"], ["io/session_h5"]),
    ("io/lsl", ["io/lsl/"], ["io/formats"]),
    ("io/jobs", ["io/jobs/"], ["io/acquisition", "io/review", "io/lsl"]),
    ("io/export", ["io/export/"], ["io/jobs"]),
    # The top-level io files: file formats, input and output files, version.
    # Last of io's prefixes: it claims what the folders above do not.
    ("io/formats", ["io/"], ["core"]),
    ("ui/report", ["ui/report/"], ["io/export"]),
    ("ui", ["ui/"], ["ui/report"]),
    ("app", ["app/"], ["ui"]),
]
TOPS = ("app", "ui", "io", "core")
SOURCE_EXT = (".h", ".hpp", ".cpp", ".cc")
INCLUDE_RE = re.compile(r'^\s*#\s*include\s*"([^"]+)"', re.M)


def layer_of(path, layers):
    for name, prefixes, _ in layers:
        if any(path.startswith(p) for p in prefixes):
            if name == "io/formats" and "/" in path[len("io/"):]:
                return None  # a sub-folder of io/ that no layer claims
            return name
    return None


def closure(layers):
    direct = {name: set(uses) for name, _, uses in layers}
    allowed = {}
    for name in direct:
        seen, todo = set(), list(direct[name])
        while todo:
            n = todo.pop()
            if n not in seen:
                seen.add(n)
                todo.extend(direct.get(n, ()))
        allowed[name] = seen | {name}
    return allowed


def check(root, layers=LAYERS):
    """Returns the violations as "file:line: message" strings."""
    allowed = closure(layers)
    problems = []
    for top in TOPS:
        for d, dirs, files in os.walk(os.path.join(root, top)):
            dirs.sort()
            for f in sorted(files):
                if not f.endswith(SOURCE_EXT):
                    continue
                full = os.path.join(d, f)
                rel = os.path.relpath(full, root).replace(os.sep, "/")
                mine = layer_of(rel, layers)
                if mine is None:
                    problems.append(f"{rel}: in no layer of tests/structure/check_include_graph.py"
                                    " (give its folder a place in LAYERS)")
                    continue
                with open(full, encoding="utf-8", errors="replace") as fh:
                    text = fh.read()
                for m in INCLUDE_RE.finditer(text):
                    inc = m.group(1)
                    line = text.count("\n", 0, m.start()) + 1
                    if inc.split("/")[0] not in TOPS:
                        # Generated headers (metrack_git_describe.h) live in the build
                        # folder; a project header must be named from the top.
                        if os.path.exists(os.path.join(d, inc)):
                            problems.append(f"{rel}:{line}: includes \"{inc}\" relative to its folder;"
                                            " name it from the top (e.g. io/...)")
                        continue
                    theirs = layer_of(inc, layers)
                    if theirs is None:
                        problems.append(f"{rel}:{line}: includes {inc}, which is in no layer")
                    elif theirs not in allowed[mine]:
                        may = ", ".join(sorted(allowed[mine] - {mine})) or "nothing else"
                        problems.append(f"{rel}:{line}: includes {inc}: {mine} may not use {theirs}"
                                        f" ({mine} may use {may})")
    return problems


def self_test():
    """The checker against made-up trees: each bad include is found, the good ones pass."""
    cases = [
        # (files {path: includes}, the violations expected, as (file, included) pairs)
        ({"core/a.h": ["core/b.h"], "core/b.h": [], "io/x.h": ["core/a.h"],
          "io/jobs/j.h": ["io/x.h", "io/acquisition/s.h"], "io/acquisition/s.h": [],
          "io/export/e.cpp": ["io/jobs/j.h"], "ui/w.h": ["io/export/e.h"], "io/export/e.h": [],
          "app/m.cpp": ["ui/w.h", "io/x.h", "core/a.h"]}, []),
        ({"core/a.h": ["io/x.h"], "io/x.h": []}, [("core/a.h", "io/x.h")]),              # upward
        ({"io/x.h": ["ui/w.h"], "ui/w.h": []}, [("io/x.h", "ui/w.h")]),                  # upward
        ({"ui/report/r.h": ["ui/w.h"], "ui/w.h": []}, [("ui/report/r.h", "ui/w.h")]),    # upward in ui
        ({"io/jobs/j.cpp": ["io/export/e.h"], "io/export/e.h": []},
         [("io/jobs/j.cpp", "io/export/e.h")]),                                          # the old gait cycle
        ({"io/acquisition/s.h": ["io/jobs/sim.h"], "io/jobs/sim.h": []},
         [("io/acquisition/s.h", "io/jobs/sim.h")]),                                     # the old simulate cycle
        ({"io/device/d.h": ["io/session_h5/s.h"], "io/session_h5/s.h": []},
         [("io/device/d.h", "io/session_h5/s.h")]),                                      # sideways
        ({"io/tsv.cpp": ["io/session_h5/s.h"], "io/session_h5/s.h": []},
         [("io/tsv.cpp", "io/session_h5/s.h")]),                                         # formats upward
        ({"io/newfolder/n.h": []}, [("io/newfolder/n.h", None)]),                        # unplaced folder
    ]
    failures = 0
    for files, expected in cases:
        with tempfile.TemporaryDirectory() as root:
            for path, includes in files.items():
                os.makedirs(os.path.dirname(os.path.join(root, path)), exist_ok=True)
                with open(os.path.join(root, path), "w") as fh:
                    fh.write("#pragma once\n#include <vector>\n")
                    fh.writelines(f'#include "{inc}"\n' for inc in includes)
            got = check(root)
            ok = len(got) == len(expected) and all(
                any(p.startswith(f + ":") and (inc is None or f" {inc}" in p) for p in got)
                for f, inc in expected)
            if not ok:
                failures += 1
                print(f"self-test FAILED for {sorted(files)}: expected {expected}, got {got}")
    print(f"self-test: {len(cases) - failures} of {len(cases)} cases as expected")
    return 1 if failures else 0


def main(argv):
    if argv[1:] == ["--self-test"]:
        return self_test()
    if len(argv) != 2:
        print(__doc__)
        return 2
    problems = check(argv[1])
    for p in problems:
        print(p)
    if problems:
        print(f"{len(problems)} include(s) cross the allowed graph (docs/dev/layers.md)")
        return 1
    print("include graph: every include of app/ ui/ io/ core/ follows the layers")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
