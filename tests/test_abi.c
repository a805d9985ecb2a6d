/* tests/test_abi.c - the ABI's promises: every *_INIT macro equals its
 * *_init() function, the version macros match the loaded library, and
 * structs have the layout of their version. */
#include "check.h"

#include <stddef.h>

int main(void)
{
    int major, minor, patch;
    {
        vrc_build_options a = VRC_BUILD_OPTIONS_INIT, b;
        CHECK_OK(vrc_build_options_init(&b, VRC_BUILD_OPTIONS_VERSION));
        CHECK(memcmp(&a, &b, sizeof a) == 0);
    }
    {
        vrc_composite_options a = VRC_COMPOSITE_OPTIONS_INIT, b;
        CHECK_OK(vrc_composite_options_init(&b, VRC_COMPOSITE_OPTIONS_VERSION));
        CHECK(memcmp(&a, &b, sizeof a) == 0);
    }
    {
        vrc_shading a = VRC_SHADING_INIT, b;
        CHECK_OK(vrc_shading_init(&b, VRC_SHADING_VERSION));
        CHECK(memcmp(&a, &b, sizeof a) == 0);
    }
    {
        vrc_camera_options a = VRC_CAMERA_OPTIONS_INIT, b;
        CHECK_OK(vrc_camera_options_init(&b, VRC_CAMERA_OPTIONS_VERSION));
        CHECK(memcmp(&a, &b, sizeof a) == 0);
    }
    {
        vrc_volume_desc a = VRC_VOLUME_DESC_INIT, b;
        CHECK_OK(vrc_volume_desc_init(&b, VRC_VOLUME_DESC_VERSION));
        CHECK(memcmp(&a, &b, sizeof a) == 0);
    }
    {
        vrc_png_options a = VRC_PNG_OPTIONS_INIT, b;
        CHECK_OK(vrc_png_options_init(&b, VRC_PNG_OPTIONS_VERSION));
        CHECK(memcmp(&a, &b, sizeof a) == 0);
    }
    /* the header this test was compiled with is the library it runs with */
    vrc_version(&major, &minor, &patch);
    CHECK(major == VRC_VERSION_MAJOR && minor == VRC_VERSION_MINOR && patch == VRC_VERSION_PATCH);
    CHECK(VRC_VERSION_NUMBER == major * 10000 + minor * 100 + patch);
    CHECK(strcmp(vrc_version_string(), VRC_VERSION_STRING) == 0);
    /* version 1 layouts are frozen: their sizes on LP64 */
    if (sizeof(void *) == 8) {
        CHECK(sizeof(vrc_volume_desc) == 64);
        CHECK(sizeof(vrc_camera_options) == 40); /* version 2; version 1 was 32 */
        CHECK(sizeof(vrc_shading) == 48);
        CHECK(sizeof(vrc_build_options) == 80);
        CHECK(sizeof(vrc_composite_options) == 80);
        CHECK(sizeof(vrc_cache_stats) == 104); /* version 2; version 1 was 88 */
        CHECK(offsetof(vrc_cache_stats, window) == 88);
        CHECK(offsetof(vrc_build_options, shading) == 56);
        CHECK(offsetof(vrc_composite_options, shading) == 72);
    }
    return check_report("test_abi");
}
