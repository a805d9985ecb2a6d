/* lib/decompress.c - zlib/gzip and bzip2 streams decoded into a buffer of
 * a size known in advance, so a bomb stops at the declared size.
 *
 * One driver (decode_exact) does the skip, the exact read, and the checks
 * that the stream ends there with no bytes after it; each codec gives only
 * a "decode up to n bytes" step. */
#include "decompress.h"

#include <stdint.h>
#include <string.h>

#if defined(VRC_HAVE_ZLIB)
#  include <zlib.h>
#endif
#if defined(VRC_HAVE_BZIP2)
#  include <bzlib.h>
#endif

/* Input is fed at most 1 GiB at a time: both libraries count it in an
 * unsigned int. */
#define FEED_MAX 0x40000000u

typedef struct codec {
    const char *what; /* for messages: "compressed data", "bzip2 data" */
    void *stream;
    /* Decode up to n bytes into dst, feeding input from *src and *left: *got
     * is what came out, *ended set at the end of the stream. Stops short
     * without an error when the input runs out (the driver tells). */
    vrc_result (*step)(const char *name, void *stream, const unsigned char **src, size_t *left,
                       unsigned char *dst, size_t n, size_t *got, int *ended);
    size_t (*input_pending)(const void *stream); /* input fed but not yet consumed */
} codec;

static size_t take_input(size_t *left)
{
    size_t n = *left > FEED_MAX ? FEED_MAX : *left;
    *left -= n;
    return n;
}

static vrc_result decode_exact(const char *name, const codec *cd, const unsigned char *src,
                               size_t src_size, uint64_t skip, unsigned char *dst, size_t dst_size)
{
    unsigned char scratch[4096];
    int ended = 0;
    size_t left = src_size, got = 0;
    uint64_t out = 0, total;
    vrc_result rc = VRC_OK;

    if (!vrc__add_u64(skip, (uint64_t)dst_size, &total))
        return vrc__error(VRC_ELIMIT, "%s: a skip of %llu bytes before %zu voxel bytes overflows", name,
                          (unsigned long long)skip, dst_size);
    while (rc == VRC_OK && skip > 0 && !ended) {
        size_t n = skip > sizeof scratch ? sizeof scratch : (size_t)skip;
        rc = cd->step(name, cd->stream, &src, &left, scratch, n, &got, &ended);
        out += got;
        skip -= got;
        if (rc == VRC_OK && got < n && !ended) break; /* input ran out */
    }
    if (rc == VRC_OK && skip == 0 && !ended) {
        rc = cd->step(name, cd->stream, &src, &left, dst, dst_size, &got, &ended);
        out += got;
    }
    if (rc == VRC_OK && out < total)
        return vrc__error(VRC_EFORMAT, "%s: %s holds %llu bytes, %llu needed%s", name, cd->what,
                          (unsigned long long)out, (unsigned long long)total, ended ? "" : " (truncated)");
    if (rc == VRC_OK && !ended) {
        /* Everything needed is here; the stream must end now. */
        unsigned char extra;
        rc = cd->step(name, cd->stream, &src, &left, &extra, 1, &got, &ended);
        if (rc == VRC_OK && got)
            return vrc__error(VRC_EFORMAT, "%s: %s holds more than the %llu bytes needed", name, cd->what,
                              (unsigned long long)total);
        if (rc == VRC_OK && !ended)
            return vrc__error(VRC_EFORMAT, "%s: %s is truncated (no end of stream)", name, cd->what);
    }
    if (rc == VRC_OK && (cd->input_pending(cd->stream) > 0 || left > 0))
        return vrc__error(VRC_EFORMAT, "%s: %llu bytes follow the end of the %s", name,
                          (unsigned long long)(cd->input_pending(cd->stream) + left), cd->what);
    return rc;
}

/* ---- zlib / gzip ------------------------------------------------------------ */

#if defined(VRC_HAVE_ZLIB)
static vrc_result zlib_step(const char *name, void *stream, const unsigned char **src, size_t *left,
                            unsigned char *dst, size_t n, size_t *got, int *ended)
{
    z_stream *zs = stream;
    size_t done = 0;
    while (done < n && !*ended) {
        size_t chunk = n - done > FEED_MAX ? FEED_MAX : n - done;
        int zr;
        if (zs->avail_in == 0 && *left > 0) {
            zs->next_in = (unsigned char *)(uintptr_t)*src;
            zs->avail_in = (uInt)take_input(left);
            *src += zs->avail_in;
        }
        zs->next_out = dst + done;
        zs->avail_out = (uInt)chunk;
        zr = inflate(zs, Z_NO_FLUSH);
        done += chunk - zs->avail_out;
        if (zr == Z_STREAM_END) *ended = 1;
        else if (zr == Z_BUF_ERROR && zs->avail_in == 0 && *left == 0) break; /* input ran out */
        else if (zr != Z_OK && zr != Z_BUF_ERROR)
            return vrc__error(zr == Z_MEM_ERROR ? VRC_ENOMEM : VRC_EFORMAT, "%s: corrupt compressed data (%s)",
                              name, zs->msg ? zs->msg : "zlib error");
    }
    *got = done;
    return VRC_OK;
}

static size_t zlib_pending(const void *stream)
{
    return ((const z_stream *)stream)->avail_in;
}
#endif

vrc_result vrc__inflate_exact(const char *name, const unsigned char *src, size_t src_size,
                              uint64_t skip, unsigned char *dst, size_t dst_size)
{
#if defined(VRC_HAVE_ZLIB)
    z_stream zs;
    codec cd;
    vrc_result rc;
    memset(&zs, 0, sizeof zs);
    if (inflateInit2(&zs, 15 + 32) != Z_OK) /* 15 + 32: zlib or gzip, from the header */
        return vrc__error(VRC_ENOMEM, "%s: cannot initialise zlib", name);
    cd.what = "compressed data";
    cd.stream = &zs;
    cd.step = zlib_step;
    cd.input_pending = zlib_pending;
    rc = decode_exact(name, &cd, src, src_size, skip, dst, dst_size);
    inflateEnd(&zs);
    return rc;
#else
    (void)src;
    (void)src_size;
    (void)skip;
    (void)dst;
    (void)dst_size;
    return vrc__error(VRC_EUNSUPPORTED, "%s: compressed data needs zlib, which this build lacks",
                      name);
#endif
}

/* ---- bzip2 ------------------------------------------------------------------ */

#if defined(VRC_HAVE_BZIP2)
static vrc_result bzip2_step(const char *name, void *stream, const unsigned char **src, size_t *left,
                             unsigned char *dst, size_t n, size_t *got, int *ended)
{
    bz_stream *bs = stream;
    size_t done = 0;
    while (done < n && !*ended) {
        size_t chunk = n - done > FEED_MAX ? FEED_MAX : n - done;
        int br;
        if (bs->avail_in == 0 && *left > 0) {
            bs->next_in = (char *)(uintptr_t)*src;
            bs->avail_in = (unsigned int)take_input(left);
            *src += bs->avail_in;
        }
        if (bs->avail_in == 0) break; /* input ran out */
        bs->next_out = (char *)(dst + done);
        bs->avail_out = (unsigned int)chunk;
        br = BZ2_bzDecompress(bs);
        done += chunk - bs->avail_out;
        if (br == BZ_STREAM_END) *ended = 1;
        else if (br != BZ_OK)
            return vrc__error(br == BZ_MEM_ERROR ? VRC_ENOMEM : VRC_EFORMAT, "%s: corrupt bzip2 data (error %d)",
                              name, br);
    }
    *got = done;
    return VRC_OK;
}

static size_t bzip2_pending(const void *stream)
{
    return ((const bz_stream *)stream)->avail_in;
}
#endif

vrc_result vrc__bunzip2_exact(const char *name, const unsigned char *src, size_t src_size,
                              uint64_t skip, unsigned char *dst, size_t dst_size)
{
#if defined(VRC_HAVE_BZIP2)
    bz_stream bs;
    codec cd;
    vrc_result rc;
    memset(&bs, 0, sizeof bs);
    if (BZ2_bzDecompressInit(&bs, 0, 0) != BZ_OK)
        return vrc__error(VRC_ENOMEM, "%s: cannot initialise bzip2", name);
    cd.what = "bzip2 data";
    cd.stream = &bs;
    cd.step = bzip2_step;
    cd.input_pending = bzip2_pending;
    rc = decode_exact(name, &cd, src, src_size, skip, dst, dst_size);
    BZ2_bzDecompressEnd(&bs);
    return rc;
#else
    (void)src;
    (void)src_size;
    (void)skip;
    (void)dst;
    (void)dst_size;
    return vrc__error(VRC_EUNSUPPORTED, "%s: bzip2 data needs libbz2, which this build lacks", name);
#endif
}
