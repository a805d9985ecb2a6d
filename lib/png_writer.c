/* lib/png_writer.c - vrc_image_write_png: the encoder of png_encode.c into
 * an atomically replaced file. */
#include "png_encode.h"
#include "atomic_file.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct file_sink {
    FILE *fp;
    int err; /* errno of the first failed write */
} file_sink;

static int file_write(void *io, const uint8_t *data, size_t n)
{
    file_sink *f = (file_sink *)io;
    if (fwrite(data, 1, n, f->fp) == n) return 0;
    f->err = errno ? errno : EIO;
    return 1;
}

vrc_result vrc_image_write_png(const vrc_image *image, const char *path, const float background[3])
{
    static const char what[] = "vrc_image_write_png";
    vrc__png_params params;
    vrc__atomic_file f;
    file_sink sink;
    uint8_t *rgba;
    vrc_result rc;
    VRC__CHECK_ARG(image != NULL, "image");
    VRC__CHECK_ARG(path != NULL, "path");
    rc = vrc__png_params_resolve(NULL, &params, what);
    if (rc != VRC_OK) return rc;
    /* Refuse early, before a temporary file exists. */
    if (!vrc__png_available()) return vrc__error(VRC_EUNSUPPORTED, "%s: this build of vrc has no libpng", what);
    rc = vrc__png_rgba8(image, background, &rgba, what);
    if (rc != VRC_OK) return rc;
    rc = vrc__atomic_open(&f, path);
    if (rc == VRC_OK) {
        char msg[320];
        sink.fp = f.fp;
        sink.err = 0;
        snprintf(msg, sizeof msg, "'%s': write failed", path);
        rc = vrc__png_encode(rgba, image->width, image->height, &params, file_write, &sink, VRC_EIO, msg, what);
        if (rc == VRC_OK) rc = vrc__atomic_commit(&f);
        else vrc__atomic_abort(&f);
        if (rc != VRC_OK && sink.err)
            rc = vrc__error(rc, "%s: '%s': %s", what, path, strerror(sink.err));
    }
    free(rgba);
    if (rc == VRC_OK) vrc__clear_error();
    return rc;
}
