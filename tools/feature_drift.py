#!/usr/bin/env python3
"""List the dependencies that `cargo test --release` would build with other features than
`cargo build --release` does: each such crate, and every crate above it (the library too), is
compiled twice in a fresh checkout. Crates.io resolves features once per build, so a
dev-dependency that turns on a feature of a shared crate splits it; crates/lucent/Cargo.toml
asks for those features itself (its "workspace hack" section) to keep one copy.

Usage: tools/feature_drift.py   (from the repository root; needs a nightly toolchain for
cargo's --unit-graph, which compiles nothing). Exit status 1 when something drifts.
"""
import json
import subprocess
import sys


def units(command):
    out = subprocess.run(
        ["cargo", "+nightly", *command, "--release", "--unit-graph", "-Z", "unstable-options"],
        check=True, capture_output=True, text=True).stdout
    features = {}
    for unit in json.loads(out)["units"]:
        profile = unit["profile"]
        key = (unit["pkg_id"].split("#")[-1], "/".join(unit["target"]["kind"]),
               "opt-level " + str(profile.get("opt_level")), unit["mode"])
        features.setdefault(key, set()).update(unit["features"])
    return features


def main():
    built = units(["build"])
    tested = units(["test", "--no-run"])
    drift = [(key, sorted(tested[key] - features), sorted(features - tested[key]))
             for key, features in sorted(built.items())
             if key in tested and tested[key] != features]
    for key, more, fewer in drift:
        print(f"{' '.join(key)}: the test build adds {more or '-'}, drops {fewer or '-'}")
    if not drift:
        print("no feature drift: the test build reuses every crate of the normal build")
    return 1 if drift else 0


if __name__ == "__main__":
    sys.exit(main())
