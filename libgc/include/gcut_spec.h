/*
 * gcut_spec.h -- the .gce energy-spec language (part of gcut.h; include gcut.h).
 * Owned by the DSL work (docs/dsl.md); this first version fixes the shape only.
 */
#ifndef GCUT_SPEC_H
#define GCUT_SPEC_H

#ifdef __cplusplus
extern "C" {
#endif

typedef struct gcut_spec gcut_spec;

/* Where a parse/check error was found.  Columns are 1-based bytes, tab = 1. */
typedef struct gcut_diag {
    char source[256];
    int line, col;
    char msg[512];
} gcut_diag;

/* An array input or output: w x h x d sites (d == 1 for images), c channels,
 * float samples, x fastest, then y, then z, channels interleaved. */
typedef struct gcut_array {
    gcut_index w, h, d;
    int c;
    float *data;
} gcut_array;

#ifdef __cplusplus
}
#endif
#endif /* GCUT_SPEC_H */
