//! Closing the hand: one rule for every hand (paper section 5, "the fingers close until they
//! contact the object").
//!
//! **The rule.** Each DOF with a closing speed moves its joints in the closing direction,
//! `dq_j = scale_j * speed_dof * ds`. When a link touches a body (comes within `gap`, 0.1 mm),
//! every joint between the palm and that link stops; the joints past it keep going, up to their
//! limits. A joint coupled to a DOF without `breakaway` also stops when a joint of the same DOF
//! before it in its chain has stopped (a rigid coupling); a `breakaway` joint keeps going (the
//! Barrett's clutch: a proximal contact stops the proximal joint and lets the distal curl on; a
//! distal contact stops the finger). A joint at its limit stops. The object is static and the
//! wrist compliant, so a DOF shared by several chains (a parallel jaw's mimic) stops chain by
//! chain, which is how a parallel-jaw gripper centres on an object.
//!
//! **Motion groups.** The moving joints fall into groups: two moving joints are in one group
//! when one lies between the palm and the other. A group is one chain's share of the motion (a
//! Barrett finger, an Allegro finger, one jaw) and advances by its own parameter `s`, scaled so
//! that its first joint (the *lead*) moves at unit speed: `dq_j = r_j ds` with
//! `r_j = scale_j speed_j / |scale_lead speed_lead|`. Groups never share a link, so each closes
//! exactly as it would alone, unless its links come near another group's (below).
//!
//! **Safe steps (conservative advancement).** A link `L` moved by the group's joints `J(L)` moves
//! no point further than `B_L ds`, with
//!
//! ```text
//! B_L = sum over j in J(L) of |r_j| * rho_j(L),
//! rho_j(L) = max over L's vertices of their distance from j's axis (revolute), 1 (prismatic),
//! ```
//!
//! (for `L`'s own joint `rho` is a constant of the link; for the joints before it, it is taken
//! at the current state). With `d_L` the distance to the nearest body, the step
//! `ds = min over L of (d_L - gap/2) / B_L` cannot make a link touch. Near a body a longer step
//! is tried, towards the Newton estimate from the closest points' approach speed and at most
//! twice the safe one (twice the safe one when no link near a body approaches it, as a finger
//! sliding along a face: there the estimate is unbounded); such a step moves a link at most twice its clearance, far less than any
//! link's thickness, so an overlap is seen at the next query and the step is taken back and
//! replaced by the safe one. A group of prismatic joints only translates its links (every point
//! by the same vector): its step is the exact linear sweep of each link to `gap/2` (parry's
//! shape cast, as the approach uses), in one query instead of many.
//!
//! **Certified steps.** Where the cap binds (a link near a body, and the Newton estimate asks
//! for more than twice the safe step, or nothing approaches: a finger sliding along a face), a
//! longer step is tried and taken only when it is proven safe: the convex hull of each link's
//! pieces at the step's two ends, grown by the bulge of the links' curved paths, keeps `gap/2`
//! from every body (`certified_sweep`, where the bound and its proof are written out). Such a
//! step never overlaps, so it is never taken back; a step that cannot be certified leaves the
//! ordinary one. Any part of a certified step is certified too, so the self-collision fractions
//! below may shorten it. Those fractions need each link's displacement bound over the whole
//! step, and over a long one a point's speed can grow from its start: by the acceleration
//! bound, `|x'(s)| <= |x'(0)| + A s`, so a certified link's `B` is taken as `B + A D`.
//!
//! **Clearances from the last closest points.** Each link keeps the closest points of its
//! last exact clearance: a point of the link and a point of a body. Carried along with the link
//! to its new pose, the link's point is still on the link, so its distance to the body's point
//! bounds the link's distance from above, and the next clearance is asked for triangles within
//! 1.25 times that bound only (`World::clearance_within`: the plain query's answer from fewer
//! triangles, but for one difference of GJK's tolerance that errs low, in its docs). As a link
//! comes to its contact that bound is about the gap, against the 3 mm margin of the plain
//! query.
//!
//! **Far links that cannot set the step.** A link's clearance answered from the bodies' hulls
//! alone (`Clearance::hulls_only`: every piece beyond the margin of every 26-DOP) is kept with
//! the link's pose, and wherever the link moves it stays a lower bound, less how far the link's
//! points have moved (`Lower::at`). Before asking a link of a group for its clearance, that
//! bound is checked: when every link asked so far is beyond the margin and the bound is too,
//! and its safe step `(lb - gap/2) / B` is at least the smallest of theirs, the link cannot set
//! the group's step, and its query is passed over; where a link asked later comes within the
//! margin, the Newton estimates apply, and a link passed over is asked after all unless its
//! bound allows twice the step (the cap of an accelerated step). A certified step asks the
//! links passed over, since its bulge cap and its cover test take each link's clearance. So
//! every decision of a round is what it was with every link asked. The links are asked
//! smallest bound-step first.
//!
//! **The hand against itself.** The hand's own links are bodies for each other, except pairs
//! joined by a joint, pairs the hand file excludes, and pairs already within the gap in the
//! preshape's open state (they are built into each other). Each round every group proposes its
//! step from the same state; then every pair of links of which at least one moves is checked
//! over the joint motion of the round, at fractions `t` of the steps: a pair whose bounding
//! spheres stay apart by more than their combined motion bound `B_a ds_a + B_b ds_b`, or whose
//! links only turn about one common axis direction and whose extents along it are more than
//! the gap apart, cannot meet; the others advance `t` conservatively
//! (`t += (d(t) - gap/2) / (B_a ds_a + B_b ds_b)`) until `t = 1` or the pair is within the gap.
//! The groups joined by such pairs then take the smallest such fraction of their steps, and a
//! pair that met touches: both of its links stop their chains. So jaws closing on nothing stop a
//! gap apart, fingers do not pass through each other, and groups that come nowhere near each
//! other step exactly as alone.

use crate::certified_sweep::chain_acceleration;
use crate::collision::{BodyKind, Clearance};
use crate::hand::{HandModel, HandState, LinkId, Preshape};
use crate::math::{Pose, Pt3, Vec3};
use crate::simulate::TrialContext;

/// What a link touched when it stopped its chain.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Touched {
    /// A body of the scene.
    Body(BodyKind),
    /// Another link of the hand.
    Link(LinkId),
}

/// Why joints stopped while closing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stop {
    /// `link` touched something, stopping the joints before it.
    Touch {
        /// The link that touched.
        link: LinkId,
        /// What it touched.
        touched: Touched,
    },
    /// Joint `joint` reached its limit.
    Limit {
        /// The joint index.
        joint: usize,
    },
    /// A group used up its iteration budget (`max_close_iterations`) and stopped where it was.
    Budget {
        /// The group's lead joint.
        joint: usize,
    },
}

/// The per-hand constants of closing, computed once per plan.
#[derive(Clone, Debug)]
pub struct ClosingModel {
    /// For each link, the moving joints between the root and it, root first.
    ancestors: Vec<Vec<usize>>,
    /// For each link, `rho` about its own joint (0 when prismatic or fixed).
    own_radius: Vec<f64>,
    /// Bounding sphere (link frame) of each piece of each link.
    spheres: Vec<Vec<(Pt3, f64)>>,
    /// For each link, a centre (link frame: its vertices' box's) and the largest distance of
    /// its vertices from it.
    balls: Vec<(Pt3, f64)>,
    /// Per preshape (in [`Preshape::ALL`] order): the link pairs checked against each other.
    pairs: [Vec<(usize, usize)>; 4],
    /// Per preshape: which of those pairs can never meet when closing from its open state
    /// (their slabs, see [`slab_separated`]), a constant of the hand like the pairs.
    separated: [Vec<bool>; 4],
}

impl ClosingModel {
    /// The constants of `hand`; pairs within `gap` in a preshape's open state are left out.
    pub fn new(hand: &HandModel, world_gap: f64) -> Self {
        let n = hand.links.len();
        let ancestors: Vec<Vec<usize>> = (0..n).map(|l| hand.ancestor_joints(l)).collect();
        let own_radius = (0..n).map(|l| hand.parent_joint(l).map_or(0.0, |j| hand.joints[j].radius_in_child(hand.links[l].vertices()))).collect();
        let spheres = hand.links.iter().map(|l| l.pieces.iter().map(|p| p.bounding_sphere()).collect()).collect();
        let balls = hand
            .links
            .iter()
            .map(|l| {
                let (lo, hi) = l.vertices().fold((Vec3::repeat(f64::INFINITY), Vec3::repeat(f64::NEG_INFINITY)), |(lo, hi), v| (lo.inf(&v.coords), hi.sup(&v.coords)));
                let c = if lo.x <= hi.x { Pt3::from((lo + hi) * 0.5) } else { Pt3::origin() };
                (c, l.vertices().map(|v| (v - c).norm()).fold(0.0, f64::max))
            })
            .collect();
        let pairs = Preshape::ALL.map(|p| {
            let Some(state) = hand.preshapes[p.index()].as_ref() else { return Vec::new() };
            let poses = hand.link_poses(state);
            let mut out = Vec::new();
            for a in 0..n {
                for b in a + 1..n {
                    if hand.links[a].pieces.is_empty() || hand.links[b].pieces.is_empty() || hand.pair_excluded(a, b) {
                        continue;
                    }
                    if link_distance(hand, &[], a, &poses[a].1, b, &poses[b].1) > world_gap {
                        out.push((a, b));
                    }
                }
            }
            out
        });
        let mut cm = Self { ancestors, own_radius, spheres, balls, pairs, separated: Default::default() };
        cm.separated = Preshape::ALL.map(|p| match hand.preshapes[p.index()].as_ref() {
            Some(state) => cm.separated_from(hand, world_gap, state, &cm.pairs[p.index()]),
            None => Vec::new(),
        });
        cm
    }

    /// For each pair of `pairs`, whether it can never meet when closing from `state`.
    fn separated_from(&self, hand: &HandModel, gap: f64, state: &HandState, pairs: &[(usize, usize)]) -> Vec<bool> {
        let moving: Vec<bool> = (0..hand.joints.len()).map(|j| hand.closes(j)).collect();
        let groups = form_groups(hand, self, &moving, Vec::new());
        let poses = hand.link_poses_opt(state);
        let mut group_of: Vec<Option<usize>> = vec![None; hand.links.len()];
        for (gi, g) in groups.iter().enumerate() {
            for &l in &g.links {
                group_of[l] = Some(gi);
            }
        }
        pairs.iter().map(|&(a, b)| slab_separated(hand, self, gap, &groups, &group_of, a, b, &poses)).collect()
    }

    /// The link pairs checked against each other when closing from `preshape`'s open state.
    pub fn pairs(&self, preshape: Preshape) -> &[(usize, usize)] {
        &self.pairs[preshape.index()]
    }

    /// The smallest certified distance (m) between the links of `preshape`'s checked pairs
    /// ([`ClosingModel::pairs`]) in `state`; infinite when the hand has no such pair.
    pub fn self_clearance(&self, hand: &HandModel, preshape: Preshape, state: &HandState) -> f64 {
        let poses = hand.link_poses(state);
        self.pairs(preshape).iter().map(|&(a, b)| link_distance(hand, &self.spheres, a, &poses[a].1, b, &poses[b].1)).fold(f64::INFINITY, f64::min)
    }
}

/// A lower bound of the distance between links `a` and `b` from their pieces' bounding spheres
/// (`spheres[l][k]`, link frame).
fn sphere_distance(spheres: &[Vec<(Pt3, f64)>], a: usize, pa: &Pose, b: usize, pb: &Pose) -> f64 {
    let mut best = f64::INFINITY;
    for (ca, ra) in &spheres[a] {
        let wa = pa * ca;
        for (cb, rb) in &spheres[b] {
            best = best.min((wa - pb * cb).norm() - ra - rb);
        }
    }
    best.max(0.0)
}

/// A certified lower bound of the distance between links `a` and `b` at their poses (0 when
/// they overlap). With `spheres` (the pieces' bounding spheres, or none), piece pairs whose
/// spheres are already farther apart than the best distance so far are skipped.
fn link_distance(hand: &HandModel, spheres: &[Vec<(Pt3, f64)>], a: usize, pa: &Pose, b: usize, pb: &Pose) -> f64 {
    let mut best = f64::INFINITY;
    for (i, p) in hand.links[a].pieces.iter().enumerate() {
        let xa = pa * p.local;
        for (k, q) in hand.links[b].pieces.iter().enumerate() {
            if let (Some(sa), Some(sb)) = (spheres.get(a), spheres.get(b)) {
                let ((ca, ra), (cb, rb)) = (sa[i], sb[k]);
                if (pa * ca - pb * cb).norm() - ra - rb >= best {
                    continue;
                }
            }
            let xb = pb * q.local;
            let d = crate::collision::convex_distance(&xa, p.shape.as_ref(), &xb, q.shape.as_ref());
            best = best.min(d);
            if best <= 0.0 {
                return 0.0;
            }
        }
    }
    best
}

/// A motion group while it moves.
#[derive(Clone, Debug)]
struct Group {
    /// Its joints, in joint order; `joints[0]` is the lead.
    joints: Vec<usize>,
    /// Normalised rate of each joint (`rates[0]` is +-1).
    rates: Vec<f64>,
    /// The links it moves that have geometry.
    links: Vec<usize>,
    /// Iterations used.
    iterations: u32,
    /// The joint values to go back to when an accelerated step overlaps.
    undo: Option<Vec<f64>>,
    /// How many safe steps the next certified step tries ([`TrialContext::certified_step`]).
    trust: f64,
}

/// The motion bound and the clearance of one moving link, for one round.
#[derive(Clone, Copy, Debug)]
struct LinkMotion {
    bound: f64,
    clearance: Clearance,
    /// False when `clearance` is a lower bound that stood in for the query
    /// (`TrialContext::link_motions`).
    asked: bool,
}

/// A link's closest points to a body at some pose of the link: a point of the link and a
/// point of a body, so that wherever the link moves, the distance between the link's point
/// carried along and the body's point is an upper bound of the link's distance to the bodies.
#[derive(Clone, Copy, Debug)]
struct Witness {
    /// The link's pose (plan frame) when they were found.
    link_pose: Pose,
    /// The point on the link (plan frame, at `link_pose`).
    on_link: Pt3,
    /// The point on the body (plan frame).
    on_body: Pt3,
}

impl Witness {
    /// The upper bound of the link's distance (m) at pose `at`.
    fn upper(&self, at: &Pose) -> f64 {
        let carried = at * self.link_pose.inverse_transform_point(&self.on_link);
        (carried - self.on_body).norm()
    }
}

/// A link's clearance when it was last asked, and its pose (plan frame) then.
#[derive(Clone, Copy, Debug)]
struct Lower {
    distance: f64,
    pose: Pose,
}

impl Lower {
    /// A lower bound of the link's clearance at pose `at`, for a link whose vertices lie within
    /// `radius` of the point `centre` (link frame): the clearance less the farthest any point
    /// of the link has moved. A point `v` moves by `(x1 - x0) + (R1 - R0)(v - centre)`, with
    /// `x` where the centre is, and `|(R1 - R0) w| = |(R1 R0^-1 - I) R0 w| <= 2 sin(theta / 2)
    /// |w|` with `theta` the angle of `R1 R0^-1`; a piece lies in the hull of its vertices, and
    /// the distance to a body moves by no more than the point does. GJK's distance may exceed
    /// the truth by its tolerance, `1e-9 (1 + d)` (`collision::convex_distance_with`), which is
    /// taken off too, so that the bound is below the next distance GJK gives.
    fn at(&self, at: &Pose, (centre, radius): (Pt3, f64)) -> f64 {
        let shift = (at * centre - self.pose * centre).norm();
        let turn = (at.rotation * self.pose.rotation.inverse()).angle();
        self.distance - 1e-9 * (1.0 + self.distance) - shift - 2.0 * (0.5 * turn).sin() * radius
    }
}

/// Form the motion groups of the moving joints, keeping `old` groups whose joints are the same.
fn form_groups(hand: &HandModel, cm: &ClosingModel, moving: &[bool], old: Vec<Group>) -> Vec<Group> {
    let n = hand.joints.len();
    let mut label: Vec<usize> = (0..n).collect();
    fn find(label: &mut [usize], mut i: usize) -> usize {
        while label[i] != i {
            label[i] = label[label[i]];
            i = label[i];
        }
        i
    }
    let moving_joints: Vec<usize> = (0..n).filter(|&j| moving[j]).collect();
    for &b in &moving_joints {
        for &a in &moving_joints {
            if a != b && hand.is_ancestor_joint(a, b) {
                let (ra, rb) = (find(&mut label, a), find(&mut label, b));
                label[ra.max(rb)] = ra.min(rb);
            }
        }
    }
    let mut sets: Vec<Vec<usize>> = Vec::new();
    let mut root_of: Vec<Option<usize>> = vec![None; n];
    for &j in &moving_joints {
        let r = find(&mut label, j);
        match root_of[r] {
            Some(k) => sets[k].push(j),
            None => {
                root_of[r] = Some(sets.len());
                sets.push(vec![j]);
            }
        }
    }
    let mut old = old;
    sets.into_iter()
        .map(|joints| {
            if let Some(k) = old.iter().position(|g| g.joints == joints) {
                return old.swap_remove(k);
            }
            let speed = |j: usize| hand.closing_rate(j);
            let lead = speed(joints[0]).abs();
            let rates = joints.iter().map(|&j| speed(j) / lead).collect();
            let links = (0..hand.links.len())
                .filter(|&l| !hand.links[l].pieces.is_empty() && cm.ancestors[l].iter().any(|j| joints.contains(j)))
                .collect();
            Group { joints, rates, links, iterations: 0, undo: None, trust: INITIAL_TRUST }
        })
        .collect()
}

/// Velocity (m per unit of `s`) of the point `p` (world) under joint `j` moving at rate `rate`,
/// with `frame` the joint frame in the world.
fn point_velocity(hand: &HandModel, j: usize, frame: &Pose, rate: f64, p: &Pt3) -> Vec3 {
    let axis = frame.rotation * hand.joints[j].axis().unwrap_or_else(Vec3::z);
    if hand.joints[j].is_prismatic() {
        axis * rate
    } else {
        axis.cross(&(p.coords - frame.translation.vector)) * rate
    }
}

/// The joint step that would close `gap` between the closest points `(on link, on body)` if
/// the link point kept its velocity (a Newton step on the distance); `None` when not approaching.
fn newton_step(witness: &(Pt3, Pt3), gap: f64, velocity: Vec3) -> Option<f64> {
    let (a, c) = witness;
    let n = (c - a).try_normalize(1e-15)?;
    let rate = velocity.dot(&n);
    (rate > 1e-9).then(|| gap / rate)
}

/// The step taken: the safe one, lengthened toward the Newton estimate by at most a factor of
/// `ACCELERATION` (module docs); `newton` is `None` when every link is near a body and none
/// approaches it, an unbounded estimate, so the step is the full factor.
fn accelerated_step(safe: f64, newton: Option<f64>) -> f64 {
    const ACCELERATION: f64 = 2.0;
    match newton {
        Some(n) if n > safe => n.min(ACCELERATION * safe),
        Some(_) => safe,
        None => ACCELERATION * safe,
    }
}

/// The trust of a new group: its first certified step tries this many safe steps. This and the
/// next four were chosen by measurement (bench/README.md, "Closing: certified steps").
const INITIAL_TRUST: f64 = 16.0;
/// The most safe steps a certified step tries.
const MAX_TRUST: f64 = 256.0;
/// The fewest safe steps a certified step tries.
const MIN_TRUST: f64 = 4.0;
/// A certified step goes at most this share of the way the Newton estimate gives.
const APPROACH_SHARE: f64 = 0.9;
/// A certified step's bulge is at most this share of each link's clearance (less `gap/2`).
const BULGE_SHARE: f64 = 0.04;

/// The room of joint `j` in its closing direction (`rate`'s sign), in joint units.
fn room(hand: &HandModel, j: usize, q: f64, rate: f64) -> f64 {
    let joint = &hand.joints[j];
    if rate > 0.0 {
        joint.upper - q
    } else {
        q - joint.lower
    }
}

impl TrialContext<'_> {
    /// Close the hand from `state` (the open state of `preshape`) at palm pose `palm`; returns
    /// the final state and why joints stopped (module docs).
    pub fn close(&self, palm: &Pose, state: &HandState, preshape: Preshape) -> (HandState, Vec<Stop>) {
        let hand = self.hand;
        let cm = &self.closing;
        let s = &self.settings;
        let target = 0.5 * s.gap;
        let mut st = state.clone();
        let mut stops = Vec::new();
        let mut moving: Vec<bool> = (0..hand.joints.len()).map(|j| hand.closes(j)).collect();
        let mut groups = form_groups(hand, cm, &moving, Vec::new());
        let used = hand.preshape_used(preshape).unwrap_or(preshape);
        let pairs = cm.pairs(used);
        let mut self_touch: Vec<Option<usize>> = vec![None; hand.links.len()];
        let mut lower_bounds = vec![f64::NAN; pairs.len()];
        // Pairs that only turn about one axis direction with extents apart along it never meet;
        // joints only stop while closing, so what holds at the start holds to the end. From the
        // preshape's own open state this is a constant of the hand.
        let own;
        let separated: &[bool] = if hand.preshapes[used.index()].as_ref().is_some_and(|open| open.q == state.q) {
            &cm.separated[used.index()]
        } else {
            own = cm.separated_from(hand, s.gap, &st, pairs);
            &own
        };
        let n_links = hand.links.len();
        // Per round: each group's step and each moving link's motion (buffers kept across rounds).
        let mut steps: Vec<Option<f64>> = Vec::new();
        let mut motions: Vec<Option<LinkMotion>> = Vec::new();
        let mut ms: Vec<(usize, LinkMotion)> = Vec::new();
        // Each link's last closest points, which bound its distance wherever it moves.
        let mut witnesses: Vec<Option<Witness>> = vec![None; n_links];
        // Each link's last asked clearance and its pose then: a lower bound of its clearance
        // wherever it moves, less how far its points have moved (`Lower::at`).
        let mut lower: Vec<Option<Lower>> = vec![None; n_links];
        while !groups.is_empty() {
            let poses = hand.link_poses_opt(&st);
            let mut changed = false;
            steps.clear();
            steps.resize(groups.len(), None);
            motions.clear();
            motions.resize(n_links, None);
            let mut restored = false;
            for (gi, g) in groups.iter_mut().enumerate() {
                if g.iterations >= s.max_close_iterations {
                    for &j in &g.joints {
                        moving[j] = false;
                    }
                    stops.push(Stop::Budget { joint: g.joints[0] });
                    changed = true;
                    continue;
                }
                g.iterations += 1;
                self.link_motions(g, &poses, palm, &mut witnesses, &mut lower, &mut ms);
                // An accelerated step that overlapped a body is taken back and replaced by a
                // safe one.
                if g.undo.is_some() && ms.iter().any(|(_, m)| m.clearance.distance <= 0.0) {
                    let back = g.undo.take().expect("checked");
                    for (k, &j) in g.joints.iter().enumerate() {
                        st.q[j] = back[k];
                    }
                    let poses0 = hand.link_poses_opt(&st);
                    let mut ms0 = Vec::new();
                    self.link_motions(g, &poses0, palm, &mut witnesses, &mut lower, &mut ms0);
                    let safe = ms0.iter().map(|(_, m)| (m.clearance.distance - target) / m.bound).fold(f64::INFINITY, f64::min).max(0.0);
                    let lead_room = room(hand, g.joints[0], st.q[g.joints[0]], g.rates[0]);
                    steps[gi] = Some(safe.min(lead_room));
                    for (l, m) in ms0 {
                        motions[l] = Some(m);
                    }
                    restored = true;
                    continue;
                }
                // Touches stop the joints before the touching link.
                let touching: Vec<(usize, Touched)> = ms
                    .iter()
                    .filter_map(|(l, m)| {
                        if m.clearance.distance <= s.gap {
                            Some((*l, Touched::Body(m.clearance.body.unwrap_or(BodyKind::Object))))
                        } else {
                            self_touch[*l].map(|o| (*l, Touched::Link(LinkId(o))))
                        }
                    })
                    .collect();
                if !touching.is_empty() {
                    for &(l, touched) in &touching {
                        for &j in &cm.ancestors[l] {
                            if g.joints.contains(&j) {
                                moving[j] = false;
                            }
                        }
                        stops.push(Stop::Touch { link: LinkId(l), touched });
                    }
                    self.stop_rigid_couplings(g, &mut moving);
                    changed = true;
                    continue;
                }
                // Joints at their limits stop.
                let mut at_limit = false;
                for (k, &j) in g.joints.iter().enumerate() {
                    if room(hand, j, st.q[j], g.rates[k]) <= 1e-12 {
                        moving[j] = false;
                        stops.push(Stop::Limit { joint: j });
                        at_limit = true;
                    }
                }
                if at_limit {
                    self.stop_rigid_couplings(g, &mut moving);
                    changed = true;
                    continue;
                }
                // A group that only translates (prismatic joints): the exact linear sweep of each
                // link to the target distance, as the approach does, in one query.
                if g.joints.iter().all(|&j| hand.joints[j].is_prismatic()) {
                    let lead_room = room(hand, g.joints[0], st.q[g.joints[0]], g.rates[0]);
                    let mut ds = lead_room;
                    for (l, _) in &ms {
                        let mut v = Vec3::zeros();
                        for (k, &j) in g.joints.iter().enumerate() {
                            if cm.ancestors[*l].contains(&j) {
                                v += (palm * hand.joint_frame(j, &poses)).rotation * hand.joints[j].axis().unwrap_or_else(Vec3::z) * g.rates[k];
                            }
                        }
                        let speed = v.norm();
                        if speed <= 0.0 {
                            continue;
                        }
                        let pose_l = palm * poses[*l].unwrap_or_else(Pose::identity);
                        if let Some((t, _)) = self.world.sweep(&hand.links[*l], &pose_l, &(v / speed), speed * ds, target) {
                            ds = ds.min(t / speed);
                        }
                    }
                    steps[gi] = Some(ds);
                    for &(l, m) in &ms {
                        motions[l] = Some(m);
                    }
                    continue;
                }
                // The step: safe, or accelerated toward the Newton estimate.
                let mut safe = f64::INFINITY;
                let mut newton: Option<f64> = None;
                let mut approach: Option<f64> = None;
                for (l, m) in &ms {
                    let safe_l = (m.clearance.distance - target) / m.bound;
                    safe = safe.min(safe_l);
                    let n_l = match m.clearance.witness {
                        Some(w) => {
                            let mut v = Vec3::zeros();
                            for (k, &j) in g.joints.iter().enumerate() {
                                if cm.ancestors[*l].contains(&j) {
                                    let frame = palm * hand.joint_frame(j, &poses);
                                    v += point_velocity(hand, j, &frame, 1.0, &w.0) * g.rates[k];
                                }
                            }
                            let n = newton_step(&w, m.clearance.distance - target, v);
                            if let Some(n) = n {
                                approach = Some(approach.map_or(n, |a: f64| a.min(n)));
                            }
                            n
                        }
                        None => Some(safe_l),
                    };
                    newton = match (newton, n_l) {
                        (Some(a), Some(c)) => Some(a.min(c)),
                        (a, None) => a,
                        (None, c) => c,
                    };
                }
                let ds = accelerated_step(safe, newton);
                g.undo = (ds > safe).then(|| g.joints.iter().map(|&j| st.q[j]).collect());
                let lead_room = room(hand, g.joints[0], st.q[g.joints[0]], g.rates[0]);
                let mut ds = ds.min(lead_room);
                if let Some((long, accel)) = self.certified_step(g, &ms, &poses, palm, &st, safe, ds, approach) {
                    ds = long;
                    g.undo = None;
                    // The hand's own pairs are checked with each link's speed bound; over a
                    // long step the speed can grow, by at most `A` per unit of step:
                    // `|x'(s)| <= |x'(0)| + A s <= B + A D`.
                    for ((_, m), a) in ms.iter_mut().zip(accel) {
                        m.bound += a * long;
                    }
                }
                steps[gi] = Some(ds);
                for &(l, m) in &ms {
                    motions[l] = Some(m);
                }
            }
            self_touch.iter_mut().for_each(|t| *t = None);
            if steps.iter().any(Option::is_some) {
                let poses = if restored { hand.link_poses_opt(&st) } else { poses };
                self.limit_self_motion(&groups, &mut steps, &motions, &poses, &st, pairs, separated, &mut lower_bounds, &mut self_touch);
                for (g, ds) in groups.iter().zip(&steps) {
                    let Some(ds) = *ds else { continue };
                    for (k, &j) in g.joints.iter().enumerate() {
                        let q = st.q[j] + g.rates[k] * ds;
                        st.q[j] = if k == 0 { q } else { hand.joints[j].clamp(q) };
                    }
                }
            }
            if changed {
                groups = form_groups(hand, cm, &moving, groups);
            }
        }
        (st, stops)
    }

    /// A step longer than `ds`, the ordinary step, that every link of group `g` is certified to
    /// take without coming within `gap/2` of a body (module docs, "certified steps"), with the
    /// acceleration bound `A` of each link of `ms` (m per unit of step squared), or `None`.
    ///
    /// Tried only where the ordinary step is held by its cap: some link of the group is near a
    /// body (within `exact_clearance`), and the links' Newton estimate `approach` (from their
    /// closest points; `None` when none approaches) asks for more than twice the safe step
    /// `safe`. The step tried is `g.trust` safe steps, capped so that no joint of the group
    /// reaches its limit inside it (the motion stays smooth), at [`APPROACH_SHARE`] of the Newton
    /// estimate, and so that each link's bulge `A D^2 / 8` is at most [`BULGE_SHARE`] of its
    /// clearance; the trust doubles when a step is certified and halves when not. Only groups
    /// whose links turn about parallel revolute axes are tried (the bound `A` is for those).
    #[allow(clippy::too_many_arguments)]
    fn certified_step(&self, g: &mut Group, ms: &[(usize, LinkMotion)], poses: &[Option<Pose>], palm: &Pose, st: &HandState, safe: f64, ds: f64, approach: Option<f64>) -> Option<(f64, Vec<f64>)> {
        let hand = self.hand;
        let cm = &self.closing;
        let target = 0.5 * self.settings.gap;
        let near = ms.iter().any(|(_, m)| m.clearance.distance <= self.settings.exact_clearance);
        let capped = approach.is_none_or(|n| n > 2.0 * safe);
        if !(safe > 0.0 && near && capped) {
            return None;
        }
        let mut step = g.trust * safe;
        if let Some(n) = approach {
            step = step.min(APPROACH_SHARE * n);
        }
        for (k, &j) in g.joints.iter().enumerate() {
            step = step.min(room(hand, j, st.q[j], g.rates[k]) / g.rates[k].abs());
        }
        // Each link's acceleration bound (`certified_sweep`'s module docs).
        let mut accel = Vec::with_capacity(ms.len());
        // Each link's clearance; a link whose query was passed over (`link_motions`) is asked
        // now, since the bound that stood in for it would hold the step shorter.
        let mut clearance = Vec::with_capacity(ms.len());
        let mut chain = Vec::new();
        for (l, m) in ms {
            chain.clear();
            for &j in &cm.ancestors[*l] {
                let Some(k) = g.joints.iter().position(|&x| x == j) else { continue };
                if hand.joints[j].is_prismatic() {
                    return None;
                }
                let frame = palm * hand.joint_frame(j, poses);
                chain.push((frame.translation.vector, frame.rotation * hand.joints[j].axis().unwrap_or_else(Vec3::z), g.rates[k]));
            }
            let pose_l = palm * poses[*l].unwrap_or_else(Pose::identity);
            let a = chain_acceleration(&chain, hand.links[*l].vertices().map(|v| pose_l * v))?;
            let d = if m.asked { m.clearance.distance } else { self.world.clearance(&hand.links[*l], &pose_l, self.settings.exact_clearance).distance };
            clearance.push(d);
            if a > 0.0 {
                let room = d - target;
                if room <= 0.0 {
                    return None;
                }
                step = step.min((8.0 * BULGE_SHARE * room / a).sqrt());
            }
            accel.push(a);
        }
        if step.is_nan() || step <= ds * 1.01 {
            return None;
        }
        let mut end = st.clone();
        for (k, &j) in g.joints.iter().enumerate() {
            end.q[j] = hand.joints[j].clamp(st.q[j] + g.rates[k] * step);
        }
        let end_poses = hand.link_poses_opt(&end);
        let clear = ms.iter().zip(&accel).zip(&clearance).all(|(((l, m), a), d)| {
            // A link whose clearance covers its whole motion needs no sweep: its points move
            // at most `B D + A D^2 / 2` (their speed grows from at most `B` by at most `A`).
            if d - target >= (m.bound + 0.5 * a * step) * step {
                return true;
            }
            let p0 = palm * poses[*l].unwrap_or_else(Pose::identity);
            let p1 = palm * end_poses[*l].unwrap_or_else(Pose::identity);
            self.world.sweep_clear(&hand.links[*l], &p0, &p1, target + a * step * step / 8.0)
        });
        if clear {
            g.trust = (g.trust * 2.0).min(MAX_TRUST);
            Some((step, accel))
        } else {
            g.trust = (g.trust * 0.5).max(MIN_TRUST);
            None
        }
    }

    /// A joint without breakaway stops when a joint of the same DOF before it in its chain has
    /// stopped.
    fn stop_rigid_couplings(&self, g: &Group, moving: &mut [bool]) {
        let hand = self.hand;
        for &j in &g.joints {
            if !moving[j] || hand.joints[j].breakaway {
                continue;
            }
            let dof = hand.joints[j].dof;
            if g.joints.iter().any(|&a| a != j && !moving[a] && hand.joints[a].dof == dof && hand.is_ancestor_joint(a, j)) {
                moving[j] = false;
            }
        }
    }

    /// The clearance and motion bound of each link of group `g` at link poses `poses`, in
    /// `g.links` order.
    ///
    /// `lower` holds each link's last clearance from the hulls alone, with its pose then; a
    /// link's query may be passed over with that bound standing in for it (module docs, "far
    /// links that cannot set the step"; `LinkMotion::asked` is false then), and `lower` takes
    /// each answer asked. When every link is beyond `exact_clearance`, the round's step is the
    /// smallest safe step `(d_L - gap/2) / B_L` (no Newton estimate or certified step applies),
    /// so a link whose bound's step is at least the smallest of the links asked cannot change
    /// it: its answer is at least its bound. With a link within the margin, an accelerated step
    /// is at most twice the safe one, so a link passed over whose bound's step is at least
    /// twice the smallest changes neither the step nor the Newton estimate's cap.
    fn link_motions(&self, g: &Group, poses: &[Option<Pose>], palm: &Pose, witnesses: &mut [Option<Witness>], lower: &mut [Option<Lower>], out: &mut Vec<(usize, LinkMotion)>) {
        let hand = self.hand;
        let cm = &self.closing;
        let target = 0.5 * self.settings.gap;
        let far = self.settings.exact_clearance;
        out.clear();
        out.extend(g.links.iter().map(|&l| {
                let pose_l = poses[l].unwrap_or_else(Pose::identity);
                let mut bound = 0.0;
                for (k, &j) in g.joints.iter().enumerate() {
                    if !cm.ancestors[l].contains(&j) {
                        continue;
                    }
                    let rho = if hand.parent_joint(l) == Some(j) {
                        cm.own_radius[l]
                    } else if hand.joints[j].is_prismatic() {
                        1.0
                    } else {
                        let rel = hand.joint_frame(j, poses).inv_mul(&pose_l);
                        let axis = hand.joints[j].axis().unwrap_or_else(Vec3::z);
                        let dh = matches!(hand.joints[j].motion, crate::hand::JointMotion::Dh(_));
                        hand.links[l]
                            .vertices()
                            .map(|v| {
                                let p = (rel * v).coords;
                                if dh {
                                    p.xy().norm()
                                } else {
                                    (p - axis * p.dot(&axis)).norm()
                                }
                            })
                            .fold(0.0, f64::max)
                    };
                    let rho = if hand.parent_joint(l) == Some(j) && hand.joints[j].is_prismatic() { 1.0 } else { rho };
                    bound += g.rates[k].abs() * rho;
                }
                (l, LinkMotion { bound, clearance: Clearance { distance: f64::NAN, body: None, witness: None, hulls_only: false }, asked: true })
        }));
        // Each link's lower bound now (NaN when unknown), and the links smallest bound-step
        // first (unknown bounds first of all).
        let mut bounds = [f64::NAN; 8];
        for (k, (l, _)) in out.iter().enumerate().take(bounds.len()) {
            if let Some(lo) = &lower[*l] {
                bounds[k] = lo.at(&(palm * poses[*l].unwrap_or_else(Pose::identity)), cm.balls[*l]);
            }
        }
        let by_bound = |k: usize| {
            let (_, m) = out[k];
            let lb = bounds.get(k).copied().unwrap_or(f64::NAN);
            if lb.is_nan() { f64::NEG_INFINITY } else { (lb - target) / m.bound }
        };
        let n = out.len();
        let (mut inline, mut heap) = ([0usize; 8], Vec::new());
        let order: &mut [usize] = if n <= inline.len() {
            &mut inline[..n]
        } else {
            heap.resize(n, 0);
            &mut heap[..]
        };
        for (k, o) in order.iter_mut().enumerate() {
            *o = k;
        }
        order.sort_by(|&a, &b| by_bound(a).total_cmp(&by_bound(b)));
        let (mut all_far, mut least, mut passed) = (true, f64::INFINITY, Vec::new());
        let mut ask = |k: usize, out: &mut Vec<(usize, LinkMotion)>| {
            let l = out[k].0;
            let at = palm * poses[l].unwrap_or_else(Pose::identity);
            let upper = witnesses[l].as_ref().map_or(f64::INFINITY, |w| w.upper(&at));
            let clearance = self.world.clearance_within(&hand.links[l], &at, far, upper);
            if let Some((on_link, on_body)) = clearance.witness {
                witnesses[l] = Some(Witness { link_pose: at, on_link, on_body });
            }
            out[k].1.clearance = clearance;
            out[k].1.asked = true;
            lower[l] = clearance.hulls_only.then_some(Lower { distance: clearance.distance, pose: at });
            clearance.distance
        };
        for &k in order.iter() {
            let (_, m) = out[k];
            let lb = bounds.get(k).copied().unwrap_or(f64::NAN);
            let step = (lb - target) / m.bound;
            if least.is_finite() && lb > far && step >= if all_far { 1.0 } else { 2.0 } * least {
                out[k].1.clearance = Clearance { distance: lb, body: None, witness: None, hulls_only: false };
                out[k].1.asked = false;
                passed.push((k, step));
                continue;
            }
            let d = ask(k, out);
            all_far &= d > far;
            least = least.min((d - target) / m.bound);
        }
        // A link asked after one was passed over came within the margin: a link passed over
        // as in an all-far round is asked after all unless its bound allows twice the step.
        if !all_far {
            for (k, step) in passed {
                if step < 2.0 * least {
                    ask(k, out);
                }
            }
        }
    }

    /// Check the round's steps of every pair of hand links (module docs, "the hand against
    /// itself"): scale the steps of groups whose links would meet, and flag the links that meet.
    #[allow(clippy::too_many_arguments)]
    fn limit_self_motion(
        &self,
        groups: &[Group],
        steps: &mut [Option<f64>],
        motions: &[Option<LinkMotion>],
        poses: &[Option<Pose>],
        st: &HandState,
        pairs: &[(usize, usize)],
        separated: &[bool],
        lower_bounds: &mut [f64],
        self_touch: &mut [Option<usize>],
    ) {
        let hand = self.hand;
        let cm = &self.closing;
        let gap = self.settings.gap;
        let target = 0.5 * gap;
        let n = hand.links.len();
        // The stepping group of each link, and its displacement bound for the whole step.
        let mut group_of: Vec<Option<usize>> = vec![None; n];
        let mut delta = vec![0.0; n];
        for (gi, g) in groups.iter().enumerate() {
            let Some(ds) = steps[gi] else { continue };
            for &l in &g.links {
                group_of[l] = Some(gi);
                delta[l] = motions[l].map_or(0.0, |m| m.bound) * ds;
            }
        }
        let pose = |l: usize, p: &[Option<Pose>]| p[l].unwrap_or_else(Pose::identity);
        // The fraction of the round's steps each group may take, and the pairs that meet.
        let mut edges: Vec<(usize, Option<usize>, f64, usize, usize, usize)> = Vec::new();
        for (k, &(a, b)) in pairs.iter().enumerate() {
            if separated[k] || (group_of[a].is_none() && group_of[b].is_none()) {
                continue;
            }
            let reach = delta[a] + delta[b];
            // A distance known from an earlier round, less every motion since, is a lower bound.
            let lb = &mut lower_bounds[k];
            if *lb > reach + target {
                *lb -= reach;
                continue;
            }
            *lb = f64::NAN;
            let spheres = sphere_distance(&cm.spheres, a, &pose(a, poses), b, &pose(b, poses));
            if spheres > reach + target {
                lower_bounds[k] = spheres - reach;
                continue;
            }

            let d0 = link_distance(hand, &cm.spheres, a, &pose(a, poses), b, &pose(b, poses));
            if d0 > reach + target {
                lower_bounds[k] = d0 - reach;
                continue;
            }
            // Conservative advancement over the fraction t of the round's steps.
            let mut t = 0.0;
            let mut d = d0;
            let mut met = d <= gap;
            let mut iterations = 0;
            while !met && t < 1.0 && iterations < 200 {
                iterations += 1;
                t = if reach > 0.0 { (t + (d - target) / reach).min(1.0) } else { 1.0 };
                let at = self.interpolated(groups, steps, st, t);
                let (pa, pb) = (hand.link_pose_opt(&at, a).unwrap_or_else(Pose::identity), hand.link_pose_opt(&at, b).unwrap_or_else(Pose::identity));
                d = link_distance(hand, &cm.spheres, a, &pa, b, &pb);
                met = d <= gap;
            }
            if !met {
                lower_bounds[k] = d;
            }
            let ga = group_of[a].or(group_of[b]).expect("one moves");
            let gb = if group_of[a].is_some() { group_of[b] } else { None };
            // The part of the step the pair certified: up to where it met, or all of it, or
            // (out of iterations) as far as it got.
            edges.push((ga, gb, t, if met { a } else { usize::MAX }, b, k));
        }
        if edges.iter().all(|e| e.3 == usize::MAX && e.2 >= 1.0) {
            return;
        }
        // Groups joined by checked pairs move together: the smallest fraction of their
        // component.
        let m = groups.len();
        let mut label: Vec<usize> = (0..m).collect();
        fn find(label: &mut [usize], mut i: usize) -> usize {
            while label[i] != i {
                i = label[i];
            }
            i
        }
        for &(ga, gb, ..) in &edges {
            if let Some(gb) = gb {
                let (x, y) = (find(&mut label, ga), find(&mut label, gb));
                label[x.max(y)] = x.min(y);
            }
        }
        let mut fraction = vec![1.0f64; m];
        for &(ga, _, t, ..) in &edges {
            let r = find(&mut label, ga);
            fraction[r] = fraction[r].min(t);
        }
        for &(ga, _, t, a, b, k) in &edges {
            let r = find(&mut label, ga);
            if a != usize::MAX && t <= fraction[r] {
                self_touch[a] = Some(b);
                self_touch[b] = Some(a);
            }
            if fraction[r] < 1.0 {
                // The pair ends short of the state its distance was taken at.
                lower_bounds[k] = f64::NAN;
            }
        }
        for gi in 0..m {
            let f = fraction[find(&mut label, gi)];
            if f < 1.0 {
                if let Some(ds) = steps[gi].as_mut() {
                    *ds *= f;
                }
            }
        }
    }

    /// The state after a fraction `t` of every group's step.
    fn interpolated(&self, groups: &[Group], steps: &[Option<f64>], st: &HandState, t: f64) -> HandState {
        let mut at = st.clone();
        for (g, ds) in groups.iter().zip(steps) {
            let Some(ds) = *ds else { continue };
            for (k, &j) in g.joints.iter().enumerate() {
                at.q[j] = self.hand.joints[j].clamp(st.q[j] + g.rates[k] * ds * t);
            }
        }
        at
    }
}

/// True when links `a` and `b` only turn about axes along one direction `u` while their
/// extents along `u` are more than the gap apart: they cannot meet.
#[allow(clippy::too_many_arguments)]
fn slab_separated(hand: &HandModel, cm: &ClosingModel, gap: f64, groups: &[Group], group_of: &[Option<usize>], a: usize, b: usize, poses: &[Option<Pose>]) -> bool {
    // The common axis direction of a link's moving joints (palm frame), if they have one.
    let axis_of = |l: usize| -> Result<Option<Vec3>, ()> {
        let Some(gi) = group_of[l] else { return Ok(None) };
        let mut u: Option<Vec3> = None;
        for &j in cm.ancestors[l].iter().filter(|j| groups[gi].joints.contains(j)) {
            if hand.joints[j].is_prismatic() {
                return Err(());
            }
            let w = hand.joint_frame(j, poses).rotation * hand.joints[j].axis().unwrap_or_else(Vec3::z);
            match u {
                None => u = Some(w),
                Some(v) if v.cross(&w).norm() < 1e-9 => {}
                Some(_) => return Err(()),
            }
        }
        Ok(u)
    };
    let (Ok(ua), Ok(ub)) = (axis_of(a), axis_of(b)) else { return false };
    let u = match (ua, ub) {
        (Some(x), Some(y)) if x.cross(&y).norm() < 1e-9 => x,
        (Some(x), None) | (None, Some(x)) => x,
        _ => return false,
    };
    let extent = |l: usize| {
        let p = poses[l].unwrap_or_else(Pose::identity);
        hand.links[l].vertices().map(|v| u.dot(&(p * v).coords)).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| (lo.min(x), hi.max(x)))
    };
    let (a0, a1) = extent(a);
    let (b0, b1) = extent(b);
    a0 - b1 > gap || b0 - a1 > gap
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hand::barrett_bh8;
    use crate::test_common::rng::Rng;
    use crate::test_common::{random_pose, two_meshes_and_a_box};
    use nalgebra::{Translation3, Unit, UnitQuaternion};

    /// `Lower::at` never exceeds the clearance: a Barrett link's clearance at one pose, less its
    /// motion bound to a second pose (a turn of up to 0.4 rad about an axis through a point
    /// within 60 mm of the link, and a shift of up to 10 mm), against the clearance at the
    /// second pose, both exact (a 1 m margin), near two meshes and a box.
    #[test]
    fn a_clearance_less_the_motion_bound_is_below_the_clearance_after_the_motion() {
        let hand = barrett_bh8();
        let cm = ClosingModel::new(&hand, 1e-4);
        let mut rng = Rng(23);
        let world = two_meshes_and_a_box(&mut rng);
        let links: Vec<usize> = (0..hand.links.len()).filter(|&l| !hand.links[l].pieces.is_empty()).collect();
        let (mut informative, mut tight) = (0, 0);
        for case in 0..2000 {
            let l = links[case % links.len()];
            let link = &hand.links[l];
            let p0 = Pose::translation(rng.range(-0.2, 0.2), 0.0, 0.0) * random_pose(&mut rng, 0.1);
            let d0 = world.clearance(link, &p0, 1.0).distance;
            let axis = Unit::new_normalize(rng.unit3());
            let pivot = p0.translation.vector + Vec3::new(rng.range(-0.06, 0.06), rng.range(-0.06, 0.06), rng.range(-0.06, 0.06));
            let turn = UnitQuaternion::from_axis_angle(&axis, rng.range(-0.4, 0.4));
            let shift = Vec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)) * 0.01;
            let motion = Pose::from_parts(Translation3::from(pivot + shift), turn) * Pose::from_parts(Translation3::from(-pivot), UnitQuaternion::identity());
            let p1 = motion * p0;
            let lb = Lower { distance: d0, pose: p0 }.at(&p1, cm.balls[l]);
            let d1 = world.clearance(link, &p1, 1.0).distance;
            assert!(lb <= d1 + 1e-12, "case {case}: the bound {lb} exceeds the clearance {d1} (from {d0})");
            if lb > 0.0 {
                informative += 1;
                // The farthest a vertex actually moved, against the bound's share.
                let moved = link.vertices().map(|v| (p1 * v - p0 * v).norm()).fold(0.0, f64::max);
                if d0 - lb < 2.0 * moved {
                    tight += 1;
                }
            }
        }
        assert!(informative > 500, "{informative} cases with a positive bound");
        assert!(tight * 10 > informative * 9, "the bound is within twice the farthest vertex motion in {tight} of {informative}");
    }
}
