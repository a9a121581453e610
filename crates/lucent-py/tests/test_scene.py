"""Scenes from files and dicts: the same validation and messages as the scene loader, and the
same pixels as the command line."""

import json
import pathlib
import subprocess

import numpy as np
import pytest

import lucent

REPO = pathlib.Path(__file__).resolve().parents[3]

CAMERA = {"position": [0, -6, 2], "look_at": [0, 0, 0.5], "up": [0, 0, 1], "fov": 40}


def studio(**extra):
    scene = {
        "camera": dict(CAMERA),
        "image": {"width": 48, "height": 36, "spp": 4, "background": [0.1, 0.2, 0.5]},
        "lights": [{"point": {"position": [5, -5, 10], "color": [1, 1, 1]}}],
        "materials": {
            "red": {"color": [0.9, 0.1, 0.1], "specular": 0.5, "shininess": 30},
            "glass": {"color": [1, 1, 1], "diffuse": 0, "reflection": 0.1, "transmission": 0.9, "ior": 1.5},
        },
        "objects": [
            {"sphere": {"center": [-1.2, 0, 0.8], "radius": 0.8}, "material": "red"},
            {"sphere": {"center": [1, 0.5, 1], "radius": 1}, "material": "glass"},
            {"cylinder": {"base": [0, 2, 0], "top": [0, 2, 2], "radius": 0.3}},
            {"plane": {"normal": [0, 0, 1]}},
        ],
    }
    scene.update(extra)
    return scene


def cli_render(cli, scene_path, out, *args):
    subprocess.run(
        [str(cli), "render", str(scene_path), "-o", str(out), "--quiet", *args],
        check=True,
    )
    return lucent.read_image(out)


def test_load_renders_the_same_floats_as_the_cli(cli, tmp_path):
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(studio()))
    expected = cli_render(cli, path, tmp_path / "cli.exr")
    image = lucent.load(path).render()
    assert image.dtype == np.float32 and image.shape == (36, 48, 3)
    assert expected.shape == image.shape
    # Bit for bit: the same scene through the same renderer.
    assert np.array_equal(image.view(np.uint32), expected.view(np.uint32))


def test_from_dict_renders_the_same_floats_as_the_cli(cli, tmp_path):
    d = studio()
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(d))
    expected = cli_render(cli, path, tmp_path / "cli.exr", "--spp", "2", "--width", "40", "--seed", "7")
    image = lucent.Scene.from_dict(d).render(spp=2, width=40, seed=7)
    assert image.shape == (30, 40, 3)
    assert np.array_equal(image.view(np.uint32), expected.view(np.uint32))


def test_yaml_text_and_dict_give_the_same_scene():
    yaml = """
camera: { position: [0, -6, 2], look_at: [0, 0, 0.5], up: [0, 0, 1], fov: 40 }
image: { width: 20, height: 16 }
lights: [ { point: { position: [5, -5, 10] } } ]
objects:
  - sphere: { center: [0, 0, 0.5], radius: 1 }
"""
    a = lucent.Scene.from_yaml(yaml).render()
    b = lucent.Scene.from_dict(
        {
            "camera": CAMERA,
            "image": {"width": 20, "height": 16},
            "lights": [{"point": {"position": [5, -5, 10]}}],
            "objects": [{"sphere": {"center": np.array([0, 0, 0.5]), "radius": np.float32(1)}}],
        }
    ).render()
    assert np.array_equal(a, b)
    # Something was drawn: the sphere covers the centre, the background the corner.
    assert a[8, 10].max() > 0 and a[0, 0].max() == 0


def test_unknown_key_names_the_line_and_suggests_the_key():
    d = studio(objects=[{"sphere": {"center": [0, 0, 0], "radus": 1}}])
    with pytest.raises(lucent.SceneError) as info:
        lucent.Scene.from_dict(d)
    e = info.value
    assert "radus" in str(e) and "did you mean `radius`" in str(e)
    assert e.file == "<dict>" and e.line is not None and e.column is not None
    # The quoted line is the offending key's line of the dict written out.
    assert '"radus": 1' in str(e)
    assert isinstance(e, ValueError)


def test_dict_errors_name_the_place_in_the_dict():
    # The third object's radius, under a list item inside a list item: the path is written out
    # by hand here, from the dict's structure.
    objects = [
        {"sphere": {"center": [0, 0, 0], "radius": 1}},
        {"group": [{"sphere": {"center": [1, 0, 0], "radius": 0.5}}]},
        {"sphere": {"center": [0, 2, 0], "radius": -1}, "material": {"color": [1, 0, 0]}},
    ]
    with pytest.raises(lucent.SceneError) as info:
        lucent.Scene.from_dict(studio(objects=objects))
    e = info.value
    assert e.key == "objects[2].sphere.radius", e.key
    assert "(objects[2].sphere.radius): expected a positive number" in str(e)
    nested = [{"group": [{"sphere": {"center": [1, 0, 0], "radius": 0.5}}, {"sphere": {"center": [1, 0, 0], "radius": 0}}]}]
    with pytest.raises(lucent.SceneError) as info:
        lucent.Scene.from_dict(studio(objects=nested))
    assert info.value.key == "objects[0].group[1].sphere.radius", str(info.value)
    # Errors without a line have no key; files have none either.
    with pytest.raises(lucent.SceneError) as info:
        lucent.Scene.from_dict({"objects": []})
    assert info.value.key is None


def test_values_out_of_range_are_rejected_like_in_files():
    d = studio(objects=[{"sphere": {"center": [0, 0, 0], "radius": -1}}])
    with pytest.raises(lucent.SceneError, match="positive"):
        lucent.Scene.from_dict(d)


def test_unknown_material_name_is_reported_with_a_suggestion():
    d = studio(objects=[{"sphere": {"center": [0, 0, 0], "radius": 1}, "material": "gless"}])
    with pytest.raises(lucent.SceneError, match="did you mean `glass`"):
        lucent.Scene.from_dict(d)


def test_missing_camera_is_a_scene_error_without_a_line():
    with pytest.raises(lucent.SceneError, match="no camera") as info:
        lucent.Scene.from_dict({"objects": []})
    assert info.value.line is None


def test_from_dict_rejects_what_yaml_cannot_say():
    with pytest.raises(ValueError, match="cannot use a"):
        lucent.Scene.from_dict({"camera": {"position": object()}})
    with pytest.raises(ValueError):
        lucent.Scene.from_dict([1, 2])


def test_load_reports_file_errors(tmp_path):
    with pytest.raises(lucent.SceneError, match="no such file") as info:
        lucent.load(tmp_path / "missing.yaml")
    assert info.value.file.endswith("missing.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("camera: { position: [0, 0, 1], look_at: [0, 0, 0] }\nobjects:\n  - spere: {}\n")
    with pytest.raises(lucent.SceneError) as info:
        lucent.load(bad)
    assert info.value.line == 3
    assert "did you mean `sphere`" in str(info.value)


def test_loads_nff(tmp_path):
    nff = tmp_path / "s.nff"
    nff.write_text(
        "v\nfrom 0 -5 0\nat 0 0 0\nup 0 0 1\nangle 40\nhither 1\nresolution 16 12\n"
        "b 0 0 0\nl 5 -5 5\nf 1 0 0 1 0 0 0 1\ns 0 0 0 1\n"
    )
    scene = lucent.load(nff)
    assert (scene.width, scene.height, scene.primitives) == (16, 12, 1)
    image = scene.render()
    assert image[6, 8, 0] > 0 and image[6, 8, 1] == 0


@pytest.mark.parametrize(
    "scene_file", ["models/color-torus.ply", "cornell-box.xml", "gltf-instancing.gltf", "molecule.dat"]
)
def test_files_of_other_tools_load_and_render_as_the_cli_does(cli, tmp_path, scene_file):
    """Every format goes through the one loader: lucent.load gives the CLI's bits."""
    path = REPO / "scenes" / scene_file
    expected = cli_render(cli, path, tmp_path / "cli.exr", "--width", "24", "--height", "24", "--spp", "1")
    image = lucent.load(path).render(width=24, height=24, spp=1)
    assert np.array_equal(image.view(np.uint32), expected.view(np.uint32))
    assert image.max() > 0


def test_named_materials_are_visible():
    scene = lucent.Scene.from_dict(studio())
    assert set(scene.materials) == {"red", "glass"}
    assert scene.material_count >= 3
