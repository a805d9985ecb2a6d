/* tests/data/make_cache_v3.c - how tests/data/cache-v3-16bit.vrcc was made:
 * by the first format 3 code (narrow per-ray offsets, the bit-packed
 * PACKED codec) on branch format. Kept as the recipe, not built:
 * tests/test_cache_file.c rebuilds the same cache (the same phantom,
 * camera and options) and checks that the old file composites to the same
 * image.
 *   cc -Ibuild/include/vrc -Iinclude/vrc -Iinclude make_cache_v3.c -Lbuild/lib -lvrc
 *   ./a.out tests/data/cache-v3-16bit.vrcc */
#include <vrc/vrc.h>
#include <stdio.h>
int main(int argc, char **argv) {
    vrc_volume *v; vrc_camera *cam; vrc_cache *c;
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
    co.width = 16; co.height = 16;
    bo.encoding = VRC_ENCODING_PACKED; bo.air_threshold = 0.05; bo.density_bits = 16;
    if (argc < 2) return 5;
    if (vrc_volume_create_phantom(&v, VRC_PHANTOM_SHEPP_LOGAN, 24, VRC_VOXEL_U16)) return 1;
    if (vrc_camera_orbit(&cam, v, 30, 20, 1, &co)) return 2;
    if (vrc_cache_build(&c, v, cam, &bo)) return 3;
    if (vrc_cache_save(c, argv[1], NULL)) { printf("%s\n", vrc_error_message()); return 4; }
    return 0;
}
