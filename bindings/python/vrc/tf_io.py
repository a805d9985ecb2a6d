"""Writing transfer functions in the formats of vrc, ParaView and 3D Slicer.

vrc reads all three (``vrc.TransferFunction.load``); this module writes
them from editor control points, in voxel values, so that each tool places
the TF where the editor showed it:

- vrc JSON 2 with ``"domain": "voxel"`` (doc/tf-formats.md);
- a ParaView colour-map preset list (``[{"Name", "ColorSpace", "RGBPoints",
  "Points", "AbsoluteRange": true}]``, the JSON of "Import Presets"):
  ``AbsoluteRange`` keeps the x as data values instead of rescaling them to
  the data range;
- a 3D Slicer volume property ``.vp``: interpolation, shade, diffuse,
  ambient, specular, specular power, then three functions as a count of
  numbers followed by the numbers: scalar opacity (x a), gradient opacity
  (x a) and colour (x r g b), x in voxel values.

Points are ``(x, opacity, (r, g, b))`` with x in voxel values, opacity per
unit length and colour components in [0, 1], sorted by x.
"""

import json
import math

FORMATS = {
    # format: (file name suffix, MIME type)
    "vrc": (".vrc.json", "application/json"),
    "paraview": (".paraview.json", "application/json"),
    "slicer": (".vp", "text/plain"),
}


def _check(points):
    pts = sorted(((float(x), float(a), tuple(float(c) for c in rgb)) for x, a, rgb in points),
                 key=lambda p: p[0])
    if not pts:
        raise ValueError("a TF needs at least one point")
    for x, a, rgb in pts:
        if len(rgb) != 3 or not all(0.0 <= c <= 1.0 for c in rgb) or not 0.0 <= a <= 1.0:
            raise ValueError("opacity and colour components must lie in [0, 1]: %r" % ((x, a, rgb),))
        if not math.isfinite(x):  # NaN or inf: a file no reader takes
            raise ValueError("a point's x must be finite: %r" % ((x, a, rgb),))
    return pts


def _num(v):
    return float("%.9g" % v)


def to_vrc_json(points, name="vrc view"):
    """vrc JSON 2, voxel domain over the points' min..max."""
    pts = _check(points)
    doc = {"vrc_tf": 2, "domain": "voxel", "name": name,
           "color": [[_num(x)] + [_num(c) for c in rgb] for x, _, rgb in pts],
           "opacity": [[_num(x), _num(a)] for x, a, _ in pts]}
    if pts[-1][0] > pts[0][0]:
        doc["range"] = [_num(pts[0][0]), _num(pts[-1][0])]
    return json.dumps(doc, indent=1) + "\n"


def to_paraview(points, name="vrc view"):
    """A ParaView preset list with one preset in absolute (data) values;
    midpoint 0.5 and sharpness 0 keep each opacity segment linear."""
    pts = _check(points)
    rgb_points, opacity = [], []
    for x, a, rgb in pts:
        rgb_points += [_num(x)] + [_num(c) for c in rgb]
        opacity += [_num(x), _num(a), 0.5, 0.0]
    return json.dumps([{"Name": name, "ColorSpace": "RGB", "AbsoluteRange": True,
                        "RGBPoints": rgb_points, "Points": opacity}], indent=1) + "\n"


def _check_gradient(points):
    pts = sorted((float(x), float(a)) for x, a in points)
    for x, a in pts:
        if not 0.0 <= x < math.inf or not 0.0 <= a <= 1.0:
            raise ValueError("gradient opacity points need magnitude >= 0 and opacity in [0, 1]: %r" % ((x, a),))
    return pts


def to_slicer_vp(points, *, shade=True, diffuse=0.9, ambient=0.1, specular=0.2, specular_power=10,
                 gradient_opacity=None):
    """A Slicer .vp volume property: linear interpolation, the lighting
    given, and the gradient opacity points [(magnitude, opacity), ...]
    (magnitude in voxel values per world unit, as VTK's; a TF's
    ``gradient_opacity``), or a constant gradient opacity of 1 without."""
    pts = _check(points)
    gop = _check_gradient(gradient_opacity) if gradient_opacity else [(0.0, 1.0), (255.0, 1.0)]

    def line(values):
        return " ".join([str(len(values))] + ["%.9g" % v for v in values])

    lines = ["1", "1" if shade else "0", "%g" % diffuse, "%g" % ambient, "%g" % specular,
             "%g" % specular_power,
             line([v for x, a, _ in pts for v in (x, a)]),
             line([v for x, a in gop for v in (x, a)]),
             line([v for x, _, rgb in pts for v in (x,) + rgb])]
    return "\n".join(lines) + "\n"


WRITERS = {"vrc": to_vrc_json, "paraview": to_paraview,
           "slicer": lambda pts, name=None, gradient_opacity=None: to_slicer_vp(pts, gradient_opacity=gradient_opacity)}


def write(points, fmt, name="vrc view", gradient_opacity=None):
    """(text, file name suffix, MIME type) of the points in format `fmt`
    ("vrc", "paraview" or "slicer"). gradient_opacity: points written into
    the Slicer .vp's gradient function (the other formats have none)."""
    if fmt not in WRITERS:
        raise ValueError("unknown TF format %r (one of %s)" % (fmt, ", ".join(sorted(WRITERS))))
    suffix, mime = FORMATS[fmt]
    if fmt == "slicer":
        return WRITERS[fmt](points, name=name, gradient_opacity=gradient_opacity), suffix, mime
    return WRITERS[fmt](points, name=name), suffix, mime
