/* lib/encoding_packed.c - PACKED: each segment of up to 16 samples keeps
 * every field in the smallest of three forms, chosen per segment and per
 * field: constant (the segment's min alone), 4-bit offsets from the min,
 * or raw. Lossless. Densities and shading terms along a ray vary slowly,
 * so many fields take the small forms; the rest cost what PLAIN does and
 * are read in place.
 *
 * Beside the stream, per segment, segment_range holds 3 bytes (PLAIN: 2;
 * at 12 and 16 density bits segment_range16 holds 3 uint16_t values):
 * the min and max density, on which a composite skips a segment, and the
 * forms: bits 0-1 the density's, then 2 bits per record field (PRESHADE:
 * diffuse, specular; REFLECTION_CUBE: the texel index); form 0 constant,
 * 1 small, 2 raw. Skipping reads only this compact array (and
 * cache->segment_bytes[forms], a full segment's size), never the stream:
 * headers inside the stream would pull its every cache line through.
 *
 * The stream, per segment in ray order (ray r's from ray_byte[r]):
 *   density   form 0: nothing (all equal the range's min)
 *   (8 bits)  form 1: ceil(n/2) bytes of 4-bit offsets from the min, low
 *                     nibble first
 *             form 2: n raw bytes
 *   density   form 0: nothing; form 1: n bytes of 8-bit offsets from the
 *   (12, 16)  min; form 2: n raw little-endian uint16_t values
 *   records   only when the stream holds them (eager shading), per field:
 *     8-bit   form 0: 1 byte; form 1: 1 byte min + ceil(n/2) bytes of
 *             4-bit offsets; form 2: n raw bytes
 *     16-bit  form 0: 2 bytes; form 1: 2 bytes min + n bytes of 8-bit
 *             offsets; form 2: n raw little-endian values */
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

/* Stream bytes of a record field (8 or 16 bits) of n samples in `form`. */
static size_t field_size(uint32_t form, uint32_t bits, uint32_t n)
{
    if (bits == 8) return form == 0 ? 1 : form == 1 ? 1 + (n + 1) / 2 : n;
    return form == 0 ? 2 : form == 1 ? 2 + (size_t)n : 2 * (size_t)n;
}

/* Stream bytes of the densities of n samples in form df. */
static size_t density_size(uint32_t df, uint32_t n, int wide)
{
    if (wide) return df == 0 ? 0 : df == 1 ? n : 2 * (size_t)n;
    return df == 0 ? 0 : df == 1 ? (n + 1) / 2 : n;
}

size_t vrc__packed_segment_size(uint32_t forms, uint32_t n, const vrc_cache *c)
{
    size_t size = density_size(forms & 3, n, vrc__wide_density(c->density_bits));
    if (vrc__packed_record_bytes(c)) {
        const vrc__store *store = vrc__store_for(c->storage);
        uint32_t f;
        for (f = 0; f < store->n_fields; f++)
            size += field_size((forms >> (2 + 2 * f)) & 3, store->field_bits[f], n);
    }
    return size;
}

void vrc__packed_init_sizes(vrc_cache *c)
{
    uint32_t forms;
    for (forms = 0; forms < 256; forms++) {
        size_t size = vrc__packed_segment_size(forms, VRC__SEGMENT, c);
        c->segment_bytes[forms] = (uint8_t)(size < 255 ? size : 255);
    }
}

static uint32_t get_field(const uint8_t *rec, uint32_t offset, uint32_t bits)
{
    return bits == 16 ? (uint32_t)rec[offset] | (uint32_t)rec[offset + 1] << 8 : rec[offset];
}

/* Write field values v[0..n) (8 or 16 bits) in their smallest form. */
static uint8_t *put_field(uint8_t *q, const uint32_t *v, uint32_t n, uint32_t bits, uint32_t *form)
{
    uint32_t lo = 0xFFFFFFFFu, hi = 0, j;
    for (j = 0; j < n; j++) {
        if (v[j] < lo) lo = v[j];
        if (v[j] > hi) hi = v[j];
    }
    *form = lo == hi ? 0 : hi - lo < (bits == 8 ? 16u : 256u) ? 1 : 2;
    if (*form < 2) {
        *q++ = (uint8_t)lo;
        if (bits == 16) *q++ = (uint8_t)(lo >> 8);
    }
    if (*form == 1 && bits == 8) {
        memset(q, 0, (n + 1) / 2);
        for (j = 0; j < n; j++) q[j >> 1] |= (uint8_t)((v[j] - lo) << ((j & 1) * 4));
        q += (n + 1) / 2;
    } else if (*form == 1) {
        for (j = 0; j < n; j++) *q++ = (uint8_t)(v[j] - lo);
    } else if (*form == 2) {
        for (j = 0; j < n; j++) {
            *q++ = (uint8_t)v[j];
            if (bits == 16) *q++ = (uint8_t)(v[j] >> 8);
        }
    }
    return q;
}

/* Write the densities dens[0..n), with min lo and max hi, in their
 * smallest form; *df gets the form. */
static uint8_t *put_densities(uint8_t *q, const uint32_t *dens, uint32_t n, uint32_t lo, uint32_t hi, int wide,
                              uint32_t *df)
{
    uint32_t j;
    *df = lo == hi ? 0 : hi - lo < (wide ? 256u : 16u) ? 1 : 2;
    if (*df == 1 && !wide) {
        memset(q, 0, (n + 1) / 2);
        for (j = 0; j < n; j++) q[j >> 1] |= (uint8_t)((dens[j] - lo) << ((j & 1) * 4));
        q += (n + 1) / 2;
    } else if (*df == 1) {
        for (j = 0; j < n; j++) *q++ = (uint8_t)(dens[j] - lo);
    } else if (*df == 2) {
        for (j = 0; j < n; j++) {
            *q++ = (uint8_t)dens[j];
            if (wide) *q++ = (uint8_t)(dens[j] >> 8);
        }
    }
    return q;
}

static size_t encode_segment(uint8_t *out, uint32_t *forms, const uint32_t *dens, uint32_t lo, uint32_t hi,
                             int wide, const uint8_t *recs, uint32_t n, const vrc__store *store, uint32_t bps)
{
    uint8_t *q = out;
    uint32_t df, f, j, offset = 0, v[VRC__SEGMENT], all;
    q = put_densities(q, dens, n, lo, hi, wide, &df);
    all = df;
    for (f = 0; bps && f < store->n_fields; f++) {
        uint32_t form;
        for (j = 0; j < n; j++) v[j] = get_field(recs + (size_t)j * bps, offset, store->field_bits[f]);
        q = put_field(q, v, n, store->field_bits[f], &form);
        all |= form << (2 + 2 * f);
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

    out = (uint8_t *)vrc__malloc_array((size_t)c->n_segments + 1, worst_segment);
    c->ray_byte = (uint64_t *)vrc__malloc_array(rays + 1, sizeof(uint64_t));
    if (wide) info16 = (uint16_t *)vrc__malloc_array((size_t)c->n_segments + 1, 3 * sizeof(uint16_t));
    else info = (uint8_t *)vrc__malloc_array((size_t)c->n_segments + 1, 3);
    if (!out || !c->ray_byte || (!info && !info16)) {
        free(info);
        free(info16);
        free(out);
        return vrc__error(VRC_ENOMEM, "vrc_cache_build: out of memory packing %llu samples",
                          (unsigned long long)c->n_samples);
    }
    for (r = 0; r < rays; r++) {
        uint64_t i = c->ray_sample[r], end = c->ray_sample[r + 1], g = c->ray_segment[r];
        c->ray_byte[r] = used;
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
    c->ray_byte[rays] = used;
    vrc__packed_init_sizes(c);
    shrunk = (uint8_t *)realloc(out, used ? used : 1);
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
    const uint32_t max_q = (1u << c->density_bits) - 1, small = wide ? 255 : 15;
    /* the forms a field may take: 0..2 for the fields the stream has */
    uint32_t field_forms = bps ? (c->storage == VRC_STORAGE_PRESHADE ? 0x3Fu : 0x0Fu) : 0x03u;
    vrc__seg sg;
    for (r = 0; r < rays; r++) {
        uint64_t g, at = c->ray_byte[r], end_byte = c->ray_byte[r + 1];
        if (end_byte < at || end_byte > c->packed_bytes)
            return vrc__error(VRC_EFORMAT, "packed stream: ray %zu has bad byte offsets", r);
        vrc__seg_start(&sg, c, r, 1);
        for (g = c->ray_segment[r]; g < c->ray_segment[r + 1]; g++) {
            uint64_t first = sg.next_first;
            uint32_t n = sg.ray_end - first < VRC__SEGMENT ? (uint32_t)(sg.ray_end - first) : VRC__SEGMENT, j;
            uint32_t lo = wide ? c->segment_range16[3 * g] : c->segment_range[3 * g];
            uint32_t hi = wide ? c->segment_range16[3 * g + 1] : c->segment_range[3 * g + 1];
            uint32_t forms = wide ? c->segment_range16[3 * g + 2] : c->segment_range[3 * g + 2], df = forms & 3;
            size_t size;
            if ((forms & ~field_forms) || df == 3 || ((forms >> 2) & 3) == 3 || ((forms >> 4) & 3) == 3)
                return vrc__error(VRC_EFORMAT, "packed stream: ray %zu segment %llu has bad forms 0x%x", r,
                                  (unsigned long long)g, (unsigned)forms);
            if (lo > hi || lo <= c->air_q || hi > max_q || (df == 0 && lo != hi) || (df == 1 && hi - lo > small))
                return vrc__error(VRC_EFORMAT, "packed stream: ray %zu segment %llu has a bad density range", r,
                                  (unsigned long long)g);
            size = vrc__packed_segment_size(forms, n, c);
            if (size > end_byte - at)
                return vrc__error(VRC_EFORMAT, "packed stream: ray %zu segment %llu passes the ray's bytes", r,
                                  (unsigned long long)g);
            /* decode it: densities inside the range, cube indices inside the cube */
            sg.p = c->packed + at;
            sg.index = g;
            sg.first = first;
            sg.n = n;
            if (wide) vrc__seg_decode(&sg, forms, lo, n, 1);
            else vrc__seg_decode(&sg, forms, lo, n, 0);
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
