/* examples/host/host_example.cpp - vrc embedded in a (tiny) host renderer.
 *
 * The host draws an opaque box inside the CT head with its own software
 * rasterizer into a colour and an OpenGL-style depth buffer, builds a vrc
 * cache with that depth (rays stop at the box), composites two transfer
 * functions straight into the two halves of its own framebuffer (a host
 * buffer with a row stride) and blends them over its geometry.
 *
 *   host_example OUT.png [DATA_DIR]
 *
 * DATA_DIR (default $VRC_DATA_DIR, then ../shared/data) holds
 * cthead_256x256x99_uint8.raw; without it a Shepp-Logan phantom stands in. */
#include <vrc/vrc.hpp>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace {

const int W = 320, H = 320;

vrc::volume load_head(const char *dir)
{
    std::string path = std::string(dir) + "/cthead_256x256x99_uint8.raw";
    std::FILE *f = std::fopen(path.c_str(), "rb");
    if (f) {
        std::vector<unsigned char> voxels(256u * 256u * 99u);
        size_t got = std::fread(voxels.data(), 1, voxels.size(), f);
        std::fclose(f);
        if (got == voxels.size()) {
            vrc_volume_desc d = VRC_VOLUME_DESC_INIT;
            d.voxel_type = VRC_VOXEL_U8;
            d.dims[0] = 256;
            d.dims[1] = 256;
            d.dims[2] = 99;
            d.spacing[0] = d.spacing[1] = 1.0;
            d.spacing[2] = 2.0;
            std::printf("CT head from %s\n", path.c_str());
            return vrc::volume(voxels.data(), voxels.size(), d);
        }
    }
    std::printf("no %s: a Shepp-Logan phantom instead\n", path.c_str());
    vrc::volume v = vrc::volume::phantom(VRC_PHANTOM_SHEPP_LOGAN, 128);
    v.set_model_matrix(glm::scale(glm::dmat4(1.0), glm::dvec3(1.8)));
    return v;
}

/* The host's rasterizer: filled triangles, depth-tested, flat colours. */
struct framebuffer {
    std::vector<glm::vec4> colour = std::vector<glm::vec4>(size_t(W) * H, glm::vec4(0.05f, 0.05f, 0.08f, 1.0f));
    std::vector<float> depth = std::vector<float>(size_t(W) * H, 1.0f); /* glClearDepth(1) */
};

void draw_triangle(framebuffer &fb, const glm::dmat4 &mvp, const glm::dvec3 v[3], const glm::vec4 &col)
{
    glm::dvec3 s[3];
    for (int i = 0; i < 3; ++i) {
        glm::dvec4 c = mvp * glm::dvec4(v[i], 1.0);
        glm::dvec3 ndc = glm::dvec3(c) / c.w;
        /* pixel centres at + 0.5, row 0 at the top; z as the depth buffer holds it */
        s[i] = glm::dvec3((ndc.x + 1.0) * 0.5 * W, (1.0 - ndc.y) * 0.5 * H, 0.5 * ndc.z + 0.5);
    }
    double area = (s[1].x - s[0].x) * (s[2].y - s[0].y) - (s[2].x - s[0].x) * (s[1].y - s[0].y);
    if (area == 0.0) return;
    int x0 = std::max(0, int(std::min({ s[0].x, s[1].x, s[2].x }))), x1 = std::min(W - 1, int(std::max({ s[0].x, s[1].x, s[2].x })));
    int y0 = std::max(0, int(std::min({ s[0].y, s[1].y, s[2].y }))), y1 = std::min(H - 1, int(std::max({ s[0].y, s[1].y, s[2].y })));
    for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) {
            double px = x + 0.5, py = y + 0.5, b[3];
            for (int i = 0; i < 3; ++i) {
                const glm::dvec3 &p = s[(i + 1) % 3], &q = s[(i + 2) % 3];
                b[i] = ((q.x - p.x) * (py - p.y) - (px - p.x) * (q.y - p.y)) / area;
            }
            if (b[0] < 0 || b[1] < 0 || b[2] < 0) continue;
            /* screen-space depth is affine in NDC z: interpolate it directly */
            float z = float(b[0] * s[0].z + b[1] * s[1].z + b[2] * s[2].z);
            size_t i = size_t(y) * W + size_t(x);
            if (z < fb.depth[i]) {
                fb.depth[i] = z;
                fb.colour[i] = col;
            }
        }
}

void draw_box(framebuffer &fb, const glm::dmat4 &vp, const glm::dmat4 &model)
{
    static const int faces[6][4] = { { 0, 1, 3, 2 }, { 4, 6, 7, 5 }, { 0, 4, 5, 1 }, { 2, 3, 7, 6 }, { 0, 2, 6, 4 }, { 1, 5, 7, 3 } };
    static const glm::vec4 colours[6] = { { 0.9f, 0.75f, 0.2f, 1 }, { 0.8f, 0.65f, 0.15f, 1 }, { 0.95f, 0.8f, 0.3f, 1 },
                                          { 0.7f, 0.55f, 0.1f, 1 }, { 0.85f, 0.7f, 0.25f, 1 }, { 0.75f, 0.6f, 0.2f, 1 } };
    glm::dvec3 corner[8];
    for (int i = 0; i < 8; ++i) corner[i] = glm::dvec3(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1);
    glm::dmat4 mvp = vp * model;
    for (int f = 0; f < 6; ++f) {
        glm::dvec3 t0[3] = { corner[faces[f][0]], corner[faces[f][1]], corner[faces[f][2]] };
        glm::dvec3 t1[3] = { corner[faces[f][0]], corner[faces[f][2]], corner[faces[f][3]] };
        draw_triangle(fb, mvp, t0, colours[f]);
        draw_triangle(fb, mvp, t1, colours[f]);
    }
}

vrc::tf make_tf(bool bone)
{
    std::vector<float> rgba(4 * 256);
    for (int i = 0; i < 256; ++i) {
        float x = i / 255.0f;
        float *e = &rgba[size_t(4 * i)];
        if (bone) {
            e[0] = 0.95f, e[1] = 0.92f, e[2] = 0.85f;
            e[3] = x < 0.35f ? 0.0f : std::min(1.0f, (x - 0.35f) * 3.0f);
        } else {
            e[0] = 0.9f, e[1] = 0.55f, e[2] = 0.45f;
            e[3] = x < 0.12f ? 0.0f : x < 0.3f ? 0.04f : std::min(1.0f, (x - 0.3f) * 2.0f);
        }
    }
    return vrc::tf(vrc::view<const float>(rgba.data(), rgba.size()));
}

} // namespace

int main(int argc, char **argv)
{
    if (argc < 2) {
        std::fprintf(stderr, "usage: host_example OUT.png [DATA_DIR]\n");
        return 2;
    }
    const char *dir = argc > 2 ? argv[2] : std::getenv("VRC_DATA_DIR") ? std::getenv("VRC_DATA_DIR") : "../shared/data";
    try {
        vrc::volume head = load_head(dir);
        auto c = head.center();
        glm::dvec3 centre(c[0], c[1], c[2]);
        /* the host's camera: in front of the face (-y); the slices run from the top down */
        glm::dmat4 view = glm::lookAt(centre + glm::dvec3(180.0, -420.0, -120.0), centre, glm::dvec3(0, 0, -1));
        glm::dmat4 proj = glm::perspective(glm::radians(30.0), double(W) / H, 50.0, 2000.0);
        framebuffer fb;
        glm::dmat4 box = glm::translate(glm::dmat4(1.0), centre + glm::dvec3(0.0, -10.0, 10.0)) *
                         glm::rotate(glm::dmat4(1.0), glm::radians(35.0), glm::dvec3(0.3, 0.2, 1.0)) *
                         glm::scale(glm::dmat4(1.0), glm::dvec3(70.0, 18.0, 18.0));
        draw_box(fb, proj * view, box);

        vrc::camera cam(view, proj, W, H); /* OpenGL's [-1, 1] depth range */
        vrc::depth_in depth;
        depth.values = vrc::view<const float>(fb.depth.data(), fb.depth.size());
        vrc::cache cache(head, cam, depth);

        /* both TFs composited straight into the halves of one framebuffer */
        std::vector<glm::vec4> out(size_t(2 * W) * H);
        const size_t stride = sizeof(glm::vec4) * 2 * W;
        for (int half = 0; half < 2; ++half) {
            vrc::tf tf = make_tf(half == 1);
            cache.composite(vrc::host_buffer(&out[size_t(half * W)], W, H, VRC_BUFFER_RGBA32F, 0, stride), tf);
        }
        /* premultiplied volume over the host's opaque geometry */
        vrc::image png(2 * W, H);
        float *px = png.pixels().data();
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < 2 * W; ++x) {
                const glm::vec4 &v = out[size_t(y) * 2 * W + size_t(x)], &g = fb.colour[size_t(y) * W + size_t(x % W)];
                glm::vec4 o = v + (1.0f - v.a) * g;
                std::copy(&o[0], &o[0] + 4, px + 4 * (size_t(y) * 2 * W + size_t(x)));
            }
        png.write_png(argv[1]);
        vrc_pick p = cache.pick(make_tf(true), W / 2, H / 2);
        std::printf("wrote %s (%dx%d); centre pixel: %s at (%.1f, %.1f, %.1f)\n", argv[1], 2 * W, H,
                    p.hit ? "bone" : "no bone", p.world[0], p.world[1], p.world[2]);
    } catch (const vrc::error &e) {
        std::fprintf(stderr, "host_example: %s\n", e.what());
        return 1;
    }
    return 0;
}
