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
#include "messages.h"
#include "model_opts.h"

const char cli_model_opts_help[] =
    "Model options:\n"
    "  --wing FILE        wing shape table (default: built-in Eristalis shape)\n"
    "  --steps N          time steps per wingbeat [default: 100]\n"
    "  --elements N       blade elements per wing [default: 20]\n"
    "  --chord F          chord fraction of the quasi-steady reference point [default: 0.75]\n"
    "  --flat-plate       mid-span pitch at every element (ablation)\n"
    "  --no-body-motion   hinge held still: wing motion relative to the body only (ablation)\n"
    "  --kernel NAME      'fast', or 'reference': every element through the plain point\n"
    "                     kinematics of MODEL.md section 5, slow, for checks [default: fast]\n"
    "  --threads N        threads over wingbeats, 1..256; results do not depend on it\n"
    "                     [default: OMP_NUM_THREADS if set, else the number of online cores]\n";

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

void cli_model_opts_init(cli_model_opts *m)
{
    bem_options_default(&m->opt);
    m->opt.threads = default_threads();
    m->wing = NULL;
    m->any = 0;
}

int cli_model_opts_parse(cli_args *a, cli_model_opts *m)
{
    const char *v = NULL;
    long n;
    int used = 1;
    if (cli_value(a, "--wing", &v)) {
        if (a->bad) return -1;
        m->wing = v;
    } else if (cli_value(a, "--steps", &v)) {
        if (a->bad || !cli_parse_int(a->cmd, "--steps", v, 1, 1000000, &n)) return -1;
        m->opt.n_t = (int)n;
    } else if (cli_value(a, "--elements", &v)) {
        if (a->bad || !cli_parse_int(a->cmd, "--elements", v, 1, 1000000, &n)) return -1;
        m->opt.n_e = (int)n;
    } else if (cli_value(a, "--chord", &v)) {
        if (a->bad || !cli_parse_double(a->cmd, "--chord", v, &m->opt.f_q)) return -1;
        if (m->opt.f_q < 0.0 || m->opt.f_q > 1.0) {
            cli_usage_error(a->cmd, "--chord: expected a chord fraction in [0, 1], got '%s'", v);
            return -1;
        }
    } else if (cli_flag(a, "--flat-plate")) {
        m->opt.flat_plate = 1;
    } else if (cli_flag(a, "--no-body-motion")) {
        m->opt.no_body_motion = 1;
    } else if (cli_value(a, "--kernel", &v)) {
        if (a->bad) return -1;
        if (strcmp(v, "fast") == 0) {
            m->opt.kernel = BEM_KERNEL_FAST;
        } else if (strcmp(v, "reference") == 0) {
            m->opt.kernel = BEM_KERNEL_REFERENCE;
        } else {
            cli_usage_error(a->cmd, "--kernel: expected 'fast' or 'reference', got '%s'", v);
            return -1;
        }
    } else if (cli_value(a, "--threads", &v)) {
        /* How, not what: it does not count as a model option in m->any. */
        if (a->bad || !cli_parse_int(a->cmd, "--threads", v, 1, BEM_MAX_THREADS, &n)) return -1;
        m->opt.threads = (int)n;
        return 1;
    } else {
        used = 0;
    }
    if (a->bad) return -1;
    if (used) m->any = 1;
    return used;
}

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
