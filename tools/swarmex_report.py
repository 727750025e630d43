#!/usr/bin/python3
"""swarmex report: statistics and figures from a swarmex study file.

    /usr/bin/python3 tools/swarmex_report.py STUDY.h5 --out DIR [--planned-note TEXT] [--source ORIGINAL.h5]

(``swarmex report`` runs it; for a study still running it passes a snapshot
of the journal as STUDY.h5 and the study's own path as --source.)

Reads a study file (docs/hdf5-schema.md, "Study file") and writes into DIR

    report.md, report.html   the same report; the HTML has the figures inline
    report.json              the key numbers, for scripts and tests
    figures/coverage_<map>.png|svg        coverage against time, mean and 95 % band
    figures/distributions_<map>.png|svg   t90 and final coverage per configuration

Only trials with done == 1 count; a partial study (still running or
interrupted) is reported on its finished trials, with the missing counts.
Everything is deterministic given the file: configurations in id order,
fixed bootstrap seeds, figures without timestamps.

Exit status: 0 success; 2 the file is not a swarmex study (or it has no
finished trial); 1 any other failure.

Needs Debian's /usr/bin/python3 with numpy, h5py, matplotlib and scipy.
"""

from __future__ import annotations

import argparse
import base64
import html
import io
import json
import math
import os
import re
import sys
import tomllib
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import swarmex_stats as S  # noqa: E402

LEVEL = 0.95
ALPHA = 0.05
N_BOOT = 5000

STOP_NAMES = {0: "explored", 1: "settled", 2: "time_limit"}

# metrics compared between configurations: key, title, unit shown, scale from
# the file's unit to the shown one, digits, the half-width target (file units)
METRICS = [
    dict(key="final_coverage", title="final coverage", unit="pp", shown="%", scale=100.0, digits=3,
         target_label="1 pp", target=0.01, target_text="1 pp (0.01 of coverage)"),
    dict(key="t90_s", title="t90", unit="s", shown="s", scale=1.0, digits=1,
         target_label="5 s", target=5.0, target_text="5 s"),
    dict(key="rate40", title="rate40", unit="pp/s", shown="pp/s", scale=1.0, digits=3,
         target_label="0.025 pp/s", target=0.025, target_text="0.025 pp/s (1 pp of coverage over the 40 s window)"),
]


class StudyError(Exception):
    """The input is not a usable swarmex study (exit status 2)."""


# --------------------------------------------------------------------------
# reading


@dataclass
class Config:
    id: int
    group: str
    label: str
    map_label: str
    planned: int
    seconds: int
    axis_attrs: dict          # "sharing.mode" -> "'range'" (TOML text as stored)
    time_limit_s: float
    tick_s: float = 0.05      # physics.tick_s
    robots: int = 10          # robots
    data: dict = field(default_factory=dict)   # done rows only
    coverage: Optional[np.ndarray] = None      # [done, seconds]
    n_done: int = 0

    @property
    def n_missing(self) -> int:
        return self.planned - self.n_done

    @property
    def short(self) -> str:
        """The label without its map part."""
        p = self.map_label + "/"
        return self.label[len(p):] if self.label.startswith(p) else self.label


@dataclass
class Study:
    path: str
    attrs: dict
    axes: list
    study_text: str
    configs: list
    axis_values: dict = field(default_factory=dict)   # axis -> [config.id -> pick index]
    axis_display: dict = field(default_factory=dict)  # axis -> {config id: text}
    axis_grouping: str = ""
    shard: str = "0/1"


def _s(v) -> str:
    if isinstance(v, bytes):
        return v.decode("utf-8", "replace")
    if isinstance(v, np.ndarray) and v.shape == ():
        return _s(v[()])
    return str(v)


def _i(v) -> int:
    return int(np.asarray(v).ravel()[0])


def _toml_plain(text: str) -> str:
    """A stored TOML value as plain text: 'caves' -> caves, 10 -> 10."""
    t = text.strip()
    if len(t) >= 2 and t[0] == t[-1] and t[0] in "'\"":
        return t[1:-1]
    return t


FLOAT_FIELDS = ["final_coverage", "t50_s", "t90_s", "t99_s", "rate40", "settle_time_s", "stop_time_s"]
INT_FIELDS = ["collisions", "bumps", "control_steps", "messages", "bytes",
              "doorways", "door_ticks", "door_stalls", "door_crossings", "doorways_passed", "doorways_half"]
REQUIRED = ["done", "final_coverage", "t90_s", "rate40", "settle_time_s", "stop_reason", "coverage"]


def _open_h5(path):
    import h5py
    try:
        return h5py.File(path, "r", locking=False)
    except (TypeError, ValueError):  # h5py or HDF5 without the locking option
        return h5py.File(path, "r")


def load_study(path: str) -> Study:
    import h5py
    if not os.path.exists(path):
        raise StudyError(f"{path}: no such file")
    if not h5py.is_hdf5(path):
        raise StudyError(f"{path}: not an HDF5 file, so not a swarmex study")
    try:
        f = _open_h5(path)
    except OSError as e:
        raise StudyError(f"{path}: cannot open as HDF5 ({e})")
    with f:
        fmt = _s(f.attrs.get("format", ""))
        if fmt != "swarmex-study":
            what = "a trial file (swarmex run --out)" if fmt == "swarmex-trial" else \
                f"format '{fmt}'" if fmt else "no 'format' attribute"
            raise StudyError(f"{path}: not a swarmex study ({what}); "
                             "swarmex report needs a file from swarmex study or swarmex merge")
        if "configs" not in f:
            raise StudyError(f"{path}: a swarmex study without /configs")
        attrs = {}
        for k, v in f.attrs.items():
            try:
                attrs[k] = _s(v) if isinstance(v, (bytes, str)) else np.asarray(v).ravel()[0].item()
            except (IndexError, TypeError, ValueError):
                attrs[k] = _s(v)
        axes = [a for a in _s(f["axes"][()]).split("\n") if a.strip()] if "axes" in f else []
        study_text = _s(f["study"][()]) if "study" in f else ""
        configs = []
        # a shard file holds only its slice; merging, not resuming, completes it
        shard = _s(f["provenance"].attrs.get("shard", "0/1")) if "provenance" in f else "0/1"
        for name, g in f["configs"].items():
            if not isinstance(g, h5py.Group):
                continue
            missing = [k for k in REQUIRED if k not in g]
            if missing:
                raise StudyError(f"{path}: /configs/{name} lacks {', '.join(missing)}; not a swarmex study "
                                 "of this format version")
            ga = g.attrs
            done = g["done"][:] == 1
            seconds = _i(ga["seconds"]) if "seconds" in ga else int(g["coverage"].shape[1])
            limit = float(seconds - 1)
            tick, robots = 0.05, 10
            if "scenario" in g:
                try:
                    scenario = tomllib.loads(_s(g["scenario"][()]))
                    limit = float(scenario.get("time_limit_s", limit))
                    tick = float(scenario.get("physics", {}).get("tick_s", tick))
                    robots = int(scenario.get("robots", robots))
                except (tomllib.TOMLDecodeError, TypeError, ValueError, AttributeError):
                    pass
            c = Config(
                id=_i(ga["id"]) if "id" in ga else int(name),
                group=name,
                label=_s(ga.get("label", name)),
                map_label=_s(ga.get("map_label", "map")),
                planned=_i(ga["trials_planned"]) if "trials_planned" in ga else int(done.size),
                seconds=seconds,
                axis_attrs={k[5:]: _s(v) for k, v in ga.items() if k.startswith("axis:")},
                time_limit_s=limit,
                tick_s=tick,
                robots=robots,
            )
            for k in FLOAT_FIELDS + INT_FIELDS + ["stop_reason"]:
                if k in g:
                    c.data[k] = g[k][:][done]
            c.coverage = g["coverage"][:][done, :] if done.any() else np.zeros((0, seconds))
            c.n_done = int(done.sum())
            configs.append(c)
    configs.sort(key=lambda c: c.id)
    if not configs:
        raise StudyError(f"{path}: a swarmex study with no configurations")
    st = Study(path=path, attrs=attrs, axes=axes, study_text=study_text, configs=configs, shard=shard)
    if sum(c.n_done for c in configs) == 0:
        raise StudyError(f"{path}: no finished trials yet (0 of {sum(c.planned for c in configs)} done); "
                         "nothing to report")
    resolve_axes(st)
    return st


# --------------------------------------------------------------------------
# axes: which configurations differ only on one axis


def _flatten_axes(t: dict, prefix: str = "") -> dict:
    out = {}
    for k, v in t.items():
        name = prefix + k
        if isinstance(v, dict):
            out.update(_flatten_axes(v, name + "."))
        elif isinstance(v, list):
            out[name] = v
    return out


LABEL_PART = {"map": 0, "robots": 1, "controller": 2, "sharing": 3, "sharing.mode": 3, "sharing.range_m": 3}
# the keys a label's first parts show (engine/study.cpp); an axis' other keys follow as KEY=VALUE
IN_LABEL = {"map", "robots", "controller", "sharing.mode", "sharing.range_m"}


def _own_attrs(c: Config, axis: str) -> tuple:
    """The configuration's axis:* attributes that belong to ``axis`` by name (the axis or under it)."""
    return tuple(sorted((k, v) for k, v in c.axis_attrs.items() if k == axis or k.startswith(axis + ".")))


def _decoding_agrees(st: Study, counts: list) -> bool:
    """Whether the mixed-radix decoding gives, per axis and value, one set of that axis' attributes."""
    for ai, a in enumerate(st.axes):
        stride = int(np.prod(counts[ai + 1:])) if ai + 1 < len(counts) else 1
        seen = {}
        for c in st.configs:
            own = _own_attrs(c, a)
            if own and seen.setdefault((c.id // stride) % counts[ai], own) != own:
                return False
    return True


def resolve_axes(st: Study) -> None:
    """Finds, per swept axis, each configuration's value (an index) and its display text.

    Primary: the study text's [axes] gives the number of values of each axis;
    configuration ids are the product in /axes order, last axis fastest, so
    an id decodes to one value index per axis (mixed radix). Fallback (the
    study text unreadable or inconsistent): the configuration's axis:KEY
    attributes, KEY equal to the axis or under it (sharing -> sharing.mode,
    sharing.range_m).
    """
    ids = [c.id for c in st.configs]
    counts = None
    try:
        flat = _flatten_axes(tomllib.loads(st.study_text).get("axes", {}))
        if st.axes and all(a in flat for a in st.axes):
            counts = [len(flat[a]) for a in st.axes]
            total = int(np.prod(counts))
            if total != int(st.attrs.get("configs", len(ids))) or sorted(ids) != list(range(total)):
                counts = None
    except (tomllib.TOMLDecodeError, AttributeError, TypeError):
        counts = None
    if counts is not None and not _decoding_agrees(st, counts):
        counts = None

    if counts is not None:
        st.axis_grouping = "configuration ids decoded in the product order of the study's [axes]"
        for ai, a in enumerate(st.axes):
            stride = int(np.prod(counts[ai + 1:])) if ai + 1 < len(counts) else 1
            st.axis_values[a] = {c.id: (c.id // stride) % counts[ai] for c in st.configs}
    else:
        st.axis_grouping = "the configurations' axis:* attributes (study text unusable)"
        for a in st.axes:
            seen = {}
            vals = {}
            for c in st.configs:
                vals[c.id] = seen.setdefault(_own_attrs(c, a), len(seen))
            st.axis_values[a] = vals

    for a in st.axes:
        disp = {}
        for c in st.configs:
            parts = c.label.split("/")
            text = None
            if a in LABEL_PART and len(parts) > LABEL_PART[a]:
                text = parts[LABEL_PART[a]]
                # other keys of the same table (sharing = [{ mode = "range", loss = 0.5 }])
                more = [f"{k[len(a) + 1:]}={_toml_plain(v)}" for k, v in _own_attrs(c, a)
                        if k.startswith(a + ".") and k not in IN_LABEL]
                if more:
                    text = ", ".join([text] + more)
            else:
                hit = [p for p in parts if p.startswith(a + "=")]
                if hit:
                    text = hit[0][len(a) + 1:]
            if text is None:
                own = [(k, v) for k, v in sorted(c.axis_attrs.items()) if k == a or k.startswith(a + ".")]
                text = ", ".join(_toml_plain(v) if k == a else f"{k[len(a) + 1:]}={_toml_plain(v)}"
                                 for k, v in own) or f"#{st.axis_values[a][c.id]}"
            disp[c.id] = text
        st.axis_display[a] = disp


def axis_groups(st: Study, axis: str):
    """Groups of configurations equal on every axis but ``axis``, sorted by that axis' value."""
    others = [a for a in st.axes if a != axis]
    groups = {}
    for c in st.configs:
        key = tuple(st.axis_values[o][c.id] for o in others)
        groups.setdefault(key, []).append(c)
    out = []
    for key in sorted(groups):
        members = sorted(groups[key], key=lambda c: (st.axis_values[axis][c.id], c.id))
        fixed = " / ".join(st.axis_display[o][members[0].id] for o in others) or "-"
        out.append((fixed, members))
    return others, out


# --------------------------------------------------------------------------
# statistics per configuration and per comparison


def _nan_none(v):
    if v is None:
        return None
    if isinstance(v, (float, np.floating)):
        v = float(v)
        return v if math.isfinite(v) else None
    if isinstance(v, (np.integer,)):
        return int(v)
    return v


def coverage_times(last: int) -> list:
    """The seconds at which the report gives coverage: a quarter, half and all of the run."""
    return sorted({max(0, round(last / 4)), max(0, round(last / 2)), last})


def config_stats(c: Config) -> dict:
    d = c.data
    fc = S.mean_ci(d["final_coverage"], LEVEL)
    t90 = S.mean_ci(d["t90_s"], LEVEL)
    r40 = S.mean_ci(d["rate40"], LEVEL)
    sr = d["stop_reason"]
    settle = d["settle_time_s"]
    settled = np.isfinite(settle)
    stc = S.mean_ci(settle, LEVEL)
    # coverage at a quarter, half and all of the run, and averaged over it
    # (the area under the curve over the time): unlike rate40 they do not
    # mistake a swarm that starts spread out, and so sees more at t = 0, for
    # a slow one
    last = c.coverage.shape[1] - 1
    at = {}
    for t in coverage_times(last):
        r = S.mean_ci(100.0 * c.coverage[:, t], LEVEL)
        at[str(t)] = dict(mean=r.mean, lo=r.lo, hi=r.hi, n=r.n)
    cov = c.coverage
    mean_cov = (cov.sum(axis=1) - 0.5 * (cov[:, 0] + cov[:, -1])) / last if last > 0 else cov[:, 0]  # (trapezoids)
    mc = S.mean_ci(100.0 * mean_cov, LEVEL)
    return dict(
        id=c.id, group=c.group, label=c.label, map_label=c.map_label, short_label=c.short,
        axis={k: _toml_plain(v) for k, v in sorted(c.axis_attrs.items())},
        n_planned=c.planned, n_done=c.n_done, n_missing=c.n_missing,
        time_limit_s=c.time_limit_s,
        final_coverage=dict(mean=fc.mean, lo=fc.lo, hi=fc.hi, n=fc.n),
        t90_s=dict(mean=t90.mean, lo=t90.lo, hi=t90.hi, n_reached=t90.n, n=c.n_done),
        rate40=dict(mean=r40.mean, lo=r40.lo, hi=r40.hi, n=r40.n),
        coverage_at_s=at,
        mean_coverage=dict(mean=mc.mean, lo=mc.lo, hi=mc.hi, n=mc.n),
        stop_reasons={name: int((sr == k).sum()) for k, name in STOP_NAMES.items()},
        settled=dict(n=int(settled.sum()), fraction=(settled.sum() / c.n_done) if c.n_done else math.nan,
                     mean_settle_time_s=stc.mean, lo=stc.lo, hi=stc.hi),
    )


def metric_samples(c: Config, key: str):
    """(values for means, values for rank tests) of one metric over the done trials.

    t90: means over the trials that reached 90 %; rank tests with "never
    reached" censored at +inf (later than the time limit, worse than any
    reached time). Other metrics: the same array for both.
    """
    v = c.data[key]
    if key == "t90_s":
        return v[np.isfinite(v)], S.censor_never_reached(v)
    return v, v


def compare(st: Study, n_boot: int = N_BOOT) -> list:
    """Every pairwise comparison, per axis and metric, with Holm over each (axis, metric) family."""
    out = []
    for ai, axis in enumerate(st.axes):
        others, groups = axis_groups(st, axis)
        for mi, m in enumerate(METRICS):
            family = []
            for fixed, members in groups:
                for j in range(len(members)):
                    for i in range(j):
                        b, a = members[i], members[j]   # a: the later value, b: the earlier (baseline)
                        am, ar = metric_samples(a, m["key"])
                        bm, br = metric_samples(b, m["key"])
                        seed = [S.BOOTSTRAP_SEED, mi, a.id, b.id]
                        diff, lo, hi = S.bootstrap_diff_ci(am, bm, n_boot=n_boot, level=LEVEL, seed=seed)
                        mw = S.mann_whitney(ar, br)
                        cd = S.cliffs_delta(ar, br)
                        rq = S.required_n(am, bm, level=LEVEL, half_width=m["target"])
                        family.append(dict(
                            axis=axis, metric=m["key"], fixed=fixed, held_axes=others,
                            a=a.id, b=b.id, a_label=a.label, b_label=b.label,
                            a_value=st.axis_display[axis][a.id], b_value=st.axis_display[axis][b.id],
                            n_a=int(np.size(am)), n_b=int(np.size(bm)),
                            n_a_rank=int(np.size(ar)), n_b_rank=int(np.size(br)),
                            diff=diff, ci_lo=lo, ci_hi=hi, U=mw.u, p=mw.p,
                            test=S.mann_whitney_method(int(np.size(ar)), int(np.size(br))),
                            delta=cd.delta, magnitude=cd.magnitude,
                            n_required=dict(ci_excludes_zero=rq.exclude_zero, half_width=rq.half_width,
                                            half_width_target=m["target"]),
                            bootstrap_seed=seed))
            ph = S.holm([c["p"] for c in family])
            for c, p in zip(family, ph):
                c["p_holm"] = p
                c["significant"] = bool(not math.isnan(p) and p < ALPHA)
            out.extend(family)
    return out


def robots_of(c: Config) -> int:
    return int(float(_toml_plain(c.axis_attrs["robots"])))


def size_scaling(st: Study, n_boot: int = N_BOOT) -> list:
    """How rate40 and crowding change with swarm size, for every group of
    configurations equal on every axis but ``robots`` (none without that axis).

    Per configuration: rate40 and its share a robot, and collisions (stalled
    moves, counted per robot and tick) per robot-second of the trial; from the
    next smaller size of the group on, the scaling exponent of rate40 with its
    bootstrap interval (seed [base, 100, this id, that id]).
    """
    if "robots" not in st.axes:
        return []
    out = []
    for fixed, members in axis_groups(st, "robots")[1]:
        members = sorted(members, key=lambda c: (robots_of(c), c.id))
        if len({robots_of(c) for c in members}) < 2:
            continue
        rows = []
        prev = None
        for c in members:
            n = robots_of(c)
            r40 = c.data["rate40"]
            r = S.mean_ci(r40, LEVEL)
            if "collisions" in c.data and "stop_time_s" in c.data:
                crowd = S.mean_ci(c.data["collisions"] / (n * c.data["stop_time_s"]), LEVEL)
            else:  # (a file written before they were kept)
                crowd = S.mean_ci([], LEVEL)
            row = dict(config=c.id, label=c.label, robots=n, n_done=c.n_done,
                       rate40=dict(mean=r.mean, lo=r.lo, hi=r.hi, n=r.n),
                       rate40_per_robot=r.mean / n,
                       collisions_per_robot_s=dict(mean=crowd.mean, lo=crowd.lo, hi=crowd.hi, n=crowd.n),
                       exponent=None)
            if prev is not None:
                seed = [S.BOOTSTRAP_SEED, 100, c.id, prev.id]
                k, lo, hi = S.scaling_exponent_ci(r40, prev.data["rate40"], n, robots_of(prev), n_boot=n_boot,
                                                  level=LEVEL, seed=seed)
                row["exponent"] = dict(value=k, lo=lo, hi=hi, from_robots=robots_of(prev), bootstrap_seed=seed)
            rows.append(row)
            if r.n > 0:  # (the next size is compared with the last one that has trials)
                prev = c
        out.append(dict(fixed=fixed, rows=rows))
    return out


def doorway_stats(st: Study) -> list:
    """Crowding at the doorways, for every configuration whose map has known
    doorways (the rooms generator's; none in files of earlier builds).

    Per trial, with N robots, simulated time T and tick dt: the share of the
    robot-time spent at a doorway, door_ticks dt / (N T), and stalled at one,
    door_stalls dt / (N T); the share of the swarm's stalls that happened at a
    doorway, door_stalls / collisions (trials without stalls left out); and
    the passages a robot-minute, door_crossings / (N T / 60); the doorways
    passed, and the fewest doorways that carry half the passages (over the
    trials that have these two counts). Mean and t interval over the trials
    that have the counts (n_counted of n_done).
    """
    out = []
    for c in st.configs:
        doors = c.data.get("doorways")
        if doors is None:
            continue
        keep = doors > 0  # (trials an earlier build ran, resumed or merged into this file, lack the counts)
        if not keep.any():
            continue
        robot_s = c.robots * c.data["stop_time_s"][keep]
        coll = c.data["collisions"][keep].astype(float)
        stalls = c.data["door_stalls"][keep].astype(float)
        share = np.where(coll > 0, stalls / np.where(coll > 0, coll, 1.0), np.nan)

        def ci(x):
            r = S.mean_ci(x, LEVEL)
            return dict(mean=r.mean, lo=r.lo, hi=r.hi, n=r.n)

        # (a trial with passages but no doorway passed predates those two counts)
        passed = c.data.get("doorways_passed", np.zeros_like(doors))
        half = c.data.get("doorways_half", np.zeros_like(doors))
        spread = keep & ~((c.data["door_crossings"] > 0) & (passed == 0))
        out.append(dict(config=c.id, label=c.label, doorways=int(doors[keep][0]), robots=c.robots,
                        n_done=c.n_done, n_counted=int(keep.sum()),
                        time_at_doorways_pct=ci(100.0 * c.data["door_ticks"][keep] * c.tick_s / robot_s),
                        time_stalled_at_doorways_pct=ci(100.0 * stalls * c.tick_s / robot_s),
                        stalls_at_doorways_pct=ci(100.0 * share),
                        passages_per_robot_minute=ci(c.data["door_crossings"][keep] / (robot_s / 60.0)),
                        doorways_passed=ci(passed[spread]), doorways_half=ci(half[spread])))
    return out


# --------------------------------------------------------------------------
# figures

OKABE_ITO = ["#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000", "#F0E442"]
MARKERS = ["o", "s", "^", "D", "v", "P", "X", "*"]
DASHES = ["-", "--", ":", "-.", (0, (5, 1, 1, 1, 1, 1)), (0, (8, 2)), (0, (1, 3)), (0, (3, 1, 3, 3))]


def _mpl():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    matplotlib.rcParams.update({
        "font.size": 9.5, "axes.titlesize": 10.5, "axes.labelsize": 10, "legend.fontsize": 9,
        "xtick.labelsize": 9, "ytick.labelsize": 9, "lines.linewidth": 1.8,
        "axes.grid": True, "grid.alpha": 0.3, "grid.linewidth": 0.6,
        "svg.hashsalt": "swarmex-report", "svg.fonttype": "path",
        "font.family": "DejaVu Sans", "savefig.dpi": 200, "figure.dpi": 100,
    })
    return plt


def _styles(st: Study, members: list):
    """(colour, line style, marker, colour index, colours) per configuration of one figure.

    With two or more axes varying inside the figure, the last of them (if it
    has at most 8 values) sets the line style and the others the colour and
    marker (so the figure reads in grey print too); otherwise each curve gets
    its own colour, line style and marker.
    """
    varying = [a for a in st.axes if len({st.axis_values[a][c.id] for c in members}) > 1]
    out = {}
    if len(varying) >= 2 and len({st.axis_values[varying[-1]][c.id] for c in members}) <= len(DASHES):
        last = varying[-1]
        rest = varying[:-1]
        colour_keys = sorted({tuple(st.axis_values[a][c.id] for a in rest) for c in members})
        style_keys = sorted({st.axis_values[last][c.id] for c in members})
        for c in members:
            ci = colour_keys.index(tuple(st.axis_values[a][c.id] for a in rest))
            si = style_keys.index(st.axis_values[last][c.id])
            out[c.id] = (_colour(ci), DASHES[si], MARKERS[ci % len(MARKERS)], ci, len(colour_keys))
    else:
        for k, c in enumerate(members):
            out[c.id] = (_colour(k), DASHES[k % len(DASHES)], MARKERS[k % len(MARKERS)], k, len(members))
    return out


def _colour(k: int):
    if k < len(OKABE_ITO):
        return OKABE_ITO[k]
    import matplotlib
    return matplotlib.colormaps["tab20"](k % 20)


def _save(fig, outdir: str, stem: str) -> dict:
    os.makedirs(os.path.join(outdir, "figures"), exist_ok=True)
    png = os.path.join("figures", stem + ".png")
    svg = os.path.join("figures", stem + ".svg")
    fig.savefig(os.path.join(outdir, png), format="png", metadata={"Software": None})
    fig.savefig(os.path.join(outdir, svg), format="svg", metadata={"Date": None, "Creator": None})
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, metadata={"Software": None})
    import matplotlib.pyplot as plt
    plt.close(fig)
    return dict(png=png, svg=svg, inline_png=base64.b64encode(buf.getvalue()).decode("ascii"))


def _safe(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name).strip("._") or "map"


def maps_of(st: Study):
    """[(map_label, file stem, configurations)] in order of first configuration id."""
    order = []
    for c in st.configs:
        if c.map_label not in order:
            order.append(c.map_label)
    stems = {}
    out = []
    for m in order:
        s = _safe(m)
        if s in stems.values():
            s = f"{s}_{len(stems)}"
        stems[m] = s
        out.append((m, s, [c for c in st.configs if c.map_label == m]))
    return out


def coverage_figure(st: Study, map_label: str, members: list, outdir: str, stem: str) -> dict:
    plt = _mpl()
    names = {c.id: _legend_name(st, c) for c in members}
    longest = max(len(n) for n in names.values()) + 14
    ncol = 2 if len(members) > 3 and longest <= 44 else 1
    rows = -(-len(members) // ncol)
    # (wide enough for the legend's longest line, about 0.08 in a character)
    width = max(7.0, 0.08 * longest * ncol + 1.0)
    fig, ax = plt.subplots(figsize=(width, 3.9 + 0.2 * rows), layout="constrained")
    styles = _styles(st, members)
    curves = []
    tmax = 0
    t_busy = 0.0   # the last second at which some mean curve is still 0.2 pp or more from its end value
    for c in members:
        if c.n_done == 0:
            curves.append((c, None))
            continue
        cov = c.coverage * 100.0
        t = np.arange(cov.shape[1], dtype=float)
        tmax = max(tmax, t[-1])
        m, lo, hi = S.mean_ci_columns(cov, LEVEL)
        moving = np.flatnonzero(np.abs(m - m[-1]) >= 0.2)
        t_busy = max(t_busy, float(t[moving[-1] + 1]) if moving.size and moving[-1] + 1 < t.size else t[-1])
        curves.append((c, (t, m, lo, hi)))
    xmax = tmax if tmax > 0 else 1
    if tmax > 0 and t_busy * 1.15 < 0.75 * tmax:
        step = 10 if t_busy < 100 else 50 if t_busy < 500 else 100
        xmax = min(tmax, step * math.ceil(t_busy * 1.15 / step))
    every = max(1, int(round(xmax / 8)))   # about 8 markers across the shown range, staggered per colour
    for c, curve in curves:
        col, ls, mk, ci, nc = styles[c.id]
        if curve is None:
            ax.plot([], [], color=col, linestyle=ls, marker=mk, markersize=5, label=f"{names[c.id]} (no trials done)")
            continue
        t, m, lo, hi = curve
        ax.plot(t, m, color=col, linestyle=ls, marker=mk, markersize=5, markevery=(int(every * ci / nc), every),
                label=f"{names[c.id]} (n={c.n_done})")
        if c.n_done > 1:
            ax.fill_between(t, np.clip(lo, 0, 100), np.clip(hi, 0, 100), color=col, alpha=0.18, linewidth=0)
    ax.set_xlim(0, xmax)
    ax.set_ylim(0, 101)
    if xmax < tmax:
        ax.set_xlabel(f"time (s); every mean curve stays within 0.2 pp of its end value from {xmax:g} s "
                      f"to the {tmax:g} s limit")
    else:
        ax.set_xlabel("time (s)")
    ax.set_ylabel("coverage (% of reachable free cells)")
    ax.set_title(f"Coverage against time, map {map_label}: mean and 95% confidence band")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), frameon=False, ncols=ncol,
              handlelength=3.2, title=_legend_title(st, members), title_fontsize=9)
    return _save(fig, outdir, f"coverage_{stem}")


def _two_panels_with_legend(entries: int):
    """A figure of two panels side by side over a strip that holds their legend
    (long group names do not fit inside a panel)."""
    plt = _mpl()
    fig, axes = plt.subplot_mosaic([["a", "b"], ["legend", "legend"]], figsize=(7.6, 3.4 + 0.2 * entries),
                                   layout="constrained",
                                   gridspec_kw=dict(height_ratios=[3.4, 0.2 * entries + 0.1]))
    axes["legend"].axis("off")
    return fig, axes["a"], axes["b"], axes["legend"]


def _legend_into(strip, ax) -> None:
    handles, labels = ax.get_legend_handles_labels()
    strip.legend(handles, labels, loc="center", fontsize=7, frameon=False)


def size_figure(scaling: list, outdir: str) -> dict:
    """rate40 and collisions per robot-second against swarm size, one line per group."""
    fig, ax, bx, strip = _two_panels_with_legend(len(scaling) + 1)
    for k, g in enumerate(scaling):
        rows = [r for r in g["rows"] if r["n_done"] > 0]
        n = np.array([r["robots"] for r in rows], float)
        style = dict(color=_colour(k), marker=MARKERS[k % len(MARKERS)], linestyle=DASHES[k % len(DASHES)],
                     capsize=2.5, label="every configuration" if g["fixed"] == "-" else g["fixed"])
        for axis, key in ((ax, "rate40"), (bx, "collisions_per_robot_s")):
            if not any(math.isfinite(r[key]["mean"]) for r in rows):
                continue  # (no collisions kept in the file)
            m = np.array([r[key]["mean"] for r in rows], float)
            lo = np.array([r[key]["lo"] for r in rows], float)
            hi = np.array([r[key]["hi"] for r in rows], float)
            err = np.vstack([np.nan_to_num(m - lo), np.nan_to_num(hi - m)])
            axis.errorbar(n, m, yerr=err, **style)
        if k == 0 and len(rows) >= 2 and rows[0]["rate40"]["mean"] > 0:
            ref = rows[0]["rate40"]["mean"] * n / n[0]
            ax.plot(n, ref, color="0.55", linestyle=(0, (1, 2)), linewidth=1.2,
                    label="in proportion to robots" + (f" (from {g['fixed']})" if len(scaling) > 1 else ""))
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("robots")
    ax.set_ylabel("rate40 (pp/s)")
    bx.set_xscale("log")
    bx.set_xlabel("robots")
    bx.set_ylabel("collisions per robot-second")
    bx.set_ylim(bottom=0)
    _legend_into(strip, ax)
    return _save(fig, outdir, "swarm_size")


def doorway_figure(st: Study, doorways: list, outdir: str) -> Optional[dict]:
    """Passages a robot-minute and robot-time stalled at doorways against swarm
    size, one line per group of configurations that differ only in robots
    (None without a robots axis or two sizes with counts in a group)."""
    if "robots" not in st.axes:
        return None
    by_id = {r["config"]: r for r in doorways}
    groups = []
    for fixed, members in axis_groups(st, "robots")[1]:
        rows = sorted((by_id[c.id] for c in members if c.id in by_id), key=lambda r: (r["robots"], r["config"]))
        if len({r["robots"] for r in rows}) >= 2:
            groups.append((fixed, rows))
    if not groups:
        return None
    fig, ax, bx, strip = _two_panels_with_legend(len(groups))
    for k, (fixed, rows) in enumerate(groups):
        n = np.array([r["robots"] for r in rows], float)
        style = dict(color=_colour(k), marker=MARKERS[k % len(MARKERS)], linestyle=DASHES[k % len(DASHES)],
                     capsize=2.5, label="every configuration" if fixed == "-" else fixed)
        for axis, key in ((ax, "passages_per_robot_minute"), (bx, "time_stalled_at_doorways_pct")):
            m = np.array([r[key]["mean"] for r in rows], float)
            err = np.vstack([np.nan_to_num(m - np.array([r[key]["lo"] for r in rows], float)),
                             np.nan_to_num(np.array([r[key]["hi"] for r in rows], float) - m)])
            axis.errorbar(n, m, yerr=err, **style)
    for axis, label in ((ax, "passages a robot-minute"), (bx, "robot-time stalled at doorways (%)")):
        axis.set_xscale("log")
        axis.set_xlabel("robots")
        axis.set_ylabel(label)
        axis.set_ylim(bottom=0)
    _legend_into(strip, ax)
    return _save(fig, outdir, "doorways")


def _legend_name(st: Study, c: Config) -> str:
    """The label without its map part and without the key= of extra axes (the legend title names them)."""
    extra = [a for a in st.axes if a not in LABEL_PART]
    parts = c.short.split("/")
    for i, p in enumerate(parts):
        for a in extra:
            if p.startswith(a + "="):
                parts[i] = p[len(a) + 1:]
    return "/".join(parts)


def _legend_title(st: Study, members: list) -> str:
    parts = ["robots", "controller", "sharing"] + [a for a in st.axes if a not in LABEL_PART]
    return "configuration (" + "/".join(parts) + ")"


def _data_range(arrays, lo_bound, hi_bound, min_span):
    """x limits around all values, padded by 5 %, at least ``min_span`` wide, within the bounds."""
    vals = np.concatenate([v for v in arrays if v.size] or [np.array([lo_bound, hi_bound])])
    lo, hi = float(vals.min()), float(vals.max())
    if hi - lo < min_span:
        mid = (hi + lo) / 2
        lo, hi = mid - min_span / 2, mid + min_span / 2
    pad = 0.05 * (hi - lo)
    lo, hi = lo - pad, hi + pad
    if lo < lo_bound:
        lo, hi = lo_bound, max(hi, lo_bound + min_span)
    if hi > hi_bound:
        lo, hi = min(lo, hi_bound - min_span), hi_bound
    return lo, hi


def distribution_figure(st: Study, map_label: str, members: list, outdir: str, stem: str) -> dict:
    """Horizontal box plots of t90 (reached trials) and final coverage, one row per configuration."""
    plt = _mpl()
    k = len(members)
    # (wide enough for the longest configuration name beside the rows)
    width = max(7.0, 5.0 + 0.075 * max(len(c.short) for c in members))
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(width, 1.3 + 0.5 * k), sharey=True, layout="constrained")
    pos = np.arange(k)[::-1] + 1.0   # first configuration on top
    box = dict(vert=False, widths=0.6, patch_artist=True, showmeans=True,
               medianprops=dict(color="black", linewidth=1.6),
               meanprops=dict(marker="D", markerfacecolor="white", markeredgecolor="black", markersize=4.5),
               flierprops=dict(marker="o", markersize=3, markerfacecolor="none", alpha=0.6),
               boxprops=dict(facecolor="#cfe3f3", linewidth=1.0), whiskerprops=dict(linewidth=1.0),
               capprops=dict(linewidth=1.0))
    t90 = [c.data["t90_s"][np.isfinite(c.data["t90_s"])] for c in members]
    limit = max(c.time_limit_s for c in members)
    have = [i for i, v in enumerate(t90) if v.size]
    if have:
        a1.boxplot([t90[i] for i in have], positions=pos[have], **box)
    for i, c in enumerate(members):
        if not t90[i].size:
            txt = "no trials done" if c.n_done == 0 else "none reached 90%"
            a1.text(0.5, pos[i], txt, transform=a1.get_yaxis_transform(), va="center", ha="center", fontsize=9,
                    color="#444444")
    a1.set_xlim(*_data_range(t90, 0.0, limit, 5.0))
    a1.set_xlabel("t90: time to 90% coverage (s)")
    a1.set_title("t90 of the trials that reached 90%", fontsize=10)
    fc = [c.data["final_coverage"] * 100.0 for c in members]
    have = [i for i, v in enumerate(fc) if v.size]
    if have:
        a2.boxplot([fc[i] for i in have], positions=pos[have], **box)
    for i, c in enumerate(members):
        if c.n_done == 0:
            a2.text(0.5, pos[i], "no trials done", transform=a2.get_yaxis_transform(), va="center",
                    ha="center", fontsize=9, color="#444444")
    lo, hi = _data_range(fc, 0.0, 100.5, 1.0)
    a2.set_xlim(lo, hi)
    a2.set_xticks([t for t in a2.get_xticks() if lo <= t <= 100.0])
    a2.set_xlabel("final coverage (%)")
    a2.set_title("final coverage, all done trials", fontsize=10)
    for ax, vals in ((a1, t90), (a2, fc)):
        for i, v in enumerate(vals):
            if 0 < v.size < 20:
                ax.plot(v, np.full(v.size, pos[i] + 0.22), linestyle="none", marker="o", markersize=3.5,
                        color="#D55E00", zorder=3)
    a1.set_yticks(pos, [f"{c.short}\nt90 reached {t90[i].size}/{c.n_done}" for i, c in enumerate(members)])
    a1.set_ylim(0.4, k + 0.6)
    a1.grid(axis="y", visible=False)
    a2.grid(axis="y", visible=False)
    fig.suptitle(f"Map {map_label}. Box: quartiles; line: median; \u25c7: mean; "
                 "orange dots: each trial where fewer than 20", fontsize=10)
    return _save(fig, outdir, f"distributions_{stem}")


# --------------------------------------------------------------------------
# document: a list of blocks rendered as Markdown and as HTML


def fnum(v, digits=2):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    return f"{v:.{digits}f}"


def fci(mean, lo, hi, digits=2, scale=1.0):
    if mean is None or not math.isfinite(mean):
        return "-"
    if lo is None or not math.isfinite(lo):
        return f"{mean * scale:.{digits}f}"
    return f"{mean * scale:.{digits}f} [{lo * scale:.{digits}f}, {hi * scale:.{digits}f}]"


def fp(p):
    if p is None or not math.isfinite(p):
        return "-"
    if p == 0:
        return "<1e-300"
    return f"{p:.1e}" if p < 0.001 else f"{p:.3f}"


def fu(u):
    if u is None or not math.isfinite(u):
        return "-"
    return f"{int(u)}" if float(u).is_integer() else f"{u:.1f}"


def fn(n):
    return "-" if n is None else str(n)


class Doc:
    def __init__(self):
        self.blocks = []

    def h(self, level, text, anchor=None):
        self.blocks.append(("h", level, text, anchor))

    def p(self, text):
        self.blocks.append(("p", text))

    def ul(self, items):
        self.blocks.append(("ul", list(items)))

    def table(self, head, rows, align=None):
        self.blocks.append(("table", head, rows, align or ["l"] + ["r"] * (len(head) - 1)))

    def fig(self, f, caption):
        self.blocks.append(("fig", f, caption))

    # ---- Markdown
    def markdown(self) -> str:
        out = []
        for b in self.blocks:
            if b[0] == "h":
                out.append("#" * b[1] + " " + b[2])
            elif b[0] == "p":
                out.append(b[1])
            elif b[0] == "ul":
                out.append("\n".join("- " + x for x in b[1]))
            elif b[0] == "table":
                _, head, rows, align = b
                cell = lambda x: str(x).replace("|", "\\|")  # noqa: E731
                lines = ["| " + " | ".join(cell(x) for x in head) + " |",
                         "|" + "|".join(":---" if a == "l" else "---:" for a in align) + "|"]
                lines += ["| " + " | ".join(cell(x) for x in r) + " |" for r in rows]
                out.append("\n".join(lines))
            elif b[0] == "fig":
                f, cap = b[1], b[2]
                out.append(f"![{cap}]({f['png']})\n\n*{cap}* (SVG: [{f['svg']}]({f['svg']}))")
        return "\n\n".join(out) + "\n"

    # ---- HTML
    @staticmethod
    def _inline(text: str) -> str:
        t = html.escape(text, quote=False)
        t = re.sub(r"`([^`]+)`", r"<code>\1</code>", t)
        t = re.sub(r"\*\*([^*]+)\*\*", r"<strong>\1</strong>", t)
        t = re.sub(r"(?<![\w*])\*([^*]+)\*(?![\w*])", r"<em>\1</em>", t)
        t = re.sub(r"\[([^\]]+)\]\(([^)\s]+)\)", r'<a href="\2">\1</a>', t)
        return t

    def html(self, title: str) -> str:
        css = ("body{font-family:DejaVu Sans,Helvetica,Arial,sans-serif;max-width:75em;margin:2em auto;"
               "padding:0 1em;line-height:1.4;color:#111}table{border-collapse:collapse;margin:0.6em 0;"
               "font-size:0.88em}th,td{border:1px solid #bbb;padding:0.2em 0.45em}th{background:#eee}"
               "td.r,th.r{text-align:right}td.l,th.l{text-align:left}tr:nth-child(even) td{background:#f7f7f7}"
               "figure{margin:1em 0}figure img{max-width:100%;height:auto}figcaption{font-style:italic;"
               "font-size:0.9em}code{background:#f2f2f2;padding:0 0.2em}")
        out = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
               f"<title>{html.escape(title)}</title><style>{css}</style></head><body>"]
        for b in self.blocks:
            if b[0] == "h":
                anchor = f' id="{b[3]}"' if b[3] else ""
                out.append(f"<h{b[1]}{anchor}>{self._inline(b[2])}</h{b[1]}>")
            elif b[0] == "p":
                out.append(f"<p>{self._inline(b[1])}</p>")
            elif b[0] == "ul":
                out.append("<ul>" + "".join(f"<li>{self._inline(x)}</li>" for x in b[1]) + "</ul>")
            elif b[0] == "table":
                _, head, rows, align = b
                s = ["<table><thead><tr>" + "".join(f'<th class="{a}">{self._inline(str(x))}</th>'
                                                   for x, a in zip(head, align)) + "</tr></thead><tbody>"]
                for r in rows:
                    s.append("<tr>" + "".join(f'<td class="{a}">{self._inline(str(x))}</td>'
                                              for x, a in zip(r, align)) + "</tr>")
                s.append("</tbody></table>")
                out.append("\n".join(s))
            elif b[0] == "fig":
                f, cap = b[1], b[2]
                out.append(f'<figure><img alt="{html.escape(cap)}" src="data:image/png;base64,{f["inline_png"]}">'
                           f'<figcaption>{self._inline(cap)} (files: <a href="{f["png"]}">PNG</a>, '
                           f'<a href="{f["svg"]}">SVG</a>)</figcaption></figure>')
        out.append("</body></html>")
        return "\n".join(out) + "\n"


# --------------------------------------------------------------------------
# the report


def build(st: Study, outdir: str, note: Optional[str], n_boot: int = N_BOOT,
          source: Optional[str] = None) -> dict:
    """Writes report.md, report.html, report.json and the figures into ``outdir``.

    ``source``: the study file the input stands for when the input is a
    snapshot (``swarmex report`` on a running study writes the journal's
    trials to a snapshot file and passes the original path here).
    """
    cs = [config_stats(c) for c in st.configs]
    comps = compare(st, n_boot=n_boot)
    planned = sum(c.planned for c in st.configs)
    done = sum(c.n_done for c in st.configs)
    missing = planned - done
    maps = maps_of(st)
    shown = source or st.path
    snapshot = source is not None and os.path.abspath(source) != os.path.abspath(st.path)
    journal = os.path.exists(shown + ".journal")

    d = Doc()
    name = os.path.basename(shown)
    d.h(1, f"Study report: {name}")
    info = [f"study file: `{shown}`" + (" (read from a snapshot of its journal)" if snapshot else ""),
            f"engine version: {st.attrs.get('engine_version', '?')}, format version "
            f"{st.attrs.get('format_version', '?')}, study seed {st.attrs.get('study_seed', '?')}",
            f"configurations: {len(st.configs)}; swept axes: " +
            (", ".join(f"`{a}` ({len(set(st.axis_values[a].values()))} values)" for a in st.axes) or "none"),
            f"trials: {planned} planned, {done} done, **{missing} missing**" if missing else
            f"trials: {planned} planned, {done} done, none missing"]
    d.ul(info)
    if note:
        d.p(f"**Note:** {note}")
    if journal or snapshot:
        where = "its journal" if snapshot else "the HDF5 file"
        d.p(f"**The study is still running or was interrupted (a journal, `{name}.journal`, lies beside it). "
            f"This report covers the trials finished in {where} when the report was made.**")
    if missing:
        d.p(f"**This study is partial: {missing} of {planned} trials ({100.0 * missing / planned:.1f}%) are "
            "missing.** Everything below is computed on the finished trials only; see "
            "[Missing trials](#missing-trials).")
    d.p("Only trials with `done = 1` count. Intervals are 95%: Student's t for means, percentile bootstrap "
        f"({n_boot} resamples, fixed seeds) for differences. Coverage is the percentage of the reachable free "
        "cells; rate40 is the least-squares slope of coverage (percentage points per second) over the first 40 s; "
        "t90 is the first time coverage reached 90%.")

    d.h(2, "Configurations")
    d.table(["id", "label", "map", "planned", "done", "missing"],
            [[c.id, c.label, c.map_label, c.planned, c.n_done, c.n_missing] for c in st.configs],
            ["r", "l", "l", "r", "r", "r"])

    d.h(2, "Summary")
    d.p("Per swept axis and metric: how many of the pairwise comparisons (configurations differing only on "
        "that axis) are significant at 0.05 after Holm's correction, and in which direction (A is the later "
        "value of the pair, by Cliff's delta). Higher t90 is worse. Details in [Comparisons](#comparisons).")
    srows = []
    for axis in st.axes:
        for m in METRICS:
            fam = [c for c in comps if c["axis"] == axis and c["metric"] == m["key"]]
            if not fam:
                continue
            est = [c for c in fam if c["p"] == c["p"]]
            sig = [c for c in fam if c["significant"]]
            up = sum((c["delta"] or 0) > 0 for c in sig)
            srows.append([f"`{axis}`", m["title"], len(fam), len(est), len(sig), up, len(sig) - up])
    d.table(["axis", "metric", "comparisons", "estimable", "significant", "A higher", "A lower"], srows,
            ["l", "l", "r", "r", "r", "r", "r"])

    d.h(2, "Results per configuration")
    d.p("Mean [95% CI]. t90 is averaged over the trials that reached 90% coverage (\"reached\" of "
        "\"done\"); a trial that never reached it has no t90 and is left out of the mean.")
    rows = []
    for c in cs:
        rows.append([c["id"], c["label"], c["n_done"],
                     fci(c["final_coverage"]["mean"], c["final_coverage"]["lo"], c["final_coverage"]["hi"], 2, 100),
                     fci(c["t90_s"]["mean"], c["t90_s"]["lo"], c["t90_s"]["hi"], 1),
                     f"{c['t90_s']['n_reached']}/{c['n_done']}",
                     fci(c["rate40"]["mean"], c["rate40"]["lo"], c["rate40"]["hi"], 3)])
    d.table(["id", "label", "done", "final coverage (%)", "t90 (s)", "t90 reached", "rate40 (pp/s)"], rows,
            ["r", "l", "r", "r", "r", "r", "r"])

    figures = []
    d.h(2, "Coverage against time")
    d.p("Mean coverage across trials with its 95% confidence band (Student's t at each second). A trial "
        "that stopped early (explored or settled) holds its final coverage to the time limit.")
    for m, stem, members in maps:
        f = coverage_figure(st, m, members, outdir, stem)
        figures.append(dict(kind="coverage", map=m, png=f["png"], svg=f["svg"]))
        d.fig(f, f"Coverage (%) against time (s) on map {m}, one curve per configuration: mean and 95% band")

    d.h(2, "Distributions of t90 and final coverage")
    d.p("Box plots per configuration: box from the first to the third quartile, line at the median, "
        "diamond at the mean, whiskers to 1.5 IQR, circles beyond. t90 is drawn for the trials that "
        "reached 90% coverage; the count reached/done is written beside each box.")
    for m, stem, members in maps:
        f = distribution_figure(st, m, members, outdir, stem)
        figures.append(dict(kind="distributions", map=m, png=f["png"], svg=f["svg"]))
        d.fig(f, f"t90 (s) and final coverage (%) per configuration on map {m}")

    d.h(2, "Exploration rate over the first 40 s")
    d.p("rate40 in percentage points of coverage per second: mean [95% CI] (n done trials).")
    shorts = []
    for c in st.configs:
        if c.short not in shorts:
            shorts.append(c.short)
    cell = {(c["short_label"], c["map_label"]): c for c in cs}
    rows = []
    for s in shorts:
        r = [s]
        for m, _, _ in maps:
            c = cell.get((s, m))
            r.append("-" if c is None else fci(c["rate40"]["mean"], c["rate40"]["lo"], c["rate40"]["hi"], 3)
                     + f" (n={c['rate40']['n']})")
        rows.append(r)
    d.table(["configuration"] + [m for m, _, _ in maps], rows)

    d.h(2, "Coverage over time")
    d.p("Coverage (%) at a quarter, half and the whole of each configuration's time, and the **mean coverage** "
        "over the run (the area under the coverage curve over the time, sampled every second): mean [95% CI]. "
        "A swarm that starts spread out sees more at t = 0 and can have a lower rate40 while it covers more; "
        "these compare such swarms fairly.")
    rows = []
    for c in cs:
        times = list(c["coverage_at_s"].items())
        rows.append([c["label"], c["n_done"]] +
                    [f"{t} s: " + fci(v["mean"], v["lo"], v["hi"], 1) for t, v in times] +
                    [""] * (3 - len(times)) +
                    [fci(c["mean_coverage"]["mean"], c["mean_coverage"]["lo"], c["mean_coverage"]["hi"], 1)])
    d.table(["configuration", "done", "quarter", "half", "end", "mean coverage"], rows,
            ["l", "r", "r", "r", "r", "r"])

    scaling = size_scaling(st, n_boot=n_boot)
    if scaling:
        d.h(2, "Swarm size")
        d.p("For each group of configurations that differ only in `robots`: rate40 (mean [95% CI]) and its share "
            "a robot; the **scaling exponent** k of rate40 ~ robots^k from the next smaller size, "
            "log(ratio of the means) / log(ratio of the sizes), with its percentile-bootstrap interval "
            f"({n_boot} resamples, fixed seed): 1 when the robots added explore as fast as those before, 0 when "
            "they add nothing, below 0 when they slow the swarm; and the **collisions per robot-second**: "
            "moves that stalled on a wall or a robot, counted per robot and physics tick (20 a second: 20 is a "
            "robot stalled on every tick), over the robots and the trial's simulated time, with a Student's t "
            "interval. They grow with crowding, and walls add to them on maps with narrow spaces.")
        for g in scaling:
            d.p(f"**{g['fixed']}**")
            rows = []
            for r in g["rows"]:
                e = r["exponent"]
                rows.append([r["robots"], r["n_done"], fci(r["rate40"]["mean"], r["rate40"]["lo"], r["rate40"]["hi"], 3),
                             "-" if not math.isfinite(r["rate40_per_robot"]) else f"{r['rate40_per_robot']:.3g}",
                             "-" if e is None else fci(e["value"], e["lo"], e["hi"], 2) + f" (from {e['from_robots']})",
                             fci(r["collisions_per_robot_s"]["mean"], r["collisions_per_robot_s"]["lo"],
                                 r["collisions_per_robot_s"]["hi"], 3)])
            d.table(["robots", "done", "rate40 (pp/s)", "rate40 a robot", "scaling exponent [95% CI]",
                     "collisions per robot-second"], rows, ["r", "r", "r", "r", "r", "r"])
        f = size_figure(scaling, outdir)
        figures.append(dict(kind="swarm_size", png=f["png"], svg=f["svg"]))
        d.fig(f, "rate40 (pp/s, log scale) and collisions per robot-second against robots (log scale), "
                 "mean and 95% CI, one line per group; the dotted line grows in proportion to robots from the "
                 "first group's smallest size")

    doorways = doorway_stats(st)
    if doorways:
        d.h(2, "Doorways")
        d.p("Crowding at the doorways, for the configurations whose map has known doorways (the generated rooms "
            "map). A robot is at a doorway while its centre lies within `metrics.doorway_radius_m` (0.5 m by "
            "default) of the opening. Per trial, over its robots and simulated time: the share of the **robot-time "
            "at a doorway**, and **stalled at a doorway** (against a robot or the door's frame); the share of "
            "all **stalls** (collisions) that happened at a doorway; and the **passages** through a doorway a "
            "robot-minute, either way (a centre that goes from more than a body radius on one side of the wall to "
            "more than one on the other); the **doorways passed** (at least once) and the fewest doorways that "
            "**carry half the passages** (small when the traffic crowds through a few). Mean [95% CI] over the "
            "trials (Student's t); **counted** is the trials "
            "that have the counts, when trials of an earlier build without them are in the file.")
        rows = []
        for r in doorways:
            counted = str(r["n_done"]) if r["n_counted"] == r["n_done"] else f"{r['n_counted']} of {r['n_done']}"
            rows.append([r["label"], r["doorways"], counted] + [
                fci(r[k]["mean"], r[k]["lo"], r[k]["hi"], digits) for k, digits in
                (("time_at_doorways_pct", 2), ("time_stalled_at_doorways_pct", 2), ("stalls_at_doorways_pct", 1),
                 ("passages_per_robot_minute", 3), ("doorways_passed", 1), ("doorways_half", 1))])
        d.table(["configuration", "doorways", "counted", "robot-time at doorways (%)",
                 "robot-time stalled at doorways (%)", "stalls at doorways (%)", "passages a robot-minute",
                 "doorways passed", "doorways carrying half the passages"], rows,
                ["l", "r", "r", "r", "r", "r", "r", "r", "r"])
        f = doorway_figure(st, doorways, outdir)
        if f is not None:
            figures.append(dict(kind="doorways", png=f["png"], svg=f["svg"]))
            d.fig(f, "passages through a doorway a robot-minute and robot-time stalled at doorways (%) against "
                     "robots (log scale), mean and 95% CI, one line per group of configurations that differ only "
                     "in robots")

    d.h(2, "Comparisons", anchor="comparisons")
    d.p("For each swept axis, every pair of configurations that differ only on that axis, all other axes "
        f"held fixed (groups found from {st.axis_grouping}). **A** is the later value in the study's list, "
        "**B** the earlier one; differences are mean(A) - mean(B). The columns:")
    d.ul([
        "**A - B [95% CI]**: the difference in means with its percentile-bootstrap interval "
        f"({n_boot} resamples, fixed seed per comparison);",
        "**U**, **p**: the Mann-Whitney U of A (pairs A > B plus half the ties) and its two-sided p-value "
        "(scipy, method 'auto'; a permutation test of U when a configuration has fewer than 10 trials, marked "
        "\"few trials\": read those with care);",
        "**p Holm**: p after Holm's step-down correction over the family of all comparisons of that axis and "
        "metric; **significant** when it is below 0.05, \"not estimable\" when a configuration has no trials;",
        "**Cliff's delta**: (#(A > B) - #(A < B)) / (n_A n_B), positive when A tends to be larger, with its "
        "magnitude (negligible < 0.147 <= small < 0.33 <= medium < 0.474 <= large);",
        "**n/config**: the trials per configuration that would be needed, if the observed means and spreads "
        "held, for the 95% interval of the difference (Welch, t) to exclude zero, and for its half-width to fall "
        "below a target: " + "; ".join(f"{m['title']} {m['target_text']}" for m in METRICS) +
        ". Compare them with the trials done to see whether running more would settle a comparison.",
    ])
    d.p("**t90 and trials that never reached 90%:** the difference in means is over the trials that reached "
        "90% (n shows how many); the rank test and Cliff's delta use every done trial, a trial that never reached "
        "90% counted as reaching it after the time limit (censored: later than any reached time). The trials "
        "needed for t90 count trials that reach 90%. Higher t90 is worse; higher coverage and rate40 are better.")
    for axis in st.axes:
        others, groups = axis_groups(st, axis)
        d.h(3, f"Axis `{axis}`")
        values = []
        for _, members in groups:
            for c in members:
                v = st.axis_display[axis][c.id]
                if v not in values:
                    values.append(v)
        mine = [c for c in comps if c["axis"] == axis]
        if len(values) < 2 or not mine:
            d.p(f"Only one value ({', '.join(values)}): nothing to compare.")
            continue
        d.p(f"Values: {'; '.join(values)}. Held fixed: {', '.join('`' + o + '`' for o in others) or 'nothing'} "
            f"({len(groups)} group{'s' if len(groups) != 1 else ''}).")
        for m in METRICS:
            fam = [c for c in mine if c["metric"] == m["key"]]
            nsig = sum(c["significant"] for c in fam)
            up = sum(c["significant"] and (c["delta"] or 0) > 0 for c in fam)
            d.p(f"**{m['title']}** ({m['unit']}): {nsig} of {len(fam)} comparisons significant after Holm "
                f"(A higher in {up}, A lower in {nsig - up}).")
            rows = []
            for c in fam:
                sc = m["scale"]
                n_text = f"{c['n_a']}/{c['n_b']}" if m["key"] != "t90_s" else \
                    f"{c['n_a']}/{c['n_a_rank']} vs {c['n_b']}/{c['n_b_rank']}"
                diff_text = fci(c["diff"], c["ci_lo"], c["ci_hi"], m["digits"], sc)
                if m["key"] == "t90_s" and (c["n_a"] == 0 or c["n_b"] == 0):
                    who = "A and B" if c["n_a"] == 0 and c["n_b"] == 0 else "A" if c["n_a"] == 0 else "B"
                    diff_text = f"- (none reached in {who})"
                rows.append([c["fixed"], c["a_value"], c["b_value"], n_text,
                             diff_text,
                             fu(c["U"]), fp(c["p"]), fp(c["p_holm"]),
                             f"{fnum(c['delta'], 3)} ({c['magnitude']})",
                             ("**significant**" if c["significant"] else
                              "not significant" if c["p"] == c["p"] else "not estimable")
                             + (" (few trials)" if c["test"].startswith("permutation") else ""),
                             fn(c["n_required"]["ci_excludes_zero"]), fn(c["n_required"]["half_width"])])
            d.table([" / ".join(others) or "group", "A", "B",
                     "reached/done A vs B" if m["key"] == "t90_s" else "n A/B",
                     f"A - B ({m['unit']}) [95% CI]", "U", "p", "p Holm", "Cliff's delta", "significant?",
                     "n/config: CI excludes 0", f"n/config: half-width < {m['target_label']}"],
                    rows, ["l", "l", "l", "r", "r", "r", "r", "r", "r", "l", "r", "r"])

    d.h(2, "Stop reasons and settling")
    d.p("How the done trials stopped (explored: coverage reached the explored fraction; settled: every robot "
        "settled; time_limit), how many ever settled (all robots within the settle radius for the settle "
        "window), and the mean time of settling [95% CI] over those that did.")
    rows = []
    for c in cs:
        sr = c["stop_reasons"]
        s = c["settled"]
        rows.append([c["id"], c["label"], c["n_done"], sr["explored"], sr["settled"], sr["time_limit"],
                     f"{s['n']} ({fnum(100 * s['fraction'] if s['fraction'] == s['fraction'] else None, 1)}%)",
                     fci(s["mean_settle_time_s"], s["lo"], s["hi"], 1)])
    d.table(["id", "label", "done", "explored", "settled", "time_limit", "ever settled (%)", "settle time (s)"],
            rows, ["r", "l", "r", "r", "r", "r", "r", "r"])

    d.h(2, "Missing trials", anchor="missing-trials")
    if missing:
        part = [c for c in st.configs if c.n_missing]
        if st.shard != "0/1":
            advice = (f"This file is shard {st.shard} of the study: run the other shards "
                      f"(`swarmex study STUDY.toml --shard i/N`) and join them with `swarmex merge`.")
        else:
            advice = (f"To finish the study, run `swarmex study STUDY.toml --out {shown} --resume` with the "
                      f"study's TOML file (it runs only the missing trials).")
        d.p(f"{missing} of {planned} planned trials are missing ({done} done) in {len(part)} of "
            f"{len(st.configs)} configurations. " + advice)
        d.table(["id", "label", "planned", "done", "missing"],
                [[c.id, c.label, c.planned, c.n_done, c.n_missing] for c in part],
                ["r", "l", "r", "r", "r"])
        empty = [c for c in st.configs if c.n_done == 0]
        if empty:
            d.p(f"{len(empty)} configuration(s) have no finished trial: " + ", ".join(c.label for c in empty) +
                "; their statistics are empty and their comparisons not estimable.")
    else:
        d.p("None: every planned trial is done.")

    md = d.markdown()
    with open(os.path.join(outdir, "report.md"), "w", encoding="utf-8") as fh:
        fh.write(md)
    with open(os.path.join(outdir, "report.html"), "w", encoding="utf-8") as fh:
        fh.write(d.html(f"Study report: {name}"))

    rep = dict(
        study=dict(file=shown, input=st.path, snapshot=snapshot, engine_version=st.attrs.get("engine_version"),
                   format_version=st.attrs.get("format_version"), study_seed=st.attrs.get("study_seed"),
                   trials=st.attrs.get("trials"), configs=len(st.configs), axes=st.axes,
                   axis_grouping=st.axis_grouping, journal_present=journal),
        note=note,
        totals=dict(n_planned=planned, n_done=done, n_missing=missing),
        settings=dict(level=LEVEL, alpha=ALPHA, n_boot=n_boot, bootstrap_seed_base=S.BOOTSTRAP_SEED,
                      bootstrap_seed="[base, metric index, a, b]",
                      half_width_targets={m["key"]: m["target"] for m in METRICS},
                      units=dict(final_coverage="fraction 0..1 (report.md shows percent)", t90_s="s",
                                 rate40="percentage points per second"),
                      difference="mean(a) - mean(b); a is the configuration with the later axis value",
                      t90_policy="means over trials that reached 90%; rank tests and Cliff's delta count "
                                 "never reached as +inf (after the time limit)",
                      holm_family="all comparisons of one axis and one metric"),
        configs=cs,
        comparisons=comps,
        swarm_size=scaling,
        doorways=doorways,
        figures=figures,
    )
    with open(os.path.join(outdir, "report.json"), "w", encoding="utf-8") as fh:
        json.dump(_clean_json(rep), fh, indent=1, sort_keys=False, allow_nan=False)
        fh.write("\n")
    return rep


def _clean_json(v):
    if isinstance(v, dict):
        return {k: _clean_json(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_clean_json(x) for x in v]
    if isinstance(v, (np.bool_,)):
        return bool(v)
    return _nan_none(v)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="swarmex report",
                                 description="Statistics and figures from a swarmex study file.")
    ap.add_argument("study", help="study HDF5 file (swarmex study --out / swarmex merge --out)")
    ap.add_argument("--out", required=True, help="output folder (created if needed)")
    ap.add_argument("--planned-note", default=None, help="a note to print in the report header")
    ap.add_argument("--source", default=None,
                    help="the study file STUDY stands for when STUDY is a snapshot (of a running study's journal)")
    ap.add_argument("--n-boot", type=int, default=N_BOOT, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    try:
        st = load_study(args.study)
    except StudyError as e:
        print(f"swarmex report: {e}", file=sys.stderr)
        return 2
    try:
        os.makedirs(args.out, exist_ok=True)
        rep = build(st, args.out, args.planned_note, n_boot=args.n_boot, source=args.source)
    except Exception as e:  # noqa: BLE001 - any other failure: exit 1 with the reason
        if os.environ.get("SWARMEX_REPORT_DEBUG"):
            raise
        print(f"swarmex report: {args.study}: {type(e).__name__}: {e}", file=sys.stderr)
        return 1
    t = rep["totals"]
    print(f"report: {os.path.join(args.out, 'report.md')} ({len(rep['configs'])} configurations, "
          f"{t['n_done']} of {t['n_planned']} trials done, {len(rep['comparisons'])} comparisons)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
