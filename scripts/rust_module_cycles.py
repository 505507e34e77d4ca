#!/usr/bin/env python3
"""Fails when the modules of a Rust crate `use` each other in a circle.

Reads the `use crate::...` and `use super::...` paths of every file under SRC (default
crates/sketchpose-core/src) and looks for a cycle between modules. A module depends on
what it uses and on its submodules (it re-exports them); a use of an ancestor is not an
edge, as every submodule sees its parent. Not cargo-modules: it builds rust-analyzer,
minutes in CI, for what a text scan of `use` lines answers.
"""

import re
import sys
from pathlib import Path

USE = re.compile(r"^\s*(?:pub(?:\([^)]*\))?\s+)?use\s+((?:crate|super)::[^;]*);", re.M)


def paths(tree: str) -> list[str]:
    """`a::{b::c, d}` as `a::b::c` and `a::d` (nested braces too)."""
    tree = re.sub(r"\s+", "", tree)
    if "{" not in tree:
        return [tree]
    head, inner = tree[: tree.index("{")], tree[tree.index("{") + 1 : -1]
    items, depth, start = [], 0, 0
    for i, ch in enumerate(inner + ","):
        depth += {"{": 1, "}": -1}.get(ch, 0)
        if ch == "," and depth == 0:
            items.append(inner[start:i])
            start = i + 1
    return [p for item in items if item for p in paths(head + item)]


def module_of(src: Path, path: Path) -> tuple[str, ...]:
    parts = path.relative_to(src).with_suffix("").parts
    return parts[:-1] if parts[-1] in ("mod", "lib") else parts


def edges(src: Path) -> dict[tuple[str, ...], set[tuple[str, ...]]]:
    files = {module_of(src, p): p for p in src.rglob("*.rs")}
    graph: dict[tuple[str, ...], set[tuple[str, ...]]] = {m: set() for m in files}
    for mod in files:
        if mod:
            graph[mod[:-1]].add(mod)
    for mod, path in files.items():
        for target in (p for tree in USE.findall(path.read_text()) for p in paths(tree)):
            head, *rest = target.split("::")
            base = () if head == "crate" else mod[:-1]
            full = (*base, *rest)
            # The longest prefix that is a module of the crate is what the path names.
            named = next((full[:k] for k in range(len(full), 0, -1) if full[:k] in files), None)
            if named is not None and named != mod and mod[: len(named)] != named:
                graph[mod].add(named)
    return graph


def find_cycle(graph: dict[tuple[str, ...], set[tuple[str, ...]]]) -> list[tuple[str, ...]] | None:
    state: dict[tuple[str, ...], int] = {}  # 1 on the stack, 2 done
    stack: list[tuple[str, ...]] = []

    def visit(m: tuple[str, ...]) -> list[tuple[str, ...]] | None:
        state[m] = 1
        stack.append(m)
        for n in sorted(graph[m]):
            if state.get(n) == 1:
                return [*stack[stack.index(n) :], n]
            if n not in state and (found := visit(n)):
                return found
        stack.pop()
        state[m] = 2
        return None

    for m in sorted(graph):
        if m not in state and (found := visit(m)):
            return found
    return None


def main() -> int:
    src = Path(sys.argv[1] if len(sys.argv) > 1 else "crates/sketchpose-core/src")
    cycle = find_cycle(edges(src))
    if cycle:
        print(f"{src}: module cycle: {' -> '.join('::'.join(m) or 'crate' for m in cycle)}")
        return 1
    print(f"{src}: no module cycles")
    return 0


if __name__ == "__main__":
    sys.exit(main())
