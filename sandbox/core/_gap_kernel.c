/* The gap view in C (sandbox.core.observation.gap_view is the reference; tests/core/test_backend.py
 * holds the two equal). Built with _kernel.c into one module by sandbox/core/kernel.py. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define GAP_SECTORS 8
#define GAP_BANDS 4

/* The gap view of n UAVs at pos ((n, 2) rows, the target's frame) with component labels, on the m
 * target points pts ((m, 2) float32 rows, as numpy casts them), each standing for point_area: out is (n, 32) float32, column
 * sector * 4 + band. The arithmetic is numpy's: float32 offsets and squared distances against
 * float32 thresholds, then a = count * point_area / (pi r^2) and a / (1 + a) in double. Returns 0,
 * -1 when out of memory, -3 when a label is outside 0 .. n - 1. */
int64_t ddm_gap_view(const double *pos, int64_t n, const int64_t *labels, const float *pts, int64_t m,
                     double radius, double point_area, float *out)
{
    static const int octant[8] = {0, 1, 3, 2, 7, 6, 4, 5}; /* by 4 (dy < 0) + 2 (dx < 0) + (|dy| > |dx|) */
    const int64_t width = GAP_SECTORS * GAP_BANDS;
    int64_t count = 0;
    for (int64_t i = 0; i < n; i++) {
        if (labels[i] < 0 || labels[i] >= n)
            return -3;
        if (labels[i] >= count)
            count = labels[i] + 1;
    }
    memset(out, 0, sizeof(float) * (size_t)(n * width));
    if (n == 0 || m == 0)
        return 0;
    uint8_t *per = calloc((size_t)(count * m), 1); /* coverers per (component, point), capped at 2 */
    int64_t *counts = calloc((size_t)(n * width), sizeof(int64_t));
    if (!per || !counts) {
        free(per), free(counts);
        return -1;
    }
    const float r2 = (float)(radius * radius);
    float edge2[GAP_BANDS - 1];
    for (int b = 0; b < GAP_BANDS - 1; b++) {
        double e = (double)(2 << b) * radius; /* band edges at 2r, 4r, 8r */
        edge2[b] = (float)(e * e);
    }
    for (int64_t i = 0; i < n; i++) {
        const float xi = (float)pos[2 * i], yi = (float)pos[2 * i + 1];
        uint8_t *row = per + labels[i] * m;
        for (int64_t p = 0; p < m; p++) {
            const float dx = pts[2 * p] - xi, dy = pts[2 * p + 1] - yi;
            row[p] += (uint8_t)((dx * dx + dy * dy < r2) & (row[p] < 2)); /* branch-free: vectorizable */
        }
    }
    for (int64_t i = 0; i < n; i++) {
        const float xi = (float)pos[2 * i], yi = (float)pos[2 * i + 1];
        const uint8_t *row = per + labels[i] * m;
        int64_t *cell = counts + i * width;
        for (int64_t p = 0; p < m; p++) {
            const float dx = pts[2 * p] - xi, dy = pts[2 * p + 1] - yi;
            const float d2 = dx * dx + dy * dy;
            const int key = 4 * (dy < 0) + 2 * (dx < 0) + (fabsf(dy) > fabsf(dx));
            const int band = (d2 >= edge2[0]) + (d2 >= edge2[1]) + (d2 >= edge2[2]);
            cell[octant[key] * GAP_BANDS + band] += row[p] == (uint8_t)(d2 < r2); /* 0 where another member covers it */
        }
    }
    const double unit = point_area / (M_PI * (radius * radius));
    for (int64_t c = 0; c < n * width; c++) {
        const double a = (double)counts[c] * unit;
        out[c] = (float)(a / (1.0 + a));
    }
    free(per), free(counts);
    return 0;
}
