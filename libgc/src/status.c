/*
 * status.c -- status codes, version, allocator plumbing and the bounded message
 * formatter shared by the core (C89 has no snprintf).
 */
#include <stdlib.h>
#include <stdio.h>
#include <locale.h>
#include <float.h>
#include <string.h>
#include <time.h>
#include "gcut_internal.h"

const char *gcut_strerror(gcut_status code)
{
    switch (code) {
    case GCUT_OK: return "ok";
    case GCUT_ENOMEM: return "out of memory";
    case GCUT_EINVAL: return "invalid argument";
    case GCUT_ERANGE: return "id out of range";
    case GCUT_ENOTREGULAR: return "energy is not regular (or V not metric/convex)";
    case GCUT_EOVERFLOW: return "value or size would overflow";
    case GCUT_EMISUSE: return "call out of order";
    case GCUT_EPARSE: return "parse error";
    case GCUT_EIO: return "i/o error";
    case GCUT_ELIMIT: return "limit exceeded";
    case GCUT_ECANCELLED: return "cancelled";
    case GCUT_EUNSUPPORTED: return "not supported by this build";
    case GCUT_EINFINITE: return "flow is unbounded (infinite-capacity path)";
    default: return "unknown status code";
    }
}

unsigned gcut_version_number(void) { return GCUT_VERSION_NUMBER; }
const char *gcut_version_string(void) { return GCUT_VERSION_STRING; }
int gcut_index_bits(void) { return (int)(sizeof(gcut_index) * 8); }

/* ---- allocator ----------------------------------------------------------- */
static void *std_alloc(void *ud, size_t n)
{
    void *p = malloc(n);
    (void)ud;
    gcut__mem_hint(p, n);
    return p;
}
static void *std_realloc(void *ud, void *p, size_t o, size_t n)
{
    void *q = realloc(p, n);
    (void)ud; (void)o;
    gcut__mem_hint(q, n);
    return q;
}
static void std_free(void *ud, void *p, size_t n) { (void)ud; (void)n; free(p); }

static void resolve(gcut_allocator *out, const gcut_allocator *a)
{
    if (a != NULL && a->alloc != NULL && a->free != NULL) {
        *out = *a;
    } else {
        out->alloc = std_alloc; out->realloc = std_realloc; out->free = std_free;
        out->ud = NULL;
    }
}

void gcut__mem_init(gcut__mem *m, const gcut_allocator *a)
{
    resolve(&m->a, a);
    m->live = 0;
    m->limit = 0;
    m->refused = 0;
}

void *gcut__alloc(gcut__mem *m, size_t n)
{
    void *p;
    m->refused = n != 0 && m->limit != 0 && (n > m->limit || m->live > m->limit - n);
    if (n == 0) return NULL;
    if (m->refused) return NULL;
    p = m->a.alloc(m->a.ud, n);
    if (p != NULL) m->live += n;
    return p;
}

void *gcut__realloc(gcut__mem *m, void *p, size_t old_n, size_t new_n)
{
    void *q;
    if (p == NULL) return gcut__alloc(m, new_n);
    if (new_n == 0) { gcut__free(m, p, old_n); return NULL; }
    m->refused = m->limit != 0 && new_n > old_n &&
                 (new_n - old_n > m->limit || m->live > m->limit - (new_n - old_n));
    if (m->refused) return NULL;
    if (m->a.realloc != NULL) {
        q = m->a.realloc(m->a.ud, p, old_n, new_n);
        if (q == NULL) return NULL;
    } else {
        q = m->a.alloc(m->a.ud, new_n);
        if (q == NULL) return NULL;
        memcpy(q, p, old_n < new_n ? old_n : new_n);
        m->a.free(m->a.ud, p, old_n);
    }
    m->live = m->live - old_n + new_n;
    return q;
}

void gcut__free(gcut__mem *m, void *p, size_t n)
{
    if (p == NULL) return;
    m->a.free(m->a.ud, p, n);
    m->live -= n;
}

void *gcut__alloc_raw(const gcut_allocator *a, size_t n)
{
    gcut_allocator r;
    resolve(&r, a);
    return r.alloc(r.ud, n);
}

void gcut__free_raw(const gcut_allocator *a, void *p, size_t n)
{
    gcut_allocator r;
    if (p == NULL) return;
    resolve(&r, a);
    r.free(r.ud, p, n);
}

int gcut__parse_decimal(const char *s, size_t n, double *out)
{
    const struct lconv *lc = localeconv();
    const char *dp = lc != NULL ? lc->decimal_point : NULL;
    char buf[GCUT_DECIMAL_MAX + 1], *e;
    size_t k = 0, digits = 0;
    double v;
    /* the grammar: [+-]digits[.digits][(e|E)[+-]digits], at least one digit before
       the exponent (strtod alone would also take hex, inf, nan and blanks) */
    if (k < n && (s[k] == '+' || s[k] == '-')) k++;
    while (k < n && s[k] >= '0' && s[k] <= '9') { k++; digits++; }
    if (k < n && s[k] == '.') {
        k++;
        while (k < n && s[k] >= '0' && s[k] <= '9') { k++; digits++; }
    }
    if (digits == 0) return -1;
    if (k < n && (s[k] == 'e' || s[k] == 'E')) {
        k++;
        if (k < n && (s[k] == '+' || s[k] == '-')) k++;
        if (!(k < n && s[k] >= '0' && s[k] <= '9')) return -1;
        while (k < n && s[k] >= '0' && s[k] <= '9') k++;
    }
    if (k != n) return -1;
    if (n > GCUT_DECIMAL_MAX) return -3;
    /* converted with '.' whatever the locale: the text's '.' is written as the
       locale's point before strtod (a multi-byte point cannot be: then as it is) */
    for (k = 0; k < n; k++)
        buf[k] = (s[k] == '.' && dp != NULL && dp[0] != '\0' && dp[1] == '\0') ? dp[0] : s[k];
    buf[n] = '\0';
    v = strtod(buf, &e);
    if (e != buf + n) return -1;
    if (!(v >= -DBL_MAX && v <= DBL_MAX)) return -2; /* 1e999 rounds to inf */
    *out = v; /* an underflow (1e-310 subnormal, 1e-400 zero) is kept as rounded */
    return 0;
}

int gcut__mul_size(size_t n, size_t size, size_t *out)
{
    if (size != 0 && n > ((size_t)-1) / size) return -1;
    *out = n * size;
    return 0;
}

/* ---- bounded formatter ----------------------------------------------------- */
static void put(char *buf, size_t size, size_t *len, const char *s, size_t n)
{
    size_t room;
    if (*len + 1 >= size) { *len += n; return; }
    room = size - 1 - *len;
    memcpy(buf + *len, s, n < room ? n : room);
    *len += n;
}

size_t gcut__vformat(char *buf, size_t size, const char *fmt, va_list ap)
{
    size_t len = 0;
    char tmp[64];
    const char *p;
    if (size == 0) return 0;
    for (p = fmt; *p; p++) {
        int prec = -1, is_long = 0;
        if (*p != '%') { put(buf, size, &len, p, 1); continue; }
        p++;
        if (*p == '.') {
            prec = 0;
            for (p++; *p >= '0' && *p <= '9'; p++) prec = prec * 10 + (*p - '0');
            if (prec > 30) prec = 30;
        }
        if (*p == 'l') { is_long = 1; p++; }
        switch (*p) {
        case 'd':
            if (is_long) sprintf(tmp, "%ld", va_arg(ap, long));
            else sprintf(tmp, "%d", va_arg(ap, int));
            put(buf, size, &len, tmp, strlen(tmp));
            break;
        case 'u':
            if (is_long) sprintf(tmp, "%lu", va_arg(ap, unsigned long));
            else sprintf(tmp, "%u", va_arg(ap, unsigned));
            put(buf, size, &len, tmp, strlen(tmp));
            break;
        case 'g': {
            /* '.' whatever the locale (messages and listings read the same everywhere) */
            const struct lconv *lc = localeconv();
            char *q;
            sprintf(tmp, "%.*g", prec < 0 ? 10 : prec, va_arg(ap, double));
            if (lc != NULL && lc->decimal_point != NULL && lc->decimal_point[0] != '\0' &&
                lc->decimal_point[0] != '.' && lc->decimal_point[1] == '\0' &&
                (q = strchr(tmp, lc->decimal_point[0])) != NULL)
                *q = '.';
            put(buf, size, &len, tmp, strlen(tmp));
            break;
        }
        case 'c':
            tmp[0] = (char)va_arg(ap, int);
            put(buf, size, &len, tmp, 1);
            break;
        case 's': {
            const char *s = va_arg(ap, const char *);
            if (s == NULL) s = "(null)";
            put(buf, size, &len, s, strlen(s));
            break;
        }
        case '%': put(buf, size, &len, "%", 1); break;
        case '\0': p--; break;
        default: put(buf, size, &len, p - 1, 2); break;
        }
    }
    buf[len < size ? len : size - 1] = '\0';
    return len < size ? len : size - 1;
}

size_t gcut__format(char *buf, size_t size, const char *fmt, ...)
{
    size_t n;
    va_list ap;
    va_start(ap, fmt);
    n = gcut__vformat(buf, size, fmt, ap);
    va_end(ap);
    return n;
}

gcut_status gcut__fail(char *buf, gcut_status code, const char *fmt, ...)
{
    va_list ap;
    if (buf != NULL) {
        va_start(ap, fmt);
        gcut__vformat(buf, GCUT_ERRMSG_SIZE, fmt, ap);
        va_end(ap);
    }
    return code;
}

double gcut__seconds(void) { return (double)clock() / (double)CLOCKS_PER_SEC; }
