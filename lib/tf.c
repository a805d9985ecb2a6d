/* lib/tf.c - transfer-function tables, control points, opacity correction. */
#include "internal.h"
#include "gradient_classify.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static int unit_ok(float x)
{
    return x >= 0.0f && x <= 1.0f; /* false for NaN */
}

static vrc_result tf_alloc(vrc_tf **out, size_t entries)
{
    vrc_tf *tf = (vrc_tf *)vrc__calloc(1, sizeof *tf);
    if (!tf) return vrc__error(VRC_ENOMEM, "vrc_tf: out of memory");
    tf->rgba = (float *)vrc__malloc_array(entries, 4 * sizeof(float));
    if (!tf->rgba) {
        free(tf);
        return vrc__error(VRC_ENOMEM, "vrc_tf: out of memory for %zu entries", entries);
    }
    tf->entries = entries;
    tf->domain = VRC_TF_DOMAIN_RELATIVE;
    tf->range[0] = 0.0;
    tf->range[1] = 1.0;
    *out = tf;
    return VRC_OK;
}

vrc_result vrc_tf_create(vrc_tf **out, const float *rgba, size_t entries)
{
    size_t i;
    vrc_result rc;
    VRC__CHECK_ARG(out != NULL, "out");
    *out = NULL;
    VRC__CHECK_ARG(rgba != NULL, "rgba");
    if (entries < 2 || entries > VRC_TF_MAX_ENTRIES)
        return vrc__error(VRC_EINVAL, "vrc_tf_create: %zu entries (need 2..%d)", entries, VRC_TF_MAX_ENTRIES);
    for (i = 0; i < 4 * entries; i++)
        if (!unit_ok(rgba[i]))
            return vrc__error(VRC_EINVAL, "vrc_tf_create: entry %zu component %zu = %g is outside [0, 1]",
                              i / 4, i % 4, (double)rgba[i]);
    rc = tf_alloc(out, entries);
    if (rc != VRC_OK) return rc;
    memcpy((*out)->rgba, rgba, entries * 4 * sizeof(float));
    vrc__clear_error();
    return VRC_OK;
}

/* Check a control-point array of `n` points of `stride` floats. */
static vrc_result check_points(const float *pts, size_t n, size_t stride, const char *what)
{
    size_t i, c;
    for (i = 0; i < n; i++) {
        for (c = 0; c < stride; c++)
            if (!unit_ok(pts[i * stride + c]))
                return vrc__error(VRC_EINVAL, "vrc_tf_from_points: %s point %zu value %zu = %g is outside [0, 1]",
                                  what, i, c, (double)pts[i * stride + c]);
        if (i > 0 && pts[i * stride] < pts[(i - 1) * stride])
            return vrc__error(VRC_EINVAL, "vrc_tf_from_points: %s point %zu: x %g is before the previous %g",
                              what, i, (double)pts[i * stride], (double)pts[(i - 1) * stride]);
    }
    return VRC_OK;
}

/* Piecewise-linear value `c` of points at x; end values hold outside. At
 * equal x (a step) the later point wins to the right of it. */
static float eval_points(const float *pts, size_t n, size_t stride, size_t c, float x)
{
    size_t i;
    if (x <= pts[0]) return pts[c];
    for (i = 1; i < n; i++) {
        const float *a = pts + (i - 1) * stride, *b = pts + i * stride;
        if (x < b[0]) {
            float t = b[0] > a[0] ? (x - a[0]) / (b[0] - a[0]) : 1.0f;
            return a[c] + (b[c] - a[c]) * t;
        }
    }
    return pts[(n - 1) * stride + c];
}

vrc_result vrc_tf_from_points(vrc_tf **out, const float *color_xrgb, size_t n_color,
                              const float *opacity_xa, size_t n_opacity, size_t entries)
{
    vrc_result rc;
    size_t i;
    VRC__CHECK_ARG(out != NULL, "out");
    *out = NULL;
    VRC__CHECK_ARG(color_xrgb != NULL || n_color == 0, "color_xrgb");
    VRC__CHECK_ARG(opacity_xa != NULL || n_opacity == 0, "opacity_xa");
    if (entries == 0) entries = 256;
    if (entries < 2 || entries > VRC_TF_MAX_ENTRIES)
        return vrc__error(VRC_EINVAL, "vrc_tf_from_points: %zu entries (need 2..%d)", entries, VRC_TF_MAX_ENTRIES);
    rc = check_points(color_xrgb, n_color, 4, "colour");
    if (rc != VRC_OK) return rc;
    rc = check_points(opacity_xa, n_opacity, 2, "opacity");
    if (rc != VRC_OK) return rc;
    rc = tf_alloc(out, entries);
    if (rc != VRC_OK) return rc;
    for (i = 0; i < entries; i++) {
        float x = (float)i / (float)(entries - 1), *e = (*out)->rgba + 4 * i;
        int c;
        for (c = 0; c < 3; c++) e[c] = n_color ? eval_points(color_xrgb, n_color, 4, (size_t)c + 1, x) : 1.0f;
        e[3] = n_opacity ? eval_points(opacity_xa, n_opacity, 2, 1, x) : 1.0f;
    }
    vrc__clear_error();
    return VRC_OK;
}

void vrc_tf_free(vrc_tf *tf)
{
    if (!tf) return;
    free(tf->gop);
    free(tf->rgba);
    free(tf);
}

size_t vrc_tf_entries(const vrc_tf *tf)
{
    return tf ? tf->entries : 0;
}

const float *vrc_tf_table(const vrc_tf *tf)
{
    return tf ? tf->rgba : NULL;
}

#define corrected_alpha vrc__corrected_alpha

float vrc__corrected_alpha(float a, double step)
{
    if (a >= 1.0f) return 1.0f;
    /* the values pow gives for these (pow(1, s) = 1, pow(y, 1) = y, both
     * exact), without the call: a composite classifies every level */
    if (a == 0.0f) return 0.0f;
    if (step == 1.0) return (float)(1.0 - (1.0 - (double)a));
    return (float)(1.0 - pow(1.0 - (double)a, step));
}

vrc_result vrc_tf_lookup(const vrc_tf *tf, size_t index, double step, float rgba[4])
{
    VRC__CHECK_ARG(tf != NULL, "tf");
    VRC__CHECK_ARG(rgba != NULL, "rgba");
    if (index >= tf->entries)
        return vrc__error(VRC_EINVAL, "vrc_tf_lookup: index %zu >= %zu entries", index, tf->entries);
    if (!(step > 0 && step < 1e6)) return vrc__error(VRC_EINVAL, "vrc_tf_lookup: step %g must be > 0", step);
    memcpy(rgba, tf->rgba + 4 * index, 3 * sizeof(float));
    rgba[3] = corrected_alpha(tf->rgba[4 * index + 3], step);
    vrc__clear_error();
    return VRC_OK;
}

uint32_t vrc_tf_domain(const vrc_tf *tf, double range[2])
{
    if (range) {
        range[0] = tf ? tf->range[0] : 0.0;
        range[1] = tf ? tf->range[1] : 0.0;
    }
    return tf ? tf->domain : 0;
}

vrc_result vrc_tf_with_domain(vrc_tf **out, const vrc_tf *tf, uint32_t domain, const double range[2])
{
    vrc_result rc;
    VRC__CHECK_ARG(out != NULL, "out");
    *out = NULL;
    VRC__CHECK_ARG(tf != NULL, "tf");
    if (domain != VRC_TF_DOMAIN_RELATIVE && domain != VRC_TF_DOMAIN_VOXEL)
        return vrc__error(VRC_EINVAL, "vrc_tf_with_domain: unknown domain %u (0 relative, 1 voxel)", (unsigned)domain);
    if (domain == VRC_TF_DOMAIN_VOXEL) {
        VRC__CHECK_ARG(range != NULL, "range");
        /* |x| < 1e300 also refuses NaN; the span must stay finite */
        if (!(fabs(range[0]) < 1e300 && fabs(range[1]) < 1e300) || range[0] == range[1] ||
            !isfinite(range[1] - range[0]))
            return vrc__error(VRC_EINVAL, "vrc_tf_with_domain: voxel range [%g, %g] is empty or not finite",
                              range[0], range[1]);
    }
    rc = vrc_tf_create(out, tf->rgba, tf->entries);
    if (rc != VRC_OK) return rc;
    if (domain == VRC_TF_DOMAIN_VOXEL) {
        (*out)->domain = VRC_TF_DOMAIN_VOXEL;
        (*out)->range[0] = range[0];
        (*out)->range[1] = range[1];
    }
    rc = vrc__tf_copy_gop(*out, tf); /* gradient opacity travels with the TF */
    if (rc != VRC_OK) {
        vrc_tf_free(*out);
        *out = NULL;
    }
    return rc;
}

/* The entry a level looks up. Relative: the level's density picks the
 * entry directly. Voxel: the level's voxel value is placed in the TF's
 * range (clamped: end entries hold outside it). Both round half up. */
size_t vrc__level_entry(size_t entries, uint32_t domain, const double range[2], const vrc__levels *lv, uint32_t q)
{
    double last = (double)(entries - 1), d = (double)q / (double)(lv->levels - 1), t;
    if (domain != VRC_TF_DOMAIN_VOXEL) return (size_t)floor((double)q * last / (double)(lv->levels - 1) + 0.5);
    t = (lv->window[0] + d * (lv->window[1] - lv->window[0]) - range[0]) / (range[1] - range[0]);
    if (!(t > 0.0)) return 0; /* also NaN, from an unknown (empty) window */
    if (t >= 1.0) return entries - 1;
    return (size_t)floor(t * last + 0.5);
}

static size_t entry_of_level(const vrc_tf *tf, const vrc__levels *lv, uint32_t q)
{
    return vrc__level_entry(tf->entries, tf->domain, tf->range, lv, q);
}

const float *vrc__tf_level_entry(const vrc_tf *tf, const vrc__levels *lv, uint32_t q)
{
    return tf->rgba + 4 * entry_of_level(tf, lv, q);
}

void vrc__tf_classify(const vrc_tf *tf, double step, const vrc__levels *lv, float *lut)
{
    uint32_t q;
    size_t last = (size_t)-1;
    float a_last = 0.0f;
    for (q = 0; q < lv->levels; q++) {
        size_t idx = entry_of_level(tf, lv, q);
        const float *e = tf->rgba + 4 * idx;
        float a;
        /* at 12 and 16 bits many levels share an entry: correct it once */
        if (idx != last) {
            a_last = corrected_alpha(e[3], step);
            last = idx;
        }
        a = q <= lv->air_q ? 0.0f : a_last;
        /* a transparent entry is all zero: the SIMD composite adds it
         * without testing (composite_loop.h), which must add nothing */
        lut[4 * q + 0] = a != 0.0f ? e[0] * a : 0.0f;
        lut[4 * q + 1] = a != 0.0f ? e[1] * a : 0.0f;
        lut[4 * q + 2] = a != 0.0f ? e[2] * a : 0.0f;
        lut[4 * q + 3] = a;
    }
}
