"""vrc.tf_io: the vrc JSON, ParaView and Slicer .vp the editor saves read
back through vrc's own readers as the TF the editor showed, in voxel
values."""

import numpy as np
import pytest

import vrc
from vrc import tf_io
from vrc.view import Session

POINTS = [(40.0, 0.0, (0.1, 0.2, 0.3)), (90.0, 0.45, (1.0, 0.5, 0.0)), (91.0, 0.1, (0.2, 1.0, 0.4)),
          (200.0, 0.8, (1.0, 1.0, 1.0))]


def curve(points, xs):
    px = np.array([p[0] for p in points])
    cols = [np.array([p[2][k] for p in points]) for k in range(3)] + [np.array([p[1] for p in points])]
    return np.stack([np.interp(xs, px, c) for c in cols], axis=1)


def sample(tf, xs):
    """The TF's straight RGBA at voxel values xs, as a composite places it."""
    kind, (lo, hi) = tf.domain
    assert kind == "voxel"
    t = np.clip((xs - lo) / (hi - lo), 0, 1)
    table = tf.table
    return table[np.floor(t * (len(table) - 1) + 0.5).astype(int)]


@pytest.mark.parametrize("fmt", ["vrc", "paraview", "slicer"])
def test_written_tf_reads_back_in_voxel_values(tmp_path, fmt):
    text, suffix, mime = tf_io.write(POINTS, fmt, name="test")
    path = tmp_path / ("saved" + suffix)
    path.write_text(text)
    tf = vrc.TransferFunction.load(str(path), entries=4096)
    assert tf.range == pytest.approx((40.0, 200.0))
    xs = np.linspace(0, 255, 511)
    # 4096 entries over 160 values: within one entry's step of the curve
    np.testing.assert_allclose(sample(tf, xs), curve(POINTS, xs), atol=0.02)
    assert mime in ("application/json", "text/plain")


def test_session_state_round_trip_and_errors():
    s = Session(vrc.Volume.phantom("shepp_logan", 32), size=32)
    state = {"range": list(s.window), "points": [[x, a, "#%02x%02x%02x" % tuple(int(round(c * 255)) for c in rgb)]
                                                 for x, a, rgb in POINTS]}
    tf = s.tf_from_state(state)
    back = s.state_from_tf(tf)
    xs = np.linspace(0, 255, 256)
    # the 1-value step at 90..91 is where nearest-entry lookups differ most
    np.testing.assert_allclose(sample(s.tf_from_state(back), xs), sample(tf, xs), atol=0.03)
    assert len(back["points"]) < 40
    msg = s.save_tf(state, "slicer")
    assert msg["name"].endswith(".vp") and msg["text"].startswith("1\n")
    with pytest.raises(ValueError):
        tf_io.write(POINTS, "voreen")
    with pytest.raises(ValueError):
        tf_io.write([(0.0, 1.5, (0, 0, 0))], "vrc")
    with pytest.raises(ValueError):
        s.tf_from_state({"range": [0, 1], "points": [[0, 0.5, "red"]]})


@pytest.mark.parametrize("fmt", sorted(tf_io.FORMATS))
def test_points_that_no_reader_takes_are_refused(fmt):
    """A NaN or infinite x (or gradient magnitude) would be written as a
    file vrc's readers refuse: the writer says so instead."""
    for bad in (float("nan"), float("inf"), -float("inf")):
        with pytest.raises(ValueError, match="finite"):
            tf_io.write([(bad, 0.5, (1, 1, 1))] + POINTS, fmt)
    with pytest.raises(ValueError, match="magnitude"):
        tf_io.write(POINTS, "slicer", gradient_opacity=[(0.0, 0.0), (float("nan"), 1.0)])
