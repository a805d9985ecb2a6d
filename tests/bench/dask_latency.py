#!/usr/bin/env python3
"""Latency per TF change of vrc.distributed on a LocalCluster of this
machine, against the single-process composite, and the cost model's check.

Series (the CT head of ../shared/data, else a procedural phantom):

1. single process: build, then the median composite per TF change (threads
   = the cores, and 1), the samples it composites, stored bytes per sample;
   so the measured time per composited sample.
2. TiledView, for each tile count: the median latency of composite(tf) at
   the client, split into composite (the busiest worker's sum: a worker runs
   its actors' calls one at a time), serialisation (the pixels pickled on
   that worker) and transfer plus Dask (the rest: the round trip, the
   pixels over TCP, the client's assembly); the share that is not
   composite is Dask's overhead.
3. BrickedView, for each brick grid: the same, plus the client's merge.
4. Memory: a BrickedView on --memory-workers workers (4: with 2 a worker
   cannot hold under half, bricks' borders add to the whole), per worker
   the voxel bytes it holds against the whole, its RSS before the view and
   its peak RSS after building and compositing.
5. The cost model (README "Scaling past one machine"): from a worker's
   measured time per composited sample and fixed cost per frame (the 1-tile
   run), the per-call overhead (an empty actor call) and the bytes per
   second of returning pixels, the predicted latency of each tile count
   here, against the measured; and the prediction for N nodes at 4K.

    VRC_LIBRARY=build/lib/libvrc.so PYTHONPATH=bindings/python \\
        .venv/bin/python tests/bench/dask_latency.py [--size 1024] [--frames 10] [--json]

The machine's other load changes every figure: run it on a quiet machine
for figures to publish; ratios from one run are indicative.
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

import vrc  # noqa: E402

try:
    import dask.array as da
    from dask.distributed import Client, LocalCluster
    from vrc import distributed as vd
except ImportError as exc:
    sys.exit("dask_latency.py needs dask and distributed (pip install 'dask[distributed]'): %s" % exc)

CTHEAD = os.path.join(ROOT, "..", "shared", "data", "cthead_256x256x99_uint8.raw")


def load_volume():
    if os.path.exists(CTHEAD):
        v = np.fromfile(CTHEAD, dtype=np.uint8).reshape(99, 256, 256)
        return "CT head 256x256x99", v, (1.0, 1.0, 2.0)
    ph = vrc.Volume.phantom("shepp_logan", 128)
    return "Shepp-Logan phantom 128^3 (no ../shared/data)", np.ascontiguousarray(ph.array), (1.0, 1.0, 1.0)


def ramp(f, n):
    """Frame f of n: vrc bench's moving opacity ramp."""
    t = f / (n - 1) if n > 1 else 0.5
    x0 = 0.12 + 0.55 * t
    x1 = x0 + 0.2
    return vrc.TransferFunction.from_points(
        color=[(0.0, 0.9, 0.5, 0.3), (x0, 0.95, 0.7, 0.5), (1.0, 1.0, 1.0, 0.95)],
        opacity=[(0.0, 0.0), (x0, 0.0), (x1, 0.3 + 0.4 * t), (1.0, 0.9)])


def med(xs):
    return statistics.median(xs) if xs else 0.0


def single_process(voxels, spacing, orbit, frames, termination=None):
    vol = vrc.Volume(voxels, spacing)
    cam = orbit.make(vol)
    t = time.perf_counter()
    cache = vrc.Cache.build(vol, cam)
    build_s = time.perf_counter() - t
    out = {"build_s": build_s, "bytes_per_sample": cache.stats.bytes_per_sample, "cache_bytes": cache.stats.bytes}
    for threads in (0, 1):
        times, samples = [], []
        for f in range(frames):
            tf = ramp(f, frames)
            t = time.perf_counter()
            cache.composite(tf, threads=threads, termination=termination)
            times.append(time.perf_counter() - t)
            samples.append(cache.count_samples(tf, termination=termination))
        out["composite_s" if threads == 0 else "composite_1thread_s"] = med(times)
        out["samples"] = med(samples)
    out["s_per_sample"] = out["composite_1thread_s"] / max(out["samples"], 1)
    return out


def busiest(view, replies, key):
    """Per worker the sum of `key` over its pieces' replies; the largest."""
    where = [s["worker"] for s in view.stats()]
    per = {}
    for w, r in zip(where, replies):
        per[w] = per.get(w, 0.0) + r.get(key, 0.0)
    return max(per.values()) if per else 0.0


def time_view(view, frames, bricked):
    view.composite(ramp(0, frames))  # warm up: first images, connections
    where = [s["worker"] for s in view.stats()]
    tot, comp, ser, merge = [], [], [], []
    for f in range(frames):
        tf = ramp(f, frames)
        t = time.perf_counter()
        res = view.composite(tf, timing=True)
        tot.append(time.perf_counter() - t)
        replies = res[1]
        per_c, per_s = {}, {}
        for w, r in zip(where, replies):
            per_c[w] = per_c.get(w, 0.0) + r.get("composite_s", 0.0)
            per_s[w] = per_s.get(w, 0.0) + r.get("serialise_s", 0.0)
        w = max(per_c, key=per_c.get)
        comp.append(per_c[w])
        ser.append(per_s[w])
        merge.append(res[2] if bricked else 0.0)
    return {"latency_s": med(tot), "composite_s": med(comp), "serialise_s": med(ser), "merge_s": med(merge),
            "transfer_dask_s": max(med(tot) - med(comp) - med(ser) - med(merge), 0.0)}


def call_overhead(client, voxels, spacing, frames):
    """An empty actor call, and the rate of returning a payload, on a tiny
    tile view (per-call overhead and transfer in the cost model)."""
    view = vd.TiledView(client, voxels, vd.Orbit(0, 0, 1.0, width=8, height=8), tiles=1, spacing=spacing)
    a = view.actors[0]
    ts = []
    for _ in range(max(frames, 20)):
        t = time.perf_counter()
        a.ping(None).result()
        ts.append(time.perf_counter() - t)
    payload = np.zeros(16 << 20, dtype=np.uint8)  # 16 MB: a 1024^2 float RGBA image
    tb = []
    for _ in range(5):
        t = time.perf_counter()
        a.ping(payload).result()
        tb.append(time.perf_counter() - t)
    view.close()
    per_call = med(ts)
    # both ways: the payload goes and comes back
    return per_call, 2 * payload.nbytes / max(med(tb) - per_call, 1e-9)


SINGLE_RSS = """
import sys, numpy as np, vrc
from vrc import distributed as vd
v = np.fromfile(sys.argv[1], dtype=np.uint8).reshape(99, 256, 256) if sys.argv[1] != "-" else \
    np.ascontiguousarray(vrc.Volume.phantom("shepp_logan", 128).array)
before = vd._rss()[1]
vol = vrc.Volume(v, tuple(float(x) for x in sys.argv[3].split(",")))
cache = vrc.Cache.build(vol, vd.Orbit(30.0, 15.0, 1.0, width=int(sys.argv[2]), height=int(sys.argv[2])).make(vol))
cache.composite(vrc.TransferFunction.from_points(opacity=[(0.2, 0.0), (0.9, 0.8)]), termination=2.0)
print(before, vd._rss()[1])
"""


def single_rss(size, spacing):
    """(RSS before, peak RSS) of one process that builds and composites the
    whole view (a fresh interpreter, so its peak is this view's)."""
    import subprocess
    arg = CTHEAD if os.path.exists(CTHEAD) else "-"
    out = subprocess.run([sys.executable, "-c", SINGLE_RSS, arg, str(size), ",".join(map(str, spacing))],
                         check=True, capture_output=True, text=True).stdout.split()
    return int(out[0]), int(out[1])


def memory(voxels, spacing, orbit, workers, bricks, tmp):
    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                      silence_logs=40) as cluster, Client(cluster) as client:
        before = client.run(lambda: vd._rss()[0])
        chunks = tuple(-(-n // b) for n, b in zip(voxels.shape, bricks))
        if os.path.exists(CTHEAD):  # read chunk by chunk from the file: no process holds it whole
            arr = vd.raw_chunks(CTHEAD, voxels.shape, np.uint8, chunks=chunks)
        else:
            import zarr
            z = zarr.open_array(os.path.join(tmp, "volume.zarr"), mode="w", shape=voxels.shape, chunks=chunks,
                                dtype=voxels.dtype)
            z[...] = voxels
            arr = da.from_zarr(os.path.join(tmp, "volume.zarr"))
        view = vd.BrickedView(client, arr, orbit, spacing=spacing)
        view.composite(ramp(0, 2))
        held, peak = {}, {}
        for s in view.stats():
            held[s["worker"]] = held.get(s["worker"], 0) + s["voxel_bytes"]
            peak[s["worker"]] = s["peak_rss"]
        rows = [{"worker": w, "voxel_bytes": held.get(w, 0), "share_of_volume": held.get(w, 0) / voxels.nbytes,
                 "rss_before": before[w], "peak_rss": peak.get(w, 0)} for w in sorted(before)]
        return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--size", type=int, default=1024)
    ap.add_argument("--frames", type=int, default=10)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--tiles", default="1,2,4,8,16")
    ap.add_argument("--bricks", default="1x1x1,1x1x2,1x2x2,2x2x2")
    ap.add_argument("--memory-workers", type=int, default=4)
    ap.add_argument("--memory-bricks", default="2x2x2")
    ap.add_argument("--nodes", default="1,4,16,64", help="node counts of the 4K prediction")
    ap.add_argument("--cores-per-node", type=int, default=32)
    ap.add_argument("--network-gbps", type=float, default=10.0, help="client link of the 4K prediction")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()

    name, voxels, spacing = load_volume()
    orbit = vd.Orbit(30.0, 15.0, 1.0, width=args.size, height=args.size)
    res = {"volume": name, "size": args.size, "workers": args.workers, "frames": args.frames}
    res["single"] = single_process(voxels, spacing, orbit, args.frames)
    res["single_no_termination"] = single_process(voxels, spacing, orbit, args.frames, termination=2.0)

    with LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True, dashboard_address=None,
                      silence_logs=40) as cluster, Client(cluster) as client:
        res["per_call_s"], res["return_bytes_per_s"] = call_overhead(client, voxels, spacing, args.frames)
        res["tiled"] = {}
        for n in [int(x) for x in args.tiles.split(",")]:
            view = vd.TiledView(client, voxels, orbit, tiles=n, spacing=spacing)
            res["tiled"][n] = time_view(view, args.frames, False)
            view.close()
        view = vd.TiledView(client, voxels, orbit, tiles=4, spacing=spacing, pixels="rgba8")
        res["tiled_rgba8"] = {4: time_view(view, args.frames, False)}
        view.close()
        res["bricked"] = {}
        for g in args.bricks.split(","):
            b = tuple(int(x) for x in g.split("x"))
            arr = da.from_array(voxels, chunks=tuple(-(-n // k) for n, k in zip(voxels.shape, b)))
            view = vd.BrickedView(client, arr, orbit, spacing=spacing)
            res["bricked"][g] = time_view(view, args.frames, True)
            res["bricked"][g]["pieces"] = len(view.pieces)
            view.close()
    import tempfile
    with tempfile.TemporaryDirectory() as tmp:
        res["memory"] = memory(voxels, spacing, orbit, args.memory_workers,
                               tuple(int(x) for x in args.memory_bricks.split("x")), tmp)
    res["memory_single"] = single_rss(args.size, spacing)
    res["model"] = model(res, args)

    if args.json:
        print(json.dumps(res, indent=1, default=float))
        return
    report(res, args)


def predict(t_worker, samples, pixels, pieces, workers, per_call, per_frame, bytes_per_s, bytes_per_pixel=16):
    """The cost model: the busiest worker's composite (its share of the
    samples at a worker's time per sample), one call's overhead per piece it
    runs one after another, a fixed cost per frame, and returning the image
    to the client at bytes_per_s."""
    per_worker = -(-pieces // workers)
    composite = t_worker * samples * per_worker / pieces
    return composite + per_worker * per_call + per_frame + pixels * bytes_per_pixel / bytes_per_s


def model(res, args):
    s = res["single"]
    px = args.size * args.size
    out = {"check": {}, "4k": {}}
    # From the 1-tile run (one call a frame): the worker's time per sample
    # (its composite goes through the composite state, builds the TF table
    # and copies the image out: more than the single process's loop), and
    # the fixed cost per frame, what its latency leaves after that composite,
    # one empty call and the return of its pixels.
    first = min(res["tiled"])
    m1 = res["tiled"][first]
    t_worker = m1["composite_s"] / max(s["samples"], 1)
    per_call = res["per_call_s"]
    per_frame = max(m1["latency_s"] - m1["composite_s"] - per_call - px * 16 / res["return_bytes_per_s"], 0.0)
    out.update(t_worker_s=t_worker, per_call_s=per_call, per_frame_s=per_frame)
    for n, m in res["tiled"].items():
        out["check"][n] = {"predicted_s": predict(t_worker, s["samples"], px, n, args.workers, per_call, per_frame,
                                                  res["return_bytes_per_s"]),
                           "measured_s": m["latency_s"]}
    # 4K: the same view at 3840 x 2160 casts 3840*2160/size^2 times the rays,
    # each with the same samples; one tile per core, one worker per core
    scale = 3840 * 2160 / px
    link = args.network_gbps * 1e9 / 8
    for nodes in [int(x) for x in args.nodes.split(",")]:
        pieces = nodes * args.cores_per_node
        out["4k"][nodes] = {
            "cache_bytes_per_node": s["cache_bytes"] * scale / nodes,
            "float32_s": predict(t_worker, s["samples"] * scale, 3840 * 2160, pieces, pieces, per_call, per_frame,
                                 link, 16),
            "rgba8_s": predict(t_worker, s["samples"] * scale, 3840 * 2160, pieces, pieces, per_call, per_frame,
                               link, 4)}
    return out


def report(res, args):
    ms = lambda x: "%.1f" % (1e3 * x)  # noqa: E731
    s, s2 = res["single"], res["single_no_termination"]
    print("%s at %d^2; LocalCluster of %d worker processes (1 thread each); median of %d TF changes"
          % (res["volume"], res["size"], res["workers"], res["frames"]))
    print("single process: build %.2f s, cache %.0f MB (%.2f B/sample); composite %s ms (all cores), %s ms "
          "(1 thread), %.3g samples -> %.2f ns/sample; without termination %s ms (1 thread)"
          % (s["build_s"], s["cache_bytes"] / 1e6, s["bytes_per_sample"], ms(s["composite_s"]),
             ms(s["composite_1thread_s"]), s["samples"], 1e9 * s["s_per_sample"], ms(s2["composite_1thread_s"])))
    print("per actor call %.2f ms; returning pixels %.0f MB/s" % (1e3 * res["per_call_s"],
                                                                 res["return_bytes_per_s"] / 1e6))
    print("\n%-10s %9s %9s %9s %9s %9s %9s %8s" % ("view", "latency", "composite", "serial.", "merge", "transf+dask",
                                                  "vs single", "overhead"))
    rows = [("tiles %d" % n, m) for n, m in res["tiled"].items()] + \
           [("tiles %d u8" % n, m) for n, m in res["tiled_rgba8"].items()] + \
           [("bricks %s" % g, m) for g, m in res["bricked"].items()]
    for label, m in rows:
        over = 1.0 - m["composite_s"] / m["latency_s"] if m["latency_s"] else 0.0
        print("%-12s %9s %9s %9s %9s %9s %8.2fx %7.0f%%" % (label, ms(m["latency_s"]), ms(m["composite_s"]),
                                                          ms(m["serialise_s"]), ms(m["merge_s"]),
                                                          ms(m["transfer_dask_s"]),
                                                          m["latency_s"] / s["composite_s"], 100 * over))
    print("(ms; 'vs single' = latency / the single-process composite on all cores; 'overhead' = the share of the "
          "latency that is not the busiest worker's composite)")
    print()
    whole = None
    for r in res["memory"]:
        whole = r["voxel_bytes"] / r["share_of_volume"] if r["share_of_volume"] else whole
    print("memory: BrickedView %s on %d workers; the whole volume is %.2f MB" % (
        args.memory_bricks, args.memory_workers, (whole or 0) / 1e6))
    for r in res["memory"]:
        print("  %s: holds %.2f MB of voxels (%.0f%% of the volume); RSS %.0f MB before, peak %.0f MB"
              % (r["worker"], r["voxel_bytes"] / 1e6, 100 * r["share_of_volume"], r["rss_before"] / 1e6,
                 r["peak_rss"] / 1e6))
    b, p = res["memory_single"]
    print("  one process building and compositing the whole view: RSS %.0f MB before, peak %.0f MB" % (b / 1e6,
                                                                                                    p / 1e6))
    print("\ncost model check (tiles here; a worker's %.2f ns a sample, %.2f ms a call, %.2f ms a frame): "
          "predicted vs measured" % (1e9 * res["model"]["t_worker_s"], 1e3 * res["model"]["per_call_s"],
                                     1e3 * res["model"]["per_frame_s"]))
    for n, c in res["model"]["check"].items():
        print("  tiles %-3s %8s ms predicted %8s ms measured" % (n, ms(c["predicted_s"]), ms(c["measured_s"])))
    print("4K prediction (%d cores a node, %.0f Gb/s to the client), per TF change:" % (args.cores_per_node,
                                                                                     args.network_gbps))
    for nodes, p in res["model"]["4k"].items():
        print("  %3s nodes: %8s ms with float RGBA back, %8s ms with 8-bit RGBA; %7.0f MB of cache a node"
              % (nodes, ms(p["float32_s"]), ms(p["rgba8_s"]), p["cache_bytes_per_node"] / 1e6))


if __name__ == "__main__":
    main()
