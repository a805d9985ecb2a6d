/* lib/tf_points.h - control points as the transfer-function readers
 * collect them (tf_points.c), shared by every reader. */
#ifndef VRC_TF_POINTS_H
#define VRC_TF_POINTS_H

#include "internal.h"
#include "tf_file.h"

/* Control points as a file gives them, x in the file's units. */
typedef struct vrc__tfpts {
    const char *name;           /* the source, for messages */
    double *color;              /* n_color * 4: x, r, g, b */
    size_t n_color, cap_color;
    double *alpha;              /* n_alpha * 2: x, a */
    size_t n_alpha, cap_alpha;
    int has_range;              /* the x interval the table spans */
    double range[2];
    int has_mask;               /* opacity 0 outside [mask[0], mask[1]] */
    double mask[2];
    /* VRC_TF_DOMAIN_RELATIVE: the table spans the volume's window;
     * VRC_TF_DOMAIN_VOXEL: x are voxel values, the table spans them */
    uint32_t domain;
    /* gradient opacity (x = magnitude in x's units per world unit, a), a
     * Slicer .vp's second function; the TF carries it (vrc/gradient.h) */
    double *gop;
    size_t n_gop, cap_gop;
} vrc__tfpts;

void vrc__tfpts_init(vrc__tfpts *p, const char *name);
void vrc__tfpts_free(vrc__tfpts *p);

/* Append a point after checking it: finite x, values in [0, 1] (a
 * rounding error of 1e-6 is clamped). `where` names the point in
 * messages ("line 3", "key color[2]"). */
vrc_result vrc__tfpts_color(vrc__tfpts *p, double x, double r, double g, double b,
                            const char *where);
vrc_result vrc__tfpts_alpha(vrc__tfpts *p, double x, double a, const char *where);
/* A gradient opacity point: x >= 0 and not before the previous one. */
vrc_result vrc__tfpts_gradient(vrc__tfpts *p, double x, double a, const char *where);

/* Sort both curves by x, keeping the order of equal x (XML formats). */
void vrc__tfpts_sort(vrc__tfpts *p);
/* Refuse points out of order, naming the first one ("colour point 3"). */
vrc_result vrc__tfpts_check_order(const vrc__tfpts *p);
/* The min..max of the x of both curves as the range (if any point). */
void vrc__tfpts_range_from_points(vrc__tfpts *p, int color, int alpha);
/* Map each curve's own min..max of x onto 0..1 (ParaView rescaling a
 * preset to the data range), range [0, 1]. */
void vrc__tfpts_normalize(vrc__tfpts *p);
/* x (and the mask) from 0..1 to lo..hi: a relative function placed on
 * voxel values lo..hi (Voreen's domain); domain VOXEL, range [lo, hi]. */
vrc_result vrc__tfpts_place(vrc__tfpts *p, double lo, double hi, const char *what);

/* Sample the curves into a table (see tf_file.h); the TF gets the
 * points' domain. */
vrc_result vrc__tfpts_build(vrc_tf **out, const vrc__tfpts *p, uint32_t entries,
                            const double range[2]);

/* The names of a collection's presets, for the error naming a preset the
 * collection lacks. */
typedef struct vrc__names {
    char text[400]; /* "\"a\", \"b\", ..." */
    int count, full;
} vrc__names;

void vrc__names_add(vrc__names *l, const char *name);
/* VRC_EINVAL: no preset named `want`, listing the names there are. */
vrc_result vrc__tf_no_such_name(const vrc__tfpts *p, const char *want, const vrc__names *names);

/* VRC_EINVAL: a preset name given for a format that holds one TF. */
vrc_result vrc__tf_no_names(const vrc__tfpts *p, const char *want, const char *format);

/* 1-based line of text + offset. */
int vrc__line_of(const char *text, size_t offset);

#endif /* VRC_TF_POINTS_H */
