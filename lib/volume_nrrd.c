/* lib/volume_nrrd.c - NRRD reader (attached .nrrd and detached .nhdr),
 * following the format definition of teem's nrrd (magics NRRD0001..5). */
#include "volume_readers.h"
#include "decompress.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAX_VALUE 4096 /* longest value of a field we parse */
#define MAX_AXES 16

typedef struct nrrd_header {
    const vrc__vload *lo;
    int line;                        /* current line, for messages */
    uint32_t type;
    int type_unsupported;            /* a valid NRRD type vrc cannot read */
    char type_name[64];
    long dimension;
    int n_sizes;
    long sizes[MAX_AXES];
    int n_spacings;
    double spacings[MAX_AXES];
    int n_dirs;
    double dir_len[MAX_AXES];        /* 0 = "none" */
    int endian;                      /* 0 unset, 1 little, 2 big */
    int encoding;                    /* 0 unset, 1 raw, 2 gzip */
    long byte_skip;
    long line_skip;
    char data_file[MAX_VALUE];
    unsigned seen;                   /* bit per field, to refuse repeats */
    int line_of[16];                 /* the line of each field */
} nrrd_header;

enum {
    F_TYPE, F_DIMENSION, F_SIZES, F_SPACINGS, F_DIRS, F_ENDIAN, F_ENCODING, F_BYTE_SKIP,
    F_LINE_SKIP, F_DATA_FILE, F_IGNORED
};

static const struct { const char *name; int field; } fields[] = {
    { "type", F_TYPE }, { "dimension", F_DIMENSION }, { "sizes", F_SIZES },
    { "spacings", F_SPACINGS }, { "space directions", F_DIRS }, { "endian", F_ENDIAN },
    { "encoding", F_ENCODING }, { "byte skip", F_BYTE_SKIP }, { "byteskip", F_BYTE_SKIP },
    { "line skip", F_LINE_SKIP }, { "lineskip", F_LINE_SKIP }, { "data file", F_DATA_FILE },
    { "datafile", F_DATA_FILE },
    /* Standard fields that do not change the voxels vrc reads. */
    { "content", F_IGNORED }, { "space", F_IGNORED }, { "space dimension", F_IGNORED },
    { "space origin", F_IGNORED }, { "space units", F_IGNORED }, { "kinds", F_IGNORED },
    { "centers", F_IGNORED }, { "centerings", F_IGNORED }, { "labels", F_IGNORED },
    { "units", F_IGNORED }, { "min", F_IGNORED }, { "max", F_IGNORED },
    { "old min", F_IGNORED }, { "oldmin", F_IGNORED }, { "old max", F_IGNORED },
    { "oldmax", F_IGNORED }, { "axis mins", F_IGNORED }, { "axismins", F_IGNORED },
    { "axis maxs", F_IGNORED }, { "axismaxs", F_IGNORED }, { "thicknesses", F_IGNORED },
    { "measurement frame", F_IGNORED }, { "sample units", F_IGNORED },
    { "sampleunits", F_IGNORED }, { "block size", F_IGNORED }, { "blocksize", F_IGNORED },
    { "number", F_IGNORED },
};

/* NRRD type spellings. */
static const struct { const char *name; uint32_t type; } types[] = {
    { "signed char", VRC_FILE_VOXEL_I8 }, { "int8", VRC_FILE_VOXEL_I8 },
    { "int8_t", VRC_FILE_VOXEL_I8 },
    { "uchar", VRC_FILE_VOXEL_U8 }, { "unsigned char", VRC_FILE_VOXEL_U8 },
    { "uint8", VRC_FILE_VOXEL_U8 }, { "uint8_t", VRC_FILE_VOXEL_U8 },
    { "short", VRC_FILE_VOXEL_I16 }, { "short int", VRC_FILE_VOXEL_I16 },
    { "signed short", VRC_FILE_VOXEL_I16 }, { "signed short int", VRC_FILE_VOXEL_I16 },
    { "int16", VRC_FILE_VOXEL_I16 }, { "int16_t", VRC_FILE_VOXEL_I16 },
    { "ushort", VRC_FILE_VOXEL_U16 }, { "unsigned short", VRC_FILE_VOXEL_U16 },
    { "unsigned short int", VRC_FILE_VOXEL_U16 }, { "uint16", VRC_FILE_VOXEL_U16 },
    { "uint16_t", VRC_FILE_VOXEL_U16 },
    { "int", VRC_FILE_VOXEL_I32 }, { "signed int", VRC_FILE_VOXEL_I32 },
    { "int32", VRC_FILE_VOXEL_I32 }, { "int32_t", VRC_FILE_VOXEL_I32 },
    { "uint", VRC_FILE_VOXEL_U32 }, { "unsigned int", VRC_FILE_VOXEL_U32 },
    { "uint32", VRC_FILE_VOXEL_U32 }, { "uint32_t", VRC_FILE_VOXEL_U32 },
    { "float", VRC_FILE_VOXEL_F32 }, { "double", VRC_FILE_VOXEL_F64 },
};

/* Valid NRRD types that vrc does not read. */
static const char *const unsupported_types[] = {
    "longlong", "long long", "long long int", "signed long long", "signed long long int",
    "int64", "int64_t", "ulonglong", "unsigned long long", "unsigned long long int", "uint64",
    "uint64_t", "block",
};

static vrc_result fail(const nrrd_header *h, vrc_result rc, const char *what)
{
    return vrc__error(rc, "%s: NRRD line %d: %s", h->lo->name, h->line, what);
}

/* Copy [s, s+n) into buf, collapsing runs of blanks to one space and
 * trimming both ends. */
static int copy_value(char *buf, size_t cap, const char *s, size_t n)
{
    size_t i, o = 0;
    int space = 0;
    for (i = 0; i < n; i++) {
        char c = s[i];
        if (c == ' ' || c == '\t') {
            space = o > 0;
            continue;
        }
        if (space) {
            if (o + 1 >= cap) return 0;
            buf[o++] = ' ';
            space = 0;
        }
        if (o + 1 >= cap) return 0;
        buf[o++] = c;
    }
    buf[o] = 0;
    return 1;
}

static int parse_long(const char **p, long *out)
{
    char *end;
    long v;
    while (**p == ' ') (*p)++;
    if (!**p) return 0;
    errno = 0;
    v = strtol(*p, &end, 10);
    if (end == *p || errno == ERANGE || (*end && *end != ' ')) return 0;
    *p = end;
    *out = v;
    return 1;
}

/* A number ending at a blank, the end or one of the `stops`. */
static int parse_double(const char **p, double *out, const char *stops)
{
    char *end;
    double v;
    while (**p == ' ') (*p)++;
    if (!**p) return 0;
    v = strtod(*p, &end);
    if (end == *p || (*end && *end != ' ' && !strchr(stops, *end))) return 0;
    *p = end;
    *out = v;
    return 1;
}

static vrc_result parse_sizes(nrrd_header *h, const char *v)
{
    long x;
    h->n_sizes = 0;
    while (*v) {
        if (!parse_long(&v, &x)) return fail(h, VRC_EFORMAT, "'sizes' must be whole numbers");
        if (x < 1 || x > 0x7fffffffL) return fail(h, VRC_EFORMAT, "'sizes' must be in 1..2^31-1");
        if (h->n_sizes == MAX_AXES) return fail(h, VRC_EFORMAT, "'sizes' has too many values");
        h->sizes[h->n_sizes++] = x;
        while (*v == ' ') v++;
    }
    return VRC_OK;
}

static vrc_result parse_spacings(nrrd_header *h, const char *v)
{
    double x;
    h->n_spacings = 0;
    while (*v) {
        while (*v == ' ') v++;
        if (vrc__strn_ieq(v, 3, "nan") && (v[3] == 0 || v[3] == ' ')) {
            x = 0; /* unknown: 1 */
            v += 3;
        } else {
            if (!parse_double(&v, &x, "")) x = 0;
            x = fabs(x); /* a negative spacing flips an axis; vrc keeps the size */
            if (!(x > 0 && x < 1e30))
                return fail(h, VRC_EFORMAT, "'spacings' must be non-zero finite numbers or nan");
        }
        if (h->n_spacings == MAX_AXES) return fail(h, VRC_EFORMAT, "'spacings' has too many values");
        h->spacings[h->n_spacings++] = x;
        while (*v == ' ') v++;
    }
    return VRC_OK;
}

/* "(a,b,c) (d,e,f) none ..." -> vector lengths. */
static vrc_result parse_dirs(nrrd_header *h, const char *v)
{
    h->n_dirs = 0;
    while (*v) {
        double len2 = 0, x;
        int n = 0;
        while (*v == ' ') v++;
        if (h->n_dirs == MAX_AXES)
            return fail(h, VRC_EFORMAT, "'space directions' has too many vectors");
        if (vrc__strn_ieq(v, 4, "none") && (v[4] == 0 || v[4] == ' ')) {
            h->dir_len[h->n_dirs++] = 0;
            v += 4;
            continue;
        }
        if (*v != '(') return fail(h, VRC_EFORMAT, "'space directions' expects (x,y,z) vectors or none");
        v++;
        for (;;) {
            if (!parse_double(&v, &x, ",)") || !isfinite(x) || n == 3)
                return fail(h, VRC_EFORMAT, "'space directions' has a malformed vector");
            len2 += x * x;
            n++;
            while (*v == ' ') v++;
            if (*v == ',') {
                v++;
                continue;
            }
            if (*v == ')') break;
            return fail(h, VRC_EFORMAT, "'space directions' has a malformed vector");
        }
        v++;
        if (!(len2 > 0 && sqrt(len2) < 1e30))
            return fail(h, VRC_EFORMAT, "'space directions' has a zero-length vector");
        h->dir_len[h->n_dirs++] = sqrt(len2);
    }
    return VRC_OK;
}

static vrc_result parse_field(nrrd_header *h, const char *name, size_t name_len, const char *val,
                              size_t val_len)
{
    char v[MAX_VALUE], msg[160];
    int field = -1;
    size_t i;
    const char *p;
    long x;

    for (i = 0; i < sizeof fields / sizeof fields[0]; i++)
        if (vrc__strn_ieq(name, name_len, fields[i].name)) {
            field = fields[i].field;
            break;
        }
    if (field < 0) {
        snprintf(msg, sizeof msg, "unknown field '%.*s'", (int)(name_len > 60 ? 60 : name_len), name);
        return fail(h, VRC_EFORMAT, msg);
    }
    if (field == F_IGNORED) return VRC_OK;
    if (h->seen & (1u << field)) {
        snprintf(msg, sizeof msg, "field '%s' repeats line %d", fields[i].name, h->line_of[field]);
        return fail(h, VRC_EFORMAT, msg);
    }
    h->seen |= 1u << field;
    h->line_of[field] = h->line;
    if (!copy_value(v, sizeof v, val, val_len)) return fail(h, VRC_EFORMAT, "value too long");
    p = v;

    switch (field) {
    case F_TYPE:
        for (i = 0; i < sizeof types / sizeof types[0]; i++)
            if (vrc__strn_ieq(v, strlen(v), types[i].name)) {
                h->type = types[i].type;
                return VRC_OK;
            }
        for (i = 0; i < sizeof unsupported_types / sizeof unsupported_types[0]; i++)
            if (vrc__strn_ieq(v, strlen(v), unsupported_types[i])) {
                h->type_unsupported = 1;
                snprintf(h->type_name, sizeof h->type_name, "%.60s", v); /* a known name: short */
                return VRC_OK;
            }
        snprintf(msg, sizeof msg, "unknown type '%.60s'", v);
        return fail(h, VRC_EFORMAT, msg);
    case F_DIMENSION:
        if (!parse_long(&p, &h->dimension) || *p || h->dimension < 1 || h->dimension > MAX_AXES)
            return fail(h, VRC_EFORMAT, "'dimension' must be a whole number in 1..16");
        return VRC_OK;
    case F_SIZES: return parse_sizes(h, v);
    case F_SPACINGS: return parse_spacings(h, v);
    case F_DIRS: return parse_dirs(h, v);
    case F_ENDIAN:
        if (vrc__strn_ieq(v, strlen(v), "little")) h->endian = 1;
        else if (vrc__strn_ieq(v, strlen(v), "big")) h->endian = 2;
        else return fail(h, VRC_EFORMAT, "'endian' must be little or big");
        return VRC_OK;
    case F_ENCODING:
        if (vrc__strn_ieq(v, strlen(v), "raw")) h->encoding = 1;
        else if (vrc__strn_ieq(v, strlen(v), "gzip") || vrc__strn_ieq(v, strlen(v), "gz"))
            h->encoding = 2;
        else if (vrc__strn_ieq(v, strlen(v), "ascii") || vrc__strn_ieq(v, strlen(v), "text") ||
                 vrc__strn_ieq(v, strlen(v), "txt") || vrc__strn_ieq(v, strlen(v), "hex") ||
                 vrc__strn_ieq(v, strlen(v), "bzip2") || vrc__strn_ieq(v, strlen(v), "bz2")) {
            snprintf(msg, sizeof msg, "encoding '%.20s' is not supported (raw and gzip are)", v);
            return fail(h, VRC_EUNSUPPORTED, msg);
        } else {
            snprintf(msg, sizeof msg, "unknown encoding '%.60s'", v);
            return fail(h, VRC_EFORMAT, msg);
        }
        return VRC_OK;
    case F_BYTE_SKIP:
        if (!parse_long(&p, &x) || *p || x < -1)
            return fail(h, VRC_EFORMAT, "'byte skip' must be a whole number >= -1");
        h->byte_skip = x;
        return VRC_OK;
    case F_LINE_SKIP:
        if (!parse_long(&p, &x) || *p || x < 0)
            return fail(h, VRC_EFORMAT, "'line skip' must be a whole number >= 0");
        h->line_skip = x;
        return VRC_OK;
    case F_DATA_FILE:
        if (!v[0]) return fail(h, VRC_EFORMAT, "'data file' is empty");
        if (strchr(v, ' ') || vrc__strn_ieq(v, strlen(v), "LIST"))
            return fail(h, VRC_EUNSUPPORTED, "'data file' lists several files; vrc reads one");
        memcpy(h->data_file, v, strlen(v) + 1);
        return VRC_OK;
    }
    return VRC_OK;
}

/* Check the fields against each other; fill the voxel description. */
static vrc_result check_header(nrrd_header *h, vrc__vdesc *d)
{
    const char *name = h->lo->name;
    int a;
    if (!(h->seen & (1u << F_TYPE))) return vrc__error(VRC_EFORMAT, "%s: NRRD header has no 'type'", name);
    if (!(h->seen & (1u << F_DIMENSION)))
        return vrc__error(VRC_EFORMAT, "%s: NRRD header has no 'dimension'", name);
    if (!(h->seen & (1u << F_SIZES))) return vrc__error(VRC_EFORMAT, "%s: NRRD header has no 'sizes'", name);
    if (!(h->seen & (1u << F_ENCODING)))
        return vrc__error(VRC_EFORMAT, "%s: NRRD header has no 'encoding'", name);
    if (h->n_sizes != h->dimension)
        return vrc__error(VRC_EFORMAT, "%s: NRRD line %d: 'sizes' has %d values for dimension %ld",
                          name, h->line_of[F_SIZES], h->n_sizes, h->dimension);
    if ((h->seen & (1u << F_SPACINGS)) && h->n_spacings != h->dimension)
        return vrc__error(VRC_EFORMAT, "%s: NRRD line %d: 'spacings' has %d values for dimension %ld",
                          name, h->line_of[F_SPACINGS], h->n_spacings, h->dimension);
    if ((h->seen & (1u << F_DIRS)) && h->n_dirs != h->dimension)
        return vrc__error(VRC_EFORMAT,
                          "%s: NRRD line %d: 'space directions' has %d entries for dimension %ld",
                          name, h->line_of[F_DIRS], h->n_dirs, h->dimension);
    if ((h->seen & (1u << F_DIRS)) && (h->seen & (1u << F_SPACINGS)))
        return vrc__error(VRC_EFORMAT, "%s: NRRD lines %d and %d: both 'spacings' and 'space directions'",
                          name, h->line_of[F_SPACINGS], h->line_of[F_DIRS]);
    if (h->type_unsupported)
        return vrc__error(VRC_EUNSUPPORTED, "%s: NRRD line %d: type '%s' is not supported (8, 16 and "
                          "32-bit integers, float and double are)", name, h->line_of[F_TYPE], h->type_name);
    if (h->dimension != 3)
        return vrc__error(VRC_EUNSUPPORTED, "%s: NRRD line %d: dimension %ld; vrc reads 3-D scalar volumes only",
                          name, h->line_of[F_DIMENSION], h->dimension);
    if (vrc__file_voxel_size(h->type) > 1 && !h->endian)
        return vrc__error(VRC_EFORMAT, "%s: NRRD header has no 'endian', required for type '%s'",
                          name, vrc_file_voxel_type_name(h->type));
    if (h->byte_skip == -1 && h->encoding != 1)
        return vrc__error(VRC_EFORMAT, "%s: NRRD line %d: 'byte skip: -1' needs raw encoding", name,
                          h->line_of[F_BYTE_SKIP]);
    memset(d, 0, sizeof *d);
    d->type = h->type;
    d->big_endian = h->endian == 2;
    for (a = 0; a < 3; a++) {
        d->dims[a] = (int32_t)h->sizes[a];
        if (h->seen & (1u << F_DIRS)) d->spacing[a] = h->dir_len[a];
        else if (h->seen & (1u << F_SPACINGS)) d->spacing[a] = h->spacings[a];
    }
    return VRC_OK;
}

/* The voxels from a data blob: line skip, byte skip, decoding. */
static vrc_result read_payload(vrc_volume **out, const nrrd_header *h, const vrc__vdesc *d,
                               const char *where, const unsigned char *p, size_t n)
{
    size_t need, k;
    long lines;
    vrc_result rc = vrc__vdesc_bytes(h->lo, d, &need);
    if (rc != VRC_OK) return rc;
    for (lines = 0; lines < h->line_skip; lines++) {
        const unsigned char *nl = (const unsigned char *)memchr(p, '\n', n);
        if (!nl)
            return vrc__error(VRC_EFORMAT, "%s: 'line skip: %ld', but the data has only %ld lines",
                              where, h->line_skip, lines);
        k = (size_t)(nl - p) + 1;
        p += k;
        n -= k;
    }
    if (h->encoding == 1) {
        if (h->byte_skip == -1) {
            if (n < need)
                return vrc__error(VRC_EFORMAT, "%s: %zu bytes of data, %zu needed", where, n, need);
            p += n - need;
            n = need;
        } else {
            if ((uint64_t)h->byte_skip > n)
                return vrc__error(VRC_EFORMAT, "%s: 'byte skip: %ld' passes the end of the data (%zu bytes)",
                                  where, h->byte_skip, n);
            p += h->byte_skip;
            n -= (size_t)h->byte_skip;
            if (n < need)
                return vrc__error(VRC_EFORMAT, "%s: truncated: %zu bytes of voxel data, %zu needed", where,
                                  n, need);
            if (n > need)
                return vrc__error(VRC_EFORMAT, "%s: %zu bytes follow the %zu bytes of voxel data", where,
                                  n - need, need);
        }
        return vrc__volume_from_bytes(out, h->lo, d, p, n, NULL);
    } else {
        unsigned char *buf = (unsigned char *)vrc__malloc(need);
        if (!buf) return vrc__error(VRC_ENOMEM, "%s: out of memory (%zu bytes)", where, need);
        rc = vrc__inflate_exact(where, p, n, (uint64_t)h->byte_skip, buf, need);
        if (rc != VRC_OK) {
            free(buf);
            return rc;
        }
        return vrc__volume_from_bytes(out, h->lo, d, buf, need, buf);
    }
}

vrc_result vrc__volume_parse_nrrd(vrc_volume **out, const unsigned char *data, size_t size,
                                  const vrc__vload *lo)
{
    nrrd_header *h;
    vrc__vdesc d;
    const char *s = (const char *)data;
    size_t pos = 0, data_start = 0;
    int ended = 0;
    vrc_result rc = VRC_OK;

    h = (nrrd_header *)vrc__calloc(1, sizeof *h);
    if (!h) return vrc__error(VRC_ENOMEM, "%s: out of memory", lo->name);
    h->lo = lo;

    while (pos < size && rc == VRC_OK) {
        const char *line = s + pos, *nl = (const char *)memchr(line, '\n', size - pos);
        size_t len = nl ? (size_t)(nl - line) : size - pos, colon;
        pos += len + (nl ? 1 : 0);
        h->line++;
        if (len > 0 && line[len - 1] == '\r') len--;
        if (memchr(line, 0, len)) {
            rc = fail(h, VRC_EFORMAT, "NUL byte in the header");
            break;
        }
        if (h->line == 1) {
            if (len == 8 && memcmp(line, "NRRD000", 7) == 0 && line[7] >= '1' && line[7] <= '5') continue;
            if (len == 9 && memcmp(line, "NRRD00.01", 9) == 0) continue;
            if (len >= 4 && memcmp(line, "NRRD", 4) == 0)
                rc = fail(h, VRC_EFORMAT, "unknown NRRD magic (NRRD0001..NRRD0005 are read)");
            else
                rc = fail(h, VRC_EFORMAT, "not a NRRD file (no NRRD magic)");
            break;
        }
        if (len == 0) {
            /* The blank line ends the header; attached data follows. */
            ended = 1;
            data_start = pos;
            break;
        }
        if (line[0] == '#') continue;
        for (colon = 0; colon < len && line[colon] != ':'; colon++) {}
        if (colon == len) {
            rc = fail(h, VRC_EFORMAT, "expected 'field: value'");
            break;
        }
        if (colon + 1 < len && line[colon + 1] == '=') continue; /* key:=value */
        rc = parse_field(h, line, colon, line + colon + 1, len - colon - 1);
    }
    if (rc == VRC_OK && h->line == 0) rc = vrc__error(VRC_EFORMAT, "%s: empty NRRD file", lo->name);
    if (rc == VRC_OK) rc = check_header(h, &d);
    if (rc == VRC_OK) {
        size_t need;
        rc = vrc__vdesc_bytes(lo, &d, &need);
    }
    if (rc == VRC_OK && h->data_file[0]) {
        char *path, *where;
        unsigned char *file = NULL;
        size_t fsize = 0;
        if (!lo->base_dir) {
            rc = vrc__error(VRC_EUNSUPPORTED,
                            "%s: NRRD line %d: detached data file '%s' needs a base folder "
                            "(vrc_volume_load_options.base_dir)",
                            lo->name, h->line_of[F_DATA_FILE], h->data_file);
        } else if (!(path = vrc__path_join(lo->base_dir, h->data_file))) {
            rc = vrc__error(VRC_ENOMEM, "%s: out of memory", lo->name);
        } else {
            size_t need = 0;
            uint64_t limit;
            vrc__vdesc_bytes(lo, &d, &need);
            limit = (uint64_t)need + VRC__HEADER_SLACK + (h->byte_skip > 0 ? (uint64_t)h->byte_skip : 0);
            if (h->byte_skip == -1) limit = UINT64_MAX;
            rc = vrc__read_file(path, limit, &file, &fsize);
            where = path;
            if (rc == VRC_OK) {
                rc = read_payload(out, h, &d, where, file, fsize);
                free(file);
            }
            free(path);
        }
    } else if (rc == VRC_OK) {
        if (!ended)
            rc = vrc__error(VRC_EFORMAT,
                            "%s: NRRD header ends at line %d without a blank line and names no data file",
                            lo->name, h->line);
        else
            rc = read_payload(out, h, &d, lo->name, data + data_start, size - data_start);
    }
    free(h);
    return rc;
}
