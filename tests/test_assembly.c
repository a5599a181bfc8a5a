/* test_assembly.c -- the global sparse M, C, K against an independent dense
 * assembly from explicit D matrices, symmetry and semi-definiteness, rigid
 * motions in the null space of a free-free K, the one pattern K, C, Kl and
 * M share against CHOLMOD's own summing of triplets, and the load vector. */
#include "config.h"
#include "mrb.h"
#include "check.h"
#include "fixture.h"
#include "solve/dense.h"
#include "base/sparse.h"
#include "element/element.h"

#include <cholmod.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

static const char *model3 =
    "body a {\n shape box(0.4, 0.3, 0.2)\n density 7850 kg/m^3\n orient zyx(10 deg, 5 deg, -3 deg)\n"
    " place corner(0,0,0) at (0,0,0)\n}\n"
    "body b {\n shape parallelepiped((0.5,0,0), (0.1,0.3,0), (0,0.05,0.25))\n mass 40 kg\n at (0.9, 0.2, 0.3)\n}\n"
    "body c {\n mass 12 kg\n inertia (0.5, 0.7, 0.9, 0.05, -0.02, 0.03)\n at (1.6, -0.1, 0.5)\n}\n"
    "mount g1 {\n connect ground to a at a.corner(0,0,0)\n stiffness (1e5, 2e5, 5e5)\n damping (10, 20, 50)\n"
    " orient xyz(5 deg, 20 deg, 30 deg)\n}\n"
    "mount g2 {\n connect a at a.corner(1,1,0) to ground\n stiffness (3e5, 1e5, 4e5)\n orient zxz(40 deg, 10 deg, 0)\n"
    " rotational stiffness (100, 200, 300) N*m/rad\n}\n"
    "mount ab {\n connect a at a.corner(1,0,1) to b at b.corner(0,0,1)\n stiffness (2e5, 2e5, 6e5)\n"
    " damping (30, 30, 90)\n orient yzx(15 deg, -25 deg, 35 deg)\n rotational stiffness 50\n}\n"
    "mount bc {\n connect b to c at (1.3, 0.0, 0.4)\n stiffness (1e5, 3e5, 2e5)\n orient zyz(70 deg, 30 deg, -10 deg)\n}\n"
    "mount g3 {\n connect ground to c at c.center\n stiffness 5e4\n}\n"
    "mount ac {\n connect a at a.corner(0,1,1) to c at c.center + (0.1, -0.2, 0.05)\n stiffness (4e4, 5e4, 6e4)\n"
    " damping (3, 4, 5)\n orient xyz(-20 deg, 10 deg, 40 deg)\n centre (0.8, 0.1, 0.6)\n}\n"
    "link r1 {\n connect a at a.corner(1,1,1) to c at (1.5, 0.2, 0.9)\n stiffness 7e4\n damping 12\n}\n"
    "link r2 {\n connect b at b.corner(1,1,1) to ground at (1.2, 1.0, 1.4)\n stiffness 3e4\n}\n";


/* Independent assembly: D = [-G(ri) | G(rj)], G(r) = [I | -[r]x] with its
 * columns from cross products, K += D^T k D, rotational kr on theta_j -
 * theta_i.  A mount's r runs from each body's centre to the mount's elastic
 * centre; a link is k e e^T between its own two points. */
static void reference(const mrb_model *m, int damping, double *K, long n)
{
    memset(K, 0, (size_t)(n * n) * sizeof *K);
    for (int s = 0; s < m->nmount + m->nlink; s++) {
        mrb_mount lm, *mt = &lm;
        double k[9], kr[9];
        if (s < m->nmount) {
            lm = m->mount[s];
            mrb_mount_centre(m, &m->mount[s], lm.p[0]);
            memcpy(lm.p[1], lm.p[0], sizeof lm.p[1]);
            mrb_axes_matrix(mt->pr->T, damping ? mt->pr->c : mt->pr->k, k);
            mrb_axes_matrix(mt->pr->T, damping ? mt->pr->cr : mt->pr->kr, kr);
        } else {
            const mrb_link *lk = &m->link[s - m->nmount];
            memset(&lm, 0, sizeof lm);
            memcpy(lm.body, lk->body, sizeof lm.body);
            memcpy(lm.p, lk->p, sizeof lm.p);
            for (int i = 0; i < 3; i++)
                for (int j = 0; j < 3; j++) {
                    k[3 * i + j] = (damping ? lk->c : lk->k) * lk->e[i] * lk->e[j];
                    kr[3 * i + j] = 0;
                }
        }
        double D[3][12] = {{0}}, Dr[3][12] = {{0}};
        long dof[12];
        for (int e = 0; e < 2; e++) {
            int b = mt->body[e];
            double sign = e ? 1 : -1;
            for (int c = 0; c < 6; c++)
                dof[6 * e + c] = b == MRB_GROUND ? -1 : 6L * b + c;
            if (b == MRB_GROUND)
                continue;
            double r[3];
            for (int i = 0; i < 3; i++)
                r[i] = mt->p[e][i] - m->body[b].c[i];
            for (int i = 0; i < 3; i++) {
                D[i][6 * e + i] = sign;
                double th[3] = {0, 0, 0}, d[3];
                for (int c = 0; c < 3; c++) {
                    th[0] = th[1] = th[2] = 0;
                    th[c] = 1;
                    d[0] = th[1] * r[2] - th[2] * r[1];
                    d[1] = th[2] * r[0] - th[0] * r[2];
                    d[2] = th[0] * r[1] - th[1] * r[0];
                    D[i][6 * e + 3 + c] = sign * d[i];
                }
                Dr[i][6 * e + 3 + i] = sign;
            }
        }
        for (int a = 0; a < 12; a++)
            for (int b = 0; b < 12; b++) {
                if (dof[a] < 0 || dof[b] < 0)
                    continue;
                double v = 0;
                for (int i = 0; i < 3; i++)
                    for (int j = 0; j < 3; j++)
                        v += D[i][a] * k[3 * i + j] * D[j][b] + Dr[i][a] * kr[3 * i + j] * Dr[j][b];
                K[dof[a] * n + dof[b]] += v;
            }
    }
}

static void test_against_reference(void)
{
    mrb_diag *d = mrb_diag_new(stdout);
    mrb_model *m = mrb_parse_string("three.mrb", model3, NULL, 0, d);
    TRUE("three-body model parses", m != NULL);
    if (!m)
        return;
    mrb_system sys;
    TRUE("assembles", mrb_assemble(m, &sys, d) == 0);
    long n = sys.n;
    TRUE("18 DOFs", n == 18);
    TRUE("6 mounts and 2 links", m->nmount == 6 && m->nlink == 2);
    TRUE("K stored as symmetric upper", sys.K->stype == 1 && sys.C->stype == 1 && sys.M->stype == 1);
    double *K = mrb_dense_sym(sys.K, n), *C = mrb_dense_sym(sys.C, n), *M = mrb_dense_sym(sys.M, n);
    double *R = malloc((size_t)(n * n) * sizeof *R);
    double kmax = 0;
    reference(m, 0, R, n);
    for (long i = 0; i < n * n; i++)
        kmax = fmax(kmax, fabs(R[i]));
    for (long i = 0; i < n * n; i++)
        CLOSE("K vs dense D^T k D", K[i], R[i], 1e-12, 1e-12 * kmax);
    reference(m, 1, R, n);
    for (long i = 0; i < n * n; i++)
        CLOSE("C vs dense D^T c D", C[i], R[i], 1e-12, 1e-10);
    for (long i = 0; i < n; i++)
        for (long j = 0; j < n; j++)
            TRUE("reference K symmetric", fabs(R[i * n + j] - R[j * n + i]) <= 1e-9 * (1 + fabs(R[i * n + j])));
    /* x^T K x >= 0 for random x */
    srand(3);
    for (int t = 0; t < 50; t++) {
        double x[18], e = 0;
        for (int i = 0; i < 18; i++)
            x[i] = rand() / (double)RAND_MAX - 0.5;
        for (int i = 0; i < 18; i++)
            for (int j = 0; j < 18; j++)
                e += x[i] * K[i * n + j] * x[j];
        TRUE("K positive semi-definite", e >= -1e-9 * kmax);
    }
    /* M: mass on the translations, J (global axes) on the rotations */
    for (int b = 0; b < 3; b++) {
        const mrb_body *bd = &m->body[b];
        for (int i = 0; i < 3; i++) {
            CLOSE("M mass", M[(6 * b + i) * n + 6 * b + i], bd->mass, 1e-15, 0);
            for (int j = 0; j < 3; j++)
                CLOSE("M inertia", M[(6 * b + 3 + i) * n + 6 * b + 3 + j], bd->pr->J[3 * i + j], 1e-15, 1e-15);
        }
    }
    CLOSE("body c given Jxy", m->body[2].pr->J[1], 0.05, 1e-15, 0);
    CLOSE("body b mass from 'mass'", m->body[1].mass, 40, 1e-15, 0);
    free(K);
    free(C);
    free(M);
    free(R);
    mrb_system_free(&sys);
    mrb_model_free(&m);
    mrb_diag_free(&d);
}

/* The matrix of `what` (MRB_STAMP_*, or 'M' for the masses) summed by
 * CHOLMOD from the upper-triangle triplets of every stamp, the assembly
 * mrb had before blocks.c. */
static cholmod_sparse *by_triplets(const mrb_model *m, int what, cholmod_common *cc)
{
    long n = 6L * m->nbody;
    cholmod_triplet *T = cholmod_l_allocate_triplet((size_t)n, (size_t)n, 200 * (size_t)(m->nmount + m->nlink) + 36 * (size_t)n,
                                                    1, CHOLMOD_REAL, cc);
    if (what == 'M')
        for (int b = 0; b < m->nbody; b++) {
            for (int i = 0; i < 3; i++)
                mrb_triplet_add(T, 6L * b + i, 6L * b + i, m->body[b].mass);
            for (int i = 0; i < 3; i++)
                for (int j = i; j < 3; j++)
                    mrb_triplet_add(T, 6L * b + 3 + i, 6L * b + 3 + j, m->body[b].pr->J[3 * i + j]);
        }
    else
        for (int k = 0, ne = mrb_element_total(m); k < ne; k++) {
            int i;
            const mrb_element_ops *op = mrb_element_at(m, k, &i);
            mrb_element_stamp(op, m, i, what, T);
        }
    cholmod_sparse *A = cholmod_l_triplet_to_sparse(T, T->nnz, cc);
    cholmod_l_free_triplet(&T, cc);
    return A;
}

/* Each stored entry of R at the same place in A with exactly its value,
 * and A zero wherever R stores nothing. */
static int same_entries(const cholmod_sparse *A, const cholmod_sparse *R)
{
    const SuiteSparse_long *Ap = A->p, *Ai = A->i, *Rp = R->p, *Ri = R->i;
    const double *Ax = A->x, *Rx = R->x;
    for (size_t j = 0; j < A->ncol; j++) {
        SuiteSparse_long r = Rp[j];
        for (SuiteSparse_long k = Ap[j]; k < Ap[j + 1]; k++) {
            if (r < Rp[j + 1] && Ri[r] == Ai[k]) {
                if (Ax[k] != Rx[r++])
                    return 0;
            } else if (Ax[k] != 0)
                return 0;
        }
        if (r != Rp[j + 1])                          /* an entry of R that A does not store */
            return 0;
    }
    return 1;
}

/* K, C and the loss stiffness on one pattern (identical p and i, rows
 * sorted, upper triangle), M on its own non-zeros, some of the last
 * entries of every column, each with the values CHOLMOD sums from the triplets of the
 * same stamps, bit for bit (the same sums in the same order).  The model
 * joins bodies both ways round, twice over one pair, and to the ground at
 * either end. */
static void test_shared_pattern(void)
{
    char *src = malloc(strlen(model3) + 400);
    strcpy(src, model3);
    strcat(src, "body e {\n mass 5 kg\n inertia (0.1, 0.2, 0.3, 0.01, 0, 0)\n at (2.4, 0.3, 0.2)\n}\n"
                "mount ea {\n connect e at e.center to a at a.corner(1,1,1)\n stiffness (1e4, 2e4, 3e4)\n loss 0.2\n"
                " orient xyz(10 deg, 0, 0)\n}\n"
                "mount ea2 {\n connect e to a at (2.0, 0.0, 0.3)\n stiffness 2e4\n damping 7\n}\n"
                "mount eg {\n connect e at e.center to ground\n stiffness (0, 3e4, 3e4)\n}\n");
    mrb_diag *d = mrb_diag_new(stdout);
    mrb_model *m = mrb_parse_string("shared.mrb", src, NULL, 0, d);
    free(src);
    TRUE("model with reversed and repeated pairs parses", m != NULL);
    if (!m)
        return;
    mrb_system sys;
    TRUE("assembles", mrb_assemble(m, &sys, d) == 0);
    TRUE("no constraints: the bodies' own matrices", sys.T == NULL && sys.Kl != NULL);
    const cholmod_sparse *A[3] = {sys.C, sys.Kl, sys.M};
    const SuiteSparse_long *Kp = sys.K->p, *Ki = sys.K->i, *Mp = sys.M->p, *Mi = sys.M->i;
    long n = sys.n;
    for (int a = 0; a < 2; a++) {
        TRUE("C and Kl have K's column pointers", !memcmp(A[a]->p, Kp, ((size_t)n + 1) * sizeof *Kp));
        TRUE("C and Kl have K's rows", !memcmp(A[a]->i, Ki, (size_t)Kp[n] * sizeof *Ki));
    }
    int sorted = 1, upper = 1, tail = 1;
    for (long j = 0; j < n; j++) {
        for (SuiteSparse_long k = Kp[j]; k < Kp[j + 1]; k++) {
            sorted &= k == Kp[j] || Ki[k - 1] < Ki[k];
            upper &= Ki[k] <= j;
        }
        /* M's rows: some of K's in the diagonal block, in order, the
           diagonal last, each a non-zero of the body's block */
        SuiteSparse_long q = Mp[j], nm = Mp[j + 1] - Mp[j];
        for (SuiteSparse_long k = Kp[j]; k < Kp[j + 1] && q < Mp[j + 1]; k++)
            if (Ki[k] == Mi[q])
                q++;
        tail &= nm >= 1 && q == Mp[j + 1] && Mi[Mp[j + 1] - 1] == j && Mi[Mp[j]] >= j - j % 6;
        for (q = Mp[j]; q < Mp[j + 1]; q++)
            tail &= ((const double *)sys.M->x)[q] != 0;
    }
    TRUE("rows sorted in each column", sorted);
    TRUE("upper triangle only", upper);
    TRUE("M's entries: its non-zeros, some of the last of K's column, in the diagonal block", tail);
    static const int what[4] = {MRB_STAMP_K, MRB_STAMP_C, MRB_STAMP_KLOSS, 'M'};
    const cholmod_sparse *got[4] = {sys.K, sys.C, sys.Kl, sys.M};
    static const char *const name[4] = {"K", "C", "Kl", "M"};
    for (int w = 0; w < 4; w++) {
        cholmod_sparse *R = by_triplets(m, what[w], sys.cc);
        char msg[80];
        snprintf(msg, sizeof msg, "%s equals CHOLMOD's sum of the triplets, bit for bit", name[w]);
        TRUE(msg, R && same_entries(got[w], R));
        cholmod_l_free_sparse(&R, sys.cc);
    }
    /* one copy of the pattern: C and Kl hold K's arrays, and freeing one
       of them gives back only its numbers and header (CHOLMOD's counts) */
    TRUE("C and Kl hold K's arrays themselves, not copies",
         sys.C->p == sys.K->p && sys.C->i == sys.K->i && sys.Kl->p == sys.K->p && sys.Kl->i == sys.K->i);
    size_t count = sys.cc->malloc_count, inuse = sys.cc->memory_inuse, nzmax = sys.C->nzmax;
    mrb_sparse_free_sharing(&sys.C, sys.K, sys.cc);
    TRUE("freeing C gives back its numbers and header only",
         !sys.C && sys.cc->malloc_count == count - 2 &&
             sys.cc->memory_inuse == inuse - nzmax * sizeof(double) - sizeof(cholmod_sparse));
    cholmod_sparse *R = by_triplets(m, MRB_STAMP_K, sys.cc);
    TRUE("K is whole after C is freed", R && same_entries(sys.K, R));
    cholmod_l_free_sparse(&R, sys.cc);
    /* the numbers adopted from the sums are counted as CHOLMOD's own */
    mrb_sparse_free_sharing(&sys.Kl, sys.K, sys.cc);
    cholmod_l_free_sparse(&sys.M, sys.cc);
    cholmod_l_free_sparse(&sys.K, sys.cc);
    cholmod_l_free_work(sys.cc);       /* and CHOLMOD's own workspace */
    TRUE("CHOLMOD's counts of its memory back to zero", sys.cc->malloc_count == 0 && sys.cc->memory_inuse == 0);
    mrb_system_free(&sys);
    mrb_model_free(&m);
    mrb_diag_free(&d);
}

/* Proportional damping adds alpha M + beta K to C in place, on the
 * pattern C and K share, where M holds only its non-zeros: body e's
 * inertia has one product of inertia, so its column of M skips rows of
 * the diagonal block.  The reference is the model without it, entry by
 * entry: C0 + alpha M + beta K, to 1e-15 of each entry's size. */
static void test_rayleigh(void)
{
    static const char *extra = "body e {\n mass 5 kg\n inertia (0.2, 0.25, 0.3, 0, 0, 0.01)\n at (2.4, 0.3, 0.2)\n}\n"
                               "mount ea {\n connect e at e.center to a at a.corner(1,1,1)\n stiffness (1e4, 2e4, 3e4)\n"
                               " damping 4\n orient xyz(10 deg, 0, 0)\n}\n";
    size_t len = strlen(model3) + strlen(extra) + 64;
    char *src0 = malloc(len), *src1 = malloc(len);
    snprintf(src0, len, "%s%s", model3, extra);
    snprintf(src1, len, "%s%sdamping rayleigh(alpha = 2, beta = 1e-4 s)\n", model3, extra);
    fixture f0, f1;
    int ok0 = setup(&f0, src0, stdout), ok1 = setup(&f1, src1, stdout);
    free(src0);
    free(src1);
    if (!ok0 || !ok1) {
        if (ok0)
            teardown(&f0);
        if (ok1)
            teardown(&f1);
        return;
    }
    const cholmod_sparse *K = f1.sys.K, *M = f1.sys.M, *C0 = f0.sys.C, *C = f1.sys.C;
    const SuiteSparse_long *Kp = K->p, *Ki = K->i, *Mp = M->p, *Mi = M->i;
    const double *kx = K->x, *mx = M->x, *c0 = C0->x, *cx = C->x;
    long n = f1.sys.n, skipped = 0;
    double worst = 0;
    for (long j = 0; j < n; j++) {
        SuiteSparse_long nm = Mp[j + 1] - Mp[j];         /* not K's last nm rows: a row skipped */
        skipped += memcmp(Mi + Mp[j], Ki + Kp[j + 1] - nm, (size_t)nm * sizeof *Mi) != 0;
        for (SuiteSparse_long k = Kp[j]; k < Kp[j + 1]; k++) {
            double mv = 0;
            for (SuiteSparse_long q = Mp[j]; q < Mp[j + 1]; q++)
                if (Mi[q] == Ki[k])
                    mv = mx[q];
            double want = c0[k] + 2 * mv + 1e-4 * kx[k];
            worst = fmax(worst, fabs(cx[k] - want) / fmax(fabs(want), 1e-300));
        }
    }
    TRUE("some column of M skips a row of K's in its diagonal block", skipped > 0);
    CLOSE("C = C0 + 2 M + 1e-4 K on the shared pattern (relative)", worst, 0, 0, 1e-15);
    teardown(&f0);
    teardown(&f1);
}

static void test_load_vector(void)
{
    const char *src =
        "body p {\n shape box(0.6, 0.4, 0.2)\n density 1000\n}\n"
        "mount g {\n connect ground to p at p.center\n stiffness 1e5\n}\n"
        "load f {\n on p at p.corner(1,1,1)\n force (100 N, -50 N, -5 kN) * rect(start = 10 ms, width = 5 ms)\n"
        " moment (0, 0, 20 N*m)\n}\n"
        "gravity (0, 0, -9.81 m/s^2)\n";
    mrb_diag *d = mrb_diag_new(stdout);
    mrb_model *m = mrb_parse_string("load.mrb", src, NULL, 0, d);
    TRUE("load model parses", m != NULL);
    if (!m)
        return;
    double f[6], F[3] = {100, -50, -5000}, r[3] = {0.3, 0.2, 0.1};
    double mass = 1000 * 0.6 * 0.4 * 0.2;
    mrb_load_vector(m, 0.012, 0, f);
    CLOSE("Fx inside the pulse", f[0], 100, 1e-15, 0);
    CLOSE("Fz inside the pulse", f[2], -5000, 1e-15, 0);
    CLOSE("Mx = (r x F)x", f[3], r[1] * F[2] - r[2] * F[1], 1e-14, 0);
    CLOSE("My = (r x F)y", f[4], r[2] * F[0] - r[0] * F[2], 1e-14, 0);
    CLOSE("Mz = (r x F)z + applied", f[5], r[0] * F[1] - r[1] * F[0] + 20, 1e-14, 0);
    mrb_load_vector(m, 0.015, 0, f);
    CLOSE("pulse ends at start + width", f[2], 0, 0, 0);
    mrb_load_vector(m, 0.0099, 1, f);
    CLOSE("before the pulse: gravity only", f[2], -9.81 * mass, 1e-14, 0);
    CLOSE("constant moment", f[5], 20, 1e-15, 0);
    mrb_model_free(&m);
    mrb_diag_free(&d);
}

/* Are A and B the same matrix, pattern and numbers, bit for bit? */
static int identical(const cholmod_sparse *A, const cholmod_sparse *B)
{
    if (!A || !B || A->ncol != B->ncol)
        return 0;
    size_t n = A->ncol;
    const SuiteSparse_long *Ap = A->p;
    return !memcmp(A->p, B->p, (n + 1) * sizeof *Ap) && !memcmp(A->i, B->i, (size_t)Ap[n] * sizeof *Ap) &&
           !memcmp(A->x, B->x, (size_t)Ap[n] * sizeof(double));
}

/* The assembly sums the blocks of a large model on several threads, each
 * on its own columns: the matrices are those of one thread bit for bit,
 * whatever the number of threads, and K still CHOLMOD's sum of the
 * triplets.  A chain of 12000 bodies (36000 blocks, above the threshold of
 * 20000), damped and lossy, with links, pairs given both ways round and
 * mounts that join bodies seven apart, across the ranges' edges. */
static void test_threads(void)
{
    const char *src =
        "body type blk { mass 2 kg; inertia (0.1, 0.2, 0.3) kg*m^2 }\n"
        "for i in 1..12000 {\n"
        "    body b[i] : blk { at (0.5 * i, 0, 0) m }\n"
        "    mount g[i] { connect ground to b[i] at (0.5 * i, 0.1, 0) m; stiffness (1e5, 2e5, 3e5) N/m;\n"
        "                 damping 10 N*s/m; loss 0.1; orient xyz(0, 5 deg * sin(i), 0) }\n"
        "    if i > 1 {\n"
        "        mount s[i] { connect b[i] at (0.5 * i, 0, 0.1) m to b[i - 1] at (0.5 * i - 0.5, 0, 0.1) m;\n"
        "                     stiffness 4e5 N/m; rotational stiffness 100 N*m/rad }\n"
        "        link l[i] { connect b[i - 1] at (0.5 * i - 0.5, 0.2, 0) m to b[i] at (0.5 * i, 0.25, 0) m;\n"
        "                    stiffness 3e5 N/m }\n"
        "    }\n"
        "    if i > 7 { mount w[i] { connect b[i - 7] to b[i] at (0.5 * i - 1, 0, 0) m; stiffness 1e3 N/m } }\n"
        "}\n";
    const char *was = getenv("MRB_THREADS");
    char *keep = was ? strdup(was) : NULL;
    setenv("MRB_THREADS", "1", 1);
    fixture one;                                   /* parsed and assembled on one thread */
    int parsed = setup(&one, src, stdout);
    int ok1 = parsed && TRUE("threads: one thread assembles", one.sys.K != NULL);
    static const char *const counts[] = {"2", "3", "8"};
    for (int c = 0; ok1 && c < 3; c++) {
        mrb_system many;
        setenv("MRB_THREADS", counts[c], 1);
        TRUE("threads: assembles", mrb_assemble(one.m, &many, one.d) == 0);
        char msg[120];
        snprintf(msg, sizeof msg, "threads: %s threads give one thread's K, C, Kl and M bit for bit", counts[c]);
        TRUE(msg, identical(one.sys.K, many.K) && identical(one.sys.C, many.C) && identical(one.sys.Kl, many.Kl) &&
                      identical(one.sys.M, many.M));
        mrb_system_free(&many);
    }
    if (keep) {
        setenv("MRB_THREADS", keep, 1);
        free(keep);
    } else
        unsetenv("MRB_THREADS");
    if (ok1) {
        cholmod_sparse *R = by_triplets(one.m, MRB_STAMP_K, one.sys.cc);
        TRUE("threads: K is CHOLMOD's sum of the triplets, bit for bit", R && same_entries(one.sys.K, R));
        cholmod_l_free_sparse(&R, one.sys.cc);
    }
    if (parsed)
        teardown(&one);
}

/* A mount keeps its elastic centre and its location as indices
 * (mrb_mount_centre, mrb_mount_loc): a centre given apart from the
 * points is the one given, bit for bit, one not given is halfway between
 * them, and each mount of a loop has its statement's place. */
static void test_mount_centre_and_loc(void)
{
    const char *src =
        "body type blk { mass 2 kg; inertia (0.1, 0.2, 0.3) kg*m^2 }\n"
        "for i in 1..40 {\n"
        "    body b[i] : blk { at (0.5 * i, 0, 0) m }\n"
        "    mount g[i] { connect ground to b[i] at (0.5 * i, 0.1, 0) m; stiffness 1e5 }\n"
        "    if i > 1 {\n"
        "        mount s[i] { connect b[i - 1] at (0.5 * i - 0.5, 0, 0.1) m to b[i] at (0.5 * i, 0, 0.1) m;\n"
        "                     stiffness 4e5; centre (0.5 * i - 0.1, 0.03 * i, 0.2) m }\n"
        "        mount h[i] { connect b[i - 1] at (0.5 * i - 0.5, 0.1, 0) m to b[i] at (0.5 * i, -0.1, 0.2) m;\n"
        "                     stiffness 2e5 }\n"
        "    }\n"
        "}\n"
        "mount mid { connect b[1] at (0, 0, 0) m to b[2] at (1, 2, 4) m; stiffness 1e4; centre (0.5, 1, 2) m }\n";
    fixture fx;                                    /* parsed and assembled */
    if (!setup(&fx, src, stdout))
        return;
    const mrb_model *m = fx.m;
    if (!TRUE("centres: every mount", m->nmount == 40 + 2 * 39 + 1)) {
        teardown(&fx);
        return;
    }
    TRUE("a mount is at most 80 bytes", sizeof(mrb_mount) <= 80);
    int bad_given = 0, bad_half = 0, bad_loc = 0, bad_index = 0;
    for (int k = 0; k < m->nmount; k++) {
        const mrb_mount *mt = &m->mount[k];
        double c[3];
        mrb_mount_centre(m, mt, c);
        mrb_loc l = mrb_mount_loc(m, mt);
        int i = 0;
        char fam = mt->name[0];
        if (fam != 'm')
            i = atoi(mt->name + 2);
        if (fam == 's') {
            double want[3] = {0.5 * i - 0.1, 0.03 * i, 0.2};
            bad_given += memcmp(c, want, sizeof c) != 0;
            bad_index += mt->centre < 0;
        } else {
            for (int j = 0; j < 3; j++)
                bad_half += c[j] != 0.5 * (mt->p[0][j] + mt->p[1][j]);
            bad_index += mt->centre != -1;      /* mid's centre is its halfway point: none kept */
        }
        int line = fam == 'g' ? 4 : fam == 's' ? 6 : fam == 'h' ? 8 : 12;
        int col = fam == 'm' ? 7 : fam == 'g' ? 11 : 15;       /* its name's */
        bad_loc += l.line != line || l.col != col || l.src != mrb_mount_loc(m, &m->mount[0]).src;
    }
    TRUE("centres: a centre given is the one given, bit for bit", bad_given == 0);
    TRUE("centres: one not given is halfway between the points", bad_half == 0);
    TRUE("centres: kept only when not halfway", bad_index == 0);
    TRUE("locations: each mount at its name in its statement", bad_loc == 0);
    teardown(&fx);
}

int main(void)
{
    test_against_reference();
    test_shared_pattern();
    test_rayleigh();
    test_threads();
    test_load_vector();
    test_mount_centre_and_loc();
    return check_done("test_assembly");
}
