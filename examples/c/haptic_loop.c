/*
 * haptic_loop.c: a 1 kHz haptic loop skeleton in the style of a device SDK
 * (Force Dimension's dhdGetPosition / dhdSetForce, CHAI3D's hapticsLoop), with a
 * simulated device in place of the real one, driving haptic-iss controllers
 * through the C ABI.
 *
 * The fake device is the paper's Omega.7 z axis, a mass-damper
 * m_d = 0.285 kg, b_d = 0.739 N s/m (eq 40 without friction), integrated at 20 kHz
 * between the 1 kHz samples (zero-order hold of the commanded force). The operator
 * pushes it into a Hunt-Crossley wall (k_e = 5000, b_e = 100, n = 1.5, eq 44) with a
 * force that ramps to 2 N in 0.2 s and is then held. At rest in contact the wall
 * balances the operator: 5000 x^1.5 = 2 N, x = (2/5000)^(2/3) = 5.429 mm.
 *
 * A third part runs the 3-axis controller on a press along z only and checks that
 * x and y stay at exactly zero force.
 *
 * Before the loop, the start-up analyses choose a wall stiffness for the device: the
 * exact Z-width of the pass-through loop (hiss_zwidth), the stiffness budget with its
 * recommended cap (hiss_budget) and the sampled-loop certificate
 * (hiss_sampled_certificate).
 *
 * Output: key=value lines, read by crates/ffi/tests/c_example.rs.
 *
 * Build (from the repository root, after `cargo build -p haptic-iss-ffi`):
 *   cc -std=c99 -Wall -Wextra -I crates/ffi/include examples/c/haptic_loop.c \
 *      target/debug/libhaptic_iss_ffi.a -lm -lpthread -ldl -o haptic_loop
 */
#include "haptic_iss.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#define LOOP_RATE_HZ 1000.0
#define SUBSTEPS 20
#define DURATION_S 6.0

/* ---- fake device: the part a real SDK provides ------------------------- */
typedef struct {
    double mass_kg;
    double damping_ns_per_m;
    double position_m; /* penetration into the wall (positive inside) */
    double velocity_m_per_s;
    double commanded_force_n; /* positive pushes out of the wall */
    double time_s;
} FakeDevice;

static void fake_device_open(FakeDevice *d) {
    d->mass_kg = 0.285;
    d->damping_ns_per_m = 0.739;
    d->position_m = -0.002; /* starts 2 mm in front of the wall */
    d->velocity_m_per_s = 0.0;
    d->commanded_force_n = 0.0;
    d->time_s = 0.0;
}

static void fake_device_get_position(const FakeDevice *d, double *position_m, double *velocity_m_per_s) {
    *position_m = d->position_m;
    *velocity_m_per_s = d->velocity_m_per_s;
}

static void fake_device_set_force(FakeDevice *d, double force_n) { d->commanded_force_n = force_n; }

static double operator_force_n(double time_s) { return time_s < 0.2 ? 2.0 * time_s / 0.2 : 2.0; }

/* Advances the device by one loop period (semi-implicit Euler at SUBSTEPS per period). */
static void fake_device_advance(FakeDevice *d, double period_s) {
    const double h = period_s / SUBSTEPS;
    for (int i = 0; i < SUBSTEPS; ++i) {
        double f = operator_force_n(d->time_s) - d->commanded_force_n - d->damping_ns_per_m * d->velocity_m_per_s;
        d->velocity_m_per_s += h * f / d->mass_kg;
        d->position_m += h * d->velocity_m_per_s;
        d->time_s += h;
    }
}

/* ---- the virtual environment ------------------------------------------ */
static double hunt_crossley_n(double x_m, double v_m_per_s) {
    if (x_m <= 0.0) return 0.0;
    double xn = pow(x_m, 1.5);
    double f = 5000.0 * xn + 100.0 * xn * v_m_per_s;
    return f > 0.0 ? f : 0.0;
}

/* Runs the loop with one controller kind; returns 0 on success. */
static int run_loop(const char *kind) {
    char err[256];
    HissControllerSpec spec;
    hiss_controller_spec_default(&spec);
    spec.kind = kind;
    spec.period_s = 1.0 / LOOP_RATE_HZ;
    HissController *ctrl = NULL;
    HissStatus st = hiss_controller_new(&spec, &ctrl, err, sizeof err);
    if (st != HISS_STATUS_OK) {
        fprintf(stderr, "hiss_controller_new(%s): %s: %s\n", kind, hiss_status_name(st), err);
        return 1;
    }
    FakeDevice dev;
    fake_device_open(&dev);
    const long steps = (long)(DURATION_S * LOOP_RATE_HZ);
    double max_force_n = 0.0, last_force_n = 0.0, sum_last_s_n = 0.0;
    long contact_steps = 0, last_s_steps = 0;
    for (long n = 0; n < steps; ++n) {
        /* 1. read the device */
        HissSample s;
        fake_device_get_position(&dev, &s.position_m, &s.velocity_m_per_s);
        /* 2. the environment force at the device position */
        s.env_force_n = hunt_crossley_n(s.position_m, s.velocity_m_per_s);
        /* 3. the controller: never allocates, never panics */
        double force_n = 0.0;
        st = hiss_controller_step(ctrl, &s, &force_n);
        if (st != HISS_STATUS_OK) {
            fprintf(stderr, "step: %s\n", hiss_status_name(st));
            hiss_controller_destroy(ctrl);
            return 1;
        }
        /* 4. command the device and wait for the next period */
        fake_device_set_force(&dev, force_n);
        fake_device_advance(&dev, spec.period_s);
        if (fabs(force_n) > max_force_n) max_force_n = fabs(force_n);
        if (force_n > 0.0) ++contact_steps;
        last_force_n = force_n;
        if (n >= steps - (long)LOOP_RATE_HZ) {
            sum_last_s_n += force_n;
            ++last_s_steps;
        }
    }
    HissDiagnostics diag;
    hiss_controller_diagnostics(ctrl, &diag);
    char name[32];
    hiss_controller_name(ctrl, name, sizeof name);
    printf("controller=%s steps=%ld contact_steps=%ld final_force_n=%.6f mean_force_last_s_n=%.6f "
           "final_position_m=%.7f max_force_n=%.6f k_dis_n_per_m=%.3f active_limit=%s nonfinite=%llu\n",
           name, steps, contact_steps, last_force_n, sum_last_s_n / (double)last_s_steps, dev.position_m, max_force_n,
           diag.displayed_stiffness_n_per_m, hiss_active_limit_name(diag.active_limit),
           (unsigned long long)diag.nonfinite_inputs);
    hiss_controller_destroy(ctrl);
    return 0;
}

/* The 3-axis controller on a press along z: x and y must stay at zero force. */
static int run_three_axes(void) {
    char err[256];
    HissControllerSpec spec;
    hiss_controller_spec_default(&spec);
    spec.kind = "c1";
    HissMultiAxis3 *m = NULL;
    if (hiss_multi_axis_new(&spec, &m, err, sizeof err) != HISS_STATUS_OK) {
        fprintf(stderr, "hiss_multi_axis_new: %s\n", err);
        return 1;
    }
    double max_off_axis_n = 0.0, last_z_n = 0.0;
    for (int n = 0; n < 500; ++n) {
        double x = 0.004 * n / 500.0; /* 0 -> 4 mm along z */
        HissSample3 s;
        memset(&s, 0, sizeof s);
        s.penetration_m[2] = x;
        s.env_force_n[2] = hunt_crossley_n(x, 0.0);
        double f[3];
        hiss_multi_axis_step(m, &s, f);
        if (fabs(f[0]) > max_off_axis_n) max_off_axis_n = fabs(f[0]);
        if (fabs(f[1]) > max_off_axis_n) max_off_axis_n = fabs(f[1]);
        last_z_n = f[2];
    }
    printf("multi_axis off_axis_max_n=%.17g z_force_n=%.6f\n", max_off_axis_n, last_z_n);
    hiss_multi_axis_destroy(m);
    return 0;
}

/* Start-up analyses: which wall stiffness can this device render at this period? */
static int run_analyses(void) {
    char err[256];
    HissZwidthRequest zr;
    hiss_zwidth_request_default(&zr); /* pass-through, Omega.7, T = 2 ms, no delay */
    HissZwidth z;
    if (hiss_zwidth(&zr, &z, err, sizeof err) != HISS_STATUS_OK) {
        fprintf(stderr, "zwidth: %s\n", err);
        return 1;
    }
    printf("zwidth controller=%s max_stiffness_n_per_m=%.17g stable=%d iss_alpha_n_per_m=%.17g\n", zr.controller,
           z.max_stiffness_n_per_m, (int)z.has_stable_interval, z.iss_alpha_n_per_m);
    /* Virtual coupling with its passive default coupling: stable for every wall. */
    zr.controller = "vc";
    if (hiss_zwidth(&zr, &z, err, sizeof err) != HISS_STATUS_OK) {
        fprintf(stderr, "zwidth vc: %s\n", err);
        return 1;
    }
    printf("zwidth_vc unbounded=%d vc_stiffness_n_per_m=%.17g\n", isinf(z.max_stiffness_n_per_m) ? 1 : 0,
           z.vc_stiffness_n_per_m);
    zr.controller = "passthrough";
    zr.delay_samples = 51;
    HissStatus st = hiss_zwidth(&zr, &z, err, sizeof err);
    printf("zwidth_bad_delay status=%d message=%s\n", (int)st, err);

    HissBudgetRequest br;
    hiss_budget_request_default(&br);
    HissBudget b;
    if (hiss_budget(&br, &b, err, sizeof err) != HISS_STATUS_OK) {
        fprintf(stderr, "budget: %s\n", err);
        return 1;
    }
    for (size_t i = 0; i < b.criteria_count; ++i) {
        printf("budget criterion=%s kind=%s max_stiffness_n_per_m=%.17g\n", b.criteria[i].name,
               hiss_criterion_kind_name(b.criteria[i].kind), b.criteria[i].max_stiffness_n_per_m);
    }
    printf("budget_recommended criterion=%s max_stiffness_n_per_m=%.17g count=%zu\n", b.recommended_criterion,
           b.recommended_max_stiffness_n_per_m, b.criteria_count);

    HissDevice omega7 = {0.285, 0.739, 0.243};
    HissCompensator none = {HISS_COMPENSATOR_NONE, 0.0, 0.0, 0.0};
    const double k[2] = {100.0, 1.0e9};
    HissSampledRate rates[2];
    HissSampledCertificate c;
    if (hiss_sampled_certificate(&omega7, 0.002, &none, 0, HISS_NORMALIZATION_ENERGY_PER_STIFFNESS, k, rates, 2, &c, err,
                                 sizeof err) != HISS_STATUS_OK) {
        fprintf(stderr, "sampled certificate: %s\n", err);
        return 1;
    }
    printf("sampled static_limit_n_per_m=%.17g zwidth_n_per_m=%.17g certified_100=%d max_rate_100=%.17g "
           "certified_1e9=%d\n",
           c.static_limit_n_per_m, c.zwidth_n_per_m, (int)rates[0].certified, rates[0].max_rate_n_per_m_s,
           (int)rates[1].certified);
    return 0;
}

/* Bad parameters give an error code and a message, not a crash. */
static int run_errors(void) {
    char err[256];
    HissControllerSpec spec;
    hiss_controller_spec_default(&spec);
    spec.device.mass_kg = -1.0;
    HissController *ctrl = NULL;
    HissStatus st = hiss_controller_new(&spec, &ctrl, err, sizeof err);
    printf("bad_mass status=%d handle_null=%d message=%s\n", (int)st, ctrl == NULL, err);
    hiss_controller_spec_default(&spec);
    spec.kind = "c9";
    st = hiss_controller_new(&spec, &ctrl, err, sizeof err);
    printf("bad_kind status=%d message=%s\n", (int)st, err);
    double f = 0.0;
    HissSample s = {0.001, 0.0, 0.1};
    printf("null_handle status=%d\n", (int)hiss_controller_step(NULL, &s, &f));
    return 0;
}

int main(void) {
    printf("haptic_iss version=%s\n", hiss_version());
    /* Controllers are chosen by name; the library lists the kinds it knows. */
    printf("kinds count=%zu names=", hiss_controller_kind_count());
    for (size_t i = 0; i < hiss_controller_kind_count(); ++i) {
        char kind[32];
        hiss_controller_kind_name(i, kind, sizeof kind);
        printf(i ? ",%s" : "%s", kind);
    }
    printf("\n");
    HissDevice omega7 = {0.285, 0.739, 0.243};
    HissCompensator none = {HISS_COMPENSATOR_NONE, 0.0, 0.0, 0.0};
    HissLimits lim;
    char err[256];
    if (hiss_iss_limits(&omega7, 0.002, &none, &lim, err, sizeof err) != HISS_STATUS_OK) {
        fprintf(stderr, "limits: %s\n", err);
        return 1;
    }
    printf("limits alpha_n_per_m=%.4f condition2_limit_n_per_m=%.4f vc_limit_n_per_m=%.4f\n", lim.alpha_n_per_m,
           lim.condition2_limit_n_per_m, lim.vc_limit_n_per_m);
    if (run_analyses() != 0) return 1;
    const char *kinds[] = {"c1", "c2"};
    for (size_t i = 0; i < sizeof kinds / sizeof kinds[0]; ++i) {
        if (run_loop(kinds[i]) != 0) return 1;
    }
    if (run_three_axes() != 0) return 1;
    return run_errors();
}
