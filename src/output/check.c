/* check.c -- the check summary: each body's mass, centre and inertia, each
 * mount's axes and global stiffness, the DOF count and the rigid-body modes. */
#include "config.h"
#include "mrb.h"
#include "base/linalg.h"
#include "base/util.h"
#include "output/out.h"

#include <cholmod.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

static const char *end_name(const mrb_model *m, int b)
{
    return b == MRB_GROUND ? "ground" : m->body[b].name;
}

static void m3_print(FILE *f, const char *indent, const char *label, const double A[9], const char *unit)
{
    for (int i = 0; i < 3; i++)
        fprintf(f, "%s%-12s [ %13.6g %13.6g %13.6g ]%s%s\n", indent, i == 0 ? label : "", A[3 * i],
                A[3 * i + 1], A[3 * i + 2], i == 0 ? " " : "", i == 0 ? unit : "");
}

int mrb_report_check(FILE *f, const mrb_model *m, const mrb_system *sys)
{
    fputs("model: ", f);
    mrb_fputs_printable(f, m->file);
    fputc('\n', f);
    if (m->title) {
        fputs("title: ", f);
        mrb_fputs_printable(f, m->title);
        fputc('\n', f);
    }
    fprintf(f, "%d bod%s, %d mount%s, ", m->nbody, m->nbody == 1 ? "y" : "ies", m->nmount, m->nmount == 1 ? "" : "s");
    if (m->nlink)
        fprintf(f, "%d link%s, ", m->nlink, m->nlink == 1 ? "" : "s");
    if (m->njoint)
        fprintf(f, "%d joint%s, ", m->njoint, m->njoint == 1 ? "" : "s");
    if (m->nmpc)
        fprintf(f, "%d constraint%s, ", m->nmpc, m->nmpc == 1 ? "" : "s");
    fprintf(f, "%d load%s, %ld DOFs\n", m->nload, m->nload == 1 ? "" : "s", sys->nfull);
    if (sys->T)
        fprintf(f, "constraints: %d equation%s, %d of them dependent (dropped); %ld DOF%s left free\n", sys->nrows,
                sys->nrows == 1 ? "" : "s", sys->nredundant, sys->n, sys->n == 1 ? "" : "s");
    int detail = m->nbody <= 50;
    if (!detail)
        fprintf(f, "(per-body and per-mount details are printed for models of up to 50 bodies)\n");
    for (int b = 0; detail && b < m->nbody; b++) {
        const mrb_body *bd = &m->body[b];
        double w[3], V[9];
        mrb_sym3_eig(bd->pr->J, w, V);
        fprintf(f, "\nbody %s\n", bd->name);
        fprintf(f, "  mass         %.6g kg\n", bd->mass);
        fprintf(f, "  centre       (%.6g, %.6g, %.6g) m\n", bd->c[0], bd->c[1], bd->c[2]);
        m3_print(f, "  ", "inertia", bd->pr->J, "kg*m^2 about the centre, global axes");
        fprintf(f, "  principal    %.6g, %.6g, %.6g kg*m^2\n", w[0], w[1], w[2]);
        if (!bd->npart)
            continue;
        for (int k = 0; k < 3; k++)
            fprintf(f, "  axis %d       (%9.6f, %9.6f, %9.6f)  of %.6g kg*m^2\n", k + 1, mrb_nz(V[k]), mrb_nz(V[3 + k]),
                    mrb_nz(V[6 + k]), w[k]);
        fprintf(f, "  made of %d part%s (the sums above, about the combined centre):\n", bd->npart,
                bd->npart == 1 ? "" : "s");
        for (int k = 0; k < bd->npart; k++) {
            const mrb_body *p = &bd->part[k];
            int point = !p->pr->shape && p->pr->J[0] == 0 && p->pr->J[4] == 0 && p->pr->J[8] == 0;
            fprintf(f, "    %-14s %10.6g kg at (%.6g, %.6g, %.6g) m%s\n", p->name, p->mass, p->c[0], p->c[1], p->c[2],
                    point ? ", a point mass" : "");
        }
    }
    for (int i = 0; detail && i < m->nmount; i++) {
        const mrb_mount *mt = &m->mount[i];
        double k[9];
        mrb_axes_matrix(mt->pr->T, mt->pr->k, k);
        fprintf(f, "\nmount %s: %s to %s\n", mt->name, end_name(m, mt->body[0]), end_name(m, mt->body[1]));
        if (!memcmp(mt->p[0], mt->p[1], sizeof mt->p[0]))
            fprintf(f, "  at           (%.6g, %.6g, %.6g) m\n", mt->p[1][0], mt->p[1][1], mt->p[1][2]);
        else
            fprintf(f, "  at           (%.6g, %.6g, %.6g) m to (%.6g, %.6g, %.6g) m\n", mt->p[0][0], mt->p[0][1],
                    mt->p[0][2], mt->p[1][0], mt->p[1][1], mt->p[1][2]);
        double centre[3];
        mrb_mount_centre(m, mt, centre);
        if (memcmp(centre, mt->p[0], sizeof centre) || memcmp(centre, mt->p[1], sizeof centre))
            fprintf(f, "  centre       (%.6g, %.6g, %.6g) m (the elastic centre, where the spring acts)\n",
                    centre[0], centre[1], centre[2]);
        static const char *const ax[3] = {"P", "Q", "R"};
        for (int a = 0; a < 3; a++)
            fprintf(f, "  axis %s       (%9.6f, %9.6f, %9.6f)  k %.6g N/m  c %.6g N*s/m\n", ax[a], mt->pr->T[a],
                    mt->pr->T[3 + a], mt->pr->T[6 + a], mt->pr->k[a], mt->pr->c[a]);
        if (mt->pr->kr[0] || mt->pr->kr[1] || mt->pr->kr[2])
            fprintf(f, "  rotational   k %.6g, %.6g, %.6g N*m/rad\n", mt->pr->kr[0], mt->pr->kr[1], mt->pr->kr[2]);
        int uniform = 1;
        for (int a = 0; a < 3; a++)
            uniform &= mt->pr->lossv[a] == mt->pr->loss && mt->pr->lossr[a] == mt->pr->loss;
        if (mt->pr->loss > 0 && uniform)
            fprintf(f, "  loss factor  %.6g (stiffness k (1 + i %.6g))\n", mt->pr->loss, mt->pr->loss);
        else if (mt->pr->loss > 0)
            fprintf(f, "  loss factor  P, Q, R %.6g, %.6g, %.6g; rotational %.6g, %.6g, %.6g\n", mt->pr->lossv[0],
                    mt->pr->lossv[1], mt->pr->lossv[2], mt->pr->lossr[0], mt->pr->lossr[1], mt->pr->lossr[2]);
        if (mt->pr->travel[0] > 0)
            fprintf(f, "  travel       %.6g, %.6g, %.6g mm along P, Q, R\n", 1e3 * mt->pr->travel[0], 1e3 * mt->pr->travel[1],
                    1e3 * mt->pr->travel[2]);
        static const char *const tname[4] = {"stiffness", "rotational stiffness", "loss", "rotational loss"};
        for (int w = 0; w < MRB_FT_N; w++) {
            const mrb_ftable *t = mrb_mount_table(mt, w);
            if (!t->n)
                continue;
            fprintf(f, "  %s against frequency: %d points, %.6g to %.6g Hz; the values above are at %.6g Hz\n",
                    tname[w], t->n, t->f[0], t->f[t->n - 1], t->ref);
        }
        m3_print(f, "  ", "global k", k, "N/m");
    }
    for (int i = 0; detail && i < m->nlink; i++) {
        const mrb_link *lk = &m->link[i];
        fprintf(f, "\nlink %s: %s to %s\n", lk->name, end_name(m, lk->body[0]), end_name(m, lk->body[1]));
        fprintf(f, "  at           (%.6g, %.6g, %.6g) m to (%.6g, %.6g, %.6g) m, length %.6g m\n", lk->p[0][0],
                lk->p[0][1], lk->p[0][2], lk->p[1][0], lk->p[1][1], lk->p[1][2], lk->length);
        fprintf(f, "  line         (%9.6f, %9.6f, %9.6f)  k %.6g N/m  c %.6g N*s/m\n", mrb_nz(lk->e[0]),
                mrb_nz(lk->e[1]), mrb_nz(lk->e[2]), lk->k, lk->c);
        if (lk->loss > 0)
            fprintf(f, "  loss factor  %.6g\n", lk->loss);
    }
    static const char *const jkind[4] = {"rigid", "ball", "hinge", "slider"};
    static const char *const holds[4] = {"all six relative motions", "the three translations",
                                         "the translations and the rotations across the axis",
                                         "the rotations and the translations across the axis"};
    for (int i = 0; detail && i < m->njoint; i++) {
        const mrb_joint *jt = &m->joint[i];
        fprintf(f, "\njoint %s: %s, %s to %s\n", jt->name, jkind[jt->kind], end_name(m, jt->body[0]),
                end_name(m, jt->body[1]));
        fprintf(f, "  at           (%.6g, %.6g, %.6g) m\n", jt->p[0], jt->p[1], jt->p[2]);
        if (jt->kind == MRB_JOINT_HINGE || jt->kind == MRB_JOINT_SLIDER)
            fprintf(f, "  axis         (%9.6f, %9.6f, %9.6f)\n", mrb_nz(jt->axis[0]), mrb_nz(jt->axis[1]),
                    mrb_nz(jt->axis[2]));
        fprintf(f, "  holds        %s\n", holds[jt->kind]);
    }
    for (int i = 0; detail && i < m->nmpc; i++) {
        const mrb_mpc *mp = &m->mpc[i];
        char lab[300];
        fprintf(f, "\nconstraint %s:", mp->name);
        for (int k = 0; k < mp->nterm; k++)
            fprintf(f, " %s %.6g %s", k == 0 ? (mp->c[k] < 0 ? "-" : "") : mp->c[k] < 0 ? "-" : "+", fabs(mp->c[k]),
                    mrb_dof_label(m, mp->dof[k], lab, sizeof lab));
        fprintf(f, " = 0\n");
    }
    for (int i = 0; detail && i < m->nload; i++) {
        const mrb_load *ld = &m->load[i];
        fprintf(f, "\nload %s: on %s at (%.6g, %.6g, %.6g) m, %d term%s\n", ld->name, m->body[ld->body].name,
                ld->p[0], ld->p[1], ld->p[2], ld->nterm, ld->nterm == 1 ? "" : "s");
        if (ld->unbalance > 0) {
            fprintf(f, "  unbalance    %.6g kg*m turning about (%.6f, %.6f, %.6f), at t = 0 along (%.6f, %.6f, %.6f)\n",
                    ld->unbalance, ld->spin[0], ld->spin[1], ld->spin[2], ld->ub_u[0], ld->ub_u[1], ld->ub_u[2]);
            if (ld->speed > 0)
                fprintf(f, "  speed        %.6g rpm (%.6g Hz): %.6g N turning, in its 2 terms\n", ld->speed * 30 / M_PI,
                        ld->speed / (2 * M_PI), ld->unbalance * ld->speed * ld->speed);
            else
                fprintf(f, "  speed        none: it acts in frequency analyses, as m e w^2 at each frequency\n");
        }
    }
    if (m->has_gravity)
        fprintf(f, "\ngravity (%.6g, %.6g, %.6g) m/s^2\n", m->gravity[0], m->gravity[1], m->gravity[2]);
    if (m->modal_zeta > 0)
        fprintf(f, "\ndamping of the model: modal, zeta = %.6g for every mode\n", m->modal_zeta);
    else if (m->has_rayleigh)
        fprintf(f, "\ndamping of the model: Rayleigh, C += %.6g M + %.6g K\n", m->rayleigh[0], m->rayleigh[1]);
    for (int i = 0; i < m->nbases; i++) {
        static const char *const kind[] = {"", "displacement", "velocity", "acceleration"};
        static const char *const unit[] = {"", "m", "m/s", "m/s^2"};
        const mrb_basemotion *b = &m->bases[i];
        if (m->nbases == 1 && !strcmp(b->name, "base"))
            fprintf(f, "\nbase moves: %s, %d term%s", kind[b->kind], b->nterm, b->nterm == 1 ? "" : "s");
        else
            fprintf(f, "\nbase motion %s: %s, %d term%s", b->name, kind[b->kind], b->nterm, b->nterm == 1 ? "" : "s");
        for (int k = 0; k < b->nterm && k < 4; k++)
            fprintf(f, "%s(%.6g, %.6g, %.6g) %s", k ? ", " : " ", b->term[k].amp[0], b->term[k].amp[1],
                    b->term[k].amp[2], unit[b->kind]);
        fprintf(f, "\n");
    }
    char *desc = NULL;
    int r = mrb_rigid_modes(m, sys, &desc);
    if (r == -1)
        fprintf(f, "\nrigid-body modes: not counted (more than %ld DOFs)\n", MRB_DENSE_LIMIT);
    else if (r < 0)
        fprintf(f, "\nrigid-body modes: not counted (the eigensolver failed)\n");
    else if (r == 0)
        fprintf(f, m->njoint || m->nmpc ? "\nrigid-body modes: 0 (every motion is held by a mount or a joint)\n"
                   : "\nrigid-body modes: 0 (every motion is held by a mount)\n");
    else
        fprintf(f, "\nrigid-body modes: %d (%s)\n", r, desc ? desc : "");
    free(desc);
    return r;
}
