"""Orientation, named views, percentiles and converted dtypes from Python."""

import warnings
import zlib

import numpy as np
import pytest

import vrc


def marked_head_ras(n=36):
    """(Z, Y, X) voxels of a head with a red-banded nose at +A, sampled on
    the grid index x -> -R, y -> +S, z -> +A (a flip and a permutation)."""
    h = (n - 1) / 2
    z, y, x = np.meshgrid(np.arange(n), np.arange(n), np.arange(n), indexing="ij")
    r, s, a = h - x, y - h, z - h
    v = np.zeros((n, n, n), np.int16)
    v[r * r + a * a + s * s < 144] = 70
    v[r * r + (a - 13) ** 2 + s * s < 16] = 130
    directions = np.array([[-1.0, 0, 0], [0, 0, 1.0], [0, 1.0, 0]]).T  # columns: index x, y, z
    return v, directions, (h, -h, -h)


def test_geometry_round_trip():
    vol = vrc.Volume(np.zeros((4, 3, 2), np.uint8), spacing=(0.5, 1, 2))
    g = vol.geometry
    assert g.space == "unknown" and g.origin == (-0.25, -1.0, -3.0)
    np.testing.assert_array_equal(g.directions, np.diag([0.5, 1.0, 2.0]))
    d = np.array([[0, -1.0, 0], [2.0, 0, 0], [0, 0, 0.5]])
    vol.set_geometry(d, (10, 20, 30), "RAS")
    g = vol.geometry
    assert g.space == "RAS" and g.origin == pytest.approx((10, 20, 30))
    np.testing.assert_array_equal(g.directions, d)
    assert vol.spacing == (2.0, 1.0, 0.5)
    with pytest.raises(vrc.InvalidArgument, match="singular"):
        vol.set_geometry(np.ones((3, 3)))
    with pytest.raises(ValueError):
        vol.set_geometry(d, space="XYZ")


def test_named_views_show_the_face():
    v, d, origin = marked_head_ras()
    vol = vrc.Volume(v, window=(0, 255), geometry=vrc.Geometry("RAS", d, origin))
    assert vol.converted  # int16, converted once to float32
    assert vol.center == pytest.approx((0, 0, 0), abs=1e-12)
    tf = vrc.TransferFunction.from_points(
        color=[(0.0, 0.5, 0.5, 0.5), (0.35, 0.5, 0.5, 0.5), (0.44, 1, 0, 0), (1.0, 1, 0, 0)],
        opacity=[(0.2, 0), (0.24, 0.35), (0.31, 0.35), (0.35, 0), (0.46, 0), (0.48, 0.35), (0.54, 0.35),
                 (0.56, 0)])
    centre = {}
    for view in ("anterior", "posterior"):
        cam = vrc.Camera.view(vol, view, width=32, height=32, projection="orthographic")
        img = vrc.render_direct(vol, cam, tf, storage="none")
        centre[view] = img[16, 16]
    r, g, b, a = centre["anterior"]
    assert a > 0.5 and r > 2 * max(g, b), centre  # the nose, in front
    r, g, b, a = centre["posterior"]
    assert a > 0.5 and r < 1.5 * max(g, b), centre  # the back of the head
    with pytest.raises(ValueError, match="anterior"):
        vrc.Camera.view(vol, "front")
    # azimuth 0, elevation 0 is the anterior view
    o = vrc.Camera.orbit(vol, 0, 0)
    v0 = vrc.Camera.view(vol, "anterior")
    np.testing.assert_allclose(o.eye, v0.eye, atol=1e-9)


def test_percentiles_and_auto_window():
    rng = np.random.default_rng(3)
    a = rng.normal(40, 300, size=(20, 18, 16)).astype(np.int16)
    a[0, 0, 0] = 3000  # an outlier
    vol = vrc.Volume(a)
    s = np.sort(a.astype(np.float64).ravel())
    want = [s[max(1, int(np.ceil(f * s.size))) - 1] for f in (0.01, 0.5, 0.99)]
    assert vol.percentiles() == pytest.approx(want)
    auto = vrc.Volume(a, window="auto")
    assert auto.window == pytest.approx((want[0], want[2]))
    assert vrc.Volume(a).window == (float(a.min()), 3000.0)
    with pytest.raises(vrc.InvalidArgument):
        vol.percentiles([1.5])


def test_load_warning_and_auto_window_on_files(tmp_path):
    a = (np.arange(5 * 4 * 3) * 10 - 100).astype("<i2").reshape(3, 4, 5)
    z = zlib.compress(a.tobytes())
    head = ("ObjectType = Image\nNDims = 3\nDimSize = 5 4 3\nElementType = MET_SHORT\n"
            "CompressedData = True\nCompressedDataSize = 3\nElementDataFile = LOCAL\n").encode()
    path = tmp_path / "stale.mha"
    path.write_bytes(head + z)
    with pytest.warns(vrc.VolumeFileWarning, match="CompressedDataSize"):
        vol = vrc.Volume.load(path)
    assert "CompressedDataSize" in vol.load_warning
    np.testing.assert_array_equal(vol.array, a.astype(np.float32))
    assert vol.geometry.space == "LPS"
    good = tmp_path / "good.mha"
    good.write_bytes(head.replace(b"= 3\nElementDataFile", b"= %d\nElementDataFile" % len(z)) + z)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        vol = vrc.Volume.load(good, window="auto")
    assert vol.load_warning == ""
    s = np.sort(a.ravel().astype(float))
    assert vol.window == pytest.approx((s[0], s[int(np.ceil(0.99 * s.size)) - 1]))
