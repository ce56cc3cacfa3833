#!/usr/bin/env python3
"""Before/after throughput of the benchmarks' JSON rows, measured in one alternating run.

Usage: compare.py DIR  (DIR/round-K/{base,new}/BENCH.json, as tools/ab/run.sh writes them)

A row is keyed by its string fields (workload, filter, backend, ...). Per round and row, the
ratio new/base of the median throughput; per row, the median ratio over rounds; per benchmark
and group (cpu / gpu kernel / gpu end-to-end / other), the median and geometric mean over rows.
Rows outside +-10% are listed. Errors must be equal: a row whose max or RMS error moved is listed (the math must not change).
"""
import glob, json, math, os, statistics, sys
from collections import defaultdict

def rows(path):
    d = json.load(open(path))
    rs = d["rows"] if isinstance(d, dict) else d
    out = {}
    for r in rs:
        key = " | ".join(f"{v}" for k, v in sorted(r.items()) if isinstance(v, str))
        q = r.get("mqps_median", r.get("mqps"))
        errs = tuple(r.get(k) for k in ("max_err", "rms_err", "err_value") if k in r)
        out[key] = (q, errs)
    return out

def group(key):
    k = key.lower()
    if "gpu" in k and "kernel" in k:
        return "gpu kernel"
    if "gpu" in k:
        return "gpu other"
    if "cpu" in k:
        return "cpu"
    return "other"

root = sys.argv[1]
rounds = sorted(glob.glob(os.path.join(root, "round-*")))
benches = sorted({os.path.basename(p)[:-5] for r in rounds for p in glob.glob(f"{r}/new/*.json")})
print(f"{len(rounds)} alternating rounds (the order swapped each round, one process per benchmark)")
for b in benches:
    ratios = defaultdict(list)
    moved = set()
    for r in rounds:
        try:
            base, new = rows(f"{r}/base/{b}.json"), rows(f"{r}/new/{b}.json")
        except FileNotFoundError:
            continue
        for k in base.keys() & new.keys():
            (qb, eb), (qn, en) = base[k], new[k]
            if qb and qn and qb > 0 and qn > 0:
                ratios[k].append(qn / qb)
            if eb != en:
                moved.add(k)
    per_row = {k: statistics.median(v) for k, v in ratios.items()}
    groups = defaultdict(list)
    for k, v in per_row.items():
        groups[group(k)].append(v)
    print(f"== {b}: {len(per_row)} rows")
    for g, v in sorted(groups.items()):
        gm = math.exp(sum(map(math.log, v)) / len(v))
        print(f"  {g}: n={len(v)} median new/base {statistics.median(v):.3f}, geomean {gm:.3f}, "
              f"min {min(v):.2f}, max {max(v):.2f}")
    for k, v in sorted(per_row.items(), key=lambda kv: kv[1]):
        if v < 0.9 or v > 1.1:
            print(f"    {v:.3f} (rounds: {', '.join(f'{x:.2f}' for x in ratios[k])})  {k}")
    for k in sorted(moved):
        print(f"  ERROR CHANGED: {k}")
