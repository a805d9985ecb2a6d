"""Image.encode_png / vrc.encode_png: PNG bytes in memory that decode to
to_rgba8's pixels, at every preset; bad arguments are refused."""

import io

import numpy as np
import pytest

import vrc
from conftest import blob

PIL = pytest.importorskip("PIL.Image")


@pytest.fixture(scope="module")
def image():
    vol = vrc.Volume(blob(32))
    cam = vrc.Camera.orbit(vol, azimuth=20, elevation=10, width=40, height=30)
    tf = vrc.TransferFunction.from_points(color=[(0, 1, .5, .2), (1, .2, .6, 1)],
                                          opacity=[(0.1, 0), (1, 0.6)])
    img = vrc.Image(40, 30)
    vrc.Cache.build(vol, cam).composite(tf, out=img)
    assert 0 < img.array[..., 3].max()
    return img


@pytest.mark.parametrize("preset", ["default", "fast", "small"])
@pytest.mark.parametrize("background", [None, (0.2, 0.4, 0.6)])
def test_encoded_png_decodes_to_rgba8(image, preset, background):
    data = image.encode_png(background, preset=preset)
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    got = np.asarray(PIL.open(io.BytesIO(data)).convert("RGBA"))
    np.testing.assert_array_equal(got, image.to_rgba8(background))


def test_module_function_takes_arrays_and_levels(image):
    a = vrc.encode_png(image.array.copy(), preset="fast", zlib_level=9)
    np.testing.assert_array_equal(np.asarray(PIL.open(io.BytesIO(a))), image.to_rgba8())
    assert len(vrc.encode_png(image, preset="small")) <= len(image.encode_png(preset="fast"))


def test_bad_arguments(image):
    with pytest.raises(ValueError):
        image.encode_png(preset="tiny")
    with pytest.raises(ValueError):
        image.encode_png(zlib_level=10)
