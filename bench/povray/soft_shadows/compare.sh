#!/usr/bin/env bash
# Render the soft-shadow pair (area_light.yaml with lucent, area_light.pov with POV-Ray) at
# 320 x 240 and compare the shading: see docs/povray-comparison.md, "Soft shadows".
#
#   LUCENT=target/release/lucent bash bench/povray/soft_shadows/compare.sh
#
# Prints the mean and 99th-percentile absolute difference (0-255), the fraction of pixels within
# 4 and 12 levels, and a row of the floor across the box's penumbra from both images.
# KEEP_IMAGES=DIR keeps area_light.lucent.png and area_light.povray.png there.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../../.." && pwd)
lucent=${LUCENT:-target/release/lucent}
if [[ $lucent != /* ]]; then
    if [[ -x $lucent ]]; then lucent=$(pwd)/$lucent; else lucent=$root/$lucent; fi
fi
[[ -x $lucent ]] || { echo "compare.sh: no lucent binary at $lucent (set LUCENT)" >&2; exit 2; }
command -v povray >/dev/null || { echo "compare.sh: povray not found" >&2; exit 2; }
if [[ -n ${KEEP_IMAGES:-} ]]; then
    out=$(mkdir -p "$KEEP_IMAGES" && cd "$KEEP_IMAGES" && pwd)
else
    out=$(mktemp -d /tmp/lucent-soft.XXXXXX)
    trap 'rm -rf "$out"' EXIT
fi
"$lucent" render "$here/area_light.yaml" -o "$out/area_light.lucent.png" --spp 1 -q
# -A: one ray per pixel centre; File_Gamma=1.0: linear values, as lucent writes them.
(cd "$out" && povray "+I$here/area_light.pov" "+O$out/area_light.povray.png" +W320 +H240 +FN \
    -A -D -GA +WL0 Display=off File_Gamma=1.0 >"$out/povray.log" 2>&1) ||
    { tail -20 "$out/povray.log" >&2; exit 2; }
python3 - "$out/area_light.lucent.png" "$out/area_light.povray.png" <<'PY'
import sys
import numpy as np
from PIL import Image
a = np.asarray(Image.open(sys.argv[1]).convert("RGB")).astype(int)
b = np.asarray(Image.open(sys.argv[2]).convert("RGB")).astype(int)
d = np.abs(a - b).max(axis=2)
print(f"mean |difference| {d.mean():.2f} / 255, 99th percentile {np.percentile(d, 99):.0f}, "
      f"max {d.max()}; within 4: {(d <= 4).mean():.1%}, within 12: {(d <= 12).mean():.1%}")
row = 200
print(f"floor row {row}, every 16th column (green channel), lucent / POV-Ray:")
print(" ".join(f"{v:3d}" for v in a[row, ::16, 1]))
print(" ".join(f"{v:3d}" for v in b[row, ::16, 1]))
PY
