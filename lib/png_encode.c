/* lib/png_encode.c - 8-bit RGBA PNG through libpng, to any byte sink; the
 * in-memory API (vrc_image_encode_png) on top of it. */
#include "png_encode.h"

#include <stdlib.h>
#include <string.h>

vrc_result vrc_png_options_init(vrc_png_options *opts, uint32_t version)
{
    static const vrc_png_options defaults = VRC_PNG_OPTIONS_INIT;
    vrc_result rc;
    VRC__CHECK_ARG(opts != NULL, "opts");
    rc = vrc__check_version(version, VRC_PNG_OPTIONS_VERSION, "vrc_png_options");
    if (rc != VRC_OK) return rc;
    *opts = defaults;
    vrc__clear_error();
    return VRC_OK;
}

vrc_result vrc__png_params_resolve(const vrc_png_options *opts, vrc__png_params *out, const char *what)
{
    static const vrc_png_options defaults = VRC_PNG_OPTIONS_INIT;
    static const int preset_level[] = {6, 1, 9};
    vrc_result rc;
    if (!opts) opts = &defaults;
    rc = vrc__check_version(opts->version, VRC_PNG_OPTIONS_VERSION, "vrc_png_options");
    if (rc != VRC_OK) return rc;
    if (opts->flags != 0)
        return vrc__error(VRC_EINVAL, "%s: unknown vrc_png_options flags 0x%x", what, (unsigned)opts->flags);
    if (opts->preset > VRC_PNG_PRESET_SMALL)
        return vrc__error(VRC_EINVAL, "%s: unknown vrc_png_options preset %u", what, (unsigned)opts->preset);
    if (opts->zlib_level < 0 || opts->zlib_level > 9)
        return vrc__error(VRC_EINVAL, "%s: zlib_level %d is not 0 (the preset's) or 1..9", what,
                          (int)opts->zlib_level);
    out->zlib_level = opts->zlib_level ? (int)opts->zlib_level : preset_level[opts->preset];
    out->filter_none = opts->preset == VRC_PNG_PRESET_FAST;
    return VRC_OK;
}

vrc_result vrc__png_rgba8(const vrc_image *image, const float background[3], uint8_t **out, const char *what)
{
    size_t n;
    vrc_result rc;
    *out = NULL;
    if (!vrc__mul_size((size_t)image->width * (size_t)image->height, 4, &n))
        return vrc__error(VRC_ELIMIT, "%s: image too large", what);
    *out = (uint8_t *)vrc__malloc(n);
    if (!*out) return vrc__error(VRC_ENOMEM, "%s: out of memory", what);
    rc = vrc_image_to_rgba8(image, *out, n, background);
    if (rc != VRC_OK) {
        free(*out);
        *out = NULL;
    }
    return rc;
}

/* The caller's buffer, or a growing one of the library's. Bytes past a
 * fixed buffer are only counted, so a too-small buffer learns the size. */
typedef struct mem_sink {
    uint8_t *data;
    size_t capacity, length;
    int grows;
} mem_sink;

static int mem_write(void *io, const uint8_t *data, size_t n)
{
    mem_sink *m = (mem_sink *)io;
    size_t end;
    if (!vrc__add_size(m->length, n, &end)) return 1;
    if (end > m->capacity && m->grows) {
        size_t cap = m->capacity ? m->capacity : 4096;
        uint8_t *p;
        while (cap < end)
            if (!vrc__mul_size(cap, 2, &cap)) return 1;
        p = (uint8_t *)realloc(m->data, cap);
        if (!p) return 1;
        m->data = p;
        m->capacity = cap;
    }
    if (m->length < m->capacity) {
        size_t room = m->capacity - m->length;
        memcpy(m->data + m->length, data, n < room ? n : room);
    }
    m->length = end;
    return 0;
}

static vrc_result encode_to(const vrc_image *image, const float background[3], const vrc_png_options *opts,
                            mem_sink *sink, const char *what)
{
    vrc__png_params params;
    uint8_t *rgba;
    vrc_result rc = vrc__png_params_resolve(opts, &params, what);
    if (rc != VRC_OK) return rc;
    rc = vrc__png_rgba8(image, background, &rgba, what);
    if (rc != VRC_OK) return rc;
    rc = vrc__png_encode(rgba, image->width, image->height, &params, mem_write, sink,
                         sink->grows ? VRC_ENOMEM : VRC_ELIMIT, "out of memory", what);
    free(rgba);
    return rc;
}

vrc_result vrc_image_encode_png(const vrc_image *image, const float background[3], const vrc_png_options *opts,
                                uint8_t *buffer, size_t capacity, size_t *size)
{
    mem_sink sink;
    vrc_result rc;
    VRC__CHECK_ARG(image != NULL, "image");
    VRC__CHECK_ARG(size != NULL, "size");
    VRC__CHECK_ARG(buffer != NULL || capacity == 0, "buffer");
    *size = 0;
    sink.data = buffer;
    sink.capacity = capacity;
    sink.length = 0;
    sink.grows = 0;
    rc = encode_to(image, background, opts, &sink, "vrc_image_encode_png");
    if (rc != VRC_OK) return rc;
    *size = sink.length;
    if (sink.length > capacity)
        return vrc__error(VRC_EBUFS, "vrc_image_encode_png: the PNG needs %lu bytes, the buffer holds %lu",
                          (unsigned long)sink.length, (unsigned long)capacity);
    vrc__clear_error();
    return VRC_OK;
}

vrc_result vrc_image_encode_png_alloc(const vrc_image *image, const float background[3],
                                      const vrc_png_options *opts, uint8_t **out, size_t *size)
{
    mem_sink sink;
    vrc_result rc;
    VRC__CHECK_ARG(out != NULL, "out");
    *out = NULL;
    VRC__CHECK_ARG(size != NULL, "size");
    *size = 0;
    VRC__CHECK_ARG(image != NULL, "image");
    memset(&sink, 0, sizeof sink);
    sink.grows = 1;
    rc = encode_to(image, background, opts, &sink, "vrc_image_encode_png_alloc");
    if (rc != VRC_OK) {
        free(sink.data);
        return rc;
    }
    *out = sink.data;
    *size = sink.length;
    vrc__clear_error();
    return VRC_OK;
}

#if VRC_HAVE_PNG
#include <png.h>
#include <setjmp.h>

typedef struct png_ctx {
    jmp_buf jmp;
    char message[256];
    vrc__png_sink sink;
    void *io;
    int sink_failed;
} png_ctx;

static void on_png_error(png_structp png, png_const_charp msg)
{
    png_ctx *c = (png_ctx *)png_get_error_ptr(png);
    strncpy(c->message, msg ? msg : "libpng error", sizeof c->message - 1);
    c->message[sizeof c->message - 1] = '\0';
    longjmp(c->jmp, 1);
}

static void on_png_warning(png_structp png, png_const_charp msg)
{
    (void)png;
    (void)msg; /* the library never prints */
}

static void on_png_write(png_structp png, png_bytep data, size_t n)
{
    png_ctx *c = (png_ctx *)png_get_io_ptr(png);
    if (c->sink(c->io, data, n)) {
        c->sink_failed = 1;
        png_error(png, "write failed");
    }
}

static void on_png_flush(png_structp png)
{
    (void)png; /* the sinks buffer nothing of their own */
}

int vrc__png_available(void)
{
    return 1;
}

/* No local but the volatile row lives across setjmp. */
vrc_result vrc__png_encode(const uint8_t *rgba, int32_t w, int32_t h, const vrc__png_params *p,
                           vrc__png_sink sink, void *io, vrc_result sink_rc, const char *sink_msg,
                           const char *what)
{
    png_ctx ctx;
    png_structp png;
    png_infop info = NULL;
    volatile int32_t y;

    memset(&ctx, 0, sizeof ctx);
    ctx.sink = sink;
    ctx.io = io;
    png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &ctx, on_png_error, on_png_warning);
    if (!png) return vrc__error(VRC_ENOMEM, "%s: out of memory", what);
    info = png_create_info_struct(png);
    if (!info) {
        png_destroy_write_struct(&png, NULL);
        return vrc__error(VRC_ENOMEM, "%s: out of memory", what);
    }
    if (setjmp(ctx.jmp)) {
        png_destroy_write_struct(&png, &info);
        if (ctx.sink_failed) return vrc__error(sink_rc, "%s: %s", what, sink_msg);
        return vrc__error(VRC_EINTERNAL, "%s: libpng: %s", what, ctx.message);
    }
    png_set_write_fn(png, &ctx, on_png_write, on_png_flush);
    png_set_compression_level(png, p->zlib_level);
    if (p->filter_none) png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_NONE);
    png_set_IHDR(png, info, (png_uint_32)w, (png_uint_32)h, 8, PNG_COLOR_TYPE_RGB_ALPHA, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    for (y = 0; y < h; y++) png_write_row(png, (png_const_bytep)(rgba + (size_t)y * (size_t)w * 4));
    png_write_end(png, info);
    png_destroy_write_struct(&png, &info);
    return VRC_OK;
}

#else

int vrc__png_available(void)
{
    return 0;
}

vrc_result vrc__png_encode(const uint8_t *rgba, int32_t w, int32_t h, const vrc__png_params *p,
                           vrc__png_sink sink, void *io, vrc_result sink_rc, const char *sink_msg,
                           const char *what)
{
    (void)rgba, (void)w, (void)h, (void)p, (void)sink, (void)io, (void)sink_rc, (void)sink_msg;
    return vrc__error(VRC_EUNSUPPORTED, "%s: this build of vrc has no libpng", what);
}

#endif
