/* csvtable.c -- a time function read from a CSV file, a measured history:
 *   table("shock.csv", time = 1, value = "a [g]", time_unit = 1 ms)
 * The file is found beside the model file (as an include is), must be a
 * regular file whose real name ends in .csv, and is read as a source of
 * the diagnostics, so that a bad row is reported at its line and column.
 * A first line that is not all numbers is the header, whose fields name
 * the columns; '#' lines and blank lines are skipped. */
#include "config.h"
#include "lang/eval.h"

#include <ctype.h>
#include <limits.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define MAX_ROWS 10000000L

#define MAX_COLS 10000

/* The fields of line [s, e), in one pass: the start and end of each of
 * the first max (blanks and one pair of quotes trimmed) into fs, fe;
 * returns how many there are, at most max. */
static int split(const char *s, const char *e, const char **fs, const char **fe, int max)
{
    int k = 0;
    const char *p = s;
    while (k < max) {
        const char *q = memchr(p, ',', (size_t)(e - p));
        if (!q)
            q = e;
        const char *a = p, *r = q;
        while (a < r && isspace((unsigned char)*a))
            a++;
        while (r > a && isspace((unsigned char)r[-1]))
            r--;
        if (r - a >= 2 && *a == '"' && r[-1] == '"') {
            a++;
            r--;
        }
        fs[k] = a;
        fe[k++] = r;
        if (q >= e)
            break;
        p = q + 1;
    }
    return k;
}

/* Is [s, e) a finite number, into *x? */
static int number(const char *s, const char *e, double *x)
{
    char buf[64];
    size_t n = (size_t)(e - s);
    if (n == 0 || n >= sizeof buf)
        return 0;
    memcpy(buf, s, n);
    buf[n] = 0;
    char *end;
    errno = 0;
    *x = strtod(buf, &end);
    return *end == 0 && errno != ERANGE && isfinite(*x);
}

/* A column given as a number (1-based) or a header's name; -1 after an
 * error. */
static int column(ev *e, const mrb_node *arg, value v, const char *what, const char *hdr, const char *hdre,
                  const char *file)
{
    if (v.k == V_NUM && mrbl_dim_ok(&v, mrb_dim_none)) {
        if (!(v.x >= 1) || v.x != floor(v.x) || v.x > MAX_COLS) {
            mrb_error(e->d, arg->loc, "table(): the %s column is a number from 1 or a name in the header, got %g",
                      what, v.x);
            return -1;
        }
        return (int)v.x - 1;
    }
    if (v.k != V_STRING) {
        mrb_error(e->d, arg->loc, "table(): the %s column is a number from 1 or a name in quotes", what);
        return -1;
    }
    if (!hdr) {
        mrb_error(e->d, arg->loc, "table(): '%s' has no header line to find the column \"%s\" in", file, v.s);
        return -1;
    }
    const char **fs = mrb_xmalloc(MAX_COLS * sizeof *fs), **fe = mrb_xmalloc(MAX_COLS * sizeof *fe);
    int nf = split(hdr, hdre, fs, fe, MAX_COLS), found = -1;
    for (int c = 0; c < nf && found < 0; c++)
        if ((size_t)(fe[c] - fs[c]) == strlen(v.s) && !strncmp(fs[c], v.s, strlen(v.s)))
            found = c;
    free(fs);
    free(fe);
    if (found >= 0)
        return found;
    mrb_error(e->d, arg->loc, "table(): '%s' has no column \"%s\" in its header", file, v.s);
    return -1;
}

value mrbl_table_file(ev *e, const mrb_node *n)
{
    const mrb_node *fnode = n->list, *targ = NULL, *varg = NULL, *uarg = NULL;
    value tv = {.k = V_NUM, .x = 1, .free = 1}, vv = {.k = V_NUM, .x = 2, .free = 1};
    double unit = 1;
    for (const mrb_node *a = fnode->next; a; a = a->next) {
        if (a->kind != N_ARG) {
            mrb_error(e->d, a->loc, "table(FILE, ...) takes its other arguments by name: time = COLUMN, value = "
                      "COLUMN, time_unit = UNIT");
            return err_value;
        }
        const mrb_node **slot = !strcmp(a->s, "time") ? &targ : !strcmp(a->s, "value") ? &varg
                                : !strcmp(a->s, "time_unit") ? &uarg : NULL;
        if (!slot) {
            mrb_error(e->d, a->loc, "table(FILE, ...) has no parameter '%s' (expected time, value or time_unit)", a->s);
            return err_value;
        }
        if (*slot) {
            mrb_error(e->d, a->loc, "table(): '%s' is given twice", a->s);
            return err_value;
        }
        *slot = a;
    }
    if (targ && (tv = mrbl_eval(e, targ->a)).k == V_ERR)
        return err_value;
    if (varg && (vv = mrbl_eval(e, varg->a)).k == V_ERR)
        return err_value;
    if (uarg) {
        value u = mrbl_eval(e, uarg->a);
        if (!mrbl_want_num(e, uarg->a, &u, mrb_dim_time, "time_unit"))
            return err_value;
        if (!(u.x > 0)) {
            mrb_error(e->d, uarg->a->loc, "table(): time_unit must be above 0, got %g s", u.x);
            return err_value;
        }
        unit = u.x;
    }
    /* the file, beside the model that names it */
    value fv = mrbl_eval(e, fnode);
    const char *from = mrb_diag_source_name(e->d, fnode->loc.src), *slash = strrchr(from, '/');
    mrb_buf path = {0};
    if (fv.s[0] != '/' && slash)
        mrb_buf_addn(&path, from, (size_t)(slash - from + 1));
    mrb_buf_add(&path, fv.s);
    char *real = realpath(path.s, NULL);
    size_t rl = real ? strlen(real) : 0;
    if (!real || rl < 4 || strcmp(real + rl - 4, ".csv")) {
        if (real)
            mrb_error(e->d, fnode->loc, "table(): '%s' is not a .csv file (a table is read only from a file named "
                      "*.csv, whatever a link calls it)", fv.s);
        else
            mrb_error(e->d, fnode->loc, "table(): cannot open '%s': %s (looked for %s)", fv.s, strerror(errno), path.s);
        free(real);
        mrb_buf_free(&path);
        return err_value;
    }
    mrb_buf text = {0};
    int got = mrbl_read_file(real, &text, e->d, fnode->loc, fv.s);   /* the file checked, not a name swapped in */
    free(real);
    if (got <= 0) {
        mrb_buf_free(&path);
        mrb_buf_free(&text);
        return err_value;
    }
    size_t len = text.len;
    int src = mrb_diag_adopt_source(e->d, path.s, text.s, len);
    mrb_diag_set_parent(e->d, src, fnode->loc);
    mrb_buf_free(&path);
    const char *s = mrb_diag_source_text(e->d, src, &len), *end = s + len;
    if (len >= 3 && !memcmp(s, "\xef\xbb\xbf", 3))
        s += 3;                              /* a UTF-8 byte-order mark, as spreadsheets write */
    const char *hdr = NULL, *hdre = NULL, *p = s;
    const char **fs = mrb_xmalloc(MAX_COLS * sizeof *fs), **fe = mrb_xmalloc(MAX_COLS * sizeof *fe);
    int tc = -1, vc = -1, first = 1;
    long line = 1, cap = 1024, rows = 0;
    double *t = mrb_xmalloc((size_t)cap * sizeof *t), *v = mrb_xmalloc((size_t)cap * sizeof *v);
    for (; p < end; line++) {
        const char *le = memchr(p, '\n', (size_t)(end - p));
        if (!le)
            le = end;
        const char *q = p, *qe = le > p && le[-1] == '\r' ? le - 1 : le, *next = le < end ? le + 1 : end;
        while (q < qe && isspace((unsigned char)*q))
            q++;
        if (q == qe || *q == '#') {
            p = next;
            continue;
        }
        int lc = line > INT_MAX ? INT_MAX : (int)line, nf;
        if (first) {
            /* the header: a first line with a field, not empty, that is not a number */
            first = 0;
            nf = split(q, qe, fs, fe, MAX_COLS);
            int allnum = 1;
            double x;
            for (int c = 0; c < nf; c++)
                allnum &= fe[c] == fs[c] || number(fs[c], fe[c], &x);
            if (!allnum) {
                hdr = q;
                hdre = qe;
            }
            if ((tc = column(e, targ ? targ->a : fnode, tv, "time", hdr, hdre, fv.s)) < 0 ||
                (vc = column(e, varg ? varg->a : fnode, vv, "value", hdr, hdre, fv.s)) < 0)
                goto fail;
            if (hdr) {
                p = next;
                continue;
            }
        }
        nf = split(q, qe, fs, fe, (tc > vc ? tc : vc) + 1);
        double x[2];
        for (int k = 0; k < 2; k++) {
            int c = k ? vc : tc;
            mrb_loc at = {src, lc, (int)(q - p) + 1, lc, (int)(qe - p)};
            if (c >= nf) {
                mrb_error(e->d, at, "this row has no column %d (the %s)", c + 1, k ? "value" : "time");
                goto fail;
            }
            at.col = (int)(fs[c] - p) + 1;
            at.ecol = (int)(fe[c] - p) > at.col ? (int)(fe[c] - p) : at.col;
            if (!number(fs[c], fe[c], &x[k]) || (!k && !isfinite(x[0] * unit))) {
                mrb_error(e->d, at, "expected a number in column %d (the %s), got '%.*s'", c + 1, k ? "value" : "time",
                          (int)(fe[c] - fs[c] > 40 ? 40 : fe[c] - fs[c]), fs[c]);
                goto fail;
            }
            if (!k && rows > 0 && !(x[0] * unit > t[rows - 1])) {
                mrb_error(e->d, at, "the times must increase: %g is not after the row before's %g", x[0],
                          t[rows - 1] / unit);
                goto fail;
            }
        }
        if (rows >= MAX_ROWS) {
            mrb_error(e->d, (mrb_loc){src, lc, 1, lc, 1}, "the table has more than %ld rows", MAX_ROWS);
            goto fail;
        }
        if (rows == cap) {
            cap *= 2;
            t = mrb_xrealloc(t, (size_t)cap * sizeof *t);
            v = mrb_xrealloc(v, (size_t)cap * sizeof *v);
        }
        t[rows] = x[0] * unit;
        v[rows++] = x[1];
        p = next;
    }
    free(fs);
    free(fe);
    fs = fe = NULL;
    if (rows < 2) {
        mrb_error(e->d, fnode->loc, "table(): '%s' has %ld row%s of numbers; a history needs two or more", fv.s, rows,
                  rows == 1 ? "" : "s");
        goto fail;
    }
    mrb_tfunc f;
    memset(&f, 0, sizeof f);
    f.kind = MRB_TF_TABLE;
    f.n = (int)rows;
    f.measured = 1;
    f.t = mrb_arena_alloc(&e->perm, (size_t)rows * sizeof *f.t);
    f.v = mrb_arena_alloc(&e->perm, (size_t)rows * sizeof *f.v);
    memcpy(f.t, t, (size_t)rows * sizeof *t);
    memcpy(f.v, v, (size_t)rows * sizeof *v);
    free(t);
    free(v);
    return mrbl_tfunc_value(e, f);
fail:
    free(fs);
    free(fe);
    free(t);
    free(v);
    return err_value;
}
