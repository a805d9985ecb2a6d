"""vrc's volume and transfer-function readers against independent writers.

Volumes are written with pynrrd and SimpleITK (ITK's MetaIO and NrrdIO) in
several voxel types, byte orders and encodings, then read back through the
C helper tests/tools/volume_dump (vrc_volume_load), whose voxels must equal
what numpy wrote, converted as vrc documents: u8, u16 and f32 kept, every
other type as float32 values; window 0..255 for u8, else the data's min..max.

The helper is found through $VRC_VOLUME_DUMP, or $VRC_BUILD_DIR/tests/volume_dump.
"""
import json
import os
import subprocess

import numpy as np
import pytest
from vrc_build_tools import build_tool

nrrd = pytest.importorskip("nrrd")
sitk = pytest.importorskip("SimpleITK")


def _dump_tool():
    return build_tool("volume_dump", "VRC_VOLUME_DUMP")


DUMP = None


@pytest.fixture(scope="module", autouse=True)
def dump_tool():
    global DUMP
    DUMP = _dump_tool()


TYPES = ["uint8", "int8", "uint16", "int16", "uint32", "int32", "float32", "float64"]
SHAPE = (5, 4, 7)  # numpy (z, y, x): vrc dims 7 x 4 x 5


def sample(dtype):
    """Values spanning the type, negative ones included, distinct per voxel."""
    n = int(np.prod(SHAPE))
    i = np.arange(n, dtype=np.float64)
    info = np.iinfo(dtype) if np.dtype(dtype).kind in "iu" else None
    if info is not None:
        lo, hi = float(info.min), float(info.max)
        v = lo + (i * 7919 % n) / (n - 1) * (hi - lo)
        v = np.clip(np.round(v), lo, hi)
    else:
        v = (i * 7919 % n) * 0.37 - 40.25
    return v.astype(dtype).reshape(SHAPE)


def run_dump(path, *extra, ok=True):
    out = path + ".vrc-voxels"
    r = subprocess.run([DUMP, *extra, "--out", out, path], capture_output=True, text=True)
    if not ok:
        assert r.returncode == 2, r.stdout + r.stderr
        return r.stderr
    assert r.returncode == 0, r.stderr
    info = {}
    for line in r.stdout.splitlines():
        key, *vals = line.split()
        info[key] = vals
    dims = [int(v) for v in info["dims"]]
    vtype = info["type"][0]
    dtype = {"u8": np.uint8, "u16": np.uint16, "f32": np.float32}[vtype]
    vox = np.fromfile(out, dtype=dtype).reshape(dims[2], dims[1], dims[0])
    os.remove(out)
    return {
        "dims": dims,
        "type": vtype,
        "spacing": [float(v) for v in info["spacing"]],
        "window": [float(v) for v in info["window"]],
        "voxels": vox,
        "space": info["space"][0],
        # column a: the world step of index axis a
        "directions": np.array([float(v) for v in info["directions"]]).reshape(3, 3).T,
        "origin": [float(v) for v in info["origin"]],
        "warnings": [" ".join(v) for k, v in ((line.split()[0], line.split()[1:]) for line in r.stdout.splitlines())
                     if k == "warning"],
    }


def check(got, data, spacing):
    z, y, x = data.shape
    assert got["dims"] == [x, y, z]
    want_type = {"uint8": "u8", "uint16": "u16"}.get(data.dtype.name, "f32")
    assert got["type"] == want_type
    if want_type == "f32":
        want = data.astype(np.float32)
    else:
        want = data
    np.testing.assert_array_equal(got["voxels"], want)
    np.testing.assert_allclose(got["spacing"], spacing, rtol=1e-12)
    if want_type == "u8":
        assert got["window"] == [0.0, 255.0]
    else:
        assert got["window"] == [float(want.min()), float(want.max())]


@pytest.mark.parametrize("dtype", TYPES)
@pytest.mark.parametrize("endian", ["<", ">"])
@pytest.mark.parametrize("encoding", ["raw", "gzip"])
@pytest.mark.parametrize("detached", [False, True])
def test_pynrrd(tmp_path, dtype, endian, encoding, detached):
    data = sample(dtype)
    stored = data.astype(data.dtype.newbyteorder(endian))
    path = str(tmp_path / ("vol.nhdr" if detached else "vol.nrrd"))
    header = {"encoding": encoding, "spacings": [0.5, 1.25, 2.0]}
    nrrd.write(path, stored, header, index_order="C", detached_header=detached)
    check(run_dump(path), data, [0.5, 1.25, 2.0])


@pytest.mark.parametrize("dtype", ["int16", "float32"])
@pytest.mark.parametrize("space", ["left-posterior-superior", "right-anterior-superior"])
def test_pynrrd_space_directions(tmp_path, dtype, space):
    data = sample(dtype)
    path = str(tmp_path / "dirs.nrrd")
    dirs = np.array([[0.0, 0.8, 0.0], [-0.6, 0.0, 0.0], [0.0, 0.3, 3.0]])  # a flip, a permutation, a shear
    header = {
        "space": space,
        "space directions": dirs,
        "space origin": np.array([10.0, -5.0, 2.0]),
        "kinds": ["domain", "domain", "domain"],
    }
    nrrd.write(path, data, header, index_order="C")
    got = run_dump(path)
    check(got, data, np.linalg.norm(dirs, axis=1))
    # as pynrrd reads it back: row a of 'space directions' is index axis a
    back = nrrd.read_header(path)
    assert got["space"] == ("LPS" if space.startswith("left") else "RAS")
    np.testing.assert_allclose(got["directions"], np.asarray(back["space directions"]).T, rtol=0, atol=1e-15)
    np.testing.assert_allclose(got["origin"], back["space origin"], rtol=0, atol=1e-15)


@pytest.mark.parametrize("dtype", TYPES)
@pytest.mark.parametrize("endian", ["<", ">"])
@pytest.mark.parametrize("encoding", ["bzip2", "ascii"])
def test_pynrrd_bzip2_and_ascii(tmp_path, dtype, endian, encoding):
    """bzip2 and ASCII NRRDs as pynrrd writes them, read as pynrrd reads them."""
    data = sample(dtype)
    stored = data.astype(data.dtype.newbyteorder(endian))
    path = str(tmp_path / ("vol-%s.nrrd" % encoding))
    nrrd.write(path, stored, {"encoding": encoding, "spacings": [0.5, 1.25, 2.0]}, index_order="C")
    back, _ = nrrd.read(path, index_order="C")
    np.testing.assert_array_equal(back, data)
    if encoding == "bzip2":
        r = subprocess.run([DUMP, path], capture_output=True, text=True)
        if r.returncode != 0 and "libbz2, which this build lacks" in r.stderr:
            pytest.skip("this libvrc was built without libbz2 (it says so: %s)" % r.stderr.strip())
    check(run_dump(path), back, [0.5, 1.25, 2.0])


def test_simpleitk_direction_and_origin(tmp_path):
    """ITK's direction matrix (column a = index axis a), origin and spacing,
    through MetaImage and ITK's NRRD writer; ITK's world is LPS."""
    data = sample("int16")
    c, s = np.cos(0.3), np.sin(0.3)
    direction = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, -1.0]])  # a turn and a flip
    for suffix in (".mha", ".nrrd"):
        img = sitk.GetImageFromArray(data)
        img.SetSpacing((0.75, 1.5, 2.25))
        img.SetOrigin((1.0, -2.0, 3.5))
        img.SetDirection(direction.reshape(9).tolist())
        path = str(tmp_path / ("dir" + suffix))
        sitk.WriteImage(img, path)
        got = run_dump(path)
        check(got, data, [0.75, 1.5, 2.25])
        assert got["space"] == "LPS"
        back = sitk.ReadImage(path)
        want = np.array(back.GetDirection()).reshape(3, 3) * np.array(back.GetSpacing())
        np.testing.assert_allclose(got["directions"], want, rtol=0, atol=1e-12)
        np.testing.assert_allclose(got["origin"], back.GetOrigin(), rtol=0, atol=1e-12)
        # the world position of a voxel agrees with ITK's
        idx = (3, 1, 4)
        world = np.array(got["origin"]) + got["directions"] @ np.array(idx, dtype=float)
        np.testing.assert_allclose(world, back.TransformIndexToPhysicalPoint(idx), atol=1e-9)


@pytest.mark.parametrize("direction", [(1, 0, 0, 0, 1, 0, 0, 0, 1), (-1, 0, 0, 0, 1, 0, 0, 0, -1),
                                       (0, 1, 0, 0, 0, -1, 1, 0, 0)])
def test_simpleitk_anatomical_orientation_alone(tmp_path, direction):
    """SimpleITK writes AnatomicalOrientation beside TransformMatrix; with
    the matrix taken out, the code alone gives the same axes."""
    img = sitk.GetImageFromArray(sample("uint8"))
    img.SetSpacing((0.5, 1.0, 2.0))
    img.SetDirection(direction)
    path = str(tmp_path / "ao.mha")
    sitk.WriteImage(img, path)
    blob = open(path, "rb").read()
    head, data = blob.split(b"ElementDataFile = LOCAL\n", 1)
    lines = [line for line in head.decode().splitlines() if not line.startswith("TransformMatrix")]
    assert any(line.startswith("AnatomicalOrientation") for line in lines)
    with open(path, "wb") as f:
        f.write(("\n".join(lines) + "\nElementDataFile = LOCAL\n").encode() + data)
    got = run_dump(path)
    want = np.array(direction, dtype=float).reshape(3, 3) * np.array([0.5, 1.0, 2.0])
    np.testing.assert_allclose(got["directions"], want, atol=1e-12)
    assert got["warnings"] == []


def test_simpleitk_stale_compressed_size(tmp_path):
    """A compressed .mhd/.zraw whose CompressedDataSize is wrong: read to the
    end of the zlib stream, with a warning, voxels as SimpleITK wrote them."""
    data = sample("int16")
    img = sitk.GetImageFromArray(data)
    path = str(tmp_path / "stale.mhd")
    sitk.WriteImage(img, path, True)
    header = open(path).read()
    assert "CompressedDataSize" in header
    lines = [("CompressedDataSize = 17" if line.startswith("CompressedDataSize") else line)
             for line in header.splitlines()]
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")
    got = run_dump(path)
    check(got, data, [1.0, 1.0, 1.0])
    assert any("CompressedDataSize" in w for w in got["warnings"]), got["warnings"]
    assert "stale.zraw" in open(path).read()
    fresh = str(tmp_path / "fresh.mhd")
    sitk.WriteImage(img, fresh, True)
    assert run_dump(fresh)["warnings"] == []  # a right size: nothing to say


def test_printf_data_files(tmp_path):
    """93 slice files named by 'data file: quarter.%d 1 93 1'."""
    rng = np.random.default_rng(5)
    data = rng.integers(0, 4096, size=(93, 6, 8)).astype("<u2")
    for z in range(93):
        data[z].tofile(str(tmp_path / ("quarter.%d" % (z + 1))))
    path = str(tmp_path / "quarter.nhdr")
    with open(path, "w") as f:
        f.write("NRRD0004\ntype: ushort\ndimension: 3\nsizes: 8 6 93\nendian: little\nencoding: raw\n"
                "spacings: 1 1 2\ndata file: quarter.%d 1 93 1\n")
    check(run_dump(path), data, [1.0, 1.0, 2.0])


@pytest.mark.parametrize("dtype", TYPES)
@pytest.mark.parametrize("suffix", [".mha", ".mhd", ".nrrd"])
@pytest.mark.parametrize("compress", [False, True])
def test_simpleitk(tmp_path, dtype, suffix, compress):
    data = sample(dtype)
    img = sitk.GetImageFromArray(data)
    img.SetSpacing((0.75, 1.5, 2.25))
    img.SetOrigin((1.0, 2.0, 3.0))
    path = str(tmp_path / ("vol" + suffix))
    sitk.WriteImage(img, path, compress)
    check(run_dump(path), data, [0.75, 1.5, 2.25])


def test_raw_options(tmp_path):
    data = sample("int16")
    path = str(tmp_path / "vol.raw")
    with open(path, "wb") as f:
        f.write(b"HDR!")
        f.write(data.astype(">i2").tobytes())
    z, y, x = data.shape
    got = run_dump(path, "--raw", "i16", str(x), str(y), str(z), "--big", "--offset", "4",
                   "--spacing", "1", "2", "3")
    check(got, data, [1, 2, 3])
    got = run_dump(path, "--raw", "i16", str(x), str(y), str(z), "--big", "--offset", "4",
                   "--window", "-100", "100")
    assert got["window"] == [-100.0, 100.0]
    err = run_dump(path, "--raw", "i16", str(x), str(y), str(z), ok=False)
    assert "VRC_EFORMAT" in err and "vol.raw" in err


def test_truncated_and_corrupt(tmp_path):
    data = sample("uint16")
    path = str(tmp_path / "vol.nrrd")
    nrrd.write(path, data, {"encoding": "gzip"}, index_order="C")
    blob = open(path, "rb").read()
    cut = str(tmp_path / "cut.nrrd")
    with open(cut, "wb") as f:
        f.write(blob[:-10])
    err = run_dump(cut, ok=False)
    assert "VRC_EFORMAT" in err and "cut.nrrd" in err

    img = sitk.GetImageFromArray(sample("float32"))
    mha = str(tmp_path / "vol.mha")
    sitk.WriteImage(img, mha, False)
    blob = open(mha, "rb").read()
    with open(mha, "wb") as f:
        f.write(blob[:-1])
    err = run_dump(mha, ok=False)
    assert "VRC_EFORMAT" in err and "truncated" in err


# ---- transfer functions: tables against numpy.interp ---------------------


def run_tf(path, *extra):
    r = subprocess.run([DUMP, "--tf", *extra, path], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    n = int(lines[0].split()[1])
    table = np.array([[float(v) for v in line.split()] for line in lines[1:]])
    assert table.shape == (n, 4)
    return table


def test_tf_paraview(tmp_path):
    rgb = [-1000.0, 0.1, 0.2, 0.9, 200.0, 0.9, 0.5, 0.1, 3000.0, 1.0, 1.0, 1.0]
    pts = [-1000.0, 0.0, 0.5, 0.0, 100.0, 0.05, 0.5, 0.0, 3000.0, 0.9, 0.5, 0.0]
    presets = [{"Name": "first", "RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1]},
               {"Name": "CT", "ColorSpace": "RGB", "RGBPoints": rgb, "Points": pts}]
    path = str(tmp_path / "presets.json")
    with open(path, "w") as f:
        json.dump(presets, f)
    table = run_tf(path, "--preset", "CT", "--entries", "64")
    x = -1000 + np.arange(64) / 63 * 4000
    r = np.array(rgb).reshape(-1, 4)
    p = np.array(pts).reshape(-1, 4)
    want = np.stack([np.interp(x, r[:, 0], r[:, 1]), np.interp(x, r[:, 0], r[:, 2]),
                     np.interp(x, r[:, 0], r[:, 3]), np.interp(x, p[:, 0], p[:, 1])], axis=1)
    np.testing.assert_allclose(table, want, atol=1e-6)


def test_tf_vrc_json_and_range(tmp_path):
    doc = {"vrc_tf": 1, "range": [0, 255],
           "color": [[0, 0, 0, 0], [100, 1, 0.5, 0], [255, 1, 1, 1]],
           "opacity": [[0, 0], [60, 0], [120, 0.4], [255, 0.9]]}
    path = str(tmp_path / "tf.json")
    with open(path, "w") as f:
        json.dump(doc, f)
    table = run_tf(path)
    x = np.arange(256) / 255 * 255
    c = np.array(doc["color"], dtype=float)
    a = np.array(doc["opacity"], dtype=float)
    want = np.stack([np.interp(x, c[:, 0], c[:, 1]), np.interp(x, c[:, 0], c[:, 2]),
                     np.interp(x, c[:, 0], c[:, 3]), np.interp(x, a[:, 0], a[:, 1])], axis=1)
    np.testing.assert_allclose(table, want, atol=1e-6)
    # The command line's range replaces the file's: densities 0..1 -> x 0..510.
    table = run_tf(path, "--range", "0", "510")
    x = np.arange(256) / 255 * 510
    want[:, 3] = np.interp(x, a[:, 0], a[:, 1])
    np.testing.assert_allclose(table[:, 3], want[:, 3], atol=1e-6)
