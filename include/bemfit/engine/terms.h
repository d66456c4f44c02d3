/*
 * Model terms beyond C_Pa and C_D0: the catalogue effects of effects.h and
 * user-defined expressions, each giving one more regressor column Sigma_T
 * per wingbeat and one more fitted coefficient.
 *
 * A term is written on the command line as
 *
 *   NAME                       a catalogue effect, its strength fitted
 *   NAME=fixed                 a catalogue effect at its documented strength,
 *                              moved to the known side of the fit
 *   NAME = EXPR @ DIRECTION    a user term (docs/terms.md)
 *
 * A user term's EXPR is evaluated per blade element and time step over the
 * variables listed by bem_term_variables (SI units, radians) and its scalar
 * value is a force in N along DIRECTION: normal (sign(w_n) n, the direction
 * of the pressure term), drag (along u), lift (normal to u, in the plane of
 * u and n), span (e_s), chord (e_c), X, Y or Z (lab). A vector-valued EXPR
 * takes the direction `lab` (a force vector in lab axes). With DIRECTION
 * `wingbeat` the expression is evaluated once per wingbeat over the body-level
 * variables and must be a vector (lab axes, N), e.g. body drag
 * `drag_body = |V| * V @ wingbeat`. Element forces are stroke-averaged and
 * summed exactly like Sigma_Pa (MODEL.md §6).
 *
 * Ownership: bem_term_parse fills a caller's bem_term; bem_term_clear
 * releases what it holds (a zeroed term is fine).
 */
#ifndef BEMFIT_TERMS_H
#define BEMFIT_TERMS_H

#include <stddef.h>
#include "bemfit/engine/effects.h"
#include "bemfit/core/error.h"
#include "bemfit/engine/expr.h"

#ifdef __cplusplus
extern "C" {
#endif

#define BEM_TERM_NAME_MAX 64
#define BEM_MAX_TERMS 8 /* extra terms one model may carry */

typedef enum {
    BEM_DIR_NORMAL, BEM_DIR_DRAG, BEM_DIR_LIFT, BEM_DIR_SPAN, BEM_DIR_CHORD,
    BEM_DIR_X, BEM_DIR_Y, BEM_DIR_Z, BEM_DIR_LAB, BEM_DIR_WINGBEAT
} bem_term_dir;

typedef struct {
    char name[BEM_TERM_NAME_MAX];
    int catalogue;            /* 1: effect `effect` of effects.h; 0: user expression */
    bem_effect_id effect;
    bem_effect_shape shape;   /* kind != BEM_SHAPE_NONE (catalogue 0, no expr): a shaped
                               * effect of effects.h, per element */
    bem_expr *expr;           /* user term, compiled */
    char *text;               /* user term: the expression as written */
    bem_term_dir dir;
    int fixed;                /* 1: strength fixed at `strength`, not fitted */
    double strength;
} bem_term;

/* Parse one --term argument. Errors name the term and, for expressions, the
 * column of the whole argument where parsing failed. */
bem_status bem_term_parse(const char *spec, bem_term *out, bem_error *err);
void bem_term_clear(bem_term *t);

/* The length of a user term's expression without trailing blanks, for
 * messages ("%.*s"). */
int bem_term_text_len(const bem_term *t);

/* 1 when the term is evaluated once per wingbeat rather than per element. */
int bem_term_is_wingbeat(const bem_term *t);
/* 1 for the catalogue's wagner and the Wagner shapes: the terms that read
 * an element state's wagner_e when it has them. */
int bem_term_is_wagner(const bem_term *t);

/* Force per unit strength of one element at one step (element terms), or of
 * the wingbeat (wingbeat terms; st carries the wingbeat layer and wb the
 * rest), N, lab axes. The other kind gives zero. */
void bem_term_element(const bem_term *t, const bem_element_state *st, double f[3]);
/* bem_term_element in two parts, bitwise the same: the term's factor common
 * to every element of a step (a shaped term's bem_effect_shaped_step, else
 * 0), formed once per step, and the element's force given it. *zero is set
 * to 1 when the force is zero at every element of the step. */
double bem_term_step(const bem_term *t, const bem_element_state *st, int *zero);
/* 0 when bem_term_step gives the same factor at every step and wingbeat and
 * never sets *zero (all but a clap-and-fling shape's envelope). */
int bem_term_step_varies(const bem_term *t);
void bem_term_element_at(const bem_term *t, const bem_element_state *st, double k_step,
                         double f[3]);
void bem_term_wingbeat(const bem_term *t, const bem_element_state *st, const bem_wingbeat *wb,
                       double f[3]);
/* The kind of shape under which the term's element force, with step
 * factor k_step, joins others of its kind in one bem_effect_shaped_add:
 * stall, or Wagner when k_step is a number; BEM_SHAPE_NONE for a term that
 * is evaluated by itself (bem_term_element_at). */
bem_shape_kind bem_term_batch_kind(const bem_term *t, double k_step);
/* 1 when the term's element force is its step factor times sigma_Pa
 * (bem_effect_shape_scales_pa): its step sum is the factor times the
 * step's sum of sigma_Pa, to rounding. */
int bem_term_scales_pa(const bem_term *t);

/* The variables a user expression may use, for documentation and help. */
const bem_expr_var *bem_term_variables(int wingbeat_level, size_t *n);

#ifdef __cplusplus
}
#endif
#endif
