/* mrb_design.h -- the public interface of the design optimisation,
 * 'analysis optimize': its problem (design variables with bounds, frequency
 * windows and decoupling targets of mode families), mrb_optimize, which
 * drives NLopt over the model read again at each design, and its writer.
 * Installed beside mrb.h; included only by the files that use it. */
#ifndef MRB_DESIGN_H
#define MRB_DESIGN_H

#include "mrb.h"

/* A design variable: 'vary NAME from LO to HI', a let of a number. */
typedef struct mrb_optvar {
    char *name;
    double lo, hi;           /* SI, the let's dimension */
    mrb_loc loc;
} mrb_optvar;

enum { MRB_OPT_WINDOW, MRB_OPT_DECOUPLE, MRB_OPT_ROLL };

/* A target on the mode family of one body coordinate: the mode with the
 * largest kinetic-energy share of that coordinate; or (MRB_OPT_ROLL) on
 * the mode most like a roll about a body's torque-roll axis. */
typedef struct mrb_opttarget {
    int kind;                /* MRB_OPT_WINDOW or MRB_OPT_DECOUPLE */
    long dof;                /* 6 body + 0..5 (x, y, z, alpha, beta, gamma); roll: the body */
    double lo, hi;           /* window: Hz; decouple: lo = the share in percent; roll: lo = the angle, rad */
    double axis[3];          /* roll: the crankshaft direction (unit), of the modal analysis's torque_roll */
    mrb_loc loc;
} mrb_opttarget;

enum { MRB_OPT_COBYLA };

typedef struct mrb_optspec {
    int nvar, ntarget;
    mrb_optvar *var;
    mrb_opttarget *target;
    int method;              /* MRB_OPT_* */
    double tol;              /* relative tolerance on the variables */
    int maxeval;             /* evaluations at most */
} mrb_optspec;

/* (model.c) */
MRB_API void mrb_optspec_free(struct mrb_optspec *s);

/* One evaluation: the design x (SI), the objective (the smallest
 * decoupling share, percent; NAN when the model fails) and each target's
 * value (Hz or percent) with its margin (>= 0: met). */
typedef struct mrb_optpoint {
    double *x, *value, *margin;
    double objective;
    int mode_ok;             /* every family was found */
} mrb_optpoint;

typedef struct mrb_optimum {
    int nvar, ntarget;
    int neval;
    mrb_optpoint *hist;      /* neval evaluations, in order */
    mrb_optpoint best;       /* the optimum: feasible first, then objective */
    mrb_optpoint start;      /* the model's own design */
    int feasible;            /* every target met at the optimum */
    int status;              /* NLopt's return code */
} mrb_optimum;

/* Optimise the design of m under a (kind MRB_AN_OPTIMIZE) from the model's
 * own values of the variables.  0, or -1 after an error. */
MRB_API int mrb_optimize(const mrb_model *m, const mrb_analysis *a, mrb_optimum *r, mrb_diag *d);
MRB_API void mrb_optimum_free(mrb_optimum *r);
/* The table on f; optimize_history.csv, optimize.gp with its figure optimize.png
 * and optimum.param (let lines for -P) in dir (NULL: none). */
MRB_API int mrb_write_optimize(FILE *f, const mrb_model *m, const mrb_analysis *a, const mrb_optimum *r,
                               const char *dir, mrb_diag *d);
MRB_API int mrb_run_optimize(FILE *f, const mrb_model *m, const mrb_analysis *a, const char *dir, mrb_diag *d);

#endif
