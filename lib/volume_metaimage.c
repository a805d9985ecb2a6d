/* lib/volume_metaimage.c - MetaImage reader (.mha with LOCAL data, .mhd
 * with a data file), as written by ITK/SimpleITK's MetaIO. */
#include "volume_readers.h"
#include "decompress.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define MAX_VALUE 4096

enum {
    K_OBJECT_TYPE, K_NDIMS, K_DIM_SIZE, K_ELEMENT_TYPE, K_ELEMENT_SPACING, K_ELEMENT_SIZE,
    K_MSB, K_ELEMENT_MSB, K_BINARY_DATA, K_COMPRESSED, K_COMPRESSED_SIZE, K_HEADER_SIZE,
    K_CHANNELS, K_DATA_FILE, K_TRANSFORM, K_OFFSET, K_ANATOMICAL, K_COUNT
};

static const char *const keys[K_COUNT] = {
    "ObjectType", "NDims", "DimSize", "ElementType", "ElementSpacing", "ElementSize",
    "BinaryDataByteOrderMSB", "ElementByteOrderMSB", "BinaryData", "CompressedData",
    "CompressedDataSize", "HeaderSize", "ElementNumberOfChannels", "ElementDataFile",
    "TransformMatrix", "Offset", "AnatomicalOrientation",
};

/* Other names MetaIO accepts for the same keys. */
static const struct { const char *name; int key; } aliases[] = {
    { "Rotation", K_TRANSFORM }, { "Orientation", K_TRANSFORM },
    { "Position", K_OFFSET }, { "Origin", K_OFFSET },
};

/* Other keys MetaIO writes; only used to recognise a header. */
static const char *const other_keys[] = {
    "Comment", "ObjectSubType", "TransformType", "Name", "ID", "ParentID", "Color",
    "CenterOfRotation", "ElementMin", "ElementMax", "Modality", "SequenceID",
};

static const struct { const char *name; uint32_t type; } element_types[] = {
    { "MET_UCHAR", VRC_FILE_VOXEL_U8 },  { "MET_CHAR", VRC_FILE_VOXEL_I8 },
    { "MET_USHORT", VRC_FILE_VOXEL_U16 }, { "MET_SHORT", VRC_FILE_VOXEL_I16 },
    { "MET_UINT", VRC_FILE_VOXEL_U32 },  { "MET_INT", VRC_FILE_VOXEL_I32 },
    { "MET_FLOAT", VRC_FILE_VOXEL_F32 }, { "MET_DOUBLE", VRC_FILE_VOXEL_F64 },
};

typedef struct mha_header {
    const vrc__vload *lo;
    int line;
    unsigned seen;
    int line_of[K_COUNT];
    long ndims;
    int n_dims, n_spacing, n_size;
    long dims[8];
    double spacing[8], size[8];
    uint32_t type;
    int msb, element_msb, compressed;
    uint64_t compressed_size;
    long header_size;
    int local;
    char data_file[MAX_VALUE];
    int n_transform, n_offset;
    double transform[9], offset[3];
    int has_anat, anat_axis[3], anat_sign[3]; /* AnatomicalOrientation, in LPS */
} mha_header;

static int key_index(const char *s, size_t n)
{
    int k;
    size_t i;
    for (k = 0; k < K_COUNT; k++)
        if (vrc__strn_ieq(s, n, keys[k])) return k;
    for (i = 0; i < sizeof aliases / sizeof aliases[0]; i++)
        if (vrc__strn_ieq(s, n, aliases[i].name)) return aliases[i].key;
    return -1;
}

/* Split a "Key = Value" line: trims blanks; 0 if there is no '='. */
static int split_line(const char *line, size_t len, const char **key, size_t *key_len,
                      const char **val, size_t *val_len)
{
    const char *eq = (const char *)memchr(line, '=', len);
    size_t kl, vl;
    const char *v;
    if (!eq) return 0;
    kl = (size_t)(eq - line);
    while (kl > 0 && (line[kl - 1] == ' ' || line[kl - 1] == '\t')) kl--;
    v = eq + 1;
    vl = len - (size_t)(v - line);
    while (vl > 0 && (*v == ' ' || *v == '\t')) {
        v++;
        vl--;
    }
    while (vl > 0 && (v[vl - 1] == ' ' || v[vl - 1] == '\t' || v[vl - 1] == '\r')) vl--;
    *key = line;
    *key_len = kl;
    *val = v;
    *val_len = vl;
    return 1;
}

int vrc__looks_like_metaimage(const unsigned char *data, size_t size)
{
    const char *s = (const char *)data, *key, *val;
    size_t i = 0, len, kl, vl, k;
    while (i < size && (s[i] == ' ' || s[i] == '\t' || s[i] == '\r' || s[i] == '\n')) i++;
    for (len = 0; i + len < size && s[i + len] != '\n'; len++) {}
    if (!split_line(s + i, len, &key, &kl, &val, &vl)) return 0;
    if (key_index(key, kl) >= 0) return 1;
    for (k = 0; k < sizeof other_keys / sizeof other_keys[0]; k++)
        if (vrc__strn_ieq(key, kl, other_keys[k])) return 1;
    return 0;
}

static vrc_result fail(const mha_header *h, const char *what, const char *key)
{
    return vrc__error(VRC_EFORMAT, "%s: MetaImage line %d: %s %s", h->lo->name, h->line, key, what);
}

static int parse_bool(const char *v, int *out)
{
    size_t n = strlen(v);
    if (vrc__strn_ieq(v, n, "true") || vrc__strn_ieq(v, n, "1")) *out = 1;
    else if (vrc__strn_ieq(v, n, "false") || vrc__strn_ieq(v, n, "0")) *out = 0;
    else return 0;
    return 1;
}

static int parse_longs(const char *v, long *out, int cap, int *n)
{
    *n = 0;
    while (*v) {
        char *end;
        long x;
        while (*v == ' ' || *v == '\t') v++;
        if (!*v) break;
        if (*n == cap) return 0;
        errno = 0;
        x = strtol(v, &end, 10);
        if (end == v || errno == ERANGE || (*end && *end != ' ' && *end != '\t')) return 0;
        out[(*n)++] = x;
        v = end;
    }
    return 1;
}

static int parse_doubles(const char *v, double *out, int cap, int *n)
{
    *n = 0;
    while (*v) {
        char *end;
        double x;
        while (*v == ' ' || *v == '\t') v++;
        if (!*v) break;
        if (*n == cap) return 0;
        x = strtod(v, &end);
        if (end == v || (*end && *end != ' ' && *end != '\t')) return 0;
        out[(*n)++] = x;
        v = end;
    }
    return 1;
}

static vrc_result parse_key(mha_header *h, int k, const char *v)
{
    const char *name = keys[k];
    long x[8];
    int n, i;
    switch (k) {
    case K_OBJECT_TYPE:
        if (!vrc__strn_ieq(v, strlen(v), "Image"))
            return vrc__error(VRC_EUNSUPPORTED, "%s: MetaImage line %d: ObjectType '%.60s' is not an Image",
                              h->lo->name, h->line, v);
        return VRC_OK;
    case K_NDIMS:
        if (!parse_longs(v, x, 1, &n) || n != 1 || x[0] < 1 || x[0] > 8)
            return fail(h, "must be a whole number in 1..8", name);
        h->ndims = x[0];
        return VRC_OK;
    case K_DIM_SIZE:
        if (!parse_longs(v, h->dims, 8, &h->n_dims) || h->n_dims == 0)
            return fail(h, "must be whole numbers", name);
        for (i = 0; i < h->n_dims; i++)
            if (h->dims[i] < 1 || h->dims[i] > 0x7fffffffL) return fail(h, "must be in 1..2^31-1", name);
        return VRC_OK;
    case K_ELEMENT_TYPE:
        for (i = 0; i < (int)(sizeof element_types / sizeof element_types[0]); i++)
            if (vrc__strn_ieq(v, strlen(v), element_types[i].name)) {
                h->type = element_types[i].type;
                return VRC_OK;
            }
        if (strncmp(v, "MET_", 4) == 0)
            return vrc__error(VRC_EUNSUPPORTED, "%s: MetaImage line %d: ElementType %.60s is not supported",
                              h->lo->name, h->line, v);
        return fail(h, "is not a MET_ type", name);
    case K_ELEMENT_SPACING:
    case K_ELEMENT_SIZE: {
        double *dst = k == K_ELEMENT_SPACING ? h->spacing : h->size;
        int *cnt = k == K_ELEMENT_SPACING ? &h->n_spacing : &h->n_size;
        if (!parse_doubles(v, dst, 8, cnt) || *cnt == 0) return fail(h, "must be numbers", name);
        for (i = 0; i < *cnt; i++) {
            dst[i] = fabs(dst[i]);
            if (!(dst[i] > 0 && dst[i] < 1e30)) return fail(h, "must be non-zero and finite", name);
        }
        return VRC_OK;
    }
    case K_MSB:
        if (!parse_bool(v, &h->msb)) return fail(h, "must be True or False", name);
        return VRC_OK;
    case K_ELEMENT_MSB:
        if (!parse_bool(v, &h->element_msb)) return fail(h, "must be True or False", name);
        return VRC_OK;
    case K_BINARY_DATA: {
        int b;
        if (!parse_bool(v, &b)) return fail(h, "must be True or False", name);
        if (!b)
            return vrc__error(VRC_EUNSUPPORTED, "%s: MetaImage line %d: ASCII data (BinaryData = False) "
                              "is not supported", h->lo->name, h->line);
        return VRC_OK;
    }
    case K_COMPRESSED:
        if (!parse_bool(v, &h->compressed)) return fail(h, "must be True or False", name);
        return VRC_OK;
    case K_COMPRESSED_SIZE: {
        char *end;
        unsigned long long s;
        errno = 0;
        if (v[0] == '-') return fail(h, "must be a whole number >= 0", name);
        s = strtoull(v, &end, 10);
        if (end == v || *end || errno == ERANGE) return fail(h, "must be a whole number >= 0", name);
        h->compressed_size = s;
        return VRC_OK;
    }
    case K_HEADER_SIZE:
        if (!parse_longs(v, x, 1, &n) || n != 1 || x[0] < -1)
            return fail(h, "must be a whole number >= -1", name);
        h->header_size = x[0];
        return VRC_OK;
    case K_CHANNELS:
        if (!parse_longs(v, x, 1, &n) || n != 1 || x[0] < 1) return fail(h, "must be a whole number >= 1", name);
        if (x[0] != 1)
            return vrc__error(VRC_EUNSUPPORTED, "%s: MetaImage line %d: %ld channels; vrc reads scalar volumes",
                              h->lo->name, h->line, x[0]);
        return VRC_OK;
    case K_TRANSFORM:
        if (!parse_doubles(v, h->transform, 9, &h->n_transform)) return fail(h, "must be numbers", name);
        for (i = 0; i < h->n_transform; i++)
            if (!isfinite(h->transform[i])) return fail(h, "must be finite", name);
        return VRC_OK;
    case K_OFFSET:
        if (!parse_doubles(v, h->offset, 3, &h->n_offset)) return fail(h, "must be numbers", name);
        for (i = 0; i < h->n_offset; i++)
            if (!isfinite(h->offset[i])) return fail(h, "must be finite", name);
        return VRC_OK;
    case K_ANATOMICAL: {
        /* ITK's codes name the side each index axis runs *from*: RAI is
         * x toward L, y toward P, z toward S, the identity in LPS */
        static const char letters[] = "RLAPIS";
        int used[3] = { 0, 0, 0 }, ok = strlen(v) == 3;
        for (i = 0; ok && i < 3; i++) {
            /* upper case; a NUL (from a space) must not match the terminator */
            int c = v[i] & ~0x20;
            const char *at = c ? strchr(letters, c) : NULL;
            int k = at ? (int)(at - letters) : -1;
            ok = k >= 0 && !used[k / 2];
            if (ok) {
                used[k / 2] = 1;
                h->anat_axis[i] = k / 2;
                h->anat_sign[i] = k % 2 ? -1 : 1;
            }
        }
        h->has_anat = ok;
        if (!ok)
            vrc__load_warn("%s: MetaImage line %d: AnatomicalOrientation '%.20s' is not three of R/L, A/P, "
                           "S/I; ignored", h->lo->name, h->line, v);
        return VRC_OK;
    }
    case K_DATA_FILE:
        if (!v[0]) return fail(h, "is empty", name);
        if (vrc__strn_ieq(v, strlen(v), "LOCAL")) {
            h->local = 1;
            return VRC_OK;
        }
        if (vrc__strn_ieq(v, 4, "LIST") || strchr(v, '%'))
            return vrc__error(VRC_EUNSUPPORTED, "%s: MetaImage line %d: ElementDataFile lists several files; "
                              "vrc reads one", h->lo->name, h->line);
        memcpy(h->data_file, v, strlen(v) + 1);
        return VRC_OK;
    }
    return VRC_OK;
}

static vrc_result check_header(mha_header *h, vrc__vdesc *d)
{
    const char *name = h->lo->name;
    int a;
    static const int required[] = { K_NDIMS, K_DIM_SIZE, K_ELEMENT_TYPE };
    for (a = 0; a < 3; a++)
        if (!(h->seen & (1u << required[a])))
            return vrc__error(VRC_EFORMAT, "%s: MetaImage header has no %s", name, keys[required[a]]);
    if (h->ndims == 2)
        return vrc__error(VRC_EUNSUPPORTED, "%s: MetaImage line %d: NDims = 2 is a 2-D image; vrc renders 3-D "
                          "volumes (write the slices as one image with NDims = 3)", name, h->line_of[K_NDIMS]);
    if (h->ndims == 4)
        return vrc__error(VRC_EUNSUPPORTED, "%s: MetaImage line %d: NDims = 4 holds several volumes; vrc "
                          "renders one 3-D scalar volume: extract one first (e.g. SimpleITK's "
                          "image[:, :, :, t]) and write it with NDims = 3", name, h->line_of[K_NDIMS]);
    if (h->ndims != 3)
        return vrc__error(VRC_EUNSUPPORTED, "%s: MetaImage line %d: NDims = %ld; vrc reads 3-D volumes only",
                          name, h->line_of[K_NDIMS], h->ndims);
    if ((h->seen & (1u << K_TRANSFORM)) && h->n_transform != 9)
        return vrc__error(VRC_EFORMAT, "%s: MetaImage line %d: TransformMatrix has %d values for NDims 3 (9)",
                          name, h->line_of[K_TRANSFORM], h->n_transform);
    if ((h->seen & (1u << K_OFFSET)) && h->n_offset != 3)
        return vrc__error(VRC_EFORMAT, "%s: MetaImage line %d: Offset has %d values for NDims 3", name,
                          h->line_of[K_OFFSET], h->n_offset);
    if (h->n_dims != 3)
        return vrc__error(VRC_EFORMAT, "%s: MetaImage line %d: DimSize has %d values for NDims 3", name,
                          h->line_of[K_DIM_SIZE], h->n_dims);
    if ((h->seen & (1u << K_ELEMENT_SPACING)) && h->n_spacing != 3)
        return vrc__error(VRC_EFORMAT, "%s: MetaImage line %d: ElementSpacing has %d values for NDims 3",
                          name, h->line_of[K_ELEMENT_SPACING], h->n_spacing);
    if ((h->seen & (1u << K_ELEMENT_SIZE)) && h->n_size != 3)
        return vrc__error(VRC_EFORMAT, "%s: MetaImage line %d: ElementSize has %d values for NDims 3", name,
                          h->line_of[K_ELEMENT_SIZE], h->n_size);
    if ((h->seen & (1u << K_MSB)) && (h->seen & (1u << K_ELEMENT_MSB)) && h->msb != h->element_msb)
        return vrc__error(VRC_EFORMAT, "%s: MetaImage lines %d and %d: BinaryDataByteOrderMSB and "
                          "ElementByteOrderMSB disagree", name, h->line_of[K_MSB], h->line_of[K_ELEMENT_MSB]);
    if (h->header_size == -1 && h->compressed)
        return vrc__error(VRC_EFORMAT, "%s: MetaImage line %d: HeaderSize = -1 needs uncompressed data",
                          name, h->line_of[K_HEADER_SIZE]);
    memset(d, 0, sizeof *d);
    d->type = h->type;
    d->big_endian = (h->seen & (1u << K_MSB)) ? h->msb : h->element_msb;
    for (a = 0; a < 3; a++) {
        d->dims[a] = (int32_t)h->dims[a];
        if (h->seen & (1u << K_ELEMENT_SPACING)) d->spacing[a] = h->spacing[a];
        else if (h->seen & (1u << K_ELEMENT_SIZE)) d->spacing[a] = h->size[a];
    }
    /* ITK's world is LPS. TransformMatrix holds the direction of index
     * axis a in its values 3a..3a+2 (ITK's MetaImageIO reads it so), scaled
     * here by the spacing; Offset is where voxel (0, 0, 0) lies. Without a
     * matrix, AnatomicalOrientation gives the axes' directions. */
    d->space = VRC_SPACE_LPS;
    if ((h->seen & (1u << K_TRANSFORM)) && h->has_anat) {
        /* both: the matrix rules (as in ITK); say when the code disagrees */
        int agree = 1, i;
        for (a = 0; a < 3; a++) {
            const double *c = h->transform + 3 * a;
            int big = 0;
            for (i = 1; i < 3; i++)
                if (fabs(c[i]) > fabs(c[big])) big = i;
            if (big != h->anat_axis[a] || (c[big] > 0) != (h->anat_sign[a] > 0)) agree = 0;
        }
        if (!agree)
            vrc__load_warn("%s: MetaImage lines %d and %d: AnatomicalOrientation disagrees with TransformMatrix; "
                           "the matrix places the voxels", name, h->line_of[K_ANATOMICAL], h->line_of[K_TRANSFORM]);
    }
    if (h->seen & ((1u << K_TRANSFORM) | (1u << K_OFFSET)) || h->has_anat) {
        int i;
        d->has_geometry = 1;
        for (a = 0; a < 3; a++) {
            double sp = d->spacing[a] > 0 ? d->spacing[a] : 1.0;
            for (i = 0; i < 3; i++) {
                double u = (double)(a == i);
                if (h->seen & (1u << K_TRANSFORM)) u = h->transform[3 * a + i];
                else if (h->has_anat) u = h->anat_axis[a] == i ? (double)h->anat_sign[a] : 0.0;
                d->directions[3 * a + i] = u * sp;
            }
            d->origin[a] = (h->seen & (1u << K_OFFSET)) ? h->offset[a] : 0.0;
        }
    }
    return VRC_OK;
}

static vrc_result read_payload(vrc_volume **out, const mha_header *h, const vrc__vdesc *d,
                               const char *where, const unsigned char *p, size_t n)
{
    size_t need;
    vrc_result rc = vrc__vdesc_bytes(h->lo, d, &need);
    if (rc != VRC_OK) return rc;
    if (h->header_size == -1) {
        if (n < need) return vrc__error(VRC_EFORMAT, "%s: %zu bytes of data, %zu needed", where, n, need);
        p += n - need;
        n = need;
    } else {
        if ((uint64_t)h->header_size > n)
            return vrc__error(VRC_EFORMAT, "%s: HeaderSize %ld passes the end of the data (%zu bytes)", where,
                              h->header_size, n);
        p += h->header_size;
        n -= (size_t)h->header_size;
    }
    if (!h->compressed) {
        if (n < need)
            return vrc__error(VRC_EFORMAT, "%s: truncated: %zu bytes of voxel data, %zu needed", where, n, need);
        if (n > need)
            return vrc__error(VRC_EFORMAT, "%s: %zu bytes follow the %zu bytes of voxel data", where, n - need,
                              need);
        return vrc__volume_from_bytes(out, h->lo, d, p, n, NULL);
    } else {
        unsigned char *buf;
        /* A stale CompressedDataSize is common (writers that patch the
         * header late); VTK and ITK decode the stream to its end, and so
         * does vrc, saying so. The decoded size is still checked exactly. */
        if ((h->seen & (1u << K_COMPRESSED_SIZE)) && h->compressed_size != n)
            vrc__load_warn("%s: CompressedDataSize is %llu, but %zu bytes of compressed data follow; "
                           "decoded the zlib stream to its end", where,
                           (unsigned long long)h->compressed_size, n);
        buf = (unsigned char *)vrc__malloc(need);
        if (!buf) return vrc__error(VRC_ENOMEM, "%s: out of memory (%zu bytes)", where, need);
        rc = vrc__inflate_exact(where, p, n, 0, buf, need);
        if (rc != VRC_OK) {
            free(buf);
            return rc;
        }
        return vrc__volume_from_bytes(out, h->lo, d, buf, need, buf);
    }
}

vrc_result vrc__volume_parse_metaimage(vrc_volume **out, const unsigned char *data, size_t size,
                                       const vrc__vload *lo)
{
    mha_header *h;
    vrc__vdesc d;
    const char *s = (const char *)data;
    size_t pos = 0;
    int done = 0;
    vrc_result rc = VRC_OK;

    h = (mha_header *)vrc__calloc(1, sizeof *h);
    if (!h) return vrc__error(VRC_ENOMEM, "%s: out of memory", lo->name);
    h->lo = lo;
    while (pos < size && rc == VRC_OK && !done) {
        const char *line = s + pos, *nl = (const char *)memchr(line, '\n', size - pos);
        size_t len = nl ? (size_t)(nl - line) : size - pos, kl, vl;
        const char *key, *val;
        char v[MAX_VALUE];
        int k;
        pos += len + (nl ? 1 : 0);
        h->line++;
        if (len > 0 && line[len - 1] == '\r') len--;
        if (memchr(line, 0, len)) {
            rc = vrc__error(VRC_EFORMAT, "%s: MetaImage line %d: NUL byte in the header", lo->name, h->line);
            break;
        }
        if (len == 0) continue;
        if (!split_line(line, len, &key, &kl, &val, &vl)) {
            rc = vrc__error(VRC_EFORMAT, "%s: MetaImage line %d: expected 'Key = Value'", lo->name, h->line);
            break;
        }
        k = key_index(key, kl);
        if (k < 0) continue; /* other keys (Offset, TransformMatrix, ...) do not change the voxels */
        if (h->seen & (1u << k)) {
            rc = vrc__error(VRC_EFORMAT, "%s: MetaImage line %d: %s repeats line %d", lo->name, h->line,
                            keys[k], h->line_of[k]);
            break;
        }
        h->seen |= 1u << k;
        h->line_of[k] = h->line;
        if (vl >= sizeof v) {
            rc = fail(h, "value is too long", keys[k]);
            break;
        }
        memcpy(v, val, vl);
        v[vl] = 0;
        rc = parse_key(h, k, v);
        if (k == K_DATA_FILE) done = 1; /* ElementDataFile ends the header */
    }
    if (rc == VRC_OK && !done)
        rc = vrc__error(VRC_EFORMAT, "%s: MetaImage header ends at line %d without ElementDataFile",
                        lo->name, h->line);
    if (rc == VRC_OK) rc = check_header(h, &d);
    if (rc == VRC_OK) {
        size_t need;
        rc = vrc__vdesc_bytes(lo, &d, &need);
    }
    if (rc == VRC_OK && h->local) {
        rc = read_payload(out, h, &d, lo->name, data + pos, size - pos);
    } else if (rc == VRC_OK) {
        char *path;
        unsigned char *file = NULL;
        size_t fsize = 0, need = 0;
        if (!lo->base_dir) {
            rc = vrc__error(VRC_EUNSUPPORTED,
                            "%s: MetaImage line %d: data file '%s' needs a base folder "
                            "(vrc_volume_load_options.base_dir)",
                            lo->name, h->line_of[K_DATA_FILE], h->data_file);
        } else if (!(path = vrc__path_join(lo->base_dir, h->data_file))) {
            rc = vrc__error(VRC_ENOMEM, "%s: out of memory", lo->name);
        } else {
            uint64_t limit;
            vrc__vdesc_bytes(lo, &d, &need);
            if (!vrc__add_u64((uint64_t)need, VRC__HEADER_SLACK, &limit) ||
                !vrc__add_u64(limit, h->header_size > 0 ? (uint64_t)h->header_size : 0, &limit))
                limit = UINT64_MAX;
            /* HeaderSize -1: the last bytes are the voxels; read only those,
             * so a huge data file takes no more memory than they */
            if (h->header_size == -1) rc = vrc__read_file_tail(path, 0, need, &file, &fsize);
            else rc = vrc__read_file(path, limit, &file, &fsize);
            if (rc == VRC_OK) {
                rc = read_payload(out, h, &d, path, file, fsize);
                free(file);
            }
            rc = vrc__data_file_error(rc, lo->name, "MetaImage", h->line_of[K_DATA_FILE], path);
            free(path);
        }
    }
    free(h);
    return rc;
}
