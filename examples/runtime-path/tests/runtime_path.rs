//! The models generated against `::rt` and `::solver` implement the traits of
//! `model-runtime` itself (`model-check` is bounded on those, so the calls
//! below compile only if the renamed and the re-exported paths name the same
//! traits), pass the conformance check, and compute the same numbers.

use model_check::{Reference, check_model, topology_file};
use rt::model::{Combined, KernelData};
use runtime_path::{via_rt, via_solver};

const TOPOLOGY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../spatial-arm/models/spatial_arm.toml");

#[test]
fn generated_against_a_renamed_runtime() {
    let model = via_rt::Model::default();
    let topology = topology_file(TOPOLOGY);
    check_model(&model, &Reference::new(&topology, &model.to_array()), 3, 50);
}

#[test]
fn generated_against_solver() {
    let model = via_solver::Model::default();
    let topology = topology_file(TOPOLOGY);
    check_model(&model, &Reference::new(&topology, &model.to_array()), 4, 50);
}

/// The runtime path changes names only: the same kernels, bit for bit.
#[test]
fn the_two_paths_compute_the_same_numbers() {
    for (q, qd) in model_check::check::states::<{ via_rt::NQ }>(5, 20) {
        let (u, ud) = ([0.4], [-0.3]);
        let (mut a, mut b) = (KernelData::default(), KernelData::default());
        via_rt::Model::default().evaluate(&q, &qd, &u, &ud, &mut a);
        via_solver::Model::default().evaluate(&q, &qd, &u, &ud, &mut b);
        assert_eq!(a, b);
    }
}
