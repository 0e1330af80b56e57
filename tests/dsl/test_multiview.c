/*
 * test_multiview.c -- the multi-view models of the .gce language (energies/stereo-kz.gce,
 * energies/multicam.gce, energies/roy.gce) against the model C APIs called directly.
 *  - a random-dot stereogram / multi-baseline set (planes at disparities 0, 2, 4) is
 *    generated here; each spec is run through gcut_spec_* and the result must equal
 *    (golden equality, pixel for pixel, and the energy) gcut_scene_kz2,
 *    gcut_scene_multicam or gcut_roy_cost_rectified + gcut_roy_solve with the same
 *    parameters (defaults, and set values);
 *  - the outputs follow the spec: disparity * scale with occluded pixels 0, the
 *    occlusion mask, the reference view of a camera set;
 *  - errors: binding views to the wrong input, non-rectified cameras, missing views,
 *    wrong input kinds give file:line:col messages.
 * Run from the repository root (reads energies/).  Usage: test_multiview
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include "gcut.h"

static int fails = 0, checks = 0;
#define CHECK(c, ...) do { checks++; if (!(c)) { fails++; printf("FAIL %s:%d: ", __FILE__, __LINE__); \
    printf(__VA_ARGS__); printf("\n"); } } while (0)

static unsigned rs = 7;
static double urand(void) { rs = rs * 1664525u + 1013904223u; return (rs >> 8) / 16777216.0; }

#define W 36
#define H 20
#define C 3
#define NV 3
#define ND 6

/* true disparity of the reference view: background 0, a square at 2, a smaller at 4 */
static int truth(int x, int y)
{
    if (x >= 14 && x < 26 && y >= 5 && y < 15) return 4;
    if (x >= 8 && x < 30 && y >= 2 && y < 18) return 2;
    return 0;
}

/* Views with offsets off[v]: view v pixel (x + off[v] d, y) shows the reference
 * pixel (x, y) at disparity d.  Built by painting reference pixels back to front
 * (larger d later = closer, so it wins), holes random. */
static void make_views(float *views[NV], const double off[NV])
{
    static float tex[W * 3][H][C];
    int v, x, y, c, d;
    for (x = 0; x < W * 3; x++) for (y = 0; y < H; y++) for (c = 0; c < C; c++)
        tex[x][y][c] = (float)(urand() < 0.5 ? 40 + 20 * c : 200 - 20 * c);
    for (v = 0; v < NV; v++) {
        float *im = views[v];
        for (x = 0; x < W * H * C; x++) im[x] = (float)floor(urand() * 256);
        for (d = 0; d < ND; d++)
            for (y = 0; y < H; y++)
                for (x = 0; x < W; x++) {
                    int X;
                    if (truth(x, y) != d) continue;
                    X = x + (int)floor(off[v] * d + 0.5);
                    if (X < 0 || X >= W) continue;
                    /* texture is attached to the surface: the plane's own coordinate */
                    for (c = 0; c < C; c++) im[(y * W + X) * C + c] = tex[x + W * (d > 0)][y][c];
                }
    }
}

static gcut_spec *load(const char *path)
{
    gcut_spec *s = NULL;
    gcut_diag dg;
    gcut_status st = gcut_spec_parse_file(&s, path, NULL, &dg);
    CHECK(st == GCUT_OK, "parse %s: %s:%d:%d: %s", path, dg.source, dg.line, dg.col, dg.msg);
    return s;
}

static gcut_array arr(float *v) { gcut_array a; a.w = W; a.h = H; a.d = 1; a.c = C; a.data = v; return a; }

static void to_bytes(float *const *views, int n, unsigned char **b)
{
    int v, k;
    for (v = 0; v < n; v++) {
        b[v] = (unsigned char *)malloc(W * H * C);
        for (k = 0; k < W * H * C; k++) b[v][k] = (unsigned char)views[v][k];
    }
}

/* ---- algorithm II ---------------------------------------------------------------- */
typedef struct { int calls, cancel_at; double last; } prog;
static int count_progress(void *ud, int cycle, int label, double energy)
{
    prog *P = (prog *)ud;
    (void)cycle; (void)label;
    P->calls++;
    P->last = energy;
    return P->cancel_at > 0 && P->calls >= P->cancel_at;
}

static void test_kz(float *views[NV], double K, double lambda, int fill)
{
    gcut_spec *s = load("energies/stereo-kz.gce");
    gcut_scene *sc = NULL;
    unsigned char *b[2], occ[W * H];
    const unsigned char *cb[2];
    double offs[2] = {0, -1}, e_spec = 0, e_api = 0, k_api = 0;
    int disp[W * H], p, diffs = 0, good = 0, vis = 0;
    gcut_array a, out, mask, lab;
    char ks[32];
    gcut_status st;
    if (s == NULL) return;
    sprintf(ks, "%d", ND);
    CHECK(gcut_spec_set_param_str(s, "disparities", ks) == GCUT_OK, "%s", gcut_spec_errmsg(s));
    CHECK(gcut_spec_set_param(s, "K", K) == GCUT_OK, "%s", gcut_spec_errmsg(s));
    CHECK(gcut_spec_set_param(s, "lambda", lambda) == GCUT_OK, "%s", gcut_spec_errmsg(s));
    CHECK(gcut_spec_set_param(s, "fill", fill) == GCUT_OK, "%s", gcut_spec_errmsg(s));
    a = arr(views[1]);           /* view 1: reference (offset 0) */
    CHECK(gcut_spec_bind(s, "left", &a) == GCUT_OK, "%s", gcut_spec_errmsg(s));
    a = arr(views[2]);           /* view 2: offset -1 */
    CHECK(gcut_spec_bind(s, "right", &a) == GCUT_OK, "%s", gcut_spec_errmsg(s));
    st = gcut_spec_run(s, &e_spec);
    CHECK(st == GCUT_OK, "kz run: %s", gcut_spec_errmsg(s));
    if (st != GCUT_OK) { gcut_spec_free(s); return; }
    to_bytes(views + 1, 2, b);
    cb[0] = b[0]; cb[1] = b[1];
    CHECK(gcut_scene_create(&sc, 2, W, H, C, cb, offs, ND, NULL) == GCUT_OK, "scene");
    if (K >= 0) gcut_scene_set_option(sc, GCUT_SCENE_K, K);
    if (lambda >= 0) gcut_scene_set_option(sc, GCUT_SCENE_LAMBDA, lambda);
    gcut_scene_set_option(sc, GCUT_SCENE_FILL, fill);
    gcut_scene_set_option(sc, GCUT_SCENE_CYCLES, 3);
    gcut_scene_set_option(sc, GCUT_SCENE_SEED, 1);
    CHECK(gcut_scene_kz2(sc, disp, occ, &e_api) == GCUT_OK, "kz2: %s", gcut_scene_errmsg(sc));
    gcut_scene_stat(sc, GCUT_SCENE_STAT_K, &k_api);
    {
        double ks = -1, ls = -1, os = -1, la = -2, oa = -2;
        gcut_scene_stat(sc, GCUT_SCENE_STAT_LAMBDA, &la);
        gcut_scene_stat(sc, GCUT_SCENE_STAT_OCCLUDED, &oa);
        gcut_spec_stat(s, GCUT_SPEC_STAT_MODEL_K, &ks);
        gcut_spec_stat(s, GCUT_SPEC_STAT_MODEL_LAMBDA, &ls);
        gcut_spec_stat(s, GCUT_SPEC_STAT_OCCLUDED, &os);
        CHECK(ks == k_api && ls == la && os == oa, "kz stats: K %g/%g lambda %g/%g occluded %g/%g",
              ks, k_api, ls, la, os, oa);
        for (p = 0, diffs = 0; p < W * H; p++) diffs += occ[p] != 0;
        CHECK(os == diffs, "occluded stat %g, mask has %d", os, diffs);
        diffs = 0;
    }
    CHECK(e_spec == e_api, "kz energy: spec %.17g, API %.17g", e_spec, e_api);
    gcut_spec_output(s, 0, "disparity", &out);
    gcut_spec_output(s, 0, "occlusion", &mask);
    gcut_spec_output(s, 0, "label", &lab);
    CHECK(out.w == W && out.h == H && mask.w == W, "output size %ldx%ld", (long)out.w, (long)out.h);
    for (p = 0; p < W * H; p++) {
        float want = disp[p] < 0 ? 0.0f : 16.0f * disp[p];
        if (out.data[p] != want || mask.data[p] != (occ[p] ? 255.0f : 0.0f) ||
            lab.data[p] != (float)disp[p]) diffs++;
        if (fill) CHECK(disp[p] >= 0, "fill left an occluded pixel at %d", p);
        if (!occ[p]) { vis++; good += disp[p] == truth(p % W, p / W); }
    }
    CHECK(diffs == 0, "kz (K %g lambda %g fill %d): %d pixels differ from gcut_scene_kz2", K, lambda, fill, diffs);
    CHECK(vis > W * H / 2 && good >= vis * 9 / 10, "kz: %d of %d visible pixels right", good, vis);
    printf("kz K=%g lambda=%g fill=%d: identical to gcut_scene_kz2 (E %.6g, K used %.4g), %d/%d visible right\n",
           K, lambda, fill, e_api, k_api, good, vis);
    {   /* progress: every expansion move reported; cancelling keeps the best so far */
        prog P;
        double e2 = 0;
        memset(&P, 0, sizeof P);
        gcut_spec_set_progress(s, count_progress, &P);
        st = gcut_spec_run(s, &e2);
        CHECK(st == GCUT_OK && e2 == e_spec && P.calls >= ND && P.last == e_spec,
              "kz progress: st %d E %g/%g calls %d last %g", st, e2, e_spec, P.calls, P.last);
        memset(&P, 0, sizeof P);
        P.cancel_at = 2;
        st = gcut_spec_run(s, &e2);
        CHECK(st == GCUT_ECANCELLED && P.calls == 2 && e2 == P.last && e2 >= e_spec &&
                  strstr(gcut_spec_errmsg(s), "cancelled") != NULL && gcut_spec_output(s, 0, "disparity", &out) == GCUT_OK,
              "kz cancel: st %d calls %d E %g last %g (%s)", st, P.calls, e2, P.last, gcut_spec_errmsg(s));
        gcut_spec_set_progress(s, NULL, NULL);
    }
    gcut_scene_free(sc);
    free(b[0]); free(b[1]);
    gcut_spec_free(s);
}

static void P_of(double ox, double c, double P[12])
{
    memset(P, 0, 12 * sizeof(double));
    P[0] = P[5] = P[10] = c;
    P[3] = c * ox;
}

/* ---- algorithm I --------------------------------------------------------------------- */
static void test_multicam(float *views[NV], const double off[NV], int all_pairs)
{
    gcut_spec *s = load("energies/multicam.gce");
    gcut_scene *sc = NULL;
    unsigned char *b[NV];
    const unsigned char *cb[NV];
    double e_spec = 0, e_api = 0, P[12];
    int labels[NV * W * H], p, v, diffs = 0, good = 0;
    gcut_array a, out;
    gcut_status st;
    if (s == NULL) return;
    CHECK(gcut_spec_set_param(s, "disparities", ND) == GCUT_OK, "%s", gcut_spec_errmsg(s));
    CHECK(gcut_spec_set_param_str(s, "pairs", all_pairs ? "all" : "adjacent") == GCUT_OK, "%s", gcut_spec_errmsg(s));
    for (v = 0; v < NV; v++) {
        a = arr(views[v]);
        P_of(off[v], v == 0 ? 2.5 : 1.0, P); /* any scale c of c [I | t] */
        CHECK(gcut_spec_bind_view(s, "views", v, &a, P) == GCUT_OK, "bind_view: %s", gcut_spec_errmsg(s));
    }
    st = gcut_spec_run(s, &e_spec);
    CHECK(st == GCUT_OK, "multicam run: %s", gcut_spec_errmsg(s));
    if (st != GCUT_OK) { gcut_spec_free(s); return; }
    to_bytes(views, NV, b);
    for (v = 0; v < NV; v++) cb[v] = b[v];
    CHECK(gcut_scene_create(&sc, NV, W, H, C, cb, off, ND, NULL) == GCUT_OK, "scene");
    gcut_scene_set_option(sc, GCUT_SCENE_PAIRS, all_pairs ? GCUT_PAIRS_ALL : GCUT_PAIRS_ADJACENT);
    gcut_scene_set_option(sc, GCUT_SCENE_CYCLES, 3);
    gcut_scene_set_option(sc, GCUT_SCENE_SEED, 1);
    CHECK(gcut_scene_multicam(sc, labels, &e_api) == GCUT_OK, "multicam: %s", gcut_scene_errmsg(sc));
    CHECK(e_spec == e_api, "multicam energy: spec %.17g, API %.17g", e_spec, e_api);
    gcut_spec_output(s, 0, "disparity", &out);
    for (p = 0; p < W * H; p++) {   /* reference = view 1 (offset 0) */
        if (out.data[p] != 16.0f * labels[W * H + p]) diffs++;
        good += labels[W * H + p] == truth(p % W, p / W);
    }
    CHECK(diffs == 0, "multicam (%s pairs): %d pixels differ from gcut_scene_multicam", all_pairs ? "all" : "adjacent", diffs);
    printf("multicam %s pairs: identical to gcut_scene_multicam (E %.6g), %d/%d pixels right\n",
           all_pairs ? "all" : "adjacent", e_api, good, W * H);
    gcut_scene_free(sc);
    for (v = 0; v < NV; v++) free(b[v]);
    gcut_spec_free(s);
}

/* ---- Roy-Cox ------------------------------------------------------------------------------- */
static void roy_api(float *const *views, int n, const double *off2, double K, int *labels, double *e)
{
    static float costs[W * H * ND];
    gcut_index dims[2];
    char eb[256];
    dims[0] = W; dims[1] = H;
    CHECK(gcut_roy_cost_rectified(n, (const float *const *)views, W, H, C, off2, ND, NULL, costs,
                                  W * H * ND, eb, sizeof eb) == GCUT_OK, "roy cost: %s", eb);
    CHECK(gcut_roy_solve(dims, ND, costs, W * H * ND, K, NULL, 0, labels, W * H, e, eb, sizeof eb) == GCUT_OK,
          "roy solve: %s", eb);
}

static void test_roy(float *views[NV], const double off[NV], double K)
{
    gcut_spec *s = load("energies/roy.gce");
    double e_spec = 0, e_api = 0, off2[2 * NV], P[12], gm = 0;
    int labels[W * H], p, v, diffs = 0, good = 0;
    gcut_array a, out;
    gcut_status st;
    if (s == NULL) return;
    CHECK(gcut_spec_set_param(s, "disparities", ND) == GCUT_OK, "%s", gcut_spec_errmsg(s));
    if (K >= 0) CHECK(gcut_spec_set_param(s, "smoothness", K) == GCUT_OK, "%s", gcut_spec_errmsg(s));
    else gcut_spec_get_param(s, "smoothness", &K);
    /* camera set */
    for (v = 0; v < NV; v++) {
        a = arr(views[v]);
        P_of(off[v], 1.0, P);
        CHECK(gcut_spec_bind_view(s, "views", v, &a, P) == GCUT_OK, "bind_view: %s", gcut_spec_errmsg(s));
        off2[2 * v] = off[v]; off2[2 * v + 1] = 0;
    }
    {   /* roy: one max-flow, reported once */
        prog P;
        memset(&P, 0, sizeof P);
        gcut_spec_set_progress(s, count_progress, &P);
        st = gcut_spec_run(s, &e_spec);
        gcut_spec_set_progress(s, NULL, NULL);
        CHECK(st == GCUT_OK && P.calls == 1 && P.last == e_spec, "roy progress: st %d calls %d last %g E %g",
              st, P.calls, P.last, e_spec);
        /* a cancel is a cancel here too (it was ignored): GCUT_ECANCELLED, result readable */
        memset(&P, 0, sizeof P);
        P.cancel_at = 1;
        gcut_spec_set_progress(s, count_progress, &P);
        st = gcut_spec_run(s, NULL);
        gcut_spec_set_progress(s, NULL, NULL);
        {
            gcut_array o;
            CHECK(st == GCUT_ECANCELLED && P.calls == 1 && strstr(gcut_spec_errmsg(s), "cancelled") != NULL &&
                      gcut_spec_output(s, -1, NULL, &o) == GCUT_OK,
                  "roy cancel: st %d calls %d (%s)", st, P.calls, gcut_spec_errmsg(s));
        }
    }
    st = gcut_spec_run(s, &e_spec);
    CHECK(st == GCUT_OK, "roy run: %s", gcut_spec_errmsg(s));
    if (st == GCUT_OK) {
        gcut_spec_stat(s, GCUT_SPEC_STAT_GLOBAL_MIN, &gm);
        CHECK(gm == 1, "roy reports global minimum %g", gm);
        roy_api(views, NV, off2, K, labels, &e_api);
        CHECK(e_spec == e_api, "roy energy: spec %.17g, API %.17g", e_spec, e_api);
        gcut_spec_output(s, 0, "disparity", &out);
        for (p = 0; p < W * H; p++) {
            if (out.data[p] != 16.0f * labels[p]) diffs++;
            good += labels[p] == truth(p % W, p / W);
        }
        CHECK(diffs == 0, "roy views (K %g): %d pixels differ from gcut_roy_solve", K, diffs);
        printf("roy %d views K=%g: identical to gcut_roy_solve (E %.6g), %d/%d pixels right\n", NV, K, e_api,
               good, W * H);
    }
    gcut_spec_free(s);
    /* the two-image shorthand left/right = views (0, -1) */
    s = load("energies/roy.gce");
    if (s == NULL) return;
    gcut_spec_set_param(s, "disparities", ND);
    gcut_spec_set_param(s, "smoothness", K);
    a = arr(views[1]);
    CHECK(gcut_spec_bind(s, "left", &a) == GCUT_OK, "%s", gcut_spec_errmsg(s));
    a = arr(views[2]);
    CHECK(gcut_spec_bind(s, "right", &a) == GCUT_OK, "%s", gcut_spec_errmsg(s));
    st = gcut_spec_run(s, &e_spec);
    CHECK(st == GCUT_OK, "roy left/right run: %s", gcut_spec_errmsg(s));
    if (st == GCUT_OK) {
        off2[0] = 0; off2[1] = 0; off2[2] = -1; off2[3] = 0;
        roy_api(views + 1, 2, off2, K, labels, &e_api);
        CHECK(e_spec == e_api, "roy 2-view energy: spec %.17g, API %.17g", e_spec, e_api);
        gcut_spec_output(s, 0, "disparity", &out);
        for (p = 0, diffs = 0; p < W * H; p++) diffs += out.data[p] != 16.0f * labels[p];
        CHECK(diffs == 0, "roy left/right: %d pixels differ", diffs);
    }
    gcut_spec_free(s);
}

/* ---- errors ---------------------------------------------------------------------------------- */
/* "PATH:LINE:7" of the line of PATH that starts with PREFIX (the spec's
 * declaration whose place an error must name), so edits of the spec's
 * comments do not break the test. */
static void place_of(const char *path, const char *prefix, char *out, size_t size)
{
    char line[512];
    int n = 0;
    FILE *f = fopen(path, "r");
    out[0] = '\0';
    if (f == NULL) return;
    while (fgets(line, sizeof line, f) != NULL) {
        n++;
        if (strncmp(line, prefix, strlen(prefix)) == 0) {
            sprintf(line, "%d", n);
            if (strlen(path) + strlen(line) + 4 < size) sprintf(out, "%s:%s:7", path, line);
            break;
        }
    }
    fclose(f);
}

static int has(const char *msg, const char *want)
{
    return strstr(msg, want) != NULL;
}

static void test_errors(float *views[NV])
{
    gcut_spec *s;
    gcut_diag dg;
    gcut_array a = arr(views[0]);
    double P[12];
    char where[300];
    gcut_status st;
    static const char kzcam[] = "model kz\ninput views : cameras\nlabels 0 .. 3\n";
    static const char mcimg[] = "model multicam\ninput views : cameras\ninput left : rgb\nlabels 0 .. 3\n";
    static const char terms[] = "model roy\ninput l : gray\ninput r : gray\nlabels 0 .. 3\ndata = label\n";
    s = NULL;
    st = gcut_spec_parse(&s, kzcam, sizeof kzcam - 1, "kzcam.gce", NULL, &dg);
    CHECK(st == GCUT_EPARSE && dg.line == 2 && dg.col == 7 && has(dg.msg, "not a camera set"),
          "kz + cameras: %d %d:%d %s", st, dg.line, dg.col, dg.msg);
    gcut_spec_free(s); s = NULL;
    st = gcut_spec_parse(&s, mcimg, sizeof mcimg - 1, "mcimg.gce", NULL, &dg);
    CHECK(st == GCUT_EPARSE && dg.line == 3 && dg.col == 7 && has(dg.msg, "not an image"),
          "multicam + image: %d %d:%d %s", st, dg.line, dg.col, dg.msg);
    gcut_spec_free(s); s = NULL;
    st = gcut_spec_parse(&s, terms, sizeof terms - 1, "terms.gce", NULL, &dg);
    CHECK(st == GCUT_EPARSE && dg.line == 5 && dg.col == 8 && has(dg.msg, "its own energy"),
          "roy + data term: %d %d:%d %s", st, dg.line, dg.col, dg.msg);
    gcut_spec_free(s); s = NULL;

    /* missing views: the camera input's place */
    s = load("energies/multicam.gce");
    if (s == NULL) return;
    place_of("energies/multicam.gce", "input views", where, sizeof where);
    st = gcut_spec_run(s, NULL);
    CHECK(st == GCUT_EMISUSE && where[0] != '\0' && has(gcut_spec_errmsg(s), where) &&
          has(gcut_spec_errmsg(s), "0 view(s)"), "no views: %d %s", st, gcut_spec_errmsg(s));
    P_of(0, 1, P);
    CHECK(gcut_spec_bind_view(s, "views", 0, &a, P) == GCUT_OK, "%s", gcut_spec_errmsg(s));
    st = gcut_spec_run(s, NULL);
    CHECK(st == GCUT_EMISUSE && has(gcut_spec_errmsg(s), "1 view(s)"), "one view: %d %s", st, gcut_spec_errmsg(s));
    CHECK(gcut_spec_bind_view(s, "views", 2, &a, P) == GCUT_EINVAL && has(gcut_spec_errmsg(s), "in order"),
          "view out of order: %s", gcut_spec_errmsg(s));
    P[1] = 0.3; /* not rectified */
    CHECK(gcut_spec_bind_view(s, "views", 1, &a, P) == GCUT_OK, "%s", gcut_spec_errmsg(s));
    st = gcut_spec_run(s, NULL);
    CHECK(st == GCUT_EUNSUPPORTED && has(gcut_spec_errmsg(s), "not a rectified camera"),
          "general camera: %d %s", st, gcut_spec_errmsg(s));
    P_of(1, 1, P); /* no reference view (offsets 0 and 1: view 0 is; make both non-zero) */
    CHECK(gcut_spec_bind_view(s, "views", 0, &a, P) == GCUT_OK, "%s", gcut_spec_errmsg(s));
    gcut_spec_bind_view(s, "views", 1, &a, P);
    st = gcut_spec_run(s, NULL);
    CHECK(st == GCUT_EINVAL && has(gcut_spec_errmsg(s), "reference"), "no reference: %d %s", st, gcut_spec_errmsg(s));
    P_of(0, 1, P);
    gcut_spec_bind_view(s, "views", 0, &a, P);
    P_of(3e6, 1, P); /* a baseline the scene models refuse: the message says which view and why */
    gcut_spec_bind_view(s, "views", 1, &a, P);
    st = gcut_spec_run(s, NULL);
    CHECK(st == GCUT_EINVAL && has(gcut_spec_errmsg(s), "view 1: offset") && has(gcut_spec_errmsg(s), "outside [-1000000, 1000000]"),
          "huge offset: %d %s", st, gcut_spec_errmsg(s));
    a.c = 2;
    CHECK(gcut_spec_bind_view(s, "views", 0, &a, P) == GCUT_EINVAL, "2 channels accepted");
    gcut_spec_free(s);

    s = load("energies/stereo-kz.gce");
    if (s == NULL) return;
    a = arr(views[0]);
    CHECK(gcut_spec_bind_view(s, "left", 0, &a, NULL) == GCUT_EINVAL && has(gcut_spec_errmsg(s), "not a camera set"),
          "bind_view on an image: %s", gcut_spec_errmsg(s));
    CHECK(gcut_spec_bind(s, "left", &a) == GCUT_OK, "%s", gcut_spec_errmsg(s));
    st = gcut_spec_run(s, NULL);
    CHECK(st == GCUT_EMISUSE && has(gcut_spec_errmsg(s), "'right' is not bound") &&
          has(gcut_spec_errmsg(s), "stereo-kz.gce:"), "kz missing right: %d %s", st, gcut_spec_errmsg(s));
    gcut_spec_free(s);

    {   /* an output reading an optional image that is not bound (through a let) */
        static const char royout[] = "model roy\ninput views : cameras optional\n"
            "input left : gray optional\ninput right : gray optional\nlabels 0 .. 3\n"
            "let g = left\noutput o = g * 2\n";
        int v;
        s = NULL;
        st = gcut_spec_parse(&s, royout, sizeof royout - 1, "royout.gce", NULL, &dg);
        CHECK(st == GCUT_OK, "royout: %s", dg.msg);
        for (v = 0; s != NULL && v < 2; v++) {
            P_of(-v, 1, P);
            CHECK(gcut_spec_bind_view(s, "views", v, &a, P) == GCUT_OK, "%s", gcut_spec_errmsg(s));
        }
        st = s ? gcut_spec_run(s, NULL) : GCUT_EINVAL;
        CHECK(st == GCUT_EINVAL && s && has(gcut_spec_errmsg(s), "royout.gce:7:12") &&
              has(gcut_spec_errmsg(s), "not bound"), "output of an unbound input: %d %s", st,
              s ? gcut_spec_errmsg(s) : "");
        gcut_spec_free(s);
    }

    s = load("energies/roy.gce");
    if (s == NULL) return;
    st = gcut_spec_run(s, NULL);
    CHECK(st == GCUT_EMISUSE && has(gcut_spec_errmsg(s), "roy.gce:") && has(gcut_spec_errmsg(s), "bind the two images"),
          "roy nothing bound: %d %s", st, gcut_spec_errmsg(s));
    CHECK(gcut_spec_input_optional(s, 0) == 1 && gcut_spec_input_optional(s, 2) == 1, "roy inputs optional");
    gcut_spec_free(s);
}

int main(void)
{
    float *views[NV];
    double off[NV] = {1, 0, -1};
    int v;
    for (v = 0; v < NV; v++) views[v] = (float *)malloc(sizeof(float) * W * H * C);
    make_views(views, off);
    test_kz(views, -1, -1, 0);
    test_kz(views, -1, -1, 1);
    test_kz(views, 300, 40, 0);
    test_multicam(views, off, 0);
    test_multicam(views, off, 1);
    test_roy(views, off, -1);
    test_roy(views, off, 30);
    test_errors(views);
    for (v = 0; v < NV; v++) free(views[v]);
    printf("test_multiview: %d checks, %d failures\n", checks, fails);
    return fails != 0;
}
