/* lib/tf_slicer.c - 3D Slicer volume property (.vp) files: six shading
 * numbers, then scalar opacity, gradient opacity and colour functions,
 * each "count v1 v2 ..." with x in voxel values (the gradient opacity's x
 * in voxel values per world unit, as VTK's; the TF carries it,
 * vrc/gradient.h); and one such function from an attribute of presets.xml. */
#include "tf_file_internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct tokens {
    const vrc__tfpts *p;
    const char *text;
    size_t len, pos;
    int line;
    const char *attr; /* presets.xml: the attribute read ("XML line 3, ..."); NULL: a .vp file */
    char at[128];     /* where() */
} tokens;

/* Where the reader is, for messages: "Slicer .vp line 4" or the attribute. */
static const char *where(tokens *t)
{
    if (t->attr) return t->attr;
    snprintf(t->at, sizeof t->at, "Slicer .vp line %d", t->line);
    return t->at;
}

/* The next number; 0 at the end of the text. */
static vrc_result next_number(tokens *t, double *v, const char *what, int *eof)
{
    char num[64], *end;
    size_t n = 0;
    *eof = 0;
    while (t->pos < t->len) {
        char c = t->text[t->pos];
        if (c == '\n') t->line++;
        else if (c != ' ' && c != '\t' && c != '\r') break;
        t->pos++;
    }
    if (t->pos == t->len) {
        *eof = 1;
        return vrc__error(VRC_EFORMAT, "%s: %s: the %s ends before %s", t->p->name, where(t),
                          t->attr ? "attribute" : "file", what);
    }
    while (t->pos < t->len && n + 1 < sizeof num) {
        char c = t->text[t->pos];
        if (c == ' ' || c == '\t' || c == '\r' || c == '\n') break;
        num[n++] = c;
        t->pos++;
    }
    num[n] = 0;
    *v = strtod(num, &end);
    /* all n bytes: strtod stops early at a NUL byte in the token */
    if (end != num + n || !isfinite(*v) || (t->pos < t->len && n + 1 == sizeof num))
        return vrc__error(VRC_EFORMAT, "%s: %s: expected a number for %s, got '%.20s'", t->p->name, where(t),
                          what, num);
    return VRC_OK;
}

/* One function: a count, then count numbers in groups of `group`. */
static vrc_result read_function(tokens *t, vrc__tfpts *p, int which, const char *what, int group)
{
    double count, v[4];
    size_t n, i;
    int eof, k;
    char at[192];
    vrc_result rc = next_number(t, &count, what, &eof);
    if (rc != VRC_OK) return rc;
    if (count != floor(count) || count < 0 || fmod(count, group) != 0)
        return vrc__error(VRC_EFORMAT, "%s: %s: %s count %g is not a multiple of %d", p->name, where(t), what,
                          count, group);
    if (count / group > VRC_TF_MAX_POINTS)
        return vrc__error(VRC_ELIMIT, "%s: %s: %s has more than %d points", p->name, where(t), what,
                          VRC_TF_MAX_POINTS);
    n = (size_t)count / (size_t)group;
    for (i = 0; i < n; i++) {
        snprintf(at, sizeof at, "%s, %s point %zu", where(t), what, i + 1);
        for (k = 0; k < group; k++)
            if ((rc = next_number(t, &v[k], what, &eof)) != VRC_OK) return rc;
        if (which == 0) rc = vrc__tfpts_alpha(p, v[0], v[1], at);
        else if (which == 2) rc = vrc__tfpts_color(p, v[0], v[1], v[2], v[3], at);
        else rc = vrc__tfpts_gradient(p, v[0], v[1], at);
        if (rc != VRC_OK) return rc;
    }
    return VRC_OK;
}

vrc_result vrc__tf_parse_slicer(vrc__tfpts *p, const char *text, size_t len)
{
    static const char *const header[6] = {
        "the interpolation type", "the shading flag", "the diffuse term", "the ambient term",
        "the specular term", "the specular power",
    };
    tokens t;
    double v;
    int i, eof;
    vrc_result rc;

    t.p = p;
    t.text = text;
    t.len = len;
    t.pos = 0;
    t.line = 1;
    t.attr = NULL;
    for (i = 0; i < 6; i++)
        if ((rc = next_number(&t, &v, header[i], &eof)) != VRC_OK) return rc;
    if ((rc = read_function(&t, p, 0, "scalar opacity", 2)) != VRC_OK) return rc;
    if ((rc = read_function(&t, p, 1, "gradient opacity", 2)) != VRC_OK) return rc;
    if ((rc = read_function(&t, p, 2, "colour", 4)) != VRC_OK) return rc;
    rc = next_number(&t, &v, "", &eof);
    if (!eof)
        return vrc__error(VRC_EFORMAT, "%s: Slicer .vp line %d: unexpected data after the colour function",
                          p->name, t.line);
    if (p->n_alpha == 0 && p->n_color == 0)
        return vrc__error(VRC_EFORMAT, "%s: Slicer .vp has no scalar opacity or colour points", p->name);
    if ((rc = vrc__tfpts_check_order(p)) != VRC_OK) return rc;
    vrc__tfpts_range_from_points(p, 1, 1);
    p->domain = VRC_TF_DOMAIN_VOXEL; /* Slicer's x are the voxels' own values */
    return VRC_OK;
}

vrc_result vrc__tf_slicer_function(vrc__tfpts *p, const char *text, int which, const char *what)
{
    tokens t;
    double v;
    int eof;
    vrc_result rc;
    t.p = p;
    t.text = text;
    t.len = strlen(text);
    t.pos = 0;
    t.line = 1;
    t.attr = what;
    if ((rc = read_function(&t, p, which, which == 0 ? "scalar opacity" : which == 2 ? "colour" : "gradient opacity",
                            which == 2 ? 4 : 2)) != VRC_OK)
        return rc;
    rc = next_number(&t, &v, "", &eof);
    if (!eof) return vrc__error(VRC_EFORMAT, "%s: %s: more numbers than its count says", p->name, what);
    return VRC_OK;
}
