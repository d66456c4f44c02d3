/*
 * Arithmetic expressions for user-defined model terms (issue "find what the
 * model misses"): compiled once, evaluated per blade element and time step.
 *
 *   expr     := cond
 *   cond     := compare [ '?' expr ':' expr ]
 *   compare  := sum [ ('<' | '<=' | '>' | '>=' | '==' | '!=') sum ]
 *   sum      := product { ('+' | '-') product }
 *   product  := unary { ('*' | '/') unary }
 *   unary    := ('-' | '+') unary | power
 *   power    := primary [ '^' unary ]                 (right associative)
 *   primary  := number | name | name '(' expr { ',' expr } ')'
 *             | '(' expr ')' | '|' expr '|'
 *
 * Values are scalars or 3-vectors; the types are checked when compiling, so
 * evaluation cannot fail. Scalar functions: sqrt exp log sin cos tan atan
 * abs sign min max atan2 pow if(c, a, b); vector functions: norm dot cross.
 * '|x|' is abs for a scalar and the norm for a vector; + and - need equal
 * types; * takes scalar*scalar, scalar*vector, vector*scalar; / divides by a
 * scalar; comparisons give 1 or 0 and take scalars.
 *
 * Ownership: bem_expr_compile allocates; bem_expr_free releases (NULL ok).
 */
#ifndef BEMFIT_EXPR_H
#define BEMFIT_EXPR_H

#include <stddef.h>
#include "bemfit/core/error.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum { BEM_EXPR_SCALAR = 1, BEM_EXPR_VECTOR = 3 } bem_expr_type;

/* A variable the expression may use: its value lives at vars[offset]
 * (vectors at vars[offset..offset+2]) of the array given to bem_expr_eval. */
typedef struct {
    const char *name;
    bem_expr_type type;
    size_t offset;
    const char *doc; /* one line: meaning and unit, for help texts */
} bem_expr_var;

typedef struct bem_expr bem_expr;

/* Compile text against the variables. On error *err says where: "column N:
 * ..." counted from 1 within text, and suggests the closest variable name
 * for an unknown one. */
bem_expr *bem_expr_compile(const char *text, const bem_expr_var *vars, size_t nvars,
                           bem_error *err);
void bem_expr_free(bem_expr *e);

bem_expr_type bem_expr_result_type(const bem_expr *e);

/* Evaluate; out receives 1 or 3 values according to the result type.
 * Thread safe: the compiled program is not modified. */
void bem_expr_eval(const bem_expr *e, const double *vars, double out[3]);

#ifdef __cplusplus
}
#endif
#endif
