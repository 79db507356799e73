//! Profile a plan on an OBJ with a single cylinder primitive given on the command line:
//! `cargo run --release --example profile_obj -- mesh.obj r h x y z`.

use primgrasp_core::hand::barrett_bh8;
use primgrasp_core::material::FrictionTable;
use primgrasp_core::math::{Pose, Pt3};
use primgrasp_core::object::GraspObject;
use primgrasp_core::plan::{plan, PlanOptions, Scene};
use primgrasp_core::primitives::{Primitive, PrimitiveShape};

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let text = std::fs::read_to_string(&a[1]).unwrap();
    let (mut v, mut t) = (Vec::new(), Vec::new());
    for l in text.lines() {
        let f: Vec<&str> = l.split_whitespace().collect();
        match f.first() {
            Some(&"v") => v.push(Pt3::new(f[1].parse().unwrap(), f[2].parse().unwrap(), f[3].parse().unwrap())),
            Some(&"f") => t.push([0, 1, 2].map(|i| f[i + 1].split('/').next().unwrap().parse::<u32>().unwrap() - 1)),
            _ => {}
        }
    }
    let n: Vec<f64> = a[2..7].iter().map(|s| s.parse().unwrap()).collect();
    let pose = Pose::translation(n[2], n[3], n[4]) * Pose::rotation(nalgebra::Vector3::x() * (-std::f64::consts::FRAC_PI_2));
    let prim = Primitive { shape: PrimitiveShape::Cylinder { radius: n[0], height: n[1] }, pose };
    let object = GraspObject::new("obj", v, t, vec![prim], "glass", 0.2, Pt3::new(n[2], n[3], n[4])).unwrap();
    let scene = Scene::isolated(barrett_bh8(), object, FrictionTable::default());
    for _ in 0..3 {
        let t0 = std::time::Instant::now();
        let r = plan(&scene, &PlanOptions { threads: 1, ..Default::default() }).unwrap();
        eprintln!("{:?} {:?}", r.summary.outcomes, t0.elapsed());
    }
}
