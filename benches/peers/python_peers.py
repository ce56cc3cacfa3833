#!/usr/bin/env python3
"""texsample from Python beside the peers, in one process, on the same arrays.

The data are the 2D benchmark's (`cargo bench --bench sample2d` with TEXSAMPLE_BENCH_DUMP set
writes them to target/peers-data; `benches/peers/run.sh` does it, or this script runs the quick
bench once when they are missing): a 1024x1024 texture (rgba32float and rgba8unorm), 2^22
queries over [-0.5, 1.5]^2, coherent (a rotated grid) and random, and the f64 reference of every
16th query. The four workloads (coherent / random x clamp / repeat), bilinear, through:
texsample's Python module (`Backend.sample`, a 2-thread CPU backend), Dr.Jit `Texture2f` /
`Texture2f8u` (LLVM), OpenCV `remap` (float maps), torch `grid_sample` (clamp only) — the peers'
calls as `benches/peers/peers.py` makes them. Timing: warm (one call first), the call only
(inputs converted beforehand, results forced), host wall time, median of 7, TEXSAMPLE_PEERS_THREADS
threads (default 2) for everyone; each peer alternates with ours in blocks. Errors: max / RMS over all channels against the f64 reference.

The binding's overhead, two ways:
- at 2^22 queries: the Python call's wall time against the library call timed inside the module
  (`Backend._timed_sample`: `sample_2d_into` as a Rust program calls it, the same arrays), paired
  in the same call (its wrapper is `sample`'s: the same argument checks and views), the median of
  15 calls' ratios; the goal is within 5%;
- per call at N = 1, 1,000 and 100,000 queries: microseconds a call (median of 7 batches of
  enough calls for 0.1 s), texsample (Python and inside) beside Dr.Jit, torch and OpenCV.

Writes bench-results/python-peers.{md,json}. Run: python3 benches/peers/python_peers.py (after
`pip install ./python` and `pip install drjit opencv-python-headless torch`; a peer that does
not import is skipped with a line saying so).
"""

import json
import os
import platform
import statistics
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, HERE)
import peers as P  # noqa: E402  (the peers' setups, shared with the cross-process bench)

DATA = os.environ.get("TEXSAMPLE_PEERS_DATA", os.path.join(ROOT, "target", "peers-data"))
RUNS = 7


def median_timing(call, runs=RUNS):
    call()
    t = []
    for _ in range(runs):
        s = time.perf_counter()
        call()
        t.append(time.perf_counter() - s)
    return statistics.median(t)


# Seconds of rest before each block of `interleaved`: Dr.Jit's worker threads keep spinning for
# up to ~0.2 s after a call, and on 2 cores whatever runs next gets half the machine (seen here:
# texsample at 45 Mq/s right after a Dr.Jit call, 87 after 0.05 s, 93 after 0.2 s of rest).
PAUSE = 0.3


def interleaved(a, b, rounds=5, runs=4):
    """Medians of a's and b's times, in alternating blocks (a block: PAUSE of rest, one untimed
    call, then `runs` timed back to back; `rounds` blocks each): the machine's noise moves
    whole phases of a run, so a ratio is only taken between neighbours; the rest lets the other
    library's threads fall asleep, and the untimed call wakes this one's."""
    ta, tb = [], []
    for _ in range(rounds):
        for f, t in ((a, ta), (b, tb)):
            time.sleep(PAUSE)
            f()
            for _ in range(runs):
                s = time.perf_counter()
                f()
                t.append(time.perf_counter() - s)
    return statistics.median(ta), statistics.median(tb)


def per_call_inner_us(timed, inner):
    """Microseconds a call inside the module (the library call alone), as `per_call_us`."""
    timed()
    s = time.perf_counter()
    timed()
    one = max(time.perf_counter() - s, 1e-7)
    k = max(1, int(0.1 / one))
    batches = []
    for _ in range(RUNS):
        total = 0.0
        for _ in range(k):
            timed()
            total += inner["s"]
        batches.append(total / k)
    return statistics.median(batches) * 1e6


def per_call_us(call):
    """Microseconds a call: median of 7 batches, each of enough calls for ~0.1 s."""
    call()
    s = time.perf_counter()
    call()
    one = max(time.perf_counter() - s, 1e-7)
    k = max(1, int(0.1 / one))
    batches = []
    for _ in range(RUNS):
        s = time.perf_counter()
        for _ in range(k):
            call()
        batches.append((time.perf_counter() - s) / k)
    return statistics.median(batches) * 1e6


def ensure_data():
    if os.path.exists(os.path.join(DATA, "queries_random.npy")):
        return
    print(f"python-peers: no data in {DATA}: running the quick 2D bench once to write it", flush=True)
    env = dict(os.environ, TEXSAMPLE_BENCH_QUICK="1", TEXSAMPLE_BENCH_CPU_ONLY="1",
               TEXSAMPLE_BENCH_DUMP=DATA, TEXSAMPLE_BENCH_OUT=os.path.join(ROOT, "target", "bench-quick"))
    subprocess.run(["cargo", "bench", "--bench", "sample2d"], cwd=ROOT, env=env, check=True)


def cpu_name():
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
        for line in out.splitlines():
            if line.startswith("Model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "?"


def texsample_setup(b):
    def setup(tex, q, wrap, storage):
        t = b.texture2d(tex)
        out = np.empty((len(q), 4), np.float32)
        q = np.ascontiguousarray(q, dtype=np.float32)
        inner = {}

        def call():
            b.sample(t, q, wrap=wrap, out=out)

        def timed():
            inner["s"] = b._timed_sample(t, q, out, wrap=wrap)

        return call, (lambda: out.copy()), timed, inner

    return setup


def measure(ts, tex, found, ours):
    """One round: every workload, texsample and each peer beside it; (rows, overhead)."""
    rows, overhead = [], []
    for workload in ["coherent", "random"]:
        q = np.load(os.path.join(DATA, f"queries_{workload}.npy"))
        n = len(q)
        for wrap in ["clamp", "repeat"]:
            ref = np.load(os.path.join(DATA, f"reference_{workload}_{wrap}.npy"))
            for storage in ["rgba32float", "rgba8unorm"]:
                call, result, timed, inner = ours(tex[storage], q, wrap, storage)
                med = median_timing(call)
                emax, erms = P.errors(result(), ref)
                # The library call timed inside, paired with the wall time of the same call.
                timed()
                pairs = []
                for _ in range(15):
                    s0 = time.perf_counter()
                    timed()
                    pairs.append((time.perf_counter() - s0, inner["s"]))
                ratio = statistics.median(w / i for w, i in pairs)
                wall = statistics.median(w for w, _ in pairs)
                med_in = statistics.median(i for _, i in pairs)
                ours_mq = n / med / 1e6
                overhead.append(dict(workload=workload, wrap=wrap, storage=storage, python_mqps=n / wall / 1e6,
                                     inside_mqps=n / med_in / 1e6, overhead=ratio - 1))
                rows.append(dict(workload=workload, wrap=wrap, storage=storage, library="texsample (Python)",
                                 version=ts.__name__, mqps=ours_mq, max_error=emax, rms_error=erms,
                                 texsample_mqps=ours_mq, ratio=1.0))
                print(f"{workload} {wrap} {storage}: texsample {ours_mq:.1f} Mq/s from Python; paired: "
                      f"{n / wall / 1e6:.1f} from Python, {n / med_in / 1e6:.1f} inside (overhead "
                      f"{100 * (ratio - 1):+.2f}%), max err {emax:.1e}", flush=True)
                for name, version, storages, wraps, setup, _ in found:
                    if storage not in storages or wrap not in wraps:
                        continue
                    try:
                        pc, pr = setup(tex[storage], q, wrap, storage)
                        mine, pm = interleaved(call, pc)
                        pe, prms = P.errors(pr(), ref)
                    except Exception as e:  # noqa: BLE001
                        print(f"python-peers: {name} {workload} {wrap} {storage} failed ({e})", flush=True)
                        continue
                    mq, beside = n / pm / 1e6, n / mine / 1e6
                    rows.append(dict(workload=workload, wrap=wrap, storage=storage, library=name, version=version,
                                     mqps=mq, max_error=pe, rms_error=prms, texsample_mqps=beside,
                                     ratio=pm / mine))
                    print(f"  {name}: {mq:.1f} Mq/s, max err {pe:.1e}; texsample beside it {beside:.1f} Mq/s: "
                          f"{pm / mine:.2f}x", flush=True)
    return rows, overhead


def combine(rounds):
    """Rows of several rounds as one: the medians of Mq/s and of the per-round ratios, with the
    ratios' range (the rounds list their rows in the same order)."""
    med = statistics.median
    rows = []
    for parts in zip(*(r[0] for r in rounds)):
        row = dict(parts[0])
        for k in ("mqps", "texsample_mqps", "ratio"):
            row[k] = med(p[k] for p in parts)
        row["ratio_min"], row["ratio_max"] = min(p["ratio"] for p in parts), max(p["ratio"] for p in parts)
        rows.append(row)
    overhead = []
    for parts in zip(*(r[1] for r in rounds)):
        row = dict(parts[0])
        for k in ("python_mqps", "inside_mqps", "overhead"):
            row[k] = med(p[k] for p in parts)
        row["overhead_max"] = max(p["overhead"] for p in parts)
        overhead.append(row)
    return rows, overhead


def main():
    import texsample as ts

    ensure_data()
    threads = int(os.environ.get("TEXSAMPLE_PEERS_THREADS", "2"))
    b = ts.backend("cpu", threads=threads)
    tex = {"rgba32float": np.load(os.path.join(DATA, "texture.npy")),
           "rgba8unorm": np.load(os.path.join(DATA, "texture8.npy"))}
    found = [p for p in P.peers(threads) if p[5] == "cpu"]
    ours = texsample_setup(b)
    n_rounds = int(os.environ.get("TEXSAMPLE_PEERS_ROUNDS", "3"))
    rounds = []
    for k in range(n_rounds):
        print(f"python-peers: round {k + 1} of {n_rounds}", flush=True)
        rounds.append(measure(ts, tex, found, ours))
    rows, overhead = combine(rounds)
    # Per call, small N: random queries, clamp, rgba32float.
    q_all = np.load(os.path.join(DATA, "queries_random.npy"))
    small = []
    for n in [1, 1000, 100_000]:
        q = np.ascontiguousarray(q_all[:n])
        call, _, timed, inner = ours(tex["rgba32float"], q, "clamp", "rgba32float")
        row = {"n": n, "texsample (Python)": per_call_us(call),
               "texsample (library call inside)": per_call_inner_us(timed, inner)}
        for name, _, storages, wraps, setup, _ in found:
            try:
                pc, _ = setup(tex["rgba32float"], q, "clamp", "rgba32float")
                row[name] = per_call_us(pc)
            except Exception as e:  # noqa: BLE001
                print(f"python-peers: {name} at N = {n} failed ({e})", flush=True)
        small.append(row)
        print(f"N = {n}: " + ", ".join(f"{k} {v:.1f} us" for k, v in row.items() if k != "n"), flush=True)
    cpu = cpu_name()
    lines = [
        f"texsample's Python module beside the peers, one process, the same arrays: the 2D benchmark's "
        f"data (1024x1024, 2^22 queries), bilinear, {threads} threads, host wall time, median of {RUNS} "
        f"after a warm-up; errors against the f64 reference (every {P.STRIDE}th query). CPU: {cpu}.",
        "",
        f"Each peer alternates with texsample in blocks (5 rounds of: {PAUSE} s of rest, one untimed call, 4 timed, "
        "for each; the rest because Dr.Jit's threads spin on after a call and slow whatever runs next); "
        "'texsample beside' is ours in those blocks, and the ratio is of the two medians (texsample / peer, in speed). "
        f"The whole table is measured {n_rounds} times (the machine's noise moves whole phases): Mq/s and ratios are "
        "medians over those rounds, the ratio's range beside it.",
        "",
        "| workload | wrap | storage | library | Mq/s | max error | RMS error | texsample beside, Mq/s | texsample / peer (range) |",
        "|---|---|---|---|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        if r["library"].startswith("texsample"):
            rng = ""
        else:
            rng = f" ({r['ratio_min']:.2f} - {r['ratio_max']:.2f})"
        lines.append(f"| {r['workload']} | {r['wrap']} | {r['storage']} | {r['library']} | {r['mqps']:.1f} | "
                     f"{r['max_error']:.1e} | {r['rms_error']:.1e} | {r['texsample_mqps']:.1f} | {r['ratio']:.2f}x{rng} |")
    lines += ["", "The binding's overhead at 2^22 queries (each of 15 calls timed from Python and inside the "
              "module, around `sample_2d_into`; overhead = median of the calls' ratios - 1; median over the "
              "rounds, the largest round beside it):", "",
              "| workload | wrap | storage | from Python Mq/s | inside Mq/s | overhead (largest) |",
              "|---|---|---|---:|---:|---:|"]
    for o in overhead:
        lines.append(f"| {o['workload']} | {o['wrap']} | {o['storage']} | {o['python_mqps']:.1f} | "
                     f"{o['inside_mqps']:.1f} | {100 * o['overhead']:+.1f}% ({100 * o['overhead_max']:+.1f}%) |")
    names = [k for k in small[0] if k != "n"]
    lines += ["", "Microseconds a call (random queries, clamp, rgba32float):", "",
              "| N | " + " | ".join(names) + " |", "|---:|" + "---:|" * len(names)]
    for r in small:
        lines.append(f"| {r['n']} | " + " | ".join(f"{r.get(k, float('nan')):.1f}" for k in names) + " |")
    out_dir = os.environ.get("TEXSAMPLE_PEERS_RESULTS", os.path.join(ROOT, "bench-results"))
    os.makedirs(out_dir, exist_ok=True)
    with open(os.path.join(out_dir, "python-peers.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    with open(os.path.join(out_dir, "python-peers.json"), "w") as f:
        json.dump({"cpu": cpu, "threads": threads, "runs": RUNS, "rounds": n_rounds, "rows": rows, "overhead": overhead,
                   "per_call_us": small}, f, indent=1)
    print("\n".join(lines))
    print(f"wrote {out_dir}/python-peers.md and python-peers.json")


if __name__ == "__main__":
    main()
