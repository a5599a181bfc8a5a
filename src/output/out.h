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

/* Write s as one CSV field: quoted when it holds a comma (c[3,4].x), and
 * inert in a spreadsheet (a field that would start a formula starts with '). */
void mrb_csv_field(FILE *f, const char *s);
/* ",x" with x as "%.*g" writes it (mrb_fmt_g: the same text, faster). */
void mrb_csv_g(FILE *f, double x, int prec);
/* The same for x[0 .. n-1]. */
void mrb_csv_gs(FILE *f, const double *x, int n, int prec);
/* Rows 0 .. n-1 of a table, each written by row(out, i, user) to the
 * stream it is given, to f in order.  A long table's rows are formatted
 * in chunks on MRB_THREADS threads (mrb_threads), each into memory, so row
 * must only read what it shares.  0, or -1 out of memory (reported by the
 * caller). */
int mrb_csv_rows(FILE *f, long n, void (*row)(FILE *out, long i, void *user), void *user);
/* The rows of mrb_csv_rows into the open o, then o committed: 0, or -1
 * with o aborted and the failure reported.  Memory refused while the rows
 * are formatted ends the run as any other (mrb_oom: status 5, the
 * temporary files removed). */
int mrb_out_rows(mrb_out *o, long n, void (*row)(FILE *out, long i, void *user), void *user, mrb_diag *d);
/* A row for mrb_csv_rows of one body's numbers: body b's name, then
 * x[per b .. per b + per - 1] as "%.*g" with digits (static.csv, the
 * transient's peaks). */
typedef struct mrb_body_rows {
    const mrb_model *m;
    const double *x;
    int per, digits;
} mrb_body_rows;
void mrb_body_row(FILE *f, long b, void *user);

/* The same for dir/name. */
int mrb_out_open_in(mrb_out *o, const char *dir, const char *name, mrb_diag *d);

int mrb_out_commit(mrb_out *o, mrb_diag *d);

void mrb_out_abort(mrb_out *o);

/* Write dir/script for the modal figure; 1 when the model is too large
 * for a readable heat map (nothing written), -1 on error. */
int mrb_plot_modal(const char *dir, const char *script, const mrb_model *m, const mrb_modal *r, mrb_diag *d);

/* Write dir/script for the convergence of analysis optimize from csv
 * (optimize_history.csv); 0, or -1 on error. */
int mrb_plot_optimize(const char *dir, const char *csv, const char *script, const mrb_model *m, int nvar,
                      mrb_diag *d);

/* The coordinate that holds the largest share of mode k's kinetic energy:
 * its label (into lab) and that share (percent). */
const char *mrb_mode_dominant(const mrb_model *m, const mrb_system *sys, const mrb_modal *r, int k, double *share,
                              char *lab, size_t len);
/* The same coordinate as an index of the bodies' coordinates. */
long mrb_mode_dominant_dof(const mrb_system *sys, const mrb_modal *r, int k, double *share);
/* The modes' shapes in the bodies' coordinates (sys->nfull each): r's own,
 * or expanded from the solver's into *owned (NULL otherwise), which the
 * caller frees. */
const double *mrb_mode_shapes(const mrb_system *sys, const mrb_modal *r, double **owned);

/* Draw the figures of dir/script (or, with mrb_plot off, say how) and
 * report it on f; a missing or failing gnuplot is a warning (0).
 * MRB_EOUTPUT when a figure could not be written, -1 when interrupted. */
int mrb_draw(FILE *f, const char *dir, const char *script, mrb_diag *d);

/* After a script was written (written: 0, 1 nothing to draw, -1 it could
 * not be): draw it.  The run status: 0, MRB_EOUTPUT or -1 (interrupted). */
int mrb_draw_script(FILE *f, const char *dir, const char *script, int written, mrb_diag *d);

/* Run gnuplot on script in dir (no shell), drawing into temporary names
 * renamed when every figure is complete.  0 ok, -1 gnuplot missing or
 * failed (a warning), -2 a figure incomplete, -3 interrupted (errors). */
int mrb_gnuplot(const char *dir, const char *script, mrb_diag *d);

/* dir/base.ext, or dir/base_N.ext for the N-th analysis of its kind (a may
 * be NULL); malloc'd. */
char *mrb_result_path(const char *dir, const char *base, const mrb_analysis *a, const char *ext);
/* The same without the folder. */
char *mrb_result_name(const char *base, const mrb_analysis *a, const char *ext);
/* dir/name, malloc'd. */
char *mrb_path_join(const char *dir, const char *name);
/* Point a script at figure NAME.png (fmt 0), NAME.svg (1) or the animated
 * NAME.gif (2), w x h pixels, drawn under mrb_gnuplot's temporary suffix. */
void mrb_gp_terminal(FILE *f, int fmt, int w, int h, const char *name);
/* A page or plot title on a figure w pixels wide, inert: "TITLE: what"
 * (what = fmt with name) on one line when it fits, else the title wrapped
 * by words above what the figure shows.  Returns its lines. */
int mrb_gp_title(FILE *f, const mrb_model *m, const char *fmt, const char *name, int w);
/* Write s as a gnuplot string literal that runs nothing: single-quoted,
 * ' doubled, control characters as blanks. */
void mrb_gp_string(FILE *f, const char *s);
/* x, with -0 written as 0. */
static inline double mrb_nz(double x) { return x == 0 ? 0 : x; }

/* The bodies whose name matches the patterns; without patterns, all of a
 * model of up to MRB_OUTPUT_BODIES bodies and none of a larger one. */
int *mrb_select_bodies(const mrb_model *m, const char *patterns, int *n);
/* Say which bodies' histories are written, when not all. */
void mrb_say_selection(FILE *f, const mrb_model *m, const mrb_analysis *a, int n);
/* The mounts' travel: the first time a mount deflects beyond it along an
 * axis (mrb_travel_check per output), and a warning that names it. */
typedef struct mrb_travel {
    int mount, axis, count;  /* the first; how many mounts went beyond */
    double t, defl;
    unsigned char *beyond;   /* per mount */
    int harmonic;            /* set by the caller: t is a frequency, defl an amplitude */
    double *peak;            /* 6 per mount: the largest |d| along P, Q, R and its t */
    int listed, nwith, *with; /* the mounts that declare a travel, found at the first check */
} mrb_travel;
/* At t (s, or Hz when harmonic) with the bodies at q (and qi, the
 * imaginary part of a harmonic motion, or NULL). */
void mrb_travel_check(mrb_travel *tr, const mrb_model *m, double t, const double *q, const double *qi);
void mrb_travel_warn(mrb_travel *tr, const mrb_model *m, const char *what, mrb_loc loc, mrb_diag *d);
/* The rattle-space table of the mounts that declare a travel: each axis's
 * largest deflection, the travel, the share used, and when. */
void mrb_travel_report(FILE *f, const mrb_travel *tr, const mrb_model *m);
/* Warn that what (an analysis other than the frequency response) takes
 * the mounts' tables of frequency at their reference frequencies. */
void mrb_warn_tables(const mrb_model *m, const char *what, mrb_loc loc, mrb_diag *d);

/* Warn that what (a static or transient analysis) leaves out the
 * unbalances that have no speed. */
void mrb_warn_unbalance(const mrb_model *m, const char *what, mrb_loc loc, mrb_diag *d);

/* A column of a streamed result: its label, and the significant digits
 * its CSV field is written with (0: 10). */
typedef struct mrb_column {
    char label[400];
    int digits;
} mrb_column;
/* Open path and write the header line: first, then the labels. */
int mrb_open_csv(mrb_out *o, const char *path, const char *first, const mrb_column *col, int ncol, mrb_diag *d);

/* A streamed result kept in memory instead of its CSV file (the flat API,
 * flat.c): ncol labels, the first the row coordinate ("time [s]", "f [Hz]"),
 * and nrow rows of ncol numbers, row-major, the values the CSV would hold. */
typedef struct mrb_table {
    int ncol;
    char **label;
    long nrow, cap;
    double *v;
} mrb_table;
void mrb_table_free(mrb_table *t);

/* Why a streamed result (transient, frequency) stopped: a write that failed
 * (its errno) or a value that is not finite (1 + its column, and where). */
typedef struct mrb_stream_err {
    int werr;
    int bad;
    double at;
} mrb_stream_err;
/* A streamed result's rows go to its CSV file o or, when tab is not NULL,
 * into the table tab (o is then left closed).  Open: the header (first,
 * then the labels of col). */
int mrb_stream_open(mrb_out *o, mrb_table *tab, const char *path, const char *first, const mrb_column *col, int ncol,
                    mrb_diag *d);
/* One row: at, then row[0..n) in the digits of col.  -1 (and recorded in e)
 * when the file has an error or a value is not finite, else 0. */
int mrb_stream_put(mrb_out *o, mrb_table *tab, mrb_stream_err *e, double at, const double *row, const mrb_column *col,
                   int n);
/* The rows are complete: the file renamed into place (a table: nothing to do). */
int mrb_stream_commit(mrb_out *o, mrb_table *tab, mrb_diag *d);
/* The solver stopped on a row: abort the file and say why.  what names the
 * analysis, unit the row coordinate ("s", "Hz").  Returns the run status. */
int mrb_stream_fail(mrb_out *o, const char *path, const mrb_stream_err *e, const char *what, const char *unit,
                    const mrb_column *col, mrb_diag *d);
/* Interrupted: keep the rows so far as BASE.partial.csv beside the complete
 * results (a table keeps them itself), and say so.  Returns the run status. */
int mrb_stream_partial(mrb_out *o, const char *dir, const char *base, const mrb_analysis *a, const char *at,
                       mrb_diag *d);

/* Would rows x (cols + 1) numbers stay within --max-output?  An error at
 * loc when not, said before anything is computed. */
int mrb_output_fits(const char *what, double rows, int cols, mrb_diag *d, mrb_loc loc);

/* The figure scripts (plot.c). */
/* What a transient's figures draw, as columns of its CSV counted from 1
 * the way gnuplot counts them (0: not written). */
typedef struct mrb_tplot {
    int nbody;                 /* the bodies drawn, a figure each */
    const int *body;           /* their indices in the model */
    const int *col[3];         /* per body, the column of its x, its x', its x'' */
    int npoint;                /* the output points, drawn on one figure */
    const char *const *pname;
    const int *pcol[2];        /* per point, the column of its x and of its x'' */
    int nmount;                /* the mounts whose forces are written, on one figure */
    const char *const *mname;
    const int *mcol, *mncomp;  /* per mount, its first column and its number of components */
    const double *peak;        /* per column k (counted from 1 with the time) at k - 2, its
                                  largest |value| in the file's units; NULL: not known */
} mrb_tplot;
int mrb_plot_transient(const char *dir, const char *csv, const char *script, const mrb_model *m,
                       const mrb_analysis *a, const mrb_tplot *t, mrb_diag *d);
/* What a frequency response's figures draw: its outputs counted in the
 * order of the CSV, each w columns (amplitude, phase, and with 'output
 * complex' the real and imaginary parts), the first output's amplitude in
 * column 2; -1: not written. */
typedef struct mrb_fplot {
    int w;
    int nbody;                 /* the bodies drawn, a figure each */
    const int *body;
    const int *out[3];         /* per body, the output of its x, its x', its x'' */
    int npoint;                /* the output points, on one figure */
    const char *const *pname;
    const int *pout[2];        /* per point, the output of its x and of its x'' */
    int nmount;                /* the mounts and links whose forces are written, on one figure */
    const char *const *mname;
    const int *mout, *mncomp;  /* per element, its first force and its number of force components */
    const double *peak;        /* per output, its largest amplitude: 0 draws nothing */
    int tcol;                  /* the column of the first transmissibility, 0 none */
} mrb_fplot;
int mrb_plot_frequency(const char *dir, const char *csv, const char *script, const mrb_model *m,
                       const mrb_analysis *a, const mrb_fplot *t, mrb_diag *d);

/* Element e of mrb_element_total's numbering in a harmonic response
 * X = Xr + i Xi at hz, when it is one of the nelem elements elem (*sel set)
 * or joins a body to ground: its force F and moment Mo on its second end in
 * its axes, that force in global axes fg, and the force it passes to the
 * ground added to g (real, then imaginary parts).  Returns its type, or
 * NULL (nothing computed) when it is neither. */
const struct mrb_element_ops *mrb_harmonic_element(const mrb_model *m, int e, const int *elem, int nelem, double hz,
                                                   const double *Xr, const double *Xi, int *sel, int *i,
                                                   double F[2][3], double Mo[2][3], double fg[2][3], double g[2][3]);

/* The shock response spectra's figure from csv (srs.csv): the maximax
 * spectrum of each of the nsig signals labelled label (kind 0: the base
 * input) with its peak, in gn, and the fragility curve of a. */
int mrb_plot_srs(const char *dir, const char *csv, const char *script, const mrb_model *m, const mrb_analysis *a,
                 int nsig, const char *const *label, const int *kind, const double *peak, double q, mrb_diag *d);

/* The labelled outputs of the random and spectrum results: a new one of
 * kind k, labelled name + what, in unit u (not copied), its mount and axis
 * -1; and their release. */
void mrb_outcol_add(int *ncol, char ***label, const char ***unit, int **kind, int **mount, int **axis, int k,
                    const char *name, const char *what, const char *u);
void mrb_outcol_free(int ncol, char **label, const char **unit, int *kind, int *mount, int *axis);

/* dir/file, a MATLAB level 5 .mat file (libmatio) under a temporary name
 * renamed when it reads back complete: the sparse matrices mats named
 * names, and the labels lab as cell arrays of strings named lnames. */
struct cholmod_sparse_struct;
int mrb_write_mat(const char *dir, const char *file, const char *header, int nmat, const char *const *names,
                  struct cholmod_sparse_struct *const *mats, int nlab, const char *const *lnames,
                  const mrb_labels *lab, mrb_diag *d);

/* summary.json (summary.c): opened by 'mrb run' with the model's part;
 * while it is open each analysis adds an object (mrb_summary_analysis,
 * NULL when none is open) and rows of numbers to its lists; closing adds
 * the run's warnings and writes dir/summary.json.  Close returns the run
 * status (0 or MRB_EOUTPUT). */
void *mrb_summary_analysis(const char *kind, const mrb_analysis *a);
void mrb_summary_row(void *analysis, const char *list, const char *label, const char *unit, int n,
                     const char *const *key, const double *val);

/* The standard gravity, the unit gn (m/s^2): accelerations shown in gn. */
#define MRB_GN 9.80665

/* Run an analysis's writer on the model as the analysis sees it: its load
 * case (mrb_model_case).  tab (NULL: none) takes the rows of a streamed
 * result instead of its CSV file. */
typedef int (*mrb_run_fn)(FILE *f, const mrb_model *m, const mrb_system *sys, const mrb_analysis *a,
                          const char *dir, mrb_table *tab, mrb_diag *d);
int mrb_run_case(mrb_run_fn run, FILE *f, const mrb_model *m, const mrb_system *sys, const mrb_analysis *a,
                 const char *dir, mrb_table *tab, mrb_diag *d);
/* The transient and the frequency response with their rows into tab, no
 * file written (dir NULL); the tables of the run go to f as with the files. */
int mrb_transient_table(FILE *f, const mrb_model *m, const mrb_system *sys, const mrb_analysis *a, mrb_table *tab,
                        mrb_diag *d);
int mrb_frequency_table(FILE *f, const mrb_model *m, const mrb_system *sys, const mrb_analysis *a, mrb_table *tab,
                        mrb_diag *d);

/* study.gp: the spread of the first families' frequencies (columns 2 f of
 * rows, nc each) over the ncase cases, and against the factor of param[0]
 * when factors; titled by the model's title (or file); drawn, and reported
 * on out. */
int mrb_plot_study(FILE *out, const char *dir, const char *model, const char *mtitle, int np,
                   const char *const *param, int factors, int nc, const char *const *col, int nfam, const double *rows, const int *status, int ncase,
                   mrb_diag *d);

/* The random analysis' figure from csv: its inputs, then ncol outputs
 * with their labels, of kind MRB_RO_*, with their RMS and
 * largest PSD. */
int mrb_plot_random(const char *dir, const char *csv, const char *script, const mrb_model *m, const mrb_analysis *a,
                    int ncol, const char *const *label, const int *kind, const double *rms, const double *peak,
                    mrb_diag *d);

#endif
