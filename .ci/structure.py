#!/usr/bin/env python3
"""Checks the shape of `src/`: no import cycle among its files, no wildcard import outside a
`#[cfg(test)]` module, and no function longer than a limit.

A file imports another when it names it in a path: `use super::x::...`, `use crate::a::b::...`,
`super::x::name` in code. Paths are resolved against the module tree the files make
(`a/mod.rs` or `a.rs` is module `a`). Run from the crate's root:

    python3 .ci/structure.py [--max-lines 100]

Prints each cycle, each wildcard import and each long function, and exits 1 if there is any.
"""
import os
import re
import sys

MAX_LINES = 100
if "--max-lines" in sys.argv:
    MAX_LINES = int(sys.argv[sys.argv.index("--max-lines") + 1])

ROOT = "src"


def module_of(path):
    rel = os.path.relpath(path, ROOT)[:-3].split(os.sep)
    if rel[-1] in ("mod", "lib"):
        rel = rel[:-1]
    return tuple(rel)


files = {}
for d, _, names in os.walk(ROOT):
    for n in names:
        # Test modules of their own files (`tests.rs`, `tests/`) are left out, as `#[cfg(test)]`
        # items are.
        if n.endswith(".rs") and n != "tests.rs" and f"{os.sep}tests" not in d:
            p = os.path.join(d, n)
            files[module_of(p)] = p
modules = set(files)


def strip_tests(text):
    """The text without `#[cfg(test)]` items (modules, functions, uses)."""
    out, i = [], 0
    lines = text.split("\n")
    while i < len(lines):
        if lines[i].strip() == "#[cfg(test)]":
            j = i + 1
            while j < len(lines) and lines[j].strip().startswith("#["):
                j += 1
            if j < len(lines) and lines[j].rstrip().endswith(";"):
                i = j + 1
                continue
            depth, k = 0, j
            while k < len(lines):
                depth += lines[k].count("{") - lines[k].count("}")
                if depth <= 0 and "{" in "".join(lines[j:k + 1]):
                    break
                k += 1
            i = k + 1
            continue
        out.append(lines[i])
        i += 1
    return "\n".join(out)


def code_only(text):
    text = re.sub(r"//[^\n]*", "", text)
    return re.sub(r'"(\\.|[^"\\])*"', '""', text)


def resolve(me, parts):
    """The file module a path `parts` (from `me`) names, or None."""
    if parts[0] == "crate":
        base, rest = (), parts[1:]
    elif parts[0] == "super":
        base, rest = me, parts
        # `me` is a file module; `super` of a `mod.rs` file is its parent too.
        while rest and rest[0] == "super":
            base, rest = base[:-1], rest[1:]
    elif parts[0] == "self":
        base, rest = me, parts[1:]
    else:
        return None
    best = None
    cur = base
    if cur in modules:
        best = cur
    for p in rest:
        cur = cur + (p,)
        if cur in modules:
            best = cur
        else:
            break
    return best


edges = {m: set() for m in modules}
wild = []
for m, p in files.items():
    text = code_only(strip_tests(open(p).read()))
    for u in re.finditer(r"(\bpub(?:\([^)]*\))?\s+)?\buse\s+([^;]+);", text):
        body = re.sub(r"\s+", "", u.group(2))
        # A glob `pub use` re-exports a module's names (the `internals` feature): not an import.
        if body.endswith("::*") and not u.group(1) and not body.startswith(("rayon::prelude", "proptest::prelude")):
            wild.append((p, u.group(0).strip()))
        # expand one level of braces: a::{b, c::d} -> a::b, a::c::d
        head, _, rest = body.partition("{")
        items = [head] if not rest else [head + x for x in rest.rstrip("}").split(",")]
        for it in items:
            parts = [x for x in it.split("::") if x and x != "*"]
            if parts:
                t = resolve(m, parts)
                if t and t != m:
                    edges[m].add(t)
    for q in re.finditer(r"\b((?:super|crate)(?:::\w+)+)", text):
        t = resolve(m, q.group(1).split("::"))
        if t and t != m:
            edges[m].add(t)

# A module's parent file declares it (`mod x;`): that is not an import. A file importing its
# own ancestor module is fine too (the arrow runs up the tree, from a part to its whole).
for m in modules:
    edges[m] = {t for t in edges[m] if t != m[: len(t)]}

# Tarjan's strongly connected components.
index, low, stack, on, sccs, counter = {}, {}, [], set(), [], [0]


def strong(v):
    index[v] = low[v] = counter[0]
    counter[0] += 1
    stack.append(v)
    on.add(v)
    for w in edges[v]:
        if w not in index:
            strong(w)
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
            sccs.append(comp)


sys.setrecursionlimit(10000)
for v in sorted(modules):
    if v not in index:
        strong(v)

long_fns = []
for m, p in files.items():
    lines = open(p).read().split("\n")
    i = 0
    while i < len(lines):
        f = re.match(r"^(\s*)(pub(\([^)]*\))?\s+)?(const\s+)?fn\s+(\w+)", lines[i])
        if f:
            ind, j = f.group(1), i
            while j < len(lines) and "{" not in lines[j] and not lines[j].rstrip().endswith(";"):
                j += 1
            if j < len(lines) and "{" in lines[j]:
                k = j + 1
                while k < len(lines) and not re.match("^" + ind + r"\}\s*$", lines[k]):
                    k += 1
                if k - i + 1 > MAX_LINES:
                    long_fns.append((k - i + 1, p, i + 1, f.group(5)))
        i += 1

name = lambda m: files[m]
for comp in sccs:
    print("import cycle:", " <-> ".join(sorted(name(c) for c in comp)))
for p, u in wild:
    print(f"wildcard import: {p}: {u}")
for n, p, line, fn in sorted(long_fns, reverse=True):
    print(f"function over {MAX_LINES} lines: {p}:{line} {fn} ({n} lines)")
print(
    f"{len(files)} files: {len(sccs)} import cycles, {len(wild)} wildcard imports, "
    f"{len(long_fns)} functions over {MAX_LINES} lines"
)
sys.exit(1 if sccs or wild or long_fns else 0)
