/* modal.h -- what the dense (modal_dense.c) and the sparse (modal_sparse.c) modal
 * solvers share (internal). */
#ifndef MRB_MODAL_H
#define MRB_MODAL_H

#include "mrb.h"

/* Zero r and allocate its arrays for nmodes modes of n DOFs; -1 when out
 * of memory (r is then empty). */
int mrb_modal_alloc(mrb_modal *r, long n, int nmodes);
/* Mode k of r from the eigenpair (lam, v), v M-normalised: lambda and the
 * frequency as given (the caller zeroes rigid-body modes), the shape with
 * its largest component positive (v may be r's own column), and its
 * kinetic-energy distribution.  Mphi is n doubles of workspace. */
void mrb_modal_store(const mrb_system *sys, mrb_modal *r, int k, double lam, const double *v, double *Mphi);
/* Is phi (n doubles), a mode of the sparse solver, a rigid-body motion:
 * |phi'K phi| <= MRB_RIGID_ROUNDOFF |phi|'|K||phi|?  work, ya: n doubles
 * each.  (The dense solver counts the rigid motions of K instead,
 * mrb_stiffness_nullity.) */
#define MRB_RIGID_ROUNDOFF 1e-9
int mrb_mode_rigid(const mrb_system *sys, const double *phi, double *work, double *ya);
/* mrb_modal_solve in the solver's coordinates (sys->n): the shapes of
 * T' K T phi = w^2 T' M T phi, before mrb_modal_expand. */
int mrb_modal_solve_q(const mrb_system *sys, int nmodes, mrb_modal *r, mrb_diag *d);
/* The shapes of r in the bodies' coordinates, u = T phi, and their energy
 * distribution over them; nothing without constraints.  -1 out of memory. */
int mrb_modal_expand(const mrb_system *sys, mrb_modal *r);
/* The kinetic-energy distribution (percent) of the shape phi (n values) with
 * mass matrix M into en; work: n values. */
void mrb_mode_energy(const struct cholmod_sparse_struct *M, long n, const double *phi, double *en, double *work);
/* The static response of the modes left out (the mode acceleration
 * method): with R holding K^-1 F_s for ns shapes (r->n values each) and
 * G[s k + j] = phi_j' F_s, R_s -= sum over the k kept modes of
 * phi_j G_sj / w_j^2. */
void mrb_modal_residual(const mrb_modal *r, int k, const double *G, double *R, int ns);

/* For tests of the Sturm check and the deflated retries: when k > 0, the
 * sparse solver drops every k-th mode of its first ARPACK run, as if
 * ARPACK had missed it; when k < 0, every |k|-th of the first run and
 * every mode of the later ones. */
extern int mrb_lanczos_drop;
/* For the tests: set to 1 by each solve whose factor of K - sigma M was a
 * supernodal LL' (a factor dense enough, SUPER_FILL), to 0 by the others. */
extern int mrb_lanczos_supernodal;

#endif
