#!/usr/bin/env bash
# Coverage-guided fuzzing of lucent's readers with libFuzzer (cargo-fuzz, nightly toolchain).
#   fuzz/run.sh [TARGET...]      targets: nff native obj ply expression image (default: all)
# Each target runs until FUZZ_RUNS executions (default 10,000,000) or FUZZ_SECONDS (default 3600),
# whichever comes first, on FUZZ_JOBS parallel workers (default 1), seeded from the repository's
# scenes and the small SPD scenes, with the dictionaries in fuzz/dict/. Crashes, timeouts and
# out-of-memory inputs land in fuzz/artifacts/TARGET/; logs and a summary line per target in
# fuzz/results/. Every crash found becomes a regression test (see docs/robustness.md).
set -euo pipefail
cd "$(dirname "$0")"
runs=${FUZZ_RUNS:-10000000}
seconds=${FUZZ_SECONDS:-3600}
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(nff native obj ply expression image)
command -v cargo-fuzz >/dev/null || cargo install cargo-fuzz
rustup toolchain list | grep -q nightly || rustup toolchain install nightly --profile minimal
shared=../../shared/scenes/spd
mkdir -p results
seed() { # seed DIR FILES...: copy the small seed inputs (missing ones are skipped)
  local dir=$1; shift; mkdir -p "$dir"
  for f in "$@"; do [ -f "$f" ] && [ "$(stat -c %s "$f")" -le 60000 ] && cp "$f" "$dir/" || true; done
}
seed corpus/nff ../scenes/*.nff "$shared"/*.nff
seed corpus/native ../scenes/*.yaml ../scenes/common/*.yaml
seed corpus/obj ../scenes/models/*.obj
seed corpus/ply ../scenes/models/*.ply
seed corpus/image ../scenes/models/*.png "$shared"/pov/*.tga
mkdir -p corpus/expression
printf 'x^2 + y^2 + z^2 - 1' > corpus/expression/sphere
printf '(sqrt(x*x + y*y) - 0.7)^2 + z*z - 0.09' > corpus/expression/torus
printf 'sin(x*a)*cos(y) + sin(y)*cos(z) + sin(z)*cos(x)' > corpus/expression/gyroid
printf 'min(max(abs(x), abs(y)), abs(z)) - 0.5 + 0.2*noise3d(2*x, 2*y, 2*z)' > corpus/expression/noise
printf 'atan2(y, x) + pow(abs(z), 1.5) - mod(floor(x) + ceil(y), 2) + exp(-x) * log(1 + y*y)' > corpus/expression/functions
[ "${FUZZ_BUILD:-1}" = 0 ] || cargo +nightly fuzz build -O
# The built binaries run directly, so editing the library during a long run does not rebuild them.
bin=target/x86_64-unknown-linux-gnu/release
for target in "${targets[@]}"; do
  mkdir -p "artifacts/$target"
  log="results/$target.log"
  start=$(date +%s)
  "$bin/$target" "corpus/$target" \
    -runs="$runs" -max_total_time="$seconds" -dict="dict/$target.dict" \
    -artifact_prefix="artifacts/$target/" -rss_limit_mb=2048 -timeout=20 -max_len=65536 -print_final_stats=1 \
    ${FUZZ_JOBS:+-fork=$FUZZ_JOBS} >"$log" 2>&1 && status=clean || status="FOUND (exit $?)"
  end=$(date +%s)
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1)
  echo "$(date -u +%F) $target: ${execs:-?} executions in $((end - start)) s, $cov, $status" | tee -a results/summary.txt
done
