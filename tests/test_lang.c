/* test_lang.c -- the language tests as data: each case in tests/lang/ *.test files
 * is a model snippet with the values it must produce (%%TEST ... %%EXPECT)
 * or the exact located errors it must report (%%FAIL ... %%ERROR; a line
 * "!TEXT" there says TEXT must not be reported).
 * Values are compared as |got - want| <= rtol |want| + 1e-12. */
#include "config.h"
#include "mrb.h"
#include "check.h"
#include "fixture.h"
#include "base/util.h"

#include <dirent.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

static const mrb_body *body(const mrb_model *m, const char *name)
{
    for (int i = 0; i < m->nbody; i++)
        if (!strcmp(m->body[i].name, name))
            return &m->body[i];
    return NULL;
}

static int axis(const char *s)
{
    return s[0] == 'x' || s[0] == 'P' ? 0 : s[0] == 'y' || s[0] == 'Q' ? 1 : s[0] == 'z' || s[0] == 'R' ? 2 : -1;
}

/* Evaluate a query such as "body prism Jxy" or "load shock f 0 0.012". */
static int query(const mrb_model *m, char *q, double *out)
{
    char *w[6] = {0}, *save = NULL;
    int n = 0;
    for (char *t = strtok_r(q, " \t", &save); t && n < 6; t = strtok_r(NULL, " \t", &save))
        w[n++] = t;
    if (n == 1) {
        if (!strcmp(w[0], "nbody")) return *out = m->nbody, 1;
        if (!strcmp(w[0], "nmount")) return *out = m->nmount, 1;
        if (!strcmp(w[0], "nload")) return *out = m->nload, 1;
        if (!strcmp(w[0], "nanalysis")) return *out = m->nanalysis, 1;
        if (!strcmp(w[0], "nlet")) return *out = m->nlet, 1;
    }
    if (n == 3 && !strcmp(w[0], "let"))          /* "let kz value", "let kz plain" */
        for (int i = 0; i < m->nlet; i++)
            if (!strcmp(m->let[i].name, w[1])) {
                if (!strcmp(w[2], "value")) return *out = m->let[i].value, 1;
                if (!strcmp(w[2], "plain")) return *out = m->let[i].plain, 1;
            }
    if (n == 2 && !strcmp(w[0], "rayleigh") && (!strcmp(w[1], "alpha") || !strcmp(w[1], "beta")))
        return *out = m->rayleigh[w[1][0] == 'b'], 1;
    if (n == 2 && !strcmp(w[0], "gravity") && axis(w[1]) >= 0)
        return *out = m->gravity[axis(w[1])], 1;
    if (n == 3 && !strcmp(w[0], "body")) {
        const mrb_body *b = body(m, w[1]);
        if (!b)
            return 0;
        if (!strcmp(w[2], "mass")) return *out = b->mass, 1;
        if (!strcmp(w[2], "parts")) return *out = b->npart, 1;
        if (w[2][0] == 'c' && axis(w[2] + 1) >= 0) return *out = b->c[axis(w[2] + 1)], 1;
        if (w[2][0] == 'J' && axis(w[2] + 1) >= 0 && axis(w[2] + 2) >= 0)
            return *out = b->pr->J[3 * axis(w[2] + 1) + axis(w[2] + 2)], 1;
        if (w[2][0] == 'T' && w[2][1] >= '1' && w[2][1] <= '3' && w[2][2] >= '1' && w[2][2] <= '3')
            return *out = b->pr->T[3 * (w[2][1] - '1') + w[2][2] - '1'], 1;
    }
    if (n == 4 && !strcmp(w[0], "point")) {
        const mrb_body *b = body(m, w[1]);
        for (int i = 0; b && i < b->npoint; i++)
            if (!strcmp(b->point[i].name, w[2]) && axis(w[3]) >= 0)
                return *out = b->point[i].p[axis(w[3])], 1;
        return 0;
    }
    if (n == 3 && !strcmp(w[0], "mount")) {
        for (int i = 0; i < m->nmount; i++) {
            const mrb_mount *t = &m->mount[i];
            if (strcmp(t->name, w[1]))
                continue;
            const char *f = w[2];
            if (!strcmp(f, "i")) return *out = t->body[0], 1;
            if (!strcmp(f, "j")) return *out = t->body[1], 1;
            if (f[0] == 'k' && f[1] == 'r' && axis(f + 2) >= 0) return *out = t->pr->kr[axis(f + 2)], 1;
            if (f[0] == 'c' && f[1] == 'r' && axis(f + 2) >= 0) return *out = t->pr->cr[axis(f + 2)], 1;
            if (f[0] == 'k' && axis(f + 1) >= 0) return *out = t->pr->k[axis(f + 1)], 1;
            if (f[0] == 'c' && axis(f + 1) >= 0) return *out = t->pr->c[axis(f + 1)], 1;
            if (f[0] == 'p' && axis(f + 1) >= 0) return *out = t->p[0][axis(f + 1)], 1;
            if (f[0] == 'q' && axis(f + 1) >= 0) return *out = t->p[1][axis(f + 1)], 1;
            if (f[0] == 'C' && axis(f + 1) >= 0) {
                double c[3];
                mrb_mount_centre(m, t, c);
                return *out = c[axis(f + 1)], 1;
            }
            if (f[0] == 'T' && f[1] >= '1' && f[1] <= '3' && f[2] >= '1' && f[2] <= '3')
                return *out = t->pr->T[3 * (f[1] - '1') + f[2] - '1'], 1;
        }
        return 0;
    }
    if (n == 3 && !strcmp(w[0], "link")) {
        for (int i = 0; i < m->nlink; i++) {
            const mrb_link *t = &m->link[i];
            if (strcmp(t->name, w[1]))
                continue;
            const char *f = w[2];
            if (!strcmp(f, "i")) return *out = t->body[0], 1;
            if (!strcmp(f, "j")) return *out = t->body[1], 1;
            if (!strcmp(f, "k")) return *out = t->k, 1;
            if (!strcmp(f, "c")) return *out = t->c, 1;
            if (!strcmp(f, "loss")) return *out = t->loss, 1;
            if (!strcmp(f, "length")) return *out = t->length, 1;
            if (f[0] == 'e' && axis(f + 1) >= 0) return *out = t->e[axis(f + 1)], 1;
            if (f[0] == 'p' && axis(f + 1) >= 0) return *out = t->p[0][axis(f + 1)], 1;
            if (f[0] == 'q' && axis(f + 1) >= 0) return *out = t->p[1][axis(f + 1)], 1;
        }
        return 0;
    }
    if (n == 1 && !strcmp(w[0], "links")) return *out = m->nlink, 1;
    if (n == 3 && !strcmp(w[0], "joint")) {
        for (int i = 0; i < m->njoint; i++) {
            const mrb_joint *t = &m->joint[i];
            if (strcmp(t->name, w[1]))
                continue;
            const char *f = w[2];
            if (!strcmp(f, "kind")) return *out = t->kind, 1;
            if (!strcmp(f, "i")) return *out = t->body[0], 1;
            if (!strcmp(f, "j")) return *out = t->body[1], 1;
            if (f[0] == 'p' && axis(f + 1) >= 0) return *out = t->p[axis(f + 1)], 1;
            if (f[0] == 'a' && axis(f + 1) >= 0) return *out = t->axis[axis(f + 1)], 1;
        }
        return 0;
    }
    if (n == 1 && !strcmp(w[0], "joints")) return *out = m->njoint, 1;
    /* constraint NAME nterm | dofK | cK (K from 1) */
    if (n == 3 && !strcmp(w[0], "constraint")) {
        for (int i = 0; i < m->nmpc; i++) {
            const mrb_mpc *t = &m->mpc[i];
            if (strcmp(t->name, w[1]))
                continue;
            const char *f = w[2];
            if (!strcmp(f, "nterm")) return *out = t->nterm, 1;
            int k = atoi(f + (f[0] == 'c' ? 1 : 3)) - 1;
            if (k < 0 || k >= t->nterm) return 0;
            if (!strncmp(f, "dof", 3)) return *out = (double)t->dof[k], 1;
            if (f[0] == 'c') return *out = t->c[k], 1;
        }
        return 0;
    }
    if (n == 1 && !strcmp(w[0], "constraints")) return *out = m->nmpc, 1;
    if (n >= 3 && !strcmp(w[0], "load")) {
        for (int i = 0; i < m->nload; i++) {
            const mrb_load *l = &m->load[i];
            if (strcmp(l->name, w[1]))
                continue;
            if (n == 3 && w[2][0] == 'p' && axis(w[2] + 1) >= 0) return *out = l->p[axis(w[2] + 1)], 1;
            if (n == 3 && !strcmp(w[2], "nterm")) return *out = l->nterm, 1;
            int k = n >= 4 ? atoi(w[3]) : -1;
            if (k < 0 || k >= l->nterm)
                return 0;
            if (n == 5 && !strcmp(w[2], "amp") && axis(w[4]) >= 0) return *out = l->term[k].amp[axis(w[4])], 1;
            if (n == 5 && !strcmp(w[2], "f")) return *out = mrb_tfunc_eval(&l->term[k].f, strtod(w[4], NULL)), 1;
            if (n == 4 && !strcmp(w[2], "moment")) return *out = l->term[k].what == MRB_LOAD_MOMENT, 1;
        }
        return 0;
    }
    if (n == 3 && !strcmp(w[0], "analysis")) {
        int k = atoi(w[1]);
        if (k < 0 || k >= m->nanalysis)
            return 0;
        if (!strcmp(w[2], "kind")) return *out = m->analysis[k].kind, 1;
        if (!strcmp(w[2], "time")) return *out = m->analysis[k].time, 1;
        if (!strcmp(w[2], "modes")) return *out = m->analysis[k].nmodes, 1;
        if (!strcmp(w[2], "method")) return *out = m->analysis[k].method, 1;
        if (!strcmp(w[2], "no_window")) return *out = m->analysis[k].no_window, 1;
        if (!strcmp(w[2], "from")) return *out = m->analysis[k].f_from, 1;
        if (!strcmp(w[2], "to")) return *out = m->analysis[k].f_to, 1;
        if (!strcmp(w[2], "loss_frequency")) return *out = m->analysis[k].loss_freq, 1;
    }
    return 0;
}

typedef struct tcase {
    char name[4096];
    int fail, line;
    mrb_buf src, expect;
    mrb_define def[8];
    char defbuf[8][4096];
    int ndef;
} tcase;

static void run_case(const char *file, tcase *c)
{
    mrb_diag *d = mrb_diag_new(NULL);
    mrb_model *m = mrb_parse_string("test.mrb", c->src.s ? c->src.s : "", c->def, c->ndef, d);
    const char *diag = mrb_diag_text(d);
    char where[8400];
    snprintf(where, sizeof where, "%s:%d: %s", file, c->line, c->name);
    if (c->fail) {
        if (!check_true(where, m == NULL, file, c->line))
            printf("  (the model was accepted)\n");
        /* every expected line must appear as a whole line of the report;
           a line "!TEXT" means TEXT must appear nowhere in it */
        char *save = NULL;
        for (char *e = c->expect.s ? strtok_r(c->expect.s, "\n", &save) : NULL; e;
             e = strtok_r(NULL, "\n", &save)) {
            if (e[0] == '!') {
                if (!check_true(where, strstr(diag, e + 1) == NULL, file, c->line))
                    printf("  did not expect '%s' in:\n%s", e + 1, diag);
                continue;
            }
            size_t len = strlen(e);
            const char *p = diag;
            int found = 0;
            while ((p = strstr(p, e))) {
                if ((p == diag || p[-1] == '\n') && (p[len] == '\n' || p[len] == '\0')) {
                    found = 1;
                    break;
                }
                p += 1;
            }
            if (!check_true(where, found, file, c->line))
                printf("  expected the line: %s\n  got:\n%s", e, diag);
        }
    } else if (!m) {
        check_true(where, 0, file, c->line);
        printf("  the model was rejected:\n%s", diag);
    } else {
        char *save = NULL;
        for (char *e = c->expect.s ? strtok_r(c->expect.s, "\n", &save) : NULL; e;
             e = strtok_r(NULL, "\n", &save)) {
            char *eq = strchr(e, '=');
            if (!eq) {
                check_true(where, 0, file, c->line);
                printf("  malformed expectation: %s\n", e);
                continue;
            }
            *eq = '\0';
            double want = 0, rtol = 1e-12, got;
            char *rest = eq + 1, *end;
            want = strtod(rest, &end);
            if (end == rest) {
                check_true(where, 0, file, c->line);
                printf("  expected value is not a number: %s\n", rest);
                continue;
            }
            if (*end)
                rtol = strtod(end, NULL);
            if (!query(m, e, &got)) {
                check_true(where, 0, file, c->line);
                printf("  unknown query '%s'\n", e);
                continue;
            }
            check_close(where, got, want, rtol, 1e-12, file, c->line);
        }
    }
    mrb_model_free(&m);
    mrb_diag_free(&d);
}

static void run_file(const char *path)
{
    FILE *f = fopen(path, "r");
    if (!f) {
        check_true(path, 0, path, 0);
        return;
    }
    char line[4096];
    int ln = 0, state = 0;           /* 0 outside, 1 source, 2 expectations */
    tcase c;
    memset(&c, 0, sizeof c);
    while (fgets(line, sizeof line, f)) {
        ln++;
        if (!strncmp(line, "%%TEST", 6) || !strncmp(line, "%%FAIL", 6)) {
            memset(&c, 0, sizeof c);
            c.fail = line[2] == 'F';
            c.line = ln;
            snprintf(c.name, sizeof c.name, "%s", line + 7);
            c.name[strcspn(c.name, "\n")] = '\0';
            state = 1;
        } else if (!strncmp(line, "%%DEFINE ", 9) && state == 1 && c.ndef < 8) {
            char *v = line + 9;
            v[strcspn(v, "\n")] = '\0';
            snprintf(c.defbuf[c.ndef], sizeof c.defbuf[0], "%s", v);
            char *eq = strchr(c.defbuf[c.ndef], '=');
            if (eq) {
                *eq = '\0';
                c.def[c.ndef].name = c.defbuf[c.ndef];
                c.def[c.ndef].value = eq + 1;
                c.ndef++;
            }
        } else if (!strncmp(line, "%%EXPECT", 8) || !strncmp(line, "%%ERROR", 7)) {
            state = 2;
        } else if (!strncmp(line, "%%END", 5)) {
            run_case(path, &c);
            free(c.src.s);
            free(c.expect.s);
            memset(&c, 0, sizeof c);
            state = 0;
        } else if (state == 1) {
            mrb_buf_add(&c.src, line);
        } else if (state == 2 && line[0] != '\n' && line[0] != '#') {
            mrb_buf_add(&c.expect, line);
        }
    }
    if (state) {
        check_true("unterminated case (no %%END)", 0, path, c.line);
        free(c.src.s);
        free(c.expect.s);
    }
    fclose(f);
}

/* Two stiffnesses on one body more than 1e12 apart: double precision
 * keeps the larger's roundoff, eps k, and loses the smaller below it (a
 * 1e24 N/m mount beside 1e5 N/m: 1e8 N/m of roundoff), so the parse
 * warns, naming both; 1e11 apart it does not, nor across two bodies. */
static void test_stiffness_span(void)
{
    static const struct {
        const char *what, *src;
        int warns;
    } c[] = {
        {"a 1e24 N/m axis beside 1e5 N/m on one body",
         "body b { shape box(0.4 m, 0.3 m, 0.2 m); density 7850 kg/m^3 }\n"
         "mount hard { connect ground to b at b.corner(0, 0, 0); stiffness (1e24, 1e5, 1e5) N/m }\n"
         "mount soft { connect ground to b at b.corner(1, 1, 1); stiffness (2e5, 2e5, 2e5) N/m }\n", 1},
        {"1e16 N/m beside 1e5 N/m (1e11 apart)",
         "body b { shape box(0.4 m, 0.3 m, 0.2 m); density 7850 kg/m^3 }\n"
         "mount hard { connect ground to b at b.corner(0, 0, 0); stiffness (1e16, 1e5, 1e5) N/m }\n"
         "mount soft { connect ground to b at b.corner(1, 1, 1); stiffness (2e5, 2e5, 2e5) N/m }\n", 0},
        {"1e24 N/m on one body, 1e5 N/m on another",
         "body a { mass 1 kg; inertia (1, 1, 1) kg*m^2 }\n"
         "body b { mass 1 kg; inertia (1, 1, 1) kg*m^2; at (1, 0, 0) m }\n"
         "mount hard { connect ground to a at (0, 0, 0) m; stiffness 1e24 N/m }\n"
         "mount soft { connect ground to b at (1, 0, 0) m; stiffness 1e5 N/m }\n", 0},
    };
    for (size_t i = 0; i < sizeof c / sizeof *c; i++) {
        mrb_diag *d = mrb_diag_new(NULL);
        mrb_model *m = mrb_parse_string("test.mrb", c[i].src, NULL, 0, d);
        const char *t = mrb_diag_text(d);
        char label[200];
        snprintf(label, sizeof label, "stiffness span: %s: %s", c[i].what, c[i].warns ? "warned" : "no warning");
        int warned = strstr(t, "times stiffer") != NULL;
        check_true(label, m != NULL && warned == c[i].warns && (!warned || (strstr(t, "mount 'hard' along P") &&
                                                                           strstr(t, "1e+19 times"))),
                   __FILE__, __LINE__);
        mrb_model_free(&m);
        mrb_diag_free(&d);
    }
}

/* Mounts of one kind share one copy of their axes and properties
 * (mrb_model.mprop): a loop of 50 bodies with three mounts each, two of
 * one type in two orientations and one whose stiffness depends on i, makes
 * 2 + 50 kinds; each mount still reads its own numbers through it; a mount
 * with a table of frequency is a kind of its own even when its numbers
 * equal another's. */
static void test_mount_kinds(void)
{
    const char *src =
        "body type blk { mass 1 kg; inertia (1, 1, 1) kg*m^2 }\n"
        "mount type foot { stiffness (1e5, 1e5, 2e5) N/m; damping 100 N*s/m }\n"
        "for i in 1..50 {\n"
        "    body b[i] : blk { at (i, 0, 0) m }\n"
        "    mount f[i] : foot { connect ground to b[i] at (i, 0, 0) m; orient xyz(0, 15 deg, 0) }\n"
        "    mount g[i] : foot { connect ground to b[i] at (i, 1, 0) m }\n"
        "    mount s[i] : foot { connect ground to b[i] at (i, 0, 1) m; stiffness (i * 1e5, 1e5, 1e5) N/m }\n"
        "}\n"
        "mount t1 { connect ground to b[1] at (1, 1, 1) m; stiffness table((2 Hz, 1e5 N/m), (10 Hz, 2e5 N/m)) }\n"
        "mount t2 { connect ground to b[2] at (2, 1, 1) m; stiffness table((2 Hz, 1e5 N/m), (10 Hz, 2e5 N/m)) }\n";
    mrb_diag *d = mrb_diag_new(stdout);
    mrb_model *m = parse(src, d);
    if (!m) {
        mrb_diag_free(&d);
        return;
    }
    TRUE("mount kinds: 150 + 2 mounts", m->nmount == 152);
    TRUE("mount kinds: 2 shared, 50 by i, 2 tables", m->nmprop == 54);
    const mrb_mount *f1 = &m->mount[0], *g1 = &m->mount[1], *s3 = &m->mount[3 * 2 + 2];
    const mrb_mount *f50 = &m->mount[3 * 49], *g50 = &m->mount[3 * 49 + 1];
    TRUE("mount kinds: f[1] and f[50] share", f1->pr == f50->pr && g1->pr == g50->pr);
    TRUE("mount kinds: two orientations, two kinds", f1->pr != g1->pr);
    CLOSE("mount kinds: f's axis P, z component", f1->pr->T[6], -sin(15 * M_PI / 180), 1e-15, 0);
    CLOSE("mount kinds: g's axes are global", g1->pr->T[0] + g1->pr->T[4] + g1->pr->T[8], 3, 0, 0);
    CLOSE("mount kinds: s[3] keeps its own stiffness", s3->pr->k[0], 3e5, 1e-15, 0);
    CLOSE("mount kinds: and the type's damping", s3->pr->c[2], 100, 0, 0);
    CLOSE("mount kinds: each its own point", s3->p[1][0], 3, 0, 0);
    const mrb_mount *t1 = &m->mount[150], *t2 = &m->mount[151];
    TRUE("mount kinds: a table is a kind of its own",
         t1->pr != t2->pr && t1->pr->table && t2->pr->table && t1->pr->table != t2->pr->table);
    /* from C: equal numbers give the same copy, changed ones a new kind */
    mrb_mount_props pr = *g1->pr;
    TRUE("mount kinds: equal numbers, the same kind", mrb_model_mount_props(m, &pr) == g1->pr);
    pr.travel[0] = 5e-3;
    const mrb_mount_props *q = mrb_model_mount_props(m, &pr);
    check_true("mount kinds: a new travel, a new kind", q && q != g1->pr && q->travel[0] == 5e-3 && m->nmprop == 55,
               __FILE__, __LINE__);
    mrb_model_free(&m);
    mrb_diag_free(&d);
}

/* Bodies of one shape, inertia and orientation share one copy of them
 * (mrb_model.bprop): a loop of 50 boxes placed without turning them
 * shares one, 50 boxes turned by i degrees about z make 50, and the two
 * parts and their body one each.  Each body still reads its own numbers
 * through it: the turned box's axes and inertia J = T Jbody T^T (the
 * product Jxy = sin cos (Jxx - Jyy) of the box's axes), and a part's. */
static void test_body_kinds(void)
{
    const char *src =
        "body type blk { shape box(0.6 m, 0.4 m, 0.25 m); density 7850 kg/m^3 }\n"
        "for i in 1..50 {\n"
        "    body a[i] : blk { place corner(0, 0, 0) at (i, 0, 0) m }\n"
        "    body r[i] : blk { at (i, 2, 0) m; orient xyz(0, 0, i * 1 deg) }\n"
        "}\n"
        "part p1 { mass 2 kg; at (0, 5, 0) m }\n"
        "part p2 { mass 3 kg; inertia (1, 1, 1) kg*m^2; at (1, 5, 0) m }\n"
        "body c { part p1; part p2 }\n";
    fixture f;
    if (!setup(&f, src, stdout))
        return;
    mrb_model *m = f.m;
    TRUE("body kinds: 101 bodies", m->nbody == 101);
    TRUE("body kinds: 1 shared, 50 by i, 2 parts and their body", m->nbprop == 54);
    const mrb_body *a1 = &m->body[0], *a50 = &m->body[98], *r3 = &m->body[5], *c = &m->body[100];
    TRUE("body kinds: a[1] and a[50] share", a1->pr == a50->pr && a1->pr != r3->pr);
    double mass = 7850 * 0.6 * 0.4 * 0.25, Jxx = mass * (0.4 * 0.4 + 0.25 * 0.25) / 12,
           Jyy = mass * (0.6 * 0.6 + 0.25 * 0.25) / 12, t = 3 * M_PI / 180;
    CLOSE("body kinds: a[50]'s Jxx, box", a50->pr->J[0], Jxx, 1e-14, 0);
    CLOSE("body kinds: a[50]'s own centre", a50->c[0], 50.3, 1e-15, 0);
    CLOSE("body kinds: r[3]'s axis x turned 3 deg", r3->pr->T[3], sin(t), 1e-15, 0);
    CLOSE("body kinds: r[3]'s Jxy", r3->pr->J[1], sin(t) * cos(t) * (Jxx - Jyy), 1e-12, 0);
    CLOSE("body kinds: r[3]'s Jbody is the box's", r3->pr->Jbody[4], Jyy, 1e-14, 0);
    TRUE("body kinds: r[3] keeps its shape", r3->pr->shape == MRB_SHAPE_BOX && r3->pr->E[4] == 0.4);
    TRUE("body kinds: c's parts each a kind", c->npart == 2 && c->part[0].pr != c->part[1].pr &&
                                                  c->part[0].pr != c->pr && c->part[1].pr->J[8] == 1);
    /* Jzz of c about its centre (0.6, 5, 0): the part's own 1 and the
       parallel axes of 2 kg at 0.6 m and 3 kg at 0.4 m */
    CLOSE("body kinds: c's Jzz", c->pr->J[8], 1 + 2 * 0.36 + 3 * 0.16, 1e-14, 0);
    /* from C: equal numbers give the same copy, changed ones a new kind */
    mrb_body_props pr = *a1->pr;
    TRUE("body kinds: equal numbers, the same kind", mrb_model_body_props(m, &pr) == a1->pr);
    pr.J[0] *= 2;
    const mrb_body_props *q = mrb_model_body_props(m, &pr);
    check_true("body kinds: a new inertia, a new kind", q && q != a1->pr && q->J[0] == 2 * a1->pr->J[0] &&
                   m->nbprop == 55, __FILE__, __LINE__);
    teardown(&f);
}

/* The name table (mrb_tab): names BASE[I] in their family's array and the
 * rest hashed must behave as one table: every name found with its last
 * value, "p[01]" another name than "p[1]", an I far beyond its family or a
 * family past the 64th in the hash table, and nothing found after free. */
/* The fewest evaluations model src parses within (--max-evaluations). */
static long evaluations_needed(const char *src)
{
    long lo = 1, hi = 100000;                 /* hi passes, lo - 1 fails */
    while (lo < hi) {
        long mid = (lo + hi) / 2;
        FILE *null = fopen("/dev/null", "w");
        mrb_diag *d = mrb_diag_new(null);
        mrb_diag_set_limit(d, MRB_LIMIT_EVALUATIONS, mid);
        mrb_model *m = mrb_parse_string("eval.mrb", src, NULL, 0, d);
        if (m)
            hi = mid;
        else
            lo = mid + 1;
        mrb_model_free(&m);
        mrb_diag_free(&d);
        fclose(null);
    }
    return lo;
}

/* A body or mount statement run again and again keeps, after its first
 * passes, what its steady items made (src/lang/plan.c).  It must count the
 * evaluations that reading them would count, and keep nothing for items
 * that read the loop's variable or a type's parameter (the kinds checked
 * below are shared with or without plans: only the count tells a plan that
 * counts wrong). */
static void test_statement_plans(void)
{
    /* Each pass of the two loops counts 13 evaluations, as the items are
       read one by one: the body's name index k (1), its shape's a, a (2;
       the written 2 is taken as it is), its density (1), its place's
       (k, 0, 0) (4: the tuple and its three items; corner(0, 0, 0) none);
       the mount's name index (1), its end q[k] (1), its point (0, 0, 0)
       (1: a kept value), its stiffness and damping (1 each).  Kept plans
       that forgot to count their items would count 5 less a pass. */
    static const char *const fmt =
        "let kz = 1e3\nlet a = 1 m\n"
        "body type blk { shape box(a, a, 2); density 7850 }\n"
        "mount type foot { stiffness (kz, kz, 2 * kz); damping (1, 1, 1) }\n"
        "for k in 1..%d { body q[k] : blk { place corner(0, 0, 0) at (k, 0, 0) } }\n"
        "for k in 1..%d { mount m[k] : foot { connect ground to q[k] at (0, 0, 0) } }\n";
    char a[1024], b[1024];
    snprintf(a, sizeof a, fmt, 10, 10);
    snprintf(b, sizeof b, fmt, 30, 30);
    long na = evaluations_needed(a), nb = evaluations_needed(b);
    check_true("plans: each pass counts its items' 13 evaluations", nb - na == 20 * 13, __FILE__, __LINE__);
    if (nb - na != 20 * 13)
        printf("  evaluations: N = 10 %ld, N = 30 %ld\n", na, nb);
    /* items that read the loop's variable through a type's parameter, or
       that replace a type's item, are read in every pass; the same types
       without them share one kind */
    const char *src =
        "let kz = 1e3 N/m\n"
        "mount type foot(s = 1) { stiffness (kz * s, kz, 2 * kz); orient xyz(0, 10 deg, 0) }\n"
        "body type blk(r = 7850) { shape box(1 m, 2 m, 3 m); density r * 1 kg/m^3 }\n"
        "for k in 1..6 {\n"
        "    body q[k] : blk(r = 1000 * k) { place corner(0, 0, 0) at (k, 0, 0) m }\n"
        "    body p[k] : blk { at (k, 5, 0) m }\n"
        "    mount m[k] : foot(s = 7 - k) { connect ground to q[k] at q[k].corner(1, 0, 0) }\n"
        "    mount n[k] : foot { connect ground to p[k] at p[k].cg }\n"
        "    mount o[k] : foot { connect ground to p[k] at p[k].cg; stiffness (k, k, k) * 1 N/m }\n"
        "}\n";
    fixture f;
    if (!setup(&f, src, stdout))
        return;
    const mrb_model *m = f.m;
    int masses = 1, stiff = 1, shared = 1, placed = 1;
    for (int k = 1; k <= 6; k++) {
        const mrb_body *q = &m->body[2 * (k - 1)], *p = &m->body[2 * k - 1];
        const mrb_mount *mk = &m->mount[3 * (k - 1)], *nk = &m->mount[3 * k - 2], *ok = &m->mount[3 * k - 1];
        masses &= fabs(q->mass - 6000.0 * k) < 1e-9 * q->mass && fabs(p->mass - 6 * 7850.0) < 1e-9 * p->mass;
        stiff &= fabs(mk->pr->k[0] - 1e3 * (7 - k)) < 1e-9 && nk->pr->k[0] == 1e3 && mk->pr->k[2] == 2e3;
        stiff &= ok->pr->k[0] == k && ok->pr->k[2] == k && ok->pr->T[2] == nk->pr->T[2];
        shared &= p->pr == m->body[1].pr && nk->pr == m->mount[1].pr && (k == 1 || q->pr != m->body[0].pr);
        placed &= fabs(q->c[0] - (k + 0.5)) < 1e-12 && fabs(p->c[0] - k) < 1e-12 && fabs(p->c[1] - 5) < 1e-12;
    }
    TRUE("plans: each q[k] has its density's mass", masses);
    TRUE("plans: each m[k] and o[k] its own stiffness, n[k] the type's", stiff);
    TRUE("plans: the p[k] share one body kind and the n[k] one mount kind", shared);
    TRUE("plans: every body in its own place", placed);
    CLOSE("plans: m[6]'s axis z leans 10 deg", m->mount[15].pr->T[2], sin(10 * M_PI / 180), 1e-15, 0);
    teardown(&f);
}

/* A body named by its index counts its index once however it is found: in
 * its family's array (q[5]) or by its name, kept apart in the hash (q[5000]
 * without q[1..4999]), as an end and as a point's body. */
static void test_index_evaluations(void)
{
    char a[4096], b[4096];
    const char *fmt = "body q[%d] { mass 1; inertia (1, 1, 1) }\n"
                      "for k in 1..100 { mount m[k] { connect ground to q[%d] at q[%d].center; stiffness 1e3 } }\n";
    snprintf(a, sizeof a, fmt, 5, 5, 5);
    snprintf(b, sizeof b, fmt, 5000, 5000, 5000);
    long na = evaluations_needed(a), nb = evaluations_needed(b);
    check_true("an index counts once, in its family or kept apart", na == nb && na > 100, __FILE__, __LINE__);
    if (na != nb)
        printf("  evaluations: q[5] %ld, q[5000] %ld\n", na, nb);
    /* q[k - 1] is three nodes, q[5] one: two more a use, four a pass of
       the hundred, though mrbl_whole's quick path evaluates the index */
    static char bodies[4096], minus[8192], five[8192];
    size_t len = 0;
    for (int i = 0; i < 100; i++)
        len += (size_t)snprintf(bodies + len, sizeof bodies - len, "body q[%d] { mass 1; inertia (1, 1, 1) }\n", i);
    snprintf(minus, sizeof minus, "%sfor k in 1..100 { mount m[k] { connect ground to q[k - 1] at q[k - 1].center; "
             "stiffness 1e3 } }\n", bodies);
    snprintf(five, sizeof five, "%sfor k in 1..100 { mount m[k] { connect ground to q[5] at q[5].center; "
             "stiffness 1e3 } }\n", bodies);
    long nm = evaluations_needed(minus), n5 = evaluations_needed(five);
    check_true("q[k - 1] counts its three nodes", nm - n5 == 400, __FILE__, __LINE__);
    if (nm - n5 != 400)
        printf("  evaluations: q[k - 1] %ld, q[5] %ld\n", nm, n5);
    /* against the general evaluator: x * 1 takes the quick path, x / 1 does
       not, and both are three nodes; of a let n both are kept from their
       second time on and count one after, of the loop's k never */
    static const char *const forms[2][2] = {{"n * 1", "n / 1"}, {"k * 1", "k / 1"}};
    for (int f = 0; f < 2; f++) {
        long got[2];
        for (int g = 0; g < 2; g++) {
            snprintf(minus, sizeof minus, "let n = 7\n%sfor k in 1..99 { mount m[k] { connect ground to q[%s] at "
                     "q[%s].center; stiffness 1e3 } }\n", bodies, forms[f][g], forms[f][g]);
            got[g] = evaluations_needed(minus);
        }
        char what[80];
        snprintf(what, sizeof what, "q[%s] counts as the general evaluator counts q[%s]", forms[f][0], forms[f][1]);
        check_true(what, got[0] == got[1], __FILE__, __LINE__);
        if (got[0] != got[1])
            printf("  evaluations: %ld and %ld\n", got[0], got[1]);
    }
}

/* Resident pages of this process (/proc/self/statm), -1 unknown. */
static long resident_pages(void)
{
    long size, res = -1;
    FILE *f = fopen("/proc/self/statm", "r");
    if (f) {
        if (fscanf(f, "%ld %ld", &size, &res) != 2)
            res = -1;
        fclose(f);
    }
    return res;
}

/* MiB resident beyond base, waiting (10 s at most) until want is reached,
 * then a while more for what must not come. */
static long resident_after(long base, long want)
{
    long page = sysconf(_SC_PAGESIZE);
    for (int k = 0; k < 1000 && ((resident_pages() - base) * page >> 20) < want; k++)
        usleep(10000);
    usleep(200000);
    return (resident_pages() - base) * page >> 20;
}

/* The room a loop reserves is faulted in on another thread: its pages
 * resident afterwards, what was written in it unchanged, at most 64 MiB
 * in all beyond what is filled, and nothing more once released. */
static void test_prefault(void)
{
    size_t mib = (size_t)1 << 20, bytes = 256 * mib;
    unsigned char *p = mmap(NULL, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (!TRUE("prefault: a block", p != MAP_FAILED))
        return;
    for (size_t i = 0; i < 32 * mib; i++)              /* the first 32 MiB written */
        p[i] = (unsigned char)(i * 2654435761u >> 13);
    long base = resident_pages();
    void *room[1] = {p};
    size_t size[1] = {64 * mib};
    mrb_prefault *pf = mrb_prefault_start(1, room, size);
    long grew = pf ? resident_after(base, 30) : 0;
    mrb_prefault_stop(pf);
    int same = 1;
    for (size_t i = 0; i < 32 * mib; i++)
        same &= p[i] == (unsigned char)(i * 2654435761u >> 13);
    for (size_t i = 32 * mib; i < 64 * mib; i += 4093)
        same &= p[i] == 0;
    TRUE("prefault: the contents unchanged", same);
    if (pf) {                                           /* two CPUs, a kernel that has it */
        TRUE("prefault: the untouched 32 MiB resident, on a thread of its own", grew >= 30 && grew <= 34);
        /* two regions of 96 MiB: 32 MiB ahead of each, then of a fill
           that does not end on a page */
        base = resident_pages();
        void *two[2] = {p + 64 * mib, p + 160 * mib};
        size_t sz[2] = {96 * mib, 96 * mib};
        pf = mrb_prefault_start(2, two, sz);
        long g0 = resident_after(base, 62);
        mrb_prefault_filled(pf, 0, 40 * mib + 1000);
        long g1 = resident_after(base, 102);
        mrb_prefault_release(p + 100 * mib, mib);       /* a block in region 0: the helper stops */
        mrb_prefault_filled(pf, 1, 60 * mib);
        long g2 = resident_after(base, 102);
        mrb_prefault_stop(pf);
        TRUE("prefault: 64 MiB in all ahead of nothing filled", g0 >= 62 && g0 <= 68);
        TRUE("prefault: its share ahead of a fill", g1 >= 102 && g1 <= 108);
        TRUE("prefault: nothing once released", g2 <= g1 + 2);
        if (!(g0 >= 62 && g0 <= 68 && g1 >= 102 && g1 <= 108 && g2 <= g1 + 2))
            printf("  resident growth: %ld, %ld, %ld MiB\n", g0, g1, g2);
    }
    const char *was = getenv("MRB_THREADS");
    char *keep = was ? strdup(was) : NULL;
    setenv("MRB_THREADS", "1", 1);
    TRUE("prefault: none on one thread", mrb_prefault_start(1, room, size) == NULL);
    if (keep) {
        setenv("MRB_THREADS", keep, 1);
        free(keep);
    } else
        unsetenv("MRB_THREADS");
    munmap(p, bytes);
}

static void test_name_table(void)
{
    mrb_tab t = {0};
    static char names[20000][16];
    for (int i = 0; i < 20000; i++) {
        snprintf(names[i], sizeof names[i], "p[%d]", i + 1);
        mrb_tab_put(&t, names[i], i);
    }
    int ok = 1;
    for (int i = 0; i < 20000; i++)
        ok &= mrb_tab_get(&t, names[i]) == i;
    TRUE("name table: 20000 indexed names found", ok);
    TRUE("name table: p[20001] absent", mrb_tab_get(&t, "p[20001]") == -1 && mrb_tab_get(&t, "p[0]") == -1);
    TRUE("name table: p[01] is not p[1]", mrb_tab_get(&t, "p[01]") == -1);
    mrb_tab_put(&t, "p[01]", 7);
    TRUE("name table: p[01] and p[1] apart", mrb_tab_get(&t, "p[01]") == 7 && mrb_tab_get(&t, "p[1]") == 0);
    mrb_tab_put(&t, "p[3]", 99);
    TRUE("name table: a new value", mrb_tab_get(&t, "p[3]") == 99);
    /* q[5000] before its family is: hashed; then q[1..5000] in the family */
    mrb_tab_put(&t, "q[5000]", 1);
    static char qn[5000][16];
    for (int i = 0; i < 4999; i++) {
        snprintf(qn[i], sizeof qn[i], "q[%d]", i + 1);
        mrb_tab_put(&t, qn[i], 100 + i);
    }
    TRUE("name table: q[5000], hashed first, found", mrb_tab_get(&t, "q[5000]") == 1);
    mrb_tab_put(&t, "q[5000]", 2);
    TRUE("name table: and given a new value", mrb_tab_get(&t, "q[5000]") == 2 && mrb_tab_get(&t, "q[4999]") == 5098);
    mrb_tab_put(&t, "p[999999999]", 5);
    TRUE("name table: far beyond its family",
         mrb_tab_get(&t, "p[999999999]") == 5 && mrb_tab_get(&t, "p[99999999]") == -1);
    static char fam[80][16];
    for (int f = 0; f < 80; f++) {
        snprintf(fam[f], sizeof fam[f], "f%d[1]", f);
        mrb_tab_put(&t, fam[f], 1000 + f);
    }
    ok = 1;
    for (int f = 0; f < 80; f++)
        ok &= mrb_tab_get(&t, fam[f]) == 1000 + f;
    TRUE("name table: 80 families, 64 of them arrays", ok && t.nfam == MRB_TAB_FAMILIES);
    /* by index, without the name (mrb_tab_get_index): what the family's
       array holds, the same as by name; anything else asked by name */
    ok = 1;
    int asked = 0;
    char key[32];
    for (long long i = -2; i <= 25000; i++) {
        snprintf(key, sizeof key, "p[%lld]", i);
        int v = mrb_tab_get_index(&t, "p", i);
        if (v == MRB_TAB_ASK)
            asked++;
        else
            ok &= v == mrb_tab_get(&t, key);
    }
    TRUE("name table: by index, as by name", ok && mrb_tab_get_index(&t, "p", 3) == 99);
    TRUE("name table: the 20000 of the family found by index", asked == 25003 - 20000);
    TRUE("name table: a name kept in the hash is asked by name",
         mrb_tab_get_index(&t, "q", 5000) == MRB_TAB_ASK && mrb_tab_get(&t, "q[5000]") == 2 &&
             mrb_tab_get_index(&t, "p", 999999999) == MRB_TAB_ASK && mrb_tab_get_index(&t, "nofamily", 1) == MRB_TAB_ASK);
    const char *odd[] = {"a[1][2]", "x[]", "[3]", "p[-1]", "p[1", "p[1]x", "p[1234567890]"};
    for (int i = 0; i < 7; i++)
        mrb_tab_put(&t, odd[i], 2000 + i);
    ok = 1;
    for (int i = 0; i < 7; i++)
        ok &= mrb_tab_get(&t, odd[i]) == 2000 + i;
    TRUE("name table: names that only look indexed", ok && mrb_tab_get(&t, "a[1]") == -1);
    /* a key read once (mrb_tab_key_of) finds and adds as its text does, in
       any table, and a hashed name keeps the copy the key points to */
    mrb_tab u = {0};
    ok = 1;
    static const char *const keys[] = {"p[3]", "q[5000]", "p[999999999]", "f70[1]", "p[1", "p[01]", "x", "r[7]"};
    char *copy[8];
    for (int i = 0; i < 8; i++) {
        mrb_tab_key k = mrb_tab_key_of(keys[i]);
        ok &= mrb_tab_find(&t, &k) == mrb_tab_get(&t, keys[i]) && mrb_tab_find(&u, &k) == -1;
        k.s = copy[i] = strdup(keys[i]);
        mrb_tab_add(&u, &k, 10 + i);
    }
    for (int i = 0; i < 8; i++)
        ok &= mrb_tab_get(&u, keys[i]) == 10 + i;
    int kept = 0;                                       /* q[5000] and p[999999999] beyond a family */
    for (size_t q = 0; q < u.cap; q++)
        for (int i = 1; i <= 6; i++)
            kept += i != 3 && u.slot[q].key == copy[i];
    TRUE("name table: a key read once, as its text", ok && kept == 5);
    for (int i = 0; i < 8; i++)
        free(copy[i]);
    mrb_tab_free(&u);
    mrb_tab_free(&t);
    TRUE("name table: empty after free", mrb_tab_get(&t, "p[1]") == -1 && mrb_tab_get(&t, "q[5000]") == -1);
}

/* Name patterns (mrb_name_match): blanks and commas between patterns;
 * inside [ ] they belong to the name, and a blank there matches nothing,
 * as names have none: "b[3, 2]" is the body b[3,2] that the loop made. */
static void test_name_patterns(void)
{
    static const struct {
        const char *list, *name;
        int match;
    } c[] = {
        {"b[3, 2]", "b[3,2]", 1},     {"b[3,2]", "b[3,2]", 1},      {"b[3, 2]", "b[3,3]", 0},
        {"b[ 1 ]", "b[1]", 1},        {"x b[3, 2]", "x", 1},        {"b[3, 2] x", "x", 1},
        {"a, b", "b", 1},             {"a,b", "ab", 0},             {"car[1] car[5?]", "car[52]", 1},
        {"car[1] car[5?]", "car[5]", 0}, {"car*", "car[7,1]", 1},   {"b[*, 2]", "b[10,2]", 1},
        {"b[*, 2]", "b[10,3]", 0},
    };
    for (size_t i = 0; i < sizeof c / sizeof *c; i++) {
        char label[160];
        snprintf(label, sizeof label, "name patterns: \"%s\" %s %s", c[i].list,
                 c[i].match ? "matches" : "does not match", c[i].name);
        TRUE(label, mrb_name_match(c[i].list, c[i].name) == c[i].match);
    }
}

/* An expression that warns is evaluated at every use, not kept: axes()
 * that straightens R warns once a mount, as before the evaluator kept
 * pure expressions' values. */
static void test_warning_each_use(void)
{
    const char *src = "body b { mass 1; inertia (1, 1, 1) }\n"
                      "mount type G { stiffness (1, 2, 3) N/m; orient axes(P = (1, 0, 0), R = (0.1, 0, 1)) }\n"
                      "for i in 1..5 { mount g[i] : G { connect ground to b at (i, 0, 0) } }\n";
    mrb_diag *d = mrb_diag_new(NULL);
    mrb_model *m = parse(src, d);
    int n = 0;
    for (const char *t = mrb_diag_text(d); (t = strstr(t, "degrees apart")); t++)
        n++;
    TRUE("an orientation that warns warns at each of its 5 mounts", m && n == 5);
    mrb_model_free(&m);
    mrb_diag_free(&d);
}

int main(int argc, char **argv)
{
    const char *dir = getenv("top_srcdir");
    char path[4096];
    if (argc > 1) {
        for (int i = 1; i < argc; i++)
            run_file(argv[i]);
        test_stiffness_span();
    return check_done("test_lang");
    }
    snprintf(path, sizeof path, "%s/tests/lang", dir ? dir : ".");
    DIR *dd = opendir(path);
    if (!dd) {
        printf("cannot open %s\n", path);
        return 1;
    }
    struct dirent *e;
    char *names[256];
    int n = 0;
    while ((e = readdir(dd)) && n < 256) {
        size_t l = strlen(e->d_name);
        if (l > 5 && !strcmp(e->d_name + l - 5, ".test"))
            names[n++] = strdup(e->d_name);
    }
    closedir(dd);
    for (int i = 0; i < n; i++) {
        char p2[8192];
        snprintf(p2, sizeof p2, "%s/%s", path, names[i]);
        run_file(p2);
        free(names[i]);
    }
    test_stiffness_span();
    test_mount_kinds();
    test_body_kinds();
    test_name_table();
    test_index_evaluations();
    test_statement_plans();
    test_prefault();
    test_name_patterns();
    test_warning_each_use();
    return check_done("test_lang");
}
