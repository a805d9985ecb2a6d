/* lib/thread_pool.c - worker threads a host keeps between calls
 * (vrc/thread_pool.h).
 *
 * A call opens a job, wakes the workers and works itself; when it has no
 * task left it closes the job, so a worker that wakes late takes nothing,
 * and waits for the workers that took it, spinning a little first: they
 * end within a task of the caller, and a sleeping caller would be woken
 * tens of microseconds late on a VM. */
#if defined(__linux__) && !defined(_GNU_SOURCE)
#define _GNU_SOURCE /* sched_getcpu, pthread_setaffinity_np */
#endif
#include "internal.h"

#include <errno.h>
#include <pthread.h>
#if defined(__GLIBC__)
#include <sched.h>
#define PIN_WORKERS 1
#endif
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define SPIN_NS 200000L /* how long a call spins for its workers before it sleeps */

struct vrc_thread_pool {
    int threads;          /* the caller's included */
    int n_workers;        /* threads - 1 started */
    pthread_t *workers;
    pthread_mutex_t call; /* held by the call the pool serves */
    pthread_mutex_t lock; /* guards what follows */
    pthread_cond_t wake;  /* workers wait here for a job */
    pthread_cond_t done;  /* a caller waits here for its takers */
    unsigned long job;    /* the last job's number */
    int open;             /* its workers may still take it */
    int helpers;          /* how many may take it */
    int taken;            /* how many did */
    int finished;         /* atomic: of those, how many are done */
    int caller_waiting;   /* in `done` */
    int stop;
    void (*work)(void *arg, int index);
    void *arg;
    int pinned_cpu;       /* the caller CPU the workers were last kept off; -1 none */
    pthread_t pinned_for; /* and the caller, whose affinity they then took */
};

static void *worker_main(void *p)
{
    vrc_thread_pool *pool = (vrc_thread_pool *)p;
    unsigned long seen = 0;
    pthread_mutex_lock(&pool->lock);
    while (!pool->stop) {
        if (pool->job != seen && pool->open) {
            seen = pool->job;
            if (pool->taken < pool->helpers) {
                void (*work)(void *, int) = pool->work;
                void *arg = pool->arg;
                const int index = 1 + pool->taken++;
                pthread_mutex_unlock(&pool->lock);
                work(arg, index);
                pthread_mutex_lock(&pool->lock);
                __atomic_add_fetch(&pool->finished, 1, __ATOMIC_RELEASE);
                if (pool->caller_waiting) pthread_cond_signal(&pool->done);
                continue;
            }
        }
        seen = pool->job; /* one closed or full before this worker woke */
        pthread_cond_wait(&pool->wake, &pool->lock);
    }
    pthread_mutex_unlock(&pool->lock);
    return NULL;
}

/* Keep the workers within the caller's affinity and off its CPU (see
 * threads.c's spread): redone only when the caller has moved since the
 * last call, or is another thread. */
static void pin_off_caller(vrc_thread_pool *pool)
{
#if defined(PIN_WORKERS)
    cpu_set_t allowed;
    const int cpu = sched_getcpu();
    const pthread_t self = pthread_self();
    int i;
    if (cpu == pool->pinned_cpu && pthread_equal(self, pool->pinned_for)) return;
    /* the caller's affinity, less its CPU where it has another */
    if (vrc__cpus_off_caller(cpu, &allowed) < 0) return;
    pool->pinned_cpu = cpu;
    pool->pinned_for = self;
    for (i = 0; i < pool->n_workers; i++)
        (void)pthread_setaffinity_np(pool->workers[i], sizeof allowed, &allowed);
#else
    (void)pool;
#endif
}

static long elapsed_ns(const struct timespec *t0)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (long)(t.tv_sec - t0->tv_sec) * 1000000000L + (t.tv_nsec - t0->tv_nsec);
}

int vrc__pool_run(vrc_thread_pool *pool, int helpers, void (*work)(void *arg, int index), void *arg)
{
    if (pthread_mutex_trylock(&pool->call) != 0) return 0;
    if (helpers > pool->n_workers) helpers = pool->n_workers;
    if (helpers > 0) {
        pin_off_caller(pool);
        pthread_mutex_lock(&pool->lock);
        pool->work = work;
        pool->arg = arg;
        pool->helpers = helpers;
        pool->taken = 0;
        __atomic_store_n(&pool->finished, 0, __ATOMIC_RELAXED);
        pool->job++;
        pool->open = 1;
        pthread_cond_broadcast(&pool->wake);
        pthread_mutex_unlock(&pool->lock);
    }
    work(arg, 0);
    if (helpers > 0) {
        struct timespec t0;
        int spins = 0, taken;
        pthread_mutex_lock(&pool->lock);
        pool->open = 0;
        taken = pool->taken;
        pthread_mutex_unlock(&pool->lock);
        clock_gettime(CLOCK_MONOTONIC, &t0);
        while (__atomic_load_n(&pool->finished, __ATOMIC_ACQUIRE) < taken) {
#if defined(__SSE2__)
            __builtin_ia32_pause();
#endif
            if (++spins % 64 == 0 && elapsed_ns(&t0) > SPIN_NS) break;
        }
        if (__atomic_load_n(&pool->finished, __ATOMIC_ACQUIRE) < taken) {
            pthread_mutex_lock(&pool->lock);
            pool->caller_waiting = 1;
            while (__atomic_load_n(&pool->finished, __ATOMIC_ACQUIRE) < taken)
                pthread_cond_wait(&pool->done, &pool->lock);
            pool->caller_waiting = 0;
            pthread_mutex_unlock(&pool->lock);
        }
    }
    pthread_mutex_unlock(&pool->call);
    return 1;
}

static void stop_workers(vrc_thread_pool *pool)
{
    int i;
    pthread_mutex_lock(&pool->lock);
    pool->stop = 1;
    pthread_cond_broadcast(&pool->wake);
    pthread_mutex_unlock(&pool->lock);
    for (i = 0; i < pool->n_workers; i++) pthread_join(pool->workers[i], NULL);
}

vrc_result vrc_thread_pool_create(vrc_thread_pool **out, int32_t threads)
{
    vrc_thread_pool *pool;
    int i, err;
    VRC__CHECK_ARG(out != NULL, "out");
    *out = NULL;
    if (threads < 0) return vrc__error(VRC_EINVAL, "vrc_thread_pool_create: threads %d < 0", (int)threads);
    if (threads > 256)
        return vrc__error(VRC_ELIMIT, "vrc_thread_pool_create: %d threads, above the limit of 256", (int)threads);
    pool = (vrc_thread_pool *)calloc(1, sizeof *pool);
    if (!pool) return vrc__error(VRC_ENOMEM, "vrc_thread_pool_create: out of memory");
    pool->threads = vrc__resolve_threads(threads);
    pool->pinned_cpu = -1;
    if (pool->threads > 1) {
        pool->workers = (pthread_t *)vrc__malloc_array((size_t)pool->threads - 1, sizeof *pool->workers);
        if (!pool->workers) {
            free(pool);
            return vrc__error(VRC_ENOMEM, "vrc_thread_pool_create: out of memory");
        }
    }
    pthread_mutex_init(&pool->call, NULL);
    pthread_mutex_init(&pool->lock, NULL);
    pthread_cond_init(&pool->wake, NULL);
    pthread_cond_init(&pool->done, NULL);
    for (i = 0; i < pool->threads - 1; i++) {
        err = pthread_create(&pool->workers[i], NULL, worker_main, pool);
        if (err != 0) {
            vrc_thread_pool_free(pool);
            return vrc__error(VRC_EIO, "vrc_thread_pool_create: thread %d of %d could not start: %s", i + 2,
                              pool->threads, strerror(err));
        }
        pool->n_workers++;
    }
    vrc__clear_error();
    *out = pool;
    return VRC_OK;
}

int32_t vrc_thread_pool_threads(const vrc_thread_pool *pool)
{
    return pool ? (int32_t)pool->threads : 0;
}

void vrc_thread_pool_free(vrc_thread_pool *pool)
{
    if (!pool) return;
    stop_workers(pool);
    pthread_cond_destroy(&pool->done);
    pthread_cond_destroy(&pool->wake);
    pthread_mutex_destroy(&pool->lock);
    pthread_mutex_destroy(&pool->call);
    free(pool->workers);
    free(pool);
}
