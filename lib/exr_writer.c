/* lib/exr_writer.c - flat RGBA and deep scanline OpenEXR files through
 * OpenEXRCore (OpenEXR's C library).
 *
 * Both write into a temporary file (atomic_file.h) through a custom write
 * callback, then rename it into place. OpenEXRCore's messages are caught
 * by an error handler and end up in vrc_error_message(); nothing is
 * printed. */
#include "internal.h"
#include "atomic_file.h"
#include "cache_samples.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

vrc_result vrc_exr_options_init(vrc_exr_options *opts, uint32_t version)
{
    static const vrc_exr_options defaults = VRC_EXR_OPTIONS_INIT;
    vrc_result rc;
    VRC__CHECK_ARG(opts != NULL, "opts");
    rc = vrc__check_version(version, VRC_EXR_OPTIONS_VERSION, "vrc_exr_options");
    if (rc != VRC_OK) return rc;
    *opts = defaults;
    vrc__clear_error();
    return VRC_OK;
}

/* Options with defaults filled in: 1 = half, 2 = float; compression as
 * vrc_exr_compression. */
static vrc_result resolve_exr_options(const vrc_exr_options *opts, uint32_t *pixel_type,
                                      uint32_t *compression)
{
    static const vrc_exr_options defaults = VRC_EXR_OPTIONS_INIT;
    vrc_result rc;
    if (!opts) opts = &defaults;
    rc = vrc__check_version(opts->version, VRC_EXR_OPTIONS_VERSION, "vrc_exr_options");
    if (rc != VRC_OK) return rc;
    if (opts->flags != 0)
        return vrc__error(VRC_EINVAL, "vrc_exr_options: unknown flags 0x%x", (unsigned)opts->flags);
    *pixel_type = opts->pixel_type ? opts->pixel_type : VRC_EXR_PIXEL_HALF;
    if (*pixel_type > VRC_EXR_PIXEL_FLOAT)
        return vrc__error(VRC_EINVAL, "vrc_exr_options: unknown pixel_type %u", (unsigned)opts->pixel_type);
    *compression = opts->compression ? opts->compression : VRC_EXR_COMPRESSION_ZIP;
    if (*compression > VRC_EXR_COMPRESSION_PIZ)
        return vrc__error(VRC_EINVAL, "vrc_exr_options: unknown compression %u", (unsigned)opts->compression);
    return VRC_OK;
}

#if VRC_HAVE_EXR
/* OpenEXRCore's headers use anonymous unions (C11); keep -pedantic quiet
 * about them without hiding anything in this file. */
#if defined(__clang__)
#pragma clang diagnostic push
#pragma clang diagnostic ignored "-Wpedantic"
#pragma clang diagnostic ignored "-Wc11-extensions"
#elif defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpedantic"
#endif
#include <openexr.h>
#if defined(__clang__)
#pragma clang diagnostic pop
#elif defined(__GNUC__)
#pragma GCC diagnostic pop
#endif
#include <unistd.h>

/* What the callbacks share: the temporary file and the first message. */
typedef struct exr_sink {
    int fd;
    int write_errno;      /* errno of a failed write, or 0 */
    exr_result_t code;    /* the first OpenEXRCore error reported */
    char message[512];
} exr_sink;

static void on_exr_error(exr_const_context_t ctxt, exr_result_t code, const char *msg)
{
    void *ud = NULL;
    exr_sink *sink;
    if (exr_get_user_data(ctxt, &ud) != EXR_ERR_SUCCESS || !ud) return;
    sink = (exr_sink *)ud;
    if (sink->code != EXR_ERR_SUCCESS) return; /* keep the first, usually the cause */
    sink->code = code;
    strncpy(sink->message, msg ? msg : exr_get_default_error_message(code), sizeof sink->message - 1);
    sink->message[sizeof sink->message - 1] = '\0';
}

static int64_t on_exr_write(exr_const_context_t ctxt, void *userdata, const void *buffer, uint64_t sz,
                            uint64_t offset, exr_stream_error_func_ptr_t error_cb)
{
    exr_sink *sink = (exr_sink *)userdata;
    const uint8_t *p = (const uint8_t *)buffer;
    uint64_t done = 0;
    (void)ctxt;
    (void)error_cb;
    while (done < sz) {
        size_t chunk = sz - done > ((size_t)1 << 30) ? ((size_t)1 << 30) : (size_t)(sz - done);
        ssize_t n = pwrite(sink->fd, p + done, chunk, (off_t)(offset + done));
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
            sink->write_errno = n < 0 ? errno : EIO;
            return -1;
        }
        done += (uint64_t)n;
    }
    return (int64_t)sz;
}

/* A vrc error from an OpenEXRCore failure. */
static vrc_result exr_fail(const exr_sink *sink, exr_result_t rv, const char *who, const char *path,
                           const char *step)
{
    if (sink->write_errno)
        return vrc__error(VRC_EIO, "%s: cannot write '%s': %s", who, path, strerror(sink->write_errno));
    if (rv == EXR_ERR_OUT_OF_MEMORY) return vrc__error(VRC_ENOMEM, "%s: out of memory", who);
    return vrc__error(VRC_EIO, "%s: '%s': OpenEXR failed to %s: %s", who, path, step,
                      sink->code != EXR_ERR_SUCCESS ? sink->message : exr_get_default_error_message(rv));
}

/* Start a write context on the temporary file of `f`. */
static exr_result_t start_write(exr_context_t *ctxt, exr_sink *sink, vrc__atomic_file *f)
{
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    memset(sink, 0, sizeof *sink);
    sink->fd = fileno(f->fp);
    init.error_handler_fn = on_exr_error;
    init.user_data = sink;
    init.write_fn = on_exr_write;
    return exr_start_write(ctxt, f->name, EXR_WRITE_FILE_DIRECTLY, &init);
}

static exr_compression_t exr_compression_of(uint32_t c)
{
    switch (c) {
    case VRC_EXR_COMPRESSION_NONE: return EXR_COMPRESSION_NONE;
    case VRC_EXR_COMPRESSION_RLE: return EXR_COMPRESSION_RLE;
    case VRC_EXR_COMPRESSION_ZIPS: return EXR_COMPRESSION_ZIPS;
    case VRC_EXR_COMPRESSION_PIZ: return EXR_COMPRESSION_PIZ;
    default: return EXR_COMPRESSION_ZIP;
    }
}

/* ---- flat images ---------------------------------------------------------- */

static vrc_result write_flat(exr_context_t ctxt, exr_sink *sink, const vrc_image *image, uint32_t pixel_type,
                             uint32_t compression, const char *path)
{
    static const char *const who = "vrc_image_write_exr";
    static const char *const names[4] = { "R", "G", "B", "A" };
    exr_pixel_type_t ptype = pixel_type == VRC_EXR_PIXEL_FLOAT ? EXR_PIXEL_FLOAT : EXR_PIXEL_HALF;
    exr_encode_pipeline_t encode = EXR_ENCODE_PIPELINE_INITIALIZER;
    int part = 0, c, lines = 0, initialized = 0;
    int32_t y, w = image->width, h = image->height;
    exr_result_t rv;
    vrc_result rc = VRC_OK;

    rv = exr_add_part(ctxt, "rgba", EXR_STORAGE_SCANLINE, &part);
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_initialize_required_attr_simple(ctxt, part, w, h, exr_compression_of(compression));
    for (c = 0; c < 4 && rv == EXR_ERR_SUCCESS; c++)
        rv = exr_add_channel(ctxt, part, names[c], ptype, EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1);
    if (rv == EXR_ERR_SUCCESS) rv = exr_write_header(ctxt);
    if (rv == EXR_ERR_SUCCESS) rv = exr_get_scanlines_per_chunk(ctxt, part, &lines);
    if (rv != EXR_ERR_SUCCESS) return exr_fail(sink, rv, who, path, "write the header");
    if (lines < 1) return vrc__error(VRC_EINTERNAL, "%s: OpenEXR reports %d scanlines per chunk", who, lines);

    for (y = 0; y < h && rc == VRC_OK; y += lines) {
        exr_chunk_info_t cinfo;
        rv = exr_write_scanline_chunk_info(ctxt, part, y, &cinfo);
        if (rv == EXR_ERR_SUCCESS) {
            if (!initialized) {
                rv = exr_encoding_initialize(ctxt, part, &cinfo, &encode);
                initialized = rv == EXR_ERR_SUCCESS;
            } else {
                rv = exr_encoding_update(ctxt, part, &cinfo, &encode);
            }
        }
        if (rv == EXR_ERR_SUCCESS) {
            const float *row = image->pixels + (size_t)cinfo.start_y * (size_t)w * 4;
            for (c = 0; c < encode.channel_count; c++) {
                exr_coding_channel_info_t *ch = &encode.channels[c];
                const char *n = ch->channel_name;
                int comp = n[0] == 'R' ? 0 : n[0] == 'G' ? 1 : n[0] == 'B' ? 2 : 3;
                ch->user_bytes_per_element = 4;
                ch->user_data_type = EXR_PIXEL_FLOAT;
                ch->user_pixel_stride = 4 * (int32_t)sizeof(float);
                ch->user_line_stride = w * 4 * (int32_t)sizeof(float);
                ch->encode_from_ptr = (const uint8_t *)(row + comp);
            }
            if (y == 0) rv = exr_encoding_choose_default_routines(ctxt, part, &encode);
        }
        if (rv == EXR_ERR_SUCCESS) rv = exr_encoding_run(ctxt, part, &encode);
        if (rv != EXR_ERR_SUCCESS) rc = exr_fail(sink, rv, who, path, "encode the pixels");
    }
    if (initialized) exr_encoding_destroy(ctxt, &encode);
    return rc;
}

vrc_result vrc_image_write_exr(const vrc_image *image, const char *path, const vrc_exr_options *opts)
{
    uint32_t pixel_type = 0, compression = 0;
    vrc__atomic_file f;
    exr_context_t ctxt = NULL;
    exr_sink sink;
    exr_result_t rv;
    vrc_result rc;

    VRC__CHECK_ARG(image != NULL, "image");
    VRC__CHECK_ARG(path != NULL, "path");
    rc = resolve_exr_options(opts, &pixel_type, &compression);
    if (rc != VRC_OK) return rc;
    rc = vrc__atomic_open(&f, path);
    if (rc != VRC_OK) return rc;
    rv = start_write(&ctxt, &sink, &f);
    if (rv != EXR_ERR_SUCCESS) {
        rc = exr_fail(&sink, rv, "vrc_image_write_exr", path, "start");
    } else {
        rc = write_flat(ctxt, &sink, image, pixel_type, compression, path);
        rv = exr_finish(&ctxt); /* writes the chunk offset table */
        if (rc == VRC_OK && rv != EXR_ERR_SUCCESS)
            rc = exr_fail(&sink, rv, "vrc_image_write_exr", path, "finish the file");
    }
    if (rc == VRC_OK) rc = vrc__atomic_commit(&f);
    else vrc__atomic_abort(&f);
    if (rc == VRC_OK) vrc__clear_error();
    return rc;
}

/* ---- deep images of a cache ----------------------------------------------- */

/* Deep channels, written as 32-bit floats. Their order in the file is
 * OpenEXR's (sorted by name), looked up after they are added. */
enum { DEEP_R, DEEP_G, DEEP_B, DEEP_A, DEEP_Z, DEEP_ZBACK, DEEP_CHANNELS };
static const char *const deep_names[DEEP_CHANNELS] = { "R", "G", "B", "A", "Z", "ZBack" };

typedef struct deep_line {
    int32_t *counts;    /* [width] cumulative sample counts, as the file stores them */
    float *values;      /* [DEEP_CHANNELS][cap] this line's samples, channel by channel */
    size_t n, cap;      /* samples in the line, and room */
    uint8_t *packed;    /* the chunk as written: channels in file order, little-endian */
    size_t packed_cap;
} deep_line;

static int host_is_little_endian(void)
{
    const uint16_t one = 1;
    return *(const uint8_t *)&one == 1;
}

static vrc_result deep_reserve(deep_line *l, size_t need)
{
    size_t cap = l->cap ? l->cap : 1024;
    float *v;
    size_t c;
    if (need <= l->cap) return VRC_OK;
    while (cap < need) cap *= 2;
    v = (float *)vrc__malloc_array(cap, DEEP_CHANNELS * sizeof(float));
    if (!v) return vrc__error(VRC_ENOMEM, "vrc_export_deep_exr: out of memory for %zu samples", need);
    for (c = 0; c < DEEP_CHANNELS && l->n; c++) memcpy(v + c * cap, l->values + c * l->cap, l->n * sizeof(float));
    free(l->values);
    l->values = v;
    l->cap = cap;
    return VRC_OK;
}

/* Walk the rays of row y, columns [x0, x1), into l. */
static vrc_result deep_fill_line(deep_line *l, const vrc__composite_job *job, int32_t y, int32_t x0, int32_t x1)
{
    const vrc_cache *cache = job->cache;
    int32_t x;
    l->n = 0;
    for (x = x0; x < x1; x++) {
        size_t ray = (size_t)y * (size_t)cache->width + (size_t)x;
        double t0 = (double)cache->ray_t0[ray], dt = cache->dt;
        vrc__sample_walk walk;
        float rgba[4];
        uint32_t k;
        vrc__sample_walk_start(&walk, job, ray);
        while (vrc__sample_walk_next(&walk, rgba, &k)) {
            size_t i = l->n, cap;
            double z = t0 + (double)k * dt;
            vrc_result rc = deep_reserve(l, i + 1);
            if (rc != VRC_OK) return rc;
            cap = l->cap;
            l->values[DEEP_R * cap + i] = rgba[0];
            l->values[DEEP_G * cap + i] = rgba[1];
            l->values[DEEP_B * cap + i] = rgba[2];
            l->values[DEEP_A * cap + i] = rgba[3];
            l->values[DEEP_Z * cap + i] = (float)z;
            l->values[DEEP_ZBACK * cap + i] = (float)(z + dt);
            l->n++;
        }
        if (l->n > (size_t)INT32_MAX)
            return vrc__error(VRC_ELIMIT, "vrc_export_deep_exr: row %d has more than 2^31 - 1 samples", (int)y);
        l->counts[x - x0] = (int32_t)l->n;
    }
    return VRC_OK;
}

static vrc_result deep_pack_line(deep_line *l, const int *order, int32_t width, size_t *bytes)
{
    size_t need = l->n * DEEP_CHANNELS * sizeof(float), c, off = 0;
    int32_t x;
    if (need > l->packed_cap) {
        uint8_t *p = (uint8_t *)vrc__malloc(need);
        if (!p) return vrc__error(VRC_ENOMEM, "vrc_export_deep_exr: out of memory");
        free(l->packed);
        l->packed = p;
        l->packed_cap = need;
    }
    for (c = 0; c < DEEP_CHANNELS && l->n > 0; c++) {
        memcpy(l->packed + off, l->values + (size_t)order[c] * l->cap, l->n * sizeof(float));
        off += l->n * sizeof(float);
    }
    if (!host_is_little_endian()) {
        size_t i;
        for (i = 0; i + 4 <= need; i += 4) {
            uint8_t *p = l->packed + i, t0 = p[0], t1 = p[1];
            p[0] = p[3];
            p[1] = p[2];
            p[2] = t1;
            p[3] = t0;
        }
        for (x = 0; x < width; x++) {
            uint32_t v = (uint32_t)l->counts[x];
            uint8_t *p = (uint8_t *)&l->counts[x];
            p[0] = (uint8_t)v;
            p[1] = (uint8_t)(v >> 8);
            p[2] = (uint8_t)(v >> 16);
            p[3] = (uint8_t)(v >> 24);
        }
    }
    *bytes = need;
    return VRC_OK;
}

static vrc_result write_deep(exr_context_t ctxt, exr_sink *sink, const vrc__composite_job *job,
                             const vrc__composite_params *params, const char *path)
{
    static const char *const who = "vrc_export_deep_exr";
    exr_attr_box2i_t display, data;
    const exr_attr_chlist_t *chlist = NULL;
    int part = 0, c, order[DEEP_CHANNELS];
    int32_t x0 = params->rect[0], y0 = params->rect[1], w = params->rect[2], h = params->rect[3], y;
    exr_result_t rv;
    vrc_result rc = VRC_OK;
    deep_line line;

    display.min.x = 0;
    display.min.y = 0;
    display.max.x = job->cache->width - 1;
    display.max.y = job->cache->height - 1;
    data.min.x = x0;
    data.min.y = y0;
    data.max.x = x0 + w - 1;
    data.max.y = y0 + h - 1;
    rv = exr_add_part(ctxt, "deep", EXR_STORAGE_DEEP_SCANLINE, &part);
    if (rv == EXR_ERR_SUCCESS) {
        exr_attr_v2f_t centre;
        centre.x = 0.0f;
        centre.y = 0.0f;
        rv = exr_initialize_required_attr(ctxt, part, &display, &data, 1.0f, &centre, 1.0f,
                                          EXR_LINEORDER_INCREASING_Y, EXR_COMPRESSION_NONE);
    }
    for (c = 0; c < DEEP_CHANNELS && rv == EXR_ERR_SUCCESS; c++)
        rv = exr_add_channel(ctxt, part, deep_names[c], EXR_PIXEL_FLOAT, EXR_PERCEPTUALLY_LINEAR, 1, 1);
    if (rv == EXR_ERR_SUCCESS) rv = exr_get_channels(ctxt, part, &chlist);
    if (rv != EXR_ERR_SUCCESS) return exr_fail(sink, rv, who, path, "set up the deep part");
    if (!chlist || chlist->num_channels != DEEP_CHANNELS)
        return vrc__error(VRC_EINTERNAL, "%s: OpenEXR lists an unexpected channel set", who);
    for (c = 0; c < DEEP_CHANNELS; c++) {
        int k;
        order[c] = -1;
        for (k = 0; k < DEEP_CHANNELS; k++)
            if (strcmp(chlist->entries[c].name.str, deep_names[k]) == 0) order[c] = k;
        if (order[c] < 0) return vrc__error(VRC_EINTERNAL, "%s: OpenEXR lists an unknown channel", who);
    }
    rv = exr_write_header(ctxt);
    if (rv != EXR_ERR_SUCCESS) return exr_fail(sink, rv, who, path, "write the header");

    memset(&line, 0, sizeof line);
    line.counts = (int32_t *)vrc__malloc_array((size_t)w, sizeof(int32_t));
    if (!line.counts) return vrc__error(VRC_ENOMEM, "%s: out of memory", who);
    for (y = y0; y < y0 + h && rc == VRC_OK; y++) {
        size_t bytes = 0;
        rc = deep_fill_line(&line, job, y, x0, x0 + w);
        if (rc == VRC_OK) rc = deep_pack_line(&line, order, w, &bytes);
        if (rc == VRC_OK) {
            /* uncompressed: one scanline per chunk, packed = unpacked */
            rv = exr_write_deep_scanline_chunk(ctxt, part, y, line.packed, bytes, bytes, line.counts,
                                               (uint64_t)w * sizeof(int32_t));
            if (rv != EXR_ERR_SUCCESS) rc = exr_fail(sink, rv, who, path, "write a deep scanline");
        }
    }
    free(line.counts);
    free(line.values);
    free(line.packed);
    return rc;
}

vrc_result vrc_export_deep_exr(const vrc_cache *cache, const vrc_tf *tf, const char *path,
                               const vrc_composite_options *opts)
{
    vrc__composite_params params;
    vrc__composite_job job;
    vrc__tables tables;
    vrc__atomic_file f;
    exr_context_t ctxt = NULL;
    exr_sink sink;
    exr_result_t rv;
    vrc_result rc;

    VRC__CHECK_ARG(cache != NULL, "cache");
    VRC__CHECK_ARG(tf != NULL, "tf");
    VRC__CHECK_ARG(path != NULL, "path");
    if (opts && opts->mix == VRC_MIX_POST)
        return vrc__error(VRC_EINVAL, "vrc_export_deep_exr: VRC_MIX_POST makes two images; a deep image has one "
                          "classification (use an intermix mode)");
    if (opts && (opts->flags & VRC_COMPOSITE_PRE_INTEGRATED))
        return vrc__error(VRC_EUNSUPPORTED, "vrc_export_deep_exr: a deep image holds single samples, not "
                          "pre-integrated pairs (VRC_COMPOSITE_PRE_INTEGRATED)");
    rc = vrc__composite_setup(&job, &tables, &params, cache, tf, opts);
    if (rc != VRC_OK) return rc;

    rc = vrc__atomic_open(&f, path);
    if (rc != VRC_OK) {
        vrc__tables_free(&tables);
        return rc;
    }
    rv = start_write(&ctxt, &sink, &f);
    if (rv != EXR_ERR_SUCCESS) {
        rc = exr_fail(&sink, rv, "vrc_export_deep_exr", path, "start");
    } else {
        rc = write_deep(ctxt, &sink, &job, &params, path);
        rv = exr_finish(&ctxt);
        if (rc == VRC_OK && rv != EXR_ERR_SUCCESS)
            rc = exr_fail(&sink, rv, "vrc_export_deep_exr", path, "finish the file");
    }
    if (rc == VRC_OK) rc = vrc__atomic_commit(&f);
    else vrc__atomic_abort(&f);
    vrc__tables_free(&tables);
    if (rc == VRC_OK) vrc__clear_error();
    return rc;
}

#else /* !VRC_HAVE_EXR */

vrc_result vrc_image_write_exr(const vrc_image *image, const char *path, const vrc_exr_options *opts)
{
    uint32_t pixel_type = 0, compression = 0;
    vrc_result rc;
    VRC__CHECK_ARG(image != NULL, "image");
    VRC__CHECK_ARG(path != NULL, "path");
    rc = resolve_exr_options(opts, &pixel_type, &compression);
    if (rc != VRC_OK) return rc;
    return vrc__error(VRC_EUNSUPPORTED, "vrc_image_write_exr: this build of vrc has no OpenEXR");
}

vrc_result vrc_export_deep_exr(const vrc_cache *cache, const vrc_tf *tf, const char *path,
                               const vrc_composite_options *opts)
{
    vrc__composite_params params;
    vrc_result rc;
    VRC__CHECK_ARG(cache != NULL, "cache");
    VRC__CHECK_ARG(tf != NULL, "tf");
    VRC__CHECK_ARG(path != NULL, "path");
    rc = vrc__composite_params_resolve(&params, opts, cache->width, cache->height);
    if (rc != VRC_OK) return rc;
    return vrc__error(VRC_EUNSUPPORTED, "vrc_export_deep_exr: this build of vrc has no OpenEXR");
}

#endif
