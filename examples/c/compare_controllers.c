/*
 * compare_controllers.c: comparing every stabilizer in simulation from C before
 * touching the hardware (docs/SIMULATOR.md). hiss_simulate runs a scenario (a
 * built-in name or a scenario TOML file: device, wall, operator, loop faults) with one
 * controller designed as the scenario designs it, and returns the run's metrics: the
 * numbers of `haptic-iss simulate --scenario S --controller K --json`.
 *
 * The scenario is the paper's (Omega.7, Hunt-Crossley wall, a hand pressing to 10 N),
 * or argv[1]. A last run shows the error path: an unknown scenario is refused.
 *
 * Output: key=value lines, read by crates/ffi/tests/c_example.rs.
 *
 * Build (from the repository root, after `cargo build -p haptic-iss-ffi`):
 *   cc -std=c99 -Wall -Wextra -I crates/ffi/include examples/c/compare_controllers.c \
 *      target/debug/libhaptic_iss_ffi.a -lm -lpthread -ldl -o compare_controllers
 */
#include "haptic_iss.h"

#include <stdio.h>

static const char *verdict_name(int32_t v) {
    switch (v) {
    case HISS_VERDICT_STABLE:
        return "stable";
    case HISS_VERDICT_UNSTABLE:
        return "unstable";
    default:
        return "diverged";
    }
}

int main(int argc, char **argv) {
    const char *scenario = argc > 1 ? argv[1] : "paper";
    char err[256];
    char kind[32];
    for (size_t i = 0; i < hiss_controller_kind_count(); i++) {
        if (hiss_controller_kind_name(i, kind, sizeof kind) != HISS_STATUS_OK) {
            return 1;
        }
        HissSimulation run;
        if (hiss_simulate(scenario, kind, &run, err, sizeof err) != HISS_STATUS_OK) {
            fprintf(stderr, "%s: %s\n", kind, err);
            return 1;
        }
        printf("run kind=%s verdict=%s samples=%llu rmse_n=%.17g max_error_n=%.17g energy_j=%.17g "
               "max_penetration_m=%.17g violations=%llu\n",
               kind, verdict_name(run.verdict), (unsigned long long)run.samples, run.force_rmse_n,
               run.force_max_error_n, run.stored_energy_j, run.max_penetration_m,
               (unsigned long long)run.certificate_violations);
    }
    HissSimulation unused;
    enum HissStatus st = hiss_simulate("no-such-scenario", "c2", &unused, err, sizeof err);
    printf("simulate_bad_scenario status=%d message=%s\n", (int)st, err);
    return 0;
}
