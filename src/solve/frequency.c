/* frequency.c -- steady-state response to the harmonic loads,
 *   (K - w^2 M + i (w C + Kl)) X = F,
 * solved with UMFPACK (complex) at every frequency of the sweep.  The
 * pattern of K + C + M + Kl is expanded to both triangles and analysed
 * once; each frequency is a numeric factorisation and a solve.  Kl holds
 * the loss factors (structural damping k (1 + i eta)), used exactly here. */
#include "config.h"
#include "mrb.h"
#include "model/model.h"
#include "element/element.h"
#include "base/linalg.h"
#include "base/util.h"
#include "base/sparse.h"
#include "solve/frequency.h"

#include <cholmod.h>
#include <complex.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <umfpack.h>

typedef struct fsys {
    long n;
    cholmod_sparse *P;                       /* full pattern (both triangles) */
    int na;                                  /* K, C, M, Kl, then the unit stamps S of the
                                                mounts that depend on frequency */
    SuiteSparse_long *(*map)[2];             /* each: upper entry -> (i,j) and (j,i) */
    const cholmod_sparse **A;
    const mrb_model *m;
    const mrb_system *sys;
    double *Ax, *Az;
    void *symbolic;
} fsys;

/* position of row r in column c of P (rows sorted) */
static SuiteSparse_long find(const cholmod_sparse *P, long r, long c)
{
    const SuiteSparse_long *p = P->p, *ix = P->i;
    SuiteSparse_long lo = p[c], hi = p[c + 1] - 1;
    while (lo <= hi) {
        SuiteSparse_long mid = (lo + hi) / 2;
        if (ix[mid] == r)
            return mid;
        if (ix[mid] < r)
            lo = mid + 1;
        else
            hi = mid - 1;
    }
    return -1;
}

static int build(fsys *f, const mrb_model *m, const mrb_system *sys, mrb_diag *d)
{
    cholmod_common *cc = sys->cc;
    double one[2] = {1, 0};
    memset(f, 0, sizeof *f);
    f->n = sys->n;
    f->m = m;
    f->sys = sys;
    f->na = 4 + sys->nvar;
    f->A = calloc((size_t)f->na, sizeof *f->A);
    f->map = calloc((size_t)f->na, sizeof *f->map);
    if (!f->A || !f->map) {
        mrb_error(d, mrb_noloc, "frequency: out of memory");
        return -1;
    }
    f->A[0] = sys->K;
    f->A[1] = sys->C;
    f->A[2] = sys->M;
    f->A[3] = sys->Kl;
    for (int k = 0; k < sys->nvar; k++)
        f->A[4 + k] = sys->S[k];
    cholmod_sparse *U = cholmod_l_add(sys->K, sys->C, one, one, 1, 1, cc), *V = NULL;
    if (U) {
        V = cholmod_l_add(U, sys->M, one, one, 1, 1, cc);
        cholmod_l_free_sparse(&U, cc);
    }
    for (int a = 3; a < f->na; a++)
        if (V && f->A[a]) {
            U = cholmod_l_add(V, (cholmod_sparse *)f->A[a], one, one, 1, 1, cc);
            cholmod_l_free_sparse(&V, cc);
            V = U;
        }
    if (V)
        f->P = cholmod_l_copy(V, 0, 1, cc);    /* unsymmetric storage of both triangles */
    cholmod_l_free_sparse(&V, cc);
    if (!f->P) {
        mrb_error(d, mrb_noloc, "frequency: out of memory");
        return -1;
    }
    cholmod_l_sort(f->P, cc);
    for (int a = 0; a < f->na; a++) {
        const cholmod_sparse *A = f->A[a];
        if (!A)
            continue;
        const SuiteSparse_long *p = A->p, *ix = A->i;
        long nz = p[f->n];
        f->map[a][0] = malloc(((size_t)nz + 1) * sizeof **f->map[a]);
        f->map[a][1] = malloc(((size_t)nz + 1) * sizeof **f->map[a]);
        if (!f->map[a][0] || !f->map[a][1])
            return -1;
        for (long j = 0; j < f->n; j++)
            for (SuiteSparse_long k = p[j]; k < p[j + 1]; k++) {
                f->map[a][0][k] = find(f->P, ix[k], j);
                f->map[a][1][k] = ix[k] == j ? -1 : find(f->P, j, ix[k]);
                if (f->map[a][0][k] < 0 || (ix[k] != j && f->map[a][1][k] < 0)) {
                    mrb_error(d, mrb_noloc, "frequency: an entry of K, C, M is missing from their joint pattern");
                    return -1;
                }
            }
    }
    long nzp = ((SuiteSparse_long *)f->P->p)[f->n];
    f->Ax = calloc((size_t)nzp + 1, sizeof *f->Ax);
    f->Az = calloc((size_t)nzp + 1, sizeof *f->Az);
    if (!f->Ax || !f->Az)
        return -1;
    int st = umfpack_zl_symbolic(f->n, f->n, f->P->p, f->P->i, f->Ax, f->Az, &f->symbolic, NULL, NULL);
    if (st != UMFPACK_OK) {
        mrb_error(d, mrb_noloc, "frequency: UMFPACK's symbolic analysis failed (status %d)", st);
        return -1;
    }
    return 0;
}

static void release(fsys *f, const mrb_system *sys)
{
    if (f->symbolic)
        umfpack_zl_free_symbolic(&f->symbolic);
    for (int a = 0; f->map && a < f->na; a++) {
        free(f->map[a][0]);
        free(f->map[a][1]);
    }
    free(f->map);
    free(f->A);
    free(f->Ax);
    free(f->Az);
    if (f->P)
        cholmod_l_free_sparse(&f->P, sys->cc);
}

/* values of K - w^2 M (real) and w C + Kl (imaginary), and for each axis
 * of a mount that depends on frequency (k(f) - k_ref) S (real) and
 * (eta(f) k(f) - eta_ref k_ref) S (imaginary): K and Kl hold its values at
 * its reference */
static void fill(fsys *f, double w)
{
    long nzp = ((SuiteSparse_long *)f->P->p)[f->n];
    memset(f->Ax, 0, (size_t)nzp * sizeof *f->Ax);
    memset(f->Az, 0, (size_t)nzp * sizeof *f->Az);
    for (int a = 0; a < f->na; a++) {
        const cholmod_sparse *A = f->A[a];
        if (!A)
            continue;
        double re = 0, im = 0;
        switch (a) {
        case 0: re = 1; break;
        case 1: im = w; break;
        case 2: re = -w * w; break;
        case 3: im = 1; break;
        default: {
            int v = a - 4;
            const mrb_mount *mt = &f->m->mount[f->sys->var_mount[v]];
            double k, eta, k0, eta0, ref = 0;
            for (int t = 0; !(ref > 0) && t < MRB_FT_N; t++)
                ref = mrb_mount_table(mt, t)->n ? mrb_mount_table(mt, t)->ref : 0;
            mrb_mount_axis_at(mt, f->sys->var_axis[v], w / (2 * M_PI), &k, &eta);
            mrb_mount_axis_at(mt, f->sys->var_axis[v], ref, &k0, &eta0);
            re = k - k0;
            im = eta * k - eta0 * k0;
        }
        }
        const double *x = A->x;
        long nz = ((SuiteSparse_long *)A->p)[f->n];
        for (int part = 0; part < 2; part++) {
            double sc = part ? im : re, *dst = part ? f->Az : f->Ax;
            if (sc == 0)
                continue;
            for (long k = 0; k < nz; k++) {
                dst[f->map[a][0][k]] += sc * x[k];
                if (f->map[a][1][k] >= 0)
                    dst[f->map[a][1][k]] += sc * x[k];
            }
        }
    }
}

double mrb_frequency_at(const mrb_analysis *a, int k)
{
    if (a->npoints < 2)
        return a->f_from;
    double u = (double)k / (a->npoints - 1);
    return a->logspace ? a->f_from * pow(a->f_to / a->f_from, u) : a->f_from + u * (a->f_to - a->f_from);
}

static int cmp_double(const void *x, const void *y)
{
    double a = *(const double *)x, b = *(const double *)y;
    return a < b ? -1 : a > b;
}

int mrb_frequency_list(const mrb_model *m, const mrb_system *sys, const mrb_analysis *a, double **hz, int *nres, mrb_diag *d)
{
    mrb_modal r;
    memset(&r, 0, sizeof r);
    if (a->nlist <= 0 && a->resonances && sys->n <= MRB_DENSE_LIMIT && mrb_modal_solve(sys, 0, &r, d))
        return -1;
    int n = mrb_frequency_grid(m, sys, a, &r, hz, nres, d);
    mrb_modal_free(&r);
    return n;
}

int mrb_frequency_grid(const mrb_model *m, const mrb_system *sys, const mrb_analysis *a, const mrb_modal *rm,
                       double **hz, int *nres, mrb_diag *d)
{
    *nres = 0;
    if (a->nlist > 0) {
        *hz = mrb_xmalloc((size_t)a->nlist * sizeof **hz);
        memcpy(*hz, a->list, (size_t)a->nlist * sizeof **hz);
        return a->nlist;
    }
    int n = a->npoints;
    const mrb_modal r = *rm;
    double *f = mrb_xmalloc(((size_t)n + (size_t)r.nmodes + 1) * sizeof *f);
    for (int k = 0; k < n; k++)
        f[k] = mrb_frequency_at(a, k);
    int total = n;
    /* only a damped mode has a finite peak: phi' (w C + Kl) phi > 0 */
    const cholmod_sparse *C = mrb_system_full(sys, 'C'), *Kl = mrb_system_full(sys, 'L');
    double *t = r.nmodes ? mrb_xmalloc((size_t)r.n * sizeof *t) : NULL;
    int random = a->kind == MRB_AN_RANDOM, nd = 0;
    double *fd = random ? mrb_xmalloc(2 * ((size_t)r.nmodes + 1) * sizeof *fd) : NULL, *zd = fd ? fd + r.nmodes + 1 : NULL;
    for (int k = 0; k < r.nmodes; k++) {
        /* a random analysis also refines at a mode just outside its band:
           its peak's skirt is inside */
        double lo = random ? a->f_from / 2 : a->f_from, hi = random ? 2 * a->f_to : a->f_to;
        if (!(r.lambda[k] > 0 && r.freq[k] > lo && r.freq[k] < hi))
            continue;
        const double *phi = r.phi + (size_t)k * (size_t)r.n;
        double damp = 0;
        for (int w = 0; w < 2; w++) {
            const cholmod_sparse *A = w ? Kl : C;
            if (!A)
                continue;
            mrb_sym_mult(A, phi, t);
            for (long i = 0; i < r.n; i++)
                damp += (w ? 1 : 2 * M_PI * r.freq[k]) * phi[i] * t[i];
        }
        /* an undamped mode the random inputs excite has an unbounded peak;
           one they do not (phi' B = 0 for every input's load vector B, to
           roundoff of its terms) has none */
        int excited = 0;
        for (int j = 0; a->kind == MRB_AN_RANDOM && j < a->nrin; j++) {
            double g = 0, sz = 0;
            mrb_input_vector(m, a, j, t);
            for (long i = 0; i < r.n; i++) {
                g += phi[i] * t[i];
                sz += fabs(phi[i] * t[i]);
            }
            excited |= fabs(g) > 1e-8 * sz && sz > 0;
        }
        if (!(damp > 1e-9 * r.lambda[k]) && random && excited && r.freq[k] > a->f_from && r.freq[k] < a->f_to) {
            mrb_error(d, a->loc, "random: mode %d at %g Hz has no damping, so its response to a random input is "
                      "unbounded: give the mounts 'damping' or 'loss', or the model 'damping rayleigh(...)'", k + 1,
                      r.freq[k]);
            free(t);
            free(f);
            free(fd);
            return -1;
        }
        if (damp > 1e-9 * r.lambda[k] && !random) {
            f[total++] = r.freq[k];
            (*nres)++;
        } else if (damp > 1e-9 * r.lambda[k]) {
            fd[nd] = r.freq[k];
            zd[nd++] = damp / (2 * r.lambda[k]);    /* zeta = phi' (w C + Kl) phi / (2 w^2) */
        }
    }
    if (random) {
        /* a random analysis integrates across the peaks: the grid marches
           from the band's start with the step h(f) = the least of the
           logarithmic step f (q - 1) and, for each damped mode,
           max(zeta f_n / 10, |f - f_n| / 6) s: dense at a peak, as sparse as
           its skirts allow further out, and smoothly graded, which
           Simpson's rule needs to keep its order; s = 200 / points when
           more than 200 points are asked, so that the whole grid refines */
        double q = pow(a->f_to / a->f_from, 1.0 / (n > 1 ? n - 1 : 1)), x = a->f_from, sc = n > 200 ? 200.0 / n : 1;
        int cap = n + 64;
        total = 0;
        f = mrb_xrealloc(f, (size_t)cap * sizeof *f);
        f[total++] = x;
        while (x < a->f_to) {
            double h = x * (q - 1);
            for (int j = 0; j < nd; j++)
                h = fmin(h, sc * fmax(zd[j] * fd[j] / 10, fabs(x - fd[j]) / 6));
            /* do not step over a natural frequency or a breakpoint of an
               input (where its slope changes): land on it */
            for (int j = 0; j < nd; j++)
                if (x < fd[j] * (1 - 1e-12) && x + h > fd[j])
                    h = fd[j] - x;
            for (int k = 0; k < a->nrin; k++)
                for (int j = 0; j < a->rin[k].n; j++) {
                    double b = a->rin[k].f[j];
                    if (x < b * (1 - 1e-12) && x + h > b)
                        h = b - x;
                }
            x = x + h >= a->f_to * (1 - 1e-9) ? a->f_to : x + h;
            if (total == cap) {
                cap *= 2;
                f = mrb_xrealloc(f, (size_t)cap * sizeof *f);
            }
            f[total++] = x;
        }
        *nres = nd;
        free(t);
        free(fd);
        *hz = f;
        return total;
    }
    free(t);
    qsort(f, (size_t)total, sizeof *f, cmp_double);
    int u = 0;                               /* a natural frequency on a grid point counts once */
    for (int k = 0; k < total; k++)
        if (u == 0 || f[k] > f[u - 1] * (1 + 1e-9))   /* repeated roots to roundoff count once */
            f[u++] = f[k];
        else
            (*nres) -= *nres > 0;
    *hz = f;
    return u;
}

/* X = A^-1 B with the factor numeric, in the bodies' coordinates (through
 * T' B and T q when the model has joints; Q and G hold 2 n values). */
static int solve_one(fsys *f, const mrb_system *sys, void *numeric, const double *Br, const double *Bi, double *Xr,
                     double *Xi, double *Q, double *G)
{
    if (!sys->T)
        return umfpack_zl_solve(UMFPACK_A, f->P->p, f->P->i, f->Ax, f->Az, Xr, Xi, Br, Bi, numeric, NULL, NULL);
    long nq = sys->n;
    mrb_system_reduce(sys, Br, G);
    mrb_system_reduce(sys, Bi, G + nq);
    int st = umfpack_zl_solve(UMFPACK_A, f->P->p, f->P->i, f->Ax, f->Az, Q, Q + nq, G, G + nq, numeric, NULL, NULL);
    mrb_system_expand(sys, Q, Xr);
    mrb_system_expand(sys, Q + nq, Xi);
    return st;
}

int mrb_frequency(const mrb_model *m, const mrb_system *sys, const mrb_analysis *a, mrb_freq_fn out, void *user,
                  mrb_diag *d)
{
    return mrb_frequency_base(m, sys, a, out, NULL, user, d);
}

int mrb_frequency_base(const mrb_model *m, const mrb_system *sys, const mrb_analysis *a, mrb_freq_fn out,
                       mrb_freq_base_fn base_out, void *user, mrb_diag *d)
{
    long n = sys->nfull, nq = sys->n;    /* loads and results in the bodies' coordinates */
    fsys f;
    int rc = -1, polling = 0, nf = 0;
    double *freqs = NULL;
    double *Fr = malloc((size_t)n * sizeof *Fr), *Fi = malloc((size_t)n * sizeof *Fi);
    double *Xr = malloc((size_t)n * sizeof *Xr), *Xi = malloc((size_t)n * sizeof *Xi);
    double *Br = malloc((size_t)n * sizeof *Br), *Bi = malloc((size_t)n * sizeof *Bi);
    /* with constraints: T' B and the solution q, expanded into X */
    double *Qr = sys->T ? malloc(4 * (size_t)nq * sizeof *Qr) : NULL, *Gr = Qr ? Qr + 2 * nq : NULL;
    double *Tr = (m->base || a->kind == MRB_AN_RANDOM) && base_out ? malloc(2 * (size_t)n * sizeof *Tr) : NULL;
    double *Ti = Tr ? Tr + n : NULL;
    memset(&f, 0, sizeof f);
    if (!Fr || !Fi || !Xr || !Xi || !Br || !Bi || (sys->T && !Qr) || ((m->base || a->kind == MRB_AN_RANDOM) && base_out && !Tr)) {
        mrb_error(d, mrb_noloc, "frequency: out of memory for %ld DOFs", n);
        goto done;
    }
    int nbase_sine = 0;
    for (int k = 0; k < m->nbase; k++)
        nbase_sine += m->base_term[k].f.kind == MRB_TF_SINE;
    int random = a->kind == MRB_AN_RANDOM;
    int nunb = 0;
    for (int l = 0; l < m->nload; l++)
        nunb += m->load[l].unbalance > 0;
    if (!mrb_harmonic_loads(m, Fr, Fi) && !nbase_sine && !random && !nunb) {
        mrb_error(d, mrb_noloc, "frequency: no load or base motion has a sine() history; the sweep uses the "
                  "amplitude and phase of each 'force (...) * sine(...)', moment, base motion or 'unbalance' at every "
                  "frequency");
        goto done;
    }
    if (m->base && !nbase_sine && !random)
        mrb_warning(d, mrb_noloc, "frequency: the base motion has no sine() term, so the base does not move "
                    "in the sweep (its transmissibility columns are 0)");
    if (build(&f, m, sys, d))
        goto done;
    int nres;
    nf = mrb_frequency_list(m, sys, a, &freqs, &nres, d);
    if (nf < 0)
        goto done;
    mrb_interrupt_begin();
    polling = 1;
    for (int k = 0; k < nf; k++) {
        if (mrb_interrupted()) {
            rc = 1;                            /* stopped: the caller keeps the rows so far */
            goto done;
        }
        double hz = freqs[k], w = 2 * M_PI * hz;
        void *numeric = NULL;
        fill(&f, w);
        /* the base: its displacement phasor D; in coordinates relative to it
           the load is -M R A with A = -w^2 D */
        double complex D[3];
        double Dr[3], Di[3], dnorm = 0;
        mrb_base_phasor(m, w, Dr, Di);
        for (int i = 0; i < 3; i++) {
            D[i] = Dr[i] + I * Di[i];
            dnorm += Dr[i] * Dr[i] + Di[i] * Di[i];
        }
        dnorm = sqrt(dnorm);
        memcpy(Br, Fr, (size_t)n * sizeof *Br);
        memcpy(Bi, Fi, (size_t)n * sizeof *Bi);
        if (nunb)
            mrb_unbalance_loads(m, w, Br, Bi);   /* m e w^2, turning */
        if (m->base) {
            if (!(w > 0)) {
                mrb_error(d, mrb_noloc, "frequency: a base motion needs the sweep to start above 0 Hz");
                goto done;
            }
            for (int b = 0; b < m->nbody; b++)
                for (int i = 0; i < 3; i++) {
                    double complex load = m->body[b].mass * w * w * D[i];    /* -m A */
                    Br[6L * b + i] += creal(load);
                    Bi[6L * b + i] += cimag(load);
                }
        }
        int st = umfpack_zl_numeric(f.P->p, f.P->i, f.Ax, f.Az, f.symbolic, &numeric, NULL, NULL);
        if (st == UMFPACK_WARNING_singular_matrix || st == UMFPACK_ERROR_different_pattern) {
            umfpack_zl_free_numeric(&numeric);
            mrb_error(d, mrb_noloc, "frequency: K - w^2 M + i w C is singular at %g Hz: %s", hz,
                      hz == 0 ? "the model is not restrained (start the sweep above 0 Hz, or hold every "
                                "direction with a mount)"
                              : "an undamped natural frequency of the model; add damping or move the sweep");
            goto done;
        }
        if (st != UMFPACK_OK) {
            umfpack_zl_free_numeric(&numeric);
            mrb_error(d, mrb_noloc, "frequency: UMFPACK failed at %g Hz (status %d)", hz, st);
            goto done;
        }
        st = random ? UMFPACK_OK : solve_one(&f, sys, numeric, Br, Bi, Xr, Xi, Qr, Gr);
        /* the base moved along each axis alone by 1 m: the transmissibility
           from that axis, absolute motion over the base's; a random
           analysis: each of its inputs, a base axis so or a load of 1 N
           (1 N*m) along its direction */
        int ncase = random ? a->nrin : (m->base && base_out) ? 3 : 0;
        for (int j = 0; st == UMFPACK_OK && base_out && j < ncase; j++) {
            int axis = random ? a->rin[j].axis : j;
            memset(Bi, 0, (size_t)n * sizeof *Bi);
            if (random)
                mrb_input_vector(m, a, j, Br);
            else {
                memset(Br, 0, (size_t)n * sizeof *Br);
                for (int b = 0; b < m->nbody; b++)
                    Br[6L * b + j] = m->body[b].mass;
            }
            for (long i = 0; axis >= 0 && i < n; i++)
                Br[i] *= w * w;
            st = solve_one(&f, sys, numeric, Br, Bi, Tr, Ti, Qr, Gr);
            for (int b = 0; axis >= 0 && b < m->nbody; b++)
                Tr[6L * b + axis] += 1;
            for (long i = 0; st == UMFPACK_OK && i < n; i++)
                if (!isfinite(Tr[i]) || !isfinite(Ti[i])) {
                    umfpack_zl_free_numeric(&numeric);
                    mrb_error(d, mrb_noloc, "frequency: the response to %s at %g Hz is not finite",
                              random ? "a random input" : "the base", hz);
                    goto done;
                }
            if (st == UMFPACK_OK && base_out(user, hz, j, Tr, Ti)) {
                umfpack_zl_free_numeric(&numeric);
                goto done;
            }
        }
        umfpack_zl_free_numeric(&numeric);
        if (st != UMFPACK_OK) {
            mrb_error(d, mrb_noloc, "frequency: UMFPACK's solve failed at %g Hz (status %d)", hz, st);
            goto done;
        }
        if (random)                            /* it reads the unit cases alone */
            continue;
        for (long i = 0; i < n; i++)
            if (!isfinite(Xr[i]) || !isfinite(Xi[i])) {
                mrb_error(d, mrb_noloc, "frequency: the response at %g Hz is not finite", hz);
                goto done;
            }
        if (m->base)                           /* absolute = relative + base */
            for (int b = 0; b < m->nbody; b++)
                for (int i = 0; i < 3; i++) {
                    Xr[6L * b + i] += creal(D[i]);
                    Xi[6L * b + i] += cimag(D[i]);
                }
        if (out(user, hz, Xr, Xi, m->base ? dnorm : 0))
            goto done;                         /* the writer says why */
    }
    rc = 0;
done:
    if (polling)
        mrb_interrupt_end();
    release(&f, sys);
    free(Fr);
    free(Fi);
    free(Xr);
    free(Xi);
    free(Br);
    free(Bi);
    free(Qr);
    free(Tr);
    free(freqs);
    return rc;
}
