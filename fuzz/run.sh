#!/usr/bin/env bash
# Coverage-guided fuzzing of lucent's readers with libFuzzer (cargo-fuzz, nightly toolchain).
#   fuzz/run.sh [TARGET...]      targets: nff native obj ply gltf tachyon expression image (default: all)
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
[ ${#targets[@]} -gt 0 ] || targets=(nff native obj ply gltf tachyon expression image)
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
seed corpus/gltf ../scenes/*.gltf
# The same model as GLB (its first buffer, a data URI, moved into the BIN chunk).
python3 - ../scenes/gltf-instancing.gltf corpus/gltf/instancing.glb <<'PY' || true
import base64, json, struct, sys
doc = json.load(open(sys.argv[1]))
uri = doc["buffers"][0].pop("uri")
binary = base64.b64decode(uri.split(",", 1)[1])
text = json.dumps(doc, separators=(",", ":")).encode()
text += b" " * (-len(text) % 4)
binary += b"\0" * (-len(binary) % 4)
body = struct.pack("<I4s", len(text), b"JSON") + text + struct.pack("<I4s", len(binary), b"BIN\0") + binary
open(sys.argv[2], "wb").write(struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body)
PY
seed corpus/tachyon ../scenes/*.dat
python3 ../bench/tachyon/molecule.py corpus/tachyon/molecule-12.dat --atoms 12 --size 8 6 >/dev/null || true
cat > corpus/tachyon/every-object <<'DAT'
BEGIN_SCENE
RESOLUTION 8 6
SHADER_MODE FULL SHADOW_FILTER_OFF TRANS_MAX_SURFACES 2 FOG_VMD
  AMBIENT_OCCLUSION AMBIENT_COLOR 0.2 0.2 0.2 RESCALE_DIRECT 0.8 SAMPLES 4
END_SHADER_MODE
CAMERA PROJECTION PERSPECTIVE_DOF FOCALLENGTH 4 APERTURE 8 ZOOM 1.0 ASPECTRATIO 1.0
  ANTIALIASING 0 RAYDEPTH 4 CENTER 0 0 -5 VIEWDIR 0 0 1 UPDIR 0 1 0
END_CAMERA
LIGHT CENTER 4 4 -4 RAD 0.1 ATTENUATION CONSTANT 1 LINEAR 0 QUADRATIC 0.1 COLOR 1 1 1
SPOTLIGHT CENTER 0 3 0 RAD 0 DIRECTION 0 -1 0 FALLOFF_START 10 FALLOFF_END 20 COLOR 1 1 1
BACKGROUND_GRADIENT SKY_SPHERE UPDIR 0 1 0 TOPVAL 1 BOTTOMVAL -1 TOPCOLOR 0 0 1 BOTTOMCOLOR 1 1 1
FOG EXP START 0 END 10 DENSITY 0.1 COLOR 0.5 0.5 0.5
TEXDEF red AMBIENT 0.1 DIFFUSE 0.8 SPECULAR 0 OPACITY 1 PHONG PLASTIC 0.5 PHONG_SIZE 40 COLOR 1 0 0 TEXFUNC 0
TEXALIAS rouge red
SPHERE CENTER 0 0 0 RAD 1 red
CYLINDER CENTER 0 0 0 AXIS 0 1 0 RAD 0.1 rouge
RING CENTER 0 0 1 NORMAL 0 0 1 INNER 0.1 OUTER 0.5 TEXTURE AMBIENT 0 DIFFUSE 1 SPECULAR 0.5 OPACITY 0.5 TRANSMODE R3D COLOR 0 1 0 TEXFUNC 1 CENTER 0 0 0 ROTATE 0 0 0 SCALE 1 1 1
PLANE CENTER 0 -2 0 NORMAL 0 1 0 red
TRI V0 0 0 0 V1 1 0 0 V2 0 1 0 red
STRI V0 0 0 0 V1 1 0 0 V2 0 1 0 N0 0 0 1 N1 0 0 1 N2 0 0 1 red
START_CLIPGROUP NUMPLANES 1 0 0 1 0
VERTEXARRAY NUMVERTS 4 COORDS 0 0 0 1 0 0 0 1 0 1 1 0 NORMALS 0 0 1 0 0 1 0 0 1 0 0 1
COLORS 1 0 0 0 1 0 0 0 1 1 1 1 TEXTURE AMBIENT 1 DIFFUSE 0 SPECULAR 0 OPACITY 1 COLOR 1 1 1 TEXFUNC 0
TRISTRIP 4 0 1 2 3 TRIMESH 1 3 2 1 END_VERTEXARRAY
END_CLIPGROUP
END_SCENE
DAT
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
