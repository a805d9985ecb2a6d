/* lib/tf_json.c - vrc's own JSON transfer functions and ParaView colour-map
 * presets, through cJSON. */
#include "tf_file_internal.h"
#include "tf_json_limits.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#if defined(VRC_HAVE_CJSON)
#include <cjson/cJSON.h>

static vrc_result bad(const vrc__tfpts *p, const char *key, const char *what)
{
    return vrc__error(VRC_EFORMAT, "%s: key \"%s\": %s", p->name, key, what);
}

/* "[[x, r, g, b], ...]" or "[[x, a], ...]" */
static vrc_result read_points(vrc__tfpts *p, const cJSON *arr, const char *key, int width)
{
    const cJSON *pt;
    int i = 0;
    vrc_result rc;
    if (!cJSON_IsArray(arr)) return bad(p, key, "must be an array of points");
    cJSON_ArrayForEach(pt, arr) {
        double v[4];
        const cJSON *num;
        int k = 0;
        char where[64];
        snprintf(where, sizeof where, "key \"%s[%d]\"", key, i);
        if (!cJSON_IsArray(pt))
            return vrc__error(VRC_EFORMAT, "%s: %s: must be an array [x, %s]", p->name, where,
                              width == 4 ? "r, g, b" : "a");
        cJSON_ArrayForEach(num, pt) {
            if (k == width || !cJSON_IsNumber(num))
                return vrc__error(VRC_EFORMAT, "%s: %s: must be %d numbers [x, %s]", p->name, where,
                                  width, width == 4 ? "r, g, b" : "a");
            v[k++] = num->valuedouble;
        }
        if (k != width)
            return vrc__error(VRC_EFORMAT, "%s: %s: must be %d numbers [x, %s]", p->name, where, width,
                              width == 4 ? "r, g, b" : "a");
        rc = width == 4 ? vrc__tfpts_color(p, v[0], v[1], v[2], v[3], where)
                        : vrc__tfpts_alpha(p, v[0], v[1], where);
        if (rc != VRC_OK) return rc;
        i++;
    }
    return VRC_OK;
}

static vrc_result parse_vrc(vrc__tfpts *p, const cJSON *root)
{
    const cJSON *item;
    int has_points = 0;
    vrc_result rc;
    if (!cJSON_IsObject(root)) return vrc__error(VRC_EFORMAT, "%s: a vrc_tf file is a JSON object", p->name);
    item = cJSON_GetObjectItemCaseSensitive(root, "vrc_tf");
    if (!item) return vrc__error(VRC_EFORMAT, "%s: no key \"vrc_tf\" (the format version)", p->name);
    if (!cJSON_IsNumber(item) || item->valuedouble != floor(item->valuedouble) || item->valuedouble < 1)
        return bad(p, "vrc_tf", "must be the format version, 1");
    if (item->valuedouble > 1)
        return vrc__error(VRC_EVERSION, "%s: key \"vrc_tf\": version %g is newer than 1", p->name,
                          item->valuedouble);
    for (item = root->child; item; item = item->next) {
        const char *k = item->string ? item->string : "";
        const cJSON *prev;
        for (prev = root->child; prev != item; prev = prev->next)
            if (prev->string && strcmp(prev->string, k) == 0) return bad(p, k, "appears twice");
        if (strcmp(k, "vrc_tf") == 0) continue;
        if (strcmp(k, "name") == 0) {
            if (!cJSON_IsString(item)) return bad(p, k, "must be a string");
        } else if (strcmp(k, "range") == 0) {
            const cJSON *a = cJSON_IsArray(item) ? item->child : NULL, *b = a ? a->next : NULL;
            if (!a || !b || b->next || !cJSON_IsNumber(a) || !cJSON_IsNumber(b) ||
                !isfinite(a->valuedouble) || !isfinite(b->valuedouble) || a->valuedouble == b->valuedouble)
                return bad(p, k, "must be [lo, hi], two different numbers");
            p->has_range = 1;
            p->range[0] = a->valuedouble;
            p->range[1] = b->valuedouble;
        } else if (strcmp(k, "color") == 0) {
            if ((rc = read_points(p, item, k, 4)) != VRC_OK) return rc;
            has_points = 1;
        } else if (strcmp(k, "opacity") == 0) {
            if ((rc = read_points(p, item, k, 2)) != VRC_OK) return rc;
            has_points = 1;
        } else {
            char what[120];
            snprintf(what, sizeof what, "unknown key (vrc_tf, range, color, opacity, name are known)");
            return bad(p, k, what);
        }
    }
    if (!has_points) return vrc__error(VRC_EFORMAT, "%s: needs \"color\" or \"opacity\" points", p->name);
    return vrc__tfpts_check_order(p);
}

/* A flat numeric array whose length is a multiple of `group`. */
static vrc_result flat_numbers(const vrc__tfpts *p, const cJSON *arr, const char *key, int group,
                               int *count)
{
    const cJSON *n;
    int i = 0;
    char what[80];
    if (!cJSON_IsArray(arr)) return bad(p, key, "must be a flat array of numbers");
    cJSON_ArrayForEach(n, arr) {
        if (!cJSON_IsNumber(n)) {
            snprintf(what, sizeof what, "element %d is not a number", i);
            return bad(p, key, what);
        }
        i++;
    }
    if (i == 0 || i % group) {
        snprintf(what, sizeof what, "has %d numbers, not a positive multiple of %d", i, group);
        return bad(p, key, what);
    }
    *count = i / group;
    return VRC_OK;
}

static vrc_result parse_paraview_preset(vrc__tfpts *p, const cJSON *preset, int index)
{
    const cJSON *rgb = cJSON_GetObjectItemCaseSensitive(preset, "RGBPoints");
    const cJSON *pts = cJSON_GetObjectItemCaseSensitive(preset, "Points");
    const cJSON *n;
    double v[4];
    int count, i, k;
    char where[96];
    vrc_result rc;

    if ((rc = flat_numbers(p, rgb, "RGBPoints", 4, &count)) != VRC_OK) return rc;
    n = rgb->child;
    for (i = 0; i < count; i++) {
        for (k = 0; k < 4; k++, n = n->next) v[k] = n->valuedouble;
        snprintf(where, sizeof where, "preset %d key \"RGBPoints\" point %d", index, i);
        if ((rc = vrc__tfpts_color(p, v[0], v[1], v[2], v[3], where)) != VRC_OK) return rc;
    }
    vrc__tfpts_range_from_points(p, 1, 0);
    if (pts) {
        if ((rc = flat_numbers(p, pts, "Points", 4, &count)) != VRC_OK) return rc;
        n = pts->child;
        for (i = 0; i < count; i++) {
            for (k = 0; k < 4; k++, n = n->next) v[k] = n->valuedouble;
            snprintf(where, sizeof where, "preset %d key \"Points\" point %d", index, i);
            if ((rc = vrc__tfpts_alpha(p, v[0], v[1], where)) != VRC_OK) return rc;
        }
    } else {
        /* A colour map alone: opacity ramps over the colour range. */
        if ((rc = vrc__tfpts_alpha(p, p->range[0], 0.0, "opacity ramp")) != VRC_OK) return rc;
        if ((rc = vrc__tfpts_alpha(p, p->range[1], 1.0, "opacity ramp")) != VRC_OK) return rc;
    }
    return vrc__tfpts_check_order(p);
}

static vrc_result parse_paraview(vrc__tfpts *p, const cJSON *root, const char *want)
{
    const cJSON *item;
    int index = 0, any = 0;
    if (cJSON_IsObject(root)) return parse_paraview_preset(p, root, 0);
    if (!cJSON_IsArray(root))
        return vrc__error(VRC_EFORMAT, "%s: a ParaView preset file is a list of presets", p->name);
    cJSON_ArrayForEach(item, root) {
        const cJSON *name;
        if (!cJSON_IsObject(item))
            return vrc__error(VRC_EFORMAT, "%s: preset %d is not an object", p->name, index);
        name = cJSON_GetObjectItemCaseSensitive(item, "Name");
        any = 1;
        if (want) {
            if (cJSON_IsString(name) && strcmp(name->valuestring, want) == 0)
                return parse_paraview_preset(p, item, index);
        } else if (cJSON_GetObjectItemCaseSensitive(item, "RGBPoints")) {
            return parse_paraview_preset(p, item, index);
        }
        index++;
    }
    if (want) return vrc__error(VRC_EINVAL, "%s: no preset named \"%s\"", p->name, want);
    return vrc__error(VRC_EFORMAT, "%s: %s", p->name,
                      any ? "no preset has RGBPoints" : "the preset list is empty");
}

vrc_result vrc__tf_parse_json(vrc__tfpts *p, const char *text, size_t len, uint32_t format,
                              const vrc_tf_load_options *opts)
{
    const char *end = NULL;
    cJSON *root;
    vrc_result rc = vrc__tf_json_prescan(p->name, text, len); /* before any allocation */
    if (rc != VRC_OK) return rc;
    root = cJSON_ParseWithLengthOpts(text, len, &end, 0);
    if (!root) {
        size_t off = end && end >= text && end <= text + len ? (size_t)(end - text) : 0;
        return vrc__error(VRC_EFORMAT, "%s: JSON syntax error at line %d", p->name, vrc__line_of(text, off));
    }
    if (end) {
        /* Only blanks may follow the value. */
        while (end < text + len && (*end == ' ' || *end == '\t' || *end == '\r' || *end == '\n')) end++;
        if (end < text + len) {
            int line = vrc__line_of(text, (size_t)(end - text));
            cJSON_Delete(root);
            return vrc__error(VRC_EFORMAT, "%s: JSON line %d: data after the end of the value", p->name, line);
        }
    }
    if (format == 0)
        format = cJSON_IsObject(root) && cJSON_GetObjectItemCaseSensitive(root, "vrc_tf")
                     ? VRC_TF_FORMAT_VRC_JSON : VRC_TF_FORMAT_PARAVIEW;
    if (format == VRC_TF_FORMAT_VRC_JSON) rc = parse_vrc(p, root);
    else rc = parse_paraview(p, root, opts ? opts->preset : NULL);
    cJSON_Delete(root);
    return rc;
}

#else

vrc_result vrc__tf_parse_json(vrc__tfpts *p, const char *text, size_t len, uint32_t format,
                              const vrc_tf_load_options *opts)
{
    (void)text;
    (void)len;
    (void)format;
    (void)opts;
    return vrc__error(VRC_EUNSUPPORTED, "%s: JSON transfer functions need cJSON, which this build lacks",
                      p->name);
}

#endif
