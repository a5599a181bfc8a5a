/* mount.c -- the mount element: three principal stiffnesses and dampings
 * (and rotational ones) along its own axes P, Q, R, joining a body to the
 * ground or two bodies.  The spring acts at one point, the elastic centre,
 * joined to each body by a rigid arm (NASTRAN's CBUSH with its offset), so
 * its two end forces are collinear and it resists no rigid motion of the
 * pair; its pair contribution is the OP1/OP2 block of mrb_mount_block with
 * both arms ending at the centre (model/geom.c, doc/theory.md "Mounts"). */
#include "config.h"
#include "element/element.h"

#include <math.h>

static int mount_count(const mrb_model *m) { return m->nmount; }

static const char *mount_name(const mrb_model *m, int i) { return m->mount[i].name; }

static mrb_loc mount_loc(const mrb_model *m, int i) { return mrb_mount_loc(m, &m->mount[i]); }

static void mount_ends(const mrb_model *m, int i, int body[2])
{
    body[0] = m->mount[i].body[0];
    body[1] = m->mount[i].body[1];
}

static long mount_nnz(const mrb_model *m, int i)
{
    return m->mount[i].body[0] == MRB_GROUND ? 21 : 78;
}

/* The principal values of matrix `what`: stiffness, damping, or the loss
 * part eta k of the stiffness. */
static void principal(const mrb_mount *mt, int what, double d[3], double dr[3])
{
    for (int i = 0; i < 3; i++) {
        switch (what) {
        case MRB_STAMP_K: d[i] = mt->pr->k[i]; dr[i] = mt->pr->kr[i]; break;
        case MRB_STAMP_C: d[i] = mt->pr->c[i]; dr[i] = mt->pr->cr[i]; break;
        default: d[i] = mt->pr->lossv[i] * mt->pr->k[i]; dr[i] = mt->pr->lossr[i] * mt->pr->kr[i]; break;
        }
    }
}

/* Has a mount of principal values d, dr anything to add? */
static int any_value(const double d[3], const double dr[3])
{
    for (int k = 0; k < 3; k++)
        if (d[k] != 0 || dr[k] != 0)
            return 1;
    return 0;
}

static int mount_stamps(const mrb_model *m, int i, int what)
{
    double d[3], dr[3];
    principal(&m->mount[i], what, d, dr);
    return any_value(d, dr);
}

static int mount_block(const mrb_model *m, int i, int what, double B[144], int body[2])
{
    const mrb_mount *mt = &m->mount[i];
    double d[3], dr[3];
    principal(mt, what, d, dr);
    if (!any_value(d, dr))
        return 0;
    double k3[9], kr3[9];
    mrb_axes_matrix(mt->pr->T, d, k3);
    int rot = dr[0] != 0 || dr[1] != 0 || dr[2] != 0;   /* else kr3 would add only zeros */
    if (rot)
        mrb_axes_matrix(mt->pr->T, dr, kr3);
    double centre[3];
    mrb_mount_centre(m, mt, centre);
    const double *pt[2] = {centre, centre};
    return mrb_pair_block(m, mt->body, pt, k3, rot ? kr3 : NULL, B, body);
}

static void mount_response(const mrb_model *m, int i, const double *q, const double *v, double loss_freq,
                           double defl[3], double force[3])
{
    const mrb_mount *mt = &m->mount[i];
    double dd[3], dv[3];
    double centre[3];
    mrb_mount_centre(m, mt, centre);
    const double *pt[2] = {centre, centre};
    mrb_end_motion(m, mt->body, pt, q, v, dd, dv);
    for (int j = 0; j < 3; j++) {                /* T^T d: the mount's axes */
        double dl = mt->pr->T[j] * dd[0] + mt->pr->T[3 + j] * dd[1] + mt->pr->T[6 + j] * dd[2];
        double vl = mt->pr->T[j] * dv[0] + mt->pr->T[3 + j] * dv[1] + mt->pr->T[6 + j] * dv[2];
        double cj = mt->pr->c[j];
        if (mt->pr->lossv[j] > 0 && loss_freq > 0)   /* the viscous form of the loss factor */
            cj += mt->pr->lossv[j] * mt->pr->k[j] / (2 * M_PI * loss_freq);
        defl[j] = dl;
        force[j] = -(mt->pr->k[j] * dl + cj * vl);  /* on end j */
    }
}

void mrb_ftable_eval(const mrb_ftable *t, double hz, double out[3])
{
    int n = t->n, k = 0;
    if (hz <= t->f[0] || n == 1) {
        for (int i = 0; i < 3; i++)
            out[i] = t->v[i];
        return;
    }
    if (hz >= t->f[n - 1]) {
        for (int i = 0; i < 3; i++)
            out[i] = t->v[3 * (n - 1) + i];
        return;
    }
    while (k < n - 2 && hz > t->f[k + 1])
        k++;
    double u = log(hz / t->f[k]) / log(t->f[k + 1] / t->f[k]);
    for (int i = 0; i < 3; i++)
        out[i] = (1 - u) * t->v[3 * k + i] + u * t->v[3 * (k + 1) + i];
}

const mrb_ftable *mrb_mount_table(const mrb_mount *mt, int which)
{
    static const mrb_ftable constant;
    return mt->pr->table && which >= 0 && which < MRB_FT_N ? &mt->pr->table[which] : &constant;
}

int mrb_mount_varies(const mrb_mount *mt)
{
    const mrb_ftable *t = mt->pr->table;   /* NULL: every property constant, the common case */
    for (int w = 0; t && w < MRB_FT_N; w++)
        if (t[w].n)
            return 1;
    return 0;
}

void mrb_mount_axis_at(const mrb_mount *mt, int axis, double hz, double *k, double *eta)
{
    int rot = axis >= 3, a = axis % 3;
    double v[3];
    const mrb_ftable *tk = mrb_mount_table(mt, rot ? MRB_FT_KR : MRB_FT_K);
    const mrb_ftable *tl = mrb_mount_table(mt, rot ? MRB_FT_RLOSS : MRB_FT_LOSS);
    if (tk->n) {
        mrb_ftable_eval(tk, hz, v);
        *k = v[a];
    } else
        *k = rot ? mt->pr->kr[a] : mt->pr->k[a];
    if (tl->n) {
        mrb_ftable_eval(tl, hz, v);
        *eta = v[a];
    } else
        *eta = rot ? mt->pr->lossr[a] : mt->pr->lossv[a];
}

int mrb_mount_axis_block(const mrb_model *m, int i, int axis, double B[144], int body[2])
{
    const mrb_mount *mt = &m->mount[i];
    double d[3] = {0, 0, 0}, z[3] = {0, 0, 0}, k3[9], kr3[9];
    d[axis % 3] = 1;
    mrb_axes_matrix(mt->pr->T, axis < 3 ? d : z, k3);
    mrb_axes_matrix(mt->pr->T, axis < 3 ? z : d, kr3);
    double centre[3];
    mrb_mount_centre(m, mt, centre);
    const double *pt[2] = {centre, centre};
    return mrb_pair_block(m, mt->body, pt, k3, kr3, B, body);
}

/* The relative rotation theta_j - theta_i of the ends' bodies (global). */
static void relative_rotation(const int body[2], const double *q, double th[3])
{
    for (int j = 0; j < 3; j++)
        th[j] = 0;
    for (int e = 0; e < 2; e++)
        if (body[e] != MRB_GROUND)
            for (int j = 0; j < 3; j++)
                th[j] += (e ? 1 : -1) * q[6L * body[e] + 3 + j];
}

static void mount_harmonic(const mrb_model *m, int i, double hz, const double *Xr, const double *Xi, double F[2][3],
                           double M[2][3])
{
    const mrb_mount *mt = &m->mount[i];
    double centre[3];
    mrb_mount_centre(m, mt, centre);
    const double *pt[2] = {centre, centre};
    double d[2][3], th[2][3], dv[3], w = 2 * M_PI * hz;
    mrb_end_motion(m, mt->body, pt, Xr, NULL, d[0], dv);
    mrb_end_motion(m, mt->body, pt, Xi, NULL, d[1], dv);
    relative_rotation(mt->body, Xr, th[0]);
    relative_rotation(mt->body, Xi, th[1]);
    for (int a = 0; a < 6; a++) {
        int rot = a >= 3, j = a % 3;
        double k, eta;
        mrb_mount_axis_at(mt, a, hz, &k, &eta);
        double zr = k, zi = eta * k + w * (rot ? mt->pr->cr[j] : mt->pr->c[j]);     /* k (1 + i eta) + i w c */
        double (*x)[3] = rot ? th : d, lr = 0, li = 0;
        for (int r = 0; r < 3; r++) {                                      /* T^T x: its own axes */
            lr += mt->pr->T[3 * r + j] * x[0][r];
            li += mt->pr->T[3 * r + j] * x[1][r];
        }
        double (*out)[3] = rot ? M : F;
        out[0][j] = -(zr * lr - zi * li);
        out[1][j] = -(zr * li + zi * lr);
    }
}

static void mount_axes(const mrb_model *m, int i, double T[9])
{
    for (int k = 0; k < 9; k++)
        T[k] = m->mount[i].pr->T[k];
}

const mrb_element_ops mrb_mount_ops = {
    .kind = "mount",
    .count = mount_count,
    .name = mount_name,
    .loc = mount_loc,
    .ends = mount_ends,
    .nnz = mount_nnz,
    .block = mount_block,
    .stamps = mount_stamps,
    .response = mount_response,
    .ncomp = 3,
    .harmonic = mount_harmonic,
    .axes = mount_axes,
};
