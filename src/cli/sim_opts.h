/* Options shared by `bemfit simulate` and `bemfit power`: the size of the
 * data set, the truth model and the noise. */
#ifndef BEMFIT_SIM_OPTS_H
#define BEMFIT_SIM_OPTS_H

#include "bemfit/sim/simulate.h"
#include "cli.h"

typedef struct {
    bem_sim_params p;
    int have_insects, have_sequences, have_wingbeats;
} sim_opts;

#define SIM_STR_(x) #x
#define SIM_STR(x) SIM_STR_(x)
#define SIM_WB SIM_STR(BEM_SIM_WINGBEATS)
#define SIM_SEQ SIM_STR(BEM_SIM_SEQUENCES)

/* Help text, its defaults spelled from the constants the code uses. */
#define SIM_OPTS_HELP                                                                           \
    "\n"                                                                                         \
    "Data set and truth:\n"                                                                      \
    "  --seed N           random seed; the data are a function of the options alone\n"          \
    "                     [default: " SIM_STR(BEM_SIM_SEED) "]\n"                                \
    "  --wingbeats N      wingbeats in all, at least 2 per sequence [default: " SIM_WB "]\n"    \
    "  --sequences N      flight sequences [default: " SIM_SEQ ", or " SIM_SEQ "/" SIM_WB        \
    " of --wingbeats]\n"                                                                         \
    "  --insects N        individuals [default: " SIM_STR(BEM_SIM_INSECTS) ", or "               \
    SIM_STR(BEM_SIM_INSECTS) "/" SIM_SEQ " of the sequences]\n"                                 \
    "  --coef CPA,CD0     true coefficients [default: " SIM_STR(BEM_SIM_CPA) ","                 \
    SIM_STR(BEM_SIM_CD0) "]\n"                                                                   \
    "  --effect NAME[=S]  hide a catalogue effect at strength S (repeatable; S defaults to its\n" \
    "                     realistic strength): clapfling, rotational, lev, wagner, bodydrag,\n"  \
    "                     amscale (docs/effects.md)\n"                                           \
    "  --noise X,Y,Z      force noise sd in body axes, mN [default: " SIM_STR(BEM_SIM_NOISE_X) ","  \
    SIM_STR(BEM_SIM_NOISE_Y) "," SIM_STR(BEM_SIM_NOISE_Z) "]\n"                                  \
    "  --noise-ar PHI     AR(1) correlation of the noise between successive wingbeats of a\n"    \
    "                     sequence, 0 <= PHI < 1 [default: 0]\n"                                 \
    "  --kin-noise SD     measurement noise added to the written wing-angle coefficients,\n"    \
    "                     deg (the truth is computed without it) [default: 0]\n"

void sim_opts_init(sim_opts *so);
/* Consume one option at a->i: 1 if consumed, 0 if not, -1 on a bad value. */
int sim_opts_parse(cli_args *a, sim_opts *so);
/* The parameters, with the structure scaled to the paper's proportions for
 * what was not given and the truth engine from the model options, checked
 * (bem_sim_params_check). 0 after a usage error. */
int sim_opts_params(const char *cmd, const sim_opts *so, const cli_model_opts *mo,
                    bem_sim_params *p);

#endif
