/* tests/test_save_paths.c - finding 2 of issue 9: a save never destroys
 * what stands at its path. For every writer (cache save, PNG, EXR, deep
 * EXR): a new file; a replaced file keeps its mode (read-only too) and its
 * owner; a symlink, a chain of them and a dangling one stay links while
 * their target is replaced (a loop of links is refused); a FIFO and a (fake, mknod-made) character
 * device are written through and stay what they are; a FIFO without a
 * reader, a directory and a socket are refused; a pipe or socket reached
 * through /proc/self/fd (as /dev/stdout) is written through or refused
 * likewise; a failed write leaves the
 * old file intact and no temporary file. Real /dev nodes are never used. */
#define _POSIX_C_SOURCE 200809L
#define _DEFAULT_SOURCE /* mknod, makedev */
#include "check.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/time.h>
#include <sys/un.h>
#include <time.h>
#include <unistd.h>

static char tmp_dir[200];

enum { W_CACHE, W_PNG, W_EXR, W_DEEP_EXR, N_WRITERS };
static const char *const writer_names[N_WRITERS] = { "cache save", "PNG", "EXR", "deep EXR" };
static const int writer_built[N_WRITERS] = {
    1,
#if defined(VRC_TEST_HAVE_PNG)
    1,
#else
    0,
#endif
#if defined(VRC_TEST_HAVE_EXR)
    1, 1,
#else
    0, 0,
#endif
};

typedef struct subjects {
    vrc_cache *cache;
    vrc_image *image;
    vrc_tf *tf;
} subjects;

static vrc_result save(const subjects *s, int writer, const char *path)
{
    switch (writer) {
    case W_CACHE: return vrc_cache_save(s->cache, path, NULL);
    case W_PNG: return vrc_image_write_png(s->image, path, NULL);
    case W_EXR: return vrc_image_write_exr(s->image, path, NULL);
    default: return vrc_export_deep_exr(s->cache, s->tf, path, NULL);
    }
}

static void in_tmp(char *out, size_t cap, const char *name)
{
    snprintf(out, cap, "%s/%s", tmp_dir, name);
}

static uint8_t *slurp(const char *path, size_t *size)
{
    int fd = open(path, O_RDONLY);
    size_t cap = 4096, n = 0;
    uint8_t *buf = (uint8_t *)malloc(cap);
    ssize_t r;
    *size = 0;
    if (fd < 0) {
        free(buf);
        return NULL;
    }
    while ((r = read(fd, buf + n, cap - n)) > 0) {
        n += (size_t)r;
        if (n == cap) buf = (uint8_t *)realloc(buf, cap *= 2);
    }
    close(fd);
    *size = n;
    return buf;
}

static int same_bytes(const char *path, const uint8_t *want, size_t n)
{
    size_t m = 0;
    uint8_t *b = slurp(path, &m);
    int same = b && m == n && memcmp(b, want, n) == 0;
    free(b);
    return same;
}

static int put_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "wb");
    int ok = f && fputs(text, f) >= 0;
    return f && fclose(f) == 0 && ok;
}

static int temp_files_left(void)
{
    DIR *d = opendir(tmp_dir);
    struct dirent *e;
    int n = 0;
    if (!d) return -1;
    while ((e = readdir(d)) != NULL)
        if (strstr(e->d_name, ".tmp-")) n++;
    closedir(d);
    return n;
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

/* ---- a FIFO reader that drains whatever a writer sends ------------------- */

typedef struct drain {
    int fd;
    int writer_done; /* atomic: the save has returned */
    uint8_t *buf;
    size_t n, cap;
} drain;

static void *drain_main(void *arg)
{
    drain *d = (drain *)arg;
    for (;;) {
        ssize_t r;
        int done = __atomic_load_n(&d->writer_done, __ATOMIC_ACQUIRE);
        if (d->n == d->cap) d->buf = (uint8_t *)realloc(d->buf, d->cap = d->cap ? 2 * d->cap : 65536);
        r = read(d->fd, d->buf + d->n, d->cap - d->n);
        if (r > 0) {
            d->n += (size_t)r;
            continue;
        }
        if (r == 0 || errno == EAGAIN) {
            if (done) break; /* nothing more after the save returned */
            usleep(1000);
            continue;
        }
        break;
    }
    return NULL;
}

/* ---- the cases, for one writer ------------------------------------------- */

static void case_regular(const subjects *s, int w, const uint8_t *ref, size_t ref_n)
{
    char path[400];
    struct stat st;
    in_tmp(path, sizeof path, "replaced");

    /* mode and owner kept (owner only when we may give it away: root) */
    CHECK(put_text(path, "old"));
    CHECK(chmod(path, 0640) == 0);
    if (geteuid() == 0) CHECK(chown(path, 4321, 4322) == 0);
    CHECK_OK(save(s, w, path));
    CHECK(stat(path, &st) == 0 && (st.st_mode & 07777) == 0640);
    if (geteuid() == 0) CHECK(st.st_uid == 4321 && st.st_gid == 4322);
    else printf("  %s: owner kept: not checked (not root)\n", writer_names[w]);
    CHECK(same_bytes(path, ref, ref_n));

    /* a read-only file is replaced and stays read-only */
    CHECK(chmod(path, 0444) == 0);
    CHECK_OK(save(s, w, path));
    CHECK(stat(path, &st) == 0 && (st.st_mode & 07777) == 0444);
    CHECK(same_bytes(path, ref, ref_n));
    CHECK(unlink(path) == 0);
    CHECK(temp_files_left() == 0);
}

static void case_symlinks(const subjects *s, int w, const uint8_t *ref, size_t ref_n)
{
    char target[400], link1[400], link2[400], text[64], dangling[400], missing[400];
    struct stat st;
    ssize_t n;
    in_tmp(target, sizeof target, "target.bin");
    in_tmp(link1, sizeof link1, "link1");
    in_tmp(link2, sizeof link2, "link2");
    in_tmp(dangling, sizeof dangling, "dangling");
    in_tmp(missing, sizeof missing, "not-yet");

    /* link2 -> link1 -> target.bin (relative links) */
    CHECK(put_text(target, "old target"));
    CHECK(symlink("target.bin", link1) == 0);
    CHECK(symlink("link1", link2) == 0);
    CHECK_OK(save(s, w, link1));
    CHECK(lstat(link1, &st) == 0 && S_ISLNK(st.st_mode));
    CHECK(same_bytes(target, ref, ref_n));
    CHECK(put_text(target, "old target"));
    CHECK_OK(save(s, w, link2));
    CHECK(lstat(link2, &st) == 0 && S_ISLNK(st.st_mode));
    CHECK(lstat(link1, &st) == 0 && S_ISLNK(st.st_mode));
    n = readlink(link2, text, sizeof text - 1);
    CHECK(n == 5 && memcmp(text, "link1", 5) == 0);
    CHECK(same_bytes(target, ref, ref_n));

    /* a dangling link: its target is created, the link kept */
    CHECK(symlink(missing, dangling) == 0); /* absolute */
    CHECK_OK(save(s, w, dangling));
    CHECK(lstat(dangling, &st) == 0 && S_ISLNK(st.st_mode));
    CHECK(lstat(missing, &st) == 0 && S_ISREG(st.st_mode));
    CHECK(same_bytes(missing, ref, ref_n));

    /* a loop of links: refused, both stay links */
    unlink(link2);
    unlink(link1);
    CHECK(symlink("link2", link1) == 0);
    CHECK(symlink("link1", link2) == 0);
    CHECK_RC(save(s, w, link1), VRC_EIO);
    CHECK(strstr(vrc_error_message(), "symbolic links") != NULL);
    CHECK(lstat(link1, &st) == 0 && S_ISLNK(st.st_mode));

    unlink(link2);
    unlink(link1);
    unlink(target);
    unlink(dangling);
    unlink(missing);
    CHECK(temp_files_left() == 0);
}

static void case_fifo(const subjects *s, int w, const uint8_t *ref, size_t ref_n)
{
    char path[400];
    struct stat st;
    drain d;
    pthread_t th;
    double t;
    vrc_result rc;
    in_tmp(path, sizeof path, "fifo");
    CHECK(mkfifo(path, 0644) == 0);

    /* without a reader: refused at once, not waited for */
    t = now_s();
    CHECK_RC(save(s, w, path), VRC_EIO);
    CHECK(now_s() - t < 1.0);
    CHECK(strstr(vrc_error_message(), "no reader") != NULL);
    CHECK(lstat(path, &st) == 0 && S_ISFIFO(st.st_mode));

    /* with one: written through, the reader gets the whole file */
    memset(&d, 0, sizeof d);
    d.fd = open(path, O_RDONLY | O_NONBLOCK);
    CHECK(d.fd >= 0);
    CHECK(pthread_create(&th, NULL, drain_main, &d) == 0);
    rc = save(s, w, path);
    __atomic_store_n(&d.writer_done, 1, __ATOMIC_RELEASE);
    pthread_join(th, NULL);
    close(d.fd);
    CHECK_OK(rc);
    CHECK(d.n == ref_n && memcmp(d.buf, ref, ref_n) == 0);
    free(d.buf);
    CHECK(lstat(path, &st) == 0 && S_ISFIFO(st.st_mode));
    unlink(path);
    CHECK(temp_files_left() == 0);
}

/* A pipe or socket reached through /proc/self/fd (as /dev/stdout is): the
 * link's text, "pipe:[N]", names no file, so the save goes through the
 * path itself; a pipe is written through, a socket refused. Linux only. */
static void case_proc_fd(const subjects *s, int w, const uint8_t *ref, size_t ref_n)
{
    char path[64];
    int p[2], sv[2], fl;
    drain d;
    pthread_t th;
    vrc_result rc;
    struct stat st;
    static int reported;
    if (stat("/proc/self/fd", &st) != 0) {
        if (!reported++) printf("  SKIP /proc/self/fd: not on this system\n");
        return;
    }
    CHECK(pipe(p) == 0);
    fl = fcntl(p[0], F_GETFL);
    CHECK(fl >= 0 && fcntl(p[0], F_SETFL, fl | O_NONBLOCK) == 0);
    snprintf(path, sizeof path, "/proc/self/fd/%d", p[1]);
    memset(&d, 0, sizeof d);
    d.fd = p[0];
    CHECK(pthread_create(&th, NULL, drain_main, &d) == 0);
    rc = save(s, w, path);
    __atomic_store_n(&d.writer_done, 1, __ATOMIC_RELEASE);
    pthread_join(th, NULL);
    CHECK_OK(rc);
    if (rc != VRC_OK) printf("  %s: %s: %s\n", writer_names[w], path, vrc_error_message());
    CHECK(d.n == ref_n && memcmp(d.buf, ref, ref_n) == 0);
    free(d.buf);
    close(p[0]);
    close(p[1]);

    CHECK(socketpair(AF_UNIX, SOCK_STREAM, 0, sv) == 0);
    snprintf(path, sizeof path, "/proc/self/fd/%d", sv[0]);
    CHECK_RC(save(s, w, path), VRC_EIO);
    CHECK(strstr(vrc_error_message(), "socket") != NULL);
    close(sv[0]);
    close(sv[1]);
    CHECK(temp_files_left() == 0);
}

/* Fake character devices (the numbers of null and full) in our folder. */
static void case_char_device(const subjects *s, int w)
{
    char path[400];
    struct stat st;
    static int reported;
    in_tmp(path, sizeof path, "fake-null");
    if (mknod(path, S_IFCHR | 0666, makedev(1, 3)) != 0) {
        if (!reported++) printf("  SKIP character devices: mknod failed: %s\n", strerror(errno));
        return;
    }
    CHECK_OK(save(s, w, path));
    CHECK(lstat(path, &st) == 0 && S_ISCHR(st.st_mode) && st.st_rdev == makedev(1, 3));
    unlink(path);

    in_tmp(path, sizeof path, "fake-full");
    CHECK(mknod(path, S_IFCHR | 0666, makedev(1, 7)) == 0);
    CHECK_RC(save(s, w, path), VRC_EIO); /* the device is full: an error, the node stays */
    CHECK(lstat(path, &st) == 0 && S_ISCHR(st.st_mode) && st.st_rdev == makedev(1, 7));
    unlink(path);
    CHECK(temp_files_left() == 0);
}

static void case_refused(const subjects *s, int w)
{
    char path[400];
    struct stat st;
    struct sockaddr_un addr;
    int fd;

    in_tmp(path, sizeof path, "a-folder");
    CHECK(mkdir(path, 0755) == 0);
    CHECK_RC(save(s, w, path), VRC_EIO);
    CHECK(strstr(vrc_error_message(), "directory") != NULL);
    CHECK(lstat(path, &st) == 0 && S_ISDIR(st.st_mode));
    rmdir(path);

    in_tmp(path, sizeof path, "sock");
    fd = socket(AF_UNIX, SOCK_STREAM, 0);
    memset(&addr, 0, sizeof addr);
    addr.sun_family = AF_UNIX;
    if (strlen(path) < sizeof addr.sun_path) memcpy(addr.sun_path, path, strlen(path) + 1);
    CHECK(fd >= 0 && bind(fd, (struct sockaddr *)&addr, sizeof addr) == 0);
    CHECK_RC(save(s, w, path), VRC_EIO);
    CHECK(strstr(vrc_error_message(), "socket") != NULL);
    CHECK(lstat(path, &st) == 0 && S_ISSOCK(st.st_mode));
    close(fd);
    unlink(path);
    CHECK(temp_files_left() == 0);
}

/* Writing fails part way (the file size limit binds root too). */
static void case_failed_write(const subjects *s, int w)
{
    char path[400];
    struct rlimit old, lim;
    void (*old_handler)(int);
    struct stat st;
    in_tmp(path, sizeof path, "precious");
    CHECK(put_text(path, "precious"));
    CHECK(chmod(path, 0600) == 0);
    old_handler = signal(SIGXFSZ, SIG_IGN);
    CHECK(getrlimit(RLIMIT_FSIZE, &old) == 0);
    lim = old;
    lim.rlim_cur = 16;
    CHECK(setrlimit(RLIMIT_FSIZE, &lim) == 0);
    CHECK_RC(save(s, w, path), VRC_EIO);
    CHECK(setrlimit(RLIMIT_FSIZE, &old) == 0);
    signal(SIGXFSZ, old_handler);
    CHECK(same_bytes(path, (const uint8_t *)"precious", 8));
    CHECK(stat(path, &st) == 0 && (st.st_mode & 07777) == 0600);
    CHECK(temp_files_left() == 0);
    unlink(path);
}

static void make_subjects(subjects *s)
{
    vrc_volume *vol = NULL;
    vrc_camera *cam = NULL;
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    float *px;
    int i;
    REQUIRE_OK(vrc_volume_create_phantom(&vol, VRC_PHANTOM_SHEPP_LOGAN, 20, VRC_VOXEL_U8));
    co.width = 16;
    co.height = 12;
    REQUIRE_OK(vrc_camera_orbit(&cam, vol, 30.0, 20.0, 1.2, &co));
    REQUIRE_OK(vrc_cache_build(&s->cache, vol, cam, NULL));
    REQUIRE_OK(vrc_tf_from_points(&s->tf, NULL, 0, NULL, 0, 3));
    REQUIRE_OK(vrc_image_create(&s->image, 16, 12));
    px = vrc_image_data(s->image);
    for (i = 0; i < 16 * 12 * 4; i++) px[i] = (float)(i % 17) / 16.0f;
    vrc_camera_free(cam);
    vrc_volume_free(vol);
}

int main(void)
{
    subjects s;
    const char *base = getenv("TMPDIR");
    int w;

    alarm(20); /* a save that blocks on a FIFO fails the test instead of hanging it */
    snprintf(tmp_dir, sizeof tmp_dir, "%s/vrc-save-XXXXXX", base && *base ? base : "/tmp");
    if (!mkdtemp(tmp_dir)) {
        fprintf(stderr, "cannot create a temporary folder: %s\n", strerror(errno));
        return 1;
    }
    memset(&s, 0, sizeof s);
    make_subjects(&s);
    for (w = 0; w < N_WRITERS; w++) {
        char ref_path[400];
        uint8_t *ref;
        size_t ref_n = 0;
        vrc_result rc;
        in_tmp(ref_path, sizeof ref_path, "reference");
        rc = save(&s, w, ref_path);
        if (!writer_built[w]) {
            /* compiled out: the writer must say so, and nothing else runs */
            CHECK_RC(rc, VRC_EUNSUPPORTED);
            printf("  SKIP %s: not in this build\n", writer_names[w]);
            continue;
        }
        CHECK_OK(rc);
        {
            /* a new file: 0666 under the umask, like any file the user writes */
            struct stat st;
            mode_t mask = umask(0);
            umask(mask);
            CHECK(stat(ref_path, &st) == 0 && (st.st_mode & 07777) == (0666 & ~mask));
        }
        ref = slurp(ref_path, &ref_n);
        CHECK(ref && ref_n > 16);
        unlink(ref_path);
        if (!ref) continue;
        printf("  %s: %zu bytes\n", writer_names[w], ref_n);
        case_regular(&s, w, ref, ref_n);
        case_symlinks(&s, w, ref, ref_n);
        case_fifo(&s, w, ref, ref_n);
        case_proc_fd(&s, w, ref, ref_n);
        case_char_device(&s, w);
        case_refused(&s, w);
        case_failed_write(&s, w);
        free(ref);
    }
    vrc_cache_free(s.cache);
    vrc_image_free(s.image);
    vrc_tf_free(s.tf);
    CHECK(rmdir(tmp_dir) == 0);
    return check_report("test_save_paths");
}
