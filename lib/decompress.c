/* lib/decompress.c - zlib/gzip and bzip2 streams decoded into a buffer of
 * a size known in advance, so a bomb stops at the declared size. */
#include "decompress.h"

#include <stdint.h>
#include <string.h>

#if defined(VRC_HAVE_ZLIB)
#  include <zlib.h>
#endif
#if defined(VRC_HAVE_BZIP2)
#  include <bzlib.h>
#endif

/* ---- decompression ------------------------------------------------------- */

#if defined(VRC_HAVE_ZLIB)
/* Feed at most UINT_MAX bytes of input at a time. */
static void refill(z_stream *zs, const unsigned char **src, size_t *left)
{
    if (zs->avail_in == 0 && *left > 0) {
        size_t n = *left > 0x40000000u ? 0x40000000u : *left;
        zs->next_in = (unsigned char *)(uintptr_t)*src;
        zs->avail_in = (uInt)n;
        *src += n;
        *left -= n;
    }
}

static vrc_result inflate_into(const char *name, z_stream *zs, const unsigned char **src,
                               size_t *left, unsigned char *dst, size_t n, int *ended)
{
    size_t done = 0;
    while (done < n) {
        size_t chunk = n - done > 0x40000000u ? 0x40000000u : n - done;
        int zr;
        refill(zs, src, left);
        zs->next_out = dst + done;
        zs->avail_out = (uInt)chunk;
        zr = inflate(zs, Z_NO_FLUSH);
        done += chunk - zs->avail_out;
        if (zr == Z_STREAM_END) {
            *ended = 1;
            if (done < n) break;
            return VRC_OK;
        }
        if (zr == Z_BUF_ERROR && zs->avail_in == 0 && *left == 0)
            return vrc__error(VRC_EFORMAT, "%s: compressed data is truncated", name);
        if (zr != Z_OK && zr != Z_BUF_ERROR)
            return vrc__error(VRC_EFORMAT, "%s: corrupt compressed data (%s)", name,
                              zs->msg ? zs->msg : "zlib error");
    }
    return VRC_OK;
}
#endif

vrc_result vrc__inflate_exact(const char *name, const unsigned char *src, size_t src_size,
                              uint64_t skip, unsigned char *dst, size_t dst_size)
{
#if defined(VRC_HAVE_ZLIB)
    z_stream zs;
    unsigned char scratch[4096];
    int ended = 0;
    size_t left = src_size;
    uint64_t total;
    vrc_result rc = VRC_OK;

    if (!vrc__add_u64(skip, (uint64_t)dst_size, &total))
        return vrc__error(VRC_ELIMIT, "%s: a skip of %llu bytes before %zu voxel bytes overflows", name,
                          (unsigned long long)skip, dst_size);
    memset(&zs, 0, sizeof zs);
    if (inflateInit2(&zs, 15 + 32) != Z_OK)
        return vrc__error(VRC_ENOMEM, "%s: cannot initialise zlib", name);
    while (rc == VRC_OK && skip > 0 && !ended) {
        size_t n = skip > sizeof scratch ? sizeof scratch : (size_t)skip;
        uLong before = zs.total_out;
        rc = inflate_into(name, &zs, &src, &left, scratch, n, &ended);
        skip -= (uint64_t)(zs.total_out - before);
    }
    if (rc == VRC_OK && !ended) rc = inflate_into(name, &zs, &src, &left, dst, dst_size, &ended);
    if (rc == VRC_OK && (uint64_t)zs.total_out < total)
        rc = vrc__error(VRC_EFORMAT, "%s: compressed data holds %llu bytes, %llu needed", name,
                        (unsigned long long)zs.total_out, (unsigned long long)total);
    if (rc == VRC_OK && !ended) {
        /* Everything needed is here; the stream must end now. */
        unsigned char extra;
        int zr;
        refill(&zs, &src, &left);
        zs.next_out = &extra;
        zs.avail_out = 1;
        zr = inflate(&zs, Z_NO_FLUSH);
        if (zr == Z_STREAM_END && zs.avail_out == 1) ended = 1;
        else if (zs.avail_out == 0)
            rc = vrc__error(VRC_EFORMAT, "%s: compressed data holds more than the %llu bytes needed",
                            name, (unsigned long long)total);
        else
            rc = vrc__error(VRC_EFORMAT, "%s: compressed data is truncated (no end of stream)",
                            name);
    }
    if (rc == VRC_OK && (zs.avail_in > 0 || left > 0))
        rc = vrc__error(VRC_EFORMAT, "%s: %llu bytes follow the end of the compressed data", name,
                        (unsigned long long)(zs.avail_in + left));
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


/* ---- bzip2 ----------------------------------------------------------------- */

#if defined(VRC_HAVE_BZIP2)
/* Feed at most 1 GiB of input at a time (avail_in is an unsigned int). */
static void bz_refill(bz_stream *bs, const unsigned char **src, size_t *left)
{
    if (bs->avail_in == 0 && *left > 0) {
        size_t n = *left > 0x40000000u ? 0x40000000u : *left;
        bs->next_in = (char *)(uintptr_t)*src;
        bs->avail_in = (unsigned int)n;
        *src += n;
        *left -= n;
    }
}

/* Decode up to n bytes into dst; *got is what came out, *ended set at the
 * end of the stream. */
static vrc_result bz_into(const char *name, bz_stream *bs, const unsigned char **src, size_t *left,
                          unsigned char *dst, size_t n, size_t *got, int *ended)
{
    size_t done = 0;
    while (done < n && !*ended) {
        size_t chunk = n - done > 0x40000000u ? 0x40000000u : n - done;
        unsigned int before;
        int br;
        bz_refill(bs, src, left);
        if (bs->avail_in == 0) break; /* no more input: truncated, told by the caller */
        bs->next_out = (char *)(dst + done);
        bs->avail_out = (unsigned int)chunk;
        before = bs->avail_out;
        br = BZ2_bzDecompress(bs);
        done += before - bs->avail_out;
        if (br == BZ_STREAM_END) *ended = 1;
        else if (br != BZ_OK)
            return vrc__error(br == BZ_MEM_ERROR ? VRC_ENOMEM : VRC_EFORMAT, "%s: corrupt bzip2 data (error %d)",
                              name, br);
    }
    *got = done;
    return VRC_OK;
}
#endif

vrc_result vrc__bunzip2_exact(const char *name, const unsigned char *src, size_t src_size,
                              uint64_t skip, unsigned char *dst, size_t dst_size)
{
#if defined(VRC_HAVE_BZIP2)
    bz_stream bs;
    unsigned char scratch[4096];
    int ended = 0;
    size_t left = src_size, got = 0;
    uint64_t out = 0, total;
    vrc_result rc = VRC_OK;

    if (!vrc__add_u64(skip, (uint64_t)dst_size, &total))
        return vrc__error(VRC_ELIMIT, "%s: a skip of %llu bytes before %zu voxel bytes overflows", name,
                          (unsigned long long)skip, dst_size);

    memset(&bs, 0, sizeof bs);
    if (BZ2_bzDecompressInit(&bs, 0, 0) != BZ_OK)
        return vrc__error(VRC_ENOMEM, "%s: cannot initialise bzip2", name);
    while (rc == VRC_OK && skip > 0 && !ended) {
        size_t n = skip > sizeof scratch ? sizeof scratch : (size_t)skip;
        rc = bz_into(name, &bs, &src, &left, scratch, n, &got, &ended);
        out += got;
        skip -= got;
        if (rc == VRC_OK && got < n && !ended) break;
    }
    if (rc == VRC_OK && skip == 0 && !ended) {
        rc = bz_into(name, &bs, &src, &left, dst, dst_size, &got, &ended);
        out += got;
    }
    if (rc == VRC_OK && out < total)
        rc = vrc__error(VRC_EFORMAT, "%s: bzip2 data holds %llu bytes, %llu needed%s", name,
                        (unsigned long long)out, (unsigned long long)total, ended ? "" : " (truncated)");
    if (rc == VRC_OK && !ended) {
        /* Everything needed is here; the stream must end now. */
        unsigned char extra;
        rc = bz_into(name, &bs, &src, &left, &extra, 1, &got, &ended);
        if (rc == VRC_OK && got)
            rc = vrc__error(VRC_EFORMAT, "%s: bzip2 data holds more than the %llu bytes needed", name,
                            (unsigned long long)total);
        else if (rc == VRC_OK && !ended)
            rc = vrc__error(VRC_EFORMAT, "%s: bzip2 data is truncated (no end of stream)", name);
    }
    if (rc == VRC_OK && (bs.avail_in > 0 || left > 0))
        rc = vrc__error(VRC_EFORMAT, "%s: %llu bytes follow the end of the bzip2 data", name,
                        (unsigned long long)(bs.avail_in + left));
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
