/* nvector.h -- serial N_Vectors with mrb's own operations (internal): the
 * vectors of SUNDIALS' serial module, whose operations (Debian builds
 * SUNDIALS without optimisation and without the fused ones) are replaced by
 * implementations compiled with mrb's flags, fused ones included
 * (nvector.c).  Clones inherit them. */
#ifndef MRB_SOLVE_NVECTOR_H
#define MRB_SOLVE_NVECTOR_H

#include <nvector/nvector_serial.h>

/* A serial vector of n values with mrb's operations; NULL out of memory. */
N_Vector mrb_nvector_new(long n, SUNContext ctx);

/* Install mrb's operations on v, a serial vector. */
void mrb_nvector_ops(N_Vector v);

#endif
