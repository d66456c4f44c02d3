/* The per-wingbeat force table (forces.c). */
#ifndef BEMFIT_CLI_FORCES_H
#define BEMFIT_CLI_FORCES_H

#include <stdio.h>

#include "bemfit/fit/design.h"
#include "bemfit/io/dataset.h"

/* Per-wingbeat forces of a data set for a model and its coefficients (fitted
 * or given): ids, measured, model and residual force in lab and body axes
 * (mN), then the carried-through columns. */
void cli_write_wingbeat_forces(FILE *fp, const bem_dataset *ds, const bem_design *d,
                               const bem_model *m, const bem_fit *fit);

#endif
