/*
 * identify_device.c: identifying a device from C before rendering on it (paper
 * section V, docs/IDENTIFICATION.md), then building a controller for what was found.
 *
 * 1. hiss_chirp gives the excitation (the paper's 0.1 -> 30 Hz, 1.5 N linear chirp at
 *    1 kHz, here swept over 10 s instead of 20), one force per sample of the force loop.
 * 2. The loop plays each force on the device for one period and logs the time, the
 *    force and the position it reads, through the device callbacks of fake_sdk.h (the
 *    ones `haptic-iss run --device c` drives): its device is a mass-damper
 *    m = 0.285 kg, b = 5 N s/m without friction, the held force integrated in closed
 *    form; a real program calls its vendor's SDK there.
 * 3. hiss_identify fits m_d, b_d, f_c (eq 40) to the log.
 * 4. The identified device goes into the controller spec: a C2 controller built for it.
 *
 * A last part shows the error path: a log with a NaN force is refused, naming the
 * sample.
 *
 * Output: key=value lines, read by crates/ffi/tests/c_example.rs.
 *
 * Build (from the repository root, after `cargo build -p haptic-iss-ffi`):
 *   cc -std=c99 -Wall -Wextra -I crates/ffi/include examples/c/identify_device.c \
 *      target/debug/libhaptic_iss_ffi.a -lm -lpthread -ldl -o identify_device
 */
#include "fake_sdk.h"

#include <stdio.h>
#include <stdlib.h>

int main(void) {
    char err[256];
    HissChirp chirp;
    hiss_chirp_default(&chirp);
    chirp.duration_s = 10.0;

    /* The size first, then the forces. */
    size_t n = 0;
    if (hiss_chirp(&chirp, NULL, 0, &n, err, sizeof err) != HISS_STATUS_BUFFER_TOO_SMALL) {
        fprintf(stderr, "chirp size: %s\n", err);
        return 1;
    }
    double *force_n = malloc(n * sizeof *force_n);
    double *time_s = malloc(n * sizeof *time_s);
    double *position_m = malloc(n * sizeof *position_m);
    if (!force_n || !time_s || !position_m) {
        fprintf(stderr, "out of memory\n");
        return 1;
    }
    if (hiss_chirp(&chirp, force_n, n, &n, err, sizeof err) != HISS_STATUS_OK) {
        fprintf(stderr, "chirp: %s\n", err);
        return 1;
    }

    /* Play and log: the position read at t_n, then the force held from t_n on. The fake
     * SDK's force pushes out of the wall (m v' = F_hand - F - b v), so the chirp's force
     * along the axis is commanded with its sign turned. */
    FakeSdk dev = {.mass_kg = 0.285, .damping_ns_per_m = 5.0, .hand_force_n = 0.0};
    if (dev_open(&dev, 1.0 / chirp.rate_hz) != HISS_DEVICE_OK) {
        fprintf(stderr, "device open failed\n");
        return 1;
    }
    for (size_t i = 0; i < n; i++) {
        if (dev_read(&dev, &position_m[i], &time_s[i]) != HISS_DEVICE_OK ||
            dev_write(&dev, -force_n[i], 0.0) != HISS_DEVICE_OK) {
            fprintf(stderr, "device i/o failed at sample %zu\n", i);
            return 1;
        }
    }
    dev_close(&dev);
    printf("chirp samples=%zu first_force_n=%.17g\n", n, force_n[0]);

    HissIdentifyOptions options;
    hiss_identify_options_default(&options); /* equation error, the library's filter */
    HissIdentification id;
    HissStatus st = hiss_identify(time_s, force_n, position_m, n, &options, &id, err, sizeof err);
    if (st != HISS_STATUS_OK) {
        fprintf(stderr, "identify: %s: %s\n", hiss_status_name(st), err);
        return 1;
    }
    printf("identified mass_kg=%.17g damping_ns_per_m=%.17g coulomb_n=%.17g relative_error=%.17g "
           "poor_fit=%d device_valid=%d rate_hz=%.17g cutoff_hz=%.17g\n",
           id.fitted.mass_kg, id.fitted.damping_ns_per_m, id.fitted.coulomb_n, id.relative_error, id.poor_fit ? 1 : 0,
           id.device_valid ? 1 : 0, 1.0 / id.period_s, id.cutoff_hz);
    if (!id.device_valid) {
        fprintf(stderr, "the fit is not a physical device\n");
        return 1;
    }

    /* A controller for the identified device. */
    HissControllerSpec spec;
    hiss_controller_spec_default(&spec);
    spec.device = id.device;
    spec.period_s = id.period_s;
    HissController *c2 = NULL;
    st = hiss_controller_new(&spec, &c2, err, sizeof err);
    if (st != HISS_STATUS_OK) {
        fprintf(stderr, "controller: %s: %s\n", hiss_status_name(st), err);
        return 1;
    }
    char name[32];
    hiss_controller_name(c2, name, sizeof name);
    printf("controller name=%s mass_kg=%.17g\n", name, spec.device.mass_kg);
    hiss_controller_destroy(c2);

    /* The error path: a NaN in the log. */
    force_n[5] = NAN;
    st = hiss_identify(time_s, force_n, position_m, n, NULL, &id, err, sizeof err);
    printf("identify_bad_log status=%d message=%s\n", (int)st, err);

    free(force_n);
    free(time_s);
    free(position_m);
    return 0;
}
