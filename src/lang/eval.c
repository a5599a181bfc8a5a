/* eval.c -- the evaluator's entry points: parse a model file, string or buffer
 * with its -D and -P overrides, and run its statements into an mrb_model;
 * with let and the helpers every statement uses (its items, its name). */
#include "config.h"
#include "lang/eval.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <stdint.h>
#include <string.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

const char *const mrb_keyword_name[] = {
    "body", "mount", "load", "link", "joint", "part", "analysis", "shape", "density", "mass", "inertia", "at",
    "place", "orient", "point", "stiffness", "damping", "rotational stiffness",
    "rotational damping", "on", "force", "moment", "loss", "base", "centre",
    "kind (rigid, ball, hinge or slider)", "rotational loss", "travel", "unbalance", "speed", "phase",
};


/* ---- statements -------------------------------------------------------------------------- */

static int parse_define(ev *e, mrb_define *def, mrb_node **out);

/* A number-valued let outside for and if: a parameter of the model
 * (mrb_model.let), with its SI unit for the sensitivity's headers. */
static void record_let(ev *e, const mrb_node *n, const value *v)
{
    mrb_model *m = e->m;
    m->let = mrbl_grow(m->let, m->nlet, &e->caplets, sizeof *m->let);
    mrb_let *l = &m->let[m->nlet++];
    memset(l, 0, sizeof *l);
    l->name = mrb_xstrdup(n->s);
    l->value = v->x;
    l->plain = v->free;
    l->loc = n->loc;
    mrb_dim d = v->d;
    int base = d.e[0] || d.e[1] || d.e[2];
    if (v->free)
        snprintf(l->unit, sizeof l->unit, "SI");
    else if (!base)
        snprintf(l->unit, sizeof l->unit, "%s", d.e[MRB_DIM_ANGLE] ? "rad" : "1");
    else if (mrb_dim_eq(d, mrb_dim_freq))
        snprintf(l->unit, sizeof l->unit, "%s", d.e[MRB_DIM_CYCLE] ? "Hz" : "rad/s");
    else {
        mrb_dim_str(d, l->unit, sizeof l->unit);
        char *paren = strstr(l->unit, " (");
        if (paren)
            *paren = '\0';
    }
}

void mrbl_do_let(ev *e, const mrb_node *n)
{
    if (n->broken) {                 /* a syntax error, reported: uses stay quiet */
        mrb_tab_put(&e->failed_lets, mrb_arena_strdup(&e->perm, n->s, strlen(n->s)), 1);
        return;
    }
    int old = mrb_tab_get(&e->lets, n->s);
    if (old >= 0) {
        mrb_error(e->d, n->loc, "'%s' is already defined at line %d", n->s, e->letloc[old].line);
        return;
    }
    const struct binding *local = mrbl_local(e, n->s);
    if (local) {
        mrb_error(e->d, n->loc, "'%s' is already defined at line %d", n->s, local->loc.line);
        return;
    }
    if (!strcmp(n->s, "pi") || !strcmp(n->s, "ground")) {
        mrb_error(e->d, n->loc, "'%s' is a reserved name", n->s);
        return;
    }
    if (mrbl_find_body(e, n->s) >= 0) {
        mrb_error(e->d, n->loc, "'%s' is already the name of a body (line %d)", n->s,
                  e->m->body[mrbl_find_body(e, n->s)].loc.line);
        return;
    }
    const mrb_node *x = n->a;
    const mrb_define *si = NULL;     /* the last override, when it is a number in SI */
    for (int i = 0; i < e->npdef; i++)
        if (!strcmp(e->pdef[i].let->s, n->s)) {
            e->pdef[i].used = 1;
            x = e->pdef[i].let->a;
        }
    for (int i = 0; i < e->ndefs; i++)
        if (e->defs[i].name && !strcmp(e->defs[i].name, n->s)) {
            si = e->defs[i].si ? &e->defs[i] : NULL;
            if (si) {                /* x stays: it gives the dimension */
                e->defs[i].used = 1;
                continue;
            }
            /* parsed once, also for a local let that runs in every pass */
            if (!e->defs[i].used && !parse_define(e, &e->defs[i], &e->defnode[i]))
                e->defnode[i] = NULL;
            e->defs[i].used = 1;
            if (!e->defnode[i])
                return;              /* its error is reported */
            x = e->defnode[i];
        }
    value v = mrbl_eval(e, x);
    if (si && v.k != V_ERR && v.k != V_NUM) {
        mrb_error(e->d, n->loc, "-D %s: a value in SI units replaces a number, and 'let %s' is %s", n->s, n->s,
                  mrbl_kind_name(&v));
        v = err_value;
    } else if (si && v.k == V_NUM)
        v.x = si->x;                 /* the let's own dimension, and plain if it was */
    if (e->nest) {                   /* inside for / if: local to the block */
        if (v.k != V_ERR)
            mrbl_bind_local(e, n->s, v, n->loc);
        return;
    }
    if (v.k == V_ERR) {
        mrb_tab_put(&e->failed_lets, mrb_arena_strdup(&e->perm, n->s, strlen(n->s)), 1);
        return;
    }
    if (v.k == V_NUM)
        record_let(e, n, &v);
    if (e->nlet == e->caplet) {
        e->caplet = e->caplet ? 2 * e->caplet : 64;
        e->letname = mrb_xrealloc(e->letname, (size_t)e->caplet * sizeof *e->letname);
        e->letval = mrb_xrealloc(e->letval, (size_t)e->caplet * sizeof *e->letval);
        e->letloc = mrb_xrealloc(e->letloc, (size_t)e->caplet * sizeof *e->letloc);
    }
    char *name = mrb_arena_strdup(&e->perm, n->s, strlen(n->s));
    e->letname[e->nlet] = name;
    e->letval[e->nlet] = mrbl_copy_value(&e->perm, &v);
    e->letloc[e->nlet] = n->loc;
    mrb_tab_put(&e->lets, name, e->nlet);
    e->nlet++;
}

const mrb_node *mrbl_find_item(const mrb_node *blk, int kw)
{
    const mrb_node *found = NULL;
    for (const mrb_node *it = blk->list; it; it = it->next)
        if (it->kind == N_ITEM && it->op == kw)
            found = it;
    return found;
}

/* An item's keyword (-2: connect), and its bit in the mask of those seen. */
static int item_keyword(const mrb_node *it) { return it->kind == N_CONNECT ? -2 : it->op; }
static int item_slot(int kw) { return kw == -2 ? 31 : kw; }
_Static_assert(K_PHASE < 31, "an item's keyword is a bit of a 32-bit mask, 31 is connect's");

/* Each block kind allows some items; report the others and duplicates. */
int mrbl_check_items(ev *e, const mrb_node *blk, const int *allowed, int na, const char *kind)
{
    int ok = 1;
    uint32_t seen = 0;                          /* the slots given so far: last[slot] is set */
    const mrb_node *last[32];                   /* the item of each slot met last */
    for (const mrb_node *it = blk->list; it; it = it->next) {
        int kw = item_keyword(it), good = 0;
        for (int i = 0; i < na; i++)
            if (allowed[i] == kw)
                good = 1;
        const char *word = kw == -2 ? "connect" : mrb_keyword_name[kw];
        if (!good) {
            mrb_buf b = {0};
            for (int i = 0; i < na; i++) {
                mrb_buf_add(&b, i ? (i == na - 1 ? " or " : ", ") : "");
                mrb_buf_add(&b, allowed[i] == -2 ? "connect" : mrb_keyword_name[allowed[i]]);
            }
            mrb_error(e->d, it->loc, "'%s' is not part of a %s block (expected %s)", word, kind, b.s);
            mrb_buf_free(&b);
            ok = 0;
            continue;
        }
        int slot = item_slot(kw);
        if (kw == K_FORCE || kw == K_MOMENT || kw == K_POINT || kw == K_PART)
            continue;                       /* these may repeat */
        if (seen >> slot & 1) {
            mrb_error(e->d, it->loc, "'%s' is given twice in this %s (first at line %d)", word, kind,
                      last[slot]->loc.line);
            ok = 0;
        }
        seen |= (uint32_t)1 << slot;
        last[slot] = it;
    }
    return ok;
}

/* From here on an array of elements lives on huge pages (mrb_big_alloc). */
#define BIG_ARRAY ((size_t)8 << 20)

/* p (a block of had bytes, used of them in use) moved to a block of
 * bytes: realloc below BIG_ARRAY, else a block on huge pages, which a few
 * page faults fill and the assembly's passes read with few TLB misses
 * (realloc's mremap would split its huge pages).  A loop's helper faulting
 * in room in p is stopped first.  NULL when refused, p as it was. */
static void *move_array(void *p, size_t had, size_t used, size_t bytes)
{
    mrb_prefault_release(p, had);
    if (bytes < BIG_ARRAY)
        return realloc(p, bytes);
    void *q = mrb_big_alloc(bytes);
    if (!q)
        return NULL;
    memcpy(q, p, used);
    free(p);
    return q;
}

void *mrbl_grow(void *p, int n, int *cap, size_t size)
{
    if (n < *cap)
        return p;
    size_t old = (size_t)*cap * size;
    int was = *cap;
    /* a large array (10^5 mounts) grows eightfold, so that the copies
       touch a seventh of it: the pages beyond its end are never touched
       and cost nothing */
    if (*cap && old >= BIG_ARRAY / 2 && *cap <= INT_MAX / 8)
        *cap *= 8;
    else
        *cap = *cap ? 2 * *cap : 16;
    void *q = move_array(p, old, old, (size_t)*cap * size);
    if (!q && (size_t)*cap * size >= BIG_ARRAY) {   /* no room for eight times: twice, as before */
        *cap = was ? 2 * was : 16;
        q = realloc(p, (size_t)*cap * size);
    }
    if (!q)
        mrb_oom();
    return q;
}

char *mrbl_name(ev *e, const char *s)
{
    char *r = mrb_model_name(e->m, s);
    if (!r)
        mrb_oom();
    return r;
}

/* Room for need items in p (n used, *cap allocated), when it is short of
   it: one move instead of the copies of growing step by step, to a quarter
   more than need, so that the few elements a model adds after its loops
   (another loop's guess among them) find room too.  Only a hint: when the
   memory is refused, p stays as it is (mrbl_grow then grows it as it
   fills). */
void *mrbl_reserve(void *p, int n, int *cap, size_t size, long need)
{
    if (need <= *cap || need > INT_MAX / 4)
        return p;
    long want = need + need / 4;
    void *q = move_array(p, (size_t)*cap * size, (size_t)n * size, (size_t)want * size);
    if (!q)
        return p;
    *cap = (int)want;
    return q;
}

/* Is name new in table t?  locs/stride find the earlier definition. */
int mrbl_new_name(ev *e, mrb_tab *t, const char *name, mrb_loc loc, const char *kind, const void *items,
                    size_t stride, size_t locoff)
{
    mrb_tab_key k = mrb_tab_key_of(name);
    return mrbl_new_key(e, t, &k, loc, kind, items, stride, locoff);
}

int mrbl_new_key(ev *e, mrb_tab *t, const mrb_tab_key *key, mrb_loc loc, const char *kind, const void *items,
                 size_t stride, size_t locoff)
{
    const char *name = key->s;
    int i = mrb_tab_find(t, key);
    if (i >= 0) {
        const mrb_loc *prev = (const mrb_loc *)((const char *)items + (size_t)i * stride + locoff);
        mrb_error(e->d, loc, "%s '%s' is already defined at line %d", kind, name, prev->line);
        return 0;
    }
    return 1;
}

int mrbl_valid_inertia(ev *e, const mrb_node *n, const double J[9])
{
    double w[3], V[9];
    mrb_sym3_eig(J, w, V);
    if (w[0] <= 0) {
        mrb_error(e->d, n->loc, "the inertia tensor is not positive definite (principal moments %g, %g, %g kg*m^2)",
                  w[0], w[1], w[2]);
        return 0;
    }
    double tol = 1e-9 * (w[0] + w[1] + w[2]);
    if (w[2] > w[0] + w[1] + tol) {
        mrb_error(e->d, n->loc, "the inertia tensor violates the triangle inequality: principal moment %g is "
                  "larger than %g + %g, which no real body has", w[2], w[0], w[1]);
        return 0;
    }
    return 1;
}

/* ---- entry points ------------------------------------------------------------------------ */

static int parse_define(ev *e, mrb_define *def, mrb_node **out)
{
    /* parsed as the source "-D name" so errors point into the value */
    char *name = mrb_xmalloc(strlen(def->name) + 4);
    sprintf(name, "-D %s", def->name);
    mrb_buf b = {0};
    mrb_buf_printf(&b, "let %s = %s\n", def->name, def->value);
    int src = mrb_diag_add_source(e->d, name, b.s, b.len);
    free(name);
    mrb_pstate ps;
    memset(&ps, 0, sizeof ps);
    ps.diag = e->d;
    ps.arena = &e->perm;
    ps.src = src;
    int errs = mrb_syntax(&ps, b.s, b.len);
    mrb_buf_free(&b);
    if (errs)
        return 0;
    if (!ps.first || ps.first->kind != N_LET || ps.first->next) {
        mrb_error(e->d, mrb_noloc, "-D %s=%s: the value must be one expression", def->name, def->value);
        return 0;
    }
    *out = ps.first->a;
    return 1;
}

/* A statement of a parameter file: only 'let NAME = VALUE'. */
static void on_param(void *user, const mrb_node *n)
{
    ev *e = user;
    if (n->kind != N_LET) {
        mrb_error(e->d, n->loc, "a parameter file holds only 'let NAME = VALUE' lines");
        return;
    }
    if (n->broken)
        return;
    for (int i = 0; i < e->npdef; i++)
        if (!strcmp(e->pdef[i].let->s, n->s)) {
            mrb_error(e->d, n->loc, "'%s' is already given at line %d", n->s, e->pdef[i].let->loc.line);
            return;
        }
    mrb_node *c = mrbl_copy_tree(e, n, 0);
    if (!c)
        return;
    e->pdef = mrb_xrealloc(e->pdef, (size_t)(e->npdef + 1) * sizeof *e->pdef);
    e->pdef[e->npdef].let = c;
    e->pdef[e->npdef].used = 0;
    e->npdef++;
}

static void read_params(ev *e, const char *path)
{
    mrb_buf b = {0};
    int rc = mrbl_read_file(path, &b, e->d, mrb_noloc, path);
    if (rc < 0)
        mrb_error(e->d, mrb_noloc, "parameter file '%s' contains NUL bytes: it is not a text", path);
    if (rc <= 0)
        return;
    mrbl_read_source(e, mrb_diag_adopt_source(e->d, path, b.s, b.len), on_param);
}

void mrbl_on_statement(void *user, const mrb_node *n)
{
    ev *e = user;
    if (e->over_limit)
        return;                      /* the model is refused: the rest is not worth reading */
    mrbl_statement(e, n);
    e->too_deep = 0;
    mrb_arena_reset(&e->tmp);
}

/* What m was read from, for mrb_model_reread: its text (d's copy of it)
 * and copies of its overrides. */
static void keep_source(mrb_model *m, const mrb_diag *d, int src, const mrb_define *defs, int ndefs)
{
    size_t len = 0;
    const char *text = mrb_diag_source_text(d, src, &len);
    m->text = mrb_xmalloc(len + 1);
    memcpy(m->text, text ? text : "", len);
    m->text[len] = '\0';
    m->textlen = len;
    m->def = mrb_xcalloc((size_t)ndefs + 1, sizeof *m->def);
    m->ndef = ndefs;
    for (int i = 0; i < ndefs; i++) {
        m->def[i] = defs[i];
        m->def[i].used = 0;
        m->def[i].name = defs[i].name ? mrb_xstrdup(defs[i].name) : NULL;
        m->def[i].value = defs[i].value ? mrb_xstrdup(defs[i].value) : NULL;
        m->def[i].file = defs[i].file ? mrb_xstrdup(defs[i].file) : NULL;
    }
}

mrb_model *mrb_model_reread(const mrb_model *m, const mrb_define *defs, int ndefs, mrb_diag *d)
{
    int n = m->ndef + ndefs;
    mrb_define *all = mrb_xcalloc((size_t)n + 1, sizeof *all);
    if (m->ndef)
        memcpy(all, m->def, (size_t)m->ndef * sizeof *all);
    if (ndefs)
        memcpy(all + m->ndef, defs, (size_t)ndefs * sizeof *all);
    mrb_model *r = mrb_parse_buffer(m->file, m->text ? m->text : "", m->textlen, all, n, d);
    free(all);
    return r;
}

/* src: the text's index in d, which holds the text for the messages. */
static mrb_model *parse(const char *name, int src, mrb_define *defs, int ndefs, mrb_diag *d)
{
    int before = mrb_diag_errors(d);
    ev e;
    memset(&e, 0, sizeof e);
    e.d = d;
    e.m = mrb_xcalloc(1, sizeof *e.m);
    e.m->file = mrb_xstrdup(name);
    e.defs = defs;
    e.ndefs = ndefs;
    e.defnode = mrb_xcalloc((size_t)ndefs + 1, sizeof *e.defnode);
    for (int i = 0; i < ndefs; i++) {
        defs[i].used = 0;
        if (defs[i].file)
            read_params(&e, defs[i].file);
    }
    /* statements are evaluated as they are parsed, even after a syntax
       error: the ones that parsed may hold more errors worth reporting */
    char *real = realpath(name, NULL);     /* a file that includes itself */
    if (real) {
        e.inc = mrb_xmalloc(sizeof *e.inc);
        e.inc[e.ninc++] = real;
    }
    mrbl_read_source(&e, src, mrbl_on_statement);
    mrb_arena_free(&e.tmp);
    while (e.ninc > 0)
        free(e.inc[--e.ninc]);
    free(e.inc);
    free(e.scope);
    free(e.type);
    mrb_tab_free(&e.types);
    for (int i = 0; i < ndefs; i++)
        if (!defs[i].used && !defs[i].file)
            mrb_error(d, mrb_noloc, "-D %s: the model has no 'let %s' to override", defs[i].name, defs[i].name);
    for (int i = 0; i < e.npdef; i++)
        if (!e.pdef[i].used)
            mrb_error(d, e.pdef[i].let->loc, "the model has no 'let %s' for this parameter to override",
                      e.pdef[i].let->s);
    free(e.pdef);
    free(e.defnode);
    mrbl_check_cases(&e);
    for (int i = 0; i < e.m->nanalysis; i++) {
        mrb_model cv = {0};
        const mrb_analysis *a = &e.m->analysis[i];
        if (a->kind == MRB_AN_SENSITIVITY && !a->params && !e.m->nlet)
            mrb_error(d, a->loc, "analysis sensitivity differentiates by the model's parameters, and it has none: "
                      "give a value a name with 'let NAME = VALUE' and use the name");
        if (a->kind != MRB_AN_FREQUENCY)
            continue;
        if (!(a->f_from > 0) && mrb_model_case(e.m, a, &cv)->base)
            mrb_error(d, a->loc, "a frequency sweep of a model with a base motion must start above "
                      "0 Hz (the base displacement of an acceleration is -A / w^2)");
        mrb_model_case_free(&cv);
    }
    if (mrb_diag_errors(d) == before) {
        if (e.m->nbody == 0)
            mrb_error(d, (mrb_loc){src, 0, 0, 0, 0}, "the model has no body");
        else
            mrbl_stiffness_span(&e);
    }
    mrb_arena_free(&e.perm);
    mrb_tab_free(&e.lets);
    mrb_tab_free(&e.bodies);
    mrb_tab_free(&e.mounts);
    mrb_tab_free(&e.links);
    mrb_tab_free(&e.joints);
    mrb_tab_free(&e.partnames);
    for (int i = 0; i < e.npart; i++)
        free(e.parts[i].name);
    free(e.parts);
    free(e.partused);
    mrb_tab_free(&e.mpcs);
    mrb_tab_free(&e.loads);
    mrb_tab_free(&e.failed);
    mrb_tab_free(&e.failed_lets);
    free(e.letname);
    free(e.letval);
    free(e.letloc);
    if (mrb_diag_errors(d) != before) {
        int n = mrb_diag_errors(d) - before;
        if (n > 1)
            mrb_note(d, mrb_noloc, "%d errors", n);
        mrb_model_free(&e.m);
        return NULL;
    }
    keep_source(e.m, d, src, defs, ndefs);
    return e.m;
}

mrb_model *mrb_parse_string(const char *name, const char *text, mrb_define *defs, int ndefs, mrb_diag *d)
{
    return parse(name, mrb_diag_add_source(d, name, text, strlen(text)), defs, ndefs, d);
}

mrb_model *mrb_parse_buffer(const char *name, const char *text, size_t len, mrb_define *defs, int ndefs,
                            mrb_diag *d)
{
    if (memchr(text, '\0', len)) {
        mrb_loc l = {mrb_diag_add_source(d, name, "", 0), 0, 0, 0, 0};
        mrb_error(d, l, "the file contains NUL bytes: it is not a model text");
        return NULL;
    }
    return parse(name, mrb_diag_add_source(d, name, text, len), defs, ndefs, d);
}

int mrbl_read_file(const char *path, mrb_buf *b, mrb_diag *d, mrb_loc loc, const char *shown)
{
    /* without O_NONBLOCK a FIFO would block the open until a writer came */
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    struct stat st;
    if (fd < 0 || fstat(fd, &st)) {
        mrb_error(d, loc, "cannot open '%s': %s", shown, strerror(errno));
        if (fd >= 0)
            close(fd);
        return 0;
    }
    if (!S_ISREG(st.st_mode)) {
        mrb_error(d, loc, "cannot read '%s': it is %s, not a regular file", shown,
                  S_ISDIR(st.st_mode) ? "a folder" : S_ISFIFO(st.st_mode) ? "a FIFO" : "a device or special file");
        close(fd);
        return 0;
    }
    FILE *f = fdopen(fd, "rb");
    if (!f) {
        mrb_error(d, loc, "cannot open '%s': %s", shown, strerror(errno));
        close(fd);
        return 0;
    }
    char chunk[65536];
    size_t n;
    while ((n = fread(chunk, 1, sizeof chunk, f)) > 0)
        mrb_buf_addn(b, chunk, n);
    int err = ferror(f);
    fclose(f);
    if (err) {
        mrb_error(d, loc, "cannot read '%s'", shown);
        mrb_buf_free(b);
        return 0;
    }
    if (!b->s)
        mrb_buf_add(b, "");
    if (memchr(b->s, '\0', b->len)) {
        if (loc.src >= 0)
            mrb_error(d, loc, "'%s' contains NUL bytes: it is not a model text", shown);
        mrb_buf_free(b);
        return -1;
    }
    return 1;
}

mrb_model *mrb_parse_file(const char *path, mrb_define *defs, int ndefs, mrb_diag *d)
{
    mrb_buf b = {0};
    int rc = mrbl_read_file(path, &b, d, mrb_noloc, path);
    if (rc < 0)
        return mrb_parse_buffer(path, "\0", 1, defs, ndefs, d);     /* reports the NUL */
    if (!rc)
        return NULL;
    /* the diagnostics keep the text read, without a copy */
    int src = mrb_diag_adopt_source(d, path, b.s, b.len);
    return parse(path, src, defs, ndefs, d);
}
