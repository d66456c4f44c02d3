/*
 * The text form of a model (bem_model_parse, bem_model_format,
 * bem_model_names_of): round trips, errors located by column with the
 * nearest name, and the command-line flags giving the same bem_model as
 * the equivalent text.
 */
#include <string.h>

#include "bemfit/core/error.h"
#include "bemfit/engine/effects.h"
#include "bemfit/engine/terms.h"
#include "bemfit/fit/model.h"
#include "check.h"

static const char *const names[] = {"clapfling", "rotational", "lev", "wagner", "bodydrag",
                                    "amscale", "mine"};
static const int n_names = (int)(sizeof names / sizeof *names);

static int same_model(const bem_model *a, const bem_model *b)
{
    if (a->no_drag_offset != b->no_drag_offset || a->no_added_mass != b->no_added_mass ||
        a->n_terms != b->n_terms)
        return 0;
    for (int k = 0; k < a->n_terms; k++)
        if (a->term[k] != b->term[k] || a->fixed[k] != b->fixed[k] ||
            a->strength[k] != b->strength[k])
            return 0;
    return 1;
}

static void test_parse(void)
{
    bem_error err = {0};
    bem_model m;
    CHECK(bem_model_parse("base", names, n_names, &m, &err) == BEM_OK && m.n_terms == 0 &&
              !m.no_drag_offset && !m.no_added_mass,
          "base: %s", err.msg);
    CHECK(bem_model_parse("base-d0+lev+wagner=0.3", names, n_names, &m, &err) == BEM_OK,
          "parse: %s", err.msg);
    CHECK(m.no_drag_offset && !m.no_added_mass && m.n_terms == 2, "switches and terms");
    CHECK(m.term[0] == 2 && !m.fixed[0] && m.term[1] == 3 && m.fixed[1] && m.strength[1] == 0.3,
          "lev fitted, wagner fixed at 0.3");
    CHECK(bem_model_parse(" base-am-d0 + clapfling = fixed ", names, n_names, &m, &err) == BEM_OK,
          "blanks: %s", err.msg);
    CHECK(m.no_drag_offset && m.no_added_mass && m.n_terms == 1 && m.fixed[0] &&
              m.strength[0] == bem_effect_info_of(BEM_EFFECT_CLAPFLING)->realistic,
          "NAME=fixed takes the catalogue's strength");
    CHECK(bem_model_parse("base+lev=1e+3+wagner=-2.5e-1", names, n_names, &m, &err) == BEM_OK &&
              m.n_terms == 2 && m.strength[0] == 1000.0 && m.strength[1] == -0.25,
          "exponents with signs: %s", err.msg);
}

static void test_round_trip(void)
{
    const char *const texts[] = {"base", "base-d0", "base-am", "base-d0-am+lev",
                                 "base+clapfling+mine=0.3+wagner=1e-07", "base+amscale=-2.5"};
    for (size_t q = 0; q < sizeof texts / sizeof *texts; q++) {
        bem_error err = {0};
        bem_model a, b;
        char buf[256];
        CHECK(bem_model_parse(texts[q], names, n_names, &a, &err) == BEM_OK, "%s: %s", texts[q],
              err.msg);
        const size_t len = bem_model_format(&a, names, buf, sizeof buf);
        CHECK(len == strlen(buf) && !strcmp(buf, texts[q]), "format '%s' gives '%s'", texts[q], buf);
        CHECK(bem_model_parse(buf, names, n_names, &b, &err) == BEM_OK && same_model(&a, &b),
              "'%s' reads back", buf);
    }
    /* A strength with no short form, and the catalogue strength of =fixed. */
    bem_model a = {0}, b;
    bem_error err = {0};
    char buf[256], small[8];
    a.n_terms = 2, a.term[0] = 6, a.fixed[0] = 1, a.strength[0] = 0.1 + 0.2;
    a.term[1] = 0, a.fixed[1] = 1, a.strength[1] = bem_effect_info_of(BEM_EFFECT_CLAPFLING)->realistic;
    const size_t len = bem_model_format(&a, names, buf, sizeof buf);
    CHECK(bem_model_parse(buf, names, n_names, &b, &err) == BEM_OK && same_model(&a, &b),
          "'%s' reads back exactly", buf);
    CHECK(bem_model_format(&a, names, small, sizeof small) == len && strlen(small) == sizeof small - 1 &&
              !strncmp(small, buf, sizeof small - 1),
          "a short buffer: truncated, the full length returned");
}

static void check_error(const char *text, const char *want)
{
    bem_error err = {0};
    bem_model m;
    CHECK(bem_model_parse(text, names, n_names, &m, &err) == BEM_ERR_FORMAT && strstr(err.msg, want),
          "'%s': got '%s', want '%s'", text, err.msg, want);
}

static void test_errors(void)
{
    check_error("lev", "a model starts with 'base' (column 1)");
    check_error("  lev", "(column 3)");
    check_error("base-x", "expected 'base', 'base-d0' or 'base-am' (column 5)");
    check_error("base lev", "expected '+' and a term, or the end (column 6)");
    check_error("base+", "expected a term name after '+' (column 6)");
    check_error("base++lev", "expected a term name after '+' (column 6)");
    check_error("base+wagnr", "unknown term 'wagnr' (did you mean 'wagner'?) (column 6)");
    check_error("base+lev+ rotatoinal", "did you mean 'rotational'?) (column 11)");
    check_error("base+lev=", "expected 'fixed' or a strength (a number) after '=' (column 10)");
    check_error("base+lev=0.3x", "expected '+' and a term, or the end (column 13)");
    check_error("base+lev=fixd", "after '=' (column 10)");
    check_error("base+mine=fixed", "'mine' has no documented strength to fix");
    check_error("base+lev+wagner+lev", "term 'lev' is named twice (column 17)");
    bem_error err = {0};
    bem_model m;
    CHECK(bem_model_parse("base+lev", NULL, 0, &m, &err) == BEM_ERR_FORMAT &&
              strstr(err.msg, "no terms are defined (column 6)"),
          "no names: %s", err.msg);
}

static void test_names_of(void)
{
    bem_error err = {0};
    bem_model_names nm;
    CHECK(bem_model_names_of("base-d0 + lev + mine=0.5+wagner=fixed", &nm, &err) == BEM_OK &&
              nm.n == 3 && !strcmp(nm.name[0], "lev") && !strcmp(nm.name[1], "mine") &&
              !strcmp(nm.name[2], "wagner"),
          "names in order: %s", err.msg);
    CHECK(bem_model_names_of("base+", &nm, &err) == BEM_ERR_FORMAT && strstr(err.msg, "column 6"),
          "names_of checks the syntax: %s", err.msg);
}

/* --no-drag-offset --term lev --term wagner=fixed, as the commands build it,
 * against the text base-d0+lev+wagner=fixed. */
static void test_flags_equal_text(void)
{
    bem_error err = {0};
    const char *const args[] = {"lev", "wagner=fixed"};
    bem_model flags = {.no_drag_offset = 1}, text;
    for (int q = 0; q < 2; q++) {
        bem_term t = {0};
        CHECK(bem_term_parse(args[q], &t, &err) == BEM_OK, "--term %s: %s", args[q], err.msg);
        int k = 0;
        while (k < n_names && strcmp(names[k], t.name)) k++;
        CHECK(bem_model_add(&flags, k, t.fixed, t.strength, &err) == BEM_OK, "add: %s", err.msg);
        bem_term_clear(&t);
    }
    CHECK(bem_model_parse("base-d0+lev+wagner=fixed", names, n_names, &text, &err) == BEM_OK,
          "parse: %s", err.msg);
    CHECK(same_model(&flags, &text), "flags and text give the same model");
    CHECK(bem_model_add(&flags, 2, 0, 0.0, &err) == BEM_ERR_RANGE, "a term twice is refused");
}

int main(void)
{
    test_parse();
    test_round_trip();
    test_errors();
    test_names_of();
    test_flags_equal_text();
    return check_summary("test_model_spec");
}
