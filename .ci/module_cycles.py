#!/usr/bin/env python3
"""Fails when two top-level modules of one crate depend on each other, directly or round a
cycle (issue 35). An edge a -> b is a `crate::b` path in a's files (its file, or every file under
its directory), comments skipped. Paths through the crate root's re-exports (`crate::Name`)
are not seen: name the module."""
import pathlib, re, sys

def modules(src):
    mods = {}
    for p in src.iterdir():
        if p.name in ("lib.rs", "main.rs"):
            continue
        if p.suffix == ".rs":
            mods.setdefault(p.stem, []).append(p)
        elif p.is_dir():
            mods.setdefault(p.name, []).extend(p.rglob("*.rs"))
    return mods

def edges(mods):
    out = {m: set() for m in mods}
    for m, files in mods.items():
        for f in files:
            for line in f.read_text().splitlines():
                code = line.split("//", 1)[0]
                for target in re.findall(r"crate::([a-z_][a-z0-9_]*)", code):
                    if target in mods and target != m:
                        out[m].add(target)
    return out

def cycle(graph):
    state, stack = {}, []
    def visit(n):
        state[n] = 1
        stack.append(n)
        for t in sorted(graph[n]):
            if state.get(t) == 1:
                return stack[stack.index(t):] + [t]
            if t not in state:
                c = visit(t)
                if c:
                    return c
        stack.pop()
        state[n] = 2
        return None
    for n in sorted(graph):
        if n not in state:
            c = visit(n)
            if c:
                return c
    return None

bad = False
root = pathlib.Path(__file__).resolve().parent.parent
for src in sorted([root / "src"] + [p / "src" for p in (root / "crates").iterdir()]):
    if not src.is_dir():
        continue
    c = cycle(edges(modules(src)))
    if c:
        print(f"{src.parent.name}: module cycle {' -> '.join(c)}", file=sys.stderr)
        bad = True
sys.exit(1 if bad else 0)
