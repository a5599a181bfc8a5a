/* blocks.h -- the one sparsity pattern of K, C, the loss stiffness and M
 * (internal): 6 x 6 blocks of the body pairs that elements join, and
 * within each block the entries that anything fills.
 *
 * Column block j (the columns 6 j .. 6 j + 5) holds the blocks of the
 * bodies i <= j that an element joins to j, rows increasing, the diagonal
 * block j last.  mask[t] has bit 6 c + r set when entry (r, c) of block t
 * is stored (on the diagonal only r <= c: the upper triangle, CHOLMOD's
 * stype = 1).  An entry is stored when some element's block of K, C or the
 * loss stiffness, or a body's mass, is non-zero there, so the matrices on
 * the pattern hold the sums of those numbers and zeros elsewhere.  M holds
 * only the non-zeros of each body's block (its masses and the upper
 * triangle of its inertia that is not zero): in every column its rows are
 * some of those of the diagonal block, the last ones of K's column. */
#ifndef MRB_MODEL_BLOCKS_H
#define MRB_MODEL_BLOCKS_H

#include "mrb.h"

#include <cholmod.h>
#include <stdint.h>

enum { MRB_BLOCKS_M, MRB_BLOCKS_K, MRB_BLOCKS_C, MRB_BLOCKS_KL, MRB_BLOCKS_NMAT };  /* K + MRB_STAMP_* */
typedef struct mrb_blocks {
    long nb;                    /* bodies: block rows and columns */
    SuiteSparse_long *bp;       /* nb + 1: column block j has blocks bp[j] .. bp[j + 1] - 1 */
    int *row;                   /* the row block (body) of each block */
    uint64_t *mask;             /* the entries each block stores */
    uint64_t *mmask;            /* nb: those M stores of each body's diagonal block */
    double *sum[MRB_BLOCKS_NMAT];   /* MRB_BLOCKS_K, _C, _KL: the matrix's numbers, from
                                   SuiteSparse's allocator: summed from the elements'
                                   blocks, 36 a block (21 on the diagonal), in the
                                   order of the columns (blocks.c, sum_col), then
                                   compacted in place to the matrix's entries before
                                   mrb_blocks_build returns.  NULL when no element has
                                   that matrix (C of an undamped model, KL without
                                   loss) or once made.  M has none: a body's block is
                                   the only one on its diagonal block, written from
                                   the body */
    const mrb_model *m;         /* the model, for M's numbers */
} mrb_blocks;

/* The pattern of model m and its four matrices' numbers: the blocks from
 * the elements' ends, then every element's block of K, C and the loss
 * stiffness made once and summed on its blocks (and the masses on the
 * diagonal ones), the entries they fill marked; then each matrix's sums
 * compacted in place to its entries, before any matrix is made, so that
 * the sums at their full size never meet K's row indices in memory.  *lossy tells whether any
 * element has a loss stiffness.  Returns 0, or -1 out of memory. */
int mrb_blocks_build(mrb_blocks *bl, const mrb_model *m, int *lossy);
void mrb_blocks_free(mrb_blocks *bl);

/* Matrix `which` (MRB_BLOCKS_*) as a symmetric (upper) CHOLMOD matrix on
 * the pattern (M on its own entries, above), with the sums' numbers and zeros
 * where only another matrix has an entry.  Its compacted sums' block
 * becomes the matrix's numbers, so no fresh memory is written for them.
 * NULL out of memory. */
cholmod_sparse *mrb_blocks_matrix(mrb_blocks *bl, int which, cholmod_common *cc);
/* The same for C or the loss stiffness on K's pattern: only the numbers
 * are its own, its column pointers and row indices are K's (p and i), so
 * that it is freed by mrb_sparse_free_sharing(&A, K, cc) before K. */
cholmod_sparse *mrb_blocks_matrix_on(mrb_blocks *bl, int which, const cholmod_sparse *K, cholmod_common *cc);

/* A body's block of M: its mass on the translations, its inertia J
 * (upper triangle) on the rotations. */
void mrb_blocks_mass(const mrb_body *bd, double B[36]);

#endif
