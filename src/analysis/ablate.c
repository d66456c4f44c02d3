/* The ablations of the paper's table 1 on a user's data set. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/analysis/ablate.h"
#include "bemfit/analysis/chordscan.h"
#include "bemfit/analysis/subsample.h"
#include "bemfit/core/error.h"
#include "bemfit/engine/blade.h"
#include "bemfit/fit/model.h"
#include "bemfit/io/dataset.h"
#include "bemfit/kin/wing.h"
#include "bemfit/kin/wingbeat.h"

const char *bem_ablation_name(bem_ablation a)
{
    static const char *const names[BEM_ABL_COUNT] = {
        [BEM_ABL_FULL] = "full model",
        [BEM_ABL_NO_D0] = "no drag offset",
        [BEM_ABL_NO_D0_AM] = "no drag offset or added mass",
        [BEM_ABL_FLAT_PLATE] = "flat plate",
        [BEM_ABL_NO_BODY] = "no body motion",
        [BEM_ABL_CHORD_OPT] = "chord point optimised",
    };
    return (unsigned)a < BEM_ABL_COUNT ? names[a] : "?";
}

/* Wingbeats per batch between progress reports. */
#define BATCH 512

/* Sums of every wingbeat on options o, into out (ds->n), and their
 * instruments into iv (NULL: none) under the same options. */
static bem_status recompute(const bem_dataset *ds, const bem_wingbeat *wb, const bem_options *o,
                            const bem_wing_shape *shape, bem_sums *out, bem_sums *iv,
                            bem_progress_fn progress, void *pctx, size_t *done, bem_error *err)
{
    bem_engine *e = bem_engine_new(o, shape, err);
    if (!e) return err ? err->code : BEM_ERR_NOMEM;
    bem_status st = BEM_OK;
    for (size_t i = 0; i < ds->n && st == BEM_OK; i += BATCH) {
        const size_t m = ds->n - i < BATCH ? ds->n - i : BATCH;
        size_t bad = 0;
        st = iv ? bem_engine_sums_iv_batch(e, m, wb + i, out + i, iv + i, &bad, err)
                : bem_engine_sums_batch(e, m, wb + i, out + i, &bad, err);
        if (iv) bad /= 2; /* the wingbeat of its sums or its instruments */
        if (st != BEM_OK) bem_error_prefix(err, st, "ablation: wingbeat %zu", i + bad + 1);
        *done += m;
        if (progress) progress(pctx, *done);
    }
    bem_engine_free(e);
    return st;
}

/* Fit, subsample and fill one row; ds_sums is ds with the row's sums. */
static bem_status fill_row(const bem_dataset *dsv, const bem_model *spec,
                           const bem_subsample_opts *sub, bem_ablation_row *row, bem_error *err)
{
    bem_fit m;
    bem_subsample_result r;
    bem_status st = bem_subsample_fit(dsv, spec, sub, &m, &r, err);
    if (st != BEM_OK) {
        bem_subsample_free(&r);
        return st;
    }
    row->available = 1;
    row->c_pa = m.c_pa;
    row->c_d0 = m.c_d0;
    row->c_d0_constrained = m.c_d0_constrained;
    row->mse = m.mse;
    for (int ax = 0; ax < 3; ax++) row->r2[ax] = m.axis[ax].r2;
    row->n_param += spec->no_drag_offset ? 1 : 2;
    row->sd_pa = r.sd[BEM_COEF_PA];
    row->sd_d0 = spec->no_drag_offset ? (double)NAN : r.sd[BEM_COEF_D0];
    /* The draws themselves, for their distributions (the paper's fig. S3). */
    row->draw = r.draws > 0 ? malloc(2 * (size_t)r.draws * sizeof *row->draw) : NULL;
    if (r.draws > 0 && !row->draw) {
        bem_subsample_free(&r);
        return bem_error_set(err, BEM_ERR_NOMEM, "ablation: out of memory for the draws");
    }
    row->n_draw = r.draws;
    for (long k = 0; k < r.draws; k++) {
        row->draw[2 * k] = r.draw[(size_t)k * (size_t)r.p + BEM_COEF_PA];
        row->draw[2 * k + 1] =
            spec->no_drag_offset ? (double)NAN : r.draw[(size_t)k * (size_t)r.p + BEM_COEF_D0];
    }
    bem_subsample_free(&r);
    return BEM_OK;
}

void bem_ablation_free(bem_ablation_row rows[BEM_ABL_COUNT])
{
    for (int k = 0; k < BEM_ABL_COUNT; k++) {
        free(rows[k].draw);
        rows[k].draw = NULL;
        rows[k].n_draw = 0;
    }
}

bem_status bem_ablation_run(const bem_dataset *ds, const bem_wingbeat *wb,
                            const bem_ablation_opts *o, bem_progress_fn progress,
                            void *progress_ctx, bem_ablation_row rows[BEM_ABL_COUNT],
                            bem_error *err)
{
    for (int k = 0; k < BEM_ABL_COUNT; k++) {
        bem_ablation_row *r = &rows[k];
        memset(r, 0, sizeof *r);
        r->kind = (bem_ablation)k;
        r->f_q = o->base.f_q;
        r->c_pa = r->c_d0 = r->sd_pa = r->sd_d0 = r->mse = r->mse_change_pct = (double)NAN;
        for (int ax = 0; ax < 3; ax++) r->r2[ax] = (double)NAN;
    }
    const bem_model full = {.estimator = o->estimator},
                    no_d0 = {.no_drag_offset = 1, .estimator = o->estimator},
                    no_d0_am = {.no_drag_offset = 1, .no_added_mass = 1, .estimator = o->estimator};
    bem_status st = fill_row(ds, &full, &o->sub, &rows[BEM_ABL_FULL], err);
    if (st == BEM_OK) st = fill_row(ds, &no_d0, &o->sub, &rows[BEM_ABL_NO_D0], err);
    if (st == BEM_OK) st = fill_row(ds, &no_d0_am, &o->sub, &rows[BEM_ABL_NO_D0_AM], err);
    if (st != BEM_OK || !wb) goto finish;

    /* The kinematic ablations change the sums, not the measurement: the same
     * wingbeats on other engine options, fitted as the full model. */
    bem_sums *alt = malloc(ds->n * sizeof *alt), *alt_iv = malloc(ds->n * sizeof *alt_iv);
    if (!alt || !alt_iv) {
        free(alt);
        free(alt_iv);
        return bem_error_set(err, BEM_ERR_NOMEM, "ablation: out of memory");
    }
    bem_dataset view = *ds;
    view.sums = alt;
    view.iv = ds->iv ? alt_iv : NULL;
    size_t done = 0;
    for (int k = BEM_ABL_FLAT_PLATE; k <= BEM_ABL_CHORD_OPT && st == BEM_OK; k++) {
        bem_options opt = o->base;
        bem_ablation_row *row = &rows[k];
        if (k == BEM_ABL_FLAT_PLATE) opt.flat_plate = 1;
        if (k == BEM_ABL_NO_BODY) opt.no_body_motion = 1;
        if (k == BEM_ABL_CHORD_OPT) {
            double f = o->chord_opt;
            if (isnan(f)) {
                bem_chordscan_result cs;
                st = bem_chordscan_run(ds->n, wb, &o->base, o->shape, BEM_CHORDSCAN_STEP, 1, NULL,
                                       NULL, &cs, err);
                if (st != BEM_OK) break;
                f = cs.opt.f;
                bem_chordscan_free(&cs);
            }
            opt.f_q = f;
            row->n_param = 1; /* the reference point is fitted too */
        }
        row->f_q = opt.f_q;
        st = recompute(ds, wb, &opt, o->shape, alt, view.iv, progress, progress_ctx, &done, err);
        if (st == BEM_OK) st = fill_row(&view, &full, &o->sub, row, err);
    }
    free(alt);
    free(alt_iv);
finish:
    if (st != BEM_OK) return st;
    const double ref = rows[BEM_ABL_FULL].mse;
    for (int k = 0; k < BEM_ABL_COUNT; k++)
        if (rows[k].available) rows[k].mse_change_pct = 100.0 * (rows[k].mse - ref) / ref;
    return BEM_OK;
}
