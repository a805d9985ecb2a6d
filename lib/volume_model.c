/* lib/volume_model.c - the host's model matrix on top of a volume's own
 * index-to-world map: the volume is placed at M * G, and G is kept so the
 * next model matrix replaces this one instead of piling onto it. */
#include "internal.h"

#include <math.h>
#include <string.h>

#define PLACEMENT_FIELDS(X) \
    X(space) X(oriented) X(diagonal) X(min_spacing)

static void save_placement(struct vrc__placement *p, const vrc_volume *v)
{
#define X(f) p->f = v->f;
    PLACEMENT_FIELDS(X)
#undef X
    memcpy(p->spacing, v->spacing, sizeof p->spacing);
    memcpy(p->axis_scale, v->axis_scale, sizeof p->axis_scale);
    memcpy(p->dir, v->dir, sizeof p->dir);
    memcpy(p->inv, v->inv, sizeof p->inv);
    memcpy(p->center, v->center, sizeof p->center);
}

static void restore_placement(vrc_volume *v, const struct vrc__placement *p)
{
#define X(f) v->f = p->f;
    PLACEMENT_FIELDS(X)
#undef X
    memcpy(v->spacing, p->spacing, sizeof p->spacing);
    memcpy(v->axis_scale, p->axis_scale, sizeof p->axis_scale);
    memcpy(v->dir, p->dir, sizeof p->dir);
    memcpy(v->inv, p->inv, sizeof p->inv);
    memcpy(v->center, p->center, sizeof p->center);
    vrc__volume_placement_changed(v);
}

static int is_identity(const double m[16])
{
    int i;
    for (i = 0; i < 16; i++)
        if (m[i] != (i % 5 == 0 ? 1.0 : 0.0)) return 0;
    return 1;
}

vrc_result vrc_volume_set_model_matrix(vrc_volume *v, const double m[16])
{
    vrc_volume_geometry g = VRC_VOLUME_GEOMETRY_INIT, placed = VRC_VOLUME_GEOMETRY_INIT;
    struct vrc__placement base;
    vrc_result rc;
    int a, i, k;

    VRC__CHECK_ARG(v != NULL, "volume");
    if (m) {
        for (i = 0; i < 16; i++)
            if (!isfinite(m[i])) return vrc__error(VRC_EINVAL, "vrc_volume_set_model_matrix: the matrix is not finite");
        if (m[3] != 0.0 || m[7] != 0.0 || m[11] != 0.0 || m[15] != 1.0)
            return vrc__error(VRC_EINVAL, "vrc_volume_set_model_matrix: the last row must be 0 0 0 1 (an affine "
                              "map; projective model matrices are refused)");
    }
    if ((rc = vrc__volume_check_unheld(v, "vrc_volume_set_model_matrix")) != VRC_OK) return rc;
    if (v->has_model) restore_placement(v, &v->base);
    v->has_model = 0;
    if (!m || is_identity(m)) { /* G exactly as it was: default volumes keep their arithmetic */
        vrc__clear_error();
        return VRC_OK;
    }
    save_placement(&base, v);
    rc = vrc_volume_get_geometry(v, &g);
    if (rc != VRC_OK) return rc;
    placed.space = g.space;
    for (i = 0; i < 3; i++) {
        double o = m[12 + i];
        for (k = 0; k < 3; k++) o += m[4 * k + i] * g.origin[k];
        placed.origin[i] = o;
        for (a = 0; a < 3; a++) {
            double d = 0.0;
            for (k = 0; k < 3; k++) d += m[4 * k + i] * g.directions[3 * a + k];
            placed.directions[3 * a + i] = d;
        }
    }
    rc = vrc_volume_set_geometry(v, &placed);
    if (rc != VRC_OK) {
        restore_placement(v, &base); /* set_geometry's message says why */
        return rc;
    }
    v->base = base;
    v->has_model = 1;
    vrc__clear_error();
    return VRC_OK;
}
