/* lib/volume_read.c - what the volume readers share: type sizes, whole
 * files and paths, and turning voxel bytes into a volume. */
#include "volume_read.h"
#include "file_open.h"

#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* ---- types and names ----------------------------------------------------- */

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

vrc_result vrc__read_file_tail(const char *path, uint64_t lines, size_t tail, unsigned char **data,
                               size_t *size)
{
    FILE *f;
    uint64_t n, at = 0, seen = 0;
    unsigned char *buf, chunk[8192];
    vrc_result rc;

    *data = NULL;
    *size = 0;
    rc = vrc__file_open_read(NULL, path, &f, &n);
    if (rc != VRC_OK) return rc;
    /* The lines are counted as they stream by, in chunks, never held, and
     * only up to where the voxels begin: they must end before it. */
    while (seen < lines && n >= (uint64_t)tail && at < n - tail) {
        uint64_t left = n - tail - at;
        size_t want = left < sizeof chunk ? (size_t)left : sizeof chunk, got = fread(chunk, 1, want, f), k;
        for (k = 0; k < got && seen < lines; k++)
            if (chunk[k] == '\n') seen++;
        at += k;
        if (got < want) break;
    }
    if (seen < lines || n - at < (uint64_t)tail) {
        rc = ferror(f) ? vrc__error(VRC_EIO, "%s: read error", path)
                       : vrc__error(VRC_EFORMAT, "%s: too short for its line skip and voxels", path);
        fclose(f);
        return rc;
    }
    buf = (unsigned char *)vrc__malloc(tail + 1);
    if (!buf) {
        fclose(f);
        return vrc__error(VRC_ENOMEM, "%s: out of memory reading %zu bytes", path, tail);
    }
    if (fseeko(f, (off_t)(n - tail), SEEK_SET) != 0 || fread(buf, 1, tail, f) != tail) {
        free(buf);
        fclose(f);
        return vrc__error(VRC_EIO, "%s: cannot read the end of the file (it shrank, or a read error)", path);
    }
    fclose(f);
    buf[tail] = 0;
    *data = buf;
    *size = tail;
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

/* ---- voxels -------------------------------------------------------------- */

static void header_geometry(const vrc__vload *lo, const vrc__vdesc *d, vrc_volume_geometry *g)
{
    int a, i;
    g->space = d->space;
    memcpy(g->directions, d->directions, sizeof g->directions);
    memcpy(g->origin, d->origin, sizeof g->origin);
    for (a = 0; a < 3; a++) {
        const double *c = d->directions + 3 * a;
        double len = sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
        if (lo->spacing[a] != 0.0 && len > 0)
            for (i = 0; i < 3; i++) g->directions[3 * a + i] = c[i] / len * lo->spacing[a];
    }
}

/* The header's matrix as vrc_volume_set_geometry will take it; an error
 * names the file (a bad matrix is a malformed file, not a bad argument). */
static vrc_result check_header_geometry(const vrc__vload *lo, const vrc__vdesc *d)
{
    vrc_volume_geometry g = VRC_VOLUME_GEOMETRY_INIT;
    vrc_result rc;
    char msg[512];
    if (!d->has_geometry) return VRC_OK;
    header_geometry(lo, d, &g);
    if ((rc = vrc__volume_geometry_check(&g)) == VRC_OK) return VRC_OK;
    snprintf(msg, sizeof msg, "%s", vrc_error_message());
    return vrc__error(rc == VRC_EINVAL ? VRC_EFORMAT : rc, "%s: %s", lo->name, msg);
}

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
    /* Before any voxel is read: a singular matrix found only when the
     * volume is placed would be reported as a data file's failure. */
    return check_header_geometry(lo, d);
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

/* The default window of a file's voxels: 0..255 for u8 (the desc's zeros),
 * min..max for the rest, min..min+1 when constant. */
static void default_window(vrc_volume_desc *desc, const void *vox, size_t count)
{
    double mn, mx;
    size_t i;
    if (desc->voxel_type == VRC_VOXEL_U8) return;
    if (desc->voxel_type == VRC_VOXEL_U16) {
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
    desc->window[0] = mn;
    desc->window[1] = mx;
}

/* Give a new volume the header's orientation; a spacing option rescales
 * that axis's step. Frees the volume on failure. */
static vrc_result place_volume(vrc_volume *v, const vrc__vload *lo, const vrc__vdesc *d, vrc_volume **out)
{
    vrc_volume_geometry g = VRC_VOLUME_GEOMETRY_INIT;
    vrc_result rc;
    if (!d->has_geometry) {
        v->space = d->space; /* the default box, with an anatomical meaning */
        return VRC_OK;
    }
    header_geometry(lo, d, &g);
    rc = vrc_volume_set_geometry(v, &g);
    if (rc != VRC_OK) {
        char msg[512];
        snprintf(msg, sizeof msg, "%s", vrc_error_message());
        vrc_volume_free(v);
        *out = NULL;
        /* a file's bad matrix is a malformed file, not a bad argument */
        return vrc__error(rc == VRC_EINVAL ? VRC_EFORMAT : rc, "%s: %s", lo->name, msg);
    }
    return VRC_OK;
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
    } else if (lo->flags & VRC_VOLUME_LOAD_AUTO_WINDOW) {
        static const double fractions[2] = { 0.01, 0.99 };
        double p[2];
        rc = vrc__percentiles_of(desc.voxel_type, vox, count, fractions, 2, p);
        if (rc != VRC_OK) {
            free(buf);
            return rc;
        }
        if (p[1] > p[0]) {
            desc.window[0] = p[0];
            desc.window[1] = p[1];
        } else {
            default_window(&desc, vox, count);
        }
    } else {
        default_window(&desc, vox, count);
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
    return place_volume(*out, lo, d, out);
}


/* ---- warnings -------------------------------------------------------------- */

#define WARNING_MAX VRC__MESSAGE_MAX

static char *thread_warning(int create)
{
    return vrc__thread_text(1, create);
}

void vrc__load_warning_clear(void)
{
    char *w = thread_warning(0);
    if (w) w[0] = 0;
}

void vrc__load_warn(const char *fmt, ...)
{
    char *w = thread_warning(1);
    size_t used;
    va_list ap;
    if (!w) return;
    used = strlen(w);
    if (used && used + 2 < WARNING_MAX) {
        w[used++] = '\n'; /* several warnings, one a line */
        w[used] = 0;
    }
    if (used + 1 >= WARNING_MAX) return;
    va_start(ap, fmt);
    vsnprintf(w + used, WARNING_MAX - used, fmt, ap);
    va_end(ap);
}

const char *vrc_volume_load_warning(void)
{
    const char *w = thread_warning(0);
    return w ? w : "";
}
