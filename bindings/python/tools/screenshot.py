#!/usr/bin/env python3
"""The README's picture of vrc.view (doc/view.png), taken by headless
Chromium: the CT head of ../shared/data with a skin-and-bone TF, log-scale
histogram.

    PYTHONPATH=bindings/python VRC_LIBRARY=build/lib/libvrc.so \\
        .venv/bin/python bindings/python/tools/screenshot.py [OUT.png] [CTHEAD.raw]
"""

import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))

from vrc.view.browser import ServerProcess, launch, open_page  # noqa: E402

TF = {"points": [[0, 0, "#000000"], [38, 0, "#8a3b2a"], [55, 0.25, "#e0a080"], [75, 0, "#e0a080"],
                 [95, 0, "#f0e0c0"], [140, 0.55, "#fff4e0"], [255, 0.9, "#ffffff"]]}


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(HERE, "..", "..", "..", "doc", "view.png")
    vol = sys.argv[2] if len(sys.argv) > 2 else os.path.join(HERE, "..", "..", "..", "..", "shared", "data",
                                                           "cthead_256x256x99_uint8.raw")
    from playwright.sync_api import sync_playwright
    args = [vol, "--type", "u8", "--dims", "256,256,99", "--spacing", "1,1,2", "--roll", "180",
            "--azimuth", "-60", "--elevation", "10", "--size", "448"]
    with ServerProcess(args) as srv, sync_playwright() as p:
        browser = launch(p)
        page = open_page(browser, srv.url, width=1200, height=560)
        page.evaluate("tf => vrcView.setTF({range: vrcView.tf.range, points: tf.points})", TF)
        page.evaluate("vrcView.settle()")
        page.click(".vrc-log")
        page.locator(".vrc-view").screenshot(path=out)
        browser.close()
    print("wrote", out)


if __name__ == "__main__":
    main()
