/* linalg.h -- 3 x 3 helpers shared by geometry, evaluation and reports
 * (internal; row-major matrices). */
#ifndef MRB_LINALG_H
#define MRB_LINALG_H

void mrb_m3_mul(const double A[9], const double B[9], double C[9]);     /* C = A B */
void mrb_m3_mulT(const double A[9], const double B[9], double C[9]);    /* C = A B^T */
void mrb_m3_Tmul(const double A[9], const double B[9], double C[9]);    /* C = A^T B */
void mrb_m3_vec(const double A[9], const double x[3], double y[3]);     /* y = A x */
void mrb_m3_eye(double A[9]);
double mrb_m3_det(const double A[9]);
/* A J A^T */
void mrb_m3_rotate(const double A[9], const double J[9], double out[9]);
/* Eigenvalues (ascending) and eigenvectors (columns of V) of symmetric A. */
void mrb_sym3_eig(const double A[9], double w[3], double V[9]);
void mrb_cross(const double a[3], const double b[3], double c[3]);
double mrb_v3_dot(const double a[3], const double b[3]);
double mrb_v3_norm(const double a[3]);
/* The angle between the lines along u and v, 0 to pi/2. */
double mrb_line_angle(const double u[3], const double v[3]);

#endif
