/* lib/tf_file.c - vrc_tf_load and vrc_tf_parse: options, detection, the
 * control-point lists shared by the readers, the one-line text form. */
#include "tf_file_internal.h"
#include "file_open.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* ---- options ------------------------------------------------------------- */

vrc_result vrc_tf_load_options_init(vrc_tf_load_options *opts, uint32_t version)
{
    vrc_result rc;
    VRC__CHECK_ARG(opts != NULL, "opts");
    rc = vrc__check_version(version, VRC_TF_LOAD_OPTIONS_VERSION, "vrc_tf_load_options");
    if (rc != VRC_OK) return rc;
    memset(opts, 0, sizeof *opts);
    opts->version = version;
    vrc__clear_error();
    return VRC_OK;
}

static vrc_result check_options(const vrc_tf_load_options *opts, const char *fn)
{
    vrc_result rc;
    if (!opts) return VRC_OK;
    rc = vrc__check_version(opts->version, VRC_TF_LOAD_OPTIONS_VERSION, fn);
    if (rc != VRC_OK) return rc;
    if (opts->flags) return vrc__error(VRC_EINVAL, "%s: unknown flags 0x%x", fn, (unsigned)opts->flags);
    if (opts->format > VRC_TF_FORMAT_INVIWO)
        return vrc__error(VRC_EINVAL, "%s: unknown format %u", fn, (unsigned)opts->format);
    if (opts->entries == 1 || opts->entries > VRC_TF_MAX_ENTRIES)
        return vrc__error(VRC_EINVAL, "%s: entries %u (need 2..%d, or 0)", fn,
                          (unsigned)opts->entries, VRC_TF_MAX_ENTRIES);
    if (!isfinite(opts->range[0]) || !isfinite(opts->range[1]) ||
        (opts->range[0] == opts->range[1] && opts->range[0] != 0.0))
        return vrc__error(VRC_EINVAL, "%s: range [%g, %g] is empty or not finite", fn, opts->range[0],
                          opts->range[1]);
    return VRC_OK;
}

/* ---- control points ------------------------------------------------------ */

void vrc__tfpts_init(vrc__tfpts *p, const char *name)
{
    memset(p, 0, sizeof *p);
    p->name = name;
}

void vrc__tfpts_free(vrc__tfpts *p)
{
    free(p->color);
    free(p->alpha);
    p->color = p->alpha = NULL;
}

static vrc_result check_unit(const vrc__tfpts *p, double *v, const char *what, const char *where)
{
    if (!isfinite(*v) || *v < -1e-6 || *v > 1 + 1e-6)
        return vrc__error(VRC_EFORMAT, "%s: %s: %s %g is outside [0, 1]", p->name, where, what, *v);
    if (*v < 0) *v = 0;
    if (*v > 1) *v = 1;
    return VRC_OK;
}

static vrc_result grow(const vrc__tfpts *p, double **arr, size_t *cap, size_t n, size_t stride)
{
    size_t ncap;
    double *na;
    if (n < *cap) return VRC_OK;
    if (n >= VRC_TF_MAX_POINTS)
        return vrc__error(VRC_ELIMIT, "%s: more than %d control points", p->name, VRC_TF_MAX_POINTS);
    ncap = *cap ? *cap * 2 : 16;
    na = (double *)vrc__realloc_array(*arr, ncap, stride * sizeof(double));
    if (!na) return vrc__error(VRC_ENOMEM, "%s: out of memory", p->name);
    *arr = na;
    *cap = ncap;
    return VRC_OK;
}

vrc_result vrc__tfpts_color(vrc__tfpts *p, double x, double r, double g, double b,
                            const char *where)
{
    vrc_result rc;
    double *e;
    if (!(fabs(x) < 1e300)) return vrc__error(VRC_EFORMAT, "%s: %s: x is not finite", p->name, where);
    if ((rc = check_unit(p, &r, "red", where)) || (rc = check_unit(p, &g, "green", where)) ||
        (rc = check_unit(p, &b, "blue", where)))
        return rc;
    if ((rc = grow(p, &p->color, &p->cap_color, p->n_color, 4)) != VRC_OK) return rc;
    e = p->color + 4 * p->n_color++;
    e[0] = x;
    e[1] = r;
    e[2] = g;
    e[3] = b;
    return VRC_OK;
}

vrc_result vrc__tfpts_alpha(vrc__tfpts *p, double x, double a, const char *where)
{
    vrc_result rc;
    double *e;
    if (!(fabs(x) < 1e300)) return vrc__error(VRC_EFORMAT, "%s: %s: x is not finite", p->name, where);
    if ((rc = check_unit(p, &a, "opacity", where)) != VRC_OK) return rc;
    if ((rc = grow(p, &p->alpha, &p->cap_alpha, p->n_alpha, 2)) != VRC_OK) return rc;
    e = p->alpha + 2 * p->n_alpha++;
    e[0] = x;
    e[1] = a;
    return VRC_OK;
}

/* A stable merge sort of n points of `stride` doubles by x. */
static void sort_points(double *pts, size_t n, size_t stride)
{
    double *tmp;
    size_t width, i, sorted = 1;
    for (i = 1; i < n && sorted; i++) sorted = pts[i * stride] >= pts[(i - 1) * stride];
    if (sorted) return;
    tmp = (double *)vrc__malloc_array(n, stride * sizeof(double));
    if (!tmp) return; /* left unsorted: the order check then reports it */
    for (width = 1; width < n; width *= 2) {
        for (i = 0; i < n; i += 2 * width) {
            size_t a = i, mid = i + width < n ? i + width : n, b = mid;
            size_t hi = i + 2 * width < n ? i + 2 * width : n, o = i;
            while (a < mid || b < hi) {
                size_t from = (b >= hi || (a < mid && pts[a * stride] <= pts[b * stride])) ? a++ : b++;
                memcpy(tmp + o++ * stride, pts + from * stride, stride * sizeof(double));
            }
        }
        memcpy(pts, tmp, n * stride * sizeof(double));
    }
    free(tmp);
}

void vrc__tfpts_sort(vrc__tfpts *p)
{
    sort_points(p->color, p->n_color, 4);
    sort_points(p->alpha, p->n_alpha, 2);
}

vrc_result vrc__tfpts_check_order(const vrc__tfpts *p)
{
    size_t i;
    for (i = 1; i < p->n_color; i++)
        if (p->color[4 * i] < p->color[4 * (i - 1)])
            return vrc__error(VRC_EFORMAT, "%s: colour point %zu: x %g comes before the previous x %g",
                              p->name, i, p->color[4 * i], p->color[4 * (i - 1)]);
    for (i = 1; i < p->n_alpha; i++)
        if (p->alpha[2 * i] < p->alpha[2 * (i - 1)])
            return vrc__error(VRC_EFORMAT, "%s: opacity point %zu: x %g comes before the previous x %g",
                              p->name, i, p->alpha[2 * i], p->alpha[2 * (i - 1)]);
    return VRC_OK;
}

void vrc__tfpts_range_from_points(vrc__tfpts *p, int color, int alpha)
{
    size_t i;
    int any = 0;
    double lo = 0, hi = 0;
    for (i = 0; color && i < p->n_color; i++) {
        double x = p->color[4 * i];
        if (!any || x < lo) lo = x;
        if (!any || x > hi) hi = x;
        any = 1;
    }
    for (i = 0; alpha && i < p->n_alpha; i++) {
        double x = p->alpha[2 * i];
        if (!any || x < lo) lo = x;
        if (!any || x > hi) hi = x;
        any = 1;
    }
    if (!any) return;
    if (hi <= lo) hi = lo + 1; /* one x: every density gets the end values */
    p->has_range = 1;
    p->range[0] = lo;
    p->range[1] = hi;
}

/* Piecewise-linear value `c` at x; end values hold; at a step the later
 * point wins to its right (as vrc_tf_from_points). */
static double eval(const double *pts, size_t n, size_t stride, size_t c, double x)
{
    size_t i;
    if (x <= pts[0]) return pts[c];
    for (i = 1; i < n; i++) {
        const double *a = pts + (i - 1) * stride, *b = pts + i * stride;
        if (x < b[0]) {
            double t = b[0] > a[0] ? (x - a[0]) / (b[0] - a[0]) : 1.0;
            return a[c] + (b[c] - a[c]) * t;
        }
    }
    return pts[(n - 1) * stride + c];
}

static float unit_float(double v)
{
    float f = (float)v;
    return f < 0.0f ? 0.0f : f > 1.0f ? 1.0f : f;
}

vrc_result vrc__tfpts_build(vrc_tf **out, const vrc__tfpts *p, uint32_t entries,
                            const double range[2])
{
    double lo = 0, hi = 1;
    float *rgba;
    size_t i, n = entries ? entries : 256;
    vrc_result rc;

    if (p->n_color == 0 && p->n_alpha == 0)
        return vrc__error(VRC_EFORMAT, "%s: no colour or opacity points", p->name);
    if (range && (range[0] != 0.0 || range[1] != 0.0)) {
        lo = range[0];
        hi = range[1];
    } else if (p->has_range) {
        lo = p->range[0];
        hi = p->range[1];
    }
    rgba = (float *)vrc__malloc_array(n, 4 * sizeof(float));
    if (!rgba) return vrc__error(VRC_ENOMEM, "%s: out of memory", p->name);
    for (i = 0; i < n; i++) {
        double d = (double)i / (double)(n - 1), x = lo + d * (hi - lo);
        float *e = rgba + 4 * i;
        int c;
        for (c = 0; c < 3; c++)
            e[c] = p->n_color ? unit_float(eval(p->color, p->n_color, 4, (size_t)c + 1, x)) : 1.0f;
        e[3] = p->n_alpha ? unit_float(eval(p->alpha, p->n_alpha, 2, 1, x)) : 1.0f;
        if (p->has_mask && (x < p->mask[0] || x > p->mask[1])) e[3] = 0.0f;
    }
    rc = vrc_tf_create(out, rgba, n);
    free(rgba);
    return rc;
}

int vrc__line_of(const char *text, size_t offset)
{
    size_t i;
    int line = 1;
    for (i = 0; i < offset; i++)
        if (text[i] == '\n') line++;
    return line;
}

/* ---- the text form: "x:r,g,b,a; ..." ------------------------------------- */

static int is_blank(char c)
{
    return c == ' ' || c == '\t' || c == '\r';
}

vrc_result vrc__tf_parse_text(vrc__tfpts *p, const char *text, size_t len)
{
    size_t pos = 0, point = 0, line_start = 0;
    int line = 1;
    vrc_result rc;
    while (pos < len) {
        double v[5];
        int k;
        char where[80];
        /* Skip separators, blanks and comments between points. */
        if (text[pos] == '\n') {
            pos++;
            line++;
            line_start = pos;
            continue;
        }
        if (is_blank(text[pos]) || text[pos] == ';') {
            pos++;
            continue;
        }
        if (text[pos] == '#') {
            while (pos < len && text[pos] != '\n') pos++;
            continue;
        }
        snprintf(where, sizeof where, "point %zu (line %d, column %zu)", point + 1, line,
                 pos - line_start + 1);
        for (k = 0; k < 5; k++) {
            char num[64], *end;
            size_t n = 0;
            while (pos < len && is_blank(text[pos])) pos++;
            while (pos < len && n + 1 < sizeof num &&
                   (strchr("+-.eE", text[pos]) || (text[pos] >= '0' && text[pos] <= '9')))
                num[n++] = text[pos++];
            num[n] = 0;
            v[k] = strtod(num, &end);
            if (n == 0 || *end)
                return vrc__error(VRC_EFORMAT, "%s: %s: expected a number for %s", p->name, where,
                                  k == 0 ? "x" : k == 1 ? "red" : k == 2 ? "green" : k == 3 ? "blue"
                                                                                        : "opacity");
            while (pos < len && is_blank(text[pos])) pos++;
            if (k < 4) {
                char want = k == 0 ? ':' : ',';
                if (pos >= len || text[pos] != want)
                    return vrc__error(VRC_EFORMAT, "%s: %s: expected '%c' (points are x:r,g,b,a)",
                                      p->name, where, want);
                pos++;
            } else if (pos < len && text[pos] != ';' && text[pos] != '\n' && text[pos] != '#') {
                return vrc__error(VRC_EFORMAT, "%s: %s: expected ';' after the opacity", p->name,
                                  where);
            }
        }
        if ((rc = vrc__tfpts_color(p, v[0], v[1], v[2], v[3], where)) != VRC_OK) return rc;
        if ((rc = vrc__tfpts_alpha(p, v[0], v[4], where)) != VRC_OK) return rc;
        point++;
    }
    if (point == 0) return vrc__error(VRC_EFORMAT, "%s: no points (expected x:r,g,b,a; ...)", p->name);
    return vrc__tfpts_check_order(p);
}

/* ---- detection and entry points ----------------------------------------- */

static int has_ext(const char *path, const char *ext)
{
    size_t pl = strlen(path), el = strlen(ext), i;
    if (pl <= el) return 0;
    for (i = 0; i < el; i++) {
        char c = path[pl - el + i];
        if (c >= 'A' && c <= 'Z') c = (char)(c - 'A' + 'a');
        if (c != ext[i]) return 0;
    }
    return 1;
}

static uint32_t detect(const char *text, size_t len)
{
    size_t i = 0;
    if (len >= 3 && (unsigned char)text[0] == 0xEF && (unsigned char)text[1] == 0xBB &&
        (unsigned char)text[2] == 0xBF)
        i = 3;
    while (i < len && (is_blank(text[i]) || text[i] == '\n')) i++;
    if (i == len) return VRC_TF_FORMAT_AUTO;
    if (text[i] == '{' || text[i] == '[') return VRC_TF_FORMAT_VRC_JSON; /* or ParaView */
    if (text[i] == '<') return VRC_TF_FORMAT_VOREEN;                      /* or Inviwo */
    if (memchr(text + i, ':', len - i)) return VRC_TF_FORMAT_TEXT;
    if ((text[i] >= '0' && text[i] <= '9') || text[i] == '-' || text[i] == '+' || text[i] == '.')
        return VRC_TF_FORMAT_SLICER;
    if (text[i] == '#') return VRC_TF_FORMAT_TEXT;
    return VRC_TF_FORMAT_AUTO;
}

static vrc_result parse_any(vrc_tf **out, const char *name, const char *text, size_t len,
                            uint32_t format, const vrc_tf_load_options *opts)
{
    vrc__tfpts p;
    vrc_result rc;
    uint32_t fmt = format;
    if (len > VRC_TF_MAX_FILE_BYTES)
        return vrc__error(VRC_ELIMIT, "%s: %zu bytes exceed the limit of %u", name, len,
                          (unsigned)VRC_TF_MAX_FILE_BYTES);
    vrc__tfpts_init(&p, name);
    if (fmt == VRC_TF_FORMAT_AUTO) fmt = detect(text, len);
    switch (fmt) {
    case VRC_TF_FORMAT_TEXT: rc = vrc__tf_parse_text(&p, text, len); break;
    case VRC_TF_FORMAT_SLICER: rc = vrc__tf_parse_slicer(&p, text, len); break;
    case VRC_TF_FORMAT_VRC_JSON:
    case VRC_TF_FORMAT_PARAVIEW:
        /* Detection cannot tell the two JSON forms apart: AUTO lets the
         * JSON reader decide by the keys. */
        rc = vrc__tf_parse_json(&p, text, len, format == VRC_TF_FORMAT_AUTO ? 0 : fmt, opts);
        break;
    case VRC_TF_FORMAT_VOREEN:
    case VRC_TF_FORMAT_INVIWO:
        rc = vrc__tf_parse_xml(&p, text, len, format == VRC_TF_FORMAT_AUTO ? 0 : fmt);
        break;
    default:
        rc = vrc__error(VRC_EFORMAT, "%s: not a transfer function in a known format", name);
        break;
    }
    if (rc == VRC_OK) rc = vrc__tfpts_build(out, &p, opts ? opts->entries : 0, opts ? opts->range : NULL);
    vrc__tfpts_free(&p);
    if (rc == VRC_OK) vrc__clear_error();
    return rc;
}

vrc_result vrc_tf_parse(vrc_tf **out, const char *text, size_t len, uint32_t format,
                        const vrc_tf_load_options *opts)
{
    vrc_result rc;
    VRC__CHECK_ARG(out != NULL, "out");
    *out = NULL;
    VRC__CHECK_ARG(text != NULL || len == 0, "text");
    if ((rc = check_options(opts, "vrc_tf_parse")) != VRC_OK) return rc;
    if (format > VRC_TF_FORMAT_INVIWO)
        return vrc__error(VRC_EINVAL, "vrc_tf_parse: unknown format %u", (unsigned)format);
    return parse_any(out, "<text>", text ? text : "", len, format, opts);
}

vrc_result vrc_tf_load(vrc_tf **out, const char *path, const vrc_tf_load_options *opts)
{
    FILE *f;
    uint64_t fsize;
    char *buf;
    size_t got = 0;
    uint32_t format;
    vrc_result rc;

    VRC__CHECK_ARG(out != NULL, "out");
    *out = NULL;
    VRC__CHECK_ARG(path != NULL, "path");
    if ((rc = check_options(opts, "vrc_tf_load")) != VRC_OK) return rc;
    format = opts ? opts->format : 0;
    if (format == VRC_TF_FORMAT_AUTO) {
        if (has_ext(path, ".vp")) format = VRC_TF_FORMAT_SLICER;
        else if (has_ext(path, ".tfi")) format = VRC_TF_FORMAT_VOREEN;
        else if (has_ext(path, ".itf")) format = VRC_TF_FORMAT_INVIWO;
    }
    if ((rc = vrc__file_open_read(NULL, path, &f, &fsize)) != VRC_OK) return rc;
    if (fsize > VRC_TF_MAX_FILE_BYTES) {
        fclose(f);
        return vrc__error(VRC_ELIMIT, "%s: %llu bytes exceed the limit of %u", path,
                          (unsigned long long)fsize, (unsigned)VRC_TF_MAX_FILE_BYTES);
    }
    buf = (char *)vrc__malloc((size_t)fsize + 1);
    if (!buf) {
        fclose(f);
        return vrc__error(VRC_ENOMEM, "%s: out of memory", path);
    }
    while (got < (size_t)fsize) {
        size_t r = fread(buf + got, 1, (size_t)fsize - got, f);
        if (r == 0) break;
        got += r;
    }
    if (got != (size_t)fsize || ferror(f)) {
        fclose(f);
        free(buf);
        return vrc__error(VRC_EIO, "%s: read error", path);
    }
    fclose(f);
    buf[got] = 0;
    rc = parse_any(out, path, buf, got, format, opts);
    free(buf);
    return rc;
}
