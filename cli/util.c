/* cli/util.c - argument parsing and small helpers of the vrc tool. */
#include "cli.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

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
        return 1;
    }
    if ((val = cli_arg_value(argc, argv, i, "--elevation", &missing)) != NULL) {
        if (!cli_parse_double(val, &v->elevation)) return -cli_usage_error(cmd, "bad --elevation '%s'", val);
        return 1;
    }
    if ((val = cli_arg_value(argc, argv, i, "--zoom", &missing)) != NULL) {
        if (!cli_parse_double(val, &v->zoom) || v->zoom <= 0)
            return -cli_usage_error(cmd, "bad --zoom '%s' (a number > 0)", val);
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
    co.width = v->width;
    co.height = v->height;
    return vrc_camera_orbit(out, vol, v->azimuth, v->elevation, v->zoom, &co);
}

int cli_raw_arg(const char *cmd, int argc, char **argv, int *i, cli_raw *r)
{
    const char *val;
    int missing;
    if ((val = cli_arg_value(argc, argv, i, "--dims", &missing)) != NULL) {
        double d[3];
        int a;
        if (!cli_parse_doubles(val, d, 3)) return -cli_usage_error(cmd, "bad --dims '%s' (X,Y,Z)", val);
        for (a = 0; a < 3; a++) {
            if (d[a] < 2 || d[a] > 65536 || d[a] != floor(d[a]))
                return -cli_usage_error(cmd, "bad --dims '%s' (integers >= 2)", val);
            r->dims[a] = (int32_t)d[a];
        }
        return 1;
    }
    if ((val = cli_arg_value(argc, argv, i, "--type", &missing)) != NULL) {
        if (strcmp(val, "u8") == 0) r->type = VRC_VOXEL_U8;
        else if (strcmp(val, "u16") == 0) r->type = VRC_VOXEL_U16;
        else if (strcmp(val, "f32") == 0) r->type = VRC_VOXEL_F32;
        else return -cli_usage_error(cmd, "bad --type '%s' (u8, u16 or f32)", val);
        return 1;
    }
    if ((val = cli_arg_value(argc, argv, i, "--spacing", &missing)) != NULL) {
        if (!cli_parse_doubles(val, r->spacing, 3) || r->spacing[0] <= 0 || r->spacing[1] <= 0 ||
            r->spacing[2] <= 0)
            return -cli_usage_error(cmd, "bad --spacing '%s' (three numbers > 0)", val);
        return 1;
    }
    if (missing) return -cli_usage_error(cmd, "%s needs a value", argv[*i]);
    return 0;
}

int cli_load_raw(const char *cmd, const cli_raw *r, vrc_volume **out)
{
    vrc_volume_desc desc = VRC_VOLUME_DESC_INIT;
    size_t vs = r->type == VRC_VOXEL_U8 ? 1 : r->type == VRC_VOXEL_U16 ? 2 : 4;
    size_t size, got;
    unsigned char *data;
    FILE *f;
    vrc_result rc;
    int a;

    if (!r->dims[0] || !r->type)
        return cli_usage_error(cmd, "a raw volume needs --dims X,Y,Z and --type u8|u16|f32");
    size = (size_t)r->dims[0] * (size_t)r->dims[1] * (size_t)r->dims[2] * vs;
    f = fopen(r->path, "rb");
    if (!f) {
        fprintf(stderr, "vrc %s: cannot open '%s': %s\n", cmd, r->path, strerror(errno));
        return CLI_IO;
    }
    data = (unsigned char *)malloc(size);
    if (!data) {
        fclose(f);
        fprintf(stderr, "vrc %s: out of memory for '%s' (%zu bytes)\n", cmd, r->path, size);
        return CLI_FAILED;
    }
    got = fread(data, 1, size, f);
    if (got != size || fgetc(f) != EOF) {
        fprintf(stderr, "vrc %s: '%s' does not hold %dx%dx%d voxels of %zu bytes (%zu bytes expected)\n", cmd,
                r->path, (int)r->dims[0], (int)r->dims[1], (int)r->dims[2], vs, size);
        fclose(f);
        free(data);
        return CLI_IO;
    }
    fclose(f);
    desc.voxel_type = r->type;
    for (a = 0; a < 3; a++) {
        desc.dims[a] = r->dims[a];
        desc.spacing[a] = r->spacing[a];
    }
    rc = vrc_volume_create(out, data, size, &desc);
    free(data);
    if (rc != VRC_OK) return cli_fail(cmd, r->path, rc);
    return CLI_OK;
}

int cli_parse_tf_points(const char *cmd, const char *spec, vrc_tf **out)
{
    float color[4 * 64], opacity[2 * 64];
    size_t n = 0;
    const char *s = spec;
    vrc_result rc;
    while (*s) {
        char *end;
        double v[5];
        int k;
        if (n == 64) return cli_usage_error(cmd, "TF '%s': more than 64 points", spec);
        for (k = 0; k < 5; k++) {
            errno = 0;
            v[k] = strtod(s, &end);
            if (errno || end == s || !(v[k] >= 0 && v[k] <= 1))
                return cli_usage_error(cmd, "TF '%s': point %zu: expected x:r,g,b,a with numbers in [0, 1]",
                                       spec, n + 1);
            s = end;
            if (k < 4) {
                if (*s != (k == 0 ? ':' : ','))
                    return cli_usage_error(cmd, "TF '%s': point %zu: expected '%c' after %g", spec, n + 1,
                                           k == 0 ? ':' : ',', v[k]);
                s++;
            }
        }
        while (*s == ' ') s++;
        if (*s == ';') s++;
        else if (*s) return cli_usage_error(cmd, "TF '%s': expected ';' between points", spec);
        while (*s == ' ') s++;
        color[4 * n] = (float)v[0];
        color[4 * n + 1] = (float)v[1];
        color[4 * n + 2] = (float)v[2];
        color[4 * n + 3] = (float)v[3];
        opacity[2 * n] = (float)v[0];
        opacity[2 * n + 1] = (float)v[4];
        n++;
    }
    if (n == 0) return cli_usage_error(cmd, "TF '%s' has no points", spec);
    rc = vrc_tf_from_points(out, color, n, opacity, n, 256);
    if (rc != VRC_OK) return cli_fail(cmd, "transfer function", rc);
    return CLI_OK;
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
