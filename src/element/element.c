/* element.c -- the registry of element types and the stamping helpers they
 * share. */
#include "config.h"
#include "element/element.h"
#include "base/linalg.h"

const mrb_element_ops *const mrb_element_types[] = {&mrb_mount_ops, NULL};

void mrb_triplet_add(cholmod_triplet *T, long i, long j, double x)
{
    if (x == 0 || i > j)
        return;
    SuiteSparse_long k = (SuiteSparse_long)T->nnz++;
    ((SuiteSparse_long *)T->i)[k] = i;
    ((SuiteSparse_long *)T->j)[k] = j;
    ((double *)T->x)[k] = x;
}

void mrb_triplet_add_block(cholmod_triplet *T, const long *dof, int nb, const double *B)
{
    for (int a = 0; a < nb; a++)
        for (int b = 0; b < nb; b++)
            mrb_triplet_add(T, dof[a], dof[b], B[a * nb + b]);
}

void mrb_point_motion(const double *q6, const double r[3], double out[3])
{
    double th[3] = {q6[3], q6[4], q6[5]}, x[3];
    mrb_cross(th, r, x);
    for (int i = 0; i < 3; i++)
        out[i] = q6[i] + x[i];
}
