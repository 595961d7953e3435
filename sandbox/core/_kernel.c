/* The fast path's hot loops in C, behind sandbox.core.backend.CBackend (sandbox/core/kernel.py
 * builds and loads this file). Each function computes what one numpy function computes; the
 * tests compare them with np.allclose:
 *   ddm_tables     sandbox.core.graph.tables (every pair examined)
 *   ddm_fill_obs   sandbox.core.observation.build_observations
 *   ddm_raster     sandbox.core.raster.RasterCoverage.areas
 *   ddm_sensor     sandbox.core.observation.target_sensor (shapely.contains_xy)
 *   ddm_gap_view   sandbox.core.observation.gap_view (_gap_kernel.c)
 * _work_kernel.c holds the two entry points, which run them on one set of buffers.
 * sandbox/core/kernel.py compiles _kernel.c, _gap_kernel.c and _work_kernel.c, in this order, as one unit.
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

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
