"""tests/bench/vs_vtk.py renders the same scene on VTK and on vrc.

The peer comparison's figures mean something only if both renderers see
the same volume, camera, TF and shading. These tests render a procedural
volume (always at hand) through the script's own VTK set-up (vtk_scene,
set_vtk_tf, vtk_render, vtk_pixels) and through vrc with the script's
camera, and check that the two images agree: unshaded, closer than the
same scene turned by 5 degrees, rolled or zoomed, its ramp moved or its
opacity scaled (mistakes of orientation, spacing, view angle, TF units or
opacity unit distance all show so); shaded, closer than with the ambient
or diffuse term changed (VTK's automatic headlight, whose ambient colour is
black, showed so). VTK must also sample each ray as often as vrc, which
the images cannot show. Then the script runs end to end with small
settings.

Needs `vtk` (PyPI) and OSMesa (Debian libosmesa6); the test command
installs both.
"""
import json
import os
import subprocess
import sys

import numpy as np
import pytest

os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkOSOpenGLRenderWindow")  # offscreen, no display
vtk = pytest.importorskip("vtk")

HERE = os.path.dirname(os.path.abspath(__file__))
BENCH = os.path.join(os.path.dirname(HERE), "bench")
sys.path.insert(0, BENCH)

import vrc  # noqa: E402
import vs_vtk  # noqa: E402

SIZE = 96
SHADING = dict(ambient=vs_vtk.AMBIENT, diffuse=vs_vtk.DIFFUSE, specular=vs_vtk.SPECULAR, shininess=vs_vtk.SHININESS)
UNSHADED = dict(ambient=1.0, diffuse=0.0, specular=0.0)


@pytest.fixture(scope="module")
def scene():
    """The tissue phantom; VTK's images of the ramp's middle frame through
    the script's set-up, unshaded and shaded; and a function giving vrc's
    image of a variation."""
    voxels = np.array(vrc.Volume.phantom("tissue", 64, np.uint8).array)
    spacing = [1.0, 1.0, 1.5]  # anisotropic, as the CT head: the spacing must reach both
    volume = vrc.Volume(voxels, spacing=spacing)

    def camera(azimuth=30.0, elevation=20.0, zoom=1.0, roll=0.0):
        return vrc.Camera.orbit(volume, azimuth=azimuth, elevation=elevation, zoom=zoom, width=SIZE,
                                height=SIZE, roll=roll)

    win, ren, color_tf, opacity_tf = vs_vtk.vtk_scene(vtk, voxels, spacing, camera(), SIZE)
    vs_vtk.set_vtk_tf(color_tf, opacity_tf, 1, 3, 255.0)
    prop = ren.GetVolumes().GetItemAsObject(0).GetProperty()
    vtk_images = {}
    for shaded in (False, True):
        prop.SetShade(shaded)
        vs_vtk.vtk_render(win)
        vtk_images[shaded] = vs_vtk.vtk_pixels(vtk, win).astype(float)
    win.Finalize()

    def vrc_image(frame=1, opacity_scale=1.0, shading=UNSHADED, **cam):
        color, opacity = vs_vtk.ramp_points(frame, 3)
        tf = vrc.TransferFunction.from_points(color, [(x, min(1.0, a * opacity_scale)) for x, a in opacity])
        cache = vrc.Cache.build(volume, camera(**cam), shading=vrc.Shading(**shading), air_threshold=0.15)
        return vrc.to_rgba8(cache.composite(tf, background=(0, 0, 0, 1)))[..., :3].astype(float)

    return vtk_images, vrc_image


def difference(a, b):
    return float(np.abs(a - b).mean())


def test_vtk_sees_something(scene):
    vtk_images, _ = scene
    for image in vtk_images.values():
        assert (image.max(axis=2) > 20).mean() > 0.05, "VTK's image is (nearly) empty"


# Unshaded, where the two renderers' models are the same arithmetic up to
# VTK's fixed point: the geometry, the opacity and the TF's units.
@pytest.mark.parametrize("variation", [
    {"azimuth": 35.0}, {"azimuth": 25.0}, {"elevation": 25.0}, {"roll": 180.0}, {"zoom": 1.1}, {"frame": 0},
    {"frame": 2}, {"opacity_scale": 0.7}, {"opacity_scale": 1.4},
], ids=lambda v: ",".join(f"{k}={x}" for k, x in v.items()))
def test_the_same_scene_agrees_better_than_a_changed_one(scene, variation):
    vtk_images, vrc_image = scene
    same = difference(vtk_images[False], vrc_image())
    changed = difference(vtk_images[False], vrc_image(**variation))
    # measured: 0.56 of 255 the same, 0.72 (opacity x 1.4) to 20.6 changed;
    # VTK's opacity unit distance at 1.5, not 1: 0.66 the same, 0.56 at x 0.7
    assert same < 1.5, f"VTK against vrc: {same:.2f} of 255"
    assert same < 0.9 * changed, f"VTK against vrc: {same:.2f} of 255; against vrc with {variation}: {changed:.2f}"


# Shaded: VTK's normals are quantized (its direction encoder) and its
# gradients its own, so the images differ more (1.1 of 255 here), but the
# ambient and diffuse terms must be the same (2.8 and 3.0 without). Its
# highlights, narrow at shininess 24, land elsewhere: on this phantom the
# images agree as well without vrc's specular term (0.9), so it is not
# checked here.
@pytest.mark.parametrize("variation", [
    {"ambient": 0.0}, {"diffuse": 0.4}, {"ambient": 0.5},
], ids=lambda v: ",".join(f"{k}={x}" for k, x in v.items()))
def test_the_same_shading_agrees_better_than_a_changed_one(scene, variation):
    vtk_images, vrc_image = scene
    same = difference(vtk_images[True], vrc_image(shading=SHADING))
    changed = difference(vtk_images[True], vrc_image(shading=dict(SHADING, **variation)))
    assert same < 2.5, f"VTK against vrc, shaded: {same:.2f} of 255"
    assert same < 0.9 * changed, f"shaded, VTK against vrc: {same:.2f} of 255; with {variation}: {changed:.2f}"


def test_vtk_does_the_same_work():
    """What the images cannot show: VTK samples each ray as often as vrc
    (its sample distance, in world units, vrc's step of one smallest
    spacing) and casts one ray a pixel, with no adjustment of either."""
    voxels = np.array(vrc.Volume.phantom("tissue", 32, np.uint8).array)
    spacing = [1.0, 1.0, 1.5]
    volume = vrc.Volume(voxels, spacing=spacing)
    camera = vrc.Camera.orbit(volume, azimuth=30.0, elevation=20.0, width=32, height=32)
    cache = vrc.Cache.build(volume, camera, air_threshold=0.15)
    win, ren, _c, _o = vs_vtk.vtk_scene(vtk, voxels, spacing, camera, 32)
    mapper = ren.GetVolumes().GetItemAsObject(0).GetMapper()
    assert mapper.GetSampleDistance() == pytest.approx(cache.stats.step * min(spacing))
    assert mapper.GetImageSampleDistance() == 1.0
    assert not mapper.GetAutoAdjustSampleDistances()
    assert not mapper.GetLockSampleDistanceToInputSpacing()
    win.Finalize()


def test_the_script_runs_end_to_end(tmp_path):
    run = subprocess.run(
        [sys.executable, os.path.join(BENCH, "vs_vtk.py"), "--size", "64", "--frames", "2", "--rounds", "1",
         "--paced-rounds", "1", "--pause-ms", "1", "--view-runs", "1", "--air", "0.15", "--json",
         "--out", str(tmp_path)],
        capture_output=True, text=True, timeout=600)  # VTK_DEFAULT_OPENGL_WINDOW set above
    assert run.returncode == 0, run.stderr
    result = json.loads(run.stdout)
    for key in ("vtk_tf_change_ms", "vrc_tf_change_ms", "tf_change_ratio", "paced_tf_change_ratio",
                "build_vs_vtk_first", "lazy_vs_vtk_first", "narrow_edit_vs_composite", "coarse_pass_fraction",
                "coarse_drag_fraction", "coarse_view_fraction_of_build"):
        assert result[key] > 0, key
    # shaded: 1.7 of 255 at 64 x 64 on the CT head, 1.2 at 512 x 512 (6.3
    # with VTK's automatic headlight, which has no ambient colour)
    assert result["mean_abs_pixel_difference"] < 3.5
    assert os.path.getsize(result["image"]) > 0
