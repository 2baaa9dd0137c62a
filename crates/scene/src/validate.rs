//! Semantic checks of a parsed scene: ranges, keys that fit the kind, speeds against the
//! radar's unambiguous maximum `v_max = λ_eff/(4T)` (`RadarConfig::velocity_axis`, λ at the
//! sampled-sweep centre), and the resource limits of `limits.rs` (scatterers, paths, frames,
//! physics steps; a scene of no frame is refused there too).

use crate::error::{SceneError, SceneErrorKind};
use crate::load::Locator;
use crate::realism::Realism;
use crate::spec::{
    MoverSpec, PathSegmentSpec, PlatformKind, ReflectorKind, ReflectorSpec, SceneSpec,
};
use egoradar_radar::{RadarConfig, compact_number as num};

type R = Result<(), SceneError>;

/// Largest coordinate or extent (m) a scene may use. Beyond it a 4 mm wavelength's phase is
/// lost in f64 rounding and squared lengths start to overflow; no indoor or field scene needs it.
pub(crate) const MAX_COORD_M: f64 = 1e6;

/// Largest UGV suspension heave amplitude (mm): a ground robot's body on its wheels moves by
/// millimetres indoors; 50 mm is rough terrain.
const MAX_SUSPENSION_MM: f64 = 50.0;
/// Largest suspension pitch or roll amplitude (deg).
const MAX_TILT_DEG: f64 = 10.0;
/// Largest UAV rotor-vibration amplitude (µm): airframe vibration is microns to tens of
/// microns; at 1 mm and 150 Hz the airframe would move at ≈ 1 m/s.
const MAX_VIBRATION_UM: f64 = 1000.0;
/// Highest UAV rotor-vibration frequency (Hz): blade-pass frequencies of small rotors are
/// hundreds of hertz.
const MAX_VIBRATION_HZ: f64 = 2000.0;
/// Highest frequency of a body's bob or swing (Hz).
const MAX_BODY_HZ: f64 = 10.0;
/// Highest step frequency of a walker or of the hand carrying the radar (Hz): walking is
/// ≈ 1.8 Hz, running ≈ 3 Hz.
const MAX_GAIT_HZ: f64 = 5.0;
/// Largest corner-reflector edge (m): calibration trihedrals are centimetres to decimetres;
/// a 2 m one is already ≈ +67 dBsm at 77 GHz.
const MAX_CORNER_EDGE_M: f64 = 2.0;

/// Range of an RCS given in dBsm: −100 dBsm (1e-10 m², far below any noise floor) to
/// +100 dBsm (1e10 m², beyond any real target); outside it 10^(x/10) under- or overflows in
/// the radar equation.
pub(crate) const RCS_DBSM_RANGE: (f64, f64) = (-100.0, 100.0);

fn coords(loc: &Locator<'_>, path: &str, v: &[f64]) -> R {
    for (i, x) in v.iter().enumerate() {
        if x.abs() > MAX_COORD_M {
            return Err(inv(
                loc,
                &format!("{path}[{i}]"),
                format!("must be within ±{MAX_COORD_M:e} m, got {x:e}"),
            ));
        }
    }
    Ok(())
}

fn length(loc: &Locator<'_>, path: &str, v: f64) -> R {
    if v.abs() > MAX_COORD_M {
        return Err(inv(
            loc,
            path,
            format!("must be at most {MAX_COORD_M:e} m, got {v:e}"),
        ));
    }
    Ok(())
}

fn rcs_dbsm(loc: &Locator<'_>, path: &str, v: Option<f64>) -> R {
    let (lo, hi) = RCS_DBSM_RANGE;
    match v {
        Some(x) if !(lo..=hi).contains(&x) => Err(inv(
            loc,
            path,
            format!("must be in [{lo}, {hi}] dBsm, got {x:e}"),
        )),
        _ => Ok(()),
    }
}

fn inv(loc: &Locator<'_>, path: &str, msg: impl Into<String>) -> SceneError {
    loc.at(path, SceneErrorKind::Invalid(msg.into()))
}

/// A sinusoidal motion of `amplitude_m` (m) at `hz` moves at up to `2π·f·A` (m/s): past the
/// radar's v_max it would alias, so it is refused under the amplitude's own key (the world's
/// v_max check would blame the platform's speed). A necessary bound: the motions' sum is
/// checked on the built world.
fn oscillation(loc: &Locator<'_>, path: &str, amplitude_m: f64, hz: f64, vmax: f64) -> R {
    let peak = 2.0 * std::f64::consts::PI * hz * amplitude_m;
    if peak > vmax {
        return Err(inv(
            loc,
            path,
            format!(
                "{} m at {} Hz moves at up to {peak:.3} m/s (2π·f·A), past the radar's max velocity {vmax:.4} m/s",
                num(amplitude_m),
                num(hz)
            ),
        ));
    }
    Ok(())
}

fn positive(loc: &Locator<'_>, path: &str, v: f64) -> R {
    if v > 0.0 {
        Ok(())
    } else {
        Err(inv(loc, path, format!("must be > 0, got {}", num(v))))
    }
}

fn non_negative(loc: &Locator<'_>, path: &str, v: f64) -> R {
    if v >= 0.0 {
        Ok(())
    } else {
        Err(inv(loc, path, format!("must be >= 0, got {}", num(v))))
    }
}

fn speed(loc: &Locator<'_>, path: &str, v: f64, max: f64) -> R {
    if v.abs() > max {
        Err(loc.at(
            path,
            SceneErrorKind::SpeedAboveMax {
                speed_m_s: v.abs(),
                max_m_s: max,
            },
        ))
    } else {
        Ok(())
    }
}

/// Checks a speed specification (`speed_m_s` xor `speed_profile`).
fn speeds(
    loc: &Locator<'_>,
    base: &str,
    constant: Option<f64>,
    profile: &Option<Vec<[f64; 2]>>,
    max: f64,
) -> R {
    if constant.is_some() && profile.is_some() {
        return Err(inv(
            loc,
            &format!("{base}.speed_profile"),
            "give either speed_m_s or speed_profile, not both",
        ));
    }
    if let Some(v) = constant {
        speed(loc, &format!("{base}.speed_m_s"), v, max)?;
    }
    if let Some(p) = profile {
        if p.is_empty() {
            return Err(inv(
                loc,
                &format!("{base}.speed_profile"),
                "needs at least one [t_s, speed_m_s] knot",
            ));
        }
        for (i, k) in p.iter().enumerate() {
            if i > 0 && k[0] <= p[i - 1][0] {
                return Err(inv(
                    loc,
                    &format!("{base}.speed_profile[{i}][0]"),
                    format!("knot times must increase ({} after {})", k[0], p[i - 1][0]),
                ));
            }
            speed(loc, &format!("{base}.speed_profile[{i}][1]"), k[1], max)?;
        }
    }
    Ok(())
}

fn path_segments(loc: &Locator<'_>, base: &str, segs: &[PathSegmentSpec]) -> R {
    for (i, s) in segs.iter().enumerate() {
        let p = format!("{base}[{i}]");
        match (s.straight_m, s.turn_deg, s.radius_m) {
            (Some(l), None, None) => {
                positive(loc, &format!("{p}.straight_m"), l)?;
                length(loc, &format!("{p}.straight_m"), l)?;
            }
            (None, Some(_), Some(r)) => {
                positive(loc, &format!("{p}.radius_m"), r)?;
                length(loc, &format!("{p}.radius_m"), r)?;
            }
            _ => {
                return Err(inv(
                    loc,
                    &p,
                    "a segment is { straight_m = L } or { turn_deg = A, radius_m = R }",
                ));
            }
        }
    }
    Ok(())
}

/// Validate everything that can be checked without simulating.
/// `lo ≤ v ≤ hi`, named by `path`.
fn within(loc: &Locator<'_>, path: &str, v: f64, lo: f64, hi: f64, unit: &str) -> R {
    if (lo..=hi).contains(&v) {
        Ok(())
    } else {
        Err(inv(
            loc,
            path,
            format!("must be in [{lo}, {hi}]{unit}, got {}", num(v)),
        ))
    }
}

/// Smallest scatterer spacing of the realism groups (m): below it a room's surfaces would
/// make millions of scatterers; the limits (`limits.rs`) bound the total anyway.
pub(crate) const MIN_REALISM_SPACING_M: f64 = 0.01;

/// The realism in force: each magnitude in its physical range, named by its `[realism.*]`
/// key (the profile's own defaults pass by construction).
fn realism(loc: &Locator<'_>, r: &Realism) -> R {
    let sp = MIN_REALISM_SPACING_M;
    if let Some(o) = &r.objects {
        within(
            loc,
            "realism.objects.surface_spacing_m",
            o.surface_spacing_m,
            sp,
            10.0,
            " m",
        )?;
        within(
            loc,
            "realism.objects.scattering_coeff",
            o.scattering_coeff,
            0.0,
            1.0,
            "",
        )?;
        within(
            loc,
            "realism.objects.person_rcs_dbsm",
            o.person_rcs_dbsm,
            -40.0,
            20.0,
            " dBsm",
        )?;
    }
    if let Some(c) = &r.clutter {
        within(
            loc,
            "realism.clutter.spacing_m",
            c.spacing_m,
            sp,
            10.0,
            " m",
        )?;
        within(
            loc,
            "realism.clutter.scattering_coeff",
            c.scattering_coeff,
            0.0,
            1.0,
            "",
        )?;
        if c.max_bounces > 2 {
            return Err(inv(loc, "realism.clutter.max_bounces", "must be 0, 1 or 2"));
        }
    }
    if let Some(p) = &r.radar {
        // A path of 0 would switch the coupling off without a word: refused instead (set
        // the isolation high to make the coupling negligible).
        if !(p.coupling_path_m > 0.0 && p.coupling_path_m <= 1.0) {
            return Err(inv(
                loc,
                "realism.radar.coupling_path_m",
                format!("must be in (0, 1] m, got {}", p.coupling_path_m),
            ));
        }
        within(
            loc,
            "realism.radar.chirp_start_jitter_ns",
            p.chirp_start_jitter_ns,
            0.0,
            100.0,
            " ns",
        )?;
        within(
            loc,
            "realism.radar.coupling_isolation_db",
            p.coupling_isolation_db,
            0.0,
            200.0,
            " dB",
        )?;
    }
    if let Some(p) = &r.platform {
        within(
            loc,
            "realism.platform.ugv_vibration_m_s2",
            p.ugv_vibration_m_s2,
            0.0,
            50.0,
            " m/s²",
        )?;
        within(
            loc,
            "realism.platform.handheld_swing_deg",
            p.handheld_swing_deg,
            0.0,
            80.0,
            " deg",
        )?;
        within(
            loc,
            "realism.platform.mount_misalignment_deg",
            p.mount_misalignment_deg,
            0.0,
            10.0,
            " deg",
        )?;
    }
    if let Some(m) = &r.mocap {
        within(
            loc,
            "realism.mocap.rate_hz",
            m.rate_hz,
            1.0,
            10_000.0,
            " Hz",
        )?;
        within(
            loc,
            "realism.mocap.jitter_mm",
            m.jitter_mm,
            0.0,
            100.0,
            " mm",
        )?;
        within(
            loc,
            "realism.mocap.latency_ms",
            m.latency_ms,
            0.0,
            1000.0,
            " ms",
        )?;
    }
    Ok(())
}

/// The `[realism.radar]` key of a `SignalSettings` field path (`impairments.x` →
/// `realism.radar.x`, `impairments.coupling.y` → `realism.radar.coupling_y`), or the
/// `[signal]` key of any other field.
fn signal_field_path(field: &str) -> String {
    match field.strip_prefix("impairments.") {
        // The coupling's level is computed from its isolation (`realism::signal_settings`).
        Some("coupling.level_dbfs") => "realism.radar.coupling_isolation_db".to_string(),
        Some(rest) => format!("realism.radar.{}", rest.replace("coupling.", "coupling_")),
        None => format!("signal.{field}"),
    }
}

pub(crate) fn validate(
    spec: &SceneSpec,
    cfg: &RadarConfig,
    real: &Realism,
    loc: &Locator<'_>,
) -> R {
    let vmax = cfg.max_velocity_m_s();
    positive(loc, "duration_s", spec.duration_s)?;
    if spec.duration_s > 600.0 {
        return Err(inv(loc, "duration_s", "must be <= 600 s"));
    }
    if !(spec.physics_dt_s > 0.0 && spec.physics_dt_s <= 1e-3) {
        return Err(inv(
            loc,
            "physics_dt_s",
            format!("must be in (0, 0.001] s, got {}", spec.physics_dt_s),
        ));
    }
    let pl = &spec.platform;
    coords(loc, "platform.start_m", &pl.start_m)?;
    coords(loc, "platform.mount.position_m", &pl.mount.position_m)?;
    speeds(loc, "platform", pl.speed_m_s, &pl.speed_profile, vmax)?;
    path_segments(loc, "platform.path", &pl.path)?;
    let kind_ok = [
        ("ugv", pl.ugv.is_some(), PlatformKind::Ugv),
        ("uav", pl.uav.is_some(), PlatformKind::Uav),
        ("handheld", pl.handheld.is_some(), PlatformKind::Handheld),
    ];
    for (name, present, k) in kind_ok {
        if present && pl.kind != k {
            return Err(inv(
                loc,
                &format!("platform.{name}"),
                format!("a [platform.{name}] table needs kind = \"{name}\""),
            ));
        }
    }
    // Upper bounds: wide around any ground robot, drone or hand (beyond them the motion, not
    // the key, would be blamed by the v_max check that follows).
    if let Some(u) = &pl.ugv {
        within(
            loc,
            "platform.ugv.suspension_mm",
            u.suspension_mm,
            0.0,
            MAX_SUSPENSION_MM,
            " mm",
        )?;
        within(
            loc,
            "platform.ugv.suspension_pitch_deg",
            u.suspension_pitch_deg,
            0.0,
            MAX_TILT_DEG,
            " deg",
        )?;
        within(
            loc,
            "platform.ugv.suspension_roll_deg",
            u.suspension_roll_deg,
            0.0,
            MAX_TILT_DEG,
            " deg",
        )?;
    }
    if let Some(u) = &pl.uav {
        positive(loc, "platform.uav.mass_kg", u.mass_kg)?;
        within(
            loc,
            "platform.uav.vibration_um",
            u.vibration_um,
            0.0,
            MAX_VIBRATION_UM,
            " um",
        )?;
        positive(loc, "platform.uav.vibration_hz", u.vibration_hz)?;
        within(
            loc,
            "platform.uav.vibration_hz",
            u.vibration_hz,
            0.0,
            MAX_VIBRATION_HZ,
            " Hz",
        )?;
        non_negative(loc, "platform.uav.bob_cm", u.bob_cm)?;
        positive(loc, "platform.uav.bob_hz", u.bob_hz)?;
        within(
            loc,
            "platform.uav.bob_hz",
            u.bob_hz,
            0.0,
            MAX_BODY_HZ,
            " Hz",
        )?;
        non_negative(loc, "platform.uav.wobble_deg", u.wobble_deg)?;
        if u.wobble_deg > 20.0 {
            return Err(inv(loc, "platform.uav.wobble_deg", "must be <= 20 deg"));
        }
        non_negative(loc, "platform.uav.gust_m_s2", u.gust_m_s2)?;
        within(loc, "platform.uav.bob_cm", u.bob_cm, 0.0, 100.0, " cm")?;
        within(
            loc,
            "platform.uav.gust_m_s2",
            u.gust_m_s2,
            0.0,
            50.0,
            " m/s²",
        )?;
        oscillation(
            loc,
            "platform.uav.vibration_um",
            u.vibration_um * 1e-6,
            u.vibration_hz,
            vmax,
        )?;
        oscillation(loc, "platform.uav.bob_cm", u.bob_cm * 1e-2, u.bob_hz, vmax)?;
    }
    if pl.kind == PlatformKind::Uav && pl.start_m[2] < 0.3 {
        return Err(inv(
            loc,
            "platform.start_m",
            "a UAV starts airborne: z must be >= 0.3 m",
        ));
    }
    if let Some(h) = &pl.handheld {
        positive(loc, "platform.handheld.gait_hz", h.gait_hz)?;
        within(
            loc,
            "platform.handheld.gait_hz",
            h.gait_hz,
            0.0,
            MAX_GAIT_HZ,
            " Hz",
        )?;
        non_negative(loc, "platform.handheld.bounce_cm", h.bounce_cm)?;
        positive(loc, "platform.handheld.stick_m", h.stick_m)?;
        non_negative(loc, "platform.handheld.swing_deg", h.swing_deg)?;
        if h.swing_deg > 45.0 {
            return Err(inv(loc, "platform.handheld.swing_deg", "must be <= 45 deg"));
        }
        positive(loc, "platform.handheld.swing_hz", h.swing_hz)?;
        within(
            loc,
            "platform.handheld.swing_hz",
            h.swing_hz,
            0.0,
            MAX_BODY_HZ,
            " Hz",
        )?;
        within(
            loc,
            "platform.handheld.bounce_cm",
            h.bounce_cm,
            0.0,
            50.0,
            " cm",
        )?;
        within(loc, "platform.handheld.stick_m", h.stick_m, 0.0, 5.0, " m")?;
        oscillation(
            loc,
            "platform.handheld.bounce_cm",
            h.bounce_cm * 1e-2,
            h.gait_hz,
            vmax,
        )?;
        oscillation(
            loc,
            "platform.handheld.swing_deg",
            h.stick_m * h.swing_deg.to_radians(),
            h.swing_hz,
            vmax,
        )?;
    }
    for (i, r) in spec.reflectors.iter().enumerate() {
        reflector(loc, &format!("reflectors[{i}]"), r)?;
    }
    for (i, m) in spec.movers.iter().enumerate() {
        mover(loc, &format!("movers[{i}]"), m, vmax)?;
    }
    if spec.multipath.max_bounces > 2 {
        return Err(inv(loc, "multipath.max_bounces", "must be 0, 1 or 2"));
    }
    let imu = &spec.imu;
    if !(imu.rate_hz > 0.0 && imu.rate_hz <= 8000.0) {
        return Err(inv(loc, "imu.rate_hz", "must be in (0, 8000] Hz"));
    }
    non_negative(
        loc,
        "imu.accel_noise_ug_per_rt_hz",
        imu.accel_noise_ug_per_rt_hz,
    )?;
    non_negative(
        loc,
        "imu.gyro_noise_dps_per_rt_hz",
        imu.gyro_noise_dps_per_rt_hz,
    )?;
    non_negative(loc, "imu.accel_bias_mg", imu.accel_bias_mg)?;
    non_negative(loc, "imu.gyro_bias_dph", imu.gyro_bias_dph)?;
    positive(loc, "imu.bias_tau_s", imu.bias_tau_s)?;
    positive(loc, "imu.accel_range_g", imu.accel_range_g)?;
    positive(loc, "imu.gyro_range_dps", imu.gyro_range_dps)?;
    realism(loc, real)?;
    let signal = crate::realism::signal_settings(&spec.signal, cfg, real);
    if let Err(e) = signal.validate() {
        let path = match &e {
            egoradar_signal::SignalError::InvalidSetting { field, .. } => signal_field_path(field),
            _ => "signal".to_string(),
        };
        return Err(loc.at(&path, SceneErrorKind::Invalid(e.to_string())));
    }
    // What the cfg asks of the receiver chain (rxGain, txOutPower) is checked here too, so a
    // cfg the synthesiser cannot model is refused at load, naming the cfg, not at frame 0.
    if let Err(e) = egoradar_signal::ReceiverChain::new(cfg, &signal) {
        return Err(loc.at(
            "radar_cfg",
            SceneErrorKind::BadCfg {
                path: spec.radar_cfg.clone(),
                reason: match e {
                    egoradar_signal::SignalError::UnsupportedConfig(m) => m,
                    other => other.to_string(),
                },
            },
        ));
    }
    crate::limits::check(spec, cfg, real, loc, &crate::limits::limits())
}

fn reflector(loc: &Locator<'_>, p: &str, r: &ReflectorSpec) -> R {
    use ReflectorKind as K;
    let keys: [(&str, bool, &[K]); 14] = [
        (
            "position_m",
            r.position_m.is_some(),
            &[K::Point, K::Corner, K::Chair, K::Box, K::Absorber, K::Floor],
        ),
        (
            "rcs_dbsm",
            r.rcs_dbsm.is_some(),
            &[K::Point, K::Corner, K::Chair, K::Box, K::Wall, K::Floor],
        ),
        (
            "rcs_m2",
            r.rcs_m2.is_some(),
            &[K::Point, K::Corner, K::Chair, K::Box, K::Wall, K::Floor],
        ),
        (
            "yaw_deg",
            r.yaw_deg.is_some(),
            &[K::Point, K::Corner, K::Chair, K::Box, K::Absorber],
        ),
        (
            "beamwidth_deg",
            r.beamwidth_deg.is_some(),
            &[K::Point, K::Corner],
        ),
        ("edge_m", r.edge_m.is_some(), &[K::Corner]),
        (
            "size_m",
            r.size_m.is_some(),
            &[K::Box, K::Absorber, K::Floor],
        ),
        ("start_m", r.start_m.is_some(), &[K::Wall]),
        ("end_m", r.end_m.is_some(), &[K::Wall]),
        ("height_m", r.height_m.is_some(), &[K::Wall]),
        ("thickness_m", r.thickness_m.is_some(), &[K::Wall]),
        (
            "reflection_coeff",
            r.reflection_coeff.is_some(),
            &[K::Wall, K::Floor],
        ),
        (
            "scatterer_spacing_m",
            r.scatterer_spacing_m.is_some(),
            &[K::Wall, K::Floor],
        ),
        (
            "specular_return",
            r.specular_return.is_some(),
            &[K::Wall, K::Floor],
        ),
    ];
    let kind_name = format!("{:?}", r.kind).to_lowercase();
    for (key, present, kinds) in keys {
        if present && !kinds.contains(&r.kind) {
            return Err(inv(
                loc,
                &format!("{p}.{key}"),
                format!("not a key of a {kind_name} reflector"),
            ));
        }
    }
    if let Some(v) = &r.position_m {
        coords(loc, &format!("{p}.position_m"), v)?;
    }
    for (key, v) in [("start_m", &r.start_m), ("end_m", &r.end_m)] {
        if let Some(v) = v {
            coords(loc, &format!("{p}.{key}"), v)?;
        }
    }
    if let Some(v) = &r.size_m {
        coords(loc, &format!("{p}.size_m"), v)?;
    }
    for (key, v) in [
        ("edge_m", r.edge_m),
        ("height_m", r.height_m),
        ("thickness_m", r.thickness_m),
    ] {
        if let Some(v) = v {
            length(loc, &format!("{p}.{key}"), v)?;
        }
    }
    rcs_dbsm(loc, &format!("{p}.rcs_dbsm"), r.rcs_dbsm)?;
    if let Some(s) = r.rcs_m2
        && s > 10f64.powf(RCS_DBSM_RANGE.1 / 10.0)
    {
        return Err(inv(
            loc,
            &format!("{p}.rcs_m2"),
            format!("must be at most 1e10 m², got {s:e}"),
        ));
    }
    if r.rcs_dbsm.is_some() && r.rcs_m2.is_some() {
        return Err(inv(
            loc,
            &format!("{p}.rcs_m2"),
            "give either rcs_dbsm or rcs_m2, not both",
        ));
    }
    if let Some(s) = r.rcs_m2 {
        positive(loc, &format!("{p}.rcs_m2"), s)?;
    }
    let needs_pos = matches!(
        r.kind,
        K::Point | K::Corner | K::Chair | K::Box | K::Absorber
    );
    if needs_pos && r.position_m.is_none() {
        return Err(inv(
            loc,
            p,
            format!("a {kind_name} reflector needs position_m"),
        ));
    }
    if let Some(b) = r.beamwidth_deg
        && !(b > 0.0 && b <= 360.0)
    {
        return Err(inv(
            loc,
            &format!("{p}.beamwidth_deg"),
            "must be in (0, 360] deg",
        ));
    }
    if let Some(e) = r.edge_m {
        positive(loc, &format!("{p}.edge_m"), e)?;
        within(loc, &format!("{p}.edge_m"), e, 0.0, MAX_CORNER_EDGE_M, " m")?;
    }
    if let Some(s) = &r.size_m {
        let n = if r.kind == K::Floor { 2 } else { 3 };
        if s.len() != n {
            return Err(inv(
                loc,
                &format!("{p}.size_m"),
                format!("expected {n} numbers, got {}", s.len()),
            ));
        }
        for (i, v) in s.iter().enumerate() {
            positive(loc, &format!("{p}.size_m[{i}]"), *v)?;
        }
    }
    if r.kind == K::Wall {
        let (Some(a), Some(b)) = (r.start_m, r.end_m) else {
            return Err(inv(loc, p, "a wall needs start_m and end_m"));
        };
        if ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt() < 0.05 {
            return Err(inv(
                loc,
                &format!("{p}.end_m"),
                "a wall must be >= 0.05 m long",
            ));
        }
    }
    for (key, v) in [("height_m", r.height_m), ("thickness_m", r.thickness_m)] {
        if let Some(v) = v {
            positive(loc, &format!("{p}.{key}"), v)?;
        }
    }
    if let Some(g) = r.reflection_coeff
        && !(0.0..=1.0).contains(&g)
    {
        return Err(inv(
            loc,
            &format!("{p}.reflection_coeff"),
            format!("must be in [0, 1], got {g}"),
        ));
    }
    if let Some(s) = r.scatterer_spacing_m {
        non_negative(loc, &format!("{p}.scatterer_spacing_m"), s)?;
        if s > 0.0 && s < 0.05 {
            return Err(inv(
                loc,
                &format!("{p}.scatterer_spacing_m"),
                "must be 0 (none) or >= 0.05 m",
            ));
        }
    }
    Ok(())
}

fn mover(loc: &Locator<'_>, p: &str, m: &MoverSpec, vmax: f64) -> R {
    for (i, w) in m.waypoints_m.iter().enumerate() {
        coords(loc, &format!("{p}.waypoints_m[{i}]"), w)?;
    }
    rcs_dbsm(loc, &format!("{p}.rcs_dbsm"), m.rcs_dbsm)?;
    if let Some(b) = &m.box_size_m {
        coords(loc, &format!("{p}.box_size_m"), b)?;
    }
    length(loc, &format!("{p}.corner_radius_m"), m.corner_radius_m)?;
    if m.waypoints_m.len() < 2 {
        return Err(inv(
            loc,
            &format!("{p}.waypoints_m"),
            "needs at least two waypoints",
        ));
    }
    for i in 1..m.waypoints_m.len() {
        let (a, b) = (m.waypoints_m[i - 1], m.waypoints_m[i]);
        if ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt() < 1e-3 {
            return Err(inv(
                loc,
                &format!("{p}.waypoints_m[{i}]"),
                "repeats the previous waypoint",
            ));
        }
    }
    speeds(loc, p, m.speed_m_s, &m.speed_profile, vmax)?;
    positive(loc, &format!("{p}.corner_radius_m"), m.corner_radius_m)?;
    use crate::spec::MoverKind;
    if m.kind == MoverKind::Person && m.box_size_m.is_some() {
        return Err(inv(
            loc,
            &format!("{p}.box_size_m"),
            "not a key of a person",
        ));
    }
    if m.kind == MoverKind::Car && (m.gait_hz.is_some() || m.height_m.is_some()) {
        let key = if m.gait_hz.is_some() {
            "gait_hz"
        } else {
            "height_m"
        };
        return Err(inv(loc, &format!("{p}.{key}"), "not a key of a car"));
    }
    if let Some(b) = m.box_size_m {
        for (i, v) in b.iter().enumerate() {
            positive(loc, &format!("{p}.box_size_m[{i}]"), *v)?;
        }
    }
    if let Some(g) = m.gait_hz {
        positive(loc, &format!("{p}.gait_hz"), g)?;
        within(loc, &format!("{p}.gait_hz"), g, 0.0, MAX_GAIT_HZ, " Hz")?;
    }
    if let Some(h) = m.height_m
        && !(0.5..=2.5).contains(&h)
    {
        return Err(inv(
            loc,
            &format!("{p}.height_m"),
            "must be in [0.5, 2.5] m",
        ));
    }
    Ok(())
}
