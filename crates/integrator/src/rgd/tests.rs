//! The law's step solve against its own defining equations: each branch
//! meets the bit node's update `u = free − (W − W₀)/D` and the law's force,
//! the branches join continuously, and the torque rule picks stick,
//! forward or backward slip as the module doc says.

use super::*;

/// A 0.1 m four-blade bit in a 60 MPa rock (k = nζεa = 1.44e7 N/m,
/// σal = 7200 N).
fn law() -> RgdLaw {
    RgdLaw {
        parameters: RgdParameters {
            blades: 4,
            intrinsic_specific_energy: 6e7,
            cutting_ratio: 0.6,
            contact_strength: 6e7,
            wear_flat_length: 1.2e-3,
            friction: 0.6,
            geometry: 1.0,
            initial_kick: 0.0,
        },
        radius: 0.1,
    }
}

const STATIC_WOB: f64 = 1e5;
const D_AXIAL: f64 = 3e9;
const DELAYED_U: f64 = 0.02;
/// u_b at n−1, m (the law sees (uⁿ⁺¹ + uⁿ⁻¹)/2).
const PREV: f64 = 0.0199;

fn delayed() -> Delayed {
    Delayed { delay: 0.125, displacement: DELAYED_U }
}

/// Solves the axial part for a free position `free` (m) with a torsional
/// update that slips forward.
fn solve(free: f64) -> RgdStep {
    let torsional = NodeUpdate { free: 1.0, denominator: 1e9 };
    law().step(NodeUpdate { free, denominator: D_AXIAL }, STATIC_WOB, PREV, torsional, 0.0, delayed())
}

/// Every branch: the node's update holds to rounding (1e-9 relative of
/// the largest force in it, W₀), and the law's own force for its depth.
#[test]
fn each_contact_branch_meets_the_node_update_and_the_law() {
    let l = law();
    let mut seen = Vec::new();
    // free − u_d from well above the rock (lift-off) to deep cutting.
    for k in -200..=200 {
        let free = 2.0 * DELAYED_U - PREV + f64::from(k) * 4e-7;
        let s = solve(free);
        let residual = s.displacement - (free - (s.wob - STATIC_WOB) / D_AXIAL);
        assert!(residual.abs() * D_AXIAL < 1e-9 * STATIC_WOB, "free {free}: residual {residual} m");
        let d = 4.0 * (0.5 * (s.displacement + PREV) - DELAYED_U);
        match s.contact {
            Contact::Cutting => {
                assert!(d > 0.0 && (s.depth - d).abs() < 1e-15, "{s:?}");
                let wob = 0.6 * 6e7 * 0.1 * d + l.flat_force();
                assert!((s.wob - wob).abs() < 1e-9 * wob, "{} vs {wob}", s.wob);
            }
            Contact::Flats => {
                assert!(s.depth == 0.0 && (0.5 * (s.displacement + PREV) - DELAYED_U).abs() < 1e-15);
                assert!(s.wob > 0.0 && s.wob <= l.flat_force() * (1.0 + 1e-12), "{}", s.wob);
            }
            Contact::LiftOff => assert!(s.wob == 0.0 && d <= 0.0, "{s:?}"),
        }
        if !seen.contains(&s.contact) {
            seen.push(s.contact);
        }
    }
    assert_eq!(seen.len(), 3, "the scan must reach every branch: {seen:?}");
}

/// W(free) is continuous and non-decreasing across the branch joints (a
/// gap or a fold would make the step's root non-unique or missing):
/// neighbouring samples 2e-10 m apart differ by at most
/// (D_a + k/2)·2e-10 ≈ 0.6 N, checked at 1 N.
#[test]
fn the_wob_is_continuous_and_monotone_in_the_free_position() {
    let start = 2.0 * DELAYED_U - PREV - 1e-4;
    let mut previous = solve(start).wob;
    for k in 0..1_000_000 {
        let free = start + f64::from(k) * 2e-10;
        let wob = solve(free).wob;
        assert!(wob >= previous - 1e-6 && wob - previous < 1.0, "free {free}: {previous} → {wob}");
        previous = wob;
    }
}

/// Torque: a holding torque inside `[−T_f, T_c + T_f]` sticks (φ unchanged,
/// TOB the holding torque); above it the bit slips forward with T_c + T_f,
/// below it backward with −T_f; a slipping bit's angle meets its update.
#[test]
fn the_torque_rule_sticks_or_slips_forward_or_backward() {
    let l = law();
    let axial = NodeUpdate { free: 2.0 * DELAYED_U - PREV + 1e-5, denominator: D_AXIAL };
    let d_t = 1e6;
    let phi = 3.0;
    let run =
        |free_t: f64| l.step(axial, STATIC_WOB, PREV, NodeUpdate { free: free_t, denominator: d_t }, phi, delayed());
    let s = run(phi);
    assert_eq!(s.contact, Contact::Cutting);
    let (cutting, friction) = (l.cutting_torque(s.depth), l.friction_torque(l.flat_force()));
    for (hold, expect_stick, expect_tob) in [
        (0.5 * (cutting + friction), true, 0.5 * (cutting + friction)),
        (-0.5 * friction, true, -0.5 * friction),
        (2.0 * (cutting + friction), false, cutting + friction),
        (-3.0 * friction, false, -friction),
    ] {
        let s = run(phi + hold / d_t);
        assert_eq!(s.stick, expect_stick, "hold {hold}");
        assert!((s.tob - expect_tob).abs() < 1e-9 * expect_tob.abs(), "hold {hold}: {} vs {expect_tob}", s.tob);
        if s.stick {
            assert_eq!(s.angle, phi);
        } else {
            let residual = s.angle - (phi + hold / d_t - s.tob / d_t);
            assert!(residual.abs() < 1e-12, "{residual}");
            assert_eq!(s.angle > phi, hold > 0.0, "slips the way it is pushed");
        }
    }
}

/// Steady drilling reproduces itself: with the history of u_b = V₀t,
/// φ_b = ω₀t and the node updates that the steady motion implies (free
/// equal to the steady next level, holding force W₀ and torque T₀), the
/// step returns the steady next level, W₀ and T₀ to rounding.
#[test]
fn steady_drilling_is_a_fixed_point_of_the_step() {
    let l = law();
    let (omega, dt) = (12.0, 1e-4);
    let depth = (STATIC_WOB - l.flat_force()) / l.cutting_stiffness() * 4.0;
    let feed = depth * omega / TAU;
    let mut drilling = RgdDrilling::steady(l, STATIC_WOB, feed, 0.0, dt, 0.0, omega);
    let tob = l.cutting_torque(depth) + l.friction_torque(l.flat_force());
    assert!((drilling.last.tob - tob).abs() < 1e-9 * tob);
    let d_t = 1e5;
    // Torsion: free such that free − T₀/D = ω₀ dt.
    let torsional = NodeUpdate { free: omega * dt + tob / d_t, denominator: d_t };
    // Axial in the string's frame: the steady levels are u_L = 0.
    let axial = NodeUpdate { free: 0.0, denominator: D_AXIAL };
    let (u, step) = drilling.advance(0.0, dt, axial, 0.0, torsional, 0.0).unwrap();
    assert!(u.abs() < 1e-12, "{u}");
    assert!((step.wob - STATIC_WOB).abs() < 1e-6 * STATIC_WOB, "{}", step.wob);
    assert!((step.tob - tob).abs() < 1e-6 * tob, "{} vs {tob}", step.tob);
    assert!((step.angle - omega * dt).abs() < 1e-12 && !step.stick);
    assert!((step.delay - TAU / (4.0 * omega)).abs() < 1e-9);
}
