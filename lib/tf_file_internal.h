/* lib/tf_file_internal.h - the transfer-function readers that tf_file.c
 * dispatches to; each fills control points (tf_points.h). */
#ifndef VRC_TF_FILE_INTERNAL_H
#define VRC_TF_FILE_INTERNAL_H

#include "tf_points.h"

/* tf_text.c: the one-line text form. */
vrc_result vrc__tf_parse_text(vrc__tfpts *p, const char *text, size_t len);
/* tf_slicer.c: a Slicer .vp file. */
vrc_result vrc__tf_parse_slicer(vrc__tfpts *p, const char *text, size_t len);
/* tf_slicer.c: one function "count v1 v2 ..." (a presets.xml attribute):
 * `which` 0 = scalar opacity (x, a), 1 = gradient opacity (x, a),
 * 2 = colour (x, r, g, b); `what` names it in messages. */
vrc_result vrc__tf_slicer_function(vrc__tfpts *p, const char *text, int which, const char *what);
/* tf_json.c: vrc JSON, ParaView presets, Slicer .vp.json; `format` 0 lets
 * the keys decide. `name` picks a preset of a collection (NULL: the
 * first). */
vrc_result vrc__tf_parse_json(vrc__tfpts *p, const char *text, size_t len, uint32_t format,
                              const char *name);
/* tf_xml.c: Voreen .tfi, Inviwo .itf, Slicer presets.xml; `format` 0 lets
 * the root element decide. */
vrc_result vrc__tf_parse_xml(vrc__tfpts *p, const char *text, size_t len, uint32_t format,
                             const char *name);

#endif /* VRC_TF_FILE_INTERNAL_H */
