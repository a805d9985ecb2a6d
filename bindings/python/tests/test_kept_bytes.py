"""What a volume keeps for faster builds (vrc_volume_kept_bytes): its
gradients' differences after a shaded build, and nothing that changes an
image: a second view from the kept data equals the direct raycaster's."""

import numpy as np

import vrc
from conftest import blob, tf_ramp


def test_kept_after_a_shaded_build_and_images_unchanged():
    v = vrc.Volume(blob(24))
    assert v.kept_bytes == 0
    cam = vrc.Camera.orbit(v, 20, 30, 1.2, 40, 32)
    vrc.Cache.build(v, cam, storage="none")
    blocks = v.kept_bytes
    assert 0 < blocks < 12 * 24 ** 3  # air blocks only: no gradients needed
    vrc.Cache.build(v, cam)
    assert v.kept_bytes >= blocks + 12 * 24 ** 3
    cam2 = vrc.Camera.orbit(v, 70, -10, 1.2, 40, 32)
    img = vrc.Cache.build(v, cam2).composite(tf_ramp())
    assert np.array_equal(img, vrc.render_direct(v, cam2, tf_ramp()))
