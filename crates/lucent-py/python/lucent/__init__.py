"""lucent: a fast, correct classic (Whitted) ray tracer, from Python.

Load a scene file or build one from a dict with the structure of lucent's YAML format, add
geometry in bulk from numpy arrays, and render to numpy arrays::

    import numpy as np, lucent
    scene = lucent.Scene.from_dict({
        "camera": {"position": [0, -6, 2], "look_at": [0, 0, 0.5], "up": [0, 0, 1], "fov": 40},
        "lights": [{"point": {"position": [5, -5, 10]}}],
    })
    scene.add_spheres(np.random.rand(1000, 3), radii=0.02, colors=np.random.rand(1000, 3))
    image = scene.render(width=640, height=480, spp=4)   # float32 (480, 640, 3), linear
    lucent.write_image("out.png", image, encoding="srgb")

See docs/python.md for the whole interface.
"""

from ._lucent import (
    Scene,
    SceneError,
    encode_png,
    load,
    read_image,
    version,
    write_image,
)

__all__ = [
    "Image",
    "Scene",
    "SceneError",
    "encode_png",
    "load",
    "read_image",
    "version",
    "write_image",
]

__version__ = version()


class Image:
    """An image array with a PNG face for Jupyter: ``lucent.Image(scene.render())`` shows the
    render inline. ``encoding`` and the other keywords are those of :func:`write_image`;
    ``numpy.asarray(img)`` gives the array back."""

    def __init__(self, array, alpha=None, **encoding):
        import numpy

        self.array = numpy.asarray(array, dtype=numpy.float32)
        self.alpha = alpha
        self.encoding = encoding

    def __array__(self, dtype=None, copy=None):
        return self.array if dtype is None else self.array.astype(dtype)

    @property
    def shape(self):
        return self.array.shape

    def save(self, path):
        """Writes the image with :func:`write_image` and this image's encoding keywords."""
        write_image(path, self.array, self.alpha, **self.encoding)

    def _repr_png_(self):
        return encode_png(self.array, self.alpha, **self.encoding)

    def __repr__(self):
        height, width = self.array.shape[:2]
        return f"<lucent.Image {width} x {height}>"
