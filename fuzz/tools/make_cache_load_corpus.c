/* fuzz/tools/make_cache_load_corpus.c - writes the seed corpus of
 * fuzz_cache_load: small valid cache files (both storage kinds, both
 * projections, an empty view) and truncated or damaged copies of one.
 *
 * usage: make_cache_load_corpus OUT_DIR   (fuzz/corpus/cache_load) */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "vrc.h"

static void die(const char *what)
{
    fprintf(stderr, "make_cache_load_corpus: %s: %s\n", what, vrc_error_message());
    exit(1);
}

static unsigned char *slurp(const char *path, size_t *n)
{
    FILE *f = fopen(path, "rb");
    unsigned char *b;
    long len;
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    len = ftell(f);
    fseek(f, 0, SEEK_SET);
    b = (unsigned char *)malloc((size_t)len + 1);
    if (!b || fread(b, 1, (size_t)len, f) != (size_t)len) exit(1);
    fclose(f);
    *n = (size_t)len;
    return b;
}

static void spit(const char *dir, const char *name, const unsigned char *b, size_t n)
{
    char path[1024];
    FILE *f;
    snprintf(path, sizeof path, "%s/%s", dir, name);
    f = fopen(path, "wb");
    if (!f || fwrite(b, 1, n, f) != n || fclose(f) != 0) {
        fprintf(stderr, "cannot write %s\n", path);
        exit(1);
    }
}

/* Build the cache of `cam` (freed here) with `bo` (NULL: the defaults)
 * and save it as dir/name. */
static void save_view(const vrc_volume *vol, vrc_camera *cam, const vrc_build_options *bo, const char *dir,
                      const char *name)
{
    char path[1024];
    vrc_cache *cache = NULL;
    if (vrc_cache_build(&cache, vol, cam, bo) != VRC_OK) die("build");
    snprintf(path, sizeof path, "%s/%s", dir, name);
    if (vrc_cache_save(cache, path, NULL) != VRC_OK) die("save");
    vrc_cache_free(cache);
    vrc_camera_free(cam);
}

/* An orbit view of w x h pixels (and `projection`). */
static vrc_camera *orbit(const vrc_volume *vol, double azimuth, double elevation, int32_t w, int32_t h,
                         uint32_t projection)
{
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    vrc_camera *cam = NULL;
    co.width = w;
    co.height = h;
    co.projection = projection;
    if (vrc_camera_orbit(&cam, vol, azimuth, elevation, 1.0, &co) != VRC_OK) die("camera");
    return cam;
}

int main(int argc, char **argv)
{
    vrc_volume *vol = NULL;
    char path[1024];
    int s, p;
    unsigned char *b;
    size_t n = 0;
    if (argc != 2) {
        fprintf(stderr, "usage: %s OUT_DIR\n", argv[0]);
        return 2;
    }
    if (vrc_volume_create_phantom(&vol, VRC_PHANTOM_SHEPP_LOGAN, 8, VRC_VOXEL_U8) != VRC_OK) die("phantom");
    for (s = 0; s < 2; s++)
        for (p = 0; p < 2; p++) {
            vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
            bo.storage = s ? VRC_STORAGE_NONE : VRC_STORAGE_PRESHADE;
            bo.step = p ? 1.5 : 1.0;
            bo.air_threshold = p ? 0.1 : 0.0;
            snprintf(path, sizeof path, "valid_%s_%s.vrcc", s ? "none" : "preshade", p ? "ortho" : "persp");
            save_view(vol, orbit(vol, 20.0 + 40.0 * p, 10.0, 6 + p, 5, (uint32_t)p), &bo, argv[1], path);
        }
    for (s = 0; s < 2; s++) {
        /* 12 and 16 density bits (format 2: u16 densities and segment ranges) */
        vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
        bo.density_bits = s ? 16 : 12;
        bo.encoding = s ? VRC_ENCODING_PACKED : VRC_ENCODING_PLAIN;
        bo.storage = s ? VRC_STORAGE_REFLECTION_CUBE : VRC_STORAGE_PRESHADE;
        bo.cube_resolution = 4;
        snprintf(path, sizeof path, "valid_bits%d_%s.vrcc", s ? 16 : 12, s ? "packed_cube" : "plain");
        save_view(vol, orbit(vol, 30.0, 10.0, 6, 5, 0), &bo, argv[1], path);
    }
    {
        /* PACKED at 12 density bits: 16-bit density fields with a base,
         * which the composite's AVX2 build unpacks its own way */
        vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
        bo.density_bits = 12;
        bo.encoding = VRC_ENCODING_PACKED;
        save_view(vol, orbit(vol, 40.0, 15.0, 6, 5, 0), &bo, argv[1], "valid_bits12_packed.vrcc");
    }
    {
        /* gradient magnitudes and a jitter seed: the optional sections */
        vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
        bo.flags = VRC_BUILD_GRADIENT_MAGNITUDE | VRC_BUILD_JITTER;
        bo.jitter_seed = 77;
        bo.encoding = VRC_ENCODING_PACKED;
        save_view(vol, orbit(vol, 50.0, 20.0, 6, 5, 0), &bo, argv[1], "valid_gradient_jitter_packed.vrcc");
    }
    {
        /* a view that misses the volume: empty sections */
        vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
        const double eye[3] = { 50, 0, 0 }, target[3] = { 60, 0, 0 }, up[3] = { 0, 0, 1 };
        vrc_camera *cam = NULL;
        co.width = 3;
        co.height = 2;
        if (vrc_camera_look_at(&cam, eye, target, up, &co) != VRC_OK) die("camera");
        save_view(vol, cam, NULL, argv[1], "valid_empty.vrcc");
    }
    snprintf(path, sizeof path, "%s/valid_preshade_persp.vrcc", argv[1]);
    b = slurp(path, &n);
    if (!b) die("read back");
    {
        static const size_t cuts[] = { 0, 7, 31, 100, 300, 520 };
        size_t i;
        for (i = 0; i < sizeof cuts / sizeof cuts[0]; i++) {
            char name[64];
            size_t m = cuts[i] < n ? cuts[i] : n / 2;
            snprintf(name, sizeof name, "truncated_%zu.vrcc", m);
            spit(argv[1], name, b, m);
        }
        spit(argv[1], "truncated_last_byte.vrcc", b, n - 1);
        b[n - 5] ^= 0x10; /* a damaged shading byte: fails only the checksum */
        spit(argv[1], "bad_crc.vrcc", b, n);
    }
    free(b);
    vrc_volume_free(vol);
    return 0;
}
