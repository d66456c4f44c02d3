/* The report's figure of the shape families' profiles (fig_profile.c). */
#ifndef BEMFIT_CLI_FIG_PROFILE_H
#define BEMFIT_CLI_FIG_PROFILE_H

#include "bemfit/plot/plot.h"
#include "diagnosis.h"

/* One panel per family of the screen on the base model: the in-sample MSE
 * drop and the member's own CV gain over the family's grid, the best point
 * marked; NULL when out of memory or without families. */
bem_plot *fig_profiles(const cli_diagnosis *dg);

#endif
