/* The gap, open and cell views in C (sandbox.core.observation's gap_view, open_view and cell_view are the
 * references; tests/core/test_backend.py and tests/core/test_cell_view.py hold the two equal). Compiled
 * after _kernel.c and before _work_kernel.c, whose ddm_work_finish calls them, into one module by
 * sandbox/core/kernel.py. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define GAP_SECTORS 8
#define GAP_BANDS 4
#define OPEN_UNIT 0.1 /* observation.OPEN_UNIT */
#define CELL_REACH 4.0 /* observation.CELL_REACH */

/* The gap view and the open view of n UAVs at pos ((n, 2) rows, the target's frame) with component
 * labels, on the m target points (px, py) (float32, as numpy casts them), each standing for point_area:
 * the gap view's 32 values of UAV i, column sector * 4 + band, go to out[i * stride ...], the open view's
 * 8, column sector, to open_out[i * stride ...], as float32. The arithmetic is numpy's: float32 offsets
 * and squared distances against float32 thresholds, then a = count * point_area / (pi r^2) (the open
 * view's in OPEN_UNIT disk areas) and a / (1 + a) in double. Called by ddm_work_finish. Returns 0,
 * -1 when out of memory, -3 when a label is outside 0 .. n - 1. */
static int64_t ddm_gap_view(const double *pos, int64_t n, const int64_t *labels, const float *px, const float *py,
                     int64_t m, double radius, double point_area, float *out, float *open_out, int64_t stride)
{
    const int64_t width = GAP_SECTORS * GAP_BANDS;
    int64_t count = 0;
    for (int64_t i = 0; i < n; i++) {
        if (labels[i] < 0 || labels[i] >= n)
            return -3;
        if (labels[i] >= count)
            count = labels[i] + 1;
    }
    if (n == 0 || m == 0) {
        for (int64_t i = 0; i < n; i++) {
            memset(out + i * stride, 0, sizeof(float) * (size_t)width);
            memset(open_out + i * stride, 0, sizeof(float) * GAP_SECTORS);
        }
        return 0;
    }
    uint8_t *per = calloc((size_t)(count * m), 1); /* coverers per (component, point), capped at 2 */
    uint8_t *cell = malloc((size_t)(2 * m)); /* one UAV's gap-view column for each point, then its open-view sector */
    if (!per || !cell) {
        free(per), free(cell);
        return -1;
    }
    uint8_t *open_cell = cell + m;
    const float r2 = (float)(radius * radius);
    float edge2[GAP_BANDS - 1];
    for (int b = 0; b < GAP_BANDS - 1; b++) {
        double e = (double)(2 << b) * radius; /* band edges at 2r, 4r, 8r */
        edge2[b] = (float)(e * e);
    }
    const float e0 = edge2[0], e1 = edge2[1], e2 = edge2[2];
    const double unit = point_area / (M_PI * (radius * radius)); /* one point's area in disk areas */
    const double open_unit = point_area / (OPEN_UNIT * M_PI * (radius * radius));
    for (int64_t i = 0; i < n; i++) {
        const float xi = (float)pos[2 * i], yi = (float)pos[2 * i + 1];
        uint8_t *row = per + labels[i] * m;
        for (int64_t p = 0; p < m; p++) {
            const float dx = px[p] - xi, dy = py[p] - yi;
            row[p] += (uint8_t)((dx * dx + dy * dy < r2) & (row[p] < 2)); /* branch-free: vectorizable */
        }
    }
    for (int64_t i = 0; i < n; i++) {
        const float xi = (float)pos[2 * i], yi = (float)pos[2 * i + 1];
        const uint8_t *row = per + labels[i] * m;
        for (int64_t p = 0; p < m; p++) { /* branch-free int32 arithmetic, so that it vectorizes */
            const float dx = px[p] - xi, dy = py[p] - yi;
            const float d2 = dx * dx + dy * dy;
            const int32_t s = dy < 0.0f, t = dx < 0.0f, u = fabsf(dy) > fabsf(dx);
            const int32_t sector = 4 * s + 2 * (t ^ s) + (u ^ t ^ s); /* 45 degrees each, from east, counter-clockwise */
            const int32_t band = (d2 >= e0) + (d2 >= e1) + (d2 >= e2);
            const int32_t gap = (int32_t)row[p] == (int32_t)(d2 < r2); /* 0 where another member covers it */
            const int32_t at = sector * GAP_BANDS + band;
            cell[p] = (uint8_t)(at + (1 - gap) * ((int32_t)width - at)); /* width: not a gap */
            const int32_t open = ((int32_t)row[p] == 0) & (d2 < e0); /* no member covers it, within 2r */
            open_cell[p] = (uint8_t)(sector + (1 - open) * (GAP_SECTORS - sector)); /* GAP_SECTORS: not open */
        }
        /* four histograms of each view: no chains of stores to one count */
        int64_t hist[4][GAP_SECTORS * GAP_BANDS + 1] = {{0}}, open_hist[4][GAP_SECTORS + 1] = {{0}};
        int64_t p = 0;
        for (; p + 4 <= m; p += 4) {
            hist[0][cell[p]]++, hist[1][cell[p + 1]]++, hist[2][cell[p + 2]]++, hist[3][cell[p + 3]]++;
            open_hist[0][open_cell[p]]++, open_hist[1][open_cell[p + 1]]++;
            open_hist[2][open_cell[p + 2]]++, open_hist[3][open_cell[p + 3]]++;
        }
        for (; p < m; p++)
            hist[0][cell[p]]++, open_hist[0][open_cell[p]]++;
        for (int64_t c = 0; c < width; c++) {
            const double a = (double)(hist[0][c] + hist[1][c] + hist[2][c] + hist[3][c]) * unit;
            out[i * stride + c] = (float)(a / (1.0 + a));
        }
        for (int64_t c = 0; c < GAP_SECTORS; c++) {
            const double a = (double)(open_hist[0][c] + open_hist[1][c] + open_hist[2][c] + open_hist[3][c]) * open_unit;
            open_out[i * stride + c] = (float)(a / (1.0 + a));
        }
    }
    free(per), free(cell);
    return 0;
}

/* The cell view of n UAVs at pos with component labels 0 .. count - 1 (checked by the caller) on the gap view's m
 * points: UAV i's Voronoi cell among its component is the points no other member lies nearer to (squared
 * distances in float32, as the gap view's). Its centroid minus pos[i], in radii, shortened to CELL_REACH
 * (0, 0 for an empty cell), and its area a in disk areas as a / (1 + a) go to out[i * stride ...] as
 * float32. Returns 0, or -1 when out of memory. */
static int64_t ddm_cell_view(const double *pos, int64_t n, const int64_t *labels, int64_t count, const float *px,
                             const float *py, int64_t m, double radius, double point_area, float *out, int64_t stride)
{
    if (n == 0 || m == 0) {
        for (int64_t i = 0; i < n; i++)
            memset(out + i * stride, 0, sizeof(float) * 3);
        return 0;
    }
    float *nearest = malloc(sizeof(float) * (size_t)(count * m)); /* per (component, point): its nearest member */
    if (!nearest)
        return -1;
    for (int64_t c = 0; c < count * m; c++)
        nearest[c] = INFINITY;
    for (int64_t i = 0; i < n; i++) {
        const float xi = (float)pos[2 * i], yi = (float)pos[2 * i + 1];
        float *row = nearest + labels[i] * m;
        for (int64_t p = 0; p < m; p++) {
            const float dx = px[p] - xi, dy = py[p] - yi;
            const float d2 = dx * dx + dy * dy;
            row[p] = d2 < row[p] ? d2 : row[p];
        }
    }
    const double unit = point_area / (M_PI * (radius * radius));
    for (int64_t i = 0; i < n; i++) {
        const float xi = (float)pos[2 * i], yi = (float)pos[2 * i + 1];
        const float *row = nearest + labels[i] * m;
        double sx = 0.0, sy = 0.0;
        int64_t held = 0;
        for (int64_t p = 0; p < m; p++) {
            const float dx = px[p] - xi, dy = py[p] - yi;
            if (dx * dx + dy * dy <= row[p]) {
                sx += (double)px[p], sy += (double)py[p];
                held++;
            }
        }
        float *o = out + i * stride;
        if (held > 0) {
            double ox = (sx / (double)held - pos[2 * i]) / radius, oy = (sy / (double)held - pos[2 * i + 1]) / radius;
            const double norm = sqrt(ox * ox + oy * oy), cap = CELL_REACH / (norm > 1e-12 ? norm : 1e-12);
            if (cap < 1.0)
                ox *= cap, oy *= cap;
            o[0] = (float)ox, o[1] = (float)oy;
        } else {
            o[0] = o[1] = 0.0f;
        }
        const double a = (double)held * unit;
        o[2] = (float)(a / (1.0 + a));
    }
    free(nearest);
    return 0;
}
