/* check.h -- the few assertions mrb's C tests use; each test program ends
 * with a line "N passed, N failed" and exits non-zero on any failure. */
#ifndef MRB_CHECK_H
#define MRB_CHECK_H

#include <math.h>
#include <stdio.h>

static int check_pass, check_fail;

/* |got - want| <= atol + rtol |want| */
static int check_close(const char *what, double got, double want, double rtol, double atol,
                       const char *file, int line)
{
    int ok = isfinite(got) && fabs(got - want) <= atol + rtol * fabs(want);
    if (ok)
        check_pass++;
    else {
        check_fail++;
        printf("FAIL %s:%d: %s: got %.15g, want %.15g (rtol %g, atol %g)\n", file, line, what, got, want,
               rtol, atol);
    }
    return ok;
}

static int check_true(const char *what, int cond, const char *file, int line)
{
    if (cond)
        check_pass++;
    else {
        check_fail++;
        printf("FAIL %s:%d: %s\n", file, line, what);
    }
    return cond;
}

#define CLOSE(what, got, want, rtol, atol) check_close(what, got, want, rtol, atol, __FILE__, __LINE__)
#define TRUE(what, cond) check_true(what, cond, __FILE__, __LINE__)

static int check_done(const char *name)
{
    printf("%s: %d passed, %d failed\n", name, check_pass, check_fail);
    return check_fail ? 1 : 0;
}

#endif
