/*
 * The golden vectors of shared/golden (copied to tests/data/golden_*): sums,
 * ablations, another chord point, other N_t and N_e, the fit and a time
 * history, all computed by an independent implementation of MODEL.md. Every
 * number must agree to 1e-9 relative (1e-12 mN absolute near zero).
 */
#include <stdlib.h>
#include <string.h>

#include "bemfit/core/error.h"
#include "bemfit/core/numbers.h"
#include "bemfit/engine/blade.h"
#include "bemfit/fit/design.h"
#include "bemfit/fit/lsq.h"
#include "bemfit/fit/model.h"
#include "bemfit/io/csv.h"
#include "bemfit/io/dataset.h"
#include "bemfit/io/shipped.h"
#include "bemfit/io/table.h"
#include "bemfit/io/wing_table.h"
#include "bemfit/kin/wing.h"
#include "check.h"

#define REL 1e-9
#define ABS 1e-12

static char dir[4096];

static const char *path(const char *name)
{
    static char buf[8192];
    snprintf(buf, sizeof buf, "%s/%s", dir, name);
    return buf;
}

static bem_engine *engine(const bem_options *o, bem_wing_shape *shape)
{
    bem_error err = {0};
    if (bem_wing_shape_load(path("golden_wing.csv"), shape, &err) != BEM_OK) {
        fprintf(stderr, "%s\n", err.msg);
        exit(2);
    }
    bem_engine *e = bem_engine_new(o, shape, &err);
    if (!e) {
        fprintf(stderr, "%s\n", err.msg);
        exit(2);
    }
    return e;
}

/* The engine of the default options on the golden wing. */
static bem_engine *default_engine(bem_wing_shape *shape)
{
    bem_options o;
    bem_options_default(&o);
    return engine(&o, shape);
}

/* Index of a column of the current header of c, or -1. */
static long column(const bem_csv *c, const char *name)
{
    for (size_t i = 0; i < bem_csv_nfields(c); i++)
        if (strcmp(bem_csv_field(c, i, NULL), name) == 0) return (long)i;
    return -1;
}

static double field_num(const bem_csv *c, long i)
{
    double v = (double)NAN;
    size_t len;
    const char *s = bem_csv_field(c, (size_t)i, &len);
    bem_parse_double(s, len, &v);
    return v;
}

static void golden_sums(const char *file, const bem_options *o)
{
    bem_wing_shape shape;
    bem_engine *e = engine(o, &shape);
    bem_error err = {0};
    bem_input *in = bem_input_open(path("golden_wingbeats.csv"), NULL, NULL, &err);
    bem_csv *g = bem_csv_open(path(file), &err);
    CHECK(in && g, "%s: %s", file, err.msg);
    if (!in || !g) return;
    int got, gg;
    bem_csv_next(g, &gg, &err); /* header */
    long idx[64];
    const size_t nc = bem_sums_ncolumns();
    for (size_t k = 0; k < nc; k++) {
        const char *c = bem_sums_column(k);
        idx[k] = column(g, c);
        /* The independent implementation has no instruments (IPa_*, ID0_*). */
        const int instrument = !strncmp(c, "IPa_", 4) || !strncmp(c, "ID0_", 4);
        CHECK(idx[k] >= 0 || instrument, "%s: golden file lacks column %s", file, c);
    }
    long wb_col = column(g, "wingbeat");
    int rows = 0;
    for (;;) {
        bem_row row;
        CHECK(bem_input_next(in, &row, &got, &err) == BEM_OK, "%s", err.msg);
        bem_csv_next(g, &gg, &err);
        CHECK(got == gg, "%s: row counts differ", file);
        if (!got || !gg) break;
        rows++;
        bem_sums s;
        CHECK(bem_engine_sums(e, &row.wb, &s, &err) == BEM_OK, "%s", err.msg);
        CHECK(row.wingbeat == (long)field_num(g, wb_col), "%s: row order", file);
        for (size_t k = 0; k < nc; k++) {
            if (idx[k] < 0) continue;
            char what[128];
            snprintf(what, sizeof what, "%s row %d %s", file, rows, bem_sums_column(k));
            if (strcmp(bem_sums_column(k), "Fmeas_source") == 0) {
                CHECK(strcmp(bem_csv_field(g, (size_t)idx[k], NULL), bem_sums_source(&s)) == 0,
                      "%s", what);
                continue;
            }
            /* The golden files have no instrument columns (idx < 0 above). */
            CHECK_CLOSE(bem_sums_value(&s, NULL, k), field_num(g, idx[k]), REL, ABS, what);
        }
    }
    CHECK(rows == 24, "%s: %d rows, expected 24", file, rows);
    bem_csv_close(g);
    bem_input_close(in);
    bem_engine_free(e);
    bem_wing_shape_free(&shape);
}

/* Number after the key path (each key searched after the previous one). */
static double json_at(const char *text, const char *k1, const char *k2, const char *k3)
{
    const char *keys[3] = {k1, k2, k3}, *p = text;
    for (int i = 0; i < 3 && keys[i]; i++) {
        char pat[128];
        snprintf(pat, sizeof pat, "\"%s\"", keys[i]);
        p = strstr(p, pat);
        if (!p) return (double)NAN;
        p += strlen(pat);
    }
    p = strchr(p, ':');
    return p ? strtod(p + 1, NULL) : (double)NAN;
}

static char *slurp(const char *file)
{
    FILE *f = fopen(file, "rb");
    if (!f) return NULL;
    static char buf[1 << 16];
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    buf[n] = '\0';
    fclose(f);
    return buf;
}

static void golden_fit(void)
{
    bem_wing_shape shape;
    bem_engine *e = default_engine(&shape);
    bem_error err = {0};
    bem_dataset ds;
    CHECK(bem_dataset_load(path("golden_wingbeats.csv"), e, NULL, NULL, NULL, NULL, &ds, &err) ==
              BEM_OK, "%s", err.msg);
    /* The independent implementation fits by the paper's least squares. */
    bem_model spec = {.estimator = BEM_EST_OLS};
    bem_fit m;
    CHECK(bem_fit_dataset(&ds, &spec, &m, &err) == BEM_OK, "%s", err.msg);
    const char *j = slurp(path("golden_fit.json"));
    CHECK(j != NULL, "golden_fit.json missing");
    if (!j) return;
    CHECK_CLOSE(m.c_pa, json_at(j, "C_Pa", NULL, NULL), REL, 0, "C_Pa");
    CHECK_CLOSE(m.c_d0, json_at(j, "C_D0", NULL, NULL), REL, 0, "C_D0");
    CHECK(!m.c_d0_constrained, "C_D0 unexpectedly constrained");
    CHECK_CLOSE(m.mse, json_at(j, "MSE_mN2", NULL, NULL), REL, 0, "MSE");
    CHECK_CLOSE(m.se[0], json_at(j, "se_naive", "C_Pa", NULL), REL, 0, "se C_Pa");
    CHECK_CLOSE(m.se[1], json_at(j, "se_naive", "C_D0", NULL), REL, 0, "se C_D0");
    CHECK(m.n == 24 && m.n_clusters == 4 && ds.n_insect == 2, "counts %zu %zu %zu", m.n,
          m.n_clusters, ds.n_insect);
    static const char *const ax[3] = {"x_b", "y_b", "z_b"};
    for (int a = 0; a < 3; a++) {
        const bem_line_fit *l = &m.axis[a];
        const double got[7] = {l->slope, l->intercept, l->r2, l->x_mean, l->x_sd, l->y_mean, l->y_sd};
        static const char *const key[7] = {"slope", "intercept_mN", "R2", "measured_mean_mN",
                                           "measured_sd_mN", "fitted_mean_mN", "fitted_sd_mN"};
        for (int k = 0; k < 7; k++) {
            char what[64];
            snprintf(what, sizeof what, "%s %s", ax[a], key[k]);
            CHECK_CLOSE(got[k], json_at(j, "body_axes", ax[a], key[k]), REL, ABS, what);
        }
    }
    bem_dataset_free(&ds);
    bem_engine_free(e);
    bem_wing_shape_free(&shape);
}

/* A data set loaded without instruments (for least squares) has none, and
 * its sums are bitwise those loaded with them: the single sweep of
 * bem_engine_sums_start and the pair of bem_engine_sums_iv_start agree. */
static void golden_no_iv(void)
{
    bem_wing_shape shape;
    bem_engine *e = default_engine(&shape);
    bem_error err = {0};
    bem_dataset with, without;
    CHECK(bem_dataset_load(path("golden_wingbeats.csv"), e, NULL, NULL, NULL, NULL, &with,
                           &err) == BEM_OK, "%s", err.msg);
    CHECK(bem_dataset_load_no_iv(path("golden_wingbeats.csv"), e, NULL, NULL, NULL, NULL,
                                 &without, &err) == BEM_OK, "%s", err.msg);
    CHECK(with.iv != NULL && without.iv == NULL, "instruments %p, %p", (void *)with.iv,
          (void *)without.iv);
    CHECK(with.n == 24 && without.n == with.n, "rows %zu %zu", with.n, without.n);
    for (size_t i = 0; i < with.n && without.n == with.n; i++) {
        const bem_sums *a = &with.sums[i], *b = &without.sums[i];
        /* field by field: the struct's padding is not part of the sums */
        CHECK(!memcmp(a->pa, b->pa, sizeof a->pa) && !memcmp(a->d0, b->d0, sizeof a->d0) &&
                  !memcmp(a->am, b->am, sizeof a->am) &&
                  !memcmp(a->fmeas, b->fmeas, sizeof a->fmeas) &&
                  !memcmp(a->att_mean, b->att_mean, sizeof a->att_mean) &&
                  a->fmeas_from_file == b->fmeas_from_file && a->n_extra == b->n_extra,
              "row %zu: sums differ without the instruments", i);
    }
    bem_dataset_free(&with);
    bem_dataset_free(&without);
    bem_engine_free(e);
    bem_wing_shape_free(&shape);
}

/*
 * --estimator ols is bitwise the fit pinned in ols_pinned_*.json: `bemfit
 * fit --json` on the golden wingbeats (golden wing) and on a small simulated
 * set whose C_D0 is held at its bound (AR 0.8 noise, built-in wing), printed
 * in a form that reads back to the same double. First pinned from the fit
 * before the corrected estimator existed (main at 4549266); re-pinned when
 * the QR's column norms came from a sum of squares instead of a chain of
 * hypot (every value moved by at most 8.3e-15 relative), and when the fast
 * kernel's sines and cosines came from core/vecmath.c instead of libm (at most
 * 3.8e-15).
 */
static void pinned_ols(const char *data, const char *json, int golden_wing)
{
    bem_wing_shape shape;
    bem_engine *e;
    bem_error err = {0};
    if (golden_wing) {
        e = default_engine(&shape);
    } else {
        bem_options o;
        bem_options_default(&o);
        CHECK(bem_wing_shape_default(&shape, &err) == BEM_OK, "%s", err.msg);
        e = bem_engine_new(&o, &shape, &err);
    }
    bem_dataset ds;
    CHECK(e && bem_dataset_load(path(data), e, NULL, NULL, NULL, NULL, &ds, &err) == BEM_OK,
          "%s: %s", data, err.msg);
    const bem_model ols = {.estimator = BEM_EST_OLS}, iv = {0};
    bem_fit m, c;
    CHECK(bem_fit_dataset(&ds, &ols, &m, &err) == BEM_OK, "%s", err.msg);
    CHECK(bem_fit_dataset(&ds, &iv, &c, &err) == BEM_OK, "%s", err.msg);
    const char *j = slurp(path(json));
    CHECK(j != NULL, "%s missing", json);
    if (j) {
        const int constrained = strstr(j, "\"C_D0_constrained\": true") != NULL;
        CHECK(m.c_d0_constrained == constrained, "%s: C_D0 constrained %d", json, m.c_d0_constrained);
        struct {
            double got;
            const char *k1, *k2, *k3;
        } v[] = {{m.c_pa, "C_Pa", NULL, NULL},
                 {m.c_d0, "C_D0", NULL, NULL},
                 {m.mse, "MSE_mN2", NULL, NULL},
                 {m.se[0], "se_naive", "C_Pa", NULL},
                 {m.se[1], "se_naive", "C_D0", NULL},
                 {m.se_cluster[0], "se_cluster", "C_Pa", NULL},
                 {m.se_cluster[1], "se_cluster", "C_D0", NULL},
                 {m.cond, "condition_number", NULL, NULL},
                 {m.aic, "AIC", NULL, NULL},
                 {m.bic, "BIC", NULL, NULL}};
        for (size_t k = 0; k < sizeof v / sizeof v[0]; k++) {
            if (constrained && v[k].k2 && !strcmp(v[k].k2, "C_D0")) continue; /* null */
            const double want = json_at(j, v[k].k1, v[k].k2, v[k].k3);
            CHECK(v[k].got == want, "%s: %s %s: %.17g, pinned %.17g", json, v[k].k1,
                  v[k].k2 ? v[k].k2 : "", v[k].got, want);
        }
        static const char *const ax[3] = {"x_b", "y_b", "z_b"};
        static const char *const key[7] = {"slope", "intercept_mN", "R2", "measured_mean_mN",
                                           "measured_sd_mN", "fitted_mean_mN", "fitted_sd_mN"};
        for (int a = 0; a < 3; a++) {
            const bem_line_fit *l = &m.axis[a];
            const double got[7] = {l->slope, l->intercept, l->r2, l->x_mean, l->x_sd, l->y_mean,
                                   l->y_sd};
            for (int k = 0; k < 7; k++)
                CHECK(got[k] == json_at(j, "body_axes", ax[a], key[k]), "%s: %s %s: %.17g", json,
                      ax[a], key[k], got[k]);
        }
    }
    /* The default is not OLS, and its record of OLS is the OLS fit. */
    CHECK(c.estimator == BEM_EST_IVQD && c.c_pa != m.c_pa, "%s: default estimator", data);
    CHECK(c.ols.beta[0] == m.beta[0] && c.ols.beta[1] == m.beta[1] &&
              c.ols.se_cluster[0] == m.se_cluster[0] && c.ols.mse == m.mse,
          "%s: the OLS record of the default fit", data);
    bem_dataset_free(&ds);
    bem_engine_free(e);
    bem_wing_shape_free(&shape);
}

static void golden_history(void)
{
    bem_wing_shape shape;
    bem_engine *e = default_engine(&shape);
    bem_error err = {0};
    bem_input *in = bem_input_open(path("golden_wingbeats.csv"), NULL, NULL, &err);
    bem_csv *g = bem_csv_open(path("golden_history_row1.csv"), &err);
    CHECK(in && g, "%s", err.msg);
    if (!in || !g) return;
    bem_row row;
    int got;
    bem_input_next(in, &row, &got, &err);
    bem_history_step st[BEM_DEFAULT_STEPS];
    CHECK(bem_engine_history(e, &row.wb, 2.70, 0.15, 1, st, NULL, &err) == BEM_OK, "%s", err.msg);
    bem_csv_next(g, &got, &err);
    static const char *const kinds[3] = {"lift", "drag", "am"};
    long col[2][3][3], alpha[2], tot[3], scol = column(g, "s"), tcol = column(g, "t_ms");
    for (int w = 0; w < 2; w++) {
        char name[64];
        for (int k = 0; k < 3; k++)
            for (int i = 0; i < 3; i++) {
                snprintf(name, sizeof name, "%s_%c_%c", kinds[k], w ? 'L' : 'R', "xyz"[i]);
                col[w][k][i] = column(g, name);
                CHECK(col[w][k][i] >= 0, "history lacks %s", name);
            }
        snprintf(name, sizeof name, "alpha_mid_%c_deg", w ? 'L' : 'R');
        alpha[w] = column(g, name);
    }
    for (int i = 0; i < 3; i++) {
        char name[32];
        snprintf(name, sizeof name, "total_%c", "xyz"[i]);
        tot[i] = column(g, name);
    }
    int t = 0;
    for (; t < BEM_DEFAULT_STEPS; t++) {
        bem_csv_next(g, &got, &err);
        if (!got) break;
        CHECK_CLOSE(st[t].s, field_num(g, scol), REL, ABS, "s");
        CHECK_CLOSE(st[t].t * 1e3, field_num(g, tcol), REL, ABS, "t_ms");
        for (int w = 0; w < 2; w++) {
            const double *v[3] = {st[t].lift[w], st[t].drag[w], st[t].am[w]};
            for (int k = 0; k < 3; k++)
                for (int i = 0; i < 3; i++)
                    CHECK_CLOSE(v[k][i], field_num(g, col[w][k][i]), REL, ABS, "history force");
            CHECK_CLOSE(st[t].alpha_mid[w], field_num(g, alpha[w]), REL, ABS, "alpha_mid");
        }
        for (int i = 0; i < 3; i++) CHECK_CLOSE(st[t].total[i], field_num(g, tot[i]), REL, ABS, "total");
    }
    CHECK(t == BEM_DEFAULT_STEPS, "history has %d steps", t);
    bem_csv_close(g);
    bem_input_close(in);
    bem_engine_free(e);
    bem_wing_shape_free(&shape);
}

int main(int argc, char **argv)
{
    snprintf(dir, sizeof dir, "%s", argc > 1 ? argv[1] : "tests/data");
    bem_options o;
    bem_options_default(&o);
    golden_sums("golden_sums.csv", &o);
    o.flat_plate = 1;
    golden_sums("golden_sums_flat_plate.csv", &o);
    o.flat_plate = 0;
    o.no_body_motion = 1;
    golden_sums("golden_sums_no_body_motion.csv", &o);
    o.no_body_motion = 0;
    o.f_q = 0.6;
    golden_sums("golden_sums_chord_0.6.csv", &o);
    bem_options_default(&o);
    o.n_t = 37;
    o.n_e = 11;
    golden_sums("golden_sums_steps37_elements11.csv", &o);
    golden_fit();
    golden_no_iv();
    pinned_ols("golden_wingbeats.csv", "ols_pinned_golden.json", 1);
    pinned_ols("ols_pinned_ar08.csv.gz", "ols_pinned_ar08.json", 0);
    golden_history();
    return check_summary("test_golden");
}
