/* lib/composite.c - colour a cache through a TF and composite its rays. */
#include "internal.h"
#include "composite_step.h"
#include "gradient_classify.h"
#include "segments.h"
#include "tf_preint.h"

#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#define VRC__BAND_ROWS 4 /* rows per task: small enough to balance, big enough to stream */

/* Per-sample intermixing of two classifications of the same density, so it
 * folds into one table: SUM weights the colours by opacity and sums the
 * opacities (clamped to 1); MAX takes the classification with the larger
 * opacity (the first on a tie). Both take premultiplied entries. */
static void intermix(float *lut, const float *lut2, uint32_t levels, uint32_t mix)
{
    uint32_t q;
    for (q = 0; q < levels; q++) {
        float *a = lut + 4 * q;
        const float *b = lut2 + 4 * q;
        int c;
        if (mix == VRC_MIX_INTERMIX_MAX) {
            if (b[3] > a[3]) memcpy(a, b, 4 * sizeof(float));
        } else {
            float sum = a[3] + b[3], alpha = sum > 1.0f ? 1.0f : sum;
            /* straight colour (a.rgb + b.rgb) / sum, premultiplied by alpha */
            for (c = 0; c < 3; c++) a[c] = sum > 0.0f ? (a[c] + b[c]) * (alpha / sum) : 0.0f;
            a[3] = alpha;
        }
    }
}

vrc_result vrc__tables_make(vrc__tables *t, const vrc__composite_params *p, const vrc_tf *tf, double step,
                            const vrc__levels *lv, uint32_t storage, uint32_t cube_resolution,
                            const vrc__light *light)
{
    uint32_t q, levels = lv->levels;
    memset(t, 0, sizeof *t);
    t->lut = (float *)vrc__malloc_array(levels, 4 * sizeof(float));
    t->visible_below = (uint32_t *)vrc__malloc_array((size_t)levels + 1, sizeof(uint32_t));
    if (p->mix != VRC_MIX_NONE) t->lut2 = (float *)vrc__malloc_array(levels, 4 * sizeof(float));
    if (!t->lut || !t->visible_below || (p->mix != VRC_MIX_NONE && !t->lut2)) {
        vrc__tables_free(t);
        return vrc__error(VRC_ENOMEM, "out of memory for the classification tables (%u levels)", (unsigned)levels);
    }
    vrc__tf_classify(tf, step, lv, t->lut);
    if (p->pre_integrated) { /* tf_preint.h; options.c refuses it with a second TF */
        vrc_result rc = vrc__preint_make(&t->preint, tf, step, lv, t->lut);
        if (rc != VRC_OK) {
            vrc__tables_free(t);
            return rc;
        }
    }
    if (p->mix != VRC_MIX_NONE) {
        vrc__tf_classify(p->tf2, step, lv, t->lut2);
        if (p->mix != VRC_MIX_POST) intermix(t->lut, t->lut2, levels, p->mix);
    }
    t->visible_below[0] = 0;
    for (q = 0; q < levels; q++) {
        int visible = t->lut[4 * q + 3] != 0.0f || (p->mix == VRC_MIX_POST && t->lut2[4 * q + 3] != 0.0f);
        t->visible_below[q + 1] = t->visible_below[q] + (uint32_t)visible;
    }
    if (storage == VRC_STORAGE_REFLECTION_CUBE) {
        t->cube = (float *)vrc__malloc_array(vrc__cube_texels(cube_resolution), 2 * sizeof(float));
        if (!t->cube) {
            vrc__tables_free(t);
            return vrc__error(VRC_ENOMEM, "out of memory for the reflection cube");
        }
        vrc__cube_fill(t->cube, cube_resolution, light);
    }
    return VRC_OK;
}

void vrc__tables_free(vrc__tables *t)
{
    free(t->lut);
    free(t->lut2);
    free(t->visible_below);
    free(t->cube);
    vrc__preint_free(t->preint);
    memset(t, 0, sizeof *t);
}

/* Identity: every level visible (visible_below[q] = q), for the walks that
 * must visit every segment. Made once; 2^16 + 1 entries serve every depth. */
static uint32_t all_visible_table[(1u << 16) + 1];
static pthread_once_t all_visible_once = PTHREAD_ONCE_INIT;

static void all_visible_init(void)
{
    uint32_t q;
    for (q = 0; q <= (1u << 16); q++) all_visible_table[q] = q;
}

const uint32_t *vrc__all_visible(void)
{
    pthread_once(&all_visible_once, all_visible_init);
    return all_visible_table;
}

typedef struct composite_task {
    const vrc__composite_job *job;
    const vrc__store *store;
    int32_t y0, y1;
} composite_task;

static vrc_result composite_band(void *ctx, size_t task, int worker)
{
    const composite_task *t = (const composite_task *)ctx;
    int32_t y0 = t->y0 + (int32_t)task * VRC__BAND_ROWS;
    int32_t y1 = y0 + VRC__BAND_ROWS < t->y1 ? y0 + VRC__BAND_ROWS : t->y1;
    (void)worker;
    t->store->composite_rows(t->job, y0, y1);
    return VRC_OK;
}

/* 1 when the composite loops take their AVX2 build: the CPU has AVX2 and
 * BMI2 (checked once), and neither `scalar` (VRC_SCALAR, as the caller
 * read it) nor VRC_NO_AVX2 is set. */
static int avx2_loops(int scalar)
{
#if VRC__AVX2
    static int cpu = -1; /* the same value from any thread that computes it */
    int has = __atomic_load_n(&cpu, __ATOMIC_RELAXED);
    if (has < 0) {
        __builtin_cpu_init();
        has = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("bmi2");
        __atomic_store_n(&cpu, has, __ATOMIC_RELAXED);
    }
    return has && !scalar && !vrc__env_flag("VRC_NO_AVX2");
#else
    (void)scalar;
    return 0;
#endif
}

vrc_result vrc__composite_setup(vrc__composite_job *job, vrc__tables *tables, vrc__composite_params *params,
                        const vrc_cache *cache, const vrc_tf *tf, const vrc_composite_options *opts)
{
    vrc__light light;
    vrc__levels lv;
    vrc_result rc = vrc__composite_params_resolve(params, opts, cache->width, cache->height);
    /* depth out against the cache's camera before any pixel is written */
    if (rc == VRC_OK) rc = vrc__depth_check(&params->depth_out, &cache->camera, 0, "vrc_composite");
    if (rc != VRC_OK) return rc;
    /* gradient opacity: only vrc_composite's own loop (composite_gm.c) applies it */
    if (tf->n_gop || (params->tf2 && params->tf2->n_gop))
        return vrc__error(VRC_EUNSUPPORTED, "this composite path does not apply gradient opacity (vrc_composite "
                          "and vrc_render_direct do, with one TF and no depth out)");
    /* the cube shades with the composite's light; the rest with the build's */
    vrc__light_setup(&light, params->has_shading ? &params->shading : &cache->shading, cache->camera.forward);
    if (cache->window[0] == cache->window[1] &&
        (tf->domain == VRC_TF_DOMAIN_VOXEL || (params->tf2 && params->tf2->domain == VRC_TF_DOMAIN_VOXEL)))
        return vrc__error(VRC_EMISMATCH, "vrc_composite: the TF is placed in voxel values, but this cache does not "
                          "record its volume's window (a cache file of format 1): use a TF relative to the window, "
                          "or build the cache again");
    vrc__cache_levels(&lv, cache);
    rc = vrc__tables_make(tables, params, tf, cache->step, &lv, cache->storage, cache->cube_resolution, &light);
    if (rc != VRC_OK) return rc;
    memset(job, 0, sizeof *job);
    job->cache = cache;
    job->lut = tables->lut;
    job->lut2 = params->mix == VRC_MIX_POST ? tables->lut2 : NULL;
    job->mix_weight = params->mix_weight;
    job->visible_below = tables->visible_below;
    job->cube = tables->cube;
    job->preint = tables->preint;
    vrc__light_setup(&job->store_params.light, &cache->shading, cache->camera.forward);
    job->store_params.cube_resolution = cache->cube_resolution;
    job->termination = (float)params->termination;
    job->scalar = vrc__scalar_forced();
    job->avx2 = avx2_loops(job->scalar);
    memcpy(job->background, params->background, sizeof job->background);
    job->x0 = params->rect[0];
    job->x1 = params->rect[0] + params->rect[2];
    job->x_step = 1;
    return VRC_OK;
}

const char *vrc_composite_path(void)
{
    if (!VRC__SIMD || vrc__scalar_forced()) return "scalar";
    return avx2_loops(0) ? "avx2" : "sse2";
}

vrc_result vrc_composite(vrc_image *image, const vrc_cache *cache, const vrc_tf *tf,
                         const vrc_composite_options *opts)
{
    vrc__composite_params params;
    vrc__composite_job job;
    vrc__tables tables;
    composite_task task;
    vrc_result rc;
    size_t bands;

    VRC__CHECK_ARG(image != NULL, "image");
    VRC__CHECK_ARG(cache != NULL, "cache");
    VRC__CHECK_ARG(tf != NULL, "tf");
    if (tf->n_gop) return vrc__composite_gm(image, cache, tf, NULL, opts); /* gradient.h */
    if (image->width != cache->width || image->height != cache->height)
        return vrc__error(VRC_EMISMATCH, "vrc_composite: image is %dx%d but the cache is %dx%d",
                          (int)image->width, (int)image->height, (int)cache->width, (int)cache->height);
    rc = vrc__composite_setup(&job, &tables, &params, cache, tf, opts);
    if (rc != VRC_OK) return rc;
    job.pixels = image->pixels;
    job.stride = image->width;
    task.job = &job;
    task.store = vrc__store_for(cache->storage);
    task.y0 = params.rect[1];
    task.y1 = params.rect[1] + params.rect[3];
    bands = ((size_t)params.rect[3] + VRC__BAND_ROWS - 1) / VRC__BAND_ROWS;
    rc = vrc__parallel_for_on(params.pool, params.threads, bands, composite_band, &task, NULL, NULL);
    if (rc == VRC_OK) rc = vrc__composite_depth(&job, &params); /* host.h: depth out */
    vrc__tables_free(&tables);
    if (rc != VRC_OK) return rc;
    vrc__clear_error();
    return VRC_OK;
}

typedef struct count_task {
    const vrc__composite_job *job;
    int32_t y0, y1;
    uint64_t *samples; /* per band */
    uint64_t *bytes;   /* per band */
} count_task;

/* The opacity-only walk of the composite, with the same skipping and
 * termination (both TFs of VRC_MIX_POST), so it counts the samples a
 * composite decodes and the bytes it reads from the cache: per ray its
 * density range and, unless that hides the ray, its offsets; per segment
 * visited its range, the densities of the samples it visits (PACKED: the
 * whole stream of each segment it decodes) and the records of the samples
 * it composites (a lazy cache also reads a state byte per segment). */
static vrc_result count_band(void *ctx, size_t task, int worker)
{
    const count_task *t = (const count_task *)ctx;
    const vrc__composite_job *job = t->job;
    const vrc_cache *c = job->cache;
    const int packed = c->encoding == VRC_ENCODING_PACKED, dual = job->lut2 != NULL;
    const int wide = vrc__wide_density(c->density_bits);
    const vrc__store *store = vrc__store_for(c->storage);
    const uint64_t record = store ? store->bytes_per_sample : 0, lazy = c->segment_state != NULL;
    const uint64_t per_ray = (packed ? 3 : 2) * (uint64_t)vrc__offset_width(&c->ray_sample), per_segment = (packed ? 3 : 2) * (wide ? 2 : 1);
    const uint64_t density_bytes = wide ? 2 : 1;
    int32_t y0 = t->y0 + (int32_t)task * VRC__BAND_ROWS, x, y;
    int32_t y1 = y0 + VRC__BAND_ROWS < t->y1 ? y0 + VRC__BAND_ROWS : t->y1;
    uint64_t n = 0, bytes = 0;
    (void)worker;
    for (y = y0; y < y1; y++)
        for (x = job->x0; x < job->x1; x++) {
            vrc__seg sg;
            float t1 = 1.0f, t2 = 1.0f; /* the transmittances, as composite_step.h */
            int done1 = 0, done2 = !dual;
            const size_t r = (size_t)y * (size_t)c->width + (size_t)x;
            uint64_t examined; /* segments whose range was read: up to the last one visited */
            if (c->ray_range || c->ray_range16) bytes += 2 * density_bytes;
            if (vrc__ray_hidden(c, r, job->visible_below, wide)) continue; /* its offsets and segments unread */
            bytes += per_ray;
            vrc__seg_start(&sg, c, r, packed);
            while (vrc__seg_next_any(&sg, job->visible_below)) {
                uint32_t j;
                if (packed) bytes += vrc__packed_segment_size(c, sg.index, sg.n);
                if (lazy && record) bytes += 1;
                for (j = 0; j < sg.n; j++) {
                    const size_t q = vrc__seg_density(&sg, j, wide);
                    float a = job->lut[4 * q + 3], a2 = dual ? job->lut2[4 * q + 3] : 0.0f;
                    n++;
                    if (!packed) bytes += density_bytes;
                    if (a == 0.0f && a2 == 0.0f) continue;
                    if (!packed || lazy) bytes += record;
                    if (!done1 && a != 0.0f) {
                        t1 *= 1.0f - a;
                        done1 = t1 <= 1.0f - job->termination;
                    }
                    if (!done2 && a2 != 0.0f) {
                        t2 *= 1.0f - a2;
                        done2 = t2 <= 1.0f - job->termination;
                    }
                    if (done1 && done2) goto done;
                }
            }
            sg.index = sg.seg_end - 1; /* not terminated: every segment was examined */
        done:
            if (vrc__offset(&c->ray_segment, r) < sg.seg_end) {
                examined = sg.index + 1 - vrc__offset(&c->ray_segment, r);
                bytes += per_segment * examined;
            }
        }
    t->samples[task] = n;
    t->bytes[task] = bytes;
    return VRC_OK;
}

/* Run count_band over the composite's rectangle: samples and bytes. */
static vrc_result count_reads(uint64_t *samples, uint64_t *bytes, const vrc_cache *cache, const vrc_tf *tf,
                              const vrc_composite_options *opts)
{
    vrc__composite_params params;
    vrc__composite_job job;
    vrc__tables tables;
    count_task t;
    size_t bands, b;
    vrc_result rc;
    VRC__CHECK_ARG(cache != NULL, "cache");
    VRC__CHECK_ARG(tf != NULL, "tf");
    rc = vrc__composite_setup(&job, &tables, &params, cache, tf, opts);
    if (rc != VRC_OK) return rc;
    if (job.preint) { /* its walk is the plain one */
        vrc__tables_free(&tables);
        return vrc__error(VRC_EUNSUPPORTED, "counting a composite's reads: not with VRC_COMPOSITE_PRE_INTEGRATED");
    }
    t.job = &job;
    t.y0 = params.rect[1];
    t.y1 = params.rect[1] + params.rect[3];
    bands = ((size_t)params.rect[3] + VRC__BAND_ROWS - 1) / VRC__BAND_ROWS;
    t.samples = (uint64_t *)vrc__calloc(bands, sizeof(uint64_t));
    t.bytes = (uint64_t *)vrc__calloc(bands, sizeof(uint64_t));
    if (!t.samples || !t.bytes) rc = vrc__error(VRC_ENOMEM, "counting a composite's reads: out of memory");
    else rc = vrc__parallel_for_on(params.pool, params.threads, bands, count_band, &t, NULL, NULL);
    for (b = 0; rc == VRC_OK && b < bands; b++) {
        *samples += t.samples[b];
        *bytes += t.bytes[b];
    }
    free(t.samples);
    free(t.bytes);
    vrc__tables_free(&tables);
    if (rc == VRC_OK) vrc__clear_error();
    return rc;
}

vrc_result vrc_composite_count_samples(uint64_t *samples, const vrc_cache *cache, const vrc_tf *tf,
                                       const vrc_composite_options *opts)
{
    uint64_t bytes = 0;
    VRC__CHECK_ARG(samples != NULL, "samples");
    *samples = 0;
    return count_reads(samples, &bytes, cache, tf, opts);
}

vrc_result vrc_composite_count_bytes(uint64_t *bytes, const vrc_cache *cache, const vrc_tf *tf,
                                     const vrc_composite_options *opts)
{
    uint64_t samples = 0;
    VRC__CHECK_ARG(bytes != NULL, "bytes");
    *bytes = 0;
    return count_reads(&samples, bytes, cache, tf, opts);
}

void vrc_cache_stream_bytes(const vrc_cache *cache, double *per_sample, double *per_ray)
{
    const vrc__store *store;
    double bps, db;
    if (!cache) {
        if (per_sample) *per_sample = 0.0;
        if (per_ray) *per_ray = 0.0;
        return;
    }
    store = vrc__store_for(cache->storage);
    bps = store ? (double)store->bytes_per_sample : 0.0;
    /* 12 and 16 bits: a uint16_t density and 2-value segment ranges */
    db = vrc__wide_density(cache->density_bits) ? 2.0 : 1.0;
    if (cache->encoding == VRC_ENCODING_PACKED) {
        /* the stream's bytes and the 3-byte segment index, per sample */
        double stream = cache->n_samples ? (double)cache->packed_bytes / (double)cache->n_samples : 0.0;
        if (per_sample)
            *per_sample = stream + 3.0 * db / VRC__SEGMENT + (cache->flags & VRC_BUILD_LAZY_SHADING ? bps : 0.0);
    } else if (per_sample) {
        *per_sample = db + bps + 2.0 * db / VRC__SEGMENT;
    }
    /* two adjacent offsets of ray_sample and ray_segment (and ray_byte) */
    if (per_ray)
        *per_ray = (cache->encoding == VRC_ENCODING_PACKED ? 3.0 : 2.0) * vrc__offset_width(&cache->ray_sample);
}
