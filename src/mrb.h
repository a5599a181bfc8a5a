/* mrb.h -- public interface of libmrb: rigid bodies on resilient mounts.
 *
 * Ownership rule, once for the whole library: every object is created by an
 * mrb_*_new/mrb_parse_* function or filled by a function that takes a
 * pointer to a caller's struct, and is released by the matching mrb_*_free,
 * which takes T ** (or the struct) and leaves it NULL/zeroed.  Strings and
 * arrays inside a model belong to the model.
 *
 * Return codes follow SUNDIALS/SuiteSparse: 0 ok, > 0 warning, < 0 failure.
 * Every failure has been reported through an mrb_diag before it returns.
 *
 * Units: everything stored in a model is SI (kg, m, s, rad, N).
 */
#ifndef MRB_H
#define MRB_H

#include <stddef.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The stable API: every function and variable marked MRB_API below is
 * exported by libmrb.so and keeps its meaning within a major version
 * (the SONAME's number, see HACKING.md).  Structures may grow fields at
 * their end in a minor version; nothing else of the library is exported. */
#if defined(MRB_BUILDING) && defined(__GNUC__)
#define MRB_API __attribute__((visibility("default")))
#else
#define MRB_API
#endif

/* ---- diagnostics (diag.c) --------------------------------------------- */

/* A place in a source text; lines and columns count from 1. */
typedef struct mrb_loc {
    int src;                 /* index of the source in its mrb_diag, -1 none */
    int line, col;           /* first character */
    int eline, ecol;         /* last character (inclusive) */
} mrb_loc;

typedef struct mrb_diag mrb_diag;

/* Diagnostics go to `out` (may be NULL) and are kept in a buffer that
 * mrb_diag_text returns, so tests can read them. */
MRB_API mrb_diag *mrb_diag_new(FILE *out);
MRB_API void mrb_diag_free(mrb_diag **d);
MRB_API int mrb_diag_add_source(mrb_diag *d, const char *name, const char *text, size_t len);
MRB_API const char *mrb_diag_source_name(const mrb_diag *d, int src);
/* Take ownership of a malloc'd, NUL-terminated text (no copy). */
MRB_API int mrb_diag_adopt_source(mrb_diag *d, const char *name, char *text, size_t len);
/* Messages in source src end with the chain of includes that read it. */
MRB_API void mrb_diag_set_parent(mrb_diag *d, int src, mrb_loc include);
MRB_API const char *mrb_diag_source_text(const mrb_diag *d, int src, size_t *len);
MRB_API void mrb_error(mrb_diag *d, mrb_loc loc, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
MRB_API void mrb_note(mrb_diag *d, mrb_loc loc, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
MRB_API void mrb_warning(mrb_diag *d, mrb_loc loc, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
MRB_API int mrb_diag_errors(const mrb_diag *d);
MRB_API const char *mrb_diag_text(const mrb_diag *d);
MRB_API void mrb_diag_set_max_errors(mrb_diag *d, int n);
/* Resource limits a user can raise; they travel with the diagnostics of a run. */
enum { MRB_LIMIT_BODIES, MRB_LIMIT_ITERATIONS, MRB_LIMIT_INCLUDE_DEPTH, MRB_LIMIT_INCLUDES,
       MRB_LIMIT_EVALUATIONS, MRB_LIMIT_OUTPUT_MB, MRB_NLIMITS };
#define MRB_OUTPUT_BODIES 100   /* above this many bodies, histories are written only for 'bodies' */
#define MRB_DEFAULT_MAX_BODIES 2000000L  /* about 8 GiB of model and matrices */
#define MRB_DEFAULT_MAX_ITERATIONS 50000000L  /* loop iterations in one model */
#define MRB_DEFAULT_MAX_INCLUDE_DEPTH 64L     /* files open in one include chain */
#define MRB_DEFAULT_MAX_INCLUDES 10000L       /* files included in all */
#define MRB_DEFAULT_MAX_EVALUATIONS 1000000000L  /* expression nodes evaluated (about a minute) */
#define MRB_DEFAULT_MAX_OUTPUT_MB 10000L      /* MB of result files one analysis may write */
MRB_API long mrb_diag_limit(const mrb_diag *d, int which);
MRB_API void mrb_diag_set_limit(mrb_diag *d, int which, long value);
extern MRB_API const mrb_loc mrb_noloc;

/* ---- the model (model.c) ---------------------------------------------- */

enum { MRB_SHAPE_NONE, MRB_SHAPE_BOX, MRB_SHAPE_PARALLELEPIPED, MRB_SHAPE_CYLINDER };

typedef struct mrb_point {   /* a named point, global position at rest */
    char *name;
    double p[3];
} mrb_point;

/* A body's inertia, axes and shape: the model keeps each distinct set once
 * (mrb_model.bprop), shared by the bodies that have it, so never written. */
typedef struct mrb_body_props {
    double J[9];             /* inertia about c in global axes, row-major */
    double Jbody[9];         /* the same in body axes */
    double T[9];             /* body axes in global (columns), row-major */
    double E[9];             /* box edges in body axes (columns); cylinder: E[0] radius, E[1] length */
    int shape, pad;          /* MRB_SHAPE_*; pad 0: sets are compared byte for byte */
} mrb_body_props;

typedef struct mrb_body {
    char *name;
    double mass;
    double c[3];             /* centre of mass at rest, global */
    double origin[3];        /* global position of the body frame origin */
    const mrb_body_props *pr; /* inertia, axes and shape: one of the model's bprop */
    int npoint;
    mrb_point *point;        /* user points ('point NAME at ...') */
    mrb_loc loc;
    int npart;               /* a body made of parts: each one's mass, centre, */
    struct mrb_body *part;   /* inertia (J global), frame and shape; the body's
                                axes are then global, its origin its centre */
} mrb_body;

#define MRB_GROUND (-1)

/* A mount property given as a table of frequency, as data sheets give
 * them: n points (f[k] Hz, v[3 k .. 3 k + 2] along P, Q, R), interpolated
 * linearly in log f and constant beyond the ends.  The frequency response
 * uses it at every frequency; every other analysis takes its value at ref
 * (Hz), which the mount's k, kr, lossv and lossr hold. */
typedef struct mrb_ftable {
    int n;
    double *f, *v;
    double ref;
} mrb_ftable;
enum { MRB_FT_K, MRB_FT_KR, MRB_FT_LOSS, MRB_FT_RLOSS };
MRB_API void mrb_ftable_eval(const mrb_ftable *t, double hz, double out[3]);
#define MRB_FT_N 4

/* What the mounts of one kind share: their axes, stiffness, damping, loss
 * and travel.  The parse keeps one copy of each distinct set in the model
 * (mrb_model.mprop), so that a million mounts of a few kinds and
 * orientations hold these 256 bytes a few times, not a million. */
typedef struct mrb_mount_props {
    double T[9];             /* mount axes P, Q, R in global (columns) */
    double k[3], c[3];       /* translational stiffness N/m, damping N*s/m */
    double kr[3], cr[3];     /* rotational stiffness N*m/rad, damping N*m*s/rad */
    double loss;             /* loss factor eta: stiffness k (1 + i eta) */
    double lossv[3], lossr[3]; /* loss factor of each axis: of k and of kr
                                (loss above is the largest of them) */
    double travel[3];        /* m: the deflection along P, Q, R it allows before
                                it bottoms out (0: not given) */
    mrb_ftable *table;       /* NULL when every property is constant, else four
                                tables (MRB_FT_*: k, kr, loss, rotational loss
                                against frequency; n = 0 when constant): read
                                them with mrb_mount_table */
} mrb_mount_props;

typedef struct mrb_mount {
    char *name;
    int body[2];             /* end i, end j; MRB_GROUND for ground */
    double p[2][3];          /* attachment points at rest, global */
    const mrb_mount_props *pr; /* its kind: one of the model's mprop */
    int centre;              /* its elastic centre, where the spring acts, joined
                                to each body by a rigid arm: -1 halfway between
                                p[0] and p[1] (the point, when they are one), else
                                one of the model's own (mrb_mount_centre) */
    int loc;                 /* where it is written: one of the model's locations
                                (mrb_mount_loc), which a loop's mounts share */
} mrb_mount;
/* Table `which` (MRB_FT_*) of mount mt: n = 0 when that property is a
 * constant. */
MRB_API const mrb_ftable *mrb_mount_table(const mrb_mount *mt, int which);

/* A link (strut, torque rod): stiffness and damping along the line from
 * its point on end i to its point on end j, nothing across it. */
typedef struct mrb_link {
    char *name;
    int body[2];             /* end i, end j; MRB_GROUND for ground (end i) */
    double p[2][3];          /* its two points at rest, global */
    double e[3];             /* unit vector from p[0] to p[1] */
    double length;           /* |p[1] - p[0]|, m */
    double k, c;             /* N/m, N*s/m along the line */
    double loss;             /* loss factor of k */
    mrb_loc loc;
} mrb_link;

/* A joint: body[1] held to body[0] (or the ground) at the point p.  Its
 * constraints act on the motion of p on each body and on their rotations,
 * in global axes: rigid holds all six, ball the three translations, hinge
 * the translations and the rotations across its axis, slider the rotations
 * and the translations across its axis. */
enum { MRB_JOINT_RIGID, MRB_JOINT_BALL, MRB_JOINT_HINGE, MRB_JOINT_SLIDER };
typedef struct mrb_joint {
    char *name;
    int kind;                /* MRB_JOINT_* */
    int body[2];             /* end i, end j; MRB_GROUND for ground (end i) */
    double p[3];             /* the joint's point at rest, global */
    double axis[3];          /* hinge, slider: unit axis, global */
    mrb_loc loc;
} mrb_joint;

/* A linear multipoint constraint: sum of c[k] times coordinate dof[k] is 0
 * (dof = 6 * body + 0..5, in SI: m and rad). */
typedef struct mrb_mpc {
    char *name;
    int nterm;
    long *dof;
    double *c;
    mrb_loc loc;
} mrb_mpc;

enum { MRB_TF_CONST, MRB_TF_STEP, MRB_TF_RECT, MRB_TF_RAMP, MRB_TF_HALFSINE,
       MRB_TF_SINE, MRB_TF_TABLE, MRB_TF_HAVERSINE, MRB_TF_SAWTOOTH, MRB_TF_ISAWTOOTH,
       MRB_TF_TRAPEZOID };

/* A dimensionless time function f(t).  The shock pulses of MIL-STD-810
 * method 516 and IEC 60068-2-27, each of peak 1 from start:
 *   haversine     (1 - cos(2 pi tau / width)) / 2 for 0 <= tau < width
 *   sawtooth      terminal peak: tau / width, then down to 0 over fall
 *                 (at once when fall is 0)
 *   isawtooth     initial peak: up to 1 over rise (at once when 0), then
 *                 down to 0 over width
 *   trapezoid     up over rise, 1 for width, down over fall */
typedef struct mrb_tfunc {
    int kind;                /* MRB_TF_* */
    double start;            /* step, rect, ramp, halfsine, sine and the pulses: start time */
    double width;            /* rect, halfsine, the pulses: duration (trapezoid: its
                                dwell at 1); ramp: rise time */
    double freq, phase;      /* sine: Hz, rad */
    int n;                   /* table: points */
    double *t, *v;           /* table: times (increasing) and values */
    double rise, fall;       /* isawtooth, trapezoid: rise; sawtooth, trapezoid: fall */
    int measured;            /* table: read from a file (a measured history) */
} mrb_tfunc;

MRB_API double mrb_tfunc_eval(const mrb_tfunc *f, double t);
/* The times where f has a corner or a jump (at most 4; a table's points are
 * its own), into c; returns how many. */
MRB_API int mrb_tfunc_corners(const mrb_tfunc *f, double c[4]);
/* The limit from the left (the value just before t). */
MRB_API double mrb_tfunc_eval_left(const mrb_tfunc *f, double t);

enum { MRB_LOAD_FORCE, MRB_LOAD_MOMENT };
enum { MRB_BASE_NONE, MRB_BASE_DISPLACEMENT, MRB_BASE_VELOCITY, MRB_BASE_ACCELERATION };

typedef struct mrb_term {    /* amplitude x time function */
    int what;                /* MRB_LOAD_FORCE or MRB_LOAD_MOMENT */
    double amp[3];           /* N or N*m, global axes */
    mrb_tfunc f;
    int rotating;            /* 1: one of the two terms of an unbalance at its
                                speed, which a frequency analysis replaces by
                                the unbalance at each of its frequencies */
} mrb_term;

/* A base motion as declared: 'base NAME { acceleration ... }' (an
 * unnamed base is called "base"). */
typedef struct mrb_basemotion {
    char *name;
    int kind;                /* MRB_BASE_DISPLACEMENT, _VELOCITY or _ACCELERATION */
    int nterm;
    mrb_term *term;
    mrb_loc loc;
} mrb_basemotion;

typedef struct mrb_load {
    char *name;
    int body;
    double p[3];             /* point of application at rest, global */
    int nterm;
    mrb_term *term;
    mrb_loc loc;
    /* a rotating unbalance (0: none): m e in kg*m turning at p, so that the
       force is m e w^2 (u cos w t + v sin w t); u, v unit and orthogonal
       (v = spin x u, the turning direction).  A frequency analysis applies
       it at each of its frequencies; with a speed (rad/s, 0: none) the load
       also has the two terms of that speed, for the other analyses. */
    double unbalance;
    double spin[3], ub_u[3], ub_v[3];
    double speed;
} mrb_load;

enum { MRB_AN_STATIC, MRB_AN_MODAL, MRB_AN_TRANSIENT, MRB_AN_FREQUENCY, MRB_AN_RANDOM, MRB_AN_SPECTRUM,
       MRB_AN_SENSITIVITY, MRB_AN_OPTIMIZE };
enum { MRB_COMBINE_SRSS, MRB_COMBINE_CQC, MRB_COMBINE_ABS };
/* The quantities a frequency analysis writes in the units its 'units' asks. */
enum { MRB_Q_DISP, MRB_Q_VEL, MRB_Q_ACC, MRB_Q_ANGLE, MRB_Q_AVEL, MRB_Q_AACC, MRB_Q_FORCE, MRB_Q_MOMENT, MRB_NQ };
enum { MRB_IC_ZERO, MRB_IC_STATIC };
/* transient methods: MRB_TR_AUTO (the default) runs MRB_TR_DIRECT (IDA) or
 * MRB_TR_EXPONENTIAL (solve/exptrans.c), whichever its estimate says is cheaper */
enum { MRB_TR_DIRECT, MRB_TR_MODAL, MRB_TR_RITZ, MRB_TR_EXPONENTIAL, MRB_TR_AUTO };

/* Transient: a body's initial displacement or velocity. */
typedef struct mrb_ic {
    int body;
    int velocity;            /* 0: displacement (m, rad), 1: velocity */
    double v[6];
} mrb_ic;

/* Transient: a point whose motion is written. */
typedef struct mrb_opoint {
    char *name;
    int body;
    double p[3];             /* at rest, global */
} mrb_opoint;

typedef struct mrb_analysis {
    int kind;                /* MRB_AN_* */
    double time;             /* static: time at which loads are evaluated */
    int nmodes;              /* modal: modes to report, 0 = all */
    int tra_body;            /* modal: body of 'torque_roll BODY = e', -1 none */
    double tra_axis[3];      /* modal: its crankshaft direction e (unit), global */
    /* transient */
    double t_end, dt;        /* end time and output step, s */
    double rtol, atol;       /* IDA tolerances (atol: m and rad) */
    int initial;             /* MRB_IC_* */
    int nic;
    mrb_ic *ic;              /* added to the initial state */
    int out_velocity, out_acceleration, out_mounts;
    int out_vtk;             /* modal, transient: 'output vtk', a ParaView series of
                                the shapes or of the motion (output/vtk.c) */
    int npoint;
    mrb_opoint *point;
    char *bodies;            /* patterns of the bodies written (mrb_name_match), NULL = default */
    char *mounts;            /* transient: patterns of the mounts whose forces are written */
    char *loads;             /* static, transient, frequency: patterns of the loads and base
                                motions applied (mrb_name_match), NULL = every load and the
                                model's one base motion */
    mrb_loc loads_loc;
    double loss_freq;        /* transient: Hz at which loss factors become viscous */
    int method;              /* transient: MRB_TR_AUTO (the default), MRB_TR_DIRECT (IDA), MRB_TR_EXPONENTIAL,
                                MRB_TR_MODAL or MRB_TR_RITZ (modaltrans.c) */
    /* frequency response */
    double f_from, f_to;     /* Hz */
    int npoints, logspace;
    int ordinal;             /* 1 for the first of its kind, 2 for the next...:
                                results of the n-th go to NAME_n.csv */
    mrb_loc loc;
    /* frequency response: 'at (f1, f2, ...)' instead of a sweep (nlist > 0,
       increasing, Hz); and whether a sweep adds the undamped natural
       frequencies inside it (1 unless 'resonances off') */
    int nlist;
    double *list;
    int resonances;
    /* frequency response: each quantity MRB_Q_* written in the unit uname
       of uscale SI units (m, m/s, m/s^2, rad, rad/s, rad/s^2, N, N*m
       unless 'units' says otherwise), and with 'output complex' the real
       and imaginary parts beside amplitude and phase */
    double uscale[MRB_NQ];
    char uname[MRB_NQ][24];
    int out_complex;
    /* transient: the shock response spectrum of its accelerations ('srs
       from F1 to F2'; srs_to 0: none), srs_n log-spaced frequencies,
       quality factor Q, and a fragility curve (nfrag breakpoints, Hz and
       m/s^2, log-log) to compare the equipment's with */
    double srs_from, srs_to, srs_q;
    int srs_n;
    int nfrag;
    double *frag_f, *frag_a;
    /* random: the inputs, their correlations, and how the response is
       computed */
    int nrin;
    struct mrb_rinput *rin;
    int nrcorr;
    struct mrb_rcorr *rcorr;
    int rmethod;             /* MRB_RANDOM_AUTO, _DIRECT or _MODAL */
    /* spectrum: its inputs are rin (base axes, the design spectrum's peak
       acceleration against frequency in s), combined over the modes by
       combine (MRB_COMBINE_*) with the damping ratio zeta of every mode
       (0: the model's own modal damping) */
    int combine;
    double zeta;
    char *params;            /* sensitivity: patterns of its lets, NULL = every one */
    mrb_loc params_loc;
    struct mrb_optspec *opt; /* optimize: its problem (mrb_design.h), owned */
    int no_window;           /* transient, direct: 'window off', integrate every DOF from the start */
} mrb_analysis;
/* analysis random: one stationary input with its PSD, breakpoints
 * (f Hz, S) interpolated log-log. */
typedef struct mrb_rinput {
    char *name;              /* "x", "y", "z": the base acceleration along that
                                global axis; any other: the load of that name */
    int axis;                /* 0..2: a base axis; -1: a load */
    int load;                /* a load: its index (set once the model is read) */
    int moment;              /* a load: 1 if a moment, so S in (N*m)^2/Hz */
    double dir[3];           /* a load: the unit direction of its force or moment */
    int n;
    double *f, *s;           /* Hz; (m/s^2)^2/Hz, N^2/Hz or (N*m)^2/Hz */
    mrb_loc loc;
} mrb_rinput;
/* Two correlated inputs: their cross-spectral density is
 * S_ij = rho sqrt(S_i S_j) at every frequency (rho = 1: one signal). */
typedef struct mrb_rcorr {
    int i, j;
    double rho;
    mrb_loc loc;
} mrb_rcorr;
enum { MRB_RANDOM_AUTO, MRB_RANDOM_DIRECT, MRB_RANDOM_MODAL };
/* The PSD of input k of random analysis a at hz (0 outside its
 * breakpoints), and its exact area over [f1, f2] (power law by segment). */
MRB_API double mrb_psd_at(const mrb_analysis *a, int k, double hz);
MRB_API double mrb_psd_area(const mrb_analysis *a, int k, double f1, double f2);

typedef struct mrb_model {
    char *title;
    char *file;              /* the model file's name as given */
    int nbody, nmount, nload, nanalysis;
    mrb_body *body;
    mrb_mount *mount;
    int nmprop;
    mrb_mount_props **mprop; /* the mounts' kinds, each once (mrb_model_mount_props) */
    int nbprop;
    mrb_body_props **bprop;  /* the bodies' kinds, each once (mrb_model_body_props) */
    struct mrb_model_own *own; /* libmrb's own: finds a kind by its numbers, holds the
                                  names of the bodies, mounts, links and joints */
    mrb_load *load;
    mrb_analysis *analysis;
    double gravity[3];       /* m/s^2, zero without a gravity statement */
    int has_gravity;
    double rayleigh[2];      /* C += alpha M + beta K */
    double modal_zeta;       /* C += M Phi diag(2 zeta w) Phi^T M, 0 none */
    int has_rayleigh;
    int base;                /* MRB_BASE_*: how the ground moves */
    int nbase;
    mrb_term *base_term;     /* its history: amplitude (m, m/s or m/s^2) x time function;
                                copies of the terms of bases[] (their tables shared) */
    int nbases;
    mrb_basemotion *bases;   /* every base motion declared; base, nbase and base_term
                                are the one applied (of a model with one, that one) */
    int nlink;
    mrb_link *link;
    int njoint, nmpc;
    mrb_joint *joint;
    mrb_mpc *mpc;
    int nlet;                /* the parameters: each 'let' of a number outside for and if */
    struct mrb_let *let;
    /* what it was read from, for mrb_model_reread: its text and overrides */
    char *text;
    size_t textlen;
    int ndef;
    struct mrb_define *def;  /* copies, owned by the model */
} mrb_model;

/* Mount mt's elastic centre, global at rest (m: its model), and where it
 * is written.  An 80-byte mount keeps a million mounts in 80 MB; these give
 * what it holds as indices. */
MRB_API void mrb_mount_centre(const mrb_model *m, const mrb_mount *mt, double c[3]);
MRB_API mrb_loc mrb_mount_loc(const mrb_model *m, const mrb_mount *mt);

/* A parameter: 'let NAME = EXPRESSION' of a number. */
typedef struct mrb_let {
    char *name;
    double value;            /* SI (an angle in rad, a frequency in Hz) */
    char unit[48];           /* its SI unit: "N/m", "m", "rad", "Hz", "1" (dimensionless);
                                "SI" for a plain number, which takes the unit of its use */
    int plain;               /* a plain number (section 2 of doc/language.md) */
    mrb_loc loc;
} mrb_let;

/* A -D override: name=value, value is an expression of the language. */
typedef struct mrb_define {
    const char *name;
    const char *value;
    int used;                /* set when a 'let' consumed it */
    const char *file;        /* instead of name and value: a parameter file of
                                'let NAME = VALUE' lines, each overriding the
                                model's 'let NAME' (-D NAME=VALUE wins over it) */
    int si;                  /* 1: instead of value, the number x in SI units with
                                the dimension of the let's own value, which must
                                be a number (value is then ignored) */
    double x;
} mrb_define;

/* Parse and evaluate a model.  Returns NULL and reports through d on any
 * error; several errors are reported in one run. */
MRB_API mrb_model *mrb_parse_file(const char *path, mrb_define *defs, int ndefs, mrb_diag *d);
MRB_API mrb_model *mrb_parse_string(const char *name, const char *text,
                            mrb_define *defs, int ndefs, mrb_diag *d);
/* The same for len bytes that need not end in NUL (a NUL inside is an error). */
MRB_API mrb_model *mrb_parse_buffer(const char *name, const char *text, size_t len,
                            mrb_define *defs, int ndefs, mrb_diag *d);
/* Frees m and all it holds.  The names of its bodies, mounts, links and
 * joints are in a pool of the model's own and go with it (a caller that
 * renames one keeps its own string). */
MRB_API void mrb_model_free(mrb_model **m);
/* The copy of *pr that m keeps, for a mount of m to point to: the same one
 * for equal properties (a table makes a kind of its own, and m takes it
 * over and frees it: pass each table once).  NULL when out of memory. */
MRB_API const mrb_mount_props *mrb_model_mount_props(mrb_model *m, const mrb_mount_props *pr);
/* The copy of *pr that m keeps, for a body or part of m to point to: the
 * same one for equal properties (pad zero).  NULL when out of memory. */
MRB_API const mrb_body_props *mrb_model_body_props(mrb_model *m, const mrb_body_props *pr);
/* m read again from the text it was read from, with its overrides and then
 * defs[0 .. ndefs) (which win over them): the same model at other values of
 * its lets, such as {.name = "kz", .si = 1, .x = 6e5}.  NULL after an error
 * reported through d. */
MRB_API mrb_model *mrb_model_reread(const mrb_model *m, const mrb_define *defs, int ndefs, mrb_diag *d);

/* The model as analysis a sees it: *v is a shallow copy of m whose loads
 * and base motion are those a->loads selects (all loads and the one base
 * motion when it selects none).  Returns v; release with mrb_model_case_free,
 * which frees only what mrb_model_case allocated. */
MRB_API const mrb_model *mrb_model_case(const mrb_model *m, const mrb_analysis *a, mrb_model *v);
MRB_API void mrb_model_case_free(mrb_model *v);

/* Label of DOF i ("prism.x" ... "prism.gamma") written into buf. */
MRB_API const char *mrb_dof_label(const mrb_model *m, long i, char *buf, size_t len);
extern MRB_API const char *const mrb_dof_names[6];

/* ---- geometry (geom.c) ------------------------------------------------ */

/* Rotation matrix (row-major) of intrinsic Euler sequence seq (three
 * letters of xyz, none twice in a row) with angles a[3].  Returns -1 for an
 * invalid sequence. */
MRB_API int mrb_euler(const char *seq, const double a[3], double T[9]);
MRB_API int mrb_euler_valid(const char *seq);
/* [r]x, so that skew(r) v = r x v. */
MRB_API void mrb_skew(const double r[3], double S[9]);
/* Mass properties of a parallelepiped with edge columns E (row-major 3x3)
 * from a corner at the local origin, density rho.  Returns the volume. */
MRB_API double mrb_parallelepiped(const double E[9], double rho, double *mass,
                          double c[3], double J[9]);
MRB_API double mrb_cylinder(double radius, double length, double rho, double *mass,
                    double c[3], double J[9]);

/* Pair contribution of one mount: the 12 x 12 (6 x 6 to ground) block of D^T k D
 * in the order (q_i, q_j), from the OP1/OP2 blocks.  k3: the 3x3 global stiffness
 * (or damping), kr3 the rotational one (may be NULL), both exactly symmetric, as
 * mrb_axes_matrix's are (-k [r]x is taken as ([r]x k)^T).  ri, rj: point minus
 * centre.  The block size (6 or 12) in *nb; out is nb x nb row-major. */
MRB_API void mrb_mount_block(const double k3[9], const double kr3[9], int ground_i,
                     const double ri[3], const double rj[3], double *out, int *nb);
/* Global k = T diag(d) T^T. */
MRB_API void mrb_axes_matrix(const double T[9], const double d[3], double out[9]);

/* ---- assembly (assemble.c) -------------------------------------------- */

struct cholmod_common_struct;
struct cholmod_sparse_struct;

/* The matrices the solvers work on.  Without joints or constraints they
 * are in the bodies' coordinates, n = nfull = 6 * nbody and T is NULL.
 * With them, the coordinates q are the nfull - (independent constraints)
 * that stay free (each one a body coordinate, master[i]), the bodies'
 * coordinates are u = T q, and M, C, K, Kl are T' A T of the bodies'
 * matrices, which Mf, Cf, Kf, Klf keep.  Every solver takes its loads in
 * the bodies' coordinates (T' f) and gives its results in them (T q). */
typedef struct mrb_system {
    long n;                              /* coordinates the solvers see */
    struct cholmod_sparse_struct *M, *C, *K; /* symmetric, upper part stored */
    struct cholmod_sparse_struct *Kl;    /* sum of eta k of the mounts; NULL without */
    struct cholmod_common_struct *cc;    /* owned by the system */
    long nfull;                          /* 6 * nbody */
    struct cholmod_sparse_struct *T;     /* nfull x n, unsymmetric; NULL: u = q */
    long *master;                        /* n: the body coordinate each q is */
    struct cholmod_sparse_struct *Mf, *Cf, *Kf, *Klf; /* the bodies' matrices (T != NULL) */
    int nrows;                           /* constraint equations written */
    int nredundant;                      /* of them, dependent on the others */
    unsigned char *dropped;              /* nrows: 1 for each dependent equation */
    /* mounts whose stiffness or loss depends on frequency: K and Kl hold
       their values at each one's reference, and the frequency response adds
       (k(f) - k_ref) S + i (eta k(f) - eta k_ref) S with the unit stamp S of
       each axis (solver's coordinates) */
    int nvar;
    struct cholmod_sparse_struct **S;
    int *var_mount, *var_axis;           /* axis 0..2: P, Q, R; 3..5: about them */
} mrb_system;

MRB_API int mrb_assemble(const mrb_model *m, mrb_system *sys, mrb_diag *d);
MRB_API void mrb_system_free(mrb_system *sys);
/* u = T q (nfull from n values), f_q = T' f (n from nfull): copies without
 * constraints. */
MRB_API void mrb_system_expand(const mrb_system *sys, const double *q, double *u);
MRB_API void mrb_system_reduce(const mrb_system *sys, const double *f, double *fq);
/* The bodies' mass, damping and stiffness matrices (M, C, K without
 * constraints). */
MRB_API const struct cholmod_sparse_struct *mrb_system_full(const mrb_system *sys, char which);
/* f = sum of load terms at time t plus gravity (if with_gravity). */
MRB_API void mrb_load_vector(const mrb_model *m, double t, int with_gravity, double *f);

/* ---- reactions of joints and constraints (solve/reaction.c) ------------ */

/* What each joint and constraint passes.  The bodies' equations of motion
 * are M a + C v + K u = f + G' lambda, with G the constraint equations: from
 * g = M a + C v + K u - f (nfull values) the multipliers lambda follow by
 * least squares on the independent equations (exact, since g lies in the
 * range of G').  For joint i, out[6 i .. 6 i + 5] is the force (N) it exerts
 * on its second body and the moment (N*m) about its point, global axes;
 * for a multipoint constraint out[0] is its multiplier (N for an equation
 * in metres), the rest 0.  Dependent equations carry none. */
typedef struct mrb_reactions mrb_reactions;
MRB_API mrb_reactions *mrb_reactions_new(const mrb_model *m, const mrb_system *sys, mrb_diag *d);
MRB_API int mrb_reactions_eval(mrb_reactions *r, const double *g, double *out);
MRB_API void mrb_reactions_free(mrb_reactions **r);
/* joints + multipoint constraints */
MRB_API int mrb_constraint_count(const mrb_model *m);

/* ---- analyses (src/solve/: static.c, modal_dense.c, modal_sparse.c) ----- */

#define MRB_DENSE_LIMIT 3000L   /* DOFs above which no dense eigen solve */
#define MRB_RIGID_TOL 1e-10     /* omega^2 below this x the largest is zero */
/* The sparse solver does not know the largest omega^2: a mode is rigid when
 * omega^2 <= this x max_i K_ii / M_ii (see doc/theory.md, Sparse modal
 * analysis). */
#define MRB_RIGID_TOL_SPARSE 1e-13
#define MRB_LANCZOS_MODES 20    /* modes of a large model when none are asked */

/* Rigid-body motions left by the supports, from the dense eigenproblem.
 * Returns their count, -1 when the model is too large (n > limit), or -2
 * when the eigensolver fails. */
MRB_API int mrb_rigid_modes(const mrb_model *m, const mrb_system *sys, char **desc);

/* The static deflection under the loads at t: q holds sys->nfull values,
 * the bodies' coordinates (with joints, more than sys->n). */
MRB_API int mrb_static(const mrb_model *m, const mrb_system *sys, double t, double *q,
               mrb_diag *d);
/* Solve K X = B in place for nrhs columns of length sys->n (column-major):
 * the solver's coordinates, T' f in and q out when the model has joints;
 * the same checks and messages as mrb_static. */
MRB_API int mrb_static_solve(const mrb_model *m, const mrb_system *sys, double *B, int nrhs, mrb_diag *d);

/* The static analysis as a result: the deflection and, for every mount,
 * its deflection along its own axes and the force it exerts on its second
 * end (those axes). */
typedef struct mrb_static_result {
    double t;                /* the time at which the loads were evaluated */
    long n;
    double *q;               /* n: x, y, z, alpha, beta, gamma of each body */
    int nmount;
    double *defl, *force;    /* 3 x nmount: P, Q, R of each mount */
    int nconstraint;         /* joints, then multipoint constraints */
    double *reaction;        /* 6 x nconstraint: see mrb_reactions_eval */
} mrb_static_result;
MRB_API int mrb_static_analysis(const mrb_model *m, const mrb_system *sys, double t, mrb_static_result *r, mrb_diag *d);
MRB_API void mrb_static_result_free(mrb_static_result *r);

typedef struct mrb_modal {
    long n;                  /* DOFs: sys->nfull after mrb_modal_solve (the
                                bodies' coordinates), sys->n after
                                mrb_modal_lanczos (the solver's) */
    int nmodes;
    int nrigid;              /* modes reported as zero frequency */
    double *freq;            /* Hz, nmodes */
    double *lambda;          /* omega^2 */
    double *phi;             /* n x nmodes, column-major, mass-normalised */
    double *energy;          /* n x nmodes, percent kinetic energy */
    /* how the sparse solver got them (all zero after the dense one) */
    int sparse;              /* 1: mrb_modal_lanczos */
    double shift;            /* sigma of K - sigma M */
    double scale;            /* max_i K_ii / M_ii, the scale of omega^2 */
    int rounds;              /* ARPACK runs: the first and the deflated retries */
    long nsolve;             /* solves with the factor of K - sigma M */
    int nfact;               /* numeric factorisations (shift and Sturm counts) */
    int sturm;               /* eigenvalues below the Sturm check point */
    double resid;            /* largest backward error of a mode (modal_sparse.c) */
    double wall;             /* seconds */
} mrb_modal;

/* Modes of K phi = omega^2 M phi.  Up to MRB_DENSE_LIMIT DOFs: every mode
 * (dense LAPACK), the lowest nmodes reported (nmodes <= 0: all).  Above
 * it: the lowest nmodes (nmodes <= 0: MRB_LANCZOS_MODES) from
 * mrb_modal_lanczos with its default shift. */
MRB_API int mrb_modal_solve(const mrb_system *sys, int nmodes, mrb_modal *r, mrb_diag *d);
/* The lowest nmodes modes (1 <= nmodes < n - 1) by shift-invert Lanczos
 * (ARPACK, OP = (K - shift M)^-1 M) with CHOLMOD, for any size of model.
 * shift 0 chooses the default (doc/theory.md); any other shift must lie
 * below the lowest eigenvalue (K - shift M positive definite).  A Sturm
 * sequence count checks that no eigenvalue below the last one reported
 * was missed; missed ones are looked for again with the found modes
 * deflated, and a failure is an error, never a silent gap. */
MRB_API int mrb_modal_lanczos(const mrb_system *sys, int nmodes, double shift, mrb_modal *r, mrb_diag *d);
MRB_API void mrb_modal_free(mrb_modal *r);

/* The strain energy of every element in every mode (NASTRAN's ESE), as a
 * percent of the mode's strain energy phi' K phi: se[k * ne + e] for mode k
 * and element e of mrb_element_total's numbering (0 for rigid-body modes).
 * r holds the modes in the bodies' coordinates (mrb_modal_solve).  Returns
 * 0, or -1 out of memory. */
MRB_API int mrb_mode_strain_energy(const mrb_model *m, const mrb_system *sys, const mrb_modal *r, double *se);

/* Torque-roll axis of a body (solve/modes.c): the direction J^-1 e, normalised,
 * about which the body, free in space, starts to turn under a torque about
 * the unit axis e (the crankshaft); the axis passes through its centre of
 * mass.  Writes it to tra[3], with the sign that makes tra . e > 0. */
MRB_API void mrb_torque_roll_axis(const mrb_body *b, const double e[3], double tra[3]);
/* The angle (rad, 0 to pi/2) between the rotation (alpha, beta, gamma) of
 * body b in mode k and the unit axis ax; NAN when the body's rotation holds
 * less than 1e-6 of the mode's kinetic energy (its axis is then noise). */
MRB_API double mrb_mode_axis_angle(const mrb_modal *r, int k, int b, const double ax[3]);

/* ---- sensitivity (solve/sensitivity.c, output/sensitivity.c, doc/theory.md) */

#define MRB_SENS_REPEATED 1e-6        /* frequencies closer than this (relative) are one */
#define MRB_SENS_STEP 1e-6            /* the differences' step: h = this x |p|, this when p = 0 */
#define MRB_SENS_ROUNDOFF 1e-12       /* a change 2 h dx/dp below this x |x| (omega^2; max |q|) is 0 */
#define MRB_SENS_SHARE_ROUNDOFF 1e-11 /* and a share's below this many percentage points */
#define MRB_SENS_ENERGY_MAX 20000000L /* numbers of denergy kept at most */

/* dlam[k] = d omega_k^2 / dp of the modes r of sys (sys->n or sys->nfull
 * coordinates) from sp, sm, the model assembled at p + h and p - h:
 * phi_k' (dK - omega_k^2 dM) phi_k, dK = (K(p + h) - K(p - h)) / 2h of the
 * solver's T' K T, dM alike; a cluster of repeated frequencies gets the
 * eigenvalues of Phi' (dK - omega^2 dM) Phi over it, increasing.  cluster[k]
 * (may be NULL): the size of mode k's cluster, 1 alone, 0 rigid (dlam 0).
 * 0, or -1 after an error (a step changes the joints' free coordinates). */
MRB_API int mrb_eigen_derivatives(const mrb_system *sys, const mrb_modal *r, const mrb_system *sp,
                                  const mrb_system *sm, double h, double *dlam, int *cluster, mrb_diag *d);

/* The sensitivity to each parameter j, per SI unit of it: of the frequencies
 * (analytic), the energy shares and the static deflection (central
 * differences).  dfreq[j nmodes + k], denergy[(j nmodes + k) n + i], dq[j n + i]. */
typedef struct mrb_sensitivity_result {
    int nparam;
    int *param;              /* each one's index in m->let */
    double *step;            /* each one's step h */
    int nmodes, nrigid;
    long n;                  /* the bodies' coordinates, sys->nfull */
    double *freq;            /* nmodes, Hz */
    int *cluster;            /* nmodes: its cluster's size (1 alone), 0 rigid */
    double *dfreq;           /* nparam x nmodes: Hz per unit */
    double *energy;          /* n x nmodes: percent (modal_energy.csv) */
    double *denergy;         /* nparam x nmodes x n: percent per unit, NAN where not defined (rigid,
                                repeated, the mode changed); NULL above MRB_SENS_ENERGY_MAX */
    int has_static;          /* 0: the supports leave rigid-body motions, no deflection */
    double *q, *dq;          /* n: the static deflection (m, rad); nparam x n: its derivatives */
} mrb_sensitivity_result;
/* The sensitivity of m to the lets matching params[0 .. nparams)
 * (mrb_name_match; nparams 0: a->params, else every let), each pattern
 * matching one; a (may be NULL): a->nmodes reported, a->loads the static
 * case.  m is read again quietly at p +- h (mrb_model_reread, in SI); an
 * error there is reported once.  0, or -1 after an error. */
MRB_API int mrb_sensitivity(const mrb_model *m, const mrb_analysis *a, const char *const *params, int nparams,
                            mrb_sensitivity_result *r, mrb_diag *d);
MRB_API void mrb_sensitivity_free(mrb_sensitivity_result *r);
/* Tables on f; sensitivity.csv, _energy.csv and _static.csv in dir (NULL: none). */
MRB_API int mrb_write_sensitivity(FILE *f, const mrb_model *m, const mrb_analysis *a,
                                  const mrb_sensitivity_result *r, const char *dir, mrb_diag *d);
MRB_API int mrb_run_sensitivity(FILE *f, const mrb_model *m, const mrb_system *sys, const mrb_analysis *a,
                                const char *dir, mrb_diag *d);

/* ---- frequency response (frequency.c) ---------------------------------- */

/* Called at every frequency with the complex amplitudes X = Xr + i Xi of
 * the bodies' coordinates (sys->nfull), x(t) = Im(X e^{i w t}) for a load
 * sin(w t + phase). */
typedef int (*mrb_freq_fn)(void *user, double hz, const double *Xr, const double *Xi, double base);
/* With a base motion, X is the absolute motion and base the magnitude of
 * the base displacement |D| at that frequency (transmissibility |X| / |D|);
 * without one, base is 0. */
MRB_API int mrb_frequency(const mrb_model *m, const mrb_system *sys, const mrb_analysis *a, mrb_freq_fn out,
                  void *user, mrb_diag *d);
/* (It returns 1, reporting nothing, when SIGINT or SIGTERM stopped the
 * sweep: the rows passed to out so far are complete.) */
/* With a base motion, the transmissibility from each global axis: before
 * out at each frequency, base_out (may be NULL) gets for axis 0, 1, 2 the
 * bodies' absolute motion T = Tr + i Ti when the base moves by 1 m along
 * that axis alone (no loads).  For an analysis random it gets instead, for
 * each input k of a->rin, the response to that input alone: to a base axis
 * the same T, to a load the motion under 1 N (1 N*m) along its direction;
 * out is then never called, and may be NULL. */
typedef int (*mrb_freq_base_fn)(void *user, double hz, int axis, const double *Tr, const double *Ti);
MRB_API int mrb_frequency_base(const mrb_model *m, const mrb_system *sys, const mrb_analysis *a, mrb_freq_fn out,
                       mrb_freq_base_fn base_out, void *user, mrb_diag *d);
/* The k-th frequency of the sweep (linear or logarithmic). */
MRB_API double mrb_frequency_at(const mrb_analysis *a, int k);
/* The frequencies mrb_frequency computes, increasing, into *hz (to free):
 * the 'at' list, or the sweep's points and, with 'resonances', the
 * undamped natural frequencies inside it (models up to MRB_DENSE_LIMIT
 * DOFs), *nres of them.  Returns their count, -1 after an error. */
MRB_API int mrb_frequency_list(const mrb_model *m, const mrb_system *sys, const mrb_analysis *a, double **hz,
                               int *nres, mrb_diag *d);

/* Damped modes: eigenvalues s of the first-order system (dense LAPACK
 * dgeev, models up to MRB_DENSE_LIMIT / 2 DOFs).  For each oscillating
 * pair, fn = |s| / 2 pi, fd = Im(s) / 2 pi and zeta = -Re(s) / |s|, sorted
 * by fn; *nmodes pairs.  Returns 0, or -1 (reported). */
MRB_API int mrb_damped_modes(const mrb_system *sys, double **fn, double **fd, double **zeta, int *nmodes, mrb_diag *d);

/* The damped modes as a result: none when the model has no damping, not
 * computed above MRB_DENSE_LIMIT / 2 DOFs, or the pairs of mrb_damped_modes. */
enum { MRB_DAMPED_NONE, MRB_DAMPED_TOO_LARGE, MRB_DAMPED_DONE };
typedef struct mrb_damped {
    int state;               /* MRB_DAMPED_* */
    int nmodes;
    double *fn, *fd, *zeta;  /* Hz, Hz, ratio */
} mrb_damped;
MRB_API int mrb_damped_analysis(const mrb_system *sys, mrb_damped *dm, mrb_diag *d);
MRB_API void mrb_damped_free(mrb_damped *dm);

/* ---- state space (solve/statespace.c) --------------------------------- */

typedef struct mrb_labels {
    int n;
    char **s;
} mrb_labels;

/* x' = A x + B u, y = C x + D u with x = (q, q'): u the load terms'
 * time functions, gravity and the base acceleration; y the body
 * coordinates and the first transient's output points. */
typedef struct mrb_statespace {
    struct cholmod_sparse_struct *A, *B, *C, *D;   /* unsymmetric, allocated with sys->cc */
    mrb_labels label[3];                           /* states, inputs, outputs */
    const mrb_system *sys;
} mrb_statespace;
MRB_API int mrb_statespace_build(const mrb_model *m, const mrb_system *sys, mrb_statespace *ss, mrb_diag *d);
MRB_API void mrb_statespace_free(mrb_statespace *ss);

/* ---- results written (src/output/) ------------------------------------ */

MRB_API int mrb_mkdir_p(const char *dir, mrb_diag *d);

/* The mrb_run_* functions return 0, -1 when the analysis fails, or
 * MRB_EOUTPUT when a result file cannot be written. */
#define MRB_EOUTPUT (-2)

/* The check summary of mrb check and mrb run.  Returns the rigid-body
 * modes it counted, as mrb_rigid_modes does (negative: not counted). */
MRB_API int mrb_report_check(FILE *f, const mrb_model *m, const mrb_system *sys);
MRB_API int mrb_write_matrices(const mrb_model *m, const mrb_system *sys, const char *dir,
                       mrb_diag *d);
/* Writers: a result structure turned into tables on f and files in dir
 * (NULL: tables only). */
MRB_API int mrb_write_static(FILE *f, const mrb_model *m, const mrb_static_result *r, const mrb_analysis *a,
                     const char *dir, mrb_diag *d);
MRB_API int mrb_write_modal(FILE *f, const mrb_model *m, const mrb_system *sys, const mrb_analysis *a,
                    const mrb_modal *r, const mrb_damped *dm, const char *dir, mrb_diag *d);
/* Drivers: each analysis solved into its result, then written (the
 * transient and frequency response stream their rows into the files). */
MRB_API int mrb_run_static(FILE *f, const mrb_model *m, const mrb_system *sys,
                   const mrb_analysis *a, const char *dir, mrb_diag *d);
MRB_API int mrb_run_modal(FILE *f, const mrb_model *m, const mrb_system *sys,
                  const mrb_analysis *a, const char *dir, mrb_diag *d);
MRB_API int mrb_run_transient(FILE *f, const mrb_model *m, const mrb_system *sys,
                      const mrb_analysis *a, const char *dir, mrb_diag *d);
MRB_API int mrb_run_frequency(FILE *f, const mrb_model *m, const mrb_system *sys,
                      const mrb_analysis *a, const char *dir, mrb_diag *d);
/* The shock response spectrum of the acceleration history x[i * stride],
 * i < n, sampled every dt (solve/srs.c): for each frequency f[k] the peak
 * absolute acceleration of an SDOF of quality factor q (damping ratio
 * 1 / (2 q)) on a base that accelerates by x, by Smallwood's ramp-invariant
 * recursive filter (exact for x linear between samples).  out[5 k + 0..4]:
 * maximax, primary positive and negative (samples i < nsplit, during the
 * pulse), residual positive and negative (after it, with the record
 * followed by zeros long enough for the free motion's first peaks);
 * negative peaks as magnitudes. */
MRB_API void mrb_srs(const double *x, long n, long stride, double dt, long nsplit, double q, const double *f,
                     int nf, double *out);

/* The response spectrum analysis (solve/spectrum.c). */
typedef struct mrb_spectrum_result {
    int nmodes, nrigid;
    double *freq, *zeta;     /* nmodes: Hz, and the damping ratio used */
    double *gamma, *meff;    /* 3 nmodes: participation phi' M R_d and effective mass (kg) along x, y, z */
    double mtotal[3];        /* the model's mass along each axis */
    int combine;             /* MRB_COMBINE_* */
    int ncol;                /* outputs: relative displacements, pseudo-accelerations, mounts */
    char **label;
    const char **unit;
    int *kind;               /* 0 displacement, 1 acceleration, 2 force, 3 deflection */
    int *mount, *axis;       /* a mount's deflection: the mount and its axis, else -1 */
    double *peak;            /* the combined peak of each output */
} mrb_spectrum_result;
MRB_API int mrb_spectrum(const mrb_model *m, const mrb_system *sys, const mrb_analysis *a, mrb_spectrum_result *r,
                         mrb_diag *d);
MRB_API void mrb_spectrum_free(mrb_spectrum_result *r);
/* Der Kiureghian's CQC correlation of two modes of angular frequencies wi,
 * wj and damping ratios zi, zj (1 for i = j). */
MRB_API double mrb_cqc_rho(double wi, double wj, double zi, double zj);
/* Combine the modes' responses resp[j * nc + o] (nm modes, nc outputs) of
 * each output o by how (MRB_COMBINE_*) into out[o]; modes with lambda <= 0
 * (rigid) take no part in CQC. */
MRB_API void mrb_modal_combine(const double *resp, int nm, int nc, const double *lambda, const double *zeta, int how,
                               double *out);
MRB_API int mrb_run_spectrum(FILE *f, const mrb_model *m, const mrb_system *sys, const mrb_analysis *a,
                             const char *dir, mrb_diag *d);

/* summary.json (output/summary.c): open it before the analyses of a run,
 * with the rigid-body modes counted (mrb_report_check's count; negative:
 * not counted), and the analyses then add their headline results to it;
 * close it after them: it gets the run's warnings from d and is written to
 * dir/summary.json (dir NULL: not written).  Close returns 0 or
 * MRB_EOUTPUT. */
MRB_API void mrb_summary_open(const mrb_model *m, const mrb_system *sys, int rigid);
MRB_API int mrb_summary_close(const char *dir, mrb_diag *d);

/* The outputs of a random analysis. */
enum { MRB_RO_ACCEL, MRB_RO_RACCEL, MRB_RO_REL, MRB_RO_FORCE, MRB_RO_MOMENT, MRB_RO_DEFL, MRB_RO_GROUND };
typedef struct mrb_random_result {
    int nrow, ncol;          /* frequencies of the grid, outputs */
    double *f;               /* nrow, Hz */
    double *S;               /* nrow x ncol (row-major): the response PSDs */
    char **label;            /* ncol: "b.z''", "top.z relative", "m1.FR", "ground.Fz" ... */
    const char **unit;       /* ncol: of the output itself ("m/s^2", "N" ...); its PSD is unit^2/Hz */
    int *kind;               /* ncol: MRB_RO_* */
    int *mount, *axis;       /* ncol: a mount's deflection: the mount and its axis, else -1 */
    double *rms, *nu0;       /* ncol: RMS (1 sigma) and rate of zero crossings up, 1/s */
    double *input_rms;       /* nrin: each input's RMS from its breakpoints */
    int method;              /* MRB_RANDOM_DIRECT or MRB_RANDOM_MODAL: what ran */
    int nmodes;              /* modal: the modes kept */
    double mode_top;         /* modal: the highest of them, Hz */
    int residual;            /* modal: 1 the static response of the others is added,
                                0 every mode was kept, -1 none (rigid-body modes) */
} mrb_random_result;
/* analysis random: the response PSDs, their RMS and zero-crossing rates
 * (output/random.c).  0, or -1 after an error reported through d. */
MRB_API int mrb_random(const mrb_model *m, const mrb_system *sys, const mrb_analysis *a, mrb_random_result *r,
                       mrb_diag *d);
MRB_API void mrb_random_free(mrb_random_result *r);
/* analysis random: mrb_random, printed, written to random_psd.csv and
 * random_rms.csv, and drawn (random.gp). */
MRB_API int mrb_run_random(FILE *f, const mrb_model *m, const mrb_system *sys,
                   const mrb_analysis *a, const char *dir, mrb_diag *d);
/* A, B, C, D of x' = A x + B u, y = C x + D u in Matrix Market and
 * statespace.mat, with states.txt, inputs.txt, outputs.txt: 0, -1 when
 * the model has none (reported), MRB_EOUTPUT when a file cannot be written. */
MRB_API int mrb_write_statespace(const mrb_model *m, const mrb_system *sys, const char *dir, mrb_diag *d);

/* A study ('mrb study', output/study.c): one model over many parameter
 * sets.  mrb_study_table reads a CSV whose header names lets and whose rows
 * give their values (expressions, as -D takes); mrb_study_monte_carlo draws
 * n cases of factors on the lets' own values (mrb_model.let), each vary "NAME=normal(R%)"
 * (1 + R/100 z, z standard normal) or "NAME=uniform(R%)" (1 plus or minus
 * R/100), from seed, all drawn before any case runs.  base (-D, -P) applies
 * to every case and must outlive the study.  mrb_study_prepare runs the
 * nominal model, whose modes fix the families (the coordinate that
 * dominates each mode) and so the columns: each family's frequency and the
 * energy share of its coordinate, the static deflection of the first 8
 * bodies (with an 'analysis static'), the RMS of the first 'analysis
 * random' (0; -1 the nominal model fails; -2 a parameter names no let of
 * the model).  mrb_study_run computes the cases first, first + stride, ... into
 * rows (ncase x columns) and status (0 ran, 1 failed, -1 not computed
 * here), in jobs processes; 0, 1 interrupted, -1 an error.  mrb_study_write
 * writes study.csv, study_stats.csv and study.gp with its figures into
 * dir and a summary on f; mrb_study_report_failed says why each failed
 * case failed, with its parameters. */
typedef struct mrb_study mrb_study;
MRB_API mrb_study *mrb_study_table(const char *model, const char *csv, const mrb_define *base, int nbase,
                                   mrb_diag *d);
MRB_API mrb_study *mrb_study_monte_carlo(const char *model, int n, unsigned long seed, const char *const *vary,
                                         int nvary, const mrb_define *base, int nbase, mrb_diag *d);
MRB_API int mrb_study_prepare(mrb_study *s, mrb_diag *d);
MRB_API int mrb_study_cases(const mrb_study *s);
MRB_API int mrb_study_columns(const mrb_study *s);
/* Case k into row (d NULL: its messages are kept quiet); 0 or -1. */
MRB_API int mrb_study_case(mrb_study *s, int k, double *row, mrb_diag *d);
MRB_API int mrb_study_run(mrb_study *s, int first, int stride, int jobs, double *rows, int *status, mrb_diag *d);
MRB_API int mrb_study_write(FILE *f, mrb_study *s, const double *rows, const int *status, const char *dir,
                            mrb_diag *d);
MRB_API void mrb_study_report_failed(FILE *f, mrb_study *s, const int *status);
MRB_API void mrb_study_free(mrb_study *s);

/* Pictures of the model ('mrb draw', output/draw.c): dir/draw.gp drawn
 * into model.png and model.svg (the isometric and three orthographic
 * views) and dir/model.vtu for ParaView; with nmodes != 0 also the lowest
 * nmodes modes (nmodes < 0: all, as the modal analysis reports them): each
 * at rest and displaced (modes.gp: mode_K.png) and animated (mode_K.gif),
 * and modes.pvd.  Reports on f.  0, MRB_EOUTPUT, or -1 when the modes
 * cannot be computed or the run was interrupted. */
MRB_API int mrb_draw_model(FILE *f, const mrb_model *m, const mrb_system *sys, const char *dir, int nmodes,
                           mrb_diag *d);
/* Regression against reference files ('mrb regress', output/regress.c;
 * doc/regress.md has the format).  A reference file NAME.ref names models
 * (relative to its own folder; without a 'model' line, NAME.mrb beside it)
 * and the quantities to compute of each, with their reference values and
 * tolerances.  mrb_regress_file runs one, mrb_regress_dir every NAME.ref
 * of a folder (and names each NAME.mrb there without one); both print on
 * out one line per difference ("DIFF FILE:LINE: MODEL: QUANTITY: reference
 * R, value V, relative error E, tolerance T") and per failure ("FAIL ...":
 * a model that does not run, a line that cannot be read), the models'
 * own errors going to d's stream, and add to *st (zero it first).  flags:
 * MRB_REGRESS_ALL prints the quantities that agree too ("ok ..."),
 * MRB_REGRESS_QUIET only the DIFF and FAIL lines,
 * MRB_REGRESS_UPDATE rewrites each file without failures with the values
 * computed (its comments, keys, order and tolerances kept) through a
 * temporary file.  Returns 0 when everything agrees (or was updated), 1 on
 * a difference or a failure, MRB_EOUTPUT when a file cannot be rewritten. */
typedef struct mrb_regress_stats {
    int files;               /* reference files read */
    int models;              /* models run: 'model' lines, or files without one */
    int checks;              /* quantities compared */
    int differences;         /* of them outside their tolerance */
    int failures;            /* models that did not run, lines not read or not computed */
    int missing;             /* models of a folder without a reference file */
    int updated, values;     /* files rewritten and values changed by MRB_REGRESS_UPDATE */
} mrb_regress_stats;
enum { MRB_REGRESS_UPDATE = 1, MRB_REGRESS_ALL = 2, MRB_REGRESS_QUIET = 4 };
MRB_API int mrb_regress_file(FILE *out, const char *path, int flags, mrb_regress_stats *st, mrb_diag *d);
MRB_API int mrb_regress_dir(FILE *out, const char *dir, int flags, mrb_regress_stats *st, mrb_diag *d);
/* "regress: N models, N quantities checked, N differences, N failures". */
MRB_API void mrb_regress_summary(FILE *out, const mrb_regress_stats *st);
/* SIGINT and SIGTERM remove the temporary files of the results being
 * written before they end the process; the transient and the frequency
 * sweep stop at the next output and keep what they have. */
MRB_API void mrb_interrupt_install(void);
/* Has a signal stopped an analysis of this process (so a driver should run
 * no more)? */
MRB_API int mrb_was_interrupted(void);
/* Remove the temporary files that runs killed outright (kill -9) left in
 * dir: NAME.tmp.PID.* of a process that no longer runs. */
MRB_API void mrb_clean_stale(const char *dir);
/* Progress on stderr when it is a terminal (set by the CLI). */
extern MRB_API int mrb_progress;
/* Run gnuplot on the scripts (default 1). */
extern MRB_API int mrb_plot;

/* The flat API for foreign callers (mrb_handle_*) is in mrb_handle.h; the
 * time response (mrb_transient, mrb_transient_modal) in mrb_transient.h. */

#ifdef __cplusplus
}
#endif
#endif
