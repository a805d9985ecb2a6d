/* tests/test_cache_file.c - cache files: round trips give bit-identical
 * composites (mapped, read and from memory); truncated, bit-flipped,
 * inconsistent and newer-version files are refused with the right code;
 * failed saves leave no temporary file and never clobber the target.
 *
 * The file layout used to craft files here comes from doc/cache-format.md,
 * so these tests also check that document. */
#define _POSIX_C_SOURCE 200809L
#include "check.h"

#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

static char tmp_dir[256];

/* ---- helpers ------------------------------------------------------------- */

static uint32_t crc32_of(const uint8_t *p, size_t n, uint32_t crc)
{
    size_t i;
    int k;
    crc = ~crc;
    for (i = 0; i < n; i++) {
        crc ^= p[i];
        for (k = 0; k < 8; k++) crc = (crc & 1) ? 0xEDB88320u ^ (crc >> 1) : crc >> 1;
    }
    return ~crc;
}

static uint32_t get32(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

static uint64_t get64(const uint8_t *p)
{
    return (uint64_t)get32(p) | (uint64_t)get32(p + 4) << 32;
}

static void put32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}

static void put64(uint8_t *p, uint64_t v)
{
    put32(p, (uint32_t)v);
    put32(p + 4, (uint32_t)(v >> 32));
}

/* Recompute the header checksum (doc: bytes [0, 20) then [24, header_bytes)). */
static void fix_header_crc(uint8_t *b)
{
    uint32_t hb = get32(b + 16);
    uint32_t crc = crc32_of(b, 20, 0);
    crc = crc32_of(b + 24, hb - 24, crc);
    put32(b + 20, crc);
}

/* The section table entry of section `id`, or NULL. */
static uint8_t *section_entry(uint8_t *b, uint32_t id)
{
    uint32_t fields = get32(b + 24), n = get32(b + 28), i;
    for (i = 0; i < n; i++) {
        uint8_t *e = b + 32 + fields + 32 * i;
        if (get32(e) == id) return e;
    }
    return NULL;
}

static uint8_t *read_file(const char *path, size_t *size)
{
    FILE *fp = fopen(path, "rb");
    uint8_t *buf;
    long n;
    if (!fp) return NULL;
    fseek(fp, 0, SEEK_END);
    n = ftell(fp);
    fseek(fp, 0, SEEK_SET);
    buf = (uint8_t *)malloc(n > 0 ? (size_t)n : 1);
    if (fread(buf, 1, (size_t)n, fp) != (size_t)n) {
        free(buf);
        buf = NULL;
    }
    fclose(fp);
    *size = (size_t)n;
    return buf;
}

static int write_file(const char *path, const void *data, size_t n)
{
    FILE *fp = fopen(path, "wb");
    int ok;
    if (!fp) return 0;
    ok = fwrite(data, 1, n, fp) == n;
    return fclose(fp) == 0 && ok;
}

static void path_in_tmp(char *out, size_t cap, const char *name)
{
    snprintf(out, cap, "%s/%s", tmp_dir, name);
}

/* Files in the temporary folder whose name contains ".tmp-". */
static int count_temp_files(const char *dir)
{
    DIR *d = opendir(dir);
    struct dirent *e;
    int n = 0;
    if (!d) return -1;
    while ((e = readdir(d)) != NULL)
        if (strstr(e->d_name, ".tmp-")) n++;
    closedir(d);
    return n;
}

typedef struct fixture {
    vrc_volume *volume;
    vrc_tf *tf[3];
} fixture;

static void fixture_init(fixture *f)
{
    static const float color[] = { 0.0f, 0.9f, 0.3f, 0.1f, 0.5f, 0.2f, 0.8f, 0.4f, 1.0f, 1.0f, 1.0f, 0.9f };
    static const float op_soft[] = { 0.0f, 0.0f, 0.2f, 0.05f, 0.5f, 0.3f, 1.0f, 0.9f };
    static const float op_steep[] = { 0.0f, 0.0f, 0.35f, 0.0f, 0.4f, 1.0f, 1.0f, 1.0f };
    REQUIRE_OK(vrc_volume_create_phantom(&f->volume, VRC_PHANTOM_SHEPP_LOGAN, 28, VRC_VOXEL_U8));
    REQUIRE_OK(vrc_tf_from_points(&f->tf[0], color, 3, op_soft, 4, 0));
    REQUIRE_OK(vrc_tf_from_points(&f->tf[1], color, 3, op_steep, 4, 0));
    REQUIRE_OK(vrc_tf_from_points(&f->tf[2], NULL, 0, NULL, 0, 37)); /* opaque white: early termination */
}

static void fixture_free(fixture *f)
{
    int i;
    for (i = 0; i < 3; i++) vrc_tf_free(f->tf[i]);
    vrc_volume_free(f->volume);
}

static vrc_cache *build(const fixture *f, uint32_t storage, uint32_t projection, double step, double air,
                        const vrc_shading *shading)
{
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
    vrc_camera *cam = NULL;
    vrc_cache *cache = NULL;
    co.width = 37;
    co.height = 29;
    co.projection = projection;
    REQUIRE_OK(vrc_camera_orbit(&cam, f->volume, 30.0, 20.0, 1.2, &co));
    bo.storage = storage;
    bo.step = step;
    bo.air_threshold = air;
    bo.shading = shading;
    bo.threads = 2;
    REQUIRE_OK(vrc_cache_build(&cache, f->volume, cam, &bo));
    vrc_camera_free(cam);
    return cache;
}

/* 1 if both caches composite to the same image, bit for bit, for every TF
 * of the fixture and two terminations. */
static int same_composites(const fixture *f, const vrc_cache *a, const vrc_cache *b)
{
    vrc_image *ia = NULL, *ib = NULL;
    vrc_composite_options o = VRC_COMPOSITE_OPTIONS_INIT;
    int t, k, same = 1;
    size_t n;
    if (vrc_cache_width(a) != vrc_cache_width(b) || vrc_cache_height(a) != vrc_cache_height(b)) return 0;
    REQUIRE_OK(vrc_image_create(&ia, vrc_cache_width(a), vrc_cache_height(a)));
    REQUIRE_OK(vrc_image_create(&ib, vrc_cache_width(a), vrc_cache_height(a)));
    n = (size_t)vrc_cache_width(a) * (size_t)vrc_cache_height(a) * 4 * sizeof(float);
    for (t = 0; t < 3; t++)
        for (k = 0; k < 2; k++) {
            o.termination = k ? 0.9 : 0.0;
            o.background[2] = k ? 0.25f : 0.0f;
            o.background[3] = k ? 1.0f : 0.0f;
            REQUIRE_OK(vrc_composite(ia, a, f->tf[t], &o));
            REQUIRE_OK(vrc_composite(ib, b, f->tf[t], &o));
            if (memcmp(vrc_image_data(ia), vrc_image_data(ib), n) != 0) same = 0;
        }
    vrc_image_free(ia);
    vrc_image_free(ib);
    return same;
}

/* The composite of a cache is not all zero (so comparisons mean something). */
static int has_content(const fixture *f, const vrc_cache *c)
{
    vrc_image *img = NULL;
    size_t i, n = (size_t)vrc_cache_width(c) * (size_t)vrc_cache_height(c) * 4;
    int any = 0;
    REQUIRE_OK(vrc_image_create(&img, vrc_cache_width(c), vrc_cache_height(c)));
    REQUIRE_OK(vrc_composite(img, c, f->tf[0], NULL));
    for (i = 0; i < n; i++)
        if (vrc_image_data(img)[i] > 0.01f) any = 1;
    vrc_image_free(img);
    return any;
}

static int same_stats(const vrc_cache *a, const vrc_cache *b)
{
    vrc_cache_stats sa = VRC_CACHE_STATS_INIT, sb = VRC_CACHE_STATS_INIT;
    REQUIRE_OK(vrc_cache_get_stats(&sa, a));
    REQUIRE_OK(vrc_cache_get_stats(&sb, b));
    return sa.storage == sb.storage && sa.encoding == sb.encoding && sa.flags == sb.flags &&
           sa.width == sb.width && sa.height == sb.height && sa.density_bits == sb.density_bits &&
           sa.samples == sb.samples && sa.runs == sb.runs && sa.step == sb.step && sa.build_ms == sb.build_ms &&
           sa.window[0] == sb.window[0] && sa.window[1] == sb.window[1];
}

/* 1 if both caches read back the same samples (indices, densities at
 * their depth, records) on every ray. */
static int same_rays(const vrc_cache *a, const vrc_cache *b)
{
    enum { CAP = 4096 };
    static uint32_t ia[CAP], ib[CAP];
    static uint16_t da[CAP], db[CAP];
    static uint8_t ra[2 * CAP], rb[2 * CAP];
    int32_t x, y;
    for (y = 0; y < vrc_cache_height(a); y++)
        for (x = 0; x < vrc_cache_width(a); x++) {
            size_t na = 0, nb = 0;
            REQUIRE_OK(vrc_cache_read_ray16(a, x, y, ia, da, ra, CAP, &na));
            REQUIRE_OK(vrc_cache_read_ray16(b, x, y, ib, db, rb, CAP, &nb));
            if (na != nb || memcmp(ia, ib, na * sizeof *ia) != 0 || memcmp(da, db, na * sizeof *da) != 0 ||
                memcmp(ra, rb, na * vrc_cache_record_bytes(a)) != 0)
                return 0;
        }
    return 1;
}

/* ---- tests ---------------------------------------------------------------- */

static const char *format1_path; /* tests/data/cache-v1.vrcc (argv[1]) */
static const char *format2_path; /* tests/data/cache-v2-12bit.vrcc (argv[2]) */
static const char *format3_path; /* tests/data/cache-v3-16bit.vrcc (argv[3]) */

static void test_options(void)
{
    vrc_cache_save_options so, so_init = VRC_CACHE_SAVE_OPTIONS_INIT;
    vrc_cache_load_options lo, lo_init = VRC_CACHE_LOAD_OPTIONS_INIT;
    vrc_cache *c = (vrc_cache *)0x1;
    CHECK_OK(vrc_cache_save_options_init(&so, VRC_CACHE_SAVE_OPTIONS_VERSION));
    CHECK(memcmp(&so, &so_init, sizeof so) == 0);
    CHECK_OK(vrc_cache_load_options_init(&lo, VRC_CACHE_LOAD_OPTIONS_VERSION));
    CHECK(memcmp(&lo, &lo_init, sizeof lo) == 0);
    CHECK_RC(vrc_cache_save_options_init(&so, 2), VRC_EVERSION);
    CHECK_RC(vrc_cache_load_options_init(&lo, 0), VRC_EINVAL);
    CHECK_RC(vrc_cache_load_options_init(NULL, 1), VRC_EINVAL);
    CHECK_RC(vrc_cache_load(NULL, "x", NULL), VRC_EINVAL);
    CHECK_RC(vrc_cache_load(&c, NULL, NULL), VRC_EINVAL);
    CHECK(c == NULL);
    lo.flags = 0x80;
    CHECK_RC(vrc_cache_load_memory(&c, "", 0, &lo), VRC_EINVAL);
    lo.flags = 0;
    lo.version = 9;
    CHECK_RC(vrc_cache_load_memory(&c, "", 0, &lo), VRC_EVERSION);
    CHECK_RC(vrc_cache_load_memory(&c, NULL, 0, NULL), VRC_EFORMAT);
    CHECK_RC(vrc_cache_load(&c, "/nonexistent/dir/x.vrcc", NULL), VRC_EIO);
    CHECK(strstr(vrc_error_message(), "/nonexistent/dir/x.vrcc") != NULL);
    CHECK_RC(vrc_cache_load(&c, tmp_dir, NULL), VRC_EIO); /* a folder */
    CHECK_RC(vrc_cache_save(NULL, "x", NULL), VRC_EINVAL);
}

static void test_round_trip(const fixture *f)
{
    static const uint32_t storages[2] = { VRC_STORAGE_PRESHADE, VRC_STORAGE_NONE };
    vrc_shading sh = VRC_SHADING_INIT;
    char path[512];
    int s, p;
    sh.light_direction[0] = 0.3;
    sh.light_direction[1] = -1.0;
    sh.light_direction[2] = 0.5;
    sh.shininess = 7.0f;
    path_in_tmp(path, sizeof path, "round.vrcc");
    for (s = 0; s < 2; s++)
        for (p = 0; p < 2; p++) {
            vrc_cache *orig = build(f, storages[s], p ? VRC_PROJECTION_ORTHOGRAPHIC : VRC_PROJECTION_PERSPECTIVE,
                                    p ? 0.7 : 1.0, p ? 0.1 : 0.0, s == 0 && p ? &sh : NULL);
            vrc_cache *mapped = NULL, *read = NULL, *mem = NULL;
            vrc_cache_load_options lo = VRC_CACHE_LOAD_OPTIONS_INIT;
            uint8_t *bytes;
            size_t size = 0;
            CHECK(has_content(f, orig));
            CHECK_OK(vrc_cache_save(orig, path, NULL));
            CHECK_OK(vrc_cache_load(&mapped, path, NULL));
            lo.flags = VRC_CACHE_LOAD_NO_MMAP;
            CHECK_OK(vrc_cache_load(&read, path, &lo));
            bytes = read_file(path, &size);
            CHECK(bytes != NULL && size > 512);
            CHECK(bytes && memcmp(bytes, "\x89VRC\r\n\x1a\n", 8) == 0);
            CHECK(bytes && get32(bytes + 8) == VRC_CACHE_FILE_VERSION);
            CHECK(bytes && get64(bytes + 32) == size);
            CHECK_OK(vrc_cache_load_memory(&mem, bytes, size, NULL));
            if (mapped && read && mem) {
                CHECK(same_composites(f, orig, mapped));
                CHECK(same_composites(f, orig, read));
                CHECK(same_composites(f, orig, mem));
                CHECK(same_stats(orig, mapped));
                CHECK(same_stats(orig, read));
                CHECK(same_stats(orig, mem));
            }
            /* saving a loaded cache gives the same bytes */
            if (mapped) {
                char again[512];
                uint8_t *b2;
                size_t n2 = 0;
                path_in_tmp(again, sizeof again, "again.vrcc");
                CHECK_OK(vrc_cache_save(mapped, again, NULL));
                b2 = read_file(again, &n2);
                CHECK(b2 && bytes && n2 == size && memcmp(b2, bytes, size) == 0);
                free(b2);
                unlink(again);
            }
            /* a mapped cache survives its file being replaced by a new save */
            if (mapped && s == 0 && p == 0) {
                vrc_cache *other = build(f, VRC_STORAGE_NONE, VRC_PROJECTION_ORTHOGRAPHIC, 2.0, 0.0, NULL);
                CHECK_OK(vrc_cache_save(other, path, NULL));
                CHECK(same_composites(f, orig, mapped));
                vrc_cache_free(other);
            }
            free(bytes);
            vrc_cache_free(mapped);
            vrc_cache_free(read);
            vrc_cache_free(mem);
            vrc_cache_free(orig);
        }
    unlink(path);
}

/* Every storage x encoding x lazy/eager: saved, loaded three ways, and
 * composited to the same images; a lazy cache loads shaded (its volume is
 * not in the file). Returns the bytes of a PACKED cube file for the
 * corruption tests. */
/* Every storage x encoding x lazy x density depth saves and loads to the
 * same composites, samples and stats. Returns the bytes of a PACKED
 * reflection-cube file of `keep_bits` density bits (for the corruption
 * tests) and, in *plain_wide, of a PLAIN 12-bit one. */
static uint8_t *test_round_trip_kinds(const fixture *f, uint32_t keep_bits, size_t *packed_size, uint8_t **plain_wide,
                                      size_t *plain_wide_size)
{
    static const uint32_t storages[3] = { VRC_STORAGE_PRESHADE, VRC_STORAGE_REFLECTION_CUBE, VRC_STORAGE_NONE };
    static const uint32_t depths[3] = { 8, 12, 16 };
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    vrc_camera *cam = NULL;
    uint8_t *keep = NULL;
    char path[512];
    int s, e, lazy, d;
    co.width = 41;
    co.height = 33;
    REQUIRE_OK(vrc_camera_orbit(&cam, f->volume, 50.0, 25.0, 1.1, &co));
    path_in_tmp(path, sizeof path, "kinds.vrcc");
    for (d = 0; d < 3; d++)
    for (s = 0; s < 3; s++)
        for (e = VRC_ENCODING_PLAIN; e <= VRC_ENCODING_PACKED; e++)
            for (lazy = 0; lazy <= 1; lazy++) {
                vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
                vrc_cache_load_options lo = VRC_CACHE_LOAD_OPTIONS_INIT;
                vrc_cache *orig = NULL, *mapped = NULL, *read = NULL, *mem = NULL;
                vrc_cache_stats st = VRC_CACHE_STATS_INIT;
                uint8_t *bytes;
                size_t size = 0;
                bo.storage = storages[s];
                bo.encoding = (uint32_t)e;
                bo.flags = lazy ? VRC_BUILD_LAZY_SHADING : 0;
                bo.cube_resolution = 20;
                bo.density_bits = depths[d];
                bo.air_threshold = 0.02;
                REQUIRE_OK(vrc_cache_build(&orig, f->volume, cam, &bo));
                CHECK_OK(vrc_cache_save(orig, path, NULL));
                CHECK_OK(vrc_cache_load(&mapped, path, NULL));
                lo.flags = VRC_CACHE_LOAD_NO_MMAP;
                CHECK_OK(vrc_cache_load(&read, path, &lo));
                bytes = read_file(path, &size);
                CHECK(bytes != NULL);
                if (bytes) CHECK_OK(vrc_cache_load_memory(&mem, bytes, size, NULL));
                if (mapped && read && mem) {
                    CHECK(same_composites(f, orig, mapped));
                    CHECK(same_composites(f, orig, read));
                    CHECK(same_composites(f, orig, mem));
                    CHECK(same_stats(orig, mem));
                    CHECK(same_rays(orig, mapped));
                    CHECK(same_rays(orig, read));
                    CHECK_OK(vrc_cache_get_stats(&st, mem));
                    CHECK(st.storage == storages[s] && st.encoding == (uint32_t)e && st.density_bits == depths[d]);
                    CHECK(st.window[0] == 0.0 && st.window[1] == 255.0);
                }
                /* format 3, for format 3 readers (its offsets and PACKED codec are new) */
                if (bytes) CHECK(get32(bytes + 8) == 3 && get32(bytes + 12) == 3);
                if (s == 1 && e == VRC_ENCODING_PACKED && !lazy && depths[d] == keep_bits) {
                    keep = bytes;
                    *packed_size = size;
                } else if (s == 0 && e == VRC_ENCODING_PLAIN && !lazy && depths[d] == 12) {
                    *plain_wide = bytes;
                    *plain_wide_size = size;
                } else {
                    free(bytes);
                }
                vrc_cache_free(orig);
                vrc_cache_free(mapped);
                vrc_cache_free(read);
                vrc_cache_free(mem);
            }
    unlink(path);
    vrc_camera_free(cam);
    return keep;
}

/* A PLAIN 12-bit file whose densities pass the top level (4095) or fall
 * to air is refused, even with the checksums skipped: a level past the
 * table would be read out of bounds. */
static void test_wide_densities(const uint8_t *bytes, size_t size)
{
    vrc_cache_load_options skip = VRC_CACHE_LOAD_OPTIONS_INIT;
    uint8_t *b = (uint8_t *)malloc(size), *e = section_entry((uint8_t *)bytes, 10);
    static const uint16_t bad[2] = { 4096, 0 };
    vrc_cache *c = NULL;
    int k;
    skip.flags = VRC_CACHE_LOAD_SKIP_CHECKSUMS;
    CHECK(e != NULL && get64(e + 16) >= 2); /* the density16 section (id 10) */
    CHECK(get32(bytes + 60) == 12);
    for (k = 0; e && k < 2; k++) {
        memcpy(b, bytes, size);
        b[get64(e + 8)] = (uint8_t)bad[k];
        b[get64(e + 8) + 1] = (uint8_t)(bad[k] >> 8);
        CHECK_RC(vrc_cache_load_memory(&c, b, size, &skip), VRC_EFORMAT);
        CHECK(strstr(vrc_error_message(), "outside the levels") != NULL);
        CHECK(c == NULL);
    }
    /* a 12-bit cache cannot claim format 1 */
    memcpy(b, bytes, size);
    put32(b + 8, 1);
    put32(b + 12, 1);
    fix_header_crc(b);
    CHECK_RC(vrc_cache_load_memory(&c, b, size, NULL), VRC_EFORMAT);
    free(b);
}

/* A cache file saved by an older format still loads, mapped and read, and
 * composites and reads back as the same cache built now (a 16x16 PACKED
 * view of a 24^3 Shepp-Logan phantom, air 0.05) with `density_bits` of a
 * `voxel_type` phantom; its stats give that depth and `window`. */
static void check_older_format(const fixture *f, const char *path, uint32_t format, uint32_t voxel_type,
                               uint32_t density_bits, const double window[2])
{
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
    vrc_cache_load_options lo = VRC_CACHE_LOAD_OPTIONS_INIT;
    vrc_cache_stats st = VRC_CACHE_STATS_INIT;
    vrc_volume *v = NULL;
    vrc_camera *cam = NULL;
    vrc_cache *fresh = NULL, *old = NULL, *old_read = NULL;
    size_t size = 0;
    uint8_t *bytes = read_file(path, &size);
    CHECK(bytes != NULL);
    if (!bytes) {
        fprintf(stderr, "cannot read the format %u file '%s'\n", (unsigned)format, path);
        return;
    }
    CHECK(get32(bytes + 8) == format);
    if (format == 1) CHECK(get32(bytes + 24) == 264); /* format 1's header size */
    co.width = 16;
    co.height = 16;
    bo.encoding = VRC_ENCODING_PACKED;
    bo.air_threshold = 0.05;
    bo.density_bits = density_bits;
    REQUIRE_OK(vrc_volume_create_phantom(&v, VRC_PHANTOM_SHEPP_LOGAN, 24, voxel_type));
    REQUIRE_OK(vrc_camera_orbit(&cam, v, 30, 20, 1, &co));
    REQUIRE_OK(vrc_cache_build(&fresh, v, cam, &bo));
    CHECK_OK(vrc_cache_load(&old, path, NULL));
    lo.flags = VRC_CACHE_LOAD_NO_MMAP;
    CHECK_OK(vrc_cache_load(&old_read, path, &lo));
    if (old && old_read) {
        CHECK(has_content(f, old));
        CHECK(same_composites(f, fresh, old));
        CHECK(same_composites(f, fresh, old_read));
        CHECK(same_rays(fresh, old));
        CHECK_OK(vrc_cache_get_stats(&st, old));
        CHECK(st.density_bits == density_bits && st.window[0] == window[0] && st.window[1] == window[1]);
        CHECK(st.encoding == VRC_ENCODING_PACKED && st.samples > 100);
    }
    vrc_cache_free(old);
    vrc_cache_free(old_read);
    vrc_cache_free(fresh);
    vrc_camera_free(cam);
    vrc_volume_free(v);
    free(bytes);
}

/* tests/data/cache-v1.vrcc was saved by vrc 0.1 (cache format 1, recipe in
 * tests/data/make_cache_v1.c). Format 1 kept no window: it loads as
 * [0, 0], unknown. */
static void test_format1_file(const fixture *f)
{
    static const double unknown[2] = { 0.0, 0.0 };
    check_older_format(f, format1_path, 1, VRC_VOXEL_U8, 8, unknown);
}

/* tests/data/cache-v2-12bit.vrcc was saved by the format 2 code (recipe
 * in tests/data/make_cache_v2.c: a 12-bit PACKED cache of a u16 phantom). */
static void test_format2_file(const fixture *f)
{
    static const double u16_window[2] = { 0.0, 65535.0 };
    check_older_format(f, format2_path, 2, VRC_VOXEL_U16, 12, u16_window);
}

/* tests/data/cache-v3-16bit.vrcc was saved by the first format 3 code
 * (recipe in tests/data/make_cache_v3.c: a 16-bit PACKED cache of a u16
 * phantom, its offsets narrow and its stream bit-packed), so a later
 * change of the codec or the offsets that old files cannot follow fails. */
static void test_format3_file(const fixture *f)
{
    static const double u16_window[2] = { 0.0, 65535.0 };
    check_older_format(f, format3_path, 3, VRC_VOXEL_U16, 16, u16_window);
}

/* A format 2 PACKED file whose segments section holds enough segments for
 * its samples at 16 a segment, but fewer than its rays use (a ray's last
 * segment may hold fewer): refused, without reading past the section. The
 * section shrinks inside its 64-byte block, so nothing else moves. */
static void test_format2_short_segments(void)
{
    vrc_cache_load_options lo = VRC_CACHE_LOAD_OPTIONS_INIT;
    vrc_cache *c = NULL;
    size_t size = 0;
    uint8_t *b = read_file(format2_path, &size), *e;
    uint64_t off, bytes, room, shorter;
    CHECK(b != NULL);
    if (!b) return;
    e = section_entry(b, 11); /* segments16 */
    CHECK(e != NULL);
    if (e) {
        off = get64(e + 8);
        bytes = get64(e + 16);
        room = (off + bytes) % 64; /* its bytes in its last 64-byte block */
        shorter = room ? bytes - 6 * ((room - 1) / 6) : bytes; /* whole segments of 6 bytes fewer */
        CHECK(shorter < bytes && shorter % 6 == 0 && get64(b + 96) <= shorter / 6 * 16);
        memset(b + off + shorter, 0, (size_t)(bytes - shorter));
        put64(e + 16, shorter);
        put32(e + 24, crc32_of(b + off, (size_t)shorter, 0));
        fix_header_crc(b);
        CHECK_RC(vrc_cache_load_memory(&c, b, size, NULL), VRC_EFORMAT);
        CHECK(c == NULL);
        lo.flags = VRC_CACHE_LOAD_SKIP_CHECKSUMS;
        CHECK_RC(vrc_cache_load_memory(&c, b, size, &lo), VRC_EFORMAT);
    }
    free(b);
}

/* vrc_cache_stats version 1 callers (the struct without the window) get
 * their fields and nothing written past them; version 2 gets the window. */
static void test_stats_versions(const vrc_cache *cache)
{
    union {
        vrc_cache_stats st;
        uint8_t bytes[sizeof(vrc_cache_stats)];
    } u;
    size_t v1_size = offsetof(vrc_cache_stats, window), i;
    int untouched = 1;
    CHECK(VRC_CACHE_STATS_VERSION == 2);
    memset(u.bytes, 0xA5, sizeof u.bytes);
    u.st.version = 1;
    CHECK_OK(vrc_cache_get_stats(&u.st, cache));
    CHECK(u.st.density_bits == 8 && u.st.width == 37 && u.st.samples > 0 && u.st.step == 1.0);
    for (i = v1_size; i < sizeof u.bytes; i++)
        if (u.bytes[i] != 0xA5) untouched = 0;
    CHECK(untouched);
    u.st.version = 2;
    CHECK_OK(vrc_cache_get_stats(&u.st, cache));
    CHECK(u.st.window[0] == 0.0 && u.st.window[1] == 255.0); /* the u8 phantom's window */
    u.st.version = 3;
    CHECK_RC(vrc_cache_get_stats(&u.st, cache), VRC_EVERSION);
}

/* A camera that sees none of the volume: every section but the ray tables
 * is empty. */
static void test_empty_cache(const fixture *f)
{
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    vrc_camera *cam = NULL;
    vrc_cache *c = NULL, *back = NULL;
    vrc_cache_stats st = VRC_CACHE_STATS_INIT;
    const double eye[3] = { 100, 0, 0 }, target[3] = { 200, 0, 0 }, up[3] = { 0, 0, 1 };
    char path[512];
    co.width = 5;
    co.height = 3;
    REQUIRE_OK(vrc_camera_look_at(&cam, eye, target, up, &co));
    REQUIRE_OK(vrc_cache_build(&c, f->volume, cam, NULL));
    path_in_tmp(path, sizeof path, "empty.vrcc");
    CHECK_OK(vrc_cache_save(c, path, NULL));
    CHECK_OK(vrc_cache_load(&back, path, NULL));
    if (back) {
        CHECK_OK(vrc_cache_get_stats(&st, back));
        CHECK(st.samples == 0 && st.runs == 0 && st.width == 5 && st.height == 3);
        CHECK(same_composites(f, c, back));
    }
    vrc_cache_free(back);
    vrc_cache_free(c);
    vrc_camera_free(cam);
    unlink(path);
}

/* Every truncation is refused, from memory and from a (mapped) file. */
static void test_truncated(const uint8_t *bytes, size_t size)
{
    vrc_cache_load_options skip = VRC_CACHE_LOAD_OPTIONS_INIT;
    char path[512];
    size_t n, tested = 0;
    int bad = 0, bad_skip = 0, bad_file = 0;
    skip.flags = VRC_CACHE_LOAD_SKIP_CHECKSUMS;
    path_in_tmp(path, sizeof path, "trunc.vrcc");
    for (n = 0; n < size; n += (n < 1024 ? 1 : 1 + size / 300)) {
        vrc_cache *c = (vrc_cache *)0x1;
        if (vrc_cache_load_memory(&c, bytes, n, NULL) != VRC_EFORMAT || c != NULL) bad++;
        if (vrc_cache_load_memory(&c, bytes, n, &skip) != VRC_EFORMAT || c != NULL) bad_skip++;
        if (n % 7 == 0 || n > 1024) {
            vrc_result rc;
            REQUIRE_OK(write_file(path, bytes, n) ? VRC_OK : VRC_EIO);
            rc = vrc_cache_load(&c, path, NULL);
            if (rc != VRC_EFORMAT || c != NULL) bad_file++;
            if (n == 100) CHECK(strstr(vrc_error_message(), "truncated") != NULL);
        }
        tested++;
    }
    CHECK(tested > 1000);
    CHECK(bad == 0);
    CHECK(bad_skip == 0);
    CHECK(bad_file == 0);
    /* and one byte too many */
    {
        uint8_t *longer = (uint8_t *)calloc(size + 1, 1);
        vrc_cache *c = NULL;
        memcpy(longer, bytes, size);
        CHECK_RC(vrc_cache_load_memory(&c, longer, size + 1, NULL), VRC_EFORMAT);
        free(longer);
    }
    unlink(path);
}

/* Every single-bit flip in the header and padding, and many in the
 * sections, is refused with VRC_EFORMAT; with the checksums skipped, what
 * still loads must composite safely. */
static void test_bit_flips(const fixture *f, const uint8_t *bytes, size_t size)
{
    vrc_cache_load_options skip = VRC_CACHE_LOAD_OPTIONS_INIT;
    uint8_t *copy = (uint8_t *)malloc(size);
    vrc_image *img = NULL;
    size_t pos, flips = 0;
    int bad = 0, loaded_skip = 0, wrong_skip = 0;
    uint32_t hb = get32(bytes + 16);
    skip.flags = VRC_CACHE_LOAD_SKIP_CHECKSUMS;
    memcpy(copy, bytes, size);
    for (pos = 0; pos < size; pos += (pos < 600 ? 1 : 1 + (size_t)(check_rand() * 97))) {
        int bit;
        for (bit = 0; bit < 8; bit += (pos < hb ? 1 : 3)) {
            vrc_cache *c = NULL;
            vrc_result rc;
            copy[pos] ^= (uint8_t)(1u << bit);
            rc = vrc_cache_load_memory(&c, copy, size, NULL);
            if (rc != VRC_EFORMAT || c != NULL) {
                if (bad < 5) fprintf(stderr, "flip at %zu bit %d: %s\n", pos, bit, vrc_result_string(rc));
                bad++;
            }
            vrc_cache_free(c);
            c = NULL;
            rc = vrc_cache_load_memory(&c, copy, size, &skip);
            if (rc == VRC_OK) {
                loaded_skip++;
                if (!img) REQUIRE_OK(vrc_image_create(&img, vrc_cache_width(c), vrc_cache_height(c)));
                if (vrc_image_width(img) == vrc_cache_width(c) && vrc_image_height(img) == vrc_cache_height(c))
                    CHECK_OK(vrc_composite(img, c, f->tf[0], NULL));
            } else if (rc != VRC_EFORMAT && rc != VRC_EUNSUPPORTED && rc != VRC_EVERSION) {
                wrong_skip++;
            }
            vrc_cache_free(c);
            copy[pos] ^= (uint8_t)(1u << bit);
            flips++;
        }
    }
    CHECK(flips > 3000);
    CHECK(bad == 0);
    CHECK(wrong_skip == 0);
    CHECK(loaded_skip > 0); /* flips in densities and shading terms load without checksums */
    vrc_image_free(img);
    free(copy);
}

/* Inconsistencies behind valid checksums (so the structural checks, not
 * the CRCs, must catch them). */
static void test_inconsistent(const uint8_t *bytes, size_t size)
{
    uint8_t *b = (uint8_t *)malloc(size);
    vrc_cache *c = NULL;
    int k;
    for (k = 0; k < 18; k++) {
        uint8_t *e;
        uint32_t sec = 0;
        double dv;
        uint64_t bits;
        vrc_result want = VRC_EFORMAT;
        memcpy(b, bytes, size);
        switch (k) {
        case 0: put32(b + 40, 0); break;                              /* width 0 */
        case 1: put32(b + 44, 20000); break;                          /* height above the limit */
        case 2: put32(b + 48, 7); break;                              /* unknown storage */
        case 3: put32(b + 48, 2); put32(b + 64, 32); break;           /* preshade records relabelled as cube indices */
        case 4: put32(b + 68, 255); break;                            /* air level */
        case 5: put64(b + 80, 0x7ff8000000000000ull); break;       /* dt NaN */
        case 6: put64(b + 96, get64(b + 96) + 1); break;              /* n_samples */
        case 7:  /* ray_sample(1) jumps past the end */
        case 15: /* block 1 of ray_sample does not start at its base */
        case 16: /* ray_run's section one rel entry short (its bytes zero padding now) */
        {
            /* format 3: a u64 base per 32 rays, then a 16 or 32-bit rel entry a ray */
            uint64_t rays = (uint64_t)get32(b + 40) * get32(b + 44), head = 8 * ((rays >> 5) + 1), at, width;
            e = section_entry(b, k == 16 ? 2 : 1);
            at = get64(e + 8);
            width = (get64(e + 16) - head) / (rays + 1);
            CHECK(rays > 32 && (width == 2 || width == 4) && get64(e + 16) == head + width * (rays + 1));
            if (k == 16) {
                memset(b + at + get64(e + 16) - width, 0, (size_t)width);
                put64(e + 16, get64(e + 16) - width);
            } else if (width == 2) {
                b[at + head + 2 * (k == 7 ? 1 : 32)] = 0xFF;
            } else {
                b[at + head + 4 * (k == 7 ? 1 : 32) + 3] = 0x7F;
            }
            sec = k == 16 ? 2 : 1;
            break;
        }
        case 8: /* first run one sample longer */
            e = section_entry(b, 3);
            put32(b + get64(e + 8) + 4, get32(b + get64(e + 8) + 4) + 1);
            sec = 3;
            break;
        case 9: /* a stored air sample */
            e = section_entry(b, 5);
            b[get64(e + 8) + 3] = 0;
            sec = 5;
            break;
        case 10: /* ray_t0 NaN */
            e = section_entry(b, 4);
            put32(b + get64(e + 8) + 8, 0x7fc00000u);
            sec = 4;
            break;
        case 11: /* the shade section made one byte shorter (and the file) */
            e = section_entry(b, 6);
            put64(e + 16, get64(e + 16) - 1);
            put64(b + 32, get64(b + 32) - 1);
            sec = 6;
            break;
        /* issue 9: camera.forward / right must be unit vectors (doc) */
        case 12: put64(b + 200, 0); put64(b + 208, 0); put64(b + 216, 0); break; /* forward zero */
        case 13: /* right twice as long */
        case 14: /* forward 0.1% long */
            for (bits = 0; bits < 3; bits++) {
                uint8_t *f = b + (k == 13 ? 224 : 200) + 8 * bits;
                uint64_t u = get64(f);
                memcpy(&dv, &u, 8);
                dv *= k == 13 ? 2.0 : 1.001;
                memcpy(&u, &dv, 8);
                put64(f, u);
            }
            break;
        case 17: /* a window whose width overflows (a voxel-domain TF scales by it) */
            dv = -1.7e308;
            memcpy(&bits, &dv, 8);
            put64(b + 296, bits);
            put64(b + 304, bits ^ 0x8000000000000000ull);
            break;
        }
        if (sec) {
            e = section_entry(b, sec);
            put32(e + 24, crc32_of(b + get64(e + 8), (size_t)get64(e + 16), 0));
        }
        fix_header_crc(b);
        c = NULL;
        CHECK_RC(vrc_cache_load_memory(&c, b, k == 11 ? size - 1 : size, NULL), want);
        if (k >= 15) {
            const char *why = k == 15 ? "do not start at its base" : k == 16 ? "fitting neither" : "window";
            CHECK(strstr(vrc_error_message(), why) != NULL);
        }
        CHECK(c == NULL);
    }
    free(b);
}

/* Rebuild the file with one more section (id, flags, 24 bytes of data),
 * placing every section per the document. Returns the new bytes. */
static uint8_t *with_extra_section(const uint8_t *bytes, size_t size, uint32_t id, uint32_t flags, size_t *out_size)
{
    uint32_t fields = get32(bytes + 24), n = get32(bytes + 28), hb = get32(bytes + 16), i;
    uint32_t nhb = hb + 32;
    size_t cap = size + 256, pos;
    uint8_t *b = (uint8_t *)calloc(cap, 1);
    static const uint8_t extra[24] = "some future section....";
    (void)size;
    memcpy(b, bytes, 32 + fields + 32 * n);
    put32(b + 16, nhb);
    put32(b + 28, n + 1);
    pos = nhb;
    for (i = 0; i <= n; i++) {
        uint8_t *e = b + 32 + fields + 32 * i;
        const uint8_t *src;
        uint64_t sz;
        pos = (pos + 63) & ~(size_t)63;
        if (i < n) {
            const uint8_t *old = bytes + 32 + fields + 32 * i;
            src = bytes + get64(old + 8);
            sz = get64(old + 16);
        } else {
            put32(e, id);
            put32(e + 4, flags);
            put32(e + 24, crc32_of(extra, sizeof extra, 0));
            src = extra;
            sz = sizeof extra;
        }
        memcpy(b + pos, src, (size_t)sz);
        put64(e + 8, pos);
        put64(e + 16, sz);
        pos += (size_t)sz;
    }
    put64(b + 32, pos);
    fix_header_crc(b);
    *out_size = pos;
    return b;
}

static void test_versions(const fixture *f, const vrc_cache *orig, const uint8_t *bytes, size_t size)
{
    uint8_t *b = (uint8_t *)malloc(size), *x;
    vrc_cache *c = NULL;
    size_t xs = 0;
    /* a newer format that older readers must not read */
    memcpy(b, bytes, size);
    put32(b + 8, VRC_CACHE_FILE_VERSION + 1);
    put32(b + 12, VRC_CACHE_FILE_VERSION + 1);
    fix_header_crc(b);
    CHECK_RC(vrc_cache_load_memory(&c, b, size, NULL), VRC_EVERSION);
    CHECK(strstr(vrc_error_message(), "newer") != NULL || strstr(vrc_error_message(), "version") != NULL);
    /* a newer format that still reads as this one */
    memcpy(b, bytes, size);
    put32(b + 8, VRC_CACHE_FILE_VERSION + 1);
    fix_header_crc(b);
    CHECK_OK(vrc_cache_load_memory(&c, b, size, NULL));
    if (c) CHECK(same_composites(f, orig, c));
    vrc_cache_free(c);
    c = NULL;
    /* reader version above the format version: nonsense */
    memcpy(b, bytes, size);
    put32(b + 12, 0);
    fix_header_crc(b);
    CHECK_RC(vrc_cache_load_memory(&c, b, size, NULL), VRC_EFORMAT);
    /* an unknown optional section is skipped; an unknown required one is refused */
    x = with_extra_section(bytes, size, 99, 0, &xs);
    CHECK_OK(vrc_cache_load_memory(&c, x, xs, NULL));
    if (c) CHECK(same_composites(f, orig, c));
    vrc_cache_free(c);
    c = NULL;
    x[xs - 1] ^= 1; /* its checksum still counts */
    CHECK_RC(vrc_cache_load_memory(&c, x, xs, NULL), VRC_EFORMAT);
    free(x);
    x = with_extra_section(bytes, size, 99, 1, &xs);
    CHECK_RC(vrc_cache_load_memory(&c, x, xs, NULL), VRC_EVERSION);
    CHECK(c == NULL);
    free(x);
    free(b);
}

static void test_limits(const uint8_t *bytes, size_t size)
{
    vrc_cache_load_options lo = VRC_CACHE_LOAD_OPTIONS_INIT;
    vrc_cache *c = NULL;
    lo.max_bytes = 1000;
    CHECK_RC(vrc_cache_load_memory(&c, bytes, size, &lo), VRC_ELIMIT);
    CHECK(c == NULL);
    lo.max_bytes = (uint64_t)size * 4;
    CHECK_OK(vrc_cache_load_memory(&c, bytes, size, &lo));
    vrc_cache_free(c);
}

static void test_failed_saves(const vrc_cache *cache)
{
    static const char precious[] = "precious: must survive a failed save";
    char path[512], sub[512];
    uint8_t *b;
    size_t n = 0;

    /* a folder that does not exist */
    CHECK_RC(vrc_cache_save(cache, "/nonexistent/dir/c.vrcc", NULL), VRC_EIO);
    CHECK(strstr(vrc_error_message(), "/nonexistent/dir/c.vrcc") != NULL);

    /* the target is a folder: writing works, the rename fails; the
     * temporary file must go */
    path_in_tmp(sub, sizeof sub, "a_folder");
    CHECK(mkdir(sub, 0755) == 0);
    CHECK_RC(vrc_cache_save(cache, sub, NULL), VRC_EIO);
    CHECK(count_temp_files(tmp_dir) == 0);
    rmdir(sub);

    /* writing fails part way (file size limit, which binds root too): the
     * existing file keeps its contents and no temporary file is left */
    path_in_tmp(path, sizeof path, "precious.vrcc");
    REQUIRE_OK(write_file(path, precious, sizeof precious) ? VRC_OK : VRC_EIO);
    {
        struct rlimit old, lim;
        void (*old_handler)(int) = signal(SIGXFSZ, SIG_IGN);
        CHECK(getrlimit(RLIMIT_FSIZE, &old) == 0);
        lim = old;
        lim.rlim_cur = 4096;
        CHECK(setrlimit(RLIMIT_FSIZE, &lim) == 0);
        CHECK_RC(vrc_cache_save(cache, path, NULL), VRC_EIO);
        CHECK(setrlimit(RLIMIT_FSIZE, &old) == 0);
        signal(SIGXFSZ, old_handler);
    }
    b = read_file(path, &n);
    CHECK(b && n == sizeof precious && memcmp(b, precious, n) == 0);
    free(b);
    CHECK(count_temp_files(tmp_dir) == 0);
    /* and a good save then replaces it */
    CHECK_OK(vrc_cache_save(cache, path, NULL));
    b = read_file(path, &n);
    CHECK(b && n > sizeof precious && memcmp(b, "\x89VRC", 4) == 0);
    free(b);
    CHECK(count_temp_files(tmp_dir) == 0);
    unlink(path);

    /* unsupported save options */
    {
        vrc_cache_save_options so = VRC_CACHE_SAVE_OPTIONS_INIT;
        so.flags = 4;
        CHECK_RC(vrc_cache_save(cache, path, &so), VRC_EINVAL);
        so.flags = 0;
        so.version = 2;
        CHECK_RC(vrc_cache_save(cache, path, &so), VRC_EVERSION);
        CHECK(access(path, F_OK) != 0);
    }
}

int main(int argc, char **argv)
{
    fixture f;
    vrc_cache *cache;
    char path[512];
    uint8_t *bytes;
    size_t size = 0;
    const char *base = getenv("TMPDIR");

    snprintf(tmp_dir, sizeof tmp_dir, "%s/vrc-cache-file-XXXXXX", base && *base ? base : "/tmp");
    if (!mkdtemp(tmp_dir)) {
        fprintf(stderr, "cannot create a temporary folder: %s\n", strerror(errno));
        return 1;
    }
    if (argc < 4) {
        fprintf(stderr, "usage: test_cache_file tests/data/cache-v1.vrcc tests/data/cache-v2-12bit.vrcc "
                "tests/data/cache-v3-16bit.vrcc\n");
        return 1;
    }
    format1_path = argv[1];
    format2_path = argv[2];
    format3_path = argv[3];
    fixture_init(&f);
    test_options();
    test_round_trip(&f);
    test_empty_cache(&f);

    cache = build(&f, VRC_STORAGE_PRESHADE, VRC_PROJECTION_PERSPECTIVE, 1.0, 0.0, NULL);
    path_in_tmp(path, sizeof path, "ref.vrcc");
    REQUIRE_OK(vrc_cache_save(cache, path, NULL));
    bytes = read_file(path, &size);
    if (!bytes) {
        fprintf(stderr, "cannot read back %s\n", path);
        return 1;
    }
    test_truncated(bytes, size);
    test_bit_flips(&f, bytes, size);
    test_inconsistent(bytes, size);
    test_versions(&f, cache, bytes, size);
    test_limits(bytes, size);
    test_failed_saves(cache);
    free(bytes);
    /* the same corruption tests on PACKED reflection-cube files of 8 and
     * 12 bits and a PLAIN 16-bit one */
    {
        uint32_t keep_bits;
        for (keep_bits = 8; keep_bits <= 12; keep_bits += 4) {
            uint8_t *plain_wide = NULL;
            size_t plain_wide_size = 0;
            bytes = test_round_trip_kinds(&f, keep_bits, &size, &plain_wide, &plain_wide_size);
            if (bytes) {
                test_truncated(bytes, size);
                test_bit_flips(&f, bytes, size);
                free(bytes);
            }
            if (plain_wide && keep_bits == 12) {
                test_truncated(plain_wide, plain_wide_size);
                test_bit_flips(&f, plain_wide, plain_wide_size);
                test_wide_densities(plain_wide, plain_wide_size);
            }
            free(plain_wide);
        }
    }
    test_format1_file(&f);
    test_format2_file(&f);
    test_format2_short_segments();
    test_format3_file(&f);
    test_stats_versions(cache);
    unlink(path);
    vrc_cache_free(cache);
    fixture_free(&f);
    CHECK(count_temp_files(tmp_dir) == 0);
    rmdir(tmp_dir);
    return check_report("test_cache_file");
}
