/* lib/tf_file.c - vrc_tf_load and vrc_tf_parse: options, detection and
 * the dispatch to the readers (tf_text.c, tf_slicer.c, tf_json.c,
 * tf_xml.c), which fill control points (tf_points.c). */
#include "tf_file_internal.h"
#include "file_open.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* ---- options ------------------------------------------------------------- */

vrc_result vrc_tf_load_options_init(vrc_tf_load_options *opts, uint32_t version)
{
    vrc_result rc;
    VRC__CHECK_ARG(opts != NULL, "opts");
    rc = vrc__check_version(version, VRC_TF_LOAD_OPTIONS_VERSION, "vrc_tf_load_options");
    if (rc != VRC_OK) return rc;
    memset(opts, 0, sizeof *opts);
    opts->version = version;
    vrc__clear_error();
    return VRC_OK;
}

static vrc_result check_options(const vrc_tf_load_options *opts, const char *fn)
{
    vrc_result rc;
    if (!opts) return VRC_OK;
    rc = vrc__check_version(opts->version, VRC_TF_LOAD_OPTIONS_VERSION, fn);
    if (rc != VRC_OK) return rc;
    if (opts->flags) return vrc__error(VRC_EINVAL, "%s: unknown flags 0x%x", fn, (unsigned)opts->flags);
    if (opts->format > VRC_TF_FORMAT_LAST)
        return vrc__error(VRC_EINVAL, "%s: unknown format %u", fn, (unsigned)opts->format);
    if (opts->entries == 1 || opts->entries > VRC_TF_MAX_ENTRIES)
        return vrc__error(VRC_EINVAL, "%s: entries %u (need 2..%d, or 0)", fn,
                          (unsigned)opts->entries, VRC_TF_MAX_ENTRIES);
    if (!isfinite(opts->range[0]) || !isfinite(opts->range[1]) ||
        (opts->range[0] == opts->range[1] && opts->range[0] != 0.0))
        return vrc__error(VRC_EINVAL, "%s: range [%g, %g] is empty or not finite", fn, opts->range[0],
                          opts->range[1]);
    return VRC_OK;
}

/* ---- detection and entry points ----------------------------------------- */


static int has_ext(const char *path, const char *ext)
{
    size_t pl = strlen(path), el = strlen(ext), i;
    if (pl <= el) return 0;
    for (i = 0; i < el; i++) {
        char c = path[pl - el + i];
        if (c >= 'A' && c <= 'Z') c = (char)(c - 'A' + 'a');
        if (c != ext[i]) return 0;
    }
    return 1;
}

static uint32_t detect(const char *text, size_t len)
{
    size_t i = 0;
    if (len >= 3 && (unsigned char)text[0] == 0xEF && (unsigned char)text[1] == 0xBB &&
        (unsigned char)text[2] == 0xBF)
        i = 3;
    while (i < len && strchr(" \t\r\n", text[i]) && text[i]) i++;
    if (i == len) return VRC_TF_FORMAT_AUTO;
    if (text[i] == '{' || text[i] == '[') return VRC_TF_FORMAT_VRC_JSON; /* or ParaView */
    if (text[i] == '<') return VRC_TF_FORMAT_VOREEN;                      /* or Inviwo */
    if (memchr(text + i, ':', len - i)) return VRC_TF_FORMAT_TEXT;
    if ((text[i] >= '0' && text[i] <= '9') || text[i] == '-' || text[i] == '+' || text[i] == '.')
        return VRC_TF_FORMAT_SLICER;
    if (text[i] == '#') return VRC_TF_FORMAT_TEXT;
    return VRC_TF_FORMAT_AUTO;
}

static vrc_result parse_any(vrc_tf **out, const char *name, const char *text, size_t len,
                            uint32_t format, const vrc_tf_load_options *opts)
{
    vrc__tfpts p;
    vrc_result rc;
    uint32_t fmt = format;
    const char *want = opts && opts->preset && opts->preset[0] ? opts->preset : NULL;
    if (len > VRC_TF_MAX_FILE_BYTES)
        return vrc__error(VRC_ELIMIT, "%s: %zu bytes exceed the limit of %u", name, len,
                          (unsigned)VRC_TF_MAX_FILE_BYTES);
    vrc__tfpts_init(&p, name);
    if (fmt == VRC_TF_FORMAT_AUTO) fmt = detect(text, len);
    switch (fmt) {
    case VRC_TF_FORMAT_TEXT:
        rc = want ? vrc__tf_no_names(&p, want, "text-form TF") : vrc__tf_parse_text(&p, text, len);
        break;
    case VRC_TF_FORMAT_SLICER:
        rc = want ? vrc__tf_no_names(&p, want, "Slicer .vp file") : vrc__tf_parse_slicer(&p, text, len);
        break;
    case VRC_TF_FORMAT_VRC_JSON:
    case VRC_TF_FORMAT_PARAVIEW:
        /* Detection cannot tell the two JSON forms apart: AUTO lets the
         * JSON reader decide by the keys. */
    case VRC_TF_FORMAT_SLICER_JSON:
        rc = vrc__tf_parse_json(&p, text, len, format == VRC_TF_FORMAT_AUTO ? 0 : fmt, want);
        break;
    case VRC_TF_FORMAT_VOREEN:
    case VRC_TF_FORMAT_INVIWO:
    case VRC_TF_FORMAT_SLICER_PRESETS:
        rc = vrc__tf_parse_xml(&p, text, len, format == VRC_TF_FORMAT_AUTO ? 0 : fmt, want);
        break;
    default:
        rc = vrc__error(VRC_EFORMAT, "%s: not a transfer function in a known format (tried: JSON and XML by "
                        "their first character, the text form 'x:r,g,b,a; ...' by a ':', a Slicer .vp by "
                        "a leading number)", name);
        break;
    }
    if (rc == VRC_OK) rc = vrc__tfpts_build(out, &p, opts ? opts->entries : 0, opts ? opts->range : NULL);
    vrc__tfpts_free(&p);
    if (rc == VRC_OK) vrc__clear_error();
    return rc;
}

vrc_result vrc_tf_parse(vrc_tf **out, const char *text, size_t len, uint32_t format,
                        const vrc_tf_load_options *opts)
{
    vrc_result rc;
    VRC__CHECK_ARG(out != NULL, "out");
    *out = NULL;
    VRC__CHECK_ARG(text != NULL || len == 0, "text");
    if ((rc = check_options(opts, "vrc_tf_parse")) != VRC_OK) return rc;
    if (format > VRC_TF_FORMAT_LAST)
        return vrc__error(VRC_EINVAL, "vrc_tf_parse: unknown format %u", (unsigned)format);
    return parse_any(out, "<text>", text ? text : "", len, format, opts);
}

vrc_result vrc_tf_load(vrc_tf **out, const char *path, const vrc_tf_load_options *opts)
{
    FILE *f;
    uint64_t fsize;
    char *buf;
    size_t got = 0;
    uint32_t format;
    vrc_result rc;

    VRC__CHECK_ARG(out != NULL, "out");
    *out = NULL;
    VRC__CHECK_ARG(path != NULL, "path");
    if ((rc = check_options(opts, "vrc_tf_load")) != VRC_OK) return rc;
    format = opts ? opts->format : 0;
    if (format == VRC_TF_FORMAT_AUTO) {
        if (has_ext(path, ".vp.json")) format = VRC_TF_FORMAT_SLICER_JSON;
        else if (has_ext(path, ".vp")) format = VRC_TF_FORMAT_SLICER;
        else if (has_ext(path, ".tfi")) format = VRC_TF_FORMAT_VOREEN;
        else if (has_ext(path, ".itf")) format = VRC_TF_FORMAT_INVIWO;
    }
    if ((rc = vrc__file_open_read(NULL, path, &f, &fsize)) != VRC_OK) return rc;
    if (fsize > VRC_TF_MAX_FILE_BYTES) {
        fclose(f);
        return vrc__error(VRC_ELIMIT, "%s: %llu bytes exceed the limit of %u", path,
                          (unsigned long long)fsize, (unsigned)VRC_TF_MAX_FILE_BYTES);
    }
    buf = (char *)vrc__malloc((size_t)fsize + 1);
    if (!buf) {
        fclose(f);
        return vrc__error(VRC_ENOMEM, "%s: out of memory", path);
    }
    while (got < (size_t)fsize) {
        size_t r = fread(buf + got, 1, (size_t)fsize - got, f);
        if (r == 0) break;
        got += r;
    }
    if (got != (size_t)fsize || ferror(f)) {
        fclose(f);
        free(buf);
        return vrc__error(VRC_EIO, "%s: read error", path);
    }
    fclose(f);
    buf[got] = 0;
    rc = parse_any(out, path, buf, got, format, opts);
    free(buf);
    return rc;
}
