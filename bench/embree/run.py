#!/usr/bin/env python3
"""Ray for ray against Embree 3: the same rays through lucent's BVH and through Embree, on 1 and 2
threads, with every hit checked (bench/embree/README.md).

    bench/embree/run.py [--size 512] [--repeat 5] [--rounds 2] [--spheres 1000000]
                        [--baseline LUCENT_RAYS] [--lucent-rays LUCENT_RAYS] [SCENE ...]

Default scenes: teapot40 and mount10 from ../shared/scenes/spd/scale/ and a random-sphere scene.
Builds `lucent-rays` (cargo, crates/lucent-bench) and `embree_rays` (g++ against Debian's
libembree-dev), then runs the two programs alternately `--rounds` times per scene and keeps each
program's best median. Prints a Markdown table and writes it to bench/results/embree-DATE.md.
`--baseline` also runs another build's lucent-rays binary in every round (interleaved, so both
see the same machine) and adds its rates as "before" columns.
"""
import argparse
import datetime
import json
import os
import struct
import subprocess
import sys
import tempfile
from array import array

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
SCALE = os.path.join(ROOT, "..", "shared", "scenes", "spd", "scale")
MISS = 0xFFFFFFFF


def build(out_dir, lucent_rays=None):
    if not lucent_rays:
        subprocess.run(["cargo", "build", "--release", "--quiet", "-p", "lucent-bench", "--bin", "lucent-rays"],
                       cwd=ROOT, check=True)
    embree = os.path.join(out_dir, "embree_rays")
    subprocess.run(["g++", "-O3", "-march=native", "-std=c++17",
                    os.path.join(ROOT, "bench", "embree", "embree_rays.cpp"),
                    "-o", embree, "-lembree3", "-lpthread"], check=True)
    target = os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target"))
    return lucent_rays or os.path.join(target, "release", "lucent-rays"), embree


def hits(path, count):
    data = array("I")
    values = array("f")
    with open(path, "rb") as f:
        data.frombytes(f.read(4 * count))
        values.frombytes(f.read(4 * count))
    return data, values


def ray_count(path):
    with open(path, "rb") as f:
        return struct.unpack("<I", f.read(4))[0]


def check(work, ray_set):
    """(same, ties, differ): same primitive (or both miss / same occlusion) and t within 1e-3
    relative; ties are other primitives at the same t (a shared edge or vertex)."""
    n = ray_count(os.path.join(work, f"rays_{ray_set}.bin"))
    lucent, lucent_t = hits(os.path.join(work, f"lucent_hits_{ray_set}.bin"), n)
    embree, embree_t = hits(os.path.join(work, f"embree_hits_{ray_set}.bin"), n)
    same = ties = differ = 0
    for a, ta, b, tb in zip(lucent, lucent_t, embree, embree_t):
        close = (a == MISS and b == MISS) or (a != MISS and b != MISS and abs(ta - tb) <= 1e-3 * max(1.0, abs(ta)))
        if a == b and close:
            same += 1
        elif close:
            ties += 1
        else:
            differ += 1
    return n, same, ties, differ


def best(reports, key):
    return max(r[key] for r in reports) if "mrays" in key else min(r[key] for r in reports)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("scenes", nargs="*")
    parser.add_argument("--size", type=int, default=512)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--spheres", type=int, default=1000000)
    parser.add_argument("--baseline", help="another lucent-rays binary, run interleaved for 'before' columns")
    parser.add_argument("--lucent-rays", help="a lucent-rays binary already built (skips the cargo build)")
    args = parser.parse_args()
    scenes = args.scenes or [os.path.join(SCALE, "teapot40.nff"), os.path.join(SCALE, "mount10.nff.gz"),
                             f"spheres:{args.spheres}"]
    work_root = tempfile.mkdtemp(prefix="lucent-embree-")
    lucent_bin, embree_bin = build(work_root, args.lucent_rays)
    rows = []
    with open("/proc/loadavg") as f:
        load_before = f.read().split()[0]
    for scene in scenes:
        name = scene.split(":")[0] + scene.split(":")[1] if scene.startswith("spheres:") else \
            os.path.basename(scene).split(".")[0]
        work = os.path.join(work_root, name)
        source = ["--spheres", scene.split(":")[1]] if scene.startswith("spheres:") else [scene]
        lucent_reports, embree_reports, baseline_reports = [], [], []
        for _ in range(args.rounds):
            if args.baseline:
                out = subprocess.run([args.baseline, *source, work + "-baseline", "--size", str(args.size),
                                      "--repeat", str(args.repeat)], check=True, capture_output=True, text=True).stdout
                baseline_reports.append(json.loads(out))
            out = subprocess.run([lucent_bin, *source, work, "--size", str(args.size), "--repeat", str(args.repeat)],
                                 check=True, capture_output=True, text=True).stdout
            lucent_reports.append(json.loads(out))
            out = subprocess.run([embree_bin, work, "--repeat", str(args.repeat)],
                                 check=True, capture_output=True, text=True).stdout
            embree_reports.append(json.loads(out))
        info = lucent_reports[-1]
        prims = info["triangles"] + info["spheres"]
        for ray_set in ["primary", "shadow", "bounce"]:
            n, same, ties, differ = check(work, ray_set)
            for threads in [1, 2]:
                key = f"{ray_set}_mrays_{threads}"
                ours, theirs = best(lucent_reports, key), best(embree_reports, key)
                before = []
                if baseline_reports:
                    old = best(baseline_reports, key)
                    before = [f"{old:.2f}", f"{old / theirs:.2f}"]
                rows.append([name, ray_set, threads, n, f"{info[f'{ray_set}_hit_fraction']:.1%}", *before,
                             f"{ours:.2f}", f"{theirs:.2f}", f"{ours / theirs:.2f}",
                             f"{same}/{ties}/{differ}"])
        for threads in [1, 2]:
            key = f"build_s_{threads}"
            ours, theirs = best(lucent_reports, key), best(embree_reports, key)
            before = []
            if baseline_reports:
                old = best(baseline_reports, key)
                before = [f"{old / prims * 1e6:.3f}", f"{theirs / old:.2f}"]
            rows.append([name, "build (s per M prims)", threads, prims, "", *before,
                         f"{ours / prims * 1e6:.3f}", f"{theirs / prims * 1e6:.3f}", f"{theirs / ours:.2f}", ""])
    with open("/proc/loadavg") as f:
        load_after = f.read().split()[0]
    header = ["scene", "rays", "threads", "count", "hits",
              *(["before Mrays/s", "before / Embree"] if args.baseline else []),
              "lucent Mrays/s", "Embree Mrays/s", "lucent / Embree", "same / tie / differ"]
    lines = [f"Ray for ray against Embree {embree_version()}, {datetime.date.today()}, "
             f"{args.size} x {args.size} primary rays, best of {args.rounds} rounds of median-of-{args.repeat}, "
             f"load average {load_before} before, {load_after} after. For build rows the numbers are seconds "
             "per million primitives and the ratio is Embree / lucent (above 1: lucent faster).", "",
             "| " + " | ".join(header) + " |", "|" + " --- |" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    text = "\n".join(lines) + "\n"
    print(text)
    results = os.path.join(ROOT, "bench", "results")
    os.makedirs(results, exist_ok=True)
    with open(os.path.join(results, f"embree-{datetime.date.today()}.md"), "w") as f:
        f.write(text)
    return 0


def embree_version():
    try:
        out = subprocess.run(["dpkg-query", "-W", "-f=${Version}", "libembree-dev"], capture_output=True, text=True)
        return out.stdout.strip() or "3"
    except OSError:
        return "3"


if __name__ == "__main__":
    sys.exit(main())
