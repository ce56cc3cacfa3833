#!/usr/bin/env bash
# Our backward bench (CPU rows; it also writes its data and f64 adjoints for the peers), then
# torch's grid_sample backward and Dr.Jit's texture AD on that data in peers.py's venv
# (benches/peers/backward.py), beside our rows of the same run. Writes
# bench-results/backward.{md,json} and backward-peers.{md,json} (quick mode,
# TEXSAMPLE_BENCH_QUICK=1: under target/bench-quick/).
set -euo pipefail
cd "$(dirname "$0")/../.."
export TEXSAMPLE_PEERS_DATA="$PWD/target/peers-data-backward" TEXSAMPLE_BENCH_CPU_ONLY=1
out="$PWD/bench-results"
if [ -n "${TEXSAMPLE_BENCH_QUICK:-}" ] && [ "${TEXSAMPLE_BENCH_QUICK}" != 0 ]; then
  out="$PWD/target/bench-quick"
fi
TEXSAMPLE_BENCH_DUMP="$TEXSAMPLE_PEERS_DATA" TEXSAMPLE_BENCH_OUT="$out" cargo bench --bench backward
TEXSAMPLE_PEERS_OURS="$out" TEXSAMPLE_PEERS_RESULTS="$out" python3 benches/peers/backward.py
