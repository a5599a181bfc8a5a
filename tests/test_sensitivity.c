/* test_sensitivity.c -- the sensitivity analysis against closed forms and
 * against central differences of the re-solved model: the frequency of a
 * body on four mounts by its stiffness and mass, the static sag, every
 * frequency of a coupled powertrain and of a model with a hinge by
 * stiffnesses, positions and angles, a repeated pair, and the overrides in
 * SI units that the analysis reads the model again with. */
#include "mrb.h"
#include "check.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static mrb_model *read_model(const char *src, mrb_diag *d)
{
    mrb_model *m = mrb_parse_string("test.mrb", src, NULL, 0, d);
    TRUE("model parses", m != NULL);
    return m;
}

/* The index of let name in m, -1 none. */
static int let_of(const mrb_model *m, const char *name)
{
    for (int i = 0; i < m->nlet; i++)
        if (!strcmp(m->let[i].name, name))
            return i;
    return -1;
}

/* The frequencies (Hz) and energies and the static deflection of m with let
 * name at x (SI), into freq (nfreq), en (n x nfreq) and q (may be NULL). */
static int solve_at(const mrb_model *m, const char *name, double x, double *freq, double *en, double *q, int nfreq,
                    mrb_diag *d)
{
    mrb_define def = {.name = name, .si = 1, .x = x};
    mrb_model *mp = mrb_model_reread(m, &def, 1, d);
    if (!mp)
        return -1;
    mrb_system sys = {0};
    mrb_modal r;
    int rc = mrb_assemble(mp, &sys, d) || mrb_modal_solve(&sys, 0, &r, d) ? -1 : 0;
    if (!rc) {
        for (int k = 0; k < nfreq && k < r.nmodes; k++) {
            freq[k] = r.freq[k];
            if (en)
                memcpy(en + (size_t)k * (size_t)r.n, r.energy + (size_t)k * (size_t)r.n, (size_t)r.n * sizeof *en);
        }
        if (q)
            rc = mrb_static(mp, &sys, 0, q, d);
        mrb_modal_free(&r);
    }
    mrb_system_free(&sys);
    mrb_model_free(&mp);
    return rc;
}

/* Every analytic df/dp of m against (f(p + h) - f(p - h)) / 2h, h = rel |p|;
 * returns the largest difference relative to the largest |df/dp|. */
static double check_frequencies(const char *what, const mrb_model *m, const mrb_sensitivity_result *r, int j,
                                double rel, double tol, mrb_diag *d)
{
    const mrb_let *l = &m->let[r->param[j]];
    int nm = r->nmodes;
    double h = rel * fabs(l->value), *fp = calloc((size_t)nm, sizeof *fp), *fm = calloc((size_t)nm, sizeof *fm);
    TRUE("re-solved at p + h", solve_at(m, l->name, l->value + h, fp, NULL, NULL, nm, d) == 0);
    TRUE("re-solved at p - h", solve_at(m, l->name, l->value - h, fm, NULL, NULL, nm, d) == 0);
    double top = 0, worst = 0;
    for (int k = 0; k < nm; k++)
        top = fmax(top, fabs(r->dfreq[(size_t)j * (size_t)nm + (size_t)k]));
    for (int k = 0; k < nm; k++) {
        double fd = (fp[k] - fm[k]) / (2 * h), an = r->dfreq[(size_t)j * (size_t)nm + (size_t)k];
        char msg[200];
        snprintf(msg, sizeof msg, "%s: df%d/d%s against central differences", what, k + 1, l->name);
        CLOSE(msg, an, fd, tol, tol * top);
        worst = fmax(worst, fabs(an - fd) / top);
    }
    printf("  %s: df/d%s of %d modes within %.2g of the largest |df/dp| (%.4g Hz per %s) of central differences "
           "(h = %g |p|)\n", what, l->name, nm, worst, top, l->unit, rel);
    free(fp);
    free(fm);
    return worst;
}

/* The model src read, and its sensitivity to every parameter; 0 when
 * either fails.  done() releases them. */
static int analyse(const char *src, mrb_diag **d, mrb_model **m, mrb_sensitivity_result *r)
{
    *d = mrb_diag_new(stdout);
    *m = read_model(src, *d);
    memset(r, 0, sizeof *r);
    return *m && TRUE("sensitivity", mrb_sensitivity(*m, NULL, NULL, 0, r, *d) == 0);
}

static void done(mrb_diag **d, mrb_model **m, mrb_sensitivity_result *r)
{
    mrb_sensitivity_free(r);
    mrb_model_free(m);
    mrb_diag_free(d);
}

/* The mode whose largest energy share is coordinate dof. */
static int mode_along(const mrb_sensitivity_result *r, long dof)
{
    for (int k = 0; k < r->nmodes; k++)
        if (r->energy[(size_t)k * (size_t)r->n + (size_t)dof] > 50)
            return k;
    return -1;
}

/* (1), (4): a body on four mounts in the plane of its centre: the bounce
 * f = sqrt(4 k / m) / 2 pi alone, so df/dk = f / 2k and df/dm = -f / 2m;
 * its sag m g / 4k, so d sag / dk = -sag / k and d sag / dm = sag / m. */
static void test_closed_form(void)
{
    mrb_diag *d = mrb_diag_new(stdout);
    mrb_model *m = read_model("let kz = 250 kN/m\n"
                              "let mass0 = 80 kg\n"
                              "body b { mass mass0; inertia (4, 5, 6) kg*m^2 }\n"
                              "for i in 0..1 { for j in 0..1 {\n"
                              "  mount m[i, j] { connect ground to b at (0.4 * (2*i - 1), 0.3 * (2*j - 1), 0)\n"
                              "                  stiffness (0.3*kz, 0.4*kz, kz) }\n"
                              "} }\n"
                              "gravity (0, 0, -9.81 m/s^2)\n",
                              d);
    if (!m)
        return;
    TRUE("two parameters", m->nlet == 2 && let_of(m, "kz") == 0 && let_of(m, "mass0") == 1);
    TRUE("kz in N/m", !strcmp(m->let[0].unit, "N/m") && m->let[0].value == 250e3 && !m->let[0].plain);
    mrb_sensitivity_result r;
    TRUE("sensitivity", mrb_sensitivity(m, NULL, NULL, 0, &r, d) == 0);
    TRUE("both parameters by default", r.nparam == 2);
    int k = mode_along(&r, 2);
    TRUE("a bounce mode", k >= 0);
    if (k >= 0) {
        double kz = 250e3, ms = 80, f = sqrt(4 * kz / ms) / (2 * M_PI);
        CLOSE("bounce frequency", r.freq[k], f, 1e-12, 0);
        CLOSE("df/dk = f / 2k", r.dfreq[0 * r.nmodes + k], f / (2 * kz), 1e-8, 0);
        CLOSE("df/dm = -f / 2m", r.dfreq[1 * r.nmodes + k], -f / (2 * ms), 1e-8, 0);
        printf("  bounce: df/dk %.12g (closed form %.12g), df/dm %.12g (%.12g)\n", r.dfreq[k], f / (2 * kz),
               r.dfreq[r.nmodes + k], -f / (2 * ms));
        TRUE("alone", r.cluster[k] == 1);
        for (int j = 0; j < 2; j++)
            CLOSE("relative sensitivity +-1/2", m->let[j].value / f * r.dfreq[j * r.nmodes + k], j ? -0.5 : 0.5,
                  1e-8, 0);
        double sag = -ms * 9.81 / (4 * kz);
        TRUE("a static deflection", r.has_static);
        CLOSE("sag", r.q[2], sag, 1e-10, 0);
        CLOSE("d sag / dk = -sag / k", r.dq[0 * r.n + 2], -sag / kz, 1e-7, 0);
        CLOSE("d sag / dm = sag / m", r.dq[1 * r.n + 2], sag / ms, 1e-7, 0);
        printf("  sag: d/dk %.12g (closed form %.12g), d/dm %.12g (%.12g)\n", r.dq[2], -sag / kz, r.dq[r.n + 2],
               sag / ms);
        for (int i = 0; i < 6; i++)
            CLOSE("a pure bounce keeps its energy", r.denergy[(size_t)k * (size_t)r.n + (size_t)i], 0, 0, 1e-6);
    }
    mrb_sensitivity_free(&r);
    /* one parameter by name, another by a pattern */
    const char *one[1] = {"mass*"};
    TRUE("by a pattern", mrb_sensitivity(m, NULL, one, 1, &r, d) == 0 && r.nparam == 1 && r.param[0] == 1);
    mrb_sensitivity_free(&r);
    const char *none[1] = {"kx"};
    mrb_diag *q = mrb_diag_new(NULL);
    TRUE("a pattern that matches no let", mrb_sensitivity(m, NULL, none, 1, &r, q) == -1 &&
         strstr(mrb_diag_text(q), "\"kx\" matches no 'let'"));
    mrb_diag_free(&q);
    mrb_model_free(&m);
    mrb_diag_free(&d);
}

/* (2), (5): a powertrain on four inclined mounts, its six modes coupled,
 * by a stiffness, a mount's lean (an angle), a mount's position and the
 * mass; its static deflection by the lean against differences too. */
static const char *const engine =
    "let ke = 300 kN/m\n"
    "let lean = 15 deg\n"
    "let xf = 0.32 m\n"
    "let me = 175 kg\n"
    "body engine { mass me; inertia (11.5, 7.0, 10.0, -0.6, 0.8, -1.6) kg*m^2 }\n"
    "mount engine_side { connect ground to engine at (-0.02, -0.42, 0.15) m; stiffness (90 kN/m, 110 kN/m, ke)\n"
    "                    orient xyz(-lean, 0, 0) }\n"
    "mount gearbox_side { connect ground to engine at (0.02, 0.40, 0.07) m; stiffness (80, 100, 260) kN/m\n"
    "                     orient xyz(lean, 0, 0) }\n"
    "mount front { connect ground to engine at (xf, 0, -0.10 m); stiffness (60, 60, 250) kN/m\n"
    "              orient xyz(0, -45 deg, 0) }\n"
    "mount rear { connect ground to engine at (-0.30, 0, -0.12) m; stiffness (60, 60, 250) kN/m\n"
    "             orient xyz(0, 45 deg, 0) }\n"
    "gravity (0, 0, -9.81)\n";

static void test_engine(void)
{
    mrb_diag *d;
    mrb_model *m;
    mrb_sensitivity_result r;
    if (!analyse(engine, &d, &m, &r)) {
        done(&d, &m, &r);
        return;
    }
    TRUE("lean in rad", !strcmp(m->let[let_of(m, "lean")].unit, "rad"));
    TRUE("every parameter, every mode", r.nparam == 4 && r.nmodes == 6);
    for (int j = 0; j < r.nparam; j++)
        check_frequencies("engine", m, &r, j, 1e-4, 2e-6, d);
    /* the energy shares and the static deflection by the lean, against
       differences with a step 100 times the analysis's own */
    int j = let_of(m, "lean");
    double p = m->let[j].value, h = 1e-4 * p, fp[6], fm[6], ep[36], em[36], qp[6], qm[6];
    TRUE("re-solved", solve_at(m, "lean", p + h, fp, ep, qp, 6, d) == 0 && solve_at(m, "lean", p - h, fm, em, qm, 6, d) == 0);
    double wq = 0, we = 0, tq = 0, te = 0;
    for (int i = 0; i < 6; i++)
        tq = fmax(tq, fabs(r.dq[(size_t)j * 6 + (size_t)i]));
    for (int i = 0; i < 36; i++)
        te = fmax(te, fabs(r.denergy[(size_t)j * 36 + (size_t)i]));
    for (int i = 0; i < 6; i++) {
        double fd = (qp[i] - qm[i]) / (2 * h);
        CLOSE("dq/dlean", r.dq[(size_t)j * 6 + (size_t)i], fd, 1e-6, 1e-6 * tq);
        wq = fmax(wq, fabs(r.dq[(size_t)j * 6 + (size_t)i] - fd) / tq);
    }
    for (int i = 0; i < 36; i++) {
        double fd = (ep[i] - em[i]) / (2 * h);
        CLOSE("d(share)/dlean", r.denergy[(size_t)j * 36 + (size_t)i], fd, 1e-4, 1e-4 * te);
        we = fmax(we, fabs(r.denergy[(size_t)j * 36 + (size_t)i] - fd) / te);
    }
    printf("  engine: dq/dlean within %.2g, d(share)/dlean within %.2g of the largest of each (h = 1e-4 |p|)\n", wq,
           we);
    done(&d, &m, &r);
}

/* (2) with a joint: two bodies hinged at a point whose position is a
 * parameter, so that T, the joint's elimination, depends on it. */
static void test_joint(void)
{
    mrb_diag *d;
    mrb_model *m;
    mrb_sensitivity_result r;
    if (!analyse("let xj = 0.45 m\n"
                 "let k2 = 40 kN/m\n"
                 "let tilt = 5 deg\n"
                 "body a { shape box(0.8, 0.4, 0.2); density 2000 kg/m^3; at (0, 0, 0) }\n"
                 "body b { shape box(0.5, 0.3, 0.2); density 1500 kg/m^3; at (0.8, 0.05, 0.02) }\n"
                 "for i in 0..1 { for j in 0..1 {\n"
                 "  mount ma[i, j] { connect ground to a at a.corner(i, j, 0); stiffness (30, 35, 90) kN/m\n"
                 "                   orient xyz(tilt, 0, 0) }\n"
                 "} }\n"
                 "mount mb { connect ground to b at b.corner(1, 1, 0); stiffness (k2, k2, 2*k2)\n"
                 "           rotational stiffness 500 }\n"
                 "joint h { connect a to b at (xj, 0.05, 0.02); hinge (0, 1, 0.2) }\n",
                 &d, &m, &r)) {
        done(&d, &m, &r);
        return;
    }
    TRUE("the joint's DOFs", r.nparam == 3 && r.n == 12 && r.nmodes == 7);
    for (int j = 0; j < r.nparam; j++)
        check_frequencies("hinge", m, &r, j, 1e-4, 2e-6, d);
    done(&d, &m, &r);
}

/* (3) a repeated pair: a square body on four like mounts has its x and y
 * modes at one frequency each.  Stiffening the mounts along both (kh, which
 * kx follows) keeps the pairs; along x alone (kx) splits each pair: the
 * rule gives the eigenvalues of Phi' (dK - w^2 dM) Phi, increasing, which a
 * forward difference gives as the sorted frequencies at p + h, and a
 * backward one in the other order. */
static void test_repeated(void)
{
    mrb_diag *d;
    mrb_model *m;
    mrb_sensitivity_result r;
    if (!analyse("let kh = 100 kN/m\n"
                 "let kx = kh\n"
                 "body b { shape box(0.5, 0.5, 0.3); density 1000 kg/m^3; place corner(0, 0, 0) at (0, 0, 0) }\n"
                 "for i in 0..1 { for j in 0..1 {\n"
                 "  mount m[i, j] { connect ground to b at b.corner(i, j, 0); stiffness (kx, kh, 400 kN/m) }\n"
                 "} }\n",
                 &d, &m, &r)) {
        done(&d, &m, &r);
        return;
    }
    TRUE("two parameters, six modes", r.nparam == 2 && r.nmodes == 6);
    int pairs = 0;
    for (int k = 0; k + 1 < r.nmodes; k++)
        if (r.cluster[k] == 2 && r.cluster[k + 1] == 2) {
            pairs++;
            TRUE("the pair's shares are not defined", isnan(r.denergy[(size_t)(r.nmodes + k) * 6]));
            double p = m->let[1].value, h = 1e-5 * p, *f0 = r.freq, fp[6], fm[6];
            TRUE("re-solved", solve_at(m, "kx", p + h, fp, NULL, NULL, 6, d) == 0 &&
                 solve_at(m, "kx", p - h, fm, NULL, NULL, 6, d) == 0);
            const double *dk = r.dfreq + r.nmodes;       /* by kx */
            double top = fmax(fabs(dk[k]), fabs(dk[k + 1]));
            TRUE("one branch does not move, the other does", fabs(dk[k]) < 1e-6 * top && dk[k + 1] > 0);
            for (int i = 0; i < 2; i++) {
                CLOSE("forward difference: the branches increasing", (fp[k + i] - f0[k + i]) / h, dk[k + i], 1e-4,
                      1e-4 * top);
                CLOSE("backward difference: decreasing", (f0[k + i] - fm[k + i]) / h, dk[k + 1 - i], 1e-4, 1e-4 * top);
            }
            printf("  repeated pair %d-%d at %.6g Hz: by kx %.8g and %.8g Hz/(N/m), forward differences %.8g and "
                   "%.8g\n", k + 1, k + 2, r.freq[k], dk[k], dk[k + 1], (fp[k] - f0[k]) / h, (fp[k + 1] - f0[k + 1]) / h);
            /* kh keeps the symmetry: the pair moves together */
            CLOSE("by kh, together", r.dfreq[k], r.dfreq[k + 1], 1e-6, 0);
            k++;
        }
    TRUE("two repeated pairs", pairs == 2);
    /* kh keeps the symmetry: every frequency, the pairs too, against central differences */
    check_frequencies("square, by kh", m, &r, 0, 1e-4, 2e-6, d);
    done(&d, &m, &r);
}

/* The overrides in SI units: a let keeps its dimension (a force made of
 * it stays a force) or stays plain, and only a number can be replaced. */
static void test_overrides(void)
{
    mrb_diag *d = mrb_diag_new(stdout);
    mrb_model *m = read_model("let kz = 500 kN/m\n"
                              "let plain = 2\n"
                              "let v = (1, 2, 3) m\n"
                              "let f0 = kz * 2 mm\n"
                              "body b { mass 10; inertia (1, 1, 1) }\n"
                              "mount t { connect ground to b at (0, 0, 0); stiffness (kz, kz, kz); rotational stiffness 1e3 }\n"
                              "load l { on b; force (0, 0, f0 * plain) }\n"
                              "analysis sensitivity { parameters \"kz plain\" }\n",
                              d);
    if (!m)
        return;
    TRUE("the lets of numbers only", m->nlet == 3 && let_of(m, "v") < 0);
    TRUE("a plain number", m->let[let_of(m, "plain")].plain && !strcmp(m->let[let_of(m, "plain")].unit, "SI"));
    TRUE("a force", !strcmp(m->let[let_of(m, "f0")].unit, "N"));
    mrb_define def[2] = {{.name = "kz", .si = 1, .x = 6e5}, {.name = "plain", .si = 1, .x = 3}};
    mrb_model *m2 = mrb_model_reread(m, def, 2, d);
    TRUE("read again in SI", m2 != NULL);
    if (m2) {
        CLOSE("kz", m2->mount[0].pr->k[2], 6e5, 1e-15, 0);
        CLOSE("the force of kz * 2 mm * plain", m2->load[0].term[0].amp[2], 6e5 * 2e-3 * 3, 1e-15, 0);
        TRUE("the analysis read again", m2->nanalysis == 1 && !strcmp(m2->analysis[0].params, "kz plain"));
    }
    mrb_model_free(&m2);
    mrb_diag *q = mrb_diag_new(NULL);
    mrb_define bad = {.name = "v", .si = 1, .x = 1};
    TRUE("a vector cannot be replaced by a number", !mrb_model_reread(m, &bad, 1, q) &&
         strstr(mrb_diag_text(q), "'let v' is a vector"));
    mrb_diag_free(&q);
    q = mrb_diag_new(NULL);
    mrb_define none = {.name = "kx", .si = 1, .x = 1};
    TRUE("an override of no let", !mrb_model_reread(m, &none, 1, q) &&
         strstr(mrb_diag_text(q), "no 'let kx' to override"));
    mrb_diag_free(&q);
    mrb_model_free(&m);
    /* a model read with -D keeps it when read again, and an SI override wins */
    mrb_define dd = {.name = "kz", .value = "700 kN/m"};
    m = mrb_parse_string("test.mrb", "let kz = 500 kN/m\nbody b { mass 10; inertia (1, 1, 1) }\n"
                         "mount t { connect ground to b at (0, 0, 0); stiffness kz }\n", &dd, 1, d);
    TRUE("with -D", m && m->let[0].value == 7e5);
    if (m) {
        m2 = mrb_model_reread(m, NULL, 0, d);
        TRUE("read again with its -D", m2 && m2->mount[0].pr->k[0] == 7e5);
        mrb_model_free(&m2);
        m2 = mrb_model_reread(m, def, 1, d);
        TRUE("the SI override wins", m2 && m2->mount[0].pr->k[0] == 6e5);
        mrb_model_free(&m2);
    }
    mrb_model_free(&m);
    mrb_diag_free(&d);
}

/* A let that the model cannot take at p +- h (a loop's count): left out,
 * with a warning, when chosen by default; an error when named. */
static void test_left_out(void)
{
    mrb_diag *d = mrb_diag_new(NULL);
    mrb_model *m = read_model("let n = 2\nlet kz = 200 kN/m\nbody b { mass 100; inertia (10, 10, 10) }\n"
                              "for i in 1..n { mount m[i] { connect ground to b at (i - 1.5, 0, 0); stiffness kz\n"
                              "                rotational stiffness 1e4 } }\n", d);
    if (!m)
        return;
    mrb_sensitivity_result r;
    TRUE("by default", mrb_sensitivity(m, NULL, NULL, 0, &r, d) == 0 && r.nparam == 1 && r.param[0] == 1);
    TRUE("the count left out, with a warning", strstr(mrb_diag_text(d), "warning: sensitivity: 'n' is left out") &&
         !mrb_diag_errors(d));
    mrb_sensitivity_free(&r);
    const char *n[1] = {"n"};
    TRUE("named: an error", mrb_sensitivity(m, NULL, n, 1, &r, d) == -1 &&
         strstr(mrb_diag_text(d), "error: sensitivity: with n at p + h = 2.000002 SI the model fails: the end of a "
                "range is a whole number"));
    mrb_model_free(&m);
    mrb_diag_free(&d);
}

int main(void)
{
    test_left_out();
    test_closed_form();
    test_engine();
    test_joint();
    test_repeated();
    test_overrides();
    return check_done("test_sensitivity");
}
