//! Reflectors and movers resolved into what propagation needs: point scatterers (with their
//! motion), occluding boxes, and specular planes.
//!
//! Large planes (walls, floor) are represented twice, by choice: as a jittered grid of weak
//! diffuse point scatterers (spacing `scatterer_spacing_m`, ±¼ spacing seeded jitter so the grid
//! is no grating), and as a finite specular rectangle used by the image method and for the
//! plane's mirror return of the radar itself.

use crate::kin::{BodyState, Oscillator};
use crate::path::PathMotion;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

/// Half extents of a chair's seat box (m), its base at the chair's position.
pub(crate) const CHAIR_SEAT_HALF_M: [f64; 3] = [0.22, 0.22, 0.03];
/// Half extents of a chair's backrest box (m).
pub(crate) const CHAIR_BACK_HALF_M: [f64; 3] = [0.02, 0.22, 0.2];
/// Half extents of a 1.75 m person's torso box (m); its height scales with the person's.
pub(crate) const PERSON_TORSO_HALF_M: [f64; 3] = [0.12, 0.2, 0.35];
/// Shoulder-to-hand length of a 1.75 m person's arm (m).
pub(crate) const PERSON_ARM_M: f64 = 0.65;
/// Hip-to-foot length of a 1.75 m person's leg (m).
pub(crate) const PERSON_LEG_M: f64 = 0.85;
/// Length of the leg's top inside the torso box (hip pivot at 0.9 m, torso bottom at 0.8 m).
pub(crate) const PERSON_LEG_INSIDE_TORSO_M: f64 = 0.1;

/// Where a scatterer is and how it moves.
#[derive(Debug, Clone)]
pub(crate) enum Anchor {
    /// Fixed world position (m).
    Static(Vector3<f64>),
    /// Fixed point `local` (m) of mover body `body`.
    Body {
        /// Mover index.
        body: usize,
        /// Position in the mover frame (m).
        local: Vector3<f64>,
    },
    /// A limb tip of mover `body`: `pivot + length·(sin β, 0, −cos β)` in the mover frame, with
    /// the swing angle β(t) (rad) from an oscillator.
    Limb {
        /// Mover index.
        body: usize,
        /// Pivot in the mover frame (m).
        pivot: Vector3<f64>,
        /// Pivot-to-scatterer length (m).
        length_m: f64,
        /// β(t) (rad).
        swing: Oscillator,
    },
}

/// Aspect dependence of a scatterer's RCS about `axis`, θ the angle between the incidence
/// direction and `axis`, zero beyond 90° (the surface's back side):
/// - [`AspectLaw::Lobe`]: `σ(θ) = σ0 · 2^(−(2θ/bw)²)` (half power at θ = bw/2), a glint's lobe;
/// - [`AspectLaw::Cosine`]: `σ(θ) = σ0 · cosⁿθ`, a patch of rough surface (n = 2 is the
///   Lambertian backscatter law `σ⁰(θ) = σ⁰(0)·cos²θ`, e.g. Ulaby, Moore & Fung, *Microwave
///   Remote Sensing* vol. II, §12; docs/REALISM.md).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Aspect {
    /// Pattern axis, world (static) or mover frame (dynamic) (unit): a lobe's axis or a
    /// surface patch's outward normal.
    pub axis: Vector3<f64>,
    /// The pattern.
    pub law: AspectLaw,
}

/// The angular law of an [`Aspect`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum AspectLaw {
    /// Gaussian lobe of half-power full width `beamwidth_rad` (rad).
    Lobe {
        /// Half-power full width (rad).
        beamwidth_rad: f64,
    },
    /// `cosⁿθ` (power) with `exponent` n.
    Cosine {
        /// n.
        exponent: f64,
    },
}

impl Aspect {
    /// A Gaussian lobe about `axis`.
    pub(crate) fn lobe(axis: Vector3<f64>, beamwidth_rad: f64) -> Aspect {
        Aspect {
            axis,
            law: AspectLaw::Lobe { beamwidth_rad },
        }
    }

    /// Power gain for incidence direction `dir` (unit, pointing from the scatterer outwards).
    pub(crate) fn gain(&self, dir: &Vector3<f64>) -> f64 {
        let c = self.axis.dot(dir).clamp(-1.0, 1.0);
        if c <= 0.0 {
            return 0.0;
        }
        match self.law {
            AspectLaw::Lobe { beamwidth_rad } => {
                let th = c.acos();
                let x = 2.0 * th / beamwidth_rad;
                (-(x * x) * std::f64::consts::LN_2).exp()
            }
            // The Lambertian n = 2 without libm's pow (a sixth of a lab frame's time).
            AspectLaw::Cosine { exponent: 2.0 } => c * c,
            AspectLaw::Cosine { exponent } => c.powf(exponent),
        }
    }
}

/// One point scatterer.
#[derive(Debug, Clone)]
pub(crate) struct Scatterer {
    /// Motion.
    pub anchor: Anchor,
    /// Peak RCS (m²).
    pub rcs_m2: f64,
    /// Optional aspect pattern.
    pub aspect: Option<Aspect>,
    /// Constant phase (rad), seeded.
    pub phase_rad: f64,
    /// The occluder the scatterer sits on (never occludes it).
    pub own_occluder: Option<usize>,
    /// The plane it lies on (never reflects it).
    pub own_plane: Option<usize>,
    /// Source entry, e.g. `reflectors[2]` or `movers[0]`.
    pub source: String,
    /// Mover index when dynamic.
    pub mover: Option<usize>,
    /// The realism group that replaces this `ideal` scatterer when it is on (a chair's seat
    /// point by the objects group's surfaces, a wall's grid point by the clutter group's).
    pub replaced_by: Option<crate::realism::RealismGroup>,
    /// At most this many specular bounces per round trip for this scatterer (below the
    /// world's): the clutter group's samples take the direct path only, the objects group's
    /// surface samples the scene's own `[multipath] max_bounces` (docs/REALISM.md).
    pub max_bounces: Option<u8>,
}

/// An occluding box.
#[derive(Debug, Clone)]
pub(crate) struct Occluder {
    /// Half extents (m).
    pub half_extents_m: Vector3<f64>,
    /// Pose: world (mover = None) or in the mover frame.
    pub pose: Isometry3<f64>,
    /// Mover index when it moves.
    pub mover: Option<usize>,
    /// Source entry.
    pub source: String,
    /// Whether it reflects (false for absorbers), for visualisation.
    pub absorber: bool,
}

/// A finite specular rectangle.
#[derive(Debug, Clone)]
pub(crate) struct Plane {
    /// Centre (m).
    pub center_m: Vector3<f64>,
    /// Unit normal.
    pub normal: Vector3<f64>,
    /// In-plane unit axes.
    pub u: Vector3<f64>,
    /// Second in-plane axis.
    pub v: Vector3<f64>,
    /// Half extents along u and v (m).
    pub half_u_m: f64,
    /// Half extent along v (m).
    pub half_v_m: f64,
    /// Amplitude reflection coefficient.
    pub gamma: f64,
    /// The plane's own occluder (the wall box), excluded at bounce points.
    pub occluder: Option<usize>,
    /// Whether it returns the radar's mirror image.
    pub specular_return: bool,
    /// Source entry.
    pub source: String,
}

impl Plane {
    /// Mirror a point: `x − 2n(n·(x − c))`.
    pub(crate) fn mirror_point(&self, x: &Vector3<f64>) -> Vector3<f64> {
        x - self.normal * (2.0 * self.normal.dot(&(x - self.center_m)))
    }
    /// Signed distance of `x` from the plane (m).
    pub(crate) fn distance(&self, x: &Vector3<f64>) -> f64 {
        self.normal.dot(&(x - self.center_m))
    }
    /// Whether a point on the plane lies inside the rectangle.
    pub(crate) fn contains(&self, x: &Vector3<f64>) -> bool {
        let d = x - self.center_m;
        d.dot(&self.u).abs() <= self.half_u_m && d.dot(&self.v).abs() <= self.half_v_m
    }
}

/// The motion of a mover's frame (x forward along its path, z up).
#[derive(Debug, Clone)]
pub(crate) struct MoverMotion {
    /// Path and speed.
    pub path: PathMotion,
    /// Vertical bounce of the frame (m) — the walker's gait; empty for cars.
    pub bounce: Oscillator,
    /// Speed field for errors (`movers[i].speed_m_s` or `.speed_profile`).
    pub speed_field: String,
}

impl MoverMotion {
    /// world_from_mover at `t_s`.
    pub(crate) fn state(&self, t_s: f64) -> BodyState {
        let base = self.path.state(t_s);
        if self.bounce.terms.is_empty() {
            return base;
        }
        let (z, zd, zdd) = self.bounce.eval(t_s);
        base.compose(&BodyState::translation([
            Vector3::new(0.0, 0.0, z),
            Vector3::new(0.0, 0.0, zd),
            Vector3::new(0.0, 0.0, zdd),
        ]))
    }
}

/// The movers' states at one instant, `movers[i].state(t_s)` for every mover: computed once per
/// instant and shared by all the scatterers a mover carries (a lab-world person or car carries
/// dozens), rather than once per scatterer.
pub(crate) fn mover_states(movers: &[MoverMotion], t_s: f64) -> Vec<BodyState> {
    movers.iter().map(|m| m.state(t_s)).collect()
}

/// A limb scatterer's state relative to its body at `t_s` (`l(sin β, 0, −cos β)` about the
/// pivot, with its first and second time derivatives).
fn limb_relative(pivot: &Vector3<f64>, l: f64, swing: &Oscillator, t_s: f64) -> BodyState {
    let (be, bd, bdd) = swing.eval(t_s);
    let (sn, cs) = be.sin_cos();
    // d/dt of l(sin β, 0, −cos β) = lβ̇(cos β, 0, sin β); second derivative adds
    // lβ̇²(−sin β, 0, cos β).
    BodyState::translation([
        pivot + Vector3::new(l * sn, 0.0, -l * cs),
        Vector3::new(l * bd * cs, 0.0, l * bd * sn),
        Vector3::new(
            l * (bdd * cs - bd * bd * sn),
            0.0,
            l * (bdd * sn + bd * bd * cs),
        ),
    ])
}

/// Position (world, m) of a scatterer at `t_s` and the rotation of its frame (`None` for a
/// static scatterer: the world frame), from the movers' states at that instant
/// ([`mover_states`]). The same floating-point operations as the position of
/// [`scatterer_kinematics`], so the same bits; the derivatives, which the echo's three-instant
/// length fit does not use, are not formed.
pub(crate) fn scatterer_pose_with(
    s: &Scatterer,
    states: &[BodyState],
    t_s: f64,
) -> (Vector3<f64>, Option<UnitQuaternion<f64>>) {
    match &s.anchor {
        Anchor::Static(p) => (*p, None),
        Anchor::Body { body, local } => {
            let b = &states[*body];
            (b.pos + b.rot * local, Some(b.rot))
        }
        Anchor::Limb {
            body,
            pivot,
            length_m,
            swing,
        } => {
            let b = &states[*body];
            // The position of `b.compose(&rel)`: `b.pos + b.rot·rel.pos`.
            let rel = limb_relative(pivot, *length_m, swing, t_s);
            (b.pos + b.rot * rel.pos, Some(b.rot))
        }
    }
}

/// State of a scatterer at `t_s`: position, velocity, acceleration (world) and, for aspect
/// evaluation, the rotation of its frame.
pub(crate) fn scatterer_kinematics(
    s: &Scatterer,
    movers: &[MoverMotion],
    t_s: f64,
) -> ([Vector3<f64>; 3], UnitQuaternion<f64>) {
    match &s.anchor {
        Anchor::Static(p) => (
            [*p, Vector3::zeros(), Vector3::zeros()],
            UnitQuaternion::identity(),
        ),
        Anchor::Body { body, local } => {
            let b = movers[*body].state(t_s);
            (b.point_state(local), b.rot)
        }
        Anchor::Limb {
            body,
            pivot,
            length_m,
            swing,
        } => {
            let b = movers[*body].state(t_s);
            let rel = limb_relative(pivot, *length_m, swing, t_s);
            let w = b.compose(&rel);
            ([w.pos, w.vel, w.acc], b.rot)
        }
    }
}

/// World pose of an occluder at `t_s`.
pub(crate) fn occluder_pose(o: &Occluder, movers: &[MoverMotion], t_s: f64) -> Isometry3<f64> {
    match o.mover {
        None => o.pose,
        Some(m) => movers[m].state(t_s).isometry() * o.pose,
    }
}

/// A yaw rotation about world z (rad).
pub(crate) fn yaw(rad: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), rad)
}

/// An isometry from a translation and a yaw (rad).
pub(crate) fn iso(p: Vector3<f64>, yaw_rad: f64) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::from(p), yaw(yaw_rad))
}
