/* lib/composite_select.h - composite a chosen subset of a job's rays: every
 * ray, every k-th ray each way (filling the rest from the nearest, or into
 * an image of the grid's size), the rays off that grid, or the rays whose
 * level bins meet a change. The rays composited are exactly those of a full
 * composite (same loop, same arithmetic), so any mix of subsets that covers
 * the image equals it. */
#ifndef VRC_COMPOSITE_SELECT_H
#define VRC_COMPOSITE_SELECT_H

#include "internal.h"

enum {
    VRC__SELECT_ALL = 0,  /* every ray of the rectangle */
    VRC__SELECT_GRID = 1, /* rays (x0 + i k, y0 + j k), each copied to the pixels nearest it */
    VRC__SELECT_REST = 2, /* the rays SELECT_GRID leaves out */
    VRC__SELECT_MASK = 3, /* rays r with job->ray_mask[r] & change */
    VRC__SELECT_GRID_ONLY = 4, /* the rays of SELECT_GRID, side by side into sel->grid */
    /* the rays of SELECT_GRID with job->ray_mask[r] & change, each copied to
     * its block; the other blocks are left as they are (a composite state's
     * image holding its last coarse pass, which they would get again) */
    VRC__SELECT_GRID_MASK = 5
};

typedef struct vrc__select {
    uint32_t mode;
    int32_t k;       /* GRID, REST, GRID_ONLY, GRID_MASK: 2 .. 16 */
    uint64_t change; /* MASK, GRID_MASK: the bins of the levels whose classification changed */
    float *grid;         /* GRID_ONLY: ray (x0 + i k, y0 + j k) goes to pixel (i, j) */
    int32_t grid_stride; /* GRID_ONLY: its pixels per row */
    /* ALL and MASK with job->ray_mask (GRID and GRID_MASK: on the grid's
     * rows): per row, the OR of the masks of each VRC__MASK_BLOCK rays
     * (vrc__mask_blocks_per_row a row), kept up to date as rays are
     * composited, so that MASK and GRID_MASK pass a block the change misses
     * without reading its rays' masks. NULL: none. */
    uint64_t *mask_blocks;
} vrc__select;

#define VRC__MASK_BLOCK 32

static inline size_t vrc__mask_blocks_per_row(int32_t width)
{
    return ((size_t)width + VRC__MASK_BLOCK - 1) / VRC__MASK_BLOCK;
}

/* Composite the selected rays of params' rect (x, y, w, h) on its threads
 * (or pool; all done before it returns); *rays, when given, gets how many. */
vrc_result vrc__composite_select(const vrc__composite_job *job, const vrc__composite_params *params,
                                 const vrc__select *sel, uint64_t *rays);

/* The progressive paths write no depth (composite_progressive.c):
 * VRC_EUNSUPPORTED for options with depth_out, rather than leave the
 * host's depth image as it was. */
vrc_result vrc__progressive_no_depth_out(const vrc_composite_options *opts, const char *fn);

#endif /* VRC_COMPOSITE_SELECT_H */
