/*
 * fake_sdk.h: a stand-in for a vendor's device SDK (one axis of the Omega.7 held by a
 * hand: a mass-damper m = 0.285 kg, b = 5 N s/m pushed into the wall by a constant
 * hand force, the commanded force held over each period and integrated in closed
 * form) and the four callbacks of haptic_iss.h that drive it. Shared by
 * runtime_device.c (a program that starts the loop itself) and device_plugin.c (a
 * plugin that `haptic-iss run --device c` loads).
 */
#ifndef HISS_FAKE_SDK_H
#define HISS_FAKE_SDK_H

#include "haptic_iss.h"

#include <math.h>

/* ---- fake SDK: the part a vendor provides ------------------------------- */
typedef struct {
    double mass_kg, damping_ns_per_m, hand_force_n;
    double position_m, velocity_m_per_s, time_s, period_s;
    int opened, closed;
    double last_force_n;
} FakeSdk;

static int fake_sdk_open(FakeSdk *s, double period_s) {
    s->period_s = period_s;
    s->opened = 1;
    return 0;
}

static int fake_sdk_get_position(const FakeSdk *s, double *position_m) {
    *position_m = s->position_m;
    return 0;
}

/* Holds force_n (pushing out of the wall) for one period: m v' = F_hand - F - b v. */
static int fake_sdk_set_force(FakeSdk *s, double force_n) {
    double a = s->damping_ns_per_m / s->mass_kg, h = s->period_s;
    double u = (s->hand_force_n - force_n) / s->damping_ns_per_m; /* terminal velocity */
    double e = exp(-a * h);
    s->position_m += u * h + (s->velocity_m_per_s - u) * (1.0 - e) / a;
    s->velocity_m_per_s = u + (s->velocity_m_per_s - u) * e;
    s->time_s += h;
    s->last_force_n = force_n;
    return 0;
}

static void fake_sdk_close(FakeSdk *s) { s->closed = 1; }

/* ---- the four callbacks: all the glue a driver needs --------------------- */
static int32_t dev_open(void *user, double period_s) {
    return fake_sdk_open(user, period_s) == 0 ? HISS_DEVICE_OK : -1;
}

static int32_t dev_read(void *user, double *position_m, double *time_s) {
    *time_s = ((FakeSdk *)user)->time_s;
    return fake_sdk_get_position(user, position_m) == 0 ? HISS_DEVICE_OK : -1;
}

static int32_t dev_write(void *user, double force_n, double env_force_n) {
    (void)env_force_n;
    return fake_sdk_set_force(user, force_n) == 0 ? HISS_DEVICE_OK : -1;
}

static void dev_close(void *user) { fake_sdk_close(user); }

#endif /* HISS_FAKE_SDK_H */
