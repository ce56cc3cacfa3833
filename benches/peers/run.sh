#!/usr/bin/env bash
# One run: our 2D benchmark (it writes its texture, queries and f64 reference for the peers, and
# its own rows to target/peers-run/), then the peers (Dr.Jit, OpenCV, torch) on that data, in their
# own venv (benches/peers/peers.py), beside our CPU rows of the same run.
# Writes bench-results/peers.{md,json} (quick mode, TEXSAMPLE_BENCH_QUICK=1: target/bench-quick/).
# The bench's GPU rows are left out (TEXSAMPLE_BENCH_CPU_ONLY=1): the peers run on the CPU.
set -euo pipefail
cd "$(dirname "$0")/../.."
export TEXSAMPLE_BENCH_DUMP="$PWD/target/peers-data" TEXSAMPLE_PEERS_DATA="$PWD/target/peers-data"
export TEXSAMPLE_BENCH_OUT="$PWD/target/peers-run" TEXSAMPLE_BENCH_CPU_ONLY=1
export TEXSAMPLE_PEERS_OURS="$TEXSAMPLE_BENCH_OUT"
if [ -n "${TEXSAMPLE_BENCH_QUICK:-}" ] && [ "${TEXSAMPLE_BENCH_QUICK}" != 0 ]; then
  export TEXSAMPLE_PEERS_RESULTS="$PWD/target/bench-quick"
fi
cargo bench --bench sample2d
python3 benches/peers/peers.py
