#!/usr/bin/env python3
"""Strict reader of Umbra's output files, against the formats' own declarations
(`umbra formats --json`, from umbra::format::schema and the team crate).

    python3 tools/check_outputs.py [--umbra PATH] OUT_DIR [OUT_DIR ...]
    python3 tools/check_outputs.py --formats FORMATS.json OUT_DIR [OUT_DIR ...]

Every file under the directories is matched to its declaration by its path:
- CSV: the header is exactly the declared columns; every row has as many cells; every cell is
  of its column's kind (a finite number, a whole number, one of the declared words, true or
  false), and empty only where the column allows it. A .csv file with no declaration is a
  problem.
- JSON: it parses with NaN and Infinity refused, and `null` appears only under the keys the
  declaration lists. JSON lines (agent logs): each line is such a document; a last line without
  its newline (cut short by a kill) is not read. A .json file with no declaration gets these checks, with no null allowed.
- Other files (TOML, Markdown, HTML, SVG, PNG, KML, waypoint files, logs) are not read.

Exit status 0 when every file passes; 1 with one line per problem (naming the file, and for a
cell its line and column) otherwise; 2 when the declarations cannot be had. Python standard
library only.
"""
import argparse
import csv
import json
import math
import pathlib
import subprocess
import sys


def load_formats(umbra=None, formats=None):
    """The declarations: from a JSON file, or from `UMBRA formats --json`."""
    if formats is not None:
        return json.loads(pathlib.Path(formats).read_text())
    try:
        out = subprocess.run([umbra, "formats", "--json"], capture_output=True, text=True, check=True)
    except (OSError, subprocess.CalledProcessError) as e:
        raise SystemExit(f"check_outputs.py: cannot run `{umbra} formats --json`: {e}")
    return json.loads(out.stdout)


def matches(pattern, rel):
    """Whether the path `rel` (parts) ends with `pattern`'s components, `*` standing for any text."""
    pat = pattern.split("/")
    if len(rel) < len(pat):
        return False
    for p, c in zip(reversed(pat), reversed(rel)):
        if "*" in p:
            head, tail = p.split("*", 1)
            if not (len(c) >= len(head) + len(tail) and c.startswith(head) and c.endswith(tail)):
                return False
        elif p != c:
            return False
    return True


def declaration(files, path, root):
    """The declaration of `path` (under `root`): the first whose path matches and whose `beside`
    file, if any, is in the same directory."""
    rel = path.relative_to(root).parts
    for f in files:
        if f.get("beside") and not (path.parent / f["beside"]).exists():
            continue
        if matches(f["path"], rel):
            return f
    return None


def cell_problem(col, cell):
    """What is wrong with `cell` in column `col`, or None."""
    if cell == "":
        return None if col["empty"] else "is empty"
    kind = col["kind"]
    if kind == "number":
        try:
            x = float(cell)
        except ValueError:
            return f"{cell!r} is not a number"
        return None if math.isfinite(x) else f"{cell!r} is not finite"
    if kind == "integer":
        return None if cell.isascii() and cell.isdigit() else f"{cell!r} is not a whole number"
    if kind == "boolean":
        return None if cell in ("true", "false") else f"{cell!r} is not true or false"
    if kind == "word":
        words = col.get("words")
        return None if words is None or cell in words else f"{cell!r} is not one of {', '.join(words)}"
    return f"unknown kind {kind!r} in the declaration"


def check_csv(path, decl, problems):
    columns = decl["columns"]
    names = [c["name"] for c in columns]
    with path.open(newline="") as f:
        rows = csv.reader(f)
        header = next(rows, None)
        if header is None:
            problems.append(f"{path}: empty (no header)")
            return
        if header != names:
            problems.append(f"{path}: line 1: the header is {','.join(header)!r}, declared {','.join(names)!r}")
            return
        for line, row in enumerate(rows, start=2):
            if len(row) != len(columns):
                problems.append(f"{path}: line {line}: {len(row)} cells under {len(columns)} columns")
                continue
            for col, cell in zip(columns, row):
                p = cell_problem(col, cell)
                if p:
                    problems.append(f"{path}: line {line}: column `{col['name']}`: {p}")


def refuse(name):
    raise ValueError(f"non-finite JSON constant {name}")


def nulls(value, key, where, nullable, out):
    """Appends the places of every null not under a `nullable` key."""
    if value is None:
        if key not in nullable:
            out.append(where or "the document")
    elif isinstance(value, list):
        for k, x in enumerate(value):
            nulls(x, key, f"{where}[{k}]", nullable, out)
    elif isinstance(value, dict):
        for k, x in value.items():
            nulls(x, k, f"{where}.{k}" if where else k, nullable, out)


def check_json_text(text, nullable, where, problems):
    try:
        value = json.loads(text, parse_constant=refuse)
    except ValueError as e:
        problems.append(f"{where}: {e}")
        return
    found = []
    nulls(value, None, "", nullable, found)
    for place in found:
        problems.append(f"{where}: `{place}` is null, which the declaration does not allow")


def check_json(path, decl, problems):
    nullable = set(decl.get("nullable", [])) if decl else set()
    check_json_text(path.read_text(), nullable, str(path), problems)


def check_jsonl(path, decl, problems):
    nullable = set(decl.get("nullable", []))
    lines = path.read_text().split("\n")
    # A last line without its newline was cut short (a killed agent): not read.
    for n, line in enumerate(lines[:-1], start=1):
        if line.strip():
            check_json_text(line, nullable, f"{path}: line {n}", problems)


def check(dirs, formats):
    """Every problem of the files under `dirs`, and how many files were read."""
    files = formats["files"]
    problems = []
    read = 0
    for d in dirs:
        root = pathlib.Path(d)
        if not root.is_dir():
            problems.append(f"{root}: not a directory")
            continue
        for path in sorted(p for p in root.rglob("*") if p.is_file()):
            decl = declaration(files, path, root)
            form = decl["format"] if decl else None
            if form == "csv":
                check_csv(path, decl, problems)
            elif form == "json" or (decl is None and path.suffix == ".json"):
                check_json(path, decl, problems)
            elif form == "jsonl":
                check_jsonl(path, decl, problems)
            elif decl is None and path.suffix == ".csv":
                problems.append(f"{path}: no declaration (`umbra formats` lists every file Umbra writes)")
            else:
                continue
            read += 1
    return problems, read


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--umbra", default="target/release/umbra", help="the umbra binary whose declarations to use")
    ap.add_argument("--formats", help="read the declarations from this file instead of running umbra")
    ap.add_argument("dirs", nargs="+", metavar="OUT_DIR")
    args = ap.parse_args(argv)
    problems, read = check(args.dirs, load_formats(args.umbra, args.formats))
    for p in problems:
        print(p)
    print(f"{read} files checked, {len(problems)} problems", file=sys.stderr)
    return 1 if problems or read == 0 else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
