/* tests/cpp/reference_raycaster.cpp - the independent GLM reference raycaster.
 * See reference_raycaster.hpp; nothing here calls into vrc. */
#include "reference_raycaster.hpp"

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/constants.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace vrcref {

/* ---- volume --------------------------------------------------------------- */

Volume::Volume(const void *voxels, VoxelType type, glm::ivec3 dims, glm::dvec3 spacing,
               glm::dvec2 window)
    : dims_(dims), spacing_(spacing), window_(window)
{
    for (int a = 0; a < 3; ++a)
        if (spacing_[a] == 0.0) spacing_[a] = 1.0;
    const size_t n = size_t(dims.x) * size_t(dims.y) * size_t(dims.z);
    std::vector<double> values(n);
    for (size_t i = 0; i < n; ++i) {
        switch (type) {
        case VoxelType::U8: values[i] = static_cast<const uint8_t *>(voxels)[i]; break;
        case VoxelType::U16: values[i] = static_cast<const uint16_t *>(voxels)[i]; break;
        case VoxelType::F32: values[i] = static_cast<const float *>(voxels)[i]; break;
        }
    }
    if (window_.x == 0.0 && window_.y == 0.0) {
        if (type == VoxelType::U8) window_ = glm::dvec2(0.0, 255.0);
        else if (type == VoxelType::U16) window_ = glm::dvec2(0.0, 65535.0);
        else {
            const auto mm = std::minmax_element(values.begin(), values.end());
            window_ = glm::dvec2(*mm.first, *mm.second);
        }
    }
    density_.resize(n);
    for (size_t i = 0; i < n; ++i)
        density_[i] = glm::clamp((values[i] - window_.x) / (window_.y - window_.x), 0.0, 1.0);
    gradient_.resize(n);
    for (int z = 0; z < dims.z; ++z)
        for (int y = 0; y < dims.y; ++y)
            for (int x = 0; x < dims.x; ++x) {
                glm::dvec3 g((voxel(x + 1, y, z) - voxel(x - 1, y, z)) / (2.0 * spacing_.x),
                             (voxel(x, y + 1, z) - voxel(x, y - 1, z)) / (2.0 * spacing_.y),
                             (voxel(x, y, z + 1) - voxel(x, y, z - 1)) / (2.0 * spacing_.z));
                gradient_[index(x, y, z)] = g;
            }
}

size_t Volume::index(int x, int y, int z) const
{
    x = glm::clamp(x, 0, dims_.x - 1);
    y = glm::clamp(y, 0, dims_.y - 1);
    z = glm::clamp(z, 0, dims_.z - 1);
    return size_t(x) + size_t(dims_.x) * (size_t(y) + size_t(dims_.y) * size_t(z));
}

double Volume::min_spacing() const
{
    return std::min(spacing_.x, std::min(spacing_.y, spacing_.z));
}

glm::dvec3 Volume::half_extent() const
{
    return 0.5 * glm::dvec3(dims_ - glm::ivec3(1)) * spacing_;
}

double Volume::voxel(int x, int y, int z) const { return density_[index(x, y, z)]; }

glm::dvec3 Volume::voxel_gradient(int x, int y, int z) const { return gradient_[index(x, y, z)]; }

double Volume::sample(const glm::dvec3 &world, glm::dvec3 *grad) const
{
    const glm::dvec3 hi = glm::dvec3(dims_ - glm::ivec3(1));
    /* world -> voxel-index coordinates, clamped to the box */
    const glm::dvec3 c = glm::clamp(world / spacing_ + 0.5 * hi, glm::dvec3(0.0), hi);
    glm::ivec3 i;
    glm::dvec3 f;
    for (int a = 0; a < 3; ++a) {
        i[a] = glm::clamp(int(std::floor(c[a])), 0, dims_[a] - 2);
        f[a] = c[a] - double(i[a]);
    }
    const auto tri = [&](auto get) {
        const auto x00 = glm::mix(get(i.x, i.y, i.z), get(i.x + 1, i.y, i.z), f.x);
        const auto x10 = glm::mix(get(i.x, i.y + 1, i.z), get(i.x + 1, i.y + 1, i.z), f.x);
        const auto x01 = glm::mix(get(i.x, i.y, i.z + 1), get(i.x + 1, i.y, i.z + 1), f.x);
        const auto x11 = glm::mix(get(i.x, i.y + 1, i.z + 1), get(i.x + 1, i.y + 1, i.z + 1), f.x);
        return glm::mix(glm::mix(x00, x10, f.y), glm::mix(x01, x11, f.y), f.z);
    };
    if (grad)
        *grad = tri([&](int x, int y, int z) { return gradient_[index(x, y, z)]; });
    return tri([&](int x, int y, int z) { return density_[index(x, y, z)]; });
}

/* ---- camera --------------------------------------------------------------- */

void Camera::ray(double x, double y, glm::dvec3 &origin, glm::dvec3 &direction) const
{
    const glm::dvec4 viewport(0.0, 0.0, double(width), double(height));
    /* GL window coordinates count rows from the bottom. */
    const double wy = double(height) - y;
    const glm::dvec3 p0 = glm::unProject(glm::dvec3(x, wy, 0.0), view, projection, viewport);
    const glm::dvec3 p1 = glm::unProject(glm::dvec3(x, wy, 1.0), view, projection, viewport);
    direction = glm::normalize(p1 - p0);
    if (orthographic) {
        origin = p0; /* near = 0: the plane through the eye */
    } else {
        origin = glm::dvec3(glm::inverse(view)[3]);
    }
}

static Camera make_camera(glm::dvec3 eye, glm::dvec3 target, glm::dvec3 up, int width,
                          int height, bool ortho, double fovy, double ortho_height)
{
    Camera c;
    c.width = width;
    c.height = height;
    c.orthographic = ortho;
    c.eye = eye;
    c.target = target;
    c.up = up;
    c.fovy_degrees = fovy > 0.0 ? fovy : 30.0;
    const double dist = glm::length(target - eye);
    c.ortho_height = ortho_height > 0.0 ? ortho_height
                                         : dist * 2.0 * std::tan(glm::radians(15.0));
    const double aspect = double(width) / double(height);
    c.view = glm::lookAt(eye, target, up);
    if (ortho) {
        const double h = c.ortho_height, w = h * aspect;
        c.projection = glm::ortho(-w / 2, w / 2, -h / 2, h / 2, 0.0, 10.0 * dist + 10.0);
    } else {
        c.projection = glm::perspective(glm::radians(c.fovy_degrees), aspect, 0.1 * dist,
                                        10.0 * dist);
    }
    return c;
}

Camera look_at(glm::dvec3 eye, glm::dvec3 target, glm::dvec3 up, int width, int height,
               bool orthographic, double fovy_degrees, double ortho_height)
{
    return make_camera(eye, target, up, width, height, orthographic, fovy_degrees,
                       ortho_height);
}

static double bounding_radius(const Volume &v)
{
    return 0.5 * glm::length(glm::dvec3(v.dims() - glm::ivec3(1)) * v.spacing());
}

glm::dvec3 orbit_eye(const Volume &volume, double az, double el, double zoom, bool ortho,
                     double fovy)
{
    if (fovy <= 0.0) fovy = 30.0;
    el = glm::clamp(el, -89.9, 89.9);
    const double a = glm::radians(az), e = glm::radians(el);
    const glm::dvec3 dir(std::sin(a) * std::cos(e), -std::cos(a) * std::cos(e), std::sin(e));
    const double R = bounding_radius(volume);
    if (ortho) return dir * (2.0 * R);
    return dir * (R / std::sin(glm::radians(fovy) / 2.0) / zoom);
}

Camera orbit(const Volume &volume, double az, double el, double zoom, int width, int height,
             bool ortho, double fovy, double ortho_height)
{
    const glm::dvec3 eye = orbit_eye(volume, az, el, zoom, ortho, fovy);
    const double h = ortho_height > 0.0 ? ortho_height : 2.0 * bounding_radius(volume) / zoom;
    return make_camera(eye, glm::dvec3(0.0), glm::dvec3(0.0, 0.0, 1.0), width, height, ortho,
                       fovy, h);
}

/* ---- rays ------------------------------------------------------------------ */

bool clip_ray(const glm::dvec3 &o, const glm::dvec3 &d, const glm::dvec3 &half, double &tmin,
              double &tmax, bool *near_edge)
{
    tmin = -std::numeric_limits<double>::infinity();
    tmax = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
        if (d[a] == 0.0) {
            if (o[a] < -half[a] || o[a] > half[a]) {
                if (near_edge) *near_edge = std::fabs(std::fabs(o[a]) - half[a]) < 1e-9;
                return false;
            }
            continue;
        }
        double t1 = (-half[a] - o[a]) / d[a], t2 = (half[a] - o[a]) / d[a];
        if (t1 > t2) std::swap(t1, t2);
        tmin = std::max(tmin, t1);
        tmax = std::min(tmax, t2);
    }
    tmin = std::max(tmin, 0.0);
    const double scale = 1.0 + std::fabs(tmin) + std::fabs(tmax);
    if (near_edge) *near_edge = std::fabs(tmax - tmin) < 1e-9 * scale;
    return tmax >= tmin;
}

/* ---- render ---------------------------------------------------------------- */

namespace {

/* Bytes as the conventions quantize a value in [0, 1] (densities: to
 * levels 0..max_q, max_q = 2^density_bits - 1, half up likewise). */
int quantize(double x, int max_q = 255) { return int(std::floor(x * double(max_q) + 0.5)); }

/* How many bytes the quantized x may be off when x*255 carries an error of
 * up to eps: the largest |floor(y) - floor(x*255+0.5)| for y within eps of
 * x*255+0.5. */
int byte_deviation(double x, double eps)
{
    const double y = x * 255.0 + 0.5;
    const double b = std::floor(y);
    const double lo = std::floor(std::max(0.5, y - eps)), hi = std::floor(std::min(255.5, y + eps));
    return int(std::max(b - lo, hi - b));
}

struct Classifier {
    std::vector<glm::dvec4> lut; /* max_q + 1 premultiplied, corrected entries */
    int air_q = 0, max_q = 255;

    Classifier(const Table &tf, double step, double air_threshold, int density_bits)
    {
        max_q = (1 << density_bits) - 1;
        air_q = quantize(air_threshold, max_q);
        const size_t E = tf.size(), M = size_t(max_q);
        lut.resize(M + 1);
        for (int q = 0; q <= max_q; ++q) {
            const size_t idx = (size_t(q) * (E - 1) * 2 + M) / (2 * M); /* floor(q(E-1)/max_q + 1/2) */
            const glm::dvec4 &c = tf[idx];
            const double a = 1.0 - std::pow(1.0 - c.a, step);
            lut[size_t(q)] = (q <= air_q) ? glm::dvec4(0.0) : glm::dvec4(glm::dvec3(c) * a, a);
        }
    }
    bool is_air(int q) const { return q <= air_q; }
    /* Same contribution (air status and classification) for two densities. */
    bool same(int q1, int q2) const
    {
        return is_air(q1) == is_air(q2) && lut[size_t(q1)] == lut[size_t(q2)];
    }
    bool contributes(int q) const { return !is_air(q) && lut[size_t(q)].a > 0.0; }
};

/* Margin, in units of d * 255, within which single-precision density
 * interpolation may round to the other byte (its error is a few 1e-7);
 * it scales with the levels (d * max_q). */
constexpr double kQuantEps = 2.5e-4;
/* Opacity accumulated in single precision may sit this far from ours. */
constexpr double kTermEps = 2e-5;
/* Relative margin on the sample count (tmax - tmin) / dt. */
constexpr double kCountEps = 1e-6;
/* The zero-gradient cut-off of the conventions. */
constexpr double kGradMin = 1e-6;

/* ---- the reflection cube, modelled from its definition (see Shading) ---- */

struct Texel {
    int axis, u, v;
};

/* Blinn-Phong terms of direction n (any length > 0), two-sided, clamped. */
void light_terms(const Shading &sh, const glm::dvec3 &L, const glm::dvec3 &H, const glm::dvec3 &n, double &D,
                 double &S)
{
    const glm::dvec3 N = glm::normalize(n);
    D = std::min(1.0, sh.ambient + sh.diffuse * std::fabs(glm::dot(N, L)));
    S = std::min(1.0, sh.specular * std::pow(std::min(1.0, std::fabs(glm::dot(N, H))), sh.shininess));
}

/* The texel's centre direction on its face. */
glm::dvec3 texel_direction(const Texel &t, int res)
{
    glm::dvec3 d;
    d[t.axis] = 1.0;
    d[(t.axis + 1) % 3] = (t.u + 0.5) / res * 2.0 - 1.0;
    d[(t.axis + 2) % 3] = (t.v + 0.5) / res * 2.0 - 1.0;
    return d;
}

/* The in-face texel coordinate (fractional, before flooring) of slope s. */
double texel_coord(double s, int res) { return (s + 1.0) * 0.5 * res; }
int texel_clamp(double c, int res) { return glm::clamp(int(std::floor(c)), 0, res - 1); }

/* The texel of gradient g on face `axis`; the candidates a float
 * implementation may take instead are appended to `alt` when the gradient's
 * error `gerr` (absolute, per component) can move a coordinate across a
 * texel edge. */
Texel texel_on_face(const glm::dvec3 &g, int axis, int res, double gerr, std::vector<Texel> *alt)
{
    const int b = (axis + 1) % 3, c = (axis + 2) % 3;
    const double m = g[axis];
    const double sb = g[b] / m, sc = g[c] / m;
    const double cb = texel_coord(sb, res), cc = texel_coord(sc, res);
    const Texel t{axis, texel_clamp(cb, res), texel_clamp(cc, res)};
    if (alt) {
        /* error of a slope g_b / g_a and of its float evaluation, in texels */
        auto margin = [&](double s) {
            /* a component exactly 0 comes from exactly equal voxels (a
             * symmetric volume), which single precision gives exactly too:
             * its coordinate, res/2, is no texel edge in doubt */
            if (s == 0.0) return 0.0;
            return 0.5 * res * (2.0 * gerr * (1.0 + std::fabs(s)) / std::fabs(m) + 4e-7 * (1.0 + std::fabs(s))) + 1e-6;
        };
        const double eb = margin(sb), ec = margin(sc);
        const int ub[2] = {texel_clamp(cb - eb, res), texel_clamp(cb + eb, res)};
        const int vc[2] = {texel_clamp(cc - ec, res), texel_clamp(cc + ec, res)};
        for (int i = 0; i < 2; ++i)
            for (int j = 0; j < 2; ++j)
                if (ub[i] != t.u || vc[j] != t.v) alt->push_back(Texel{axis, ub[i], vc[j]});
    }
    return t;
}

int major_axis(const glm::dvec3 &a)
{
    return a.x >= a.y ? (a.x >= a.z ? 0 : 2) : (a.y >= a.z ? 1 : 2);
}

/* One ray's compositing, with the bookkeeping of what may round the other
 * way in single precision. */
struct Tracer {
    const Volume &vol;
    const Classifier &cls;
    const Params &p;
    glm::dvec3 L, H;
    double dt;
    double grad_abs_err; /* error of a float central difference */

    Tracer(const Volume &v, const Classifier &c, const Params &params, const glm::dvec3 &forward)
        : vol(v), cls(c), p(params), dt(params.step * v.min_spacing()),
          grad_abs_err(1.5e-7 / v.min_spacing())
    {
        const glm::dvec3 V = -forward;
        const Shading &sh = p.shading;
        L = glm::length(sh.light_direction) > 0.0 ? glm::normalize(sh.light_direction) : V;
        H = glm::normalize(L + V);
    }

    int q_at(const glm::dvec3 &o, const glm::dvec3 &d, double t) const
    {
        return quantize(vol.sample(o + t * d), cls.max_q);
    }

    /* Largest gradient magnitude at the corners of the cell holding `pos`. */
    double cell_gradient_max(const glm::dvec3 &pos) const
    {
        const glm::dvec3 hi = glm::dvec3(vol.dims() - 1);
        const glm::dvec3 c = glm::clamp(pos / vol.spacing() + 0.5 * hi, glm::dvec3(0.0), hi);
        const glm::ivec3 i = glm::clamp(glm::ivec3(glm::floor(c)), glm::ivec3(0), vol.dims() - 2);
        double gmax = 0.0;
        for (int corner = 0; corner < 8; ++corner)
            gmax = std::max(gmax, glm::length(vol.voxel_gradient(i.x + (corner & 1), i.y + ((corner >> 1) & 1),
                                                                 i.z + ((corner >> 2) & 1))));
        return gmax;
    }

    /* Composite samples 0..n-1 from tmin into `out` (rgba, slack, why,
     * samples); returns whether the ray terminated. */
    bool trace(const glm::dvec3 &o, const glm::dvec3 &d, double tmin, long n, Pixel &out) const
    {
        const Shading &sh = p.shading;
        glm::dvec3 C(0.0);
        double A = 0.0;
        bool terminated = false;
        for (long k = 0; k < n && !terminated; ++k) {
            const double t = tmin + double(k) * dt;
            const glm::dvec3 pos = o + t * d;
            glm::dvec3 g;
            const double dens = vol.sample(pos, &g);
            const double y = dens * double(cls.max_q) + 0.5, qeps = kQuantEps * double(cls.max_q) / 255.0;
            const int q = int(std::floor(y));
            const double yfr = y - std::floor(y);
            if ((yfr < qeps && q > 0 && !cls.same(q, q - 1)) ||
                (yfr > 1.0 - qeps && q < cls.max_q && !cls.same(q, q + 1)))
                out.why |= kWhyDensity;
            if (cls.is_air(q)) continue;
            const glm::dvec4 &e = cls.lut[size_t(q)];
            double D = 1.0, S = 0.0;
            int devD = 0, devS = 0;
            if (sh.shaded) {
                const double gl = glm::length(g);
                /* bound of the float gradient's error at this point */
                const double gerr = 2.0 * (grad_abs_err + 5e-7 * cell_gradient_max(pos));
                if (std::fabs(gl - kGradMin) < 2.0 * gerr + 1e-7 * kGradMin) out.why |= kWhyGradient;
                double Dr = 0.0, Sr = 0.0;
                if (sh.cube_resolution > 0) {
                    /* unquantized terms of the texel (or of "no normal") */
                    const int res = sh.cube_resolution;
                    if (gl < kGradMin) {
                        D = std::min(1.0, sh.ambient + sh.diffuse);
                        S = 0.0;
                    } else {
                        const glm::dvec3 ag = glm::abs(g);
                        const int a = major_axis(ag);
                        std::vector<Texel> alt;
                        const Texel t = texel_on_face(g, a, res, gerr, &alt);
                        /* a near tie of the largest components: the other face too */
                        for (int o = 0; o < 3; ++o)
                            if (o != a && ag[o] >= ag[a] - 2.0 * gerr - 1e-6 * ag[a]) {
                                alt.push_back(texel_on_face(g, o, res, gerr, nullptr));
                                texel_on_face(g, o, res, gerr, &alt);
                            }
                        light_terms(sh, L, H, texel_direction(t, res), D, S);
                        double dD = 0.0, dS = 0.0;
                        for (const Texel &x : alt) {
                            double Dx, Sx;
                            light_terms(sh, L, H, texel_direction(x, res), Dx, Sx);
                            dD = std::max(dD, std::fabs(Dx - D));
                            dS = std::max(dS, std::fabs(Sx - S));
                        }
                        if (!alt.empty()) ++out.cube_near_texel_edge;
                        const double w = 1.0 - A;
                        out.shade_slack += w * (std::max(e.r, std::max(e.g, e.b)) * dD + e.a * dS);
                    }
                } else if (gl < kGradMin) {
                    Dr = sh.ambient + sh.diffuse;
                    Sr = 0.0;
                    devD = byte_deviation(glm::clamp(Dr, 0.0, 1.0), 1e-3);
                } else {
                    const glm::dvec3 N = g / gl;
                    const double nl = std::fabs(glm::dot(N, L)), nh = std::fabs(glm::dot(N, H));
                    Dr = sh.ambient + sh.diffuse * nl;
                    Sr = sh.specular * std::pow(nh, sh.shininess);
                    const double dN = 2.0 * gerr / gl + 1e-6; /* error of N */
                    const double epsD = 255.0 * sh.diffuse * dN + 1e-3;
                    const double epsS =
                        255.0 * sh.specular * sh.shininess * std::pow(std::min(1.0, nh + dN), sh.shininess - 1.0) * dN +
                        1e-3;
                    devD = byte_deviation(glm::clamp(Dr, 0.0, 1.0), epsD);
                    devS = byte_deviation(glm::clamp(Sr, 0.0, 1.0), epsS);
                }
                if (sh.cube_resolution <= 0) {
                    D = quantize(glm::clamp(Dr, 0.0, 1.0)) / 255.0;
                    S = quantize(glm::clamp(Sr, 0.0, 1.0)) / 255.0;
                }
            }
            const double w = 1.0 - A;
            C += w * (glm::dvec3(e) * D + S * e.a);
            out.shade_slack += w * (std::max(e.r, std::max(e.g, e.b)) * devD + e.a * devS) / 255.0;
            A += w * e.a;
            ++out.samples;
            if (std::fabs(A - p.termination) < kTermEps) out.why |= kWhyTermination;
            terminated = A >= p.termination;
        }
        const double w = 1.0 - A;
        out.rgba = glm::dvec4(C + w * glm::dvec3(p.background), A + w * p.background.a);
        return terminated;
    }
};

} // namespace

Image render(const Volume &vol, const Camera &cam, const Table &tf, const Params &p)
{
    Image img;
    img.width = cam.width;
    img.height = cam.height;
    img.pixels.resize(size_t(cam.width) * size_t(cam.height));

    const Classifier cls(tf, p.step, p.air_threshold, p.density_bits);
    const glm::dvec3 half = vol.half_extent();
    /* View direction from the GLM view matrix: its third row is -forward. */
    const glm::dvec3 forward = -glm::dvec3(cam.view[0][2], cam.view[1][2], cam.view[2][2]);
    const Tracer tracer(vol, cls, p, forward);
    const double dt = tracer.dt;

    for (int py = 0; py < cam.height; ++py) {
        for (int px = 0; px < cam.width; ++px) {
            Pixel &out = img.pixels[size_t(py) * size_t(cam.width) + size_t(px)];
            glm::dvec3 o, d;
            cam.ray(px + 0.5, py + 0.5, o, d);
            double tmin, tmax;
            bool grazing = false;
            const bool hit = clip_ray(o, d, half, tmin, tmax, &grazing);
            long n = 0, n_alt = -1;
            if (hit) {
                const double m = (tmax - tmin) / dt;
                n = long(std::floor(m)) + 1;
                /* The last sample sits on the exit face: a float count may
                 * have one more (after the last) or one fewer (the last,
                 * which for a grazing ray is the only one). */
                const double fr = m - std::floor(m), ceps = kCountEps * std::max(1.0, m);
                if (fr > 1.0 - ceps && cls.contributes(tracer.q_at(o, d, tmin + double(n) * dt)))
                    n_alt = n + 1;
                else if ((fr < ceps || grazing) && cls.contributes(tracer.q_at(o, d, tmin + double(n - 1) * dt)))
                    n_alt = n - 1;
            } else if (grazing && cls.contributes(tracer.q_at(o, d, tmin))) {
                n_alt = 1; /* a float implementation might just catch the box */
            }
            tracer.trace(o, d, tmin, n, out);
            if (n_alt >= 0) {
                Pixel alt;
                tracer.trace(o, d, tmin, n_alt, alt);
                if (alt.rgba != out.rgba) {
                    out.has_alt = true;
                    out.alt_rgba = alt.rgba;
                    out.alt_slack = alt.shade_slack;
                    out.why |= alt.why | kWhyCount;
                }
            }
            out.structural = (out.why & kWhyStructural) != 0;
        }
    }
    return img;
}

} // namespace vrcref
