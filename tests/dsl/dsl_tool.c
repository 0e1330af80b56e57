/*
 * dsl_tool.c -- driver of the DSL golden tests and benchmarks (not installed).
 *
 *   dsl_tool check SPEC            describe the spec, or print its error
 *   dsl_tool eval SPEC [P=V ...]   bind small synthetic inputs, build, print a digest
 *                                  of the costs and weights (and run when solvers exist
 *                                  with --run)
 *   dsl_tool run SPEC NAME=RAW:WxHxDxC ... [--set P=V] [-o OUT.raw] [--costs-only]
 *                                  RAW = float32 samples; prints energy and timings
 */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include <time.h>
#include "gcut.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

static int load(const char *spec, gcut_spec **s)
{
    gcut_diag d;
    gcut_status st = gcut_spec_parse_file(s, spec, NULL, &d);
    if (st != GCUT_OK) {
        if (d.line > 0) printf("%s:%d:%d: %s\n", d.source, d.line, d.col, d.msg);
        else printf("%s: %s\n", d.source, d.msg);
        printf("status %d (%s)\n", st, gcut_strerror(st));
        return 1;
    }
    return 0;
}

static int set_params(gcut_spec *s, int argc, char **argv, int i0)
{
    int i;
    for (i = i0; i < argc; i++) {
        char buf[256], *eq;
        if (strcmp(argv[i], "--run") == 0 || strcmp(argv[i], "--set") == 0) continue;
        if (strlen(argv[i]) >= sizeof buf) continue;
        strcpy(buf, argv[i]);
        eq = strchr(buf, '=');
        if (eq == NULL) continue;
        *eq = '\0';
        if (gcut_spec_set_param_str(s, buf, eq + 1) != GCUT_OK) {
            printf("set: %s\n", gcut_spec_errmsg(s));
            return 1;
        }
    }
    return 0;
}

/* deterministic pseudo-random images with some structure */
static unsigned rng = 12345;
static float rnd(void) { rng = rng * 1103515245u + 12345u; return (float)((rng >> 8) & 0xffff) / 65536.0f; }

static int synth(gcut_spec *s, gcut_index W, gcut_index H, gcut_index D)
{
    int i, n = gcut_spec_input_count(s);
    for (i = 0; i < n; i++) {
        const char *name;
        int kind, c;
        gcut_array a;
        size_t k, m;
        gcut_index x, y, z;
        gcut_spec_input_info(s, i, &name, &kind, NULL, NULL);
        if (kind == GCUT_SPEC_IN_CAMERAS) continue;
        c = kind == GCUT_SPEC_IN_RGB ? 3 : 1;
        a.w = W; a.h = H; a.d = (kind == GCUT_SPEC_IN_VOLUME || kind == GCUT_SPEC_IN_SEEDS) ? D : 1;
        a.c = c;
        m = (size_t)W * H * a.d * c;
        a.data = (float *)malloc(m * sizeof(float));
        for (z = 0; z < a.d; z++) for (y = 0; y < H; y++) for (x = 0; x < W; x++) {
            size_t p = ((size_t)z * H + y) * W + x;
            for (k = 0; k < (size_t)c; k++) {
                float v;
                if (kind == GCUT_SPEC_IN_SEEDS) v = x == 0 ? 0.0f : x == W - 1 ? 255.0f : 7.0f;
                else v = (float)floor(((x + i) % 4 < 2 ? 60 : 180) + 40 * rnd() + 10 * k);
                a.data[p * c + k] = v;
            }
        }
        if (gcut_spec_bind(s, name, &a) != GCUT_OK) {
            printf("bind: %s\n", gcut_spec_errmsg(s));
            free(a.data);
            return 1;
        }
        free(a.data);
    }
    return 0;
}

static int cmd_eval(int argc, char **argv)
{
    gcut_spec *s;
    const float *d;
    const double *w, *lv;
    size_t n, nw, k;
    int L, no, run = 0, i, D = 1;
    double sum = 0, sq = 0, ws = 0, wq = 0, kind;
    if (load(argv[2], &s)) return 1;
    for (i = 3; i < argc; i++) if (strcmp(argv[i], "--run") == 0) run = 1;
    for (i = 0; i < gcut_spec_input_count(s); i++) {
        int kd;
        gcut_spec_input_info(s, i, NULL, &kd, NULL, NULL);
        if (kd == GCUT_SPEC_IN_VOLUME) D = 3;
    }
    if (set_params(s, argc, argv, 3) || synth(s, 7, 5, D)) { gcut_spec_free(s); return 1; }
    if (gcut_spec_build(s) != GCUT_OK) {
        printf("build: %s\n", gcut_spec_errmsg(s));
        gcut_spec_free(s);
        return 1;
    }
    gcut_spec_data_costs(s, &d, &n, &L);
    gcut_spec_weights(s, &w, &nw, &no);
    gcut_spec_label_values(s, &lv, &L);
    gcut_spec_stat(s, GCUT_SPEC_STAT_SMOOTH_KIND, &kind);
    for (k = 0; k < n; k++) { sum += d[k]; sq += (double)d[k] * d[k]; }
    for (k = 0; k < nw; k++) { ws += w[k]; wq += w[k] * w[k]; }
    printf("labels %d (%g .. %g) smooth-kind %g\n", L, lv[0], lv[L - 1], kind);
    printf("data n=%lu sum=%.6g sumsq=%.6g first=", (unsigned long)n, sum, sq);
    for (k = 0; k < n && k < 6; k++) printf("%s%.6g", k ? "," : "", d[k]);
    printf("\nweights n=%lu offsets=%d sum=%.6g sumsq=%.6g\n", (unsigned long)nw, no, ws, wq);
    if (run) {
        double e;
        gcut_status st = gcut_spec_run(s, &e);
        double gm = 0;
        gcut_spec_stat(s, GCUT_SPEC_STAT_GLOBAL_MIN, &gm);
        if (st != GCUT_OK) printf("run: %s\n", gcut_spec_errmsg(s));
        else if (!gm) printf("run ok (approximate optimizer: result not compared)\n");
        else printf("energy %.6g (global minimum)\n", e);
    }
    gcut_spec_free(s);
    return 0;
}

static int cmd_run(int argc, char **argv)
{
    gcut_spec *s;
    const char *outp = NULL;
    int i, costs_only = 0;
    double t0, t1, e = 0, tb = 0, to = 0;
    gcut_status st;
    if (load(argv[2], &s)) return 1;
    for (i = 3; i < argc; i++) {
        if (strcmp(argv[i], "-o") == 0 && i + 1 < argc) { outp = argv[++i]; continue; }
        if (strcmp(argv[i], "--costs-only") == 0) { costs_only = 1; continue; }
        if (strcmp(argv[i], "--set") == 0 && i + 1 < argc) {
            char *eq = strchr(argv[++i], '=');
            if (eq == NULL) return 2;
            *eq = '\0';
            if (gcut_spec_set_param_str(s, argv[i], eq + 1) != GCUT_OK) {
                fprintf(stderr, "%s\n", gcut_spec_errmsg(s));
                return 1;
            }
            continue;
        }
        {
            char *eq = strchr(argv[i], '='), *colon;
            gcut_array a;
            long w, h, d, c;
            FILE *f;
            size_t n;
            if (eq == NULL) return 2;
            *eq = '\0';
            colon = strrchr(eq + 1, ':');
            if (colon == NULL || sscanf(colon + 1, "%ldx%ldx%ldx%ld", &w, &h, &d, &c) != 4) return 2;
            *colon = '\0';
            f = fopen(eq + 1, "rb");
            if (f == NULL) { fprintf(stderr, "cannot open %s\n", eq + 1); return 1; }
            a.w = w; a.h = h; a.d = d; a.c = (int)c;
            n = (size_t)(w * h * d * c);
            a.data = (float *)malloc(n * sizeof(float));
            if (fread(a.data, sizeof(float), n, f) != n) { fprintf(stderr, "short file %s\n", eq + 1); return 1; }
            fclose(f);
            if (gcut_spec_bind(s, argv[i], &a) != GCUT_OK) {
                fprintf(stderr, "%s\n", gcut_spec_errmsg(s));
                return 1;
            }
            free(a.data);
        }
    }
    t0 = now();
    st = gcut_spec_build(s);
    t1 = now();
    if (st != GCUT_OK) { fprintf(stderr, "%s\n", gcut_spec_errmsg(s)); return 1; }
    if (!costs_only) {
        st = gcut_spec_run(s, &e);
        if (st != GCUT_OK) { fprintf(stderr, "%s\n", gcut_spec_errmsg(s)); return 1; }
    }
    gcut_spec_stat(s, GCUT_SPEC_STAT_BUILD_SECONDS, &tb);
    gcut_spec_stat(s, GCUT_SPEC_STAT_OPTIMIZE_SECONDS, &to);
    if (outp != NULL && !costs_only) {
        gcut_array o;
        FILE *f = fopen(outp, "wb");
        gcut_spec_output(s, gcut_spec_output_count(s) > 0 ? 0 : -1, NULL, &o);
        if (f == NULL) return 1;
        fwrite(o.data, sizeof(float), (size_t)(o.w * o.h * o.d), f);
        fclose(f);
    }
    printf("energy=%.10g seconds=%.4f build_wall=%.4f build_seconds=%.4f optimize_seconds=%.4f\n",
           e, now() - t0, t1 - t0, tb, to);
    gcut_spec_free(s);
    return 0;
}

int main(int argc, char **argv)
{
    if (argc >= 3 && strcmp(argv[1], "check") == 0) {
        gcut_spec *s;
        char buf[8192];
        if (load(argv[2], &s)) return 1;
        if (set_params(s, argc, argv, 3)) { gcut_spec_free(s); return 1; }
        if (argc > 3 && gcut_spec_check(s) != GCUT_OK) {
            printf("%s\n", gcut_spec_errmsg(s));
            gcut_spec_free(s);
            return 1;
        }
        gcut_spec_describe(s, buf, sizeof buf, NULL);
        fputs(buf, stdout);
        gcut_spec_free(s);
        return 0;
    }
    if (argc >= 3 && strcmp(argv[1], "eval") == 0) return cmd_eval(argc, argv);
    if (argc >= 3 && strcmp(argv[1], "run") == 0) return cmd_run(argc, argv);
    fprintf(stderr, "usage: dsl_tool check|eval|run SPEC ...\n");
    return 2;
}
