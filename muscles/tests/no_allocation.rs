//! Static optimisation, the muscle states and the joint stiffness do not
//! allocate: a counting global allocator (this test binary's own) sees no
//! allocation while they run, on the success and on the shortfall path.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use model_runtime::model::MuscleData;
use muscles::hill::{MuscleState, states_at};
use muscles::static_opt::{StaticOptError, StaticOptOptions, StaticOptProblem, static_optimization};
use muscles::stiffness::joint_stiffness;

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to the system allocator and only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        // SAFETY: the caller's contract is the one System::alloc needs.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: ptr came from System.alloc with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn the_hot_paths_do_not_allocate() {
    let params = [[1000.0, 0.12, 0.20, 0.1], [1500.0, 0.10, 0.15, 0.2], [700.0, 0.09, 0.18, 0.0]];
    let data = MuscleData::<2, 3> {
        lengths: [0.32, 0.26, 0.27],
        moment_arms: [[0.04, 0.0], [-0.025, 0.02], [0.0, -0.03]],
        moment_arm_derivatives: [[[0.01, 0.0], [0.0, 0.0]], [[-0.005, 0.001], [0.001, 0.002]], [[0.0; 2], [0.0, 0.004]]],
    };
    let r = [[0.04, -0.025, 0.0], [0.0, 0.02, -0.03]];
    let mut states = [MuscleState::default(); 3];
    let options = StaticOptOptions::default().with_exponent(3.0).with_min_activation(0.02);

    let before = ALLOCATIONS.load(Ordering::SeqCst);
    states_at(&params, &data.lengths, &mut states).unwrap();
    let f_act = states.map(|s| s.active_force_at_full_activation);
    let f_pas = states.map(|s| s.passive_force);
    let problem = StaticOptProblem { moment_arms: &r, active_forces: &f_act, passive_forces: &f_pas, torques: &[8.0, -3.0] };
    let solution = static_optimization(&problem, &options, None).unwrap();
    let warm = static_optimization(&problem, &options, Some(&solution.multipliers)).unwrap();
    let out_of_reach = StaticOptProblem { torques: &[800.0, -3.0], ..problem };
    let shortfall = static_optimization(&out_of_reach, &options, None);
    let mut k = [[0.0; 2]; 2];
    joint_stiffness(&data, &solution.forces, &[1e4; 3], &mut k).unwrap();
    let after = ALLOCATIONS.load(Ordering::SeqCst);

    assert_eq!(after - before, 0, "allocations on the hot paths");
    assert_eq!(warm.activations, solution.activations);
    assert!(matches!(shortfall, Err(StaticOptError::Shortfall { joint: 0, .. })), "{shortfall:?}");
    assert!(k[0][0] > 0.0);
}
