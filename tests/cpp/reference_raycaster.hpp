/* tests/cpp/reference_raycaster.hpp - an independent reference raycaster.
 *
 * Written from vrc's documented rendering conventions with GLM, in double
 * precision, sharing no code with lib/: its own camera (rays from
 * glm::lookAt / glm::perspective / glm::ortho through glm::unProject),
 * ray-box clipping, trilinear sampling (glm::mix), central-difference
 * gradients, Blinn-Phong shading, TF classification with opacity correction
 * and front-to-back compositing with early termination.
 *
 * Beside the colour, every pixel reports how far it can be trusted to match
 * a float implementation of the same conventions:
 *  - `structural`: some decision on the ray lay so close to its threshold
 *    that single-precision rounding may take the other branch (a density
 *    rounding to the neighbouring byte with a different classification,
 *    early termination, the zero-gradient cut-off). Such a pixel may
 *    differ by a lot; it is only judged in aggregate.
 *  - where only the sample count is in doubt (the last sample lies on the
 *    exit face, as along axis-aligned orthographic rays, or the ray grazes
 *    the box), the pixel is not structural but carries both outcomes
 *    (has_alt, alt_rgba).
 *  - `shade_slack`: the most the pixel's colour can move when the shading
 *    terms of samples near a byte boundary round the other way (each such
 *    flip moves D or S by 1/255, and contributes at most w * a' / 255).
 * Pixels that are not structural must match within shade_slack plus the
 * float accumulation error. */
#ifndef VRC_TESTS_REFERENCE_RAYCASTER_HPP
#define VRC_TESTS_REFERENCE_RAYCASTER_HPP

#include <glm/glm.hpp>

#include <cstdint>
#include <vector>

namespace vrcref {

/* Voxel types, numbered as vrc_voxel_type. */
enum class VoxelType : uint32_t { U8 = 1, U16 = 2, F32 = 3 };

/* A volume as densities per voxel (double), with per-voxel central
 * differences precomputed. */
class Volume {
public:
    /* `voxels` in x-fastest order; window both 0 = the type's default
     * (0..255, 0..65535, data min..max for f32). */
    Volume(const void *voxels, VoxelType type, glm::ivec3 dims, glm::dvec3 spacing,
           glm::dvec2 window = glm::dvec2(0.0));

    glm::ivec3 dims() const { return dims_; }
    glm::dvec3 spacing() const { return spacing_; }
    glm::dvec2 window() const { return window_; }
    double min_spacing() const;
    /* Half extents of the box spanning the voxel centres. */
    glm::dvec3 half_extent() const;

    /* Density of voxel (x, y, z), indices clamped to the volume. */
    double voxel(int x, int y, int z) const;
    /* Central-difference gradient at voxel (x, y, z), world units. */
    glm::dvec3 voxel_gradient(int x, int y, int z) const;

    /* Trilinear density at a world-space point (clamped to the box), with
     * the trilinear gradient if `grad` is not NULL. */
    double sample(const glm::dvec3 &world, glm::dvec3 *grad = nullptr) const;

private:
    size_t index(int x, int y, int z) const;
    glm::ivec3 dims_;
    glm::dvec3 spacing_;
    glm::dvec2 window_;
    std::vector<double> density_;
    std::vector<glm::dvec3> gradient_;
};

/* A camera: look-at view and a projection, as GL matrices. */
struct Camera {
    int width = 0, height = 0;
    bool orthographic = false;
    glm::dvec3 eye{0.0}, target{0.0}, up{0.0, 0.0, 1.0};
    double fovy_degrees = 30.0;
    double ortho_height = 0.0; /* resolved (never 0) */
    glm::dmat4 view{1.0};
    glm::dmat4 projection{1.0}; /* near 0 for ortho, so its near plane holds the eye */

    /* Ray through image point (x, y), pixels, y down from the top. The
     * direction has unit length. */
    void ray(double x, double y, glm::dvec3 &origin, glm::dvec3 &direction) const;
};

/* ortho_height 0: eye-target distance * 2 * tan(15 deg). fovy 0: 30. */
Camera look_at(glm::dvec3 eye, glm::dvec3 target, glm::dvec3 up, int width, int height,
               bool orthographic, double fovy_degrees = 0.0, double ortho_height = 0.0);
/* The orbit camera of the conventions. */
Camera orbit(const Volume &volume, double azimuth_degrees, double elevation_degrees,
             double zoom, int width, int height, bool orthographic,
             double fovy_degrees = 0.0, double ortho_height = 0.0);
/* The eye position the conventions give for an orbit camera. */
glm::dvec3 orbit_eye(const Volume &volume, double azimuth_degrees, double elevation_degrees,
                     double zoom, bool orthographic, double fovy_degrees = 0.0);

struct Shading {
    bool shaded = true;                   /* false: emission-absorption (D = 1, S = 0) */
    /* > 0: REFLECTION_CUBE with this many texels per cube edge. The normal
     * is quantized to a texel of a cube map and the sample shaded as the
     * texel's centre direction, unquantized (the cube holds floats):
     *  - N is flipped so that its largest-magnitude component (ties: x
     *    before y before z) is positive; that axis a picks the face,
     *    b = (a+1) mod 3 and c = (a+2) mod 3 the in-face axes;
     *  - texel coordinates u = floor((N_b/N_a + 1)/2 * res), v likewise
     *    from N_c, each clamped to 0..res-1; index (a*res + v)*res + u,
     *    and 3*res^2 when the gradient vanishes (shaded as no normal);
     *  - the texel's direction has component 1 on a and (u+0.5)/res*2-1,
     *    (v+0.5)/res*2-1 on b and c; D and S are those of its unit vector.
     * Where float rounding of the gradient may pick a neighbouring texel
     * (or face), the difference of the candidates' shading is the slack. */
    int cube_resolution = 0;
    glm::dvec3 light_direction{0.0};      /* toward the light; zero = headlight */
    double ambient = 0.25, diffuse = 0.75, specular = 0.35, shininess = 24.0;
};

struct Params {
    double step = 1.0;           /* units of the smallest spacing */
    double air_threshold = 0.0;
    double termination = 0.99;
    int density_bits = 8;        /* densities quantize to 2^bits levels */
    glm::dvec4 background{0.0};  /* premultiplied */
    Shading shading;
};

/* Why a pixel may differ (Pixel::why). */
enum : uint32_t {
    kWhyDensity = 1u,     /* a density within rounding of the next byte, classified differently */
    kWhyTermination = 2u, /* the opacity within rounding of the termination threshold */
    kWhyGradient = 4u,    /* |gradient| within rounding of the 1e-6 cut-off */
    kWhyCount = 8u,       /* the sample count within rounding: see alt_rgba */
    kWhyStructural = kWhyDensity | kWhyTermination | kWhyGradient
};

struct Pixel {
    glm::dvec4 rgba{0.0};
    bool structural = false;     /* why & kWhyStructural */
    uint32_t why = 0;
    double shade_slack = 0.0;
    int cube_near_texel_edge = 0; /* cube: samples whose texel is in doubt */
    /* kWhyCount: the pixel with one sample more or fewer at the exit face
     * (or the one sample of a grazing ray); a float count may give either. */
    bool has_alt = false;
    glm::dvec4 alt_rgba{0.0};
    double alt_slack = 0.0;
    int samples = 0;             /* samples composited */
};

struct Image {
    int width = 0, height = 0;
    std::vector<Pixel> pixels;   /* row 0 at the top */
    const Pixel &at(int x, int y) const { return pixels[size_t(y) * size_t(width) + size_t(x)]; }
};

/* TF: straight RGBA entries, opacity per unit length. */
using Table = std::vector<glm::dvec4>;

Image render(const Volume &volume, const Camera &camera, const Table &tf, const Params &params);

/* Slab intersection of a ray with the box [-half, half]; false if missed.
 * tmin is clamped to >= 0. `near_edge` is set when the outcome is within
 * rounding of changing (a grazing ray). */
bool clip_ray(const glm::dvec3 &origin, const glm::dvec3 &dir, const glm::dvec3 &half,
              double &tmin, double &tmax, bool *near_edge = nullptr);

} // namespace vrcref

#endif
