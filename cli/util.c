/* cli/util.c - argument parsing and small helpers of the vrc tool. */
#include "cli.h"

#include <ctype.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

int cli_fail(const char *cmd, const char *what, vrc_result rc)
{
    const char *msg = vrc_error_message();
    fprintf(stderr, "vrc %s: %s: %s%s%s\n", cmd, what, vrc_result_string(rc), *msg ? ": " : "", msg);
    return rc == VRC_EIO ? CLI_IO : CLI_FAILED;
}

int cli_usage_error(const char *cmd, const char *fmt, ...)
{
    va_list ap;
    fprintf(stderr, "vrc %s: ", cmd);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fprintf(stderr, "\n(see 'vrc %s --help')\n", cmd);
    return CLI_USAGE;
}

const char *cli_arg_value(int argc, char **argv, int *i, const char *name, int *missing)
{
    const char *a = argv[*i];
    size_t n = strlen(name);
    *missing = 0;
    if (strncmp(a, name, n) != 0) return NULL;
    if (a[n] == '=') return a + n + 1;
    if (a[n] != '\0') return NULL;
    if (*i + 1 >= argc) {
        *missing = 1;
        return NULL;
    }
    (*i)++;
    return argv[*i];
}

int cli_is_flag(const char *arg, const char *name)
{
    return strcmp(arg, name) == 0;
}

int cli_parse_int(const char *s, long lo, long hi, long *out)
{
    char *end;
    long v;
    errno = 0;
    v = strtol(s, &end, 10);
    if (errno || end == s || *end || v < lo || v > hi) return 0;
    *out = v;
    return 1;
}

int cli_parse_double(const char *s, double *out)
{
    char *end;
    double v;
    errno = 0;
    v = strtod(s, &end);
    if (errno || end == s || *end || !isfinite(v)) return 0;
    *out = v;
    return 1;
}

int cli_parse_doubles(const char *s, double *out, int n)
{
    int k;
    for (k = 0; k < n; k++) {
        char *end;
        errno = 0;
        out[k] = strtod(s, &end);
        if (errno || end == s || !isfinite(out[k])) return 0;
        if (k < n - 1) {
            if (*end != ',') return 0;
            s = end + 1;
        } else if (*end) {
            return 0;
        }
    }
    return 1;
}

int cli_parse_u64(const char *s, uint64_t *out)
{
    char *end;
    unsigned long long v;
    uint64_t mul = 1;
    if (!*s || *s == '-' || *s == '+' || isspace((unsigned char)*s)) return 0;
    errno = 0;
    v = strtoull(s, &end, 10);
    if (errno || end == s) return 0;
    if (*end == 'K' || *end == 'k') mul = (uint64_t)1 << 10;
    else if (*end == 'M') mul = (uint64_t)1 << 20;
    else if (*end == 'G') mul = (uint64_t)1 << 30;
    else if (*end == 'T') mul = (uint64_t)1 << 40;
    if (mul != 1) end++;
    if (*end || (uint64_t)v > UINT64_MAX / mul) return 0;
    *out = (uint64_t)v * mul;
    return 1;
}

int cli_parse_size(const char *s, int32_t *w, int32_t *h)
{
    char *end;
    long a, b;
    errno = 0;
    a = strtol(s, &end, 10);
    if (errno || end == s || (*end != 'x' && *end != 'X')) return 0;
    s = end + 1;
    b = strtol(s, &end, 10);
    if (errno || end == s || *end || a < 1 || b < 1 || a > 16384 || b > 16384) return 0;
    *w = (int32_t)a;
    *h = (int32_t)b;
    return 1;
}

void cli_view_defaults(cli_view *v, int32_t w, int32_t h)
{
    v->azimuth = 30;
    v->elevation = 20;
    v->zoom = 1.0;
    v->roll = 0.0;
    v->view = 0;
    v->orbit_given = 0;
    v->projection = VRC_PROJECTION_PERSPECTIVE;
    v->width = w;
    v->height = h;
}

int cli_view_arg(const char *cmd, int argc, char **argv, int *i, cli_view *v)
{
    const char *val;
    int missing;
    if (cli_is_flag(argv[*i], "--ortho")) {
        v->projection = VRC_PROJECTION_ORTHOGRAPHIC;
        return 1;
    }
    if ((val = cli_arg_value(argc, argv, i, "--azimuth", &missing)) != NULL) {
        if (!cli_parse_double(val, &v->azimuth)) return -cli_usage_error(cmd, "bad --azimuth '%s'", val);
        v->orbit_given = 1;
        return v->view ? -cli_usage_error(cmd, "--view and --azimuth/--elevation exclude each other") : 1;
    }
    if ((val = cli_arg_value(argc, argv, i, "--elevation", &missing)) != NULL) {
        if (!cli_parse_double(val, &v->elevation)) return -cli_usage_error(cmd, "bad --elevation '%s'", val);
        v->orbit_given = 1;
        return v->view ? -cli_usage_error(cmd, "--view and --azimuth/--elevation exclude each other") : 1;
    }
    if ((val = cli_arg_value(argc, argv, i, "--view", &missing)) != NULL) {
        if (!(v->view = vrc_view_from_name(val)))
            return -cli_usage_error(cmd, "bad --view '%s' (anterior, posterior, left, right, superior or "
                                    "inferior)", val);
        return v->orbit_given ? -cli_usage_error(cmd, "--view and --azimuth/--elevation exclude each other") : 1;
    }
    if ((val = cli_arg_value(argc, argv, i, "--zoom", &missing)) != NULL) {
        if (!cli_parse_double(val, &v->zoom) || v->zoom <= 0)
            return -cli_usage_error(cmd, "bad --zoom '%s' (a number > 0)", val);
        return 1;
    }
    if ((val = cli_arg_value(argc, argv, i, "--roll", &missing)) != NULL) {
        if (!cli_parse_double(val, &v->roll) || v->roll < -3600 || v->roll > 3600)
            return -cli_usage_error(cmd, "bad --roll '%s' (degrees)", val);
        return 1;
    }
    if ((val = cli_arg_value(argc, argv, i, "--size", &missing)) != NULL) {
        if (!cli_parse_size(val, &v->width, &v->height))
            return -cli_usage_error(cmd, "bad --size '%s' (WxH, e.g. 512x512)", val);
        return 1;
    }
    if (missing) return -cli_usage_error(cmd, "%s needs a value", argv[*i]);
    return 0;
}

vrc_result cli_view_camera(const cli_view *v, const vrc_volume *vol, vrc_camera **out)
{
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    co.projection = v->projection;
    co.roll_degrees = v->roll;
    co.width = v->width;
    co.height = v->height;
    if (v->view) return vrc_camera_view(out, vol, v->view, v->zoom, &co);
    return vrc_camera_orbit(out, vol, v->azimuth, v->elevation, v->zoom, &co);
}

int cli_is_help(const char *arg)
{
    return strcmp(arg, "--help") == 0 || strcmp(arg, "-h") == 0;
}

int cli_has_ext(const char *path, const char *ext)
{
    size_t n = strlen(path), m = strlen(ext), k;
    if (n < m) return 0;
    for (k = 0; k < m; k++)
        if (tolower((unsigned char)path[n - m + k]) != tolower((unsigned char)ext[k])) return 0;
    return 1;
}

/* --- volumes --- */

void cli_volume_defaults(cli_volume_src *s)
{
    s->path = NULL;
    vrc_volume_load_options_init(&s->opts, VRC_VOLUME_LOAD_OPTIONS_VERSION);
}

int cli_volume_arg(const char *cmd, int argc, char **argv, int *i, cli_volume_src *s)
{
    vrc_volume_load_options *o = &s->opts;
    const char *val;
    int missing;
    long n;
    if ((val = cli_arg_value(argc, argv, i, "--dims", &missing)) != NULL) {
        double d[3];
        int a;
        if (!cli_parse_doubles(val, d, 3)) return -cli_usage_error(cmd, "bad --dims '%s' (X,Y,Z)", val);
        for (a = 0; a < 3; a++) {
            if (d[a] < 2 || d[a] > 65536 || d[a] != floor(d[a]))
                return -cli_usage_error(cmd, "bad --dims '%s' (integers >= 2)", val);
            o->raw_dims[a] = (int32_t)d[a];
        }
    } else if ((val = cli_arg_value(argc, argv, i, "--type", &missing)) != NULL) {
        if ((o->raw_type = vrc_file_voxel_type_from_name(val)) == VRC_FILE_VOXEL_NONE)
            return -cli_usage_error(cmd, "bad --type '%s' (u8, i8, u16, i16, u32, i32, f32 or f64)", val);
    } else if ((val = cli_arg_value(argc, argv, i, "--endian", &missing)) != NULL) {
        if (strcmp(val, "little") == 0) o->raw_endian = VRC_ENDIAN_LITTLE;
        else if (strcmp(val, "big") == 0) o->raw_endian = VRC_ENDIAN_BIG;
        else return -cli_usage_error(cmd, "bad --endian '%s' (little or big)", val);
    } else if ((val = cli_arg_value(argc, argv, i, "--header-bytes", &missing)) != NULL) {
        if (!cli_parse_int(val, 0, LONG_MAX, &n)) return -cli_usage_error(cmd, "bad --header-bytes '%s'", val);
        o->raw_header_bytes = (uint64_t)n;
    } else if ((val = cli_arg_value(argc, argv, i, "--max-voxels", &missing)) != NULL) {
        if (!cli_parse_u64(val, &o->max_voxels) || o->max_voxels == 0)
            return -cli_usage_error(cmd, "bad --max-voxels '%s' (a count > 0, or with K, M, G suffix)", val);
    } else if ((val = cli_arg_value(argc, argv, i, "--spacing", &missing)) != NULL) {
        if (!cli_parse_doubles(val, o->spacing, 3) || o->spacing[0] <= 0 || o->spacing[1] <= 0 || o->spacing[2] <= 0)
            return -cli_usage_error(cmd, "bad --spacing '%s' (three numbers > 0)", val);
    } else if ((val = cli_arg_value(argc, argv, i, "--window", &missing)) != NULL) {
        if (strcmp(val, "auto") == 0) {
            /* the 1st and 99th percentiles of the voxel values */
            o->flags |= VRC_VOLUME_LOAD_AUTO_WINDOW;
            o->window[0] = o->window[1] = 0.0;
        } else if (!cli_parse_doubles(val, o->window, 2) || o->window[0] == o->window[1]) {
            return -cli_usage_error(cmd, "bad --window '%s' (LO,HI, two different numbers, or auto)", val);
        } else {
            o->flags &= ~(uint32_t)VRC_VOLUME_LOAD_AUTO_WINDOW;
        }
    } else {
        return missing ? -cli_usage_error(cmd, "%s needs a value", argv[*i]) : 0;
    }
    return 1;
}

int cli_volume_is_raw(const cli_volume_src *s)
{
    return s->opts.raw_type != 0 || s->opts.raw_dims[0] != 0;
}

int cli_load_volume(const char *cmd, const cli_volume_src *s, vrc_volume **out)
{
    vrc_volume_load_options o = s->opts;
    vrc_result rc;
    *out = NULL;
    if (!s->path) return cli_usage_error(cmd, "no volume given");
    if (cli_volume_is_raw(s)) {
        if (!o.raw_type || !o.raw_dims[0])
            return cli_usage_error(cmd, "a raw volume needs both --dims X,Y,Z and --type T");
        o.format = VRC_VOLUME_FORMAT_RAW;
    } else if (cli_has_ext(s->path, ".raw")) {
        return cli_usage_error(cmd, "'%s' is a raw file: give --dims X,Y,Z and --type u8|u16|f32|...", s->path);
    }
    rc = vrc_volume_load(out, s->path, &o);
    if (rc == VRC_OK && *vrc_volume_load_warning()) {
        /* read, but the file got something wrong: say what, one a line */
        const char *w = vrc_volume_load_warning(), *nl;
        while (*w) {
            nl = strchr(w, '\n');
            fprintf(stderr, "vrc %s: warning: %.*s\n", cmd, nl ? (int)(nl - w) : (int)strlen(w), w);
            w = nl ? nl + 1 : w + strlen(w);
        }
    }
    return rc == VRC_OK ? CLI_OK : cli_fail(cmd, "volume", rc);
}

/* --- transfer functions --- */

/* The inline form starts with a number (or a comment) and has an "x:". */
static int looks_inline(const char *s)
{
    while (isspace((unsigned char)*s)) s++;
    return (isdigit((unsigned char)*s) || *s == '.' || *s == '#') && strchr(s, ':') != NULL;
}

int cli_tf_opts_arg(const char *cmd, int argc, char **argv, int *i, cli_tf_opts *o)
{
    const char *val;
    int missing;
    if ((val = cli_arg_value(argc, argv, i, "--tf-name", &missing)) != NULL) {
        if (!*val) return -cli_usage_error(cmd, "--tf-name needs a preset name");
        o->name = val;
        return 1;
    }
    if (missing) return -cli_usage_error(cmd, "%s needs a value", argv[*i]);
    if ((val = cli_arg_value(argc, argv, i, "--tf-range", &missing)) != NULL) {
        if (!cli_parse_doubles(val, o->range, 2) || o->range[0] == o->range[1])
            return -cli_usage_error(cmd, "bad --tf-range '%s' (LO,HI: the voxel values the TF spans)", val);
        o->has_range = 1;
        return 1;
    }
    return missing ? -cli_usage_error(cmd, "%s needs a value", argv[*i]) : 0;
}

/* Load `path`, choosing preset `name` (NULL: the file's first). */
static int load_tf_file(const char *cmd, const char *path, const char *name, vrc_tf **out)
{
    vrc_tf_load_options lo = VRC_TF_LOAD_OPTIONS_INIT;
    vrc_result rc;
    lo.preset = name;
    rc = vrc_tf_load(out, path, &lo);
    return rc == VRC_OK ? CLI_OK : cli_fail(cmd, "TF", rc);
}

/* FILE#NAME when FILE exists (and FILE#NAME does not): a copy of FILE in
 * buf and the NAME, else NULL. */
static const char *split_name(const char *spec, char *buf, size_t size)
{
    const char *hash = strrchr(spec, '#');
    struct stat st;
    size_t n;
    if (!hash || !hash[1] || (size_t)(hash - spec) >= size) return NULL;
    n = (size_t)(hash - spec);
    memcpy(buf, spec, n);
    buf[n] = 0;
    return stat(buf, &st) == 0 ? hash + 1 : NULL;
}

/* Whether spec names one of libvrc's TF presets. */
static int is_preset_name(const char *spec)
{
    size_t k;
    for (k = 0; vrc_tf_preset_name(k); k++)
        if (strcmp(spec, vrc_tf_preset_name(k)) == 0) return 1;
    return 0;
}

static int load_tf_spec(const char *cmd, const char *spec, const char *name, vrc_tf **out)
{
    char file[4096];
    const char *hash_name;
    struct stat st;
    vrc_result rc;
    size_t k;
    if (is_preset_name(spec)) {
        if (name) return cli_usage_error(cmd, "--tf-name '%s' needs a TF file, not the preset '%s'", name, spec);
        rc = vrc_tf_preset(out, spec);
        return rc == VRC_OK ? CLI_OK : cli_fail(cmd, "TF preset", rc);
    }
    if (stat(spec, &st) == 0) return load_tf_file(cmd, spec, name, out);
    if ((hash_name = split_name(spec, file, sizeof file)) != NULL) {
        if (name && strcmp(name, hash_name) != 0)
            return cli_usage_error(cmd, "TF '%s' names preset '%s' but --tf-name says '%s'", spec, hash_name, name);
        return load_tf_file(cmd, file, hash_name, out);
    }
    if (looks_inline(spec)) {
        if (name) return cli_usage_error(cmd, "--tf-name '%s' needs a TF file, not inline points", name);
        rc = vrc_tf_parse(out, spec, strlen(spec), VRC_TF_FORMAT_TEXT, NULL);
        return rc == VRC_OK ? CLI_OK : cli_fail(cmd, "inline TF", rc);
    }
    fprintf(stderr, "vrc %s: TF '%s': no such file, preset (", cmd, spec);
    for (k = 0; vrc_tf_preset_name(k); k++) fprintf(stderr, "%s%s", k ? ", " : "", vrc_tf_preset_name(k));
    fprintf(stderr, ") or inline points 'x:r,g,b,a; ...'\n");
    return CLI_IO;
}

int cli_tf_spec_is_not_file(const char *spec)
{
    struct stat st;
    return is_preset_name(spec) || (stat(spec, &st) != 0 && looks_inline(spec));
}

int cli_load_tf(const char *cmd, const char *spec, const cli_tf_opts *o, vrc_tf **out)
{
    vrc_tf *placed = NULL;
    vrc_result r;
    int rc = load_tf_spec(cmd, spec, o ? o->name : NULL, out);
    if (rc != CLI_OK || !o || !o->has_range) return rc;
    r = vrc_tf_with_domain(&placed, *out, VRC_TF_DOMAIN_VOXEL, o->range);
    vrc_tf_free(*out);
    *out = placed;
    return r == VRC_OK ? CLI_OK : cli_fail(cmd, "--tf-range", r);
}

void cli_volume_value_range(const vrc_volume *vol, double range[2])
{
    int32_t d[3];
    uint32_t type = vrc_volume_voxel_type(vol);
    const void *vox = vrc_volume_voxels(vol);
    uint64_t n, k;
    vrc_volume_dims(vol, d);
    n = (uint64_t)d[0] * (uint64_t)d[1] * (uint64_t)d[2];
    range[0] = range[1] = 0;
    for (k = 0; k < n; k++) {
        double v = type == VRC_VOXEL_U8 ? ((const uint8_t *)vox)[k]
                   : type == VRC_VOXEL_U16 ? ((const uint16_t *)vox)[k] : ((const float *)vox)[k];
        if (k == 0 || v < range[0]) range[0] = v;
        if (k == 0 || v > range[1]) range[1] = v;
    }
}

int cli_default_tf(const char *cmd, const double range[2], vrc_tf **out)
{
    vrc_tf *ramp = NULL;
    vrc_result r = vrc_tf_preset(&ramp, "grayscale");
    double span[2];
    *out = NULL;
    if (r != VRC_OK) return cli_fail(cmd, "default TF", r);
    if (!range) {
        fprintf(stderr, "vrc %s: no --tf: compositing a grey ramp over the cache's window\n", cmd);
        *out = ramp;
        return CLI_OK;
    }
    span[0] = range[0];
    span[1] = range[1] > range[0] ? range[1] : range[0] + 1; /* a constant volume: a ramp above it */
    fprintf(stderr, "vrc %s: no --tf: rendering a grey ramp over the data range %g..%g\n", cmd, span[0], span[1]);
    r = vrc_tf_with_domain(out, ramp, VRC_TF_DOMAIN_VOXEL, span);
    vrc_tf_free(ramp);
    return r == VRC_OK ? CLI_OK : cli_fail(cmd, "default TF", r);
}

void cli_print_tf_landing(const char *label, const vrc_tf *tf, const double *window, uint32_t density_bits)
{
    double range[2], levels = (double)((1u << density_bits) - 1), lo, hi, qlo, qhi;
    uint32_t domain = vrc_tf_domain(tf, range);
    if (domain == VRC_TF_DOMAIN_VOXEL) printf("tf %s: voxel domain %g..%g", label, range[0], range[1]);
    else printf("tf %s: relative domain (spans the window)", label);
    if (!window) {
        printf("; the cache does not record its window\n");
        return;
    }
    printf("; volume window %g..%g (%u bits)", window[0], window[1], (unsigned)density_bits);
    if (domain != VRC_TF_DOMAIN_VOXEL) {
        printf("; covers levels 0..%.0f (100%%)\n", levels);
        return;
    }
    /* the levels whose voxel values lie inside the TF's range */
    lo = (range[0] - window[0]) / (window[1] - window[0]) * levels;
    hi = (range[1] - window[0]) / (window[1] - window[0]) * levels;
    qlo = ceil((lo < hi ? lo : hi) - 1e-9);
    qhi = floor((lo < hi ? hi : lo) + 1e-9);
    if (!(qlo > 0)) qlo = 0; /* also -0 */
    if (qhi > levels) qhi = levels;
    if (qlo > qhi)
        printf("; covers no level (every voxel takes an end value of the TF)\n");
    else
        printf("; covers levels %.0f..%.0f (%.0f%%)\n", qlo, qhi, 100.0 * (qhi - qlo + 1) / (levels + 1));
}

/* --- shading, build and composite flags --- */

static int parse_float_arg(const char *cmd, const char *flag, const char *val, double lo, double hi, float *out)
{
    double d;
    if (!cli_parse_double(val, &d) || d < lo || d > hi)
        return -cli_usage_error(cmd, "bad %s '%s' (a number in [%g, %g])", flag, val, lo, hi);
    *out = (float)d;
    return 1;
}

int cli_shading_arg(const char *cmd, int argc, char **argv, int *i, vrc_shading *sh, int *set)
{
    static const char *const names[] = { "--ambient", "--diffuse", "--specular", "--shininess" };
    float *fields[4];
    const char *val;
    int missing, k;
    fields[0] = &sh->ambient;
    fields[1] = &sh->diffuse;
    fields[2] = &sh->specular;
    fields[3] = &sh->shininess;
    if ((val = cli_arg_value(argc, argv, i, "--light", &missing)) != NULL) {
        if (!cli_parse_doubles(val, sh->light_direction, 3))
            return -cli_usage_error(cmd, "bad --light '%s' (X,Y,Z toward the light; 0,0,0 = headlight)", val);
        *set = 1;
        return 1;
    }
    if (missing) return -cli_usage_error(cmd, "%s needs a value", argv[*i]);
    for (k = 0; k < 4; k++) {
        if ((val = cli_arg_value(argc, argv, i, names[k], &missing)) != NULL) {
            *set = 1;
            return parse_float_arg(cmd, names[k], val, 0, k == 3 ? 1024 : 1, fields[k]);
        }
        if (missing) return -cli_usage_error(cmd, "%s needs a value", argv[*i]);
    }
    return 0;
}

static int threads_arg(const char *cmd, int argc, char **argv, int *i, int32_t *threads)
{
    const char *val;
    int missing;
    long n;
    if ((val = cli_arg_value(argc, argv, i, "--threads", &missing)) == NULL)
        return missing ? -cli_usage_error(cmd, "%s needs a value", argv[*i]) : 0;
    if (!cli_parse_int(val, 0, 256, &n)) return -cli_usage_error(cmd, "bad --threads '%s' (0..256)", val);
    *threads = (int32_t)n;
    return 1;
}

void cli_build_defaults(cli_build *b)
{
    vrc_build_options_init(&b->opts, VRC_BUILD_OPTIONS_VERSION);
    vrc_shading_init(&b->shading, VRC_SHADING_VERSION);
    b->shading_set = 0;
}

/* A jitter seed: decimal digits only, at most 2^32 - 1. */
static int jitter_seed_arg(const char *s, uint32_t *out)
{
    const char *p;
    unsigned long long u;
    for (p = s; *p; p++)
        if (*p < '0' || *p > '9') return 0;
    if (p == s || p - s > 10) return 0;
    u = strtoull(s, NULL, 10);
    if (u > 0xFFFFFFFFull) return 0;
    *out = (uint32_t)u;
    return 1;
}

int cli_build_arg(const char *cmd, int argc, char **argv, int *i, cli_build *b)
{
    vrc_build_options *o = &b->opts;
    const char *val;
    int missing, used;
    long n;
    if ((used = threads_arg(cmd, argc, argv, i, &o->threads)) != 0 ||
        (used = cli_shading_arg(cmd, argc, argv, i, &b->shading, &b->shading_set)) != 0)
        return used;
    if (cli_is_flag(argv[*i], "--lazy")) {
        o->flags |= VRC_BUILD_LAZY_SHADING;
    } else if (cli_is_flag(argv[*i], "--gradient-magnitude")) {
        o->flags |= VRC_BUILD_GRADIENT_MAGNITUDE;
    } else if (cli_is_flag(argv[*i], "--jitter") || strncmp(argv[*i], "--jitter=", 9) == 0) {
        /* --jitter [SEED] or --jitter=SEED; the seed is optional (1) */
        int inline_value = argv[*i][8] == '=';
        const char *seed = inline_value ? argv[*i] + 9 : (*i + 1 < argc ? argv[*i + 1] : NULL);
        o->flags |= VRC_BUILD_JITTER;
        o->jitter_seed = 1;
        if (inline_value && !jitter_seed_arg(seed, &o->jitter_seed))
            return -cli_usage_error(cmd, "bad --jitter seed '%s' (0 .. 4294967295)", seed);
        if (!inline_value && seed && jitter_seed_arg(seed, &o->jitter_seed)) {
            (*i)++;
        } else if (!inline_value && seed && *seed && strspn(seed, "0123456789") == strlen(seed)) {
            /* digits meant as the seed, but too large: not a volume's name */
            return -cli_usage_error(cmd, "bad --jitter seed '%s' (0 .. 4294967295)", seed);
        }
    } else if (cli_is_flag(argv[*i], "--unshaded")) {
        o->storage = VRC_STORAGE_NONE;
    } else if ((val = cli_arg_value(argc, argv, i, "--step", &missing)) != NULL) {
        if (!cli_parse_double(val, &o->step) || o->step < 1.0 / 64)
            return -cli_usage_error(cmd, "bad --step '%s' (a number >= 1/64, in voxels)", val);
    } else if ((val = cli_arg_value(argc, argv, i, "--air", &missing)) != NULL) {
        if (!cli_parse_double(val, &o->air_threshold) || o->air_threshold < 0 || o->air_threshold >= 1)
            return -cli_usage_error(cmd, "bad --air '%s' (a density in [0, 1))", val);
    } else if ((val = cli_arg_value(argc, argv, i, "--storage", &missing)) != NULL) {
        if (strcmp(val, "preshade") == 0) o->storage = VRC_STORAGE_PRESHADE;
        else if (strcmp(val, "cube") == 0) o->storage = VRC_STORAGE_REFLECTION_CUBE;
        else if (strcmp(val, "none") == 0) o->storage = VRC_STORAGE_NONE;
        else return -cli_usage_error(cmd, "bad --storage '%s' (preshade, cube or none)", val);
    } else if ((val = cli_arg_value(argc, argv, i, "--encoding", &missing)) != NULL) {
        if (strcmp(val, "plain") == 0) o->encoding = VRC_ENCODING_PLAIN;
        else if (strcmp(val, "packed") == 0) o->encoding = VRC_ENCODING_PACKED;
        else return -cli_usage_error(cmd, "bad --encoding '%s' (plain or packed)", val);
    } else if ((val = cli_arg_value(argc, argv, i, "--max-bytes", &missing)) != NULL) {
        if (!cli_parse_u64(val, &o->max_bytes) || o->max_bytes == 0)
            return -cli_usage_error(cmd, "bad --max-bytes '%s' (bytes > 0, or with K, M, G suffix)", val);
    } else if ((val = cli_arg_value(argc, argv, i, "--cube-res", &missing)) != NULL) {
        if (!cli_parse_int(val, 2, 128, &n)) return -cli_usage_error(cmd, "bad --cube-res '%s' (2..128)", val);
        o->cube_resolution = (uint32_t)n;
    } else if ((val = cli_arg_value(argc, argv, i, "--density-bits", &missing)) != NULL) {
        if (!cli_parse_int(val, 8, 16, &n) || (n != 8 && n != 12 && n != 16))
            return -cli_usage_error(cmd, "bad --density-bits '%s' (8, 12 or 16)", val);
        o->density_bits = (uint32_t)n;
    } else {
        return missing ? -cli_usage_error(cmd, "%s needs a value", argv[*i]) : 0;
    }
    return 1;
}

/* A bar on stderr, redrawn when the percentage changes. */
static int progress_bar(double fraction, void *payload)
{
    static const char bar[] = "########################################";
    int *last = (int *)payload, pct = (int)(fraction * 100.0 + 0.5);
    if (pct != *last) {
        *last = pct;
        fprintf(stderr, "\rbuilding [%-40.*s] %3d%%", (int)(fraction * 40.0 + 0.5), bar, pct);
        fflush(stderr);
    }
    return 0;
}

int cli_build_cache(const char *cmd, cli_build *b, const vrc_volume *vol, const cli_view *view, vrc_cache **out)
{
    vrc_camera *cam = NULL;
    vrc_result rc;
    int last = -1, bar = isatty(2);
    *out = NULL;
    if ((rc = cli_view_camera(view, vol, &cam)) != VRC_OK) return cli_fail(cmd, "camera", rc);
    b->opts.shading = b->shading_set ? &b->shading : NULL;
    if (bar) {
        b->opts.progress = progress_bar;
        b->opts.progress_payload = &last;
    }
    rc = vrc_cache_build(out, vol, cam, &b->opts);
    b->opts.progress = NULL;
    b->opts.progress_payload = NULL;
    if (bar && last >= 0) fprintf(stderr, "\r%60s\r", "");
    vrc_camera_free(cam);
    if (rc != VRC_OK) return cli_fail(cmd, "cache build", rc);
    vrc_cache_stats st = VRC_CACHE_STATS_INIT;
    if (vrc_cache_get_stats(&st, *out) == VRC_OK && st.samples == 0)
        fprintf(stderr, "vrc %s: note: the cache holds no samples: no ray met a voxel above the air level, so every "
                        "image of it is the background (check --air, --spacing and the view)\n", cmd);
    return CLI_OK;
}

void cli_comp_defaults(cli_comp *c)
{
    vrc_composite_options_init(&c->opts, VRC_COMPOSITE_OPTIONS_VERSION);
    c->tf2_spec = NULL;
    c->mix_given = c->weight_given = 0;
}

int cli_comp_arg(const char *cmd, int argc, char **argv, int *i, cli_comp *c)
{
    vrc_composite_options *o = &c->opts;
    const char *val;
    int missing, used;
    if ((used = threads_arg(cmd, argc, argv, i, &o->threads)) != 0) return used;
    if ((val = cli_arg_value(argc, argv, i, "--tf2", &missing)) != NULL) {
        c->tf2_spec = val;
    } else if ((val = cli_arg_value(argc, argv, i, "--mix", &missing)) != NULL) {
        if (strcmp(val, "post") == 0) o->mix = VRC_MIX_POST;
        else if (strcmp(val, "sum") == 0) o->mix = VRC_MIX_INTERMIX_SUM;
        else if (strcmp(val, "max") == 0) o->mix = VRC_MIX_INTERMIX_MAX;
        else return -cli_usage_error(cmd, "bad --mix '%s' (post, sum or max)", val);
        c->mix_given = 1;
    } else if ((val = cli_arg_value(argc, argv, i, "--mix-weight", &missing)) != NULL) {
        double w;
        if (!cli_parse_double(val, &w) || w <= 0 || w > 1)
            return -cli_usage_error(cmd, "bad --mix-weight '%s' (a number in (0, 1])", val);
        o->mix_weight = (float)w;
        c->weight_given = 1;
    } else if (cli_is_flag(argv[*i], "--pre-integrated")) {
        o->flags |= VRC_COMPOSITE_PRE_INTEGRATED;
    } else if ((val = cli_arg_value(argc, argv, i, "--termination", &missing)) != NULL) {
        if (!cli_parse_double(val, &o->termination) || o->termination <= 0 || o->termination > 1)
            return -cli_usage_error(cmd, "bad --termination '%s' (an opacity in (0, 1])", val);
    } else if ((val = cli_arg_value(argc, argv, i, "--background", &missing)) != NULL) {
        double rgb[3];
        int k;
        if (!cli_parse_doubles(val, rgb, 3) || rgb[0] < 0 || rgb[0] > 1 || rgb[1] < 0 || rgb[1] > 1 || rgb[2] < 0 ||
            rgb[2] > 1)
            return -cli_usage_error(cmd, "bad --background '%s' (R,G,B in [0, 1])", val);
        for (k = 0; k < 3; k++) o->background[k] = (float)rgb[k];
        o->background[3] = 1.0f;
    } else {
        return missing ? -cli_usage_error(cmd, "%s needs a value", argv[*i]) : 0;
    }
    return 1;
}

int cli_comp_finish(const char *cmd, cli_comp *c, vrc_tf **tf2)
{
    int rc;
    *tf2 = NULL;
    if (c->mix_given && !c->tf2_spec) return cli_usage_error(cmd, "--mix needs a second TF (--tf2)");
    if (c->tf2_spec && !c->mix_given) c->opts.mix = VRC_MIX_POST;
    if (c->weight_given && c->opts.mix != VRC_MIX_POST)
        return cli_usage_error(cmd, "--mix-weight applies to --mix post only");
    if (!c->tf2_spec) return CLI_OK;
    if ((rc = cli_load_tf(cmd, c->tf2_spec, NULL, tf2)) != CLI_OK) return rc;
    c->opts.tf2 = *tf2;
    return CLI_OK;
}

/* --- outputs --- */

int cli_outputs_arg(const char *cmd, int argc, char **argv, int *i, cli_outputs *o)
{
    const char *val;
    int missing, is_tf = 1, used;
    if ((used = cli_tf_opts_arg(cmd, argc, argv, i, &o->tf_opts)) != 0) return used;
    if ((used = cli_gradient_arg(cmd, argc, argv, i, o)) != 0) return used;
    if ((val = cli_arg_value(argc, argv, i, "--tf", &missing)) == NULL && !missing) {
        is_tf = 0;
        if ((val = cli_arg_value(argc, argv, i, "-o", &missing)) == NULL && !missing)
            val = cli_arg_value(argc, argv, i, "--output", &missing);
    }
    if (!val) return missing ? -cli_usage_error(cmd, "%s needs a value", argv[*i]) : 0;
    if ((is_tf ? o->n_tf : o->n_out) == CLI_MAX_OUTPUTS)
        return -cli_usage_error(cmd, "more than %d %s given", CLI_MAX_OUTPUTS, is_tf ? "--tf" : "-o");
    if (is_tf) o->tf[o->n_tf++] = val;
    else o->out[o->n_out++] = val;
    return 1;
}

void cli_outputs_init(cli_outputs *o)
{
    memset(o, 0, sizeof *o);
}

int cli_outputs_load(const char *cmd, cli_outputs *o)
{
    int k, rc = CLI_OK;
    if (o->n_out == 0) return cli_usage_error(cmd, "no output given (-o OUT.png or OUT.exr)");
    if (o->n_tf == 0 && o->n_out == 1) {
        o->default_tf = 1;
        o->tf[0] = "grey ramp (default)";
        o->n_tf = 1;
    }
    if (o->n_tf != o->n_out)
        return cli_usage_error(cmd, "%d --tf but %d -o: give one output per TF, in the same order", o->n_tf, o->n_out);
    for (k = 0; k < o->n_out; k++)
        if (!cli_has_ext(o->out[k], ".png") && !cli_has_ext(o->out[k], ".exr"))
            return cli_usage_error(cmd, "output '%s' must end in .png or .exr", o->out[k]);
    if (o->default_tf && (o->tf_opts.name || o->tf_opts.has_range))
        return cli_usage_error(cmd, "--tf-name and --tf-range need a --tf");
    for (k = o->default_tf; k < o->n_tf && rc == CLI_OK; k++) rc = cli_load_tf(cmd, o->tf[k], &o->tf_opts, &o->tfs[k]);
    if (rc == CLI_OK) rc = cli_gradient_load(cmd, o);
    return rc;
}

void cli_outputs_print_landing(const cli_outputs *o, const double *window, uint32_t density_bits)
{
    int k;
    for (k = 0; k < o->n_tf; k++)
        if (o->tfs[k]) cli_print_tf_landing(o->tf[k], o->tfs[k], window, density_bits);
}

void cli_outputs_free(cli_outputs *o)
{
    int k;
    for (k = 0; k < CLI_MAX_OUTPUTS; k++) {
        vrc_tf_free(o->tfs[k]);
        o->tfs[k] = NULL;
    }
    vrc_tf2d_free(o->tf2d);
    o->tf2d = NULL;
}

int cli_composite_outputs(const char *cmd, const vrc_cache *cache, const cli_outputs *o,
                          const vrc_composite_options *co)
{
    static const char *const mixes[] = { "", ", mixed with --tf2 (post)", ", mixed with --tf2 (sum)",
                                         ", mixed with --tf2 (max)" };
    vrc_image *img = NULL;
    vrc_result r;
    int k, rc = CLI_OK;
    if (o->tf2d) return cli_gradient_composite(cmd, cache, o, co);
    if ((r = vrc_image_create(&img, vrc_cache_width(cache), vrc_cache_height(cache))) != VRC_OK)
        return cli_fail(cmd, "image", r);
    for (k = 0; k < o->n_tf && rc == CLI_OK; k++) {
        double t0 = cli_now_ms(), ms;
        if ((r = vrc_composite(img, cache, o->tfs[k], co)) != VRC_OK) {
            rc = cli_fail(cmd, "composite", r);
            break;
        }
        ms = cli_now_ms() - t0;
        if ((rc = cli_write_image(cmd, img, o->out[k])) == CLI_OK)
            fprintf(cli_summary_stream(o->out[k]), "%s: composite %.2f ms (TF %s%s)\n", o->out[k], ms, o->tf[k], co->mix <= 3 ? mixes[co->mix] : "");
    }
    vrc_image_free(img);
    return rc;
}

int cli_write_image(const char *cmd, const vrc_image *img, const char *path)
{
    vrc_result r;
    if (cli_has_ext(path, ".png")) r = vrc_image_write_png(img, path, NULL);
    else if (cli_has_ext(path, ".exr")) r = vrc_image_write_exr(img, path, NULL);
    else return cli_usage_error(cmd, "output '%s' must end in .png or .exr", path);
    return r == VRC_OK ? CLI_OK : cli_fail(cmd, "writing image", r);
}

const char *cli_storage_name(uint32_t storage)
{
    switch (storage) {
    case VRC_STORAGE_PRESHADE: return "preshade";
    case VRC_STORAGE_REFLECTION_CUBE: return "cube";
    case VRC_STORAGE_NONE: return "none";
    default: return "unknown";
    }
}

const char *cli_encoding_name(uint32_t encoding)
{
    return encoding == VRC_ENCODING_PLAIN ? "plain" : encoding == VRC_ENCODING_PACKED ? "packed" : "unknown";
}

long long cli_file_size(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 ? (long long)st.st_size : -1;
}

FILE *cli_open_regular(const char *path, int *not_regular, long long *size)
{
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC), err;
    struct stat st;
    FILE *f;
    *not_regular = 0;
    if (fd < 0) return NULL;
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        *not_regular = 1;
        close(fd);
        return NULL;
    }
    if (fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) & ~O_NONBLOCK) != 0 || !(f = fdopen(fd, "rb"))) {
        err = errno;
        close(fd);
        errno = err;
        return NULL;
    }
    if (size) *size = (long long)st.st_size;
    return f;
}

FILE *cli_summary_stream(const char *out)
{
    struct stat o, so;
    if (stat(out, &o) == 0 && fstat(STDOUT_FILENO, &so) == 0 && o.st_dev == so.st_dev && o.st_ino == so.st_ino)
        return stderr;
    return stdout;
}

const char *cli_output_size(char *buf, size_t n, const char *out)
{
    struct stat st;
    if (stat(out, &st) != 0) snprintf(buf, n, "file size unknown");
    else if (S_ISREG(st.st_mode)) snprintf(buf, n, "file %lld bytes", (long long)st.st_size);
    else snprintf(buf, n, "written to %s", S_ISFIFO(st.st_mode) ? "a pipe" : S_ISCHR(st.st_mode) ? "a character device"
                                                                                             : "a special file");
    return buf;
}

double cli_now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec * 1e-6;
}

int cli_mkdir(const char *path)
{
    struct stat st;
    if (stat(path, &st) == 0) return S_ISDIR(st.st_mode) ? 0 : -1;
    return mkdir(path, 0777);
}
