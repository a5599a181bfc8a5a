/* window.h -- the moving window of a direct transient (internal): the DOFs
 * a local load's response has reached, grown from the loaded DOFs through
 * the graph of K + C + M while the DOFs outside stay exactly at rest, with
 * the principal submatrices and the loads restricted to it (window.c).  It
 * knows nothing of the integrator: transient.c (IDA) drives it, and any
 * other integrator of M q'' + C q' + K q = f(t) can. */
#ifndef MRB_SOLVE_WINDOW_H
#define MRB_SOLVE_WINDOW_H

#include "mrb.h"
#include <cholmod.h>

/* The loads as a sum of fixed shapes in the solver's coordinates times
 * scalars of time, f(t) = sum_k s_k(t) g_k: one shape per load term, one
 * for gravity, one per axis of a base acceleration.  From a static state
 * q_s = K^-1 f(0) (a transient's 'initial static') the window integrates
 * the motion u = q - q_s, whose loads are f(t) - f(0) = sum_k (s_k(t) -
 * s_k(0)) g_k: gravity and the constant loads drop out, so a preloaded
 * model's response to a local load stays local too. */
typedef struct mrb_wshape {
    const mrb_term *tm;              /* a load term, or NULL */
    int axis;                        /* -1 gravity, 0..2 a base axis (tm NULL) */
    double sref;                     /* s_k(0) of the static state, 0 without one */
    int steady;                      /* s_k(t) = sref at every t > 0 (gravity, a constant or a
                                        step at 0, from a static state): loads nothing,
                                        seeds nothing */
    long nnz, *i;                    /* the shape: system DOFs and values */
    double *x;
    long wnnz, *wi;                  /* restricted to the window: window positions */
    double *wx;
} mrb_wshape;

typedef struct mrb_window {
    long nsys;                       /* the system's DOFs */
    long n;                          /* the window's */
    long *idx;                       /* n: the system DOF of each window DOF, increasing */
    long *pos;                       /* nsys: the window position of each system DOF, -1 outside */
    int *level;                      /* nsys: BFS layers from the seeds, INT_MAX unreached */
    int depth, maxlevel;             /* layers the window holds; the deepest reachable */
    int whole;                       /* 1: the window is the system (no edge) */
    int growths;
    const mrb_model *m;
    int nshape;
    mrb_wshape *shape;
    double *qref;                    /* nsys: the static state q_s the window's q is
                                        measured from, NULL none (then q_s = 0) */
} mrb_window;

/* Set up w for the system sys whose matrices are A[0..na) (K, C, M; each
 * one triangle, na <= MRB_WINDOW_MAX), through whose patterns the window
 * grows: the load shapes, and the seeds -- the DOFs the loads touch and
 * those where y0 = (q0, v0) (2 nsys) is not zero.  qs (nsys, or NULL) is
 * the static state under the loads at t = 0 that y0 starts from, when it
 * does: the window then integrates the motion from it (q - qs), its seeds
 * are the DOFs where q0 differs from qs or v0 is not zero and those the
 * loads that change in time touch, and gravity and constant loads seed
 * nothing.  With enabled 0, with no seed, or when the first window would
 * hold more than half the DOFs, the window is the whole system; with
 * enabled 0 qs is not used.  0, or -1 out of memory. */
#define MRB_WINDOW_MAX 4
int mrb_window_init(mrb_window *w, const mrb_model *m, const mrb_system *sys, const cholmod_sparse *const *A,
                    int na, const double *y0, const double *qs, int enabled);
void mrb_window_free(mrb_window *w);


/* 1 when the window's edge (the DOFs coupled to DOFs outside) moves:
 * |q_i| > qtol or |v_i| > vtol there, y = (q, v) on the window (2 n). */
int mrb_window_edge_moves(const mrb_window *w, const double *y, double qtol, double vtol);

/* Double the window's depth (the whole system when it would hold more than
 * half the DOFs, or every DOF reachable).  0, or -1 out of memory. */
int mrb_window_grow(mrb_window *w);

/* The principal submatrix on the window of the union of A[0..na) (K, C,
 * M), straight from them: its pattern, with A[k]'s values side by side in
 * *vals (allocated, na an entry), as mrb_pattern_union; the result's x is
 * zeroed, for the caller's values.  NULL out of memory. */
cholmod_sparse *mrb_window_submatrix(const mrb_window *w, const cholmod_sparse *const *A, int na, double **vals,
                                     cholmod_common *cc);

/* The matrix of values `which` (of nv per entry, vals in P's order) on
 * P's pattern without its zeros: on the window's P of K, C and M, M on its
 * own pattern (block-diagonal without joints; the zeros of K's entries
 * would give its factor their fill).  NULL out of memory. */
cholmod_sparse *mrb_window_split(const cholmod_sparse *P, const double *vals, int nv, int which, cholmod_common *cc);

/* The window's sub-system, what both integrators of the direct method
 * (IDA in transient.c, the exponential in exptrans.c) stand on: K, C and M
 * on the window, on their union pattern P with the three values of an
 * entry side by side, M alone on its own pattern and factorised, and the
 * workspaces of a solve of order n. */
typedef struct mrb_wsys {
    long n;
    cholmod_sparse *P;               /* the union pattern; its x is the caller's */
    double *kcm;                     /* K, C, M on P, interleaved */
    cholmod_sparse *M;               /* M on its own pattern */
    cholmod_factor *LM;              /* M's factor */
    cholmod_dense *B, *X, *Y, *E;    /* cholmod_l_solve2's (n) */
    cholmod_common *cc;
} mrb_wsys;

/* Set up ws on window w of the system whose K, C, M are mat[0..2]: 0, -1
 * out of memory, -2 M not positive definite. */
int mrb_wsys_open(mrb_wsys *ws, const mrb_window *w, const cholmod_sparse *const mat[3], cholmod_common *cc);
void mrb_wsys_close(mrb_wsys *ws);

/* r += ck K q + cc C v + cm M a on ws, the three in one sweep of P. */
void mrb_wsys_apply(const mrb_wsys *ws, double ck, double cc, double cm, const double *q, const double *v,
                    const double *a, double *r);

/* a = M^-1 (f(t) - C v - K q) on the window (n values each), the loads
 * from the right of t with gravity.  0, or -1 when the solve fails. */
int mrb_wsys_accel(mrb_wsys *ws, const mrb_window *w, double t, const double *q, const double *v, double *a);

/* sub[i] = full[idx[i]] and full[idx[i]] = sub[i], for the window's n DOFs;
 * full holds nsys values.  scatter leaves the DOFs outside untouched. */
void mrb_window_gather(const mrb_window *w, const double *full, double *sub);
void mrb_window_scatter(const mrb_window *w, const double *sub, double *full);

/* The same for a state: y = (q, v) of the system (2 nsys) and the window's
 * (q - qref, v) (2 n), what its integrator runs on. */
void mrb_window_gather_state(const mrb_window *w, const double *y, double *sub);
void mrb_window_scatter_state(const mrb_window *w, const double *sub, double *y);

/* f = the load vector at t on the window (n values), less the one the
 * static state qref balances (f(0), when there is one): time functions
 * from the left when side < 0; gravity when with_gravity. */
void mrb_window_loads(const mrb_window *w, double t, int side, int with_gravity, double *f);

#endif
