/* lib/decompress.h - compressed voxel data decoded into a buffer whose size
 * the header declares (decompress.c). Decoding stops there, so a
 * compression bomb costs no more than the declared size. */
#ifndef VRC_DECOMPRESS_H
#define VRC_DECOMPRESS_H

#include "internal.h"

/* Decompress zlib or gzip data (detected from its header) into exactly
 * dst_size bytes after discarding the first `skip` decompressed bytes.
 * The stream must end there. VRC_EUNSUPPORTED without zlib. */
vrc_result vrc__inflate_exact(const char *name, const unsigned char *src, size_t src_size,
                              uint64_t skip, unsigned char *dst, size_t dst_size);

/* The same for a bzip2 stream. VRC_EUNSUPPORTED without libbz2. */
vrc_result vrc__bunzip2_exact(const char *name, const unsigned char *src, size_t src_size,
                              uint64_t skip, unsigned char *dst, size_t dst_size);

#endif /* VRC_DECOMPRESS_H */
