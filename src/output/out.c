/* out.c -- result files are written to a temporary file beside their final
 * name and renamed when complete, so no run leaves half a file; CSV fields,
 * result names, and the body selection of streamed results. */
#include "config.h"
#include "mrb.h"
#include "base/util.h"
#include "output/out.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

int mrb_out_open(mrb_out *o, const char *path, mrb_diag *d)
{
    memset(o, 0, sizeof *o);
    o->path = mrb_xstrdup(path);
    o->tmp = mrb_xmalloc(strlen(path) + 16);
    sprintf(o->tmp, "%s.tmp.XXXXXX", path);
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
        free(o->path);
        free(o->tmp);
        memset(o, 0, sizeof *o);
        return -1;
    }
    free(o->path);
    free(o->tmp);
    memset(o, 0, sizeof *o);
    return 0;
}

void mrb_out_abort(mrb_out *o)
{
    if (o->f)
        fclose(o->f);
    if (o->tmp)
        unlink(o->tmp);
    free(o->path);
    free(o->tmp);
    memset(o, 0, sizeof *o);
}

int mrb_mkdir_p(const char *dir, mrb_diag *d)
{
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
    if (!strpbrk(s, ",\"\n")) {
        fputs(s, f);
        return;
    }
    fputc('"', f);                   /* RFC 4180: a field with a comma is quoted, '"' doubled */
    for (; *s; s++) {
        if (*s == '"')
            fputc('"', f);
        fputc(*s, f);
    }
    fputc('"', f);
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
    else if (a->bodies)
        fprintf(f, "  %d of %d bodies written (bodies \"%s\")\n", n, m->nbody, a->bodies);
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
