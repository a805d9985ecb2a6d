/* lib/file_open.h - the one way libvrc opens a file for reading. */
#ifndef VRC_FILE_OPEN_H
#define VRC_FILE_OPEN_H

#include "internal.h"

#include <stdio.h>

/* Open `path` for reading without blocking (a FIFO would block open()
 * forever), refuse anything but a regular file, then hand back a blocking
 * FILE (close-on-exec) and the file's size. On failure *fp is NULL and the
 * error (VRC_EIO) names `what` (a prefix such as "vrc_cache_load", or NULL)
 * and the path. */
vrc_result vrc__file_open_read(const char *what, const char *path, FILE **fp, uint64_t *size);

#endif /* VRC_FILE_OPEN_H */
