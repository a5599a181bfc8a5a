/* sundials_compat.h -- the names of SUNDIALS 7 (Debian 13) on SUNDIALS 6
 * (Debian 12), for what the two spell differently.  SUNDIALS 6 already has
 * sunrealtype; its error handler is set per solver (IDASetErrHandlerFn), 7's
 * on the SUNContext (see transient.c). */
#ifndef MRB_SUNDIALS_COMPAT_H
#define MRB_SUNDIALS_COMPAT_H

#include <sundials/sundials_config.h>
#include <sundials/sundials_linearsolver.h>

#if SUNDIALS_VERSION_MAJOR < 7
#define SUN_COMM_NULL NULL                         /* SUNContext_Create took a void * */
#define SUN_SUCCESS SUNLS_SUCCESS                  /* a linear solver's success */
#define SUN_ERR_EXT_FAIL SUNLS_PACKAGE_FAIL_UNREC  /* its package failed, unrecoverably */
#endif

#endif
