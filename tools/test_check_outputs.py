#!/usr/bin/env python3
"""Cases for tools/check_outputs.py, on small hand-made output directories.

    python3 tools/test_check_outputs.py [--umbra PATH]

Standard library only. Each case writes a directory, runs check_outputs.py on it with the
declarations below (in the form `umbra formats --json` prints them) and checks the exit code
and the problems it names: file, line and column. With `--umbra PATH` (or an existing
target/release/umbra), one more case reads a hand-made run against that binary's declarations.
"""

import json
import os
import subprocess
import sys
import tempfile
import unittest

CHECK = os.path.join(os.path.dirname(os.path.abspath(__file__)), "check_outputs.py")
UMBRA = "target/release/umbra"


def col(name, kind, empty=False, words=None):
    c = {"name": name, "kind": kind, "empty": empty}
    if words is not None:
        c["words"] = words
    return c


FORMATS = {
    "umbra_version": "test",
    "files": [
        {
            "path": "table.csv",
            "beside": "sweep.csv",
            "written_by": ["sweep"],
            "format": "csv",
            "columns": [col("param", "word"), col("step", "integer"), col("x_m", "number")],
        },
        {
            "path": "table.csv",
            "beside": None,
            "written_by": ["run"],
            "format": "csv",
            "columns": [
                col("step", "integer"),
                col("x_m", "number"),
                col("gap", "number", empty=True),
                col("status", "word", words=["feasible", "optimal"]),
                col("certified", "boolean"),
            ],
        },
        {"path": "sweep.csv", "beside": None, "written_by": ["sweep"], "format": "csv", "columns": [col("a", "integer")]},
        {"path": "metrics.json", "beside": None, "written_by": ["run"], "format": "json", "nullable": ["min_separation_m"]},
        {"path": "agents/*.jsonl", "beside": None, "written_by": ["team"], "format": "jsonl", "nullable": ["eta_s"]},
        {"path": "scenario.toml", "beside": None, "written_by": ["run"], "format": "toml"},
    ],
}

GOOD_TABLE = "step,x_m,gap,status,certified\n0,1.5,,feasible,true\n1,-2e-3,0.25,optimal,false\n"


def run(tree, formats=FORMATS):
    """Writes `tree` ({relative path: text}) into a temporary directory and checks it."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "out")
        os.makedirs(out)
        for rel, text in tree.items():
            path = os.path.join(out, rel)
            os.makedirs(os.path.dirname(path), exist_ok=True)
            with open(path, "w", encoding="utf-8", newline="") as f:
                f.write(text)
        decl = os.path.join(tmp, "formats.json")
        with open(decl, "w", encoding="utf-8") as f:
            json.dump(formats, f)
        p = subprocess.run([sys.executable, CHECK, "--formats", decl, out], capture_output=True, text=True)
        return p.returncode, p.stdout.replace(out + os.sep, "")


class CheckOutputs(unittest.TestCase):
    def test_good_files_pass(self):
        code, out = run(
            {
                "table.csv": GOOD_TABLE,
                "metrics.json": '{"e": 1.0, "min_separation_m": null, "per_uav": [{"min_separation_m": null}]}\n',
                "agents/uav1.jsonl": '{"kind": "step", "x": 1, "eta_s": null}\n{"kind": "end"}\n{"kind": "st',
                "scenario.toml": "not = [read\n",
                "figure.svg": "<svg",
            }
        )
        self.assertEqual((code, out), (0, ""))

    def test_wrong_header_fails_naming_file_and_line(self):
        code, out = run({"table.csv": GOOD_TABLE.replace("gap,", "gap_m,", 1)})
        self.assertEqual(code, 1, out)
        self.assertIn("table.csv: line 1: the header is 'step,x_m,gap_m,status,certified', declared", out)

    def test_non_finite_cell_fails_naming_line_and_column(self):
        for bad in ["NaN", "inf", "-Infinity"]:
            code, out = run({"table.csv": GOOD_TABLE.replace("-2e-3", bad)})
            self.assertEqual(code, 1, out)
            self.assertIn(f"table.csv: line 3: column `x_m`: '{bad}' is not finite", out)
        code, out = run({"table.csv": GOOD_TABLE.replace("-2e-3", "x")})
        self.assertIn("table.csv: line 3: column `x_m`: 'x' is not a number", out)

    def test_bad_word_boolean_and_integer_fail(self):
        code, out = run({"table.csv": GOOD_TABLE.replace("optimal", "best").replace("true", "yes").replace("1,-2", "1.0,-2")})
        self.assertEqual(code, 1, out)
        self.assertIn("table.csv: line 3: column `status`: 'best' is not one of feasible, optimal", out)
        self.assertIn("table.csv: line 2: column `certified`: 'yes' is not true or false", out)
        self.assertIn("table.csv: line 3: column `step`: '1.0' is not a whole number", out)

    def test_empty_cell_fails_where_not_allowed(self):
        code, out = run({"table.csv": GOOD_TABLE.replace("0,1.5,", "0,,", 1)})
        self.assertEqual(code, 1, out)
        self.assertEqual(out.strip(), "table.csv: line 2: column `x_m`: is empty")

    def test_short_row_fails(self):
        code, out = run({"table.csv": GOOD_TABLE + "2,1\n"})
        self.assertEqual(code, 1, out)
        self.assertIn("table.csv: line 4: 2 cells under 5 columns", out)

    def test_unknown_csv_fails_and_beside_selects_the_declaration(self):
        code, out = run({"notes.csv": "a\n1\n"})
        self.assertEqual(code, 1, out)
        self.assertIn("notes.csv: no declaration", out)
        # Beside sweep.csv, table.csv has the sweep's columns: the run's header is then wrong.
        code, out = run({"sweep.csv": "a\n1\n", "table.csv": "param,step,x_m\nuavs,2,0.5\n"})
        self.assertEqual((code, out), (0, ""))
        code, out = run({"sweep.csv": "a\n1\n", "table.csv": GOOD_TABLE})
        self.assertIn("table.csv: line 1: the header is", out)

    def test_json_refuses_non_finite_and_undeclared_nulls(self):
        code, out = run({"metrics.json": '{"e": NaN}'})
        self.assertEqual(code, 1, out)
        self.assertIn("metrics.json: non-finite JSON constant NaN", out)
        code, out = run({"metrics.json": '{"e": null, "continuous": {"min_separation_m": null, "bounds": null}}'})
        self.assertEqual(code, 1, out)
        self.assertIn("metrics.json: `e` is null", out)
        self.assertIn("metrics.json: `continuous.bounds` is null", out)
        self.assertNotIn("min_separation_m", out)
        # Undeclared .json files are read too, with no null allowed.
        code, out = run({"other.json": '{"x": [1, null]}'})
        self.assertIn("other.json: `x[1]` is null", out)
        code, out = run({"agents/uav1.jsonl": '{"x": Infinity}\n{"kind": "end", "x": null}\n'})
        self.assertIn("agents/uav1.jsonl: line 1: non-finite JSON constant Infinity", out)
        self.assertIn("agents/uav1.jsonl: line 2: `x` is null", out)

    def test_nothing_to_read_fails(self):
        code, _ = run({"scenario.toml": "x = 1\n"})
        self.assertEqual(code, 1)

    def test_a_hand_made_run_against_the_binarys_declarations(self):
        if not os.path.exists(UMBRA):
            self.skipTest(f"no {UMBRA}")
        formats = json.loads(subprocess.run([UMBRA, "formats", "--json"], capture_output=True, text=True, check=True).stdout)
        trajectory = "step,t_s,uav,x_m,y_m,z_m,heading_rad\n0,0,uav1,1,2,3,0.5\n"
        code, out = run({"trajectory.csv": trajectory}, formats)
        self.assertEqual((code, out), (0, ""))
        code, out = run({"trajectory.csv": trajectory.replace(",3,", ",nan,")}, formats)
        self.assertIn("trajectory.csv: line 2: column `z_m`: 'nan' is not finite", out)


if __name__ == "__main__":
    if "--umbra" in sys.argv:
        i = sys.argv.index("--umbra")
        UMBRA = sys.argv[i + 1]
        del sys.argv[i : i + 2]
    unittest.main()
