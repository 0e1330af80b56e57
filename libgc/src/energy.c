/*
 * energy.c -- binary energies with terms of up to three variables, regrouped
 * into a canonical multilinear form, checked for regularity (thesis def. 3.6)
 * and minimized by one s-t minimum cut on the graph of thesis sec. 3.7.
 *
 * Canonical form (see gcut_energy.h):
 *   E(x) = c0 + sum a_i x_i + sum b_ij x_i x_j + sum c_ijk x_i x_j x_k.
 * Regrouping (theorem 3.8) amounts to moving, for every triple with c > 0, the
 * quadratic parts c x_i x_j of its graph construction onto the pairs: the
 * graph for c x_i x_j x_k (c > 0, thesis fig. 3.2b, edges u->v and s->u of
 * weight c) represents c(x_i+x_j+x_k) - c(x_i x_j + x_i x_k + x_j x_k)
 * + c x_i x_j x_k, so every pair receives b'_ij = b_ij + sum_k max(0, c_ijk),
 * which must be <= 0 (the regularity condition of the whole sum), and is then
 * one edge i->j of weight -b'_ij plus a unary part on x_j.  For c < 0 the graph
 * of fig. 3.2a (edges v->u and u->t of weight -c) represents -c + c x_i x_j x_k.
 */
#include <string.h>
#include <math.h>
#include "gcut_internal.h"

/* ---- data ------------------------------------------------------------------ */

typedef struct var_t {
    double a;            /* unary coefficient */
    double tu;           /* scratch: target unary of the graph */
    gcut_index node;     /* graph node, -1 if none */
    gcut_index head;     /* first pair (i = this variable) in its chain, -1 none */
    unsigned char hard1; /* bit 0: x=0 forbidden, bit 1: x=1 forbidden */
    unsigned char x;     /* last minimizer */
    unsigned char deg;   /* chain length, saturating; HEAVY: also in the hash */
} var_t;

#define HEAVY 255
#define HEAVY_AT 24      /* chain length from which a variable's pairs are hashed */

typedef struct pair_t {
    gcut_index i, j;     /* i < j */
    gcut_index next;     /* next pair in the chain of i */
    gcut_index edge;     /* graph edge id or -1 */
    double b;            /* quadratic coefficient */
    double babs;         /* sum of |contributions| to b (tolerance scale) */
    double bplus;        /* scratch: sum of positive cubic coefficients on this pair */
    double fwd, rev;     /* capacities applied to the graph edge (i->j, j->i) */
    unsigned char hard;  /* bit 0: (x_i,x_j)=(0,1) forbidden; bit 1: (1,0) forbidden */
} pair_t;

typedef struct triple_t {
    gcut_index i, j, k;  /* i < j < k */
    gcut_index p[3];     /* pair entries (i,j), (i,k), (j,k) */
    gcut_index node;     /* auxiliary graph node or -1 */
    gcut_index e0;       /* first of its three graph edges */
    double c, cabs;      /* cubic coefficient and sum of |contributions| */
    double applied;      /* cubic coefficient the graph currently encodes */
} triple_t;

struct gcut_energy {
    gcut__mem mem;
    char msg[GCUT_ERRMSG_SIZE];
    double tol;
    /* exactness of the pair coefficients: every 2- and 3-variable table entry so
     * far is an integer (pint) and the sum of their magnitudes (psum) is below
     * 2^53, so every partial sum of every coefficient is exact and the tolerance
     * (which forgives rounding) must not forgive anything */
    int pint;
    double psum;

    gcut_index nvars, capvars;
    var_t *v;
    double c0;

    gcut_index npairs, cappairs;
    pair_t *pairs;
    gcut_index *phash;       /* pairs of HEAVY variables; open addressing, -1 empty */
    size_t phcap;            /* power of two (0: no hash) */
    gcut_index nhashed;      /* pairs in phash */

    gcut_index ntrip, captrip;
    triple_t *trip;
    gcut_index *thash;
    size_t thcap;

    /* graph state */
    gcut_graph *g;
    int built;               /* graph matches the applied capacities below */
    gcut_index nsolved;      /* variables that have a value in x */
    gcut_index nnodes, capnodes;
    double *cs, *ct;         /* t-link capacities applied per graph node */
    /* scratch for bulk graph building (fresh solves) */
    gcut_index *bi, *bj;
    double *bc, *br;
    gcut_index capbuf;
};

#define HAS_VALUE_LIMIT(v) ((v) <= GCUT_ENERGY_VALUE_MAX && (v) >= -GCUT_ENERGY_VALUE_MAX)

static gcut_status fail(gcut_energy *e, gcut_status code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    gcut__vformat(e->msg, GCUT_ERRMSG_SIZE, fmt, ap);
    va_end(ap);
    return code;
}

/* The energy's own allocation failed: GCUT_ELIMIT when GCUT_ENERGY_OPT_MEMORY_LIMIT
 * refused it, else GCUT_ENOMEM; what names the call and the table. */
static gcut_status nomem(gcut_energy *e, const char *what)
{
    if (e->mem.refused)
        return fail(e, GCUT_ELIMIT, "%s: memory limit of %lu bytes exceeded (%lu in use)", what,
                    (unsigned long)e->mem.limit, (unsigned long)e->mem.live);
    return fail(e, GCUT_ENOMEM, "%s: out of memory", what);
}

static gcut_status check_value(gcut_energy *e, const char *fn, double v)
{
    if (v != v) return fail(e, GCUT_EINVAL, "%s: value is NaN", fn);
    if (v - v != 0.0) return fail(e, GCUT_EINVAL, "%s: value is infinite (use gcut_energy_add_hard1/2 for hard constraints)", fn);
    if (!HAS_VALUE_LIMIT(v))
        return fail(e, GCUT_EOVERFLOW, "%s: |value| %g exceeds GCUT_ENERGY_VALUE_MAX (1e100)", fn, v);
    return GCUT_OK;
}

static gcut_status check_values(gcut_energy *e, const char *fn, const double *t, int n)
{
    int k;
    gcut_status rc;
    for (k = 0; k < n; k++)
        if ((rc = check_value(e, fn, t[k])) != GCUT_OK) return rc;
    return GCUT_OK;
}

static gcut_status check_var(gcut_energy *e, const char *fn, gcut_index x)
{
    if (x < 0 || x >= e->nvars)
        return fail(e, GCUT_ERANGE, "%s: variable %ld not in [0,%ld)", fn, (long)x, (long)e->nvars);
    return GCUT_OK;
}

/* grow *p (elements of size sz) to hold at least need; cap updated */
static int grow(gcut__mem *m, void **p, gcut_index *cap, gcut_index need, size_t sz)
{
    size_t oldb, newb;
    gcut_index nc;
    void *q;
    if (need <= *cap) return 0;
    nc = *cap < 16 ? 16 : *cap + *cap / 2;
    if (nc < need || nc < *cap) nc = need;
    if (gcut__mul_size((size_t)nc, sz, &newb) != 0) return -1;
    oldb = (size_t)*cap * sz;
    q = gcut__realloc(m, *p, oldb, newb);
    if (q == NULL) return -1;
    *p = q;
    *cap = nc;
    return 0;
}

static unsigned long mix(unsigned long h)
{
    h ^= h >> 16;
    h *= 0x45d9f3bUL;
    h &= 0xffffffffUL;
    h ^= h >> 16;
    h *= 0x45d9f3bUL;
    h &= 0xffffffffUL;
    h ^= h >> 16;
    return h;
}

static unsigned long hash2(gcut_index i, gcut_index j)
{
    return mix((unsigned long)i * 0x9E3779B1UL + mix((unsigned long)j + 0x7f4a7c15UL));
}

static unsigned long hash3(gcut_index i, gcut_index j, gcut_index k)
{
    return mix(hash2(i, j) + (unsigned long)k * 0x85ebca6bUL);
}

/* Rehash the triple table with capacity newcap (power of two). */
static int rehash3(gcut_energy *e, size_t newcap)
{
    size_t bytes, s, mask = newcap - 1;
    gcut_index *h, t;
    if (gcut__mul_size(newcap, sizeof(gcut_index), &bytes) != 0) return -1;
    h = (gcut_index *)gcut__alloc(&e->mem, bytes);
    if (h == NULL) return -1;
    for (s = 0; s < newcap; s++) h[s] = -1;
    for (t = 0; t < e->ntrip; t++) {
        s = hash3(e->trip[t].i, e->trip[t].j, e->trip[t].k) & mask;
        while (h[s] >= 0) s = (s + 1) & mask;
        h[s] = t;
    }
    gcut__free(&e->mem, e->thash, e->thcap * sizeof(gcut_index));
    e->thash = h; e->thcap = newcap;
    return 0;
}

static void hash_put(gcut_energy *e, gcut_index t)
{
    size_t mask = e->phcap - 1, s = hash2(e->pairs[t].i, e->pairs[t].j) & mask;
    while (e->phash[s] >= 0) s = (s + 1) & mask;
    e->phash[s] = t;
    e->nhashed++;
}

/* The pair hash is an index only: when it cannot grow it is dropped and every
 * lookup uses the chains (always correct, only slower). */
static void hash_drop(gcut_energy *e)
{
    gcut_index v;
    gcut__free(&e->mem, e->phash, e->phcap * sizeof(gcut_index));
    e->phash = NULL; e->phcap = 0; e->nhashed = 0;
    for (v = 0; v < e->nvars; v++) if (e->v[v].deg == HEAVY) e->v[v].deg = HEAVY_AT;
}

/* make room for `more` hashed pairs; 0 ok, -1 dropped */
static int hash_room(gcut_energy *e, gcut_index more)
{
    size_t want = e->phcap ? e->phcap : 64, bytes, s;
    gcut_index *h, t;
    while ((size_t)(e->nhashed + more) * 2 > want) want *= 2;
    if (want == e->phcap) return 0;
    if (gcut__mul_size(want, sizeof(gcut_index), &bytes) != 0 ||
        (h = (gcut_index *)gcut__alloc(&e->mem, bytes)) == NULL) {
        hash_drop(e);
        return -1;
    }
    for (s = 0; s < want; s++) h[s] = -1;
    gcut__free(&e->mem, e->phash, e->phcap * sizeof(gcut_index));
    e->phash = h; e->phcap = want; e->nhashed = 0;
    for (t = 0; t < e->npairs; t++)
        if (e->v[e->pairs[t].i].deg == HEAVY) hash_put(e, t);
    return 0;
}

/* Make room for `more` new pairs and `moret` new triples (nothing changes
 * semantically when this fails). */
static gcut_status reserve(gcut_energy *e, gcut_index more, gcut_index moret)
{
    size_t want;
    if (more > GCUT_INDEX_MAX - e->npairs || moret > GCUT_INDEX_MAX - e->ntrip)
        return fail(e, GCUT_EOVERFLOW, "energy: too many terms");
    if (grow(&e->mem, (void **)&e->pairs, &e->cappairs, e->npairs + more, sizeof(pair_t)))
        return nomem(e, "energy (pairs)");
    if (moret > 0) {
        if (grow(&e->mem, (void **)&e->trip, &e->captrip, e->ntrip + moret, sizeof(triple_t)))
            return nomem(e, "energy (triples)");
        want = e->thcap ? e->thcap : 32;
        while ((size_t)(e->ntrip + moret) * 2 > want) want *= 2;
        if (want != e->thcap && rehash3(e, want))
            return nomem(e, "energy (triple table)");
    }
    return GCUT_OK;
}

/* Find or insert pair (i<j); room in pairs[] must have been reserved.  Pairs
 * are chained per smaller variable (recent first: vision energies add the
 * pairs of a variable close together, so this stays in cache); variables with
 * long chains are also indexed by a hash. */
static gcut_index pair_get(gcut_energy *e, gcut_index i, gcut_index j)
{
    gcut_index t;
    pair_t *p;
    var_t *vi = &e->v[i];
    if (vi->deg == HEAVY) {
        size_t mask = e->phcap - 1, s = hash2(i, j) & mask;
        while ((t = e->phash[s]) >= 0) {
            if (e->pairs[t].i == i && e->pairs[t].j == j) return t;
            s = (s + 1) & mask;
        }
    } else {
        for (t = vi->head; t >= 0; t = e->pairs[t].next)
            if (e->pairs[t].j == j) return t;
    }
    /* room first: a rehash re-inserts the pairs that exist, so the new one must
       not exist yet (it would be indexed twice); a dropped hash makes vi light
       (deg HEAVY_AT, chains only) */
    if (vi->deg == HEAVY) (void)hash_room(e, 1);
    t = e->npairs++;
    p = &e->pairs[t];
    p->i = i; p->j = j; p->edge = -1;
    p->next = vi->head;
    vi->head = t;
    p->b = p->babs = p->bplus = p->fwd = p->rev = 0.0;
    p->hard = 0;
    if (vi->deg == HEAVY) {
        hash_put(e, t);
    } else if (++vi->deg >= HEAVY_AT) {
        /* index this variable's chain in the hash */
        if (hash_room(e, vi->deg) == 0) {
            gcut_index q;
            vi->deg = HEAVY;
            for (q = vi->head; q >= 0; q = e->pairs[q].next) hash_put(e, q);
        } else {
            vi->deg = HEAVY_AT;
        }
    }
    return t;
}

static gcut_index triple_get(gcut_energy *e, gcut_index i, gcut_index j, gcut_index k)
{
    size_t mask = e->thcap - 1, s = hash3(i, j, k) & mask;
    gcut_index t;
    triple_t *p;
    while ((t = e->thash[s]) >= 0) {
        if (e->trip[t].i == i && e->trip[t].j == j && e->trip[t].k == k) return t;
        s = (s + 1) & mask;
    }
    t = e->ntrip++;
    e->thash[s] = t;
    p = &e->trip[t];
    p->i = i; p->j = j; p->k = k;
    p->node = -1; p->e0 = -1;
    p->c = p->cabs = p->applied = 0.0;
    p->p[0] = pair_get(e, i, j);
    p->p[1] = pair_get(e, i, k);
    p->p[2] = pair_get(e, j, k);
    return t;
}

static double dabs(double v) { return v < 0 ? -v : v; }

/* ---- lifecycle ----------------------------------------------------------------- */

gcut_status gcut_energy_create(gcut_energy **out, gcut_index var_hint, gcut_index term_hint,
                               const gcut_allocator *a)
{
    gcut_energy *e;
    if (out == NULL) return GCUT_EINVAL;
    *out = NULL;
    e = (gcut_energy *)gcut__alloc_raw(a, sizeof(gcut_energy));
    if (e == NULL) return GCUT_ENOMEM;
    memset(e, 0, sizeof(*e));
    gcut__mem_init(&e->mem, a);
    e->tol = 1e-9;
    e->pint = 1;
    e->psum = 0.0;
    e->msg[0] = '\0';
    /* hints: best effort only (a failure here is not an error) */
    if (var_hint > 0 && var_hint <= 100000000 && gcut_energy_add_vars(e, var_hint, NULL) == GCUT_OK)
        e->nvars = 0;
    if (term_hint > 0 && term_hint <= 100000000) (void)reserve(e, term_hint, 0);
    e->msg[0] = '\0';
    *out = e;
    return GCUT_OK;
}

static void free_bufs(gcut_energy *e)
{
    gcut__free(&e->mem, e->bi, (size_t)e->capbuf * sizeof(gcut_index));
    gcut__free(&e->mem, e->bj, (size_t)e->capbuf * sizeof(gcut_index));
    gcut__free(&e->mem, e->bc, (size_t)e->capbuf * sizeof(double));
    gcut__free(&e->mem, e->br, (size_t)e->capbuf * sizeof(double));
    e->bi = e->bj = NULL; e->bc = e->br = NULL; e->capbuf = 0;
}

/* buffers for n bulk items; -1 when they cannot be had (then: one call per item) */
static int bufs(gcut_energy *e, gcut_index n)
{
    size_t ni, nd;
    if (n <= e->capbuf) return 0;
    free_bufs(e);
    if (n < 1024) n = 1024;
    if (gcut__mul_size((size_t)n, sizeof(double), &nd) != 0) return -1;
    ni = (size_t)n * sizeof(gcut_index);
    e->bi = (gcut_index *)gcut__alloc(&e->mem, ni);
    e->bj = (gcut_index *)gcut__alloc(&e->mem, ni);
    e->bc = (double *)gcut__alloc(&e->mem, nd);
    e->br = (double *)gcut__alloc(&e->mem, nd);
    if (!e->bi || !e->bj || !e->bc || !e->br) {
        gcut__free(&e->mem, e->bi, ni); gcut__free(&e->mem, e->bj, ni);
        gcut__free(&e->mem, e->bc, nd); gcut__free(&e->mem, e->br, nd);
        e->bi = e->bj = NULL; e->bc = e->br = NULL;
        return -1;
    }
    e->capbuf = n;
    return 0;
}

static void free_graph_state(gcut_energy *e)
{
    free_bufs(e);
    gcut_graph_free(e->g);
    e->g = NULL;
    gcut__free(&e->mem, e->cs, (size_t)e->capnodes * sizeof(double));
    gcut__free(&e->mem, e->ct, (size_t)e->capnodes * sizeof(double));
    e->cs = e->ct = NULL;
    e->capnodes = e->nnodes = 0;
    e->built = 0;
}

void gcut_energy_free(gcut_energy *e)
{
    gcut_allocator a;
    if (e == NULL) return;
    free_graph_state(e);
    gcut__free(&e->mem, e->v, (size_t)e->capvars * sizeof(var_t));
    gcut__free(&e->mem, e->pairs, (size_t)e->cappairs * sizeof(pair_t));
    gcut__free(&e->mem, e->phash, e->phcap * sizeof(gcut_index));
    gcut__free(&e->mem, e->trip, (size_t)e->captrip * sizeof(triple_t));
    gcut__free(&e->mem, e->thash, e->thcap * sizeof(gcut_index));
    a = e->mem.a;
    gcut__free_raw(&a, e, sizeof(gcut_energy));
}

const char *gcut_energy_errmsg(const gcut_energy *e)
{
    if (e == NULL) return "energy handle is NULL";
    return e->msg;
}

gcut_status gcut_energy_set_option(gcut_energy *e, int option, double value)
{
    if (e == NULL) return GCUT_EINVAL;
    if (value != value) return fail(e, GCUT_EINVAL, "set_option: value is NaN");
    switch (option) {
    case GCUT_ENERGY_OPT_TOLERANCE:
        if (!(value >= 0.0) || value > 1e-3)
            return fail(e, GCUT_EINVAL, "set_option: tolerance %g not in [0, 1e-3]", value);
        e->tol = value;
        return GCUT_OK;
    case GCUT_ENERGY_OPT_MEMORY_LIMIT:
        if (!(value >= 0.0) || value > 1e18)
            return fail(e, GCUT_EINVAL, "set_option: memory limit %g invalid", value);
        e->mem.limit = (size_t)ceil(value); /* 0.4 is a 1-byte limit, not 0 = none */
        return GCUT_OK;
    default:
        return fail(e, GCUT_EINVAL, "set_option: unknown option %d", option);
    }
}

gcut_status gcut_energy_get_option(const gcut_energy *e, int option, double *value)
{
    if (e == NULL) return GCUT_EINVAL;
    if (value == NULL) return fail((gcut_energy *)e, GCUT_EINVAL, "get_option: NULL value");
    switch (option) {
    case GCUT_ENERGY_OPT_TOLERANCE: *value = e->tol; return GCUT_OK;
    case GCUT_ENERGY_OPT_MEMORY_LIMIT: *value = (double)e->mem.limit; return GCUT_OK;
    default:
        return fail((gcut_energy *)e, GCUT_EINVAL, "get_option: unknown option %d", option);
    }
}

void gcut_energy_reset(gcut_energy *e)
{
    size_t s;
    if (e == NULL) return;
    e->nvars = 0;
    e->c0 = 0.0;
    e->pint = 1;
    e->psum = 0.0;
    e->npairs = 0;
    e->ntrip = 0;
    for (s = 0; s < e->phcap; s++) e->phash[s] = -1;
    e->nhashed = 0;
    for (s = 0; s < e->thcap; s++) e->thash[s] = -1;
    e->built = 0;
    e->nsolved = 0;
    e->nnodes = 0;
    if (e->g != NULL) gcut_graph_reset(e->g);
    e->msg[0] = '\0';
}

/* ---- variables and terms ------------------------------------------------------ */

gcut_status gcut_energy_add_vars(gcut_energy *e, gcut_index n, gcut_index *first)
{
    gcut_index need, k;
    if (e == NULL) return GCUT_EINVAL;
    if (n < 0) return fail(e, GCUT_EINVAL, "add_vars: negative count %ld", (long)n);
    if (n > GCUT_INDEX_MAX - e->nvars)
        return fail(e, GCUT_EOVERFLOW, "add_vars: %ld more variables would overflow the index type",
                    (long)n);
    need = e->nvars + n;
    if (grow(&e->mem, (void **)&e->v, &e->capvars, need, sizeof(var_t)))
        return nomem(e, "add_vars");
    for (k = e->nvars; k < need; k++) {
        var_t *v = &e->v[k];
        v->a = 0.0; v->tu = 0.0; v->node = -1; v->head = -1;
        v->hard1 = 0; v->x = 0; v->deg = 0;
    }
    if (first != NULL) *first = e->nvars;
    e->nvars = need;
    return GCUT_OK;
}

gcut_index gcut_energy_var_count(const gcut_energy *e)
{
    return e == NULL ? 0 : e->nvars;
}

gcut_status gcut_energy_add_constant(gcut_energy *e, double c)
{
    gcut_status rc;
    if (e == NULL) return GCUT_EINVAL;
    if ((rc = check_value(e, "add_constant", c)) != GCUT_OK) return rc;
    e->c0 += c;
    return GCUT_OK;
}

static void put1(gcut_energy *e, gcut_index x, double e0, double e1)
{
    e->c0 += e0;
    e->v[x].a += e1 - e0;
}

gcut_status gcut_energy_add_term1(gcut_energy *e, gcut_index x, double e0, double e1)
{
    gcut_status rc;
    if (e == NULL) return GCUT_EINVAL;
    if ((rc = check_var(e, "add_term1", x)) != GCUT_OK) return rc;
    if ((rc = check_value(e, "add_term1", e0)) != GCUT_OK) return rc;
    if ((rc = check_value(e, "add_term1", e1)) != GCUT_OK) return rc;
    put1(e, x, e0, e1);
    return GCUT_OK;
}

/* Record a 2- or 3-variable table (n entries, magnitudes summing to sabs) for
 * the exactness test of the regularity check. */
static void note_exact(gcut_energy *e, const double *t, int n, double sabs)
{
    int k;
    e->psum += sabs;
    if (e->pint)
        for (k = 0; k < n; k++)
            if (t[k] != floor(t[k])) { e->pint = 0; break; }
}

/* The excess of a pair forgiven as rounding: none when the sums are exact. */
static double excess_tolerance(const gcut_energy *e, const pair_t *p)
{
    if (e->pint && e->psum < GCUT_EXACT_LIMIT) return 0.0;
    return e->tol * p->babs;
}

static void put2(gcut_energy *e, gcut_index x, gcut_index y, const double *t)
{
    double q = t[0] + t[3] - t[1] - t[2];
    double sabs = dabs(t[0]) + dabs(t[1]) + dabs(t[2]) + dabs(t[3]);
    pair_t *p;
    note_exact(e, t, 4, sabs);
    e->c0 += t[0];
    e->v[x].a += t[2] - t[0];
    e->v[y].a += t[1] - t[0];
    p = &e->pairs[x < y ? pair_get(e, x, y) : pair_get(e, y, x)];
    p->b += q;
    p->babs += sabs;
}

static gcut_status check2(gcut_energy *e, const char *fn, gcut_index x, gcut_index y,
                          const double *t)
{
    gcut_status rc;
    if ((rc = check_var(e, fn, x)) != GCUT_OK) return rc;
    if ((rc = check_var(e, fn, y)) != GCUT_OK) return rc;
    if (x == y) return fail(e, GCUT_EINVAL, "%s: x == y == %ld", fn, (long)x);
    if (t == NULL) return fail(e, GCUT_EINVAL, "%s: table is NULL", fn);
    return check_values(e, fn, t, 4);
}

gcut_status gcut_energy_add_term2(gcut_energy *e, gcut_index x, gcut_index y, const double t[4])
{
    gcut_status rc;
    if (e == NULL) return GCUT_EINVAL;
    if ((rc = check2(e, "add_term2", x, y, t)) != GCUT_OK) return rc;
    if ((rc = reserve(e, 1, 0)) != GCUT_OK) return rc;
    put2(e, x, y, t);
    return GCUT_OK;
}

static void put3(gcut_energy *e, gcut_index x, gcut_index y, gcut_index z, const double *t)
{
    /* polynomial coefficients of the table in (x, y, z) order */
    double k0 = t[0];
    double ax = t[4] - t[0], ay = t[2] - t[0], az = t[1] - t[0];
    double bxy = t[6] - t[4] - t[2] + t[0];
    double bxz = t[5] - t[4] - t[1] + t[0];
    double byz = t[3] - t[2] - t[1] + t[0];
    double c = t[7] - t[6] - t[5] - t[3] + t[4] + t[2] + t[1] - t[0];
    double s = 0.0;
    gcut_index v[3], tmp, ti;
    triple_t *tr;
    pair_t *p;
    int k;
    for (k = 0; k < 8; k++) s += dabs(t[k]);
    note_exact(e, t, 8, s);
    e->c0 += k0;
    e->v[x].a += ax; e->v[y].a += ay; e->v[z].a += az;
    v[0] = x; v[1] = y; v[2] = z;
    /* sort */
    if (v[0] > v[1]) { tmp = v[0]; v[0] = v[1]; v[1] = tmp; }
    if (v[1] > v[2]) { tmp = v[1]; v[1] = v[2]; v[2] = tmp; }
    if (v[0] > v[1]) { tmp = v[0]; v[0] = v[1]; v[1] = tmp; }
    ti = triple_get(e, v[0], v[1], v[2]);
    tr = &e->trip[ti];
    tr->c += c;
    tr->cabs += s;
    /* pairs: tr->p[0] = (v0,v1), p[1] = (v0,v2), p[2] = (v1,v2) */
    for (k = 0; k < 3; k++) {
        gcut_index pi = e->trip[ti].p[k];
        double bq;
        p = &e->pairs[pi];
        if ((p->i == x && p->j == y) || (p->i == y && p->j == x)) bq = bxy;
        else if ((p->i == x && p->j == z) || (p->i == z && p->j == x)) bq = bxz;
        else bq = byz;
        p->b += bq;
        p->babs += s;
    }
}

static gcut_status check3(gcut_energy *e, const char *fn, gcut_index x, gcut_index y,
                          gcut_index z, const double *t)
{
    gcut_status rc;
    if ((rc = check_var(e, fn, x)) != GCUT_OK) return rc;
    if ((rc = check_var(e, fn, y)) != GCUT_OK) return rc;
    if ((rc = check_var(e, fn, z)) != GCUT_OK) return rc;
    if (x == y || x == z || y == z)
        return fail(e, GCUT_EINVAL, "%s: variables %ld,%ld,%ld not distinct", fn, (long)x,
                    (long)y, (long)z);
    if (t == NULL) return fail(e, GCUT_EINVAL, "%s: table is NULL", fn);
    return check_values(e, fn, t, 8);
}

gcut_status gcut_energy_add_term3(gcut_energy *e, gcut_index x, gcut_index y, gcut_index z,
                                  const double t[8])
{
    gcut_status rc;
    if (e == NULL) return GCUT_EINVAL;
    if ((rc = check3(e, "add_term3", x, y, z, t)) != GCUT_OK) return rc;
    if ((rc = reserve(e, 3, 1)) != GCUT_OK) return rc;
    put3(e, x, y, z, t);
    return GCUT_OK;
}

static gcut_status check_bulk(gcut_energy *e, const char *fn, size_t n, const void *a,
                              const void *b, const void *c, const double *t)
{
    if (n == 0) return GCUT_OK;
    if (a == NULL || b == NULL || c == NULL || t == NULL)
        return fail(e, GCUT_EINVAL, "%s: NULL array", fn);
    if (n > (size_t)GCUT_INDEX_MAX / 4) return fail(e, GCUT_EOVERFLOW, "%s: n too large", fn);
    return GCUT_OK;
}

gcut_status gcut_energy_add_terms1(gcut_energy *e, size_t n, const gcut_index *x, const double *t)
{
    size_t k;
    gcut_status rc;
    char where[64];
    if (e == NULL) return GCUT_EINVAL;
    if ((rc = check_bulk(e, "add_terms1", n, x, x, x, t)) != GCUT_OK) return rc;
    for (k = 0; k < n; k++) {
        gcut__format(where, sizeof where, "add_terms1[%lu]", (unsigned long)k);
        if ((rc = check_var(e, where, x[k])) != GCUT_OK) return rc;
        if ((rc = check_values(e, where, t + 2 * k, 2)) != GCUT_OK) return rc;
    }
    for (k = 0; k < n; k++) put1(e, x[k], t[2 * k], t[2 * k + 1]);
    return GCUT_OK;
}

gcut_status gcut_energy_add_terms2(gcut_energy *e, size_t n, const gcut_index *x,
                                   const gcut_index *y, const double *t)
{
    size_t k;
    gcut_status rc;
    char where[64];
    if (e == NULL) return GCUT_EINVAL;
    if ((rc = check_bulk(e, "add_terms2", n, x, y, y, t)) != GCUT_OK) return rc;
    for (k = 0; k < n; k++) {
        gcut__format(where, sizeof where, "add_terms2[%lu]", (unsigned long)k);
        if ((rc = check2(e, where, x[k], y[k], t + 4 * k)) != GCUT_OK) return rc;
    }
    if ((rc = reserve(e, (gcut_index)n, 0)) != GCUT_OK) return rc;
    for (k = 0; k < n; k++) put2(e, x[k], y[k], t + 4 * k);
    return GCUT_OK;
}

gcut_status gcut_energy_add_terms3(gcut_energy *e, size_t n, const gcut_index *x,
                                   const gcut_index *y, const gcut_index *z, const double *t)
{
    size_t k;
    gcut_status rc;
    char where[64];
    if (e == NULL) return GCUT_EINVAL;
    if ((rc = check_bulk(e, "add_terms3", n, x, y, z, t)) != GCUT_OK) return rc;
    for (k = 0; k < n; k++) {
        gcut__format(where, sizeof where, "add_terms3[%lu]", (unsigned long)k);
        if ((rc = check3(e, where, x[k], y[k], z[k], t + 8 * k)) != GCUT_OK) return rc;
    }
    if ((rc = reserve(e, (gcut_index)(3 * n), (gcut_index)n)) != GCUT_OK) return rc;
    for (k = 0; k < n; k++) put3(e, x[k], y[k], z[k], t + 8 * k);
    return GCUT_OK;
}

gcut_status gcut_energy_add_hard1(gcut_energy *e, gcut_index x, int a)
{
    gcut_status rc;
    if (e == NULL) return GCUT_EINVAL;
    if ((rc = check_var(e, "add_hard1", x)) != GCUT_OK) return rc;
    if (a != 0 && a != 1) return fail(e, GCUT_EINVAL, "add_hard1: value %d not 0 or 1", a);
    e->v[x].hard1 |= (unsigned char)(1 << a);
    return GCUT_OK;
}

gcut_status gcut_energy_add_hard2(gcut_energy *e, gcut_index x, gcut_index y, int a, int b)
{
    gcut_status rc;
    gcut_index pi;
    if (e == NULL) return GCUT_EINVAL;
    if ((rc = check_var(e, "add_hard2", x)) != GCUT_OK) return rc;
    if ((rc = check_var(e, "add_hard2", y)) != GCUT_OK) return rc;
    if (x == y) return fail(e, GCUT_EINVAL, "add_hard2: x == y == %ld", (long)x);
    if ((a != 0 && a != 1) || (b != 0 && b != 1))
        return fail(e, GCUT_EINVAL, "add_hard2: values %d,%d not 0 or 1", a, b);
    if (a == b)
        return fail(e, GCUT_ENOTREGULAR,
                    "add_hard2: x%ld,x%ld: forbidding (%d,%d) is not regular (E%d%d infinite)",
                    (long)x, (long)y, a, b, a, b);
    if ((rc = reserve(e, 1, 0)) != GCUT_OK) return rc;
    if (x > y) { gcut_index t = x; x = y; y = t; a = b; }
    pi = pair_get(e, x, y);
    /* a == 0: (x,y) = (0,1) forbidden, bit 0; a == 1: (1,0), bit 1 */
    e->pairs[pi].hard |= (unsigned char)(a == 0 ? 1 : 2);
    return GCUT_OK;
}

/* ---- regularity ------------------------------------------------------------------ */

/* Compute bplus per pair from the positive cubic coefficients (babs already
 * holds the |contributions| of the triples, added in put3). */
static void cubic_to_pairs(gcut_energy *e)
{
    gcut_index t, k;
    if (e->ntrip == 0) return; /* every pair was created with bplus = 0 */
    for (t = 0; t < e->npairs; t++) e->pairs[t].bplus = 0.0;
    for (t = 0; t < e->ntrip; t++) {
        triple_t *tr = &e->trip[t];
        for (k = 0; k < 3; k++) {
            pair_t *p = &e->pairs[tr->p[k]];
            if (tr->c > 0) p->bplus += tr->c;
        }
    }
}

/* A pair whose quadratic part b' x_i x_j is a unary term on the states the hard
 * constraints allow: forbidding (0,1) leaves x_j <= x_i, so x_i x_j = x_j;
 * forbidding (1,0) gives x_i x_j = x_i; a variable fixed by add_hard1 turns it
 * into a unary term of the other one (or 0).  Such a pair is regular whatever
 * b' (with the infinite entries its projections are), and build() rewrites a
 * b' > 0 that way instead of an n-link.  Returns the variable that takes b'
 * (-1: the term vanishes), or -2 if the pair is not linearizable. */
static gcut_index linear_var(const gcut_energy *e, const pair_t *p)
{
    unsigned char hi = e->v[p->i].hard1, hj = e->v[p->j].hard1;
    if (hi & 1) return p->j;        /* x_i = 0 forbidden: x_i = 1, b' x_j */
    if (hi & 2) return -1;          /* x_i = 1 forbidden: x_i = 0, nothing */
    if (hj & 1) return p->i;
    if (hj & 2) return -1;
    if (p->hard & 1) return p->j;   /* (0,1) forbidden */
    if (p->hard & 2) return p->i;   /* (1,0) forbidden */
    return -2;
}

/* Excess of pair p: > 0 means not regular (beyond the tolerance). */
static double pair_excess(const gcut_energy *e, const pair_t *p, double *raw)
{
    double ex = p->b + p->bplus;
    *raw = ex;
    if (ex > 0 && ex <= excess_tolerance(e, p)) return 0.0;
    if (ex > 0 && linear_var(e, p) != -2) return 0.0;
    return ex;
}

/* The n-link weight of pair p (b' = b + bplus <= 0: w = -b', clamped at 0 within
 * the tolerance); a b' > 0 of a linearizable pair goes to its unary instead. */
static double pair_weight(gcut_energy *e, const pair_t *p)
{
    double bq = p->b + p->bplus;
    if (bq > 0) {
        gcut_index u = linear_var(e, p);
        if (u >= 0) e->v[u].tu += bq;
        return 0.0;
    }
    return -bq;
}

/* Returns GCUT_OK or GCUT_ENOTREGULAR (message set). */
static gcut_status regularity(gcut_energy *e, double *worst_out, gcut_index *wx, gcut_index *wy)
{
    gcut_index t, nbad = 0, worst = -1;
    double wex = 0.0, raw, ex;
    int first = 1;
    cubic_to_pairs(e);
    /* the worst effective excess: a failing pair if there is one (an excess
     * forgiven as rounding counts as 0, so it is never reported as the culprit) */
    for (t = 0; t < e->npairs; t++) {
        ex = pair_excess(e, &e->pairs[t], &raw);
        if (ex > 0) nbad++;
        if (first || ex > wex) { wex = ex; worst = t; first = 0; }
    }
    if (worst_out != NULL) *worst_out = worst >= 0 ? wex : 0.0;
    if (wx != NULL) *wx = worst >= 0 ? e->pairs[worst].i : -1;
    if (wy != NULL) *wy = worst >= 0 ? e->pairs[worst].j : -1;
    if (nbad == 0) return GCUT_OK;
    if (nbad == 1)
        return fail(e, GCUT_ENOTREGULAR, "x%ld,x%ld: E00+E11 exceeds E01+E10 by %g",
                    (long)e->pairs[worst].i, (long)e->pairs[worst].j, wex);
    return fail(e, GCUT_ENOTREGULAR, "x%ld,x%ld: E00+E11 exceeds E01+E10 by %g (and %ld more pairs)",
                (long)e->pairs[worst].i, (long)e->pairs[worst].j, wex, (long)(nbad - 1));
}

gcut_status gcut_energy_check(gcut_energy *e)
{
    if (e == NULL) return GCUT_EINVAL;
    return regularity(e, NULL, NULL, NULL);
}

gcut_status gcut_energy_check_excess(gcut_energy *e, double *excess, gcut_index *x, gcut_index *y)
{
    if (e == NULL) return GCUT_EINVAL;
    return regularity(e, excess, x, y);
}

/* ---- graph ------------------------------------------------------------------------ */

static int node_room(gcut_energy *e, gcut_index need)
{
    gcut_index cap = e->capnodes;
    void *p;
    size_t old = (size_t)cap * sizeof(double), nb;
    if (need <= cap) return 0;
    cap = cap < 16 ? 16 : cap + cap / 2;
    if (cap < need) cap = need;
    if (gcut__mul_size((size_t)cap, sizeof(double), &nb) != 0) return -1;
    p = gcut__realloc(&e->mem, e->cs, old, nb);
    if (p == NULL) return -1;
    e->cs = (double *)p;
    p = gcut__realloc(&e->mem, e->ct, old, nb);
    if (p == NULL) {
        p = gcut__realloc(&e->mem, e->cs, nb, old);
        if (p != NULL || old == 0) e->cs = (double *)p;
        return -1;
    }
    e->ct = (double *)p;
    e->capnodes = cap;
    return 0;
}

static gcut_status gfail(gcut_energy *e, gcut_status rc, const char *what)
{
    e->built = 0;
    if (rc == GCUT_ENOMEM) return fail(e, rc, "minimize: out of memory (%s)", what);
    return fail(e, rc, "minimize: %s: %s", what, gcut_graph_errmsg(e->g));
}

/* the energy's own graph-side tables (node_room) could not grow */
static gcut_status gnomem(gcut_energy *e, const char *what)
{
    e->built = 0;
    return nomem(e, what);
}

/* new node with zero t-links */
static gcut_status new_node(gcut_energy *e, gcut_index *id)
{
    gcut_status rc;
    if (node_room(e, e->nnodes + 1)) return gnomem(e, "minimize (nodes)");
    rc = gcut_graph_add_nodes(e->g, 1, id);
    if (rc != GCUT_OK) return gfail(e, rc, "add node");
    e->cs[*id] = e->ct[*id] = 0.0;
    e->nnodes = *id + 1;
    return GCUT_OK;
}

/* set t-links of node v to (s, t) given the applied ones */
static gcut_status set_tlinks(gcut_energy *e, gcut_index v, double s, double t)
{
    gcut_status rc;
    double ds, dt;
    if (s == e->cs[v] && t == e->ct[v]) return GCUT_OK;
    ds = (s == e->cs[v]) ? 0.0 : s - e->cs[v];
    dt = (t == e->ct[v]) ? 0.0 : t - e->ct[v];
    if (ds != ds || dt != dt) { /* INF -> finite or back: not representable as a delta */
        e->built = 0;
        return fail(e, GCUT_EMISUSE, "minimize: internal: infinite t-link change");
    }
    rc = gcut_graph_add_tweights(e->g, v, ds, dt);
    if (rc != GCUT_OK) return gfail(e, rc, "t-links");
    e->cs[v] = s;
    e->ct[v] = t;
    return GCUT_OK;
}

static gcut_status set_edge(gcut_energy *e, gcut_index *edge, gcut_index i, gcut_index j,
                            double fwd, double rev, double *afwd, double *arev)
{
    gcut_status rc;
    if (*edge < 0) {
        if (fwd == 0.0 && rev == 0.0) return GCUT_OK;
        rc = gcut_graph_add_edge(e->g, i, j, fwd, rev, edge);
        if (rc != GCUT_OK) { *edge = -1; return gfail(e, rc, "add edge"); }
    } else if (fwd != *afwd || rev != *arev) {
        rc = gcut_graph_set_edge_capacity(e->g, *edge, fwd, rev);
        if (rc != GCUT_OK) return gfail(e, rc, "edge capacity");
    }
    *afwd = fwd;
    *arev = rev;
    return GCUT_OK;
}

/* Build (fresh) or update (reuse) the graph from the canonical form; regularity
 * has been checked (bplus computed). */
static gcut_status build(gcut_energy *e, int reuse)
{
    gcut_index v, t, k;
    gcut_status rc;

    if (!reuse) {
        if (e->g == NULL) {
            rc = gcut_graph_create(&e->g, e->nvars + e->ntrip, e->npairs + 3 * e->ntrip, &e->mem.a);
            if (rc != GCUT_OK) {
                e->g = NULL;
                return fail(e, rc, "minimize: cannot create graph: %s", gcut_strerror(rc));
            }
        } else {
            gcut_graph_reset(e->g);
        }
        e->nnodes = 0;
        for (t = 0; t < e->ntrip; t++) { e->trip[t].node = -1; e->trip[t].e0 = -1; e->trip[t].applied = 0.0; }
        /* all variable nodes at once: node v == variable v */
        e->built = 1;
        if (node_room(e, e->nvars)) return gnomem(e, "minimize (nodes)");
        if (e->nvars > 0 && (rc = gcut_graph_add_nodes(e->g, e->nvars, NULL)) != GCUT_OK)
            return gfail(e, rc, "add nodes");
        for (v = 0; v < e->nvars; v++) { e->v[v].node = v; e->cs[v] = e->ct[v] = 0.0; e->v[v].tu = e->v[v].a; }
        e->nnodes = e->nvars;
    } else {
        e->built = 1;
        for (v = 0; v < e->nvars; v++) e->v[v].tu = e->v[v].a;
        /* variables added since the last build */
        for (v = 0; v < e->nvars; v++)
            if (e->v[v].node < 0 && (rc = new_node(e, &e->v[v].node)) != GCUT_OK) return rc;
    }
    /* pairs: b' = b + bplus <= 0 (clamped); edge i->j with w = -b', unary -w on x_j */
    if (!reuse && bufs(e, e->npairs) == 0) {
        gcut_index nb = 0, base = gcut_graph_edge_count(e->g);
        for (t = 0; t < e->npairs; t++) {
            pair_t *p = &e->pairs[t];
            double w = pair_weight(e, p), fwd, rev;
            e->v[p->j].tu -= w;
            fwd = (p->hard & 1) ? GCUT_INF : w;
            rev = (p->hard & 2) ? GCUT_INF : 0.0;
            p->fwd = fwd;
            p->rev = rev;
            if (fwd == 0.0 && rev == 0.0) { p->edge = -1; continue; }
            p->edge = base + nb;
            e->bi[nb] = p->i; e->bj[nb] = p->j; e->bc[nb] = fwd; e->br[nb] = rev;
            nb++;
        }
        /* no triples (no edges to add after these): straight into the CSR form */
        if (nb > 0 && (rc = e->ntrip == 0
                           ? gcut__graph_set_edges(e->g, (size_t)nb, e->bi, e->bj, e->bc, e->br)
                           : gcut_graph_add_edges(e->g, (size_t)nb, e->bi, e->bj, e->bc, e->br))
                          != GCUT_OK)
            return gfail(e, rc, "add edges");
    } else for (t = 0; t < e->npairs; t++) {
        pair_t *p = &e->pairs[t];
        double w = pair_weight(e, p), fwd, rev;
        e->v[p->j].tu -= w;
        fwd = (p->hard & 1) ? GCUT_INF : w;
        rev = (p->hard & 2) ? GCUT_INF : 0.0;
        if (!reuse) {
            p->edge = -1;
            p->fwd = p->rev = 0.0;
            if (fwd == 0.0 && rev == 0.0) continue;
            rc = gcut_graph_add_edge(e->g, p->i, p->j, fwd, rev, &p->edge);
            if (rc != GCUT_OK) { p->edge = -1; return gfail(e, rc, "add edge"); }
            p->fwd = fwd;
            p->rev = rev;
        } else if ((rc = set_edge(e, &p->edge, e->v[p->i].node, e->v[p->j].node, fwd, rev, &p->fwd,
                                  &p->rev)) != GCUT_OK) {
            return rc;
        }
    }
    /* triples */
    for (t = 0; t < e->ntrip; t++) {
        triple_t *tr = &e->trip[t];
        gcut_index vv[3];
        double c = tr->c, fwd, rev;
        int fresh;
        vv[0] = tr->i; vv[1] = tr->j; vv[2] = tr->k;
        if (c > 0) { e->v[tr->i].tu -= c; e->v[tr->j].tu -= c; e->v[tr->k].tu -= c; }
        if (tr->node < 0) {
            if (c == 0.0) continue;
            if ((rc = new_node(e, &tr->node)) != GCUT_OK) return rc;
            tr->applied = 0.0;
        } else if (c == tr->applied) {
            continue;
        }
        /* c < 0: v->u (-c), u->t (-c).  c > 0: u->v (c), s->u (c). */
        fwd = c < 0 ? -c : 0.0;
        rev = c > 0 ? c : 0.0;
        fresh = tr->e0 < 0;
        for (k = 0; k < 3; k++) {
            gcut_index ed = fresh ? -1 : tr->e0 + k;
            if (fresh) {
                rc = gcut_graph_add_edge(e->g, e->v[vv[k]].node, tr->node, fwd, rev, &ed);
                if (rc != GCUT_OK) return gfail(e, rc, "add edge");
                if (k == 0) tr->e0 = ed;
                else if (ed != tr->e0 + k) { e->built = 0; return fail(e, GCUT_EMISUSE, "minimize: internal: edge ids not consecutive"); }
            } else {
                rc = gcut_graph_set_edge_capacity(e->g, ed, fwd, rev);
                if (rc != GCUT_OK) return gfail(e, rc, "edge capacity");
            }
        }
        if ((rc = set_tlinks(e, tr->node, rev, fwd)) != GCUT_OK) return rc;
        tr->applied = c;
    }
    /* unary t-links: a > 0 -> s->v (cut when x = 1); a < 0 -> v->t (cut when x = 0) */
    if (!reuse && bufs(e, e->nvars) == 0) {
        for (v = 0; v < e->nvars; v++) {
            double u = e->v[v].tu, s = u > 0 ? u : 0.0, tt = u < 0 ? -u : 0.0;
            if (e->v[v].hard1 & 2) s = GCUT_INF;
            if (e->v[v].hard1 & 1) tt = GCUT_INF;
            e->bi[v] = v; e->bc[v] = s; e->br[v] = tt;
        }
        if (e->nvars > 0 && (rc = gcut_graph_add_tweights_bulk(e->g, (size_t)e->nvars, e->bi, e->bc, e->br)) != GCUT_OK)
            return gfail(e, rc, "t-links");
        for (v = 0; v < e->nvars; v++) { e->cs[v] = e->bc[v]; e->ct[v] = e->br[v]; }
        return GCUT_OK;
    }
    for (v = 0; v < e->nvars; v++) {
        double u = e->v[v].tu, s = u > 0 ? u : 0.0, tt = u < 0 ? -u : 0.0;
        if (e->v[v].hard1 & 2) s = GCUT_INF;   /* x = 1 forbidden */
        if (e->v[v].hard1 & 1) tt = GCUT_INF;  /* x = 0 forbidden */
        if ((rc = set_tlinks(e, e->v[v].node, s, tt)) != GCUT_OK) return rc;
    }
    return GCUT_OK;
}

static double eval(const gcut_energy *e, const unsigned char *x)
{
    double s = e->c0;
    gcut_index v, t;
    for (v = 0; v < e->nvars; v++) {
        if (x[v]) s += e->v[v].a;
        if (e->v[v].hard1 & (1 << (x[v] ? 1 : 0))) return GCUT_INF;
    }
    for (t = 0; t < e->npairs; t++) {
        const pair_t *p = &e->pairs[t];
        int xi = x[p->i] ? 1 : 0, xj = x[p->j] ? 1 : 0;
        if (xi && xj) s += p->b;
        if (((p->hard & 1) && !xi && xj) || ((p->hard & 2) && xi && !xj)) return GCUT_INF;
    }
    for (t = 0; t < e->ntrip; t++) {
        const triple_t *tr = &e->trip[t];
        if (x[tr->i] && x[tr->j] && x[tr->k]) s += tr->c;
    }
    return s;
}

/* E at the stored minimizer */
static double eval_vars(const gcut_energy *e)
{
    double s = e->c0;
    gcut_index v, t;
    const var_t *V = e->v;
    for (v = 0; v < e->nvars; v++) {
        if (V[v].x) s += V[v].a;
        if (V[v].hard1 & (1 << V[v].x)) return GCUT_INF;
    }
    for (t = 0; t < e->ntrip; t++) {
        const triple_t *tr = &e->trip[t];
        if (V[tr->i].x && V[tr->j].x && V[tr->k].x) s += tr->c;
    }
    for (t = 0; t < e->npairs; t++) {
        const pair_t *p = &e->pairs[t];
        int xi = V[p->i].x, xj = V[p->j].x;
        if (xi && xj) s += p->b;
        if (((p->hard & 1) && !xi && xj) || ((p->hard & 2) && xi && !xj)) return GCUT_INF;
    }
    return s;
}

gcut_status gcut_energy_minimize(gcut_energy *e, int flags, double *value)
{
    gcut_status rc;
    gcut_index v;
    int reuse;
    double flow;
    if (e == NULL) return GCUT_EINVAL;
    if (flags & ~GCUT_REUSE_TREES) return fail(e, GCUT_EINVAL, "minimize: unknown flags %d", flags);
    if ((rc = regularity(e, NULL, NULL, NULL)) != GCUT_OK) return rc;
    reuse = (flags & GCUT_REUSE_TREES) && e->built && e->g != NULL;
    rc = build(e, reuse);
    if (rc != GCUT_OK) return rc;
    rc = gcut_graph_maxflow(e->g, reuse ? GCUT_REUSE_TREES : 0, &flow);
    if (rc == GCUT_EINFINITE) {
        e->built = 0;
        return fail(e, rc, "minimize: the hard constraints cannot all be met (infinite energy)");
    }
    if (rc != GCUT_OK) return gfail(e, rc, "maxflow");
    for (v = 0; v < e->nvars; v++)
        e->v[v].x = (unsigned char)(gcut_graph_segment(e->g, e->v[v].node) == GCUT_SINK);
    e->nsolved = e->nvars;
    if (value != NULL) *value = eval_vars(e);
    e->msg[0] = '\0';
    return GCUT_OK;
}

int gcut_energy_value(const gcut_energy *e, gcut_index x)
{
    if (e == NULL || x < 0 || x >= e->nsolved || x >= e->nvars) return -1;
    return e->v[x].x;
}

gcut_status gcut_energy_get_values(const gcut_energy *e, unsigned char *out, size_t n)
{
    gcut_energy *em = (gcut_energy *)e; /* only the message is written */
    if (e == NULL) return GCUT_EINVAL;
    if (out == NULL && n > 0) return fail(em, GCUT_EINVAL, "get_values: NULL output");
    if (n != (size_t)e->nvars)
        return fail(em, GCUT_EINVAL, "get_values: n = %lu but the energy has %ld variables",
                    (unsigned long)n, (long)e->nvars);
    if (e->nsolved != e->nvars)
        return fail(em, GCUT_EMISUSE, "get_values: not minimized since variables were added");
    {
        size_t k;
        for (k = 0; k < n; k++) out[k] = e->v[k].x;
    }
    return GCUT_OK;
}

gcut_status gcut_energy_evaluate(const gcut_energy *e, const unsigned char *x, size_t n,
                                 double *value)
{
    gcut_energy *em = (gcut_energy *)e; /* only the message is written */
    if (e == NULL) return GCUT_EINVAL;
    if (value == NULL || (x == NULL && n > 0))
        return fail(em, GCUT_EINVAL, "evaluate: NULL argument");
    if (n != (size_t)e->nvars)
        return fail(em, GCUT_EINVAL, "evaluate: n = %lu but the energy has %ld variables",
                    (unsigned long)n, (long)e->nvars);
    {
        size_t i;
        for (i = 0; i < n; i++)
            if (x[i] > 1)
                return fail(em, GCUT_EINVAL, "evaluate: x%lu = %d is not 0 or 1", (unsigned long)i, x[i]);
    }
    *value = eval(e, x);
    return GCUT_OK;
}

gcut_status gcut_energy_graph_size(const gcut_energy *e, gcut_index *nodes, gcut_index *edges)
{
    if (e == NULL) return GCUT_EINVAL;
    if (e->g == NULL || !e->built) {
        if (nodes) *nodes = 0;
        if (edges) *edges = 0;
        return fail((gcut_energy *)e, GCUT_EMISUSE,
                    "graph_size: no graph (not minimized, or the last minimize failed)");
    }
    if (nodes) *nodes = gcut_graph_node_count(e->g);
    if (edges) *edges = gcut_graph_edge_count(e->g);
    return GCUT_OK;
}
