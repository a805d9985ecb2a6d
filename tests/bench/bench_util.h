/* tests/bench/bench_util.h - what the benchmark programs share: a clock,
 * a comparison for qsort of times, the CT head of ../shared/data, and the
 * RMS difference of two images. Header-only, like tests/check.h. */
#ifndef VRC_BENCH_UTIL_H
#define VRC_BENCH_UTIL_H

#include "vrc.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static inline double now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec / 1e6;
}

/* qsort's comparison of doubles, ascending (for medians). */
static inline int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* The CT head of DIR (cthead_256x256x99_uint8.raw, spacing 1, 1, 2) into
 * *out: 1 when loaded, 0 when the file is absent (its path in path[]),
 * -1 when it cannot be read or made into a volume. */
static inline int bench_ct_head(const char *dir, vrc_volume **out, char path[4096])
{
    const size_t n = (size_t)256 * 256 * 99;
    vrc_volume_desc d = VRC_VOLUME_DESC_INIT;
    unsigned char *voxels;
    FILE *f;
    int ok;
    *out = NULL;
    snprintf(path, 4096, "%s/cthead_256x256x99_uint8.raw", dir ? dir : ".");
    f = fopen(path, "rb");
    if (!f) return 0;
    voxels = (unsigned char *)malloc(n);
    ok = voxels && fread(voxels, 1, n, f) == n;
    fclose(f);
    d.voxel_type = VRC_VOXEL_U8;
    d.dims[0] = d.dims[1] = 256;
    d.dims[2] = 99;
    d.spacing[0] = d.spacing[1] = 1.0;
    d.spacing[2] = 2.0;
    if (ok && vrc_volume_create(out, voxels, n, &d) != VRC_OK) ok = 0;
    free(voxels);
    return ok ? 1 : -1;
}

/* The CT head, or when it is absent or unreadable a 128^3 Shepp-Logan
 * phantom (said on stdout); NULL only when neither can be made. */
static inline vrc_volume *bench_ct_head_or_phantom(const char *dir)
{
    char path[4096];
    vrc_volume *v = NULL;
    if (bench_ct_head(dir, &v, path) != 1) {
        printf("no %s: a 128^3 Shepp-Logan phantom instead\n", path);
        if (vrc_volume_create_phantom(&v, VRC_PHANTOM_SHEPP_LOGAN, 128, VRC_VOXEL_U8) != VRC_OK) return NULL;
    }
    return v;
}

/* The RMS difference of two images of one size, over pixels and channels. */
static inline double rms_error(const vrc_image *a, const vrc_image *ref)
{
    size_t i, n = (size_t)vrc_image_width(a) * (size_t)vrc_image_height(a) * 4;
    const float *p = vrc_image_data_const(a), *q = vrc_image_data_const(ref);
    double s = 0;
    for (i = 0; i < n; i++) s += ((double)p[i] - q[i]) * ((double)p[i] - q[i]);
    return sqrt(s / (double)n);
}

#endif /* VRC_BENCH_UTIL_H */
