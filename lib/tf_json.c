/* lib/tf_json.c - vrc's own JSON transfer functions, ParaView colour-map
 * presets and Slicer .vp.json volume properties, through cJSON. */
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
    int has_points = 0, version;
    vrc_result rc;
    if (!cJSON_IsObject(root)) return vrc__error(VRC_EFORMAT, "%s: a vrc_tf file is a JSON object", p->name);
    item = cJSON_GetObjectItemCaseSensitive(root, "vrc_tf");
    if (!item) return vrc__error(VRC_EFORMAT, "%s: no key \"vrc_tf\" (the format version)", p->name);
    if (!cJSON_IsNumber(item) || item->valuedouble != floor(item->valuedouble) || item->valuedouble < 1)
        return bad(p, "vrc_tf", "must be the format version, 1 or 2");
    if (item->valuedouble > 2)
        return vrc__error(VRC_EVERSION, "%s: key \"vrc_tf\": version %g is newer than 2", p->name,
                          item->valuedouble);
    version = (int)item->valuedouble;
    for (item = root->child; item; item = item->next) {
        const char *k = item->string ? item->string : "";
        const cJSON *prev;
        for (prev = root->child; prev != item; prev = prev->next)
            if (prev->string && strcmp(prev->string, k) == 0) return bad(p, k, "appears twice");
        if (strcmp(k, "vrc_tf") == 0) continue;
        if (strcmp(k, "name") == 0) {
            if (!cJSON_IsString(item)) return bad(p, k, "must be a string");
        } else if (strcmp(k, "domain") == 0) {
            if (version < 2) return bad(p, k, "needs \"vrc_tf\": 2 (version 1 files are relative)");
            if (cJSON_IsString(item) && strcmp(item->valuestring, "voxel") == 0) p->domain = VRC_TF_DOMAIN_VOXEL;
            else if (!cJSON_IsString(item) || strcmp(item->valuestring, "relative") != 0)
                return bad(p, k, "must be \"relative\" or \"voxel\"");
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
            snprintf(what, sizeof what, "unknown key (vrc_tf, domain, range, color, opacity, name are known)");
            return bad(p, k, what);
        }
    }
    if (!has_points) return vrc__error(VRC_EFORMAT, "%s: needs \"color\" or \"opacity\" points", p->name);
    if ((rc = vrc__tfpts_check_order(p)) != VRC_OK) return rc;
    /* voxel x without a range: the table spans the points */
    if (p->domain == VRC_TF_DOMAIN_VOXEL && !p->has_range) vrc__tfpts_range_from_points(p, 1, 1);
    return VRC_OK;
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

/* A flat ParaView array of groups of 4 as colour (x, r, g, b) or opacity
 * (x, a, midpoint, sharpness) points. */
static vrc_result paraview_points(vrc__tfpts *p, const cJSON *arr, const char *key, int index, int color)
{
    const cJSON *n;
    double v[4];
    int count, i, k;
    char where[96];
    vrc_result rc;
    if ((rc = flat_numbers(p, arr, key, 4, &count)) != VRC_OK) return rc;
    n = arr->child;
    for (i = 0; i < count; i++) {
        for (k = 0; k < 4; k++, n = n->next) v[k] = n->valuedouble;
        snprintf(where, sizeof where, "preset %d key \"%s\" point %d", index, key, i);
        rc = color ? vrc__tfpts_color(p, v[0], v[1], v[2], v[3], where) : vrc__tfpts_alpha(p, v[0], v[1], where);
        if (rc != VRC_OK) return rc;
    }
    return VRC_OK;
}

/* One preset. With "AbsoluteRange": true its x are data values and stay
 * put (a voxel domain); without it ParaView rescales the preset to the
 * data range when it applies it, each curve from its own min..max, which
 * a relative domain does over the volume's window. */
static vrc_result parse_paraview_preset(vrc__tfpts *p, const cJSON *preset, int index)
{
    const cJSON *rgb = cJSON_GetObjectItemCaseSensitive(preset, "RGBPoints");
    const cJSON *pts = cJSON_GetObjectItemCaseSensitive(preset, "Points");
    const cJSON *absolute = cJSON_GetObjectItemCaseSensitive(preset, "AbsoluteRange");
    vrc_result rc;

    if (!rgb && !pts)
        return vrc__error(VRC_EFORMAT, "%s: preset %d has neither \"RGBPoints\" nor \"Points\"", p->name, index);
    if (absolute && !cJSON_IsBool(absolute)) return bad(p, "AbsoluteRange", "must be true or false");
    if (rgb && (rc = paraview_points(p, rgb, "RGBPoints", index, 1)) != VRC_OK) return rc;
    if (pts && (rc = paraview_points(p, pts, "Points", index, 0)) != VRC_OK) return rc;
    if ((rc = vrc__tfpts_check_order(p)) != VRC_OK) return rc;
    if (cJSON_IsTrue(absolute)) {
        vrc__tfpts_range_from_points(p, 1, 1);
        p->domain = VRC_TF_DOMAIN_VOXEL;
    } else {
        vrc__tfpts_normalize(p);
    }
    if (!pts) {
        /* A colour map alone: opacity ramps over the colour range. */
        if ((rc = vrc__tfpts_alpha(p, p->range[0], 0.0, "opacity ramp")) != VRC_OK) return rc;
        if ((rc = vrc__tfpts_alpha(p, p->range[1], 1.0, "opacity ramp")) != VRC_OK) return rc;
    }
    return VRC_OK;
}

static vrc_result parse_paraview(vrc__tfpts *p, const cJSON *root, const char *want)
{
    const cJSON *item;
    int index = 0;
    vrc__names names;
    memset(&names, 0, sizeof names);
    if (cJSON_IsObject(root)) {
        /* one preset: a name must be its own */
        const cJSON *name = cJSON_GetObjectItemCaseSensitive(root, "Name");
        if (!want || (cJSON_IsString(name) && strcmp(name->valuestring, want) == 0))
            return parse_paraview_preset(p, root, 0);
        if (cJSON_IsString(name)) vrc__names_add(&names, name->valuestring);
        return vrc__tf_no_such_name(p, want, &names);
    }
    cJSON_ArrayForEach(item, root) {
        const cJSON *name;
        if (!cJSON_IsObject(item))
            return vrc__error(VRC_EFORMAT, "%s: preset %d is not an object", p->name, index);
        name = cJSON_GetObjectItemCaseSensitive(item, "Name");
        if (want) {
            if (cJSON_IsString(name) && strcmp(name->valuestring, want) == 0)
                return parse_paraview_preset(p, item, index);
            if (cJSON_IsString(name)) vrc__names_add(&names, name->valuestring);
        } else if (cJSON_GetObjectItemCaseSensitive(item, "RGBPoints") ||
                   cJSON_GetObjectItemCaseSensitive(item, "Points")) {
            return parse_paraview_preset(p, item, index);
        }
        index++;
    }
    if (want) return vrc__tf_no_such_name(p, want, &names);
    return vrc__error(VRC_EFORMAT, "%s: %s", p->name,
                      index ? "no preset has RGBPoints or Points" : "the preset list is empty");
}

/* ---- Slicer .vp.json: {"volumeProperties": [{"components": [{...}]}]} ---- */

/* A Slicer function object {"points": [{"x": .., "y": ..} or {"x": ..,
 * "color": [r, g, b]}, ...]}; `color` 1: the colour function, 2: the
 * gradient opacity (x, y), 0: the scalar opacity. */
static vrc_result slicer_json_function(vrc__tfpts *p, const cJSON *fn, const char *key, int color)
{
    const cJSON *pts = cJSON_IsObject(fn) ? cJSON_GetObjectItemCaseSensitive(fn, "points") : NULL, *pt;
    int i = 0;
    vrc_result rc;
    if (!cJSON_IsArray(pts)) return bad(p, key, "must be an object with a \"points\" array");
    cJSON_ArrayForEach(pt, pts) {
        const cJSON *x = cJSON_GetObjectItemCaseSensitive(pt, "x");
        const cJSON *y = cJSON_GetObjectItemCaseSensitive(pt, color == 1 ? "color" : "y");
        char where[96];
        snprintf(where, sizeof where, "key \"%s\" point %d", key, i++);
        if (!cJSON_IsNumber(x))
            return vrc__error(VRC_EFORMAT, "%s: %s: needs a number \"x\"", p->name, where);
        if (color == 1) {
            const cJSON *r = cJSON_IsArray(y) ? y->child : NULL, *g = r ? r->next : NULL, *b = g ? g->next : NULL;
            if (!b || b->next || !cJSON_IsNumber(r) || !cJSON_IsNumber(g) || !cJSON_IsNumber(b))
                return vrc__error(VRC_EFORMAT, "%s: %s: needs \"color\": [r, g, b]", p->name, where);
            rc = vrc__tfpts_color(p, x->valuedouble, r->valuedouble, g->valuedouble, b->valuedouble, where);
        } else {
            if (!cJSON_IsNumber(y)) return vrc__error(VRC_EFORMAT, "%s: %s: needs a number \"y\"", p->name, where);
            rc = color == 2 ? vrc__tfpts_gradient(p, x->valuedouble, y->valuedouble, where)
                            : vrc__tfpts_alpha(p, x->valuedouble, y->valuedouble, where);
        }
        if (rc != VRC_OK) return rc;
    }
    return VRC_OK;
}

/* Volume property `index`: the first component's scalar opacity, colour
 * (x in voxel values, as Slicer reads them) and gradient opacity (the TF
 * carries it, vrc/gradient.h); lighting and further components have no
 * place in a vrc TF. */
static vrc_result parse_slicer_property(vrc__tfpts *p, const cJSON *vp, int index)
{
    const cJSON *comps = cJSON_GetObjectItemCaseSensitive(vp, "components"), *c, *fn;
    vrc_result rc;
    c = cJSON_IsArray(comps) ? comps->child : NULL;
    if (!cJSON_IsObject(c))
        return vrc__error(VRC_EFORMAT, "%s: volume property %d: key \"components\" must hold at least one "
                          "component object", p->name, index);
    if ((fn = cJSON_GetObjectItemCaseSensitive(c, "scalarOpacity")) != NULL &&
        (rc = slicer_json_function(p, fn, "scalarOpacity", 0)) != VRC_OK)
        return rc;
    if ((fn = cJSON_GetObjectItemCaseSensitive(c, "rgbTransferFunction")) != NULL &&
        (rc = slicer_json_function(p, fn, "rgbTransferFunction", 1)) != VRC_OK)
        return rc;
    if ((fn = cJSON_GetObjectItemCaseSensitive(c, "gradientOpacity")) != NULL &&
        (rc = slicer_json_function(p, fn, "gradientOpacity", 2)) != VRC_OK)
        return rc;
    if (p->n_alpha == 0 && p->n_color == 0)
        return vrc__error(VRC_EFORMAT, "%s: volume property %d has no scalarOpacity or rgbTransferFunction points",
                          p->name, index);
    vrc__tfpts_sort(p); /* VTK keeps its points sorted by x */
    vrc__tfpts_range_from_points(p, 1, 1);
    p->domain = VRC_TF_DOMAIN_VOXEL;
    return VRC_OK;
}

static vrc_result parse_slicer_json(vrc__tfpts *p, const cJSON *root, const char *want)
{
    const cJSON *props = cJSON_GetObjectItemCaseSensitive(root, "volumeProperties"), *vp;
    int index = 0;
    vrc__names names;
    if (!cJSON_IsArray(props) || !props->child) return bad(p, "volumeProperties", "must be a non-empty array");
    memset(&names, 0, sizeof names);
    cJSON_ArrayForEach(vp, props) {
        const cJSON *name = cJSON_GetObjectItemCaseSensitive(vp, "name");
        if (!cJSON_IsObject(vp))
            return vrc__error(VRC_EFORMAT, "%s: volume property %d is not an object", p->name, index);
        if (!want) return parse_slicer_property(p, vp, index);
        if (cJSON_IsString(name)) {
            if (strcmp(name->valuestring, want) == 0) return parse_slicer_property(p, vp, index);
            vrc__names_add(&names, name->valuestring);
        }
        index++;
    }
    return vrc__tf_no_such_name(p, want, &names);
}

/* Which JSON format the keys say, or 0. */
static uint32_t json_kind(const cJSON *root)
{
    if (cJSON_IsObject(root)) {
        if (cJSON_GetObjectItemCaseSensitive(root, "vrc_tf")) return VRC_TF_FORMAT_VRC_JSON;
        if (cJSON_GetObjectItemCaseSensitive(root, "volumeProperties")) return VRC_TF_FORMAT_SLICER_JSON;
        if (cJSON_GetObjectItemCaseSensitive(root, "RGBPoints") || cJSON_GetObjectItemCaseSensitive(root, "Points"))
            return VRC_TF_FORMAT_PARAVIEW;
        return 0;
    }
    return cJSON_IsArray(root) ? VRC_TF_FORMAT_PARAVIEW : 0;
}

vrc_result vrc__tf_parse_json(vrc__tfpts *p, const char *text, size_t len, uint32_t format,
                              const char *name)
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
    if (format == 0) format = json_kind(root);
    if (format == VRC_TF_FORMAT_VRC_JSON) rc = name ? vrc__tf_no_names(p, name, "vrc JSON file") : parse_vrc(p, root);
    else if (format == VRC_TF_FORMAT_SLICER_JSON) rc = parse_slicer_json(p, root, name);
    else if (format == VRC_TF_FORMAT_PARAVIEW) rc = parse_paraview(p, root, name);
    else
        rc = vrc__error(VRC_EFORMAT, "%s: JSON, but not a transfer function vrc knows (tried: vrc JSON, an object "
                        "with \"vrc_tf\"; Slicer .vp.json, an object with \"volumeProperties\"; ParaView "
                        "presets, a list of presets or an object with \"RGBPoints\" or \"Points\")", p->name);
    cJSON_Delete(root);
    return rc;
}

#else

vrc_result vrc__tf_parse_json(vrc__tfpts *p, const char *text, size_t len, uint32_t format,
                              const char *name)
{
    (void)text;
    (void)len;
    (void)format;
    (void)name;
    return vrc__error(VRC_EUNSUPPORTED, "%s: JSON transfer functions need cJSON, which this build lacks",
                      p->name);
}

#endif
