/* vtk.c -- the model and its motion for ParaView: VTK XML unstructured
 * grids (.vtu) of the scene (the bodies' solids as hexahedra or closed
 * cylinders, the centres of mass as vertices, the mounts, links and joints
 * as lines from end i to end j) with the point data 'displacement', and a
 * ParaView data collection (.pvd) that makes a series of them: the model
 * (model.vtu), its modes (modes.pvd, one step per mode) and a transient
 * (transient.pvd, one step per output time).  ParaView's Warp By Vector
 * filter on 'displacement' plays the motion.  No model text enters them.
 * A series is written into a temporary folder renamed when it is whole. */
#include "config.h"
#include "mrb.h"
#include "base/util.h"
#include "output/out.h"
#include "output/scene.h"

#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

enum { VTK_VERTEX = 1, VTK_LINE = 3, VTK_POLYGON = 7, VTK_QUAD = 9, VTK_HEXAHEDRON = 12 };
/* what a cell is, in the cell data 'part' (doc/language.md, mrb draw) */
enum { PART_BODY, PART_GIVEN, PART_CENTRE, PART_MOUNT, PART_LINK, PART_JOINT };

typedef struct cells {
    long n, nconn, cap, capconn;
    long *conn, *off;
    unsigned char *type;
    int *part, *index;
} cells;

static void cell(cells *c, int type, int part, int index, const long *pt, int np)
{
    if (c->nconn + np > c->capconn) {
        c->capconn = 2 * (c->nconn + np);
        c->conn = mrb_xrealloc(c->conn, (size_t)c->capconn * sizeof *c->conn);
    }
    if (c->n == c->cap) {
        c->cap = c->cap ? 2 * c->cap : 64;
        c->off = mrb_xrealloc(c->off, (size_t)c->cap * sizeof *c->off);
        c->type = mrb_xrealloc(c->type, (size_t)c->cap);
        c->part = mrb_xrealloc(c->part, (size_t)c->cap * sizeof *c->part);
        c->index = mrb_xrealloc(c->index, (size_t)c->cap * sizeof *c->index);
    }
    memcpy(c->conn + c->nconn, pt, (size_t)np * sizeof *pt);
    c->nconn += np;
    c->off[c->n] = c->nconn;
    c->type[c->n] = (unsigned char)type;
    c->part[c->n] = part;
    c->index[c->n++] = index;
}

static void build_cells(const mrb_scene *s, cells *c)
{
    memset(c, 0, sizeof *c);
    /* corner (i, j, k) -> VTK's order, which wants the first face turning
       about the third edge; a left-handed box takes its first two edges
       the other way round */
    static const int hex[2][8] = {{0, 1, 3, 2, 4, 5, 7, 6}, {0, 2, 3, 1, 4, 6, 7, 5}};
    for (int k = 0; k < s->nsolid; k++) {
        const mrb_scene_solid *so = &s->solid[k];
        long pt[MRB_SCENE_RING];
        int part = so->kind == MRB_SCENE_MARK ? PART_CENTRE : so->given ? PART_GIVEN : PART_BODY;
        if (so->kind == MRB_SCENE_BOX) {
            for (int i = 0; i < 8; i++)
                pt[i] = so->first + hex[so->left][i];
            cell(c, VTK_HEXAHEDRON, part, so->body, pt, 8);
        } else if (so->kind == MRB_SCENE_MARK)
            cell(c, VTK_VERTEX, part, so->body, &so->first, 1);
        else {
            int r = MRB_SCENE_RING;
            for (int ring = 0; ring < 2; ring++) {
                for (int i = 0; i < r; i++)     /* the bottom turned to face outwards */
                    pt[i] = so->first + ring * r + (ring ? i : r - 1 - i);
                cell(c, VTK_POLYGON, part, so->body, pt, r);
            }
            for (int i = 0; i < r; i++) {
                long q[4] = {so->first + i, so->first + (i + 1) % r, so->first + r + (i + 1) % r, so->first + r + i};
                cell(c, VTK_QUAD, part, so->body, q, 4);
            }
        }
    }
    for (int k = 0; k < s->nline; k++) {
        const mrb_scene_line *ln = &s->line[k];
        long pt[2] = {ln->a, ln->b};
        cell(c, VTK_LINE, ln->kind == MRB_SCENE_MOUNT ? PART_MOUNT : ln->kind == MRB_SCENE_LINK ? PART_LINK : PART_JOINT,
             ln->elem, pt, 2);
    }
}

static void free_cells(cells *c)
{
    free(c->conn);
    free(c->off);
    free(c->type);
    free(c->part);
    free(c->index);
}

/* path: the scene with the displacement of its points under u (NULL:
 * none), and a field 'what' = value when what is not NULL. */
static int write_vtu(const char *path, const mrb_model *m, const mrb_scene *s, const cells *c, const double *u,
                     const char *what, double value, mrb_diag *d)
{
    mrb_out o;
    if (mrb_out_open(&o, path, d))
        return -1;
    FILE *f = o.f;
    fprintf(f, "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" "
               "byte_order=\"LittleEndian\">\n<UnstructuredGrid>\n");
    if (what)
        fprintf(f, "<FieldData>\n<DataArray type=\"Float64\" Name=\"%s\" NumberOfTuples=\"1\" format=\"ascii\">"
                   "%.12g</DataArray>\n</FieldData>\n", what, value);
    fprintf(f, "<Piece NumberOfPoints=\"%ld\" NumberOfCells=\"%ld\">\n<PointData Vectors=\"displacement\">\n"
               "<DataArray type=\"Float64\" Name=\"displacement\" NumberOfComponents=\"3\" format=\"ascii\">\n",
            s->np, c->n);
    for (long i = 0; i < s->np; i++) {
        double x[3] = {0, 0, 0};
        if (u) {
            mrb_scene_move(m, s, i, u, 1, 0, x);
            for (int j = 0; j < 3; j++)
                x[j] -= s->p[3 * i + j];
        }
        fprintf(f, "%.10g %.10g %.10g\n", mrb_nz(x[0]), mrb_nz(x[1]), mrb_nz(x[2]));
    }
    fprintf(f, "</DataArray>\n<DataArray type=\"Int32\" Name=\"body\" format=\"ascii\">\n");
    for (long i = 0; i < s->np; i++)
        fprintf(f, "%d\n", s->pb[i] == MRB_GROUND ? 0 : s->pb[i] + 1);
    fprintf(f, "</DataArray>\n</PointData>\n<CellData Scalars=\"part\">\n"
               "<DataArray type=\"Int32\" Name=\"part\" format=\"ascii\">\n");
    for (long i = 0; i < c->n; i++)
        fprintf(f, "%d\n", c->part[i]);
    fprintf(f, "</DataArray>\n<DataArray type=\"Int32\" Name=\"index\" format=\"ascii\">\n");
    for (long i = 0; i < c->n; i++)
        fprintf(f, "%d\n", c->index[i] + 1);
    fprintf(f, "</DataArray>\n</CellData>\n<Points>\n"
               "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n");
    for (long i = 0; i < s->np; i++)
        fprintf(f, "%.10g %.10g %.10g\n", mrb_nz(s->p[3 * i]), mrb_nz(s->p[3 * i + 1]), mrb_nz(s->p[3 * i + 2]));
    fprintf(f, "</DataArray>\n</Points>\n<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
    for (long i = 0; i < c->nconn; i++)
        fprintf(f, "%ld%c", c->conn[i], i % 8 == 7 ? '\n' : ' ');
    fprintf(f, "\n</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
    for (long i = 0; i < c->n; i++)
        fprintf(f, "%ld\n", c->off[i]);
    fprintf(f, "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n");
    for (long i = 0; i < c->n; i++)
        fprintf(f, "%d\n", c->type[i]);
    fprintf(f, "</DataArray>\n</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n");
    return mrb_out_commit(&o, d);
}

int mrb_vtk_model(const char *dir, const mrb_model *m, const mrb_scene *s, mrb_diag *d)
{
    cells c;
    build_cells(s, &c);
    char *path = mrb_path_join(dir, "model.vtu");
    int rc = write_vtu(path, m, s, &c, NULL, NULL, 0, d);
    free(path);
    free_cells(&c);
    return rc ? MRB_EOUTPUT : 0;
}

/* A series: its steps written into dir/STEM_vtk.tmp.PID as
 * STEM_NNNNNN.vtu, the folder renamed to STEM_vtk (or, interrupted, to
 * STEM.partial_vtk) when the series is whole, then STEM.pvd (or
 * STEM.partial.pvd) listing them.  An earlier series of the same name
 * stays as it was until then. */
struct mrb_vtk_series {
    char *dir, *tmp, *stem;
    cells c;
    const mrb_model *m;
    mrb_scene s;
    int n, cap;
    double *t;
};

/* Remove the series folder path of an earlier run: its .vtu files and
 * temporary files, then the folder.  0, or -1 when something else is in
 * it (then it stays). */
static int remove_series(const char *path)
{
    DIR *dp = opendir(path);
    if (!dp)
        return errno == ENOENT ? 0 : -1;
    struct dirent *e;
    while ((e = readdir(dp))) {
        size_t l = strlen(e->d_name);
        if ((l > 4 && !strcmp(e->d_name + l - 4, ".vtu")) || strstr(e->d_name, ".tmp.")) {
            char *f = mrb_path_join(path, e->d_name);
            struct stat st;
            if (lstat(f, &st) == 0 && S_ISREG(st.st_mode))
                unlink(f);
            free(f);
        }
    }
    closedir(dp);
    return rmdir(path) ? -1 : 0;
}

int mrb_vtk_fits(const mrb_model *m, double steps, mrb_loc loc, mrb_diag *d)
{
    /* each step: every point with its displacement and body (7 numbers),
       every cell with its connectivity, offset, type, part and index */
    double np = 0;
    for (int b = 0; b < m->nbody; b++)
        np += 8.0 * (m->body[b].npart > 1 ? m->body[b].npart : 1) + 1;
    np += 2.0 * (m->nmount + m->nlink + m->njoint);
    double per = 7 * np + 12.0 * m->nbody + 6.0 * (m->nmount + m->nlink + m->njoint);
    return mrb_output_fits("the ParaView series ('output vtk', 'mrb draw --modes')", steps,
                           per < 2e9 ? (int)per : 2000000000, d, loc);
}

long mrb_vtk_modes_count(const mrb_system *sys, int nmodes)
{
    if (nmodes > 0)
        return nmodes < sys->n ? nmodes : sys->n;
    return sys->n <= MRB_DENSE_LIMIT ? sys->n : MRB_LANCZOS_MODES;
}

mrb_vtk_series *mrb_vtk_begin(const char *dir, const char *stem, const mrb_model *m, double steps, mrb_loc loc,
                              int *why, mrb_diag *d)
{
    *why = 0;
    if (!mrb_vtk_fits(m, steps, loc, d)) {
        *why = -1;
        return NULL;
    }
    mrb_vtk_series *v = mrb_xcalloc(1, sizeof *v);
    v->dir = mrb_xstrdup(dir);
    v->stem = mrb_xstrdup(stem);
    size_t len = strlen(stem) + 48;
    char *sub = mrb_xmalloc(len);
    snprintf(sub, len, "%s_vtk.tmp.%ld", stem, (long)getpid());
    v->tmp = mrb_path_join(dir, sub);
    free(sub);
    v->m = m;
    if (remove_series(v->tmp) || mrb_mkdir_p(v->tmp, d)) {
        if (!mrb_diag_errors(d))
            mrb_error(d, mrb_noloc, "cannot make the folder '%s': %s", v->tmp, strerror(errno));
        *why = MRB_EOUTPUT;
        mrb_vtk_end(v, 0, d);
        return NULL;
    }
    mrb_scene_build(m, &v->s);
    build_cells(&v->s, &v->c);
    return v;
}

int mrb_vtk_step(mrb_vtk_series *v, double t, const double *u, const char *what, double value, mrb_diag *d)
{
    char name[96];
    snprintf(name, sizeof name, "%s_%06d.vtu", v->stem, v->n);
    char *path = mrb_path_join(v->tmp, name);
    int rc = write_vtu(path, v->m, &v->s, &v->c, u, what, value, d);
    free(path);
    if (rc)
        return MRB_EOUTPUT;
    if (v->n == v->cap) {
        v->cap = v->cap ? 2 * v->cap : 64;
        v->t = mrb_xrealloc(v->t, (size_t)v->cap * sizeof *v->t);
    }
    v->t[v->n++] = t;
    return 0;
}

int mrb_vtk_count(const mrb_vtk_series *v)
{
    return v->n;
}

int mrb_vtk_end(mrb_vtk_series *v, int how, mrb_diag *d)
{
    if (!v)
        return 0;
    int rc = 0;
    if (how) {
        size_t len = strlen(v->stem) + 24;
        char *sub = mrb_xmalloc(len), *pvd = mrb_xmalloc(len);
        snprintf(sub, len, "%s%s_vtk", v->stem, how == 2 ? ".partial" : "");
        snprintf(pvd, len, "%s%s.pvd", v->stem, how == 2 ? ".partial" : "");
        char *final = mrb_path_join(v->dir, sub);
        if (remove_series(final) || rename(v->tmp, final)) {
            mrb_error(d, mrb_noloc, "cannot replace the ParaView series '%s' (it holds files of its own, or: %s); "
                      "the new one is in '%s'", final, strerror(errno), v->tmp);
            rc = -1;
        }
        free(final);
        mrb_out o;
        if (!rc && !(rc = mrb_out_open_in(&o, v->dir, pvd, d))) {
            fprintf(o.f, "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" "
                         "byte_order=\"LittleEndian\">\n<Collection>\n");
            for (int i = 0; i < v->n; i++)
                fprintf(o.f, "<DataSet timestep=\"%.12g\" group=\"\" part=\"0\" file=\"%s/%s_%06d.vtu\"/>\n",
                        v->t[i], sub, v->stem, i);
            fprintf(o.f, "</Collection>\n</VTKFile>\n");
            rc = mrb_out_commit(&o, d);
        }
        free(sub);
        free(pvd);
    } else
        remove_series(v->tmp);
    free_cells(&v->c);
    mrb_scene_free(&v->s);
    free(v->t);
    free(v->dir);
    free(v->tmp);
    free(v->stem);
    free(v);
    return rc ? MRB_EOUTPUT : 0;
}

int mrb_vtk_modes(const char *dir, const char *stem, const mrb_model *m, const mrb_modal *r, const double *phi, int nm,
                  mrb_diag *d)
{
    int why;
    mrb_vtk_series *v = mrb_vtk_begin(dir, stem, m, nm, mrb_noloc, &why, d);
    if (!v)
        return why;
    long nf = 6L * m->nbody;
    int rc = 0;
    /* each mode a step numbered from 1; its frequency as field data */
    for (int k = 0; k < nm && !rc; k++)
        rc = mrb_vtk_step(v, k + 1, phi + (size_t)k * (size_t)nf, "frequency", r->freq[k], d);
    return mrb_vtk_end(v, !rc, d) || rc ? MRB_EOUTPUT : 0;
}
