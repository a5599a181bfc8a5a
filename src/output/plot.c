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

/* Point the script at figure NAME.png (fmt 0), NAME.svg (1) or the animated NAME.gif (2). */
void mrb_gp_terminal(FILE *f, int fmt, int w, int h, const char *name)
{
    if (fmt == 0)
        fprintf(f, "\nset terminal pngcairo size %d,%d font ',11' noenhanced\nset output ", w, h);
    else if (fmt == 1)
        fprintf(f, "\nset terminal svg size %d,%d font 'sans,11' background '#ffffff' noenhanced\nset output ", w, h);
    else
        fprintf(f, "\nset terminal gif animate delay 8 loop 0 size %d,%d font ',11' noenhanced\nset output ", w, h);
    char file[700];
    snprintf(file, sizeof file, "%s.%s", name, fmt == 0 ? "png" : fmt == 1 ? "svg" : "gif");
    mrb_gp_string(f, file);
    fprintf(f, ".mrb_suffix\n");
}

/* The characters (not bytes) of UTF-8 text s[0..n). */
static size_t chars(const char *s, size_t n)
{
    size_t k = 0;
    for (size_t i = 0; i < n; i++)
        k += ((unsigned char)s[i] & 0xC0) != 0x80;
    return k;
}

/* s wrapped by words into lines of at most maxc characters (a word longer
 * than a line is cut), at most maxl of them, the last shortened to end in
 * "..." when the text goes on: each line an inert string, joined by "\n"
 * (after a join when more is true).  Returns the lines written. */
static int wrap(FILE *f, const char *s, size_t maxc, int maxl, int more)
{
    int nl = 0;
    char *line = mrb_xmalloc(strlen(s) + 4);
    while (*s) {
        while (*s == ' ')
            s++;
        if (!*s)
            break;
        const char *q = s;                 /* q: maxc characters on, or the end */
        for (size_t k = 0; *q && k < maxc; k++)
            do
                q++;
            while (((unsigned char)*q & 0xC0) == 0x80);
        const char *cut = q;
        if (*q && *q != ' ') {             /* inside a word: break at the last blank before it */
            const char *b = q;
            while (b > s && b[-1] != ' ')
                b--;
            if (b > s)
                cut = b;
        }
        size_t n = (size_t)(cut - s);
        while (n && s[n - 1] == ' ')
            n--;
        const char *rest = cut;
        while (*rest == ' ')
            rest++;
        memcpy(line, s, n);
        line[n] = '\0';
        if (nl == maxl - 1 && *rest) {     /* the last line allowed: say that the text goes on */
            while (n && chars(line, n) > maxc - 3)
                do
                    n--;
                while (n && ((unsigned char)line[n] & 0xC0) == 0x80);
            while (n && line[n - 1] == ' ')
                n--;
            memcpy(line + n, "...", 4);
            rest = "";
        }
        fputs(nl || more ? " . \"\\n\" . " : "", f);
        mrb_gp_string(f, line);
        nl++;
        s = rest;
    }
    free(line);
    return nl;
}

/* The characters of a line of a title in font 14 on a figure w pixels
 * wide: about 9 pixels each, at most 78 for the eye. */
static size_t title_width(int w)
{
    int c = (w - 60) / 9;
    return c > 78 ? 78 : c < 20 ? 20 : (size_t)c;
}

/* A page or plot title on a figure w pixels wide, its lines returned: "TITLE: what" on one
 * line when it fits, else the title wrapped by words (three lines at most)
 * above what the figure shows, inert. */
int mrb_gp_title(FILE *f, const mrb_model *m, const char *fmt, const char *name, int w)
{
    int nl = 1;
    char what[600];
    const char *title = m->title ? m->title : m->file;
    snprintf(what, sizeof what, fmt, name);
    size_t maxc = title_width(w), lt = strlen(title), lw = strlen(what);
    char *full = mrb_xmalloc(lt + lw + 3);
    if (chars(title, lt) + 2 + chars(what, lw) <= maxc) {
        sprintf(full, "%s: %s", title, what);
        mrb_gp_string(f, full);
    } else {                              /* too wide for one line: the title above what it shows */
        sprintf(full, "%s:", title);
        nl = wrap(f, full, maxc, 3, 0);
        nl += wrap(f, what, maxc, 2, nl > 0);
    }
    free(full);
    return nl;
}

/* Figure NAME in format fmt as a page of panels (layout "3,2") under the
 * title "TITLE: what". */
static void begin_page(FILE *f, int fmt, int w, int h, const char *name, const char *layout, const mrb_model *m,
                       const char *what, const char *arg)
{
    mrb_gp_terminal(f, fmt, w, h, name);
    fprintf(f, "set multiplot layout %s title ", layout);
    mrb_gp_title(f, m, what, arg, w);
    fprintf(f, " font ',14'\n");
}

/* The page of figure STEM-suffix in format fmt: rows x cols panels,
 * h pixels high, under the title "TITLE: what". */
static void grid_page(FILE *f, int fmt, const char *stem, const char *suffix, int rows, int cols, int h,
                      const mrb_model *m, const char *what)
{
    char fig[600], layout[32];
    snprintf(fig, sizeof fig, "%s-%s", stem, suffix);
    snprintf(layout, sizeof layout, "%d,%d", rows, cols);
    begin_page(f, fmt, 1400, h, fig, layout, m, "%s", what);
}

/* The shading of the loads' pulses and of the base's, and their legend. */
static const char *const window_color[2] = {"#fde3c8", "#d5e5f5"};
static const char *const window_title[2] = {"load pulse", "base pulse"};

/* The windows of the loads' and the base's pulses, from their first
 * corner to their last, shaded in the plots (the loads' orange, the
 * base's blue).  Returns which there are: 1 loads', 2 the base's. */
static int load_windows(FILE *f, const mrb_model *m)
{
    double t0[64], t1[64];
    int base[64], kinds = 0;
    int n = mrb_pulse_windows(m, t0, t1, base, 64);
    for (int k = 0; k < n && k < 64; k++) {
        fprintf(f, "set object %d rect from %.9g, graph 0 to %.9g, graph 1 behind "
                   "fillcolor rgb '%s' fillstyle solid 1.0 noborder\n", k + 1, 1e3 * t0[k], 1e3 * t1[k],
                window_color[base[k]]);
        kinds |= 1 << base[k];
    }
    return kinds;
}

/* The legend's entries of the shaded windows (kinds from load_windows),
 * after the curves of a plot command. */
static void window_keys(FILE *f, int kinds)
{
    for (int b = 0; b < 2; b++)
        if (kinds & 1 << b)
            fprintf(f, ", keyentry with boxes fillcolor rgb '%s' fillstyle solid 1.0 noborder title '%s'",
                    window_color[b], window_title[b]);
}

/* One curve of a time history: column col of csv times scale, in color,
 * titled title (NULL: none), after a comma unless it is the first. */
static void time_curve(FILE *f, const char *csv, int first, int col, double scale, const char *color,
                       const char *title)
{
    fputs(first ? "plot " : ", ", f);
    mrb_gp_string(f, csv);
    fprintf(f, " skip 1 using ($1*1e3):(column(%d)*%.12g) with lines linewidth 2 linecolor rgb '%s' ", col, scale,
            color);
    if (title)
        fprintf(f, "title '%s'", title);
    else
        fputs("notitle", f);
}

/* The legend of a page: at its top right corner, beside the title (two
 * rows, so that it stays above the plots of a page of one row). */
static void corner_key(FILE *f)
{
    fputs("set key at screen 0.995, 0.995 right top vertical maxrows 2 samplen 2\n", f);
}

int mrb_plot_transient(const char *dir, const char *csv, const char *script, const mrb_model *m,
                       const mrb_analysis *a, const mrb_tplot *t, mrb_diag *d)
{
    mrb_out o;
    char stem[256];
    FILE *f = begin_script(&o, dir, script, csv, stem, sizeof stem, d);
    if (!f)
        return -1;
    fprintf(f, "# One figure per body: translations in mm and rotations in mrad, then (when written)\n"
               "# the velocities and the accelerations in the units of the CSV, in columns of panels;\n"
               "# one figure of the output points and one of the mounts' forces.  The shaded bands are\n"
               "# the windows of the loads' pulses (orange) and the base's (blue).\n");
    fprintf(f, "set datafile separator ','\nset grid\nset xlabel 'time [ms]'\nunset key\n");
    int kinds = load_windows(f, m);
    static const char *const dof[6] = {"x", "y", "z", "alpha", "beta", "gamma"};
    static const char *const tick[3] = {"", "'", "''"};
    static const char *const xyz_color[3] = {"#1f4e9c", "#b03a2e", "#2e8b57"};
    static const int qty[3][2] = {{MRB_Q_DISP, MRB_Q_ANGLE}, {MRB_Q_VEL, MRB_Q_AVEL}, {MRB_Q_ACC, MRB_Q_AACC}};
    int ngroup = 1 + (t->nbody && t->col[1][0]) + (t->nbody && t->col[2][0]);
    char fig[600], lab[300], layout[32];
    for (int i = 0; i < t->nbody; i++) {
        const mrb_body *bd = &m->body[t->body[i]];
        const char *name = bd->name;
        /* a curve below 1e-9 of the body's largest motion of its kind (the
           rotations times the body's radius of gyration) is roundoff, as a
           symmetric model's rotations are: drawn on a fixed scale and said
           so, not blown up into waves of 1e-13 */
        double rg = bd->mass > 0 ? sqrt((bd->pr->J[0] + bd->pr->J[4] + bd->pr->J[8]) / bd->mass) : 1,
               big[3] = {0, 0, 0};
        for (int g = 0; t->peak && g < 3; g++)
            for (int k = 0; k < 6 && t->col[g][i]; k++)
                big[g] = fmax(big[g], t->peak[t->col[g][i] + k - 2] * (k >= 3 ? rg : 1));
        snprintf(fig, sizeof fig, "%s_%s", stem, name);
        snprintf(layout, sizeof layout, "3,%d", 2 * ngroup);
        for (int fmt = 0; fmt < 2; fmt++) {
            begin_page(f, fmt, 800 + 600 * ngroup, 1000, fig, layout, m, "response of body %s", name);
            for (int j = 0; j < 3; j++)          /* a row an axis: its translation and its rotation a group */
                for (int g = 0; g < 3; g++)
                    for (int r = 0; r < 2 && t->col[g][i]; r++) {
                        int q = qty[g][r];
                        /* the displacements in mm and mrad, the rest in the file's units */
                        double sc = g ? 1 : 1e3 * a->uscale[q];
                        snprintf(lab, sizeof lab, "%s%s [%s]", dof[3 * r + j], tick[g], g ? a->uname[q] : r ? "mrad" : "mm");
                        fputs("set ylabel ", f);
                        mrb_gp_string(f, lab);
                        fputc('\n', f);
                        int first = kinds && j == 0 && g == 0 && r == 0, col = t->col[g][i] + 3 * r + j;
                        double pk = t->peak ? t->peak[col - 2] : 1;
                        int noise = t->peak && big[g] > 0 && pk * (r ? rg : 1) <= 1e-9 * big[g];
                        if (noise)
                            fprintf(f, "set yrange [-1:1]\nset label 2 '%s' at graph 0.5, 0.85 center\n",
                                    pk > 0 ? "roundoff only: below 1e-9 of the largest motion" : "no motion");
                        if (first)
                            corner_key(f);
                        time_curve(f, csv, 1, col, sc, r ? "#b03a2e" : "#1f4e9c", NULL);
                        if (first)
                            window_keys(f, kinds);
                        fputs(first ? "\nunset key\n" : "\n", f);
                        if (noise)
                            fputs("set autoscale y\nunset label 2\n", f);
                    }
            fprintf(f, "unset multiplot\nset output\n");
        }
    }
    if (t->npoint) {                             /* a row a point: its motion, then its acceleration */
        int acc = t->pcol[1][0] > 0;
        for (int fmt = 0; fmt < 2; fmt++) {
            grid_page(f, fmt, stem, "points", t->npoint, 1 + acc, 160 + 260 * t->npoint, m, "motion of the output points");
            for (int p = 0; p < t->npoint; p++)
                for (int g = 0; g < 1 + acc; g++) {
                    snprintf(lab, sizeof lab, "%s%s [%s]", t->pname[p], g ? " acceleration" : " motion",
                             g ? a->uname[MRB_Q_ACC] : "mm");
                    fputs("set ylabel ", f);
                    mrb_gp_string(f, lab);
                    fputc('\n', f);
                    if (p == 0 && g == 0)
                        corner_key(f);
                    for (int j = 0; j < 3; j++) {
                        char title[8];
                        snprintf(title, sizeof title, "%s%s", dof[j], g ? "''" : "");
                        time_curve(f, csv, j == 0, t->pcol[g][p] + j, g ? 1 : 1e3 * a->uscale[MRB_Q_DISP],
                                   xyz_color[j], p == 0 && g == 0 ? title : NULL);
                    }
                    if (p == 0 && g == 0)
                        window_keys(f, kinds);
                    fputs(p == 0 && g == 0 ? "\nunset key\n" : "\n", f);
                }
            fprintf(f, "unset multiplot\nset output\n");
        }
    }
    if (t->nmount) {                             /* a panel a mount, two across, each with its legend */
        static const char *const fq[3] = {"FP", "FQ", "FR"};
        int rows = (t->nmount + 1) / 2;
        for (int fmt = 0; fmt < 2; fmt++) {
            grid_page(f, fmt, stem, "mounts", rows, t->nmount > 1 ? 2 : 1, 160 + 260 * rows, m, "forces of the mounts");
            for (int k = 0; k < t->nmount; k++) {
                snprintf(lab, sizeof lab, "%s force [%s]", t->mname[k], a->uname[MRB_Q_FORCE]);
                fputs("set ylabel ", f);
                mrb_gp_string(f, lab);
                fputc('\n', f);
                /* the first mount's legend at the page's corner, and only a mount of
                   other components its own */
                int own = k && t->mncomp[k] != t->mncomp[0];
                if (k == 0)
                    corner_key(f);
                else if (own)
                    fputs("set key inside top right samplen 2\n", f);
                for (int j = 0; j < t->mncomp[k]; j++)
                    time_curve(f, csv, j == 0, t->mcol[k] + j, 1, xyz_color[j],
                               k && !own ? NULL : t->mncomp[k] == 1 ? "F" : fq[j]);
                if (k == 0)
                    window_keys(f, kinds);
                fputs(k == 0 || own ? "\nunset key\n" : "\n", f);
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

/* How many labels of w pixels fit on an axis of n items spread over px
 * pixels: every stride-th item is labelled; 1 when all fit. */
static int stride(double px, int n, double w)
{
    double per = n > 0 ? px / n : px;
    return per >= w ? 1 : (int)ceil(w / per);
}

/* modal.gp: the frequencies as a bar chart and the kinetic-energy
 * distribution as a heat map (DOFs down, modes across), data inline.  The
 * panels sit at fixed places on the page, so the room a mode has is known
 * and no labels overlap: the frequencies above the bars and under the
 * heat map turn upright when they do not fit across, and then only every
 * few modes are labelled; the percentages in the cells are left out when a
 * cell is too narrow for them (the colour says it, modal_energy.csv has
 * them).  A character of font 11 is taken as 7 pixels wide, 15 high. */
int mrb_plot_modal(const char *dir, const char *script, const mrb_model *m, const mrb_modal *r, mrb_diag *d)
{
    if (r->n > 60 || r->nmodes > 60)
        return 1;                        /* a heat map of that size says nothing */
    mrb_out o;
    char stem[256], lab[300];
    FILE *f = begin_script(&o, dir, script, NULL, stem, sizeof stem, d);
    if (!f)
        return -1;
    int nm = r->nmodes;
    size_t flen = 1, dlen = 1;           /* the longest frequency label and DOF name */
    double ftop = 0;
    for (int k = 0; k < nm; k++) {
        snprintf(lab, sizeof lab, "%.3g", r->freq[k]);
        flen = strlen(lab) > flen ? strlen(lab) : flen;
        ftop = ftop > r->freq[k] ? ftop : r->freq[k];
    }
    for (long i = 0; i < r->n; i++)
        dlen = fmax(dlen, chars(mrb_dof_label(m, i, lab, sizeof lab), strlen(lab)));
    int w = nm <= 20 ? 1400 : nm < 50 ? 1400 + 33 * (nm - 20) : 2400, h = 300 + 22 * (int)r->n;
    double bl = 0.06, br = 0.46, hl = 0.52 + (7.0 * (double)dlen + 20) / w, hr = 0.90;
    double bpx = (br - bl) * w, hpx = (hr - hl) * w, ppx = h - 200;   /* the plots' widths, the bars' height */
    /* the labels over the bars: across, upright, or upright every few */
    double across = 7.0 * (double)flen + 6;
    int bup = bpx / nm < across, bstep = bup ? stride(bpx, nm, 15) : 1;
    int xstep = stride(bpx, nm, 7.0 * floor(log10(nm) + 1) + 8);          /* the bars' mode numbers */
    /* the heat map's mode and frequency, one above the other, or upright "k: f" */
    double two = 7.0 * fmax((double)flen, floor(log10(nm) + 1)) + 8;
    int hup = hpx / nm < two, hstep = hup ? stride(hpx, nm, 15) : 1, cells = hpx / nm >= 26;
    double room = bup ? 7.0 * (double)flen + 10 : 20;                    /* above the tallest bar */
    double ytop = ftop > 0 ? ftop * ppx / (ppx - room) : 1;
    fprintf(f, "# Left: natural frequencies.  Right: kinetic energy per DOF and mode, percent%s.\n",
            cells ? "" : " (by colour only: the cells are too narrow for their numbers; see modal_energy.csv)");
    fprintf(f, "$F << EOD\n");
    for (int k = 0; k < nm; k++)
        fprintf(f, "%d %.9g\n", k + 1, r->freq[k]);
    fprintf(f, "EOD\n# the labelled bars: mode, frequency, label\n$L << EOD\n");
    for (int k = 0; k < nm; k += bstep)
        fprintf(f, "%d %.9g %.3g\n", k + 1, r->freq[k], r->freq[k]);
    fprintf(f, "EOD\n$E << EOD\n");
    for (long i = 0; i < r->n; i++) {
        for (int k = 0; k < nm; k++)
            fprintf(f, "%s%.4f", k ? " " : "", r->energy[(size_t)k * (size_t)r->n + (size_t)i]);
        fprintf(f, "\n");
    }
    fprintf(f, "EOD\n");
    for (int fmt = 0; fmt < 2; fmt++) {
        mrb_gp_terminal(f, fmt, w, h, stem);
        fprintf(f, "set multiplot title ");
        int nl = mrb_gp_title(f, m, "%s", "modes", w);
        fprintf(f, " font ',14'\nset tmargin at screen %.4f\nset bmargin at screen %.4f\n", 1 - (20.0 + 20 * nl) / h,
                (hup ? 70 + 7.0 * (double)(flen + 3) + 7 * floor(log10(nm) + 1) : 90) / h);
        fprintf(f, "set lmargin at screen %.4f\nset rmargin at screen %.4f\n", bl, br);
        fprintf(f, "set xlabel 'mode'\nset ylabel 'frequency [Hz]'\nset grid ytics\nset xrange [0.5:%g]\n"
                   "set yrange [0:%.9g]\nset boxwidth 0.6\nset style fill solid 0.8\nset xtics 1, %d\n"
                   "plot $F using 1:2 with boxes linecolor rgb '#1f4e9c' notitle, "
                   "$L using 1:2:3 with labels %s notitle\n",
                nm + 0.5, ytop, xstep, bup ? "rotate by 90 left offset 0,0.5" : "offset 0,0.8");
        fprintf(f, "set lmargin at screen %.4f\nset rmargin at screen %.4f\n", hl, hr);
        fprintf(f, "unset grid\nset xrange [-0.5:%g]\nset yrange [%g:-0.5]\nset cbrange [0:100]\n"
                   "set cblabel 'kinetic energy [%%]'\nset palette defined (0 '#ffffff', 20 '#fde3c8', "
                   "60 '#e8743b', 100 '#8c1d18')\nset xlabel 'mode, frequency [Hz]' offset 0,%s\nset ylabel ''\n",
                nm - 0.5, r->n - 0.5, hup ? "0" : "-1.2");
        fprintf(f, "set xtics %s(", hup ? "rotate by 90 right " : "");
        for (int k = 0, n = 0; k < nm; k += hstep)
            fprintf(f, "%s\"%d%s%.3g\" %d", n++ ? ", " : "", k + 1, hup ? ": " : "\\n", r->freq[k], k);
        fprintf(f, ")\nset ytics (");
        for (long i = 0; i < r->n; i++) {
            fprintf(f, "%s", i ? ", " : "");
            mrb_gp_string(f, mrb_dof_label(m, i, lab, sizeof lab));
            fprintf(f, " %ld", i);
        }
        fprintf(f, ")\nplot $E matrix with image notitle");
        if (cells)
            fprintf(f, ", $E matrix using 1:2:($3 >= 0.5 ? sprintf('%%.0f', $3) : '') with labels font ',9' notitle");
        fprintf(f, "\nunset multiplot\nset output\nset xtics autofreq norotate\nset ytics autofreq\n"
                   "set lmargin -1\nset rmargin -1\nset tmargin -1\nset bmargin -1\n");
    }
    return mrb_out_commit(&o, d);
}

/* One panel of amplitudes against frequency (log): the n curves of the
 * outputs out, out + 1, ... that move, titled by title[j] (NULL: none), or
 * "no response"; or their phases (phase != 0). */
static void freq_panel(FILE *f, const char *csv, const mrb_fplot *t, int out, int n, const char *const *title,
                       const char *ylabel, int phase)
{
    static const char *const color[3] = {"#1f4e9c", "#b03a2e", "#2e8b57"};
    int any = 0;
    for (int j = 0; j < n; j++)
        any |= t->peak[out + j] > 0;
    fprintf(f, "%s\nset ylabel ", phase ? "unset logscale y\nset yrange [-180:180]\nset ytics 90\nset format y '%g'"
                                       : "set logscale y\nset autoscale y\nset ytics auto\nset format y '%.0e'");
    mrb_gp_string(f, phase ? "phase [deg]" : ylabel);
    fprintf(f, "\n");
    if (!any) {                      /* nothing moves: gnuplot cannot plot an empty log axis */
        fprintf(f, "unset logscale y\nset yrange [-1:1]\nset label 1 'no response' at graph 0.5, 0.5 "
                   "center\nplot 1/0 notitle\nunset label 1\n");
        return;
    }
    fprintf(f, "plot ");
    for (int j = 0, k = 0; j < n; j++) {
        int ca = 2 + t->w * (out + j);   /* amplitude; the phase is the next column */
        /* an output that does not move has no phase, and log axes take no zeros: it
           is not drawn, nor named in the legend */
        if (!(t->peak[out + j] > 0))
            continue;
        fprintf(f, "%s", k++ ? ", " : "");
        mrb_gp_string(f, csv);
        fprintf(f, " skip 1 using 1:(column(%d) > 0 ? column(%d) : 1/0) with lines linewidth 2 linecolor rgb '%s' ",
                ca, ca + phase, color[j % 3]);
        if (title && title[j]) {
            fputs("title ", f);
            mrb_gp_string(f, title[j]);
        } else
            fputs("notitle", f);
    }
    fprintf(f, "\n");
}

/* frequency.gp: per body, amplitudes (log scale) and phases of the
 * translations and the rotations against frequency, and the amplitudes of
 * the rates asked for; the points' and the mounts' amplitudes. */
int mrb_plot_frequency(const char *dir, const char *csv, const char *script, const mrb_model *m,
                       const mrb_analysis *a, const mrb_fplot *t, mrb_diag *d)
{
    int logx = a->logspace;
    mrb_out o;
    char stem[256];
    FILE *f = begin_script(&o, dir, script, csv, stem, sizeof stem, d);
    if (!f)
        return -1;
    fprintf(f, "# One figure per body: the amplitudes (log) and phases of its translations and rotations,\n"
               "# then (when written) the amplitudes of its velocities and accelerations in the units of\n"
               "# the CSV; one figure of the output points and one of the mounts' forces; the\n"
               "# transmissibility from a moving base.\n");
    fprintf(f, "set datafile separator ','\nset grid\nset xlabel 'frequency [Hz]'\n%sset xrange [%.9g:%.9g]\n",
            logx ? "set logscale x\n" : "", a->f_from, a->f_to);
    static const char *const name[6] = {"x", "y", "z", "alpha", "beta", "gamma"};
    static const char *const tname[2][6] = {{"x'", "y'", "z'", "alpha'", "beta'", "gamma'"},
                                            {"x''", "y''", "z''", "alpha''", "beta''", "gamma''"}};
    static const char *const color[3] = {"#1f4e9c", "#b03a2e", "#2e8b57"};
    static const int qty[3][2] = {{MRB_Q_DISP, MRB_Q_ANGLE}, {MRB_Q_VEL, MRB_Q_AVEL}, {MRB_Q_ACC, MRB_Q_AACC}};
    char fig[600], yl[300], layout[32];
    int nrate = t->nbody ? (t->out[1][0] >= 0) + (t->out[2][0] >= 0) : 0;
    for (int i = 0; i < t->nbody; i++) {
        const char *b = m->body[t->body[i]].name;
        snprintf(fig, sizeof fig, "%s_%s", stem, b);
        snprintf(layout, sizeof layout, "%d,2", 2 + nrate);
        for (int fmt = 0; fmt < 2; fmt++) {
            begin_page(f, fmt, 1400, 500 + 400 * nrate + 400 * (nrate == 0), fig, layout, m,
                       "frequency response of body %s", b);
            for (int panel = 0; panel < 4; panel++) {
                int rot = panel % 2, phase = panel / 2;
                snprintf(yl, sizeof yl, "amplitude [%s]", a->uname[rot ? MRB_Q_ANGLE : MRB_Q_DISP]);
                freq_panel(f, csv, t, t->out[0][i] + 3 * rot, 3, name + 3 * rot, yl, phase);
            }
            for (int g = 1; g < 3; g++)          /* the rates asked for: a row each */
                for (int rot = 0; rot < 2 && t->out[g][i] >= 0; rot++) {
                    snprintf(yl, sizeof yl, "%s amplitude [%s]", g == 1 ? "velocity" : "acceleration",
                             a->uname[qty[g][rot]]);
                    freq_panel(f, csv, t, t->out[g][i] + 3 * rot, 3, tname[g - 1] + 3 * rot, yl, 0);
                }
            fprintf(f, "unset multiplot\nset output\n");
        }
        if (!t->tcol)
            continue;
        /* transmissibility from the base, with the line T = 1 marked */
        snprintf(fig, sizeof fig, "transmissibility_%s", b);
        for (int fmt = 0; fmt < 2; fmt++) {
            mrb_gp_terminal(f, fmt, 1000, 700, fig);
            fprintf(f, "set title ");
            mrb_gp_title(f, m, "transmissibility from the base to body %s", b, 1000);
            fprintf(f, " font ',14'\n"
                       "set logscale y\nset autoscale y\nset ytics auto\nset ylabel 'transmissibility |X| / |base| along the same axis'\n"
                       "plot 1 with lines dashtype 2 linewidth 2 linecolor rgb '#555555' title 'T = 1'");
            for (int j = 0; j < 3; j++) {                /* every direct term: the matrix is not the input */
                fprintf(f, ", ");
                mrb_gp_string(f, csv);
                fprintf(f, " skip 1 using 1:(column(%d) > 0 ? column(%d) : 1/0) with lines linewidth 2 "
                           "linecolor rgb '%s' title '%s from the base along %s'", t->tcol + 18 * i + 4 * j,
                        t->tcol + 18 * i + 4 * j, color[j], name[j], name[j]);
            }
            fprintf(f, "\nset output\nunset title\n");
        }
    }
    fprintf(f, "set key top right samplen 2\n");
    if (t->npoint) {                             /* a row a point: its motion, then its acceleration */
        int acc = t->pout[1][0] >= 0;
        for (int fmt = 0; fmt < 2; fmt++) {
            grid_page(f, fmt, stem, "points", t->npoint, 1 + acc, 160 + 300 * t->npoint, m,
                      "amplitudes of the output points");
            for (int p = 0; p < t->npoint; p++)
                for (int g = 0; g < 1 + acc; g++) {
                    snprintf(yl, sizeof yl, "%s %s amplitude [%s]", t->pname[p], g ? "acceleration" : "motion",
                             a->uname[g ? MRB_Q_ACC : MRB_Q_DISP]);
                    freq_panel(f, csv, t, t->pout[g][p], 3, g ? tname[1] : name, yl, 0);
                }
            fprintf(f, "unset multiplot\nset output\n");
        }
    }
    if (t->nmount) {                             /* a panel a mount, two across */
        static const char *const fq[3] = {"FP", "FQ", "FR"}, *const f1[1] = {"F"};
        int rows = (t->nmount + 1) / 2;
        for (int fmt = 0; fmt < 2; fmt++) {
            grid_page(f, fmt, stem, "mounts", rows, t->nmount > 1 ? 2 : 1, 160 + 300 * rows, m,
                      "force amplitudes of the mounts");
            for (int k = 0; k < t->nmount; k++) {
                snprintf(yl, sizeof yl, "%s force amplitude [%s]", t->mname[k], a->uname[MRB_Q_FORCE]);
                freq_panel(f, csv, t, t->mout[k], t->mncomp[k], t->mncomp[k] == 1 ? f1 : fq, yl, 0);
            }
            fprintf(f, "unset multiplot\nset output\n");
        }
    }
    return mrb_out_commit(&o, d);
}

/* random.gp: the inputs, the outputs' PSDs and their RMS. */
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
        mrb_gp_terminal(f, fmt, 1200, 320 * panels + 80, stem);
        fprintf(f, "set multiplot layout %d,1 title ", panels);
        mrb_gp_title(f, m, "%s", what, 1200);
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
        mrb_gp_terminal(f, fmt, 1100, 650, stem);
        char what[120];
        if (a->loads)
            snprintf(what, sizeof what, "shock response spectra, Q = %g (loads %.60s)", q, a->loads);
        else
            snprintf(what, sizeof what, "shock response spectra, Q = %g", q);
        fprintf(f, "set title ");
        mrb_gp_title(f, m, "%s", what, 1100);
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

/* study.gp: histograms of the first six families' frequencies over the
 * cases of study.csv and, for a Monte Carlo study, each one against the
 * factor of the first parameter varied. */
int mrb_plot_study(FILE *out, const char *dir, const char *model, const char *mtitle, int np,
                   const char *const *param, int factors, int nc, const char *const *col, int nfam, const double *rows, const int *status, int ncase,
                   mrb_diag *d)
{
    int nh = nfam < 6 ? nfam : 6;
    if (nh == 0)
        return 0;
    mrb_out o;
    char stem[256];
    FILE *f = begin_script(&o, dir, "study.gp", "study.csv", stem, sizeof stem, d);
    if (!f)
        return MRB_EOUTPUT;
    mrb_model title = {.file = (char *)model, .title = (char *)mtitle};
    fprintf(f, "# Above: how the frequency of each mode family spreads over the cases; below (a Monte\n"
               "# Carlo study): each against the factor on the first parameter varied.\n"
               "set datafile separator ','\nset grid\nset style fill solid 0.7 border rgb '#1f4e9c'\nunset key\n");
    int rows_ = factors ? 2 : 1;
    char layout[32], lab[700];
    snprintf(layout, sizeof layout, "%d,%d", rows_, nh);
    for (int fmt = 0; fmt < 2; fmt++) {
        begin_page(f, fmt, 300 + 330 * nh, 150 + 380 * rows_, "study", layout, &title, "%s", "spread of the modes");
        for (int r = 0; r < rows_; r++)
            for (int h = 0; h < nh; h++) {
                int c = 2 * h, k = 3 + np + c;   /* a family's frequency: its column in study.csv */
                double lo = HUGE_VAL, hi = -HUGE_VAL;
                for (int i = 0; i < ncase; i++) {
                    double v = rows[(size_t)i * (size_t)nc + (size_t)c];
                    if (status[i] == 0 && isfinite(v)) {
                        lo = v < lo ? v : lo;
                        hi = v > hi ? v : hi;
                    }
                }
                double w = hi > lo ? (hi - lo) / 20 : (hi > 0 ? hi * 1e-3 : 1);
                fputs("set xlabel ", f);
                snprintf(lab, sizeof lab, "%s factor", param[0]);
                mrb_gp_string(f, r ? lab : col[c]);
                fputc('\n', f);
                if (r == 0) {
                    fprintf(f, "set ylabel 'cases'\nset boxwidth %.10g absolute\nplot 'study.csv' skip 1 using "
                               "(%.10g * floor(column(%d) / %.10g) + %.10g):(1.0) smooth frequency with boxes "
                               "linecolor rgb '#8fb3e0'\n", 0.9 * w, w, k, w, w / 2);
                } else {
                    fputs("set ylabel ", f);
                    mrb_gp_string(f, col[c]);
                    fprintf(f, "\nplot 'study.csv' skip 1 using 3:%d with points pointtype 7 pointsize 0.5 "
                               "linecolor rgb '#1f4e9c'\n", k);
                }
            }
        fprintf(f, "unset multiplot\nset output\n");
    }
    int rc = mrb_out_commit(&o, d);
    return rc ? MRB_EOUTPUT : mrb_draw(out, dir, "study.gp", d);
}

int mrb_plot_optimize(const char *dir, const char *csv, const char *script, const mrb_model *m, int nvar,
                      mrb_diag *d)
{
    mrb_out o;
    char stem[256];
    FILE *f = begin_script(&o, dir, script, csv, stem, sizeof stem, d);
    if (!f)
        return -1;
    int obj = 2 + nvar, fe = 3 + nvar, best = 4 + nvar;   /* their columns in the history */
    fprintf(f, "# The objective of each evaluation of the optimisation (points: feasible filled,\n"
               "# infeasible open) and the best feasible one so far (line).\n"
               "set datafile separator ','\nset grid\nset xlabel 'evaluation'\nset ylabel 'objective [%%]'\n"
               "set key bottom right\n");
    for (int fmt = 0; fmt < 2; fmt++) {
        mrb_gp_terminal(f, fmt, 1000, 600, stem);
        fprintf(f, "set title ");
        mrb_gp_title(f, m, "%s", "convergence of the optimisation", 1000);
        fprintf(f, " font ',14'\nplot ");
        mrb_gp_string(f, csv);
        fprintf(f, " skip 1 using 1:(column(%d) > 0.5 ? column(%d) : 1/0) with points pointtype 7 linecolor rgb "
                   "'#1f4e9c' title 'feasible', ", fe, obj);
        mrb_gp_string(f, csv);
        fprintf(f, " skip 1 using 1:(column(%d) > 0.5 ? 1/0 : column(%d)) with points pointtype 6 linecolor rgb "
                   "'#b03a2e' title 'infeasible', ", fe, obj);
        mrb_gp_string(f, csv);
        fprintf(f, " skip 1 using 1:%d with steps linewidth 2 linecolor rgb '#000000' title 'best feasible'\n"
                   "set output\nunset title\n", best);
    }
    return mrb_out_commit(&o, d);
}
