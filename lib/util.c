/* lib/util.c - checked allocation, clocks, core count. */
#if defined(__linux__) && !defined(_GNU_SOURCE)
#define _GNU_SOURCE /* sched_getaffinity, MADV_HUGEPAGE */
#endif
#include "internal.h"

#include <stdlib.h>
#include <string.h>
#if defined(__GLIBC__)
#include <sched.h>
#endif
#if defined(__linux__)
#include <sys/mman.h>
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

int vrc__env_flag(const char *name)
{
    const char *v = getenv(name);
    return v && v[0] && strcmp(v, "0") != 0;
}

#define BIG_PAGE ((size_t)2 << 20)

/* Whether `total` bytes go in big pages: from VRC__BIG_BYTES up, unless
 * VRC_SMALL_PAGES is set (for a host that would rather not wait for the
 * kernel to find them). */
static int wants_big_pages(size_t total)
{
    return total >= VRC__BIG_BYTES && !vrc__env_flag("VRC_SMALL_PAGES");
}

/* `total` bytes aligned to BIG_PAGE, asked for in big pages. */
static void *big_block(size_t total)
{
    void *p = NULL;
#if defined(__linux__)
    if (posix_memalign(&p, BIG_PAGE, total) != 0) return NULL;
#if defined(MADV_HUGEPAGE)
    /* Only the whole 2 MiB pages: the tail keeps small ones, so no page
     * holds memory past the array. A kernel without transparent huge
     * pages refuses, and the small pages serve. */
    (void)madvise(p, total & ~(BIG_PAGE - 1), MADV_HUGEPAGE);
#endif
#else
    p = malloc(total);
#endif
    return p;
}

void *vrc__malloc_big(size_t count, size_t size)
{
    size_t total;
    if (!vrc__mul_size(count, size, &total)) return NULL;
    if (!wants_big_pages(total)) return malloc(total ? total : 1);
    return big_block(total);
}

void *vrc__calloc_big(size_t count, size_t size)
{
    size_t total;
    void *p;
    if (!vrc__mul_size(count, size, &total)) return NULL;
    if (!wants_big_pages(total)) return calloc(total ? total : 1, 1);
    p = big_block(total);
    if (p) memset(p, 0, total);
    return p;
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
