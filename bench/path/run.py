#!/usr/bin/env python3
"""The path tracer against Mitsuba 3 on the same XML scenes, side by side in one run.

For each scene (the Cornell box, its metals and glass variants): both render at equal samples
per pixel (lucent: the whole `lucent render` process; Mitsuba: `mi.render` after loading, with
the fastest CPU variant that runs here: llvm_ad_rgb is tried, scalar_rgb otherwise), and both
images are compared with a high-sample reference (Mitsuba at REFERENCE_SPP); then lucent
renders for Mitsuba's time (`--time-limit`) and its error is compared at equal time. Also
lucent's rays per second and how many of them are bounce (incoherent) rays.

    python3 bench/path/run.py [--size 128] [--spp 64] [--reference-spp 1024] [--out FILE]
                              [--baseline OTHER_LUCENT]

With `--baseline`, a second lucent binary (the build before a change) renders each scene too,
right after the first, so that before and after compare within one run.
"""

import argparse
import json
import pathlib
import subprocess
import sys
import tempfile
import time

import numpy as np

REPO = pathlib.Path(__file__).resolve().parents[2]
SCENES = ["cornell-box", "cornell-metals", "cornell-glass", "cornell-anisotropic"]


def relative_mse(a, b):
    return float(((a - b) ** 2 / (b**2 + 1e-2)).mean())


def mitsuba_variant(mi):
    for variant in ("llvm_ad_rgb", "scalar_rgb"):
        probe = subprocess.run(
            [sys.executable, "-c", f"import mitsuba as mi; mi.set_variant('{variant}'); "
             f"s = mi.load_file('{REPO / 'scenes' / 'cornell-box.xml'}', resx=8, resy=8, spp=1); mi.render(s)"],
            capture_output=True, timeout=300,
        )
        if probe.returncode == 0:
            return variant
    raise SystemExit("no Mitsuba variant renders here")


def mitsuba_render(mi, scene_file, size, spp, seed=0):
    scene = mi.load_file(str(scene_file), resx=size, resy=size, spp=spp)
    start = time.perf_counter()
    image = mi.render(scene, spp=spp, seed=seed)
    seconds = time.perf_counter() - start
    return np.array(image, dtype=np.float64)[..., :3], seconds


def lucent_render(mi, lucent, scene_file, size, spp, out, extra=()):
    stats = out.with_suffix(".json")
    start = time.perf_counter()
    subprocess.run([str(lucent), "render", str(scene_file), "-o", str(out), "-q", "--width", str(size),
                    "--spp", str(spp), "--stats-json", str(stats), *extra], check=True)
    seconds = time.perf_counter() - start
    return np.array(mi.Bitmap(str(out)), dtype=np.float64)[..., :3], seconds, json.loads(stats.read_text())


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--size", type=int, default=128)
    parser.add_argument("--spp", type=int, default=64)
    parser.add_argument("--reference-spp", type=int, default=1024)
    parser.add_argument("--lucent", default=str(REPO / "target" / "release" / "lucent"))
    parser.add_argument("--out", default=str(REPO / "bench" / "results" / "path-latest.md"))
    parser.add_argument("--baseline", help="another lucent binary to time in the same run")
    parser.add_argument("--scenes", nargs="*", default=SCENES)
    args = parser.parse_args()
    import mitsuba as mi

    variant = mitsuba_variant(mi)
    mi.set_variant(variant)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        for name in args.scenes:
            scene_file = REPO / "scenes" / f"{name}.xml"
            reference, _ = mitsuba_render(mi, scene_file, args.size, args.reference_spp, seed=7)
            theirs, their_seconds = mitsuba_render(mi, scene_file, args.size, args.spp)
            ours, our_seconds, stats = lucent_render(mi, args.lucent, scene_file, args.size, args.spp, tmp / f"{name}.exr")
            timed, _, timed_stats = lucent_render(
                mi, args.lucent, scene_file, args.size, 1_000_000, tmp / f"{name}-timed.exr",
                ("--time-limit", f"{their_seconds:.3f}"),
            )
            bounce = stats["reflection_rays"] + stats["refraction_rays"]
            baseline = {}
            if args.baseline:
                _, base_seconds, _ = lucent_render(mi, args.baseline, scene_file, args.size, args.spp, tmp / f"{name}-base.exr")
                baseline = {"baseline_s": base_seconds}
            rows.append({
                **baseline,
                "scene": name,
                "lucent_s": our_seconds,
                "mitsuba_s": their_seconds,
                "lucent_error": relative_mse(ours, reference),
                "mitsuba_error": relative_mse(theirs, reference),
                "equal_time_spp": timed_stats["spp"],
                "equal_time_error": relative_mse(timed, reference),
                "mrays": stats["total_rays"] / stats["render_seconds"] / 1e6,
                "bounce_share": bounce / stats["total_rays"],
            })
            print(rows[-1], flush=True)
    lines = [
        f"# Path tracing: lucent vs Mitsuba 3 ({variant}), {args.size} x {args.size}, {args.spp} spp",
        "",
        f"Reference: Mitsuba {variant} at {args.reference_spp} spp. Error: relative MSE against it.",
        "lucent's time is the whole process (parse, build, render, write); Mitsuba's is `mi.render` only.",
        "",
        "| scene | lucent s | Mitsuba s | Mitsuba / lucent | lucent relMSE | Mitsuba relMSE | lucent spp in Mitsuba's time | its relMSE | lucent Mrays/s | bounce rays |"
        + (" baseline s | Mitsuba / baseline |" if args.baseline else ""),
        "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |" + (" ---: | ---: |" if args.baseline else ""),
    ]
    for r in rows:
        lines.append(
            f"| {r['scene']} | {r['lucent_s']:.2f} | {r['mitsuba_s']:.2f} | {r['mitsuba_s'] / r['lucent_s']:.2f} "
            f"| {r['lucent_error']:.5f} | {r['mitsuba_error']:.5f} | {r['equal_time_spp']} | {r['equal_time_error']:.5f} "
            f"| {r['mrays']:.2f} | {100 * r['bounce_share']:.0f}% |"
            + (f" {r['baseline_s']:.2f} | {r['mitsuba_s'] / r['baseline_s']:.2f} |" if args.baseline else "")
        )
    pathlib.Path(args.out).write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
