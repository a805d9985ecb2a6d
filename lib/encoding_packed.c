/* lib/encoding_packed.c - PACKED: each segment of up to 16 samples keeps
 * every field as offsets from the segment's min in as few bits as its
 * range needs (frame of reference bit packing), chosen per segment and
 * per field. Lossless. Densities and shading terms along a ray vary
 * slowly, so most fields take a few bits; a field that needs every bit is
 * kept raw and read in place.
 *
 * Beside the stream, per segment, segment_range holds 3 bytes (PLAIN: 2;
 * at 12 and 16 density bits segment_range16 holds 3 uint16_t values): the
 * min and max density (lo, hi), on which a composite skips a segment, and
 * the record forms: PRESHADE bits 0-3 the diffuse field's bits k, bits 4-7
 * the specular's; REFLECTION_CUBE the texel index's k (0..16); 0 without
 * records in the stream. The densities' k is bit_width(hi - lo), so it
 * costs nothing. Skipping reads only this compact array (and
 * cache->segment_bytes[forms], a full segment's record bytes), never the
 * stream: headers inside the stream would pull its every cache line
 * through.
 *
 * The stream (format 3), per segment in ray order (ray r's from
 * ray_byte(r)); a field of n values of k bits packs value j at bits
 * j*k .. j*k+k-1 (bit 0 the low bit of byte 0), ceil(n*k/8) bytes:
 *   densities  k = bit_width(hi - lo); k 0: nothing (all are lo); k at the
 *              full width (8, or 16): the n values raw (16: little-endian
 *              in k-bit packing, which is the same bytes); else the n
 *              offsets from lo
 *   records    only when the stream holds them (eager shading), per field
 *              of w bits (8 or 16) with k from the forms: k = w: n raw
 *              values (little-endian); k 0: the value (w/8 bytes); else
 *              the min (w/8 bytes) and n k-bit offsets from it
 * After the last segment come VRC__PACKED_PAD zero bytes: the decoder
 * loads 8 bytes at a time. */
#include "internal.h"
#include "segments.h"

#include <stdlib.h>
#include <string.h>

uint32_t vrc__packed_record_bytes(const vrc_cache *cache)
{
    const vrc__store *store = vrc__store_for(cache->storage);
    if (!store || (cache->flags & VRC_BUILD_LAZY_SHADING)) return 0;
    return store->bytes_per_sample;
}

/* Stream bytes of a record field of w bits (8 or 16), n values of k bits. */
static size_t field_size(uint32_t k, uint32_t w, uint32_t n)
{
    if (k >= w) return (size_t)n * (w / 8);
    return w / 8 + (k ? vrc__packed_bits_bytes(n, k) : 0);
}

/* The record fields' k from the forms (at most 2 fields). */
static void forms_split(uint32_t forms, uint32_t storage, uint32_t k[2])
{
    k[0] = storage == VRC_STORAGE_PRESHADE ? forms & 15 : forms;
    k[1] = forms >> 4;
}

static size_t records_size(const vrc_cache *c, uint32_t forms, uint32_t n)
{
    const vrc__store *store = vrc__store_for(c->storage);
    size_t size = 0;
    uint32_t f, k[2];
    if (!vrc__packed_record_bytes(c)) return 0;
    forms_split(forms, c->storage, k);
    for (f = 0; f < store->n_fields; f++) size += field_size(k[f], store->field_bits[f], n);
    return size;
}

size_t vrc__packed_segment_size(const vrc_cache *c, uint64_t g, uint32_t n)
{
    uint32_t lo, hi, forms;
    if (vrc__wide_density(c->density_bits)) {
        lo = c->segment_range16[3 * g];
        hi = c->segment_range16[3 * g + 1];
        forms = c->segment_range16[3 * g + 2];
    } else {
        lo = c->segment_range[3 * g];
        hi = c->segment_range[3 * g + 1];
        forms = c->segment_range[3 * g + 2];
    }
    return vrc__packed_bits_bytes(n, vrc__packed_density_bits(lo, hi, vrc__wide_density(c->density_bits))) +
           records_size(c, forms, n);
}

void vrc__packed_init_sizes(vrc_cache *c)
{
    uint32_t forms;
    c->stream_record_bytes = vrc__packed_record_bytes(c);
    for (forms = 0; forms < 256; forms++) {
        size_t size = records_size(c, forms, VRC__SEGMENT);
        c->segment_bytes[forms] = (uint8_t)(size < 255 ? size : 255);
    }
}

/* The bits a field of w bits spanning `range` is packed in: as the
 * densities' rule (the records' k is stored, so this is only the
 * encoder's choice for them). */
static uint32_t pack_bits(uint32_t range, uint32_t w)
{
    uint32_t k = vrc__bit_width(range);
    return k >= w || (w == 8 && k >= VRC__PACKED_RAW_FROM) ? w : k;
}

/* Append n values of k bits (offsets already taken) at q; returns the end. */
static uint8_t *put_bits(uint8_t *q, const uint32_t *v, uint32_t n, uint32_t k)
{
    uint64_t acc = 0;
    uint32_t have = 0, j;
    for (j = 0; j < n; j++) {
        acc |= (uint64_t)v[j] << have;
        have += k;
        while (have >= 8) {
            *q++ = (uint8_t)acc;
            acc >>= 8;
            have -= 8;
        }
    }
    if (have) *q++ = (uint8_t)acc;
    return q;
}

/* Write field values v[0..n) of w bits (8 or 16) in their form; *k gets
 * its bits. */
static uint8_t *put_field(uint8_t *q, uint32_t *v, uint32_t n, uint32_t w, uint32_t *k)
{
    uint32_t lo = 0xFFFFFFFFu, hi = 0, j;
    for (j = 0; j < n; j++) {
        if (v[j] < lo) lo = v[j];
        if (v[j] > hi) hi = v[j];
    }
    *k = pack_bits(hi - lo, w);
    if (*k == w) return put_bits(q, v, n, w);
    *q++ = (uint8_t)lo;
    if (w == 16) *q++ = (uint8_t)(lo >> 8);
    for (j = 0; j < n; j++) v[j] -= lo;
    return *k ? put_bits(q, v, n, *k) : q;
}

static uint32_t get_field(const uint8_t *rec, uint32_t offset, uint32_t bits)
{
    return bits == 16 ? (uint32_t)rec[offset] | (uint32_t)rec[offset + 1] << 8 : rec[offset];
}

/* One segment: densities dens[0..n) spanning lo..hi, then the records;
 * returns its bytes, *forms the record forms. */
static size_t encode_segment(uint8_t *out, uint32_t *forms, uint32_t *dens, uint32_t lo, uint32_t hi, int wide,
                             const uint8_t *recs, uint32_t n, const vrc__store *store, uint32_t bps)
{
    uint8_t *q = out;
    uint32_t kd = vrc__packed_density_bits(lo, hi, wide), full = wide ? 16 : 8, f, j, offset = 0, v[VRC__SEGMENT];
    uint32_t all = 0;
    if (kd && kd < full)
        for (j = 0; j < n; j++) dens[j] -= lo;
    if (kd) q = put_bits(q, dens, n, kd);
    for (f = 0; bps && f < store->n_fields; f++) {
        uint32_t k;
        for (j = 0; j < n; j++) v[j] = get_field(recs + (size_t)j * bps, offset, store->field_bits[f]);
        q = put_field(q, v, n, store->field_bits[f], &k);
        all |= k << (4 * f);
        offset += store->field_bits[f] / 8;
    }
    *forms = all;
    return (size_t)(q - out);
}

vrc_result vrc__packed_encode(vrc_cache *c)
{
    const vrc__store *store = vrc__store_for(c->storage);
    size_t rays = (size_t)c->width * (size_t)c->height, r, used = 0;
    uint32_t bps = vrc__packed_record_bytes(c);
    const int wide = vrc__wide_density(c->density_bits);
    const size_t db = wide ? 2 : 1;
    /* a segment is never larger than its plain form plus the fields' mins */
    size_t worst_segment = (size_t)VRC__SEGMENT * (db + bps) + bps;
    uint8_t *out, *shrunk, *info = NULL;
    uint16_t *info16 = NULL;
    uint64_t *ray_byte, g = 0;
    vrc_result rc;

    out = (uint8_t *)vrc__malloc_array((size_t)c->n_segments + 1, worst_segment);
    ray_byte = (uint64_t *)vrc__malloc_array(rays + 1, sizeof(uint64_t));
    if (wide) info16 = (uint16_t *)vrc__malloc_array((size_t)c->n_segments + 1, 3 * sizeof(uint16_t));
    else info = (uint8_t *)vrc__malloc_array((size_t)c->n_segments + 1, 3);
    if (!out || !ray_byte || (!info && !info16)) {
        free(info);
        free(info16);
        free(out);
        free(ray_byte);
        return vrc__error(VRC_ENOMEM, "vrc_cache_build: out of memory packing %llu samples",
                          (unsigned long long)c->n_samples);
    }
    for (r = 0; r < rays; r++) {
        uint64_t i = vrc__offset(&c->ray_sample, r), end = vrc__offset(&c->ray_sample, r + 1);
        ray_byte[r] = used;
        for (; i < end; g++) {
            uint32_t n = end - i < VRC__SEGMENT ? (uint32_t)(end - i) : VRC__SEGMENT, j, lo, hi, forms;
            uint32_t dens[VRC__SEGMENT];
            for (j = 0; j < n; j++) dens[j] = wide ? c->density16[i + j] : c->density[i + j];
            lo = wide ? c->segment_range16[2 * g] : c->segment_range[2 * g];
            hi = wide ? c->segment_range16[2 * g + 1] : c->segment_range[2 * g + 1];
            used += encode_segment(out + used, &forms, dens, lo, hi, wide, bps ? c->shade + i * bps : NULL, n,
                                   store, bps);
            if (wide) {
                info16[3 * g] = (uint16_t)lo;
                info16[3 * g + 1] = (uint16_t)hi;
                info16[3 * g + 2] = (uint16_t)forms;
            } else {
                info[3 * g] = (uint8_t)lo;
                info[3 * g + 1] = (uint8_t)hi;
                info[3 * g + 2] = (uint8_t)forms;
            }
            i += n;
        }
    }
    ray_byte[rays] = used;
    rc = vrc__offsets_make(&c->ray_byte, ray_byte, rays, "ray_byte");
    free(ray_byte);
    if (rc != VRC_OK) {
        free(info);
        free(info16);
        free(out);
        return rc;
    }
    memset(out + used, 0, VRC__PACKED_PAD); /* worst_segment left room for it */
    /* a big stream is copied into its own (big-page) block; a small one shrinks in place */
    if (used + VRC__PACKED_PAD >= VRC__BIG_BYTES) {
        shrunk = (uint8_t *)vrc__malloc_big(used + VRC__PACKED_PAD, 1);
        if (shrunk) {
            memcpy(shrunk, out, used + VRC__PACKED_PAD);
            free(out);
        }
    } else {
        shrunk = (uint8_t *)realloc(out, used + VRC__PACKED_PAD);
    }
    c->packed = shrunk ? shrunk : out;
    c->packed_bytes = used;
    /* the stream now holds the densities (and the records, when eager) */
    free(c->density);
    free(c->density16);
    c->density = NULL;
    c->density16 = NULL;
    free(c->segment_range);
    free(c->segment_range16);
    c->segment_range = info;
    c->segment_range16 = info16;
    vrc__packed_init_sizes(c);
    if (bps) {
        free(c->shade);
        c->shade = NULL;
    }
    return VRC_OK;
}

vrc_result vrc__packed_validate(const vrc_cache *c)
{
    size_t rays = (size_t)c->width * (size_t)c->height, r;
    uint32_t texels = c->storage == VRC_STORAGE_REFLECTION_CUBE ? (uint32_t)vrc__cube_texels(c->cube_resolution) : 0;
    const uint32_t bps = vrc__packed_record_bytes(c);
    const int wide = vrc__wide_density(c->density_bits);
    const uint32_t max_q = (1u << c->density_bits) - 1;
    /* the forms the records may take: k up to each field's width */
    const uint32_t max_forms = !bps ? 0 : c->storage == VRC_STORAGE_PRESHADE ? 0x88u : 16u;
    vrc__seg sg;
    if (vrc__offset(&c->ray_byte, 0) != 0 || vrc__offset(&c->ray_byte, rays) != c->packed_bytes)
        return vrc__error(VRC_EFORMAT, "packed stream: the ray offsets do not span the stream's %llu bytes",
                          (unsigned long long)c->packed_bytes);
    for (r = 0; r < rays; r++) {
        uint64_t g, at = vrc__offset(&c->ray_byte, r), end_byte = vrc__offset(&c->ray_byte, r + 1);
        uint64_t g_end = vrc__offset(&c->ray_segment, r + 1);
        if (end_byte < at || end_byte > c->packed_bytes)
            return vrc__error(VRC_EFORMAT, "packed stream: ray %zu has bad byte offsets", r);
        vrc__seg_start(&sg, c, r, 1);
        for (g = vrc__offset(&c->ray_segment, r); g < g_end; g++) {
            uint64_t first = sg.next_first;
            uint32_t n = sg.ray_end - first < VRC__SEGMENT ? (uint32_t)(sg.ray_end - first) : VRC__SEGMENT, j;
            uint32_t lo = wide ? c->segment_range16[3 * g] : c->segment_range[3 * g];
            uint32_t hi = wide ? c->segment_range16[3 * g + 1] : c->segment_range[3 * g + 1];
            uint32_t forms = wide ? c->segment_range16[3 * g + 2] : c->segment_range[3 * g + 2];
            size_t size;
            if (forms > max_forms || (c->storage == VRC_STORAGE_PRESHADE && ((forms & 15) > 8 || (forms >> 4) > 8)))
                return vrc__error(VRC_EFORMAT, "packed stream: ray %zu segment %llu has bad forms 0x%x", r,
                                  (unsigned long long)g, (unsigned)forms);
            if (lo > hi || lo <= c->air_q || hi > max_q)
                return vrc__error(VRC_EFORMAT, "packed stream: ray %zu segment %llu has a bad density range", r,
                                  (unsigned long long)g);
            size = vrc__packed_segment_size(c, g, n);
            if (size > end_byte - at)
                return vrc__error(VRC_EFORMAT, "packed stream: ray %zu segment %llu passes the ray's bytes", r,
                                  (unsigned long long)g);
            /* decode it: densities inside the range, cube indices inside the cube */
            sg.p = c->packed + at;
            sg.index = g;
            sg.first = first;
            sg.n = n;
            if (wide) vrc__seg_decode(&sg, forms, lo, hi, n, 1, 0);
            else vrc__seg_decode(&sg, forms, lo, hi, n, 0, 0);
            for (j = 0; j < n; j++) {
                uint32_t q = wide ? vrc__seg_density(&sg, j, 1) : vrc__seg_density(&sg, j, 0);
                if (q < lo || q > hi)
                    return vrc__error(VRC_EFORMAT, "packed stream: ray %zu segment %llu: density %u outside its "
                                      "range %u..%u", r, (unsigned long long)g, (unsigned)q, (unsigned)lo,
                                      (unsigned)hi);
                if (texels && bps) {
                    const uint8_t *rec = sg.field[0] + j * sg.field_stride[0];
                    if ((uint32_t)(rec[0] | rec[1] << 8) >= texels)
                        return vrc__error(VRC_EFORMAT, "packed stream: ray %zu: cube index out of range", r);
                }
            }
            at += size;
            sg.next_first += n;
        }
        if (at != end_byte)
            return vrc__error(VRC_EFORMAT, "packed stream: ray %zu does not end where the next begins", r);
    }
    return VRC_OK;
}
