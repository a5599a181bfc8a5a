/* joint.c -- the constraints: joints (rigid, ball, hinge, slider) and
 * linear multipoint constraints, as equations on the bodies' coordinates.
 *
 * A joint holds the point p of its second body to the same point of its
 * first (or of the ground).  In small motion the point moves by
 * u + theta x r on each body (r = p - centre), so the relative motion of
 * the two along a unit direction e is
 *     e.u_j + (r_j x e).theta_j - e.u_i - (r_i x e).theta_i
 * and their relative rotation about e is e.theta_j - e.theta_i.  A joint
 * sets some of these to zero: a rigid joint all six (three directions
 * each), a ball the three translations, a hinge the translations and the
 * rotations about two directions across its axis, a slider the rotations
 * and the translations across its axis.  Each equation is invariant under
 * a rigid motion of the pair together (doc/theory.md "Joints and
 * constraints"). */
#include "config.h"
#include "element/element.h"
#include "base/linalg.h"

#include <math.h>
#include <stdio.h>

const mrb_constraint_ops *const mrb_constraint_types[] = {&mrb_joint_ops, &mrb_mpc_ops, NULL};

const mrb_constraint_ops *mrb_constraint_at(const mrb_model *m, int k, int *i)
{
    for (const mrb_constraint_ops *const *t = mrb_constraint_types; *t; t++) {
        int n = (*t)->count(m);
        if (k < n) {
            *i = k;
            return *t;
        }
        k -= n;
    }
    return NULL;
}

int mrb_constraint_count(const mrb_model *m)
{
    int n = 0;
    for (const mrb_constraint_ops *const *t = mrb_constraint_types; *t; t++)
        n += (*t)->count(m);
    return n;
}

static int joint_count(const mrb_model *m) { return m->njoint; }
static const char *joint_name(const mrb_model *m, int i) { return m->joint[i].name; }
static mrb_loc joint_loc(const mrb_model *m, int i) { return m->joint[i].loc; }

/* How many translation and rotation equations each kind has. */
static const int ntrans[4] = {3, 3, 3, 2}, nrot[4] = {3, 0, 2, 3};

static int joint_nrows(const mrb_model *m, int i)
{
    int k = m->joint[i].kind;
    return ntrans[k] + nrot[k];
}

static int joint_nterms(const mrb_model *m, int i)
{
    (void)m;
    (void)i;
    return 12;                           /* along an oblique direction: 3 + 3 on each body */
}

static int joint_prefer(const mrb_model *m, int i) { return m->joint[i].body[1]; }

/* Two unit directions across the unit axis a, and a right-handed triple. */
static void across(const double a[3], double n1[3], double n2[3])
{
    int k = 0;                           /* the global axis least along a */
    for (int j = 1; j < 3; j++)
        if (fabs(a[j]) < fabs(a[k]))
            k = j;
    double e[3] = {0, 0, 0};
    e[k] = 1;
    mrb_cross(a, e, n1);
    double l = mrb_v3_norm(n1);
    for (int j = 0; j < 3; j++)
        n1[j] /= l;
    mrb_cross(a, n1, n2);
}

/* The direction of equation r: global x, y, z, or across the axis. */
static void direction(const mrb_joint *jt, int r, int *rot, double e[3])
{
    int nt = ntrans[jt->kind];
    *rot = r >= nt;
    int k = *rot ? r - nt : r;
    int crossing = (jt->kind == MRB_JOINT_SLIDER && !*rot) || (jt->kind == MRB_JOINT_HINGE && *rot);
    if (crossing) {
        double n[2][3];
        across(jt->axis, n[0], n[1]);
        for (int j = 0; j < 3; j++)
            e[j] = n[k][j];
    } else
        for (int j = 0; j < 3; j++)
            e[j] = j == k;
}

int mrb_joint_direction(const mrb_model *m, int i, int r, double e[3])
{
    int rot;
    direction(&m->joint[i], r, &rot, e);
    return !rot;
}

static int joint_row(const mrb_model *m, int i, int r, long *dof, double *c, char *what, size_t len)
{
    const mrb_joint *jt = &m->joint[i];
    int rot, n = 0;
    double e[3];
    direction(jt, r, &rot, e);
    int global = jt->kind == MRB_JOINT_BALL || jt->kind == MRB_JOINT_RIGID ||
                 (jt->kind == MRB_JOINT_HINGE && !rot) || (jt->kind == MRB_JOINT_SLIDER && rot);
    if (global)
        snprintf(what, len, "%s %c", rot ? "rotation about" : "translation along", "xyz"[rot ? r - ntrans[jt->kind] : r]);
    else
        snprintf(what, len, "%s (%.4g, %.4g, %.4g)", rot ? "rotation about" : "translation along", e[0] + 0.0,
                 e[1] + 0.0, e[2] + 0.0);
    for (int end = 0; end < 2; end++) {
        int b = jt->body[end];
        if (b == MRB_GROUND)
            continue;
        double s = end ? 1 : -1, rb[3], re[3];
        for (int j = 0; j < 3; j++)
            rb[j] = jt->p[j] - m->body[b].c[j];
        mrb_cross(rb, e, re);
        for (int j = 0; j < 3; j++) {
            if (!rot && e[j] != 0) {
                dof[n] = 6L * b + j;
                c[n++] = s * e[j];
            }
            double x = rot ? e[j] : re[j];
            if (x != 0) {
                dof[n] = 6L * b + 3 + j;
                c[n++] = s * x;
            }
        }
    }
    return n;
}

const mrb_constraint_ops mrb_joint_ops = {
    .kind = "joint",
    .count = joint_count,
    .name = joint_name,
    .loc = joint_loc,
    .nrows = joint_nrows,
    .nterms = joint_nterms,
    .row = joint_row,
    .prefer = joint_prefer,
};

/* ---- linear multipoint constraints -------------------------------------- */

static int mpc_count(const mrb_model *m) { return m->nmpc; }
static const char *mpc_name(const mrb_model *m, int i) { return m->mpc[i].name; }
static mrb_loc mpc_loc(const mrb_model *m, int i) { return m->mpc[i].loc; }
static int mpc_nrows(const mrb_model *m, int i) { (void)m; (void)i; return 1; }
static int mpc_nterms(const mrb_model *m, int i) { return m->mpc[i].nterm; }
static int mpc_prefer(const mrb_model *m, int i) { (void)m; (void)i; return -1; }

static int mpc_row(const mrb_model *m, int i, int r, long *dof, double *c, char *what, size_t len)
{
    (void)r;
    const mrb_mpc *mp = &m->mpc[i];
    snprintf(what, len, "equation");
    for (int k = 0; k < mp->nterm; k++) {
        dof[k] = mp->dof[k];
        c[k] = mp->c[k];
    }
    return mp->nterm;
}

const mrb_constraint_ops mrb_mpc_ops = {
    .kind = "constraint",
    .count = mpc_count,
    .name = mpc_name,
    .loc = mpc_loc,
    .nrows = mpc_nrows,
    .nterms = mpc_nterms,
    .row = mpc_row,
    .prefer = mpc_prefer,
};
