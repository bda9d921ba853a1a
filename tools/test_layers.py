#!/usr/bin/env python3
"""Cases for tools/layers.py, on tiny hand-made crates in a temporary directory.

    python3 tools/test_layers.py

Standard library only. Each case writes a src/ tree, runs layers.py on it with an order
`low<mid<high` and checks the exit code and the problems it names.
"""

import os
import subprocess
import sys
import tempfile
import textwrap
import unittest

LAYERS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "layers.py")
ORDER = "low<mid<high"


def run(tree, order=ORDER):
    """Writes `tree` ({relative path: text}) under a temporary src/ and runs layers.py on it."""
    with tempfile.TemporaryDirectory() as tmp:
        src = os.path.join(tmp, "src")
        for rel, text in tree.items():
            path = os.path.join(src, rel)
            os.makedirs(os.path.dirname(path), exist_ok=True)
            with open(path, "w", encoding="utf-8") as f:
                f.write(textwrap.dedent(text))
        p = subprocess.run([sys.executable, LAYERS, "--src", src, "--layers", order], capture_output=True, text=True)
        return p.returncode, p.stdout


LIB = "pub mod low;\npub mod mid;\npub mod high;\npub use mid::Thing;\n"

# mid uses low, high uses mid and low: every edge goes down.
CLEAN = {
    "lib.rs": LIB,
    "low.rs": "pub fn base() {}\n",
    "mid/mod.rs": """\
        //! Uses [`crate::low::base`].
        pub mod inner;
        use crate::low::base;
        pub struct Thing;
        """,
    "mid/inner.rs": "use super::Thing;\nuse super::super::low;\n",
    "high.rs": """\
        use crate::{
            low::base,
            mid::{self, Thing},
        };
        pub fn f() { crate::mid::inner::g(); }
        #[cfg(test)]
        mod tests {
            use crate::high::f;
        }
        """,
}


class Layers(unittest.TestCase):
    def test_clean_tree_passes(self):
        code, out = run(CLEAN)
        self.assertEqual(code, 0, out)
        self.assertIn("high -> low (use 1); mid (use 2)", out)
        self.assertIn("mid -> low (use 2, doc 1)", out)  # crate::low and super::super::low
        self.assertIn("ok: no cycle", out)

    def test_cycle_and_upward_edge_fail(self):
        # low reaches up to mid through a grouped, multi-line `pub use`; mid uses low: a cycle
        # between low and mid, and an upward edge low -> mid.
        tree = dict(CLEAN)
        tree["low.rs"] = "pub use crate::{\n    mid::Thing,\n};\npub fn base() {}\n"
        code, out = run(tree)
        self.assertEqual(code, 1, out)
        self.assertIn("cycle between `low`, `mid`", out)
        self.assertIn("low.rs:1: `low` -> `mid` (use): a higher layer", out)

    def test_upward_doc_link_fails(self):
        tree = dict(CLEAN)
        tree["low.rs"] = "/// See [`Thing`](crate::Thing), re-exported at the root from mid.\npub fn base() {}\n"
        code, out = run(tree)
        self.assertEqual(code, 1, out)
        self.assertIn("low.rs:1: `low` -> `mid` (doc): a higher layer", out)

    def test_inline_path_in_code_fails_but_comment_and_string_do_not(self):
        tree = dict(CLEAN)
        tree["low.rs"] = 'pub fn base() { let _ = "crate::high"; } // crate::high\npub fn up() { crate::high::f() }\n'
        code, out = run(tree)
        self.assertEqual(code, 1, out)
        self.assertIn("low.rs:2: `low` -> `high` (use)", out)
        self.assertNotIn("low.rs:1:", out)

    def test_test_code_is_left_out(self):
        # A test module inline and one in its own file may use a higher layer.
        tree = dict(CLEAN)
        tree["low.rs"] = """\
            pub fn base() {}
            #[cfg(test)]
            mod tests {
                use crate::high::f;
            }
            #[cfg(test)]
            #[path = "low_tests.rs"]
            mod more;
            """
        tree["low_tests.rs"] = "use crate::mid::Thing;\n"
        code, out = run(tree)
        self.assertEqual(code, 0, out)
        self.assertIn("low -> (nothing)", out)

    def test_same_layer_and_undeclared_modules_fail(self):
        tree = dict(CLEAN)
        tree["lib.rs"] = LIB + "pub mod side;\n"
        tree["side.rs"] = "use crate::low::base;\n"
        code, out = run(tree, order="low,mid<high")
        self.assertEqual(code, 1, out)
        self.assertIn("`mid` -> `low` (use): a module of the same layer", out)
        self.assertIn("module `side` is in no layer", out)

    def test_the_crate_passes(self):
        p = subprocess.run([sys.executable, LAYERS], capture_output=True, text=True)
        self.assertEqual(p.returncode, 0, p.stdout)


if __name__ == "__main__":
    unittest.main()
