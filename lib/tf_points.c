/* lib/tf_points.c - control points as the transfer-function readers
 * collect them, and their sampling into a table (see tf_points.h). */
#include "tf_points.h"
#include "gradient_classify.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void vrc__tfpts_init(vrc__tfpts *p, const char *name)
{
    memset(p, 0, sizeof *p);
    p->name = name;
}

void vrc__tfpts_free(vrc__tfpts *p)
{
    free(p->color);
    free(p->alpha);
    free(p->gop);
    p->color = p->alpha = p->gop = NULL;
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

vrc_result vrc__tfpts_gradient(vrc__tfpts *p, double x, double a, const char *where)
{
    vrc_result rc;
    double *e;
    if (!(x >= 0.0 && x < 1e30))
        return vrc__error(VRC_EFORMAT, "%s: %s: the gradient magnitude %g must be >= 0 and finite", p->name, where, x);
    if (p->n_gop && x < p->gop[2 * p->n_gop - 2])
        return vrc__error(VRC_EFORMAT, "%s: %s: gradient magnitude %g is before the previous point's", p->name, where, x);
    if (p->n_gop == VRC_GRADIENT_OPACITY_MAX_POINTS)
        return vrc__error(VRC_ELIMIT, "%s: more than %d gradient opacity points", p->name,
                          VRC_GRADIENT_OPACITY_MAX_POINTS);
    if ((rc = check_unit(p, &a, "gradient opacity", where)) != VRC_OK) return rc;
    if ((rc = grow(p, &p->gop, &p->cap_gop, p->n_gop, 2)) != VRC_OK) return rc;
    e = p->gop + 2 * p->n_gop++;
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

/* Map x of n points of `stride` doubles from their own min..max onto 0..1. */
static void normalize_points(double *pts, size_t n, size_t stride)
{
    double lo, hi;
    size_t i;
    if (n == 0) return;
    lo = hi = pts[0];
    for (i = 1; i < n; i++) {
        if (pts[i * stride] < lo) lo = pts[i * stride];
        if (pts[i * stride] > hi) hi = pts[i * stride];
    }
    for (i = 0; i < n; i++) pts[i * stride] = hi > lo ? (pts[i * stride] - lo) / (hi - lo) : 0.0;
}

void vrc__tfpts_normalize(vrc__tfpts *p)
{
    normalize_points(p->color, p->n_color, 4);
    normalize_points(p->alpha, p->n_alpha, 2);
    p->has_range = 1;
    p->range[0] = 0.0;
    p->range[1] = 1.0;
    p->domain = VRC_TF_DOMAIN_RELATIVE;
}

vrc_result vrc__tfpts_place(vrc__tfpts *p, double lo, double hi, const char *what)
{
    size_t i;
    if (!(fabs(lo) < 1e300 && fabs(hi) < 1e300) || lo == hi || !isfinite(hi - lo))
        return vrc__error(VRC_EFORMAT, "%s: %s [%g, %g] is empty or not finite", p->name, what, lo, hi);
    for (i = 0; i < p->n_color; i++) p->color[4 * i] = lo + p->color[4 * i] * (hi - lo);
    for (i = 0; i < p->n_alpha; i++) p->alpha[2 * i] = lo + p->alpha[2 * i] * (hi - lo);
    if (p->has_mask) {
        /* an open side (+-1e300) stays open */
        if (fabs(p->mask[0]) < 1e300) p->mask[0] = lo + p->mask[0] * (hi - lo);
        if (fabs(p->mask[1]) < 1e300) p->mask[1] = lo + p->mask[1] * (hi - lo);
        if (hi < lo) {
            double t = p->mask[0];
            p->mask[0] = p->mask[1];
            p->mask[1] = t;
        }
    }
    p->has_range = 1;
    p->range[0] = lo;
    p->range[1] = hi;
    p->domain = VRC_TF_DOMAIN_VOXEL;
    return VRC_OK;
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
    if (!isfinite(hi - lo) || hi == lo)
        return vrc__error(VRC_EFORMAT, "%s: the table's x interval [%g, %g] is empty or too wide", p->name, lo, hi);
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
    if (rc == VRC_OK && p->n_gop) { /* the gradient opacity travels with the TF */
        float *g = (float *)vrc__malloc_array(p->n_gop, 2 * sizeof(float));
        if (!g) {
            vrc_tf_free(*out);
            *out = NULL;
            return vrc__error(VRC_ENOMEM, "%s: out of memory", p->name);
        }
        for (i = 0; i < 2 * p->n_gop; i++) g[i] = (float)p->gop[i];
        if (vrc__gop_is_flat(g, p->n_gop)) { /* Slicer's usual "4 0 1 255 1": no gradient opacity */
            free(g);
        } else {
            (*out)->gop = g;
            (*out)->n_gop = p->n_gop;
        }
    }
    if (rc == VRC_OK && p->domain == VRC_TF_DOMAIN_VOXEL) {
        /* the table's x are voxel values: it spans lo..hi of them */
        (*out)->domain = VRC_TF_DOMAIN_VOXEL;
        (*out)->range[0] = lo;
        (*out)->range[1] = hi;
    }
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

void vrc__names_add(vrc__names *l, const char *name)
{
    size_t n = strlen(l->text);
    l->count++;
    if (l->full) return; /* the list already ends in "..." */
    if (n + strlen(name) + 8 >= sizeof l->text) {
        snprintf(l->text + n, sizeof l->text - n, "%s...", l->count > 1 ? ", " : "");
        l->full = 1;
    } else
        snprintf(l->text + n, sizeof l->text - n, "%s\"%s\"", l->count > 1 ? ", " : "", name);
}

vrc_result vrc__tf_no_such_name(const vrc__tfpts *p, const char *want, const vrc__names *names)
{
    if (names->count == 0)
        return vrc__error(VRC_EINVAL, "%s: no preset named \"%.60s\" (its presets have no names)", p->name, want);
    return vrc__error(VRC_EINVAL, "%s: no preset named \"%.60s\" (the file has %s)", p->name, want, names->text);
}

vrc_result vrc__tf_no_names(const vrc__tfpts *p, const char *want, const char *format)
{
    return vrc__error(VRC_EINVAL, "%s: a %s holds one transfer function, so it has no preset \"%.60s\" (names "
                      "pick from ParaView preset lists and Slicer presets.xml or .vp.json)", p->name, format, want);
}
