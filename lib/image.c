/* lib/image.c - float RGBA images and their 8-bit conversion. */
#include "internal.h"

#include <stdlib.h>
#include <string.h>

static uint64_t last_serial; /* atomic */

vrc_result vrc_image_create(vrc_image **out, int32_t width, int32_t height)
{
    vrc_image *img;
    VRC__CHECK_ARG(out != NULL, "out");
    *out = NULL;
    if (width < 1 || height < 1)
        return vrc__error(VRC_EINVAL, "vrc_image_create: size %dx%d (each side must be >= 1)", (int)width,
                          (int)height);
    if (width > VRC__MAX_IMAGE_SIDE || height > VRC__MAX_IMAGE_SIDE)
        return vrc__error(VRC_ELIMIT, "vrc_image_create: %dx%d exceeds %d pixels a side", (int)width,
                          (int)height, VRC__MAX_IMAGE_SIDE);
    img = (vrc_image *)vrc__calloc(1, sizeof *img);
    if (!img) return vrc__error(VRC_ENOMEM, "vrc_image_create: out of memory");
    img->pixels = (float *)vrc__calloc_big((size_t)width * (size_t)height, 4 * sizeof(float));
    if (!img->pixels) {
        free(img);
        return vrc__error(VRC_ENOMEM, "vrc_image_create: out of memory for %dx%d", (int)width, (int)height);
    }
    img->width = width;
    img->height = height;
    img->serial = __atomic_add_fetch(&last_serial, 1, __ATOMIC_RELAXED);
    *out = img;
    vrc__clear_error();
    return VRC_OK;
}

void vrc_image_free(vrc_image *image)
{
    if (!image) return;
    free(image->pixels);
    free(image);
}

int32_t vrc_image_width(const vrc_image *image)
{
    return image ? image->width : 0;
}

int32_t vrc_image_height(const vrc_image *image)
{
    return image ? image->height : 0;
}

float *vrc_image_data(vrc_image *image)
{
    return image ? image->pixels : NULL;
}

const float *vrc_image_data_const(const vrc_image *image)
{
    return image ? image->pixels : NULL;
}

void vrc_image_clear(vrc_image *image, const float rgba[4])
{
    size_t i, n = image ? (size_t)image->width * (size_t)image->height : 0;
    static const float zero[4] = { 0, 0, 0, 0 };
    if (!rgba) rgba = zero;
    for (i = 0; i < n; i++) memcpy(image->pixels + 4 * i, rgba, 4 * sizeof(float));
}

static uint8_t to_byte(float x)
{
    if (!(x > 0.0f)) return 0;
    if (x >= 1.0f) return 255;
    return (uint8_t)(x * 255.0f + 0.5f);
}

vrc_result vrc_image_to_rgba8(const vrc_image *image, uint8_t *buffer, size_t capacity,
                              const float background[3])
{
    size_t i, n;
    VRC__CHECK_ARG(image != NULL, "image");
    VRC__CHECK_ARG(buffer != NULL, "buffer");
    n = (size_t)image->width * (size_t)image->height;
    if (capacity < n * 4)
        return vrc__error(VRC_EBUFS, "vrc_image_to_rgba8: buffer of %zu bytes, need %zu", capacity, n * 4);
    for (i = 0; i < n; i++) {
        const float *p = image->pixels + 4 * i;
        uint8_t *o = buffer + 4 * i;
        if (background) {
            float w = 1.0f - (p[3] > 1.0f ? 1.0f : p[3]);
            o[0] = to_byte(p[0] + w * background[0]);
            o[1] = to_byte(p[1] + w * background[1]);
            o[2] = to_byte(p[2] + w * background[2]);
            o[3] = 255;
        } else if (p[3] > 0.0f) {
            float inv = 1.0f / p[3];
            o[0] = to_byte(p[0] * inv);
            o[1] = to_byte(p[1] * inv);
            o[2] = to_byte(p[2] * inv);
            o[3] = to_byte(p[3]);
        } else {
            o[0] = o[1] = o[2] = o[3] = 0;
        }
    }
    vrc__clear_error();
    return VRC_OK;
}
