"""The contract through the binding: composite(build(v)) == render_direct(v),
bit for bit, for several TFs, views, voxel types and options."""

import numpy as np
import pytest

import vrc
from conftest import blob, TF_MAKERS, tf_ramp, tf_step, build_or_fail

VIEWS = {
    "front": dict(azimuth=0, elevation=0, zoom=1.0),
    "oblique": dict(azimuth=30, elevation=20, zoom=1.3),
    "below": dict(azimuth=200, elevation=-60, zoom=0.8),
    "ortho": dict(azimuth=45, elevation=35, zoom=1.2, projection="orthographic"),
}


@pytest.mark.parametrize("view", sorted(VIEWS))
@pytest.mark.parametrize("tf_name", sorted(TF_MAKERS))
def test_composite_equals_direct(volume, view, tf_name):
    cam = vrc.Camera.orbit(volume, width=40, height=32, **VIEWS[view])
    tf = TF_MAKERS[tf_name]()
    cache = vrc.Cache.build(volume, cam)
    a = cache.composite(tf)
    b = vrc.render_direct(volume, cam, tf)
    assert a.shape == (32, 40, 4) and a.dtype == np.float32
    assert np.array_equal(a, b)
    # The image is not empty (so the equality says something).
    assert a[..., 3].max() > 0.05


@pytest.mark.parametrize("dtype", [np.uint8, np.uint16, np.float32])
def test_voxel_types(dtype):
    vol = vrc.Volume(blob(24, dtype), spacing=(1.0, 1.2, 0.8))
    assert vol.dtype == np.dtype(dtype)
    assert vol.dims == (24, 24, 24) and vol.shape == (24, 24, 24)
    assert vol.spacing == (1.0, 1.2, 0.8)
    cam = vrc.Camera.orbit(vol, 60, 10, 1.0, 32)
    tf = tf_ramp()
    img = vrc.Cache.build(vol, cam).composite(tf)
    assert np.array_equal(img, vrc.render_direct(vol, cam, tf))
    assert img[..., 3].max() > 0.05


def test_float_window_default_and_given():
    a = blob(16, np.float32)
    v = vrc.Volume(a)
    assert v.window == (float(a.min()), float(a.max()))
    w = vrc.Volume(a, window=(0.0, 500.0))
    assert w.window == (0.0, 500.0)


def test_look_at_and_eye_inside(volume):
    tf = tf_step()
    for eye in [(40.0, -50.0, 30.0), (0.0, 0.0, 0.0), (3.0, -2.0, 1.0)]:
        cam = vrc.Camera.look_at(eye, target=(0.5, 1.0, 0.2), up=(0, 0, 1), width=24, height=20)
        img = vrc.Cache.build(volume, cam).composite(tf)
        assert np.array_equal(img, vrc.render_direct(volume, cam, tf))


@pytest.mark.parametrize("opts", [
    dict(step=0.5),
    dict(step=2.0, air_threshold=0.1),
    dict(storage="none"),
    dict(storage="reflection_cube"),
    dict(storage="reflection_cube", cube_resolution=16),
    dict(encoding="packed"),
    dict(lazy_shading=True),
    dict(shading=vrc.Shading(light_direction=(1, 0.5, -0.2), ambient=0.1, specular=0.8)),
])
def test_build_options_equal_direct(volume, camera, opts):
    tf = tf_ramp()
    cache = build_or_fail(volume, camera, **opts)
    a = cache.composite(tf)
    b = vrc.render_direct(volume, camera, tf, **opts)
    assert np.array_equal(a, b)


def test_composite_options_equal_direct(volume, camera):
    tf = tf_ramp()
    cache = vrc.Cache.build(volume, camera)
    bg = (0.1, 0.05, 0.0, 0.2)
    a = cache.composite(tf, termination=0.5, background=bg)
    b = vrc.render_direct(volume, camera, tf, termination=0.5, background=bg)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, cache.composite(tf))
    # Background shows where no ray hits anything: corner pixels.
    full = cache.composite(tf, background=bg)
    assert np.allclose(full[0, 0], bg)


def test_threads_and_rect_do_not_change_pixels(volume, camera, tf):
    cache = vrc.Cache.build(volume, camera, threads=1)
    ref = cache.composite(tf, threads=1)
    assert np.array_equal(ref, cache.composite(tf, threads=3))
    assert np.array_equal(ref, vrc.Cache.build(volume, camera, threads=2).composite(tf))
    x, y, w, h = 5, 7, 20, 11
    part = cache.composite(tf, rect=(x, y, w, h))
    assert np.array_equal(part[y:y + h, x:x + w], ref[y:y + h, x:x + w])
    mask = np.ones(part.shape[:2], bool)
    mask[y:y + h, x:x + w] = False
    assert not part[mask].any()


@pytest.mark.parametrize("encoding", ["plain", "packed"])
def test_scalar_path_same_pixels(volume, camera, tf, encoding, monkeypatch):
    """VRC_SCALAR forces the scalar step and VRC_NO_AVX2 the loops' SSE2
    build on an AVX2 CPU (each read at each composite): the same bits."""
    import platform
    cache = vrc.Cache.build(volume, camera, encoding=encoding)
    monkeypatch.delenv("VRC_SCALAR", raising=False)
    monkeypatch.delenv("VRC_NO_AVX2", raising=False)
    path = vrc.composite_path()
    assert path in ("avx2", "sse2", "scalar")
    if platform.machine() in ("x86_64", "AMD64"):
        assert path in ("avx2", "sse2")  # SSE2 is part of x86-64
    ref = cache.composite(tf)
    monkeypatch.setenv("VRC_NO_AVX2", "1")
    assert vrc.composite_path() == ("sse2" if path == "avx2" else path)
    assert np.array_equal(cache.composite(tf), ref)
    monkeypatch.delenv("VRC_NO_AVX2")
    monkeypatch.setenv("VRC_SCALAR", "1")
    assert vrc.composite_path() == "scalar"
    assert np.array_equal(cache.composite(tf), ref)
    assert np.array_equal(cache.composite(tf, threads=1), ref)
    monkeypatch.setenv("VRC_SCALAR", "0")
    assert vrc.composite_path() == path


def test_default_threads_follows_affinity(volume, camera, tf):
    """threads=None stands for the CPUs this thread may run on: one when it
    is confined to one CPU, with the same bits."""
    import os
    n = vrc.default_threads()
    assert 1 <= n <= 256
    cache = vrc.Cache.build(volume, camera)
    ref = cache.composite(tf)
    if not hasattr(os, "sched_getaffinity"):
        return  # not Linux: no affinity to follow
    saved = os.sched_getaffinity(0)
    assert n == min(len(saved), 256)
    os.sched_setaffinity(0, {min(saved)})
    try:
        assert vrc.default_threads() == 1
        assert np.array_equal(cache.composite(tf), ref)
        assert np.array_equal(cache.composite(tf, threads=2), ref)
    finally:
        os.sched_setaffinity(0, saved)
    assert vrc.default_threads() == n


def test_out_image_reused(volume, camera, tf):
    cache = vrc.Cache.build(volume, camera)
    img = vrc.Image(camera.width, camera.height)
    a = cache.composite(tf, out=img)
    assert a is img.array
    ref = a.copy()
    cache.composite(tf_step(), out=img)
    assert not np.array_equal(img.array, ref)
    cache.composite(tf, out=img)
    assert np.array_equal(img.array, ref)


def test_two_tfs(volume, camera):
    cache = vrc.Cache.build(volume, camera)
    t1, t2 = tf_ramp(), tf_step()
    a, b = cache.composite(t1), cache.composite(t2)
    for mix in ("post", "intermix_sum", "intermix_max"):
        m = cache.composite(t1, tf2=t2, mix=mix)
        assert np.array_equal(m, vrc.render_direct(volume, camera, t1, tf2=t2, mix=mix))
    post = cache.composite(t1, tf2=t2, mix="post", mix_weight=0.25)
    assert np.allclose(post, 0.75 * a + 0.25 * b, atol=1e-5)


def test_stats(volume, camera):
    cache = vrc.Cache.build(volume, camera, step=0.5)
    s = cache.stats
    assert isinstance(s, vrc.CacheStats)
    assert (s.width, s.height) == (camera.width, camera.height) == (48, 40)
    assert cache.shape == (40, 48, 4)
    assert s.rays == 48 * 40
    assert s.storage == "preshade" and s.encoding == "plain"
    assert s.samples > 0 and s.bytes > 0 and s.runs > 0
    assert s.step == 0.5
    assert s.as_dict()["samples"] == s.samples
    air = vrc.Cache.build(volume, camera, step=0.5, air_threshold=0.3).stats
    assert air.samples < s.samples


def test_camera_properties(volume):
    cam = vrc.Camera.orbit(volume, 0, 0, 1.0, 64, 32)
    assert (cam.width, cam.height, cam.shape) == (64, 32, (32, 64, 4))
    assert cam.projection == "perspective"
    # Azimuth 0, elevation 0 looks along +y from the -y side.
    assert np.allclose(cam.forward, (0, 1, 0), atol=1e-12)
    assert cam.eye[1] < 0 and abs(cam.eye[0]) < 1e-9
    o, d = cam.ray(32.0, 16.0)
    assert np.allclose(o, cam.eye) and np.isclose(np.linalg.norm(d), 1.0)
    v = cam.view_matrix
    assert v.shape == (4, 4)
    # The view matrix takes the eye to the origin (row-major indexing).
    assert np.allclose(v @ np.append(cam.eye, 1.0), (0, 0, 0, 1), atol=1e-9)
    p = cam.projection_matrix(1.0, 100.0)
    assert p.shape == (4, 4) and p[3, 2] == -1.0
    ortho = vrc.Camera.orbit(volume, 10, 10, 2.0, 16, projection="orthographic")
    assert ortho.projection == "orthographic" and ortho.height == 16
    assert "Camera" in repr(ortho)


def test_volume_sample_and_array(voxels):
    v = vrc.Volume(voxels)
    assert v.array.base is not None and not v.array.flags.writeable
    assert np.shares_memory(v.array, voxels)
    # The centre voxel (odd size would be exact; use a corner instead).
    corner = v.sample((-15.5, -15.5, -15.5))
    assert corner == pytest.approx(voxels[0, 0, 0] / 255.0, abs=1e-6)
    c = vrc.Volume(voxels, copy=True)
    assert not np.shares_memory(c.array, voxels)
    assert np.array_equal(c.array, voxels)


def test_tf_table_and_lookup():
    t = np.linspace(0, 1, 16 * 4, dtype=np.float32).reshape(16, 4)
    tf = vrc.TransferFunction(t)
    assert tf.entries == len(tf) == 16
    assert np.array_equal(tf.table, t)
    r, g, b, a = tf.lookup(3, step=2.0)
    assert (r, g, b) == tuple(float(x) for x in t[3, :3])
    assert a == pytest.approx(1 - (1 - t[3, 3]) ** 2, rel=1e-6)
    pts = vrc.TransferFunction.from_points(color=[(0, 0, 0, 0), (1, 1, 1, 1)],
                                           opacity=[(0, 0), (1, 1)], entries=5)
    assert np.allclose(pts.table[:, 0], [0, 0.25, 0.5, 0.75, 1.0])
    white = vrc.TransferFunction.from_points()
    assert np.array_equal(white.table, np.ones((256, 4), np.float32))


def test_shading_defaults_and_fields():
    s = vrc.Shading()
    assert s.light_direction == (0.0, 0.0, 0.0)
    assert (s.ambient, s.diffuse, s.specular, s.shininess) == pytest.approx((0.25, 0.75, 0.35, 24))
    t = vrc.Shading(ambient=0.5, shininess=8)
    assert t.ambient == 0.5 and t.shininess == 8 and t.diffuse == pytest.approx(0.75)
    assert t != s and vrc.Shading() == s
    t.light_direction = (0, 0, 1)
    assert t.light_direction == (0.0, 0.0, 1.0)


def test_colormap_with_stub(monkeypatch):
    """from_colormap samples the colormap and hands control points to the
    library; a stub stands in for matplotlib so the test needs no install."""
    import types

    def gray(xs):
        xs = np.asarray(xs)
        return np.stack([xs, xs, xs, np.ones_like(xs)], axis=-1)
    stub = types.ModuleType("matplotlib")
    stub.colormaps = {"stubgray": gray}
    monkeypatch.setitem(__import__("sys").modules, "matplotlib", stub)
    tf = vrc.TransferFunction.from_colormap("stubgray", opacity=[(0, 0), (1, 0.5)])
    t = tf.table
    assert np.allclose(t[:, 0], np.linspace(0, 1, 256), atol=1e-6)
    assert np.allclose(t[:, 3], np.linspace(0, 0.5, 256), atol=1e-6)
    with pytest.raises(ValueError, match="unknown matplotlib colormap"):
        vrc.TransferFunction.from_colormap("nope")


def test_colormap_without_matplotlib(monkeypatch):
    monkeypatch.setitem(__import__("sys").modules, "matplotlib", None)
    with pytest.raises(ImportError, match="needs matplotlib"):
        vrc.TransferFunction.from_colormap("viridis")


def test_rgba8(volume, camera, tf):
    img = vrc.Cache.build(volume, camera).composite(tf)
    b = vrc.to_rgba8(img, background=(0, 0, 0))
    assert b.shape == img.shape and b.dtype == np.uint8
    assert (b[..., 3] == 255).all()
    expect = np.floor(np.clip(img[..., :3] + (1 - img[..., 3:]) * 0, 0, 1) * 255 + 0.5)
    assert np.abs(b[..., :3].astype(int) - expect).max() <= 1


def test_read_only_and_memmap_arrays(tmp_path, voxels):
    ro = voxels.copy()
    ro.flags.writeable = False
    v = vrc.Volume(ro)
    path = tmp_path / "v.raw"
    voxels.tofile(path)
    mm = np.memmap(path, np.uint8, mode="r", shape=voxels.shape)
    m = vrc.Volume(mm)
    cam = vrc.Camera.orbit(v, 10, 10, 1.0, 24)
    tf = tf_ramp()
    a = vrc.Cache.build(v, cam).composite(tf)
    assert np.array_equal(a, vrc.Cache.build(m, cam).composite(tf))
    assert np.array_equal(a, vrc.Cache.build(vrc.Volume(voxels), cam).composite(tf))
    del m, mm


def test_read_ray(volume, camera):
    if not vrc.has_function("vrc_cache_read_ray"):
        pytest.skip("libvrc has no vrc_cache_read_ray")
    cache = vrc.Cache.build(volume, camera)
    assert cache.record_bytes == 2
    total = 0
    for y in range(cache.height):
        for x in range(cache.width):
            r = cache.read_ray(x, y)
            total += len(r)
            assert r.index.dtype == np.uint32 and r.density.dtype == np.uint8
            assert r.record.shape == (len(r), 2)
            assert (np.diff(r.index.astype(np.int64)) > 0).all()
            assert (r.density > 0).all()  # air (q == 0) is not stored
    assert total == cache.stats.samples
    assert len(cache.read_ray(0, 0)) == 0  # the corner ray misses the volume
    none = vrc.Cache.build(volume, camera, storage="none")
    assert none.record_bytes == 0
    mid = none.read_ray(cache.width // 2, cache.height // 2)
    assert len(mid) > 0 and mid.record.shape == (len(mid), 0)
    assert np.array_equal(mid.density, cache.read_ray(cache.width // 2, cache.height // 2).density)
    with pytest.raises(vrc.InvalidArgument):
        cache.read_ray(cache.width, 0)
    with pytest.raises(vrc.InvalidArgument):
        cache.read_ray(-1, 0)


def test_reflection_cube_relight(volume, camera):
    """A reflection-cube cache takes a new light at composite time, and
    equals the direct raycaster given the same light."""
    tf = tf_ramp()
    cache = build_or_fail(volume, camera, storage="reflection_cube")
    assert cache.stats.storage == "reflection_cube" and cache.stats.cube_resolution > 0
    side = vrc.Shading(light_direction=(1.0, 0.0, 0.3), specular=0.9)
    lit = cache.composite(tf, shading=side)
    assert not np.array_equal(lit, cache.composite(tf))
    assert np.array_equal(lit, vrc.render_direct(volume, camera, tf, storage="reflection_cube",
                                                 composite_shading=side))
