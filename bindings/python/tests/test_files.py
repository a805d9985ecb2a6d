"""File round trips through the C API: PNG, volumes, TFs, cache files, EXR."""

import os

import numpy as np
import pytest

import vrc
from conftest import blob, tf_ramp, skip_unless


@pytest.fixture
def rendered(volume, camera, tf):
    return vrc.Cache.build(volume, camera).composite(tf)


# -- PNG ----------------------------------------------------------------------

def _png_supported(tmp_path):
    try:
        vrc.write_png(np.zeros((2, 2, 4), np.float32), str(tmp_path / "probe.png"))
    except vrc.Unsupported as e:
        pytest.skip("libvrc built without libpng: %s" % e.message)


def test_png_round_trip(tmp_path, rendered):
    _png_supported(tmp_path)
    Image = pytest.importorskip("PIL.Image", reason="pillow is needed to read PNGs back")
    path = tmp_path / "out.png"
    vrc.write_png(rendered, str(path))
    with Image.open(path) as im:
        assert im.mode == "RGBA" and im.size == (rendered.shape[1], rendered.shape[0])
        back = np.asarray(im)
    assert np.array_equal(back, vrc.to_rgba8(rendered))
    assert back[..., 3].max() > 0
    # With a background the PNG is opaque and equals to_rgba8 with it.
    p2 = tmp_path / "bg.png"
    img = vrc.Image.from_array(rendered)
    img.write_png(p2, background=(0.2, 0.3, 0.4))  # a pathlib path works too
    with Image.open(p2) as im:
        b2 = np.asarray(im)
    assert (b2[..., 3] == 255).all()
    assert np.array_equal(b2, img.to_rgba8(background=(0.2, 0.3, 0.4)))


def test_png_bad_path(tmp_path, rendered):
    _png_supported(tmp_path)
    missing = tmp_path / "no" / "such" / "dir" / "x.png"
    with pytest.raises(vrc.VrcIOError) as info:
        vrc.write_png(rendered, str(missing))
    assert isinstance(info.value, OSError) and info.value.status == -4
    assert "x.png" in info.value.message
    assert not missing.exists()


# -- volumes ------------------------------------------------------------------

def test_raw_volume_round_trip(tmp_path):
    skip_unless("vrc_volume_load")
    a = blob(20, np.uint16)[:, :, :18].copy()  # (Z=20, Y=20, X=18)
    path = tmp_path / "v.raw"
    a.astype("<u2").tofile(path)
    v = vrc.Volume.load(path, raw_type="u16", raw_dims=(18, 20, 20), raw_endian="little",
                        spacing=(1, 2, 3))
    assert v.dims == (18, 20, 20) and v.dtype == np.uint16
    assert v.spacing == (1.0, 2.0, 3.0)
    assert np.array_equal(v.array, a)
    # numpy dtypes work as raw_type; a header offset is skipped.
    hdr = tmp_path / "h.raw"
    with open(hdr, "wb") as f:
        f.write(b"\x01" * 7)
        f.write(a.astype(">i2").tobytes())
    w = vrc.Volume.load(hdr, raw_type=np.dtype(np.int16), raw_dims=(18, 20, 20),
                        raw_endian="big", raw_header_bytes=7)
    assert w.dtype == np.float32
    assert np.array_equal(w.array, a.astype(np.int16).astype(np.float32))


def test_nrrd_volume_round_trip(tmp_path):
    skip_unless("vrc_volume_load")
    a = blob(16)
    path = tmp_path / "v.nrrd"
    header = ("NRRD0004\ntype: uint8\ndimension: 3\nsizes: 16 16 16\n"
              "spacings: 0.5 0.5 1.5\nencoding: raw\n\n")
    path.write_bytes(header.encode() + a.tobytes())
    v = vrc.Volume.load(str(path))
    assert v.dims == (16, 16, 16) and v.spacing == (0.5, 0.5, 1.5)
    assert np.array_equal(v.array, a)
    # Rendering it equals rendering the same voxels from memory.
    m = vrc.Volume(a, spacing=(0.5, 0.5, 1.5))
    cam = vrc.Camera.orbit(m, 30, 30, 1.0, 24)
    tf = tf_ramp()
    assert np.array_equal(vrc.Cache.build(v, cam).composite(tf),
                          vrc.Cache.build(m, cam).composite(tf))
    if vrc.has_function("vrc_volume_load_memory"):
        mem = vrc.Volume.load_memory(path.read_bytes())
        assert np.array_equal(mem.array, a)


def test_volume_load_errors(tmp_path):
    skip_unless("vrc_volume_load")
    with pytest.raises(vrc.VrcIOError) as info:
        vrc.Volume.load(tmp_path / "missing.nrrd")
    assert "missing.nrrd" in info.value.message
    bad = tmp_path / "bad.nrrd"
    bad.write_bytes(b"NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4 4\nencoding: raw\n\n")
    with pytest.raises(vrc.FormatError):
        vrc.Volume.load(bad)
    short = tmp_path / "short.nrrd"
    short.write_bytes(b"NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4 4 4\nencoding: raw\n\n"
                      + b"\0" * 10)
    with pytest.raises(vrc.FormatError):
        vrc.Volume.load(short)
    raw = tmp_path / "v.raw"
    raw.write_bytes(b"\0" * 64)
    with pytest.raises(vrc.InvalidArgument):
        vrc.Volume.load(raw, format="raw")  # no type and dims
    with pytest.raises(ValueError):
        vrc.Volume.load(raw, raw_type="u7", raw_dims=(4, 4, 4))
    with pytest.raises(ValueError, match="format"):
        vrc.Volume.load(raw, format="dicom")
    with pytest.raises(vrc.FormatError):
        vrc.Volume.load(raw, raw_type="u8", raw_dims=(4, 4, 5))  # size mismatch


def test_phantom():
    skip_unless("vrc_volume_create_phantom")
    v = vrc.Volume.phantom("marschner_lobb", 24, np.float32)
    assert v.dims == (24, 24, 24) and v.dtype == np.float32
    with pytest.raises(ValueError):
        vrc.Volume.phantom("teapot")
    with pytest.raises(TypeError):
        vrc.Volume.phantom("tissue", 8, np.int32)
    with pytest.raises(vrc.InvalidArgument):
        vrc.Volume.phantom("tissue", 1)


# -- transfer functions -------------------------------------------------------

def test_tf_text_parse_and_load(tmp_path):
    skip_unless("vrc_tf_parse")
    text = "0:0,0,0,0; 0.5:1,0.5,0.25,0.5; 1:1,1,1,1"
    tf = vrc.TransferFunction.parse(text, entries=3)
    assert np.allclose(tf.table, [[0, 0, 0, 0], [1, 0.5, 0.25, 0.5], [1, 1, 1, 1]])
    # The same points through from_points give the same table.
    same = vrc.TransferFunction.from_points(
        color=[(0, 0, 0, 0), (0.5, 1, 0.5, 0.25), (1, 1, 1, 1)],
        opacity=[(0, 0), (0.5, 0.5), (1, 1)])
    assert np.allclose(vrc.TransferFunction.parse(text).table, same.table, rtol=0, atol=1e-6)
    path = tmp_path / "tf.txt"
    path.write_text(text)
    skip_unless("vrc_tf_load")
    assert np.array_equal(vrc.TransferFunction.load(path, format="text").table,
                          vrc.TransferFunction.parse(text).table)
    with pytest.raises(vrc.FormatError):
        vrc.TransferFunction.parse("0:1,1,1; nonsense", format="text")
    with pytest.raises(vrc.VrcIOError):
        vrc.TransferFunction.load(tmp_path / "none.txt")
    with pytest.raises(TypeError):
        vrc.TransferFunction.parse(12)


def test_tf_json(tmp_path):
    skip_unless("vrc_tf_load")
    path = tmp_path / "tf.json"
    path.write_text('{"vrc_tf": 1, "range": [0, 255], "color": [[0, 0, 0, 0], [255, 1, 1, 1]],'
                    ' "opacity": [[0, 0], [255, 1]]}')
    try:
        tf = vrc.TransferFunction.load(path, entries=256)
    except vrc.Unsupported as e:
        pytest.skip("libvrc built without cJSON: %s" % e.message)
    assert np.allclose(tf.table[:, 0], np.linspace(0, 1, 256), atol=1e-6)


def test_tf_presets():
    skip_unless("vrc_tf_preset")
    names = vrc.TransferFunction.presets()
    assert "grayscale" in names and "bone" in names
    for n in names:
        tf = vrc.TransferFunction.preset(n)
        assert tf.entries == 256
    with pytest.raises(vrc.InvalidArgument) as info:
        vrc.TransferFunction.preset("no-such-preset")
    assert "grayscale" in info.value.message
    with pytest.raises(TypeError):
        vrc.TransferFunction.preset(None)


# -- cache files --------------------------------------------------------------

def test_cache_save_load_round_trip(tmp_path, volume, camera):
    skip_unless("vrc_cache_save")
    cache = vrc.Cache.build(volume, camera)
    path = tmp_path / "c.vrcc"
    cache.save(path)  # always compiled in: Unsupported fails the test
    assert path.stat().st_size > 0
    tf = tf_ramp()
    ref = cache.composite(tf).copy()
    for kw in ({}, {"mmap": False}, {"verify_checksums": False}):
        loaded = vrc.Cache.load(path, **kw)
        assert loaded.stats.samples == cache.stats.samples
        assert np.array_equal(loaded.composite(tf), ref)
    mem = vrc.Cache.load_memory(path.read_bytes())
    assert np.array_equal(mem.composite(tf), ref)
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0xFF
    with pytest.raises(vrc.FormatError):
        vrc.Cache.load_memory(bytes(data))
    with pytest.raises(vrc.FormatError):
        vrc.Cache.load_memory(bytes(data[:100]))
    with pytest.raises(vrc.FormatError):
        vrc.Cache.load_memory(b"definitely not a cache file")
    with pytest.raises(vrc.VrcIOError):
        vrc.Cache.load(tmp_path / "missing.vrcc")
    with pytest.raises(vrc.LimitExceeded):
        vrc.Cache.load(path, max_bytes=16)


# -- EXR ----------------------------------------------------------------------

def test_exr_writers(tmp_path, volume, camera, rendered):
    skip_unless("vrc_image_write_exr")
    path = tmp_path / "out.exr"
    try:
        vrc.write_exr(rendered, path)
    except vrc.Unsupported as e:
        pytest.skip("libvrc built without OpenEXR: %s" % e.message)
    head = path.read_bytes()[:4]
    assert head == b"\x76\x2f\x31\x01"  # the OpenEXR magic number
    vrc.write_exr(rendered, tmp_path / "f.exr", pixel_type="float", compression="none")
    # Uncompressed float RGBA holds at least the pixels.
    assert os.path.getsize(tmp_path / "f.exr") >= rendered.nbytes
    with pytest.raises(ValueError):
        vrc.write_exr(rendered, tmp_path / "x.exr", compression="jpeg")
    cache = vrc.Cache.build(volume, camera)
    deep = tmp_path / "deep.exr"
    cache.export_deep_exr(tf_ramp(), deep)
    assert deep.read_bytes()[:4] == b"\x76\x2f\x31\x01"


def test_count_samples(volume, camera):
    skip_unless("vrc_composite_count_samples")
    cache = vrc.Cache.build(volume, camera)
    opaque = vrc.TransferFunction.from_points(color=[(0, 1, 1, 1)])
    faint = vrc.TransferFunction.from_points(opacity=[(0, 0.001)])
    n_opaque, n_faint = cache.count_samples(opaque), cache.count_samples(faint)
    assert 0 < n_opaque < n_faint <= cache.stats.samples
    b_opaque, b_faint = cache.count_bytes(opaque), cache.count_bytes(faint)
    assert 16 * cache.stats.rays + n_faint <= b_faint and b_opaque < b_faint
    per_sample, per_ray = cache.stream_bytes
    assert per_sample > 0 and per_ray >= 0
