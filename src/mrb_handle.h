/* mrb_handle.h -- the flat API of libmrb, for callers through a
 * foreign-function interface (output/flat.c; Python's ctypes in
 * src/python/mrb, doc/python.md): plain pointers, ints and strings over a
 * handle, and no structure to mirror.  Installed beside mrb.h. */
#ifndef MRB_HANDLE_H
#define MRB_HANDLE_H

#include "mrb.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Plain pointers, ints and strings, and no structure to mirror.  A handle
 * holds a model read and assembled, its messages and the last result of
 * each kind asked of it; every pointer it returns belongs to it and stays
 * valid until the next call for the same kind of result, or until
 * mrb_handle_close.  Nothing is printed: errors and warnings (each
 * "file:line:col: error: ..." with its source line and a caret) gather in
 * mrb_handle_messages, and a call that fails returns -1 (or NULL) after
 * adding its error there. */
typedef struct mrb_handle mrb_handle;
/* Read the model in the file path (text NULL), or the model text named
 * path, with the overrides names[k] = values[k], k < ndefs, each as -D
 * takes it (the value an expression: "600 kN/m"), after those of the
 * parameter file param_file as -P takes it (NULL: none); then assemble it.
 * Returns a handle even when the model has errors (mrb_handle_ok is then
 * 0, the messages say why), NULL only when out of memory. */
MRB_API mrb_handle *mrb_handle_open(const char *path, const char *text, const char *const *names,
                                    const char *const *values, int ndefs, const char *param_file);
MRB_API int mrb_handle_ok(const mrb_handle *h);
MRB_API const char *mrb_handle_messages(const mrb_handle *h);
MRB_API void mrb_handle_close(mrb_handle **h);
/* The model and its system, for a C caller that goes on with the rest of
 * this header (NULL when the model did not read or assemble). */
MRB_API const mrb_model *mrb_handle_model(const mrb_handle *h);
MRB_API const mrb_system *mrb_handle_system(const mrb_handle *h);
/* The coordinates and their labels ("prism.x" ... "prism.gamma"): full 0
 * the solver's, those of M, C, K (with joints or constraints the free
 * ones, sys->n; dofs.txt of mrb matrices), full 1 the bodies' own, six a
 * body (sys->nfull; those of mode shapes, of the rows of T, and
 * body_dofs.txt).  The label is NULL for i out of range. */
MRB_API long mrb_handle_ndof(const mrb_handle *h, int full);
MRB_API const char *mrb_handle_dof(const mrb_handle *h, int full, long i);
/* Matrix which of the system, as mrb matrices writes it: 'M', 'C', 'K'
 * (the solver's coordinates: T' A T of the bodies' matrices with joints),
 * 'L' the loss stiffness sum eta k of the mounts (zero without loss
 * factors), 'T' of u = T q (nfull x n; the identity without joints).  In
 * compressed columns with both triangles, rows sorted in each column:
 * column j holds rowind[colptr[j] .. colptr[j + 1]) with the values val. */
MRB_API int mrb_handle_matrix(mrb_handle *h, char which, long *nrow, long *ncol, const long **colptr,
                              const long **rowind, const double **val);
/* The analyses the model declares, in its order: the kind of analysis i
 * (MRB_AN_*, -1 out of range) and its ordinal among those of its kind
 * (1, 2 ...: its results go to NAME.csv, NAME_2.csv ...). */
MRB_API int mrb_handle_nanalysis(const mrb_handle *h);
MRB_API int mrb_handle_analysis(const mrb_handle *h, int i, int *ordinal);
/* The modes as mrb modal gives them, with the settings of the model's
 * analysis number `analysis` (-1: its first analysis modal, or none):
 * nmodes of them (nmodes <= 0: the analysis's count, all when it gives
 * none), *nrigid at zero frequency; freq in Hz, phi and energy ndof x
 * nout column-major in the bodies' coordinates (mrb_handle_dof full 1):
 * the mass-normalised shapes of modal_shapes.csv and the percent kinetic
 * energy of modal_energy.csv. */
MRB_API int mrb_handle_modes(mrb_handle *h, int analysis, int nmodes, int *nout, int *nrigid, long *ndof,
                             const double **freq, const double **phi, const double **energy);
/* Run the model's analysis number `analysis` of kind MRB_AN_TRANSIENT or
 * MRB_AN_FREQUENCY (-1: its first of that kind) with its own settings,
 * its rows kept instead of written: *nrow rows of *ncol numbers, row-major,
 * what transient.csv or frequency.csv would hold (the first column time in
 * s or frequency in Hz, then the outputs in the units of the analysis's
 * 'units').  mrb_handle_column gives the labels of the CSV's header (NULL
 * out of range), mrb_handle_report what the run prints (peaks and solver
 * statistics).  No file is written. */
MRB_API int mrb_handle_run(mrb_handle *h, int analysis, int kind, long *nrow, int *ncol, const double **data);
MRB_API const char *mrb_handle_column(const mrb_handle *h, int j);
MRB_API const char *mrb_handle_report(const mrb_handle *h);

#ifdef __cplusplus
}
#endif
#endif
