"""Tests of bench/ab.py, the alternating comparison of builds, with stand-in
commands that print `swarmex run --profile` lines from a list of figures.

    /usr/bin/python3 -m unittest discover -s tests/tools -v
"""

import os
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
AB = os.path.join(HERE, "..", "..", "bench", "ab.py")

# prints the next (wall, sense, share) of its list, in swarmex's layout, and
# appends its label to the run log (the order the runs came in)
FAKE = r"""
import os
import sys
state, label, log = sys.argv[1:4]
runs = [line.split() for line in open(state + '.figures')]
done = len(open(state + '.count').readlines()) if os.path.exists(state + '.count') else 0
open(state + '.count', 'a').write('run\n')
open(log, 'a').write(label + '\n')
wall, sense, share = runs[done]
print(f'caves 10 robots vf-frontier sharing=none seed=1: coverage 1.0%  wall {wall} s  99x real time')
print(f'  due        0.0000 s    0.0%')
print(f'  sense      {sense} s   50.0%')
print(f'  share      {share} s   10.0%')
"""


class AbTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        self.fake = os.path.join(self.dir.name, "fake.py")
        self.log = os.path.join(self.dir.name, "runs.log")
        with open(self.fake, "w") as f:
            f.write(FAKE)

    def tearDown(self):
        self.dir.cleanup()

    def command(self, label, figures):
        state = os.path.join(self.dir.name, label)
        with open(state + ".figures", "w") as f:
            f.write("".join(" ".join(run) + "\n" for run in figures))
        return f"{label}={sys.executable} {self.fake} {state} {label} {self.log}"

    def run_ab(self, *args):
        return subprocess.run([sys.executable, AB, *args], stdout=subprocess.PIPE,
                              stderr=subprocess.STDOUT, text=True)

    def test_medians_and_minimums_of_alternated_runs(self):
        # (medians that no mean equals)
        a = self.command("a", [("3.0", "1.0", "0.9"), ("1.0", "0.2", "0.1"), ("8.0", "0.3", "0.2")])
        b = self.command("b", [("5.0", "2.5", "0.0"), ("4.0", "2.0", "0.0"), ("6.0", "3.0", "0.0")])
        out = self.run_ab("3", a, b)
        self.assertEqual(out.returncode, 0, out.stdout)
        lines = out.stdout.splitlines()
        self.assertEqual(len(lines), 2, out.stdout)
        # median/minimum of each figure; a phase that is always zero is left out
        self.assertEqual(lines[0], "a wall 3.000/1.000  sense 0.300/0.200  share 0.200/0.100")
        self.assertEqual(lines[1], "b wall 5.000/4.000  sense 2.500/2.000")
        with open(self.log) as f:
            self.assertEqual(f.read().split(), ["a", "b"] * 3)  # alternated, a first

    def test_a_run_without_a_wall_time_stops_with_its_output(self):
        out = self.run_ab("1", "a=echo no figures here")
        self.assertNotEqual(out.returncode, 0)
        self.assertIn("a: no wall time", out.stdout)
        self.assertIn("no figures here", out.stdout)

    def test_bad_arguments_print_the_usage(self):
        for args in ([], ["3"], ["x", "a=true"], ["2", "no label"]):
            out = self.run_ab(*args)
            self.assertNotEqual(out.returncode, 0, args)
            self.assertIn("bench/ab.py PAIRS", out.stdout, args)


if __name__ == "__main__":
    unittest.main()
