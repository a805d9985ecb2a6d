/* cli/cmd_render.c - `vrc render`: build a cache and composite one TF. */
#include "cli.h"

#include <string.h>

static void usage(FILE *f)
{
    fprintf(f, "usage: vrc render VOLUME.raw --dims X,Y,Z --type u8|u16|f32 --tf POINTS -o OUT.png\n"
               "                  [--spacing SX,SY,SZ] [--azimuth DEG] [--elevation DEG] [--zoom Z]\n"
               "                  [--ortho] [--size WxH] [--step S] [--air A] [--unshaded] [--threads N]\n\n"
               "POINTS are TF control points 'x:r,g,b,a;x:r,g,b,a;...' with every number in [0, 1];\n"
               "x is the density (the voxel type's range mapped to 0..1), a the opacity per voxel.\n"
               "Example: --tf '0:0,0,0,0;0.3:1,0.6,0.4,0.05;1:1,1,1,0.8'\n");
}

int cli_render(int argc, char **argv)
{
    cli_raw raw;
    cli_view view;
    const char *tf_spec = NULL, *out = NULL;
    vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
    vrc_composite_options co = VRC_COMPOSITE_OPTIONS_INIT;
    vrc_volume *vol = NULL;
    vrc_camera *cam = NULL;
    vrc_cache *cache = NULL;
    vrc_image *img = NULL;
    vrc_tf *tf = NULL;
    static const float bg[3] = { 0, 0, 0 };
    vrc_result r;
    int i, rc;
    long threads = 0;

    memset(&raw, 0, sizeof raw);
    cli_view_defaults(&view, 512, 512);
    for (i = 1; i < argc; i++) {
        const char *val;
        int missing = 0, used;
        if (cli_is_flag(argv[i], "--help") || cli_is_flag(argv[i], "-h")) {
            usage(stdout);
            return CLI_OK;
        }
        if ((used = cli_view_arg("render", argc, argv, &i, &view)) != 0 ||
            (used = cli_raw_arg("render", argc, argv, &i, &raw)) != 0) {
            if (used < 0) return CLI_USAGE;
            continue;
        }
        if ((val = cli_arg_value(argc, argv, &i, "--tf", &missing)) != NULL) tf_spec = val;
        else if ((val = cli_arg_value(argc, argv, &i, "-o", &missing)) != NULL) out = val;
        else if ((val = cli_arg_value(argc, argv, &i, "--step", &missing)) != NULL) {
            if (!cli_parse_double(val, &bo.step) || bo.step <= 0) return cli_usage_error("render", "bad --step '%s'", val);
        } else if ((val = cli_arg_value(argc, argv, &i, "--air", &missing)) != NULL) {
            if (!cli_parse_double(val, &bo.air_threshold)) return cli_usage_error("render", "bad --air '%s'", val);
        } else if ((val = cli_arg_value(argc, argv, &i, "--threads", &missing)) != NULL) {
            if (!cli_parse_int(val, 0, 256, &threads)) return cli_usage_error("render", "bad --threads '%s'", val);
        } else if (cli_is_flag(argv[i], "--unshaded")) {
            bo.storage = VRC_STORAGE_NONE;
        } else if (missing) {
            return cli_usage_error("render", "%s needs a value", argv[i]);
        } else if (argv[i][0] == '-') {
            return cli_usage_error("render", "unknown option '%s'", argv[i]);
        } else if (!raw.path) {
            raw.path = argv[i];
        } else {
            return cli_usage_error("render", "more than one volume given ('%s')", argv[i]);
        }
    }
    if (!raw.path) return cli_usage_error("render", "no volume given");
    if (!tf_spec) return cli_usage_error("render", "no --tf given");
    if (!out) return cli_usage_error("render", "no output given (-o OUT.png)");
    bo.threads = co.threads = (int32_t)threads;

    rc = cli_load_raw("render", &raw, &vol);
    if (rc == CLI_OK) rc = cli_parse_tf_points("render", tf_spec, &tf);
    if (rc == CLI_OK && (r = cli_view_camera(&view, vol, &cam)) != VRC_OK) rc = cli_fail("render", "camera", r);
    if (rc == CLI_OK && (r = vrc_cache_build(&cache, vol, cam, &bo)) != VRC_OK) rc = cli_fail("render", "cache build", r);
    if (rc == CLI_OK && (r = vrc_image_create(&img, view.width, view.height)) != VRC_OK) rc = cli_fail("render", "image", r);
    if (rc == CLI_OK && (r = vrc_composite(img, cache, tf, &co)) != VRC_OK) rc = cli_fail("render", "composite", r);
    if (rc == CLI_OK && (r = vrc_image_write_png(img, out, bg)) != VRC_OK) rc = cli_fail("render", out, r);
    vrc_image_free(img);
    vrc_cache_free(cache);
    vrc_tf_free(tf);
    vrc_camera_free(cam);
    vrc_volume_free(vol);
    return rc;
}
