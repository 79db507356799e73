//! The `_cancellable` quality functions: bit-identical to the plain ones when not cancelled,
//! `Cancelled` when the flag is set (before the call or from another thread mid-call).

mod common;

mod quality {
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::time::{Duration, Instant};

    use primgrasp_core::quality::{
        epsilon_l1, epsilon_l1_cancellable, hull_volume, hull_volume_cancellable, is_force_closure,
        is_force_closure_cancellable, Cancelled, Wrench,
    };

    use super::common::rng::Rng;

    fn sphere(n: usize, seed: u64, shift: f64) -> Vec<Wrench> {
        let mut rng = Rng(seed);
        (0..n)
            .map(|_| {
                let g = rng.gauss6();
                let mut w = g / g.norm();
                w[5] += shift;
                w
            })
            .collect()
    }

    #[test]
    fn cancellable_results_are_bit_identical() {
        let never = AtomicBool::new(false);
        for (seed, n, shift) in [(1, 40, 0.0), (2, 500, 0.3), (3, 2000, 0.0), (4, 300, 1.5), (5, 3, 0.0)] {
            let w = sphere(n, seed, shift);
            let (a, b) = (epsilon_l1(&w), epsilon_l1_cancellable(&w, &never).unwrap());
            assert_eq!(a.epsilon.to_bits(), b.epsilon.to_bits(), "seed {seed}");
            assert_eq!(a, b, "seed {seed}");
            assert_eq!(is_force_closure(&w), is_force_closure_cancellable(&w, &never).unwrap());
            let (va, vb) = (hull_volume(&w), hull_volume_cancellable(&w, &never).unwrap());
            assert_eq!(va.to_bits(), vb.to_bits(), "seed {seed}");
        }
    }

    #[test]
    fn a_set_flag_cancels() {
        let set = AtomicBool::new(true);
        let w = sphere(200, 7, 0.0);
        assert_eq!(epsilon_l1_cancellable(&w, &set), Err(Cancelled));
        assert_eq!(hull_volume_cancellable(&w, &set), Err(Cancelled));
        assert_eq!(is_force_closure_cancellable(&w, &set), Err(Cancelled));
    }

    #[test]
    fn a_flag_set_mid_call_stops_it_soon() {
        // 65 536 sphere points take over 10 s; the flag is set after 100 ms.
        let w = sphere(65_536, 8, 0.0);
        let flag = AtomicBool::new(false);
        std::thread::scope(|s| {
            s.spawn(|| {
                std::thread::sleep(Duration::from_millis(100));
                flag.store(true, Ordering::Relaxed);
            });
            let t = Instant::now();
            assert_eq!(epsilon_l1_cancellable(&w, &flag), Err(Cancelled));
            assert!(t.elapsed() < Duration::from_secs(2), "{:?}", t.elapsed());
        });
    }
}
