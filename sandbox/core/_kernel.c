/* The fast path's hot loops in C, behind sandbox.core.backend.CBackend (sandbox/core/kernel.py
 * builds and loads this file). Each function computes what one numpy function computes; the
 * tests compare them with np.allclose:
 *   ddm_tables     sandbox.core.graph.tables (every pair examined)
 *   ddm_fill_obs   sandbox.core.observation.build_observations
 *   ddm_raster     sandbox.core.raster.RasterCoverage.areas
 *   ddm_sensor     sandbox.core.observation.target_sensor (shapely.contains_xy)
 *   ddm_gap_view   sandbox.core.observation.gap_view (in _gap_kernel.c, compiled after this file)
 * ddm_work_tables and ddm_work_finish, the two entry points, run them on one set of buffers
 * (struct ddm_work) that the caller (CBackend) allocates, checks once and reuses; ddm_work_finish
 * also computes what NumpyBackend.evaluate adds around them (agents per component, the three
 * observation scalars, collisions per agent, sandbox.core.reward's penalty and reward, and
 * graph.component_key's largest component). Both check n and every index they read against the
 * sizes recorded in the struct before writing.
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

int64_t ddm_gap_view(const double *pos, int64_t n, const int64_t *labels, const float *px, const float *py,
                     int64_t m, double radius, double point_area, float *out, int64_t stride);

/* Comm graph (Eq. 2), reachable sets (Algorithm 1), collision pairs (Eq. 8) and the
 * neighbour table for n agents; pos is (n, 2) rows of x, y. Returns the number
 * of components, or -1 when out of memory. */
static int64_t ddm_tables(const double *pos, int64_t n, double cr2, double cb2, double rr, int64_t k,
                   int64_t *labels, int64_t *edges, int64_t *n_edges, int64_t *pairs,
                   int64_t *n_pairs, int64_t *near)
{
    double *D = malloc(sizeof(double) * (size_t)(n * n + 1));
    int64_t *parent = malloc(sizeof(int64_t) * (size_t)(2 * n + 1));
    if (!D || !parent) {
        free(D);
        free(parent);
        return -1;
    }
    int64_t *cand = parent + n;
    int64_t ne = 0, np_ = 0;
    for (int64_t i = 0; i < n; i++) {
        double xi = pos[2 * i], yi = pos[2 * i + 1];
        D[i * n + i] = 0.0;
        for (int64_t j = i + 1; j < n; j++) {
            double dx = xi - pos[2 * j];
            double dy = yi - pos[2 * j + 1];
            double d = dx * dx + dy * dy;
            D[i * n + j] = d;
            D[j * n + i] = d;
            if (d <= cr2) {
                edges[2 * ne] = i;
                edges[2 * ne + 1] = j;
                ne++;
            }
            if (d <= cb2 && rr > sqrt(d)) {
                pairs[2 * np_] = i;
                pairs[2 * np_ + 1] = j;
                np_++;
            }
        }
    }
    /* union-find, the larger root hooked onto the smaller: labels in order of each component's lowest index */
    for (int64_t i = 0; i < n; i++)
        parent[i] = i;
    for (int64_t e = 0; e < ne; e++) {
        int64_t a = edges[2 * e], b = edges[2 * e + 1];
        while (parent[a] != a)
            a = parent[a];
        while (parent[b] != b)
            b = parent[b];
        if (a != b) {
            if (a < b)
                parent[b] = a;
            else
                parent[a] = b;
        }
    }
    int64_t count = 0;
    for (int64_t i = 0; i < n; i++) {
        int64_t r = i;
        while (parent[r] != r)
            r = parent[r];
        labels[i] = (r == i) ? count++ : labels[r];
    }
    /* each row: the other members of the component, ascending, stably sorted by distance */
    for (int64_t i = 0; i < n; i++) {
        const double *row = D + i * n;
        int64_t m = 0;
        for (int64_t j = 0; j < n; j++) {
            if (j == i || labels[j] != labels[i])
                continue;
            double d = row[j];
            int64_t at = m;
            while (at > 0 && row[cand[at - 1]] > d) {
                cand[at] = cand[at - 1];
                at--;
            }
            cand[at] = j;
            m++;
        }
        for (int64_t s = 0; s < k; s++)
            near[i * k + s] = s < m ? cand[s] : -1;
    }
    *n_edges = ne;
    *n_pairs = np_;
    free(D);
    free(parent);
    return count;
}

/* The observations (BASE_LAYOUT of sandbox/core/observation.py), as the first values of float32 rows of stride.
 * head = shift[4], scale[4], target[6] (observation.Frame.flat); sensor is (n, n_sensor) 0/1 bytes;
 * own_cov, group_cov and group_size are the three per-agent scalars; near is (n, k), -1 pads. */
static void ddm_fill_obs(const double *pv, int64_t n, const int64_t *near, int64_t k, const uint8_t *sensor,
                  int64_t n_sensor, const double *own_cov, const double *group_cov, const double *group_size,
                  const double *head, double radius, double comm_range, double vmax, int64_t stride,
                  float *out)
{
    static const int xy3[6] = {0, 1, 0, 1, 0, 1};
    const double div[4] = {1.0, 1.0, vmax, vmax};
    for (int64_t i = 0; i < n; i++) {
        const double *me = pv + 4 * i;
        float *o = out + i * stride;
        int64_t c = 0;
        for (int q = 0; q < 4; q++)
            o[c++] = (float)((me[q] - head[q]) / head[4 + q]);
        for (int q = 0; q < 6; q++)
            o[c++] = (float)(head[8 + q] - me[xy3[q]]);
        for (int64_t q = 0; q < n_sensor; q++)
            o[c++] = sensor[i * n_sensor + q] ? 1.0f : 0.0f;
        o[c++] = (float)own_cov[i];
        o[c++] = (float)group_cov[i];
        o[c++] = (float)group_size[i];
        o[c++] = (float)radius;
        o[c++] = (float)comm_range;
        for (int64_t s = 0; s < k; s++) {
            int64_t j = near[i * k + s];
            if (j < 0) {
                for (int q = 0; q < 5; q++)
                    o[c++] = 0.0f;
                continue;
            }
            const double *other = pv + 4 * j;
            for (int q = 0; q < 4; q++)
                o[c++] = (float)((other[q] - me[q]) / div[q]);
            o[c++] = 1.0f;
        }
    }
}

/* A RasterCoverage as areas() reads it (see CBackend.raster_handle for where each field comes from). */
struct ddm_raster {
    double h, radius, origin_x, origin_y, u0, slack;
    int64_t rc, stop_x, stop_y, span_rows0, row_stride, n_xs, n_ys, n_prefix;
    const double *xs_pad, *ys_pad, *prefix;
};

struct ddm_disk {
    int64_t gy0;           /* first window row (padded) */
    int64_t *start, *end;  /* flat prefix indices, one run per window row */
};

static int64_t clamp_index(int64_t v, int64_t n) { return v < 0 ? 0 : (v >= n ? n - 1 : v); }

/* Union of the disks members[0..m) over the raster: rows in order, runs of a row
 * sorted by (start, end), each adding what lies past the furthest end before it. */
static double union_weight(const struct ddm_raster *R, const struct ddm_disk *disks, const int64_t *members,
                           int64_t m, int64_t S, int64_t *sa, int64_t *ea)
{
    const double *q = R->prefix;
    int64_t y0 = disks[members[0]].gy0, y1 = y0;
    for (int64_t t = 1; t < m; t++) {
        int64_t g = disks[members[t]].gy0;
        if (g < y0)
            y0 = g;
        if (g > y1)
            y1 = g;
    }
    y1 += S;
    double sum = 0.0;
    for (int64_t y = y0; y < y1; y++) {
        int64_t cnt = 0;
        for (int64_t t = 0; t < m; t++) {
            const struct ddm_disk *d = disks + members[t];
            int64_t r = y - d->gy0;
            if (r < 0 || r >= S || d->end[r] <= d->start[r])
                continue;
            int64_t s = d->start[r], e = d->end[r], at = cnt;
            while (at > 0 && (sa[at - 1] > s || (sa[at - 1] == s && ea[at - 1] > e))) {
                sa[at] = sa[at - 1];
                ea[at] = ea[at - 1];
                at--;
            }
            sa[at] = s;
            ea[at] = e;
            cnt++;
        }
        int64_t reach = INT64_MIN;
        for (int64_t t = 0; t < cnt; t++) {
            int64_t s0 = sa[t] > reach ? sa[t] : reach;
            int64_t e0 = ea[t] > s0 ? ea[t] : s0;
            sum += q[e0] - q[s0];
            if (ea[t] > reach)
                reach = ea[t];
        }
    }
    return sum;
}

/* RasterCoverage.areas for n disks at pos ((n, 2), the target's frame): component
 * areas into comp[count], own areas into own[n]; returns the total covered area,
 * or -1 when out of memory. */
static double ddm_raster(const struct ddm_raster *R, const double *pos, int64_t n, const int64_t *labels,
                  int64_t count, double *comp, double *own)
{
    const double *q = R->prefix;
    const int64_t S = 2 * R->rc + 1;
    const double rr = R->radius * R->radius;
    for (int64_t g = 0; g < count; g++)
        comp[g] = 0.0;
    for (int64_t i = 0; i < n; i++)
        own[i] = 0.0;
    if (n == 0)
        return 0.0;
    struct ddm_disk *disks = malloc(sizeof(struct ddm_disk) * (size_t)n);
    int64_t *runs = malloc(sizeof(int64_t) * (size_t)(2 * n * S));
    int64_t *touch = malloc(sizeof(int64_t) * (size_t)(4 * n + 2 * count + 2));
    if (!disks || !runs || !touch) {
        free(disks);
        free(runs);
        free(touch);
        return -1.0;
    }
    int64_t *members = touch + n, *sa = touch + 2 * n, *ea = touch + 3 * n;
    int64_t *first = touch + 4 * n, *size = first + count + 1;
    int64_t m = 0;
    for (int64_t i = 0; i < n; i++) {
        double px = pos[2 * i], py = pos[2 * i + 1];
        double fx = floor((px - R->origin_x) / R->h) + (double)R->rc;
        double fy = floor((py - R->origin_y) / R->h) + (double)R->rc;
        /* tested as doubles first: casting NaN or a huge value to an integer is undefined */
        if (!(fx >= 0.0 && fx < (double)R->stop_x && fy >= 0.0 && fy < (double)R->stop_y))
            continue;  /* the disk misses the raster */
        int64_t cy = (int64_t)fy;
        struct ddm_disk *d = disks + i;
        d->gy0 = cy + R->span_rows0;
        d->start = runs + 2 * i * S;
        d->end = d->start + S;
        double u = px / R->h + R->u0;
        double mine = 0.0;
        for (int64_t s = 0; s < S; s++) {
            int64_t gy = d->gy0 + s;
            double dy = R->ys_pad[clamp_index(gy, R->n_ys)] - py;
            double dy2 = dy * dy;
            double rest = rr - dy2;
            double half = sqrt(rest > 0.0 ? rest : 0.0) / R->h;
            int64_t lo = -(int64_t)floor((half - u) + R->slack);
            int64_t hi = (int64_t)floor((u + half) + R->slack);
            double d0 = R->xs_pad[clamp_index(lo, R->n_xs)] - px;
            double d1 = R->xs_pad[clamp_index(hi, R->n_xs)] - px;
            lo += (dy2 + d0 * d0 > rr);
            hi += 1 - (dy2 + d1 * d1 > rr);
            int64_t base = gy * R->row_stride;
            int64_t a = clamp_index(base + lo, R->n_prefix);
            int64_t b = clamp_index(base + hi, R->n_prefix);
            if (b < a)
                b = a;
            d->start[s] = a;
            d->end[s] = b;
            mine += q[b] - q[a];
        }
        own[i] = mine;
        touch[m++] = i;
    }
    double total = 0.0;
    if (m == 0)
        goto done;
    /* touching disks grouped by component (counting sort, ascending index within a group) */
    for (int64_t g = 0; g <= count; g++)
        size[g] = 0;
    for (int64_t t = 0; t < m; t++)
        size[labels[touch[t]]]++;
    first[0] = 0;
    for (int64_t g = 0; g < count; g++)
        first[g + 1] = first[g] + size[g];
    for (int64_t g = 0; g < count; g++)
        size[g] = 0;
    for (int64_t t = 0; t < m; t++) {
        int64_t g = labels[touch[t]];
        members[first[g] + size[g]++] = touch[t];
    }
    for (int64_t g = 0; g < count; g++) {
        if (size[g] == 1)
            comp[g] = own[members[first[g]]];
        else if (size[g] > 1)
            comp[g] = union_weight(R, disks, members + first[g], size[g], S, sa, ea);
    }
    if (count == 1)  /* one component: the total is its area */
        total = comp[0];
    else
        total = union_weight(R, disks, touch, m, S, sa, ea);
done:
    free(disks);
    free(runs);
    free(touch);
    return total;
}

/* Is (px, py) inside the polygon whose rings (exterior, then holes) are given as
 * closed vertex lists xy[2 * start[r] .. 2 * start[r + 1])? Even-odd crossings over
 * every ring; a point on an edge is outside, as in shapely's contains_xy. */
static int inside_rings(double px, double py, const double *xy, const int64_t *start, int64_t n_rings)
{
    int in = 0;
    for (int64_t r = 0; r < n_rings; r++) {
        for (int64_t v = start[r]; v + 1 < start[r + 1]; v++) {
            double x1 = xy[2 * v], y1 = xy[2 * v + 1], x2 = xy[2 * v + 2], y2 = xy[2 * v + 3];
            double lo_x = x1 < x2 ? x1 : x2, hi_x = x1 < x2 ? x2 : x1;
            double lo_y = y1 < y2 ? y1 : y2, hi_y = y1 < y2 ? y2 : y1;
            if (px >= lo_x && px <= hi_x && py >= lo_y && py <= hi_y &&
                (x2 - x1) * (py - y1) == (y2 - y1) * (px - x1))
                return 0;  /* on the boundary */
            if ((y1 > py) != (y2 > py) && px < (x2 - x1) * (py - y1) / (y2 - y1) + x1)
                in = !in;
        }
    }
    return in;
}

/* The target sensor: for each of the n agents at pos ((n, 2), the target's frame),
 * whether each of its m sample offsets (ox, oy) lands inside the target. out is (n, m). */
static void ddm_sensor(const double *pos, int64_t n, const double *ox, const double *oy, int64_t m,
                const double *xy, const int64_t *start, int64_t n_rings, const double *box, uint8_t *out)
{
    for (int64_t i = 0; i < n; i++) {
        for (int64_t s = 0; s < m; s++) {
            double px = pos[2 * i] + ox[s], py = pos[2 * i + 1] + oy[s];
            out[i * m + s] = (px >= box[0] && px <= box[2] && py >= box[1] && py <= box[3]) &&
                             inside_rings(px, py, xy, start, n_rings);
        }
    }
}

/* The buffers and constants of one swarm's evaluations (see CBackend in backend.py, which
 * allocates every buffer for cap agents, k neighbour slots and n_sensor sensor points). */
struct ddm_work {
    int64_t cap, dense_cap, k, n_sensor, obs_size;
    /* observation rows: obs_stride = obs_size values, then the gap view's 32 on the n_gap points */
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
 * it), the agents per component, the observations with the gap view on W->gap_x, gap_y (n_gap
 * points, each standing for gap_area), collisions per agent, the penalty and reward
 * (Eqs. 7-9, as sandbox.core.reward) and the largest component (graph.component_key's order),
 * from W->pv[0 .. n). Returns 0; -1 when out of memory, -2 when n or the sizes disagree with the
 * buffers, -3 when a label, neighbour or pair index is out of range. */
int64_t ddm_work_finish(struct ddm_work *W, int64_t n)
{
    if (n < 0 || n > W->cap || W->count < 0 || W->count > n || W->n_pairs < 0 || W->n_pairs > W->max_pairs)
        return -2;
    if (W->obs_size != 15 + W->n_sensor + 5 * W->k || W->obs_stride != W->obs_size + 32 || W->n_gap < 0)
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
                               W->obs + W->obs_size, W->obs_stride);
    if (gap < 0)
        return gap;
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
