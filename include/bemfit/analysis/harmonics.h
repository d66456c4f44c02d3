/*
 * From tracked frames to the wingbeat table (Walker & Taylor 2021, §2.2;
 * docs/FORMAT.md "Frame table"): each sequence of a bem_frames is cut into
 * wingbeats, by segmentation (kin/segment.h) or at known boundaries
 * (bem_bounds), and each wingbeat is projected onto the harmonic basis of
 * MODEL.md §3 (kin/project.h) at the orders asked, with its fit quality.
 *
 * Wingbeats that cannot be trusted (too few frames for the basis, a
 * segmentation that fails) are left out and each is reported, by sequence
 * and time, through the warning callback; never silently. Release the
 * result with bem_harmonics_free (accepts a zeroed struct).
 */
#ifndef BEMFIT_ANALYSIS_HARMONICS_H
#define BEMFIT_ANALYSIS_HARMONICS_H

#include <stddef.h>

#include "bemfit/core/error.h"
#include "bemfit/io/frames.h"
#include "bemfit/io/table.h"
#include "bemfit/kin/wingbeat.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The three groups of variables that share an order (FORMAT.md): body
 * position and attitude, wing-tip angles, twist. */
enum { BEM_GROUP_BODY, BEM_GROUP_TIP, BEM_GROUP_TWIST, BEM_NGROUPS };
/* The group of variable v. */
int bem_var_group(bem_var v);

/* The cubic in s of a group's basis (MODEL.md §3). Over one period it is
 * nearly a combination of the harmonics, so at the 20 or so frames of a
 * tracked wingbeat its coefficients take up tracking noise, amplified many
 * times (docs/FORMAT.md, frame table); TEST keeps it, per variable and
 * wingbeat, only where the partial F test of the three cubic coefficients
 * against the Fourier-only fit rejects at level cubic_alpha. */
typedef enum { BEM_CUBIC_OFF, BEM_CUBIC_ON, BEM_CUBIC_TEST } bem_cubic_mode;

typedef struct {
    int order[BEM_NGROUPS]; /* default 1, 4, 6 (the default orders of FORMAT.md) */
    bem_cubic_mode cubic[BEM_NGROUPS]; /* default ON for the body, OFF for the wings
                                        * (docs/analyses.md, "Tracked frames") */
    double cubic_alpha;     /* default 0.001 */
    int threads;            /* 1..BEM_MAX_THREADS; the result does not depend on it */
} bem_harmonics_options;

void bem_harmonics_options_default(bem_harmonics_options *o);

typedef struct {
    size_t seq;             /* index into the frames' sequences */
    long wingbeat;          /* 1-based, in time order within the sequence (left-out ones count) */
    double t_start_ms, period_ms;
    int n_frames;           /* frames in [t_start, t_start + period) */
    int n_missing;          /* of which with a missing value */
    double rms[BEM_NVAR];   /* RMS residual of each variable: m for x, y, z; deg */
    double preserved;       /* 1 - sum SS_res / sum SS_tot over the eleven angles */
    int n_cubic_tested, n_cubic_kept; /* its series under BEM_CUBIC_TEST */
    bem_wingbeat wb;        /* SI parameters and the coefficients (views coef) */
} bem_harmonic_wb;

typedef struct {
    size_t n;               /* wingbeats kept */
    bem_harmonic_wb *wb;
    double *coef;
    size_t n_left_out;      /* reported and left out */
    size_t n_outside;       /* frames before the first or after the last wingbeat of a sequence */
    size_t n_seq_none;      /* sequences that gave no wingbeat */
    size_t n_cubic_tested;  /* series (variable x kept wingbeat) under BEM_CUBIC_TEST */
    size_t n_cubic_kept;    /* of which kept their cubic */
} bem_harmonics_result;

/* bounds NULL: segment every sequence. BEM_ERR_FORMAT when not one wingbeat
 * could be made (the reasons were reported through warn). */
bem_status bem_harmonics(const bem_frames *f, const bem_bounds *bounds,
                         const bem_harmonics_options *o, bem_log_fn warn, void *warn_ctx,
                         bem_harmonics_result *out, bem_error *err);
void bem_harmonics_free(bem_harmonics_result *r);

#ifdef __cplusplus
}
#endif
#endif
