/* lib/png_encode.h - the one PNG encoder behind vrc_image_write_png (to a
 * file) and vrc_image_encode_png (to memory). */
#ifndef VRC_PNG_ENCODE_H
#define VRC_PNG_ENCODE_H

#include "internal.h"

/* Where the encoder's bytes go: returns 0, or nonzero to stop the
 * encoding (the call then fails with `fail_rc`). */
typedef int (*vrc__png_sink)(void *io, const uint8_t *data, size_t n);

typedef struct vrc__png_params {
    int zlib_level;  /* 1..9 */
    int filter_none; /* 1: PNG filter none, else libpng's adaptive choice */
} vrc__png_params;

/* Options (NULL = defaults) checked and resolved. `what` names the caller
 * in messages. */
vrc_result vrc__png_params_resolve(const vrc_png_options *opts, vrc__png_params *out,
                                   const char *what);

/* The image as 8-bit RGBA (vrc_image_to_rgba8) in a new buffer (free()). */
vrc_result vrc__png_rgba8(const vrc_image *image, const float background[3], uint8_t **out,
                          const char *what);

/* 1 when this build has libpng. */
int vrc__png_available(void);

/* Encode w x h RGBA8 pixels, sending the bytes to sink(io, ...). A sink
 * that stops the encoding makes the call return `sink_rc` with the message
 * "<what>: <sink_msg>". Without libpng: VRC_EUNSUPPORTED. */
vrc_result vrc__png_encode(const uint8_t *rgba, int32_t w, int32_t h, const vrc__png_params *p,
                           vrc__png_sink sink, void *io, vrc_result sink_rc, const char *sink_msg,
                           const char *what);

#endif /* VRC_PNG_ENCODE_H */
