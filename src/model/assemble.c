/* assemble.c -- the global sparse M, C and K from the bodies and the blocks
 * of every element (src/element/), added straight into the one pattern of
 * blocks.c; and the load vector, load breakpoints and base motion the
 * solvers read. */
#include "config.h"
#include "mrb.h"
#include "base/linalg.h"
#include "element/element.h"
#include "model/model.h"
#include "model/blocks.h"
#include "base/sparse.h"

#include <math.h>

#include <cholmod.h>
#include <stdlib.h>
#include <string.h>

/* Convert once; the conversion sums the duplicates of shared DOFs. */
static cholmod_sparse *finish(cholmod_triplet **T, cholmod_common *cc)
{
    cholmod_sparse *A = cholmod_l_triplet_to_sparse(*T, (size_t)(*T)->nnz, cc);
    cholmod_l_free_triplet(T, cc);
    return A;
}

/* Modal damping: every mode r gets the ratio zeta, C_r = 2 zeta w_r, i.e.
 * C += M Phi diag(2 zeta w) Phi^T M (Phi mass-normalised).  Dense: the
 * result couples every DOF with every other. */
static int modal_damping(mrb_system *sys, double zeta, mrb_diag *d)
{
    long n = sys->nfull;                 /* the modes come in the bodies' coordinates */
    if (n > MRB_DENSE_LIMIT) {
        mrb_error(d, mrb_noloc, "modal damping needs the modes of all %ld DOFs, more than the dense limit of %ld; "
                  "use rayleigh() for large models", n, MRB_DENSE_LIMIT);
        mrb_system_free(sys);
        return -1;
    }
    mrb_modal r;
    if (mrb_modal_solve(sys, 0, &r, d)) {
        mrb_system_free(sys);
        return -1;
    }
    double *MP = malloc((size_t)n * (size_t)n * sizeof *MP);     /* M Phi, column by column */
    cholmod_triplet *T = cholmod_l_allocate_triplet((size_t)n, (size_t)n, (size_t)(n * (n + 1) / 2), 1,
                                                    CHOLMOD_REAL, sys->cc);
    if (!MP || !T) {
        free(MP);
        cholmod_l_free_triplet(&T, sys->cc);
        mrb_modal_free(&r);
        mrb_error(d, mrb_noloc, "modal damping: out of memory");
        mrb_system_free(sys);
        return -1;
    }
    for (int k = 0; k < r.nmodes; k++)
        mrb_sym_mult(mrb_system_full(sys, 'M'), r.phi + (size_t)k * (size_t)n, MP + (size_t)k * (size_t)n);
    for (long j = 0; j < n; j++)
        for (long i = 0; i <= j; i++) {
            double s = 0;
            for (int k = r.nrigid; k < r.nmodes; k++)
                s += MP[(size_t)k * (size_t)n + (size_t)i] * 2 * zeta * 2 * M_PI * r.freq[k] *
                     MP[(size_t)k * (size_t)n + (size_t)j];
            mrb_triplet_add(T, i, j, s);
        }
    free(MP);
    mrb_modal_free(&r);
    cholmod_sparse *Cm = finish(&T, sys->cc);
    double one[2] = {1, 0};
    cholmod_sparse **Cf = sys->T ? &sys->Cf : &sys->C;
    cholmod_sparse *C = Cm ? cholmod_l_add(*Cf, Cm, one, one, 1, 1, sys->cc) : NULL;
    cholmod_l_free_sparse(&Cm, sys->cc);
    if (C) {
        mrb_sparse_free_sharing(Cf, sys->T ? sys->Kf : sys->K, sys->cc);
        *Cf = C;
    }
    if (!C || mrb_constraints_update_c(sys)) {
        mrb_error(d, mrb_noloc, "modal damping: out of memory");
        mrb_system_free(sys);
        return -1;
    }
    return 0;
}

/* Every entry of M, C, K and the loss stiffness finite, or an error at the
 * body or element whose numbers overflow (a mount at 1e308 m, a Rayleigh
 * factor of 1e307). */
static int finite_system(const mrb_model *m, const mrb_system *sys, mrb_diag *d)
{
    static const char *const what[4] = {"mass", "damping", "stiffness", "loss stiffness"};
    const cholmod_sparse *A[4] = {sys->M, sys->C, sys->K, sys->Kl};
    int bad = -1;
    for (int i = 0; i < 4 && bad < 0; i++)
        if (!mrb_sparse_finite(A[i]))
            bad = i;
    if (bad < 0)
        return 1;
    for (int b = 0; b < m->nbody; b++) {
        const mrb_body *bd = &m->body[b];
        int ok = isfinite(bd->mass);
        for (int i = 0; i < 9; i++)
            ok &= isfinite(bd->pr->J[i]) && isfinite(bd->c[i % 3]);
        if (!ok) {
            mrb_error(d, bd->loc, "the mass properties of body '%s' overflow (they are not finite numbers)", bd->name);
            return 0;
        }
    }
    /* stamp each element alone to find the one that overflows */
    for (const mrb_element_ops *const *t = mrb_element_types; *t; t++)
        for (int i = 0, ne = (*t)->count(m); i < ne; i++)
            for (int w = MRB_STAMP_K; w <= MRB_STAMP_KLOSS; w++) {
                cholmod_triplet *T = cholmod_l_allocate_triplet((size_t)sys->n, (size_t)sys->n,
                                                                (size_t)(*t)->nnz(m, i), 1, CHOLMOD_REAL, sys->cc);
                if (!T)
                    continue;
                mrb_element_stamp(*t, m, i, w, T);
                int ok = 1;
                for (size_t k = 0; k < T->nnz; k++)
                    ok &= isfinite(((double *)T->x)[k]);
                cholmod_l_free_triplet(&T, sys->cc);
                if (!ok) {
                    mrb_error(d, (*t)->loc(m, i), "the %s of %s '%s' overflows: its stiffness, damping or "
                              "attachment points are too large for double precision (the pair block holds "
                              "k r^2)", w == MRB_STAMP_K ? "stiffness" : w == MRB_STAMP_C ? "damping" : "loss stiffness",
                              (*t)->kind, (*t)->name(m, i));
                    return 0;
                }
            }
    mrb_error(d, mrb_noloc, "the %s matrix has entries that are not finite numbers: %s", what[bad],
              bad == 1 && m->has_rayleigh ? "the Rayleigh damping factors overflow it" : "the model's numbers overflow");
    return 0;
}

/* The unit stamps S of every axis of the mounts whose stiffness or loss
 * depends on frequency (the frequency response scales them). */
static int variable_mounts(const mrb_model *m, mrb_system *sys)
{
    int nv = 0;
    for (int i = 0; i < m->nmount; i++)
        nv += 6 * mrb_mount_varies(&m->mount[i]);
    if (!nv)
        return 0;
    sys->S = calloc((size_t)nv, sizeof *sys->S);
    sys->var_mount = malloc((size_t)nv * sizeof *sys->var_mount);
    sys->var_axis = malloc((size_t)nv * sizeof *sys->var_axis);
    if (!sys->S || !sys->var_mount || !sys->var_axis)
        return -1;
    for (int i = 0; i < m->nmount; i++)
        for (int a = 0; a < 6 && mrb_mount_varies(&m->mount[i]); a++) {
            cholmod_triplet *T = cholmod_l_allocate_triplet((size_t)sys->n, (size_t)sys->n,
                                                            (size_t)mrb_mount_ops.nnz(m, i), 1, CHOLMOD_REAL, sys->cc);
            if (!T)
                return -1;
            double B[144];
            int body[2], nb = mrb_mount_axis_block(m, i, a, B, body);
            mrb_triplet_add_block(T, body, nb, B);
            sys->S[sys->nvar] = finish(&T, sys->cc);
            if (!sys->S[sys->nvar])
                return -1;
            sys->var_mount[sys->nvar] = i;
            sys->var_axis[sys->nvar++] = a;
        }
    return 0;
}

/* Proportional damping of the whole model, C += alpha M + beta K, in
 * place: C and K share the pattern, and M's rows in each column are some
 * of the last ones of K's (blocks.h).  The same sums, in the same order,
 * as cholmod_l_add(cholmod_l_add(C, M, 1, alpha), K, 1, beta). */
static void rayleigh(mrb_system *sys, double alpha, double beta)
{
    const SuiteSparse_long *Kp = sys->K->p, *Ki = sys->K->i, *Mp = sys->M->p, *Mi = sys->M->i;
    const double *kx = sys->K->x, *mx = sys->M->x;
    double *cx = sys->C->x;
    for (long j = 0; j < sys->n; j++) {
        SuiteSparse_long q = Mp[j];
        for (SuiteSparse_long k = Kp[j]; k < Kp[j + 1]; k++) {
            double c = cx[k];
            if (q < Mp[j + 1] && Mi[q] == Ki[k])
                c += alpha * mx[q++];
            cx[k] = c + beta * kx[k];
        }
    }
}

int mrb_assemble(const mrb_model *m, mrb_system *sys, mrb_diag *d)
{
    memset(sys, 0, sizeof *sys);
    long n = 6L * m->nbody;
    sys->n = sys->nfull = n;
    sys->cc = malloc(sizeof(cholmod_common));
    if (!sys->cc) {
        mrb_error(d, mrb_noloc, "out of memory");
        return -1;
    }
    cholmod_common *cc = sys->cc;
    cholmod_l_start(cc);
    cc->print = 0;
    /* one pattern for all four, each element block made once and summed on it */
    mrb_blocks bl;
    int lossy;
    if (mrb_blocks_build(&bl, m, &lossy)) {
        mrb_error(d, mrb_noloc, "out of memory assembling %ld DOFs", n);
        mrb_system_free(sys);
        return -1;
    }
    sys->M = mrb_blocks_matrix(&bl, MRB_BLOCKS_M, cc);
    sys->K = mrb_blocks_matrix(&bl, MRB_BLOCKS_K, cc);
    if (sys->K) {                    /* C and the loss stiffness on K's pattern: see mrb_system_free */
        sys->C = mrb_blocks_matrix_on(&bl, MRB_BLOCKS_C, sys->K, cc);
        if (lossy)
            sys->Kl = mrb_blocks_matrix_on(&bl, MRB_BLOCKS_KL, sys->K, cc);
    }
    if (!sys->M || !sys->K || !sys->C || (lossy && !sys->Kl)) {
        mrb_blocks_free(&bl);
        mrb_error(d, mrb_noloc, "out of memory assembling %ld DOFs", n);
        mrb_system_free(sys);
        return -1;
    }
    mrb_blocks_free(&bl);
    if (m->has_rayleigh)
        rayleigh(sys, m->rayleigh[0], m->rayleigh[1]);
    if (variable_mounts(m, sys)) {
        mrb_error(d, mrb_noloc, "out of memory assembling the mounts that depend on frequency");
        mrb_system_free(sys);
        return -1;
    }
    if (!finite_system(m, sys, d) || mrb_constraints_reduce(m, sys, d)) {
        mrb_system_free(sys);
        return -1;
    }
    if (m->modal_zeta > 0 && modal_damping(sys, m->modal_zeta, d))
        return -1;
    return 0;
}

void mrb_system_free(mrb_system *sys)
{
    if (sys->cc) {
        /* C and Kl as assembled hold K's pattern (Cf and Klf Kf's after an
           elimination): freed first, without it */
        cholmod_l_free_sparse(&sys->M, sys->cc);
        mrb_sparse_free_sharing(&sys->C, sys->K, sys->cc);
        mrb_sparse_free_sharing(&sys->Kl, sys->K, sys->cc);
        cholmod_l_free_sparse(&sys->K, sys->cc);
        cholmod_l_free_sparse(&sys->T, sys->cc);
        cholmod_l_free_sparse(&sys->Mf, sys->cc);
        mrb_sparse_free_sharing(&sys->Cf, sys->Kf, sys->cc);
        mrb_sparse_free_sharing(&sys->Klf, sys->Kf, sys->cc);
        cholmod_l_free_sparse(&sys->Kf, sys->cc);
        for (int k = 0; sys->S && k < sys->nvar; k++)
            cholmod_l_free_sparse(&sys->S[k], sys->cc);
        cholmod_l_finish(sys->cc);
        free(sys->cc);
    }
    free(sys->master);
    free(sys->dropped);
    free(sys->S);
    free(sys->var_mount);
    free(sys->var_axis);
    memset(sys, 0, sizeof *sys);
}

void mrb_load_vector(const mrb_model *m, double t, int with_gravity, double *f)
{
    mrb_load_vector_side(m, t, 1, with_gravity, f);
}

void mrb_term_wrench(const mrb_model *m, const mrb_load *ld, const mrb_term *tm, double g[6])
{
    const mrb_body *b = &m->body[ld->body];
    memset(g, 0, 6 * sizeof *g);
    if (tm->what == MRB_LOAD_MOMENT) {
        memcpy(g + 3, tm->amp, 3 * sizeof *g);
        return;
    }
    double r[3];
    for (int i = 0; i < 3; i++)
        r[i] = ld->p[i] - b->c[i];
    memcpy(g, tm->amp, 3 * sizeof *g);
    mrb_cross(r, tm->amp, g + 3);         /* G(r)^T F = (F, r x F) */
}

void mrb_load_vector_side(const mrb_model *m, double t, int side, int with_gravity, double *f)
{
    memset(f, 0, (size_t)(6L * m->nbody) * sizeof *f);
    for (int l = 0; l < m->nload; l++) {
        const mrb_load *ld = &m->load[l];
        double *q = f + 6L * ld->body;
        for (int k = 0; k < ld->nterm; k++) {
            const mrb_term *tm = &ld->term[k];
            double s = side < 0 ? mrb_tfunc_eval_left(&tm->f, t) : mrb_tfunc_eval(&tm->f, t), g[6];
            if (s == 0)
                continue;
            mrb_term_wrench(m, ld, tm, g);
            for (int i = 0; i < 6; i++)
                q[i] += s * g[i];
        }
    }
    if (with_gravity && m->has_gravity)
        for (int b = 0; b < m->nbody; b++)
            for (int i = 0; i < 3; i++)
                f[6L * b + i] += m->body[b].mass * m->gravity[i];
    /* a base that accelerates by a_g: in coordinates relative to it, every
       body feels -m a_g (M R a_g with R the rigid translation) */
    double ag[3];
    if (mrb_base_accel(m, t, side, ag))
        for (int b = 0; b < m->nbody; b++)
            for (int i = 0; i < 3; i++)
                f[6L * b + i] -= m->body[b].mass * ag[i];
}

int mrb_base_accel(const mrb_model *m, double t, int side, double a[3])
{
    a[0] = a[1] = a[2] = 0;
    if (m->base != MRB_BASE_ACCELERATION)
        return 0;
    for (int k = 0; k < m->nbase; k++) {
        const mrb_term *tm = &m->base_term[k];
        double s = side < 0 ? mrb_tfunc_eval_left(&tm->f, t) : mrb_tfunc_eval(&tm->f, t);
        for (int i = 0; i < 3; i++)
            a[i] += s * tm->amp[i];
    }
    return 1;
}

const double *mrb_absolute_accel(const mrb_model *m, double t, double *acc)
{
    double ag[3];
    if (mrb_base_accel(m, t, 1, ag))
        for (int b = 0; b < m->nbody; b++)
            for (int i = 0; i < 3; i++)
                acc[6L * b + i] += ag[i];
    return acc;
}

void mrb_load_vector_q(const mrb_model *m, const mrb_system *sys, double t, int side, int with_gravity,
                       double *fq, double *work)
{
    if (!sys->T) {
        mrb_load_vector_side(m, t, side, with_gravity, fq);
        return;
    }
    mrb_load_vector_side(m, t, side, with_gravity, work);
    mrb_system_reduce(sys, work, fq);
}

/* F: the harmonic (sine) load terms as phasors, sin(w t + phi) = Im(e^{i(w t + phi)}) */
int mrb_harmonic_loads(const mrb_model *m, double *Fr, double *Fi)
{
    long n = 6L * m->nbody;
    int count = 0;
    memset(Fr, 0, (size_t)n * sizeof *Fr);
    memset(Fi, 0, (size_t)n * sizeof *Fi);
    for (int l = 0; l < m->nload; l++) {
        const mrb_load *ld = &m->load[l];
        for (int k = 0; k < ld->nterm; k++) {
            const mrb_term *t = &ld->term[k];
            if (t->f.kind != MRB_TF_SINE || t->rotating)
                continue;
            count++;
            double g[6];
            mrb_term_wrench(m, ld, t, g);
            double c = cos(t->f.phase), s = sin(t->f.phase);
            for (int i = 0; i < 6; i++) {
                Fr[6L * ld->body + i] += c * g[i];
                Fi[6L * ld->body + i] += s * g[i];
            }
        }
    }
    return count;
}

int mrb_unbalance_loads(const mrb_model *m, double w, double *Fr, double *Fi)
{
    int count = 0;
    for (int l = 0; l < m->nload; l++) {
        const mrb_load *ld = &m->load[l];
        if (!(ld->unbalance > 0))
            continue;
        count++;
        /* m e w^2 (u cos w t + v sin w t) = Im(m e w^2 (v + i u) e^{i w t}) */
        mrb_term t;
        memset(&t, 0, sizeof t);
        t.what = MRB_LOAD_FORCE;
        double g[6], f = ld->unbalance * w * w;
        for (int part = 0; part < 2; part++) {
            for (int i = 0; i < 3; i++)
                t.amp[i] = f * (part ? ld->ub_u[i] : ld->ub_v[i]);
            mrb_term_wrench(m, ld, &t, g);
            for (int i = 0; i < 6; i++)
                (part ? Fi : Fr)[6L * ld->body + i] += g[i];
        }
    }
    return count;
}

void mrb_input_vector(const mrb_model *m, const mrb_analysis *a, int k, double *B)
{
    memset(B, 0, 6 * (size_t)m->nbody * sizeof *B);
    const mrb_rinput *in = &a->rin[k];
    if (in->axis >= 0) {
        for (int b = 0; b < m->nbody; b++)
            B[6L * b + in->axis] = m->body[b].mass;
        return;
    }
    const mrb_load *ld = &m->load[in->load];
    double *g = B + 6L * ld->body, r[3];
    for (int i = 0; i < 3; i++)
        r[i] = ld->p[i] - m->body[ld->body].c[i];
    if (in->moment) {
        memcpy(g + 3, in->dir, 3 * sizeof *g);
        return;
    }
    memcpy(g, in->dir, 3 * sizeof *g);
    g[3] = r[1] * in->dir[2] - r[2] * in->dir[1];
    g[4] = r[2] * in->dir[0] - r[0] * in->dir[2];
    g[5] = r[0] * in->dir[1] - r[1] * in->dir[0];
}

void mrb_base_phasor(const mrb_model *m, double w, double Dr[3], double Di[3])
{
    for (int i = 0; i < 3; i++)
        Dr[i] = Di[i] = 0;
    for (int j = 0; j < m->nbase; j++) {
        const mrb_term *t = &m->base_term[j];
        if (t->f.kind != MRB_TF_SINE || !(w > 0))
            continue;
        /* amp e^{i phase} turned into a displacement: 1, 1 / (i w) or -1 / w^2 */
        double c = cos(t->f.phase), s = sin(t->f.phase), er, ei;
        if (m->base == MRB_BASE_DISPLACEMENT)
            er = c, ei = s;
        else if (m->base == MRB_BASE_VELOCITY)
            er = s / w, ei = -c / w;
        else
            er = -c / (w * w), ei = -s / (w * w);
        for (int i = 0; i < 3; i++) {
            Dr[i] += t->amp[i] * er;
            Di[i] += t->amp[i] * ei;
        }
    }
}

double mrb_loglog(const double *f, const double *v, int n, double x)
{
    if (x <= f[0])
        return v[0];
    if (x >= f[n - 1])
        return v[n - 1];
    int k = 0;
    while (k < n - 2 && x > f[k + 1])
        k++;
    double b = log(v[k + 1] / v[k]) / log(f[k + 1] / f[k]);
    return v[k] * pow(x / f[k], b);
}

double mrb_psd_at(const mrb_analysis *a, int j, double hz)
{
    if (j < 0 || j >= a->nrin)
        return 0;
    const mrb_rinput *in = &a->rin[j];
    if (in->n < 2 || hz < in->f[0] || hz > in->f[in->n - 1])
        return 0;
    return mrb_loglog(in->f, in->s, in->n, hz);
}

double mrb_psd_area(const mrb_analysis *a, int j, double f1, double f2)
{
    if (j < 0 || j >= a->nrin)
        return 0;
    int n = a->rin[j].n;
    const double *f = a->rin[j].f, *v = a->rin[j].s;
    double area = 0;
    for (int k = 0; k + 1 < n; k++) {
        double lo = fmax(f1, f[k]), hi = fmin(f2, f[k + 1]);
        if (!(hi > lo))
            continue;
        double b = log(v[k + 1] / v[k]) / log(f[k + 1] / f[k]);   /* S = v_k (f / f_k)^b */
        if (fabs(b + 1) < 1e-12)
            area += v[k] * f[k] * log(hi / lo);
        else
            area += v[k] * f[k] / (b + 1) * (pow(hi / f[k], b + 1) - pow(lo / f[k], b + 1));
    }
    return area;
}
