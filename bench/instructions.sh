#!/usr/bin/env bash
# Instruction counts (valgrind --tool=callgrind) of whole lucent runs on the SPD scenes at a small
# resolution, one thread: they repeat exactly on a noisy machine, so they measure small changes.
# Usage: bench/instructions.sh [RES] [scene ...]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
res="${1:-128}"; shift || true
scenes=("$@"); [ ${#scenes[@]} -eq 0 ] && scenes=(balls gears mount rings teapot tetra tree lattice shells)
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
total=0
for s in "${scenes[@]}"; do
  valgrind --tool=callgrind --callgrind-out-file="$tmp/cg.$s" "$root/target/release/lucent" render \
    "$root/../shared/scenes/spd/$s.nff" -o "$tmp/$s.png" --width "$res" --height "$res" --threads 1 --quiet 2>"$tmp/log.$s"
  ir=$(grep -E "^(summary|totals):" "$tmp/cg.$s" | head -1 | awk '{print $2}')
  printf "%-10s %15s\n" "$s" "$ir"
  total=$((total + ir))
done
printf "%-10s %15s\n" total "$total"
