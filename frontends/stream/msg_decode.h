/*
 * msg_decode.h -- bounds-checked decoders for the gcut_msgs messages that
 * gcut-stream receives (frame_t, param_t).  They never allocate: strings and
 * image bytes point into the caller's buffer, which must outlive the view.
 * Written by hand (not lcm-gen's decoders) so that a lying length field can
 * not make us allocate gigabytes before the truncation is noticed, and every
 * failure comes back with a message.  C99; fuzzed by tests/stream/fuzz_stream_decode.c.
 */
#ifndef GCUT_STREAM_MSG_DECODE_H
#define GCUT_STREAM_MSG_DECODE_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define GS_MAX_IMAGES 16   /* images per frame */
#define GS_MAX_PARAMS 64   /* names per param_t */

/* Decoder results. */
#define GS_OK        0
#define GS_EHASH     1     /* fingerprint is not the expected type's      */
#define GS_ETRUNC    2     /* message ends before its fields do           */
#define GS_EFORMAT   3     /* a length/count field is negative or too big */

typedef struct gs_image_view {
    const char *camera;
    int32_t camera_id;
    int64_t frame_id;
    int64_t timestamp_us;
    const char *encoding;
    int32_t width, height, stride, size;
    const unsigned char *data;
} gs_image_view;

typedef struct gs_frame_view {
    int64_t frame_id;
    int64_t timestamp_us;
    int64_t publish_us;
    int32_t n_images;
    gs_image_view images[GS_MAX_IMAGES];
} gs_frame_view;

typedef struct gs_param_view {
    int64_t seq;
    int32_t n;
    const char *names[GS_MAX_PARAMS];
    double values[GS_MAX_PARAMS];
} gs_param_view;

/* Decode buf[0..len) as a frame_t whose LCM fingerprint must be `hash`.
 * Returns GS_OK or a GS_E* code with a message in err (errlen bytes). */
int gs_decode_frame(const void *buf, size_t len, int64_t hash, gs_frame_view *out,
                    char *err, size_t errlen);
int gs_decode_param(const void *buf, size_t len, int64_t hash, gs_param_view *out,
                    char *err, size_t errlen);

#ifdef __cplusplus
}
#endif
#endif
