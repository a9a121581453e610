"""Benchmark: a 1-million-sphere scene built from numpy arrays, rendered from Python and by the
command line from the same scene written as YAML. Prints the times and checks that both images
are the same floats.

    python examples/python/million_spheres.py --cli target/release/lucent [--count 1000000]
"""

import argparse
import json
import pathlib
import subprocess
import tempfile
import time

import numpy as np

import lucent

BASE = {
    "camera": {"position": [0, -3.2, 1.2], "look_at": [0, 0, 0], "up": [0, 0, 1], "fov": 45},
    "image": {"width": 1024, "height": 1024, "spp": 1, "background": [0.1, 0.1, 0.15]},
    "lights": [{"point": {"position": [3, -4, 5]}}, {"ambient": {"color": [0.1, 0.1, 0.1]}}],
    "materials": {"m": {"color": [0.8, 0.6, 0.3], "specular": 0.4, "shininess": 20}},
}


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--cli", required=True, help="the lucent binary")
    parser.add_argument("--count", type=int, default=1_000_000)
    parser.add_argument("--size", type=int, default=1024)
    parser.add_argument("--threads", type=int, default=0)
    args = parser.parse_args()

    rng = np.random.default_rng(42)
    positions = rng.uniform(-1, 1, (args.count, 3)).astype(np.float32)
    radii = rng.uniform(0.004, 0.008, args.count).astype(np.float32)

    start = time.perf_counter()
    scene = lucent.Scene.from_dict(BASE)
    scene.add_spheres(positions, radii, material="m")
    build_python = time.perf_counter() - start
    start = time.perf_counter()
    image = scene.render(width=args.size, height=args.size, threads=args.threads)
    render_python = time.perf_counter() - start
    stats = scene.stats

    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        path = tmp / "spheres.yaml"
        start = time.perf_counter()
        with open(path, "w") as f:
            for key, value in BASE.items():
                f.write(f"{key}: {json.dumps(value)}\n")
            f.write("objects:\n")
            # repr of a float32 converted to float is exact: the YAML reads back the same numbers.
            lines = [
                f"  - {{ sphere: {{ center: [{float(p[0])!r}, {float(p[1])!r}, {float(p[2])!r}], radius: {float(r)!r} }}, material: m }}\n"
                for p, r in zip(positions, radii)
            ]
            f.writelines(lines)
        write_yaml = time.perf_counter() - start
        out, stats_path = tmp / "cli.exr", tmp / "stats.json"
        command = [args.cli, "render", str(path), "-o", str(out), "--quiet", "--stats-json", str(stats_path),
                   "--width", str(args.size), "--height", str(args.size)]
        if args.threads:
            command += ["--threads", str(args.threads)]
        start = time.perf_counter()
        subprocess.run(command, check=True)
        cli_wall = time.perf_counter() - start
        cli_stats = json.loads(stats_path.read_text())
        same = np.array_equal(lucent.read_image(out).view(np.uint32), image.view(np.uint32))

    print(f"{args.count} spheres, {args.size} x {args.size}, 1 spp, {stats['threads']} threads")
    print(f"python: add_spheres + from_dict {build_python:.2f} s; render() {render_python:.2f} s "
          f"(BVH build {stats['build_seconds']:.2f} s, tracing {stats['render_seconds']:.2f} s)")
    print(f"cli:    wall {cli_wall:.2f} s (parse {cli_stats['parse_seconds']:.2f} s, "
          f"build {cli_stats['build_seconds']:.2f} s, tracing {cli_stats['render_seconds']:.2f} s, "
          f"write {cli_stats['write_seconds']:.2f} s); writing the YAML took {write_yaml:.2f} s")
    print(f"images identical: {same}")


if __name__ == "__main__":
    main()
