/* The blade-element engine as an object (blade.h): its options, its wing
 * shapes discretised once each and the names that select them, the
 * per-element arrays of a wingbeat's two sides, and the extra regressors it
 * is given (terms.h, effects.h). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/core/array.h"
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

static int cmp_name(const void *a, const void *b)
{
    return strcmp(((const bem_eng_name *)a)->name, ((const bem_eng_name *)b)->name);
}

/* bsearch's comparison: the key is the name itself. */
static int cmp_key(const void *key, const void *b)
{
    return strcmp(key, ((const bem_eng_name *)b)->name);
}

static void names_free(bem_eng_name *nm, size_t n)
{
    for (size_t k = 0; nm && k < n; k++) free(nm[k].name);
    free(nm);
}

void bem_engine_free(bem_engine *e)
{
    if (!e) return;
    bem_workers_free(e->workers);
    if (e->slots)
        for (int i = 1; i < e->opt.threads; i++) bem_engine_free(e->slots[i].eng);
    free(e->slots);
    bem_sampler_free(e->sampler);
    names_free(e->names, e->n_names);
    BEM_FREE(e->mem, e->shape_ok, e->chord, e->frozen_coef, e->kept, e->kept_bs, e->kept_b,
             e->kept_ws, e->kept_pitch, e);
}

/* Per-element arrays of one side for the current wingbeat, in side_mem. */
enum { SIDE_ARRAYS = 6 };

bem_engine *bem_eng_alloc(const bem_options *o, size_t n_shapes)
{
    bem_engine *e = calloc(1, sizeof *e);
    if (!e) return NULL;
    e->opt = *o;
    const size_t n = (size_t)o->n_e;
    e->n = n;
    e->n_shapes = n_shapes;
    e->sampler = bem_sampler_new(o->n_t);
    e->mem = malloc(((3 + 2 * SIDE_ARRAYS + 2 * n_shapes) * n + n_shapes + 14 * CHUNK) *
                    sizeof *e->mem);
    e->shape_ok = calloc(n_shapes, 1);
    e->chord = malloc(2 * n * sizeof *e->chord);
    if (!e->sampler || !e->mem || !e->shape_ok || !e->chord) {
        bem_engine_free(e);
        return NULL;
    }
    double *p = e->mem;
    double **per_element[] = {&e->r_hat, &e->rh, &e->r, &e->side_mem[0], &e->side_mem[1]};
    const size_t len[] = {n, n, n, SIDE_ARRAYS * n, SIDE_ARRAYS * n};
    for (size_t k = 0; k < sizeof per_element / sizeof *per_element; k++, p += len[k - 1])
        *per_element[k] = p;
    e->shape_c = p, p += n_shapes * n;
    e->shape_xle = p, p += n_shapes * n;
    e->shape_mean = p, p += n_shapes;
    double **per_chunk[] = {&e->cs,        &e->sn,       &e->wc,       &e->wn,
                            &e->an,        &e->ec_ref[0], &e->ec_ref[1], &e->ec_ref[2],
                            &e->n_ref[0],  &e->n_ref[1],  &e->n_ref[2], &e->wc2,
                            &e->wn2,       &e->an2};
    for (size_t k = 0; k < sizeof per_chunk / sizeof *per_chunk; k++, p += CHUNK)
        *per_chunk[k] = p;
    for (size_t i = 0; i < n; i++) {
        e->r_hat[i] = ((double)i + 0.5) / (double)n;
        e->rh[i] = o->flat_plate ? 0.5 : e->r_hat[i];
    }
    e->pitch_step = o->flat_plate ? 0.0 : 1.0 / (double)n;
    return e;
}

bem_engine *bem_engine_new_shapes(const bem_options *o, size_t n_shapes,
                                  const bem_wing_shape *const *shapes, bem_error *err)
{
    if (bem_options_check(o, err) != BEM_OK) return NULL;
    if (n_shapes < 1 || n_shapes > BEM_MAX_SHAPES) {
        bem_error_set(err, BEM_ERR_RANGE, "wing shapes: expected 1..%d of them, got %zu",
                      BEM_MAX_SHAPES, n_shapes);
        return NULL;
    }
    for (size_t k = 0; k < n_shapes; k++) {
        char where[48];
        snprintf(where, sizeof where, k ? "wing shape %zu" : "wing shape", k);
        if (shapes[k] && bem_wing_shape_check(shapes[k], where, err) != BEM_OK) return NULL;
    }
    bem_engine *e = bem_eng_alloc(o, n_shapes);
    if (!e) {
        bem_error_set(err, BEM_ERR_NOMEM, "out of memory allocating %d blade elements", o->n_e);
        return NULL;
    }
    for (size_t k = 0; k < n_shapes; k++) {
        if (!shapes[k]) continue;
        e->shape_ok[k] = 1;
        for (size_t i = 0; i < e->n; i++)
            bem_wing_shape_at(shapes[k], e->r_hat[i], &e->shape_c[k * e->n + i],
                              &e->shape_xle[k * e->n + i]);
        e->shape_mean[k] = bem_wing_shape_mean_chord(shapes[k]);
    }
    return e;
}

bem_engine *bem_engine_new(const bem_options *o, const bem_wing_shape *shape, bem_error *err)
{
    return bem_engine_new_shapes(o, 1, &shape, err);
}

bem_status bem_engine_name_shapes(bem_engine *e, size_t n, const char *const *names,
                                  const int (*shape)[2], bem_error *err)
{
    for (size_t k = 0; k < n; k++)
        for (int s = 0; s < 2; s++)
            if (shape[k][s] < 0 || (size_t)shape[k][s] >= e->n_shapes || !e->shape_ok[shape[k][s]])
                return bem_error_set(err, BEM_ERR_RANGE, "wing shape of '%s': no shape %d",
                                     names[k], shape[k][s]);
    bem_eng_name *nm = calloc(n ? n : 1, sizeof *nm);
    int ok = nm != NULL;
    for (size_t k = 0; ok && k < n; k++) {
        ok = (nm[k].name = malloc(strlen(names[k]) + 1)) != NULL;
        if (ok) strcpy(nm[k].name, names[k]);
        if (ok) memcpy(nm[k].shape, shape[k], sizeof nm[k].shape);
    }
    if (!ok) {
        names_free(nm, n);
        return bem_error_set(err, BEM_ERR_NOMEM, "out of memory for %zu wing shape names", n);
    }
    qsort(nm, n, sizeof *nm, cmp_name); /* for bem_engine_select's bsearch */
    for (size_t k = 1; k < n; k++)
        if (strcmp(nm[k - 1].name, nm[k].name) == 0) {
            bem_error_set(err, BEM_ERR_RANGE, "wing shapes: '%s' named twice", nm[k].name);
            names_free(nm, n);
            return BEM_ERR_RANGE;
        }
    names_free(e->names, e->n_names);
    e->names = nm;
    e->n_names = n;
    return BEM_OK;
}

int bem_engine_select(const bem_engine *e, const char *name, int shape[2])
{
    const bem_eng_name *hit =
        e->n_names ? bsearch(name, e->names, e->n_names, sizeof *e->names, cmp_key) : NULL;
    shape[0] = hit ? hit->shape[0] : 0;
    shape[1] = hit ? hit->shape[1] : 0;
    return hit || e->shape_ok[0];
}

const bem_options *bem_engine_options(const bem_engine *e) { return &e->opt; }

/* One side's per-element constants of wb with shape k, into the side's
 * arrays. The products are formed in the order of the plain formulas of
 * MODEL.md §4 and §6. */
static void side_begin(bem_engine *e, const bem_wingbeat *wb, int k, double *mem)
{
    const size_t n = e->n;
    const double R = wb->length, dr = R / e->opt.n_e, rho = wb->rho;
    const double *c_hat = e->shape_c + (size_t)k * n, *xle_hat = e->shape_xle + (size_t)k * n;
    double *xq = mem, *xa = mem + n, *x0 = mem + 2 * n, *x1 = mem + 3 * n, *kq = mem + 4 * n,
           *ka = mem + 5 * n;
    for (size_t i = 0; i < n; i++) {
        const double c = c_hat[i] * R, xle = xle_hat[i] * R;
        xq[i] = xle - e->opt.f_q * c;
        xa[i] = xle - BEM_ADDED_MASS_CHORD * c;
        x0[i] = xle;
        x1[i] = xle - c;
        kq[i] = 0.5 * rho * c * dr;
        ka[i] = -(BEM_PI / 4.0) * rho * c * c * dr;
    }
}

bem_status bem_eng_begin(bem_engine *e, const bem_wingbeat *wb, double *mean_chord,
                         bem_error *err)
{
    for (int s = 0; s < 2; s++) {
        const int k = wb->shape[s];
        if (k < 0 || (size_t)k >= e->n_shapes || !e->shape_ok[k])
            return bem_error_set(err, BEM_ERR_RANGE,
                                 k == 0 ? "no wing shape for this wingbeat's insect, and no "
                                          "default shape"
                                        : "wing shape %d: not in the engine",
                                 k);
    }
    const double R = wb->length;
    for (size_t i = 0; i < e->n; i++) e->r[i] = e->r_hat[i] * R;
    side_begin(e, wb, wb->shape[0], e->side_mem[0]);
    if (wb->shape[1] != wb->shape[0]) side_begin(e, wb, wb->shape[1], e->side_mem[1]);
    e->wb_shape[0] = wb->shape[0];
    e->wb_shape[1] = wb->shape[1];
    *mean_chord = 0.5 * (e->shape_mean[wb->shape[0]] + e->shape_mean[wb->shape[1]]);
    bem_eng_side(e, BEM_WING_R);
    return BEM_OK;
}

void bem_eng_side(bem_engine *e, bem_side side)
{
    const size_t n = e->n, k = (size_t)e->wb_shape[side];
    double *mem = e->side_mem[side == BEM_WING_L && e->wb_shape[1] != e->wb_shape[0]];
    e->c_hat = e->shape_c + k * n;
    e->xle_hat = e->shape_xle + k * n;
    e->xq = mem, e->xa = mem + n, e->x0 = mem + 2 * n;
    e->x1 = mem + 3 * n, e->kq = mem + 4 * n, e->ka = mem + 5 * n;
}

void bem_eng_copy_effects(bem_engine *to, const bem_engine *from)
{
    to->n_effects = from->n_effects;
    to->element_effects = from->element_effects;
    memcpy(to->terms, from->terms, sizeof to->terms);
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
    e->kept_n = 0; /* a kept sweep holds the layers and states of the terms before */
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
