//! Temporal segmentation: static/dynamic labels that use the previous frames
//! (`docs/PHYSICS.md` §5, "Temporal segmentation").
//!
//! The single-frame segmentation ([`crate::segment::segment`]) keeps the largest set of points
//! that agree on one ego velocity. Among movers that fails twice: movers can outnumber the
//! static points, and a set with as many points as unknowns agrees with *some* velocity
//! whatever it holds. Across frames a static point has a property a mover lacks in general:
//! in the radar frame its horizontal position moves by exactly the ego displacement,
//! `p(t₀) = p(t) + ∫_{t₀}^{t} v dt` (rigid-body kinematics of a platform that does not turn,
//! docs/PHYSICS.md §1). A mover's radial velocity integrates to its range change just as a
//! static point's does (Doppler is range rate), but its *tangential* displacement is its own.
//!
//! Per frame, over the candidate points (unfolded, within the azimuth limit):
//! 1. **Hypotheses** (eq. T1): every minimal subset — one point along a heading or axis prior
//!    (`s_i = −v_r,i/(cos φ_i cos(θ_i − α))`), a pair otherwise (the 2 × 2 solve of
//!    `v_r = −û·v`, pairs closer than the pair separation skipped) — all of them, so there is
//!    no randomness to seed; plus the single-frame segmentation's velocity and the velocity
//!    predicted from the last accepted frame.
//! 2. **Doppler inliers** (eq. T2): `|v_r,i + û_i·v| ≤ g·√(s_i²(v) + σ_m²)`, `s_i²` the point's
//!    effective variance (radial velocity and angle bounds, [`crate::crb::point_bound`]), σ_m
//!    the model-error allowance of [`TemporalParams::model_sigma_bins`]; the velocity is
//!    refitted (unweighted LS) to its inliers and the inliers taken again.
//! 3. **Confirmation** (eq. T3): an inlier is confirmed when a point of the oldest frame in the
//!    window, and one of at least half of the later kept frames, lies where a static point
//!    would have been, `p_i + D`,
//!    `D = Σ_l ½(v_l−1 + v_l)(t_l − t_l−1)` over the window with each frame's accepted velocity
//!    (the hypothesis for this frame, for frames without one and for frames whose velocity
//!    it could not have reached under the acceleration bound): the horizontal offset,
//!    split into range and tangent, within `g` of its σ (range: interpolation bound
//!    `Δr/√12` per point; tangent: `r·σ_θ` from the angle bound and an angle-model allowance;
//!    both: the displacement's error `σ_m·T`). Association: the old point nearest in azimuth
//!    within the range gate. The platform's turn over the window is zero, or — where that
//!    confirms more distinct objects, and at least [`TURN_FREE_POINTS`] — the azimuth residual
//!    of one associated point (a consensus over the candidates); each point is tested
//!    against it.
//! 4. **Score**: the sum over inliers of 1 for being confirmed and 1 for not being a suspect
//!    (step 5) — counted once per object (inliers within [`OBJECT_DEPTH_M`] in range and the
//!    pair separation in azimuth of each other are one object, which adds its largest
//!    weight) — plus
//!    1 when the hypothesis lies within the prediction's gate (the previous frames count as
//!    one more observation of the velocity). The best score wins; more inliers, then the
//!    nearer to the prediction, break ties. A hypothesis with a *disjoint* inlier set that
//!    reaches the same score makes the frame [`NoEstimate::Ambiguous`]: the points cannot say
//!    which group is the world. Before the window spans [`TemporalParams::min_confirm_span_s`]
//!    (the confirmation counts in the score but does not yet decide the static set), so does
//!    a disjoint one within one point of the score, and an overlapping one with the same score
//!    that predicts some of the two groups' radial velocities differently by more than the
//!    Doppler gate's width (the winner's extra inlier may be a chance agreement of movers).
//! 5. **Suspects**: the points labelled dynamic in an accepted frame are kept for
//!    [`TemporalParams::suspect_s`]; a later point within reach of one (a mover at
//!    [`TemporalParams::mover_speed_m_s`] plus the ego speed, for the time since) whose radial
//!    velocity is within the mover's reach of that point's ([`TemporalParams::mover_accel_m_s2`]
//!    times the time since, plus the Doppler gate) is a suspect.
//!    A suspect adds one less to a hypothesis' support (it may still be
//!    an inlier of the chosen one: within the Doppler gate it cannot bias the fit by more than
//!    the gate).
//! 6. **Static set and redundancy**: once the window spans at least
//!    [`TemporalParams::min_confirm_span_s`], the static set is the confirmed inliers (an
//!    unconfirmed one is a mover crossing the static Doppler line, a chance agreement of
//!    movers' points, or a point too new to judge, which joins once seen over the window);
//!    before, all inliers. It needs `unknowns + 1` objects (as the support counts them; the
//!    single-frame rule counts points), or exactly `unknowns`, all confirmed over the window — the confirmation is then the
//!    redundant observation, and the fit may be exactly determined
//!    ([`crate::segment::Segmentation::history_redundant`]).
//! 7. **Continuation**: the confirmation tests a point's position to its angle noise and a
//!    4 mrad model error, but the detection of an extended object (a chair, a cabinet's face,
//!    a wall's specular point among the floor bounce) hops across the object between frames
//!    as the relative phases of its scatterers turn (glint: metres of tangential position at a
//!    few metres of range, where the gate allows centimetres), and a CFAR cell flickers, so in a
//!    furnished room many frames confirm fewer objects than there are unknowns although the
//!    winning velocity is plainly the world's. Where they are that few, the
//!    static set is the winner's inliers outside the suspect neighbourhoods when (a) the
//!    winner lies within the prediction's gate (the last accepted frame of the window: the
//!    track continues), (b) those inliers are `unknowns + 1` objects or more (the fit keeps its
//!    redundant point and residual test), and (c) no hypothesis whose inliers are disjoint
//!    from the winner's has `unknowns + 1` objects (no second world the points could
//!    describe). Without a prediction — before the first accepted frame, or once no frame of
//!    the window was accepted — the confirmation alone decides, as in step 6; a wrong group cannot
//!    start a track here, only continue one the confirmation or the start of the capture
//!    began.
//!
//! Limits: a turn needs [`TURN_FREE_POINTS`] static objects that agree on it, so one or two static
//! objects on a turning platform are not confirmed (a gyro would give the turn); a mover that travels parallel to the ego motion with the speed it would
//! need to look static (a car on the ego's axis, radar looking along it) is confirmed too,
//! and against one static point the frame is ambiguous, as it truly is.

use crate::crb::point_bound;
use crate::estimate::{MotionPrior, NoEstimate, PointLabel};
use crate::frontend::FrontEndProduct;
use crate::segment::{SegmentParams, Segmentation, candidates, segment, wrap_pi};
use std::collections::VecDeque;

/// Distinct objects ([`support`]) that must agree on a non-zero turn before the confirmation
/// adopts it (`TemporalSegmenter::confirm_set`): three. One point can always be "confirmed" by
/// a turn equal to its own azimuth residual, and two by a wrong velocity whose lateral drift
/// moves both azimuths alike: a corner and a head-on car, 4–5° over 0.3 s, absorbed by the turn
/// (`refl_1static_1dynamic`, ideal world, default detector: 1.03–1.23 m/s off in 17 of 30
/// frames with two; docs/PHYSICS.md §5).
pub(crate) const TURN_FREE_POINTS: usize = 3;

/// Temporal segmentation settings (module docs).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct TemporalParams {
    /// Frames back to the frame the confirmation compares with (5 = 0.5 s at 10 frames/s: a
    /// 0.1 m/s tangential difference is then 5 cm, several times the position σ at 5 m).
    pub window_frames: usize,
    /// Oldest frame the window keeps (s; 1 s: twice the window at 10 frames/s, so a dropped
    /// frame or two keeps it, and a longer gap, over which the velocity may have changed
    /// beyond the displacement model, starts it afresh).
    pub max_window_s: f64,
    /// Gate `g` of the Doppler and position tests, in σ.
    pub gate_sigmas: f64,
    /// Model-error allowance of the radial velocity, in Doppler bins (¼ bin: the floor of the
    /// single-frame segmentation's σ, ≈ the argmax quantisation RMSE bin/√12).
    pub model_sigma_bins: f64,
    /// Angle-model allowance of a point's azimuth between frames (rad; 4 mrad: three times the
    /// 1.3 mrad phase-centre parallax and multipath angle errors measured in the noiseless
    /// closed loop, CHANGELOG stop 13).
    pub angle_model_rad: f64,
    /// How long a point labelled dynamic keeps its neighbourhood suspect (s).
    pub suspect_s: f64,
    /// Fastest mover the suspect neighbourhood allows for (m/s; a brisk walk, 2 m/s).
    pub mover_speed_m_s: f64,
    /// Largest change of a mover's radial velocity per second the suspect test allows
    /// (m/s²; 2 m/s², a walker's torso over a gait cycle).
    pub mover_accel_m_s2: f64,
    /// Largest change of the ego velocity per second the prediction allows (m/s²; 1 m/s², the
    /// order of a ground robot's or a hand's sustained acceleration).
    pub accel_m_s2: f64,
    /// Shortest window over which a confirmation makes an exactly determined set redundant (s).
    pub min_confirm_span_s: f64,
}

impl Default for TemporalParams {
    fn default() -> Self {
        TemporalParams {
            window_frames: 5,
            max_window_s: 1.0,
            gate_sigmas: 3.0,
            model_sigma_bins: 0.25,
            angle_model_rad: 4e-3,
            suspect_s: 0.5,
            mover_speed_m_s: 2.0,
            mover_accel_m_s2: 2.0,
            accel_m_s2: 1.0,
            min_confirm_span_s: 0.25,
        }
    }
}

/// One frame's points as the next frames see them.
#[derive(Debug, Clone)]
struct Record {
    t_s: f64,
    /// Horizontal position (m, radar frame) and tangential σ (m) of every point.
    points: Vec<([f64; 2], f64)>,
    /// The frame's accepted planar velocity (m/s), if it had one.
    velocity: Option<[f64; 2]>,
}

/// A point labelled dynamic.
#[derive(Debug, Clone, Copy)]
struct Suspect {
    t_s: f64,
    position: [f64; 2],
    radial_velocity_m_s: f64,
}

/// The state of a method's temporal segmentation: the last frames' points and velocities.
/// One per method and capture.
#[derive(Debug, Clone, Default)]
pub(crate) struct TemporalSegmenter {
    /// Settings.
    pub params: TemporalParams,
    history: VecDeque<Record>,
    suspects: Vec<Suspect>,
}

/// What one frame's segmentation computes once and every step reads.
struct Frame<'a> {
    front: &'a FrontEndProduct,
    t_s: f64,
    params: &'a SegmentParams,
    /// The radial-velocity model allowance σ_m (m/s).
    sigma_m: f64,
    /// Every point's bounds ([`point_bound`]).
    bounds: Vec<crate::crb::PointSigma>,
    /// Every point's horizontal position and tangential σ (m), as its [`Record`] keeps them.
    now: Vec<([f64; 2], f64)>,
}

/// A candidate ego velocity and what it explains.
#[derive(Debug, Clone)]
struct Hypothesis {
    v: [f64; 2],
    inliers: Vec<usize>,
    confirmed: Vec<bool>,
    score: usize,
    prediction_distance: f64,
}

/// Depth of one object along the line of sight (m): a walking person's or a chair's, 0.5 m.
pub(crate) const OBJECT_DEPTH_M: f64 = 0.5;

/// The support of a hypothesis: its inliers' weights, counted once per *object* — inliers
/// within [`OBJECT_DEPTH_M`] in range and the pair separation in azimuth of each other (linked
/// transitively) are one object (a person's torso and limbs, a box's corners, a point and its
/// elevation twin), which adds its largest weight. Counting points instead lets one extended
/// mover outvote several static reflectors.
fn support(
    points: &[crate::frontend::Point],
    inliers: &[usize],
    weights: &[usize],
    range_bin_m: f64,
    params: &SegmentParams,
) -> usize {
    support_of(&object_ids(points, inliers, range_bin_m, params), weights)
}

/// [`support`] given the inliers' objects `ids` ([`object_ids`]).
fn support_of(ids: &[usize], weights: &[usize]) -> usize {
    let mut best = vec![0usize; ids.len()];
    for (&r, &w) in ids.iter().zip(weights) {
        best[r] = best[r].max(w);
    }
    best.iter().sum()
}

/// The object each of `inliers` belongs to ([`support`]): an index into `inliers` shared by
/// the members of one object.
fn object_ids(
    points: &[crate::frontend::Point],
    inliers: &[usize],
    range_bin_m: f64,
    params: &SegmentParams,
) -> Vec<usize> {
    let n = inliers.len();
    let mut group: Vec<usize> = (0..n).collect();
    fn root(g: &mut [usize], mut i: usize) -> usize {
        while g[i] != i {
            g[i] = g[g[i]];
            i = g[i];
        }
        i
    }
    for a in 0..n {
        for b in a + 1..n {
            let (p, q) = (&points[inliers[a]], &points[inliers[b]]);
            if (p.range_m - q.range_m).abs() <= OBJECT_DEPTH_M.max(2.0 * range_bin_m)
                && (p.azimuth_rad - q.azimuth_rad).abs() < params.min_pair_separation_rad
            {
                let (ra, rb) = (root(&mut group, a), root(&mut group, b));
                group[ra] = rb;
            }
        }
    }
    (0..n).map(|k| root(&mut group, k)).collect()
}

/// Horizontal position of a point (m): `r cos φ (sin θ, cos θ)`.
fn horizontal(r: f64, az: f64, el: f64) -> [f64; 2] {
    let rh = r * el.cos();
    [rh * az.sin(), rh * az.cos()]
}

/// A planar velocity (m/s) in the segmentation's convention: heading `atan2(v_x, v_y)` (rad)
/// with the speed `|v| ≥ 0`, or, under a heading or axis prior `α`, `α` with the signed speed
/// along it.
fn heading_and_speed(v: [f64; 2], alpha: Option<f64>) -> (f64, f64) {
    match alpha {
        Some(a) => (a, v[0] * a.sin() + v[1] * a.cos()),
        None => (v[0].atan2(v[1]), v[0].hypot(v[1])),
    }
}

impl TemporalSegmenter {
    /// Segment `front`'s points of the frame at `t_s` (module docs), and remember the frame.
    pub(crate) fn segment(
        &mut self,
        front: &FrontEndProduct,
        t_s: f64,
        prior: Option<MotionPrior>,
        params: &SegmentParams,
    ) -> Result<Segmentation, NoEstimate> {
        // The window is the last `window_frames` frames, none older than `max_window_s` and
        // none later than this one (a gap in the capture, or frames given out of order,
        // start it afresh).
        let max_window_s = self.params.max_window_s;
        self.history
            .retain(|r| t_s - r.t_s <= max_window_s && r.t_s <= t_s);
        let suspect_s = self.params.suspect_s;
        self.suspects
            .retain(|s| t_s - s.t_s <= suspect_s && s.t_s <= t_s);
        let bounds: Vec<_> = front.points.iter().map(|p| point_bound(front, p)).collect();
        let now = front
            .points
            .iter()
            .zip(&bounds)
            .map(|(p, b)| {
                (
                    horizontal(p.range_m, p.azimuth_rad, p.elevation_rad),
                    self.tangential_sigma(p.range_m, p.azimuth_rad, b.sigma_ux),
                )
            })
            .collect();
        let frame = Frame {
            front,
            t_s,
            params,
            sigma_m: self.params.model_sigma_bins * front.timing.velocity_bin_m_s,
            bounds,
            now,
        };
        let out = self.segment_inner(&frame, prior);
        let velocity = out.as_ref().ok().map(|s| s.velocity_xy_m_s);
        if let Ok(seg) = &out {
            for (i, l) in seg.labels.iter().enumerate() {
                if *l == PointLabel::Dynamic {
                    self.suspects.push(Suspect {
                        t_s,
                        position: frame.now[i].0,
                        radial_velocity_m_s: front.points[i].radial_velocity_m_s,
                    });
                }
            }
        }
        // A frame without a detection (a zero-filled frame of lost packets, the radar
        // blinded) says nothing of where the static points are: kept, it would leave the next
        // frames nothing to confirm against until it left the window.
        if !frame.now.is_empty() {
            self.history.push_back(Record {
                t_s,
                points: frame.now,
                velocity,
            });
        }
        while self.history.len() > self.params.window_frames {
            self.history.pop_front();
        }
        out
    }

    /// `r·σ_θ` with the angle-model allowance (m): `σ_θ = σ_ux/cos θ` (u_x = sin θ cos φ).
    fn tangential_sigma(&self, r: f64, az: f64, sigma_ux: f64) -> f64 {
        let s_th = sigma_ux / az.cos().abs().max(0.2);
        let s = if s_th.is_finite() { s_th } else { 1.0 };
        r * (s * s + self.params.angle_model_rad.powi(2)).sqrt()
    }

    fn segment_inner(
        &self,
        frame: &Frame<'_>,
        prior: Option<MotionPrior>,
    ) -> Result<Segmentation, NoEstimate> {
        let (front, t_s, params, sigma_m) = (frame.front, frame.t_s, frame.params, frame.sigma_m);
        let points = &front.points;
        let timing = &front.timing;
        let tp = &self.params;
        // The single-frame result: a hypothesis here, and the answer to every refusal that
        // does not depend on the history (no points, too few, aliasing).
        let single = segment(points, timing, prior.map(|p| p.angle_rad()), params);
        if let Err(e) = &single
            && !matches!(
                e,
                NoEstimate::AllDynamic { .. } | NoEstimate::Underdetermined { .. }
            )
        {
            return Err(e.clone());
        }
        let cand = candidates(points, params);
        let alpha = prior.map(|p| p.angle_rad());
        let unknowns = if alpha.is_some() { 1 } else { 2 };
        // Planar direction û_h = cos φ (sin θ, cos θ) of each point.
        let u: Vec<[f64; 2]> = points
            .iter()
            .map(|p| {
                let c = p.elevation_rad.cos();
                [c * p.azimuth_rad.sin(), c * p.azimuth_rad.cos()]
            })
            .collect();
        // T1: hypotheses.
        let mut hyps: Vec<[f64; 2]> = Vec::new();
        match alpha {
            Some(a) => {
                let h = [a.sin(), a.cos()];
                for &i in &cand {
                    let c = u[i][0] * h[0] + u[i][1] * h[1];
                    if c.abs() >= params.min_cos {
                        let s = -points[i].radial_velocity_m_s / c;
                        hyps.push([s * h[0], s * h[1]]);
                    }
                }
            }
            None => {
                let min_sep = params.min_pair_separation_rad.sin();
                for (a, &i) in cand.iter().enumerate() {
                    for &j in &cand[a + 1..] {
                        if (points[i].azimuth_rad - points[j].azimuth_rad).sin().abs() < min_sep {
                            continue;
                        }
                        let det = u[i][0] * u[j][1] - u[i][1] * u[j][0];
                        if det.abs() < 1e-9 {
                            continue;
                        }
                        let (ri, rj) = (
                            -points[i].radial_velocity_m_s,
                            -points[j].radial_velocity_m_s,
                        );
                        hyps.push([
                            (ri * u[j][1] - rj * u[i][1]) / det,
                            (u[i][0] * rj - u[j][0] * ri) / det,
                        ]);
                    }
                }
            }
        }
        if let Ok(s) = &single {
            hyps.push(s.velocity_xy_m_s);
        }
        let prediction = self.prediction(t_s, sigma_m);
        if let Some((v, _)) = prediction {
            hyps.push(v);
        }
        // Suspects, once per frame: the reach uses the predicted ego speed (0 without one).
        let ego_speed = prediction.map_or(0.0, |(v, _)| v[0].hypot(v[1]));
        let suspect: Vec<bool> = (0..points.len())
            .map(|i| self.is_suspect(frame, i, ego_speed))
            .collect();
        let inliers_of = |v: [f64; 2]| -> Vec<usize> {
            let v3 = [v[0], v[1], 0.0];
            cand.iter()
                .copied()
                .filter(|&i| {
                    let r = points[i].radial_velocity_m_s + u[i][0] * v[0] + u[i][1] * v[1];
                    let s2 = frame.bounds[i].effective_variance(v3);
                    let s2 = if s2.is_finite() { s2 } else { 0.0 };
                    r.abs() <= tp.gate_sigmas * (s2 + sigma_m * sigma_m).sqrt()
                })
                .collect()
        };
        let refit = |v: [f64; 2], idx: &[usize]| -> [f64; 2] {
            match alpha {
                Some(a) => {
                    let h = [a.sin(), a.cos()];
                    let (mut num, mut den) = (0.0, 0.0);
                    for &i in idx {
                        let c = u[i][0] * h[0] + u[i][1] * h[1];
                        num -= c * points[i].radial_velocity_m_s;
                        den += c * c;
                    }
                    if den > 0.0 {
                        [num / den * h[0], num / den * h[1]]
                    } else {
                        v
                    }
                }
                None => {
                    let (mut a11, mut a12, mut a22, mut b1, mut b2) = (0.0, 0.0, 0.0, 0.0, 0.0);
                    for &i in idx {
                        let (x, y, vr) = (u[i][0], u[i][1], points[i].radial_velocity_m_s);
                        a11 += x * x;
                        a12 += x * y;
                        a22 += y * y;
                        b1 -= x * vr;
                        b2 -= y * vr;
                    }
                    let det = a11 * a22 - a12 * a12;
                    if idx.len() >= 2 && det > 1e-6 * (a11 + a22).powi(2) {
                        [(b1 * a22 - b2 * a12) / det, (a11 * b2 - a12 * b1) / det]
                    } else {
                        v
                    }
                }
            }
        };
        let mut seen: Vec<Vec<usize>> = Vec::new();
        let mut scored: Vec<Hypothesis> = Vec::new();
        for v0 in hyps {
            if !(v0[0].is_finite() && v0[1].is_finite()) {
                continue;
            }
            let first = inliers_of(v0);
            if first.is_empty() || seen.contains(&first) {
                continue;
            }
            seen.push(first.clone());
            let v = refit(v0, &first);
            let inliers = inliers_of(v);
            if inliers.is_empty() {
                continue;
            }
            let ids = object_ids(points, &inliers, timing.range_bin_m, params);
            let confirmed = self.confirm_set(frame, &inliers, &ids, v);
            let weights: Vec<usize> = inliers
                .iter()
                .zip(&confirmed)
                .map(|(&i, &c)| usize::from(c) + usize::from(!suspect[i]))
                .collect();
            let mut score = support_of(&ids, &weights);
            let prediction_distance = match prediction {
                Some((p, gate)) => {
                    let d = (v[0] - p[0]).hypot(v[1] - p[1]);
                    if d <= gate {
                        score += 1;
                    }
                    d
                }
                None => 0.0,
            };
            scored.push(Hypothesis {
                v,
                inliers,
                confirmed,
                score,
                prediction_distance,
            });
        }
        let n_cand = cand.len();
        let best = scored
            .iter()
            .enumerate()
            .max_by(|(ia, a), (ib, b)| {
                a.score
                    .cmp(&b.score)
                    .then(a.inliers.len().cmp(&b.inliers.len()))
                    .then(b.prediction_distance.total_cmp(&a.prediction_distance))
                    .then(ib.cmp(ia))
            })
            .map(|(_, h)| h.clone());
        let Some(best) = best else {
            return Err(single.err().unwrap_or(NoEstimate::AllDynamic {
                n_points: n_cand,
                largest: 0,
                needed: unknowns + 1,
            }));
        };
        // Step 4: a disjoint group with the same support — or, before the confirmation decides
        // the static set (the window shorter than `min_confirm_span_s`), with support within one
        // point of it (little but the count speaks then).
        let span = self.history.front().map(|r| t_s - r.t_s).unwrap_or(0.0);
        let mature = span >= tp.min_confirm_span_s;
        let margin = if mature { 0 } else { 1 };
        // (A single unconfirmed object is no rival by the margin: it is where every frame
        // starts — an object, not a point: a car head-on is two or three detections, one
        // object in the support.)
        let objects_of =
            |idx: &[usize]| support(points, idx, &vec![1; idx.len()], timing.range_bin_m, params);
        // Before then, a tie with a group that shares points with the winner but explains
        // others, and predicts some of their radial velocities differently by more than the
        // Doppler gate's width, is no better decided: the winner's extra inlier can be a
        // chance agreement of movers' points (measured: `stress_movers_outnumber` in the lab
        // world, frame 2, 2.09 m/s against 0.25 m/s), and the confirmation does not decide yet.
        let same_world = tp.gate_sigmas * sigma_m;
        let radial_spread = |a: [f64; 2], b: [f64; 2], idx: &[usize]| {
            let d = [a[0] - b[0], a[1] - b[1]];
            idx.iter()
                .map(|&i| (u[i][0] * d[0] + u[i][1] * d[1]).abs())
                .fold(0.0f64, f64::max)
        };
        if let Some(rival) = scored.iter().find(|h| {
            let close = h.score == best.score
                || (h.score + margin >= best.score && objects_of(&h.inliers) > 1);
            let disjoint = !h.inliers.iter().any(|i| best.inliers.contains(i));
            let tied_overlap = !mature
                && h.score == best.score
                && h.inliers.iter().any(|i| !best.inliers.contains(i))
                && radial_spread(h.v, best.v, &h.inliers).max(radial_spread(
                    h.v,
                    best.v,
                    &best.inliers,
                )) > same_world;
            (close && disjoint) || tied_overlap
        }) {
            let heading_speed = |v: [f64; 2]| {
                let (h, s) = heading_and_speed(v, alpha);
                (h.to_degrees(), s)
            };
            let (hb, sb) = heading_speed(best.v);
            let (hr, sr) = heading_speed(rival.v);
            return Err(NoEstimate::Ambiguous {
                groups: 2,
                scores: [best.score, rival.score],
                shared: rival
                    .inliers
                    .iter()
                    .filter(|i| best.inliers.contains(i))
                    .count(),
                speeds_m_s: [sb, sr],
                headings_deg: [hb, hr],
            });
        }
        // Step 6: once the window is long enough, the static set is the confirmed inliers: an
        // unconfirmed one is a mover passing through the static Doppler line, a chance
        // agreement of movers' points, or a point too new to judge (it joins once it has been
        // seen over the window).
        let mut static_idx: Vec<usize> = best
            .inliers
            .iter()
            .zip(&best.confirmed)
            .filter(|&(_, &c)| c || !mature)
            .map(|(&i, _)| i)
            .collect();
        // Step 7, continuation: fewer confirmed objects than unknowns (with as many, step 6's
        // history redundancy holds), but the winner continues the track
        // (within the prediction's gate), no disjoint group has a redundant object set of its
        // own, and its inliers outside the suspect neighbourhoods are a redundant object set:
        // they are the static set (module docs).
        if mature && objects_of(&static_idx) < unknowns {
            let in_gate = prediction
                .is_some_and(|(p, gate)| (best.v[0] - p[0]).hypot(best.v[1] - p[1]) <= gate);
            let rival = || {
                scored.iter().any(|h| {
                    !h.inliers.iter().any(|i| best.inliers.contains(i))
                        && objects_of(&h.inliers) > unknowns
                })
            };
            let clean: Vec<usize> = best
                .inliers
                .iter()
                .copied()
                .filter(|&i| !suspect[i])
                .collect();
            if in_gate && objects_of(&clean) > unknowns && !rival() {
                static_idx = clean;
            }
        }
        let mut labels = vec![PointLabel::Excluded; points.len()];
        for &i in &cand {
            labels[i] = PointLabel::Dynamic;
        }
        // An inlier left out for want of confirmation is not known to move: excluded, not
        // dynamic (and no suspect).
        for &i in &best.inliers {
            labels[i] = PointLabel::Excluded;
        }
        for &i in &static_idx {
            labels[i] = PointLabel::Static;
        }
        // Redundancy counts objects, not points: a point's elevation twin or a second corner of
        // one box adds no independent direction.
        let objects = objects_of(&static_idx);
        // (At maturity every point of the static set is confirmed; a continuation's set has
        // more objects than unknowns, so it never needs this.)
        let history_redundant = objects == unknowns && mature;
        if objects <= unknowns && !history_redundant {
            return Err(if objects < unknowns || n_cand > unknowns {
                NoEstimate::AllDynamic {
                    n_points: n_cand,
                    largest: objects,
                    needed: unknowns + 1,
                }
            } else {
                NoEstimate::Underdetermined {
                    points: static_idx.len(),
                    unknowns,
                    chi2_per_dof: None,
                    limit_per_dof: None,
                }
            });
        }
        let v = refit(best.v, &static_idx);
        let (heading, speed) = heading_and_speed(v, alpha);
        Ok(Segmentation {
            labels,
            static_idx,
            heading_rad: heading,
            heading_known: alpha.is_some(),
            speed_m_s: speed,
            sigma_m_s: sigma_m,
            velocity_xy_m_s: v,
            confirmed: best.confirmed.iter().filter(|c| **c).count(),
            history_redundant,
        })
    }

    /// The velocity predicted for `t_s` from the last accepted frame and its gate (m/s): the
    /// last velocity, `model_sigma·g + accel·Δt` wide.
    fn prediction(&self, t_s: f64, sigma_m: f64) -> Option<([f64; 2], f64)> {
        let last = self.history.iter().rev().find(|r| r.velocity.is_some())?;
        let dt = (t_s - last.t_s).max(0.0);
        let gate = self.params.gate_sigmas * sigma_m + self.params.accel_m_s2 * dt;
        last.velocity.map(|v| (v, gate))
    }

    /// Ego displacement (m, horizontal, radar frame) from kept frame `from` to `t_s`,
    /// trapezoidal over the frames' accepted velocities, `v` where a frame has none and for
    /// this frame (eq. T3).
    fn displacement(
        &self,
        v: [f64; 2],
        t_s: f64,
        sigma_m: f64,
        from: usize,
    ) -> Option<([f64; 2], f64)> {
        let first = self.history.get(from)?;
        // A frame's velocity stands for this world only where the hypothesis could have
        // reached it under the acceleration bound; otherwise (a frame that chose another
        // group) the hypothesis stands in.
        let velocity_of = |r: &Record| match r.velocity {
            Some(w)
                if (w[0] - v[0]).hypot(w[1] - v[1])
                    <= self.params.gate_sigmas * sigma_m
                        + self.params.accel_m_s2 * (t_s - r.t_s).abs() =>
            {
                w
            }
            _ => v,
        };
        let mut d = [0.0, 0.0];
        let mut prev = (first.t_s, velocity_of(first));
        for r in self.history.iter().skip(from + 1) {
            let vr = velocity_of(r);
            let dt = r.t_s - prev.0;
            d[0] += 0.5 * (prev.1[0] + vr[0]) * dt;
            d[1] += 0.5 * (prev.1[1] + vr[1]) * dt;
            prev = (r.t_s, vr);
        }
        let dt = t_s - prev.0;
        d[0] += 0.5 * (prev.1[0] + v[0]) * dt;
        d[1] += 0.5 * (prev.1[1] + v[1]) * dt;
        let span = t_s - first.t_s;
        (span > 0.0).then_some((d, span))
    }

    /// Eq. T3: which of the points `idx` of this frame were, at the oldest kept frame and at
    /// least half of the later kept frames, where static points would have been under ego
    /// velocity `v` (one frame alone can hold a chance neighbour). Each is associated with the old
    /// point nearest in azimuth within the range gate; its azimuth residual
    /// `e_i = wrap(θ_old − ∠(p_i + D))` is the platform's turn plus noise for a static point.
    /// The common turn is zero, or the residual of one point that confirms more distinct
    /// objects (and at least [`TURN_FREE_POINTS`]); one or two points keep the zero-turn test,
    /// and a mover among static points cannot drag the turn with it.
    /// `ids` are the points' objects ([`object_ids`]).
    fn confirm_set(
        &self,
        frame: &Frame<'_>,
        idx: &[usize],
        ids: &[usize],
        v: [f64; 2],
    ) -> Vec<bool> {
        let n_rec = self.history.len();
        if n_rec == 0 {
            return vec![false; idx.len()];
        }
        let oldest = self.matches(frame, idx, ids, v, 0);
        let mut others = vec![0usize; idx.len()];
        for k in 1..n_rec {
            for (o, m) in others.iter_mut().zip(self.matches(frame, idx, ids, v, k)) {
                *o += usize::from(m);
            }
        }
        let needed = (n_rec - 1).div_ceil(2);
        oldest
            .iter()
            .zip(&others)
            .map(|(&m, &o)| m && o >= needed)
            .collect()
    }

    /// Which of the points `idx` have a static counterpart in kept frame `k` under `v`
    /// ([`Self::confirm_set`]).
    fn matches(
        &self,
        frame: &Frame<'_>,
        idx: &[usize],
        ids: &[usize],
        v: [f64; 2],
        k: usize,
    ) -> Vec<bool> {
        let (Some(old), Some((d, span))) = (
            self.history.get(k),
            self.displacement(v, frame.t_s, frame.sigma_m, k),
        ) else {
            return vec![false; idx.len()];
        };
        let s_d = frame.sigma_m * span;
        let range_bin_m = frame.front.timing.range_bin_m;
        let s_r = (2.0 * range_bin_m * range_bin_m / 12.0 + s_d * s_d).sqrt();
        let g = self.params.gate_sigmas;
        // (azimuth residual rad, predicted range m, tangential σ m) of each associated point.
        let assoc: Vec<Option<(f64, f64, f64)>> = idx
            .iter()
            .map(|&i| {
                let (now, s_now) = frame.now[i];
                let pred = [now[0] + d[0], now[1] + d[1]];
                let (r, th) = (pred[0].hypot(pred[1]), pred[0].atan2(pred[1]));
                if !(r > 0.0) {
                    return None;
                }
                old.points
                    .iter()
                    .filter(|(q, _)| (q[0].hypot(q[1]) - r).abs() <= g * s_r)
                    .map(|&(q, s_old)| {
                        let e = wrap_pi(q[0].atan2(q[1]) - th);
                        let s_t = (s_now * s_now + s_old * s_old + s_d * s_d).sqrt();
                        (e, r, s_t)
                    })
                    .min_by(|a, b| a.0.abs().total_cmp(&b.0.abs()))
            })
            .collect();
        // The turn: zero, or the residual of one associated point that confirms more distinct
        // objects than zero does and at least TURN_FREE_POINTS of them (a turn is common to
        // every static point; one point can always be "confirmed" by its own residual, and an
        // object's twin points share one residual, so only distinct objects count). Ties keep
        // the smaller turn.
        let confirmed_under = |turn: f64| -> Vec<bool> {
            assoc
                .iter()
                .map(|a| a.is_some_and(|(e, r, s_t)| (wrap_pi(e - turn) * r).abs() <= g * s_t))
                .collect()
        };
        let objects = |c: &[bool]| -> usize {
            let mut o: Vec<usize> = ids
                .iter()
                .zip(c)
                .filter(|(_, c)| **c)
                .map(|(&r, _)| r)
                .collect();
            o.sort_unstable();
            o.dedup();
            o.len()
        };
        let mut best = (objects(&confirmed_under(0.0)), 0.0f64);
        for &(e, _, _) in assoc.iter().flatten() {
            let n = objects(&confirmed_under(e));
            if n >= TURN_FREE_POINTS && (n > best.0 || (n == best.0 && e.abs() < best.1.abs())) {
                best = (n, e);
            }
        }
        confirmed_under(best.1)
    }

    /// Whether point `i` lies within reach of a recent dynamic point (step 5): a mover at
    /// `mover_speed` relative to the ground, seen from a radar at `ego_speed_m_s`, for the
    /// time since.
    fn is_suspect(&self, frame: &Frame<'_>, i: usize, ego_speed_m_s: f64) -> bool {
        let (p, now, t_s) = (&frame.front.points[i], frame.now[i].0, frame.t_s);
        let reach_speed = self.params.mover_speed_m_s + ego_speed_m_s;
        let slack = 2.0 * frame.front.timing.range_bin_m;
        let gate = self.params.gate_sigmas * frame.sigma_m;
        self.suspects.iter().any(|s| {
            let age = (t_s - s.t_s).max(0.0);
            (now[0] - s.position[0]).hypot(now[1] - s.position[1]) <= reach_speed * age + slack
                && (p.radial_velocity_m_s - s.radial_velocity_m_s).abs()
                    <= self.params.mover_accel_m_s2 * age + gate
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frontend::Point;

    fn pt(range_m: f64, az_deg: f64, el_deg: f64) -> Point {
        Point {
            range_bin: 0,
            doppler_bin: 0,
            range_m,
            azimuth_rad: az_deg.to_radians(),
            elevation_rad: el_deg.to_radians(),
            radial_velocity_m_s: -0.25,
            snr_db: 40.0,
            chirp_snr_db: 20.0,
            doppler_fold: 0,
            coherence: 1.0,
        }
    }

    #[test]
    fn support_counts_objects_not_points() {
        // A person's torso and head (same azimuth, 0.3 m apart in range, two elevations), a
        // corner and its floor-bounce twin, and a second corner well apart.
        let pts = vec![
            pt(5.1, 4.7, 7.0),
            pt(5.4, 4.9, 12.0),
            pt(4.4, -10.0, 1.0),
            pt(4.42, -10.1, -1.0),
            pt(6.0, 25.0, 0.0),
        ];
        let p = SegmentParams::default();
        let all: Vec<usize> = (0..pts.len()).collect();
        assert_eq!(support(&pts, &all, &[1; 5], 0.044, &p), 3);
        // An object adds its largest weight, once.
        assert_eq!(support(&pts, &all, &[2, 0, 1, 2, 0], 0.044, &p), 2 + 2);
        // Beyond the object depth in range, the same azimuth is another object.
        let far = vec![pt(5.1, 4.7, 7.0), pt(5.7, 4.7, 7.0)];
        assert_eq!(support(&far, &[0, 1], &[1, 1], 0.044, &p), 2);
    }
}
