/* lib/composite_loop.h - the composite loop, instantiated by each store.
 *
 * A store file defines, before including this header:
 *   VRC__STORE_RECORD_BYTES  bytes of one record (0: unshaded)
 *   VRC__STORE_TERMS(job, sg, j, d, s, packed)  the diffuse and specular
 *                            terms of sample j of segment sg (see
 *                            segments.h), `packed` the walk's encoding
 * and gets `composite_rows_impl(job, y0, y1, packed, lazy, dual, wide)`,
 * whose last four arguments it passes as constants, so the compiler makes
 * one specialized loop per combination: no function pointer or branch on
 * the encoding or the density depth per sample. */
#include "composite_step.h"
#include "lazy_shading.h"
#include "segments.h"

/* Rays of a row taken at a time: the hidden ones are filled, the others
 * listed for the sample loop. */
#define COMPOSITE_CHUNK 256

/* PLAIN's lines of segment g and sample `at` (a global index): the
 * segment's range, the densities and the records there. */
static VRC__ALWAYS_INLINE void plain_prefetch(const vrc_cache *c, uint64_t g, uint64_t at, const int wide)
{
#if defined(__GNUC__)
    if (wide) {
        __builtin_prefetch(c->segment_range16 + 2 * g);
        __builtin_prefetch(c->density16 + at);
    } else {
        __builtin_prefetch(c->segment_range + 2 * g);
        __builtin_prefetch(c->density + at);
    }
    if (c->shade) __builtin_prefetch(c->shade + 2 * at);
#else
    (void)c; (void)g; (void)at; (void)wide;
#endif
}

/* A coarse pass's rays lie k apart, each one's lines far from the last
 * one's, where no hardware prefetcher follows: ask for the lines where a
 * ray some places ahead begins (its first segment's range, densities and
 * records). */
#define GRID_PREFETCH_AHEAD 4
static VRC__ALWAYS_INLINE void ray_prefetch(const vrc_cache *c, size_t r, const int packed, const int wide)
{
    const uint64_t g = vrc__offset(&c->ray_segment, r);
    if (!packed) {
        plain_prefetch(c, g, vrc__offset(&c->ray_sample, r), wide);
        return;
    }
#if defined(__GNUC__)
    if (wide) __builtin_prefetch(c->segment_range16 + 3 * g);
    else __builtin_prefetch(c->segment_range + 3 * g);
    __builtin_prefetch(c->packed + vrc__offset(&c->ray_byte, r));
#endif
}

/* A narrow edit's listed rays resume where their records stand, each far
 * from the last, where no hardware prefetcher follows: ask for the lines
 * there (PLAIN: the segment's range, the densities and records at the
 * record's sample) of the ray some places ahead (job->resume_prefetch). A
 * PACKED ray's place in its stream takes a walk over its segments: not
 * asked for. */
#define RESUME_PREFETCH_AHEAD 4
static VRC__ALWAYS_INLINE void resume_prefetch(const vrc__composite_job *job, size_t r, const int wide)
{
    const vrc_cache *c = job->cache;
    const vrc__resume *q = job->resume + r;
    if (q->gen == job->resume_gen)
        plain_prefetch(c, vrc__offset(&c->ray_segment, r) + q->segment,
                       vrc__offset(&c->ray_sample, r) + (uint64_t)q->segment * VRC__SEGMENT + q->sample, wide);
}

/* Every ray of [xc, xe) (by step) listed in `visible`; returns how many. */
static int32_t list_all(int32_t xc, int32_t xe, int32_t step, int32_t *visible)
{
    int32_t x, n = 0;
    for (x = xc; x < xe; x += step) visible[n++] = x;
    return n;
}

/* The rays of [xc, xe) (by step) the TF hides wholly, or that hold no
 * sample (most rays of a sparse view), get the background pixel; the
 * others are listed in `visible`, and counted. With `masks` (a composite
 * state's ray masks of the row), only the rays that hold no sample are
 * passed, their bins none: the others' bins come from their walk. `range`
 * is the row's ray density ranges (lo, hi a ray, lo > hi when empty; 16-bit
 * when wide), NULL when the cache has none (then every ray is listed).
 * A function of its own, its values in registers: inside the big loop they
 * sat on the stack, and each ray waited for the last pixel store before
 * reading them again (the clear TF took 2.8x as long). */
static VRC__NOINLINE int32_t sort_hidden(const void *range, const int wide, const uint32_t *vb, int32_t xc,
                                         int32_t xe, int32_t step, float *pixel_row, const float *hidden_px,
                                         int32_t *visible, uint64_t *masks)
{
    const uint8_t *const r8 = (const uint8_t *)range;
    const uint16_t *const r16 = (const uint16_t *)range;
    int32_t x, n = 0;
#if VRC__SIMD
    const __m128 h = _mm_loadu_ps(hidden_px);
#else
    const float h0 = hidden_px[0], h1 = hidden_px[1], h2 = hidden_px[2], h3 = hidden_px[3];
#endif
    if (!range) return list_all(xc, xe, step, visible);
    for (x = xc; x < xe; x += step) {
        const uint32_t lo = wide ? r16[2 * x] : r8[2 * x], hi = wide ? r16[2 * x + 1] : r8[2 * x + 1];
        if (masks ? lo > hi : !vrc__seg_visible(vb, lo, hi)) {
            float *q = pixel_row + 4 * (size_t)x;
            if (masks) masks[x] = 0;
#if VRC__SIMD
            _mm_storeu_ps(q, h);
#else
            q[0] = h0;
            q[1] = h1;
            q[2] = h2;
            q[3] = h3;
#endif
        } else {
            visible[n++] = x;
        }
    }
    return n;
}

/* sort_hidden over row `row`'s ray ranges at the cache's density depth. */
static VRC__ALWAYS_INLINE int32_t sort_hidden_row(const vrc_cache *c, size_t row, const int wide, const uint32_t *vb,
                                                  int32_t xc, int32_t xe, int32_t step, float *pixel_row,
                                                  const float *hidden_px, int32_t *visible, uint64_t *masks)
{
    if (wide)
        return sort_hidden(c->ray_range16 ? c->ray_range16 + 2 * row : NULL, 1, vb, xc, xe, step, pixel_row,
                           hidden_px, visible, masks);
    return sort_hidden(c->ray_range ? c->ray_range + 2 * row : NULL, 0, vb, xc, xe, step, pixel_row, hidden_px,
                       visible, masks);
}

/* A composite state's resume records (composite_state.c): ray's record rs
 * at sample `sample` of its segment `segment` (from its first), from the
 * accumulator there (the scalar form; the SSE2 one holds the same values). */
static VRC__ALWAYS_INLINE void resume_save(vrc__resume *rs, const vrc__composite_job *job, uint64_t segment,
                                           uint32_t sample, const vrc__acc *a)
{
    rs->c[0] = a->r;
    rs->c[1] = a->g;
    rs->c[2] = a->b;
    rs->c[3] = a->a;
    rs->t = a->t;
    rs->segment = (uint32_t)segment;
    rs->sample = sample;
    rs->gen = job->resume_gen;
}

static VRC__ALWAYS_INLINE void resume_load(const vrc__resume *rs, vrc__acc *a)
{
    a->r = rs->c[0];
    a->g = rs->c[1];
    a->b = rs->c[2];
    a->a = rs->c[3];
    a->t = rs->t;
}

/* The bins of samples [from, to) of the segment. Apart from the compositing
 * loop, which they would slow (a composite state's segments are walked
 * again from the first level cache). */
static VRC__ALWAYS_INLINE uint64_t seg_bins(const vrc__seg *sg, uint32_t from, uint32_t to, uint32_t shift,
                                            const int wide)
{
    uint64_t m = 0;
    uint32_t j;
    for (j = from; j < to; j++) m |= (uint64_t)1 << (vrc__seg_density(sg, j, wide) >> shift);
    return m;
}

/* The first of samples [from, n) of the segment with a level in `bins`, or n. */
static VRC__ALWAYS_INLINE uint32_t seg_first_in(const vrc__seg *sg, uint32_t from, uint64_t bins, uint32_t shift,
                                                const int wide)
{
    uint32_t j;
    for (j = from; j < sg->n; j++)
        if (((uint64_t)1 << (vrc__seg_density(sg, j, wide) >> shift)) & bins) break;
    return j;
}

/* vrc__mask_skipped of the skipped segments [from, to), making the record
 * *rs at the first of them whose density range meets the resume bins, if
 * one does (the accumulator is the same before each: they add nothing);
 * *rs is then NULL. With no record to make (*rs NULL), vrc__mask_skipped. */
static VRC__ALWAYS_INLINE uint64_t resume_skipped(vrc__resume **rs, const vrc__composite_job *job,
                                                  const vrc_cache *c, uint64_t first, uint64_t from, uint64_t to,
                                                  uint32_t shift, const int packed, const int wide, const vrc__acc *a)
{
    uint64_t m = 0, k;
    if (!*rs) return vrc__mask_skipped(c, from, to, shift, packed, wide);
    for (k = from; k < to; k++) {
        const uint64_t bins = vrc__mask_skipped(c, k, k + 1, shift, packed, wide);
        if (*rs && (bins & job->resume_bins)) {
            resume_save(*rs, job, k - first, 0, a);
            *rs = NULL;
        }
        m |= bins;
    }
    return m;
}

static VRC__ALWAYS_INLINE void composite_rows_impl(const vrc__composite_job *job, int32_t y0, int32_t y1,
                                                    const int packed, const int lazy, const int dual,
                                                    const int wide, const int track, const int simd)
{
    const vrc_cache *c = job->cache;
    const float term = job->termination, t_stop = 1.0f - term;
    const uint32_t shift = job->mask_shift;
    const int32_t step = job->x_step;
    /* the job's fields the loops read, as locals: the pixel stores cannot
     * make the compiler read them again */
    const uint32_t *const vb = job->visible_below;
    const int prefetch_resumes = track && !packed && job->resume_prefetch && job->columns;
    const float *const lut = job->lut;
    float hidden_px[4]; /* the pixel of a ray with nothing visible, from the same finish as any ray */
    int32_t y, xc, visible[COMPOSITE_CHUNK], n_visible, i;
    (void)lazy;
    (void)shift;
    (void)simd;
    (void)t_stop;
    {
        vrc__acc a0 = VRC__ACC_INIT, a1 = VRC__ACC_INIT;
        if (!dual) vrc__acc_finish(&a0, job->background, hidden_px);
        else vrc__acc_finish_post(&a0, &a1, job->background, job->mix_weight, hidden_px);
#if VRC__SIMD
        if (simd && !dual) {
            vrc__acc4 a4;
            vrc__acc4_start(&a4);
            vrc__acc4_finish(&a4, job->background, hidden_px);
        }
#endif
    }
    for (y = y0; y < y1; y++) {
        const size_t row = (size_t)y * (size_t)c->width;
        float *const pixel_row = job->pixels + 4 * ((size_t)y * (size_t)job->stride);
        for (xc = job->x0; xc < job->x1; xc += COMPOSITE_CHUNK * step) {
            const int32_t xe = job->x1 - xc > COMPOSITE_CHUNK * step ? xc + COMPOSITE_CHUNK * step : job->x1;
            /* First the rays the TF makes wholly transparent (or that hold no
             * sample: most rays of a sparse view), in a function of their own;
             * a composite state walks every ray with a sample for its bins, or
             * the rays it lists (a narrow edit's). Then the rest. */
            const int32_t *cols = visible; /* the rays of the sample loop */
            if (track && job->columns) {
                cols = job->columns;
                n_visible = job->n_columns;
            } else {
                n_visible = sort_hidden_row(c, row, wide, vb, xc, xe, step, pixel_row, hidden_px, visible,
                                            track ? job->ray_mask + row : NULL);
            }
            for (i = 0; i < n_visible; i++) {
                const size_t r = row + (size_t)cols[i];
                if (step > 1 && i + GRID_PREFETCH_AHEAD < n_visible)
                    ray_prefetch(c, row + (size_t)cols[i + GRID_PREFETCH_AHEAD], packed, wide);
                if (prefetch_resumes && i + RESUME_PREFETCH_AHEAD < n_visible)
                    resume_prefetch(job, row + (size_t)cols[i + RESUME_PREFETCH_AHEAD], wide);
                float *px = pixel_row + 4 * (size_t)cols[i];
                vrc__acc acc = VRC__ACC_INIT, acc2 = VRC__ACC_INIT;
#if VRC__SIMD
                vrc__acc4 acc4;
                vrc__acc4_start(&acc4);
#endif
                int done1 = 0, done2 = !dual;
                vrc__seg sg;
#if VRC__STORE_RECORD_BYTES
                vrc__lazy_ray lr;
                if (lazy) vrc__lazy_ray_start(&lr, r);
#endif
                uint64_t mask = 0, seen = 0; /* track: the levels' bins; segments accounted for */
                /* track: the resume record still to make (NULL: none), and where the walk
                 * resumes (segment k0 from sample j0) */
                vrc__resume *rs = NULL;
                uint64_t first = 0, k0 = UINT64_MAX;
                /* the sample (a size_t: it indexes the segment's arrays with no 32-bit
                 * wrap to keep, so a composite state's loop takes one counter, not two:
                 * 0.95x of its time), and where the segment's walk began */
                size_t j = 0;
                uint32_t j0 = 0, j_first = 0;
                vrc__seg_start(&sg, c, r, packed);
                if (track) seen = first = sg.next;
                if (track && !dual && job->resume) {
                    vrc__resume *q = job->resume + r;
                    if (q->gen != job->resume_gen) {
                        rs = q;
                    } else if (job->resume_use) {
                        /* the bins before the record are the old ones: none of them changed */
                        k0 = first + q->segment;
                        j0 = q->sample;
                        vrc__seg_skip_to(&sg, k0, packed, wide);
                        seen = k0;
                        mask = job->ray_mask[r] & ~job->resume_bins;
                        resume_load(q, &acc);
#if VRC__SIMD
                        if (simd) vrc__acc4_set(&acc4, &acc);
#endif
                    }
                }
                while (vrc__seg_next_bmi2(&sg, vb, packed, wide, simd == VRC__STEP_AVX2)) {
                    /* samples [j, j_stop) in the loop; j_stop short of the segment's end
                     * at the sample whose resume record is made there */
                    size_t j_stop = sg.n;
                    j_first = 0;
                    if (track) {
#if VRC__SIMD
                        if (rs && simd && !dual) vrc__acc4_get(&acc4, &acc);
#endif
                        mask |= resume_skipped(&rs, job, c, first, seen, sg.index, shift, packed, wide, &acc);
                        seen = sg.index + 1;
                        if (sg.index == k0) j_first = j0;
                        if (rs) j_stop = seg_first_in(&sg, j_first, job->resume_bins, shift, wide);
                    }
                    j = j_first;
#if VRC__STORE_RECORD_BYTES
                    if (lazy) vrc__seg_records_any(&sg, vrc__lazy_records_fast(job, &lr, &sg), packed);
#endif
                    for (;;) {
#if VRC__SIMD
                        if (simd && !dual) {
                            /* No test for transparency: a transparent entry is all zero (vrc__tf_classify)
                             * and adds exactly nothing, where a branch the TF makes unpredictable costs
                             * more than the step. */
                            for (; j < j_stop; j++) {
                                const uint32_t q = vrc__seg_density(&sg, j, wide);
                                const float *e = lut + 4 * (size_t)q;
#if VRC__STORE_RECORD_BYTES
                                __m128 D, S;
                                VRC__STORE_TERMS4(job, sg, j, D, S, packed);
                                if (vrc__acc4_add(&acc4, e, D, S, t_stop)) goto terminated;
#else
                                if (vrc__acc4_add_unshaded(&acc4, e, t_stop)) goto terminated;
#endif
                            }
                            if (j_stop == sg.n) break;
                            vrc__acc4_get(&acc4, &acc);
                        } else
#endif
                        {
                            for (; j < j_stop; j++) {
                                const uint32_t q = vrc__seg_density(&sg, j, wide);
                                const float *e = lut + 4 * (size_t)q;
                                if (!dual) {
                                    if (e[3] == 0.0f) continue;
#if VRC__STORE_RECORD_BYTES
                                    {
                                        float d, s;
                                        VRC__STORE_TERMS(job, sg, j, d, s, packed);
                                        if (vrc__acc_add(&acc, e, d, s, term)) goto terminated;
                                    }
#else
                                    if (vrc__acc_add_unshaded(&acc, e, term)) goto terminated;
#endif
                                } else {
                                    const float *e2 = job->lut2 + 4 * (size_t)q;
                                    if (e[3] == 0.0f && e2[3] == 0.0f) continue;
#if VRC__STORE_RECORD_BYTES
                                    {
                                        float d, s;
                                        VRC__STORE_TERMS(job, sg, j, d, s, packed);
                                        if (!done1 && e[3] != 0.0f) done1 = vrc__acc_add(&acc, e, d, s, term);
                                        if (!done2 && e2[3] != 0.0f) done2 = vrc__acc_add(&acc2, e2, d, s, term);
                                    }
#else
                                    if (!done1 && e[3] != 0.0f) done1 = vrc__acc_add_unshaded(&acc, e, term);
                                    if (!done2 && e2[3] != 0.0f) done2 = vrc__acc_add_unshaded(&acc2, e2, term);
#endif
                                    if (done1 && done2) goto terminated;
                                }
                            }
                            if (j_stop == sg.n) break;
                        }
                        /* the record before sample j_stop, then the rest of the segment */
                        resume_save(rs, job, sg.index - first, j_stop, &acc);
                        rs = NULL;
                        j_stop = sg.n;
                    }
                    if (track) {
                        /* a segment passed whole: its bins, taken from its samples once
                         * for the state (the segment is this ray's: no other thread
                         * writes them) */
                        if (j_first == 0 && job->segment_bins) {
                            uint64_t m = job->segment_bins[sg.index];
                            if (!m) job->segment_bins[sg.index] = m = seg_bins(&sg, 0, sg.n, shift, wide);
                            mask |= m;
                        } else {
                            mask |= seg_bins(&sg, j_first, sg.n, shift, wide);
                        }
                    }
                }
                if (track) {
#if VRC__SIMD
                    if (rs && simd && !dual) vrc__acc4_get(&acc4, &acc);
#endif
                    mask |= resume_skipped(&rs, job, c, first, seen, sg.seg_end, shift, packed, wide, &acc);
                }
                goto done;
            terminated: /* at sample j of the segment: its bins up to there */
                if (track) mask |= seg_bins(&sg, j_first, j + 1, shift, wide);
            done:
                if (track) job->ray_mask[r] = mask;
#if VRC__SIMD
                if (simd && !dual) {
                    vrc__acc4_finish(&acc4, job->background, px);
                    continue;
                }
#endif
                if (!dual) vrc__acc_finish(&acc, job->background, px);
                else vrc__acc_finish_post(&acc, &acc2, job->background, job->mix_weight, px);
            }
            if (track && job->columns) break; /* the row's listed columns: done */
        }
    }
}

/* The specialized loops of one density depth (and tracking or not). */
static VRC__ALWAYS_INLINE void composite_rows_depth(const vrc__composite_job *job, int32_t y0, int32_t y1,
                                                     const int wide, const int track, const int simd)
{
    const int packed = job->cache->encoding == VRC_ENCODING_PACKED;
    const int lazy = job->cache->segment_state != NULL;
    const int dual = job->lut2 != NULL;
    if (!packed && !lazy && !dual) composite_rows_impl(job, y0, y1, 0, 0, 0, wide, track, simd);
    else if (!packed && !lazy && dual) composite_rows_impl(job, y0, y1, 0, 0, 1, wide, track, simd);
    else if (packed && !lazy && !dual) composite_rows_impl(job, y0, y1, 1, 0, 0, wide, track, simd);
    else if (packed && !lazy && dual) composite_rows_impl(job, y0, y1, 1, 0, 1, wide, track, simd);
#if VRC__STORE_RECORD_BYTES
    else if (!packed && lazy && !dual) composite_rows_impl(job, y0, y1, 0, 1, 0, wide, track, simd);
    else if (!packed && lazy && dual) composite_rows_impl(job, y0, y1, 0, 1, 1, wide, track, simd);
    else if (packed && lazy && !dual) composite_rows_impl(job, y0, y1, 1, 1, 0, wide, track, simd);
    else composite_rows_impl(job, y0, y1, 1, 1, 1, wide, track, simd);
#else
    else composite_rows_impl(job, y0, y1, packed, 0, dual, wide, track, simd);
#endif
}

/* Picks the specialized loop (8-bit densities, or 16-bit ones for 12 and
 * 16 density bits; writing each ray's level bins for a composite state, or
 * not) with the SSE2 step (simd non-zero; VRC__STEP_AVX2 in the AVX2 build,
 * whose PACKED walk also unpacks by pdep) or the scalar one (0). Inlined
 * into each of the encodings' builds below. */
static VRC__ALWAYS_INLINE void composite_rows_select(const vrc__composite_job *job, int32_t y0, int32_t y1,
                                                     const int simd)
{
    const int wide = vrc__wide_density(job->cache->density_bits), track = job->ray_mask != NULL;
    if (track) {
        if (wide) composite_rows_depth(job, y0, y1, 1, 1, simd);
        else composite_rows_depth(job, y0, y1, 0, 1, simd);
    } else if (wide) {
        composite_rows_depth(job, y0, y1, 1, 0, simd);
    } else {
        composite_rows_depth(job, y0, y1, 0, 0, simd);
    }
}

static void composite_rows_sse2(const vrc__composite_job *job, int32_t y0, int32_t y1)
{
    /* VRC_SCALAR: the same loops with the scalar step */
    if (VRC__SIMD && !job->scalar) composite_rows_select(job, y0, y1, VRC__SIMD);
    else composite_rows_select(job, y0, y1, 0);
}

#if VRC__AVX2
/* the same loops in the VEX encoding (composite_step.h); never the scalar
 * step: a job takes this build only when VRC_SCALAR is not set */
VRC__TARGET_AVX2 static void composite_rows_avx2(const vrc__composite_job *job, int32_t y0, int32_t y1)
{
    composite_rows_select(job, y0, y1, VRC__STEP_AVX2);
}
#endif

/* The composite_rows of a store: the loops' build for this CPU. */
static void composite_rows_dispatch(const vrc__composite_job *job, int32_t y0, int32_t y1)
{
#if VRC__AVX2
    if (job->avx2) {
        composite_rows_avx2(job, y0, y1);
        return;
    }
#endif
    composite_rows_sse2(job, y0, y1);
}
