/*
 * Per-frame tracked kinematics (FORMAT.md "Frame table"): the input of
 * `bemfit harmonics`, read whole into memory, checked, and with its angles
 * unwrapped within each sequence; and the table of known wingbeat
 * boundaries (`--wingbeats FILE`).
 *
 * Release with bem_frames_free / bem_bounds_free (both accept a zeroed
 * struct). Warnings go through the bem_log_fn of table.h.
 */
#ifndef BEMFIT_IO_FRAMES_H
#define BEMFIT_IO_FRAMES_H

#include <stddef.h>

#include "bemfit/core/error.h"
#include "bemfit/io/table.h"
#include "bemfit/kin/wingbeat.h"

#ifdef __cplusplus
extern "C" {
#endif

/* One flight sequence: frames first..first+n-1, in time order. */
typedef struct {
    const char *insect, *sequence; /* owned by the bem_frames */
    size_t first, n;
    long line;                     /* line of its first frame */
    double mass_mg, rho_kgm3, wing_length_mm, hinge_mm[3]; /* constant within it */
} bem_frame_seq;

typedef struct {
    size_t n;          /* frames */
    double *t_ms;      /* n, time, ms */
    double *q;         /* n x BEM_NVAR, q[j * BEM_NVAR + v]: x, y, z in m, angles in deg; NaN missing */
    size_t n_seq;
    bem_frame_seq *seq;
    size_t n_missing;  /* frames with at least one missing value */
    size_t n_unwrapped;/* angle values shifted by multiples of 360 deg */
    int has_hinge;     /* 0: no hinge columns, the hinge is (0, 0, 0) */
    char *names;       /* the ids' storage */
    size_t names_len, names_cap;
} bem_frames;

/* The largest angle magnitude a frame table may hold, deg: about 28 000
 * turns, far beyond any tracked flight, and small enough that a multiple of
 * 360 deg is still exact to 1e-8 deg, so unwrapping stays within 180 deg. */
#define BEM_FRAMES_ANGLE_MAX_DEG 1e7

/* fps > 0: the time column may be `frame` (frame number / fps); 0: t_ms only. */
bem_status bem_frames_load(const char *path, double fps, bem_log_fn warn, void *warn_ctx,
                           bem_frames *f, bem_error *err);
bem_status bem_frames_load_mem(const char *name, const char *text, size_t len, double fps,
                               bem_log_fn warn, void *warn_ctx, bem_frames *f, bem_error *err);
void bem_frames_free(bem_frames *f);

/* Column name of variable v in a frame table: "x_mm", "phiR_deg". */
void bem_frames_column(bem_var v, char *buf, size_t size);

/* Known wingbeat boundaries: per sequence, the starts and periods in time
 * order (columns sequence, period_ms and optionally t_start_ms; without
 * t_start_ms each sequence's wingbeats follow each other from t = 0). A
 * wingbeat table carries them: `harmonics` writes t_start_ms, `simulate`
 * starts every sequence at t = 0. */
typedef struct {
    size_t n_seq;
    char **sequence;   /* n_seq ids */
    size_t *first, *n; /* wingbeats of sequence i: first[i]..first[i]+n[i]-1 */
    double *t_start_ms, *period_ms; /* per wingbeat */
    size_t n_wb;
} bem_bounds;

bem_status bem_bounds_load(const char *path, bem_bounds *b, bem_error *err);
/* Index of the sequence named id, or -1. */
long bem_bounds_find(const bem_bounds *b, const char *id);
void bem_bounds_free(bem_bounds *b);

#ifdef __cplusplus
}
#endif
#endif
