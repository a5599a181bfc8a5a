/* study.c -- one model over many parameter sets ('mrb study'): a table of
 * values for its lets, or Monte Carlo samples of factors on them; each
 * case parsed, assembled and analysed: its modes by family (a family is the
 * coordinate that dominates a mode of the nominal model), the energy share
 * of that coordinate, the bodies' static deflection, the RMS of a random
 * analysis.  The cases run in one process, in parallel processes (jobs),
 * or as a share of a run across machines (first, stride: an MPI rank);
 * then the table of cases, its statistics and its figures. */
#include "config.h"
#include "mrb.h"
#include "base/util.h"
#include "output/out.h"

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

#define MAX_FAMILIES 24          /* mode families followed */
#define MAX_STATIC_BODIES 8      /* bodies whose static deflection is written */

enum { DIST_NORMAL, DIST_UNIFORM };

struct mrb_study {
    char *model, *title;     /* the model's file and title */
    const mrb_define *base;  /* the user's -D and -P, applied to every case */
    int nbase;
    long limit[MRB_NLIMITS];
    int nparam;
    char **param;
    int ncase;
    char **value;            /* a table: ncase x nparam expressions */
    double *factor;          /* Monte Carlo: ncase x nparam factors on the lets' values */
    int *dist;
    double *spread;          /* the relative standard deviation, or half-width */
    double *nominal;         /* Monte Carlo: each let's own value in SI, of the nominal model */
    /* the results, fixed by the nominal case */
    int ncol;
    char **col;
    int nfam;
    long famdof[MAX_FAMILIES];
    int famrank[MAX_FAMILIES];   /* the n-th mode of the case with that dominant coordinate */
    int nmodes;
    int nsb;
    int sbody[MAX_STATIC_BODIES];
    double stime;
    int has_static, random, nrand;
    int nbody;               /* of the nominal model: every case must have as many */
    int prepared;
};

static void add_col(mrb_study *s, const char *fmt, const char *a, const char *b)
{
    char buf[600];
    snprintf(buf, sizeof buf, fmt, a, b);
    s->col = mrb_xrealloc(s->col, (size_t)(s->ncol + 1) * sizeof *s->col);
    s->col[s->ncol++] = mrb_xstrdup(buf);
}

static mrb_study *new_study(const char *model, const mrb_define *base, int nbase, mrb_diag *d)
{
    mrb_study *s = mrb_xcalloc(1, sizeof *s);
    s->model = mrb_xstrdup(model);
    s->base = base;
    s->nbase = nbase;
    s->random = -1;
    for (int i = 0; i < MRB_NLIMITS; i++)
        s->limit[i] = mrb_diag_limit(d, i);
    return s;
}

/* Split one CSV line in place into at most max fields (quotes allowed);
 * returns the count, or -1 when there are more. */
static int split(char *line, char **field, int max)
{
    int n = 0;
    char *p = line;
    for (;;) {
        while (*p == ' ' || *p == '\t')
            p++;
        if (n == max)
            return -1;
        char *start = p, *out = p;
        if (*p == '"') {
            start = out = ++p;
            while (*p && !(*p == '"' && p[1] != '"'))
                *out++ = *p == '"' ? (p++, '"') : *p, p++;
            if (*p == '"')
                p++;
            while (*p && *p != ',')
                p++;
        } else {
            while (*p && *p != ',')
                p++;
            out = p;
            while (out > start && (out[-1] == ' ' || out[-1] == '\t' || out[-1] == '\r'))
                out--;
        }
        char sep = *p;
        *out = '\0';
        field[n++] = start;
        if (sep != ',')
            return n;
        p++;
    }
}

mrb_study *mrb_study_table(const char *model, const char *csv, const mrb_define *base, int nbase, mrb_diag *d)
{
    FILE *f = fopen(csv, "r");
    if (!f) {
        mrb_error(d, mrb_noloc, "cannot read the study table '%s': %s", csv, strerror(errno));
        return NULL;
    }
    /* the whole file, a source of the diagnostics: errors point into it */
    size_t len = 0, cap = 1 << 16;
    char *text = mrb_xmalloc(cap + 1);
    size_t got;
    while ((got = fread(text + len, 1, cap - len, f)) > 0)
        if ((len += got) == cap && cap < ((size_t)1 << 26))
            text = mrb_xrealloc(text, (cap *= 2) + 1);
    int big = !feof(f);
    fclose(f);
    text[len] = '\0';
    if (big) {
        mrb_error(d, mrb_noloc, "the study table '%s' is larger than 64 MB", csv);
        free(text);
        return NULL;
    }
    int src = mrb_diag_adopt_source(d, csv, text, len);
    mrb_study *s = new_study(model, base, nbase, d);
    char *field[256], *line = mrb_xmalloc(len + 1);
    int lineno = 0, bad = 0;
    for (const char *p = text; *p && !bad;) {
        size_t n = strcspn(p, "\n");
        lineno++;
        memcpy(line, p, n);
        line[n] = '\0';
        p += n + (p[n] == '\n');
        line[strcspn(line, "\r")] = '\0';
        char *t = line + strspn(line, " \t");
        if (lineno == 1 && !strncmp(t, "\xef\xbb\xbf", 3))
            t += 3;
        if (!*t || *t == '#')
            continue;                    /* blank lines and comments */
        int nf = split(t, field, 256);
        mrb_loc at = {src, lineno, 1, lineno, 1};
        if (!s->nparam) {                /* the header: the lets' names */
            if (nf < 1) {
                mrb_error(d, at, "the header names more than 256 parameters");
                bad = 1;
                break;
            }
            s->param = mrb_xmalloc((size_t)nf * sizeof *s->param);
            for (int j = 0; j < nf; j++) {
                const char *x = field[j];
                if (!*x || (*x >= '0' && *x <= '9') ||
                    strspn(x, "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_") != strlen(x)) {
                    at.col = at.ecol = (int)(x - line) + 1;
                    mrb_error(d, at, "column %d of the header is '%s', expected the name of a 'let' of the model",
                              j + 1, x);
                    bad = 1;
                }
                s->param[j] = mrb_xstrdup(x);
            }
            s->nparam = nf;
            continue;
        }
        if (nf != s->nparam) {
            char count[32];
            snprintf(count, sizeof count, nf < 0 ? "more than 256" : "%d", nf);
            mrb_error(d, at, "%s values, expected %d (one for each of the header's names)", count, s->nparam);
            bad = 1;
            continue;
        }
        s->value = mrb_xrealloc(s->value, (size_t)(s->ncase + 1) * (size_t)s->nparam * sizeof *s->value);
        for (int j = 0; j < nf; j++) {
            if (!*field[j]) {
                at.col = at.ecol = (int)(field[j] - line) + 1;
                mrb_error(d, at, "the value of '%s' is empty", s->param[j]);
                bad = 1;
            }
            s->value[(size_t)s->ncase * (size_t)s->nparam + (size_t)j] = mrb_xstrdup(field[j]);
        }
        s->ncase++;
    }
    free(line);
    if (!bad && !s->ncase)
        mrb_error(d, (mrb_loc){src, lineno ? lineno : 1, 1, lineno ? lineno : 1, 1}, "the study table has no "
                  "cases (a header of the lets' names, then a row of their values for each case)");
    if (bad || !s->ncase) {
        mrb_study_free(s);
        return NULL;
    }
    return s;
}

/* splitmix64: a small generator of good quality, the same everywhere */
static uint64_t next(uint64_t *x)
{
    uint64_t z = (*x += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

static double uniform01(uint64_t *x)
{
    return ((double)(next(x) >> 11) + 0.5) / 9007199254740992.0;    /* in (0, 1) */
}

mrb_study *mrb_study_monte_carlo(const char *model, int n, unsigned long seed, const char *const *vary, int nvary,
                                 const mrb_define *base, int nbase, mrb_diag *d)
{
    mrb_study *s = new_study(model, base, nbase, d);
    s->param = mrb_xcalloc((size_t)nvary + 1, sizeof *s->param);
    s->dist = mrb_xcalloc((size_t)nvary + 1, sizeof *s->dist);
    s->spread = mrb_xcalloc((size_t)nvary + 1, sizeof *s->spread);
    int bad = 0;
    for (int j = 0; j < nvary; j++) {
        /* NAME=normal(R%) or NAME=uniform(R%) */
        const char *eq = strchr(vary[j], '=');
        char name[256], kind[16];
        double r = 0;
        int used = 0;
        if (!eq || eq == vary[j] || (size_t)(eq - vary[j]) >= sizeof name ||
            sscanf(eq + 1, "%15[a-z](%lf%%)%n", kind, &r, &used) != 2 || eq[1 + used] ||
            (strcmp(kind, "normal") && strcmp(kind, "uniform")) || !(r > 0 && r < 100)) {
            mrb_error(d, mrb_noloc, "--vary '%s': expected NAME=normal(R%%) (a relative standard deviation) or "
                      "NAME=uniform(R%%) (plus or minus R %%), R between 0 and 100", vary[j]);
            bad = 1;
            continue;
        }
        memcpy(name, vary[j], (size_t)(eq - vary[j]));
        name[eq - vary[j]] = '\0';
        s->param[s->nparam] = mrb_xstrdup(name);
        s->dist[s->nparam] = kind[0] == 'n' ? DIST_NORMAL : DIST_UNIFORM;
        s->spread[s->nparam++] = r / 100;
    }
    if (!bad && !s->nparam)
        mrb_error(d, mrb_noloc, "--monte-carlo needs what to vary: --vary NAME=normal(R%%) or NAME=uniform(R%%)");
    if (!bad && (n < 1 || n > 10000000))
        mrb_error(d, mrb_noloc, "--monte-carlo N expects from 1 to 10000000 cases, got %d", n);
    if (bad || !s->nparam || n < 1 || n > 10000000) {
        mrb_study_free(s);
        return NULL;
    }
    /* every factor drawn here, case by case, so that any split of the cases
       across processes or machines gives the same table */
    s->ncase = n;
    s->factor = mrb_xmalloc((size_t)n * (size_t)s->nparam * sizeof *s->factor);
    uint64_t x = seed;
    for (int k = 0; k < n; k++)
        for (int j = 0; j < s->nparam; j++) {
            double z;
            if (s->dist[j] == DIST_NORMAL) {     /* Box-Muller */
                double u1 = uniform01(&x), u2 = uniform01(&x);
                z = sqrt(-2 * log(u1)) * cos(2 * M_PI * u2);
            } else
                z = 2 * uniform01(&x) - 1;
            s->factor[(size_t)k * (size_t)s->nparam + (size_t)j] = 1 + s->spread[j] * z;
        }
    return s;
}

int mrb_study_cases(const mrb_study *s)
{
    return s->ncase;
}

int mrb_study_columns(const mrb_study *s)
{
    return s->ncol;
}

/* The dominant body coordinate of mode k. */
static long dominant(const mrb_system *sys, const mrb_modal *r, int k)
{
    double share;
    return mrb_mode_dominant_dof(sys, r, k, &share);
}

/* Case k (-1: the nominal model, which fixes the columns) into row. */
static int eval_case(mrb_study *s, int k, double *row, mrb_diag *d)
{
    int nd = s->nbase + s->nparam;
    mrb_define *defs = mrb_xcalloc((size_t)nd + 1, sizeof *defs);
    memcpy(defs, s->base, (size_t)s->nbase * sizeof *defs);
    for (int j = 0; k >= 0 && j < s->nparam; j++) {
        mrb_define *df = &defs[s->nbase + j];
        df->name = s->param[j];
        if (s->value)
            df->value = s->value[(size_t)k * (size_t)s->nparam + (size_t)j];
        else {                           /* the nominal value times the factor, in SI, the let's dimension */
            df->si = 1;
            df->x = s->nominal[j] * s->factor[(size_t)k * (size_t)s->nparam + (size_t)j];
        }
    }
    int rc = -1;
    mrb_system sys = {0};
    mrb_modal r = {0};
    mrb_static_result sr = {0};
    mrb_random_result rr = {0};
    mrb_model *m = mrb_parse_file(s->model, defs, k >= 0 ? nd : s->nbase, d);
    if (!m || mrb_assemble(m, &sys, d))
        goto done;
    if (k >= 0 && m->nbody != s->nbody) {
        mrb_error(d, mrb_noloc, "this case has %d bodies, the nominal model %d: a study compares models of one "
                  "layout", m->nbody, s->nbody);
        goto done;
    }
    if (k < 0) {                             /* the nominal case fixes what is written */
        s->nbody = m->nbody;
        free(s->title);
        s->title = m->title ? mrb_xstrdup(m->title) : NULL;
        for (int i = 0; i < m->nanalysis; i++) {
            const mrb_analysis *a = &m->analysis[i];
            if (a->kind == MRB_AN_STATIC && !s->has_static) {
                s->has_static = 1;
                s->stime = a->time;
            }
            if (a->kind == MRB_AN_RANDOM && s->random < 0)
                s->random = i;
        }
        long n = sys.n;
        s->nmodes = (int)(n <= MRB_DENSE_LIMIT ? n : (n - 2 < MAX_FAMILIES + 6 ? n - 2 : MAX_FAMILIES + 6));
    }
    if (mrb_modal_solve(&sys, s->nmodes, &r, d))
        goto done;
    if (k < 0) {
        char lab[300];
        for (int i = 0; i < r.nmodes && s->nfam < MAX_FAMILIES; i++) {
            if (i < r.nrigid)
                continue;
            long dof = dominant(&sys, &r, i);
            int rank = 0;
            for (int f = 0; f < s->nfam; f++)
                rank += s->famdof[f] == dof;
            s->famdof[s->nfam] = dof;
            s->famrank[s->nfam++] = rank;
            char fam[320];
            snprintf(fam, sizeof fam, rank ? "%s#%d" : "%s", mrb_dof_label(m, dof, lab, sizeof lab), rank + 1);
            add_col(s, "f %s%s [Hz]", fam, "");
            add_col(s, "share %s%s [%%]", fam, "");
        }
        s->nsb = m->nbody < MAX_STATIC_BODIES ? m->nbody : MAX_STATIC_BODIES;
        for (int b = 0; s->has_static && b < s->nsb; b++) {
            s->sbody[b] = b;
            for (int j = 0; j < 3; j++)
                add_col(s, "static %s.%s [m]", m->body[b].name, mrb_dof_names[j]);
        }
    }
    /* the families: the mode of each, found by its dominant coordinate */
    int c = 0;
    for (int f = 0; f < s->nfam; f++) {
        int seen = 0, hit = -1;
        for (int i = r.nrigid; i < r.nmodes && hit < 0; i++)
            if (dominant(&sys, &r, i) == s->famdof[f] && seen++ == s->famrank[f])
                hit = i;
        if (row) {
            row[c] = hit < 0 ? NAN : r.freq[hit];
            row[c + 1] = hit < 0 ? NAN : r.energy[(size_t)hit * (size_t)r.n + (size_t)(r.n == sys.nfull ? s->famdof[f] : 0)];
            if (hit >= 0 && r.n != sys.nfull) {    /* the share of the solver's coordinate that is that DOF */
                row[c + 1] = NAN;
                for (long i = 0; i < r.n; i++)
                    if (sys.master[i] == s->famdof[f])
                        row[c + 1] = r.energy[(size_t)hit * (size_t)r.n + (size_t)i];
            }
        }
        c += 2;
    }
    if (s->has_static) {
        if (mrb_static_analysis(m, &sys, s->stime, &sr, d))
            goto done;
        for (int b = 0; b < s->nsb; b++, c += 3)
            for (int j = 0; row && j < 3; j++)
                row[c + j] = sr.q[6L * s->sbody[b] + j];
    }
    if (s->random >= 0) {
        if (s->random >= m->nanalysis || mrb_random(m, &sys, &m->analysis[s->random], &rr, d))
            goto done;
        if (k < 0) {
            s->nrand = rr.ncol;
            for (int i = 0; i < rr.ncol; i++)
                add_col(s, "rms %s [%s]", rr.label[i], rr.unit[i]);
        } else if (rr.ncol != s->nrand) {
            mrb_error(d, mrb_noloc, "the random analysis has %d outputs in this case, %d in the nominal model",
                      rr.ncol, s->nrand);
            goto done;
        }
        for (int i = 0; row && i < rr.ncol; i++)
            row[c + i] = rr.rms[i];
        c += rr.ncol;
    }
    rc = 0;
done:
    mrb_random_free(&rr);
    mrb_static_result_free(&sr);
    mrb_modal_free(&r);
    mrb_system_free(&sys);
    mrb_model_free(&m);
    free(defs);
    return rc;
}

int mrb_study_prepare(mrb_study *s, mrb_diag *d)
{
    if (s->prepared)
        return 0;
    if (eval_case(s, -1, NULL, d))
        return -1;
    /* every parameter must name a let of the model, and one the study can
       vary: said once here rather than in every case */
    mrb_model *m = mrb_parse_file(s->model, (mrb_define *)s->base, s->nbase, d);
    if (!m)
        return -1;
    int bad = 0;
    s->nominal = mrb_xcalloc((size_t)s->nparam + 1, sizeof *s->nominal);
    for (int j = 0; j < s->nparam; j++) {
        int found = -1;
        for (int i = 0; i < m->nlet; i++)
            if (!strcmp(m->let[i].name, s->param[j]))
                found = i;
        if (found < 0) {
            mrb_error(d, mrb_noloc, "'%s': the model has no 'let %s' of a number outside 'for' and 'if' to vary",
                      s->param[j], s->param[j]);
            bad = 1;
        } else
            s->nominal[j] = m->let[found].value;
    }
    mrb_model_free(&m);
    if (bad)
        return -2;
    s->prepared = 1;
    return 0;
}

int mrb_study_case(mrb_study *s, int k, double *row, mrb_diag *d)
{
    if (!s->prepared || k < 0 || k >= s->ncase)
        return -1;
    mrb_diag *own = d ? NULL : mrb_diag_new(NULL);
    mrb_diag *q = d ? d : own;
    for (int i = 0; own && i < MRB_NLIMITS; i++)
        mrb_diag_set_limit(own, i, s->limit[i]);
    int rc = eval_case(s, k, row, q);
    mrb_diag_free(&own);
    return rc;
}

/* One worker's cases, first, first + step, ...: each record the case, its
 * status and its row, to fd (the parent polls every worker's pipe). */
static void worker(mrb_study *s, int first, int step, int fd, double *row)
{
    for (int k = first; k < s->ncase; k += step) {
        int st = mrb_study_case(s, k, row, NULL) ? 1 : 0;
        int head[2] = {k, st};
        if (write(fd, head, sizeof head) != (ssize_t)sizeof head ||
            write(fd, row, (size_t)s->ncol * sizeof *row) != (ssize_t)((size_t)s->ncol * sizeof *row))
            _exit(1);
    }
}

static int read_all(int fd, void *buf, size_t n)
{
    char *p = buf;
    while (n) {
        ssize_t got = read(fd, p, n);
        if (got < 0 && errno == EINTR)
            continue;
        if (got <= 0)
            return -1;
        p += got;
        n -= (size_t)got;
    }
    return 0;
}

int mrb_study_run(mrb_study *s, int first, int stride, int jobs, double *rows, int *status, mrb_diag *d)
{
    if (mrb_study_prepare(s, d))
        return -1;
    size_t nc = (size_t)s->ncol;
    double *row = mrb_xcalloc(nc + 1, sizeof *row);
    for (int k = 0; k < s->ncase; k++)
        status[k] = -1;                      /* not this process's */
    if (jobs <= 1) {
        for (int k = first; k < s->ncase && !mrb_was_interrupted(); k += stride) {
            status[k] = mrb_study_case(s, k, rows + (size_t)k * nc, NULL) ? 1 : 0;
        }
        free(row);
        return mrb_was_interrupted() ? 1 : 0;
    }
    fflush(NULL);
    int *fd = mrb_xmalloc((size_t)jobs * sizeof *fd);
    pid_t *pid = mrb_xmalloc((size_t)jobs * sizeof *pid);
    int rc = 0;
    for (int w = 0; w < jobs; w++) {
        int p[2];
        if (pipe(p)) {
            mrb_error(d, mrb_noloc, "study: cannot start a worker: %s", strerror(errno));
            jobs = w;
            rc = -1;
            break;
        }
        pid[w] = fork();
        if (pid[w] == 0) {
            if (jobs > 1)
                setenv("MRB_THREADS", "1", 0);   /* a worker a core: one thread each */
            close(p[0]);
            for (int v = 0; v < w; v++)
                close(fd[v]);
            worker(s, first + w * stride, jobs * stride, p[1], row);
            _exit(0);
        }
        close(p[1]);
        if (pid[w] < 0) {
            close(p[0]);
            mrb_error(d, mrb_noloc, "study: cannot start a worker: %s", strerror(errno));
            jobs = w;
            rc = -1;
            break;
        }
        fd[w] = p[0];
    }
    /* read whichever worker has a row, so that none waits on a full pipe */
    struct pollfd *pf = mrb_xcalloc((size_t)jobs + 1, sizeof *pf);
    int open = jobs;
    for (int w = 0; w < jobs; w++)
        pf[w] = (struct pollfd){.fd = fd[w], .events = POLLIN};
    while (open > 0) {
        if (poll(pf, (nfds_t)jobs, -1) < 0) {
            if (errno == EINTR)
                continue;
            rc = -1;
            break;
        }
        for (int w = 0; w < jobs; w++) {
            if (pf[w].fd < 0 || !(pf[w].revents & (POLLIN | POLLHUP | POLLERR)))
                continue;
            int head[2];
            if (read_all(fd[w], head, sizeof head) == 0 && head[0] >= 0 && head[0] < s->ncase &&
                read_all(fd[w], row, nc * sizeof *row) == 0) {
                status[head[0]] = head[1];
                memcpy(rows + (size_t)head[0] * nc, row, nc * sizeof *row);
                continue;
            }
            close(fd[w]);                    /* the worker is done (or broke its record) */
            pf[w].fd = -1;
            open--;
        }
    }
    for (int w = 0; w < jobs; w++)
        if (pf[w].fd >= 0)
            close(pf[w].fd);
    free(pf);
    for (int w = 0; w < jobs; w++) {
        int st;
        while (waitpid(pid[w], &st, 0) < 0 && errno == EINTR)
            ;
    }
    free(fd);
    free(pid);
    free(row);
    if (rc == 0 && mrb_was_interrupted())
        rc = 1;
    for (int k = first; rc == 0 && k < s->ncase; k += stride)
        if (status[k] < 0) {
            mrb_error(d, mrb_noloc, "study: a worker stopped before case %d", k + 1);
            rc = -1;
        }
    return rc;
}

/* Sorted copy statistics of column c over the cases that ran. */
typedef struct stat {
    int n;
    double mean, sd, min, p5, median, p95, max;
} stat;

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double quantile(const double *v, int n, double q)
{
    double h = (n - 1) * q;
    int i = (int)floor(h);
    return i + 1 < n ? v[i] + (h - i) * (v[i + 1] - v[i]) : v[n - 1];
}

static stat column_stat(const double *x, long stride, int n, const int *status)
{
    stat st = {0};
    double *v = mrb_xmalloc((size_t)(n + 1) * sizeof *v);
    for (int k = 0; k < n; k++)
        if (status[k] == 0 && isfinite(x[(size_t)k * (size_t)stride]))
            v[st.n++] = x[(size_t)k * (size_t)stride];
    if (st.n) {
        qsort(v, (size_t)st.n, sizeof *v, cmp);
        double sum = 0, sq = 0;
        for (int i = 0; i < st.n; i++)
            sum += v[i];
        st.mean = sum / st.n;
        for (int i = 0; i < st.n; i++)
            sq += (v[i] - st.mean) * (v[i] - st.mean);
        st.sd = st.n > 1 ? sqrt(sq / (st.n - 1)) : 0;
        st.min = v[0];
        st.max = v[st.n - 1];
        st.p5 = quantile(v, st.n, 0.05);
        st.median = quantile(v, st.n, 0.5);
        st.p95 = quantile(v, st.n, 0.95);
    }
    free(v);
    return st;
}

int mrb_study_write(FILE *f, mrb_study *s, const double *rows, const int *status, const char *dir, mrb_diag *d)
{
    size_t nc = (size_t)s->ncol;
    int np = s->nparam, failed = 0;
    mrb_out o;
    char *path = mrb_path_join(dir, "study.csv");
    int rc = mrb_out_open(&o, path, d);
    free(path);
    if (rc)
        return MRB_EOUTPUT;
    /* the cases: their parameters as given (a table) or their factors */
    fputs("case,status", o.f);
    char buf[600];
    for (int j = 0; j < np; j++) {
        snprintf(buf, sizeof buf, s->value ? "%s" : "%s factor", s->param[j]);
        fputc(',', o.f);
        mrb_csv_field(o.f, buf);
    }
    for (size_t c = 0; c < nc; c++) {
        fputc(',', o.f);
        mrb_csv_field(o.f, s->col[c]);
    }
    fputc('\n', o.f);
    for (int k = 0; k < s->ncase; k++) {
        failed += status[k] != 0;
        fprintf(o.f, "%d,%s", k + 1, status[k] == 0 ? "ok" : status[k] > 0 ? "failed" : "not run");
        for (int j = 0; j < np; j++) {
            fputc(',', o.f);
            if (s->value)
                mrb_csv_field(o.f, s->value[(size_t)k * (size_t)np + (size_t)j]);
            else
                fprintf(o.f, "%.12g", s->factor[(size_t)k * (size_t)np + (size_t)j]);
        }
        for (size_t c = 0; c < nc; c++) {
            double v = rows[(size_t)k * nc + c];
            if (status[k] == 0 && isfinite(v))
                fprintf(o.f, ",%.10g", v);
            else
                fputc(',', o.f);
        }
        fputc('\n', o.f);
    }
    if (mrb_out_commit(&o, d))
        return MRB_EOUTPUT;
    /* the statistics of every result (and of the factors) */
    path = mrb_path_join(dir, "study_stats.csv");
    rc = mrb_out_open(&o, path, d);
    free(path);
    if (rc)
        return MRB_EOUTPUT;
    fprintf(o.f, "quantity,n,mean,sd,min,p5,median,p95,max\n");
    fprintf(f, "\nstudy of %s: %d cases, %d failed\n", s->model, s->ncase, failed);
    fprintf(f, "  %-34s %6s %13s %13s %13s %13s\n", "quantity", "n", "mean", "sd", "min", "max");
    for (int c = -np; c < (int)nc; c++) {
        stat st;
        const char *name;
        if (c < 0) {
            if (s->value)
                continue;                    /* a table's values are expressions */
            int *ok = mrb_xmalloc((size_t)s->ncase * sizeof *ok);
            for (int k = 0; k < s->ncase; k++)
                ok[k] = 0;
            st = column_stat(s->factor + (np + c), np, s->ncase, ok);
            free(ok);
            snprintf(buf, sizeof buf, "%s factor", s->param[np + c]);
            name = buf;
        } else {
            st = column_stat(rows + c, (long)nc, s->ncase, status);
            name = s->col[c];
        }
        mrb_csv_field(o.f, name);
        fprintf(o.f, ",%d,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g\n", st.n, st.mean, st.sd, st.min, st.p5,
                st.median, st.p95, st.max);
        if (c < 40) {
            fputs("  ", f);
            mrb_fputs_printable(f, name);
            fprintf(f, "%*s %6d %13.6g %13.6g %13.6g %13.6g\n", (int)(34 - (strlen(name) < 34 ? strlen(name) : 34)),
                    "", st.n, st.mean, st.sd, st.min, st.max);
        }
    }
    if (mrb_out_commit(&o, d))
        return MRB_EOUTPUT;
    fprintf(f, "  (every case in %s/study.csv, the statistics in study_stats.csv)\n", dir);
    return mrb_plot_study(f, dir, s->model, s->title, np, (const char *const *)s->param, s->value == NULL, (int)nc,
                          (const char *const *)s->col, s->nfam, rows, status, s->ncase, d);
}

void mrb_study_report_failed(FILE *f, mrb_study *s, const int *status)
{
    int shown = 0;
    for (int k = 0; k < s->ncase; k++) {
        if (status[k] <= 0)
            continue;
        if (shown++ == 20) {
            fprintf(f, "mrb: study: (more cases failed; study.csv marks each one)\n");
            break;
        }
        fprintf(f, "mrb: study: case %d failed with", k + 1);
        for (int j = 0; j < s->nparam; j++) {
            fprintf(f, " %s", s->param[j]);
            if (s->value) {
                fputs(" = ", f);
                mrb_fputs_printable(f, s->value[(size_t)k * (size_t)s->nparam + (size_t)j]);
            } else
                fprintf(f, " x %.6g", s->factor[(size_t)k * (size_t)s->nparam + (size_t)j]);
            fputs(j + 1 < s->nparam ? "," : ":", f);
        }
        mrb_diag *q = mrb_diag_new(NULL);
        for (int i = 0; i < MRB_NLIMITS; i++)
            mrb_diag_set_limit(q, i, s->limit[i]);
        eval_case(s, k, NULL, q);
        const char *t = mrb_diag_text(q);
        const char *e = t ? strstr(t, "error: ") : NULL;
        if (e) {
            fputc(' ', f);
            fwrite(e + 7, 1, strcspn(e + 7, "\n"), f);
        }
        fputc('\n', f);
        mrb_diag_free(&q);
    }
}

void mrb_study_free(mrb_study *s)
{
    if (!s)
        return;
    for (int j = 0; j < s->nparam; j++)
        free(s->param[j]);
    for (size_t i = 0; s->value && i < (size_t)s->ncase * (size_t)s->nparam; i++)
        free(s->value[i]);
    for (int c = 0; c < s->ncol; c++)
        free(s->col[c]);
    free(s->param);
    free(s->value);
    free(s->factor);
    free(s->dist);
    free(s->spread);
    free(s->nominal);
    free(s->col);
    free(s->model);
    free(s->title);
    free(s);
}
