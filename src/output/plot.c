/* plot.c -- gnuplot scripts written next to the data, so a user can
 * restyle them, and gnuplot run on them without a shell.  Model text (the
 * title, names, the file name) enters a script only as a single-quoted
 * string made inert by mrb_gp_string; the figures are drawn under temporary
 * names and renamed when gnuplot has finished them. */
#include "config.h"
#include "mrb.h"
#include "base/util.h"
#include "output/out.h"
#include "model/model.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

/* Open dir/script, put its name without the extension in stem (the
 * figures are called after it), and write its first lines: what wrote it
 * from which data (csv, or NULL: inline), and the figures' suffix, empty
 * when run by hand, NAME.tmp.ID when run by mrb (mrb_gnuplot). */
static FILE *begin_script(mrb_out *o, const char *dir, const char *script, const char *csv, char *stem, size_t len,
                          mrb_diag *d)
{
    if (mrb_out_open_in(o, dir, script, d))
        return NULL;
    snprintf(stem, len, "%s", script);
    char *dot = strrchr(stem, '.');
    if (dot)
        *dot = '\0';
    fprintf(o->f, "# %s -- written by mrb%s%s; run 'gnuplot %s' here to redraw.\n", script, csv ? " from " : "",
            csv ? csv : "", script);
    fprintf(o->f, "if (!exists('mrb_suffix')) mrb_suffix = ''\n");
    return o->f;
}

/* Point the script at figure NAME.png (fmt 0) or NAME.svg (fmt 1). */
static void terminal(FILE *f, int fmt, int w, int h, const char *name)
{
    if (fmt == 0)
        fprintf(f, "\nset terminal pngcairo size %d,%d font ',11' noenhanced\nset output ", w, h);
    else
        fprintf(f, "\nset terminal svg size %d,%d font 'sans,11' background '#ffffff' noenhanced\nset output ", w, h);
    char file[700];
    snprintf(file, sizeof file, "%s.%s", name, fmt ? "svg" : "png");
    mrb_gp_string(f, file);
    fprintf(f, ".mrb_suffix\n");
}

/* A page or plot title: "TITLE: what", inert. */
static void title_of(FILE *f, const mrb_model *m, const char *fmt, const char *name)
{
    char what[600], full[1200];
    const char *title = m->title ? m->title : m->file;
    snprintf(what, sizeof what, fmt, name);
    if (strlen(title) + strlen(what) > 78) {      /* too wide for one line: the title above what it shows */
        snprintf(full, sizeof full, "%s:", title);
        mrb_gp_string(f, full);
        fputs(" . \"\\n\" . ", f);
        mrb_gp_string(f, what);
        return;
    }
    snprintf(full, sizeof full, "%s: %s", title, what);
    mrb_gp_string(f, full);
}

/* Figure NAME in format fmt as a page of panels (layout "3,2") under the
 * title "TITLE: what". */
static void begin_page(FILE *f, int fmt, int w, int h, const char *name, const char *layout, const mrb_model *m,
                       const char *what, const char *arg)
{
    terminal(f, fmt, w, h, name);
    fprintf(f, "set multiplot layout %s title ", layout);
    title_of(f, m, what, arg);
    fprintf(f, " font ',14'\n");
}

/* The windows of the loads' and the base's pulses, from their first
 * corner to their last, shaded in the plots. */
static void load_windows(FILE *f, const mrb_model *m)
{
    double t0[64], t1[64];
    int n = mrb_pulse_windows(m, t0, t1, 64);
    for (int k = 0; k < n && k < 64; k++)
        fprintf(f, "set object %d rect from %.9g, graph 0 to %.9g, graph 1 behind "
                   "fillcolor rgb '#fde3c8' fillstyle solid 1.0 noborder\n", k + 1, 1e3 * t0[k], 1e3 * t1[k]);
}

int mrb_plot_transient(const char *dir, const char *csv, const char *script, const mrb_model *m,
                       const mrb_analysis *a, const int *bodies, int nbodies, const int *col, mrb_diag *d)
{
    mrb_out o;
    char stem[256];
    FILE *f = begin_script(&o, dir, script, csv, stem, sizeof stem, d);
    if (!f)
        return -1;
    fprintf(f, "# One figure per body: translations in mm (left), rotations in mrad (right);\n"
               "# the shaded bands are the windows of the loads' and the base's pulses.\n");
    fprintf(f, "set datafile separator ','\nset grid\nset xlabel 'time [ms]'\n");
    load_windows(f, m);
    static const char *const lab[6] = {"x [mm]", "alpha [mrad]", "y [mm]", "beta [mrad]", "z [mm]", "gamma [mrad]"};
    static const int off[6] = {0, 3, 1, 4, 2, 5};
    for (int i = 0; i < nbodies; i++) {
        const char *name = m->body[bodies[i]].name;
        char fig[600];
        snprintf(fig, sizeof fig, "%s_%s", stem, name);
        for (int fmt = 0; fmt < 2; fmt++) {
            begin_page(f, fmt, 1400, 1000, fig, "3,2", m, "response of body %s", name);
            for (int p = 0; p < 6; p++) {
                fprintf(f, "set ylabel '%s'\nplot ", lab[p]);
                mrb_gp_string(f, csv);
                /* the file's unit ('units') back to SI, then mm or mrad */
                double sc = 1e3 * a->uscale[off[p] < 3 ? MRB_Q_DISP : MRB_Q_ANGLE];
                fprintf(f, " skip 1 using ($1*1e3):(column(%d)*%.12g) with lines linewidth 2 linecolor rgb '%s' "
                           "notitle\n", col[i] + off[p], sc, off[p] < 3 ? "#1f4e9c" : "#b03a2e");
            }
            fprintf(f, "unset multiplot\nset output\n");
        }
    }
    return mrb_out_commit(&o, d);
}

int mrb_draw(FILE *f, const char *dir, const char *script, mrb_diag *d)
{
    if (!mrb_plot) {
        fprintf(f, "  figures: run 'gnuplot %s' in %s\n", script, dir);
        return 0;
    }
    int rc = mrb_gnuplot(dir, script, d);
    if (rc == 0)
        fprintf(f, "  figures: %s/%s (PNG and SVG)\n", dir, script);
    return rc == -2 ? MRB_EOUTPUT : rc == -3 ? -1 : 0;
}

int mrb_draw_script(FILE *f, const char *dir, const char *script, int written, mrb_diag *d)
{
    if (written < 0)
        return MRB_EOUTPUT;
    return written > 0 ? 0 : mrb_draw(f, dir, script, d);
}

/* Is the figure at path complete: a PNG that ends with its IEND chunk, an
 * SVG that ends with </svg>?  A full disk leaves one cut short. */
static int complete(const char *path, const char *final)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return 0;
    char tail[64];
    size_t n = 0;
    if (fseek(f, -(long)sizeof tail, SEEK_END) != 0)
        rewind(f);
    n = fread(tail, 1, sizeof tail, f);
    fclose(f);
    size_t len = strlen(final);
    if (len > 4 && !strcmp(final + len - 4, ".png"))
        return n >= 12 && !memcmp(tail + n - 8, "IEND", 4);
    if (len > 4 && !strcmp(final + len - 4, ".svg")) {
        while (n && (tail[n - 1] == '\n' || tail[n - 1] == ' '))
            n--;
        return n >= 6 && !memcmp(tail + n - 6, "</svg>", 6);
    }
    return n > 0;
}

/* Rename every figure gnuplot drew into NAME.SUFFIX to NAME when all are
 * complete (ok != 0); remove them all otherwise.  -1 when one is not. */
static int settle(const char *dir, const char *suffix, int ok, mrb_diag *d)
{
    DIR *dp = opendir(dir);
    if (!dp)
        return ok ? -1 : 0;
    size_t ls = strlen(suffix);
    char **tmp = NULL;
    int n = 0, bad = 0;
    struct dirent *e;
    while ((e = readdir(dp))) {
        size_t l = strlen(e->d_name);
        if (l > ls && !strcmp(e->d_name + l - ls, suffix)) {
            tmp = mrb_xrealloc(tmp, (size_t)(n + 1) * sizeof *tmp);
            tmp[n++] = mrb_path_join(dir, e->d_name);
        }
    }
    closedir(dp);
    for (int i = 0; ok && !bad && i < n; i++) {
        struct stat st;
        char *final = mrb_xstrdup(tmp[i]);
        final[strlen(final) - ls] = '\0';
        if (lstat(tmp[i], &st) || !S_ISREG(st.st_mode) || !complete(tmp[i], final)) {
            mrb_error(d, mrb_noloc, "cannot write the figure '%s': gnuplot left it incomplete (is the disk full?)",
                      final);
            bad = 1;
        }
        free(final);
    }
    for (int i = 0; i < n; i++) {
        if (ok && !bad) {
            char *final = mrb_xstrdup(tmp[i]);
            final[strlen(final) - ls] = '\0';
            if (rename(tmp[i], final)) {    /* replaces a link at final; never follows it */
                mrb_error(d, mrb_noloc, "cannot write the figure '%s': %s", final, strerror(errno));
                bad = 1;
                unlink(tmp[i]);
            }
            free(final);
        } else
            unlink(tmp[i]);
        free(tmp[i]);
    }
    free(tmp);
    return bad ? -1 : 0;
}

int mrb_gnuplot(const char *dir, const char *script, mrb_diag *d)
{
    /* the figures go to NAME.tmp.PID.RANDOM: unguessable, so no link can be
       planted there, and known to the stale-file clean-up by their PID */
    unsigned rnd = (unsigned)time(NULL) ^ (unsigned)getpid() * 2654435761u;
    int ur = open("/dev/urandom", O_RDONLY);
    if (ur >= 0) {
        if (read(ur, &rnd, sizeof rnd) != (ssize_t)sizeof rnd)
            rnd ^= (unsigned)clock();
        close(ur);
    }
    char suffix[64], arg[96];
    snprintf(suffix, sizeof suffix, ".tmp.%ld.%08x", (long)getpid(), rnd);
    snprintf(arg, sizeof arg, "mrb_suffix='%s'", suffix);
    mrb_interrupt_begin();
    pid_t pid = fork();
    if (pid < 0) {
        mrb_interrupt_end();
        mrb_warning(d, mrb_noloc, "cannot start gnuplot: %s", strerror(errno));
        return -1;
    }
    if (pid == 0) {
        /* exec gives caught signals their default action back and keeps
           the ones the process ignores ignored */
        if (chdir(dir) == 0) {
            int null = open("/dev/null", O_RDWR);
            if (null >= 0) {                 /* its warnings (a flat curve) are noise here */
                dup2(null, STDIN_FILENO);
                dup2(null, STDERR_FILENO);
            }
            execlp("gnuplot", "gnuplot", "-e", arg, script, (char *)NULL);
        }
        _exit(127);
    }
    int st, waited;
    while ((waited = (int)waitpid(pid, &st, 0)) < 0 && errno == EINTR)
        ;
    int sig = mrb_interrupted();
    mrb_interrupt_end();
    if (waited < 0 || sig) {
        settle(dir, suffix, 0, d);
        if (sig)
            mrb_error(d, mrb_noloc, "interrupted while gnuplot drew %s/%s; the figures are not written", dir, script);
        return sig ? -3 : -2;
    }
    if (WIFEXITED(st) && WEXITSTATUS(st) == 127) {
        settle(dir, suffix, 0, d);
        mrb_warning(d, mrb_noloc, "gnuplot is not installed: the data and %s/%s are written; install the Debian "
                    "package gnuplot-nox and run 'gnuplot %s' in %s to draw the figures", dir, script, script, dir);
        return -1;
    }
    if (!WIFEXITED(st) || WEXITSTATUS(st)) {
        settle(dir, suffix, 0, d);
        mrb_warning(d, mrb_noloc, "gnuplot failed on %s/%s: run 'gnuplot %s' in %s to see why", dir, script, script,
                    dir);
        return -1;
    }
    return settle(dir, suffix, 1, d) ? -2 : 0;
}

/* modal.gp: the frequencies as a bar chart and the kinetic-energy
 * distribution as a heat map (DOFs down, modes across), data inline. */
int mrb_plot_modal(const char *dir, const char *script, const mrb_model *m, const mrb_modal *r, mrb_diag *d)
{
    if (r->n > 60 || r->nmodes > 60)
        return 1;                        /* a heat map of that size says nothing */
    mrb_out o;
    char stem[256], lab[300];
    FILE *f = begin_script(&o, dir, script, NULL, stem, sizeof stem, d);
    if (!f)
        return -1;
    fprintf(f, "# Left: natural frequencies.  Right: kinetic energy per DOF and mode, percent.\n");
    fprintf(f, "$F << EOD\n");
    for (int k = 0; k < r->nmodes; k++)
        fprintf(f, "%d %.9g\n", k + 1, r->freq[k]);
    fprintf(f, "EOD\n$E << EOD\n");
    for (long i = 0; i < r->n; i++) {
        for (int k = 0; k < r->nmodes; k++)
            fprintf(f, "%s%.4f", k ? " " : "", r->energy[(size_t)k * (size_t)r->n + (size_t)i]);
        fprintf(f, "\n");
    }
    fprintf(f, "EOD\n");
    int h = 300 + 22 * (int)r->n;
    for (int fmt = 0; fmt < 2; fmt++) {
        begin_page(f, fmt, 1400, h, stem, "1,2", m, "%s", "modes");
        fprintf(f, "set xlabel 'mode'\nset ylabel 'frequency [Hz]'\nset grid ytics\nset xrange [0.5:%g]\n"
                   "set yrange [0:*]\nset boxwidth 0.6\nset style fill solid 0.8\nset xtics 1\n"
                   "plot $F using 1:2 with boxes linecolor rgb '#1f4e9c' notitle, "
                   "$F using 1:2:(sprintf('%%.3g', $2)) with labels offset 0,0.8 notitle\n",
                r->nmodes + 0.5);
        fprintf(f, "unset grid\nset xrange [-0.5:%g]\nset yrange [%g:-0.5]\nset cbrange [0:100]\n"
                   "set cblabel 'kinetic energy [%%]'\nset palette defined (0 '#ffffff', 20 '#fde3c8', "
                   "60 '#e8743b', 100 '#8c1d18')\nset xlabel 'mode, frequency [Hz]' offset 0,-1.2\nset ylabel ''\n",
                r->nmodes - 0.5, r->n - 0.5);
        fprintf(f, "set xtics (");
        for (int k = 0; k < r->nmodes; k++)
            fprintf(f, "%s\"%d\\n%.3g\" %d", k ? ", " : "", k + 1, r->freq[k], k);
        fprintf(f, ")\nset ytics (");
        for (long i = 0; i < r->n; i++) {
            fprintf(f, "%s", i ? ", " : "");
            mrb_gp_string(f, mrb_dof_label(m, i, lab, sizeof lab));
            fprintf(f, " %ld", i);
        }
        fprintf(f, ")\nplot $E matrix with image notitle, $E matrix using 1:2:($3 >= 0.5 ? sprintf('%%.0f', $3) : '') "
                   "with labels font ',9' notitle\nunset multiplot\nset output\n"
                   "set xtics autofreq\nset ytics autofreq\n");
    }
    return mrb_out_commit(&o, d);
}

/* frequency.gp: per body, amplitudes (log scale) and phases of the
 * translations and the rotations against frequency. */
int mrb_plot_frequency(const char *dir, const char *csv, const char *script, const mrb_model *m,
                       const int *bodies, int nbodies, const mrb_analysis *a, const double *peak, int tcol,
                       mrb_diag *d)
{
    int logx = a->logspace;
    mrb_out o;
    char stem[256];
    FILE *f = begin_script(&o, dir, script, csv, stem, sizeof stem, d);
    if (!f)
        return -1;
    fprintf(f, "set datafile separator ','\nset grid\nset xlabel 'frequency [Hz]'\n%sset xrange [%.9g:%.9g]\n",
            logx ? "set logscale x\n" : "", a->f_from, a->f_to);
    static const char *const name[6] = {"x", "y", "z", "alpha", "beta", "gamma"};
    static const char *const color[3] = {"#1f4e9c", "#b03a2e", "#2e8b57"};
    for (int i = 0; i < nbodies; i++) {
        const char *b = m->body[bodies[i]].name;
        int w = a->out_complex ? 4 : 2;          /* columns per output: amplitude, phase (real, imaginary) */
        int c0 = 2 + 6 * w * i;                  /* amplitude of x; phase is the next column */
        char fig[600];
        snprintf(fig, sizeof fig, "%s_%s", stem, b);
        for (int fmt = 0; fmt < 2; fmt++) {
            begin_page(f, fmt, 1400, 900, fig, "2,2", m, "frequency response of body %s", b);
            for (int panel = 0; panel < 4; panel++) {
                int rot = panel % 2, phase = panel / 2, any = 0;
                for (int j = 0; j < 3; j++)
                    any |= peak[6 * i + 3 * rot + j] > 0;
                char yl[80];
                snprintf(yl, sizeof yl, "amplitude [%s]", a->uname[rot ? MRB_Q_ANGLE : MRB_Q_DISP]);
                fprintf(f, "%s\nset ylabel ", phase ? "unset logscale y\nset yrange [-180:180]\nset ytics 90"
                                                   : "set logscale y\nset autoscale y\nset ytics auto");
                mrb_gp_string(f, phase ? "phase [deg]" : yl);
                fprintf(f, "\n");
                if (!any) {                      /* nothing moves: gnuplot cannot plot an empty log axis */
                    fprintf(f, "unset logscale y\nset yrange [-1:1]\nset label 1 'no response' at graph 0.5, 0.5 "
                               "center\nplot 1/0 notitle\nunset label 1\n");
                    continue;
                }
                fprintf(f, "plot ");
                for (int j = 0; j < 3; j++) {
                    int ca = c0 + w * (3 * rot + j);   /* amplitude; the phase is the next column */
                    /* a DOF that does not move has no phase, and log axes take no zeros */
                    fprintf(f, "%s", j ? ", " : "");
                    mrb_gp_string(f, csv);
                    fprintf(f, " skip 1 using 1:(column(%d) > 0 ? column(%d) : 1/0) with lines linewidth 2 "
                               "linecolor rgb '%s' title '%s'", ca, ca + phase, color[j], name[3 * rot + j]);
                }
                fprintf(f, "\n");
            }
            fprintf(f, "unset multiplot\nset output\n");
        }
        if (!tcol)
            continue;
        /* transmissibility from the base, with the line T = 1 marked */
        snprintf(fig, sizeof fig, "transmissibility_%s", b);
        for (int fmt = 0; fmt < 2; fmt++) {
            terminal(f, fmt, 1000, 700, fig);
            fprintf(f, "set title ");
            title_of(f, m, "transmissibility from the base to body %s", b);
            fprintf(f, " font ',14'\n"
                       "set logscale y\nset autoscale y\nset ytics auto\nset ylabel 'transmissibility |X| / |base| along the same axis'\n"
                       "plot 1 with lines dashtype 2 linewidth 2 linecolor rgb '#555555' title 'T = 1'");
            for (int j = 0; j < 3; j++) {                /* every direct term: the matrix is not the input */
                {
                    fprintf(f, ", ");
                    mrb_gp_string(f, csv);
                    fprintf(f, " skip 1 using 1:(column(%d) > 0 ? column(%d) : 1/0) with lines linewidth 2 "
                               "linecolor rgb '%s' title '%s from the base along %s'", tcol + 18 * i + 4 * j,
                            tcol + 18 * i + 4 * j, color[j], name[j], name[j]);
                }
            }
            fprintf(f, "\nset output\nunset title\n");
        }
    }
    return mrb_out_commit(&o, d);
}

int mrb_plot_random(const char *dir, const char *csv, const char *script, const mrb_model *m, const mrb_analysis *a,
                    int ncol, const char *const *label, const int *kind, const double *rms, const double *peak,
                    mrb_diag *d)
{
    static const char *const color[8] = {"#1f4e9c", "#b03a2e", "#2e8b57", "#8e44ad", "#d35400", "#16a085",
                                         "#7f8c8d", "#2c3e50"};
    const double g2 = MRB_GN * MRB_GN;
    mrb_out o;
    char stem[256];
    FILE *f = begin_script(&o, dir, script, csv, stem, sizeof stem, d);
    if (!f)
        return -1;
    int nin = a->nrin, base = 0, load = 0, nacc = 0, nforce = 0;
    for (int k = 0; k < nin; k++) {
        base |= a->rin[k].axis >= 0;
        load |= a->rin[k].axis < 0;
    }
    for (int i = 0; i < ncol; i++) {
        nacc += kind[i] == MRB_RO_ACCEL && rms[i] > 0;
        nforce += (kind[i] == MRB_RO_FORCE || kind[i] == MRB_RO_GROUND) && rms[i] > 0;
    }
    int panels = 1 + (nacc > 0) + (nforce > 0);
    fprintf(f, "# The input PSDs (top), then the response PSDs of the translational\n"
               "# accelerations and of the mounts' forces, log-log, with each curve's RMS in\n"
               "# its legend (at most 8 curves a panel: the CSV has every output).\n");
    fprintf(f, "set datafile separator ','\nset grid\nset logscale xy\nset xrange [%.9g:%.9g]\n"
               "set format y '%%.0e'\nset key outside right top\nset lmargin at screen 0.09\n"
               "set rmargin at screen 0.70\n", a->f_from, a->f_to);
    for (int fmt = 0; fmt < 2; fmt++) {
        char what[100];
        snprintf(what, sizeof what, "random vibration, %.6g to %.6g Hz", a->f_from, a->f_to);
        terminal(f, fmt, 1200, 320 * panels + 80, stem);
        fprintf(f, "set multiplot layout %d,1 title ", panels);
        title_of(f, m, "%s", what);
        fprintf(f, " font ',14'\nunset xlabel\nset ylabel '%s'\nset autoscale y\nplot ",
                base && load ? "input PSD [gn^2/Hz; loads N^2/Hz]" : base ? "input PSD [gn^2/Hz]"
                                                                       : "input PSD [N^2/Hz, (N*m)^2/Hz]");
        for (int k = 0; k < nin; k++) {
            char t[300];
            double r = sqrt(mrb_psd_area(a, k, a->f_from, a->f_to));
            if (a->rin[k].axis >= 0)
                snprintf(t, sizeof t, "base %s: %.4g gn RMS", a->rin[k].name, r / MRB_GN);
            else
                snprintf(t, sizeof t, "%s: %.4g %s RMS", a->rin[k].name, r, a->rin[k].moment ? "N*m" : "N");
            fprintf(f, "%s", k ? ", " : "");
            mrb_gp_string(f, csv);
            fprintf(f, " skip 1 using 1:(column(%d)/%.10g) with lines linewidth 2 linecolor rgb '%s' title ", 2 + k,
                    a->rin[k].axis >= 0 ? g2 : 1.0, color[k % 8]);
            mrb_gp_string(f, t);
        }
        fprintf(f, "\n");
        for (int pass = 0; pass < 2; pass++) {
            if (!(pass ? nforce : nacc))
                continue;
            /* the largest PSD drawn sets the range, to eight decades below it */
            if (pass == 1 || !nforce)
                fprintf(f, "set xlabel 'frequency [Hz]'\n");
            fprintf(f, "set ylabel '%s'\n", pass ? "force PSD [N^2/Hz]" : "acceleration PSD [gn^2/Hz]");
            /* the panel's curves: the force on the ground first, then the
               largest RMS first, eight at most */
            int sel[8], ns = 0;
            for (int i = 0; i < ncol; i++) {
                int k = kind[i];
                if (!(rms[i] > 0) || (pass ? (k != MRB_RO_FORCE && k != MRB_RO_GROUND) : k != MRB_RO_ACCEL))
                    continue;
                double key = (k == MRB_RO_GROUND ? 1e300 : rms[i]);
                int at = ns < 8 ? ns++ : 8;
                while (at > 0 && (kind[sel[at - 1]] == MRB_RO_GROUND ? 1e300 : rms[sel[at - 1]]) < key) {
                    if (at < 8)
                        sel[at] = sel[at - 1];
                    at--;
                }
                if (at < 8)
                    sel[at] = i;
            }
            double top = 0;
            for (int q = 0; q < ns; q++)
                top = fmax(top, peak[sel[q]] / (pass ? 1 : g2));
            fprintf(f, "set yrange [%.6g:%.6g]\n", top * 1e-8, top * 3);
            for (int q = 0; q < ns; q++) {
                int i = sel[q];
                char t[500];
                const char *lab = label[i];
                if (pass)
                    snprintf(t, sizeof t, "%s: %.4g N RMS", lab, rms[i]);
                else
                    snprintf(t, sizeof t, "%s: %.4g gn RMS", lab, rms[i] / MRB_GN);
                fprintf(f, "%s", q ? ", " : "plot ");
                mrb_gp_string(f, csv);
                int cc = 2 + nin + i;
                fprintf(f, " skip 1 using 1:(column(%d) > 0 ? column(%d)/%.10g : 1/0) with lines linewidth 2 "
                           "linecolor rgb '%s' title ", cc, cc, pass ? 1.0 : g2, color[q % 8]);
                mrb_gp_string(f, t);
            }
            fprintf(f, "\n");
        }
        fprintf(f, "unset multiplot\nset output\n");
    }
    return mrb_out_commit(&o, d);
}

int mrb_plot_srs(const char *dir, const char *csv, const char *script, const mrb_model *m, const mrb_analysis *a,
                 int nsig, const char *const *label, const int *kind, const double *peak, double q, mrb_diag *d)
{
    static const char *const color[8] = {"#1f4e9c", "#b03a2e", "#2e8b57", "#8e44ad", "#d35400", "#16a085",
                                         "#7f8c8d", "#2c3e50"};
    mrb_out o;
    char stem[256];
    FILE *f = begin_script(&o, dir, script, csv, stem, sizeof stem, d);
    if (!f)
        return -1;
    fprintf(f, "# The maximax shock response spectra (peak absolute acceleration of an SDOF\n"
               "# of quality factor Q against its natural frequency), in gn: the base input\n"
               "# dashed, the responses solid, the fragility curve black (at most 8 curves;\n"
               "# the CSV has every spectrum, primary and residual, positive and negative).\n");
    fprintf(f, "set datafile separator ','\nset grid\nset logscale xy\nset xrange [%.9g:%.9g]\n"
               "set xlabel 'natural frequency [Hz]'\nset ylabel 'peak acceleration [gn]'\nset key outside right top\n"
               "set rmargin at screen 0.72\n", a->srs_from, a->srs_to);
    int ncol = 1 + 5 * nsig + (a->nfrag ? 1 : 0);
    for (int fmt = 0; fmt < 2; fmt++) {
        terminal(f, fmt, 1100, 650, stem);
        char what[120];
        if (a->loads)
            snprintf(what, sizeof what, "shock response spectra, Q = %g (loads %.60s)", q, a->loads);
        else
            snprintf(what, sizeof what, "shock response spectra, Q = %g", q);
        fprintf(f, "set title ");
        title_of(f, m, "%s", what);
        fprintf(f, " font ',14'\nplot ");
        int n = 0;
        for (int s = 0; s < nsig && n < 8; s++) {
            if (!(peak[s] > 0))
                continue;
            char t[300];
            snprintf(t, sizeof t, "%s%s: %.4g gn peak", label[s], kind[s] == 0 ? " (input)" : "", peak[s] / MRB_GN);
            fprintf(f, "%s", n ? ", " : "");
            mrb_gp_string(f, csv);
            fprintf(f, " skip 1 using 1:(column(%d) > 0 ? column(%d)/%.10g : 1/0) with lines linewidth 2 "
                       "dashtype %d linecolor rgb '%s' title ", 2 + 5 * s, 2 + 5 * s, MRB_GN, kind[s] == 0 ? 2 : 1,
                    color[n % 8]);
            mrb_gp_string(f, t);
            n++;
        }
        if (a->nfrag) {
            fprintf(f, "%s", n ? ", " : "");
            mrb_gp_string(f, csv);
            fprintf(f, " skip 1 using 1:(column(%d)/%.10g) with lines linewidth 3 linecolor rgb '#000000' "
                       "title 'fragility'", ncol, MRB_GN);
            n++;
        }
        if (!n)
            fprintf(f, "1/0 notitle");
        fprintf(f, "\nset output\nunset title\n");
    }
    return mrb_out_commit(&o, d);
}
