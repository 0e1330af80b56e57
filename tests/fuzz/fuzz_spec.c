/*
 * fuzz_spec.c -- libFuzzer target for the .gce language (libgc/src/spec_*.c).
 * The input is a spec text.  It is parsed with a byte-limited, counting allocator;
 * on success the spec is described, bound to tiny synthetic inputs, built (data
 * costs, weights, fixes) and, when small, run.  Every failure must come back as a
 * status with a message (a parse error must carry a line); crashes, leaks and
 * broken invariants abort.  Built by scripts/ci-fuzz.sh, replayed by
 * tests/fuzz/regression_driver.c in make test (mk/dsl.mk).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "gcut.h"

#include "fuzz_mem.h"

static void check(int ok, const char *what)
{
    if (!ok) {
        fprintf(stderr, "fuzz_spec: invariant failed: %s\n", what);
        abort();
    }
}

int LLVMFuzzerTestOneInput(const unsigned char *data, size_t size);
int LLVMFuzzerTestOneInput(const unsigned char *data, size_t size)
{
    fz_mem m;
    gcut_allocator a;
    gcut_spec *s = NULL;
    gcut_diag d;
    gcut_status st;
    char desc[4096];
    int i, n, L = 0;
    float img[6 * 5 * 2 * 3];
    m.live = 0;
    m.limit = (size_t)64 << 20;
    a.alloc = fz_alloc; a.realloc = fz_realloc; a.free = fz_free; a.ud = &m;
    st = gcut_spec_parse(&s, (const char *)data, size, "fuzz.gce", &a, &d);
    if (st != GCUT_OK) {
        check(s == NULL, "no handle on failure");
        check(d.msg[0] != '\0', "a failure has a message");
        check(memchr(d.msg, '\0', sizeof d.msg) != NULL, "message terminated");
        if (st == GCUT_EPARSE) check(d.line > 0 && d.col > 0, "parse errors have a place");
        check(m.live == 0, "failed parse frees everything");
        return 0;
    }
    gcut_spec_describe(s, desc, sizeof desc, NULL);
    check(memchr(desc, '\0', sizeof desc) != NULL, "describe terminated");
    for (i = 0; i < (int)(sizeof img / sizeof img[0]); i++)
        img[i] = (float)((i * 37 + (int)size) % 256);
    n = gcut_spec_input_count(s);
    for (i = 0; i < n; i++) {
        const char *name;
        int kind;
        gcut_array arr;
        gcut_spec_input_info(s, i, &name, &kind, NULL, NULL);
        if (kind == GCUT_SPEC_IN_CAMERAS) continue;
        arr.w = 6; arr.h = 5;
        arr.d = 1;
        arr.c = kind == GCUT_SPEC_IN_RGB ? 3 : 1;
        arr.data = img;
        if (kind == GCUT_SPEC_IN_SEEDS) {
            static float seeds[6 * 5 * 2];
            int k;
            for (k = 0; k < 60; k++) seeds[k] = (float)(k % 6 == 0 ? 0 : k % 6 == 5 ? 255 : 9);
            arr.data = seeds;
        }
        if (kind == GCUT_SPEC_IN_VOLUME || kind == GCUT_SPEC_IN_SEEDS) {
            int k, vol = 0;
            for (k = 0; k < n; k++) {
                int kk;
                gcut_spec_input_info(s, k, NULL, &kk, NULL, NULL);
                if (kk == GCUT_SPEC_IN_VOLUME) vol = 1;
            }
            if (vol) arr.d = 2;
        }
        st = gcut_spec_bind(s, name, &arr);
        check(st == GCUT_OK || gcut_spec_errmsg(s)[0] != '\0', "bind failure has a message");
    }
    st = gcut_spec_build(s);
    check(st == GCUT_OK || gcut_spec_errmsg(s)[0] != '\0', "build failure has a message");
    if (st == GCUT_OK) {
        const float *c;
        size_t nc;
        double lab;
        check(gcut_spec_data_costs(s, &c, &nc, &L) == GCUT_OK, "costs after build");
        check(nc == (size_t)60 * (size_t)L || nc == (size_t)30 * (size_t)L, "cost count");
        gcut_spec_stat(s, GCUT_SPEC_STAT_LABELS, &lab);
        if (L <= 8) {
            double e;
            st = gcut_spec_run(s, &e);
            check(st == GCUT_OK || gcut_spec_errmsg(s)[0] != '\0', "run failure has a message");
            if (st == GCUT_OK) {
                gcut_array o;
                check(gcut_spec_output(s, -1, NULL, &o) == GCUT_OK, "label map after run");
            }
        }
    }
    gcut_spec_free(s);
    check(m.live == 0, "free releases everything");
    return 0;
}
