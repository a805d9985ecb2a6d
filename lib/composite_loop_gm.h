/* lib/composite_loop_gm.h - the composite loop of a classification by
 * density and gradient magnitude (gradient opacity over a 1D TF, or a 2D
 * TF; gradient_classify.h), instantiated by each store beside the plain
 * loop of composite_loop.h, with the same store macros:
 *   VRC__STORE_RECORD_BYTES, VRC__STORE_TERMS(job, sg, j, d, s, packed)
 * It gives `composite_rows_gm(job, y0, y1)`, which the store's rows
 * function calls when job->gm is set. One TF (no VRC_MIX_*), no level
 * tracking (composite states refuse these TFs); the encoding, lazy
 * shading, density depth and the kind of table are compile-time
 * constants of each specialized loop.
 *
 * Each sample is classified exactly as vrc_render_direct does
 * (vrc__gm_entry), skipped when transparent, then composited with the
 * same step (composite_step.h). Included after composite_loop.h, whose
 * sort_hidden_row gives the hidden rays their pixel. */
#include "composite_step.h"
#include "gradient_classify.h"
#include "lazy_shading.h"
#include "segments.h"

static VRC__ALWAYS_INLINE void composite_rows_gm_impl(const vrc__composite_job *job, int32_t y0, int32_t y1,
                                                       const int packed, const int lazy, const int wide,
                                                       const int twod)
{
    const vrc_cache *c = job->cache;
    const vrc__gm_tables *gt = job->gm;
    const uint8_t *gmag = c->gmag;
    const float term = job->termination;
    const int32_t step = job->x_step;
    float hidden_px[4]; /* the pixel of a ray with nothing visible, from the same finish as any ray */
    int32_t y, xc, visible[COMPOSITE_CHUNK], n_visible, i;
    (void)lazy;
    {
        vrc__acc a0 = VRC__ACC_INIT;
        vrc__acc_finish(&a0, job->background, hidden_px);
    }
    for (y = y0; y < y1; y++) {
        const size_t row = (size_t)y * (size_t)c->width;
        float *const pixel_row = job->pixels + 4 * ((size_t)y * (size_t)job->stride);
        for (xc = job->x0; xc < job->x1; xc += COMPOSITE_CHUNK * step) {
            const int32_t xe = job->x1 - xc > COMPOSITE_CHUNK * step ? xc + COMPOSITE_CHUNK * step : job->x1;
            /* the rays the TF hides wholly, or that hold no sample, in a
             * function of their own (composite_loop.h), then the rest */
            n_visible = sort_hidden_row(c, row, wide, job->visible_below, xc, xe, step, pixel_row, hidden_px, visible,
                                        NULL);
            for (i = 0; i < n_visible; i++) {
                size_t r = row + (size_t)visible[i];
                float *px = pixel_row + 4 * (size_t)visible[i];
                vrc__acc acc = VRC__ACC_INIT;
                vrc__seg sg;
#if VRC__STORE_RECORD_BYTES
                vrc__lazy_ray lr;
                if (lazy) vrc__lazy_ray_start(&lr, r);
#endif
                vrc__seg_start(&sg, c, r, packed);
                while (vrc__seg_next(&sg, job->visible_below, packed, wide)) {
                    const uint8_t *codes = gmag + sg.first;
                    uint32_t j;
#if VRC__STORE_RECORD_BYTES
                    if (lazy) vrc__seg_records_any(&sg, vrc__lazy_records_fast(job, &lr, &sg), packed);
#endif
                    for (j = 0; j < sg.n; j++) {
                        float buf[4];
                        const float *e =
                            vrc__gm_entry(gt, job->lut, vrc__seg_density(&sg, j, wide), codes[j], buf, twod);
                        if (!e) continue;
#if VRC__STORE_RECORD_BYTES
                        {
                            float d, s;
                            VRC__STORE_TERMS(job, sg, j, d, s, packed);
                            if (vrc__acc_add(&acc, e, d, s, term)) goto done;
                        }
#else
                        if (vrc__acc_add_unshaded(&acc, e, term)) goto done;
#endif
                    }
                }
            done:
                vrc__acc_finish(&acc, job->background, px);
            }
        }
    }
}

/* The specialized loops of one density depth and kind of table. */
static VRC__ALWAYS_INLINE void composite_rows_gm_depth(const vrc__composite_job *job, int32_t y0, int32_t y1,
                                                        const int wide, const int twod)
{
    const int packed = job->cache->encoding == VRC_ENCODING_PACKED;
    const int lazy = job->cache->segment_state != NULL;
    if (!packed && !lazy) composite_rows_gm_impl(job, y0, y1, 0, 0, wide, twod);
    else if (packed && !lazy) composite_rows_gm_impl(job, y0, y1, 1, 0, wide, twod);
#if VRC__STORE_RECORD_BYTES
    else if (!packed) composite_rows_gm_impl(job, y0, y1, 0, 1, wide, twod);
    else composite_rows_gm_impl(job, y0, y1, 1, 1, wide, twod);
#else
    else composite_rows_gm_impl(job, y0, y1, packed, 0, wide, twod);
#endif
}

static void composite_rows_gm(const vrc__composite_job *job, int32_t y0, int32_t y1)
{
    const int wide = vrc__wide_density(job->cache->density_bits), twod = job->gm->twod;
    if (wide) {
        if (twod) composite_rows_gm_depth(job, y0, y1, 1, 1);
        else composite_rows_gm_depth(job, y0, y1, 1, 0);
    } else if (twod) {
        composite_rows_gm_depth(job, y0, y1, 0, 1);
    } else {
        composite_rows_gm_depth(job, y0, y1, 0, 0);
    }
}
