/* The shared part of hover and polar (single.h): coefficients,
 * wingbeat, engine and the hovering run. */
#include <string.h>

#include "bemfit/core/error.h"
#include "single.h"
#include "study.h"

int cli_single_run(const char *cmd, const cli_opts *o, int what, cli_single *s)
{
    memset(s, 0, sizeof *s);
    s->co = o->coef;
    if (cli_coef_resolve(cmd, o->p.data, &o->mo, &o->sub, o->p.quiet, &s->co) != CLI_OK)
        return CLI_DATA;
    if (cli_load_wingbeat(cmd, &o->wb, &s->one) != CLI_OK) return CLI_DATA;
    if (!(s->eng = cli_engine(cmd, &o->mo, &s->shape))) return CLI_DATA;
    bem_error err = {0};
    if (bem_hover_detail_run(s->eng, &s->one.wb[0], s->co.c_pa, s->co.c_d0, s->co.cov, what, &s->d,
                             &err) != BEM_OK)
        return cli_fail(cmd, &err);
    return CLI_OK;
}

void cli_single_free(cli_single *s)
{
    bem_hover_detail_free(&s->d);
    bem_engine_free(s->eng);
    bem_wing_shape_free(&s->shape);
    bem_wingbeat_set_free(&s->one);
}
