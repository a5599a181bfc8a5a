/* sparse.h -- helpers on CHOLMOD's symmetric matrices (internal). */
#ifndef MRB_BASE_SPARSE_H
#define MRB_BASE_SPARSE_H

#include <cholmod.h>

/* Full n x n column-major copy of a symmetric CHOLMOD matrix (upper stored). */
double *mrb_dense_sym(const struct cholmod_sparse_struct *A, long n);
/* y += alpha A x, A symmetric with its upper triangle stored: column j's
 * entries scattered into y and, off the diagonal, gathered for y[j]. */
void mrb_symv(const struct cholmod_sparse_struct *A, double alpha, const double *x, double *y);
/* y = A x for a symmetric CHOLMOD matrix. */
void mrb_sym_mult(const struct cholmod_sparse_struct *A, const double *x, double *y);
/* The same, and ya = |A| |x| (the size of the roundoff in y) unless ya is NULL. */
void mrb_sym_mult_abs(const struct cholmod_sparse_struct *A, const double *x, double *y, double *ya);
/* Where each entry of A sits in the pattern P, a superset of A's (both
 * sorted by row): A->p[n] positions into P->i and P->x; NULL when an entry
 * is not in P or out of memory. */
SuiteSparse_long *mrb_pattern_map(const cholmod_sparse *A, const cholmod_sparse *P);
/* Does P's pattern hold A's (the same shape and stype, rows sorted)? */
int mrb_pattern_holds(const cholmod_sparse *P, const cholmod_sparse *A);
/* The union P (upper triangle) of the patterns of the na symmetric
 * matrices A[k] (n x n, rows sorted; one stored as its lower triangle is
 * taken as its transpose), with their values on it in *vals (allocated),
 * na an entry side by side (zero where A[k] has none), in one merge; P's
 * own x is zeroed.  NULL when an A[k] is not sorted, na > MRB_UNION_MAX or
 * out of memory. */
#define MRB_UNION_MAX 4
cholmod_sparse *mrb_pattern_union(const cholmod_sparse *const *A, int na, double **vals, cholmod_common *cc);
/* The same union restricted to a principal submatrix: the n columns idx[]
 * of the system (increasing), their rows renumbered by pos[] (system index
 * -> 0..n-1, increasing, or -1 for a row left out), so P is n x n (a
 * moving window's sub-system, straight from K, C and M).  idx NULL: the
 * whole union, as mrb_pattern_union. */
cholmod_sparse *mrb_pattern_union_sub(const cholmod_sparse *const *A, int na, long n, const long *idx,
                                      const long *pos, double **vals, cholmod_common *cc);

/* a A + b B for two matrices of the same shape and stype, in one pass
 * when both are packed with sorted columns (what mrb_assemble builds),
 * else by cholmod_l_add; the result is sorted and packed.  NULL when out
 * of memory. */
cholmod_sparse *mrb_sym_add(const cholmod_sparse *A, const cholmod_sparse *B, double a, double b,
                            cholmod_common *cc);

/* Are all of A's stored entries finite?  (NULL: yes.) */
int mrb_sparse_finite(const cholmod_sparse *A);

/* A copy of A for a reader outside: without the entries that are exactly
 * zero (the one pattern of the assembly stores K's zeros where only C or M
 * has a value), and with both triangles of a symmetric A when both; NULL
 * out of memory. */
cholmod_sparse *mrb_sparse_export(const cholmod_sparse *A, int both, cholmod_common *cc);
/* Free *A, which may hold owner's column pointers and row indices (the
 * damping and loss stiffness of mrb_assemble are on K's pattern): then
 * only its numbers and header, and owner keeps its pattern.  Call it
 * before owner is freed. */
void mrb_sparse_free_sharing(cholmod_sparse **A, const cholmod_sparse *owner, cholmod_common *cc);

#endif
