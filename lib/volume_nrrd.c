/* lib/volume_nrrd.c - NRRD reader (attached .nrrd and detached .nhdr),
 * following the format definition of teem's nrrd (magics NRRD0001..5). */
#include "volume_readers.h"
#include "decompress.h"
#include "file_open.h"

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
    double dirs[MAX_AXES][3];        /* the vectors of 'space directions' */
    int dir_comps;                   /* components of each vector */
    uint32_t space;                  /* a vrc_space */
    int space_dim;                   /* 0 = not given */
    int flip_x;                      /* left-anterior-superior: negate x into RAS */
    int n_origin;
    double origin[3];
    int endian;                      /* 0 unset, 1 little, 2 big */
    int encoding;                    /* 0 unset, then an ENC_ value */
    long byte_skip;
    long line_skip;
    /* 'data file': one name (n_list 0), a LIST of names (in `list`), or a
     * printf form 'name%03d.raw min max step' (fn_step != 0); subdim is the
     * dimension of what each file holds (0 = dimension - 1). */
    char data_file[MAX_VALUE];
    int list_mode;                   /* the lines after 'data file: LIST' are names */
    char **list;
    size_t n_list, cap_list;
    long fn_min, fn_max, fn_step;
    long subdim;
    unsigned seen;                   /* bit per field, to refuse repeats */
    int line_of[32];                 /* the line of each field */
} nrrd_header;

enum { ENC_RAW = 1, ENC_GZIP, ENC_BZIP2, ENC_ASCII };

enum {
    F_TYPE, F_DIMENSION, F_SIZES, F_SPACINGS, F_DIRS, F_ENDIAN, F_ENCODING, F_BYTE_SKIP,
    F_LINE_SKIP, F_DATA_FILE, F_SPACE, F_SPACE_DIM, F_ORIGIN, F_IGNORED
};

static const struct { const char *name; int field; } fields[] = {
    { "type", F_TYPE }, { "dimension", F_DIMENSION }, { "sizes", F_SIZES },
    { "spacings", F_SPACINGS }, { "space directions", F_DIRS }, { "endian", F_ENDIAN },
    { "encoding", F_ENCODING }, { "byte skip", F_BYTE_SKIP }, { "byteskip", F_BYTE_SKIP },
    { "line skip", F_LINE_SKIP }, { "lineskip", F_LINE_SKIP }, { "data file", F_DATA_FILE },
    { "datafile", F_DATA_FILE }, { "space", F_SPACE }, { "space dimension", F_SPACE_DIM },
    { "space origin", F_ORIGIN },
    /* Standard fields that do not change the voxels vrc reads. */
    { "content", F_IGNORED }, { "space units", F_IGNORED }, { "kinds", F_IGNORED },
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
/* "(x,y,z)" at *v into out[0..n); 0 if malformed. */
static int parse_vector(const char **pv, double *out, int cap, int *n)
{
    const char *v = *pv;
    double x;
    *n = 0;
    while (*v == ' ') v++;
    if (*v != '(') return 0;
    v++;
    for (;;) {
        if (!parse_double(&v, &x, ",)") || !isfinite(x) || *n == cap) return 0;
        out[(*n)++] = x;
        while (*v == ' ') v++;
        if (*v == ',') {
            v++;
            continue;
        }
        if (*v == ')') break;
        return 0;
    }
    *pv = v + 1;
    return 1;
}

static vrc_result parse_dirs(nrrd_header *h, const char *v)
{
    h->n_dirs = 0;
    while (*v) {
        double len2 = 0, c[3];
        int n = 0, k;
        while (*v == ' ') v++;
        if (h->n_dirs == MAX_AXES)
            return fail(h, VRC_EFORMAT, "'space directions' has too many vectors");
        if (vrc__strn_ieq(v, 4, "none") && (v[4] == 0 || v[4] == ' ')) {
            h->dir_len[h->n_dirs++] = 0;
            v += 4;
            continue;
        }
        if (*v != '(') return fail(h, VRC_EFORMAT, "'space directions' expects (x,y,z) vectors or none");
        if (!parse_vector(&v, c, 3, &n))
            return fail(h, VRC_EFORMAT, "'space directions' has a malformed vector (3 numbers are read)");
        if (h->dir_comps && n != h->dir_comps)
            return fail(h, VRC_EFORMAT, "'space directions' vectors differ in length");
        h->dir_comps = n;
        for (k = 0; k < 3; k++) {
            h->dirs[h->n_dirs][k] = k < n ? c[k] : 0.0;
            len2 += k < n ? c[k] * c[k] : 0.0;
        }
        if (!(len2 > 0 && sqrt(len2) < 1e30))
            return fail(h, VRC_EFORMAT, "'space directions' has a zero-length vector");
        h->dir_len[h->n_dirs++] = sqrt(len2);
    }
    return VRC_OK;
}

/* A printf form's one conversion: %d, %Nd or %0Nd ("%%" is a literal %).
 * Returns 1 with the conversion's position and width, 0 if the name has
 * none, -1 if it has more than one or another conversion. */
static int find_conversion(const char *f, size_t *at, size_t *len, int *width, int *zero)
{
    size_t i;
    int found = 0;
    for (i = 0; f[i]; i++) {
        size_t j = i + 1;
        int w = 0, z = 0;
        if (f[i] != '%') continue;
        if (f[j] == '%') {
            i = j;
            continue;
        }
        if (f[j] == '0') {
            z = 1;
            j++;
        }
        while (f[j] >= '0' && f[j] <= '9' && w < 100) w = w * 10 + (f[j++] - '0');
        if (f[j] != 'd' || found || w >= 100) return -1;
        found = 1;
        *at = i;
        *len = j + 1 - i;
        *width = w;
        *zero = z;
        i = j;
    }
    return found;
}

/* The name of file `index` (counting from 0) of a printf form into out;
 * 0 if it does not fit. */
static int format_name(const nrrd_header *h, long index, char *out, size_t cap)
{
    size_t at = 0, len = 0, o = 0, i;
    int width = 0, zero = 0, n;
    char num[64];
    long value = h->fn_min + index * h->fn_step;
    find_conversion(h->data_file, &at, &len, &width, &zero);
    n = snprintf(num, sizeof num, zero ? "%0*ld" : "%*ld", width, value);
    if (n < 0 || (size_t)n >= sizeof num) return 0;
    for (i = 0; h->data_file[i]; i++) {
        const char *piece = NULL;
        size_t pl = 1;
        char c = h->data_file[i];
        if (i == at) {
            piece = num;
            pl = (size_t)n;
            i += len - 1;
        } else if (c == '%' && h->data_file[i + 1] == '%') {
            i++;
        }
        if (o + pl + 1 > cap) return 0;
        if (piece) memcpy(out + o, piece, pl);
        else out[o] = c;
        o += pl;
    }
    out[o] = 0;
    return 1;
}

static vrc_result parse_data_file(nrrd_header *h, const char *v)
{
    char tok[MAX_VALUE];
    const char *p = v, *sp = strchr(v, ' ');
    size_t at, len;
    int width, zero, conv;
    long nums[4];
    int n = 0;

    if (!v[0]) return fail(h, VRC_EFORMAT, "'data file' is empty");
    /* "LIST [subdim]": the names follow, one a line, to the end of the header */
    if (vrc__strn_ieq(v, sp ? (size_t)(sp - v) : strlen(v), "LIST")) {
        h->list_mode = 1;
        if (sp) {
            p = sp;
            if (!parse_long(&p, &h->subdim) || *p || h->subdim < 1)
                return fail(h, VRC_EFORMAT, "'data file: LIST' takes one optional sub-dimension, a whole number >= 1");
        }
        return VRC_OK;
    }
    /* "name%03d.raw min max step [subdim]" */
    if (sp && (size_t)(sp - v) < sizeof tok) {
        memcpy(tok, v, (size_t)(sp - v));
        tok[sp - v] = 0;
        conv = find_conversion(tok, &at, &len, &width, &zero);
        if (conv != 0) {
            if (conv < 0)
                return fail(h, VRC_EFORMAT, "'data file' format needs exactly one %d conversion (such as %03d)");
            p = sp;
            while (*p && n < 4) {
                if (!parse_long(&p, &nums[n])) break;
                n++;
                while (*p == ' ') p++;
            }
            if (*p || n < 3)
                return fail(h, VRC_EFORMAT, "'data file' format form is 'name%d min max step [subdim]'");
            if (nums[2] == 0 || (nums[2] > 0 && nums[1] < nums[0]) || (nums[2] < 0 && nums[1] > nums[0]) ||
                labs(nums[0]) > 0x7fffffffL || labs(nums[1]) > 0x7fffffffL)
                return fail(h, VRC_EFORMAT, "'data file' min, max and step do not count from min to max");
            if (n == 4 && nums[3] < 1) return fail(h, VRC_EFORMAT, "'data file' sub-dimension must be >= 1");
            memcpy(h->data_file, tok, strlen(tok) + 1);
            h->fn_min = nums[0];
            h->fn_max = nums[1];
            h->fn_step = nums[2];
            h->subdim = n == 4 ? nums[3] : 0;
            return VRC_OK;
        }
    }
    memcpy(h->data_file, v, strlen(v) + 1);
    return VRC_OK;
}

/* One name of a 'data file: LIST'. */
static vrc_result add_list_name(nrrd_header *h, const char *line, size_t len)
{
    char *name;
    while (len > 0 && (line[len - 1] == ' ' || line[len - 1] == '\t')) len--;
    while (len > 0 && (*line == ' ' || *line == '\t')) line++, len--;
    if (len == 0) return VRC_OK;
    if (len >= MAX_VALUE) return fail(h, VRC_EFORMAT, "data file name too long");
    if (h->n_list == h->cap_list) {
        size_t cap = h->cap_list ? h->cap_list * 2 : 64;
        char **l = (char **)vrc__realloc_array(h->list, cap, sizeof *l);
        if (!l) return vrc__error(VRC_ENOMEM, "%s: out of memory", h->lo->name);
        h->list = l;
        h->cap_list = cap;
    }
    name = (char *)vrc__malloc(len + 1);
    if (!name) return vrc__error(VRC_ENOMEM, "%s: out of memory", h->lo->name);
    memcpy(name, line, len);
    name[len] = 0;
    h->list[h->n_list++] = name;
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
        if (vrc__strn_ieq(v, strlen(v), "raw")) h->encoding = ENC_RAW;
        else if (vrc__strn_ieq(v, strlen(v), "gzip") || vrc__strn_ieq(v, strlen(v), "gz"))
            h->encoding = ENC_GZIP;
        else if (vrc__strn_ieq(v, strlen(v), "bzip2") || vrc__strn_ieq(v, strlen(v), "bz2"))
            h->encoding = ENC_BZIP2;
        else if (vrc__strn_ieq(v, strlen(v), "ascii") || vrc__strn_ieq(v, strlen(v), "text") ||
                 vrc__strn_ieq(v, strlen(v), "txt"))
            h->encoding = ENC_ASCII;
        else if (vrc__strn_ieq(v, strlen(v), "hex")) {
            return fail(h, VRC_EUNSUPPORTED, "encoding 'hex' is not supported (raw, gzip, bzip2 and ascii are)");
        } else {
            snprintf(msg, sizeof msg, "unknown encoding '%.60s'", v);
            return fail(h, VRC_EFORMAT, msg);
        }
        return VRC_OK;
    case F_SPACE: {
        /* the 3-D spaces of the format; LAS is RAS with x negated */
        static const struct { const char *a, *b; uint32_t space; int flip_x; } spaces[] = {
            { "right-anterior-superior", "RAS", VRC_SPACE_RAS, 0 },
            { "left-anterior-superior", "LAS", VRC_SPACE_RAS, 1 },
            { "left-posterior-superior", "LPS", VRC_SPACE_LPS, 0 },
            { "scanner-xyz", "scanner-xyz", VRC_SPACE_UNKNOWN, 0 },
            { "3D-right-handed", "3D-right-handed", VRC_SPACE_UNKNOWN, 0 },
            { "3D-left-handed", "3D-left-handed", VRC_SPACE_UNKNOWN, 0 },
        };
        for (i = 0; i < sizeof spaces / sizeof spaces[0]; i++)
            if (vrc__strn_ieq(v, strlen(v), spaces[i].a) || vrc__strn_ieq(v, strlen(v), spaces[i].b)) {
                h->space = spaces[i].space;
                h->flip_x = spaces[i].flip_x;
                h->space_dim = 3;
                return VRC_OK;
            }
        snprintf(msg, sizeof msg, "space '%.60s' is not supported (RAS, LAS, LPS, scanner-xyz, "
                 "3D-right-handed and 3D-left-handed are)", v);
        return fail(h, VRC_EUNSUPPORTED, msg);
    }
    case F_SPACE_DIM:
        if (!parse_long(&p, &x) || *p || x < 1)
            return fail(h, VRC_EFORMAT, "'space dimension' must be a whole number >= 1");
        if (x != 3) return fail(h, VRC_EUNSUPPORTED, "'space dimension' must be 3 (a 3-D world)");
        h->space_dim = 3;
        return VRC_OK;
    case F_ORIGIN: {
        int n;
        if (!parse_vector(&p, h->origin, 3, &n) || (*p && *p != ' '))
            return fail(h, VRC_EFORMAT, "'space origin' must be a vector (x,y,z)");
        h->n_origin = n;
        return VRC_OK;
    }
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
        return parse_data_file(h, v);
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
    if (h->dimension == 2)
        return vrc__error(VRC_EUNSUPPORTED,
                          "%s: NRRD line %d: dimension 2 is a 2-D image; vrc renders 3-D volumes (stack the "
                          "slices into one file of dimension 3, or keep one file per slice and list them "
                          "with 'data file: LIST' or 'data file: slice%%03d.raw 0 N-1 1' under dimension 3)",
                          name, h->line_of[F_DIMENSION]);
    if (h->dimension == 4) {
        int unit = -1;
        for (a = 0; a < 4; a++)
            if (h->sizes[a] == 1) unit = a;
        if (unit >= 0)
            return vrc__error(VRC_EUNSUPPORTED,
                              "%s: NRRD line %d: dimension 4 with axis %d of size 1; write it as dimension 3 "
                              "without that axis (its sizes, spacings or space directions dropped)",
                              name, h->line_of[F_DIMENSION], unit);
        return vrc__error(VRC_EUNSUPPORTED,
                          "%s: NRRD line %d: dimension 4 (sizes %ld %ld %ld %ld) holds several volumes or "
                          "components; vrc renders one 3-D scalar volume: extract one first (e.g. 'unu "
                          "slice -a 0 -p 0' for the first component, or -a 3 for a time point)",
                          name, h->line_of[F_DIMENSION], h->sizes[0], h->sizes[1], h->sizes[2], h->sizes[3]);
    }
    if (h->dimension != 3)
        return vrc__error(VRC_EUNSUPPORTED, "%s: NRRD line %d: dimension %ld; vrc reads 3-D scalar volumes only",
                          name, h->line_of[F_DIMENSION], h->dimension);
    if (vrc__file_voxel_size(h->type) > 1 && !h->endian && h->encoding != ENC_ASCII)
        return vrc__error(VRC_EFORMAT, "%s: NRRD header has no 'endian', required for type '%s'",
                          name, vrc_file_voxel_type_name(h->type));
    if (h->byte_skip == -1 && h->encoding != ENC_RAW)
        return vrc__error(VRC_EFORMAT, "%s: NRRD line %d: 'byte skip: -1' needs raw encoding", name,
                          h->line_of[F_BYTE_SKIP]);
    if ((h->seen & (1u << F_DIRS)) && h->dir_comps != 3)
        return vrc__error(VRC_EUNSUPPORTED, "%s: NRRD line %d: 'space directions' vectors have %d components; "
                          "vrc reads a 3-D world", name, h->line_of[F_DIRS], h->dir_comps);
    if ((h->seen & (1u << F_ORIGIN)) && h->n_origin != 3)
        return vrc__error(VRC_EFORMAT, "%s: NRRD line %d: 'space origin' has %d components, 3 expected", name,
                          h->line_of[F_ORIGIN], h->n_origin);
    if ((h->seen & (1u << F_DATA_FILE)) && h->subdim > 3)
        return vrc__error(VRC_EFORMAT, "%s: NRRD line %d: 'data file' sub-dimension %ld exceeds the dimension 3",
                          name, h->line_of[F_DATA_FILE], h->subdim);
    if (h->list_mode && h->n_list == 0)
        return vrc__error(VRC_EFORMAT, "%s: NRRD line %d: 'data file: LIST' names no files", name,
                          h->line_of[F_DATA_FILE]);
    memset(d, 0, sizeof *d);
    d->type = h->type;
    d->big_endian = h->endian == 2;
    if (h->encoding == ENC_ASCII) {
        /* text is decoded to host order */
        const uint16_t one = 1;
        d->big_endian = *(const unsigned char *)&one == 0;
    }
    d->space = h->space;
    for (a = 0; a < 3; a++) {
        d->dims[a] = (int32_t)h->sizes[a];
        if (h->seen & (1u << F_DIRS)) d->spacing[a] = h->dir_len[a];
        else if (h->seen & (1u << F_SPACINGS)) d->spacing[a] = h->spacings[a];
    }
    if ((h->seen & (1u << F_DIRS)) && h->dir_len[0] > 0 && h->dir_len[1] > 0 && h->dir_len[2] > 0) {
        /* the index-to-world map; LAS comes in as RAS */
        d->has_geometry = 1;
        for (a = 0; a < 3; a++) {
            int k;
            for (k = 0; k < 3; k++) d->directions[3 * a + k] = h->dirs[a][k];
            d->origin[a] = h->n_origin == 3 ? h->origin[a] : 0.0;
            if (h->flip_x) d->directions[3 * a] = -d->directions[3 * a];
        }
        if (h->flip_x) d->origin[0] = -d->origin[0];
    }
    return VRC_OK;
}

/* Skip the header's 'line skip' lines of a data blob. */
static vrc_result skip_lines(const nrrd_header *h, const char *where, const unsigned char **p, size_t *n)
{
    long lines;
    for (lines = 0; lines < h->line_skip; lines++) {
        const unsigned char *nl = (const unsigned char *)memchr(*p, '\n', *n);
        size_t k;
        if (!nl)
            return vrc__error(VRC_EFORMAT, "%s: 'line skip: %ld', but the data has only %ld lines",
                              where, h->line_skip, lines);
        k = (size_t)(nl - *p) + 1;
        *p += k;
        *n -= k;
    }
    return VRC_OK;
}

/* Raw bytes after 'byte skip': exactly `need` of them must remain (or the
 * last `need` with byte skip -1). */
static vrc_result raw_span(const nrrd_header *h, const char *where, const unsigned char **p, size_t *n,
                           size_t need)
{
    if (h->byte_skip == -1) {
        if (*n < need) return vrc__error(VRC_EFORMAT, "%s: %zu bytes of data, %zu needed", where, *n, need);
        *p += *n - need;
        *n = need;
        return VRC_OK;
    }
    if ((uint64_t)h->byte_skip > *n)
        return vrc__error(VRC_EFORMAT, "%s: 'byte skip: %ld' passes the end of the data (%zu bytes)", where,
                          h->byte_skip, *n);
    *p += h->byte_skip;
    *n -= (size_t)h->byte_skip;
    if (*n < need)
        return vrc__error(VRC_EFORMAT, "%s: truncated: %zu bytes of voxel data, %zu needed", where, *n, need);
    if (*n > need)
        return vrc__error(VRC_EFORMAT, "%s: %zu bytes follow the %zu bytes of voxel data", where, *n - need, need);
    return VRC_OK;
}

/* ASCII data: `count` numbers separated by blanks, line ends or commas,
 * stored in host order in the type's own width. */
static vrc_result ascii_into(const nrrd_header *h, const char *where, const unsigned char *p, size_t n,
                             unsigned char *dst, size_t count)
{
    size_t i = 0, k, vs = vrc__file_voxel_size(h->type);
    for (k = 0; k < count; k++) {
        char tok[80], *end;
        size_t len = 0;
        double v;
        while (i < n && (p[i] == ' ' || p[i] == '\t' || p[i] == '\r' || p[i] == '\n' || p[i] == ','))
            i++;
        while (i < n && !(p[i] == ' ' || p[i] == '\t' || p[i] == '\r' || p[i] == '\n' || p[i] == ',')) {
            if (len + 1 >= sizeof tok)
                return vrc__error(VRC_EFORMAT, "%s: ASCII value %zu is too long", where, k);
            tok[len++] = (char)p[i++];
        }
        if (len == 0)
            return vrc__error(VRC_EFORMAT, "%s: ASCII data ends after %zu of %zu values", where, k, count);
        tok[len] = 0;
        v = strtod(tok, &end);
        if (*end || end == tok)
            return vrc__error(VRC_EFORMAT, "%s: ASCII value %zu '%.40s' is not a number", where, k, tok);
        switch (h->type) {
        case VRC_FILE_VOXEL_F32: {
            float f = (float)v;
            if (!isfinite(v) || !isfinite(f))
                return vrc__error(VRC_EFORMAT, "%s: ASCII value %zu is not a finite float", where, k);
            memcpy(dst + k * vs, &f, 4);
            break;
        }
        case VRC_FILE_VOXEL_F64:
            if (!isfinite(v)) return vrc__error(VRC_EFORMAT, "%s: ASCII value %zu is not finite", where, k);
            memcpy(dst + k * vs, &v, 8);
            break;
        default: {
            static const double lo[] = { 0, 0, -128, 0, -32768, 0, -2147483648.0 };
            static const double hi[] = { 0, 255, 127, 65535, 32767, 4294967295.0, 2147483647.0 };
            if (v != floor(v) || !(v >= lo[h->type] && v <= hi[h->type]))
                return vrc__error(VRC_EFORMAT, "%s: ASCII value %zu '%.40s' is not a %s", where, k, tok,
                                  vrc_file_voxel_type_name(h->type));
            switch (h->type) {
            case VRC_FILE_VOXEL_U8: { uint8_t x = (uint8_t)v; memcpy(dst + k, &x, 1); break; }
            case VRC_FILE_VOXEL_I8: { int8_t x = (int8_t)v; memcpy(dst + k, &x, 1); break; }
            case VRC_FILE_VOXEL_U16: { uint16_t x = (uint16_t)v; memcpy(dst + 2 * k, &x, 2); break; }
            case VRC_FILE_VOXEL_I16: { int16_t x = (int16_t)v; memcpy(dst + 2 * k, &x, 2); break; }
            case VRC_FILE_VOXEL_U32: { uint32_t x = (uint32_t)v; memcpy(dst + 4 * k, &x, 4); break; }
            default: { int32_t x = (int32_t)v; memcpy(dst + 4 * k, &x, 4); break; }
            }
        }
        }
    }
    while (i < n && (p[i] == ' ' || p[i] == '\t' || p[i] == '\r' || p[i] == '\n' || p[i] == ',')) i++;
    if (i < n) return vrc__error(VRC_EFORMAT, "%s: more ASCII data follows the %zu values", where, count);
    return VRC_OK;
}

/* Decode one data blob (a whole file, or attached data) into exactly
 * `need` bytes at dst: line skip, byte skip, then the encoding. */
static vrc_result piece_into(const nrrd_header *h, const char *where, const unsigned char *p, size_t n,
                             unsigned char *dst, size_t need)
{
    vrc_result rc = skip_lines(h, where, &p, &n);
    if (rc != VRC_OK) return rc;
    switch (h->encoding) {
    case ENC_RAW:
        rc = raw_span(h, where, &p, &n, need);
        if (rc == VRC_OK) memcpy(dst, p, need);
        return rc;
    case ENC_GZIP: return vrc__inflate_exact(where, p, n, (uint64_t)h->byte_skip, dst, need);
    case ENC_BZIP2: return vrc__bunzip2_exact(where, p, n, (uint64_t)h->byte_skip, dst, need);
    default:
        if ((uint64_t)h->byte_skip > n)
            return vrc__error(VRC_EFORMAT, "%s: 'byte skip: %ld' passes the end of the data", where, h->byte_skip);
        return ascii_into(h, where, p + h->byte_skip, n - (size_t)h->byte_skip, dst,
                          need / vrc__file_voxel_size(h->type));
    }
}

/* The voxels from one data blob holding the whole volume. Raw data is
 * used in place. */
static vrc_result read_payload(vrc_volume **out, const nrrd_header *h, const vrc__vdesc *d,
                               const char *where, const unsigned char *p, size_t n)
{
    size_t need;
    unsigned char *buf;
    vrc_result rc = vrc__vdesc_bytes(h->lo, d, &need);
    if (rc != VRC_OK) return rc;
    if (h->encoding == ENC_RAW) {
        rc = skip_lines(h, where, &p, &n);
        if (rc == VRC_OK) rc = raw_span(h, where, &p, &n, need);
        if (rc != VRC_OK) return rc;
        return vrc__volume_from_bytes(out, h->lo, d, p, n, NULL);
    }
    buf = (unsigned char *)vrc__malloc(need);
    if (!buf) return vrc__error(VRC_ENOMEM, "%s: out of memory (%zu bytes)", where, need);
    rc = piece_into(h, where, p, n, buf, need);
    if (rc != VRC_OK) {
        free(buf);
        return rc;
    }
    return vrc__volume_from_bytes(out, h->lo, d, buf, need, buf);
}

/* How many files the 'data file' field names (0: the data is attached). */
static size_t data_file_count(const nrrd_header *h)
{
    if (h->list_mode) return h->n_list;
    if (h->fn_step != 0) return (size_t)((h->fn_max - h->fn_min) / h->fn_step) + 1;
    return h->data_file[0] ? 1 : 0;
}

/* The path of a detached file (named by index i of the field). */
static vrc_result data_file_path(const nrrd_header *h, size_t i, char **path)
{
    const vrc__vload *lo = h->lo;
    char name[MAX_VALUE + 64];
    *path = NULL;
    if (h->list_mode) snprintf(name, sizeof name, "%s", h->list[i]);
    else if (h->fn_step != 0) {
        if (!format_name(h, (long)i, name, sizeof name))
            return vrc__error(VRC_EFORMAT, "%s: NRRD line %d: data file name too long", lo->name,
                              h->line_of[F_DATA_FILE]);
    } else snprintf(name, sizeof name, "%s", h->data_file);
    if (!lo->base_dir)
        return vrc__error(VRC_EUNSUPPORTED,
                          "%s: NRRD line %d: detached data file '%s' needs a base folder "
                          "(vrc_volume_load_options.base_dir)",
                          lo->name, h->line_of[F_DATA_FILE], name);
    if (!(*path = vrc__path_join(lo->base_dir, name))) return vrc__error(VRC_ENOMEM, "%s: out of memory", lo->name);
    return VRC_OK;
}

/* Before the volume of a multi-file header is allocated: every file is
 * there, a regular file, and (raw data) holds at least its piece, so that a
 * small header naming missing or short files asks for no memory. */
static vrc_result check_data_files(const nrrd_header *h, size_t files, size_t piece)
{
    uint64_t need = (uint64_t)piece + (h->byte_skip > 0 ? (uint64_t)h->byte_skip : 0);
    vrc_result rc = VRC_OK;
    size_t i;
    for (i = 0; i < files && rc == VRC_OK; i++) {
        char *path;
        FILE *f = NULL;
        uint64_t size = 0;
        rc = data_file_path(h, i, &path);
        if (rc == VRC_OK) rc = vrc__file_open_read(h->lo->name, path, &f, &size);
        if (f) fclose(f);
        if (rc == VRC_OK && h->encoding == ENC_RAW && size < need) rc = VRC_EFORMAT;
        if (path) rc = vrc__data_file_error(rc, h->lo->name, "NRRD", h->line_of[F_DATA_FILE], path);
        free(path);
    }
    return rc;
}

/* Read a detached file (named by index i of the field) whole. */
static vrc_result read_data_file(const nrrd_header *h, size_t i, size_t piece, char **path,
                                 unsigned char **file, size_t *fsize)
{
    uint64_t limit;
    vrc_result rc = data_file_path(h, i, path);
    if (rc != VRC_OK) return rc;
    /* text takes more bytes than the values; compressed data fewer */
    if (!vrc__add_u64((uint64_t)piece, VRC__HEADER_SLACK, &limit) ||
        !vrc__add_u64(limit, h->byte_skip > 0 ? (uint64_t)h->byte_skip : 0, &limit) ||
        (h->encoding == ENC_ASCII && !vrc__add_u64(limit, (uint64_t)piece * 32, &limit)))
        limit = UINT64_MAX;
    /* byte skip -1: the last bytes are the voxels; read only those, so a
     * huge data file takes no more memory than they */
    if (h->byte_skip == -1) return vrc__read_file_tail(*path, (uint64_t)h->line_skip, piece, file, fsize);
    return vrc__read_file(*path, limit, file, fsize);
}

/* The voxels from the detached files, each holding one piece of
 * `subdim` dimensions (all of them when there is one file). */
static vrc_result read_detached(vrc_volume **out, const nrrd_header *h, const vrc__vdesc *d)
{
    const vrc__vload *lo = h->lo;
    size_t need, piece, pieces = 1, files = data_file_count(h), i;
    long subdim = h->subdim ? h->subdim : 2;
    unsigned char *buf = NULL;
    vrc_result rc = vrc__vdesc_bytes(lo, d, &need);
    int a;
    if (rc != VRC_OK) return rc;
    if (files == 1 && !h->subdim) subdim = 3;
    for (a = (int)subdim; a < 3; a++) pieces *= (size_t)d->dims[a];
    piece = need / pieces;
    if (files != pieces)
        return vrc__error(VRC_EFORMAT,
                          "%s: NRRD line %d: 'data file' names %zu files, but %d x %d x %d voxels in files of "
                          "%ld dimensions make %zu",
                          lo->name, h->line_of[F_DATA_FILE], files, (int)d->dims[0], (int)d->dims[1],
                          (int)d->dims[2], subdim, pieces);
    if (files == 1) {
        char *path;
        unsigned char *file = NULL;
        size_t fsize = 0;
        rc = read_data_file(h, 0, piece, &path, &file, &fsize);
        if (rc == VRC_OK && h->byte_skip == -1) rc = vrc__volume_from_bytes(out, lo, d, file, fsize, NULL); /* the tail: the voxels */
        else if (rc == VRC_OK) rc = read_payload(out, h, d, path, file, fsize);
        if (path) rc = vrc__data_file_error(rc, lo->name, "NRRD", h->line_of[F_DATA_FILE], path);
        free(file);
        free(path);
        return rc;
    }
    if ((rc = check_data_files(h, files, piece)) != VRC_OK) return rc;
    buf = (unsigned char *)vrc__malloc(need);
    if (!buf) return vrc__error(VRC_ENOMEM, "%s: out of memory (%zu bytes)", lo->name, need);
    for (i = 0; i < files && rc == VRC_OK; i++) {
        char *path;
        unsigned char *file = NULL;
        size_t fsize = 0;
        rc = read_data_file(h, i, piece, &path, &file, &fsize);
        if (rc == VRC_OK && h->byte_skip == -1) memcpy(buf + i * piece, file, piece); /* the tail: the voxels */
        else if (rc == VRC_OK) rc = piece_into(h, path, file, fsize, buf + i * piece, piece);
        if (path) rc = vrc__data_file_error(rc, lo->name, "NRRD", h->line_of[F_DATA_FILE], path);
        free(file);
        free(path);
    }
    if (rc != VRC_OK) {
        free(buf);
        return rc;
    }
    return vrc__volume_from_bytes(out, lo, d, buf, need, buf);
}

static void header_free(nrrd_header *h)
{
    size_t i;
    for (i = 0; i < h->n_list; i++) free(h->list[i]);
    free(h->list);
    free(h);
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
        if (h->list_mode) {
            /* after 'data file: LIST' every line to the end names a file */
            rc = add_list_name(h, line, len);
            continue;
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
    if (rc == VRC_OK && data_file_count(h) > 0) {
        rc = read_detached(out, h, &d);
    } else if (rc == VRC_OK) {
        if (!ended)
            rc = vrc__error(VRC_EFORMAT,
                            "%s: NRRD header ends at line %d without a blank line and names no data file",
                            lo->name, h->line);
        else
            rc = read_payload(out, h, &d, lo->name, data + data_start, size - data_start);
    }
    header_free(h);
    return rc;
}
