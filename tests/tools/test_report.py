"""End-to-end tests of tools/swarmex_report.py on small synthetic study files.

The files are written here with h5py following docs/hdf5-schema.md ("Study
file") exactly, with known values and some trials not done; the report's
numbers (report.json, and the tables of report.md) are checked against numpy
on the done rows.

    /usr/bin/python3 -m unittest discover -s tests/tools -v
"""

import json
import math
import os
import re
import subprocess
import sys
import tempfile
import unittest

import h5py
import numpy as np
from scipy import stats

HERE = os.path.dirname(os.path.abspath(__file__))
TOOLS = os.path.join(HERE, "..", "..", "tools")
REPORT = os.path.join(TOOLS, "swarmex_report.py")
sys.path.insert(0, TOOLS)
import swarmex_stats as S  # noqa: E402

FLOATS = ["final_coverage", "t50_s", "t90_s", "t99_s", "rate40", "settle_time_s", "stop_time_s"]
INTS = ["collisions", "bumps", "control_steps", "messages", "bytes"]
STR = h5py.string_dtype("utf-8")


def write_study(path, study_text, axes, configs, trials, seconds=61, seed=7):
    """A study file as swarmex writes it. ``configs``: dicts with label, map_label,
    axis (KEY -> TOML text) and done (bool array); values are drawn from a fixed seed.
    Returns {config id: {field: array over all rows}} of what was written."""
    rng = np.random.default_rng(seed)
    written = {}
    with h5py.File(path, "w") as f:
        f.attrs["format"] = "swarmex-study"
        f.attrs["format_version"] = np.int64(1)
        f.attrs["engine_version"] = "0.1.0"
        f.attrs["study_seed"] = np.uint64(seed)
        f.attrs["trials"] = np.int64(trials)
        f.attrs["configs"] = np.int64(len(configs))
        f.create_dataset("study", data=study_text, dtype=STR)
        f.create_dataset("axes", data="".join(a + "\n" for a in axes), dtype=STR)
        maps = {}
        for cid, c in enumerate(configs):
            if c["map_label"] not in maps:
                m = f.create_dataset(f"maps/{len(maps):03d}", data=np.zeros((20, 20), np.uint8))
                m.attrs["resolution_m"] = 0.5
                maps[c["map_label"]] = m
            g = f.create_group(f"configs/{cid:03d}")
            g.attrs["id"] = np.int64(cid)
            g.attrs["label"] = c["label"]
            g.attrs["map_label"] = c["map_label"]
            g.attrs["trials_planned"] = np.int64(trials)
            g.attrs["seconds"] = np.int64(seconds)
            for k, v in c["axis"].items():
                g.attrs["axis:" + k] = v
            robots = f'robots = {c["robots"]}\n' if "robots" in c else ""
            physics = f'\n[physics]\ntick_s = {c["tick_s"]}\n' if "tick_s" in c else ""
            g.create_dataset("scenario", data=f'map = "{c["map_label"]}"\ntime_limit_s = {seconds - 1}.0\n' + robots +
                             physics, dtype=STR)
            g["map"] = maps[c["map_label"]]  # hard link
            done = np.asarray(c["done"], bool)
            level = c.get("level", 0.9)
            final = np.clip(level + rng.normal(0, 0.05, trials), 0.05, 1.0)
            stop = np.where(final >= 0.999, rng.uniform(20, 50, trials), float(seconds - 1))
            t90 = np.where(final >= 0.9, stop * 0.8 * (0.9 / final), np.nan)
            rate = final * 100 / stop * rng.uniform(0.9, 1.1, trials)
            settle = np.where(rng.random(trials) < 0.5, rng.uniform(10, 59, trials), np.nan)
            reason = np.where(final >= 0.999, 0, np.where(np.isfinite(settle), 1, 2)).astype(np.int32)
            t = np.arange(seconds, dtype=float)
            cov = np.minimum(final[:, None], final[:, None] * t[None, :] / stop[:, None])
            vals = dict(final_coverage=final, t50_s=stop * 0.4, t90_s=t90, t99_s=np.where(final >= .99, stop, np.nan),
                        rate40=rate, settle_time_s=settle, stop_time_s=stop)
            nd = ~done
            for k in FLOATS:
                v = vals[k].copy()
                v[nd] = np.nan
                vals[k] = v
                g.create_dataset(k, data=v, dtype="<f8")
            reason[nd] = -1
            g.create_dataset("stop_reason", data=reason, dtype="<i4")
            for k in INTS:
                v = rng.integers(0, 1000, trials)
                v[nd] = 0
                vals[k] = v
                g.create_dataset(k, data=v.astype(np.int64))
            if "doorways" in c:  # (the later counts, on maps with doorways)
                ticks = rng.integers(0, 20000, trials)
                passed = rng.integers(1, c["doorways"] + 1, trials)
                door = dict(doorways=np.full(trials, c["doorways"]), door_ticks=ticks,
                            door_stalls=(vals["collisions"] * rng.uniform(0, 1, trials)).astype(np.int64),
                            door_crossings=rng.integers(1, 500, trials), doorways_passed=passed,
                            doorways_half=(passed * rng.uniform(0, 1, trials)).astype(np.int64) + 1)
                for k, v in door.items():
                    v = np.where(done, v, 0).astype(np.int64)
                    vals[k] = v
                    g.create_dataset(k, data=v)
            cov[nd, :] = np.nan
            g.create_dataset("coverage", data=cov, dtype="<f8")
            g.create_dataset("done", data=done.astype(np.uint8))
            g.create_dataset("seed", data=rng.integers(0, 2**63, trials).astype(np.uint64))
            g.create_dataset("digest", data=np.where(done, rng.integers(1, 2**63, trials), 0).astype(np.uint64))
            written[cid] = dict(vals, stop_reason=reason, done=done, coverage=cov)
        p = f.create_group("provenance")
        p.attrs["host"] = "test"
        p.attrs["created"] = "2015-06-04T00:00:00Z"
        p.attrs["command"] = "synthetic"
        p.attrs["threads"] = np.int64(1)
        p.attrs["wall_seconds"] = 0.0
        p.attrs["shard"] = "0/1"
        p.create_dataset("trial_wall_seconds", data=np.zeros((len(configs), trials)))
    return written


def run_report(study, out, *extra):
    return subprocess.run([sys.executable, REPORT, study, "--out", out, *extra],
                          capture_output=True, text=True, timeout=300)


def read_report(out):
    """(report.json, report.md) of a report written to out."""
    with open(os.path.join(out, "report.json")) as fh:
        rep = json.load(fh)
    with open(os.path.join(out, "report.md")) as fh:
        return rep, fh.read()


def report_of(test, study_text, axes, configs, trials, seconds):
    """Writes a study file, reports on it, and returns (report.json, report.md)."""
    with tempfile.TemporaryDirectory() as tmp:
        h5 = os.path.join(tmp, "s.h5")
        write_study(h5, study_text, axes, configs, trials, seconds=seconds)
        p = run_report(h5, os.path.join(tmp, "out"))
        test.assertEqual(p.returncode, 0, p.stderr)
        return read_report(os.path.join(tmp, "out"))


class ReportedStudy(unittest.TestCase):
    """A study file written and reported on once for the class's tests (no tests of its own)."""

    @classmethod
    def report(cls, name, study_text, axes, configs, trials, seconds=61, extra=()):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.h5 = os.path.join(cls.tmp.name, name)
        cls.data = write_study(cls.h5, study_text, axes, configs, trials, seconds=seconds)
        cls.out = os.path.join(cls.tmp.name, "out")
        cls.proc = run_report(cls.h5, cls.out, *extra)
        if cls.proc.returncode == 0:
            cls.rep, cls.md = read_report(cls.out)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def done(self, cid, key):
        d = self.data[cid]
        return d[key][d["done"]]

    def report_edited(self, edit):
        """(report.json, report.md) of a copy of the class's study file after edit(h5py file)."""
        import shutil
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "edited.h5")
            shutil.copy(self.h5, path)
            with h5py.File(path, "r+") as f:
                edit(f)
            p = run_report(path, os.path.join(tmp, "out"))
            self.assertEqual(p.returncode, 0, p.stderr)
            return read_report(os.path.join(tmp, "out"))


def size_config(m, n, done, level, **extra):
    """A configuration of a study whose axes are map and robots (vf-frontier, no sharing)."""
    return dict(label=f"{m}/{n}/vf-frontier/none", map_label=m, done=done, level=level,
                axis={"map": f"'{m}'", "robots": str(n)}, **extra)


CTRL_TOML = """seed = 7
trials = 12

[scenario]
robots = 1
time_limit_s = 60

[axes]
map = ["square", "rooms"]
controller = ["vf", "vf-frontier"]
"""


def ctrl_configs(trials=12):
    done0 = np.ones(trials, bool)
    done1 = np.ones(trials, bool)
    done1[[2, 11]] = False             # 10 of 12
    done2 = np.zeros(trials, bool)
    done2[[0, 3, 4, 8, 10]] = True      # 5 of 12: fewer than 10, permutation test
    done3 = np.zeros(trials, bool)      # none done
    out = []
    for cid, (m, ctrl, done, level) in enumerate([("square", "vf", done0, 0.88), ("square", "vf-frontier", done1, 0.97),
                                                  ("rooms", "vf", done2, 0.6), ("rooms", "vf-frontier", done3, 0.9)]):
        out.append(dict(label=f"{m}/1/{ctrl}/none", map_label=m, done=done, level=level,
                        axis={"map": f"'{m}'", "controller": f"'{ctrl}'"}))
    return out


class ControllerStudy(ReportedStudy):
    """2 maps x 2 controllers, 12 trials planned, 27 done, one configuration empty."""

    @classmethod
    def setUpClass(cls):
        cls.report("ctrl.h5", CTRL_TOML, ["map", "controller"], ctrl_configs(), 12,
                   extra=("--planned-note", "resumed after a kill"))

    def test_exit_and_files(self):
        self.assertEqual(self.proc.returncode, 0, self.proc.stderr)
        for name in ("report.md", "report.html", "report.json"):
            self.assertGreater(os.path.getsize(os.path.join(self.out, name)), 0)
        figs = self.rep["figures"]
        self.assertEqual(sorted((f["kind"], f["map"]) for f in figs),
                         [("coverage", "rooms"), ("coverage", "square"),
                          ("distributions", "rooms"), ("distributions", "square")])
        for f in figs:
            with open(os.path.join(self.out, f["png"]), "rb") as fh:
                self.assertEqual(fh.read(8), b"\x89PNG\r\n\x1a\n")
            with open(os.path.join(self.out, f["svg"]), encoding="utf-8") as fh:
                svg = fh.read()
            self.assertIn("<svg", svg)
            self.assertGreater(len(svg), 1000)
            self.assertIn(f["png"], self.md)
        self.assertTrue(os.path.exists(os.path.join(self.out, "figures", "coverage_square.png")))
        with open(os.path.join(self.out, "report.html"), encoding="utf-8") as fh:
            page = fh.read()
        self.assertEqual(page.count("data:image/png;base64,"), 4)
        self.assertIn("<table>", page)

    def test_totals_and_missing(self):
        t = self.rep["totals"]
        self.assertEqual((t["n_planned"], t["n_done"], t["n_missing"]), (48, 27, 21))
        got = {c["id"]: (c["n_planned"], c["n_done"], c["n_missing"]) for c in self.rep["configs"]}
        self.assertEqual(got, {0: (12, 12, 0), 1: (12, 10, 2), 2: (12, 5, 7), 3: (12, 0, 12)})
        self.assertIn("21 missing", self.md)
        miss = self.md[self.md.index("## Missing trials"):]
        self.assertIn("21 of 48", miss)
        self.assertIn("| 1 | square/1/vf-frontier/none | 12 | 10 | 2 |", miss)
        self.assertIn("| 3 | rooms/1/vf-frontier/none | 12 | 0 | 12 |", miss)
        self.assertNotIn("| 0 | square/1/vf/none | 12 | 12 | 0 |", miss)
        self.assertIn("resumed after a kill", self.md)

    def test_config_numbers_match_the_file(self):
        for c in self.rep["configs"]:
            cid = c["id"]
            fc = self.done(cid, "final_coverage")
            self.assertEqual(c["final_coverage"]["n"], fc.size)
            if fc.size == 0:
                self.assertIsNone(c["final_coverage"]["mean"])
                continue
            self.assertAlmostEqual(c["final_coverage"]["mean"], float(np.mean(fc)), places=12)
            h = stats.t.ppf(0.975, fc.size - 1) * fc.std(ddof=1) / math.sqrt(fc.size)
            self.assertAlmostEqual(c["final_coverage"]["lo"], fc.mean() - h, places=12)
            self.assertAlmostEqual(c["final_coverage"]["hi"], fc.mean() + h, places=12)
            t90 = self.done(cid, "t90_s")
            reached = t90[np.isfinite(t90)]
            self.assertEqual(c["t90_s"]["n_reached"], reached.size)
            if reached.size:
                self.assertAlmostEqual(c["t90_s"]["mean"], float(reached.mean()), places=9)
            r40 = self.done(cid, "rate40")
            self.assertAlmostEqual(c["rate40"]["mean"], float(r40.mean()), places=12)
            sr = self.done(cid, "stop_reason")
            self.assertEqual(c["stop_reasons"], {"explored": int((sr == 0).sum()), "settled": int((sr == 1).sum()),
                                                 "time_limit": int((sr == 2).sum())})
            st = self.done(cid, "settle_time_s")
            self.assertEqual(c["settled"]["n"], int(np.isfinite(st).sum()))

    def test_coverage_over_time(self):
        for c in self.rep["configs"]:
            cov = self.done(c["id"], "coverage")
            self.assertEqual(list(c["coverage_at_s"]), ["15", "30", "60"])
            if c["n_done"] == 0:  # (configuration 3)
                self.assertEqual(c["mean_coverage"]["n"], 0)
                self.assertIn(f"| {c['label']} | 0 | 15 s: - |", self.md)
                continue
            for t, v in c["coverage_at_s"].items():
                x = 100 * cov[:, int(t)]
                self.assertAlmostEqual(v["mean"], x.mean(), places=12)
                h = stats.t.ppf(0.975, x.size - 1) * x.std(ddof=1) / math.sqrt(x.size)
                self.assertAlmostEqual(v["hi"] - v["mean"], h, places=12)
            auc = 100 * np.array([np.trapz(row, dx=1.0) / 60 for row in cov])
            self.assertAlmostEqual(c["mean_coverage"]["mean"], auc.mean(), places=12)
            m = c["mean_coverage"]
            self.assertIn(f"| {c['label']} | {c['n_done']} | 15 s: ", self.md)
            self.assertIn(f"{m['mean']:.1f} [{m['lo']:.1f}, {m['hi']:.1f}] |", self.md)

    def test_markdown_tables_show_the_json_numbers(self):
        for c in self.rep["configs"]:
            if c["n_done"] == 0:
                continue
            fc = c["final_coverage"]
            cell = f"{100 * fc['mean']:.2f} [{100 * fc['lo']:.2f}, {100 * fc['hi']:.2f}]"
            row = f"| {c['id']} | {c['label']} | {c['n_done']} | {cell} |"
            self.assertIn(row, self.md)
            r = c["rate40"]
            self.assertIn(f"{r['mean']:.3f} [{r['lo']:.3f}, {r['hi']:.3f}] (n={r['n']})", self.md)
            self.assertIn(f"| {c['t90_s']['n_reached']}/{c['n_done']} |", self.md)

    def test_rate_table_maps_as_columns(self):
        sec = self.md[self.md.index("## Exploration rate"):self.md.index("## Comparisons")]
        self.assertIn("| configuration | square | rooms |", sec)
        self.assertRegex(sec, r"\| 1/vf/none \| [0-9.]+ \[")
        self.assertIn("| 1/vf-frontier/none |", sec)

    def comps(self, axis, metric):
        return [c for c in self.rep["comparisons"] if c["axis"] == axis and c["metric"] == metric]

    def test_comparison_pairs(self):
        # controller: within each map, A = vf-frontier (later), B = vf; map: A = rooms, B = square
        for metric in ("final_coverage", "t90_s", "rate40"):
            self.assertEqual(sorted((c["a"], c["b"]) for c in self.comps("controller", metric)), [(1, 0), (3, 2)])
            self.assertEqual(sorted((c["a"], c["b"]) for c in self.comps("map", metric)), [(2, 0), (3, 1)])

    def test_comparison_numbers(self):
        c = [x for x in self.comps("controller", "final_coverage") if x["a"] == 1][0]
        a, b = self.done(1, "final_coverage"), self.done(0, "final_coverage")
        self.assertAlmostEqual(c["diff"], a.mean() - b.mean(), places=12)
        self.assertLess(c["ci_lo"], c["diff"])
        self.assertGreater(c["ci_hi"], c["diff"])
        self.assertEqual(c["U"], sum((x > y) + 0.5 * (x == y) for x in a for y in b))
        self.assertAlmostEqual(c["p"], stats.mannwhitneyu(a, b, method="auto").pvalue, places=12)
        self.assertEqual(c["delta"], S.cliffs_delta(a, b).delta)
        self.assertEqual(c["significant"], c["p_holm"] < 0.05)
        self.assertEqual((c["n_a"], c["n_b"]), (10, 12))
        self.assertEqual(c["test"], "scipy-auto")
        rq = S.required_n(a, b, half_width=0.01)
        self.assertEqual(c["n_required"]["ci_excludes_zero"], rq.exclude_zero)
        self.assertEqual(c["n_required"]["half_width"], rq.half_width)
        # rooms: the vf-frontier configuration has no trial: not estimable, out of the Holm family
        e = [x for x in self.comps("controller", "final_coverage") if x["a"] == 3][0]
        self.assertIsNone(e["p"])
        self.assertIsNone(e["diff"])
        self.assertFalse(e["significant"])
        self.assertAlmostEqual(c["p_holm"], c["p"], places=12)   # a family of one estimable test

    def test_holm_within_axis_and_metric(self):
        for axis in ("map", "controller"):
            for metric in ("final_coverage", "t90_s", "rate40"):
                fam = self.comps(axis, metric)
                ps = [math.nan if c["p"] is None else c["p"] for c in fam]
                want = S.holm(ps)
                for c, w in zip(fam, want):
                    if math.isnan(w):
                        self.assertIsNone(c["p_holm"])
                    else:
                        self.assertAlmostEqual(c["p_holm"], w, places=12)
                        self.assertGreaterEqual(c["p_holm"], c["p"])

    def test_t90_policy(self):
        c = [x for x in self.comps("map", "t90_s") if x["a"] == 2][0]   # rooms/vf (5 done) vs square/vf
        a, b = self.done(2, "t90_s"), self.done(0, "t90_s")
        ar, br = a[np.isfinite(a)], b[np.isfinite(b)]
        # means over the reached trials
        self.assertEqual((c["n_a"], c["n_b"]), (ar.size, br.size))
        if ar.size and br.size:
            self.assertAlmostEqual(c["diff"], ar.mean() - br.mean(), places=9)
        # rank test over all done trials, never reached counted as +inf
        ac, bc = np.where(np.isnan(a), np.inf, a), np.where(np.isnan(b), np.inf, b)
        self.assertEqual((c["n_a_rank"], c["n_b_rank"]), (5, 12))
        self.assertEqual(c["U"], sum((x > y) + 0.5 * (x == y) for x in ac for y in bc))
        self.assertTrue(c["test"].startswith("permutation"))   # 5 trials: permutation p-value
        self.assertIn("never reached", self.md)

    def test_md_comparison_rows(self):
        c = [x for x in self.comps("controller", "rate40") if x["a"] == 1][0]
        cell = f"{c['diff']:.3f} [{c['ci_lo']:.3f}, {c['ci_hi']:.3f}]"
        self.assertRegex(self.md, r"\| square \| vf-frontier \| vf \| 10/12 \| " + re.escape(cell) + r" \|")
        self.assertIn("significant", self.md)

    def test_snapshot_of_a_running_study(self):
        # swarmex report on a running study passes a snapshot of the journal and --source STUDY.h5
        source = os.path.join(self.tmp.name, "running.h5")
        open(source + ".journal", "wb").close()
        out3 = os.path.join(self.tmp.name, "out3")
        p = run_report(self.h5, out3, "--source", source)
        self.assertEqual(p.returncode, 0, p.stderr)
        rep, md = read_report(out3)
        self.assertEqual(rep["study"]["file"], source)
        self.assertTrue(rep["study"]["snapshot"])
        self.assertIn("read from a snapshot of its journal", md)
        self.assertIn("still running or was interrupted", md)
        self.assertIn("# Study report: running.h5", md)
        self.assertEqual(rep["totals"], self.rep["totals"])

    def test_deterministic(self):
        out2 = os.path.join(self.tmp.name, "out2")
        p = run_report(self.h5, out2, "--planned-note", "resumed after a kill")
        self.assertEqual(p.returncode, 0, p.stderr)
        for name in ("report.md", "report.json", "report.html", "figures/coverage_rooms.svg",
                     "figures/distributions_square.png"):
            with open(os.path.join(self.out, name), "rb") as f1, open(os.path.join(out2, name), "rb") as f2:
                self.assertEqual(f1.read(), f2.read(), name)


SHARING_TOML = """seed = 3
trials = 10
[scenario]
robots = 10
controller = "vf-frontier"
time_limit_s = 40

[axes]
map = ["square", "caves"]
sharing = [{ mode = "none" }, { mode = "range", range_m = 3.0 }, { mode = "global" }]
"""


def sharing_configs(trials=10):
    out = []
    for m in ("square", "caves"):
        for name, attrs, level in (("none", {"sharing.mode": "'none'"}, 0.85),
                                   ("range-3m", {"sharing.mode": "'range'", "sharing.range_m": "3.0"}, 0.9),
                                   ("global", {"sharing.mode": "'global'"}, 0.95)):
            out.append(dict(label=f"{m}/10/vf-frontier/{name}", map_label=m, done=np.ones(trials, bool),
                            level=level, axis={"map": f"'{m}'", **attrs}))
    return out


class SharingStudy(unittest.TestCase):
    """An axis of inline tables: sharing shows as axis:sharing.mode / axis:sharing.range_m."""

    def pairs(self, rep, axis):
        return sorted((c["a"], c["b"]) for c in rep["comparisons"]
                      if c["axis"] == axis and c["metric"] == "final_coverage")

    def check(self, study_text):
        rep, md = report_of(self, study_text, ["map", "sharing"], sharing_configs(), 10, 41)
        # sharing: the three values within each map; map: the same sharing on both maps
        self.assertEqual(self.pairs(rep, "sharing"), [(1, 0), (2, 0), (2, 1), (4, 3), (5, 3), (5, 4)])
        self.assertEqual(self.pairs(rep, "map"), [(3, 0), (4, 1), (5, 2)])
        self.assertEqual(rep["totals"]["n_missing"], 0)
        self.assertIn("None: every planned trial is done.", md)
        self.assertIn("| caves | global | range-3m |", md)
        return rep

    def test_grouping_from_the_study_text(self):
        rep = self.check(SHARING_TOML)
        self.assertIn("product order", rep["study"]["axis_grouping"])

    def test_grouping_from_the_attributes(self):
        rep = self.check("not = [valid toml")
        self.assertIn("axis:", rep["study"]["axis_grouping"])


class RadioStudy(unittest.TestCase):
    """Values of one axis that differ only in keys the label lists after its parts."""

    def test_values_named_by_every_key_they_set(self):
        text = ('seed = 3\ntrials = 10\n[scenario]\nrobots = 10\n[axes]\nsharing = [{ mode = "range" }, '
                '{ mode = "range", max_partners = 2 }, { mode = "range", loss = 0.5 }]\n')
        configs = []
        for extra, level in (({}, 0.85), ({"sharing.max_partners": "2"}, 0.9), ({"sharing.loss": "0.5"}, 0.95)):
            tail = "".join(f"/{k}={v}" for k, v in extra.items())
            configs.append(dict(label=f"caves/10/vf-frontier/range-3m{tail}", map_label="caves",
                                done=np.ones(10, bool), level=level,
                                axis={"sharing.mode": "'range'", "sharing.range_m": "3.0", **extra}))
        rep, md = report_of(self, text, ["sharing"], configs, 10, 41)
        values = {(c["a_value"], c["b_value"]) for c in rep["comparisons"] if c["axis"] == "sharing"}
        self.assertEqual(values, {("range-3m, max_partners=2", "range-3m"), ("range-3m, loss=0.5", "range-3m"),
                                  ("range-3m, loss=0.5", "range-3m, max_partners=2")})
        self.assertIn("| - | range-3m, loss=0.5 | range-3m, max_partners=2 |", md)


class SwarmSizeStudy(ReportedStudy):
    """A robots axis: rate40's scaling exponent and the crowding per group, in the sizes' numeric order."""

    @classmethod
    def setUpClass(cls):
        text = 'seed = 5\ntrials = 12\n[axes]\nmap = ["caves", "rooms"]\nrobots = [100, 10, 1000]\n'
        configs = []
        for m in ("caves", "rooms"):
            for n, level in ((100, 0.5), (10, 0.2), (1000, 0.8 if m == "caves" else 0.4)):
                done = np.ones(12, bool)
                if n == 1000:
                    done[[1, 5]] = False
                configs.append(size_config(m, n, done, level))
        cls.report("size.h5", text, ["map", "robots"], configs, 12, seconds=41)
        assert cls.proc.returncode == 0, cls.proc.stderr

    def test_groups_in_numeric_order(self):
        groups = self.rep["swarm_size"]
        self.assertEqual([g["fixed"] for g in groups], ["caves", "rooms"])
        for g, first in zip(groups, (0, 3)):
            self.assertEqual([r["robots"] for r in g["rows"]], [10, 100, 1000])
            self.assertEqual([r["config"] for r in g["rows"]], [first + 1, first, first + 2])
            self.assertIsNone(g["rows"][0]["exponent"])
            self.assertEqual([r["exponent"]["from_robots"] for r in g["rows"][1:]], [10, 100])

    def test_numbers_from_the_done_trials(self):
        sizes = {0: 100, 1: 10, 2: 1000, 3: 100, 4: 10, 5: 1000}
        for g in self.rep["swarm_size"]:
            prev = None
            for r in g["rows"]:
                cid, n = r["config"], r["robots"]
                r40 = self.done(cid, "rate40")
                self.assertEqual(r["n_done"], r40.size)
                self.assertAlmostEqual(r["rate40"]["mean"], r40.mean(), places=12)
                self.assertAlmostEqual(r["rate40_per_robot"], r40.mean() / n, places=14)
                self.assertEqual(sizes[cid], n)
                if prev is not None:
                    want = math.log(r40.mean() / self.done(prev, "rate40").mean()) / math.log(n / sizes[prev])
                    e = r["exponent"]
                    self.assertAlmostEqual(e["value"], want, places=12)
                    self.assertLess(e["lo"], e["value"])
                    self.assertGreater(e["hi"], e["value"])
                prev = cid
        # caves rises faster from 100 to 1000 robots than rooms (0.8 against 0.4 of coverage)
        caves, rooms = self.rep["swarm_size"]
        self.assertGreater(caves["rows"][2]["exponent"]["value"], rooms["rows"][2]["exponent"]["value"])

    def test_crowding_per_robot_second(self):
        import h5py as h
        with h.File(self.h5, "r") as f:
            for g in self.rep["swarm_size"]:
                for r in g["rows"]:
                    grp = f[f"configs/{r['config']:03d}"]
                    done = grp["done"][:].astype(bool)
                    per = grp["collisions"][:][done] / (r["robots"] * grp["stop_time_s"][:][done])
                    self.assertAlmostEqual(r["collisions_per_robot_s"]["mean"], per.mean(), places=12)
                    lo, hi = r["collisions_per_robot_s"]["lo"], r["collisions_per_robot_s"]["hi"]
                    self.assertTrue(lo < per.mean() < hi)

    def test_markdown_and_figure(self):
        self.assertIn("## Swarm size", self.md)
        e = self.rep["swarm_size"][0]["rows"][1]["exponent"]
        self.assertIn(f"{e['value']:.2f} [{e['lo']:.2f}, {e['hi']:.2f}] (from 10)", self.md)
        fig = [f for f in self.rep["figures"] if f["kind"] == "swarm_size"]
        self.assertEqual(len(fig), 1)
        with open(os.path.join(self.out, fig[0]["png"]), "rb") as fh:
            self.assertEqual(fh.read(8), b"\x89PNG\r\n\x1a\n")
        self.assertIn(fig[0]["png"], self.md)

    def test_a_size_without_trials_is_passed_over(self):
        # 10, 30 (no trial done), 100 robots, one trial at 100: 100 is compared with 10, without an interval
        text = 'seed = 5\ntrials = 6\n[axes]\nrobots = [10, 30, 100]\n'
        configs = []
        for n, done in ((10, np.ones(6, bool)), (30, np.zeros(6, bool)), (100, np.eye(6, dtype=bool)[2])):
            configs.append(dict(label=f"caves/{n}/vf-frontier/none", map_label="caves", done=done, level=0.5,
                                axis={"robots": str(n)}))
        rep, md = report_of(self, text, ["robots"], configs, 6, 41)
        rows = rep["swarm_size"][0]["rows"]
        self.assertEqual([r["n_done"] for r in rows], [6, 0, 1])
        self.assertIsNone(rows[1]["exponent"]["value"])
        e = rows[2]["exponent"]
        self.assertEqual(e["from_robots"], 10)
        self.assertIsNotNone(e["value"])
        self.assertIsNone(e["lo"])
        self.assertIn("| 30 | 0 | - | - | - (from 10) | - |", md)

    def test_no_section_without_a_robots_axis(self):
        rep, md = report_of(self, SHARING_TOML, ["map", "sharing"], sharing_configs(), 10, 41)
        self.assertEqual(rep["swarm_size"], [])
        self.assertNotIn("Swarm size", md)


class DoorwayStudy(ReportedStudy):
    """The doorway counts of the configurations on a map with doorways, none for the others."""

    @classmethod
    def setUpClass(cls):
        text = 'seed = 5\ntrials = 10\n[axes]\nmap = ["caves", "rooms"]\nrobots = [10, 100]\n'
        configs = []
        for m in ("caves", "rooms"):
            for n in (10, 100):
                done = np.ones(10, bool)
                done[3] = n == 100
                rooms = dict(doorways=40, tick_s=0.1, robots=n) if m == "rooms" else {}
                configs.append(size_config(m, n, done, 0.5, **rooms))
        cls.report("doors.h5", text, ["map", "robots"], configs, 10, seconds=41)
        assert cls.proc.returncode == 0, cls.proc.stderr

    def test_only_the_maps_with_doorways(self):
        self.assertEqual([r["config"] for r in self.rep["doorways"]], [2, 3])
        self.assertEqual([r["doorways"] for r in self.rep["doorways"]], [40, 40])

    def test_numbers_from_the_done_trials(self):
        for r in self.rep["doorways"]:
            cid = r["config"]
            n = {2: 10, 3: 100}[cid]
            self.assertEqual(r["robots"], n)
            t = n * self.done(cid, "stop_time_s")  # robot-seconds
            dt = 0.1  # (physics.tick_s of these configurations)
            self.assertEqual(r["n_done"], t.size)
            want = dict(time_at_doorways_pct=100 * self.done(cid, "door_ticks") * dt / t,
                        time_stalled_at_doorways_pct=100 * self.done(cid, "door_stalls") * dt / t,
                        stalls_at_doorways_pct=100 * self.done(cid, "door_stalls") / self.done(cid, "collisions"),
                        passages_per_robot_minute=self.done(cid, "door_crossings") / (t / 60),
                        doorways_passed=self.done(cid, "doorways_passed"),
                        doorways_half=self.done(cid, "doorways_half"))
            for k, v in want.items():
                got = r[k]
                self.assertEqual(got["n"], v.size, k)
                self.assertAlmostEqual(got["mean"], v.mean(), places=12, msg=k)
                h = stats.t.ppf(0.975, v.size - 1) * v.std(ddof=1) / math.sqrt(v.size)
                self.assertAlmostEqual(got["hi"] - got["mean"], h, places=12, msg=k)

    def test_markdown(self):
        self.assertIn("## Doorways", self.md)
        r = self.rep["doorways"][1]
        x = r["passages_per_robot_minute"]
        self.assertIn(f"| {r['label']} | 40 | {r['n_done']} |", self.md)
        self.assertEqual(r["n_counted"], r["n_done"])
        self.assertIn(f"{x['mean']:.3f} [{x['lo']:.3f}, {x['hi']:.3f}]", self.md)

    def test_trials_without_the_counts_are_left_out(self):
        # an earlier build's trials, resumed into the file: doorways 0 on rows 0-2
        def clear(f):
            for k in ("doorways", "door_ticks", "door_stalls", "door_crossings", "doorways_passed", "doorways_half"):
                v = f["configs/002/" + k][:]
                v[:3] = 0
                f["configs/002/" + k][:] = v
        rep, md = self.report_edited(clear)
        r = rep["doorways"][0]
        self.assertEqual(r["config"], 2)
        self.assertEqual(r["n_counted"], r["n_done"] - 3)
        t = 10 * self.done(2, "stop_time_s")[3:]
        want = self.done(2, "door_crossings")[3:] / (t / 60)
        self.assertAlmostEqual(r["passages_per_robot_minute"]["mean"], want.mean(), places=12)
        self.assertIn(f"| {r['n_counted']} of {r['n_done']} |", md)

    def test_figure(self):
        fig = [f for f in self.rep["figures"] if f["kind"] == "doorways"]
        self.assertEqual(len(fig), 1)  # (one group, rooms: caves has no counts)
        with open(os.path.join(self.out, fig[0]["png"]), "rb") as fh:
            self.assertEqual(fh.read(8), b"\x89PNG\r\n\x1a\n")
        self.assertIn(fig[0]["png"], self.md)

    def test_a_file_without_the_doorways_passed(self):
        # (the first builds with doorway counts kept no doorways passed)
        def drop(f):
            for c in ("002", "003"):
                del f[f"configs/{c}/doorways_passed"], f[f"configs/{c}/doorways_half"]
        rows = self.report_edited(drop)[0]["doorways"]
        self.assertEqual([r["doorways_passed"]["n"] for r in rows], [0, 0])
        self.assertEqual(rows[0]["passages_per_robot_minute"]["n"], rows[0]["n_done"])

    def test_no_section_without_doorways(self):
        rep, md = report_of(self, SHARING_TOML, ["map", "sharing"], sharing_configs(), 10, 41)
        self.assertEqual(rep["doorways"], [])
        self.assertNotIn("Doorways", md)


class BadInput(unittest.TestCase):
    def test_not_a_study(self):
        with tempfile.TemporaryDirectory() as tmp:
            trial = os.path.join(tmp, "trial.h5")
            with h5py.File(trial, "w") as f:
                f.attrs["format"] = "swarmex-trial"
            p = run_report(trial, os.path.join(tmp, "o"))
            self.assertEqual(p.returncode, 2)
            self.assertIn("not a swarmex study", p.stderr)
            text = os.path.join(tmp, "x.h5")
            with open(text, "w") as fh:
                fh.write("hello")
            p = run_report(text, os.path.join(tmp, "o"))
            self.assertEqual(p.returncode, 2)
            self.assertIn("not an HDF5 file", p.stderr)
            p = run_report(os.path.join(tmp, "missing.h5"), os.path.join(tmp, "o"))
            self.assertEqual(p.returncode, 2)

    def test_no_finished_trials(self):
        with tempfile.TemporaryDirectory() as tmp:
            h5 = os.path.join(tmp, "empty.h5")
            cfg = ctrl_configs()
            for c in cfg:
                c["done"] = np.zeros(12, bool)
            write_study(h5, CTRL_TOML, ["map", "controller"], cfg, 12)
            p = run_report(h5, os.path.join(tmp, "o"))
            self.assertEqual(p.returncode, 2)
            self.assertIn("no finished trials", p.stderr)


if __name__ == "__main__":
    unittest.main()
