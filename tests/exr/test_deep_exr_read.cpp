// tests/exr/test_deep_exr_read.cpp - reads vrc's EXR files back with
// OpenEXR's own C++ library (an independent reader):
//  - flat images (half and float, several compressions) equal the float
//    image they were written from, within half precision for half files;
//  - deep exports, flattened front to back here and by OpenEXR's
//    CompositeDeepScanLine, equal vrc_composite's image; their samples are
//    sorted, non-overlapping, with ZBack - Z = the sample distance.
#include <ImfArray.h>
#include <ImfChannelList.h>
#include <ImfCompositeDeepScanLine.h>
#include <ImfDeepFrameBuffer.h>
#include <ImfDeepScanLineInputFile.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfPartType.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <unistd.h>

#include "vrc.h"

static int failures = 0, checks = 0;

#define CHECK(cond)                                                                  \
    do {                                                                             \
        checks++;                                                                    \
        if (!(cond)) {                                                               \
            failures++;                                                              \
            std::fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond); \
        }                                                                            \
    } while (0)

#define REQUIRE_OK(call)                                                                   \
    do {                                                                                   \
        vrc_result rc_ = (call);                                                           \
        if (rc_ != VRC_OK) {                                                               \
            std::fprintf(stderr, "%s:%d: %s: %s (%s)\n", __FILE__, __LINE__, #call,         \
                         vrc_result_string(rc_), vrc_error_message());                     \
            std::exit(1);                                                                  \
        }                                                                                  \
    } while (0)

static std::string tmp_path(const char *name)
{
    const char *base = std::getenv("TMPDIR");
    std::string dir = (base && *base) ? base : "/tmp";
    return dir + "/vrc-exr-read-" + std::to_string((long)getpid()) + "-" + name;
}

struct Rgba {
    std::vector<float> r, g, b, a;
};

static Rgba read_flat(const std::string &path, int &w, int &h, Imf::PixelType &type)
{
    Imf::InputFile file(path.c_str());
    Imath::Box2i dw = file.header().dataWindow();
    w = dw.max.x - dw.min.x + 1;
    h = dw.max.y - dw.min.y + 1;
    const Imf::Channel *ch = file.header().channels().findChannel("R");
    type = ch ? ch->type : Imf::NUM_PIXELTYPES;
    Rgba out;
    out.r.assign((size_t)w * h, -1.0f);
    out.g = out.r;
    out.b = out.r;
    out.a = out.r;
    Imf::FrameBuffer fb;
    size_t xs = sizeof(float), ys = sizeof(float) * (size_t)w;
    char *base;
    base = (char *)(out.r.data() - dw.min.x - (size_t)dw.min.y * w);
    fb.insert("R", Imf::Slice(Imf::FLOAT, base, xs, ys));
    base = (char *)(out.g.data() - dw.min.x - (size_t)dw.min.y * w);
    fb.insert("G", Imf::Slice(Imf::FLOAT, base, xs, ys));
    base = (char *)(out.b.data() - dw.min.x - (size_t)dw.min.y * w);
    fb.insert("B", Imf::Slice(Imf::FLOAT, base, xs, ys));
    base = (char *)(out.a.data() - dw.min.x - (size_t)dw.min.y * w);
    fb.insert("A", Imf::Slice(Imf::FLOAT, base, xs, ys));
    file.setFrameBuffer(fb);
    file.readPixels(dw.min.y, dw.max.y);
    return out;
}

static bool close_half(float got, float want)
{
    // half has an 11-bit significand: rounding error at most 2^-11 relative
    // (plus the subnormal step near zero)
    return std::fabs(got - want) <= std::fabs(want) * (1.0f / 2048.0f) + 6.0e-8f;
}

static void test_flat(const vrc_image *img)
{
    const int32_t w = vrc_image_width(img), h = vrc_image_height(img);
    const float *px = vrc_image_data_const(img);
    const uint32_t types[2] = { VRC_EXR_PIXEL_HALF, VRC_EXR_PIXEL_FLOAT };
    const uint32_t comps[4] = { VRC_EXR_COMPRESSION_DEFAULT, VRC_EXR_COMPRESSION_NONE, VRC_EXR_COMPRESSION_PIZ,
                                VRC_EXR_COMPRESSION_RLE };
    for (uint32_t t : types)
        for (uint32_t c : comps) {
            vrc_exr_options o = VRC_EXR_OPTIONS_INIT;
            o.pixel_type = t;
            o.compression = c;
            std::string path = tmp_path("flat.exr");
            REQUIRE_OK(vrc_image_write_exr(img, path.c_str(), &o));
            int rw = 0, rh = 0;
            Imf::PixelType type;
            Rgba got = read_flat(path, rw, rh, type);
            CHECK(rw == w && rh == h);
            CHECK(type == (t == VRC_EXR_PIXEL_FLOAT ? Imf::FLOAT : Imf::HALF));
            if (rw != w || rh != h) continue;
            int bad = 0;
            for (size_t i = 0; i < (size_t)w * h; i++) {
                const float *p = px + 4 * i;
                float g[4] = { got.r[i], got.g[i], got.b[i], got.a[i] };
                for (int k = 0; k < 4; k++) {
                    bool ok = t == VRC_EXR_PIXEL_FLOAT ? g[k] == p[k] : close_half(g[k], p[k]);
                    if (!ok && bad++ < 3)
                        std::fprintf(stderr, "flat type %u comp %u pixel %zu ch %d: %g vs %g\n", t, c, i, k,
                                     (double)g[k], (double)p[k]);
                }
            }
            CHECK(bad == 0);
            unlink(path.c_str());
        }
}

// Read a deep file and flatten it front to back ("over"), in float as the
// composite does. Also checks the samples' depths.
// Where the ray of pixel (x, y) enters and leaves the volume's box (unit
// spacing, `half` = (size - 1) / 2), by our own slab test.
static bool ray_box(const vrc_camera *cam, int x, int y, double half, double &t0, double &t1)
{
    double o[3], d[3];
    vrc_camera_ray(cam, x + 0.5, y + 0.5, o, d);
    t0 = 0.0;
    t1 = 1e300;
    for (int a = 0; a < 3; a++) {
        if (d[a] == 0.0) {
            if (o[a] < -half || o[a] > half) return false;
            continue;
        }
        double ta = (-half - o[a]) / d[a], tb = (half - o[a]) / d[a];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
    }
    return t1 >= t0;
}

static void test_deep_file(const std::string &path, const vrc_image *ref, double dt, const int32_t rect[4],
                           const vrc_camera *cam, double half)
{
    Imf::DeepScanLineInputFile file(path.c_str());
    const Imf::Header &hd = file.header();
    Imath::Box2i dw = hd.dataWindow(), disp = hd.displayWindow();
    const int32_t W = vrc_image_width(ref), H = vrc_image_height(ref);
    CHECK(hd.type() == Imf::DEEPSCANLINE);
    CHECK(disp.min.x == 0 && disp.min.y == 0 && disp.max.x == W - 1 && disp.max.y == H - 1);
    CHECK(dw.min.x == rect[0] && dw.min.y == rect[1] && dw.max.x == rect[0] + rect[2] - 1 &&
          dw.max.y == rect[1] + rect[3] - 1);
    const char *names[6] = { "R", "G", "B", "A", "Z", "ZBack" };
    for (const char *n : names) {
        const Imf::Channel *ch = hd.channels().findChannel(n);
        CHECK(ch && ch->type == Imf::FLOAT);
    }
    const int w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
    Imf::Array2D<unsigned int> counts(h, w);
    Imf::Array2D<float *> chan[6];
    for (auto &c : chan) c.resizeErase(h, w);
    Imf::DeepFrameBuffer fb;
    fb.insertSampleCountSlice(Imf::Slice(Imf::UINT, (char *)(&counts[0][0] - dw.min.x - (size_t)dw.min.y * w),
                                         sizeof(unsigned int), sizeof(unsigned int) * w));
    for (int c = 0; c < 6; c++)
        fb.insert(names[c], Imf::DeepSlice(Imf::FLOAT, (char *)(&chan[c][0][0] - dw.min.x - (size_t)dw.min.y * w),
                                           sizeof(float *), sizeof(float *) * w, sizeof(float)));
    file.setFrameBuffer(fb);
    file.readPixelSampleCounts(dw.min.y, dw.max.y);
    std::vector<std::vector<float>> storage((size_t)w * h * 6);
    size_t total = 0;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            total += counts[y][x];
            for (int c = 0; c < 6; c++) {
                std::vector<float> &v = storage[((size_t)y * w + x) * 6 + c];
                v.resize(counts[y][x] ? counts[y][x] : 1);
                chan[c][y][x] = v.data();
            }
        }
    file.readPixels(dw.min.y, dw.max.y);
    CHECK(total > 100); // the test view must hold real content

    const float *px = vrc_image_data_const(ref);
    int bad = 0, bad_depth = 0, bad_geometry = 0, exact = 0;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            float acc[4] = { 0, 0, 0, 0 }, t = 1.0f; // colour, opacity and transmittance, as the composite
            unsigned n = counts[y][x];
            double te = 0, tx = 0;
            bool hit = ray_box(cam, x + dw.min.x, y + dw.min.y, half, te, tx);
            if (n > 0 && !hit) bad_geometry++;
            for (unsigned i = 0; i < n && hit; i++) {
                // each Z is the entry distance plus a whole number of steps
                double k = (chan[4][y][x][i] - te) / dt;
                if (std::fabs(k - std::floor(k + 0.5)) > 1e-3 * (1.0 + k) || k < -1e-3 ||
                    chan[4][y][x][i] > tx + 1e-3)
                    if (bad_geometry++ < 3)
                        std::fprintf(stderr, "pixel (%d, %d) sample %u: Z %g, entry %g, exit %g, dt %g\n",
                                     x + dw.min.x, y + dw.min.y, i, (double)chan[4][y][x][i], te, tx, dt);
            }
            for (unsigned i = 0; i < n; i++) {
                for (int k = 0; k < 4; k++) acc[k] += t * chan[k][y][x][i];
                t *= 1.0f - chan[3][y][x][i];
                float z = chan[4][y][x][i], zb = chan[5][y][x][i];
                if (!(z >= 0.0f) || std::fabs((zb - z) - dt) > 1e-4 * (1.0 + z) ||
                    (i > 0 && z < chan[5][y][x][i - 1] - 1e-4f * (1.0f + z)) || !(chan[3][y][x][i] > 0.0f))
                    bad_depth++;
            }
            const float *p = px + 4 * ((size_t)(y + dw.min.y) * W + (size_t)(x + dw.min.x));
            bool same = true;
            for (int k = 0; k < 4; k++) {
                if (acc[k] != p[k]) same = false;
                if (!close_half(acc[k], p[k]) && bad++ < 3)
                    std::fprintf(stderr, "deep pixel (%d, %d) ch %d: %g vs composite %g\n", x + dw.min.x,
                                 y + dw.min.y, k, (double)acc[k], (double)p[k]);
            }
            exact += same;
        }
    CHECK(bad == 0);
    CHECK(bad_depth == 0);
    CHECK(bad_geometry == 0);
    // the samples carry the composite's own arithmetic, so flattening in
    // float in the same order, weighting each by the transmittance in front
    // of it as the composite does (lib/composite_step.h), is exact
    CHECK(exact == w * h);

    // OpenEXR's own deep compositing (sorts by depth, handles volumes)
    Imf::CompositeDeepScanLine comp;
    comp.addSource(&file);
    std::vector<float> out((size_t)w * h * 4, -1.0f);
    Imf::FrameBuffer flat;
    for (int k = 0; k < 4; k++)
        flat.insert(names[k], Imf::Slice(Imf::FLOAT, (char *)(out.data() + k - 4 * (dw.min.x + (size_t)dw.min.y * w)),
                                         4 * sizeof(float), 4 * sizeof(float) * w));
    comp.setFrameBuffer(flat);
    comp.readPixels(dw.min.y, dw.max.y);
    int bad_comp = 0;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++)
            for (int k = 0; k < 4; k++) {
                float got = out[4 * ((size_t)y * w + x) + k];
                float want = px[4 * ((size_t)(y + dw.min.y) * W + (size_t)(x + dw.min.x)) + k];
                if (!(std::fabs(got - want) <= 2e-4f) && bad_comp++ < 3)
                    std::fprintf(stderr, "CompositeDeepScanLine (%d, %d) ch %d: %g vs composite %g\n",
                                 x + dw.min.x, y + dw.min.y, k, (double)got, (double)want);
            }
    CHECK(bad_comp == 0);
}

int main()
{
    vrc_volume *vol = nullptr;
    REQUIRE_OK(vrc_volume_create_phantom(&vol, VRC_PHANTOM_SHEPP_LOGAN, 40, VRC_VOXEL_U8));
    const float color[] = { 0.0f, 0.9f, 0.3f, 0.1f, 0.5f, 0.2f, 0.8f, 0.4f, 1.0f, 1.0f, 1.0f, 0.9f };
    const float op[] = { 0.0f, 0.0f, 0.2f, 0.05f, 0.5f, 0.3f, 1.0f, 0.9f };
    vrc_tf *tf = nullptr;
    REQUIRE_OK(vrc_tf_from_points(&tf, color, 3, op, 4, 0));

    // every storage, PLAIN and PACKED, eager and lazy, 8, 12 and 16 density
    // bits: 3 x 2 x 2 x 3 cases
    const uint32_t storages[3] = { VRC_STORAGE_PRESHADE, VRC_STORAGE_NONE, VRC_STORAGE_REFLECTION_CUBE };
    const uint32_t depths[3] = { 8, 12, 16 };
    for (int kind = 0; kind < 36; kind++) {
        int s = kind % 3, packed = (kind / 3) % 2, lazy = (kind / 6) % 2;
        vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
        co.width = 48;
        co.height = 36;
        co.projection = s == 1 ? VRC_PROJECTION_ORTHOGRAPHIC : VRC_PROJECTION_PERSPECTIVE;
        vrc_camera *cam = nullptr;
        REQUIRE_OK(vrc_camera_orbit(&cam, vol, 35.0, 25.0, 1.3, &co));
        vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
        bo.storage = storages[s];
        bo.encoding = packed ? VRC_ENCODING_PACKED : VRC_ENCODING_PLAIN;
        bo.flags = lazy ? VRC_BUILD_LAZY_SHADING : 0;
        bo.density_bits = depths[kind / 12];
        bo.step = s == 1 ? 0.6 : 1.0;
        vrc_cache *cache = nullptr;
        REQUIRE_OK(vrc_cache_build(&cache, vol, cam, &bo));
        vrc_image *img = nullptr;
        REQUIRE_OK(vrc_image_create(&img, co.width, co.height));
        vrc_composite_options o = VRC_COMPOSITE_OPTIONS_INIT;
        o.termination = s == 1 ? 0.95 : 0.0;
        REQUIRE_OK(vrc_composite(img, cache, tf, &o));
        if (kind == 0) test_flat(img);

        double dt = bo.step; // unit spacing: the sample distance is the step
        std::string path = tmp_path("deep.exr");
        REQUIRE_OK(vrc_export_deep_exr(cache, tf, path.c_str(), &o));
        const int32_t full[4] = { 0, 0, co.width, co.height };
        test_deep_file(path, img, dt, full, cam, 19.5);
        // a rectangle only
        vrc_composite_options r = o;
        r.rect[0] = 5;
        r.rect[1] = 7;
        r.rect[2] = 30;
        r.rect[3] = 20;
        REQUIRE_OK(vrc_export_deep_exr(cache, tf, path.c_str(), &r));
        test_deep_file(path, img, dt, r.rect, cam, 19.5);
        unlink(path.c_str());
        vrc_image_free(img);
        vrc_cache_free(cache);
        vrc_camera_free(cam);
    }
    vrc_tf_free(tf);
    vrc_volume_free(vol);
    std::printf("test_deep_exr_read: %d checks, %d failed\n", checks, failures);
    return failures ? 1 : 0;
}
