/* cli/gradient_args.c - the CLI's gradient flags (vrc/gradient.h):
 * --gradient-opacity FILE|POINTS on every --tf, and --tf2d FILE. */
#include "cli.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

int cli_gradient_arg(const char *cmd, int argc, char **argv, int *i, cli_outputs *o)
{
    const char *val;
    int missing;
    if ((val = cli_arg_value(argc, argv, i, "--gradient-opacity", &missing)) != NULL) o->gop_spec = val;
    else if (!missing && (val = cli_arg_value(argc, argv, i, "--tf2d", &missing)) != NULL) o->tf2d_spec = val;
    if (!val) return missing ? -cli_usage_error(cmd, "%s needs a value", argv[*i]) : 0;
    return 1;
}

/* "X:A; X:A; ..." (also newlines or commas between points), X the gradient
 * magnitude in the TF's units per world unit. */
static int parse_points(const char *text, float *pts, size_t cap, size_t *n)
{
    const char *p = text;
    *n = 0;
    for (;;) {
        char *end;
        double x, a;
        while (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r' || *p == ';' || *p == ',') p++;
        if (!*p) return *n > 0;
        x = strtod(p, &end);
        if (end == p || *end != ':') return 0;
        p = end + 1;
        a = strtod(p, &end);
        if (end == p || *n == cap) return 0;
        p = end;
        pts[2 * *n] = (float)x;
        pts[2 * *n + 1] = (float)a;
        (*n)++;
    }
}

/* The largest text file read as points (4096 points of 60 characters
 * each, and room for spaces). */
#define POINTS_FILE_MAX ((size_t)1 << 20)

/* The gradient opacity points of a spec: inline points, a text file of
 * them, or a TF file that carries them (a Slicer .vp or presets.xml). */
static int load_points(const char *cmd, const char *spec, float *pts, size_t cap, size_t *n)
{
    int not_regular, err;
    long long file_size = 0;
    FILE *f = cli_open_regular(spec, &not_regular, &file_size);
    char *buf;
    size_t len, size;
    int parsed;
    if (not_regular) {
        fprintf(stderr, "vrc %s: --gradient-opacity: '%s' is not a regular file\n", cmd, spec);
        return CLI_IO;
    }
    if (!f) {
        err = errno; /* open's: parse_points's strtod may set ERANGE */
        if (parse_points(spec, pts, cap, n)) return CLI_OK;
        if (err != ENOENT && err != ENAMETOOLONG && err != ENOTDIR) {
            fprintf(stderr, "vrc %s: --gradient-opacity: cannot open '%s': %s\n", cmd, spec, strerror(err));
            return CLI_IO;
        }
        return cli_usage_error(cmd, "--gradient-opacity '%s': neither a file nor points 'X:A; X:A; ...'", spec);
    }
    /* The whole file: a part of it could parse as fewer points, or fail as
     * points and then be read as a TF. A file larger than any list of
     * cap points (and so no such list) goes to vrc_tf_load as it is. */
    size = file_size > (long long)POINTS_FILE_MAX ? 0 : (size_t)file_size;
    if (!(buf = (char *)malloc(size + 1))) {
        fclose(f);
        return cli_fail(cmd, spec, VRC_ENOMEM);
    }
    len = size ? fread(buf, 1, size, f) : 0;
    fclose(f);
    buf[len] = 0;
    parsed = parse_points(buf, pts, cap, n);
    free(buf);
    if (parsed) return CLI_OK;
    {
        vrc_tf *tf = NULL;
        const float *g = NULL;
        vrc_result r = vrc_tf_load(&tf, spec, NULL);
        if (r != VRC_OK) return cli_fail(cmd, spec, r);
        *n = vrc_tf_gradient_opacity(tf, &g);
        if (*n > cap) *n = cap;
        if (*n) memcpy(pts, g, *n * 2 * sizeof(float));
        vrc_tf_free(tf);
        if (!*n) fprintf(stderr, "vrc %s: note: %s has no gradient opacity (or one of 1 everywhere)\n", cmd, spec);
    }
    return CLI_OK;
}

int cli_gradient_load(const char *cmd, cli_outputs *o)
{
    vrc_result r;
    int k, rc;
    if (o->tf2d_spec) {
        if (!o->default_tf || o->n_out != 1)
            return cli_usage_error(cmd, "--tf2d replaces --tf: give it with one -o and no --tf");
        if ((r = vrc_tf2d_load(&o->tf2d, o->tf2d_spec)) != VRC_OK) return cli_fail(cmd, o->tf2d_spec, r);
    }
    if (o->gop_spec) {
        static float pts[2 * VRC_GRADIENT_OPACITY_MAX_POINTS];
        size_t n = 0;
        if (o->tf2d_spec) return cli_usage_error(cmd, "--gradient-opacity applies to --tf, not --tf2d");
        if ((rc = load_points(cmd, o->gop_spec, pts, VRC_GRADIENT_OPACITY_MAX_POINTS, &n)) != CLI_OK) return rc;
        o->gop_n = n;
        o->gop_points = pts;
        for (k = o->default_tf; k < o->n_tf; k++) {
            vrc_tf *with = NULL;
            if ((r = vrc_tf_with_gradient_opacity(&with, o->tfs[k], pts, n)) != VRC_OK)
                return cli_fail(cmd, "--gradient-opacity", r);
            vrc_tf_free(o->tfs[k]);
            o->tfs[k] = with;
        }
    }
    return CLI_OK;
}

int cli_gradient_wanted(const cli_outputs *o)
{
    int k;
    if (o->tf2d_spec || o->gop_spec) return 1;
    for (k = 0; k < o->n_tf; k++)
        if (o->tfs[k] && vrc_tf_gradient_opacity(o->tfs[k], NULL)) return 1; /* e.g. a Slicer .vp's */
    return 0;
}

int cli_gradient_composite(const char *cmd, const vrc_cache *cache, const cli_outputs *o,
                           const vrc_composite_options *co)
{
    vrc_image *img = NULL;
    vrc_result r;
    double t0, ms;
    int rc;
    if ((r = vrc_image_create(&img, vrc_cache_width(cache), vrc_cache_height(cache))) != VRC_OK)
        return cli_fail(cmd, "image", r);
    t0 = cli_now_ms();
    r = vrc_composite_tf2d(img, cache, o->tf2d, co);
    ms = cli_now_ms() - t0;
    rc = r == VRC_OK ? cli_write_image(cmd, img, o->out[0]) : cli_fail(cmd, "composite (2D TF)", r);
    if (rc == CLI_OK) fprintf(cli_summary_stream(o->out[0]), "%s: composite %.2f ms (2D TF %s)\n", o->out[0], ms, o->tf2d_spec);
    vrc_image_free(img);
    return rc;
}
