/* model.h -- what the solvers read off a model besides its matrices
 * (internal): load vectors evaluated from either side of a discontinuity,
 * the wrench of one load term, the base motion, and the load breakpoints. */
#ifndef MRB_MODEL_MODEL_H
#define MRB_MODEL_MODEL_H

#include "mrb.h"

/* The load vector of mrb_load_vector; with side < 0 the time functions take
 * their limit from the left. */
void mrb_load_vector_side(const mrb_model *m, double t, int side, int with_gravity, double *f);

/* The force and moment about the centre of mass, (F, r x F) or (0, M),
 * that load term tm of ld puts on its body, at unit time function. */
void mrb_term_wrench(const mrb_model *m, const mrb_load *ld, const mrb_term *tm, double g[6]);

/* The acceleration of the base at t (m/s^2); 0 when it has none given as
 * an acceleration. */
int mrb_base_accel(const mrb_model *m, double t, int side, double a[3]);

/* Outputs: with a base, the coordinates are relative to it and the
 * accelerations absolute (what an accelerometer on the body reads): adds
 * the base acceleration at t to the translations of acc; returns acc. */
const double *mrb_absolute_accel(const mrb_model *m, double t, double *acc);

/* The discontinuities (and kinks) of all loads in (t0, t1), sorted and
 * unique, in *t (to free).  Returns their count. */
int mrb_breakpoints(const mrb_model *m, double t0, double t1, double **t);

/* Eliminate the model's joints and constraints from the bodies' matrices
 * just assembled in sys (constraint.c): sets T, master and the reduced
 * matrices, or only nfull when there are none.  Returns 0 or -1 (reported). */
int mrb_constraints_reduce(const mrb_model *m, mrb_system *sys, mrb_diag *d);
/* C = T' Cf T again after Cf changed; 0, or -1 out of memory. */
int mrb_constraints_update_c(mrb_system *sys);
/* The load vector of mrb_load_vector_side in the solver's coordinates
 * (T' f); work holds nfull values. */
void mrb_load_vector_q(const mrb_model *m, const mrb_system *sys, double t, int side, int with_gravity,
                       double *fq, double *work);

/* The harmonic (sine) load terms as phasors F = Fr + i Fi (sin(w t + phase)
 * = Im(e^{i (w t + phase)})), 6 nbody values each; returns how many.  The
 * terms of an unbalance at its speed are left out (mrb_unbalance_loads). */
int mrb_harmonic_loads(const mrb_model *m, double *Fr, double *Fi);
/* The base displacement phasor D = Dr + i Di at w (rad/s) of the base's
 * sine terms (a velocity or acceleration history integrated: 1 / (i w),
 * -1 / w^2); zero without one. */
void mrb_base_phasor(const mrb_model *m, double w, double Dr[3], double Di[3]);

/* Add to F = Fr + i Fi the rotating unbalances at w (rad/s): each
 * m e w^2 (v + i u) at its point, x(t) = Im(X e^{i w t}).  Returns how many. */
int mrb_unbalance_loads(const mrb_model *m, double w, double *Fr, double *Fi);

/* Input k of random analysis a as a load vector B (6 nbody, the bodies'
 * coordinates): a base axis j gives the mass of each body on its rows j
 * (the load is w^2 B per metre of base displacement, in coordinates
 * relative to the base); a load its unit force (with r x u) or moment. */
void mrb_input_vector(const mrb_model *m, const mrb_analysis *a, int k, double *B);

/* The windows [t0, t1] of the loads' and the base's pulses (every term
 * with a time function of two or more corners, a table from its first
 * point to its last), the first max of them, and whether each is the
 * base's (base, or NULL); returns how many there are. */
int mrb_pulse_windows(const mrb_model *m, double *t0, double *t1, int *base, int max);

/* 0 when the model's base motion (if any) is one a transient takes, an
 * acceleration; else -1, with the reason reported. */
int mrb_transient_base_ok(const mrb_model *m, mrb_diag *d);

/* The curve of n breakpoints (f increasing, v above 0) at x: linear on
 * log-log axes between them, its end values held outside them. */
double mrb_loglog(const double *f, const double *v, int n, double x);

/* Free what an analysis owns (its points, initial conditions, patterns). */
void mrb_analysis_clear(mrb_analysis *a);
/* A copy of name s that m keeps for the life of the model, packed in an
 * arena of its own (a name of a body, mount, link or joint: mrb_model_free
 * frees them all at once, not one by one).  NULL when the model's own
 * structure cannot be had; a refused block ends the run as mrb_xmalloc. */
char *mrb_model_name(mrb_model *m, const char *s);
/* For a mount of m (mrb_mount's loc and centre): the index of location l
 * among the model's, l added when new, and of centre c, added.  -1 when
 * the memory cannot be had. */
int mrb_model_mount_loc(mrb_model *m, mrb_loc l);
int mrb_model_mount_centre(mrb_model *m, const double c[3]);

#endif
