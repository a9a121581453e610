"""Shared fixtures: the `lucent` command-line binary, to compare renders with."""

import os
import pathlib
import shutil

import pytest

REPO = pathlib.Path(__file__).resolve().parents[3]


def find_cli():
    candidates = []
    if os.environ.get("LUCENT_BIN"):
        candidates.append(pathlib.Path(os.environ["LUCENT_BIN"]))
    if os.environ.get("CARGO_TARGET_DIR"):
        candidates.append(pathlib.Path(os.environ["CARGO_TARGET_DIR"]) / "release" / "lucent")
    candidates.append(REPO / "target" / "release" / "lucent")
    for candidate in candidates:
        if candidate.is_file():
            return candidate
    found = shutil.which("lucent")
    return pathlib.Path(found) if found else None


@pytest.fixture(scope="session")
def cli():
    path = find_cli()
    if path is None:
        message = "the lucent binary was not found (build it: cargo build --release)"
        # CI builds the binary first: there a missing one is a failure, not a skip.
        if os.environ.get("CI"):
            pytest.fail(message)
        pytest.skip(message)
    return path
