/* lib/volume_read.h - what the volume readers (volume_nrrd.c,
 * volume_metaimage.c, volume_raw.c) and the dispatcher (volume_file.c)
 * share; implemented in volume_read.c. */
#ifndef VRC_VOLUME_READ_H
#define VRC_VOLUME_READ_H

#include "internal.h"
#include "volume_file.h"

#include <stdio.h>

/* Options with defaults filled in. */
typedef struct vrc__vload {
    uint32_t format;
    uint32_t flags;          /* VRC_VOLUME_LOAD_* */
    uint32_t raw_type;
    int raw_big;
    int32_t raw_dims[3];
    uint64_t raw_header_bytes;
    double spacing[3];       /* 0 = keep the file's (or 1 for raw) */
    double window[2];        /* both 0 = default */
    uint64_t max_voxels;
    const char *base_dir;    /* folder of detached data files; NULL = refuse them */
    const char *name;        /* the file for messages: a path or "<memory>" */
} vrc__vload;

/* What a header says about its voxels. */
typedef struct vrc__vdesc {
    uint32_t type;           /* vrc_file_voxel_type */
    int big_endian;
    int32_t dims[3];
    double spacing[3];       /* 0 = 1 */
    /* Orientation from the header: the world space (a vrc_space), and,
     * when has_geometry, the index-to-world matrix (columns, spacing
     * included) and the world position of voxel (0, 0, 0). */
    uint32_t space;
    int has_geometry;
    double directions[9];
    double origin[3];
} vrc__vdesc;

/* Bytes of one voxel of a vrc_file_voxel_type; 0 if unknown. */
size_t vrc__file_voxel_size(uint32_t type);

/* Check dims (each >= 2) against max_voxels, and the header's geometry as
 * vrc_volume_set_geometry would (a malformed file, VRC_EFORMAT);
 * *nbytes = the voxel bytes. */
vrc_result vrc__vdesc_bytes(const vrc__vload *lo, const vrc__vdesc *d, size_t *nbytes);

/* Make the volume from exactly the voxel bytes of `d`, converting,
 * byte-swapping and applying the window and spacing of the options.
 * `bytes` is borrowed; if `owned` is non-NULL it is a malloc'd buffer
 * holding `bytes` that the function may reuse or frees in any case. */
vrc_result vrc__volume_from_bytes(vrc_volume **out, const vrc__vload *lo, const vrc__vdesc *d,
                                  const void *bytes, size_t nbytes, void *owned);

/* The result of reading a detached data file, with a message that names
 * `header` (format and line) and `path` but no size or voxel value of the
 * data file (volume_data_file.c). VRC_EIO and VRC_EUNSUPPORTED keep
 * theirs. */
vrc_result vrc__data_file_error(vrc_result rc, const char *header, const char *format, int line,
                                const char *path);

/* Read a whole file; VRC_ELIMIT past max_bytes, VRC_EIO naming it. */
vrc_result vrc__read_file(const char *path, uint64_t max_bytes, unsigned char **data,
                          size_t *size);

/* The last `tail` bytes of a file whose first `lines` lines come before
 * them: a data file read with 'byte skip: -1' or 'HeaderSize = -1' takes
 * memory for the voxels, not for the whole file. VRC_EFORMAT when the
 * file has fewer lines, or too few bytes after them; VRC_EIO naming it. */
vrc_result vrc__read_file_tail(const char *path, uint64_t lines, size_t tail, unsigned char **data,
                               size_t *size);

/* dir + "/" + name, or name when it is absolute or dir is empty; malloc'd
 * (NULL when out of memory). */
char *vrc__path_join(const char *dir, const char *name);
/* The folder of a path ("." if none); malloc'd. */
char *vrc__path_dir(const char *path);

/* Case-insensitive equality of a string and [s, s + n). */
int vrc__strn_ieq(const char *s, size_t n, const char *lit);

/* Warnings of the current load (what a file got wrong that vrc read
 * anyway): cleared when a load starts, read with vrc_volume_load_warning. */
void vrc__load_warning_clear(void);
void vrc__load_warn(const char *fmt, ...) VRC__PRINTF(1, 2);

/* Slack allowed for headers when reading whole files. */
#define VRC__HEADER_SLACK ((uint64_t)1 << 26)

#endif /* VRC_VOLUME_READ_H */
