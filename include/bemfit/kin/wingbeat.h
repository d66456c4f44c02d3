/*
 * One wingbeat's parameters and kinematics (MODEL.md §3, FORMAT.md).
 *
 * All quantities are in SI units (s, kg, kg m^-3, m) except the harmonic
 * coefficients, which keep the units of the file: metres for x, y, z and
 * degrees for every angle. A bem_wingbeat holds views (bem_series) on
 * coefficient arrays owned by whoever filled it (a table reader, the
 * simulator, a test).
 */
#ifndef BEMFIT_WINGBEAT_H
#define BEMFIT_WINGBEAT_H

#include <stddef.h>
#include "bemfit/kin/harmonic.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
    BEM_VAR_X, BEM_VAR_Y, BEM_VAR_Z,             /* body position, lab axes, m */
    BEM_VAR_YAW, BEM_VAR_PITCH, BEM_VAR_ROLL,    /* body attitude, deg */
    BEM_VAR_PHI_R, BEM_VAR_THETA_R,              /* right stroke, deviation, deg */
    BEM_VAR_PHI_L, BEM_VAR_THETA_L,              /* left stroke, deviation, deg */
    BEM_VAR_OMEGA0_R, BEM_VAR_OMEGAR_R,          /* right root pitch, twist, deg */
    BEM_VAR_OMEGA0_L, BEM_VAR_OMEGAR_L,          /* left root pitch, twist, deg */
    BEM_NVAR
} bem_var;

/* File name of a variable ("phiR") and its default order (FORMAT.md). */
const char *bem_var_name(bem_var v);
int bem_var_default_order(bem_var v);
/* Variable whose name is the first len bytes of s, or -1. */
int bem_var_lookup(const char *s, size_t len);

typedef enum { BEM_WING_R = 0, BEM_WING_L = 1 } bem_side;

typedef struct {
    double period;      /* T, s */
    double mass;        /* m, kg */
    double rho;         /* air density, kg m^-3 */
    double length;      /* wing length R, m */
    double hinge[3];    /* right hinge h_R, body axes, m */
    int has_com;        /* 1 when the file gives the centre of mass */
    double com[3];      /* centre of mass, body axes, m (MODEL.md §9 moments) */
    bem_series q[BEM_NVAR];
    int has_force;      /* 1 when the file supplies the measured force */
    double force[3];    /* that force, lab axes, N */
    int shape[2];       /* each wing's shape [bem_side] among an engine's
                         * (bem_engine_new_shapes); 0, as zeroed: the default */
} bem_wingbeat;

/* Coefficients of all the series of wb together. */
size_t bem_wingbeat_ncoef(const bem_wingbeat *wb);

/* Stroke amplitude of one wing (side 0: right, 1: left), deg: the peak-to-
 * peak range of phi over the wingbeat, sampled at BEM_AMPLITUDE_PHASES
 * phases (fine enough for the few harmonics of a stroke). The one definition
 * of simulate --stats, the figures, the report and the covariates. */
#define BEM_AMPLITUDE_PHASES 720
double bem_stroke_amplitude(const bem_wingbeat *wb, int side);
/* Deep copy, for keeping a wingbeat beyond the life of its source (a table
 * row): *dst = *src with series that view coef, which must have room for
 * bem_wingbeat_ncoef(src) values. */
void bem_wingbeat_copy(bem_wingbeat *dst, double *coef, const bem_wingbeat *src);
/* bem_wingbeat_copy with the body translation frozen at its start state:
 * X, Y, Z become q(0) + q'(0) s (every other coefficient 0), the attitude and
 * the wing kinematics are kept. Its sums are the instruments of the
 * feedback-corrected fit (docs/statistics.md §2): they cannot respond to the
 * wingbeat's own unmodelled force, which moves the body only after s = 0. */
void bem_wingbeat_frozen(bem_wingbeat *dst, double *coef, const bem_wingbeat *src);

/* Up to cap wingbeats kept as deep copies, e.g. table rows read ahead to be
 * evaluated together (bem_engine_sums_batch). Zero-initialise, then push;
 * bem_wingbeat_batch_free releases the storage (and accepts a zeroed
 * batch). The storage is allocated on first use and reused after n = 0. */
typedef struct {
    size_t n, cap;
    bem_wingbeat *wb; /* n copies */
    double *coef;     /* their coefficients, stride per wingbeat */
    size_t stride;
} bem_wingbeat_batch;

/* Append a copy of wb; 0 when out of memory or when the batch holds cap. */
int bem_wingbeat_batch_push(bem_wingbeat_batch *b, const bem_wingbeat *wb);
/* The same with the copy's translation frozen (bem_wingbeat_frozen). */
int bem_wingbeat_batch_push_frozen(bem_wingbeat_batch *b, const bem_wingbeat *wb);
void bem_wingbeat_batch_free(bem_wingbeat_batch *b);

#ifdef __cplusplus
}
#endif
#endif
