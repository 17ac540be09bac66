#!/usr/bin/env python3
"""Prints the top-level modules of src/ that import each other in a cycle (through
`crate::` paths), and the import graph. Exit 1 when there is a cycle.

    python3 scripts/module-cycles.py
"""
import os
import re
import sys

root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "src")
edges = {}
for d, _, files in os.walk(root):
    for f in files:
        if not f.endswith(".rs"):
            continue
        path = os.path.relpath(os.path.join(d, f), root)
        if path.startswith("bin"):
            continue
        top = path.split(os.sep)[0].removesuffix(".rs")
        text = open(os.path.join(d, f), encoding="utf-8").read()
        for m in re.findall(r"crate::([a-z_0-9]+)", text):
            # re-exports at the crate root (Result, CorralError, …) are capitalised: skipped
            if m != top:
                edges.setdefault(top, set()).add(m)


def reaches(a, b, seen):
    for n in edges.get(a, ()):
        if n == b:
            return True
        if n not in seen:
            seen.add(n)
            if reaches(n, b, seen):
                return True
    return False


cycles = [(a, b) for a in sorted(edges) for b in sorted(edges[a]) if reaches(b, a, set())]
for a in sorted(edges):
    print(f"{a} -> {', '.join(sorted(edges[a]))}")
print("cycles:", ", ".join(f"{a} <-> {b}" for a, b in cycles) if cycles else "none")
sys.exit(1 if cycles else 0)
