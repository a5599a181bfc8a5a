/* mount.c -- the mount and link statements: their ends (connect ... to ...
 * at), the mount's elastic centre and axes (centre, orient), stiffness,
 * damping and loss factor. */
#include "config.h"
#include "lang/eval.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* The ends of a mount or link: 'connect A to B at P', 'connect A at P to
 * B', 'connect A at P1 to B at P2'.  Fills body[2] and p[2] (one point:
 * both ends there) and says in *two whether two points were given.
 * Returns 0 after reporting an error. */
static const mrb_node *find_connect(const mrb_node *blk)
{
    const mrb_node *cn = NULL;
    for (const mrb_node *it = blk->list; it; it = it->next)
        if (it->kind == N_CONNECT)
            cn = it;
    return cn;
}

int mrbl_read_connect(ev *e, const mrb_node *blk, const char *kind, int body[2], double p[2][3], int *two)
{
    const mrb_node *cn = find_connect(blk);
    if (!cn) {
        if (!blk->broken)
            mrb_error(e->d, blk->loc, "%s '%s' has no 'connect A to B at P'", kind, blk->s);
        return 0;
    }
    int bad = 0;
    mrb_node endv[2];
    const mrb_node *ends[2] = {&endv[0], &endv[1]};
    for (int k = 0; k < 2; k++) {
        int found;
        if (!mrbl_resolve_end(e, k ? cn->b : cn->a, &endv[k], &found)) {
            endv[k].s = "ground";
            body[k] = -2;
            bad = 1;
            continue;
        }
        body[k] = found >= 0 ? found : mrbl_end_body(e, ends[k]);
        if (body[k] == -2)
            bad = 1;
    }
    if (!bad && body[0] == MRB_GROUND && body[1] == MRB_GROUND) {
        mrb_error(e->d, cn->loc, "%s '%s' joins ground to ground", kind, blk->s);
        bad = 1;
    } else if (!bad && body[0] == body[1]) {
        mrb_error(e->d, cn->loc, "%s '%s' joins body '%s' to itself", kind, blk->s, mrbl_end_name(e, ends[0]));
        bad = 1;
    }
    if (!ends[0]->a && !ends[1]->a) {
        mrb_error(e->d, cn->loc, "%s '%s' needs a point: 'connect %s to %s at P'", kind, blk->s,
                  mrbl_end_name(e, ends[0]), mrbl_end_name(e, ends[1]));
        bad = 1;
    }
    for (int k = 0; k < 2; k++)
        if (ends[k]->a && !mrbl_want_point(e, ends[k]->a, p[k]))
            bad = 1;
    if (two)
        *two = ends[0]->a && ends[1]->a;
    if (!ends[0]->a)                 /* one point for both ends */
        memcpy(p[0], p[1], sizeof p[0]);
    if (!ends[1]->a)
        memcpy(p[1], p[0], sizeof p[1]);
    return !bad;
}

/* Store an element to ground with the body at end j. */
void mrbl_ground_first(int body[2], double p[2][3])
{
    if (body[1] != MRB_GROUND)
        return;
    body[1] = body[0];
    body[0] = MRB_GROUND;
    double tp[3];
    memcpy(tp, p[0], sizeof tp);
    memcpy(p[0], p[1], sizeof tp);
    memcpy(p[1], tp, sizeof tp);
}

/* A non-negative number (or vector) of dimension d for item kw, into dst;
 * returns 0 after an error, -1 when the item is absent. */
static int read_values(ev *e, const mrb_node *blk, int kw, int n, mrb_dim d, const char *what, double *dst)
{
    const mrb_node *it = mrbl_find_item(blk, kw);
    if (!it)
        return -1;
    value v = mrbl_eval(e, it->a);
    if (n == 1 ? !mrbl_want_num(e, it->a, &v, d, what) : !mrbl_want_vec(e, it->a, &v, n, d, what, 1, dst))
        return 0;
    if (n == 1)
        dst[0] = v.x;
    for (int i = 0; i < n; i++)
        if (dst[i] < 0) {
            mrb_error(e->d, it->a->loc, "%s must not be negative, got %g", what, dst[i]);
            return 0;
        }
    return 1;
}

static int loss_range(ev *e, const mrb_node *n, double x)
{
    if (!(x >= 0 && x <= 10)) {
        mrb_error(e->d, n->loc, "a loss factor is between 0 and 10 (0.05 to 0.3 for rubber), got %g", x);
        return 0;
    }
    return 1;
}

/* A loss factor, one for every axis or one per axis (P, Q, R), into v[3]. */
static int loss_value(ev *e, const mrb_node *n, const char *what, double v[3])
{
    value x = mrbl_eval(e, n);
    if (x.k == V_TUPLE) {
        if (!mrbl_want_vec(e, n, &x, 3, mrb_dim_none, what, 0, v))
            return 0;
    } else if (!mrbl_want_num(e, n, &x, mrb_dim_none, what))
        return 0;
    else
        v[0] = v[1] = v[2] = x.x;
    for (int i = 0; i < 3; i++)
        if (!loss_range(e, n, v[i]))
            return 0;
    return 1;
}

static int read_loss(ev *e, const mrb_node *blk, double *loss)
{
    const mrb_node *it = mrbl_find_item(blk, K_LOSS);
    if (!it)
        return 1;
    value v = mrbl_eval(e, it->a);
    if (!mrbl_want_num(e, it->a, &v, mrb_dim_none, "loss"))
        return 0;
    if (!loss_range(e, it->a, v.x))
        return 0;
    *loss = v.x;
    return 1;
}

/* 'table((f1, v1), (f2, v2), ..., reference = F)': a mount property against
 * frequency, each v a number or a vector (P, Q, R) of dimension d (loss:
 * none, at most 10).  Fills t (its arrays malloc'd) and the value at the
 * reference frequency into v[3].  Returns 0 after an error. */
static int read_table(ev *e, const mrb_node *call, mrb_dim d, const char *what, int loss, mrb_ftable *t, double v[3])
{
    int n = 0;
    double ref = 0;
    for (const mrb_node *a = call->list; a; a = a->next)
        n += a->kind != N_ARG;
    memset(t, 0, sizeof *t);
    if (n < 2) {
        mrb_error(e->d, call->loc, "a %s table takes two or more points (frequency, value), got %d", what, n);
        return 0;
    }
    t->f = mrb_xmalloc((size_t)n * sizeof *t->f);
    t->v = mrb_xmalloc(3 * (size_t)n * sizeof *t->v);
    int k = 0, ok = 1;
    for (const mrb_node *a = call->list; ok && a; a = a->next) {
        if (a->kind == N_ARG) {
            value r = mrbl_eval(e, a->a);
            if (strcmp(a->s, "reference")) {
                mrb_error(e->d, a->loc, "a %s table takes points and 'reference = F', not '%s'", what, a->s);
                ok = 0;
            } else if (!mrbl_want_hz(e, a->a, &r, "reference")) {
                ok = 0;
            } else if (!(r.x > 0)) {
                mrb_error(e->d, a->a->loc, "the reference frequency must be above 0 Hz, got %g Hz", r.x);
                ok = 0;
            } else
                ref = r.x;
            continue;
        }
        value p = mrbl_eval(e, a);
        if (p.k == V_ERR) {
            ok = 0;
            break;
        }
        if (p.k != V_TUPLE || p.n != 2) {
            mrb_error(e->d, a->loc, "point %d of a %s table is (frequency, %s), such as (10 Hz, %s)", k + 1, what,
                      what, loss ? "0.1" : "(1e5, 1e5, 3e5) N/m");
            ok = 0;
            break;
        }
        value f = p.it[0], x = p.it[1];
        if (!mrbl_want_hz(e, a, &f, "a table's frequency")) {
            ok = 0;
            break;
        }
        if (!(f.x > 0) || (k > 0 && !(f.x > t->f[k - 1]))) {
            mrb_error(e->d, a->loc, "the frequencies of a %s table are above 0 and increasing; point %d is at %g Hz",
                      what, k + 1, f.x);
            ok = 0;
            break;
        }
        t->f[k] = f.x;
        double *y = t->v + 3 * k;
        if (x.k == V_TUPLE) {
            if (!mrbl_want_vec(e, a, &x, 3, d, what, 0, y))
                ok = 0;
        } else if (!mrbl_want_num(e, a, &x, d, what))
            ok = 0;
        else
            y[0] = y[1] = y[2] = x.x;
        for (int i = 0; ok && i < 3; i++) {
            if (loss && !loss_range(e, a, y[i]))
                ok = 0;
            else if (!loss && !(y[i] >= 0)) {
                mrb_error(e->d, a->loc, "%s must not be negative, got %g", what, y[i]);
                ok = 0;
            }
        }
        k++;
    }
    if (!ok) {
        free(t->f);
        free(t->v);
        memset(t, 0, sizeof *t);
        return 0;
    }
    t->n = n;
    t->ref = ref;                    /* 0 when not given: the mount chooses (one_reference) */
    mrb_ftable_eval(t, t->f[0], v);
    return 1;
}

/* One reference frequency for all the tables of a mount: the one given
 * (the same in each table that gives one), else the first point of the
 * stiffness table, else of the first table; the mount's constant values are
 * the tables' values there.  Returns 0 after an error. */
static int one_reference(ev *e, const mrb_node *blk, mrb_mount_props *mt, mrb_ftable tab[MRB_FT_N])
{
    double ref = 0;
    int first = -1;
    for (int w = 0; w < MRB_FT_N; w++) {
        const mrb_ftable *t = &tab[w];
        if (!t->n)
            continue;
        if (first < 0)
            first = w;
        if (t->ref > 0 && ref > 0 && fabs(t->ref - ref) > 1e-12 * ref) {
            mrb_error(e->d, blk->loc, "mount '%s' gives two reference frequencies, %g Hz and %g Hz: its tables "
                      "share one", blk->s, ref, t->ref);
            return 0;
        }
        if (t->ref > 0)
            ref = t->ref;
    }
    if (first < 0)
        return 1;
    if (!(ref > 0))
        ref = tab[tab[MRB_FT_K].n ? MRB_FT_K : first].f[0];
    double *dst[MRB_FT_N] = {mt->k, mt->kr, mt->lossv, mt->lossr};
    for (int w = 0; w < MRB_FT_N; w++) {
        mrb_ftable *t = &tab[w];
        if (!t->n)
            continue;
        t->ref = ref;
        mrb_ftable_eval(t, ref, dst[w]);
    }
    return 1;
}

static int is_table(const mrb_node *it) { return it && it->a && it->a->kind == N_CALL && !strcmp(it->a->s, "table"); }

/* Mounts and links share one name space: is blk's name (key: read from
 * blk->s) new in it? */
static int new_element_name(ev *e, const mrb_node *blk, const mrb_tab_key *key, const char *kind)
{
    int im = mrb_tab_find(&e->mounts, key), il = mrb_tab_find(&e->links, key);
    if (im < 0 && il < 0)
        return 1;
    const char *was = im >= 0 ? "mount" : "link";
    int line = im >= 0 ? mrb_mount_loc(e->m, &e->m->mount[im]).line : e->m->link[il].loc.line;
    if (!strcmp(was, kind))
        mrb_error(e->d, blk->loc, "%s '%s' is already defined at line %d", kind, blk->s, line);
    else
        mrb_error(e->d, blk->loc, "'%s' is already a %s (line %d)", blk->s, was, line);
    return 0;
}

/* A mount's plan (plan.c): its kind and location, read from every item
 * but its ends and its centre. */
typedef struct mount_plan {
    mrbl_plan p;
    const mrb_mount_props *pr;
    int loc;
} mount_plan;

static int mount_reads(const ev *e, const mrb_node *it)
{
    if (it->kind == N_CONNECT || (it->kind == N_ITEM && it->op == K_CENTRE))
        return 0;
    return it->kind == N_ITEM && it->a && !it->b && mrbl_steady(e, it->a) ? 1 : -1;
}

/* The mount's kind from its items (orient .. travel), kept in the model;
 * NULL after an error, or when bad is set (an error before: the items are
 * still read, for their errors, but nothing is kept). */
static const mrb_mount_props *mount_kind(ev *e, const mrb_node *blk, int bad)
{
    mrb_mount_props pr;              /* its kind: the model keeps each once */
    memset(&pr, 0, sizeof pr);
    mrb_ftable tab[MRB_FT_N];        /* against frequency: kept only when one is given */
    memset(tab, 0, sizeof tab);
    mrb_m3_eye(pr.T);
    const mrb_node *it;
    if ((it = mrbl_find_item(blk, K_ORIENT)) && !mrbl_orientation(e, it->a, pr.T))
        bad = 1;
    static const struct { int kw; size_t off; const char *what; } props[] = {
        {K_STIFFNESS, offsetof(mrb_mount_props, k), "stiffness"},
        {K_DAMPING, offsetof(mrb_mount_props, c), "damping"},
        {K_RSTIFFNESS, offsetof(mrb_mount_props, kr), "rotational stiffness"},
        {K_RDAMPING, offsetof(mrb_mount_props, cr), "rotational damping"},
    };
    const mrb_dim dims[4] = {mrb_dim_stiffness, mrb_dim_damping, mrb_dim_rstiff, mrb_dim_rdamp};
    int given[4];
    for (int k = 0; k < 4; k++) {
        double *dst = (double *)((char *)&pr + props[k].off);
        it = mrbl_find_item(blk, props[k].kw);
        if (is_table(it) && (k == 0 || k == 2))      /* stiffness against frequency */
            given[k] = read_table(e, it->a, dims[k], props[k].what, 0, &tab[k ? MRB_FT_KR : MRB_FT_K], dst);
        else if (is_table(it)) {
            mrb_error(e->d, it->a->loc, "%s is a constant: tables of frequency are for the stiffness and the loss "
                      "factor, as data sheets give them", props[k].what);
            given[k] = 0;
        } else
            given[k] = read_values(e, blk, props[k].kw, 3, dims[k], props[k].what, dst);
        if (!given[k])
            bad = 1;
    }
    /* a torsion (hinge) spring has only the rotational stiffness */
    if (given[0] < 0 && given[2] < 0 && !blk->broken) {
        mrb_error(e->d, blk->loc, "mount '%s' has no stiffness: give 'stiffness (P, Q, R)' in N/m, or "
                  "'rotational stiffness (P, Q, R)' in N*m/rad for a torsion spring", blk->s);
        bad = 1;
    }
    /* loss factors: one, or per axis, or a table; 'rotational loss' apart,
       else the rotations take those of the translations */
    const mrb_node *ln = mrbl_find_item(blk, K_LOSS), *rn = mrbl_find_item(blk, K_RLOSS);
    for (int r = 0; r < 2; r++) {
        const mrb_node *x = r ? rn : ln;
        double *dst = r ? pr.lossr : pr.lossv;
        if (!x)
            continue;
        if (is_table(x)) {
            if (!read_table(e, x->a, mrb_dim_none, r ? "rotational loss" : "loss", 1,
                            &tab[r ? MRB_FT_RLOSS : MRB_FT_LOSS], dst))
                bad = 1;
        } else if (!loss_value(e, x->a, r ? "rotational loss" : "loss", dst))
            bad = 1;
    }
    if (ln && !rn && !bad) {
        memcpy(pr.lossr, pr.lossv, sizeof pr.lossr);
        const mrb_ftable *t = &tab[MRB_FT_LOSS];
        if (t->n) {
            mrb_ftable *u = &tab[MRB_FT_RLOSS];
            *u = *t;
            u->f = mrb_xmalloc((size_t)t->n * sizeof *u->f);
            u->v = mrb_xmalloc(3 * (size_t)t->n * sizeof *u->v);
            memcpy(u->f, t->f, (size_t)t->n * sizeof *u->f);
            memcpy(u->v, t->v, 3 * (size_t)t->n * sizeof *u->v);
        }
    }
    if (!bad && !one_reference(e, blk, &pr, tab))
        bad = 1;
    /* the travel: how far each axis deflects before the mount bottoms out */
    int tg = read_values(e, blk, K_TRAVEL, 3, mrb_dim_length, "travel", pr.travel);
    if (!tg)
        bad = 1;
    else if (tg > 0 && !(pr.travel[0] > 0 && pr.travel[1] > 0 && pr.travel[2] > 0)) {
        mrb_error(e->d, mrbl_find_item(blk, K_TRAVEL)->a->loc, "a mount's travel is a clearance above 0 on each "
                  "axis, got (%g, %g, %g) m", pr.travel[0], pr.travel[1], pr.travel[2]);
        bad = 1;
    }
    for (int i = 0; i < 3; i++)
        pr.loss = fmax(pr.loss, fmax(pr.lossv[i], pr.lossr[i]));
    if (bad) {
        for (int w = 0; w < MRB_FT_N; w++) {
            free(tab[w].f);
            free(tab[w].v);
        }
        return NULL;
    }
    for (int w = 0; w < MRB_FT_N && !pr.table; w++)
        if (tab[w].n) {
            pr.table = mrb_xmalloc(sizeof tab);
            memcpy(pr.table, tab, sizeof tab);
        }
    const mrb_mount_props *kept = mrb_model_mount_props(e->m, &pr);
    if (!kept)
        mrb_oom();
    return kept;
}

void mrbl_do_mount(ev *e, const mrb_node *blk, const mrb_node *stmt)
{
    static const int allowed[] = {-2, K_STIFFNESS, K_DAMPING, K_RSTIFFNESS, K_RDAMPING, K_LOSS, K_RLOSS, K_ORIENT,
                                  K_CENTRE, K_TRAVEL};
    mrb_model *m = e->m;
    const mount_plan *plan = (const mount_plan *)mrbl_plan_for(e, stmt, blk, mount_reads);
    int bad = !plan && !mrbl_check_items(e, blk, allowed, 10, "mount");   /* checked when it was made */
    mrb_tab_key key = mrb_tab_key_of(blk->s);        /* read once for the tables */
    if (!new_element_name(e, blk, &key, "mount"))
        bad = 1;
    mrb_mount mt;
    memset(&mt, 0, sizeof mt);
    if (!mrbl_read_connect(e, blk, "mount", mt.body, mt.p, NULL))
        bad = 1;
    /* the elastic centre: the point, or halfway between the two, or its own */
    double centre[3];
    const mrb_node *given_centre = mrbl_find_item(blk, K_CENTRE);
    if (given_centre && !mrbl_want_point(e, given_centre->a, centre))
        bad = 1;
    if (plan && mrbl_plan_count(e, &plan->p)) {
        if (bad)
            return;
        mt.pr = plan->pr;
        mt.loc = plan->loc;
    } else {
        mrbl_plan_mark mk = mrbl_plan_start(e, blk, mount_reads);
        mt.pr = mount_kind(e, blk, bad);
        mrbl_plan_read(e, &mk);
        if (!mt.pr)
            return;
        if ((mt.loc = mrb_model_mount_loc(m, blk->loc)) < 0)
            mrb_oom();
        mount_plan *kept = mrbl_plan_keep(e, stmt, blk, mk, sizeof *kept);
        if (kept) {
            kept->pr = mt.pr;
            kept->loc = mt.loc;
        }
    }
    mrbl_ground_first(mt.body, mt.p);
    mt.centre = -1;
    if (given_centre) {          /* kept apart unless it is the halfway point */
        double half[3];
        mrb_mount_centre(m, &mt, half);
        if (memcmp(half, centre, sizeof half) && (mt.centre = mrb_model_mount_centre(m, centre)) < 0)
            mrb_oom();
    }
    m->mount = mrbl_grow(m->mount, m->nmount, &e->capmount, sizeof *m->mount);
    mt.name = mrbl_name(e, blk->s);
    m->mount[m->nmount] = mt;
    key.s = mt.name;                                 /* the model's copy, for the table to keep */
    mrb_tab_add(&e->mounts, &key, m->nmount);
    m->nmount++;
}

void mrbl_do_link(ev *e, const mrb_node *blk)
{
    static const int allowed[] = {-2, K_STIFFNESS, K_DAMPING, K_LOSS, K_ORIENT};
    mrb_model *m = e->m;
    int bad = !mrbl_check_items(e, blk, allowed, 5, "link");
    const mrb_node *orient = mrbl_find_item(blk, K_ORIENT);
    if (orient) {
        mrb_error(e->d, orient->loc, "a link has no 'orient': it acts along the line from its first point to its "
                  "second (a mount with 'orient' has three axes)");
        bad = 1;
    }
    mrb_tab_key key = mrb_tab_key_of(blk->s);
    if (!new_element_name(e, blk, &key, "link"))
        bad = 1;
    mrb_link lk;
    memset(&lk, 0, sizeof lk);
    lk.loc = blk->loc;
    int two = 0;
    if (!mrbl_read_connect(e, blk, "link", lk.body, lk.p, &two))
        bad = 1;
    else {
        double d[3];
        for (int k = 0; k < 3; k++)
            d[k] = lk.p[1][k] - lk.p[0][k];
        lk.length = mrb_v3_norm(d);
        if (!two || !(lk.length > 0)) {
            mrb_error(e->d, find_connect(blk)->loc, "link '%s' acts along the line between its two points: give two "
                      "different points, 'connect A at P1 to B at P2'", blk->s);
            bad = 1;
        } else
            for (int k = 0; k < 3; k++)
                lk.e[k] = d[k] / lk.length;
    }
    int gk = read_values(e, blk, K_STIFFNESS, 1, mrb_dim_stiffness, "stiffness", &lk.k);
    if (!gk)
        bad = 1;
    else if (gk < 0 && !blk->broken) {
        mrb_error(e->d, blk->loc, "link '%s' has no stiffness: give 'stiffness K' in N/m along its line", blk->s);
        bad = 1;
    }
    if (!read_values(e, blk, K_DAMPING, 1, mrb_dim_damping, "damping", &lk.c))
        bad = 1;
    if (!read_loss(e, blk, &lk.loss))
        bad = 1;
    if (bad)
        return;
    if (lk.body[1] == MRB_GROUND) {          /* ground at end i; the line keeps its direction */
        mrbl_ground_first(lk.body, lk.p);
        for (int k = 0; k < 3; k++)
            lk.e[k] = -lk.e[k];
    }
    m->link = mrbl_grow(m->link, m->nlink, &e->caplink, sizeof *m->link);
    lk.name = mrbl_name(e, blk->s);
    m->link[m->nlink] = lk;
    key.s = m->link[m->nlink].name;
    mrb_tab_add(&e->links, &key, m->nlink);
    m->nlink++;
}

/* A mount's stiffness along one axis, on the body at one of its ends: the
 * largest and the smallest above zero of every body, with where they are. */
typedef struct span {
    double k;
    int mount, axis;
} span;

void mrbl_stiffness_span(ev *e)
{
    const mrb_model *m = e->m;
    span *hi = mrb_xcalloc((size_t)m->nbody + 1, sizeof *hi), *lo = mrb_xcalloc((size_t)m->nbody + 1, sizeof *lo);
    const mrb_mount_props *kind = NULL;    /* the kind of the mount before, and of it: */
    span top = {0, 0, 0}, low = {0, 0, 0};   /* its largest stiffness and its smallest above zero */
    for (int i = 0; i < m->nmount; i++) {
        if (m->mount[i].pr != kind) {     /* a loop's mounts come in runs of one kind */
            kind = m->mount[i].pr;
            top = low = (span){0, 0, 0};
            for (int a = 0; a < 3; a++) {     /* the first axis of each, as below */
                double k = kind->k[a];
                if (!(k > 0))
                    continue;
                if (k > top.k)
                    top = (span){k, 0, a};
                if (!(low.k > 0) || k < low.k)
                    low = (span){k, 0, a};
            }
        }
        if (!(top.k > 0))
            continue;
        for (int end = 0; end < 2; end++) {
            int b = m->mount[i].body[end];
            if (b == MRB_GROUND || (end == 1 && b == m->mount[i].body[0]))
                continue;
            /* as the axes one by one would leave them */
            if (top.k > hi[b].k)
                hi[b] = (span){top.k, i, top.axis};
            if (!(lo[b].k > 0) || low.k < lo[b].k)
                lo[b] = (span){low.k, i, low.axis};
        }
    }
    int worst = -1, count = 0;
    double ratio = 0;
    for (int b = 0; b < m->nbody; b++) {
        if (!(lo[b].k > 0) || !(hi[b].k > MRB_SPAN_MAX * lo[b].k))
            continue;
        count++;
        if (hi[b].k / lo[b].k > ratio) {
            ratio = hi[b].k / lo[b].k;
            worst = b;
        }
    }
    if (worst >= 0) {
        static const char axis[3] = {'P', 'Q', 'R'};
        const mrb_mount *s = &m->mount[hi[worst].mount], *w = &m->mount[lo[worst].mount];
        char others[64] = "";
        if (count > 1)
            snprintf(others, sizeof others, " (and on %d other bod%s)", count - 1, count == 2 ? "y" : "ies");
        mrb_warning(e->d, mrb_mount_loc(m, s), "on body '%s'%s, mount '%s' along %c is %.3g times stiffer (%.4g N/m) than mount '%s' "
                    "along %c (%.4g N/m): in double precision the softer stiffness is lost to the roundoff of the "
                    "stiffer one where they share coordinates, and the motions it governs are not to be trusted; "
                    "make the stiff mount a joint, or soften it below %.3g N/m",
                    m->body[worst].name, others, s->name, axis[hi[worst].axis], ratio, hi[worst].k, w->name,
                    axis[lo[worst].axis], lo[worst].k, MRB_SPAN_MAX * lo[worst].k);
    }
    free(hi);
    free(lo);
}
