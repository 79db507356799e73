//! Where a plan's time goes, per phase of the grasp test (start check, approach, closing,
//! contacts, quality, arm), on one thread:
//!
//! ```text
//! python bench/scene_json.py mug > /tmp/mug.json
//! cargo run --release -p primgrasp-core --example profile_phases -- /tmp/mug.json [repeat] [hand]
//! ```
//!
//! The JSON is an object's mesh, primitives, material, mass and centre of gravity
//! (`bench/scene_json.py` documents it); the plan is the Barrett's (or the built-in `hand`'s) on
//! the isolated object at the default density, as `pg.plan(pg.example_scene(NAME), threads=1)`
//! (or `pg.plan(pg.compile_scene(pg.example_scene(NAME), hand), threads=1)`) runs it, and the example
//! prints the counts and the best quality so the two can be compared. Of `repeat` plans (default
//! 5) the fastest is shown, as a Markdown table: each phase's calls, total time, share of the
//! plan and time per call, and the rest of the plan (candidates, the world's query structures,
//! the ranking) as "other". Each timed plan alternates with one without the clock, and the
//! fastest of those is printed too: the clock's own cost is the difference.

use primgrasp_core::math::{pose_from_wxyz, Pt3};
use primgrasp_core::phase_clock::{Phase, PhaseClock};
use primgrasp_core::plan::{plan_with, PlanHooks};
use primgrasp_core::hand::{builtin, BUILTIN_HANDS};
use primgrasp_core::{FrictionTable, GraspObject, PlanOptions, Primitive, PrimitiveShape, Scene};
use serde::Deserialize;

/// The object as `bench/scene_json.py` writes it.
#[derive(Deserialize)]
struct ObjectJson {
    vertices: Vec<[f64; 3]>,
    triangles: Vec<[u32; 3]>,
    primitives: Vec<PrimitiveJson>,
    material: String,
    mass: f64,
    cog: [f64; 3],
}

#[derive(Deserialize)]
struct PrimitiveJson {
    #[serde(rename = "type")]
    kind: String,
    dims: Vec<f64>,
    position: [f64; 3],
    wxyz: [f64; 4],
}

fn primitive(i: usize, p: &PrimitiveJson) -> Result<Primitive, String> {
    let shape = match (p.kind.as_str(), p.dims.as_slice()) {
        ("box", &[x, y, z]) => PrimitiveShape::Box { size: [x, y, z] },
        ("sphere", &[radius]) => PrimitiveShape::Sphere { radius },
        ("cylinder", &[radius, height]) => PrimitiveShape::Cylinder { radius, height },
        ("cone", &[radius, height]) => PrimitiveShape::Cone { radius, height },
        (kind, dims) => return Err(format!("primitives[{i}]: a {kind} with {} dimensions is not a primitive", dims.len())),
    };
    let n = p.wxyz.iter().map(|c| c * c).sum::<f64>().sqrt();
    // As the Python bindings normalise it (w >= 0), so that the plan is the same bit for bit.
    let sign = if p.wxyz[0] < 0.0 { -1.0 } else { 1.0 };
    Ok(Primitive { shape, pose: pose_from_wxyz(p.position, p.wxyz.map(|c| sign * c / n)) })
}

fn load(path: &str) -> Result<GraspObject, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
    let o: ObjectJson = serde_json::from_str(&text).map_err(|e| format!("{path}: {e}"))?;
    let prims = o.primitives.iter().enumerate().map(|(i, p)| primitive(i, p)).collect::<Result<Vec<_>, _>>().map_err(|e| format!("{path}: {e}"))?;
    let vertices = o.vertices.iter().map(|v| Pt3::new(v[0], v[1], v[2])).collect();
    GraspObject::new("object", vertices, o.triangles, prims, &o.material, o.mass, Pt3::new(o.cog[0], o.cog[1], o.cog[2])).map_err(|e| format!("{path}: {e}"))
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let Some(path) = args.get(1) else {
        eprintln!("usage: profile_phases OBJECT.json [repeat] [hand]   (python bench/scene_json.py NAME > OBJECT.json)");
        std::process::exit(2);
    };
    let repeat: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(5).max(1);
    let object = load(path).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(1);
    });
    let hand_name = args.get(3).map_or("barrett_bh8", String::as_str);
    let Some(hand) = builtin(hand_name) else {
        eprintln!("hand: expected one of {}, got {hand_name:?}", BUILTIN_HANDS.join(", "));
        std::process::exit(2);
    };
    let scene = Scene::isolated(hand, object, FrictionTable::default());
    let options = PlanOptions { threads: 1, ..Default::default() };
    let mut best: Option<(f64, PhaseClock, String)> = None;
    let mut plain = f64::INFINITY;
    for _ in 0..repeat {
        // The same plan without the clock, alternating with the timed one: what the clock costs.
        let t0 = std::time::Instant::now();
        plan_with(&scene, &options, PlanHooks::default()).expect("the timed plan below succeeds too");
        plain = plain.min(t0.elapsed().as_secs_f64());
        let clock = PhaseClock::new();
        let t0 = std::time::Instant::now();
        let r = plan_with(&scene, &options, PlanHooks { phases: Some(&clock), ..Default::default() }).unwrap_or_else(|e| {
            eprintln!("{e}");
            std::process::exit(1);
        });
        let wall = t0.elapsed().as_secs_f64();
        let q = r.ranking.first().and_then(|&i| r.trials[i].grasp.as_ref()).map_or(0.0, |g| g.quality);
        let line = format!("{} candidates, {} force closure, best quality {q:.10}", r.summary.tested, r.summary.force_closure);
        if best.as_ref().is_none_or(|b| wall < b.0) {
            best = Some((wall, clock, line));
        }
    }
    let (wall, clock, line) = best.expect("at least one plan ran");
    println!("{path}, {hand_name}: {line}; fastest of {repeat} plans: {:.1} ms with the clock, {:.1} ms without\n", wall * 1e3, plain * 1e3);
    println!("| phase | calls | ms | share | us per call |");
    println!("|---|---:|---:|---:|---:|");
    let mut timed = 0.0;
    for phase in Phase::ALL {
        let (ms, calls) = (clock.total(phase).as_secs_f64() * 1e3, clock.calls(phase));
        timed += ms;
        let per = if calls > 0 { format!("{:.1}", ms * 1e3 / calls as f64) } else { "-".into() };
        println!("| {} | {calls} | {ms:.1} | {:.1} % | {per} |", phase.name(), 100.0 * ms / (wall * 1e3));
    }
    let other = wall * 1e3 - timed;
    println!("| other | | {other:.1} | {:.1} % | |", 100.0 * other / (wall * 1e3));
    println!("| **plan** | | **{:.1}** | 100 % | |", wall * 1e3);
}
