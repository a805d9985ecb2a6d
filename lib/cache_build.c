/* lib/cache_build.c - cast every ray once and keep its non-air samples.
 *
 * Each band of rows of the image is one task. Each row writes its rays'
 * samples into a chunk of its own; when all rows are done the chunks are concatenated in
 * row order into the cache's arrays. So the cache is the same whatever the
 * thread count. */
#include "internal.h"
#include "cache_estimate.h"
#include "gradient_classify.h"
#include "sampling.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h> /* cache_file.c: vrc_cache_free unmaps a mapped cache */

typedef struct row_chunk {
    uint32_t *ray_samples; /* [width] samples per ray */
    uint32_t *ray_runs;    /* [width] runs per ray */
    float *ray_t0;         /* [width] */
    void *density;         /* uint8_t at 8 bits, uint16_t at 12 and 16 */
    uint8_t *shade;
    uint8_t *gmag;         /* VRC_BUILD_GRADIENT_MAGNITUDE: a code per sample */
    vrc__run *runs;
    size_t n_samples, cap_samples;
    size_t n_runs, cap_runs;
} row_chunk;

typedef struct scratch {
    float *grads;          /* 3 floats per stored sample of the current ray */
    /* the current ray's samples outside air blocks and cells (candidates):
     * their cells (then compacted to the stored samples'), indices, levels */
    vrc__cell *cells;
    uint32_t *ks;
    uint32_t *qs;
    size_t cap;
} scratch;

typedef struct build_job {
    const vrc_volume *volume;
    const vrc_camera *camera;
    const vrc__build_params *params;
    const vrc__store *store;
    vrc__store_params store_params;
    int shade_now;         /* records made during the build (not lazy) */
    int gmag;              /* gradient magnitudes stored (always at build) */
    float gmag_scale;      /* 255 / gmax (gradient_classify.h) */
    int wide;              /* 12 or 16 density bits: uint16_t densities */
    size_t density_bytes;  /* 1 or 2 */
    uint32_t max_q;        /* the highest level: 2^density_bits - 1 */
    const float *diffs;    /* the volume's central differences, or NULL: on the fly */
    const float *block_max;/* the volume's block maxima, or NULL */
    float air_bound;       /* blocks at or below it are air (vrc__air_density_bound) */
    const uint8_t *cell_code; /* the volume's cell codes, or NULL */
    uint32_t air_code;     /* cells coded at or below it are air (vrc__air_code) */
    double dt;
    int32_t width, height;
    row_chunk *rows;
    scratch *scratch;      /* one per worker */
    uint64_t bytes;        /* atomic: bytes held by all chunks */
} build_job;

static void chunk_free(row_chunk *c)
{
    free(c->ray_samples);
    free(c->ray_runs);
    free(c->ray_t0);
    free(c->density);
    free(c->shade);
    free(c->gmag);
    free(c->runs);
    memset(c, 0, sizeof *c);
}

/* Account for `more` bytes against max_bytes. */
static vrc_result charge(build_job *job, size_t more)
{
    uint64_t total = __atomic_add_fetch(&job->bytes, (uint64_t)more, __ATOMIC_RELAXED);
    if (total > job->params->max_bytes)
        return vrc__error(VRC_ELIMIT, "vrc_cache_build: the cache would exceed max_bytes (%llu bytes)",
                          (unsigned long long)job->params->max_bytes);
    return VRC_OK;
}

static vrc_result grow_samples(build_job *job, row_chunk *c, size_t need)
{
    size_t cap = c->cap_samples ? c->cap_samples : 1024;
    size_t bps = job->shade_now ? job->store->bytes_per_sample : 0;
    uint8_t *s = c->shade;
    void *d;
    vrc_result rc;
    while (cap < need) cap *= 2;
    rc = charge(job, (cap - c->cap_samples) * (job->density_bytes + bps + (job->gmag ? 1 : 0)));
    if (rc != VRC_OK) return rc;
    d = vrc__realloc_array(c->density, cap, job->density_bytes);
    if (!d) return vrc__error(VRC_ENOMEM, "vrc_cache_build: out of memory");
    c->density = d;
    if (bps) {
        s = (uint8_t *)vrc__realloc_array(c->shade, cap, bps);
        if (!s) return vrc__error(VRC_ENOMEM, "vrc_cache_build: out of memory");
        c->shade = s;
    }
    if (job->gmag) {
        uint8_t *g = (uint8_t *)vrc__realloc_array(c->gmag, cap, 1);
        if (!g) return vrc__error(VRC_ENOMEM, "vrc_cache_build: out of memory");
        c->gmag = g;
    }
    c->cap_samples = cap;
    return VRC_OK;
}

static vrc_result grow_runs(build_job *job, row_chunk *c)
{
    size_t cap = c->cap_runs ? c->cap_runs * 2 : 256;
    vrc__run *r;
    vrc_result rc = charge(job, (cap - c->cap_runs) * sizeof(vrc__run));
    if (rc != VRC_OK) return rc;
    r = (vrc__run *)vrc__realloc_array(c->runs, cap, sizeof *r);
    if (!r) return vrc__error(VRC_ENOMEM, "vrc_cache_build: out of memory");
    c->runs = r;
    c->cap_runs = cap;
    return VRC_OK;
}

#define PREFETCH_AHEAD 6

static void shade_cells(const build_job *job, scratch *sc, uint32_t n, vrc__cell_memo *memo)
{
    const vrc_volume *v = job->volume;
    uint32_t m;
    for (m = 0; m < n; m++) {
#if defined(__GNUC__)
        if (job->diffs && m + PREFETCH_AHEAD < n) vrc__cell_prefetch(v, job->diffs, sc->cells[m + PREFETCH_AHEAD].base);
#endif
        vrc__cell_gradient(v, job->diffs, &sc->cells[m], memo, sc->grads + 3 * m);
    }
}

/* The levels of n candidate samples. A loop of its own, without the
 * branches on air of the walk, so the samples' loads and trilinear mixes
 * overlap; the same float operations as vrc__cell_density. */
static void candidate_levels(const vrc_volume *v, const vrc__cell *cells, uint32_t n, uint32_t max_q, uint32_t *qs)
{
    uint32_t m;
    for (m = 0; m < n; m++) {
        float corners[8];
        vrc__cell_corners(v, cells[m].base, corners);
        qs[m] = vrc__quantize_level(vrc__trilinear(corners, cells[m].fx, cells[m].fy, cells[m].fz), max_q);
    }
}

/* The samples of the ray outside air blocks and air cells: their cells
 * and indices; returns how many. Each sample is written and an air cell's
 * then overwritten, so that the count is the only thing that depends on
 * its code (no branch to mispredict at the edges of materials). */
static uint32_t walk_candidates(const build_job *job, const vrc__ray *ray, vrc__cell *restrict cells,
                                uint32_t *restrict ks)
{
    const vrc_volume *v = job->volume;
    const float *block_max = job->block_max, air_bound = job->air_bound;
    const uint8_t *cell_code = job->cell_code;
    const uint32_t air_code = job->air_code;
    vrc__block_walk walk;
    uint32_t k, n = 0;
    vrc__block_walk_init(&walk, ray);
    for (k = ray->k0; k < ray->n; k++) {
        double p[3];
        vrc__ray_point(ray, k, p);
        vrc__cell_at(v, p, &cells[n]);
        /* air blocks: no interpolation (the same level <= air_q either way) */
        if (block_max && vrc__cell_is_air(v, block_max, air_bound, &cells[n])) {
            k = vrc__ray_block_last(ray, &walk, v, k, &cells[n]);
            continue;
        }
        ks[n] = k;
        n += !cell_code || cell_code[cells[n].base] > air_code;
    }
    return n;
}

static vrc_result grow_scratch(scratch *sc, uint32_t n)
{
    float *g;
    vrc__cell *cells;
    uint32_t *ks, *qs;
    if (sc->cap >= n) return VRC_OK;
    g = (float *)vrc__realloc_array(sc->grads, n, 3 * sizeof(float));
    if (g) sc->grads = g;
    cells = g ? (vrc__cell *)vrc__realloc_array(sc->cells, n, sizeof *cells) : NULL;
    if (cells) sc->cells = cells;
    ks = cells ? (uint32_t *)vrc__realloc_array(sc->ks, n, sizeof *ks) : NULL;
    if (ks) sc->ks = ks;
    qs = ks ? (uint32_t *)vrc__realloc_array(sc->qs, n, sizeof *qs) : NULL;
    if (!qs) return vrc__error(VRC_ENOMEM, "vrc_cache_build: out of memory");
    sc->qs = qs;
    sc->cap = n;
    return VRC_OK;
}

/* One ray in three passes: walk its samples, passing air blocks and air
 * cells, to list the others' cells; take their levels; keep those above
 * the air in runs. A run goes on while each kept sample follows the last
 * one kept. */
static vrc_result build_ray(build_job *job, row_chunk *c, scratch *sc, int32_t x, int32_t y)
{
    vrc__ray ray;
    uint32_t k, m, n_cand, air_q = job->params->air_q, stored = 0, runs = 0, last_k = 0;
    size_t first = c->n_samples;
    const vrc_volume *v = job->volume;
    vrc__cell_memo memo;
    vrc_result rc;

    vrc__ray_setup_sampled(&ray, job->camera, job->volume, job->dt, x, y, &job->params->depth_in,
                           job->params->flags, job->params->jitter_seed);
    c->ray_t0[x] = (float)ray.t0;
    if (c->cap_samples < c->n_samples + ray.n) {
        rc = grow_samples(job, c, c->n_samples + ray.n);
        if (rc != VRC_OK) return rc;
    }
    rc = grow_scratch(sc, ray.n);
    if (rc != VRC_OK) return rc;
    const int grads = job->shade_now || job->gmag; /* the gradients of the stored samples are needed */
    n_cand = walk_candidates(job, &ray, sc->cells, sc->ks);
    candidate_levels(v, sc->cells, n_cand, job->max_q, sc->qs);
    for (m = 0; m < n_cand; m++) {
        const uint32_t q = sc->qs[m];
        k = sc->ks[m];
        if (q <= air_q) continue;
        if (stored == 0 || k != last_k + 1) {
            if (c->n_runs == c->cap_runs) {
                rc = grow_runs(job, c);
                if (rc != VRC_OK) return rc;
            }
            c->runs[c->n_runs].first = k;
            c->runs[c->n_runs].count = 0;
            c->n_runs++;
            runs++;
        }
        last_k = k;
        c->runs[c->n_runs - 1].count++;
        if (job->wide) ((uint16_t *)c->density)[first + stored] = (uint16_t)q;
        else ((uint8_t *)c->density)[first + stored] = (uint8_t)q;
        if (grads) sc->cells[stored] = sc->cells[m]; /* stored <= m */
        stored++;
    }
    /* the gradients of the stored samples, in a pass of their own that
     * fetches the differences a few samples ahead */
    vrc__cell_memo_reset(&memo);
    if (grads) shade_cells(job, sc, stored, &memo);
    if (job->gmag) {
        for (m = 0; m < stored; m++) c->gmag[first + m] = vrc__gmag_code(sc->grads + 3 * m, job->gmag_scale);
    }
    if (job->shade_now && stored) /* a row's first rays may have no arrays yet: no NULL + 0 */
        job->store->encode(&job->store_params, sc->grads, stored, c->shade + first * job->store->bytes_per_sample);
    c->n_samples += stored;
    c->ray_samples[x] = stored;
    c->ray_runs[x] = runs;
    return VRC_OK;
}

static vrc_result row_start(build_job *job, row_chunk *c)
{
    size_t w = (size_t)job->width;
    vrc_result rc = charge(job, w * 12);
    if (rc != VRC_OK) return rc;
    c->ray_samples = (uint32_t *)vrc__malloc_array(w, sizeof(uint32_t));
    c->ray_runs = (uint32_t *)vrc__malloc_array(w, sizeof(uint32_t));
    c->ray_t0 = (float *)vrc__malloc_array(w, sizeof(float));
    if (!c->ray_samples || !c->ray_runs || !c->ray_t0)
        return vrc__error(VRC_ENOMEM, "vrc_cache_build: out of memory");
    return VRC_OK;
}

/* A task is a band of BAND_ROWS rows, cast in tiles of TILE_COLUMNS rays
 * of each row in turn: neighbouring rays read the same voxels and
 * differences while they are still in the cache. Each row keeps its own
 * chunk, filled in column order, so the cache does not depend on it. */
#define BAND_ROWS 4
#define TILE_COLUMNS 16

static vrc_result build_band(void *ctx, size_t task, int worker)
{
    build_job *job = (build_job *)ctx;
    int32_t y0 = (int32_t)task * BAND_ROWS, y1 = y0 + BAND_ROWS, x0, x, y, w = job->width;
    vrc_result rc;
    if (y1 > job->height) y1 = job->height;
    for (y = y0; y < y1; y++) {
        rc = row_start(job, &job->rows[y]);
        if (rc != VRC_OK) return rc;
    }
    for (x0 = 0; x0 < w; x0 += TILE_COLUMNS) {
        int32_t x1 = x0 + TILE_COLUMNS < w ? x0 + TILE_COLUMNS : w;
        for (y = y0; y < y1; y++)
            for (x = x0; x < x1; x++) {
                rc = build_ray(job, &job->rows[y], &job->scratch[worker], x, y);
                if (rc != VRC_OK) return rc;
            }
    }
    return VRC_OK;
}

/* Concatenate the row chunks into the cache's arrays, in row order. */
static vrc_result assemble(vrc_cache *cache, build_job *job)
{
    size_t rays = (size_t)cache->width * (size_t)cache->height, r = 0, bps = job->store->bytes_per_sample;
    size_t chunk_bps = job->shade_now ? bps : 0, db = job->density_bytes;
    uint64_t ns = 0, nr = 0, *ray_sample, *ray_run;
    vrc_result rc;
    int32_t y, x;

    for (y = 0; y < cache->height; y++) {
        ns += job->rows[y].n_samples;
        nr += job->rows[y].n_runs;
    }
    cache->n_samples = ns;
    cache->n_runs = nr;
    /* the full offsets for a moment, then their narrow form */
    ray_sample = (uint64_t *)vrc__malloc_array(rays + 1, sizeof(uint64_t));
    ray_run = (uint64_t *)vrc__malloc_array(rays + 1, sizeof(uint64_t));
    cache->ray_t0 = (float *)vrc__malloc_array(rays, sizeof(float));
    cache->runs = (vrc__run *)vrc__malloc_array((size_t)nr, sizeof(vrc__run));
    if (job->wide) cache->density16 = (uint16_t *)vrc__malloc_big((size_t)ns, sizeof(uint16_t));
    else cache->density = (uint8_t *)vrc__malloc_big((size_t)ns, 1);
    /* lazily shaded records start unwritten: calloc keeps them defined */
    cache->shade = bps ? (uint8_t *)(job->shade_now ? vrc__malloc_big((size_t)ns, bps)
                                                    : vrc__calloc_big((size_t)ns, bps))
                       : NULL;
    cache->gmag = job->gmag ? (uint8_t *)vrc__malloc((size_t)ns ? (size_t)ns : 1) : NULL;
    if (!ray_sample || !ray_run || !cache->ray_t0 || !cache->runs ||
        !(job->wide ? (void *)cache->density16 : (void *)cache->density) ||
        (bps && !cache->shade) || (job->gmag && !cache->gmag)) {
        free(ray_sample);
        free(ray_run);
        return vrc__error(VRC_ENOMEM, "vrc_cache_build: out of memory for %llu samples",
                          (unsigned long long)ns);
    }
    ns = 0;
    nr = 0;
    for (y = 0; y < cache->height; y++) {
        row_chunk *c = &job->rows[y];
        /* an empty row has NULL arrays: memcpy must not see them */
        if (c->n_samples && job->wide) memcpy(cache->density16 + ns, c->density, c->n_samples * db);
        else if (c->n_samples) memcpy(cache->density + ns, c->density, c->n_samples * db);
        if (chunk_bps && c->n_samples) memcpy(cache->shade + ns * bps, c->shade, c->n_samples * bps);
        if (job->gmag && c->n_samples) memcpy(cache->gmag + ns, c->gmag, c->n_samples);
        if (c->n_runs) memcpy(cache->runs + nr, c->runs, c->n_runs * sizeof(vrc__run));
        memcpy(cache->ray_t0 + r, c->ray_t0, (size_t)cache->width * sizeof(float));
        for (x = 0; x < cache->width; x++, r++) {
            ray_sample[r] = ns;
            ray_run[r] = nr;
            ns += c->ray_samples[x];
            nr += c->ray_runs[x];
        }
        chunk_free(c);
    }
    ray_sample[rays] = ns;
    ray_run[rays] = nr;
    rc = vrc__offsets_make(&cache->ray_sample, ray_sample, rays, "ray_sample");
    if (rc == VRC_OK) rc = vrc__offsets_make(&cache->ray_run, ray_run, rays, "ray_run");
    free(ray_sample);
    free(ray_run);
    return rc;
}

vrc_result vrc_cache_build(vrc_cache **out, const vrc_volume *volume, const vrc_camera *camera,
                           const vrc_build_options *opts)
{
    vrc__build_params params;
    build_job job;
    vrc_cache *cache;
    vrc_result rc;
    double t_start = vrc__now_ms();
    int32_t y;
    int i;

    VRC__CHECK_ARG(out != NULL, "out");
    *out = NULL;
    VRC__CHECK_ARG(volume != NULL, "volume");
    VRC__CHECK_ARG(camera != NULL, "camera");
    rc = vrc__build_params_resolve(&params, opts, volume);
    if (rc == VRC_OK && (params.flags & VRC_BUILD_GRADIENT_MAGNITUDE))
        rc = vrc__gradient_scale_check(volume, "vrc_cache_build");
    if (rc == VRC_OK) rc = vrc__depth_check(&params.depth_in, camera, 1, "vrc_cache_build");
    /* refuse what cannot fit before allocating anything (cache_estimate.c) */
    if (rc == VRC_OK) rc = vrc__cache_refuse_early(volume, camera, &params, params.step * volume->min_spacing);
    if (rc != VRC_OK) return rc;

    cache = (vrc_cache *)vrc__calloc(1, sizeof *cache);
    if (!cache) return vrc__error(VRC_ENOMEM, "vrc_cache_build: out of memory");
    cache->width = camera->width;
    cache->height = camera->height;
    cache->storage = params.storage;
    cache->encoding = params.encoding;
    cache->flags = params.flags;
    cache->density_bits = params.density_bits;
    cache->cube_resolution = params.cube_resolution;
    cache->air_q = params.air_q;
    cache->jitter_seed = params.jitter_seed;
    cache->window[0] = volume->window[0];
    cache->window[1] = volume->window[1];
    cache->step = params.step;
    cache->dt = params.step * volume->min_spacing;
    cache->shading = params.shading;
    cache->camera = *camera;

    memset(&job, 0, sizeof job);
    job.volume = volume;
    job.camera = camera;
    job.params = &params;
    job.store = vrc__store_for(params.storage);
    job.dt = cache->dt;
    job.width = camera->width;
    job.height = camera->height;
    vrc__light_setup(&job.store_params.light, &params.shading, camera->forward);
    job.store_params.cube_resolution = params.cube_resolution;
    job.shade_now = job.store->bytes_per_sample && !(params.flags & VRC_BUILD_LAZY_SHADING);
    job.gmag = (params.flags & VRC_BUILD_GRADIENT_MAGNITUDE) != 0;
    job.wide = vrc__wide_density(params.density_bits);
    job.density_bytes = job.wide ? 2 : 1;
    job.max_q = (1u << params.density_bits) - 1;
    /* kept by the volume for every later view (volume_derived.c) */
    job.block_max = vrc__volume_block_max(volume);
    job.air_bound = vrc__air_density_bound(params.air_q, job.max_q);
    job.cell_code = vrc__volume_cell_codes(volume, params.threads);
    job.air_code = vrc__air_code(job.air_bound);
    /* a lazily shaded cache shades from them at its first composites */
    job.diffs = job.store->bytes_per_sample || job.gmag ? vrc__volume_differences(volume, params.threads) : NULL;
    if (job.gmag) {
        cache->gmag_max = vrc__volume_gradient_max(volume, params.threads);
        job.gmag_scale = vrc__gmag_scale(cache->gmag_max);
    }
    job.rows = (row_chunk *)vrc__calloc((size_t)camera->height, sizeof(row_chunk));
    job.scratch = (scratch *)vrc__calloc((size_t)params.threads, sizeof(scratch));
    if (!job.rows || !job.scratch) {
        rc = vrc__error(VRC_ENOMEM, "vrc_cache_build: out of memory");
    } else {
        rc = vrc__parallel_for(params.threads, ((size_t)camera->height + BAND_ROWS - 1) / BAND_ROWS, build_band, &job, params.progress,
                               params.progress_payload);
        if (rc == VRC_OK) rc = assemble(cache, &job);
        if (rc == VRC_OK) rc = vrc__cache_index_segments(cache);
        if (rc == VRC_OK && !job.shade_now && job.store->bytes_per_sample) {
            /* lazy: keep the volume to shade from, and a state per segment */
            cache->segment_state = (uint8_t *)vrc__calloc((size_t)cache->n_segments ? (size_t)cache->n_segments : 1, 1);
            if (!cache->segment_state) rc = vrc__error(VRC_ENOMEM, "vrc_cache_build: out of memory");
            else cache->volume = vrc__volume_retain(volume);
        }
        if (rc == VRC_OK && params.encoding == VRC_ENCODING_PACKED) rc = vrc__packed_encode(cache);
        if (rc == VRC_OK) rc = vrc__cache_index_rays(cache);
    }
    if (job.rows)
        for (y = 0; y < camera->height; y++) chunk_free(&job.rows[y]);
    if (job.scratch)
        for (i = 0; i < params.threads; i++) {
            free(job.scratch[i].grads);
            free(job.scratch[i].cells);
            free(job.scratch[i].ks);
            free(job.scratch[i].qs);
        }
    free(job.rows);
    free(job.scratch);
    if (rc != VRC_OK) {
        vrc_cache_free(cache);
        return rc;
    }
    cache->build_ms = vrc__now_ms() - t_start;
    *out = cache;
    vrc__clear_error();
    return VRC_OK;
}

/* Store range i (lo, hi) in the array of the cache's depth: r8 at 8
 * bits, else r16 (each of 2 values a range). */
static void put_range(uint8_t *r8, uint16_t *r16, size_t i, uint32_t lo, uint32_t hi)
{
    if (r16) {
        r16[2 * i] = (uint16_t)lo;
        r16[2 * i + 1] = (uint16_t)hi;
    } else {
        r8[2 * i] = (uint8_t)lo;
        r8[2 * i + 1] = (uint8_t)hi;
    }
}

vrc_result vrc__cache_index_segments(vrc_cache *cache)
{
    size_t rays = (size_t)cache->width * (size_t)cache->height, r;
    uint64_t g = 0, i, *ray_segment;
    vrc_result rc;
    ray_segment = (uint64_t *)vrc__malloc_array(rays + 1, sizeof(uint64_t));
    if (!ray_segment) return vrc__error(VRC_ENOMEM, "out of memory for the segment index");
    for (r = 0; r < rays; r++) {
        ray_segment[r] = g;
        g += (vrc__offset(&cache->ray_sample, r + 1) - vrc__offset(&cache->ray_sample, r) + VRC__SEGMENT - 1) /
             VRC__SEGMENT;
    }
    ray_segment[rays] = g;
    cache->n_segments = g;
    rc = vrc__offsets_make(&cache->ray_segment, ray_segment, rays, "ray_segment");
    free(ray_segment);
    if (rc != VRC_OK) return rc;
    if (!cache->density && !cache->density16) return VRC_OK; /* a loaded PACKED cache: its ranges come with it */
    if (cache->density16) cache->segment_range16 = (uint16_t *)vrc__malloc_array((size_t)g, 2 * sizeof(uint16_t));
    else cache->segment_range = (uint8_t *)vrc__malloc_array((size_t)g, 2);
    if (!cache->segment_range && !cache->segment_range16)
        return vrc__error(VRC_ENOMEM, "out of memory for the segment index");
    for (r = 0, g = 0; r < rays; r++) {
        uint64_t end = vrc__offset(&cache->ray_sample, r + 1);
        for (i = vrc__offset(&cache->ray_sample, r); i < end; g++) {
            uint64_t stop = end - i < VRC__SEGMENT ? end : i + VRC__SEGMENT;
            uint32_t lo = 0xFFFFu, hi = 0;
            for (; i < stop; i++) {
                uint32_t q = cache->density16 ? cache->density16[i] : cache->density[i];
                if (q < lo) lo = q;
                if (q > hi) hi = q;
            }
            put_range(cache->segment_range, cache->segment_range16, (size_t)g, lo, hi);
        }
    }
    return VRC_OK;
}

vrc_result vrc__cache_index_rays(vrc_cache *cache)
{
    const size_t rays = (size_t)cache->width * (size_t)cache->height;
    const size_t stride = cache->encoding == VRC_ENCODING_PACKED ? 3 : 2;
    const int wide = cache->segment_range16 != NULL;
    size_t r;
    free(cache->ray_range);
    free(cache->ray_range16);
    cache->ray_range = NULL;
    cache->ray_range16 = NULL;
    if (wide) cache->ray_range16 = (uint16_t *)vrc__malloc_array(rays ? rays : 1, 2 * sizeof(uint16_t));
    else cache->ray_range = (uint8_t *)vrc__malloc_array(rays ? rays : 1, 2);
    if (!cache->ray_range && !cache->ray_range16) return vrc__error(VRC_ENOMEM, "out of memory for the ray index");
    for (r = 0; r < rays; r++) {
        uint64_t g = vrc__offset(&cache->ray_segment, r), end = vrc__offset(&cache->ray_segment, r + 1);
        uint32_t lo = wide ? 0xFFFFu : 0xFFu, hi = 0;
        if (g == end) lo = 1; /* empty: lo > hi */
        for (; g < end; g++) {
            uint32_t a = wide ? cache->segment_range16[stride * g] : cache->segment_range[stride * g];
            uint32_t b = wide ? cache->segment_range16[stride * g + 1] : cache->segment_range[stride * g + 1];
            if (a < lo) lo = a;
            if (b > hi) hi = b;
        }
        put_range(cache->ray_range, cache->ray_range16, r, lo, hi);
    }
    return VRC_OK;
}

void vrc_cache_free(vrc_cache *cache)
{
    if (!cache) return;
    /* derived and lazy data are owned even when the rest is mapped */
    vrc__offsets_free(&cache->ray_segment);
    /* the offsets free what they own (converted from an older file) */
    vrc__offsets_free(&cache->ray_sample);
    vrc__offsets_free(&cache->ray_run);
    vrc__offsets_free(&cache->ray_byte);
    free(cache->segment_range);
    free(cache->segment_range16);
    free(cache->ray_range);
    free(cache->ray_range16);
    free(cache->segment_state);
    free(cache->gmag); /* owned, also when the rest is mapped */
    vrc_volume_free(cache->volume);
    if (cache->mapping) { /* cache_file.c: the arrays point into a mapped file */
        munmap(cache->mapping, cache->mapping_size);
        free(cache);
        return;
    }
    free(cache->ray_t0);
    free(cache->runs);
    free(cache->density);
    free(cache->density16);
    free(cache->shade);
    free(cache->packed);
    free(cache);
}

uint32_t vrc__quantize_level(float x, uint32_t max_q)
{
    if (!(x > 0.0f)) return 0;
    if (x >= 1.0f) return max_q;
    return (uint32_t)(x * (float)max_q + 0.5f);
}

void vrc__cache_levels(vrc__levels *lv, const vrc_cache *cache)
{
    lv->levels = 1u << cache->density_bits;
    lv->air_q = cache->air_q;
    lv->window[0] = cache->window[0];
    lv->window[1] = cache->window[1];
}

int32_t vrc_cache_width(const vrc_cache *cache)
{
    return cache ? cache->width : 0;
}

int32_t vrc_cache_height(const vrc_cache *cache)
{
    return cache ? cache->height : 0;
}

static uint64_t cache_bytes(const vrc_cache *c)
{
    const vrc__store *store = vrc__store_for(c->storage);
    uint64_t rays = (uint64_t)c->width * (uint64_t)c->height;
    uint64_t bytes = sizeof *c + c->ray_sample.bytes + c->ray_run.bytes + c->ray_segment.bytes +
                     c->ray_byte.bytes + rays * sizeof(float) + c->n_runs * sizeof(vrc__run);
    uint64_t range_values = c->n_segments * (c->encoding == VRC_ENCODING_PACKED ? 3 : 2);
    if (c->density) bytes += c->n_samples;
    if (c->density16) bytes += c->n_samples * sizeof(uint16_t);
    if (c->shade && store) bytes += c->n_samples * store->bytes_per_sample;
    if (c->segment_range) bytes += range_values;
    if (c->segment_range16) bytes += range_values * sizeof(uint16_t);
    if (c->ray_range) bytes += 2 * rays;
    if (c->ray_range16) bytes += 2 * rays * sizeof(uint16_t);
    if (c->segment_state) bytes += c->n_segments;
    if (c->gmag) bytes += c->n_samples;
    if (c->packed) bytes += c->packed_bytes + VRC__PACKED_PAD;
    return bytes;
}

vrc_result vrc_cache_get_stats(vrc_cache_stats *stats, const vrc_cache *cache)
{
    VRC__CHECK_ARG(stats != NULL, "stats");
    VRC__CHECK_ARG(cache != NULL, "cache");
    {
        vrc_result rc = vrc__check_version(stats->version, VRC_CACHE_STATS_VERSION, "vrc_cache_stats");
        if (rc != VRC_OK) return rc;
    }
    stats->storage = cache->storage;
    stats->encoding = cache->encoding;
    stats->flags = cache->flags;
    stats->width = cache->width;
    stats->height = cache->height;
    stats->density_bits = cache->density_bits;
    stats->cube_resolution = cache->cube_resolution;
    stats->rays = (uint64_t)cache->width * (uint64_t)cache->height;
    stats->samples = cache->n_samples;
    stats->runs = cache->n_runs;
    stats->bytes = cache_bytes(cache);
    stats->bytes_per_sample = cache->n_samples ? (double)stats->bytes / (double)cache->n_samples : 0.0;
    stats->step = cache->step;
    stats->build_ms = cache->build_ms;
    if (stats->version >= 2) { /* version 1 callers' structs end before the window */
        stats->window[0] = cache->window[0];
        stats->window[1] = cache->window[1];
    }
    vrc__clear_error();
    return VRC_OK;
}
