/* bench_assemble.c -- time mrb_parse_file and mrb_assemble on one model.
 *
 *   bench/bench_assemble [-r REPEATS] [-D NAME=VALUE ...] MODEL.mrb
 *
 * -D overrides a 'let' of the model as mrb's -D does, so that one model
 * written with loops (models/chain.mrb, models/grid.mrb) is measured at any
 * size.
 * Parses and assembles the model REPEATS times (default 3), each time from
 * scratch, and keeps the best (smallest) time of each phase.  Prints one
 * line of whitespace-separated fields:
 *
 *   bodies DOFs nnz(K) parse_s assemble_s peak_MiB parse_cpu_s assemble_cpu_s
 *
 * nnz(K) counts the stored entries of the upper triangle of K (CHOLMOD
 * keeps symmetric matrices with stype = 1), i.e. K->p[ncol].  peak_MiB is
 * the process's peak resident set size (getrusage ru_maxrss) at the end, so
 * run one model per process to get a per-size figure.  The last two are the
 * CPU time of the process in each phase (CLOCK_PROCESS_CPUTIME_ID, user and
 * system, so page faults count), best of the runs: on a machine that other
 * jobs share they say what the code costs better than the wall times do.
 *
 * Exit status: 0 ok, 2 usage error, 3 the model did not parse or assemble.
 */
#include "config.h"
#include "mrb.h"

#include <cholmod.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>

static double clock_s(clockid_t id)
{
    struct timespec ts;
    clock_gettime(id, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static double now(void) { return clock_s(CLOCK_MONOTONIC); }
static double cpu(void) { return clock_s(CLOCK_PROCESS_CPUTIME_ID); }

static void keep_best(double *best, double t)
{
    if (*best < 0 || t < *best)
        *best = t;
}

static void usage(const char *prog)
{
    fprintf(stderr, "usage: %s [-r REPEATS] [-D NAME=VALUE ...] MODEL.mrb\n", prog);
    exit(2);
}

int main(int argc, char **argv)
{
    int repeats = 3, ndef = 0;
    mrb_define def[16];
    const char *path = NULL;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "-D") && i + 1 < argc && ndef < 16) {
            char *eq = strchr(argv[++i], '=');
            if (!eq)
                usage(argv[0]);
            *eq = '\0';
            def[ndef++] = (mrb_define){ .name = argv[i], .value = eq + 1 };
            continue;
        }
        if (!strcmp(argv[i], "-r") && i + 1 < argc) {
            char *end;
            errno = 0;
            long r = strtol(argv[++i], &end, 10);
            if (errno || *end || r < 1 || r > 1000)
                usage(argv[0]);
            repeats = (int)r;
        } else if (!strcmp(argv[i], "-h") || !strcmp(argv[i], "--help")) {
            usage(argv[0]);
        } else if (argv[i][0] == '-' || path) {
            usage(argv[0]);
        } else {
            path = argv[i];
        }
    }
    if (!path)
        usage(argv[0]);

    double best_parse = -1, best_asm = -1, cpu_parse = -1, cpu_asm = -1;
    long nbody = 0, ndof = 0, nnz = 0;
    for (int r = 0; r < repeats; r++) {
        mrb_diag *d = mrb_diag_new(stderr);
        if (!d) {
            fprintf(stderr, "%s: out of memory\n", argv[0]);
            return 3;
        }
        double c0 = cpu(), t0 = now();
        mrb_model *m = mrb_parse_file(path, def, ndef, d);
        double t1 = now(), c1 = cpu();
        if (!m) {
            mrb_diag_free(&d);
            fprintf(stderr, "%s: %s: parsing failed\n", argv[0], path);
            return 3;
        }
        mrb_system sys;
        double c2 = cpu(), t2 = now();
        int rc = mrb_assemble(m, &sys, d);
        double t3 = now(), c3 = cpu();
        if (rc < 0) {
            mrb_model_free(&m);
            mrb_diag_free(&d);
            fprintf(stderr, "%s: %s: assembly failed\n", argv[0], path);
            return 3;
        }
        const cholmod_sparse *K = sys.K;
        nbody = m->nbody;
        ndof = sys.n;
        nnz = (long)((const SuiteSparse_long *)K->p)[K->ncol];
        keep_best(&best_parse, t1 - t0);
        keep_best(&best_asm, t3 - t2);
        keep_best(&cpu_parse, c1 - c0);
        keep_best(&cpu_asm, c3 - c2);
        mrb_system_free(&sys);
        mrb_model_free(&m);
        mrb_diag_free(&d);
    }

    struct rusage ru;
    double peak = 0;
    if (getrusage(RUSAGE_SELF, &ru) == 0)
        peak = (double)ru.ru_maxrss / 1024.0;   /* Linux: KiB */
    printf("%ld %ld %ld %.6f %.6f %.1f %.6f %.6f\n", nbody, ndof, nnz, best_parse, best_asm, peak, cpu_parse, cpu_asm);
    return 0;
}
