/* lib/composite_select.c - composite a subset of a job's rays (see
 * composite_select.h): runs of one row through the store's loop. */
#include "composite_select.h"

#include <stdlib.h>
#include <string.h>

#define SELECT_BAND_ROWS 4

typedef struct select_task {
    const vrc__composite_job *job;
    const vrc__store *store;
    const vrc__select *sel;
    int32_t x0, y0, w, h;
    uint64_t *rays; /* per task */
} select_task;

/* Composite columns [x0, x1) of row y, every step-th. */
static uint64_t run(const select_task *t, int32_t y, int32_t x0, int32_t x1, int32_t step)
{
    vrc__composite_job j = *t->job;
    if (x0 >= x1) return 0;
    j.x0 = x0;
    j.x1 = x1;
    j.x_step = step;
    t->store->composite_rows(&j, y, y + 1);
    return (uint64_t)((x1 - x0 + step - 1) / step);
}

/* The first and last offset (from the rectangle's corner) whose nearest
 * grid index is g: offset d goes to (d + (k - 1) / 2) / k, the lower one on
 * a tie, the last grid index taking everything after it. */
static void grid_block(int32_t g, int32_t k, int32_t len, int32_t *lo, int32_t *hi)
{
    int32_t last = (len - 1) / k, half = (k - 1) / 2;
    *lo = g == 0 ? 0 : g * k - half;
    *hi = g == last ? len - 1 : (g + 1) * k - half - 1;
}

/* GRID: task g composites grid row g, then copies each of its rays to the
 * pixels nearest it (rows and columns of its block). */
static uint64_t grid_row(const select_task *t, int32_t g)
{
    const vrc__composite_job *job = t->job;
    const int32_t k = t->sel->k, y = t->y0 + g * k;
    float *row = job->pixels + 4 * ((size_t)y * (size_t)job->stride);
    int32_t gx, lo, hi, x, yy, ylo, yhi;
    uint64_t n = run(t, y, t->x0, t->x0 + t->w, k);
    for (gx = 0; gx <= (t->w - 1) / k; gx++) {
        const float *src = row + 4 * (size_t)(t->x0 + gx * k);
        grid_block(gx, k, t->w, &lo, &hi);
        for (x = lo; x <= hi; x++)
            if (x != gx * k) memcpy(row + 4 * (size_t)(t->x0 + x), src, 4 * sizeof(float));
    }
    grid_block(g, k, t->h, &ylo, &yhi);
    for (yy = ylo; yy <= yhi; yy++)
        if (t->y0 + yy != y)
            memcpy(job->pixels + 4 * ((size_t)(t->y0 + yy) * (size_t)job->stride + (size_t)t->x0), row + 4 * (size_t)t->x0,
                   4 * sizeof(float) * (size_t)t->w);
    return n;
}

/* REST: the rays of row y that are not on the grid. */
static uint64_t rest_row(const select_task *t, int32_t y)
{
    const int32_t k = t->sel->k, x1 = t->x0 + t->w;
    int32_t x;
    uint64_t n = 0;
    if ((y - t->y0) % k != 0) return run(t, y, t->x0, x1, 1);
    for (x = t->x0; x < x1; x += k) n += run(t, y, x + 1, x + k < x1 ? x + k : x1, 1);
    return n;
}

/* MASK: the runs of row y whose rays' bins meet the change. */
static uint64_t mask_row(const select_task *t, int32_t y)
{
    const uint64_t *mask = t->job->ray_mask, change = t->sel->change;
    const size_t base = (size_t)y * (size_t)t->job->cache->width;
    const int32_t x1 = t->x0 + t->w;
    int32_t x = t->x0, e;
    uint64_t n = 0;
    while (x < x1) {
        if (!(mask[base + (size_t)x] & change)) {
            x++;
            continue;
        }
        for (e = x + 1; e < x1 && (mask[base + (size_t)e] & change); e++) {
        }
        n += run(t, y, x, e, 1); /* rewrites the masks of [x, e) */
        x = e;
    }
    return n;
}

static vrc_result select_band(void *ctx, size_t task, int worker)
{
    select_task *t = (select_task *)ctx;
    int32_t y, y0, y1;
    uint64_t n = 0;
    (void)worker;
    if (t->sel->mode == VRC__SELECT_GRID) {
        t->rays[task] = grid_row(t, (int32_t)task);
        return VRC_OK;
    }
    y0 = t->y0 + (int32_t)task * SELECT_BAND_ROWS;
    y1 = y0 + SELECT_BAND_ROWS < t->y0 + t->h ? y0 + SELECT_BAND_ROWS : t->y0 + t->h;
    for (y = y0; y < y1; y++) {
        if (t->sel->mode == VRC__SELECT_REST) n += rest_row(t, y);
        else if (t->sel->mode == VRC__SELECT_MASK) n += mask_row(t, y);
        else n += run(t, y, t->x0, t->x0 + t->w, 1);
    }
    t->rays[task] = n;
    return VRC_OK;
}

vrc_result vrc__composite_select(const vrc__composite_job *job, const int32_t rect[4], int threads,
                                 const vrc__select *sel, uint64_t *rays)
{
    select_task t;
    size_t tasks, i;
    vrc_result rc;
    t.job = job;
    t.store = vrc__store_for(job->cache->storage);
    t.sel = sel;
    t.x0 = rect[0];
    t.y0 = rect[1];
    t.w = rect[2];
    t.h = rect[3];
    if (sel->mode == VRC__SELECT_GRID) tasks = (size_t)((t.h - 1) / sel->k + 1);
    else tasks = ((size_t)t.h + SELECT_BAND_ROWS - 1) / SELECT_BAND_ROWS;
    t.rays = (uint64_t *)vrc__calloc(tasks, sizeof(uint64_t));
    if (!t.rays) return vrc__error(VRC_ENOMEM, "composite: out of memory for %zu tasks", tasks);
    rc = vrc__parallel_for(threads, tasks, select_band, &t, NULL, NULL);
    if (rays) {
        *rays = 0;
        for (i = 0; i < tasks; i++) *rays += t.rays[i];
    }
    free(t.rays);
    return rc;
}
