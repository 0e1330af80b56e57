/*
 * fuzz_mem.h -- the byte-limited, counting gcut_allocator shared by the fuzz
 * targets: allocations past `limit` live bytes fail (exercising GCUT_ENOMEM
 * paths), and `live` must be back to 0 after every handle is freed (leak check).
 */
#ifndef GCUT_FUZZ_MEM_H
#define GCUT_FUZZ_MEM_H

#include <stdlib.h>

typedef struct { size_t live, limit; } fz_mem;

static void *fz_alloc(void *ud, size_t n)
{
    fz_mem *m = (fz_mem *)ud;
    void *p;
    if (n > m->limit - m->live) return NULL;
    p = malloc(n);
    if (p) m->live += n;
    return p;
}

static void *fz_realloc(void *ud, void *p, size_t o, size_t n)
{
    fz_mem *m = (fz_mem *)ud;
    void *q;
    if (n > o && n - o > m->limit - m->live) return NULL;
    q = realloc(p, n);
    if (q) m->live = m->live - o + n;
    return q;
}

static void fz_free(void *ud, void *p, size_t n)
{
    fz_mem *m = (fz_mem *)ud;
    if (p) { m->live -= n; free(p); }
}

#endif /* GCUT_FUZZ_MEM_H */
