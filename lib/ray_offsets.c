/* lib/ray_offsets.c - the narrow per-ray offsets of internal.h: a 64-bit
 * base per block of 32 rays and 16 or 32-bit offsets from it. */
#include "internal.h"

#include <stdlib.h>
#include <string.h>

static size_t blocks_of(size_t rays)
{
    return (rays >> VRC__OFFSET_SHIFT) + 1;
}

vrc_result vrc__offsets_make(vrc__offsets *o, const uint64_t *values, size_t rays, const char *what)
{
    size_t blocks = blocks_of(rays), r, width = 2, bytes;
    uint64_t span_max = 0;
    uint8_t *mem;
    uint64_t *base;
    memset(o, 0, sizeof *o);
    for (r = 0; r <= rays; r++) {
        uint64_t span = values[r] - values[r & ~(size_t)((1u << VRC__OFFSET_SHIFT) - 1)];
        if (span > span_max) span_max = span;
    }
    if (span_max > UINT32_MAX)
        return vrc__error(VRC_ELIMIT, "vrc_cache_build: %s: 32 rays span %llu entries, more than 32 bits hold",
                          what, (unsigned long long)span_max);
    if (span_max > UINT16_MAX) width = 4;
    if (!vrc__mul_size(rays + 1, width, &bytes) || !vrc__add_size(bytes, blocks * sizeof(uint64_t), &bytes))
        return vrc__error(VRC_ELIMIT, "vrc_cache_build: %s: too many rays", what);
    mem = (uint8_t *)vrc__malloc(bytes);
    if (!mem) return vrc__error(VRC_ENOMEM, "out of memory for the %s offsets", what);
    base = (uint64_t *)(void *)mem;
    for (r = 0; r < blocks; r++) base[r] = values[r << VRC__OFFSET_SHIFT];
    if (width == 2) {
        uint16_t *rel = (uint16_t *)(void *)(mem + blocks * sizeof(uint64_t));
        for (r = 0; r <= rays; r++) rel[r] = (uint16_t)(values[r] - base[r >> VRC__OFFSET_SHIFT]);
        o->rel16 = rel;
    } else {
        uint32_t *rel = (uint32_t *)(void *)(mem + blocks * sizeof(uint64_t));
        for (r = 0; r <= rays; r++) rel[r] = (uint32_t)(values[r] - base[r >> VRC__OFFSET_SHIFT]);
        o->rel32 = rel;
    }
    o->base = base;
    o->owned = mem;
    o->bytes = bytes;
    return VRC_OK;
}

static void swap_bytes(uint8_t *p, size_t n, size_t elem)
{
    size_t i, k;
    for (i = 0; i + elem <= n; i += elem)
        for (k = 0; k < elem / 2; k++) {
            uint8_t t = p[i + k];
            p[i + k] = p[i + elem - 1 - k];
            p[i + elem - 1 - k] = t;
        }
}

vrc_result vrc__offsets_view(vrc__offsets *o, void *data, uint64_t size, size_t rays, const char *what)
{
    const uint16_t one = 1;
    size_t blocks = blocks_of(rays), b;
    uint64_t head = (uint64_t)blocks * sizeof(uint64_t), entries = (uint64_t)rays + 1;
    uint8_t *mem = (uint8_t *)data;
    memset(o, 0, sizeof *o);
    if (size == head + 2 * entries) {
        o->rel16 = (const uint16_t *)(const void *)(mem + head);
    } else if (size == head + 4 * entries) {
        o->rel32 = (const uint32_t *)(const void *)(mem + head);
    } else {
        return vrc__error(VRC_EFORMAT, "the %s section has %llu bytes, fitting neither 16 nor 32-bit offsets "
                          "of %llu rays", what, (unsigned long long)size, (unsigned long long)rays);
    }
    if (*(const uint8_t *)&one != 1) { /* the file is little-endian */
        swap_bytes(mem, (size_t)head, 8);
        swap_bytes(mem + head, (size_t)(size - head), o->rel16 ? 2 : 4);
    }
    o->base = (const uint64_t *)(const void *)mem;
    o->bytes = size;
    /* one form per value: each block's first entry is its base */
    for (b = 0; b < blocks; b++) {
        size_t r = b << VRC__OFFSET_SHIFT;
        if ((o->rel16 ? o->rel16[r] : o->rel32[r]) != 0)
            return vrc__error(VRC_EFORMAT, "the %s offsets of block %zu do not start at its base", what, b);
    }
    return VRC_OK;
}

void vrc__offsets_free(vrc__offsets *o)
{
    free(o->owned);
    memset(o, 0, sizeof *o);
}
