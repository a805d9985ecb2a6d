/* vrc/exr.h - OpenEXR output: flat RGBA images and deep images of a cache.
 *
 * Both writers go through OpenEXR's C library (OpenEXRCore). In a build
 * without it the functions exist and return VRC_EUNSUPPORTED, so the ABI
 * is the same whatever the build. */
#ifndef VRC_EXR_H
#define VRC_EXR_H

#include "common.h"
#include "image.h"
#include "cache.h"
#include "tf.h"
#include "composite.h"

VRC_BEGIN_DECLS

/** Channel types of a flat EXR image. */
typedef enum vrc_exr_pixel_type {
    VRC_EXR_PIXEL_DEFAULT = 0, /**< HALF */
    VRC_EXR_PIXEL_HALF    = 1, /**< 16-bit float (OpenEXR's half) */
    VRC_EXR_PIXEL_FLOAT   = 2  /**< 32-bit float */
} vrc_exr_pixel_type;

/** Compression of a flat EXR image (all lossless). */
typedef enum vrc_exr_compression {
    VRC_EXR_COMPRESSION_DEFAULT = 0, /**< ZIP */
    VRC_EXR_COMPRESSION_NONE    = 1,
    VRC_EXR_COMPRESSION_RLE     = 2,
    VRC_EXR_COMPRESSION_ZIPS    = 3, /**< zlib, one scanline per block */
    VRC_EXR_COMPRESSION_ZIP     = 4, /**< zlib, 16 scanlines per block */
    VRC_EXR_COMPRESSION_PIZ     = 5  /**< wavelet + Huffman */
} vrc_exr_compression;

/** Options of vrc_image_write_exr. Zero fields take the defaults given;
 *  NULL options mean all defaults. */
typedef struct vrc_exr_options {
    uint32_t version;     /**< VRC_EXR_OPTIONS_VERSION */
    uint32_t flags;       /**< none defined yet; 0 */
    uint32_t pixel_type;  /**< a vrc_exr_pixel_type; 0 = HALF */
    uint32_t compression; /**< a vrc_exr_compression; 0 = ZIP */
} vrc_exr_options;

#define VRC_EXR_OPTIONS_VERSION 1
#define VRC_EXR_OPTIONS_INIT { VRC_EXR_OPTIONS_VERSION, 0, 0, 0 }

/** Fill *opts with defaults (all zero but the version).
 *  Errors: VRC_EINVAL (NULL, version 0), VRC_EVERSION (newer than this
 *  library). Threading: any thread. */
VRC_API vrc_result vrc_exr_options_init(vrc_exr_options *opts, uint32_t version);

/** Write `image` as a single-part scanline OpenEXR file with channels R,
 *  G, B, A, premultiplied by alpha as EXR expects (vrc images already
 *  are), row 0 at the top (data and display window (0, 0) to (width-1,
 *  height-1), increasing y). Half channels round to nearest; values
 *  beyond the half range become infinities. The file is written under a
 *  temporary name and renamed into place, so `path` is either the whole
 *  new image or untouched; symlinks, devices, FIFOs and folders at `path`
 *  are treated as by vrc_cache_save (vrc/cache_file.h).
 *
 *  Errors: VRC_EINVAL (NULL, unknown pixel type, compression or flags),
 *  VRC_EVERSION, VRC_EIO (with the file name and reason in the message),
 *  VRC_ENOMEM, VRC_EUNSUPPORTED (a build without OpenEXR).
 *  Threading: as the image (only read). */
VRC_API vrc_result vrc_image_write_exr(const vrc_image *image, const char *path,
                                       const vrc_exr_options *opts);

/** Export the classified samples of every ray of `cache` as a deep
 *  scanline OpenEXR file (uncompressed), one deep pixel per ray, with
 *  channels R, G, B, A (32-bit float, premultiplied), Z and ZBack (32-bit
 *  float).
 *
 *  Each deep sample is one stored sample as vrc_composite sees it: its
 *  density classified through `tf` (opacity corrected for the cache's
 *  step), shaded with the cache's stored terms, premultiplied colour
 *  e.rgb * D + S * e.a and alpha e.a. Samples are in front-to-back order
 *  and stop where vrc_composite stops the ray (the sample that reaches
 *  the termination opacity is the last one); air samples and samples the
 *  TF makes fully transparent are left out. Z is the world distance along
 *  the ray to the sample (the ray's entry distance plus k * the sample
 *  distance, for sample k), ZBack = Z + the sample distance, so the
 *  samples are non-overlapping volumetric segments. Compositing them
 *  front to back ("over") gives vrc_composite's image without its
 *  background.
 *
 *  `opts` (may be NULL) gives the termination; its rect, if set, limits
 *  the export to that rectangle (the EXR data window; the display window
 *  is the whole image). Its background and thread count are ignored.
 *  Written under a temporary name and renamed into place, like
 *  vrc_image_write_exr.
 *
 *  Errors: VRC_EINVAL (NULL, bad options), VRC_EVERSION, VRC_EIO,
 *  VRC_ENOMEM, VRC_ELIMIT (more than 2^31 - 1 samples in one scanline),
 *  VRC_EUNSUPPORTED (a build without OpenEXR; a storage kind this
 *  export cannot shade). Threading: many threads may read one cache at
 *  once. */
VRC_API vrc_result vrc_export_deep_exr(const vrc_cache *cache, const vrc_tf *tf,
                                       const char *path, const vrc_composite_options *opts);

VRC_END_DECLS

#endif /* VRC_EXR_H */
