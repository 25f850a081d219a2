/* Plain-C reference of brakelib's fixed-step RK4 tangent loop for the brake model
 * (eqs. 1-5 + variational equations, n = 4, m = 4 tangent vectors: 20-dim system).
 * Same arithmetic as brakelib.integrate._rk4 / deriv and brakelib.model.rhs / jac.
 * Usage: lyap M N_STEPS DT P0 .. P17   (packed parameters of brakelib.model.pack)
 * Prints: ns_per_step and the final state (to check agreement with numba).
 * Build: gcc -O3 -march=native -o build/lyap lyap.c -lm (see bench.py for flags). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

enum { MA, MB, KA, KB, CA, CB, KH, ST, CT, DA, MUS, MUK, AL, BE, NN, VV, Z0, UNI, NPAR };
#define N 4
static double P[NPAR];

static inline double mu_f(double z) {
    return P[MUS] * tanh(P[AL] * z) * (P[MUK] + (1.0 - P[MUK]) / cosh(P[BE] * z));
}
static inline double dmu_f(double z) {
    double th = tanh(P[AL] * z), sech = 1.0 / cosh(P[BE] * z);
    return P[MUS] * (P[AL] * (1.0 - th * th) * (P[MUK] + (1.0 - P[MUK]) * sech)
                     - th * (1.0 - P[MUK]) * P[BE] * sech * tanh(P[BE] * z));
}
static void rhs(const double *y, double *out) {
    double st = P[ST], ct = P[CT], da = P[DA];
    double zeta = P[Z0] + da * ct * y[2] / P[VV];
    double fn = P[KH] * (y[0] * st - y[1]);
    if (P[UNI] > 0.0 && P[NN] + fn < 0.0) fn = -P[NN];
    double ff = da * mu_f(zeta) * (P[NN] + fn);
    out[0] = y[2];
    out[1] = y[3];
    out[2] = (-P[CA] * y[2] - P[KA] * y[0] - fn * st - ff * ct) / P[MA];
    out[3] = (-P[CB] * y[3] - P[KB] * y[1] + fn) / P[MB];
}
static void jac(const double *y, double J[N][N]) {
    double st = P[ST], ct = P[CT], da = P[DA], kh = P[KH];
    double zeta = P[Z0] + da * ct * y[2] / P[VV];
    double fn = kh * (y[0] * st - y[1]), g = 1.0;
    if (P[UNI] > 0.0 && P[NN] + fn < 0.0) { fn = -P[NN]; g = 0.0; }
    double mu = mu_f(zeta), dmu = dmu_f(zeta), load = P[NN] + fn, ma = P[MA], mb = P[MB];
    J[0][0] = 0; J[0][1] = 0; J[0][2] = 1; J[0][3] = 0;
    J[1][0] = 0; J[1][1] = 0; J[1][2] = 0; J[1][3] = 1;
    J[2][0] = (-P[KA] - g * kh * st * st - ct * da * mu * g * kh * st) / ma;
    J[2][1] = (g * kh * st + ct * da * mu * g * kh) / ma;
    J[2][2] = (-P[CA] - ct * ct * dmu * load / P[VV]) / ma;
    J[2][3] = 0;
    J[3][0] = g * kh * st / mb;
    J[3][1] = (-P[KB] - g * kh) / mb;
    J[3][2] = 0;
    J[3][3] = -P[CB] / mb;
}
static int M;
static void deriv(const double *z, double *out) {
    double J[N][N];
    rhs(z, out);
    if (M > 0) {
        jac(z, J);
        for (int i = 0; i < N; i++)
            for (int k = 0; k < M; k++) {
                double s = 0.0;
                for (int j = 0; j < N; j++) s += J[i][j] * z[N + j * M + k];
                out[N + i * M + k] = s;
            }
    }
}
int main(int argc, char **argv) {
    if (argc < 4 + NPAR) { fprintf(stderr, "usage: lyap M N_STEPS DT P0..P17 [Y0..Y3]\n"); return 2; }
    M = atoi(argv[1]);
    long nsteps = atol(argv[2]);
    double h = atof(argv[3]);
    for (int i = 0; i < NPAR; i++) P[i] = atof(argv[4 + i]);
    int dim = N + N * M;
    double z[N + N * N], k1[N + N * N], k2[N + N * N], k3[N + N * N], k4[N + N * N], tmp[N + N * N];
    for (int i = 0; i < dim; i++) z[i] = 0.0;
    for (int i = 0; i < N; i++) z[i] = (argc > 4 + NPAR + i) ? atof(argv[4 + NPAR + i]) : 0.0;
    for (int i = 0; i < N && M == N; i++) z[N + i * M + i] = 1.0;
    deriv(z, k1);
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    for (long s = 0; s < nsteps; s++) {
        for (int i = 0; i < dim; i++) tmp[i] = z[i] + 0.5 * h * k1[i];
        deriv(tmp, k2);
        for (int i = 0; i < dim; i++) tmp[i] = z[i] + 0.5 * h * k2[i];
        deriv(tmp, k3);
        for (int i = 0; i < dim; i++) tmp[i] = z[i] + h * k3[i];
        deriv(tmp, k4);
        for (int i = 0; i < dim; i++) z[i] = z[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        deriv(z, k1);
    }
    clock_gettime(CLOCK_MONOTONIC, &t1);
    double ns = ((t1.tv_sec - t0.tv_sec) * 1e9 + (t1.tv_nsec - t0.tv_nsec)) / (double)nsteps;
    printf("%.3f", ns);
    for (int i = 0; i < N; i++) printf(" %.17g", z[i]);
    printf("\n");
    return 0;
}
