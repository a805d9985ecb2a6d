#!/usr/bin/env python3
"""vrc against VTK's CPU raycaster, side by side in one run.

The same volume, camera (position, focal point, view angle, up), image size,
sample distance, shading and sequence of TFs are given to VTK's
vtkFixedPointVolumeRayCastMapper and to vrc. Only the TF changes between
frames: VTK re-renders the volume, vrc composites its cache; the sequence
runs on VTK, then on vrc, in rounds (a load that comes and goes weighs on
both), back to back and then paced as a drag's frames come (each after a
pause). The script prints both medians per TF change and the median of the
rounds' ratios, the cost of a new view
(VTK's first render, gradients included, against vrc's eager build and its
lazy build plus first composite), vrc's narrow edit, coarse pass and coarse
view change (vrc/progressive.h), and writes the two images side by side.
Each VTK frame is timed until it is complete (see vtk_render).

usage: vs_vtk.py [--volume RAW --dims X,Y,Z --spacing SX,SY,SZ] [--size N]
                 [--frames N] [--rounds R] [--pause-ms MS] [--paced-rounds R] [--view-runs V]
                 [--air A] [--out DIR] [--json]

Without --volume it uses the CT head of ../shared/data when present, else a
procedural phantom. Needs `vtk` (pip) and OSMesa (Debian libosmesa6):
    VTK_DEFAULT_OPENGL_WINDOW=vtkOSOpenGLRenderWindow python tests/bench/vs_vtk.py
"""
import argparse
import json
import os
import statistics
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "bindings", "python"))
os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkOSOpenGLRenderWindow")

import vrc  # noqa: E402

CTHEAD = os.path.join(ROOT, "..", "shared", "data", "cthead_256x256x99_uint8.raw")

# Shading both renderers use (vrc's defaults; VTK's headlight).
AMBIENT, DIFFUSE, SPECULAR, SHININESS = 0.25, 0.75, 0.35, 24.0


def ramp_points(f, n):
    """Frame f of n of `vrc bench`'s moving opacity ramp, in density [0, 1]:
    (colour points (x, r, g, b), opacity points (x, a))."""
    t = f / (n - 1) if n > 1 else 0.5
    x0 = 0.12 + 0.55 * t
    x1 = x0 + 0.2
    color = [(0.0, 0.9, 0.5, 0.3), (x0, 0.95, 0.7, 0.5), (1.0, 1.0, 1.0, 0.95)]
    opacity = [(0.0, 0.0), (x0, 0.0), (x1, 0.3 + 0.4 * t), (1.0, 0.9)]
    return color, opacity


def load_volume(args):
    if args.volume:
        dims = [int(v) for v in args.dims.split(",")]
        spacing = [float(v) for v in args.spacing.split(",")]
        voxels = np.fromfile(args.volume, np.uint8).reshape(dims[2], dims[1], dims[0])
        return voxels, spacing, os.path.basename(args.volume)
    if os.path.exists(CTHEAD):
        voxels = np.fromfile(CTHEAD, np.uint8).reshape(99, 256, 256)
        return voxels, [1.0, 1.0, 2.0], "CT head 256x256x99"  # slices run from the crown down
    vol = vrc.Volume.phantom("tissue", 128, np.uint8)
    return np.array(vol.array), [1.0, 1.0, 1.0], "procedural tissue 128^3"


def set_vtk_camera(ren, camera):
    cam = ren.GetActiveCamera()
    eye, fwd = camera.eye, camera.forward
    up = camera.view_matrix[1, :3]  # the view matrix's second row is the camera's up
    dist = float(np.linalg.norm(eye))
    cam.SetPosition(*eye)
    cam.SetFocalPoint(*(eye + fwd * dist))
    cam.SetViewUp(*up)
    cam.SetViewAngle(30.0)
    ren.ResetCameraClippingRange()


def vtk_scene(vtk, voxels, spacing, camera, size):
    """A VTK renderer whose volume and camera match vrc's."""
    from vtk.util import numpy_support

    nz, ny, nx = voxels.shape
    image = vtk.vtkImageData()
    image.SetDimensions(nx, ny, nz)
    image.SetSpacing(*spacing)
    # vrc centres the box of voxel centres on the origin
    image.SetOrigin(*[-0.5 * (n - 1) * s for n, s in zip((nx, ny, nz), spacing)])
    arr = numpy_support.numpy_to_vtk(voxels.reshape(-1), deep=True, array_type=vtk.VTK_UNSIGNED_CHAR)
    image.GetPointData().SetScalars(arr)

    mapper = vtk.vtkFixedPointVolumeRayCastMapper()
    mapper.SetInputData(image)
    mapper.SetAutoAdjustSampleDistances(0)
    mapper.SetLockSampleDistanceToInputSpacing(0)
    mapper.SetSampleDistance(min(spacing))  # vrc: step 1 = one smallest spacing
    mapper.SetImageSampleDistance(1.0)

    prop = vtk.vtkVolumeProperty()
    prop.SetInterpolationTypeToLinear()
    prop.ShadeOn()
    prop.SetAmbient(AMBIENT)
    prop.SetDiffuse(DIFFUSE)
    prop.SetSpecular(SPECULAR)
    prop.SetSpecularPower(SHININESS)
    prop.SetScalarOpacityUnitDistance(min(spacing))  # vrc: opacity per smallest spacing
    color = vtk.vtkColorTransferFunction()
    opacity = vtk.vtkPiecewiseFunction()
    prop.SetColor(color)
    prop.SetScalarOpacity(opacity)

    volume = vtk.vtkVolume()
    volume.SetMapper(mapper)
    volume.SetProperty(prop)

    ren = vtk.vtkRenderer()
    ren.SetBackground(0, 0, 0)
    ren.AddVolume(volume)
    # vrc's light: a white headlight. VTK's automatic one has a black
    # ambient colour, which leaves out the property's ambient term (VTK's
    # image was then the darker: 0.67 of vrc's mean on the CT head)
    light = vtk.vtkLight()
    light.SetLightTypeToHeadlight()
    light.SetAmbientColor(1.0, 1.0, 1.0)
    light.SetDiffuseColor(1.0, 1.0, 1.0)
    light.SetSpecularColor(1.0, 1.0, 1.0)
    light.SetIntensity(1.0)
    ren.AddLight(light)
    win = vtk.vtkRenderWindow()
    win.SetOffScreenRendering(1)
    win.SetSize(size, size)
    win.AddRenderer(ren)

    set_vtk_camera(ren, camera)
    return win, ren, color, opacity


def set_vtk_tf(color_tf, opacity_tf, f, n, value_max):
    color, opacity = ramp_points(f, n)
    color_tf.RemoveAllPoints()
    for x, r, g, b in color:
        color_tf.AddRGBPoint(x * value_max, r, g, b)
    opacity_tf.RemoveAllPoints()
    for x, a in opacity:
        opacity_tf.AddPoint(x * value_max, a)


def vtk_render(win):
    """Render VTK's frame to completion. On OSMesa, Render() returns with the
    frame's last GL work still queued on Mesa's llvmpipe threads, which then
    run beside whatever comes next: timed without the wait, VTK's frame left
    out that work and vrc's next frames paid for it (llvmpipe's two threads
    took 4.5 to 7.3 ms of CPU each during vrc's 16 frames after a VTK round,
    and vrc's first frames took up to 2.3x its later ones). A user sees
    VTK's frame when it is complete, so its time includes the wait."""
    win.Render()
    wait = getattr(win, "WaitForCompletion", None)  # absent from older VTK: Render() alone is timed
    if wait is not None:
        wait()


def vtk_pixels(vtk, win):
    from vtk.util import numpy_support

    grab = vtk.vtkWindowToImageFilter()
    grab.SetInput(win)
    grab.SetInputBufferTypeToRGB()
    grab.ReadFrontBufferOff()
    grab.Update()
    out = grab.GetOutput()
    w, h, _ = out.GetDimensions()
    rgb = numpy_support.vtk_to_numpy(out.GetPointData().GetScalars()).reshape(h, w, 3)
    return rgb[::-1]  # VTK's row 0 is the bottom


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--volume")
    ap.add_argument("--dims")
    ap.add_argument("--spacing", default="1,1,1")
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--frames", type=int, default=16)
    ap.add_argument("--rounds", type=int, default=3, help="times the TF sequence runs on each (VTK, then vrc)")
    ap.add_argument("--pause-ms", type=float, default=10.0,
                    help="the pause before each frame of the paced rounds, as between a drag's frames")
    ap.add_argument("--paced-rounds", type=int, default=2, help="rounds of the paced TF changes (0: none)")
    ap.add_argument("--view-runs", type=int, default=3,
                    help="new views timed on each (VTK's first render of a fresh pipeline, vrc's builds); medians")
    ap.add_argument("--air", type=float, default=0.0,
                    help="vrc's air threshold (0: every non-zero sample is cached, whatever the TF)")
    ap.add_argument("--no-pool", action="store_true",
                    help="vrc's composites start their threads each call instead of running on a vrc.ThreadPool")
    ap.add_argument("--out", default="vs-vtk-out")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    try:
        import vtk
    except ImportError:
        print("vs_vtk: the `vtk` package is missing (pip install vtk)", file=sys.stderr)
        return 2

    voxels, spacing, what = load_volume(args)
    n = args.frames
    head = vrc.Volume(voxels, spacing=spacing)  # for the cameras; each new-view run makes its own
    roll = 180.0 if "CT head" in what else 0.0  # its slices run from the crown down
    camera = vrc.Camera.orbit(head, azimuth=30, elevation=20, zoom=1.0, width=args.size,
                              height=args.size, roll=roll)
    camera2 = vrc.Camera.orbit(head, azimuth=40, elevation=20, zoom=1.0, width=args.size,
                               height=args.size, roll=roll)
    shading = vrc.Shading(ambient=AMBIENT, diffuse=DIFFUSE, specular=SPECULAR, shininess=SHININESS)
    tfs = [vrc.TransferFunction.from_points(*ramp_points(f, n)) for f in range(n)]

    # --- a new view, --view-runs times, medians: VTK's first render of a
    # fresh pipeline (it computes its gradients then) against vrc's eager
    # build from a fresh volume (which derives its differences and air data
    # then), and vrc's lazy build plus its first composite from that volume
    # (its derived data kept, as for any view after the first)
    vtk_first, vrc_build, vrc_lazy = [], [], []
    for run in range(args.view_runs):
        if run:
            win.Finalize()
            del win, ren, color_tf, opacity_tf
        win, ren, color_tf, opacity_tf = vtk_scene(vtk, voxels, spacing, camera, args.size)
        set_vtk_tf(color_tf, opacity_tf, n // 2, n, 255.0)
        t0 = time.perf_counter()
        vtk_render(win)
        vtk_first.append((time.perf_counter() - t0) * 1e3)
        head = vrc.Volume(voxels, spacing=spacing)
        t0 = time.perf_counter()
        cache = vrc.Cache.build(head, camera, shading=shading, air_threshold=args.air)
        vrc_build.append((time.perf_counter() - t0) * 1e3)
        t0 = time.perf_counter()
        lazy = vrc.Cache.build(head, camera, shading=shading, air_threshold=args.air, lazy_shading=True)
        lazy.composite(tfs[n // 2], background=(0, 0, 0, 1))
        vrc_lazy.append((time.perf_counter() - t0) * 1e3)
        del lazy
    vtk_first_ms = statistics.median(vtk_first)
    vrc_build_ms = statistics.median(vrc_build)
    vrc_lazy_ms = statistics.median(vrc_lazy)
    out = vrc.Image(args.size, args.size)
    # vrc's frames run on a pool of threads kept between calls, as a host's
    # would (vrc/thread_pool.h); --no-pool starts them in each call
    pool = None if args.no_pool else vrc.ThreadPool()
    cache.composite(tfs[0], out=out, threads=pool)  # warm

    # --- the TF changes: the whole sequence by VTK, then by vrc, in rounds,
    # so that a load which comes and goes on a shared machine weighs on both
    # while each runs as it would alone (frame by frame in turn, each would
    # find its data evicted by the other). The ratio is the median over the
    # rounds of the two medians' ratio.
    def tf_rounds(rounds, pause_s):
        """The TF sequence on VTK, then on vrc, `rounds` times, each frame
        after a sleep of pause_s (0: back to back): all frames' times of
        each, and the rounds' ratios of their medians."""
        vtk_all, vrc_all, ratios = [], [], []
        for _ in range(rounds):
            vtk_round, vrc_round = [], []
            for f in range(n):
                set_vtk_tf(color_tf, opacity_tf, f, n, 255.0)
                if pause_s:
                    time.sleep(pause_s)
                t0 = time.perf_counter()
                vtk_render(win)
                vtk_round.append((time.perf_counter() - t0) * 1e3)
            for f in range(n):
                if pause_s:
                    time.sleep(pause_s)
                t0 = time.perf_counter()
                cache.composite(tfs[f], background=(0, 0, 0, 1), out=out, threads=pool)
                vrc_round.append((time.perf_counter() - t0) * 1e3)
            ratios.append(statistics.median(vtk_round) / statistics.median(vrc_round))
            vtk_all += vtk_round
            vrc_all += vrc_round
        return vtk_all, vrc_all, ratios

    vtk_ms, vrc_ms, round_ratios = tf_rounds(args.rounds, 0)
    # --- the same, paced as a drag's frames come: each render or composite
    # after a pause in which the process sleeps (the machine idles between
    # a user's events)
    vtk_paced, vrc_paced, paced_ratios = tf_rounds(args.paced_rounds, args.pause_ms / 1e3)

    set_vtk_tf(color_tf, opacity_tf, n // 2, n, 255.0)
    vtk_render(win)
    vtk_image = vtk_pixels(vtk, win)
    vrc_image = vrc.to_rgba8(cache.composite(tfs[n // 2], background=(0, 0, 0, 1)))[..., :3]

    # --- a later view: VTK has its gradients (kept per volume), vrc builds
    set_vtk_camera(ren, camera2)
    t0 = time.perf_counter()
    vtk_render(win)
    vtk_view_ms = (time.perf_counter() - t0) * 1e3
    t0 = time.perf_counter()
    vrc.Cache.build(head, camera2, shading=shading, air_threshold=args.air).composite(tfs[n // 2], background=(0, 0, 0, 1))
    vrc_view_ms = (time.perf_counter() - t0) * 1e3

    # edits and previews (vrc/progressive.h): a control point of 10 levels
    # at dense bone whose opacity moves, through a composite state; the k = 4
    # coarse pass; a coarse view (lazy k = 4 build + composite)
    state = cache.composite_state(background=(0, 0, 0, 1), threads=pool)
    state.update(tfs[n // 2])
    base = np.array(tfs[n // 2].table, np.float32)
    edit_ms = []
    for f in range(n):
        t = base.copy()
        t[204:214, 3] = 0.2 + 0.6 * (f % 7) / 6.0
        tf = vrc.TransferFunction(t)
        t0 = time.perf_counter()
        state.update(tf)
        edit_ms.append((time.perf_counter() - t0) * 1e3)
    coarse_ms = []
    for f in range(n):
        t0 = time.perf_counter()
        cache.composite_coarse(tfs[f], 4, background=(0, 0, 0, 1), out=out, threads=pool)
        coarse_ms.append((time.perf_counter() - t0) * 1e3)
    # the same passes as a drag's frames through a composite state: after its
    # first whole pass, the grid rays a TF change touches and their blocks
    drag = cache.composite_state(background=(0, 0, 0, 1), threads=pool)
    drag.update_coarse(tfs[n - 1], 4)
    drag_ms = []
    for f in range(n):
        t0 = time.perf_counter()
        drag.update_coarse(tfs[f], 4)
        drag_ms.append((time.perf_counter() - t0) * 1e3)
    # (the same air threshold as the full builds it is set against; the
    # median of --view-runs, as theirs)
    coarse_view = []
    for _ in range(args.view_runs):
        t0 = time.perf_counter()
        vrc.Cache.build_coarse(head, camera2, 4, shading=shading, air_threshold=args.air).composite_coarse_view(
            tfs[n // 2], 4, args.size, args.size, background=(0, 0, 0, 1), threads=pool)
        coarse_view.append((time.perf_counter() - t0) * 1e3)
    vrc_coarse_view_ms = statistics.median(coarse_view)

    vtk_med, vrc_med = statistics.median(vtk_ms), statistics.median(vrc_ms)
    tf_ratio = statistics.median(round_ratios)
    edit_med, coarse_med = statistics.median(edit_ms), statistics.median(coarse_ms)
    result = {
        "volume": what, "size": args.size, "frames": n, "rounds": args.rounds, "vrc_air_threshold": args.air,
        "vtk_version": vtk.vtkVersion.GetVTKVersion(),
        "vtk_tf_change_ms": vtk_med, "vrc_tf_change_ms": vrc_med, "tf_change_ratio": tf_ratio,
        "vrc_thread_pool": pool is not None,
        "pause_ms": args.pause_ms, "paced_rounds": args.paced_rounds,
        "vtk_paced_tf_change_ms": statistics.median(vtk_paced) if vtk_paced else None,
        "vrc_paced_tf_change_ms": statistics.median(vrc_paced) if vrc_paced else None,
        "paced_tf_change_ratio": statistics.median(paced_ratios) if paced_ratios else None,
        "vtk_first_render_ms": vtk_first_ms, "vrc_build_ms": vrc_build_ms,
        "vrc_lazy_build_and_first_composite_ms": vrc_lazy_ms,
        "vtk_new_view_ms": vtk_view_ms, "vrc_new_view_build_and_composite_ms": vrc_view_ms,
        "vtk_first_render_runs_ms": vtk_first, "vrc_build_runs_ms": vrc_build,
        "vrc_lazy_build_and_first_composite_runs_ms": vrc_lazy,
        "build_vs_vtk_first": vrc_build_ms / vtk_first_ms,
        "lazy_vs_vtk_first": vrc_lazy_ms / vtk_first_ms,
        "vrc_narrow_edit_ms": edit_med, "narrow_edit_vs_composite": vrc_med / edit_med,
        "vrc_coarse_pass_ms": coarse_med, "coarse_pass_fraction": coarse_med / vrc_med,
        "vrc_coarse_drag_ms": statistics.median(drag_ms),
        "coarse_drag_fraction": statistics.median(drag_ms) / vrc_med,
        "vrc_coarse_view_ms": vrc_coarse_view_ms, "coarse_view_fraction_of_build": vrc_coarse_view_ms / vrc_build_ms,
        "mean_abs_pixel_difference": float(np.abs(vtk_image.astype(float) - vrc_image.astype(float)).mean()),
    }
    os.makedirs(args.out, exist_ok=True)
    pair = np.concatenate([vtk_image, vrc_image], axis=1).astype(np.float32) / 255.0
    pair = np.concatenate([pair, np.ones(pair.shape[:2] + (1,), np.float32)], axis=2)
    side = os.path.join(args.out, "vtk_vs_vrc.png")
    vrc.write_png(np.ascontiguousarray(pair), side)
    result["image"] = side

    if args.json:
        print(json.dumps(result))
        return 0
    print(f"{what}, {args.size}x{args.size}, shaded, {n} TF changes, VTK {result['vtk_version']}, vrc air {args.air:g}")
    print("| | VTK fixed-point raycaster | vrc | vrc / VTK time |")
    print("|---|---:|---:|---:|")
    print(f"| TF change (median of {n} TFs x {args.rounds} rounds) | {vtk_med:.1f} ms | {vrc_med:.2f} ms "
          f"| **1/{tf_ratio:.0f}** (median of the rounds' ratios) |")
    if paced_ratios:
        print(f"| TF change paced as a drag (each after a {args.pause_ms:g} ms pause; {n} TFs x {args.paced_rounds} "
              f"rounds) | {result['vtk_paced_tf_change_ms']:.1f} ms | {result['vrc_paced_tf_change_ms']:.2f} ms "
              f"| **1/{result['paced_tf_change_ratio']:.0f}** |")
    print(f"| new view (median of {args.view_runs}): VTK first render vs vrc eager build | {vtk_first_ms:.0f} ms "
          f"| {vrc_build_ms:.0f} ms | {vrc_build_ms / vtk_first_ms:.2f}x |")
    print(f"| new view (median of {args.view_runs}): vrc lazy build + first composite | | {vrc_lazy_ms:.0f} ms "
          f"| {vrc_lazy_ms / vtk_first_ms:.2f}x |")
    print(f"| later view change: VTK render vs vrc build + composite | {vtk_view_ms:.0f} ms | {vrc_view_ms:.0f} ms "
          f"| {vrc_view_ms / vtk_view_ms:.2f}x |")
    print(f"| 10-level TF edit at dense bone (composite state) | {vtk_med:.1f} ms | {edit_med:.2f} ms "
          f"| **1/{vtk_med / edit_med:.0f}** ({vrc_med / edit_med:.1f}x faster than a full composite) |")
    print(f"| k = 4 coarse pass | | {coarse_med:.2f} ms | {coarse_med / vrc_med:.2f} of a full composite |")
    print(f"| k = 4 coarse passes of the same TF changes through a composite state (a drag's frames) | | "
          f"{result['vrc_coarse_drag_ms']:.2f} ms | {result['coarse_drag_fraction']:.3f} of a full composite |")
    print(f"| coarse view change (lazy k = 4 build + composite) | {vtk_view_ms:.0f} ms | {vrc_coarse_view_ms:.0f} ms "
          f"| {vrc_coarse_view_ms / vrc_build_ms:.3f} of the eager build |")
    print(f"side by side (VTK left, vrc right): {side}; mean |difference| "
          f"{result['mean_abs_pixel_difference']:.1f} of 255")
    return 0


if __name__ == "__main__":
    sys.exit(main())
