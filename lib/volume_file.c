/* lib/volume_file.c - vrc_volume_load: options, format dispatch, files,
 * decompression and voxel conversion shared by the volume readers. */
#include "volume_file_internal.h"
#include "file_open.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#if defined(VRC_HAVE_ZLIB)
#  include <zlib.h>
#endif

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
    if (opts->flags != 0)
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

size_t vrc__file_voxel_size(uint32_t type)
{
    switch (type) {
    case VRC_FILE_VOXEL_U8: case VRC_FILE_VOXEL_I8: return 1;
    case VRC_FILE_VOXEL_U16: case VRC_FILE_VOXEL_I16: return 2;
    case VRC_FILE_VOXEL_U32: case VRC_FILE_VOXEL_I32: case VRC_FILE_VOXEL_F32: return 4;
    case VRC_FILE_VOXEL_F64: return 8;
    default: return 0;
    }
}

static const char *const type_names[][3] = {
    { "none", "", "" },     { "u8", "uint8", "uchar" }, { "i8", "int8", "char" },
    { "u16", "uint16", "ushort" }, { "i16", "int16", "short" }, { "u32", "uint32", "uint" },
    { "i32", "int32", "int" }, { "f32", "float", "float32" }, { "f64", "double", "float64" },
};

const char *vrc_file_voxel_type_name(uint32_t type)
{
    return type <= VRC_FILE_VOXEL_F64 ? type_names[type][0] : "none";
}

int vrc__strn_ieq(const char *s, size_t n, const char *lit)
{
    size_t i;
    for (i = 0; i < n; i++) {
        int a = (unsigned char)s[i], b = (unsigned char)lit[i];
        if (b == 0) return 0;
        if (a >= 'A' && a <= 'Z') a += 'a' - 'A';
        if (b >= 'A' && b <= 'Z') b += 'a' - 'A';
        if (a != b) return 0;
    }
    return lit[n] == 0;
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

/* ---- files and paths ----------------------------------------------------- */

vrc_result vrc__read_file(const char *path, uint64_t max_bytes, unsigned char **data,
                          size_t *size)
{
    FILE *f;
    uint64_t n;
    size_t got = 0;
    unsigned char *buf;
    vrc_result rc;

    *data = NULL;
    *size = 0;
    rc = vrc__file_open_read(NULL, path, &f, &n);
    if (rc != VRC_OK) return rc;
    if (n > max_bytes || n > (uint64_t)((size_t)-1 / 2))
        rc = vrc__error(VRC_ELIMIT, "%s: file of %llu bytes exceeds the limit of %llu bytes", path,
                        (unsigned long long)n, (unsigned long long)max_bytes);
    if (rc != VRC_OK) {
        fclose(f);
        return rc;
    }
    buf = (unsigned char *)vrc__malloc((size_t)n + 1);
    if (!buf) {
        fclose(f);
        return vrc__error(VRC_ENOMEM, "%s: out of memory reading %llu bytes", path,
                          (unsigned long long)n);
    }
    while (got < (size_t)n) {
        size_t r = fread(buf + got, 1, (size_t)n - got, f);
        if (r == 0) break;
        got += r;
    }
    if (got != (size_t)n || ferror(f)) {
        free(buf);
        fclose(f);
        return vrc__error(VRC_EIO, "%s: cannot read the whole file (it shrank, or a read error)", path);
    }
    fclose(f);
    buf[n] = 0; /* a terminator for the header parsers' convenience */
    *data = buf;
    *size = (size_t)n;
    return VRC_OK;
}

char *vrc__path_join(const char *dir, const char *name)
{
    size_t dl = dir ? strlen(dir) : 0, nl = strlen(name);
    char *p;
    if (name[0] == '/' || dl == 0) dl = 0;
    p = (char *)vrc__malloc(dl + nl + 2);
    if (!p) return NULL;
    if (dl) {
        memcpy(p, dir, dl);
        if (p[dl - 1] != '/') p[dl++] = '/';
    }
    memcpy(p + dl, name, nl + 1);
    return p;
}

char *vrc__path_dir(const char *path)
{
    const char *slash = strrchr(path, '/');
    size_t n = slash ? (size_t)(slash - path) : 0;
    char *p;
    if (slash && n == 0) n = 1; /* "/file" -> "/" */
    p = (char *)vrc__malloc(n + 2);
    if (!p) return NULL;
    if (!slash) {
        p[0] = '.';
        p[1] = 0;
    } else {
        memcpy(p, path, n);
        p[n] = 0;
    }
    return p;
}

/* ---- decompression ------------------------------------------------------- */

#if defined(VRC_HAVE_ZLIB)
/* Feed at most UINT_MAX bytes of input at a time. */
static void refill(z_stream *zs, const unsigned char **src, size_t *left)
{
    if (zs->avail_in == 0 && *left > 0) {
        size_t n = *left > 0x40000000u ? 0x40000000u : *left;
        zs->next_in = (unsigned char *)(uintptr_t)*src;
        zs->avail_in = (uInt)n;
        *src += n;
        *left -= n;
    }
}

static vrc_result inflate_into(const char *name, z_stream *zs, const unsigned char **src,
                               size_t *left, unsigned char *dst, size_t n, int *ended)
{
    size_t done = 0;
    while (done < n) {
        size_t chunk = n - done > 0x40000000u ? 0x40000000u : n - done;
        int zr;
        refill(zs, src, left);
        zs->next_out = dst + done;
        zs->avail_out = (uInt)chunk;
        zr = inflate(zs, Z_NO_FLUSH);
        done += chunk - zs->avail_out;
        if (zr == Z_STREAM_END) {
            *ended = 1;
            if (done < n) break;
            return VRC_OK;
        }
        if (zr == Z_BUF_ERROR && zs->avail_in == 0 && *left == 0)
            return vrc__error(VRC_EFORMAT, "%s: compressed data is truncated", name);
        if (zr != Z_OK && zr != Z_BUF_ERROR)
            return vrc__error(VRC_EFORMAT, "%s: corrupt compressed data (%s)", name,
                              zs->msg ? zs->msg : "zlib error");
    }
    return VRC_OK;
}
#endif

vrc_result vrc__inflate_exact(const char *name, const unsigned char *src, size_t src_size,
                              uint64_t skip, unsigned char *dst, size_t dst_size)
{
#if defined(VRC_HAVE_ZLIB)
    z_stream zs;
    unsigned char scratch[4096];
    int ended = 0;
    size_t left = src_size;
    uint64_t total;
    vrc_result rc = VRC_OK;

    if (!vrc__add_u64(skip, (uint64_t)dst_size, &total))
        return vrc__error(VRC_ELIMIT, "%s: a skip of %llu bytes before %zu voxel bytes overflows", name,
                          (unsigned long long)skip, dst_size);

    memset(&zs, 0, sizeof zs);
    if (inflateInit2(&zs, 15 + 32) != Z_OK)
        return vrc__error(VRC_ENOMEM, "%s: cannot initialise zlib", name);
    while (rc == VRC_OK && skip > 0 && !ended) {
        size_t n = skip > sizeof scratch ? sizeof scratch : (size_t)skip;
        uLong before = zs.total_out;
        rc = inflate_into(name, &zs, &src, &left, scratch, n, &ended);
        skip -= (uint64_t)(zs.total_out - before);
    }
    if (rc == VRC_OK && !ended) rc = inflate_into(name, &zs, &src, &left, dst, dst_size, &ended);
    if (rc == VRC_OK && (uint64_t)zs.total_out < total)
        rc = vrc__error(VRC_EFORMAT, "%s: compressed data holds %llu bytes, %llu needed", name,
                        (unsigned long long)zs.total_out, (unsigned long long)total);
    if (rc == VRC_OK && !ended) {
        /* Everything needed is here; the stream must end now. */
        unsigned char extra;
        int zr;
        refill(&zs, &src, &left);
        zs.next_out = &extra;
        zs.avail_out = 1;
        zr = inflate(&zs, Z_NO_FLUSH);
        if (zr == Z_STREAM_END && zs.avail_out == 1) ended = 1;
        else if (zs.avail_out == 0)
            rc = vrc__error(VRC_EFORMAT, "%s: compressed data holds more than the %llu bytes needed",
                            name, (unsigned long long)total);
        else
            rc = vrc__error(VRC_EFORMAT, "%s: compressed data is truncated (no end of stream)",
                            name);
    }
    if (rc == VRC_OK && (zs.avail_in > 0 || left > 0))
        rc = vrc__error(VRC_EFORMAT, "%s: %llu bytes follow the end of the compressed data", name,
                        (unsigned long long)(zs.avail_in + left));
    inflateEnd(&zs);
    return rc;
#else
    (void)src;
    (void)src_size;
    (void)skip;
    (void)dst;
    (void)dst_size;
    return vrc__error(VRC_EUNSUPPORTED, "%s: compressed data needs zlib, which this build lacks",
                      name);
#endif
}

/* ---- voxels -------------------------------------------------------------- */

vrc_result vrc__vdesc_bytes(const vrc__vload *lo, const vrc__vdesc *d, size_t *nbytes)
{
    uint64_t count = 1;
    size_t vs = vrc__file_voxel_size(d->type);
    int a;
    if (!vs) return vrc__error(VRC_EINTERNAL, "%s: voxel type %u", lo->name, (unsigned)d->type);
    for (a = 0; a < 3; a++) {
        if (d->dims[a] < 1)
            return vrc__error(VRC_EFORMAT, "%s: size of axis %d is %d", lo->name, a, (int)d->dims[a]);
        if (!vrc__mul_u64(count, (uint64_t)d->dims[a], &count) || count > lo->max_voxels)
            return vrc__error(VRC_ELIMIT, "%s: %d x %d x %d voxels exceed the limit of %llu",
                              lo->name, (int)d->dims[0], (int)d->dims[1], (int)d->dims[2],
                              (unsigned long long)lo->max_voxels);
    }
    for (a = 0; a < 3; a++)
        if (d->dims[a] < 2)
            return vrc__error(VRC_EUNSUPPORTED,
                              "%s: axis %d has %d voxel; vrc needs at least 2 along each axis",
                              lo->name, a, (int)d->dims[a]);
    if (count > (uint64_t)((size_t)-1) / vs)
        return vrc__error(VRC_ELIMIT, "%s: volume too large for this machine", lo->name);
    *nbytes = (size_t)count * vs;
    return VRC_OK;
}

static int host_big_endian(void)
{
    const uint16_t one = 1;
    return *(const unsigned char *)&one == 0;
}

static void swap_bytes(unsigned char *p, size_t vs)
{
    size_t i;
    for (i = 0; i < vs / 2; i++) {
        unsigned char t = p[i];
        p[i] = p[vs - 1 - i];
        p[vs - 1 - i] = t;
    }
}

/* Voxel i of the file as a double (host order after the optional swap). */
static double file_voxel(const unsigned char *bytes, size_t i, uint32_t type, int swap)
{
    unsigned char b[8];
    size_t vs = vrc__file_voxel_size(type);
    memcpy(b, bytes + i * vs, vs);
    if (swap) swap_bytes(b, vs);
    switch (type) {
    case VRC_FILE_VOXEL_I8: { int8_t v; memcpy(&v, b, 1); return v; }
    case VRC_FILE_VOXEL_I16: { int16_t v; memcpy(&v, b, 2); return v; }
    case VRC_FILE_VOXEL_U32: { uint32_t v; memcpy(&v, b, 4); return v; }
    case VRC_FILE_VOXEL_I32: { int32_t v; memcpy(&v, b, 4); return v; }
    case VRC_FILE_VOXEL_F64: { double v; memcpy(&v, b, 8); return v; }
    default: return 0;
    }
}

/* The voxel's coordinates, for messages. */
static void voxel_xyz(const vrc__vdesc *d, size_t i, int *x, int *y, int *z)
{
    *x = (int)(i % (size_t)d->dims[0]);
    *y = (int)(i / (size_t)d->dims[0] % (size_t)d->dims[1]);
    *z = (int)(i / ((size_t)d->dims[0] * (size_t)d->dims[1]));
}

vrc_result vrc__volume_from_bytes(vrc_volume **out, const vrc__vload *lo, const vrc__vdesc *d,
                                  const void *bytes, size_t nbytes, void *owned)
{
    vrc_volume_desc desc = VRC_VOLUME_DESC_INIT;
    size_t count, vs = vrc__file_voxel_size(d->type), i, need;
    int swap = vs > 1 && (d->big_endian != 0) != host_big_endian();
    void *buf = NULL;       /* the native voxels when we made or own them */
    const void *vox = bytes;
    vrc_result rc;
    int a, x, y, z;

    rc = vrc__vdesc_bytes(lo, d, &need);
    if (rc == VRC_OK && need != nbytes)
        rc = vrc__error(VRC_EINTERNAL, "%s: %zu voxel bytes, %zu expected", lo->name, nbytes, need);
    if (rc != VRC_OK) {
        free(owned);
        return rc;
    }
    count = nbytes / vs;
    for (a = 0; a < 3; a++) {
        desc.dims[a] = d->dims[a];
        desc.spacing[a] = lo->spacing[a] != 0.0 ? lo->spacing[a] : d->spacing[a];
    }

    switch (d->type) {
    case VRC_FILE_VOXEL_U8:
    case VRC_FILE_VOXEL_U16:
    case VRC_FILE_VOXEL_F32:
        desc.voxel_type = d->type == VRC_FILE_VOXEL_U8 ? VRC_VOXEL_U8
                          : d->type == VRC_FILE_VOXEL_U16 ? VRC_VOXEL_U16 : VRC_VOXEL_F32;
        /* Copy when the bytes need swapping or are misaligned for their
         * type (attached data starts wherever the header ends). */
        if (swap || (owned && owned == bytes) || (uintptr_t)bytes % vs != 0) {
            if (owned && owned == bytes) {
                buf = owned;
                owned = NULL;
            } else {
                buf = vrc__malloc(nbytes);
                if (!buf) {
                    free(owned);
                    return vrc__error(VRC_ENOMEM, "%s: out of memory (%zu bytes)", lo->name, nbytes);
                }
                memcpy(buf, bytes, nbytes);
            }
            if (swap)
                for (i = 0; i < count; i++) swap_bytes((unsigned char *)buf + i * vs, vs);
            vox = buf;
        }
        break;
    default: {
        float *f = (float *)vrc__malloc_array(count, sizeof(float));
        if (!f) {
            free(owned);
            return vrc__error(VRC_ENOMEM, "%s: out of memory converting %zu voxels", lo->name, count);
        }
        for (i = 0; i < count; i++) {
            double v = file_voxel((const unsigned char *)bytes, i, d->type, swap);
            if (!(v >= -FLT_MAX && v <= FLT_MAX)) {
                voxel_xyz(d, i, &x, &y, &z);
                free(f);
                free(owned);
                return vrc__error(VRC_EFORMAT, "%s: voxel (%d, %d, %d) = %g is not a finite float",
                                  lo->name, x, y, z, v);
            }
            f[i] = (float)v;
        }
        buf = f;
        vox = f;
        nbytes = count * sizeof(float);
        desc.voxel_type = VRC_VOXEL_F32;
        break;
    }
    }
    free(owned);

    /* Check floats here, so the message names the file and the voxel. */
    if (desc.voxel_type == VRC_VOXEL_F32) {
        const float *f = (const float *)vox;
        for (i = 0; i < count; i++)
            if (!isfinite(f[i])) {
                voxel_xyz(d, i, &x, &y, &z);
                free(buf);
                return vrc__error(VRC_EFORMAT, "%s: voxel (%d, %d, %d) is not finite", lo->name, x,
                                  y, z);
            }
    }

    if (lo->window[0] != 0.0 || lo->window[1] != 0.0) {
        desc.window[0] = lo->window[0];
        desc.window[1] = lo->window[1];
    } else if (desc.voxel_type != VRC_VOXEL_U8) {
        double mn, mx;
        if (desc.voxel_type == VRC_VOXEL_U16) {
            const uint16_t *u = (const uint16_t *)vox;
            uint16_t a16 = u[0], b16 = u[0];
            for (i = 1; i < count; i++) {
                if (u[i] < a16) a16 = u[i];
                if (u[i] > b16) b16 = u[i];
            }
            mn = a16;
            mx = b16;
        } else {
            const float *f = (const float *)vox;
            float af = f[0], bf = f[0];
            for (i = 1; i < count; i++) {
                if (f[i] < af) af = f[i];
                if (f[i] > bf) bf = f[i];
            }
            mn = af;
            mx = bf;
        }
        if (mx <= mn) mx = mn + 1;
        desc.window[0] = mn;
        desc.window[1] = mx;
    }

    if (buf) desc.flags = VRC_VOLUME_BORROW;
    rc = vrc_volume_create(out, vox, nbytes, &desc);
    if (rc != VRC_OK) {
        char msg[512];
        snprintf(msg, sizeof msg, "%s", vrc_error_message());
        free(buf);
        return vrc__error(rc, "%s: %s", lo->name, msg);
    }
    if (buf) {
        /* Hand our buffer to the volume, which frees `owned` with itself. */
        (*out)->owned = buf;
        (*out)->voxels = buf;
    }
    return VRC_OK;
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
    rc = resolve_options(&lo, opts, "vrc_volume_load_memory");
    if (rc != VRC_OK) return rc;
    lo.name = "<memory>";
    if (!data) data = "";
    format = lo.format ? lo.format : format_from_content((const unsigned char *)data, size, &lo);
    rc = parse(out, format, (const unsigned char *)data, size, &lo);
    if (rc == VRC_OK) vrc__clear_error();
    return rc;
}
