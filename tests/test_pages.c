#if defined(__linux__)
#define _GNU_SOURCE /* setenv, unsetenv */
#endif
/* tests/test_pages.c - the big arrays (an image's pixels, a cache's samples)
 * are asked for in 2 MiB pages on Linux, unless VRC_SMALL_PAGES is set; the
 * pixels are the same either way. */
#include "check.h"

#include <stdio.h>
#include <stdlib.h>

/* The "THPeligible" line of the mapping that holds p in /proc/self/smaps:
 * 1 or 0, or -1 when it cannot be read (no procfs, an older kernel). */
static int thp_eligible(const void *p)
{
    FILE *f = fopen("/proc/self/smaps", "r");
    char line[512];
    int in = 0, found = -1;
    if (!f) return -1;
    while (fgets(line, sizeof line, f)) {
        unsigned long lo, hi;
        int v;
        if (sscanf(line, "%lx-%lx ", &lo, &hi) == 2) { /* a mapping's first line */
            in = (unsigned long)p >= lo && (unsigned long)p < hi;
        } else if (in && sscanf(line, "THPeligible: %d", &v) == 1) {
            found = v;
            break;
        }
    }
    fclose(f);
    return found;
}

/* The kernel's transparent huge page mode: "always", "madvise", "never",
 * or "" when unknown. */
static const char *thp_mode(char *buf, size_t n)
{
    FILE *f = fopen("/sys/kernel/mm/transparent_hugepage/enabled", "r");
    char line[128];
    const char *l, *r;
    buf[0] = '\0';
    if (!f) return buf;
    if (fgets(line, sizeof line, f) && (l = strchr(line, '[')) && (r = strchr(l, ']')) && (size_t)(r - l) < n) {
        memcpy(buf, l + 1, (size_t)(r - l - 1));
        buf[r - l - 1] = '\0';
    }
    fclose(f);
    return buf;
}

static vrc_image *render(const vrc_volume *vol, const vrc_tf *tf)
{
    vrc_camera *cam = NULL;
    vrc_cache *c = NULL;
    vrc_image *img = NULL;
    /* the default 512 x 512: 4 MiB of pixels, a big array */
    REQUIRE_OK(vrc_camera_orbit(&cam, vol, 30.0, 20.0, 1.0, NULL));
    REQUIRE_OK(vrc_cache_build(&c, vol, cam, NULL));
    REQUIRE_OK(vrc_image_create(&img, 512, 512));
    REQUIRE_OK(vrc_composite(img, c, tf, NULL));
    vrc_cache_free(c);
    vrc_camera_free(cam);
    return img;
}

int main(void)
{
    char mode[32];
    vrc_volume *vol = NULL;
    vrc_tf *tf = NULL;
    vrc_image *big, *small;
    REQUIRE_OK(vrc_volume_create_phantom(&vol, VRC_PHANTOM_TISSUE, 64, VRC_VOXEL_U8));
    REQUIRE_OK(vrc_tf_preset(&tf, "hot"));
#if defined(__linux__)
    unsetenv("VRC_SMALL_PAGES");
#endif
    big = render(vol, tf);
#if defined(__linux__)
    setenv("VRC_SMALL_PAGES", "1", 1);
#endif
    small = render(vol, tf);
    CHECK(check_images_equal(big, small));
#if defined(__linux__)
    thp_mode(mode, sizeof mode);
    if (strcmp(mode, "madvise") == 0 || strcmp(mode, "always") == 0) {
        const int e = thp_eligible(vrc_image_data_const(big));
        if (e < 0) {
            printf("test_pages: no THPeligible in /proc/self/smaps; the page checks are skipped\n");
        } else {
            CHECK(e == 1);
            /* with "always" every mapping is eligible: only madvise shows the switch */
            if (strcmp(mode, "madvise") == 0) CHECK(thp_eligible(vrc_image_data_const(small)) == 0);
        }
    } else {
        printf("test_pages: transparent huge pages are '%s' here; the page checks are skipped\n", mode);
    }
#else
    (void)mode;
    printf("test_pages: not Linux; the page checks are skipped\n");
#endif
    vrc_image_free(big);
    vrc_image_free(small);
    vrc_tf_free(tf);
    vrc_volume_free(vol);
    return check_report("test_pages");
}
