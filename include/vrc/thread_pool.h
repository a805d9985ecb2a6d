/* vrc/thread_pool.h - worker threads a host keeps for many composites.
 *
 * Without a pool, each composite starts its workers and joins them before
 * it returns; no thread of vrc outlives a call. That start and join cost
 * some 60 to 90 µs a call on a small VM: about 5% of a 512x512 composite
 * and 8% of a k = 4 coarse pass (vrc/progressive.h). A host that
 * composites frame after frame (a TF editor, an orbit) can create a pool
 * once and name it in vrc_composite_options.pool: the pool's workers then
 * sleep between calls, blocked, taking no CPU, until a call wakes them,
 * and the call returns once they have finished its work. The host owns
 * the pool: the threads live until vrc_thread_pool_free, and none is
 * started behind its back. Results are the same bit for bit with or
 * without a pool. */
#ifndef VRC_THREAD_POOL_H
#define VRC_THREAD_POOL_H

#include "common.h"

VRC_BEGIN_DECLS

/** A set of worker threads for composites. Opaque. */
typedef struct vrc_thread_pool vrc_thread_pool;

/** Start a pool of `threads` threads in all, the calling thread of each
 *  composite counted as one: threads - 1 workers start here and wait.
 *  0 = vrc_default_threads(); 1 makes a pool with no worker (calls run on
 *  the caller's thread alone). On Linux (glibc) the workers run off the
 *  CPU of the call that wakes them, within its affinity (a new or woken
 *  thread may otherwise be queued behind its caller).
 *  Errors: VRC_EINVAL (NULL out, threads < 0), VRC_ELIMIT (above 256),
 *  VRC_ENOMEM, VRC_EIO (the system refused a thread; the message says
 *  why). Threading: any thread. */
VRC_API vrc_result vrc_thread_pool_create(vrc_thread_pool **out, int32_t threads);

/** The pool's thread count, the caller's included. NULL: 0.
 *  Threading: any thread. */
VRC_API int32_t vrc_thread_pool_threads(const vrc_thread_pool *pool);

/** Stop and join the workers, and release the pool. NULL is fine. No call
 *  may be using the pool. Threading: any thread. A child of fork() must
 *  not use or free its parent's pools (their threads are not in it). */
VRC_API void vrc_thread_pool_free(vrc_thread_pool *pool);

/* A pool serves one call at a time. A call that finds it serving another
 * (a second host thread compositing at the same moment) does not wait: it
 * starts threads of its own for that call, as without a pool. */

VRC_END_DECLS

#endif /* VRC_THREAD_POOL_H */
