/* Plain-C reference of brakelib's fixed-step RK4 tangent loop for the brake model
 * (eqs. 1-5 + variational equations, n = 4, m = 4 tangent vectors: 20-dim system).
 * Same arithmetic as brakelib.integrate.rk4_step / deriv and brakelib.model.rhs / jac,
 * operation for operation, and the same libm calls per derivative evaluation as the
 * numba build: rhs 1 tanh + 1 cosh, jac 2 tanh + 1 cosh (LLVM merges the repeated
 * tanh(alpha z) and cosh(beta z) of mu and dmu in jac; gcc only merges tanh unless
 * -fno-math-errno, so jac computes cosh(beta z) once explicitly, keeping the
 * (1 - mu_k) / cosh and 1 / cosh roundings of brakelib.friction).
 * Usage: lyap M N_STEPS DT P0 .. P17 [Y0 .. Y3]   (packed parameters of brakelib.model.pack)
 * Prints: ns_per_step and the final state (to check agreement with numba).
 * Build: gcc -O3 -march=native -ffp-contract=off -o build/lyap lyap.c -lm (bench.py).
 * -ffp-contract=off: gcc's default (fast) fuses a*b+c into FMA instructions, which
 * numba (LLVM without fastmath) does not; with it off the C and numba final states
 * agree bit for bit. */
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
    /* mu_f(zeta) and dmu_f(zeta) with cosh(beta zeta) evaluated once */
    double th = tanh(P[AL] * zeta), ch = cosh(P[BE] * zeta), sech = 1.0 / ch;
    double mu = P[MUS] * th * (P[MUK] + (1.0 - P[MUK]) / ch);
    double dmu = P[MUS] * (P[AL] * (1.0 - th * th) * (P[MUK] + (1.0 - P[MUK]) * sech)
                           - th * (1.0 - P[MUK]) * P[BE] * sech * tanh(P[BE] * zeta));
    double load = P[NN] + fn, ma = P[MA], mb = P[MB];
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
/* dz/dt for z = [y, Q] (Q N x m row-major); m is a compile-time constant where
 * run() is instantiated with one (as numba specialises on the literal n, m). */
static inline __attribute__((always_inline)) void deriv(const double *z, double *out, int m) {
    double J[N][N];
    rhs(z, out);
    if (m > 0) {
        jac(z, J);
        for (int i = 0; i < N; i++)
            for (int k = 0; k < m; k++) {
                double s = 0.0;
                for (int j = 0; j < N; j++) s += J[i][j] * z[N + j * m + k];
                out[N + i * m + k] = s;
            }
    }
}
#define DIM (N + N * N)
/* brakelib.integrate.rk4_step, nsteps times; ws rows as in numba: k1..k4, tmp, old, fold */
static inline __attribute__((always_inline)) void run(double *z, double h, long nsteps, int m) {
    int dim = N + N * m;
    double k1[DIM] = {0}, k2[DIM] = {0}, k3[DIM] = {0}, k4[DIM] = {0}, tmp[DIM] = {0}, old[DIM], fold[DIM];
    deriv(z, k1, m);
    for (long s = 0; s < nsteps; s++) {
        for (int i = 0; i < dim; i++) tmp[i] = z[i] + 0.5 * h * k1[i];
        deriv(tmp, k2, m);
        for (int i = 0; i < dim; i++) tmp[i] = z[i] + 0.5 * h * k2[i];
        deriv(tmp, k3, m);
        for (int i = 0; i < dim; i++) tmp[i] = z[i] + h * k3[i];
        deriv(tmp, k4, m);
        for (int i = 0; i < dim; i++) {
            old[i] = z[i];
            fold[i] = k1[i];
            z[i] = z[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        deriv(z, k1, m);
    }
    __asm__ volatile("" : : "r"(old), "r"(fold) : "memory"); /* keep the copies, as numba's ws[8], ws[9] */
}
static __attribute__((noinline)) void run4(double *z, double h, long n) { run(z, h, n, 4); }
static __attribute__((noinline)) void run0(double *z, double h, long n) { run(z, h, n, 0); }
static __attribute__((noinline)) void runm(double *z, double h, long n, int m) { run(z, h, n, m); }
int main(int argc, char **argv) {
    if (argc < 4 + NPAR) { fprintf(stderr, "usage: lyap M N_STEPS DT P0..P17 [Y0..Y3]\n"); return 2; }
    int m = atoi(argv[1]);
    long nsteps = atol(argv[2]);
    double h = atof(argv[3]);
    if (m < 0 || m > N) { fprintf(stderr, "M must be 0..%d\n", N); return 2; }
    for (int i = 0; i < NPAR; i++) P[i] = atof(argv[4 + i]);
    double z[DIM];
    for (int i = 0; i < DIM; i++) z[i] = 0.0;
    for (int i = 0; i < N; i++) z[i] = (argc > 4 + NPAR + i) ? atof(argv[4 + NPAR + i]) : 0.0;
    for (int i = 0; i < N && m == N; i++) z[N + i * m + i] = 1.0;
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    if (m == 4) run4(z, h, nsteps);
    else if (m == 0) run0(z, h, nsteps);
    else runm(z, h, nsteps, m);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    double ns = ((t1.tv_sec - t0.tv_sec) * 1e9 + (t1.tv_nsec - t0.tv_nsec)) / (double)nsteps;
    printf("%.3f", ns);
    for (int i = 0; i < N; i++) printf(" %.17g", z[i]);
    printf("\n");
    return 0;
}
