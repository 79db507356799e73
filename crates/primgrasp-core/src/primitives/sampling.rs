//! The four sampling parameters of the paper (section 4) and their automatic choice.
//!
//! The generation rules ([`crate::primitives::rules`]) fix some of the six dimensions of a grasp
//! starting pose; these parameters set how densely the remaining ones are sampled:
//!
//! - **planes** (odd, >= 1): for boxes and the side grasps of cylinders and cones, the number of
//!   start points along a line in the palm plane; odd so that the midpoint is always sampled.
//!   A box has one such count per edge direction ([`SamplingParams::box_planes`]).
//! - **divisions** of 360 deg (even, >= 2): points around each side-grasp circle of a cylinder or
//!   cone (and around a cone's bottom rim); for a sphere it sets both the elevation step
//!   `pi / (n/2)` and the azimuth count `(int)(n sin(theta)) + 1`.
//! - **rotations** (> 0): thumb orientations about the approach for the spherical preshape
//!   (spheres, cylinder and cone end grasps), spread evenly over 360 deg. The spherical preshape
//!   is 3-fold symmetric (fingers 120 deg apart), and the angles `k * 360/R` reduce to distinct
//!   angles modulo 120 deg exactly when `R` is not a multiple of 3, hence the rule.
//! - **flips** (1 or 2): the number of 180-degree rotations of the cylindrical preshape about the
//!   approach; 2 adds, for every box or side grasp, the copy with the thumb reversed.
//!
//! Automatic choice (GraspIt's "mode 2" and its coarser and finer modes, docs/generation.md).
//! Sizes are converted from metres to millimetres at this edge and truncated as C's
//! `(int)` does; `r`, `h` and the box edges `x` are in mm, `s = sqrt(r^2 + h^2)` is a cone's
//! slant height:
//!
//! | shape | density | planes | divisions | rotations | flips |
//! |---|---|---|---|---|---|
//! | cylinder | coarse | 1 | (int)(r/100)*4+4 | 2 | 1 * |
//! | cylinder | default | 2*(int)(h/100)+1 | (int)(r/100)*8+8 | 4 | 1 |
//! | cylinder | fine | 2*(int)(h/80)+3 | (int)(r/50)*16+16 | 4 | 2 |
//! | cone | coarse | 1 * | (int)(r/100)*4+4 * | 2 * | 1 * |
//! | cone | default | 2*(int)(s/100)+1 | (int)(r/100)*8+8 | 4 | 1 |
//! | cone | fine | 2*(int)(s/80)+3 * | (int)(r/50)*16+16 * | 4 * | 2 * |
//! | sphere | coarse | 1 * | (int)(r/100)*4+4 * | 2 * | 1 * |
//! | sphere | default | 1 * | (int)(r/100)*8+8 | 4 | 1 * |
//! | sphere | fine | 1 * | (int)(r/50)*16+16 | 4 * | 1 * |
//! | box | coarse | 1 per edge | 8 * | 4 * | 1 * |
//! | box | default | 2*(int)(x/100)+1 per edge | 8 * | 4 * | 1 |
//! | box | fine | 2*(int)(x/50)+1 per edge | 8 * | 4 * | 2 |
//!
//! Entries marked `*` are our choice, not GraspIt!'s (docs/generation.md): a cone follows the
//! cylinder row of the same density with the slant height in place of the height; a sphere
//! follows the cylinder's divisions and rotations; a parameter a shape does not use (planes and
//! flips for spheres, divisions and rotations for boxes) gets a valid neutral value (1, or the
//! default-mode 8 and 4) so that every automatic choice passes [`SamplingParams::validate`];
//! unspecified flips are 1 (as in the coarse cylinder, which GraspIt's 20 coarse mug
//! candidates confirm).

use thiserror::Error;

use crate::primitives::shape::PrimitiveShape;

/// The paper's four sampling parameters, plus the per-edge planes of a box.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct SamplingParams {
    /// Number of parallel planes (odd, >= 1). For a box it applies to every edge unless
    /// [`SamplingParams::box_planes`] is set.
    pub planes: u32,
    /// Number of divisions of 360 degrees (even, >= 2).
    pub divisions: u32,
    /// Number of thumb rotations of the spherical preshape about the approach (> 0, not a
    /// multiple of 3 where the spherical preshape is used).
    pub rotations: u32,
    /// Number of 180-degree rotations of the cylindrical preshape (1 or 2).
    pub flips: u32,
    /// Boxes only: planes along the box's local x, y and z edges (each odd, >= 1); `None` uses
    /// `planes` on all three. Ignored for other shapes.
    pub box_planes: Option<[u32; 3]>,
}

/// How densely [`SamplingParams::automatic`] samples: GraspIt's coarser, default ("mode 2") and
/// finer automatic modes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Density {
    /// Fewer candidates (GraspIt's coarser mode).
    Coarse,
    /// The paper's default: 50 to 100 candidates for hand-sized objects.
    #[default]
    Default,
    /// More candidates (GraspIt's finer mode).
    Fine,
}

/// A sampling parameter that breaks the paper's rules. Each message names the parameter, the
/// rule and the offending value.
#[derive(Clone, Debug, PartialEq, Eq, Error)]
pub enum SamplingError {
    /// `planes` is even or zero.
    #[error("planes must be odd and >= 1 (got {0})")]
    Planes(u32),
    /// A box's planes along one edge is even or zero.
    #[error("box planes along {axis} must be odd and >= 1 (got {value})")]
    BoxPlanes {
        /// The edge: "x", "y" or "z".
        axis: &'static str,
        /// The offending value.
        value: u32,
    },
    /// `divisions` is odd or below 2.
    #[error("divisions of 360 deg must be even and >= 2 (got {0})")]
    Divisions(u32),
    /// `rotations` is zero.
    #[error("rotations must be > 0 (got {0})")]
    Rotations(u32),
    /// `rotations` is a multiple of 3 for a shape grasped with the spherical preshape.
    #[error(
        "rotations must not be a multiple of 3 for a {shape} (the spherical preshape is 3-fold \
         symmetric, the grasps would repeat) (got {value})"
    )]
    RotationsMultipleOfThree {
        /// The shape kind ("sphere", "cylinder", "cone").
        shape: &'static str,
        /// The offending value.
        value: u32,
    },
    /// `flips` is not 1 or 2.
    #[error("flips (number of 180-degree rotations) must be 1 or 2 (got {0})")]
    Flips(u32),
    /// More overrides than primitives were given.
    #[error(
        "overrides must not outnumber the primitives ({overrides} overrides for {primitives} primitives)"
    )]
    TooManyOverrides {
        /// Number of overrides given.
        overrides: usize,
        /// Number of primitives.
        primitives: usize,
    },
    /// The parameters would give more candidates than a plan accepts.
    #[error(
        "the sampling gives up to {bound} candidates; at most {max} are accepted (lower planes, \
         divisions or rotations)"
    )]
    TooManyCandidates {
        /// The bound of [`crate::primitives::rules::candidate_bound`] summed so far.
        bound: u128,
        /// [`MAX_CANDIDATES`].
        max: usize,
    },
    /// An override for one primitive is invalid.
    #[error("primitive {index}: {source}")]
    InPrimitive {
        /// The primitive's index.
        index: usize,
        /// What is wrong with its parameters.
        source: Box<SamplingError>,
    },
}

impl Density {
    /// All densities, coarsest first.
    pub const ALL: [Density; 3] = [Self::Coarse, Self::Default, Self::Fine];

    /// The name used in files and the Python API: "coarse", "default", "fine".
    pub fn name(self) -> &'static str {
        match self {
            Self::Coarse => "coarse",
            Self::Default => "default",
            Self::Fine => "fine",
        }
    }

    /// Parse a name written by [`Density::name`].
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|d| d.name() == name)
    }
}

/// `(int)(len_mm / step_mm)` for a length given in metres, as GraspIt truncates sizes in mm.
///
/// A relative 1e-9 guards against a metre value like 0.3 landing just under an integer after
/// the conversion.
fn trunc_mm(len_m: f64, step_mm: f64) -> u32 {
    let q = len_m * 1000.0 / step_mm;
    (q + 1e-9 * q.abs().max(1.0)).floor().max(0.0) as u32
}

/// The most candidates one call of [`crate::primitives::rules::generate_all`] (so one plan)
/// generates: about three hours of simulation on one core at 10 ms a candidate, and a few
/// hundred megabytes of results. Larger requests are refused before anything is allocated.
pub const MAX_CANDIDATES: usize = 1_000_000;

impl SamplingParams {
    /// Parameters with `box_planes` unset.
    pub fn new(planes: u32, divisions: u32, rotations: u32, flips: u32) -> Self {
        Self { planes, divisions, rotations, flips, box_planes: None }
    }

    /// The same parameters with per-edge box planes (x, y, z).
    pub fn with_box_planes(self, box_planes: [u32; 3]) -> Self {
        Self { box_planes: Some(box_planes), ..self }
    }

    /// The planes along a box's local x, y and z edges: `box_planes`, or `planes` on all three.
    pub fn box_planes(&self) -> [u32; 3] {
        self.box_planes.unwrap_or([self.planes; 3])
    }

    /// Check the paper's rules: planes odd and at least 1 (for a box, each edge's), divisions
    /// even and at least 2, rotations positive and, for shapes with spherical-preshape grasps
    /// (spheres, cylinder and cone end grasps), not a multiple of 3, flips 1 or 2.
    ///
    /// All four are checked for every shape so that a parameter set means the same everywhere;
    /// only the multiple-of-3 rule depends on the shape (a box never uses the spherical preshape).
    pub fn validate(&self, shape: &PrimitiveShape) -> Result<(), SamplingError> {
        // Planes: odd so that the midpoint is sampled.
        if self.planes % 2 == 0 {
            return Err(SamplingError::Planes(self.planes));
        }
        if let PrimitiveShape::Box { .. } = shape {
            for (axis, value) in ["x", "y", "z"].into_iter().zip(self.box_planes()) {
                if value % 2 == 0 {
                    return Err(SamplingError::BoxPlanes { axis, value });
                }
            }
        }
        // Divisions: even, so that opposite directions are both sampled.
        if self.divisions < 2 || self.divisions % 2 != 0 {
            return Err(SamplingError::Divisions(self.divisions));
        }
        // Rotations: positive, and not repeating the 3-fold spherical preshape.
        if self.rotations == 0 {
            return Err(SamplingError::Rotations(self.rotations));
        }
        if !matches!(shape, PrimitiveShape::Box { .. }) && self.rotations % 3 == 0 {
            return Err(SamplingError::RotationsMultipleOfThree {
                shape: shape.kind(),
                value: self.rotations,
            });
        }
        // Flips: one grasp, or the grasp and its 180-degree copy.
        if !(1..=2).contains(&self.flips) {
            return Err(SamplingError::Flips(self.flips));
        }
        Ok(())
    }

    /// The automatic choice for a shape at a density (table in the module documentation).
    pub fn automatic(shape: &PrimitiveShape, density: Density) -> SamplingParams {
        use Density::*;
        match *shape {
            // Cylinder: planes from the height, divisions from the radius.
            PrimitiveShape::Cylinder { radius, height } => match density {
                Coarse => Self::new(1, trunc_mm(radius, 100.0) * 4 + 4, 2, 1),
                Default => Self::new(2 * trunc_mm(height, 100.0) + 1, trunc_mm(radius, 100.0) * 8 + 8, 4, 1),
                Fine => Self::new(2 * trunc_mm(height, 80.0) + 3, trunc_mm(radius, 50.0) * 16 + 16, 4, 2),
            },
            // Cone: as the cylinder, with the slant height along the side.
            PrimitiveShape::Cone { radius, height } => {
                let slant = radius.hypot(height);
                match density {
                    Coarse => Self::new(1, trunc_mm(radius, 100.0) * 4 + 4, 2, 1),
                    Default => {
                        Self::new(2 * trunc_mm(slant, 100.0) + 1, trunc_mm(radius, 100.0) * 8 + 8, 4, 1)
                    }
                    Fine => Self::new(2 * trunc_mm(slant, 80.0) + 3, trunc_mm(radius, 50.0) * 16 + 16, 4, 2),
                }
            }
            // Sphere: only divisions and rotations are used.
            PrimitiveShape::Sphere { radius } => match density {
                Coarse => Self::new(1, trunc_mm(radius, 100.0) * 4 + 4, 2, 1),
                Default => Self::new(1, trunc_mm(radius, 100.0) * 8 + 8, 4, 1),
                Fine => Self::new(1, trunc_mm(radius, 50.0) * 16 + 16, 4, 1),
            },
            // Box: planes per edge; `planes` holds the largest of them.
            PrimitiveShape::Box { size } => {
                let (per_edge, flips) = match density {
                    Coarse => ([1; 3], 1),
                    Default => (size.map(|x| 2 * trunc_mm(x, 100.0) + 1), 1),
                    Fine => (size.map(|x| 2 * trunc_mm(x, 50.0) + 1), 2),
                };
                let largest = per_edge.into_iter().max().unwrap_or(1);
                Self::new(largest, 8, 4, flips).with_box_planes(per_edge)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cyl(r: f64, h: f64) -> PrimitiveShape {
        PrimitiveShape::Cylinder { radius: r, height: h }
    }

    #[test]
    fn density_names_round_trip() {
        for d in Density::ALL {
            assert_eq!(Density::from_name(d.name()), Some(d));
        }
        assert_eq!(Density::from_name("medium"), None);
        assert_eq!(Density::default(), Density::Default);
    }

    #[test]
    fn mug_cylinders_follow_the_facts_sheet() {
        // Body r 50 mm h 100 mm: planes 2*1+1, divisions 0*8+8.
        assert_eq!(
            SamplingParams::automatic(&cyl(0.050, 0.100), Density::Default),
            SamplingParams::new(3, 8, 4, 1)
        );
        // Handle r 25 mm h 18 mm: planes 2*0+1.
        assert_eq!(
            SamplingParams::automatic(&cyl(0.025, 0.018), Density::Default),
            SamplingParams::new(1, 8, 4, 1)
        );
        // Coarse: planes 1, divisions 0*4+4, rotations 2.
        assert_eq!(
            SamplingParams::automatic(&cyl(0.050, 0.100), Density::Coarse),
            SamplingParams::new(1, 4, 2, 1)
        );
        // Fine body: planes 2*(int)(100/80)+3 = 5, divisions (int)(50/50)*16+16 = 32.
        assert_eq!(
            SamplingParams::automatic(&cyl(0.050, 0.100), Density::Fine),
            SamplingParams::new(5, 32, 4, 2)
        );
        // Fine handle: planes 2*0+3, divisions 0*16+16.
        assert_eq!(
            SamplingParams::automatic(&cyl(0.025, 0.018), Density::Fine),
            SamplingParams::new(3, 16, 4, 2)
        );
    }

    #[test]
    fn truncation_is_in_millimetres_and_robust_at_integers() {
        // 0.3 m is 300 mm exactly: (int)(300/100) = 3, not 2.
        assert_eq!(trunc_mm(0.3, 100.0), 3);
        assert_eq!(trunc_mm(0.29, 100.0), 2);
        assert_eq!(trunc_mm(0.0999, 100.0), 0);
        assert_eq!(trunc_mm(0.16, 80.0), 2);
        let box_p =
            SamplingParams::automatic(&PrimitiveShape::Box { size: [0.05, 0.1, 0.25] }, Density::Default);
        assert_eq!(box_p.box_planes(), [1, 3, 5]);
        assert_eq!(box_p.planes, 5);
        let box_f =
            SamplingParams::automatic(&PrimitiveShape::Box { size: [0.05, 0.1, 0.25] }, Density::Fine);
        assert_eq!((box_f.box_planes(), box_f.flips), ([3, 5, 11], 2));
        let box_c =
            SamplingParams::automatic(&PrimitiveShape::Box { size: [0.05, 0.1, 0.25] }, Density::Coarse);
        assert_eq!(box_c.box_planes(), [1, 1, 1]);
        // Cone r 100 h 200: slant 223.6 mm -> planes 2*2+1; divisions 1*8+8.
        let cone =
            SamplingParams::automatic(&PrimitiveShape::Cone { radius: 0.1, height: 0.2 }, Density::Default);
        assert_eq!(cone, SamplingParams::new(5, 16, 4, 1));
        // Sphere r 120: default 1*8+8, fine (int)(120/50)*16+16 = 48.
        let s = PrimitiveShape::Sphere { radius: 0.12 };
        assert_eq!(SamplingParams::automatic(&s, Density::Default).divisions, 16);
        assert_eq!(SamplingParams::automatic(&s, Density::Fine).divisions, 48);
    }

    #[test]
    fn automatic_choices_are_valid() {
        let shapes = [
            cyl(0.05, 0.1),
            cyl(0.3, 0.5),
            PrimitiveShape::Cone { radius: 0.2, height: 0.05 },
            PrimitiveShape::Sphere { radius: 0.04 },
            PrimitiveShape::Sphere { radius: 0.4 },
            PrimitiveShape::Box { size: [0.02, 0.3, 0.11] },
        ];
        for shape in &shapes {
            for d in Density::ALL {
                let p = SamplingParams::automatic(shape, d);
                assert_eq!(p.validate(shape), Ok(()), "{shape:?} {d:?} {p:?}");
            }
        }
    }

    #[test]
    fn bad_parameters_are_rejected_with_named_messages() {
        let c = cyl(0.05, 0.1);
        let e = SamplingParams::new(2, 8, 4, 1).validate(&c).unwrap_err();
        assert_eq!(e, SamplingError::Planes(2));
        assert_eq!(e.to_string(), "planes must be odd and >= 1 (got 2)");
        assert_eq!(SamplingParams::new(0, 8, 4, 1).validate(&c), Err(SamplingError::Planes(0)));
        assert_eq!(SamplingParams::new(1, 7, 4, 1).validate(&c), Err(SamplingError::Divisions(7)));
        assert_eq!(SamplingParams::new(1, 0, 4, 1).validate(&c), Err(SamplingError::Divisions(0)));
        assert_eq!(SamplingParams::new(1, 8, 0, 1).validate(&c), Err(SamplingError::Rotations(0)));
        let e = SamplingParams::new(1, 8, 4, 3).validate(&c).unwrap_err();
        assert_eq!(e, SamplingError::Flips(3));
        assert!(e.to_string().contains("flips") && e.to_string().contains("got 3"));
        assert_eq!(SamplingParams::new(1, 8, 4, 0).validate(&c), Err(SamplingError::Flips(0)));
        // Rotations 3 for a sphere: 0, 120, 240 deg are the same spherical grasp.
        let s = PrimitiveShape::Sphere { radius: 0.05 };
        let e = SamplingParams::new(1, 8, 3, 1).validate(&s).unwrap_err();
        assert_eq!(e, SamplingError::RotationsMultipleOfThree { shape: "sphere", value: 3 });
        assert!(e.to_string().contains("rotations") && e.to_string().contains("multiple of 3"));
        assert!(SamplingParams::new(1, 8, 6, 1).validate(&c).is_err());
        // A box has no spherical grasps: rotations 3 is harmless there.
        let b = PrimitiveShape::Box { size: [0.1; 3] };
        assert_eq!(SamplingParams::new(1, 8, 3, 1).validate(&b), Ok(()));
        let e = SamplingParams::new(1, 8, 4, 1).with_box_planes([1, 4, 3]).validate(&b).unwrap_err();
        assert_eq!(e, SamplingError::BoxPlanes { axis: "y", value: 4 });
        assert_eq!(e.to_string(), "box planes along y must be odd and >= 1 (got 4)");
    }
}
