#!/usr/bin/env python3
"""Prints the import graph of the library's modules (one node per file of src/, the binary
aside) and every import circle in it: between modules, between rooms (the sub-folders
of a top-level module, e.g. certify::claims, as one node each) and between top-level
modules. Exit 1 when there is a circle.

    python3 scripts/module-cycles.py [--graph] [--rooms]

An edge a -> b means that a's code names a path into b: a `use` (re-exports included),
or a path written in the code, starting from `crate::`, `super::`, `self::`, a child
module's name or a module brought in by `use`. A path is resolved to the deepest module it
names, so `crate::certify::Report` is an edge to certify/mod.rs, not to the file that
defines Report. Comments, strings and `#[cfg(test)]` modules are left out.

--graph prints every edge; --rooms the edges between the first two levels (the rooms);
--why A B the paths that make the edge A -> B (module names as printed, e.g. certify::report).
"""
import os
import re
import sys

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "src")


def modules():
    """Map module path (tuple) -> file."""
    out = {}
    for d, _, files in os.walk(ROOT):
        for f in files:
            if not f.endswith(".rs"):
                continue
            rel = os.path.relpath(os.path.join(d, f), ROOT)
            parts = rel[:-3].split(os.sep)
            if parts[0] == "bin":
                continue
            if parts == ["lib"]:
                parts = []
            elif parts[-1] == "mod":
                parts = parts[:-1]
            out[tuple(parts)] = os.path.join(d, f)
    return out


def closing(src, k):
    """The index of the brace that closes the one at `k` (or the end)."""
    depth = 0
    while k < len(src):
        if src[k] == "{":
            depth += 1
        elif src[k] == "}":
            depth -= 1
            if depth == 0:
                return k
        k += 1
    return k


def strip(text):
    """Source without comments, string and char literals, and #[cfg(test)] items."""
    out = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            i = n if j < 0 else j
        elif text.startswith("/*", i):
            depth, i = 1, i + 2
            while i < n and depth:
                if text.startswith("/*", i):
                    depth, i = depth + 1, i + 2
                elif text.startswith("*/", i):
                    depth, i = depth - 1, i + 2
                else:
                    i += 1
        elif c == "r" and re.match(r'r#*"', text[i:i + 10]) and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")):
            m = re.match(r'r(#*)"', text[i:])
            end = text.find('"' + m.group(1), i + len(m.group(0)))
            i = n if end < 0 else end + 1 + len(m.group(1))
            out.append('""')
        elif c == '"':
            i += 1
            while i < n and text[i] != '"':
                i += 2 if text[i] == "\\" else 1
            i += 1
            out.append('""')
        elif c == "'" and re.match(r"'(\\.|[^\\'])'", text[i:i + 4]) or text.startswith("'\\u{", i):
            j = text.find("'", i + 1)
            i = j + 1
            out.append("' '")
        else:
            out.append(c)
            i += 1
    src = "".join(out)
    # #[cfg(test)] items: an attribute followed by `mod name { ... }` or one item
    while True:
        m = re.search(r"#\[cfg\(test\)\]\s*", src)
        if not m:
            break
        j = m.end()
        brace = src.find("{", j)
        semi = src.find(";", j)
        if semi >= 0 and (brace < 0 or semi < brace):
            src = src[:m.start()] + src[semi + 1:]
            continue
        src = src[:m.start()] + src[closing(src, brace) + 1:]
    return src


def use_paths(tree):
    """Expands a use tree `a::{b, c::{d, e as f}, self}` into paths (lists of segments)."""
    tree = re.sub(r"\s+as\s+[A-Za-z_][A-Za-z0-9_]*", "", tree)
    tree = re.sub(r"\s+", "", tree)

    def expand(s):
        s = s.strip(",")
        if not s:
            return []
        depth, parts, cur = 0, [], ""
        for ch in s:
            if ch == "{":
                depth += 1
            elif ch == "}":
                depth -= 1
            if ch == "," and depth == 0:
                parts.append(cur)
                cur = ""
            else:
                cur += ch
        parts.append(cur)
        res = []
        for p in parts:
            if not p:
                continue
            k = p.find("{")
            if k < 0:
                res.append(p)
            else:
                head = p[:k].rstrip(":")
                for tail in expand(p[k + 1:-1]):
                    res.append(head + "::" + tail if head else tail)
        return res

    return [p.split("::") for p in expand(tree)]


def inline_spans(src):
    """(start, end) of every inline `mod name { ... }` block."""
    spans = []
    for m in re.finditer(r"\bmod\s+[A-Za-z_][A-Za-z0-9_]*\s*\{", src):
        spans.append((m.start(), closing(src, m.end() - 1)))
    return spans


def resolve(mods, cur, segs, aliases, inline=0):
    """The deepest module that the path `segs`, written in module `cur` (`inline` levels
    deep in inline modules of its file), names."""
    if not segs:
        return None
    first = segs[0]
    if first == "crate":
        base, rest = (), segs[1:]
    elif first == "super":
        base, rest = cur, segs
        while rest and rest[0] == "super":
            if inline:
                inline -= 1
            else:
                base = base[:-1]
            rest = rest[1:]
    elif first == "self":
        base, rest = cur, segs[1:]
    elif cur + (first,) in mods:
        base, rest = cur + (first,), segs[1:]
    elif first in aliases:
        base, rest = aliases[first], segs[1:]
    else:
        return None
    for s in rest:
        if base + (s,) in mods:
            base = base + (s,)
        else:
            break
    return base


def graph(why=None):
    mods = modules()
    edges = {m: set() for m in mods}
    reasons = []
    for m, path in mods.items():
        src = strip(open(path, encoding="utf-8").read())
        spans = inline_spans(src)
        depth_at = lambda pos: sum(1 for a, b in spans if a < pos < b)
        # an inline module's name is a path into this file
        aliases = {n: m for n in re.findall(r"\bmod\s+([A-Za-z_][A-Za-z0-9_]*)\s*\{", src)}
        uses = []
        for u in re.finditer(r"\buse\s+([^;]+);", src):
            for segs in use_paths(u.group(1)):
                segs = [s for s in segs if s != "*"]
                if segs and segs[-1] == "self":
                    segs = segs[:-1]
                uses.append((segs, depth_at(u.start())))
        # module aliases first (a `use` of a module makes its name a path start)
        for segs, d in uses:
            t = resolve(mods, m, segs, {}, d)
            if t is not None and len(segs) >= 1:
                last = segs[-1]
                if t and t[-1] == last:
                    aliases[last] = t
        for segs, d in uses:
            t = resolve(mods, m, segs, aliases, d)
            if t is not None and t != m:
                edges[m].add(t)
                reasons.append((m, t, "use " + "::".join(segs)))
        body = re.sub(r"\buse\s+[^;]+;", lambda u: " " * len(u.group(0)), src)
        for p in re.finditer(r"\b((?:[A-Za-z_][A-Za-z0-9_]*::)+[A-Za-z_][A-Za-z0-9_]*)", body):
            t = resolve(mods, m, p.group(1).split("::"), aliases, depth_at(p.start()))
            if t is not None and t != m:
                edges[m].add(t)
                reasons.append((m, t, p.group(1)))
    if why:
        for a, b, r in reasons:
            if name(a) == why[0] and name(b) == why[1]:
                print(f"{why[0]} -> {why[1]}: {r}")
    return mods, edges


def name(m):
    return "crate" if not m else "::".join(m)


def sccs(nodes, edges):
    index, low, stack, on, out = {}, {}, [], set(), []
    counter = [0]
    sys.setrecursionlimit(10000)

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in edges.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))
    for v in sorted(nodes):
        if v not in index:
            visit(v)
    return out


def main():
    why = None
    if "--why" in sys.argv:
        k = sys.argv.index("--why")
        why = sys.argv[k + 1:k + 3]
    mods, edges = graph(why)
    if "--graph" in sys.argv:
        for m in sorted(edges):
            if edges[m]:
                print(f"{name(m)} -> {', '.join(sorted(name(t) for t in edges[m]))}")
    if "--rooms" in sys.argv:
        rooms = {}
        for m, ts in edges.items():
            for t in ts:
                a, b = m[:2], t[:2]
                if a != b and a[:1] == b[:1] and a[:1]:
                    rooms.setdefault(a, set()).add(b)
        for a in sorted(rooms):
            print(f"{name(a)} -> {', '.join(sorted(name(b) for b in rooms[a]))}")
    circles = sccs(list(mods), edges)
    # the rooms: the top-level modules, and the sub-folders of each, as single nodes
    for depth, what in [(1, "top-level modules"), (2, "rooms")]:
        room = {}
        for m, ts in edges.items():
            for t in ts:
                a, b = m[:depth], t[:depth]
                if a != b and a and b and (depth == 1 or a[:1] == b[:1]):
                    room.setdefault(a, set()).add(b)
        for c in sccs(list(room), room):
            circles.append(c)
            print(f"circle among {what}:", ", ".join(name(m) for m in c))
    print(f"{len(mods)} modules, {sum(len(v) for v in edges.values())} imports")
    if circles:
        for c in circles:
            print("circle:", ", ".join(name(m) for m in c))
    else:
        print("circles: none (modules, rooms, top-level modules)")
    return 1 if circles else 0


if __name__ == "__main__":
    sys.exit(main())
