/* Minimal assertion helpers for the test programs: every CHECK counts, failures are reported
 * with file, line and the values; main() returns tn_test_report(). */
#ifndef TN_TEST_H
#define TN_TEST_H
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

static int tn_test_checks = 0, tn_test_failures = 0;

#define CHECK(cond, ...)                                                                     \
    do {                                                                                     \
        tn_test_checks++;                                                                    \
        if (!(cond)) {                                                                       \
            tn_test_failures++;                                                              \
            fprintf(stderr, "%s:%d: CHECK(%s) failed: ", __FILE__, __LINE__, #cond);         \
            fprintf(stderr, __VA_ARGS__);                                                    \
            fputc('\n', stderr);                                                             \
        }                                                                                    \
    } while (0)

/* |actual - expected| <= tol_rel * |expected| + tol_abs */
#define CHECK_CLOSE(actual, expected, tol_rel, tol_abs)                                                    \
    do {                                                                                                   \
        double a_ = (actual), e_ = (expected);                                                             \
        CHECK(fabs(a_ - e_) <= (tol_rel) * fabs(e_) + (tol_abs), "%s = %.12g, expected %.12g (rel tol %g, abs tol %g)", \
              #actual, a_, e_, (double)(tol_rel), (double)(tol_abs));                                      \
    } while (0)

/* Fails the test (and stops it) on a non-OK status, printing the library's message. */
#define REQUIRE_OK(expr)                                                                     \
    do {                                                                                     \
        tn_status s_ = (expr);                                                               \
        if (s_ != TN_OK) {                                                                   \
            fprintf(stderr, "%s:%d: %s failed: %s\n", __FILE__, __LINE__, #expr, tn_last_error()); \
            exit(1);                                                                         \
        }                                                                                    \
    } while (0)

static inline int tn_test_report(const char *name)
{
    printf("%s: %d checks, %d failed\n", name, tn_test_checks, tn_test_failures);
    return tn_test_failures ? 1 : 0;
}
#endif
