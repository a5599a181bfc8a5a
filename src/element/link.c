/* link.c -- the link element (a strut, a torque rod, a tie): a spring and
 * a damper along the line from its point on end i to its point on end j,
 * with nothing across it.  Its force on each end is along that line, so
 * the two end forces are collinear (force and moment balance) and a rigid
 * rotation of the pair, which moves the points across the line only,
 * does not stretch it (doc/theory.md "Links"). */
#include "config.h"
#include "element/element.h"
#include "base/linalg.h"

#include <math.h>

static int link_count(const mrb_model *m) { return m->nlink; }

static const char *link_name(const mrb_model *m, int i) { return m->link[i].name; }

static mrb_loc link_loc(const mrb_model *m, int i) { return m->link[i].loc; }

static void link_ends(const mrb_model *m, int i, int body[2])
{
    body[0] = m->link[i].body[0];
    body[1] = m->link[i].body[1];
}

static long link_nnz(const mrb_model *m, int i)
{
    return m->link[i].body[0] == MRB_GROUND ? 21 : 78;
}

/* The value along the line of matrix `what`. */
static double axial(const mrb_link *lk, int what)
{
    return what == MRB_STAMP_K ? lk->k : what == MRB_STAMP_C ? lk->c : lk->loss * lk->k;
}

static int link_stamps(const mrb_model *m, int i, int what) { return axial(&m->link[i], what) != 0; }

static int link_block(const mrb_model *m, int i, int what, double B[144], int body[2])
{
    const mrb_link *lk = &m->link[i];
    double s = axial(lk, what);
    if (s == 0)
        return 0;
    double k3[9];
    for (int a = 0; a < 3; a++)
        for (int b = a; b < 3; b++)
            k3[3 * a + b] = k3[3 * b + a] = s * lk->e[a] * lk->e[b];      /* s e e^T, exactly symmetric */
    const double *pt[2] = {lk->p[0], lk->p[1]};
    return mrb_pair_block(m, lk->body, pt, k3, NULL, B, body);
}

/* Its axes are (the line, -, -): the stretch and the tension-signed force
 * on end j go in the first component. */
static void link_response(const mrb_model *m, int i, const double *q, const double *v, double loss_freq,
                          double defl[3], double force[3])
{
    const mrb_link *lk = &m->link[i];
    double dd[3], dv[3];
    const double *pt[2] = {lk->p[0], lk->p[1]};
    mrb_end_motion(m, lk->body, pt, q, v, dd, dv);
    double c = lk->c;
    if (lk->loss > 0 && loss_freq > 0)
        c += lk->loss * lk->k / (2 * M_PI * loss_freq);
    double dl = mrb_v3_dot(lk->e, dd), vl = mrb_v3_dot(lk->e, dv);
    defl[0] = dl;
    force[0] = -(lk->k * dl + c * vl);
    defl[1] = defl[2] = force[1] = force[2] = 0;
}

static void link_harmonic(const mrb_model *m, int i, double hz, const double *Xr, const double *Xi, double F[2][3],
                          double M[2][3])
{
    const mrb_link *lk = &m->link[i];
    const double *pt[2] = {lk->p[0], lk->p[1]};
    double d[2][3], dv[3];
    mrb_end_motion(m, lk->body, pt, Xr, NULL, d[0], dv);
    mrb_end_motion(m, lk->body, pt, Xi, NULL, d[1], dv);
    double lr = mrb_v3_dot(lk->e, d[0]), li = mrb_v3_dot(lk->e, d[1]);
    double zr = lk->k, zi = lk->loss * lk->k + 2 * M_PI * hz * lk->c;
    for (int c = 0; c < 2; c++)
        for (int j = 0; j < 3; j++)
            F[c][j] = M[c][j] = 0;
    F[0][0] = -(zr * lr - zi * li);
    F[1][0] = -(zr * li + zi * lr);
}

/* a frame whose first axis is the line */
static void link_axes(const mrb_model *m, int i, double T[9])
{
    const double *e = m->link[i].e;
    double a[3] = {0, 0, 0}, q[3], r[3];
    a[fabs(e[0]) < 0.9 ? 0 : 1] = 1;
    mrb_cross(e, a, q);
    double l = mrb_v3_norm(q);
    for (int j = 0; j < 3; j++)
        q[j] /= l;
    mrb_cross(e, q, r);
    for (int j = 0; j < 3; j++) {
        T[3 * j] = e[j];
        T[3 * j + 1] = q[j];
        T[3 * j + 2] = r[j];
    }
}

const mrb_element_ops mrb_link_ops = {
    .kind = "link",
    .count = link_count,
    .name = link_name,
    .loc = link_loc,
    .ends = link_ends,
    .nnz = link_nnz,
    .block = link_block,
    .stamps = link_stamps,
    .response = link_response,
    .ncomp = 1,
    .harmonic = link_harmonic,
    .axes = link_axes,
};
