/* lib/tf_text.c - the one-line text form of transfer functions:
 * "x:r,g,b,a; x:r,g,b,a; ..." (see tf_file.h). */
#include "tf_file_internal.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int is_blank(char c)
{
    return c == ' ' || c == '\t' || c == '\r';
}

vrc_result vrc__tf_parse_text(vrc__tfpts *p, const char *text, size_t len)
{
    size_t pos = 0, point = 0, line_start = 0;
    int line = 1;
    vrc_result rc;
    while (pos < len) {
        double v[5];
        int k;
        char where[80];
        /* Skip separators, blanks and comments between points. */
        if (text[pos] == '\n') {
            pos++;
            line++;
            line_start = pos;
            continue;
        }
        if (is_blank(text[pos]) || text[pos] == ';') {
            pos++;
            continue;
        }
        if (text[pos] == '#') {
            while (pos < len && text[pos] != '\n') pos++;
            continue;
        }
        snprintf(where, sizeof where, "point %zu (line %d, column %zu)", point + 1, line,
                 pos - line_start + 1);
        for (k = 0; k < 5; k++) {
            char num[64], *end;
            size_t n = 0;
            while (pos < len && is_blank(text[pos])) pos++;
            while (pos < len && n + 1 < sizeof num &&
                   (strchr("+-.eE", text[pos]) || (text[pos] >= '0' && text[pos] <= '9')))
                num[n++] = text[pos++];
            num[n] = 0;
            v[k] = strtod(num, &end);
            if (n == 0 || *end)
                return vrc__error(VRC_EFORMAT, "%s: %s: expected a number for %s", p->name, where,
                                  k == 0 ? "x" : k == 1 ? "red" : k == 2 ? "green" : k == 3 ? "blue"
                                                                                        : "opacity");
            while (pos < len && is_blank(text[pos])) pos++;
            if (k < 4) {
                char want = k == 0 ? ':' : ',';
                if (pos >= len || text[pos] != want)
                    return vrc__error(VRC_EFORMAT, "%s: %s: expected '%c' (points are x:r,g,b,a)",
                                      p->name, where, want);
                pos++;
            } else if (pos < len && text[pos] != ';' && text[pos] != '\n' && text[pos] != '#') {
                return vrc__error(VRC_EFORMAT, "%s: %s: expected ';' after the opacity", p->name,
                                  where);
            }
        }
        if ((rc = vrc__tfpts_color(p, v[0], v[1], v[2], v[3], where)) != VRC_OK) return rc;
        if ((rc = vrc__tfpts_alpha(p, v[0], v[4], where)) != VRC_OK) return rc;
        point++;
    }
    if (point == 0) return vrc__error(VRC_EFORMAT, "%s: no points (expected x:r,g,b,a; ...)", p->name);
    return vrc__tfpts_check_order(p);
}
