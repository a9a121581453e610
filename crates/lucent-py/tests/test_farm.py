"""lucent.farm on a dask.distributed LocalCluster of two worker processes: tiles and frames
assembled on the client equal single-process renders byte for byte, also when a worker dies
mid-run. Also the pieces the farm is made of: region renders, pickled scenes, frames."""

import os
import pathlib
import pickle
import signal
import subprocess
import sys
import threading

import numpy as np
import pytest

import lucent

REPO = pathlib.Path(__file__).resolve().parents[3]
ANIMATION = REPO / "scenes" / "animation.yaml"

if os.environ.get("LUCENT_REQUIRE_FARM"):
    # CI installs dask: there a missing one is a failure, not a skip.
    import distributed  # noqa: F401
distributed = pytest.importorskip("distributed")
import lucent.farm  # noqa: E402

SMALL = {
    "camera": {"position": [0, -8, 3], "look_at": [0, 0, 0.5], "up": [0, 0, 1], "fov": 45},
    "image": {"width": 64, "height": 48, "spp": 4, "filter": {"kind": "gaussian", "radius": 1.5}},
    "lights": [{"point": {"position": [4, -6, 8]}}, {"ambient": {"color": [0.1, 0.1, 0.1]}}],
    "objects": [
        {"sphere": {"center": [0, 0, 0.5], "radius": 1}, "material": {"color": [0.9, 0.3, 0.2], "reflection": 0.3}},
        {"plane": {"normal": [0, 0, 1], "distance": -0.5}},
    ],
}


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    )
    with distributed.Client(cluster) as c:
        yield c
    cluster.close()


def array_scene(count, seed=3):
    rng = np.random.default_rng(seed)
    scene = lucent.Scene.from_dict(SMALL)
    scene.add_spheres(
        rng.uniform(-3, 3, size=(count, 3)),
        rng.uniform(0.02, 0.08, size=count),
        colors=rng.uniform(0, 1, size=(count, 3)),
    )
    return scene


# -- the pieces ---------------------------------------------------------------------------------


def test_a_region_render_is_that_crop_of_the_whole_render():
    scene = lucent.Scene.from_dict(SMALL)
    whole = scene.render()
    # Off the 16-pixel tile grid, with a filter wider than a pixel.
    part = scene.render(region=(5, 7, 41, 30))
    assert part.shape == (23, 36, 3)
    assert np.array_equal(part, whole[7:30, 5:41])


def test_a_region_outside_the_image_is_refused():
    scene = lucent.Scene.from_dict(SMALL)
    with pytest.raises(ValueError, match="region"):
        scene.render(region=(0, 0, 65, 48))
    with pytest.raises(ValueError, match="region"):
        scene.render(region=(10, 10, 10, 20))


def test_a_pickled_scene_renders_the_same_and_keeps_a_copy_of_its_arrays():
    rng = np.random.default_rng(7)
    positions = rng.uniform(-2, 2, size=(50, 3))
    scene = lucent.Scene.from_dict(SMALL)
    red = scene.add_material({"color": [1, 0, 0], "specular": 0.5}, name="red")
    scene.add_spheres(positions, 0.2, material="red")
    scene.add_cylinders(positions[:5], positions[5:10], 0.05, material=red, capped=False)
    scene.add_mesh(
        np.array([[-2, 2, 0], [2, 2, 0], [0, 2, 2]], dtype=float), np.array([[0, 1, 2]]), color=[0, 1, 0]
    )
    positions += 10  # the caller's array changes afterwards: the recorded copy does not
    copy = pickle.loads(pickle.dumps(scene))
    assert len(copy) == len(scene) == 2 + 50 + 5 + 1
    assert np.array_equal(copy.render(aovs=["id"])[1]["id"], scene.render(aovs=["id"])[1]["id"])
    assert np.array_equal(copy.render(), scene.render())


def test_a_scene_loaded_at_a_frame_equals_the_cli_frame(cli, tmp_path):
    scene = lucent.load(ANIMATION, frame=3)
    assert scene.frame == 3 and scene.fps == 12
    written = tmp_path / "py.png"
    scene.write_image(written, scene.render(width=96))
    subprocess.run(
        [str(cli), "render", str(ANIMATION), "--width", "96", "--frame", "3", "-o", str(tmp_path / "cli.png"), "-q"],
        check=True,
    )
    assert written.read_bytes() == (tmp_path / "cli.png").read_bytes()
    # Frame 0 is the still; another frame differs.
    still = lucent.load(ANIMATION).render(width=96)
    assert np.array_equal(lucent.load(ANIMATION, frame=0).render(width=96), still)
    assert not np.array_equal(scene.render(width=96), still)


def test_nff_has_no_frames(tmp_path):
    nff = tmp_path / "one.nff"
    nff.write_text("v\nfrom 0 -5 0\nat 0 0 0\nup 0 0 1\nangle 40\nhither 1\nresolution 8 8\ns 0 0 0 1\n")
    assert len(lucent.load(nff, frame=0)) == 1
    with pytest.raises(lucent.SceneError, match="native scene"):
        lucent.load(nff, frame=1)


def test_tile_grids_cover_the_image_once():
    for tiles, expected in [(8, (4, 2)), (1, (1, 1)), (6, (3, 2)), ((3, 5), (3, 5)), (7, (7, 1))]:
        regions = lucent.farm.tile_grid(640, 360, tiles)
        assert len(regions) == expected[0] * expected[1]
        covered = np.zeros((360, 640), dtype=int)
        for x0, y0, x1, y1 in regions:
            covered[y0:y1, x0:x1] += 1
        assert (covered == 1).all()
    with pytest.raises(ValueError):
        lucent.farm.tile_grid(4, 4, (5, 1))


# -- on the cluster -----------------------------------------------------------------------------


def test_eight_tiles_equal_the_cli_render_byte_for_byte(client, cli, tmp_path):
    scene_file = tmp_path / "small.yaml"
    scene_file.write_text(lucent_yaml(SMALL))
    farm_png = tmp_path / "farm.png"
    written = lucent.farm.render(scene_file, client, tiles=8, output=farm_png)
    assert written == str(farm_png)
    subprocess.run([str(cli), "render", str(scene_file), "-o", str(tmp_path / "cli.png"), "-q"], check=True)
    assert farm_png.read_bytes() == (tmp_path / "cli.png").read_bytes()
    # And the floats: the assembled array is the single-process render's.
    image = lucent.farm.render(scene_file, client, tiles=(3, 5))
    assert np.array_equal(image, lucent.load(scene_file).render())
    # Each worker built the scene once however many tiles it rendered.
    builds = client.run(lambda: __import__("lucent.farm").farm.builds)
    assert max(builds.values()) == 1, builds


def test_four_frames_equal_the_cli_frames_byte_for_byte(client, cli, tmp_path):
    pattern = tmp_path / "farm" / "frame_####.png"
    written = lucent.farm.render(ANIMATION, client, frames=range(4), tiles=2, width=96, output=pattern)
    assert written == [str(tmp_path / "farm" / f"frame_{n:04}.png") for n in range(4)]
    subprocess.run(
        [str(cli), "render", str(ANIMATION), "--width", "96", "--frames", "0..3", "-o", str(tmp_path / "cli_####.png"), "-q"],
        check=True,
    )
    for n in range(4):
        assert pathlib.Path(written[n]).read_bytes() == (tmp_path / f"cli_{n:04}.png").read_bytes()
    # The frames differ from one another (the animation moves).
    assert len({pathlib.Path(p).read_bytes() for p in written}) == 4


def test_a_scene_built_from_arrays_is_scattered_and_equals_its_own_render(client):
    scene = array_scene(60_000)  # pickles to about 3 MB: scattered once, not sent per task
    assert len(pickle.dumps(scene)) > lucent.farm._SCATTER_BYTES
    image = lucent.farm.render(scene, client, tiles=4)
    assert np.array_equal(image, scene.render())


def test_a_scene_error_on_the_workers_is_raised_on_the_client(client, tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("camera: { position: [0, -5, 1], look_at: [0, 0, 0] }\nobjects:\n  - sphere: { center: [0, 0, 0], radius: -1 }\n")
    with pytest.raises(lucent.SceneError) as error:
        lucent.farm.render(bad, client, tiles=2)
    assert error.value.line == 3


def test_a_worker_killed_mid_run_does_not_lose_the_render(client):
    scene = array_scene(40_000, seed=11)
    settings = dict(width=256, height=192, spp=16)
    expected = scene.render(**settings)
    before = client.run(os.getpid)
    killed = []

    def kill_one_worker(done, total):
        # After the first piece, while the others run: SIGKILL, no chance to clean up.
        if done == 1 and not killed:
            # The worker with the most pieces in hand (being rendered or queued on it).
            processing = client.processing()
            address = max(before, key=lambda a: len(processing.get(a, ())))
            killed.append((before[address], len(processing.get(address, ()))))
            os.kill(before[address], signal.SIGKILL)

    image = lucent.farm.render(scene, client, tiles=24, progress=kill_one_worker, **settings)
    assert killed, "the worker was not killed"
    pid, in_hand = killed[0]
    assert in_hand >= 1, "the killed worker had no piece to lose"
    assert np.array_equal(image, expected)
    client.wait_for_workers(2, timeout=60)
    after = client.run(os.getpid)
    assert pid not in after.values()


def test_the_command_line_entry_renders_a_still(cli, tmp_path):
    scene_file = tmp_path / "small.yaml"
    scene_file.write_text(lucent_yaml(SMALL))
    out = tmp_path / "farm.png"
    result = subprocess.run(
        [sys.executable, "-m", "lucent.farm", str(scene_file), "--workers", "2", "--tiles", "4", "-o", str(out)],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 0, result.stderr
    assert "wrote 1 image" in result.stderr
    subprocess.run([str(cli), "render", str(scene_file), "-o", str(tmp_path / "cli.png"), "-q"], check=True)
    assert out.read_bytes() == (tmp_path / "cli.png").read_bytes()
    missing = subprocess.run(
        [sys.executable, "-m", "lucent.farm", str(tmp_path / "none.yaml"), "-o", str(out)],
        capture_output=True,
        text=True,
    )
    assert missing.returncode == 2 and "no such scene file" in missing.stderr


def lucent_yaml(d):
    # JSON is YAML: the scene file the CLI reads.
    import json

    return json.dumps(d, indent=1)


# Last in the file: the tests above count each worker's scene builds from the start.
def test_path_traced_tiles_equal_the_cli_render_byte_for_byte(client, cli, tmp_path):
    scene_file = tmp_path / "small.yaml"
    scene_file.write_text(lucent_yaml(SMALL))
    farm_png = tmp_path / "farm.png"
    lucent.farm.render(scene_file, client, tiles=4, output=farm_png, integrator="path", spp=8)
    subprocess.run(
        [str(cli), "render", str(scene_file), "-o", str(tmp_path / "cli.png"), "-q", "--integrator", "path", "--spp", "8"],
        check=True,
    )
    assert farm_png.read_bytes() == (tmp_path / "cli.png").read_bytes()
