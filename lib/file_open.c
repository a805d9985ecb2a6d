/* lib/file_open.c - open for reading: regular files only, never blocking.
 *
 * fopen() of a FIFO blocks until a writer appears, before any fstat could
 * refuse it. So the file is opened with O_NONBLOCK (which makes open()
 * return at once for a FIFO and is harmless for a regular file), checked
 * with fstat, and only then switched back to blocking reads. */
#include "file_open.h"

#include <errno.h>
#include <fcntl.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#ifndef O_CLOEXEC
#  define O_CLOEXEC 0
#endif

static const char *kind_of(mode_t m)
{
    if (S_ISDIR(m)) return "a directory";
    if (S_ISFIFO(m)) return "a FIFO";
    if (S_ISCHR(m)) return "a character device";
    if (S_ISBLK(m)) return "a block device";
#ifdef S_ISSOCK
    if (S_ISSOCK(m)) return "a socket";
#endif
    return "not a regular file";
}

vrc_result vrc__file_open_read(const char *what, const char *path, FILE **fp, uint64_t *size)
{
    const char *pre = what ? what : "", *sep = what ? ": " : "";
    struct stat st;
    int fd, fl;

    *fp = NULL;
    *size = 0;
    fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0)
        return vrc__error(VRC_EIO, "%s%s'%s': cannot open: %s", pre, sep, path, strerror(errno));
    if (fstat(fd, &st) != 0) {
        vrc_result rc = vrc__error(VRC_EIO, "%s%s'%s': cannot stat: %s", pre, sep, path, strerror(errno));
        close(fd);
        return rc;
    }
    if (!S_ISREG(st.st_mode)) {
        close(fd);
        return vrc__error(VRC_EIO, "%s%s'%s' is not a regular file (%s)", pre, sep, path,
                          kind_of(st.st_mode));
    }
    fl = fcntl(fd, F_GETFL);
    if (fl < 0 || fcntl(fd, F_SETFL, fl & ~O_NONBLOCK) != 0) {
        vrc_result rc = vrc__error(VRC_EIO, "%s%s'%s': %s", pre, sep, path, strerror(errno));
        close(fd);
        return rc;
    }
    *fp = fdopen(fd, "rb");
    if (!*fp) {
        vrc_result rc = vrc__error(VRC_EIO, "%s%s'%s': cannot open: %s", pre, sep, path, strerror(errno));
        close(fd);
        return rc;
    }
    *size = (uint64_t)st.st_size;
    return VRC_OK;
}
