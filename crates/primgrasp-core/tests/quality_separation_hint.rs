//! `QualityMeasure::evaluate_hinted`: a separating direction remembered from earlier grasps
//! gives the same quality as the search, bit for bit, over sequences of grasps that drift as
//! back-off retries do (contacts on a hemisphere, moved a little each time), and answers most
//! of the grasps without force closure without the search.

mod common;

/// In `quality` so that `cargo test -p primgrasp-core quality` selects it.
mod quality {
    use primgrasp_core::nalgebra::{Point3, Vector3};
    use primgrasp_core::quality::{epsilon_l1, grasp_wrenches, ContactPoint, QualityMeasure, SeparationHint, WrenchParams};

    use super::common::rng::Rng;

    /// Contacts on the unit sphere, pushing inwards, at the directions `dirs`.
    fn contacts(dirs: &[Vector3<f64>], mu: f64) -> Vec<ContactPoint> {
        dirs.iter().map(|u| ContactPoint::new(Point3::from(*u), -u, mu)).collect()
    }

    #[test]
    fn the_hinted_quality_is_the_searched_one_and_most_zeros_need_no_search() {
        let mut rng = Rng(17);
        let params = WrenchParams::new(Point3::origin(), 1.0);
        let (mut zeros, mut ruled_out, mut closures) = (0, 0, 0);
        for seq in 0..300 {
            let hint = SeparationHint::new();
            // A candidate: 2 to 6 contacts, on one side of the sphere for two thirds of them
            // (no force closure), spread all over for the rest.
            let n = 2 + seq % 5;
            let one_side = seq % 3 != 0;
            let mut dirs: Vec<Vector3<f64>> = (0..n)
                .map(|_| {
                    let u = rng.unit3();
                    if one_side { Vector3::new(u.x, u.y, u.z.abs()) } else { u }
                })
                .collect();
            let mu = [0.2, 0.5, 1.0][seq % 3];
            for _retry in 0..21 {
                let cs = contacts(&dirs, mu);
                let searched = QualityMeasure::EpsilonL1.evaluate(&cs, &params);
                let w = grasp_wrenches(&cs, &params);
                let known = hint.rules_out(&w);
                let hinted = QualityMeasure::EpsilonL1.evaluate_hinted(&cs, &params, &hint);
                assert_eq!(hinted.to_bits(), searched.to_bits(), "sequence {seq}");
                if known {
                    // A remembered direction separates this grasp's wrenches from the origin:
                    // the search agrees that it has no force closure.
                    assert_eq!(epsilon_l1(&w).epsilon, 0.0, "sequence {seq}");
                    ruled_out += 1;
                }
                if searched == 0.0 {
                    zeros += 1;
                } else {
                    closures += 1;
                }
                // The next retry's contacts: each moved by up to about 3 degrees.
                for u in &mut dirs {
                    *u = (*u + rng.unit3() * 0.05).normalize();
                }
            }
        }
        assert!(closures > 500, "{closures} grasps with force closure");
        assert!(ruled_out * 2 > zeros, "{ruled_out} of {zeros} grasps without force closure told by the hint");
    }

    #[test]
    fn the_other_measures_ignore_the_hint() {
        let params = WrenchParams::new(Point3::origin(), 1.0);
        let hint = SeparationHint::new();
        // Three contacts on one side: no force closure, and the hint learns a direction.
        let side = contacts(&[Vector3::z(), Vector3::new(0.6, 0.0, 0.8), Vector3::new(0.0, 0.6, 0.8)], 0.5);
        assert_eq!(QualityMeasure::EpsilonL1.evaluate_hinted(&side, &params, &hint), 0.0);
        assert!(hint.rules_out(&grasp_wrenches(&side, &params)));
        for m in QualityMeasure::ALL {
            assert_eq!(m.evaluate_hinted(&side, &params, &hint).to_bits(), m.evaluate(&side, &params).to_bits(), "{}", m.name());
        }
        // Six contacts all around: force closure, which no remembered direction rules out.
        let around = contacts(&[Vector3::x(), -Vector3::x(), Vector3::y(), -Vector3::y(), Vector3::z(), -Vector3::z()], 0.5);
        for m in QualityMeasure::ALL {
            let q = m.evaluate_hinted(&around, &params, &hint);
            assert!(q > 0.0, "{}", m.name());
            assert_eq!(q.to_bits(), m.evaluate(&around, &params).to_bits(), "{}", m.name());
        }
    }
}
