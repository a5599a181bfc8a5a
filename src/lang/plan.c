/* plan.c -- what a body or mount statement run again and again keeps of
 * its items from one pass to the next.
 *
 * In a loop, a mount's kind (stiffness, damping, loss, axes, travel) or a
 * body's mass, inertia and shape is most often the same in every pass,
 * while its ends or its place change: f[i] : foot { connect ground to p[i]
 * at ... }.  When every item the kind is read from is steady
 * (mrbl_steady: a number, a global let, or a pure expression whose value
 * is kept), a pass reads those items to the values it read before, with
 * the same evaluations counted and nothing reported.  So the statement
 * keeps a plan, made in a pass after its first one (which only marks it
 * seen) that begins steady, reports nothing and counts what it planned:
 * from the second pass for items that are numbers or lets, from the third
 * for expressions, whose values are kept from their second evaluation.
 * The plan holds its items as they were (the nodes), how many evaluations
 * they counted, the local names bound then, and what its caller made of
 * them (mount.c, body.c).  A later pass whose items are the same nodes and
 * still steady takes that instead of reading them again; anything else
 * reads them in full.  A statement run once keeps nothing.  Plans (and the
 * item lists of typed statements, control.c) have a bound of their own,
 * PLAN_MAX_BYTES, apart from the kept values': were they counted with
 * those, a model of many plans could leave a value unkept that would have
 * been kept, and count more evaluations than it did. */
#include "config.h"
#include "lang/eval.h"

#include <string.h>

static char seen;                    /* a slot's statement has run once */

#define PLAN_MAX_BYTES ((size_t)64 << 20)

void *mrbl_keep(ev *e, void **slot, size_t bytes)
{
    if (!*slot) {
        *slot = &seen;
        return NULL;
    }
    if (*slot != &seen || e->plan_bytes + bytes > PLAN_MAX_BYTES)
        return NULL;
    e->plan_bytes += bytes;
    return *slot = mrb_arena_alloc(&e->perm, bytes);
}

const void *mrbl_kept(const void *slot)
{
    return slot == &seen ? NULL : slot;
}

/* The evaluations that reading blk's items counts, all but those it reads
 * in each pass anyway (reads gives 0 for them), when all are steady here;
 * -1 when one is not, or blk cannot be kept. */
static int steady_reads(const ev *e, const mrb_node *blk, mrbl_plan_reads reads)
{
    int k = 0, n = 0;
    if (blk->broken)
        return -1;
    for (const mrb_node *it = blk->list; it; it = it->next, k++) {
        int r = k == MRBL_PLAN_ITEMS ? -1 : reads(e, it);
        if (r < 0)
            return -1;
        n += r;
    }
    return n;
}

/* Does blk hold the items plan was made from?  A statement's items are the
 * same nodes in each pass (a type cannot be defined again), so this holds
 * whenever a plan is found: checked all the same, as it costs little. */
static int same_items(const mrbl_plan *plan, const mrb_node *blk)
{
    int k = 0;
    for (const mrb_node *it = blk->list; it; it = it->next, k++)
        if (k == plan->n || it->kind != plan->item[k].kind || it->op != plan->item[k].op ||
            it->a != plan->item[k].a || it->b != plan->item[k].b)
            return 0;
    return k == plan->n;
}

/* Are the local names bound here those bound when plan was made?  Then
 * what was steady then is steady now: a kept value is never dropped, and
 * a let stays a let.  The names are compared as pointers: a loop's
 * variable and a type's parameters are the same strings in each pass. */
static int same_scope(const ev *e, const mrbl_plan *plan)
{
    if (plan->nscope != e->nscope)
        return 0;
    for (int k = 0; k < plan->nscope; k++)
        if (plan->scope[k] != e->scope[k].name)
            return 0;
    return 1;
}

const mrbl_plan *mrbl_plan_for(const ev *e, const mrb_node *stmt, const mrb_node *blk, mrbl_plan_reads reads)
{
    const mrbl_plan *plan = stmt ? mrbl_kept(stmt->plan) : NULL;
    if (!plan || !same_items(plan, blk))
        return NULL;
    return same_scope(e, plan) || steady_reads(e, blk, reads) == plan->nread ? plan : NULL;
}

int mrbl_plan_count(ev *e, const mrbl_plan *plan)
{
    /* the depth as may_evaluate checks it (0 where statements run) */
    if (e->depth >= MRB_MAX_DEPTH || e->evaluations + plan->nread > mrb_diag_limit(e->d, MRB_LIMIT_EVALUATIONS))
        return 0;
    e->evaluations += plan->nread;
    return 1;
}

mrbl_plan_mark mrbl_plan_start(const ev *e, const mrb_node *blk, mrbl_plan_reads reads)
{
    mrbl_plan_mark mk = {steady_reads(e, blk, reads), mrb_diag_errors(e->d), e->evaluations, 0};
    return mk;
}

void mrbl_plan_read(const ev *e, mrbl_plan_mark *mk)
{
    mk->clean = mk->nread >= 0 && mrb_diag_errors(e->d) == mk->errors && e->evaluations - mk->evaluations == mk->nread;
}

void *mrbl_plan_keep(ev *e, const mrb_node *stmt, const mrb_node *blk, mrbl_plan_mark mk, size_t size)
{
    mrb_node *w = (mrb_node *)stmt;          /* a cache: the tree is unchanged */
    if (!w || (w->plan && !mk.clean))
        return NULL;
    mrbl_plan *plan = mrbl_keep(e, &w->plan, size);       /* zeroed; NULL in the first pass */
    if (!plan)
        return NULL;
    for (const mrb_node *it = blk->list; it; it = it->next, plan->n++) {
        plan->item[plan->n].kind = it->kind;
        plan->item[plan->n].op = it->op;
        plan->item[plan->n].a = it->a;
        plan->item[plan->n].b = it->b;
    }
    plan->nread = mk.nread;
    plan->nscope = e->nscope <= MRBL_PLAN_SCOPE ? e->nscope : -1;
    for (int k = 0; k < e->nscope && k < MRBL_PLAN_SCOPE; k++)
        plan->scope[k] = e->scope[k].name;
    return plan;
}
