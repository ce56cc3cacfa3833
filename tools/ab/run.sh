#!/usr/bin/env bash
# A/B of the CPU benchmarks in one alternating run: base and new bench binaries, one after the
# other in each round (base first in odd rounds, new first in even ones), so both see the same
# machine. Usage:
#   tools/ab/run.sh BASE_DIR NEW_DIR OUT_DIR ROUNDS BENCH...
# BASE_DIR and NEW_DIR are checkouts whose `cargo build --release --benches` is done; each bench
# runs in quick mode, CPU rows only, from its checkout (its relative paths), writing JSON under
# OUT_DIR/round-K/{base,new}/. Then: python3 tools/ab/compare.py OUT_DIR.
set -euo pipefail
base=$1; new=$2; out=$3; rounds=$4; shift 4
bin() { ls -t "$1"/target/release/deps/"$2"-* | grep -v '\.d$' | head -1; }
for k in $(seq 1 "$rounds"); do
  for b in "$@"; do
    order="base new"; [ $((k % 2)) = 0 ] && order="new base"
    for side in $order; do
      dir=$base; [ "$side" = new ] && dir=$new
      o="$out/round-$k/$side"; mkdir -p "$o"
      ( cd "$dir" && TEXSAMPLE_BENCH_QUICK=1 TEXSAMPLE_BENCH_CPU_ONLY=1 TEXSAMPLE_BENCH_OUT="$o" \
          "$(bin "$dir" "$b")" > "$o/$b.log" 2>&1 )
      echo "round $k $b $side done"
    done
  done
done
