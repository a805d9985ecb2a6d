"""The composite state and the progressive composites through the binding:
updates after narrow TF edits equal full composites bit for bit and
recomposite fewer rays; a coarse pass plus its refinement equals a full
composite; a coarse view fills each k x k block from one ray."""

import numpy as np
import pytest

import vrc
from conftest import blob


def table(rng):
    t = np.zeros((256, 4), np.float32)
    t[:, 0] = rng.random(256)
    t[:, 1] = np.linspace(0, 1, 256)
    t[:, 2] = rng.random(256)
    t[60:, 3] = rng.random(196) * 0.8
    t[120:140, 3] = 0.0
    return t


@pytest.fixture(scope="module")
def scene():
    vol = vrc.Volume(blob(28))
    cam = vrc.Camera.orbit(vol, 35, 25, 1.1, 40, 32)
    return vol, cam


@pytest.mark.parametrize("encoding", ["plain", "packed"])
@pytest.mark.parametrize("threads", [1, 2])
def test_state_updates_equal_full_composites(scene, encoding, threads):
    vol, cam = scene
    cache = vrc.Cache.build(vol, cam, encoding=encoding, air_threshold=0.05)
    rng = np.random.default_rng(7)
    t = table(rng)
    state = cache.composite_state(threads=threads)
    img, changed = state.update(vrc.TransferFunction(t))
    assert changed == cache.width * cache.height
    assert np.array_equal(img, cache.composite(vrc.TransferFunction(t), threads=threads))
    fewer = 0
    for _ in range(15):
        a = int(rng.integers(0, 250))
        t[a:a + 6, 3] = rng.random(6) * 0.8
        tf = vrc.TransferFunction(t)
        img, changed = state.update(tf)
        assert img.tobytes() == cache.composite(tf, threads=threads).tobytes()
        fewer += changed < cache.width * cache.height
    assert fewer > 0
    assert state.update(tf)[1] == 0  # the same TF: nothing to do
    state.reset()
    assert state.update(tf)[1] == cache.width * cache.height


@pytest.mark.parametrize("threads", [1, 2])
def test_state_coarse_drag(scene, threads):
    """A drag's coarse passes through a state equal the coarse pass; after
    the first, edits composite fewer rays; the release (update) equals the
    full composite."""
    vol, cam = scene
    cache = vrc.Cache.build(vol, cam, air_threshold=0.05)
    rng = np.random.default_rng(11)
    t = table(rng)
    state = cache.composite_state(threads=threads)
    grid = ((cache.width - 1) // 4 + 1) * ((cache.height - 1) // 4 + 1)
    img, changed = state.update_coarse(vrc.TransferFunction(t), 4)
    assert changed == grid
    fewer = 0
    for _ in range(12):
        t[90:97, 3] = rng.random(7) * 0.8
        tf = vrc.TransferFunction(t)
        img, changed = state.update_coarse(tf, 4)
        assert img.tobytes() == cache.composite_coarse(tf, 4, threads=threads).array.tobytes()
        fewer += changed < grid
    assert fewer > 0
    img, changed = state.update(tf)
    assert changed == cache.width * cache.height
    assert img.tobytes() == cache.composite(tf, threads=threads).tobytes()
    with pytest.raises(vrc.InvalidArgument):
        state.update_coarse(tf, 1)


def test_coarse_and_refine(scene):
    vol, cam = scene
    cache = vrc.Cache.build(vol, cam)
    tf = vrc.TransferFunction(table(np.random.default_rng(3)))
    full = cache.composite(tf)
    img = cache.composite_coarse(tf, 4)
    a = img.array
    assert np.array_equal(a[::4, ::4], full[::4, ::4])
    assert np.array_equal(a[1, 1], a[0, 0])  # filled from the nearest ray
    cache.composite_refine(tf, 4, out=img)
    assert img.array.tobytes() == full.tobytes()
    with pytest.raises(vrc.InvalidArgument):
        cache.composite_coarse(tf, 1)
    # out=None made a new, empty image and "completed" it: its grid pixels transparent
    with pytest.raises(TypeError, match="coarse pass"):
        cache.composite_refine(tf, 4, out=None)


def test_coarse_view(scene):
    vol, cam = scene
    coarse = vrc.Cache.build_coarse(vol, cam, 4)
    assert (coarse.width, coarse.height) == (10, 8)
    tf = vrc.TransferFunction(table(np.random.default_rng(5)))
    img = coarse.composite_coarse_view(tf, 4, 40, 32).array
    small = coarse.composite(tf)
    assert np.array_equal(img, np.repeat(np.repeat(small, 4, axis=0), 4, axis=1))
    with pytest.raises(vrc.Mismatch):
        coarse.composite_coarse_view(tf, 2, 40, 32)


@pytest.mark.parametrize("encoding", ["plain", "packed"])
@pytest.mark.parametrize("threads", [1, 2])
def test_coarse_grid(scene, encoding, threads):
    vol, cam = scene
    cache = vrc.Cache.build(vol, cam, encoding=encoding)
    tf = vrc.TransferFunction(table(np.random.default_rng(11)))
    full = cache.composite(tf, threads=threads)
    for k in (2, 3, 4, 16):
        grid = cache.composite_coarse_grid(tf, k, threads=threads)
        assert grid.dtype == np.float32 and grid.shape == (-(-32 // k), -(-40 // k), 4)
        assert grid.tobytes() == np.ascontiguousarray(full[::k, ::k]).tobytes()
        # a rectangle: its own grid, from its corner
        x, y, w, h = 3, 5, 29, 22
        sub = cache.composite_coarse_grid(tf, k, threads=threads, rect=(x, y, w, h))
        assert sub.shape == (-(-h // k), -(-w // k), 4)
        assert sub.tobytes() == np.ascontiguousarray(full[y:y + h:k, x:x + w:k]).tobytes()
    out = vrc.Image(10, 8)
    assert cache.composite_coarse_grid(tf, 4, out=out) is not None
    assert out.array.tobytes() == np.ascontiguousarray(full[::4, ::4]).tobytes()
    with pytest.raises(vrc.Mismatch):
        cache.composite_coarse_grid(tf, 4, out=vrc.Image(40, 32))
    for bad in (0, 1, 17):
        with pytest.raises(vrc.InvalidArgument):
            cache.composite_coarse_grid(tf, bad)
