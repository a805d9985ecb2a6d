/* tests/test_exr.c - EXR output (exr.h): options, every pixel type and
 * compression, an uncompressed float file parsed by hand (from the OpenEXR
 * file layout, not through OpenEXR), deep export of caches, atomic writes
 * and errors. Without OpenEXR the writers must return VRC_EUNSUPPORTED.
 * tests/exr/test_deep_exr_read.cpp reads the files with OpenEXR itself. */
#define _POSIX_C_SOURCE 200809L
#include "check.h"

#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <sys/stat.h>
#include <unistd.h>

static char tmp_dir[256];

static void path_in_tmp(char *out, size_t cap, const char *name)
{
    snprintf(out, cap, "%s/%s", tmp_dir, name);
}

static uint8_t *read_file(const char *path, size_t *size)
{
    FILE *fp = fopen(path, "rb");
    uint8_t *buf;
    long n;
    if (!fp) return NULL;
    fseek(fp, 0, SEEK_END);
    n = ftell(fp);
    fseek(fp, 0, SEEK_SET);
    buf = (uint8_t *)malloc(n > 0 ? (size_t)n : 1);
    if (fread(buf, 1, (size_t)n, fp) != (size_t)n) {
        free(buf);
        buf = NULL;
    }
    fclose(fp);
    *size = (size_t)n;
    return buf;
}

static int count_temp_files(void)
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

static int is_exr(const char *path)
{
    size_t n = 0;
    uint8_t *b = read_file(path, &n);
    int ok = b && n > 8 && b[0] == 0x76 && b[1] == 0x2f && b[2] == 0x31 && b[3] == 0x01;
    free(b);
    return ok;
}

/* A test image: smooth premultiplied colours, alpha varying, a few values
 * that need more than half precision. */
static vrc_image *test_image(int32_t w, int32_t h)
{
    vrc_image *img = NULL;
    float *p;
    int32_t x, y;
    REQUIRE_OK(vrc_image_create(&img, w, h));
    p = vrc_image_data(img);
    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++) {
            float *px = p + 4 * ((size_t)y * (size_t)w + (size_t)x);
            float a = (float)(x + 1) / (float)w;
            px[0] = a * (float)y / (float)h;
            px[1] = a * 0.5f;
            px[2] = a * (0.25f + 0.001f * (float)x);
            px[3] = a;
        }
    return img;
}

static float read_f32le(const uint8_t *p)
{
    uint32_t u = (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
    float f;
    memcpy(&f, &u, 4);
    return f;
}

/* Parse an uncompressed single-part scanline float RGBA file by hand and
 * compare every value with the image. Returns 1 when all match exactly. */
static int parse_flat_none_float(const char *path, const vrc_image *img)
{
    size_t n = 0, pos = 8;
    uint8_t *b = read_file(path, &n);
    int32_t w = vrc_image_width(img), h = vrc_image_height(img), y, found_channels = 0, ok = 1;
    const float *px = vrc_image_data_const(img);
    if (!b) return 0;
    /* header: name\0 type\0 int32 size, value; ends with an empty name */
    while (pos < n && b[pos] != 0) {
        const char *name = (const char *)b + pos, *type;
        uint32_t size;
        pos += strlen(name) + 1;
        type = (const char *)b + pos;
        pos += strlen(type) + 1;
        size = (uint32_t)b[pos] | (uint32_t)b[pos + 1] << 8 | (uint32_t)b[pos + 2] << 16 | (uint32_t)b[pos + 3] << 24;
        pos += 4;
        if (strcmp(name, "channels") == 0) {
            /* A, B, G, R, each: name\0 int32 type (2 = float) ... */
            const uint8_t *c = b + pos;
            found_channels = c[0] == 'A' && c[1] == 0 && c[2] == 2 && c[18] == 'B' && c[36] == 'G' && c[54] == 'R';
        }
        if (strcmp(name, "compression") == 0 && b[pos] != 0) ok = 0;
        pos += size;
    }
    pos += 1 + 8 * (size_t)h; /* end of header, then the offset table */
    if (!found_channels) ok = 0;
    for (y = 0; y < h && ok; y++) {
        int32_t x, c, line;
        static const int order[4] = { 3, 2, 1, 0 }; /* A B G R */
        if (pos + 8 > n) return 0;
        memcpy(&line, b + pos, 4); /* little-endian host assumed by this hand parser */
        if (line != y) ok = 0;
        pos += 8;
        for (c = 0; c < 4; c++)
            for (x = 0; x < w; x++, pos += 4)
                if (pos + 4 > n || read_f32le(b + pos) != px[4 * ((size_t)y * (size_t)w + (size_t)x) + order[c]])
                    ok = 0;
    }
    free(b);
    return ok;
}

static void test_flat(void)
{
    vrc_exr_options o, o_init = VRC_EXR_OPTIONS_INIT;
    vrc_image *img = test_image(33, 21);
    char path[512];
    uint32_t comp, type;
    CHECK_OK(vrc_exr_options_init(&o, VRC_EXR_OPTIONS_VERSION));
    CHECK(memcmp(&o, &o_init, sizeof o) == 0);
    CHECK_RC(vrc_exr_options_init(&o, 2), VRC_EVERSION);
    CHECK_RC(vrc_exr_options_init(NULL, 1), VRC_EINVAL);
    path_in_tmp(path, sizeof path, "flat.exr");
    CHECK_RC(vrc_image_write_exr(NULL, path, NULL), VRC_EINVAL);
    CHECK_RC(vrc_image_write_exr(img, NULL, NULL), VRC_EINVAL);
    o.pixel_type = 3;
    CHECK_RC(vrc_image_write_exr(img, path, &o), VRC_EINVAL);
    o.pixel_type = 0;
    o.compression = 6;
    CHECK_RC(vrc_image_write_exr(img, path, &o), VRC_EINVAL);
    o.compression = 0;
    o.flags = 1;
    CHECK_RC(vrc_image_write_exr(img, path, &o), VRC_EINVAL);
    o.flags = 0;
#if VRC_TEST_HAVE_EXR
    CHECK_OK(vrc_image_write_exr(img, path, NULL));
    CHECK(is_exr(path));
    for (type = 1; type <= 2; type++)
        for (comp = 1; comp <= 5; comp++) {
            char name[512];
            snprintf(name, sizeof name, "%s/flat_t%u_c%u.exr", tmp_dir, (unsigned)type, (unsigned)comp);
            o.pixel_type = type;
            o.compression = comp;
            CHECK_OK(vrc_image_write_exr(img, name, &o));
            CHECK(is_exr(name));
            if (type == VRC_EXR_PIXEL_FLOAT && comp == VRC_EXR_COMPRESSION_NONE) {
                CHECK(parse_flat_none_float(name, img));
            }
            unlink(name);
        }
    /* a 1x1 image and a tall one (ZIP blocks of 16 lines, PIZ of 32) */
    {
        vrc_image *tiny = test_image(1, 1), *tall = test_image(3, 77);
        o.pixel_type = 0;
        o.compression = 0;
        CHECK_OK(vrc_image_write_exr(tiny, path, &o));
        o.compression = VRC_EXR_COMPRESSION_PIZ;
        CHECK_OK(vrc_image_write_exr(tall, path, &o));
        vrc_image_free(tiny);
        vrc_image_free(tall);
    }
    /* failures: a missing folder, a folder as target (no temp file left) */
    CHECK_RC(vrc_image_write_exr(img, "/nonexistent/dir/a.exr", NULL), VRC_EIO);
    CHECK(strstr(vrc_error_message(), "/nonexistent/dir/a.exr") != NULL);
    {
        char sub[512];
        path_in_tmp(sub, sizeof sub, "folder.exr");
        CHECK(mkdir(sub, 0755) == 0);
        CHECK_RC(vrc_image_write_exr(img, sub, NULL), VRC_EIO);
        rmdir(sub);
    }
    CHECK(count_temp_files() == 0);
    unlink(path);
#else
    CHECK_RC(vrc_image_write_exr(img, path, NULL), VRC_EUNSUPPORTED);
    CHECK(access(path, F_OK) != 0);
    (void)comp;
    (void)type;
    (void)is_exr;
    (void)parse_flat_none_float;
#endif
    vrc_image_free(img);
}

static void test_deep(void)
{
    static const float color[] = { 0.0f, 1.0f, 0.2f, 0.1f, 1.0f, 0.3f, 0.6f, 1.0f };
    static const float op[] = { 0.0f, 0.0f, 0.3f, 0.1f, 1.0f, 0.8f };
    vrc_volume *vol = NULL;
    vrc_camera *cam = NULL;
    vrc_tf *tf = NULL;
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
    vrc_composite_options opts = VRC_COMPOSITE_OPTIONS_INIT;
    char path[512];
    uint32_t s;
    REQUIRE_OK(vrc_volume_create_phantom(&vol, VRC_PHANTOM_SHEPP_LOGAN, 24, VRC_VOXEL_U8));
    REQUIRE_OK(vrc_tf_from_points(&tf, color, 2, op, 3, 0));
    co.width = 20;
    co.height = 16;
    REQUIRE_OK(vrc_camera_orbit(&cam, vol, 10.0, 15.0, 1.0, &co));
    path_in_tmp(path, sizeof path, "deep.exr");
    for (s = 0; s < 2; s++) {
        vrc_cache *cache = NULL;
        bo.storage = s ? VRC_STORAGE_NONE : VRC_STORAGE_PRESHADE;
        REQUIRE_OK(vrc_cache_build(&cache, vol, cam, &bo));
        CHECK_RC(vrc_export_deep_exr(NULL, tf, path, NULL), VRC_EINVAL);
        CHECK_RC(vrc_export_deep_exr(cache, NULL, path, NULL), VRC_EINVAL);
        CHECK_RC(vrc_export_deep_exr(cache, tf, NULL, NULL), VRC_EINVAL);
#if VRC_TEST_HAVE_EXR
        opts.termination = -1.0; /* above 1 is fine: every sample (no early termination) */
        CHECK_RC(vrc_export_deep_exr(cache, tf, path, &opts), VRC_EINVAL);
        opts.termination = 0.0;
        CHECK_OK(vrc_export_deep_exr(cache, tf, path, NULL));
        CHECK(is_exr(path));
        {
            size_t n = 0;
            uint8_t *b = read_file(path, &n);
            /* version field: 2 with the "non-image" (deep) bit 0x800 */
            CHECK(b && n > 8 && b[4] == 2 && (b[5] & 0x08));
            free(b);
        }
        opts.rect[0] = 3;
        opts.rect[1] = 2;
        opts.rect[2] = 11;
        opts.rect[3] = 9;
        CHECK_OK(vrc_export_deep_exr(cache, tf, path, &opts));
        CHECK(is_exr(path));
        memset(opts.rect, 0, sizeof opts.rect);
        CHECK_RC(vrc_export_deep_exr(cache, tf, "/nonexistent/dir/d.exr", NULL), VRC_EIO);
        CHECK(count_temp_files() == 0);
#else
        CHECK_RC(vrc_export_deep_exr(cache, tf, path, NULL), VRC_EUNSUPPORTED);
        (void)opts;
#endif
        vrc_cache_free(cache);
    }
    unlink(path);
    vrc_camera_free(cam);
    vrc_tf_free(tf);
    vrc_volume_free(vol);
}

int main(void)
{
    const char *base = getenv("TMPDIR");
    snprintf(tmp_dir, sizeof tmp_dir, "%s/vrc-exr-XXXXXX", base && *base ? base : "/tmp");
    if (!mkdtemp(tmp_dir)) {
        fprintf(stderr, "cannot create a temporary folder: %s\n", strerror(errno));
        return 1;
    }
    test_flat();
    test_deep();
    CHECK(count_temp_files() == 0);
    rmdir(tmp_dir);
    return check_report("test_exr");
}
