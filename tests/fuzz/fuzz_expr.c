/*
 * libFuzzer harness for the term parser (bem_term_parse, and through it the
 * expression compiler of expr.h). The input is a --term argument. A spec
 * that parses must evaluate without failing on any element state; a spec
 * that does not must come with a printable one-line message that names a
 * column inside the argument when it gives one.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/engine/terms.h"

#define FUZZ_HARNESS "fuzz_expr"
#include "fuzz.h"
#include "term_check.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *spec = term_argument(data, size, (1 << 20)); /* run.sh fuzzes up to -max_len */
    if (!spec) return 0;
    bem_term t;
    bem_error err = {0};
    if (bem_term_parse(spec, &t, &err) != BEM_OK) {
        check_term_message(spec, &err);
        free(spec);
        return 0;
    }
    check_term_evaluates(&t);
    bem_term_clear(&t);
    free(spec);
    return 0;
}
