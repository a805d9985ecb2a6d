/* lib/cache_file.c - cache files: save, load (mapped, read or from memory).
 *
 * The format is described in doc/cache-format.md; the numbers below are
 * its offsets. Loading checks the preamble, the header checksum, the
 * version, every header field, the section table (alignment, bounds,
 * overlap, sizes against the counts), the section checksums and then the
 * contents (offsets monotonic and ending at the counts, runs inside their
 * ray and adding up to its samples, densities above air, finite depths),
 * so a cache that loads is as safe to composite as one that was built. */
#include "internal.h"
#include "atomic_file.h"
#include "file_open.h"
#include "lazy_shading.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#if VRC_HAVE_ZLIB
#include <zlib.h>
#else
#include <pthread.h>
#endif

/* ---- format constants (doc/cache-format.md) ------------------------------ */

static const uint8_t cache_magic[8] = { 0x89, 'V', 'R', 'C', '\r', '\n', 0x1A, '\n' };

#define PREAMBLE_BYTES 32u      /* magic .. n_sections */
#define FIELDS_V1_BYTES 264u    /* the version 1 header fields */
#define FIELDS_V2_BYTES 280u    /* version 2 appends the window (2 f64) */
#define MAX_FIELDS_BYTES 65536u
#define SECTION_ENTRY_BYTES 32u
#define MAX_SECTIONS 64u
#define SECTION_ALIGN 64u
#define SECTION_REQUIRED 0x1u

/* Format 3 keeps the ids and changes the layout of ray_sample, ray_run,
 * ray_byte (narrow offsets, lib/ray_offsets.c), segments and stream (the
 * PACKED codec of encoding_packed.c, the stream padded). */
enum {
    SEC_RAY_SAMPLE = 1, /* u64 [rays + 1]; format 3: narrow offsets */
    SEC_RAY_RUN    = 2, /* u64 [rays + 1]; format 3: narrow offsets */
    SEC_RUNS       = 3, /* (u32 first, u32 count) [n_runs] */
    SEC_RAY_T0     = 4, /* f32 [rays] */
    SEC_DENSITY    = 5, /* u8 [n_samples] (PLAIN) */
    SEC_SHADE      = 6, /* u8 [n_samples * record bytes] (PLAIN, or PACKED with lazy shading) */
    SEC_SEGMENTS   = 7, /* u8 [3 * n_segments]: min, max density, forms (PACKED) */
    SEC_RAY_BYTE   = 8, /* u64 [rays + 1] (PACKED); format 3: narrow offsets */
    SEC_STREAM     = 9, /* u8 [stream bytes] (PACKED); format 3: then VRC__PACKED_PAD zero bytes */
    SEC_DENSITY16  = 10, /* u16 [n_samples] (PLAIN, 12 or 16 density bits; format 2) */
    SEC_SEGMENTS16 = 11, /* u16 [3 * n_segments] (PACKED, 12 or 16 density bits; format 2) */
    SEC_JITTER     = 12, /* u32 seed, u32 0 (VRC_BUILD_JITTER only) */
    SEC_KNOWN      = 12
};

/* gradient.h: optional sections (not required: a loader that does not know
 * them loads the cache without gradient magnitudes), outside the known ids
 * above and read apart from them (load_gmag). */
enum {
    SEC_GMAG_MAX = 0x100, /* f64: the magnitude of code 255 */
    SEC_GMAG     = 0x101  /* u8 [n_samples]: a magnitude code per sample */
};

static const char *const section_names[SEC_KNOWN + 1] = { "?", "ray_sample", "ray_run", "runs", "ray_t0",
                                                          "density", "shade", "segments", "ray_byte",
                                                          "stream", "density16", "segments16", "jitter" };

typedef char vrc__run_is_8_bytes[sizeof(vrc__run) == 8 ? 1 : -1];

/* ---- CRC-32 (IEEE 802.3, as zlib's crc32) --------------------------------- */

#if VRC_HAVE_ZLIB
static uint32_t crc32_update(uint32_t crc, const void *data, size_t n)
{
    const Bytef *p = (const Bytef *)data;
    uLong c = crc;
    while (n > 0) {
        uInt chunk = n > (1u << 30) ? (1u << 30) : (uInt)n;
        c = crc32(c, p, chunk);
        p += chunk;
        n -= chunk;
    }
    return (uint32_t)c;
}
#else
static uint32_t crc_table[256];
static pthread_once_t crc_once = PTHREAD_ONCE_INIT;

static void crc_table_init(void)
{
    uint32_t i, k;
    for (i = 0; i < 256; i++) {
        uint32_t c = i;
        for (k = 0; k < 8; k++) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
        crc_table[i] = c;
    }
}

static uint32_t crc32_update(uint32_t crc, const void *data, size_t n)
{
    const uint8_t *p = (const uint8_t *)data;
    uint32_t c = crc ^ 0xFFFFFFFFu;
    pthread_once(&crc_once, crc_table_init);
    while (n--) c = crc_table[(c ^ *p++) & 0xFF] ^ (c >> 8);
    return c ^ 0xFFFFFFFFu;
}
#endif

/* ---- little-endian fields ------------------------------------------------- */

static int host_is_little_endian(void)
{
    const uint16_t one = 1;
    return *(const uint8_t *)&one == 1;
}

static uint32_t rd_u32(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

static uint64_t rd_u64(const uint8_t *p)
{
    return (uint64_t)rd_u32(p) | (uint64_t)rd_u32(p + 4) << 32;
}

static int32_t rd_i32(const uint8_t *p)
{
    uint32_t u = rd_u32(p);
    int32_t v;
    memcpy(&v, &u, 4);
    return v;
}

static float rd_f32(const uint8_t *p)
{
    uint32_t u = rd_u32(p);
    float v;
    memcpy(&v, &u, 4);
    return v;
}

static double rd_f64(const uint8_t *p)
{
    uint64_t u = rd_u64(p);
    double v;
    memcpy(&v, &u, 8);
    return v;
}

static void wr_u32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}

static void wr_u64(uint8_t *p, uint64_t v)
{
    wr_u32(p, (uint32_t)v);
    wr_u32(p + 4, (uint32_t)(v >> 32));
}

static void wr_i32(uint8_t *p, int32_t v)
{
    uint32_t u;
    memcpy(&u, &v, 4);
    wr_u32(p, u);
}

static void wr_f32(uint8_t *p, float v)
{
    uint32_t u;
    memcpy(&u, &v, 4);
    wr_u32(p, u);
}

static void wr_f64(uint8_t *p, double v)
{
    uint64_t u;
    memcpy(&u, &v, 8);
    wr_u64(p, u);
}

/* Swap each element of `n` bytes in place (big-endian hosts only). */
static void swap_elements(uint8_t *p, size_t bytes, size_t elem)
{
    size_t i, k;
    if (elem <= 1) return;
    for (i = 0; i + elem <= bytes; i += elem)
        for (k = 0; k < elem / 2; k++) {
            uint8_t t = p[i + k];
            p[i + k] = p[i + elem - 1 - k];
            p[i + elem - 1 - k] = t;
        }
}

static uint64_t align_up(uint64_t x)
{
    return (x + SECTION_ALIGN - 1) & ~(uint64_t)(SECTION_ALIGN - 1);
}

/* The header of a cache (fields at their version 2 offsets). */
static void put_fields(uint8_t *h, const vrc_cache *c, uint64_t file_bytes)
{
    const vrc_shading *s = &c->shading;
    const vrc_camera *cam = &c->camera;
    int a;
    wr_u64(h + 32, file_bytes);
    wr_i32(h + 40, c->width);
    wr_i32(h + 44, c->height);
    wr_u32(h + 48, c->storage);
    wr_u32(h + 52, c->encoding);
    wr_u32(h + 56, c->flags & ~(uint32_t)VRC_BUILD_GRADIENT_MAGNITUDE); /* said by the gmag sections */
    wr_u32(h + 60, c->density_bits);
    wr_u32(h + 64, c->cube_resolution);
    wr_u32(h + 68, c->air_q);
    wr_f64(h + 72, c->step);
    wr_f64(h + 80, c->dt);
    wr_f64(h + 88, c->build_ms);
    wr_u64(h + 96, c->n_samples);
    wr_u64(h + 104, c->n_runs);
    wr_u32(h + 112, s->version);
    wr_u32(h + 116, s->flags);
    for (a = 0; a < 3; a++) wr_f64(h + 120 + 8 * a, s->light_direction[a]);
    wr_f32(h + 144, s->ambient);
    wr_f32(h + 148, s->diffuse);
    wr_f32(h + 152, s->specular);
    wr_f32(h + 156, s->shininess);
    wr_u32(h + 160, cam->projection);
    wr_i32(h + 164, cam->width);
    wr_i32(h + 168, cam->height);
    wr_u32(h + 172, 0);
    for (a = 0; a < 3; a++) {
        wr_f64(h + 176 + 8 * a, cam->eye[a]);
        wr_f64(h + 200 + 8 * a, cam->forward[a]);
        wr_f64(h + 224 + 8 * a, cam->right[a]);
        wr_f64(h + 248 + 8 * a, cam->up[a]);
    }
    wr_f64(h + 272, cam->fovy_degrees);
    wr_f64(h + 280, cam->tan_half_fovy);
    wr_f64(h + 288, cam->ortho_height);
    wr_f64(h + 296, c->window[0]);
    wr_f64(h + 304, c->window[1]);
}

/* ---- options ---------------------------------------------------------------- */


vrc_result vrc_cache_save_options_init(vrc_cache_save_options *opts, uint32_t version)
{
    static const vrc_cache_save_options defaults = VRC_CACHE_SAVE_OPTIONS_INIT;
    vrc_result rc;
    VRC__CHECK_ARG(opts != NULL, "opts");
    rc = vrc__check_version(version, VRC_CACHE_SAVE_OPTIONS_VERSION, "vrc_cache_save_options");
    if (rc != VRC_OK) return rc;
    *opts = defaults;
    vrc__clear_error();
    return VRC_OK;
}

vrc_result vrc_cache_load_options_init(vrc_cache_load_options *opts, uint32_t version)
{
    static const vrc_cache_load_options defaults = VRC_CACHE_LOAD_OPTIONS_INIT;
    vrc_result rc;
    VRC__CHECK_ARG(opts != NULL, "opts");
    rc = vrc__check_version(version, VRC_CACHE_LOAD_OPTIONS_VERSION, "vrc_cache_load_options");
    if (rc != VRC_OK) return rc;
    *opts = defaults;
    vrc__clear_error();
    return VRC_OK;
}

/* ---- save ------------------------------------------------------------------- */

typedef struct plan_section {
    uint32_t id;
    const void *data;
    uint64_t size;
    size_t elem;        /* element size, for byte order */
    uint64_t offset;
    uint32_t crc;
} plan_section;

static int write_zeros(FILE *fp, uint64_t n)
{
    static const uint8_t zeros[SECTION_ALIGN] = { 0 };
    while (n > 0) {
        size_t k = n > SECTION_ALIGN ? SECTION_ALIGN : (size_t)n;
        if (fwrite(zeros, 1, k, fp) != k) return 0;
        n -= k;
    }
    return 1;
}

/* Write `left` bytes of elements of `elem` bytes in little-endian order,
 * updating *crc. */
static int write_elements(FILE *fp, const uint8_t *p, uint64_t left, size_t elem, uint32_t *crc)
{
    if (host_is_little_endian() || elem <= 1) {
        while (left > 0) {
            size_t k = left > ((uint64_t)1 << 26) ? ((size_t)1 << 26) : (size_t)left;
            *crc = crc32_update(*crc, p, k);
            if (fwrite(p, 1, k, fp) != k) return 0;
            p += k;
            left -= k;
        }
    } else {
        uint8_t buf[4096];
        while (left > 0) {
            size_t k = left > sizeof buf ? sizeof buf : (size_t)left;
            memcpy(buf, p, k);
            swap_elements(buf, k, elem);
            *crc = crc32_update(*crc, buf, k);
            if (fwrite(buf, 1, k, fp) != k) return 0;
            p += k;
            left -= k;
        }
    }
    return 1;
}

/* Write one section's bytes, updating its CRC; elem 0: data is a
 * vrc__offsets, its u64 bases then its rel entries (contiguous). */
static int write_section(FILE *fp, plan_section *s)
{
    s->crc = 0;
    if (s->elem == 0) {
        const vrc__offsets *o = (const vrc__offsets *)s->data;
        const uint8_t *base = (const uint8_t *)o->base;
        const uint8_t *rel = o->rel16 ? (const uint8_t *)o->rel16 : (const uint8_t *)o->rel32;
        uint64_t head = (uint64_t)(rel - base);
        return write_elements(fp, base, head, 8, &s->crc) &&
               write_elements(fp, rel, s->size - head, vrc__offset_width(o), &s->crc);
    }
    return write_elements(fp, (const uint8_t *)s->data, s->size, s->elem, &s->crc);
}

vrc_result vrc_cache_save(const vrc_cache *cache, const char *path, const vrc_cache_save_options *opts)
{
    static const vrc_cache_save_options defaults = VRC_CACHE_SAVE_OPTIONS_INIT;
    const vrc__store *store;
    plan_section sec[SEC_KNOWN + 2];
    double gmag_max;
    uint8_t *header;
    uint32_t n_sec = 0, i, header_bytes, jitter[2];
    uint64_t rays, pos;
    vrc__atomic_file f;
    vrc_result rc;
    int ok, wide;

    VRC__CHECK_ARG(cache != NULL, "cache");
    VRC__CHECK_ARG(path != NULL, "path");
    /* host.h: the format keeps a look-at camera only; a matrix camera's rays would come back wrong */
    if (cache->camera.from_matrices)
        return vrc__error(VRC_EUNSUPPORTED, "vrc_cache_save: the cache's camera is from vrc_camera_from_matrices, "
                          "which the cache format does not record yet");
    if (cache->camera.full_width) /* distributed.h: nor a crop */
        return vrc__error(VRC_EUNSUPPORTED, "vrc_cache_save: the cache's camera is a crop (vrc_camera_crop), "
                          "which the cache format does not record yet");
    if (!opts) opts = &defaults;
    rc = vrc__check_version(opts->version, VRC_CACHE_SAVE_OPTIONS_VERSION, "vrc_cache_save_options");
    if (rc != VRC_OK) return rc;
    if (opts->flags != 0)
        return vrc__error(VRC_EINVAL, "vrc_cache_save_options: unknown flags 0x%x", (unsigned)opts->flags);
    store = vrc__store_for(cache->storage);
    if (!store)
        return vrc__error(VRC_EUNSUPPORTED, "vrc_cache_save: caches of storage %u cannot be saved",
                          (unsigned)cache->storage);
    wide = vrc__wide_density(cache->density_bits);
    /* a lazy cache is saved shaded: the file needs no volume */
    rc = vrc__lazy_shade_all(cache);
    if (rc != VRC_OK) return rc;

    rays = (uint64_t)cache->width * (uint64_t)cache->height;
#define PLAN(ID, DATA, SIZE, ELEM)          \
    do {                                    \
        sec[n_sec].id = (ID);               \
        sec[n_sec].data = (DATA);           \
        sec[n_sec].size = (SIZE);           \
        sec[n_sec].elem = (ELEM);           \
        n_sec++;                            \
    } while (0)
    /* offsets: elem 0, see write_section */
    PLAN(SEC_RAY_SAMPLE, &cache->ray_sample, cache->ray_sample.bytes, 0);
    PLAN(SEC_RAY_RUN, &cache->ray_run, cache->ray_run.bytes, 0);
    PLAN(SEC_RUNS, cache->runs, cache->n_runs * 8, 4);
    PLAN(SEC_RAY_T0, cache->ray_t0, rays * 4, 4);
    if (cache->encoding == VRC_ENCODING_PLAIN && wide) {
        PLAN(SEC_DENSITY16, cache->density16, cache->n_samples * 2, 2);
    } else if (cache->encoding == VRC_ENCODING_PLAIN) {
        PLAN(SEC_DENSITY, cache->density, cache->n_samples, 1);
    } else {
        if (wide) PLAN(SEC_SEGMENTS16, cache->segment_range16, cache->n_segments * 6, 2);
        else PLAN(SEC_SEGMENTS, cache->segment_range, cache->n_segments * 3, 1);
        PLAN(SEC_RAY_BYTE, &cache->ray_byte, cache->ray_byte.bytes, 0);
        PLAN(SEC_STREAM, cache->packed, cache->packed_bytes + VRC__PACKED_PAD, 1);
    }
    if (cache->shade) PLAN(SEC_SHADE, cache->shade, cache->n_samples * store->bytes_per_sample, 1);
    gmag_max = (double)cache->gmag_max;
    if (cache->gmag) {
        PLAN(SEC_GMAG_MAX, &gmag_max, 8, 8);
        PLAN(SEC_GMAG, cache->gmag, cache->n_samples, 1);
    }
    if (cache->flags & VRC_BUILD_JITTER) {
        jitter[0] = cache->jitter_seed;
        jitter[1] = 0;
        PLAN(SEC_JITTER, jitter, 8, 4);
    }
#undef PLAN

    header_bytes = PREAMBLE_BYTES + FIELDS_V2_BYTES + n_sec * SECTION_ENTRY_BYTES;
    pos = align_up(header_bytes);
    for (i = 0; i < n_sec; i++) {
        sec[i].offset = pos;
        pos = align_up(pos + sec[i].size);
    }
    pos = sec[n_sec - 1].offset + sec[n_sec - 1].size; /* no padding after the last section */

    header = (uint8_t *)vrc__calloc(1, header_bytes);
    if (!header) return vrc__error(VRC_ENOMEM, "vrc_cache_save: out of memory");
    rc = vrc__atomic_open(&f, path);
    if (rc != VRC_OK) {
        free(header);
        return rc;
    }
    /* the sections first, after room for the header, whose checksums need them */
    ok = write_zeros(f.fp, sec[0].offset);
    for (i = 0; ok && i < n_sec; i++) {
        if (i > 0) ok = write_zeros(f.fp, sec[i].offset - (sec[i - 1].offset + sec[i - 1].size));
        if (ok) ok = write_section(f.fp, &sec[i]);
    }
    if (ok) {
        uint32_t crc;
        memcpy(header, cache_magic, 8);
        wr_u32(header + 8, VRC_CACHE_FILE_VERSION);
        /* oldest reader version that can read it: format 3's offsets and
         * PACKED codec are new */
        wr_u32(header + 12, 3);
        wr_u32(header + 16, header_bytes);
        wr_u32(header + 24, FIELDS_V2_BYTES);
        wr_u32(header + 28, n_sec);
        put_fields(header, cache, pos);
        for (i = 0; i < n_sec; i++) {
            uint8_t *e = header + PREAMBLE_BYTES + FIELDS_V2_BYTES + i * SECTION_ENTRY_BYTES;
            wr_u32(e, sec[i].id);
            wr_u32(e + 4, sec[i].id >= SEC_GMAG_MAX ? 0 : SECTION_REQUIRED);
            wr_u64(e + 8, sec[i].offset);
            wr_u64(e + 16, sec[i].size);
            wr_u32(e + 24, sec[i].crc);
            wr_u32(e + 28, 0);
        }
        crc = crc32_update(0, header, 20);
        crc = crc32_update(crc, header + 24, header_bytes - 24);
        wr_u32(header + 20, crc);
        ok = fseek(f.fp, 0, SEEK_SET) == 0 && fwrite(header, 1, header_bytes, f.fp) == header_bytes;
    }
    free(header);
    if (!ok) {
        rc = vrc__error(VRC_EIO, "vrc_cache_save: cannot write '%s': %s", path, strerror(errno));
        vrc__atomic_abort(&f);
        return rc;
    }
    rc = vrc__atomic_commit(&f);
    if (rc != VRC_OK) return rc;
    vrc__clear_error();
    return VRC_OK;
}

/* ---- load ------------------------------------------------------------------- */

/* Where the bytes come from: memory (a buffer or a mapping) or a file. */
typedef struct source {
    const char *name;       /* for messages */
    const uint8_t *mem;     /* NULL: read from fp */
    FILE *fp;
    uint64_t size;
} source;

static vrc_result read_at(const source *src, uint64_t offset, void *dst, size_t n)
{
    if (n == 0) return VRC_OK;
    if (src->mem) {
        memcpy(dst, src->mem + offset, n);
        return VRC_OK;
    }
    if (fseeko(src->fp, (off_t)offset, SEEK_SET) != 0 || fread(dst, 1, n, src->fp) != n)
        return vrc__error(VRC_EIO, "vrc_cache_load: cannot read '%s': %s", src->name,
                          ferror(src->fp) ? strerror(errno) : "the file became shorter");
    return VRC_OK;
}

typedef struct section_info {
    int present;
    uint64_t offset, size;
    uint32_t crc;
} section_info;

#define FAIL(...) return vrc__error(VRC_EFORMAT, __VA_ARGS__)

static int finite3(const double *v)
{
    return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]);
}

static int unit3(const double *v)
{
    return fabs(v[0] * v[0] + v[1] * v[1] + v[2] * v[2] - 1.0) < 1e-9;
}

/* Header fields into `c`, checked: those of format `version`, whose header
 * fields take fields_bytes. */
static vrc_result parse_fields(vrc_cache *c, const uint8_t *h, uint32_t version, uint32_t fields_bytes,
                               const source *src)
{
    const char *n = src->name;
    vrc_shading *s = &c->shading;
    vrc_camera *cam = &c->camera;
    uint64_t file_bytes = rd_u64(h + 32), rays, max_samples;
    int a;

    if (file_bytes != src->size) {
        if (src->size < file_bytes)
            FAIL("vrc_cache_load: '%s' is truncated: %llu of %llu bytes", n, (unsigned long long)src->size,
                 (unsigned long long)file_bytes);
        FAIL("vrc_cache_load: '%s' has %llu bytes after its end (%llu bytes)", n,
             (unsigned long long)(src->size - file_bytes), (unsigned long long)file_bytes);
    }
    c->width = rd_i32(h + 40);
    c->height = rd_i32(h + 44);
    if (c->width < 1 || c->height < 1 || c->width > VRC__MAX_IMAGE_SIDE || c->height > VRC__MAX_IMAGE_SIDE)
        FAIL("vrc_cache_load: '%s': image size %dx%d outside 1..%d", n, (int)c->width, (int)c->height,
             VRC__MAX_IMAGE_SIDE);
    c->storage = rd_u32(h + 48);
    c->encoding = rd_u32(h + 52);
    c->flags = rd_u32(h + 56);
    c->density_bits = rd_u32(h + 60);
    c->cube_resolution = rd_u32(h + 64);
    c->air_q = rd_u32(h + 68);
    if (c->storage < VRC_STORAGE_PRESHADE || c->storage > VRC_STORAGE_NONE)
        FAIL("vrc_cache_load: '%s': unknown storage %u", n, (unsigned)c->storage);
    if (c->encoding < VRC_ENCODING_PLAIN || c->encoding > VRC_ENCODING_PACKED)
        FAIL("vrc_cache_load: '%s': unknown encoding %u", n, (unsigned)c->encoding);
    if (c->flags & ~(uint32_t)(VRC_BUILD_LAZY_SHADING | VRC_BUILD_JITTER))
        FAIL("vrc_cache_load: '%s': unknown build flags 0x%x", n, (unsigned)c->flags);
    if (c->density_bits != 8 && c->density_bits != 12 && c->density_bits != 16)
        FAIL("vrc_cache_load: '%s': density_bits %u", n, (unsigned)c->density_bits);
    if (version < 2 && c->density_bits != 8)
        FAIL("vrc_cache_load: '%s': density_bits %u in a format 1 file (which has only 8)", n,
             (unsigned)c->density_bits);
    if (c->storage == VRC_STORAGE_REFLECTION_CUBE ? (c->cube_resolution < 2 || c->cube_resolution > 128)
                                                   : c->cube_resolution != 0)
        FAIL("vrc_cache_load: '%s': cube_resolution %u does not fit storage %u", n,
             (unsigned)c->cube_resolution, (unsigned)c->storage);
    if (!vrc__store_for(c->storage))
        return vrc__error(VRC_EUNSUPPORTED, "vrc_cache_load: '%s': storage %u is not supported by this build", n,
                          (unsigned)c->storage);
    if (c->air_q > (1u << c->density_bits) - 2)
        FAIL("vrc_cache_load: '%s': air level %u outside 0..%u", n, (unsigned)c->air_q,
             (unsigned)((1u << c->density_bits) - 2));
    if (version >= 2 && fields_bytes >= FIELDS_V2_BYTES) {
        c->window[0] = rd_f64(h + 296);
        c->window[1] = rd_f64(h + 304);
        /* its width too: a voxel-domain TF scales by it (inf, or NaN times 0) */
        if (!isfinite(c->window[0]) || !isfinite(c->window[1]) || c->window[0] == c->window[1] ||
            !isfinite(c->window[1] - c->window[0]))
            FAIL("vrc_cache_load: '%s': window [%g, %g] is not finite or empty", n, c->window[0], c->window[1]);
    } else {
        /* format 1 did not record the window: [0, 0] says unknown, and a
         * TF in voxel values is refused on it rather than misplaced */
        c->window[0] = 0.0;
        c->window[1] = 0.0;
    }
    c->step = rd_f64(h + 72);
    c->dt = rd_f64(h + 80);
    c->build_ms = rd_f64(h + 88);
    if (!(c->step >= 1.0 / 64 && c->step <= 64))
        FAIL("vrc_cache_load: '%s': step %g outside [1/64, 64]", n, c->step);
    if (!(c->dt > 0 && c->dt < 1e30)) FAIL("vrc_cache_load: '%s': sample distance %g", n, c->dt);
    if (!(c->build_ms >= 0 && c->build_ms < 1e30)) FAIL("vrc_cache_load: '%s': build time %g", n, c->build_ms);

    c->n_samples = rd_u64(h + 96);
    c->n_runs = rd_u64(h + 104);
    rays = (uint64_t)c->width * (uint64_t)c->height;
    max_samples = rays * VRC__MAX_RAY_SAMPLES;
    if (c->n_samples > max_samples)
        FAIL("vrc_cache_load: '%s': %llu samples for %llu rays", n, (unsigned long long)c->n_samples,
             (unsigned long long)rays);
    if (c->n_runs > c->n_samples)
        FAIL("vrc_cache_load: '%s': %llu runs but %llu samples", n, (unsigned long long)c->n_runs,
             (unsigned long long)c->n_samples);

    s->version = rd_u32(h + 112);
    s->flags = rd_u32(h + 116);
    for (a = 0; a < 3; a++) s->light_direction[a] = rd_f64(h + 120 + 8 * a);
    s->ambient = rd_f32(h + 144);
    s->diffuse = rd_f32(h + 148);
    s->specular = rd_f32(h + 152);
    s->shininess = rd_f32(h + 156);
    if (s->version != VRC_SHADING_VERSION || s->flags != 0 || !finite3(s->light_direction) ||
        !(s->ambient >= 0 && s->ambient <= 16) || !(s->diffuse >= 0 && s->diffuse <= 16) ||
        !(s->specular >= 0 && s->specular <= 16) || !(s->shininess >= 0 && s->shininess <= 4096))
        FAIL("vrc_cache_load: '%s': invalid shading (version %u)", n, (unsigned)s->version);

    cam->projection = rd_u32(h + 160);
    cam->width = rd_i32(h + 164);
    cam->height = rd_i32(h + 168);
    for (a = 0; a < 3; a++) {
        cam->eye[a] = rd_f64(h + 176 + 8 * a);
        cam->forward[a] = rd_f64(h + 200 + 8 * a);
        cam->right[a] = rd_f64(h + 224 + 8 * a);
        cam->up[a] = rd_f64(h + 248 + 8 * a);
    }
    cam->fovy_degrees = rd_f64(h + 272);
    cam->tan_half_fovy = rd_f64(h + 280);
    cam->ortho_height = rd_f64(h + 288);
    if (cam->projection > VRC_PROJECTION_ORTHOGRAPHIC || rd_u32(h + 172) != 0)
        FAIL("vrc_cache_load: '%s': unknown camera projection %u", n, (unsigned)cam->projection);
    if (cam->width != c->width || cam->height != c->height)
        FAIL("vrc_cache_load: '%s': camera is %dx%d but the cache %dx%d", n, (int)cam->width,
             (int)cam->height, (int)c->width, (int)c->height);
    if (!finite3(cam->eye) || !finite3(cam->forward) || !finite3(cam->right) || !finite3(cam->up) ||
        !(cam->fovy_degrees > 0 && cam->fovy_degrees < 180) || !(cam->tan_half_fovy > 0 && cam->tan_half_fovy < 1e30) ||
        !(cam->ortho_height >= 0 && cam->ortho_height < 1e30))
        FAIL("vrc_cache_load: '%s': invalid camera", n);
    /* the format: forward, right and up are an orthonormal basis; a zero or
     * scaled vector would make NaN or stretched rays */
    if (!unit3(cam->forward) || !unit3(cam->right) || !unit3(cam->up))
        FAIL("vrc_cache_load: '%s': camera forward, right and up must be unit vectors", n);
    return VRC_OK;
}

/* The section table: each section at the first multiple of 64 after the
 * one before (the first after the header), inside the file; known ids at
 * most once; an unknown required id means a newer format. */
static vrc_result parse_sections(section_info *info, const uint8_t *table, uint32_t n_sec, uint64_t header_bytes,
                                 const source *src)
{
    uint64_t prev_end = header_bytes;
    uint32_t i;
    memset(info, 0, sizeof(section_info) * (SEC_KNOWN + 1));
    for (i = 0; i < n_sec; i++) {
        const uint8_t *e = table + i * SECTION_ENTRY_BYTES;
        uint32_t id = rd_u32(e), flags = rd_u32(e + 4);
        uint64_t off = rd_u64(e + 8), size = rd_u64(e + 16);
        if (off != align_up(prev_end) || off > src->size || size > src->size - off)
            FAIL("vrc_cache_load: '%s': section %u (id %u) at %llu, %llu bytes, is misplaced or past the end "
                 "(%llu bytes)", src->name, (unsigned)i, (unsigned)id, (unsigned long long)off,
                 (unsigned long long)size, (unsigned long long)src->size);
        prev_end = off + size;
        if (id >= 1 && id <= SEC_KNOWN) {
            if (info[id].present)
                FAIL("vrc_cache_load: '%s': section %s appears twice", src->name, section_names[id]);
            info[id].present = 1;
            info[id].offset = off;
            info[id].size = size;
            info[id].crc = rd_u32(e + 24);
        } else if (flags & SECTION_REQUIRED) {
            return vrc__error(VRC_EVERSION,
                              "vrc_cache_load: '%s' has a required section of unknown id %u: it needs a newer vrc",
                              src->name, (unsigned)id);
        }
    }
    if (prev_end != src->size)
        FAIL("vrc_cache_load: '%s': the last section ends at %llu, not at the end of the file (%llu bytes)",
             src->name, (unsigned long long)prev_end, (unsigned long long)src->size);
    return VRC_OK;
}

/* Bytes the checksums do not cover: the padding before each section must
 * be zero. With `verify`, the sections vrc does not know are checked
 * against their checksums too (they are otherwise skipped). */
static vrc_result check_gaps(const uint8_t *table, uint32_t n_sec, uint64_t header_bytes, const source *src,
                             int verify)
{
    uint64_t prev_end = header_bytes;
    uint32_t i;
    for (i = 0; i < n_sec; i++) {
        const uint8_t *e = table + i * SECTION_ENTRY_BYTES;
        uint32_t id = rd_u32(e);
        uint64_t off = rd_u64(e + 8), size = rd_u64(e + 16), k;
        uint8_t pad[SECTION_ALIGN];
        vrc_result rc = read_at(src, prev_end, pad, (size_t)(off - prev_end));
        if (rc != VRC_OK) return rc;
        for (k = 0; k < off - prev_end; k++)
            if (pad[k] != 0) FAIL("vrc_cache_load: '%s': non-zero padding at byte %llu", src->name,
                                  (unsigned long long)(prev_end + k));
        if (verify && !(id >= 1 && id <= SEC_KNOWN)) {
            uint8_t buf[4096];
            uint32_t crc = 0;
            for (k = 0; k < size; k += sizeof buf) {
                size_t m = size - k > sizeof buf ? sizeof buf : (size_t)(size - k);
                rc = read_at(src, off + k, buf, m);
                if (rc != VRC_OK) return rc;
                crc = crc32_update(crc, buf, m);
            }
            if (crc != rd_u32(e + 24))
                FAIL("vrc_cache_load: '%s': the checksum of section %u (id %u) does not match", src->name,
                     (unsigned)i, (unsigned)id);
        }
        prev_end = off + size;
    }
    return VRC_OK;
}

static vrc_result check_section_size(const section_info *info, int id, uint64_t want, const char *name)
{
    if (!info[id].present)
        FAIL("vrc_cache_load: '%s': the %s section is missing", name, section_names[id]);
    if (info[id].size != want)
        FAIL("vrc_cache_load: '%s': the %s section has %llu bytes, not %llu", name, section_names[id],
             (unsigned long long)info[id].size, (unsigned long long)want);
    return VRC_OK;
}

/* Offsets monotonic and consistent with the counts, runs inside their ray,
 * densities above air, finite depths. */
static vrc_result check_contents(const vrc_cache *c, const char *name)
{
    size_t rays = (size_t)c->width * (size_t)c->height, r;
    uint64_t i;
    if (vrc__offset(&c->ray_sample, 0) != 0 || vrc__offset(&c->ray_run, 0) != 0)
        FAIL("vrc_cache_load: '%s': the first ray's offsets are not 0", name);
    if (vrc__offset(&c->ray_sample, rays) != c->n_samples || vrc__offset(&c->ray_run, rays) != c->n_runs)
        FAIL("vrc_cache_load: '%s': the ray offsets end at %llu samples and %llu runs, not %llu and %llu", name,
             (unsigned long long)vrc__offset(&c->ray_sample, rays), (unsigned long long)vrc__offset(&c->ray_run, rays),
             (unsigned long long)c->n_samples, (unsigned long long)c->n_runs);
    for (r = 0; r < rays; r++) {
        uint64_t s0 = vrc__offset(&c->ray_sample, r), s1 = vrc__offset(&c->ray_sample, r + 1);
        uint64_t q0 = vrc__offset(&c->ray_run, r), q1 = vrc__offset(&c->ray_run, r + 1), q, total = 0, end = 0;
        if (s1 < s0 || s1 - s0 > VRC__MAX_RAY_SAMPLES || q1 < q0 || q1 > c->n_runs || q1 - q0 > s1 - s0)
            FAIL("vrc_cache_load: '%s': ray %zu: offsets %llu..%llu samples, %llu..%llu runs are inconsistent",
                 name, r, (unsigned long long)s0, (unsigned long long)s1, (unsigned long long)q0,
                 (unsigned long long)q1);
        for (q = q0; q < q1; q++) {
            uint64_t first = c->runs[q].first, count = c->runs[q].count;
            if (count == 0 || (q > q0 && first <= end) || first + count > VRC__MAX_RAY_SAMPLES)
                FAIL("vrc_cache_load: '%s': ray %zu: run %llu (first %llu, %llu samples) is empty, overlaps "
                     "or touches the one before, or passes the ray's end", name, r, (unsigned long long)q,
                     (unsigned long long)first, (unsigned long long)count);
            end = first + count;
            total += count;
        }
        if (total != s1 - s0)
            FAIL("vrc_cache_load: '%s': ray %zu: runs hold %llu samples but the ray has %llu", name, r,
                 (unsigned long long)total, (unsigned long long)(s1 - s0));
        if (!(c->ray_t0[r] >= 0.0f && c->ray_t0[r] < 1e30f))
            FAIL("vrc_cache_load: '%s': ray %zu: entry distance %g", name, r, (double)c->ray_t0[r]);
    }
    for (i = 0; c->density && i < c->n_samples; i++) /* PACKED: vrc__packed_validate */
        if (c->density[i] <= c->air_q)
            FAIL("vrc_cache_load: '%s': sample %llu has density %u, at or below the air level %u", name,
                 (unsigned long long)i, (unsigned)c->density[i], (unsigned)c->air_q);
    for (i = 0; c->density16 && i < c->n_samples; i++) {
        uint32_t q = c->density16[i], max_q = (1u << c->density_bits) - 1;
        if (q <= c->air_q || q > max_q)
            FAIL("vrc_cache_load: '%s': sample %llu has density %u, outside the levels %u..%u above air", name,
                 (unsigned long long)i, (unsigned)q, (unsigned)c->air_q + 1, (unsigned)max_q);
    }
    if (c->storage == VRC_STORAGE_REFLECTION_CUBE && c->shade) {
        uint32_t texels = (uint32_t)vrc__cube_texels(c->cube_resolution);
        for (i = 0; i < c->n_samples; i++)
            if ((uint32_t)(c->shade[2 * i] | c->shade[2 * i + 1] << 8) >= texels)
                FAIL("vrc_cache_load: '%s': sample %llu has cube index %u of %u texels", name,
                     (unsigned long long)i, (unsigned)(c->shade[2 * i] | c->shade[2 * i + 1] << 8),
                     (unsigned)texels);
    }
    return VRC_OK;
}

typedef struct load_params {
    uint32_t flags;
    uint64_t max_bytes;
} load_params;

static vrc_result resolve_load_options(load_params *p, const vrc_cache_load_options *opts)
{
    static const vrc_cache_load_options defaults = VRC_CACHE_LOAD_OPTIONS_INIT;
    vrc_result rc;
    if (!opts) opts = &defaults;
    rc = vrc__check_version(opts->version, VRC_CACHE_LOAD_OPTIONS_VERSION, "vrc_cache_load_options");
    if (rc != VRC_OK) return rc;
    if (opts->flags & ~(uint32_t)(VRC_CACHE_LOAD_NO_MMAP | VRC_CACHE_LOAD_SKIP_CHECKSUMS))
        return vrc__error(VRC_EINVAL, "vrc_cache_load_options: unknown flags 0x%x", (unsigned)opts->flags);
    p->flags = opts->flags;
    p->max_bytes = opts->max_bytes ? opts->max_bytes : ((uint64_t)8 << 30);
    return VRC_OK;
}

/* gradient.h: the optional gradient-magnitude sections, into owned memory
 * (also when the rest is mapped): both or neither, of the right sizes. */
static vrc_result load_gmag(vrc_cache *c, const uint8_t *table, uint32_t n_sec, const source *src)
{
    uint64_t off[2] = { 0, 0 }, size[2] = { 0, 0 };
    int seen[2] = { 0, 0 };
    uint8_t raw[8];
    double gmax;
    uint32_t i;
    vrc_result rc;
    for (i = 0; i < n_sec; i++) {
        const uint8_t *e = table + i * SECTION_ENTRY_BYTES;
        uint32_t id = rd_u32(e);
        if (id != SEC_GMAG_MAX && id != SEC_GMAG) continue;
        if (seen[id - SEC_GMAG_MAX]) FAIL("vrc_cache_load: '%s': a gradient magnitude section appears twice", src->name);
        seen[id - SEC_GMAG_MAX] = 1;
        off[id - SEC_GMAG_MAX] = rd_u64(e + 8);
        size[id - SEC_GMAG_MAX] = rd_u64(e + 16);
    }
    if (!seen[0] && !seen[1]) return VRC_OK;
    if (!seen[0] || !seen[1] || size[0] != 8 || size[1] != c->n_samples)
        FAIL("vrc_cache_load: '%s': the gradient magnitude sections are incomplete or of the wrong size", src->name);
    if ((rc = read_at(src, off[0], raw, 8)) != VRC_OK) return rc;
    gmax = rd_f64(raw);
    if (!(gmax >= 0.0 && gmax < 1e30))
        FAIL("vrc_cache_load: '%s': gradient magnitude scale %g", src->name, gmax);
    c->gmag = (uint8_t *)vrc__malloc((size_t)c->n_samples ? (size_t)c->n_samples : 1);
    if (!c->gmag) return vrc__error(VRC_ENOMEM, "vrc_cache_load: out of memory for the gradient magnitudes");
    if ((rc = read_at(src, off[1], c->gmag, (size_t)c->n_samples)) != VRC_OK) return rc;
    c->gmag_max = (float)gmax;
    c->flags |= VRC_BUILD_GRADIENT_MAGNITUDE;
    return VRC_OK;
}

/* The offsets sections into c: format 3's viewed in place (and owned by
 * the offsets unless mapped), formats 1 and 2's u64 arrays narrowed. */
static vrc_result take_offsets(vrc_cache *c, uint8_t **data_of, const section_info *info, int legacy, int mapped,
                               const char *name)
{
    static const int ids[3] = { SEC_RAY_SAMPLE, SEC_RAY_RUN, SEC_RAY_BYTE };
    vrc__offsets *to[3];
    size_t rays = (size_t)c->width * (size_t)c->height;
    int k;
    to[0] = &c->ray_sample;
    to[1] = &c->ray_run;
    to[2] = &c->ray_byte;
    for (k = 0; k < 3; k++) {
        int id = ids[k];
        vrc_result rc;
        if (!data_of[id] || (legacy && id == SEC_RAY_BYTE)) continue; /* the old stream's: its decoder reads it */
        if (legacy) {
            const uint64_t *v = (const uint64_t *)(const void *)data_of[id];
            size_t r;
            for (r = 0; r < rays; r++) /* the narrow form needs them monotonic */
                if (v[r + 1] < v[r])
                    return vrc__error(VRC_EFORMAT, "vrc_cache_load: '%s': the %s offsets decrease at ray %zu", name,
                                      section_names[id], r);
            rc = vrc__offsets_make(to[k], v, rays, section_names[id]);
            if (rc == VRC_ELIMIT) rc = vrc__error(VRC_EFORMAT, "vrc_cache_load: '%s': %s", name, vrc_error_message());
        } else {
            rc = vrc__offsets_view(to[k], data_of[id], info[id].size, rays, section_names[id]);
            if (rc != VRC_OK) rc = vrc__error(rc, "vrc_cache_load: '%s': %s", name, vrc_error_message());
            else if (!mapped) {
                to[k]->owned = data_of[id];
                data_of[id] = NULL;
            }
        }
        if (rc != VRC_OK) return rc;
    }
    return VRC_OK;
}

/* Free the owned sections the cache did not take (the old offsets, the
 * segments as read, a converted stream). */
static void free_loose(uint8_t **data_of, const vrc_cache *c, int mapped)
{
    int id;
    if (mapped) return;
    for (id = 1; id <= SEC_KNOWN; id++) {
        const uint8_t *d = data_of[id];
        if (!d || d == (const uint8_t *)c->runs || d == (const uint8_t *)c->ray_t0 || d == c->density ||
            d == c->shade || d == (const uint8_t *)c->density16 || d == c->packed)
            continue;
        free(data_of[id]);
        data_of[id] = NULL;
    }
}

/* Load from `src`. With `mapping` (memory source on a little-endian host),
 * the cache takes the mapping over, unmapping it on failure, and its arrays
 * point into it; otherwise they are read into memory of their own. */
static vrc_result load_source(vrc_cache **out, const source *src, const load_params *p, void *mapping,
                              size_t mapping_size)
{
    const char *n = src->name;
    uint8_t pre[PREAMBLE_BYTES], *header = NULL;
    uint32_t header_bytes, fields_bytes, n_sec, version, min_reader;
    section_info info[SEC_KNOWN + 1];
    const vrc__store *store;
    uint8_t *data_of[SEC_KNOWN + 1]; /* each section's bytes (in the mapping, or owned until taken) */
    void *unmap_after = NULL; /* formats 1 and 2: read from the mapping, kept in memory of their own */
    vrc_cache *c;
    uint64_t rays, total;
    vrc_result rc;
    int id, wide, legacy = 0, verify = !(p->flags & VRC_CACHE_LOAD_SKIP_CHECKSUMS);

    memset(data_of, 0, sizeof data_of);

    c = (vrc_cache *)vrc__calloc(1, sizeof *c);
    if (!c) {
        if (mapping) munmap(mapping, mapping_size);
        return vrc__error(VRC_ENOMEM, "vrc_cache_load: out of memory");
    }
    c->mapping = mapping;
    c->mapping_size = mapping_size;

#define CHECK(expr)                  \
    do {                             \
        rc = (expr);                 \
        if (rc != VRC_OK) goto fail; \
    } while (0)
#define BAD(...)                                      \
    do {                                              \
        rc = vrc__error(VRC_EFORMAT, __VA_ARGS__);    \
        goto fail;                                    \
    } while (0)

    if (src->size < PREAMBLE_BYTES)
        BAD("vrc_cache_load: '%s' is truncated or not a cache file (%llu bytes)", n, (unsigned long long)src->size);
    CHECK(read_at(src, 0, pre, PREAMBLE_BYTES));
    if (memcmp(pre, cache_magic, 8) != 0) BAD("vrc_cache_load: '%s' is not a vrc cache file (bad magic)", n);
    version = rd_u32(pre + 8);
    min_reader = rd_u32(pre + 12);
    header_bytes = rd_u32(pre + 16);
    fields_bytes = rd_u32(pre + 24);
    n_sec = rd_u32(pre + 28);
    if (fields_bytes < FIELDS_V1_BYTES || fields_bytes > MAX_FIELDS_BYTES || n_sec > MAX_SECTIONS ||
        header_bytes != PREAMBLE_BYTES + fields_bytes + n_sec * SECTION_ENTRY_BYTES)
        BAD("vrc_cache_load: '%s': malformed header (%u header bytes, %u field bytes, %u sections)", n,
            (unsigned)header_bytes, (unsigned)fields_bytes, (unsigned)n_sec);
    if (header_bytes > src->size)
        BAD("vrc_cache_load: '%s' is truncated: %llu bytes, shorter than its header", n,
            (unsigned long long)src->size);
    header = (uint8_t *)vrc__malloc(header_bytes);
    if (!header) {
        rc = vrc__error(VRC_ENOMEM, "vrc_cache_load: out of memory");
        goto fail;
    }
    CHECK(read_at(src, 0, header, header_bytes));
    if (verify) {
        uint32_t crc = crc32_update(0, header, 20);
        crc = crc32_update(crc, header + 24, header_bytes - 24);
        if (crc != rd_u32(header + 20)) BAD("vrc_cache_load: '%s': the header checksum does not match", n);
    }
    if (min_reader > VRC_CACHE_FILE_VERSION) {
        rc = vrc__error(VRC_EVERSION, "vrc_cache_load: '%s' is cache format %u and needs a reader of version %u; "
                        "this vrc reads version %u", n, (unsigned)version, (unsigned)min_reader,
                        (unsigned)VRC_CACHE_FILE_VERSION);
        goto fail;
    }
    if (version == 0 || min_reader == 0 || min_reader > version)
        BAD("vrc_cache_load: '%s': bad format version %u (reader %u)", n, (unsigned)version, (unsigned)min_reader);
    /* formats 1 and 2: wide offsets and the old PACKED codec, converted */
    legacy = version < 3;
    if (legacy && mapping) {
        unmap_after = mapping;
        mapping = NULL;
        c->mapping = NULL;
        c->mapping_size = 0;
    }

    CHECK(parse_fields(c, header, version, fields_bytes, src));
    CHECK(parse_sections(info, header + PREAMBLE_BYTES + fields_bytes, n_sec, header_bytes, src));
    CHECK(check_gaps(header + PREAMBLE_BYTES + fields_bytes, n_sec, header_bytes, src, verify));
    CHECK(load_gmag(c, header + PREAMBLE_BYTES + fields_bytes, n_sec, src));
    free(header);
    header = NULL;

    store = vrc__store_for(c->storage);
    rays = (uint64_t)c->width * (uint64_t)c->height;
    if (legacy) {
        CHECK(check_section_size(info, SEC_RAY_SAMPLE, (rays + 1) * 8, n));
        CHECK(check_section_size(info, SEC_RAY_RUN, (rays + 1) * 8, n));
    } else if (!info[SEC_RAY_SAMPLE].present || !info[SEC_RAY_RUN].present) {
        BAD("vrc_cache_load: '%s': the %s section is missing", n,
            section_names[info[SEC_RAY_SAMPLE].present ? SEC_RAY_RUN : SEC_RAY_SAMPLE]);
    } /* format 3: their sizes are checked by vrc__offsets_view */
    CHECK(check_section_size(info, SEC_RUNS, c->n_runs * 8, n));
    CHECK(check_section_size(info, SEC_RAY_T0, rays * 4, n));
    wide = vrc__wide_density(c->density_bits);
    /* the density and segment sections of the other depth have no place here */
    if (info[wide ? SEC_DENSITY : SEC_DENSITY16].present || info[wide ? SEC_SEGMENTS : SEC_SEGMENTS16].present)
        BAD("vrc_cache_load: '%s': a %s section in a cache of %u density bits", n,
            section_names[info[wide ? SEC_DENSITY : SEC_DENSITY16].present ? (wide ? SEC_DENSITY : SEC_DENSITY16)
                                                                            : (wide ? SEC_SEGMENTS : SEC_SEGMENTS16)],
            (unsigned)c->density_bits);
    if (c->encoding == VRC_ENCODING_PLAIN) {
        if (wide) CHECK(check_section_size(info, SEC_DENSITY16, c->n_samples * 2, n));
        else CHECK(check_section_size(info, SEC_DENSITY, c->n_samples, n));
        if (info[SEC_SEGMENTS].present || info[SEC_SEGMENTS16].present || info[SEC_RAY_BYTE].present ||
            info[SEC_STREAM].present)
            BAD("vrc_cache_load: '%s': PACKED sections in a PLAIN cache", n);
    } else {
        if (info[SEC_DENSITY].present || info[SEC_DENSITY16].present)
            BAD("vrc_cache_load: '%s': a density section in a PACKED cache", n);
        if (legacy) CHECK(check_section_size(info, SEC_RAY_BYTE, (rays + 1) * 8, n));
        else if (!info[SEC_RAY_BYTE].present) BAD("vrc_cache_load: '%s': the ray_byte section is missing", n);
        if (!info[wide ? SEC_SEGMENTS16 : SEC_SEGMENTS].present || !info[SEC_STREAM].present)
            BAD("vrc_cache_load: '%s': a PACKED cache without its segments or stream", n);
        if (!legacy && info[SEC_STREAM].size < VRC__PACKED_PAD)
            BAD("vrc_cache_load: '%s': the stream section has %llu bytes, less than its %u bytes of padding", n,
                (unsigned long long)info[SEC_STREAM].size, (unsigned)VRC__PACKED_PAD);
        /* segments: checked against the rays below */
        c->packed_bytes = info[SEC_STREAM].size - (legacy ? 0 : VRC__PACKED_PAD);
    }
    /* records: PLAIN keeps them in the shade section, PACKED in the stream
     * unless it was shaded lazily */
    if (store->bytes_per_sample && (c->encoding == VRC_ENCODING_PLAIN || (c->flags & VRC_BUILD_LAZY_SHADING)))
        CHECK(check_section_size(info, SEC_SHADE, c->n_samples * store->bytes_per_sample, n));
    else if (info[SEC_SHADE].present)
        BAD("vrc_cache_load: '%s': a shade section this cache has no use for (storage %u)", n, (unsigned)c->storage);

    total = sizeof *c;
    for (id = 1; id <= SEC_KNOWN; id++) total += info[id].size;
    if (total > p->max_bytes) {
        rc = vrc__error(VRC_ELIMIT, "vrc_cache_load: '%s' needs %llu bytes, more than max_bytes %llu", n,
                        (unsigned long long)total, (unsigned long long)p->max_bytes);
        goto fail;
    }
    if (total > (uint64_t)(size_t)-1) {
        rc = vrc__error(VRC_ELIMIT, "vrc_cache_load: '%s' is too large for this machine", n);
        goto fail;
    }

    for (id = 1; id <= SEC_KNOWN; id++) {
        /* format 3's offsets are swapped by vrc__offsets_view */
        static const size_t elem[SEC_KNOWN + 1] = { 0, 8, 8, 4, 4, 1, 1, 1, 8, 1, 2, 2, 4 };
        size_t el = !legacy && (id == SEC_RAY_SAMPLE || id == SEC_RAY_RUN || id == SEC_RAY_BYTE) ? 1 : elem[id];
        uint8_t *data;
        if (!info[id].present || id == SEC_JITTER) continue; /* the seed: read below */
        if (mapping) {
            data = (uint8_t *)mapping + info[id].offset;
        } else {
            data = (uint8_t *)vrc__malloc_big((size_t)info[id].size, 1);
            if (!data) {
                rc = vrc__error(VRC_ENOMEM, "vrc_cache_load: out of memory for the %s section (%llu bytes)",
                                section_names[id], (unsigned long long)info[id].size);
                goto fail;
            }
        }
        data_of[id] = data;
        switch (id) {
        case SEC_RUNS: c->runs = (vrc__run *)(void *)data; break;
        case SEC_RAY_T0: c->ray_t0 = (float *)(void *)data; break;
        case SEC_DENSITY: c->density = data; break;
        case SEC_SHADE: c->shade = data; break;
        case SEC_DENSITY16: c->density16 = (uint16_t *)(void *)data; break;
        case SEC_STREAM: if (!legacy) c->packed = data; break;
        default: break; /* the offsets and segments: taken below */
        }
        if (!mapping) CHECK(read_at(src, info[id].offset, data, (size_t)info[id].size));
        if (verify && crc32_update(0, data, (size_t)info[id].size) != info[id].crc)
            BAD("vrc_cache_load: '%s': the %s section's checksum does not match", n, section_names[id]);
        if (!host_is_little_endian()) swap_elements(data, (size_t)info[id].size, el);
    }
    CHECK(take_offsets(c, data_of, info, legacy, mapping != NULL, n));
    CHECK(check_contents(c, n));
    if (legacy && c->encoding == VRC_ENCODING_PACKED) {
        /* decoded into PLAIN arrays, checked, then packed anew below */
        uint64_t n_seg = info[wide ? SEC_SEGMENTS16 : SEC_SEGMENTS].size / (wide ? 6 : 3);
        uint64_t plain = c->n_samples * ((wide ? 2 : 1) + vrc__packed_record_bytes(c));
        if (n_seg * (wide ? 6 : 3) != info[wide ? SEC_SEGMENTS16 : SEC_SEGMENTS].size ||
            c->n_samples > n_seg * VRC__SEGMENT)
            BAD("vrc_cache_load: '%s': the segments section does not hold the %llu samples' segments", n,
                (unsigned long long)c->n_samples);
        /* the samples are at most 16 a segment of a section inside the file: a bounded allocation */
        if (total + plain > p->max_bytes) {
            rc = vrc__error(VRC_ELIMIT, "vrc_cache_load: '%s' needs %llu bytes to convert, more than max_bytes %llu",
                            n, (unsigned long long)(total + plain), (unsigned long long)p->max_bytes);
            goto fail;
        }
        rc = vrc__packed_legacy_decode(c, (const uint64_t *)(const void *)data_of[SEC_RAY_BYTE],
                                       data_of[wide ? SEC_SEGMENTS16 : SEC_SEGMENTS], n_seg, data_of[SEC_STREAM],
                                       c->packed_bytes);
        if (rc != VRC_OK) BAD("vrc_cache_load: '%s': %s", n, vrc_error_message());
    }
    /* jittered sampling: the seed, with the flag and only with it */
    if ((c->flags & VRC_BUILD_JITTER) != 0 || info[SEC_JITTER].present) {
        uint8_t seed[8];
        if (!(c->flags & VRC_BUILD_JITTER) || info[SEC_JITTER].size != 8)
            BAD("vrc_cache_load: '%s': the jitter section (%llu bytes) and the VRC_BUILD_JITTER flag do not match",
                n, (unsigned long long)info[SEC_JITTER].size);
        CHECK(read_at(src, info[SEC_JITTER].offset, seed, 8));
        if (verify && crc32_update(0, seed, 8) != info[SEC_JITTER].crc)
            BAD("vrc_cache_load: '%s': the jitter section's checksum does not match", n);
        if (rd_u32(seed + 4) != 0) BAD("vrc_cache_load: '%s': the jitter section's reserved word is not 0", n);
        c->jitter_seed = rd_u32(seed);
    }
    CHECK(vrc__cache_index_segments(c)); /* ray_segment; PLAIN: the empty-space index */
    if (legacy && c->encoding == VRC_ENCODING_PACKED) {
        CHECK(vrc__packed_encode(c));
    } else if (c->encoding == VRC_ENCODING_PACKED) {
        /* the segment index is owned, also when the rest is mapped */
        int sid = wide ? SEC_SEGMENTS16 : SEC_SEGMENTS;
        uint64_t want = c->n_segments * 3 * (wide ? 2 : 1);
        void *range;
        if (info[sid].size != want)
            BAD("vrc_cache_load: '%s': the %s section has %llu bytes, not %llu", n, section_names[sid],
                (unsigned long long)info[sid].size, (unsigned long long)want);
        range = vrc__malloc((size_t)want ? (size_t)want : 1);
        if (!range) {
            rc = vrc__error(VRC_ENOMEM, "vrc_cache_load: out of memory");
            goto fail;
        }
        memcpy(range, data_of[sid], (size_t)want);
        if (wide) c->segment_range16 = (uint16_t *)range;
        else c->segment_range = (uint8_t *)range;
        vrc__packed_init_sizes(c);
        rc = vrc__packed_validate(c);
        if (rc != VRC_OK) BAD("vrc_cache_load: '%s': %s", n, vrc_error_message());
    }
    CHECK(vrc__cache_index_rays(c));
    free_loose(data_of, c, mapping != NULL);
    if (unmap_after) munmap(unmap_after, mapping_size);
#undef CHECK
#undef BAD
    *out = c;
    return VRC_OK;

fail:
    free(header);
    free_loose(data_of, c, mapping != NULL);
    vrc_cache_free(c);
    if (unmap_after) munmap(unmap_after, mapping_size);
    return rc;
}

vrc_result vrc_cache_load_memory(vrc_cache **out, const void *data, size_t size,
                                 const vrc_cache_load_options *opts)
{
    load_params p;
    source src;
    vrc_result rc;
    VRC__CHECK_ARG(out != NULL, "out");
    *out = NULL;
    VRC__CHECK_ARG(data != NULL || size == 0, "data");
    rc = resolve_load_options(&p, opts);
    if (rc != VRC_OK) return rc;
    src.name = "<memory>";
    src.mem = (const uint8_t *)data;
    src.fp = NULL;
    src.size = size;
    if (!data) {
        static const uint8_t empty = 0;
        src.mem = &empty;
    }
    rc = load_source(out, &src, &p, NULL, 0);
    if (rc == VRC_OK) vrc__clear_error();
    return rc;
}

vrc_result vrc_cache_load(vrc_cache **out, const char *path, const vrc_cache_load_options *opts)
{
    load_params p;
    source src;
    FILE *fp;
    vrc_result rc;

    VRC__CHECK_ARG(out != NULL, "out");
    *out = NULL;
    VRC__CHECK_ARG(path != NULL, "path");
    rc = resolve_load_options(&p, opts);
    if (rc != VRC_OK) return rc;
    rc = vrc__file_open_read("vrc_cache_load", path, &fp, &src.size);
    if (rc != VRC_OK) return rc;
    src.name = path;
    src.mem = NULL;
    src.fp = fp;

    if (!(p.flags & VRC_CACHE_LOAD_NO_MMAP) && host_is_little_endian() && src.size > 0 &&
        src.size <= (uint64_t)(size_t)-1) {
        void *map = mmap(NULL, (size_t)src.size, PROT_READ, MAP_PRIVATE, fileno(fp), 0);
        if (map != MAP_FAILED) {
            fclose(fp); /* the mapping stays valid */
            src.fp = NULL;
            src.mem = (const uint8_t *)map;
            rc = load_source(out, &src, &p, map, (size_t)src.size);
            if (rc == VRC_OK) vrc__clear_error();
            return rc;
        }
        /* no mapping (e.g. a file system without mmap): read it instead */
    }
    rc = load_source(out, &src, &p, NULL, 0);
    fclose(fp);
    if (rc == VRC_OK) vrc__clear_error();
    return rc;
}
