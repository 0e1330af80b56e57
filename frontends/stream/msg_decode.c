/*
 * msg_decode.c -- see msg_decode.h.  LCM wire format: an 8-byte big-endian
 * type fingerprint, then the fields in declaration order, big-endian; a string
 * is an int32 length counting its terminating NUL, then the bytes and the NUL;
 * nested structs carry no fingerprint of their own.
 */
#include "msg_decode.h"

#include <stdio.h>
#include <string.h>

typedef struct rd {
    const unsigned char *p;
    size_t len, pos;
    char *err;
    size_t errlen;
    int status;
} rd;

static int fail(rd *r, int code, const char *what)
{
    if (r->status == GS_OK) {
        r->status = code;
        if (r->err && r->errlen)
            snprintf(r->err, r->errlen, "%s at byte %lu of %lu", what, (unsigned long)r->pos,
                     (unsigned long)r->len);
    }
    return 0;
}

static int need(rd *r, size_t n, const char *what)
{
    if (r->status != GS_OK) return 0;
    if (n > r->len - r->pos) return fail(r, GS_ETRUNC, what);
    return 1;
}

static uint64_t get_u(rd *r, int n, const char *what)
{
    uint64_t v = 0;
    int i;
    if (!need(r, (size_t)n, what)) return 0;
    for (i = 0; i < n; i++) v = (v << 8) | r->p[r->pos + (size_t)i];
    r->pos += (size_t)n;
    return v;
}

static int64_t get_i64(rd *r, const char *what) { return (int64_t)get_u(r, 8, what); }
static int32_t get_i32(rd *r, const char *what) { return (int32_t)(uint32_t)get_u(r, 4, what); }

static double get_f64(rd *r, const char *what)
{
    uint64_t u = get_u(r, 8, what);
    double d;
    memcpy(&d, &u, sizeof d);
    return d;
}

static const char *get_str(rd *r, const char *what)
{
    int32_t n = get_i32(r, what);
    const char *s;
    if (r->status != GS_OK) return "";
    if (n < 1) { fail(r, GS_EFORMAT, what); return ""; }
    if (!need(r, (size_t)n, what)) return "";
    s = (const char *)r->p + r->pos;
    if (s[n - 1] != '\0' || memchr(s, '\0', (size_t)n) != s + n - 1) {
        fail(r, GS_EFORMAT, what);
        return "";
    }
    r->pos += (size_t)n;
    return s;
}

static int check_hash(rd *r, int64_t hash)
{
    int64_t h = get_i64(r, "fingerprint");
    if (r->status != GS_OK) return 0;
    if (h != hash) {
        if (r->err && r->errlen)
            snprintf(r->err, r->errlen, "wrong type fingerprint 0x%016llx (expected 0x%016llx)",
                     (unsigned long long)h, (unsigned long long)hash);
        r->status = GS_EHASH;
        return 0;
    }
    return 1;
}

static void start(rd *r, const void *buf, size_t len, char *err, size_t errlen)
{
    r->p = (const unsigned char *)buf;
    r->len = buf ? len : 0;
    r->pos = 0;
    r->err = err;
    r->errlen = errlen;
    r->status = GS_OK;
    if (err && errlen) err[0] = '\0';
}

static int finish(rd *r)
{
    if (r->status == GS_OK && r->pos != r->len) fail(r, GS_EFORMAT, "trailing bytes");
    return r->status;
}

int gs_decode_frame(const void *buf, size_t len, int64_t hash, gs_frame_view *f, char *err,
                    size_t errlen)
{
    rd r;
    int32_t i;
    start(&r, buf, len, err, errlen);
    memset(f, 0, sizeof *f);
    if (!check_hash(&r, hash)) return r.status;
    f->frame_id = get_i64(&r, "frame_id");
    f->timestamp_us = get_i64(&r, "timestamp_us");
    f->publish_us = get_i64(&r, "publish_us");
    f->n_images = get_i32(&r, "n_images");
    if (r.status != GS_OK) return r.status;
    if (f->n_images < 0 || f->n_images > GS_MAX_IMAGES) {
        fail(&r, GS_EFORMAT, "n_images out of 0..16");
        f->n_images = 0;
        return r.status;
    }
    for (i = 0; i < f->n_images && r.status == GS_OK; i++) {
        gs_image_view *im = &f->images[i];
        im->camera = get_str(&r, "image.camera");
        im->camera_id = get_i32(&r, "image.camera_id");
        im->frame_id = get_i64(&r, "image.frame_id");
        im->timestamp_us = get_i64(&r, "image.timestamp_us");
        im->encoding = get_str(&r, "image.encoding");
        im->width = get_i32(&r, "image.width");
        im->height = get_i32(&r, "image.height");
        im->stride = get_i32(&r, "image.stride");
        im->size = get_i32(&r, "image.size");
        if (r.status != GS_OK) break;
        if (im->size < 0) { fail(&r, GS_EFORMAT, "negative image.size"); break; }
        if (!need(&r, (size_t)im->size, "image.data")) break;
        im->data = r.p + r.pos;
        r.pos += (size_t)im->size;
    }
    if (r.status != GS_OK) f->n_images = 0;
    return finish(&r);
}

int gs_decode_param(const void *buf, size_t len, int64_t hash, gs_param_view *pv, char *err,
                    size_t errlen)
{
    rd r;
    int32_t i;
    start(&r, buf, len, err, errlen);
    memset(pv, 0, sizeof *pv);
    if (!check_hash(&r, hash)) return r.status;
    pv->seq = get_i64(&r, "seq");
    pv->n = get_i32(&r, "n");
    if (r.status != GS_OK) return r.status;
    if (pv->n < 0 || pv->n > GS_MAX_PARAMS) {
        pv->n = 0;
        fail(&r, GS_EFORMAT, "n out of 0..64");
        return r.status;
    }
    for (i = 0; i < pv->n; i++) pv->names[i] = get_str(&r, "names[]");
    for (i = 0; i < pv->n; i++) pv->values[i] = get_f64(&r, "values[]");
    if (r.status != GS_OK) pv->n = 0;
    return finish(&r);
}
