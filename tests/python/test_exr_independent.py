"""vrc's EXR writers against an independent reader: PyPI's OpenEXR package.

The C helper tests/tools/exr_export writes a fixed scene's composite as flat
half and float EXR files, the cache's deep EXR export and the raw float
composite. Here OpenEXR (its own C++ library under Python) reads them back:
the flat images must equal the composite (half within its precision, float
exactly); the deep image, flattened front to back, must equal the composite
too, with sorted, non-overlapping samples whose ZBack - Z is the sample
distance.

The helper is found through $VRC_EXR_EXPORT, or $VRC_BUILD_DIR/tests/exr_export.
"""
import subprocess

import numpy as np
import pytest
from vrc_build_tools import build_tool

OpenEXR = pytest.importorskip("OpenEXR")


def _export_tool():
    return build_tool("exr_export", "VRC_EXR_EXPORT")


@pytest.fixture(scope="module", params=["preshade", "none"])
def scene(request, tmp_path_factory):
    out = tmp_path_factory.mktemp("exr_" + request.param)
    run = subprocess.run([_export_tool(), str(out), request.param], capture_output=True, text=True)
    if run.returncode == 77:
        pytest.skip("this build of vrc has no OpenEXR: " + run.stderr.strip())
    assert run.returncode == 0, run.stderr
    w, h, dt = open(out / "meta.txt").read().split()
    w, h, dt = int(w), int(h), float(dt)
    ref = np.fromfile(out / "composite.f32", dtype="<f4").reshape(h, w, 4)
    assert ref[..., 3].max() > 0.5, "the test scene must show something"
    return out, ref, dt


def _channels(path):
    with OpenEXR.File(str(path), separate_channels=True) as f:
        part = f.parts[0]
        return part.type(), dict(part.header), {k: v.pixels for k, v in part.channels.items()}


def test_flat_half(scene):
    out, ref, _ = scene
    kind, header, ch = _channels(out / "flat_half.exr")
    assert kind == OpenEXR.scanlineimage
    assert header["compression"] == OpenEXR.ZIP_COMPRESSION
    assert sorted(ch) == ["A", "B", "G", "R"]
    for i, name in enumerate("RGBA"):
        assert ch[name].dtype == np.float16
        np.testing.assert_allclose(ch[name].astype(np.float32), ref[..., i], rtol=1.0 / 2048, atol=6e-8)


def test_flat_float(scene):
    out, ref, _ = scene
    _, header, ch = _channels(out / "flat_float.exr")
    assert header["compression"] == OpenEXR.PIZ_COMPRESSION
    for i, name in enumerate("RGBA"):
        assert ch[name].dtype == np.float32
        np.testing.assert_array_equal(ch[name], ref[..., i])


def test_deep(scene):
    out, ref, dt = scene
    kind, header, ch = _channels(out / "deep.exr")
    assert kind == OpenEXR.deepscanline
    assert sorted(ch) == ["A", "B", "G", "R", "Z", "ZBack"]
    h, w = ref.shape[:2]
    flat = np.zeros((h, w, 4), dtype=np.float32)
    total = 0
    for y in range(h):
        for x in range(w):
            a = ch["A"][y, x]
            if a is None or len(a) == 0:
                continue
            z, zb = ch["Z"][y, x].astype(np.float64), ch["ZBack"][y, x].astype(np.float64)
            assert np.all(a > 0)
            np.testing.assert_allclose(zb - z, dt, rtol=1e-5, atol=1e-4 * (1 + z.max()))
            assert np.all(z[1:] >= zb[:-1] - 1e-4 * (1 + z.max())), "samples overlap or are out of order"
            acc = np.zeros(4, dtype=np.float32)
            for i in range(len(a)):
                wgt = np.float32(1) - acc[3]
                acc += wgt * np.array([ch[c][y, x][i] for c in "RGBA"], dtype=np.float32)
            flat[y, x] = acc
            total += len(a)
    assert total > 100
    np.testing.assert_allclose(flat, ref, rtol=1.0 / 2048, atol=1e-6)
