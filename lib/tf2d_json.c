/* lib/tf2d_json.c - vrc's 2D TF JSON (doc/tf-formats.md), through cJSON:
 *     {"vrc_tf2d": 1, "domain": "voxel", "density_range": [-1024, 3071],
 *      "magnitude_max": 400, "bins": [256, 64],
 *      "widgets": [{"type": "triangle", "density": [300, 150],
 *                   "magnitude": [20, 400], "color": [1, 1, 0.9],
 *                   "opacity": 0.8, "falloff": 0.5}]} */
#include "gradient_classify.h"
#include "file_open.h"
#include "tf_json_limits.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#if defined(VRC_HAVE_CJSON)
#include <cjson/cJSON.h>

#define BAD(...) vrc__error(VRC_EFORMAT, __VA_ARGS__)

/* An array of exactly n numbers. */
static vrc_result numbers(const char *name, const cJSON *arr, const char *key, double *v, int n)
{
    const cJSON *num;
    int k = 0;
    if (!cJSON_IsArray(arr)) return BAD("%s: key \"%s\": must be an array of %d numbers", name, key, n);
    cJSON_ArrayForEach(num, arr) {
        if (k == n || !cJSON_IsNumber(num)) return BAD("%s: key \"%s\": must be %d numbers", name, key, n);
        v[k++] = num->valuedouble;
    }
    if (k != n) return BAD("%s: key \"%s\": must be %d numbers", name, key, n);
    return VRC_OK;
}

static vrc_result number(const char *name, const cJSON *item, const char *key, double *v)
{
    if (!cJSON_IsNumber(item)) return BAD("%s: key \"%s\": must be a number", name, key);
    *v = item->valuedouble;
    return VRC_OK;
}

static vrc_result read_widget(const char *name, const cJSON *obj, int index, vrc_tf2d_widget *w)
{
    const cJSON *item;
    char key[64];
    double v[3];
    int have = 0;
    vrc_result rc;
    memset(w, 0, sizeof *w);
    w->rgba[0] = w->rgba[1] = w->rgba[2] = w->rgba[3] = 1.0f;
    w->falloff = 0.5f;
    if (!cJSON_IsObject(obj)) return BAD("%s: key \"widgets[%d]\": must be an object", name, index);
    cJSON_ArrayForEach(item, obj) {
        const char *k = item->string;
        snprintf(key, sizeof key, "widgets[%d].%s", index, k);
        if (strcmp(k, "type") == 0) {
            if (!cJSON_IsString(item)) return BAD("%s: key \"%s\": must be \"rectangle\" or \"triangle\"", name, key);
            if (strcmp(item->valuestring, "rectangle") == 0) w->kind = VRC_TF2D_RECTANGLE;
            else if (strcmp(item->valuestring, "triangle") == 0) w->kind = VRC_TF2D_TRIANGLE;
            else return BAD("%s: key \"%s\": must be \"rectangle\" or \"triangle\"", name, key);
        } else if (strcmp(k, "density") == 0) {
            if ((rc = numbers(name, item, key, w->density, 2)) != VRC_OK) return rc;
            have |= 1;
        } else if (strcmp(k, "magnitude") == 0) {
            if ((rc = numbers(name, item, key, w->magnitude, 2)) != VRC_OK) return rc;
            have |= 2;
        } else if (strcmp(k, "color") == 0) {
            if ((rc = numbers(name, item, key, v, 3)) != VRC_OK) return rc;
            w->rgba[0] = (float)v[0];
            w->rgba[1] = (float)v[1];
            w->rgba[2] = (float)v[2];
        } else if (strcmp(k, "opacity") == 0) {
            if ((rc = number(name, item, key, v)) != VRC_OK) return rc;
            w->rgba[3] = (float)v[0];
        } else if (strcmp(k, "falloff") == 0) {
            if ((rc = number(name, item, key, v)) != VRC_OK) return rc;
            w->falloff = (float)v[0];
        } else {
            return BAD("%s: unknown key \"%s\"", name, key);
        }
    }
    if (!w->kind) return BAD("%s: key \"widgets[%d]\": no \"type\"", name, index);
    if (have != 3) return BAD("%s: key \"widgets[%d]\": needs \"density\" and \"magnitude\"", name, index);
    return VRC_OK;
}

static vrc_result parse_root(vrc_tf2d **out, const char *name, const cJSON *root)
{
    vrc_tf2d_widget widgets[VRC_TF2D_MAX_WIDGETS];
    vrc_tf2d_axes axes;
    const cJSON *item, *list = NULL;
    int n = 0, version = 0;
    double v[2];
    vrc_result rc;
    memset(&axes, 0, sizeof axes);
    if (!cJSON_IsObject(root)) return BAD("%s: a vrc_tf2d file is a JSON object", name);
    cJSON_ArrayForEach(item, root) {
        const char *k = item->string;
        if (strcmp(k, "vrc_tf2d") == 0) {
            if (!cJSON_IsNumber(item) || item->valuedouble != floor(item->valuedouble) || item->valuedouble < 1)
                return BAD("%s: key \"vrc_tf2d\": must be the format version, 1", name);
            if (item->valuedouble > 1)
                return vrc__error(VRC_EVERSION, "%s: vrc_tf2d version %g is newer than this vrc reads (1)", name,
                                  item->valuedouble);
            version = 1;
        } else if (strcmp(k, "domain") == 0) {
            if (cJSON_IsString(item) && strcmp(item->valuestring, "relative") == 0) axes.domain = VRC_TF_DOMAIN_RELATIVE;
            else if (cJSON_IsString(item) && strcmp(item->valuestring, "voxel") == 0) axes.domain = VRC_TF_DOMAIN_VOXEL;
            else return BAD("%s: key \"domain\": must be \"relative\" or \"voxel\"", name);
        } else if (strcmp(k, "density_range") == 0) {
            if ((rc = numbers(name, item, k, axes.density_range, 2)) != VRC_OK) return rc;
        } else if (strcmp(k, "magnitude_max") == 0) {
            if ((rc = number(name, item, k, &axes.magnitude_max)) != VRC_OK) return rc;
        } else if (strcmp(k, "bins") == 0) {
            if ((rc = numbers(name, item, k, v, 2)) != VRC_OK) return rc;
            if (!(v[0] >= 2 && v[0] <= 4096 && v[1] >= 2 && v[1] <= 256) || v[0] != floor(v[0]) || v[1] != floor(v[1]))
                return BAD("%s: key \"bins\": [density, magnitude] bins, 2..4096 and 2..256", name);
            axes.density_bins = (uint32_t)v[0];
            axes.magnitude_bins = (uint32_t)v[1];
        } else if (strcmp(k, "widgets") == 0) {
            list = item;
        } else if (strcmp(k, "name") == 0) {
            if (!cJSON_IsString(item)) return BAD("%s: key \"name\": must be a string", name);
        } else {
            return BAD("%s: unknown key \"%s\"", name, k);
        }
    }
    if (!version) return BAD("%s: no key \"vrc_tf2d\" (the format version)", name);
    if (!list || !cJSON_IsArray(list)) return BAD("%s: key \"widgets\": needs an array of widgets", name);
    cJSON_ArrayForEach(item, list) {
        if (n == VRC_TF2D_MAX_WIDGETS)
            return vrc__error(VRC_ELIMIT, "%s: more than %d widgets", name, VRC_TF2D_MAX_WIDGETS);
        if ((rc = read_widget(name, item, n, &widgets[n])) != VRC_OK) return rc;
        n++;
    }
    rc = vrc_tf2d_from_widgets(out, &axes, widgets, (size_t)n);
    if (rc == VRC_EINVAL) /* values out of range are the file's fault */
        rc = vrc__error(VRC_EFORMAT, "%s: %s", name, vrc_error_message());
    return rc;
}

static vrc_result parse_named(vrc_tf2d **out, const char *name, const char *text, size_t len)
{
    const char *end = NULL;
    cJSON *root;
    vrc_result rc = vrc__tf_json_prescan(name, text, len); /* before any allocation */
    if (rc != VRC_OK) return rc;
    root = cJSON_ParseWithLengthOpts(text, len, &end, 0);
    if (!root) return BAD("%s: JSON syntax error", name);
    while (end && end < text + len && (*end == ' ' || *end == '\t' || *end == '\r' || *end == '\n')) end++;
    if (end && end < text + len) rc = BAD("%s: data after the end of the JSON value", name);
    else rc = parse_root(out, name, root);
    cJSON_Delete(root);
    return rc;
}

#else

static vrc_result parse_named(vrc_tf2d **out, const char *name, const char *text, size_t len)
{
    (void)out;
    (void)text;
    (void)len;
    return vrc__error(VRC_EUNSUPPORTED, "%s: 2D TF JSON needs cJSON, which this build lacks", name);
}

#endif

vrc_result vrc_tf2d_parse(vrc_tf2d **out, const char *text, size_t len)
{
    vrc_result rc;
    VRC__CHECK_ARG(out != NULL, "out");
    *out = NULL;
    VRC__CHECK_ARG(text != NULL || len == 0, "text");
    if (len > VRC_TF_MAX_FILE_BYTES)
        return vrc__error(VRC_ELIMIT, "<text>: %zu bytes exceed the limit of %u", len, (unsigned)VRC_TF_MAX_FILE_BYTES);
    rc = parse_named(out, "<text>", text ? text : "", len);
    if (rc == VRC_OK) vrc__clear_error();
    return rc;
}

vrc_result vrc_tf2d_load(vrc_tf2d **out, const char *path)
{
    FILE *f;
    uint64_t size;
    char *buf;
    size_t got;
    vrc_result rc;
    VRC__CHECK_ARG(out != NULL, "out");
    *out = NULL;
    VRC__CHECK_ARG(path != NULL, "path");
    if ((rc = vrc__file_open_read("vrc_tf2d_load", path, &f, &size)) != VRC_OK) return rc;
    if (size > VRC_TF_MAX_FILE_BYTES) {
        fclose(f);
        return vrc__error(VRC_ELIMIT, "%s: %llu bytes exceed the limit of %u", path, (unsigned long long)size,
                          (unsigned)VRC_TF_MAX_FILE_BYTES);
    }
    buf = (char *)vrc__malloc((size_t)size + 1);
    if (!buf) {
        fclose(f);
        return vrc__error(VRC_ENOMEM, "%s: out of memory", path);
    }
    got = fread(buf, 1, (size_t)size, f);
    fclose(f);
    if (got != (size_t)size) {
        free(buf);
        return vrc__error(VRC_EIO, "%s: read error", path);
    }
    rc = parse_named(out, path, buf, got);
    free(buf);
    if (rc == VRC_OK) vrc__clear_error();
    return rc;
}
