/* lib/packed_legacy.c - read the PACKED stream of cache formats 1 and 2,
 * whose forms were per field one of: 0 constant (the min alone), 1 small
 * offsets from the min (4 bits for 8-bit values, 8 bits for 16-bit ones),
 * 2 raw. Segments held 3 values (lo, hi, forms: bits 0-1 the density's,
 * then 2 bits per record field), and the densities' min was lo. A loaded
 * old cache is decoded here into its PLAIN arrays, checked as it goes,
 * and packed anew in the current form (encoding_packed.c). */
#include "internal.h"

#include <stdlib.h>
#include <string.h>

#define BAD(...) return vrc__error(VRC_EFORMAT, __VA_ARGS__)

/* Bytes of n values of a field of w bits in form `form`, and whether it
 * carries its min first. */
static size_t old_field_size(uint32_t form, uint32_t w, uint32_t n, int has_min)
{
    size_t min = has_min ? w / 8 : 0;
    if (form == 0) return min;
    if (form == 1) return min + (w == 8 ? (n + 1) / 2 : n);
    return (size_t)n * (w / 8);
}

/* Decode n values of w bits in `form` at q (min: lo when the field has no
 * min of its own) into v; returns the bytes read. */
static size_t old_field(const uint8_t *q, uint32_t form, uint32_t w, uint32_t n, int has_min, uint32_t lo,
                        uint32_t *v)
{
    const uint8_t *p = q;
    uint32_t j;
    if (has_min && form < 2) {
        lo = w == 16 ? (uint32_t)p[0] | (uint32_t)p[1] << 8 : p[0];
        p += w / 8;
    }
    for (j = 0; j < n; j++) {
        if (form == 0) v[j] = lo;
        else if (form == 1 && w == 8) v[j] = (lo + ((p[j >> 1] >> ((j & 1) * 4)) & 15)) & 0xFFu;
        else if (form == 1) v[j] = (lo + p[j]) & 0xFFFFu;
        else v[j] = w == 16 ? (uint32_t)p[2 * j] | (uint32_t)p[2 * j + 1] << 8 : p[j];
    }
    return (size_t)(p - q) + (form == 0 ? 0 : form == 1 ? (w == 8 ? (n + 1) / 2 : n) : (size_t)n * (w / 8));
}

vrc_result vrc__packed_legacy_decode(vrc_cache *c, const uint64_t *ray_byte64, const void *segments,
                                     uint64_t n_segments, const uint8_t *stream, uint64_t stream_bytes)
{
    const vrc__store *store = vrc__store_for(c->storage);
    const int wide = vrc__wide_density(c->density_bits);
    const uint32_t bps = vrc__packed_record_bytes(c), max_q = (1u << c->density_bits) - 1;
    const uint32_t dw = wide ? 16 : 8;
    const uint32_t texels = c->storage == VRC_STORAGE_REFLECTION_CUBE ? (uint32_t)vrc__cube_texels(c->cube_resolution)
                                                                      : 0;
    const uint8_t *seg8 = (const uint8_t *)segments;
    const uint16_t *seg16 = (const uint16_t *)segments;
    size_t rays = (size_t)c->width * (size_t)c->height, r;
    uint64_t g = 0;

    if (ray_byte64[0] != 0 || ray_byte64[rays] != stream_bytes)
        BAD("packed stream: the ray offsets do not span the stream's %llu bytes", (unsigned long long)stream_bytes);
    if (wide) c->density16 = (uint16_t *)vrc__malloc_array((size_t)c->n_samples + 1, sizeof(uint16_t));
    else c->density = (uint8_t *)vrc__malloc_array((size_t)c->n_samples + 1, 1);
    if (bps) c->shade = (uint8_t *)vrc__malloc_array((size_t)c->n_samples + 1, bps);
    if ((!c->density && !c->density16) || (bps && !c->shade))
        return vrc__error(VRC_ENOMEM, "vrc_cache_load: out of memory for %llu samples",
                          (unsigned long long)c->n_samples);
    for (r = 0; r < rays; r++) {
        uint64_t i = vrc__offset(&c->ray_sample, r), end = vrc__offset(&c->ray_sample, r + 1);
        uint64_t at = ray_byte64[r], end_byte = ray_byte64[r + 1];
        if (end < i || end > c->n_samples) BAD("ray %zu: bad sample offsets", r);
        if (end_byte < at || end_byte > stream_bytes) BAD("packed stream: ray %zu has bad byte offsets", r);
        for (; i < end; g++) {
            uint32_t n = end - i < VRC__SEGMENT ? (uint32_t)(end - i) : VRC__SEGMENT, j, f, v[VRC__SEGMENT];
            uint32_t lo, hi, forms, df;
            uint32_t field_forms = bps ? (c->storage == VRC_STORAGE_PRESHADE ? 0x3Fu : 0x0Fu) : 0x03u;
            size_t size, offset = 0;
            const uint8_t *q;
            /* before segment g is read: the caller bounds only the samples
             * (16 a segment), but a ray's last segment may hold fewer */
            if (g >= n_segments) BAD("packed stream: more segments than the rays hold");
            lo = wide ? seg16[3 * g] : seg8[3 * g];
            hi = wide ? seg16[3 * g + 1] : seg8[3 * g + 1];
            forms = wide ? seg16[3 * g + 2] : seg8[3 * g + 2];
            df = forms & 3;
            size = old_field_size(df, dw, n, 0);
            if ((forms & ~field_forms) || df == 3 || ((forms >> 2) & 3) == 3 || ((forms >> 4) & 3) == 3)
                BAD("packed stream: ray %zu segment %llu has bad forms 0x%x", r, (unsigned long long)g,
                    (unsigned)forms);
            if (lo > hi || lo <= c->air_q || hi > max_q || (df == 0 && lo != hi))
                BAD("packed stream: ray %zu segment %llu has a bad density range", r, (unsigned long long)g);
            for (f = 0; bps && f < store->n_fields; f++)
                size += old_field_size((forms >> (2 + 2 * f)) & 3, store->field_bits[f], n, 1);
            if (size > end_byte - at)
                BAD("packed stream: ray %zu segment %llu passes the ray's bytes", r, (unsigned long long)g);
            q = stream + at;
            q += old_field(q, df, dw, n, 0, lo, v);
            for (j = 0; j < n; j++) {
                if (v[j] < lo || v[j] > hi)
                    BAD("packed stream: ray %zu segment %llu: density %u outside its range %u..%u", r,
                        (unsigned long long)g, (unsigned)v[j], (unsigned)lo, (unsigned)hi);
                if (wide) c->density16[i + j] = (uint16_t)v[j];
                else c->density[i + j] = (uint8_t)v[j];
            }
            for (f = 0; bps && f < store->n_fields; f++) {
                uint32_t w = store->field_bits[f];
                q += old_field(q, (forms >> (2 + 2 * f)) & 3, w, n, 1, 0, v);
                for (j = 0; j < n; j++) {
                    uint8_t *rec = c->shade + (size_t)(i + j) * bps + offset;
                    if (texels && v[j] >= texels)
                        BAD("packed stream: ray %zu: cube index %u of %u texels", r, (unsigned)v[j], (unsigned)texels);
                    rec[0] = (uint8_t)v[j];
                    if (w == 16) rec[1] = (uint8_t)(v[j] >> 8);
                }
                offset += w / 8;
            }
            at += size;
            i += n;
        }
        if (at != end_byte) BAD("packed stream: ray %zu does not end where the next begins", r);
    }
    if (g != n_segments) BAD("packed stream: %llu segments, the rays hold %llu", (unsigned long long)n_segments,
                             (unsigned long long)g);
    return VRC_OK;
}
