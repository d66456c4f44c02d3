/*
 * Synthetic wingbeat tables with a known truth for the analysis tests:
 * insects -> flight sequences -> wingbeats, kinematics randomised around a
 * per-sequence wingbeat (tests/random_wingbeat.h), and the measured force
 * written as the Fx_mN, Fy_mN, Fz_mN columns (FORMAT.md):
 *
 *   F = C_Pa Sigma_Pa + C_D0 Sigma_D0 + Sigma_A + noise
 *
 * with the sums of a truth engine whose reference point is `chord`. The
 * noise has a per-sequence part and a per-wingbeat part, so that wingbeats
 * of a sequence share errors as in real recordings.
 */
#ifndef BEMFIT_TEST_SYNTH_H
#define BEMFIT_TEST_SYNTH_H

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "bemfit/core/error.h"
#include "bemfit/engine/blade.h"
#include "bemfit/io/shipped.h"
#include "bemfit/kin/wing.h"
#include "bemfit/kin/wingbeat.h"
#include "../random_wingbeat.h"

typedef struct {
    int insects, sequences, min_len, max_len;
    double c_pa, c_d0, chord;
    double noise_seq, noise_wb; /* mN, per lab axis */
    double jitter;              /* relative perturbation of the coefficients within a sequence */
    double twist;               /* scale of the random root-to-tip twist (1: random_wingbeat.h) */
    uint64_t seed;
} synth_opts;

static void synth_defaults(synth_opts *o)
{
    /* Real wings twist by some 20-40 deg root to tip: twice the random
     * wingbeat's amplitude (twist 2) gets there. */
    *o = (synth_opts){.insects = 6, .sequences = 60, .min_len = 4, .max_len = 12,
                      .c_pa = 2.70, .c_d0 = 0.15, .chord = 0.75,
                      .noise_seq = 0.02, .noise_wb = 0.05, .jitter = 0.05,
                      .twist = 2.0, .seed = 1};
}

static double synth_gauss(uint64_t *s)
{
    const double u = test_uniform(s, 1e-12, 1.0), v = test_uniform(s, 0.0, 1.0);
    return sqrt(-2.0 * log(u)) * cos(6.283185307179586 * v);
}

/* Write the table to path; returns the number of wingbeats, 0 on failure. */
static size_t synth_write(const char *path, const synth_opts *o)
{
    bem_wing_shape shape;
    bem_error err = {0};
    if (bem_wing_shape_default(&shape, &err) != BEM_OK) return 0;
    bem_options opt;
    bem_options_default(&opt);
    opt.f_q = o->chord;
    bem_engine *e = bem_engine_new(&opt, &shape, &err);
    FILE *fp = fopen(path, "w");
    size_t n = 0;
    if (!e || !fp) goto done;
    fputs("insect,sequence,wingbeat,period_ms,mass_mg,rho_kgm3,wing_length_mm,hinge_x_mm,"
          "hinge_y_mm,hinge_z_mm",
          fp);
    for (int v = 0; v < BEM_NVAR; v++) {
        fprintf(fp, ",%s_c0", bem_var_name((bem_var)v));
        for (int k = 1; k <= TEST_MAX_ORDER; k++)
            fprintf(fp, ",%s_a%d,%s_b%d", bem_var_name((bem_var)v), k, bem_var_name((bem_var)v), k);
        for (int k = 1; k <= 3; k++) fprintf(fp, ",%s_p%d", bem_var_name((bem_var)v), k);
    }
    fputs(",Fx_mN,Fy_mN,Fz_mN\n", fp);
    uint64_t s = o->seed * 0x9e3779b97f4a7c15ull + 12345;
    for (int g = 0; g < o->sequences; g++) {
        test_wingbeat base, t;
        test_random_wingbeat(&base, &s);
        for (int v = BEM_VAR_OMEGAR_R; v <= BEM_VAR_OMEGAR_L; v += BEM_VAR_OMEGAR_L - BEM_VAR_OMEGAR_R)
            for (int k = 0; k < 2 * TEST_MAX_ORDER + 4; k++) base.coef[v][k] *= o->twist;
        const int len = o->min_len + (int)(test_rng_next(&s) % (uint64_t)(o->max_len - o->min_len + 1));
        const int insect = g % o->insects;
        double bias[3];
        for (int a = 0; a < 3; a++) bias[a] = o->noise_seq * synth_gauss(&s);
        for (int w = 0; w < len; w++) {
            t = base;
            for (int v = 0; v < BEM_NVAR; v++) {
                t.wb.q[v].coef = t.coef[v];
                for (int k = 1; k < 2 * TEST_MAX_ORDER + 4; k++)
                    t.coef[v][k] *= 1.0 + o->jitter * synth_gauss(&s);
            }
            t.wb.period *= 1.0 + 0.02 * synth_gauss(&s);
            bem_sums sm;
            if (bem_engine_sums(e, &t.wb, &sm, &err) != BEM_OK) {
                n = 0;
                goto done;
            }
            fprintf(fp, "I%02d,I%02d-S%03d,%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g", insect,
                    insect, g, w + 1, t.wb.period * 1e3, t.wb.mass * 1e6, t.wb.rho,
                    t.wb.length * 1e3, t.wb.hinge[0] * 1e3, t.wb.hinge[1] * 1e3,
                    t.wb.hinge[2] * 1e3);
            for (int v = 0; v < BEM_NVAR; v++) {
                const int K = t.wb.q[v].order;
                const double *c = t.coef[v];
                fprintf(fp, ",%.17g", c[0]);
                for (int k = 1; k <= TEST_MAX_ORDER; k++)
                    fprintf(fp, ",%.17g,%.17g", k <= K ? c[2 * k - 1] : 0.0, k <= K ? c[2 * k] : 0.0);
                for (int k = 0; k < 3; k++) fprintf(fp, ",%.17g", c[2 * K + 1 + k]);
            }
            for (int a = 0; a < 3; a++) {
                const double f = o->c_pa * (sm.pa[0][a] + sm.pa[1][a]) +
                                 o->c_d0 * (sm.d0[0][a] + sm.d0[1][a]) + sm.am[0][a] + sm.am[1][a] +
                                 bias[a] + o->noise_wb * synth_gauss(&s);
                fprintf(fp, ",%.17g", f);
            }
            fputc('\n', fp);
            n++;
        }
    }
done:
    if (fp && fclose(fp) != 0) n = 0;
    bem_engine_free(e);
    bem_wing_shape_free(&shape);
    return n;
}

#endif
