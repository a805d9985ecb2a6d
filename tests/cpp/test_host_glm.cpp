/* tests/cpp/test_host_glm.cpp - vrc/vrc.hpp and cameras from matrices
 * against GLM, compiled with -Wall -Wextra -Werror:
 * - a VR-style off-axis frustum (glm::frustum, asymmetric) and glm::lookAt
 *   give rays equal to glm::unProject of the pixel centres, and the cache
 *   built from them samples on those rays (its picks lie on them);
 * - a look-at camera and the same camera given as glm::lookAt and
 *   glm::perspective (or glm::ortho) matrices give identical caches: every
 *   ray's stored samples and the composited image, bit for bit;
 * - the C++ layer: RAII handles, vrc::error with the status, views. */
#include <vrc/vrc.hpp>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

namespace {

int failures = 0, checks = 0;

#define CHECK(cond, ...)                                                        \
    do {                                                                        \
        ++checks;                                                               \
        if (!(cond)) {                                                          \
            ++failures;                                                         \
            std::fprintf(stderr, "FAIL %s:%d: %s: ", __FILE__, __LINE__, #cond); \
            std::fprintf(stderr, __VA_ARGS__);                                  \
            std::fprintf(stderr, "\n");                                         \
        }                                                                       \
    } while (0)

glm::dvec3 v3(const std::array<double, 3> &a) { return glm::dvec3(a[0], a[1], a[2]); }

/* Distance of point p from the line o + t d (d unit). */
double line_distance(const glm::dvec3 &p, const glm::dvec3 &o, const glm::dvec3 &d)
{
    glm::dvec3 q = p - o;
    return glm::length(q - glm::dot(q, d) * d);
}

void test_off_axis()
{
    const int W = 48, H = 40;
    vrc::volume vol = vrc::volume::phantom(VRC_PHANTOM_SHEPP_LOGAN, 48);
    /* a left eye: the frustum shifted toward the nose, as a VR runtime gives it */
    glm::dmat4 view = glm::lookAt(glm::dvec3(-3.2, 20.0, 70.0), glm::dvec3(0.0, 0.0, 0.0), glm::dvec3(0.0, 1.0, 0.0));
    glm::dmat4 proj = glm::frustum(-0.25, 0.35, -0.3, 0.22, 1.0, 300.0);
    vrc::camera cam(view, proj, W, H);
    glm::dvec4 viewport(0.0, 0.0, W, H);
    double worst_dir = 0, worst_origin = 0;
    for (int py = 0; py < H; ++py)
        for (int px = 0; px < W; ++px) {
            /* window y runs up from the bottom row */
            glm::dvec3 win_near(px + 0.5, H - (py + 0.5), 0.0), win_far(px + 0.5, H - (py + 0.5), 1.0);
            glm::dvec3 a = glm::unProject(win_near, view, proj, viewport);
            glm::dvec3 b = glm::unProject(win_far, view, proj, viewport);
            glm::dvec3 want = glm::normalize(b - a);
            auto ray = cam.ray(px + 0.5, py + 0.5);
            worst_dir = std::max(worst_dir, glm::length(v3(ray.second) - want));
            worst_origin = std::max(worst_origin, line_distance(v3(ray.first), a, want));
        }
    std::printf("off-axis frustum: rays vs glm::unProject: direction %.3g, origin off the line %.3g\n", worst_dir,
                worst_origin);
    CHECK(worst_dir < 1e-12, "direction %g", worst_dir);
    CHECK(worst_origin < 1e-9, "origin %g", worst_origin);

    /* the cache samples on those rays: a pick's world point is on the line */
    std::vector<float> opaque(4 * 256, 1.0f);
    for (int i = 0; i < 40; ++i) opaque[static_cast<std::size_t>(4 * i + 3)] = 0.0f;
    vrc::tf tf(vrc::view<const float>(opaque.data(), opaque.size()));
    vrc::cache cache(vol, cam);
    int hits = 0;
    double worst_pick = 0;
    for (int py = 0; py < H; py += 3)
        for (int px = 0; px < W; px += 3) {
            vrc_pick p = cache.pick(tf, px, py);
            if (!p.hit) continue;
            ++hits;
            glm::dvec3 a = glm::unProject(glm::dvec3(px + 0.5, H - (py + 0.5), 0.0), view, proj, viewport);
            glm::dvec3 b = glm::unProject(glm::dvec3(px + 0.5, H - (py + 0.5), 1.0), view, proj, viewport);
            worst_pick = std::max(worst_pick,
                                  line_distance(glm::dvec3(p.world[0], p.world[1], p.world[2]), a, glm::normalize(b - a)));
        }
    CHECK(hits > 10, "%d hits", hits);
    CHECK(worst_pick < 1e-9, "pick %g off the unProject ray", worst_pick);
    /* and the contract holds for a matrix camera */
    vrc::image a(W, H), b(W, H);
    cache.composite(a, tf);
    vrc::render_direct(b, vol, cam, tf);
    CHECK(std::memcmp(a.pixels().data(), b.pixels().data(), a.pixels().size() * sizeof(float)) == 0,
          "composite differs from the direct image");
}

/* A left-handed, [0, 1] depth camera (Direct3D's convention through GLM's
 * LH_ZO functions): rays equal glm::unProjectZO, and the depth out of a hit
 * lies in (0, 1) with the far plane (1) where nothing is hit. */
void test_left_handed_zero_to_one()
{
    const int W = 32, H = 32;
    vrc::volume vol = vrc::volume::phantom(VRC_PHANTOM_SHEPP_LOGAN, 48);
    glm::dmat4 view = glm::lookAtLH(glm::dvec3(10.0, -80.0, 15.0), glm::dvec3(0.0), glm::dvec3(0.0, 0.0, 1.0));
    glm::dmat4 proj = glm::perspectiveLH_ZO(glm::radians(40.0), 1.0, 1.0, 500.0);
    vrc::camera cam(view, proj, W, H, VRC_DEPTH_RANGE_ZERO_TO_ONE);
    glm::dvec4 viewport(0.0, 0.0, W, H);
    double worst = 0;
    for (int py = 0; py < H; ++py)
        for (int px = 0; px < W; ++px) {
            glm::dvec3 a = glm::unProjectZO(glm::dvec3(px + 0.5, H - (py + 0.5), 0.0), view, proj, viewport);
            glm::dvec3 b = glm::unProjectZO(glm::dvec3(px + 0.5, H - (py + 0.5), 1.0), view, proj, viewport);
            auto ray = cam.ray(px + 0.5, py + 0.5);
            worst = std::max(worst, glm::length(v3(ray.second) - glm::normalize(b - a)));
        }
    CHECK(worst < 1e-12, "left-handed rays off by %g", worst);
    std::vector<float> rgba(4 * 256, 1.0f);
    for (int i = 0; i < 60; ++i) rgba[static_cast<std::size_t>(4 * i + 3)] = 0.0f;
    vrc::tf tf(vrc::view<const float>(rgba.data(), rgba.size()));
    vrc::cache cache(vol, cam);
    vrc::image img(W, H);
    std::vector<float> depth(static_cast<std::size_t>(W * H));
    cache.composite(img, tf, vrc::view<float>(depth.data(), depth.size()), VRC_DEPTH_BUFFER);
    float centre = depth[static_cast<std::size_t>((H / 2) * W + W / 2)], corner = depth[0];
    CHECK(centre > 0.0f && centre < 1.0f, "centre depth %g", double(centre));
    CHECK(corner == 1.0f, "corner depth %g (the far plane)", double(corner));
}

bool same_caches(const vrc::cache &x, const vrc::cache &y)
{
    std::vector<uint32_t> ix(1 << 14), iy(1 << 14);
    std::vector<uint16_t> dx(1 << 14), dy(1 << 14);
    std::vector<uint8_t> rx(2 << 14), ry(2 << 14);
    for (int py = 0; py < x.height(); ++py)
        for (int px = 0; px < x.width(); ++px) {
            size_t nx = 0, ny = 0;
            vrc::check(vrc_cache_read_ray16(x.get(), px, py, ix.data(), dx.data(), rx.data(), ix.size(), &nx), "read");
            vrc::check(vrc_cache_read_ray16(y.get(), px, py, iy.data(), dy.data(), ry.data(), iy.size(), &ny), "read");
            if (nx != ny || std::memcmp(ix.data(), iy.data(), nx * 4) || std::memcmp(dx.data(), dy.data(), nx * 2) ||
                std::memcmp(rx.data(), ry.data(), nx * 2))
                return false;
        }
    return true;
}

void test_look_at_equals_glm(bool ortho)
{
    const int W = 40, H = 32;
    vrc::volume vol = vrc::volume::phantom(VRC_PHANTOM_MARSCHNER_LOBB, 40);
    const std::array<double, 3> eye{ 30.0, -55.0, 25.0 }, target{ 0.0, 0.0, 0.0 }, up{ 0.0, 0.0, 1.0 };
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    co.width = W;
    co.height = H;
    co.fovy_degrees = 35.0;
    co.projection = ortho ? VRC_PROJECTION_ORTHOGRAPHIC : VRC_PROJECTION_PERSPECTIVE;
    co.ortho_height = 50.0;
    vrc::camera la = vrc::camera::look_at(eye, target, up, &co);
    glm::dmat4 view = glm::lookAt(v3(eye), v3(target), v3(up));
    double aspect = double(W) / H;
    glm::dmat4 proj = ortho ? glm::ortho(-25.0 * aspect, 25.0 * aspect, -25.0, 25.0, 0.5, 400.0)
                            : glm::perspective(glm::radians(35.0), aspect, 0.5, 400.0);
    vrc::camera mc(view, proj, W, H);
    vrc::cache a(vol, la), b(vol, mc);
    CHECK(same_caches(a, b), "%s: the look-at and glm caches differ", ortho ? "orthographic" : "perspective");
    std::vector<float> rgba(4 * 256);
    for (int i = 0; i < 256; ++i) {
        rgba[static_cast<std::size_t>(4 * i)] = i / 255.0f;
        rgba[static_cast<std::size_t>(4 * i + 1)] = 0.6f;
        rgba[static_cast<std::size_t>(4 * i + 2)] = 0.3f;
        rgba[static_cast<std::size_t>(4 * i + 3)] = i < 30 ? 0.0f : 0.05f;
    }
    vrc::tf tf(vrc::view<const float>(rgba.data(), rgba.size()));
    vrc::image ia(W, H), ib(W, H);
    a.composite(ia, tf);
    b.composite(ib, tf);
    CHECK(std::memcmp(ia.pixels().data(), ib.pixels().data(), ia.pixels().size() * sizeof(float)) == 0,
          "%s: images differ", ortho ? "orthographic" : "perspective");
}

void test_cpp_layer()
{
    /* errors carry the status */
    bool thrown = false;
    try {
        vrc::image bad(0, 0);
    } catch (const vrc::error &e) {
        thrown = e.status() == VRC_EINVAL || e.status() == VRC_ELIMIT;
    }
    CHECK(thrown, "no vrc::error for a 0x0 image");
    thrown = false;
    try {
        glm::dmat4 singular(0.0);
        vrc::camera c(glm::dmat4(1.0), singular, 8, 8);
    } catch (const vrc::error &e) {
        thrown = e.status() == VRC_EINVAL && std::strstr(e.what(), "vrc_camera_from_matrices") != nullptr;
    }
    CHECK(thrown, "no vrc::error for a singular projection");
    /* handles move */
    vrc::volume v = vrc::volume::phantom(VRC_PHANTOM_SHEPP_LOGAN, 16);
    vrc::volume w = std::move(v);
    CHECK(w.get() != nullptr && v.get() == nullptr, "move");
    /* a glm model matrix places the volume */
    w.set_model_matrix(glm::translate(glm::mat4(1.0f), glm::vec3(10.0f, 0.0f, 0.0f)));
    CHECK(std::fabs(w.center()[0] - 10.0) < 1e-9, "centre %g", w.center()[0]);
}

} // namespace

int main()
{
    test_off_axis();
    test_look_at_equals_glm(false);
    test_look_at_equals_glm(true);
    test_left_handed_zero_to_one();
    test_cpp_layer();
    std::printf("test_host_glm: %d checks, %d failed\n", checks, failures);
    return failures ? 1 : 0;
}
