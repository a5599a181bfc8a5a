/* mount.c -- the mount statement: its ends (connect ... to ... at), axes
 * (orient), stiffness, damping and loss factor. */
#include "config.h"
#include "lang/eval.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

void mrbl_do_mount(ev *e, const mrb_node *blk)
{
    static const int allowed[] = {-2, K_STIFFNESS, K_DAMPING, K_RSTIFFNESS, K_RDAMPING, K_LOSS, K_ORIENT};
    mrb_model *m = e->m;
    int bad = !mrbl_check_items(e, blk, allowed, 7, "mount");
    if (!mrbl_new_name(e, &e->mounts, blk->s, blk->loc, "mount", m->mount, sizeof *m->mount, offsetof(mrb_mount, loc)))
        bad = 1;
    mrb_mount mt;
    memset(&mt, 0, sizeof mt);
    mt.loc = blk->loc;
    mrb_m3_eye(mt.T);
    const mrb_node *cn = NULL, *it;
    for (it = blk->list; it; it = it->next)
        if (it->kind == N_CONNECT)
            cn = it;
    if (!cn) {
        if (!blk->broken)
            mrb_error(e->d, blk->loc, "mount '%s' has no 'connect A to B at P'", blk->s);
        bad = 1;
    } else {
        mrb_node endv[2];
        const mrb_node *ends[2] = {&endv[0], &endv[1]};
        for (int k = 0; k < 2; k++) {
            if (!mrbl_resolve_end(e, k ? cn->b : cn->a, &endv[k])) {
                endv[k].s = "ground";
                mt.body[k] = -2;
                bad = 1;
                continue;
            }
            mt.body[k] = mrbl_end_body(e, ends[k]);
            if (mt.body[k] == -2)
                bad = 1;
        }
        if (!bad && mt.body[0] == MRB_GROUND && mt.body[1] == MRB_GROUND) {
            mrb_error(e->d, cn->loc, "mount '%s' joins ground to ground", blk->s);
            bad = 1;
        } else if (!bad && mt.body[0] == mt.body[1]) {
            mrb_error(e->d, cn->loc, "mount '%s' joins body '%s' to itself", blk->s, ends[0]->s);
            bad = 1;
        }
        if (!ends[0]->a && !ends[1]->a) {
            mrb_error(e->d, cn->loc, "mount '%s' needs a point: 'connect %s to %s at P'", blk->s, ends[0]->s,
                      ends[1]->s);
            bad = 1;
        }
        for (int k = 0; k < 2; k++)
            if (ends[k]->a && !mrbl_want_point(e, ends[k]->a, mt.p[k]))
                bad = 1;
        if (!ends[0]->a)                 /* one point for both ends */
            memcpy(mt.p[0], mt.p[1], sizeof mt.p[0]);
        if (!ends[1]->a)
            memcpy(mt.p[1], mt.p[0], sizeof mt.p[1]);
    }
    if ((it = mrbl_find_item(blk, K_ORIENT)) && !mrbl_orientation(e, it->a, mt.T))
        bad = 1;
    static const struct { int kw; double off; const char *what; int req; } props[] = {
        {K_STIFFNESS, offsetof(mrb_mount, k), "stiffness", 1},
        {K_DAMPING, offsetof(mrb_mount, c), "damping", 0},
        {K_RSTIFFNESS, offsetof(mrb_mount, kr), "rotational stiffness", 0},
        {K_RDAMPING, offsetof(mrb_mount, cr), "rotational damping", 0},
    };
    const mrb_dim dims[4] = {mrb_dim_stiffness, mrb_dim_damping, mrb_dim_rstiff, mrb_dim_rdamp};
    for (int k = 0; k < 4; k++) {
        double *dst = (double *)((char *)&mt + (size_t)props[k].off);
        if (!(it = mrbl_find_item(blk, props[k].kw))) {
            if (props[k].req && !blk->broken) {
                mrb_error(e->d, blk->loc, "mount '%s' has no stiffness: give 'stiffness (P, Q, R)' in N/m", blk->s);
                bad = 1;
            }
            continue;
        }
        value v = mrbl_eval(e, it->a);
        if (!mrbl_want_vec(e, it->a, &v, 3, dims[k], props[k].what, 1, dst)) {
            bad = 1;
            continue;
        }
        for (int i = 0; i < 3; i++)
            if (dst[i] < 0) {
                mrb_error(e->d, it->a->loc, "%s must not be negative, got %g", props[k].what, dst[i]);
                bad = 1;
                break;
            }
    }
    if ((it = mrbl_find_item(blk, K_LOSS))) {
        value v = mrbl_eval(e, it->a);
        if (!mrbl_want_num(e, it->a, &v, mrb_dim_none, "loss"))
            bad = 1;
        else if (!(v.x >= 0 && v.x <= 10)) {
            mrb_error(e->d, it->a->loc, "a loss factor is between 0 and 10 (0.05 to 0.3 for rubber), got %g", v.x);
            bad = 1;
        } else
            mt.loss = v.x;
    }
    if (bad)
        return;
    /* store a mount to ground with the body at end j */
    if (mt.body[1] == MRB_GROUND) {
        int tb = mt.body[0];
        mt.body[0] = mt.body[1];
        mt.body[1] = tb;
        double tp[3];
        memcpy(tp, mt.p[0], sizeof tp);
        memcpy(mt.p[0], mt.p[1], sizeof tp);
        memcpy(mt.p[1], tp, sizeof tp);
    }
    m->mount = mrbl_grow(m->mount, m->nmount, &e->capmount, sizeof *m->mount);
    mt.name = mrb_xstrdup(blk->s);
    m->mount[m->nmount] = mt;
    mrb_tab_put(&e->mounts, m->mount[m->nmount].name, m->nmount);
    m->nmount++;
}
