/* summary.c -- summary.json: what a run found, for scripts, written with
 * jansson beside the CSV files by 'mrb run': the model (mass properties,
 * DOFs, rigid-body modes), and for each analysis its headline results
 * (frequencies with their dominant coordinate and energy share, peaks,
 * RMS values, spectra's peaks), and every warning.  The analyses add to
 * the summary while one is open (mrb_summary_open); a library user who
 * opens none gets none. */
#include "config.h"
#include "mrb.h"
#include "base/util.h"
#include "output/out.h"

#include <errno.h>
#include <jansson.h>
#include <stdlib.h>
#include <string.h>

static json_t *summary;                      /* the open summary, or NULL */

/* A JSON string of model text, which need not be UTF-8: bytes above 127
 * of a text that is not become '?'. */
static json_t *jstr(const char *s)
{
    json_t *j = json_string(s);
    if (j)
        return j;
    char *c = mrb_xstrdup(s);
    for (char *p = c; *p; p++)
        if ((unsigned char)*p > 127)
            *p = '?';
    j = json_string(c);
    free(c);
    return j ? j : json_string("");
}

static json_t *vec(const double *x, int n)
{
    json_t *a = json_array();
    for (int i = 0; i < n; i++)
        json_array_append_new(a, json_real(x[i] == 0 ? 0 : x[i]));
    return a;
}

void mrb_summary_open(const mrb_model *m, const mrb_system *sys, int rigid)
{
    json_decref(summary);
    summary = json_object();
    json_object_set_new(summary, "mrb", json_string(PACKAGE_VERSION));
    json_t *mo = json_object();
    if (m->title)
        json_object_set_new(mo, "title", jstr(m->title));
    json_object_set_new(mo, "file", jstr(m->file ? m->file : ""));
    json_object_set_new(mo, "bodies", json_integer(m->nbody));
    json_object_set_new(mo, "mounts", json_integer(m->nmount));
    json_object_set_new(mo, "links", json_integer(m->nlink));
    json_object_set_new(mo, "joints", json_integer(m->njoint));
    json_object_set_new(mo, "dofs", json_integer(sys->nfull));
    json_object_set_new(mo, "free_dofs", json_integer(sys->n));
    if (rigid >= 0)
        json_object_set_new(mo, "rigid_body_modes", json_integer(rigid));
    double mass = 0;
    json_t *bl = json_array();
    for (int b = 0; b < m->nbody; b++) {
        mass += m->body[b].mass;
        if (b >= 1000)
            continue;                        /* the totals count them all */
        json_t *bo = json_object();
        json_object_set_new(bo, "name", jstr(m->body[b].name));
        json_object_set_new(bo, "mass", json_real(m->body[b].mass));
        json_object_set_new(bo, "centre", vec(m->body[b].c, 3));
        json_t *J = json_array();
        for (int i = 0; i < 3; i++)
            json_array_append_new(J, vec(m->body[b].pr->J + 3 * i, 3));
        json_object_set_new(bo, "inertia", J);
        json_array_append_new(bl, bo);
    }
    json_object_set_new(mo, "mass", json_real(mass));
    json_object_set_new(mo, "body", bl);
    json_object_set_new(summary, "model", mo);
    json_object_set_new(summary, "analyses", json_array());
}

void *mrb_summary_analysis(const char *kind, const mrb_analysis *a)
{
    if (!summary)
        return NULL;
    json_t *o = json_object();
    json_object_set_new(o, "kind", json_string(kind));
    json_object_set_new(o, "number", json_integer(a ? a->ordinal : 1));
    if (a && a->loads)
        json_object_set_new(o, "loads", jstr(a->loads));
    json_array_append_new(json_object_get(summary, "analyses"), o);
    return o;
}

void mrb_summary_row(void *analysis, const char *list, const char *label, const char *unit, int n, const char *const *key,
                     const double *val)
{
    json_t *o = analysis;
    if (!o)
        return;
    json_t *l = json_object_get(o, list);
    if (!l) {
        l = json_array();
        json_object_set_new(o, list, l);
    }
    json_t *r = json_object();
    if (label)
        json_object_set_new(r, "output", jstr(label));
    if (unit)
        json_object_set_new(r, "unit", jstr(unit));
    for (int i = 0; i < n; i++)
        json_object_set_new(r, key[i], json_real(val[i] == 0 ? 0 : val[i]));
    json_array_append_new(l, r);
}

int mrb_summary_close(const char *dir, mrb_diag *d)
{
    if (!summary)
        return 0;
    /* every warning the run gave, one string each */
    json_t *w = json_array();
    const char *t = mrb_diag_text(d);
    for (const char *p = t; p && *p;) {
        const char *e = strchr(p, '\n');
        size_t n = e ? (size_t)(e - p) : strlen(p);
        if (memmem(p, n, ": warning: ", 11)) {
            char *s = mrb_xmalloc(n + 1);
            memcpy(s, p, n);
            s[n] = 0;
            json_array_append_new(w, jstr(s));
            free(s);
        }
        p = e ? e + 1 : p + n;
    }
    json_object_set_new(summary, "warnings", w);
    int rc = 0;
    if (dir) {
        char *path = mrb_path_join(dir, "summary.json");
        mrb_out o;
        if (mrb_out_open(&o, path, d))
            rc = MRB_EOUTPUT;
        else if (json_dumpf(summary, o.f, JSON_INDENT(1) | JSON_REAL_PRECISION(10) | JSON_ENSURE_ASCII) ||
                 fputc('\n', o.f) == EOF) {
            mrb_error(d, mrb_noloc, "cannot write '%s'", path);
            mrb_out_abort(&o);
            rc = MRB_EOUTPUT;
        } else
            rc = mrb_out_commit(&o, d) ? MRB_EOUTPUT : 0;
        free(path);
    }
    json_decref(summary);
    summary = NULL;
    return rc;
}
