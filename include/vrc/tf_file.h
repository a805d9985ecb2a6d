/* vrc/tf_file.h - transfer functions from files, text and built-in presets.
 *
 * Every format gives piecewise-linear colour and opacity curves over some
 * x axis, and each is read with the meaning its own tool gives it
 * (doc/tf-formats.md has the details). The table (vrc/tf.h) samples the
 * curves at entries i = 0 .. entries-1, x = range[0] + i / (entries - 1) *
 * (range[1] - range[0]); before the first point and after the last the end
 * values hold; points of equal x make a step. The range is opts->range
 * when given, else the format's default (below). The TF's domain (vrc_tf
 * in vrc/tf.h) says where the table lies on the volume:
 * - voxel values, where the tool reads x as the voxel's own value (Slicer,
 *   ParaView with AbsoluteRange, Voreen with a domain, Inviwo absolute,
 *   vrc JSON 2 with "domain": "voxel"): the table spans voxel values
 *   range[0]..range[1] whatever the volume's window;
 * - relative to the window otherwise (the text form, vrc JSON 1, ParaView
 *   without AbsoluteRange, which ParaView rescales to the data range when
 *   it applies it; Voreen without a domain or with the default 0..1,
 *   Inviwo relative): the table spans the window, entry 0 at density 0.
 * vrc_tf_with_domain places a loaded TF elsewhere (the CLI's --tf-range).
 * File opacities are taken as vrc's opacity per unit length (one voxel),
 * as Slicer and ParaView treat scalar opacity at unit distance. Colours
 * and opacities must lie in [0, 1] (Voreen's 0..255 are scaled).
 * Interpolation is linear in RGB whatever colour space a file names;
 * shading and interpolation settings are not part of a vrc TF and are
 * ignored. A Slicer gradient opacity function (.vp, presets.xml) is
 * carried by the TF (vrc/gradient.h), unless it is 1 everywhere.
 *
 * Formats:
 *
 * - VRC_TF_FORMAT_VRC_JSON, vrc's own (needs cJSON):
 *       {"vrc_tf": 2,
 *        "domain": "voxel",
 *        "range": [-1024, 3071],
 *        "color": [[-1024, 0, 0, 0], [200, 1, 0.5, 0.3], [3071, 1, 1, 1]],
 *        "opacity": [[-1024, 0], [150, 0], [3071, 0.8]],
 *        "name": "optional"}
 *   "vrc_tf" is the format version (1 or 2; a larger one is VRC_EVERSION).
 *   "domain" (version 2; default "relative") is "relative" or "voxel".
 *   "range" (optional) is the x interval the table spans: relative default
 *   [0, 1] (densities 0..1 of the window), voxel default the points' min..
 *   max. "color" holds [x, r, g, b] points, "opacity" [x, a] points, x
 *   non-decreasing; at least one of the two is required. Without "color"
 *   the colour is white; without "opacity" it is 1. Other keys are errors.
 *   Version 1 files (no "domain") are relative, as before.
 * - VRC_TF_FORMAT_TEXT, one line for command lines:
 *       "0:0,0,0,0; 0.3:1,0.5,0.3,0.1; 1:1,1,1,0.9"
 *   points "x:r,g,b,a" separated by ';' (or newlines), x non-decreasing,
 *   the same points for colour and opacity; blanks are ignored, '#' starts
 *   a comment to the end of the line. Relative, range [0, 1].
 * - VRC_TF_FORMAT_PARAVIEW, ParaView colour-map presets (needs cJSON): a
 *   list of preset objects or one object. The preset named opts->preset is
 *   used, else the first with "RGBPoints" or "Points". "RGBPoints" (flat
 *   x,r,g,b,...) gives the colour, "Points" (flat x,a,midpoint,sharpness,
 *   ...) the opacity, midpoint and sharpness ignored (linear); without
 *   "Points" the opacity ramps from 0 to 1 over the colour range, since a
 *   colour map says nothing about opacity. "AbsoluteRange": true keeps the
 *   x as data values (voxel domain over the points' min..max); without it
 *   each curve is rescaled from its own min..max onto the window, as
 *   ParaView rescales a preset to the data range.
 * - VRC_TF_FORMAT_SLICER, 3D Slicer volume property `.vp`: six numbers
 *   (interpolation, shading, diffuse, ambient, specular, power; ignored),
 *   then three functions, each a count of numbers followed by them: scalar
 *   opacity (x, a pairs), gradient opacity (x = gradient magnitude in
 *   voxel values per world unit, a; vrc/gradient.h), colour (x, r, g, b
 *   quads). x are voxel values (e.g. Hounsfield units): voxel domain over
 *   the points' min..max.
 * - VRC_TF_FORMAT_SLICER_PRESETS, Slicer's `presets.xml` (needs expat): an
 *   MRML root of VolumeProperty elements whose scalarOpacity,
 *   gradientOpacity and colorTransfer attributes hold .vp functions; the one whose name is
 *   opts->preset, else the first. Voxel domain.
 * - VRC_TF_FORMAT_SLICER_JSON, Slicer's `.vp.json` (needs cJSON):
 *   {"volumeProperties": [{"components": [{"scalarOpacity": {"points":
 *   [{"x", "y"}, ...]}, "rgbTransferFunction": {"points": [{"x", "color":
 *   [r, g, b]}, ...]}}]}]}: the first component of the first volume
 *   property (or the one with "name" opts->preset). Voxel domain.
 * - VRC_TF_FORMAT_VOREEN, Voreen `.tfi` (XML, needs expat): the keys of
 *   TransFuncIntensity, each an intensity in 0..1 with colorL (and colorR
 *   when split, making a step), r, g, b, a in 0..255; a threshold (x, y)
 *   or lower/upper makes the opacity 0 outside it. A <domain x= y=> other
 *   than 0..1 puts intensities 0..1 on voxel values x..y (voxel domain);
 *   without one, or 0..1, relative.
 * - VRC_TF_FORMAT_INVIWO, Inviwo `.itf` (XML, needs expat): Point
 *   elements, each a pos (content) and an rgba (x, y, z, w); maskMin and
 *   maskMax make the opacity 0 outside them. type 0 (relative): range
 *   [0, 1] of the window; type 1 (absolute): pos are data values, voxel
 *   domain over the points' min..max.
 *
 * Detection (VRC_TF_FORMAT_AUTO): by extension in vrc_tf_load (.vp.json,
 * .vp, .tfi, .itf), otherwise by content: '{' or '[' is JSON, decided by
 * its keys ("vrc_tf": vrc's; "volumeProperties": Slicer's; a list or
 * "RGBPoints"/"Points": ParaView), '<' is XML, decided by the root element
 * (VoreenData or TransFuncIntensity: Voreen; InviwoWorkspace or
 * InviwoTreeData: Inviwo; MRML: Slicer presets), text with ':' is the text
 * form, other text starting with a number is a Slicer .vp. When nothing
 * fits, the error says which formats were tried.
 */
#ifndef VRC_TF_FILE_H
#define VRC_TF_FILE_H

#include "common.h"
#include "tf.h"

VRC_BEGIN_DECLS

/** Transfer-function formats; see the top of this header. The two Slicer
 *  collection formats are since 0.2. */
typedef enum vrc_tf_format {
    VRC_TF_FORMAT_AUTO     = 0,
    VRC_TF_FORMAT_VRC_JSON = 1,
    VRC_TF_FORMAT_TEXT     = 2,
    VRC_TF_FORMAT_PARAVIEW = 3,
    VRC_TF_FORMAT_SLICER   = 4,
    VRC_TF_FORMAT_VOREEN   = 5,
    VRC_TF_FORMAT_INVIWO   = 6,
    VRC_TF_FORMAT_SLICER_PRESETS = 7,
    VRC_TF_FORMAT_SLICER_JSON    = 8,
    VRC_TF_FORMAT_LAST     = VRC_TF_FORMAT_SLICER_JSON
} vrc_tf_format;

/** Largest transfer-function file or text accepted: 16 MiB. */
#define VRC_TF_MAX_FILE_BYTES (16u << 20)
/** Most control points of one curve. JSON texts are checked before they
 *  are parsed: more numbers than two curves of this many points can use
 *  is VRC_ELIMIT, and a NUL byte anywhere is VRC_EFORMAT. */
#define VRC_TF_MAX_POINTS 65536

/** Options of vrc_tf_load and vrc_tf_parse. Zero fields take the defaults
 *  given; NULL options mean all defaults. */
typedef struct vrc_tf_load_options {
    uint32_t version;   /**< VRC_TF_LOAD_OPTIONS_VERSION */
    uint32_t flags;     /**< none defined yet; 0 */
    /** vrc_tf_load only: a vrc_tf_format; 0 = detect. (vrc_tf_parse takes
     *  the format as an argument.) */
    uint32_t format;
    /** Table entries, 2..VRC_TF_MAX_ENTRIES; 0 = 256. */
    uint32_t entries;
    /** The x interval of the file the table spans (in the file's units:
     *  voxel values for a voxel-domain format, whose TF then spans them);
     *  both 0 = the format's default. range[1] < range[0] flips the
     *  function. */
    double   range[2];
    /** The name of the preset to use from a file that holds several
     *  (ParaView "Name", Slicer presets.xml "name", .vp.json "name"); NULL
     *  or "" = the first. A name not in the file is VRC_EINVAL, the message
     *  listing the names there are. Borrowed for the call. */
    const char *preset;
} vrc_tf_load_options;

#define VRC_TF_LOAD_OPTIONS_VERSION 1
#define VRC_TF_LOAD_OPTIONS_INIT { VRC_TF_LOAD_OPTIONS_VERSION, 0, 0, 0, { 0, 0 }, NULL }

/** Fill *opts with defaults. Errors: VRC_EINVAL (NULL, version 0),
 *  VRC_EVERSION. Threading: any thread. */
VRC_API vrc_result vrc_tf_load_options_init(vrc_tf_load_options *opts, uint32_t version);

/** Load a transfer function from a file (at most VRC_TF_MAX_FILE_BYTES).
 *  On success *out is a new table the caller releases with vrc_tf_free;
 *  on failure *out is NULL and vrc_error_message() names the file, the
 *  line or key, and what is wrong.
 *  Errors: VRC_EINVAL (NULL, bad options, a preset name not in the
 *  file), VRC_EVERSION (options, or a vrc_tf file of a newer version),
 *  VRC_EIO (cannot be read, or not a regular file: a FIFO is refused at
 *  once), VRC_EFORMAT (malformed file, points out of order or
 *  range), VRC_EUNSUPPORTED (JSON or XML in a build without cJSON or
 *  expat), VRC_ELIMIT (file or point count), VRC_ENOMEM.
 *  Threading: any thread. */
VRC_API vrc_result vrc_tf_load(vrc_tf **out, const char *path, const vrc_tf_load_options *opts);

/** Parse a transfer function from `len` bytes of text (borrowed for the
 *  call, need not be NUL-terminated) in `format` (a vrc_tf_format; 0 =
 *  detect from the content). Errors as vrc_tf_load; messages name
 *  "<text>". Threading: any thread. */
VRC_API vrc_result vrc_tf_parse(vrc_tf **out, const char *text, size_t len, uint32_t format,
                                const vrc_tf_load_options *opts);

/** A built-in transfer function over densities 0..1 (256 entries), made
 *  from control points: "grayscale", "skin", "bone", "cool-warm", "hot",
 *  "rainbow" (see vrc_tf_preset_name). The presets are meant for 8-bit CT
 *  windows (skin from density 0.14, bone from 0.42) and as starting points.
 *  Errors: VRC_EINVAL (NULL, unknown name; the message lists the names),
 *  VRC_ENOMEM. Threading: any thread. */
VRC_API vrc_result vrc_tf_preset(vrc_tf **out, const char *name);

/** The name of preset i (0, 1, ...), or NULL past the last one. Static
 *  storage. Threading: any thread. */
VRC_API const char *vrc_tf_preset_name(size_t i);

/** The control points of preset i in the text form (see the top of this
 *  header), or NULL past the last one. Static storage. Threading: any
 *  thread. */
VRC_API const char *vrc_tf_preset_text(size_t i);

VRC_END_DECLS

#endif /* VRC_TF_FILE_H */
