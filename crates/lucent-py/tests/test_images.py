"""write_image with the command line's encoders, read back and checked against the formulas."""

import numpy as np
import pytest

import lucent


def gradient(h=5, w=7):
    rng = np.random.default_rng(2)
    return rng.uniform(-0.2, 1.3, size=(h, w, 3)).astype(np.float32)


def test_exr_float_round_trip_is_exact(tmp_path):
    image = gradient()
    image[0, 0] = [1e-30, 65504.5, 3.25]
    lucent.write_image(tmp_path / "a.exr", image)
    back = lucent.read_image(tmp_path / "a.exr")
    assert back.shape == image.shape
    assert np.array_equal(back.view(np.uint32), image.view(np.uint32))


def test_exr_single_channel_and_alpha(tmp_path):
    depth = np.arange(12, dtype=np.float32).reshape(3, 4)
    lucent.write_image(tmp_path / "d.exr", depth)
    assert np.array_equal(lucent.read_image(tmp_path / "d.exr"), depth)
    alpha = np.linspace(0, 1, 35, dtype=np.float32).reshape(5, 7)
    lucent.write_image(tmp_path / "rgba.exr", gradient(), alpha)
    back = lucent.read_image(tmp_path / "rgba.exr")
    assert back.shape == (5, 7, 4) and np.array_equal(back[..., 3], alpha)


def test_png_8_bit_quantises_linear_values(tmp_path):
    image = gradient()
    lucent.write_image(tmp_path / "a.png", image)
    back = lucent.read_image(tmp_path / "a.png")
    expected = np.floor(np.clip(image, 0, 1) * 255 + 0.5) / 255
    assert np.allclose(back, expected, atol=1e-7)


def test_png_16_bit_srgb(tmp_path):
    image = gradient()
    lucent.write_image(tmp_path / "a.png", image, encoding="srgb", bit_depth=16)
    back = lucent.read_image(tmp_path / "a.png")
    v = np.clip(image.astype(np.float64), 0, 1)
    # IEC 61966-2-1.
    srgb = np.where(v <= 0.0031308, 12.92 * v, 1.055 * v ** (1 / 2.4) - 0.055)
    assert np.allclose(back, np.floor(srgb * 65535 + 0.5) / 65535, atol=2 / 65535)


def test_exposure_and_gamma(tmp_path):
    image = np.full((2, 2, 3), 0.2, dtype=np.float32)
    lucent.write_image(tmp_path / "a.png", image, exposure=1, gamma=2.0)
    back = lucent.read_image(tmp_path / "a.png")
    assert np.allclose(back, round(0.4 ** 0.5 * 255) / 255)


def test_ppm_bytes(tmp_path):
    image = gradient(2, 3)
    lucent.write_image(tmp_path / "a.ppm", image)
    data = (tmp_path / "a.ppm").read_bytes()
    header = b"P6\n3 2\n255\n"
    assert data.startswith(header)
    pixels = np.frombuffer(data[len(header):], dtype=np.uint8).reshape(2, 3, 3)
    assert np.array_equal(pixels, np.floor(np.clip(image, 0, 1) * 255 + 0.5).astype(np.uint8))


def test_png_with_alpha_is_straight_rgba(tmp_path):
    image = np.full((1, 2, 3), 0.25, dtype=np.float32)
    alpha = np.array([[0.5, 1.0]], dtype=np.float32)
    lucent.write_image(tmp_path / "a.png", image, alpha)
    back = lucent.read_image(tmp_path / "a.png")
    assert back.shape == (1, 2, 4)
    # Premultiplied 0.25 at alpha 0.5 is straight 0.5.
    assert np.allclose(back[0, 0], [128 / 255, 128 / 255, 128 / 255, 128 / 255])
    assert np.allclose(back[0, 1], [64 / 255, 64 / 255, 64 / 255, 1])


def test_bad_names_and_shapes(tmp_path):
    with pytest.raises(ValueError, match="unsupported output format 'jpg'"):
        lucent.write_image(tmp_path / "a.jpg", gradient())
    with pytest.raises(ValueError, match="expected \\(H, W, 3\\)"):
        lucent.write_image(tmp_path / "a.png", np.zeros((2, 2, 2)))
    with pytest.raises(ValueError, match="unknown encoding"):
        lucent.write_image(tmp_path / "a.png", gradient(), encoding="rec709")
    assert not list(tmp_path.iterdir())


def test_scene_write_image_uses_the_scene_output(tmp_path):
    scene = lucent.Scene.from_dict(
        {
            "camera": {"position": [0, -5, 0], "look_at": [0, 0, 0]},
            "image": {"width": 4, "height": 4, "encoding": "srgb"},
        }
    )
    image = np.full((4, 4, 3), 0.5, dtype=np.float32)
    scene.write_image(tmp_path / "s.png", image)
    back = lucent.read_image(tmp_path / "s.png")
    assert np.allclose(back, round((1.055 * 0.5 ** (1 / 2.4) - 0.055) * 255) / 255)
