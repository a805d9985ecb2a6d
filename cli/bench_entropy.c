/* cli/bench_entropy.c - the entropy of a cache's sample fields (see
 * bench_entropy.h): the bytes a sample below which no coder of the values
 * one by one (order 0), or one by one knowing the previous sample's
 * (order 1), can go. vrc bench prints it beside the bytes per sample of
 * PLAIN and PACKED, whose target is 2.0 for the CT head. */
#include "bench_entropy.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct field_counts {
    uint64_t *raw;    /* [1 << bits] every sample's value */
    uint64_t *start;  /* [1 << bits] the values of the runs' first samples */
    uint64_t *delta;  /* [2 << bits] value - previous + (1 << bits), the other samples */
    uint64_t *joint;  /* [1 << 16] value * 256 + previous (8-bit fields only) */
    uint64_t *prev;   /* [256] previous values of the joint's pairs */
} field_counts;

/* -sum p log2 p over n counts of total. */
static double entropy(const uint64_t *count, size_t n, uint64_t total)
{
    double h = 0.0;
    size_t i;
    if (!total) return 0.0;
    for (i = 0; i < n; i++)
        if (count[i]) {
            const double p = (double)count[i] / (double)total;
            h -= p * log2(p);
        }
    return h > 0.0 ? h : 0.0; /* one value: -0, printed as such */
}

static void field_free(field_counts *f)
{
    free(f->raw);
    free(f->start);
    free(f->delta);
    free(f->joint);
    free(f->prev);
}

static int field_alloc(field_counts *f, uint32_t bits)
{
    const size_t n = (size_t)1 << bits;
    memset(f, 0, sizeof *f);
    f->raw = (uint64_t *)calloc(n, sizeof(uint64_t));
    f->start = (uint64_t *)calloc(n, sizeof(uint64_t));
    f->delta = (uint64_t *)calloc(2 * n, sizeof(uint64_t));
    if (bits <= 8) {
        f->joint = (uint64_t *)calloc((size_t)1 << 16, sizeof(uint64_t));
        f->prev = (uint64_t *)calloc(256, sizeof(uint64_t));
    }
    return f->raw && f->start && f->delta && (bits > 8 || (f->joint && f->prev));
}

/* Sample j of a ray, `run_start` when it does not follow the sample before. */
static void field_add(field_counts *f, uint32_t bits, uint32_t v, uint32_t previous, int run_start)
{
    f->raw[v]++;
    if (run_start) {
        f->start[v]++;
        return;
    }
    f->delta[v + ((uint32_t)1 << bits) - previous]++;
    if (f->joint) {
        f->joint[v * 256 + previous]++;
        f->prev[previous]++;
    }
}

static void field_result(const field_counts *f, uint32_t bits, uint64_t samples, uint64_t starts, double *order0,
                         double *order1)
{
    const size_t n = (size_t)1 << bits;
    const uint64_t pairs = samples - starts;
    const double h_start = entropy(f->start, n, starts) * (double)starts;
    const double raw = entropy(f->raw, n, samples);
    const double diff = samples ? (h_start + entropy(f->delta, 2 * n, pairs) * (double)pairs) / (double)samples : 0.0;
    *order0 = raw < diff ? raw : diff;
    *order1 = -1.0;
    if (f->joint && samples) /* H(value | previous) = H(value, previous) - H(previous) */
        *order1 = (h_start + (entropy(f->joint, (size_t)1 << 16, pairs) - entropy(f->prev, 256, pairs)) * (double)pairs) /
                  (double)samples;
}

vrc_result bench_field_entropy(const vrc_cache *cache, const char *storage, bench_entropy *out)
{
    vrc_cache_stats st = VRC_CACHE_STATS_INIT;
    field_counts f[BENCH_ENTROPY_FIELDS];
    const uint32_t record_bytes = vrc_cache_record_bytes(cache);
    const int32_t w = vrc_cache_width(cache), h = vrc_cache_height(cache);
    size_t capacity = 4096, count, j;
    uint32_t *index = NULL;
    uint16_t *density = NULL;
    uint8_t *record = NULL;
    uint64_t starts = 0;
    int32_t x, y;
    int k, ok = 1;
    vrc_result r = vrc_cache_get_stats(&st, cache);
    if (r != VRC_OK) return r;
    memset(out, 0, sizeof *out);
    out->storage = storage;
    out->samples = st.samples;
    out->name[0] = "density";
    out->bits[0] = st.density_bits;
    out->n_fields = 1;
    if (st.storage == VRC_STORAGE_PRESHADE && record_bytes == 2) {
        out->name[1] = "diffuse";
        out->name[2] = "specular";
        out->bits[1] = out->bits[2] = 8;
        out->n_fields = 3;
    } else if (st.storage == VRC_STORAGE_REFLECTION_CUBE && record_bytes == 2) {
        out->name[1] = "texel";
        out->bits[1] = 16;
        out->n_fields = 2;
    }
    memset(f, 0, sizeof f);
    for (k = 0; k < out->n_fields; k++) ok = field_alloc(&f[k], out->bits[k]) && ok;
    index = (uint32_t *)malloc(capacity * sizeof *index);
    density = (uint16_t *)malloc(capacity * sizeof *density);
    record = (uint8_t *)malloc(capacity * 2);
    if (!ok || !index || !density || !record) r = VRC_ENOMEM;
    for (y = 0; y < h && r == VRC_OK; y++)
        for (x = 0; x < w && r == VRC_OK; x++) {
            r = vrc_cache_read_ray16(cache, x, y, index, density, record_bytes ? record : NULL, capacity, &count);
            if (r == VRC_EBUFS) { /* a longer ray: grow to it and read it again */
                void *a = realloc(index, count * sizeof *index), *b, *c;
                if (a) index = (uint32_t *)a;
                b = realloc(density, count * sizeof *density);
                if (b) density = (uint16_t *)b;
                c = realloc(record, count * 2);
                if (c) record = (uint8_t *)c;
                if (!a || !b || !c) {
                    r = VRC_ENOMEM;
                    break;
                }
                capacity = count;
                r = vrc_cache_read_ray16(cache, x, y, index, density, record_bytes ? record : NULL, capacity, &count);
            }
            for (j = 0; j < count && r == VRC_OK; j++) {
                const int first = j == 0 || index[j] != index[j - 1] + 1;
                starts += (uint64_t)first;
                field_add(&f[0], out->bits[0], density[j], j ? density[j - 1] : 0, first);
                if (out->n_fields == 3) {
                    field_add(&f[1], 8, record[2 * j], j ? record[2 * j - 2] : 0, first);
                    field_add(&f[2], 8, record[2 * j + 1], j ? record[2 * j - 1] : 0, first);
                } else if (out->n_fields == 2) {
                    const uint32_t v = (uint32_t)record[2 * j] | (uint32_t)record[2 * j + 1] << 8;
                    const uint32_t p = j ? (uint32_t)record[2 * j - 2] | (uint32_t)record[2 * j - 1] << 8 : 0;
                    field_add(&f[1], 16, v, p, first);
                }
            }
        }
    for (k = 0; k < out->n_fields && r == VRC_OK; k++)
        field_result(&f[k], out->bits[k], st.samples, starts, &out->order0[k], &out->order1[k]);
    for (k = 0; k < BENCH_ENTROPY_FIELDS; k++) field_free(&f[k]);
    free(index);
    free(density);
    free(record);
    return r;
}

/* The sum over the fields in bytes a sample; < 0 when a field has none. */
static double total_bytes(const bench_entropy *e, int order1)
{
    double bits = 0.0;
    int k;
    for (k = 0; k < e->n_fields; k++) {
        const double b = order1 ? e->order1[k] : e->order0[k];
        if (b < 0) return -1.0;
        bits += b;
    }
    return bits / 8.0;
}

void bench_entropy_print(const bench_entropy *e, int n, int json)
{
    int i, k;
    if (json) {
        printf(", \"field_entropy\": [");
        for (i = 0; i < n; i++) {
            const double b1 = total_bytes(&e[i], 1);
            printf("%s{\"storage\": \"%s\", \"samples\": %llu, \"fields\": {", i ? ", " : "", e[i].storage,
                   (unsigned long long)e[i].samples);
            for (k = 0; k < e[i].n_fields; k++) {
                printf("%s\"%s\": {\"bits\": %u, \"order0_bits\": %.3f, ", k ? ", " : "", e[i].name[k], e[i].bits[k],
                       e[i].order0[k]);
                if (e[i].order1[k] < 0) printf("\"order1_bits\": null}");
                else printf("\"order1_bits\": %.3f}", e[i].order1[k]);
            }
            printf("}, \"order0_bytes_per_sample\": %.3f, ", total_bytes(&e[i], 0));
            if (b1 < 0) printf("\"order1_bytes_per_sample\": null}");
            else printf("\"order1_bytes_per_sample\": %.3f}", b1);
        }
        printf("]");
        return;
    }
    printf("\n  the sample fields' entropy, bits a sample (alone / knowing the sample before), without\n"
           "  the per-ray offsets and per-segment ranges a composite reads to find and skip them:\n");
    for (i = 0; i < n; i++) {
        const double b1 = total_bytes(&e[i], 1);
        printf("  %-9s", e[i].storage);
        for (k = 0; k < e[i].n_fields; k++) {
            printf(" %s %.2f", e[i].name[k], e[i].order0[k]);
            if (e[i].order1[k] >= 0) printf(" / %.2f", e[i].order1[k]);
            printf(k + 1 < e[i].n_fields ? "," : ":");
        }
        printf(" %.2f", total_bytes(&e[i], 0));
        if (b1 >= 0) printf(" / %.2f", b1);
        printf(" bytes a sample\n");
    }
}
