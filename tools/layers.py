#!/usr/bin/env python3
"""The layers of the library crate crates/umbra: its module graph, checked against a declared order.

    python3 tools/layers.py                      # crates/umbra/src, the order below
    python3 tools/layers.py --src DIR --layers 'a,b<c<d'

Standard library only. The script reads every .rs file under the source directory and builds
the graph of its top-level modules (`model`, `plan`, ...) from

- `crate::x` paths in code: `use crate::x::...`, `pub use crate::x::...`, grouped
  `use crate::{x::..., y}` (also over several lines) and inline paths such as `crate::x::f()`;
- `super::x` paths that climb to the crate root;
- intra-doc links in `///` and `//!` comments that name a `crate::` path
  (`` [`crate::x::Y`] ``, ``[text](crate::x::Y)``, ``[text]: crate::x::Y``).

`crate::Name` for a name the crate root re-exports (`pub use x::{Name}` in lib.rs) counts as an
edge to `x`. Test code is left out: items under `#[cfg(test)]` and the files such an item
declares (`#[cfg(test)] mod tests;`), because a test may drive its module through the layers
above it (e.g. fly a mission to check a planner). lib.rs is the root and may name everything.

It prints the graph and exits 1 when two top-level modules reach each other (a cycle, of any
length), when a module imports or links to a module that is not in a lower layer, or when a
module is not declared in a layer; 0 otherwise.

The order, lowest first (a module may use only modules in lower layers; modules of one layer
do not use each other):

1. `rng`, `scenarios`: the seeded random streams; the paper's cases as text. No imports.
2. `model`: the paper's model, obstacles, the loiter circle, the geodetic frame.
3. `scenario`: the validated problem, parsed from TOML.
4. `plan`: the `Planner` trait, the planners and the target formation.
5. `planners`: the table of built-in planners (a macro that `scenario` and `plan` expand).
6. `analysis`, `team`: feasibility proofs before flight; what agents of a team exchange.
7. `execution`: how plans are flown.
8. `mission`: the receding-horizon loop.
9. `evaluate`: every metric from what was flown, between slots, per step.
10. `experiment`: many runs, statistics, sweeps.
11. `format`: the bytes of every file, and the exports for field tools.
12. `bench`: the benchmarks' fixtures.
"""

import argparse
import os
import re
import sys

LAYERS = [
    ["rng", "scenarios"],
    ["model"],
    ["scenario"],
    ["plan"],
    ["planners"],
    ["analysis", "team"],
    ["execution"],
    ["mission"],
    ["evaluate"],
    ["experiment"],
    ["format"],
    ["bench"],
]

DEFAULT_SRC = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "crates", "umbra", "src")

IDENT = r"[A-Za-z_][A-Za-z0-9_]*"
CFG_TEST = re.compile(r"^(\s*)#\[cfg\(test\)\]\s*$")
ATTR = re.compile(r"^\s*#\[(.*)\]\s*$")
MOD_DECL = re.compile(r"^\s*(?:pub(?:\([^)]*\))?\s+)?mod\s+(" + IDENT + r")\s*;")
DOC = re.compile(r"^\s*//[/!](.*)$")
DOC_LINK = re.compile(
    r"\[`?(crate::[A-Za-z0-9_:]+)(?:\(\))?`?\](?!\()"  # [`crate::x::Y`]
    r"|\]\((crate::[A-Za-z0-9_:]+)(?:\(\))?\)"  # [text](crate::x::Y)
    r"|^\s*\[[^\]]+\]:\s*(crate::[A-Za-z0-9_:]+)"  # [text]: crate::x::Y
)
CRATE_PATH = re.compile(r"(?<![A-Za-z0-9_$])crate::(" + IDENT + r"|\{)")
SUPER_PATH = re.compile(r"(?<![A-Za-z0-9_:])((?:super::)+)(" + IDENT + r"|\{)")
STRING = re.compile(r'"(?:\\.|[^"\\])*"')


def module_path(rel):
    """The module path of a file relative to src: `a/b.rs` -> ['a', 'b'], `a/mod.rs` -> ['a']."""
    parts = rel.replace(os.sep, "/")[: -len(".rs")].split("/")
    if parts[-1] == "mod":
        parts = parts[:-1]
    if parts == ["lib"]:
        return []
    return parts


def test_free_lines(path, lines, test_files):
    """The lines of a file with its `#[cfg(test)]` items blanked; the files such items declare
    (`#[cfg(test)] mod tests;`) are added to `test_files`."""
    out = list(lines)
    i = 0
    while i < len(lines):
        m = CFG_TEST.match(lines[i])
        if not m:
            i += 1
            continue
        indent = m.group(1)
        start = i
        i += 1
        path_attr = None
        while i < len(lines) and ATTR.match(lines[i]):
            pa = re.match(r'\s*path\s*=\s*"([^"]+)"', ATTR.match(lines[i]).group(1))
            if pa:
                path_attr = pa.group(1)
            i += 1
        if i >= len(lines):
            break
        decl = MOD_DECL.match(lines[i])
        if decl:
            here = os.path.dirname(path)
            if os.path.basename(path) not in ("mod.rs", "lib.rs"):
                here = os.path.join(here, os.path.basename(path)[: -len(".rs")])
            if path_attr:
                test_files.add(os.path.normpath(os.path.join(os.path.dirname(path), path_attr)))
            else:
                test_files.add(os.path.normpath(os.path.join(here, decl.group(1) + ".rs")))
                test_files.add(os.path.normpath(os.path.join(here, decl.group(1), "mod.rs")))
            end = i
        else:
            # The item ends at its `;` or at the closing brace at its own indentation (rustfmt).
            end = i
            if "{" in lines[i] and not lines[i].rstrip().endswith("}"):
                while end + 1 < len(lines) and lines[end + 1].rstrip() != indent + "}":
                    end += 1
                end += 1
            elif not lines[i].rstrip().endswith((";", "}")):
                while end + 1 < len(lines) and not lines[end].rstrip().endswith((";", "}")):
                    end += 1
        for k in range(start, min(end, len(lines) - 1) + 1):
            out[k] = ""
        i = end + 1
    return out


def group_heads(text, open_at):
    """The first identifiers of the entries of a `{...}` group whose `{` is at `open_at`."""
    depth, heads, entry = 0, [], ""
    for ch in text[open_at:]:
        if ch == "{":
            depth += 1
            if depth == 1:
                continue
        elif ch == "}":
            depth -= 1
            if depth == 0:
                heads.append(entry)
                break
        if depth == 1 and ch == ",":
            heads.append(entry)
            entry = ""
        elif depth >= 1:
            entry += ch
    out = []
    for e in heads:
        m = re.match(r"\s*(" + IDENT + ")", e)
        if m and m.group(1) != "self":
            out.append(m.group(1))
    return out


def code_of(line):
    """A line without its `//` comment and string literals (their text is not a path)."""
    line = STRING.sub('""', line)
    cut = line.find("//")
    return line if cut < 0 else line[:cut]


def root_exports(src):
    """Names the crate root re-exports, mapped to their top-level module."""
    out = {}
    lib = os.path.join(src, "lib.rs")
    if not os.path.exists(lib):
        return out
    text = "\n".join(code_of(l) for l in open(lib, encoding="utf-8").read().splitlines())
    for m in re.finditer(r"pub\s+use\s+(?:crate::)?(" + IDENT + r")::(\{[^}]*\}|" + IDENT + r")\s*;", text):
        names = re.findall(IDENT, m.group(2))
        for n in names:
            if n != "self":
                out[n] = m.group(1)
            for n in re.findall(r"as\s+(" + IDENT + ")", m.group(2)):
                out[n] = m.group(1)
    return out


def scan(src):
    """(modules, edges): the top-level modules, and per (from, to) the places that link them,
    as (kind, file, line) with kind `use` (a path in code) or `doc` (an intra-doc link)."""
    files = []
    for base, dirs, names in os.walk(src):
        dirs.sort()
        for n in sorted(names):
            if n.endswith(".rs"):
                files.append(os.path.normpath(os.path.join(base, n)))
    test_files = set()
    kept = {}
    # Parents before children, so a parent's `#[cfg(test)] mod x;` is seen before file x.
    for f in sorted(files, key=lambda p: (p.count(os.sep), p)):
        lines = open(f, encoding="utf-8").read().splitlines()
        kept[f] = test_free_lines(f, lines, test_files)
    files = [f for f in files if f not in test_files and not any(f.startswith(t[: -len(".rs")] + os.sep) for t in test_files)]
    modules = sorted({module_path(os.path.relpath(f, src))[0] for f in files if module_path(os.path.relpath(f, src))})
    exports = root_exports(src)
    edges = {}

    def resolve(name):
        if name in modules:
            return name
        return exports.get(name)

    def add(frm, to, kind, f, ln):
        if to is None or to == frm:
            return
        edges.setdefault((frm, to), []).append((kind, os.path.relpath(f, src), ln))

    for f in files:
        mp = module_path(os.path.relpath(f, src))
        if not mp:
            continue
        frm = mp[0]
        lines = kept[f]
        code_lines = []
        for ln, line in enumerate(lines, 1):
            d = DOC.match(line)
            if d:
                for m in DOC_LINK.finditer(d.group(1)):
                    path = next(g for g in m.groups() if g)
                    add(frm, resolve(path.split("::")[1]), "doc", f, ln)
                code_lines.append("")
            else:
                code_lines.append(code_of(line))
        text = "\n".join(code_lines)
        line_at = [0]
        for ch in text:
            line_at.append(line_at[-1] + (ch == "\n"))
        for m in CRATE_PATH.finditer(text):
            ln = line_at[m.start()] + 1
            if m.group(1) == "{":
                for head in group_heads(text, m.start(1)):
                    add(frm, resolve(head), "use", f, ln)
            else:
                add(frm, resolve(m.group(1)), "use", f, ln)
        for m in SUPER_PATH.finditer(text):
            ups = m.group(1).count("super::")
            if ups < len(mp):
                continue  # stays inside the top-level module
            ln = line_at[m.start()] + 1
            heads = group_heads(text, m.start(2)) if m.group(2) == "{" else [m.group(2)]
            for head in heads:
                add(frm, resolve(head), "use", f, ln)
    return modules, edges


def cycles(modules, edges):
    """The strongly connected components with more than one module (Tarjan)."""
    graph = {m: sorted({t for (f, t) in edges if f == m}) for m in modules}
    index, low, on, stack, out, counter = {}, {}, set(), [], [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph.get(v, []):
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

    for m in modules:
        if m not in index:
            visit(m)
    return out


def parse_layers(text):
    return [[m.strip() for m in layer.split(",") if m.strip()] for layer in text.split("<")]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--src", default=DEFAULT_SRC, help="the crate's src directory (default: crates/umbra/src)")
    ap.add_argument("--layers", help="the order, lowest first: 'a,b<c<d' (default: the order declared here)")
    args = ap.parse_args(argv)
    if not os.path.isdir(args.src):
        print(f"layers.py: --src {args.src}: not a directory", file=sys.stderr)
        return 2
    layers = parse_layers(args.layers) if args.layers else LAYERS
    rank = {m: r for r, layer in enumerate(layers) for m in layer}
    modules, edges = scan(args.src)

    print("layers, lowest first:")
    for r, layer in enumerate(layers):
        print(f"  {r + 1:2}. {', '.join(layer)}")
    print("module graph (edges: use = a path in code, doc = an intra-doc link):")
    for m in modules:
        outs = sorted(t for (f, t) in edges if f == m)
        parts = []
        for t in outs:
            kinds = [k for (k, _, _) in edges[(m, t)]]
            counts = ", ".join(f"{k} {kinds.count(k)}" for k in ("use", "doc") if k in kinds)
            parts.append(f"{t} ({counts})")
        print(f"  {m} -> {'; '.join(parts) if parts else '(nothing)'}")

    problems = []
    for m in modules:
        if m not in rank:
            problems.append(f"module `{m}` is in no layer: declare it in LAYERS")
    for comp in cycles(modules, edges):
        problems.append("cycle between " + ", ".join(f"`{c}`" for c in comp))
    for (f, t), where in sorted(edges.items()):
        if f in rank and t in rank and rank[t] >= rank[f]:
            how = "a module of the same layer" if rank[t] == rank[f] else "a higher layer"
            for kind, path, ln in where:
                problems.append(f"{path}:{ln}: `{f}` -> `{t}` ({kind}): {how}")
    if problems:
        print(f"{len(problems)} problem(s):")
        for p in problems:
            print(f"  {p}")
        return 1
    print("ok: no cycle, every edge goes down the layers")
    return 0


if __name__ == "__main__":
    sys.exit(main())
