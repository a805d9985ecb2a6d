/* lib/threads.c - a parallel loop over tasks, the base of vrc's threading.
 *
 * Workers claim task indices from a shared counter, so the split never
 * changes what a task computes: results do not depend on the thread count. */
#if defined(__linux__) && !defined(_GNU_SOURCE)
#define _GNU_SOURCE /* sched_getcpu, pthread_attr_setaffinity_np */
#endif
#include "internal.h"

#include <pthread.h>
#if defined(__GLIBC__)
#include <sched.h>
#define SPREAD_WORKERS 1
#endif
#include <stdio.h>
#include <stdlib.h>

typedef struct loop {
    vrc__task_fn fn;
    void *ctx;
    size_t n_tasks;
    size_t next;      /* atomic: next task to claim */
    size_t done;      /* atomic: tasks finished */
    int stop;         /* atomic: a task failed or progress cancelled */
    vrc_result first_error;
    char message[VRC__MESSAGE_MAX]; /* the failing worker's message, for the caller's thread: as long as any */
    pthread_mutex_t error_lock;
} loop;

typedef struct worker_arg {
    loop *l;
    int index;
} worker_arg;

static void fail(loop *l, vrc_result rc)
{
    pthread_mutex_lock(&l->error_lock);
    if (l->first_error == VRC_OK) {
        l->first_error = rc;
        snprintf(l->message, sizeof l->message, "%s", vrc_error_message());
    }
    pthread_mutex_unlock(&l->error_lock);
    __atomic_store_n(&l->stop, 1, __ATOMIC_RELEASE);
}

/* Run one task; 0 when there is none left or the loop stopped. */
static int run_one(loop *l, int worker)
{
    size_t task;
    vrc_result rc;
    if (__atomic_load_n(&l->stop, __ATOMIC_ACQUIRE)) return 0;
    task = __atomic_fetch_add(&l->next, 1, __ATOMIC_RELAXED);
    if (task >= l->n_tasks) return 0;
    rc = l->fn(l->ctx, task, worker);
    if (rc != VRC_OK) fail(l, rc);
    __atomic_add_fetch(&l->done, 1, __ATOMIC_RELEASE);
    return 1;
}

static void *worker_main(void *p)
{
    worker_arg *a = (worker_arg *)p;
    while (run_one(a->l, a->index)) {
    }
    return NULL;
}

int vrc__cpus_off_caller(int cpu, void *set)
{
#if defined(SPREAD_WORKERS)
    cpu_set_t *allowed = (cpu_set_t *)set;
    if (cpu < 0 || cpu >= CPU_SETSIZE) return -1;
    if (pthread_getaffinity_np(pthread_self(), sizeof *allowed, allowed) != 0) return -1;
    if (!CPU_ISSET(cpu, allowed) || CPU_COUNT(allowed) < 2) return 0;
    CPU_CLR(cpu, allowed);
    return 1;
#else
    (void)cpu;
    (void)set;
    return -1;
#endif
}

/* Start the workers off the caller's CPU. Some kernels (this project's
 * 2-vCPU VMs among them) may queue a new thread on its parent's CPU, where
 * it waits until the caller, busy with the tasks, sleeps in the join: the
 * caller then does every task alone. The workers may run on any other CPU
 * the process is allowed, a subset of its own affinity. */
static void spread_from_caller(pthread_attr_t *attr)
{
#if defined(SPREAD_WORKERS)
    cpu_set_t allowed;
    if (vrc__cpus_off_caller(sched_getcpu(), &allowed) == 1)
        (void)pthread_attr_setaffinity_np(attr, sizeof allowed, &allowed);
#else
    (void)attr;
#endif
}

/* The calling thread works too, and alone reports progress: 0 before its
 * first task (so a caller always hears of the start, and may cancel before
 * any work), then after each of its tasks; vrc__parallel_for_on adds 1. */
static void caller_tasks(loop *l, vrc_progress_cb progress, void *payload)
{
    if (progress && progress(0.0, payload) != 0)
        fail(l, vrc__error(VRC_ECANCELLED, "cancelled by the progress callback"));
    while (run_one(l, 0)) {
        if (progress) {
            size_t done = __atomic_load_n(&l->done, __ATOMIC_ACQUIRE);
            if (progress((double)done / (double)l->n_tasks, payload) != 0)
                fail(l, vrc__error(VRC_ECANCELLED, "cancelled by the progress callback"));
        }
    }
}

/* A pool's job (vrc__pool_run): index 0 is the caller. */
typedef struct pool_job {
    loop *l;
    vrc_progress_cb progress;
    void *payload;
} pool_job;

static void pool_tasks(void *p, int index)
{
    pool_job *job = (pool_job *)p;
    if (index == 0) caller_tasks(job->l, job->progress, job->payload);
    else
        while (run_one(job->l, index)) {
        }
}

/* Run the tasks on threads started for this call, the caller among them. */
static void run_on_new_threads(loop *l, int workers, vrc_progress_cb progress, void *payload)
{
    pthread_t *threads = NULL;
    worker_arg *args = NULL;
    int started = 0, i;
    if (workers > 1) {
        pthread_attr_t attr, *use = NULL;
        threads = (pthread_t *)vrc__malloc_array((size_t)workers, sizeof *threads);
        args = (worker_arg *)vrc__malloc_array((size_t)workers, sizeof *args);
        if (threads && args && pthread_attr_init(&attr) == 0) {
            use = &attr;
            spread_from_caller(&attr);
        }
        if (threads && args) {
            for (i = 1; i < workers; i++) {
                args[i].l = l;
                args[i].index = i;
                if (pthread_create(&threads[i], use, worker_main, &args[i]) != 0) break;
                started++;
            }
        }
        if (use) pthread_attr_destroy(use);
        /* Threads that could not start leave their work to the others. */
    }
    caller_tasks(l, progress, payload);
    for (i = 1; i <= started; i++) pthread_join(threads[i], NULL);
    free(threads);
    free(args);
}

vrc_result vrc__parallel_for_on(vrc_thread_pool *pool, int workers, size_t n_tasks, vrc__task_fn fn,
                                void *ctx, vrc_progress_cb progress, void *payload)
{
    loop l;

    l.fn = fn;
    l.ctx = ctx;
    l.n_tasks = n_tasks;
    l.next = 0;
    l.done = 0;
    l.stop = 0;
    l.first_error = VRC_OK;
    l.message[0] = '\0';
    if (n_tasks == 0) return VRC_OK;
    if ((size_t)workers > n_tasks) workers = (int)n_tasks;
    if (workers < 1) workers = 1;
    pthread_mutex_init(&l.error_lock, NULL);

    if (pool && workers > 1) {
        pool_job job;
        job.l = &l;
        job.progress = progress;
        job.payload = payload;
        /* a pool busy with another call: threads of this call's own */
        if (!vrc__pool_run(pool, workers - 1, pool_tasks, &job)) run_on_new_threads(&l, workers, progress, payload);
    } else {
        run_on_new_threads(&l, workers, progress, payload);
    }
    if (progress && l.first_error == VRC_OK && progress(1.0, payload) != 0)
        fail(&l, vrc__error(VRC_ECANCELLED, "cancelled by the progress callback"));
    pthread_mutex_destroy(&l.error_lock);
    if (l.first_error != VRC_OK) return vrc__error(l.first_error, "%s", l.message);
    return VRC_OK;
}

vrc_result vrc__parallel_for(int workers, size_t n_tasks, vrc__task_fn fn, void *ctx,
                             vrc_progress_cb progress, void *payload)
{
    return vrc__parallel_for_on(NULL, workers, n_tasks, fn, ctx, progress, payload);
}
