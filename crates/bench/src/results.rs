//! One result row per scene × frame × method, with truth, and its CSV/JSON forms.
//!
//! Rows are the single source of every table and plot: a report is a pure function of the
//! sorted row set, which is what makes `bench merge` of shards identical to a single run.

use serde::{Deserialize, Serialize};
use std::io::{Read, Write};

/// One estimate of one method on one frame of one scene, beside the truth.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ResultRow {
    /// Scene name (file stem).
    pub scene: String,
    /// Scene category (`speed`, `platform`, `reflectors`, `stress`, or a user's own).
    pub category: String,
    /// Human label of the scene within its category.
    pub label: String,
    /// Platform kind (`ugv`, `uav`, `handheld`).
    pub platform: String,
    /// 0-based frame index.
    pub frame: u64,
    /// Time of the frame's middle chirp (s).
    pub t_s: f64,
    /// Truth speed `|v̄|`, 3-D (m/s): the frame-mean velocity of the radar's array reference
    /// point over the frame's chirps (`egoradar_scene::FrameVelocity`, the estimand).
    pub truth_speed_m_s: f64,
    /// Frame-mean truth velocity, radar frame (m/s).
    pub truth_vx_m_s: f64,
    /// Frame-mean truth velocity, radar frame (m/s).
    pub truth_vy_m_s: f64,
    /// Frame-mean truth velocity, radar frame (m/s).
    pub truth_vz_m_s: f64,
    /// Heading α of the frame-mean truth velocity, from boresight toward +x (rad).
    pub truth_heading_rad: f64,
    /// Method name.
    pub method: String,
    /// Estimated speed (m/s), absent when the method gave no estimate.
    pub speed_m_s: Option<f64>,
    /// Estimated velocity, radar frame (m/s), when the method gives one.
    pub vx_m_s: Option<f64>,
    /// Estimated velocity, radar frame (m/s).
    pub vy_m_s: Option<f64>,
    /// Estimated velocity, radar frame (m/s); absent for a planar-only estimate (v_z not
    /// observed), whose `speed_m_s` is then the planar speed.
    pub vz_m_s: Option<f64>,
    /// Estimated heading (rad).
    pub heading_rad: Option<f64>,
    /// Static points the method used.
    pub n_static: Option<u32>,
    /// `ok`, or why there is no estimate.
    pub status: RowStatus,
    /// Cramér–Rao bound on the speed for this frame (m/s), when computable.
    pub crb_speed_m_s: Option<f64>,
    /// The method's own standard deviation of its speed (m/s), when it gives one
    /// (`Estimate::sigma_speed_m_s`; optional for externals).
    #[serde(default)]
    pub sigma_speed_m_s: Option<f64>,
    /// Median per-point SNR of the frame's detections (dB), when any.
    pub snr_db: Option<f64>,
    /// The frame's speed as the motion-capture channel gives it (`|v|` of its differentiated
    /// record, radar frame; `scene::MocapFrameVelocity`), when the realism's mocap group is on:
    /// the truth a paper would score against. Empty otherwise.
    #[serde(default)]
    pub mocap_speed_m_s: Option<f64>,
    /// `∂speed/∂v_z` of an estimate made without v_z (dimensionless;
    /// `egoradar_estimator::Velocity::speed_vz_gradient`): how much of the truth's v_z its
    /// speed takes in, when the method computes it. Empty otherwise.
    #[serde(default)]
    pub dspeed_dvz: Option<f64>,
}

/// A row's outcome: an estimate, or why there is none. Serialised as the one string
/// `results.csv` and `results.json` have always held: `ok`, or the reason (empty only while a
/// row is being built).
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum RowStatus {
    /// Not filled in yet.
    #[default]
    Pending,
    /// The method gave an estimate.
    Ok,
    /// No estimate, and why: a method's `NoEstimate`, or an external's or in-process
    /// method's failure, as one line.
    NoEstimate(String),
}

impl RowStatus {
    /// `true` for an estimate.
    pub fn is_ok(&self) -> bool {
        matches!(self, RowStatus::Ok)
    }
    /// The serialised form: `""`, `"ok"` or the reason.
    pub fn as_str(&self) -> &str {
        match self {
            RowStatus::Pending => "",
            RowStatus::Ok => "ok",
            RowStatus::NoEstimate(why) => why,
        }
    }
    /// Read the serialised form back.
    pub fn from_text(s: &str) -> RowStatus {
        match s {
            "" => RowStatus::Pending,
            "ok" => RowStatus::Ok,
            why => RowStatus::NoEstimate(why.to_string()),
        }
    }
}

impl std::fmt::Display for RowStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl Serialize for RowStatus {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.as_str())
    }
}

impl<'de> Deserialize<'de> for RowStatus {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<RowStatus, D::Error> {
        let s = String::deserialize(d)?;
        Ok(RowStatus::from_text(&s))
    }
}

/// What every row of one scene shares: its identity and grouping.
#[derive(Debug, Clone, Copy)]
pub struct SceneTag<'a> {
    /// Scene name.
    pub scene: &'a str,
    /// Category.
    pub category: &'a str,
    /// Label.
    pub label: &'a str,
    /// Platform kind.
    pub platform: &'a str,
}

/// What a row is scored against: the frame-mean velocity in the radar frame (the estimand,
/// docs/FORMATS.md), its 3-D speed and its heading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RowTruth {
    /// `|v̄|` (m/s).
    pub speed_m_s: f64,
    /// `v̄` in the radar frame (m/s).
    pub v_m_s: [f64; 3],
    /// `α = atan2(v̄_x, v̄_y)`, from boresight (+y) toward +x (rad; docs/PHYSICS.md §1).
    pub heading_rad: f64,
}

impl RowTruth {
    /// From a radar-frame velocity `v` (m/s): speed `|v|`, heading `atan2(v_x, v_y)`.
    pub fn from_velocity(v_m_s: [f64; 3]) -> RowTruth {
        let [x, y, z] = v_m_s;
        RowTruth {
            speed_m_s: (x * x + y * y + z * z).sqrt(),
            v_m_s,
            heading_rad: x.atan2(y),
        }
    }
}

impl From<&egoradar_scene::FrameVelocity> for RowTruth {
    fn from(t: &egoradar_scene::FrameVelocity) -> RowTruth {
        let v = t.velocity_radar_m_s;
        RowTruth {
            speed_m_s: t.speed_m_s(),
            v_m_s: [v.x, v.y, v.z],
            heading_rad: t.heading_rad(),
        }
    }
}

impl ResultRow {
    /// A row of `method` on `frame` (time `t_s`, median detection SNR `snr_db`) scored against
    /// `truth`, no estimate yet (status pending).
    pub fn pending(
        tag: SceneTag<'_>,
        frame: u64,
        t_s: f64,
        truth: RowTruth,
        method: &str,
        snr_db: Option<f64>,
    ) -> ResultRow {
        ResultRow {
            scene: tag.scene.to_string(),
            category: tag.category.to_string(),
            label: tag.label.to_string(),
            platform: tag.platform.to_string(),
            frame,
            t_s,
            truth_speed_m_s: truth.speed_m_s,
            truth_vx_m_s: truth.v_m_s[0],
            truth_vy_m_s: truth.v_m_s[1],
            truth_vz_m_s: truth.v_m_s[2],
            truth_heading_rad: truth.heading_rad,
            method: method.to_string(),
            speed_m_s: None,
            vx_m_s: None,
            vy_m_s: None,
            vz_m_s: None,
            heading_rad: None,
            n_static: None,
            status: RowStatus::Pending,
            crb_speed_m_s: None,
            sigma_speed_m_s: None,
            snr_db,
            mocap_speed_m_s: None,
            dspeed_dvz: None,
        }
    }

    /// A row of `method` on frame `truth.frame` (its time `t_s`, its median detection SNR),
    /// scored against the frame-mean velocity `truth` (the estimand, radar frame), no estimate
    /// yet: build it up with [`Self::with_estimate`], [`Self::with_external`] or
    /// [`Self::with_reason`].
    pub fn new(
        tag: SceneTag<'_>,
        truth: &egoradar_scene::FrameVelocity,
        t_s: f64,
        method: &str,
        snr_db: Option<f64>,
    ) -> ResultRow {
        ResultRow::pending(tag, truth.frame, t_s, RowTruth::from(truth), method, snr_db)
    }

    /// The row with a built-in method's estimate: speed, σ, velocity (v_z only when
    /// observed), heading, static points, status `ok`.
    pub fn with_estimate(mut self, e: &egoradar_estimator::Estimate) -> ResultRow {
        self.speed_m_s = Some(e.speed_m_s);
        self.sigma_speed_m_s = Some(e.sigma_speed_m_s);
        if let Some(v) = e.velocity {
            self.vx_m_s = Some(v.x_m_s);
            self.vy_m_s = Some(v.y_m_s);
            self.vz_m_s = v.z_m_s;
            self.dspeed_dvz = v.speed_vz_gradient();
        }
        self.heading_rad = e.heading_rad;
        self.n_static = Some(e.n_static as u32);
        self.status = RowStatus::Ok;
        self
    }

    /// The row with an estimate in the external contract's fields (externals and in-process
    /// methods): speed, σ when given, velocity and its heading when given, status `ok`.
    pub fn with_external(mut self, e: &crate::external::ExternalEstimate) -> ResultRow {
        self.speed_m_s = Some(e.speed_m_s);
        self.sigma_speed_m_s = e.sigma_speed_m_s;
        if let Some([x, y, z]) = e.velocity_m_s {
            (self.vx_m_s, self.vy_m_s, self.vz_m_s) = (Some(x), Some(y), Some(z));
            // α from boresight (+y) toward +x (docs/PHYSICS.md §1).
            self.heading_rad = Some(x.atan2(y));
        }
        self.status = RowStatus::Ok;
        self
    }

    /// The row without an estimate, and why (one line).
    pub fn with_reason(mut self, why: impl std::fmt::Display) -> ResultRow {
        self.status = RowStatus::NoEstimate(why.to_string());
        self
    }

    /// Absolute speed error against the motion-capture truth, when both exist (m/s).
    pub fn abs_error_mocap_m_s(&self) -> Option<f64> {
        Some((self.speed_m_s? - self.mocap_speed_m_s?).abs())
    }

    /// Absolute speed error against the 3-D frame-mean truth, `| speed − |v̄| |` (m/s), when
    /// there is an estimate. For a planar-only estimate (no `vz_m_s`) it includes the v̄_z the
    /// method did not observe.
    pub fn abs_error_m_s(&self) -> Option<f64> {
        self.speed_m_s.map(|s| (s - self.truth_speed_m_s).abs())
    }

    /// Planar (radar x–y) speed error `| |(v̂x, v̂y)| − |(v̄x, v̄y)| |` (m/s): from the estimated
    /// components when given, else from `speed_m_s` of a planar-only estimate; `None` without an
    /// estimate or for a 3-D speed without components.
    pub fn planar_abs_error_m_s(&self) -> Option<f64> {
        let truth = self.truth_vx_m_s.hypot(self.truth_vy_m_s);
        let est = match (self.vx_m_s, self.vy_m_s, self.vz_m_s) {
            (Some(x), Some(y), _) => Some(x.hypot(y)),
            (_, _, None) => self.speed_m_s,
            _ => None,
        }?;
        Some((est - truth).abs())
    }

    /// |error| of the quantity the method estimated (m/s): against the 3-D truth speed when
    /// the estimate has v_z, against the horizontal truth speed `hypot(v_x, v_y)` when it gives
    /// a velocity without v_z (v_z not observed), else against the truth speed.
    pub fn estimand_abs_error_m_s(&self) -> Option<f64> {
        let s = self.speed_m_s?;
        let planar = self.vx_m_s.is_some() && self.vz_m_s.is_none();
        let truth = if planar {
            self.truth_vx_m_s.hypot(self.truth_vy_m_s)
        } else {
            self.truth_speed_m_s
        };
        Some((s - truth).abs())
    }

    /// Sort key: scene, frame, method.
    pub fn key(&self) -> (&str, u64, &str) {
        (&self.scene, self.frame, &self.method)
    }
}

/// Sort rows into their canonical order (scene, frame, method).
pub(crate) fn sort_rows(rows: &mut [ResultRow]) {
    rows.sort_by(|a, b| a.key().cmp(&b.key()));
}

/// Errors reading or writing result files.
#[derive(Debug, thiserror::Error)]
pub enum ResultsError {
    /// CSV layer error (with its position).
    #[error("{path}: {source}")]
    Csv {
        /// File.
        path: String,
        /// Cause.
        #[source]
        source: csv::Error,
    },
    /// JSON layer error.
    #[error("{path}: {source}")]
    Json {
        /// File.
        path: String,
        /// Cause.
        #[source]
        source: serde_json::Error,
    },
    /// I/O error.
    #[error("{path}: {source}")]
    Io {
        /// File.
        path: String,
        /// Cause.
        #[source]
        source: std::io::Error,
    },
}

/// Write rows as CSV (header first; empty fields for absent values; floats in shortest
/// round-trip form, so equal rows give equal bytes).
pub(crate) fn write_csv<W: Write>(
    w: W,
    rows: &[ResultRow],
    path: &str,
) -> Result<(), ResultsError> {
    let mut wr = csv::Writer::from_writer(w);
    for r in rows {
        wr.serialize(r).map_err(|source| ResultsError::Csv {
            path: path.into(),
            source,
        })?;
    }
    wr.flush().map_err(|source| ResultsError::Io {
        path: path.into(),
        source,
    })
}

/// Read rows from CSV written by `write_csv` (the bench's results writer).
pub fn read_csv<R: Read>(r: R, path: &str) -> Result<Vec<ResultRow>, ResultsError> {
    let mut rd = csv::Reader::from_reader(r);
    rd.deserialize()
        .map(|x| {
            x.map_err(|source| ResultsError::Csv {
                path: path.into(),
                source,
            })
        })
        .collect()
}

/// Write rows as a JSON array.
pub(crate) fn write_json<W: Write>(
    w: W,
    rows: &[ResultRow],
    path: &str,
) -> Result<(), ResultsError> {
    serde_json::to_writer_pretty(w, rows).map_err(|source| ResultsError::Json {
        path: path.into(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(frame: u64, method: &str, est: Option<f64>) -> ResultRow {
        ResultRow {
            scene: "s".into(),
            category: "speed".into(),
            label: "l".into(),
            platform: "ugv".into(),
            frame,
            t_s: 0.1 * frame as f64 + 0.02,
            truth_speed_m_s: 0.25,
            truth_vx_m_s: 0.0,
            truth_vy_m_s: -0.25,
            truth_vz_m_s: 0.0,
            truth_heading_rad: std::f64::consts::PI,
            method: method.into(),
            speed_m_s: est,
            vx_m_s: None,
            vy_m_s: est.map(|e| -e),
            vz_m_s: None,
            heading_rad: None,
            n_static: est.map(|_| 3),
            status: if est.is_some() {
                RowStatus::Ok
            } else {
                RowStatus::NoEstimate("too few static points".into())
            },
            crb_speed_m_s: Some(1e-4),
            sigma_speed_m_s: est.map(|_| 2e-4),
            snr_db: None,
            mocap_speed_m_s: None,
            dspeed_dvz: None,
        }
    }

    #[test]
    fn csv_round_trip_is_exact() {
        let rows = vec![row(0, "a", Some(0.1 + 0.2)), row(1, "b", None)];
        let mut buf = Vec::new();
        write_csv(&mut buf, &rows, "x").unwrap();
        let back = read_csv(&buf[..], "x").unwrap();
        assert_eq!(back, rows);
        let mut buf2 = Vec::new();
        write_csv(&mut buf2, &back, "x").unwrap();
        assert_eq!(buf, buf2);
    }

    #[test]
    fn planar_and_3d_errors_apart() {
        let mut r = row(0, "a", Some(0.3));
        (r.truth_vx_m_s, r.truth_vy_m_s, r.truth_vz_m_s) = (0.0, 0.3, 0.4);
        r.truth_speed_m_s = 0.5;
        // Planar-only estimate of the planar 0.3 m/s: no planar error, 0.2 m/s 3-D error.
        (r.vx_m_s, r.vy_m_s, r.vz_m_s) = (None, None, None);
        assert!(r.planar_abs_error_m_s().unwrap() < 1e-15);
        assert!((r.abs_error_m_s().unwrap() - 0.2).abs() < 1e-15);
        // 3-D estimate with components.
        (r.vx_m_s, r.vy_m_s, r.vz_m_s) = (Some(0.0), Some(0.32), Some(0.39));
        assert!((r.planar_abs_error_m_s().unwrap() - 0.02).abs() < 1e-12);
        // A 3-D speed without components has no planar error.
        (r.vx_m_s, r.vy_m_s, r.vz_m_s) = (None, None, Some(0.39));
        assert_eq!(r.planar_abs_error_m_s(), None);
    }

    #[test]
    fn abs_error() {
        let r = row(0, "a", Some(0.2));
        assert!((r.abs_error_m_s().unwrap() - 0.05).abs() < 1e-15);
        assert!(row(0, "a", None).abs_error_m_s().is_none());
    }
}
