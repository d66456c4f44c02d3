/* The simulated data written as a wingbeat table (simulate.h), through the
 * io writer on the library's worker threads. */
#include "bemfit/io/table_write.h"
#include "bemfit/sim/simulate.h"

static void sim_record(const void *ctx, size_t i, bem_table_record *rec)
{
    const bem_sim_data *d = ctx;
    const bem_sim_wingbeat *w = &d->wb[i];
    const bem_sim_insect *in = &d->insect[w->insect];
    bem_sim_insect_id(d, w->insect, rec->insect, sizeof rec->insect);
    bem_sim_sequence_id(d, w->sequence, rec->sequence, sizeof rec->sequence);
    rec->wingbeat = w->wingbeat;
    rec->period_ms = w->period_ms;
    rec->mass_mg = in->mass_mg;
    rec->rho_kgm3 = w->wb.rho;
    rec->wing_length_mm = in->length_mm;
    for (int k = 0; k < 3; k++) rec->hinge_mm[k] = in->hinge_mm[k];
    rec->wb = &w->wb;
}

bem_status bem_sim_write_table(const bem_sim_data *d, const char *comment, bem_write_fn write,
                               void *write_ctx, bem_error *err)
{
    return bem_table_write(d->n, sim_record, d, comment, d->params.threads, write, write_ctx, err);
}
