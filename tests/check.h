/*
 * A minimal test harness: every check counts, failures say what and where,
 * and check_summary() prints the closing line "N passed, M failed" that
 * ctest logs show, returning the process exit status.
 */
#ifndef BEMFIT_TEST_CHECK_H
#define BEMFIT_TEST_CHECK_H

#include <math.h>
#include <stdio.h>

static int check_passed_, check_failed_;

#define CHECK(cond, ...)                                                   \
    do {                                                                   \
        if (cond) {                                                        \
            check_passed_++;                                               \
        } else {                                                           \
            check_failed_++;                                               \
            fprintf(stderr, "%s:%d: check failed: ", __FILE__, __LINE__);  \
            fprintf(stderr, __VA_ARGS__);                                  \
            fputc('\n', stderr);                                           \
        }                                                                  \
    } while (0)

/* |got - want| <= rel |want| + abs, reported with both values. */
#define CHECK_CLOSE(got, want, rel, abs_tol, what)                                           \
    do {                                                                                     \
        double g_ = (got), w_ = (want);                                                      \
        CHECK(fabs(g_ - w_) <= (rel) * fabs(w_) + (abs_tol),                                 \
              "%s: got %.17g, want %.17g (rel err %.3g)", (what), g_, w_,                   \
              fabs(g_ - w_) / (fabs(w_) > 0 ? fabs(w_) : 1.0));                               \
    } while (0)

static inline int check_summary(const char *name)
{
    printf("%s: %d passed, %d failed\n", name, check_passed_, check_failed_);
    return check_failed_ ? 1 : 0;
}

#endif
