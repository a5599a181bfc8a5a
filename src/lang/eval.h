/* eval.h -- what the files of the evaluator share (internal): the value
 * of an expression, the evaluator's state, and the functions one file of
 * src/lang/ calls in another.  They carry the prefix mrbl_. */
#ifndef MRB_LANG_EVAL_H
#define MRB_LANG_EVAL_H

#include "ast.h"
#include "base/linalg.h"
#include "lang/units.h"
#include "model/model.h"

enum { V_NUM, V_TUPLE, V_TFUNC, V_SIGNAL, V_STRING, V_ROT, V_ERR };

typedef struct value value;
typedef struct sterm {
    value *amp;              /* V_NUM or V_TUPLE */
    const mrb_tfunc *f;      /* NULL: constant */
} sterm;

struct value {
    int k;
    double x;
    mrb_dim d;
    int free;                /* a plain number: SI, fits any dimension */
    int n;                   /* tuple length / signal terms */
    value *it;               /* tuple items */
    sterm *t;                /* signal terms */
    const mrb_tfunc *f;
    const char *s;
    const double *rot;       /* V_ROT: an orientation, 3 x 3 row-major, its axes the columns */
};

typedef struct ev {
    mrb_diag *d;
    mrb_model *m;
    mrb_arena tmp;           /* values of one statement */
    mrb_arena perm;          /* let values and time functions */
    mrb_tab lets, bodies, mounts, links, loads, failed, failed_lets, joints, mpcs, partnames;
    int nlet, caplet;
    int caplets;             /* of m->let */
    const char **letname;
    value *letval;
    mrb_loc *letloc;
    int capbody, capmount, caplink, capload, capan, capjoint, capmpc;
    mrb_body *parts;         /* 'part' statements: solids waiting for their body */
    int npart, cappart;
    int *partused;           /* the body each part went into, -1 none yet */
    mrb_define *defs;
    int ndefs;
    int title_seen;
    mrb_loc gravity_loc;
    int depth, too_deep;
    int over_limit;
    /* loops, types and includes */
    struct binding { const char *name; value v; mrb_loc loc; } *scope;   /* innermost last */
    int nscope, capscope;
    int nest;                /* statements being run inside for / if */
    long iterations;         /* loop iterations so far */
    long evaluations;        /* expression nodes evaluated so far */
    size_t memo_bytes;       /* what the kept values of pure expressions hold (expr.c) */
    size_t plan_bytes;       /* what statements' plans and item lists hold (plan.c) */
    long included;           /* files included so far */
    mrb_tab types;
    struct tdef { int kw; const char *name; const mrb_node *params, *blk; mrb_loc loc; } *type;
    int ntype, captype;
    char **inc;              /* the include chain, real paths */
    int ninc;
    const char *self;        /* the body whose block is being read */
    mrb_node **defnode;      /* the parsed value of each -D, once used */
    struct pdef { const mrb_node *let; int used; } *pdef;   /* lets of parameter files */
    int npdef;
} ev;

typedef struct param {
    const char *name;
    mrb_dim dim;
    int required;
    double def;
} param;

#define MRB_MAX_DEPTH 400   /* nesting of expressions and of type definitions */

/* The functions of the language, for "did you mean" (value.c). */
extern const char *const mrbl_functions[];
extern const size_t mrbl_nfunctions;
/* Is s one of the mathematical functions (sin .. cross)? */
int mrbl_is_math(const char *s);

static const value err_value = { V_ERR, 0, {{0, 0, 0}}, 0, 0, NULL, NULL, NULL, NULL, NULL };

/* value.c */
/* A number of dimension d; a plain number, in SI, that takes whatever
 * dimension its use needs (inline: every literal and every coordinate of
 * a point is one). */
static inline value mrbl_num(double x, mrb_dim d)
{
    value v = {.k = V_NUM, .x = x, .d = d};      /* the rest as in err_value: none */
    return v;
}
static inline value mrbl_numw(double x)
{
    value v = {.k = V_NUM, .x = x, .d = mrb_dim_none, .free = 1};
    return v;
}
int mrbl_dim_ok(const value *v, mrb_dim d);
const char *mrbl_kind_name(const value *v);
const char *mrbl_dstr(mrb_dim d, char *buf);
value mrbl_copy_value(mrb_arena *a, const value *v);
value mrbl_signal_of(ev *e, const value *v);
value mrbl_arith(ev *e, int op, value a, value b, mrb_loc loc);
int mrbl_find_body(ev *e, const char *name);
/* The body that identifier id with one index (p[i + 1]) names, found
 * without writing its name out: its index; -1 when it is to be found by
 * its name (mrbl_find_body), which is then *name when the index was
 * evaluated (one the table keeps apart, or no body) and NULL for another
 * kind of name (mrbl_ident); -2 after an error in the index.  The index
 * is evaluated once either way, as --max-evaluations counts it. */
int mrbl_find_body_ix(ev *e, const mrb_node *id, const char **name);
const value *mrbl_lookup(const ev *e, const char *name);
/* The innermost local binding of name (a loop variable, a local let, a
 * type's parameter), NULL when it has none. */
const struct binding *mrbl_local(const ev *e, const char *name);
void mrbl_bind_local(ev *e, const char *name, value v, mrb_loc loc);
void mrbl_unknown_name(ev *e, const char *name, mrb_loc loc, const char *what);
void mrbl_unknown_body(ev *e, const char *name, mrb_loc loc);

/* call.c */
int mrbl_bind(ev *e, const mrb_node *n, const char *fname, const param *p, int np, double *out);
int mrbl_want_num(ev *e, const mrb_node *n, const value *v, mrb_dim d, const char *what);
/* A hint for a value of dimension got where want was expected: lb for lbf,
 * g for gn; "" when none. */
const char *mrbl_dim_hint(mrb_dim want, mrb_dim got);
/* A frequency value in Hz: one written in rad/s (or deg/s) divided by 2 pi. */
double mrbl_hz(const value *v);
/* mrbl_want_num for a frequency, with v->x turned into Hz (mrbl_hz). */
int mrbl_want_hz(ev *e, const mrb_node *n, value *v, const char *what);
value mrbl_call(ev *e, const mrb_node *n);

/* expr.c */
int mrbl_int_args(ev *e, const mrb_node *n, int want, double *out, mrb_dim d);
int mrbl_shape_point(ev *e, const mrb_body *b, const mrb_node *n, int has_args, double out[3]);
void mrbl_to_global(const mrb_body *b, const double local[3], double g[3]);
int mrbl_truth(ev *e, const mrb_node *n, const value *v, int *t);
int mrbl_whole(ev *e, const mrb_node *n, const char *what, long long *out);
const char *mrbl_ident(ev *e, const mrb_node *n);
value mrbl_eval(ev *e, const mrb_node *n);
int mrbl_want_vec(ev *e, const mrb_node *n, const value *v, int k, mrb_dim d, const char *what, int scalar_ok, double *out);
int mrbl_want_point(ev *e, const mrb_node *n, double p[3]);
int mrbl_orientation(ev *e, const mrb_node *n, double T[9]);
/* Would mrbl_eval(e, n) give the value it gave before, counting one
 * evaluation and reporting nothing?  So it does for a number or a string
 * written, the name of a global let (none hides it here), and an
 * expression whose kept value holds here (a pure one, from its third
 * evaluation on).  Statements run in a loop use it to keep what their
 * items made (mount.c). */
int mrbl_steady(const ev *e, const mrb_node *n);

/* eval.c */
void mrbl_do_let(ev *e, const mrb_node *n);
const mrb_node *mrbl_find_item(const mrb_node *blk, int kw);
int mrbl_check_items(ev *e, const mrb_node *blk, const int *allowed, int na, const char *kind);
void *mrbl_grow(void *p, int n, int *cap, size_t size);
void *mrbl_reserve(void *p, int n, int *cap, size_t size, long need);
/* The name of a new body, mount, link or joint, in the model's pool
 * (mrb_model_name); out of memory is fatal, as for mrb_xstrdup. */
char *mrbl_name(ev *e, const char *s);
/* Warn when two translational stiffnesses of the mounts on one body are
 * more than MRB_SPAN_MAX apart: double precision loses the smaller. */
#define MRB_SPAN_MAX 1e12
void mrbl_stiffness_span(ev *e);
int mrbl_new_name(ev *e, mrb_tab *t, const char *name, mrb_loc loc, const char *kind, const void *items, size_t stride, size_t locoff);
/* The same for a name read already (mrb_tab_key_of). */
int mrbl_new_key(ev *e, mrb_tab *t, const mrb_tab_key *key, mrb_loc loc, const char *kind, const void *items,
                 size_t stride, size_t locoff);
int mrbl_valid_inertia(ev *e, const mrb_node *n, const double J[9]);
void mrbl_on_statement(void *user, const mrb_node *n);
int mrbl_read_file(const char *path, mrb_buf *b, mrb_diag *d, mrb_loc loc, const char *shown);
/* A time function as a value; table("file.csv", ...) read from its file
 * (csvtable.c). */
value mrbl_tfunc_value(ev *e, mrb_tfunc f);
value mrbl_table_file(ev *e, const mrb_node *n);

/* plan.c: what a statement run again and again keeps of its items (see
 * there).  A plan begins with mrbl_plan; the caller's own follow. */
/* What a statement keeps in *slot (its node's plan or merged): kept from
 * its second pass.  The first call marks the slot and returns NULL; the
 * second gives bytes in e->perm, zeroed, for the caller to fill, and
 * points the slot to them; later calls, or a call past the plans' own
 * bound (apart from the kept values', which decide what is evaluated and
 * so what is counted), return NULL.  mrbl_kept reads a slot: what it
 * keeps, NULL while it keeps nothing. */
void *mrbl_keep(ev *e, void **slot, size_t bytes);
const void *mrbl_kept(const void *slot);
#define MRBL_PLAN_ITEMS 12
#define MRBL_PLAN_SCOPE 8
typedef struct mrbl_plan {
    int n;                           /* items of the block, a type's included */
    struct { int kind, op; const mrb_node *a, *b; } item[MRBL_PLAN_ITEMS];
    int nread;                       /* the evaluations reading them counts */
    int nscope;                      /* the local names bound when it was made, -1 too many */
    const char *scope[MRBL_PLAN_SCOPE];
} mrbl_plan;
/* What reading item it counts when it is steady here (mrbl_steady: 1 for
 * an item whose value is read with mrbl_eval); 0 for an item read in each
 * pass all the same (a mount's ends); -1 when it is not steady. */
typedef int (*mrbl_plan_reads)(const ev *e, const mrb_node *it);
/* The plan of statement stmt (NULL: none) that holds for its block blk
 * here, NULL when none does. */
const mrbl_plan *mrbl_plan_for(const ev *e, const mrb_node *stmt, const mrb_node *blk, mrbl_plan_reads reads);
/* Count the plan's evaluations, as reading its items would; 0, with
 * nothing counted, when that would reach a limit (then read them). */
int mrbl_plan_count(ev *e, const mrbl_plan *plan);
/* Before the items are read in full: whether they are steady, and the
 * counts to compare after (mrbl_plan_read, right after they are read). */
typedef struct mrbl_plan_mark { int nread, errors; long evaluations; int clean; } mrbl_plan_mark;
mrbl_plan_mark mrbl_plan_start(const ev *e, const mrb_node *blk, mrbl_plan_reads reads);
void mrbl_plan_read(const ev *e, mrbl_plan_mark *mk);
/* After the statement was read without an error: a new plan of size
 * bytes (a caller's structure that begins with mrbl_plan) for the caller
 * to fill, or NULL when stmt is to keep none (its first pass, a plan
 * already, items not steady, or read with an error or another count than
 * planned, or the bound reached). */
void *mrbl_plan_keep(ev *e, const mrb_node *stmt, const mrb_node *blk, mrbl_plan_mark mk, size_t size);

/* body.c */
void mrbl_do_body(ev *e, const mrb_node *blk, const mrb_node *stmt);
/* End `end` of a connect resolved into out: its name in out->s; or, when
 * body is given and the end is found by its index, *body its body and
 * out->s NULL (mrbl_end_name writes the name when a message needs it).
 * Returns 0 after an error. */
int mrbl_resolve_end(ev *e, const mrb_node *end, mrb_node *out, int *body);
const char *mrbl_end_name(ev *e, const mrb_node *end);
int mrbl_end_body(ev *e, const mrb_node *end);

/* mount.c */
/* stmt: the statement blk is read from (its items and a type's), where
 * what its runs share is kept */
void mrbl_do_mount(ev *e, const mrb_node *blk, const mrb_node *stmt);
void mrbl_do_link(ev *e, const mrb_node *blk);
void mrbl_do_joint(ev *e, const mrb_node *blk);
void mrbl_do_part(ev *e, const mrb_node *blk);
/* The part named name (for its points), or NULL. */
const mrb_body *mrbl_find_part(ev *e, const char *name);
void mrbl_do_mpc(ev *e, const mrb_node *n);
/* The ends of a mount, link or joint block (mount.c): see there. */
int mrbl_read_connect(ev *e, const mrb_node *blk, const char *kind, int body[2], double p[2][3], int *two);
void mrbl_ground_first(int body[2], double p[2][3]);

/* load.c */
void mrbl_do_base(ev *e, const mrb_node *blk);
void mrbl_check_cases(ev *e);
void mrbl_do_load(ev *e, const mrb_node *blk);

/* analysis.c */
void mrbl_do_analysis(ev *e, const mrb_node *blk);

/* inputs.c: each returns 0 after an error (mrbl_read_breakpoints: the
 * count of breakpoints read, into *f and *v, malloc'd) */
int mrbl_read_breakpoints(ev *e, const mrb_node *list, const char *fname, mrb_dim dim, const char *what,
                          const char *units, double **f, double **v);
int mrbl_random_input(ev *e, mrb_analysis *a, const mrb_node *s);
int mrbl_random_correlation(ev *e, mrb_analysis *a, const mrb_node *s);
/* Is the correlation matrix of a's random inputs positive semidefinite? */
int mrbl_correlations_valid(const mrb_analysis *a);
int mrbl_spectrum_setting(ev *e, mrb_analysis *a, const mrb_node *s);

/* optimize.c: a setting of analysis optimize, and the whole problem once
 * read (a variable and a target at least); each 0 after an error */
int mrbl_optimize_setting(ev *e, mrb_analysis *a, const mrb_node *s);
int mrbl_optimize_check(ev *e, mrb_analysis *a, const mrb_node *blk);

/* control.c */
mrb_node *mrbl_copy_tree(ev *e, const mrb_node *n, int depth);
void mrbl_read_source(ev *e, int src, void (*fn)(void *user, const mrb_node *n));
void mrbl_statement(ev *e, const mrb_node *n);

#endif
