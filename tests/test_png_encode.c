#define _POSIX_C_SOURCE 200809L /* mkstemp */
/* tests/test_png_encode.c - vrc_image_encode_png(_alloc): the bytes decode
 * (through libpng's own reader here) to vrc_image_to_rgba8's pixels, the
 * fast preset stores rows unfiltered (zlib inflate of the IDAT chunks),
 * a too-small buffer learns the size it needs, bad options are refused,
 * and the file writer writes the same bytes. A build without libpng
 * answers VRC_EUNSUPPORTED. */
#include "check.h"

#include <unistd.h>

#if VRC_TEST_HAVE_PNG
#include <png.h>
#endif
#if VRC_TEST_HAVE_ZLIB
#include <zlib.h>
#endif

enum { W = 37, H = 23 };

static vrc_image *make_image(void)
{
    vrc_image *img;
    float *p;
    int x, y;
    REQUIRE_OK(vrc_image_create(&img, W, H));
    p = vrc_image_data(img);
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            float a = (float)((x * 7 + y * 3) % 11) / 10.0f;
            float *px = p + ((size_t)y * W + x) * 4;
            px[0] = a * (float)x / W;
            px[1] = a * (float)y / H;
            px[2] = a * 0.5f;
            px[3] = a;
        }
    return img;
}

#if VRC_TEST_HAVE_PNG
/* Decode with libpng's simplified reader and compare to to_rgba8. */
static int decodes_to(const uint8_t *png, size_t n, const vrc_image *img, const float *bg)
{
    png_image pi;
    uint8_t want[W * H * 4], got[W * H * 4];
    memset(&pi, 0, sizeof pi);
    pi.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_memory(&pi, png, n)) return 0;
    pi.format = PNG_FORMAT_RGBA;
    if (pi.width != W || pi.height != H) return 0;
    if (!png_image_finish_read(&pi, NULL, got, 0, NULL)) return 0;
    if (vrc_image_to_rgba8(img, want, sizeof want, bg) != VRC_OK) return 0;
    return memcmp(want, got, sizeof want) == 0;
}
#endif

#if VRC_TEST_HAVE_PNG && VRC_TEST_HAVE_ZLIB
static uint32_t be32(const uint8_t *p)
{
    return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
}

/* How many rows carry filter type 0 (none), or -1 when the file does not
 * inflate to H rows of 1 + 4 W bytes. */
static int unfiltered_rows(const uint8_t *png, size_t n)
{
    static uint8_t idat[1 << 16], raw[H * (1 + W * 4) + 1];
    size_t off = 8, len = 0;
    uLongf raw_len = sizeof raw;
    int y, none = 0;
    while (off + 12 <= n) {
        uint32_t clen = be32(png + off);
        if (memcmp(png + off + 4, "IDAT", 4) == 0) {
            if (len + clen > sizeof idat) return -1;
            memcpy(idat + len, png + off + 8, clen);
            len += clen;
        }
        off += 12 + (size_t)clen;
    }
    if (uncompress(raw, &raw_len, idat, (uLong)len) != Z_OK || raw_len != H * (1 + W * 4)) return -1;
    for (y = 0; y < H; y++) none += raw[(size_t)y * (1 + W * 4)] == 0;
    return none;
}
#endif

int main(void)
{
    vrc_image *img = make_image();
    vrc_png_options fast = VRC_PNG_OPTIONS_INIT, bad = VRC_PNG_OPTIONS_INIT;
    uint8_t *a = NULL;
    size_t na = 0, need = 0, got = 0;
    fast.preset = VRC_PNG_PRESET_FAST;

#if VRC_TEST_HAVE_PNG
    {
        uint8_t *b = NULL, *buf;
        size_t nb = 0;
        const float grey[3] = {0.25f, 0.5f, 0.75f};
        vrc_png_options small = VRC_PNG_OPTIONS_INIT, lvl = VRC_PNG_OPTIONS_INIT;
        small.preset = VRC_PNG_PRESET_SMALL;
        lvl.zlib_level = 3;
        CHECK_OK(vrc_image_encode_png_alloc(img, NULL, NULL, &a, &na));
        CHECK(a != NULL && na > 8 && memcmp(a, "\x89PNG\r\n\x1a\n", 8) == 0);
        CHECK(decodes_to(a, na, img, NULL));
        CHECK_OK(vrc_image_encode_png_alloc(img, NULL, &fast, &b, &nb));
        CHECK(decodes_to(b, nb, img, NULL));
        vrc_free(b);
        CHECK_OK(vrc_image_encode_png_alloc(img, NULL, &small, &b, &nb));
        CHECK(decodes_to(b, nb, img, NULL));
        CHECK(nb <= na);
        vrc_free(b);
        CHECK_OK(vrc_image_encode_png_alloc(img, NULL, &lvl, &b, &nb));
        CHECK(decodes_to(b, nb, img, NULL));
        vrc_free(b);
        CHECK_OK(vrc_image_encode_png_alloc(img, grey, &fast, &b, &nb));
        CHECK(decodes_to(b, nb, img, grey));
        CHECK(!decodes_to(b, nb, img, NULL)); /* the background really is in */
#if VRC_TEST_HAVE_ZLIB
        CHECK(unfiltered_rows(b, nb) == H);
        CHECK(unfiltered_rows(a, na) >= 0 && unfiltered_rows(a, na) < H); /* adaptive filters */
#endif
        vrc_free(b);

        /* the caller's buffer: too small learns the size, exact fits */
        CHECK_RC(vrc_image_encode_png(img, NULL, NULL, NULL, 0, &need), VRC_EBUFS);
        CHECK(need == na);
        CHECK(strstr(vrc_error_message(), "needs") != NULL);
        buf = (uint8_t *)malloc(na + 16);
        memset(buf, 0xab, na + 16);
        CHECK_RC(vrc_image_encode_png(img, NULL, NULL, buf, na - 1, &got), VRC_EBUFS);
        CHECK(got == na);
        CHECK(buf[na - 1] == 0xab); /* nothing written past the capacity */
        CHECK_OK(vrc_image_encode_png(img, NULL, NULL, buf, na + 16, &got));
        CHECK(got == na && memcmp(buf, a, na) == 0);
        CHECK(buf[na] == 0xab);
        free(buf);

        /* the file writer writes the same encoder's bytes */
        {
            char path[] = "/tmp/vrc-png-encode-XXXXXX";
            int fd = mkstemp(path);
            FILE *fp;
            uint8_t file[1 << 16];
            size_t nf = 0;
            CHECK(fd >= 0);
            if (fd >= 0) {
                close(fd);
                CHECK_OK(vrc_image_write_png(img, path, NULL));
                fp = fopen(path, "rb");
                CHECK(fp != NULL);
                if (fp) {
                    nf = fread(file, 1, sizeof file, fp);
                    fclose(fp);
                }
                CHECK(nf == na && memcmp(file, a, na) == 0);
                remove(path);
            }
        }
        vrc_free(a);
    }
#else
    CHECK_RC(vrc_image_encode_png_alloc(img, NULL, &fast, &a, &na), VRC_EUNSUPPORTED);
    CHECK(a == NULL && na == 0);
    CHECK_RC(vrc_image_encode_png(img, NULL, NULL, NULL, 0, &need), VRC_EUNSUPPORTED);
#endif

    /* bad arguments and options */
    CHECK_RC(vrc_image_encode_png_alloc(NULL, NULL, NULL, &a, &na), VRC_EINVAL);
    CHECK(a == NULL && na == 0);
    CHECK_RC(vrc_image_encode_png(img, NULL, NULL, NULL, 0, NULL), VRC_EINVAL);
    CHECK_RC(vrc_image_encode_png(img, NULL, NULL, NULL, 5, &got), VRC_EINVAL);
    CHECK_RC(vrc_image_encode_png_alloc(img, NULL, NULL, NULL, &na), VRC_EINVAL);
    bad.preset = 3;
    CHECK_RC(vrc_image_encode_png_alloc(img, NULL, &bad, &a, &na), VRC_EINVAL);
    bad.preset = 0;
    bad.zlib_level = 10;
    CHECK_RC(vrc_image_encode_png_alloc(img, NULL, &bad, &a, &na), VRC_EINVAL);
    bad.zlib_level = 0;
    bad.flags = 1;
    CHECK_RC(vrc_image_encode_png_alloc(img, NULL, &bad, &a, &na), VRC_EINVAL);
    bad.flags = 0;
    bad.version = VRC_PNG_OPTIONS_VERSION + 1;
    CHECK_RC(vrc_image_encode_png_alloc(img, NULL, &bad, &a, &na), VRC_EVERSION);
    CHECK_RC(vrc_png_options_init(&bad, 0), VRC_EINVAL);
    CHECK_RC(vrc_png_options_init(NULL, VRC_PNG_OPTIONS_VERSION), VRC_EINVAL);
    CHECK(a == NULL);

    vrc_image_free(img);
    return check_report("test_png_encode");
}
