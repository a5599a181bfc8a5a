/* draw.c -- pictures of the model and of its modes ('mrb draw'): the
 * bodies as their solids, the centres of mass, every mount at its elastic
 * centre with its P, Q, R axes as a labelled triad whose lengths follow
 * the stiffness, the links, the joints, the ground and the loads, in an
 * isometric view and the three orthographic views (draw.gp: model.png and
 * model.svg); and each mode drawn at rest and displaced (modes.gp:
 * mode_K.png) and animated (mode_K.gif).  The coordinates are written
 * into the scripts, so a user can restyle and rerun them; model text
 * reaches them only through mrb_gp_string. */
#include "config.h"
#include "mrb.h"
#include "base/linalg.h"
#include "base/util.h"
#include "output/out.h"
#include "output/scene.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define FRAMES 24                /* of an animation, one period */
#define LABEL_BODIES 12          /* names drawn up to this many bodies */
#define LABEL_MOUNTS 16          /* ... and mounts, links and joints */
#define MRB_ANIMATE_BODIES 500   /* modes animated up to this many bodies */
#define MRB_XSTR(x) #x
#define MRB_STR(x) MRB_XSTR(x)

/* The four views, each seen from outside the model: isometric from
 * (+x, -y, +z), front from -y, side from +x, top from +z.  (u, v) on the
 * page; the same functions are written into the scripts as U and V. */
static const char *const view_name[4] = {"isometric, from (+x, -y, +z)", "front, from -y", "side, from +x",
                                         "top, from +z"};
static const char *const view_axes[4][2] = {{"", ""}, {"x", "z"}, {"y", "z"}, {"x", "y"}};

static void project(int v, const double p[3], double uv[2])
{
    switch (v) {
    case 0:
        uv[0] = (p[0] + p[1]) / sqrt(2.0);
        uv[1] = (-p[0] + p[1] + 2 * p[2]) / sqrt(6.0);
        break;
    case 1:
        uv[0] = p[0], uv[1] = p[2];
        break;
    case 2:
        uv[0] = p[1], uv[1] = p[2];
        break;
    default:
        uv[0] = p[0], uv[1] = p[1];
    }
}

static void gp_functions(FILE *f)
{
    fprintf(f, "# the views: 0 isometric from (+x, -y, +z), 1 front (from -y), 2 side (from +x), 3 top (from +z)\n"
               "U(v, x, y, z) = v == 0 ? (x + y) / sqrt(2) : v == 2 ? y : x\n"
               "V(v, x, y, z) = v == 0 ? (-x + y + 2 * z) / sqrt(6) : v == 3 ? y : z\n");
}

/* The page's extent in each view, grown by what is drawn. */
typedef struct bounds {
    double lo[4][2], hi[4][2];
} bounds;

static void bounds_init(bounds *b)
{
    for (int v = 0; v < 4; v++)
        for (int j = 0; j < 2; j++)
            b->lo[v][j] = HUGE_VAL, b->hi[v][j] = -HUGE_VAL;
}

static void bounds_add(bounds *b, const double p[3])
{
    for (int v = 0; v < 4; v++) {
        double uv[2];
        project(v, p, uv);
        for (int j = 0; j < 2; j++) {
            if (uv[j] < b->lo[v][j])
                b->lo[v][j] = uv[j];
            if (uv[j] > b->hi[v][j])
                b->hi[v][j] = uv[j];
        }
    }
}

/* The display unit: mm for a model under 5 m, else m. */
static double unit_scale(const mrb_scene *s, const char **name)
{
    *name = s->size < 5 ? "mm" : "m";
    return s->size < 5 ? 1e3 : 1;
}

static void put3(FILE *f, const double p[3], double us)
{
    fprintf(f, "%.7g %.7g %.7g\n", mrb_nz(us * p[0]), mrb_nz(us * p[1]), mrb_nz(us * p[2]));
}

static void segment(FILE *f, const double a[3], const double b[3], double us)
{
    put3(f, a, us);
    put3(f, b, us);
    fputc('\n', f);
}

/* The edges of the solids (given: the boxes of bodies given by their
 * inertia, or the others), the points moved by u times scale; each edge a
 * blank-line separated segment.  Returns how many were written. */
static long write_edges(FILE *f, const mrb_model *m, const mrb_scene *s, const double *u, double scale, int given,
                        double us, bounds *bb)
{
    long n = 0;
    for (int k = 0; k < s->nsolid; k++) {
        const mrb_scene_solid *so = &s->solid[k];
        if (so->kind == MRB_SCENE_MARK || so->given != given)
            continue;
        double x[2 * MRB_SCENE_RING][3];
        for (int i = 0; i < so->nv; i++) {
            mrb_scene_move(m, s, so->first + i, u, scale, 1, x[i]);
            if (bb)
                bounds_add(bb, x[i]);
        }
        if (so->kind == MRB_SCENE_BOX) {
            for (int c = 0; c < 8; c++)
                for (int bit = 1; bit < 8; bit <<= 1)
                    if (!(c & bit)) {
                        segment(f, x[c], x[c | bit], us);
                        n++;
                    }
        } else {
            int r = MRB_SCENE_RING;
            for (int ring = 0; ring < 2; ring++) {
                for (int i = 0; i <= r; i++)
                    put3(f, x[ring * r + i % r], us);
                fputc('\n', f);
            }
            for (int i = 0; i < r; i += r / 6)
                segment(f, x[i], x[r + i], us);
            n += 8;
        }
    }
    return n;
}

/* The elements' lines of kind (mounts: end i to end j, moved), and the
 * ground ends of every element (ground: 1). */
static long write_lines(FILE *f, const mrb_model *m, const mrb_scene *s, const double *u, double scale, int kind,
                        double us, bounds *bb)
{
    long n = 0;
    for (int k = 0; k < s->nline; k++) {
        const mrb_scene_line *ln = &s->line[k];
        if (kind >= 0 && ln->kind != kind)
            continue;
        double a[3], b[3];
        mrb_scene_move(m, s, ln->a, u, scale, 1, a);
        mrb_scene_move(m, s, ln->b, u, scale, 1, b);
        if (bb) {
            bounds_add(bb, a);
            bounds_add(bb, b);
        }
        if (kind < 0) {                      /* the ground ends */
            if (s->pb[ln->a] == MRB_GROUND) {
                put3(f, a, us);
                n++;
            }
            continue;
        }
        segment(f, a, b, us);
        n++;
    }
    return n;
}

/* The triads of the mounts: a line along each axis from the elastic
 * centre, as long as a share of len that follows its stiffness (the
 * stiffest translational axis of the model: len; none under len / 4). */
static void write_triads(FILE *f, const mrb_model *m, double len, double us, bounds *bb, int axis)
{
    double kmax = 0;
    for (int i = 0; i < m->nmount; i++)
        for (int j = 0; j < 3; j++)
            if (m->mount[i].pr->k[j] > kmax)
                kmax = m->mount[i].pr->k[j];
    for (int i = 0; i < m->nmount; i++) {
        const mrb_mount *mt = &m->mount[i];
        double share = kmax > 0 ? mt->pr->k[axis] / kmax : 1, l = len * (share > 0.25 ? share : 0.25), tip[3], d[3],
               c[3];
        mrb_mount_centre(m, mt, c);
        for (int j = 0; j < 3; j++) {
            d[j] = l * mt->pr->T[3 * j + axis];
            tip[j] = c[j] + d[j];
        }
        bounds_add(bb, tip);
        fprintf(f, "%.7g %.7g %.7g %.7g %.7g %.7g\n", mrb_nz(us * c[0]), mrb_nz(us * c[1]), mrb_nz(us * c[2]),
                mrb_nz(us * d[0]), mrb_nz(us * d[1]), mrb_nz(us * d[2]));
    }
}

/* Set the ranges of view v from the bounds with a margin, equal scales. */
static void ranges(FILE *f, const bounds *bb, int v, double us)
{
    double w = 0;
    for (int j = 0; j < 2; j++)
        if (bb->hi[v][j] - bb->lo[v][j] > w)
            w = bb->hi[v][j] - bb->lo[v][j];
    double pad = w > 0 ? 0.08 * w : 0.05;
    fprintf(f, "set xrange [%.7g:%.7g]\nset yrange [%.7g:%.7g]\n", us * (bb->lo[v][0] - pad),
            us * (bb->hi[v][0] + pad), us * (bb->lo[v][1] - pad), us * (bb->hi[v][1] + pad));
}

/* The axes of view v: labelled with the unit, or none for the isometric
 * view, which has a triad of the global axes instead. */
static void view_frame(FILE *f, int v, const char *uname)
{
    fprintf(f, "set title '%s'\nset size ratio -1\n", view_name[v]);
    if (v == 0)
        fprintf(f, "set key at screen 0.5, 0.018 center center horizontal maxcols 9 samplen 2 width 1 font ',10'\n");
    else
        fprintf(f, "unset key\n");
    if (v == 0)
        fprintf(f, "unset xtics\nunset ytics\nunset border\nunset grid\nset xlabel ''\nset ylabel ''\n");
    else
        fprintf(f, "set xtics\nset ytics\nset border\nset grid\nset xlabel '%s [%s]'\nset ylabel '%s [%s]'\n",
                view_axes[v][0], uname, view_axes[v][1], uname);
}

/* Labels at the centres of mass and at the elements (names, inert). */
static void name_labels(FILE *f, const mrb_model *m, int v, double us, double off)
{
    fprintf(f, "unset label\n");
    int id = 1;
    if (m->nbody <= LABEL_BODIES) {
        /* the names of bodies whose centres this view shows at one place
           (within 2 % of the centres' spread) one under another */
        double uv[LABEL_BODIES][2], spread = 0;
        for (int b = 0; b < m->nbody; b++) {
            project(v, m->body[b].c, uv[b]);
            for (int a = 0; a < b; a++)
                spread = fmax(spread, fmax(fabs(uv[a][0] - uv[b][0]), fabs(uv[a][1] - uv[b][1])));
        }
        for (int b = 0; b < m->nbody; b++) {
            int under = 0;
            for (int a = 0; a < b; a++)
                under += fabs(uv[a][0] - uv[b][0]) <= 0.02 * spread && fabs(uv[a][1] - uv[b][1]) <= 0.02 * spread;
            fprintf(f, "set label %d ", id++);
            mrb_gp_string(f, m->body[b].name);
            fprintf(f, " at %.7g, %.7g offset 0.8, %.1f font ',10' textcolor rgb '#222222' front\n", us * uv[b][0],
                    us * uv[b][1], 0.8 - 1.2 * under);
        }
    }
    if (m->nmount + m->nlink + m->njoint <= LABEL_MOUNTS) {
        for (int i = 0; i < m->nmount + m->nlink + m->njoint; i++) {
            const char *name;
            double p[3], uv[2];
            if (i < m->nmount) {
                name = m->mount[i].name;
                mrb_mount_centre(m, &m->mount[i], p);
            } else if (i < m->nmount + m->nlink) {
                const mrb_link *lk = &m->link[i - m->nmount];
                name = lk->name;
                for (int j = 0; j < 3; j++)
                    p[j] = (lk->p[0][j] + lk->p[1][j]) / 2;
            } else {
                name = m->joint[i - m->nmount - m->nlink].name;
                memcpy(p, m->joint[i - m->nmount - m->nlink].p, sizeof p);
            }
            project(v, p, uv);
            fprintf(f, "set label %d ", id++);
            mrb_gp_string(f, name);
            fprintf(f, " at %.7g, %.7g offset -1, -1 right font ',9' textcolor rgb '#555555' front\n",
                    us * uv[0] - off, us * uv[1]);
        }
    }
}

#define UV "using (U(v,$1,$2,$3)):(V(v,$1,$2,$3))"
#define UVD "using (U(v,$1,$2,$3)):(V(v,$1,$2,$3)):(U(v,$4,$5,$6)):(V(v,$4,$5,$6))"

/* Begin the clauses of one plot command: "plot " first, ", \\\n     " after. */
static void clause(FILE *f, int *first)
{
    fputs(*first ? "plot " : ", \\\n     ", f);
    *first = 0;
}

static const char *const axis_colour[3] = {"#c0392b", "#1e8449", "#2457b3"};
static const char *const axis_name[3] = {"P", "Q", "R"};

/* A page of the four views under "TITLE: what", room below them for the
 * key of the first, which lies along the page's foot. */
static void begin_views(FILE *f, const mrb_model *m, const char *what)
{
    fprintf(f, "set multiplot layout 2,2 margins 0.05,0.98,0.1,0.93 spacing 0.07,0.09 title ");
    mrb_gp_title(f, m, "%s", what, 1500);
    fprintf(f, " font ',14'\n");
}

/* draw.gp: the model at rest in four views. */
static int model_script(const char *dir, const mrb_model *m, const mrb_scene *s, mrb_diag *d)
{
    mrb_out o;
    if (mrb_out_open_in(&o, dir, "draw.gp", d))
        return -1;
    FILE *f = o.f;
    const char *uname;
    double us = unit_scale(s, &uname), len = 0.12 * s->size;
    fprintf(f, "# draw.gp -- written by 'mrb draw'; run 'gnuplot draw.gp' here to redraw model.png and model.svg.\n"
               "# Coordinates in %s.  Each mount's P, Q, R axes are drawn from its elastic centre, as long as\n"
               "# %.4g %s times its stiffness over the stiffest axis of the model (at least a quarter of that).\n"
               "if (!exists('mrb_suffix')) mrb_suffix = ''\n", uname, us * len, uname);
    gp_functions(f);
    bounds bb;
    bounds_init(&bb);
    fprintf(f, "$BODY << EOD\n");
    long nb = write_edges(f, m, s, NULL, 0, 0, us, &bb);
    fprintf(f, "EOD\n$GIVEN << EOD\n");
    long ng = write_edges(f, m, s, NULL, 0, 1, us, &bb);
    fprintf(f, "EOD\n$COM << EOD\n");
    for (int b = 0; b < m->nbody; b++)
        put3(f, m->body[b].c, us);
    long nl[3];
    for (int k = 0; k < 3; k++) {
        fprintf(f, "EOD\n$%s << EOD\n", k == 0 ? "MOUNT" : k == 1 ? "LINK" : "JOINT");
        nl[k] = write_lines(f, m, s, NULL, 0, k, us, &bb);
    }
    fprintf(f, "EOD\n$GROUND << EOD\n");
    long ngr = write_lines(f, m, s, NULL, 0, -1, us, &bb);
    for (int ax = 0; ax < 3; ax++) {
        fprintf(f, "EOD\n$%s << EOD\n", axis_name[ax]);
        write_triads(f, m, len, us, &bb, ax);
    }
    /* the loads: an arrow along each force, towards its point */
    fprintf(f, "EOD\n$LOAD << EOD\n");
    int nf = 0;
    for (int i = 0; i < m->nload; i++) {
        const mrb_load *ld = &m->load[i];
        double dir3[3] = {0, 0, 0};
        for (int t = 0; t < ld->nterm; t++)
            if (ld->term[t].what == MRB_LOAD_FORCE && !ld->term[t].rotating)
                for (int j = 0; j < 3; j++)
                    dir3[j] += ld->term[t].amp[j];
        double a = mrb_v3_norm(dir3);
        if (!(a > 0))
            continue;
        double tail[3];
        for (int j = 0; j < 3; j++)
            tail[j] = ld->p[j] - len * dir3[j] / a;
        bounds_add(&bb, tail);
        fprintf(f, "%.7g %.7g %.7g %.7g %.7g %.7g\n", mrb_nz(us * tail[0]), mrb_nz(us * tail[1]),
                mrb_nz(us * tail[2]), mrb_nz(us * len * dir3[0] / a), mrb_nz(us * len * dir3[1] / a),
                mrb_nz(us * len * dir3[2] / a));
        nf++;
    }
    /* the global axes, at the corner of the model nearest the viewer's lower left */
    double o3[3] = {s->lo[0] - 0.1 * s->size, s->lo[1] - 0.1 * s->size, s->lo[2]}, gl = 0.1 * s->size;
    fprintf(f, "EOD\n$AXES << EOD\n");
    for (int ax = 0; ax < 3; ax++) {
        double tip[3] = {o3[0], o3[1], o3[2]};
        tip[ax] += gl;
        bounds_add(&bb, tip);
        fprintf(f, "%.7g %.7g %.7g %.7g %.7g %.7g %c\n", us * o3[0], us * o3[1], us * o3[2], ax == 0 ? us * gl : 0,
                ax == 1 ? us * gl : 0, ax == 2 ? us * gl : 0, "xyz"[ax]);
    }
    bounds_add(&bb, o3);
    fprintf(f, "EOD\n");
    char what[200];
    int nw = snprintf(what, sizeof what, "%d bod%s, %d mount%s", m->nbody, m->nbody == 1 ? "y" : "ies", m->nmount,
                      m->nmount == 1 ? "" : "s");
    if (m->nlink)
        nw += snprintf(what + nw, sizeof what - (size_t)nw, ", %d link%s", m->nlink, m->nlink == 1 ? "" : "s");
    if (m->njoint)
        snprintf(what + nw, sizeof what - (size_t)nw, ", %d joint%s", m->njoint, m->njoint == 1 ? "" : "s");
    for (int fmt = 0; fmt < 2; fmt++) {
        fputc('\n', f);
        mrb_gp_terminal(f, fmt, 1500, 1250, "model");
        begin_views(f, m, what);
        for (int v = 0; v < 4; v++) {
            fprintf(f, "v = %d\n", v);
            view_frame(f, v, uname);
            ranges(f, &bb, v, us);
            name_labels(f, m, v, us, 0);
            int first = 1;
            if (nb) {
                clause(f, &first);
                fprintf(f, "$BODY " UV " with lines linewidth 1.6 linecolor rgb '#2c3e50' title 'bodies'");
            }
            if (ng) {
                clause(f, &first);
                fprintf(f, "$GIVEN " UV " with lines dashtype 2 linewidth 1.4 linecolor rgb '#2c3e50' "
                           "title 'given inertia: equivalent box'");
            }
            clause(f, &first);
            fprintf(f, "$COM " UV " with points pointtype 6 pointsize 1.8 linecolor rgb '#000000' "
                       "title 'centre of mass', $COM " UV " with points pointtype 1 pointsize 1.8 "
                       "linecolor rgb '#000000' notitle");
            if (nl[1]) {
                clause(f, &first);
                fprintf(f, "$LINK " UV " with linespoints linewidth 3 pointtype 7 pointsize 0.8 "
                           "linecolor rgb '#d35400' title 'links'");
            }
            if (nl[0]) {
                clause(f, &first);
                fprintf(f, "$MOUNT " UV " with linespoints linewidth 1 dashtype 3 pointtype 7 pointsize 0.6 "
                           "linecolor rgb '#7f8c8d' title 'mount ends'");
                for (int ax = 0; ax < 3; ax++) {
                    clause(f, &first);
                    fprintf(f, "$%s " UVD " with vectors head size screen 0.008,20 filled linewidth 2.2 "
                               "linecolor rgb '%s' title 'mount %s axis'",
                            axis_name[ax], axis_colour[ax], axis_name[ax]);
                    if (m->nmount <= LABEL_MOUNTS * 2) {
                        clause(f, &first);
                        fprintf(f, "$%s using (U(v,$1+1.15*$4,$2+1.15*$5,$3+1.15*$6)):(V(v,$1+1.15*$4,$2+1.15*$5,"
                                   "$3+1.15*$6)):('%s') with labels font ',9' textcolor rgb '%s' notitle",
                                axis_name[ax], axis_name[ax], axis_colour[ax]);
                    }
                }
            }
            if (nl[2]) {
                clause(f, &first);
                fprintf(f, "$JOINT " UV " with points pointtype 4 pointsize 2.2 linewidth 2 "
                           "linecolor rgb '#8e44ad' title 'joints'");
            }
            if (ngr) {
                clause(f, &first);
                fprintf(f, "$GROUND " UV " with points pointtype 9 pointsize 1.6 linecolor rgb '#555555' "
                           "title 'ground'");
            }
            if (nf) {
                clause(f, &first);
                fprintf(f, "$LOAD " UVD " with vectors head size screen 0.012,20 filled linewidth 2.5 "
                           "linecolor rgb '#c2185b' title 'forces'");
            }
            if (v == 0) {
                clause(f, &first);
                fprintf(f, "$AXES " UVD " with vectors head size screen 0.008,20 filled linewidth 1.2 "
                           "linecolor rgb '#444444' notitle, $AXES using (U(v,$1+1.2*$4,$2+1.2*$5,$3+1.2*$6)):"
                           "(V(v,$1+1.2*$4,$2+1.2*$5,$3+1.2*$6)):7 with labels font ',10' notitle");
            }
            fputc('\n', f);
        }
        fprintf(f, "unset multiplot\nset output\n");
    }
    return mrb_out_commit(&o, d);
}

/* The solids of the model moved by u times scale, into the open
 * datablock, for a still or a frame. */
static void moved(FILE *f, const mrb_model *m, const mrb_scene *s, const double *u, double scale, double us,
                  bounds *bb)
{
    write_edges(f, m, s, u, scale, 0, us, bb);
    write_edges(f, m, s, u, scale, 1, us, bb);
}

/* modes.gp: mode k (of the nm drawn) at rest and displaced in four views
 * (mode_K.png) and animated in the isometric view (mode_K.gif). */
static int modes_script(const char *dir, const mrb_model *m, const mrb_system *sys, const mrb_scene *s,
                        const mrb_modal *r, const double *phi, int nm, int animate, mrb_diag *d)
{
    mrb_out o;
    if (mrb_out_open_in(&o, dir, "modes.gp", d))
        return -1;
    FILE *f = o.f;
    const char *uname;
    double us = unit_scale(s, &uname);
    fprintf(f, "# modes.gp -- written by 'mrb draw --modes'; run 'gnuplot modes.gp' here to redraw mode_K.png\n"
               "# and mode_K.gif.  Coordinates in %s.  Grey: at rest; blue: the mode, each body turned\n"
               "# rigidly, its largest point displacement 15 %% of the model's size; red: the mounts'\n"
               "# deflection, from their end on one body to their end on the other.\n"
               "if (!exists('mrb_suffix')) mrb_suffix = ''\n", uname);
    gp_functions(f);
    bounds rest;
    bounds_init(&rest);
    fprintf(f, "$REST << EOD\n");
    moved(f, m, s, NULL, 0, us, &rest);
    fprintf(f, "EOD\n$GROUND << EOD\n");
    long ngr = write_lines(f, m, s, NULL, 0, -1, us, NULL);
    fprintf(f, "EOD\n");
    for (int k = 0; k < nm; k++) {
        const double *u = phi + (size_t)k * (size_t)sys->nfull;
        /* the point that moves most moves 15 % of the model's size, and no
           body turns more than 0.35 rad (20 deg), so that the picture stays a
           picture of the mode */
        double reach = mrb_scene_reach(m, s, u), scale = reach > 0 ? 0.15 * s->size / reach : 0, turn = 0;
        for (int b = 0; b < m->nbody; b++) {
            const double *q = u + 6L * b;
            double t = sqrt(q[3] * q[3] + q[4] * q[4] + q[5] * q[5]);
            turn = t > turn ? t : turn;
        }
        if (turn * scale > 0.35)
            scale = 0.35 / turn;
        char lab[300], what[600];
        double share;
        mrb_mode_dominant(m, sys, r, k, &share, lab, sizeof lab);
        if (r->freq[k] == 0 || k < r->nrigid)
            snprintf(what, sizeof what, "mode %d, a rigid-body motion (0 Hz); largest kinetic energy share %s, %.0f %%",
                     k + 1, lab, share);
        else
            snprintf(what, sizeof what, "mode %d, %.4g Hz; largest kinetic energy share %s, %.0f %%", k + 1,
                     r->freq[k], lab, share);
        bounds bb = rest;
        fprintf(f, "\n# mode %d: scale %.6g (the shape is mass-normalised)\n$M%d << EOD\n", k + 1, scale, k + 1);
        moved(f, m, s, u, scale, us, &bb);
        fprintf(f, "EOD\n$S%d << EOD\n", k + 1);
        long ns = write_lines(f, m, s, u, scale, MRB_SCENE_MOUNT, us, &bb);
        fprintf(f, "EOD\n$L%d << EOD\n", k + 1);
        long nk = write_lines(f, m, s, u, scale, MRB_SCENE_LINK, us, &bb);
        fprintf(f, "EOD\n$C%d << EOD\n", k + 1);
        for (long i = 0; i < s->np; i++)
            if (s->pb[i] != MRB_GROUND && i == s->solid[s->nsolid - m->nbody + s->pb[i]].first) {
                double x[3];                 /* the centres of mass, the last nbody solids */
                mrb_scene_move(m, s, i, u, scale, 1, x);
                put3(f, x, us);
            }
        /* the animation's frames, one index each: the solids, then the mounts and links */
        bounds ba = rest;
        for (int part = 0; part < 2 * animate; part++) {
            fprintf(f, "EOD\n$%c%d << EOD\n", part ? 'B' : 'A', k + 1);
            for (int fr = 0; fr < FRAMES; fr++) {
                double sc = scale * sin(2 * M_PI * fr / FRAMES);
                if (part == 0) {             /* the links are drawn with the bodies */
                    moved(f, m, s, u, sc, us, &ba);
                    write_lines(f, m, s, u, sc, MRB_SCENE_LINK, us, &ba);
                } else
                    write_lines(f, m, s, u, sc, MRB_SCENE_MOUNT, us, &ba);
                fprintf(f, "\n\n");
            }
        }
        fprintf(f, "EOD\n");
        char name[64];
        snprintf(name, sizeof name, "mode_%d", k + 1);
        fputc('\n', f);
        mrb_gp_terminal(f, 0, 1500, 1250, name);
        begin_views(f, m, what);
        for (int v = 0; v < 4; v++) {
            fprintf(f, "v = %d\n", v);
            view_frame(f, v, uname);
            ranges(f, &bb, v, us);
            fprintf(f, "plot $REST " UV " with lines linewidth 1 linecolor rgb '#b0b0b0' title 'at rest', \\\n"
                       "     $M%d " UV " with lines linewidth 2 linecolor rgb '#1f4e9c' title 'mode shape', \\\n"
                       "     $C%d " UV " with points pointtype 6 pointsize 1.6 linecolor rgb '#000000' "
                       "title 'centre of mass'", k + 1, k + 1);
            if (ns)
                fprintf(f, ", \\\n     $S%d " UV " with lines linewidth 2 linecolor rgb '#c0392b' "
                           "title 'mounts, end to end'", k + 1);
            if (nk)
                fprintf(f, ", \\\n     $L%d " UV " with linespoints linewidth 2.5 pointtype 7 pointsize 0.7 "
                           "linecolor rgb '#d35400' title 'links'", k + 1);
            if (ngr)
                fprintf(f, ", \\\n     $GROUND " UV " with points pointtype 9 pointsize 1.4 "
                           "linecolor rgb '#555555' title 'ground'");
            fputc('\n', f);
        }
        fprintf(f, "unset multiplot\nset output\n\n");
        if (!animate)
            continue;
        mrb_gp_terminal(f, 2, 900, 720, name);
        fprintf(f, "v = 0\nset title ");
        mrb_gp_title(f, m, "%s", what, 900);
        fprintf(f, " font ',12'\nset size ratio -1\nunset xtics\nunset ytics\nunset border\nunset grid\n"
                   "set xlabel ''\nset ylabel ''\nunset key\n");
        ranges(f, &ba, 0, us);
        fprintf(f, "do for [k = 0:%d] {\n  plot $REST " UV " with lines linewidth 1 linecolor rgb '#b0b0b0', "
                   "\\\n       $A%d index k " UV " with lines linewidth 2 linecolor rgb '#1f4e9c'", FRAMES - 1, k + 1);
        if (ns)
            fprintf(f, ", \\\n       $B%d index k " UV " with lines linewidth 2 linecolor rgb '#c0392b'", k + 1);
        if (ngr)
            fprintf(f, ", \\\n       $GROUND " UV " with points pointtype 9 pointsize 1.4 linecolor rgb '#555555'");
        fprintf(f, "\n}\nset output\n");
    }
    return mrb_out_commit(&o, d);
}

/* The points one drawing of the scene writes (a line each). */
static double drawn_points(const mrb_scene *s)
{
    double n = 0;
    for (int k = 0; k < s->nsolid; k++)
        n += s->solid[k].kind == MRB_SCENE_BOX ? 24 : s->solid[k].kind == MRB_SCENE_CYLINDER ? 2 * (MRB_SCENE_RING + 1) + 12 : 1;
    return n + 2.0 * s->nline;
}

int mrb_draw_model(FILE *f, const mrb_model *m, const mrb_system *sys, const char *dir, int nmodes, mrb_diag *d)
{
    mrb_scene s;
    mrb_scene_build(m, &s);
    double pts = drawn_points(&s);
    /* the modes: how many, and whether they are animated; everything
       checked against --max-output before anything is written */
    int nm = 0, animate = m->nbody <= MRB_ANIMATE_BODIES;
    if (nmodes) {
        long most = mrb_vtk_modes_count(sys, nmodes > 0 ? nmodes : 0);
        if (sys->n > MRB_DENSE_LIMIT && most > sys->n - 2)
            most = sys->n - 2;               /* what the sparse solver can give */
        nm = (int)most;
    }
    int rc = 0;
    if (!mrb_output_fits("mrb draw's figures (draw.gp, modes.gp)", pts * (2 + nm * (1.0 + animate * FRAMES)), 3, d,
                         mrb_noloc) || (nm && !mrb_vtk_fits(m, nm, mrb_noloc, d)))
        rc = -1;
    if (!rc)
        rc = model_script(dir, m, &s, d) ? MRB_EOUTPUT : 0;
    if (!rc)
        rc = mrb_draw(f, dir, "draw.gp", d);
    if (!rc)
        rc = mrb_vtk_model(dir, m, &s, d);
    if (!rc)
        fprintf(f, "  ParaView: %s/model.vtu\n", dir);
    if (rc || !nm) {
        mrb_scene_free(&s);
        return rc;
    }
    mrb_modal r = {0};
    if (mrb_modal_solve(sys, nm, &r, d)) {
        mrb_scene_free(&s);
        return -1;
    }
    nm = nm < r.nmodes ? nm : r.nmodes;
    double *owned;
    const double *phi = mrb_mode_shapes(sys, &r, &owned);
    fprintf(f, "drawing %d mode%s%s\n", nm, nm == 1 ? "" : "s",
            animate ? "" : " (not animated: the model has more than " MRB_STR(MRB_ANIMATE_BODIES)
                           " bodies; modes.pvd plays them in ParaView)");
    rc = modes_script(dir, m, sys, &s, &r, phi, nm, animate, d) ? MRB_EOUTPUT : 0;
    if (!rc)
        rc = mrb_draw(f, dir, "modes.gp", d);
    if (!rc)
        rc = mrb_vtk_modes(dir, "modes", m, &r, phi, nm, d);
    if (!rc)
        fprintf(f, "  ParaView: %s/modes.pvd (each mode's shape as the point data 'displacement')\n", dir);
    free(owned);
    mrb_modal_free(&r);
    mrb_scene_free(&s);
    return rc;
}
