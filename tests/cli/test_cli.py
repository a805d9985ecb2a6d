#!/usr/bin/env python3
"""End-to-end tests of the `vrc` command line (meson suite 'cli').

usage: test_cli.py VRC [--exr] [--json] [--xml] [--zlib] [--bzip2] [--no-png] [--data]

Runs every subcommand on small volumes written here (a raw u8 volume, a
head phantom as NRRD and MetaImage) in a temporary folder: build ->
composite (PNG and EXR, several TFs) -> info on each file -> render (the
same bytes as composite) -> export-deep, the demo, and the exit codes
(0 ok, 1 vrc error, 2 usage, 3 I/O). --data: only the same on the CT
head of VRC_DATA_DIR (exit 77, skipped, when it is absent).
Exit 0 when every check passes, 1 otherwise, 77 (skip) without PNG.
"""
import bz2
import gzip
import math
import json
import os
import pty
import re
import struct
import subprocess
import sys
import tempfile
import threading
import zlib

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
EXR_MAGIC = b"\x76\x2f\x31\x01"  # 20000630 little-endian
CACHE_MAGIC = b"\x89VRC\r\n\x1a\n"

args = sys.argv[1:]
if not args:
    sys.exit(__doc__)
VRC = args[0]
HAVE_EXR = "--exr" in args
HAVE_JSON = "--json" in args
HAVE_ZLIB = "--zlib" in args
HAVE_XML = "--xml" in args
HAVE_BZIP2 = "--bzip2" in args
if "--no-png" in args:
    print("SKIP: this build has no PNG writer (libpng); the CLI tests need it")
    sys.exit(77)

checks = 0
failures = []


def check(cond, what):
    global checks
    checks += 1
    if not cond:
        failures.append(what)
        print("FAIL:", what)
    return cond


def vrc(*argv, code=0, what=None):
    """Run vrc; check its exit code; return (stdout, stderr)."""
    p = subprocess.run([VRC] + [str(a) for a in argv], capture_output=True, text=True, timeout=240)
    label = what or " ".join(str(a) for a in argv)
    if not check(p.returncode == code, "exit %d (want %d): vrc %s\n%s%s" % (p.returncode, code, label, p.stdout, p.stderr)):
        pass
    return p.stdout, p.stderr


def read(path):
    with open(path, "rb") as f:
        return f.read()


def is_png(path):
    return os.path.exists(path) and read(path)[:8] == PNG_MAGIC


def is_exr(path):
    return os.path.exists(path) and read(path)[:4] == EXR_MAGIC


# --- inputs ---------------------------------------------------------------

def raw_volume(dims):
    """A ball of soft tissue (~80) with a dense shell (~200) and a hot core."""
    nx, ny, nz = dims
    out = bytearray()
    for z in range(nz):
        for y in range(ny):
            for x in range(nx):
                dx, dy, dz = (x - nx / 2) / (nx / 2), (y - ny / 2) / (ny / 2), (z - nz / 2) / (nz / 2)
                r = (dx * dx + dy * dy + dz * dz) ** 0.5
                v = 0
                if r < 0.9:
                    v = 80 + (x * 7 + y * 3 + z) % 20
                if 0.6 < r < 0.75:
                    v = 200 + (x + y) % 40
                if r < 0.2:
                    v = 255
                out.append(v)
    return bytes(out)


def head_phantom(n, scale):
    """A small Shepp-Logan-like head: skin 0.3, skull 1.0, brain 0.45,
    ventricles 0.2, in voxel units value * scale."""
    ellipsoids = [  # centre, radii, value (later ones overwrite)
        ((0, 0, 0), (0.70, 0.90, 0.92), 0.3),
        ((0, 0, 0), (0.64, 0.84, 0.86), 1.0),
        ((0, 0, 0), (0.58, 0.78, 0.80), 0.45),
        ((-0.2, 0.1, 0), (0.10, 0.25, 0.30), 0.2),
        ((0.2, 0.1, 0), (0.10, 0.25, 0.30), 0.2),
    ]
    vals = []
    for z in range(n):
        for y in range(n):
            for x in range(n):
                p = [(2 * c + 1) / n - 1 for c in (x, y, z)]
                v = 0.0
                for c, r, val in ellipsoids:
                    if sum(((p[a] - c[a]) / r[a]) ** 2 for a in range(3)) <= 1:
                        v = val
                vals.append(int(round(v * scale)))
    return vals


def write(path, data, mode="w"):
    with open(path, mode) as f:
        f.write(data)
    return path


def info_values(out):
    m = re.search(r"values\s+min (\S+), max (\S+)", out)
    return (float(m.group(1)), float(m.group(2))) if m else None


def info_histogram(out):
    return [float(x) for x in re.findall(r"\|\s*([\d.]+)%", out)]


def expected_histogram(values, lo, hi, nbins=16):
    """The share of voxels per bin of voxel values over min..max, and the
    share below density 0.02 of the window lo..hi."""
    bins = [0] * nbins
    near = 0
    vmin, vmax = min(values), max(values)
    width = (vmax - vmin) / nbins if vmax > vmin else 1.0
    for v in values:
        d = min(1.0, max(0.0, (v - lo) / (hi - lo)))
        near += d < 0.02
        bins[min(nbins - 1, int((v - vmin) / width))] += 1
    n = len(values)
    return [100.0 * b / n for b in bins], 100.0 * near / n


def percentile(values, fraction):
    """The smallest value with at least ceil(fraction * n) values at or below it."""
    s = sorted(values)
    return s[max(1, math.ceil(fraction * len(s))) - 1]


def info_percentiles(out):
    m = re.search(r"percentiles\s+1st (\S+), 50th (\S+), 99th (\S+)", out)
    return tuple(float(x) for x in m.groups()) if m else None


def run_tty(argv):
    """Run vrc with stderr on a pseudo-terminal; return what it wrote there."""
    master, slave = pty.openpty()
    p = subprocess.Popen([VRC] + argv, stdout=subprocess.DEVNULL, stderr=slave)
    os.close(slave)
    chunks = []

    def reader():
        while True:
            try:
                b = os.read(master, 4096)
            except OSError:
                break
            if not b:
                break
            chunks.append(b)

    t = threading.Thread(target=reader)
    t.start()
    code = p.wait(timeout=240)
    t.join(timeout=10)
    os.close(master)
    return code, b"".join(chunks).decode("utf-8", "replace")


# --- the tests ------------------------------------------------------------

def test_top_level(tmp):
    out, _ = vrc("--help")
    for cmd in ("demo", "info", "build", "composite", "render", "export-deep", "bench"):
        check(re.search(r"^\s+%s\s" % re.escape(cmd), out, re.M), "vrc --help lists %s" % cmd)
        o, _ = vrc(cmd, "--help")
        check(o.startswith("usage: vrc " + cmd), "vrc %s --help prints its usage" % cmd)
    vrc(code=2, what="(no arguments)")
    vrc("frobnicate", code=2)


def test_raw_workflow(tmp):
    dims = (40, 36, 32)
    vol = write(os.path.join(tmp, "ball.raw"), raw_volume(dims), "wb")
    rawf = ["--dims", "%d,%d,%d" % dims, "--type", "u8", "--spacing", "1,1,1.5"]
    view = ["--size", "96x80", "--azimuth", "25", "--elevation", "10"]
    cache = os.path.join(tmp, "ball.vrcc")

    # TFs relative to the window: text files, preset, inline; vrc and ParaView JSON when built
    # with cJSON (TFs in voxel values: test_tf_units)
    tfs = [
        write(os.path.join(tmp, "soft.txt"), "# soft tissue\n0:0,0,0,0\n0.3:0.9,0.6,0.5,0\n0.35:0.9,0.6,0.5,0.2\n0.4:0.9,0.6,0.5,0\n1:1,1,1,0\n"),
        write(os.path.join(tmp, "shell.txt"), "0:0.8,0.8,0.7,0; 0.7:0.94,0.94,0.79,0; 0.8:0.96,0.96,0.82,0.6; 1:1,1,1,0.9\n"),
        "hot",
        "0:0,0,0,0; 0.3:0.2,0.5,1,0.05; 1:1,1,1,0.8",
    ]
    if HAVE_JSON:
        tfs.append(write(os.path.join(tmp, "skin.json"), '{"vrc_tf": 1, "range": [0, 255], "color": [[0, 0.9, 0.6, 0.5], [255, 1, 0.9, 0.8]], "opacity": [[0, 0], [60, 0], [80, 0.3], [120, 0.3], [140, 0]]}'))
        tfs.append(write(os.path.join(tmp, "pv.json"), '[{"Name": "warm", "RGBPoints": [0, 0, 0, 0.5, 128, 1, 0.5, 0, 255, 1, 1, 1], "Points": [0, 0, 0.5, 0, 180, 0, 0.5, 0, 255, 0.9, 0.5, 0]}]'))
    else:
        print("note: no cJSON in this build: JSON TF files left out")

    out, _ = vrc("build", vol, *rawf, *view, "--air", "0.05", "-o", cache)
    check(read(cache)[:8] == CACHE_MAGIC, "build writes a cache file")
    m = re.search(r"(\d+) samples, ([\d.]+) bytes/sample, build [\d.]+ ms, file (\d+) bytes", out)
    check(m and int(m.group(3)) == os.path.getsize(cache), "build prints samples, bytes/sample, file size: " + out)
    samples = int(m.group(1)) if m else -1
    check(samples > 0, "the cache holds samples")

    # composite: several TFs, PNG and EXR, from one load
    outs, argv = [], []
    for k, tf in enumerate(tfs):
        ext = ".exr" if (HAVE_EXR and k % 2) else ".png"
        outs.append(os.path.join(tmp, "c%d%s" % (k, ext)))
        argv += ["--tf", tf, "-o", outs[-1]]
    out, _ = vrc("composite", cache, *argv)
    check(out.count("loaded in") == 1, "composite loads the cache once")
    check(len(re.findall(r"composite [\d.]+ ms", out)) == len(tfs), "composite prints one time per image")
    for o in outs:
        check(is_exr(o) if o.endswith(".exr") else is_png(o), "composite wrote a valid %s" % o)

    # render with the same settings: the same bytes
    routs, argv = [], []
    for k, tf in enumerate(tfs):
        routs.append(outs[k].replace("c%d." % k, "r%d." % k))
        argv += ["--tf", tf, "-o", routs[-1]]
    vrc("render", vol, *rawf, *view, "--air", "0.05", *argv)
    for a, b in zip(outs, routs):
        check(os.path.exists(b) and read(a) == read(b), "render %s equals composite %s" % (b, a))

    # two TFs: composite == render, and mixing changes the image
    for mix in ("post", "sum", "max"):
        extra = ["--mix-weight", "0.3"] if mix == "post" else []
        a, b = os.path.join(tmp, "m-%s-c.png" % mix), os.path.join(tmp, "m-%s-r.png" % mix)
        vrc("composite", cache, "--tf", tfs[0], "--tf2", tfs[1], "--mix", mix, *extra, "-o", a)
        vrc("render", vol, *rawf, *view, "--air", "0.05", "--tf", tfs[0], "--tf2", tfs[1], "--mix", mix, *extra, "-o", b)
        check(is_png(a) and os.path.exists(b) and read(a) == read(b), "mix %s: composite equals render" % mix)
        check(is_png(a) and read(a) != read(outs[0]), "mix %s differs from the first TF alone" % mix)
    # background and termination
    a, b = os.path.join(tmp, "bg-c.png"), os.path.join(tmp, "bg-r.png")
    vrc("composite", cache, "--tf", tfs[0], "--background", "0.1,0.2,0.3", "--termination", "0.9", "-o", a)
    vrc("render", vol, *rawf, *view, "--air", "0.05", "--tf", tfs[0], "--background", "0.1,0.2,0.3", "--termination", "0.9", "-o", b)
    check(is_png(a) and os.path.exists(b) and read(a) == read(b) and read(a) != read(outs[0]), "background: composite equals render")

    # other storage kinds and encodings: build -> composite == render
    for flags in (["--storage", "none"], ["--storage", "cube", "--cube-res", "16"], ["--encoding", "packed"],
                  ["--lazy"], ["--step", "0.5", "--light", "1,0,1", "--ambient", "0.1", "--specular", "0.6"]):
        name = "-".join(f.strip("-").replace(",", "") for f in flags)
        c2, a, b = (os.path.join(tmp, "k-%s%s" % (name, e)) for e in (".vrcc", "-c.png", "-r.png"))
        vrc("build", vol, *rawf, *view, *flags, "-o", c2)
        vrc("composite", c2, "--tf", tfs[1], "-o", a)
        vrc("render", vol, *rawf, *view, *flags, "--tf", tfs[1], "-o", b)
        check(is_png(a) and os.path.exists(b) and read(a) == read(b), "%s: composite equals render" % " ".join(flags))
        out, _ = vrc("info", c2)
        want = {"none": "none", "cube": "cube"}.get(flags[1] if flags[0] == "--storage" else "", "preshade")
        check(re.search(r"storage\s+%s" % want, out), "info shows storage %s: %s" % (want, out))
        if "--encoding" in flags:
            check(re.search(r"encoding\s+packed", out), "info shows encoding packed")
        if "--lazy" in flags:
            check("lazy" in out, "info shows lazy shading")
    # a new light on a cube cache changes the image; on a preshade cache it is ignored with a note
    c2 = os.path.join(tmp, "k-storage-cube-cube-res-16.vrcc")
    a = os.path.join(tmp, "light.png")
    vrc("composite", c2, "--tf", tfs[1], "--light", "0,1,0", "-o", a)
    check(is_png(a) and read(a) != read(os.path.join(tmp, "k-storage-cube-cube-res-16-c.png")), "cube: --light changes the image")
    _, err = vrc("composite", cache, "--tf", tfs[1], "--light", "0,1,0", "-o", a)
    check("ignored" in err, "preshade: --light is ignored with a note")

    # info on each file
    out, _ = vrc("info", vol, *rawf)
    vals = list(raw_volume(dims))
    check("dims      40 x 36 x 32" in out and "spacing   1, 1, 1.5" in out, "info shows dims and spacing")
    check(info_values(out) == (min(vals), max(vals)), "info shows min and max: %r" % (info_values(out),))
    hist, near = expected_histogram(vals, 0, 255)
    got = info_histogram(out)
    check(len(got) == 16 and all(abs(g - e) <= 0.051 for g, e in zip(got, hist)), "info histogram %s == %s" % (got, hist))
    check(info_percentiles(out) == tuple(percentile(vals, f) for f in (0.01, 0.5, 0.99)),
          "info percentiles %r" % (info_percentiles(out),))
    out, _ = vrc("info", vol, *rawf, "--bins", "5")
    hist, _ = expected_histogram(vals, 0, 255, 5)
    got = info_histogram(out)
    check(len(got) == 5 and all(abs(g - e) <= 0.051 for g, e in zip(got, hist)), "info --bins 5: %s == %s" % (got, hist))
    vrc("info", vol, *rawf, "--bins", "0", code=2)
    # --window auto: the 1st and 99th percentiles
    out, _ = vrc("info", vol, *rawf, "--window", "auto")
    check("window    %g .. %g" % (percentile(vals, 0.01), percentile(vals, 0.99)) in out, "--window auto: " + out)
    check("near zero %.1f%%" % near in out, "info near-zero share %.1f%%" % near)
    out, _ = vrc("info", cache)
    check("ray-sample cache" in out and "96 x 80" in out and "samples   %d " % samples in out and "bytes/sample" in out,
          "info on the cache: " + out)
    for tf in tfs:
        if os.path.exists(tf):
            out, _ = vrc("info", tf)
            check("transfer function, 256 entries" in out and "opacity" in out, "info on %s: %s" % (tf, out))
    # a preset and inline points, as --tf takes them
    out, _ = vrc("info", "bone")
    check(out.startswith("bone: transfer function, 256 entries"), "info on the preset 'bone': " + out)
    out, _ = vrc("info", "0:0,0,0,0; 1:1,1,1,0.5")
    check("transfer function, 256 entries" in out and "opacity   max 0.500" in out, "info on inline points: " + out)
    out, _ = vrc("info", "skin", "--volume", vol, *rawf)
    check("tf skin: relative domain" in out, "info on a preset with --volume: " + out)
    _, err = vrc("info", os.path.join(tmp, "no-such-volume.nrrd"), code=3)
    check("no-such-volume.nrrd" in err, "info on a missing file names it: " + err)
    _, err = vrc("info", outs[0], code=1)
    check("PNG image" in err and outs[0] in err, "info names a PNG as not ours")

    # export-deep
    deep = os.path.join(tmp, "deep.exr")
    if HAVE_EXR:
        out, _ = vrc("export-deep", cache, "--tf", tfs[0], "-o", deep)
        check(is_exr(deep) and b"deepscanline" in read(deep)[:4096], "export-deep writes a deep EXR")
        _, err = vrc("export-deep", cache, "--tf", tfs[0], "-o", os.path.join(tmp, "deep.png"), code=2)
        check("deep.png' must end in .exr" in err, "export-deep names an output that is not .exr: " + err)
    else:
        _, err = vrc("export-deep", cache, "--tf", tfs[0], "-o", deep, code=1)
        check("VRC_EUNSUPPORTED" in err, "export-deep without OpenEXR says unsupported")
        print("note: no OpenEXR in this build: EXR outputs left out")

    # progress bar: on a terminal only
    code, tty = run_tty(["build", vol] + rawf + view + ["-o", os.path.join(tmp, "tty.vrcc")])
    check(code == 0 and "building [" in tty and "100%" in tty, "build draws a progress bar on a terminal")
    _, err = vrc("build", vol, *rawf, *view, "-o", os.path.join(tmp, "notty.vrcc"))
    check("building [" not in err, "no progress bar when stderr is not a terminal")

    # exit codes
    png = os.path.join(tmp, "x.png")
    for argv in (["build", vol, *rawf],                                   # no -o
                 ["build", vol, *rawf, "-o", cache, "--storage", "fast"],
                 ["build", vol, "-o", cache],                              # .raw without --dims/--type
                 ["build", vol, "--type", "u8", "-o", cache],              # --type without --dims
                 ["composite", cache, "--tf", "hot", "--tf", "bone", "-o", png],
                 ["composite", cache, "--tf", "hot", "-o", os.path.join(tmp, "x.jpg")],
                 ["composite", cache, "--tf", "hot", "-o", png, "--mix", "sum"],
                 ["composite", cache, "--tf", "hot", "--tf2", "bone", "--mix", "sum", "--mix-weight", "0.2", "-o", png],
                 ["composite", cache, "--tf", "hot", "-o", png, "--frobnicate"],
                 ["composite", cache, "--tf"],
                 ["render", vol, *rawf, "--tf", "hot", "-o", png, "--zoom", "0"],
                 ["info"], ["info", cache, cache]):
        _, err = vrc(*argv, code=2)
        check("see 'vrc " in err, "usage errors point to --help: %s" % err)
    missing = os.path.join(tmp, "missing")
    for argv in (["build", missing + ".nrrd", "-o", cache],
                 ["render", missing + ".raw", *rawf, "--tf", "hot", "-o", png],
                 ["composite", missing + ".vrcc", "--tf", "hot", "-o", png],
                 ["composite", cache, "--tf", missing + ".json", "-o", png],
                 ["composite", cache, "--tf", "hot", "-o", os.path.join(missing, "x.png")],
                 ["export-deep", missing + ".vrcc", "--tf", "hot", "-o", deep],
                 ["info", missing + ".vrcc"]):
        _, err = vrc(*argv, code=3)
        check(missing in err, "I/O errors name the file: %s" % err)
    data = read(cache)
    bad = {"truncated.vrcc": data[: len(data) // 2],
           "flipped.vrcc": data[:-100] + bytes([data[-100] ^ 0xFF]) + data[-99:],
           "notacache.vrcc": b"hello, world\n" * 10}
    for name, content in bad.items():
        p = write(os.path.join(tmp, name), content, "wb")
        for cmd in (["composite", p, "--tf", "hot", "-o", png], ["info", p], ["export-deep", p, "--tf", "hot", "-o", deep]):
            _, err = vrc(*cmd, code=1)
            check(name in err and "VRC_EFORMAT" in err, "a corrupt cache is refused naming it: %s" % err)
    _, err = vrc("render", vol, "--dims", "40,36,31", "--type", "u8", "--tf", "hot", "-o", png, code=1)
    check("ball.raw" in err, "a raw size mismatch names the file: %s" % err)
    _, err = vrc("composite", cache, "--tf", "0:0,0,0,0; 1:1,1,1,2", "-o", png, code=1)
    check("outside [0, 1]" in err, "a bad inline TF says what is wrong: %s" % err)


def test_phantom_files(tmp):
    n = 40
    u16 = head_phantom(n, 1000)
    nrrd = os.path.join(tmp, "head.nrrd")
    with open(nrrd, "wb") as f:
        f.write(b"NRRD0004\ntype: uint16\ndimension: 3\nsizes: %d %d %d\nspacings: 1 1 1.25\n"
                b"encoding: raw\nendian: little\n\n" % (n, n, n))
        f.write(struct.pack("<%dH" % len(u16), *u16))
    mha = os.path.join(tmp, "head.mha")
    with open(mha, "wb") as f:
        f.write(b"ObjectType = Image\nNDims = 3\nDimSize = %d %d %d\nElementType = MET_UCHAR\n"
                b"ElementSpacing = 1 1 1.25\nBinaryData = True\nBinaryDataByteOrderMSB = False\n"
                b"ElementDataFile = LOCAL\n" % (n, n, n))
        f.write(bytes(v // 4 for v in head_phantom(n, 1020)))
    files = [nrrd, mha]
    if HAVE_ZLIB:
        gz = os.path.join(tmp, "head-gz.nrrd")
        with open(gz, "wb") as f:
            f.write(b"NRRD0004\ntype: uint16\ndimension: 3\nsizes: %d %d %d\nspacings: 1 1 1.25\n"
                    b"encoding: gzip\nendian: little\n\n" % (n, n, n))
            f.write(gzip.compress(struct.pack("<%dH" % len(u16), *u16)))
        files.append(gz)

    # u16 NRRD: the default window is the data's min..max
    out, _ = vrc("info", nrrd)
    check("dims      40 x 40 x 40" in out and "type      u16" in out and "spacing   1, 1, 1.25" in out, "info on NRRD: " + out)
    check(info_values(out) == (0, 1000) and "window    0 .. 1000" in out, "info on NRRD: values and window: " + out)
    hist, near = expected_histogram(u16, 0, 1000)
    check(all(abs(g - e) <= 0.051 for g, e in zip(info_histogram(out), hist)), "NRRD histogram")
    out, _ = vrc("info", mha)
    check("type      u8" in out and info_values(out) == (0, 255), "info on MetaImage: " + out)

    skin = "0:0,0,0,0; 0.25:0.9,0.6,0.5,0; 0.3:0.9,0.6,0.5,0.4; 0.35:0.9,0.6,0.5,0; 1:1,1,1,0"
    skull = "0:0,0,0,0; 0.8:1,1,0.9,0; 0.95:1,1,0.95,0.8; 1:1,1,1,0.9"
    view = ["--size", "64x64", "--elevation", "15", "--air", "0.1"]
    images = {}
    for vol in files:
        base = os.path.splitext(vol)[0]
        cache = base + ".vrcc"
        vrc("build", vol, *view, "-o", cache)
        outs = [base + "-skin.png", base + "-skull.png", base + "-mix.png"]
        vrc("composite", cache, "--tf", skin, "-o", outs[0], "--tf", skull, "-o", outs[1])
        vrc("composite", cache, "--tf", skin, "--tf2", skull, "--mix", "sum", "-o", outs[2])
        vrc("render", vol, *view, "--tf", skin, "-o", base + "-r.png")
        check(all(is_png(o) for o in outs) and read(outs[0]) == read(base + "-r.png"),
              "%s: composite equals render" % vol)
        check(len(set(read(o) for o in outs)) == 3, "%s: skin, skull and their mix differ" % vol)
        images[vol] = read(outs[0])
        out, _ = vrc("info", cache)
        check("64 x 64" in out, "info on %s" % cache)
    if HAVE_ZLIB:
        check(images[files[0]] == images[files[2]], "gzip NRRD renders as the raw NRRD")

    # the demo: its two-TF images and their rows in the table
    demo = os.path.join(tmp, "demo")
    out, _ = vrc("demo", "--out", demo, "--size", "64x64")
    for name in ("skin+skull-post", "skin+skull-intermix"):
        check(is_png(os.path.join(demo, "shepp-logan-%s.png" % name)), "demo writes %s" % name)
        check(re.search(r"^\s+%s\s+[\d.]+\s*$" % re.escape(name), out, re.M), "demo prints the time of %s" % name)
    check(is_png(os.path.join(demo, "montage.png")) and "wrote 12 images" in out, "demo montage: " + out[-200:])
    pair = [os.path.join(demo, "step-1-skin-%s.png" % k) for k in ("plain", "pre-integrated")]
    check(all(is_png(p) for p in pair) and read(pair[0]) != read(pair[1]),
          "demo writes the head's skin at one sample per voxel, plain and pre-integrated, and they differ")
    post, inter = (read(os.path.join(demo, "shepp-logan-skin+skull-%s.png" % k)) for k in ("post", "intermix"))
    check(post != inter, "post and intermix differ")

def read_png_rgba(path):
    """The pixels of an 8-bit RGBA PNG as written by vrc: rows of (r, g, b, a)."""
    data = read(path)
    pos, idat, w, h = 8, b"", 0, 0
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h = struct.unpack(">II", body[:8])
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw, rows, stride, prev = zlib.decompress(idat), [], w * 4, bytearray(w * 4)
    for y in range(h):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - 4] if i >= 4 else 0
            b = prev[i]
            c = prev[i - 4] if i >= 4 else 0
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + b) & 255
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append([tuple(line[4 * x:4 * x + 4]) for x in range(w)])
        prev = line
    return rows


def marked_head(world_of_index, n=36):
    """A head phantom with a red nose (anterior), a green left ear and a
    blue crown, sampled at the RAS world point of each voxel."""
    vox = bytearray(n * n * n)
    for z in range(n):
        for y in range(n):
            for x in range(n):
                r, a, s = world_of_index(x, y, z)
                v = 0
                if r * r + (a - 13) ** 2 + s * s < 16:
                    v = 130
                elif (r + 13) ** 2 + a * a + s * s < 16:
                    v = 190
                elif r * r + a * a + (s - 13) ** 2 < 16:
                    v = 250
                elif r * r + a * a + s * s < 144:
                    v = 70
                vox[x + n * (y + n * z)] = v
    return bytes(vox)


def test_orientation_and_files(tmp):
    h = 17.5
    # RAS with the first axis flipped and the other two swapped: index y runs
    # superior, index z anterior
    nrrd = os.path.join(tmp, "marked.nrrd")
    with open(nrrd, "wb") as f:
        f.write(b"NRRD0004\ntype: uchar\ndimension: 3\nsizes: 36 36 36\nencoding: raw\n"
                b"space: right-anterior-superior\nspace directions: (-1,0,0) (0,0,1) (0,1,0)\n"
                b"space origin: (17.5,-17.5,-17.5)\n\n")
        f.write(marked_head(lambda x, y, z: (h - x, z - h, y - h)))
    # the same head in LPS as MetaImage (ITK's world), identity directions
    mha = os.path.join(tmp, "marked.mha")
    with open(mha, "wb") as f:
        f.write(b"ObjectType = Image\nNDims = 3\nDimSize = 36 36 36\nElementType = MET_UCHAR\n"
                b"TransformMatrix = 1 0 0 0 1 0 0 0 1\nOffset = -17.5 -17.5 -17.5\nElementDataFile = LOCAL\n")
        f.write(marked_head(lambda x, y, z: (h - x, h - y, z - h)))  # LPS x, y are -R, -A
    tf = ("0:0.5,0.5,0.5,0; 0.2:0.5,0.5,0.5,0; 0.24:0.5,0.5,0.5,0.35; 0.31:0.5,0.5,0.5,0.35; 0.35:0.5,0.5,0.5,0;"
          "0.46:1,0,0,0; 0.48:1,0,0,0.35; 0.54:1,0,0,0.35; 0.56:1,0,0,0; 0.71:0,1,0,0; 0.73:0,1,0,0.35;"
          "0.77:0,1,0,0.35; 0.79:0,1,0,0; 0.94:0,0,1,0; 0.96:0,0,1,0.35; 1:0,0,1,0.35")

    def mark(px):
        r, g, b, a = px
        if a < 128:
            return "."
        return "n" if r > 2 * max(g, b) else "e" if g > 2 * max(r, b) else "c" if b > 2 * max(r, g) else "h"

    for vol in (nrrd, mha):
        out, _ = vrc("info", vol)
        check(("RAS" if vol == nrrd else "LPS") in out and "box centre 0, 0, 0" in out, "info orientation: " + out)
        for view, want in (("anterior", "nce.."), ("posterior", "hc..e"), ("left", "ec..n"),
                           ("superior", "c.en.")):
            png = os.path.join(tmp, "marked-%s.png" % view)
            vrc("render", vol, "--view", view, "--ortho", "--size", "48x48", "--storage", "none", "--tf", tf, "-o", png)
            rows = read_png_rgba(png)
            o = round(14.5 / (math.sqrt(3) * 35 / 48))  # 14.5 mm in pixels of the ortho view
            got = "".join(mark(rows[y][x]) for x, y in ((24, 24), (24, 24 - o), (24 + o, 24), (24, 24 + o), (24 - o, 24)))
            check(got == want, "%s --view %s: centre/up/right/down/left show %r, want %r" % (vol, view, got, want))
        # azimuth 0, elevation 0 is the anterior view
        a0 = os.path.join(tmp, "marked-az0.png")
        vrc("render", vol, "--azimuth", "0", "--elevation", "0", "--ortho", "--size", "48x48", "--storage", "none",
            "--tf", tf, "-o", a0)
        check(mark(read_png_rgba(a0)[24][24]) == "n", "%s: azimuth 0 shows the nose" % vol)
    _, err = vrc("render", nrrd, "--view", "anterior", "--azimuth", "10", "--tf", tf, "-o", "x.png", code=2)
    check("exclude" in err, "--view with --azimuth is refused: " + err)
    _, err = vrc("render", nrrd, "--view", "front", "--tf", tf, "-o", "x.png", code=2)
    check("anterior" in err, "an unknown --view names the choices: " + err)

    # real-world shapes of files: 93 slices in printf form, bzip2, a stale zraw
    vals = bytes((i * 7) % 251 for i in range(8 * 6 * 93))
    for z in range(93):
        write(os.path.join(tmp, "quarter.%d" % (z + 1)), vals[z * 48:(z + 1) * 48], "wb")
    nhdr = write(os.path.join(tmp, "quarter.nhdr"), "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 8 6 93\n"
                 "encoding: raw\ndata file: quarter.%d 1 93 1\n")
    out, _ = vrc("info", nhdr)
    check("8 x 6 x 93" in out and info_values(out) == (min(vals), max(vals)), "93-file NRRD: " + out)
    bzf = os.path.join(tmp, "bz.nrrd")
    write(bzf, b"NRRD0004\ntype: uchar\ndimension: 3\nsizes: 8 6 93\nencoding: bzip2\n\n" + bz2.compress(vals), "wb")
    if HAVE_BZIP2:
        out, err = vrc("info", bzf)
        check("8 x 6 x 93" in out and info_values(out) == (min(vals), max(vals)), "bzip2 NRRD: " + out + err)
    else:
        _, err = vrc("info", bzf, code=1)
        check("libbz2" in err, "without libbz2, bzip2 is refused saying so: " + err)
    if HAVE_ZLIB:
        write(os.path.join(tmp, "stale.zraw"), zlib.compress(vals), "wb")
        mhd = write(os.path.join(tmp, "stale.mhd"), "ObjectType = Image\nNDims = 3\nDimSize = 8 6 93\n"
                    "ElementType = MET_UCHAR\nCompressedData = True\nCompressedDataSize = 12\n"
                    "ElementDataFile = stale.zraw\n")
        out, err = vrc("info", mhd)
        check("8 x 6 x 93" in out and "warning" in err and "CompressedDataSize" in err, "stale zraw: " + out + err)
    _, err = vrc("info", write(os.path.join(tmp, "slice.nrrd"), "NRRD0004\ntype: uchar\ndimension: 2\nsizes: 2 2\n"
                                "encoding: raw\n\nabcd"), code=1)
    check("2-D image" in err and "dimension 3" in err, "a 2-D NRRD says what works: " + err)


# --- TFs in the units of the data -------------------------------------------

HU_POINTS = [(-1024, 0, 0, 0, 0), (176, 0.6, 0.2, 0.2, 0), (496, 1, 0.8, 0.6, 0.8), (3072, 1, 1, 1, 0.8)]


def hu_phantom(n):
    """int16 CT values: air -1000, fat -100 around soft tissue 40, a bone shell 700."""
    out = bytearray()
    c = (n - 1) / 2.0
    for z in range(n):
        for y in range(n):
            for x in range(n):
                r = ((x - c) ** 2 + (y - c) ** 2 + (z - c) ** 2) ** 0.5
                box = lambda a: all(a <= q < n - a for q in (x, y, z))
                v = 700 if n * 0.15 <= r < n * 0.23 else 40 if box(n // 7) else -100 if box(n // 12) else -1000
                out += struct.pack("<h", v)
    return out


def hu_tf_files(tmp):
    """One bone-like TF in five formats; x multiples of 16 so Voreen's keys are exact."""
    op = " ".join("%g %g" % (p[0], p[4]) for p in HU_POINTS)
    co = " ".join("%g %g %g %g" % p[:4] for p in HU_POINTS)
    vp = write(os.path.join(tmp, "bone.vp"), "1\n1\n0.9\n0.1\n0.2\n10\n8 %s\n4 0 1 255 1\n16 %s\n" % (op, co))
    xml = write(os.path.join(tmp, "presets.xml"),
                '<?xml version="1.0" encoding="utf-8"?>\n<MRML>\n'
                '  <VolumeProperty name="Lungs" scalarOpacity="4 -1024 0.3 -500 0" colorTransfer="4 -1024 1 0.5 0.5"/>\n'
                '  <VolumeProperty name="CT-Bone-Test" shade="1" scalarOpacity="8 %s" gradientOpacity="4 0 1 255 1"'
                ' colorTransfer="16 %s"/>\n</MRML>\n' % (op, co))
    pts = lambda fn: ", ".join(fn(p) for p in HU_POINTS)
    vpj = write(os.path.join(tmp, "bone.vp.json"),
                '{"@schema": "volume-property-schema-v1.0.0.json#", "volumeProperties": [{"components": [{'
                '"rgbTransferFunction": {"points": [%s]}, "scalarOpacity": {"points": [%s]}}]}]}'
                % (pts(lambda p: '{"x": %g, "color": [%g, %g, %g], "midpoint": 0.5, "sharpness": 0}' % p[:4]),
                   pts(lambda p: '{"x": %g, "y": %g, "midpoint": 0.5, "sharpness": 0}' % (p[0], p[4]))))
    pv = write(os.path.join(tmp, "bone-pv.json"),
               '[{"Name": "Grey", "RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1]}, {"Name": "Bone HU", "AbsoluteRange": true,'
               ' "RGBPoints": [%s], "Points": [%s]}]' % (pts(lambda p: "%g, %g, %g, %g" % p[:4]),
                                                         pts(lambda p: "%g, %g, 0.5, 0" % (p[0], p[4]))))
    keys = "".join('<key type="TransFuncMappingKey"><intensity value="%r" /><split value="false" />'
                   '<colorL r="%d" g="%d" b="%d" a="%d" /></key>\n'
                   % (((p[0] + 1024) / 4096.0,) + tuple(int(c * 255 + 0.5) for c in p[1:])) for p in HU_POINTS)
    tfi = write(os.path.join(tmp, "bone.tfi"),
                '<?xml version="1.0" ?>\n<VoreenData version="1">\n<TransFuncIntensity type="TransFuncIntensity">\n'
                '<Keys>\n%s</Keys>\n<domain x="-1024" y="3072" />\n</TransFuncIntensity>\n</VoreenData>\n' % keys)
    return vp, xml, vpj, pv, tfi


def test_tf_units(tmp):
    n = 40
    vol = os.path.join(tmp, "hu.nrrd")
    write(vol, b"NRRD0004\ntype: int16\ndimension: 3\nsizes: %d %d %d\nspacings: 1 1 1\nendian: little\n"
               b"encoding: raw\n\n" % (n, n, n) + bytes(hu_phantom(n)), "wb")
    view = ["--size", "48x48", "--ortho", "--azimuth", "0", "--elevation", "0", "--zoom", "1.6"]
    vp, xml, vpj, pv, tfi = hu_tf_files(tmp)
    specs = [vp] + ([xml + "#CT-Bone-Test"] if HAVE_XML else []) + ([vpj, pv + "#Bone HU"] if HAVE_JSON else []) \
        + ([tfi] if HAVE_XML else [])
    argv, outs = [], []
    for k, spec in enumerate(specs):
        outs.append(os.path.join(tmp, "hu%d.png" % k))
        argv += ["--tf", spec, "-o", outs[-1]]
    out, _ = vrc("render", vol, *view, *argv)
    for spec in specs:
        check("tf %s: voxel domain -1024..3072; volume window -1000..700 (16 bits); covers levels 0..65535 (100%%)" % spec
              in out, "render says how %s lands on the volume: %s" % (spec, out))
    for k in range(1, len(outs)):
        check(is_png(outs[k]) and read(outs[k]) == read(outs[0]), "%s renders the image of %s" % (specs[k], specs[0]))
    if HAVE_XML:
        # --tf-name says what FILE#NAME says; a name not there lists the names that are
        a = os.path.join(tmp, "hu-name.png")
        vrc("render", vol, *view, "--tf", xml, "--tf-name", "CT-Bone-Test", "-o", a)
        check(is_png(a) and read(a) == read(outs[0]), "--tf-name picks the preset FILE#NAME picks")
        _, err = vrc("render", vol, *view, "--tf", xml, "--tf-name", "CT-Bone", "-o", a, code=1)
        check('no preset named "CT-Bone"' in err and '"Lungs", "CT-Bone-Test"' in err, "a missing preset lists the names: " + err)
        _, err = vrc("info", write(os.path.join(tmp, "other.xml"), "<Volume/>\n"), code=1)
        check("tried" in err and "MRML" in err, "XML detection says what it tried: " + err)
    if HAVE_JSON:
        _, err = vrc("info", write(os.path.join(tmp, "other.json"), '{"colors": []}'), code=1)
        check("tried" in err and "volumeProperties" in err, "JSON detection says what it tried: " + err)
    # --tf-range places any TF in voxel values
    out, _ = vrc("render", vol, *view, "--tf", "bone", "--tf-range", "-1000,1000", "-o", os.path.join(tmp, "hu-r.png"))
    check("tf bone: voxel domain -1000..1000; volume window -1000..700 (16 bits); covers levels 0..65535 (100%)" in out,
          "--tf-range sets the domain: " + out)
    out, _ = vrc("render", vol, *view, "--tf", "bone", "-o", os.path.join(tmp, "hu-rel.png"))
    check("tf bone: relative domain (spans the window); volume window -1000..700" in out, "a preset is relative: " + out)
    vrc("render", vol, *view, "--tf", "bone", "--tf-range", "5,5", "-o", os.path.join(tmp, "x.png"), code=2)
    # info TF --volume: the domain and the levels it covers
    out, _ = vrc("info", vp, "--volume", vol)
    check("domain    voxel values -1024 .. 3072" in out and "(16 bits); covers levels 0..65535 (100%)" in out, "info TF --volume: " + out)
    out, _ = vrc("info", vp, "--tf-range", "-1000,-150", "--volume", vol)
    check("covers levels 0..32767 (50%)" in out, "info shows the levels a narrow domain covers: " + out)
    # no --tf: a grey ramp over the data range, said on stderr
    a = os.path.join(tmp, "hu-default.png")
    out, err = vrc("render", vol, *view, "-o", a)
    check(is_png(a) and "grey ramp over the data range -1000..700" in err, "render without --tf: " + err)
    cache = os.path.join(tmp, "hu.vrcc")
    vrc("build", vol, *view, "-o", cache)
    b = os.path.join(tmp, "hu-default-c.png")
    _, err = vrc("composite", cache, "-o", b)
    check(is_png(b) and "grey ramp over the cache's window" in err, "composite without --tf: " + err)
    # A saved cache knows its window: a voxel TF composites as render places it
    c, r = os.path.join(tmp, "hu-c.png"), os.path.join(tmp, "hu-r.png")
    out, _ = vrc("composite", cache, "--tf", vp, "-o", c)
    check("voxel domain" in out and "volume window -1000..700" in out, "composite says how the TF lands: " + out)
    vrc("render", vol, *view, "--tf", vp, "-o", r)
    check(read(c) == read(r), "composite of a saved cache == render for a voxel TF")


def test_ct_head(tmp):
    data = os.environ.get("VRC_DATA_DIR", "")
    head = os.path.join(data, "cthead_256x256x99_uint8.raw")
    if not data or not os.path.exists(head):
        print("SKIP (no data): %s not found (set VRC_DATA_DIR to ../shared/data)" % head)
        sys.exit(77)
    rawf = ["--dims", "256,256,99", "--type", "u8", "--spacing", "1,1,2"]
    view = ["--size", "128x128", "--air", "0.15"]
    cache = os.path.join(tmp, "cthead.vrcc")
    vrc("build", head, *rawf, *view, "-o", cache)
    a, b, c = (os.path.join(tmp, "ct-%s.png" % k) for k in ("skin", "bone", "skin-r"))
    out, _ = vrc("composite", cache, "--tf", "skin", "-o", a, "--tf", "bone", "-o", b)
    vrc("render", head, *rawf, *view, "--tf", "skin", "-o", c)
    check(is_png(a) and is_png(b) and read(a) == read(c) and read(a) != read(b), "CT head: composite equals render")
    out, _ = vrc("info", head, *rawf)
    check(info_values(out) == (0, 255) and "256 x 256 x 99" in out, "CT head info")
    check(sum(info_histogram(out)) > 99.5, "CT head histogram sums to 100%")


def test_limits_and_special_files(tmp):
    """Issue 9: --max-bytes refuses a build early (the 16384^2 x step 1/64
    case in under a second), --max-voxels refuses a volume before reading
    it, and a FIFO given as a volume, TF or cache fails at once."""
    import time
    dims = (24, 20, 16)
    vol = write(os.path.join(tmp, "lim.raw"), raw_volume(dims), "wb")
    rawf = ["--dims", "%d,%d,%d" % dims, "--type", "u8"]
    cache = os.path.join(tmp, "lim.vrcc")
    t = time.monotonic()
    _, err = vrc("build", vol, *rawf, "--size", "16384x16384", "--step", "0.015625", "-o", cache, code=1)
    # 0.3 s here; the bound leaves room for sanitizer builds on a loaded machine
    check(time.monotonic() - t < 5.0, "the 16384^2 step 1/64 build is refused at once")
    check("estimated" in err and "max_bytes = 8589934592" in err, "the refusal gives the estimate and the limit: " + err)
    _, err = vrc("build", vol, *rawf, "--size", "64x64", "--max-bytes", "4K", "-o", cache, code=1)
    check("max_bytes = 4096" in err, "--max-bytes 4K is the limit: " + err)
    vrc("build", vol, *rawf, "--size", "64x64", "--max-bytes", "1G", "-o", cache)
    vrc("build", vol, *rawf, "--size", "64x64", "--max-bytes", "0", "-o", cache, code=2)
    _, err = vrc("info", vol, *rawf, "--max-voxels", "1000", code=1)
    check("exceed the limit of 1000" in err, "--max-voxels is the load limit: " + err)
    vrc("info", vol, *rawf, "--max-voxels", "1M")
    fifo = os.path.join(tmp, "pipe.nrrd")
    os.mkfifo(fifo)
    for argv in (["info", fifo], ["build", fifo, "-o", cache], ["composite", fifo, "--tf", "hot", "-o", cache + ".png"]):
        t = time.monotonic()
        _, err = vrc(*argv, code=3)
        check(time.monotonic() - t < 3.0 and "regular file" in err, "a FIFO fails at once: vrc %s: %s" % (argv[0], err))
    os.unlink(fifo)

    # a cache written to stdout: the stream holds the cache alone, the summary goes to stderr
    p = subprocess.run([VRC, "build", vol, *rawf, "--size", "32x32", "-o", "/dev/stdout"], capture_output=True, timeout=60)
    check(p.returncode == 0 and p.stdout[:8] == CACHE_MAGIC, "build -o /dev/stdout writes the cache to the stream")
    vrc("build", vol, *rawf, "--size", "32x32", "-o", cache)
    streamed = write(os.path.join(tmp, "streamed.vrcc"), p.stdout, "wb")
    out, _ = vrc("info", streamed)
    check(len(p.stdout) == os.path.getsize(cache) and "ray-sample cache" in out,
          "the stream holds the cache and nothing after it (%d against %d bytes): %s"
          % (len(p.stdout), os.path.getsize(cache), out))
    check(b"written to a pipe" in p.stderr, "the summary names the pipe, on stderr: %r" % p.stderr)
    out, _ = vrc("build", vol, *rawf, "--size", "32x32", "-o", "/dev/null")
    check("written to a character device" in out and "file 0 bytes" not in out,
          "-o /dev/null is not reported as a file of 0 bytes: " + out)
    # a cache of no samples is built, with a note that says why its images are empty
    out, err = vrc("build", vol, *rawf, "--size", "32x32", "--air", "0.9999", "-o", cache)
    check(" 0 samples" in out and "holds no samples" in err, "an empty cache comes with a note: " + out + err)
    _, err = vrc("build", vol, *rawf, "--size", "32x32", "-o", cache)
    check("holds no samples" not in err, "no note when the cache holds samples: " + err)


def vrc_timed(*argv, code, within=5.0):
    """Run vrc with a time limit (a hang is a failure, not a stuck suite);
    check its exit code; return stderr."""
    label = " ".join(str(a) for a in argv)
    try:
        p = subprocess.run([VRC] + [str(a) for a in argv], capture_output=True, text=True, timeout=within)
    except subprocess.TimeoutExpired:
        check(False, "vrc %s did not finish within %g s" % (label, within))
        return ""
    check(p.returncode == code, "exit %d (want %d): vrc %s\n%s%s" % (p.returncode, code, label, p.stdout, p.stderr))
    return p.stderr


def test_hostile_inputs(tmp):
    """Hostile paths and files given to the CLI's own readers (not libvrc's):
    --gradient-opacity FILE never waits on a FIFO and refuses what is not a
    regular file, and reads a points file whole."""
    dims = (12, 10, 8)
    vol = write(os.path.join(tmp, "hostile.raw"), raw_volume(dims), "wb")
    cache = os.path.join(tmp, "hostile.vrcc")
    vrc("build", vol, "--dims", "%d,%d,%d" % dims, "--type", "u8", "--size", "16x16", "--gradient-magnitude",
        "-o", cache)
    out = os.path.join(tmp, "hostile.png")
    fifo = os.path.join(tmp, "gop.fifo")
    os.mkfifo(fifo)
    for spec in (fifo, tmp, "/dev/zero"):
        err = vrc_timed("composite", cache, "--tf", "hot", "--gradient-opacity", spec, "-o", out, code=3)
        check("not a regular file" in err and spec in err, "--gradient-opacity %s is refused: %s" % (spec, err))
    os.unlink(fifo)
    # a points file longer than 64 KiB (3001 points, within the 4096 allowed)
    # is read whole: it was cut at 64 KiB and then misread as a TF's text form
    long_pts = os.path.join(tmp, "gop_long.txt")
    write(long_pts, "; ".join("%.15f:%.15f" % (k / 4000, 0.5) for k in range(3001)) + "\n")
    check(os.path.getsize(long_pts) > 65536, "the points file is longer than 64 KiB")
    vrc_timed("composite", cache, "--tf", "hot", "--gradient-opacity", long_pts, "-o", out, code=0, within=60)
    # malformed points with an out-of-range number are malformed points (exit 2), not a
    # file that "cannot open" for strtod's ERANGE
    err = vrc_timed("composite", cache, "--tf", "hot", "--gradient-opacity", "1e999:0.5; x", "-o", out, code=2)
    check("neither a file nor points" in err, "--gradient-opacity '1e999:0.5; x' is bad points: " + err)
    # a --jitter seed too large for 32 bits is a bad seed, not a second volume
    err = vrc_timed("build", vol, "--dims", "%d,%d,%d" % dims, "--type", "u8", "--jitter", "99999999999",
                    "-o", cache, code=2, within=60)
    check("bad --jitter seed '99999999999'" in err, "--jitter 99999999999 is a bad seed: " + err)
    # export-deep with an output that is not .exr says so (it said "no output given")
    err = vrc_timed("export-deep", cache, "--tf", "hot", "-o", out, code=2, within=60)
    check("must end in .exr" in err and out in err, "export-deep -o OUT.png names the output: " + err)


def test_density_bits(tmp):
    """--density-bits for build, render and bench; info prints the depth and
    window; build + composite equals render at 12 and 16 bits; the default
    of a u16 volume whose window spans at most 4095 values is 12."""
    dims = (24, 20, 16)
    vals = raw_volume(dims)
    vol = write(os.path.join(tmp, "d.raw"), struct.pack("<%dH" % len(vals), *[v * 16 for v in vals]), "wb")
    rawf = ["--dims", "%d,%d,%d" % dims, "--type", "u16", "--window", "0,4080"]
    view = ["--size", "40x32"]
    for bits in ("12", "16", None):
        cache = os.path.join(tmp, "d%s.vrcc" % bits)
        flag = ["--density-bits", bits] if bits else []
        vrc("build", vol, *rawf, *view, *flag, "-o", cache)
        out, _ = vrc("info", cache)
        want = bits or "12"
        check(re.search(r"density\s+%s bits \(%d levels\), window 0 \.\. 4080" % (want, 1 << int(want)), out),
              "info prints the depth and window (%s bits): %s" % (want, out))
        a, b = os.path.join(tmp, "dc.png"), os.path.join(tmp, "dr.png")
        vrc("composite", cache, "--tf", "hot", "-o", a)
        vrc("render", vol, *rawf, *view, *flag, "--tf", "hot", "-o", b)
        check(is_png(a) and read(a) == read(b), "build + composite == render at %s bits" % want)
    vrc("build", vol, *rawf, "--density-bits", "10", "-o", os.path.join(tmp, "x.vrcc"), code=2)
    out, _ = vrc("bench", "--volume", vol, *rawf, "--size", "24x24", "--frames", "2", "--quick", "--json")
    check(all(k in out for k in ('"ratio_12_vs_8"', '"ratio_16_vs_8"', '"composite_ms_12bit"')),
          "bench --json has the depth keys: " + out[-300:])
    check('"build_cold_ms"' in out and '"build_warm_ms"' in out, "bench --json has the build keys: " + out[:300])
    j = json.loads(out)
    check(len(j["narrow_edit"]) == 3 and all(e["identical"] for e in j["narrow_edit"]) and
          j["coarse"]["refined_identical"] and j["coarse"]["coarse_ms"] > 0 and j["coarse"]["view_ms"] > 0 and
          j["coarse"]["grid_identical"] and j["coarse"]["grid_ms"] > 0 and j["coarse"]["grid_fraction"] > 0,
          "bench --json has the narrow edits, the coarse pass (filled and grid only) and the coarse view: " + out[-300:])
    check(all(e["full_ms"] > 0 and e["speedup"] > 0 for e in j["narrow_edit"]) and j["coarse"]["full_ms"] > 0 and
          0 < j["coarse"]["refine_fraction"] and j["coarse"]["view_build_ms"] > 0,
          "bench --json times each against the full operation beside it: " + out[-400:])
    broad = j["broad_edit"]
    check(broad["identical"] and broad["ms"] > 0 and broad["full_ms"] > 0 and broad["state_vs_composite"] > 0 and
          0 < broad["rays_fraction"] <= 1, "bench --json has the broad edit through a state: " + json.dumps(broad))
    paced = j["paced"]
    check(paced["pause_ms"] == 10 and paced["composite_ms"] > 0 and paced["composite_1thread_ms"] > 0 and
          paced["thread_scaling"] > 0,
          "bench --json has the composite paced as a drag, on all threads and on one: " + json.dumps(paced))
    if hasattr(os, "sched_setaffinity"):
        # confined to one CPU (as by taskset), the default is one thread
        cpu = min(os.sched_getaffinity(0))
        p = subprocess.run([VRC, "bench", "--volume", vol, *rawf, "--size", "16x16", "--frames", "2", "--quick",
                            "--json"], capture_output=True, text=True, timeout=240,
                           preexec_fn=lambda: os.sched_setaffinity(0, {cpu}))
        check(p.returncode == 0 and json.loads(p.stdout)["threads"] == 1,
              "bench on one allowed CPU takes one thread by default: " + p.stdout[:200] + p.stderr)
    out, _ = vrc("bench", "--volume", vol, *rawf, "--size", "16x16", "--frames", "2", "--json")
    rows = json.loads(out)["storage_table"]
    check(len(rows) == 6 and all(r["frame_bytes"] > 0 and r["read_gbps"] > 0 and r["bandwidth_fraction"] > 0
                                 and r["bytes_per_sample"] > 0 for r in rows),
          "bench --json: bytes per sample and the bytes read per frame against a streaming read, per storage and "
          "encoding: " + json.dumps(rows)[:400])
    ent = json.loads(out)["field_entropy"]
    check([e["storage"] for e in ent] == ["preshade", "cube"] and
          list(ent[0]["fields"]) == ["density", "diffuse", "specular"] and list(ent[1]["fields"]) == ["density", "texel"],
          "bench --json: the fields' entropy of each shaded storage: " + json.dumps(ent)[:400])
    fields = [f for e in ent for f in e["fields"].values()]
    check(all(0 < f["order0_bits"] <= f["bits"] for f in fields) and
          all(f["order1_bits"] is None or 0 <= f["order1_bits"] <= f["bits"] for f in fields) and
          ent[0]["fields"]["density"]["order1_bits"] is None and ent[0]["fields"]["diffuse"]["order1_bits"] is not None,
          "bench --json: each field's entropy lies within its bits (no pairs counted at 12 density bits): " +
          json.dumps(ent)[:400])
    flat = write(os.path.join(tmp, "flat.raw"), bytes([200]) * (dims[0] * dims[1] * dims[2]), "wb")
    out, _ = vrc("bench", "--volume", flat, "--dims", "%d,%d,%d" % dims, "--type", "u8", "--size", "16x16",
                 "--frames", "2", "--json")
    ent = json.loads(out)["field_entropy"]
    check(all(e["samples"] > 0 and e["order0_bytes_per_sample"] == 0 and
              all(f["order0_bits"] == 0 and f["order1_bits"] in (0, None) for f in e["fields"].values())
              for e in ent),
          "bench --json: a uniform volume's samples all alike, every field's entropy is 0: " + json.dumps(ent)[:400])


def test_pre_integrated_and_jitter(tmp):
    """--jitter [SEED] at build (kept in the cache file) and --pre-integrated
    at composite: build + composite == render with both; each changes the
    image; a bad seed is a usage error."""
    dims = (24, 20, 16)
    vol = write(os.path.join(tmp, "pj.raw"), raw_volume(dims), "wb")
    rawf = ["--dims", "%d,%d,%d" % dims, "--type", "u8"]
    view = ["--size", "40x32"]
    cache = os.path.join(tmp, "pj.vrcc")
    vrc("build", vol, *rawf, *view, "--jitter", "7", "-o", cache)
    out, _ = vrc("info", cache)
    check("jittered (seed 7)" in out, "info prints the jitter seed: " + out)
    a, b, c, d = (os.path.join(tmp, n) for n in ("pj-c.png", "pj-r.png", "pj-p.png", "pj-j.png"))
    vrc("composite", cache, "--tf", "hot", "--pre-integrated", "-o", a)
    vrc("render", vol, *rawf, *view, "--jitter", "7", "--tf", "hot", "--pre-integrated", "-o", b)
    check(is_png(a) and read(a) == read(b), "build --jitter 7 + composite --pre-integrated == render with both")
    vrc("render", vol, *rawf, *view, "--tf", "hot", "--jitter", "--pre-integrated", "-o", c)
    check(is_png(c) and read(c) != read(b), "--jitter without a seed (1) differs from seed 7")
    vrc("render", vol, *rawf, *view, "--tf", "hot", "-o", d)
    check(is_png(d) and read(d) != read(c), "plain differs from jittered and pre-integrated")
    vrc("build", vol, *rawf, "--jitter=x1", "-o", os.path.join(tmp, "x.vrcc"), code=2)
    _, err = vrc("composite", cache, "--tf", "hot", "--pre-integrated", "--tf2", "bone", "-o", a, code=1)
    check("PRE_INTEGRATED" in err, "--pre-integrated with --tf2 is refused with a clear message: " + err)


def main():
    # --data: only the part on ../shared/data (its own meson test, 77 = skipped)
    tests = (test_ct_head,) if "--data" in sys.argv else (
        test_top_level, test_raw_workflow, test_phantom_files, test_tf_units, test_density_bits,
        test_pre_integrated_and_jitter,
        test_orientation_and_files, test_limits_and_special_files, test_hostile_inputs)
    with tempfile.TemporaryDirectory(prefix="vrc-cli-") as tmp:
        for t in tests:
            print("--", t.__name__)
            t(tmp)
    print("%d checks, %d failed" % (checks, len(failures)))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
