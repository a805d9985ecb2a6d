/* tests/cpp/test_camera_glm.cpp - vrc's camera and trilinear sampling against GLM.
 *
 * - vrc_camera_view_matrix == glm::lookAt(eye, target, up);
 * - vrc_camera_projection_matrix == glm::perspective(fovy, w/h, near, far) or
 *   glm::ortho(-w/2, w/2, -h/2, h/2, near, far) (include/vrc/camera.h);
 * - vrc_camera_ray == the ray glm::unProject gives through the same window
 *   point (and the closed form of the conventions);
 * - vrc_camera_orbit's eye, target, up and ortho height per the conventions;
 * - vrc_volume_sample == a glm::mix trilinear of the voxel densities.
 *
 * Everything here is double precision on both sides except the sampled
 * density, which vrc returns as a float. Tolerances: matrices 1e-12
 * (relative to the largest entry), ray origins 1e-9 * scene size, ray
 * directions 1e-10, densities 2e-6 (a few float ulps of values in [0, 1]). */
#include "reference_raycaster.hpp"
#include "test_util.hpp"

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace {

glm::dmat4 to_mat(const double m[16])
{
    return glm::make_mat4(m); /* column-major, as GL and vrc store it */
}

double max_abs(const glm::dmat4 &m)
{
    double r = 0.0;
    for (int c = 0; c < 4; ++c)
        for (int i = 0; i < 4; ++i) r = std::max(r, std::fabs(m[c][i]));
    return r;
}

double mat_diff(const glm::dmat4 &a, const glm::dmat4 &b)
{
    double r = 0.0;
    for (int c = 0; c < 4; ++c)
        for (int i = 0; i < 4; ++i) r = std::max(r, std::fabs(a[c][i] - b[c][i]));
    return r;
}

glm::dvec3 v3(const double *p) { return glm::dvec3(p[0], p[1], p[2]); }

double g_worst_view = 0, g_worst_proj = 0, g_worst_origin = 0, g_worst_dir = 0;

/* Check one vrc camera against the GLM camera of the same parameters. */
void check_camera(const vrc_camera *cam, const glm::dvec3 &eye, const glm::dvec3 &target,
                  const glm::dvec3 &up, int W, int H, bool ortho, double fovy,
                  double ortho_height, const char *what)
{
    VT_CHECK(vrc_camera_width(cam) == W && vrc_camera_height(cam) == H, "%s: size %dx%d, want %dx%d",
             what, vrc_camera_width(cam), vrc_camera_height(cam), W, H);
    VT_CHECK(vrc_camera_projection(cam) ==
                 (ortho ? uint32_t(VRC_PROJECTION_ORTHOGRAPHIC) : uint32_t(VRC_PROJECTION_PERSPECTIVE)),
             "%s: projection %u", what, vrc_camera_projection(cam));

    const double dist = glm::length(target - eye);
    const double scale = std::max(1.0, glm::length(eye));

    /* view */
    double m[16];
    vrc_camera_view_matrix(cam, m);
    const glm::dmat4 view = glm::lookAt(eye, target, up);
    const double dv = mat_diff(to_mat(m), view) / std::max(1.0, max_abs(view));
    g_worst_view = std::max(g_worst_view, dv);
    VT_CHECK(dv <= 1e-12, "%s: view matrix differs from glm::lookAt by %.3g", what, dv);

    /* eye and forward */
    double e[3], f[3];
    vrc_camera_eye(cam, e, f);
    VT_CHECK(glm::length(v3(e) - eye) <= 1e-12 * scale, "%s: eye (%g %g %g), want (%g %g %g)", what,
             e[0], e[1], e[2], eye.x, eye.y, eye.z);
    VT_CHECK(glm::length(v3(f) - glm::normalize(target - eye)) <= 1e-12, "%s: forward (%g %g %g)", what,
             f[0], f[1], f[2]);

    /* projection, for a couple of near/far pairs */
    const double aspect = double(W) / double(H);
    const double nears[2] = {0.1 * dist, 0.5}, fars[2] = {10.0 * dist, 3.0 * dist + 7.0};
    for (int k = 0; k < 2; ++k) {
        vrc_camera_projection_matrix(cam, nears[k], fars[k], m);
        glm::dmat4 proj;
        if (ortho) {
            const double h = ortho_height, w = h * aspect;
            proj = glm::ortho(-w / 2, w / 2, -h / 2, h / 2, nears[k], fars[k]);
        } else {
            proj = glm::perspective(glm::radians(fovy), aspect, nears[k], fars[k]);
        }
        const double dp = mat_diff(to_mat(m), proj) / std::max(1.0, max_abs(proj));
        g_worst_proj = std::max(g_worst_proj, dp);
        VT_CHECK(dp <= 1e-12, "%s: projection (near %g far %g) differs from GLM by %.3g", what,
                 nears[k], fars[k], dp);
    }

    /* rays through unProject: pixel centres, corners and odd points */
    const double hgt = ortho_height, wdt = hgt * aspect;
    const glm::dmat4 unproj = ortho ? glm::ortho(-wdt / 2, wdt / 2, -hgt / 2, hgt / 2, 0.0, 2.0 * dist + 10.0)
                                    : glm::perspective(glm::radians(fovy), aspect, 0.25 * dist, 4.0 * dist);
    const glm::dvec4 viewport(0, 0, W, H);
    const double pts[][2] = {{0.5, 0.5},           {W - 0.5, 0.5},     {0.5, H - 0.5},
                             {W - 0.5, H - 0.5},   {W / 2.0, H / 2.0}, {W / 2.0 + 0.5, H / 2.0 + 0.5},
                             {0.0, 0.0},           {double(W), double(H)}, {W * 0.3 + 0.5, H * 0.8 + 0.5},
                             {W * 0.77, H * 0.13}, {-3.25, H + 2.0}};
    for (const auto &pt : pts) {
        double o[3], d[3];
        vrc_camera_ray(cam, pt[0], pt[1], o, d);
        const glm::dvec3 p0 = glm::unProject(glm::dvec3(pt[0], H - pt[1], 0.0), view, unproj, viewport);
        const glm::dvec3 p1 = glm::unProject(glm::dvec3(pt[0], H - pt[1], 1.0), view, unproj, viewport);
        const glm::dvec3 want_d = glm::normalize(p1 - p0);
        const glm::dvec3 want_o = ortho ? p0 : glm::dvec3(glm::inverse(view)[3]);
        const double eo = glm::length(v3(o) - want_o) / scale, ed = glm::length(v3(d) - want_d);
        g_worst_origin = std::max(g_worst_origin, eo);
        g_worst_dir = std::max(g_worst_dir, ed);
        VT_CHECK(eo <= 1e-9, "%s: ray (%g, %g) origin (%g %g %g), unProject gives (%g %g %g)", what, pt[0],
                 pt[1], o[0], o[1], o[2], want_o.x, want_o.y, want_o.z);
        VT_CHECK(ed <= 1e-10, "%s: ray (%g, %g) direction (%g %g %g), unProject gives (%g %g %g)", what,
                 pt[0], pt[1], d[0], d[1], d[2], want_d.x, want_d.y, want_d.z);
        VT_CHECK(std::fabs(glm::length(v3(d)) - 1.0) <= 1e-12, "%s: direction not unit", what);

        /* and the reference camera (which the reference renderer uses) */
        vrcref::Camera rc = vrcref::look_at(eye, target, up, W, H, ortho, fovy, ortho_height);
        glm::dvec3 ro, rd;
        rc.ray(pt[0], pt[1], ro, rd);
        VT_CHECK(glm::length(ro - v3(o)) <= 1e-9 * scale && glm::length(rd - v3(d)) <= 1e-10,
                 "%s: reference camera ray (%g, %g) disagrees", what, pt[0], pt[1]);
    }

    /* The closed form of the conventions at every 7th pixel centre. */
    const glm::dvec3 fw = glm::normalize(target - eye);
    const glm::dvec3 r = glm::normalize(glm::cross(fw, up));
    const glm::dvec3 u = glm::cross(r, fw);
    const double th = std::tan(glm::radians(fovy) / 2.0);
    double worst = 0.0;
    for (int py = 0; py < H; py += 7)
        for (int px = 0; px < W; px += 7) {
            const double nx = 2.0 * (px + 0.5) / W - 1.0, ny = 1.0 - 2.0 * (py + 0.5) / H;
            glm::dvec3 wo, wd;
            if (ortho) {
                wo = eye + r * nx * (ortho_height / 2) * aspect + u * ny * (ortho_height / 2);
                wd = fw;
            } else {
                wo = eye;
                wd = glm::normalize(fw + r * nx * th * aspect + u * ny * th);
            }
            double o[3], d[3];
            vrc_camera_ray(cam, px + 0.5, py + 0.5, o, d);
            worst = std::max(worst, std::max(glm::length(v3(o) - wo) / scale, glm::length(v3(d) - wd)));
        }
    VT_CHECK(worst <= 1e-10, "%s: rays differ from the conventions' closed form by %.3g", what, worst);
}

void test_look_at()
{
    struct Case {
        glm::dvec3 eye, target, up;
        int W, H;
        bool ortho;
        double fovy, ortho_height;
    } cases[] = {
        {{0, -100, 0}, {0, 0, 0}, {0, 0, 1}, 96, 80, false, 30, 0},
        {{3, -7, 2}, {0.5, 1, -0.25}, {0, 0, 1}, 64, 64, false, 45, 0},
        {{-40, 25, 60}, {1, 2, 3}, {0.3, 1, 0.2}, 33, 71, false, 12.5, 0},
        {{10, 10, 10}, {0, 0, 0}, {0, 1, 0}, 128, 40, false, 150, 0},
        {{0, 0, 50}, {0, 0, 0}, {0, 1, 0}, 50, 50, false, 60, 0},   /* looking down -z */
        {{0, -100, 0}, {0, 0, 0}, {0, 0, 1}, 96, 80, true, 30, 0},  /* default ortho height */
        {{5, -60, 30}, {0, 2, -1}, {0, 0, 1}, 80, 96, true, 30, 37.5},
        {{-20, -3, 9}, {4, 4, 4}, {1, 1, 1}, 17, 9, true, 30, 0},
    };
    int n = 0;
    for (const Case &c : cases) {
        vrc_camera_options opts = VRC_CAMERA_OPTIONS_INIT;
        opts.projection = c.ortho ? VRC_PROJECTION_ORTHOGRAPHIC : VRC_PROJECTION_PERSPECTIVE;
        opts.width = c.W;
        opts.height = c.H;
        opts.fovy_degrees = c.fovy == 30 ? 0.0 : c.fovy; /* 0 = the default 30 */
        opts.ortho_height = c.ortho_height;
        vrc_camera *cam = nullptr;
        const double eye[3] = {c.eye.x, c.eye.y, c.eye.z}, tgt[3] = {c.target.x, c.target.y, c.target.z},
                     up[3] = {c.up.x, c.up.y, c.up.z};
        VT_OK(vrc_camera_look_at(&cam, eye, tgt, up, &opts));
        if (!cam) continue;
        const double h = c.ortho_height > 0 ? c.ortho_height
                                            : glm::length(c.target - c.eye) * 2.0 * std::tan(glm::radians(15.0));
        char what[64];
        std::snprintf(what, sizeof what, "look_at case %d", n++);
        check_camera(cam, c.eye, c.target, c.up, c.W, c.H, c.ortho, c.fovy, h, what);
        vrc_camera_free(cam);
    }

    /* defaults: NULL options = perspective 512 x 512, fov 30 */
    vrc_camera *cam = nullptr;
    const double eye[3] = {1, -9, 2}, tgt[3] = {0, 0, 0}, up[3] = {0, 0, 1};
    VT_OK(vrc_camera_look_at(&cam, eye, tgt, up, nullptr));
    if (cam) {
        check_camera(cam, v3(eye), v3(tgt), v3(up), 512, 512, false, 30.0, 1.0, "look_at defaults");
        vrc_camera_free(cam);
    }

    /* invalid cameras are refused */
    const double same[3] = {1, -9, 2}, upf[3] = {-1, 9, -2};
    VT_CHECK(vrc_camera_look_at(&cam, eye, same, up, nullptr) == VRC_EINVAL, "eye == target accepted");
    VT_CHECK(vrc_camera_look_at(&cam, eye, tgt, upf, nullptr) == VRC_EINVAL, "up parallel to view accepted");
}

void test_orbit()
{
    /* a non-cubic, anisotropic volume: R depends on every axis */
    const int dims[3] = {20, 12, 7};
    const double spacing[3] = {1.0, 1.5, 2.0};
    std::vector<uint8_t> vox(static_cast<size_t>(dims[0] * dims[1] * dims[2]), 7);
    vt::VolumePtr vol = vt::make_volume(vox.data(), vox.size(), VRC_VOXEL_U8, dims, spacing, nullptr);
    if (!vol) return;
    const vrcref::Volume ref(vox.data(), vrcref::VoxelType::U8, glm::ivec3(20, 12, 7),
                             glm::dvec3(1.0, 1.5, 2.0));
    const double R = 0.5 * glm::length(glm::dvec3(19.0, 11 * 1.5, 6 * 2.0));

    struct Case {
        double az, el, zoom;
        bool ortho;
        double fovy, ortho_height;
        int W, H;
    } cases[] = {
        {0, 0, 1, false, 30, 0, 96, 80},    {35, 20, 1, false, 30, 0, 96, 80},
        {120, -30, 1.7, false, 30, 0, 64, 64}, {250, 60, 0.6, false, 50, 0, 40, 70},
        {-75, 95, 1, false, 30, 0, 32, 32},  /* el clamped to 89.9 */
        {10, -120, 2, false, 20, 0, 32, 32}, /* el clamped to -89.9 */
        {0, 0, 1, true, 30, 0, 96, 80},     {200, 45, 2.5, true, 30, 0, 50, 30},
        {310, -10, 1, true, 30, 33.0, 64, 48}, {90, 89.9, 1, true, 30, 0, 20, 20},
    };
    int n = 0;
    for (const Case &c : cases) {
        vrc_camera_options opts = VRC_CAMERA_OPTIONS_INIT;
        opts.projection = c.ortho ? VRC_PROJECTION_ORTHOGRAPHIC : VRC_PROJECTION_PERSPECTIVE;
        opts.width = c.W;
        opts.height = c.H;
        opts.fovy_degrees = c.fovy;
        opts.ortho_height = c.ortho_height;
        vrc_camera *cam = nullptr;
        VT_OK(vrc_camera_orbit(&cam, vol.get(), c.az, c.el, c.zoom, &opts));
        if (!cam) continue;
        char what[64];
        std::snprintf(what, sizeof what, "orbit case %d (az %g el %g)", n++, c.az, c.el);

        /* the eye by the conventions, written out here */
        const double el = glm::radians(std::min(89.9, std::max(-89.9, c.el))), az = glm::radians(c.az);
        const glm::dvec3 e(std::sin(az) * std::cos(el), -std::cos(az) * std::cos(el), std::sin(el));
        const glm::dvec3 eye = c.ortho ? e * 2.0 * R : e * (R / std::sin(glm::radians(c.fovy) / 2) / c.zoom);
        const glm::dvec3 ref_eye = vrcref::orbit_eye(ref, c.az, c.el, c.zoom, c.ortho, c.fovy);
        VT_CHECK(glm::length(ref_eye - eye) <= 1e-12 * R, "%s: reference orbit eye differs", what);
        const double h = c.ortho_height > 0 ? c.ortho_height : 2.0 * R / c.zoom;
        check_camera(cam, eye, glm::dvec3(0.0), glm::dvec3(0, 0, 1), c.W, c.H, c.ortho, c.fovy, h, what);

        /* the centre ray passes through the origin */
        double o[3], d[3];
        vrc_camera_ray(cam, c.W / 2.0, c.H / 2.0, o, d);
        const glm::dvec3 oo = v3(o), dd = v3(d);
        const double miss = glm::length(oo - glm::dot(oo, dd) * dd);
        VT_CHECK(miss <= 1e-9 * R, "%s: centre ray misses the origin by %g", what, miss);
        vrc_camera_free(cam);
    }
    vrc_camera *cam = nullptr;
    VT_CHECK(vrc_camera_orbit(&cam, vol.get(), 0, 0, 0.0, nullptr) == VRC_EINVAL, "zoom 0 accepted");
    VT_CHECK(vrc_camera_orbit(&cam, vol.get(), 0, 0, -1.0, nullptr) == VRC_EINVAL, "zoom -1 accepted");
}

/* vrc_volume_sample vs the reference's glm::mix trilinear. */
template <typename T>
void check_sampling(const char *what, const std::vector<T> &vox, uint32_t type, vrcref::VoxelType rtype,
                    glm::ivec3 dims, glm::dvec3 spacing, glm::dvec2 window, glm::dvec2 want_window,
                    uint64_t seed)
{
    const int d[3] = {dims.x, dims.y, dims.z};
    const double s[3] = {spacing.x, spacing.y, spacing.z};
    const double w[2] = {window.x, window.y};
    vt::VolumePtr vol = vt::make_volume(vox.data(), vox.size() * sizeof(T), type, d, s, w);
    if (!vol) return;
    const vrcref::Volume ref(vox.data(), rtype, dims, spacing, window);

    double got_w[2], got_s[3];
    int32_t got_d[3];
    vrc_volume_window(vol.get(), got_w);
    vrc_volume_spacing(vol.get(), got_s);
    vrc_volume_dims(vol.get(), got_d);
    VT_CHECK(got_w[0] == want_window.x && got_w[1] == want_window.y, "%s: window %g..%g, want %g..%g", what,
             got_w[0], got_w[1], want_window.x, want_window.y);
    VT_CHECK(ref.window() == want_window, "%s: reference window", what);
    VT_CHECK(got_d[0] == dims.x && got_d[1] == dims.y && got_d[2] == dims.z, "%s: dims", what);
    for (int a = 0; a < 3; ++a)
        VT_CHECK(got_s[a] == (spacing[a] == 0.0 ? 1.0 : spacing[a]), "%s: spacing[%d] = %g", what, a, got_s[a]);
    VT_CHECK(vrc_volume_voxel_type(vol.get()) == type, "%s: voxel type", what);
    VT_CHECK(std::memcmp(vrc_volume_voxels(vol.get()), vox.data(), vox.size() * sizeof(T)) == 0,
             "%s: voxels differ from the input", what);

    const glm::dvec3 half = ref.half_extent();
    vt::Rng rng(seed);
    double worst = 0.0;
    int bad = 0, total = 0;
    auto probe = [&](const glm::dvec3 &p) {
        const double pp[3] = {p.x, p.y, p.z};
        const double got = vrc_volume_sample(vol.get(), pp);
        const double want = ref.sample(p);
        const double e = std::fabs(got - want);
        worst = std::max(worst, e);
        ++total;
        if (e > 2e-6 && bad++ < 5)
            std::fprintf(stderr, "  %s: sample(%g, %g, %g) = %.9g, trilinear gives %.9g\n", what, p.x, p.y,
                         p.z, got, want);
    };
    for (int i = 0; i < 4000; ++i) /* inside */
        probe(glm::dvec3(rng.uniform(-half.x, half.x), rng.uniform(-half.y, half.y), rng.uniform(-half.z, half.z)));
    for (int i = 0; i < 500; ++i) /* around: clamped to the box */
        probe(glm::dvec3(rng.uniform(-2 * half.x, 2 * half.x), rng.uniform(-2 * half.y, 2 * half.y),
                         rng.uniform(-2 * half.z, 2 * half.z)));
    for (int i = 0; i < 300; ++i) { /* voxel centres, faces, edges and corners */
        glm::dvec3 p;
        for (int a = 0; a < 3; ++a) {
            const int k = int(rng.next() % uint64_t(dims[a]));
            p[a] = (k - (dims[a] - 1) / 2.0) * (spacing[a] == 0.0 ? 1.0 : spacing[a]);
        }
        const int face = int(rng.next() % 4);
        if (face < 3) p[face] = (rng.next() & 1) ? half[face] : -half[face];
        probe(p);
    }
    probe(half);
    probe(-half);
    probe(glm::dvec3(0.0));
    std::printf("  sampling %-28s %5d points, max |vrc - glm trilinear| = %.3g\n", what, total, worst);
    VT_CHECK(bad == 0, "%s: %d of %d samples off by more than 2e-6 (worst %.3g)", what, bad, total, worst);
}

void test_sampling()
{
    vt::Rng rng(42);
    { /* u8 noise, anisotropic, non-cubic */
        const glm::ivec3 dims(7, 5, 4);
        std::vector<uint8_t> v(size_t(dims.x * dims.y * dims.z));
        for (auto &x : v) x = uint8_t(rng.next() & 255);
        check_sampling("u8 7x5x4 spacing (1,1,2)", v, VRC_VOXEL_U8, vrcref::VoxelType::U8, dims,
                       glm::dvec3(1, 1, 2), glm::dvec2(0), glm::dvec2(0, 255), 1);
        check_sampling("u8 window 40..200", v, VRC_VOXEL_U8, vrcref::VoxelType::U8, dims, glm::dvec3(0.5, 2, 1),
                       glm::dvec2(40, 200), glm::dvec2(40, 200), 2);
        check_sampling("u8 inverted window 230..10", v, VRC_VOXEL_U8, vrcref::VoxelType::U8, dims,
                       glm::dvec3(1, 1, 1), glm::dvec2(230, 10), glm::dvec2(230, 10), 3);
    }
    { /* u16 smooth field, minimal 2 voxels on one axis */
        const glm::ivec3 dims(9, 2, 11);
        std::vector<uint16_t> v(size_t(dims.x * dims.y * dims.z));
        size_t i = 0;
        for (int z = 0; z < dims.z; ++z)
            for (int y = 0; y < dims.y; ++y)
                for (int x = 0; x < dims.x; ++x)
                    v[i++] = uint16_t(32767.5 + 32767.0 * std::sin(0.7 * x + 1.3 * y) * std::cos(0.4 * z));
        check_sampling("u16 9x2x11 default window", v, VRC_VOXEL_U16, vrcref::VoxelType::U16, dims,
                       glm::dvec3(1, 3, 0.75), glm::dvec2(0), glm::dvec2(0, 65535), 4);
        check_sampling("u16 window 1000..50000", v, VRC_VOXEL_U16, vrcref::VoxelType::U16, dims,
                       glm::dvec3(1, 1, 1), glm::dvec2(1000, 50000), glm::dvec2(1000, 50000), 5);
    }
    { /* f32: default window is the data's min..max */
        const glm::ivec3 dims(6, 8, 5);
        std::vector<float> v(size_t(dims.x * dims.y * dims.z));
        for (auto &x : v) x = float(rng.uniform(-3.0, 5.0));
        const auto mm = std::minmax_element(v.begin(), v.end());
        check_sampling("f32 6x8x5 min..max window", v, VRC_VOXEL_F32, vrcref::VoxelType::F32, dims,
                       glm::dvec3(0.5, 1.25, 2), glm::dvec2(0), glm::dvec2(*mm.first, *mm.second), 6);
        check_sampling("f32 window -1..1 (clamps)", v, VRC_VOXEL_F32, vrcref::VoxelType::F32, dims,
                       glm::dvec3(1, 1, 1), glm::dvec2(-1, 1), glm::dvec2(-1, 1), 7);
    }
}

} // namespace

int main()
{
    test_look_at();
    test_orbit();
    test_sampling();
    std::printf("worst: view %.3g, projection %.3g, ray origin %.3g (relative), ray direction %.3g\n",
                g_worst_view, g_worst_proj, g_worst_origin, g_worst_dir);
    return vt::finish("test_camera_glm");
}
