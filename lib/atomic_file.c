/* lib/atomic_file.c - whole-or-nothing saves that respect what is at the
 * path: see atomic_file.h for the rules. */
#include "internal.h"
#include "atomic_file.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#ifndef O_CLOEXEC
#  define O_CLOEXEC 0
#endif

/* Links followed before giving up, as the kernel's own limit. */
#define MAX_LINKS 40

static char *dup_str(const char *s)
{
    size_t n = strlen(s) + 1;
    char *p = (char *)vrc__malloc(n);
    if (p) memcpy(p, s, n);
    return p;
}

/* The link's text resolved against the folder of the link itself. */
static char *link_destination(const char *link, const char *text)
{
    const char *slash = strrchr(link, '/');
    size_t dl = slash ? (size_t)(slash - link) + 1 : 0, tl = strlen(text), total;
    char *p;
    if (text[0] == '/') dl = 0;
    if (!vrc__add_size(dl, tl, &total) || !vrc__add_size(total, 1, &total)) return NULL;
    p = (char *)vrc__malloc(total);
    if (!p) return NULL;
    memcpy(p, link, dl);
    memcpy(p + dl, text, tl + 1);
    return p;
}

/* Follow `path` through its symlinks to the file a write lands on.
 * *exists: that file exists, and *st describes it. */
static vrc_result resolve_target(const char *path, char **out, struct stat *st, int *exists)
{
    char *cur = dup_str(path);
    int hops;
    *out = NULL;
    *exists = 0;
    if (!cur) return vrc__error(VRC_ENOMEM, "out of memory");
    for (hops = 0; hops <= MAX_LINKS; hops++) {
        char buf[4096], *next;
        ssize_t n;
        if (lstat(cur, st) != 0) {
            if (errno == ENOENT) { /* a new file, or where a dangling link points */
                *out = cur;
                return VRC_OK;
            }
            {
                vrc_result rc = vrc__error(VRC_EIO, "cannot write '%s': %s", cur, strerror(errno));
                free(cur);
                return rc;
            }
        }
        if (!S_ISLNK(st->st_mode)) {
            *exists = 1;
            *out = cur;
            return VRC_OK;
        }
        n = readlink(cur, buf, sizeof buf - 1);
        if (n < 0 || (size_t)n >= sizeof buf - 1) {
            vrc_result rc = vrc__error(VRC_EIO, "cannot write '%s': cannot read the link '%s': %s", path, cur,
                                       n < 0 ? strerror(errno) : "target too long");
            free(cur);
            return rc;
        }
        buf[n] = 0;
        next = link_destination(cur, buf);
        free(cur);
        if (!next) return vrc__error(VRC_ENOMEM, "out of memory");
        cur = next;
    }
    free(cur);
    return vrc__error(VRC_EIO, "cannot write '%s': more than %d symbolic links", path, MAX_LINKS);
}

static vrc_result refuse_kind(const char *path, const char *target, const char *kind)
{
    if (strcmp(path, target) == 0)
        return vrc__error(VRC_EIO, "cannot write '%s': it is %s", path, kind);
    return vrc__error(VRC_EIO, "cannot write '%s': it leads to '%s', which is %s", path, target, kind);
}

/* A character device or FIFO: open it now without blocking (a FIFO with no
 * reader fails with ENXIO instead of waiting), then stage into a tmpfile. */
static vrc_result open_special(vrc__atomic_file *f)
{
    int fd = open(f->target, O_WRONLY | O_NONBLOCK | O_CLOEXEC), fl;
    struct stat st;
    if (fd < 0) {
        if (errno == ENXIO)
            return vrc__error(VRC_EIO, "cannot write '%s': a FIFO with no reader", f->path);
        return vrc__error(VRC_EIO, "cannot write '%s': %s", f->path, strerror(errno));
    }
    if (fstat(fd, &st) != 0 || !(S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode))) {
        /* replaced by another kind of file since it was looked at */
        close(fd);
        return vrc__error(VRC_EIO, "cannot write '%s': it changed while being opened", f->path);
    }
    fl = fcntl(fd, F_GETFL);
    if (fl < 0 || fcntl(fd, F_SETFL, fl & ~O_NONBLOCK) != 0) {
        vrc_result rc = vrc__error(VRC_EIO, "cannot write '%s': %s", f->path, strerror(errno));
        close(fd);
        return rc;
    }
    f->fp = tmpfile();
    if (!f->fp) {
        vrc_result rc = vrc__error(VRC_EIO, "cannot write '%s': no temporary file: %s", f->path, strerror(errno));
        close(fd);
        return rc;
    }
    f->special_fd = fd;
    f->name = f->target;
    return VRC_OK;
}

/* A temporary file beside the target. Replacing a file: created private,
 * then given the old file's owner, group and mode. A new file: mode 0666
 * under the umask, as any file the user writes (mkstemp would make it 0600). */
static vrc_result open_temp(vrc__atomic_file *f, const struct stat *old)
{
    size_t n = strlen(f->target), cap;
    int fd = -1, attempt;
    if (!vrc__add_size(n, 24, &cap) || !(f->tmp_path = (char *)vrc__malloc(cap)))
        return vrc__error(VRC_ENOMEM, "out of memory");
    memcpy(f->tmp_path, f->target, n);
    for (attempt = 0; attempt < 100 && fd < 0; attempt++) {
        static unsigned long counter;
        unsigned long k = __atomic_add_fetch(&counter, 1, __ATOMIC_RELAXED);
        snprintf(f->tmp_path + n, 24, ".tmp-%05lx%04lx", (unsigned long)getpid() & 0xFFFFF, k & 0xFFFF);
        fd = open(f->tmp_path, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, old ? 0600 : 0666);
        if (fd < 0 && errno != EEXIST) break;
    }
    if (fd < 0) {
        vrc_result rc = vrc__error(VRC_EIO, "cannot create a temporary file beside '%s': %s", f->target,
                                   strerror(errno));
        free(f->tmp_path);
        f->tmp_path = NULL;
        return rc;
    }
    if (old) {
        mode_t mode = old->st_mode & 07777;
        struct stat now;
        /* chown first: it clears set-id bits. Without the right to give the
         * file its owner, it keeps ours and loses any set-id bit. */
        if (fstat(fd, &now) == 0 && (now.st_uid != old->st_uid || now.st_gid != old->st_gid) &&
            fchown(fd, old->st_uid, old->st_gid) != 0)
            mode &= 0777;
        if (fchmod(fd, mode) != 0) { /* keep going: the content matters more */ }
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
    f->name = f->tmp_path;
    return VRC_OK;
}

vrc_result vrc__atomic_open(vrc__atomic_file *f, const char *path)
{
    struct stat st;
    int exists;
    vrc_result rc;
    memset(f, 0, sizeof *f);
    f->path = path;
    f->special_fd = -1;
    /* What the kernel reaches through the path, links followed. A FIFO or
     * a character device is written through the path itself: that also
     * covers the links of /proc/self/fd and /dev/stdout, whose text
     * ("pipe:[123]", "socket:[45]") names no file to follow. */
    if (stat(path, &st) == 0 && (S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode) || S_ISSOCK(st.st_mode))) {
        if (S_ISSOCK(st.st_mode)) {
            struct stat lst;
            if (lstat(path, &lst) == 0 && S_ISLNK(lst.st_mode))
                return vrc__error(VRC_EIO, "cannot write '%s': it leads to a socket", path);
            return refuse_kind(path, path, "a socket or other special file");
        }
        if (!(f->target = dup_str(path))) return vrc__error(VRC_ENOMEM, "out of memory");
        rc = open_special(f);
        if (rc != VRC_OK) {
            free(f->target);
            f->target = NULL;
        }
        return rc;
    }
    rc = resolve_target(path, &f->target, &st, &exists);
    if (rc != VRC_OK) return rc;
    if (!exists || S_ISREG(st.st_mode)) rc = open_temp(f, exists ? &st : NULL);
    else if (S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode)) rc = open_special(f);
    else if (S_ISDIR(st.st_mode)) rc = refuse_kind(path, f->target, "a directory");
    else if (S_ISBLK(st.st_mode)) rc = refuse_kind(path, f->target, "a block device (vrc does not write disks)");
    else rc = refuse_kind(path, f->target, "a socket or other special file");
    if (rc != VRC_OK) {
        free(f->target);
        f->target = NULL;
    }
    return rc;
}

/* Sync the folder holding `path`, so the rename itself survives a crash.
 * Best effort: some file systems refuse to sync a folder. */
static void sync_dir_of(const char *path)
{
    const char *slash = strrchr(path, '/');
    char *dir;
    int fd;
    if (!slash) {
        fd = open(".", O_RDONLY | O_CLOEXEC);
    } else {
        size_t n = slash == path ? 1 : (size_t)(slash - path);
        if (!(dir = (char *)vrc__malloc(n + 1))) return;
        memcpy(dir, path, n);
        dir[n] = 0;
        fd = open(dir, O_RDONLY | O_CLOEXEC);
        free(dir);
    }
    if (fd >= 0) {
        (void)fsync(fd);
        close(fd);
    }
}

/* Copy the staged bytes into the special file. */
static vrc_result copy_to_special(vrc__atomic_file *f)
{
    char buf[65536];
    size_t n;
    if (fflush(f->fp) != 0 || ferror(f->fp) || fseek(f->fp, 0, SEEK_SET) != 0)
        return vrc__error(VRC_EIO, "cannot write '%s': %s", f->path, strerror(errno));
    while ((n = fread(buf, 1, sizeof buf, f->fp)) > 0) {
        size_t done = 0;
        while (done < n) {
            ssize_t w = write(f->special_fd, buf + done, n - done);
            if (w < 0 && errno == EINTR) continue;
            if (w <= 0) return vrc__error(VRC_EIO, "cannot write '%s': %s", f->path, w < 0 ? strerror(errno) : "no progress");
            done += (size_t)w;
        }
    }
    if (ferror(f->fp)) return vrc__error(VRC_EIO, "cannot write '%s': the staged data cannot be read back", f->path);
    /* devices and FIFOs need not support fsync */
    if (fsync(f->special_fd) != 0 && errno != EINVAL && errno != EROFS && errno != ENOTSUP)
        return vrc__error(VRC_EIO, "cannot write '%s': %s", f->path, strerror(errno));
    return VRC_OK;
}

vrc_result vrc__atomic_commit(vrc__atomic_file *f)
{
    vrc_result rc = VRC_OK;
    int failed, err = 0;
    if (f->special_fd >= 0) {
        rc = copy_to_special(f);
        if (close(f->special_fd) != 0 && rc == VRC_OK)
            rc = vrc__error(VRC_EIO, "cannot write '%s': %s", f->path, strerror(errno));
        f->special_fd = -1;
        fclose(f->fp);
        f->fp = NULL;
        vrc__atomic_abort(f);
        return rc;
    }
    failed = ferror(f->fp) != 0;
    if (failed) err = EIO;
    if (fflush(f->fp) != 0 && !failed) failed = 1, err = errno;
    if (!failed && fsync(fileno(f->fp)) != 0) failed = 1, err = errno;
    if (fclose(f->fp) != 0 && !failed) failed = 1, err = errno;
    f->fp = NULL;
    if (failed) {
        rc = vrc__error(VRC_EIO, "cannot write '%s': %s", f->path, strerror(err));
    } else if (rename(f->tmp_path, f->target) != 0) {
        rc = vrc__error(VRC_EIO, "cannot rename the temporary file to '%s': %s", f->target, strerror(errno));
    } else {
        sync_dir_of(f->target);
        free(f->tmp_path); /* renamed: nothing left to remove */
        f->tmp_path = NULL;
    }
    vrc__atomic_abort(f);
    return rc;
}

void vrc__atomic_abort(vrc__atomic_file *f)
{
    if (f->fp) fclose(f->fp);
    if (f->special_fd >= 0) close(f->special_fd);
    if (f->tmp_path) {
        unlink(f->tmp_path);
        free(f->tmp_path);
    }
    free(f->target);
    memset(f, 0, sizeof *f);
    f->special_fd = -1;
}
