/* tests/tools/volume_dump.c - load a volume (or a transfer function) with
 * vrc and print what vrc made of it, for tests that check vrc's readers
 * against independent writers (tests/python/test_readers_independent.py).
 *
 *   volume_dump [--raw TYPE X Y Z] [--big] [--offset N] [--spacing SX SY SZ]
 *               [--window LO HI] [--out PATH] FILE
 *       prints "dims", "type" (u8, u16 or f32), "spacing", "window",
 *       "min", "max", "sum", "space", "directions" (column after column),
 *       "origin" lines, and "warning" lines if the load warned; --out writes the voxels as vrc holds
 *       them (native type, host byte order) to PATH.
 *   volume_dump --tf [--entries N] [--range LO HI] [--preset NAME] FILE
 *       prints "entries N", then one "r g b a" line per entry.
 *
 * On failure prints "error: <code name>: <message>" to stderr and exits 2. */
#include "vrc.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int fail(vrc_result rc)
{
    fprintf(stderr, "error: %s: %s\n", vrc_result_string(rc), vrc_error_message());
    return 2;
}

static int usage(void)
{
    fprintf(stderr, "usage: volume_dump [--raw TYPE X Y Z] [--big] [--offset N] [--spacing SX SY SZ]\n"
                    "                   [--window LO HI] [--out PATH] FILE\n"
                    "       volume_dump --tf [--entries N] [--range LO HI] [--preset NAME] FILE\n");
    return 1;
}

static int dump_tf(const char *path, const vrc_tf_load_options *o)
{
    vrc_tf *tf = NULL;
    vrc_result rc = vrc_tf_load(&tf, path, o);
    size_t i, n;
    const float *t;
    if (rc != VRC_OK) return fail(rc);
    n = vrc_tf_entries(tf);
    t = vrc_tf_table(tf);
    printf("entries %zu\n", n);
    for (i = 0; i < n; i++)
        printf("%.9g %.9g %.9g %.9g\n", t[4 * i], t[4 * i + 1], t[4 * i + 2], t[4 * i + 3]);
    vrc_tf_free(tf);
    return 0;
}

int main(int argc, char **argv)
{
    vrc_volume_load_options o = VRC_VOLUME_LOAD_OPTIONS_INIT;
    vrc_tf_load_options to = VRC_TF_LOAD_OPTIONS_INIT;
    const char *out_path = NULL, *path = NULL;
    int i, tf = 0;
    vrc_volume *v = NULL;
    vrc_result rc;
    int32_t dims[3];
    double sp[3], w[2], mn = 0, mx = 0, sum = 0;
    size_t count, k, vs;
    uint32_t type;
    const void *vox;

    for (i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--raw") && i + 4 < argc) {
            o.raw_type = vrc_file_voxel_type_from_name(argv[++i]);
            if (!o.raw_type) return usage();
            o.raw_dims[0] = atoi(argv[++i]);
            o.raw_dims[1] = atoi(argv[++i]);
            o.raw_dims[2] = atoi(argv[++i]);
            o.format = VRC_VOLUME_FORMAT_RAW;
        } else if (!strcmp(a, "--big")) {
            o.raw_endian = VRC_ENDIAN_BIG;
        } else if (!strcmp(a, "--offset") && i + 1 < argc) {
            o.raw_header_bytes = strtoull(argv[++i], NULL, 10);
        } else if (!strcmp(a, "--spacing") && i + 3 < argc) {
            o.spacing[0] = atof(argv[++i]);
            o.spacing[1] = atof(argv[++i]);
            o.spacing[2] = atof(argv[++i]);
        } else if (!strcmp(a, "--window") && i + 2 < argc) {
            o.window[0] = atof(argv[++i]);
            o.window[1] = atof(argv[++i]);
        } else if (!strcmp(a, "--out") && i + 1 < argc) {
            out_path = argv[++i];
        } else if (!strcmp(a, "--tf")) {
            tf = 1;
        } else if (!strcmp(a, "--entries") && i + 1 < argc) {
            to.entries = (uint32_t)atoi(argv[++i]);
        } else if (!strcmp(a, "--range") && i + 2 < argc) {
            to.range[0] = atof(argv[++i]);
            to.range[1] = atof(argv[++i]);
        } else if (!strcmp(a, "--preset") && i + 1 < argc) {
            to.preset = argv[++i];
        } else if (a[0] == '-' || path) {
            return usage();
        } else {
            path = a;
        }
    }
    if (!path) return usage();
    if (tf) return dump_tf(path, &to);

    rc = vrc_volume_load(&v, path, &o);
    if (rc != VRC_OK) return fail(rc);
    vrc_volume_dims(v, dims);
    vrc_volume_spacing(v, sp);
    vrc_volume_window(v, w);
    type = vrc_volume_voxel_type(v);
    vox = vrc_volume_voxels(v);
    count = (size_t)dims[0] * (size_t)dims[1] * (size_t)dims[2];
    vs = type == VRC_VOXEL_U8 ? 1 : type == VRC_VOXEL_U16 ? 2 : 4;
    for (k = 0; k < count; k++) {
        double x = type == VRC_VOXEL_U8 ? ((const uint8_t *)vox)[k]
                   : type == VRC_VOXEL_U16 ? ((const uint16_t *)vox)[k] : ((const float *)vox)[k];
        if (k == 0 || x < mn) mn = x;
        if (k == 0 || x > mx) mx = x;
        sum += x;
    }
    printf("dims %d %d %d\n", (int)dims[0], (int)dims[1], (int)dims[2]);
    printf("type %s\n", type == VRC_VOXEL_U8 ? "u8" : type == VRC_VOXEL_U16 ? "u16" : "f32");
    printf("spacing %.17g %.17g %.17g\n", sp[0], sp[1], sp[2]);
    printf("window %.17g %.17g\n", w[0], w[1]);
    printf("min %.17g\nmax %.17g\nsum %.17g\n", mn, mx, sum);
    {
        vrc_volume_geometry g = VRC_VOLUME_GEOMETRY_INIT;
        const char *warning = vrc_volume_load_warning(), *nl;
        if (vrc_volume_get_geometry(v, &g) != VRC_OK) return fail(VRC_EINTERNAL);
        printf("space %s\ndirections", vrc_space_name(g.space));
        for (k = 0; k < 9; k++) printf(" %.17g", g.directions[k]);
        printf("\norigin %.17g %.17g %.17g\n", g.origin[0], g.origin[1], g.origin[2]);
        for (; *warning; warning = nl ? nl + 1 : warning + strlen(warning)) {
            nl = strchr(warning, '\n');
            printf("warning %.*s\n", nl ? (int)(nl - warning) : (int)strlen(warning), warning);
        }
    }
    if (out_path) {
        FILE *f = fopen(out_path, "wb");
        if (!f || fwrite(vox, vs, count, f) != count || fclose(f) != 0) {
            fprintf(stderr, "error: cannot write %s\n", out_path);
            vrc_volume_free(v);
            return 2;
        }
    }
    vrc_volume_free(v);
    return 0;
}
