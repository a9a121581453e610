"""Geometry from numpy arrays: the same objects as written in a scene, checked shapes."""

import json
import subprocess

import numpy as np
import pytest

import lucent

BASE = {
    "camera": {"position": [0, -8, 3], "look_at": [0, 0, 0.5], "up": [0, 0, 1], "fov": 45},
    "image": {"width": 40, "height": 30, "spp": 1},
    "lights": [{"point": {"position": [4, -6, 8]}}, {"ambient": {"color": [0.1, 0.1, 0.1]}}],
}


def base_scene():
    return lucent.Scene.from_dict(json.loads(json.dumps(BASE)))


def random_spheres(n, seed=1):
    rng = np.random.default_rng(seed)
    positions = rng.uniform(-2, 2, size=(n, 3))
    radii = rng.uniform(0.1, 0.4, size=n)
    colors = rng.uniform(0, 1, size=(n, 3))
    return positions, radii, colors


def as_objects(positions, radii, colors):
    # Values go through float32 in both paths: write them as the float32 numbers they become.
    f = lambda v: [float(np.float32(x)) for x in v]
    return [
        {"sphere": {"center": f(p), "radius": float(np.float32(r))}, "material": {"color": f(c)}}
        for p, r, c in zip(positions, radii, colors)
    ]


def test_spheres_from_arrays_match_spheres_written_in_the_scene():
    positions, radii, colors = random_spheres(30)
    arrays = base_scene()
    assert arrays.add_spheres(positions, radii, colors) == 30
    written = lucent.Scene.from_dict(dict(BASE, objects=as_objects(positions, radii, colors)))
    a, b = arrays.render(aovs=["id"]), written.render(aovs=["id"])
    assert np.array_equal(a[0], b[0])
    assert np.array_equal(a[1]["id"], b[1]["id"])
    assert len(arrays) == 30


def test_array_scene_matches_the_cli(cli, tmp_path):
    positions, radii, colors = random_spheres(20, seed=5)
    start, end = positions[:5], positions[5:10]
    scene = base_scene()
    scene.add_spheres(positions, radii, colors)
    scene.add_cylinders(start, end, 0.05, material={"color": [0.2, 0.9, 0.2], "specular": 0.4})
    objects = as_objects(positions, radii, colors)
    f = lambda v: [float(np.float32(x)) for x in v]
    for a, b in zip(start, end):
        objects.append(
            {
                "cylinder": {"base": f(a), "top": f(b), "radius": float(np.float32(0.05))},
                "material": {"color": [0.2, 0.9, 0.2], "specular": 0.4},
            }
        )
    path = tmp_path / "arrays.json"
    path.write_text(json.dumps(dict(BASE, objects=objects)))
    subprocess.run([str(cli), "render", str(path), "-o", str(tmp_path / "cli.exr"), "-q"], check=True)
    expected = lucent.read_image(tmp_path / "cli.exr")
    assert np.array_equal(scene.render().view(np.uint32), expected.view(np.uint32))


def test_a_scalar_radius_and_one_colour_apply_to_every_sphere():
    positions, _, _ = random_spheres(10)
    a = base_scene()
    a.add_spheres(positions, 0.25, colors=[0.5, 0.6, 0.7])
    b = base_scene()
    b.add_spheres(positions, np.full(10, 0.25), colors=np.tile([0.5, 0.6, 0.7], (10, 1)))
    assert np.array_equal(a.render(), b.render())
    # Equal colours share one material: the default, the named none, and one coloured copy.
    assert a.material_count == b.material_count == 2


def test_adding_after_a_render_rebuilds_the_bvh():
    positions, radii, colors = random_spheres(40, seed=3)
    once = base_scene()
    once.add_spheres(positions, radii, colors)
    in_two = base_scene()
    in_two.add_spheres(positions[:25], radii[:25], colors[:25])
    first = in_two.render()
    in_two.add_spheres(positions[25:], radii[25:], colors[25:])
    assert not np.array_equal(first, in_two.render())
    assert np.array_equal(once.render(), in_two.render())


def test_mesh_from_arrays_matches_the_inline_mesh():
    vertices = np.array([[-1, 0, 0], [1, 0, 0], [1, 0, 2], [-1, 0, 2], [0, -1, 1]], dtype=np.float64)
    faces = np.array([[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]])
    arrays = base_scene()
    assert arrays.add_mesh(vertices, faces, color=[0.8, 0.7, 0.2]) == 4
    inline = lucent.Scene.from_dict(
        dict(
            BASE,
            objects=[
                {
                    "mesh": {"vertices": vertices.tolist(), "triangles": faces.tolist()},
                    "material": {"color": [0.8, 0.7, 0.2]},
                }
            ],
        )
    )
    a, b = arrays.render(aovs="id"), inline.render(aovs="id")
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1]["id"], b[1]["id"])
    # One mesh is one object: every hit pixel has id 0.
    assert set(np.unique(a[1]["id"])) == {-1, 0}
    flat = base_scene()
    flat.add_mesh(vertices, faces, smooth=False)
    assert flat.primitives == 4


def test_materials_by_name_index_and_dict():
    scene = lucent.Scene.from_dict(dict(BASE, materials={"gold": {"color": [1, 0.8, 0.3], "reflection": 0.3}}))
    index = scene.add_material({"color": [0, 0, 1]}, name="blue")
    assert scene.materials["blue"] == index
    scene.add_spheres([[0, 0, 0]], 1, material="gold")
    scene.add_spheres([[2, 0, 0]], 1, material="blue")
    scene.add_spheres([[-2, 0, 0]], 1, material=index)
    with pytest.raises(ValueError, match="unknown material `silver`"):
        scene.add_spheres([[0, 0, 0]], 1, material="silver")
    with pytest.raises(ValueError, match="out of range"):
        scene.add_spheres([[0, 0, 0]], 1, material=99)
    with pytest.raises(lucent.SceneError, match="unknown field"):
        scene.add_material({"colour": [1, 1, 1]})


def test_bad_arrays_are_rejected_with_the_index():
    scene = base_scene()
    with pytest.raises(ValueError, match=r"positions has shape \[4, 2\], expected \(N, 3\)"):
        scene.add_spheres(np.zeros((4, 2)), 1)
    with pytest.raises(ValueError, match=r"radii\[1\] is -1"):
        scene.add_spheres(np.zeros((3, 3)), [1, -1, 1])
    with pytest.raises(ValueError, match="radii has shape"):
        scene.add_spheres(np.zeros((3, 3)), [1, 1])
    with pytest.raises(ValueError, match=r"positions\[2\] is not finite"):
        scene.add_spheres([[0, 0, 0], [1, 1, 1], [np.nan, 0, 0]], 1)
    with pytest.raises(ValueError, match="colors has shape"):
        scene.add_spheres(np.zeros((3, 3)), 1, colors=np.ones((2, 3)))
    with pytest.raises(ValueError, match="cylinder 0 has the same start and end"):
        scene.add_cylinders([[0, 0, 0]], [[0, 0, 0]], 1)
    with pytest.raises(ValueError, match="end has 1 rows but start has 2"):
        scene.add_cylinders(np.zeros((2, 3)), np.ones((1, 3)), 1)
    with pytest.raises(ValueError, match="uses vertex 7"):
        scene.add_mesh(np.zeros((3, 3)), [[0, 1, 7]])
    with pytest.raises(ValueError, match="uses vertex -1"):
        scene.add_mesh(np.zeros((3, 3)), [[0, 1, -1]])
    # Nothing was added by the failed calls.
    assert scene.primitives == 0


def test_many_spheres_build_without_python_loops():
    n = 200_000
    rng = np.random.default_rng(0)
    scene = base_scene()
    scene.add_spheres(rng.uniform(-3, 3, (n, 3)).astype(np.float32), 0.01, rng.uniform(0, 1, (n, 3)))
    assert scene.primitives == n
    image = scene.render(width=32, height=24)
    assert image.shape == (24, 32, 3) and np.isfinite(image).all()
