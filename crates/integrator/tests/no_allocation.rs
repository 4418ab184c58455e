//! The steppers allocate nothing per step: a counting global allocator sees
//! no allocation on the stepping thread across a thousand steps of either
//! scheme (faer's solve works in the workspace the implicit stepper
//! allocates up front). Counted per thread: the test harness's own threads
//! allocate now and then.

use bitbounce_integrator::{BitContact, Bottom, ExplicitStepper, ImplicitStepper, RockSurface, Top};
use bitbounce_mesh::Mesh;
use bitbounce_model::Section;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    /// Allocations made by this thread (const-initialised: no allocation itself).
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
}

fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

// SAFETY: forwards to the system allocator, only counting the calls.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn stepping_allocates_nothing() {
    let probe = allocations();
    drop(std::hint::black_box(Box::new(1u64)));
    assert_eq!(allocations(), probe + 1, "the counter sees this thread's allocations");
    let section = Section {
        name: "pipe".into(),
        length: 1000.0,
        area: 4e-3,
        youngs_modulus: 2e11,
        density: 7800.0,
        damping: 50.0,
        ..Section::default()
    };
    let mesh = Mesh::new(&[section], 200).unwrap();
    let top = Top { mass: 5000.0, stiffness: 1e7, damping: 0.0 };
    let rock = RockSurface { amplitude: 0.0254, angular_frequency: 30.0, ramp: 0.5, offset: 0.0 };
    for bottom in [Bottom::Rigid, Bottom::ShockSub { stiffness: 7e6, damping: 1e3 }] {
        let mut explicit = ExplicitStepper::new(&mesh, top, bottom, rock, mesh.wave_time_step());
        let mut implicit = ImplicitStepper::new(&mesh, top, bottom, rock, 20.0 * mesh.wave_time_step(), 0.9).unwrap();
        let before = allocations();
        for _ in 0..1000 {
            explicit.advance();
            implicit.advance();
        }
        let allocations = allocations() - before;
        assert_eq!(allocations, 0, "{bottom:?}: {allocations} allocations in 1000 steps");
        assert!(explicit.is_finite() && implicit.is_finite());
        // Unilateral contact, bouncing (a0 = 1 in against a 10 kN static WOB).
        let bit = BitContact { mass: 100.0, rock_stiffness: 1e9, rock_damping: 1e3, static_wob: 1e4 };
        let mut bouncing = ExplicitStepper::with_bit(&mesh, top, bottom, rock, mesh.wave_time_step(), Some(bit));
        let before = self::allocations();
        for _ in 0..1000 {
            bouncing.advance();
        }
        let made = self::allocations() - before;
        assert_eq!(made, 0, "{bottom:?} unilateral: {made} allocations in 1000 steps");
        assert!(bouncing.is_finite());
    }
}
