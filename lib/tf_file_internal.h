/* lib/tf_file_internal.h - shared by the transfer-function readers
 * (tf_file.c, tf_json.c, tf_xml.c, tf_slicer.c, tf_presets.c). */
#ifndef VRC_TF_FILE_INTERNAL_H
#define VRC_TF_FILE_INTERNAL_H

#include "internal.h"
#include "tf_file.h"

/* Control points as a file gives them, x in the file's units. */
typedef struct vrc__tfpts {
    const char *name;           /* the source, for messages */
    double *color;              /* n_color * 4: x, r, g, b */
    size_t n_color, cap_color;
    double *alpha;              /* n_alpha * 2: x, a */
    size_t n_alpha, cap_alpha;
    int has_range;              /* the file's x interval for densities 0..1 */
    double range[2];
    int has_mask;               /* opacity 0 outside [mask[0], mask[1]] */
    double mask[2];
} vrc__tfpts;

void vrc__tfpts_init(vrc__tfpts *p, const char *name);
void vrc__tfpts_free(vrc__tfpts *p);

/* Append a point after checking it: finite x, values in [0, 1] (a
 * rounding error of 1e-6 is clamped). `where` names the point in
 * messages ("line 3", "key color[2]"). */
vrc_result vrc__tfpts_color(vrc__tfpts *p, double x, double r, double g, double b,
                            const char *where);
vrc_result vrc__tfpts_alpha(vrc__tfpts *p, double x, double a, const char *where);

/* Sort both curves by x, keeping the order of equal x (XML formats). */
void vrc__tfpts_sort(vrc__tfpts *p);
/* Refuse points out of order, naming the first one ("colour point 3"). */
vrc_result vrc__tfpts_check_order(const vrc__tfpts *p);
/* The min..max of the x of both curves as the range (if any point). */
void vrc__tfpts_range_from_points(vrc__tfpts *p, int color, int alpha);

/* Sample the curves into a table (see tf_file.h). */
vrc_result vrc__tfpts_build(vrc_tf **out, const vrc__tfpts *p, uint32_t entries,
                            const double range[2]);

/* The parsers fill points; `opts` may be NULL. */
vrc_result vrc__tf_parse_text(vrc__tfpts *p, const char *text, size_t len);
vrc_result vrc__tf_parse_slicer(vrc__tfpts *p, const char *text, size_t len);
vrc_result vrc__tf_parse_json(vrc__tfpts *p, const char *text, size_t len, uint32_t format,
                              const vrc_tf_load_options *opts);
vrc_result vrc__tf_parse_xml(vrc__tfpts *p, const char *text, size_t len, uint32_t format);

/* 1-based line of text + offset. */
int vrc__line_of(const char *text, size_t offset);

#endif /* VRC_TF_FILE_INTERNAL_H */
