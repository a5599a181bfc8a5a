dnl configure.ac -- autoconf input for mrb, rigid bodies on resilient mounts
AC_PREREQ([2.69])
AC_INIT([mrb], [0.3.0], [], [mrb])
AC_CONFIG_SRCDIR([src/mrb.h])
AC_CONFIG_AUX_DIR([build-aux])
AC_CONFIG_MACRO_DIR([m4])
AM_INIT_AUTOMAKE([foreign subdir-objects -Wall -Werror parallel-tests color-tests])
AM_SILENT_RULES([yes])
dnl Optimised at -O3 unless CFLAGS are given: the parse and the assembly of
dnl large models (bench/loops.sh) run 6 to 7 % faster than at autoconf's
dnl -O2, and since -O3 reorders no floating-point arithmetic (that needs
dnl -ffast-math, which mrb never uses) the numbers are the same.
: ${CFLAGS="-g -O3"}
AC_PROG_CC
AM_PROG_AR
LT_INIT([disable-static])
PKG_PROG_PKG_CONFIG

dnl ---- the library exports only its stable API (MRB_API in src/mrb.h) -------
MRB_VISIBILITY=""
saved_CFLAGS=$CFLAGS
CFLAGS="$CFLAGS -fvisibility=hidden -Werror"
AC_MSG_CHECKING([whether $CC accepts -fvisibility=hidden])
AC_COMPILE_IFELSE([AC_LANG_PROGRAM([[__attribute__((visibility("default"))) int f(void);]], [[]])],
  [MRB_VISIBILITY="-fvisibility=hidden -DMRB_BUILDING"; AC_MSG_RESULT([yes])], [AC_MSG_RESULT([no])])
CFLAGS=$saved_CFLAGS
AC_SUBST([MRB_VISIBILITY])

dnl ---- the language tools -------------------------------------------------
AC_PROG_LEX([noyywrap])
AS_IF([test "x$LEX" = "x:" || test "x$LEX" = "x"],
      [AC_MSG_ERROR([flex not found: install the Debian package 'flex'])])
AC_PROG_YACC
AS_CASE([$YACC], [*bison*], [],
        [AC_MSG_ERROR([bison not found: install the Debian package 'bison'])])

dnl ---- sanitizers ---------------------------------------------------------
AC_ARG_ENABLE([asan], [AS_HELP_STRING([--enable-asan], [build with AddressSanitizer])])
AC_ARG_ENABLE([ubsan], [AS_HELP_STRING([--enable-ubsan], [build with UndefinedBehaviorSanitizer])])
AS_IF([test "x$enable_asan" = "xyes"],
      [CFLAGS="$CFLAGS -fsanitize=address -fno-omit-frame-pointer"; LDFLAGS="$LDFLAGS -fsanitize=address"])
AS_IF([test "x$enable_ubsan" = "xyes"],
      [CFLAGS="$CFLAGS -fsanitize=undefined -fno-sanitize-recover=undefined"; LDFLAGS="$LDFLAGS -fsanitize=undefined"])

dnl ---- POSIX threads: the assembly sums its blocks on several (MRB_THREADS) ----
AC_CHECK_HEADERS([pthread.h], [], [AC_MSG_ERROR([pthread.h missing: install the Debian package 'libc6-dev'])])
AC_SEARCH_LIBS([pthread_create], [pthread], [],
  [AC_MSG_ERROR([POSIX threads not found: install the Debian package 'libc6-dev'])])

dnl ---- SuiteSparse: Debian keeps its headers in /usr/include/suitesparse ----
AC_ARG_WITH([suitesparse-include],
  [AS_HELP_STRING([--with-suitesparse-include=DIR], [SuiteSparse headers @<:@/usr/include/suitesparse@:>@])],
  [ss_inc=$withval], [ss_inc=/usr/include/suitesparse])
AS_IF([test -d "$ss_inc"], [CPPFLAGS="$CPPFLAGS -I$ss_inc"])
AC_CHECK_HEADERS([cholmod.h umfpack.h klu.h], [],
  [AC_MSG_ERROR([SuiteSparse header $ac_header missing: install the Debian package 'libsuitesparse-dev'])])
AC_SEARCH_LIBS([cholmod_l_start], [cholmod], [],
  [AC_MSG_ERROR([CHOLMOD library not found: install the Debian package 'libsuitesparse-dev'])])
AC_SEARCH_LIBS([SuiteSparse_calloc], [suitesparseconfig], [],
  [AC_MSG_ERROR([SuiteSparse_config library not found: install the Debian package 'libsuitesparse-dev'])])
AC_SEARCH_LIBS([umfpack_zl_symbolic], [umfpack], [],
  [AC_MSG_ERROR([UMFPACK library not found: install the Debian package 'libsuitesparse-dev'])])
AC_SEARCH_LIBS([klu_analyze], [klu], [],
  [AC_MSG_ERROR([KLU library not found: install the Debian package 'libsuitesparse-dev'])])

dnl ---- SUNDIALS IDA with sparse matrices and the KLU linear solver ---------
dnl SUNDIALS 7 built with MPI (Debian 13's) includes <mpi.h> in its headers and
dnl its SUN_COMM_NULL is MPI_COMM_NULL: compile and link with MPI's C flags.
AC_CHECK_HEADER([sundials/sundials_config.h], [],
  [AC_MSG_ERROR([SUNDIALS header sundials/sundials_config.h missing: install the Debian package 'libsundials-dev'])])
AC_MSG_CHECKING([whether SUNDIALS needs MPI])
AC_COMPILE_IFELSE([AC_LANG_SOURCE([[#include <sundials/sundials_config.h>
#if SUNDIALS_VERSION_MAJOR >= 7 && SUNDIALS_MPI_ENABLED
#error SUNComm is MPI_Comm
#endif]])], [sun_mpi=no], [sun_mpi=yes])
AC_MSG_RESULT([$sun_mpi])
AS_IF([test "x$sun_mpi" = "xyes"],
  [PKG_CHECK_MODULES([MPI], [mpi-c], [],
    [AC_MSG_ERROR([SUNDIALS was built with MPI, whose mpi-c.pc is missing: install the Debian package 'mpi-default-dev'])])
   CPPFLAGS="$CPPFLAGS $MPI_CFLAGS"
   LIBS="$MPI_LIBS $LIBS"])
dnl ---- Open MPI: 'mrb study' across machines (mpirun -n N mrb study ...) ------
AC_ARG_WITH([mpi], [AS_HELP_STRING([--without-mpi], [build 'mrb study' without MPI (one machine only)])],
  [], [with_mpi=yes])
have_mpi=no
AS_IF([test "x$with_mpi" != "xno"],
  [PKG_CHECK_MODULES([STUDY_MPI], [mpi-c], [have_mpi=yes],
     [PKG_CHECK_MODULES([STUDY_MPI], [ompi-c], [have_mpi=yes],
        [AC_MSG_ERROR([MPI (for 'mrb study' across machines) not found: install the Debian packages 'libopenmpi-dev' and 'openmpi-bin', or configure --without-mpi])])])])
AS_IF([test "x$have_mpi" = "xyes"], [AC_DEFINE([HAVE_MPI], [1], [Define to 1 when mrb study runs across MPI ranks.])])
AC_SUBST([have_mpi])
AC_CHECK_HEADERS([ida/ida.h sunmatrix/sunmatrix_sparse.h sunlinsol/sunlinsol_klu.h nvector/nvector_serial.h], [],
  [AC_MSG_ERROR([SUNDIALS header $ac_header missing: install the Debian package 'libsundials-dev'])])
AC_SEARCH_LIBS([IDACreate], [sundials_ida], [],
  [AC_MSG_ERROR([SUNDIALS IDA not found: install the Debian package 'libsundials-dev'])])
dnl SUNDIALS 7 has SUNContext_Create in its own library; 6 in each package's
AC_SEARCH_LIBS([SUNContext_Create], [sundials_core], [],
  [AC_MSG_ERROR([SUNDIALS core library not found: install the Debian package 'libsundials-dev'])])
AC_SEARCH_LIBS([N_VNew_Serial], [sundials_nvecserial], [],
  [AC_MSG_ERROR([SUNDIALS serial vector not found: install the Debian package 'libsundials-dev'])])
AC_SEARCH_LIBS([SUNSparseMatrix], [sundials_sunmatrixsparse], [],
  [AC_MSG_ERROR([SUNDIALS sparse matrix not found: install the Debian package 'libsundials-dev'])])
AC_SEARCH_LIBS([SUNLinSol_KLU], [sundials_sunlinsolklu], [],
  [AC_MSG_ERROR([SUNDIALS KLU linear solver not found: install the Debian package 'libsundials-dev'])])

dnl ---- jansson: summary.json ----------------------------------------------------
AC_CHECK_HEADERS([jansson.h], [],
  [AC_MSG_ERROR([jansson.h missing: install the Debian package 'libjansson-dev'])])
AC_SEARCH_LIBS([json_dumpf], [jansson], [],
  [AC_MSG_ERROR([libjansson not found: install the Debian package 'libjansson-dev'])])

dnl ---- libmatio: state-space models as MATLAB .mat files -------------------
AC_CHECK_HEADERS([matio.h], [],
  [AC_MSG_ERROR([matio.h missing: install the Debian package 'libmatio-dev'])])
AC_SEARCH_LIBS([Mat_CreateVer], [matio], [],
  [AC_MSG_ERROR([libmatio not found: install the Debian package 'libmatio-dev'])])

dnl ---- BLAS and LAPACK (dense eigenproblems, ARPACK's vector work) ----------
dnl OpenBLAS (Debian's libopenblas-dev, which carries LAPACK too) is linked
dnl when it is installed: the dense modal solver of 3000 DOFs runs 7 times
dnl faster on it and the 12 lowest modes of 10^5 bodies 1.2 times
dnl (bench/README.md), and linked directly its routines also serve ARPACK
dnl and CHOLMOD, whatever libblas.so.3 the system's alternatives point to.
dnl --without-openblas links the reference BLAS and LAPACK; --with-openblas
dnl insists on OpenBLAS.
AC_ARG_WITH([openblas], [AS_HELP_STRING([--without-openblas],
  [link the reference BLAS and LAPACK even when OpenBLAS is installed (default: OpenBLAS when found)])])
mrb_blas=reference
AS_IF([test "x$with_openblas" != "xno"],
  [AC_CHECK_LIB([openblas], [dsygvd_],
     [LIBS="-lopenblas $LIBS"; mrb_blas=OpenBLAS
      AC_DEFINE([MRB_OPENBLAS], [1], [Define when libmrb is linked with OpenBLAS])],
     [AS_IF([test "x$with_openblas" = "xyes"],
        [AC_MSG_ERROR([--with-openblas: OpenBLAS not found: install the Debian package 'libopenblas-dev'])])])])
AS_IF([test "x$mrb_blas" = "xreference"],
  [AC_SEARCH_LIBS([dsygvd_], [lapack], [],
     [AC_MSG_ERROR([LAPACK not found: install the Debian package 'liblapack-dev'])])
   AC_SEARCH_LIBS([dgemm_], [blas], [],
     [AC_MSG_ERROR([BLAS not found: install the Debian package 'libblas-dev'])])])
AC_MSG_NOTICE([BLAS and LAPACK: $mrb_blas])

dnl ---- NLopt (the design optimisation, analysis optimize) --------------------
AC_CHECK_HEADERS([nlopt.h], [],
  [AC_MSG_ERROR([nlopt.h missing: install the Debian package 'libnlopt-dev'])])
AC_SEARCH_LIBS([nlopt_create], [nlopt], [],
  [AC_MSG_ERROR([libnlopt not found: install the Debian package 'libnlopt-dev'])])

dnl ---- ARPACK (shift-invert Lanczos for the lowest modes of large models) ----
AC_SEARCH_LIBS([dsaupd_], [arpack], [],
  [AC_MSG_ERROR([ARPACK not found: install the Debian package 'libarpack2-dev'])])
AC_SEARCH_LIBS([sqrt], [m])

dnl ---- Python: the module over libmrb (src/python/mrb, ctypes) -----------------
dnl Debian's own interpreter is preferred: a python3 earlier on PATH (pyenv,
dnl a virtualenv) often lacks Debian's python3-numpy and python3-scipy.
dnl PYTHON=... chooses another; --disable-python installs no module.
AC_ARG_ENABLE([python], [AS_HELP_STRING([--disable-python], [do not install the Python module])])
mrb_python_numpy=no
AS_IF([test "x$enable_python" != "xno"],
  [AS_IF([test -z "$PYTHON" && test -x /usr/bin/python3], [PYTHON=/usr/bin/python3])
   AM_PATH_PYTHON([3.6], [], [:])
   dnl Debian's python3 reads PREFIX/lib/python3.N/dist-packages, never the
   dnl site-packages automake names (it forces the posix_prefix scheme)
   AS_IF([test "x$PYTHON" != "x:" &&
          "$PYTHON" -c 'import sys, sysconfig; sys.exit(sysconfig.get_default_scheme() != "posix_local")' 2>/dev/null],
     [pythondir="\${PYTHON_PREFIX}/lib/python$PYTHON_VERSION/dist-packages"
      AC_MSG_NOTICE([Debian's python3: the module goes to $pythondir])])])
AS_IF([test "x$enable_python" != "xno" && test "x$PYTHON" != "x:"],
  [AC_MSG_CHECKING([whether $PYTHON imports numpy and scipy.sparse])
   AS_IF(["$PYTHON" -c 'import numpy, scipy.sparse' >/dev/null 2>&1], [mrb_python_numpy=yes])
   AC_MSG_RESULT([$mrb_python_numpy])
   AS_IF([test "x$mrb_python_numpy" = "xno"],
     [AC_MSG_WARN([$PYTHON cannot import numpy and scipy: the Python module is installed but needs them to load, and tests/python.sh is skipped; install the Debian packages 'python3-numpy' and 'python3-scipy', or give PYTHON=/path/to/python3])])],
  [AS_IF([test "x$enable_python" != "xno"],
     [AC_MSG_WARN([no python3 found: the Python module is not installed (install the Debian package 'python3')])])])
AM_CONDITIONAL([MRB_PYTHON], [test "x$enable_python" != "xno" && test "x$PYTHON" != "x:"])
AC_SUBST([MRB_PYTHON_NUMPY], [$mrb_python_numpy])
AC_SUBST([MRB_ASAN], [${enable_asan:-no}])

AC_CONFIG_HEADERS([config.h])
AC_CONFIG_FILES([Makefile mrb.pc])
AC_OUTPUT
