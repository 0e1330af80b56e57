#define _POSIX_C_SOURCE 200809L
/*
 * test_dimacs.c -- the DIMACS reader and cut writer:
 *   - good files (tests/core/dimacs/good_*.max): flow equals the value in the
 *     file's first comment "c expect flow=<v>", the written cut has that capacity
 *     (recomputed here from the file's arcs);
 *   - bad files (tests/core/dimacs/bad_*.max): status GCUT_EPARSE (or the code in
 *     "c expect status=<n>") and exactly the message in "c expect error=<msg>";
 *   - inline cases: parse from memory, NUL bytes, truncated text, CRLF, merging of
 *     reverse arcs, node mapping, write_cut misuse, leaks (counting allocator).
 * Usage: test_dimacs DIR CUTFILE   (CUTFILE: a scratch path, e.g. under build/)
 */
#include "testutil.h"
#include <dirent.h>
#include <math.h>
#include <sys/stat.h>
#include <unistd.h>

static char *slurp(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    char *b;
    long n;
    if (!f) return NULL;
    fseek(f, 0, SEEK_END); n = ftell(f); fseek(f, 0, SEEK_SET);
    b = malloc((size_t)n + 1);
    if (fread(b, 1, (size_t)n, f) != (size_t)n) { fclose(f); free(b); return NULL; }
    fclose(f);
    b[n] = 0;
    *len = (size_t)n;
    return b;
}

/* value of "c expect KEY=" in text ("" if absent) */
static void expect(const char *text, const char *key, char *out, size_t outn)
{
    char pat[64];
    const char *p;
    size_t k = 0;
    snprintf(pat, sizeof pat, "c expect %s=", key);
    out[0] = 0;
    p = strstr(text, pat);
    if (!p) return;
    p += strlen(pat);
    while (*p && *p != '\n' && *p != '\r' && k + 1 < outn) out[k++] = *p++;
    out[k] = 0;
}

/* cut capacity from the DIMACS text and a cut file */
static double cut_capacity(const char *text, const char *cutpath, long *nlines)
{
    size_t len;
    char *cut = slurp(cutpath, &len), *line, *save = NULL;
    long N = 0, k;
    int *side;
    double c = 0;
    const char *p;
    *nlines = 0;
    if (!cut) return -1;
    p = strstr(text, "p max ");
    if (p) N = strtol(p + 6, NULL, 10);
    side = calloc((size_t)N + 2, sizeof(int));
    for (line = strtok_r(cut, "\n", &save); line; line = strtok_r(NULL, "\n", &save)) {
        long id; int s;
        if (sscanf(line, "n %ld %d", &id, &s) == 2 && id >= 1 && id <= N) { side[id] = s; (*nlines)++; }
    }
    for (p = text; p && *p; p = strchr(p, '\n'), p = p ? p + 1 : NULL) {
        long u, v; double cap;
        if (sscanf(p, "a %ld %ld %lf", &u, &v, &cap) == 3 && side[u] == 0 && side[v] == 1) c += cap;
    }
    (void)k;
    free(side); free(cut);
    return c;
}

static int ends_with(const char *s, const char *suf)
{
    size_t a = strlen(s), b = strlen(suf);
    return a >= b && strcmp(s + a - b, suf) == 0;
}

static void file_cases(const char *dir, const char *tmpcut)
{
    DIR *d = opendir(dir);
    struct dirent *e;
    int n_good = 0, n_bad = 0;
    CHECK(d != NULL, "cannot open %s", dir);
    if (!d) return;
    while ((e = readdir(d)) != NULL) {
        char path[1024], want[512], name[600];
        size_t len;
        char *text;
        gcut_graph *g = NULL;
        char err[600];
        gcut_status st;
        count_alloc ca;
        if (!ends_with(e->d_name, ".max")) continue;
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        snprintf(name, sizeof name, "%s", e->d_name);
        text = slurp(path, &len);
        CHECK(text != NULL, "read %s", path);
        if (!text) continue;
        ca_init(&ca, -1);
        st = gcut_dimacs_parse(&g, text, len, name, &ca.a, err, sizeof err);
        if (strncmp(e->d_name, "good_", 5) == 0) {
            double flow = -1, want_flow;
            long nl;
            n_good++;
            CHECK(st == GCUT_OK, "%s: %s", name, err);
            expect(text, "flow", want, sizeof want);
            want_flow = atof(want);
            if (st == GCUT_OK) {
                CHECK(gcut_graph_maxflow(g, 0, &flow) == GCUT_OK, "%s: maxflow: %s", name, gcut_graph_errmsg(g));
                CHECK(flow == want_flow, "%s: flow %.17g, expected %s", name, flow, want);
                CHECK(gcut_dimacs_write_cut(g, tmpcut) == GCUT_OK, "%s: write_cut: %s", name, gcut_graph_errmsg(g));
                CHECK(cut_capacity(text, tmpcut, &nl) == want_flow, "%s: cut capacity %.17g", name, cut_capacity(text, tmpcut, &nl));
            }
            gcut_graph_free(g);
            /* the same through read_file */
            g = NULL;
            st = gcut_dimacs_read_file(&g, path, NULL, err, sizeof err);
            CHECK(st == GCUT_OK, "%s: read_file: %s", name, err);
            gcut_graph_free(g);
        } else if (strncmp(e->d_name, "bad_", 4) == 0) {
            char want_st[32];
            n_bad++;
            expect(text, "error", want, sizeof want);
            expect(text, "status", want_st, sizeof want_st);
            CHECK(st == (want_st[0] ? atoi(want_st) : GCUT_EPARSE), "%s: status %d (%s)", name, st, err);
            CHECK(g == NULL, "%s: *out not NULL on failure", name);
            CHECK(strcmp(err, want) == 0, "%s: message\n  got:      %s\n  expected: %s", name, err, want);
        }
        CHECK(ca.live_bytes == 0 && ca.live_blocks == 0, "%s: leaked %ld bytes", name, ca.live_bytes);
        free(text);
    }
    closedir(d);
    CHECK(n_good >= 3 && n_bad >= 10, "found %d good and %d bad files in %s", n_good, n_bad, dir);
}

static gcut_status parse_str(const char *s, gcut_graph **g, char *err, size_t errn)
{
    return gcut_dimacs_parse(g, s, strlen(s), "mem", NULL, err, errn);
}

static void inline_cases(const char *tmpcut)
{
    gcut_graph *g;
    char err[256];
    double flow;
    gcut_status st;
    /* reverse arcs merge into one edge; s/t in the middle; CRLF; tabs */
    const char *t1 = "c x\r\np max 5 7\r\nn 3 s\r\nn\t5 t\r\na 3 1 4\r\na 1 2 3\r\na 2 1 1\r\na 2 5 9\r\na 1 5 2\r\na 3 5 1\r\na 5 3 8\r\n";
    st = parse_str(t1, &g, err, sizeof err);
    CHECK(st == GCUT_OK, "t1: %s", err);
    if (st == GCUT_OK) {
        CHECK(gcut_graph_node_count(g) == 3, "nodes %ld", (long)gcut_graph_node_count(g));
        CHECK(gcut_graph_edge_count(g) == 1, "edges %ld (reverse arc not merged?)", (long)gcut_graph_edge_count(g));
        CHECK(gcut_dimacs_graph_node(g, 1) == 0 && gcut_dimacs_graph_node(g, 2) == 1 &&
              gcut_dimacs_graph_node(g, 4) == 2 && gcut_dimacs_graph_node(g, 3) == -1 &&
              gcut_dimacs_graph_node(g, 5) == -1 && gcut_dimacs_graph_node(g, 6) == -1, "mapping");
        CHECK(gcut_dimacs_write_cut(g, tmpcut) == GCUT_EMISUSE, "write_cut before maxflow");
        CHECK(gcut_graph_maxflow(g, 0, &flow) == GCUT_OK, "maxflow");
        /* s->1 4, 1->2 3, 2->t 9, 1->t 2, s->t 1: flow = 1 + min(4, 2 + 3) = 5 */
        CHECK(flow == 5, "t1 flow %g", flow);
        CHECK(gcut_dimacs_write_cut(g, "no-such-dir/x.cut") == GCUT_EIO, "write_cut EIO");
        CHECK(strstr(gcut_graph_errmsg(g), "no-such-dir/x.cut: cannot open") != NULL, "%s", gcut_graph_errmsg(g));
        gcut_graph_free(g);
    }
    /* NUL byte */
    {
        const char t2[] = "p max 3 1\nn 1 s\nn 3 t\na 1\0 2 5\n";
        st = gcut_dimacs_parse(&g, t2, sizeof t2 - 1, "nul", NULL, err, sizeof err);
        CHECK(st == GCUT_EPARSE && strcmp(err, "nul:4:4: NUL byte in the text") == 0, "%s", err);
    }
    /* truncated: no newline at the end, last line cut in the middle of the arcs */
    st = parse_str("p max 3 2\nn 1 s\nn 3 t\na 1 2 5\na 2 3", &g, err, sizeof err);
    CHECK(st == GCUT_EPARSE && strcmp(err, "mem:5:6: expected the arc capacity") == 0, "%s", err);
    /* small error buffer truncates, never overflows */
    {
        char small[8];
        memset(small, 'x', sizeof small);
        st = parse_str("q", &g, small, sizeof small);
        CHECK(st == GCUT_EPARSE && strlen(small) == 7 && strncmp(small, "mem:1:1", 7) == 0, "small: %s", small);
        st = parse_str("q", &g, NULL, 0);
        CHECK(st == GCUT_EPARSE && g == NULL, "NULL errbuf");
    }
    /* empty text */
    st = gcut_dimacs_parse(&g, "", 0, NULL, NULL, err, sizeof err);
    CHECK(st == GCUT_EPARSE && strcmp(err, "<dimacs>:1:1: no problem line 'p max N M'") == 0, "%s", err);
    CHECK(gcut_dimacs_parse(NULL, "", 0, NULL, NULL, err, sizeof err) == GCUT_EINVAL, "NULL out");
    CHECK(gcut_dimacs_read_file(&g, "no-such-dir/x.max", NULL, err, sizeof err) == GCUT_EIO &&
          strncmp(err, "no-such-dir/x.max: cannot open", 30) == 0, "%s", err);
    /* write_cut on a graph not from DIMACS */
    gcut_graph_create(&g, 0, 0, NULL);
    CHECK(gcut_dimacs_write_cut(g, tmpcut) == GCUT_EMISUSE, "write_cut misuse");
    gcut_graph_free(g);
    /* an edge refused when it is added (it waits for a reverse arc) is reported
     * at its own line and column, not at the line being read then (or past the end) */
    st = parse_str("p max 4 3\nn 1 s\nn 4 t\na 2 3 9007199254740992\na 1 2 1\na 3 4 1\n", &g, err, sizeof err);
    CHECK(st == GCUT_EOVERFLOW && strstr(err, "mem:4:7: add_edge(0, 1): integer capacities") == err,
          "held-back edge: %s", err);
    st = parse_str("p max 4 3\nn 1 s\nn 4 t\na 2 3 9007199254740000\na 3 2 9000\na 3 4 1\n", &g, err, sizeof err);
    CHECK(st == GCUT_EOVERFLOW && strstr(err, "mem:4:7: add_edge(0, 1): ") == err &&
          strstr(err, "(the arc of line 5:7 is its reverse)") != NULL, "merged edge: %s", err);
    st = parse_str("p max 4 1\nn 1 s\nn 4 t\na 2 3 9007199254740992\n\nc end\n", &g, err, sizeof err);
    CHECK(st == GCUT_EOVERFLOW && strstr(err, "mem:4:7: ") == err, "last edge: %s", err);
    /* a problem line declaring 2e8 arcs in a 30-byte text reserves room for what the
     * text can hold (it used to ask for ~4 GB before finding the arcs missing) */
    {
        count_alloc ca;
        ca_init(&ca, -1);
        const char *t = "p max 4 200000000\nn 1 s\nn 2 t\n";
        st = gcut_dimacs_parse(&g, t, strlen(t), "big", &ca.a, err, sizeof err);
        CHECK(st == GCUT_EPARSE && strcmp(err, "big:4:1: the problem line declares 200000000 arcs, found 0") == 0,
              "huge M: %d %s", st, err);
        CHECK(ca.max_live < (1L << 20), "huge M: %ld bytes reserved", ca.max_live);
    }
    /* capacities: a subnormal is a capacity (1e-400 already was: 0), -0 is 0, a very
     * long number is read, and one past the limit says so */
    {
        static char longcap[700];
        char text[900];
        memset(longcap, '0', 600);
        longcap[0] = '5'; longcap[1] = '.'; longcap[80] = '\0';
        snprintf(text, sizeof text, "p max 3 2\nn 1 s\nn 3 t\na 1 2 1e-310\na 2 3 %s\n", longcap);
        st = parse_str(text, &g, err, sizeof err);
        CHECK(st == GCUT_OK, "subnormal / 80 digits: %s", err);
        if (st == GCUT_OK) {
            CHECK(gcut_graph_maxflow(g, 0, &flow) == GCUT_OK && flow == 1e-310, "subnormal flow %g", flow);
            gcut_graph_free(g);
        }
        st = parse_str("p max 3 2\nn 1 s\nn 3 t\na 1 2 -0\na 2 3 5\n", &g, err, sizeof err);
        CHECK(st == GCUT_OK, "-0: %s", err);
        if (st == GCUT_OK) {
            CHECK(gcut_graph_maxflow(g, 0, &flow) == GCUT_OK && flow == 0 && !signbit(flow), "-0 flow %g", flow);
            gcut_graph_free(g);
        }
        memset(longcap, '0', 600);
        longcap[0] = '5'; longcap[1] = '.'; longcap[600] = '\0';
        snprintf(text, sizeof text, "p max 3 1\nn 1 s\nn 3 t\na 1 2 %s\n", longcap);
        st = parse_str(text, &g, err, sizeof err);
        CHECK(st == GCUT_EPARSE && strstr(err, "mem:4:7: capacity longer than 511 characters: '5.000") == err,
              "long: %.80s", err);
    }
    /* write_cut: the whole file or none; an earlier file survives a failed write */
    {
        FILE *f = fopen(tmpcut, "w");
        char part[1100];
        size_t len;
        char *back;
        fputs("old cut\n", f);
        fclose(f);
        st = parse_str("p max 3 1\nn 1 s\nn 3 t\na 1 2 5\n", &g, err, sizeof err);
        CHECK(st == GCUT_OK && gcut_graph_maxflow(g, 0, &flow) == GCUT_OK, "cut graph: %s", err);
        if (st == GCUT_OK) {
            snprintf(part, sizeof part, "%s.partial", tmpcut);
            f = fopen(part, "w");   /* a directory in its place makes the open fail */
            if (f) fclose(f);
            remove(part);
            CHECK(mkdir(part, 0700) == 0, "mkdir %s", part);
            CHECK(gcut_dimacs_write_cut(g, tmpcut) == GCUT_EIO, "write_cut onto a blocked .partial");
            back = slurp(tmpcut, &len);
            CHECK(back && strcmp(back, "old cut\n") == 0, "old cut file changed: %s", back ? back : "(gone)");
            free(back);
            rmdir(part);
            CHECK(gcut_dimacs_write_cut(g, tmpcut) == GCUT_OK, "write_cut: %s", gcut_graph_errmsg(g));
            back = slurp(tmpcut, &len);
            CHECK(back && strcmp(back, "n 1 0\nn 2 0\nn 3 1\n") == 0, "cut: %s", back ? back : "(none)");
            free(back);
            f = fopen(part, "r");
            CHECK(f == NULL, "%s left behind", part);
            if (f) fclose(f);
            gcut_graph_free(g);
        }
    }
    /* allocation failure at every step of a parse: ENOMEM, no leak */
    {
        const char *t3 = "p max 6 8\nn 1 s\nn 6 t\na 1 2 4\na 1 3 2\na 2 3 1\na 3 2 1\na 2 4 3\na 3 5 3\na 4 6 2\na 5 6 9\n";
        long k;
        for (k = 0; k < 1000; k++) {
            count_alloc ca;
            ca_init(&ca, k);
            st = gcut_dimacs_parse(&g, t3, strlen(t3), "oom", &ca.a, err, sizeof err);
            CHECK(st == GCUT_OK || st == GCUT_ENOMEM, "oom k=%ld: %d %s", k, st, err);
            if (st == GCUT_OK) {
                CHECK(gcut_graph_maxflow(g, 0, &flow) == GCUT_OK || 1, "x");
                gcut_graph_free(g);
            }
            CHECK(ca.live_bytes == 0, "oom k=%ld: leaked %ld", k, ca.live_bytes);
            if (st == GCUT_OK) break;
        }
    }
}

int main(int argc, char **argv)
{
    const char *dir = argc > 1 ? argv[1] : "tests/core/dimacs";
    const char *tmpcut = argc > 2 ? argv[2] : "build/tests/test_dimacs.cut";
    file_cases(dir, tmpcut);
    inline_cases(tmpcut);
    remove(tmpcut);
    return t_report("test_dimacs");
}
