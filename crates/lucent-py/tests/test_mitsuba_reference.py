"""The path tracer against Mitsuba 3 (scalar_rgb) on the same XML files: the Cornell box, its
metals and its glass variants. Runs where mitsuba is installed; `.ci/run` installs it and sets
LUCENT_REQUIRE_MITSUBA, so there a missing mitsuba is a failure, not a skip.

The threshold comes from the noise of both renderers, measured in the same run: each renders
the scene twice with different seeds. For independent unbiased estimates a and b of the same
image with per-pixel variances σa², σb², E[relMSE(a, b)] = mean((σa² + σb²) / (ref² + ε)),
and relMSE(a1, a2) estimates twice the first term's σa part (likewise for b). So the expected
lucent-vs-Mitsuba error is the mean of the two self-errors; a bias adds to it. The test allows
1.5 times that (the self-errors are themselves noisy estimates: with 64² pixels their relative
spread is a few percent, caustics' fireflies add more), and the image means must agree within
1% per channel (their noise, from the self-comparisons, is below 0.2%)."""

import os
import pathlib
import subprocess

import numpy as np
import pytest

REPO = pathlib.Path(__file__).resolve().parents[3]

if os.environ.get("LUCENT_REQUIRE_MITSUBA"):
    import mitsuba  # noqa: F401
mi = pytest.importorskip("mitsuba")


def relative_mse(a, b, reference):
    return float(((a - b) ** 2 / (reference**2 + 1e-2)).mean())


def mitsuba_render(scene_file, size, spp, seed):
    mi.set_variant("scalar_rgb")
    scene = mi.load_file(str(scene_file), resx=size, resy=size, spp=spp)
    return np.array(mi.render(scene, spp=spp, seed=seed), dtype=np.float64)[..., :3]


def lucent_render(cli, scene_file, size, spp, seed, out):
    subprocess.run(
        [str(cli), "render", str(scene_file), "-o", str(out), "-q", "--width", str(size), "--spp", str(spp), "--seed", str(seed)],
        check=True,
    )
    mi.set_variant("scalar_rgb")
    return np.array(mi.Bitmap(str(out)), dtype=np.float64)[..., :3]


@pytest.mark.parametrize("name", ["cornell-box", "cornell-metals", "cornell-glass", "cornell-anisotropic"])
def test_path_tracer_matches_mitsuba(cli, tmp_path, name):
    scene_file = REPO / "scenes" / f"{name}.xml"
    size, spp = 96, 64
    lucent = [lucent_render(cli, scene_file, size, spp, seed, tmp_path / f"l{seed}.exr") for seed in (0, 1)]
    mitsuba = [mitsuba_render(scene_file, size, spp, seed) for seed in (0, 1)]
    assert lucent[0].shape == mitsuba[0].shape == (size, size, 3)
    reference = (mitsuba[0] + mitsuba[1]) / 2
    lucent_noise = relative_mse(lucent[0], lucent[1], reference) / 2
    mitsuba_noise = relative_mse(mitsuba[0], mitsuba[1], reference) / 2
    expected = lucent_noise + mitsuba_noise
    error = relative_mse(lucent[0], mitsuba[0], reference)
    assert error < 1.5 * expected, f"{name}: relMSE {error:.5f}, noise alone {expected:.5f}"
    for channel in range(3):
        ours = (lucent[0][..., channel].mean() + lucent[1][..., channel].mean()) / 2
        theirs = reference[..., channel].mean()
        assert abs(ours - theirs) < 0.01 * theirs, f"{name}: channel {channel} mean {ours} vs {theirs}"
