/* Minimal test harness shared by every unit test binary.
 * Each CHECK prints the failing expression with file:line; the binary ends
 * with the plain closing line "N passed, N failed" and exits non-zero on failure. */
#ifndef WSP_TESTS_CHECK_H
#define WSP_TESTS_CHECK_H

#include <stdio.h>
#include <math.h>

static int check_passed_;
static int check_failed_;

#define CHECK(cond)                                                                  \
    do {                                                                             \
        if (cond) {                                                                  \
            check_passed_++;                                                         \
        } else {                                                                     \
            check_failed_++;                                                         \
            printf("FAIL %s:%d: %s\n", __FILE__, __LINE__, #cond);                   \
        }                                                                            \
    } while (0)

/* |a - b| <= tol, printing both values when it fails. */
#define CHECK_NEAR(a, b, tol)                                                        \
    do {                                                                             \
        double ca_ = (double)(a), cb_ = (double)(b), ct_ = (double)(tol);            \
        if (fabs(ca_ - cb_) <= ct_) {                                                \
            check_passed_++;                                                         \
        } else {                                                                     \
            check_failed_++;                                                         \
            printf("FAIL %s:%d: %s = %.9g, %s = %.9g, tolerance %.3g\n", __FILE__,   \
                   __LINE__, #a, ca_, #b, cb_, ct_);                                 \
        }                                                                            \
    } while (0)

static inline int check_report(const char *name)
{
    printf("%s: %d passed, %d failed\n", name, check_passed_, check_failed_);
    return check_failed_ ? 1 : 0;
}

#endif
