## Makefile.am -- automake input for mrb.  The layout is described in HACKING.md.
ACLOCAL_AMFLAGS = -I m4
AM_CFLAGS = -std=c11 -Wall -Wextra -Wno-unused-function $(MRB_VISIBILITY)
AM_CPPFLAGS = -D_GNU_SOURCE -I$(top_srcdir)/src -I$(top_builddir)/grammar -I$(top_srcdir)/grammar
AM_YFLAGS = -d -Wall -Wno-yacc

# ---- the library ----------------------------------------------------------
# libmrbcore: every object, for the tests, which call internal functions too;
# libmrb: the installed shared library, which exports only the stable API
# marked MRB_API in src/mrb.h (everything is built with hidden visibility).
noinst_LTLIBRARIES = libmrbcore.la
lib_LTLIBRARIES = libmrb.la
include_HEADERS = src/mrb.h src/mrb_handle.h src/mrb_design.h src/mrb_transient.h

base_sources = src/base/util.h src/base/util.c src/base/diag.c src/base/linalg.h src/base/linalg.c \
	src/base/sparse.h src/base/sparse.c src/base/interrupt.c src/base/fmt.c
lang_sources = grammar/ast.h grammar/parser.y grammar/lexer.l \
	src/lang/units.h src/lang/units.c src/lang/eval.h src/lang/eval.c src/lang/value.c \
	src/lang/call.c src/lang/expr.c src/lang/body.c src/lang/mount.c src/lang/plan.c src/lang/joint.c src/lang/load.c \
	src/lang/analysis.c src/lang/optimize.c src/lang/inputs.c src/lang/control.c src/lang/csvtable.c
model_sources = src/model/model.c src/model/geom.c src/model/assemble.c src/model/blocks.c src/model/constraint.c src/model/model.h \
	src/model/blocks.h
element_sources = src/element/element.h src/element/element.c src/element/mount.c src/element/link.c src/element/joint.c
solve_sources = src/solve/dense.h src/solve/dense.c src/solve/modal.h src/solve/modes.c \
	src/solve/static.c src/solve/reaction.c src/solve/modal_dense.c src/solve/modal_sparse.c src/solve/rigid.c \
	src/solve/damped.c src/solve/tbase.h src/solve/tbase.c src/solve/window.h src/solve/window.c src/solve/nvector.h src/solve/nvector.c src/solve/transient.c src/solve/expint.h src/solve/expint.c src/solve/exptrans.c src/solve/modaltrans.c src/solve/frequency.h src/solve/frequency.c \
	src/solve/modalfreq.c src/solve/srs.c src/solve/spectrum.c src/solve/sensitivity.c \
	src/solve/statespace.c src/solve/sundials_compat.h
output_sources = src/output/out.h src/output/out.c src/output/plot.c src/output/check.c \
	src/output/matrices.c src/output/static.c src/output/modal.c src/output/transient.c \
	src/output/frequency.c src/output/random.c src/output/spectrum.c src/output/sensitivity.c src/output/statespace.c \
	src/output/summary.c src/output/scene.h src/output/scene.c src/output/draw.c src/output/vtk.c src/output/flat.c \
	src/output/regress.c src/output/study.c src/output/optimize.c

libmrbcore_la_SOURCES = src/mrb.h src/mrb_handle.h src/mrb_design.h src/mrb_transient.h $(base_sources) $(lang_sources) $(model_sources) \
	$(element_sources) $(solve_sources) $(output_sources)
BUILT_SOURCES = grammar/parser.h

# -version-info current:revision:age -- see HACKING.md before changing it
libmrb_la_SOURCES =
nodist_EXTRA_libmrb_la_SOURCES = dummy.c
libmrb_la_LIBADD = libmrbcore.la
libmrb_la_LDFLAGS = -version-info 11:0:0 -no-undefined

pkgconfigdir = $(libdir)/pkgconfig
pkgconfig_DATA = mrb.pc

# ---- the command line -----------------------------------------------------
bin_PROGRAMS = mrb
mrb_SOURCES = src/cli/main.c
mrb_CPPFLAGS = $(AM_CPPFLAGS) $(STUDY_MPI_CFLAGS)
mrb_LDADD = libmrb.la $(STUDY_MPI_LIBS)

# ---- documentation and the model library, installed ------------------------
# Each model with its reference values (NAME.ref), so that 'mrb regress' runs
# on the installed library too.
man_MANS = doc/mrb.1
dist_doc_DATA = README.md HACKING.md doc/language.md doc/theory.md doc/statespace.md doc/python.md doc/regress.md
modelsdir = $(pkgdatadir)/models
dist_models_DATA = models/bar.mrb models/chain.mrb models/chain2.mrb models/chain8.mrb \
	models/engine.mrb models/engine_design.mrb models/freefree.mrb models/grid.mrb models/halfcar.mrb models/prism.mrb \
	models/quartercar.mrb models/twostage.mrb models/genset.mrb models/pivot.mrb models/cabinet.mrb \
	models/shockmount.mrb models/shockmount_record.csv \
	models/bar.ref models/chain.ref models/chain2.ref models/chain8.ref \
	models/engine.ref models/engine_design.ref models/freefree.ref models/grid.ref models/halfcar.ref models/prism.ref \
	models/quartercar.ref models/twostage.ref models/genset.ref models/pivot.ref models/cabinet.ref \
	models/shockmount.ref

# Editor support: Vim syntax, a TextMate grammar, bash completion.
editorsdir = $(pkgdatadir)/editors
dist_editors_DATA = doc/editors/mrb.vim doc/editors/mrb.tmLanguage.json doc/editors/mrb.bash

# The man page names the installed copies of the documents and models.
doc/mrb.1: $(top_srcdir)/doc/mrb.1.in Makefile
	$(AM_V_GEN)$(MKDIR_P) doc && sed -e 's|@docdir[@]|$(docdir)|g' -e 's|@modelsdir[@]|$(modelsdir)|g' \
	    $(top_srcdir)/doc/mrb.1.in > $@.tmp && mv $@.tmp $@
CLEANFILES = doc/mrb.1

# ---- the Python module (src/python/mrb, doc/python.md) ----------------------
# Installed into the package folder (dist- or site-packages) of the python3
# configure chose, with _paths.py naming the installed library; the tests
# load the module from the source tree and the library from the build tree
# (MRB_LIBRARY).
if MRB_PYTHON
pkgpython_PYTHON = src/python/mrb/__init__.py
nodist_pkgpython_PYTHON = src/python/mrb/_paths.py
nodist_noinst_DATA = src/python/mrb/_paths.py
endif
src/python/mrb/_paths.py: Makefile libmrb.la
	$(AM_V_GEN)$(MKDIR_P) src/python/mrb && dl=`sed -n "s/^dlname='\(.*\)'$$/\1/p" libmrb.la` && \
	  { echo '"""_paths.py -- where make install put libmrb (generated by make)."""'; \
	    echo "LIBRARY = '$(libdir)/$$dl'"; } > $@.tmp && mv $@.tmp $@
CLEANFILES += src/python/mrb/_paths.py

# ---- tests --------------------------------------------------------------
check_PROGRAMS = tests/test_geom tests/test_assembly tests/test_analysis tests/test_lang \
	tests/test_transient tests/test_window tests/test_nvector tests/test_expint tests/test_frequency tests/test_random tests/test_shock tests/test_modaltrans tests/test_models tests/test_lanczos \
	tests/test_output tests/test_elements tests/test_joints tests/test_sensitivity
tests_test_sensitivity_SOURCES = tests/test_sensitivity.c tests/check.h
tests_test_sensitivity_LDADD = libmrbcore.la
tests_test_elements_SOURCES = tests/test_elements.c tests/check.h tests/fixture.h
tests_test_elements_LDADD = libmrbcore.la
tests_test_joints_SOURCES = tests/test_joints.c tests/check.h tests/fixture.h
tests_test_joints_LDADD = libmrbcore.la
tests_test_output_SOURCES = tests/test_output.c tests/check.h
tests_test_output_LDADD = libmrbcore.la
tests_test_geom_SOURCES = tests/test_geom.c tests/check.h
tests_test_geom_LDADD = libmrbcore.la
tests_test_assembly_SOURCES = tests/test_assembly.c tests/check.h
tests_test_assembly_LDADD = libmrbcore.la
tests_test_analysis_SOURCES = tests/test_analysis.c tests/check.h tests/fixture.h
tests_test_analysis_LDADD = libmrbcore.la
tests_test_lang_SOURCES = tests/test_lang.c tests/check.h
tests_test_lang_LDADD = libmrbcore.la
tests_test_transient_SOURCES = tests/test_transient.c tests/check.h tests/record.h tests/trun.h tests/dense_ref.h
tests_test_transient_LDADD = libmrbcore.la
tests_test_window_SOURCES = tests/test_window.c tests/check.h tests/fixture.h
tests_test_window_LDADD = libmrbcore.la
tests_test_nvector_SOURCES = tests/test_nvector.c tests/check.h
tests_test_nvector_LDADD = libmrbcore.la
tests_test_expint_SOURCES = tests/test_expint.c tests/check.h tests/record.h tests/trun.h tests/dense_ref.h
tests_test_expint_LDADD = libmrbcore.la
tests_test_frequency_SOURCES = tests/test_frequency.c tests/check.h
tests_test_frequency_LDADD = libmrbcore.la
tests_test_random_SOURCES = tests/test_random.c tests/check.h tests/fixture.h
tests_test_random_LDADD = libmrbcore.la
tests_test_shock_SOURCES = tests/test_shock.c tests/check.h tests/fixture.h
tests_test_shock_LDADD = libmrbcore.la
tests_test_modaltrans_SOURCES = tests/test_modaltrans.c tests/check.h tests/record.h
tests_test_modaltrans_LDADD = libmrbcore.la
tests_test_models_SOURCES = tests/test_models.c tests/check.h
tests_test_models_LDADD = libmrbcore.la
tests_test_lanczos_SOURCES = tests/test_lanczos.c tests/check.h tests/fixture.h
tests_test_lanczos_LDADD = libmrbcore.la

TESTS = tests/test_geom tests/test_assembly tests/test_elements tests/test_joints tests/test_analysis tests/test_lang \
	tests/test_sensitivity \
	tests/test_transient tests/test_window tests/test_nvector tests/test_expint tests/test_frequency tests/test_random tests/test_shock tests/test_modaltrans tests/test_lanczos tests/test_models \
	tests/test_output tests/cli.sh tests/figures.sh tests/errors.sh tests/statespace.sh tests/doc.sh tests/layout.sh tests/installed.sh tests/security.sh \
	tests/editors.sh tests/draw.sh tests/python.sh tests/regress.sh tests/study.sh tests/optimize.sh
AM_TESTS_ENVIRONMENT = \
	top_srcdir='$(abs_top_srcdir)'; top_builddir='$(abs_top_builddir)'; \
	MRB='$(abs_top_builddir)/mrb$(EXEEXT)'; MAKE='$(MAKE)'; CC='$(CC)'; CFLAGS='$(CFLAGS)'; LDFLAGS='$(LDFLAGS)'; \
	PYTHON='$(PYTHON)'; MRB_PYTHON_NUMPY='$(MRB_PYTHON_NUMPY)'; MRB_ASAN='$(MRB_ASAN)'; \
	export top_srcdir top_builddir MRB MAKE CC CFLAGS LDFLAGS PYTHON MRB_PYTHON_NUMPY MRB_ASAN;

EXTRA_DIST = COPYING setup.sh .ci/run doc/mrb.1.in mrb.pc.in tools/debian13-check.sh \
	tests/cli.sh tests/figures.sh tests/statespace.sh tests/lang tests/doc.sh tests/doc_examples.py \
	tests/python.sh tests/python_check.py src/python/mrb/__init__.py \
	tests/layout.sh tests/installed.sh tests/installed_example.c tests/security.sh tests/lib.sh \
	tests/fuzz tests/errors.sh tests/errors tests/models tests/editors.sh tests/draw.sh tests/regress.sh tests/study.sh tests/optimize.sh bench/study.sh \
	bench/README.md bench/run.sh bench/gen_chain.sh bench/peers.sh bench/peers.py bench/ode15s.m bench/loops.sh bench/modal.sh bench/large.sh bench/prism_chain.mrb bench/setup.sh \
	bench/firsttouch.py bench/window.sh bench/expint.sh

# ---- fuzzing (clang's libFuzzer) --------------------------------------------
# make fuzz [FUZZ_TIME=seconds]: see tests/fuzz/run.sh.
FUZZ_TIME = 600
fuzz: grammar/parser.c grammar/lexer.c
	top_srcdir='$(top_srcdir)' top_builddir='$(top_builddir)' CPPFLAGS='$(CPPFLAGS)' LIBS='$(LIBS)' \
	  FUZZ_TIME='$(FUZZ_TIME)' sh $(top_srcdir)/tests/fuzz/run.sh
.PHONY: fuzz

# ---- benchmark ------------------------------------------------------------
noinst_PROGRAMS = bench/bench_assemble
bench_bench_assemble_SOURCES = bench/bench_assemble.c
bench_bench_assemble_LDADD = libmrbcore.la

bench: bench/bench_assemble$(EXEEXT)
	$(top_srcdir)/bench/run.sh

.PHONY: bench
