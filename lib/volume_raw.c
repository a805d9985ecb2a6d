/* lib/volume_raw.c - headerless voxels described by the load options. */
#include "volume_readers.h"

#include <string.h>

vrc_result vrc__raw_header_fits(const vrc__vload *lo, size_t need)
{
    size_t total;
    if (lo->raw_header_bytes > (uint64_t)((size_t)-1) ||
        !vrc__add_size((size_t)lo->raw_header_bytes, need, &total))
        return vrc__error(VRC_ELIMIT,
                          "%s: raw_header_bytes = %llu plus %zu voxel bytes overflow the file size",
                          lo->name, (unsigned long long)lo->raw_header_bytes, need);
    return VRC_OK;
}

vrc_result vrc__volume_parse_raw(vrc_volume **out, const unsigned char *data, size_t size,
                                 const vrc__vload *lo)
{
    vrc__vdesc d;
    size_t need;
    vrc_result rc;

    if (!lo->raw_type || !lo->raw_dims[0] || !lo->raw_dims[1] || !lo->raw_dims[2])
        return vrc__error(VRC_EINVAL, "%s: a raw volume needs raw_type and raw_dims", lo->name);
    memset(&d, 0, sizeof d);
    d.type = lo->raw_type;
    d.big_endian = lo->raw_big;
    memcpy(d.dims, lo->raw_dims, sizeof d.dims);
    rc = vrc__vdesc_bytes(lo, &d, &need);
    if (rc == VRC_OK) rc = vrc__raw_header_fits(lo, need);
    if (rc != VRC_OK) return rc;
    /* header_bytes may be near 2^64: compare without adding to it */
    if (lo->raw_header_bytes > (uint64_t)size || (uint64_t)size - lo->raw_header_bytes != (uint64_t)need)
        return vrc__error(VRC_EFORMAT,
                          "%s: %zu bytes, but %d x %d x %d %s voxels after a header of %llu bytes "
                          "need %llu",
                          lo->name, size, (int)d.dims[0], (int)d.dims[1], (int)d.dims[2],
                          vrc_file_voxel_type_name(d.type), (unsigned long long)lo->raw_header_bytes,
                          (unsigned long long)(lo->raw_header_bytes + need));
    return vrc__volume_from_bytes(out, lo, &d, data + lo->raw_header_bytes, need, NULL);
}
