/* output.c -- result files are written to a temporary file beside their
 * final name and renamed when complete, so no run leaves half a file. */
#include "config.h"
#include "mrb.h"
#include "util.h"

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
