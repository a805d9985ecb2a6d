/* lib/volume_file.c - vrc_volume_load: options, type names and the choice
 * of reader (by extension, then by content). What the readers share is in
 * volume_read.c; the readers are volume_nrrd.c, volume_metaimage.c and
 * volume_raw.c. */
#include "volume_read.h"
#include "volume_readers.h"
#include "file_open.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- options ------------------------------------------------------------- */

vrc_result vrc_volume_load_options_init(vrc_volume_load_options *opts, uint32_t version)
{
    vrc_result rc;
    VRC__CHECK_ARG(opts != NULL, "opts");
    rc = vrc__check_version(version, VRC_VOLUME_LOAD_OPTIONS_VERSION, "vrc_volume_load_options");
    if (rc != VRC_OK) return rc;
    memset(opts, 0, sizeof *opts);
    opts->version = version;
    vrc__clear_error();
    return VRC_OK;
}

static vrc_result resolve_options(vrc__vload *lo, const vrc_volume_load_options *opts,
                                  const char *fn)
{
    int a;
    memset(lo, 0, sizeof *lo);
    lo->max_voxels = VRC_VOLUME_LOAD_DEFAULT_MAX_VOXELS;
    if (!opts) return VRC_OK;
    {
        vrc_result rc = vrc__check_version(opts->version, VRC_VOLUME_LOAD_OPTIONS_VERSION, fn);
        if (rc != VRC_OK) return rc;
    }
    if (opts->flags & ~(uint32_t)VRC_VOLUME_LOAD_AUTO_WINDOW)
        return vrc__error(VRC_EINVAL, "%s: unknown flags 0x%x", fn, (unsigned)opts->flags);
    if (opts->format > VRC_VOLUME_FORMAT_RAW)
        return vrc__error(VRC_EINVAL, "%s: unknown format %u", fn, (unsigned)opts->format);
    if (opts->raw_type > VRC_FILE_VOXEL_F64)
        return vrc__error(VRC_EINVAL, "%s: unknown raw_type %u", fn, (unsigned)opts->raw_type);
    if (opts->raw_endian > VRC_ENDIAN_BIG)
        return vrc__error(VRC_EINVAL, "%s: unknown raw_endian %u", fn, (unsigned)opts->raw_endian);
    for (a = 0; a < 3; a++) {
        if (!(opts->spacing[a] >= 0 && opts->spacing[a] < 1e30))
            return vrc__error(VRC_EINVAL, "%s: spacing[%d] = %g must be >= 0 and below 1e30", fn, a,
                              opts->spacing[a]);
        if (opts->raw_dims[a] < 0)
            return vrc__error(VRC_EINVAL, "%s: raw_dims[%d] = %d is negative", fn, a,
                              (int)opts->raw_dims[a]);
    }
    if (!isfinite(opts->window[0]) || !isfinite(opts->window[1]) ||
        (opts->window[0] == opts->window[1] && opts->window[0] != 0.0))
        return vrc__error(VRC_EINVAL, "%s: window [%g, %g] is empty or not finite", fn,
                          opts->window[0], opts->window[1]);
    lo->format = opts->format;
    lo->flags = opts->flags;
    lo->raw_type = opts->raw_type;
    lo->raw_big = opts->raw_endian == VRC_ENDIAN_BIG;
    memcpy(lo->raw_dims, opts->raw_dims, sizeof lo->raw_dims);
    lo->raw_header_bytes = opts->raw_header_bytes;
    memcpy(lo->spacing, opts->spacing, sizeof lo->spacing);
    memcpy(lo->window, opts->window, sizeof lo->window);
    if (opts->max_voxels) lo->max_voxels = opts->max_voxels;
    lo->base_dir = opts->base_dir;
    return VRC_OK;
}

/* ---- type names ---------------------------------------------------------- */

static const char *const type_names[][3] = {
    { "none", "", "" },     { "u8", "uint8", "uchar" }, { "i8", "int8", "char" },
    { "u16", "uint16", "ushort" }, { "i16", "int16", "short" }, { "u32", "uint32", "uint" },
    { "i32", "int32", "int" }, { "f32", "float", "float32" }, { "f64", "double", "float64" },
};

const char *vrc_file_voxel_type_name(uint32_t type)
{
    return type <= VRC_FILE_VOXEL_F64 ? type_names[type][0] : "none";
}

uint32_t vrc_file_voxel_type_from_name(const char *name)
{
    uint32_t t;
    int k;
    if (!name || !*name) return VRC_FILE_VOXEL_NONE;
    for (t = 1; t <= VRC_FILE_VOXEL_F64; t++)
        for (k = 0; k < 3; k++)
            if (vrc__strn_ieq(name, strlen(name), type_names[t][k])) return t;
    return VRC_FILE_VOXEL_NONE;
}

/* ---- dispatch ------------------------------------------------------------ */

static int has_ext(const char *path, const char *ext)
{
    size_t pl = strlen(path), el = strlen(ext);
    return pl > el && vrc__strn_ieq(path + pl - el, el, ext);
}

static uint32_t format_from_path(const char *path)
{
    if (has_ext(path, ".nrrd") || has_ext(path, ".nhdr")) return VRC_VOLUME_FORMAT_NRRD;
    if (has_ext(path, ".mhd") || has_ext(path, ".mha")) return VRC_VOLUME_FORMAT_METAIMAGE;
    return VRC_VOLUME_FORMAT_AUTO;
}

static uint32_t format_from_content(const unsigned char *data, size_t size, const vrc__vload *lo)
{
    if (lo->raw_type) return VRC_VOLUME_FORMAT_RAW;
    if (size >= 4 && memcmp(data, "NRRD", 4) == 0) return VRC_VOLUME_FORMAT_NRRD;
    if (vrc__looks_like_metaimage(data, size)) return VRC_VOLUME_FORMAT_METAIMAGE;
    return VRC_VOLUME_FORMAT_AUTO;
}

static vrc_result parse(vrc_volume **out, uint32_t format, const unsigned char *data,
                        size_t size, const vrc__vload *lo)
{
    switch (format) {
    case VRC_VOLUME_FORMAT_NRRD: return vrc__volume_parse_nrrd(out, data, size, lo);
    case VRC_VOLUME_FORMAT_METAIMAGE: return vrc__volume_parse_metaimage(out, data, size, lo);
    case VRC_VOLUME_FORMAT_RAW: return vrc__volume_parse_raw(out, data, size, lo);
    default:
        return vrc__error(VRC_EFORMAT,
                          "%s: not a NRRD or MetaImage file; for raw voxels give raw_type and "
                          "raw_dims", lo->name);
    }
}

static uint64_t read_limit(const vrc__vload *lo)
{
    uint64_t m;
    if (!vrc__mul_u64(lo->max_voxels, 8, &m) || !vrc__add_u64(m, VRC__HEADER_SLACK, &m) ||
        !vrc__add_u64(m, lo->raw_header_bytes, &m))
        return UINT64_MAX;
    return m;
}

vrc_result vrc_volume_load(vrc_volume **out, const char *path,
                           const vrc_volume_load_options *opts)
{
    vrc__vload lo;
    vrc_result rc;
    unsigned char *data = NULL;
    size_t size = 0;
    char *dir;
    uint32_t format;

    VRC__CHECK_ARG(out != NULL, "out");
    *out = NULL;
    VRC__CHECK_ARG(path != NULL, "path");
    vrc__load_warning_clear();
    rc = resolve_options(&lo, opts, "vrc_volume_load");
    if (rc != VRC_OK) return rc;
    lo.name = path;
    format = lo.format ? lo.format : format_from_path(path);
    if (format == VRC_VOLUME_FORMAT_AUTO && lo.raw_type) format = VRC_VOLUME_FORMAT_RAW;
    if (format == VRC_VOLUME_FORMAT_RAW) {
        /* Refuse a size mismatch before reading a possibly huge file. */
        size_t need;
        vrc__vdesc d;
        FILE *f;
        uint64_t n;
        memset(&d, 0, sizeof d);
        d.type = lo.raw_type;
        memcpy(d.dims, lo.raw_dims, sizeof d.dims);
        if (!lo.raw_type || !lo.raw_dims[0] || !lo.raw_dims[1] || !lo.raw_dims[2])
            return vrc__error(VRC_EINVAL, "%s: a raw file needs raw_type and raw_dims", path);
        rc = vrc__vdesc_bytes(&lo, &d, &need);
        if (rc == VRC_OK) rc = vrc__raw_header_fits(&lo, need);
        if (rc != VRC_OK) return rc;
        rc = vrc__file_open_read(NULL, path, &f, &n);
        if (rc != VRC_OK) return rc;
        fclose(f);
        if (n != lo.raw_header_bytes + (uint64_t)need)
            return vrc__error(VRC_EFORMAT,
                              "%s: file has %llu bytes, but %d x %d x %d %s voxels after a header "
                              "of %llu bytes need %llu",
                              path, (unsigned long long)n, (int)d.dims[0], (int)d.dims[1],
                              (int)d.dims[2], vrc_file_voxel_type_name(d.type),
                              (unsigned long long)lo.raw_header_bytes,
                              (unsigned long long)(lo.raw_header_bytes + need));
    }
    rc = vrc__read_file(path, read_limit(&lo), &data, &size);
    if (rc != VRC_OK) return rc;
    if (format == VRC_VOLUME_FORMAT_AUTO) format = format_from_content(data, size, &lo);
    dir = vrc__path_dir(path);
    if (!dir) {
        free(data);
        return vrc__error(VRC_ENOMEM, "%s: out of memory", path);
    }
    lo.base_dir = dir;
    rc = parse(out, format, data, size, &lo);
    free(dir);
    free(data);
    if (rc == VRC_OK) vrc__clear_error();
    return rc;
}

vrc_result vrc_volume_load_memory(vrc_volume **out, const void *data, size_t size,
                                  const vrc_volume_load_options *opts)
{
    vrc__vload lo;
    vrc_result rc;
    uint32_t format;

    VRC__CHECK_ARG(out != NULL, "out");
    *out = NULL;
    VRC__CHECK_ARG(data != NULL || size == 0, "data");
    vrc__load_warning_clear();
    rc = resolve_options(&lo, opts, "vrc_volume_load_memory");
    if (rc != VRC_OK) return rc;
    lo.name = "<memory>";
    if (!data) data = "";
    format = lo.format ? lo.format : format_from_content((const unsigned char *)data, size, &lo);
    rc = parse(out, format, (const unsigned char *)data, size, &lo);
    if (rc == VRC_OK) vrc__clear_error();
    return rc;
}
