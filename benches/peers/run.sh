#!/usr/bin/env bash
# Rounds (TEXSAMPLE_PEERS_ROUNDS, default 3) of: our 2D benchmark (its CPU rows; the first round
# also writes the texture, queries and f64 reference for the peers), then the peers (Dr.Jit,
# OpenCV, torch) on that data, in their own venv (benches/peers/peers.py), beside our rows of the
# same round; then one table from all rounds (`peers.py combine`): the machine's noise moves
# whole phases of a run, so the ratio is taken per round and its median reported with its range.
# Writes bench-results/peers.{md,json} (quick mode, TEXSAMPLE_BENCH_QUICK=1: target/bench-quick/);
# each round's files stay in target/peers-run/rK/.
# The bench's GPU rows are left out (TEXSAMPLE_BENCH_CPU_ONLY=1): the peers run on the CPU.
set -euo pipefail
cd "$(dirname "$0")/../.."
export TEXSAMPLE_PEERS_DATA="$PWD/target/peers-data" TEXSAMPLE_BENCH_CPU_ONLY=1
final="$PWD/bench-results"
if [ -n "${TEXSAMPLE_BENCH_QUICK:-}" ] && [ "${TEXSAMPLE_BENCH_QUICK}" != 0 ]; then
  final="$PWD/target/bench-quick"
fi
rounds=${TEXSAMPLE_PEERS_ROUNDS:-3}
dirs=()
for r in $(seq "$rounds"); do
  dir="$PWD/target/peers-run/r$r"
  mkdir -p "$dir"
  dirs+=("$dir")
  if [ "$r" = 1 ]; then export TEXSAMPLE_BENCH_DUMP="$TEXSAMPLE_PEERS_DATA"; else unset TEXSAMPLE_BENCH_DUMP; fi
  echo "peers: round $r of $rounds"
  TEXSAMPLE_BENCH_OUT="$dir" cargo bench --bench sample2d
  TEXSAMPLE_PEERS_OURS="$dir" TEXSAMPLE_PEERS_RESULTS="$dir" python3 benches/peers/peers.py
done
python3 benches/peers/peers.py combine "$final" "${dirs[@]}"
