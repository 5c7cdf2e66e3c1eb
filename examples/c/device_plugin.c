/*
 * device_plugin.c: a device plugin for `haptic-iss run --device c`. The shared library
 * exports one function, hiss_device_plugin, which fills the four callbacks of
 * haptic_iss.h; the CLI loads it, runs its real-time loop (deadlines, watchdog, force
 * limit, clean stop, statistics, CSV log) and calls the callbacks on the loop thread.
 * Here the device is the fake SDK of fake_sdk.h; with a real SDK the callbacks are the
 * one or two calls each that runtime_device.c lists.
 *
 * --device-args is a string the plugin reads as it likes; here "hand_force_n=F" sets
 * the hand's force (default 2 N). On close the plugin prints its final state to
 * stderr, as "plugin closed position_m=... last_force_n=...".
 *
 * Build (from the repository root) and run:
 *   cc -std=c99 -shared -fPIC -I crates/ffi/include examples/c/device_plugin.c -lm \
 *      -o libdevice_plugin.so
 *   haptic-iss run --device c --device-lib ./libdevice_plugin.so --scenario paper \
 *      --duration-s 1.5 --rate-hz 1000
 */
#include "fake_sdk.h"
#include "haptic_iss.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static FakeSdk sdk = {0.285, 5.0, 2.0, 0.0, 0.0, 0.0, 0.0, 0, 0, 0.0};

static void plugin_close(void *user) {
    dev_close(user);
    fprintf(stderr, "plugin closed position_m=%.9f last_force_n=%.6f\n", sdk.position_m, sdk.last_force_n);
}

int32_t hiss_device_plugin(HissDeviceCallbacks *out, const char *args) {
    const char *key = "hand_force_n=";
    const char *at = args ? strstr(args, key) : NULL;
    if (at) {
        char *end = NULL;
        double f = strtod(at + strlen(key), &end);
        if (end == at + strlen(key) || !isfinite(f)) {
            return 1; /* not a number: the CLI reports the code */
        }
        sdk.hand_force_n = f;
    }
    out->user = &sdk;
    out->open = dev_open;
    out->read = dev_read;
    out->write = dev_write;
    out->close = plugin_close;
    return 0;
}
