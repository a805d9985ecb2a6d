#if defined(__linux__)
#define _GNU_SOURCE
#endif
/* tests/test_thread_pool.c - a host's thread pool (vrc/thread_pool.h):
 * composites on it give the same bits as without, for any thread count,
 * through every kind of composite; two host threads may use one pool at
 * once (the second starts threads of its own); its workers block between
 * calls, taking no CPU, and are joined by vrc_thread_pool_free; a version 2
 * options struct, which has no pool field, still works. */
#include "check.h"

#include <pthread.h>
#include <stddef.h>
#include <sys/resource.h>
#include <time.h>
#if defined(__linux__)
#include <dirent.h>
#endif

static vrc_cache *cache;
static vrc_tf *tfs[4];
static vrc_image *refs[4];

static vrc_image *new_image(void)
{
    vrc_image *img = NULL;
    REQUIRE_OK(vrc_image_create(&img, vrc_cache_width(cache), vrc_cache_height(cache)));
    return img;
}

static vrc_image *composite(vrc_thread_pool *pool, int32_t threads, const vrc_tf *tf)
{
    vrc_composite_options co = VRC_COMPOSITE_OPTIONS_INIT;
    vrc_image *img = new_image();
    co.pool = pool;
    co.threads = threads;
    co.background[3] = 1.0f;
    REQUIRE_OK(vrc_composite(img, cache, tf, &co));
    return img;
}

/* the threads of this process, or -1 where /proc does not say */
static int task_count(void)
{
#if defined(__linux__)
    DIR *d = opendir("/proc/self/task");
    struct dirent *e;
    int n = 0;
    if (!d) return -1;
    while ((e = readdir(d)) != NULL)
        if (e->d_name[0] != '.') n++;
    closedir(d);
    return n;
#else
    return -1;
#endif
}

static double cpu_seconds(void)
{
    struct rusage u;
    getrusage(RUSAGE_SELF, &u);
    return (double)u.ru_utime.tv_sec + 1e-6 * (double)u.ru_utime.tv_usec + (double)u.ru_stime.tv_sec +
           1e-6 * (double)u.ru_stime.tv_usec;
}

typedef struct user {
    vrc_thread_pool *pool;
    int rounds;
    int mismatches;
    int errors;
} user;

/* A host thread compositing frame after frame on a shared pool. */
static void *host_thread(void *p)
{
    user *u = (user *)p;
    vrc_composite_options co = VRC_COMPOSITE_OPTIONS_INIT;
    vrc_image *img = new_image();
    int i;
    co.pool = u->pool;
    co.background[3] = 1.0f;
    for (i = 0; i < u->rounds; i++) {
        if (vrc_composite(img, cache, tfs[i % 4], &co) != VRC_OK) u->errors++;
        else if (!check_images_equal(img, refs[i % 4])) u->mismatches++;
    }
    vrc_image_free(img);
    return NULL;
}

static void check_progressive(vrc_thread_pool *pool)
{
    vrc_composite_options co = VRC_COMPOSITE_OPTIONS_INIT;
    vrc_composite_state *st = NULL;
    vrc_image *img = new_image(), *img2 = new_image();
    int f;
    co.pool = pool;
    co.background[3] = 1.0f;
    /* coarse pass then refinement: the full composite */
    CHECK_OK(vrc_composite_coarse(img, cache, tfs[1], 4, &co));
    CHECK_OK(vrc_composite_refine(img, cache, tfs[1], 4, &co));
    CHECK(check_images_equal(img, refs[1]));
    /* a composite state's updates, TF after TF */
    REQUIRE_OK(vrc_composite_state_create(&st, cache, &co));
    for (f = 0; f < 8; f++) {
        CHECK_OK(vrc_composite_state_update(st, img2, tfs[f % 4], NULL));
        CHECK(check_images_equal(img2, refs[f % 4]));
    }
    vrc_composite_state_free(st);
    vrc_image_free(img);
    vrc_image_free(img2);
}

int main(void)
{
    vrc_volume *vol = NULL;
    vrc_camera *cam = NULL;
    vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
    vrc_thread_pool *pool = NULL, *lone = NULL;
    const char *presets[4] = { "hot", "bone", "grayscale", "skin" };
    const int32_t counts[] = { 1, 2, 3, 5 };
    size_t c;
    int i;

    REQUIRE_OK(vrc_volume_create_phantom(&vol, VRC_PHANTOM_TISSUE, 48, VRC_VOXEL_U8));
    REQUIRE_OK(vrc_camera_orbit(&cam, vol, 30.0, 20.0, 1.0, NULL));
    REQUIRE_OK(vrc_cache_build(&cache, vol, cam, &bo));
    for (i = 0; i < 4; i++) {
        REQUIRE_OK(vrc_tf_preset(&tfs[i], presets[i]));
        refs[i] = composite(NULL, 1, tfs[i]);
    }

    /* arguments */
    CHECK_RC(vrc_thread_pool_create(NULL, 2), VRC_EINVAL);
    CHECK_RC(vrc_thread_pool_create(&pool, -1), VRC_EINVAL);
    CHECK(pool == NULL);
    CHECK_RC(vrc_thread_pool_create(&pool, 257), VRC_ELIMIT);
    CHECK(vrc_thread_pool_threads(NULL) == 0);
    vrc_thread_pool_free(NULL);
    REQUIRE_OK(vrc_thread_pool_create(&pool, 0));
    CHECK(vrc_thread_pool_threads(pool) == vrc_default_threads());
    vrc_thread_pool_free(pool);

    /* pools of 1 to 5 threads, each asked for 0 (the pool's), 1, 2 and
     * more than it has; frame after frame, so the workers sleep and wake */
    for (c = 0; c < sizeof counts / sizeof counts[0]; c++) {
        const int32_t asks[4] = { 0, 1, 2, 9 };
        const int before = task_count(); /* here: a sanitizer may have started a thread of its own */
        int a;
        REQUIRE_OK(vrc_thread_pool_create(&pool, counts[c]));
        CHECK(vrc_thread_pool_threads(pool) == counts[c]);
        if (before > 0) CHECK(task_count() == before + counts[c] - 1);
        for (a = 0; a < 4; a++)
            for (i = 0; i < 12; i++) {
                vrc_image *img = composite(pool, asks[a], tfs[i % 4]);
                CHECK(check_images_equal(img, refs[i % 4]));
                vrc_image_free(img);
            }
        check_progressive(pool);
        vrc_thread_pool_free(pool);
        if (before > 0) CHECK(task_count() == before); /* joined */
    }

    /* two host threads on one pool at once, and the pool's workers idle
     * between calls: they block, so the process takes no CPU while it sleeps */
    REQUIRE_OK(vrc_thread_pool_create(&pool, 3));
    {
        user u[2] = { { NULL, 40, 0, 0 }, { NULL, 40, 0, 0 } };
        pthread_t t[2];
        u[0].pool = u[1].pool = pool;
        REQUIRE_OK(pthread_create(&t[0], NULL, host_thread, &u[0]) == 0 ? VRC_OK : VRC_EIO);
        REQUIRE_OK(pthread_create(&t[1], NULL, host_thread, &u[1]) == 0 ? VRC_OK : VRC_EIO);
        pthread_join(t[0], NULL);
        pthread_join(t[1], NULL);
        CHECK(u[0].errors == 0 && u[1].errors == 0);
        CHECK(u[0].mismatches == 0 && u[1].mismatches == 0);
    }
    {
        const struct timespec nap = { 0, 200000000L };
        const double t0 = cpu_seconds();
        nanosleep(&nap, NULL);
        CHECK(cpu_seconds() - t0 < 0.05); /* a spinning worker would take ~0.2 s a worker */
    }
    /* a pool with no worker runs everything on the caller */
    REQUIRE_OK(vrc_thread_pool_create(&lone, 1));
    {
        vrc_image *img = composite(lone, 4, tfs[2]);
        CHECK(check_images_equal(img, refs[2]));
        vrc_image_free(img);
    }
    vrc_thread_pool_free(lone);

    /* a version 2 caller owns no pool field: allocated at its size, so a
     * read past it would show under AddressSanitizer */
    {
        const float opaque_black[4] = { 0.0f, 0.0f, 0.0f, 1.0f };
        vrc_composite_options *v2 = (vrc_composite_options *)malloc(offsetof(vrc_composite_options, pool));
        vrc_composite_state *st = NULL;
        vrc_image *img = new_image();
        REQUIRE_OK(v2 ? VRC_OK : VRC_ENOMEM);
        CHECK_OK(vrc_composite_options_init(v2, 2));
        /* (through memcpy: GCC warns of any member access to a struct
         * allocated short) */
        memcpy((char *)v2 + offsetof(vrc_composite_options, background), opaque_black, sizeof opaque_black);
        CHECK_OK(vrc_composite(img, cache, tfs[0], v2));
        CHECK(check_images_equal(img, refs[0]));
        REQUIRE_OK(vrc_composite_state_create(&st, cache, v2));
        CHECK_OK(vrc_composite_state_update(st, img, tfs[3], NULL));
        CHECK(check_images_equal(img, refs[3]));
        vrc_composite_state_free(st);
        vrc_image_free(img);
        free(v2);
    }

    vrc_thread_pool_free(pool);
    for (i = 0; i < 4; i++) {
        vrc_image_free(refs[i]);
        vrc_tf_free(tfs[i]);
    }
    vrc_cache_free(cache);
    vrc_camera_free(cam);
    vrc_volume_free(vol);
    return check_report("test_thread_pool");
}
