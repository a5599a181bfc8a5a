/* scene.h -- the model as something to draw (internal): the points of
 * every body's solid and of every mount's, link's and joint's ends, each
 * tied to its body, and those points moved by a motion of the bodies
 * (scene.c); the pictures (draw.c) and the ParaView files (vtk.c). */
#ifndef MRB_OUTPUT_SCENE_H
#define MRB_OUTPUT_SCENE_H

#include "mrb.h"

#define MRB_SCENE_RING 24        /* points on each ring of a cylinder */

enum { MRB_SCENE_BOX, MRB_SCENE_CYLINDER, MRB_SCENE_MARK };
enum { MRB_SCENE_MOUNT, MRB_SCENE_LINK, MRB_SCENE_JOINT };

typedef struct mrb_scene_solid {
    int body;
    int kind;                /* MRB_SCENE_BOX: 8 corners, corner (i, j, k) at
                                first + i + 2 j + 4 k; _CYLINDER: two rings of
                                MRB_SCENE_RING, bottom then top; _MARK: the
                                centre of mass */
    int given;               /* a box standing for a body given by its inertia */
    int left;                /* a box whose edges e1, e2, e3 are left-handed */
    long first;
    int nv;
} mrb_scene_solid;

typedef struct mrb_scene_line {  /* an element from end i (a) to end j (b) */
    int kind;                /* MRB_SCENE_MOUNT, _LINK or _JOINT */
    int elem;                /* its index among the model's mounts, links or joints */
    long a, b;
} mrb_scene_line;

typedef struct mrb_scene {
    long np, cap;
    int capsolid, capline;
    double *p;               /* 3 x np: the points at rest, global (m) */
    int *pb;                 /* np: their body, MRB_GROUND for the ground */
    int nsolid, nline;
    mrb_scene_solid *solid;
    mrb_scene_line *line;
    double lo[3], hi[3];     /* the box the points fill */
    double size;             /* its diagonal (1 when it is a point) */
} mrb_scene;

void mrb_scene_build(const mrb_model *m, mrb_scene *s);
void mrb_scene_free(mrb_scene *s);
/* Point i moved by the bodies' motion u (6 per body; NULL: at rest) times
 * scale: small-motion (u + theta x r, rigid 0) or each body turned
 * exactly by its scaled rotation vector, so that a drawn body keeps its
 * shape (rigid 1). */
void mrb_scene_move(const mrb_model *m, const mrb_scene *s, long i, const double *u, double scale, int rigid,
                    double out[3]);
/* The largest small-motion displacement of a point under u. */
double mrb_scene_reach(const mrb_model *m, const mrb_scene *s, const double *u);

/* ParaView files (vtk.c): dir/model.vtu, the model at rest; a series
 * dir/STEM.pvd of dir/STEM_vtk/STEM_NNNNNN.vtu, each step the scene with
 * the point data 'displacement' under u and the field what = value; and
 * the series STEM.pvd of nm modes (shapes phi, 6 per body each).  Each
 * returns 0, or MRB_EOUTPUT (mrb_vtk_modes: or -1, see mrb_vtk_begin). */
int mrb_vtk_model(const char *dir, const mrb_model *m, const mrb_scene *s, mrb_diag *d);
typedef struct mrb_vtk_series mrb_vtk_series;
/* NULL after an error, and *why -1 when the steps would pass
 * --max-output (reported at loc), MRB_EOUTPUT when the folder cannot be
 * made. */
mrb_vtk_series *mrb_vtk_begin(const char *dir, const char *stem, const mrb_model *m, double steps, mrb_loc loc,
                              int *why, mrb_diag *d);
int mrb_vtk_step(mrb_vtk_series *v, double step, const double *u, const char *what, double value, mrb_diag *d);
/* The steps written so far. */
int mrb_vtk_count(const mrb_vtk_series *v);
/* Finish the series and release v (NULL: nothing): how 1, it is whole:
 * STEM_vtk/ and STEM.pvd; 2, interrupted: STEM.partial_vtk/ and
 * STEM.partial.pvd; 0, an error: its steps are removed. */
int mrb_vtk_end(mrb_vtk_series *v, int how, mrb_diag *d);
/* Would steps of model m's series stay within --max-output?  An error at
 * loc when not.  And how many modes a modal analysis of nmodes gives. */
int mrb_vtk_fits(const mrb_model *m, double steps, mrb_loc loc, mrb_diag *d);
long mrb_vtk_modes_count(const mrb_system *sys, int nmodes);
int mrb_vtk_modes(const char *dir, const char *stem, const mrb_model *m, const mrb_modal *r, const double *phi, int nm,
                  mrb_diag *d);

#endif
