//! Propagation: which paths exist (line of sight by ray cast, specular multipath by the image
//! method) and their exact round-trip lengths with first and second time derivatives.
//!
//! Image method (e.g. Allen & Berkley, JASA 65(4), 1979): a leg from antenna `a` to scatterer
//! `q` bouncing off planes w1…wk (in that order from the antenna) has length `|Q − a|` with the
//! image `Q = M_w1(M_w2(…M_wk(q)))`, `M(x) = x − 2n(n·(x − c))`. The bounce points are where the
//! straight line a→Q crosses w1, then (unfolding) w2…; a path is kept only if every bounce point
//! lies inside its finite rectangle and every segment is unoccluded.
//!
//! Length derivatives: an echo's rate and acceleration terms are the quadratic through its exact
//! lengths at three instants of the ramp (see `echoes_for`), not the analytic
//! `ℓ̇ = û·ḋ`, `ℓ̈ = (|ḋ|² − ℓ̇²)/ℓ + û·d̈` (with `d = Q − a`, `ℓ = |d|`, `û = d/ℓ`), which
//! miss what changes within the ramp (vibration); so an echo needs positions only.
//!
//! Caching (the approximation): the *set* of paths is decided once per frame, at the frame's
//! truth time (middle loop), and reused for every chirp of the frame; lengths are always exact
//! at the chirp's own time. A path appearing or vanishing mid-frame (occlusion edge, FOV edge,
//! bounce point leaving a wall) thus switches at most half a frame's active time early or late
//! (±20 ms for the paper config: 5 mm of travel at 0.25 m/s); no path length is approximated.

use crate::kin::BodyState;
use crate::objects::{Plane, mover_states, scatterer_pose_with};
use crate::world::SimWorld;
use egoradar_signal::{Echo, EchoSource, PathLength, fires};
use nalgebra::{UnitQuaternion, Vector3};
use parry3d_f64::math::{Pose, Rotation, Vector};
use parry3d_f64::query::{Ray, RayCast};
use parry3d_f64::shape::Cuboid;

/// Planes of one leg, in order from the antenna.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Leg {
    planes: [u16; 2],
    n: u8,
}

impl Leg {
    const DIRECT: Leg = Leg {
        planes: [0; 2],
        n: 0,
    };
    fn planes(&self) -> &[u16] {
        &self.planes[..self.n as usize]
    }
}

/// One path present in a frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum PathSpec {
    /// Radar → (tx planes) → scatterer → (rx planes) → radar.
    Scatter { scat: u32, tx: Leg, rx: Leg },
    /// The radar's own mirror image in a plane (normal-incidence glint).
    Mirror { plane: u16 },
}

impl PathSpec {
    pub(crate) fn scatterer_id(&self) -> Option<u32> {
        match self {
            PathSpec::Scatter { scat, .. } => Some(*scat),
            PathSpec::Mirror { .. } => None,
        }
    }
}

/// One leg of a propagation path as a polyline in the world.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RayLeg {
    /// Vertices, world (m): the radar origin (array reference, RX1), the bounce points in order
    /// from the radar, then the scatterer. For a radar mirror glint: `[radar, foot point]`, the
    /// foot point being both the bounce and the turning point.
    pub vertices_m: Vec<Vector3<f64>>,
    /// Specular bounces on this leg (`vertices_m.len() − 2`; 1 for a mirror glint's leg).
    pub bounces: u8,
}

/// The geometry of one echo's propagation path at an instant, for visualisation and checks.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PropagationPath {
    /// The echo's `scatterer_id` (a mirror glint: `num_scatterers + plane index`).
    pub scatterer_id: u32,
    /// The leg the wave leaves on (TX side), drawn from the radar to the scatterer.
    pub tx: RayLeg,
    /// The leg it returns on (RX side), also drawn from the radar to the scatterer.
    pub rx: RayLeg,
    /// Specular bounces of the whole path, as `Echo::bounces` (a mirror glint: 1).
    pub bounces: u8,
}

/// Offset of ray origins from surfaces and of ray ends before targets (m): a ray starting on
/// a surface reports a hit at toi 0.
const RAY_EPS_M: f64 = 1e-4;

/// Antenna positions (world, m) of a radar state: TX1–3 and RX1–4.
type Antennas = ([Vector3<f64>; 3], [Vector3<f64>; 4]);

/// The image of `q` seen along `leg` from the antenna side: `M_w1(M_w2(…M_wk(q)))` (module doc).
fn leg_image(planes: &[Plane], q: &Vector3<f64>, leg: &Leg) -> Vector3<f64> {
    let mut x = *q;
    for &w in leg.planes().iter().rev() {
        x = planes[w as usize].mirror_point(&x);
    }
    x
}

/// Unfold a leg (module doc): follow the straight line from `origin` toward `image` to its
/// crossing with the leg's first plane, mirror the image back across that plane, and go on from
/// the bounce point. `visit(plane, segment start, bounce point)` sees every bounce in order from
/// the antenna and may stop the walk by returning false. Returns the last bounce point (the
/// origin for a direct leg), from which the final segment runs to the scatterer; `None` when a
/// segment does not cross its plane between its ends (no such path) or `visit` stopped.
#[inline]
fn walk_leg(
    planes: &[Plane],
    origin: &Vector3<f64>,
    image: Vector3<f64>,
    leg: &Leg,
    mut visit: impl FnMut(&Plane, &Vector3<f64>, &Vector3<f64>) -> bool,
) -> Option<Vector3<f64>> {
    let mut start = *origin;
    let mut target = image;
    for &w in leg.planes() {
        let p = &planes[w as usize];
        let (da, dt) = (p.distance(&start), p.distance(&target));
        if da * dt >= 0.0 {
            return None;
        }
        let hit = start + (target - start) * (da / (da - dt));
        if !visit(p, &start, &hit) {
            return None;
        }
        start = hit;
        target = p.mirror_point(&target);
    }
    Some(start)
}

/// A scatter leg from `origin` to `q` as a polyline, by the same unfolding as the path test.
fn leg_polyline(
    planes: &[Plane],
    origin: &Vector3<f64>,
    q: &Vector3<f64>,
    leg: &Leg,
) -> Option<RayLeg> {
    let mut v = Vec::with_capacity(leg.n as usize + 2);
    v.push(*origin);
    walk_leg(
        planes,
        origin,
        leg_image(planes, q, leg),
        leg,
        |_, _, hit| {
            v.push(*hit);
            true
        },
    )?;
    v.push(*q);
    Some(RayLeg {
        vertices_m: v,
        bounces: leg.n,
    })
}

struct FrameGeometry {
    occ_poses: Vec<Pose>,
    occ_shapes: Vec<Cuboid>,
    origin: Vector3<f64>,
    boresight: Vector3<f64>,
}

fn to_pose(iso: &nalgebra::Isometry3<f64>) -> Pose {
    let t = iso.translation.vector;
    let q = iso.rotation;
    Pose::from_parts(
        Vector::new(t.x, t.y, t.z),
        Rotation::from_xyzw(q.i, q.j, q.k, q.w),
    )
}

impl SimWorld {
    fn geometry_at(&self, t_s: f64) -> FrameGeometry {
        let r = self.radar_state(t_s);
        FrameGeometry {
            occ_poses: self
                .objs
                .occluders
                .iter()
                .map(|o| to_pose(&crate::objects::occluder_pose(o, &self.objs.movers, t_s)))
                .collect(),
            occ_shapes: self
                .objs
                .occluders
                .iter()
                .map(|o| {
                    let h = o.half_extents_m;
                    Cuboid::new(Vector::new(h.x, h.y, h.z))
                })
                .collect(),
            origin: r.pos,
            boresight: r.rot * Vector3::y(),
        }
    }

    /// Whether the segment a→b is blocked by an occluder other than those in `skip`.
    fn occluded(
        &self,
        g: &FrameGeometry,
        a: &Vector3<f64>,
        b: &Vector3<f64>,
        skip: [Option<usize>; 2],
    ) -> bool {
        if !self.occlusion {
            return false;
        }
        let d = b - a;
        let len = d.norm();
        if len <= 2.0 * RAY_EPS_M {
            return false;
        }
        let u = d / len;
        let o = a + u * RAY_EPS_M;
        let ray = Ray::new(Vector::new(o.x, o.y, o.z), Vector::new(u.x, u.y, u.z));
        let max = len - 2.0 * RAY_EPS_M;
        (0..g.occ_shapes.len()).any(|k| {
            !skip.contains(&Some(k))
                && g.occ_shapes[k]
                    .cast_ray(&g.occ_poses[k], &ray, max, true)
                    .is_some()
        })
    }

    /// Whether a leg from the radar origin to scatterer position `q` via `leg` is a valid path.
    fn leg_valid(
        &self,
        g: &FrameGeometry,
        q: &Vector3<f64>,
        own_occ: Option<usize>,
        leg: &Leg,
    ) -> bool {
        let planes = &self.objs.planes;
        let image = leg_image(planes, q, leg);
        if (image - g.origin).dot(&g.boresight) <= 0.0 {
            return false; // behind the array plane: no back lobe on the IWR1843BOOST patches
        }
        let mut prev: Option<usize> = None;
        let last = walk_leg(planes, &g.origin, image, leg, |p, start, hit| {
            let ok = p.contains(hit) && !self.occluded(g, start, hit, [prev, p.occluder]);
            prev = p.occluder;
            ok
        });
        match last {
            Some(start) => !self.occluded(g, &start, q, [prev, own_occ]),
            None => false,
        }
    }

    /// The paths present at `t_s` (uncached).
    pub(crate) fn paths_at(&self, t_s: f64) -> Vec<PathSpec> {
        let g = self.geometry_at(t_s);
        let np = self.objs.planes.len() as u16;
        let mut out = Vec::new();
        let states = mover_states(&self.objs.movers, t_s);
        for (i, s) in self.objs.scatterers.iter().enumerate() {
            let q = scatterer_pose_with(s, &states, t_s).0;
            let max_b = s
                .max_bounces
                .map_or(self.max_bounces, |b| b.min(self.max_bounces));
            let mut legs = vec![Leg::DIRECT];
            if max_b >= 1 {
                for w in 0..np {
                    let on_plane = s.own_plane == Some(w as usize)
                        || self.objs.planes[w as usize].distance(&q).abs() < 1e-3;
                    if !on_plane {
                        legs.push(Leg {
                            planes: [w, 0],
                            n: 1,
                        });
                    }
                }
            }
            if max_b >= 2 {
                let singles: Vec<u16> = legs
                    .iter()
                    .filter(|l| l.n == 1)
                    .map(|l| l.planes[0])
                    .collect();
                for &w1 in &singles {
                    for &w2 in &singles {
                        if w1 != w2 {
                            legs.push(Leg {
                                planes: [w1, w2],
                                n: 2,
                            });
                        }
                    }
                }
            }
            let valid: Vec<Leg> = legs
                .into_iter()
                .filter(|l| self.leg_valid(&g, &q, s.own_occluder, l))
                .collect();
            for tx in &valid {
                for rx in &valid {
                    if tx.n + rx.n <= max_b {
                        out.push(PathSpec::Scatter {
                            scat: i as u32,
                            tx: *tx,
                            rx: *rx,
                        });
                    }
                }
            }
        }
        for (w, p) in self.objs.planes.iter().enumerate() {
            if !p.specular_return {
                continue;
            }
            let d = p.distance(&g.origin);
            let foot = g.origin - p.normal * d;
            if d.abs() > 0.05
                && p.contains(&foot)
                && (foot - g.origin).dot(&g.boresight) > 0.0
                && !self.occluded(&g, &g.origin, &foot, [p.occluder, None])
            {
                out.push(PathSpec::Mirror { plane: w as u16 });
            }
        }
        out
    }

    /// The number of propagation paths present at `t_s`, decided afresh (line of sight, the
    /// image-method legs and their occlusion tests) rather than taken from the frame's cache:
    /// the once-per-frame cost of the path set, for benchmarks.
    pub fn count_paths_uncached(&self, t_s: f64) -> usize {
        self.paths_at(t_s).len()
    }

    /// The cached paths of a frame.
    pub(crate) fn frame_paths(&self, frame: u64) -> &[PathSpec] {
        match self.frame_cache.get(frame as usize) {
            Some(c) => c.get_or_init(|| self.paths_at(self.frame_time_s(frame))),
            None => &[],
        }
    }

    /// The frame whose cached path set serves a chirp at `t_s`, if any.
    fn frame_of(&self, t_s: f64) -> Option<u64> {
        let rel = t_s - self.cfg.frame().trigger_delay_ms * 1e-3;
        if rel < 0.0 {
            return None;
        }
        let f = (rel / self.cfg.frame_period_s()).floor() as u64;
        (f < self.num_frames
            && rel - f as f64 * self.cfg.frame_period_s() <= self.cfg.frame_active_time_s() + 1e-6)
            .then_some(f)
    }

    /// The echo of path `p` at `t_s`, with the `path[i]` rows of the transmitters in
    /// `tx_mask` (bit `i` = TX`i+1`) filled and the others left zero
    /// ([`EchoSource::echoes_firing`]); TX1's leg is always computed, since it gives the
    /// departure direction and TX-side leg of the radar equation.
    ///
    /// Only the lengths at `t_s` are filled in `path`: the rate and acceleration terms are
    /// left zero for [`Self::echoes_for`], which fits them through the exact lengths at three
    /// instants of the ramp. `states` are the movers' states at `t_s` ([`mover_states`]), `ant`
    /// the antenna positions then.
    #[allow(clippy::too_many_arguments)]
    fn echo_of(
        &self,
        p: &PathSpec,
        t_s: f64,
        states: &[BodyState],
        ant: &Antennas,
        rinv: &UnitQuaternion<f64>,
        tx_mask: u8,
        out: &mut Vec<Echo>,
    ) {
        let planes = &self.objs.planes;
        let (tx, rx) = ant;
        match *p {
            PathSpec::Scatter {
                scat,
                tx: ltx,
                rx: lrx,
            } => {
                let s = &self.objs.scatterers[scat as usize];
                let (q, rot) = scatterer_pose_with(s, states, t_s);
                let (qt, qr) = (leg_image(planes, &q, &ltx), leg_image(planes, &q, &lrx));
                let mut tl = [0.0; 3];
                let mut rl = [0.0; 4];
                let mut dep = Vector3::zeros();
                let mut arr = Vector3::zeros();
                for i in 0..3 {
                    if i != 0 && !fires(tx_mask, i) {
                        continue;
                    }
                    let d = qt - tx[i];
                    tl[i] = d.norm();
                    if i == 0 {
                        dep = d / tl[0];
                    }
                }
                for j in 0..4 {
                    let d = qr - rx[j];
                    rl[j] = d.norm();
                    if j == 0 {
                        arr = d / rl[0];
                    }
                }
                let mut rcs = s.rcs_m2;
                if let Some(a) = &s.aspect {
                    // Incidence directions at the scatterer: toward the antenna's image. On a
                    // direct leg that is `−d/|d|` of the leg's own `d = q − antenna`, the
                    // departure or arrival direction above: the same bits as normalising
                    // `antenna − q`, but for the sign of a zero component (−0 for +0), which
                    // the aspect law's dot product and its `c ≤ 0` test do not see.
                    let rot_inv = rot.map(|r| r.inverse());
                    let inc = |leg: &Leg, ant: &Vector3<f64>, own: &Vector3<f64>| {
                        let world = if leg.n == 0 {
                            -own
                        } else {
                            let mut x = *ant;
                            for &w in leg.planes() {
                                x = planes[w as usize].mirror_point(&x);
                            }
                            (x - q).normalize()
                        };
                        match &rot_inv {
                            Some(r) => r * world,
                            None => world,
                        }
                    };
                    let g = a.gain(&inc(&ltx, &tx[0], &dep)) * a.gain(&inc(&lrx, &rx[0], &arr));
                    rcs *= g.sqrt();
                    if rcs <= 0.0 {
                        return;
                    }
                }
                let gain: f64 = ltx
                    .planes()
                    .iter()
                    .chain(lrx.planes())
                    .map(|&w| planes[w as usize].gamma)
                    .product();
                let bounces = ltx.n + lrx.n;
                let mut path = [[PathLength::default(); 4]; 3];
                for (i, row) in path.iter_mut().enumerate() {
                    if !fires(tx_mask, i) {
                        continue;
                    }
                    for (j, pl) in row.iter_mut().enumerate() {
                        pl.length_m = tl[i] + rl[j];
                    }
                }
                out.push(Echo {
                    path,
                    rcs_m2: rcs,
                    departure_dir: rinv * dep,
                    arrival_dir: rinv * arr,
                    tx_leg_m: tl[0],
                    rx_leg_m: rl[0],
                    reflection_gain: gain,
                    // A specular bounce flips the field's sign (Fresnel coefficient ≈ −|Γ|).
                    phase_rad: s.phase_rad + std::f64::consts::PI * bounces as f64,
                    scatterer_id: scat,
                    bounces,
                });
            }
            PathSpec::Mirror { plane } => {
                let w = &planes[plane as usize];
                let mut path = [[PathLength::default(); 4]; 3];
                for (i, row) in path.iter_mut().enumerate() {
                    if !fires(tx_mask, i) {
                        continue;
                    }
                    let img = w.mirror_point(&tx[i]);
                    for (j, pl) in row.iter_mut().enumerate() {
                        pl.length_m = (img - rx[j]).norm();
                    }
                }
                let d = w.distance(&rx[0]).abs();
                let toward = -w.normal * w.distance(&rx[0]).signum();
                out.push(Echo {
                    path,
                    // Mirror return of a large plane at distance d: the radar equation
                    // P ∝ σ·Γ²/((4π)³d⁴) equals the image-antenna free-space power
                    // P ∝ Γ²/((4π)²(2d)²) for σ = π·d² (docs/SCENES.md).
                    rcs_m2: std::f64::consts::PI * d * d,
                    departure_dir: rinv * toward,
                    arrival_dir: rinv * toward,
                    tx_leg_m: d,
                    rx_leg_m: d,
                    reflection_gain: w.gamma,
                    phase_rad: std::f64::consts::PI,
                    scatterer_id: self.objs.scatterers.len() as u32 + plane as u32,
                    bounces: 1,
                });
            }
        }
    }

    /// Exact lengths `|Q − p_tx| + |Q' − p_rx|` of one path at `t_s` for every (TX, RX) pair
    /// of a TX in `tx_mask` (the other rows zero).
    /// `states` are the movers' states at `t_s` ([`mover_states`]).
    fn lengths_of(
        &self,
        p: &PathSpec,
        t_s: f64,
        states: &[BodyState],
        (tx, rx): &Antennas,
        tx_mask: u8,
    ) -> [[f64; 4]; 3] {
        let planes = &self.objs.planes;
        let mut out = [[0.0; 4]; 3];
        match *p {
            PathSpec::Scatter {
                scat,
                tx: ltx,
                rx: lrx,
            } => {
                let s = &self.objs.scatterers[scat as usize];
                let (q, _) = scatterer_pose_with(s, states, t_s);
                let (qt, qr) = (leg_image(planes, &q, &ltx), leg_image(planes, &q, &lrx));
                let rl: [f64; 4] = std::array::from_fn(|j| (qr - rx[j]).norm());
                for (i, row) in out.iter_mut().enumerate() {
                    if !fires(tx_mask, i) {
                        continue;
                    }
                    let tl = (qt - tx[i]).norm();
                    for (j, x) in row.iter_mut().enumerate() {
                        *x = tl + rl[j];
                    }
                }
            }
            PathSpec::Mirror { plane } => {
                let w = &planes[plane as usize];
                for (i, row) in out.iter_mut().enumerate() {
                    if !fires(tx_mask, i) {
                        continue;
                    }
                    let img = w.mirror_point(&tx[i]);
                    for (j, x) in row.iter_mut().enumerate() {
                        *x = (img - rx[j]).norm();
                    }
                }
            }
        }
        out
    }

    /// Antenna positions of the radar state `r`.
    fn antennas(&self, r: &BodyState) -> Antennas {
        (
            std::array::from_fn(|i| r.point_state(&self.geo.tx_m[i])[0]),
            std::array::from_fn(|j| r.point_state(&self.geo.rx_m[j])[0]),
        )
    }

    /// Echoes at `t_s` for an explicit path set.
    ///
    /// The expansion coefficients are those of the quadratic through the exact lengths at
    /// `u = 0, T/2, T` (T = the profile's ramp end time): `L(0)` exact,
    /// `rate = (4L(T/2) − 3L(0) − L(T))/T`, `accel = 4(L(0) − 2L(T/2) + L(T))/T²`. Its error
    /// within the ramp is at most `|L'''|·T³/(72√3)`, 20× below the Taylor remainder
    /// `|L'''|·T³/6` at u = T (rotor vibration of 0.1 mm at 150 Hz, T = 53 µs: 4 nm → 0.2 nm).
    /// The analytic derivatives at t0 agree with these coefficients to O(L'''·T²).
    ///
    /// Only the (TX, RX) pairs of the transmitters in `tx_mask` are computed (the other `path`
    /// rows are zero; [`EchoSource::echoes_firing`]): a TDM-MIMO chirp fires one TX, and the
    /// three length evaluations per pair are most of this function's work.
    pub(crate) fn echoes_for(
        &self,
        paths: &[PathSpec],
        t_s: f64,
        tx_mask: u8,
        out: &mut Vec<Echo>,
    ) {
        let r = self.radar_state(t_s);
        let ant = self.antennas(&r);
        let rinv = r.rot.inverse();
        let ramp = self.cfg.frame_profile().ramp_end_time_s();
        let (t_m, t_e) = (t_s + 0.5 * ramp, t_s + ramp);
        let ant_m = self.antennas(&self.radar_state(t_m));
        let ant_e = self.antennas(&self.radar_state(t_e));
        let movers = &self.objs.movers;
        let (s0, sm, se) = (
            mover_states(movers, t_s),
            mover_states(movers, t_m),
            mover_states(movers, t_e),
        );
        for p in paths {
            let start = out.len();
            self.echo_of(p, t_s, &s0, &ant, &rinv, tx_mask, out);
            if out.len() == start {
                continue;
            }
            let lm = self.lengths_of(p, t_m, &sm, &ant_m, tx_mask);
            let le = self.lengths_of(p, t_e, &se, &ant_e, tx_mask);
            let e = &mut out[start];
            for i in 0..3 {
                if !fires(tx_mask, i) {
                    continue;
                }
                for j in 0..4 {
                    let pl = &mut e.path[i][j];
                    let (l0, l1, l2) = (pl.length_m, lm[i][j], le[i][j]);
                    pl.rate_m_s = (4.0 * l1 - 3.0 * l0 - l2) / ramp;
                    pl.accel_m_s2 = 4.0 * (l0 - 2.0 * l1 + l2) / (ramp * ramp);
                }
            }
        }
    }
}

impl SimWorld {
    /// The propagation paths of the echoes at `t_s`, in the order of `echoes(t_s)`: the same
    /// path set (the frame's cached one, module doc), the same unfolding as the path test, and
    /// a path only where `echoes` makes an echo of it (an aspect-weighted scatterer seen from
    /// behind makes none). Vertices are at `t_s` and start at the radar origin (RX1), not at
    /// the individual antennas (≤ 1 cm away). Away from the frame's truth instant a path whose
    /// line no longer crosses its plane between its ends is left out. Not used by `echoes`:
    /// asking for rays costs the echo hot path nothing.
    pub fn propagation_paths(&self, t_s: f64) -> Vec<PropagationPath> {
        let uncached;
        let paths: &[PathSpec] = match self.frame_of(t_s) {
            Some(f) => self.frame_paths(f),
            None => {
                uncached = self.paths_at(t_s);
                &uncached
            }
        };
        let r = self.radar_state(t_s);
        let ant = self.antennas(&r);
        let states = mover_states(&self.objs.movers, t_s);
        let rinv = r.rot.inverse();
        let planes = &self.objs.planes;
        let origin = r.pos;
        let mut echo = Vec::with_capacity(1);
        let mut out = Vec::with_capacity(paths.len());
        for p in paths {
            echo.clear();
            self.echo_of(p, t_s, &states, &ant, &rinv, 0b111, &mut echo);
            let Some(e) = echo.first() else {
                continue;
            };
            let legs = match *p {
                PathSpec::Scatter {
                    scat,
                    tx: ltx,
                    rx: lrx,
                } => {
                    let s = &self.objs.scatterers[scat as usize];
                    let q = scatterer_pose_with(s, &states, t_s).0;
                    leg_polyline(planes, &origin, &q, &ltx)
                        .zip(leg_polyline(planes, &origin, &q, &lrx))
                }
                PathSpec::Mirror { plane } => {
                    let w = &planes[plane as usize];
                    let leg = RayLeg {
                        vertices_m: vec![origin, origin - w.normal * w.distance(&origin)],
                        bounces: 1,
                    };
                    Some((leg.clone(), leg))
                }
            };
            if let Some((tx, rx)) = legs {
                out.push(PropagationPath {
                    scatterer_id: e.scatterer_id,
                    tx,
                    rx,
                    bounces: e.bounces,
                });
            }
        }
        out
    }
}

impl EchoSource for SimWorld {
    /// Paths of the chirp's frame (cached per frame, see the module doc) with exact lengths at
    /// `t_ramp_s`; outside the scene's frames the path set is computed at `t_ramp_s` itself.
    fn echoes(&self, t_ramp_s: f64, out: &mut Vec<Echo>) {
        self.echoes_firing(t_ramp_s, 0b111, out);
    }

    /// As `echoes`, with the path lengths of the transmitters in `tx_mask` only.
    fn echoes_firing(&self, t_ramp_s: f64, tx_mask: u8, out: &mut Vec<Echo>) {
        match self.frame_of(t_ramp_s) {
            Some(f) => self.echoes_for(self.frame_paths(f), t_ramp_s, tx_mask, out),
            None => {
                let paths = self.paths_at(t_ramp_s);
                self.echoes_for(&paths, t_ramp_s, tx_mask, out);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::load::Scene;
    use crate::objects::{Anchor, mover_states, scatterer_kinematics, scatterer_pose_with};

    /// The echo path's shared per-instant mover states give every scatterer — static, carried
    /// by a body, on a swinging limb — the position and frame rotation of the per-scatterer
    /// kinematics, bit for bit, so the capture's bytes do not depend on which one runs.
    #[test]
    fn shared_mover_states_give_the_per_scatterer_pose_bit_for_bit() {
        let cfg = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../scenes/radar/iwr1843_radartrack.cfg"
        ))
        .unwrap();
        let text = "radar_cfg = \"x.cfg\"\nduration_s = 1.0\nseed = 5\n\
            [platform]\nkind = \"ugv\"\nheading_deg = 90.0\nspeed_m_s = 0.3\n\
            [platform.mount]\nposition_m = [0.0, 0.0, 0.25]\n\
            [[reflectors]]\nkind = \"corner\"\nposition_m = [0.0, 5.0, 0.25]\n\
            [[movers]]\nkind = \"person\"\nwaypoints_m = [[-1.0, 4.0], [1.0, 4.5]]\nspeed_m_s = 1.2\n\
            [[movers]]\nkind = \"car\"\nwaypoints_m = [[1.0, 3.0], [-1.0, 3.5]]\nspeed_m_s = 0.7\n\
            [realism.objects]\nenabled = true\n";
        let w = Scene::from_toml_str(text, "t.toml", &|_| Ok(cfg.clone()))
            .unwrap()
            .build()
            .unwrap();
        let kinds =
            |f: fn(&Anchor) -> bool| w.objs.scatterers.iter().filter(|s| f(&s.anchor)).count();
        assert!(kinds(|a| matches!(a, Anchor::Static(_))) > 0);
        assert!(kinds(|a| matches!(a, Anchor::Body { .. })) > 10);
        assert!(kinds(|a| matches!(a, Anchor::Limb { .. })) > 0);
        for t in [0.0, 0.0137, 0.31, 0.77] {
            let states = mover_states(&w.objs.movers, t);
            for s in &w.objs.scatterers {
                let (k, rot) = scatterer_kinematics(s, &w.objs.movers, t);
                let (q, r) = scatterer_pose_with(s, &states, t);
                let bits = |v: &nalgebra::Vector3<f64>| v.map(f64::to_bits);
                assert_eq!(bits(&q), bits(&k[0]), "{} at {t} s", s.source);
                match (&s.anchor, r) {
                    (Anchor::Static(_), None) => {}
                    (_, Some(r)) => {
                        assert_eq!(r.coords.map(f64::to_bits), rot.coords.map(f64::to_bits))
                    }
                    _ => panic!(
                        "{}: rotation present for a static scatterer or missing",
                        s.source
                    ),
                }
            }
        }
    }
}
