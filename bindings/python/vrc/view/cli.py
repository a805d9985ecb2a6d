"""The vrc-view command line."""

import argparse
import sys

import vrc

from .session import RAW_TYPES, Session, load_volume


def _triple(text, kind, what):
    try:
        parts = [kind(p) for p in text.replace("x", ",").split(",")]
    except ValueError:
        parts = []
    if len(parts) != 3:
        raise argparse.ArgumentTypeError("%s takes three numbers X,Y,Z, not %r" % (what, text))
    return parts


def parser():
    p = argparse.ArgumentParser(
        prog="vrc-view",
        description="A local web page to edit a volume's transfer function: vrc composites its "
                    "ray-sample cache on every edit. Without VOLUME it shows a Shepp-Logan phantom.")
    p.add_argument("volume", nargs="?", help="NRRD (.nrrd/.nhdr), MetaImage (.mha/.mhd) or raw file")
    p.add_argument("--type", dest="raw_type", choices=RAW_TYPES, help="raw files: the voxel type")
    p.add_argument("--dims", type=lambda s: _triple(s, int, "--dims"), help="raw files: X,Y,Z")
    p.add_argument("--spacing", type=lambda s: _triple(s, float, "--spacing"),
                   help="X,Y,Z voxel spacing (overrides the file's)")
    p.add_argument("--endian", choices=("little", "big"), help="raw files: byte order")
    p.add_argument("--header-bytes", type=int, default=0, help="raw files: bytes to skip")
    p.add_argument("--size", type=int, default=512, help="image side in pixels (default 512)")
    p.add_argument("--coarse", type=int, default=4,
                   help="the drag cache is SIZE/COARSE pixels a side (default 4)")
    p.add_argument("--coarse-step", type=float, default=2.0,
                   help="the drag cache's sample distance in voxels (default 2; the full cache's is 1)")
    p.add_argument("--tf-drag", choices=("grid", "full"), default="grid",
                   help="frames while a TF point is dragged: every COARSE-th ray of the full view, "
                        "a tenth of the time (default), or every ray; the release is always full")
    p.add_argument("--azimuth", type=float, default=30.0, help="first view: degrees about +z (default 30)")
    p.add_argument("--elevation", type=float, default=20.0, help="first view: degrees above (default 20)")
    p.add_argument("--zoom", type=float, default=1.0, help="1 fits the volume (default)")
    p.add_argument("--roll", type=float, default=0.0,
                   help="turn the camera about its view (180 for volumes stored upside down)")
    p.add_argument("--air", type=float, default=None,
                   help="densities at or below A (a fraction of the window, as in 'vrc build') are air and "
                        "not cached: faster frames, and the TF there shows nothing (default 0)")
    p.add_argument("--storage", choices=("preshade", "reflection_cube", "none"), default="preshade",
                   help="cache storage; reflection_cube adds a light control that needs no rebuild")
    p.add_argument("--threads", type=int, default=None, help="worker threads (default: one per CPU this process may run on)")
    p.add_argument("--host", default="127.0.0.1", help="address to bind (default 127.0.0.1)")
    p.add_argument("--port", type=int, default=0, help="port (default: a random free one)")
    p.add_argument("--open", action="store_true", help="open the page in the web browser")
    return p


def main(argv=None):
    args = parser().parse_args(argv)
    try:
        volume = load_volume(args.volume, raw_type=args.raw_type, raw_dims=args.dims,
                             spacing=args.spacing, raw_endian=args.endian,
                             raw_header_bytes=args.header_bytes)
        session = Session(volume, size=args.size, coarse_factor=args.coarse, storage=args.storage,
                          threads=args.threads, tf_drag=args.tf_drag, coarse_step=args.coarse_step,
                          air_threshold=args.air,
                          view={"azimuth": args.azimuth, "elevation": args.elevation, "zoom": args.zoom,
                                "roll": args.roll})
    except (vrc.VrcError, ValueError, TypeError) as e:
        print("vrc-view: %s" % e, file=sys.stderr)
        return 2
    try:
        from .server import serve
    except ImportError as e:
        print("vrc-view: needs aiohttp (pip install 'vrc[view]'): %s" % e, file=sys.stderr)
        return 2
    print("vrc view: %s, window %g..%g" % (args.volume or "Shepp-Logan phantom", *session.window), flush=True)
    serve(session, host=args.host, port=args.port, open_browser=args.open)
    return 0
