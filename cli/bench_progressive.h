/* cli/bench_progressive.h - the part of `vrc bench` on edits and previews. */
#ifndef VRC_CLI_BENCH_PROGRESSIVE_H
#define VRC_CLI_BENCH_PROGRESSIVE_H

#include "cli.h"

/* The median of n values (sorts them; cmd_bench.c). */
double bench_median(double *v, int n);

/* Narrow TF edits through a composite state, the k = 4 coarse pass, its
 * refinement and its grid-only form, and a coarse view change, each
 * against the full operation (the composite; the eager build) timed beside
 * it frame by frame, in one run, all composites on `pool` when not NULL;
 * prints text or JSON members. Returns a CLI_* code. */
int bench_progressive(const vrc_volume *vol, const vrc_camera *cam, const vrc_build_options *bo, const vrc_cache *cache,
                      const vrc_tf *tf, int frames, int32_t threads, vrc_thread_pool *pool, int json);

#endif
