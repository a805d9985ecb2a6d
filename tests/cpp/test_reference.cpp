/* tests/cpp/test_reference.cpp - vrc against the independent GLM reference raycaster.
 *
 * Every case renders one view three ways: vrc_cache_build + vrc_composite,
 * vrc_render_direct, and vrcref::render (reference_raycaster.cpp, double
 * precision, its own camera, sampling, shading and compositing). The two vrc
 * images must be identical bit for bit (the library's documented contract);
 * each is compared with the reference.
 *
 * Tolerance. vrc works in single precision and quantizes densities and
 * shading terms to bytes, so rounding near a byte boundary can go the other
 * way; bit equality with a double-precision reference is impossible. The
 * reference therefore marks, per pixel, what may legitimately differ (see
 * reference_raycaster.hpp) and the test checks:
 *  1. per pixel, tight: every pixel that is not "structural" (no density,
 *     termination or zero-gradient decision on its ray within rounding of
 *     its threshold) matches in every channel within kFloatTol = 2e-5 plus,
 *     for colour, the pixel's shade_slack: the largest change that shading
 *     bytes near a boundary can make (1/255 per term that may flip, times
 *     the sample's weight w * a'). 2e-5 bounds single-precision
 *     front-to-back accumulation: about 2 * 150 samples * 2^-24 * 4 ops.
 *     Where only the sample count is in doubt (last sample on the exit face,
 *     e.g. axis-aligned orthographic rays) either outcome is accepted.
 *     Measured: at most 4.2e-7 beyond the slack; the slack itself is
 *     below 1/255 for all but a handful of pixels (checked: <= 1%).
 *  2. aggregate, over all pixels, structural ones included:
 *     - structural pixels at most kMaxStructural = 5% (so check 1 covers at
 *       least 95% of every image); measured at most 1.3% (neghip spike);
 *     - at most kMaxFracOff = 0.5% of pixels differ by more than 1/255 in
 *       any channel; measured 0;
 *     - mean absolute difference per channel at most kMaxMean = 1e-4;
 *       measured at most 7e-8;
 *     - largest difference of any channel at most kMaxAbs = 0.25: a density
 *       rounding to the neighbouring byte on a TF shoulder (the spikes here
 *       change opacity by up to 0.19 per entry) may move a pixel that much,
 *       no more unless rays or samples differ; measured at most 8.5e-4.
 *  3. every image is non-trivial: at least kMinCoverage = 2.5% of the
 *     reference's pixels have alpha above 0.02, so an empty image cannot
 *     pass by agreeing.
 * The figures are printed for every case. Mutations of the reference (a
 * half-step or half-voxel offset, gradients ignoring spacing, no opacity
 * correction, one-sided diffuse, no early termination, TF index floored,
 * unquantized D, a changed air level or shininess) each fail the suite.
 *
 * REFLECTION_CUBE (group cube) is checked the same way against the
 * reference's own model of the cube mapping (reference_raycaster.hpp,
 * Shading::cube_resolution): its shading terms are floats, so the slack is
 * only that of samples whose texel float rounding may change; measured
 * at most 1.1e-6 beyond it. A one-texel shift of the normal quantization
 * fails 35 checks.
 *
 * Usage: test_reference GROUP, GROUP one of ml, shell, aniso, options,
 * cube, neghip (neghip reads $VRC_DATA_DIR/neghip_64x64x64_uint8.raw and exits 77,
 * skipped, when the folder or the file is missing). */
#include "reference_raycaster.hpp"
#include "test_util.hpp"

#include <glm/gtc/constants.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <string>

namespace {

constexpr double kFloatTol = 2e-5;
constexpr double kMaxSlackFrac = 0.01;
constexpr double kMaxStructural = 0.05;
constexpr double kMaxFracOff = 0.005;
constexpr double kMaxMean = 1e-4;
constexpr double kMaxAbs = 0.25;
constexpr double kMinCoverage = 0.025;

/* ---- volumes -------------------------------------------------------------- */

struct TestVolume {
    std::string name;
    vt::VolumePtr vrc;
    std::unique_ptr<vrcref::Volume> ref;
};

template <typename T>
TestVolume make_test_volume(const std::string &name, const std::vector<T> &vox, vrcref::VoxelType type,
                            glm::ivec3 dims, glm::dvec3 spacing, glm::dvec2 window = glm::dvec2(0.0))
{
    TestVolume tv;
    tv.name = name;
    const int d[3] = {dims.x, dims.y, dims.z};
    const double s[3] = {spacing.x, spacing.y, spacing.z};
    const double w[2] = {window.x, window.y};
    tv.vrc = vt::make_volume(vox.data(), vox.size() * sizeof(T), uint32_t(type), d, s, w);
    /* The reference reads the same voxels, through the volume vrc made. */
    const void *mem = tv.vrc ? vrc_volume_voxels(tv.vrc.get()) : vox.data();
    tv.ref.reset(new vrcref::Volume(mem, type, dims, spacing, window));
    return tv;
}

/* Marschner-Lobb, 41^3 over [-1, 1]^3, values in [0, 1]. */
std::vector<double> marschner_lobb(int n)
{
    const double fm = 6.0, alpha = 0.25, pi = glm::pi<double>();
    std::vector<double> v(size_t(n) * n * n);
    size_t i = 0;
    for (int z = 0; z < n; ++z)
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                const double px = -1.0 + 2.0 * x / (n - 1), py = -1.0 + 2.0 * y / (n - 1),
                             pz = -1.0 + 2.0 * z / (n - 1);
                const double r = std::sqrt(px * px + py * py);
                const double rho_r = std::cos(2.0 * pi * fm * std::cos(pi * r / 2.0));
                v[i++] = (1.0 - std::sin(pi * pz / 2.0) + alpha * (1.0 + rho_r)) / (2.0 * (1.0 + alpha));
            }
    return v;
}

/* A solid core and a thin shell around it, 48^3; values in [0, 1]. */
std::vector<double> shell(int n)
{
    std::vector<double> v(size_t(n) * n * n);
    size_t i = 0;
    const double c = (n - 1) / 2.0;
    for (int z = 0; z < n; ++z)
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                /* slightly off-centre features so a flipped axis shows */
                const double r = std::sqrt((x - c) * (x - c) + (y - c) * (y - c) + (z - c) * (z - c)) / c;
                const double rb = std::sqrt((x - c - 6) * (x - c - 6) + (y - c + 3) * (y - c + 3) +
                                            (z - c - 4) * (z - c - 4)) / c;
                double d = 0.85 * std::exp(-std::pow((r - 0.72) / 0.07, 2.0)) +
                           1.0 / (1.0 + std::exp((rb - 0.3) / 0.03));
                v[i++] = std::min(1.0, d);
            }
    return v;
}

/* An anisotropic blob on a non-cubic grid with spacing (1, 1, 2): world
 * coordinates, so the field is round where the grid is not. */
std::vector<double> aniso(glm::ivec3 dims, glm::dvec3 spacing)
{
    std::vector<double> v(size_t(dims.x) * dims.y * dims.z);
    size_t i = 0;
    for (int z = 0; z < dims.z; ++z)
        for (int y = 0; y < dims.y; ++y)
            for (int x = 0; x < dims.x; ++x) {
                const glm::dvec3 p = (glm::dvec3(x, y, z) - 0.5 * glm::dvec3(dims - 1)) * spacing;
                const double e = std::exp(-(p.x * p.x / 300.0 + p.y * p.y / 120.0 + p.z * p.z / 350.0));
                const double tex = 0.75 + 0.25 * std::sin(0.35 * p.x) * std::cos(0.3 * p.y + 0.2 * p.z);
                const glm::dvec3 q = p - glm::dvec3(12.0, -6.0, 10.0);
                const double knob = 0.9 * std::exp(-glm::dot(q, q) / 18.0);
                v[i++] = std::min(1.0, e * tex + knob);
            }
    return v;
}

template <typename T> std::vector<T> quantize_to(const std::vector<double> &v, double scale)
{
    std::vector<T> out(v.size());
    for (size_t i = 0; i < v.size(); ++i) out[i] = T(std::floor(v[i] * scale + 0.5));
    return out;
}

std::vector<float> to_float(const std::vector<double> &v, double scale, double offset)
{
    std::vector<float> out(v.size());
    for (size_t i = 0; i < v.size(); ++i) out[i] = float(v[i] * scale + offset);
    return out;
}

/* ---- transfer functions ------------------------------------------------- */

struct TestTf {
    std::string name;
    std::vector<float> rgba; /* straight, opacity per unit length */
};

TestTf tf_from(const std::string &name, size_t entries, const std::function<glm::dvec4(double)> &f)
{
    TestTf t;
    t.name = name;
    for (size_t i = 0; i < entries; ++i) {
        const glm::dvec4 c = glm::clamp(f(double(i) / double(entries - 1)), 0.0, 1.0);
        for (int k = 0; k < 4; ++k) t.rgba.push_back(float(c[k]));
    }
    return t;
}

TestTf tf_ramp(size_t entries = 256, double gain = 0.12)
{
    return tf_from("ramp" + std::to_string(entries), entries, [gain](double x) {
        return glm::dvec4(0.2 + 0.8 * x, 0.9 - 0.6 * x, 0.5 + 0.4 * std::sin(6.0 * x), gain * x);
    });
}

TestTf tf_spike(double centre, double half_width = 0.02)
{
    return tf_from("spike", 256, [=](double x) {
        const double d = std::fabs(x - centre);
        const double a = d < half_width ? 0.95 : std::max(0.0, 0.95 * (1.0 - (d - half_width) / half_width));
        return glm::dvec4(1.0, 0.55, 0.1, a);
    });
}

TestTf tf_opaque(double threshold)
{
    return tf_from("opaque", 256, [=](double x) {
        return x > threshold ? glm::dvec4(0.75, 0.8, 0.95, 1.0) : glm::dvec4(0.0);
    });
}

/* ---- one case ----------------------------------------------------------------- */

struct View {
    bool orbit = true;
    double az = 0, el = 0, zoom = 1;
    glm::dvec3 eye{0.0}, target{0.0}, up{0.0, 0.0, 1.0}; /* look_at */
    bool ortho = false;
    double fovy = 0, ortho_height = 0;
    int W = 96, H = 80;
};

View orbit_view(double az, double el, bool ortho = false, double zoom = 1.0)
{
    View v;
    v.az = az;
    v.el = el;
    v.ortho = ortho;
    v.zoom = zoom;
    return v;
}

struct Options {
    double step = 0, air = 0, termination = 0;
    glm::dvec4 background{0.0};
    bool custom_shading = false;
    vrc_shading shading = VRC_SHADING_INIT;
    uint32_t storage = VRC_STORAGE_DEFAULT;
    uint32_t build_flags = 0;
    uint32_t density_bits = 8;
    uint32_t encoding = VRC_ENCODING_DEFAULT;
    uint32_t cube_resolution = 0; /* REFLECTION_CUBE: 0 = the library's 32 */
    /* REFLECTION_CUBE: a light and material given at composite time */
    bool composite_shading = false;
    vrc_shading cshading = VRC_SHADING_INIT;
};

struct Worst {
    double max_abs = 0, mean = 0, frac_off = 0, structural = 0, clean_excess = -1, clean_max = 0;
    int cases = 0;
} g_worst;

void run_case(const TestVolume &vol, const View &view, const TestTf &tf, const Options &o = Options(),
              const char *extra = "")
{
    char name[160], where[64];
    if (view.orbit)
        std::snprintf(where, sizeof where, "orbit az%g el%g z%g", view.az, view.el, view.zoom);
    else
        std::snprintf(where, sizeof where, "look_at");
    std::snprintf(name, sizeof name, "%s %s %s %s%s", vol.name.c_str(), view.ortho ? "ortho" : "persp", where,
                  tf.name.c_str(), extra);
    if (!vol.vrc) {
        VT_CHECK(false, "%s: no volume", name);
        return;
    }

    /* vrc camera */
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    co.projection = view.ortho ? VRC_PROJECTION_ORTHOGRAPHIC : VRC_PROJECTION_PERSPECTIVE;
    co.width = view.W;
    co.height = view.H;
    co.fovy_degrees = view.fovy;
    co.ortho_height = view.ortho_height;
    vrc_camera *cam_raw = nullptr;
    if (view.orbit) {
        VT_OK(vrc_camera_orbit(&cam_raw, vol.vrc.get(), view.az, view.el, view.zoom, &co));
    } else {
        const double e[3] = {view.eye.x, view.eye.y, view.eye.z},
                     t[3] = {view.target.x, view.target.y, view.target.z},
                     u[3] = {view.up.x, view.up.y, view.up.z};
        VT_OK(vrc_camera_look_at(&cam_raw, e, t, u, &co));
    }
    vt::CameraPtr cam(cam_raw);
    /* reference camera, from the same parameters */
    const vrcref::Camera rcam =
        view.orbit ? vrcref::orbit(*vol.ref, view.az, view.el, view.zoom, view.W, view.H, view.ortho, view.fovy,
                                   view.ortho_height)
                   : vrcref::look_at(view.eye, view.target, view.up, view.W, view.H, view.ortho, view.fovy,
                                     view.ortho_height);

    vrc_tf *tf_raw = nullptr;
    VT_OK(vrc_tf_create(&tf_raw, tf.rgba.data(), tf.rgba.size() / 4));
    vt::TfPtr vtf(tf_raw);
    if (!cam || !vtf) return;

    vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
    bo.step = o.step;
    bo.air_threshold = o.air;
    bo.storage = o.storage;
    bo.flags = o.build_flags;
    bo.density_bits = o.density_bits;
    bo.threads = 2;
    if (o.custom_shading) bo.shading = &o.shading;
    vrc_composite_options cpo = VRC_COMPOSITE_OPTIONS_INIT;
    cpo.termination = o.termination;
    for (int k = 0; k < 4; ++k) cpo.background[k] = float(o.background[k]);
    cpo.threads = 2;

    bo.encoding = o.encoding;
    bo.cube_resolution = o.cube_resolution;
    if (o.composite_shading) cpo.shading = &o.cshading;
    /* every storage, encoding and lazy shading is always compiled in: no
     * "unsupported" is accepted */
    vrc_cache *cache_raw = nullptr;
    VT_OK(vrc_cache_build(&cache_raw, vol.vrc.get(), cam.get(), &bo));
    vt::CachePtr cache(cache_raw);
    vrc_image *i1 = nullptr, *i2 = nullptr;
    VT_OK(vrc_image_create(&i1, view.W, view.H));
    VT_OK(vrc_image_create(&i2, view.W, view.H));
    vt::ImagePtr img_cache(i1), img_direct(i2);
    if (!cache || !img_cache || !img_direct) return;
    VT_OK(vrc_composite(img_cache.get(), cache.get(), vtf.get(), &cpo));
    VT_OK(vrc_render_direct(img_direct.get(), vol.vrc.get(), cam.get(), vtf.get(), &bo, &cpo));

    /* reference */
    vrcref::Params p;
    p.step = o.step > 0 ? o.step : 1.0;
    p.air_threshold = o.air;
    p.termination = o.termination > 0 ? o.termination : 0.99;
    p.density_bits = int(o.density_bits);
    p.background = o.background;
    p.shading.shaded = o.storage != VRC_STORAGE_NONE;
    if (o.storage == VRC_STORAGE_REFLECTION_CUBE) p.shading.cube_resolution = o.cube_resolution ? int(o.cube_resolution) : 32;
    /* the cube shades with the composite's light when one is given */
    const bool use_c = o.composite_shading && o.storage == VRC_STORAGE_REFLECTION_CUBE;
    if (o.custom_shading || use_c) {
        const vrc_shading &sh = use_c ? o.cshading : o.shading;
        p.shading.light_direction = glm::dvec3(sh.light_direction[0], sh.light_direction[1], sh.light_direction[2]);
        p.shading.ambient = sh.ambient;
        p.shading.diffuse = sh.diffuse;
        p.shading.specular = sh.specular;
        p.shading.shininess = sh.shininess;
    }
    vrcref::Table table;
    for (size_t i = 0; i < tf.rgba.size(); i += 4)
        table.emplace_back(tf.rgba[i], tf.rgba[i + 1], tf.rgba[i + 2], tf.rgba[i + 3]);
    const vrcref::Image ref = vrcref::render(*vol.ref, rcam, table, p);

    const size_t npx = size_t(view.W) * size_t(view.H);
    const float *pc = vrc_image_data_const(img_cache.get());
    const float *pd = vrc_image_data_const(img_direct.get());
    const bool same = std::memcmp(pc, pd, npx * 4 * sizeof(float)) == 0;
    size_t ndiff_direct = 0;
    for (size_t i = 0; i < npx * 4; ++i) ndiff_direct += pc[i] != pd[i];
    VT_CHECK(same, "%s: composite(build) != render_direct in %zu of %zu values", name, ndiff_direct, npx * 4);

    for (int which = 0; which < 2; ++which) {
        const float *px = which == 0 ? pc : pd;
        if (which == 1 && same) break; /* identical: the same figures */
        size_t n_struct = 0, n_off = 0, n_cover = 0, n_clean_bad = 0, n_alt = 0, n_slack = 0, n_why[3] = {0, 0, 0};
        double max_abs = 0, sum = 0, clean_excess = -1e9, clean_max = 0, max_slack = 0;
        int bx = -1, by = -1;
        for (int y = 0; y < view.H; ++y)
            for (int x = 0; x < view.W; ++x) {
                const size_t i = size_t(y) * size_t(view.W) + size_t(x);
                const vrcref::Pixel &rp = ref.pixels[i];
                const float *v = px + 4 * i;
                /* difference from one reference outcome: max channel, and
                 * the excess over the tolerance of check 1 */
                auto judge = [&](const glm::dvec4 &want, double slack, double &dmax, double &excess) {
                    dmax = 0;
                    excess = -1e9;
                    for (int k = 0; k < 4; ++k) {
                        const double e = std::fabs(double(v[k]) - want[k]);
                        dmax = std::max(dmax, e);
                        excess = std::max(excess, e - kFloatTol - (k < 3 ? slack : 0.0));
                    }
                };
                double pix_max, excess;
                judge(rp.rgba, rp.shade_slack, pix_max, excess);
                if (rp.has_alt) {
                    ++n_alt;
                    double amax, aexcess;
                    judge(rp.alt_rgba, rp.alt_slack, amax, aexcess);
                    if (aexcess < excess) { /* vrc took the other count */
                        excess = aexcess;
                        pix_max = amax;
                    }
                }
                for (int k = 0; k < 4; ++k) sum += std::fabs(double(v[k]) - rp.rgba[k]);
                if (pix_max > max_abs) {
                    max_abs = pix_max;
                    bx = x;
                    by = y;
                }
                n_off += pix_max > 1.0 / 255.0;
                n_cover += rp.rgba.a > 0.02;
                for (int b = 0; b < 3; ++b) n_why[b] += (rp.why >> b) & 1u;
                max_slack = std::max(max_slack, rp.shade_slack);
                n_slack += rp.shade_slack > 1.0 / 255.0;
                if (rp.structural) {
                    ++n_struct;
                } else {
                    clean_excess = std::max(clean_excess, excess);
                    clean_max = std::max(clean_max, pix_max);
                    if (excess > 0.0) {
                        if (n_clean_bad < 3)
                            std::fprintf(stderr,
                                         "  %s: pixel (%d, %d) vrc (%.6f %.6f %.6f %.6f) ref (%.6f %.6f %.6f "
                                         "%.6f) slack %.3g, %d samples%s\n",
                                         name, x, y, v[0], v[1], v[2], v[3], rp.rgba.r, rp.rgba.g, rp.rgba.b,
                                         rp.rgba.a, rp.shade_slack, rp.samples, rp.has_alt ? " (count in doubt)" : "");
                        ++n_clean_bad;
                    }
                }
            }
        const double frac_slack = double(n_slack) / double(npx);
        const double mean = sum / double(npx * 4), frac_off = double(n_off) / double(npx),
                     frac_struct = double(n_struct) / double(npx), cover = double(n_cover) / double(npx);
        const char *src = which == 0 ? "cache" : "direct";
        std::printf("  %-56s %s: max %.1e at (%d,%d), mean %.1e, >1/255 %.2f%%; non-structural: max %.1e, "
                    "beyond slack %+.1e; slack max %.1e, >1/255 %.2f%%; structural %.2f%% (density %zu, term %zu, "
                    "grad %zu); count in doubt %zu; cover %.0f%%\n",
                    name, src, max_abs, bx, by, mean, 100 * frac_off, clean_max, clean_excess + kFloatTol, max_slack,
                    100 * frac_slack, 100 * frac_struct, n_why[0], n_why[1], n_why[2], n_alt, 100 * cover);
        VT_CHECK(n_clean_bad == 0, "%s (%s): %zu non-structural pixels outside tolerance (worst excess %.3g)",
                 name, src, n_clean_bad, clean_excess);
        VT_CHECK(frac_slack <= kMaxSlackFrac, "%s (%s): %.2f%% pixels with a shading slack above 1/255", name,
                 src, 100 * frac_slack);
        VT_CHECK(frac_struct <= kMaxStructural, "%s (%s): %.2f%% structural pixels", name, src, 100 * frac_struct);
        VT_CHECK(frac_off <= kMaxFracOff, "%s (%s): %.3f%% pixels off by more than 1/255", name, src,
                 100 * frac_off);
        VT_CHECK(mean <= kMaxMean, "%s (%s): mean difference %.3g", name, src, mean);
        VT_CHECK(max_abs <= kMaxAbs, "%s (%s): max difference %.3g at (%d, %d)", name, src, max_abs, bx, by);
        VT_CHECK(cover >= kMinCoverage, "%s: only %.1f%% of the reference image covered: a useless case", name,
                 100 * cover);
        g_worst.clean_max = std::max(g_worst.clean_max, clean_max);
        g_worst.max_abs = std::max(g_worst.max_abs, max_abs);
        g_worst.mean = std::max(g_worst.mean, mean);
        g_worst.frac_off = std::max(g_worst.frac_off, frac_off);
        g_worst.structural = std::max(g_worst.structural, frac_struct);
        g_worst.clean_excess = std::max(g_worst.clean_excess, clean_excess);
    }
    ++g_worst.cases;
}

/* A light from (1, -2, 3) with a non-default material. */
vrc_shading side_light()
{
    vrc_shading s = VRC_SHADING_INIT;
    s.light_direction[0] = 1.0;
    s.light_direction[1] = -2.0;
    s.light_direction[2] = 3.0;
    s.ambient = 0.1f;
    s.diffuse = 0.9f;
    s.specular = 0.6f;
    s.shininess = 8.0f;
    return s;
}

/* ---- groups ------------------------------------------------------------------- */

void group_ml()
{
    const std::vector<double> ml = marschner_lobb(41);
    const glm::ivec3 dims(41);
    const TestVolume u8 = make_test_volume("ml-u8", quantize_to<uint8_t>(ml, 255.0), vrcref::VoxelType::U8, dims,
                                           glm::dvec3(1.0));
    const TestVolume f32 = make_test_volume("ml-f32", to_float(ml, 3.0, -1.0), vrcref::VoxelType::F32, dims,
                                            glm::dvec3(1.0));
    const TestVolume u16 = make_test_volume("ml-u16", quantize_to<uint16_t>(ml, 65535.0), vrcref::VoxelType::U16,
                                            dims, glm::dvec3(1.0));
    const TestTf ramp = tf_ramp(), spike = tf_spike(0.5), opaque = tf_opaque(0.45);
    for (const View &v : {orbit_view(30, 25), orbit_view(135, -40), orbit_view(260, 70)})
        for (const TestTf *t : {&ramp, &spike, &opaque}) run_case(u8, v, *t);
    for (const View &v : {orbit_view(0, 0, true), orbit_view(60, 30, true)})
        for (const TestTf *t : {&ramp, &spike}) run_case(f32, v, *t);
    run_case(u16, orbit_view(200, 10), ramp);
    run_case(u16, orbit_view(300, -20, true), opaque);
}

void group_shell()
{
    const glm::ivec3 dims(48);
    const TestVolume vol = make_test_volume("shell-u16", quantize_to<uint16_t>(shell(48), 60000.0),
                                            vrcref::VoxelType::U16, dims, glm::dvec3(1.0), glm::dvec2(2000, 60000));
    const TestTf ramp = tf_ramp(256, 0.3), spike = tf_spike(0.8, 0.03), opaque = tf_opaque(0.5);
    const TestTf ramp64 = tf_ramp(64, 0.3), ramp1024 = tf_ramp(1024, 0.3);
    for (const TestTf *t : {&ramp, &spike, &opaque}) run_case(vol, orbit_view(20, 30), *t);
    for (const TestTf *t : {&ramp, &ramp64, &opaque}) run_case(vol, orbit_view(110, -35, true), *t);
    run_case(vol, orbit_view(45, 0, false, 2.0), ramp1024);
}

void group_aniso()
{
    const glm::ivec3 dims(50, 36, 24);
    const glm::dvec3 spacing(1.0, 1.0, 2.0);
    const std::vector<double> field = aniso(dims, spacing);
    const TestVolume f32 = make_test_volume("aniso-f32", to_float(field, 100.0, 20.0), vrcref::VoxelType::F32,
                                            dims, spacing);
    const TestVolume u8 = make_test_volume("aniso-u8", quantize_to<uint8_t>(field, 255.0), vrcref::VoxelType::U8,
                                           dims, spacing);
    const TestTf ramp = tf_ramp(256, 0.15), spike = tf_spike(0.6), opaque = tf_opaque(0.55);
    for (const View &v : {orbit_view(0, 0), orbit_view(70, 35), orbit_view(210, -50)})
        for (const TestTf *t : {&ramp, &spike}) run_case(f32, v, *t);
    for (const View &v : {orbit_view(90, 0, true), orbit_view(330, 80, true)})
        for (const TestTf *t : {&ramp, &opaque}) run_case(u8, v, *t);
}

void group_options()
{
    const std::vector<double> ml = marschner_lobb(41);
    const TestVolume u8 = make_test_volume("ml-u8", quantize_to<uint8_t>(ml, 255.0), vrcref::VoxelType::U8,
                                           glm::ivec3(41), glm::dvec3(1.0));
    const glm::ivec3 adims(50, 36, 24);
    const TestVolume an = make_test_volume("aniso-u8", quantize_to<uint8_t>(aniso(adims, glm::dvec3(1, 1, 2)), 255.0),
                                           vrcref::VoxelType::U8, adims, glm::dvec3(1, 1, 2));
    const TestTf ramp = tf_ramp(), spike = tf_spike(0.5), opaque = tf_opaque(0.45);
    const View v = orbit_view(40, 20);
    Options o;

    o = Options();
    o.step = 0.5;
    run_case(u8, v, ramp, o, " step0.5");
    run_case(u8, v, spike, o, " step0.5");
    o.step = 0.75;
    run_case(an, orbit_view(150, 25), ramp, o, " step0.75");
    o = Options();
    o.step = 1.6;
    run_case(an, orbit_view(15, -10, true), ramp, o, " step1.6");

    o = Options();
    o.air = 0.1;
    run_case(u8, v, ramp, o, " air0.1");
    o = Options();
    o.termination = 0.9;
    run_case(u8, v, ramp, o, " term0.9");
    run_case(u8, v, opaque, o, " term0.9");
    o = Options();
    o.background = glm::dvec4(0.05, 0.1, 0.2, 0.4);
    run_case(u8, v, ramp, o, " background");

    o = Options();
    o.custom_shading = true;
    o.shading = side_light();
    run_case(u8, v, ramp, o, " light(1,-2,3)");
    run_case(an, orbit_view(250, 40), opaque, o, " light(1,-2,3)");

    o = Options();
    o.build_flags = VRC_BUILD_LAZY_SHADING;
    run_case(u8, orbit_view(290, -15), ramp, o, " lazy");
    o.encoding = VRC_ENCODING_PACKED;
    run_case(an, orbit_view(200, 30), spike, o, " lazy packed");
    o = Options();
    o.encoding = VRC_ENCODING_PACKED;
    run_case(u8, v, opaque, o, " packed");

    /* 12 and 16 density bits: the reference quantizes to as many levels */
    for (uint32_t bits : {12u, 16u}) {
        char tag[32];
        o = Options();
        o.density_bits = bits;
        std::snprintf(tag, sizeof tag, " bits%u", unsigned(bits));
        run_case(u8, v, ramp, o, tag);
        run_case(an, orbit_view(150, 25), spike, o, tag);
        o.storage = VRC_STORAGE_NONE;
        std::snprintf(tag, sizeof tag, " bits%u storage-none", unsigned(bits));
        run_case(an, orbit_view(100, -20, true), ramp, o, tag);
    }

    o = Options();
    o.storage = VRC_STORAGE_NONE;
    run_case(u8, v, ramp, o, " storage-none");
    run_case(an, orbit_view(100, -20, true), spike, o, " storage-none");

    /* look_at with a tilted up vector, a wide fov, an explicit ortho height */
    View la;
    la.orbit = false;
    la.eye = glm::dvec3(-55.0, -70.0, 40.0);
    la.target = glm::dvec3(2.0, -1.0, 3.0);
    la.up = glm::dvec3(0.3, 1.0, 0.2);
    la.fovy = 45;
    la.W = 80;
    la.H = 96;
    run_case(an, la, ramp, Options(), " tilted");
    la.ortho = true;
    la.ortho_height = 50.0;
    run_case(an, la, opaque, Options(), " tilted");
}

/* REFLECTION_CUBE against the reference's own model of the cube (faces,
 * texel index, texel-centre directions): every resolution class, both
 * projections, PLAIN and PACKED, lazy, and a light given at composite
 * time. A texel off by one moves D by about diffuse * 2/res per sample,
 * far beyond the tolerance, so the mapping is checked per pixel. */
void group_cube()
{
    const std::vector<double> ml = marschner_lobb(41);
    const TestVolume u8 = make_test_volume("ml-u8", quantize_to<uint8_t>(ml, 255.0), vrcref::VoxelType::U8,
                                           glm::ivec3(41), glm::dvec3(1.0));
    const glm::ivec3 sdims(48);
    const TestVolume sh = make_test_volume("shell-u16", quantize_to<uint16_t>(shell(48), 60000.0),
                                           vrcref::VoxelType::U16, sdims, glm::dvec3(1.0), glm::dvec2(2000, 60000));
    const glm::ivec3 adims(50, 36, 24);
    const TestVolume an = make_test_volume("aniso-f32", to_float(aniso(adims, glm::dvec3(1, 1, 2)), 100.0, 20.0),
                                           vrcref::VoxelType::F32, adims, glm::dvec3(1, 1, 2));
    const TestTf ramp = tf_ramp(), opaque = tf_opaque(0.45), sopaque = tf_opaque(0.5), spike = tf_spike(0.6);
    Options o;
    o.storage = VRC_STORAGE_REFLECTION_CUBE;
    run_case(u8, orbit_view(40, 20), ramp, o, " cube32");
    run_case(u8, orbit_view(135, -40), opaque, o, " cube32");
    run_case(sh, orbit_view(110, -35, true), sopaque, o, " cube32");
    run_case(an, orbit_view(70, 35), spike, o, " cube32");
    for (uint32_t res : {2u, 7u, 128u}) {
        o.cube_resolution = res;
        run_case(sh, orbit_view(20, 30), sopaque, o, (" cube" + std::to_string(res)).c_str());
    }
    o.cube_resolution = 16;
    o.encoding = VRC_ENCODING_PACKED;
    run_case(u8, orbit_view(260, 70), opaque, o, " cube16 packed");
    o.build_flags = VRC_BUILD_LAZY_SHADING;
    run_case(an, orbit_view(210, -50), ramp, o, " cube16 packed lazy");
    o = Options();
    o.storage = VRC_STORAGE_REFLECTION_CUBE;
    o.composite_shading = true;
    o.cshading = side_light();
    run_case(u8, orbit_view(40, 20), opaque, o, " cube32 relit(1,-2,3)");
    run_case(sh, orbit_view(300, 10, true), sopaque, o, " cube32 relit(1,-2,3)");
}

int group_neghip()
{
    const char *dir = std::getenv("VRC_DATA_DIR");
    if (!dir || !*dir) {
        std::printf("SKIP (no data): VRC_DATA_DIR is not set; the neghip case needs ../shared/data\n");
        return 77;
    }
    const std::string path = std::string(dir) + "/neghip_64x64x64_uint8.raw";
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        std::printf("SKIP (no data): %s not found (data folder absent)\n", path.c_str());
        return 77;
    }
    std::vector<uint8_t> vox(64 * 64 * 64);
    in.read(reinterpret_cast<char *>(vox.data()), std::streamsize(vox.size()));
    if (in.gcount() != std::streamsize(vox.size())) {
        VT_CHECK(false, "%s: short file (%ld bytes)", path.c_str(), long(in.gcount()));
        return 1;
    }
    const TestVolume vol = make_test_volume("neghip", vox, vrcref::VoxelType::U8, glm::ivec3(64), glm::dvec3(1.0));
    /* mid shells translucent, cores brighter */
    const TestTf shells = tf_from("shells", 256, [](double x) {
        const double a = x < 0.1 ? 0.0 : std::min(0.5, 0.4 * (x - 0.1));
        return glm::dvec4(0.3 + 0.7 * x, 0.4 + 0.3 * std::cos(5 * x), 1.0 - 0.8 * x, a);
    });
    const TestTf spike = tf_spike(0.4, 0.025); /* about 102/255: a mid shell */
    const TestTf opaque = tf_opaque(150.0 / 255.0);
    View v = orbit_view(30, 20);
    v.W = v.H = 128;
    run_case(vol, v, shells);
    v = orbit_view(120, -30, true);
    v.W = v.H = 128;
    run_case(vol, v, spike);
    v = orbit_view(250, 50);
    v.W = v.H = 128;
    run_case(vol, v, opaque);
    return -1;
}

} // namespace

int main(int argc, char **argv)
{
    const std::string group = argc > 1 ? argv[1] : "";
    if (group == "ml") group_ml();
    else if (group == "shell") group_shell();
    else if (group == "aniso") group_aniso();
    else if (group == "options") group_options();
    else if (group == "cube") group_cube();
    else if (group == "neghip") {
        const int rc = group_neghip();
        if (rc == 77) return 77;
    } else {
        std::fprintf(stderr, "usage: %s ml|shell|aniso|options|cube|neghip\n", argv[0]);
        return 2;
    }
    std::printf("tolerances: non-structural |d| <= %.0e + shade slack; slack > 1/255 <= %.0f%%; structural <= %.0f%%; "
                "off>1/255 <= %.1f%%; mean <= %.0e; max <= %.2f; cover >= %.1f%%\n",
                kFloatTol, 100 * kMaxSlackFrac, 100 * kMaxStructural, 100 * kMaxFracOff, kMaxMean, kMaxAbs,
                100 * kMinCoverage);
    std::printf("worst of %d cases: max %.3g, mean %.3g, off>1/255 %.3f%%, structural %.2f%%, "
                "non-structural max %.3g (excess over tolerance %+.2g)\n",
                g_worst.cases, g_worst.max_abs, g_worst.mean, 100 * g_worst.frac_off, 100 * g_worst.structural,
                g_worst.clean_max, g_worst.clean_excess);
    return vt::finish(("test_reference " + group).c_str());
}
