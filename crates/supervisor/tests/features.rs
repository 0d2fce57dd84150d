//! The supervisor's feature sums (`VonMisesBasis::fast_window_with` with
//! `ForcingTable::weighted_into_undispatched` in one dispatched kernel)
//! against the two kernels they replace.

use cyclic_basis::{BasisConfig, VonMisesBasis};
use cyclic_dynamics::ForcingTable;

fn weight(d: usize, i: usize) -> f64 {
    #[allow(clippy::cast_precision_loss)]
    let x = (d * 37 + i * 11) as f64;
    (0.21 * x).cos() * (2.0 - x / 90.0)
}

#[test]
fn the_one_kernel_sums_have_the_bits_of_the_window_then_the_table() {
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    // The defaults, the preset of Gams et al., a window wider than the
    // stack's, few kernels, and the plain window (too narrow).
    let configs = [(50, 1.0), (50, 2.5), (200, 1.0), (20, 1.0), (50, 100.0)];
    for (n_kernels, width_factor) in configs {
        let basis = VonMisesBasis::new(BasisConfig {
            n_kernels,
            width_factor,
            centers: None,
        })
        .unwrap();
        let (n, l) = (basis.n_kernels(), basis.window_len());
        for dofs in 1..=9 {
            let weights: Vec<Vec<f64>> = (0..dofs)
                .map(|d| (0..n).map(|i| weight(d, i)).collect())
                .collect();
            let slices: Vec<&[f64]> = weights.iter().map(Vec::as_slice).collect();
            let mut table = ForcingTable::new(&slices, n, l).unwrap();
            let mut starts = vec![false; n];
            for i in -400..1600 {
                // Every window start, on and between centers, past 2 pi and negative.
                let phi = 0.00731 * f64::from(i) + 2e-4 * f64::from(i % 5);
                let mut psi = vec![0.0; l];
                let first = basis.fast_window_into(phi, &mut psi).unwrap();
                starts[first] = true;
                let mut two = vec![f64::NAN; dofs];
                table.weighted_into_unchecked(first, &psi, &mut two);
                let mut one = vec![f64::NAN; dofs];
                let mut scratch = vec![0.0; l];
                basis
                    .fast_window_with(phi, &mut scratch, |first, psi| {
                        table.weighted_into_undispatched(first, psi, &mut one);
                    })
                    .unwrap();
                assert_eq!(bits(&one), bits(&two), "N {n}, L {l}, {dofs} dofs, {phi}");
            }
            assert!(starts.iter().all(|&s| s), "N {n}: every window start");
        }
    }
}
