/* control.c -- control of the statements: for loops, if / else, named types and
 * their instances, include files, and the dispatch of every statement. */
#include "config.h"
#include "lang/eval.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* ---- loops, conditions, types and includes ---------------------------------------------- */


/* The statements of a for / if block, with a scope of their own. */
static void run_block(ev *e, const mrb_node *blk)
{
    int scope = e->nscope;
    mrb_arena_mark mark = mrb_arena_here(&e->tmp);
    e->nest++;
    for (const mrb_node *x = blk->list; x && !e->over_limit; x = x->next)
        mrbl_statement(e, x);
    e->nest--;
    e->nscope = scope;
    mrb_arena_release(&e->tmp, mark);
}

/* A loop's passes show what each adds to the model's arrays of elements:
 * when its second and third passes add the same to an array, that array
 * is given room for all the passes left (and a quarter more, mrbl_reserve),
 * so that a loop of 10^6 bodies fills it in place instead of copying it as
 * it grows.  A guess, checked: a pass that adds more grows the array as
 * before; the bodies' room is bounded by --max-bodies; and at the loop's
 * end room far beyond its use is given back (shrink_room), so that a loop
 * that stops adding (if i <= 3) holds no address space for nothing. */
typedef struct counts { int n[4]; } counts;
enum { RES_BODY, RES_MOUNT, RES_LINK, RES_JOINT };

static counts count_elements(const ev *e)
{
    const mrb_model *m = e->m;
    return (counts){{m->nbody, m->nmount, m->nlink, m->njoint}};
}

/* The arrays, their capacities and item sizes, by RES_*. */
static void **room_array(ev *e, int k, int **cap, size_t *size)
{
    mrb_model *m = e->m;
    switch (k) {
    case RES_BODY: *cap = &e->capbody; *size = sizeof *m->body; return (void **)&m->body;
    case RES_MOUNT: *cap = &e->capmount; *size = sizeof *m->mount; return (void **)&m->mount;
    case RES_LINK: *cap = &e->caplink; *size = sizeof *m->link; return (void **)&m->link;
    default: *cap = &e->capjoint; *size = sizeof *m->joint; return (void **)&m->joint;
    }
}

/* After the third pass (c1, c2, c3: the counts before the second, the
 * third and after it), with left passes to go; the arrays given room are
 * marked in *reserved. */
static void reserve_passes(ev *e, counts c1, counts c2, counts c3, long long left, int *reserved,
                           mrb_prefault **pf)
{
    long long limit = INT_MAX / 4;
    void *room[4] = {NULL, NULL, NULL, NULL};
    size_t bytes[4] = {0, 0, 0, 0};
    for (int k = 0; k < 4; k++) {
        long long per = (long long)c3.n[k] - c2.n[k];
        if (per <= 0 || per != (long long)c2.n[k] - c1.n[k] || left > (limit - c3.n[k]) / per)
            continue;
        long long need = c3.n[k] + per * left;
        if (k == RES_BODY && need > mrb_diag_limit(e->d, MRB_LIMIT_BODIES))
            need = mrb_diag_limit(e->d, MRB_LIMIT_BODIES) + 1;
        int *cap;
        size_t size;
        void **arr = room_array(e, k, &cap, &size);
        int was = *cap;
        *arr = mrbl_reserve(*arr, c3.n[k], cap, size, (long)need);
        if (*cap != was) {
            *reserved |= 1 << k;
            room[k] = (char *)*arr + (size_t)c3.n[k] * size;
            bytes[k] = (size_t)(need - c3.n[k]) * size;
        }
    }
    /* the room the passes left will fill, faulted in on the idle core */
    *pf = mrb_prefault_start(4, room, bytes);
}

/* Each helper of the room told how far its array is filled beyond c3. */
static void prefault_progress(ev *e, counts c3, mrb_prefault *pf)
{
    counts now = count_elements(e);
    for (int k = 0; k < 4; k++)
        if (now.n[k] > c3.n[k]) {
            int *cap;
            size_t size;
            room_array(e, k, &cap, &size);
            mrb_prefault_filled(pf, k, (size_t)(now.n[k] - c3.n[k]) * size);
        }
}

/* At a loop's end: the arrays it gave room to keep a quarter beyond what
 * they hold, and no more than 8 MiB of room unused. */
static void shrink_room(ev *e, int reserved)
{
    counts now = count_elements(e);
    for (int k = 0; k < 4; k++) {
        int *cap;
        size_t size;
        void **arr = room_array(e, k, &cap, &size);
        long keep = now.n[k] + now.n[k] / 4 + 16;
        if (!(reserved >> k & 1) || *cap <= keep || (size_t)(*cap - keep) * size < ((size_t)8 << 20))
            continue;
        void *q = realloc(*arr, (size_t)keep * size);
        if (q) {
            *arr = q;
            *cap = (int)keep;
        }
    }
}

static void do_for(ev *e, const mrb_node *n)
{
    long long from, to;
    int okf = mrbl_whole(e, n->a, "the start of a range", &from);
    int okt = mrbl_whole(e, n->b, "the end of a range", &to);
    if (!okf || !okt)
        return;
    if (mrbl_lookup(e, n->s)) {
        mrb_error(e->d, n->loc, "the loop variable '%s' is already defined", n->s);
        return;
    }
    long limit = mrb_diag_limit(e->d, MRB_LIMIT_ITERATIONS);
    double count = to >= from ? (double)to - (double)from + 1 : 0;
    if (count > (double)(limit - e->iterations)) {
        mrb_error(e->d, n->loc, "this loop would run %.0f times, and the model may run at most %ld loop "
                  "iterations in all (raise it with --max-iterations)", count, limit);
        return;
    }
    e->iterations += (long)count;
    counts c[3];
    int reserved = 0;
    mrb_prefault *pf = NULL;
    for (long long i = from; i <= to && !e->over_limit; i++) {
        int before = mrb_diag_errors(e->d);
        mrbl_bind_local(e, n->s, mrbl_numw((double)i), n->loc);
        if (i == from + 1 || i == from + 2)
            c[i - from - 1] = count_elements(e);
        run_block(e, n->c);
        if (i == from + 2 && i < to) {
            c[2] = count_elements(e);
            reserve_passes(e, c[0], c[1], c[2], to - i, &reserved, &pf);
        } else if (pf)
            prefault_progress(e, c[2], pf);
        e->nscope--;
        if (mrb_diag_errors(e->d) != before) {
            /* an error in one pass is most likely in all: say which, then stop */
            mrb_note(e->d, n->loc, "in the pass with %s = %lld of this loop (the passes after it are not run)",
                     n->s, i);
            break;
        }
    }
    mrb_prefault_stop(pf);
    if (reserved)
        shrink_room(e, reserved);
}


/* Deep copy of a syntax tree into the model's arena: a type outlives the
 * statement that defines it. */
mrb_node *mrbl_copy_tree(ev *e, const mrb_node *n, int depth)
{
    if (!n)
        return NULL;
    if (depth > MRB_MAX_DEPTH) {
        if (!e->too_deep++)
            mrb_error(e->d, n->loc, "the type definition is nested deeper than %d levels", MRB_MAX_DEPTH);
        return NULL;
    }
    mrb_node *r = mrb_arena_alloc(&e->perm, sizeof *r);
    *r = *n;
    r->memo = r->plan = r->merged = NULL;
    if (n->s)
        r->s = mrb_arena_strdup(&e->perm, n->s, strlen(n->s));
    r->a = mrbl_copy_tree(e, n->a, depth + 1);
    r->b = mrbl_copy_tree(e, n->b, depth + 1);
    r->c = mrbl_copy_tree(e, n->c, depth + 1);
    r->ix = mrbl_copy_tree(e, n->ix, depth + 1);
    r->list = r->tail = NULL;
    r->n = 0;
    for (const mrb_node *x = n->list; x; x = x->next) {
        mrb_node *c = mrbl_copy_tree(e, x, depth + 1);    /* NULL only when too deep: reported */
        mrb_node_append(r, c ? c : mrb_arena_alloc(&e->perm, sizeof *r));
    }
    r->next = NULL;
    return r;
}

static const char *const kind_word[] = {[K_BODY] = "body", [K_MOUNT] = "mount", [K_LOAD] = "load", [K_LINK] = "link",
                                        [K_JOINT] = "joint", [K_PART] = "part"};

static void do_typedef(ev *e, const mrb_node *n)
{
    if (e->nest) {
        mrb_error(e->d, n->loc, "a type is defined at the top level of a file, not inside 'for' or 'if'");
        return;
    }
    int old = mrb_tab_get(&e->types, n->s);
    if (old >= 0) {
        mrb_error(e->d, n->loc, "type '%s' is already defined at line %d", n->s, e->type[old].loc.line);
        return;
    }
    int ok = 1;
    for (const mrb_node *p = n->a ? n->a->list : NULL; p; p = p->next) {
        if (p->kind != N_ID && p->kind != N_ARG) {
            mrb_error(e->d, p->loc, "a parameter of a type is a name, or 'name = default'");
            ok = 0;
            continue;
        }
        for (const mrb_node *q = n->a->list; q != p; q = q->next)
            if ((q->kind == N_ID || q->kind == N_ARG) && !strcmp(q->s, p->s)) {
                mrb_error(e->d, p->loc, "parameter '%s' is given twice", p->s);
                ok = 0;
            }
    }
    if (!ok || n->b->broken)
        return;
    e->type = mrbl_grow(e->type, e->ntype, &e->captype, sizeof *e->type);
    struct tdef *t = &e->type[e->ntype];
    t->kw = n->op;
    t->name = mrb_arena_strdup(&e->perm, n->s, strlen(n->s));
    t->loc = n->loc;
    int deep = e->too_deep;
    t->params = mrbl_copy_tree(e, n->a, 0);
    t->blk = mrbl_copy_tree(e, n->b, 0);
    if (e->too_deep != deep)
        return;
    mrb_tab_put(&e->types, t->name, e->ntype);
    e->ntype++;
}

/* Bind the arguments of use to the parameters of type t (values are
 * evaluated where the block is, before any parameter is visible). */
static int bind_type_args(ev *e, const struct tdef *t, const mrb_node *use)
{
    int np = 0;
    for (const mrb_node *p = t->params ? t->params->list : NULL; p; p = p->next)
        np++;
    const mrb_node **given = mrb_arena_alloc(&e->tmp, (size_t)(np + 1) * sizeof *given);
    int pos = 0, ok = 1;
    for (const mrb_node *a = use->list; a; a = a->next) {
        int k = -1, i = 0;
        if (a->kind == N_ARG) {
            for (const mrb_node *p = t->params ? t->params->list : NULL; p; p = p->next, i++)
                if (!strcmp(p->s, a->s))
                    k = i;
            if (k < 0) {
                mrb_error(e->d, a->loc, "type '%s' has no parameter '%s'", t->name, a->s);
                ok = 0;
                continue;
            }
        } else if ((k = pos++) >= np) {
            mrb_error(e->d, a->loc, "type '%s' takes %d parameter%s, got more", t->name, np, np == 1 ? "" : "s");
            return 0;
        }
        if (given[k]) {
            const mrb_node *p = t->params->list;
            for (int i = 0; i < k; i++)
                p = p->next;
            mrb_error(e->d, a->loc, "parameter '%s' of type '%s' is given twice", p->s, t->name);
            ok = 0;
        }
        given[k] = a->kind == N_ARG ? a->a : a;
    }
    if (!ok)
        return 0;
    value *vals = mrb_arena_alloc(&e->tmp, (size_t)(np + 1) * sizeof *vals);
    for (int k = 0; k < np; k++)
        if (given[k]) {
            vals[k] = mrbl_eval(e, given[k]);
            if (vals[k].k == V_ERR)
                ok = 0;
        }
    if (!ok)
        return 0;
    int k = 0;
    for (const mrb_node *p = t->params ? t->params->list : NULL; p; p = p->next, k++) {
        if (!given[k] && p->kind != N_ARG) {
            mrb_error(e->d, use->loc, "type '%s' needs a value for its parameter '%s' (defined at line %d)",
                      t->name, p->s, p->loc.line);
            return 0;
        }
        value v = given[k] ? vals[k] : mrbl_eval(e, p->a);     /* defaults see the parameters before them */
        if (v.k == V_ERR)
            return 0;
        mrbl_bind_local(e, p->s, v, p->loc);
    }
    return 1;
}

/* Is item x (of a type) replaced by an item of the block? */
static int overridden(const mrb_node *x, const mrb_node *blk)
{
    for (const mrb_node *y = blk->list; y; y = y->next) {
        if (x->kind == N_CONNECT || y->kind == N_CONNECT) {
            if (x->kind == y->kind)
                return 1;
            continue;
        }
        if (x->kind != N_ITEM || y->kind != N_ITEM || x->op != y->op)
            continue;
        if (x->op == K_POINT) {
            if (!strcmp(x->s, y->s))
                return 1;
        } else if (x->op != K_FORCE && x->op != K_MOMENT)
            return 1;
    }
    return 0;
}

/* The items of statement n of type t into blk: the type's that n does not
 * override, then n's own, as a list of copies.  A statement run again and
 * again lists them once, from its second pass (n->merged, in e->perm,
 * within the plans' bound: mrbl_keep): its type's items and its own are
 * the same nodes in each pass, and nothing changes them. */
typedef struct merged {
    const mrb_node *tblk;            /* the type's block they were listed from */
    mrb_node head;                   /* list, tail and n of the items */
    mrb_node item[];
} merged;

static void merge_items(ev *e, const struct tdef *t, const mrb_node *n, mrb_node *blk)
{
    mrb_node *w = (mrb_node *)n;     /* a cache: the tree is unchanged */
    const merged *mg = mrbl_kept(n->merged);
    if (mg && mg->tblk == t->blk) {
        blk->list = mg->head.list;
        blk->tail = mg->head.tail;
        blk->n = mg->head.n;
        return;
    }
    size_t count = 0;
    for (const mrb_node *x = t->blk->list; x; x = x->next)
        count += !overridden(x, n);
    for (const mrb_node *x = n->list; x; x = x->next)
        count++;
    merged *keep = mrbl_keep(e, &w->merged, sizeof *keep + count * sizeof *keep->item);
    blk->list = blk->tail = NULL;
    blk->n = 0;
    size_t k = 0;
    for (int own = 0; own < 2; own++)
        for (const mrb_node *x = own ? n->list : t->blk->list; x; x = x->next) {
            if (!own && overridden(x, n))
                continue;
            mrb_node *c = keep ? &keep->item[k++] : mrb_arena_alloc(&e->tmp, sizeof *c);
            *c = *x;
            c->next = NULL;
            mrb_node_append(blk, c);
        }
    if (keep) {
        keep->tblk = t->blk;
        keep->head = *blk;
    }
}

static void named_block(ev *e, const mrb_node *n)
{
    mrb_node blk = *n;
    blk.s = mrbl_ident(e, n);
    if (!blk.s)
        return;
    blk.ix = NULL;
    int scope = e->nscope, before = mrb_diag_errors(e->d);
    const struct tdef *t = NULL;
    if (n->c) {                      /* NAME : TYPE(args): the type's items, then the block's */
        int ti = mrb_tab_get(&e->types, n->c->s);
        if (ti < 0) {
            const char **cand = mrb_xmalloc((size_t)(e->ntype + 1) * sizeof *cand);
            int k = 0;
            for (int i = 0; i < e->ntype; i++)
                if (e->type[i].kw == n->op)
                    cand[k++] = e->type[i].name;
            const char *hint = mrb_suggest(n->c->s, cand, (size_t)k);
            if (hint)
                mrb_error(e->d, n->c->loc, "unknown %s type '%s' (did you mean '%s'?)", kind_word[n->op], n->c->s,
                          hint);
            else
                mrb_error(e->d, n->c->loc, "unknown %s type '%s' (define it first with '%s type %s(...) { ... }')",
                          kind_word[n->op], n->c->s, kind_word[n->op], n->c->s);
            free(cand);
            return;
        }
        t = &e->type[ti];
        if (t->kw != n->op && !(n->op == K_PART && t->kw == K_BODY)) {   /* a part may take a body type */
            mrb_error(e->d, n->c->loc, "'%s' is a %s type (line %d), not a %s type", t->name, kind_word[t->kw],
                      t->loc.line, kind_word[n->op]);
            return;
        }
        if (!bind_type_args(e, t, n->c)) {
            e->nscope = scope;
            return;
        }
        merge_items(e, t, n, &blk);
    }
    switch (n->op) {
    case K_BODY:
        e->self = blk.s;
        mrbl_do_body(e, &blk, n);
        e->self = NULL;
        break;
    case K_MOUNT: mrbl_do_mount(e, &blk, n); break;
    case K_LINK: mrbl_do_link(e, &blk); break;
    case K_JOINT: mrbl_do_joint(e, &blk); break;
    case K_PART: mrbl_do_part(e, &blk); break;
    default: mrbl_do_load(e, &blk); break;
    }
    e->nscope = scope;
    if (t && mrb_diag_errors(e->d) != before)
        mrb_note(e->d, n->c->loc, "in %s '%s' of type '%s' (defined at line %d)", kind_word[n->op], blk.s, t->name,
                 t->loc.line);
}


/* Parse source src of the diagnostics, handing each statement to fn as it
 * is read; a statement's nodes are released after the next one. */
void mrbl_read_source(ev *e, int src, void (*fn)(void *user, const mrb_node *n))
{
    mrb_arena ast[2] = {{0}, {0}};
    mrb_pstate ps;
    memset(&ps, 0, sizeof ps);
    ps.diag = e->d;
    ps.arena = &ast[0];
    ps.spare = &ast[1];
    ps.src = src;
    ps.on_stmt = fn;
    ps.user = e;
    size_t len;
    const char *t = mrb_diag_source_text(e->d, src, &len);
    mrb_syntax(&ps, t, len);
    mrb_arena_free(&ast[0]);
    mrb_arena_free(&ast[1]);
}

static void do_include(ev *e, const mrb_node *n)
{
    if (e->nest) {
        mrb_error(e->d, n->loc, "'include' reads a file at the top level, not inside 'for' or 'if'");
        return;
    }
    if (++e->included > mrb_diag_limit(e->d, MRB_LIMIT_INCLUDES)) {
        if (!e->over_limit)
            mrb_error(e->d, n->loc, "the model includes more than %ld files in all (raise it with --max-includes)",
                      mrb_diag_limit(e->d, MRB_LIMIT_INCLUDES));
        e->over_limit = 1;
        return;
    }
    if (e->ninc >= mrb_diag_limit(e->d, MRB_LIMIT_INCLUDE_DEPTH)) {
        mrb_error(e->d, n->loc, "includes are nested more than %ld files deep",
                  mrb_diag_limit(e->d, MRB_LIMIT_INCLUDE_DEPTH));
        return;
    }
    /* relative to the directory of the including file */
    const char *from = mrb_diag_source_name(e->d, n->loc.src);
    const char *slash = strrchr(from, '/');
    mrb_buf path = {0};
    if (n->s[0] != '/' && slash)
        mrb_buf_addn(&path, from, (size_t)(slash - from + 1));
    mrb_buf_add(&path, n->s);
    char *real = realpath(path.s, NULL);
    if (!real) {
        mrb_error(e->d, n->loc, "cannot include \"%s\": %s (looked for %s)", n->s, strerror(errno), path.s);
        mrb_buf_free(&path);
        return;
    }
    struct stat st;
    if (stat(real, &st) || !S_ISREG(st.st_mode)) {
        mrb_error(e->d, n->loc, "cannot include \"%s\": it is not a regular file", n->s);
        free(real);
        mrb_buf_free(&path);
        return;
    }
    for (int i = 0; i < e->ninc; i++)
        if (!strcmp(e->inc[i], real)) {
            mrb_error(e->d, n->loc, "\"%s\" is already being read: it would include itself, directly or "
                      "through the files it includes, without end", n->s);
            free(real);
            mrb_buf_free(&path);
            return;
        }
    mrb_buf text = {0};
    if (mrbl_read_file(path.s, &text, e->d, n->loc, n->s) <= 0) {
        free(real);
        mrb_buf_free(&path);
        return;
    }
    e->inc = mrb_xrealloc(e->inc, (size_t)(e->ninc + 1) * sizeof *e->inc);
    e->inc[e->ninc++] = real;
    size_t len = text.len;
    int src = mrb_diag_adopt_source(e->d, path.s, text.s, len);
    mrb_diag_set_parent(e->d, src, n->loc);
    /* by the file it is, not the name it is reached by: a link lib.mrb to a
       password file is not a model */
    const char *shown = e->inc[e->ninc - 1];
    size_t pl = strlen(shown);
    if (pl < 4 || strcmp(shown + pl - 4, ".mrb"))
        mrb_diag_hide_source(e->d, src);
    mrb_buf_free(&path);
    mrbl_read_source(e, src, mrbl_on_statement);
    free(e->inc[--e->ninc]);
}

void mrbl_statement(ev *e, const mrb_node *n)
{
    switch (n->kind) {
    case N_TITLE:
        if (e->m->title) {
            mrb_error(e->d, n->loc, "the model already has a title");
            return;
        }
        e->m->title = mrb_xstrdup(n->s);
        return;
    case N_LET:
        mrbl_do_let(e, n);
        return;
    case N_GRAVITY: {
        value v = mrbl_eval(e, n->a);
        double g[3];
        if (e->m->has_gravity) {
            mrb_error(e->d, n->loc, "gravity is already given at line %d", e->gravity_loc.line);
            return;
        }
        if (v.k == V_NUM) {
            if (!mrbl_want_num(e, n->a, &v, mrb_dim_accel, "gravity"))
                return;
            g[0] = g[1] = 0;
            g[2] = -v.x;
        } else if (!mrbl_want_vec(e, n->a, &v, 3, mrb_dim_accel, "gravity", 0, g))
            return;
        memcpy(e->m->gravity, g, sizeof g);
        e->m->has_gravity = 1;
        e->gravity_loc = n->loc;
        return;
    }
    case N_DAMPSTMT: {
        const mrb_node *c = n->a;
        if (e->m->has_rayleigh) {
            mrb_error(e->d, n->loc, "the model's damping is already given");
            return;
        }
        if (c->kind == N_CALL && !strcmp(c->s, "modal")) {
            static const param pz[] = {{"zeta", {{0, 0, 0}}, 1, 0}};
            double z;
            if (!mrbl_bind(e, c, "modal", pz, 1, &z))
                return;
            if (!(z > 0 && z < 1)) {
                mrb_error(e->d, c->loc, "modal(): zeta is a damping ratio between 0 and 1, got %g", z);
                return;
            }
            e->m->modal_zeta = z;
            e->m->has_rayleigh = 1;      /* the model's damping is given */
            return;
        }
        if (c->kind != N_CALL || strcmp(c->s, "rayleigh")) {
            mrb_error(e->d, c->loc, "damping of the whole model is rayleigh(alpha = A, beta = B): "
                      "C = alpha M + beta K, or modal(zeta = Z): every mode damped by Z "
                      "(mounts take 'damping' and 'loss' in their blocks)");
            return;
        }
        static const param p[] = {{"alpha", {{0, 0, -1}}, 0, 0}, {"beta", {{0, 0, 1}}, 0, 0}};
        double ab[2];
        if (!mrbl_bind(e, c, "rayleigh", p, 2, ab))
            return;
        if (ab[0] < 0 || ab[1] < 0) {
            mrb_error(e->d, c->loc, "rayleigh(): alpha and beta must not be negative");
            return;
        }
        e->m->rayleigh[0] = ab[0];
        e->m->rayleigh[1] = ab[1];
        e->m->has_rayleigh = 1;
        return;
    }
    case N_BLOCK:
        switch (n->op) {
        case K_BODY: case K_MOUNT: case K_LOAD: case K_LINK: case K_JOINT: case K_PART: named_block(e, n); return;
        case K_BASE: mrbl_do_base(e, n); return;
        default: mrbl_do_analysis(e, n); return;
        }
    case N_FOR: do_for(e, n); return;
    case N_IF: {
        value c = mrbl_eval(e, n->a);
        int t;
        if (c.k == V_ERR || !mrbl_truth(e, n->a, &c, &t))
            return;
        const mrb_node *part = t ? n->b : n->c;
        if (part && part->kind == N_IF)
            mrbl_statement(e, part);      /* else if */
        else if (part)
            run_block(e, part);
        return;
    }
    case N_TYPEDEF: do_typedef(e, n); return;
    case N_MPC: mrbl_do_mpc(e, n); return;
    case N_INCLUDE: do_include(e, n); return;
    }
}
