"""Type stubs of haptic_iss._native (the Rust extension). SI units throughout."""

from typing import Any, Dict, List, Literal, Optional, Sequence, Tuple, TypedDict

import numpy as np
import numpy.typing as npt

__version__: str

CompensatorName = Literal["none", "foh", "foh-rounded", "custom"]
BoundaryName = Literal["exact", "linearised", "printed"]  # printed: eqs 41/42, the Omega.7 at 2 ms only
FloatArray = npt.NDArray[np.float64]
# Inputs: any array or sequence numpy converts to float64 (a list, an int array, ...).
ArrayLike = npt.ArrayLike

class BoundaryPoint(TypedDict):
    stiffness_n_per_m: float
    max_rate_n_per_m_s: Optional[float]

Limit = Any  # a float, the string "unbounded" (nothing bounds it) or None (does not exist / apply)

class Limits(TypedDict, total=False):
    """The record of `haptic-iss limits --json` (docs/SCHEMAS.md, `limits`); the sampled
    certificate's record has `static_limit_n_per_m`, `zwidth_n_per_m`, `normalization`,
    `decrease` and rate rows with `min_rate_n_per_m_s` instead of the paper's keys."""
    schema_version: int
    device: Dict[str, float]
    period_s: float
    compensator: str
    delay_samples: int
    certificate: str
    lambda_per_s: Optional[float]
    hprime_s: float
    alpha_n_per_m: Limit
    condition2_limit_n_per_m: Limit
    static_limit_n_per_m: Limit
    condition_b_limit_n_per_m: Limit
    vc_limit_n_per_m: float
    rate_boundary: List[Dict[str, Any]]

def limits(
    *,
    mass_kg: float = 0.285,
    damping_ns_per_m: float = 0.739,
    coulomb_n: float = 0.243,
    period_s: float = 0.002,
    compensator: CompensatorName = "none",
    compensator_coefficients: Optional[Tuple[float, float, float]] = None,
    certificate: Literal["paper", "weighted", "sampled"] = "paper",
    lambda_per_s: Optional[float] = None,
    delay_samples: int = 0,
    stiffness_n_per_m: Sequence[float] = (),
    boundary: BoundaryName = "exact",
    normalization: Literal["energy", "energy-per-stiffness"] = "energy-per-stiffness",
) -> Limits:
    """ISS limits of one loop (device, period, compensator, delay) under one certificate:
    exactly the record of `haptic-iss limits --json` with the same flags."""

def zwidth(
    *,
    controller: str = "passthrough",
    compensator: Optional[Literal["none", "foh", "foh-rounded"]] = None,
    mass_kg: float = 0.285,
    damping_ns_per_m: float = 0.739,
    coulomb_n: float = 0.243,
    period_s: float = 0.002,
    delay_samples: int = 0,
    vc_stiffness_n_per_m: Optional[float] = None,
    vc_damping_ns_per_m: Optional[float] = None,
    wall_damping_ns_per_m: float = 0.0,
    velocity_filter_hz: Optional[float] = None,
) -> Dict[str, Any]:
    """Exact Z-width of the loop `controller` renders a wall through, beside the ISS limits of
    the same loop: exactly the record of `haptic-iss zwidth --json` with the same flags."""

def rate_boundary(
    stiffness_n_per_m: ArrayLike,
    *,
    mass_kg: float = 0.285,
    damping_ns_per_m: float = 0.739,
    coulomb_n: float = 0.243,
    period_s: float = 0.002,
    compensator: CompensatorName = "none",
    compensator_coefficients: Optional[Tuple[float, float, float]] = None,
    boundary: BoundaryName = "exact",
    delay_samples: int = 0,
) -> FloatArray:
    """g(k) (eq 24) or h(k) (eq 37), N/(m s), corrected per docs/ERRATA.md items 1-2; NaN where none.
    With delay_samples (0-4) the loop's H'(0) is that of the hold and compensator minus D*T."""

def region(
    stiffness_n_per_m: ArrayLike,
    rate_n_per_m_s: ArrayLike,
    *,
    mass_kg: float = 0.285,
    damping_ns_per_m: float = 0.739,
    coulomb_n: float = 0.243,
    period_s: float = 0.002,
    compensator: CompensatorName = "none",
    compensator_coefficients: Optional[Tuple[float, float, float]] = None,
    delay_samples: int = 0,
) -> Dict[str, Any]:
    """Conditions I-IV of Table 1 on a grid: keys i, ii, iii, iv (float arrays) and iss
    (bool array), shape (len(rate), len(stiffness)); plus the axes, alpha, condition-II
    limit (as in `limits`: a number, "unbounded", or None when no stiffness is certified)
    and H'(0)."""

def controller_kinds() -> List[str]:
    """Every controller kind name ('passthrough', 'vc', 'c1', 'c2', ...)."""

def controller_options(kind: str) -> List[str]:
    """The keyword options a controller reads ('delay_samples', 'compensator', ...);
    Controller(kind, **options) refuses any other controller option."""

class Controller:
    """A 1-DOF controller. Options (keywords, defaults are the paper's): mass_kg,
    damping_ns_per_m, coulomb_n, period_s, compensator ('foh' | 'foh-rounded' | 'custom'),
    compensator_coefficients, reference ('measured' | 'rendered'), boundary ('exact' |
    'linearised' | 'printed'), rate_start ('zero' | 'first-contact'), force_limit_n, vc_damping_ns_per_m, vc_stiffness_n_per_m, fba_damping_scale (FBA's beta,
    0 < beta <= 1, default 0.5), tdpa_variant ('textbook' | 'held-force'), delay_samples
    (computation delay of the loop, 0..=4: C1's alpha, C2's and C3's caps, C4's ladder),
    encoder_resolution_m, model_tolerance and cap_margin (C4's ladder), environment
    ('hunt-crossley' | 'linear'), environment_params. An option the controller does not
    read (controller_options(kind)) raises ValueError, as on the command line."""

    def __init__(self, kind: str = "c2", **options: Any) -> None: ...
    def step(self, position_m: float, env_force_n: float, velocity_m_per_s: float = 0.0) -> float:
        """One step: the force to command, N (positive pushes out of the wall)."""
    def replay(
        self,
        position_m: ArrayLike,
        env_force_n: ArrayLike,
        velocity_m_per_s: Optional[ArrayLike] = None,
        reset: bool = True,
    ) -> Dict[str, Any]:
        """Vectorised replay: force_n, displayed/rendered/max stiffness, uncompensated
        force, in_contact arrays; active_limit list; nonfinite_inputs count."""
    def reset(self) -> None: ...
    def diagnostics(self) -> Dict[str, Any]: ...
    @property
    def name(self) -> str: ...

class MultiAxis:
    """Three per-axis controllers (per-axis k_dis, paper section V; cross-coupling ignored,
    each axis sign-symmetric). Same options as Controller."""

    def __init__(self, kind: str = "c2", **options: Any) -> None: ...
    def step(
        self,
        penetration_m: Sequence[float],
        env_force_n: Sequence[float],
        velocity_m_per_s: Sequence[float] = (0.0, 0.0, 0.0),
    ) -> FloatArray:
        """One step on x, y, z: the three forces, N."""
    def replay(
        self,
        penetration_m: ArrayLike,
        env_force_n: ArrayLike,
        velocity_m_per_s: Optional[ArrayLike] = None,
        reset: bool = True,
    ) -> FloatArray:
        """Replay over (n, 3) arrays; returns the (n, 3) forces."""
    def reset(self) -> None: ...
    def diagnostics(self) -> List[Dict[str, Any]]: ...

class NormalAxis:
    """One controller along the unit normal of a tilted wall (x_n = p.n, F_n = F_e.n);
    the tangential part of F_e passes through unchanged. Same options as Controller."""

    def __init__(self, normal: Sequence[float], kind: str = "c2", **options: Any) -> None: ...
    @property
    def normal(self) -> List[float]: ...
    def step(
        self,
        penetration_m: Sequence[float],
        env_force_n: Sequence[float],
        velocity_m_per_s: Sequence[float] = (0.0, 0.0, 0.0),
    ) -> FloatArray:
        """One step: the force vector, N."""
    def replay(
        self,
        penetration_m: ArrayLike,
        env_force_n: ArrayLike,
        velocity_m_per_s: Optional[ArrayLike] = None,
        reset: bool = True,
    ) -> FloatArray:
        """Replay over (n, 3) arrays; returns the (n, 3) forces."""
    def reset(self) -> None: ...
    def diagnostics(self) -> Dict[str, Any]: ...

# --- analysis (crates/analysis) -------------------------------------------------

MethodName = Literal["zoh", "foh", "tustin", "impulse", "matched"]

def c2d(
    num: Optional[Sequence[float]] = None,
    den: Optional[Sequence[float]] = None,
    period_s: float = 0.002,
    method: MethodName = "zoh",
    *,
    prewarp_hz: Optional[float] = None,
) -> Dict[str, Any]:
    """Continuous-to-discrete conversion of num(s)/den(s) (descending powers), Table 2:
    the record of `haptic-iss c2d --json` (num, den with leading 1, period_s, method, the
    model, poles, zeros, dc_gain, the inverse's causality and stability). Without num
    and den, the sampler/hold's Pade model 1/(T/2 s + 1)."""

def bode(
    num: Sequence[float],
    den: Sequence[float],
    frequency_hz: ArrayLike,
    period_s: Optional[float] = None,
) -> Dict[str, FloatArray]:
    """Bode data (continuous when period_s is None, else discrete in z):
    {"frequency_hz", "magnitude_db", "phase_deg"}."""

def bode_figures(
    *,
    period_s: float = 0.002,
    compensator: CompensatorName = "foh",
    compensator_coefficients: Optional[Tuple[float, float, float]] = None,
    c_num: Optional[Sequence[float]] = None,
    c_den: Optional[Sequence[float]] = None,
) -> Dict[str, Any]:
    """What `haptic-iss bode` computes: {"summary", "fig6", "fig8"}. `summary` is its
    bode_summary.json record (files empty); fig6 and fig8 are lists of curves
    {"name", "frequency_hz", "magnitude_db", "phase_deg"}. C(z) by name, or any
    c_num/c_den (descending z), named "user" as --c-num/--c-den are."""

def hold_taylor(
    *,
    period_s: float = 0.002,
    compensator: CompensatorName = "none",
    compensator_coefficients: Optional[Tuple[float, float, float]] = None,
) -> Dict[str, float]:
    """Taylor coefficients of H(s) = ZOH*sampler*C(e^{sT}) at s = 0 (eq 33):
    {"dc_gain", "hprime_s", "hsecond_s2"}."""

def design_compensator(
    period_s: float = 0.002,
    method: MethodName = "foh",
    *,
    prewarp_hz: Optional[float] = None,
) -> Dict[str, Any]:
    """C(z) = 1/c2d(1/(T/2 s + 1)) (eqs 31-32) and what it is: num, den, period_s, method,
    causal, stable, pole_radius, dc_gain, hprime_s, hsecond_s2."""

def max_stable_stiffness(
    loop_kind: Literal["passthrough", "vc", "c2"] = "passthrough",
    *,
    wall_damping_ns_per_m: float = 0.0,
    delay_samples: int = 0,
    mass_kg: float = 0.285,
    damping_ns_per_m: float = 0.739,
    coulomb_n: float = 0.243,
    period_s: float = 0.002,
    compensator: Optional[CompensatorName] = None,
    compensator_coefficients: Optional[Tuple[float, float, float]] = None,
    vc_stiffness_n_per_m: Optional[float] = None,
    vc_damping_ns_per_m: Optional[float] = None,
    velocity_filter_hz: Optional[float] = None,
) -> float:
    """Z-width: the largest stable wall stiffness, N/m (inf: stable up to the search cap,
    zwidth()'s "unbounded"; 0: no positive stiffness is stable), for the wall
    F = k x + B v, v the backward difference or its low-pass (velocity_filter_hz).
    compensator (None: 'foh') is an option of 'c2' only, vc_stiffness_n_per_m (None: the
    passive default) and vc_damping_ns_per_m (None: 0) of 'vc' only; another loop's
    option is an error."""

def budget(
    *,
    mass_kg: float = 0.285,
    damping_ns_per_m: float = 0.739,
    coulomb_n: float = 0.243,
    period_s: float = 0.002,
    delay_samples: int = 0,
    compensator: CompensatorName = "none",
    compensator_coefficients: Optional[Tuple[float, float, float]] = None,
    wall_damping_ns_per_m: float = 0.0,
    velocity_filter_hz: Optional[float] = None,
    encoder_quantum_m: float = 0.0,
) -> Dict[str, Any]:
    """Stiffness budget (haptic-iss budget --json): criteria (criterion, kind, max_stiffness_n_per_m,
    condition, source, ignores), recommended (criterion, max_stiffness_n_per_m, margin_to_exact_zwidth)."""

def sampled_certificate(
    *,
    mass_kg: float = 0.285,
    damping_ns_per_m: float = 0.739,
    coulomb_n: float = 0.243,
    period_s: float = 0.002,
    compensator: CompensatorName = "none",
    compensator_coefficients: Optional[Tuple[float, float, float]] = None,
    delay_samples: int = 0,
    normalization: str = "energy-per-stiffness",
    stiffness_n_per_m: Sequence[float] = (),
) -> Dict[str, Any]:
    """Sampled-loop certificate (haptic-iss limits --certificate sampled --json): static_limit_n_per_m,
    zwidth_n_per_m, rate_boundary rows (stiffness_n_per_m, min_rate_n_per_m_s, max_rate_n_per_m_s)."""

# --- identification (crates/identify) -------------------------------------------

def chirp_log(
    *,
    mass_kg: float = 0.285,
    damping_ns_per_m: float = 0.739,
    coulomb_n: float = 0.243,
    f0_hz: float = 0.1,
    f1_hz: float = 30.0,
    amplitude_n: float = 1.5,
    duration_s: float = 20.0,
    rate_hz: float = 1000.0,
    sweep: Literal["linear", "log"] = "linear",
    force_noise_n: Optional[float] = None,
    encoder_resolution_m: float = 1e-6,
    seed: Optional[int] = None,
    force_std_n: Optional[float] = None,
) -> Dict[str, FloatArray]:
    """A synthetic chirp log of a device (eq 40): {"time_s", "force_n", "position_m"}
    (force_noise_n None: 10 mN, as chirp(); force_std_n is its older name; seed None:
    the typical log's, 1)."""

def identify(
    time_s: Sequence[float],
    force_n: Sequence[float],
    position_m: Sequence[float],
    *,
    method: Literal["equation-error", "output-error"] = "equation-error",
    filter_order: int = 4,
    cutoff_hz: Optional[float] = None,
    stick_velocity_m_per_s: Optional[float] = None,
    highpass_hz: Optional[float] = None,
    log: str = "<arrays>",
    save_device: Optional[str] = None,
) -> Dict[str, Any]:
    """m_d, b_d, f_c of eq 40 from a log: the record of `haptic-iss identify --json`
    (schema_version, log, method, mass_kg, damping_ns_per_m, coulomb_n, relative_error,
    std_errors, confidence_95, condition_number, sampling, ..., output_error, notes).
    With `save_device`, also writes the device TOML file that `haptic-iss identify
    --save-device` writes (its provenance names `log`)."""

class Device(TypedDict):
    mass_kg: float
    damping_ns_per_m: float
    coulomb_n: float

def device_presets() -> List[str]:
    """Names of the built-in devices (`--device NAME`)."""

def device_preset(name: str = "omega7") -> Device:
    """A built-in device as the keywords of every analysis: `limits(**device_preset())`."""

def load_device(path: str, *, identification: bool = False) -> Any:
    """The device of a device TOML file (`--device-file`) as keywords (a `Device`); with
    `identification=True` the pair `(device, provenance)`, the `[identification]` table
    as a dict or None."""

def save_device(path: str, *, mass_kg: float, damping_ns_per_m: float, coulomb_n: float = 0.0) -> None:
    """Writes a device TOML file (whole or not at all) for `--device-file` and `load_device`."""

def chirp(
    *,
    f0_hz: float = 0.1,
    f1_hz: float = 30.0,
    amplitude_n: float = 1.5,
    duration_s: float = 20.0,
    rate_hz: float = 1000.0,
    sweep: Literal["linear", "log"] = "linear",
    simulate_device: bool = False,
    mass_kg: Optional[float] = None,
    damping_ns_per_m: Optional[float] = None,
    coulomb_n: Optional[float] = None,
    force_noise_n: Optional[float] = None,
    encoder_resolution_m: Optional[float] = None,
    seed: Optional[int] = None,
    out: Optional[str] = None,
) -> Dict[str, Any]:
    """The identification chirp (or, with simulate_device, a synthetic log): the record of
    `haptic-iss chirp --json`; with `out` the CSV is written there."""

# --- simulation (crates/sim) ----------------------------------------------------

def scenarios() -> List[str]:
    """Names of the built-in scenarios ("paper", ...)."""

def simulate(
    kind: str = "c2",
    scenario: str = "paper",
    *,
    scenario_toml: Optional[str] = None,
    record: bool = True,
    reference: Optional[Literal["measured", "rendered"]] = None,
    seed: Optional[int] = None,
) -> Dict[str, Any]:
    """Closed-loop run under the sampled-loop certificate's monitor: the record of
    `haptic-iss simulate --json` (schema_version, scenario, controller, metrics: dict,
    certificate_checked_samples, certificate_violations, ...; docs/SCHEMAS.md) plus
    "trace": dict of numpy arrays with the trace CSV's columns (empty unless record)."""

def sweep(
    controllers: Optional[Sequence[str]] = None,
    *,
    scenario: str = "zwidth",
    scenario_toml: Optional[str] = None,
    k_min_n_per_m: Optional[float] = None,  # default 100 N/m
    k_max_n_per_m: Optional[float] = None,  # default 20000 N/m
    points: Optional[int] = None,  # default 40; the grid, or stiffness_n_per_m, not both
    stiffness_n_per_m: Optional[Sequence[float]] = None,
    wall_damping_ns_per_m: float = 0.0,
    initial_velocities_m_per_s: Optional[Sequence[float]] = None,
    delay_samples: Optional[int] = None,
    reference: Optional[Literal["measured", "rendered"]] = None,
    monitor_every_iss: bool = False,
) -> Dict[str, Any]:
    """Simulated Z-width: the record of `haptic-iss sweep --json` with the same defaults
    (schema_version, scenario, stiffness_grid_n_per_m, zwidth: per controller the largest
    stable wall, cells: every run with its verdict and certificate_violations)."""

def faults(
    controllers: Optional[Sequence[str]] = None,
    *,
    scenario: str = "paper",
    scenario_toml: Optional[str] = None,
    stiffness_n_per_m: Optional[Sequence[float]] = None,
    jitter_fraction: float = 0.1,
    missed_probability: float = 0.05,
    delay_samples: int = 1,
    noise_m: float = 5e-6,
    encoder_resolution_m: float = 1e-4,
    force_limit_n: float = 8.0,
    model_error: float = 0.3,
    c4_model_tolerance: float = 0.05,
    duration_s: Optional[float] = None,
    seed: Optional[int] = None,
    monitor_every_iss: bool = False,
    stiffness: Optional[Sequence[float]] = None,
) -> Dict[str, Any]:
    """Fault-injection matrix: the record of `haptic-iss faults --json` with the same
    defaults (rows: controller x fault x wall with verdict, error ratios,
    within_c4_model_margin and certificate_violations; faults_outside_c4_model_margin).
    stiffness_n_per_m: the walls, as in sweep(); stiffness is its older name."""

# --- studies (crates/study) -----------------------------------------------------

def replay(
    kind: str,
    time_s: Sequence[float],
    position_m: Sequence[float],
    env_force_n: Sequence[float],
    velocity_m_per_s: Optional[Sequence[float]] = None,
    options: Optional[Dict[str, Any]] = None,
) -> Dict[str, Any]:
    """A trajectory through a controller (options: Controller's keywords): the record of
    `haptic-iss replay --json`, one list per column (rendered_force_n,
    displayed_stiffness_n_per_m, rendered_stiffness_n_per_m, max_stiffness_n_per_m, ...)."""

def reproduce(
    *,
    scenario: str = "paper",
    scenario_toml: Optional[str] = None,
) -> Dict[str, Any]:
    """The paper's experiment end to end: the record `haptic-iss reproduce` writes as
    report.json (schema_version, table4, limits, exact_zwidth, errata,
    reference_checks: quantity, computed, reference, tolerance, holds; ...), without
    the figures and traces."""

# --- real-time loop (crates/runtime) --------------------------------------------

class Loop:
    """The real-time loop (docs/RUNTIME.md) on device 'sim' (the scenario's simulated
    device) or 'udp' (a bridge at peer='host:port'). A context manager: entering starts
    the loop thread, leaving stops it (zero force, device closed). Controller options
    are Controller's (the period is the loop's); without options the scenario's design
    is used. spin_us: how long the loop spins before each deadline, below the period
    (default: the last 80 % of it; cut short so that the loop sleeps a tenth of each
    period; less saves CPU, but an idle CPU may wake late)."""

    def __init__(
        self,
        device: Literal["sim", "udp"] = "sim",
        controller: str = "c2",
        rate_hz: Optional[float] = None,
        scenario: str = "paper",
        duration_s: Optional[float] = None,
        peer: Optional[str] = None,
        force_limit_n: Optional[float] = None,
        watchdog_periods: float = 3.0,
        realtime_priority: int = 0,
        stale_periods: Optional[float] = None,
        timeout_s: Optional[float] = None,
        log: bool = True,
        spin_us: Optional[float] = None,
        **options: Any,
    ) -> None: ...
    def start(self) -> None: ...
    def stop(self) -> None: ...
    def wait(self) -> None:
        """Waits until the loop ends by itself (its duration, or the device). Ctrl-C stops
        the loop (zero force, device closed) and raises KeyboardInterrupt."""
    def __enter__(self) -> "Loop": ...
    def __exit__(self, *_exc: Any) -> bool: ...
    def set_environment(
        self,
        kind: Literal["linear", "hunt-crossley"] = "linear",
        stiffness: float = 1000.0,
        damping: float = 0.0,
        exponent: float = 1.5,
        position_m: float = 0.0,
    ) -> None:
        """A new wall from the next sample on (never waits for the loop)."""
    def set_controller(self, kind: str = "c2", **options: Any) -> None:
        """Another controller from the next sample on, starting from rest."""
    def reset_fault(self) -> None: ...
    @property
    def running(self) -> bool: ...
    def stats(self) -> Dict[str, Any]:
        """samples, achieved_rate_hz, jitter_us {p50, p99, max}, deadline_misses,
        skipped_deadlines, short_sleeps, watchdog_trips, fault, max_step_ns, wall_changes, controller_changes, ...; after
        the run also stop_reason, scheduling and (sim) simulate's metrics."""
    def log(self) -> Dict[str, Any]:
        """The finished run's rows as numpy arrays (the CSV log's columns)."""
