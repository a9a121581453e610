"""`lucent preview` in a real browser (headless Debian chromium driven by Playwright): the
canvas's pixels equal `lucent render`'s PNG, saving an edited scene changes the image, a syntax
error shows its line and column over the image and fixing it clears it, dragging moves the
camera and the copied `camera:` line renders that view with `lucent render`.

Skips without playwright or chromium unless LUCENT_REQUIRE_BROWSER=1. LUCENT_BIN names the
binary (default target/release/lucent); the screenshot goes to LUCENT_SCREENSHOT (default
target/preview-screenshot.png).
"""

import os
import pathlib
import re
import shutil
import struct
import subprocess
import time
import zlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[4]
LUCENT = os.environ.get("LUCENT_BIN", str(ROOT / "target" / "release" / "lucent"))
CHROMIUM = os.environ.get("LUCENT_CHROMIUM", shutil.which("chromium") or "/usr/bin/chromium")
SCREENSHOT = pathlib.Path(
    os.environ.get("LUCENT_SCREENSHOT", str(ROOT / "target" / "preview-screenshot.png"))
)
REQUIRED = os.environ.get("LUCENT_REQUIRE_BROWSER") == "1"

try:
    from playwright.sync_api import sync_playwright
except ImportError:  # pragma: no cover - depends on the machine
    sync_playwright = None

if sync_playwright is None or not os.path.exists(CHROMIUM):
    if REQUIRED:
        raise RuntimeError("LUCENT_REQUIRE_BROWSER=1 but playwright or chromium is missing")
    pytest.skip("playwright or chromium is not installed", allow_module_level=True)


def scene(sphere_x):
    return (
        "camera: { position: [0, -6, 2], look_at: [0, 0, 0.5], up: [0, 0, 1], fov: 40 }\n"
        "image: { width: 96, height: 64, spp: 4, background: [0.1, 0.2, 0.5] }\n"
        "lights:\n  - point: { position: [3, -3, 5] }\n"
        "objects:\n"
        f"  - sphere: {{ center: [{sphere_x}, 0, 0.5], radius: 1 }}\n"
        "    material: { color: [0.9, 0.3, 0.2] }\n"
        "  - plane: { normal: [0, 0, 1], distance: -0.5 }\n"
    )


def decode_png(data):
    """RGB(A) of an 8-bit, non-interlaced PNG: lucent's own (what `lucent render` writes)."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, chunks, header = 8, b"", None
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos : pos + 4])
        kind = data[pos + 4 : pos + 8]
        body = data[pos + 8 : pos + 8 + length]
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            chunks += body
        pos += 12 + length
    width, height, depth, colour, _, _, interlace = header
    assert depth == 8 and interlace == 0 and colour in (2, 6)
    channels = 3 if colour == 2 else 4
    raw = zlib.decompress(chunks)
    stride = width * channels
    rows, previous = [], bytearray(stride)
    for y in range(height):
        kind = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1 : (y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - channels] if i >= channels else 0
            b = previous[i]
            c = previous[i - channels] if i >= channels else 0
            if kind == 1:
                line[i] = (line[i] + a) & 255
            elif kind == 2:
                line[i] = (line[i] + b) & 255
            elif kind == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif kind == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                line[i] = (line[i] + pred) & 255
        rows.append(bytes(line))
        previous = line
    rgb = bytearray()
    for line in rows:
        for x in range(width):
            rgb += line[x * channels : x * channels + 3]
    return width, height, bytes(rgb)


def render(directory, scene_name="scene.yaml"):
    out = directory / "reference.png"
    subprocess.run([LUCENT, "render", scene_name, "-q", "-o", str(out)], cwd=directory, check=True)
    return decode_png(out.read_bytes())


def canvas_rgb(page):
    """The canvas's pixels as RGB bytes, read back from the page."""
    values = page.evaluate(
        """() => { const c = document.getElementById('image');
                   const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
                   const rgb = []; for (let i = 0; i < d.length; i += 4) rgb.push(d[i], d[i+1], d[i+2]);
                   return [c.width, c.height, rgb]; }"""
    )
    return values[0], values[1], bytes(values[2])


def wait_final(page, after=0, timeout=20.0):
    """Waits until the canvas shows a final image newer than frame `after`; returns its id."""
    page.wait_for_function(
        f"() => window.lucentFrame && window.lucentFrame.final && window.lucentFrame.id > {after}",
        timeout=timeout * 1000,
    )
    return page.evaluate("() => window.lucentFrame.id")


@pytest.fixture
def preview(tmp_path):
    (tmp_path / "scene.yaml").write_text(scene(0.0))
    server = subprocess.Popen(
        [LUCENT, "preview", "scene.yaml"],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    url = server.stdout.readline().strip()
    assert url.startswith("http://127.0.0.1:"), url
    with sync_playwright() as p:
        browser = p.chromium.launch(
            executable_path=CHROMIUM,
            headless=True,
            args=["--no-sandbox", "--force-color-profile=srgb"],
        )
        page = browser.new_page(viewport={"width": 1000, "height": 700})
        page.goto(url)
        yield tmp_path, page, url
        browser.close()
    server.terminate()
    server.wait(timeout=10)


def test_the_canvas_shows_the_pixels_of_lucent_render(preview):
    directory, page, _ = preview
    start = time.monotonic()
    wait_final(page)
    assert time.monotonic() - start < 20
    assert canvas_rgb(page) == render(directory)
    SCREENSHOT.parent.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(SCREENSHOT))


def test_an_edit_rerenders_and_an_error_shows_where_it_is(preview):
    directory, page, _ = preview
    first = wait_final(page)
    before = canvas_rgb(page)
    (directory / "scene.yaml").write_text(scene(1.0))
    edited = wait_final(page, first, timeout=2.0)
    after = canvas_rgb(page)
    assert after != before
    assert after == render(directory)

    broken = scene(1.0).replace("radius: 1 }", "radius: 1 ")
    (directory / "scene.yaml").write_text(broken)
    page.wait_for_selector("#error:not([hidden])", timeout=5000)
    message = page.inner_text("#error")
    cli = subprocess.run(
        [LUCENT, "render", "scene.yaml", "-q", "-o", "x.png"], cwd=directory, capture_output=True, text=True
    )
    assert cli.returncode == 2
    assert re.search(r"scene\.yaml:\d+:\d+", message), message
    assert message.strip() == cli.stderr.strip()
    # The last good image stays under the message.
    assert canvas_rgb(page) == after

    (directory / "scene.yaml").write_text(scene(0.0))
    wait_final(page, edited)
    assert page.is_hidden("#error")
    assert canvas_rgb(page) == before


def test_dragging_moves_the_camera_and_the_copied_line_renders_that_view(preview):
    directory, page, _ = preview
    first = wait_final(page)
    line_before = page.input_value("#camera-line")
    box = page.locator("#image").bounding_box()
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    page.mouse.move(x, y)
    page.mouse.down()
    for step in range(1, 11):
        page.mouse.move(x + 4 * step, y + step)
        time.sleep(0.02)
    page.mouse.up()
    wait_final(page, first)
    # The refined image after the drag: wait for one whose camera line changed.
    page.wait_for_function(
        f"() => window.lucentFrame.final && window.lucentFrame.camera !== {line_before!r}", timeout=20000
    )
    line = page.input_value("#camera-line")
    assert line.startswith("camera: {") and line != line_before
    shown = canvas_rgb(page)
    text = scene(0.0).replace(scene(0.0).splitlines()[0], line)
    (directory / "copied.yaml").write_text(text)
    assert render(directory, "copied.yaml") == shown

    page.click("#reset-camera")
    page.wait_for_function(
        f"() => window.lucentFrame.final && window.lucentFrame.camera !== {line!r}", timeout=20000
    )
    assert canvas_rgb(page) == render(directory)


def test_unknown_and_traversal_paths_are_404_and_a_closed_tab_harms_nothing(preview):
    _, page, url = preview
    for path in ["nothing", "..%2f..%2fetc%2fpasswd", "%2e%2e/Cargo.toml", "scene.yaml"]:
        assert page.request.get(url + path).status == 404, path
    first = wait_final(page)
    other = page.context.browser.new_page()
    other.goto(url)
    other.wait_for_function("() => window.lucentFrame !== null", timeout=20000)
    # Ask for a longer render, then kill the second tab while it streams.
    page.select_option("#integrator", "path")
    other.close()
    page.fill("#spp", "8")
    page.dispatch_event("#spp", "change")
    page.wait_for_function(
        f"() => window.lucentFrame.final && window.lucentFrame.id > {first} && window.lucentFrame.spp === 8",
        timeout=30000,
    )
    assert page.request.get(url).status == 200
