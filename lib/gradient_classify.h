/* lib/gradient_classify.h - classification by density and gradient
 * magnitude: gradient opacity over a 1D TF, or a 2D TF. The cache's
 * composite (composite_loop_gm.h) and the direct raycaster both classify
 * through these inline functions, so the two agree bit for bit. */
#ifndef VRC_GRADIENT_CLASSIFY_H
#define VRC_GRADIENT_CLASSIFY_H

#include "internal.h"

#include <math.h>

/* The tables of one composite with gradient magnitudes (gradient_opacity.c,
 * tf2d.c). */
typedef struct vrc__gm_tables {
    int twod;                 /* 1: a 2D TF; 0: gradient opacity over job->lut */
    float gop[256];           /* gradient opacity of each magnitude code */
    /* 2D: premultiplied RGBA, opacity corrected for the step, of density
     * bin i and magnitude bin j at table + row[q] + 4 * col[code] */
    float *table;
    uint32_t *row;            /* [levels]: 4 * magnitude_bins * the level's density bin */
    uint32_t col[256];        /* magnitude bin of each code */
    uint32_t *visible_below;  /* 2D: [levels + 1], as vrc__composite_job's */
} vrc__gm_tables;

/* The magnitude code of a gradient, scale = 255 / gmax (0 when gmax is 0):
 * the rule of vrc/gradient.h. */
static VRC__ALWAYS_INLINE uint8_t vrc__gmag_code(const float g[3], float scale)
{
    float m = sqrtf(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]), x = m * scale;
    if (!(x > 0.0f)) return 0;
    if (x >= 255.0f) return 255;
    return (uint8_t)(x + 0.5f);
}

/* 255 / gmax in float, 0 for gmax 0. */
static inline float vrc__gmag_scale(float gmax)
{
    return gmax > 0.0f ? 255.0f / gmax : 0.0f;
}

/* The entry of a sample of level q (not air) and magnitude code `code`:
 * NULL when it is transparent, else its premultiplied RGBA (in buf for
 * gradient opacity). `twod` is a compile-time constant in the loops. */
static VRC__ALWAYS_INLINE const float *vrc__gm_entry(const vrc__gm_tables *t, const float *lut, uint32_t q,
                                                     uint32_t code, float *buf, const int twod)
{
    if (twod) {
        const float *e = t->table + t->row[q] + 4 * t->col[code];
        return e[3] == 0.0f ? NULL : e;
    } else {
        const float *s = lut + 4 * (size_t)q;
        float g;
        if (s[3] == 0.0f) return NULL;
        g = t->gop[code];
        buf[3] = s[3] * g;
        if (buf[3] == 0.0f) return NULL;
        buf[0] = s[0] * g;
        buf[1] = s[1] * g;
        buf[2] = s[2] * g;
        return buf;
    }
}

/* gradient_magnitude.c: the gmax of a volume (kept by it), and of a build
 * of it with these threads. */
float vrc__volume_gradient_max(const vrc_volume *v, int threads);
/* VRC_EUNSUPPORTED (from fn) when v is a brick without the whole's gmax:
 * its own would quantize differently from the whole's. */
vrc_result vrc__gradient_scale_check(const vrc_volume *v, const char *fn);

/* gradient_opacity.c: the tables of gradient opacity for `tf` over a cache
 * of these levels and gmax; tf2d.c: those of a 2D TF (corrected for step).
 * Free with vrc__gm_tables_free. */
vrc_result vrc__gm_tables_gop(vrc__gm_tables *t, const vrc_tf *tf, const vrc__levels *lv, float gmax);
vrc_result vrc__gm_tables_2d(vrc__gm_tables *t, const vrc_tf2d *tf, double step, const vrc__levels *lv, float gmax);
void vrc__gm_tables_free(vrc__gm_tables *t);
/* 1 when every point's opacity is 1 (n = 0 too): a function that changes
 * nothing, which a TF does not carry, so it composites on any cache. */
int vrc__gop_is_flat(const float *points_xa, size_t n);
/* Copy src's gradient opacity points (if any) into dst. */
vrc_result vrc__tf_copy_gop(vrc_tf *dst, const vrc_tf *src);
/* The magnitude, in a TF's units per world unit, of code c. */
double vrc__gmag_value(uint32_t code, float gmax, uint32_t domain, const vrc__levels *lv);

/* A fully transparent 1D TF, for the tables of a 2D TF composite, whose
 * 1D lookups are never made. */
const vrc_tf *vrc__tf_transparent(void);

/* tf.c: opacity corrected for a step, and the entry of `entries` a level
 * looks up in a table of that domain and range (the rule of vrc/tf.h). */
float vrc__corrected_alpha(float a, double step);
size_t vrc__level_entry(size_t entries, uint32_t domain, const double range[2], const vrc__levels *lv, uint32_t q);

/* composite_gm.c: vrc_composite and vrc_render_direct of a TF with
 * gradient opacity (tf) or a 2D TF (tf2d; tf NULL). */
vrc_result vrc__composite_gm(vrc_image *image, const vrc_cache *cache, const vrc_tf *tf, const vrc_tf2d *tf2d,
                             const vrc_composite_options *opts);
/* Refuse what gradient classification does not support (a mix, depth out). */
vrc_result vrc__gm_check_options(const vrc__composite_params *p, const char *fn);
/* render_direct.c: the direct raycaster of either; gm tables made there. */
vrc_result vrc__render_direct_any(vrc_image *image, const vrc_volume *volume, const vrc_camera *camera,
                                  const vrc_tf *tf, const vrc_tf2d *tf2d, const vrc_build_options *build_opts,
                                  const vrc_composite_options *opts);

#endif /* VRC_GRADIENT_CLASSIFY_H */
