//! Plan grasps of an OBJ mesh with the Barrett hand and print the table:
//! `cargo run --release --example plan_mesh -- mesh.obj [material] [mass_kg]`.
//!
//! The mesh is in metres. Its primitive model is one box, the mesh's axis-aligned bounding box
//! (the Python package fits a model of several primitives automatically: `primgrasp plan
//! MESH`); the centre of gravity is the box's centre.
use primgrasp_core::math::{Pose, Pt3};
use primgrasp_core::{
    barrett_bh8, plan, FrictionTable, GraspObject, Outcome, PlanOptions, Primitive, PrimitiveShape,
    Scene,
};

/// Vertices and triangles (fans of larger faces) of an OBJ file.
fn read_obj(path: &str) -> Result<(Vec<Pt3>, Vec<[u32; 3]>), String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
    let (mut v, mut t) = (Vec::new(), Vec::new());
    for (n, line) in text.lines().enumerate() {
        let f: Vec<&str> = line.split_whitespace().collect();
        let bad = |what: &str| format!("{path}:{}: {what}: {line:?}", n + 1);
        match f.first() {
            Some(&"v") if f.len() >= 4 => {
                let c: Vec<f64> = f[1..4]
                    .iter()
                    .map(|s| s.parse::<f64>())
                    .collect::<Result<_, _>>()
                    .map_err(|_| bad("expected 3 numbers"))?;
                v.push(Pt3::new(c[0], c[1], c[2]));
            }
            Some(&"f") if f.len() >= 4 => {
                let idx: Vec<u32> = f[1..]
                    .iter()
                    .map(|s| s.split('/').next().unwrap_or("").parse::<i64>())
                    .collect::<Result<Vec<_>, _>>()
                    .map_err(|_| bad("expected vertex indices"))?
                    .into_iter()
                    .map(|i| if i < 0 { v.len() as i64 + i } else { i - 1 })
                    .map(|i| u32::try_from(i).map_err(|_| bad("index out of range")))
                    .collect::<Result<_, _>>()?;
                for k in 1..idx.len() - 1 {
                    t.push([idx[0], idx[k], idx[k + 1]]);
                }
            }
            _ => {}
        }
    }
    Ok((v, t))
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let Some(path) = args.get(1) else {
        eprintln!("usage: plan_mesh MESH.obj [material] [mass_kg]");
        std::process::exit(2);
    };
    let material = args.get(2).map_or("plastic", String::as_str);
    let mass: f64 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(0.2);
    let (vertices, triangles) = read_obj(path).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(1);
    });
    let (lo, hi) = vertices.iter().fold(
        ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]),
        |(mut lo, mut hi), p| {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
            (lo, hi)
        },
    );
    let centre = Pt3::new(
        (lo[0] + hi[0]) / 2.0,
        (lo[1] + hi[1]) / 2.0,
        (lo[2] + hi[2]) / 2.0,
    );
    let size = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]];
    let model = vec![Primitive {
        shape: PrimitiveShape::Box { size },
        pose: Pose::translation(centre.x, centre.y, centre.z),
    }];
    let object = GraspObject::new(path, vertices, triangles, model, material, mass, centre)
        .unwrap_or_else(|e| {
            eprintln!("{path}: {e}");
            std::process::exit(1);
        });
    let scene = Scene::isolated(barrett_bh8(), object, FrictionTable::default());
    let result = plan(&scene, &PlanOptions::default()).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(1);
    });
    let s = &result.summary;
    println!(
        "{path}: box {:.1} x {:.1} x {:.1} mm, {material}, {mass} kg",
        size[0] * 1e3,
        size[1] * 1e3,
        size[2] * 1e3
    );
    println!(
        "tested {}, force closure {}, {:.3} s",
        s.tested, s.force_closure, s.seconds
    );
    for (o, n) in &s.outcomes {
        if *n > 0 {
            println!("  {:<20} {n}", o.name());
        }
    }
    println!(
        "{:>4} {:>9} {:>10} {:>8}  palm position (m)",
        "rank", "candidate", "epsilon", "backoff"
    );
    for (rank, &i) in result.ranking.iter().take(10).enumerate() {
        let t = &result.trials[i];
        let g = t
            .grasp
            .as_ref()
            .expect("a force-closure grasp keeps its grasp");
        let p = g.palm_pose.translation.vector;
        debug_assert_eq!(t.outcome, Outcome::Ok);
        println!(
            "{:>4} {:>9} {:>10.5} {:>8}  ({:.4}, {:.4}, {:.4})",
            rank + 1,
            i,
            g.quality,
            t.backoff_steps,
            p.x,
            p.y,
            p.z
        );
    }
}
