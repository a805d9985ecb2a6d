/* tests/data/make_cache_v1.c - how tests/data/cache-v1.vrcc was made: by
 * vrc 0.1 (commit a0b94d7, cache file format 1), before the format gained
 * density depths. Kept as the recipe, not built: tests/test_cache_file.c
 * rebuilds the same cache (the same phantom, camera and options) and
 * checks that the old file composites to the same image.
 *   cc -Ibuild/include/vrc -Iinclude/vrc -Iinclude make_cache_v1.c -Lbuild/lib -lvrc
 *   ./a.out tests/data/cache-v1.vrcc */
#include <vrc/vrc.h>
#include <stdio.h>
int main(int argc, char **argv) {
    vrc_volume *v; vrc_camera *cam; vrc_cache *c;
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
    co.width = 16; co.height = 16;
    bo.step = 1.0; bo.encoding = VRC_ENCODING_PACKED; bo.air_threshold = 0.05;
    if (vrc_volume_create_phantom(&v, VRC_PHANTOM_SHEPP_LOGAN, 24, VRC_VOXEL_U8)) return 1;
    if (vrc_camera_orbit(&cam, v, 30, 20, 1, &co)) return 2;
    if (vrc_cache_build(&c, v, cam, &bo)) return 3;
    if (vrc_cache_save(c, argv[1], NULL)) { printf("%s\n", vrc_error_message()); return 4; }
    return 0;
}
