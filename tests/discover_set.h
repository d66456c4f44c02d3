/*
 * A simulated data set with the design diagnose screens: the base sums, every
 * catalogue regressor, the built-in shape families' members and the chord
 * family's sums, with the instruments of the default estimator (ivqd: the
 * same of each wingbeat's frozen-translation copy, and its predecessor in
 * its sequence), and optionally a user term hidden in the measured force
 * (its force added to F_meas at a strength). Shared by tests/test_discover.c
 * and the study program scripts/discover/discover.c.
 */
#ifndef BEMFIT_TESTS_DISCOVER_SET_H
#define BEMFIT_TESTS_DISCOVER_SET_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/analysis/diagnose.h"
#include "bemfit/analysis/profile.h"
#include "bemfit/engine/blade.h"
#include "bemfit/engine/effects.h"
#include "bemfit/engine/terms.h"
#include "bemfit/fit/design.h"
#include "bemfit/sim/simulate.h"
#include "ivqd_rows.h"

#define MAX_MEMBERS 64
typedef struct {
    bem_sim_data sim;
    bem_sums *sums, *iv;
    double *terms, *chord; /* each: the regressors, then their instruments */
    int *cluster;
    long *prev;
    const char *names[BEM_EFFECT_COUNT + MAX_MEMBERS];
    bem_term members[MAX_MEMBERS];
    bem_profile_spec prof;
    bem_design d;
} set;

static int make_set(set *s, const bem_sim_params *p, const bem_wing_shape *shape, bem_term *hide,
                    double hide_strength, int shapes)
{
    bem_error err = {0};
    memset(s, 0, sizeof *s);
    if (bem_simulate(p, shape, NULL, NULL, &s->sim, &err) != BEM_OK) {
        fprintf(stderr, "simulate: %s\n", err.msg);
        return 0;
    }
    const size_t n = s->sim.n;
    bem_term terms[BEM_MAX_EXTRA];
    memset(terms, 0, sizeof terms);
    int nt = 0;
    for (; nt < BEM_EFFECT_COUNT; nt++) {
        terms[nt].catalogue = 1;
        terms[nt].effect = (bem_effect_id)nt;
        snprintf(terms[nt].name, sizeof terms[nt].name, "%s", bem_effect_info_of((bem_effect_id)nt)->name);
        s->names[nt] = bem_effect_info_of((bem_effect_id)nt)->name;
    }
    const int hidden = hide ? nt : -1;
    if (hide) terms[nt++] = *hide;
    bem_options o;
    bem_options_default(&o);
    bem_engine *e = bem_engine_new(&o, shape, &err);
    if (!e || bem_engine_set_terms(e, terms, nt, &err) != BEM_OK) {
        fprintf(stderr, "engine: %s\n", err.msg);
        bem_engine_free(e);
        return 0;
    }
    /* The shape families: their member columns after the catalogue's. */
    int nm = 0;
    bem_profile_eval *pe = NULL;
    const bem_family *chord = NULL;
    if (shapes) {
        nm = bem_profile_builtin(s->members, MAX_MEMBERS, BEM_EFFECT_COUNT, 1, o.f_q, &s->prof);
        for (int q = 0; q < nm; q++) s->names[BEM_EFFECT_COUNT + q] = s->members[q].name;
        for (int f = 0; f < s->prof.n_families; f++)
            if (s->prof.fam[f].chord) chord = &s->prof.fam[f];
        pe = bem_profile_eval_new(&o, shape, s->members, nm, chord, &err);
        if (!pe) {
            fprintf(stderr, "profile: %s\n", err.msg);
            return 0;
        }
    }
    const size_t ncol = (size_t)(BEM_EFFECT_COUNT + nm), nc = chord ? (size_t)chord->n * 6 : 0;
    s->sums = calloc(2 * n, sizeof *s->sums);
    s->iv = s->sums ? s->sums + n : NULL;
    s->terms = malloc(2 * n * ncol * 3 * sizeof *s->terms);
    s->chord = chord ? malloc(2 * n * nc * sizeof *s->chord) : NULL;
    s->cluster = malloc(n * sizeof *s->cluster);
    s->prev = malloc(n * sizeof *s->prev);
    int ok = s->sums && s->terms && s->cluster && s->prev && (!chord || s->chord) &&
             ivqd_rows(e, &s->sim, s->sums, s->iv, s->prev, &err);
    for (size_t i = 0; i < n && ok; i++) {
        s->cluster[i] = s->sim.wb[i].sequence;
        for (int w = 0; w < 2 && ok; w++) { /* the wingbeat's columns, then their instruments */
            bem_sums *sm = w ? &s->iv[i] : &s->sums[i];
            double *tc = s->terms + ((size_t)w * n + i) * ncol * 3;
            for (int k = 0; k < nt; k++)
                for (int ax = 0; ax < 3; ax++) {
                    if (k != hidden) tc[(size_t)k * 3 + (size_t)ax] = ivqd_term(sm, k, ax);
                    else if (!w) sm->fmeas[ax] += hide_strength * ivqd_term(sm, k, ax);
                }
        }
        /* The members of the wingbeat and of its copy, in one pass. */
        double *tc = s->terms + i * ncol * 3 + BEM_EFFECT_COUNT * 3;
        if (pe && ok)
            ok = bem_profile_eval_pair(pe, &s->sim.wb[i].wb, tc, chord ? s->chord + i * nc : NULL,
                                       tc + n * ncol * 3, chord ? s->chord + (n + i) * nc : NULL,
                                       &err) == BEM_OK;
    }
    s->prof.chord_sums = s->chord;
    s->prof.chord_iv_sums = s->chord ? s->chord + n * nc : NULL;
    bem_profile_eval_free(pe);
    bem_engine_free(e);
    if (!ok) {
        fprintf(stderr, "sums: %s\n", err.msg);
        return 0;
    }
    s->d = (bem_design){.n = n, .sums = s->sums, .n_terms = (int)ncol, .term_names = s->names,
                        .terms = s->terms, .cluster = s->cluster,
                        .n_clusters = (size_t)s->sim.n_sequences, .iv = s->iv,
                        .iv_terms = s->terms + n * ncol * 3, .prev = s->prev};
    return 1;
}

static void free_set(set *s)
{
    bem_sim_data_free(&s->sim);
    free(s->sums);
    free(s->terms);
    free(s->chord);
    free(s->cluster);
    free(s->prev);
}

static const char *row_name(const set *s, const bem_screen_row *r)
{
    return r->term >= 0 ? s->names[r->term] : s->prof.fam[r->family].name;
}

#endif
