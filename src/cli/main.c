/* main.c -- the mrb command line: parses arguments, calls the library and
 * maps results to exit statuses.  Everything else lives in libmrb. */
#include "config.h"
#include "mrb.h"
#include "mrb_design.h"

#include <getopt.h>
#ifdef HAVE_MPI
#include <mpi.h>
#endif
#include <stdio.h>
#include <stdlib.h>
#include <errno.h>
#include <string.h>
#include <sys/stat.h>

enum { EXIT_OK = 0, EXIT_ANALYSIS = 1, EXIT_USAGE = 2, EXIT_MODEL = 3, EXIT_OUTPUT = 4 };

static const char usage_text[] =
    "usage: mrb [options] COMMAND FILE\n"
    "       mrb [options] regress [--update] DIR|FILE.ref...\n"
    "\n"
    "commands:\n"
    "  check FILE      parse and validate; print mass properties, mount axes and stiffness,\n"
    "                  the DOF count and the rigid-body modes the supports leave\n"
    "  matrices FILE   write M, C, K (Matrix Market and matrices.mat) and dofs.txt to the\n"
    "                  output folder\n"
    "  run FILE        the check summary, then every analysis the file declares\n"
    "  static FILE     static deflection under gravity and the loads at t = 0 (or at the\n"
    "                  time of the file's 'analysis static { time T }')\n"
    "  modal FILE      natural frequencies, mode shapes and kinetic energy distribution\n"
    "  transient FILE  the time response of the file's 'analysis transient'\n"
    "  statespace FILE A, B, C, D of the first-order form (Matrix Market and statespace.mat)\n"
    "  frequency FILE  the steady-state response of the file's 'analysis frequency'\n"
    "  study FILE      the model over many parameter sets: --table PARAMS.csv, or\n"
    "                  --monte-carlo N with --vary NAME=normal(R%) or NAME=uniform(R%);\n"
    "                  study.csv (a row a case), study_stats.csv and study.png; -j N runs\n"
    "                  N processes, and 'mpirun -n N mrb study ...' shares the cases out\n"
    "  draw FILE       pictures of the model (model.png, model.svg: isometric, front, side and\n"
    "                  top views) and model.vtu for ParaView; with --modes also each mode at\n"
    "                  rest and displaced (mode_K.png), animated (mode_K.gif), and modes.pvd\n"
    "  regress DIR     run every model of DIR that has a reference file NAME.ref beside\n"
    "                  it and compare the quantities it names with their reference values;\n"
    "                  print each difference and a summary (FILE.ref: only that file)\n"
    "  help COMMAND    what COMMAND does\n"
    "FILE '-' reads the model from standard input; '--' ends the options.\n"
    "\n"
    "options:\n"
    "  -D, --define NAME=VALUE  override 'let NAME' (VALUE is an expression, e.g.\n"
    "                  -D kz=600kN/m)\n"
    "  -P, --param FILE  override lets from a parameter file of 'let NAME = VALUE' lines\n"
    "                  (-D wins over it)\n"
    "  -o, --output DIR  output folder (default: the model's file name without .mrb;\n"
    "                  'stdin' for a model read from standard input)\n"
    "  -q, --quiet     print only errors\n"
    "  --no-plot       write the gnuplot scripts but do not run gnuplot\n"
    "  --table FILE    study: the cases, a CSV of let names and their values\n"
    "  --monte-carlo N study: N cases of random factors on the lets of --vary\n"
    "  --vary NAME=DIST  study: normal(R%) or uniform(R%) on let NAME's own value\n"
    "  --seed S        study: the random seed of --monte-carlo (default 1)\n"
    "  -j, --jobs N    study: run the cases in N processes\n"
    "  --update        regress: rewrite the reference values with those computed now\n"
    "                  (comments, keys, order and tolerances kept)\n"
    "  --modes[=N]     draw: the lowest N modes too (without N: as many as the model's\n"
    "                  'analysis modal { modes N }' asks, at most 24)\n"
    "  --max-bodies N  refuse models of more than N bodies (default 2000000)\n"
    "  --max-iterations N  refuse models whose loops run more than N times in all\n"
    "                  (default 50000000)\n"
    "  --max-evaluations N  refuse models that evaluate more than N expressions\n"
    "                  (default 1000000000, about a minute)\n"
    "  --max-includes N  refuse models that include more than N files in all\n"
    "                  (default 10000)\n"
    "  --max-output MB refuse an analysis whose result files would pass MB\n"
    "                  megabytes (default 10000)\n"
    "  -h, --help      this text\n"
    "  --version       the version\n"
    "\n"
    "exit status: 0 ok, 1 an analysis failed or was interrupted (regress: a difference, or a\n"
    "  model that does not run), 2 usage error, 3 model error, 4 cannot write output,\n"
    "  5 out of memory; a study: 64 + the number of cases that failed (127: 63 or more)\n";

static int usage(const char *msg)
{
    if (msg)
        fprintf(stderr, "mrb: %s\n\n", msg);
    fputs(usage_text, stderr);
    return EXIT_USAGE;
}

/* The default output folder: a child of the current folder named after the
 * model file without its extension, with every character other than
 * letters, digits and . _ + - replaced by _ and leading dots dropped (so
 * '...mrb' cannot name '..'); NAME.out when that would be the file itself,
 * "out" when nothing is left. */
static char *default_dir(const char *file)
{
    const char *base = strrchr(file, '/');
    base = base ? base + 1 : file;
    char *d = malloc(strlen(base) + 8);
    if (!d)
        return NULL;
    strcpy(d, base);
    char *dot = strrchr(d, '.');
    if (dot && dot != d)
        *dot = '\0';
    for (char *p = d; *p; p++)
        if (!((*p >= 'a' && *p <= 'z') || (*p >= 'A' && *p <= 'Z') || (*p >= '0' && *p <= '9') ||
              strchr("._+-", *p)))
            *p = '_';
    size_t lead = strspn(d, ".");
    memmove(d, d + lead, strlen(d + lead) + 1);
    if (!d[0])
        strcpy(d, "out");
    else if (!strcmp(d, base))
        strcat(d, ".out");
    return d;
}

/* s[0..n) without surrounding blanks, cut in place (s is an argument of
 * the command line: nothing to free on any way out). */
static char *trimmed(char *s, size_t n)
{
    while (n && (*s == ' ' || *s == '\t'))
        s++, n--;
    while (n && (s[n - 1] == ' ' || s[n - 1] == '\t'))
        n--;
    s[n] = '\0';
    return s;
}

static const char command_list[] =
    "check, matrices, run, static, modal, transient, statespace, frequency, draw, regress or study";

/* 'mrb regress': each path a folder of models and their reference files,
 * or one reference file. */
static int regress(char **path, int n, int flags, const long *limits)
{
    mrb_regress_stats st = {0};
    mrb_interrupt_install();
    mrb_diag *d = mrb_diag_new(stderr);
    for (int i = 0; i < MRB_NLIMITS; i++)
        if (limits[i])
            mrb_diag_set_limit(d, i, limits[i]);
    int rc = 0;
    for (int i = 0; i < n && !mrb_was_interrupted(); i++) {
        struct stat sb;
        int r = stat(path[i], &sb) == 0 && S_ISDIR(sb.st_mode) ? mrb_regress_dir(stdout, path[i], flags, &st, d)
                                                               : mrb_regress_file(stdout, path[i], flags, &st, d);
        if (r == MRB_EOUTPUT || (r && !rc))
            rc = r;
    }
    if (!(flags & MRB_REGRESS_QUIET))
        mrb_regress_summary(stdout, &st);
    mrb_diag_free(&d);
    if (mrb_was_interrupted() && !rc)
        rc = 1;
    return rc == MRB_EOUTPUT ? EXIT_OUTPUT : rc ? EXIT_ANALYSIS : EXIT_OK;
}

/* The help of one command, for 'mrb help COMMAND'. */
static int help_command(const char *c)
{
    const char *p = strstr(usage_text, "commands:\n");
    size_t n = strlen(c);
    for (p = p ? strchr(p, '\n') : NULL; p && *++p == ' ';) {
        const char *e = strchr(p, '\n');
        if (!e)
            break;
        /* "  NAME FILE ..." lines start a command; indented lines continue it */
        if (!strncmp(p + 2, c, n) && p[2 + n] == ' ') {
            fputs("usage: mrb [options] ", stdout);
            fwrite(p + 2, 1, (size_t)(e - p - 1), stdout);
            for (const char *q = e + 1; !strncmp(q, "        ", 8); q = strchr(q, '\n') + 1)
                fwrite(q, 1, (size_t)(strchr(q, '\n') - q + 1), stdout);
            fputs("\nmrb --help lists the options.\n", stdout);
            return EXIT_OK;
        }
        p = e;
    }
    fprintf(stderr, "mrb: help: unknown command '%s' (expected %s)\n", c, command_list);
    return EXIT_USAGE;
}

/* mrb study: the cases of this rank (all of them without MPI) in jobs
 * processes; rank 0 gathers the others' rows, reports and writes. */
static int run_study(FILE *out, const char *file, const mrb_define *defs, int ndefs, const char *table, int ncases,
                     unsigned long seed, const char *const *vary, int nvary, int jobs, int rank, int nranks,
                     const char *dir, mrb_diag *d)
{
    mrb_study *s = table ? mrb_study_table(file, table, defs, ndefs, d)
                         : mrb_study_monte_carlo(file, ncases, seed, vary, nvary, defs, ndefs, d);
    if (!s)
        return EXIT_USAGE;
    int status = EXIT_OK;
    int prc = mrb_study_prepare(s, d);
    if (prc) {
        mrb_study_free(s);
        return prc == -2 ? EXIT_MODEL : EXIT_ANALYSIS;
    }
    int n = mrb_study_cases(s), nc = mrb_study_columns(s);
    double *rows = calloc((size_t)n * (size_t)nc + 1, sizeof *rows);
    int *st = calloc((size_t)n + 1, sizeof *st);
    if (!rows || !st) {
        fprintf(stderr, "mrb: error: out of memory for %d cases of %d results\n", n, nc);
        free(rows);
        free(st);
        mrb_study_free(s);
        return 5;
    }
    int rc = mrb_study_run(s, rank, nranks, jobs, rows, st, d);
#ifdef HAVE_MPI
    if (nranks > 1) {                        /* rank r's cases are r, r + nranks, ...: status and row each */
        int mine = rank < n ? (n - rank + nranks - 1) / nranks : 0;
        if (rank) {
            double *buf = malloc(((size_t)mine * (size_t)(nc + 1) + 1) * sizeof *buf);
            for (int i = 0, k = rank; buf && k < n; i++, k += nranks) {
                buf[(size_t)i * (size_t)(nc + 1)] = rc ? 1 : st[k];
                memcpy(buf + (size_t)i * (size_t)(nc + 1) + 1, rows + (size_t)k * (size_t)nc, (size_t)nc * sizeof *buf);
            }
            MPI_Send(buf, buf ? mine * (nc + 1) : 0, MPI_DOUBLE, 0, 1, MPI_COMM_WORLD);
            free(buf);
        } else
            for (int r = 1; r < nranks; r++) {
                int theirs = r < n ? (n - r + nranks - 1) / nranks : 0;
                double *buf = malloc(((size_t)theirs * (size_t)(nc + 1) + 1) * sizeof *buf);
                MPI_Status ms;
                int got = 0;
                MPI_Recv(buf, buf ? theirs * (nc + 1) : 0, MPI_DOUBLE, r, 1, MPI_COMM_WORLD, &ms);
                MPI_Get_count(&ms, MPI_DOUBLE, &got);
                for (int i = 0, k = r; k < n; i++, k += nranks) {
                    if (!buf || got != theirs * (nc + 1)) {
                        st[k] = -1;
                        continue;
                    }
                    st[k] = (int)buf[(size_t)i * (size_t)(nc + 1)];
                    memcpy(rows + (size_t)k * (size_t)nc, buf + (size_t)i * (size_t)(nc + 1) + 1,
                           (size_t)nc * sizeof *rows);
                }
                free(buf);
            }
    }
#endif
    if (rank == 0) {
        int failed = 0, missing = 0;
        for (int k = 0; k < n; k++) {
            failed += st[k] > 0;
            missing += st[k] < 0;
        }
        if (missing)
            fprintf(stderr, "mrb: study: %d cases were not computed%s\n", missing,
                    rc > 0 ? " (interrupted)" : "");
        mrb_study_report_failed(stderr, s, st);
        int wrc = mrb_study_write(out, s, rows, st, dir, d);
        status = wrc == MRB_EOUTPUT ? EXIT_OUTPUT : rc || missing || wrc ? EXIT_ANALYSIS
               : failed ? 64 + (failed < 63 ? failed : 63) : EXIT_OK;
        if (status == EXIT_OK || status >= 64)
            fprintf(out, "\nresults in %s/\n", dir);
    }
    free(rows);
    free(st);
    mrb_study_free(s);
    return status;
}

#ifdef MRB_OPENBLAS
void openblas_set_num_threads(int n);        /* OpenBLAS's own, not in any BLAS header */
#endif

int main(int argc, char **argv)
{
#ifdef MRB_OPENBLAS
    if (!getenv("OPENBLAS_NUM_THREADS") && !getenv("OMP_NUM_THREADS"))
        openblas_set_num_threads(1);         /* mrb.1, ENVIRONMENT */
#endif
    mrb_define defs[64];
    int ndefs = 0, quiet = 0;
    long limits[MRB_NLIMITS] = {0};          /* 0: the library's default */
    const char *cmd = NULL, *file = NULL, *outdir = NULL;
    int draw_modes = 0;                      /* draw: 0 none, -1 the modal analysis's, N */
    const char *table = NULL, *vary[64];     /* study */
    int nvary = 0, ncases = 0, jobs = 1;
    unsigned long seed = 1;
    int update = 0;                          /* regress --update */
    enum { O_NOPLOT = 256, O_VERSION, O_MODES, O_TABLE, O_MC, O_VARY, O_SEED, O_UPDATE, O_LIMIT };
    static const struct option longopts[] = {
        {"help", no_argument, NULL, 'h'},         {"version", no_argument, NULL, O_VERSION},
        {"quiet", no_argument, NULL, 'q'},        {"no-plot", no_argument, NULL, O_NOPLOT},
        {"output", required_argument, NULL, 'o'}, {"define", required_argument, NULL, 'D'},
        {"param", required_argument, NULL, 'P'},  {"modes", optional_argument, NULL, O_MODES},
        {"table", required_argument, NULL, O_TABLE}, {"monte-carlo", required_argument, NULL, O_MC},
        {"vary", required_argument, NULL, O_VARY}, {"seed", required_argument, NULL, O_SEED},
        {"jobs", required_argument, NULL, 'j'},
        {"update", no_argument, NULL, O_UPDATE},
        {"max-bodies", required_argument, NULL, O_LIMIT + MRB_LIMIT_BODIES},
        {"max-iterations", required_argument, NULL, O_LIMIT + MRB_LIMIT_ITERATIONS},
        {"max-evaluations", required_argument, NULL, O_LIMIT + MRB_LIMIT_EVALUATIONS},
        {"max-includes", required_argument, NULL, O_LIMIT + MRB_LIMIT_INCLUDES},
        {"max-output", required_argument, NULL, O_LIMIT + MRB_LIMIT_OUTPUT_MB},
        {NULL, 0, NULL, 0}};
    opterr = 0;                              /* the messages are ours, and name the option */
    int o, li;
    /* '+' would stop at the command; options may follow it, so getopt
       permutes, and '--' ends the options */
    while ((o = getopt_long(argc, argv, ":hqD:P:o:j:", longopts, &li)) != -1) {
        char msg[200];
        switch (o) {
        case 'h':
            fputs(usage_text, stdout);
            return EXIT_OK;
        case O_VERSION:
#ifdef HAVE_MPI
            printf("mrb %s (with MPI for mrb study)\n", PACKAGE_VERSION);
#else
            printf("mrb %s\n", PACKAGE_VERSION);
#endif
            return EXIT_OK;
        case 'q':
            quiet = 1;
            break;
        case O_NOPLOT:
            mrb_plot = 0;
            break;
        case 'o':
            outdir = optarg;
            break;
        case O_TABLE:
            table = optarg;
            break;
        case O_VARY:
            if (nvary == 64)
                return usage("too many --vary options (at most 64)");
            vary[nvary++] = optarg;
            break;
        case O_MC:
        case O_SEED:
        case 'j': {
            char *end;
            errno = 0;
            unsigned long long v = strtoull(optarg, &end, 10);
            long most = o == O_MC ? 10000000 : o == 'j' ? 1024 : 0;
            if (*end || end == optarg || errno || optarg[0] == '-' || (most && (v < 1 || v > (unsigned long long)most)))
                return usage(o == O_MC ? "--monte-carlo N expects a whole number of cases from 1 to 10000000"
                             : o == 'j' ? "-j N expects a whole number of processes from 1 to 1024"
                                        : "--seed S expects a whole number of at least 0");
            if (o == O_MC)
                ncases = (int)v;
            else if (o == 'j')
                jobs = (int)v;
            else
                seed = (unsigned long)v;
            break;
        }
        case O_UPDATE:
            update = 1;
            break;
        case O_MODES: {
            char *end;
            long v = optarg ? strtol(optarg, &end, 10) : -1;
            if (optarg && (v < 1 || v > 100000 || *end || end == optarg))
                return usage("--modes=N expects a whole number of modes from 1 to 100000");
            draw_modes = (int)v;
            break;
        }
        case 'D': {
            char *eq = strchr(optarg, '=');
            if (!eq || eq == optarg)
                return usage("-D expects NAME=VALUE");
            if (ndefs == 64)
                return usage("too many -D and -P options (at most 64)");
            char *name = trimmed(optarg, (size_t)(eq - optarg));
            if (!name[0])
                return usage("-D expects NAME=VALUE");
            defs[ndefs++] = (mrb_define){.name = name, .value = eq + 1};
            break;
        }
        case 'P':
            if (ndefs == 64)
                return usage("too many -D and -P options (at most 64)");
            memmove(defs + 1, defs, (size_t)ndefs * sizeof *defs);    /* files first: -D wins */
            defs[0] = (mrb_define){.file = optarg};
            ndefs++;
            break;
        case ':':
            snprintf(msg, sizeof msg, "option '%s' expects %s", argv[optind - 1],
                     optopt == 'j' || !strcmp(argv[optind - 1], "--jobs") ? "a number of processes"
                     : !strcmp(argv[optind - 1], "--table") ? "a CSV file of cases"
                     : !strcmp(argv[optind - 1], "--vary") ? "NAME=normal(R%) or NAME=uniform(R%)"
                     : optopt == 'o' || !strcmp(argv[optind - 1], "--output") ? "a folder"
                     : optopt == 'P' || !strcmp(argv[optind - 1], "--param") ? "a parameter file"
                     : optopt == 'D' || !strcmp(argv[optind - 1], "--define") ? "NAME=VALUE" : "a value");
            return usage(msg);
        case '?':
            if (optopt && optopt < 256)
                snprintf(msg, sizeof msg, "unknown option '-%c'", optopt);
            else
                snprintf(msg, sizeof msg, "unknown option '%s'", argv[optind - 1]);
            return usage(msg);
        default: {                           /* a limit */
            char *end;
            long v = strtol(optarg, &end, 10);
            if (v < 1 || *end || end == optarg) {
                snprintf(msg, sizeof msg, "--%s expects a whole number of at least 1", longopts[li].name);
                return usage(msg);
            }
            limits[o - O_LIMIT] = v;
        }
        }
    }
    char **pos = argv + optind;              /* the command and its arguments */
    int npos = argc - optind;
    cmd = npos ? pos[0] : NULL;
    file = npos > 1 ? pos[1] : NULL;
    if (cmd && !strcmp(cmd, "help"))
        return npos > 2 ? usage("too many arguments")
               : file   ? help_command(file)
                        : (fputs(usage_text, stdout), EXIT_OK);
    if (!cmd)
        return usage(NULL);
    static const char *const cmds[] = {"check", "matrices", "run",       "static", "modal",
                                       "transient", "statespace", "frequency", "draw", "regress", "study"};
    int c = -1;
    for (int i = 0; i < (int)(sizeof cmds / sizeof *cmds); i++)
        if (!strcmp(cmd, cmds[i]))
            c = i;
    if (c < 0) {
        fprintf(stderr, "mrb: unknown command '%s' (expected %s)\n", cmd, command_list);
        return EXIT_USAGE;
    }
    if (c == 9) {
        if (ndefs || outdir || draw_modes || table || ncases || nvary || jobs != 1)
            return usage("regress takes its overrides from the reference files ('define NAME VALUE') and writes "
                         "no results: -D, -P, -o, --modes and the study's options go with the other commands");
        if (npos < 2)
            return usage("regress expects a folder of models and reference files, or a reference file");
        return regress(pos + 1, npos - 1, (update ? MRB_REGRESS_UPDATE : 0) | (quiet ? MRB_REGRESS_QUIET : 0), limits);
    }
    if (npos > 2)
        return usage("too many arguments");
    if (update)
        return usage("--update goes with the command regress");
    if (!file)
        return usage("a model FILE is expected after the command");
    if (draw_modes && c != 8)
        return usage("--modes goes with the command draw");
    if ((table || ncases || nvary || jobs != 1) && c != 10)
        return usage("--table, --monte-carlo, --vary and -j go with the command study");
    if (c == 10 && !table == !ncases)
        return usage("mrb study takes either --table PARAMS.csv or --monte-carlo N");
    if (c == 10 && table && nvary)
        return usage("--vary goes with --monte-carlo, not with --table");
    int rank = 0, nranks = 1;
#ifdef HAVE_MPI
    /* under mpirun (Open MPI, or a PMI launcher), the ranks share the cases */
    int under_mpi = c == 10 && (getenv("OMPI_COMM_WORLD_SIZE") || getenv("PMI_SIZE") || getenv("PMIX_RANK"));
    if (under_mpi) {
        MPI_Init(&argc, &argv);
        MPI_Comm_rank(MPI_COMM_WORLD, &rank);
        MPI_Comm_size(MPI_COMM_WORLD, &nranks);
        if (rank)
            quiet = 1;                       /* rank 0 speaks and writes */
        if (nranks > 1)
            setenv("MRB_THREADS", "1", 0);   /* a rank a core: one thread each (mrb.1) */
    }
#endif

    int status = EXIT_OK;
    mrb_interrupt_install();
    mrb_diag *d = mrb_diag_new(stderr);
    for (int i = 0; i < MRB_NLIMITS; i++)
        if (limits[i])
            mrb_diag_set_limit(d, i, limits[i]);
    mrb_progress = !quiet;
    mrb_system sys = {0};
    char *dir = NULL;
    FILE *out = quiet ? fopen("/dev/null", "w") : stdout;
    if (!out)
        out = stdout;
    mrb_model *m = NULL;
    if (!strcmp(file, "-")) {                /* the model on standard input */
        size_t len = 0, cap = 65536;
        char *text = malloc(cap);
        size_t got;
        while (text && (got = fread(text + len, 1, cap - len, stdin)) > 0) {
            len += got;
            if (len == cap) {
                char *t = cap < ((size_t)1 << 30) ? realloc(text, cap *= 2) : NULL;
                if (!t) {
                    free(text);
                    text = NULL;
                }
                text = t;
            }
        }
        if (!text) {
            fprintf(stderr, "mrb: error: the model on standard input is too large\n");
            status = EXIT_MODEL;
            goto done;
        }
        m = mrb_parse_buffer("stdin", text, len, defs, ndefs, d);
        free(text);
        file = "stdin";                      /* its name in messages, and its default folder */
        if (!outdir)
            outdir = "stdin";
    } else
        m = mrb_parse_file(file, defs, ndefs, d);
    if (!m) {
        status = EXIT_MODEL;
        goto done;
    }
    if (mrb_assemble(m, &sys, d)) {
        status = EXIT_ANALYSIS;
        goto done;
    }
    if (c != 0 && (c != 2 || m->nanalysis > 0) && rank == 0) {
        dir = outdir ? strdup(outdir) : default_dir(file);
        struct stat st;
        if (dir && !outdir && lstat(dir, &st) == 0 && S_ISLNK(st.st_mode)) {
            /* a model archive could ship 'prism -> ../elsewhere' beside prism.mrb */
            mrb_error(d, mrb_noloc, "the default output folder '%s' is a symbolic link: results are written "
                      "only into a real folder (name one with -o)", dir);
            status = EXIT_OUTPUT;
            goto done;
        }
        if (!dir || mrb_mkdir_p(dir, d)) {
            status = EXIT_OUTPUT;
            goto done;
        }
        mrb_clean_stale(dir);
    }
    switch (c) {
    case 0:
        mrb_report_check(out, m, &sys);
        break;
    case 1:
        if (mrb_write_matrices(m, &sys, dir, d))
            status = EXIT_OUTPUT;
        else
            fprintf(out, "wrote %s/M.mtx, C.mtx, K.mtx, dofs.txt and matrices.mat (%ld DOFs)\n", dir, sys.n);
        break;
    case 2: {
        mrb_summary_open(m, &sys, mrb_report_check(out, m, &sys));
        if (!m->nanalysis)
            fprintf(out, "\nthe model declares no analysis: add 'analysis static', 'analysis modal' or "
                         "'analysis transient { end T }'\n");
        for (int i = 0; i < m->nanalysis; i++) {
            const mrb_analysis *a = &m->analysis[i];
            int rc = a->kind == MRB_AN_STATIC      ? mrb_run_static(out, m, &sys, a, dir, d)
                   : a->kind == MRB_AN_MODAL       ? mrb_run_modal(out, m, &sys, a, dir, d)
                   : a->kind == MRB_AN_TRANSIENT   ? mrb_run_transient(out, m, &sys, a, dir, d)
                   : a->kind == MRB_AN_RANDOM      ? mrb_run_random(out, m, &sys, a, dir, d)
                   : a->kind == MRB_AN_SPECTRUM    ? mrb_run_spectrum(out, m, &sys, a, dir, d)
                   : a->kind == MRB_AN_SENSITIVITY ? mrb_run_sensitivity(out, m, &sys, a, dir, d)
                   : a->kind == MRB_AN_OPTIMIZE    ? mrb_run_optimize(out, m, a, dir, d)
                                                   : mrb_run_frequency(out, m, &sys, a, dir, d);
            if (rc && status == EXIT_OK)
                status = rc == MRB_EOUTPUT ? EXIT_OUTPUT : EXIT_ANALYSIS;
            if (mrb_was_interrupted()) {
                fprintf(stderr, "mrb: interrupted: the analyses after this one are not run\n");
                break;
            }
        }
        if (mrb_summary_close(dir, d) && status == EXIT_OK)
            status = EXIT_OUTPUT;
        if (m->nanalysis && status == EXIT_OK)
            fprintf(out, "\nresults in %s/\n", dir);
        break;
    }
    case 3:
    case 4:
    case 5: {
        const mrb_analysis *a = NULL;
        int kind = c == 3 ? MRB_AN_STATIC : c == 4 ? MRB_AN_MODAL : MRB_AN_TRANSIENT;
        for (int i = 0; i < m->nanalysis && !a; i++)      /* the first of its kind */
            if (m->analysis[i].kind == kind)
                a = &m->analysis[i];
        if (c == 5 && !a) {
            fprintf(stderr, "mrb: %s declares no 'analysis transient { end T ... }'\n", file);
            status = EXIT_MODEL;
            break;
        }
        int rc = c == 3 ? mrb_run_static(out, m, &sys, a, dir, d)
               : c == 4 ? mrb_run_modal(out, m, &sys, a, dir, d)
                        : mrb_run_transient(out, m, &sys, a, dir, d);
        if (rc)
            status = rc == MRB_EOUTPUT ? EXIT_OUTPUT : EXIT_ANALYSIS;
        break;
    }
    case 7: {
        const mrb_analysis *a = NULL;
        for (int i = 0; i < m->nanalysis && !a; i++)
            if (m->analysis[i].kind == MRB_AN_FREQUENCY)
                a = &m->analysis[i];
        if (!a) {
            fprintf(stderr, "mrb: %s declares no 'analysis frequency { from F1 to F2 ... }'\n", file);
            status = EXIT_MODEL;
            break;
        }
        int rc = mrb_run_frequency(out, m, &sys, a, dir, d);
        if (rc)
            status = rc == MRB_EOUTPUT ? EXIT_OUTPUT : EXIT_ANALYSIS;
        break;
    }
    case 8: {
        int nm = draw_modes;
        if (nm < 0) {                        /* as many as the modal analysis reports, at most 24 */
            nm = 24;
            for (int i = 0; i < m->nanalysis; i++)
                if (m->analysis[i].kind == MRB_AN_MODAL) {
                    if (m->analysis[i].nmodes > 0)
                        nm = m->analysis[i].nmodes;
                    break;
                }
        }
        int rc = mrb_draw_model(out, m, &sys, dir, nm, d);
        if (rc)
            status = rc == MRB_EOUTPUT ? EXIT_OUTPUT : EXIT_ANALYSIS;
        break;
    }
    case 10:
        status = run_study(out, file, defs, ndefs, table, ncases, seed, vary, nvary, jobs, rank, nranks, dir, d);
        break;
    case 6: {
        int rc = mrb_write_statespace(m, &sys, dir, d);
        if (rc)
            status = rc == MRB_EOUTPUT ? EXIT_OUTPUT : EXIT_ANALYSIS;
        else
            fprintf(out, "wrote %s/A.mtx, B.mtx, C.mtx, D.mtx, states.txt, inputs.txt, outputs.txt and "
                         "statespace.mat (%ld states)\n", dir, 2 * sys.n);
        break;
    }
    }
done:
    if (out != stdout)
        fclose(out);
    if ((fflush(stdout) || ferror(stdout)) && status == EXIT_OK) {
        fprintf(stderr, "mrb: error: cannot write to standard output\n");
        status = EXIT_OUTPUT;
    }
    free(dir);
    mrb_system_free(&sys);
    mrb_model_free(&m);
    mrb_diag_free(&d);
#ifdef HAVE_MPI
    if (under_mpi)
        MPI_Finalize();
#endif
    return status;
}
