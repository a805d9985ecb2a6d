/* fuzz/fuzz_volume_raw.c - the raw volume loader (vrc_volume_load_memory
 * with raw_type, raw_dims, raw_endian and raw_header_bytes) on arbitrary
 * options and bytes.
 *
 * The first 16 bytes are the options, the rest is the file:
 *   0 raw_type % 10 (0 and 9 are invalid)   1 raw_endian % 4 (3 invalid)
 *   2-4 dims as int8 (negative, 0 and 1 are invalid)
 *   5 flags: 1 dims * 2^24 (overflowing counts), 2 header_bytes from all
 *     of bytes 6-13 (near 2^64), else byte 6 alone; 4 format RAW, else by
 *     content (raw_type set); 8 a window from bytes 14-15
 * Whatever loads must have the asked dims and exactly header + voxel
 * bytes; a refusal must leave *out NULL. */
#include "vrc.h"

#include <stddef.h>
#include <stdint.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static const uint64_t type_bytes[10] = { 0, 1, 1, 2, 2, 4, 4, 4, 8, 0 };

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    vrc_volume_load_options o = VRC_VOLUME_LOAD_OPTIONS_INIT;
    vrc_volume *v = NULL;
    vrc_result rc;
    int a;

    if (size < 16) return 0;
    o.raw_type = data[0] % 10;
    o.raw_endian = data[1] % 4;
    for (a = 0; a < 3; a++) {
        o.raw_dims[a] = (int8_t)data[2 + a];
        if (data[5] & 1) o.raw_dims[a] *= 1 << 24;
    }
    if (data[5] & 2) {
        for (a = 0; a < 8; a++) o.raw_header_bytes |= (uint64_t)data[6 + a] << (8 * a);
    } else {
        o.raw_header_bytes = data[6];
    }
    if (data[5] & 4) o.format = VRC_VOLUME_FORMAT_RAW;
    if (data[5] & 8) {
        o.window[0] = (int8_t)data[14];
        o.window[1] = (int8_t)data[15];
    }
    o.max_voxels = (uint64_t)1 << 20;
    data += 16;
    size -= 16;

    rc = vrc_volume_load_memory(&v, data, size, &o);
    if (rc == VRC_OK) {
        int32_t dims[3];
        uint64_t n;
        if (!v) __builtin_trap();
        vrc_volume_dims(v, dims);
        for (a = 0; a < 3; a++)
            if (dims[a] != o.raw_dims[a] || dims[a] < 2) __builtin_trap();
        n = (uint64_t)dims[0] * (uint64_t)dims[1] * (uint64_t)dims[2];
        if (o.raw_header_bytes > size || n * type_bytes[o.raw_type] != size - o.raw_header_bytes)
            __builtin_trap();
    } else if (v != NULL) {
        __builtin_trap();
    }
    vrc_volume_free(v);
    return 0;
}
