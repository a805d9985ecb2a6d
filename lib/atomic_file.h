/* lib/atomic_file.h - saves that never destroy what stands at their path.
 *
 * What is at the path decides how it is written:
 * - nothing, or a regular file: a temporary file beside it (in the same
 *   folder) is written, synced and renamed over it, so the path holds the
 *   whole old file or the whole new one. A replaced file keeps its mode
 *   and, where the process may, its owner and group.
 * - a symlink (or a chain of them, dangling or not): the same, applied to
 *   the file the chain leads to; the links stay links.
 * - a character device or a FIFO: written through, never renamed over (a
 *   FIFO without a reader is refused at once, not waited for). The data is
 *   staged in an anonymous temporary file and copied at commit, so every
 *   writer may seek.
 * - a directory, a socket or a block device: refused (VRC_EIO). */
#ifndef VRC_ATOMIC_FILE_H
#define VRC_ATOMIC_FILE_H

#include <stdio.h>

typedef struct vrc__atomic_file {
    const char *path;   /* the name given (must stay valid) */
    char *target;       /* the file finally written: path, or where its links lead */
    char *tmp_path;     /* the temporary file beside target; NULL for a special file */
    const char *name;   /* the file being written, for messages and libraries that want a name */
    FILE *fp;           /* write here (seekable) */
    int special_fd;     /* >= 0: the device or FIFO that commit copies fp into */
} vrc__atomic_file;

/* Decide how `path` is written and open fp. */
vrc_result vrc__atomic_open(vrc__atomic_file *f, const char *path);
/* Flush, sync and rename into place (or copy into the special file); on
 * any failure a regular target is untouched and the temporary removed. */
vrc_result vrc__atomic_commit(vrc__atomic_file *f);
/* Drop what was written. Safe after a failed open. */
void vrc__atomic_abort(vrc__atomic_file *f);

#endif /* VRC_ATOMIC_FILE_H */
