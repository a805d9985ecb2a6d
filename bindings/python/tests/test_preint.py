"""Pre-integrated classification and jittered sampling through the binding:
composite == render_direct with pre_integrated and jitter at every depth,
storage and encoding; the seed is kept and read back; the refusals."""

import numpy as np
import pytest

import vrc
from conftest import blob, tf_ramp


@pytest.fixture(scope="module")
def vol16():
    """A uint8 blob, classified at 8, 12 or 16 bits alike."""
    return vrc.Volume(blob(26, np.uint8))


@pytest.fixture(scope="module")
def cam16(vol16):
    return vrc.Camera.orbit(vol16, 50, 15, 1.0, 34, 28)


@pytest.mark.parametrize("bits", [8, 12, 16])
@pytest.mark.parametrize("storage", ["preshade", "reflection_cube", "none"])
@pytest.mark.parametrize("encoding", ["plain", "packed"])
def test_contract(vol16, cam16, bits, storage, encoding):
    tf = tf_ramp()
    opts = dict(density_bits=bits, storage=storage, encoding=encoding, jitter=5)
    cache = vrc.Cache.build(vol16, cam16, **opts)
    assert cache.jitter_seed == 5
    a = cache.composite(tf, pre_integrated=True)
    assert a[..., 3].max() > 0.1
    assert np.array_equal(a, vrc.render_direct(vol16, cam16, tf, pre_integrated=True, **opts))
    assert not np.array_equal(a, cache.composite(tf))


def test_jitter_seed_and_fraction(vol16, cam16):
    assert vrc.Cache.build(vol16, cam16).jitter_seed is None
    assert vrc.Cache.build(vol16, cam16, jitter=True).jitter_seed == 1
    u = [vrc.jitter_fraction(3, x, y) for x in range(16) for y in range(16)]
    assert all(0.0 <= f < 1.0 for f in u) and 0.35 < np.mean(u) < 0.65
    assert vrc.jitter_fraction(3, 4, 5) == vrc.jitter_fraction(3, 4, 5) != vrc.jitter_fraction(4, 4, 5)
    with pytest.raises(ValueError):
        vrc.Cache.build(vol16, cam16, jitter=-1)


def test_refusals(vol16, cam16):
    cache = vrc.Cache.build(vol16, cam16)
    with pytest.raises(vrc.Unsupported, match="PRE_INTEGRATED"):
        cache.composite(tf_ramp(), pre_integrated=True, tf2=tf_ramp(), mix="intermix_sum")
