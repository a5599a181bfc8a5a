/* element.c -- the registry of element types and the stamping helpers they
 * share. */
#include "config.h"
#include "element/element.h"
#include "base/linalg.h"

const mrb_element_ops *const mrb_element_types[] = {&mrb_mount_ops, &mrb_link_ops, NULL};

int mrb_element_total(const mrb_model *m)
{
    int n = 0;
    for (const mrb_element_ops *const *t = mrb_element_types; *t; t++)
        n += (*t)->count(m);
    return n;
}

const mrb_element_ops *mrb_element_at(const mrb_model *m, int k, int *i)
{
    for (const mrb_element_ops *const *t = mrb_element_types; *t; t++) {
        int n = (*t)->count(m);
        if (k < n) {
            *i = k;
            return *t;
        }
        k -= n;
    }
    *i = -1;
    return NULL;
}

int mrb_element_has_moment(const mrb_model *m, int k)
{
    int i;
    const mrb_element_ops *op = mrb_element_at(m, k, &i);
    if (op != &mrb_mount_ops)
        return 0;
    const mrb_mount *mt = &m->mount[i];
    for (int j = 0; j < 3; j++)
        if (mt->pr->kr[j] != 0 || mt->pr->cr[j] != 0 || mrb_mount_table(mt, MRB_FT_KR)->n)
            return 1;
    return 0;
}

int mrb_pair_block(const mrb_model *m, const int body[2], const double *pt[2], const double k3[9],
                   const double kr3[9], double B[144], int out[2])
{
    double r[2][3] = {{0, 0, 0}, {0, 0, 0}};
    int nb, gi = body[0] == MRB_GROUND;
    for (int e = gi; e < 2; e++)
        for (int k = 0; k < 3; k++)
            r[e][k] = pt[e][k] - m->body[body[e]].c[k];
    mrb_mount_block_upper(k3, kr3, gi, r[0], r[1], !gi && body[1] < body[0], B, &nb);
    out[0] = body[gi];
    out[1] = body[1];
    return nb / 6;
}

void mrb_element_stamp(const mrb_element_ops *op, const mrb_model *m, int i, int what, cholmod_triplet *T)
{
    double B[144];
    int body[2], nb = op->block(m, i, what, B, body);
    mrb_triplet_add_block(T, body, nb, B);
}

void mrb_end_motion(const mrb_model *m, const int body[2], const double *pt[2], const double *q, const double *v,
                    double d[3], double dv[3])
{
    for (int j = 0; j < 3; j++)
        d[j] = dv[j] = 0;
    for (int e = 0; e < 2; e++) {
        int b = body[e];
        if (b == MRB_GROUND)
            continue;
        double r[3], u[3], w[3] = {0, 0, 0};
        for (int j = 0; j < 3; j++)
            r[j] = pt[e][j] - m->body[b].c[j];
        mrb_point_motion(q + 6L * b, r, u);
        if (v)
            mrb_point_motion(v + 6L * b, r, w);
        for (int j = 0; j < 3; j++) {
            d[j] += (e ? 1 : -1) * u[j];
            dv[j] += (e ? 1 : -1) * w[j];
        }
    }
}

void mrb_triplet_add(cholmod_triplet *T, long i, long j, double x)
{
    if (x == 0 || i > j)
        return;
    SuiteSparse_long k = (SuiteSparse_long)T->nnz++;
    ((SuiteSparse_long *)T->i)[k] = i;
    ((SuiteSparse_long *)T->j)[k] = j;
    ((double *)T->x)[k] = x;
}

void mrb_triplet_add_block(cholmod_triplet *T, const int *body, int nb, const double *B)
{
    long dof[12];
    for (int g = 0; g < nb; g++)
        for (int a = 0; a < 6; a++)
            dof[6 * g + a] = 6L * body[g] + a;
    for (int a = 0; a < 6 * nb; a++)
        for (int b = 0; b < 6 * nb; b++)
            mrb_triplet_add(T, dof[a], dof[b], B[a * 6 * nb + b]);
}

void mrb_point_motion(const double *q6, const double r[3], double out[3])
{
    double th[3] = {q6[3], q6[4], q6[5]}, x[3];
    mrb_cross(th, r, x);
    for (int i = 0; i < 3; i++)
        out[i] = q6[i] + x[i];
}
