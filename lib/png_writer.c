/* lib/png_writer.c - 8-bit RGBA PNG through libpng. */
#include "internal.h"
#include "atomic_file.h"

#include <stdlib.h>
#include <string.h>

#if VRC_HAVE_PNG
#include <png.h>
#include <setjmp.h>

typedef struct png_err {
    jmp_buf jmp;
    char message[256];
} png_err;

static void on_png_error(png_structp png, png_const_charp msg)
{
    png_err *e = (png_err *)png_get_error_ptr(png);
    strncpy(e->message, msg ? msg : "libpng error", sizeof e->message - 1);
    e->message[sizeof e->message - 1] = '\0';
    longjmp(e->jmp, 1);
}

static void on_png_warning(png_structp png, png_const_charp msg)
{
    (void)png;
    (void)msg; /* the library never prints */
}

/* Kept out of vrc_image_write_png so no local lives across setjmp. */
static vrc_result write_png_stream(FILE *fp, const uint8_t *rgba, int32_t w, int32_t h, const char *path)
{
    png_err err;
    png_structp png;
    png_infop info = NULL;
    volatile int32_t y;

    memset(&err, 0, sizeof err);
    png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &err, on_png_error, on_png_warning);
    if (!png) return vrc__error(VRC_ENOMEM, "vrc_image_write_png: out of memory");
    info = png_create_info_struct(png);
    if (!info) {
        png_destroy_write_struct(&png, NULL);
        return vrc__error(VRC_ENOMEM, "vrc_image_write_png: out of memory");
    }
    if (setjmp(err.jmp)) {
        png_destroy_write_struct(&png, &info);
        return vrc__error(VRC_EIO, "vrc_image_write_png: '%s': %s", path, err.message);
    }
    png_init_io(png, fp);
    png_set_IHDR(png, info, (png_uint_32)w, (png_uint_32)h, 8, PNG_COLOR_TYPE_RGB_ALPHA, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    for (y = 0; y < h; y++) png_write_row(png, (png_const_bytep)(rgba + (size_t)y * (size_t)w * 4));
    png_write_end(png, info);
    png_destroy_write_struct(&png, &info);
    return VRC_OK;
}

vrc_result vrc_image_write_png(const vrc_image *image, const char *path, const float background[3])
{
    vrc__atomic_file f;
    uint8_t *rgba;
    vrc_result rc;
    VRC__CHECK_ARG(image != NULL, "image");
    VRC__CHECK_ARG(path != NULL, "path");
    rgba = (uint8_t *)vrc__malloc_array((size_t)image->width * (size_t)image->height, 4);
    if (!rgba) return vrc__error(VRC_ENOMEM, "vrc_image_write_png: out of memory");
    rc = vrc_image_to_rgba8(image, rgba, (size_t)image->width * (size_t)image->height * 4, background);
    if (rc == VRC_OK) rc = vrc__atomic_open(&f, path);
    if (rc == VRC_OK) {
        rc = write_png_stream(f.fp, rgba, image->width, image->height, path);
        if (rc == VRC_OK) rc = vrc__atomic_commit(&f);
        else vrc__atomic_abort(&f);
    }
    free(rgba);
    if (rc == VRC_OK) vrc__clear_error();
    return rc;
}

#else

vrc_result vrc_image_write_png(const vrc_image *image, const char *path, const float background[3])
{
    (void)image;
    (void)path;
    (void)background;
    return vrc__error(VRC_EUNSUPPORTED, "vrc_image_write_png: this build of vrc has no libpng");
}

#endif
