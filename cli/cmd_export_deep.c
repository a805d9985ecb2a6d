/* cli/cmd_export_deep.c - `vrc export-deep`: a cache's classified samples
 * as a deep OpenEXR image. */
#include "cli.h"

static void usage(FILE *f)
{
    fprintf(f, "usage: vrc export-deep VIEW.vrcc --tf TF -o OUT.exr [--termination T]\n\n"
               "Writes every ray of a cache saved by 'vrc build' as a deep pixel: its samples\n"
               "classified through TF and shaded, as RGBA (premultiplied) with Z and ZBack (the\n"
               "world distance along the ray), front to back up to the termination opacity (0.99).\n"
               "Compositing them 'over' gives the image of 'vrc composite' without background.\n"
               "TF: a file, a preset or inline points, as in 'vrc composite'.\n");
}

int cli_export_deep(int argc, char **argv)
{
    const char *path = NULL, *tf_spec = NULL, *out = NULL;
    cli_comp comp;
    vrc_cache *cache = NULL;
    vrc_tf *tf = NULL;
    vrc_result r;
    int i, rc;
    double t0;

    cli_comp_defaults(&comp);
    for (i = 1; i < argc; i++) {
        const char *val;
        int missing = 0;
        if (cli_is_help(argv[i])) {
            usage(stdout);
            return CLI_OK;
        }
        if ((val = cli_arg_value(argc, argv, &i, "--tf", &missing)) != NULL) {
            tf_spec = val;
        } else if (!missing && ((val = cli_arg_value(argc, argv, &i, "-o", &missing)) != NULL ||
                                (!missing && (val = cli_arg_value(argc, argv, &i, "--output", &missing)) != NULL))) {
            out = val;
        } else if (!missing && (val = cli_arg_value(argc, argv, &i, "--termination", &missing)) != NULL) {
            if (!cli_parse_double(val, &comp.opts.termination) || comp.opts.termination <= 0 ||
                comp.opts.termination > 1)
                return cli_usage_error("export-deep", "bad --termination '%s' (an opacity in (0, 1])", val);
        } else if (missing) {
            return cli_usage_error("export-deep", "%s needs a value", argv[i]);
        } else if (argv[i][0] == '-') {
            return cli_usage_error("export-deep", "unknown option '%s'", argv[i]);
        } else if (path) {
            return cli_usage_error("export-deep", "more than one cache given ('%s')", argv[i]);
        } else {
            path = argv[i];
        }
    }
    if (!path) return cli_usage_error("export-deep", "no cache given (VIEW.vrcc from 'vrc build')");
    if (!tf_spec) return cli_usage_error("export-deep", "no --tf given");
    if (!out) return cli_usage_error("export-deep", "no output given (-o OUT.exr)");
    if (!cli_has_ext(out, ".exr")) return cli_usage_error("export-deep", "output '%s' must end in .exr (a deep EXR image)", out);

    rc = cli_load_tf("export-deep", tf_spec, NULL, &tf);
    if (rc == CLI_OK && (r = vrc_cache_load(&cache, path, NULL)) != VRC_OK) rc = cli_fail("export-deep", "cache", r);
    t0 = cli_now_ms();
    if (rc == CLI_OK && (r = vrc_export_deep_exr(cache, tf, out, &comp.opts)) != VRC_OK)
        rc = cli_fail("export-deep", "deep EXR", r);
    if (rc == CLI_OK) {
        char size[64];
        fprintf(cli_summary_stream(out), "%s: deep EXR, %s, %.1f ms\n", out, cli_output_size(size, sizeof size, out),
                cli_now_ms() - t0);
    }
    vrc_cache_free(cache);
    vrc_tf_free(tf);
    return rc;
}
