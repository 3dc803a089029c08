#!/usr/bin/env python3
"""The include graph between the top-level folders against the layering of docs/architecture.md.

Every `#include "folder/..."` in a folder's sources must name the folder itself or one it may
depend on; any other edge (which could close a cycle) fails, naming the file, the line and the
include. Also checks that every `docs/NAME.md` section a source comment cites by number exists.

    /usr/bin/python3 tests/layering/check_layers.py [ROOT]
"""
import os
import re
import sys

# who may include whom (each folder may include itself); tests/ may include anything
ALLOWED = {
    "closures": set(),
    "continuum": {"closures", "io"},  # the scene -> solver mapping, predictions and the fields file only
    "io": {"closures"},
    "dem": {"io"},  # the scene's effect names, the scene -> shear-cell mapping and checkpoints (files)
    "calibrate": {"closures", "dem", "io"},
    "validate": {"calibrate", "closures", "continuum", "dem", "io"},
    "report": {"closures", "io"},
    "app": {"calibrate", "closures", "continuum", "dem", "io", "report", "validate"},
}
SOURCES = (".cpp", ".hpp", ".cu", ".h")
INCLUDE = re.compile(r'^\s*#\s*include\s+"([a-z_]+)/')
CITE = re.compile(r"(?:docs/)?(physics|architecture)\.md[, ]+(?:section |style example |style )?(\d+(?:\.\d+)?)")


def sources(root, folder):
    for base, _, files in os.walk(os.path.join(root, folder)):
        for f in files:
            if f.endswith(SOURCES):
                yield os.path.join(base, f)


def headings(path):
    """Section numbers of a markdown file: '## 5.' or '### 1.3' headings, and the numbered items of
    a list (architecture.md's style rules, cited as 'style 3')."""
    nums = set()
    with open(path, encoding="utf-8") as f:
        for line in f:
            m = re.match(r"^#+\s+(\d+(?:\.\d+)?)[.\s]", line) or re.match(r"^(\d+)\.\s", line)
            if m:
                nums.add(m.group(1))
    return nums


def main(root):
    failures = []
    edges = 0
    for folder, allowed in ALLOWED.items():
        for path in sources(root, folder):
            with open(path, encoding="utf-8", errors="replace") as f:
                for n, line in enumerate(f, 1):
                    m = INCLUDE.match(line)
                    if m and m.group(1) != folder and m.group(1) in ALLOWED:
                        edges += 1
                    if m and m.group(1) != folder and m.group(1) in ALLOWED and m.group(1) not in allowed:
                        failures.append("%s:%d: %s/ includes %s/ (allowed: %s)" % (
                            os.path.relpath(path, root), n, folder, m.group(1), ", ".join(sorted(allowed)) or "none"))
    docs = {name: headings(os.path.join(root, "docs", name + ".md"))
            for name in ("physics", "architecture") if os.path.exists(os.path.join(root, "docs", name + ".md"))}
    cited = 0
    for folder in ALLOWED:
        for path in sources(root, folder):
            with open(path, encoding="utf-8", errors="replace") as f:
                for n, line in enumerate(f, 1):
                    for doc, sec in CITE.findall(line):
                        cited += 1
                        if doc not in docs:
                            failures.append("%s:%d: cites docs/%s.md, which does not exist" % (os.path.relpath(path, root), n, doc))
                        elif sec not in docs[doc] and sec.split(".")[0] not in docs[doc]:
                            failures.append("%s:%d: cites docs/%s.md section %s, which it does not have" % (
                                os.path.relpath(path, root), n, doc, sec))
    # A ';' in a Catch2 test name splits it into two CTest tests (a CMake list), each a filter
    # that matches no test: both "pass" without running anything.
    named = 0
    for base, _, files in os.walk(os.path.join(root, "tests")):
        for fname in files:
            if not fname.endswith(".cpp"):
                continue
            path = os.path.join(base, fname)
            with open(path, encoding="utf-8", errors="replace") as f:
                text = f.read()
            for m in re.finditer(r'TEST_CASE\(\s*((?:"(?:[^"\\]|\\.)*"\s*)+)', text):
                named += 1
                name = "".join(re.findall(r'"((?:[^"\\]|\\.)*)"', m.group(1)))
                if ";" in name:
                    failures.append("%s: test name with ';' (CTest would split it and run neither half): %s" % (
                        os.path.relpath(path, root), name))
    for f in failures:
        print(f)
    print("layering: %d includes across %d folders checked; %d numbered citations of docs/; %d test names; %d failures"
          % (edges, len(ALLOWED), cited, named, len(failures)))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "..")))
