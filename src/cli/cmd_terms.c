/* bemfit terms: the catalogue of terms and the variables of user terms,
 * printed from the tables the library uses, so the help cannot drift. */
#include <stdio.h>

#include "bemfit/engine/terms.h"
#include "cli.h"
#include "commands.h"

static const char usage[] =
    "Usage: bemfit terms\n"
    "\n"
    "List the catalogue terms (with their equations, units and realistic strengths) and\n"
    "the variables a user-defined term 'NAME = EXPR @ DIRECTION' may use, per element\n"
    "and per wingbeat. See docs/terms.md for the syntax.\n";

const cli_command cmd_terms_command = {
    "terms", cmd_terms, "the term catalogue and the variables of user-defined terms", usage,
    NULL, 0, 0, NULL, NULL};

int cmd_terms(char *cmd, struct cli_opts *o, void *arg)
{
    (void)cmd, (void)o, (void)arg; /* it takes no options but -q and -h */
    printf("Catalogue terms (--term NAME, or NAME=fixed for the realistic strength):\n");
    for (int k = 0; k < BEM_EFFECT_COUNT; k++) {
        const bem_effect_info *e = bem_effect_info_of((bem_effect_id)k);
        printf("  %-11s %s; strength in %s, realistic %g, physics predicts %s (%s)\n", e->name,
               e->summary, e->strength_unit, e->realistic,
               e->sign > 0 ? "> 0" : e->sign < 0 ? "< 0" : "either sign",
               e->level == BEM_EFFECT_ELEMENT ? "per element" : "per wingbeat");
    }
    printf("\nUser terms: --term 'NAME = EXPR @ DIRECTION'\n"
           "  DIRECTION per element: normal (sign(w_n) n), drag (along u), lift (normal to u),\n"
           "  span, chord, X, Y, Z (lab), or lab for a vector EXPR; 'wingbeat' evaluates a\n"
           "  vector EXPR once per wingbeat. EXPR is a force in N (SI units, radians).\n"
           "  Operators + - * / ^, comparisons, c ? a : b; functions sqrt exp log sin cos tan\n"
           "  atan atan2 abs sign min max pow if(c,a,b), norm dot cross; |x| is abs or norm.\n");
    for (int level = 0; level < 2; level++) {
        size_t n;
        const bem_expr_var *v = bem_term_variables(level, &n);
        printf("\n  Variables %s:\n", level ? "of '@ wingbeat' terms" : "per element and time step");
        for (size_t i = 0; i < n; i++)
            printf("    %-10s %-6s %s\n", v[i].name, v[i].type == BEM_EXPR_VECTOR ? "vector" : "",
                   v[i].doc);
    }
    return CLI_OK;
}
