/* cli/bench_entropy.h - the part of `vrc bench` on how few bytes a cache's
 * samples could take: the entropy of their fields. */
#ifndef VRC_CLI_BENCH_ENTROPY_H
#define VRC_CLI_BENCH_ENTROPY_H

#include "cli.h"

#define BENCH_ENTROPY_FIELDS 3

/* The fields of a cache's stored samples (its density, then its record's
 * fields: PRESHADE the diffuse and specular bytes, REFLECTION_CUBE the
 * texel index) and, per field, in bits a sample:
 *   order0  what a coder of each value on its own needs: the entropy of the
 *           values, or of their differences from the previous sample of
 *           the ray where that is less (a run's first sample: its value);
 *   order1  what a coder that knows the previous sample's value needs: the
 *           entropy of the value given it (a run's first sample: its
 *           value's entropy); < 0 for a field of more than 8 bits, whose
 *           pairs are not counted. */
typedef struct bench_entropy {
    const char *storage;
    uint64_t samples;
    int n_fields;
    const char *name[BENCH_ENTROPY_FIELDS];
    uint32_t bits[BENCH_ENTROPY_FIELDS];
    double order0[BENCH_ENTROPY_FIELDS], order1[BENCH_ENTROPY_FIELDS];
} bench_entropy;

/* The fields of `cache` (read through vrc_cache_read_ray16) into *out;
 * `storage` names its storage in the output. */
vrc_result bench_field_entropy(const vrc_cache *cache, const char *storage, bench_entropy *out);

/* Print n results: a "field_entropy" JSON member (after others), or text. */
void bench_entropy_print(const bench_entropy *e, int n, int json);

#endif
