/* test_output.c -- the functions that make model text inert where it meets
 * another language: a CSV field a spreadsheet would run as a formula, a
 * gnuplot string with quotes, back-quotes and line breaks, and control
 * characters on a terminal (issue 17, item 1). */
#include "config.h"
#include "mrb.h"
#include "base/util.h"
#include "output/out.h"
#include "check.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void (*writer)(FILE *f, const char *s);

/* what w writes for s */
static char *written(writer w, const char *s)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    w(f, s);
    fclose(f);
    return buf;
}

static void expect(const char *what, writer w, const char *in, const char *want)
{
    char *got = written(w, in);
    int ok = !strcmp(got, want);
    if (!ok)
        printf("  %s: wrote [%s], want [%s]\n", what, got, want);
    TRUE(what, ok);
    free(got);
}

int main(void)
{
    /* CSV (RFC 4180; OWASP's advice on formula injection) */
    expect("csv: a plain field", mrb_csv_field, "b.x [m]", "b.x [m]");
    expect("csv: a comma quotes", mrb_csv_field, "c[3,4].x", "\"c[3,4].x\"");
    expect("csv: a quote doubles", mrb_csv_field, "a\"b", "\"a\"\"b\"");
    expect("csv: = starts no formula", mrb_csv_field, "=HYPERLINK(\"x\")", "\"'=HYPERLINK(\"\"x\"\")\"");
    expect("csv: + starts no formula", mrb_csv_field, "+1", "\"'+1\"");
    expect("csv: - starts no formula", mrb_csv_field, "-2+3", "\"'-2+3\"");
    expect("csv: @ starts no formula", mrb_csv_field, "@SUM(A1)", "\"'@SUM(A1)\"");
    expect("csv: a tab starts no formula", mrb_csv_field, "\t=1", "\"'\t=1\"");
    /* gnuplot: single quotes run nothing; ' doubles; a line break would end the command */
    expect("gnuplot: plain", mrb_gp_string, "prism", "'prism'");
    expect("gnuplot: a quote", mrb_gp_string, "x' . system('id') . '", "'x'' . system(''id'') . '''");
    expect("gnuplot: back-quotes stay text", mrb_gp_string, "a `touch p` b", "'a `touch p` b'");
    expect("gnuplot: a line break", mrb_gp_string, "x\nsystem 'id'\n#", "'x system ''id'' #'");
    expect("gnuplot: a double quote and a backslash", mrb_gp_string, "a\"b\\", "'a\"b\\'");
    /* the terminal */
    expect("terminal: ESC and BEL", mrb_fputs_printable, "bell\a esc\033[31m", "bell? esc?[31m");
    expect("terminal: UTF-8 stays", mrb_fputs_printable, "Pumpe \xc3\xa4", "Pumpe \xc3\xa4");
    return check_done("test_output");
}
