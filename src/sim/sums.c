/* The blade-element sums of the data as written (simulate.h, sim_internal.h). */
#include <stdlib.h>
#include <string.h>

#include "sim_internal.h"

static int same_options(const bem_options *a, const bem_options *b)
{
    return a->n_t == b->n_t && a->n_e == b->n_e && a->f_q == b->f_q &&
           a->flat_plate == b->flat_plate && a->no_body_motion == b->no_body_motion &&
           a->kernel == b->kernel;
}

/* sim_internal.h */
bem_status bem_sim_sums_with(const bem_sim_data *d, const bem_options *o,
                             const bem_effect_id *ids, int n_ids, const bem_wing_shape *shape,
                             bem_sums *sums, bem_error *err)
{
    const bem_sim_params *p = &d->params;
    int reuse = p->kin_noise == 0.0 && same_options(o, &p->opt) && n_ids <= p->n_effects;
    for (int q = 0; reuse && q < n_ids; q++) reuse = ids[q] == p->effect[q];
    if (reuse) {
        for (size_t i = 0; i < d->n; i++) {
            sums[i] = d->wb[i].sums;
            sums[i].n_extra = n_ids;
            for (int q = n_ids; q < BEM_MAX_EFFECTS; q++) {
                sums[i].extra_id[q] = (bem_effect_id)0;
                memset(sums[i].extra[q], 0, sizeof sums[i].extra[q]);
            }
        }
        return BEM_OK;
    }
    bem_options eo = *o;
    eo.threads = p->threads;
    bem_engine *e = bem_engine_new(&eo, shape, err);
    if (!e) return err ? err->code : BEM_ERR_NOMEM;
    bem_wingbeat *wb = malloc(d->n * sizeof *wb);
    bem_status st = wb ? bem_engine_set_effects(e, ids, n_ids, err)
                       : bem_error_set(err, BEM_ERR_NOMEM, "simulate: out of memory");
    if (st == BEM_OK) {
        for (size_t i = 0; i < d->n; i++) wb[i] = d->wb[i].wb;
        st = bem_engine_sums_batch(e, d->n, wb, sums, NULL, err);
    }
    free(wb);
    bem_engine_free(e);
    return st;
}

bem_status bem_sim_sums(const bem_sim_data *d, const bem_options *o, const bem_wing_shape *shape,
                        bem_sums *sums, bem_error *err)
{
    return bem_sim_sums_with(d, o, NULL, 0, shape, sums, err);
}
