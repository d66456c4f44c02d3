/* Realism statistics of a simulated data set (`bemfit simulate --stats`,
 * simulate.h), and the base-model fit of its written table. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/core/array.h"
#include "sim_internal.h"

bem_status bem_sim_dataset(const bem_sim_data *d, const bem_options *o,
                           const bem_wing_shape *shape, bem_dataset *ds, bem_error *err)
{
    return bem_sim_dataset_with(d, o, NULL, 0, shape, ds, err);
}

bem_status bem_sim_dataset_with(const bem_sim_data *d, const bem_options *o,
                                const bem_effect_id *ids, int n_ids, const bem_wing_shape *shape,
                                bem_dataset *ds, bem_error *err)
{
    memset(ds, 0, sizeof *ds);
    const size_t n = d->n;
    const int rows = bem_dataset_alloc_rows(ds, n, BEM_ROWS_IV);
    bem_wingbeat *wb = malloc(n * sizeof *wb);
    bem_status st = BEM_OK;
    if (!rows || !wb) {

        st = bem_error_set(err, BEM_ERR_NOMEM, "simulate: out of memory");
        goto done;
    }
    for (size_t i = 0; i < n; i++) {
        const bem_sim_wingbeat *w = &d->wb[i];
        wb[i] = w->wb;
        ds->wingbeat[i] = w->wingbeat;
        ds->seq_id[i] = w->sequence;
        ds->insect_id[i] = w->insect;
        ds->prev[i] = i > 0 && d->wb[i - 1].sequence == w->sequence &&
                              d->wb[i - 1].wingbeat == w->wingbeat - 1
                          ? (long)i - 1
                          : -1;
    }
    ds->n_seq = (size_t)d->n_sequences;
    ds->n_insect = (size_t)d->n_insects;
    ds->kind = BEM_INPUT_WINGBEATS;
    st = bem_sim_sums_with(d, o, ids, n_ids, shape, ds->sums, err);
    if (st != BEM_OK) goto done;
    bem_options eo = *o;
    eo.threads = d->params.threads;
    bem_engine *e = bem_engine_new(&eo, shape, err);
    if (!e) {
        st = err ? err->code : BEM_ERR_NOMEM;
        goto done;
    }
    if (n_ids) st = bem_engine_set_effects(e, ids, n_ids, err);
    if (st == BEM_OK) st = bem_engine_sums_frozen_batch(e, n, wb, ds->iv, NULL, err);
    bem_engine_free(e);
done:
    free(wb);
    if (st != BEM_OK) bem_dataset_free(ds);
    return st;
}

/* ---- realism statistics ---- */

typedef struct {
    double n, mean, m2, min, max; /* Welford */
} running;

static void run_init(running *r) { *r = (running){0, 0, 0, INFINITY, -INFINITY}; }

static void run_add(running *r, double x)
{
    r->n += 1.0;
    const double dlt = x - r->mean;
    r->mean += dlt / r->n;
    r->m2 += dlt * (x - r->mean);
    r->min = fmin(r->min, x);
    r->max = fmax(r->max, x);
}

static bem_sim_summary run_summary(const running *r)
{
    bem_sim_summary s = {r->mean, r->n > 1.0 ? sqrt(r->m2 / (r->n - 1.0)) : 0.0, r->min, r->max};
    return s;
}

/* Share of the variance of x (per wingbeat) that lies between insects:
 * between-group sum of squares over the total. */
static double between_share(const bem_sim_data *d, const double *x)
{
    double *sum = calloc((size_t)d->n_insects, sizeof *sum), *cnt = calloc((size_t)d->n_insects, sizeof *cnt);
    if (!sum || !cnt) {
        free(sum);
        free(cnt);
        return (double)NAN;
    }
    double mean = 0.0;
    for (size_t i = 0; i < d->n; i++) {
        sum[d->wb[i].insect] += x[i];
        cnt[d->wb[i].insect] += 1.0;
        mean += x[i];
    }
    mean /= (double)d->n;
    double ss_b = 0.0, ss_t = 0.0;
    for (int k = 0; k < d->n_insects; k++)
        if (cnt[k] > 0.0) ss_b += cnt[k] * (sum[k] / cnt[k] - mean) * (sum[k] / cnt[k] - mean);
    for (size_t i = 0; i < d->n; i++) ss_t += (x[i] - mean) * (x[i] - mean);
    free(sum);
    free(cnt);
    return ss_t > 0.0 ? ss_b / ss_t : (double)NAN;
}

bem_status bem_sim_stats_compute(const bem_sim_data *d, const bem_wing_shape *shape,
                                 bem_sim_stats *s, bem_error *err)
{
    memset(s, 0, sizeof *s);
    s->n_wingbeats = d->n;
    s->n_insects = d->n_insects;
    s->n_sequences = d->n_sequences;
    double *x = malloc(d->n * sizeof *x);
    double *y = malloc(d->n * sizeof *y);
    bem_status st = BEM_OK;
    if (!x || !y) {
        st = bem_error_set(err, BEM_ERR_NOMEM, "simulate: out of memory");
        goto done;
    }
    running r;
    run_init(&r);
    for (int k = 0; k < d->n_sequences; k++) {
        run_add(&r, (double)d->seq[k].n);
        x[k] = (double)d->seq[k].n;
    }
    s->seq_length = run_summary(&r);
    qsort(x, (size_t)d->n_sequences, sizeof *x, bem_cmp_double);
    s->seq_length_median = d->n_sequences % 2 ? x[d->n_sequences / 2]
                                              : 0.5 * (x[d->n_sequences / 2 - 1] + x[d->n_sequences / 2]);
    running rm, rl;
    run_init(&rm);
    run_init(&rl);
    for (int k = 0; k < d->n_insects; k++) {
        run_add(&rm, d->insect[k].mass * 1e6);
        run_add(&rl, d->insect[k].length * 1e3);
    }
    s->mass_mg = run_summary(&rm);
    s->length_mm = run_summary(&rl);

    running rf, ra, rp, rr, rv, rc, rfb[3], rt[2], rnz[3];
    run_init(&rf), run_init(&ra), run_init(&rp), run_init(&rr), run_init(&rv), run_init(&rc);
    for (int k = 0; k < 3; k++) run_init(&rfb[k]), run_init(&rnz[k]);
    run_init(&rt[0]), run_init(&rt[1]);
    const double mc = bem_wing_shape_mean_chord(shape);
    double evals = 0.0;
    for (size_t i = 0; i < d->n; i++) {
        const bem_sim_wingbeat *w = &d->wb[i];
        x[i] = 1.0 / w->wb.period;
        y[i] = w->amplitude;
        run_add(&rf, x[i]);
        run_add(&ra, y[i]);
        run_add(&rp, w->sums.att_mean[1]);
        run_add(&rr, w->sums.att_mean[2]);
        run_add(&rv, bem_sim_norm3(w->v_mean));
        run_add(&rc, w->v_mean[2]);
        double fb[3], nb[3];
        bem_lab_to_body(w->sums.att_mean, w->f_meas, fb);
        bem_lab_to_body(w->sums.att_mean, w->noise, nb);
        for (int k = 0; k < 3; k++) run_add(&rfb[k], fb[k]), run_add(&rnz[k], nb[k]);
        bem_element_state es;
        bem_element_state_wingbeat(&es, &w->wb, mc, d->params.opt.n_t);
        run_add(&rt[0], es.tip_sep[0]);
        run_add(&rt[1], es.tip_sep[1]);
        s->mode_share[w->mode] += 1.0 / (double)d->n;
        s->max_evaluations = w->evaluations > s->max_evaluations ? w->evaluations : s->max_evaluations;
        evals += w->evaluations;
    }
    s->mean_evaluations = evals / (double)d->n;
    s->freq_hz = run_summary(&rf);
    s->amplitude_deg = run_summary(&ra);
    s->freq_between_share = between_share(d, x);
    s->amplitude_between_share = between_share(d, y);
    s->pitch_deg = run_summary(&rp);
    s->roll_deg = run_summary(&rr);
    s->speed_ms = run_summary(&rv);
    s->climb_ms = run_summary(&rc);
    for (int k = 0; k < 3; k++) {
        s->force_body[k] = run_summary(&rfb[k]);
        s->noise_realised[k] = run_summary(&rnz[k]).sd;
    }
    s->tip_sep[0] = run_summary(&rt[0]);
    s->tip_sep[1] = run_summary(&rt[1]);
    for (size_t i = 0; i < d->n; i++) x[i] = fabs(d->wb[i].sums.att_mean[2]);
    qsort(x, d->n, sizeof *x, bem_cmp_double);
    s->roll_abs_p95 = x[(size_t)floor(0.95 * (double)(d->n - 1))];

    bem_options o;
    bem_options_default(&o);
    bem_dataset ds;
    st = bem_sim_dataset(d, &o, shape, &ds, err);
    if (st != BEM_OK) goto done;
    const bem_model spec = {0};
    st = bem_fit_dataset(&ds, &spec, &s->fit, err);
    bem_dataset_free(&ds);
done:
    free(x);
    free(y);
    return st;
}
