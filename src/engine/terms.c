/* Model terms beyond C_Pa and C_D0 (terms.h): parsing a term's text, and
 * its regressor per element and per wingbeat, for catalogue effects and user
 * expressions alike. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/core/error.h"
#include "bemfit/engine/effects.h"
#include "bemfit/engine/expr.h"
#include "bemfit/engine/terms.h"
#include "bemfit/kin/wingbeat.h"
#include "bemfit/core/constants.h"
#include "bemfit/core/quote.h"


/* Element-level variables, in the order of the value array that
 * element_vars fills. */
enum {
    V_RHO, V_U, V_ALPHA, V_WN, V_WC, V_C, V_R, V_RHAT, V_DR, V_LEN, V_T, V_F, V_S, V_TIME,
    V_PHI, V_PHI1, V_PHI2, V_THETA, V_THETA1, V_THETA2, V_OMEGA, V_OMEGA1, V_OMEGA2,
    V_PITCHRATE, V_AN, V_SEP, V_SEPD, V_SEPU, V_DOWN, V_TREV, V_SUP, V_CBAR, V_PI,
    V_N, V_EC = V_N + 3, V_ES = V_EC + 3, V_UVEC = V_ES + 3, V_VB = V_UVEC + 3,
    V_SPEED = V_VB + 3, N_ELEMENT_VALUES
};

#define S BEM_EXPR_SCALAR
#define VEC BEM_EXPR_VECTOR
static const bem_expr_var element_vars_table[] = {
    {"rho", S, V_RHO, "air density, kg m^-3"},
    {"U", S, V_U, "speed of the relative flow without its span component, m/s"},
    {"alpha", S, V_ALPHA, "angle of attack atan2(|w_n|, |w_c|), rad, 0..pi/2"},
    {"w_n", S, V_WN, "relative air velocity along the normal n, m/s"},
    {"w_c", S, V_WC, "relative air velocity along the chord axis e_c, m/s"},
    {"c", S, V_C, "chord of the element, m"},
    {"r", S, V_R, "span position of the element centre, m"},
    {"rhat", S, V_RHAT, "r / R"},
    {"dr", S, V_DR, "element width R / N_e, m"},
    {"R", S, V_LEN, "wing length, m"},
    {"T", S, V_T, "wingbeat period, s"},
    {"f", S, V_F, "wingbeat frequency 1/T, Hz"},
    {"s", S, V_S, "phase t/T, 0 at the start of the downstroke"},
    {"t", S, V_TIME, "time since the start of the wingbeat, s"},
    {"phi", S, V_PHI, "stroke angle of this wing, rad"},
    {"phi_dot", S, V_PHI1, "d phi/dt, rad/s"},
    {"phi_ddot", S, V_PHI2, "d2 phi/dt2, rad/s^2"},
    {"theta", S, V_THETA, "deviation angle, rad"},
    {"theta_dot", S, V_THETA1, "d theta/dt, rad/s"},
    {"theta_ddot", S, V_THETA2, "d2 theta/dt2, rad/s^2"},
    {"omega", S, V_OMEGA, "local pitch angle omega0 + omegar rhat, rad"},
    {"omega_dot", S, V_OMEGA1, "d omega/dt, rad/s"},
    {"omega_ddot", S, V_OMEGA2, "d2 omega/dt2, rad/s^2"},
    {"Omega", S, V_PITCHRATE, "pitch rate of the element about the span (pitch-up positive), rad/s"},
    {"a_n", S, V_AN, "acceleration of the mid-chord point along n, m/s^2"},
    {"sep", S, V_SEP, "wing-tip separation at the start of the current half-stroke, mean chords"},
    {"sep_down", S, V_SEPD, "wing-tip separation at the start of the downstroke, mean chords"},
    {"sep_up", S, V_SEPU, "wing-tip separation at the start of the upstroke, mean chords"},
    {"down", S, V_DOWN, "1 in the downstroke, 0 in the upstroke"},
    {"t_rev", S, V_TREV, "time since the last stroke reversal, s"},
    {"s_up", S, V_SUP, "phase of the upstroke start (the downstroke is s < s_up)"},
    {"cbar", S, V_CBAR, "mean chord of the wing, m"},
    {"pi", S, V_PI, "3.14159..."},
    {"n", VEC, V_N, "ventral normal of the element, lab axes"},
    {"e_c", VEC, V_EC, "chord axis (trailing to leading edge), lab axes"},
    {"e_s", VEC, V_ES, "span axis (hinge to tip), lab axes"},
    {"u", VEC, V_UVEC, "relative flow without its span component, lab axes, m/s"},
    {"V", VEC, V_VB, "mean body velocity of the wingbeat, lab axes, m/s"},
    {"speed", S, V_SPEED, "|V|, m/s"},
};

enum { W_V, W_SPEED = W_V + 3, W_VX, W_VY, W_VZ, W_M, W_F, W_T, W_RHO, W_LEN, W_CBAR, W_G0,
       W_SEPD, W_SEPU, W_PI, N_WINGBEAT_VALUES };
static const bem_expr_var wingbeat_vars_table[] = {
    {"V", VEC, W_V, "mean body velocity over the wingbeat, lab axes, m/s"},
    {"speed", S, W_SPEED, "|V|, m/s"},
    {"Vx", S, W_VX, "X component of V, m/s"},
    {"Vy", S, W_VY, "Y component of V, m/s"},
    {"Vz", S, W_VZ, "Z (vertical, up) component of V, m/s"},
    {"m", S, W_M, "body mass, kg"},
    {"f", S, W_F, "wingbeat frequency, Hz"},
    {"T", S, W_T, "wingbeat period, s"},
    {"rho", S, W_RHO, "air density, kg m^-3"},
    {"R", S, W_LEN, "wing length, m"},
    {"cbar", S, W_CBAR, "mean chord, m"},
    {"g0", S, W_G0, "9.81 m s^-2"},
    {"sep_down", S, W_SEPD, "wing-tip separation at the start of the downstroke, mean chords"},
    {"sep_up", S, W_SEPU, "wing-tip separation at the start of the upstroke, mean chords"},
    {"pi", S, W_PI, "3.14159..."},
};
#undef S
#undef VEC

const bem_expr_var *bem_term_variables(int wingbeat_level, size_t *n)
{
    if (wingbeat_level) {
        *n = sizeof wingbeat_vars_table / sizeof wingbeat_vars_table[0];
        return wingbeat_vars_table;
    }
    *n = sizeof element_vars_table / sizeof element_vars_table[0];
    return element_vars_table;
}

static void set3(double *dst, const double src[3]) { memcpy(dst, src, 3 * sizeof *dst); }

static void element_values(const bem_element_state *st, double *v)
{
    v[V_RHO] = st->rho, v[V_U] = st->U, v[V_ALPHA] = bem_element_state_alpha(st), v[V_WN] = st->w_n;
    v[V_WC] = st->w_c, v[V_C] = st->c, v[V_R] = st->r, v[V_RHAT] = st->r_hat, v[V_DR] = st->dr;
    v[V_LEN] = st->length, v[V_T] = st->period, v[V_F] = 1.0 / st->period, v[V_S] = st->s;
    v[V_TIME] = st->t;
    for (int i = 0; i < 3; i++) {
        v[V_PHI + i] = st->phi[i];
        v[V_THETA + i] = st->theta[i];
        v[V_OMEGA + i] = st->omega[i];
    }
    v[V_PITCHRATE] = st->pitch_rate, v[V_AN] = st->a_n;
    v[V_SEPD] = st->tip_sep[0], v[V_SEPU] = st->tip_sep[1];
    v[V_SEP] = st->downstroke ? st->tip_sep[0] : st->tip_sep[1];
    v[V_DOWN] = st->downstroke, v[V_TREV] = st->t_rev, v[V_SUP] = st->s_up, v[V_CBAR] = st->mean_chord, v[V_PI] = BEM_PI;
    set3(v + V_N, st->n);
    set3(v + V_EC, st->e_c);
    set3(v + V_ES, st->e_s);
    set3(v + V_UVEC, st->u);
    set3(v + V_VB, st->v_body);
    v[V_SPEED] = sqrt(st->v_body[0] * st->v_body[0] + st->v_body[1] * st->v_body[1] +
                      st->v_body[2] * st->v_body[2]);
}

static const struct {
    const char *name;
    bem_term_dir dir;
} dirs[] = {
    {"normal", BEM_DIR_NORMAL}, {"drag", BEM_DIR_DRAG}, {"lift", BEM_DIR_LIFT},
    {"span", BEM_DIR_SPAN},     {"chord", BEM_DIR_CHORD}, {"X", BEM_DIR_X},
    {"Y", BEM_DIR_Y},           {"Z", BEM_DIR_Z},         {"lab", BEM_DIR_LAB},
    {"wingbeat", BEM_DIR_WINGBEAT},
};

static int is_name_char(char c, int first)
{
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_' || (!first && c >= '0' && c <= '9');
}

void bem_term_clear(bem_term *t)
{
    if (!t) return;
    bem_expr_free(t->expr);
    free(t->text);
    memset(t, 0, sizeof *t);
}

int bem_term_is_wingbeat(const bem_term *t)
{
    if (t->catalogue) return bem_effect_info_of(t->effect)->level == BEM_EFFECT_WINGBEAT;
    return t->shape.kind == BEM_SHAPE_NONE && t->dir == BEM_DIR_WINGBEAT;
}

int bem_term_is_wagner(const bem_term *t)
{
    return t->catalogue ? t->effect == BEM_EFFECT_WAGNER : t->shape.kind == BEM_SHAPE_WAGNER;
}

static const char *trim(const char *s, size_t *len)
{
    while (*len && (*s == ' ' || *s == '\t')) s++, (*len)--;
    while (*len && (s[*len - 1] == ' ' || s[*len - 1] == '\t')) (*len)--;
    return s;
}

bem_status bem_term_parse(const char *spec, bem_term *out, bem_error *err)
{
    memset(out, 0, sizeof *out);
    const char *eq = strchr(spec, '=');
    size_t nlen = eq ? (size_t)(eq - spec) : strlen(spec);
    const char *name = trim(spec, &nlen);
    /* User text goes into messages quoted: a control character in an
     * argument must not break the one-line message. */
    char shown[BEM_QUOTE_MAX];
    bem_quote(spec, strlen(spec), shown);
    if (nlen == 0 || nlen >= BEM_TERM_NAME_MAX)
        return bem_error_set(err, BEM_ERR_FORMAT, "term '%s': expected NAME, NAME=fixed or "
                                                  "'NAME = EXPR @ DIRECTION'", shown);
    for (size_t i = 0; i < nlen; i++)
        if (!is_name_char(name[i], i == 0))
            return bem_error_set(err, BEM_ERR_FORMAT,
                                 "term '%s': column %zu: a term name is letters, digits and '_', "
                                 "starting with a letter",
                                 shown, (size_t)(name - spec) + i + 1);
    memcpy(out->name, name, nlen);
    out->name[nlen] = '\0';
    const char *rest = eq ? eq + 1 : NULL;
    size_t rlen = rest ? strlen(rest) : 0;
    const char *body = rest ? trim(rest, &rlen) : NULL;
    int effect = bem_effect_lookup(out->name);

    if (!rest || (rlen == 5 && !strncmp(body, "fixed", 5))) {
        if (effect < 0) {
            char known[512] = "";
            size_t len = 0;
            for (int k = 0; k < BEM_EFFECT_COUNT; k++)
                len += (size_t)snprintf(known + len, sizeof known - len, "%s%s", k ? ", " : "",
                                        bem_effect_info_of((bem_effect_id)k)->name);
            return bem_error_set(err, BEM_ERR_FORMAT,
                                 "term '%s': unknown catalogue term (known: %s; or define one as "
                                 "'NAME = EXPR @ DIRECTION')",
                                 out->name, known);
        }
        out->catalogue = 1;
        out->effect = (bem_effect_id)effect;
        if (rest) {
            out->fixed = 1;
            out->strength = bem_effect_info_of(out->effect)->realistic;
        }
        return BEM_OK;
    }
    if (effect >= 0)
        return bem_error_set(err, BEM_ERR_FORMAT,
                             "term '%s': the name belongs to a catalogue term; choose another",
                             out->name);
    const char *at = strrchr(body, '@');
    if (!at)
        return bem_error_set(err, BEM_ERR_FORMAT,
                             "term '%s': column %zu: expected '@ DIRECTION' after the expression",
                             out->name, (size_t)(body - spec) + rlen + 1);
    size_t dlen = strlen(at + 1);
    const char *dname = trim(at + 1, &dlen);
    int found = 0;
    for (size_t k = 0; k < sizeof dirs / sizeof dirs[0]; k++)
        if (strlen(dirs[k].name) == dlen && !strncmp(dirs[k].name, dname, dlen)) {
            out->dir = dirs[k].dir;
            found = 1;
        }
    if (!found) {
        char dir_shown[BEM_QUOTE_MAX];
        bem_quote(dname, dlen, dir_shown);
        return bem_error_set(err, BEM_ERR_FORMAT,
                             "term '%s': column %zu: unknown direction '%s' (normal, drag, lift, "
                             "span, chord, X, Y, Z, lab or wingbeat)",
                             out->name, (size_t)(dname - spec) + 1, dir_shown);
    }
    size_t elen = (size_t)(at - body);
    out->text = malloc(elen + 1);
    if (!out->text) return bem_error_set(err, BEM_ERR_NOMEM, "out of memory");
    memcpy(out->text, body, elen);
    out->text[elen] = '\0';
    size_t nv;
    const bem_expr_var *vars = bem_term_variables(out->dir == BEM_DIR_WINGBEAT, &nv);
    bem_error e2 = {0};
    out->expr = bem_expr_compile(out->text, vars, nv, &e2);
    if (!out->expr) {
        /* Report the column in the whole argument, not in the expression. */
        size_t col = 0;
        const char *msg = e2.msg;
        if (sscanf(e2.msg, "column %zu:", &col) == 1) msg = strchr(e2.msg, ':') + 2;
        bem_term_clear(out);
        return bem_error_set(err, e2.code, "term '%.*s': column %zu: %s", (int)nlen, name,
                             (size_t)(body - spec) + col, msg);
    }
    bem_expr_type want = out->dir == BEM_DIR_LAB || out->dir == BEM_DIR_WINGBEAT ? BEM_EXPR_VECTOR
                                                                                 : BEM_EXPR_SCALAR;
    if (bem_expr_result_type(out->expr) != want) {
        bem_status st = bem_error_set(
            err, BEM_ERR_FORMAT, "term '%s': %s", out->name,
            want == BEM_EXPR_VECTOR ? "with '@ lab' or '@ wingbeat' the expression must be a vector"
                                    : "the expression is a vector: give it the direction '@ lab'");
        bem_term_clear(out);
        return st;
    }
    return BEM_OK;
}

/* Unit vector of DIRECTION for one element (MODEL.md §6 notation). */
static void direction(bem_term_dir dir, const bem_element_state *st, double d[3])
{
    const double sgn = (st->w_n > 0) - (st->w_n < 0);
    memset(d, 0, 3 * sizeof *d);
    switch (dir) {
    case BEM_DIR_NORMAL:
        for (int i = 0; i < 3; i++) d[i] = sgn * st->n[i];
        break;
    case BEM_DIR_DRAG:
        if (st->U > 0)
            for (int i = 0; i < 3; i++) d[i] = st->u[i] / st->U;
        break;
    case BEM_DIR_LIFT: {
        /* The part of sign(w_n) n normal to the flow: the direction of l_P. */
        if (!(st->U > 0)) break;
        double uh[3], k = 0, m = 0;
        for (int i = 0; i < 3; i++) uh[i] = st->u[i] / st->U, k += sgn * st->n[i] * uh[i];
        for (int i = 0; i < 3; i++) d[i] = sgn * st->n[i] - k * uh[i], m += d[i] * d[i];
        m = sqrt(m);
        for (int i = 0; i < 3; i++) d[i] = m > 0 ? d[i] / m : 0.0;
        break;
    }
    case BEM_DIR_SPAN: memcpy(d, st->e_s, 3 * sizeof *d); break;
    case BEM_DIR_CHORD: memcpy(d, st->e_c, 3 * sizeof *d); break;
    case BEM_DIR_X: d[0] = 1; break;
    case BEM_DIR_Y: d[1] = 1; break;
    case BEM_DIR_Z: d[2] = 1; break;
    default: break;
    }
}

double bem_term_step(const bem_term *t, const bem_element_state *st, int *zero)
{
    *zero = 0;
    return !t->catalogue && t->shape.kind != BEM_SHAPE_NONE ? bem_effect_shaped_step(&t->shape, st, zero)
                                                            : 0.0;
}

int bem_term_step_varies(const bem_term *t)
{
    return !t->catalogue && bem_effect_shape_step_varies(&t->shape);
}

bem_shape_kind bem_term_batch_kind(const bem_term *t, double k_step)
{
    if (t->catalogue) return BEM_SHAPE_NONE;
    if (t->shape.kind == BEM_SHAPE_STALL) return BEM_SHAPE_STALL;
    return t->shape.kind == BEM_SHAPE_WAGNER && !isnan(k_step) ? BEM_SHAPE_WAGNER : BEM_SHAPE_NONE;
}

int bem_term_scales_pa(const bem_term *t)
{
    return !t->catalogue && bem_effect_shape_scales_pa(&t->shape);
}

void bem_term_element(const bem_term *t, const bem_element_state *st, double f[3])
{
    int zero;
    bem_term_element_at(t, st, bem_term_step(t, st, &zero), f);
}

void bem_term_element_at(const bem_term *t, const bem_element_state *st, double k_step, double f[3])
{
    if (t->catalogue) {
        bem_effect_element(t->effect, st, f);
        return;
    }
    if (t->shape.kind != BEM_SHAPE_NONE) {
        bem_effect_shaped_at(&t->shape, st, k_step, f);
        return;
    }
    f[0] = f[1] = f[2] = 0.0;
    if (t->dir == BEM_DIR_WINGBEAT) return;
    double v[N_ELEMENT_VALUES], out[3];
    element_values(st, v);
    bem_expr_eval(t->expr, v, out);
    if (t->dir == BEM_DIR_LAB) {
        memcpy(f, out, sizeof out);
        return;
    }
    double d[3];
    direction(t->dir, st, d);
    for (int i = 0; i < 3; i++) f[i] = out[0] * d[i];
}

void bem_term_wingbeat(const bem_term *t, const bem_element_state *st, const bem_wingbeat *wb,
                       double f[3])
{
    if (t->catalogue) {
        bem_effect_wingbeat(t->effect, st, f);
        return;
    }
    f[0] = f[1] = f[2] = 0.0;
    if (t->dir != BEM_DIR_WINGBEAT || t->shape.kind != BEM_SHAPE_NONE) return;
    double v[N_WINGBEAT_VALUES];
    set3(v + W_V, st->v_body);
    v[W_SPEED] = sqrt(st->v_body[0] * st->v_body[0] + st->v_body[1] * st->v_body[1] +
                      st->v_body[2] * st->v_body[2]);
    v[W_VX] = st->v_body[0], v[W_VY] = st->v_body[1], v[W_VZ] = st->v_body[2];
    v[W_M] = wb->mass, v[W_F] = 1.0 / st->period, v[W_T] = st->period, v[W_RHO] = st->rho;
    v[W_LEN] = st->length, v[W_CBAR] = st->mean_chord, v[W_G0] = BEM_G0;
    v[W_SEPD] = st->tip_sep[0], v[W_SEPU] = st->tip_sep[1], v[W_PI] = BEM_PI;
    bem_expr_eval(t->expr, v, f);
}

int bem_term_text_len(const bem_term *t)
{
    size_t n = t->text ? strlen(t->text) : 0;
    while (n > 0 && (t->text[n - 1] == ' ' || t->text[n - 1] == '\t')) n--;
    return (int)n;
}
