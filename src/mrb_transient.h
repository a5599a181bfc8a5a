/* mrb_transient.h -- the public interface of the time response: the
 * direct integration (solve/transient.c) and modal superposition
 * (solve/modaltrans.c), their output callback and their statistics.
 * Installed beside mrb.h; included only by the files that use it. */
#ifndef MRB_TRANSIENT_H
#define MRB_TRANSIENT_H

#include "mrb.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- transient (transient.c) ------------------------------------------ */

/* Called at t = 0 and at every output time with the state and the
 * accelerations, sys->nfull values each (the bodies' coordinates, also with
 * joints); a non-zero return stops the integration.  a is NULL when the
 * analysis asks for no acceleration (mrb_transient_needs_accel is 0): the
 * direct method then computes none. */
typedef int (*mrb_output_fn)(void *user, double t, const double *q, const double *v, const double *a);

/* 1 when analysis a of m writes something made of accelerations: 'output
 * acceleration' (the bodies' and the points'), shock response spectra
 * ('srs'), or the reactions of joints ('output mounts' on a model with
 * joints or constraints, from M a + C v + K u - f). */
MRB_API int mrb_transient_needs_accel(const mrb_model *m, const mrb_analysis *a);

typedef struct mrb_transient_stats {
    long steps, nres;        /* IDA steps and residual evaluations */
    long nfact, nsolve;      /* CHOLMOD numeric factorisations, solves */
    long restarts;           /* IDA restarts at load discontinuities */
    double wall;             /* seconds */
    double t_reached;
    int partial;             /* stopped by SIGINT */
    long window;             /* direct: DOFs integrated at the end (the moving window), sys->n without */
    int growths;             /* direct: times the window grew */
    /* mrb_transient_direct: which method ran, and the exponential's work */
    int method;              /* MRB_TR_DIRECT (IDA) or MRB_TR_EXPONENTIAL */
    int chosen;              /* 1: chosen by the estimates below ('method' not given) */
    double cost_exp, cost_ida; /* the estimates, in products with the first-order A */
    double f_excited;        /* the frequency the estimates take as excited (Hz) */
    long matvecs;            /* exponential: products with A, the norm estimates' too */
    long intervals;          /* exponential: pieces between outputs and breakpoints */
    long substeps, terms;    /* exponential: Taylor sub-steps and terms, summed */
    int mmax;                /* exponential: the most terms of one sub-step */
    int degmax;              /* exponential: the highest degree of a load's polynomial */
    double anorm;            /* exponential: ||A||_1 of the scaled first-order A (1/s) */
    int from_static;         /* direct: 1 when the window measured the motion from the static
                                state ('initial static'), the DOFs outside it at their sag */
} mrb_transient_stats;

/* Rotations beyond this (rad) draw a warning from mrb_run_transient: the
 * model's kinematics are linear in them. */
#define MRB_LINEAR_ROTATION 0.1

MRB_API int mrb_transient(const mrb_model *m, const mrb_system *sys, const mrb_analysis *a, mrb_output_fn out,
                  void *user, mrb_transient_stats *st, mrb_diag *d);

/* The same by the exponential integrator (solve/exptrans.c, 'method
 * exponential'): exact, to a tolerance of rtol / 100 at every output time,
 * for loads polynomial between breakpoints (smooth ones fitted by
 * polynomials to that tolerance).  st->steps counts its pieces. */
MRB_API int mrb_transient_exponential(const mrb_model *m, const mrb_system *sys, const mrb_analysis *a,
                                      mrb_output_fn out, void *user, mrb_transient_stats *st, mrb_diag *d);

/* The direct time response of a->method: IDA (MRB_TR_DIRECT), the
 * exponential (MRB_TR_EXPONENTIAL), or for MRB_TR_AUTO the cheaper of the
 * two by their estimates (st->chosen, st->cost_*; doc/theory.md). */
MRB_API int mrb_transient_direct(const mrb_model *m, const mrb_system *sys, const mrb_analysis *a,
                                 mrb_output_fn out, void *user, mrb_transient_stats *st, mrb_diag *d);

/* The same by modal superposition (solve/modaltrans.c, 'method modal'): the
 * lowest a->nmodes modes (50 when 0) integrated exactly for loads linear
 * between samples, plus the static correction of the modes left out.  The
 * output callback sees only the DOFs marked in need (the others are 0);
 * bpeak (2 per DOF: peak |x| and its time, zeroed by the caller) receives
 * the peaks of every DOF when not NULL.  st->steps counts the samples. */
typedef struct mrb_modal_transient_info {
    int nmodes;              /* modes kept */
    double fmin, fmax;       /* their range, Hz */
    int nshapes;             /* load shapes (terms, gravity, base terms) */
    int corrected;           /* shapes with a static correction (0: rigid modes, none) */
    int coupled;             /* the damping coupled the modes, and they were stepped together */
    double share;            /* the least share of a shape's static response the kept modes carry */
    double coupling;         /* max |c_ij| / sqrt(c_ii c_jj) of Phi' C Phi */
} mrb_modal_transient_info;
#define MRB_MODAL_COUPLED_MAX 200   /* modes stepped together at most (a dense exponential) */
MRB_API int mrb_transient_modal(const mrb_model *m, const mrb_system *sys, const mrb_analysis *a,
                        const unsigned char *need, mrb_output_fn out, void *user, double *bpeak,
                        mrb_modal_transient_info *info, mrb_transient_stats *st, mrb_diag *d);

#ifdef __cplusplus
}
#endif
#endif
