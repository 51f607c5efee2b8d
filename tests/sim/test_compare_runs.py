#!/usr/bin/env python3
"""Checks of sim/tools/compare_runs.py on two hand-made runs: success rates and
paired differences, --in-bin (successes over the bin only) and --methods (one
method of each run), and the errors for bad arguments."""
import json
import os
import subprocess
import sys
import tempfile
import unittest

TOOL = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "sim", "tools", "compare_runs.py")


def attempt(method, scene, success, x):
    return {"method": method, "variant": "k10", "condition": "light", "scene": scene,
            "outcome": "success" if success else "nothing_held",
            "failure": "none" if success else "closed_on_nothing",
            "grasp": {"position": [x, 0.0, 0.05]}}


def write_run(folder, attempts):
    os.makedirs(folder)
    with open(os.path.join(folder, "results.json"), "w") as f:
        json.dump({"protocol": "paper", "seed": 0, "scenes": 2, "attempts": attempts}, f)


class CompareRunsTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        self.a = os.path.join(self.dir.name, "a")
        self.b = os.path.join(self.dir.name, "b")
        # Run a: gads 4/4 successes, one of them outside the bin (x = 0.3);
        # top-down 1/4. Run b: gads 2/4, all over the bin.
        write_run(self.a, [attempt("gads", s, True, 0.3 if (s, i) == (0, 0) else 0.0) for s in (0, 1) for i in (0, 1)]
                  + [attempt("top-down", s, (s, i) == (1, 1), 0.0) for s in (0, 1) for i in (0, 1)])
        write_run(self.b, [attempt("gads", s, i == 0, 0.0) for s in (0, 1) for i in (0, 1)])

    def tearDown(self):
        self.dir.cleanup()

    def run_tool(self, *args):
        return subprocess.run([sys.executable, TOOL, self.a, self.b, *args], capture_output=True, text=True)

    def gads_row(self, out):
        rows = [line for line in out.splitlines() if line.startswith("| gads")]
        self.assertEqual(len(rows), 1, out)
        return rows[0]

    def test_all_successes(self):
        r = self.run_tool()
        self.assertEqual(r.returncode, 0, r.stderr)
        row = self.gads_row(r.stdout)
        self.assertIn("100.0 % (4/4;", row)
        self.assertIn("50.0 % (2/4;", row)
        self.assertIn("+50.0 [", row)

    def test_in_bin_counts_only_grasps_over_the_bin(self):
        r = self.run_tool("--in-bin", "0.18,0.18")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("Successes over the bin only", r.stdout)
        row = self.gads_row(r.stdout)
        self.assertIn("75.0 % (3/4;", row)
        self.assertIn("+25.0 [", row)

    def test_methods_compares_one_method_of_each_run(self):
        r = subprocess.run([sys.executable, TOOL, self.a, self.a, "--methods", "gads,top-down"],
                           capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stderr)
        rows = [line for line in r.stdout.splitlines() if line.startswith("| gads / top-down")]
        self.assertEqual(len(rows), 1, r.stdout)
        self.assertIn("100.0 % (4/4;", rows[0])
        self.assertIn("25.0 % (1/4;", rows[0])
        self.assertIn("+75.0 [", rows[0])

    def test_bad_arguments_name_the_option(self):
        for args, word in ((["--in-bin", "0.18"], "--in-bin"), (["--in-bin", "a,b"], "--in-bin"),
                           (["--methods", "gads"], "--methods"), (["--methods", "gads,random"], "--methods")):
            r = self.run_tool(*args)
            self.assertNotEqual(r.returncode, 0, args)
            self.assertIn(word, r.stderr, args)


if __name__ == "__main__":
    unittest.main()
