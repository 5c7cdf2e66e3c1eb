/*
 * discretize.c: the frequency-domain analyses from C (docs/ANALYSIS.md): the
 * sampler/hold's Pade model discretized with the zero-order hold (paper Table 2), the
 * Bode data of that H(z), the hold's Taylor coefficients H(0), H'(0), H''(0) (eq 33)
 * without and with the exact FOH inverse, and the ISS region map of conditions I-IV on
 * Fig 12's axes (the CLI's `region` CSV), sized by a first call without a buffer.
 * A last call shows the error path: a prewarp frequency with the zero-order hold.
 *
 * Output: key=value lines, read by crates/ffi/tests/c_example.rs.
 *
 * Build (from the repository root, after `cargo build -p haptic-iss-ffi`):
 *   cc -std=c99 -Wall -Wextra -I crates/ffi/include examples/c/discretize.c \
 *      target/debug/libhaptic_iss_ffi.a -lm -lpthread -ldl -o discretize
 */
#include "haptic_iss.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

int main(void) {
    char err[256];
    const double period_s = 0.002;

    /* c2d: NULL model = the Pade model 1/(T/2 s + 1). */
    double num[4], den[4];
    HissC2d c2d;
    if (hiss_c2d(NULL, period_s, HISS_C2D_ZOH, 0.0, num, den, 4, &c2d, err, sizeof err) != HISS_STATUS_OK) {
        fprintf(stderr, "c2d: %s\n", err);
        return 1;
    }
    printf("c2d num_last=%.17g den0=%.17g den1=%.17g dc_gain=%.17g\n", num[c2d.num_len - 1], den[0], den[1],
           c2d.dc_gain);

    /* Bode of that H(z) at DC and at a tenth of Nyquist. */
    const double f[2] = {0.0, 25.0};
    double mag[2], phase[2];
    HissTransferFunction h = {num, c2d.num_len, den, c2d.den_len};
    if (hiss_bode(&h, period_s, f, 2, mag, phase, err, sizeof err) != HISS_STATUS_OK) {
        fprintf(stderr, "bode: %s\n", err);
        return 1;
    }
    printf("bode f_hz=%.17g magnitude_db=%.17g phase_deg=%.17g\n", f[1], mag[1], phase[1]);
    printf("bode_dc magnitude_db=%.17g\n", mag[0]);

    /* H(0), H'(0), H''(0) of the hold, plain and with the exact FOH inverse. */
    HissCompensator none = {HISS_COMPENSATOR_NONE, 0.0, 0.0, 0.0};
    HissCompensator foh = {HISS_COMPENSATOR_EXACT_FOH, 0.0, 0.0, 0.0};
    HissHoldTaylor plain, compensated;
    if (hiss_hold_taylor(period_s, &none, &plain, err, sizeof err) != HISS_STATUS_OK ||
        hiss_hold_taylor(period_s, &foh, &compensated, err, sizeof err) != HISS_STATUS_OK) {
        fprintf(stderr, "hold_taylor: %s\n", err);
        return 1;
    }
    printf("hold none_hprime_s=%.17g none_hsecond_s2=%.17g foh_hprime_s=%.17g\n", plain.hprime_s,
           plain.hsecond_s2, compensated.hprime_s);

    /* The region map: the size first, then the cells. */
    HissRegionRequest request;
    hiss_region_request_default(&request);
    request.resolution = 60;
    HissRegionGrid grid;
    size_t cells_len = 0;
    if (hiss_region_map(&request, NULL, 0, &grid, &cells_len, err, sizeof err) != HISS_STATUS_BUFFER_TOO_SMALL) {
        fprintf(stderr, "region size: %s\n", err);
        return 1;
    }
    HissConditions *cells = malloc(cells_len * sizeof *cells);
    if (cells == NULL ||
        hiss_region_map(&request, cells, cells_len, &grid, &cells_len, err, sizeof err) != HISS_STATUS_OK) {
        fprintf(stderr, "region: %s\n", err);
        return 1;
    }
    /* The largest stiffness of the ISS region on the row nearest to zero rate. */
    size_t row = grid.nr / 2;
    double k_max_inside = 0.0;
    for (size_t i = 0; i < grid.nk; i++) {
        if (cells[row * grid.nk + i].iss) {
            k_max_inside = grid.k_min_n_per_m + (i + 0.5) * (grid.k_max_n_per_m - grid.k_min_n_per_m) / grid.nk;
        }
    }
    printf("region cells=%zu nk=%zu nr=%zu iss_fraction=%.17g k_max_inside_n_per_m=%.17g\n", cells_len, grid.nk,
           grid.nr, grid.iss_fraction, k_max_inside);
    free(cells);

    /* The error path. */
    HissStatus s = hiss_c2d(NULL, period_s, HISS_C2D_ZOH, 50.0, num, den, 4, &c2d, err, sizeof err);
    printf("refused status=%d message=%s\n", (int)s, err);
    return 0;
}
