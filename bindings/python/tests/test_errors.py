"""Bad input: refused with TypeError/ValueError before C, or with the
vrc exception of the status the library returns; never a crash."""

import numpy as np
import pytest

import vrc
from vrc import errors
from conftest import blob, tf_ramp


def test_exception_hierarchy():
    assert issubclass(vrc.InvalidArgument, ValueError)
    assert issubclass(vrc.InvalidArgument, vrc.VrcError)
    assert issubclass(vrc.VrcIOError, OSError)
    assert issubclass(vrc.OutOfMemory, MemoryError)
    assert issubclass(vrc.FormatError, ValueError)
    assert issubclass(vrc.Unsupported, NotImplementedError)
    assert issubclass(vrc.Mismatch, ValueError)
    assert issubclass(vrc.LimitExceeded, ValueError)
    for cls in (vrc.Cancelled, vrc.VersionError, vrc.BufferTooSmall, vrc.InternalError):
        assert issubclass(cls, vrc.VrcError)


def test_check_maps_codes():
    assert vrc.check(0) == 0
    codes = {-1: vrc.InvalidArgument, -2: vrc.OutOfMemory, -3: vrc.LimitExceeded,
             -4: vrc.VrcIOError, -5: vrc.FormatError, -6: vrc.Unsupported,
             -7: vrc.VersionError, -8: vrc.Cancelled, -9: vrc.BufferTooSmall,
             -10: vrc.Mismatch, -11: vrc.InternalError}
    for rc, cls in codes.items():
        with pytest.raises(cls) as info:
            vrc.check(rc)
        assert info.value.status == rc
        assert info.value.name.startswith("VRC_E")
    with pytest.raises(vrc.VrcError) as info:
        vrc.check(-999)
    assert type(info.value) is vrc.VrcError and info.value.status == -999


def test_message_comes_from_library(volume):
    with pytest.raises(vrc.InvalidArgument) as info:
        vrc.Camera.orbit(volume, zoom=0.0)
    e = info.value
    assert e.status == -1 and e.message  # the library's detailed text
    assert e.message in str(e) and "VRC_EINVAL" in str(e)
    # The thread's message is replaced by the next failure.
    with pytest.raises(vrc.InvalidArgument) as info2:
        vrc.TransferFunction(np.full((4, 4), 2.0, np.float32))
    assert info2.value.message != e.message


@pytest.mark.parametrize("dtype", [np.int64, np.uint64, bool, np.complex64, np.dtype("U1")])
def test_volume_bad_dtype(dtype):
    # the message names the dtype it cannot take and what it takes
    with pytest.raises(TypeError, match=r"%s.*not taken.*int16" % np.dtype(dtype).name):
        vrc.Volume(np.zeros((4, 4, 4), dtype))


@pytest.mark.parametrize("dtype", [np.int8, np.int16, np.int32, np.uint32, np.float16, np.float64])
def test_volume_converted_dtypes(dtype):
    # converted once to float32, values unchanged (CT data is int16)
    a = (np.arange(64).reshape(4, 4, 4) * 3 - 90).astype(dtype) if np.dtype(dtype).kind != "u" \
        else (np.arange(64).reshape(4, 4, 4) * 3).astype(dtype)
    v = vrc.Volume(a)
    assert v.converted and v.dtype == np.float32
    assert np.array_equal(v.array, a.astype(np.float32))
    assert v.window == (float(a.min()), float(a.max()))
    if dtype == np.int16:
        assert not a.flags.writeable or a[0, 0, 0] == -90  # the caller's array is untouched


def test_volume_converted_refuses_bad_floats():
    a = np.zeros((4, 4, 4), np.float64)
    a[1, 2, 3] = np.inf
    with pytest.raises(ValueError, match=r"\(1, 2, 3\).*not finite"):
        vrc.Volume(a)
    a[1, 2, 3] = 1e300
    with pytest.raises(ValueError, match="float32 range"):
        vrc.Volume(a)


def test_volume_non_native_byte_order():
    # another byte order is converted to native once
    a = (np.arange(64, dtype=np.uint16).reshape(4, 4, 4) * 1000).astype(np.dtype(np.uint16).newbyteorder())
    v = vrc.Volume(a)
    assert v.converted and v.dtype == np.uint16
    assert np.array_equal(v.array, a.astype(np.uint16))


@pytest.mark.parametrize("shape", [(4, 4), (4, 4, 4, 1), (1, 4, 4), (4, 4, 1), (4,), ()])
def test_volume_bad_shape(shape):
    with pytest.raises(ValueError):
        vrc.Volume(np.zeros(shape, np.uint8))


def test_volume_not_array_or_not_contiguous():
    with pytest.raises(TypeError):
        vrc.Volume([[[1, 2], [3, 4]], [[5, 6], [7, 8]]])
    with pytest.raises(TypeError):
        vrc.Volume(None)
    a = blob(8)
    with pytest.raises(ValueError, match="C-contiguous"):
        vrc.Volume(a[:, :, ::2])
    with pytest.raises(ValueError, match="C-contiguous"):
        vrc.Volume(np.asfortranarray(a))


def test_volume_bad_values():
    a = blob(8, np.float32)
    a[1, 2, 3] = np.nan
    with pytest.raises(vrc.InvalidArgument):
        vrc.Volume(a)
    with pytest.raises(vrc.InvalidArgument):
        vrc.Volume(blob(8), spacing=(1, -1, 1))
    with pytest.raises(vrc.InvalidArgument):
        vrc.Volume(blob(8), window=(5, 5))
    with pytest.raises(ValueError):
        vrc.Volume(blob(8), spacing=(1, 1))
    with pytest.raises(TypeError):
        vrc.Volume(blob(8), spacing="111")


def test_none_and_wrong_objects(volume, camera, tf):
    cache = vrc.Cache.build(volume, camera)
    with pytest.raises(TypeError, match="vrc.Volume"):
        vrc.Cache.build(None, camera)
    with pytest.raises(TypeError, match="vrc.Camera"):
        vrc.Cache.build(volume, None)
    with pytest.raises(TypeError, match="vrc.Camera"):
        vrc.Cache.build(volume, volume)
    with pytest.raises(TypeError, match="vrc.TransferFunction"):
        cache.composite(None)
    with pytest.raises(TypeError, match="vrc.TransferFunction"):
        cache.composite(tf.table)
    with pytest.raises(TypeError, match="vrc.TransferFunction"):
        vrc.render_direct(volume, camera, "ramp")
    with pytest.raises(TypeError):
        vrc.Camera.orbit(None)
    with pytest.raises(TypeError):
        cache.composite(tf, shading="bright")
    with pytest.raises(TypeError):
        cache.composite(tf, tf2=3)
    with pytest.raises(TypeError):
        vrc.Camera()
    with pytest.raises(TypeError):
        vrc.Cache()


def test_bad_build_options(volume, camera):
    with pytest.raises(ValueError, match="storage"):
        vrc.Cache.build(volume, camera, storage="bogus")
    with pytest.raises(ValueError, match="encoding"):
        vrc.Cache.build(volume, camera, encoding="zip")
    with pytest.raises(TypeError):
        vrc.Cache.build(volume, camera, threads=1.5)
    with pytest.raises(TypeError):
        vrc.Cache.build(volume, camera, step="1")
    with pytest.raises(vrc.InvalidArgument):
        vrc.Cache.build(volume, camera, step=-1.0)
    with pytest.raises(vrc.InvalidArgument):
        vrc.Cache.build(volume, camera, step=1e-3)  # below 1/64
    with pytest.raises(vrc.InvalidArgument):
        vrc.Cache.build(volume, camera, air_threshold=1.5)
    with pytest.raises(vrc.InvalidArgument):
        vrc.Cache.build(volume, camera, storage=77)
    with pytest.raises(vrc.LimitExceeded):
        vrc.Cache.build(volume, camera, max_bytes=100)
    with pytest.raises(vrc.VrcError):
        vrc.Cache.build(volume, camera, density_bits=3)


def test_bad_composite_options(volume, camera, tf):
    cache = vrc.Cache.build(volume, camera)
    with pytest.raises(vrc.InvalidArgument):
        cache.composite(tf, termination=float("nan"))  # above 1: no termination
    with pytest.raises(vrc.InvalidArgument):
        cache.composite(tf, termination=-0.1)
    with pytest.raises(ValueError):
        cache.composite(tf, rect=(0, 0, 4))
    with pytest.raises(TypeError):
        cache.composite(tf, rect=(0, 0, 4, 2.5))
    with pytest.raises(vrc.InvalidArgument):
        cache.composite(tf, rect=(40, 30, 20, 20))  # outside the 48x40 image
    with pytest.raises(vrc.InvalidArgument):
        cache.composite(tf, rect=(-1, 0, 4, 4))
    with pytest.raises(ValueError, match="mix"):
        cache.composite(tf, mix="blend")
    with pytest.raises(vrc.InvalidArgument):
        cache.composite(tf, mix="post")  # needs tf2
    with pytest.raises(ValueError):
        cache.composite(tf, background=(0, 0, 0))


def test_mismatched_sizes(volume, camera, tf):
    cache = vrc.Cache.build(volume, camera)
    small = vrc.Image(camera.width - 1, camera.height)
    with pytest.raises(vrc.Mismatch):
        cache.composite(tf, out=small)
    with pytest.raises(vrc.Mismatch):
        vrc.render_direct(volume, camera, tf, out=small)
    with pytest.raises(TypeError):
        cache.composite(tf, out=np.zeros(cache.shape, np.float32))


def test_bad_cameras(volume):
    with pytest.raises(vrc.InvalidArgument):
        vrc.Camera.orbit(volume, zoom=-1)
    with pytest.raises(vrc.InvalidArgument):
        vrc.Camera.orbit(volume, width=-4)
    with pytest.raises(vrc.LimitExceeded):
        vrc.Camera.orbit(volume, width=20000, height=2)
    with pytest.raises(vrc.InvalidArgument):
        vrc.Camera.orbit(volume, fovy=180)
    with pytest.raises(vrc.InvalidArgument):
        vrc.Camera.orbit(volume, azimuth=float("nan"))
    with pytest.raises(vrc.InvalidArgument):
        vrc.Camera.look_at((1, 2, 3), target=(1, 2, 3))
    with pytest.raises(vrc.InvalidArgument):
        vrc.Camera.look_at((0, 0, 5), target=(0, 0, 0), up=(0, 0, 1))
    with pytest.raises(ValueError, match="projection"):
        vrc.Camera.orbit(volume, projection="fisheye")
    with pytest.raises(ValueError):
        vrc.Camera.look_at((0, 0))
    with pytest.raises(ValueError):
        vrc.Camera.orbit(volume, width=2**40)


def test_bad_tfs():
    with pytest.raises(ValueError):
        vrc.TransferFunction(np.zeros((8, 3), np.float32))
    with pytest.raises(ValueError):
        vrc.TransferFunction(np.zeros(8, np.float32))
    with pytest.raises(TypeError):
        vrc.TransferFunction(np.array([["a", "b", "c", "d"]] * 2))
    with pytest.raises(vrc.InvalidArgument):
        vrc.TransferFunction(np.zeros((1, 4), np.float32))  # fewer than 2 entries
    with pytest.raises(vrc.InvalidArgument):
        vrc.TransferFunction(np.full((4, 4), -0.5, np.float32))
    with pytest.raises(vrc.InvalidArgument):
        vrc.TransferFunction(np.full((4, 4), np.nan, np.float32))
    with pytest.raises(vrc.InvalidArgument):
        vrc.TransferFunction.from_points(opacity=[(0.6, 0.1), (0.3, 0.5)])  # out of order
    with pytest.raises(vrc.InvalidArgument):
        vrc.TransferFunction.from_points(color=[(0, 2.0, 0, 0)])
    with pytest.raises(ValueError):
        vrc.TransferFunction.from_points(color=[(0, 1, 1)])
    with pytest.raises(vrc.InvalidArgument):
        vrc.TransferFunction.from_points(entries=1)
    with pytest.raises(vrc.InvalidArgument):
        vrc.TransferFunction.from_points(entries=70000)
    tf = tf_ramp()
    with pytest.raises(vrc.InvalidArgument):
        tf.lookup(256)
    with pytest.raises(vrc.InvalidArgument):
        tf.lookup(0, step=0)
    with pytest.raises(ValueError):
        tf.lookup(-1)


def test_bad_images():
    with pytest.raises(vrc.InvalidArgument):
        vrc.Image(0, 4)
    with pytest.raises(vrc.LimitExceeded):
        vrc.Image(16385, 1)
    with pytest.raises(TypeError):
        vrc.write_png(np.zeros((4, 4, 4), np.float64), "/tmp/never.png")
    with pytest.raises(ValueError):
        vrc.write_png(np.zeros((4, 4, 3), np.float32), "/tmp/never.png")
    with pytest.raises(TypeError):
        vrc.to_rgba8([[0, 0, 0, 0]])
    with pytest.raises(ValueError):
        vrc.write_png(np.zeros((2, 2, 4), np.float32), "/tmp/a\0b.png")


def test_closed_objects(voxels, tf):
    v = vrc.Volume(voxels)
    cam = vrc.Camera.orbit(v, width=8)
    with v:
        pass
    assert v.closed and "closed" in repr(v)
    with pytest.raises(ValueError, match="closed"):
        v.dims
    with pytest.raises(ValueError, match="closed"):
        vrc.Cache.build(v, cam)
    tf2 = tf_ramp()
    tf2.close()
    cache = vrc.Cache.build(vrc.Volume(voxels), cam)
    with pytest.raises(ValueError, match="closed"):
        cache.composite(tf2)
    cache.close()
    cache.close()  # twice is fine
    with pytest.raises(ValueError, match="closed"):
        cache.composite(tf)


def test_error_class_table_is_complete():
    for name in ("VRC_EINVAL", "VRC_ENOMEM", "VRC_ELIMIT", "VRC_EIO", "VRC_EFORMAT",
                 "VRC_EUNSUPPORTED", "VRC_EVERSION", "VRC_ECANCELLED", "VRC_EBUFS",
                 "VRC_EMISMATCH", "VRC_EINTERNAL"):
        rc = getattr(errors.lib, name)
        assert errors.error_class(rc) is not vrc.VrcError, name
