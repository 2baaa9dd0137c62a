//! The scene file schema (TOML, serde): every table denies unknown keys; see `docs/SCENES.md`.
//!
//! Units live in the key names (`_m`, `_s`, `_deg`, `_hz`, `_dbsm`). Kind-specific settings sit
//! in their own sub-tables (`[platform.uav]`, …) rather than in serde enums, so that toml keeps
//! the byte spans of every value and errors can name line and column.

use serde::Deserialize;

/// A whole scene file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneSpec {
    /// The radar `.cfg`, relative to the scene file.
    pub radar_cfg: String,
    /// Simulated duration (s), from the capture clock's zero (frame 0's trigger).
    pub duration_s: f64,
    /// Seed of every random process of the scene (overridable at build).
    #[serde(default)]
    pub seed: u64,
    /// Rapier fixed step (s), in (0, 0.001].
    #[serde(default = "default_dt")]
    pub physics_dt_s: f64,
    /// Grouping for the bench.
    #[serde(default)]
    pub meta: MetaSpec,
    /// The platform carrying the radar.
    pub platform: PlatformSpec,
    /// Static reflectors.
    #[serde(default)]
    pub reflectors: Vec<ReflectorSpec>,
    /// Moving objects (robot cars, people).
    #[serde(default)]
    pub movers: Vec<MoverSpec>,
    /// Propagation settings.
    #[serde(default)]
    pub multipath: MultipathSpec,
    /// The simulated IMU.
    #[serde(default)]
    pub imu: ImuSpec,
    /// Signal synthesis settings (noise, impairments, receiver chain) of `egoradar-signal`.
    #[serde(default)]
    pub signal: egoradar_signal::SignalSettings,
    /// The realism profile and its effect groups (`docs/REALISM.md`).
    #[serde(default)]
    pub realism: crate::realism::RealismSpec,
}

fn default_dt() -> f64 {
    1e-3
}

/// `[meta]`: labels for reports.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MetaSpec {
    /// Group, e.g. "speed", "platform", "reflectors", "stress".
    #[serde(default)]
    pub category: String,
    /// Short label for tables and plots.
    #[serde(default)]
    pub label: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
}

/// Kind of platform.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PlatformKind {
    /// Ground vehicle (analytic kinematics).
    Ugv,
    /// Quadrotor (rapier dynamic body under a thrust/attitude controller).
    Uav,
    /// A walking person with a stick (rapier revolute joint at the hand).
    Handheld,
}

/// `[platform]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlatformSpec {
    /// `ugv`, `uav` or `handheld`.
    pub kind: PlatformKind,
    /// Platform origin at t = 0, world (m). UGV: on the ground; UAV: altitude in z.
    #[serde(default, deserialize_with = "egoradar_radar::exact_array::array")]
    pub start_m: [f64; 3],
    /// Direction of travel / of the platform x axis at t = 0, counter-clockwise from world +x (deg).
    #[serde(default)]
    pub heading_deg: f64,
    /// Constant speed along the path (m/s); exclusive with `speed_profile`.
    pub speed_m_s: Option<f64>,
    /// Speed knots `[[t_s, speed_m_s], …]`, linear between knots, held before/after (m/s).
    #[serde(
        default,
        deserialize_with = "egoradar_radar::exact_array::option_vec_of_arrays"
    )]
    pub speed_profile: Option<Vec<[f64; 2]>>,
    /// Path geometry from the start (straight forever when empty).
    #[serde(default)]
    pub path: Vec<PathSegmentSpec>,
    /// `platform_from_radar`.
    #[serde(default)]
    pub mount: MountSpec,
    /// UGV settings.
    pub ugv: Option<UgvSpec>,
    /// UAV settings.
    pub uav: Option<UavSpec>,
    /// Handheld settings.
    pub handheld: Option<HandheldSpec>,
}

/// One path segment: `{ straight_m = L }` or `{ turn_deg = Δ, radius_m = R }` (Δ > 0 = left).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PathSegmentSpec {
    /// Length of a straight segment (m).
    pub straight_m: Option<f64>,
    /// Signed turn angle of an arc (deg, positive = counter-clockwise / left).
    pub turn_deg: Option<f64>,
    /// Radius of an arc (m).
    pub radius_m: Option<f64>,
}

/// `[platform.mount]`: the radar's pose on the platform. The reference orientation has the
/// radar boresight (+y_radar) along the platform's +x (forward), +x_radar to the platform's
/// right, +z up; yaw, pitch and roll rotate from there.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MountSpec {
    /// Radar origin (RX1) in the platform frame (m).
    #[serde(default, deserialize_with = "egoradar_radar::exact_array::array")]
    pub position_m: [f64; 3],
    /// Boresight rotated toward the platform's left (+y), about platform z (deg).
    #[serde(default)]
    pub yaw_deg: f64,
    /// Boresight raised (deg).
    #[serde(default)]
    pub pitch_deg: f64,
    /// Roll about the boresight, right side down positive (deg).
    #[serde(default)]
    pub roll_deg: f64,
}

/// `[platform.ugv]`: suspension jitter (seeded sums of sinusoids: heave 1.5–6 Hz, pitch/roll 1–5 Hz).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UgvSpec {
    /// RMS heave (mm).
    #[serde(default = "d_susp_mm")]
    pub suspension_mm: f64,
    /// RMS pitch (deg).
    #[serde(default = "d_susp_deg")]
    pub suspension_pitch_deg: f64,
    /// RMS roll (deg).
    #[serde(default = "d_susp_deg")]
    pub suspension_roll_deg: f64,
}
fn d_susp_mm() -> f64 {
    0.3
}
fn d_susp_deg() -> f64 {
    0.03
}
impl Default for UgvSpec {
    fn default() -> Self {
        UgvSpec {
            suspension_mm: d_susp_mm(),
            suspension_pitch_deg: d_susp_deg(),
            suspension_roll_deg: d_susp_deg(),
        }
    }
}

/// `[platform.uav]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UavSpec {
    /// Airframe mass (kg).
    #[serde(default = "d_mass")]
    pub mass_kg: f64,
    /// Rotor vibration amplitude per axis (µm).
    #[serde(default = "d_vib_um")]
    pub vibration_um: f64,
    /// Rotor vibration frequency (Hz).
    #[serde(default = "d_vib_hz")]
    pub vibration_hz: f64,
    /// Vertical bob amplitude of the reference (cm).
    #[serde(default = "d_bob_cm")]
    pub bob_cm: f64,
    /// Vertical bob frequency (Hz).
    #[serde(default = "d_bob_hz")]
    pub bob_hz: f64,
    /// Attitude wobble amplitude of the roll/pitch set-points (deg).
    #[serde(default = "d_wobble")]
    pub wobble_deg: f64,
    /// RMS gust acceleration (m/s²), Gauss–Markov with 0.5 s correlation time.
    #[serde(default = "d_gust")]
    pub gust_m_s2: f64,
}
fn d_mass() -> f64 {
    1.2
}
fn d_vib_um() -> f64 {
    20.0
}
fn d_vib_hz() -> f64 {
    150.0
}
fn d_bob_cm() -> f64 {
    1.5
}
fn d_bob_hz() -> f64 {
    2.0
}
fn d_wobble() -> f64 {
    2.0
}
fn d_gust() -> f64 {
    0.15
}
impl Default for UavSpec {
    fn default() -> Self {
        UavSpec {
            mass_kg: d_mass(),
            vibration_um: d_vib_um(),
            vibration_hz: d_vib_hz(),
            bob_cm: d_bob_cm(),
            bob_hz: d_bob_hz(),
            wobble_deg: d_wobble(),
            gust_m_s2: d_gust(),
        }
    }
}

/// `[platform.handheld]`: the walker and the stick.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HandheldSpec {
    /// Step frequency of the gait (Hz); the vertical bounce runs at this rate.
    #[serde(default = "d_gait")]
    pub gait_hz: f64,
    /// Vertical gait bounce amplitude of the hand (cm).
    #[serde(default = "d_bounce")]
    pub bounce_cm: f64,
    /// Stick length from the hand to the radar (m).
    #[serde(default = "d_stick")]
    pub stick_m: f64,
    /// Amplitude of the left–right swing of the stick (deg).
    #[serde(default = "d_swing")]
    pub swing_deg: f64,
    /// Frequency of the swing (Hz).
    #[serde(default = "d_swing_hz")]
    pub swing_hz: f64,
}
fn d_gait() -> f64 {
    1.9
}
fn d_bounce() -> f64 {
    2.0
}
fn d_stick() -> f64 {
    0.95
}
fn d_swing() -> f64 {
    4.0
}
fn d_swing_hz() -> f64 {
    0.5
}
impl Default for HandheldSpec {
    fn default() -> Self {
        HandheldSpec {
            gait_hz: d_gait(),
            bounce_cm: d_bounce(),
            stick_m: d_stick(),
            swing_deg: d_swing(),
            swing_hz: d_swing_hz(),
        }
    }
}

/// Kind of static reflector.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ReflectorKind {
    /// One isotropic (or aspect-weighted) point.
    Point,
    /// Trihedral corner reflector.
    Corner,
    /// An office chair (legs, seat, backrest).
    Chair,
    /// Metal box / cabinet (edge scatterers).
    Box,
    /// A wall: diffuse scatterer grid + a specular plane.
    Wall,
    /// The floor: a specular plane (+ optional scatterer grid).
    Floor,
    /// An RF absorber panel: occludes, reflects nothing.
    Absorber,
}

/// One `[[reflectors]]` entry; which keys apply depends on `kind` (see `docs/SCENES.md`).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReflectorSpec {
    /// Kind.
    pub kind: ReflectorKind,
    /// Position (m): point/corner centre; chair/box/absorber base centre; floor centre
    /// `[x, y, z]` with z the floor height.
    #[serde(
        default,
        deserialize_with = "egoradar_radar::exact_array::option_array"
    )]
    pub position_m: Option<[f64; 3]>,
    /// RCS (dBsm), any finite value.
    pub rcs_dbsm: Option<f64>,
    /// RCS (m²), > 0.
    pub rcs_m2: Option<f64>,
    /// Orientation about z (deg, counter-clockwise from world +x).
    pub yaw_deg: Option<f64>,
    /// Half-power full width of the RCS aspect pattern (deg).
    pub beamwidth_deg: Option<f64>,
    /// Corner reflector edge length (m).
    pub edge_m: Option<f64>,
    /// Box/absorber size `[x, y, z]` (m), or floor size `[x, y]` in its first two entries.
    pub size_m: Option<Vec<f64>>,
    /// Wall start on the floor plan `[x, y]` (m).
    #[serde(
        default,
        deserialize_with = "egoradar_radar::exact_array::option_array"
    )]
    pub start_m: Option<[f64; 2]>,
    /// Wall end on the floor plan `[x, y]` (m).
    #[serde(
        default,
        deserialize_with = "egoradar_radar::exact_array::option_array"
    )]
    pub end_m: Option<[f64; 2]>,
    /// Wall height (m).
    pub height_m: Option<f64>,
    /// Wall thickness (m).
    pub thickness_m: Option<f64>,
    /// Amplitude reflection coefficient of the specular plane, in [0, 1].
    pub reflection_coeff: Option<f64>,
    /// Spacing of the diffuse scatterer grid (m); 0 = none.
    pub scatterer_spacing_m: Option<f64>,
    /// Whether the plane returns the radar's own mirror image (normal-incidence glint).
    pub specular_return: Option<bool>,
}

/// Kind of mover.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MoverKind {
    /// Robot car with a foil-covered box.
    Car,
    /// Walking person (torso + swinging limbs).
    Person,
}

/// One `[[movers]]` entry.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MoverSpec {
    /// Kind.
    pub kind: MoverKind,
    /// Waypoints `[[x, y], …]` on the floor (m), at least two.
    #[serde(deserialize_with = "egoradar_radar::exact_array::vec_of_arrays")]
    pub waypoints_m: Vec<[f64; 2]>,
    /// Constant speed (m/s); exclusive with `speed_profile`.
    pub speed_m_s: Option<f64>,
    /// Speed knots `[[t_s, speed_m_s], …]`.
    #[serde(
        default,
        deserialize_with = "egoradar_radar::exact_array::option_vec_of_arrays"
    )]
    pub speed_profile: Option<Vec<[f64; 2]>>,
    /// Radius of the arcs rounding the corners (m).
    #[serde(default = "d_corner")]
    pub corner_radius_m: f64,
    /// Car: box size `[x, y, z]` (m); person: ignored.
    #[serde(
        default,
        deserialize_with = "egoradar_radar::exact_array::option_array"
    )]
    pub box_size_m: Option<[f64; 3]>,
    /// RCS of each scatterer of the car's box edges or the person's torso (dBsm).
    pub rcs_dbsm: Option<f64>,
    /// Person: step frequency (Hz).
    pub gait_hz: Option<f64>,
    /// Person: height (m).
    pub height_m: Option<f64>,
}
fn d_corner() -> f64 {
    0.3
}

/// `[multipath]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MultipathSpec {
    /// Specular bounces per round trip, 0, 1 or 2.
    #[serde(default = "d_bounces")]
    pub max_bounces: u8,
    /// Drop paths blocked by colliders (line of sight by ray cast).
    #[serde(default = "d_true")]
    pub occlusion: bool,
}
fn d_bounces() -> u8 {
    1
}
fn d_true() -> bool {
    true
}
impl Default for MultipathSpec {
    fn default() -> Self {
        MultipathSpec {
            max_bounces: d_bounces(),
            occlusion: true,
        }
    }
}

/// `[imu]`: MPU6050-class defaults (InvenSense MPU-6000/6050 product specification rev 3.4).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImuSpec {
    /// Output rate (Hz).
    #[serde(default = "d_imu_rate")]
    pub rate_hz: f64,
    /// Accelerometer white-noise density (µg/√Hz); datasheet 400.
    #[serde(default = "d_acc_nd")]
    pub accel_noise_ug_per_rt_hz: f64,
    /// Gyro white-noise density (deg/s/√Hz); datasheet 0.005.
    #[serde(default = "d_gyro_nd")]
    pub gyro_noise_dps_per_rt_hz: f64,
    /// Accelerometer bias instability (mg), Gauss–Markov with `bias_tau_s`.
    #[serde(default = "d_acc_bi")]
    pub accel_bias_mg: f64,
    /// Gyro bias instability (deg/h), Gauss–Markov with `bias_tau_s`.
    #[serde(default = "d_gyro_bi")]
    pub gyro_bias_dph: f64,
    /// Correlation time of the bias processes (s).
    #[serde(default = "d_tau")]
    pub bias_tau_s: f64,
    /// Accelerometer full scale (g): 2, 4, 8 or 16.
    #[serde(default = "d_acc_fs")]
    pub accel_range_g: f64,
    /// Gyro full scale (deg/s): 250, 500, 1000 or 2000.
    #[serde(default = "d_gyro_fs")]
    pub gyro_range_dps: f64,
}
fn d_imu_rate() -> f64 {
    200.0
}
fn d_acc_nd() -> f64 {
    400.0
}
fn d_gyro_nd() -> f64 {
    0.005
}
fn d_acc_bi() -> f64 {
    0.1
}
fn d_gyro_bi() -> f64 {
    20.0
}
fn d_tau() -> f64 {
    100.0
}
fn d_acc_fs() -> f64 {
    2.0
}
fn d_gyro_fs() -> f64 {
    250.0
}
impl Default for ImuSpec {
    fn default() -> Self {
        ImuSpec {
            rate_hz: d_imu_rate(),
            accel_noise_ug_per_rt_hz: d_acc_nd(),
            gyro_noise_dps_per_rt_hz: d_gyro_nd(),
            accel_bias_mg: d_acc_bi(),
            gyro_bias_dph: d_gyro_bi(),
            bias_tau_s: d_tau(),
            accel_range_g: d_acc_fs(),
            gyro_range_dps: d_gyro_fs(),
        }
    }
}
