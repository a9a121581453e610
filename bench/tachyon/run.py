#!/usr/bin/env python3
"""lucent against Tachyon on one VMD-style ball-and-stick Tachyon file (docs/performance.md,
"Tachyon files"): the whole process of each (`/usr/bin/time -v`: wall seconds and peak RSS) and
lucent's parse rate (file bytes / the parse time lucent reports). A manual tool: no test asserts on
timings.

    bench/tachyon/run.py [--atoms 1000000] [--runs 3] [--size 512 384] [--dir /tmp/lucent-tachyon]
                         [--lucent target/release/lucent] [--gzip]

The file is written once by molecule.py (seeded) and kept in --dir; both renderers write PPM."""
import argparse, os, re, statistics, subprocess, sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))

def timed(command):
    """Wall seconds, peak MiB and stdout+stderr of one run under /usr/bin/time -v."""
    p = subprocess.run(["/usr/bin/time", "-v"] + command, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"{' '.join(command)} failed:\n{p.stdout}\n{p.stderr}")
    wall = re.search(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): (\S+)", p.stderr).group(1)
    seconds = 0.0
    for part in wall.split(":"):
        seconds = seconds * 60 + float(part)
    rss = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", p.stderr).group(1)) / 1024
    return seconds, rss, p.stdout + p.stderr

def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--atoms", type=int, default=1_000_000)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--size", type=int, nargs=2, default=[512, 384])
    ap.add_argument("--dir", default="/tmp/lucent-tachyon")
    ap.add_argument("--lucent", default=os.path.join(ROOT, "target/release/lucent"))
    ap.add_argument("--gzip", action="store_true", help="also time lucent on the gzipped file")
    a = ap.parse_args()
    os.makedirs(a.dir, exist_ok=True)
    scene = os.path.join(a.dir, f"balls-{a.atoms}.dat")
    if not os.path.exists(scene):
        subprocess.run([sys.executable, os.path.join(HERE, "molecule.py"), scene, "--atoms",
                        str(a.atoms), "--size", *map(str, a.size)], check=True)
    size = os.path.getsize(scene)
    files = [("lucent", scene, [a.lucent, "render", scene, "-o", os.path.join(a.dir, "lucent.ppm")]),
             ("tachyon", scene, ["tachyon", scene, "-o", os.path.join(a.dir, "tachyon.ppm"), "-format", "PPM"])]
    if a.gzip:
        gz = scene + ".gz"
        if not os.path.exists(gz):
            subprocess.run(f"gzip -1 -k -c {scene} > {gz}", shell=True, check=True)
        files.append(("lucent (gzip)", gz, [a.lucent, "render", gz, "-o", os.path.join(a.dir, "lucent.ppm")]))
    print(f"{a.atoms} atoms, {size / 1e6:.0f} MB, {a.size[0]} x {a.size[1]}, {a.runs} runs (median)")
    print("| renderer | seconds | peak MiB | parse s | parse MB/s |")
    print("| --- | ---: | ---: | ---: | ---: |")
    for name, path, command in files:
        runs = [timed(command) for _ in range(a.runs)]
        seconds = statistics.median(r[0] for r in runs)
        rss = statistics.median(r[1] for r in runs)
        parse = []
        for _, _, out in runs:
            m = re.search(r"parse ([\d.]+) s", out) or re.search(r"Scene Parsing Time:\s+([\d.]+)", out)
            if m:
                parse.append(float(m.group(1)))
        p = statistics.median(parse) if parse else float("nan")
        print(f"| {name} | {seconds:.2f} | {rss:.0f} | {p:.2f} | {size / 1e6 / p:.0f} |")

if __name__ == "__main__":
    main()
