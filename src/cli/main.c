/* main.c -- the mrb command line: parses arguments, calls the library and
 * maps results to exit statuses.  Everything else lives in libmrb. */
#include "config.h"
#include "mrb.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

enum { EXIT_OK = 0, EXIT_ANALYSIS = 1, EXIT_USAGE = 2, EXIT_MODEL = 3, EXIT_OUTPUT = 4 };

static const char usage_text[] =
    "usage: mrb [options] COMMAND FILE\n"
    "\n"
    "commands:\n"
    "  check FILE      parse and validate; print mass properties, mount axes and stiffness,\n"
    "                  the DOF count and the rigid-body modes the supports leave\n"
    "  matrices FILE   write M, C, K (Matrix Market) and dofs.txt to the output folder\n"
    "  run FILE        the check summary, then every analysis the file declares\n"
    "  static FILE     static deflection under gravity and the loads at t = 0 (or at the\n"
    "                  time of the file's 'analysis static { time T }')\n"
    "  modal FILE      natural frequencies, mode shapes and kinetic energy distribution\n"
    "  transient FILE  the time response of the file's 'analysis transient'\n"
    "  statespace FILE A, B, C, D of the first-order form (Matrix Market and statespace.mat)\n"
    "  frequency FILE  the steady-state response of the file's 'analysis frequency'\n"
    "\n"
    "options:\n"
    "  -D NAME=VALUE   override 'let NAME' (VALUE is an expression, e.g. -D kz=600kN/m)\n"
    "  -P FILE         override lets from a parameter file of 'let NAME = VALUE' lines\n"
    "                  (-D wins over it); also --param FILE\n"
    "  -o DIR          output folder (default: the model's file name without .mrb)\n"
    "  -q              print only errors\n"
    "  --no-plot       write the gnuplot scripts but do not run gnuplot\n"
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
    "exit status: 0 ok, 1 an analysis failed or was interrupted, 2 usage error,\n"
    "  3 model error, 4 cannot write output, 5 out of memory\n";

/* The options that raise a limit of the library. */
typedef struct limit_opt {
    const char *name;
    int which;
} limit_opt;

static const limit_opt *limit_option(const char *a)
{
    static const limit_opt opts[] = {
        {"--max-bodies", MRB_LIMIT_BODIES},       {"--max-iterations", MRB_LIMIT_ITERATIONS},
        {"--max-evaluations", MRB_LIMIT_EVALUATIONS}, {"--max-includes", MRB_LIMIT_INCLUDES},
        {"--max-output", MRB_LIMIT_OUTPUT_MB},
    };
    for (size_t i = 0; i < sizeof opts / sizeof opts[0]; i++)
        if (!strcmp(a, opts[i].name))
            return &opts[i];
    return NULL;
}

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

/* Copy of s[0..n) without surrounding blanks. */
static char *trimmed(const char *s, size_t n)
{
    while (n && (*s == ' ' || *s == '\t'))
        s++, n--;
    while (n && (s[n - 1] == ' ' || s[n - 1] == '\t'))
        n--;
    return strndup(s, n);
}

int main(int argc, char **argv)
{
    mrb_define defs[64];
    int ndefs = 0, quiet = 0;
    long limits[MRB_NLIMITS] = {0};          /* 0: the library's default */
    const char *cmd = NULL, *file = NULL, *outdir = NULL;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            fputs(usage_text, stdout);
            return EXIT_OK;
        }
        if (!strcmp(a, "--version")) {
            printf("mrb %s\n", PACKAGE_VERSION);
            return EXIT_OK;
        }
        if (!strcmp(a, "-q"))
            quiet = 1;
        else if (!strcmp(a, "--no-plot"))
            mrb_plot = 0;
        else if (limit_option(a)) {
            const limit_opt *o = limit_option(a);
            char *end;
            long v = i + 1 < argc ? strtol(argv[++i], &end, 10) : 0;
            if (v < 1 || *end) {
                char msg[80];
                snprintf(msg, sizeof msg, "%s expects a whole number of at least 1", o->name);
                return usage(msg);
            }
            limits[o->which] = v;
        }
        else if (!strncmp(a, "-D", 2)) {
            const char *def = a[2] ? a + 2 : (i + 1 < argc ? argv[++i] : NULL);
            const char *eq = def ? strchr(def, '=') : NULL;
            if (!eq || eq == def)
                return usage("-D expects NAME=VALUE");
            if (ndefs == 64)
                return usage("too many -D and -P options (at most 64)");
            char *name = trimmed(def, (size_t)(eq - def));
            if (!name[0]) {
                free(name);
                return usage("-D expects NAME=VALUE");
            }
            defs[ndefs].name = name;
            defs[ndefs].value = eq + 1;
            defs[ndefs].used = 0;
            defs[ndefs].file = NULL;
            ndefs++;
        } else if (!strcmp(a, "-P") || !strcmp(a, "--param")) {
            if (i + 1 >= argc)
                return usage("-P expects a parameter file");
            if (ndefs == 64)
                return usage("too many -D and -P options (at most 64)");
            memmove(defs + 1, defs, (size_t)ndefs * sizeof *defs);    /* files first: -D wins */
            defs[0] = (mrb_define){ .file = argv[++i] };
            ndefs++;
        } else if (!strcmp(a, "-o")) {
            if (i + 1 >= argc)
                return usage("-o expects a folder");
            outdir = argv[++i];
        } else if (a[0] == '-' && a[1])
            return usage("unknown option");
        else if (!cmd)
            cmd = a;
        else if (!file)
            file = a;
        else
            return usage("too many arguments");
    }
    if (!cmd)
        return usage(NULL);
    static const char *const cmds[] = {"check", "matrices", "run", "static", "modal", "transient", "statespace",
                                       "frequency"};
    int c = -1;
    for (int i = 0; i < 8; i++)
        if (!strcmp(cmd, cmds[i]))
            c = i;
    if (c < 0) {
        fprintf(stderr, "mrb: unknown command '%s' (expected check, matrices, run, static, modal, transient, statespace or frequency)\n", cmd);
        return EXIT_USAGE;
    }
    if (!file)
        return usage("a model FILE is expected after the command");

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
    mrb_model *m = mrb_parse_file(file, defs, ndefs, d);
    if (!m) {
        status = EXIT_MODEL;
        goto done;
    }
    if (mrb_assemble(m, &sys, d)) {
        status = EXIT_ANALYSIS;
        goto done;
    }
    if (c != 0 && (c != 2 || m->nanalysis > 0)) {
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
            fprintf(out, "wrote %s/M.mtx, C.mtx, K.mtx and dofs.txt (%ld DOFs)\n", dir, sys.n);
        break;
    case 2: {
        mrb_report_check(out, m, &sys);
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
                                                   : mrb_run_frequency(out, m, &sys, a, dir, d);
            if (rc && status == EXIT_OK)
                status = rc == MRB_EOUTPUT ? EXIT_OUTPUT : EXIT_ANALYSIS;
            if (mrb_was_interrupted()) {
                fprintf(stderr, "mrb: interrupted: the analyses after this one are not run\n");
                break;
            }
        }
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
    for (int i = 0; i < ndefs; i++)
        free((char *)defs[i].name);
    return status;
}
