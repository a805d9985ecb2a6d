/* lib/partial_image.c - front-to-back merge of bricks' partial images in
 * per-pixel order of entry distance (vrc/distributed.h). A brick's partial
 * is its rays' premultiplied colour and opacity with no early termination,
 * so joining them is the "over" operator, in the order the ray meets them. */
#include "internal.h"

#include <math.h>
#include <stdlib.h>

#define MAX_PARTIALS 65536

vrc_result vrc_partials_merge(vrc_image *out, const vrc_image *const *partials, const double *const *entries,
                              size_t n, const float background[4])
{
    size_t i, px, npx, *order;
    int32_t w, h;
    VRC__CHECK_ARG(out != NULL, "out");
    VRC__CHECK_ARG(partials != NULL, "partials");
    VRC__CHECK_ARG(entries != NULL, "entries");
    if (n == 0 || n > MAX_PARTIALS)
        return vrc__error(VRC_EINVAL, "vrc_partials_merge: %zu partial images (1 .. %d)", n, MAX_PARTIALS);
    w = out->width;
    h = out->height;
    for (i = 0; i < n; i++) {
        if (!partials[i] || !entries[i])
            return vrc__error(VRC_EINVAL, "vrc_partials_merge: partial %zu or its entries is NULL", i);
        if (partials[i]->width != w || partials[i]->height != h)
            return vrc__error(VRC_EMISMATCH, "vrc_partials_merge: partial %zu is %dx%d, the image %dx%d", i,
                              (int)partials[i]->width, (int)partials[i]->height, (int)w, (int)h);
    }
    order = (size_t *)vrc__malloc_array(n, sizeof *order);
    if (!order) return vrc__error(VRC_ENOMEM, "vrc_partials_merge: out of memory");
    npx = (size_t)w * (size_t)h;
    for (px = 0; px < npx; px++) {
        size_t m = 0, j;
        float c[4] = { 0.0f, 0.0f, 0.0f, 0.0f };
        /* insertion sort of the bricks this ray meets: few per pixel */
        for (i = 0; i < n; i++) {
            double e = entries[i][px];
            if (!(e < HUGE_VAL)) continue; /* +inf and NaN: the ray misses the brick */
            for (j = m; j > 0 && entries[order[j - 1]][px] > e; j--) order[j] = order[j - 1];
            order[j] = i;
            m++;
        }
        for (j = 0; j < m; j++) {
            const float *p = partials[order[j]]->pixels + 4 * px;
            float wgt = 1.0f - c[3];
            c[0] += wgt * p[0];
            c[1] += wgt * p[1];
            c[2] += wgt * p[2];
            c[3] += wgt * p[3];
        }
        if (background) {
            float wgt = 1.0f - c[3];
            for (j = 0; j < 4; j++) c[j] += wgt * background[j];
        }
        for (j = 0; j < 4; j++) out->pixels[4 * px + j] = c[j];
    }
    free(order);
    vrc__clear_error();
    return VRC_OK;
}
