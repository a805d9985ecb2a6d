/* cli/bench_paced.h - the part of `vrc bench` on the composite as a drag
 * paces it: each frame after a pause. */
#ifndef VRC_CLI_BENCH_PACED_H
#define VRC_CLI_BENCH_PACED_H

#include "cli.h"

typedef struct bench_paced {
    double pause_ms;   /* the idle time before each frame */
    double ms;         /* median composite on the threads asked for */
    double ms_1thread; /* median composite on one thread */
    double scaling;    /* median of the frames' ms_1thread / ms */
} bench_paced;

/* The n TFs composited on `threads` threads (on `pool`, when not NULL)
 * and on one, in turn, each
 * composite after a pause of PACED_PAUSE_MS in which the process sleeps,
 * as between a drag's frames: what the back-to-back figures leave out is
 * the cost of waking idle CPUs and of placing the workers on them. */
vrc_result bench_paced_run(const vrc_cache *cache, vrc_tf *const *tfs, int n, int32_t threads, vrc_thread_pool *pool,
                           bench_paced *out);

/* Print it: a "paced" JSON member (after others), or text. */
void bench_paced_print(const bench_paced *p, int32_t threads, int json);

#endif
