/* element.h -- the table of operations every element type fills (internal).
 *
 * An element joins bodies (or a body and the ground) and contributes to the
 * global matrices.  The assembler, the solvers and the writers loop over
 * the element types through this table and never know an element's
 * insides, as a circuit simulator's analyses loop over its devices.  A new
 * element type is a new file in src/element/ and one entry in
 * mrb_element_types (element.c). */
#ifndef MRB_ELEMENT_H
#define MRB_ELEMENT_H

#include "mrb.h"

#include <cholmod.h>

/* The matrices an element stamps. */
enum { MRB_STAMP_K, MRB_STAMP_C, MRB_STAMP_KLOSS };

typedef struct mrb_element_ops {
    const char *kind;                                    /* "mount" */
    int (*count)(const mrb_model *m);                    /* elements of this type */
    const char *(*name)(const mrb_model *m, int i);
    mrb_loc (*loc)(const mrb_model *m, int i);          /* where the model defines it */
    /* its two ends, MRB_GROUND for the ground */
    void (*ends)(const mrb_model *m, int i, int body[2]);
    /* upper bound on the upper-triangle triplets one stamp adds */
    long (*nnz)(const mrb_model *m, int i);
    /* its contribution to matrix `what` (MRB_STAMP_*): the symmetric block B,
     * (6 nb) x (6 nb) row-major, over the six coordinates of each of
     * body[0 .. nb-1] (nb = 1 to the ground, 2 between two bodies); returns
     * nb, or 0 when it adds nothing to `what`.  Only the upper triangle of
     * the matrix is read of it: the block off the diagonal that falls below
     * it (rows of the higher-numbered body) may be left zero */
    int (*block)(const mrb_model *m, int i, int what, double B[144], int body[2]);
    /* does it stamp anything into `what`? */
    int (*stamps)(const mrb_model *m, int i, int what);
    /* deflection of its second end relative to its first, in its own axes,
     * and the force it exerts on its second end (the same axes), at
     * displacements q and velocities v (v may be NULL: static); loss
     * factors act as viscous damping tuned to loss_freq Hz (0: none). */
    void (*response)(const mrb_model *m, int i, const double *q, const double *v, double loss_freq,
                     double defl[3], double force[3]);
    int ncomp;                                           /* components of response that mean something: 3, or 1 (along a line) */
    /* the complex force F and moment M (real and imaginary parts) it exerts
     * on its second end, in its own axes, when its bodies move by
     * Xr + i Xi at hz: -(k (1 + i eta) + i w c) times its deflection, with
     * the values at hz of a mount that depends on frequency; M is zero for
     * an element without rotational stiffness */
    void (*harmonic)(const mrb_model *m, int i, double hz, const double *Xr, const double *Xi, double F[2][3],
                     double M[2][3]);
    /* its axes in global coordinates (columns); a link's first is its line */
    void (*axes)(const mrb_model *m, int i, double T[9]);
} mrb_element_ops;

/* Every element type, NULL-terminated. */
extern const mrb_element_ops *const mrb_element_types[];
extern const mrb_element_ops mrb_mount_ops, mrb_link_ops;

/* All elements of a model in one numbering: the mounts, then the links. */
int mrb_element_total(const mrb_model *m);
/* The type of element k of that numbering, and its index i in its type. */
const mrb_element_ops *mrb_element_at(const mrb_model *m, int k, int *i);

/* Does element k pass a moment (a mount with rotational stiffness or
 * damping)? */
int mrb_element_has_moment(const mrb_model *m, int k);

/* The pair block (the `block` operation's B, nb and bodies out[]) of a
 * spring k3 (3 x 3, global; kr3 rotational, may be NULL) acting between the
 * points pt[0] of body[0] and pt[1] of body[1] (body[0] may be MRB_GROUND),
 * its block below the matrix's diagonal left zero. */
int mrb_pair_block(const mrb_model *m, const int body[2], const double *pt[2], const double k3[9],
                   const double kr3[9], double B[144], int out[2]);
/* Add element i's block of `what` to the upper-triangle triplets T. */
void mrb_element_stamp(const mrb_element_ops *op, const mrb_model *m, int i, int what, cholmod_triplet *T);
/* The displacement d and velocity dv (v may be NULL: dv = 0) of point
 * pt[1] of body[1] relative to point pt[0] of body[0], global axes. */
void mrb_end_motion(const mrb_model *m, const int body[2], const double *pt[2], const double *q, const double *v,
                    double d[3], double dv[3]);

/* ---- constraints: joints and multipoint constraints ------------------------
 *
 * A constraint type gives linear equations sum_k c_k u_{dof_k} = 0 on the
 * bodies' coordinates; src/model/constraint.c eliminates them from M, C, K
 * (doc/theory.md "Joints and constraints"). */
typedef struct mrb_constraint_ops {
    const char *kind;                                    /* "joint" */
    int (*count)(const mrb_model *m);
    const char *(*name)(const mrb_model *m, int i);
    mrb_loc (*loc)(const mrb_model *m, int i);
    int (*nrows)(const mrb_model *m, int i);             /* its equations */
    int (*nterms)(const mrb_model *m, int i);            /* the most terms one of them has */
    /* equation r: its terms into dof[] and c[], their count returned; what it
     * holds ("translation along (0, 0, 1)") into what */
    int (*row)(const mrb_model *m, int i, int r, long *dof, double *c, char *what, size_t len);
    int (*prefer)(const mrb_model *m, int i);            /* the body it eliminates first, -1 none */
} mrb_constraint_ops;

extern const mrb_constraint_ops *const mrb_constraint_types[];
extern const mrb_constraint_ops mrb_joint_ops, mrb_mpc_ops;
/* Constraint k of all (the joints, then the multipoint constraints): its
 * type and its index i in it (model/constraint.c). */
const mrb_constraint_ops *mrb_constraint_at(const mrb_model *m, int k, int *i);
/* Does equation r of joint i hold a translation (its direction into e)? */
int mrb_joint_direction(const mrb_model *m, int i, int r, double e[3]);

/* ---- mounts whose properties depend on frequency (mount.c) ---------------- */

/* Has mount mt a table of frequency? */
int mrb_mount_varies(const mrb_mount *mt);
/* Stiffness and loss factor of axis 0..5 (P, Q, R, then the rotations
 * about them) of mt at hz. */
void mrb_mount_axis_at(const mrb_mount *mt, int axis, double hz, double *k, double *eta);
/* The block (as the `block` operation's) of mount i with a unit stiffness
 * on that axis alone. */
int mrb_mount_axis_block(const mrb_model *m, int i, int axis, double B[144], int body[2]);

/* mrb_mount_block without the block off the diagonal that falls below the
 * matrix's diagonal: rows of body j and columns of body i when body i comes
 * first (j_first 0), else rows of i and columns of j (model/geom.c). */
void mrb_mount_block_upper(const double k3[9], const double kr3[9], int ground_i, const double ri[3],
                           const double rj[3], int j_first, double *out, int *nbp);

/* Add x at (i, j) of an upper-triangle triplet matrix (i <= j; zeros and the
 * lower triangle are skipped). */
void mrb_triplet_add(cholmod_triplet *T, long i, long j, double x);
/* Add the block B of the `block` operation, over the six coordinates of
 * each of body[0 .. nb-1]. */
void mrb_triplet_add_block(cholmod_triplet *T, const int *body, int nb, const double *B);
/* Small-motion displacement of the point at r from the centre of a body with
 * coordinates q6 (x, y, z, alpha, beta, gamma): u + theta x r. */
void mrb_point_motion(const double *q6, const double r[3], double out[3]);

#endif
