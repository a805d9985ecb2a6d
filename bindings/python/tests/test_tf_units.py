"""TFs in the units of the data: domains, the peers' formats read as their
tools read them, presets by name, and the HU phantom (an int16 NRRD)
rendered through one bone TF written in five formats."""

import json

import numpy as np
import pytest

import vrc
from conftest import skip_unless

# x multiples of 16 over -1024..3072, so Voreen's keys (x + 1024) / 4096 are
# exact in binary; colours and opacities k/255, as Voreen stores them.
POINTS = [(-1024, 0, 0, 0, 0), (176, 0.6, 0.2, 0.2, 0), (496, 1, 0.8, 0.6, 0.8), (3072, 1, 1, 1, 0.8)]


def _load(path, **kw):
    try:
        return vrc.TransferFunction.load(path, **kw)
    except vrc.Unsupported as e:
        pytest.skip("libvrc built without this TF reader: %s" % e.message)


def test_domain_and_with_range():
    skip_unless("vrc_tf_with_domain")
    tf = vrc.TransferFunction.preset("bone")
    assert tf.domain == ("relative", (0.0, 1.0)) and tf.range is None
    placed = tf.with_range(-1024, 3071)
    assert placed.domain == ("voxel", (-1024.0, 3071.0)) and placed.range == (-1024.0, 3071.0)
    assert np.array_equal(placed.table, tf.table)
    assert tf.domain[0] == "relative"  # immutable: a new TF
    assert tf.with_range((0, 10)).range == (0.0, 10.0)
    assert placed.with_range(None).domain[0] == "relative"
    assert "voxel -1024..3071" in repr(placed)
    with pytest.raises(vrc.InvalidArgument):
        tf.with_range(5, 5)


def _write_formats(tmp_path):
    op = " ".join("%g %g" % (p[0], p[4]) for p in POINTS)
    co = " ".join("%g %g %g %g" % p[:4] for p in POINTS)
    files = {}
    files["vp"] = tmp_path / "bone.vp"
    files["vp"].write_text("1\n1\n0.9\n0.1\n0.2\n10\n8 %s\n4 0 1 255 1\n16 %s\n" % (op, co))
    files["xml"] = tmp_path / "presets.xml"
    files["xml"].write_text(
        '<?xml version="1.0" encoding="utf-8"?>\n<MRML>\n'
        '  <VolumeProperty name="Air" scalarOpacity="4 -1024 0.5 -900 0" colorTransfer="4 -1024 1 1 1"/>\n'
        '  <VolumeProperty name="Bone" shade="1" scalarOpacity="8 %s" gradientOpacity="4 0 1 255 1"'
        ' colorTransfer="16 %s"/>\n</MRML>\n' % (op, co))
    files["vpjson"] = tmp_path / "bone.vp.json"
    files["vpjson"].write_text(json.dumps({
        "@schema": "volume-property-schema-v1.0.0.json#",
        "volumeProperties": [{"components": [{
            "rgbTransferFunction": {"points": [{"x": p[0], "color": list(p[1:4]), "midpoint": 0.5,
                                                "sharpness": 0} for p in POINTS]},
            "scalarOpacity": {"points": [{"x": p[0], "y": p[4], "midpoint": 0.5, "sharpness": 0}
                                         for p in POINTS]}}]}]}))
    files["pv"] = tmp_path / "paraview.json"
    files["pv"].write_text(json.dumps([
        {"Name": "Grey", "RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1]},
        {"Name": "Bone", "AbsoluteRange": True, "RGBPoints": [c for p in POINTS for c in p[:4]],
         "Points": [c for p in POINTS for c in (p[0], p[4], 0.5, 0)]}]))
    keys = "".join('<key type="TransFuncMappingKey"><intensity value="%r" /><split value="false" />'
                   '<colorL r="%d" g="%d" b="%d" a="%d" /></key>\n'
                   % (((p[0] + 1024) / 4096.0,) + tuple(int(c * 255 + 0.5) for c in p[1:])) for p in POINTS)
    files["tfi"] = tmp_path / "bone.tfi"
    files["tfi"].write_text('<?xml version="1.0" ?>\n<VoreenData version="1">\n<TransFuncIntensity>\n'
                            '<Keys>\n%s</Keys>\n<domain x="-1024" y="3072" />\n</TransFuncIntensity>\n'
                            '</VoreenData>\n' % keys)
    return files


def _hu_nrrd(path, n=40):
    z, y, x = np.mgrid[0:n, 0:n, 0:n]
    c = (n - 1) / 2.0
    r = np.sqrt((x - c) ** 2 + (y - c) ** 2 + (z - c) ** 2)
    box = lambda a: (np.minimum(np.minimum(x, y), z) >= a) & (np.maximum(np.maximum(x, y), z) < n - a)
    v = np.full((n, n, n), -1000, np.int16)
    v[box(n // 12)] = -100  # fat
    v[box(n // 7)] = 40     # soft tissue
    v[(r >= n * 0.15) & (r < n * 0.23)] = 700  # a bone shell
    hdr = "NRRD0004\ntype: int16\ndimension: 3\nsizes: %d %d %d\nspacings: 1 1 1\nendian: little\n" \
          "encoding: raw\n\n" % (n, n, n)
    path.write_bytes(hdr.encode() + v.astype("<i2").tobytes())


def test_formats_name_and_domain(tmp_path):
    skip_unless("vrc_tf_domain")
    f = _write_formats(tmp_path)
    for key, name in (("vp", None), ("xml", "Bone"), ("vpjson", None), ("pv", "Bone"), ("tfi", None)):
        tf = _load(f[key], name=name)
        assert tf.domain == ("voxel", (-1024.0, 3072.0)), key
    # the first preset without a name; a name not there lists the names there are
    assert _load(f["xml"]).range == (-1024.0, -900.0)
    with pytest.raises(vrc.InvalidArgument, match='"Air", "Bone"'):
        _load(f["xml"], name="Skin")
    with pytest.raises(ValueError):
        _load(f["xml"], name="Bone", preset="Air")
    assert _load(f["xml"], preset="Bone").range == (-1024.0, 3072.0)
    # ParaView without AbsoluteRange: rescaled to the window, as ParaView rescales to the data range
    assert _load(f["pv"], name="Grey").domain[0] == "relative"


def test_hu_phantom_five_formats(tmp_path):
    skip_unless("vrc_tf_domain")
    skip_unless("vrc_volume_load")
    f = _write_formats(tmp_path)
    nrrd = tmp_path / "hu.nrrd"
    _hu_nrrd(nrrd)
    vol = vrc.Volume.load(nrrd)
    cam = vrc.Camera.orbit(vol, 0, 0, 1.6, width=40, projection="orthographic")
    tfs = [_load(f["vp"]), _load(f["xml"], name="Bone"), _load(f["vpjson"]), _load(f["pv"], name="Bone"),
           _load(f["tfi"])]
    images = [vrc.render_direct(vol, cam, tf) for tf in tfs]
    for k, img in enumerate(images[1:], 1):
        assert np.array_equal(img, images[0]), "format %d renders another image" % k
    alpha = images[0][..., 3]
    mid = alpha.shape[0] // 2
    assert alpha[mid, mid] > 0.95           # through the bone shell
    assert alpha[mid, 8] < 0.01             # fat and soft tissue only: clear
    assert alpha[1, 1] == 0.0               # air
    # the cache places a voxel TF as the direct render does
    assert np.array_equal(vrc.Cache.build(vol, cam).composite(tfs[0]), images[0])
    # the same table relative to the window puts soft tissue high in the TF: opaque
    rel = tfs[0].with_range(None)
    assert vrc.render_direct(vol, cam, rel)[..., 3][mid, 8] > 0.5
