/* tests/test_read_paths.c - findings 1 and 3 of issue 9, and the NRRD
 * data-file message of finding 6: every path the library reads.
 *
 * - A FIFO (or a folder) at each path the library opens for reading is
 *   refused within a second, never waited on: a raw volume, a NRRD and a
 *   MetaImage header, a NRRD `data file:` and a MetaImage
 *   `ElementDataFile` (from vrc_volume_load and vrc_volume_load_memory),
 *   a TF file of each extension, a cache file. alarm() turns a hang into
 *   a failure.
 * - raw_header_bytes near 2^64 (where header + voxel bytes wraps to the
 *   buffer size) is refused by vrc_volume_load and vrc_volume_load_memory.
 * - an error message about a path of thousands of characters keeps its end
 *   (the reason), eliding the middle of the path.
 * - a header with a singular matrix and a good data file is refused for its
 *   matrix, not reported as a data file that does not fit.
 * - a NRRD data file may be absolute or go through "..", but a data file
 *   that fails to parse never has its size in the message. */
#define _POSIX_C_SOURCE 200809L
#include "check.h"

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

static char tmp_dir[200];

static void in_tmp(char *out, size_t cap, const char *name)
{
    snprintf(out, cap, "%s/%s", tmp_dir, name);
}

static int put_bytes(const char *path, const void *data, size_t n)
{
    FILE *f = fopen(path, "wb");
    int ok = f && fwrite(data, 1, n, f) == n;
    return f && fclose(f) == 0 && ok;
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

/* A call that must fail with VRC_EIO, quickly, naming `needle`. */
#define CHECK_REFUSED_FAST(call, needle)                                        \
    do {                                                                        \
        double t0_ = now_s();                                                   \
        CHECK_RC(call, VRC_EIO);                                                \
        CHECK(now_s() - t0_ < 1.0);                                             \
        CHECK(strstr(vrc_error_message(), needle) != NULL);                     \
    } while (0)

static void test_fifos(void)
{
    static const char *const tf_names[] = { "tf.json", "tf.vp", "tf.tfi", "tf.itf", "tf.txt" };
    char fifo[300], path[300], text[600];
    vrc_volume *vol = NULL;
    vrc_tf *tf = NULL;
    vrc_cache *cache = NULL;
    vrc_volume_load_options o = VRC_VOLUME_LOAD_OPTIONS_INIT;
    size_t i;

    /* a raw volume, and the headers by extension */
    in_tmp(fifo, sizeof fifo, "vol.raw");
    CHECK(mkfifo(fifo, 0644) == 0);
    o.raw_type = VRC_FILE_VOXEL_U8;
    o.raw_dims[0] = o.raw_dims[1] = o.raw_dims[2] = 2;
    CHECK_REFUSED_FAST(vrc_volume_load(&vol, fifo, &o), "FIFO");
    CHECK(strstr(vrc_error_message(), fifo) != NULL);
    CHECK(vol == NULL);
    in_tmp(fifo, sizeof fifo, "head.nrrd");
    CHECK(mkfifo(fifo, 0644) == 0);
    CHECK_REFUSED_FAST(vrc_volume_load(&vol, fifo, NULL), "FIFO");
    in_tmp(fifo, sizeof fifo, "head.mhd");
    CHECK(mkfifo(fifo, 0644) == 0);
    CHECK_REFUSED_FAST(vrc_volume_load(&vol, fifo, NULL), "FIFO");
    in_tmp(fifo, sizeof fifo, "head.unknown");
    CHECK(mkfifo(fifo, 0644) == 0);
    CHECK_REFUSED_FAST(vrc_volume_load(&vol, fifo, NULL), "FIFO");

    /* detached data files that are FIFOs */
    in_tmp(fifo, sizeof fifo, "data.raw");
    CHECK(mkfifo(fifo, 0644) == 0);
    snprintf(text, sizeof text, "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n"
                                "data file: data.raw\n\n");
    in_tmp(path, sizeof path, "detached.nhdr");
    CHECK(put_bytes(path, text, strlen(text)));
    CHECK_REFUSED_FAST(vrc_volume_load(&vol, path, NULL), "FIFO");
    CHECK(strstr(vrc_error_message(), "data.raw") != NULL);
    o = (vrc_volume_load_options)VRC_VOLUME_LOAD_OPTIONS_INIT;
    o.base_dir = tmp_dir;
    CHECK_REFUSED_FAST(vrc_volume_load_memory(&vol, text, strlen(text), &o), "FIFO");
    snprintf(text, sizeof text, "ObjectType = Image\nNDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\n"
                                "ElementDataFile = data.raw\n");
    in_tmp(path, sizeof path, "detached.mhd");
    CHECK(put_bytes(path, text, strlen(text)));
    CHECK_REFUSED_FAST(vrc_volume_load(&vol, path, NULL), "FIFO");
    CHECK_REFUSED_FAST(vrc_volume_load_memory(&vol, text, strlen(text), &o), "FIFO");

    /* TF files of every extension, and a cache */
    for (i = 0; i < sizeof tf_names / sizeof tf_names[0]; i++) {
        in_tmp(fifo, sizeof fifo, tf_names[i]);
        CHECK(mkfifo(fifo, 0644) == 0);
        CHECK_REFUSED_FAST(vrc_tf_load(&tf, fifo, NULL), "FIFO");
        CHECK(tf == NULL);
        unlink(fifo);
    }
    in_tmp(fifo, sizeof fifo, "view.vrcc");
    CHECK(mkfifo(fifo, 0644) == 0);
    CHECK_REFUSED_FAST(vrc_cache_load(&cache, fifo, NULL), "FIFO");
    CHECK(cache == NULL);

    /* a folder is no better */
    in_tmp(path, sizeof path, "folder.nrrd");
    CHECK(mkdir(path, 0755) == 0);
    CHECK_REFUSED_FAST(vrc_volume_load(&vol, path, NULL), "directory");
    CHECK_REFUSED_FAST(vrc_cache_load(&cache, path, NULL), "directory");
    CHECK_REFUSED_FAST(vrc_tf_load(&tf, path, NULL), "directory");
    rmdir(path);

    /* the FIFOs are still FIFOs: nothing was created or replaced */
    {
        struct stat st;
        in_tmp(fifo, sizeof fifo, "data.raw");
        CHECK(lstat(fifo, &st) == 0 && S_ISFIFO(st.st_mode));
    }
    {
        static const char *const names[] = { "vol.raw", "head.nrrd", "head.mhd", "head.unknown", "data.raw",
                                             "detached.nhdr", "detached.mhd", "view.vrcc" };
        for (i = 0; i < sizeof names / sizeof names[0]; i++) {
            in_tmp(path, sizeof path, names[i]);
            unlink(path);
        }
    }
}

/* header + voxel bytes == size modulo 2^64: the wrap that once read past
 * the buffer (run under ASan by ./run.sh test). */
static void test_header_bytes_wrap(void)
{
    static const uint8_t four[4] = { 1, 2, 3, 4 };
    static const uint64_t headers[] = { UINT64_MAX - 3, UINT64_MAX, UINT64_MAX - 7, (uint64_t)1 << 63 };
    vrc_volume_load_options o = VRC_VOLUME_LOAD_OPTIONS_INIT;
    vrc_volume *vol = NULL;
    char path[300];
    size_t i;
    in_tmp(path, sizeof path, "four.raw");
    CHECK(put_bytes(path, four, sizeof four));
    o.raw_type = VRC_FILE_VOXEL_U8;
    o.raw_dims[0] = o.raw_dims[1] = o.raw_dims[2] = 2; /* 8 voxel bytes */
    for (i = 0; i < sizeof headers / sizeof headers[0]; i++) {
        o.raw_header_bytes = headers[i];
        CHECK_RC(vrc_volume_load_memory(&vol, four, sizeof four, &o), i < 3 ? VRC_ELIMIT : VRC_EFORMAT);
        if (i < 3) CHECK(strstr(vrc_error_message(), "raw_header_bytes") != NULL);
        CHECK(vol == NULL);
        CHECK_RC(vrc_volume_load(&vol, path, &o), i < 3 ? VRC_ELIMIT : VRC_EFORMAT);
        if (i < 3) CHECK(strstr(vrc_error_message(), "raw_header_bytes") != NULL);
        CHECK(vol == NULL);
    }
    /* and an honest header still loads */
    {
        uint8_t twelve[12] = { 9, 9, 9, 9, 0, 10, 20, 30, 40, 50, 60, 70 };
        o.raw_header_bytes = 4;
        CHECK_OK(vrc_volume_load_memory(&vol, twelve, sizeof twelve, &o));
        CHECK(vol && ((const uint8_t *)vrc_volume_voxels(vol))[7] == 70);
        vrc_volume_free(vol);
        vol = NULL;
    }
    unlink(path);
}

/* Write `text` to header and load it: want VRC_OK gives the 8 voxels
 * `expect`, another result no volume. */
static void check_header_load(const char *header, const char *text, vrc_result want, const uint8_t *expect)
{
    vrc_volume *vol = NULL;
    CHECK(put_bytes(header, text, strlen(text)));
    CHECK_RC(vrc_volume_load(&vol, header, NULL), want);
    if (want == VRC_OK) CHECK(vol && memcmp(vrc_volume_voxels(vol), expect, 8) == 0);
    else CHECK(vol == NULL);
    vrc_volume_free(vol);
}

/* NRRD data files: absolute and ".." paths still work; a data file that
 * fails to parse does not have its size (or contents) reported. */
static void test_data_file_messages(void)
{
    static const uint8_t voxels[8] = { 0, 10, 20, 30, 40, 50, 60, 70 };
    char sub[300], data[300], secret[300], header[300], text[800];
    vrc_volume *vol = NULL;
    uint8_t *big = (uint8_t *)calloc(12345, 1);

    in_tmp(sub, sizeof sub, "sub");
    CHECK(mkdir(sub, 0755) == 0);
    in_tmp(data, sizeof data, "voxels.raw");
    CHECK(put_bytes(data, voxels, sizeof voxels));
    in_tmp(secret, sizeof secret, "secret.bin");
    CHECK(put_bytes(secret, big, 12345));
    in_tmp(header, sizeof header, "sub/h.nhdr");

    /* ".." */
    snprintf(text, sizeof text, "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n"
                                "data file: ../voxels.raw\n");
    CHECK(put_bytes(header, text, strlen(text)));
    CHECK_OK(vrc_volume_load(&vol, header, NULL));
    vrc_volume_free(vol);
    vol = NULL;
    /* absolute */
    snprintf(text, sizeof text, "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n"
                                "data file: %s\n", data);
    CHECK(put_bytes(header, text, strlen(text)));
    CHECK_OK(vrc_volume_load(&vol, header, NULL));
    vrc_volume_free(vol);
    vol = NULL;

    /* a file of the wrong size: refused, its size not told */
    snprintf(text, sizeof text, "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n"
                                "data file: ../secret.bin\n");
    check_header_load(header, text, VRC_EFORMAT, NULL);
    CHECK(strstr(vrc_error_message(), "secret.bin") != NULL);
    CHECK(strstr(vrc_error_message(), "12345") == NULL);
    CHECK(strstr(vrc_error_message(), "12337") == NULL); /* nor the surplus */
    /* ... nor when it is larger than any header could need */
    snprintf(text, sizeof text, "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n"
                                "byte skip: -1\ndata file: %s\n", secret);
    CHECK(put_bytes(header, text, strlen(text)));
    CHECK_OK(vrc_volume_load(&vol, header, NULL)); /* byte skip -1: the last 8 bytes, allowed */
    vrc_volume_free(vol);
    vol = NULL;
    /* MetaImage likewise */
    snprintf(text, sizeof text, "ObjectType = Image\nNDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\n"
                                "ElementDataFile = ../secret.bin\n");
    in_tmp(header, sizeof header, "sub/h.mhd");
    check_header_load(header, text, VRC_EFORMAT, NULL);
    CHECK(strstr(vrc_error_message(), "secret.bin") != NULL);
    CHECK(strstr(vrc_error_message(), "12345") == NULL && strstr(vrc_error_message(), "12337") == NULL);

    /* A header whose matrix is singular is refused for its matrix, before
     * its (good) data file is read: not as a data file that "does not hold
     * the voxels the header describes". */
    snprintf(text, sizeof text, "ObjectType = Image\nNDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\n"
                                "TransformMatrix = 0 0 0 0 0 0 0 0 0\nElementDataFile = ../voxels.raw\n");
    check_header_load(header, text, VRC_EFORMAT, NULL);
    CHECK(strstr(vrc_error_message(), "step of length 0") != NULL);
    CHECK(strstr(vrc_error_message(), "does not hold") == NULL);
    unlink(header);
    in_tmp(header, sizeof header, "sub/h.nhdr");
    snprintf(text, sizeof text, "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\nspace: RAS\n"
                                "space directions: (1,0,0) (1,0,0) (0,0,1)\ndata file: ../voxels.raw\n");
    check_header_load(header, text, VRC_EFORMAT, NULL);
    CHECK(strstr(vrc_error_message(), "singular") != NULL);
    CHECK(strstr(vrc_error_message(), "does not hold") == NULL);
    /* and the same header with its data attached says the same */
    snprintf(text, sizeof text, "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\nspace: RAS\n"
                                "space directions: (1,0,0) (1,0,0) (0,0,1)\n\n01234567");
    CHECK_RC(vrc_volume_load_memory(&vol, text, strlen(text), NULL), VRC_EFORMAT);
    CHECK(strstr(vrc_error_message(), "singular") != NULL);

    unlink(header);
    rmdir(sub);
    unlink(data);
    unlink(secret);
    free(big);
}

/* A path of 5000 characters: the message keeps the reason at its end (it
 * was cut at 1023 bytes, inside the path), and stays within the buffer. */
static void test_long_path_message(void)
{
    static char path[6000];
    vrc_cache *cache = NULL;
    const char *msg;
    size_t len;
    memset(path, 'x', 5000);
    memcpy(path + 5000, ".vrcc", 6);
    CHECK_RC(vrc_cache_load(&cache, path, NULL), VRC_EIO);
    msg = vrc_error_message();
    len = strlen(msg);
    CHECK(len > 100 && len < 1024);
    CHECK(strstr(msg, strerror(ENAMETOOLONG)) != NULL);
    CHECK(strstr(msg, "vrc_cache_load: 'xxx") == msg);
    CHECK(strstr(msg, " ... ") != NULL);
}

/* 'byte skip: -1' and 'HeaderSize = -1' take the last voxel bytes of a
 * data file, read alone: a sparse data file of 2^40 bytes (where the file
 * system allows one) loads in memory of the voxels' size, as does a small
 * one after its line skip; too few lines, or too few bytes after them, is
 * refused. */
static void test_tail_data_files(void)
{
    static const uint8_t voxels[8] = { 0, 10, 20, 30, 40, 50, 60, 70 };
    static const char nrrd[] = "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n"
                               "byte skip: -1\nline skip: %d\ndata file: %s\n";
    static const char mha[] = "ObjectType = Image\nNDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\n"
                              "HeaderSize = -1\nElementDataFile = %s\n";
    char data[300], header[300], text[600];
    int fd, big;
    in_tmp(data, sizeof data, "tail.raw");
    fd = open(data, O_WRONLY | O_CREAT | O_TRUNC, 0600);
    CHECK(fd >= 0);
    if (fd < 0) return;
    big = pwrite(fd, voxels, 8, ((off_t)1 << 40) - 8) == 8;
    if (!big) CHECK(pwrite(fd, voxels, 8, 4096) == 8);
    CHECK(close(fd) == 0);
    in_tmp(header, sizeof header, "tail.nhdr");
    snprintf(text, sizeof text, nrrd, 0, "tail.raw");
    check_header_load(header, text, VRC_OK, voxels);
    unlink(header);
    in_tmp(header, sizeof header, "tail.mhd");
    snprintf(text, sizeof text, mha, "tail.raw");
    check_header_load(header, text, VRC_OK, voxels);
    unlink(header);
    /* a line skip: its lines must come before the voxels */
    CHECK(put_bytes(data, "one\ntwo\n\0\12\24\36\50\62\74\106", 16));
    in_tmp(header, sizeof header, "tail.nhdr");
    snprintf(text, sizeof text, nrrd, 2, "tail.raw");
    check_header_load(header, text, VRC_OK, voxels);
    snprintf(text, sizeof text, nrrd, 3, "tail.raw"); /* a third line ends inside the voxels */
    check_header_load(header, text, VRC_EFORMAT, NULL);
    CHECK(put_bytes(data, voxels, 7)); /* too short */
    snprintf(text, sizeof text, nrrd, 0, "tail.raw");
    check_header_load(header, text, VRC_EFORMAT, NULL);
    unlink(header);
    unlink(data);
}

int main(void)
{
    const char *base = getenv("TMPDIR");
    alarm(20); /* a loader that blocks on a FIFO fails the test instead of hanging CI */
    snprintf(tmp_dir, sizeof tmp_dir, "%s/vrc-read-XXXXXX", base && *base ? base : "/tmp");
    if (!mkdtemp(tmp_dir)) {
        fprintf(stderr, "cannot create a temporary folder: %s\n", strerror(errno));
        return 1;
    }
    test_fifos();
    test_header_bytes_wrap();
    test_data_file_messages();
    test_long_path_message();
    test_tail_data_files();
    CHECK(rmdir(tmp_dir) == 0);
    return check_report("test_read_paths");
}
