/* lib/gradient_opacity.c - gradient-magnitude opacity: a 1D function of
 * the gradient magnitude that multiplies a TF's scalar opacity (VTK's
 * vtkVolumeProperty::SetGradientOpacity), carried by the vrc_tf. */
#include "gradient_classify.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

int vrc__gop_is_flat(const float *points_xa, size_t n)
{
    size_t i;
    for (i = 0; i < n; i++)
        if (points_xa[2 * i + 1] != 1.0f) return 0;
    return 1;
}

vrc_result vrc__tf_copy_gop(vrc_tf *dst, const vrc_tf *src)
{
    float *p;
    if (!src->n_gop) return VRC_OK;
    p = (float *)vrc__malloc_array(src->n_gop, 2 * sizeof(float));
    if (!p) return vrc__error(VRC_ENOMEM, "vrc_tf: out of memory for the gradient opacity");
    memcpy(p, src->gop, src->n_gop * 2 * sizeof(float));
    free(dst->gop);
    dst->gop = p;
    dst->n_gop = src->n_gop;
    return VRC_OK;
}

vrc_result vrc_tf_with_gradient_opacity(vrc_tf **out, const vrc_tf *tf, const float *points_xa, size_t n)
{
    size_t i;
    vrc_result rc;
    VRC__CHECK_ARG(out != NULL, "out");
    *out = NULL;
    VRC__CHECK_ARG(tf != NULL, "tf");
    VRC__CHECK_ARG(points_xa != NULL || n == 0, "points_xa");
    if (n > VRC_GRADIENT_OPACITY_MAX_POINTS)
        return vrc__error(VRC_EINVAL, "vrc_tf_with_gradient_opacity: %zu points (at most %d)", n,
                          VRC_GRADIENT_OPACITY_MAX_POINTS);
    for (i = 0; i < n; i++) {
        float x = points_xa[2 * i], a = points_xa[2 * i + 1];
        if (!(x >= 0.0f && x < 1e30f) || !(a >= 0.0f && a <= 1.0f))
            return vrc__error(VRC_EINVAL, "vrc_tf_with_gradient_opacity: point %zu (%g, %g): the magnitude must be "
                              ">= 0 and finite, the opacity in [0, 1]", i, (double)x, (double)a);
        if (i > 0 && x < points_xa[2 * i - 2])
            return vrc__error(VRC_EINVAL, "vrc_tf_with_gradient_opacity: point %zu: magnitude %g is before the "
                              "previous %g", i, (double)x, (double)points_xa[2 * i - 2]);
    }
    if (vrc__gop_is_flat(points_xa, n)) n = 0; /* opacity 1 at every magnitude: none */
    rc = vrc_tf_create(out, tf->rgba, tf->entries);
    if (rc != VRC_OK) return rc;
    (*out)->domain = tf->domain;
    (*out)->range[0] = tf->range[0];
    (*out)->range[1] = tf->range[1];
    if (n) {
        vrc_tf src;
        memset(&src, 0, sizeof src);
        src.gop = (float *)points_xa;
        src.n_gop = n;
        rc = vrc__tf_copy_gop(*out, &src);
        if (rc != VRC_OK) {
            vrc_tf_free(*out);
            *out = NULL;
            return rc;
        }
    }
    vrc__clear_error();
    return VRC_OK;
}

size_t vrc_tf_gradient_opacity(const vrc_tf *tf, const float **points_xa)
{
    if (points_xa) *points_xa = tf ? tf->gop : NULL;
    return tf ? tf->n_gop : 0;
}

double vrc__gmag_value(uint32_t code, float gmax, uint32_t domain, const vrc__levels *lv)
{
    double m = (double)code * (double)gmax / 255.0;
    return domain == VRC_TF_DOMAIN_VOXEL ? m * fabs(lv->window[1] - lv->window[0]) : m;
}

/* The piecewise-linear function at x; end values hold outside. At equal x
 * (a step) the later point wins to the right of it, as a TF's points. */
static float eval_xa(const float *p, size_t n, double x)
{
    size_t i;
    if (x <= (double)p[0]) return p[1];
    for (i = 1; i < n; i++) {
        const float *a = p + 2 * (i - 1), *b = p + 2 * i;
        if (x < (double)b[0]) {
            double t = b[0] > a[0] ? (x - (double)a[0]) / ((double)b[0] - (double)a[0]) : 1.0;
            return (float)((double)a[1] + ((double)b[1] - (double)a[1]) * t);
        }
    }
    return p[2 * n - 1];
}

vrc_result vrc__gm_tables_gop(vrc__gm_tables *t, const vrc_tf *tf, const vrc__levels *lv, float gmax)
{
    uint32_t c;
    memset(t, 0, sizeof *t);
    for (c = 0; c < 256; c++) t->gop[c] = eval_xa(tf->gop, tf->n_gop, vrc__gmag_value(c, gmax, tf->domain, lv));
    return VRC_OK;
}

void vrc__gm_tables_free(vrc__gm_tables *t)
{
    free(t->table);
    free(t->row);
    free(t->visible_below);
    memset(t, 0, sizeof *t);
}

static float transparent_rgba[8];
static const vrc_tf transparent_tf = { 2, transparent_rgba, VRC_TF_DOMAIN_RELATIVE, { 0.0, 1.0 }, NULL, 0 };

const vrc_tf *vrc__tf_transparent(void)
{
    return &transparent_tf;
}
