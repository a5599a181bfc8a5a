/* linalg.h -- 3 x 3 helpers shared by geometry, evaluation and reports
 * (internal; row-major matrices). */
#ifndef MRB_LINALG_H
#define MRB_LINALG_H

void mrb_m3_mul(const double A[9], const double B[9], double C[9]);     /* C = A B */
void mrb_m3_mulT(const double A[9], const double B[9], double C[9]);    /* C = A B^T */
void mrb_m3_Tmul(const double A[9], const double B[9], double C[9]);    /* C = A^T B */
void mrb_m3_eye(double A[9]);
double mrb_m3_det(const double A[9]);
/* A J A^T */
void mrb_m3_rotate(const double A[9], const double J[9], double out[9]);
/* Eigenvalues (ascending) and eigenvectors (columns of V) of symmetric A. */
void mrb_sym3_eig(const double A[9], double w[3], double V[9]);
double mrb_v3_dot(const double a[3], const double b[3]);
double mrb_v3_norm(const double a[3]);
/* The angle between the lines along u and v, 0 to pi/2. */
double mrb_line_angle(const double u[3], const double v[3]);

/* y = A x and c = a x b, inline: the assembly makes several of them for
 * each element's block, the parse for each point of a body.  The output
 * may be an input. */
static inline void mrb_m3_vec(const double A[9], const double x[3], double y[3])
{
    double t0 = A[0] * x[0] + A[1] * x[1] + A[2] * x[2], t1 = A[3] * x[0] + A[4] * x[1] + A[5] * x[2],
           t2 = A[6] * x[0] + A[7] * x[1] + A[8] * x[2];
    y[0] = t0;
    y[1] = t1;
    y[2] = t2;
}

static inline void mrb_cross(const double a[3], const double b[3], double c[3])
{
    double t0 = a[1] * b[2] - a[2] * b[1], t1 = a[2] * b[0] - a[0] * b[2], t2 = a[0] * b[1] - a[1] * b[0];
    c[0] = t0;
    c[1] = t1;
    c[2] = t2;
}

#endif
