"""Density depths through the binding: 8, 12 and 16 bits keep the contract
(composite == render_direct) for every storage x encoding x lazy shading,
read_ray gives the levels at the cache's depth, and stats carry the depth
and the window."""

import numpy as np
import pytest

import vrc
from conftest import blob, tf_ramp

STORAGES = ["preshade", "reflection_cube", "none"]


@pytest.fixture(scope="module")
def vol16():
    return vrc.Volume(blob(28, np.uint16), window=(0.0, 65535.0))


@pytest.fixture(scope="module")
def cam16(vol16):
    return vrc.Camera.orbit(vol16, 35, 25, 1.1, 36, 30)


@pytest.mark.parametrize("bits", [8, 12, 16])
@pytest.mark.parametrize("storage", STORAGES)
@pytest.mark.parametrize("encoding", ["plain", "packed"])
@pytest.mark.parametrize("lazy", [False, True])
def test_contract_at_every_depth(vol16, cam16, bits, storage, encoding, lazy):
    tf = tf_ramp()
    opts = dict(density_bits=bits, storage=storage, encoding=encoding, lazy_shading=lazy)
    cache = vrc.Cache.build(vol16, cam16, **opts)
    assert cache.stats.density_bits == bits
    a = cache.composite(tf)
    assert a[..., 3].max() > 0.1  # something shows: the comparison can fail
    assert np.array_equal(a, vrc.render_direct(vol16, cam16, tf, **opts))


def test_read_ray_levels_and_window(vol16, cam16):
    caches = {b: vrc.Cache.build(vol16, cam16, density_bits=b) for b in (8, 12, 16)}
    x, y = cam16.width // 2, cam16.height // 2
    rays = {b: c.read_ray(x, y) for b, c in caches.items()}
    assert rays[8].density.dtype == np.uint8
    assert rays[12].density.dtype == np.uint16 and rays[16].density.dtype == np.uint16
    assert len(rays[16]) > 0
    assert rays[12].density.max() <= 4095
    # the same densities at three depths: levels agree within half a level of 8 bits
    for b in (12, 16):
        same = np.array_equal(rays[b].index, rays[8].index)
        if same:
            d8 = rays[8].density / 255.0
            db = rays[b].density / float((1 << b) - 1)
            assert np.abs(d8 - db).max() <= 0.5 / 255 + 1e-9
    assert rays[16].density.max() > 255  # really wider than a byte
    for c in caches.values():
        assert c.stats.window == (0.0, 65535.0)


def test_default_depth_follows_voxel_type():
    cam = None
    for arr, window, bits in [(blob(20, np.uint8), None, 8),
                              ((blob(20, np.uint8).astype(np.uint16) * 16), (0.0, 4080.0), 12),
                              (blob(20, np.uint16), None, 16),
                              (blob(20, np.float32), None, 16)]:
        v = vrc.Volume(arr, window=window) if window else vrc.Volume(arr)
        cam = vrc.Camera.orbit(v, 30, 20, 1.0, 16)
        assert vrc.Cache.build(v, cam).stats.density_bits == bits


def test_bad_depth(vol16, cam16):
    with pytest.raises(vrc.VrcError):
        vrc.Cache.build(vol16, cam16, density_bits=10)
