/*
 * libFuzzer harness for the ${name=a:b:step} parameters of a user term
 * (bem_profile_expand, profile.h; docs/diagnose.md "Shapes"). The input is a
 * --term argument of diagnose. One that expands gives between 1 and
 * BEM_FAMILY_MAX members, each a parsed term that evaluates on any element
 * state, with every grid value finite and the family's count and names
 * consistent; one that does not gives a printable one-line message that
 * names a column inside the argument when it gives one, and no member left
 * allocated (the leak check sees it).
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/analysis/profile.h"

#define FUZZ_HARNESS "fuzz_profile"
#include "fuzz.h"
#include "term_check.h"

static bem_term members[BEM_FAMILY_MAX];

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *spec = term_argument(data, size, (1 << 16)); /* run.sh fuzzes up to -max_len */
    if (!spec) return 0;
    bem_family fam;
    bem_error err = {0};
    int n = -1;
    const int first = 7; /* the columns of the design's terms before the members */
    if (bem_profile_expand(spec, members, BEM_FAMILY_MAX, &n, first, &fam, &err) != BEM_OK) {
        check_term_message(spec, &err);
        require(n == 0, "a count of members beside a failure");
        free(spec);
        return 0;
    }
    require(bem_profile_is_family(spec), "members from an argument without ${");
    require(n >= 1 && n <= BEM_FAMILY_MAX && fam.n == n, "a member count outside 1..BEM_FAMILY_MAX");
    require(fam.n_params >= 1 && fam.n_params <= BEM_FAMILY_PARAMS, "a parameter count out of range");
    require(fam.first == first && !fam.chord, "the family's columns");
    require(fam.name[0] != '\0' && memchr(fam.name, '\0', sizeof fam.name), "the family's name");
    for (int g = 0; g < n; g++) {
        for (int k = 0; k < fam.n_params; k++) require(isfinite(fam.param[g][k]), "a grid value not finite");
        require(memchr(members[g].name, '\0', sizeof members[g].name) != NULL, "a member name unterminated");
        require(!strncmp(members[g].name, fam.name, strlen(fam.name)), "a member not named after its family");
        check_term_evaluates(&members[g]);
        bem_term_clear(&members[g]);
    }
    free(spec);
    return 0;
}
