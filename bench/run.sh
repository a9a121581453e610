#!/usr/bin/env bash
# Benchmark lucent against Tachyon and POV-Ray on the SPD scenes in ../shared.
# See bench/README.md. Works from any cwd.
set -euo pipefail

BENCH_DIR="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$BENCH_DIR/.." && pwd)"
SHARED="${LUCENT_SHARED:-$ROOT/../shared}"

usage() {
    cat <<EOF
usage: bench/run.sh [options]

  --no-build          do not run 'cargo build --release -p lucent-cli' first
  --runs N            runs per program and scene (default 5)
  --scenes a,b,c      only these scenes (classic: balls,gears,mount,rings,teapot,tetra,tree,lattice,shells;
                      scale: balls5,balls6,tetra8,teapot40,mount10; naming a scale scene runs it)
  --scale             add the scale scenes (slow; Tachyon is the only peer there)
  --threads N         render threads for every program (default 2)
  --timeout S         kill a run after S seconds and mark it fail (default 1800, 0 = none)
  --keep-images DIR   keep the rendered images in DIR (default: a temp dir, removed)
  --no-install        do not apt-get install missing peers
  --lucent BIN        benchmark this lucent binary (default target/release/lucent)
  -h, --help          this text

Writes the Markdown table to stdout and to bench/results/latest.md.
EOF
}

BUILD=1
INSTALL=1
KEEP=""
PY_ARGS=()
while [[ $# -gt 0 ]]; do
    case "$1" in
        --no-build) BUILD=0 ;;
        --no-install) INSTALL=0 ;;
        --scale) PY_ARGS+=(--scale) ;;
        --runs|--scenes|--threads|--timeout|--lucent)
            [[ $# -ge 2 ]] || { echo "run.sh: $1 needs a value" >&2; exit 2; }
            PY_ARGS+=("$1" "$2"); shift ;;
        --runs=*|--scenes=*|--threads=*|--timeout=*|--lucent=*) PY_ARGS+=("$1") ;;
        --keep-images)
            [[ $# -ge 2 ]] || { echo "run.sh: $1 needs a value" >&2; exit 2; }
            KEEP="$2"; shift ;;
        --keep-images=*) KEEP="${1#*=}" ;;
        -h|--help) usage; exit 0 ;;
        *) echo "run.sh: unknown option: $1" >&2; usage >&2; exit 2 ;;
    esac
    shift
done

if [[ ! -d "$SHARED/scenes/spd" ]]; then
    echo "run.sh: $SHARED/scenes/spd not found (the shared/ folder must sit beside the checkout," \
         "or set LUCENT_SHARED)" >&2
    exit 1
fi
SHARED="$(cd "$SHARED" && pwd)"
command -v python3 >/dev/null || { echo "run.sh: python3 is required" >&2; exit 1; }

# 1. build ---------------------------------------------------------------------------------
if [[ $BUILD -eq 1 ]]; then
    echo "== cargo build --release -p lucent-cli" >&2
    if ! (cd "$ROOT" && cargo build --release -p lucent-cli); then
        echo "run.sh: build failed (use --no-build to benchmark an existing binary)" >&2
        exit 1
    fi
fi

# 2. peers -----------------------------------------------------------------------------------
if [[ $INSTALL -eq 1 ]]; then
    missing=()
    command -v tachyon   >/dev/null || missing+=(tachyon)
    command -v povray    >/dev/null || missing+=(povray)
    command -v hyperfine >/dev/null || missing+=(hyperfine)
    [ -x /usr/bin/time ] || missing+=(time)
    if [[ ${#missing[@]} -gt 0 ]]; then
        SUDO=()
        [[ $(id -u) -eq 0 ]] || SUDO=(sudo -n)
        echo "== installing ${missing[*]} with apt-get" >&2
        if command -v apt-get >/dev/null \
           && ${SUDO[@]+"${SUDO[@]}"} apt-get update -qq >&2 \
           && DEBIAN_FRONTEND=noninteractive ${SUDO[@]+"${SUDO[@]}"} apt-get install -y -qq "${missing[@]}" >&2; then
            :
        else
            echo "run.sh: could not install ${missing[*]}; those that are still missing are skipped" >&2
        fi
    fi
fi
for p in tachyon povray; do
    command -v "$p" >/dev/null || echo "run.sh: $p not found: its column will show n/a" >&2
done

# 3. scratch space -------------------------------------------------------------------------
# Under /tmp: Debian's povray.conf always permits read+write there.
TMP="$(mktemp -d /tmp/lucent-bench.XXXXXX)"
cleanup() { rm -rf -- "$TMP"; }
trap cleanup EXIT
IMG_ARGS=()
if [[ -n "$KEEP" ]]; then
    mkdir -p -- "$KEEP"
    IMG_ARGS=(--images "$(cd "$KEEP" && pwd)")
fi

mkdir -p "$BENCH_DIR/results"

# 4. run -----------------------------------------------------------------------------------
python3 "$BENCH_DIR/report.py" run \
    --root "$ROOT" --shared "$SHARED" --tmp "$TMP" \
    --out "$BENCH_DIR/results/latest.md" \
    ${IMG_ARGS[@]+"${IMG_ARGS[@]}"} ${PY_ARGS[@]+"${PY_ARGS[@]}"}
