#if defined(__linux__)
#define _GNU_SOURCE /* sched_getaffinity, sched_setaffinity */
#endif
/* tests/test_threads.c - what a thread count of 0 stands for
 * (vrc_default_threads): the CPUs the calling thread may run on, so a
 * process confined to one CPU gets one worker; and a composite and a build
 * from a thread confined so give the same bits as on every thread. */
#include "check.h"

#include <unistd.h>
#if defined(__GLIBC__) /* as the library: it follows the affinity with glibc */
#include <sched.h>
#define FOLLOWS_AFFINITY 1
#endif

static vrc_cache *build(const vrc_volume *vol, int32_t threads)
{
    vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
    vrc_camera *cam = NULL;
    vrc_cache *c = NULL;
    bo.threads = threads;
    REQUIRE_OK(vrc_camera_orbit(&cam, vol, 30.0, 20.0, 1.0, NULL));
    REQUIRE_OK(vrc_cache_build(&c, vol, cam, &bo));
    vrc_camera_free(cam);
    return c;
}

static vrc_image *composite(const vrc_cache *c, const vrc_tf *tf, int32_t threads)
{
    vrc_composite_options co = VRC_COMPOSITE_OPTIONS_INIT;
    vrc_image *img = NULL;
    co.threads = threads;
    REQUIRE_OK(vrc_image_create(&img, vrc_cache_width(c), vrc_cache_height(c)));
    REQUIRE_OK(vrc_composite(img, c, tf, &co));
    return img;
}

int main(void)
{
    const int32_t n = vrc_default_threads();
    const long online = sysconf(_SC_NPROCESSORS_ONLN);
    vrc_volume *vol = NULL;
    vrc_tf *tf = NULL;
    vrc_cache *all, *one;
    vrc_image *ref, *img;
    CHECK(n >= 1 && n <= 256);
    CHECK(online < 1 || n <= online);
    REQUIRE_OK(vrc_volume_create_phantom(&vol, VRC_PHANTOM_TISSUE, 48, VRC_VOXEL_U8));
    REQUIRE_OK(vrc_tf_preset(&tf, "hot"));
    all = build(vol, 0);
    ref = composite(all, tf, 0);
#if defined(FOLLOWS_AFFINITY)
    {
        cpu_set_t saved, single;
        int cpu;
        REQUIRE_OK(sched_getaffinity(0, sizeof saved, &saved) == 0 ? VRC_OK : VRC_EIO);
        CHECK(n == (CPU_COUNT(&saved) < 256 ? CPU_COUNT(&saved) : 256));
        for (cpu = 0; cpu < CPU_SETSIZE && !CPU_ISSET(cpu, &saved); cpu++) {
        }
        CPU_ZERO(&single);
        CPU_SET(cpu, &single);
        REQUIRE_OK(sched_setaffinity(0, sizeof single, &single) == 0 ? VRC_OK : VRC_EIO);
        CHECK(vrc_default_threads() == 1);
        /* a build and composites confined to one CPU, on 0 (one), 1 and 4 threads: the same bits */
        one = build(vol, 0);
        img = composite(one, tf, 0);
        CHECK(check_images_equal(ref, img));
        vrc_image_free(img);
        img = composite(all, tf, 4);
        CHECK(check_images_equal(ref, img));
        vrc_image_free(img);
        img = composite(all, tf, 1);
        CHECK(check_images_equal(ref, img));
        vrc_image_free(img);
        vrc_cache_free(one);
        REQUIRE_OK(sched_setaffinity(0, sizeof saved, &saved) == 0 ? VRC_OK : VRC_EIO);
        CHECK(vrc_default_threads() == n);
    }
#endif
    img = composite(all, tf, 3);
    CHECK(check_images_equal(ref, img));
    vrc_image_free(img);
    vrc_image_free(ref);
    vrc_cache_free(all);
    vrc_tf_free(tf);
    vrc_volume_free(vol);
    return check_report("test_threads");
}
