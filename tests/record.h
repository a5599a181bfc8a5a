/* record.h -- the tests' record of a transient: the output callback keeps
 * every row of displacements and velocities (internal to the tests). */
#ifndef MRB_TEST_RECORD_H
#define MRB_TEST_RECORD_H

#include <stdlib.h>
#include <string.h>

typedef struct record {
    long n, cap, k;
    double *t, *q, *v;
} record;

static int keep(void *user, double t, const double *q, const double *v, const double *a)
{
    (void)a;
    record *r = user;
    if (r->k == r->cap) {
        r->cap = r->cap ? 2 * r->cap : 1024;
        r->t = realloc(r->t, (size_t)r->cap * sizeof *r->t);
        r->q = realloc(r->q, (size_t)(r->cap * r->n) * sizeof *r->q);
        r->v = realloc(r->v, (size_t)(r->cap * r->n) * sizeof *r->v);
    }
    r->t[r->k] = t;
    memcpy(r->q + r->k * r->n, q, (size_t)r->n * sizeof *q);
    memcpy(r->v + r->k * r->n, v, (size_t)r->n * sizeof *v);
    r->k++;
    return 0;
}

static void record_free(record *r)
{
    free(r->t);
    free(r->q);
    free(r->v);
}

#endif
