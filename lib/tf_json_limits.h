/* lib/tf_json_limits.h - what a JSON TF text may hold, checked before
 * the JSON parser builds its tree. */
#ifndef VRC_TF_JSON_LIMITS_H
#define VRC_TF_JSON_LIMITS_H

#include "internal.h"

/* One pass over the raw text, allocating nothing: VRC_EFORMAT for a NUL
 * byte (JSON text has none; C strings would silently end there),
 * VRC_ELIMIT when it holds more numbers than two curves of
 * VRC_TF_MAX_POINTS points can use (so a 10^6-point file is refused
 * without building 10^6 tree nodes). `name` is for messages. */
vrc_result vrc__tf_json_prescan(const char *name, const char *text, size_t len);

#endif /* VRC_TF_JSON_LIMITS_H */
