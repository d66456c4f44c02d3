/* What every fuzz harness shares: the libFuzzer entry point and the check
 * that turns a broken contract into a crash the fuzzer records. */
#ifndef BEMFIT_TESTS_FUZZ_H
#define BEMFIT_TESTS_FUZZ_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* FUZZ_HARNESS names the harness in the report; define it before including. */
static void require(int ok, const char *what)
{
    if (!ok) {
        fprintf(stderr, "%s: contract broken: %s\n", FUZZ_HARNESS, what);
        abort();
    }
}

#endif
