/* cli/cmd_composite.c - `vrc composite`: load a saved cache once and
 * composite one or more TFs into images. */
#include "cli.h"

static void usage(FILE *f)
{
    fprintf(f, "usage: vrc composite VIEW.vrcc [--tf TF] -o OUT [--tf TF -o OUT ...] [options]\n\n"
               "Loads a cache saved by 'vrc build' once and composites each --tf into the -o of the\n"
               "same rank: OUT.png (8-bit RGBA) or OUT.exr (half-float RGBA, premultiplied).\n"
               "TF: a file (vrc JSON, ParaView JSON, Slicer .vp, Voreen .tfi, Inviwo .itf, text),\n"
               "    a preset (grayscale, skin, bone, cool-warm, hot, rainbow) or inline points\n"
               "    'x:r,g,b,a; x:r,g,b,a; ...' (x = density in [0, 1], a = opacity per voxel).\n"
               "    Without --tf: a grey ramp over the cache's window (one -o).\n\n"
               "  --tf-name NAME                the preset of each --tf file that holds several (or --tf\n"
               "                                FILE#NAME)\n"
               "  --tf-range LO,HI              each --tf spans voxel values LO..HI\n"
               "  --tf2 TF --mix post|sum|max   a second TF applied with every --tf: post (default) blends\n"
               "                                two images, sum and max intermix them per sample\n"
               "  --mix-weight W                post: weight of the --tf2 image (0.5)\n"
               "  --gradient-opacity FILE|POINTS  each --tf's opacity times a function of the gradient\n"
               "                                magnitude ('X:A; X:A', or a file; the cache needs\n"
               "                                'vrc build --gradient-magnitude')\n"
               "  --tf2d FILE                   a 2D TF (vrc JSON) instead of --tf (likewise)\n"
               "  --background R,G,B            composited behind each ray (default: transparent)\n"
               "  --termination T               early ray termination opacity (0.99)\n"
               "  --pre-integrated              classify each pair of samples by the TF integrated\n"
               "                                between them (no rings at one sample per voxel; one TF)\n"
               "  --light X,Y,Z --ambient A --diffuse D --specular S --shininess N\n"
               "                                new light and material: cube caches only (others\n"
               "                                keep the shading of their build)\n"
               "  --threads N                   worker threads (0 = all cores)\n");
}

int cli_composite(int argc, char **argv)
{
    const char *path = NULL;
    cli_outputs outs;
    cli_comp comp;
    vrc_shading shading = VRC_SHADING_INIT;
    int shading_set = 0, i, rc;
    vrc_cache *cache = NULL;
    vrc_cache_stats st = VRC_CACHE_STATS_INIT;
    vrc_tf *tf2 = NULL;
    vrc_result r;
    double t0;

    cli_comp_defaults(&comp);
    cli_outputs_init(&outs);
    for (i = 1; i < argc; i++) {
        int used;
        if (cli_is_help(argv[i])) {
            usage(stdout);
            return CLI_OK;
        }
        if ((used = cli_outputs_arg("composite", argc, argv, &i, &outs)) != 0 ||
            (used = cli_comp_arg("composite", argc, argv, &i, &comp)) != 0 ||
            (used = cli_shading_arg("composite", argc, argv, &i, &shading, &shading_set)) != 0) {
            if (used < 0) return CLI_USAGE;
        } else if (argv[i][0] == '-') {
            return cli_usage_error("composite", "unknown option '%s'", argv[i]);
        } else if (path) {
            return cli_usage_error("composite", "more than one cache given ('%s')", argv[i]);
        } else {
            path = argv[i];
        }
    }
    if (!path) return cli_usage_error("composite", "no cache given (VIEW.vrcc from 'vrc build')");
    if ((rc = cli_outputs_load("composite", &outs)) == CLI_OK) rc = cli_comp_finish("composite", &comp, &tf2);

    t0 = cli_now_ms();
    if (rc == CLI_OK && (r = vrc_cache_load(&cache, path, NULL)) != VRC_OK) rc = cli_fail("composite", "cache", r);
    else if (rc == CLI_OK) printf("%s: loaded in %.2f ms\n", path, cli_now_ms() - t0);
    if (rc == CLI_OK && shading_set) {
        vrc_cache_get_stats(&st, cache);
        if (st.storage == VRC_STORAGE_REFLECTION_CUBE)
            comp.opts.shading = &shading;
        else
            fprintf(stderr, "vrc composite: note: the light and material flags are ignored: the shading of a "
                            "%s cache is fixed at build (build with --storage cube to change it here)\n",
                    cli_storage_name(st.storage));
    }
    if (rc == CLI_OK && outs.default_tf) rc = cli_default_tf("composite", NULL, &outs.tfs[0]);
    if (rc == CLI_OK) {
        vrc_cache_get_stats(&st, cache);
        /* [0, 0]: a format 1 file, which did not record its window */
        cli_outputs_print_landing(&outs, st.window[0] != st.window[1] ? st.window : NULL, st.density_bits);
        rc = cli_composite_outputs("composite", cache, &outs, &comp.opts);
    }
    vrc_cache_free(cache);
    vrc_tf_free(tf2);
    cli_outputs_free(&outs);
    return rc;
}
