/*
 * testutil.h -- tiny helpers shared by the core tests: CHECK macros, a seeded
 * PRNG, and a counting allocator that can fail the k-th allocation.
 */
#ifndef GCUT_TESTUTIL_H
#define GCUT_TESTUTIL_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "gcut.h"

/* each test uses only some of these helpers */
#if defined(__GNUC__)
#define T_MAYBE_UNUSED __attribute__((unused))
#else
#define T_MAYBE_UNUSED
#endif

static int t_failures = 0;
#define CHECK(cond, ...)                                                        \
    do {                                                                        \
        if (!(cond)) {                                                          \
            t_failures++;                                                       \
            fprintf(stderr, "%s:%d: CHECK(%s) failed: ", __FILE__, __LINE__, #cond); \
            fprintf(stderr, __VA_ARGS__);                                       \
            fputc('\n', stderr);                                                \
            if (t_failures > 20) exit(1);                                       \
        }                                                                       \
    } while (0)

/* xorshift64* */
typedef struct { unsigned long long s; } rng;
T_MAYBE_UNUSED static unsigned long long rng_next(rng *r)
{
    r->s ^= r->s >> 12; r->s ^= r->s << 25; r->s ^= r->s >> 27;
    return r->s * 2685821657736338717ULL;
}
T_MAYBE_UNUSED static void rng_seed(rng *r, unsigned long long seed) { r->s = seed * 0x9E3779B97F4A7C15ULL + 1; rng_next(r); }
T_MAYBE_UNUSED static int rng_int(rng *r, int n) { return (int)(rng_next(r) % (unsigned long long)n); }
T_MAYBE_UNUSED static double rng_unit(rng *r) { return (double)(rng_next(r) >> 11) / 9007199254740992.0; }

/* Counting allocator: tracks live bytes and blocks, fails allocation number
 * fail_at (0-based; -1 never). */
typedef struct {
    gcut_allocator a;
    long live_bytes, live_blocks, count, fail_at, max_live;
} count_alloc;

T_MAYBE_UNUSED static void *ca_alloc(void *ud, size_t n)
{
    count_alloc *c = (count_alloc *)ud;
    void *p;
    if (c->fail_at >= 0 && c->count++ == c->fail_at) return NULL;
    if (c->fail_at < 0) c->count++;
    p = malloc(n);
    if (p) { c->live_bytes += (long)n; c->live_blocks++; if (c->live_bytes > c->max_live) c->max_live = c->live_bytes; }
    return p;
}
T_MAYBE_UNUSED static void *ca_realloc(void *ud, void *p, size_t o, size_t n)
{
    count_alloc *c = (count_alloc *)ud;
    void *q;
    if (c->fail_at >= 0 && c->count++ == c->fail_at) return NULL;
    if (c->fail_at < 0) c->count++;
    q = realloc(p, n);
    if (q) { c->live_bytes += (long)n - (long)o; if (c->live_bytes > c->max_live) c->max_live = c->live_bytes; }
    return q;
}
T_MAYBE_UNUSED static void ca_free(void *ud, void *p, size_t n)
{
    count_alloc *c = (count_alloc *)ud;
    if (p == NULL) return;
    c->live_bytes -= (long)n;
    c->live_blocks--;
    free(p);
}
T_MAYBE_UNUSED static void ca_init(count_alloc *c, long fail_at)
{
    memset(c, 0, sizeof(*c));
    c->a.alloc = ca_alloc; c->a.realloc = ca_realloc; c->a.free = ca_free; c->a.ud = c;
    c->fail_at = fail_at;
}

T_MAYBE_UNUSED static int t_report(const char *name)
{
    if (t_failures) { fprintf(stderr, "%s: %d check(s) FAILED\n", name, t_failures); return 1; }
    printf("%s: OK\n", name);
    return 0;
}

#endif
