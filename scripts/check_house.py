#!/usr/bin/env python3
"""The house rules CI checks (issue 12): no source file over 1,200 lines, and no import circle between
the files of a crate.

    python3 scripts/check_house.py            # exit 1 on a breach, naming it
    python3 scripts/check_house.py --graph    # also print every crate's file graph

Files: every ``*.rs`` under ``crates/*/`` and the root package (``src/``, ``tests/``, ``benches/``,
``examples/``), and every ``*.py`` under ``py/`` and ``benches/`` and ``scripts/``.

Imports (Rust): a file depends on the file that defines a module it names by path — ``use crate::a::b``,
``crate::a::b::f(..)`` in code, ``super::x`` and ``self::x`` — resolved to ``a.rs`` or ``a/mod.rs`` (the
longest path that is a file). A file's own ``mod`` declarations (parent → child) are containment, not
imports, and so is a parent's re-export of its child's items (``pub use child::X``); a child's
``use super::*`` is an import of its parent. Method calls and trait dispatch are not
seen (they name no path). A circle is a cycle in this graph; each is printed as a path of files.
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
MAX_LINES = 1200

# Known circles that are still to be broken (issue 12), each as the sorted tuple of its files. A circle
# not listed here fails the check; a listed one that no longer exists is reported so the list shrinks.
KNOWN_CIRCLES: set[tuple[str, ...]] = set()

USE_RE = re.compile(r"\buse\s+((?:crate|super|self)(?:::[A-Za-z_][A-Za-z_0-9]*)*)(?:::\{([^;]*)\})?")
RE_EXPORT_RE = re.compile(r"\bpub(?:\([a-z]+\))?\s+use\s+(?:self::)?([A-Za-z_][A-Za-z_0-9:]*)[^;]*;")
REL_USE_RE = re.compile(r"\buse\s+([a-z_][a-z_0-9]*)::")
PATH_RE = re.compile(r"\b((?:crate|super|self)(?:::[A-Za-z_][A-Za-z_0-9]*)+)")


def source_files() -> list[Path]:
    out: list[Path] = []
    for pat in ("crates/*/src/**/*.rs", "crates/*/tests/**/*.rs", "crates/*/examples/**/*.rs",
                "crates/*/benches/**/*.rs", "src/**/*.rs", "tests/**/*.rs", "benches/**/*.rs",
                "examples/**/*.rs", "py/**/*.py", "benches/**/*.py", "scripts/**/*.py"):
        out.extend(ROOT.glob(pat))
    return sorted({p for p in out if "target" not in p.parts and ".venv" not in p.parts})


def strip_comments(text: str) -> str:
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    text = re.sub(r"//[^\n]*", "", text)
    return re.sub(r'"(?:\\.|[^"\\])*"', '""', text)


def module_of(src: Path, f: Path) -> list[str]:
    """The module path of file `f` in the crate whose `src` is `src` (lib.rs / main.rs: [])."""
    rel = f.relative_to(src).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] in ("lib", "main", "mod"):
        parts = parts[:-1]
    return parts


def resolve(src: Path, mod: list[str]) -> Path | None:
    """The file defining the longest prefix of module path `mod` (None: the crate root or unknown)."""
    for n in range(len(mod), 0, -1):
        base = src.joinpath(*mod[:n])
        for cand in (base.with_suffix(".rs"), base / "mod.rs"):
            if cand.is_file():
                return cand
    return None


def crate_graph(src: Path) -> dict[Path, set[Path]]:
    files = sorted(src.rglob("*.rs"))
    graph: dict[Path, set[Path]] = {f: set() for f in files}
    for f in files:
        me = module_of(src, f)
        # A non-mod.rs file `a/b.rs` is module a::b; its `super` is a.
        text = strip_comments(f.read_text())
        # A re-export of a child's items (`pub use child::X;` in a parent) is a facade, not an
        # import: drop those statements before reading the paths.
        text = RE_EXPORT_RE.sub(
            lambda m: "" if not m.group(1).startswith(("crate", "super", "std", "core")) else m.group(0),
            text,
        )
        paths: list[str] = []
        for m in USE_RE.finditer(text):
            head, group = m.group(1), m.group(2)
            if group:
                for item in re.split(r",", group):
                    item = item.strip().split(" as ")[0].strip()
                    if item and item != "self" and re.match(r"^[A-Za-z_]", item):
                        paths.append(f"{head}::{item.split('::')[0]}")
                paths.append(head)
            else:
                paths.append(head)
        paths.extend(m.group(1) for m in PATH_RE.finditer(text))
        # `use child::x` (a path relative to this module, edition 2018): as `self::child::x`.
        for m in REL_USE_RE.finditer(text):
            if m.group(1) not in ("crate", "super", "self", "std", "core", "alloc"):
                paths.append(f"self::{m.group(1)}")
        for p in paths:
            segs = p.split("::")
            if segs[0] == "crate":
                target = segs[1:]
            else:
                base = list(me)
                while segs and segs[0] in ("super", "self"):
                    if segs[0] == "super":
                        base = base[:-1]
                    segs = segs[1:]
                target = base + segs
            t = resolve(src, target)
            if t is not None and t != f:
                graph[f].add(t)
    return graph


def circles(graph: dict[Path, set[Path]]) -> list[list[Path]]:
    """Every elementary cycle's strongly connected component, as one representative cycle each."""
    index: dict[Path, int] = {}
    low: dict[Path, int] = {}
    stack: list[Path] = []
    on: set[Path] = set()
    comps: list[list[Path]] = []
    counter = [0]

    def strong(v: Path) -> None:
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(graph[v]):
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
                comps.append(sorted(comp))

    sys.setrecursionlimit(10000)
    for v in sorted(graph):
        if v not in index:
            strong(v)
    return comps


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--graph", action="store_true", help="print every crate's file graph")
    a = ap.parse_args()
    bad = 0
    for f in source_files():
        n = sum(1 for _ in f.open(encoding="utf-8", errors="replace"))
        if n > MAX_LINES:
            print(f"too long: {f.relative_to(ROOT)} has {n} lines (at most {MAX_LINES})")
            bad += 1
    seen: set[tuple[str, ...]] = set()
    for src in sorted([*ROOT.glob("crates/*/src"), ROOT / "src"]):
        if not src.is_dir():
            continue
        g = crate_graph(src)
        if a.graph:
            for f, ts in sorted(g.items()):
                names = ", ".join(str(t.relative_to(src)) for t in sorted(ts))
                print(f"{f.relative_to(ROOT)} -> {names}")
        for comp in circles(g):
            key = tuple(str(p.relative_to(ROOT)) for p in comp)
            seen.add(key)
            if key in KNOWN_CIRCLES:
                print(f"known circle (to break): {' <-> '.join(key)}")
            else:
                print(f"import circle: {' <-> '.join(key)}")
                bad += 1
    for key in sorted(KNOWN_CIRCLES - seen):
        print(f"gone (remove it from KNOWN_CIRCLES): {' <-> '.join(key)}")
        bad += 1
    if bad:
        print(f"check_house: {bad} problem(s)")
        return 1
    print("check_house: ok (no file over 1200 lines, no import circle)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
