/* scene.c -- the model as something to draw: every body as its solid (a
 * box or parallelepiped as its eight corners, a cylinder as two rings, a
 * body of given inertia as the box of the same mass and inertia about its
 * principal axes), the ends of every mount and link, the joints, each
 * point tied to its body; and those points moved by a motion of the
 * bodies.  The figures of draw.c and the ParaView files of vtk.c are both
 * drawn from it. */
#include "config.h"
#include "mrb.h"
#include "base/linalg.h"
#include "base/util.h"
#include "output/scene.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static long add_point(mrb_scene *s, int body, const double p[3])
{
    if (s->np == s->cap) {
        s->cap = s->cap ? 2 * s->cap : 64;
        s->p = mrb_xrealloc(s->p, (size_t)s->cap * 3 * sizeof *s->p);
        s->pb = mrb_xrealloc(s->pb, (size_t)s->cap * sizeof *s->pb);
    }
    memcpy(s->p + 3 * s->np, p, 3 * sizeof *p);
    s->pb[s->np] = body;
    return s->np++;
}

static void add_solid(mrb_scene *s, int body, int kind, int given, long first)
{
    if (s->nsolid == s->capsolid) {
        s->capsolid = s->capsolid ? 2 * s->capsolid : 16;
        s->solid = mrb_xrealloc(s->solid, (size_t)s->capsolid * sizeof *s->solid);
    }
    s->solid[s->nsolid++] = (mrb_scene_solid){.body = body, .kind = kind, .given = given, .first = first,
                                              .nv = (int)(s->np - first)};
}

static void add_line(mrb_scene *s, int kind, int elem, long a, long b)
{
    if (s->nline == s->capline) {
        s->capline = s->capline ? 2 * s->capline : 16;
        s->line = mrb_xrealloc(s->line, (size_t)s->capline * sizeof *s->line);
    }
    s->line[s->nline++] = (mrb_scene_line){.kind = kind, .elem = elem, .a = a, .b = b};
}

static double det3(const double A[9])
{
    return A[0] * (A[4] * A[8] - A[5] * A[7]) - A[1] * (A[3] * A[8] - A[5] * A[6]) + A[2] * (A[3] * A[7] - A[4] * A[6]);
}

/* origin + T x (local), T row-major with the body axes as its columns */
static void to_global(const double T[9], const double origin[3], const double x[3], double out[3])
{
    mrb_m3_vec(T, x, out);
    for (int j = 0; j < 3; j++)
        out[j] += origin[j];
}

/* The solid of shape `shape` (edges or radius and length E) in the frame
 * (T, origin): 8 corners, corner (i, j, k) at index i + 2 j + 4 k, or the
 * two rings of a cylinder, bottom then top. */
static void shape_solid(mrb_scene *s, int body, int shape, const double E[9], const double T[9],
                        const double origin[3])
{
    long first = s->np;
    double x[3], g[3];
    if (shape == MRB_SHAPE_CYLINDER) {
        for (int k = 0; k < 2; k++)
            for (int i = 0; i < MRB_SCENE_RING; i++) {
                double t = 2 * M_PI * i / MRB_SCENE_RING;
                x[0] = E[0] * cos(t);
                x[1] = E[0] * sin(t);
                x[2] = k * E[1];
                to_global(T, origin, x, g);
                add_point(s, body, g);
            }
        add_solid(s, body, MRB_SCENE_CYLINDER, 0, first);
        return;
    }
    for (int c = 0; c < 8; c++) {
        int u = c & 1, v = (c >> 1) & 1, w = (c >> 2) & 1;
        for (int j = 0; j < 3; j++)             /* u e1 + v e2 + w e3, the edges E's columns */
            x[j] = u * E[3 * j] + v * E[3 * j + 1] + w * E[3 * j + 2];
        to_global(T, origin, x, g);
        add_point(s, body, g);
    }
    add_solid(s, body, MRB_SCENE_BOX, 0, first);
    double TE[9];                           /* edges spanning a left-handed solid */
    mrb_m3_mul(T, E, TE);
    s->solid[s->nsolid - 1].left = det3(TE) < 0;
}

/* The uniform box of mass m with the principal moments w (axes V, columns)
 * about c: edge a_i^2 = 6 (w_j + w_k - w_i) / m.  An edge that comes out
 * zero or imaginary (a point or a rod) is given floor, a fraction of the
 * model's size. */
static void inertia_box(mrb_scene *s, int body, double mass, const double J[9], const double c[3], double floor)
{
    double w[3], V[9], a[3], E[9] = {0}, o[3];
    mrb_sym3_eig(J, w, V);
    if (det3(V) < 0)                        /* right-handed principal axes */
        for (int j = 0; j < 3; j++)
            V[3 * j + 2] = -V[3 * j + 2];
    for (int i = 0; i < 3; i++) {
        double a2 = mass > 0 ? 6 * (w[(i + 1) % 3] + w[(i + 2) % 3] - w[i]) / mass : 0;
        a[i] = a2 > floor * floor ? sqrt(a2) : floor;
        E[4 * i] = a[i];
    }
    double h[3] = {-a[0] / 2, -a[1] / 2, -a[2] / 2};
    to_global(V, c, h, o);                  /* the corner (0, 0, 0) of the box */
    shape_solid(s, body, MRB_SHAPE_BOX, E, V, o);
    s->solid[s->nsolid - 1].given = 1;
}

static void grow(double lo[3], double hi[3], const double p[3])
{
    for (int j = 0; j < 3; j++) {
        if (p[j] < lo[j])
            lo[j] = p[j];
        if (p[j] > hi[j])
            hi[j] = p[j];
    }
}

void mrb_scene_build(const mrb_model *m, mrb_scene *s)
{
    memset(s, 0, sizeof *s);
    /* the size of what has a place of its own, for the boxes of the bodies
       given by their inertia and for the marks */
    double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    for (int b = 0; b < m->nbody; b++)
        grow(lo, hi, m->body[b].c);
    for (int i = 0; i < m->nmount; i++)
        for (int e = 0; e < 2; e++)
            grow(lo, hi, m->mount[i].p[e]);
    for (int i = 0; i < m->nlink; i++)
        for (int e = 0; e < 2; e++)
            grow(lo, hi, m->link[i].p[e]);
    double span = 0;
    for (int j = 0; j < 3; j++)
        if (hi[j] - lo[j] > span)
            span = hi[j] - lo[j];
    double floor = span > 0 ? 0.04 * span : 0.05;
    for (int b = 0; b < m->nbody; b++) {
        const mrb_body *bd = &m->body[b];
        if (bd->npart) {
            for (int k = 0; k < bd->npart; k++) {
                const mrb_body *pt = &bd->part[k];
                if (pt->pr->shape != MRB_SHAPE_NONE)
                    shape_solid(s, b, pt->pr->shape, pt->pr->E, pt->pr->T, pt->origin);
                else
                    inertia_box(s, b, pt->mass, pt->pr->J, pt->c, floor);
            }
        } else if (bd->pr->shape != MRB_SHAPE_NONE)
            shape_solid(s, b, bd->pr->shape, bd->pr->E, bd->pr->T, bd->origin);
        else
            inertia_box(s, b, bd->mass, bd->pr->J, bd->c, floor);
    }
    for (int b = 0; b < m->nbody; b++) {      /* the centres of mass, as points of their own */
        long first = s->np;
        add_point(s, b, m->body[b].c);
        add_solid(s, b, MRB_SCENE_MARK, 0, first);
    }
    for (int i = 0; i < m->nmount; i++) {
        const mrb_mount *mt = &m->mount[i];
        long a = add_point(s, mt->body[0], mt->p[0]);
        add_line(s, MRB_SCENE_MOUNT, i, a, add_point(s, mt->body[1], mt->p[1]));
    }
    for (int i = 0; i < m->nlink; i++) {
        const mrb_link *lk = &m->link[i];
        long a = add_point(s, lk->body[0], lk->p[0]);
        add_line(s, MRB_SCENE_LINK, i, a, add_point(s, lk->body[1], lk->p[1]));
    }
    for (int i = 0; i < m->njoint; i++) {
        const mrb_joint *jt = &m->joint[i];
        long a = add_point(s, jt->body[0], jt->p);
        add_line(s, MRB_SCENE_JOINT, i, a, add_point(s, jt->body[1], jt->p));
    }
    for (int j = 0; j < 3; j++)
        s->lo[j] = HUGE_VAL, s->hi[j] = -HUGE_VAL;
    for (long i = 0; i < s->np; i++)
        grow(s->lo, s->hi, s->p + 3 * i);
    if (s->np == 0)
        for (int j = 0; j < 3; j++)
            s->lo[j] = s->hi[j] = 0;
    double d2 = 0;
    for (int j = 0; j < 3; j++)
        d2 += (s->hi[j] - s->lo[j]) * (s->hi[j] - s->lo[j]);
    s->size = d2 > 0 ? sqrt(d2) : 1;
}

void mrb_scene_free(mrb_scene *s)
{
    free(s->p);
    free(s->pb);
    free(s->solid);
    free(s->line);
    memset(s, 0, sizeof *s);
}

/* Rotate r by the rotation vector th (Rodrigues). */
static void rotate(const double th[3], const double r[3], double out[3])
{
    double a = mrb_v3_norm(th);
    if (a < 1e-300) {
        memcpy(out, r, 3 * sizeof *r);
        return;
    }
    double k[3] = {th[0] / a, th[1] / a, th[2] / a}, kr[3], kkr[3];
    mrb_cross(k, r, kr);
    mrb_cross(k, kr, kkr);
    for (int j = 0; j < 3; j++)
        out[j] = r[j] + sin(a) * kr[j] + (1 - cos(a)) * kkr[j];
}

void mrb_scene_move(const mrb_model *m, const mrb_scene *s, long i, const double *u, double scale, int rigid,
                    double out[3])
{
    const double *p = s->p + 3 * i;
    int b = s->pb[i];
    if (b == MRB_GROUND || !u) {
        memcpy(out, p, 3 * sizeof *p);
        return;
    }
    const double *c = m->body[b].c, *q = u + 6L * b;
    double r[3] = {p[0] - c[0], p[1] - c[1], p[2] - c[2]}, th[3], x[3];
    for (int j = 0; j < 3; j++)
        th[j] = scale * q[3 + j];
    if (rigid)
        rotate(th, r, x);
    else {
        mrb_cross(th, r, x);
        for (int j = 0; j < 3; j++)
            x[j] += r[j];
    }
    for (int j = 0; j < 3; j++)
        out[j] = c[j] + scale * q[j] + x[j];
}

double mrb_scene_reach(const mrb_model *m, const mrb_scene *s, const double *u)
{
    double big = 0;
    for (long i = 0; i < s->np; i++) {
        double x[3];
        mrb_scene_move(m, s, i, u, 1, 0, x);
        double d2 = 0;
        for (int j = 0; j < 3; j++)
            d2 += (x[j] - s->p[3 * i + j]) * (x[j] - s->p[3 * i + j]);
        if (d2 > big)
            big = d2;
    }
    return sqrt(big);
}
