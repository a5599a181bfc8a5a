/* model.c -- the model's lifetime (an optimisation's problem too), DOF labels and time functions. */
#include "config.h"
#include "mrb.h"
#include "mrb_design.h"
#include "base/util.h"
#include "model/model.h"

#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char *const mrb_dof_names[6] = {"x", "y", "z", "alpha", "beta", "gamma"};

void mrb_optspec_free(mrb_optspec *s)
{
    if (!s)
        return;
    for (int i = 0; i < s->nvar; i++)
        free(s->var[i].name);
    free(s->var);
    free(s->target);
    free(s);
}

void mrb_analysis_clear(mrb_analysis *a)
{
    for (int j = 0; j < a->npoint; j++)
        free(a->point[j].name);
    free(a->point);
    free(a->ic);
    free(a->bodies);
    free(a->mounts);
    free(a->loads);
    a->loads = NULL;
    free(a->params);
    a->params = NULL;
    mrb_optspec_free(a->opt);
    a->opt = NULL;
    free(a->frag_f);
    free(a->frag_a);
    a->frag_f = a->frag_a = NULL;
    a->nfrag = 0;
    free(a->list);
    a->list = NULL;
    for (int j = 0; j < a->nrin; j++) {
        free(a->rin[j].name);
        free(a->rin[j].f);
        free(a->rin[j].s);
    }
    free(a->rin);
    free(a->rcorr);
    a->rin = NULL;
    a->rcorr = NULL;
    a->nrin = a->nrcorr = 0;
    a->nlist = 0;
    a->point = NULL;
    a->ic = NULL;
    a->bodies = a->mounts = NULL;
    a->npoint = a->nic = 0;
}

/* Records of one size, each kept once, found by their bytes: an
 * open-addressed table of indices + 1 into rec (0: empty, at most half
 * full), and the few found last. */
#define RECENT_KINDS 4
struct kinds {
    size_t cap;
    int *slot;
    void **rec;              /* the records, each malloc'd, k's own */
    int n, caprec;
    int capout;              /* the room in the model's own array of them (room) */
    int recent[RECENT_KINDS];  /* the kinds found last (index + 1): a loop's few, without the hash */
    unsigned next_recent;
};

/* What libmrb keeps beside a model: the kinds of mounts and of bodies by
 * their numbers, and the elements' names.  A million mounts are a million
 * names of about ten bytes: packed end to end in an arena
 * (mrb_arena_pack), they take a third of what as many malloc'd strings do. */
struct mrb_model_own {
    struct kinds mkinds, bkinds;   /* indices into mprop, bprop */
    struct kinds lkinds;           /* the mounts' locations, each once (a loop's mounts
                                      share their statement's): its own copies */
    mrb_arena names;
    /* the elastic centres given apart from a mount's points */
    double (*centre)[3];
    int ncentre, capcentre;
};

static struct mrb_model_own *own(mrb_model *m)
{
    return m->own ? m->own : (m->own = calloc(1, sizeof *m->own));
}

char *mrb_model_name(mrb_model *m, const char *s)
{
    struct mrb_model_own *x = own(m);
    return x ? mrb_arena_pack(&x->names, s) : NULL;
}

int mrb_model_mount_centre(mrb_model *m, const double c[3])
{
    struct mrb_model_own *x = own(m);
    if (!x || x->ncentre == INT_MAX)
        return -1;
    if (x->ncentre == x->capcentre) {
        int cap = x->capcentre ? (x->capcentre > INT_MAX / 2 ? INT_MAX : 2 * x->capcentre) : 16;
        double(*a)[3] = realloc(x->centre, (size_t)cap * sizeof *a);
        if (!a)
            return -1;
        x->centre = a;
        x->capcentre = cap;
    }
    memcpy(x->centre[x->ncentre], c, sizeof x->centre[0]);
    return x->ncentre++;
}

void mrb_mount_centre(const mrb_model *m, const mrb_mount *mt, double c[3])
{
    if (mt->centre >= 0 && m->own && mt->centre < m->own->ncentre)
        memcpy(c, m->own->centre[mt->centre], 3 * sizeof *c);
    else
        for (int k = 0; k < 3; k++)
            c[k] = 0.5 * (mt->p[0][k] + mt->p[1][k]);
}


/* The hash reads a record's bytes as words, and memcmp compares them: no
 * padding in any of the three kinds of record.  So -0.0 and 0.0 make two
 * kinds, which costs only their memory. */
_Static_assert(sizeof(mrb_mount_props) == 31 * sizeof(double) + sizeof(mrb_ftable *) &&
                   sizeof(mrb_mount_props) % 8 == 0,
               "mrb_mount_props is doubles and a pointer, with no padding");
_Static_assert(sizeof(mrb_body_props) == 36 * sizeof(double) + 2 * sizeof(int),
               "mrb_body_props is doubles and two ints, with no padding");
_Static_assert(sizeof(mrb_loc) == 5 * sizeof(int), "mrb_loc is five ints, with no padding");

static uint64_t kind_hash(const void *rec, size_t size)
{
    uint64_t h = 0x9e3779b97f4a7c15u;
    for (size_t i = 0; i < size; i += 8) {
        uint64_t w = 0;                        /* the last word may be short (a location's five ints) */
        memcpy(&w, (const char *)rec + i, size - i < 8 ? size - i : 8);
        h ^= w;
        h *= 0xff51afd7ed558ccdu;
        h ^= h >> 32;
    }
    return h;
}

/* Where rec goes in the table slot (cap entries) of k's records: its
 * equal's slot, or the empty one its probe ends at. */
static int *kind_slot(const struct kinds *k, int *slot, size_t cap, const void *rec, size_t size)
{
    for (size_t i = kind_hash(rec, size) & (cap - 1);; i = (i + 1) & (cap - 1))
        if (!slot[i] || !memcmp(k->rec[slot[i] - 1], rec, size))
            return &slot[i];
}

/* The next size of an array of cap records: 0 when it cannot grow. */
static int next_cap(int cap)
{
    return cap > INT_MAX / 2 ? 0 : cap ? 2 * cap : 16;
}

/* The index in k of the kept copy of rec (size bytes): an equal one's, or
 * a new copy's (*isnew), which k owns; with unique it is new and never
 * matched (a mount kind with a table).  -1 out of memory. */
static int keep(struct kinds *k, const void *rec, size_t size, int unique, int *isnew)
{
    *isnew = 0;
    int *slot = NULL;
    if (!unique) {
        if (2 * ((size_t)k->n + 1) > k->cap) {         /* grow, and index again what the table holds */
            size_t cap = k->cap ? 2 * k->cap : 64;
            int *sl = calloc(cap, sizeof *sl);
            if (!sl)
                return -1;
            for (size_t i = 0; i < k->cap; i++)
                if (k->slot[i])
                    *kind_slot(k, sl, cap, k->rec[k->slot[i] - 1], size) = k->slot[i];
            free(k->slot);
            k->slot = sl;
            k->cap = cap;
        }
        for (int r = 0; r < RECENT_KINDS; r++)
            if (k->recent[r] && !memcmp(k->rec[k->recent[r] - 1], rec, size))
                return k->recent[r] - 1;
        slot = kind_slot(k, k->slot, k->cap, rec, size);
        if (*slot) {
            k->recent[k->next_recent++ % RECENT_KINDS] = *slot;
            return *slot - 1;
        }
    }
    if (k->n == k->caprec) {
        int cap = next_cap(k->caprec);
        void **a = cap ? realloc(k->rec, (size_t)cap * sizeof *a) : NULL;
        if (!a)
            return -1;
        k->rec = a;
        k->caprec = cap;
    }
    void *c = malloc(size);
    if (!c)
        return -1;
    memcpy(c, rec, size);
    k->rec[k->n++] = c;
    if (slot) {
        *slot = k->n;
        k->recent[k->next_recent++ % RECENT_KINDS] = k->n;
    }
    *isnew = 1;
    return k->n - 1;
}

/* arr, the model's array of k's records, with room for the one keep may
 * add: grown only when full.  NULL out of memory (arr kept). */
static void *room(struct kinds *k, void *arr, size_t elsize)
{
    if (k->n < k->capout)
        return arr;
    int cap = next_cap(k->capout);
    void *a = cap ? realloc(arr, (size_t)cap * elsize) : NULL;
    if (a)
        k->capout = cap;
    return a;
}

const mrb_mount_props *mrb_model_mount_props(mrb_model *m, const mrb_mount_props *pr)
{
    struct mrb_model_own *x = own(m);
    mrb_mount_props **a = x ? room(&x->mkinds, m->mprop, sizeof *a) : NULL;
    if (!a)
        return NULL;
    m->mprop = a;
    int isnew, i = keep(&x->mkinds, pr, sizeof *pr, pr->table != NULL, &isnew);
    if (i >= 0 && isnew)
        m->mprop[m->nmprop++] = x->mkinds.rec[i];
    return i >= 0 ? m->mprop[i] : NULL;
}

const mrb_body_props *mrb_model_body_props(mrb_model *m, const mrb_body_props *pr)
{
    struct mrb_model_own *x = own(m);
    mrb_body_props **a = x ? room(&x->bkinds, m->bprop, sizeof *a) : NULL;
    if (!a)
        return NULL;
    m->bprop = a;
    int isnew, i = keep(&x->bkinds, pr, sizeof *pr, 0, &isnew);
    if (i >= 0 && isnew)
        m->bprop[m->nbprop++] = x->bkinds.rec[i];
    return i >= 0 ? m->bprop[i] : NULL;
}

int mrb_model_mount_loc(mrb_model *m, mrb_loc l)
{
    struct mrb_model_own *x = own(m);
    int isnew;
    return x ? keep(&x->lkinds, &l, sizeof l, 0, &isnew) : -1;
}

mrb_loc mrb_mount_loc(const mrb_model *m, const mrb_mount *mt)
{
    return m->own && mt->loc >= 0 && mt->loc < m->own->lkinds.n ? *(const mrb_loc *)m->own->lkinds.rec[mt->loc]
                                                                 : mrb_noloc;
}

void mrb_model_free(mrb_model **mp)
{
    mrb_model *m = *mp;
    if (!m)
        return;
    for (int i = 0; i < m->nbody; i++) {
        for (int j = 0; j < m->body[i].npoint; j++)
            free(m->body[i].point[j].name);
        free(m->body[i].point);
        for (int j = 0; j < m->body[i].npart; j++)
            free(m->body[i].part[j].name);
        free(m->body[i].part);
    }
    for (int i = 0; i < m->nmprop; i++) {
        mrb_ftable *t = m->mprop[i]->table;
        for (int w = 0; t && w < MRB_FT_N; w++) {
            free(t[w].f);
            free(t[w].v);
        }
        free(t);
    }
    free(m->mprop);                     /* the kinds themselves are the model's own's */
    free(m->bprop);
    if (m->own) {
        struct kinds *ks[3] = {&m->own->mkinds, &m->own->bkinds, &m->own->lkinds};
        for (int k = 0; k < 3; k++) {
            for (int i = 0; i < ks[k]->n; i++)
                free(ks[k]->rec[i]);
            free(ks[k]->rec);
            free(ks[k]->slot);
        }
        free(m->own->centre);
        mrb_arena_free(&m->own->names);
    }
    free(m->own);
    free(m->joint);
    for (int i = 0; i < m->nmpc; i++) {
        free(m->mpc[i].name);
        free(m->mpc[i].dof);
        free(m->mpc[i].c);
    }
    free(m->mpc);
    for (int i = 0; i < m->nload; i++) {
        for (int j = 0; j < m->load[i].nterm; j++) {
            free(m->load[i].term[j].f.t);
            free(m->load[i].term[j].f.v);
        }
        free(m->load[i].term);
        free(m->load[i].name);
    }
    for (int i = 0; i < m->nanalysis; i++)
        mrb_analysis_clear(&m->analysis[i]);
    for (int i = 0; i < m->nbases; i++) {
        for (int j = 0; j < m->bases[i].nterm; j++) {
            free(m->bases[i].term[j].f.t);
            free(m->bases[i].term[j].f.v);
        }
        free(m->bases[i].term);
        free(m->bases[i].name);
    }
    free(m->bases);
    free(m->base_term);                       /* copies: the tables are the bases' */
    free(m->body);
    free(m->mount);
    free(m->link);
    free(m->load);
    free(m->analysis);
    for (int i = 0; i < m->nlet; i++)
        free(m->let[i].name);
    free(m->let);
    for (int i = 0; i < m->ndef; i++) {
        free((char *)m->def[i].name);
        free((char *)m->def[i].value);
        free((char *)m->def[i].file);
    }
    free(m->def);
    free(m->text);
    free(m->title);
    free(m->file);
    free(m);
    *mp = NULL;
}

const mrb_model *mrb_model_case(const mrb_model *m, const mrb_analysis *a, mrb_model *v)
{
    *v = *m;
    v->load = NULL;
    v->base_term = NULL;
    if (!a || !a->loads)
        return m;
    v->load = mrb_xcalloc((size_t)m->nload + 1, sizeof *v->load);
    v->nload = 0;
    for (int i = 0; i < m->nload; i++)
        if (mrb_name_match(a->loads, m->load[i].name))
            v->load[v->nload++] = m->load[i];
    v->base = MRB_BASE_NONE;
    v->nbase = 0;
    int nt = 0;
    for (int i = 0; i < m->nbases; i++)
        nt += m->bases[i].nterm;
    v->base_term = mrb_xcalloc((size_t)nt + 1, sizeof *v->base_term);
    for (int i = 0; i < m->nbases; i++)    /* the parser saw that they are of one kind */
        if (mrb_name_match(a->loads, m->bases[i].name)) {
            v->base = m->bases[i].kind;
            memcpy(v->base_term + v->nbase, m->bases[i].term, (size_t)m->bases[i].nterm * sizeof *v->base_term);
            v->nbase += m->bases[i].nterm;
        }
    return v;
}

void mrb_model_case_free(mrb_model *v)
{
    free(v->load);
    free(v->base_term);
    v->load = NULL;
    v->base_term = NULL;
}

const char *mrb_dof_label(const mrb_model *m, long i, char *buf, size_t len)
{
    snprintf(buf, len, "%s.%s", m->body[i / 6].name, mrb_dof_names[i % 6]);
    return buf;
}

/* The limit from the left at t: what an integrator stepping up to a
 * discontinuity at t must see.  Only rect, step, a started sine and the
 * sawtooths' sudden edges jump. */
double mrb_tfunc_eval_left(const mrb_tfunc *f, double t)
{
    switch (f->kind) {
    case MRB_TF_SAWTOOTH:
        if (!(f->fall > 0) && t == f->start + f->width)
            return 1;
        return mrb_tfunc_eval(f, t);
    case MRB_TF_ISAWTOOTH:
    case MRB_TF_TRAPEZOID:
        if (t == f->start)
            return 0;
        if (f->kind == MRB_TF_TRAPEZOID && !(f->fall > 0) && t == f->start + f->rise + f->width)
            return 1;
        return mrb_tfunc_eval(f, t);
    case MRB_TF_STEP:
        return t > f->start ? 1 : 0;
    case MRB_TF_RECT:
        return t > f->start && t <= f->start + f->width ? 1 : 0;
    case MRB_TF_HALFSINE:
        return t > f->start && t <= f->start + f->width ? sin(M_PI * (t - f->start) / f->width) : 0;
    case MRB_TF_SINE:
        if (isfinite(f->start) && t <= f->start)
            return 0;
        return mrb_tfunc_eval(f, t);
    default:
        return mrb_tfunc_eval(f, t);
    }
}

static void add_break(double **t, int *n, int *cap, double x)
{
    if (*n == *cap) {
        *cap = *cap ? 2 * *cap : 16;
        *t = realloc(*t, (size_t)*cap * sizeof **t);
    }
    (*t)[(*n)++] = x;
}

int mrb_tfunc_corners(const mrb_tfunc *f, double c[4])
{
    double s = f->start;
    switch (f->kind) {
    case MRB_TF_STEP:
        c[0] = s;
        return 1;
    case MRB_TF_SINE:
        c[0] = s;
        return isfinite(s) ? 1 : 0;
    case MRB_TF_RECT:
    case MRB_TF_RAMP:
    case MRB_TF_HALFSINE:
    case MRB_TF_HAVERSINE:
        c[0] = s;
        c[1] = s + f->width;
        return 2;
    case MRB_TF_SAWTOOTH:
        c[0] = s;
        c[1] = s + f->width;
        c[2] = s + f->width + f->fall;
        return f->fall > 0 ? 3 : 2;
    case MRB_TF_ISAWTOOTH: {
        int k = 0;
        c[k++] = s;
        if (f->rise > 0)
            c[k++] = s + f->rise;
        c[k++] = s + f->rise + f->width;
        return k;
    }
    case MRB_TF_TRAPEZOID: {
        int k = 0;
        c[k++] = s;
        if (f->rise > 0)
            c[k++] = s + f->rise;
        c[k++] = s + f->rise + f->width;
        if (f->fall > 0)
            c[k++] = s + f->rise + f->width + f->fall;
        return k;
    }
    default:
        return 0;
    }
}

int mrb_pulse_windows(const mrb_model *m, double *t0, double *t1, int *base, int max)
{
    int k = 0;
    for (int l = 0; l <= m->nload; l++) {
        int nt = l < m->nload ? m->load[l].nterm : m->nbase;
        for (int j = 0; j < nt; j++) {
            const mrb_tfunc *f = l < m->nload ? &m->load[l].term[j].f : &m->base_term[j].f;
            double c[4];
            int nc = f->kind == MRB_TF_STEP || f->kind == MRB_TF_SINE ? 0 : mrb_tfunc_corners(f, c);
            if (f->kind == MRB_TF_TABLE && f->n > 1) {
                c[0] = f->t[0];
                c[1] = f->t[f->n - 1];
                nc = 2;
            }
            if (nc < 2)
                continue;
            if (k < max) {
                t0[k] = c[0];
                t1[k] = c[nc - 1];
                if (base)
                    base[k] = l == m->nload;
            }
            k++;
        }
    }
    return k;
}

/* Add the corners of f (a table's points) to the list t. */
static void add_corners(double **t, int *n, int *cap, const mrb_tfunc *f)
{
    if (f->kind == MRB_TF_TABLE) {
        for (int i = 0; i < f->n; i++)
            add_break(t, n, cap, f->t[i]);
        return;
    }
    double c[4];
    for (int i = 0, k = mrb_tfunc_corners(f, c); i < k; i++)
        add_break(t, n, cap, c[i]);
}

static int cmpd(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int mrb_breakpoints(const mrb_model *m, double t0, double t1, double **out)
{
    double *t = NULL;
    int n = 0, cap = 0;
    for (int l = 0; l < m->nload; l++)
        for (int k = 0; k < m->load[l].nterm; k++)
            add_corners(&t, &n, &cap, &m->load[l].term[k].f);
    for (int k = 0; k < m->nbase; k++)                /* the base's history too */
        add_corners(&t, &n, &cap, &m->base_term[k].f);
    if (n)
        qsort(t, (size_t)n, sizeof *t, cmpd);
    int k = 0;
    for (int i = 0; i < n; i++) {
        if (!(t[i] > t0) || !(t[i] < t1))
            continue;
        if (k && t[i] - t[k - 1] <= 1e-12 * (fabs(t[i]) + 1e-300))
            continue;
        t[k++] = t[i];
    }
    *out = t;
    return k;
}

/* Edges are half-open: a rect is 1 on [start, start + width). */
double mrb_tfunc_eval(const mrb_tfunc *f, double t)
{
    switch (f->kind) {
    case MRB_TF_CONST:
        return 1;
    case MRB_TF_STEP:
        return t >= f->start ? 1 : 0;
    case MRB_TF_RECT:
        return t >= f->start && t < f->start + f->width ? 1 : 0;
    case MRB_TF_RAMP:
        return t < f->start ? 0 : t >= f->start + f->width ? 1 : (t - f->start) / f->width;
    case MRB_TF_HALFSINE:
        return t >= f->start && t < f->start + f->width ? sin(M_PI * (t - f->start) / f->width) : 0;
    case MRB_TF_HAVERSINE:
        return t >= f->start && t < f->start + f->width ? 0.5 * (1 - cos(2 * M_PI * (t - f->start) / f->width)) : 0;
    case MRB_TF_SAWTOOTH: {
        double tau = t - f->start;
        if (tau < 0)
            return 0;
        if (tau < f->width)
            return tau / f->width;
        return tau < f->width + f->fall ? 1 - (tau - f->width) / f->fall : 0;
    }
    case MRB_TF_ISAWTOOTH: {
        double tau = t - f->start;
        if (tau < 0)
            return 0;
        if (tau < f->rise)
            return tau / f->rise;
        return tau < f->rise + f->width ? 1 - (tau - f->rise) / f->width : 0;
    }
    case MRB_TF_TRAPEZOID: {
        double tau = t - f->start;
        if (tau < 0)
            return 0;
        if (tau < f->rise)
            return tau / f->rise;
        if (tau < f->rise + f->width)
            return 1;
        return tau < f->rise + f->width + f->fall ? 1 - (tau - f->rise - f->width) / f->fall : 0;
    }
    case MRB_TF_SINE:           /* the phase counts from start, when given */
        if (!isfinite(f->start))
            return sin(2 * M_PI * f->freq * t + f->phase);
        return t >= f->start ? sin(2 * M_PI * f->freq * (t - f->start) + f->phase) : 0;
    case MRB_TF_TABLE: {
        if (t <= f->t[0])
            return f->v[0];
        if (t >= f->t[f->n - 1])
            return f->v[f->n - 1];
        int lo = 0, hi = f->n - 1;
        while (hi - lo > 1) {
            int mid = (lo + hi) / 2;
            if (f->t[mid] <= t)
                lo = mid;
            else
                hi = mid;
        }
        double w = (t - f->t[lo]) / (f->t[hi] - f->t[lo]);
        return f->v[lo] + w * (f->v[hi] - f->v[lo]);
    }
    }
    return 0;
}
