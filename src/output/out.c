/* out.c -- result files are written to a temporary file beside their final
 * name and renamed when complete, so no run leaves half a file; CSV fields,
 * result names, and the body selection of streamed results. */
#include "config.h"
#include "mrb.h"
#include "base/linalg.h"
#include "base/util.h"
#include "output/out.h"
#include "element/element.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <ctype.h>
#include <dirent.h>
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

int mrb_out_open(mrb_out *o, const char *path, mrb_diag *d)
{
    memset(o, 0, sizeof *o);
    o->path = mrb_xstrdup(path);
    o->tmp = mrb_xmalloc(strlen(path) + 40);
    sprintf(o->tmp, "%s.tmp.%ld.XXXXXX", path, (long)getpid());
    int fd = mkstemp(o->tmp);
    if (fd < 0 || !(o->f = fdopen(fd, "w"))) {
        mrb_error(d, mrb_noloc, "cannot write '%s': %s", path, strerror(errno));
        if (fd >= 0) {
            close(fd);
            unlink(o->tmp);
        }
        free(o->path);
        free(o->tmp);
        memset(o, 0, sizeof *o);
        return -1;
    }
    fchmod(fd, 0644);
    /* a MiB at a time: the 142 MiB of a modal_shapes.csv of 10^5 bodies took
       35 000 writes of stdio's 4 KiB */
    setvbuf(o->f, NULL, _IOFBF, (size_t)1 << 20);
    mrb_tmp_register(o->tmp);
    return 0;
}

int mrb_out_open_in(mrb_out *o, const char *dir, const char *name, mrb_diag *d)
{
    char *path = mrb_xmalloc(strlen(dir) + strlen(name) + 2);
    sprintf(path, "%s/%s", dir, name);
    int rc = mrb_out_open(o, path, d);
    free(path);
    return rc;
}

int mrb_out_commit(mrb_out *o, mrb_diag *d)
{
    int bad = ferror(o->f);
    if (fflush(o->f) || fsync(fileno(o->f)))
        bad = 1;
    if (fclose(o->f))
        bad = 1;
    o->f = NULL;
    if (bad || rename(o->tmp, o->path)) {
        mrb_error(d, mrb_noloc, "cannot write '%s': %s", o->path, strerror(errno ? errno : EIO));
        unlink(o->tmp);
        mrb_tmp_unregister(o->tmp);
        free(o->path);
        free(o->tmp);
        memset(o, 0, sizeof *o);
        return -1;
    }
    mrb_tmp_unregister(o->tmp);          /* after the rename: a signal before it removes the file */
    free(o->path);
    free(o->tmp);
    memset(o, 0, sizeof *o);
    return 0;
}

void mrb_out_abort(mrb_out *o)
{
    if (o->f)
        fclose(o->f);
    if (o->tmp) {
        unlink(o->tmp);
        mrb_tmp_unregister(o->tmp);
    }
    free(o->path);
    free(o->tmp);
    memset(o, 0, sizeof *o);
}

int mrb_mkdir_p(const char *dir, mrb_diag *d)
{
    if (!dir[0]) {
        mrb_error(d, mrb_noloc, "the output folder name is empty");
        return -1;
    }
    char *p = mrb_xstrdup(dir);
    for (char *s = p + 1; *s; s++) {
        if (*s != '/')
            continue;
        *s = '\0';
        if (mkdir(p, 0755) && errno != EEXIST)
            goto fail;
        *s = '/';
    }
    if (mkdir(p, 0755) && errno != EEXIST)
        goto fail;
    struct stat st;
    if (stat(p, &st) || !S_ISDIR(st.st_mode)) {
        struct stat ls;
        if (lstat(p, &ls) == 0 && S_ISLNK(ls.st_mode) && stat(p, &st)) {
            mrb_error(d, mrb_noloc, "cannot create the folder '%s': it is a symbolic link to something that "
                      "does not exist", dir);
            free(p);
            return -1;
        }
        errno = ENOTDIR;
        goto fail;
    }
    free(p);
    return 0;
fail:
    mrb_error(d, mrb_noloc, "cannot create the folder '%s': %s", dir, strerror(errno));
    free(p);
    return -1;
}

void mrb_csv_field(FILE *f, const char *s)
{
    /* a spreadsheet reads a field that starts with = + - @ (or a tab or
       return before one) as a formula: such a field starts with ' instead */
    int formula = strchr("=+-@\t\r", s[0]) && s[0];
    if (!formula && !strpbrk(s, ",\"\n\r")) {
        fputs(s, f);
        return;
    }
    fputc('"', f);                   /* RFC 4180: a field with a comma is quoted, '"' doubled */
    if (formula)
        fputc('\'', f);
    for (; *s; s++) {
        if (*s == '"')
            fputc('"', f);
        fputc(*s, f);
    }
    fputc('"', f);
}

void mrb_csv_g(FILE *f, double x, int prec)
{
    char buf[MRB_FMT_G_SIZE + 1];
    buf[0] = ',';
    int n = mrb_fmt_g(buf + 1, x, prec);
    fwrite(buf, 1, (size_t)n + 1, f);
}

void mrb_csv_gs(FILE *f, const double *x, int n, int prec)
{
    for (int k = 0; k < n; k++)
        mrb_csv_g(f, x[k], prec);
}

/* Rows a chunk: about ROWS_BYTES of text (the first row's length tells),
 * at most ROWS_CHUNK; and the rows from which a table is worth threads. */
#define ROWS_CHUNK 8192
#define ROWS_MIN 64
#define ROWS_BYTES ((size_t)1 << 20)
#define ROWS_PARALLEL (4 * ROWS_CHUNK)

typedef struct rows_job {
    long i0, i1;
    void (*row)(FILE *, long, void *);
    void *user;
    char *buf;
    size_t len;
    int failed;
} rows_job;

static void *rows_chunk(void *arg)
{
    rows_job *j = arg;
    FILE *m = open_memstream(&j->buf, &j->len);
    if (!m) {
        j->failed = 1;
        return NULL;
    }
    for (long i = j->i0; i < j->i1; i++)
        j->row(m, i, j->user);
    j->failed = ferror(m) != 0;
    if (fclose(m))
        j->failed = 1;
    return NULL;
}

int mrb_csv_rows(FILE *f, long n, void (*row)(FILE *out, long i, void *user), void *user)
{
    int nt = n < ROWS_PARALLEL ? 1 : mrb_threads();
    if (nt == 1) {
        for (long i = 0; i < n; i++)
            row(f, i, user);
        return 0;
    }
    rows_job job[MRB_THREADS_MAX];
    pthread_t th[MRB_THREADS_MAX];
    /* the chunk's rows from the first row's text, so that a wide table
       (hundreds of modes) holds a few MB at a time, not 8192 rows a thread */
    rows_job first = {.i0 = 0, .i1 = 1, .row = row, .user = user};
    rows_chunk(&first);
    if (first.failed) {
        free(first.buf);
        return -1;
    }
    long chunk = (long)(ROWS_BYTES / (first.len + 1));
    chunk = chunk < ROWS_MIN ? ROWS_MIN : chunk > ROWS_CHUNK ? ROWS_CHUNK : chunk;
    fwrite(first.buf, 1, first.len, f);
    free(first.buf);
    int rc = 0;
    for (long i0 = 1; i0 < n && !rc; i0 += (long)nt * chunk) {
        int started = 1, k;
        for (k = 0; k < nt; k++) {
            long a = i0 + (long)k * chunk;
            job[k] = (rows_job){.i0 = a < n ? a : n, .i1 = a + chunk < n ? a + chunk : n, .row = row, .user = user};
        }
        while (started < nt && !pthread_create(&th[started], NULL, rows_chunk, &job[started]))
            started++;
        rows_chunk(&job[0]);
        for (k = 1; k < started; k++)
            pthread_join(th[k], NULL);
        for (k = started; k < nt; k++)   /* the threads that could not be had */
            rows_chunk(&job[k]);
        for (k = 0; k < nt; k++) {       /* in order */
            if (job[k].failed)
                rc = -1;
            else if (!rc && job[k].len)
                fwrite(job[k].buf, 1, job[k].len, f);
            free(job[k].buf);
        }
    }
    return rc;
}

int mrb_out_rows(mrb_out *o, long n, void (*row)(FILE *out, long i, void *user), void *user, mrb_diag *d)
{
    if (mrb_csv_rows(o->f, n, row, user)) {   /* a chunk's memory refused: as any other (status 5) */
        mrb_out_abort(o);
        mrb_oom();
    }
    return mrb_out_commit(o, d);
}

void mrb_body_row(FILE *f, long b, void *user)
{
    const mrb_body_rows *r = user;
    mrb_csv_field(f, r->m->body[b].name);
    mrb_csv_gs(f, r->x + (size_t)r->per * (size_t)b, r->per, r->digits);
    fputc('\n', f);
}

char *mrb_path_join(const char *dir, const char *name)
{
    char *p = mrb_xmalloc(strlen(dir) + strlen(name) + 2);
    sprintf(p, "%s/%s", dir, name);
    return p;
}

char *mrb_result_name(const char *base, const mrb_analysis *a, const char *ext)
{
    char *p = mrb_xmalloc(strlen(base) + strlen(ext) + 24);
    if (a && a->ordinal > 1)
        sprintf(p, "%s_%d%s", base, a->ordinal, ext);
    else
        sprintf(p, "%s%s", base, ext);
    return p;
}

char *mrb_result_path(const char *dir, const char *base, const mrb_analysis *a, const char *ext)
{
    char *name = mrb_result_name(base, a, ext);
    char *p = mrb_path_join(dir, name);
    free(name);
    return p;
}

/* The bodies whose name matches the patterns; without patterns, all of a
 * model of up to MRB_OUTPUT_BODIES bodies and none of a larger one (its
 * histories would be one enormous table nobody asked for). */
int *mrb_select_bodies(const mrb_model *m, const char *patterns, int *n)
{
    int *b = mrb_xmalloc((size_t)(m->nbody + 1) * sizeof *b);
    *n = 0;
    for (int i = 0; i < m->nbody; i++)
        if (patterns ? mrb_name_match(patterns, m->body[i].name) : m->nbody <= MRB_OUTPUT_BODIES)
            b[(*n)++] = i;
    return b;
}

void mrb_say_selection(FILE *f, const mrb_model *m, const mrb_analysis *a, int n)
{
    if (!a->bodies && m->nbody > MRB_OUTPUT_BODIES)
        fprintf(f, "  the model has %d bodies: no body columns are written unless chosen with "
                   "'bodies \"PATTERN\"' (\"*\" for all)\n", m->nbody);
    else if (a->bodies) {
        fprintf(f, "  %d of %d bodies written (bodies \"", n, m->nbody);
        mrb_fputs_printable(f, a->bodies);
        fprintf(f, "\")\n");
    }
}

/* Open a result CSV and write its header: the first mrb_column, then labels. */
int mrb_open_csv(mrb_out *o, const char *path, const char *first, const mrb_column *col, int ncol, mrb_diag *d)
{
    if (mrb_out_open(o, path, d))
        return -1;
    fprintf(o->f, "%s", first);
    for (int i = 0; i < ncol; i++) {
        fputc(',', o->f);
        mrb_csv_field(o->f, col[i].label);
    }
    fputc('\n', o->f);
    return 0;
}

void mrb_gp_string(FILE *f, const char *s)
{
    /* gnuplot does no backquote, macro or backslash substitution inside
       single quotes; ' would be written '', but gnuplot 5.4 ends the string
       at the second of two such pairs in a row ('a''''b' is 'a'' then 'b'),
       so ' is written as the like-looking U+2019 instead; a line break
       would end the command, so control characters become blanks */
    fputc('\'', f);
    for (; *s; s++) {
        unsigned char c = (unsigned char)*s;
        if (c == '\'')
            fputs("\xe2\x80\x99", f);
        else if (c < 32 || c == 127)
            fputc(' ', f);
        else
            fputc(c, f);
    }
    fputc('\'', f);
}

/* Is name one of mrb's temporary names, NAME.tmp.PID.XXXXXX (mkstemp: 6
 * letters or digits) or NAME.tmp.PID.HHHHHHHH (a figure: 8 hex digits), of
 * a process other than this one?  Its PID, or 0. */
static long temp_pid(const char *name)
{
    const char *t = NULL;
    for (const char *p = strstr(name, ".tmp."); p; p = strstr(p + 1, ".tmp."))
        t = p;                       /* the last ".tmp." */
    if (!t || t == name)
        return 0;
    char *end;
    long pid = strtol(t + 5, &end, 10);
    if (pid <= 0 || end == t + 5 || *end != '.' || pid == (long)getpid())
        return 0;
    size_t n = strlen(end + 1);
    if (n != 6 && n != 8)
        return 0;
    for (const char *c = end + 1; *c; c++)
        if (n == 6 ? !isalnum((unsigned char)*c) : !isxdigit((unsigned char)*c))
            return 0;
    return pid;
}

void mrb_clean_stale(const char *dir)
{
    DIR *dp = opendir(dir);
    if (!dp)
        return;
    struct dirent *e;
    while ((e = readdir(dp))) {
        long pid = temp_pid(e->d_name);
        if (!pid || kill((pid_t)pid, 0) == 0 || errno != ESRCH)
            continue;                /* not ours, or its process still runs (or is not ours to ask) */
        char *path = mrb_path_join(dir, e->d_name);
        struct stat st;
        if (lstat(path, &st) == 0 && S_ISREG(st.st_mode) && st.st_uid == getuid())
            unlink(path);
        free(path);
    }
    closedir(dp);
}

int mrb_output_fits(const char *what, double rows, int cols, mrb_diag *d, mrb_loc loc)
{
    double mb = rows * (cols + 1.0) * 18 / 1e6;       /* about 18 bytes a number */
    long limit = mrb_diag_limit(d, MRB_LIMIT_OUTPUT_MB);
    if (mb <= (double)limit)
        return 1;
    mrb_error(d, loc, "%s would write about %.3g MB (%.0f rows of %d columns), more than %ld MB: choose fewer "
              "outputs ('bodies', 'mounts', 'output') or a longer step, or raise the limit with --max-output MB",
              what, mb, rows, cols + 1, limit);
    return 0;
}

void mrb_table_free(mrb_table *t)
{
    for (int j = 0; t->label && j < t->ncol; j++)
        free(t->label[j]);
    free(t->label);
    free(t->v);
    memset(t, 0, sizeof *t);
}

int mrb_stream_open(mrb_out *o, mrb_table *tab, const char *path, const char *first, const mrb_column *col, int ncol,
                    mrb_diag *d)
{
    if (!tab)
        return mrb_open_csv(o, path, first, col, ncol, d);
    memset(o, 0, sizeof *o);
    mrb_table_free(tab);
    tab->ncol = ncol + 1;
    tab->label = mrb_xmalloc((size_t)tab->ncol * sizeof *tab->label);
    tab->label[0] = mrb_xstrdup(first);
    for (int j = 0; j < ncol; j++)
        tab->label[j + 1] = mrb_xstrdup(col[j].label);
    return 0;
}

int mrb_stream_put(mrb_out *o, mrb_table *tab, mrb_stream_err *e, double at, const double *row, const mrb_column *col,
                   int n)
{
    for (int i = 0; i < n && !e->bad; i++)
        if (!isfinite(row[i])) {
            e->bad = 1 + i;
            e->at = at;
        }
    if (tab) {
        if (tab->nrow == tab->cap) {
            tab->cap = tab->cap ? 2 * tab->cap : 256;
            tab->v = mrb_xrealloc(tab->v, (size_t)tab->cap * (size_t)tab->ncol * sizeof *tab->v);
        }
        double *r = tab->v + (size_t)tab->nrow++ * (size_t)tab->ncol;
        r[0] = at;
        for (int i = 0; i < n; i++)
            r[i + 1] = mrb_nz(row[i]);
        return e->bad ? -1 : 0;
    }
    FILE *f = o->f;
    fprintf(f, "%.10g", at);
    for (int i = 0; i < n; i++)
        fprintf(f, ",%.*g", col[i].digits ? col[i].digits : 10, mrb_nz(row[i]));
    fputc('\n', f);
    if (ferror(f)) {
        if (!e->werr)
            e->werr = errno ? errno : EIO;
        return -1;
    }
    return e->bad ? -1 : 0;
}

int mrb_stream_commit(mrb_out *o, mrb_table *tab, mrb_diag *d)
{
    return tab ? 0 : mrb_out_commit(o, d);
}

int mrb_stream_fail(mrb_out *o, const char *path, const mrb_stream_err *e, const char *what, const char *unit,
                    const mrb_column *col, mrb_diag *d)
{
    mrb_out_abort(o);
    if (e->werr) {
        mrb_error(d, mrb_noloc, "cannot write '%s': %s", path, strerror(e->werr));
        return MRB_EOUTPUT;
    }
    if (e->bad)
        mrb_error(d, mrb_noloc, "%s: '%s' is not finite at %.6g %s (the model's numbers overflow)", what,
                  col[e->bad - 1].label, e->at, unit);
    return -1;
}

int mrb_stream_partial(mrb_out *o, const char *dir, const char *base, const mrb_analysis *a, const char *at,
                       mrb_diag *d)
{
    if (!o->f) {                     /* the rows went into a table, which keeps them */
        mrb_error(d, mrb_noloc, "%s: interrupted%s", base, at);
        return -1;
    }
    char *part = mrb_result_path(dir ? dir : ".", base, a, ".partial.csv");
    free(o->path);
    o->path = mrb_xstrdup(part);     /* the commit frees its own copy */
    int rc = -1;
    if (mrb_out_commit(o, d))
        rc = MRB_EOUTPUT;
    else
        mrb_error(d, mrb_noloc, "%s: interrupted%s; the results so far are in %s", base, at, part);
    free(part);
    return rc;
}

void mrb_warn_tables(const mrb_model *m, const char *what, mrb_loc loc, mrb_diag *d)
{
    int n = 0, first = -1;
    for (int i = 0; i < m->nmount; i++)
        if (mrb_mount_varies(&m->mount[i])) {
            if (first < 0)
                first = i;
            n++;
        }
    if (first < 0)
        return;
    const mrb_mount *mt = &m->mount[first];
    double ref = 0;
    for (int w = 0; w < MRB_FT_N && !(ref > 0); w++)
        ref = mrb_mount_table(mt, w)->ref;
    if (n == 1)
        mrb_warning(d, loc, "%s takes the stiffness and loss of mount '%s' at %g Hz, its reference frequency: they "
                    "depend on frequency, and only analysis frequency follows their tables", what, mt->name, ref);
    else
        mrb_warning(d, loc, "%s takes the stiffness and loss of %d mounts that depend on frequency ('%s' and others) "
                    "at their reference frequencies ('%s': %g Hz); only analysis frequency follows their tables",
                    what, n, mt->name, mt->name, ref);
}

void mrb_travel_check(mrb_travel *tr, const mrb_model *m, double t, const double *q, const double *qi)
{
    if (!tr->listed) {                   /* once: a check per output row need not visit every mount */
        tr->listed = 1;
        tr->with = mrb_xmalloc((size_t)m->nmount * sizeof *tr->with + 1);
        for (int i = 0; i < m->nmount; i++)
            if (m->mount[i].pr->travel[0] > 0)
                tr->with[tr->nwith++] = i;
    }
    for (int w = 0; w < tr->nwith; w++) {
        int i = tr->with[w];
        const mrb_mount *mt = &m->mount[i];
        double defl[3], di[3] = {0, 0, 0}, force[3];
        mrb_mount_ops.response(m, i, q, NULL, 0, defl, force);
        if (qi) {
            mrb_mount_ops.response(m, i, qi, NULL, 0, di, force);
            for (int a = 0; a < 3; a++)
                defl[a] = hypot(defl[a], di[a]);
        }
        if (!tr->peak)
            tr->peak = mrb_xcalloc(6 * (size_t)m->nmount + 1, sizeof *tr->peak);
        for (int a = 0; a < 3; a++)
            if (fabs(defl[a]) > tr->peak[6L * i + 2 * a]) {
                tr->peak[6L * i + 2 * a] = fabs(defl[a]);
                tr->peak[6L * i + 2 * a + 1] = t;
            }
        if (tr->beyond && tr->beyond[i])
            continue;
        for (int a = 0; a < 3; a++)
            if (fabs(defl[a]) > mt->pr->travel[a]) {
                if (!tr->beyond)
                    tr->beyond = mrb_xcalloc((size_t)m->nmount, 1);
                tr->beyond[i] = 1;
                if (!tr->count++) {
                    tr->mount = i;
                    tr->axis = a;
                    tr->t = t;
                    tr->defl = defl[a];
                }
                break;
            }
    }
}

void mrb_travel_report(FILE *f, const mrb_travel *tr, const mrb_model *m)
{
    if (!tr->peak)
        return;
    const char *at = tr->harmonic ? "f [Hz]" : "t [s]";
    fprintf(f, "  rattle space: the mounts' largest deflection%s against their travel\n",
            tr->harmonic ? " amplitudes" : "s");
    fprintf(f, "  %-20s %4s %12s %12s %8s %12s\n", "mount", "axis", "|d| [mm]", "travel [mm]", "use [%]", at);
    for (int i = 0; i < m->nmount; i++) {
        const mrb_mount *mt = &m->mount[i];
        if (!(mt->pr->travel[0] > 0))
            continue;
        for (int a = 0; a < 3; a++) {
            double p = tr->peak[6L * i + 2 * a], use = 100 * p / mt->pr->travel[a];
            fprintf(f, "  %-20s %4c %12.6g %12.6g %8.1f %12.6g%s\n", a ? "" : mt->name, "PQR"[a], 1e3 * p,
                    1e3 * mt->pr->travel[a], use, tr->peak[6L * i + 2 * a + 1], use > 100 ? "  OVER" : "");
        }
    }
}

void mrb_travel_warn(mrb_travel *tr, const mrb_model *m, const char *what, mrb_loc loc, mrb_diag *d)
{
    if (tr->count) {
        const mrb_mount *mt = &m->mount[tr->mount];
        char others[64] = "";
        if (tr->count > 1)
            snprintf(others, sizeof others, " (and %d other mount%s)", tr->count - 1, tr->count > 2 ? "s" : "");
        if (tr->harmonic)
            mrb_warning(d, loc, "%s: mount '%s'%s deflects with an amplitude of %.4g mm along %c at f = %.6g Hz, beyond "
                        "its travel of %.4g mm: it would bottom out on its stops, which this linear model does not "
                        "represent", what, mt->name, others, 1e3 * tr->defl, "PQR"[tr->axis], tr->t,
                        1e3 * mt->pr->travel[tr->axis]);
        else
            mrb_warning(d, loc, "%s: mount '%s'%s deflects %.4g mm along %c at t = %.6g s, beyond its travel of %.4g mm: "
                        "it would bottom out on its stops, which this linear model does not represent", what, mt->name,
                        others, 1e3 * tr->defl, "PQR"[tr->axis], tr->t, 1e3 * mt->pr->travel[tr->axis]);
    }
    free(tr->beyond);
    free(tr->peak);
    free(tr->with);
    memset(tr, 0, sizeof *tr);
}

const mrb_element_ops *mrb_harmonic_element(const mrb_model *m, int e, const int *elem, int nelem, double hz,
                                            const double *Xr, const double *Xi, int *sel, int *i,
                                            double F[2][3], double Mo[2][3], double fg[2][3], double g[2][3])
{
    int body[2];
    const mrb_element_ops *op = mrb_element_at(m, e, i);
    *sel = 0;
    for (int s = 0; s < nelem; s++)
        *sel |= elem[s] == e;
    op->ends(m, *i, body);
    if (!*sel && body[0] != MRB_GROUND)
        return NULL;
    double T[9];
    op->harmonic(m, *i, hz, Xr, Xi, F, Mo);
    op->axes(m, *i, T);
    for (int p = 0; p < 2; p++) {
        mrb_m3_vec(T, F[p], fg[p]);
        for (int j = 0; body[0] == MRB_GROUND && j < 3; j++)
            g[p][j] -= fg[p][j];             /* on the ground: the opposite of that on the body */
    }
    return op;
}

void mrb_warn_unbalance(const mrb_model *m, const char *what, mrb_loc loc, mrb_diag *d)
{
    for (int l = 0; l < m->nload; l++)
        if (m->load[l].unbalance > 0 && !(m->load[l].speed > 0)) {
            mrb_warning(d, loc, "%s leaves out the unbalance of load '%s': it has no 'speed', so it turns only in "
                        "frequency analyses (give it 'speed N rpm')", what, m->load[l].name);
            return;
        }
}

void mrb_outcol_add(int *ncol, char ***label, const char ***unit, int **kind, int **mount, int **axis, int k,
                    const char *name, const char *what, const char *u)
{
    size_t n = (size_t)*ncol + 1;
    *label = mrb_xrealloc(*label, n * sizeof **label);
    *unit = mrb_xrealloc(*unit, n * sizeof **unit);
    *kind = mrb_xrealloc(*kind, n * sizeof **kind);
    *mount = mrb_xrealloc(*mount, n * sizeof **mount);
    *axis = mrb_xrealloc(*axis, n * sizeof **axis);
    size_t len = strlen(name) + strlen(what) + 1;
    (*label)[*ncol] = mrb_xmalloc(len);
    snprintf((*label)[*ncol], len, "%s%s", name, what);
    (*unit)[*ncol] = u;
    (*kind)[*ncol] = k;
    (*mount)[*ncol] = (*axis)[*ncol] = -1;
    (*ncol)++;
}

void mrb_outcol_free(int ncol, char **label, const char **unit, int *kind, int *mount, int *axis)
{
    for (int i = 0; label && i < ncol; i++)
        free(label[i]);
    free(label);
    free((void *)unit);
    free(kind);
    free(mount);
    free(axis);
}

int mrb_run_case(mrb_run_fn run, FILE *f, const mrb_model *m, const mrb_system *sys, const mrb_analysis *a,
                 const char *dir, mrb_table *tab, mrb_diag *d)
{
    mrb_model v;                             /* the loads and base motion it applies */
    int rc = run(f, mrb_model_case(m, a, &v), sys, a, dir, tab, d);
    mrb_model_case_free(&v);
    return rc;
}
