/* Declarations shared by the simulator's modules (src/sim), not public. */
#ifndef BEMFIT_SIM_INTERNAL_H
#define BEMFIT_SIM_INTERNAL_H

#include "bemfit/sim/simulate.h"

/* Sums of the table as written under o with the effects ids[0..n_ids-1]:
 * the truth engine's when it computed exactly these (same options, same
 * effects in the same order, no kinematic noise), else evaluated afresh. */
bem_status bem_sim_sums_with(const bem_sim_data *d, const bem_options *o,
                             const bem_effect_id *ids, int n_ids, const bem_wing_shape *shape,
                             bem_sums *sums, bem_error *err);

#endif
