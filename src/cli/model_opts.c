/* The options of every command that evaluates the blade-element model
 * (--wing, --steps, --elements, --chord, --flat-plate, --no-body-motion,
 * --kernel, --threads), and the wing and engine they build. */
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "bemfit/core/error.h"
#include "bemfit/core/numbers.h"
#include "bemfit/core/parallel.h"
#include "bemfit/engine/blade.h"
#include "bemfit/io/shipped.h"
#include "bemfit/io/wing_table.h"
#include "bemfit/kin/wing.h"
#include "groups.h"
#include "messages.h"
#include "model_opts.h"

/* The thread count when --threads is not given: OMP_NUM_THREADS (its first
 * entry, as OpenMP reads a nested list), else the online cores. */
static int default_threads(void)
{
    const char *env = getenv("OMP_NUM_THREADS");
    if (env && *env) {
        long n;
        size_t len = strcspn(env, ",");
        if (bem_parse_long(env, len, &n) == BEM_OK && n >= 1)
            return n > BEM_MAX_THREADS ? BEM_MAX_THREADS : (int)n;
    }
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    if (cores < 1) return 1;
    return cores > BEM_MAX_THREADS ? BEM_MAX_THREADS : (int)cores;
}

static void model_opts_init(void *grp)
{
    cli_model_opts *m = grp;
    bem_options_default(&m->opt);
    m->opt.threads = default_threads();
    m->wing = NULL;
    m->any = 0;
}

static int set_kernel(const char *cmd, const char *opt, const char *v, void *grp)
{
    cli_model_opts *m = grp;
    if (strcmp(v, "fast") == 0) {
        m->opt.kernel = BEM_KERNEL_FAST;
    } else if (strcmp(v, "reference") == 0) {
        m->opt.kernel = BEM_KERNEL_REFERENCE;
    } else {
        cli_usage_error(cmd, "%s: expected 'fast' or 'reference', got '%s'", opt, v);
        return 0;
    }
    return 1;
}

#define M(field) offsetof(cli_model_opts, field)
#define ANY CLI_GIVEN(cli_model_opts, any)
static const cli_option table[] = {
    {"--wing", 0, "FILE", "wing shape table", CLI_TEXT, .off = M(wing), .given = ANY,
     .def = "built-in Eristalis shape"},
    {"--steps", 0, "N", "time steps per wingbeat", CLI_INT, .off = M(opt.n_t), .lo = 1, .hi = 1000000,
     .given = ANY},
    {"--elements", 0, "N", "blade elements per wing", CLI_INT, .off = M(opt.n_e), .lo = 1,
     .hi = 1000000, .given = ANY},
    {"--chord", 0, "F", "chord fraction of the quasi-steady reference point", CLI_REAL,
     .off = M(opt.f_q), .lo = 0.0, .hi = 1.0, .expect = "a chord fraction in [0, 1]", .given = ANY},
    {"--flat-plate", 0, NULL, "mid-span pitch at every element (ablation)", CLI_FLAG,
     .off = M(opt.flat_plate), .given = ANY},
    {"--no-body-motion", 0, NULL, "hinge held still: wing motion relative to the body only "
     "(ablation)", CLI_FLAG, .off = M(opt.no_body_motion), .given = ANY},
    {"--kernel", 0, "NAME", "'fast', or 'reference': every element through the plain point\n"
     "kinematics of MODEL.md section 5, slow, for checks", CLI_CALL, .call = set_kernel,
     .given = ANY, .def = "fast"},
    /* How, not what: --threads does not count as a model option in any. */
    {"--threads", 0, "N", "threads over wingbeats; results do not depend on it", CLI_INT,
     .off = M(opt.threads), .lo = 1, .hi = BEM_MAX_THREADS,
     .def = "OMP_NUM_THREADS if set, else the number of online cores"},
};
#undef M
#undef ANY

const cli_group cli_model_group =
    CLI_GROUP("Blade-element options", table, cli_model_opts, model_opts_init,
              offsetof(cli_opts, mo));

int cli_wing_shape(const char *cmd, const cli_model_opts *m, bem_wing_shape *shape)
{
    bem_error err = {0};
    bem_status st = m->wing ? bem_wing_shape_load(m->wing, shape, &err)
                            : bem_wing_shape_default(shape, &err);
    if (st != BEM_OK) cli_fail(cmd, &err);
    return st == BEM_OK;
}

bem_engine *cli_engine(const char *cmd, const cli_model_opts *m, bem_wing_shape *shape)
{
    if (!cli_wing_shape(cmd, m, shape)) return NULL;
    bem_error err = {0};
    bem_engine *e = bem_engine_new(&m->opt, shape, &err);
    if (!e) cli_fail(cmd, &err);
    return e;
}
