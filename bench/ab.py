#!/usr/bin/python3
"""Alternating comparison of swarmex builds on this machine's noisy minutes.

    bench/ab.py PAIRS 'label=COMMAND' 'label=COMMAND' ...

Runs the commands in turn, PAIRS rounds, each a `swarmex run --profile`
command line (environment settings allowed in front), and prints for each
label the median and the minimum of its wall time and of every phase.
Builds compared in the same minutes see the same machine; one after the
other they do not (docs/performance.md).
"""
import re
import statistics
import subprocess
import sys


def main(argv):
    if len(argv) < 3 or not argv[1].isdigit() or any('=' not in a for a in argv[2:]):
        sys.exit(__doc__)
    pairs = int(argv[1])
    variants = [a.split('=', 1) for a in argv[2:]]
    results = {label: {} for label, _ in variants}
    for _ in range(pairs):
        for label, command in variants:
            out = subprocess.run(command, shell=True, stdout=subprocess.PIPE,
                                 stderr=subprocess.STDOUT, text=True).stdout
            wall = re.search(r'wall ([0-9.]+) s', out)
            if wall is None:
                sys.exit(f'{label}: no wall time in the output of {command!r}:\n{out}')
            figures = results[label]
            figures.setdefault('wall', []).append(float(wall.group(1)))
            for phase, seconds in re.findall(r'^\s+(\w+)\s+([0-9.]+) s', out, re.M):
                figures.setdefault(phase, []).append(float(seconds))
    for label, figures in results.items():
        print(label, '  '.join(f'{name} {statistics.median(v):.3f}/{min(v):.3f}'
                               for name, v in figures.items() if max(v) > 0))


if __name__ == '__main__':
    main(sys.argv)
