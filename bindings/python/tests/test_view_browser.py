"""vrc.view in a real browser: Debian's Chromium, headless, driven by
Playwright (executable_path set; Playwright's own browser download is never
used). Skips, with the reason, when Playwright or Chromium is missing.

The page is used as a user would: the mouse drags control points and
orbits the image, a Slicer .vp is uploaded through the file input, the
save buttons' downloads are read back with vrc."""

import io
import os

import numpy as np
import pytest

import vrc
from vrc.view.browser import ServerProcess, find_chromium, launch, open_page

sync_api = pytest.importorskip("playwright.sync_api", reason="Playwright for Python is not installed")
PIL = pytest.importorskip("PIL.Image")
if find_chromium() is None:
    pytest.skip("no Chromium on PATH (apt-get install chromium, or set VRC_CHROMIUM)", allow_module_level=True)

SIZE = 192


@pytest.fixture(scope="module")
def browser():
    with sync_api.sync_playwright() as p:
        b = launch(p)
        yield b
        b.close()


@pytest.fixture(scope="module")
def server():
    with ServerProcess(["--size", str(SIZE), "--coarse", "4"]) as srv:
        yield srv


@pytest.fixture
def page(browser, server):
    page = open_page(browser, server.url)
    yield page
    page.close()


def settle(page, timeout_ms=30000):
    """The last frame's meta once no update is pending and it is a full one;
    fails after timeout_ms (a page that never settles must not hang the run)."""
    meta = page.evaluate("(t) => Promise.race([vrcView.settle(), new Promise((r) => setTimeout(() => r(null), t))])",
                         timeout_ms)
    assert meta is not None, "the page did not settle on a full frame within %d ms" % timeout_ms
    return meta


def drag(page, start, end, steps=8):
    page.mouse.move(*start)
    page.mouse.down()
    page.mouse.move(*end, steps=steps)
    page.mouse.up()


def test_page_loads_with_image_and_histogram(page):
    state = page.evaluate("({frames: vrcView.framesFull, alpha: vrcView.alphaSum(), bins: vrcView.hist.counts.length,"
                          " presets: Array.from(document.querySelectorAll('.vrc-preset option')).map(o => o.value)})")
    assert state["frames"] >= 1 and state["alpha"] > 0 and state["bins"] == 256
    assert set(vrc.TransferFunction.presets()) <= set(state["presets"])
    # the histogram's log toggle redraws it (the canvas changes)
    before = page.evaluate("document.querySelector('.vrc-tf').toDataURL()")
    page.click(".vrc-log")
    assert page.evaluate("document.querySelector('.vrc-tf').toDataURL()") != before


def test_dragging_points_to_zero_opacity_clears_the_image(page):
    alpha0 = page.evaluate("vrcView.alphaSum()")
    n = page.evaluate("vrcView.tf.points.length")
    for i in range(n):
        if page.evaluate("vrcView.tf.points[%d][1]" % i) > 0:
            x = page.evaluate("vrcView.tf.points[%d][0]" % i)
            drag(page, page.evaluate("vrcView.pointToClient(%d)" % i), page.evaluate("vrcView.valueToClient(%r, -0.2)" % x))
    settle(page)
    assert page.evaluate("Math.max(...vrcView.tf.points.map(p => p[1]))") == 0
    assert page.evaluate("vrcView.alphaSum()") == 0, "no opacity left, yet the image is not transparent"
    # one point up to full opacity: more coverage than the starting TF
    i = n - 1
    x = page.evaluate("vrcView.tf.points[%d][0]" % i)
    drag(page, page.evaluate("vrcView.pointToClient(%d)" % i), page.evaluate("vrcView.valueToClient(%r, 1.2)" % x))
    settle(page)
    assert page.evaluate("vrcView.tf.points[%d][1]" % i) == 1
    assert page.evaluate("vrcView.alphaSum()") > alpha0


def test_a_tf_drag_shows_the_grid_then_a_full_frame(page):
    """While a control point is dragged the frames are the full view's every
    4th ray (SIZE/4 a side, drawn scaled to the canvas); the release brings a
    full frame of the TF as dropped."""
    settle(page)
    first = page.evaluate("vrcView.timings.length")
    i = page.evaluate("vrcView.tf.points.length") - 1
    x = page.evaluate("vrcView.tf.points[%d][0]" % i)
    a = page.evaluate("vrcView.tf.points[%d][1]" % i)
    drag(page, page.evaluate("vrcView.pointToClient(%d)" % i),
         page.evaluate("vrcView.valueToClient(%r, %r)" % (x, 0.2 if a > 0.5 else 0.9)), steps=16)
    meta = settle(page)
    frames = page.evaluate("vrcView.timings.slice(%d).map(t => [t.quality, t.width, t.kind])" % first)
    assert meta["quality"] == "full" and meta["width"] == SIZE
    grid = [f for f in frames if f[0] == "grid"]
    assert grid, frames
    assert all(f[1] == SIZE // 4 and f[2] == "tf_drag" for f in grid), grid
    assert frames[-1] == ["full", SIZE, "tf"], frames
    assert page.evaluate("document.querySelector('.vrc-image').width") == SIZE
    assert "grid" not in page.evaluate("document.querySelector('.vrc-status').textContent")


def test_adding_and_deleting_points_and_colour(page):
    n = page.evaluate("vrcView.tf.points.length")
    lo, hi = page.evaluate("vrcView.tf.range")
    xy = page.evaluate("vrcView.valueToClient(%r, 0.5)" % ((lo + hi) / 2))
    page.mouse.click(*xy)
    assert page.evaluate("vrcView.tf.points.length") == n + 1
    page.evaluate("(() => { const c = document.querySelector('.vrc-color'); c.value = '#ff0000';"
                  " c.dispatchEvent(new Event('input')); })()")
    sel = page.evaluate("vrcView.selected")
    assert page.evaluate("vrcView.tf.points[%d][2]" % sel) == "#ff0000"
    settle(page)
    page.mouse.click(*page.evaluate("vrcView.pointToClient(%d)" % sel), button="right")
    assert page.evaluate("vrcView.tf.points.length") == n


def test_orbit_uses_the_coarse_cache_then_the_full_one(page):
    before = np.array(page.evaluate("Array.from(vrcView.imagePixels())"))
    az0 = page.evaluate("vrcView.view.azimuth")
    shown = page.evaluate("vrcView.progressShown")
    box = page.locator(".vrc-image").bounding_box()
    cx, cy = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    drag(page, (cx, cy), (cx + 120, cy + 30), steps=12)
    meta = settle(page)
    assert meta["quality"] == "full" and meta["width"] == SIZE
    assert page.evaluate("vrcView.progressShown") > shown, "no progress bar during the full build"
    assert page.is_hidden(".vrc-progress")
    assert page.evaluate("vrcView.view.azimuth") == pytest.approx(az0 - 60)
    qualities = page.evaluate("vrcView.timings.map(t => t.quality)")
    assert "coarse" in qualities, qualities
    coarse_w = page.evaluate("vrcView.timings.filter(t => t.quality === 'coarse').length")
    assert coarse_w >= 1
    after = np.array(page.evaluate("Array.from(vrcView.imagePixels())"))
    assert np.abs(after - before).mean() > 1.0, "orbiting did not change the view"


def test_slicer_vp_upload(page, tmp_path):
    # a Slicer volume property: opaque red band over voxel values 100..150
    vp = tmp_path / "band.vp"
    vp.write_text("1\n1\n0.9\n0.1\n0.2\n10\n8 90 0 100 0.9 150 0.9 160 0\n4 0 1 255 1\n"
                  "8 90 1 0 0 160 1 0 0\n")
    frames = page.evaluate("vrcView.framesFull")
    page.set_input_files(".vrc-file", str(vp))
    page.wait_for_function("vrcView.framesFull > %d" % frames)
    settle(page)
    pts = page.evaluate("vrcView.tf.points")
    xs = np.array([p[0] for p in pts])
    ops = np.array([p[1] for p in pts])
    probe = np.array([50, 95, 125, 155, 200.0])
    np.testing.assert_allclose(np.interp(probe, xs, ops), [0, 0.45, 0.9, 0.45, 0], atol=0.03)
    assert all(p[2] == "#ff0000" for p in pts if p[1] > 0)
    img = np.array(page.evaluate("Array.from(vrcView.imagePixels())")).reshape(SIZE, SIZE, 4)
    lit = img[img[..., 3] > 0]
    assert len(lit) > 0 and (lit[:, 0] > lit[:, 1]).mean() > 0.9, "the red TF does not give a red image"


@pytest.mark.parametrize("fmt,button", [("vrc", ".vrc-save-vrc"), ("paraview", ".vrc-save-paraview"),
                                        ("slicer", ".vrc-save-slicer")])
def test_saved_tf_reads_back_with_vrc(page, tmp_path, fmt, button):
    page.evaluate("vrcView.setTF({range: vrcView.tf.range, points: [[20, 0, '#000000'], [120, 0.3, '#ff8000'],"
                  " [200, 0.9, '#ffffff']]})")
    settle(page)
    with page.expect_download() as dl:
        page.click(button)
    path = tmp_path / dl.value.suggested_filename
    dl.value.save_as(str(path))
    tf = vrc.TransferFunction.load(str(path), entries=2048)
    assert tf.domain == ("voxel", (20.0, 200.0))
    t = np.clip((np.array([20, 70, 120, 160, 200.0]) - 20) / 180, 0, 1)
    got = tf.table[np.floor(t * 2047 + 0.5).astype(int)]
    np.testing.assert_allclose(got[:, 3], [0, 0.15, 0.3, 0.6, 0.9], atol=0.01)
    np.testing.assert_allclose(got[2, :3], [1, 128 / 255, 0], atol=0.01)


def test_image_saved_as_png(page, tmp_path):
    with page.expect_download() as dl:
        page.click(".vrc-save-png")
    path = tmp_path / "img.png"
    dl.value.save_as(str(path))
    img = np.asarray(PIL.open(str(path)))
    assert img.shape == (SIZE, SIZE, 4) and img[..., 3].max() > 0


def test_preset_menu(page):
    frames = page.evaluate("vrcView.framesFull")
    page.select_option(".vrc-preset", "bone")
    page.wait_for_function("vrcView.framesFull > %d" % frames)
    settle(page)
    assert page.evaluate("vrcView.tf.points.length") >= 2


def test_light_control_relights_a_reflection_cube_cache(browser):
    with ServerProcess(["--size", "128", "--storage", "reflection_cube"]) as srv:
        page = open_page(browser, srv.url)
        assert page.is_visible(".vrc-light-az")
        before = np.array(page.evaluate("Array.from(vrcView.imagePixels())"))
        frames = page.evaluate("vrcView.framesFull")
        page.fill(".vrc-light-az", "-120")
        page.dispatch_event(".vrc-light-az", "input")
        page.wait_for_function("vrcView.framesFull > %d" % frames)
        meta = settle(page)
        assert meta["build_ms"] == 0, "relighting rebuilt the cache"
        after = np.array(page.evaluate("Array.from(vrcView.imagePixels())"))
        assert np.abs(after - before).mean() > 0.5
        page.close()


def test_the_air_threshold_is_shaded_over_the_histogram(browser, page):
    """With --air the page shades the values at or below it (the caches
    hold no sample there) and names it in the title; without, nothing."""
    probe = ("(() => { const c = document.querySelector('.vrc-tf'); const r = vrcView.tf.range;"
             " return {air: vrcView.airValue, lo: r[0], hi: r[1], title: document.querySelector('.vrc-title').textContent,"
             " alpha: c.getContext('2d').getImageData(12, 12, 1, 1).data[3]}; })()")
    plain = page.evaluate(probe)
    assert plain["air"] is None and "air" not in plain["title"] and plain["alpha"] == 0
    with ServerProcess(["--size", "96", "--air", "0.3"]) as srv:
        p = open_page(browser, srv.url)
        got = p.evaluate(probe)
        assert abs(got["air"] - (got["lo"] + 0.3 * (got["hi"] - got["lo"]))) < 1e-9
        assert "air ≤" in got["title"] and got["alpha"] > 100
        p.close()


def test_requests_without_the_token_are_refused(browser, server):
    base = server.url.split("?")[0]
    page = browser.new_page()
    r = page.goto(base)
    assert r.status == 403
    r = page.goto(base + "?token=not-the-token")
    assert r.status == 403
    # and the WebSocket: the handshake fails, the socket never opens
    opened = page.evaluate("""url => new Promise(res => { const ws = new WebSocket(url);
        ws.onopen = () => res(true); ws.onerror = () => res(false); })""",
                           base.replace("http:", "ws:") + "ws?token=wrong")
    assert opened is False
    page.close()


def test_dropping_a_tf_file_on_the_page(page):
    # a ParaView preset in data values, dropped as a file onto the editor
    text = ('[{"Name": "drop", "AbsoluteRange": true, "RGBPoints": [0, 0, 0, 1, 255, 0, 0, 1],'
            ' "Points": [0, 0, 0.5, 0, 60, 0, 0.5, 0, 61, 0.7, 0.5, 0, 255, 0.7, 0.5, 0]}]')
    frames = page.evaluate("vrcView.framesFull")
    page.evaluate("""text => { const dt = new DataTransfer();
        dt.items.add(new File([text], "drop.json", {type: "application/json"}));
        document.querySelector(".vrc-view").dispatchEvent(new DragEvent("drop", {dataTransfer: dt, bubbles: true})); }""",
                  text)
    page.wait_for_function("vrcView.framesFull > %d" % frames)
    settle(page)
    pts = page.evaluate("vrcView.tf.points")
    xs, ops = np.array([p[0] for p in pts]), np.array([p[1] for p in pts])
    np.testing.assert_allclose(np.interp([30, 100, 200], xs, ops), [0, 0.7, 0.7], atol=0.02)
    assert {p[2] for p in pts} == {"#0000ff"}


def test_a_bad_tf_file_is_reported_not_applied(page, tmp_path):
    bad = tmp_path / "bad.vp"
    bad.write_text("this is not a volume property\n")
    before = page.evaluate("JSON.stringify(vrcView.tf)")
    page.set_input_files(".vrc-file", str(bad))
    page.wait_for_function("vrcView.errors.length > 0")
    assert page.evaluate("document.querySelector('.vrc-status').classList.contains('error')")
    assert page.evaluate("JSON.stringify(vrcView.tf)") == before
