/*
 * gcut_internal.h -- shared private helpers of the libgc core (not API).
 * Private cross-file symbols use the gcut__ prefix; everything else is static.
 */
#ifndef GCUT_INTERNAL_H
#define GCUT_INTERNAL_H

#include <stdarg.h>
#include <stddef.h>
#include "gcut.h"

/* Internal invariants (never caller input): empty under NDEBUG. */
#ifdef NDEBUG
#define GCUT_ASSERT(x) ((void)0)
#else
#include <assert.h>
#define GCUT_ASSERT(x) assert(x)
#endif

/* Largest index value of this build. */
#ifdef GCUT_INDEX64
#define GCUT_INDEX_MAX 0x7fffffffffffffffL
#else
#define GCUT_INDEX_MAX 0x7fffffff
#endif

#define GCUT_ERRMSG_SIZE 512

/* An allocator bound to a handle, counting its live bytes.  limit == 0: none. */
typedef struct gcut__mem {
    gcut_allocator a; /* resolved: never NULL members */
    size_t live;      /* bytes currently allocated through this object */
    size_t limit;     /* GCUT_OPT_MEMORY_LIMIT, 0 = none */
    int refused;      /* the last growing request was refused by the limit (not by the
                         allocator): GCUT_ELIMIT rather than GCUT_ENOMEM */
} gcut__mem;

/* Initialise from a caller allocator (NULL: malloc/realloc/free). */
void gcut__mem_init(gcut__mem *m, const gcut_allocator *a);
/* NULL on failure (or when the limit would be passed); n == 0 gives NULL. */
void *gcut__alloc(gcut__mem *m, size_t n);
/* Like realloc, but p == NULL allocates; on failure p is untouched and NULL is returned. */
void *gcut__realloc(gcut__mem *m, void *p, size_t old_n, size_t new_n);
void gcut__free(gcut__mem *m, void *p, size_t n);
/* Allocate a handle struct before any gcut__mem exists (uses a directly). */
void *gcut__alloc_raw(const gcut_allocator *a, size_t n);
void gcut__free_raw(const gcut_allocator *a, void *p, size_t n);
/* Transparent huge pages for a large block of the default allocator (mem_hint.c;
 * a no-op off Linux, for small blocks, or with GCUT_HUGEPAGES=0). */
void gcut__mem_hint(void *p, size_t n);

/* The decimal numbers of spec text, parameters and DIMACS files: s[0..n) must be
 * exactly [+-]digits[.digits][(e|E)[+-]digits] (no hex, inf, nan, blanks), read
 * with '.' as the decimal point whatever the process locale (a host that set a
 * decimal-comma LC_NUMERIC -- a GUI's setlocale(LC_ALL, ""), Python's
 * locale.setlocale -- made strtod read "0.5" as 0).  0 on success (*out set), -1
 * not such a number, -2 beyond the doubles (1e999), -3 more than GCUT_DECIMAL_MAX
 * characters. */
#define GCUT_DECIMAL_MAX 511
int gcut__parse_decimal(const char *s, size_t n, double *out);

/* n * size without overflow: 0 on success, -1 when it would overflow size_t. */
int gcut__mul_size(size_t n, size_t size, size_t *out);

/* Bounded formatter: %d %ld %u %lu %s %g %c %% (and %.Ng); always NUL-terminates.
 * Returns the length written. */
size_t gcut__vformat(char *buf, size_t size, const char *fmt, va_list ap);
size_t gcut__format(char *buf, size_t size, const char *fmt, ...);

/* Record a message in buf (GCUT_ERRMSG_SIZE bytes) and return code. */
gcut_status gcut__fail(char *buf, gcut_status code, const char *fmt, ...);

/* Monotonic-ish seconds for timings (clock()-based in the core). */
double gcut__seconds(void);

/* gcut_graph_add_edges for a graph with nodes but no edges yet (the models and
 * move builders, which know the whole graph before the solve): the arcs go
 * straight into the node-contiguous runtime CSR form (graph.c).  Adding edges
 * later turns the graph back into the linked form (correct, but a copy). */
gcut_status gcut__graph_set_edges(gcut_graph *g, size_t n, const gcut_index *i,
                                  const gcut_index *j, const double *cap, const double *rev);

#endif /* GCUT_INTERNAL_H */
