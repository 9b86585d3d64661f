#!/usr/bin/env python3
"""Fails when the files of a task crate import each other in a circle.

Each file under `src/` is a module (`src/a/b.rs` and `src/a/b/mod.rs` are `a::b`); a path
`crate::x::y::Z` or `super::y::Z` in it is an edge to the longest module prefix of the path
(`x::y`, or `x` if `y` is an item), and a path whose first segment is not a module is an edge
to the crate root (`lib.rs`), which re-exports every module. With no circle, the modules form
a layered order, so a call made through an import never returns to a file it came from (the
calls that do go back up are the traits' methods: observers and corrections the caller
passes in). The binaries (`src/bin/`) are crates of their own and are skipped.

Usage: python3 .ci/imports.py [CRATE_DIR ...] (default: the task crate and the harness)."""
import re
import sys
from pathlib import Path

PATH = re.compile(r"\b(crate|super)::((?:[A-Za-z_][A-Za-z0-9_]*::)*)(\{[^;]*?\}|[A-Za-z_][A-Za-z0-9_]*)", re.S)
IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def module_of(src: Path, file: Path) -> tuple:
    parts = list(file.relative_to(src).with_suffix("").parts)
    if parts[-1] in ("lib", "mod"):
        parts = parts[:-1]
    return tuple(parts)


def strip_comments(text: str) -> str:
    return "\n".join(line.split("//", 1)[0] for line in text.splitlines())


def targets(module: tuple, is_mod_file: bool, text: str, modules: set) -> set:
    """The modules `text` (the file of `module`) refers to."""
    out = set()
    for m in PATH.finditer(strip_comments(text)):
        base = () if m.group(1) == "crate" else (module if is_mod_file else module[:-1])
        if m.group(1) == "super" and is_mod_file:
            base = module[:-1]
        prefix = [s for s in m.group(2).split("::") if s]
        tail = m.group(3)
        # `crate::{a::X, b}` and `crate::a::{X, y::Z}`: each first segment of the list.
        heads = [h.split("::")[0].strip() for h in tail.strip("{}").split(",")] if tail.startswith("{") else [tail]
        for head in filter(None, heads):
            path = list(base) + prefix + [head]
            while path and tuple(path) not in modules:
                path.pop()
            target = tuple(path)
            if target != module:
                out.add(target)
    return out


def cycles(crate: Path) -> list:
    src = crate / "src"
    files = {}
    for f in sorted(src.rglob("*.rs")):
        if "bin" in f.relative_to(src).parts:
            continue
        files[module_of(src, f)] = f
    modules = set(files)
    graph = {m: targets(m, f.name in ("mod.rs", "lib.rs"), f.read_text(), modules) for m, f in files.items()}
    # Tarjan's strongly connected components: every component of two or more is a circle.
    index, low, stack, on, found = {}, {}, [], set(), []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph[v]:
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
                found.append(sorted("::".join(c) or "lib" for c in comp))

    sys.setrecursionlimit(10000)
    for v in graph:
        if v not in index:
            visit(v)
    return found, len(files)


def main():
    root = Path(__file__).resolve().parent.parent
    crates = [Path(a) for a in sys.argv[1:]] or [root / "crates/screwdriver", root / "crates/screwdriver-lab"]
    bad = False
    for crate in crates:
        found, n = cycles(crate)
        if found:
            bad = True
            print(f"import check failed in {crate.name}: these files import each other in a circle:")
            for comp in found:
                print("  " + ", ".join(comp))
        else:
            print(f"import check: {crate.name}, {n} files, no import circle")
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
