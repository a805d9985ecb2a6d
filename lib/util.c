/* lib/util.c - checked allocation, clocks, core count. */
#if defined(__linux__) && !defined(_GNU_SOURCE)
#define _GNU_SOURCE /* sched_getaffinity */
#endif
#include "internal.h"

#include <stdlib.h>
#if defined(__GLIBC__)
#include <sched.h>
#endif
#include <time.h>
#include <unistd.h>

void vrc_free(void *ptr)
{
    free(ptr);
}

int vrc__mul_size(size_t a, size_t b, size_t *out)
{
    if (a != 0 && b > (size_t)-1 / a) return 0;
    *out = a * b;
    return 1;
}

int vrc__add_size(size_t a, size_t b, size_t *out)
{
    if (b > (size_t)-1 - a) return 0;
    *out = a + b;
    return 1;
}

int vrc__mul_u64(uint64_t a, uint64_t b, uint64_t *out)
{
    if (a != 0 && b > UINT64_MAX / a) return 0;
    *out = a * b;
    return 1;
}

int vrc__add_u64(uint64_t a, uint64_t b, uint64_t *out)
{
    if (b > UINT64_MAX - a) return 0;
    *out = a + b;
    return 1;
}

void *vrc__malloc(size_t size)
{
    return malloc(size ? size : 1);
}

void *vrc__calloc(size_t count, size_t size)
{
    size_t total;
    if (!vrc__mul_size(count, size, &total)) return NULL;
    return calloc(total ? total : 1, 1);
}

void *vrc__malloc_array(size_t count, size_t size)
{
    size_t total;
    if (!vrc__mul_size(count, size, &total)) return NULL;
    return malloc(total ? total : 1);
}

void *vrc__realloc_array(void *ptr, size_t count, size_t size)
{
    size_t total;
    if (!vrc__mul_size(count, size, &total)) return NULL;
    return realloc(ptr, total ? total : 1);
}

double vrc__now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec * 1e-6;
}

/* The CPUs this thread may run on: a process confined to some (taskset, a
 * container's cpuset, a Dask worker's share) gets that many workers, not
 * one per CPU of the machine. */
int vrc__cpu_count(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
#if defined(__GLIBC__)
    cpu_set_t allowed;
    if (sched_getaffinity(0, sizeof allowed, &allowed) == 0) {
        const long mine = CPU_COUNT(&allowed);
        if (mine >= 1 && (n < 1 || mine < n)) n = mine;
    }
#endif
    if (n < 1) return 1;
    if (n > 256) return 256;
    return (int)n;
}

int vrc__resolve_threads(int32_t requested)
{
    if (requested <= 0) return vrc__cpu_count();
    return requested > 256 ? 256 : (int)requested;
}

int32_t vrc_default_threads(void)
{
    return (int32_t)vrc__cpu_count();
}
