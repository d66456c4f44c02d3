/* CSV fields and JSON as the outputs write them (output.c). */
#ifndef BEMFIT_CLI_OUTPUT_H
#define BEMFIT_CLI_OUTPUT_H

#include <stdio.h>

#include "bemfit/engine/blade.h"

/* CSV output: numbers that read back exactly, text quoted when needed. */
void cli_csv_num(FILE *fp, double v);
void cli_csv_text(FILE *fp, const char *s);

/* Minimal JSON writer with correct escaping; NaN and infinities become null. */
typedef struct {
    FILE *fp;
    int depth;
    int first[32];
    char closer[32];
} cli_json;

void cli_json_begin(cli_json *j, FILE *fp);
void cli_json_end(cli_json *j);
void cli_json_object(cli_json *j, const char *key); /* key NULL inside arrays */
void cli_json_array(cli_json *j, const char *key);
void cli_json_close(cli_json *j);
void cli_json_num(cli_json *j, const char *key, double v);
void cli_json_int(cli_json *j, const char *key, long v);
void cli_json_bool(cli_json *j, const char *key, int v);
void cli_json_str(cli_json *j, const char *key, const char *v);

/* The shared vocabulary of docs/json.md, whose key names live once, in the
 * tables of output.c. An estimate object ("C_Pa": {"value": ..., "se": ...})
 * describes one estimated quantity; only the fields set are written. */
typedef enum {
    CLI_E_VALUE,            /* the estimate from all the data */
    CLI_E_SE,               /* its standard error, clustered as the command says */
    CLI_E_SE_NAIVE,         /* the s.e. of independent rows */
    CLI_E_CI_LOW,           /* the 95 % interval */
    CLI_E_CI_HIGH,
    CLI_E_UNCONSTRAINED,    /* C_D0 without its bound, and its s.e. */
    CLI_E_SE_UNCONSTRAINED,
    CLI_E_TRUTH,            /* the value simulated */
    CLI_E_MEAN,             /* over draws or replicas */
    CLI_E_SD,               /* s.d. over draws or replicas */
    CLI_E_MEAN_SE,          /* mean of the replicas' s.e. */
    CLI_E_BIAS_SE,          /* (mean - truth) / s.d., and its Monte Carlo s.e. */
    CLI_E_BIAS_SE_MC,
    CLI_E_COVERAGE,         /* share of replica intervals covering the truth */
    CLI_E_COVERAGE_CI_LOW,
    CLI_E_COVERAGE_CI_HIGH,
    CLI_E_Q95_ABS_T,        /* 95th percentile of |t| over replicas */
    CLI_E_SHARE_AT_BOUND,   /* share of draws with C_D0 held at 0 */
    CLI_E_CHANGE,           /* change when a term is added */
    CLI_E_BIAS_PER_UNIT,    /* bias per unit strength of a left-out term */
    CLI_E_BETWEEN_GROUP_SD, /* groups: between-group s.d. and Cochran's Q */
    CLI_E_Q,
    CLI_E_DATA_SE,          /* calibrate: the data fit's s.e. of the unconstrained estimate */
    CLI_E_AT_BOUND,         /* flags from here on */
    CLI_E_FIXED,
    CLI_E_BIASED,
    CLI_E_UNDER_COVERED,
    CLI_E_DATA_WIDER,       /* calibrate: data_se wider than the replicas' spread says */
    CLI_E_N
} cli_estimate_key;

typedef struct {
    unsigned long has; /* bit k: field k is set */
    double v[CLI_E_N];
} cli_estimate;

void cli_est_set(cli_estimate *e, cli_estimate_key k, double v);
/* "name": {the fields set}; cli_json_estimate_fields writes them into the
 * object open at the moment (for an estimate with more inside). */
void cli_json_estimate(cli_json *j, const char *name, const cli_estimate *e);
void cli_json_estimate_fields(cli_json *j, const cli_estimate *e);

/* Statistics per body axis: "body_axes": {"x_b": {...}, "y_b": ..., "z_b": ...}. */
typedef enum {
    CLI_A_SLOPE,         /* fitted on measured, or a covariate's slope */
    CLI_A_INTERCEPT_MN,
    CLI_A_R2,
    CLI_A_MEASURED_MEAN_MN,
    CLI_A_MEASURED_SD_MN,
    CLI_A_FITTED_MEAN_MN,
    CLI_A_FITTED_SD_MN,
    CLI_A_PHI,           /* the corrected estimator's residual autoregression */
    CLI_A_SD_MN,         /* noise s.d. */
    CLI_A_AR1,           /* noise AR(1) along a sequence */
    CLI_A_N
} cli_axis_key;

typedef struct {
    unsigned long has;
    double v[3][CLI_A_N];
} cli_axes;

extern const char *const cli_body_axis_name[3]; /* "x_b", "y_b", "z_b" */
extern const char *const cli_coef_name[2];      /* "C_Pa", "C_D0" (BEM_COEF_PA, _D0) */
void cli_axes_set(cli_axes *a, int axis, cli_axis_key k, double v);
void cli_json_body_axes(cli_json *j, const cli_axes *a);

/* The blade-element options of an engine, in the object the caller opened:
 * n_t, n_e, f_q, flat_plate, no_body_motion (fit's "options", simulate's
 * "truth_engine"). */
void cli_json_engine_options(cli_json *j, const bem_options *o);

#endif
