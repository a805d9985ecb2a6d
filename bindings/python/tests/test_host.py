"""vrc/host.h through the Python binding: cameras from matrices, depth in
and out, picking, the model matrix and compositing into a caller's array."""
import numpy as np
import pytest

import vrc


def look_at(eye, target, up):
    """glm::lookAt in math layout (m[row][col])."""
    eye, target, up = (np.asarray(v, dtype=np.float64) for v in (eye, target, up))
    f = target - eye
    f /= np.linalg.norm(f)
    s = np.cross(f, up)
    s /= np.linalg.norm(s)
    u = np.cross(s, f)
    m = np.eye(4)
    m[0, :3], m[1, :3], m[2, :3] = s, u, -f
    m[:3, 3] = -m[:3, :3] @ eye
    return m


def perspective(fovy_deg, aspect, n, f):
    """glm::perspective (OpenGL's [-1, 1] depth) in math layout."""
    t = np.tan(np.radians(fovy_deg) / 2)
    m = np.zeros((4, 4))
    m[0, 0], m[1, 1] = 1 / (aspect * t), 1 / t
    m[2, 2], m[2, 3], m[3, 2] = -(f + n) / (f - n), -2 * f * n / (f - n), -1
    return m


@pytest.fixture(scope="module")
def scene():
    vol = vrc.Volume.phantom("marschner_lobb", 40, np.uint8)
    tf = vrc.TransferFunction.from_points(opacity=[(0, 0), (0.3, 0), (1, 0.6)])
    eye, up = (30.0, -55.0, 25.0), (0.0, 0.0, 1.0)
    la = vrc.Camera.look_at(eye, (0, 0, 0), up, width=40, height=32, fovy=35)
    mc = vrc.Camera.from_matrices(look_at(eye, (0, 0, 0), up), perspective(35, 40 / 32, 0.5, 400), 40, 32)
    return vol, tf, la, mc


def test_matrix_camera_equals_look_at(scene):
    vol, tf, la, mc = scene
    a = vrc.Cache.build(vol, la).composite(tf)
    b = vrc.Cache.build(vol, mc).composite(tf)
    assert np.array_equal(a, b)


def test_depth_in_and_out(scene):
    vol, tf, _, mc = scene
    full = vrc.Cache.build(vol, mc)
    dist = np.empty((32, 40), np.float32)
    img = full.composite(tf, depth_out=dist, depth_convention="distance", depth_threshold=0.3)
    hit = np.isfinite(dist)
    assert hit.any() and (~hit).any()
    # rays stopped just in front of where they reached 0.3: nothing stored behind
    cut = np.where(hit, dist - 2.0, np.inf).astype(np.float32)
    limited = vrc.Cache.build(vol, mc, depth=cut, depth_convention="distance")
    assert limited.stats.samples < full.stats.samples
    direct = vrc.render_direct(vol, mc, tf, depth=cut, depth_convention="distance")
    assert np.array_equal(limited.composite(tf), direct)
    assert not np.array_equal(limited.composite(tf), img)
    # depth buffer values are in [0, 1], the far plane (1) where nothing is hit
    buf = np.empty((32, 40), np.float32)
    full.composite(tf, depth_out=buf, depth_threshold=0.3)
    assert np.all(buf[~hit] == 1.0) and np.all((buf[hit] > 0) & (buf[hit] < 1))


def test_pick(scene):
    vol, tf, _, mc = scene
    cache = vrc.Cache.build(vol, mc)
    dist = np.empty((32, 40), np.float32)
    cache.composite(tf, depth_out=dist, depth_convention="distance", depth_threshold=0.3)
    p = cache.pick(tf, 20, 16, threshold=0.3)
    assert p is not None and len(p["world"]) == 3 and p["density"] > 0
    # the picked sample is the one the interpolated depth lies just before
    dt = cache.stats.step * min(vol.spacing)
    assert -1e-5 <= p["distance"] - dist[16, 20] <= dt + 1e-5
    ys, xs = np.nonzero(~np.isfinite(dist))
    assert cache.pick(tf, int(xs[0]), int(ys[0]), threshold=0.3) is None


def test_composite_to_buffer(scene):
    vol, tf, _, mc = scene
    cache = vrc.Cache.build(vol, mc)
    ref = cache.composite(tf)
    f = np.zeros((32, 40, 4), np.float32)
    cache.composite_to(f, tf, flip_y=True)
    assert np.array_equal(f[::-1], ref)
    wide = np.zeros((32, 60, 4), np.uint8)  # a view with a longer row stride
    cache.composite_to(wide[:, 10:50], tf, straight_alpha=True)
    a = ref[..., 3:4]
    want = np.clip(np.where(a > 0, ref / np.where(a > 0, a, 1), 0), 0, 1)
    want[..., 3] = ref[..., 3]
    assert np.abs(wide[:, 10:50].astype(int) - np.round(want * 255)).max() <= 1
    assert not wide[:, :10].any() and not wide[:, 50:].any()


def test_model_matrix():
    vol = vrc.Volume.phantom("shepp_logan", 16, np.uint8)
    m = np.eye(4)
    m[:3, 3] = (10, -2, 3)
    vol.set_model_matrix(m)
    assert np.allclose(vol.center, (10, -2, 3))
    vol.set_model_matrix(None)
    assert np.allclose(vol.center, (0, 0, 0))
    with pytest.raises(vrc.InvalidArgument):
        vol.set_model_matrix(np.zeros((4, 4)))
