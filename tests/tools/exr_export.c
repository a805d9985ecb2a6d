/* tests/tools/exr_export.c - writes vrc's EXR outputs of a fixed scene for
 * tests/python/test_exr_independent.py, which reads them with PyPI's
 * OpenEXR package:
 *   OUT/flat_half.exr, OUT/flat_float.exr   vrc_image_write_exr of the composite
 *   OUT/deep.exr                            vrc_export_deep_exr of the cache
 *   OUT/composite.f32                       the composite: float RGBA, row 0 on top
 *   OUT/meta.txt                            "width height dt"
 * usage: exr_export OUT_DIR [storage: preshade|none]
 * Exit status 77 when this build of vrc has no OpenEXR. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "vrc.h"

static void fail(const char *what, vrc_result rc)
{
    fprintf(stderr, "exr_export: %s: %s (%s)\n", what, vrc_result_string(rc), vrc_error_message());
    exit(rc == VRC_EUNSUPPORTED ? 77 : 1);
}

int main(int argc, char **argv)
{
    static const float color[] = { 0.0f, 0.9f, 0.3f, 0.1f, 0.5f, 0.2f, 0.8f, 0.4f, 1.0f, 1.0f, 1.0f, 0.9f };
    static const float op[] = { 0.0f, 0.0f, 0.2f, 0.05f, 0.5f, 0.3f, 1.0f, 0.9f };
    vrc_volume *vol = NULL;
    vrc_camera *cam = NULL;
    vrc_cache *cache = NULL;
    vrc_tf *tf = NULL;
    vrc_image *img = NULL;
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
    vrc_exr_options eo = VRC_EXR_OPTIONS_INIT;
    char path[4096];
    FILE *f;
    vrc_result rc;
    size_t n;

    if (argc < 2) {
        fprintf(stderr, "usage: %s OUT_DIR [preshade|none]\n", argv[0]);
        return 2;
    }
    bo.storage = argc > 2 && strcmp(argv[2], "none") == 0 ? VRC_STORAGE_NONE : VRC_STORAGE_PRESHADE;
    co.width = 40;
    co.height = 30;
    if ((rc = vrc_volume_create_phantom(&vol, VRC_PHANTOM_SHEPP_LOGAN, 32, VRC_VOXEL_U8)) != VRC_OK) fail("phantom", rc);
    if ((rc = vrc_camera_orbit(&cam, vol, 40.0, 20.0, 1.2, &co)) != VRC_OK) fail("camera", rc);
    if ((rc = vrc_cache_build(&cache, vol, cam, &bo)) != VRC_OK) fail("build", rc);
    if ((rc = vrc_tf_from_points(&tf, color, 3, op, 4, 0)) != VRC_OK) fail("tf", rc);
    if ((rc = vrc_image_create(&img, co.width, co.height)) != VRC_OK) fail("image", rc);
    if ((rc = vrc_composite(img, cache, tf, NULL)) != VRC_OK) fail("composite", rc);

    snprintf(path, sizeof path, "%s/flat_half.exr", argv[1]);
    if ((rc = vrc_image_write_exr(img, path, NULL)) != VRC_OK) fail(path, rc);
    eo.pixel_type = VRC_EXR_PIXEL_FLOAT;
    eo.compression = VRC_EXR_COMPRESSION_PIZ;
    snprintf(path, sizeof path, "%s/flat_float.exr", argv[1]);
    if ((rc = vrc_image_write_exr(img, path, &eo)) != VRC_OK) fail(path, rc);
    snprintf(path, sizeof path, "%s/deep.exr", argv[1]);
    if ((rc = vrc_export_deep_exr(cache, tf, path, NULL)) != VRC_OK) fail(path, rc);

    snprintf(path, sizeof path, "%s/composite.f32", argv[1]);
    f = fopen(path, "wb");
    n = (size_t)co.width * (size_t)co.height * 4;
    if (!f || fwrite(vrc_image_data_const(img), sizeof(float), n, f) != n || fclose(f) != 0) {
        fprintf(stderr, "exr_export: cannot write %s\n", path);
        return 1;
    }
    snprintf(path, sizeof path, "%s/meta.txt", argv[1]);
    f = fopen(path, "w");
    if (!f) return 1;
    fprintf(f, "%d %d %.17g\n", (int)co.width, (int)co.height, bo.step == 0.0 ? 1.0 : bo.step);
    fclose(f);

    vrc_image_free(img);
    vrc_tf_free(tf);
    vrc_cache_free(cache);
    vrc_camera_free(cam);
    vrc_volume_free(vol);
    return 0;
}
