/* lib/atomic_file.h - whole-or-nothing file writes (temporary + rename). */
#ifndef VRC_ATOMIC_FILE_H
#define VRC_ATOMIC_FILE_H

#include <stdio.h>

typedef struct vrc__atomic_file {
    const char *path;   /* the final name */
    char *tmp_path;     /* the temporary file being written */
    FILE *fp;           /* write here */
} vrc__atomic_file;

/* Create a temporary file beside `path` (which must stay valid). */
vrc_result vrc__atomic_open(vrc__atomic_file *f, const char *path);
/* Flush, sync and rename into place; on any failure the target is untouched. */
vrc_result vrc__atomic_commit(vrc__atomic_file *f);
/* Remove the temporary file. Safe after a failed open. */
void vrc__atomic_abort(vrc__atomic_file *f);

#endif /* VRC_ATOMIC_FILE_H */
