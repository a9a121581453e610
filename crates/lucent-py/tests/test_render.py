"""Rendering from Python: AOVs, determinism, progress, cancellation, previews."""

import _thread
import signal
import threading
import time

import numpy as np
import pytest

import lucent

# A unit sphere at the origin seen from 5 units away along -y; odd sizes put a pixel centre on
# the axis.
SCENE = {
    "camera": {"position": [0, -5, 0], "look_at": [0, 0, 0], "up": [0, 0, 1], "fov": 40},
    "image": {"width": 41, "height": 31},
    "lights": [{"point": {"position": [0, -10, 0]}}],
    "materials": {"grey": {"color": [0.5, 0.5, 0.5]}},
    "objects": [{"sphere": {"center": [0, 0, 0], "radius": 1}, "material": "grey"}],
}


def test_aovs_at_the_centre_and_the_corner():
    image, aovs = lucent.Scene.from_dict(SCENE).render(aovs=["depth", "normal", "albedo", "id", "alpha"])
    assert set(aovs) == {"depth", "normal", "albedo", "id", "alpha"}
    centre = (15, 20)
    # The axis ray meets the sphere at distance 5 - 1, facing the camera.
    assert aovs["depth"][centre] == pytest.approx(4.0, abs=1e-5)
    assert np.allclose(aovs["normal"][centre], [0, -1, 0], atol=1e-5)
    assert np.allclose(aovs["albedo"][centre], [0.5, 0.5, 0.5])
    assert aovs["id"].dtype == np.int32 and aovs["id"][centre] == 0 and aovs["id"][0, 0] == -1
    assert aovs["alpha"][centre] == 1 and aovs["alpha"][0, 0] == 0
    assert np.isinf(aovs["depth"][0, 0])
    assert aovs["depth"].shape == (31, 41) and aovs["normal"].shape == (31, 41, 3)
    # Light from the camera's side on a diffuse sphere: the centre gets cos 0 = full Lambert.
    assert image[centre] == pytest.approx([0.5, 0.5, 0.5], abs=1e-5)


def test_unknown_aov_is_rejected():
    with pytest.raises(ValueError, match="unknown AOV 'dept'"):
        lucent.Scene.from_dict(SCENE).render(aovs=["dept"])


def test_the_image_is_the_same_for_any_thread_count():
    scene = lucent.Scene.from_dict(SCENE)
    one = scene.render(spp=4, threads=1, width=64)
    two = scene.render(spp=4, threads=2, width=64)
    assert np.array_equal(one, two)
    assert scene.stats["threads"] == 2 and scene.stats["width"] == 64 and scene.stats["height"] == 48


def test_path_tracing_from_python():
    scene = lucent.Scene.from_dict(SCENE)
    whitted = scene.render(spp=4, width=41)
    path = scene.render(spp=4, width=41, integrator="path", max_depth=4)
    assert path.shape == whitted.shape and np.isfinite(path).all()
    # The point light at the camera lights the sphere's centre in both modes (grey, albedo 0.5).
    assert path[15, 20].mean() > 0.05
    assert not np.array_equal(path, whitted)
    # Deterministic for any thread count, as Whitted renders are.
    assert np.array_equal(path, scene.render(spp=4, width=41, integrator="path", max_depth=4, threads=1))
    with pytest.raises(ValueError, match="expected whitted or path"):
        scene.render(integrator="radiosity")
    with pytest.raises(ValueError, match="clamp"):
        scene.render(integrator="path", clamp=-1.0)


def test_invalid_settings_are_value_errors():
    scene = lucent.Scene.from_dict(SCENE)
    with pytest.raises(ValueError, match="at least 1"):
        scene.render(spp=0)
    with pytest.raises(ValueError, match="too many pixels"):
        scene.render(width=1 << 16, height=1 << 16)


def test_progress_reaches_the_total_on_the_calling_thread():
    calls = []
    caller = threading.get_ident()
    lucent.Scene.from_dict(SCENE).render(
        width=100, height=100, progress=lambda done, total: calls.append((done, total, threading.get_ident()))
    )
    assert calls, "progress was never called"
    tiles = 7 * 7  # 100 pixels in 16-pixel tiles, each way
    assert calls[-1][:2] == (tiles, tiles)
    assert all(ident == caller for _, _, ident in calls)
    assert [c[0] for c in calls] == sorted(c[0] for c in calls)


def slow_scene():
    # Many samples per pixel make the render take seconds, so it is surely interrupted midway.
    return lucent.Scene.from_dict(dict(SCENE, image={"width": 400, "height": 400, "spp": 1024}))


def test_an_exception_in_progress_stops_the_render():
    def stop(done, total):
        raise RuntimeError("enough")

    start = time.monotonic()
    with pytest.raises(RuntimeError, match="enough"):
        slow_scene().render(progress=stop)
    assert time.monotonic() - start < 30


def test_ctrl_c_interrupts_the_render_and_the_scene_still_renders():
    scene = slow_scene()
    calls = []

    def progress(done, total):
        calls.append((done, total))
        # Ctrl-C once the render is surely under way.
        if len(calls) == 2:
            _thread.interrupt_main()

    # Python's own Ctrl-C handler, as an interactive session has it. A Python started in the
    # background by a non-interactive shell (`script &`) inherits SIGINT ignored, keeps it so,
    # and then interrupt_main does nothing: the render ran to its end in such a CI run.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        start = time.monotonic()
        with pytest.raises(KeyboardInterrupt):
            scene.render(progress=progress)
        assert time.monotonic() - start < 30
    finally:
        signal.signal(signal.SIGINT, previous)
    # Stopped early: not every tile was done.
    assert len(calls) >= 2 and calls[-1][0] < calls[-1][1]
    assert scene.render(width=20, height=20, spp=1).shape == (20, 20, 3)


def test_repr_png_is_a_png_preview():
    scene = lucent.Scene.from_dict(SCENE)
    png = scene._repr_png_()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    image = lucent.Image(scene.render())
    assert image._repr_png_()[:8] == b"\x89PNG\r\n\x1a\n"
    assert np.asarray(image).shape == (31, 41, 3)
    assert "41 x 31" in repr(image) and "1 primitives" in repr(scene)


def test_renders_release_the_gil():
    scene = lucent.Scene.from_dict(dict(SCENE, image={"width": 200, "height": 200, "spp": 64}))
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(1)
            time.sleep(0.001)

    counter = threading.Thread(target=count)
    counter.start()
    start = time.monotonic()
    scene.render(threads=1)
    elapsed = time.monotonic() - start
    stop.set()
    counter.join()
    # A thread that needs the GIL kept running during the render (held, it could not tick).
    assert elapsed < 0.05 or len(ticks) > 10
