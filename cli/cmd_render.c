/* cli/cmd_render.c - `vrc render`: build a cache and composite TFs in one go. */
#include "cli.h"

static void usage(FILE *f)
{
    fprintf(f, "usage: vrc render VOLUME [--tf TF] -o OUT [--tf TF -o OUT ...] [options]\n\n"
               "Builds the cache of one view of VOLUME and composites each --tf into its -o\n"
               "(OUT.png or OUT.exr): 'vrc build' and 'vrc composite' without the cache file,\n"
               "with the same flags and the same images.\n\n"
               "volume:  a .nrrd .nhdr .mhd .mha file, or raw with --dims X,Y,Z --type u8|i8|u16|i16|u32|\n"
               "         i32|f32|f64 [--endian little|big] [--header-bytes N]; also [--spacing SX,SY,SZ]\n"
               "         [--window LO,HI|auto] (voxel values mapped to densities 0..1; auto: the\n"
               "         1st..99th percentiles) [--max-voxels N (2G)]\n"
               "TF:      a file (vrc JSON, ParaView JSON, Slicer .vp, Voreen .tfi, Inviwo .itf, text),\n"
               "         a preset (grayscale, skin, bone, cool-warm, hot, rainbow) or inline points\n"
               "         'x:r,g,b,a; x:r,g,b,a; ...' (x = density in [0, 1], a = opacity per voxel).\n"
               "         Example: --tf '0:0,0,0,0; 0.3:1,0.6,0.4,0.05; 1:1,1,1,0.8'\n"
               "         Without --tf: a grey ramp over the data range (one -o).\n"
               "         --tf-name NAME (or --tf FILE#NAME): a preset of a file that holds several\n"
               "         (ParaView presets, Slicer presets.xml); --tf-range LO,HI: the TF spans voxel\n"
               "         values LO..HI (Slicer, ParaView AbsoluteRange, Voreen domain and Inviwo absolute\n"
               "         TFs already do; the others span the window)\n"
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
               "         --diffuse D (0.75) --specular S (0.35) --shininess N (24)\n"
               "mixing:  --tf2 TF --mix post|sum|max [--mix-weight W (0.5)]\n"
               "gradient: --gradient-opacity FILE|POINTS: opacity times a function of the gradient\n"
               "         magnitude ('X:A; X:A', X in the TF's units per world unit; a file of such\n"
               "         points, or a Slicer .vp whose gradient function is used); --tf2d FILE: a 2D TF\n"
               "         (vrc JSON, density x gradient magnitude) instead of --tf; both build with\n"
               "         --gradient-magnitude (1 byte a sample more), as does a .vp's gradient function\n"
               "output:  --background R,G,B (default: transparent) --termination T (0.99)\n"
               "         --pre-integrated (classify each pair of samples by the TF integrated between\n"
               "         them: no rings at one sample per voxel; one TF, no --tf2)\n");
}

int cli_render(int argc, char **argv)
{
    cli_volume_src src;
    cli_view view;
    cli_build build;
    cli_comp comp;
    cli_outputs outs;
    vrc_volume *vol = NULL;
    vrc_cache *cache = NULL;
    vrc_tf *tf2 = NULL;
    int i, rc;

    cli_volume_defaults(&src);
    cli_view_defaults(&view, 512, 512);
    cli_build_defaults(&build);
    cli_comp_defaults(&comp);
    cli_outputs_init(&outs);
    for (i = 1; i < argc; i++) {
        int used;
        if (cli_is_help(argv[i])) {
            usage(stdout);
            return CLI_OK;
        }
        /* --threads is taken by the build flags and used for both */
        if ((used = cli_view_arg("render", argc, argv, &i, &view)) != 0 ||
            (used = cli_volume_arg("render", argc, argv, &i, &src)) != 0 ||
            (used = cli_build_arg("render", argc, argv, &i, &build)) != 0 ||
            (used = cli_outputs_arg("render", argc, argv, &i, &outs)) != 0 ||
            (used = cli_comp_arg("render", argc, argv, &i, &comp)) != 0) {
            if (used < 0) return CLI_USAGE;
        } else if (argv[i][0] == '-') {
            return cli_usage_error("render", "unknown option '%s'", argv[i]);
        } else if (src.path) {
            return cli_usage_error("render", "more than one volume given ('%s')", argv[i]);
        } else {
            src.path = argv[i];
        }
    }
    if (!src.path) return cli_usage_error("render", "no volume given");
    if ((rc = cli_outputs_load("render", &outs)) == CLI_OK) rc = cli_comp_finish("render", &comp, &tf2);
    comp.opts.threads = build.opts.threads;

    if (rc == CLI_OK) rc = cli_load_volume("render", &src, &vol);
    if (rc == CLI_OK && outs.default_tf) {
        double range[2];
        cli_volume_value_range(vol, range);
        rc = cli_default_tf("render", range, &outs.tfs[0]);
    }
    if (cli_gradient_wanted(&outs)) build.opts.flags |= VRC_BUILD_GRADIENT_MAGNITUDE; /* gradient.h */
    if (rc == CLI_OK) rc = cli_build_cache("render", &build, vol, &view, &cache);
    if (rc == CLI_OK) {
        vrc_cache_stats st = VRC_CACHE_STATS_INIT;
        double window[2];
        vrc_volume_window(vol, window);
        vrc_cache_get_stats(&st, cache);
        cli_outputs_print_landing(&outs, window, st.density_bits);
        rc = cli_composite_outputs("render", cache, &outs, &comp.opts);
    }
    vrc_cache_free(cache);
    vrc_tf_free(tf2);
    cli_outputs_free(&outs);
    vrc_volume_free(vol);
    return rc;
}
