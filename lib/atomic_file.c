/* lib/atomic_file.c - write a file whole or not at all: write a temporary
 * file beside the target, flush it, then rename it into place. */
#include "internal.h"
#include "atomic_file.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

vrc_result vrc__atomic_open(vrc__atomic_file *f, const char *path)
{
    size_t n = strlen(path);
    int fd, attempt;
    memset(f, 0, sizeof *f);
    f->path = path;
    f->tmp_path = (char *)vrc__malloc(n + 24);
    if (!f->tmp_path) return vrc__error(VRC_ENOMEM, "out of memory");
    memcpy(f->tmp_path, path, n);
    /* O_EXCL under a fresh name, with mode 0666 so the umask applies as for
     * any file the user writes (mkstemp would make it 0600) */
    fd = -1;
    for (attempt = 0; attempt < 100 && fd < 0; attempt++) {
        static unsigned long counter;
        unsigned long k = __atomic_add_fetch(&counter, 1, __ATOMIC_RELAXED);
        snprintf(f->tmp_path + n, 24, ".tmp-%05lx%04lx", (unsigned long)getpid() & 0xFFFFF, k & 0xFFFF);
        fd = open(f->tmp_path, O_WRONLY | O_CREAT | O_EXCL, 0666);
        if (fd < 0 && errno != EEXIST) break;
    }
    if (fd < 0) {
        vrc_result rc = vrc__error(VRC_EIO, "cannot create a temporary file beside '%s': %s", path,
                                   strerror(errno));
        free(f->tmp_path);
        f->tmp_path = NULL;
        return rc;
    }
    f->fp = fdopen(fd, "wb");
    if (!f->fp) {
        vrc_result rc = vrc__error(VRC_EIO, "cannot open '%s': %s", f->tmp_path, strerror(errno));
        close(fd);
        unlink(f->tmp_path);
        free(f->tmp_path);
        f->tmp_path = NULL;
        return rc;
    }
    return VRC_OK;
}

vrc_result vrc__atomic_commit(vrc__atomic_file *f)
{
    vrc_result rc = VRC_OK;
    int failed = ferror(f->fp) != 0;
    if (fflush(f->fp) != 0) failed = 1;
    if (!failed && fsync(fileno(f->fp)) != 0) failed = 1;
    if (fclose(f->fp) != 0) failed = 1;
    f->fp = NULL;
    if (failed) {
        rc = vrc__error(VRC_EIO, "cannot write '%s': %s", f->path, strerror(errno));
        unlink(f->tmp_path);
    } else if (rename(f->tmp_path, f->path) != 0) {
        rc = vrc__error(VRC_EIO, "cannot rename the temporary file to '%s': %s", f->path, strerror(errno));
        unlink(f->tmp_path);
    }
    free(f->tmp_path);
    f->tmp_path = NULL;
    return rc;
}

void vrc__atomic_abort(vrc__atomic_file *f)
{
    if (f->fp) fclose(f->fp);
    if (f->tmp_path) {
        unlink(f->tmp_path);
        free(f->tmp_path);
    }
    memset(f, 0, sizeof *f);
}
