/* diag.c -- owns source texts and formats every diagnostic as
 * file:line:col: error: what, then the source line and a caret. */
#include "config.h"
#include "mrb.h"
#include "base/util.h"

#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

typedef struct source {
    char *name;
    char *text;
    size_t len;
    mrb_loc parent;          /* the include that read it; src -1 none */
    int hidden;              /* its lines are never quoted (not model text) */
} source;

struct mrb_diag {
    FILE *out;
    source *src;
    int nsrc;
    int errors, max_errors, suppressed;
    long limit[MRB_NLIMITS];
    mrb_buf buf;
};

const mrb_loc mrb_noloc = { -1, 0, 0, 0, 0 };

mrb_diag *mrb_diag_new(FILE *out)
{
    mrb_diag *d = mrb_xcalloc(1, sizeof *d);
    d->out = out;
    d->max_errors = 20;
    d->limit[MRB_LIMIT_BODIES] = MRB_DEFAULT_MAX_BODIES;
    d->limit[MRB_LIMIT_ITERATIONS] = MRB_DEFAULT_MAX_ITERATIONS;
    d->limit[MRB_LIMIT_INCLUDE_DEPTH] = MRB_DEFAULT_MAX_INCLUDE_DEPTH;
    d->limit[MRB_LIMIT_INCLUDES] = MRB_DEFAULT_MAX_INCLUDES;
    d->limit[MRB_LIMIT_EVALUATIONS] = MRB_DEFAULT_MAX_EVALUATIONS;
    d->limit[MRB_LIMIT_OUTPUT_MB] = MRB_DEFAULT_MAX_OUTPUT_MB;
    return d;
}

mrb_diag *mrb_diag_new_like(const mrb_diag *d)
{
    mrb_diag *n = mrb_diag_new(d->out);
    n->max_errors = d->max_errors;
    memcpy(n->limit, d->limit, sizeof n->limit);
    return n;
}

void mrb_diag_free(mrb_diag **dp)
{
    mrb_diag *d = *dp;
    if (!d)
        return;
    for (int i = 0; i < d->nsrc; i++) {
        free(d->src[i].name);
        free(d->src[i].text);
    }
    free(d->src);
    mrb_buf_free(&d->buf);
    free(d);
    *dp = NULL;
}

void mrb_diag_set_max_errors(mrb_diag *d, int n) { d->max_errors = n; }
long mrb_diag_limit(const mrb_diag *d, int which) { return d->limit[which]; }
void mrb_diag_set_limit(mrb_diag *d, int which, long value) { d->limit[which] = value; }

int mrb_diag_add_source(mrb_diag *d, const char *name, const char *text, size_t len)
{
    d->src = mrb_xrealloc(d->src, (size_t)(d->nsrc + 1) * sizeof *d->src);
    source *s = &d->src[d->nsrc];
    s->name = mrb_xstrdup(name);
    s->text = mrb_xmalloc(len + 1);
    memcpy(s->text, text, len);
    s->text[len] = '\0';
    s->len = len;
    s->parent = mrb_noloc;
    s->hidden = 0;
    return d->nsrc++;
}

int mrb_diag_adopt_source(mrb_diag *d, const char *name, char *text, size_t len)
{
    d->src = mrb_xrealloc(d->src, (size_t)(d->nsrc + 1) * sizeof *d->src);
    source *s = &d->src[d->nsrc];
    s->name = mrb_xstrdup(name);
    s->text = text;
    s->len = len;
    s->parent = mrb_noloc;
    s->hidden = 0;
    return d->nsrc++;
}

void mrb_diag_set_parent(mrb_diag *d, int src, mrb_loc include)
{
    d->src[src].parent = include;
}

const char *mrb_diag_source_text(const mrb_diag *d, int src, size_t *len)
{
    *len = d->src[src].len;
    return d->src[src].text;
}

const char *mrb_diag_source_name(const mrb_diag *d, int src)
{
    return (src >= 0 && src < d->nsrc) ? d->src[src].name : "mrb";
}

int mrb_diag_errors(const mrb_diag *d) { return d->errors; }
const char *mrb_diag_text(const mrb_diag *d) { return d->buf.s ? d->buf.s : ""; }

/* Append the source line of loc and a caret line under its columns. */
static void show_line(mrb_diag *d, mrb_loc loc)
{
    const source *s = &d->src[loc.src];
    if (s->hidden)
        return;
    const char *p = s->text, *end = s->text + s->len;
    for (int l = 1; l < loc.line && p < end; l++) {
        const char *nl = memchr(p, '\n', (size_t)(end - p));
        if (!nl)
            return;
        p = nl + 1;
    }
    const char *e = memchr(p, '\n', (size_t)(end - p));
    if (!e)
        e = end;
    size_t n = (size_t)(e - p);
    int cut = 0;
    if (n > 200) {           /* very long lines: show the part with the caret */
        n = 200;
        cut = 1;
    }
    if (loc.col > 200)
        return;
    mrb_buf_add(&d->buf, "  ");
    for (size_t i = 0; i < n; i++) {
        unsigned char c = (unsigned char)p[i];
        char ch = (c == '\t' || (c >= 32 && c < 127)) ? (char)c : '?';
        mrb_buf_addn(&d->buf, &ch, 1);
    }
    mrb_buf_add(&d->buf, cut ? " ...\n  " : "\n  ");
    for (int i = 1; i < loc.col && (size_t)i <= n; i++)
        mrb_buf_add(&d->buf, p[i - 1] == '\t' ? "\t" : " ");
    mrb_buf_add(&d->buf, "^");
    int last = (loc.eline == loc.line && loc.ecol > loc.col) ? loc.ecol : loc.col;
    if (last > 200)
        last = 200;
    for (int i = loc.col + 1; i <= last && (size_t)i <= n; i++)
        mrb_buf_add(&d->buf, "~");
    mrb_buf_add(&d->buf, "\n");
}

static void emit(mrb_diag *d, mrb_loc loc, const char *kind, const char *fmt, va_list ap)
{
    size_t start = d->buf.len;
    if (loc.src >= 0 && loc.src < d->nsrc && loc.line > 0)
        mrb_buf_printf(&d->buf, "%s:%d:%d: %s: ", d->src[loc.src].name, loc.line,
                       loc.col, kind);
    else if (loc.src >= 0 && loc.src < d->nsrc)
        mrb_buf_printf(&d->buf, "%s: %s: ", d->src[loc.src].name, kind);
    else
        mrb_buf_printf(&d->buf, "mrb: %s: ", kind);
    if (loc.src >= 0 && loc.src < d->nsrc && d->src[loc.src].hidden)
        /* a message quotes tokens of the text: none of a file that may be anything */
        mrb_buf_add(&d->buf, "this file is not named like a model (*.mrb), so what is wrong in it is not shown");
    else
        mrb_buf_vprintf(&d->buf, fmt, ap);
    mrb_buf_add(&d->buf, "\n");
    if (loc.src >= 0 && loc.src < d->nsrc && loc.line > 0)
        show_line(d, loc);
    for (int s = loc.src, hops = 0; s >= 0 && s < d->nsrc && d->src[s].parent.src >= 0 && hops < 1000; hops++) {
        mrb_loc p = d->src[s].parent;
        size_t nl = strlen(d->src[s].name);
        int table = nl >= 4 && !strcmp(d->src[s].name + nl - 4, ".csv");
        mrb_buf_printf(&d->buf, "  (%s is %s from %s:%d:%d)\n", d->src[s].name, table ? "a table read" : "included",
                       d->src[p.src].name, p.line, p.col);
        s = p.src;
    }
    mrb_printable(d->buf.s + start);  /* names and strings of the model drive no terminal */
    if (d->out) {
        if (d->out == stderr)
            fflush(stdout);          /* keep reports and errors in order */
        fputs(d->buf.s + start, d->out);
        fflush(d->out);
    }
}

void mrb_error(mrb_diag *d, mrb_loc loc, const char *fmt, ...)
{
    d->errors++;
    if (d->errors > d->max_errors) {
        if (!d->suppressed++) {
            mrb_buf_printf(&d->buf, "mrb: too many errors, stopping\n");
            if (d->out)
                fprintf(d->out, "mrb: too many errors, stopping\n");
        }
        return;
    }
    va_list ap;
    va_start(ap, fmt);
    emit(d, loc, "error", fmt, ap);
    va_end(ap);
}

void mrb_warning(mrb_diag *d, mrb_loc loc, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    emit(d, loc, "warning", fmt, ap);
    va_end(ap);
}

void mrb_note(mrb_diag *d, mrb_loc loc, const char *fmt, ...)
{
    if (d->errors > d->max_errors)
        return;
    va_list ap;
    va_start(ap, fmt);
    emit(d, loc, "note", fmt, ap);
    va_end(ap);
}

void mrb_diag_hide_source(mrb_diag *d, int src)
{
    if (src >= 0 && src < d->nsrc)
        d->src[src].hidden = 1;
}
