/* units.h -- unit suffixes and physical dimensions (internal). */
#ifndef MRB_UNITS_H
#define MRB_UNITS_H

/* Exponents of kg, m, s.  Angles are dimensionless (rad = 1).  Exponents
 * stay within +-MRB_DIM_MAX; arithmetic that would leave it is an error.
 * e[3] and e[4] count the angles (rad, deg) and the cycles (Hz, rpm) a value
 * was written with: they play no part in whether two dimensions agree, but
 * where a frequency in Hz is wanted a value in rad/s (an angle per time,
 * no cycle) is divided by 2 pi (mrbl_hz). */
#define MRB_DIM_MAX 30
#define MRB_DIM_ANGLE 3
#define MRB_DIM_CYCLE 4
typedef struct mrb_dim {
    signed char e[5];
} mrb_dim;

extern const mrb_dim mrb_dim_none, mrb_dim_length, mrb_dim_mass, mrb_dim_time,
    mrb_dim_force, mrb_dim_stiffness, mrb_dim_damping, mrb_dim_moment,
    mrb_dim_rstiff, mrb_dim_rdamp, mrb_dim_density, mrb_dim_inertia, mrb_dim_accel,
    mrb_dim_freq,
    mrb_dim_hz;              /* a frequency counted in cycles: where one is wanted, rad/s is divided by 2 pi */

int mrb_dim_eq(mrb_dim a, mrb_dim b);
/* 0 if some exponent of a*b (or a/b with sign -1) is out of range */
int mrb_dim_fits(mrb_dim a, mrb_dim b, int sign);
mrb_dim mrb_dim_mul(mrb_dim a, mrb_dim b);
mrb_dim mrb_dim_div(mrb_dim a, mrb_dim b);
/* Writes a readable form ("N/m", "kg*m^2", "m") into buf. */
const char *mrb_dim_str(mrb_dim d, char *buf, int len);

/* Is word a known unit name? */
int mrb_unit_known(const char *word, int len);
/* A known unit close to name, or NULL. */
const char *mrb_unit_hint(const char *name);
/* Parse a unit expression such as "N*s/m" or "kg/m^3".  On failure returns
 * -1 and writes the offending factor into bad (and a suggestion, if any,
 * into hint), or -2 when an exponent leaves +-MRB_DIM_MAX. */
int mrb_unit_parse(const char *s, double *factor, mrb_dim *dim, char *bad, int badlen,
                   const char **hint);

#endif
