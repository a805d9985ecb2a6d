/* lib/volume_readers.h - the entry points of the volume readers, called by
 * the dispatcher (volume_file.c); each reader defines its own. */
#ifndef VRC_VOLUME_READERS_H
#define VRC_VOLUME_READERS_H

#include "volume_read.h"

/* The parsers: `data` is a whole header file (NRRD, MetaImage) or the raw
 * voxels with their header bytes. */
vrc_result vrc__volume_parse_nrrd(vrc_volume **out, const unsigned char *data, size_t size,
                                  const vrc__vload *lo);
vrc_result vrc__volume_parse_metaimage(vrc_volume **out, const unsigned char *data, size_t size,
                                       const vrc__vload *lo);
vrc_result vrc__volume_parse_raw(vrc_volume **out, const unsigned char *data, size_t size,
                                 const vrc__vload *lo);

/* VRC_ELIMIT unless raw_header_bytes + need fits in 64 bits and in a
 * size_t (a header near 2^64 would otherwise wrap the size check). */
vrc_result vrc__raw_header_fits(const vrc__vload *lo, size_t need);

/* Looks like a MetaImage header: its first key is a MetaImage key. */
int vrc__looks_like_metaimage(const unsigned char *data, size_t size);

#endif /* VRC_VOLUME_READERS_H */
