/*
 * libFuzzer harness for the strict JSON reader of the test tools
 * (tests/json_value.c), which json_check uses to validate every command's
 * --json: any input is read or refused with a message, never a crash, a
 * leak or unbounded recursion; a value read is one the reader can walk.
 */
#include <stdint.h>
#include <string.h>

#define FUZZ_HARNESS "fuzz_json"
#include "fuzz.h"

#include "../json_value.c"

static size_t walk(const json_value *v)
{
    size_t n = 1;
    for (size_t k = 0; k < v->n; k++) {
        if (v->kind == JSON_OBJECT) require(json_get(v, v->key[k]) == &v->item[k], "a key not found");
        n += walk(&v->item[k]);
    }
    return n;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char why[256] = "";
    json_value *v = json_parse((const char *)data, size, why, sizeof why);
    if (!v) {
        require(why[0] != '\0', "a refusal without a message");
        return 0;
    }
    require(walk(v) <= size + 1, "more values than bytes");
    json_free(v);
    return 0;
}
