/* tests/test_orientation.c - volumes placed in the world by an
 * index-to-world matrix: the geometry API, axis flips against data flipped
 * in memory, permuted and oblique matrices, named views on a head phantom
 * with a marked front, and the build/direct contract on oriented volumes.
 * Everything goes through the public API; the NRRD files are written here. */
#define _POSIX_C_SOURCE 200809L
#include "check.h"

#include <math.h>
#include <stdint.h>

#define PI 3.14159265358979323846

/* ---- helpers ------------------------------------------------------------- */

/* A NRRD (u8, raw, attached) with the given orientation lines. */
static vrc_volume *load_nrrd(const int dims[3], const uint8_t *vox, const char *orientation)
{
    char head[1024];
    size_t hl, n = (size_t)dims[0] * dims[1] * dims[2];
    unsigned char *file;
    vrc_volume *v = NULL;
    snprintf(head, sizeof head, "NRRD0004\ntype: uchar\ndimension: 3\nsizes: %d %d %d\nencoding: raw\n%s\n",
             dims[0], dims[1], dims[2], orientation);
    hl = strlen(head);
    file = (unsigned char *)malloc(hl + n);
    if (!file) exit(1);
    memcpy(file, head, hl);
    memcpy(file + hl, vox, n);
    REQUIRE_OK(vrc_volume_load_memory(&v, file, hl + n, NULL));
    free(file);
    return v;
}

static vrc_image *render(const vrc_volume *v, const vrc_camera *cam, const vrc_tf *tf, uint32_t storage)
{
    vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
    vrc_image *img = NULL;
    bo.storage = storage;
    REQUIRE_OK(vrc_image_create(&img, vrc_camera_width(cam), vrc_camera_height(cam)));
    REQUIRE_OK(vrc_render_direct(img, v, cam, tf, &bo, NULL));
    return img;
}

/* Pixels whose 8-bit RGBA differ by more than `tol` levels in any channel. */
static size_t pixels_off(const vrc_image *a, const vrc_image *b, int tol, int *max_diff)
{
    const float *pa = vrc_image_data_const(a), *pb = vrc_image_data_const(b);
    size_t n = (size_t)vrc_image_width(a) * (size_t)vrc_image_height(a), i, off = 0;
    int c;
    *max_diff = 0;
    for (i = 0; i < n; i++) {
        int bad = 0;
        for (c = 0; c < 4; c++) {
            int d = abs((int)lrintf(pa[4 * i + c] * 255.0f) - (int)lrintf(pb[4 * i + c] * 255.0f));
            if (d > *max_diff) *max_diff = d;
            if (d > tol) bad = 1;
        }
        off += (size_t)bad;
    }
    return off;
}

static int images_equal(const vrc_image *a, const vrc_image *b)
{
    size_t n = (size_t)vrc_image_width(a) * (size_t)vrc_image_height(a) * 4;
    return memcmp(vrc_image_data_const(a), vrc_image_data_const(b), n * sizeof(float)) == 0;
}

/* ---- the geometry API ------------------------------------------------------ */

static void test_geometry_api(void)
{
    static const uint8_t vox[2 * 3 * 4] = { 0 };
    vrc_volume_desc d = VRC_VOLUME_DESC_INIT;
    vrc_volume_geometry g = VRC_VOLUME_GEOMETRY_INIT, got = VRC_VOLUME_GEOMETRY_INIT;
    vrc_volume *v = NULL;
    double sp[3], c[3];
    int i;

    d.voxel_type = VRC_VOXEL_U8;
    d.dims[0] = 2;
    d.dims[1] = 3;
    d.dims[2] = 4;
    d.spacing[0] = 0.5;
    d.spacing[1] = 1;
    d.spacing[2] = 2;
    REQUIRE_OK(vrc_volume_create(&v, vox, sizeof vox, &d));
    /* the default convention written out: diag(spacing), the box centred */
    CHECK_OK(vrc_volume_get_geometry(v, &got));
    CHECK(got.space == VRC_SPACE_UNKNOWN);
    CHECK(got.directions[0] == 0.5 && got.directions[4] == 1 && got.directions[8] == 2);
    CHECK(got.directions[1] == 0 && got.directions[3] == 0 && got.directions[6] == 0);
    CHECK(got.origin[0] == -0.25 && got.origin[1] == -1 && got.origin[2] == -3);
    vrc_volume_center(v, c);
    CHECK(c[0] == 0 && c[1] == 0 && c[2] == 0);

    /* a permutation with a flip, off the origin */
    g.space = VRC_SPACE_RAS;
    g.directions[1] = 3;  /* index x -> world +y, 3 units a voxel */
    g.directions[3] = -1; /* index y -> world -x */
    g.directions[8] = 0.5;
    g.origin[0] = 10;
    g.origin[1] = 20;
    g.origin[2] = 30;
    CHECK_OK(vrc_volume_set_geometry(v, &g));
    CHECK_OK(vrc_volume_get_geometry(v, &got));
    CHECK(got.space == VRC_SPACE_RAS);
    for (i = 0; i < 9; i++) CHECK(got.directions[i] == g.directions[i]);
    for (i = 0; i < 3; i++) CHECK(fabs(got.origin[i] - g.origin[i]) < 1e-12);
    vrc_volume_spacing(v, sp);
    CHECK(sp[0] == 3 && sp[1] == 1 && sp[2] == 0.5);
    vrc_volume_center(v, c); /* origin + D * (0.5, 1, 1.5) */
    CHECK(fabs(c[0] - 9) < 1e-12 && fabs(c[1] - 21.5) < 1e-12 && fabs(c[2] - 30.75) < 1e-12);
    /* vrc_volume_sample at a voxel's world position gives that voxel */
    {
        double p[3] = { 10 - 2.0, 20 + 3.0, 30 + 0.5 * 3 }; /* voxel (1, 2, 3) */
        CHECK(vrc_volume_sample(v, p) == 0.0f);
    }

    /* refused: singular, zero, non-finite, unknown space, newer version */
    g.directions[3] = 0;
    g.directions[4] = 0;
    g.directions[5] = 0;
    CHECK_RC(vrc_volume_set_geometry(v, &g), VRC_EINVAL); /* a zero column */
    CHECK(strstr(vrc_error_message(), "axis 1") != NULL);
    {
        vrc_volume_geometry s = VRC_VOLUME_GEOMETRY_INIT;
        s.directions[0] = 1;
        s.directions[4] = 1;
        s.directions[6] = 2; /* column 2 = 2 * column 0 */
        CHECK_RC(vrc_volume_set_geometry(v, &s), VRC_EINVAL);
        CHECK(strstr(vrc_error_message(), "singular") != NULL);
        s.directions[6] = 0;
        s.directions[8] = NAN;
        CHECK_RC(vrc_volume_set_geometry(v, &s), VRC_EINVAL);
        s.directions[8] = 1;
        s.space = 7;
        CHECK_RC(vrc_volume_set_geometry(v, &s), VRC_EINVAL);
        s.space = VRC_SPACE_LPS;
        s.version = VRC_VOLUME_GEOMETRY_VERSION + 1;
        CHECK_RC(vrc_volume_set_geometry(v, &s), VRC_EVERSION);
        CHECK_RC(vrc_volume_geometry_init(&s, VRC_VOLUME_GEOMETRY_VERSION + 1), VRC_EVERSION);
        CHECK_OK(vrc_volume_geometry_init(&s, VRC_VOLUME_GEOMETRY_VERSION));
        CHECK(s.version == VRC_VOLUME_GEOMETRY_VERSION && s.space == 0 && s.directions[0] == 0);
    }
    CHECK(strcmp(vrc_space_name(VRC_SPACE_RAS), "RAS") == 0);
    CHECK(strcmp(vrc_space_name(VRC_SPACE_LPS), "LPS") == 0);
    CHECK(strcmp(vrc_space_name(99), "unknown") == 0);
    CHECK(vrc_view_from_name("Anterior") == VRC_VIEW_ANTERIOR);
    CHECK(vrc_view_from_name("inferior") == VRC_VIEW_INFERIOR);
    CHECK(vrc_view_from_name("front") == 0);
    CHECK(strcmp(vrc_view_name(VRC_VIEW_LEFT), "left") == 0);
    vrc_volume_free(v);
}

/* ---- a flipped axis against the data flipped in memory -------------------- */

/* A smooth, asymmetric blob field. */
static uint8_t field(int x, int y, int z, const int dims[3])
{
    double fx = (double)x / (dims[0] - 1), fy = (double)y / (dims[1] - 1), fz = (double)z / (dims[2] - 1);
    double a = exp(-((fx - 0.3) * (fx - 0.3) + (fy - 0.6) * (fy - 0.6) + (fz - 0.5) * (fz - 0.5)) * 18.0);
    double b = exp(-((fx - 0.75) * (fx - 0.75) + (fy - 0.3) * (fy - 0.3) + (fz - 0.4) * (fz - 0.4)) * 40.0);
    double v = 230.0 * a + 180.0 * b + 20.0 * fx;
    return (uint8_t)(v > 255 ? 255 : v);
}

static void test_flip(void)
{
    static const int dims[3] = { 32, 24, 20 };
    const size_t n = (size_t)dims[0] * dims[1] * dims[2];
    uint8_t *vox = (uint8_t *)malloc(n), *flipped = (uint8_t *)malloc(n);
    const double sp[3] = { 1.0, 1.25, 0.75 };
    const float bone_a[] = { 0.0f, 0.0f, 0.3f, 0.0f, 0.6f, 0.5f, 1.0f, 0.9f };
    const float rgb[] = { 0.0f, 1.0f, 0.8f, 0.6f, 1.0f, 0.9f, 0.9f, 1.0f };
    vrc_volume *a = NULL, *b = NULL, *c = NULL;
    vrc_volume_desc d = VRC_VOLUME_DESC_INIT;
    vrc_volume_geometry g = VRC_VOLUME_GEOMETRY_INIT;
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    vrc_camera *cam = NULL;
    vrc_tf *tf = NULL;
    char orient[512];
    int x, y, z, k, max_diff;
    uint32_t storages[2] = { VRC_STORAGE_PRESHADE, VRC_STORAGE_NONE };

    for (z = 0; z < dims[2]; z++)
        for (y = 0; y < dims[1]; y++)
            for (x = 0; x < dims[0]; x++) {
                size_t i = (size_t)x + (size_t)dims[0] * ((size_t)y + (size_t)dims[1] * (size_t)z);
                vox[i] = field(x, y, z, dims);
                flipped[(size_t)(dims[0] - 1 - x) + (size_t)dims[0] * ((size_t)y + (size_t)dims[1] * (size_t)z)] = vox[i];
            }
    /* A: the file's x axis runs toward -x; the origin centres the box on 0 */
    snprintf(orient, sizeof orient,
             "space: left-posterior-superior\nspace directions: (-%g,0,0) (0,%g,0) (0,0,%g)\n"
             "space origin: (%.17g,%.17g,%.17g)\n",
             sp[0], sp[1], sp[2], 0.5 * (dims[0] - 1) * sp[0], -0.5 * (dims[1] - 1) * sp[1],
             -0.5 * (dims[2] - 1) * sp[2]);
    a = load_nrrd(dims, vox, orient);
    /* B: the same data flipped in memory, with an identity matrix */
    d.voxel_type = VRC_VOXEL_U8;
    memcpy(d.dims, dims, sizeof d.dims);
    REQUIRE_OK(vrc_volume_create(&b, flipped, n, &d));
    g.space = VRC_SPACE_LPS;
    for (k = 0; k < 3; k++) {
        g.directions[4 * k] = sp[k];
        g.origin[k] = -0.5 * (dims[k] - 1) * sp[k];
    }
    REQUIRE_OK(vrc_volume_set_geometry(b, &g));
    /* C: the data unflipped with the identity: what ignoring the flip gives */
    REQUIRE_OK(vrc_volume_create(&c, vox, n, &d));
    REQUIRE_OK(vrc_volume_set_geometry(c, &g));

    REQUIRE_OK(vrc_tf_from_points(&tf, rgb, 2, bone_a, 4, 256));
    co.width = co.height = 96;
    for (k = 0; k < 2; k++) {
        static const double views[2][2] = { { 30, 20 }, { -120, -35 } };
        vrc_image *ia, *ib, *ic;
        size_t off, wrong;
        REQUIRE_OK(vrc_camera_orbit(&cam, a, views[k][0], views[k][1], 1.2, &co));
        ia = render(a, cam, tf, storages[k]);
        ib = render(b, cam, tf, storages[k]);
        ic = render(c, cam, tf, storages[k]);
        /* The flip and the memory flip sample the same world points from
         * the same voxels; only the interpolation's rounding (the cell's
         * corners taken from the other side, frac vs 1 - frac: a few float
         * ulps) differs, which moves a density across a rounding boundary
         * of the 8-bit quantization now and then. */
        off = pixels_off(ia, ib, 2, &max_diff);
        printf("flip view %d: %zu of %d pixels differ by more than 2/255 (max %d/255), %s\n", k, off,
               96 * 96, max_diff, images_equal(ia, ib) ? "bit-identical" : "not bit-identical");
        CHECK(off <= 96 * 96 / 200);
        CHECK(max_diff <= 40);
        wrong = pixels_off(ia, ic, 2, &max_diff);
        printf("flip view %d: ignoring the flip changes %zu pixels\n", k, wrong);
        CHECK(wrong > 96 * 96 / 20); /* the comparison can fail */
        vrc_image_free(ia);
        vrc_image_free(ib);
        vrc_image_free(ic);
        vrc_camera_free(cam);
        cam = NULL;
    }
    vrc_tf_free(tf);
    vrc_volume_free(a);
    vrc_volume_free(b);
    vrc_volume_free(c);
    free(vox);
    free(flipped);
}

/* ---- a head with a marked front -------------------------------------------- */

/* Densities of the marks: the head, its nose (anterior), its left ear, its
 * crown (superior). */
enum { HEAD = 70, NOSE = 130, EAR = 190, CROWN = 250 };

/* The phantom at a world point in RAS millimetres. */
static uint8_t head_at(double r, double a, double s)
{
    if ((r * r + (a - 13) * (a - 13) + s * s) < 16) return NOSE;
    if (((r + 13) * (r + 13) + a * a + s * s) < 16) return EAR; /* the patient's left is -R */
    if ((r * r + a * a + (s - 13) * (s - 13)) < 16) return CROWN;
    if (r * r + a * a + s * s < 144) return HEAD;
    return 0;
}

/* A 36^3 grid of the phantom through the given index-to-world matrix
 * (columns in `dir`, in the file's space, centred on 0), written as NRRD;
 * lps: the file's space is LPS (world x and y negated from RAS). */
static vrc_volume *head_volume(const double dir[9], int lps)
{
    static const int dims[3] = { 36, 36, 36 };
    uint8_t *vox = (uint8_t *)malloc(36 * 36 * 36);
    char orient[512];
    double origin[3];
    int x, y, z, i;
    vrc_volume *v;
    for (i = 0; i < 3; i++) origin[i] = -17.5 * (dir[i] + dir[3 + i] + dir[6 + i]);
    for (z = 0; z < 36; z++)
        for (y = 0; y < 36; y++)
            for (x = 0; x < 36; x++) {
                double w[3];
                for (i = 0; i < 3; i++) w[i] = origin[i] + dir[i] * x + dir[3 + i] * y + dir[6 + i] * z;
                vox[x + 36 * (y + 36 * z)] = lps ? head_at(-w[0], -w[1], w[2]) : head_at(w[0], w[1], w[2]);
            }
    snprintf(orient, sizeof orient,
             "space: %s\nspace directions: (%g,%g,%g) (%g,%g,%g) (%g,%g,%g)\nspace origin: (%g,%g,%g)\n",
             lps ? "LPS" : "RAS", dir[0], dir[1], dir[2], dir[3], dir[4], dir[5], dir[6], dir[7], dir[8],
             origin[0], origin[1], origin[2]);
    v = load_nrrd(dims, vox, orient);
    free(vox);
    return v;
}

/* Which mark a pixel shows: the TF colours them apart. */
static char mark(const vrc_image *img, int x, int y)
{
    const float *p = vrc_image_data_const(img) + 4 * ((size_t)y * (size_t)vrc_image_width(img) + (size_t)x);
    if (p[3] < 0.5f) return '.';
    if (p[0] > 2 * p[1] && p[0] > 2 * p[2]) return 'n'; /* red */
    if (p[1] > 2 * p[0] && p[1] > 2 * p[2]) return 'e'; /* green */
    if (p[2] > 2 * p[0] && p[2] > 2 * p[1]) return 'c'; /* blue */
    return 'h';
}

static void check_view(const vrc_volume *v, uint32_t view, const char *where, const char *expect)
{
    /* expect: the mark at the centre, above it, to its right, below it, to
     * its left (14.5 mm out, on a 64x64 orthographic view) */
    /* grey head (0.27), red nose (0.51), green ear (0.75), blue crown (0.98) */
    const float rgb[] = { 0.0f, 0.5f, 0.5f, 0.5f, 0.35f, 0.5f, 0.5f, 0.5f, 0.44f, 1.0f, 0.0f, 0.0f,
                          0.58f, 1.0f, 0.0f, 0.0f, 0.69f, 0.0f, 1.0f, 0.0f, 0.81f, 0.0f, 1.0f, 0.0f,
                          0.92f, 0.0f, 0.0f, 1.0f, 1.0f, 0.0f, 0.0f, 1.0f };
    /* opaque in bands around each mark's value only, so the densities
     * between two marks (at their borders) stay clear */
    const float alpha[] = { 0.20f, 0.0f, 0.24f, 0.35f, 0.31f, 0.35f, 0.35f, 0.0f, 0.46f, 0.0f,
                            0.48f, 0.35f, 0.54f, 0.35f, 0.56f, 0.0f, 0.71f, 0.0f, 0.73f, 0.35f,
                            0.77f, 0.35f, 0.79f, 0.0f, 0.94f, 0.0f, 0.96f, 0.35f, 1.0f, 0.35f };
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    vrc_camera *cam = NULL;
    vrc_tf *tf = NULL;
    vrc_image *img;
    char got[6];
    co.width = co.height = 64;
    co.projection = VRC_PROJECTION_ORTHOGRAPHIC;
    REQUIRE_OK(vrc_tf_from_points(&tf, rgb, 8, alpha, 15, 256));
    REQUIRE_OK(vrc_camera_view(&cam, v, view, 1.0, &co));
    img = render(v, cam, tf, VRC_STORAGE_NONE);
    {
        /* 14.5 mm out: past the head (radius 12), inside a mark (13 +- 4) */
        double pm[16];
        int off;
        vrc_camera_projection_matrix(cam, 1, 100, pm);
        off = (int)lrint(14.5 * pm[5] * 32.0); /* pm[5] = 2 / view height */
        got[0] = mark(img, 32, 32);
        got[1] = mark(img, 32, 32 - off);
        got[2] = mark(img, 32 + off, 32);
        got[3] = mark(img, 32, 32 + off);
        got[4] = mark(img, 32 - off, 32);
    }
    got[5] = 0;
    if (strcmp(got, expect) != 0)
        fprintf(stderr, "  %s, view %s: centre/up/right/down/left show '%s', expected '%s'\n", where,
                vrc_view_name(view), got, expect);
    CHECK(strcmp(got, expect) == 0);
    vrc_image_free(img);
    vrc_camera_free(cam);
    vrc_tf_free(tf);
}

static void check_orbit_is_view(const vrc_volume *v, double azimuth, uint32_t view)
{
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    vrc_camera *o = NULL, *a = NULL;
    double eo[3], fo[3], ea[3], fa[3];
    int i;
    REQUIRE_OK(vrc_camera_orbit(&o, v, azimuth, 0, 1, &co));
    REQUIRE_OK(vrc_camera_view(&a, v, view, 1, &co));
    vrc_camera_eye(o, eo, fo);
    vrc_camera_eye(a, ea, fa);
    for (i = 0; i < 3; i++) CHECK(fabs(eo[i] - ea[i]) < 1e-9 && fabs(fo[i] - fa[i]) < 1e-12);
    vrc_camera_free(o);
    vrc_camera_free(a);
}

static void test_named_views(void)
{
    /* n nose, e left ear, c crown, h head, . nothing */
    static const double identity[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
    /* index x -> -R, index y -> +S, index z -> +A: a flip and a permutation */
    static const double permuted[9] = { -1, 0, 0, 0, 0, 1, 0, 1, 0 };
    const double c30 = cos(PI / 6), s30 = sin(PI / 6);
    /* an oblique grid: turned 30 degrees about S, sheared a little */
    const double oblique[9] = { c30, s30, 0, -s30, c30, 0, 0.1, 0, 1 };
    const double *grids[3];
    const char *names[3] = { "identity", "flip+permutation", "oblique" };
    int k, lps;
    grids[0] = identity;
    grids[1] = permuted;
    grids[2] = oblique;
    for (lps = 0; lps < 2; lps++)
        for (k = 0; k < 3; k++) {
            char where[64];
            vrc_volume *v = head_volume(grids[k], lps);
            snprintf(where, sizeof where, "%s %s", lps ? "LPS" : "RAS", names[k]);
            /* Facing the patient, their left ear is on the image's right. */
            check_view(v, VRC_VIEW_ANTERIOR, where, "nce..");
            check_view(v, VRC_VIEW_POSTERIOR, where, "hc..e");
            /* From the left, anterior is on the image's left. */
            check_view(v, VRC_VIEW_LEFT, where, "ec..n");
            check_view(v, VRC_VIEW_RIGHT, where, "hcn..");
            /* From above posterior is up: the nose points down, the left ear
             * is on the right. */
            check_view(v, VRC_VIEW_SUPERIOR, where, "c.en.");
            /* From below anterior is up, the left ear still on the right. */
            check_view(v, VRC_VIEW_INFERIOR, where, "hne..");
            /* an orbit at azimuth 0, elevation 0 is the anterior view; 90
             * turns the eye to the patient's left */
            check_orbit_is_view(v, 0, VRC_VIEW_ANTERIOR);
            check_orbit_is_view(v, 90, VRC_VIEW_LEFT);
            check_orbit_is_view(v, -90, VRC_VIEW_RIGHT);
            vrc_volume_free(v);
        }
}

/* ---- the contract and oblique shading ------------------------------------- */

/* Build + composite equals the direct render, bit for bit, on a permuted
 * and an oblique volume, for each storage. */
static void test_contract_oriented(void)
{
    static const double permuted[9] = { 0, 0, -1.5, 1, 0, 0, 0, -0.8, 0 };
    const double c = cos(0.4), s = sin(0.4);
    const double oblique[9] = { c, 0, s, 0, 1.2, 0, -s * 0.9, 0, c * 0.9 };
    const double *grids[2];
    const float alpha[] = { 0.0f, 0.0f, 0.2f, 0.0f, 0.25f, 0.6f, 1.0f, 0.8f };
    const float rgb[] = { 0.0f, 1.0f, 0.7f, 0.5f, 1.0f, 0.9f, 0.9f, 1.0f };
    static const uint32_t storages[3] = { VRC_STORAGE_PRESHADE, VRC_STORAGE_REFLECTION_CUBE, VRC_STORAGE_NONE };
    vrc_tf *tf = NULL;
    int k, st;
    grids[0] = permuted;
    grids[1] = oblique;
    REQUIRE_OK(vrc_tf_from_points(&tf, rgb, 2, alpha, 4, 256));
    for (k = 0; k < 2; k++) {
        vrc_volume *v = head_volume(grids[k], 0);
        vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
        vrc_camera *cam = NULL;
        co.width = 48;
        co.height = 40;
        REQUIRE_OK(vrc_camera_orbit(&cam, v, 40, 25, 1.3, &co));
        for (st = 0; st < 3; st++) {
            vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
            vrc_cache *cache = NULL;
            vrc_image *direct = render(v, cam, tf, storages[st]), *comp = NULL;
            bo.storage = storages[st];
            REQUIRE_OK(vrc_cache_build(&cache, v, cam, &bo));
            REQUIRE_OK(vrc_image_create(&comp, 48, 40));
            REQUIRE_OK(vrc_composite(comp, cache, tf, NULL));
            CHECK(images_equal(direct, comp));
            vrc_image_free(direct);
            vrc_image_free(comp);
            vrc_cache_free(cache);
        }
        vrc_camera_free(cam);
        vrc_volume_free(v);
    }
    vrc_tf_free(tf);
}

/* Turning the volume's matrix by R and the camera with it gives the image
 * of the unturned volume: the rays, the sampling and the world-space
 * gradients (so the shading) all follow the matrix. */
static void test_oblique_turned(void)
{
    static const int dims[3] = { 30, 26, 22 };
    const size_t n = (size_t)dims[0] * dims[1] * dims[2];
    uint8_t *vox = (uint8_t *)malloc(n);
    const double sp[3] = { 1.0, 0.9, 1.3 };
    const double ax = 0.35, ay = -0.5; /* R = Ry(ay) Rx(ax) */
    double R[9], eye0[3], fwd0[3], eye1[3], up1[3], tgt[3] = { 0, 0, 0 };
    const double up0[3] = { 0, 0, 1 };
    const float alpha[] = { 0.0f, 0.0f, 0.3f, 0.0f, 0.6f, 0.5f, 1.0f, 0.9f };
    const float rgb[] = { 0.0f, 1.0f, 0.8f, 0.6f, 1.0f, 0.9f, 0.9f, 1.0f };
    vrc_volume_desc d = VRC_VOLUME_DESC_INIT;
    vrc_volume_geometry g = VRC_VOLUME_GEOMETRY_INIT;
    vrc_volume *v0 = NULL, *v1 = NULL;
    vrc_camera_options co = VRC_CAMERA_OPTIONS_INIT;
    vrc_camera *c0 = NULL, *c1 = NULL;
    vrc_tf *tf = NULL;
    vrc_image *i0, *i1;
    int x, y, z, a, b, max_diff;
    size_t off;
    {
        double rx[9] = { 1, 0, 0, 0, cos(ax), sin(ax), 0, -sin(ax), cos(ax) }; /* columns */
        double ry[9] = { cos(ay), 0, -sin(ay), 0, 1, 0, sin(ay), 0, cos(ay) };
        for (a = 0; a < 3; a++)     /* column a of Ry * Rx */
            for (b = 0; b < 3; b++) /* row b */
                R[3 * a + b] = ry[b] * rx[3 * a] + ry[3 + b] * rx[3 * a + 1] + ry[6 + b] * rx[3 * a + 2];
    }
    for (z = 0; z < dims[2]; z++)
        for (y = 0; y < dims[1]; y++)
            for (x = 0; x < dims[0]; x++) vox[x + dims[0] * (y + dims[1] * z)] = field(x, y, z, dims);
    d.voxel_type = VRC_VOXEL_U8;
    memcpy(d.dims, dims, sizeof d.dims);
    memcpy(d.spacing, sp, sizeof d.spacing);
    REQUIRE_OK(vrc_volume_create(&v0, vox, n, &d));
    REQUIRE_OK(vrc_volume_create(&v1, vox, n, &d));
    for (a = 0; a < 3; a++)
        for (b = 0; b < 3; b++) g.directions[3 * a + b] = R[3 * a + b] * sp[a];
    for (b = 0; b < 3; b++) {
        g.origin[b] = 0;
        for (a = 0; a < 3; a++) g.origin[b] -= g.directions[3 * a + b] * 0.5 * (dims[a] - 1);
    }
    REQUIRE_OK(vrc_volume_set_geometry(v1, &g));
    co.width = co.height = 80;
    REQUIRE_OK(vrc_camera_orbit(&c0, v0, 35, 15, 1.2, &co));
    vrc_camera_eye(c0, eye0, fwd0);
    for (b = 0; b < 3; b++) {
        eye1[b] = R[b] * eye0[0] + R[3 + b] * eye0[1] + R[6 + b] * eye0[2];
        up1[b] = R[b] * up0[0] + R[3 + b] * up0[1] + R[6 + b] * up0[2];
    }
    REQUIRE_OK(vrc_camera_look_at(&c1, eye1, tgt, up1, &co));
    REQUIRE_OK(vrc_tf_from_points(&tf, rgb, 2, alpha, 4, 256));
    i0 = render(v0, c0, tf, VRC_STORAGE_PRESHADE);
    i1 = render(v1, c1, tf, VRC_STORAGE_PRESHADE);
    off = pixels_off(i0, i1, 2, &max_diff);
    printf("oblique: %zu of %d pixels differ by more than 2/255 (max %d/255)\n", off, 80 * 80, max_diff);
    CHECK(off <= 80 * 80 / 100);
    vrc_image_free(i0);
    vrc_image_free(i1);
    vrc_camera_free(c0);
    vrc_camera_free(c1);
    vrc_volume_free(v0);
    vrc_volume_free(v1);
    vrc_tf_free(tf);
    free(vox);
}

int main(void)
{
    (void)check_rand;
    test_geometry_api();
    test_flip();
    test_named_views();
    test_contract_oriented();
    test_oblique_turned();
    return check_report("test_orientation");
}
