#!/usr/bin/python3
"""Compares two output folders of a scenario (e.g. the same run by two builds) number by
number, for the statements "changed at rounding" / "within tolerance X".

    /usr/bin/python3 tools/compare_outputs.py OLD_DIR NEW_DIR [--top N]

For every data.csv under OLD_DIR and its twin under NEW_DIR: the N columns (default 4)
with the largest difference relative to the column's largest magnitude in OLD
(max |new - old| / max |old|), or the two row counts when they differ (a run that stopped
at another time). For every summary.json: the booleans and strings that changed and the
N numbers with the largest relative change (keys containing "time", "rate" or "wall"
left out: timings). Files that exist on one side only are named. Reads only.
"""

import csv
import json
import os
import sys


def flatten(j, prefix=""):
    if isinstance(j, dict):
        for k, v in j.items():
            yield from flatten(v, prefix + "." + k)
    elif isinstance(j, list):
        for i, v in enumerate(j):
            yield from flatten(v, prefix + "[%d]" % i)
    else:
        yield prefix, j


def compare_csv(pa, pb, top):
    with open(pa, newline="") as f:
        ra = list(csv.reader(f))
    with open(pb, newline="") as f:
        rb = list(csv.reader(f))
    if not ra or not rb or ra[0] != rb[0]:
        return "columns differ"
    if len(ra) != len(rb):
        return "rows %d -> %d" % (len(ra) - 1, len(rb) - 1)
    worst = []
    for j, name in enumerate(ra[0]):
        try:
            xa = [float(r[j]) for r in ra[1:]]
            xb = [float(r[j]) for r in rb[1:]]
        except ValueError:
            continue
        if not xa:
            continue
        scale = max(abs(x) for x in xa) or 1.0
        worst.append((max(abs(x - y) for x, y in zip(xa, xb)) / scale, name))
    worst.sort(reverse=True)
    return " ".join("%s %.1e" % (n, d) for d, n in worst[:top])


def compare_summary(pa, pb, top):
    with open(pa) as f:
        fa = dict(flatten(json.load(f)))
    with open(pb) as f:
        fb = dict(flatten(json.load(f)))
    changed = [k for k in fa if isinstance(fa[k], (bool, str)) and fa[k] != fb.get(k)]
    nums = []
    for k, x in fa.items():
        y = fb.get(k)
        if isinstance(x, bool) or isinstance(y, bool) or not isinstance(x, (int, float)) or not isinstance(y, (int, float)):
            continue
        if any(w in k for w in ("time", "rate", "wall")) or x == y:
            continue
        nums.append((abs(x - y) / max(abs(x), 1e-300), k, x, y))
    nums.sort(reverse=True)
    out = "changed: %s" % (", ".join(changed) if changed else "none")
    out += "; largest: " + ", ".join("%s %.1e (%.9g -> %.9g)" % (k, r, x, y) for r, k, x, y in nums[:top])
    return out


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    top = 4
    if "--top" in sys.argv:
        top = int(sys.argv[sys.argv.index("--top") + 1])
        args = [a for a in args if a != str(top)]
    if len(args) != 2 or not all(os.path.isdir(a) for a in args):
        sys.exit("usage: compare_outputs.py OLD_DIR NEW_DIR [--top N] (two existing folders)")
    old, new = args
    for root, _, files in sorted(os.walk(old)):
        for name in sorted(files):
            pa = os.path.join(root, name)
            rel = os.path.relpath(pa, old)
            pb = os.path.join(new, rel)
            if name not in ("data.csv", "summary.json"):
                continue
            if not os.path.exists(pb):
                print("%s: only in %s" % (rel, old))
            elif name == "data.csv":
                print("%s: %s" % (rel, compare_csv(pa, pb, top)))
            else:
                print("%s: %s" % (rel, compare_summary(pa, pb, top)))


if __name__ == "__main__":
    main()
