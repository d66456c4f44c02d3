/* Numbers and text as the outputs write them: CSV fields that read back
 * exactly, and a minimal JSON writer with correct escaping. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "bemfit/core/numbers.h"
#include "output.h"

void cli_csv_num(FILE *fp, double v)
{
    /* The shortest text that reads back to the same double (core/numbers). */
    char buf[BEM_NUMBER_MAX];
    fwrite(buf, 1, bem_format_double(v, buf), fp);
}

void cli_csv_text(FILE *fp, const char *s)
{
    if (!strpbrk(s, ",\"\r\n") && s[0] != ' ' && s[0] != '#') {
        fputs(s, fp);
        return;
    }
    fputc('"', fp);
    for (; *s; s++) {
        if (*s == '"') fputc('"', fp);
        fputc(*s, fp);
    }
    fputc('"', fp);
}

static void json_key(cli_json *j, const char *key)
{
    if (!j->first[j->depth]) fputc(',', j->fp);
    j->first[j->depth] = 0;
    fputc('\n', j->fp);
    for (int d = 0; d < j->depth; d++) fputs("  ", j->fp);
    if (key) {
        cli_json_str(j, NULL, key);
        fputs(": ", j->fp);
        j->first[j->depth] = 0;
    }
}

void cli_json_begin(cli_json *j, FILE *fp)
{
    j->fp = fp;
    j->depth = 1;
    j->first[1] = 1;
    fputc('{', fp);
}

void cli_json_end(cli_json *j)
{
    fputs("\n}\n", j->fp);
}

static void json_open(cli_json *j, const char *key, int ch)
{
    json_key(j, key);
    fputc(ch, j->fp);
    j->depth++;
    j->first[j->depth] = 1;
    j->closer[j->depth] = ch == '{' ? '}' : ']';
}

void cli_json_object(cli_json *j, const char *key) { json_open(j, key, '{'); }
void cli_json_array(cli_json *j, const char *key) { json_open(j, key, '['); }

void cli_json_close(cli_json *j)
{
    int was_empty = j->first[j->depth];
    char closer = j->closer[j->depth];
    j->depth--;
    if (!was_empty) {
        fputc('\n', j->fp);
        for (int d = 0; d < j->depth; d++) fputs("  ", j->fp);
    }
    fputc(closer, j->fp);
}

void cli_json_num(cli_json *j, const char *key, double v)
{
    json_key(j, key);
    char buf[BEM_NUMBER_MAX];
    if (isfinite(v)) fwrite(buf, 1, bem_format_double(v, buf), j->fp);
    else fputs("null", j->fp);
}

void cli_json_int(cli_json *j, const char *key, long v)
{
    json_key(j, key);
    fprintf(j->fp, "%ld", v);
}

void cli_json_bool(cli_json *j, const char *key, int v)
{
    json_key(j, key);
    fputs(v ? "true" : "false", j->fp);
}

void cli_json_str(cli_json *j, const char *key, const char *v)
{
    if (key) json_key(j, key);
    fputc('"', j->fp);
    for (const unsigned char *p = (const unsigned char *)v; *p; p++) {
        if (*p == '"' || *p == '\\') fprintf(j->fp, "\\%c", *p);
        else if (*p < 0x20) fprintf(j->fp, "\\u%04x", *p);
        else fputc(*p, j->fp);
    }
    fputc('"', j->fp);
}

/* The one place the vocabulary's key names are written (docs/json.md). */
static const char *const estimate_key[CLI_E_N] = {
    [CLI_E_VALUE] = "value",
    [CLI_E_SE] = "se",
    [CLI_E_SE_NAIVE] = "se_naive",
    [CLI_E_CI_LOW] = "ci_low",
    [CLI_E_CI_HIGH] = "ci_high",
    [CLI_E_UNCONSTRAINED] = "unconstrained",
    [CLI_E_SE_UNCONSTRAINED] = "se_unconstrained",
    [CLI_E_TRUTH] = "truth",
    [CLI_E_MEAN] = "mean",
    [CLI_E_SD] = "sd",
    [CLI_E_MEAN_SE] = "mean_se",
    [CLI_E_BIAS_SE] = "bias_se",
    [CLI_E_BIAS_SE_MC] = "bias_se_mc",
    [CLI_E_COVERAGE] = "coverage",
    [CLI_E_COVERAGE_CI_LOW] = "coverage_ci_low",
    [CLI_E_COVERAGE_CI_HIGH] = "coverage_ci_high",
    [CLI_E_Q95_ABS_T] = "q95_abs_t",
    [CLI_E_SHARE_AT_BOUND] = "share_at_bound",
    [CLI_E_CHANGE] = "change",
    [CLI_E_BIAS_PER_UNIT] = "bias_per_unit",
    [CLI_E_BETWEEN_GROUP_SD] = "between_group_sd",
    [CLI_E_Q] = "Q",
    [CLI_E_DATA_SE] = "data_se",
    [CLI_E_AT_BOUND] = "at_bound",
    [CLI_E_FIXED] = "fixed",
    [CLI_E_BIASED] = "biased",
    [CLI_E_UNDER_COVERED] = "under_covered",
    [CLI_E_DATA_WIDER] = "data_wider",
};

static const char *const axis_key[CLI_A_N] = {
    [CLI_A_SLOPE] = "slope",
    [CLI_A_INTERCEPT_MN] = "intercept_mN",
    [CLI_A_R2] = "R2",
    [CLI_A_MEASURED_MEAN_MN] = "measured_mean_mN",
    [CLI_A_MEASURED_SD_MN] = "measured_sd_mN",
    [CLI_A_FITTED_MEAN_MN] = "fitted_mean_mN",
    [CLI_A_FITTED_SD_MN] = "fitted_sd_mN",
    [CLI_A_PHI] = "phi",
    [CLI_A_SD_MN] = "sd_mN",
    [CLI_A_AR1] = "ar1",
};

const char *const cli_body_axis_name[3] = {"x_b", "y_b", "z_b"};
const char *const cli_coef_name[2] = {"C_Pa", "C_D0"};

void cli_est_set(cli_estimate *e, cli_estimate_key k, double v)
{
    e->has |= 1UL << k;
    e->v[k] = v;
}

void cli_json_estimate_fields(cli_json *j, const cli_estimate *e)
{
    for (int k = 0; k < CLI_E_N; k++) {
        if (!(e->has >> k & 1UL)) continue;
        if (k >= CLI_E_AT_BOUND) cli_json_bool(j, estimate_key[k], e->v[k] != 0.0);
        else cli_json_num(j, estimate_key[k], e->v[k]);
    }
}

void cli_json_estimate(cli_json *j, const char *name, const cli_estimate *e)
{
    cli_json_object(j, name);
    cli_json_estimate_fields(j, e);
    cli_json_close(j);
}

void cli_axes_set(cli_axes *a, int axis, cli_axis_key k, double v)
{
    a->has |= 1UL << k;
    a->v[axis][k] = v;
}

void cli_json_body_axes(cli_json *j, const cli_axes *a)
{
    cli_json_object(j, "body_axes");
    for (int ax = 0; ax < 3; ax++) {
        cli_json_object(j, cli_body_axis_name[ax]);
        for (int k = 0; k < CLI_A_N; k++)
            if (a->has >> k & 1UL) cli_json_num(j, axis_key[k], a->v[ax][k]);
        cli_json_close(j);
    }
    cli_json_close(j);
}

void cli_json_engine_options(cli_json *j, const bem_options *o)
{
    cli_json_int(j, "n_t", o->n_t);
    cli_json_int(j, "n_e", o->n_e);
    cli_json_num(j, "f_q", o->f_q);
    cli_json_bool(j, "flat_plate", o->flat_plate);
    cli_json_bool(j, "no_body_motion", o->no_body_motion);
}
