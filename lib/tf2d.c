/* lib/tf2d.c - 2D transfer functions over (density, gradient magnitude):
 * a table sampled from rectangle and triangle widgets with a soft falloff
 * (Kniss, Kindlmann and Hansen's widgets), and its classification tables
 * for a composite. The JSON form is read by tf2d_json.c. */
#include "gradient_classify.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

struct vrc_tf2d {
    vrc_tf2d_axes axes; /* defaults filled in */
    float *rgba;        /* density_bins * magnitude_bins straight RGBA */
};

static int unit_ok(double x)
{
    return x >= 0.0 && x <= 1.0; /* false for NaN */
}

static int finite_ok(double x)
{
    return fabs(x) < 1e300; /* false for NaN and inf */
}

static vrc_result check_axes(vrc_tf2d_axes *a)
{
    if (a->domain != VRC_TF_DOMAIN_RELATIVE && a->domain != VRC_TF_DOMAIN_VOXEL)
        return vrc__error(VRC_EINVAL, "vrc_tf2d: unknown domain %u (0 relative, 1 voxel)", (unsigned)a->domain);
    if (a->density_bins == 0) a->density_bins = 256;
    if (a->magnitude_bins == 0) a->magnitude_bins = 64;
    if (a->density_bins < 2 || a->density_bins > 4096 || a->magnitude_bins < 2 || a->magnitude_bins > 256)
        return vrc__error(VRC_EINVAL, "vrc_tf2d: %u x %u bins (density 2..4096, magnitude 2..256)",
                          (unsigned)a->density_bins, (unsigned)a->magnitude_bins);
    if (a->reserved != 0) return vrc__error(VRC_EINVAL, "vrc_tf2d: reserved must be 0");
    if (a->domain == VRC_TF_DOMAIN_RELATIVE) {
        if (!(a->density_range[0] == 0.0 && (a->density_range[1] == 0.0 || a->density_range[1] == 1.0)))
            return vrc__error(VRC_EINVAL, "vrc_tf2d: a relative table spans the window: density_range must be [0, 1]");
        a->density_range[1] = 1.0;
    } else if (!finite_ok(a->density_range[0]) || !finite_ok(a->density_range[1]) ||
               a->density_range[0] == a->density_range[1] || !finite_ok(a->density_range[1] - a->density_range[0])) {
        return vrc__error(VRC_EINVAL, "vrc_tf2d: density range [%g, %g] is empty or not finite", a->density_range[0],
                          a->density_range[1]);
    }
    if (!(a->magnitude_max > 0.0 && a->magnitude_max < 1e300))
        return vrc__error(VRC_EINVAL, "vrc_tf2d: magnitude_max %g must be > 0 and finite", a->magnitude_max);
    return VRC_OK;
}

static vrc_result check_widget(const vrc_tf2d_widget *w, size_t i)
{
    int c;
    if (w->kind != VRC_TF2D_RECTANGLE && w->kind != VRC_TF2D_TRIANGLE)
        return vrc__error(VRC_EINVAL, "vrc_tf2d: widget %zu: unknown kind %u (1 rectangle, 2 triangle)", i,
                          (unsigned)w->kind);
    if (w->reserved != 0 || w->reserved2 != 0.0f)
        return vrc__error(VRC_EINVAL, "vrc_tf2d: widget %zu: reserved fields must be 0", i);
    if (!finite_ok(w->density[0]) || !finite_ok(w->density[1]) ||
        (w->kind == VRC_TF2D_RECTANGLE ? !(w->density[0] < w->density[1]) : !(w->density[1] > 0.0)))
        return vrc__error(VRC_EINVAL, "vrc_tf2d: widget %zu: density [%g, %g] (a rectangle needs a < b, a triangle "
                          "a half-width > 0)", i, w->density[0], w->density[1]);
    if (!(w->magnitude[0] >= 0.0 && w->magnitude[0] < w->magnitude[1] && finite_ok(w->magnitude[1])))
        return vrc__error(VRC_EINVAL, "vrc_tf2d: widget %zu: magnitude [%g, %g] needs 0 <= lo < hi", i,
                          w->magnitude[0], w->magnitude[1]);
    for (c = 0; c < 4; c++)
        if (!unit_ok(w->rgba[c]))
            return vrc__error(VRC_EINVAL, "vrc_tf2d: widget %zu: rgba[%d] = %g is outside [0, 1]", i, c,
                              (double)w->rgba[c]);
    if (!unit_ok(w->falloff))
        return vrc__error(VRC_EINVAL, "vrc_tf2d: widget %zu: falloff %g is outside [0, 1]", i, (double)w->falloff);
    return VRC_OK;
}

/* 1 in the core of [c - h, c + h], falling linearly to 0 over the outer
 * `f` of the half-width h; 0 outside. */
static double profile(double x, double c, double h, double f)
{
    double u = fabs(x - c) / h;
    if (!(u <= 1.0)) return 0.0;
    if (u <= 1.0 - f) return 1.0;
    return (1.0 - u) / f;
}

/* A widget's opacity factor at (d, m). */
static double widget_at(const vrc_tf2d_widget *w, double d, double m)
{
    double f = (double)w->falloff, lo = w->magnitude[0], hi = w->magnitude[1], h;
    if (w->kind == VRC_TF2D_RECTANGLE) {
        double pm = profile(m, 0.5 * (lo + hi), 0.5 * (hi - lo), f);
        if (pm == 0.0) return 0.0;
        return pm * profile(d, 0.5 * (w->density[0] + w->density[1]), 0.5 * (w->density[1] - w->density[0]), f);
    }
    /* a triangle: cut to [lo, hi] on the magnitude, soft across the density */
    if (!(m >= lo && m <= hi)) return 0.0;
    h = w->density[1] * m / hi; /* it widens with the magnitude */
    if (!(h > 0.0)) return d == w->density[0] ? 1.0 : 0.0;
    return profile(d, w->density[0], h, f);
}

vrc_result vrc_tf2d_from_widgets(vrc_tf2d **out, const vrc_tf2d_axes *axes, const vrc_tf2d_widget *widgets, size_t n)
{
    vrc_tf2d *t;
    vrc_tf2d_axes a;
    vrc_result rc;
    size_t i, k, w, h;
    VRC__CHECK_ARG(out != NULL, "out");
    *out = NULL;
    VRC__CHECK_ARG(axes != NULL, "axes");
    VRC__CHECK_ARG(widgets != NULL || n == 0, "widgets");
    if (n > VRC_TF2D_MAX_WIDGETS)
        return vrc__error(VRC_EINVAL, "vrc_tf2d: %zu widgets (at most %d)", n, VRC_TF2D_MAX_WIDGETS);
    a = *axes;
    if ((rc = check_axes(&a)) != VRC_OK) return rc;
    for (k = 0; k < n; k++)
        if ((rc = check_widget(&widgets[k], k)) != VRC_OK) return rc;
    w = a.density_bins;
    h = a.magnitude_bins;
    t = (vrc_tf2d *)vrc__calloc(1, sizeof *t);
    if (t) t->rgba = (float *)vrc__malloc_array(w * h, 4 * sizeof(float));
    if (!t || !t->rgba) {
        vrc_tf2d_free(t);
        return vrc__error(VRC_ENOMEM, "vrc_tf2d: out of memory");
    }
    t->axes = a;
    for (i = 0; i < w; i++) {
        double d = a.density_range[0] + (double)i / (double)(w - 1) * (a.density_range[1] - a.density_range[0]);
        size_t j;
        for (j = 0; j < h; j++) {
            double m = (double)j / (double)(h - 1) * a.magnitude_max, sum = 0.0, rgb[3] = { 0.0, 0.0, 0.0 };
            float *e = t->rgba + 4 * (i * h + j);
            int c;
            for (k = 0; k < n; k++) {
                double op = (double)widgets[k].rgba[3] * widget_at(&widgets[k], d, m);
                sum += op;
                for (c = 0; c < 3; c++) rgb[c] += op * (double)widgets[k].rgba[c];
            }
            /* overlapping widgets: opacities add (clamped), colours average by opacity */
            for (c = 0; c < 3; c++) e[c] = sum > 0.0 ? (float)(rgb[c] / sum) : 0.0f;
            e[3] = (float)(sum > 1.0 ? 1.0 : sum);
        }
    }
    *out = t;
    vrc__clear_error();
    return VRC_OK;
}

void vrc_tf2d_free(vrc_tf2d *tf)
{
    if (!tf) return;
    free(tf->rgba);
    free(tf);
}

const float *vrc_tf2d_table(const vrc_tf2d *tf, vrc_tf2d_axes *axes)
{
    if (!tf) {
        if (axes) memset(axes, 0, sizeof *axes);
        return NULL;
    }
    if (axes) *axes = tf->axes;
    return tf->rgba;
}

vrc_result vrc__gm_tables_2d(vrc__gm_tables *t, const vrc_tf2d *tf, double step, const vrc__levels *lv, float gmax)
{
    const size_t w = tf->axes.density_bins, h = tf->axes.magnitude_bins;
    uint32_t q, c;
    size_t i, j;
    uint8_t *row_visible;
    memset(t, 0, sizeof *t);
    t->twod = 1;
    t->table = (float *)vrc__malloc_array(w * h, 4 * sizeof(float));
    t->row = (uint32_t *)vrc__malloc_array(lv->levels, sizeof(uint32_t));
    t->visible_below = (uint32_t *)vrc__malloc_array((size_t)lv->levels + 1, sizeof(uint32_t));
    row_visible = (uint8_t *)vrc__calloc(w, 1);
    if (!t->table || !t->row || !t->visible_below || !row_visible) {
        free(row_visible);
        vrc__gm_tables_free(t);
        return vrc__error(VRC_ENOMEM, "out of memory for the 2D TF's tables");
    }
    /* premultiplied, opacity corrected for the step, as vrc__tf_classify */
    for (i = 0; i < w * h; i++) {
        const float *s = tf->rgba + 4 * i;
        float a = vrc__corrected_alpha(s[3], step), *e = t->table + 4 * i;
        e[0] = s[0] * a;
        e[1] = s[1] * a;
        e[2] = s[2] * a;
        e[3] = a;
        if (a != 0.0f) row_visible[i / h] = 1;
    }
    t->visible_below[0] = 0;
    for (q = 0; q < lv->levels; q++) {
        i = vrc__level_entry(w, tf->axes.domain, tf->axes.density_range, lv, q);
        t->row[q] = (uint32_t)(4 * h * i);
        /* a level is visible when its row is at any magnitude (air never) */
        t->visible_below[q + 1] = t->visible_below[q] + (uint32_t)(q > lv->air_q && row_visible[i]);
    }
    for (c = 0; c < 256; c++) {
        double u = vrc__gmag_value(c, gmax, tf->axes.domain, lv) / tf->axes.magnitude_max * (double)(h - 1);
        j = u >= (double)(h - 1) ? h - 1 : u > 0.0 ? (size_t)floor(u + 0.5) : 0; /* NaN: 0 */
        t->col[c] = (uint32_t)j;
    }
    free(row_visible);
    return VRC_OK;
}
