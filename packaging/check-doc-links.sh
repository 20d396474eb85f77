#!/usr/bin/env bash
# Checks every relative link in README.md and docs/**/*.md: the file (or folder)
# it names must exist, and a #fragment into a markdown file must be one of that
# file's headings (GitHub's anchors: lower case, punctuation dropped, spaces to
# hyphens, "-1", "-2" … for repeats). With --code it also checks the
# "docs/....md#anchor" citations in the comments of app/ core/ io/ ui/.
# Prints every broken link and exits 1 if there is one. Not part of ctest:
#   bash packaging/check-doc-links.sh [--code]
set -euo pipefail
cd "$(dirname "$0")/.."
exec python3 - "$@" <<'PY'
import os, re, sys, glob

def anchors(path, cache={}):
    if path not in cache:
        seen, out, fence = {}, set(), False
        for line in open(path, encoding="utf-8"):
            if line.lstrip().startswith("```"):
                fence = not fence
                continue
            m = None if fence else re.match(r"^(#{1,6})\s+(.*?)\s*#*\s*$", line)
            if not m:
                continue
            text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", m.group(2))  # links: their text
            slug = re.sub(r"[^\w\- ]", "", text.lower().replace("`", "")).replace(" ", "-")
            n = seen.get(slug, 0)
            seen[slug] = n + 1
            out.add(slug if n == 0 else f"{slug}-{n}")
        cache[path] = out
    return cache[path]

def check(target, base_dir, where, errors):
    target = target.split(" ")[0]
    if re.match(r"^[a-z][a-z0-9+.-]*:", target) or target.startswith("//"):
        return  # an absolute URL (https:, mailto:): not checked here
    path, _, frag = target.partition("#")
    full = os.path.normpath(os.path.join(base_dir, path)) if path else where[0]
    if path and not os.path.exists(full):
        errors.append(f"{where[0]}:{where[1]}: {target}: no such file")
    elif frag and full.endswith(".md") and os.path.isfile(full) and frag not in anchors(full):
        errors.append(f"{where[0]}:{where[1]}: {target}: no heading with anchor #{frag} in {full}")

errors = []
docs = ["README.md"] + sorted(glob.glob("docs/**/*.md", recursive=True))
link = re.compile(r"!?\[(?:[^\]\[]|\[[^\]]*\])*\]\(([^)\s]+(?: \"[^\"]*\")?)\)")
for doc in docs:
    fence = False
    for no, line in enumerate(open(doc, encoding="utf-8"), 1):
        if line.lstrip().startswith("```"):
            fence = not fence
            continue
        if fence:
            continue
        for m in link.finditer(re.sub(r"`[^`]*`", "", line)):
            check(m.group(1), os.path.dirname(doc), (doc, no), errors)

if "--code" in sys.argv[1:]:
    cite = re.compile(r"(docs/[\w./-]+\.md)(#[\w-]+)?")
    for root in ("app", "core", "io", "ui"):
        for dirpath, _, files in os.walk(root):
            for f in files:
                if not f.endswith((".h", ".cpp", ".txt")):
                    continue
                p = os.path.join(dirpath, f)
                for no, line in enumerate(open(p, encoding="utf-8"), 1):
                    if "//" not in line and "#" not in line:
                        continue
                    for m in cite.finditer(line):
                        check(m.group(1) + (m.group(2) or ""), ".", (p, no), errors)

for e in errors:
    print(e)
print(f"check-doc-links: {len(docs)} documents, {len(errors)} broken links", file=sys.stderr)
sys.exit(1 if errors else 0)
PY
