#!/usr/bin/env python3
"""Independent check of the RGD linearisation (crates/analytic/src/rgd):
integrates the *nonlinear* rigid-string equations of Richard, Germay &
Detournay (2007) with the state-dependent delay, from a tiny perturbation of
steady drilling, and measures the growth rate and frequency of the axial
velocity deviation. They must match the rightmost root of the closed-form
characteristic function that `RigidString::roots` finds (values below,
from the Rust tests' parameters: WOB 50 kN, M = 30 t, I = 500 kg m^2,
C = 500 N m/rad, bit of `rgd::tests::bit()`).

  M u'' = W0 - W,            W = zeta eps a d + sigma a l
  I phi'' = C (w0 t - phi) - T, T = 1/2 eps a^2 d + 1/2 mu gamma a sigma a l
  d = n (u(t) - u(t - t_n)),  phi(t) - phi(t - t_n) = 2 pi / n

Classic RK4, dt = 2e-4 s (the fastest root is ~34 rad/s: dt*w ~ 7e-3, RK4
error far below the fit's); delayed values by cubic Hermite interpolation of
the stored (u, v) and (phi, omega), O(dt^4); t_n by Newton on the history.
numpy only. Exit 1 if a case is off by more than 1e-3 relative.
"""
import math
import sys

import numpy as np

N, A, EPS, ZETA, SIGMA, L, MU, GAMMA = 4, 0.1, 60e6, 0.6, 60e6, 1.2e-3, 0.6, 1.0
M, I, C, W0 = 3.0e4, 500.0, 500.0, 50e3
WF = SIGMA * A * L
TF = 0.5 * MU * GAMMA * A * WF

# (w0 rad/s, growth 1/s, frequency rad/s) from RigidString::roots.
CASES = [(10.0, 3.8855960716777593, 25.597604435446083), (5.0, 2.9349048782805016, 18.100798755456196)]


def hermite(h, tq):
    """Value at tq of the cubic Hermite through stored samples h = (times, values, rates)."""
    times, x, dx = h
    k = min(max(int((tq - times[0]) / (times[1] - times[0])), 0), len(times) - 2)
    t0, t1 = times[k], times[k + 1]
    dt = t1 - t0
    s = (tq - t0) / dt
    h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
    return h00 * x[k] + h10 * dt * dx[k] + h01 * x[k + 1] + h11 * dt * dx[k + 1]


def run(w0, t_end=4.0, dt=2e-4):
    d0 = (W0 - WF) / (ZETA * EPS * A)
    v0 = d0 * w0 / (2 * math.pi)
    t0_tob = 0.5 * EPS * A * A * d0 + TF
    tau = 2 * math.pi / (N * w0)
    # History from t = -2 tau on the steady state.
    n_hist = int(2 * tau / dt) + 2
    steps = int(t_end / dt)
    total = n_hist + steps + 1
    times = np.empty(total)
    u = np.empty(total)
    v = np.empty(total)
    ph = np.empty(total)
    om = np.empty(total)
    for j in range(n_hist + 1):
        t = (j - n_hist) * dt
        times[j], u[j], v[j], ph[j], om[j] = t, v0 * t, v0, w0 * t - t0_tob / C, w0
    v[n_hist] += 1e-10  # the perturbation
    count = n_hist + 1
    tn = [tau]

    def rhs(t, y):
        hist_u = (times[:count], u[:count], v[:count])
        hist_p = (times[:count], ph[:count], om[:count])
        x = tn[0]
        for _ in range(20):
            g = y[2] - hermite(hist_p, t - x) - 2 * math.pi / N
            x_new = x - g / om_at(t - x, hist_p)
            if abs(x_new - x) < 1e-15:
                x = x_new
                break
            x = x_new
        tn[0] = x
        d = N * (y[0] - hermite(hist_u, t - x))
        w = ZETA * EPS * A * d + WF
        torque = 0.5 * EPS * A * A * d + TF
        return np.array([y[1], (W0 - w) / M, y[3], (C * (w0 * t - y[2]) - torque) / I])

    def om_at(tq, hist_p):
        times_, _, rates = hist_p
        k = min(max(int((tq - times_[0]) / dt), 0), len(times_) - 2)
        s = (tq - times_[k]) / dt
        return rates[k] * (1 - s) + rates[k + 1] * s

    y = np.array([u[n_hist], v[n_hist], ph[n_hist], om[n_hist]])
    for j in range(steps):
        t = j * dt
        k1 = rhs(t, y)
        k2 = rhs(t + dt / 2, y + dt / 2 * k1)
        k3 = rhs(t + dt / 2, y + dt / 2 * k2)
        k4 = rhs(t + dt, y + dt * k3)
        y = y + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        times[count], u[count], v[count], ph[count], om[count] = t + dt, y[0], y[1], y[2], y[3]
        count += 1
    t = times[n_hist:count]
    dev = v[n_hist:count] - v0
    return t, dev


def measure(t, dev, start=2.0):
    """Growth rate from a log-linear fit of successive |dev| peaks after `start`
    (by then the next root, e^{(s1 - s0) t}, is below 1 % of the rightmost),
    frequency from the mean spacing of those peaks (two per period of |dev|)."""
    a = np.abs(dev)
    peaks = [k for k in range(1, len(a) - 1) if a[k] > a[k - 1] and a[k] >= a[k + 1] and t[k] > start]
    tp, ap = t[peaks], a[peaks]
    growth = np.polyfit(tp, np.log(ap), 1)[0]
    frequency = math.pi / np.mean(np.diff(tp))
    return growth, frequency


def main():
    ok = True
    for w0, growth, frequency in CASES:
        t, dev = run(w0)
        g, f = measure(t, dev)
        rel = max(abs(g - growth) / abs(growth + 1j * frequency), abs(f - frequency) / frequency)
        print(f"w0 {w0}: time domain growth {g:.6f} 1/s, frequency {f:.6f} rad/s; "
              f"analytic {growth:.6f}, {frequency:.6f}; relative difference {rel:.2e}")
        ok &= rel <= 1e-3
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
