#!/usr/bin/env python3
"""Fails when a ctest test has none of the category labels (docs/dev/building.md).

    check_labels.py CTEST BUILD_DIR

Lists the tests of BUILD_DIR with `ctest -N --show-only=json-v1` (nothing is
run) and names every test whose LABELS hold none of unit, cli, gui, loopback,
fuzz, packaging, or hold a label outside those and `slow`.
"""
import json
import subprocess
import sys

CATEGORIES = {"unit", "cli", "gui", "loopback", "fuzz", "packaging"}
KNOWN = CATEGORIES | {"slow"}


def main(argv):
    if len(argv) != 3:
        print(__doc__)
        return 2
    out = subprocess.run([argv[1], "--test-dir", argv[2], "-N", "--show-only=json-v1"],
                         check=True, capture_output=True, text=True).stdout
    tests = json.loads(out)["tests"]
    bad = []
    for t in tests:
        labels = set()
        for p in t.get("properties", []):
            if p["name"] == "LABELS":
                labels.update(p["value"])
        if not labels & CATEGORIES:
            bad.append(f"{t['name']}: no category label (labels: {sorted(labels) or 'none'})")
        elif labels - KNOWN:
            bad.append(f"{t['name']}: unknown label(s) {sorted(labels - KNOWN)}")
    for b in bad:
        print(b)
    if bad:
        print(f"{len(bad)} of {len(tests)} tests lack a category label or carry an unknown one"
              " (tests/CMakeLists.txt: metrack_add_test LABEL, set_tests_properties LABELS)")
        return 1
    print(f"labels: all {len(tests)} tests carry one of {', '.join(sorted(CATEGORIES))}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
