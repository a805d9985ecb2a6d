/* lib/tf_json_limits.c - refuse an oversized or NUL-holding JSON TF at a
 * scan of its text, before cJSON allocates a node per value. */
#include "tf_json_limits.h"
#include "tf_file_internal.h"

#include <string.h>

/* Numbers per point at most (a ParaView opacity point: x, a, midpoint,
 * sharpness), and curves per file (colour and opacity). */
#define NUMBERS_PER_POINT 4
#define CURVES 2

vrc_result vrc__tf_json_prescan(const char *name, const char *text, size_t len)
{
    const size_t max_numbers = (size_t)CURVES * VRC_TF_MAX_POINTS * NUMBERS_PER_POINT;
    size_t i, numbers = 0;
    int in_string = 0, escaped = 0, in_number = 0;
    const char *nul = (const char *)memchr(text, 0, len);
    if (nul)
        return vrc__error(VRC_EFORMAT, "%s: NUL byte at line %d (byte %zu): not JSON text", name,
                          vrc__line_of(text, (size_t)(nul - text)), (size_t)(nul - text));
    for (i = 0; i < len; i++) {
        char c = text[i];
        if (in_string) {
            if (escaped) escaped = 0;
            else if (c == '\\') escaped = 1;
            else if (c == '"') in_string = 0;
            continue;
        }
        if (c == '"') {
            in_string = 1;
            in_number = 0;
        } else if ((c >= '0' && c <= '9') || c == '-' || c == '+' || c == '.' || c == 'e' || c == 'E') {
            if (!in_number && c != 'e' && c != 'E' && ++numbers > max_numbers)
                return vrc__error(VRC_ELIMIT,
                                  "%s: more than %zu numbers by line %d: more control points than the limit "
                                  "of %d a curve (VRC_TF_MAX_POINTS)",
                                  name, max_numbers, vrc__line_of(text, i), VRC_TF_MAX_POINTS);
            in_number = 1;
        } else {
            in_number = 0;
        }
    }
    return VRC_OK;
}
