"""`Scene.preview()`: the live preview's progressive display in Jupyter, without a server: a
first image at 1/8 resolution, then the full size at 1, 2, 4, ... samples per pixel up to the
scene's (or `spp`), each shown in one IPython display that is updated in place. The last image
is the PNG `lucent render` writes at the same settings.
"""


def preview(scene, width=None, height=None, spp=None, integrator=None, display=None):
    """Renders `scene` progressively and shows each image as it comes.

    `display`: a callable taking (png_bytes, samples_per_pixel) for each image; by default the
    images go to one IPython display (``IPython.display.display(..., display_id=True)``, then
    ``update``). Returns the last image's PNG bytes.
    """
    if display is None:
        display = _ipython_display()
    full_width, full_height = scene.render_size(width, height)
    total = spp if spp is not None else scene.spp
    if total < 1:
        raise ValueError("spp must be at least 1")
    first = scene.render_png(
        width=max(1, full_width // 8), height=max(1, full_height // 8), spp=1, integrator=integrator
    )
    display(first, 1)
    samples, png = 1, first
    while True:
        png = scene.render_png(width=full_width, height=full_height, spp=samples, integrator=integrator)
        display(png, samples)
        if samples == total:
            return png
        samples = min(samples * 2, total)


def _ipython_display():
    """One display in the notebook, updated with each image."""
    from IPython.display import Image, display

    handle = None

    def show(png, _samples):
        nonlocal handle
        if handle is None:
            handle = display(Image(data=png), display_id=True)
        else:
            handle.update(Image(data=png))

    return show
