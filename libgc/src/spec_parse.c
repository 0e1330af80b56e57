/*
 * spec_parse.c -- lexer and recursive-descent parser of the .gce language
 * (grammar: docs/dsl.md).  Every error is reported as file:line:col with the
 * limits of gcut_spec.h enforced; nothing here allocates outside s's arena.
 */
#include <stdlib.h>
#include <string.h>
#include "spec_internal.h"

/* ---- errors ------------------------------------------------------------------ */
gcut_status gcut__spec_err(gcut_spec *s, gcut_status code, int line, int col,
                           const char *fmt, ...)
{
    va_list ap;
    char msg[GCUT_ERRMSG_SIZE];
    va_start(ap, fmt);
    gcut__vformat(msg, sizeof msg, fmt, ap);
    va_end(ap);
    s->diag.line = line;
    s->diag.col = col;
    gcut__format(s->diag.source, sizeof s->diag.source, "%s", s->source);
    gcut__format(s->diag.msg, sizeof s->diag.msg, "%s", msg);
    if (line > 0)
        gcut__format(s->errmsg, sizeof s->errmsg, "%s:%d:%d: %s", s->source, line, col, msg);
    else
        gcut__format(s->errmsg, sizeof s->errmsg, "%s: %s", s->source, msg);
    return code;
}

/* ---- arena --------------------------------------------------------------------- */
void *gcut__spec_arena(gcut_spec *s, size_t n)
{
    sp_block *b = s->arena;
    n = (n + 7) & ~(size_t)7;
    if (b == NULL || b->size - b->used < n) {
        size_t sz = n + sizeof(sp_block) + 8 > 16384 ? n + sizeof(sp_block) + 8 : 16384;
        b = (sp_block *)gcut__alloc(&s->mem, sz);
        if (b == NULL) return NULL;
        b->size = sz;
        b->used = (sizeof(sp_block) + 7) & ~(size_t)7;
        b->next = s->arena;
        s->arena = b;
    }
    b->used += n;
    return (char *)b + b->used - n;
}

static char *arena_str(gcut_spec *s, const char *p, size_t n)
{
    char *r = (char *)gcut__spec_arena(s, n + 1);
    if (r == NULL) return NULL;
    memcpy(r, p, n);
    r[n] = '\0';
    return r;
}

/* ---- built-in functions ----------------------------------------------------- */
static const struct { const char *name; int lo, hi; } builtins[] = {
    {"abs", 1, 1}, {"sq", 1, 1}, {"sqrt", 1, 1}, {"exp", 1, 1}, {"log", 1, 1},
    {"floor", 1, 1}, {"ceil", 1, 1}, {"round", 1, 1},
    {"min", 2, 16}, {"max", 2, 16}, {"clamp", 3, 3}, {"trunc", 2, 2}, {"if", 3, 3},
    {"absdiff", 2, 2}, {"sqdiff", 2, 2},
    {"mean", 1, 1}, {"sum", 1, 1}, {"maxc", 1, 1}, {"minc", 1, 1},
    {"bt", 3, 4}, {"bilinear", 3, 3}, {"avg", 1, 1}, {"hist", 3, 3},
    {NULL, 0, 0}
};

int gcut__spec_builtin(const char *name, int *lo, int *hi)
{
    int i;
    for (i = 0; builtins[i].name != NULL; i++)
        if (strcmp(builtins[i].name, name) == 0) {
            if (lo) *lo = builtins[i].lo;
            if (hi) *hi = builtins[i].hi;
            return i + 1;
        }
    return 0;
}

/* ---- lexer ------------------------------------------------------------------------ */
#define T_EOF  0
#define T_NL   1
#define T_NAME 2
#define T_NUM  3
#define T_STR  4
#define T_OP   5

typedef struct tok {
    int kind, op, line, col;
    size_t pos, len;   /* text span (strings: without quotes) */
    double num;
    char text[GCUT_SPEC_MAX_TOKEN + 1]; /* names and strings, NUL-terminated */
} tok;

typedef struct parser {
    gcut_spec *s;
    const char *src;
    size_t len, pos;
    int line, col, depth, brackets, err;
    gcut_status code;
    tok t;     /* current token */
} parser;

static int perr(parser *P, int line, int col, gcut_status code, const char *fmt, const char *a)
{
    if (P->err) return -1;
    P->err = 1;
    P->code = gcut__spec_err(P->s, code, line, col, fmt, a, a);
    return -1;
}

static void advance(parser *P)
{
    if (P->src[P->pos] == '\n') { P->line++; P->col = 1; } else P->col++;
    P->pos++;
}

static int is_name0(int c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; }
static int is_digit(int c) { return c >= '0' && c <= '9'; }

/* Read the next token into P->t; returns -1 on error. */
static int next(parser *P)
{
    tok *t = &P->t;
    int c;
    if (P->err) return -1;
    for (;;) {
        if (P->pos >= P->len) break;
        c = (unsigned char)P->src[P->pos];
        if (c == ' ' || c == '\t' || c == '\r') { advance(P); continue; }
        if (c == '#') {
            while (P->pos < P->len && P->src[P->pos] != '\n') advance(P);
            continue;
        }
        if (c == '\\' && P->pos + 1 < P->len && P->src[P->pos + 1] == '\n') {
            advance(P); advance(P); continue;   /* line continuation */
        }
        if (c == '\n' && P->brackets > 0) { advance(P); continue; }
        break;
    }
    t->line = P->line; t->col = P->col; t->pos = P->pos; t->len = 0; t->text[0] = '\0';
    t->op = 0;
    if (P->pos >= P->len) { t->kind = T_EOF; return 0; }
    c = (unsigned char)P->src[P->pos];
    if (c == '\n') { t->kind = T_NL; advance(P); t->len = 1; return 0; }
    if (is_name0(c)) {
        size_t st = P->pos;
        while (P->pos < P->len && (is_name0((unsigned char)P->src[P->pos]) ||
                                   is_digit((unsigned char)P->src[P->pos]))) {
            advance(P);
            if (P->pos - st > GCUT_SPEC_MAX_NAME)
                return perr(P, t->line, t->col, GCUT_ELIMIT,
                            "name too long (limit is 63 bytes)%s", "");
        }
        t->kind = T_NAME; t->len = P->pos - st;
        memcpy(t->text, P->src + st, t->len); t->text[t->len] = '\0';
        return 0;
    }
    if (is_digit(c) || (c == '.' && P->pos + 1 < P->len && is_digit((unsigned char)P->src[P->pos + 1]))) {
        size_t st = P->pos;
        int r;
        while (P->pos < P->len && is_digit((unsigned char)P->src[P->pos])) advance(P);
        if (P->pos < P->len && P->src[P->pos] == '.' &&
            !(P->pos + 1 < P->len && P->src[P->pos + 1] == '.')) {
            advance(P);
            while (P->pos < P->len && is_digit((unsigned char)P->src[P->pos])) advance(P);
        }
        if (P->pos < P->len && (P->src[P->pos] == 'e' || P->src[P->pos] == 'E')) {
            size_t save = P->pos; int sl = P->line, sc = P->col;
            advance(P);
            if (P->pos < P->len && (P->src[P->pos] == '+' || P->src[P->pos] == '-')) advance(P);
            if (P->pos < P->len && is_digit((unsigned char)P->src[P->pos])) {
                while (P->pos < P->len && is_digit((unsigned char)P->src[P->pos])) advance(P);
            } else { P->pos = save; P->line = sl; P->col = sc; }
        }
        t->len = P->pos - st;
        if (t->len > GCUT_SPEC_MAX_TOKEN)
            return perr(P, t->line, t->col, GCUT_ELIMIT, "number too long (limit is 256 bytes)%s", "");
        if (P->pos < P->len && (is_name0((unsigned char)P->src[P->pos]) ||
                                is_digit((unsigned char)P->src[P->pos])))
            return perr(P, t->line, t->col, GCUT_EPARSE, "malformed number%s", "");
        memcpy(t->text, P->src + st, t->len); t->text[t->len] = '\0';
        r = gcut__parse_decimal(t->text, t->len, &t->num);
        if (r == -1)
            return perr(P, t->line, t->col, GCUT_EPARSE, "malformed number%s", "");
        if (r != 0 || !(t->num <= 1e300))
            return perr(P, t->line, t->col, GCUT_ERANGE, "number out of range '%s'", t->text);
        t->kind = T_NUM;
        return 0;
    }
    if (c == '"') {
        size_t n = 0;
        advance(P);
        t->pos = P->pos;
        for (;;) {
            if (P->pos >= P->len || P->src[P->pos] == '\n')
                return perr(P, t->line, t->col, GCUT_EPARSE, "unfinished string%s", "");
            c = (unsigned char)P->src[P->pos];
            if (c == '"') { advance(P); break; }
            if (c == '\\' && P->pos + 1 < P->len &&
                (P->src[P->pos + 1] == '"' || P->src[P->pos + 1] == '\\')) {
                advance(P);
                c = (unsigned char)P->src[P->pos];
            }
            if (c < 32 && c != '\t')
                return perr(P, P->line, P->col, GCUT_EPARSE, "control character in string%s", "");
            if (n >= GCUT_SPEC_MAX_TOKEN)
                return perr(P, t->line, t->col, GCUT_ELIMIT, "string too long (limit is 256 bytes)%s", "");
            t->text[n++] = (char)c;
            advance(P);
        }
        t->text[n] = '\0'; t->len = n; t->kind = T_STR;
        return 0;
    }
    {
        int c2 = P->pos + 1 < P->len ? (unsigned char)P->src[P->pos + 1] : 0;
        int op = 0, two = 1;
        if (c == '=' && c2 == '=') op = OP_EQ;
        else if (c == '!' && c2 == '=') op = OP_NE;
        else if (c == '<' && c2 == '=') op = OP_LE;
        else if (c == '>' && c2 == '=') op = OP_GE;
        else if (c == '&' && c2 == '&') op = OP_AND;
        else if (c == '|' && c2 == '|') op = OP_OR;
        else if (c == '.' && c2 == '.') op = OP_DOTDOT;
        else {
            two = 0;
            if (strchr("()[],:=+-*/%^<>!", c) != NULL && c != 0) op = c;
        }
        if (op == 0) {
            char buf[32];
            if (c >= 33 && c < 127) gcut__format(buf, sizeof buf, "character '%c'", c);
            else gcut__format(buf, sizeof buf, "byte %d (not ASCII text)", (int)(unsigned char)c);
            return perr(P, t->line, t->col, GCUT_EPARSE, "unexpected %s", buf);
        }
        advance(P);
        if (two) advance(P);
        t->kind = T_OP; t->op = op; t->len = two ? 2 : 1;
        if (op == '(' || op == '[') P->brackets++;
        if ((op == ')' || op == ']') && P->brackets > 0) P->brackets--;
        return 0;
    }
}

static const char *tok_desc(const tok *t, char *buf, size_t n)
{
    switch (t->kind) {
    case T_EOF: return "end of file";
    case T_NL: return "end of line";
    case T_NAME: gcut__format(buf, n, "'%s'", t->text); return buf;
    case T_NUM: gcut__format(buf, n, "'%s'", t->text); return buf;
    case T_STR: return "string";
    default:
        if (t->op < 256) gcut__format(buf, n, "'%c'", t->op);
        else gcut__format(buf, n, "'%s'", t->op == OP_EQ ? "==" : t->op == OP_NE ? "!=" :
                          t->op == OP_LE ? "<=" : t->op == OP_GE ? ">=" : t->op == OP_AND ? "&&" :
                          t->op == OP_OR ? "||" : "..");
        return buf;
    }
}

static int expected(parser *P, const char *what)
{
    char b1[300], b2[80];
    if (P->err) return -1;
    gcut__format(b1, sizeof b1, "%s expected near %s", what, tok_desc(&P->t, b2, sizeof b2));
    return perr(P, P->t.line, P->t.col, GCUT_EPARSE, "%s", b1);
}

static int is_op(parser *P, int op) { return P->t.kind == T_OP && P->t.op == op; }
static int is_kw(parser *P, const char *kw) { return P->t.kind == T_NAME && strcmp(P->t.text, kw) == 0; }

static int expect_op(parser *P, int op, const char *what)
{
    if (!is_op(P, op)) return expected(P, what);
    return next(P);
}

/* ---- expressions ---------------------------------------------------------------- */
static gcut__sx *new_node(parser *P, int kind, int line, int col)
{
    gcut__sx *e;
    if (P->err) return NULL;
    if (P->s->n_nodes >= GCUT_SPEC_MAX_NODES) {
        perr(P, line, col, GCUT_ELIMIT, "too many expression nodes (limit is 8192)%s", "");
        return NULL;
    }
    e = (gcut__sx *)gcut__spec_arena(P->s, sizeof *e);
    if (e == NULL) { perr(P, line, col, GCUT_ENOMEM, "out of memory%s", ""); return NULL; }
    memset(e, 0, sizeof *e);
    e->kind = kind; e->line = line; e->col = col;
    P->s->n_nodes++;
    return e;
}

static gcut__sx *expr(parser *P);

static int enter(parser *P)
{
    if (++P->depth > GCUT_SPEC_MAX_DEPTH)
        return perr(P, P->t.line, P->t.col, GCUT_ELIMIT,
                    "expression nested too deeply (limit is 64)%s", "");
    return 0;
}

static gcut__sx *primary(parser *P)
{
    tok *t = &P->t;
    gcut__sx *e;
    int line = t->line, col = t->col;
    if (P->err) return NULL;
    if (t->kind == T_NUM) {
        e = new_node(P, SX_NUM, line, col);
        if (e == NULL) return NULL;
        e->num = t->num;
        next(P);
        return e;
    }
    if (is_op(P, '(')) {
        next(P);
        e = expr(P);
        if (e == NULL) return NULL;
        if (!is_op(P, ')')) {
            char b[64];
            gcut__format(b, sizeof b, "')' (to close '(' at line %d)", line);
            expected(P, b);
            return NULL;
        }
        next(P);
        return e;
    }
    if (t->kind == T_NAME) {
        char *nm = arena_str(P->s, t->text, t->len);
        if (nm == NULL) { perr(P, line, col, GCUT_ENOMEM, "out of memory%s", ""); return NULL; }
        next(P);
        if (P->err) return NULL;
        if (is_op(P, '(') || is_op(P, '[')) {
            int close = is_op(P, '(') ? ')' : ']';
            int lo = 0, hi = 0, n = 0;
            gcut__sx *args[16];
            if (close == ')') {
                if (!gcut__spec_builtin(nm, &lo, &hi)) {
                    perr(P, line, col, GCUT_EPARSE, "unknown function '%s'", nm);
                    return NULL;
                }
            } else { lo = 1; hi = 3; }
            next(P);
            if (!is_op(P, close)) {
                for (;;) {
                    gcut__sx *a;
                    if (n >= hi) {
                        char b[120];
                        gcut__format(b, sizeof b, "too many arguments to '%s' (at most %d)", nm, hi);
                        perr(P, P->t.line, P->t.col, GCUT_EPARSE, "%s", b);
                        return NULL;
                    }
                    a = expr(P);
                    if (a == NULL) return NULL;
                    args[n++] = a;
                    if (is_op(P, ',')) { next(P); continue; }
                    break;
                }
            }
            if (!is_op(P, close)) {
                char b[64];
                gcut__format(b, sizeof b, "'%c' (to close '%c' at line %d)", close,
                             close == ')' ? '(' : '[', line);
                expected(P, b);
                return NULL;
            }
            next(P);
            if (n < lo) {
                char b[120];
                gcut__format(b, sizeof b, "too few arguments to '%s' (at least %d)", nm, lo);
                perr(P, line, col, GCUT_EPARSE, "%s", b);
                return NULL;
            }
            if (close == ')' && (strcmp(nm, "min") == 0 || strcmp(nm, "max") == 0)) {
                /* fold n-ary min/max into a left-leaning chain */
                int i;
                gcut__sx *acc = args[0];
                for (i = 1; i < n; i++) {
                    e = new_node(P, SX_CALL, line, col);
                    if (e == NULL) return NULL;
                    e->name = nm; e->nkid = 2; e->kid[0] = acc; e->kid[1] = args[i];
                    acc = e;
                }
                return acc;
            }
            if (n > SX_MAXKID) { perr(P, line, col, GCUT_EPARSE, "too many arguments to '%s'", nm); return NULL; }
            e = new_node(P, close == ')' ? SX_CALL : SX_INDEX, line, col);
            if (e == NULL) return NULL;
            e->name = nm; e->nkid = n;
            memcpy(e->kid, args, (size_t)n * sizeof args[0]);
            return e;
        }
        e = new_node(P, SX_NAME, line, col);
        if (e == NULL) return NULL;
        e->name = nm;
        return e;
    }
    expected(P, "expression");
    return NULL;
}

static gcut__sx *unary(parser *P);

static gcut__sx *power(parser *P)
{
    gcut__sx *b = primary(P), *e, *x;
    int line, col;
    if (b == NULL) return NULL;
    if (!is_op(P, '^')) return b;
    line = P->t.line; col = P->t.col;
    next(P);
    if (enter(P)) return NULL;
    x = unary(P);
    P->depth--;
    if (x == NULL) return NULL;
    e = new_node(P, SX_BIN, line, col);
    if (e == NULL) return NULL;
    e->op = '^'; e->nkid = 2; e->kid[0] = b; e->kid[1] = x;
    return e;
}

static gcut__sx *unary(parser *P)
{
    if (is_op(P, '-') || is_op(P, '!') || is_op(P, '+')) {
        int op = P->t.op, line = P->t.line, col = P->t.col;
        gcut__sx *a, *e;
        next(P);
        if (enter(P)) return NULL;
        a = unary(P);
        P->depth--;
        if (a == NULL) return NULL;
        if (op == '+') return a;
        if (op == '-' && a->kind == SX_NUM) { a->num = -a->num; a->line = line; a->col = col; return a; }
        e = new_node(P, SX_UN, line, col);
        if (e == NULL) return NULL;
        e->op = op; e->nkid = 1; e->kid[0] = a;
        return e;
    }
    return power(P);
}

/* binary levels: 0 ||, 1 &&, 2 comparisons, 3 + -, 4 * / % */
static int binop_level(parser *P)
{
    if (P->t.kind != T_OP) return -1;
    switch (P->t.op) {
    case OP_OR: return 0;
    case OP_AND: return 1;
    case OP_EQ: case OP_NE: case '<': case '>': case OP_LE: case OP_GE: return 2;
    case '+': case '-': return 3;
    case '*': case '/': case '%': return 4;
    default: return -1;
    }
}

static gcut__sx *binary(parser *P, int level)
{
    gcut__sx *a, *b, *e;
    if (level > 4) return unary(P);
    if (enter(P)) return NULL;
    a = binary(P, level + 1);
    while (a != NULL && binop_level(P) == level) {
        int op = P->t.op, line = P->t.line, col = P->t.col;
        next(P);
        b = binary(P, level + 1);
        if (b == NULL) { a = NULL; break; }
        e = new_node(P, SX_BIN, line, col);
        if (e == NULL) { a = NULL; break; }
        e->op = op; e->nkid = 2; e->kid[0] = a; e->kid[1] = b;
        a = e;
        if (level == 2 && binop_level(P) == 2) {
            perr(P, P->t.line, P->t.col, GCUT_EPARSE,
                 "comparisons do not chain: use && between them%s", "");
            a = NULL;
        }
    }
    P->depth--;
    return a;
}

static gcut__sx *expr(parser *P)
{
    gcut__sx *e;
    if (P->err) return NULL;
    if (enter(P)) return NULL;
    e = binary(P, 0);
    P->depth--;
    return e;
}

/* ---- statements ------------------------------------------------------------------ */
static const char *reserved[] = {
    "x", "y", "z", "label", "a", "b", "p", "q", "dist", "inf", "pi", "true", "false", NULL
};

static int check_new_name(parser *P, const char *nm, int line, int col)
{
    gcut_spec *s = P->s;
    int i;
    for (i = 0; reserved[i] != NULL; i++)
        if (strcmp(reserved[i], nm) == 0)
            return perr(P, line, col, GCUT_EPARSE, "'%s' is a reserved name", nm);
    if (gcut__spec_builtin(nm, NULL, NULL))
        return perr(P, line, col, GCUT_EPARSE, "'%s' is the name of a built-in function", nm);
    for (i = 0; i < s->n_in; i++)
        if (strcmp(s->in[i].name, nm) == 0)
            return perr(P, line, col, GCUT_EPARSE, "'%s' is already declared (as an input)", nm);
    for (i = 0; i < s->n_par; i++)
        if (strcmp(s->par[i].name, nm) == 0)
            return perr(P, line, col, GCUT_EPARSE, "'%s' is already declared (as a parameter)", nm);
    for (i = 0; i < s->n_let; i++)
        if (strcmp(s->let[i].name, nm) == 0)
            return perr(P, line, col, GCUT_EPARSE, "'%s' is already declared (by let)", nm);
    return 0;
}

static char *take_name(parser *P, const char *what, int *line, int *col)
{
    char *nm;
    if (P->t.kind != T_NAME) { expected(P, what); return NULL; }
    *line = P->t.line; *col = P->t.col;
    nm = arena_str(P->s, P->t.text, P->t.len);
    if (nm == NULL) { perr(P, *line, *col, GCUT_ENOMEM, "out of memory%s", ""); return NULL; }
    next(P);
    return P->err ? NULL : nm;
}

static const char *opt_doc(parser *P)
{
    if (P->t.kind == T_STR) {
        char *d = arena_str(P->s, P->t.text, P->t.len);
        if (d == NULL) { perr(P, P->t.line, P->t.col, GCUT_ENOMEM, "out of memory%s", ""); return NULL; }
        next(P);
        return d;
    }
    return "";
}

static int st_input(parser *P)
{
    gcut_spec *s = P->s;
    sp_input *in;
    int line, col;
    char *nm = take_name(P, "input name", &line, &col);
    if (nm == NULL) return -1;
    if (check_new_name(P, nm, line, col)) return -1;
    if (s->n_in >= GCUT_SPEC_MAX_INPUTS)
        return perr(P, line, col, GCUT_ELIMIT, "too many inputs (limit is 16)%s", "");
    if (expect_op(P, ':', "':'")) return -1;
    in = &s->in[s->n_in];
    memset(in, 0, sizeof *in);
    in->name = nm; in->line = line; in->col = col;
    if (is_kw(P, "gray")) in->kind = GCUT_SPEC_IN_GRAY;
    else if (is_kw(P, "rgb")) in->kind = GCUT_SPEC_IN_RGB;
    else if (is_kw(P, "volume")) in->kind = GCUT_SPEC_IN_VOLUME;
    else if (is_kw(P, "seeds")) in->kind = GCUT_SPEC_IN_SEEDS;
    else if (is_kw(P, "cameras")) in->kind = GCUT_SPEC_IN_CAMERAS;
    else return expected(P, "input kind (gray, rgb, volume, seeds, cameras)");
    next(P);
    if (P->t.kind == T_NUM) {
        if (P->t.num != 8 && P->t.num != 16)
            return perr(P, P->t.line, P->t.col, GCUT_EPARSE, "bit depth must be 8 or 16%s", "");
        if (in->kind == GCUT_SPEC_IN_CAMERAS || in->kind == GCUT_SPEC_IN_SEEDS)
            return perr(P, P->t.line, P->t.col, GCUT_EPARSE, "a bit depth is not allowed here%s", "");
        in->bits = (int)P->t.num;
        next(P);
    }
    if (is_kw(P, "optional")) { in->optional = 1; next(P); }
    in->doc = opt_doc(P);
    if (in->doc == NULL) return -1;
    s->n_in++;
    return 0;
}

static int range_bound(const gcut__sx *e, double *v)
{
    int neg = 0;
    if (e->kind == SX_UN && e->op == '-') { neg = 1; e = e->kid[0]; }
    if (e->kind == SX_NUM) *v = e->num;
    else if (e->kind == SX_NAME && strcmp(e->name, "inf") == 0) *v = GCUT_INF;
    else return -1;
    if (neg) *v = -*v;
    return 0;
}

static int st_param(parser *P)
{
    gcut_spec *s = P->s;
    sp_param *pa;
    int line, col;
    size_t st;
    char *nm = take_name(P, "parameter name", &line, &col);
    if (nm == NULL) return -1;
    if (check_new_name(P, nm, line, col)) return -1;
    if (s->n_par >= GCUT_SPEC_MAX_PARAMS)
        return perr(P, line, col, GCUT_ELIMIT, "too many parameters (limit is 64)%s", "");
    pa = &s->par[s->n_par];
    memset(pa, 0, sizeof *pa);
    pa->name = nm; pa->line = line; pa->col = col; pa->choices = "";
    if (expect_op(P, ':', "':'")) return -1;
    if (is_kw(P, "int")) pa->type = GCUT_SPEC_P_INT;
    else if (is_kw(P, "real")) pa->type = GCUT_SPEC_P_REAL;
    else if (is_kw(P, "bool")) pa->type = GCUT_SPEC_P_BOOL;
    else if (is_kw(P, "choice")) pa->type = GCUT_SPEC_P_CHOICE;
    else return expected(P, "parameter type (int, real, bool, choice)");
    next(P);
    if (pa->type == GCUT_SPEC_P_CHOICE) {
        char buf[GCUT_SPEC_MAX_TOKEN + 1];
        size_t n = 0;
        int k = 0;
        if (expect_op(P, '(', "'('")) return -1;
        for (;;) {
            size_t l;
            if (P->t.kind != T_NAME) return expected(P, "choice name");
            l = strlen(P->t.text);
            if (n + l + 1 > GCUT_SPEC_MAX_TOKEN)
                return perr(P, P->t.line, P->t.col, GCUT_ELIMIT, "choice list too long (limit is 256 bytes)%s", "");
            if (n) buf[n++] = '|';
            memcpy(buf + n, P->t.text, l); n += l;
            k++;
            next(P);
            if (is_op(P, ',')) { next(P); continue; }
            break;
        }
        if (expect_op(P, ')', "')'")) return -1;
        buf[n] = '\0';
        pa->choices = arena_str(s, buf, n);
        if (pa->choices == NULL) return perr(P, line, col, GCUT_ENOMEM, "out of memory%s", "");
        pa->has_range = 1; pa->lo = 0; pa->hi = k - 1;
    }
    if (expect_op(P, '=', "'=' and a default value")) return -1;
    st = P->t.pos;
    if (pa->type == GCUT_SPEC_P_CHOICE) {
        /* default: one of the names */
        const char *c = pa->choices;
        int k = 0, found = -1;
        if (P->t.kind != T_NAME) return expected(P, "choice name");
        while (*c) {
            size_t l = strcspn(c, "|");
            if (l == strlen(P->t.text) && strncmp(c, P->t.text, l) == 0) found = k;
            c += l; if (*c == '|') c++;
            k++;
        }
        if (found < 0)
            return perr(P, P->t.line, P->t.col, GCUT_EPARSE, "'%s' is not one of the choices", P->t.text);
        pa->value = found;
        pa->deftext = arena_str(s, P->t.text, P->t.len);
        next(P);
    } else {
        size_t en;
        pa->def = expr(P);
        if (pa->def == NULL) return -1;
        en = P->t.pos;
        while (en > st && (P->src[en - 1] == ' ' || P->src[en - 1] == '\t')) en--;
        pa->deftext = arena_str(s, P->src + st, en > st ? en - st : 0);
        if (is_kw(P, "in")) {
            next(P);
            if (expect_op(P, '[', "'['")) return -1;
            {
                gcut__sx *lo = expr(P), *hi;
                if (lo == NULL) return -1;
                if (expect_op(P, ',', "','")) return -1;
                hi = expr(P);
                if (hi == NULL) return -1;
                if (expect_op(P, ']', "']'")) return -1;
                if (range_bound(lo, &pa->lo))
                    return perr(P, lo->line, lo->col, GCUT_EPARSE, "range bounds must be numbers or inf%s", "");
                if (range_bound(hi, &pa->hi))
                    return perr(P, hi->line, hi->col, GCUT_EPARSE, "range bounds must be numbers or inf%s", "");
                if (!(pa->lo <= pa->hi))
                    return perr(P, lo->line, lo->col, GCUT_EPARSE, "empty range%s", "");
                pa->has_range = 1;
            }
        }
        if (pa->type == GCUT_SPEC_P_BOOL) { pa->has_range = 1; pa->lo = 0; pa->hi = 1; }
    }
    if (pa->deftext == NULL) return perr(P, line, col, GCUT_ENOMEM, "out of memory%s", "");
    pa->doc = opt_doc(P);
    if (pa->doc == NULL) return -1;
    s->n_par++;
    return 0;
}

static int st_let(parser *P)
{
    gcut_spec *s = P->s;
    int line, col;
    char *nm = take_name(P, "name", &line, &col);
    if (nm == NULL) return -1;
    if (check_new_name(P, nm, line, col)) return -1;
    if (s->n_let >= GCUT_SPEC_MAX_LETS)
        return perr(P, line, col, GCUT_ELIMIT, "too many let definitions (limit is 128)%s", "");
    if (expect_op(P, '=', "'='")) return -1;
    s->let[s->n_let].name = nm;
    s->let[s->n_let].line = line;
    s->let[s->n_let].col = col;
    s->let[s->n_let].busy = 0;
    s->let[s->n_let].e = expr(P);
    if (s->let[s->n_let].e == NULL) return -1;
    s->n_let++;
    return 0;
}

static int once(parser *P, int already, const char *what, int line, int col)
{
    if (already) return perr(P, line, col, GCUT_EPARSE, "'%s' given twice", what);
    return 0;
}

static gcut__sx *eq_expr(parser *P)
{
    if (expect_op(P, '=', "'='")) return NULL;
    return expr(P);
}

static int statement(parser *P)
{
    gcut_spec *s = P->s;
    int line = P->t.line, col = P->t.col;
    char kw[GCUT_SPEC_MAX_NAME + 1];
    if (P->t.kind != T_NAME) return expected(P, "statement");
    memcpy(kw, P->t.text, P->t.len + 1);
    next(P);
    if (P->err) return -1;
    if (strcmp(kw, "input") == 0) return st_input(P);
    if (strcmp(kw, "param") == 0) return st_param(P);
    if (strcmp(kw, "let") == 0) return st_let(P);
    if (strcmp(kw, "description") == 0) {
        if (P->t.kind != T_STR) return expected(P, "string");
        if (once(P, s->desc != NULL, kw, line, col)) return -1;
        s->desc = opt_doc(P);
        return s->desc == NULL ? -1 : 0;
    }
    if (strcmp(kw, "labels") == 0) {
        if (once(P, s->lab_lo != NULL, kw, line, col)) return -1;
        s->lab_line = line; s->lab_col = col;
        s->lab_lo = expr(P);
        if (s->lab_lo == NULL) return -1;
        if (expect_op(P, OP_DOTDOT, "'..'")) return -1;
        s->lab_hi = expr(P);
        if (s->lab_hi == NULL) return -1;
        if (is_kw(P, "step")) {
            next(P);
            s->lab_step = expr(P);
            if (s->lab_step == NULL) return -1;
        }
        return 0;
    }
    if (strcmp(kw, "model") == 0) {
        if (once(P, s->model != 0, kw, line, col)) return -1;
        s->model_line = P->t.line; s->model_col = P->t.col;
        if (is_kw(P, "labeling")) s->model = MODEL_LABELING;
        else if (is_kw(P, "binary")) s->model = MODEL_BINARY;
        else if (is_kw(P, "kz")) s->model = MODEL_KZ;
        else if (is_kw(P, "multicam")) s->model = MODEL_MULTICAM;
        else if (is_kw(P, "roy")) s->model = MODEL_ROY;
        else return expected(P, "model (labeling, binary, kz, multicam, roy)");
        return next(P);
    }
    if (strcmp(kw, "neighbours") == 0 || strcmp(kw, "neighbors") == 0) {
        if (once(P, s->nbh != 0, "neighbours", line, col)) return -1;
        s->nbh_line = P->t.line; s->nbh_col = P->t.col;
        if (P->t.kind != T_NUM || (P->t.num != 4 && P->t.num != 8 && P->t.num != 6 &&
                                   P->t.num != 18 && P->t.num != 26))
            return expected(P, "neighbourhood 4 or 8 (2-D), 6, 18 or 26 (3-D)");
        s->nbh = (int)P->t.num;
        return next(P);
    }
    if (strcmp(kw, "data") == 0) {
        if (once(P, s->data != NULL, kw, line, col)) return -1;
        s->data = eq_expr(P);
        return s->data == NULL ? -1 : 0;
    }
    if (strcmp(kw, "smooth") == 0) {
        if (once(P, s->smooth != NULL, kw, line, col)) return -1;
        s->smooth = eq_expr(P);
        return s->smooth == NULL ? -1 : 0;
    }
    if (strcmp(kw, "weight") == 0) {
        if (once(P, s->weight != NULL, kw, line, col)) return -1;
        s->weight = eq_expr(P);
        return s->weight == NULL ? -1 : 0;
    }
    if (strcmp(kw, "fix") == 0) {
        sp_fix *f;
        if (s->n_fix >= GCUT_SPEC_MAX_FIXES)
            return perr(P, line, col, GCUT_ELIMIT, "too many fix statements (limit is 8)%s", "");
        f = &s->fix[s->n_fix];
        f->line = line; f->col = col;
        f->value = expr(P);
        if (f->value == NULL) return -1;
        if (!is_kw(P, "where")) return expected(P, "'where'");
        next(P);
        f->cond = expr(P);
        if (f->cond == NULL) return -1;
        s->n_fix++;
        return 0;
    }
    if (strcmp(kw, "optimize") == 0) {
        if (once(P, s->optimizer != 0, kw, line, col)) return -1;
        s->opt_line = P->t.line; s->opt_col = P->t.col;
        if (is_kw(P, "expansion")) s->optimizer = GCUT_OPT_EXPANSION;
        else if (is_kw(P, "swap")) s->optimizer = GCUT_OPT_SWAP;
        else if (is_kw(P, "exact")) s->optimizer = GCUT_OPT_EXACT;
        else return expected(P, "optimizer (expansion, swap, exact)");
        next(P);
        while (P->t.kind == T_NAME) {
            int kl = P->t.line, kc = P->t.col;
            if (is_kw(P, "cycles")) {
                next(P);
                if (once(P, s->opt_cycles != NULL, "cycles", kl, kc)) return -1;
                s->opt_cycles = eq_expr(P);
                if (s->opt_cycles == NULL) return -1;
            } else if (is_kw(P, "seed")) {
                next(P);
                if (once(P, s->opt_seed != NULL, "seed", kl, kc)) return -1;
                s->opt_seed = eq_expr(P);
                if (s->opt_seed == NULL) return -1;
            } else if (is_kw(P, "fallback")) {
                next(P);
                if (expect_op(P, '=', "'='")) return -1;
                if (is_kw(P, "none")) s->fallback = GCUT_FALLBACK_NONE;
                else if (is_kw(P, "truncate")) s->fallback = GCUT_FALLBACK_TRUNCATE;
                else return expected(P, "'none' or 'truncate'");
                next(P);
            } else {
                return perr(P, kl, kc, GCUT_EPARSE,
                            "unknown optimizer setting '%s' (cycles, seed, fallback)", P->t.text);
            }
        }
        return 0;
    }
    if (strcmp(kw, "output") == 0) {
        sp_output *o;
        int ol, oc, i;
        char *nm;
        if (s->n_out >= GCUT_SPEC_MAX_OUTPUTS)
            return perr(P, line, col, GCUT_ELIMIT, "too many outputs (limit is 8)%s", "");
        nm = take_name(P, "output name", &ol, &oc);
        if (nm == NULL) return -1;
        if (strcmp(nm, "label") == 0)
            return perr(P, ol, oc, GCUT_EPARSE, "'label' is the built-in label map; choose another name%s", "");
        for (i = 0; i < s->n_out; i++)
            if (strcmp(s->out[i].name, nm) == 0)
                return perr(P, ol, oc, GCUT_EPARSE, "output '%s' declared twice", nm);
        o = &s->out[s->n_out];
        o->name = nm; o->line = ol; o->col = oc;
        o->e = eq_expr(P);
        if (o->e == NULL) return -1;
        o->doc = opt_doc(P);
        if (o->doc == NULL) return -1;
        s->n_out++;
        return 0;
    }
    return perr(P, line, col, GCUT_EPARSE, "unknown statement '%s'", kw);
}

gcut_status gcut__spec_parse_text(gcut_spec *s, const char *text, size_t len)
{
    parser P;
    int nst = 0;
    memset(&P, 0, sizeof P);
    P.s = s; P.src = text; P.len = len; P.line = 1; P.col = 1;
    if (len > (size_t)GCUT_SPEC_MAX_BYTES)
        return gcut__spec_err(s, GCUT_ELIMIT, 0, 0, "spec is %lu bytes (limit is %lu)",
                              (unsigned long)len, (unsigned long)GCUT_SPEC_MAX_BYTES);
    next(&P);
    while (!P.err && P.t.kind != T_EOF) {
        if (P.t.kind == T_NL) { next(&P); continue; }
        if (++nst > GCUT_SPEC_MAX_STATEMENTS) {
            perr(&P, P.t.line, P.t.col, GCUT_ELIMIT, "too many statements (limit is 512)%s", "");
            break;
        }
        P.brackets = 0;
        if (statement(&P)) break;
        if (P.err) break;
        if (P.t.kind != T_NL && P.t.kind != T_EOF) {
            expected(&P, "end of line");
            break;
        }
    }
    return P.err ? P.code : GCUT_OK;
}
