/* out.h -- what the writers of src/output/ share (internal): result files
 * written to a temporary name and renamed, CSV fields, result names, the
 * column selection of streamed results, and gnuplot. */
#ifndef MRB_OUTPUT_OUT_H
#define MRB_OUTPUT_OUT_H

#include "mrb.h"

typedef struct mrb_out {
    FILE *f;
    char *path, *tmp;
} mrb_out;

/* Write to a temporary file beside path; commit renames it into place. */
int mrb_out_open(mrb_out *o, const char *path, mrb_diag *d);

/* Write s as one CSV field: quoted when it holds a comma (c[3,4].x). */
void mrb_csv_field(FILE *f, const char *s);

/* The same for dir/name. */
int mrb_out_open_in(mrb_out *o, const char *dir, const char *name, mrb_diag *d);

int mrb_out_commit(mrb_out *o, mrb_diag *d);

void mrb_out_abort(mrb_out *o);

/* Write dir/script for the modal figure; 1 when the model is too large
 * for a readable heat map (nothing written), -1 on error. */
int mrb_plot_modal(const char *dir, const char *script, const mrb_model *m, const mrb_modal *r, mrb_diag *d);

/* Draw the figures of dir/script (or, with mrb_plot off, say how) and
 * report it on f; a missing gnuplot is a warning. */
void mrb_draw(FILE *f, const char *dir, const char *script, mrb_diag *d);

/* Run gnuplot on script in dir (no shell).  0 ok, -1 not installed or failed. */
int mrb_gnuplot(const char *dir, const char *script, mrb_diag *d);

/* dir/base.ext, or dir/base_N.ext for the N-th analysis of its kind (a may
 * be NULL); malloc'd. */
char *mrb_result_path(const char *dir, const char *base, const mrb_analysis *a, const char *ext);
/* The same without the folder. */
char *mrb_result_name(const char *base, const mrb_analysis *a, const char *ext);
/* dir/name, malloc'd. */
char *mrb_path_join(const char *dir, const char *name);
/* x, with -0 written as 0. */
static inline double mrb_nz(double x) { return x == 0 ? 0 : x; }

/* The bodies whose name matches the patterns; without patterns, all of a
 * model of up to MRB_OUTPUT_BODIES bodies and none of a larger one. */
int *mrb_select_bodies(const mrb_model *m, const char *patterns, int *n);
/* Say which bodies' histories are written, when not all. */
void mrb_say_selection(FILE *f, const mrb_model *m, const mrb_analysis *a, int n);

/* A column label of a streamed result. */
typedef struct mrb_column {
    char label[400];
} mrb_column;
/* Open path and write the header line: first, then the labels. */
int mrb_open_csv(mrb_out *o, const char *path, const char *first, const mrb_column *col, int ncol, mrb_diag *d);

/* The figure scripts (plot.c). */
int mrb_plot_transient(const char *dir, const char *csv, const char *script, const mrb_model *m,
                       const int *bodies, int nbodies, const int *col, mrb_diag *d);
int mrb_plot_frequency(const char *dir, const char *csv, const char *script, const mrb_model *m,
                       const int *bodies, int nbodies, const mrb_analysis *a, const double *peak, int tcol,
                       mrb_diag *d);

#endif
