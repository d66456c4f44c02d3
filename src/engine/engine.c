/* The blade-element engine as an object (blade.h): its options, its
 * per-element arrays for a wing shape, and the extra regressors it is given
 * (terms.h, effects.h). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "engine_internal.h"

void bem_options_default(bem_options *o)
{
    o->n_t = BEM_DEFAULT_STEPS;
    o->n_e = BEM_DEFAULT_ELEMENTS;
    o->f_q = BEM_DEFAULT_CHORD;
    o->flat_plate = 0;
    o->no_body_motion = 0;
    o->kernel = BEM_KERNEL_FAST;
    o->threads = 1;
}

bem_status bem_options_check(const bem_options *o, bem_error *err)
{
    if (o->n_t < 1 || o->n_t > 1000000)
        return bem_error_set(err, BEM_ERR_RANGE, "steps: expected an integer in 1..1000000, got %d",
                             o->n_t);
    if (o->n_e < 1 || o->n_e > 1000000)
        return bem_error_set(err, BEM_ERR_RANGE,
                             "elements: expected an integer in 1..1000000, got %d", o->n_e);
    if (!(o->f_q >= 0.0 && o->f_q <= 1.0))
        return bem_error_set(err, BEM_ERR_RANGE,
                             "chord: expected a chord fraction in [0, 1], got %g", o->f_q);
    if (o->kernel != BEM_KERNEL_FAST && o->kernel != BEM_KERNEL_REFERENCE)
        return bem_error_set(err, BEM_ERR_RANGE, "kernel: expected fast or reference, got %d",
                             (int)o->kernel);
    if (o->threads < 1 || o->threads > BEM_MAX_THREADS)
        return bem_error_set(err, BEM_ERR_RANGE, "threads: expected an integer in 1..%d, got %d",
                             BEM_MAX_THREADS, o->threads);
    return BEM_OK;
}

void bem_engine_free(bem_engine *e)
{
    if (!e) return;
    bem_workers_free(e->workers);
    if (e->slots)
        for (int i = 1; i < e->opt.threads; i++) bem_engine_free(e->slots[i].eng);
    free(e->slots);
    bem_sampler_free(e->sampler);
    free(e->mem);
    free(e->chord);
    free(e);
}

/* An engine with its arrays allocated and the element centres set. */
bem_engine *bem_eng_alloc(const bem_options *o)
{
    bem_engine *e = calloc(1, sizeof *e);
    if (!e) return NULL;
    e->opt = *o;
    const size_t n = (size_t)o->n_e;
    e->n = n;
    e->sampler = bem_sampler_new(o->n_t);
    e->mem = malloc((11 * n + 11 * CHUNK) * sizeof *e->mem);
    e->chord = malloc(2 * n * sizeof *e->chord);
    if (!e->sampler || !e->mem || !e->chord) {
        bem_engine_free(e);
        return NULL;
    }
    double *p = e->mem;
    double **per_element[] = {&e->r_hat, &e->c_hat, &e->xle_hat, &e->rh, &e->r,
                              &e->xq,    &e->xa,    &e->x0,      &e->x1,
                              &e->kq,    &e->ka};
    for (size_t k = 0; k < sizeof per_element / sizeof *per_element; k++, p += n)
        *per_element[k] = p;
    double **per_chunk[] = {&e->cs,        &e->sn,       &e->wc,       &e->wn,
                            &e->an,        &e->ec_ref[0], &e->ec_ref[1], &e->ec_ref[2],
                            &e->n_ref[0],  &e->n_ref[1],  &e->n_ref[2]};
    for (size_t k = 0; k < sizeof per_chunk / sizeof *per_chunk; k++, p += CHUNK)
        *per_chunk[k] = p;
    for (size_t i = 0; i < n; i++) {
        e->r_hat[i] = ((double)i + 0.5) / (double)n;
        e->rh[i] = o->flat_plate ? 0.5 : e->r_hat[i];
    }
    e->pitch_step = o->flat_plate ? 0.0 : 1.0 / (double)n;
    return e;
}

bem_engine *bem_engine_new(const bem_options *o, const bem_wing_shape *shape, bem_error *err)
{
    if (bem_options_check(o, err) != BEM_OK) return NULL;
    if (bem_wing_shape_check(shape, "wing shape", err) != BEM_OK) return NULL;
    bem_engine *e = bem_eng_alloc(o);
    if (!e) {
        bem_error_set(err, BEM_ERR_NOMEM, "out of memory allocating %d blade elements", o->n_e);
        return NULL;
    }
    for (size_t i = 0; i < e->n; i++)
        bem_wing_shape_at(shape, e->r_hat[i], &e->c_hat[i], &e->xle_hat[i]);
    e->mean_chord_hat = bem_wing_shape_mean_chord(shape);
    return e;
}

const bem_options *bem_engine_options(const bem_engine *e) { return &e->opt; }

/* Per-element constants of one wingbeat. The products are formed in the
 * order of the plain formulas of MODEL.md §4 and §6. */
void bem_eng_begin(bem_engine *e, const bem_wingbeat *wb)
{
    const double R = wb->length, dr = R / e->opt.n_e, rho = wb->rho;
    for (size_t i = 0; i < e->n; i++) {
        const double c = e->c_hat[i] * R, xle = e->xle_hat[i] * R;
        e->r[i] = e->r_hat[i] * R;
        e->xq[i] = xle - e->opt.f_q * c;
        e->xa[i] = xle - BEM_ADDED_MASS_CHORD * c;
        e->x0[i] = xle;
        e->x1[i] = xle - c;
        e->kq[i] = 0.5 * rho * c * dr;
        e->ka[i] = -(BEM_PI / 4.0) * rho * c * c * dr;
    }
}

void bem_eng_copy_effects(bem_engine *to, const bem_engine *from)
{
    to->n_effects = from->n_effects;
    to->element_effects = from->element_effects;
    memcpy(to->terms, from->terms, sizeof to->terms);
    to->mean_chord_hat = from->mean_chord_hat;
}

bem_status bem_engine_set_terms(bem_engine *e, const bem_term *terms, int n, bem_error *err)
{
    if (n < 0 || n > BEM_MAX_EXTRA)
        return bem_error_set(err, BEM_ERR_RANGE, "terms: expected 0..%d of them, got %d",
                             BEM_MAX_EXTRA, n);
    for (int q = 0; q < n; q++) {
        if (terms[q].catalogue && !bem_effect_info_of(terms[q].effect))
            return bem_error_set(err, BEM_ERR_RANGE, "terms: unknown effect id %d",
                                 (int)terms[q].effect);
        for (int p = 0; p < q; p++)
            if (strcmp(terms[p].name, terms[q].name) == 0)
                return bem_error_set(err, BEM_ERR_RANGE, "terms: '%s' given twice", terms[q].name);
    }
    e->n_effects = n;
    e->element_effects = 0;
    memset(e->terms, 0, sizeof e->terms);
    for (int q = 0; q < n; q++) {
        e->terms[q] = terms[q];
        if (!bem_term_is_wingbeat(&terms[q])) e->element_effects = 1;
    }
    if (e->slots)
        for (int i = 1; i < e->opt.threads; i++) bem_eng_copy_effects(e->slots[i].eng, e);
    return BEM_OK;
}

bem_status bem_engine_set_effects(bem_engine *e, const bem_effect_id *ids, int n, bem_error *err)
{
    if (n < 0 || n > BEM_MAX_EFFECTS)
        return bem_error_set(err, BEM_ERR_RANGE, "effects: expected 0..%d of them, got %d",
                             BEM_MAX_EFFECTS, n);
    bem_term t[BEM_MAX_EFFECTS];
    memset(t, 0, sizeof t);
    for (int q = 0; q < n; q++) {
        const bem_effect_info *info = bem_effect_info_of(ids[q]);
        if (!info)
            return bem_error_set(err, BEM_ERR_RANGE, "effects: unknown effect id %d", (int)ids[q]);
        t[q].catalogue = 1;
        t[q].effect = ids[q];
        snprintf(t[q].name, sizeof t[q].name, "%s", info->name);
    }
    return bem_engine_set_terms(e, t, n, err);
}
