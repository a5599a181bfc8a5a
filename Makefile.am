## Makefile.am -- automake input for mrb
ACLOCAL_AMFLAGS = -I m4
AM_CFLAGS = -std=c11 -Wall -Wextra -Wno-unused-function
AM_CPPFLAGS = -D_GNU_SOURCE -I$(top_srcdir)/src -I$(top_builddir)/grammar -I$(top_srcdir)/grammar
AM_YFLAGS = -d -Wall -Wno-yacc

lib_LTLIBRARIES = libmrb.la
include_HEADERS = src/mrb.h
libmrb_la_SOURCES = \
	src/mrb.h src/util.h src/util.c src/diag.c src/units.h src/units.c \
	src/ast.h grammar/parser.y grammar/lexer.l src/eval.c src/model.c \
	src/geom.c src/assemble.c src/static.c src/modal.c src/modal.h src/lanczos.c src/rigid.c \
	src/output.c src/report.c src/linalg.h src/dense.h \
	src/transient.c src/results.c src/plot.c src/statespace.c \
	src/frequency.c src/damped.c src/modaltrans.c
BUILT_SOURCES = grammar/parser.h

bin_PROGRAMS = mrb
mrb_SOURCES = src/main.c
mrb_LDADD = libmrb.la

dist_man_MANS = doc/mrb.1

# ---- tests --------------------------------------------------------------
check_PROGRAMS = tests/test_geom tests/test_assembly tests/test_analysis tests/test_lang \
	tests/test_transient tests/test_frequency tests/test_modaltrans tests/test_models tests/test_lanczos
tests_test_geom_SOURCES = tests/test_geom.c tests/check.h
tests_test_geom_LDADD = libmrb.la
tests_test_assembly_SOURCES = tests/test_assembly.c tests/check.h
tests_test_assembly_LDADD = libmrb.la
tests_test_analysis_SOURCES = tests/test_analysis.c tests/check.h tests/fixture.h
tests_test_analysis_LDADD = libmrb.la
tests_test_lang_SOURCES = tests/test_lang.c tests/check.h
tests_test_lang_LDADD = libmrb.la
tests_test_transient_SOURCES = tests/test_transient.c tests/check.h tests/record.h
tests_test_transient_LDADD = libmrb.la
tests_test_frequency_SOURCES = tests/test_frequency.c tests/check.h
tests_test_frequency_LDADD = libmrb.la
tests_test_modaltrans_SOURCES = tests/test_modaltrans.c tests/check.h tests/record.h
tests_test_modaltrans_LDADD = libmrb.la
tests_test_models_SOURCES = tests/test_models.c tests/check.h
tests_test_models_LDADD = libmrb.la

tests_test_lanczos_SOURCES = tests/test_lanczos.c tests/check.h tests/fixture.h
tests_test_lanczos_LDADD = libmrb.la

TESTS = tests/test_geom tests/test_assembly tests/test_analysis tests/test_lang \
	tests/test_transient tests/test_frequency tests/test_modaltrans tests/test_lanczos tests/test_models \
	tests/cli.sh tests/errors.sh tests/statespace.sh tests/doc.sh
AM_TESTS_ENVIRONMENT = \
	top_srcdir='$(abs_top_srcdir)'; top_builddir='$(abs_top_builddir)'; \
	MRB='$(abs_top_builddir)/mrb$(EXEEXT)'; \
	export top_srcdir top_builddir MRB;

EXTRA_DIST = README.md COPYING setup.sh .ci/run tests/cli.sh tests/statespace.sh tests/lang tests/doc.sh tests/doc_examples.py \
	tests/fuzz tests/errors.sh tests/errors tests/models \
	models doc/language.md doc/theory.md \
	bench/README.md bench/run.sh bench/gen_chain.sh bench/transient.py bench/loops.sh bench/modal.sh bench/large.sh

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
bench_bench_assemble_LDADD = libmrb.la

bench: bench/bench_assemble$(EXEEXT)
	$(top_srcdir)/bench/run.sh

.PHONY: bench
