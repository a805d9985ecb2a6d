/* tests/test_volume_file.c - NRRD, MetaImage and raw volume readers,
 * through the public API.
 *
 *   test_volume_file          in-memory and temporary files
 *   test_volume_file --data   the real volumes of $VRC_DATA_DIR read as raw
 *                             (exit 77 = skipped when the folder is absent) */
#define _POSIX_C_SOURCE 200809L
#include "check.h"

#include <math.h>
#include <stdint.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#if defined(VRC_TEST_HAVE_ZLIB)
#include <zlib.h>
#endif
#if defined(VRC_TEST_HAVE_BZIP2)
#include <bzlib.h>
#endif

/* ---- helpers ------------------------------------------------------------- */

typedef struct buf {
    unsigned char *p;
    size_t n;
} buf;

static void buf_add(buf *b, const void *data, size_t n)
{
    b->p = (unsigned char *)realloc(b->p, b->n + n + 1);
    if (!b->p) exit(1);
    memcpy(b->p + b->n, data, n);
    b->n += n;
}

static void buf_str(buf *b, const char *s)
{
    buf_add(b, s, strlen(s));
}

/* Voxel i of a test volume, a pattern that uses negative values and the
 * high bytes of each type, so byte order mistakes show. */
static double pattern(size_t i, const char *type)
{
    double v = (double)((i * 7919u) % 251u);
    if (!strcmp(type, "u8")) return v;
    if (!strcmp(type, "i8")) return v - 125;
    if (!strcmp(type, "u16")) return v * 257;
    if (!strcmp(type, "i16")) return v * 130 - 16000;
    if (!strcmp(type, "u32")) return v * 16000000.0 + 3;
    if (!strcmp(type, "i32")) return v * 8000000.0 - 1000000000.0;
    if (!strcmp(type, "f32")) return v * 0.25 - 10.5;
    return v * 1e-3 - 0.1; /* f64 */
}

static size_t type_size(const char *type)
{
    if (!strcmp(type, "u8") || !strcmp(type, "i8")) return 1;
    if (!strcmp(type, "u16") || !strcmp(type, "i16")) return 2;
    if (!strcmp(type, "f64")) return 8;
    return 4;
}

/* Encode value v as `type` in the given byte order into out. */
static void encode(unsigned char *out, double v, const char *type, int big)
{
    unsigned char b[8];
    size_t n = type_size(type), i;
    if (!strcmp(type, "u8")) { uint8_t x = (uint8_t)v; memcpy(b, &x, 1); }
    else if (!strcmp(type, "i8")) { int8_t x = (int8_t)v; memcpy(b, &x, 1); }
    else if (!strcmp(type, "u16")) { uint16_t x = (uint16_t)v; memcpy(b, &x, 2); }
    else if (!strcmp(type, "i16")) { int16_t x = (int16_t)v; memcpy(b, &x, 2); }
    else if (!strcmp(type, "u32")) { uint32_t x = (uint32_t)v; memcpy(b, &x, 4); }
    else if (!strcmp(type, "i32")) { int32_t x = (int32_t)v; memcpy(b, &x, 4); }
    else if (!strcmp(type, "f32")) { float x = (float)v; memcpy(b, &x, 4); }
    else { memcpy(b, &v, 8); }
    {
        const uint16_t one = 1;
        int host_big = *(const unsigned char *)&one == 0;
        for (i = 0; i < n; i++) out[i] = (big != host_big) ? b[n - 1 - i] : b[i];
    }
}

static buf make_voxels(const char *type, int big, const int dims[3])
{
    buf b = { NULL, 0 };
    size_t count = (size_t)dims[0] * dims[1] * dims[2], i, vs = type_size(type);
    b.p = (unsigned char *)malloc(count * vs + 1);
    if (!b.p) exit(1);
    for (i = 0; i < count; i++) encode(b.p + i * vs, pattern(i, type), type, big);
    b.n = count * vs;
    return b;
}

/* Check that the volume holds the pattern of `type` (converted as vrc
 * documents) with the expected native type and default window. */
static void check_pattern(const vrc_volume *v, const char *type, const int dims[3])
{
    int32_t d[3];
    double w[2], lo = 1e300, hi = -1e300;
    size_t count, i, bad = 0;
    uint32_t native;
    const void *vox;
    if (!v) {
        CHECK(v != NULL);
        return;
    }
    vrc_volume_dims(v, d);
    CHECK(d[0] == dims[0] && d[1] == dims[1] && d[2] == dims[2]);
    count = (size_t)dims[0] * dims[1] * dims[2];
    native = vrc_volume_voxel_type(v);
    if (!strcmp(type, "u8")) CHECK(native == VRC_VOXEL_U8);
    else if (!strcmp(type, "u16")) CHECK(native == VRC_VOXEL_U16);
    else CHECK(native == VRC_VOXEL_F32);
    vox = vrc_volume_voxels(v);
    for (i = 0; i < count; i++) {
        double want = pattern(i, type), got;
        if (native == VRC_VOXEL_U8) got = ((const uint8_t *)vox)[i];
        else if (native == VRC_VOXEL_U16) got = ((const uint16_t *)vox)[i];
        else {
            got = ((const float *)vox)[i];
            want = (double)(float)want;
        }
        if (got != want) bad++;
        if (want < lo) lo = want;
        if (want > hi) hi = want;
    }
    if (bad) fprintf(stderr, "  %s: %zu of %zu voxels differ\n", type, bad, count);
    CHECK(bad == 0);
    vrc_volume_window(v, w);
    if (!strcmp(type, "u8")) CHECK(w[0] == 0 && w[1] == 255);
    else {
        if (!(w[0] == lo && w[1] == hi)) fprintf(stderr, "  %s: window %g %g, want %g %g\n", type, w[0], w[1], lo, hi);
        CHECK(w[0] == lo && w[1] == hi);
    }
}

static const char *nrrd_type(const char *t, int alias)
{
    if (!strcmp(t, "u8")) return alias ? "unsigned char" : "uint8";
    if (!strcmp(t, "i8")) return alias ? "signed char" : "int8";
    if (!strcmp(t, "u16")) return alias ? "unsigned short" : "ushort";
    if (!strcmp(t, "i16")) return alias ? "short" : "int16";
    if (!strcmp(t, "u32")) return alias ? "unsigned int" : "uint32";
    if (!strcmp(t, "i32")) return alias ? "int" : "int32_t";
    if (!strcmp(t, "f32")) return "float";
    return "double";
}

static const char *met_type(const char *t)
{
    if (!strcmp(t, "u8")) return "MET_UCHAR";
    if (!strcmp(t, "i8")) return "MET_CHAR";
    if (!strcmp(t, "u16")) return "MET_USHORT";
    if (!strcmp(t, "i16")) return "MET_SHORT";
    if (!strcmp(t, "u32")) return "MET_UINT";
    if (!strcmp(t, "i32")) return "MET_INT";
    if (!strcmp(t, "f32")) return "MET_FLOAT";
    return "MET_DOUBLE";
}

#if defined(VRC_TEST_HAVE_ZLIB)
/* gzip (gz = 1) or zlib (gz = 0) compression of b. */
static buf compress_buf(const buf *b, int gz)
{
    z_stream zs;
    buf out = { NULL, 0 };
    memset(&zs, 0, sizeof zs);
    if (deflateInit2(&zs, 6, Z_DEFLATED, gz ? 31 : 15, 8, Z_DEFAULT_STRATEGY) != Z_OK) exit(1);
    out.p = (unsigned char *)malloc(deflateBound(&zs, (uLong)b->n) + 1);
    zs.next_in = b->p;
    zs.avail_in = (uInt)b->n;
    zs.next_out = out.p;
    zs.avail_out = (uInt)deflateBound(&zs, (uLong)b->n);
    if (deflate(&zs, Z_FINISH) != Z_STREAM_END) exit(1);
    out.n = zs.total_out;
    deflateEnd(&zs);
    return out;
}
#endif

static vrc_result load_mem(vrc_volume **v, const buf *b, const vrc_volume_load_options *o)
{
    return vrc_volume_load_memory(v, b->p, b->n, o);
}

static int message_has(const char *needle)
{
    int ok = strstr(vrc_error_message(), needle) != NULL;
    if (!ok) fprintf(stderr, "  message \"%s\" lacks \"%s\"\n", vrc_error_message(), needle);
    return ok;
}

static char tmpdir[64];

static char *tmp_path(const char *name)
{
    static char p[4][256];
    static int k;
    k = (k + 1) % 4;
    snprintf(p[k], sizeof p[k], "%s/%s", tmpdir, name);
    return p[k];
}

static void write_file(const char *path, const void *data, size_t n)
{
    FILE *f = fopen(path, "wb");
    if (!f || fwrite(data, 1, n, f) != n) {
        fprintf(stderr, "cannot write %s\n", path);
        exit(1);
    }
    fclose(f);
}

static const char *const all_types[] = { "u8", "i8", "u16", "i16", "u32", "i32", "f32", "f64" };

/* ---- NRRD ---------------------------------------------------------------- */

static buf nrrd_file(const char *type, int big, const int dims[3], const char *extra, int alias)
{
    buf b = { NULL, 0 }, vox = make_voxels(type, big, dims);
    char h[512];
    snprintf(h, sizeof h,
             "NRRD0004\n# a comment\ntype: %s\ndimension: 3\nsizes: %d %d %d\nendian: %s\n"
             "encoding: raw\n%skey:=value\n\n",
             nrrd_type(type, alias), dims[0], dims[1], dims[2], big ? "big" : "little", extra);
    buf_str(&b, h);
    buf_add(&b, vox.p, vox.n);
    free(vox.p);
    return b;
}

static void test_nrrd_types(void)
{
    const int dims[3] = { 5, 4, 3 };
    size_t t;
    int big, alias;
    for (t = 0; t < sizeof all_types / sizeof all_types[0]; t++)
        for (big = 0; big < 2; big++)
            for (alias = 0; alias < 2; alias++) {
                buf b = nrrd_file(all_types[t], big, dims, "", alias);
                vrc_volume *v = NULL;
                CHECK_OK(load_mem(&v, &b, NULL));
                check_pattern(v, all_types[t], dims);
                vrc_volume_free(v);
                free(b.p);
            }
}

static void test_nrrd_fields(void)
{
    const int dims[3] = { 4, 3, 2 };
    vrc_volume *v = NULL;
    double s[3], w[2];
    buf b;

    b = nrrd_file("u8", 0, dims, "spacings: 0.5 2 nan\n", 0);
    CHECK_OK(load_mem(&v, &b, NULL));
    if (v) {
        vrc_volume_spacing(v, s);
        CHECK(s[0] == 0.5 && s[1] == 2 && s[2] == 1);
    }
    vrc_volume_free(v);
    free(b.p);

    b = nrrd_file("u8", 0, dims,
                  "space: right-anterior-superior\nspace directions: (0,0.5,0) (3,0,4) (0,0,-1.5)\n"
                  "space origin: (1,2,3)\nkinds: domain domain domain\n", 0);
    CHECK_OK(load_mem(&v, &b, NULL));
    if (v) {
        vrc_volume_spacing(v, s);
        CHECK(fabs(s[0] - 0.5) < 1e-12 && fabs(s[1] - 5) < 1e-12 && fabs(s[2] - 1.5) < 1e-12);
    }
    vrc_volume_free(v);
    free(b.p);

    /* Options replace the spacing and the window. */
    {
        vrc_volume_load_options o = VRC_VOLUME_LOAD_OPTIONS_INIT;
        o.spacing[1] = 7;
        o.window[0] = 10;
        o.window[1] = 20;
        b = nrrd_file("i16", 0, dims, "spacings: 0.5 2 3\n", 0);
        CHECK_OK(load_mem(&v, &b, &o));
        if (v) {
            vrc_volume_spacing(v, s);
            vrc_volume_window(v, w);
            CHECK(s[0] == 0.5 && s[1] == 7 && s[2] == 3);
            CHECK(w[0] == 10 && w[1] == 20);
        }
        vrc_volume_free(v);
        free(b.p);
    }

    /* byte skip and line skip on attached data. */
    {
        buf vox = make_voxels("u16", 1, dims);
        b.p = NULL;
        b.n = 0;
        buf_str(&b, "NRRD0005\ntype: uint16\ndimension: 3\nsizes: 4 3 2\nendian: big\nencoding: raw\n"
                    "line skip: 2\nbyte skip: 3\n\nline one\nline two\nXYZ");
        buf_add(&b, vox.p, vox.n);
        CHECK_OK(load_mem(&v, &b, NULL));
        check_pattern(v, "u16", dims);
        vrc_volume_free(v);
        free(b.p);

        b.p = NULL;
        b.n = 0;
        buf_str(&b, "NRRD0005\ntype: uint16\ndimension: 3\nsizes: 4 3 2\nendian: big\nencoding: raw\n"
                    "byte skip: -1\n\nsome junk before the data");
        buf_add(&b, vox.p, vox.n);
        CHECK_OK(load_mem(&v, &b, NULL));
        check_pattern(v, "u16", dims);
        vrc_volume_free(v);
        free(b.p);
        free(vox.p);
    }

    /* CRLF line ends. */
    {
        buf vox = make_voxels("u8", 0, dims);
        b.p = NULL;
        b.n = 0;
        buf_str(&b, "NRRD0004\r\ntype: uchar\r\ndimension: 3\r\nsizes: 4 3 2\r\nencoding: raw\r\n\r\n");
        buf_add(&b, vox.p, vox.n);
        CHECK_OK(load_mem(&v, &b, NULL));
        check_pattern(v, "u8", dims);
        vrc_volume_free(v);
        free(b.p);
        free(vox.p);
    }
}

static void test_nrrd_gzip(void)
{
    const int dims[3] = { 6, 5, 4 };
#if defined(VRC_TEST_HAVE_ZLIB)
    size_t t;
    for (t = 0; t < sizeof all_types / sizeof all_types[0]; t++) {
        buf vox = make_voxels(all_types[t], t % 2, dims), z = compress_buf(&vox, 1), b = { NULL, 0 };
        char h[256];
        vrc_volume *v = NULL;
        snprintf(h, sizeof h, "NRRD0004\ntype: %s\ndimension: 3\nsizes: 6 5 4\nendian: %s\nencoding: %s\n\n",
                 nrrd_type(all_types[t], 0), t % 2 ? "big" : "little", t % 3 ? "gzip" : "gz");
        buf_str(&b, h);
        buf_add(&b, z.p, z.n);
        CHECK_OK(load_mem(&v, &b, NULL));
        check_pattern(v, all_types[t], dims);
        vrc_volume_free(v);

        /* Truncated, corrupt and surplus compressed data. */
        CHECK_RC(vrc_volume_load_memory(&v, b.p, b.n - 5, NULL), VRC_EFORMAT);
        CHECK(v == NULL);
        b.p[b.n - z.n + 12] ^= 0x55;
        CHECK_RC(load_mem(&v, &b, NULL), VRC_EFORMAT);
        b.p[b.n - z.n + 12] ^= 0x55;
        buf_add(&b, "extra", 5);
        CHECK_RC(load_mem(&v, &b, NULL), VRC_EFORMAT);
        free(b.p);
        free(z.p);
        free(vox.p);
    }
    {   /* More voxels in the stream than the header says. */
        int big_dims[3] = { 6, 5, 5 };
        buf vox = make_voxels("u8", 0, big_dims), z = compress_buf(&vox, 1), b = { NULL, 0 };
        vrc_volume *v = NULL;
        buf_str(&b, "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 6 5 4\nencoding: gzip\n\n");
        buf_add(&b, z.p, z.n);
        CHECK_RC(load_mem(&v, &b, NULL), VRC_EFORMAT);
        CHECK(message_has("more than"));
        free(b.p);
        free(z.p);
        free(vox.p);
    }
#else
    vrc_volume *v = NULL;
    buf b = { NULL, 0 };
    (void)dims;
    buf_str(&b, "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 6 5 4\nencoding: gzip\n\nxxxx");
    CHECK_RC(load_mem(&v, &b, NULL), VRC_EUNSUPPORTED);
    CHECK(message_has("zlib"));
    free(b.p);
#endif
}

/* A header and the code and message fragment it must give. */
static void expect_nrrd(const char *header, size_t data_bytes, vrc_result rc, const char *needle)
{
    buf b = { NULL, 0 };
    vrc_volume *v = (vrc_volume *)&b; /* must be reset to NULL */
    buf_str(&b, header);
    while (data_bytes--) buf_add(&b, "\x01", 1);
    CHECK_RC(load_mem(&v, &b, NULL), rc);
    if (rc == VRC_OK) {
        CHECK(v != NULL);
        vrc_volume_free(v);
    } else {
        CHECK(v == NULL);
    }
    if (needle) CHECK(message_has(needle));
    free(b.p);
}

static void test_nrrd_errors(void)
{
    const char *ok = "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n\n";
    expect_nrrd(ok, 8, VRC_OK, NULL);
    expect_nrrd(ok, 7, VRC_EFORMAT, "truncated");
    expect_nrrd(ok, 9, VRC_EFORMAT, "follow");
    expect_nrrd("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n", 0, VRC_EFORMAT,
                "blank line");
    expect_nrrd("NRRD0009\n", 0, VRC_EFORMAT, "magic");
    expect_nrrd("PNG\n", 0, VRC_EFORMAT, NULL);
    expect_nrrd("NRRD0004\ntype: uchar\ndimension: 2\nsizes: 2 2\nencoding: raw\n\n", 4, VRC_EUNSUPPORTED,
                "dimension 2");
    expect_nrrd("NRRD0004\ntype: uchar\ndimension: 4\nsizes: 1 2 2 2\nencoding: raw\n\n", 8,
                VRC_EUNSUPPORTED, "as dimension 3");
    expect_nrrd("NRRD0004\ntype: uchar\ndimension: 4\nsizes: 2 2 2 3\nencoding: raw\n\n", 24,
                VRC_EUNSUPPORTED, "extract one");
    expect_nrrd("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2\nencoding: raw\n\n", 4, VRC_EFORMAT,
                "line 4");
    expect_nrrd("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 x 2\nencoding: raw\n\n", 8, VRC_EFORMAT,
                "line 4");
    expect_nrrd("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\nbogus: 1\n\n", 8,
                VRC_EFORMAT, "unknown field 'bogus'");
    expect_nrrd("NRRD0004\ntype: uchar\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n\n", 8,
                VRC_EFORMAT, "repeats");
    expect_nrrd("NRRD0004\ntype: quux\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n\n", 8, VRC_EFORMAT,
                "unknown type");
    expect_nrrd("NRRD0004\ntype: int64\ndimension: 3\nsizes: 2 2 2\nendian: little\nencoding: raw\n\n", 64,
                VRC_EUNSUPPORTED, "int64");
    expect_nrrd("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: ascii\n\n", 0,
                VRC_EFORMAT, "ASCII data ends after 0 of 8");
    expect_nrrd("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: hex\n\n", 0,
                VRC_EUNSUPPORTED, "hex");
    expect_nrrd("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: rle\n\n", 0, VRC_EFORMAT,
                "encoding");
    expect_nrrd("NRRD0004\ntype: short\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n\n", 16, VRC_EFORMAT,
                "endian");
    expect_nrrd("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\n\n", 8, VRC_EFORMAT, "encoding");
    expect_nrrd("NRRD0004\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n\n", 8, VRC_EFORMAT, "type");
    expect_nrrd("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\nspacings: 1 0 1\n\n", 8,
                VRC_EFORMAT, "spacings");
    expect_nrrd("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n"
                "space directions: (1,0,0) (0,0,0) (0,0,1)\n\n", 8, VRC_EFORMAT, "zero-length");
    expect_nrrd("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n"
                "space directions: (1,0,0) (0,1,0\n\n", 8, VRC_EFORMAT, "space directions");
    expect_nrrd("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n"
                "spacings: 1 1 1\nspace directions: (1,0,0) (0,1,0) (0,0,1)\n\n", 8, VRC_EFORMAT, "both");
    expect_nrrd("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 1 2\nencoding: raw\n\n", 4,
                VRC_EUNSUPPORTED, "at least 2");
    expect_nrrd("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 0 2\nencoding: raw\n\n", 0, VRC_EFORMAT,
                "sizes");
    expect_nrrd("NRRD0004\ntype: float\ndimension: 3\nsizes: 100000 100000 100000\nendian: little\n"
                "encoding: raw\n\n", 0, VRC_ELIMIT, "limit");
    expect_nrrd("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\nbyte skip: 20\n\n", 8,
                VRC_EFORMAT, "byte skip");
    expect_nrrd("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\nline skip: 3\n\n", 8,
                VRC_EFORMAT, "line skip");
    expect_nrrd("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\ndata file: x.raw\n", 0,
                VRC_EUNSUPPORTED, "base");
    expect_nrrd("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n"
                "data file: x%03d.raw 1 10 1\n", 0, VRC_EFORMAT, "names 10 files");
    expect_nrrd("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n"
                "data file: x%03d.raw 1 2 1\n", 0, VRC_EUNSUPPORTED, "base");
    expect_nrrd("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n"
                "data file: x%d%d.raw 1 2 1\n", 0, VRC_EFORMAT, "exactly one");
    expect_nrrd("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n"
                "data file: x%s.raw 1 2 1\n", 0, VRC_EFORMAT, "exactly one");
    expect_nrrd("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n"
                "data file: x%d.raw 5 1 1\n", 0, VRC_EFORMAT, "count from min to max");
    expect_nrrd("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n"
                "data file: LIST\n", 0, VRC_EFORMAT, "names no files");
    expect_nrrd("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n"
                "data file: LIST 4\na\n", 0, VRC_EFORMAT, "sub-dimension");
    expect_nrrd("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n"
                "space: right-anterior-superior-time\n\n", 8, VRC_EUNSUPPORTED, "space");
    expect_nrrd("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: gzip\nbyte skip: -1\n\n", 8,
                VRC_EFORMAT, "raw encoding");
    expect_nrrd("NRRD0004\nno colon here\n\n", 0, VRC_EFORMAT, "line 2");

    /* A float NaN voxel is named. */
    {
        buf b = { NULL, 0 };
        float f[8] = { 0, 1, 2, 3, 4, 5, 6, 7 };
        vrc_volume *v = NULL;
        f[5] = (float)NAN;
        buf_str(&b, "NRRD0004\ntype: float\ndimension: 3\nsizes: 2 2 2\nendian: little\nencoding: raw\n\n");
        {
            unsigned char e[4];
            int i;
            for (i = 0; i < 8; i++) {
                encode(e, f[i], "f32", 0);
                if (i == 5) memcpy(e, &f[5], 4); /* keep the NaN bits (little-endian host) */
                buf_add(&b, e, 4);
            }
        }
        CHECK_RC(load_mem(&v, &b, NULL), VRC_EFORMAT);
        CHECK(message_has("(1, 0, 1)"));
        free(b.p);
    }

    /* The max_voxels option. */
    {
        buf b = nrrd_file("u8", 0, (const int[3]){ 4, 4, 4 }, "", 0);
        vrc_volume_load_options o = VRC_VOLUME_LOAD_OPTIONS_INIT;
        vrc_volume *v = NULL;
        o.max_voxels = 63;
        CHECK_RC(load_mem(&v, &b, &o), VRC_ELIMIT);
        o.max_voxels = 64;
        CHECK_OK(load_mem(&v, &b, &o));
        vrc_volume_free(v);
        free(b.p);
    }
}

/* Every prefix of a valid file is an error, never a crash. */
static void test_truncations(const buf *b, const char *what)
{
    size_t n, bad = 0;
    for (n = 0; n < b->n; n++) {
        vrc_volume *v = NULL;
        vrc_result rc = vrc_volume_load_memory(&v, b->p, n, NULL);
        if (rc == VRC_OK || v != NULL || (rc != VRC_EFORMAT && rc != VRC_EUNSUPPORTED)) {
            if (!bad) fprintf(stderr, "  %s prefix %zu: %s\n", what, n, vrc_result_string(rc));
            bad++;
        }
        vrc_volume_free(v);
    }
    CHECK(bad == 0);
}

static void test_nrrd_detached(void)
{
    const int dims[3] = { 3, 4, 5 };
    buf vox = make_voxels("i16", 1, dims);
    const char *hdr = "NRRD0004\ntype: short\ndimension: 3\nsizes: 3 4 5\nendian: big\nencoding: raw\n"
                      "data file: sub/data.raw\nbyte skip: 4\n";
    char sub[300];
    vrc_volume *v = NULL;
    vrc_volume_load_options o = VRC_VOLUME_LOAD_OPTIONS_INIT;
    buf data = { NULL, 0 };

    snprintf(sub, sizeof sub, "%s/sub", tmpdir);
    if (mkdir(sub, 0700) != 0) perror("mkdir");
    buf_add(&data, "HEAD", 4);
    buf_add(&data, vox.p, vox.n);
    write_file(tmp_path("sub/data.raw"), data.p, data.n);
    write_file(tmp_path("vol.nhdr"), hdr, strlen(hdr));
    CHECK_OK(vrc_volume_load(&v, tmp_path("vol.nhdr"), NULL));
    check_pattern(v, "i16", dims);
    vrc_volume_free(v);

    /* From memory: refused without a base folder, read with one. */
    CHECK_RC(vrc_volume_load_memory(&v, hdr, strlen(hdr), NULL), VRC_EUNSUPPORTED);
    o.base_dir = tmpdir;
    CHECK_OK(vrc_volume_load_memory(&v, hdr, strlen(hdr), &o));
    check_pattern(v, "i16", dims);
    vrc_volume_free(v);

    /* A missing data file is an I/O error naming it. */
    {
        const char *h2 = "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\ndata file: nope.raw\n";
        write_file(tmp_path("missing.nhdr"), h2, strlen(h2));
        CHECK_RC(vrc_volume_load(&v, tmp_path("missing.nhdr"), NULL), VRC_EIO);
        CHECK(message_has("nope.raw"));
    }
    CHECK_RC(vrc_volume_load(&v, tmp_path("does-not-exist.nrrd"), NULL), VRC_EIO);
    CHECK(message_has("does-not-exist.nrrd"));

    /* An attached file through vrc_volume_load. */
    {
        buf b = nrrd_file("f32", 1, dims, "", 0);
        write_file(tmp_path("vol.nrrd"), b.p, b.n);
        CHECK_OK(vrc_volume_load(&v, tmp_path("vol.nrrd"), NULL));
        check_pattern(v, "f32", dims);
        vrc_volume_free(v);
        /* Found by content under another name. */
        write_file(tmp_path("vol.dat"), b.p, b.n);
        CHECK_OK(vrc_volume_load(&v, tmp_path("vol.dat"), NULL));
        check_pattern(v, "f32", dims);
        vrc_volume_free(v);
        free(b.p);
    }
    free(data.p);
    free(vox.p);
}

/* ---- MetaImage ----------------------------------------------------------- */

static buf mha_file(const char *type, int big, const int dims[3], const char *extra)
{
    buf b = { NULL, 0 }, vox = make_voxels(type, big, dims);
    char h[600];
    snprintf(h, sizeof h,
             "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = %s\n"
             "CompressedData = False\nTransformMatrix = 1 0 0 0 1 0 0 0 1\nOffset = 0 0 0\n"
             "ElementSpacing = 0.5 1 2.5\nDimSize = %d %d %d\nElementType = %s\n%s"
             "ElementDataFile = LOCAL\n",
             big ? "True" : "False", dims[0], dims[1], dims[2], met_type(type), extra);
    buf_str(&b, h);
    buf_add(&b, vox.p, vox.n);
    free(vox.p);
    return b;
}

static void test_metaimage(void)
{
    const int dims[3] = { 5, 3, 4 };
    size_t t;
    int big;
    vrc_volume *v = NULL;
    double s[3];
    buf b;

    for (t = 0; t < sizeof all_types / sizeof all_types[0]; t++)
        for (big = 0; big < 2; big++) {
            b = mha_file(all_types[t], big, dims, "");
            CHECK_OK(load_mem(&v, &b, NULL));
            check_pattern(v, all_types[t], dims);
            if (v) {
                vrc_volume_spacing(v, s);
                CHECK(s[0] == 0.5 && s[1] == 1 && s[2] == 2.5);
            }
            vrc_volume_free(v);
            v = NULL;
            if (t == 3 && big) test_truncations(&b, "mha");
            free(b.p);
        }

    /* ElementSize stands in for a missing ElementSpacing. */
    {
        buf vox = make_voxels("u8", 0, dims);
        b.p = NULL;
        b.n = 0;
        buf_str(&b, "NDims = 3\nDimSize = 5 3 4\nElementSize = 2 3 4\nElementType = MET_UCHAR\n"
                    "HeaderSize = 2\nElementDataFile = LOCAL\nxx");
        buf_add(&b, vox.p, vox.n);
        CHECK_OK(load_mem(&v, &b, NULL));
        check_pattern(v, "u8", dims);
        if (v) {
            vrc_volume_spacing(v, s);
            CHECK(s[0] == 2 && s[1] == 3 && s[2] == 4);
        }
        vrc_volume_free(v);
        free(b.p);
        free(vox.p);
    }

#if defined(VRC_TEST_HAVE_ZLIB)
    {
        buf vox = make_voxels("i16", 0, dims), z = compress_buf(&vox, 0);
        char h[300];
        b.p = NULL;
        b.n = 0;
        snprintf(h, sizeof h, "ObjectType = Image\nNDims = 3\nDimSize = 5 3 4\nElementType = MET_SHORT\n"
                 "CompressedData = True\nCompressedDataSize = %zu\nElementDataFile = LOCAL\n", z.n);
        buf_str(&b, h);
        buf_add(&b, z.p, z.n);
        CHECK_OK(load_mem(&v, &b, NULL));
        check_pattern(v, "i16", dims);
        vrc_volume_free(v);
        CHECK(strcmp(vrc_volume_load_warning(), "") == 0);
        CHECK_RC(vrc_volume_load_memory(&v, b.p, b.n - 1, NULL), VRC_EFORMAT);
        CHECK(message_has("truncated"));
        free(b.p);
        free(z.p);
        free(vox.p);
    }
#endif

    /* Detached .mhd with a data file. */
    {
        buf vox = make_voxels("u16", 1, dims);
        const char *h = "ObjectType = Image\nNDims = 3\nDimSize = 5 3 4\nElementType = MET_USHORT\n"
                        "ElementByteOrderMSB = True\nElementDataFile = vol.raw\n";
        write_file(tmp_path("vol.raw"), vox.p, vox.n);
        write_file(tmp_path("vol.mhd"), h, strlen(h));
        CHECK_OK(vrc_volume_load(&v, tmp_path("vol.mhd"), NULL));
        check_pattern(v, "u16", dims);
        vrc_volume_free(v);
        CHECK_RC(vrc_volume_load_memory(&v, h, strlen(h), NULL), VRC_EUNSUPPORTED);
        free(vox.p);
    }

    {
        struct { const char *h; vrc_result rc; const char *needle; } cases[] = {
            { "NDims = 2\nDimSize = 2 2\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n", VRC_EUNSUPPORTED,
              "NDims" },
            { "NDims = 3\nDimSize = 2 2\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n", VRC_EFORMAT,
              "line 2" },
            { "NDims = 3\nDimSize = 2 2 2\nElementType = MET_LONG_LONG\nElementDataFile = LOCAL\n",
              VRC_EUNSUPPORTED, "MET_LONG_LONG" },
            { "NDims = 3\nDimSize = 2 2 2\nElementType = UCHAR\nElementDataFile = LOCAL\n", VRC_EFORMAT,
              "line 3" },
            { "NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\nElementNumberOfChannels = 3\n"
              "ElementDataFile = LOCAL\n", VRC_EUNSUPPORTED, "channels" },
            { "NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\nBinaryData = False\nElementDataFile = LOCAL\n",
              VRC_EUNSUPPORTED, "ASCII" },
            { "ObjectType = Mesh\nNDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n",
              VRC_EUNSUPPORTED, "Mesh" },
            { "NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\n", VRC_EFORMAT, "line 4" },
            { "NDims = 3\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n", VRC_EFORMAT, "DimSize" },
            { "NDims = 3\nNDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n",
              VRC_EFORMAT, "repeats" },
            { "NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\nElementDataFile = LIST\n", VRC_EUNSUPPORTED,
              "several" },
            { "NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\nElementSpacing = 1 -0 1\n"
              "ElementDataFile = LOCAL\n", VRC_EFORMAT, "ElementSpacing" },
            { "NDims = 3\nDimSize = 70000 70000 70000\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n",
              VRC_ELIMIT, "limit" },
            { "NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\nElementDataFile = x.raw\n", VRC_EUNSUPPORTED,
              "base" },
            { "NDims = 3\nDimSize = 2 2 2\nthis line is wrong\n", VRC_EFORMAT, "line 3" },
        };
        size_t i;
        const char *no_file = "NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\n";
        CHECK_RC(vrc_volume_load_memory(&v, no_file, strlen(no_file), NULL), VRC_EFORMAT);
        CHECK(message_has("without ElementDataFile"));
        for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
            buf c = { NULL, 0 };
            buf_str(&c, cases[i].h);
            buf_add(&c, "\x01\x02\x03\x04\x05\x06\x07\x08", 8);
            CHECK_RC(load_mem(&v, &c, NULL), cases[i].rc);
            CHECK(v == NULL);
            CHECK(message_has(cases[i].needle));
            free(c.p);
        }
    }
}

/* ---- raw ----------------------------------------------------------------- */


/* ---- tolerance: ASCII, bzip2, several data files, orientation ------------ */

static void test_nrrd_ascii(void)
{
    const int dims[3] = { 4, 3, 2 };
    size_t t;
    for (t = 0; t < sizeof all_types / sizeof all_types[0]; t++) {
        const char *type = all_types[t];
        buf b = { NULL, 0 };
        char h[300], num[64];
        size_t i;
        vrc_volume *v = NULL;
        snprintf(h, sizeof h, "NRRD0005\ntype: %s\ndimension: 3\nsizes: 4 3 2\nencoding: %s\n\n",
                 nrrd_type(type, 0), t % 2 ? "text" : "ascii");
        buf_str(&b, h);
        for (i = 0; i < 24; i++) {
            /* blanks, line ends and commas all separate values */
            snprintf(num, sizeof num, "%.17g%s", pattern(i, type), i % 5 == 4 ? "\n" : i % 3 ? ", " : " ");
            buf_str(&b, num);
        }
        CHECK_OK(load_mem(&v, &b, NULL));
        check_pattern(v, type, dims);
        vrc_volume_free(v);
        free(b.p);
    }
    expect_nrrd("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: ascii\n\n1 2 3 4 5 6 7 8 9", 0,
                VRC_EFORMAT, "more ASCII data");
    expect_nrrd("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: ascii\n\n1 2 3 4 5 6 7 256", 0,
                VRC_EFORMAT, "is not a u8");
    expect_nrrd("NRRD0004\ntype: short\ndimension: 3\nsizes: 2 2 2\nencoding: ascii\n\n1 2 3 4 5 6 7 1.5", 0,
                VRC_EFORMAT, "is not a i16");
    expect_nrrd("NRRD0004\ntype: float\ndimension: 3\nsizes: 2 2 2\nencoding: ascii\n\n1 2 3 4 5 6 7 x", 0,
                VRC_EFORMAT, "not a number");
    expect_nrrd("NRRD0004\ntype: float\ndimension: 3\nsizes: 2 2 2\nencoding: ascii\n\n1 2 3 4 5 6 7 1e99", 0,
                VRC_EFORMAT, "finite float");
}

#if defined(VRC_TEST_HAVE_BZIP2)
static buf bzip2_buf(const buf *b)
{
    buf out = { NULL, 0 };
    unsigned int n = (unsigned int)(b->n + b->n / 50 + 1024);
    out.p = (unsigned char *)malloc(n);
    if (!out.p || BZ2_bzBuffToBuffCompress((char *)out.p, &n, (char *)b->p, (unsigned int)b->n, 9, 0, 0) != BZ_OK)
        exit(1);
    out.n = n;
    return out;
}
#endif

/* Compressed data holding far more than the header declares stops at the
 * declared size: quickly, and without allocating more. */
static void test_bombs(void)
{
    buf zeros = { NULL, 0 };
    zeros.n = (size_t)64 << 20;
    zeros.p = (unsigned char *)calloc(1, zeros.n);
    if (!zeros.p) exit(1);
#if defined(VRC_TEST_HAVE_ZLIB)
    {
        buf z = compress_buf(&zeros, 1), b = { NULL, 0 };
        vrc_volume *v = NULL;
        double t0 = (double)clock();
        buf_str(&b, "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 16 16 16\nencoding: gzip\n\n");
        buf_add(&b, z.p, z.n);
        CHECK_RC(load_mem(&v, &b, NULL), VRC_EFORMAT);
        CHECK(message_has("more than the 4096 bytes"));
        free(b.p);
        b.p = NULL;
        b.n = 0;
        free(z.p);
        z = compress_buf(&zeros, 0);
        buf_str(&b, "ObjectType = Image\nNDims = 3\nDimSize = 16 16 16\nElementType = MET_UCHAR\n"
                    "CompressedData = True\nElementDataFile = LOCAL\n");
        buf_add(&b, z.p, z.n);
        CHECK_RC(load_mem(&v, &b, NULL), VRC_EFORMAT);
        CHECK(message_has("more than the 4096 bytes"));
        CHECK(((double)clock() - t0) / CLOCKS_PER_SEC < 1.0);
        free(b.p);
        free(z.p);
    }
#endif
#if defined(VRC_TEST_HAVE_BZIP2)
    {
        buf z = bzip2_buf(&zeros), b = { NULL, 0 };
        vrc_volume *v = NULL;
        double t0 = (double)clock();
        buf_str(&b, "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 16 16 16\nencoding: bzip2\n\n");
        buf_add(&b, z.p, z.n);
        CHECK_RC(load_mem(&v, &b, NULL), VRC_EFORMAT);
        CHECK(message_has("more than the 4096 bytes"));
        CHECK(((double)clock() - t0) / CLOCKS_PER_SEC < 1.0);
        free(b.p);
        free(z.p);
    }
#endif
    free(zeros.p);
}

static void test_nrrd_bzip2(void)
{
#if defined(VRC_TEST_HAVE_BZIP2)
    const int dims[3] = { 5, 3, 4 };
    buf vox = make_voxels("i16", 0, dims), z = bzip2_buf(&vox), b = { NULL, 0 };
    vrc_volume *v = NULL;
    size_t n;
    buf_str(&b, "NRRD0004\ntype: short\ndimension: 3\nsizes: 5 3 4\nendian: little\nencoding: bz2\n\n");
    buf_add(&b, z.p, z.n);
    CHECK_OK(load_mem(&v, &b, NULL));
    check_pattern(v, "i16", dims);
    vrc_volume_free(v);
    /* every truncation is refused */
    for (n = b.n - z.n; n < b.n; n += 7) {
        vrc_result rc = vrc_volume_load_memory(&v, b.p, n, NULL);
        CHECK(rc == VRC_EFORMAT && v == NULL);
    }
    /* trailing bytes and corruption */
    buf_add(&b, "xx", 2);
    CHECK_RC(load_mem(&v, &b, NULL), VRC_EFORMAT);
    CHECK(message_has("follow the end"));
    b.n -= 2;
    b.p[b.n - z.n + 20] ^= 0x55;
    CHECK_RC(load_mem(&v, &b, NULL), VRC_EFORMAT);
    free(b.p);
    free(z.p);
    free(vox.p);
#endif
}

/* One data file per slice (the default sub-dimension), per row (LIST 1),
 * and the printf form counting up or down. */
static void test_nrrd_data_files(void)
{
    const int dims[3] = { 6, 4, 93 };
    buf vox = make_voxels("u16", 0, dims);
    const size_t slice = 6 * 4 * 2, row = 6 * 2;
    char hdr[8192], name[64];
    vrc_volume *v = NULL;
    int z, y;
    size_t off;

    /* the 93-file shape of the teem examples: quarter.%d 1 93 1 */
    for (z = 0; z < 93; z++) {
        snprintf(name, sizeof name, "quarter.%d", z + 1);
        write_file(tmp_path(name), vox.p + (size_t)z * slice, slice);
    }
    snprintf(hdr, sizeof hdr, "NRRD0004\ntype: ushort\ndimension: 3\nsizes: 6 4 93\nendian: little\n"
             "encoding: raw\nspacings: 1 1 2\ndata file: quarter.%%d 1 93 1\n");
    write_file(tmp_path("quarter.nhdr"), hdr, strlen(hdr));
    CHECK_OK(vrc_volume_load(&v, tmp_path("quarter.nhdr"), NULL));
    check_pattern(v, "u16", dims);
    vrc_volume_free(v);
    /* counting down, zero-padded, the sub-dimension given */
    for (z = 0; z < 93; z++) {
        snprintf(name, sizeof name, "down%03d.raw", 200 - 2 * z);
        write_file(tmp_path(name), vox.p + (size_t)z * slice, slice);
    }
    snprintf(hdr, sizeof hdr, "NRRD0004\ntype: ushort\ndimension: 3\nsizes: 6 4 93\nendian: little\n"
             "encoding: raw\ndata file: down%%03d.raw 200 16 -2 2\n");
    write_file(tmp_path("down.nhdr"), hdr, strlen(hdr));
    CHECK_OK(vrc_volume_load(&v, tmp_path("down.nhdr"), NULL));
    check_pattern(v, "u16", dims);
    vrc_volume_free(v);
    /* a missing one names itself */
    remove(tmp_path("down050.raw"));
    CHECK_RC(vrc_volume_load(&v, tmp_path("down.nhdr"), NULL), VRC_EIO);
    CHECK(message_has("down050.raw"));

    /* LIST 1: one file per row, 4 * 93 of them */
    off = (size_t)snprintf(hdr, sizeof hdr, "NRRD0004\ntype: ushort\ndimension: 3\nsizes: 6 4 93\n"
                           "endian: little\nencoding: raw\ndata file: LIST 1\n");
    for (z = 0; z < 93; z++)
        for (y = 0; y < 4; y++) {
            snprintf(name, sizeof name, "row-%d-%d.raw", z, y);
            write_file(tmp_path(name), vox.p + (size_t)z * slice + (size_t)y * row, row);
            off += (size_t)snprintf(hdr + off, sizeof hdr - off, "%s\n", name);
        }
    write_file(tmp_path("rows.nhdr"), hdr, strlen(hdr));
    CHECK_OK(vrc_volume_load(&v, tmp_path("rows.nhdr"), NULL));
    check_pattern(v, "u16", dims);
    vrc_volume_free(v);
    /* a LIST of slices that falls one short */
    off = (size_t)snprintf(hdr, sizeof hdr, "NRRD0004\ntype: ushort\ndimension: 3\nsizes: 6 4 93\n"
                           "endian: little\nencoding: raw\ndata file: LIST\n");
    for (z = 1; z < 93; z++) off += (size_t)snprintf(hdr + off, sizeof hdr - off, "quarter.%d\n", z);
    write_file(tmp_path("short.nhdr"), hdr, strlen(hdr));
    CHECK_RC(vrc_volume_load(&v, tmp_path("short.nhdr"), NULL), VRC_EFORMAT);
    CHECK(message_has("names 92 files"));
#if defined(VRC_TEST_HAVE_ZLIB)
    /* gzip per file, with LIST naming two halves (sub-dimension 3 would be one) */
    {
        buf half1 = { NULL, 0 }, half2 = { NULL, 0 }, z1, z2;
        const int d2[3] = { 6, 4, 2 };
        buf v2 = make_voxels("u16", 0, d2);
        buf_add(&half1, v2.p, slice);
        buf_add(&half2, v2.p + slice, slice);
        z1 = compress_buf(&half1, 1);
        z2 = compress_buf(&half2, 1);
        write_file(tmp_path("h1.raw.gz"), z1.p, z1.n);
        write_file(tmp_path("h2.raw.gz"), z2.p, z2.n);
        snprintf(hdr, sizeof hdr, "NRRD0004\ntype: ushort\ndimension: 3\nsizes: 6 4 2\nendian: little\n"
                 "encoding: gzip\ndata file: LIST\nh1.raw.gz\nh2.raw.gz\n");
        write_file(tmp_path("halves.nhdr"), hdr, strlen(hdr));
        CHECK_OK(vrc_volume_load(&v, tmp_path("halves.nhdr"), NULL));
        check_pattern(v, "u16", d2);
        vrc_volume_free(v);
        free(half1.p);
        free(half2.p);
        free(z1.p);
        free(z2.p);
        free(v2.p);
    }
#endif
    free(vox.p);
}

#if defined(__SANITIZE_ADDRESS__)
#define ADDRESS_SANITIZER 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define ADDRESS_SANITIZER 1
#endif
#endif

/* The load of `hdr` in a child whose address space is capped at 1 GiB (not
 * under ASan, whose shadow memory needs more): its result code. */
static vrc_result load_in_small_address_space(const char *hdr)
{
    pid_t pid = fork();
    int status = 0;
    if (pid == 0) {
        vrc_volume *v = NULL;
#if !defined(ADDRESS_SANITIZER)
        struct rlimit lim;
        lim.rlim_cur = lim.rlim_max = (rlim_t)1 << 30;
        if (setrlimit(RLIMIT_AS, &lim) != 0) _exit(100);
#endif
        _exit((int)-vrc_volume_load(&v, hdr, NULL));
    }
    if (pid < 0 || waitpid(pid, &status, 0) != pid || !WIFEXITED(status) || WEXITSTATUS(status) == 100) return 1;
    return (vrc_result)-WEXITSTATUS(status);
}

/* A small header naming a volume of 2 GiB in 1024 files asks for no memory
 * before its files are found: missing or short, it fails with what is wrong
 * with them, not with a failed allocation of the volume. */
static void test_nrrd_data_files_checked_first(void)
{
    static char hdr[1024 * 16];
    size_t off;
    int z;
    vrc_volume *v = NULL;
    write_file(tmp_path("tiny.raw"), "ab", 2);
    off = (size_t)snprintf(hdr, sizeof hdr, "NRRD0004\ntype: ushort\ndimension: 3\nsizes: 1024 1024 1024\n"
                           "endian: little\nencoding: raw\ndata file: LIST\n");
    for (z = 0; z < 1024; z++) off += (size_t)snprintf(hdr + off, sizeof hdr - off, "tiny.raw\n");
    write_file(tmp_path("big-short.nhdr"), hdr, off);
    CHECK_RC(load_in_small_address_space(tmp_path("big-short.nhdr")), VRC_EFORMAT);
    CHECK_RC(vrc_volume_load(&v, tmp_path("big-short.nhdr"), NULL), VRC_EFORMAT);
    CHECK(message_has("tiny.raw") && message_has("does not hold the voxels"));
    snprintf(hdr, sizeof hdr, "NRRD0004\ntype: ushort\ndimension: 3\nsizes: 1024 1024 1024\nendian: little\n"
             "encoding: raw\ndata file: absent%%04d.raw 1 1024 1\n");
    write_file(tmp_path("big-absent.nhdr"), hdr, strlen(hdr));
    CHECK_RC(load_in_small_address_space(tmp_path("big-absent.nhdr")), VRC_EIO);
    CHECK_RC(vrc_volume_load(&v, tmp_path("big-absent.nhdr"), NULL), VRC_EIO);
    CHECK(message_has("absent0001.raw"));
    CHECK(v == NULL);
}

static void check_geometry(const vrc_volume *v, uint32_t space, const double dir[9], const double origin[3])
{
    vrc_volume_geometry g = VRC_VOLUME_GEOMETRY_INIT;
    int i, bad = 0;
    if (!v) {
        CHECK(v != NULL);
        return;
    }
    CHECK_OK(vrc_volume_get_geometry(v, &g));
    CHECK(g.space == space);
    for (i = 0; i < 9; i++) bad += fabs(g.directions[i] - dir[i]) > 1e-12;
    for (i = 0; i < 3; i++) bad += fabs(g.origin[i] - origin[i]) > 1e-9;
    if (bad) {
        fprintf(stderr, "  geometry: space %u, directions", (unsigned)g.space);
        for (i = 0; i < 9; i++) fprintf(stderr, " %g", g.directions[i]);
        fprintf(stderr, ", origin %g %g %g\n", g.origin[0], g.origin[1], g.origin[2]);
    }
    CHECK(bad == 0);
}

static void test_orientation_fields(void)
{
    const int dims[3] = { 5, 3, 4 };
    vrc_volume *v = NULL;
    buf b;
    {
        const double dir[9] = { 0, 0.5, 0, 3, 0, 4, 0, 0, -1.5 }, origin[3] = { 1, 2, 3 };
        b = nrrd_file("u8", 0, dims, "space: right-anterior-superior\nspace directions: (0,0.5,0) (3,0,4) "
                      "(0,0,-1.5)\nspace origin: (1,2,3)\n", 0);
        CHECK_OK(load_mem(&v, &b, NULL));
        check_geometry(v, VRC_SPACE_RAS, dir, origin);
        vrc_volume_free(v);
        free(b.p);
    }
    {
        /* LAS arrives as RAS: x negated */
        const double dir[9] = { -2, 0, 0, 0, 1, 0, 0, 0, 1 }, origin[3] = { -10, 20, 30 };
        b = nrrd_file("u8", 0, dims, "space: LAS\nspace directions: (2,0,0) (0,1,0) (0,0,1)\n"
                      "space origin: (10,20,30)\n", 0);
        CHECK_OK(load_mem(&v, &b, NULL));
        check_geometry(v, VRC_SPACE_RAS, dir, origin);
        vrc_volume_free(v);
        free(b.p);
    }
    {
        /* a spacing option rescales that axis's step, keeping its direction */
        vrc_volume_load_options o = VRC_VOLUME_LOAD_OPTIONS_INIT;
        const double dir[9] = { 0, 0, 7, 1, 0, 0, 0, 1, 0 }, origin[3] = { 0, 0, 0 };
        o.spacing[0] = 7;
        b = nrrd_file("u8", 0, dims, "space: scanner-xyz\nspace directions: (0,0,2) (1,0,0) (0,1,0)\n", 0);
        CHECK_OK(load_mem(&v, &b, &o));
        check_geometry(v, VRC_SPACE_UNKNOWN, dir, origin);
        vrc_volume_free(v);
        free(b.p);
    }
    /* spacings only: the default convention, its space kept */
    {
        double sp[3];
        vrc_volume_geometry g = VRC_VOLUME_GEOMETRY_INIT;
        b = nrrd_file("u8", 0, dims, "spacings: 2 1 1\n", 0);
        CHECK_OK(load_mem(&v, &b, NULL));
        CHECK_OK(vrc_volume_get_geometry(v, &g));
        CHECK(g.space == VRC_SPACE_UNKNOWN && g.origin[0] == -4 && g.directions[0] == 2);
        vrc_volume_spacing(v, sp);
        CHECK(sp[0] == 2);
        vrc_volume_free(v);
        free(b.p);
    }
    expect_nrrd("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\nspace: RAS\n"
                "space directions: (1,0,0) (0,1,0) (1,1,0)\n\n", 8, VRC_EFORMAT, "singular");
    expect_nrrd("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\nspace: RAS\n"
                "space directions: (1,0,0) (0,1,0) (0,0,1)\nspace origin: (1,2)\n\n", 8, VRC_EFORMAT,
                "space origin");
    expect_nrrd("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\nspace dimension: 4\n\n", 8,
                VRC_EUNSUPPORTED, "space dimension");

    /* MetaImage: TransformMatrix's values 3a..3a+2 are index axis a, scaled
     * by ElementSpacing; Offset is voxel (0, 0, 0); the world is LPS.
     * AnatomicalOrientation names the side each axis runs from (ITK's RAI
     * is the identity); it gives the axes when there is no matrix. */
    {
        static const struct {
            const char *keys, *warning;
            double dir[9], origin[3];
        } cases[] = {
            { "Rotation = 0 -1 0 1 0 0 0 0 1\nPosition = -7 8.5 9\nAnatomicalOrientation = PRI\n", NULL,
              { 0, -0.5, 0, 1, 0, 0, 0, 0, 2.5 }, { -7, 8.5, 9 } },
            { "Rotation = 0 -1 0 1 0 0 0 0 1\nPosition = -7 8.5 9\nAnatomicalOrientation = RAI\n",
              "disagrees with TransformMatrix", { 0, -0.5, 0, 1, 0, 0, 0, 0, 2.5 }, { -7, 8.5, 9 } },
            { "AnatomicalOrientation = LAS\n", NULL, { -0.5, 0, 0, 0, 1, 0, 0, 0, -2.5 }, { 0, 0, 0 } },
            { "Origin = 1 2 3\nAnatomicalOrientation = SPR\n", NULL, { 0, 0, -0.5, 0, -1, 0, 2.5, 0, 0 },
              { 1, 2, 3 } },
        };
        size_t k;
        for (k = 0; k < sizeof cases / sizeof cases[0]; k++) {
            /* mha_file writes an identity and a zero Offset: replace them */
            const char *plain = "TransformMatrix = 1 0 0 0 1 0 0 0 1\nOffset = 0 0 0\n";
            buf c = { NULL, 0 };
            unsigned char *t;
            size_t head, skip = strlen(plain);
            b = mha_file("u8", 0, dims, "");
            t = (unsigned char *)strstr((char *)b.p, plain);
            head = (size_t)(t - b.p);
            buf_add(&c, b.p, head);
            buf_str(&c, cases[k].keys);
            buf_add(&c, b.p + head + skip, b.n - head - skip);
            CHECK_OK(load_mem(&v, &c, NULL));
            check_geometry(v, VRC_SPACE_LPS, cases[k].dir, cases[k].origin);
            if (cases[k].warning) CHECK(strstr(vrc_volume_load_warning(), cases[k].warning) != NULL);
            else CHECK(strcmp(vrc_volume_load_warning(), "") == 0);
            vrc_volume_free(v);
            free(c.p);
            free(b.p);
        }
    }
    {
        buf c = { NULL, 0 };
        buf_str(&c, "ObjectType = Image\nNDims = 4\nDimSize = 2 2 2 2\nElementType = MET_UCHAR\n"
                    "ElementDataFile = LOCAL\n");
        buf_add(&c, "0123456789abcdef", 16);
        CHECK_RC(load_mem(&v, &c, NULL), VRC_EUNSUPPORTED);
        CHECK(message_has("extract one"));
        free(c.p);
        c.p = NULL;
        c.n = 0;
        buf_str(&c, "ObjectType = Image\nNDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\n"
                    "TransformMatrix = 1 0 0 0 1 0\nElementDataFile = LOCAL\n01234567");
        CHECK_RC(load_mem(&v, &c, NULL), VRC_EFORMAT);
        CHECK(message_has("TransformMatrix has 6 values"));
        free(c.p);
        c.p = NULL;
        c.n = 0;
        buf_str(&c, "ObjectType = Image\nNDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\n"
                    "AnatomicalOrientation = XYZ\nElementDataFile = LOCAL\n01234567");
        CHECK_OK(load_mem(&v, &c, NULL));
        CHECK(strstr(vrc_volume_load_warning(), "AnatomicalOrientation") != NULL);
        vrc_volume_free(v);
        free(c.p);
    }
}

/* The .mhd + .zraw shape that writers leave with a stale
 * CompressedDataSize: decoded to the end of the stream, with a warning. */
static void test_stale_compressed_size(void)
{
#if defined(VRC_TEST_HAVE_ZLIB)
    const int dims[3] = { 5, 3, 4 };
    buf vox = make_voxels("i16", 0, dims), z = compress_buf(&vox, 0);
    char h[400];
    vrc_volume *v = NULL;
    size_t stale;
    for (stale = 0; stale < 3; stale++) {
        size_t claimed = stale == 0 ? z.n + 1000 : stale == 1 ? z.n / 2 : 0;
        snprintf(h, sizeof h, "ObjectType = Image\nNDims = 3\nDimSize = 5 3 4\nElementType = MET_SHORT\n"
                 "ElementSpacing = 1 1 1\nCompressedData = True\nCompressedDataSize = %zu\n"
                 "ElementDataFile = stale.zraw\n", claimed);
        write_file(tmp_path("stale.zraw"), z.p, z.n);
        write_file(tmp_path("stale.mhd"), h, strlen(h));
        CHECK_OK(vrc_volume_load(&v, tmp_path("stale.mhd"), NULL));
        check_pattern(v, "i16", dims);
        CHECK(strstr(vrc_volume_load_warning(), "CompressedDataSize") != NULL);
        CHECK(strstr(vrc_volume_load_warning(), "stale.zraw") != NULL);
        vrc_volume_free(v);
    }
    /* the warning is cleared by the next load */
    snprintf(h, sizeof h, "ObjectType = Image\nNDims = 3\nDimSize = 5 3 4\nElementType = MET_SHORT\n"
             "CompressedData = True\nCompressedDataSize = %zu\nElementDataFile = stale.zraw\n", z.n);
    write_file(tmp_path("fresh.mhd"), h, strlen(h));
    CHECK_OK(vrc_volume_load(&v, tmp_path("fresh.mhd"), NULL));
    CHECK(strcmp(vrc_volume_load_warning(), "") == 0);
    vrc_volume_free(v);
    free(z.p);
    free(vox.p);
#endif
}

static void test_raw(void)
{
    const int dims[3] = { 7, 3, 2 };
    vrc_volume_load_options o = VRC_VOLUME_LOAD_OPTIONS_INIT;
    vrc_volume *v = NULL;
    size_t t;
    double s[3];

    for (t = 0; t < sizeof all_types / sizeof all_types[0]; t++) {
        buf vox = make_voxels(all_types[t], t % 2, dims), b = { NULL, 0 };
        buf_add(&b, "0123456789", 10);
        buf_add(&b, vox.p, vox.n);
        memset(&o, 0, sizeof o);
        o.version = VRC_VOLUME_LOAD_OPTIONS_VERSION;
        o.format = VRC_VOLUME_FORMAT_RAW;
        o.raw_type = vrc_file_voxel_type_from_name(all_types[t]);
        CHECK(o.raw_type == t + 1);
        CHECK(strcmp(vrc_file_voxel_type_name(o.raw_type), all_types[t]) == 0);
        o.raw_endian = t % 2 ? VRC_ENDIAN_BIG : VRC_ENDIAN_DEFAULT;
        o.raw_dims[0] = 7;
        o.raw_dims[1] = 3;
        o.raw_dims[2] = 2;
        o.raw_header_bytes = 10;
        o.spacing[2] = 3;
        CHECK_OK(load_mem(&v, &b, &o));
        check_pattern(v, all_types[t], dims);
        if (v) {
            vrc_volume_spacing(v, s);
            CHECK(s[0] == 1 && s[1] == 1 && s[2] == 3);
        }
        vrc_volume_free(v);
        /* Through a file: by the options alone, whatever the name. */
        write_file(tmp_path("vol.raw"), b.p, b.n);
        o.format = 0;
        CHECK_OK(vrc_volume_load(&v, tmp_path("vol.raw"), &o));
        check_pattern(v, all_types[t], dims);
        vrc_volume_free(v);
        /* One byte too many or too few. */
        o.raw_header_bytes = 9;
        CHECK_RC(vrc_volume_load(&v, tmp_path("vol.raw"), &o), VRC_EFORMAT);
        CHECK(message_has("vol.raw"));
        o.raw_header_bytes = 11;
        o.format = VRC_VOLUME_FORMAT_RAW;
        CHECK_RC(load_mem(&v, &b, &o), VRC_EFORMAT);
        free(b.p);
        free(vox.p);
    }
    CHECK(vrc_file_voxel_type_from_name("uint16") == VRC_FILE_VOXEL_U16);
    CHECK(vrc_file_voxel_type_from_name("DOUBLE") == VRC_FILE_VOXEL_F64);
    CHECK(vrc_file_voxel_type_from_name("u64") == VRC_FILE_VOXEL_NONE);
    CHECK(vrc_file_voxel_type_from_name(NULL) == VRC_FILE_VOXEL_NONE);
    CHECK(strcmp(vrc_file_voxel_type_name(99), "none") == 0);

    /* Raw without type or dims. */
    memset(&o, 0, sizeof o);
    o.version = 1;
    o.format = VRC_VOLUME_FORMAT_RAW;
    CHECK_RC(vrc_volume_load_memory(&v, "abcdefgh", 8, &o), VRC_EINVAL);
    o.raw_type = VRC_FILE_VOXEL_U8;
    CHECK_RC(vrc_volume_load_memory(&v, "abcdefgh", 8, &o), VRC_EINVAL);
    o.raw_dims[0] = o.raw_dims[1] = o.raw_dims[2] = 2;
    CHECK_OK(vrc_volume_load_memory(&v, "abcdefgh", 8, &o));
    vrc_volume_free(v);
    o.raw_dims[0] = 1;
    o.raw_dims[2] = 4;
    CHECK_RC(vrc_volume_load_memory(&v, "abcdefgh", 8, &o), VRC_EUNSUPPORTED);
    /* Unknown content without raw options. */
    CHECK_RC(vrc_volume_load_memory(&v, "abcdefgh", 8, NULL), VRC_EFORMAT);
    write_file(tmp_path("mystery.bin"), "abcdefgh", 8);
    CHECK_RC(vrc_volume_load(&v, tmp_path("mystery.bin"), NULL), VRC_EFORMAT);
}

static void test_options(void)
{
    vrc_volume_load_options a = VRC_VOLUME_LOAD_OPTIONS_INIT, b;
    vrc_volume *v = (vrc_volume *)&a;
    memset(&b, 0xff, sizeof b);
    CHECK_OK(vrc_volume_load_options_init(&b, VRC_VOLUME_LOAD_OPTIONS_VERSION));
    CHECK(memcmp(&a, &b, sizeof a) == 0);
    CHECK_RC(vrc_volume_load_options_init(&b, 0), VRC_EINVAL);
    CHECK_RC(vrc_volume_load_options_init(&b, VRC_VOLUME_LOAD_OPTIONS_VERSION + 1), VRC_EVERSION);
    CHECK_RC(vrc_volume_load_options_init(NULL, 1), VRC_EINVAL);
    b.version = 2;
    CHECK_RC(vrc_volume_load_memory(&v, "NRRD", 4, &b), VRC_EVERSION);
    CHECK(v == NULL);
    b = a;
    b.window[0] = b.window[1] = 3;
    CHECK_RC(vrc_volume_load_memory(&v, "NRRD", 4, &b), VRC_EINVAL);
    b = a;
    b.flags = 8;
    CHECK_RC(vrc_volume_load_memory(&v, "NRRD", 4, &b), VRC_EINVAL);
    b = a;
    b.raw_type = 42;
    CHECK_RC(vrc_volume_load_memory(&v, "NRRD", 4, &b), VRC_EINVAL);
    CHECK_RC(vrc_volume_load(&v, NULL, NULL), VRC_EINVAL);
    CHECK_RC(vrc_volume_load(NULL, "x", NULL), VRC_EINVAL);
    CHECK_RC(vrc_volume_load_memory(&v, NULL, 3, NULL), VRC_EINVAL);
    CHECK_RC(vrc_volume_load_memory(&v, NULL, 0, NULL), VRC_EFORMAT);
}

/* ---- the real volumes ------------------------------------------------------ */

static int test_data(void)
{
    const char *dir = getenv("VRC_DATA_DIR");
    char path[1024];
    vrc_volume_load_options o = VRC_VOLUME_LOAD_OPTIONS_INIT;
    vrc_volume *v = NULL;
    FILE *f;
    if (!dir || !*dir) {
        printf("SKIP (no data): VRC_DATA_DIR is not set\n");
        return 77;
    }
    snprintf(path, sizeof path, "%s/bucky_32x32x32_uint8.raw", dir);
    f = fopen(path, "rb");
    if (!f) {
        printf("SKIP (no data): %s is absent (the shared data folder is not here)\n", path);
        return 77;
    }
    fclose(f);

    /* bucky: 32^3 u8; mean 35.9 per the data README. */
    o.raw_type = VRC_FILE_VOXEL_U8;
    o.raw_dims[0] = o.raw_dims[1] = o.raw_dims[2] = 32;
    CHECK_OK(vrc_volume_load(&v, path, &o));
    if (v) {
        const uint8_t *u = (const uint8_t *)vrc_volume_voxels(v);
        double sum = 0, w[2];
        size_t i;
        for (i = 0; i < 32 * 32 * 32; i++) sum += u[i];
        CHECK(fabs(sum / (32 * 32 * 32) - 35.9) < 0.1);
        vrc_volume_window(v, w);
        CHECK(w[0] == 0 && w[1] == 255);
    }
    vrc_volume_free(v);
    o.raw_dims[2] = 31;
    CHECK_RC(vrc_volume_load(&v, path, &o), VRC_EFORMAT);

    /* silicium: non-cubic 98 x 34 x 34. */
    snprintf(path, sizeof path, "%s/silicium_98x34x34_uint8.raw", dir);
    o.raw_dims[0] = 98;
    o.raw_dims[1] = 34;
    o.raw_dims[2] = 34;
    CHECK_OK(vrc_volume_load(&v, path, &o));
    vrc_volume_free(v);

    /* headsq: int16 little-endian, 0..3926, mean 508, spacing 3.2 3.2 1.5. */
    snprintf(path, sizeof path, "%s/headsq_64x64x93_int16le.raw", dir);
    o.raw_type = VRC_FILE_VOXEL_I16;
    o.raw_endian = VRC_ENDIAN_LITTLE;
    o.raw_dims[0] = 64;
    o.raw_dims[1] = 64;
    o.raw_dims[2] = 93;
    o.spacing[0] = o.spacing[1] = 3.2;
    o.spacing[2] = 1.5;
    CHECK_OK(vrc_volume_load(&v, path, &o));
    if (v) {
        const float *fv = (const float *)vrc_volume_voxels(v);
        double sum = 0, w[2], s[3];
        size_t i, n = 64 * 64 * 93;
        CHECK(vrc_volume_voxel_type(v) == VRC_VOXEL_F32);
        for (i = 0; i < n; i++) sum += fv[i];
        CHECK(fabs(sum / (double)n - 508) < 1);
        vrc_volume_window(v, w);
        CHECK(w[0] == 0 && w[1] == 3926);
        vrc_volume_spacing(v, s);
        CHECK(s[0] == 3.2 && s[1] == 3.2 && s[2] == 1.5);
    }
    vrc_volume_free(v);
    /* The same read as u16 (no value is negative): same window. */
    o.raw_type = VRC_FILE_VOXEL_U16;
    CHECK_OK(vrc_volume_load(&v, path, &o));
    if (v) {
        double w[2];
        vrc_volume_window(v, w);
        CHECK(vrc_volume_voxel_type(v) == VRC_VOXEL_U16);
        CHECK(w[0] == 0 && w[1] == 3926);
    }
    vrc_volume_free(v);
    /* Big-endian reading gives other values: the window moves. */
    o.raw_endian = VRC_ENDIAN_BIG;
    CHECK_OK(vrc_volume_load(&v, path, &o));
    if (v) {
        double w[2];
        vrc_volume_window(v, w);
        CHECK(w[1] != 3926);
    }
    vrc_volume_free(v);
    return check_report("test_volume_file --data");
}

int main(int argc, char **argv)
{
    (void)check_rand; /* check.h's generator is not needed here */
    if (argc > 1 && strcmp(argv[1], "--data") == 0) return test_data();
    snprintf(tmpdir, sizeof tmpdir, "/tmp/vrc-test-volume-XXXXXX");
    if (!mkdtemp(tmpdir)) {
        perror("mkdtemp");
        return 1;
    }
    test_options();
    test_nrrd_types();
    test_nrrd_fields();
    test_nrrd_gzip();
    test_nrrd_errors();
    {
        buf b = nrrd_file("i16", 1, (const int[3]){ 3, 2, 2 }, "spacings: 1 2 3\n", 0);
        test_truncations(&b, "nrrd");
        free(b.p);
    }
    test_nrrd_detached();
    test_metaimage();
    test_nrrd_ascii();
    test_nrrd_bzip2();
    test_bombs();
    test_nrrd_data_files();
    test_nrrd_data_files_checked_first();
    test_orientation_fields();
    test_stale_compressed_size();
    test_raw();
    {
        char cmd[128];
        snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
        if (system(cmd) != 0) fprintf(stderr, "could not remove %s\n", tmpdir);
    }
    return check_report("test_volume_file");
}
