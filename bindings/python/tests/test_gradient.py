"""vrc/gradient.h from Python: gradient magnitudes in the cache, gradient
opacity (also written into a Slicer .vp and read back), 2D TFs; each image
equals vrc.render_direct's bit for bit."""

import numpy as np
import pytest

import vrc
from vrc import tf_io
from conftest import blob

pytestmark = pytest.mark.skipif(not vrc.has_function("vrc_tf2d_free"), reason="libvrc without vrc/gradient.h")


@pytest.fixture
def scene():
    vol = vrc.Volume(blob(32), spacing=(1.0, 1.2, 0.9))
    cam = vrc.Camera.orbit(vol, azimuth=30, elevation=20, width=40, height=36)
    return vol, cam


def _tf():
    return vrc.TransferFunction.from_points(color=[(0, 1, 0.6, 0.4), (1, 1, 1, 1)],
                                            opacity=[(0.1, 0), (0.3, 0.2), (1, 0.6)])


@pytest.mark.parametrize("storage", ["preshade", "reflection_cube", "none"])
@pytest.mark.parametrize("encoding", ["plain", "packed"])
def test_gradient_opacity_contract(scene, storage, encoding):
    vol, cam = scene
    tf = _tf().with_gradient_opacity([(0.0, 0.0), (0.0625, 1.0)])
    assert tf.gradient_opacity == [(0.0, 0.0), (0.0625, 1.0)]  # floats: exact in binary
    cache = vrc.Cache.build(vol, cam, storage=storage, encoding=encoding, gradient_magnitude=True)
    img = cache.composite(tf)
    ref = vrc.render_direct(vol, cam, tf, storage=storage, encoding=encoding, gradient_magnitude=True)
    assert np.array_equal(img, ref)
    assert img[..., 3].sum() > 1
    assert not np.array_equal(img, cache.composite(_tf()))  # the gradient function acts


def test_tf2d_contract_and_table(scene):
    vol, cam = scene
    tf2 = vrc.TF2D.from_widgets([{"type": "triangle", "density": (0.4, 0.3), "magnitude": (0.005, 0.1),
                                  "color": (1, 0.8, 0.5), "opacity": 0.6}], magnitude_max=0.1)
    assert tf2.table.shape == (256, 64, 4)
    assert tf2.axes[0] == "relative" and tf2.axes[3] == (256, 64)
    cache = vrc.Cache.build(vol, cam, gradient_magnitude=True, encoding="packed")
    img = cache.composite(tf2)
    assert img[..., 3].sum() > 1
    assert np.array_equal(img, vrc.render_direct(vol, cam, tf2, encoding="packed", gradient_magnitude=True))
    same = vrc.TF2D.parse('{"vrc_tf2d": 1, "magnitude_max": 0.1, "widgets": [{"type": "triangle", '
                          '"density": [0.4, 0.3], "magnitude": [0.005, 0.1], "color": [1, 0.8, 0.5], '
                          '"opacity": 0.6}]}')
    assert np.array_equal(same.table, tf2.table)
    with pytest.raises(vrc.FormatError):
        vrc.TF2D.parse('{"vrc_tf2d": 1, "widgets": []}')
    for not_text in (5, 1 << 40, None, [1]):  # an int is not bytes(n) NUL bytes (1 << 40: a TiB)
        with pytest.raises(TypeError, match="2D TF text must be str or bytes"):
            vrc.TF2D.parse(not_text)


def test_magnitudes_read_back_and_saved(scene, tmp_path):
    vol, cam = scene
    cache = vrc.Cache.build(vol, cam, gradient_magnitude=True)
    assert cache.gradient_max > 0
    assert cache.stats.flags & 0x10
    codes = cache.read_gradient(20, 18)
    assert codes.dtype == np.uint8 and len(codes) == len(cache.read_ray(20, 18)) > 0
    path = tmp_path / "g.vrcc"
    cache.save(path)
    back = vrc.Cache.load(path)
    assert back.gradient_max == cache.gradient_max
    assert np.array_equal(back.read_gradient(20, 18), codes)
    assert vrc.Cache.build(vol, cam).gradient_max is None
    with pytest.raises(vrc.Mismatch):
        vrc.Cache.build(vol, cam).composite(_tf().with_gradient_opacity([(0, 0), (1, 1)]))


def test_slicer_vp_round_trip(scene, tmp_path):
    """A .vp written with a gradient function reads back with it and
    renders differently from the flat one."""
    vol, cam = scene
    pts = [(0.0, 0.0, (1, 1, 1)), (60.0, 0.0, (1, 1, 1)), (120.0, 0.3, (1, 0.8, 0.6)), (255.0, 0.6, (1, 1, 1))]
    p_gop, p_flat = tmp_path / "g.vp", tmp_path / "f.vp"
    p_gop.write_text(tf_io.to_slicer_vp(pts, gradient_opacity=[(0, 0), (15, 1)]))
    p_flat.write_text(tf_io.to_slicer_vp(pts))
    tg, tflat = vrc.TransferFunction.load(p_gop), vrc.TransferFunction.load(p_flat)
    assert tg.gradient_opacity == [(0.0, 0.0), (15.0, 1.0)]
    assert tflat.gradient_opacity == []  # a flat 1 is no gradient opacity
    cache = vrc.Cache.build(vol, cam, gradient_magnitude=True)
    a, b = cache.composite(tg), cache.composite(tflat)
    assert a[..., 3].sum() < b[..., 3].sum()  # homogeneous parts fade


@pytest.mark.skipif(not vrc.has_function("vrc_volume_set_gradient_max"), reason="libvrc without bricks' gmax")
def test_bricks_quantize_with_the_whole_gmax():
    arr = blob(32)  # (z, y, x)
    whole = vrc.Volume(arr, spacing=(1.0, 1.0, 1.0))
    cam = vrc.Camera.orbit(whole, azimuth=30, elevation=20, width=40, height=36)
    nz, ny, nx = arr.shape
    bricks = []
    for lo, hi in ((0, 15), (15, nx - 1)):  # two halves in x, each with a one-voxel border
        off, end = max(lo - 1, 0), min(hi + 1, nx - 1)
        b = vrc.Volume(np.ascontiguousarray(arr[:, :, off:end + 1]), spacing=(1.0, 1.0, 1.0))
        b.set_region((nx, ny, nz), (off, 0, 0), (lo, 0, 0), (hi, ny - 1, nz - 1))
        bricks.append(b)
    assert max(b.gradient_max for b in bricks) == whole.gradient_max
    with pytest.raises(vrc.VrcError, match="vrc_volume_set_gradient_max"):
        vrc.Cache.build(bricks[0], cam, gradient_magnitude=True)
    with pytest.raises(vrc.VrcError):
        bricks[0].set_gradient_max(-1.0)
    for b in bricks:
        b.set_gradient_max(whole.gradient_max)
        assert b.gradient_max == whole.gradient_max
        assert vrc.Cache.build(b, cam, gradient_magnitude=True).gradient_max == whole.gradient_max
