/* What the term harnesses (fuzz_expr, fuzz_profile) check, shared: the
 * message of a --term argument that does not parse, and the evaluation of a
 * term that does. Include after fuzz.h. */
#ifndef BEMFIT_TESTS_FUZZ_TERM_CHECK_H
#define BEMFIT_TESTS_FUZZ_TERM_CHECK_H

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/engine/terms.h"

/* The input as a --term argument: a NUL-terminated copy (free it); NULL
 * when longer than max bytes (run.sh's -max_len) or out of memory. */
static inline char *term_argument(const uint8_t *data, size_t size, size_t max)
{
    char *spec = size <= max ? malloc(size + 1) : NULL;
    if (!spec) return NULL;
    memcpy(spec, data, size);
    spec[size] = '\0';
    return spec;
}

/* A printable one-line message that names a column inside the argument
 * when it gives one. */
static inline void check_term_message(const char *spec, const bem_error *err)
{
    require(err->msg[0] != '\0', "a failure without a message");
    for (const unsigned char *p = (const unsigned char *)err->msg; *p; p++)
        require(*p != '\n', "a message of more than one line");
    /* The message echoes the argument, so its column is checked only when
     * the echo cannot itself contain a "column N". Control bytes are
     * echoed as hex escapes such as \x1c, whose last digit can supply the
     * 'c', so any "olumn" in the argument rules the check out. */
    size_t col;
    const char *c = strstr(spec, "olumn") ? NULL : strstr(err->msg, "column ");
    if (c && sscanf(c, "column %zu", &col) == 1)
        require(col >= 1 && col <= strlen(spec) + 1, "a column outside the argument");
}

/* Any state: evaluation has no failure mode (types were checked). */
static inline void check_term_evaluates(const bem_term *t)
{
    bem_element_state st;
    memset(&st, 0, sizeof st);
    st.period = 5e-3, st.rho = 1.2, st.length = 0.011, st.mean_chord = 0.003, st.s_up = 0.5;
    st.U = 3.0, st.w_n = -1.0, st.w_c = 2.0, st.c = 0.003, st.r = 0.005, st.r_hat = 0.45;
    st.dr = 5.5e-4, st.n[2] = 1.0, st.e_c[0] = 1.0, st.e_s[1] = 1.0, st.u[0] = 2.0, st.u[2] = -1.0;
    st.v_body[0] = 0.5;
    bem_wingbeat wb;
    memset(&wb, 0, sizeof wb);
    wb.mass = 1.4e-4;
    double f[3];
    bem_term_element(t, &st, f);
    bem_term_wingbeat(t, &st, &wb, f);
}

#endif
