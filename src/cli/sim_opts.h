/* Options shared by `bemfit simulate` and `bemfit power`: the size of the
 * data set, the truth model and the noise. */
#ifndef BEMFIT_SIM_OPTS_H
#define BEMFIT_SIM_OPTS_H

#include "bemfit/simulate.h"
#include "cli.h"

typedef struct {
    bem_sim_params p;
    int have_insects, have_sequences, have_wingbeats;
} sim_opts;

#define SIM_OPTS_HELP                                                                           \
    "\n"                                                                                         \
    "Data set and truth:\n"                                                                      \
    "  --seed N           random seed; the data are a function of the options alone [default: 1]\n" \
    "  --wingbeats N      wingbeats in all, at least 2 per sequence [default: 26541]\n"          \
    "  --sequences N      flight sequences [default: 854, or 854/26541 of --wingbeats]\n"        \
    "  --insects N        individuals [default: 36, or 36/854 of the sequences]\n"               \
    "  --coef CPA,CD0     true coefficients [default: 2.70,0.15]\n"                              \
    "  --effect NAME[=S]  hide a catalogue effect at strength S (repeatable; S defaults to its\n" \
    "                     realistic strength): clapfling, rotational, lev, wagner, bodydrag,\n"  \
    "                     amscale (docs/effects.md)\n"                                           \
    "  --noise X,Y,Z      force noise sd in body axes, mN [default: 0.185,0.105,0.185]\n"        \
    "  --noise-ar PHI     AR(1) correlation of the noise between successive wingbeats of a\n"    \
    "                     sequence, 0 <= PHI < 1 [default: 0]\n"                                 \
    "  --kin-noise SD     measurement noise added to the written wing-angle coefficients,\n"    \
    "                     deg (the truth is computed without it) [default: 0]\n"

void sim_opts_init(sim_opts *so);
/* Consume one option at a->i: 1 if consumed, 0 if not, -1 on a bad value. */
int sim_opts_parse(cli_args *a, sim_opts *so);
/* The parameters, with the structure scaled to the paper's proportions for
 * what was not given and the truth engine from the model options. 0 after
 * a usage error. */
int sim_opts_params(const char *cmd, const sim_opts *so, const cli_model_opts *mo,
                    bem_sim_params *p);

#endif
