/* cli/cmd_build.c - `vrc build`: build the cache of one view and save it. */
#include "cli.h"

static void usage(FILE *f)
{
    fprintf(f, "usage: vrc build VOLUME -o VIEW.vrcc [volume flags] [camera flags] [build flags]\n\n"
               "Builds the ray-sample cache of one view of VOLUME and saves it, for 'vrc composite'.\n\n"
               "volume:  a .nrrd .nhdr .mhd .mha file, or raw with --dims X,Y,Z --type u8|i8|u16|i16|u32|\n"
               "         i32|f32|f64 [--endian little|big] [--header-bytes N]; also [--spacing SX,SY,SZ]\n"
               "         [--window LO,HI|auto] (voxel values mapped to densities 0..1; auto: the\n"
               "         1st..99th percentiles) [--max-voxels N (2G)]\n"
               "camera:  --azimuth DEG (30) --elevation DEG (20) (0, 0: from the front) or --view\n"
               "         anterior|posterior|left|right|superior|inferior (as Slicer's, for RAS/LPS files)\n"
               "         --zoom Z (1) --roll DEG (0) --ortho --size WxH (512x512)\n"
               "build:   --step S (1 voxel) --air A (density of air, 0) --storage preshade|cube|none\n"
               "         --encoding plain|packed --lazy --cube-res N (32) --threads N (0 = all cores)\n"
               "         --gradient-magnitude (store each sample's gradient magnitude, 1 byte, for\n"
               "         gradient opacity and 2D TFs)\n"
               "         --max-bytes N (8G; refused before building when the estimate exceeds it)\n"
               "         --density-bits 8|12|16 (default: 8 for 8-bit voxels, 12 for wider integer\n"
               "         voxels whose window spans <= 4095 values, else 16)\n"
               "         --jitter [SEED] (move each ray's first sample by a per-pixel fraction of a\n"
               "         step, from a hash of the pixel and SEED (1); breaks up rings)\n"
               "shading: --light X,Y,Z (toward the light; default: from the eye) --ambient A (0.25)\n"
               "         --diffuse D (0.75) --specular S (0.35) --shininess N (24)\n");
}

int cli_build_cmd(int argc, char **argv)
{
    cli_volume_src src;
    cli_view view;
    cli_build build;
    const char *out = NULL;
    vrc_volume *vol = NULL;
    vrc_cache *cache = NULL;
    vrc_cache_stats st = VRC_CACHE_STATS_INIT;
    vrc_result r;
    int i, rc;

    cli_volume_defaults(&src);
    cli_view_defaults(&view, 512, 512);
    cli_build_defaults(&build);
    for (i = 1; i < argc; i++) {
        const char *val;
        int missing = 0, used;
        if (cli_is_help(argv[i])) {
            usage(stdout);
            return CLI_OK;
        }
        if ((used = cli_view_arg("build", argc, argv, &i, &view)) != 0 ||
            (used = cli_volume_arg("build", argc, argv, &i, &src)) != 0 ||
            (used = cli_build_arg("build", argc, argv, &i, &build)) != 0) {
            if (used < 0) return CLI_USAGE;
        } else if ((val = cli_arg_value(argc, argv, &i, "-o", &missing)) != NULL ||
                   (!missing && (val = cli_arg_value(argc, argv, &i, "--output", &missing)) != NULL)) {
            out = val;
        } else if (missing) {
            return cli_usage_error("build", "%s needs a value", argv[i]);
        } else if (argv[i][0] == '-') {
            return cli_usage_error("build", "unknown option '%s'", argv[i]);
        } else if (src.path) {
            return cli_usage_error("build", "more than one volume given ('%s')", argv[i]);
        } else {
            src.path = argv[i];
        }
    }
    if (!src.path) return cli_usage_error("build", "no volume given");
    if (!out) return cli_usage_error("build", "no output given (-o VIEW.vrcc)");

    rc = cli_load_volume("build", &src, &vol);
    if (rc == CLI_OK) rc = cli_build_cache("build", &build, vol, &view, &cache);
    if (rc == CLI_OK && (r = vrc_cache_save(cache, out, NULL)) != VRC_OK) rc = cli_fail("build", "saving the cache", r);
    if (rc == CLI_OK) {
        char size[64];
        vrc_cache_get_stats(&st, cache);
        fprintf(cli_summary_stream(out), "%s: %dx%d, %s/%s, %llu samples, %.2f bytes/sample, build %.1f ms, %s\n", out,
                (int)st.width, (int)st.height, cli_storage_name(st.storage), cli_encoding_name(st.encoding),
                (unsigned long long)st.samples, st.bytes_per_sample, st.build_ms, cli_output_size(size, sizeof size, out));
    }
    vrc_cache_free(cache);
    vrc_volume_free(vol);
    return rc;
}
