/*
 * dimacs.c -- DIMACS max-flow format: reader and cut writer.
 *
 *   c <comment>
 *   p max N M          once, before any n/a line; N >= 2 nodes, M arcs
 *   n ID s   n ID t    the source and the sink, each once, before the arcs
 *   a U V CAP          M lines; 1 <= U,V <= N, CAP a finite number >= 0
 *
 * Mapping: source arcs become t-links to the source, sink arcs t-links to the
 * sink, an s->t arc adds its capacity to the flow, arcs into s or out of t are
 * irrelevant to the max-flow and ignored, loops too.  Other arcs are edges; an
 * arc v->u right after u->v becomes the reverse capacity of the same edge.
 * DIMACS node k (not s or t) is graph node k - 1 - (k > s) - (k > t).
 * Errors: "name:line:col: message" (1-based; col counts bytes, tab = 1).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <errno.h>
#include <math.h>
#include "graph_internal.h"

typedef struct parser {
    const char *text, *name;
    size_t len, pos;     /* pos: start of the current line */
    long line;
    char *err;           /* GCUT_ERRMSG_SIZE-byte buffer */
} parser;

static gcut_status perr(parser *p, size_t at, const char *msg, const char *tok, size_t toklen)
{
    char t[40];
    size_t n = toklen < sizeof t - 4 ? toklen : sizeof t - 4;
    long col = (long)(at - p->pos) + 1;
    if (tok != NULL) {
        size_t k;
        memcpy(t, tok, n);
        if (n < toklen) { t[n++] = '.'; t[n++] = '.'; t[n++] = '.'; }
        t[n] = '\0';
        for (k = 0; k < n; k++)
            if ((unsigned char)t[k] < 32 || (unsigned char)t[k] > 126) t[k] = '?';
        return gcut__fail(p->err, GCUT_EPARSE, "%s:%ld:%ld: %s '%s'", p->name, p->line, col, msg, t);
    }
    return gcut__fail(p->err, GCUT_EPARSE, "%s:%ld:%ld: %s", p->name, p->line, col, msg);
}

/* Next token on the line [*i, end): returns its start and length (0 at end). */
static size_t token(const parser *p, size_t *i, size_t end, size_t *start)
{
    size_t k = *i;
    while (k < end && (p->text[k] == ' ' || p->text[k] == '\t' || p->text[k] == '\r')) k++;
    *start = k;
    while (k < end && p->text[k] != ' ' && p->text[k] != '\t' && p->text[k] != '\r') k++;
    *i = k;
    return k - *start;
}

/* Decimal integer in [lo, hi]; 0 on success. */
static int parse_long(const char *s, size_t n, long lo, long hi, long *out)
{
    long v = 0;
    size_t k = 0;
    if (n == 0) return -1;
    if (s[0] == '+') { k = 1; if (n == 1) return -1; }
    for (; k < n; k++) {
        int d = s[k] - '0';
        if (d < 0 || d > 9) return -1;
        if (v > hi / 10 || v * 10 > hi - d) return -2;
        v = v * 10 + d;
    }
    if (v < lo) return -2;
    *out = v;
    return 0;
}

/* Finite number >= 0; 0 on success, -1 malformed, -2 negative/not finite, -3
 * longer than GCUT_DECIMAL_MAX characters.  A value below the smallest double
 * (1e-310 is subnormal, 1e-400 is 0) is taken as rounded; -0 is 0. */
static int parse_cap(const char *s, size_t n, double *out)
{
    double v = 0;
    size_t k;
    int simple = n > 0 && n < 16, r;
    for (k = 0; k < n && simple; k++)
        if (s[k] < '0' || s[k] > '9') simple = 0;
    if (simple) { /* the common case: a short integer, exact */
        for (k = 0; k < n; k++) v = v * 10 + (s[k] - '0');
        *out = v;
        return 0;
    }
    r = gcut__parse_decimal(s, n, &v);
    if (r != 0) return r;
    if (!(v >= 0)) return -2;
    *out = v + 0.0; /* -0 -> +0 */
    return 0;
}

/* An s->t arc: its capacity is in every cut. */
static gcut_status add_st_constant(gcut_graph *g, double cap)
{
    if (g->all_int && cap != floor(cap)) g->all_int = 0;
    if (g->all_int) {
        if (g->t_abs_sum + cap >= GCUT_EXACT_LIMIT)
            return gcut__fail(g->errmsg, GCUT_EOVERFLOW,
                              "s->t capacity %.17g: integer capacities reach 2^53: results would "
                              "not be exact", cap);
        g->t_abs_sum += cap;
    }
    g->flow += cap;
    return GCUT_OK;
}

/* An internal arc held back until the next one shows whether it is its reverse
 * (then both become one edge).  line/col: where its capacity is written, and of
 * the reverse arc's, for the messages of the edge added later. */
typedef struct pending {
    int have;
    gcut_index u, v;
    double cap, rev;
    int merged;
    long line, col, rline, rcol;
} pending;

static gcut_status flush(gcut_graph *g, pending *pe, parser *p)
{
    gcut_status st;
    if (!pe->have) return GCUT_OK;
    pe->have = 0;
    st = gcut_graph_add_edge(g, pe->u, pe->v, pe->cap, pe->rev, NULL);
    if (st != GCUT_OK) {
        if (pe->merged)
            return gcut__fail(p->err, st, "%s:%ld:%ld: %s (the arc of line %ld:%ld is its reverse)",
                              p->name, pe->line, pe->col, gcut_graph_errmsg(g), pe->rline, pe->rcol);
        return gcut__fail(p->err, st, "%s:%ld:%ld: %s", p->name, pe->line, pe->col,
                          gcut_graph_errmsg(g));
    }
    return GCUT_OK;
}

gcut_status gcut_dimacs_parse(gcut_graph **out, const char *text, size_t len, const char *name,
                              const gcut_allocator *a, char *errbuf, size_t errbuf_len)
{
    char msg[GCUT_ERRMSG_SIZE];
    parser p;
    gcut_graph *g = NULL;
    gcut_status st = GCUT_OK;
    long N = -1, M = -1, arcs_seen = 0, s_id = 0, t_id = 0;
    pending pe;
    size_t end, i, ts, tl;

    msg[0] = '\0';
    if (out != NULL) *out = NULL;
    if (name == NULL) name = "<dimacs>";
    p.text = text; p.name = name; p.len = len; p.pos = 0; p.line = 0; p.err = msg;
    memset(&pe, 0, sizeof pe);
    if (out == NULL || (text == NULL && len > 0)) {
        st = gcut__fail(msg, GCUT_EINVAL, "dimacs_parse: NULL %s", out == NULL ? "out" : "text");
        goto done;
    }
    while (p.pos < len) {
        p.line++;
        for (end = p.pos; end < len && text[end] != '\n'; end++)
            if (text[end] == '\0') {
                st = perr(&p, end, "NUL byte in the text", NULL, 0);
                goto done;
            }
        i = p.pos;
        tl = token(&p, &i, end, &ts);
        if (tl == 0 || text[ts] == 'c') goto next_line;
        if (tl != 1) {
            st = perr(&p, ts, "unknown line type", text + ts, tl);
            goto done;
        }
        switch (text[ts]) {
        case 'p': {
            size_t s1, s2, s3;
            size_t l1, l2, l3;
            if (N >= 0) { st = perr(&p, ts, "second problem line", NULL, 0); goto done; }
            l1 = token(&p, &i, end, &s1);
            if (l1 != 3 || memcmp(text + s1, "max", 3) != 0) {
                st = l1 ? perr(&p, s1, "expected problem type 'max', found", text + s1, l1)
                        : perr(&p, s1, "expected 'p max N M'", NULL, 0);
                goto done;
            }
            l2 = token(&p, &i, end, &s2);
            if (parse_long(text + s2, l2, 2, (long)GCUT_INDEX_MAX, &N) != 0) {
                N = -1;
                st = l2 ? perr(&p, s2, "node count must be an integer in [2, index limit], found",
                               text + s2, l2)
                        : perr(&p, s2, "expected the node count", NULL, 0);
                goto done;
            }
            l3 = token(&p, &i, end, &s3);
            if (parse_long(text + s3, l3, 0, (long)(((unsigned long)-1) >> 2), &M) != 0) {
                st = l3 ? perr(&p, s3, "arc count must be a non-negative integer, found",
                               text + s3, l3)
                        : perr(&p, s3, "expected the arc count", NULL, 0);
                goto done;
            }
            if (token(&p, &i, end, &s1) != 0) {
                st = perr(&p, s1, "unexpected text after 'p max N M':", text + s1, end - s1);
                goto done;
            }
            /* edge hint M/2 (files usually hold both directions of an edge), but
             * never more than the rest of the text can hold: an arc line takes at
             * least 8 bytes ("a 1 2 3\n"), so a short file that declares 10^9 arcs
             * reserves nothing much before its arcs are found missing */
            {
                long hint = M / 2, room = (long)((len - end) / 8 + 1);
                if (hint > room) hint = room;
                if (hint > (long)(GCUT_INDEX_MAX / 2)) hint = 0;
                st = gcut_graph_create(&g, (gcut_index)(N - 2), (gcut_index)hint, a);
            }
            if (st == GCUT_OK) {
                st = gcut_graph_add_nodes(g, (gcut_index)(N - 2), NULL);
                if (st != GCUT_OK) gcut__format(msg, sizeof msg, "%s:%ld:%ld: %s", name, p.line,
                                                (long)(s2 - p.pos) + 1, gcut_graph_errmsg(g));
            } else {
                gcut__format(msg, sizeof msg, "%s:%ld:%ld: cannot create a graph of %ld nodes: %s",
                             name, p.line, (long)(s2 - p.pos) + 1, N - 2, gcut_strerror(st));
            }
            if (st != GCUT_OK) goto done;
            break;
        }
        case 'n': {
            size_t s1, s2, l1, l2;
            long id;
            if (N < 0) { st = perr(&p, ts, "node line before the problem line", NULL, 0); goto done; }
            if (arcs_seen > 0) {
                st = perr(&p, ts, "node line after the arcs", NULL, 0);
                goto done;
            }
            l1 = token(&p, &i, end, &s1);
            if (parse_long(text + s1, l1, 1, N, &id) != 0) {
                st = l1 ? perr(&p, s1, "node id not in [1, N]:", text + s1, l1)
                        : perr(&p, s1, "expected 'n ID s|t'", NULL, 0);
                goto done;
            }
            l2 = token(&p, &i, end, &s2);
            if (l2 != 1 || (text[s2] != 's' && text[s2] != 't')) {
                st = l2 ? perr(&p, s2, "expected 's' or 't', found", text + s2, l2)
                        : perr(&p, s2, "expected 's' or 't'", NULL, 0);
                goto done;
            }
            if (text[s2] == 's' ? s_id != 0 : t_id != 0) {
                st = perr(&p, ts, text[s2] == 's' ? "second source" : "second sink", NULL, 0);
                goto done;
            }
            if (id == (text[s2] == 's' ? t_id : s_id)) {
                st = perr(&p, s1, "the source and the sink are the same node", NULL, 0);
                goto done;
            }
            if (text[s2] == 's') s_id = id; else t_id = id;
            if (token(&p, &i, end, &s1) != 0) {
                st = perr(&p, s1, "unexpected text after 'n ID s|t':", text + s1, end - s1);
                goto done;
            }
            break;
        }
        case 'a': {
            size_t s1, s2, s3, l1, l2, l3;
            long u, v;
            double cap;
            int r;
            if (N < 0) { st = perr(&p, ts, "arc line before the problem line", NULL, 0); goto done; }
            if (s_id == 0 || t_id == 0) {
                st = perr(&p, ts, s_id == 0 ? "arc line before the source line 'n ID s'"
                                            : "arc line before the sink line 'n ID t'", NULL, 0);
                goto done;
            }
            if (arcs_seen >= M) {
                st = perr(&p, ts, "more arc lines than the problem line declares", NULL, 0);
                goto done;
            }
            l1 = token(&p, &i, end, &s1);
            if (parse_long(text + s1, l1, 1, N, &u) != 0) {
                st = l1 ? perr(&p, s1, "arc tail not a node id in [1, N]:", text + s1, l1)
                        : perr(&p, s1, "expected 'a U V CAP'", NULL, 0);
                goto done;
            }
            l2 = token(&p, &i, end, &s2);
            if (parse_long(text + s2, l2, 1, N, &v) != 0) {
                st = l2 ? perr(&p, s2, "arc head not a node id in [1, N]:", text + s2, l2)
                        : perr(&p, s2, "expected the arc head", NULL, 0);
                goto done;
            }
            l3 = token(&p, &i, end, &s3);
            r = parse_cap(text + s3, l3, &cap);
            if (r != 0) {
                st = l3 == 0 ? perr(&p, s3, "expected the arc capacity", NULL, 0)
                   : r == -1 ? perr(&p, s3, "capacity is not a number:", text + s3, l3)
                   : r == -3 ? perr(&p, s3, "capacity longer than 511 characters:", text + s3, l3)
                             : perr(&p, s3, "capacity must be finite and >= 0, found", text + s3, l3);
                goto done;
            }
            if (token(&p, &i, end, &s1) != 0) {
                st = perr(&p, s1, "unexpected text after 'a U V CAP':", text + s1, end - s1);
                goto done;
            }
            arcs_seen++;
            if (u == v || v == s_id || u == t_id) break; /* irrelevant to the max-flow */
            if (u == s_id && v == t_id) {
                /* always cut: a constant of the flow */
                st = add_st_constant(g, cap);
                if (st != GCUT_OK) {
                    gcut__format(msg, sizeof msg, "%s:%ld:%ld: %s", name, p.line,
                                 (long)(s3 - p.pos) + 1, gcut_graph_errmsg(g));
                    goto done;
                }
                break;
            }
            if (u == s_id || v == t_id) {
                long k = u == s_id ? v : u;
                gcut_index node = (gcut_index)(k - 1 - (k > s_id) - (k > t_id));
                st = u == s_id ? gcut_graph_add_tweights(g, node, cap, 0)
                               : gcut_graph_add_tweights(g, node, 0, cap);
                if (st != GCUT_OK) {
                    gcut__format(msg, sizeof msg, "%s:%ld:%ld: %s", name, p.line,
                                 (long)(s3 - p.pos) + 1, gcut_graph_errmsg(g));
                    goto done;
                }
                break;
            }
            {
                gcut_index gu = (gcut_index)(u - 1 - (u > s_id) - (u > t_id));
                gcut_index gv = (gcut_index)(v - 1 - (v > s_id) - (v > t_id));
                if (pe.have && !pe.merged && pe.u == gv && pe.v == gu) {
                    pe.rev += cap;
                    pe.merged = 1;
                    pe.rline = p.line;
                    pe.rcol = (long)(s3 - p.pos) + 1;
                    break;
                }
                st = flush(g, &pe, &p);
                if (st != GCUT_OK) goto done;
                pe.have = 1; pe.merged = 0; pe.u = gu; pe.v = gv; pe.cap = cap; pe.rev = 0;
                pe.line = p.line;
                pe.col = (long)(s3 - p.pos) + 1;
            }
            break;
        }
        default:
            st = perr(&p, ts, "unknown line type", text + ts, tl);
            goto done;
        }
    next_line:
        p.pos = end < len ? end + 1 : len;
    }
    p.line++;
    p.pos = len;
    if (N < 0) { st = perr(&p, len, "no problem line 'p max N M'", NULL, 0); goto done; }
    if (s_id == 0) { st = perr(&p, len, "no source line 'n ID s'", NULL, 0); goto done; }
    if (t_id == 0) { st = perr(&p, len, "no sink line 'n ID t'", NULL, 0); goto done; }
    if (arcs_seen != M) {
        gcut__format(msg, sizeof msg, "%s:%ld:1: the problem line declares %ld arcs, found %ld",
                     name, p.line, M, arcs_seen);
        st = GCUT_EPARSE;
        goto done;
    }
    st = flush(g, &pe, &p);
    if (st != GCUT_OK) goto done;
    gcut__graph_shrink(g);
    /* The reader sees every arc before any solve: lay them out node-contiguously
     * now (both solvers are faster on that form, EIBFS works on it in place;
     * graph_internal.h).  Best effort: on failure (memory) the graph stays in
     * its linked form. */
    if (gcut__graph_to_csr(g) != GCUT_OK) g->errmsg[0] = '\0';
    g->dimacs_n = N;
    g->dimacs_s = s_id;
    g->dimacs_t = t_id;
done:
    if (st != GCUT_OK) {
        gcut_graph_free(g);
        if (errbuf != NULL && errbuf_len > 0) {
            size_t n = strlen(msg);
            if (n >= errbuf_len) n = errbuf_len - 1;
            memcpy(errbuf, msg, n);
            errbuf[n] = '\0';
        }
        return st;
    }
    if (errbuf != NULL && errbuf_len > 0) errbuf[0] = '\0';
    *out = g;
    return GCUT_OK;
}

gcut_status gcut_dimacs_read_file(gcut_graph **out, const char *path, const gcut_allocator *a,
                                  char *errbuf, size_t errbuf_len)
{
    FILE *f;
    char *buf = NULL, *nb;
    size_t len = 0, cap = 0, got;
    gcut_status st;
    gcut__mem mem;
    char msg[GCUT_ERRMSG_SIZE];

    if (out != NULL) *out = NULL;
    if (out == NULL || path == NULL) {
        gcut__format(msg, sizeof msg, "dimacs_read_file: NULL %s", out == NULL ? "out" : "path");
        st = GCUT_EINVAL;
        goto fail;
    }
    gcut__mem_init(&mem, a);
    f = fopen(path, "rb");
    if (f == NULL) {
        gcut__format(msg, sizeof msg, "%s: cannot open: %s", path, strerror(errno));
        st = GCUT_EIO;
        goto fail;
    }
    for (;;) {
        if (len == cap) {
            size_t nc = cap ? cap + cap / 2 : 65536;
            if (nc < cap) { nb = NULL; } else nb = (char *)gcut__realloc(&mem, buf, cap, nc);
            if (nb == NULL) {
                fclose(f);
                gcut__free(&mem, buf, cap);
                gcut__format(msg, sizeof msg, "%s: out of memory reading the file", path);
                st = GCUT_ENOMEM;
                goto fail;
            }
            buf = nb;
            cap = nc;
        }
        got = fread(buf + len, 1, cap - len, f);
        len += got;
        if (got == 0) break;
    }
    if (ferror(f)) {
        fclose(f);
        gcut__free(&mem, buf, cap);
        gcut__format(msg, sizeof msg, "%s: read error: %s", path, strerror(errno));
        st = GCUT_EIO;
        goto fail;
    }
    fclose(f);
    st = gcut_dimacs_parse(out, buf, len, path, a, errbuf, errbuf_len);
    gcut__free(&mem, buf, cap);
    return st;
fail:
    if (errbuf != NULL && errbuf_len > 0) {
        size_t n = strlen(msg);
        if (n >= errbuf_len) n = errbuf_len - 1;
        memcpy(errbuf, msg, n);
        errbuf[n] = '\0';
    }
    return st;
}

gcut_index gcut_dimacs_graph_node(const gcut_graph *g, long id)
{
    if (g == NULL || g->dimacs_n == 0 || id < 1 || id > g->dimacs_n || id == g->dimacs_s ||
        id == g->dimacs_t)
        return -1;
    return (gcut_index)(id - 1 - (id > g->dimacs_s) - (id > g->dimacs_t));
}

gcut_status gcut_dimacs_write_cut(const gcut_graph *g, const char *path)
{
    gcut_graph *gm = (gcut_graph *)g;
    FILE *f;
    long k;
    int bad = 0, err = 0;
    size_t plen;
    char *tmp;
    if (g == NULL) return GCUT_EINVAL;
    if (path == NULL) return gcut__fail(gm->errmsg, GCUT_EINVAL, "dimacs_write_cut: NULL path");
    if (g->dimacs_n == 0)
        return gcut__fail(gm->errmsg, GCUT_EMISUSE,
                          "dimacs_write_cut: the graph was not read from DIMACS");
    if (g->cut_stale)
        return gcut__fail(gm->errmsg, GCUT_EMISUSE,
                          "dimacs_write_cut: the last maxflow failed (infinite path): no cut until "
                          "a maxflow succeeds");
    if (!g->ever_solved)
        return gcut__fail(gm->errmsg, GCUT_EMISUSE, "dimacs_write_cut: no maxflow has run");
    if (g->n_nodes != g->dimacs_n - 2)
        return gcut__fail(gm->errmsg, GCUT_EMISUSE,
                          "dimacs_write_cut: nodes were added after reading (%ld, file has %ld)",
                          (long)g->n_nodes, g->dimacs_n - 2);
    /* the whole file or none: written to PATH.partial, renamed over PATH at the
     * end (an existing PATH stays as it was when anything fails) */
    plen = strlen(path);
    tmp = (char *)gcut__alloc(&gm->mem, plen + sizeof ".partial");
    if (tmp == NULL)
        return gcut__fail(gm->errmsg, GCUT_ENOMEM, "dimacs_write_cut: out of memory");
    memcpy(tmp, path, plen);
    memcpy(tmp + plen, ".partial", sizeof ".partial");
    f = fopen(tmp, "w");
    if (f == NULL) {
        err = errno;
        gcut__free(&gm->mem, tmp, plen + sizeof ".partial");
        return gcut__fail(gm->errmsg, GCUT_EIO, "dimacs_write_cut: %s: cannot open: %s", path,
                          strerror(err));
    }
    for (k = 1; k <= g->dimacs_n && !bad; k++) {
        int side;
        if (k == g->dimacs_s) side = 0;
        else if (k == g->dimacs_t) side = 1;
        else side = gcut_graph_segment(g, gcut_dimacs_graph_node(g, k)) == GCUT_SINK;
        if (fprintf(f, "n %ld %d\n", k, side) < 0) { bad = 1; err = errno; }
    }
    if (fclose(f) != 0 && !bad) { bad = 1; err = errno; }
    if (!bad && rename(tmp, path) != 0) { bad = 2; err = errno; }
    if (bad) remove(tmp);
    gcut__free(&gm->mem, tmp, plen + sizeof ".partial");
    if (bad)
        return gcut__fail(gm->errmsg, GCUT_EIO, "dimacs_write_cut: %s: %s: %s", path,
                          bad == 2 ? "cannot rename the written file onto it" : "write error",
                          err ? strerror(err) : "unknown error");
    return GCUT_OK;
}
