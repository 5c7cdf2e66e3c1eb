/*
 * runtime_device.c: a device SDK plugged into the haptic-iss real-time loop through
 * four C callbacks (open / read / write / close). The loop thread, its deadlines, the
 * watchdog, the force limit and the clean stop are the runtime's; the driver only
 * says how to read a position and apply a force.
 *
 * With a real SDK each callback is one or two calls, e.g. for Force Dimension:
 *   open:  dhdOpen();                         read:  dhdGetPosition(&px, &py, &pz);
 *   write: dhdSetForce(0.0, 0.0, -force_n);   close: dhdSetForce(0, 0, 0); dhdClose();
 * (OpenHaptics: hdGetDoublev(HD_CURRENT_POSITION, p) / hdSetDoublev(HD_CURRENT_FORCE, f);
 * Falcon: libnifalcon's getPosition / setForce.) Here a fake SDK stands in: one axis of
 * the Omega.7, a mass-damper m = 0.285 kg, b = 5 N s/m (device and a grasping hand),
 * pushed into the wall by the hand with a constant 2 N, the commanded force held over
 * each period and integrated in closed form.
 *
 * The loop runs C2 at 1 kHz for 1.5 s on the paper's Hunt-Crossley wall; after 0.3 s
 * the main thread swaps in a linear 1000 N/m wall while the loop runs. At rest the
 * wall balances the hand: 1000 x = 2 N, x = 2 mm (the Hunt-Crossley wall would hold
 * it at (2/5000)^(2/3) = 5.43 mm).
 *
 * Output: key=value lines, read by crates/ffi/tests/c_device.rs.
 *
 * Build (from the repository root, after `cargo build -p haptic-iss-ffi`):
 *   cc -std=c99 -Wall -Wextra -I crates/ffi/include examples/c/runtime_device.c \
 *      target/debug/libhaptic_iss_ffi.a -lm -lpthread -ldl -o runtime_device
 */
#define _POSIX_C_SOURCE 199309L
#include "fake_sdk.h"
#include "haptic_iss.h"

#include <math.h>
#include <stdio.h>
#include <time.h>

static void sleep_s(double s) {
    struct timespec ts;
    ts.tv_sec = (time_t)s;
    ts.tv_nsec = (long)((s - (double)ts.tv_sec) * 1e9);
    nanosleep(&ts, NULL);
}

int main(void) {
    FakeSdk sdk = {0.285, 5.0, 2.0, 0.0, 0.0, 0.0, 0.0, 0, 0, 0.0};
    HissDeviceCallbacks device = {&sdk, dev_open, dev_read, dev_write, dev_close};
    HissLoopConfig config;
    HissControllerSpec spec;
    HissWall wall;
    HissLoop *loop = NULL;
    HissLoopStats stats;
    char err[256];
    int ok = 1;

    hiss_loop_config_default(&config);
    config.rate_hz = 1000.0;
    config.duration_s = 1.5;
    config.force_limit_n = 12.0;
    /* Generous: this example also runs on loaded CI machines. */
    config.watchdog_periods = 1000.0;
    hiss_controller_spec_default(&spec); /* C2 for the Omega.7 */
    spec.period_s = 1.0 / config.rate_hz;
    hiss_wall_default(&wall); /* Hunt-Crossley k_e = 5000, b_e = 100, n = 1.5 */

    /* A bad rate is refused with a message naming it. */
    config.rate_hz = 20000.0;
    HissStatus st = hiss_loop_start(&config, &device, &spec, &wall, &loop, err, sizeof err);
    printf("error_path status=%d null_handle=%d message=%s\n", (int)st, loop == NULL, err);
    config.rate_hz = 1000.0;

    /* So is a spin as long as the period (a negative spin_us keeps the default). */
    config.spin_us = 1e6 / config.rate_hz;
    st = hiss_loop_start(&config, &device, &spec, &wall, &loop, err, sizeof err);
    printf("spin_error status=%d null_handle=%d message=%s\n", (int)st, loop == NULL, err);
    config.spin_us = -1.0;

    st = hiss_loop_start(&config, &device, &spec, &wall, &loop, err, sizeof err);
    if (st != HISS_STATUS_OK) {
        printf("start_failed status=%d message=%s\n", (int)st, err);
        return 1;
    }
    sleep_s(0.3);
    wall.environment.kind = HISS_ENVIRONMENT_LINEAR;
    wall.environment.stiffness = 1000.0;
    wall.environment.damping = 0.0;
    st = hiss_loop_set_wall(loop, &wall, err, sizeof err);
    if (st != HISS_STATUS_OK) {
        printf("set_wall_failed status=%d message=%s\n", (int)st, err);
        ok = 0;
    }
    hiss_loop_stats(loop, &stats);
    printf("running samples=%llu running=%d realtime=%d stop_reason=%d\n", (unsigned long long)stats.samples,
           stats.running, stats.realtime, stats.stop_reason);
    ok = ok && stats.stop_reason == HISS_STOP_RUNNING;
    st = hiss_loop_wait(loop, &stats); /* frees the handle */
    printf("finished status=%d samples=%llu wall_changes=%llu watchdog_trips=%llu fault=%d achieved_rate_hz=%.3f "
           "jitter_p99_us=%.1f deadline_misses=%llu stop_reason=%d max_read_ns=%llu stepped_samples=%llu\n",
           (int)st, (unsigned long long)stats.samples, (unsigned long long)stats.wall_changes,
           (unsigned long long)stats.watchdog_trips, stats.fault, stats.achieved_rate_hz, stats.jitter_p99_us,
           (unsigned long long)stats.deadline_misses, stats.stop_reason, (unsigned long long)stats.max_read_ns,
           (unsigned long long)stats.stepped_samples);
    /* The loop ran its 1500 samples: stopped by its duration, not by the device. */
    ok = ok && stats.stop_reason == HISS_STOP_DURATION && stats.max_read_ns > 0;
    printf("device opened=%d closed=%d position_m=%.9f velocity_m_per_s=%.3e last_force_n=%.6f\n", sdk.opened,
           sdk.closed, sdk.position_m, sdk.velocity_m_per_s, sdk.last_force_n);
    /* The clean stop wrote 0 N last; the rendered force before it balanced the hand. */
    ok = ok && st == HISS_STATUS_OK && stats.samples == 1500 && stats.wall_changes == 1 && sdk.closed &&
         sdk.last_force_n == 0.0 && fabs(sdk.position_m - 0.002) < 2e-5;
    printf("result ok=%d\n", ok);
    return ok ? 0 : 1;
}
