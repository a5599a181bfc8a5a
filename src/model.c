/* model.c -- the model's lifetime, DOF labels and time functions. */
#include "config.h"
#include "mrb.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

const char *const mrb_dof_names[6] = {"x", "y", "z", "alpha", "beta", "gamma"};

void mrb_model_free(mrb_model **mp)
{
    mrb_model *m = *mp;
    if (!m)
        return;
    for (int i = 0; i < m->nbody; i++) {
        for (int j = 0; j < m->body[i].npoint; j++)
            free(m->body[i].point[j].name);
        free(m->body[i].point);
        free(m->body[i].name);
    }
    for (int i = 0; i < m->nmount; i++)
        free(m->mount[i].name);
    for (int i = 0; i < m->nload; i++) {
        for (int j = 0; j < m->load[i].nterm; j++) {
            free(m->load[i].term[j].f.t);
            free(m->load[i].term[j].f.v);
        }
        free(m->load[i].term);
        free(m->load[i].name);
    }
    free(m->body);
    free(m->mount);
    free(m->load);
    free(m->analysis);
    free(m->title);
    free(m->file);
    free(m);
    *mp = NULL;
}

const char *mrb_dof_label(const mrb_model *m, long i, char *buf, size_t len)
{
    snprintf(buf, len, "%s.%s", m->body[i / 6].name, mrb_dof_names[i % 6]);
    return buf;
}

/* Edges are half-open: a rect is 1 on [start, start + width). */
double mrb_tfunc_eval(const mrb_tfunc *f, double t)
{
    switch (f->kind) {
    case MRB_TF_CONST:
        return 1;
    case MRB_TF_STEP:
        return t >= f->start ? 1 : 0;
    case MRB_TF_RECT:
        return t >= f->start && t < f->start + f->width ? 1 : 0;
    case MRB_TF_RAMP:
        return t < f->start ? 0 : t >= f->start + f->width ? 1 : (t - f->start) / f->width;
    case MRB_TF_HALFSINE:
        return t >= f->start && t < f->start + f->width ? sin(M_PI * (t - f->start) / f->width) : 0;
    case MRB_TF_SINE:           /* the phase counts from start, when given */
        if (!isfinite(f->start))
            return sin(2 * M_PI * f->freq * t + f->phase);
        return t >= f->start ? sin(2 * M_PI * f->freq * (t - f->start) + f->phase) : 0;
    case MRB_TF_TABLE: {
        if (t <= f->t[0])
            return f->v[0];
        if (t >= f->t[f->n - 1])
            return f->v[f->n - 1];
        int lo = 0, hi = f->n - 1;
        while (hi - lo > 1) {
            int mid = (lo + hi) / 2;
            if (f->t[mid] <= t)
                lo = mid;
            else
                hi = mid;
        }
        double w = (t - f->t[lo]) / (f->t[hi] - f->t[lo]);
        return f->v[lo] + w * (f->v[hi] - f->v[lo]);
    }
    }
    return 0;
}
