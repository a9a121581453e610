"""`Scene.preview()`: a first image at 1/8 resolution, then the full size with the samples
doubling up to the scene's, the last image being the bytes of `lucent render`'s PNG."""

import struct
import subprocess

import lucent

SCENE = """\
camera: { position: [0, -6, 2], look_at: [0, 0, 0.5], up: [0, 0, 1], fov: 40 }
image: { width: 40, height: 24, spp: 5 }
lights: [{ point: { position: [3, -3, 5] } }]
objects: [{ sphere: { center: [0, 0, 0.5], radius: 1 } }]
"""


def size(png):
    return struct.unpack(">II", png[16:24])


def test_preview_shows_a_small_first_image_then_the_samples_accumulating(tmp_path, cli):
    path = tmp_path / "scene.yaml"
    path.write_text(SCENE)
    shown = []
    last = lucent.load(str(path)).preview(display=lambda png, spp: shown.append((size(png), spp)))
    assert shown == [((5, 3), 1), ((40, 24), 1), ((40, 24), 2), ((40, 24), 4), ((40, 24), 5)]
    subprocess.run([str(cli), "render", str(path), "-q", "-o", str(tmp_path / "cli.png")], check=True)
    assert last == (tmp_path / "cli.png").read_bytes()


def test_preview_updates_one_ipython_display(tmp_path, monkeypatch):
    """Without `display`, the images go to one IPython display: shown once, then updated."""
    import sys
    import types

    calls = []

    class Handle:
        def update(self, image):
            calls.append(("update", image.data))

    def display(image, display_id=False):
        assert display_id is True
        calls.append(("display", image.data))
        return Handle()

    class Image:
        def __init__(self, data):
            self.data = data

    ipython = types.ModuleType("IPython")
    ipython_display = types.ModuleType("IPython.display")
    ipython_display.display, ipython_display.Image = display, Image
    ipython.display = ipython_display
    monkeypatch.setitem(sys.modules, "IPython", ipython)
    monkeypatch.setitem(sys.modules, "IPython.display", ipython_display)
    path = tmp_path / "scene.yaml"
    path.write_text(SCENE)
    last = lucent.load(str(path)).preview(spp=2)
    assert [kind for kind, _ in calls] == ["display", "update", "update"]
    assert calls[-1][1] == last
    assert size(calls[0][1]) == (5, 3)
