/* vrc/image.h - float RGBA images and their writers. */
#ifndef VRC_IMAGE_H
#define VRC_IMAGE_H

#include "common.h"

VRC_BEGIN_DECLS

/** An image of float RGBA pixels, premultiplied by alpha, row 0 at the
 *  top, 4 floats per pixel with no row padding. Opaque.
 *  Threading: one thread per handle, except that composites of disjoint
 *  rectangles may write one image from many threads at once. */
typedef struct vrc_image vrc_image;

/** A new image cleared to transparent black.
 *  Errors: VRC_EINVAL (NULL, size < 1), VRC_ELIMIT (a side above 16384),
 *  VRC_ENOMEM. Threading: any thread. */
VRC_API vrc_result vrc_image_create(vrc_image **out, int32_t width, int32_t height);

/** Release an image. NULL is fine. Threading: one thread per handle. */
VRC_API void vrc_image_free(vrc_image *image);

/** Width / height in pixels. NULL handle: 0 (see vrc/errors.h).
 *  Threading: any thread. */
VRC_API int32_t vrc_image_width(const vrc_image *image);
VRC_API int32_t vrc_image_height(const vrc_image *image);

/** Borrowed pointer to width * height * 4 floats (premultiplied RGBA).
 *  The caller may read and write them. NULL handle: NULL.
 *  Threading: as the image. */
VRC_API float *vrc_image_data(vrc_image *image);
VRC_API const float *vrc_image_data_const(const vrc_image *image);

/** Set every pixel to the premultiplied colour rgba (NULL = transparent).
 *  NULL handle: does nothing. Threading: as the image. */
VRC_API void vrc_image_clear(vrc_image *image, const float rgba[4]);

/** Convert to 8-bit RGBA into `buffer` of `capacity` bytes (at least
 *  width * height * 4). With `background` (straight RGB, may be NULL for
 *  none), pixels are composited over it and come out opaque; without, the
 *  colour is un-premultiplied and alpha kept. Values are clamped to [0, 1]
 *  and rounded. Errors: VRC_EINVAL, VRC_EBUFS (capacity too small).
 *  Threading: as the image. */
VRC_API vrc_result vrc_image_to_rgba8(const vrc_image *image, uint8_t *buffer,
                                      size_t capacity, const float background[3]);

/** Write an 8-bit RGBA PNG (as vrc_image_to_rgba8, with the same
 *  background). The file is written under a temporary name and renamed
 *  into place, so `path` is either the whole new image or untouched;
 *  symlinks, devices, FIFOs and folders at `path` are treated as by
 *  vrc_cache_save (vrc/cache_file.h).
 *  Errors: VRC_EINVAL, VRC_EIO (with the file name and reason in the
 *  message), VRC_ENOMEM, VRC_EUNSUPPORTED (a build without libpng).
 *  Threading: as the image. */
VRC_API vrc_result vrc_image_write_png(const vrc_image *image, const char *path,
                                       const float background[3]);

/** Speed/size trade-offs of vrc_image_encode_png. */
typedef enum vrc_png_preset {
    VRC_PNG_PRESET_DEFAULT = 0, /**< zlib level 6, libpng's adaptive filters */
    VRC_PNG_PRESET_FAST    = 1, /**< zlib level 1, filter none: interactive frames */
    VRC_PNG_PRESET_SMALL   = 2  /**< zlib level 9, adaptive filters */
} vrc_png_preset;

/** Options of vrc_image_encode_png. Zero fields take the defaults given;
 *  NULL options mean all defaults. */
typedef struct vrc_png_options {
    uint32_t version;    /**< VRC_PNG_OPTIONS_VERSION */
    uint32_t flags;      /**< none defined yet; 0 */
    uint32_t preset;     /**< a vrc_png_preset; 0 = DEFAULT */
    int32_t zlib_level;  /**< 1..9 overrides the preset's level; 0 = the preset's */
} vrc_png_options;

#define VRC_PNG_OPTIONS_VERSION 1
#define VRC_PNG_OPTIONS_INIT { VRC_PNG_OPTIONS_VERSION, 0, 0, 0 }

/** Fill *opts with defaults (all zero but the version).
 *  Errors: VRC_EINVAL (NULL, version 0), VRC_EVERSION (newer than this
 *  library). Threading: any thread. */
VRC_API vrc_result vrc_png_options_init(vrc_png_options *opts, uint32_t version);

/** Encode the image as an 8-bit RGBA PNG in memory (pixels as
 *  vrc_image_to_rgba8 with the same `background`, NULL for none), into
 *  the caller's `buffer` of `capacity` bytes. *size gets the PNG's length
 *  in bytes; when it exceeds `capacity` the call fails with VRC_EBUFS and
 *  *size still gets the length needed (buffer may be NULL with capacity 0
 *  to ask for it; the encoding then runs once to measure).
 *  Errors: VRC_EINVAL (NULL image or size, unknown preset, level or flags),
 *  VRC_EVERSION, VRC_EBUFS, VRC_ENOMEM, VRC_EUNSUPPORTED (a build without
 *  libpng). Threading: as the image (only read). */
VRC_API vrc_result vrc_image_encode_png(const vrc_image *image, const float background[3],
                                        const vrc_png_options *opts, uint8_t *buffer,
                                        size_t capacity, size_t *size);

/** As vrc_image_encode_png, into a buffer the library allocates: *out
 *  gets it (release it with vrc_free), *size its length. On failure *out
 *  is NULL and *size 0. Errors: as vrc_image_encode_png, without
 *  VRC_EBUFS. Threading: as the image (only read). */
VRC_API vrc_result vrc_image_encode_png_alloc(const vrc_image *image, const float background[3],
                                              const vrc_png_options *opts, uint8_t **out,
                                              size_t *size);

VRC_END_DECLS

#endif /* VRC_IMAGE_H */
