#!/usr/bin/env bash
# Runs a fixed set of `fopid` jobs and writes their outputs under OUT, so that two builds (say,
# a commit before a refactoring and one after) can be compared file by file with
# tests/outputs/compare.py: every built-in scenario on both plants (`simulate`, through the
# FMU) and a seeded 10 x 5 `tune` on each plant.
#
# Usage: tests/outputs/fingerprint.sh OUT [FOPID]   (FOPID default: target/release/fopid)
set -euo pipefail
out="${1:?usage: $0 OUT [FOPID]}"
fopid="${2:-$(cd "$(dirname "$0")/../.." && pwd)/target/release/fopid}"
mkdir -p "$out"
export RUST_BACKTRACE=0
for s in $("$fopid" scenarios | awk '{print $1}'); do
  for p in paper rapier; do
    "$fopid" simulate --scenario "$s" --plant "$p" --out "$out/simulate/$s-$p" >/dev/null 2>&1 \
      || echo "simulate $s $p failed (exit $?)" >>"$out/failures.txt"
    rm -f "$out/simulate/$s-$p/FopidController.fmu"
  done
done
# Seeds that find gains in 10 x 5 (with the default bounds most 10-particle swarms on the paper
# plant diverge everywhere at h = 1 ms; seed 2 does not).
for ps in paper:2 rapier:7; do
  p="${ps%%:*}" seed="${ps##*:}"
  "$fopid" tune --scenario circular --plant "$p" --particles 10 --iterations 5 --seed "$seed" \
    --threads 2 --out "$out/tune/circular-$p" >/dev/null 2>&1 \
    || echo "tune circular $p failed (exit $?)" >>"$out/failures.txt"
done
echo "outputs in $out"
