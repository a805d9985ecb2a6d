/* cli/cmd_info.c - `vrc info FILE`: what a volume, cache or TF file holds. */
#include "cli.h"

#include <errno.h>
#include <string.h>
#include <sys/stat.h>

static void usage(FILE *f)
{
    fprintf(f, "usage: vrc info FILE [--dims X,Y,Z --type T [--endian little|big] [--header-bytes N]]\n"
               "                     [--spacing SX,SY,SZ] [--window LO,HI|auto] [--bins N]\n"
               "       vrc info TF [--tf-name NAME] [--tf-range LO,HI] [--volume VOLUME [volume flags]]\n\n"
               "Describes FILE, found by its extension and content:\n"
               "  a volume (.nrrd .nhdr .mhd .mha, or raw with --dims and --type): dims, voxel type,\n"
               "    spacing, orientation (space, index-to-world matrix, origin), window, min and max,\n"
               "    the 1st/50th/99th percentiles and a histogram of the voxel values (--bins N, 16);\n"
               "  a cache (.vrcc, from 'vrc build'): image size, storage, encoding, samples, bytes;\n"
               "  a transfer function (.json .vp .tfi .itf .xml .txt ..., FILE#NAME for one preset of\n"
               "    several), or a TF as --tf takes it (a preset: grayscale, skin, bone, cool-warm, hot,\n"
               "    rainbow; inline points 'x:r,g,b,a; ...'): entries, its domain and opacity curve;\n"
               "    with --volume, how it lands on that volume's window (the levels it covers).\n");
}

enum { KIND_NONE, KIND_VOLUME, KIND_CACHE, KIND_TF };

/* The kind by extension, else by the first bytes. */
static int detect(const char *path, const unsigned char *head, size_t n)
{
    static const unsigned char cache_magic[8] = { 0x89, 'V', 'R', 'C', '\r', '\n', 0x1a, '\n' };
    static const char *const vol_ext[] = { ".nrrd", ".nhdr", ".mhd", ".mha", ".raw" };
    static const char *const tf_ext[] = { ".json", ".vp", ".tfi", ".itf", ".xml", ".tf", ".txt" };
    size_t k;
    if (n >= 8 && memcmp(head, cache_magic, 8) == 0) return KIND_CACHE;
    if (cli_has_ext(path, ".vrcc")) return KIND_CACHE;
    for (k = 0; k < sizeof vol_ext / sizeof vol_ext[0]; k++)
        if (cli_has_ext(path, vol_ext[k])) return KIND_VOLUME;
    for (k = 0; k < sizeof tf_ext / sizeof tf_ext[0]; k++)
        if (cli_has_ext(path, tf_ext[k])) return KIND_TF;
    if (n >= 4 && memcmp(head, "NRRD", 4) == 0) return KIND_VOLUME;
    if ((n >= 5 && memcmp(head, "NDims", 5) == 0) || (n >= 10 && memcmp(head, "ObjectType", 10) == 0))
        return KIND_VOLUME;
    for (k = 0; k < n && strchr(" \t\r\n", head[k]); k++) {}
    if (k < n && (strchr("{[<#.-+", head[k]) || (head[k] >= '0' && head[k] <= '9'))) return KIND_TF;
    return KIND_NONE;
}

static void print_bar(double share)
{
    static const char bar[] = "########################################";
    printf("%-40.*s", (int)(share * 40.0 + 0.5), bar);
}

#define MAX_BINS 256

static int info_volume(const cli_volume_src *src, int nbins)
{
    static const char *const types[] = { "?", "u8", "u16", "f32" };
    static const double fractions[3] = { 0.01, 0.5, 0.99 };
    vrc_volume *vol = NULL;
    vrc_volume_geometry g = VRC_VOLUME_GEOMETRY_INIT;
    int32_t d[3];
    double sp[3], win[2], lo = 0, hi = 0, span, width, pct[3], center[3];
    uint64_t bins[MAX_BINS] = { 0 }, near_zero = 0, n, k;
    uint32_t type;
    const void *vox;
    int rc = cli_load_volume("info", src, &vol), b;
    vrc_result r;
    if (rc != CLI_OK) return rc;
    vrc_volume_dims(vol, d);
    vrc_volume_spacing(vol, sp);
    vrc_volume_window(vol, win);
    type = vrc_volume_voxel_type(vol);
    vox = vrc_volume_voxels(vol);
    n = (uint64_t)d[0] * (uint64_t)d[1] * (uint64_t)d[2];
    span = win[1] - win[0];
    for (k = 0; k < n; k++) {
        double v = type == VRC_VOXEL_U8 ? ((const uint8_t *)vox)[k]
                   : type == VRC_VOXEL_U16 ? ((const uint16_t *)vox)[k] : ((const float *)vox)[k];
        double dens = (v - win[0]) / span;
        if (k == 0 || v < lo) lo = v;
        if (k == 0 || v > hi) hi = v;
        if (dens < 0.02) near_zero++;
    }
    /* the histogram in voxel values, over min .. max */
    width = hi > lo ? (hi - lo) / nbins : 1.0;
    for (k = 0; k < n; k++) {
        double v = type == VRC_VOXEL_U8 ? ((const uint8_t *)vox)[k]
                   : type == VRC_VOXEL_U16 ? ((const uint16_t *)vox)[k] : ((const float *)vox)[k];
        b = (int)((v - lo) / width);
        bins[b >= nbins ? nbins - 1 : b < 0 ? 0 : b]++;
    }
    if ((r = vrc_volume_percentiles(vol, fractions, 3, pct)) != VRC_OK || (r = vrc_volume_get_geometry(vol, &g)) != VRC_OK) {
        vrc_volume_free(vol);
        return cli_fail("info", "volume", r);
    }
    vrc_volume_center(vol, center);
    printf("%s: volume\n", src->path);
    printf("  dims      %d x %d x %d (%llu voxels)\n", (int)d[0], (int)d[1], (int)d[2], (unsigned long long)n);
    printf("  type      %s", types[type <= 3 ? type : 0]);
    if (src->opts.raw_type && strcmp(vrc_file_voxel_type_name(src->opts.raw_type), types[type <= 3 ? type : 0]) != 0)
        printf(" (converted from the file's %s)", vrc_file_voxel_type_name(src->opts.raw_type));
    printf("\n");
    printf("  spacing   %g, %g, %g\n", sp[0], sp[1], sp[2]);
    printf("  space     %s; voxel (x, y, z) at origin + x*(%g, %g, %g) + y*(%g, %g, %g) + z*(%g, %g, %g)\n",
           vrc_space_name(g.space), g.directions[0], g.directions[1], g.directions[2], g.directions[3],
           g.directions[4], g.directions[5], g.directions[6], g.directions[7], g.directions[8]);
    printf("  origin    %g, %g, %g (voxel 0, 0, 0); box centre %g, %g, %g\n", g.origin[0], g.origin[1],
           g.origin[2], center[0], center[1], center[2]);
    printf("  window    %g .. %g (voxel values mapped to densities 0 .. 1)\n", win[0], win[1]);
    printf("  values    min %g, max %g\n", lo, hi);
    printf("  percentiles  1st %g, 50th %g, 99th %g (voxel values)\n", pct[0], pct[1], pct[2]);
    printf("  near zero %.1f%% of voxels (density < 0.02)\n", 100.0 * (double)near_zero / (double)n);
    printf("  histogram of voxel values (%d bins of %g):\n", nbins, width);
    for (b = 0; b < nbins; b++) {
        double share = (double)bins[b] / (double)n;
        printf("    %12.6g .. %-12.6g |", lo + b * width, lo + (b + 1) * width);
        print_bar(share);
        printf("| %5.1f%%\n", 100.0 * share);
    }
    vrc_volume_free(vol);
    return CLI_OK;
}

static int info_cache(const char *path)
{
    vrc_cache *cache = NULL;
    vrc_cache_stats st = VRC_CACHE_STATS_INIT;
    vrc_result r = vrc_cache_load(&cache, path, NULL);
    long long size = cli_file_size(path);
    if (r == VRC_OK) r = vrc_cache_get_stats(&st, cache);
    if (r != VRC_OK) {
        vrc_cache_free(cache);
        return cli_fail("info", "cache", r);
    }
    printf("%s: ray-sample cache, %lld bytes\n", path, size);
    printf("  image     %d x %d (%llu rays)\n", (int)st.width, (int)st.height, (unsigned long long)st.rays);
    printf("  storage   %s", cli_storage_name(st.storage));
    if (st.storage == VRC_STORAGE_REFLECTION_CUBE) printf(" (%u texels per cube edge)", (unsigned)st.cube_resolution);
    printf("%s\n", st.flags & VRC_BUILD_LAZY_SHADING ? ", lazy shading" : "");
    printf("  encoding  %s\n", cli_encoding_name(st.encoding));
    printf("  step      %g voxel", st.step);
    if (st.flags & VRC_BUILD_JITTER) printf(", jittered (seed %u)", (unsigned)vrc_cache_jitter_seed(cache));
    printf("\n");
    printf("  density   %u bits (%lu levels), window %g .. %g (the voxel values of densities 0 and 1)\n",
           (unsigned)st.density_bits, 1ul << st.density_bits, st.window[0], st.window[1]);
    printf("  samples   %llu in %llu runs (%.1f per ray)\n", (unsigned long long)st.samples,
           (unsigned long long)st.runs, st.rays ? (double)st.samples / (double)st.rays : 0.0);
    printf("  memory    %llu bytes, %.2f bytes/sample\n", (unsigned long long)st.bytes, st.bytes_per_sample);
    printf("  built in  %.1f ms\n", st.build_ms);
    vrc_cache_free(cache);
    return CLI_OK;
}

static int info_tf(const char *path, const cli_tf_opts *to, const cli_volume_src *vsrc)
{
    enum { COLS = 64, ROWS = 6 };
    vrc_tf *tf = NULL;
    const float *t;
    size_t n, k, first = 0, last = 0;
    float amax = 0, col[COLS];
    double range[2];
    int c, row, any = 0, rc = cli_load_tf("info", path, to, &tf), voxel;
    if (rc != CLI_OK) return rc;
    n = vrc_tf_entries(tf);
    t = vrc_tf_table(tf);
    voxel = vrc_tf_domain(tf, range) == VRC_TF_DOMAIN_VOXEL;
    for (k = 0; k < n; k++) {
        if (t[4 * k + 3] > amax) amax = t[4 * k + 3];
        if (t[4 * k + 3] > 0) {
            if (!any) first = k;
            last = k;
            any = 1;
        }
    }
    for (c = 0; c < COLS; c++) { /* the largest opacity in each column's entries */
        size_t k0 = (size_t)c * n / COLS, k1 = (size_t)(c + 1) * n / COLS;
        col[c] = 0;
        for (k = k0; k < k1 || k == k0; k++)
            if (t[4 * k + 3] > col[c]) col[c] = t[4 * k + 3];
    }
    printf("%s: transfer function, %zu entries\n", path, n);
    if (voxel) printf("  domain    voxel values %g .. %g\n", range[0], range[1]);
    else printf("  domain    relative: spans the volume's window (densities 0 .. 1)\n");
    /* positions in the domain's units: voxel values or densities */
#define AT(i) (range[0] + (double)(i) / (double)(n - 1) * (range[1] - range[0]))
    if (any)
        printf("  opacity   max %.3f; above 0 for %s %g .. %g\n", amax, voxel ? "voxel values" : "densities",
               AT(first), AT(last));
    else
        printf("  opacity   0 everywhere (fully transparent)\n");
    printf("  colour    at %g: %.2f,%.2f,%.2f  %g: %.2f,%.2f,%.2f  %g: %.2f,%.2f,%.2f\n", AT(0), t[0], t[1], t[2],
           AT(n / 2), t[4 * (n / 2)], t[4 * (n / 2) + 1], t[4 * (n / 2) + 2], AT(n - 1), t[4 * (n - 1)],
           t[4 * (n - 1) + 1], t[4 * (n - 1) + 2]);
    printf("  opacity over %s %g .. %g (top = 1):\n", voxel ? "voxel values" : "densities", range[0], range[1]);
#undef AT
    for (row = ROWS; row >= 1; row--) {
        printf("    |");
        for (c = 0; c < COLS; c++) /* '.': above 0 but below the lowest row */
            putchar(col[c] * ROWS >= row - 0.5f ? '#' : row == 1 && col[c] > 0 ? '.' : ' ');
        printf("|\n");
    }
    printf("     %-*g%g\n", COLS, range[0], range[1]);
    if (vsrc->path) {
        vrc_volume *vol = NULL;
        double window[2];
        if ((rc = cli_load_volume("info", vsrc, &vol)) == CLI_OK) {
            vrc_volume_window(vol, window);
            cli_print_tf_landing(path, tf, window, vrc_volume_default_density_bits(vol));
        }
        vrc_volume_free(vol);
    }
    vrc_tf_free(tf);
    return rc;
}

int cli_info(int argc, char **argv)
{
    cli_volume_src src, tf_vol;
    cli_tf_opts to;
    const char *val;
    unsigned char head[64];
    char file[4096];
    size_t n;
    int not_regular;
    FILE *f;
    int i, kind, nbins = 16;

    cli_volume_defaults(&src);
    cli_volume_defaults(&tf_vol);
    memset(&to, 0, sizeof to);
    for (i = 1; i < argc; i++) {
        int used, missing;
        if (cli_is_help(argv[i])) {
            usage(stdout);
            return CLI_OK;
        }
        if ((val = cli_arg_value(argc, argv, &i, "--volume", &missing)) != NULL) {
            tf_vol.path = val;
        } else if (missing) {
            return cli_usage_error("info", "--volume needs a value");
        } else if ((used = cli_tf_opts_arg("info", argc, argv, &i, &to)) != 0) {
            if (used < 0) return CLI_USAGE;
        } else if ((used = cli_volume_arg("info", argc, argv, &i, &src)) != 0) {
            if (used < 0) return CLI_USAGE;
        } else if ((val = cli_arg_value(argc, argv, &i, "--bins", &missing)) != NULL || missing) {
            long nb;
            if (missing) return cli_usage_error("info", "--bins needs a value");
            if (!cli_parse_int(val, 1, MAX_BINS, &nb))
                return cli_usage_error("info", "bad --bins '%s' (1 .. %d)", val, MAX_BINS);
            nbins = (int)nb;
        } else if (argv[i][0] == '-') {
            return cli_usage_error("info", "unknown option '%s'", argv[i]);
        } else if (src.path) {
            return cli_usage_error("info", "more than one file given ('%s')", argv[i]);
        } else {
            src.path = argv[i];
        }
    }
    if (!src.path) return cli_usage_error("info", "no file given");
    if (tf_vol.path || to.name || to.has_range) {
        /* a TF on a volume: the volume flags describe --volume */
        tf_vol.opts = src.opts;
        return info_tf(src.path, &to, &tf_vol);
    }
    if (cli_volume_is_raw(&src)) return info_volume(&src, nbins);
    if (cli_file_size(src.path) < 0 && strrchr(src.path, '#')) {
        /* FILE#NAME: one preset of a TF collection */
        size_t n = (size_t)(strrchr(src.path, '#') - src.path);
        if (n < sizeof file) {
            memcpy(file, src.path, n);
            file[n] = 0;
            if (cli_file_size(file) >= 0) return info_tf(src.path, &to, &tf_vol);
        }
    }
    /* a preset or inline points, as --tf takes them */
    if (cli_tf_spec_is_not_file(src.path)) return info_tf(src.path, &to, &tf_vol);
    /* only regular files are sniffed: a FIFO would block fopen for ever */
    if (!(f = cli_open_regular(src.path, &not_regular, NULL))) {
        if (not_regular) fprintf(stderr, "vrc info: '%s' is not a regular file\n", src.path);
        else fprintf(stderr, "vrc info: cannot open '%s': %s\n", src.path, strerror(errno));
        return CLI_IO;
    }
    n = fread(head, 1, sizeof head, f);
    fclose(f);
    kind = detect(src.path, head, n);
    if (kind == KIND_VOLUME) return info_volume(&src, nbins);
    if (kind == KIND_CACHE) return info_cache(src.path);
    if (kind == KIND_TF) return info_tf(src.path, &to, &tf_vol);
    fprintf(stderr, "vrc info: '%s' is %s, not a volume, cache or transfer-function file\n", src.path,
            n >= 8 && memcmp(head, "\x89PNG\r\n\x1a\n", 8) == 0 ? "a PNG image"
            : n >= 4 && memcmp(head, "\x76\x2f\x31\x01", 4) == 0 ? "an OpenEXR image"
            : "of an unknown kind");
    return CLI_FAILED;
}
