/* tests/test_sampling_kept.c - what a volume keeps to build views faster
 * (its central differences and air blocks) changes no sample: caches and
 * images from a volume that keeps them equal, bit for bit, those from the
 * same voxels sampled plainly (VRC_GRADIENT_CACHE_MB=0 and
 * VRC_AIR_BLOCKS=0, read when a volume is created), for u8, u16 and f32
 * voxels, default, flipped and oblique geometry, several densities, air
 * thresholds and thread counts; and two threads building from one fresh
 * volume at once (the kept data's first use) get what one thread gets. */
#define _POSIX_C_SOURCE 200809L
#include "check.h"

#include <math.h>
#include <pthread.h>
#include <stdint.h>

#define NX 37
#define NY 29
#define NZ 23
#define W 40
#define H 34

/* Smooth blobs over a ramp, with a little hash noise: air, soft and hard
 * material, edges on every axis, non-trivial gradients everywhere. */
static double field(int x, int y, int z)
{
    double fx = (x - NX * 0.45) / NX, fy = (y - NY * 0.55) / NY, fz = (z - NZ * 0.5) / NZ;
    double r2 = fx * fx + fy * fy + fz * fz, v = 0.0;
    unsigned h = (unsigned)(x * 73856093u) ^ (unsigned)(y * 19349663u) ^ (unsigned)(z * 83492791u);
    if (r2 < 0.16) v = 0.35 + 0.5 * exp(-40.0 * ((fx - 0.1) * (fx - 0.1) + fy * fy + (fz + 0.1) * (fz + 0.1)));
    if (r2 < 0.2 && r2 >= 0.16) v = 0.9;
    if (v == 0.0) /* "air" of level 30 (u8) with sparse voxels one level up: blocks just above the air bound */
        return (30.2 + (h % 13u == 0u ? 1.0 : 0.0)) / 255.0;
    v += 0.04 * (double)(h % 97u) / 97.0;
    return v > 1.0 ? 1.0 : v;
}

static void *make_voxels(uint32_t type, size_t *bytes)
{
    size_t n = (size_t)NX * NY * NZ, i = 0;
    size_t vs = type == VRC_VOXEL_U8 ? 1 : type == VRC_VOXEL_U16 ? 2 : 4;
    unsigned char *buf = (unsigned char *)malloc(n * vs);
    int x, y, z;
    if (!buf) exit(1);
    for (z = 0; z < NZ; z++)
        for (y = 0; y < NY; y++)
            for (x = 0; x < NX; x++, i++) {
                double f = field(x, y, z);
                if (type == VRC_VOXEL_U8) buf[i] = (unsigned char)(f * 255.0);
                else if (type == VRC_VOXEL_U16) ((uint16_t *)buf)[i] = (uint16_t)(f * 3000.0);
                else ((float *)buf)[i] = (float)(f * 2.5 - 1.0);
            }
    *bytes = n * vs;
    return buf;
}

enum { GEOM_DEFAULT, GEOM_FLIPPED, GEOM_OBLIQUE };

static vrc_volume_desc describe(uint32_t type)
{
    vrc_volume_desc d = VRC_VOLUME_DESC_INIT;
    d.voxel_type = type;
    d.dims[0] = NX;
    d.dims[1] = NY;
    d.dims[2] = NZ;
    d.spacing[0] = 1.0;
    d.spacing[1] = 1.2;
    d.spacing[2] = 1.9;
    if (type == VRC_VOXEL_U16) {
        d.window[0] = 100;
        d.window[1] = 2900;
    }
    return d;
}

/* A volume of these voxels; plain: created with nothing kept. */
static vrc_volume *make_volume(uint32_t type, const void *vox, size_t bytes, int geometry, int plain)
{
    vrc_volume_desc d = describe(type);
    vrc_volume *v = NULL;
    if (plain) {
        setenv("VRC_GRADIENT_CACHE_MB", "0", 1);
        setenv("VRC_AIR_BLOCKS", "0", 1);
    }
    REQUIRE_OK(vrc_volume_create(&v, vox, bytes, &d));
    unsetenv("VRC_GRADIENT_CACHE_MB");
    unsetenv("VRC_AIR_BLOCKS");
    if (geometry != GEOM_DEFAULT) {
        vrc_volume_geometry g = VRC_VOLUME_GEOMETRY_INIT;
        double c = cos(0.5), s = sin(0.5);
        memset(g.directions, 0, sizeof g.directions);
        if (geometry == GEOM_FLIPPED) {
            g.directions[0] = -1.0;
            g.directions[4] = 1.2;
            g.directions[8] = -1.9;
        } else { /* turned about z and sheared: M^-T carries the gradient */
            g.directions[0] = c;
            g.directions[1] = s;
            g.directions[3] = -1.2 * s;
            g.directions[4] = 1.2 * c;
            g.directions[6] = 0.3;
            g.directions[8] = 1.9;
        }
        g.space = VRC_SPACE_LPS;
        REQUIRE_OK(vrc_volume_set_geometry(v, &g));
    }
    return v;
}

static vrc_camera *make_camera(const vrc_volume *v, double azimuth, double elevation)
{
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    vrc_camera *cam = NULL;
    co.width = W;
    co.height = H;
    REQUIRE_OK(vrc_camera_orbit(&cam, v, azimuth, elevation, 1.3, &co));
    return cam;
}

static vrc_tf *make_tf(void)
{
    static const float color[] = { 0.0f, 0.2f, 0.4f, 0.9f, 0.5f, 0.9f, 0.6f, 0.3f, 1.0f, 1.0f, 1.0f, 1.0f };
    static const float alpha[] = { 0.0f, 0.0f, 0.3f, 0.05f, 0.6f, 0.3f, 1.0f, 0.8f };
    vrc_tf *tf = NULL;
    REQUIRE_OK(vrc_tf_from_points(&tf, color, 3, alpha, 4, 256));
    return tf;
}

/* 1 when every ray of both caches has the same samples: indices,
 * densities and records. */
static int same_samples(const vrc_cache *a, const vrc_cache *b)
{
    enum { CAP = 4096 };
    static uint32_t ia[CAP], ib[CAP];
    static uint16_t da[CAP], db[CAP];
    static uint8_t ra[2 * CAP], rb[2 * CAP];
    size_t na, nb;
    uint32_t rec = vrc_cache_record_bytes(a);
    int32_t x, y;
    if (rec != vrc_cache_record_bytes(b) || rec > 2) return 0;
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            if (vrc_cache_read_ray16(a, x, y, ia, da, ra, CAP, &na) != VRC_OK) return 0;
            if (vrc_cache_read_ray16(b, x, y, ib, db, rb, CAP, &nb) != VRC_OK) return 0;
            if (na != nb || memcmp(ia, ib, na * sizeof *ia) != 0 || memcmp(da, db, na * sizeof *da) != 0 ||
                memcmp(ra, rb, na * rec) != 0)
                return 0;
        }
    return 1;
}

static int same_image(const vrc_image *a, const vrc_image *b)
{
    return memcmp(vrc_image_data_const(a), vrc_image_data_const(b), (size_t)W * H * 4 * sizeof(float)) == 0;
}

static uint64_t stored_samples(const vrc_cache *c)
{
    vrc_cache_stats st = VRC_CACHE_STATS_INIT;
    if (vrc_cache_get_stats(&st, c) != VRC_OK) return 0;
    return st.samples;
}

static void compare_volume(uint32_t type, int geometry)
{
    static const uint32_t storages[] = { VRC_STORAGE_PRESHADE, VRC_STORAGE_REFLECTION_CUBE };
    static const double airs[] = { 0.0, 30.0 / 255.0, 0.2 };
    static const int threads[] = { 1, 2, 3 };
    size_t bytes, voxels = (size_t)NX * NY * NZ;
    void *vox = make_voxels(type, &bytes);
    vrc_volume *kept = make_volume(type, vox, bytes, geometry, 0);
    vrc_volume *plain = make_volume(type, vox, bytes, geometry, 1);
    vrc_tf *tf = make_tf();
    vrc_image *ia = NULL, *ib = NULL, *id = NULL;
    int s, a, t, view, bits;
    REQUIRE_OK(vrc_image_create(&ia, W, H));
    REQUIRE_OK(vrc_image_create(&ib, W, H));
    REQUIRE_OK(vrc_image_create(&id, W, H));
    CHECK(vrc_volume_kept_bytes(kept) == 0); /* nothing before a build */
    for (view = 0; view < 2; view++) {
        vrc_camera *cam = make_camera(kept, view ? 140.0 : 25.0, view ? -30.0 : 15.0);
        for (bits = 8; bits <= 16; bits += 8) {
            if (type == VRC_VOXEL_U8 && bits != 8) continue;
            for (s = 0; s < 2; s++)
                for (a = 0; a < 3; a++)
                    for (t = 0; t < 3; t++) {
                        vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
                        vrc_composite_options co = VRC_COMPOSITE_OPTIONS_INIT;
                        vrc_cache *ca = NULL, *cb = NULL, *cl = NULL;
                        int same;
                        bo.storage = storages[s];
                        bo.air_threshold = airs[a];
                        bo.density_bits = (uint32_t)bits;
                        bo.threads = co.threads = threads[t];
                        REQUIRE_OK(vrc_cache_build(&ca, kept, cam, &bo));
                        REQUIRE_OK(vrc_cache_build(&cb, plain, cam, &bo));
                        bo.flags = VRC_BUILD_LAZY_SHADING;
                        REQUIRE_OK(vrc_cache_build(&cl, kept, cam, &bo));
                        bo.flags = 0;
                        CHECK(stored_samples(ca) > 0);
                        same = same_samples(ca, cb);
                        CHECK(same);
                        CHECK(same_samples(ca, cl));
                        CHECK_OK(vrc_composite(ia, ca, tf, &co));
                        CHECK_OK(vrc_composite(ib, cb, tf, &co));
                        CHECK(same_image(ia, ib));
                        /* the direct raycaster, kept or plain, gives the same image */
                        CHECK_OK(vrc_render_direct(id, kept, cam, tf, &bo, &co));
                        CHECK(same_image(ia, id));
                        CHECK_OK(vrc_render_direct(id, plain, cam, tf, &bo, &co));
                        CHECK(same_image(ia, id));
                        if (!same)
                            fprintf(stderr, "  type %u geometry %d view %d bits %d storage %u air %g threads %d\n",
                                    (unsigned)type, geometry, view, bits, (unsigned)storages[s], airs[a], threads[t]);
                        vrc_cache_free(ca);
                        vrc_cache_free(cb);
                        vrc_cache_free(cl);
                    }
        }
        vrc_camera_free(cam);
    }
    /* the kept volume holds its differences (12 bytes a voxel) and blocks;
     * the plain one holds nothing */
    CHECK(vrc_volume_kept_bytes(kept) > 12 * (uint64_t)voxels);
    CHECK(vrc_volume_kept_bytes(plain) == 0);
    CHECK(vrc_volume_kept_bytes(NULL) == 0);
    vrc_image_free(ia);
    vrc_image_free(ib);
    vrc_image_free(id);
    vrc_tf_free(tf);
    vrc_volume_free(kept);
    vrc_volume_free(plain);
    free(vox);
}

/* Over its bound the differences are not kept, and the samples do not change. */
static void check_bound(void)
{
    size_t bytes;
    void *vox = make_voxels(VRC_VOXEL_U8, &bytes);
    vrc_volume *small = NULL, *full = make_volume(VRC_VOXEL_U8, vox, bytes, GEOM_DEFAULT, 0);
    vrc_volume_desc d = describe(VRC_VOXEL_U8);
    vrc_camera *cam = make_camera(full, 60.0, 20.0);
    vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
    vrc_cache *ca = NULL, *cb = NULL;
    uint64_t blocks_only;
    setenv("VRC_GRADIENT_CACHE_MB", "0", 1); /* below the 12 * 24679 bytes these voxels need */
    REQUIRE_OK(vrc_volume_create(&small, vox, bytes, &d));
    unsetenv("VRC_GRADIENT_CACHE_MB");
    bo.air_threshold = 0.1;
    REQUIRE_OK(vrc_cache_build(&ca, full, cam, &bo));
    REQUIRE_OK(vrc_cache_build(&cb, small, cam, &bo));
    CHECK(same_samples(ca, cb));
    blocks_only = vrc_volume_kept_bytes(small);
    CHECK(blocks_only > 0 && blocks_only < 12 * (uint64_t)NX * NY * NZ);
    /* an unshaded build never needs the differences: it keeps the blocks
     * and the air cells' codes (a byte a voxel, within the same bound) */
    vrc_cache_free(ca);
    vrc_volume_free(full);
    full = make_volume(VRC_VOXEL_U8, vox, bytes, GEOM_DEFAULT, 0);
    bo.storage = VRC_STORAGE_NONE;
    REQUIRE_OK(vrc_cache_build(&ca, full, cam, &bo));
    CHECK(vrc_volume_kept_bytes(full) == blocks_only + (uint64_t)NX * NY * NZ);
    vrc_cache_free(ca);
    vrc_cache_free(cb);
    vrc_camera_free(cam);
    vrc_volume_free(small);
    vrc_volume_free(full);
    free(vox);
}

/* ---- two builds from one fresh volume at once ------------------------------ */

typedef struct racer {
    const vrc_volume *volume;
    const vrc_camera *camera;
    const vrc_tf *tf;     /* non-NULL: a direct render instead of a build */
    vrc_cache *cache;
    vrc_image *image;
    vrc_result rc;
} racer;

static void *race(void *p)
{
    racer *r = (racer *)p;
    vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
    vrc_composite_options co = VRC_COMPOSITE_OPTIONS_INIT;
    bo.threads = co.threads = 2;
    bo.air_threshold = 0.1;
    if (r->tf) r->rc = vrc_render_direct(r->image, r->volume, r->camera, r->tf, &bo, &co);
    else r->rc = vrc_cache_build(&r->cache, r->volume, r->camera, &bo);
    return NULL;
}

static void check_concurrent_first_use(void)
{
    size_t bytes;
    void *vox = make_voxels(VRC_VOXEL_U16, &bytes);
    vrc_volume *plain = make_volume(VRC_VOXEL_U16, vox, bytes, GEOM_OBLIQUE, 1);
    vrc_tf *tf = make_tf();
    vrc_camera *cam[2];
    racer ref[3], r[3];
    pthread_t th[3];
    int round, i;
    cam[0] = make_camera(plain, 35.0, 10.0);
    cam[1] = make_camera(plain, 200.0, -20.0);
    memset(ref, 0, sizeof ref);
    for (i = 0; i < 3; i++) {
        ref[i].volume = plain;
        ref[i].camera = cam[i == 1];
        ref[i].tf = i == 2 ? tf : NULL;
        REQUIRE_OK(vrc_image_create(&ref[i].image, W, H));
        race(&ref[i]);
        REQUIRE_OK(ref[i].rc);
    }
    for (round = 0; round < 3; round++) {
        /* a fresh volume each round: its first users race to compute what it keeps */
        vrc_volume *fresh = make_volume(VRC_VOXEL_U16, vox, bytes, GEOM_OBLIQUE, 0);
        memset(r, 0, sizeof r);
        for (i = 0; i < 3; i++) {
            r[i].volume = fresh;
            r[i].camera = ref[i].camera;
            r[i].tf = ref[i].tf;
            REQUIRE_OK(vrc_image_create(&r[i].image, W, H));
        }
        for (i = 0; i < 3; i++)
            if (pthread_create(&th[i], NULL, race, &r[i]) != 0) exit(1);
        for (i = 0; i < 3; i++) pthread_join(th[i], NULL);
        for (i = 0; i < 3; i++) {
            CHECK_OK(r[i].rc);
            if (r[i].tf) CHECK(same_image(r[i].image, ref[i].image));
            else CHECK(r[i].cache && same_samples(r[i].cache, ref[i].cache));
            vrc_cache_free(r[i].cache);
            vrc_image_free(r[i].image);
        }
        CHECK(vrc_volume_kept_bytes(fresh) > 12 * (uint64_t)NX * NY * NZ);
        vrc_volume_free(fresh);
    }
    for (i = 0; i < 3; i++) {
        vrc_cache_free(ref[i].cache);
        vrc_image_free(ref[i].image);
    }
    vrc_camera_free(cam[0]);
    vrc_camera_free(cam[1]);
    vrc_tf_free(tf);
    vrc_volume_free(plain);
    free(vox);
}

/* "race": only the concurrent part (the ThreadSanitizer stage runs it). */
int main(int argc, char **argv)
{
    static const uint32_t types[] = { VRC_VOXEL_U8, VRC_VOXEL_U16, VRC_VOXEL_F32 };
    int ty, g;
    if (argc > 1 && strcmp(argv[1], "race") == 0) {
        check_concurrent_first_use();
        return check_report("test_sampling_kept race");
    }
    for (ty = 0; ty < 3; ty++)
        for (g = 0; g < 3; g++) compare_volume(types[ty], g);
    check_bound();
    check_concurrent_first_use();
    return check_report("test_sampling_kept");
}
