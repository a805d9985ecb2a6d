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
        vrc_camera_matrix_options a = VRC_CAMERA_MATRIX_OPTIONS_INIT, b;
        CHECK_OK(vrc_camera_matrix_options_init(&b, VRC_CAMERA_MATRIX_OPTIONS_VERSION));
        CHECK(memcmp(&a, &b, sizeof a) == 0);
    }
    {
        vrc_host_buffer a = VRC_HOST_BUFFER_INIT, b;
        CHECK_OK(vrc_host_buffer_init(&b, VRC_HOST_BUFFER_VERSION));
        CHECK(memcmp(&a, &b, sizeof a) == 0);
    }
    {
        /* a version 1 caller's struct: init writes only its bytes */
        unsigned char raw[sizeof(vrc_composite_options)];
        memset(raw, 0xEE, sizeof raw);
        CHECK_OK(vrc_composite_options_init((vrc_composite_options *)(void *)raw, 1));
        CHECK(((vrc_composite_options *)(void *)raw)->version == 1 && raw[offsetof(vrc_composite_options, depth_out)] == 0xEE);
        memset(raw, 0xEE, sizeof raw);
        CHECK_OK(vrc_composite_options_init((vrc_composite_options *)(void *)raw, 2));
        CHECK(((vrc_composite_options *)(void *)raw)->version == 2 && raw[offsetof(vrc_composite_options, pool)] == 0xEE);
        memset(raw, 0xEE, sizeof raw);
        CHECK_OK(vrc_build_options_init((vrc_build_options *)(void *)raw, 1));
        CHECK(raw[offsetof(vrc_build_options, depth)] == 0xEE);
        memset(raw, 0xEE, sizeof raw);
        CHECK_OK(vrc_build_options_init((vrc_build_options *)(void *)raw, 2));
        CHECK(raw[offsetof(vrc_build_options, jitter_seed)] == 0xEE);
        memset(raw, 0xEE, sizeof raw);
        CHECK_OK(vrc_camera_options_init((vrc_camera_options *)(void *)raw, 1));
        CHECK(((vrc_camera_options *)(void *)raw)->version == 1 && raw[offsetof(vrc_camera_options, roll_degrees)] == 0xEE);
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
        CHECK(sizeof(vrc_build_options) == 112); /* version 3; version 2 was 104, version 1 80 */
        CHECK(offsetof(vrc_build_options, depth) == 80);
        CHECK(offsetof(vrc_build_options, jitter_seed) == 104);
        CHECK(sizeof(vrc_composite_options) == 120); /* version 3; version 2 was 112, version 1 80 */
        CHECK(offsetof(vrc_composite_options, depth_out) == 80);
        CHECK(offsetof(vrc_composite_options, pool) == 112);
        CHECK(sizeof(vrc_camera_matrix_options) == 16 && sizeof(vrc_pick) == 56 && sizeof(vrc_host_buffer) == 40);
        CHECK(sizeof(vrc_cache_stats) == 104); /* version 2; version 1 was 88 */
        CHECK(offsetof(vrc_cache_stats, window) == 88);
        CHECK(offsetof(vrc_build_options, shading) == 56);
        CHECK(offsetof(vrc_composite_options, shading) == 72);
    }
    return check_report("test_abi");
}
