/* A hand-written C loop of the helical pair (MODEL.md; the equations of
 * src/model/helical.rs): fixed-step classical RK4 of the 10 states with one
 * tangent vector (the Jacobian-vector product with the slope of the gap
 * function at each stage), the mesh forcing tabulated over one mesh period
 * at the step's half-step times, the tangent renormalised once per mesh
 * period (Benettin LLE). No switch location: the lower bound a compiled
 * fixed-step loop gives for "one RK4 step with tangent".
 *
 * Usage: helical_rk4 cc cs mu1 mu2 r1y r1z r2y r2z zb1 zb2 zb3 zb4 zeta_m
 *        f_m e0 ea phase kc1 kc2 ks1 ks2 omega steps_per_period periods
 *        repeats
 * Prints: median_ns_per_step lle_per_tau (over `repeats` runs).
 * Built and run by benches/rk4_c.rs. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define N 10

typedef struct {
    double cc, cs, mu[2], tz[4], r2[4], tzm, fm;
} Model;

static inline double gap(double d) { return d > 1.0 ? d - 1.0 : (d < -1.0 ? d + 1.0 : 0.0); }
static inline double slope(double d) { return (d > 1.0 || d < -1.0) ? 1.0 : 0.0; }

/* Field and tangent at (x, v) with forcing (kappa, e, de). */
static inline void field(const Model *m, double kappa, double e, double de, const double *x,
                         const double *v, double *fx, double *fv) {
    double d = m->cc * (x[0] + x[1] - x[3]) + m->cs * (x[2] - x[4]) - e;
    double dr = m->cc * (x[5] + x[6] - x[8]) + m->cs * (x[7] - x[9]) - de;
    double p = kappa * gap(d) + m->tzm * dr;
    double s = kappa * slope(d);
    double dd = m->cc * (v[0] + v[1] - v[3]) + m->cs * (v[2] - v[4]);
    double ddr = m->cc * (v[5] + v[6] - v[8]) + m->cs * (v[7] - v[9]);
    double dp = s * dd + m->tzm * ddr;
    for (int i = 0; i < 5; i++) { fx[i] = x[i + 5]; fv[i] = v[i + 5]; }
    fx[5] = m->fm - m->cc * p;
    fv[5] = -m->cc * dp;
    double ux[4] = {-m->mu[0] * m->cc, -m->mu[0] * m->cs, m->mu[1] * m->cc, m->mu[1] * m->cs};
    for (int k = 0; k < 4; k++) {
        fx[6 + k] = -m->tz[k] * x[6 + k] - m->r2[k] * x[1 + k] + ux[k] * p;
        fv[6 + k] = -m->tz[k] * v[6 + k] - m->r2[k] * v[1 + k] + ux[k] * dp;
    }
}

static double now_s(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

static int cmp(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(int argc, char **argv) {
    if (argc != 26) {
        fprintf(stderr, "usage: see the header of helical_rk4.c (%d arguments given)\n", argc - 1);
        return 2;
    }
    double a[25];
    for (int i = 1; i < 26; i++) a[i - 1] = atof(argv[i]);
    Model m;
    m.cc = a[0]; m.cs = a[1]; m.mu[0] = a[2]; m.mu[1] = a[3];
    for (int k = 0; k < 4; k++) { m.tz[k] = 2.0 * a[8 + k] * a[4 + k]; m.r2[k] = a[4 + k] * a[4 + k]; }
    m.tzm = 2.0 * a[12]; m.fm = a[13];
    double e0 = a[14], ea = a[15], ph = a[16], kc[2] = {a[17], a[18]}, ks[2] = {a[19], a[20]};
    double w = a[21];
    int steps = (int)a[22], periods = (int)a[23], repeats = (int)a[24];
    double T = 2.0 * M_PI / w, h = T / steps;
    int nt = 2 * steps + 1;
    double *tk = malloc(3 * nt * sizeof(double));
    for (int j = 0; j < nt; j++) {
        double t = 0.5 * h * j, kap = 1.0;
        for (int n = 0; n < 2; n++) kap += kc[n] * cos((n + 1) * w * t) + ks[n] * sin((n + 1) * w * t);
        tk[3 * j] = kap; tk[3 * j + 1] = e0 + ea * sin(w * t + ph); tk[3 * j + 2] = ea * w * cos(w * t + ph);
    }
    /* Static equilibrium (helical.rs static_equilibrium). */
    double p0 = m.fm / m.cc;
    double y1 = -m.mu[0] * m.cc * p0 / m.r2[0], z1 = -m.mu[0] * m.cs * p0 / m.r2[1];
    double y2 = m.mu[1] * m.cc * p0 / m.r2[2], z2 = m.mu[1] * m.cs * p0 / m.r2[3];
    double delta = p0 > 0 ? p0 + 1.0 : (p0 < 0 ? p0 - 1.0 : 0.0);
    double x0[N] = {(delta + e0 - m.cs * (z1 - z2)) / m.cc - y1 + y2, y1, z1, y2, z2, 0, 0, 0, 0, 0};
    double *times = malloc(repeats * sizeof(double));
    double lle = 0.0;
    for (int r = 0; r < repeats; r++) {
        double x[N], v[N], k1[N], k2[N], k3[N], k4[N], l1[N], l2[N], l3[N], l4[N], xs[N], vs[N];
        memcpy(x, x0, sizeof x);
        for (int i = 0; i < N; i++) v[i] = 1.0 / sqrt((double)N);
        double logsum = 0.0, t0 = now_s();
        for (int per = 0; per < periods; per++) {
            for (int s = 0; s < steps; s++) {
                const double *f0 = tk + 3 * (2 * s), *fh = tk + 3 * (2 * s + 1), *f1 = tk + 3 * (2 * s + 2);
                field(&m, f0[0], f0[1], f0[2], x, v, k1, l1);
                for (int i = 0; i < N; i++) { xs[i] = x[i] + 0.5 * h * k1[i]; vs[i] = v[i] + 0.5 * h * l1[i]; }
                field(&m, fh[0], fh[1], fh[2], xs, vs, k2, l2);
                for (int i = 0; i < N; i++) { xs[i] = x[i] + 0.5 * h * k2[i]; vs[i] = v[i] + 0.5 * h * l2[i]; }
                field(&m, fh[0], fh[1], fh[2], xs, vs, k3, l3);
                for (int i = 0; i < N; i++) { xs[i] = x[i] + h * k3[i]; vs[i] = v[i] + h * l3[i]; }
                field(&m, f1[0], f1[1], f1[2], xs, vs, k4, l4);
                for (int i = 0; i < N; i++) {
                    x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
                    v[i] += h / 6.0 * (l1[i] + 2.0 * l2[i] + 2.0 * l3[i] + l4[i]);
                }
            }
            double nv = 0.0;
            for (int i = 0; i < N; i++) nv += v[i] * v[i];
            nv = sqrt(nv);
            logsum += log(nv);
            for (int i = 0; i < N; i++) v[i] /= nv;
        }
        times[r] = (now_s() - t0) / ((double)periods * steps) * 1e9;
        lle = logsum / (periods * T);
        if (!isfinite(x[0])) { fprintf(stderr, "diverged\n"); return 1; }
    }
    qsort(times, repeats, sizeof(double), cmp);
    printf("%.6f %.9e\n", times[repeats / 2], lle);
    free(tk); free(times);
    return 0;
}
