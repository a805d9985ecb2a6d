/* tests/check.h - the few assertion macros vrc's C tests use. */
#ifndef VRC_TEST_CHECK_H
#define VRC_TEST_CHECK_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "vrc.h"

static int check_failures = 0;
static int check_count = 0;

#define CHECK(cond)                                                                  \
    do {                                                                             \
        check_count++;                                                               \
        if (!(cond)) {                                                               \
            check_failures++;                                                        \
            fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond); \
        }                                                                            \
    } while (0)

/* Check a call's result code; print vrc's message when it differs. */
#define CHECK_RC(call, expected)                                                         \
    do {                                                                                 \
        vrc_result check_rc_ = (call);                                                   \
        check_count++;                                                                   \
        if (check_rc_ != (expected)) {                                                   \
            check_failures++;                                                            \
            fprintf(stderr, "%s:%d: %s returned %s, expected %s (message: %s)\n", __FILE__, \
                    __LINE__, #call, vrc_result_string(check_rc_), vrc_result_string(expected), \
                    vrc_error_message());                                                \
        }                                                                                \
    } while (0)

#define CHECK_OK(call) CHECK_RC(call, VRC_OK)

/* Stop the test at once when a setup step fails. */
#define REQUIRE_OK(call)                                                               \
    do {                                                                               \
        vrc_result require_rc_ = (call);                                               \
        if (require_rc_ != VRC_OK) {                                                   \
            fprintf(stderr, "%s:%d: %s failed: %s (%s)\n", __FILE__, __LINE__, #call,   \
                    vrc_result_string(require_rc_), vrc_error_message());              \
            exit(1);                                                                   \
        }                                                                              \
    } while (0)

static inline int check_report(const char *name)
{
    printf("%s: %d checks, %d failed\n", name, check_count, check_failures);
    return check_failures ? 1 : 0;
}

/* A small deterministic random generator (tests must be reproducible). */
static unsigned long long check_rng_state = 0x9e3779b97f4a7c15ULL;
static inline double check_rand(void)
{
    check_rng_state ^= check_rng_state << 13;
    check_rng_state ^= check_rng_state >> 7;
    check_rng_state ^= check_rng_state << 17;
    return (double)(check_rng_state >> 11) / 9007199254740992.0;
}

/* A random TF of `entries` entries: 4 colour and 6 opacity points at even
 * x, from check_rand. */
static inline vrc_tf *check_random_tf(size_t entries)
{
    float col[4 * 4], op[2 * 6];
    vrc_tf *tf = NULL;
    int k;
    for (k = 0; k < 4; k++) {
        col[4 * k] = (float)k / 3.0f;
        col[4 * k + 1] = (float)check_rand();
        col[4 * k + 2] = (float)check_rand();
        col[4 * k + 3] = (float)check_rand();
    }
    for (k = 0; k < 6; k++) {
        op[2 * k] = (float)k / 5.0f;
        op[2 * k + 1] = (float)(check_rand() * check_rand());
    }
    REQUIRE_OK(vrc_tf_from_points(&tf, col, 4, op, 6, entries));
    return tf;
}

/* Two images of the same size with the same floats. */
static inline int check_images_equal(const vrc_image *a, const vrc_image *b)
{
    size_t n = (size_t)vrc_image_width(a) * (size_t)vrc_image_height(a) * 4;
    return vrc_image_width(a) == vrc_image_width(b) && vrc_image_height(a) == vrc_image_height(b) &&
           memcmp(vrc_image_data_const(a), vrc_image_data_const(b), n * sizeof(float)) == 0;
}

#endif
