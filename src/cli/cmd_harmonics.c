/* bemfit harmonics: tracked frames to the wingbeat table (analysis/harmonics.h). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "bemfit/analysis/harmonics.h"
#include "bemfit/core/array.h"
#include "bemfit/io/frames.h"
#include "bemfit/io/table_write.h"
#include "commands.h"
#include "groups.h"

static const char usage[] =
    "Usage: bemfit harmonics [OPTIONS] FRAMES\n"
    "\n"
    "Turn per-frame tracked kinematics (FORMAT.md, frame table) into the wingbeat table\n"
    "the other commands read, by the method of Walker & Taylor (2021, section 2.2):\n"
    "angles unwrapped, each sequence split into wingbeats at the minima of the smoothed\n"
    "mean angular speed of the two wing tips at the stroke reversals (each wingbeat\n"
    "from the start of a downstroke to the next), or at the boundaries of --wingbeats,\n"
    "and each wingbeat projected onto the harmonic basis of MODEL.md section 3 (Fourier\n"
    "series plus a cubic in s = t/T) by linear least squares through LAPACK.\n"
    "Frames with a missing value (empty or nan) are skipped for the variables missing;\n"
    "a wingbeat with too few frames for its basis, or whose segmentation fails, is\n"
    "reported by sequence and time and left out. Each row also carries t_start_ms,\n"
    "n_frames, n_missing, the RMS residual of every variable (rms_*) and the share of\n"
    "the angles' variation the series preserve (preserved); a summary goes to stderr.\n";

typedef struct {
    double fps;
    int order[BEM_NGROUPS];
    bem_cubic_mode cubic[BEM_NGROUPS];
    double cubic_alpha;
    const char *wingbeats;
} harmonics_own;

static void own_init(void *grp)
{
    harmonics_own *h = grp;
    bem_harmonics_options o;
    bem_harmonics_options_default(&o);
    memset(h, 0, sizeof *h);
    memcpy(h->order, o.order, sizeof h->order);
    memcpy(h->cubic, o.cubic, sizeof h->cubic);
    h->cubic_alpha = o.cubic_alpha;
}

/* Three integers "A,B,C" in lo..hi; 0 after the usage error. */
static int parse_three(const char *cmd, const char *opt, const char *v, long hi, const char *what,
                       int out[BEM_NGROUPS])
{
    const char *p = v;
    for (int g = 0; g < BEM_NGROUPS; g++) {
        char *end;
        const long k = strtol(p, &end, 10);
        if (end == p || k < 0 || k > hi || *end != (g + 1 < BEM_NGROUPS ? ',' : '\0')) {
            cli_usage_error(cmd, "%s: expected %s, got '%s'", opt, what, v);
            return 0;
        }
        out[g] = (int)k;
        p = end + 1;
    }
    return 1;
}

static int set_orders(const char *cmd, const char *opt, const char *v, void *grp)
{
    harmonics_own *h = grp;
    return parse_three(cmd, opt, v, 100, "three orders BODY,TIP,TWIST in 0..100", h->order);
}

static const char *const cubic_word[] = {"0", "1", "test"}; /* by bem_cubic_mode */

static int set_cubic(const char *cmd, const char *opt, const char *v, void *grp)
{
    harmonics_own *h = grp;
    const char *p = v;
    for (int g = 0; g < BEM_NGROUPS; g++) {
        const size_t len = strcspn(p, ",");
        int k = 0;
        while (k < 3 && !(strlen(cubic_word[k]) == len && !strncmp(p, cubic_word[k], len))) k++;
        if (k == 3 || p[len] != (g + 1 < BEM_NGROUPS ? ',' : '\0')) {
            cli_usage_error(cmd, "%s: expected three of 0, 1 or test as BODY,TIP,TWIST, got '%s'",
                            opt, v);
            return 0;
        }
        h->cubic[g] = (bem_cubic_mode)k;
        p += len + 1;
    }
    return 1;
}

static void show_cubic(const void *grp, char *buf, size_t size)
{
    const harmonics_own *h = grp;
    snprintf(buf, size, "%s,%s,%s", cubic_word[h->cubic[0]], cubic_word[h->cubic[1]],
             cubic_word[h->cubic[2]]);
}

static void show_orders(const void *grp, char *buf, size_t size)
{
    const harmonics_own *h = grp;
    snprintf(buf, size, "%d,%d,%d", h->order[0], h->order[1], h->order[2]);
}

static const cli_option harmonics_table[] = {
    {"--fps", 0, "F", "frame rate, when the time column is 'frame'", CLI_REAL,
     .off = offsetof(harmonics_own, fps), .lo = 0, .hi = 1e7, .open = CLI_OPEN_LO,
     .expect = "a frame rate > 0", .def = ""},
    {"--orders", 0, "B,T,W", "harmonic orders of the body variables, the wing-tip angles and\n"
     "the twist angles", CLI_CALL, .call = set_orders, .show = show_orders},
    {"--cubic", 0, "B,T,W", "1: the basis has the cubic in s (MODEL.md section 3), 0: Fourier\n"
     "only, p1..p3 written as 0; test: kept per variable and wingbeat only where a\n"
     "partial F test (--cubic-alpha) finds it. The cubic is nearly a combination of the\n"
     "harmonics over one period, so it amplifies tracking noise (docs/FORMAT.md)",
     CLI_CALL, .call = set_cubic, .show = show_cubic},
    {"--cubic-alpha", 0, "A", "level of the cubic's partial F test", CLI_REAL,
     .off = offsetof(harmonics_own, cubic_alpha), .lo = 0, .hi = 1, .open = CLI_OPEN_LO | CLI_OPEN_HI,
     .expect = "a level in (0, 1)"},
    {"--wingbeats", 0, "FILE", "known wingbeat boundaries instead of segmenting: columns\n"
     "sequence, period_ms and t_start_ms (without it, each sequence's wingbeats follow\n"
     "each other from t = 0, as in a table of 'bemfit simulate')",
     CLI_TEXT, .off = offsetof(harmonics_own, wingbeats), .file = CLI_FILE_IN},
};
static const cli_group harmonics_group = CLI_OWN_GROUP(harmonics_table, harmonics_own, own_init);
static const cli_use uses[] = {
    {&harmonics_group, NULL},
    {&cli_output_group, "--json --svg"},
    {&cli_model_group, "--wing --steps --elements --chord --flat-plate --no-body-motion --kernel"}};
const cli_command cmd_harmonics_command = {
    "harmonics", cmd_harmonics, "tracked frames to the wingbeat table (harmonic coefficients)",
    usage, CLI_USES(uses), 1, NULL, "a frame table, or '-' for stdin"};

/* The columns after the coefficients (FORMAT.md, frame table). */
enum { X_T0, X_NFRAMES, X_NMISSING, X_RMS, X_PRESERVED = X_RMS + BEM_NVAR, X_COUNT };

typedef struct {
    const bem_frames *f;
    const bem_harmonics_result *h;
    const char *const *extra_name;
    int threads;
} table_job;

static void record(const void *ctx, size_t i, bem_table_record *rec)
{
    const table_job *j = ctx;
    const bem_harmonic_wb *w = &j->h->wb[i];
    const bem_frame_seq *s = &j->f->seq[w->seq];
    snprintf(rec->insect, sizeof rec->insect, "%s", s->insect);
    snprintf(rec->sequence, sizeof rec->sequence, "%s", s->sequence);
    rec->wingbeat = w->wingbeat;
    rec->period_ms = w->period_ms;
    rec->mass_mg = s->mass_mg;
    rec->rho_kgm3 = s->rho_kgm3;
    rec->wing_length_mm = s->wing_length_mm;
    memcpy(rec->hinge_mm, s->hinge_mm, sizeof rec->hinge_mm);
    rec->wb = &w->wb;
    rec->n_extra = X_COUNT;
    rec->extra_name = j->extra_name;
    rec->extra[X_T0] = w->t_start_ms;
    rec->extra[X_NFRAMES] = w->n_frames;
    rec->extra[X_NMISSING] = w->n_missing;
    for (int v = 0; v < BEM_NVAR; v++)
        rec->extra[X_RMS + v] = w->rms[v] * (v <= BEM_VAR_Z ? 1e3 : 1.0);
    rec->extra[X_PRESERVED] = w->preserved;
}

static bem_status produce(const void *ctx, bem_write_fn write, void *write_ctx, bem_error *err)
{
    const table_job *j = ctx;
    return bem_table_write(j->h->n, record, j, "bemfit harmonics: harmonic coefficients of "
                           "tracked frames", j->threads, write, write_ctx, err);
}

/* Median and maximum of p[0..n-1] (scratch: n doubles). */
static void median_max(const double *p, size_t n, double *scratch, double *med, double *max)
{
    for (size_t i = 0; i < n; i++) scratch[i] = p[i];
    qsort(scratch, n, sizeof *scratch, bem_cmp_double);
    *med = scratch[n / 2];
    *max = scratch[n - 1];
}

static double seconds(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static void summary(const char *cmd, const bem_frames *f, const bem_harmonics_result *h,
                    const double t[4], int threads)
{
    cli_msg(cmd, "read in %.2f s, wingbeats found and projected in %.2f s, written in %.2f s "
                 "(%d threads)",
            t[1] - t[0], t[2] - t[1], t[3] - t[2], threads);
    cli_msg(cmd, "%zu frames in %zu sequences: %zu with a missing value, %zu angles unwrapped, "
                 "%zu outside whole wingbeats",
            f->n, f->n_seq, f->n_missing, f->n_unwrapped, h->n_outside);
    cli_msg(cmd, "%zu wingbeats written, %zu left out, %zu sequences without a wingbeat", h->n,
            h->n_left_out, h->n_seq_none);
    double *tmp = malloc(h->n * sizeof *tmp);
    if (!tmp) return;
    for (size_t i = 0; i < h->n; i++) tmp[i] = h->wb[i].preserved;
    qsort(tmp, h->n, sizeof *tmp, bem_cmp_double);
    if (h->n_cubic_tested)
        cli_msg(cmd, "cubic in s kept in %zu of %zu tested series (partial F test)",
                h->n_cubic_kept, h->n_cubic_tested);
    cli_msg(cmd, "variation of the angles preserved: median %.6f %%, lowest %.6f %%",
            100.0 * tmp[h->n / 2], 100.0 * tmp[0]);
    char line[512];
    size_t len = 0;
    for (int v = 0; v < BEM_NVAR && len < sizeof line; v++) {
        double *rms = malloc(h->n * sizeof *rms), med = 0, max = 0;
        if (!rms) break;
        for (size_t i = 0; i < h->n; i++) rms[i] = h->wb[i].rms[v] * (v <= BEM_VAR_Z ? 1e3 : 1.0);
        median_max(rms, h->n, tmp, &med, &max);
        free(rms);
        len += (size_t)snprintf(line + len, sizeof line - len, "%s %s %.3g (%.3g)",
                                v ? "," : "", bem_var_name((bem_var)v), med, max);
    }
    cli_msg(cmd, "RMS residual, median (largest), mm and deg:%s", line);
    free(tmp);
}

int cmd_harmonics(char *cmd, cli_opts *o, void *arg)
{
    harmonics_own *own = arg;
    bem_error err = {0};
    bem_frames f;
    bem_bounds b = {0};
    bem_harmonics_result h = {0};
    int rc = CLI_DATA;
    double t[4];
    t[0] = seconds();
    if (bem_frames_load(o->p.data, own->fps, cli_warn, cmd, &f, &err) != BEM_OK)
        return cli_fail(cmd, &err);
    if (own->wingbeats && bem_bounds_load(own->wingbeats, &b, &err) != BEM_OK) {
        cli_fail(cmd, &err);
        goto done;
    }
    t[1] = seconds();
    bem_harmonics_options ho;
    bem_harmonics_options_default(&ho);
    memcpy(ho.order, own->order, sizeof ho.order);
    memcpy(ho.cubic, own->cubic, sizeof ho.cubic);
    ho.cubic_alpha = own->cubic_alpha;
    ho.threads = o->mo.opt.threads;
    if (bem_harmonics(&f, own->wingbeats ? &b : NULL, &ho, cli_warn, cmd, &h, &err) != BEM_OK) {
        cli_fail(cmd, &err);
        goto done;
    }
    t[2] = seconds();
    char names[X_COUNT][40];
    const char *name_ptr[X_COUNT];
    snprintf(names[X_T0], sizeof names[0], "t_start_ms");
    snprintf(names[X_NFRAMES], sizeof names[0], "n_frames");
    snprintf(names[X_NMISSING], sizeof names[0], "n_missing");
    for (int v = 0; v < BEM_NVAR; v++) {
        char col[32];
        bem_frames_column((bem_var)v, col, sizeof col);
        snprintf(names[X_RMS + v], sizeof names[0], "rms_%s", col);
    }
    snprintf(names[X_PRESERVED], sizeof names[0], "preserved");
    for (int k = 0; k < X_COUNT; k++) name_ptr[k] = names[k];
    const table_job job = {&f, &h, name_ptr, ho.threads};
    if (!cli_write_produced(cmd, o->out.output, produce, &job)) goto done;
    t[3] = seconds();
    if (!o->p.quiet) summary(cmd, &f, &h, t, ho.threads);
    rc = CLI_OK;
done:
    bem_harmonics_free(&h);
    bem_bounds_free(&b);
    bem_frames_free(&f);
    return rc;
}
