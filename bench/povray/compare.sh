#!/usr/bin/env bash
# Render every scene pair in bench/povray/ (NAME.yaml with lucent, NAME.pov with POV-Ray) at
# 320 x 240, one ray per pixel centre, and compare the silhouettes: see docs/povray-comparison.md.
#
#   LUCENT=target/release/lucent bash bench/povray/compare.sh [NAME...]
#
# LUCENT: the lucent binary (default target/release/lucent, relative to the repository root).
# KEEP_IMAGES=DIR keeps the images (NAME.lucent.png, NAME.povray.png) there; otherwise they go to
# a temporary folder under /tmp (Debian's povray.conf permits writing there) that is removed.
# Prints a markdown table; exits 1 when a pair differs by more than edge pixels.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../.." && pwd)

lucent=${LUCENT:-target/release/lucent}
if [[ $lucent != /* ]]; then
    if [[ -x $lucent ]]; then lucent=$(pwd)/$lucent; else lucent=$root/$lucent; fi
fi
[[ -x $lucent ]] || { echo "compare.sh: no lucent binary at $lucent (set LUCENT)" >&2; exit 2; }
if ! command -v povray >/dev/null; then
    echo "compare.sh: povray not found (apt-get install -y povray)" >&2
    exit 2
fi

if [[ -n ${KEEP_IMAGES:-} ]]; then
    out=$(mkdir -p "$KEEP_IMAGES" && cd "$KEEP_IMAGES" && pwd)
else
    out=$(mktemp -d /tmp/lucent-povray.XXXXXX)
    trap 'rm -rf "$out"' EXIT
fi

if (($#)); then
    names=("$@")
else
    names=()
    for f in "$here"/*.yaml; do names+=("$(basename "$f" .yaml)"); done
fi

# POV-Ray may only read from /tmp, the current directory and a few others (Debian's
# povray.conf), so the height field images go into its working folder: hf_*.tga from here and
# the SPD's sombrero (hf000.tga; the hf_sombrero pairs fail to load without it).
cp "$here"/*.tga "$out"/
spd_pov=$root/../shared/scenes/spd/pov
if [[ -f $spd_pov/hf000.tga ]]; then cp "$spd_pov/hf000.tga" "$out"/; fi

echo "lucent: $lucent" >&2
echo "povray: $(povray --version 2>&1 | grep -m1 '^POV-Ray')" >&2
for n in "${names[@]}"; do
    if [[ ! -f $here/$n.yaml || ! -f $here/$n.pov ]]; then
        echo "compare.sh: no pair $here/$n.yaml, $n.pov" >&2
        exit 2
    fi
    if ! "$lucent" render "$here/$n.yaml" -o "$out/$n.lucent.png" --width 320 --height 240 --spp 1 -q
    then
        echo "compare.sh: lucent failed on $n.yaml (does $lucent read the YAML format?)" >&2
        exit 2
    fi
    # -A: no antialiasing (one ray through each pixel centre, like lucent's --spp 1).
    if ! (cd "$out" && povray "+I$here/$n.pov" "+O$out/$n.povray.png" +W320 +H240 +FN -A -D \
            -GA +WL0 Display=off >"$out/$n.povray.log" 2>&1); then
        echo "compare.sh: povray failed on $n.pov:" >&2
        tail -20 "$out/$n.povray.log" >&2
        exit 2
    fi
done

python3 "$here/masks.py" "$out" "${names[@]}"
