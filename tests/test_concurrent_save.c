/* tests/test_concurrent_save.c - vrc_cache_save of lazily shaded caches
 * from several threads at once (run under TSan by ./run.sh test): two
 * threads each save their own lazy cache, and two save one lazy cache
 * while a third composites it. Every saved file loads and composites to
 * the eager cache's image, bit for bit. */
#define _POSIX_C_SOURCE 200809L
#include "check.h"

#include <pthread.h>
#include <unistd.h>

#define W 64
#define H 48

typedef struct save_arg {
    const vrc_cache *cache;
    char path[256];
    vrc_result rc;
} save_arg;

static void *save_worker(void *p)
{
    save_arg *a = (save_arg *)p;
    a->rc = vrc_cache_save(a->cache, a->path, NULL);
    return NULL;
}

typedef struct composite_arg {
    const vrc_cache *cache;
    const vrc_tf *tf;
    vrc_image *image;
    vrc_result rc;
} composite_arg;

static void *composite_worker(void *p)
{
    composite_arg *a = (composite_arg *)p;
    a->rc = vrc_composite(a->image, a->cache, a->tf, NULL);
    return NULL;
}

static int same(const vrc_image *a, const vrc_image *b)
{
    return memcmp(vrc_image_data_const(a), vrc_image_data_const(b), (size_t)W * H * 4 * sizeof(float)) == 0;
}

/* The file at `path` loads and composites to `want`; then it is removed. */
static void check_file(const char *path, const vrc_tf *tf, const vrc_image *want)
{
    vrc_cache *c = NULL;
    vrc_image *img = NULL;
    CHECK_OK(vrc_cache_load(&c, path, NULL));
    REQUIRE_OK(vrc_image_create(&img, W, H));
    if (c) {
        CHECK_OK(vrc_composite(img, c, tf, NULL));
        CHECK(same(img, want));
    }
    vrc_image_free(img);
    vrc_cache_free(c);
    CHECK(unlink(path) == 0);
}

static void run_storage(const vrc_volume *vol, const vrc_camera *cam, const vrc_tf *tf, uint32_t storage,
                        uint32_t encoding, const char *dir)
{
    vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
    vrc_cache *eager = NULL, *lazy[2] = { NULL, NULL };
    vrc_image *want = NULL;
    save_arg sa[2];
    composite_arg ca;
    pthread_t th[3];
    int k, round;

    bo.storage = storage;
    bo.encoding = encoding;
    bo.threads = 1;
    REQUIRE_OK(vrc_cache_build(&eager, vol, cam, &bo));
    REQUIRE_OK(vrc_image_create(&want, W, H));
    CHECK_OK(vrc_composite(want, eager, tf, NULL));
    bo.flags = VRC_BUILD_LAZY_SHADING;

    /* two lazy caches, each saved by its own thread, at once */
    for (k = 0; k < 2; k++) {
        REQUIRE_OK(vrc_cache_build(&lazy[k], vol, cam, &bo));
        sa[k].cache = lazy[k];
        snprintf(sa[k].path, sizeof sa[k].path, "%s/own%d.vrcc", dir, k);
    }
    for (k = 0; k < 2; k++) CHECK(pthread_create(&th[k], NULL, save_worker, &sa[k]) == 0);
    for (k = 0; k < 2; k++) pthread_join(th[k], NULL);
    for (k = 0; k < 2; k++) {
        CHECK_OK(sa[k].rc);
        check_file(sa[k].path, tf, want);
        vrc_cache_free(lazy[k]);
    }

    /* one lazy cache, saved by two threads while a third composites it;
     * a few rounds, as a save that returns while another thread still
     * writes a segment's records shows only sometimes */
    for (round = 0; round < 8; round++) {
        REQUIRE_OK(vrc_cache_build(&lazy[0], vol, cam, &bo));
        ca.cache = lazy[0];
        ca.tf = tf;
        REQUIRE_OK(vrc_image_create(&ca.image, W, H));
        for (k = 0; k < 2; k++) {
            sa[k].cache = lazy[0];
            snprintf(sa[k].path, sizeof sa[k].path, "%s/shared%d.vrcc", dir, k);
            CHECK(pthread_create(&th[k], NULL, save_worker, &sa[k]) == 0);
        }
        CHECK(pthread_create(&th[2], NULL, composite_worker, &ca) == 0);
        for (k = 0; k < 3; k++) pthread_join(th[k], NULL);
        CHECK_OK(ca.rc);
        CHECK(same(ca.image, want));
        for (k = 0; k < 2; k++) {
            CHECK_OK(sa[k].rc);
            check_file(sa[k].path, tf, want);
        }
        vrc_image_free(ca.image);
        vrc_cache_free(lazy[0]);
    }
    vrc_image_free(want);
    vrc_cache_free(eager);
}

int main(void)
{
    char dir[] = "/tmp/vrc-concurrent-save-XXXXXX";
    vrc_volume *vol = NULL;
    vrc_camera *cam = NULL;
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    vrc_tf *tf = NULL;
    static const float col[] = { 0.0f, 1.0f, 0.6f, 0.3f, 1.0f, 0.9f, 0.9f, 1.0f };
    static const float op[] = { 0.0f, 0.0f, 0.2f, 0.0f, 0.5f, 0.6f, 1.0f, 0.9f };
    int e;

    REQUIRE_OK(vrc_volume_create_phantom(&vol, VRC_PHANTOM_SHEPP_LOGAN, 32, VRC_VOXEL_U8));
    co.width = W;
    co.height = H;
    REQUIRE_OK(vrc_camera_orbit(&cam, vol, 40, 25, 1.0, &co));
    REQUIRE_OK(vrc_tf_from_points(&tf, col, 2, op, 4, 256));
    if (!mkdtemp(dir)) {
        perror("mkdtemp");
        return 1;
    }
    for (e = 0; e < 2; e++) {
        uint32_t enc = e ? VRC_ENCODING_PACKED : VRC_ENCODING_PLAIN;
        run_storage(vol, cam, tf, VRC_STORAGE_PRESHADE, enc, dir);
        run_storage(vol, cam, tf, VRC_STORAGE_REFLECTION_CUBE, enc, dir);
    }
    CHECK(rmdir(dir) == 0);
    vrc_tf_free(tf);
    vrc_camera_free(cam);
    vrc_volume_free(vol);
    return check_report("test_concurrent_save");
}
