/*
 * roy.c -- Roy-Cox n-camera stereo as one max-flow (S. Roy, "Stereo without
 * epipolar lines: a maximum-flow formulation", IJCV 1999): the variance matching
 * cost of eq. 3 for rectified multi-baseline cameras, and the exact minimum of
 * eq. 5 on the 3-D mesh of sec. 4 (built by the exact layered optimizer of
 * mrf_exact.c, whose linear fast path is exactly Roy's eq. 4 with the infinite
 * reverse label edges of sec. 4.2).
 */
#include <string.h>
#include <math.h>
#include <float.h>
#include "gcut_internal.h"
#include "mrf_internal.h"

static gcut_status efail(char *errbuf, size_t len, gcut_status code, const char *msg,
                         const char *detail)
{
    if (errbuf != NULL && len > 0) {
        if (detail != NULL)
            gcut__format(errbuf, len, "%s: %s", msg, detail);
        else
            gcut__format(errbuf, len, "%s", msg);
    }
    return code;
}

gcut_status gcut_roy_solve(const gcut_index dims[2], int n_depths, const float *costs,
                           size_t n_costs, double smoothness, const double *weights,
                           size_t n_weights, int *labels, size_t n_labels, double *energy,
                           char *errbuf, size_t errbuf_len)
{
    gcut_mrf *m = NULL;
    gcut_index d3[3];
    size_t np;
    gcut_status st;
    double e = 0, folds = 0;
    char msg[GCUT_ERRMSG_SIZE];

    if (errbuf != NULL && errbuf_len > 0)
        errbuf[0] = '\0';
    if (dims == NULL || costs == NULL || labels == NULL)
        return efail(errbuf, errbuf_len, GCUT_EINVAL, "gcut_roy_solve: NULL argument", NULL);
    if (dims[0] < 1 || dims[1] < 1 || n_depths < 1)
        return efail(errbuf, errbuf_len, GCUT_EINVAL,
                     "gcut_roy_solve: need width, height and n_depths >= 1", NULL);
    if ((double)dims[0] * (double)dims[1] > (double)GCUT_INDEX_MAX)
        return efail(errbuf, errbuf_len, GCUT_EOVERFLOW, "gcut_roy_solve: image too large", NULL);
    np = (size_t)dims[0] * (size_t)dims[1];
    if (n_labels != np) {
        gcut__format(msg, sizeof msg, "gcut_roy_solve: labels must hold %lu values, got %lu",
                     (unsigned long)np, (unsigned long)n_labels);
        return efail(errbuf, errbuf_len, GCUT_EINVAL, msg, NULL);
    }
    if (!(smoothness >= 0 && smoothness - smoothness == 0.0))
        return efail(errbuf, errbuf_len, GCUT_EINVAL,
                     "gcut_roy_solve: smoothness K must be finite and >= 0", NULL);
    st = gcut_mrf_create(&m, (gcut_index)np, n_depths, NULL);
    if (st != GCUT_OK)
        return efail(errbuf, errbuf_len, st, "gcut_roy_solve: cannot create the problem",
                     gcut_strerror(st));
    d3[0] = dims[0];
    d3[1] = dims[1];
    d3[2] = 1;
    if ((st = gcut_mrf_set_data_costs_f(m, costs, n_costs)) != GCUT_OK ||
        (st = gcut_mrf_set_smooth(m, GCUT_V_LINEAR, smoothness, -1.0)) != GCUT_OK ||
        (st = gcut_mrf_set_grid(m, d3, 4, weights, weights == NULL ? 0 : n_weights)) != GCUT_OK ||
        (st = gcut_mrf_optimize(m, GCUT_OPT_EXACT, &e)) != GCUT_OK) {
        st = efail(errbuf, errbuf_len, st, "gcut_roy_solve", gcut_mrf_errmsg(m));
        gcut_mrf_free(m);
        return st;
    }
    gcut_mrf_stat(m, GCUT_STAT_FOLDS, &folds);
    gcut_mrf_get_labels(m, labels, np);
    gcut_mrf_free(m);
    if (folds != 0) /* cannot happen: reverse label edges are infinite */
        return efail(errbuf, errbuf_len, GCUT_EINVAL, "gcut_roy_solve: internal error, a pixel "
                     "column was cut more than once", NULL);
    if (energy != NULL)
        *energy = e;
    return GCUT_OK;
}

/* bilinear sample of channel c at (x, y), coordinates clamped to the image */
static double sample(const float *img, gcut_index W, gcut_index H, int C, int c, double x,
                     double y)
{
    gcut_index x0, y0, x1, y1;
    double fx, fy, v00, v01, v10, v11;
    if (x < 0) x = 0;
    if (y < 0) y = 0;
    if (x > (double)(W - 1)) x = (double)(W - 1);
    if (y > (double)(H - 1)) y = (double)(H - 1);
    x0 = (gcut_index)x;
    y0 = (gcut_index)y;
    fx = x - (double)x0;
    fy = y - (double)y0;
    x1 = x0 + 1 < W ? x0 + 1 : x0;
    y1 = y0 + 1 < H ? y0 + 1 : y0;
    v00 = img[((size_t)y0 * (size_t)W + (size_t)x0) * (size_t)C + (size_t)c];
    if (fx == 0 && fy == 0)
        return v00;
    v01 = img[((size_t)y0 * (size_t)W + (size_t)x1) * (size_t)C + (size_t)c];
    v10 = img[((size_t)y1 * (size_t)W + (size_t)x0) * (size_t)C + (size_t)c];
    v11 = img[((size_t)y1 * (size_t)W + (size_t)x1) * (size_t)C + (size_t)c];
    return (1 - fy) * ((1 - fx) * v00 + fx * v01) + fy * ((1 - fx) * v10 + fx * v11);
}

gcut_status gcut_roy_cost_rectified(int n_views, const float *const *images, gcut_index width,
                                    gcut_index height, int channels, const double *offsets,
                                    int n_depths, const double *disparities, float *costs,
                                    size_t n_costs, char *errbuf, size_t errbuf_len)
{
    size_t want;
    gcut_index x, y;
    int i, d, c;
    char msg[GCUT_ERRMSG_SIZE];
    if (errbuf != NULL && errbuf_len > 0)
        errbuf[0] = '\0';
    if (images == NULL || offsets == NULL || costs == NULL)
        return efail(errbuf, errbuf_len, GCUT_EINVAL, "gcut_roy_cost_rectified: NULL argument",
                     NULL);
    if (n_views < 1 || width < 1 || height < 1 || channels < 1 || n_depths < 1)
        return efail(errbuf, errbuf_len, GCUT_EINVAL,
                     "gcut_roy_cost_rectified: need n_views, width, height, channels, n_depths >= 1",
                     NULL);
    for (i = 0; i < n_views; i++) {
        if (images[i] == NULL) {
            gcut__format(msg, sizeof msg, "gcut_roy_cost_rectified: image %d is NULL", i);
            return efail(errbuf, errbuf_len, GCUT_EINVAL, msg, NULL);
        }
        if (!(offsets[2 * i] - offsets[2 * i] == 0.0) ||
            !(offsets[2 * i + 1] - offsets[2 * i + 1] == 0.0)) {
            gcut__format(msg, sizeof msg, "gcut_roy_cost_rectified: offset of view %d is not finite", i);
            return efail(errbuf, errbuf_len, GCUT_EINVAL, msg, NULL);
        }
    }
    if (disparities != NULL)
        for (d = 0; d < n_depths; d++)
            if (!(disparities[d] - disparities[d] == 0.0)) {
                gcut__format(msg, sizeof msg, "gcut_roy_cost_rectified: disparity %d is not finite", d);
                return efail(errbuf, errbuf_len, GCUT_EINVAL, msg, NULL);
            }
    if ((double)width * (double)height * (double)n_depths > 1e18)
        return efail(errbuf, errbuf_len, GCUT_EOVERFLOW, "gcut_roy_cost_rectified: too large", NULL);
    want = (size_t)width * (size_t)height * (size_t)n_depths;
    if (n_costs != want) {
        gcut__format(msg, sizeof msg, "gcut_roy_cost_rectified: costs must hold W*H*n_depths = %lu "
                     "values, got %lu", (unsigned long)want, (unsigned long)n_costs);
        return efail(errbuf, errbuf_len, GCUT_EINVAL, msg, NULL);
    }
    for (y = 0; y < height; y++)
        for (x = 0; x < width; x++)
            for (d = 0; d < n_depths; d++) {
                double s = disparities == NULL ? (double)d : disparities[d], cost = 0;
                for (c = 0; c < channels; c++) {
                    double sum = 0, sum2 = 0, mean;
                    for (i = 0; i < n_views; i++) {
                        double v = sample(images[i], width, height, channels, c,
                                          (double)x + offsets[2 * i] * s,
                                          (double)y + offsets[2 * i + 1] * s);
                        sum += v;
                        sum2 += v * v;
                    }
                    mean = sum / n_views;
                    /* (1/n) sum (v - mean)^2 = (1/n) sum v^2 - mean^2 */
                    cost += sum2 / n_views - mean * mean;
                }
                if (cost < 0)
                    cost = 0; /* rounding */
                if (!(cost <= FLT_MAX)) {
                    gcut__format(msg, sizeof msg, "gcut_roy_cost_rectified: the variance at pixel (%ld, %ld), "
                                 "depth %d is %g, past the float range (image values too large or not finite)",
                                 (long)x, (long)y, d, cost);
                    return efail(errbuf, errbuf_len, GCUT_EOVERFLOW, msg, NULL);
                }
                costs[((size_t)y * (size_t)width + (size_t)x) * (size_t)n_depths + (size_t)d] =
                    (float)cost;
            }
    return GCUT_OK;
}
