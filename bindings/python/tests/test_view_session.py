"""vrc.view without a browser: the Session's frames, the latest-wins slot
and the Controller's protocol; the server refuses requests without the
token (HTTP and WebSocket) and serves frames with it."""

import asyncio
import io
import json
import struct
import threading
import time

import numpy as np
import pytest

import vrc
from vrc.view import Controller, LatestSlot, Session

PIL = pytest.importorskip("PIL.Image")


@pytest.fixture(scope="module")
def session():
    return Session(vrc.Volume.phantom("shepp_logan", 48), size=64, coarse_factor=4)


def decode(png):
    return np.asarray(PIL.open(io.BytesIO(png)).convert("RGBA"))


def test_histogram_and_presets(session):
    h = session.histogram()
    assert sum(h["counts"]) == 48 ** 3 and h["range"] == list(session.window)
    for name in vrc.TransferFunction.presets():
        st = session.preset_state(name)
        assert 2 <= len(st["points"]) <= 48
        assert st["points"][0][0] == session.window[0] and st["points"][-1][0] == session.window[1]


def test_render_full_coarse_and_transparent(session):
    tf = session.preset_state("bone")
    view = {"azimuth": 10, "elevation": 5, "zoom": 1}
    png, meta = session.render(tf, view)
    img = decode(png)
    assert img.shape == (64, 64, 4) and img[..., 3].max() > 0 and meta["build_ms"] > 0
    png2, meta2 = session.render(tf, view)  # same view: no rebuild
    assert meta2["build_ms"] == 0 and png2 == png
    coarse, cmeta = session.render(tf, dict(view, azimuth=50), quality="coarse")
    assert decode(coarse).shape == (16, 16, 4) and cmeta["quality"] == "coarse"
    clear = {"range": tf["range"], "points": [[p[0], 0.0, p[2]] for p in tf["points"]]}
    assert decode(session.render(clear, view)[0])[..., 3].max() == 0


def test_the_orbit_cache_samples_every_coarse_step_voxels():
    """The drag cache of an orbit is sampled every coarse_step voxels (the
    full one every voxel), and its frame is that cache's composite."""
    vol = vrc.Volume.phantom("shepp_logan", 48)
    s = Session(vol, size=64, coarse_factor=4, coarse_step=2.5)
    view = {"azimuth": 20, "elevation": 10, "zoom": 1}
    tf = s.preset_state("skin")
    s.render(tf, view)
    png, meta = s.render(tf, dict(view, azimuth=40), quality="coarse")
    assert s._caches["full"][1].stats.step == 1.0 and s._caches["coarse"][1].stats.step == 2.5
    cam = vrc.Camera.orbit(vol, 40, 10, 1, width=16)
    want = vrc.Cache.build(vol, cam, lazy_shading=True, step=2.5).composite(s.tf_from_state(tf))
    assert png == vrc.encode_png(want, preset="fast")
    assert Session(vol, size=64).coarse_step == 2.0
    for bad in (0, -1, 1e3, float("nan")):
        with pytest.raises(ValueError):
            Session(vol, size=64, coarse_step=bad)


def test_the_air_threshold_leaves_air_out_of_both_caches():
    """air_threshold (vrc.view --air) is the build's: the full and the
    orbit's caches leave out the samples at or below it, and each frame is
    the composite of a cache built with it."""
    vol = vrc.Volume.phantom("shepp_logan", 48)
    view = {"azimuth": 20, "elevation": 10, "zoom": 1}
    s, s0 = Session(vol, size=64, coarse_factor=4, air_threshold=0.3), Session(vol, size=64, coarse_factor=4)
    tf = s.preset_state("grayscale")
    png, _ = s.render(tf, view)
    s0.render(tf, view)
    assert s._caches["full"][1].stats.samples < s0._caches["full"][1].stats.samples
    cam = vrc.Camera.orbit(vol, 20, 10, 1, width=64)
    assert png == vrc.encode_png(vrc.Cache.build(vol, cam, air_threshold=0.3).composite(s.tf_from_state(tf)),
                                 preset="fast")
    s.render(tf, dict(view, azimuth=40), quality="coarse")
    s0.render(tf, dict(view, azimuth=40), quality="coarse")
    assert s._caches["coarse"][1].stats.samples < s0._caches["coarse"][1].stats.samples
    assert s.air_threshold == 0.3 and s0.air_threshold is None
    assert s.init_message()["volume"]["air_threshold"] == 0.3 and s0.init_message()["volume"]["air_threshold"] is None
    for bad in (-0.1, 1.0, float("nan")):
        with pytest.raises(ValueError):
            Session(vol, size=64, air_threshold=bad)


def test_edits_recomposite_only_what_they_touch():
    """Full frames go through the composite state: a narrow edit composites
    few rays, and every frame equals a full composite of the same TF."""
    s = Session(vrc.Volume.phantom("shepp_logan", 48), size=64, coarse_factor=4)
    view = {"azimuth": 20, "elevation": 10, "zoom": 1}
    tf = s.preset_state("skin")
    png, meta = s.render(tf, view)
    assert meta["rays_composited"] == 64 * 64  # the first frame: every ray
    cache = s._caches["full"][1]
    pts = [list(p) for p in tf["points"]]
    # move the most opaque inner point a little, between its neighbours
    k = max(range(1, len(pts) - 1), key=lambda i: pts[i][1])
    pts[k][0] = pts[k][0] + 0.25 * (pts[k + 1][0] - pts[k][0])
    edited = {"range": tf["range"], "points": pts}
    png2, meta2 = s.render(edited, view)
    assert 0 < meta2["rays_composited"] < 64 * 64
    full = vrc.Image(64, 64)
    cache.composite(s.tf_from_state(edited), out=full)
    assert png2 == full.encode_png(preset="fast")
    _, meta3 = s.render(edited, view)  # the same TF again: nothing to do
    assert meta3["rays_composited"] == 0


def test_tf_drag_frames_are_the_full_frames_grid():
    """A TF drag's frames ("grid") are the full cache's every 4th ray, equal
    to the full frame's pixels there; they leave the composite state alone,
    so the release recomposites only what the whole drag changed."""
    s = Session(vrc.Volume.phantom("shepp_logan", 48), size=64, coarse_factor=4)
    view = {"azimuth": 20, "elevation": 10, "zoom": 1}
    tf = s.preset_state("skin")
    s.render(tf, view)
    cache = s._caches["full"][1]
    pts = [list(p) for p in tf["points"]]
    k = max(range(1, len(pts) - 1), key=lambda i: pts[i][1])
    full = vrc.Image(64, 64)
    for step in (0.1, 0.2, 0.3):  # the drag's frames
        pts[k][0] = tf["points"][k][0] + step * (tf["points"][k + 1][0] - tf["points"][k][0])
        edited = {"range": tf["range"], "points": [list(p) for p in pts]}
        png, meta = s.render(edited, view, quality="grid")
        assert meta["quality"] == "grid" and (meta["width"], meta["height"]) == (16, 16)
        assert meta["build_ms"] == 0 and meta["rays_composited"] is None
        cache.composite(s.tf_from_state(edited), out=full)
        assert png == vrc.encode_png(np.ascontiguousarray(full.array[::4, ::4]), preset="fast")
    # the release: a full frame, through the state that still holds the TF
    # before the drag, so only the rays the drag touched are composited
    png, meta = s.render(edited, view)
    assert meta["quality"] == "full" and 0 < meta["rays_composited"] < 64 * 64
    assert png == full.encode_png(preset="fast")
    # just after an orbit, before the full cache of the new view is built, a
    # TF drag shows the coarse cache rather than building inside the drag
    orbit = dict(view, azimuth=70)
    s.render(edited, orbit, quality="coarse")
    _, meta = s.render(tf, orbit, quality="grid")
    assert meta["quality"] == "coarse" and meta["build_ms"] == 0
    # tf_drag "full" (or a coarse factor the grid cannot take) keeps full frames
    sharp = Session(vrc.Volume.phantom("shepp_logan", 48), size=64, tf_drag="full")
    assert sharp.render(tf, view, quality="grid")[1]["quality"] == "full"
    assert Session(vrc.Volume.phantom("shepp_logan", 48), size=64, coarse_factor=1).tf_drag == "full"
    with pytest.raises(ValueError):
        Session(vrc.Volume.phantom("shepp_logan", 48), size=64, tf_drag="blurry")


def test_latest_slot_drops_older_items():
    slot = LatestSlot()
    for i in range(5):
        slot.put(i)
    assert slot.take() == 4 and slot.dropped == 4 and not slot.pending()
    slot.close()
    assert slot.take() is None


class SlowSession:
    """Stands in for a Session whose render takes a while."""

    def __init__(self):
        self.tf, self.view = {"points": []}, {"azimuth": 0, "elevation": 0}
        self.rendered = []
        self.qualities = []
        self.gate = threading.Event()

    def default_light(self):
        return None

    def render(self, tf, view, light, quality, progress):
        self.gate.wait(10)
        self.rendered.append(tf)
        self.qualities.append(quality)
        return b"png", {"quality": quality}


def test_controller_composites_only_the_newest_update():
    s = SlowSession()
    frames, msgs = [], []
    ctl = Controller(s, msgs.append, lambda meta, png: frames.append(meta))
    ctl.handle({"type": "update", "id": 1, "tf": "first"})
    time.sleep(0.2)  # the worker is now inside render("first")
    for i in range(2, 12):
        ctl.handle({"type": "update", "id": i, "tf": "tf%d" % i})
    s.gate.set()
    t0 = time.time()
    while len(frames) < 2 and time.time() - t0 < 10:
        time.sleep(0.01)
    time.sleep(0.2)
    ctl.close()
    assert s.rendered == ["first", "tf11"]
    assert [f["id"] for f in frames] == [1, 11] and frames[-1]["dropped"] == 9
    ctl.handle({"type": "nonsense"})
    assert msgs[-1]["type"] == "error"


def test_controller_picks_the_quality_from_the_phases():
    """An orbit's drag gets the coarse cache, a TF drag the full cache's grid,
    a release (or an update that does not say) a full frame."""
    s = SlowSession()
    s.gate.set()
    frames = []
    ctl = Controller(s, lambda msg: None, lambda meta, png: frames.append(meta))
    updates = [({"tf": "a", "tf_phase": "drag"}, "grid"), ({"tf": "b", "tf_phase": "drag"}, "grid"),
               ({"tf": "b", "tf_phase": "end"}, "full"), ({"tf": "c", "tf_phase": "drag"}, "grid"),
               ({"tf": "c"}, "full"), ({"view": {"azimuth": 5, "elevation": 0, "phase": "drag"}}, "coarse"),
               ({"view": {"azimuth": 5, "elevation": 0, "phase": "end"}}, "full")]
    for i, (msg, _) in enumerate(updates):
        ctl.handle(dict(msg, type="update", id=i + 1))
        t0 = time.time()
        while len(frames) < i + 1 and time.time() - t0 < 10:
            time.sleep(0.005)
    ctl.close()
    assert s.qualities == [q for _, q in updates]


def test_controller_replies(session):
    msgs = []
    ctl = Controller(session, msgs.append, lambda meta, png: None)
    ctl.handle({"type": "hello"})
    assert msgs[-1]["type"] == "init" and msgs[-1]["presets"] == vrc.TransferFunction.presets()
    ctl.handle({"type": "preset", "name": "skin"})
    assert msgs[-1]["type"] == "tf"
    ctl.handle({"type": "save_tf", "format": "paraview", "tf": msgs[-1]["tf"]})
    assert msgs[-1]["type"] == "file" and json.loads(msgs[-1]["text"])[0]["AbsoluteRange"] is True
    ctl.handle({"type": "preset", "name": "no-such-preset"})
    assert msgs[-1]["type"] == "error"
    ctl.close()


aiohttp = pytest.importorskip("aiohttp")


def test_server_requires_the_token(session):
    from vrc.view import server

    async def main():
        runner, url = await server.start(session)
        base, token = url.split("?token=")
        try:
            async with aiohttp.ClientSession() as http:
                for path in ("", "static/view.js", "ws"):
                    for query in ("", "?token=", "?token=wrong" + token):
                        async with http.get(base + path + query) as r:
                            assert r.status == 403, (path, query)
                    with pytest.raises(aiohttp.WSServerHandshakeError) as e:
                        await http.ws_connect(base + "ws?token=x")
                    assert e.value.status == 403
                async with http.get(url) as r:
                    assert r.status == 200 and "view.js" in await r.text()
                async with http.get(base + "static/view.js?token=" + token) as r:
                    assert r.status == 200 and "createEditor" in await r.text()
                async with http.ws_connect(base + "ws?token=" + token) as ws:
                    await ws.send_json({"type": "hello"})
                    init = await ws.receive_json(timeout=30)
                    assert init["type"] == "init"
                    await ws.send_json({"type": "update", "id": 7, "tf": init["tf"], "view": init["view"]})
                    while True:
                        msg = await ws.receive(timeout=60)
                        if msg.type == aiohttp.WSMsgType.BINARY:
                            break
                    n = struct.unpack(">I", msg.data[:4])[0]
                    meta = json.loads(msg.data[4:4 + n])
                    assert meta["id"] == 7 and decode(msg.data[4 + n:]).shape == (64, 64, 4)
        finally:
            await runner.cleanup()
        assert base.startswith("http://127.0.0.1:")

    asyncio.run(main())


def test_load_volume_reads_files_and_the_cli_refuses_bad_ones(tmp_path, capsys):
    from vrc.view import cli, load_volume
    data = (np.arange(4 * 5 * 6) % 251).astype(np.uint8).reshape(6, 5, 4)
    raw = tmp_path / "v.raw"
    data.tofile(raw)
    v = load_volume(raw, raw_type="u8", raw_dims=(4, 5, 6), spacing=(1, 1, 2))
    assert v.dims == (4, 5, 6) and np.array_equal(v.array, data)
    nrrd = tmp_path / "v.nrrd"
    nrrd.write_bytes(b"NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4 5 6\nspacings: 1 1 2\n"
                     b"encoding: raw\n\n" + data.tobytes())
    assert np.array_equal(load_volume(nrrd).array, data)
    assert load_volume(None).dims[0] > 0  # the phantom
    assert cli.main([str(tmp_path / "missing.nrrd")]) == 2
    assert "missing.nrrd" in capsys.readouterr().err
    assert cli.parser().parse_args([]).tf_drag == "grid"
    assert cli.parser().parse_args(["--tf-drag", "full"]).tf_drag == "full"
    assert cli.parser().parse_args(["--coarse-step", "3"]).coarse_step == 3.0
    assert cli.parser().parse_args([]).air is None and cli.parser().parse_args(["--air", "0.15"]).air == 0.15
    assert cli.main([str(raw), "--type", "u8", "--dims", "4,5,6", "--air", "1.5"]) == 2
    assert "air_threshold" in capsys.readouterr().err
    for size, k in ((0, 4), (-5, 4), (20000, 4), (64, 0), (64, -2)):  # a side of 0 was 512 pixels
        with pytest.raises(ValueError, match="coarse_factor"):
            Session(v, size=size, coarse_factor=k)
    assert cli.main([str(raw), "--type", "u8", "--dims", "4,5,6", "--coarse", "0"]) == 2
    assert "coarse_factor" in capsys.readouterr().err


def test_cli_prints_a_tokened_local_url_and_opens_the_browser(tmp_path):
    """--open hands the printed URL to the web browser ($BROWSER here: a
    command that writes it to a file)."""
    import os
    import shlex
    import sys
    from vrc.view.browser import ServerProcess
    out = tmp_path / "opened.txt"
    script = "import sys; open(%r, 'w').write(sys.argv[1])" % str(out)
    env = dict(os.environ, BROWSER="%s -c %s %%s" % (shlex.quote(sys.executable), shlex.quote(script)))
    with ServerProcess(["--open", "--size", "32"], env=env) as srv:
        t0 = time.time()
        while not out.exists() and time.time() - t0 < 20:
            time.sleep(0.05)
        assert out.read_text() == srv.url
    assert srv.url.startswith("http://127.0.0.1:") and len(srv.url.split("token=")[1]) >= 20


def test_page_works_offline():
    """The page loads nothing from elsewhere: no URL with a host in its
    files, and only its own three files."""
    import os
    import re
    from vrc.view import server
    names = sorted(os.listdir(server.STATIC))
    assert names == sorted(server._STATIC_FILES)
    for name in names:
        text = open(os.path.join(server.STATIC, name), encoding="utf-8").read()
        assert not re.search(r"(https?:)?//[a-z0-9.-]+\.[a-z]{2,}/", text), name


def test_controller_survives_malformed_messages():
    """A client's malformed message gets an error reply: it neither raises
    out of handle (which ended the WebSocket) nor stops the render worker,
    and the next good update still gets its frame."""
    s = Session(vrc.Volume.phantom("shepp_logan", 32), size=32, storage="reflection_cube")
    good = {"type": "update", "tf": s.tf, "view": s.view, "light": None}
    bad = [{"type": "update", "view": "abc"}, {"type": "update", "view": None},
           {"type": "update", "view": {"azimuth": 0, "elevation": 0, "zoom": []}},
           {"type": "update", "light": [1]},
           {"type": "update", "id": float("inf")}, {"type": "update", "id": "7"},
           {"type": "load_tf", "name": 5, "data": "AAAA"}, {"type": "save_tf", "tf": 5}]
    for i, msg in enumerate(bad):
        msgs, frames = [], []
        ctl = Controller(s, msgs.append, lambda meta, png: frames.append(meta))
        ctl.handle(dict(msg, id=msg.get("id", i)))
        ctl.handle(dict(good, id=100 + i))
        t0 = time.time()
        while not frames and time.time() - t0 < 20:
            time.sleep(0.01)
        ctl.close()
        assert [m["type"] for m in msgs if m["type"] == "error"] == ["error"], (msg, msgs)
        assert [f["id"] for f in frames] == [100 + i], msg


def test_drawn_messages_keep_only_their_timings():
    """The page's frame timings are kept (the last 1000), not whatever else
    a client puts in its drawn messages."""
    import os
    import tracemalloc
    ctl = Controller(SlowSession(), lambda msg: None, lambda meta, png: None)
    tracemalloc.start()
    before = tracemalloc.get_traced_memory()[0]
    for i in range(64):  # each as json.loads makes it: a new 1 MB string
        ctl.handle({"type": "drawn", "id": i, "draw_ms": 1.5, "total_ms": 9, "pad": os.urandom(1 << 19).hex()})
    grown = tracemalloc.get_traced_memory()[0] - before
    tracemalloc.stop()
    ctl.close()
    assert grown < 4 << 20, grown
    assert ctl.timings[-1] == {"id": 63.0, "draw_ms": 1.5, "total_ms": 9.0} and len(ctl.timings) == 64


def test_the_server_answers_json_too_deep_to_read(session):
    """Arrays nested deeper than json.loads can go are not JSON to the
    server: an error reply, and the WebSocket stays open."""
    from vrc.view import server

    async def main():
        runner, url = await server.start(session)
        base, token = url.split("?token=")
        try:
            async with aiohttp.ClientSession() as http:
                async with http.ws_connect(base + "ws?token=" + token) as ws:
                    await ws.send_str("[" * 100000 + "]" * 100000)
                    await ws.send_json({"type": "hello"})
                    assert (await ws.receive_json(timeout=30))["message"] == "not JSON"
                    assert (await ws.receive_json(timeout=30))["type"] == "init"
        finally:
            await runner.cleanup()

    asyncio.run(main())


def test_making_the_app_warns_of_nothing(session):
    """The app's keys are aiohttp AppKeys where aiohttp has them: a str key
    warned (NotAppKeyWarning) each time the server started."""
    import warnings
    from vrc.view import server
    for _ in range(2):
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            server.make_app(session, "token")
