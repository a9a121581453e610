#!/usr/bin/env bash
# Whole-process timing of a 4096 x 4096 height field against 3,000 spheres, both 512 x 512, spp 1
# (docs/performance.md, "Height fields"). Writes the scenes with make_scenes.py (once: delete
# OUT_DIR to redo them), then runs hyperfine on the two renders, and on the same scenes at
# 16 x 16, which is nearly only the loading, and prints each scene's peak memory (GNU time).
#
#   LUCENT=target/release/lucent bash bench/height_field/run.sh [OUT_DIR] [THREADS]
#
# OUT_DIR defaults to /tmp/lucent-hf-bench, THREADS to 2.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../.." && pwd)
lucent=${LUCENT:-target/release/lucent}
if [[ $lucent != /* ]]; then
    if [[ -x $lucent ]]; then lucent=$(pwd)/$lucent; else lucent=$root/$lucent; fi
fi
[[ -x $lucent ]] || { echo "run.sh: no lucent binary at $lucent (set LUCENT)" >&2; exit 2; }
command -v hyperfine >/dev/null || { echo "run.sh: hyperfine not found" >&2; exit 2; }
out=${1:-/tmp/lucent-hf-bench}
threads=${2:-2}

if [[ ! -f $out/terrain.png || ! -f $out/spheres.yaml ]]; then
    python3 "$here/make_scenes.py" "$out" 4096
fi
cd "$out"
render() { echo "$lucent render $1.yaml -o $1$2.png -q --threads $threads $3"; }
hyperfine --warmup 1 --runs 10 -N --export-markdown "$out/hyperfine.md" \
    "$(render height_field '' '')" "$(render spheres '' '')" \
    "$(render height_field _16 '--width 16 --height 16')" \
    "$(render spheres _16 '--width 16 --height 16')"
for scene in height_field spheres; do
    "$lucent" render "$scene.yaml" -o "$scene.png" -q --threads "$threads" --stats-json "$scene.json"
    rss=$( { /usr/bin/time -v "$lucent" render "$scene.yaml" -o "$scene.png" -q \
        --threads "$threads"; } 2>&1 | awk '/Maximum resident/ { print $6 }')
    echo "$scene: peak RSS $rss KiB; $(python3 -c "import json; d = json.load(open('$scene.json')); print(', '.join(f'{k} {d[k]}' for k in ('parse_seconds', 'render_seconds', 'total_rays')))")"
done
