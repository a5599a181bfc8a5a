/* test_models.c -- the model library as a regression suite: every model of
 * models/ is run through the library and compared with the independent
 * reference values of its models/NAME.ref, by the same mrb_regress_dir that
 * 'mrb regress models/' calls (doc/regress.md has the format; the values
 * come from tests/models/reference.py and the closed forms of
 * tests/models/README.md).
 *
 * Every quantity prints one line, "ok" or "DIFF", with the file and line,
 * the model, the quantity, the reference, the value, the error and the
 * tolerance; a model that does not run, a line that cannot be read and a
 * model without checks print "FAIL".  The suite fails on any of them and on
 * a model of models/ without a reference file.
 *
 * Usage: test_models [FILE.ref ...]; without arguments the folder
 * $top_srcdir/models. */
#include "config.h"
#include "mrb.h"
#include "check.h"

#include <stdlib.h>

int main(int argc, char **argv)
{
    const char *top = getenv("top_srcdir") ? getenv("top_srcdir") : ".";
    mrb_regress_stats st = {0};
    mrb_diag *d = mrb_diag_new(stdout);
    int rc = 0;
    if (argc > 1)
        for (int i = 1; i < argc; i++)
            rc |= mrb_regress_file(stdout, argv[i], MRB_REGRESS_ALL, &st, d) != 0;
    else {
        char dir[4096];
        snprintf(dir, sizeof dir, "%s/models", top);
        rc = mrb_regress_dir(stdout, dir, MRB_REGRESS_ALL, &st, d) != 0;
        TRUE("every model of models/ has its reference file", st.missing == 0);
        TRUE("the reference files of models/ are read", st.files >= 15 && st.models >= 17);
        TRUE("and check their quantities", st.checks >= 342);
    }
    mrb_regress_summary(stdout, &st);
    TRUE("no quantity differs from its reference", st.differences == 0);
    TRUE("every model runs and every line is read", st.failures == 0);
    TRUE("mrb_regress_* returns 0", rc == 0);
    check_pass += st.checks - st.differences;
    mrb_diag_free(&d);
    return check_done("test_models");
}
