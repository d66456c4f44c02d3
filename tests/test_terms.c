/*
 * User-defined terms against known regressors: an expression that writes out
 * a catalogue equation, or the base terms of MODEL.md §6, must give the same
 * stroke-averaged sums to rounding, on randomised moving, twisted wingbeats.
 */
#include <string.h>

#include "bemfit/core/error.h"
#include "bemfit/engine/blade.h"
#include "bemfit/engine/effects.h"
#include "bemfit/engine/terms.h"
#include "bemfit/io/shipped.h"
#include "bemfit/kin/wing.h"
#include "check.h"
#include "random_wingbeat.h"

static bem_term parse(const char *spec)
{
    bem_term t;
    bem_error err = {0};
    CHECK(bem_term_parse(spec, &t, &err) == BEM_OK, "'%s': %s", spec, err.msg);
    return t;
}

static bem_term catalogue(const char *name)
{
    bem_term t;
    memset(&t, 0, sizeof t);
    t.catalogue = 1;
    t.effect = (bem_effect_id)bem_effect_lookup(name);
    snprintf(t.name, sizeof t.name, "%s", name);
    return t;
}

int main(void)
{
    bem_error err = {0};
    bem_wing_shape shape;
    CHECK(bem_wing_shape_default(&shape, &err) == BEM_OK, "%s", err.msg);
    bem_options o;
    bem_options_default(&o);
    bem_engine *e = bem_engine_new(&o, &shape, &err);
    enum { N = 9 };
    bem_term t[N] = {
        catalogue("lev"),
        parse("lev_u = 0.5*rho*U^2*c*dr*sin(alpha)^2*cos(alpha) @ normal"),
        catalogue("bodydrag"),
        parse("drag_u = -1e-3*|V|*V @ wingbeat"),
        catalogue("amscale"),
        parse("am_u = -(pi/4)*rho*c^2*dr*a_n*n @ lab"),
        parse("pa_u = 0.5*rho*c*dr*U*abs(w_n) @ normal"),
        parse("d0_u = 0.5*rho*c*dr*U^2 @ drag"),
        parse("ws_u = w_n*n + w_c*e_c - u @ lab"),
    };
    CHECK(bem_engine_set_terms(e, t, N, &err) == BEM_OK, "%s", err.msg);
    uint64_t rng = 7;
    double worst[5] = {0};
    for (int trial = 0; trial < 12; trial++) {
        test_wingbeat w;
        test_random_wingbeat(&w, &rng);
        bem_sums s;
        CHECK(bem_engine_sums(e, &w.wb, &s, &err) == BEM_OK, "%s", err.msg);
        for (int side = 0; side < 2; side++)
            for (int ax = 0; ax < 3; ax++) {
                const double scale = fabs(s.pa[side][0]) + fabs(s.pa[side][1]) + fabs(s.pa[side][2]);
                const double pairs[5][2] = {
                    {s.extra[0][side][ax], s.extra[1][side][ax]}, /* lev */
                    {s.extra[2][side][ax], s.extra[3][side][ax]}, /* body drag */
                    {s.extra[4][side][ax], s.extra[5][side][ax]}, /* added mass */
                    {s.pa[side][ax], s.extra[6][side][ax]},       /* Sigma_Pa */
                    {s.d0[side][ax], s.extra[7][side][ax]},       /* Sigma_D0 */
                };
                for (int k = 0; k < 5; k++)
                    worst[k] = fmax(worst[k], fabs(pairs[k][0] - pairs[k][1]) / (scale + 1e-300));
                CHECK(fabs(s.extra[4][side][ax] - s.am[side][ax]) <= 1e-12 * scale,
                      "amscale regressor is Sigma_A");
                /* the relative flow without its span part is exactly u */
                CHECK(fabs(s.extra[8][side][ax]) <= 1e-12 * (scale + 1), "u = w_n n + w_c e_c");
            }
    }
    static const char *const what[5] = {"lev", "bodydrag", "amscale", "Sigma_Pa", "Sigma_D0"};
    for (int k = 0; k < 5; k++) {
        printf("user term vs %s: worst relative difference %.2e\n", what[k], worst[k]);
        CHECK(worst[k] < 1e-12, "user term differs from %s by %.3g", what[k], worst[k]);
    }
    for (int k = 0; k < N; k++) bem_term_clear(&t[k]);
    bem_engine_free(e);
    bem_wing_shape_free(&shape);
    return check_summary("test_terms");
}
