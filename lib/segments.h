/* lib/segments.h - walk one ray's segments front to back, skipping those
 * whose densities are all transparent, for either encoding.
 *
 *     vrc__seg s;
 *     vrc__seg_start(&s, cache, ray, packed);
 *     while (vrc__seg_next(&s, visible_below, packed, wide))
 *         ... s.n samples: density vrc__seg_density(&s, j, wide) (s.dens[j]
 *             at 8 bits, s.dens16[j] at 12 and 16), record fields
 *             s.field[f][j * s.field_stride[f]]
 *
 * A field is read through a pointer and a stride: 0 for a constant, the
 * record size for interleaved records, 1 for a plane, so the PACKED forms
 * that need no decoding (raw, constant) are read in place.
 *
 * Skipping a segment whose densities the TF makes fully transparent changes
 * no pixel, so a composite over the visible segments equals one over all
 * samples. `packed` and `wide` (12 or 16 density bits) are compile-time
 * constants in the loops that use them. */
#ifndef VRC_SEGMENTS_H
#define VRC_SEGMENTS_H

#include "internal.h"

#include <string.h>

typedef struct vrc__seg {
    const vrc_cache *cache;
    uint64_t next;          /* next segment of the ray */
    uint64_t seg_end;       /* the ray's end segment */
    uint64_t next_first;    /* its first sample (global index) */
    uint64_t ray_end;       /* the ray's end sample */
    const uint8_t *p;       /* PACKED: the next segment's bytes */
    uint32_t record_bytes;  /* PACKED: bytes of one record in the stream (0: none) */
    uint32_t storage;
    uint32_t plain_record_bytes; /* PLAIN: bytes of one record in cache->shade (0: none) */
    /* the current segment */
    uint64_t index;         /* its global segment index */
    uint64_t first;         /* its first sample (global index) */
    uint32_t n;             /* its samples */
    const uint8_t *dens;    /* its n densities, contiguous (8 bits) */
    const uint16_t *dens16; /* the same at 12 and 16 bits */
    /* its record fields, when stored with it (PRESHADE: diffuse, specular
     * bytes; REFLECTION_CUBE: field 0 is the little-endian index) */
    const uint8_t *field[2];
    uint32_t field_stride[2];
    uint8_t dbuf[VRC__SEGMENT];
    uint16_t dbuf16[VRC__SEGMENT];
    uint8_t fbuf[2][VRC__SEGMENT * 2];
    uint8_t rbuf[VRC__SEGMENT * 2]; /* lazy shading's records */
} vrc__seg;

static VRC__ALWAYS_INLINE void vrc__seg_start(vrc__seg *s, const vrc_cache *c, size_t ray, const int packed)
{
    s->cache = c;
    s->next = vrc__offset(&c->ray_segment, ray);
    s->seg_end = vrc__offset(&c->ray_segment, ray + 1);
    s->next_first = s->ray_end = 0;
    s->field[0] = s->field[1] = NULL;
    s->field_stride[0] = s->field_stride[1] = 0;
    s->plain_record_bytes = 0;
    s->p = NULL;
    s->record_bytes = 0;
    s->storage = c->storage;
    /* most rays of a sparse view are empty: vrc__seg_next ends them at
     * once, reading nothing more */
    if (s->next == s->seg_end) return;
    s->next_first = vrc__offset(&c->ray_sample, ray);
    s->ray_end = vrc__offset(&c->ray_sample, ray + 1);
    /* Records in cache->shade (PLAIN, or PACKED with lazy shading), unless
     * still being shaded lazily: those come through lazy_shading.c. Both
     * shaded stores have 2-byte records. */
    s->plain_record_bytes = c->shade && !c->segment_state ? 2 : 0;
    if (packed) {
        s->p = c->packed + vrc__offset(&c->ray_byte, ray);
        s->record_bytes = c->stream_record_bytes; /* vrc__packed_record_bytes */
    }
}

/* 8 little-endian bytes at q (the stream is padded: see VRC__PACKED_PAD). */
static VRC__ALWAYS_INLINE uint64_t vrc__load_le64(const uint8_t *q)
{
    uint64_t w;
    memcpy(&w, q, 8);
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
    w = __builtin_bswap64(w);
#endif
    return w;
}

/* Bytes of n values of k bits, packed. */
static VRC__ALWAYS_INLINE uint32_t vrc__packed_bits_bytes(uint32_t n, uint32_t k)
{
    return (n * k + 7) >> 3;
}

/* The 8 fields of k (0..8) bits at bits j*k of w, one a byte (byte j), in
 * three halving steps rather than a shift a field. */
static VRC__ALWAYS_INLINE uint64_t vrc__spread8(uint64_t w, uint32_t k)
{
    const uint64_t m4 = ((uint64_t)1 << (4 * k)) - 1;
    const uint64_t m2 = (((uint64_t)1 << (2 * k)) - 1) * 0x0000000100000001ull;
    const uint64_t m1 = (((uint64_t)1 << k) - 1) * 0x0001000100010001ull;
    w = (w & m4) | ((w >> (4 * k)) & m4) << 32;
    w = (w & m2) | ((w >> (2 * k)) & m2) << 16;
    return (w & m1) | ((w >> k) & m1) << 8;
}

/* BMI2's pdep: the low bits of w, in order, at the set bits of m. For the
 * composite loops' AVX2 build only (composite_loop.h), which runs on CPUs
 * with BMI2 (its `bmi2` argument below); as inline assembly, so that the
 * builds for other CPUs compile it too. One instruction where the shifts
 * and masks of a field take several (PACKED 0.95x, 12 bits 0.87x). */
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <emmintrin.h>
#define VRC__HAVE_PDEP 1
static VRC__ALWAYS_INLINE uint64_t vrc__pdep64(uint64_t w, uint64_t m)
{
    uint64_t r;
    __asm__("pdepq %2, %1, %0" : "=r"(r) : "r"(w), "r"(m));
    return r;
}

/* vrc__spread8 by pdep: the same bits. */
static VRC__ALWAYS_INLINE uint64_t vrc__spread8_pdep(uint64_t w, uint32_t k)
{
    return vrc__pdep64(w, (((uint64_t)1 << k) - 1) * 0x0101010101010101ull);
}
#else
#define VRC__HAVE_PDEP 0
#endif

static VRC__ALWAYS_INLINE void vrc__store_le64(uint8_t *out, uint64_t w)
{
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
    w = __builtin_bswap64(w);
#endif
    memcpy(out, &w, 8);
}

/* 16 values of k (0..8) bits at q, plus base, into out[0..16) (those
 * past the field's n are unspecified): values 0..7 lie in the first 8
 * bytes, 8..15 in the 8 from byte k. No branch on k: k 0 gives the base,
 * 8 the raw bytes. The base is added to all 8 bytes at once: a valid
 * stream's values never pass 255 (a damaged one's may carry into the
 * next byte, which the loader's checks then see). Reads at most 16 bytes
 * from q (VRC__PACKED_PAD). */
static VRC__ALWAYS_INLINE void vrc__unpack8(uint8_t *out, const uint8_t *q, uint32_t k, uint32_t base,
                                            const int bmi2)
{
    const uint64_t b = (uint64_t)base * 0x0101010101010101ull;
#if VRC__HAVE_PDEP
    if (bmi2) {
        vrc__store_le64(out, vrc__spread8_pdep(vrc__load_le64(q), k) + b);
        vrc__store_le64(out + 8, vrc__spread8_pdep(vrc__load_le64(q + k), k) + b);
        return;
    }
#else
    (void)bmi2;
#endif
    vrc__store_le64(out, vrc__spread8(vrc__load_le64(q), k) + b);
    vrc__store_le64(out + 8, vrc__spread8(vrc__load_le64(q + k), k) + b);
}

/* n (<= 16) values of k (1..16) bits at q, plus base, into out[0..16):
 * four at a time from the 8 bytes holding them (4k + 4 <= 64 bits). */
static VRC__ALWAYS_INLINE void vrc__unpack16(uint16_t *out, const uint8_t *q, uint32_t k, uint32_t base, uint32_t n,
                                             const int bmi2)
{
    const uint64_t mask = ((uint64_t)1 << k) - 1;
    uint32_t g, j;
#if VRC__HAVE_PDEP
    if (bmi2) {
        /* a group's four values into four 16-bit lanes by one pdep; the base
         * added lane by lane (paddw wraps each lane as the loop below does) */
        const uint64_t lanes = mask * 0x0001000100010001ull;
        const __m128i b = _mm_set1_epi16((short)base);
        for (g = 0; 4 * g < n; g++) {
            const uint32_t bit = 4 * k * g;
            const uint64_t r = vrc__pdep64(vrc__load_le64(q + (bit >> 3)) >> (bit & 7), lanes);
            _mm_storel_epi64((__m128i *)(void *)(out + 4 * g), _mm_add_epi16(_mm_cvtsi64_si128((long long)r), b));
        }
        return;
    }
#else
    (void)bmi2;
#endif
    for (g = 0; 4 * g < n; g++) {
        uint32_t bit = 4 * k * g;
        uint64_t w = vrc__load_le64(q + (bit >> 3)) >> (bit & 7);
        for (j = 0; j < 4; j++) out[4 * g + j] = (uint16_t)(base + (uint32_t)((w >> (j * k)) & mask));
    }
}

/* Point field f at an 8-bit field of n samples in k bits at q: k 8 raw,
 * read in place; else a base byte and k-bit offsets, decoded; returns
 * the end of the field. */
static VRC__ALWAYS_INLINE const uint8_t *vrc__seg_field8(vrc__seg *s, int f, const uint8_t *q, uint32_t k,
                                                          uint32_t n, const int bmi2)
{
    s->field_stride[f] = 1;
    if (k >= 8) {
        s->field[f] = q;
        return q + n;
    }
    vrc__unpack8(s->fbuf[f], q + 1, k, q[0], bmi2);
    s->field[f] = s->fbuf[f];
    return q + 1 + vrc__packed_bits_bytes(n, k);
}

/* The density of sample j of the current segment. */
static VRC__ALWAYS_INLINE uint32_t vrc__seg_density(const vrc__seg *s, uint32_t j, const int wide)
{
    return wide ? (uint32_t)s->dens16[j] : (uint32_t)s->dens[j];
}

/* Decode the PACKED segment at s->p (see encoding_packed.c), whose
 * densities span lo..hi, and advance s->p past it. */
static VRC__ALWAYS_INLINE void vrc__seg_decode(vrc__seg *s, uint32_t forms, uint32_t lo, uint32_t hi, uint32_t n,
                                               const int wide, const int bmi2)
{
    const uint8_t *q = s->p;
    uint32_t kd = vrc__packed_density_bits(lo, hi, wide), j;
    if (wide) {
        /* always copied: the stream is not 2-byte aligned */
        if (kd == 0) {
            for (j = 0; j < n; j++) s->dbuf16[j] = (uint16_t)lo;
        } else {
            vrc__unpack16(s->dbuf16, q, kd, kd == 16 ? 0 : lo, n, bmi2);
            q += vrc__packed_bits_bytes(n, kd);
        }
        s->dens16 = s->dbuf16;
    } else if (kd >= 8) {
        s->dens = q;
        q += n;
    } else {
        vrc__unpack8(s->dbuf, q, kd, lo, bmi2);
        s->dens = s->dbuf;
        q += vrc__packed_bits_bytes(n, kd);
    }
    if (s->record_bytes) {
        if (s->storage == VRC_STORAGE_PRESHADE) {
            q = vrc__seg_field8(s, 0, q, forms & 15, n, bmi2);
            q = vrc__seg_field8(s, 1, q, forms >> 4, n, bmi2);
        } else { /* REFLECTION_CUBE: one 16-bit field, little-endian */
            uint32_t k = forms;
            if (k >= 16) {
                s->field[0] = q;
                s->field_stride[0] = 2;
                q += 2 * (size_t)n;
            } else if (k == 0) {
                s->field[0] = q;
                s->field_stride[0] = 0;
                q += 2;
            } else {
                uint16_t v[VRC__SEGMENT];
                vrc__unpack16(v, q + 2, k, (uint32_t)q[0] | (uint32_t)q[1] << 8, n, bmi2);
                for (j = 0; j < n; j++) {
                    s->fbuf[0][2 * j] = (uint8_t)v[j];
                    s->fbuf[0][2 * j + 1] = (uint8_t)(v[j] >> 8);
                }
                s->field[0] = s->fbuf[0];
                s->field_stride[0] = 2;
                q += 2 + vrc__packed_bits_bytes(n, k);
            }
        }
    }
    s->p = q;
}

/* Point the fields at interleaved 2-byte records. */
static VRC__ALWAYS_INLINE void vrc__seg_records(vrc__seg *s, const uint8_t *rec)
{
    s->field[0] = rec;
    s->field[1] = rec + 1;
    s->field_stride[0] = s->field_stride[1] = 2;
}

/* The same in a PACKED walk, whose PRESHADE fields are always planes
 * (stride 1, as the stream holds them), so that its loop indexes all three
 * arrays by the sample (store_preshade.c): the records of the n samples
 * are split into the two field buffers. Other stores: vrc__seg_records. */
static VRC__ALWAYS_INLINE void vrc__seg_records_packed(vrc__seg *s, const uint8_t *rec)
{
    uint32_t j;
    if (s->storage != VRC_STORAGE_PRESHADE) {
        vrc__seg_records(s, rec);
        return;
    }
    for (j = 0; j < s->n; j++) {
        s->fbuf[0][j] = rec[2 * j];
        s->fbuf[1][j] = rec[2 * j + 1];
    }
    s->field[0] = s->fbuf[0];
    s->field[1] = s->fbuf[1];
    s->field_stride[0] = s->field_stride[1] = 1;
}

/* The records of a lazily shaded segment, for a walk of either encoding. */
static VRC__ALWAYS_INLINE void vrc__seg_records_any(vrc__seg *s, const uint8_t *rec, const int packed)
{
    if (packed) vrc__seg_records_packed(s, rec);
    else vrc__seg_records(s, rec);
}

static VRC__ALWAYS_INLINE int vrc__seg_visible(const uint32_t *vb, uint32_t lo, uint32_t hi)
{
    return vb[hi + 1] != vb[lo];
}

/* 1 when ray r holds no visible density (or no sample): a composite leaves
 * it background without reading its segments. 0 without the ray index. */
static VRC__ALWAYS_INLINE int vrc__ray_hidden(const vrc_cache *c, size_t r, const uint32_t *vb, const int wide)
{
    if (wide) return c->ray_range16 && !vrc__seg_visible(vb, c->ray_range16[2 * r], c->ray_range16[2 * r + 1]);
    return c->ray_range && !vrc__seg_visible(vb, c->ray_range[2 * r], c->ray_range[2 * r + 1]);
}

/* Segment g's density range and (PACKED) its forms. */
static VRC__ALWAYS_INLINE void vrc__seg_range(const vrc_cache *c, uint64_t g, uint32_t *lo, uint32_t *hi,
                                              uint32_t *forms, const int packed, const int wide)
{
    const size_t at = (packed ? 3 : 2) * (size_t)g;
    if (wide) {
        const uint16_t *range = c->segment_range16 + at;
        *lo = range[0];
        *hi = range[1];
        *forms = packed ? range[2] : 0;
    } else {
        const uint8_t *range = c->segment_range + at;
        *lo = range[0];
        *hi = range[1];
        *forms = packed ? range[2] : 0;
    }
}

/* The stream bytes of a full PACKED segment: 2 a density bit, its records'
 * size from the table. (Inline, not vrc__packed_segment_size: across a call
 * the composite's accumulator would be kept in memory.) */
static VRC__ALWAYS_INLINE size_t vrc__packed_full_segment_bytes(const vrc_cache *c, uint32_t lo, uint32_t hi,
                                                                uint32_t forms, const int wide)
{
    return 2 * (size_t)vrc__packed_density_bits(lo, hi, wide) + c->segment_bytes[forms & 255];
}

/* Advance to the next segment holding a visible density; 0 at the end.
 * `bmi2` (a constant, 1 only in the composite loops' AVX2 build): a
 * PACKED segment's fields are unpacked by pdep. */
static VRC__ALWAYS_INLINE int vrc__seg_next_bmi2(vrc__seg *s, const uint32_t *vb, const int packed, const int wide,
                                                const int bmi2)
{
    const vrc_cache *c = s->cache;
    while (s->next < s->seg_end) {
        uint64_t left = s->ray_end - s->next_first;
        uint32_t n = left < VRC__SEGMENT ? (uint32_t)left : VRC__SEGMENT, lo, hi, forms;
        vrc__seg_range(c, s->next, &lo, &hi, &forms, packed, wide);
        s->index = s->next++;
        s->first = s->next_first;
        s->next_first += n;
        s->n = n;
        if (!packed) {
            if (!vrc__seg_visible(vb, lo, hi)) continue;
            if (wide) s->dens16 = c->density16 + s->first;
            else s->dens = c->density + s->first;
            if (s->plain_record_bytes) vrc__seg_records(s, c->shade + s->first * 2);
            return 1;
        } else {
            if (!vrc__seg_visible(vb, lo, hi)) {
                /* a shorter segment is the ray's last: the walk ends with it and reads
                 * s->p no more */
                if (n == VRC__SEGMENT) s->p += vrc__packed_full_segment_bytes(c, lo, hi, forms, wide);
                continue;
            }
            vrc__seg_decode(s, forms, lo, hi, n, wide, bmi2);
            if (!s->record_bytes && s->plain_record_bytes) vrc__seg_records_packed(s, c->shade + s->first * 2);
            return 1;
        }
    }
    return 0;
}

/* vrc__seg_next_bmi2 for any CPU. */
static VRC__ALWAYS_INLINE int vrc__seg_next(vrc__seg *s, const uint32_t *vb, const int packed, const int wide)
{
    return vrc__seg_next_bmi2(s, vb, packed, wide, 0);
}

/* Move to segment k of the ray (at most its end), visiting none before it:
 * a composite that resumes there. The segments before k are full ones. */
static VRC__ALWAYS_INLINE void vrc__seg_skip_to(vrc__seg *s, uint64_t k, const int packed, const int wide)
{
    if (k > s->seg_end) k = s->seg_end;
    s->next_first += (k - s->next) * VRC__SEGMENT;
    if (packed)
        for (; s->next < k; s->next++) {
            uint32_t lo, hi, forms;
            vrc__seg_range(s->cache, s->next, &lo, &hi, &forms, 1, wide);
            s->p += vrc__packed_full_segment_bytes(s->cache, lo, hi, forms, wide);
        }
    s->next = k;
}

/* The bins (bit q >> shift) of the levels [lo, hi]. */
static VRC__ALWAYS_INLINE uint64_t vrc__mask_range(uint32_t lo, uint32_t hi, uint32_t shift)
{
    uint32_t a = lo >> shift, b = hi >> shift;
    return (~(uint64_t)0 << a) & (~(uint64_t)0 >> (63 - b));
}

/* The bins of the ranges of segments [from, to) (those a walk skipped). */
static VRC__ALWAYS_INLINE uint64_t vrc__mask_skipped(const vrc_cache *c, uint64_t from, uint64_t to, uint32_t shift,
                                                     const int packed, const int wide)
{
    uint64_t m = 0, k;
    for (k = from; k < to; k++) {
        uint32_t lo, hi, forms;
        vrc__seg_range(c, k, &lo, &hi, &forms, packed, wide);
        m |= vrc__mask_range(lo, hi, shift);
    }
    return m;
}

/* vrc__seg_next with the encoding and depth read from the cache, for the
 * walks outside the composite's hot loops (reading rays, exports, lazy
 * shading of a whole cache). */
static inline int vrc__seg_next_any(vrc__seg *s, const uint32_t *vb)
{
    const int packed = s->cache->encoding == VRC_ENCODING_PACKED;
    if (vrc__wide_density(s->cache->density_bits))
        return packed ? vrc__seg_next(s, vb, 1, 1) : vrc__seg_next(s, vb, 0, 1);
    return packed ? vrc__seg_next(s, vb, 1, 0) : vrc__seg_next(s, vb, 0, 0);
}

#endif /* VRC_SEGMENTS_H */
