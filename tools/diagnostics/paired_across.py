#!/usr/bin/env python3
"""Paired differences between a case of one jobs file and a case of
another, seed by seed (tools/bench/paired does this within one file).

usage: tools/diagnostics/paired_across.py A.json LABEL_A B.json LABEL_B

A.json and B.json are what `moldseg sweep CAMPAIGN --out JOBS.json`
writes; LABEL_A and LABEL_B are case labels (e.g. 75um-40wt/0.2 and
75um-40wt/0.0333). Prints, per quarter and for end - begin, the mean over
the seeds both files have of (A - B) in wt% with its standard error.
"""
import json
import math
import sys


def load(path, label):
    with open(path) as f:
        d = json.load(f)
    labels = [c["label"] for c in d["cases"]]
    if label not in labels:
        sys.exit(f"paired_across: {path} has no case {label}")
    return {j["seed"]: j for j in d["jobs"] if labels[j["case"]] == label}


def mean_se(v):
    m = sum(v) / len(v)
    if len(v) < 2:
        return m, float("nan")
    sd = math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1))
    return m, sd / math.sqrt(len(v))


def main():
    if len(sys.argv) != 5:
        sys.exit(__doc__.strip())
    a = load(sys.argv[1], sys.argv[2])
    b = load(sys.argv[3], sys.argv[4])
    seeds = sorted(set(a) & set(b))
    if not seeds:
        sys.exit("paired_across: no seed in both files")
    print(f"{sys.argv[2]} ({sys.argv[1]}) - {sys.argv[4]} ({sys.argv[3]}), {len(seeds)} paired seeds")
    for q in range(4):
        m, se = mean_se([a[s]["wt_percent"][q] - b[s]["wt_percent"][q] for s in seeds])
        print(f"  quarter {q + 1}  {m:+.3f} +- {se:.3f} wt%")
    m, se = mean_se([a[s]["end_minus_begin_wt_percent"] - b[s]["end_minus_begin_wt_percent"]
                     for s in seeds])
    print(f"  end - begin {m:+.3f} +- {se:.3f} wt%")


if __name__ == "__main__":
    main()
