/* lib/composite_loop_preint.h - the pre-integrated composite loop
 * (VRC_COMPOSITE_PRE_INTEGRATED), instantiated by each store beside the
 * plain loop of composite_loop.h, with the same VRC__STORE_RECORD_BYTES
 * and VRC__STORE_TERMS; include it after composite_loop.h. The store's
 * composite_rows is composite_rows_any, which picks this loop when the job
 * has pair tables.
 *
 * Sample i of a ray is composited as the pair (front, q_i): front is the
 * level of the sample one step before it when that one is stored (the
 * previous sample of the same run), air_q when a run starts after air,
 * and q_i itself at the ray's first sample (k = 0). The run list gives
 * where runs start. A segment is skipped only when every level between
 * its range and the fronts of its samples is transparent (tf_preint.h's
 * visible_below): then each of its pairs has alpha exactly 0. Shading:
 * the stored terms of the pair's back sample, the one the pair ends at
 * (the front may be air, which has none). */
#include "tf_preint.h"

/* The next segment's range and forms, without decoding it; 0 at the end. */
static VRC__ALWAYS_INLINE int preint_seg_peek(vrc__seg *s, uint32_t *lo, uint32_t *hi, uint32_t *forms,
                                              const int packed, const int wide)
{
    const vrc_cache *c = s->cache;
    uint64_t left;
    size_t at;
    if (s->next >= s->seg_end) return 0;
    left = s->ray_end - s->next_first;
    at = (packed ? 3 : 2) * (size_t)s->next;
    s->n = left < VRC__SEGMENT ? (uint32_t)left : VRC__SEGMENT;
    s->index = s->next++;
    s->first = s->next_first;
    s->next_first += s->n;
    if (wide) {
        *lo = c->segment_range16[at];
        *hi = c->segment_range16[at + 1];
        *forms = packed ? c->segment_range16[at + 2] : 0;
    } else {
        *lo = c->segment_range[at];
        *hi = c->segment_range[at + 1];
        *forms = packed ? c->segment_range[at + 2] : 0;
    }
    return 1;
}

/* Point the walk at the peeked segment's densities and records (PACKED:
 * decode it). */
static VRC__ALWAYS_INLINE void preint_seg_load(vrc__seg *s, uint32_t lo, uint32_t hi, uint32_t forms,
                                               const int packed, const int wide)
{
    const vrc_cache *c = s->cache;
    if (!packed) {
        if (wide) s->dens16 = c->density16 + s->first;
        else s->dens = c->density + s->first;
        if (s->plain_record_bytes) vrc__seg_records(s, c->shade + s->first * 2);
    } else {
        vrc__seg_decode(s, forms, lo, hi, s->n, wide, 0);
        if (!s->record_bytes && s->plain_record_bytes) vrc__seg_records_packed(s, c->shade + s->first * 2);
    }
}

/* The ray's run cursor: the global index where the next run starts, and
 * whether it starts at the ray's first sample position (k = 0). */
typedef struct preint_runs {
    uint64_t run, run_end; /* the next run to start; the ray's end run */
    uint64_t next_at;      /* global sample index where it starts (UINT64_MAX: none) */
} preint_runs;

static VRC__ALWAYS_INLINE void preint_runs_advance(preint_runs *rs, const vrc_cache *c)
{
    uint64_t at = rs->next_at + c->runs[rs->run].count;
    rs->run++;
    rs->next_at = rs->run < rs->run_end ? at : UINT64_MAX;
}

/* 1 when no pair of ray r can be visible: it holds no sample, or every
 * level between its density range and air (the front of a run after air)
 * is transparent, so each of its pairs has alpha exactly 0. */
static VRC__ALWAYS_INLINE int preint_ray_hidden(const vrc_cache *c, size_t r, const uint32_t *vb, uint32_t air_q,
                                                const int wide)
{
    uint32_t lo, hi;
    if (wide ? !c->ray_range16 : !c->ray_range) return 0;
    lo = wide ? c->ray_range16[2 * r] : c->ray_range[2 * r];
    hi = wide ? c->ray_range16[2 * r + 1] : c->ray_range[2 * r + 1];
    if (lo > hi) return 1;
    if (air_q < lo) lo = air_q;
    if (air_q > hi) hi = air_q;
    return vb[hi + 1] == vb[lo];
}

/* simd: the SSE2 step (composite_step.h), at 8 bits only, where a pair is
 * a table entry; at 12 and 16 bits a pair is computed into a buffer per
 * sample by four scalar stores, which the step's vector load cannot take
 * by store forwarding: it would wait for them to reach the cache (the
 * SSE2 step there took 1.19x the time on the CT head at 12 bits). */
static VRC__ALWAYS_INLINE void preint_rows_impl(const vrc__composite_job *job, int32_t y0, int32_t y1,
                                                const int packed, const int lazy, const int wide, const int simd)
{
    const vrc_cache *c = job->cache;
    const vrc__preint *pi = job->preint;
    const uint32_t *vb = pi->visible_below;
    const uint32_t air_q = c->air_q;
    const float term = job->termination;
    int32_t x, y;
    (void)lazy;
    (void)simd;
    for (y = y0; y < y1; y++) {
        for (x = job->x0; x < job->x1; x += job->x_step) {
            size_t r = (size_t)y * (size_t)c->width + (size_t)x;
            float *px = job->pixels + 4 * ((size_t)y * (size_t)job->stride + (size_t)x);
            vrc__acc acc = VRC__ACC_INIT;
#if VRC__SIMD
            vrc__acc4 acc4;
#endif
            vrc__seg sg;
            preint_runs rs;
            uint32_t lo, hi, forms;
            /* the level of the sample before the segment's first: exact
             * (prev_known), or within [prev_lo, prev_hi] of a PACKED
             * segment passed undecoded at prev_p */
            uint32_t prev_q = 0, prev_lo = 0, prev_hi = 0, prev_forms = 0;
            int prev_known = 1;
            const uint8_t *prev_p = NULL;
            float buf[4];
#if VRC__STORE_RECORD_BYTES
            vrc__lazy_ray lr;
#endif
            /* most rays of a view hold no sample: their pixel at once */
            if (preint_ray_hidden(c, r, vb, air_q, wide)) {
                vrc__acc_finish(&acc, job->background, px);
                continue;
            }
#if VRC__SIMD
            if (simd) vrc__acc4_start(&acc4);
#endif
#if VRC__STORE_RECORD_BYTES
            if (lazy) vrc__lazy_ray_start(&lr, r);
#endif
            vrc__seg_start(&sg, c, r, packed);
            rs.run = vrc__offset(&c->ray_run, r);
            rs.run_end = vrc__offset(&c->ray_run, r + 1);
            rs.next_at = rs.run < rs.run_end ? vrc__offset(&c->ray_sample, r) : UINT64_MAX;
            while (preint_seg_peek(&sg, &lo, &hi, &forms, packed, wide)) {
                const uint64_t end = sg.first + sg.n;
                const int run_at_first = rs.next_at == sg.first;
                uint32_t elo = lo, ehi = hi, j;
                /* the fronts: air inside the segment, or the sample before it */
                if ((run_at_first && c->runs[rs.run].first != 0) ||
                    (rs.next_at > sg.first && rs.next_at < end) ||
                    (run_at_first && rs.run + 1 < rs.run_end && rs.next_at + c->runs[rs.run].count < end))
                    elo = air_q;
                if (!run_at_first) {
                    uint32_t flo = prev_known ? prev_q : prev_lo, fhi = prev_known ? prev_q : prev_hi;
                    if (flo < elo) elo = flo;
                    if (fhi > ehi) ehi = fhi;
                }
                if (vb[ehi + 1] == vb[elo]) { /* every pair transparent: pass it */
                    while (rs.next_at < end) preint_runs_advance(&rs, c);
                    if (!packed) {
                        prev_q = wide ? c->density16[end - 1] : c->density[end - 1];
                        prev_known = 1;
                    } else {
                        prev_p = sg.p;
                        prev_forms = forms;
                        prev_lo = lo;
                        prev_hi = hi;
                        prev_known = 0;
                        /* as vrc__seg_next passes a segment */
                        sg.p += sg.n == VRC__SEGMENT
                                    ? 2 * vrc__packed_density_bits(lo, hi, wide) + c->segment_bytes[forms & 255]
                                    : vrc__packed_segment_size(c, sg.index, sg.n);
                    }
                    continue;
                }
                if (!prev_known && !run_at_first) { /* PACKED: decode the passed segment for its last level */
                    const uint8_t *at = sg.p;
                    sg.p = prev_p;
                    vrc__seg_decode(&sg, prev_forms, prev_lo, prev_hi, VRC__SEGMENT, wide, 0);
                    prev_q = vrc__seg_density(&sg, VRC__SEGMENT - 1, wide);
                    sg.p = at;
                }
                preint_seg_load(&sg, lo, hi, forms, packed, wide);
#if VRC__STORE_RECORD_BYTES
                if (lazy) vrc__seg_records_any(&sg, vrc__lazy_records_fast(job, &lr, &sg), packed);
#endif
                for (j = 0; j < sg.n; j++) {
                    const uint32_t q = vrc__seg_density(&sg, j, wide);
                    uint32_t front = prev_q;
                    const float *e;
                    if (sg.first + j == rs.next_at) {
                        front = c->runs[rs.run].first == 0 ? q : air_q;
                        preint_runs_advance(&rs, c);
                    }
                    prev_q = q;
                    e = vrc__preint_entry(pi, front, q, buf, wide);
#if VRC__SIMD
                    if (simd) {
                        /* no test for alpha 0: such a pair is all zero and adds exactly
                         * nothing, as in the plain loop */
#if VRC__STORE_RECORD_BYTES
                        __m128 D, S;
                        VRC__STORE_TERMS4(job, sg, j, D, S, packed);
                        if (vrc__acc4_add(&acc4, e, D, S, 1.0f - term)) goto done;
#else
                        if (vrc__acc4_add_unshaded(&acc4, e, 1.0f - term)) goto done;
#endif
                        continue;
                    }
#endif
                    if (e[3] == 0.0f) continue;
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
                prev_known = 1;
            }
        done:
#if VRC__SIMD
            if (simd) {
                vrc__acc4_finish(&acc4, job->background, px);
                continue;
            }
#endif
            vrc__acc_finish(&acc, job->background, px);
        }
    }
}

static VRC__ALWAYS_INLINE void preint_rows_depth(const vrc__composite_job *job, int32_t y0, int32_t y1,
                                                 const int wide, const int simd)
{
    const int packed = job->cache->encoding == VRC_ENCODING_PACKED;
    const int lazy = job->cache->segment_state != NULL;
    if (!packed && !lazy) preint_rows_impl(job, y0, y1, 0, 0, wide, simd);
    else if (packed && !lazy) preint_rows_impl(job, y0, y1, 1, 0, wide, simd);
#if VRC__STORE_RECORD_BYTES
    else if (!packed) preint_rows_impl(job, y0, y1, 0, 1, wide, simd);
    else preint_rows_impl(job, y0, y1, 1, 1, wide, simd);
#else
    else preint_rows_impl(job, y0, y1, packed, 0, wide, simd);
#endif
}

/* A store's composite_rows: the pre-integrated loop for a job with pair
 * tables, else the plain one (composite_loop.h). */
static void composite_rows_any(const vrc__composite_job *job, int32_t y0, int32_t y1)
{
    if (job->preint) {
        /* 12 and 16 bits: the scalar step (see preint_rows_impl); 8 bits:
         * the SSE2 one unless VRC_SCALAR is set */
        if (vrc__wide_density(job->cache->density_bits)) preint_rows_depth(job, y0, y1, 1, 0);
        else if (VRC__SIMD && !job->scalar) preint_rows_depth(job, y0, y1, 0, 1);
        else preint_rows_depth(job, y0, y1, 0, 0);
    } else {
        composite_rows_dispatch(job, y0, y1);
    }
}
