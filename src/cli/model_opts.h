/* Options shared by every command that evaluates the blade-element model
 * (model_opts.c). */
#ifndef BEMFIT_CLI_MODEL_OPTS_H
#define BEMFIT_CLI_MODEL_OPTS_H

#include "bemfit/engine/blade.h"
#include "bemfit/kin/wing.h"
#include "options.h"

typedef struct {
    bem_options opt;
    const char *wing; /* NULL: built-in Eristalis shape */
    int any;          /* 1 once any of them was given */
} cli_model_opts;

void cli_model_opts_init(cli_model_opts *m);
/* Try to consume one model option at a->i; 1 if consumed, 0 if not, -1 on a bad value. */
int cli_model_opts_parse(cli_args *a, cli_model_opts *m);
extern const char cli_model_opts_help[];
/* Load the wing of --wing, or the built-in one; 0 after printing the error. */
int cli_wing_shape(const char *cmd, const cli_model_opts *m, bem_wing_shape *shape);
/* Load the wing and build an engine; NULL after printing the error. */
bem_engine *cli_engine(const char *cmd, const cli_model_opts *m, bem_wing_shape *shape);

#endif
