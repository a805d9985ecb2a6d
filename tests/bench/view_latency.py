#!/usr/bin/env python3
"""Edit-to-pixels latency of vrc.view, measured through its WebSocket in
headless Chromium (Debian's, through Playwright; see vrc/view/browser.py).

Two series on the CT head of ../shared/data at 512x512 (or the volume
given):

- TF edit: a control point's opacity changes, the page sends the TF, the
  server composites the full cache and encodes a PNG (fast preset), the page
  decodes and draws it (createImageBitmap + drawImage);
- TF drag: the same edits sent as a control point's drag (tf_phase
  "drag"): the server composites every 4th ray each way of the full cache
  and encodes that SIZE/4 image, which the page draws scaled; the release
  after the series is a full frame;
- orbit step: the azimuth moves 2 degrees in the drag phase, the server
  builds the coarse, lazily shaded cache (SIZE/4 a side) and composites it.

Each edit waits for its frame before the next (one in flight, as while a
user drags). The table gives the median and 95th percentile of the time
from the page's send to the drawn pixels, and the median share of each part:
build (coarse cache), composite, encode and the rest of the server's time
(Python, queueing), transfer (both ways over the WebSocket, including
message handling in the page), draw (measured in the browser).

    PYTHONPATH=bindings/python VRC_LIBRARY=build/lib/libvrc.so \\
        .venv/bin/python tests/bench/view_latency.py [--edits 100 --orbits 60]
"""

import argparse
import os
import statistics
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "bindings", "python"))

from vrc.view.browser import ServerProcess, launch, open_page  # noqa: E402

EDIT_JS = """async (n) => {
  const v = window.vrcView, out = [];
  const i = v.tf.points.length - 1;
  for (let k = 0; k < n; k++) {
    v.tf.points[i][1] = 0.35 + 0.3 * (k % 2);       // alternate the opacity
    v.sendTF();
    out.push(await v.waitFrame(v.lastId()));
  }
  return out;
}"""

DRAG_JS = """async (n) => {
  const v = window.vrcView, out = [];
  const i = v.tf.points.length - 1;
  for (let k = 0; k < n; k++) {
    v.tf.points[i][1] = 0.35 + 0.3 * (k % 2);
    v.sendTF("drag");
    out.push(await v.waitFrame(v.lastId()));
  }
  v.sendTF("end");
  await v.settle();
  return out;
}"""

ORBIT_JS = """async (n) => {
  const v = window.vrcView, out = [];
  for (let k = 0; k < n; k++) {
    v.setView({ azimuth: v.view.azimuth + 2, phase: "drag" });
    out.push(await v.waitFrame(v.lastId()));
  }
  v.setView({ phase: "end" });
  await v.settle();
  return out;
}"""


def pct(values, q):
    s = sorted(values)
    return s[min(len(s) - 1, int(round(q * (len(s) - 1))))]


def rows(name, timings):
    total = [t["total_ms"] for t in timings]
    parts = {
        "build": [t["build_ms"] for t in timings],
        "composite": [t["composite_ms"] for t in timings],
        "encode": [t["encode_ms"] for t in timings],
        "server other": [t["server_ms"] - t["build_ms"] - t["composite_ms"] - t["encode_ms"] for t in timings],
        "transfer": [t["receive_ms"] - t["server_ms"] for t in timings],
        "draw": [t["draw_ms"] for t in timings],
    }
    med = statistics.median(total)
    out = ["%-12s %4d %9.2f %9.2f  " % (name, len(total), med, pct(total, 0.95))
           + "  ".join("%s %5.1f%%" % (k, 100 * statistics.median(v) / med) for k, v in parts.items())]
    out.append("%-12s %4s %9s %9s  " % ("", "", "", "") +
               "  ".join("%s %5.2f ms" % (k, statistics.median(v)) for k, v in parts.items()))
    out.append("%-12s PNG %d bytes (median), frame %sx%s" % ("", statistics.median(t["bytes"] for t in timings),
                                                        timings[0]["width"], timings[0]["height"]))
    return out


def main():
    data = os.environ.get("VRC_DATA_DIR", os.path.join(HERE, "..", "..", "..", "shared", "data"))
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--volume", default=os.path.join(data, "cthead_256x256x99_uint8.raw"))
    ap.add_argument("--view-args", default="--type u8 --dims 256,256,99 --spacing 1,1,2 --roll 180",
                    help="vrc-view flags for the volume (default: the CT head's)")
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--edits", type=int, default=60)
    ap.add_argument("--orbits", type=int, default=40)
    ap.add_argument("--warmup", type=int, default=5)
    ap.add_argument("--chromium", default=None, help="Chromium executable (default: found on PATH)")
    args = ap.parse_args()
    if not os.path.exists(args.volume):
        sys.exit("view_latency: %s not found (pass --volume, or set VRC_DATA_DIR)" % args.volume)
    from playwright.sync_api import sync_playwright

    server_args = [args.volume] + args.view_args.split() + ["--size", str(args.size), "--coarse", "4"]
    with ServerProcess(server_args) as srv, sync_playwright() as p:
        browser = launch(p, args.chromium)
        page = open_page(browser, srv.url)
        page.evaluate("window.vrcView.settle()")
        page.evaluate(EDIT_JS, args.warmup)
        edits = page.evaluate(EDIT_JS, args.edits)
        page.evaluate(DRAG_JS, args.warmup)
        drags = page.evaluate(DRAG_JS, args.edits)
        page.evaluate(ORBIT_JS, args.warmup)
        orbits = page.evaluate(ORBIT_JS, args.orbits)
        browser.close()
    for t in edits + drags + orbits:
        assert t["total_ms"] is not None, t
    widths = {(t["width"], t["height"]) for t in edits}
    assert widths == {(args.size, args.size)}, widths
    assert {t["quality"] for t in drags} == {"grid"}, {t["quality"] for t in drags}
    print("vrc.view latency, %s at %d^2 (send -> drawn pixels, ms; shares of the median)"
          % (os.path.basename(args.volume), args.size))
    print("%-12s %4s %9s %9s  %s" % ("series", "n", "median", "p95", "parts"))
    for line in rows("TF edit", edits) + rows("TF drag", drags) + rows("orbit step", orbits):
        print(line)


if __name__ == "__main__":
    main()
