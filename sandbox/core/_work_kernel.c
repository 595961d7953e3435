/* The entry points of the C kernel: ddm_work_tables and ddm_work_finish run the functions of
 * _kernel.c and _gap_kernel.c (compiled before this file, as one unit) on one set of buffers
 * (struct ddm_work) that the caller (CBackend) allocates, checks once and reuses; ddm_work_finish
 * also computes what NumpyBackend.evaluate adds around them (agents per component, the three
 * observation scalars and the fleet share, collisions per agent, sandbox.core.reward's penalty and reward, and
 * graph.component_key's largest component). Both check n and every index they read against the
 * sizes recorded in the struct before writing.
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

/* The buffers and constants of one swarm's evaluations (see CBackend in backend.py, which
 * allocates every buffer for cap agents, k neighbour slots and n_sensor sensor points). */
struct ddm_work {
    int64_t cap, dense_cap, k, n_sensor, obs_size;
    /* observation rows of obs_stride values: obs_size values, the gap view's 32 on the n_gap points, the fleet
     * share, the caller's two (the meeting point, written by sandbox.core.backend), the open view's 8, the
     * caller's one (the cover ratio), then the cell view's 3 */
    int64_t obs_stride, n_gap;
    const float *gap_x, *gap_y;
    double gap_area;
    /* tables: squared comm range, squared collision distance, collision distance */
    double cr2, cb2, rr;
    /* the target's frame and the scalars' divisors */
    double offset_x, offset_y, disk_area, target_area, radius, comm_range, vmax;
    const double *head;               /* observation.Frame.flat, 14 values */
    const struct ddm_raster *raster;  /* NULL: the caller writes comp, own and total */
    const double *ox, *oy, *ring_xy, *box;  /* NULL ox: the caller writes sensor */
    const int64_t *ring_start;
    int64_t n_rings;
    double *pos;        /* cap x 2: positions for the tables */
    double *pv;         /* cap x 4: x, y, vx, vy */
    double *local;      /* cap x 2: positions in the target's frame */
    int64_t *labels;    /* cap */
    int64_t *edges;     /* max_pairs x 2, at least dense_cap (dense_cap - 1) / 2 */
    int64_t *pairs;     /* max_pairs x 2 */
    int64_t *near;      /* cap x k */
    int64_t *sizes;     /* cap: agents per component */
    double *comp, *own; /* cap each */
    double *scalars;    /* 3 x cap: own_cov, group_cov, group_size */
    uint8_t *sensor;    /* cap x n_sensor */
    float *obs;         /* cap x obs_stride */
    int64_t *hits;      /* 2 x cap: collisions per agent, then those with reachable agents */
    double *reward;     /* cap */
    int64_t max_pairs;  /* rows of pairs (and of edges) */
    double discount;    /* gamma_r of Eq. 8 */
    int64_t count, n_edges, n_pairs, largest;
    double total;
};

/* ddm_tables on W->pos[0 .. n); returns the number of components, -1 when out of memory,
 * -2 when n exceeds the buffers. */
int64_t ddm_work_tables(struct ddm_work *W, int64_t n)
{
    if (n < 0 || n > W->cap || n > W->dense_cap || n * (n - 1) / 2 > W->max_pairs)
        return -2;
    int64_t count = ddm_tables(W->pos, n, W->cr2, W->cb2, W->rr, W->k, W->labels, W->edges, &W->n_edges,
                               W->pairs, &W->n_pairs, W->near);
    if (count >= 0)
        W->count = count;
    return count;
}

/* After the tables (W->labels, W->near, W->count and the collision pairs W->pairs, from
 * ddm_work_tables or written by the caller): the raster areas (when W->raster is set; else the
 * caller wrote comp, own and total), the target sensor (when W->ox is set; else the caller wrote
 * it), the agents per component, the observations with the gap view and the open view on W->gap_x,
 * gap_y (n_gap points, each standing for gap_area) and the fleet share, collisions per agent, the penalty and reward
 * (Eqs. 7-9, as sandbox.core.reward) and the largest component (graph.component_key's order),
 * from W->pv[0 .. n). Returns 0; -1 when out of memory, -2 when n or the sizes disagree with the
 * buffers, -3 when a label, neighbour or pair index is out of range. */
int64_t ddm_work_finish(struct ddm_work *W, int64_t n)
{
    if (n < 0 || n > W->cap || W->count < 0 || W->count > n || W->n_pairs < 0 || W->n_pairs > W->max_pairs)
        return -2;
    if (W->obs_size != 15 + W->n_sensor + 5 * W->k || W->obs_stride < W->obs_size + 47 || W->n_gap < 0)
        return -2;
    const int64_t count = W->count, k = W->k;
    for (int64_t i = 0; i < n; i++) {
        if (W->labels[i] < 0 || W->labels[i] >= count)
            return -3;
        for (int64_t s = 0; s < k; s++)
            if (W->near[i * k + s] < -1 || W->near[i * k + s] >= n)
                return -3;
        W->local[2 * i] = W->pv[4 * i] - W->offset_x;
        W->local[2 * i + 1] = W->pv[4 * i + 1] - W->offset_y;
    }
    for (int64_t p = 0; p < 2 * W->n_pairs; p++)
        if (W->pairs[p] < 0 || W->pairs[p] >= n)
            return -3;
    if (W->raster) {
        double total = ddm_raster(W->raster, W->local, n, W->labels, count, W->comp, W->own);
        if (total < 0)
            return -1;
        W->total = total;
    }
    if (W->ox)
        ddm_sensor(W->local, n, W->ox, W->oy, W->n_sensor, W->ring_xy, W->ring_start, W->n_rings, W->box,
                   W->sensor);
    for (int64_t g = 0; g < count; g++)
        W->sizes[g] = 0;
    for (int64_t i = 0; i < n; i++)
        W->sizes[W->labels[i]]++;
    double *own_cov = W->scalars, *group_cov = W->scalars + W->cap, *group_size = W->scalars + 2 * W->cap;
    for (int64_t i = 0; i < n; i++) {
        own_cov[i] = W->own[i] / W->disk_area;
        group_cov[i] = W->comp[W->labels[i]] / W->target_area;
        group_size[i] = (double)(W->sizes[W->labels[i]] - 1) / (double)k;
    }
    ddm_fill_obs(W->pv, n, W->near, k, W->sensor, W->n_sensor, own_cov, group_cov, group_size, W->head, W->radius,
                 W->comm_range, W->vmax, W->obs_stride, W->obs);
    int64_t gap = ddm_gap_view(W->local, n, W->labels, W->gap_x, W->gap_y, W->n_gap, W->radius, W->gap_area,
                               W->obs + W->obs_size, W->obs + W->obs_size + 35, W->obs_stride);
    if (gap < 0)
        return gap;
    gap = ddm_cell_view(W->local, n, W->labels, count, W->gap_x, W->gap_y, W->n_gap, W->radius, W->gap_area,
                        W->obs + W->obs_size + 44, W->obs_stride);
    if (gap < 0)
        return gap;
    for (int64_t i = 0; i < n; i++)
        W->obs[i * W->obs_stride + W->obs_size + 32] = (float)((double)W->sizes[W->labels[i]] / (double)n);
    int64_t *hits = W->hits, *reach = W->hits + W->cap;
    for (int64_t i = 0; i < n; i++)
        hits[i] = reach[i] = 0;
    for (int64_t p = 0; p < W->n_pairs; p++) {
        int64_t i = W->pairs[2 * p], j = W->pairs[2 * p + 1];
        hits[i]++;
        hits[j]++;
        if (W->labels[i] == W->labels[j]) {
            reach[i]++;
            reach[j]++;
        }
    }
    for (int64_t i = 0; i < n; i++)
        W->reward[i] = 100.0 * pow(W->discount, (double)reach[i]) * W->comp[W->labels[i]] / W->target_area;
    /* largest: most agents, then (by under 0.5) most area, then the lowest id */
    W->largest = -1;
    if (count > 0) {
        double top = W->comp[0], best = 0.0;
        for (int64_t g = 1; g < count; g++)
            if (W->comp[g] > top)
                top = W->comp[g];
        double scale = 0.5 / (top + 1.0);
        for (int64_t g = 0; g < count; g++) {
            double key = (double)W->sizes[g] + W->comp[g] * scale;
            if (W->largest < 0 || key > best) {
                W->largest = g;
                best = key;
            }
        }
    }
    return 0;
}
